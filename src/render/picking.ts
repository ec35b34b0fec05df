// Where a pixel's ray meets the ground of the grid's box (the plane at the bottom along the up
// axis): the renderer's own camera convention (shaders.ts RAY_SETUP: horizontal fov).
import { basis, type Camera, type Vec3 } from './camera.js';

/** The ground point under canvas pixel (px, py) (CSS pixels from the top left of a w x h
 * canvas), as fractions (0..1) of the box along the two horizontal axes; null when the ray
 * misses the ground or leaves the box's footprint. */
export function groundFraction(cam: Camera, px: number, py: number, w: number, h: number, boxHalf: Vec3, upAxis: 1 | 2): [number, number] | null {
  const b = basis(cam);
  const tanHalf = Math.tan((cam.fovDeg * Math.PI) / 360);
  const sx = (2 * (px + 0.5) / w - 1) * tanHalf, sy = (1 - 2 * (py + 0.5) / h) * tanHalf * (h / w);
  const dir = [0, 1, 2].map((i) => b.forward[i] + sx * b.right[i] + sy * b.up[i]) as Vec3;
  const ground = -boxHalf[upAxis];
  if (Math.abs(dir[upAxis]) < 1e-12) return null;
  const t = (ground - cam.eye[upAxis]) / dir[upAxis];
  if (!(t > 0)) return null;
  const [a0, a1] = upAxis === 2 ? [0, 1] : [0, 2];
  const f0 = (cam.eye[a0] + t * dir[a0] + boxHalf[a0]) / (2 * boxHalf[a0]);
  const f1 = (cam.eye[a1] + t * dir[a1] + boxHalf[a1]) / (2 * boxHalf[a1]);
  return f0 >= 0 && f0 <= 1 && f1 >= 0 && f1 <= 1 ? [f0, f1] : null;
}
