// The physical path's uniforms, shared by the single-volume shader (renderer.ts) and the scene
// shader (scene-renderer.ts): the light, the medium, the octave table, the multiple-scattering
// beam, the exposure, and the sky with its ground.
import type { Program } from './gl-util.js';
import { MAX_OCTAVES } from './shaders.js';
import { fullMedium, msBeam, octaveTable, type Medium } from '../core/scene.js';
import type { Vec3 } from './camera.js';
import { MAX_FLASHES, type Flash } from '../scene/flashes.js';

export interface SkyParams {
  up: Vec3;
  /** Linear radiances of the sky at the zenith and at the horizon. */
  zenith: Vec3;
  horizon: Vec3;
  /** Ground albedo per channel (Lambertian), or null for no ground (the sky all round). */
  groundAlbedo: Vec3 | null;
}

/** Sets the medium's uniforms; msVolume: whether the multiple-scattering texture is bound (its
 * sampler's unit is the caller's). */
export function setMediumUniforms(gl: WebGL2RenderingContext, p: Program, medium: Medium, exposure: number, msVolume: boolean): void {
  const m = fullMedium(medium);
  const point = m.light.kind === 'point';
  const [x, y, z] = m.light.xyz;
  const len = Math.hypot(x, y, z) || 1;
  gl.uniform1i(p.uniform('uPointLight'), point ? 1 : 0);
  // A sun: the direction the light travels, -u.
  gl.uniform3fv(p.uniform('uLight'), point ? [x, y, z] : [-x / len, -y / len, -z / len]);
  gl.uniform1f(p.uniform('uPower'), point ? m.intensity : m.irradiance);
  gl.uniform1f(p.uniform('uSigmaT'), m.sigmaT);
  gl.uniform1f(p.uniform('uAlbedo'), m.albedo);
  gl.uniform1f(p.uniform('uAmbient'), m.ambient);
  gl.uniform1f(p.uniform('uAmbientExp'), m.ambientOcclusion);
  const t = octaveTable(m);
  const pad = (a: number[]) => Float32Array.from({ length: MAX_OCTAVES }, (_, i) => a[i] ?? 0);
  gl.uniform1i(p.uniform('uOctaves'), t.weight.length);
  gl.uniform1fv(p.uniform('uOctW'), pad(t.weight));
  gl.uniform1fv(p.uniform('uOctE'), pad(t.exponent));
  gl.uniform1fv(p.uniform('uOctK1'), pad(t.k1));
  gl.uniform1fv(p.uniform('uOctK2'), pad(t.k2));
  gl.uniform1fv(p.uniform('uOctK3'), pad(t.k3));
  gl.uniform1f(p.uniform('uExposure'), exposure);
  gl.uniform1i(p.uniform('uMsVolume'), msVolume ? 1 : 0);
  const b = msBeam(m.albedo, m.g);
  gl.uniform1f(p.uniform('uBeamExp'), b.exponent);
  gl.uniform1f(p.uniform('uBeamK1'), b.k1);
  gl.uniform1f(p.uniform('uBeamK2'), b.k2);
  gl.uniform1f(p.uniform('uBeamK3'), b.k3);
}

/** The light shafts' haze: a layer from the ground up to `top` (world units, the clouds' base)
 * of vertical optical depth `depth` (0: none), marched out to `reach` from the eye. */
export interface HazeLayer { depth: number; top: number; reach: number }

/** The sky and ground uniforms; groundLevel: the ground's height along sky.up (world units). */
export function setSkyUniforms(gl: WebGL2RenderingContext, p: Program, sky: SkyParams | undefined, groundLevel: number,
  haze?: HazeLayer): void {
  gl.uniform1i(p.uniform('uSky'), sky ? 1 : 0);
  gl.uniform1f(p.uniform('uHaze'), sky && haze && haze.top > 0 ? haze.depth / haze.top : 0);
  if (haze) {
    gl.uniform1f(p.uniform('uHazeTop'), haze.top);
    gl.uniform1f(p.uniform('uHazeReach'), haze.reach);
  }
  if (!sky) return;
  gl.uniform3fv(p.uniform('uSkyUp'), sky.up);
  gl.uniform3fv(p.uniform('uSkyZenith'), sky.zenith);
  gl.uniform3fv(p.uniform('uSkyHorizon'), sky.horizon);
  gl.uniform1i(p.uniform('uHasGround'), sky.groundAlbedo ? 1 : 0);
  gl.uniform3fv(p.uniform('uGround'), (sky.groundAlbedo ?? [0, 0, 0]).map((a) => a / Math.PI));
  gl.uniform1f(p.uniform('uGroundLevel'), groundLevel);
}

/** The flashes' uniforms (point lights besides the main one); count 0 when their T is not there. */
export function setFlashUniforms(gl: WebGL2RenderingContext, p: Program, flashes: readonly Flash[] | undefined, haveT: boolean): void {
  const list = haveT ? (flashes ?? []).slice(0, MAX_FLASHES) : [];
  gl.uniform1i(p.uniform('uFlashes'), list.length);
  if (!list.length) return;
  const pos = new Float32Array(3 * MAX_FLASHES), power = new Float32Array(MAX_FLASHES);
  list.forEach((f, i) => { pos.set(f.xyz, 3 * i); power[i] = f.intensity; });
  gl.uniform3fv(p.uniform('uFlashPos'), pos);
  gl.uniform1fv(p.uniform('uFlashPower'), power);
}

/** The haze layer under clouds whose base is `base` (along axis `up`) in a field of half
 * extents `half` (world units, centred on the origin; its bottom is the ground): up to the
 * base, marched out to twice the field's diagonal. */
export function hazeLayer(depth: number, half: Vec3, up: 0 | 1 | 2, base: number): HazeLayer {
  return { depth, top: Math.max(0, base + half[up]), reach: 4 * Math.hypot(half[0], half[1], half[2]) };
}

/** The up axis of a sky's up vector (0, 1 or 2). */
export function upAxisIndex(up: Vec3): 0 | 1 | 2 {
  return up[0] !== 0 ? 0 : up[1] !== 0 ? 1 : 2;
}
