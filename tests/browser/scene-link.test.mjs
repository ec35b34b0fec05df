// The page (dist/public, the Disney cloud sample) opened from a link that holds a scene: a sun, two
// flashes, three copies, clouds=whole, impostors=0, ground=1, haze=0.05.
//   (a) the view's state holds every one of them exactly as the link wrote them (the sun's
//       direction is kept as given, not normalised), the scene has 3 instances (one cloud x three
//       copies), and formatFragment(state) — what the page's Copy link writes — holds the same
//       values and reads back to the same state;
//   (b) the panel's Light section says "2 flashes"; its "add a flash" button adds a third (at the
//       largest cloud's centre, FLASH_DEFAULT_INTENSITY), and once more keeps three (MAX_FLASHES);
//   (c) moving the sun moves one copy's shadow across another: copy B above A and to its +x side
//       (B - A = (1.8, 1.3, 0), y up) under a sun from B's side, (1.8, 1.3, 0), darkens A: A's
//       mean brightness over a disc of 20 pixels around its centre (R + G + B) measured 206 with
//       B there against 377 with A alone (ratio 0.55; bound: under 0.8, as scene.test.mjs (d));
//       the sun moved to the other side, (-1.8, 1.3, 0), B's shadow leaves A: 376.0 with B, 376.0
//       alone (ratio 1.000; bound within 1%). This with ms=1 (the octave sum, where T, and so the
//       occluder's T, enters every term of the main light's scattering).
//   (d) the same with ms=volume (the page's default): A in B's shadow should darken too. It
//       hardly does: measured ratio 0.88 (against 0.55 with the octave sum and 0.42 with single
//       scattering only): the scene's sampleSpan (src/render/scene-shaders.ts) multiplies T by
//       the occluders' T (`Tr *= throughInstance(b, x, L)`) but adds M unscaled
//       (`M += r * textureLod(uAtlasMs, a, level)`), and SCATTER_GLSL (src/render/shaders.ts,
//       `Ms = uPower * max(0.0, M.r - dot(M.gba, dir))`) uses that M, shaded for the copy alone:
//       a copy in another's shadow keeps all of its multiply scattered sunlight (docs/scene.md
//       does not list it among the limits). Bound as (c): 0.8.
// Canvases are 200 x 150 with slices=80 (SwiftShader); drawNow draws and syncs before each read.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';
import { launch, waitReady, canvasPixels } from './harness.mjs';
import { skipNoChromium, discBrightness } from './util.mjs';
import { project } from './scene-page.mjs';

const W = 200, H = 150;

const SUN = [0.3, 1, 0.2];
const FLASHES = [{ xyz: [0.1, 0.05, 0], intensity: 0.3 }, { xyz: [-0.2, 0.1, 0.15], intensity: 1.5 }];
const PLACE = [{ translate: [0, 0, 0], scale: 1 }, { translate: [2.5, 0, 0], scale: 0.5 }, { translate: [-2.5, 0.5, 1], scale: 1 }];
const FLASH_TEXT = '0.1_0.05_0_0.3+-0.2_0.1_0.15_1.5';
const PLACE_TEXT = '0_0_0+2.5_0_0_0.5+-2.5_0.5_1';
const LINK = `#src=sample:wdas&sun=${SUN.join(',')}&flash=${FLASH_TEXT}&place=${PLACE_TEXT}&clouds=whole&impostors=0&ground=1&haze=0.05`;

/** (c), (d): B above A and to its +x side; suns from B's side and from the other. */
const B_OFFSET = [1.8, 1.3, 0];
const SUN_B = B_OFFSET, SUN_OTHER = [-B_OFFSET[0], B_OFFSET[1], B_OFFSET[2]];
const A = { translate: [0, 0, 0], scale: 1 }, B = { translate: B_OFFSET, scale: 1 };
const CAMERA = { eye: [0, 0.2, -5], target: [0, 0, 0], up: [0, 1, 0], fovDeg: 50 };
const DISC_PX = 20;
const MAX_SHADOWED_RATIO = 0.8;
const MAX_UNSHADOWED_DIFF = 0.01;

