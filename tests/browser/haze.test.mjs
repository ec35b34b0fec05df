// Light shafts (HAZE_GLSL, src/render/shaders.ts): a haze from the ground up to the clouds' base,
// lit by the main light through the clouds' shadow (shaftT), in the single-volume shader
// (VolumeRenderer: T where the ray toward the light enters the grid's box) and in the scene
// shader (SceneRenderer: the 256^2 ground map read where x's light ray meets the ground),
// SwiftShader. The scene: a flat slab (density 0.8, optical depth 1.2 straight down, T = 0.30
// under it) high in a 32 x 32 x 16 grid (voxel 1/16; the ground is the box's bottom, z = -0.5;
// the haze's top is the slab's box bottom, z = 0.156), the sky and the ground on, the camera low
// under the slab's side (0.45 above the ground) looking along +x across the slab's shadow column
// to the ground beyond it. Haze 0.3 (vertical optical depth; the page's slider goes to 0.5).
//
// The pixels compared are those whose rays end on the lit ground beyond the column (x in
// [0.9, 2]): with haze 0 all of them have the same colour (measured 380.0 of R + G + B in every
// set, and the same with T = 1 everywhere), so any difference between sets is the haze's. They
// are sorted by the ray's own path through the slab's shadow in the haze (computed here, ray by
// ray): `through` (at least 35% of the way in the overhead sun's shadow column, shrunk by a
// voxel) and `minusY` / `plusY` (nowhere in it, grown by a voxel). The shadow's own effect is
// isolated by the same field with T = 1 everywhere ("unshadowed": the haze all lit):
// darkening = unshadowed - shadowed, both with the haze, per set.
//   (a) haze absent and haze 0 give the same image, bit for bit (measured max |diff| 0), and the
//       CPU reference (Core.renderPhysical's sky path, which has no haze) within
//       ground-shadow.test.mjs's 60 dB PSNR (measured: identical, 0 of 57600 values differ).
//   (b) sun overhead: the haze brightens the beside sets (measured gain +28.5 of R + G + B over
//       haze 0; bound > 10) and brightens the through set less (measured +19.5, 9.1 less; bound:
//       at least 4 less). Of those 9.1, 8.3 is the shadow (darkening through 8.3, beside 0.00:
//       bounds >= 4 and <= 1); the other 0.8 is the beside rays' longer paths.
//   (c) the sun tilted 45 degrees toward +y: the dark shaft leans toward -y: the through set,
//       in shadow before, is lit (darkening 8.3 -> 0.00; bound <= 1) and the -y set falls into
//       the shadow (0.00 -> 8.2; bound >= 4); the +y set stays lit (0.00; bound <= 1). (Raw
//       brightness cannot show this alone: the tilt also dims the ground by cos 45 and, with
//       HG g = 0.7, gives the +y rays more forward scattering than the -y ones.)
//   (d) SceneRenderer with the field split into its one cloud draws the same haze: sun overhead,
//       max |diff| 1/255 with and without the haze (bound 2/255, scene.test.mjs's MAX_SAME); sun
//       tilted, 3/255 with the haze (bound 6/255) — without the haze the tilted ground's shadow
//       edge itself differs by 9/255: the single volume's groundShadow reads T at the ground point,
//       half a voxel under the bottom level's centres, where the texture clamps to that level
//       (so its shadow sits half a voxel, along the light's horizontal part, off the exact one),
//       the scene's map reads T where the light ray meets the tile's box; the haze veils that
//       edge. The mean over a pixel set differs by at most 0.03 (bound 2). The scene too draws
//       haze 0 as no haze, bit for bit.
//   (e) the same with the ground off (sky on): the scene's haze must still be shadowed (measured
//       darkening of the through set 5.9 in both; bound: the scene's at least half the single
//       volume's, and the means within 2). Up to 6f649cb it was not: SceneRenderer drew the ground
//       map only when sky.groundAlbedo was set, and the scene's shaftT returns 1 without the map,
//       so the shafts vanished (darkening 0 vs 5.9); 3df4ede draws the map for the haze too.
// CLOUDVIEW_HAZE_OUT=DIR keeps every image (a failed check keeps its images in a new temporary
// folder either way).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { skipNoChromium, psnr, flipToRgb, channelDiff } from './util.mjs';
import { scenePage, drawFrames } from './scene-page.mjs';
import { startPhysical, cpuPhysical, imageKeeper } from './physical-page.mjs';

