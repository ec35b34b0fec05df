// World voxel sizes from a grid's per-axis spacing, as cv_voxel_sizes computes them in the core:
// the box's longest side is 2 world units; cubic voxels give 2 / max(nx, ny, nz) on every axis.
// The renderer, the camera framing and the CPU reference all place the grid with this.
import type { Spacing } from './scene.js';

export type Vec3 = [number, number, number];

/** Largest ratio between two axes' spacing that the core accepts (CV_SPACING_MAX_RATIO). */
export const SPACING_MAX_RATIO = 1e6;

/** True when every spacing is finite and > 0 and no two differ by more than SPACING_MAX_RATIO. */
export function spacingIsValid(spacing: readonly number[]): boolean {
  if (spacing.length !== 3 || !spacing.every((s) => Number.isFinite(s) && s > 0 && s <= 1e300)) return false;
  return Math.max(...spacing) <= Math.min(...spacing) * SPACING_MAX_RATIO;
}

export function voxelSizes(dims: readonly [number, number, number], spacing?: Spacing): Vec3 {
  const s = spacing ?? [1, 1, 1];
  const smin = Math.min(s[0], s[1], s[2]);
  const r: Vec3 = [s[0] / smin, s[1] / smin, s[2] / smin];
  const lmax = Math.max(dims[0] * r[0], dims[1] * r[1], dims[2] * r[2]);
  return [(2 * r[0]) / lmax, (2 * r[1]) / lmax, (2 * r[2]) / lmax];
}

/** Half extents of the grid's box in world units. */
export function boxHalf(dims: readonly [number, number, number], spacing?: Spacing): Vec3 {
  const h = voxelSizes(dims, spacing);
  return [(dims[0] * h[0]) / 2, (dims[1] * h[1]) / 2, (dims[2] * h[2]) / 2];
}

/**
 * The world box of inclusive voxel bounds [i0, j0, k0, i1, j1, k1] (formats/grid.ts
 * voxelBounds), each side moved out by `grow` voxels and clipped to the grid's box: grow 0 is the
 * voxels' own faces (the camera framing); the renderer skips to grow 0.5, out to the
 * neighbouring voxels' centres, as far as trilinear sampling carries a density.
 */
export function worldBox(bounds: readonly number[], dims: readonly [number, number, number], spacing?: Spacing,
  grow = 0): { min: Vec3; max: Vec3 } {
  const h = voxelSizes(dims, spacing);
  const lo = (a: number) => Math.max(-dims[a] * h[a] / 2, (bounds[a] - grow) * h[a] - dims[a] * h[a] / 2);
  const hi = (a: number) => Math.min(dims[a] * h[a] / 2, (bounds[a + 3] + 1 + grow) * h[a] - dims[a] * h[a] / 2);
  return { min: [lo(0), lo(1), lo(2)], max: [hi(0), hi(1), hi(2)] };
}

/**
 * The spacing the core and the renderer get: the file's spacing with the vertical axis (the
 * view's up axis) stretched by `exaggeration`. Spacing the core would refuse (NaN, 0, ratios
 * over 1e6) falls back to cubic voxels: a file's odd header must not stop the view.
 */
export function displaySpacing(spacing: readonly number[] | undefined, up: 'y' | 'z', exaggeration = 1): Vec3 {
  const s: Vec3 = spacing && spacing.length === 3 ? [spacing[0], spacing[1], spacing[2]] : [1, 1, 1];
  s[up === 'y' ? 1 : 2] *= exaggeration;
  return spacingIsValid(s) ? s : [1, 1, 1];
}
