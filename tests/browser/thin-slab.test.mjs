// Flat voxels at a grazing angle in the page's shader (PHYSICAL_FRAGMENT_SHADER through
// VolumeRenderer, SwiftShader): the cross-hatch of issue 9 ("WRF cross-hatch aliasing at true
// proportions"). A 32 x 32 x 8 grid holds a smooth cloud deck in levels 1..6, drawn with the
// page's per-pixel jitter (jitter -1) from ~10 degrees above its plane, at the texture level the
// auto policy picks (chooseSlices). Three cases:
//   - 1000 x 1000 x 50 m voxels at 60 slices: the lattice step (box diagonal / slices) advances
//     ~2.4 levels per sample, as the page's footprint-sized step does on the WRF Katrina file at
//     960 pixels; how many samples a ray gets in the deck depends on its jitter;
//   - 10 km x 10 km x 100 m voxels (Katrina's proportions) at the auto policy's slices, which
//     also picked the half-resolution level (halving the 8 levels to 4) before;
//   - the same, optically thick (sigma_t 20000: the ray is absorbed within one step) and lit
//     steeply from above (T e-fold per level): where in the step the ray is absorbed depends on
//     its jitter. That is the WRF decks' regime (optical depth 10 or more per 100 m level).
// The ray's own step (rayStep: one thin level per sample) and thick steps marched in parts
// (substeps) take the jitter out.
//
// Measure: the mean |second difference| of 8-bit luminance, |L(x-1) - 2 L(x) + L(x+1)| along
// rows and columns, inside the deck (2 pixels in from its edge); the true image is smooth, so
// this is pixel-to-pixel noise. Measured in Debian's Chromium (SwiftShader): before (lattice
// step, old texture level rule) 3.78, 2.68 and 22.8; after 0.87, 0.74 and 3.0 (the rest, in
// the thick deck, is the quadrature of a source that changes e-fold per level with parts of
// optical depth 0.5). Bounds 1.5, 1.5 and 6: the old scheme exceeds them 1.8 to 3.8 times over.
// CLOUDVIEW_SLAB_OUT=DIR keeps the images.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { writeFileSync } from 'node:fs';
import { root } from '../helpers.mjs';
import { launch, canvasPixels } from './harness.mjs';
import { skipNoChromium } from './util.mjs';

const W = 320, H = 160;
const DIMS = [32, 32, 8];
const SPACING = [1000, 1000, 50];
const KATRINA = [10000, 10000, 100];
const MAX_HF = 1.5;
const MAX_HF_THICK = 6;

/** The slab: a smooth bump across (zero on the outer 3 columns), a profile over the 8 levels;
 * the light's transmittance T rising gently to the top, or steeply (e-fold per level: a low sun
 * on a thick deck). */
function slab(steep) {
  const profile = [0, 0.3, 0.7, 1, 0.8, 0.5, 0.2, 0];
  const rho = new Float32Array(32 * 32 * 8), T = new Float32Array(rho.length);
  for (let k = 0, q = 0; k < 8; k++) for (let j = 0; j < 32; j++) for (let i = 0; i < 32; i++, q++) {
    const bx = i < 3 || i > 28 ? 0 : Math.sin((Math.PI * (i - 2)) / 27), by = j < 3 || j > 28 ? 0 : Math.sin((Math.PI * (j - 2)) / 27);
    rho[q] = profile[k] * bx * by;
    T[q] = steep ? Math.exp(-(7 - k)) : 0.5 + 0.06 * k; // lit from above: brighter at the top
  }
  return { rho, T };
}

/** High-frequency energy: the mean |second difference| of luminance, |L(x-1) - 2 L(x) + L(x+1)|,
 * along rows and along columns, over cloud pixels away from the cloud's edge (a pixel counts
 * when it and its 8 neighbours all differ from the background). A smooth image scores ~0 (its
 * gradient cancels), pixel-to-pixel noise scores twice its amplitude. img: RGBA rows bottom-up. */
function highFrequency(img, R = 2) {
  const lum = (x, y) => { const o = 4 * (y * img.w + x); return 0.2126 * img.data[o] + 0.7152 * img.data[o + 1] + 0.0722 * img.data[o + 2]; };
  const bg = lum(0, 0);
  const cloud = (x, y) => Math.abs(lum(x, y) - bg) > 4;
  const inner = (x, y) => { for (let dy = -R; dy <= R; dy++) for (let dx = -R; dx <= R; dx++) if (!cloud(x + dx, y + dy)) return false; return true; };
  let sum = 0, n = 0;
  for (let y = R; y < img.h - R; y++) for (let x = R; x < img.w - R; x++) {
    if (!inner(x, y)) continue;
    const c = 2 * lum(x, y);
    sum += Math.abs(lum(x - 1, y) + lum(x + 1, y) - c) + Math.abs(lum(x, y - 1) + lum(x, y + 1) - c);
    n += 2;
  }
  return { hf: n ? sum / n : Infinity, pairs: n };
}

/** RGBA rows bottom-up (readPixels) as RGB rows from the top (a PNG). */
function topDownRgb(img) {
  const out = new Uint8Array(img.w * img.h * 3);
  for (let y = 0; y < img.h; y++) for (let x = 0; x < img.w; x++) for (let c = 0; c < 3; c++) {
    out[3 * (y * img.w + x) + c] = img.data[4 * ((img.h - 1 - y) * img.w + x) + c];
  }
  return out;
}

