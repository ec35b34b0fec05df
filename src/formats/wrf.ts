// WRF's vertical coordinate: eta levels are not evenly spaced in height. The geopotential
// height of the staggered (w) levels is (PH + PHB) / g; a mass-level variable sits halfway
// between two w levels. The page and the CLI need one height per level for the whole grid, so
// each level's height is the domain mean (terrain-following levels bend over mountains; the
// mean is exact over the sea and off by the terrain's relief elsewhere -- documented).
import type { Dataset } from './dataset.js';
import type { Grid } from './grid.js';

const G = 9.81;

/** Domain-mean heights of the w levels at a time step, or null when PH/PHB give none. */
export type WLevelCache = Map<number, Promise<number[] | null>>;

async function meanWLevels(ds: Dataset, t: number, plane: number, ns: number): Promise<number[] | null> {
  const [a, b] = [await ds.read('PH', t), await ds.read('PHB', t)];
  const wLevels: number[] = [];
  for (let k = 0; k < ns; k++) {
    let sum = 0, count = 0;
    for (let i = k * plane; i < (k + 1) * plane; i++) {
      const z = (a.data[i] + b.data[i]) / G;
      if (Number.isFinite(z)) { sum += z; count++; }
    }
    if (count === 0) return null;
    wLevels.push(sum / count);
  }
  return wLevels;
}

/**
 * Adds `levels` (metres) and a vertical spacing to a WRF variable's grid; other grids pass
 * through. `cache` (one per dataset) keeps each time step's w levels, so the variables of a
 * sum and repeated reads of a step read PH and PHB once.
 */
export async function wrfLevels(ds: Dataset, grid: Grid, variable: string, time: number, cache?: WLevelCache): Promise<Grid> {
  const ph = ds.variables.find((v) => v.name === 'PH');
  const phb = ds.variables.find((v) => v.name === 'PHB');
  if (!ph || !phb || variable === 'PH' || variable === 'PHB') return grid;
  const [nx, ny, nz] = grid.dims;
  const [sx, sy, ns] = ph.dims;
  if (phb.dims.join() !== ph.dims.join() || ns < 2) return grid;
  // The variable must sit on the same horizontal grid (staggered x/y variables differ by one).
  if (Math.abs(nx - sx) > 1 || Math.abs(ny - sy) > 1) return grid;
  const staggered = nz === ns;
  if (!staggered && nz !== ns - 1) return grid;
  const t = Math.min(time, ph.times - 1, phb.times - 1);
  let pending = cache?.get(t);
  if (!pending) {
    pending = meanWLevels(ds, t, sx * sy, ns);
    cache?.set(t, pending);
    // A failed read is not kept: the next read tries again (and reports its own error).
    pending.catch(() => cache?.delete(t));
  }
  const wLevels = await pending;
  if (!wLevels) return grid;
  const levels = staggered ? wLevels : wLevels.slice(0, -1).map((z, k) => 0.5 * (z + wLevels[k + 1]));
  // Heights must rise; otherwise the file's PH/PHB are not a usable vertical coordinate.
  for (let k = 1; k < levels.length; k++) if (!(levels[k] > levels[k - 1])) return grid;
  const dz = nz > 1 ? (levels[nz - 1] - levels[0]) / (nz - 1) : wLevels[1] - wLevels[0];
  return {
    ...grid,
    levels,
    spacing: [grid.spacing[0], grid.spacing[1], dz],
    meta: { ...grid.meta, vertical: `WRF eta levels, heights (PH+PHB)/${G} (domain mean), ${levels[0].toFixed(0)}..${levels[nz - 1].toFixed(0)} m`, spacingUnits: 'm' },
  };
}
