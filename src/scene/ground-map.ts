// Where the clouds' shadows fall on the ground: the rectangle of the ground plane that holds the
// shadow of every instance's box along the light, which the scene renderer fills with the
// light's transmittance once per light (a map the ground reads with one texture fetch instead of
// testing every cloud per pixel).
import type { Light } from '../core/scene.js';
import type { Vec3 } from '../core/voxel-size.js';
import type { Instance } from './instances.js';

/** Texels per side of the ground's shadow map. */
export const GROUND_MAP_RES = 256;

export interface GroundRect {
  /** A corner of the rectangle on the ground, and its two sides (world units). */
  origin: Vec3;
  u: Vec3;
  v: Vec3;
}

/**
 * The rectangle (along the two horizontal axes) that holds every box's shadow on the ground at
 * height `groundLevel` along axis `up` (0, 1 or 2), or null when no light reaches the ground
 * from above (a sun at or below the horizon, a point light under the ground).
 */
export function groundRect(instances: readonly Instance[], light: Light, up: 0 | 1 | 2, groundLevel: number): GroundRect | null {
  const [a, b] = [0, 1, 2].filter((x) => x !== up) as [number, number];
  let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  for (const inst of instances) {
    for (let c = 0; c < 8; c++) {
      const p = [c & 1 ? inst.max[0] : inst.min[0], c & 2 ? inst.max[1] : inst.min[1], c & 4 ? inst.max[2] : inst.min[2]];
      const height = p[up] - groundLevel;
      if (height <= 0) { lo = [Math.min(lo[0], p[a]), Math.min(lo[1], p[b])]; hi = [Math.max(hi[0], p[a]), Math.max(hi[1], p[b])]; continue; }
      let q: number[];
      if (light.kind === 'directional') {
        const l = light.xyz;
        if (l[up] <= 1e-3 * Math.hypot(l[0], l[1], l[2])) return null;
        // Along the light's rays down to the ground.
        q = [p[a] - (l[a] * height) / l[up], p[b] - (l[b] * height) / l[up]];
      } else {
        const s = light.xyz, hs = s[up] - groundLevel;
        if (hs <= 0) return null;
        // A point at or above the light's height casts no shadow on the ground from it.
        if (height >= hs) continue;
        const k = hs / (hs - height);
        q = [s[a] + (p[a] - s[a]) * k, s[b] + (p[b] - s[b]) * k];
      }
      lo = [Math.min(lo[0], q[0]), Math.min(lo[1], q[1])];
      hi = [Math.max(hi[0], q[0]), Math.max(hi[1], q[1])];
    }
  }
  if (!(hi[0] >= lo[0] && hi[1] >= lo[1])) return null;
  // A texel's margin so that bilinear reads at the edge stay inside.
  const m = [(hi[0] - lo[0]) / GROUND_MAP_RES, (hi[1] - lo[1]) / GROUND_MAP_RES];
  const origin: Vec3 = [0, 0, 0], u: Vec3 = [0, 0, 0], v: Vec3 = [0, 0, 0];
  origin[a] = lo[0] - m[0]; origin[b] = lo[1] - m[1]; origin[up] = groundLevel;
  u[a] = hi[0] - lo[0] + 2 * m[0];
  v[b] = hi[1] - lo[1] + 2 * m[1];
  return { origin, u, v };
}