function shadowLink(ms, sun, place) {
  const p = place.map((q) => q.translate.join('_')).join('+');
  return `#src=sample:wdas&sun=${sun.join(',')}&place=${p}&clouds=whole&impostors=0&ground=1&ms=${ms}&slices=80&jitter=0.5`
    + `&camera=${CAMERA.eye.join(',')}&target=${CAMERA.target.join(',')}&fov=${CAMERA.fovDeg}`;
}

/** Mean R + G + B over the disc of DISC_PX pixels around copy A's centre (the origin). */
const aBrightness = (img) => discBrightness(img.data, img.w, img.h, project(CAMERA, [0, 0, 0], img.w, img.h), DISC_PX);

describe('the page from a link holding a scene: lights, flashes, copies, haze, ground', { skip: skipNoChromium }, () => {
  let b, state;
  before(async () => { b = await launch(); });
  after(async () => { await b?.close(); });

  test('(a)+(b) the link\'s sun, flashes, copies, clouds, impostors, ground and haze reach the view, its link and its panel', async (t) => {
    const p = await b.page(W, H);
    try {
      await p.goto(b.base + LINK);
      await waitReady(p);
      const got = await p.evaluate(() => {
        const v = globalThis.cloudview.view;
        return { state: v.state, scene: v.stats.scene, link: globalThis.cloudview.formatFragment(v.state),
          panel: document.getElementById('panel').innerText };
      });
      state = got.state;
      t.diagnostic(`scene ${JSON.stringify(got.scene)}; link ${got.link}`);
      assert.deepEqual(got.state.light, { kind: 'directional', xyz: SUN }, 'the sun, as the link wrote it');
      assert.equal(got.state.lightAuto, false, 'the link\'s sun, not the file\'s');
      assert.deepEqual(got.state.flashes, FLASHES, 'both flashes: positions and intensities');
      assert.deepEqual(got.state.place, PLACE, 'the three copies');
      assert.equal(got.state.clouds, 'whole');
      assert.equal(got.state.impostors, false);
      assert.equal(got.state.ground, true);
      assert.equal(got.state.haze, 0.05);
      assert.ok(got.scene, 'the view draws a scene');
      assert.equal(got.scene.instances, 3, 'one cloud (whole) x three copies');
      assert.equal(got.scene.impostors, 0);

      // The link the page's Copy link writes (formatFragment), here and in the page.
      const { formatFragment, parseFragment } = await import(join(root, 'dist', 'view', 'state.js'));
      const link = formatFragment(got.state);
      assert.equal(link, got.link, 'the page\'s formatFragment and dist/view/state.js\'s agree');
      for (const part of [`sun=${SUN.join(',')}`, `flash=${FLASH_TEXT}`, `place=${PLACE_TEXT}`, 'clouds=whole', 'impostors=0', 'ground=1', 'haze=0.05']) {
        assert.ok(link.split('&').includes(part), `${part} in ${link}`);
      }
      const back = parseFragment(link);
      assert.deepEqual(back.notices, [], 'the written link reads back without notices');
      for (const k of ['light', 'lightAuto', 'flashes', 'place', 'clouds', 'impostors', 'ground', 'haze']) {
        assert.deepEqual(back.state[k], got.state[k], `the written link reads back the same ${k}`);
      }

      // The panel's Light section: the count, then "add a flash" up to three.
      assert.match(got.panel, /(^|\n)\s*2 flashes\s*(\n|$)/, 'the panel says "2 flashes"');
      const add = p.getByRole('button', { name: 'add a flash' });
      await add.click();
      const third = await p.evaluate(() => ({ flashes: globalThis.cloudview.view.state.flashes, centre: globalThis.cloudview.view.largestCloudCentre() }));
      t.diagnostic(`the added flash: ${JSON.stringify(third.flashes[2])}`);
      assert.equal(third.flashes.length, 3, 'one click adds a flash');
      assert.deepEqual(third.flashes.slice(0, 2), FLASHES, 'the link\'s two flashes stay');
      assert.deepEqual(third.flashes[2], { xyz: third.centre, intensity: 0.3 }, 'at the largest cloud\'s centre, intensity FLASH_DEFAULT_INTENSITY');
      await waitReady(p);
      await add.click();
      const after = await p.evaluate(() => ({ flashes: globalThis.cloudview.view.state.flashes, panel: document.getElementById('panel').innerText }));
      assert.equal(after.flashes.length, 3, 'at most three flashes (MAX_FLASHES)');
      assert.deepEqual(after.flashes, third.flashes, 'the second click changes nothing');
      assert.match(after.panel, /(^|\n)\s*3 flashes\s*(\n|$)/, 'the panel says "3 flashes"');
      assert.ok(formatFragment({ ...state, flashes: after.flashes }).includes('flash=' + FLASH_TEXT + '+'), 'the link holds the third flash too');
      assert.deepEqual(p.errors, []);
    } finally {
      await p.context().close();
    }
  });

  /** A's brightness with B and alone, under the sun from B's side and from the other, in one page. */
  async function shadowAcross(t, ms) {
    const p = await b.page(W, H);
    try {
      await p.goto(b.base + shadowLink(ms, SUN_B, [A, B]));
      await waitReady(p);
      const shot = async () => { await p.evaluate(() => globalThis.cloudview.view.drawNow()); return aBrightness(await canvasPixels(p)); };
      const setPlace = async (place) => { await p.evaluate((pl) => globalThis.cloudview.view.setState({ place: pl }), place); await waitReady(p); };
      const v = {};
      assert.equal(await p.evaluate(() => globalThis.cloudview.view.stats.scene.instances), 2);
      v.withB = await shot();
      await setPlace([A]);
      assert.equal(await p.evaluate(() => globalThis.cloudview.view.stats.scene.instances), 1);
      v.alone = await shot();
      await p.evaluate((l) => globalThis.cloudview.view.setLight({ kind: 'directional', xyz: l }), SUN_OTHER);
      await waitReady(p);
      v.aloneOther = await shot();
      await setPlace([A, B]);
      v.withBOther = await shot();
      assert.deepEqual(p.errors, []);
      const r = { shadowed: v.withB / v.alone, other: v.withBOther / v.aloneOther };
      t.diagnostic(`ms=${ms}: A's brightness (R + G + B) with the sun from B's side: ${v.withB.toFixed(1)} with B, ${v.alone.toFixed(1)} alone `
        + `(ratio ${r.shadowed.toFixed(3)}); from the other side: ${v.withBOther.toFixed(1)} with B, ${v.aloneOther.toFixed(1)} alone (ratio ${r.other.toFixed(3)})`);
      return r;
    } finally {
      await p.context().close();
    }
  }

  test('(c) moving the sun moves copy B\'s shadow across copy A (ms=1, the octave sum)', async (t) => {
    const r = await shadowAcross(t, '1');
    assert.ok(r.shadowed < MAX_SHADOWED_RATIO, `the sun from B's side: B's shadow darkens A (ratio ${r.shadowed})`);
    assert.ok(Math.abs(r.other - 1) <= MAX_UNSHADOWED_DIFF, `the sun from the other side: B's shadow misses A (ratio ${r.other})`);
  });

  test('(d) the same with ms=volume (the page\'s default): A in B\'s shadow darkens too', async (t) => {
    const r = await shadowAcross(t, 'volume');
    assert.ok(Math.abs(r.other - 1) <= MAX_UNSHADOWED_DIFF, `the sun from the other side: B's shadow misses A (ratio ${r.other})`);
    assert.ok(r.shadowed < MAX_SHADOWED_RATIO, `the sun from B's side: B's shadow darkens A (ratio ${r.shadowed}): the multiple-scattering `
      + 'volume\'s term (SCATTER_GLSL, Ms) is not shadowed by the occluders, only T is');
  });
});