describe('thin slab at a grazing angle (flat voxels): no cross-hatch', { skip: skipNoChromium }, () => {
  let b, server, base, slices, texture, voxelSizes, png;
  before(async () => {
    b = await launch();
    const { startServer } = await import(join(root, 'scripts', 'serve.mjs'));
    server = await startServer(0, '127.0.0.1', join(root, 'dist'));
    base = `http://127.0.0.1:${server.address().port}/`;
    slices = await import(join(join(root, 'dist'), 'render', 'slices.js'));
    texture = await import(join(root, 'dist', 'render', 'volume-texture.js'));
    ({ voxelSizes } = await import(join(root, 'dist', 'core', 'voxel-size.js')));
    png = await import(join(root, 'dist', 'cli', 'png.js'));
  });
  after(async () => {
    await b?.close();
    if (server) await new Promise((r) => server.close(r));
  });

  const camera = { eye: [0.35, -3, 0.55], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 40 };

  async function draw(spacing, params, steep) {
    const { rho, T } = slab(steep);
    const texels = texture.packRG16F(rho, T);
    const page = await b.page(W, H);
    await page.route('**/favicon.ico', (route) => route.fulfill({ status: 204, body: '' }));
    await page.goto(base + 'public/samples/index.json'); // any page of the modules' origin
    await page.setContent(`<canvas id="view" width="${W}" height="${H}"></canvas>`);
    await page.evaluate(async ([dims, texels, spacing, camera, params]) => {
      const { VolumeRenderer } = await import('/render/renderer.js');
      const canvas = document.getElementById('view');
      const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true, alpha: false });
      const r = new VolumeRenderer(gl);
      r.setVolume(dims, Uint16Array.from(texels), spacing);
      r.draw(camera, params, canvas.width, canvas.height);
      gl.finish();
    }, [DIMS, Array.from(texels), spacing, camera, params]);
    const img = await canvasPixels(page);
    assert.deepEqual(page.errors, []);
    await page.context().close();
    return img;
  }

  const medium = { light: { kind: 'directional', xyz: [0.3, 0.2, 1] }, sigmaT: 30 };
  const common = { jitter: -1, lightColor: [1, 1, 1], lightIntensity: 1, background: [0, 0, 0], medium, exposure: 2 };

  test('the auto policy keeps full resolution: the largest voxel spans pixels', () => {
    const dist = Math.hypot(...camera.eye);
    for (const spacing of [SPACING, KATRINA]) {
      const c = slices.chooseSlices('auto', 0, DIMS, dist, camera.fovDeg, W, true, voxelSizes(DIMS, spacing));
      assert.equal(c.lod, 0, `spacing ${spacing}: lod ${c.lod}, level 1 would halve the 8 levels`);
    }
    // Cubic voxels as small as a thin level still get level 1, as before.
    assert.equal(slices.chooseSlices('auto', 0, [640, 640, 640], dist, camera.fovDeg, W, true).lod, 1);
  });

  // 50 m levels at 60 slices: the lattice step crosses ~2.4 levels, as the page's footprint-sized
  // step does on the Katrina file at 960 pixels. 100 m levels under 10 km columns (Katrina's
  // proportions) at the auto policy's slices and texture level for this 320-pixel view.
  const cases = [
    { name: '1000 x 1000 x 50 m voxels, 60 slices', spacing: SPACING, sigmaT: 30, max: MAX_HF, choice: () => ({ slices: 60, lod: 0 }) },
    { name: '10 km x 10 km x 100 m voxels, auto slices', spacing: KATRINA, sigmaT: 150, max: MAX_HF,
      choice: () => slices.chooseSlices('auto', 0, DIMS, Math.hypot(...camera.eye), camera.fovDeg, W, true, voxelSizes(DIMS, KATRINA)) },
    { name: '10 km x 10 km x 100 m voxels, optically thick, auto slices', spacing: KATRINA, sigmaT: 20000, steep: true, max: MAX_HF_THICK,
      choice: () => slices.chooseSlices('auto', 0, DIMS, Math.hypot(...camera.eye), camera.fovDeg, W, true, voxelSizes(DIMS, KATRINA)) },
  ];
  for (const k of cases) {
    test(`per-pixel jitter, ${k.name}: high-frequency energy inside the layer below ${k.max}`, async (t) => {
      const c = k.choice();
      const img = await draw(k.spacing, { ...common, medium: { ...medium, sigmaT: k.sigmaT }, slices: c.slices, lod: c.lod }, k.steep);
      const r = highFrequency(img);
      t.diagnostic(`${k.name}: ${c.slices} slices, level ${c.lod}: mean |second difference| ${r.hf.toFixed(2)} over ${r.pairs} pixels x 2 inside the layer`);
      if (process.env.CLOUDVIEW_SLAB_OUT) { // a folder to keep the images in
        const file = join(process.env.CLOUDVIEW_SLAB_OUT, `thin-slab-${k.spacing[2]}m${k.steep ? '-thick' : ''}.png`);
        writeFileSync(file, png.encodePng(img.w, img.h, topDownRgb(img)));
        t.diagnostic(`image written to ${file}`);
      }
      assert.ok(r.pairs > 3000, `the layer covers the view (${r.pairs})`);
      assert.ok(r.hf < k.max, `mean |second difference| ${r.hf.toFixed(2)} >= ${k.max}: the thin layer aliases`);
    });
  }
});
