// Screen tiles: for each TILE_PX x TILE_PX block of pixels, the instances whose boxes can cover
// it (their projected corners' rectangle), nearest first, so that a pixel tests a few boxes, not
// all of them. A box that reaches behind the eye's near plane covers every tile.
import type { Camera } from '../render/camera.js';
import { basis } from '../render/camera.js';
import type { Instance } from './instances.js';

export const TILE_PX = 32;
/** Most instances a tile lists (the nearest; one more float holds the count). A tile with more
 * loses its farthest, which the nearer ones cover in a sky seen from the ground or above. */
export const TILE_MAX = 31;
/** Floats per tile in the tile texture (RGBA32F: TILE_FLOATS / 4 texels per tile row). */
export const TILE_FLOATS = TILE_MAX + 1;

export interface TileGrid {
  columns: number;
  rows: number;
  /** Per tile: the count, then that many instance indices (as floats), TILE_FLOATS per tile. */
  data: Float32Array;
  /** Tiles that had to drop instances. */
  overflowed: number;
}

/** The instances each screen tile of a width x height view lists. */
export function binTiles(instances: readonly Instance[], camera: Camera, width: number, height: number): TileGrid {
  const columns = Math.max(1, Math.ceil(width / TILE_PX)), rows = Math.max(1, Math.ceil(height / TILE_PX));
  const b = basis(camera);
  const tanX = Math.tan((camera.fovDeg * Math.PI) / 360), tanY = tanX * height / width;
  const lists: { i: number; d: number }[][] = Array.from({ length: columns * rows }, () => []);
  instances.forEach((inst, i) => {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity, behind = false;
    for (let c = 0; c < 8; c++) {
      const p = [c & 1 ? inst.max[0] : inst.min[0], c & 2 ? inst.max[1] : inst.min[1], c & 4 ? inst.max[2] : inst.min[2]];
      const v = [p[0] - camera.eye[0], p[1] - camera.eye[1], p[2] - camera.eye[2]];
      const z = v[0] * b.forward[0] + v[1] * b.forward[1] + v[2] * b.forward[2];
      if (z <= 1e-6) { behind = true; break; }
      const sx = (v[0] * b.right[0] + v[1] * b.right[1] + v[2] * b.right[2]) / (z * tanX);
      const sy = (v[0] * b.up[0] + v[1] * b.up[1] + v[2] * b.up[2]) / (z * tanY);
      x0 = Math.min(x0, sx); x1 = Math.max(x1, sx); y0 = Math.min(y0, sy); y1 = Math.max(y1, sy);
    }
    // Pixels: x = (s + 1) / 2 * width (gl_FragCoord, rows from the bottom).
    const c0 = behind ? 0 : Math.floor(((x0 + 1) / 2 * width) / TILE_PX), c1 = behind ? columns - 1 : Math.floor(((x1 + 1) / 2 * width) / TILE_PX);
    const r0 = behind ? 0 : Math.floor(((y0 + 1) / 2 * height) / TILE_PX), r1 = behind ? rows - 1 : Math.floor(((y1 + 1) / 2 * height) / TILE_PX);
    const d = Math.hypot(inst.centre[0] - camera.eye[0], inst.centre[1] - camera.eye[1], inst.centre[2] - camera.eye[2]) - inst.radius;
    for (let r = Math.max(0, r0); r <= Math.min(rows - 1, r1); r++) {
      for (let c = Math.max(0, c0); c <= Math.min(columns - 1, c1); c++) lists[r * columns + c].push({ i, d });
    }
  });
  const data = new Float32Array(columns * rows * TILE_FLOATS);
  let overflowed = 0;
  lists.forEach((list, t) => {
    if (list.length > TILE_MAX) {
      overflowed++;
      list.sort((a, b) => a.d - b.d);
      list.length = TILE_MAX;
    }
    // Kept in instance order: the ground's shadow groups a copy's instances together.
    list.sort((a, b) => a.i - b.i);
    data[t * TILE_FLOATS] = list.length;
    list.forEach((e, k) => { data[t * TILE_FLOATS + 1 + k] = e.i; });
  });
  return { columns, rows, data, overflowed };
}
