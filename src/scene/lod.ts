// Level of detail per instance, each frame: the march's step grows with the instance's distance
// (about one sample per pixel footprint, as the nearest instance gets), and an instance whose
// bounding sphere covers fewer than `pixels` pixels of radius is drawn from an impostor, an
// image of it captured from the eye on a quad through its centre facing the eye, captured again
// when the direction from the eye to the centre has turned by more than maxDeg or the distance
// has changed by more than maxDistanceRatio (benchmarks: impostor error against those).
import type { Vec3 } from '../core/voxel-size.js';
import type { Camera } from '../render/camera.js';
import type { Instance } from './instances.js';

export interface ImpostorOptions {
  /** An instance whose projected radius is under this many pixels gets an impostor. */
  pixels: number;
  /** Capture again when the view direction to the centre has turned by more than this (degrees). */
  maxDeg: number;
  /** ... or when the distance has grown or shrunk by more than this factor. */
  maxDistanceRatio: number;
  /** Most impostors captured in one frame (the rest are marched until their turn). */
  maxCapturesPerFrame: number;
}

export const IMPOSTOR_DEFAULTS: ImpostorOptions = { pixels: 48, maxDeg: 2, maxDistanceRatio: 1.1, maxCapturesPerFrame: 8 };
/** The step multiplier's cap: a far cloud is still sampled at least every 8 lattice steps. */
export const MAX_STEP_SCALE = 8;

/** What an impostor image was captured from: the eye, and the quad (centre, radius, its normal
 * from the eye toward the centre, and its right and up axes); layer: its image's layer. */
export interface ImpostorView {
  eye: Vec3;
  centre: Vec3;
  radius: number;
  normal: Vec3;
  right: Vec3;
  up: Vec3;
  layer: number;
}

const sub = (a: readonly number[], b: readonly number[]): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const norm = (a: Vec3): Vec3 => { const l = Math.hypot(...a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** Per instance: the step multiplier, the atlas level (1, half resolution, where the field's
 * largest world voxel `voxel` times the copy's scale is under half a pixel at the instance's
 * nearest point, as chooseSlices decides for one volume; levels: how many the atlas has), and
 * whether it wants an impostor (options null: never). */
export function chooseDraws(instances: readonly Instance[], camera: Camera, widthPx: number, options: ImpostorOptions | null,
  voxel = 0, levels = 1): { stepScale: number; impostor: boolean; level: 0 | 1 }[] {
  const tanHalf = Math.tan((camera.fovDeg * Math.PI) / 360);
  const dist = instances.map((inst) => Math.hypot(...sub(inst.centre, camera.eye)));
  // The nearest instance's surface sets the base step (uStep is for it).
  const near = Math.max(1e-3, Math.min(...instances.map((inst, i) => Math.max(dist[i] - inst.radius, inst.radius * 0.1))));
  return instances.map((inst, i) => {
    const d = dist[i];
    const surface = Math.max(d - inst.radius, inst.radius * 0.1);
    const stepScale = inst.scale * Math.min(MAX_STEP_SCALE, Math.max(1, surface / near));
    const px = (inst.radius / (d * tanHalf)) * (widthPx / 2);
    const impostor = options !== null && d > 2 * inst.radius && px < options.pixels;
    const footprint = (2 * surface * tanHalf) / Math.max(1, widthPx);
    const level: 0 | 1 = levels > 1 && voxel * inst.scale < 0.5 * footprint ? 1 : 0;
    return { stepScale, impostor, level };
  });
}

/** The quad an impostor of `inst` is captured on, seen from `eye`. */
export function impostorBasis(inst: Instance, eye: readonly number[], worldUp: readonly number[]): Omit<ImpostorView, 'layer'> {
  const normal = norm(sub(inst.centre, eye));
  let right = cross(normal, [worldUp[0], worldUp[1], worldUp[2]]);
  if (Math.hypot(...right) < 1e-6) right = cross(normal, Math.abs(normal[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
  right = norm(right);
  const up = cross(right, normal);
  return { eye: [eye[0], eye[1], eye[2]], centre: [...inst.centre], radius: inst.radius, normal, right, up };
}

/** Whether an impostor captured from view.eye is too far from what the camera now sees. */
export function impostorStale(view: ImpostorView, inst: Instance, camera: Camera, options: ImpostorOptions): boolean {
  const now = sub(inst.centre, camera.eye), then = sub(view.centre, view.eye);
  const dn = Math.hypot(...now), dt = Math.hypot(...then);
  const cos = (now[0] * then[0] + now[1] * then[1] + now[2] * then[2]) / (dn * dt || 1);
  const deg = (Math.acos(Math.min(1, Math.max(-1, cos))) * 180) / Math.PI;
  const ratio = dn > dt ? dn / dt : dt / dn;
  return deg > options.maxDeg || ratio > options.maxDistanceRatio || view.centre.some((c, a) => c !== inst.centre[a]);
}
