// A free camera: orbit, zoom and pan around a target, or fly (move the eye and look around),
// never locked on the cloud's centre. Rays follow the CPU reference's convention.
export type Vec3 = [number, number, number];

export interface Camera {
  eye: Vec3;
  target: Vec3;
  up: Vec3;
  /** Horizontal field of view in degrees. */
  fovDeg: number;
}

export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const scale = (a: Vec3, s: number): Vec3 => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: Vec3, b: Vec3): Vec3 =>
  [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const length = (a: Vec3): number => Math.hypot(a[0], a[1], a[2]);
export const normalize = (a: Vec3): Vec3 => scale(a, 1 / (length(a) || 1));

/** A pinhole's rays as the full-screen shaders make them: pixel (x, y) looks along
 * forward + sx right + sy up, sx in [-tanHalf, tanHalf] across the width. */
export interface Rays { eye: Vec3; forward: Vec3; right: Vec3; up: Vec3; tanHalf: number }

/** The rays of a camera (fov across the width). */
export function cameraRays(cam: Camera): Rays {
  const b = basis(cam);
  return { eye: cam.eye, ...b, tanHalf: Math.tan((cam.fovDeg * Math.PI) / 360) };
}

/** forward F, right R = F x up, true up V = R x F (the CPU renderer's basis). */
export function basis(cam: Camera): { forward: Vec3; right: Vec3; up: Vec3 } {
  const forward = normalize(sub(cam.target, cam.eye));
  const right = normalize(cross(forward, cam.up));
  return { forward, right, up: cross(right, forward) };
}

/** Rotates v about the unit axis by angle (Rodrigues). */
export function rotate(v: Vec3, axis: Vec3, angle: number): Vec3 {
  const c = Math.cos(angle), s = Math.sin(angle);
  const k = normalize(axis);
  return add(add(scale(v, c), scale(cross(k, v), s)), scale(k, dot(k, v) * (1 - c)));
}

/** Orbits the eye around the target: yaw about the up axis, pitch about the right axis. */
export function orbit(cam: Camera, yaw: number, pitch: number): Camera {
  let offset = rotate(sub(cam.eye, cam.target), cam.up, yaw);
  const right = normalize(cross(normalize(scale(offset, -1)), cam.up));
  const pitched = rotate(offset, right, pitch);
  // Stop short of the poles so that the basis stays defined.
  if (Math.abs(dot(normalize(pitched), normalize(cam.up))) < 0.995) offset = pitched;
  return { ...cam, eye: add(cam.target, offset) };
}

/** Moves the eye toward (factor < 1) or away from the target. */
export function zoom(cam: Camera, factor: number, minDistance = 0.05, maxDistance = 500): Camera {
  const offset = sub(cam.eye, cam.target);
  const d = Math.min(maxDistance, Math.max(minDistance, length(offset) * factor));
  return { ...cam, eye: add(cam.target, scale(normalize(offset), d)) };
}

/** Slides eye and target together in the view plane (dx, dy in world units). */
export function pan(cam: Camera, dx: number, dy: number): Camera {
  const b = basis(cam);
  const move = add(scale(b.right, dx), scale(b.up, dy));
  return { ...cam, eye: add(cam.eye, move), target: add(cam.target, move) };
}

/** Flies: moves eye and target along the view's forward, right and world up axes. */
export function fly(cam: Camera, forward: number, right: number, upward: number): Camera {
  const b = basis(cam);
  const move = add(add(scale(b.forward, forward), scale(b.right, right)), scale(normalize(cam.up), upward));
  return { ...cam, eye: add(cam.eye, move), target: add(cam.target, move) };
}

/** Turns the view in place (the target moves around the eye). */
export function look(cam: Camera, yaw: number, pitch: number): Camera {
  const swapped = orbit({ ...cam, eye: cam.target, target: cam.eye }, yaw, pitch);
  return { ...cam, target: swapped.eye };
}

export function distance(cam: Camera, point: Vec3 = [0, 0, 0]): number {
  return length(sub(cam.eye, point));
}