const W = 160, H = 120;
const D = [32, 32, 16];
const VOXEL = 2 / 32;
const GROUND = -(D[2] * VOXEL) / 2; // -0.5
const SIGMA_T = 6;
const HAZE = 0.3;
const MIN_PHYSICAL_PSNR_DB = 60; // reference.test.mjs's and ground-shadow.test.mjs's bound
const MAX_SAME = 2; // scene.test.mjs: renderers that draw the same thing
const MAX_TILTED = 6; // (d), sun tilted: measured 3
/** Sum of 8-bit R + G + B, mean over a set of pixels. */
const MIN_BESIDE_GAIN = 10; // measured 28.5
const MIN_GAIN_SHORTFALL = 4; // measured 9.1
const MIN_SHAFT = 4; // darkening in a shadowed set, measured 8.2 to 8.3
const MAX_LIT = 1; // darkening in a lit set, measured 0.00
const MAX_MEAN_DIFF = 2; // (d), (e): scene vs single over the through set, measured under 1

/** The slab: density 0.8 in columns i 4..27 (x in [-0.75, 0.75]), j 12..19 (y in [-0.25, 0.25]),
 * levels k 11..14 (z in [0.1875, 0.4375]): optical depth 0.8 x 6 x 0.25 = 1.2 straight down. */
const FOOT = { x: [-0.75, 0.75], y: [-0.25, 0.25], zb: 0.1875 };
function slab() {
  const rho = new Float32Array(D[0] * D[1] * D[2]);
  for (let k = 11; k < 15; k++) for (let j = 12; j < 20; j++) for (let i = 4; i < 28; i++) rho[i + D[0] * (j + D[1] * k)] = 0.8;
  return rho;
}

/** RGB rows from the top of an RGBA bottom-up image. */
const toRgb = (data) => flipToRgb({ w: W, h: H, data });
/** Max and count of per-channel differences (RGB) of two RGBA images, and where the max is. */
const compare = (a, b) => channelDiff(a, b, W, H);
const keep = imageKeeper('CLOUDVIEW_HAZE_OUT', 'cloudview-haze-', W, H);

const unit = (a) => { const l = Math.hypot(...a); return a.map((v) => v / l); };
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** Every pixel's ray as the shaders make it (gl_FragCoord, rows from the bottom), and where it meets the ground. */
function rays(cam) {
  const f = unit(cam.target.map((v, a) => v - cam.eye[a])), r = unit(cross(f, cam.up)), u = cross(r, f);
  const tan = Math.tan((cam.fovDeg * Math.PI) / 360), out = [];
  for (let row = 0; row < H; row++) for (let col = 0; col < W; col++) {
    const sx = ((2 * (col + 0.5)) / W - 1) * tan, sy = ((2 * (row + 0.5)) / H - 1) * tan * (H / W);
    const dir = unit([0, 1, 2].map((a) => f[a] + sx * r[a] + sy * u[a]));
    const t = dir[2] < 0 ? (cam.eye[2] - GROUND) / -dir[2] : Infinity;
    out.push({ i: row * W + col, dir, t, hit: cam.eye.map((v, a) => v + t * dir[a]) });
  }
  return out;
}

/** The fraction of a ray's way to the ground that lies in the slab's shadow under sun s: x is
 * shadowed when x + s (zb - x_z) / s_z (on the slab's bottom) falls in its footprint grown by `grow`. */
