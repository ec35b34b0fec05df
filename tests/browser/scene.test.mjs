// The scene of clouds (SceneRenderer, src/render/scene-renderer.ts, SwiftShader) against the
// single-volume renderer and against itself moved, with the light shaded by the core
// (Core.shadePhysical) and the clouds labelled by it (labelClouds):
//   (a) a field of three separate blobs drawn whole by VolumeRenderer and split into an atlas of
//       three tiles by SceneRenderer, sky off: the scene shader's march is the single shader's
//       lattice (t = (m + j) ds, the same ds), and the clouds never share a trilinear cell, so
//       the two differ by rounding only. Measured max 1/255 per channel; bound 2/255.
//   (b) the same with the sky and the ground: both shadow the ground with T at the point where
//       the ray toward the sun enters a box (the field's box, a tile's box), which is the same
//       T (T is constant along the light in empty space). Measured max 1/255, same bound; and
//       the ground under the largest blob is darker than beside it (measured 213 vs 496, sum of
//       8-bit RGB; bound: under 0.7 x beside).
//   (c) a copy translated by d seen from e is the untranslated field seen from e - d (target
//       moved too): the same rays in the field's frame. Bound 2/255 (measured 0 or 1).
//   (c2) a copy turned by an angle about z, with its clouds shaded for the sun turned back
//       (placement.ts lightForTurn), seen from e, is the unturned field shaded and lit by the
//       sun turned back, seen from e turned back: the same rays in the field's frame, the same
//       lattice (here the step is the slice step, under a voxel, at any turn). Turns of 90 and
//       30 degrees under a low sun, bound 2/255 (measured 0). The same copy drawn with the
//       field's own shading (the sun not turned back) is caught: max > 20/255.
//   (d) shadows across copies: copy B straight above copy A under a sun overhead darkens A
//       (B is A's occluder: the light's T through B; measured 249 vs 378 with B aside, bound
//       0.8 x; what is left is the ambient term), and with the sun tilted 45 degrees, so that
//       B's shadow misses A, A is as bright with B above as with B aside (measured equal to
//       0.1; bound 1).
//   (e) impostors: a copy whose bounding sphere spans ~37 pixels of radius (under the default 48)
//       drawn from its impostor against marched: RMSE over its pixels measured 0.94/255, bound
//       MAX_IMPOSTOR_RMSE = 4 (4x the measure); the same check fails for an impostor with its
//       axes swapped (68), moved by 3 pixels (32), or captured from a view turned by 4 or 15
//       degrees about the copy and kept (9.6, 24.6): the bound sits 2.4x under the least fault.
//   (f) the page's link: place= with two copies (one scaled) opens a scene of two instances;
//       (f2) the link formatFragment writes for that state holds the same place= value.
// Canvases are 160 x 120 and slices bounded: SwiftShader is slow. The drawing runs in the page
// through scene-page.mjs. CLOUDVIEW_SCENE_OUT=DIR keeps every image (a failed check keeps its
// images in a new temporary folder either way).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';
import { waitReady, canvasPixels } from './harness.mjs';
import { skipNoChromium, channelDiff, discBrightness, sameImage } from './util.mjs';
import { scenePage, drawFrames, project } from './scene-page.mjs';
import { startPhysical, blobs, imageKeeper } from './physical-page.mjs';

const W = 160, H = 120;
/** Largest per-channel difference (8-bit) between renderers that draw the same thing. */
const MAX_SAME = 2;

const sunOverhead = { kind: 'directional', xyz: [0, 0, 1] };
const sunSlant = { kind: 'directional', xyz: [0.3, 0.2, 1] };
const SIGMA_T = 20;

/** Max and count of per-channel differences (RGB) of two RGBA images. */
const compare = (a, b) => channelDiff(a, b, W, H);
/** Keeps the images of a failed check in a new temporary folder (all of them in $CLOUDVIEW_SCENE_OUT when set). */
const keep = imageKeeper('CLOUDVIEW_SCENE_OUT', 'cloudview-scene-', W, H);

