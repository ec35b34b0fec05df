// Flashes (point lights besides the main light, src/scene/flashes.ts) in the physical shaders
// (SCATTER_GLSL in src/render/shaders.ts: per sample, besides the main light's E P(T) and the
// ambient A T^q, I_k / max(r_k^2, 1e-4) P(T_k) for each flash, times albedo; T_k from the RGBA16F
// texture packFlashT builds). The independent check is the linearity of light: the medium's
// extinction, and so every weight Tv (1 - exp(-dtau)) of a sample along a ray, does not depend on
// the lights, so the radiance of the sun and a flash together is the sum of the radiance of each
// alone. The CPU reference (Core.renderPhysical, wasm/render.c) knows only one light: it draws
// the sun (with the ambient and the background) and, separately, a point light at the flash
// with the flash's intensity (no ambient, black background); the two linear images are summed
// and tone-mapped with the shader's operator (toneMapRgb8). Both sides sample the same half-float
// density and T (quantizeHalf here; packRG16F and packFlashT in the page).
//   (a) one flash in front of the gap between two blobs, the sun above: VolumeRenderer vs sun +
//       flash on the CPU. Bound: MIN_PSNR_DB = 60, the physical reference tests' bound
//       (reference.test.mjs). Measured: exact (all 57600 channel values equal) to 95.7 dB (1
//       value off by 1) in SwiftShader. The flash is a large part of the image: over the cloud
//       within 25 px of it the image changes by 61.7 levels on average (bound: > 30), and the
//       GPU image scores 20.5 dB against the sun-only reference. Wrong flash terms on the CPU
//       side (what a faulty shader would draw) score far under the bound (asserted < 50 dB):
//       intensity +10% 44.7 dB, single scattering instead of the octave sum 23.7, unshadowed
//       (T = 1) 31.2, the sun's T instead of the flash's 30.2, the flash a voxel off in x 39.6.
//       flashes [] gives the sun-only reference (95.7 dB).
//   (b) three flashes, each with its own T channel (R, G, B): VolumeRenderer vs sun + three point
//       lights on the CPU, same bound (measured 95.7 dB / exact); the T channels rotated (each
//       flash lit through another's T) 37.4 dB and the third flash left out 36.6 dB (asserted
//       < 50 dB).
//   (c) SceneRenderer with the field split into an atlas of its two clouds (buildAtlas with the
//       same flashT) vs VolumeRenderer, both with the flash: the same image up to rounding, max
//       2/255 per channel (scene.test.mjs case (a)'s bound; measured max 1, as without the
//       flash); the scene's flash is not vacuous (mean change 61.7 levels near it, bound > 30).
//       A flash right at a cloud's edge (r^2 ~ 0.003) made the 1/r^2 gradient amplify the two
//       shaders' float rounding to 2/255 on 3 values; the flash here sits 4 voxels off the
//       clouds.
// The light is white at intensity 1: the shaders scale the flashes by the view's light colour
// and intensity too (C * uLightColor), as renderPhysical's point light is scaled.
// Canvases are 160 x 120 (SwiftShader is slow). CLOUDVIEW_FLASH_OUT=DIR keeps every image (a
// failed check keeps its images in a new temporary folder either way).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { skipNoChromium, psnr, flipToRgb } from './util.mjs';
import { scenePage, drawFrames, project } from './scene-page.mjs';
import { startPhysical, blobs, cpuPhysicalLinear, imageKeeper } from './physical-page.mjs';

const W = 160, H = 120;
const MIN_PSNR_DB = 60;
const MAX_SAME = 2;
const SIGMA_T = 20;

const toRgb = (data) => flipToRgb({ w: W, h: H, data });
const keep = imageKeeper('CLOUDVIEW_FLASH_OUT', 'cloudview-flash-', W, H);

/**
 * Draws in the page's canvas (scene-page.mjs's drawFrames): spec { kind: 'single', dims, texels,
 * flashT? } (VolumeRenderer, setVolume's flashT) or { kind: 'scene', dims, atlas: { dims, tiles,
 * texels, flashT? } } (SceneRenderer, no placements: the field's own clouds). One image (RGBA,
 * bottom-up) per params.
 */