function shadowFraction(ray, sun, grow, eye) {
  const s = unit(sun.xyz);
  let inside = 0;
  const n = 200;
  for (let k = 0; k < n; k++) {
    const t = ((k + 0.5) / n) * ray.t, x = eye.map((v, a) => v + t * ray.dir[a]);
    const q = [x[0] + (s[0] * (FOOT.zb - x[2])) / s[2], x[1] + (s[1] * (FOOT.zb - x[2])) / s[2]];
    if (q[0] >= FOOT.x[0] - grow && q[0] <= FOOT.x[1] + grow && q[1] >= FOOT.y[0] - grow && q[1] <= FOOT.y[1] + grow) inside++;
  }
  return inside / n;
}

describe('light shafts: the haze under the clouds', { skip: skipNoChromium }, () => {
  let env, c, mod, page;
  const density = slab();
  const camera = { eye: [-2.2, 0, -0.05], target: [1.3, 0, GROUND], up: [0, 0, 1], fovDeg: 50 };
  const sky = { up: [0, 0, 1], zenith: [0.2, 0.35, 0.7], horizon: [0.6, 0.7, 0.8], groundAlbedo: [0.16, 0.16, 0.13] };
  const noGround = { ...sky, groundAlbedo: null };
  const medium = (light) => ({ light, sigmaT: SIGMA_T, albedo: 0.9, g: 0.6, irradiance: 3, intensity: 12, ambient: 0.15 });
  // impostors and lod: SceneDrawParams only (the scene's one cloud is near: marched, full resolution).
  const paramsFor = (light, extra = {}) => ({ slices: 100, lod: 0, jitter: 0.5, lightColor: [1, 0.95, 0.9], lightIntensity: 1,
    background: [0, 0, 0], exposure: 1.5, sky, medium: medium(light), ...extra });
  const sceneParams = (light, extra = {}) => ({ ...paramsFor(light, extra), impostors: false, lod: false });
  const overhead = { kind: 'directional', xyz: [0, 0, 1] };
  const tilted = { kind: 'directional', xyz: [0, Math.SQRT1_2, Math.SQRT1_2] }; // 45 degrees toward +y

  // The pixel sets (see the header).
  const sets = { through: [], minusY: [], plusY: [] };
  for (const r of rays(camera)) {
    if (!(r.t < Infinity && r.hit[0] >= 0.9 && r.hit[0] <= 2 && Math.abs(r.hit[1]) < 1.4)) continue;
    if (shadowFraction(r, overhead, -VOXEL, camera.eye) >= 0.35) sets.through.push(r.i);
    else if (shadowFraction(r, overhead, VOXEL, camera.eye) === 0) sets[r.hit[1] < 0 ? 'minusY' : 'plusY'].push(r.i);
  }
  const mean = (data, set) => set.reduce((s, i) => s + data[4 * i] + data[4 * i + 1] + data[4 * i + 2], 0) / set.length;
  const means = (img) => Object.fromEntries(Object.entries(sets).map(([k, v]) => [k, mean(img.data, v)]));
  const minus = (a, b2) => { const x = means(a), y = means(b2); return Object.fromEntries(Object.keys(x).map((k) => [k, x[k] - y[k]])); };
  const fmt = (o) => Object.entries(o).map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ');

  let fields;
  /** Single-volume frames of the shaded field or of the unshadowed one (T = 1). */
  const single = (light, frames, unshadowed = false) =>
    drawFrames(page, { kind: 'single', dims: D, texels: unshadowed ? fields.unshadowed.texels : fields.shaded(light).texels }, frames);
  const scene = (light, frames, unshadowed = false) =>
    drawFrames(page, { kind: 'scene', dims: D, atlas: unshadowed ? fields.unshadowed.split : fields.shaded(light).split, placements: [] }, frames);

  before(async () => {
    ({ c, mod } = env = await startPhysical(['texture', 'atlas', 'clouds']));
    const lab = mod.clouds.labelClouds(c.exports, density, D);
    const pack = (T) => {
      const texels = mod.texture.packRG16F(density, T);
      const split = mod.atlas.buildAtlas(texels, D, lab.clouds.map((cl) => ({ label: cl.label, bounds: cl.box })), lab.labels, 2048);
      return { T, texels: Array.from(texels), split: { dims: split.dims, tiles: split.tiles, texels: Array.from(split.texels) } };
    };
    const cache = new Map();
    fields = {
      count: lab.count,
      unshadowed: pack(new Float32Array(density.length).fill(1)),
      shaded(light) {
        const key = JSON.stringify(light);
        if (!cache.has(key)) cache.set(key, pack(c.shadePhysical(density, D, light, SIGMA_T).transmittance));
        return cache.get(key);
      },
    };
    page = await scenePage(env.b, env.base, W, H);
  });
  after(async () => {
    await page?.context().close();
    await env?.close();
  });

  const img = {};

  test('(a) haze absent = haze 0, bit for bit; both = the CPU reference (no haze there)', async (t) => {
    t.diagnostic(`pixel sets: ${Object.entries(sets).map(([k, v]) => `${k} ${v.length}`).join(', ')}`);
    for (const v of Object.values(sets)) assert.ok(v.length >= 100, 'each pixel set holds at least 100 pixels');
    assert.equal(fields.count, 1, 'the slab is one cloud');
    [img.absent, img.zero, img.hazy, img.noGround] = await single(overhead, [{ camera, params: paramsFor(overhead) },
      { camera, params: paramsFor(overhead, { haze: 0 }) }, { camera, params: paramsFor(overhead, { haze: HAZE }) },
      { camera, params: paramsFor(overhead, { haze: HAZE, sky: noGround }) }]);
    [img.tiltedAbsent, img.tiltedZero, img.tiltedHazy] = await single(tilted, [{ camera, params: paramsFor(tilted) },
      { camera, params: paramsFor(tilted, { haze: 0 }) }, { camera, params: paramsFor(tilted, { haze: HAZE }) }]);
    const same = compare(img.absent.data, img.zero.data), sameTilted = compare(img.tiltedAbsent.data, img.tiltedZero.data);
    t.diagnostic(`haze absent vs 0: overhead max |diff| ${same.max}, tilted ${sameTilted.max}`);
    assert.equal(same.max, 0, 'haze: 0 draws what no haze draws (sun overhead)');
    assert.equal(sameTilted.max, 0, 'haze: 0 draws what no haze draws (sun tilted)');
    // Not vacuous: the haze changes the image.
    assert.ok(compare(img.hazy.data, img.zero.data).max > 10, 'haze 0.3 changes the image');

    const cpu = cpuPhysical(c, density, fields.shaded(overhead).T, D, camera, paramsFor(overhead), W, H, { sky: { ...sky, groundLevel: GROUND } });
    const gpu = toRgb(img.zero.data);
    const r = psnr(gpu, cpu);
    t.diagnostic(`haze 0 vs CPU reference: PSNR ${r.db.toFixed(1)} dB, ${r.off} of ${gpu.length} channel values differ, max |diff| ${r.max}`);
    keep(t, 'haze-reference', { gpu, cpu }, !(r.db >= MIN_PHYSICAL_PSNR_DB));
    assert.ok(r.db >= MIN_PHYSICAL_PSNR_DB, `haze 0 vs CPU reference: PSNR ${r.db.toFixed(2)} dB < ${MIN_PHYSICAL_PSNR_DB} dB`);
  });

  test('(b) sun overhead: the sunlit haze beside the shadow brightens the view; the haze in the shadow column less', async (t) => {
    assert.ok(img.hazy, 'the images of (a)');
    [img.unZero, img.unHazy] = await single(overhead, [{ camera, params: paramsFor(overhead, { haze: 0 }) },
      { camera, params: paramsFor(overhead, { haze: HAZE }) }], true);
    const zero = means(img.zero), gain = minus(img.hazy, img.zero), dark = minus(img.unHazy, img.hazy), unZero = minus(img.unZero, img.zero);
    t.diagnostic(`haze 0 (R + G + B): ${fmt(zero)}; unshadowed - shadowed at haze 0: ${fmt(unZero)}`);
    t.diagnostic(`gain from the haze: ${fmt(gain)}; darkening by the shadow (unshadowed - shadowed, haze ${HAZE}): ${fmt(dark)}`);
    keep(t, 'haze-overhead', { zero: img.zero.data, hazy: img.hazy.data, unshadowed: img.unHazy.data },
      !(gain.minusY > MIN_BESIDE_GAIN && gain.through < Math.min(gain.minusY, gain.plusY) - MIN_GAIN_SHORTFALL && dark.through >= MIN_SHAFT));
    // The sets share one background: the lit ground.
    for (const k of Object.keys(sets)) {
      assert.ok(Math.abs(zero[k] - zero.through) < 1, `haze 0: set ${k} (${zero[k]}) has the through set's colour (${zero.through})`);
      assert.ok(Math.abs(unZero[k]) < 1, `haze 0: set ${k} is the same with T = 1 (${unZero[k]})`);
    }
    assert.ok(gain.minusY > MIN_BESIDE_GAIN && gain.plusY > MIN_BESIDE_GAIN, `the sunlit haze brightens the view: gains ${fmt(gain)}`);
    assert.ok(gain.through < Math.min(gain.minusY, gain.plusY) - MIN_GAIN_SHORTFALL,
      `the haze in the shadow column gains less: ${gain.through} vs ${gain.minusY}, ${gain.plusY}`);
    assert.ok(dark.through >= MIN_SHAFT, `the shadow darkens the haze in the column: ${dark.through}`);
    assert.ok(Math.abs(dark.minusY) <= MAX_LIT && Math.abs(dark.plusY) <= MAX_LIT, `and not beside it: ${fmt(dark)}`);
  });

  test('(c) the sun tilted 45 degrees toward +y: the dark shaft moves to -y', async (t) => {
    assert.ok(img.tiltedHazy && img.unHazy, 'the images of (a) and (b)');
    [img.unTiltedHazy] = await single(tilted, [{ camera, params: paramsFor(tilted, { haze: HAZE }) }], true);
    const before = minus(img.unHazy, img.hazy), after = minus(img.unTiltedHazy, img.tiltedHazy);
    t.diagnostic(`darkening by the shadow: overhead ${fmt(before)}; tilted ${fmt(after)}; tilted gains ${fmt(minus(img.tiltedHazy, img.tiltedZero))}`);
    keep(t, 'haze-tilted', { hazy: img.tiltedHazy.data, unshadowed: img.unTiltedHazy.data },
      !(after.through <= MAX_LIT && after.minusY >= MIN_SHAFT && after.plusY <= MAX_LIT));
    assert.ok(after.through <= MAX_LIT, `the column that was in shadow is lit: darkening ${before.through} -> ${after.through}`);
    assert.ok(after.minusY >= MIN_SHAFT, `the shadow now falls on the -y rays: darkening ${before.minusY} -> ${after.minusY}`);
    assert.ok(Math.abs(after.plusY) <= MAX_LIT, `the +y rays stay lit: ${after.plusY}`);
  });

  test('(d) SceneRenderer, the field split: the same haze as the single volume', async (t) => {
    assert.ok(img.hazy && img.tiltedHazy, 'the images of (a)');
    const [absent, zero, hazy] = await scene(overhead, [{ camera, params: sceneParams(overhead) },
      { camera, params: sceneParams(overhead, { haze: 0 }) }, { camera, params: sceneParams(overhead, { haze: HAZE }) }]);
    assert.equal(compare(absent.data, zero.data).max, 0, 'the scene: haze 0 draws what no haze draws');
    const [tiltedZero, tiltedHazy] = await scene(tilted, [{ camera, params: sceneParams(tilted, { haze: 0 }) },
      { camera, params: sceneParams(tilted, { haze: HAZE }) }]);
    assert.equal(hazy.stats.instances, 1);
    const r = { zero: compare(zero.data, img.zero.data), hazy: compare(hazy.data, img.hazy.data),
      tiltedZero: compare(tiltedZero.data, img.tiltedZero.data), tiltedHazy: compare(tiltedHazy.data, img.tiltedHazy.data) };
    const through = { hazy: means(hazy).through - means(img.hazy).through, tiltedHazy: means(tiltedHazy).through - means(img.tiltedHazy).through,
      tiltedMinusY: means(tiltedHazy).minusY - means(img.tiltedHazy).minusY };
    t.diagnostic(`scene vs single, max |diff| (where): ${Object.entries(r).map(([k, v]) => `${k} ${v.max} (${v.at}, ${v.off} values)`).join('; ')}`);
    t.diagnostic(`scene - single, mean over a set (R + G + B): ${fmt(through)}`);
    keep(t, 'haze-scene', { hazy: hazy.data, single: img.hazy.data, tiltedHazy: tiltedHazy.data, tiltedSingle: img.tiltedHazy.data },
      !(r.zero.max <= MAX_SAME && r.hazy.max <= MAX_SAME && r.tiltedHazy.max <= MAX_TILTED));
    assert.ok(r.zero.max <= MAX_SAME, `haze 0, sun overhead: max |diff| ${r.zero.max} at ${r.zero.at}`);
    assert.ok(r.hazy.max <= MAX_SAME, `haze ${HAZE}, sun overhead: max |diff| ${r.hazy.max} at ${r.hazy.at}`);
    assert.ok(r.tiltedHazy.max <= MAX_TILTED, `haze ${HAZE}, sun tilted: max |diff| ${r.tiltedHazy.max} at ${r.tiltedHazy.at}`);
    for (const [k, v] of Object.entries(through)) assert.ok(Math.abs(v) <= MAX_MEAN_DIFF, `${k}: scene - single over the set ${v}`);
  });

  test('(e) ground off (sky on): the scene\'s haze is still shadowed by the slab, as the single volume\'s', async (t) => {
    assert.ok(img.noGround, 'the images of (a)');
    const [unshadowed] = await single(overhead, [{ camera, params: paramsFor(overhead, { haze: HAZE, sky: noGround }) }], true);
    const [sceneHazy] = await scene(overhead, [{ camera, params: sceneParams(overhead, { haze: HAZE, sky: noGround }) }]);
    const [sceneUnshadowed] = await scene(overhead, [{ camera, params: sceneParams(overhead, { haze: HAZE, sky: noGround }) }], true);
    const darkSingle = minus(unshadowed, img.noGround), darkScene = minus(sceneUnshadowed, sceneHazy);
    const diff = means(sceneHazy).through - means(img.noGround).through;
    t.diagnostic(`no ground, darkening by the shadow: single ${fmt(darkSingle)}; scene ${fmt(darkScene)}; scene - single over the through set ${diff.toFixed(2)}`);
    keep(t, 'haze-no-ground', { single: img.noGround.data, scene: sceneHazy.data }, !(Math.abs(diff) <= MAX_MEAN_DIFF && darkScene.through >= 0.5 * darkSingle.through));
    assert.ok(darkSingle.through >= MIN_SHAFT, `the single volume's haze is shadowed without the ground: ${darkSingle.through}`);
    assert.ok(darkScene.through >= 0.5 * darkSingle.through,
      `the scene's haze is shadowed without the ground: darkening ${darkScene.through} vs the single volume's ${darkSingle.through} `
      + '(SceneRenderer builds the ground map only with sky.groundAlbedo, and the scene shader\'s shaftT returns 1 without it)');
    assert.ok(Math.abs(diff) <= MAX_MEAN_DIFF, `scene - single over the through set: ${diff}`);
  });
});
