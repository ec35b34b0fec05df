// How many slices (ray samples across the box diagonal) to draw, and which texture level.

export type SlicePolicy = 'thesis' | 'auto' | 'manual';
export const SLICE_POLICIES: readonly SlicePolicy[] = ['thesis', 'auto', 'manual'];

/** The thesis rule (section 5.1): multiples of 10, from 200 close up to 20 far away, by the
 * camera's distance to the cloud centre (here 200 at distance 2, 20 from distance 20 on). */
export function thesisSlices(distance: number): number {
  const n = 10 * Math.round(40 / Math.max(distance, 1e-6));
  return Math.min(200, Math.max(20, n));
}

/** World size of one pixel at a distance, for a horizontal field of view. */
export function pixelFootprint(distance: number, fovDeg: number, widthPx: number): number {
  return (2 * distance * Math.tan((fovDeg * Math.PI) / 360)) / Math.max(1, widthPx);
}

/** Most slices auto picks for cubic voxels, and for uneven ones (a forecast grid's thin levels:
 * a ray crosses few of its voxels, so the loop inside the slab stays short). */
export const AUTO_MAX_SLICES = 400;
export const AUTO_MAX_SLICES_UNEVEN = 2000;

/** From the voxels a ray crosses on screen: one sample per (smallest) voxel, or per pixel
 * footprint when a voxel covers less than a pixel, across the box diagonal; 20..400, or up to
 * 2000 when the voxels are uneven. `voxel`: the world voxel sizes (cubic when omitted). This is
 * the lattice step; each ray then shortens it to cross at most about one voxel per step along
 * any axis (rayStep in shaders.ts), which resolves thin levels that a footprint-sized step
 * would skip over (docs/sampling.md). */
export function autoSlices(dims: readonly number[], distance: number, fovDeg: number, widthPx: number,
  voxel?: readonly number[]): number {
  const cubic = 2 / Math.max(...dims);
  const h = voxel ?? [cubic, cubic, cubic];
  const diagonal = Math.hypot(dims[0] * h[0], dims[1] * h[1], dims[2] * h[2]);
  const hmin = Math.min(h[0], h[1], h[2]);
  const step = Math.max(hmin, pixelFootprint(distance, fovDeg, widthPx));
  const uneven = Math.max(h[0], h[1], h[2]) > 1.5 * hmin;
  return Math.min(uneven ? AUTO_MAX_SLICES_UNEVEN : AUTO_MAX_SLICES, Math.max(20, Math.ceil(diagonal / step)));
}

export interface SliceChoice { slices: number; lod: 0 | 1 }

/** The slice count and texture level for a view. Level 1 (half resolution) when the thesis
 * rule is down to 50 slices or fewer, or (auto) when a voxel covers under half a pixel along
 * every axis: level 1 halves all three axes, so the largest voxel decides (a forecast grid's
 * ~100 m levels under 10 km columns are thin, but its columns span pixels; halving would blur
 * the columns and halve the already few levels). For cubic voxels the two are the same. */
export function chooseSlices(policy: SlicePolicy, manual: number, dims: readonly number[], distance: number,
  fovDeg: number, widthPx: number, lodAllowed: boolean, voxel?: readonly number[]): SliceChoice {
  let slices: number;
  let far: boolean;
  if (policy === 'thesis') {
    slices = thesisSlices(distance);
    far = slices <= 50;
  } else if (policy === 'auto') {
    slices = autoSlices(dims, distance, fovDeg, widthPx, voxel);
    far = (voxel ? Math.max(...voxel) : 2 / Math.max(...dims)) < 0.5 * pixelFootprint(distance, fovDeg, widthPx);
  } else {
    slices = Math.min(4000, Math.max(1, Math.round(manual)));
    far = false;
  }
  return { slices, lod: lodAllowed && far && Math.min(...dims) >= 2 ? 1 : 0 };
}