async function draw(page, spec, camera, paramsList) {
  const frames = await drawFrames(page, { placements: [], ...spec }, paramsList.map((params) => ({ camera, params })));
  assert.deepEqual(page.errors, [], 'no page errors');
  return frames.map((f) => f.data);
}

describe('flashes: point lights besides the main light', { skip: skipNoChromium }, () => {
  let env, c, mod, page;
  before(async () => {
    ({ c, mod } = env = await startPhysical(['texture', 'tonemap', 'atlas', 'clouds']));
    page = await scenePage(env.b, env.base, W, H);
  });
  after(async () => {
    await page?.context().close();
    await env?.close();
  });

  // Two blobs in a 32 x 24 x 24 box (voxel h = 2/32; x in [-1, 1], y and z in [-0.75, 0.75]),
  // two empty voxels apart (16 and 17), so that they are two clouds that never share a
  // trilinear cell.
  const D = [32, 24, 24], n = D[0] * D[1] * D[2], h = 2 / 32;
  const rho = blobs(D, [[9, 12, 12, 7], [23.5, 12, 12.5, 6]]);
  const world = ([i, j, k]) => [(i + 0.5) * h - 1, (j + 0.5) * h - 0.75, (k + 0.5) * h - 0.75];
  const sun = { kind: 'directional', xyz: [0.3, 0.2, 1] };
  // In front of the gap between the blobs (8 voxels toward the camera), 4 to 5 voxels off either surface.
  const flash = { xyz: world([16.5, 4, 11]), intensity: 2 };
  const camera = { eye: [0.35, -2.3, 0.7], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 50 };
  const medium = { light: sun, sigmaT: SIGMA_T, albedo: 0.9, g: 0.6, irradiance: 3, ms: true, octaves: 4, ambient: 0.15 };
  const params = { slices: 120, lod: 0, jitter: 0.5, lightColor: [1, 1, 1], lightIntensity: 1,
    background: [0.25, 0.35, 0.55], medium, exposure: 1.2, impostors: false };

  const shade = (light) => c.shadePhysical(rho, D, light, SIGMA_T).transmittance;
  const pointAt = (f) => ({ kind: 'point', xyz: f.xyz });

  /** Linear radiance of one light on the CPU (renderPhysical: one light only). */
  const cpuLinear = (T, medium, background) => cpuPhysicalLinear(c, rho, T, D, camera, params, W, H, { medium, background });
  /** The sun with the ambient and the background, plus each flash as a point light alone. */
  function cpuSum(Tsun, flashes) {
    const sum = Float32Array.from(cpuLinear(Tsun, medium, params.background));
    for (const { f, T, med } of flashes) {
      const one = cpuLinear(T, { ...medium, light: pointAt(f), intensity: f.intensity, ambient: 0, ...med }, [0, 0, 0]);
      for (let i = 0; i < sum.length; i++) sum[i] += one[i];
    }
    return mod.tonemap.toneMapRgb8(sum, params.exposure);
  }

  /** Mean over RGB of |a - b| on the cloud's pixels within `radius` of (cx, cy) (rows from the
   * top): those of `b` whose colour is more than 10 levels off the corner's (the background). */
  function meanNear(a, b, [cx, cy], radius) {
    let s = 0, m = 0;
    for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) {
      const o = 3 * (y * W + x);
      if (Math.hypot(x - cx, y - cy) > radius || Math.max(...[0, 1, 2].map((k) => Math.abs(b[o + k] - b[k]))) <= 10) continue;
      for (let k = 0; k < 3; k++) s += Math.abs(a[o + k] - b[o + k]);
      m += 3;
    }
    assert.ok(m > 3 * 300, `${m / 3} cloud pixels near the flash`);
    return s / m;
  }

  test('(a) one flash: VolumeRenderer = sun + point light on the CPU (linearity of light)', async (t) => {
    const Tsun = shade(sun), Tf = shade(pointAt(flash));
    const texels = Array.from(mod.texture.packRG16F(rho, Tsun));
    const flashT = Array.from(mod.texture.packFlashT([Tf], n));
    const [withFlash, noFlash] = (await draw(page, { kind: 'single', dims: D, texels, flashT }, camera,
      [{ ...params, flashes: [flash] }, { ...params, flashes: [] }])).map(toRgb);
    const cpu = cpuSum(Tsun, [{ f: flash, T: Tf }]);
    const sunOnly = cpuSum(Tsun, []);
    const r = psnr(withFlash, cpu);
    t.diagnostic(`sun + flash: PSNR ${r.db.toFixed(1)} dB, ${r.off} of ${withFlash.length} channel values differ, max |diff| ${r.max}`);

    // The flash is a large part of the image: near it the image changes by a lot.
    const at = project(camera, flash.xyz, W, H);
    const near = meanNear(withFlash, noFlash, at, 25);
    const rOff = psnr(noFlash, sunOnly);
    const rMissing = psnr(withFlash, sunOnly);
    t.diagnostic(`flash at pixel ${at.map(Math.round)}: mean |with - without| within 25 px ${near.toFixed(1)} levels; `
      + `no flash vs the sun-only reference ${rOff.db.toFixed(1)} dB; with the flash vs the sun-only reference ${rMissing.db.toFixed(1)} dB`);

    // Wrong flash terms on the CPU side (what a faulty shader would draw) score far lower.
    const faults = {
      'no flash term': sunOnly,
      'intensity +10%': cpuSum(Tsun, [{ f: { ...flash, intensity: 1.1 * flash.intensity }, T: Tf }]),
      'single scattering (no octave sum)': cpuSum(Tsun, [{ f: flash, T: Tf, med: { ms: false } }]),
      'unshadowed (T = 1)': cpuSum(Tsun, [{ f: flash, T: new Float32Array(n).fill(1) }]),
      'the sun\'s T': cpuSum(Tsun, [{ f: flash, T: Tsun }]),
      'a voxel away (+x)': cpuSum(Tsun, [{ f: { ...flash, xyz: [flash.xyz[0] + h, flash.xyz[1], flash.xyz[2]] }, T: Tf }]),
    };
    const scores = Object.fromEntries(Object.entries(faults).map(([k, img]) => [k, psnr(withFlash, img).db]));
    t.diagnostic(`against faulty references: ${Object.entries(scores).map(([k, v]) => `${k} ${v.toFixed(1)} dB`).join(', ')}`);

    keep(t, 'flash-one', { gpu: withFlash, cpu, gpuNoFlash: noFlash, cpuSunOnly: sunOnly },
      !(r.db >= MIN_PSNR_DB) || !(near > 30) || Object.values(scores).some((v) => !(v < MIN_PSNR_DB - 10)));
    assert.ok(r.db >= MIN_PSNR_DB, `sun + flash: PSNR ${r.db.toFixed(2)} dB < ${MIN_PSNR_DB} dB`);
    assert.ok(rOff.db >= MIN_PSNR_DB, `flashes [] is the sun alone: PSNR ${rOff.db.toFixed(2)} dB`);
    assert.ok(near > 30, `the flash brightens its surroundings: mean change ${near.toFixed(1)} levels within 25 px`);
    for (const [k, v] of Object.entries(scores)) assert.ok(v < MIN_PSNR_DB - 10, `the check tells a faulty flash (${k}) apart: ${v.toFixed(1)} dB`);
  });

  test('(b) three flashes, one T channel each: VolumeRenderer = sun + three point lights on the CPU', async (t) => {
    const flashes = [
      flash,
      { xyz: world([5, 2, 8]), intensity: 0.5 }, // in front of the left blob, low
      { xyz: world([29, 5, 18]), intensity: 0.6 }, // in front of the right blob, high
    ];
    const Ts = flashes.map((f) => shade(pointAt(f)));
    const Tsun = shade(sun);
    const texels = Array.from(mod.texture.packRG16F(rho, Tsun));
    const [gpu] = (await draw(page, { kind: 'single', dims: D, texels, flashT: Array.from(mod.texture.packFlashT(Ts, n)) }, camera,
      [{ ...params, flashes }])).map(toRgb);
    const cpu = cpuSum(Tsun, flashes.map((f, i) => ({ f, T: Ts[i] })));
    const r = psnr(gpu, cpu);
    // Each flash's T in another flash's channel: what a shader reading the wrong channel draws.
    const rotated = cpuSum(Tsun, flashes.map((f, i) => ({ f, T: Ts[(i + 1) % 3] })));
    const rRot = psnr(gpu, rotated);
    const twoOnly = psnr(gpu, cpuSum(Tsun, flashes.slice(0, 2).map((f, i) => ({ f, T: Ts[i] }))));
    t.diagnostic(`sun + three flashes: PSNR ${r.db.toFixed(1)} dB, ${r.off} channel values differ, max |diff| ${r.max}; `
      + `against the T channels rotated ${rRot.db.toFixed(1)} dB, against the first two flashes only ${twoOnly.db.toFixed(1)} dB`);
    keep(t, 'flash-three', { gpu, cpu, rotated }, !(r.db >= MIN_PSNR_DB) || !(rRot.db < MIN_PSNR_DB - 10));
    assert.ok(r.db >= MIN_PSNR_DB, `sun + three flashes: PSNR ${r.db.toFixed(2)} dB < ${MIN_PSNR_DB} dB`);
    assert.ok(rRot.db < MIN_PSNR_DB - 10, `the T channels matter: ${rRot.db.toFixed(1)} dB with them rotated`);
    assert.ok(twoOnly.db < MIN_PSNR_DB - 10, `the third flash matters: ${twoOnly.db.toFixed(1)} dB without it`);
  });

  test('(c) SceneRenderer, the field split into its clouds with the same flashT = VolumeRenderer, both with the flash', async (t) => {
    const Tsun = shade(sun), Tf = shade(pointAt(flash));
    const texels = mod.texture.packRG16F(rho, Tsun), flashT = mod.texture.packFlashT([Tf], n);
    const lab = mod.clouds.labelClouds(c.exports, rho, D);
    assert.equal(lab.count, 2, 'two clouds');
    const split = mod.atlas.buildAtlas(texels, D, lab.clouds.map((cl) => ({ label: cl.label, bounds: cl.box })), lab.labels, 2048, flashT);
    assert.equal(split.tiles.length, 2);
    assert.equal(split.flashT?.length, 4 * split.dims[0] * split.dims[1] * split.dims[2], 'the atlas carries the flashes\' T');
    const atlas = { dims: split.dims, tiles: split.tiles, texels: Array.from(split.texels), flashT: Array.from(split.flashT) };
    const p1 = { ...params, flashes: [flash] }, p0 = { ...params, flashes: [] };
    const [single, singleNoFlash] = (await draw(page, { kind: 'single', dims: D, texels: Array.from(texels), flashT: Array.from(flashT) }, camera, [p1, p0])).map(toRgb);
    const [scene, sceneNoFlash] = (await draw(page, { kind: 'scene', dims: D, atlas }, camera, [p1, p0])).map(toRgb);
    const r = psnr(single, scene), rFlash = psnr(scene, sceneNoFlash), r0 = psnr(singleNoFlash, sceneNoFlash);
    const near = meanNear(scene, sceneNoFlash, project(camera, flash.xyz, W, H), 25);
    t.diagnostic(`scene vs single, with the flash: max |diff| ${r.max}/255, ${r.off} channel values differ (${r.db.toFixed(1)} dB); `
      + `without it: max |diff| ${r0.max}/255, ${r0.off} differ; scene with vs without the flash: max |diff| ${rFlash.max}, `
      + `mean over the cloud within 25 px of it ${near.toFixed(1)}`);
    keep(t, 'flash-scene', { single, scene, sceneNoFlash, singleNoFlash }, r.max > MAX_SAME || !(near > 30));
    assert.ok(r.max <= MAX_SAME, `split scene vs whole field with the flash: max |diff| ${r.max}/255`);
    assert.ok(near > 30, `the scene draws the flash: mean change ${near.toFixed(1)} levels near it`);
  });
});
