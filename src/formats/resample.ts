// Uneven vertical levels onto an even grid, for shading and the 3D texture (both assume evenly
// spaced voxels along each axis). Linear interpolation in height between the two levels around
// each new level; the new level count keeps the finest gap of the file (so thin boundary-layer
// levels are not lost) up to 4x the original count and at most 512 levels.
import type { Grid } from './grid.js';

/** Levels whose gaps differ by less than this (relative) count as even. */
const EVEN_TOLERANCE = 1e-3;
export const MAX_LEVEL_FACTOR = 4;
export const MAX_LEVELS = 512;

/** True when the grid's levels are absent or already evenly spaced. */
export function levelsAreEven(levels: readonly number[] | undefined): boolean {
  if (!levels || levels.length < 3) return true;
  const gaps = levels.slice(1).map((z, k) => z - levels[k]);
  const mean = (levels[levels.length - 1] - levels[0]) / gaps.length;
  return gaps.every((g) => Math.abs(g - mean) <= EVEN_TOLERANCE * Math.abs(mean));
}

/** Number of even levels for a set of uneven ones. */
export function evenLevelCount(levels: readonly number[]): number {
  const nz = levels.length;
  let minGap = Infinity;
  for (let k = 1; k < nz; k++) minGap = Math.min(minGap, levels[k] - levels[k - 1]);
  const span = levels[nz - 1] - levels[0];
  const wanted = Math.ceil(span / minGap - 1e-9) + 1;
  return Math.max(nz, Math.min(wanted, MAX_LEVEL_FACTOR * nz, Math.max(nz, MAX_LEVELS)));
}

/**
 * Returns the grid on evenly spaced levels (spacing[2] = the new gap, levels dropped, meta.resampled
 * says what was done), or the grid itself when its levels are already even. Levels must rise.
 */
export function resampleLevels(grid: Grid): Grid {
  const levels = grid.levels;
  if (!levels || levelsAreEven(levels)) {
    if (!levels) return grid;
    const { levels: _dropped, ...rest } = grid;
    void _dropped;
    return rest;
  }
  const [nx, ny, nz] = grid.dims;
  const mz = evenLevelCount(levels);
  const z0 = levels[0], z1 = levels[nz - 1];
  const dz = (z1 - z0) / (mz - 1);
  const plane = nx * ny;
  const out = new Float32Array(plane * mz);
  let k = 0;
  for (let m = 0; m < mz; m++) {
    const z = m === mz - 1 ? z1 : z0 + m * dz;
    while (k < nz - 2 && levels[k + 1] < z) k++;
    const f = Math.min(1, Math.max(0, (z - levels[k]) / (levels[k + 1] - levels[k])));
    const a = k * plane, b = (k + 1) * plane, o = m * plane;
    for (let i = 0; i < plane; i++) out[o + i] = grid.data[a + i] + f * (grid.data[b + i] - grid.data[a + i]);
  }
  const { levels: _dropped, ...rest } = grid;
  void _dropped;
  return {
    ...rest,
    dims: [nx, ny, mz],
    data: out,
    valueType: 'float32',
    spacing: [grid.spacing[0], grid.spacing[1], dz],
    meta: { ...grid.meta, resampled: `${nz} uneven levels (${z0.toPrecision(4)}..${z1.toPrecision(4)}) -> ${mz} even, gap ${dz.toPrecision(4)}` },
  };
}
