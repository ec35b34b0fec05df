// The cloud's shadow on the ground in the page's shader (PHYSICAL_FRAGMENT_SHADER's
// groundShadow, through VolumeRenderer, SwiftShader) against the CPU reference
// (cv_render_physical_sky, ground_shadow in wasm/render.c), as reference.test.mjs's physical
// tests do: the same half-float texels on both sides, the same tone map and 8-bit rounding, the
// same 60 dB PSNR bound. The scene: a flat slab of cloud (density 0.8, optical depth 1.2 straight
// down) high in a 32^3 box, its transmittance from Core.shadePhysical, seen from beside the box
// and below the slab, so the view sees the slab, the sky and the ground with the slab's shadow
// through the box's empty lower part. Then the light moves: with the sun overhead the ground under
// the slab is in shadow; tilted 30 degrees toward +x the shadow moves toward -x by the slab's
// height above the ground times tan 30 (1.25 * 0.577 = 0.72): the point under the slab is lit and
// one at x = -0.79 is shadowed. With the old unshadowed ground both of these fail.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { skipNoChromium, flipToRgb } from './util.mjs';
import { project as projectAt } from './scene-page.mjs';
import { startPhysical, cpuPhysical, drawOnce, checkPsnr } from './physical-page.mjs';

const MIN_PHYSICAL_PSNR_DB = 60; // reference.test.mjs's bound for the physical path
const W = 256, H = 192;
const N = 32;

/** The slab: density 0.8 in x, y in [-0.5, 0.5] (columns 8..23), z in [0.25, 0.5] (levels 20..23). */
function slab() {
  const rho = new Float32Array(N * N * N);
  for (let k = 20; k < 24; k++) for (let j = 8; j < 24; j++) for (let i = 8; i < 24; i++) rho[i + N * (j + N * k)] = 0.8;
  return rho;
}

/** The pixel (column, row from the top) that world point p falls on (cloudview.h's camera), rounded. */
const project = (camera, p) => projectAt(camera, p, W, H).map(Math.round);

/** Mean luminance-ish (R + G + B) of the 5 x 5 pixels around (x, y). */
function brightness(rgb, [x, y]) {
  let s = 0;
  for (let dy = -2; dy <= 2; dy++) for (let dx = -2; dx <= 2; dx++) {
    const o = 3 * ((y + dy) * W + x + dx);
    s += rgb[o] + rgb[o + 1] + rgb[o + 2];
  }
  return s / 25;
}

describe('the cloud\'s shadow on the ground: shader vs CPU reference', { skip: skipNoChromium }, () => {
  let env, c, mod;
  before(async () => { ({ c, mod } = env = await startPhysical(['texture'])); });
  after(async () => { await env?.close(); });

  const density = slab();
  const camera = { eye: [0.3, -3.0, 0.0], target: [-0.2, 0, -0.6], up: [0, 0, 1], fovDeg: 60 };
  const sky = { up: [0, 0, 1], zenith: [0.2, 0.35, 0.7], horizon: [0.6, 0.7, 0.8], groundAlbedo: [0.16, 0.16, 0.13] };
  const paramsFor = (light) => ({ slices: 100, lod: 0, jitter: 0.5, lightColor: [1, 0.95, 0.9], lightIntensity: 1,
    background: [0, 0, 0], exposure: 1.5, sky,
    medium: { light, sigmaT: 6, albedo: 0.9, g: 0.6, irradiance: 3, intensity: 3 * 2 * 2, ambient: 0.15 } });

  const gpuImage = async (T, params) =>
    flipToRgb(await drawOnce(env.b, env.base, W, H, [N, N, N], mod.texture.packRG16F(density, T), camera, params));
  const cpuImage = (T, params) =>
    cpuPhysical(c, density, T, [N, N, N], camera, params, W, H, { sky: { ...params.sky, groundLevel: -1 } }); // the box's bottom along z

  /** Shades, draws on both sides, compares; returns the GPU image and the parameters. */
  async function both(t, name, light) {
    const params = paramsFor(light);
    const T = c.shadePhysical(density, [N, N, N], light, params.medium.sigmaT).transmittance;
    const gpu = await gpuImage(T, params);
    checkPsnr(t, name, gpu, cpuImage(T, params), W, H, MIN_PHYSICAL_PSNR_DB);
    return { gpu, params };
  }

  const overhead = { kind: 'directional', xyz: [0, 0, 1] };
  const tilted = { kind: 'directional', xyz: [Math.sin(Math.PI / 6), 0, Math.cos(Math.PI / 6)] };
  const under = [0, 0, -1], moved = [-0.79, 0, -1]; // on the ground: under the slab, and 0.79 toward -x
  let imgOverhead, imgTilted;

  test('sun overhead: the shader equals the CPU reference; the ground under the slab is shadowed', async (t) => {
    imgOverhead = (await both(t, 'ground-shadow-overhead', overhead)).gpu;
    const a = brightness(imgOverhead, project(camera, under)), m = brightness(imgOverhead, project(camera, moved));
    t.diagnostic(`ground under the slab ${a.toFixed(1)}, at x = -0.79 ${m.toFixed(1)} (sum of 8-bit RGB)`);
    assert.ok(a < 0.8 * m, `the ground under the slab (${a}) is darker than beside it (${m})`);
  });

  test('sun 30 degrees toward +x: the shader equals the CPU reference; the shadow moves toward -x', async (t) => {
    imgTilted = (await both(t, 'ground-shadow-tilted', tilted)).gpu;
    assert.ok(imgOverhead, 'the overhead image');
    const pu = project(camera, under), pm = project(camera, moved);
    const du = brightness(imgTilted, pu) - brightness(imgOverhead, pu), dm = brightness(imgTilted, pm) - brightness(imgOverhead, pm);
    t.diagnostic(`tilting the sun: under the slab ${du.toFixed(1)}, at x = -0.79 ${dm.toFixed(1)} (change of the sum of 8-bit RGB)`);
    assert.ok(du > 20, `the ground under the slab gets lit (${du})`);
    assert.ok(dm < -20, `the ground at x = -0.79 falls into the shadow (${dm})`);
  });

  // A point light just above the slab: the ground below it is in the slab's shadow, darker than
  // the same view without any shadow (T = 1 everywhere: the ground as the old unshadowed code lit it).
  test('point light above the slab: the shader equals the CPU reference; the ground below is shadowed', async (t) => {
    const { gpu, params } = await both(t, 'ground-shadow-point', { kind: 'point', xyz: [0.2, 0.1, 0.9] });
    const p = project(camera, [0.2, 0.1, -1]);
    const lit = brightness(cpuImage(new Float32Array(N * N * N).fill(1), params), p), shadowed = brightness(gpu, p);
    t.diagnostic(`ground below the light ${shadowed.toFixed(1)}, unshadowed ${lit.toFixed(1)} (sum of 8-bit RGB)`);
    assert.ok(shadowed < 0.8 * lit, `the ground below the light (${shadowed}) is darker than unshadowed (${lit})`);
  });
});