/** Mean of R + G + B over the 5 x 5 pixels around (x, y) (row from the top). */
function brightness(data, [x, y]) {
  const cx = Math.round(x), cy = Math.round(y);
  let s = 0;
  for (let dy = -2; dy <= 2; dy++) for (let dx = -2; dx <= 2; dx++) {
    const o = 4 * ((H - 1 - (cy + dy)) * W + cx + dx);
    s += data[o] + data[o + 1] + data[o + 2];
  }
  return s / 25;
}

describe('scene of clouds: SceneRenderer', { skip: skipNoChromium }, () => {
  let env, b, c, mod, page, pageState = null;
  before(async () => {
    ({ b, c, mod } = env = await startPhysical(['texture', 'atlas', 'instances', 'clouds', 'grid', 'placement']));
    page = await scenePage(b, env.base, W, H);
  });
  after(async () => {
    await page?.context().close();
    await env?.close();
  });

  /** A field shaded under `light`: texels, the atlas split into its clouds, and the whole-field atlas. */
  function shaded(D, rho, light) {
    const T = c.shadePhysical(rho, D, light, SIGMA_T).transmittance;
    const texels = mod.texture.packRG16F(rho, T);
    const lab = mod.clouds.labelClouds(c.exports, rho, D);
    const split = mod.atlas.buildAtlas(texels, D, lab.clouds.map((cl) => ({ label: cl.label, bounds: cl.box })), lab.labels, 2048);
    const bounds = mod.grid.voxelBounds(texels, D, 2, 'nonzero');
    const whole = mod.atlas.buildAtlas(texels, D, [{ label: 0, bounds }], null, 2048);
    const plain = (a) => ({ dims: a.dims, tiles: a.tiles, texels: Array.from(a.texels) });
    return { texels: Array.from(texels), split: plain(split), whole: plain(whole), count: lab.count };
  }

  const paramsFor = (light, extra = {}) => ({ slices: 120, lod: 0, jitter: 0.5, lightColor: [1, 1, 1], lightIntensity: 1,
    background: [0.02, 0.03, 0.05], medium: { light, sigmaT: SIGMA_T }, exposure: 1.5, impostors: false, ...extra });
  const sky = { up: [0, 0, 1], zenith: [0.2, 0.35, 0.7], horizon: [0.6, 0.7, 0.8], groundAlbedo: [0.3, 0.3, 0.26] };

  // Three blobs high in a 48 x 40 x 32 box (voxel 2/48 = 0.0417; the ground is the box's bottom,
  // z = -0.667), at least one empty voxel apart: three clouds.
  const D3 = [48, 40, 32];
  const BLOBS = [[12, 12, 22, 6], [34, 26, 22, 7], [30, 10, 18, 4]];
  const rho3 = blobs(D3, BLOBS);
  const h3 = 2 / 48, half3 = D3.map((n) => (n * h3) / 2);
  const worldOf = ([i, j, k]) => [(i + 0.5) * h3 - half3[0], (j + 0.5) * h3 - half3[1], (k + 0.5) * h3 - half3[2]];

  test('(a) three blobs: split into a scene = drawn whole, sky off', async (t) => {
    const f = shaded(D3, rho3, sunSlant);
    assert.equal(f.count, 3, 'three clouds');
    assert.equal(f.split.tiles.length, 3);
    const camera = { eye: [0.4, -2.6, 0.9], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 45 };
    const params = paramsFor(sunSlant);
    const [single] = await drawFrames(page, { kind: 'single', dims: D3, texels: f.texels }, [{ camera, params }]);
    const [scene] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: f.split, placements: [] }, [{ camera, params }]);
    const r = compare(single.data, scene.data);
    t.diagnostic(`max |diff| ${r.max}/255 (at ${r.at}), ${r.off} channel values differ; stats ${JSON.stringify(scene.stats)}`);
    keep(t, 'scene-split', { single: single.data, scene: scene.data }, r.max > MAX_SAME);
    assert.equal(scene.stats.instances, 3);
    assert.deepEqual(scene.stats.atlas, f.split.dims);
    assert.ok(r.max <= MAX_SAME, `split scene vs whole field: max |diff| ${r.max}/255 at ${r.at}`);
    // Not vacuous: the clouds are there (pixels off the background colour, the corner's).
    let lit = 0;
    const bg = scene.data.slice(0, 3);
    for (let i = 0; i < W * H; i++) if (Math.abs(scene.data[4 * i] - bg[0]) + Math.abs(scene.data[4 * i + 1] - bg[1]) + Math.abs(scene.data[4 * i + 2] - bg[2]) > 10) lit++;
    t.diagnostic(`${lit} cloud pixels`);
    assert.ok(lit > 0.05 * W * H && lit < 0.8 * W * H, `${lit} cloud pixels`);
  });

  test('(b) with the sky and the ground: still the same image; the ground under a blob is in its shadow', async (t) => {
    const f = shaded(D3, rho3, sunOverhead);
    // From the side and a little above the ground, under the blobs: the ground below them shows.
    const camera = { eye: [0.2, -2.6, 0.25], target: [0.1, 0.2, -0.5], up: [0, 0, 1], fovDeg: 50 };
    const params = paramsFor(sunOverhead, { sky });
    const [single] = await drawFrames(page, { kind: 'single', dims: D3, texels: f.texels }, [{ camera, params }]);
    const [scene] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: f.split, placements: [] }, [{ camera, params }]);
    const r = compare(single.data, scene.data);
    t.diagnostic(`max |diff| ${r.max}/255 (at ${r.at}), ${r.off} channel values differ`);
    const ground = -half3[2];
    // Under blob 2 (the largest), and 0.45 world units toward -x of it, where no blob is above.
    const c2 = worldOf(BLOBS[1]);
    const under = project(camera, [c2[0], c2[1], ground], W, H), beside = project(camera, [c2[0] - 0.45, c2[1], ground], W, H);
    const bu = brightness(scene.data, under), bb = brightness(scene.data, beside);
    t.diagnostic(`ground under blob 2 at ${under.map(Math.round)}: ${bu.toFixed(1)}, beside at ${beside.map(Math.round)}: ${bb.toFixed(1)} (sum of 8-bit RGB)`);
    keep(t, 'scene-ground', { single: single.data, scene: scene.data }, r.max > MAX_SAME || !(bu < 0.7 * bb));
    assert.ok(r.max <= MAX_SAME, `split scene vs whole field with sky and ground: max |diff| ${r.max}/255 at ${r.at}`);
    assert.ok(bu < 0.7 * bb, `the ground under the blob (${bu}) is darker than beside it (${bb})`);
  });

  test('(c) a copy translated by d seen from e = the field seen from e - d', async (t) => {
    const f = shaded(D3, rho3, sunSlant);
    const d = [3.25, -1.5, 0.75];
    const camera = { eye: [0.4, -2.6, 0.9], target: [0.1, 0, 0], up: [0, 0, 1], fovDeg: 45 };
    const moved = { ...camera, eye: camera.eye.map((v, a) => v + d[a]), target: camera.target.map((v, a) => v + d[a]) };
    const params = paramsFor(sunSlant);
    const [here] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: f.split, placements: [] }, [{ camera, params }]);
    const [there] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: f.split, placements: [{ translate: d, scale: 1 }] },
      [{ camera: moved, params }]);
    const r = compare(here.data, there.data);
    t.diagnostic(`max |diff| ${r.max}/255 (at ${r.at}), ${r.off} channel values differ`);
    keep(t, 'scene-translate', { here: here.data, there: there.data }, r.max > MAX_SAME);
    assert.ok(r.max <= MAX_SAME, `translated copy: max |diff| ${r.max}/255 at ${r.at}`);
    // The view without the copy there is empty: the copy is what is drawn.
    const [nothing] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: f.split, placements: [{ translate: d, scale: 1 }] },
      [{ camera, params }]);
    assert.ok(compare(here.data, nothing.data).max > 50, 'the copy moved away leaves the old view');
  });

  test('(c2) a copy turned about the vertical, shaded for its turn = the field seen and lit from the turned-back view', async (t) => {
    const { lightForTurn, turnMatrix } = mod.placement;
    const lab = mod.clouds.labelClouds(c.exports, rho3, D3);
    const clouds = lab.clouds.map((cl) => ({ label: cl.label, bounds: cl.box }));
    const texelsUnder = (light) => mod.texture.packRG16F(rho3, c.shadePhysical(rho3, D3, light, SIGMA_T).transmittance);
    const plain = (a) => ({ dims: a.dims, tiles: a.tiles, texels: Array.from(a.texels), ...(a.turns ? { turns: a.turns, clouds: a.clouds } : {}) });
    const back = (deg, v) => { const r = turnMatrix(deg, 'z'); return [0, 1, 2].map((a) => r[a] * v[0] + r[3 + a] * v[1] + r[6 + a] * v[2]); };
    const camera = { eye: [0.4, -2.6, 0.9], target: [0.1, 0, 0], up: [0, 0, 1], fovDeg: 45 };
    // A low sun from +x: a turn moves it well round the blobs.
    const sunLow = { kind: 'directional', xyz: [1, 0.2, 0.5] };
    const params = paramsFor(sunLow);
    for (const deg of [90, 30]) {
      const bound = MAX_SAME;
      const sunBack = lightForTurn(sunLow, deg, 'z');
      const texField = texelsUnder(sunLow), texTurn = texelsUnder(sunBack);
      const turnedAtlas = mod.atlas.buildAtlas(texField, D3, clouds, lab.labels, 2048, undefined, { turns: [deg], texels: [texTurn] });
      const refAtlas = mod.atlas.buildAtlas(texTurn, D3, clouds, lab.labels, 2048);
      const place = [{ translate: [0, 0, 0], scale: 1, turn: deg }];
      const [turned] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: plain(turnedAtlas), placements: place }, [{ camera, params }]);
      const cameraBack = { ...camera, eye: back(deg, camera.eye), target: back(deg, camera.target) };
      const [ref] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: plain(refAtlas), placements: [] },
        [{ camera: cameraBack, params: paramsFor(sunBack) }]);
      // The fault: the turned copy sampling the field's own shading (its sun not turned back).
      const [wrong] = await drawFrames(page, { kind: 'scene', dims: D3, atlas: plain(mod.atlas.buildAtlas(texField, D3, clouds, lab.labels, 2048)),
        placements: place }, [{ camera, params }]);
      const r = compare(turned.data, ref.data), w = compare(wrong.data, ref.data);
      t.diagnostic(`turn ${deg}: max |diff| ${r.max}/255 (at ${r.at}), ${r.off} channel values differ; with the field's shading: max ${w.max}/255, ${w.off} differ`);
      keep(t, `scene-turn-${deg}`, { turned: turned.data, ref: ref.data, wrong: wrong.data }, r.max > bound || !(w.max > 20));
      assert.ok(r.max <= bound, `turned ${deg}: max |diff| ${r.max}/255 at ${r.at} (bound ${bound})`);
      assert.ok(w.max > 20, `the field's shading on a turned copy is caught: max |diff| ${w.max}/255`);
      assert.ok(compare(turned.data, (await drawFrames(page, { kind: 'scene', dims: D3, atlas: plain(refAtlas), placements: [] }, [{ camera, params }]))[0].data).max > 30,
        'the turn changes the view');
    }
  });

  // One blob (radius 8 voxels = 0.5 world units) in a 32^3 box; its tile's box is 1.06 wide
  // (bounding sphere radius 0.92), so copies 2.5 apart are separate instances.
  const D1 = [32, 32, 32];
  const rho1 = blobs(D1, [[15.5, 15.5, 15.5, 8]]);

  /** Mean brightness (R + G + B) of copy A's pixels: a disc of 12 pixels around its centre. */
  const aBrightness = (data, camera) => discBrightness(data, W, H, project(camera, [0, 0, 0], W, H), 12);

  test('(d) shadows across copies: B above A under a sun overhead darkens A; B aside or a tilted sun does not', async (t) => {
    const camera = { eye: [0, -4, 0], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 45 };
    const tilted = { kind: 'directional', xyz: [1, 0, 1] };
    const above = [{ translate: [0, 0, 0], scale: 1 }, { translate: [0, 0, 2.5], scale: 1 }];
    const aside = [{ translate: [0, 0, 0], scale: 1 }, { translate: [6, 0, 2.5], scale: 1 }];
    const values = {};
    const images = {};
    for (const [sunName, sun] of [['overhead', sunOverhead], ['tilted', tilted]]) {
      const f = shaded(D1, rho1, sun);
      for (const [where, placements] of [['above', above], ['aside', aside]]) {
        const [img] = await drawFrames(page, { kind: 'scene', dims: D1, atlas: f.whole, placements }, [{ camera, params: paramsFor(sun) }]);
        values[`${sunName} ${where}`] = aBrightness(img.data, camera);
        images[`${sunName}-${where}`] = img.data;
      }
    }
    t.diagnostic(`A's brightness (sum of 8-bit RGB): ${Object.entries(values).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ')}`);
    const shadowed = values['overhead above'] < 0.8 * values['overhead aside'];
    const relit = Math.abs(values['tilted above'] - values['tilted aside']) <= 1;
    keep(t, 'scene-copies-shadow', images, !shadowed || !relit);
    assert.ok(shadowed, `B above A darkens A: ${values['overhead above']} vs ${values['overhead aside']} with B aside`);
    assert.ok(relit, `with the sun tilted 45 degrees B's shadow misses A: ${values['tilted above']} vs ${values['tilted aside']}`);
  });

  test('(e) a far copy drawn from its impostor matches it marched; swapped axes, an offset or a turned view do not', async (t) => {
    const f = shaded(D3, rho3, sunSlant);
    // One copy, 5 units from the eye: its bounding sphere (radius ~0.98) spans ~38 pixels of
    // radius, under the default 48, so it is drawn from an impostor.
    const placements = [{ translate: [0.2, 0.1, 0], scale: 1 }];
    const inst = mod.instances.sceneInstances(f.whole, D3, undefined, placements)[0];
    const centre = inst.centre;
    const camera = { eye: [centre[0] + 1, centre[1] - 4.8, centre[2] + 1.2], target: centre, up: [0, 0, 1], fovDeg: 45 };
    const params = paramsFor(sunSlant);
    const spec = { kind: 'scene', dims: D3, atlas: f.whole, placements };
    const [marched] = await drawFrames(page, spec, [{ camera, params: { ...params, impostors: false } }]);
    const [first, second] = await drawFrames(page, spec, [{ camera, params: { ...params, impostors: true } }, { camera, params: { ...params, impostors: true } }]);
    t.diagnostic(`stats first frame ${JSON.stringify(first.stats)}, second ${JSON.stringify(second.stats)}`);
    assert.equal(first.stats.instances, 1);
    assert.equal(first.stats.impostors, 1, 'the far copy is drawn from an impostor');
    assert.equal(first.stats.captured, 1, 'captured on the first frame');
    assert.equal(second.stats.impostors, 1);
    assert.equal(second.stats.captured, 0, 'kept on the second');
    assert.equal(marched.stats.impostors, 0, 'impostors off: none');

    // The copy's pixels: its bounding sphere's disc on the screen.
    const [cx, cy] = project(camera, centre, W, H);
    const dist = Math.hypot(...centre.map((v, a) => v - camera.eye[a]));
    const rpx = (inst.radius / (dist * Math.tan((camera.fovDeg * Math.PI) / 360))) * (W / 2);
    assert.ok(rpx < 48 && rpx > 30, `projected radius ${rpx} px`);
    const inDisc = (i) => Math.hypot((i % W) - cx, H - 1 - Math.floor(i / W) - cy) <= rpx;
    const bg = marched.data.slice(0, 3);
    const isCloud = (data, i) => Math.abs(data[4 * i] - bg[0]) + Math.abs(data[4 * i + 1] - bg[1]) + Math.abs(data[4 * i + 2] - bg[2]) > 6;
    const rmse = (a, ref) => {
      let se = 0, n = 0;
      for (let i = 0; i < W * H; i++) {
        if (!inDisc(i) || !(isCloud(a, i) || isCloud(ref, i))) continue;
        for (let k = 0; k < 3; k++) { const d = a[4 * i + k] - ref[4 * i + k]; se += d * d; }
        n++;
      }
      return { rmse: Math.sqrt(se / (3 * Math.max(1, n))), n };
    };
    const good = rmse(second.data, marched.data);
    t.diagnostic(`far copy: disc radius ${rpx.toFixed(1)} px at ${[cx, cy].map(Math.round)}, ${good.n} cloud pixels; impostor RMSE ${good.rmse.toFixed(2)}/255`);

    // Faults: the impostor's axes swapped, moved by 3 pixels (in the quad's plane), or captured
    // from a view turned by TURNS_DEG about the copy and kept (maxDeg huge).
    const px3 = (3 / rpx) * inst.radius; // 3 pixels in world units at the copy
    const on = { ...params, impostors: true };
    const [, swapped] = await drawFrames(page, spec, [{ camera, params: on }, { camera, params: on, inject: 'swap' }]);
    const [, offset] = await drawFrames(page, spec, [{ camera, params: on }, { camera, params: on, inject: `offset:${px3},0,0` }]);
    const bad = { swapped: rmse(swapped.data, marched.data), offset: rmse(offset.data, marched.data) };
    assert.equal(swapped.stats.captured, 0, 'the swapped impostor is kept, not captured again');
    assert.equal(offset.stats.captured, 0, 'the moved impostor is kept, not captured again');
    const images = { swapped: swapped.data, offset: offset.data };
    for (const deg of TURNS_DEG) {
      const turn = (deg * Math.PI) / 180, rel = camera.eye.map((v, a) => v - centre[a]);
      const eye = [centre[0] + rel[0] * Math.cos(turn) - rel[1] * Math.sin(turn), centre[1] + rel[0] * Math.sin(turn) + rel[1] * Math.cos(turn), camera.eye[2]];
      const [, turned] = await drawFrames(page, { ...spec, options: { maxDeg: 1e9, maxDistanceRatio: 1e9 } },
        [{ camera: { ...camera, eye }, params: on }, { camera, params: on }]);
      assert.equal(turned.stats.captured, 0, `the impostor captured ${deg} degrees away is kept (maxDeg huge)`);
      bad[`turned ${deg} degrees`] = rmse(turned.data, marched.data);
      images[`turned${deg}`] = turned.data;
    }
    t.diagnostic(`faulty impostors' RMSE: ${Object.entries(bad).map(([k, v]) => `${k} ${v.rmse.toFixed(2)}`).join(', ')}`);
    keep(t, 'scene-impostor', { marched: marched.data, impostor: second.data, ...images },
      !(good.rmse <= MAX_IMPOSTOR_RMSE) || Object.values(bad).some((v) => !(v.rmse > MAX_IMPOSTOR_RMSE)));
    assert.ok(good.n > 200, `${good.n} pixels of the far copy`);
    assert.ok(good.rmse <= MAX_IMPOSTOR_RMSE, `impostor vs marched: RMSE ${good.rmse} > ${MAX_IMPOSTOR_RMSE}`);
    for (const [k, v] of Object.entries(bad)) assert.ok(v.rmse > MAX_IMPOSTOR_RMSE, `the check catches the ${k} impostor: RMSE ${v.rmse} <= ${MAX_IMPOSTOR_RMSE}`);
  });

  test('(f) the page\'s link: place= with two copies opens a scene of two instances', async (t) => {
    const p = await b.page(W, H);
    try {
      await p.goto(b.base + '#src=sample:wdas&place=0_0_0+2.5_0_0_0.5&clouds=whole&impostors=0');
      await waitReady(p);
      const got = await p.evaluate(() => {
        const v = globalThis.cloudview.view;
        return { state: v.state, scene: v.stats.scene };
      });
      t.diagnostic(`place ${JSON.stringify(got.state.place)}, scene ${JSON.stringify(got.scene)}`);
      assert.deepEqual(got.state.place, [{ translate: [0, 0, 0], scale: 1 }, { translate: [2.5, 0, 0], scale: 0.5 }]);
      assert.equal(got.state.clouds, 'whole');
      assert.equal(got.state.impostors, false);
      assert.ok(got.scene, 'the view draws a scene (stats.scene)');
      assert.equal(got.scene.instances, 2, 'one cloud (whole) x two copies');
      assert.equal(got.scene.impostors, 0);
      assert.deepEqual(p.errors, []);
      pageState = got.state;
      // The link the page would write for this state reads back the same copies.
      const { formatFragment, parseFragment } = await import(join(root, 'dist', 'view', 'state.js'));
      assert.deepEqual(parseFragment(formatFragment(got.state)).state.place, got.state.place, 'the link reads back the same copies');
    } finally {
      await p.context().close();
    }
  });

  // The page's side of turns: a link with turned copies makes the worker shade the field once
  // more per distinct turn (the atlas then holds each cloud per shading), and changing only a
  // copy's turn re-shades (shade-request.ts sceneTurns is in the shade key).
  test('(f3) a link with turned copies: one more shading per distinct turn; a new turn re-shades, the link keeps the turns', async (t) => {
    const p = await b.page(W, H);
    try {
      await p.goto(b.base + '#src=sample:wdas&place=0_0_0+2.5_0_0_1_90+-2.5_0_0_1_90&clouds=whole&impostors=0');
      await waitReady(p);
      const got = await p.evaluate(() => ({ state: cloudview.view.state, scene: cloudview.view.stats.scene, link: cloudview.formatFragment(cloudview.view.state) }));
      t.diagnostic(`scene ${JSON.stringify(got.scene)}; link ${got.link}`);
      assert.deepEqual(got.state.place.map((q) => q.turn ?? 0), [0, 90, 90]);
      assert.equal(got.scene.instances, 3);
      assert.equal(got.scene.shadings, 2, 'the field\'s shading and one for the turn of 90 (shared by two copies)');
      assert.ok(got.link.includes('place=0_0_0+2.5_0_0_1_90+-2.5_0_0_1_90'), got.link);
      await p.evaluate(() => cloudview.view.setState({ place: [{ translate: [0, 0, 0], scale: 1 }, { translate: [2.5, 0, 0], scale: 1, turn: 90 },
        { translate: [-2.5, 0, 0], scale: 1, turn: -45 }] }));
      assert.equal(await p.evaluate(() => document.documentElement.dataset.ready ?? null), null, 'a new turn re-shades');
      await waitReady(p);
      assert.equal(await p.evaluate(() => cloudview.view.stats.scene.shadings), 3);
      assert.deepEqual(p.errors, []);
    } finally {
      await p.context().close();
    }
  });

  // SceneRenderer captures at most maxCapturesPerFrame impostors a frame and marches the rest:
  // the page must keep drawing until none is left, and not say ready before (else the image
  // on screen changes after ready, as the page's corrupt-file test once caught).
  test('(g) the page is ready only when every far cloud\'s impostor is captured; the image is then stable', async (t) => {
    const p = await b.page(W, H);
    try {
      await p.goto(b.base + '#src=sample:procedural&clouds=split&camera=0,-9,3&slices=40&jitter=0.5');
      await waitReady(p);
      const { IMPOSTOR_DEFAULTS } = await import(join(root, 'dist', 'scene', 'lod.js'));
      const s = { scene: await p.evaluate(() => cloudview.view.stats.scene), max: IMPOSTOR_DEFAULTS.maxCapturesPerFrame };
      t.diagnostic(`scene ${JSON.stringify(s.scene)}`);
      assert.ok(s.scene.impostors > s.max, `${s.scene.impostors} impostors: more than one frame captures`);
      assert.equal(s.scene.deferred, 0, 'ready with impostors still to capture');
      const a = await canvasPixels(p);
      await p.evaluate(() => cloudview.view.drawNow());
      assert.ok(sameImage(await canvasPixels(p), a), 'a frame drawn after ready changed the image');
      assert.deepEqual(p.errors, []);
    } finally {
      await p.context().close();
    }
  });

  // placement.ts: "`_` and `+` need no escaping" (a fragment may hold both; '+' reads back as a
  // space, which parsePlacements takes as '+', as var= does for summed variables).
  test('(f2) the link written for that state holds the same place= value, readable', async (t) => {
    assert.ok(pageState, 'the page\'s state from the test before');
    const { formatFragment } = await import(join(root, 'dist', 'view', 'state.js'));
    const link = formatFragment(pageState);
    t.diagnostic(`link: ${link}`);
    assert.ok(link.includes('&place=0_0_0+2.5_0_0_0.5'), `place=0_0_0+2.5_0_0_0.5 in ${link}`);
  });
});

/** Impostor vs marched, RMSE (8-bit, per channel) over the far copy's pixels, see (e): measured
 * 0.94 (the 128^2 image filtered down to the copy's ~74 pixels); the faults measured 68
 * (axes swapped), 32 (moved 3 pixels), 9.6 and 24.6 (captured 4 and 15 degrees away). */
const MAX_IMPOSTOR_RMSE = 4;
/** The turned views of (e): captured this many degrees about the copy from the eye, then kept. */
const TURNS_DEG = [4, 15];
