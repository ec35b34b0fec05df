// The WebGL2 ray-slicer against the CPU reference renderer (Core.render, wasm/render.c): the
// same grid, shading, view and quantization, drawn in the page (SwiftShader) and in Node;
// the two 8-bit RGB images must agree to a high PSNR.
//
// Why the images can differ at all: the shader marches in float32 where the reference uses
// doubles (ray directions, sample positions t_m = (m + j) ds, texel coordinates, the box
// entry that picks the first sample m0, the pow() of the opacity correction), and the GPU's
// trilinear filter of the RG8 texture works at the sampler's own precision (hardware often
// uses fixed-point weights of 8 or so fractional bits). Both sides sample the same 8-bit
// density and light (quantize8 here, packRG8 in the worker) and round the result to 8 bits
// the same way, so what is left is a few channel values off by one (rounding at a .5
// boundary) or a few levels (a sample that lands on the other side of the box entry or the
// early-termination threshold).
//
// Threshold: measured 85 and 97 dB for the two views below (SwiftShader in Debian's
// Chromium: all but a handful of the 147456 channel values exact). Genuine mismatches score
// far lower on the first view (measured by perturbing the CPU side): a missing y flip 18 dB,
// the fov off by 0.5 degree 35 dB, the pixel centres shifted by half a pixel 39 dB, jitter 0
// instead of 0.5 41 dB, the light 2 units off 41 dB, a white light instead of the page's
// colour 41 dB, 90 or 101 slices instead of 100 43 and 46 dB; skipping the 8-bit
// quantization on the CPU side gives 61 dB. 50 dB catches all the sample-position, camera
// and shading errors and leaves ~35 dB of margin for another rasterizer's precision.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { root, fixtures, core, readNrrdFile, tempDir } from '../helpers.mjs';
import { launch, waitReady, canvasPixels } from './harness.mjs';
import { skipNoChromium, cloudFraction } from './util.mjs';

const MIN_PSNR_DB = 50;
const W = 256, H = 192;

/** WebGL pixels (RGBA, bottom-up) as RGB rows from the top, like Core.render's output. */
function flipToRgb(img) {
  const out = new Uint8Array(img.w * img.h * 3);
  for (let y = 0; y < img.h; y++) {
    for (let x = 0; x < img.w; x++) {
      const s = 4 * ((img.h - 1 - y) * img.w + x), d = 3 * (y * img.w + x);
      out[d] = img.data[s]; out[d + 1] = img.data[s + 1]; out[d + 2] = img.data[s + 2];
    }
  }
  return out;
}

const rgba = (rgb) => Array.from({ length: (rgb.length / 3) * 4 }, (_, i) => (i % 4 === 3 ? 255 : rgb[(i >> 2) * 3 + (i % 4)]));

function psnr(a, b) {
  let se = 0, max = 0, off = 0;
  for (let i = 0; i < a.length; i++) {
    const d = a[i] - b[i];
    se += d * d;
    if (Math.abs(d) > max) max = Math.abs(d);
    if (d) off++;
  }
  const mse = se / a.length;
  return { db: mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse), max, off };
}

describe('WebGL vs CPU reference', { skip: skipNoChromium }, () => {
  let b, c, mod;
  before(async () => {
    b = await launch();
    c = await core();
    mod = {
      procedural: await import(join(root, 'dist', 'formats', 'procedural.js')),
      cloudview: await import(join(root, 'dist', 'core', 'cloudview.js')),
      transfer: await import(join(root, 'dist', 'app', 'transfer.js')),
      png: await import(join(root, 'dist', 'cli', 'png.js')),
    };
  });
  after(async () => { await b?.close(); });

  /** Opens the page on `fragment`, optionally loads a grid file into it, draws once more
   * synchronously and returns the page's image and the state and background it used. */
  async function gpuImage(fragment, file) {
    const page = await b.page(W, H);
    await page.goto(b.base + '#' + fragment);
    await waitReady(page);
    if (file) {
      await page.evaluate(([bytes, name]) => cloudview.view.load({ bytes: new Uint8Array(bytes), name }), [Array.from(file.bytes), file.name]);
      await waitReady(page);
    }
    const { state, background, dims } = await page.evaluate(() => {
      cloudview.view.drawNow();
      // The page gives CloudView no background, so this is the constructor's default.
      return { state: cloudview.view.state, background: cloudview.view.background, dims: cloudview.view.stats.dims };
    });
    const img = await canvasPixels(page);
    assert.deepEqual(page.errors, []);
    await page.context().close();
    assert.deepEqual([img.w, img.h], [W, H]);
    assert.ok(Array.isArray(background) && background.length === 3, 'the view\'s background colour');
    return { img, state, background, dims };
  }

  /** The same view on the CPU: transfer function, shading, 8-bit quantization, Core.render. */
  function cpuImage(values, dims, state, background) {
    const { applyTransfer } = mod.transfer;
    const { quantize8 } = mod.cloudview;
    const density = applyTransfer(state.tf, values); // the worker's step; the unit ramp is clamp(v, 0, 1)
    c.sanitize(density);
    const shaded = c.shadeThesis(density, dims, state.light, state.order);
    const up = state.up === 'y' ? [0, 1, 0] : [0, 0, 1];
    assert.equal(typeof state.slices, 'number', 'a fixed slice count');
    const view = { eye: state.camera, target: state.target, up, fovDeg: state.fov, slices: state.slices,
      jitter: state.jitter, lightColor: state.color, lightIntensity: state.intensity, background };
    // The texture holds round(clamp(x) * 255) of density and of the light fraction I.
    const image = c.render(quantize8(density), quantize8(shaded.intensity), dims, view, W, H);
    return mod.png.toRgb8(image.rgb);
  }

  function compare(t, name, gpu, cpu) {
    const r = psnr(gpu, cpu);
    t.diagnostic(`${name}: cloud covers ${(100 * cloudFraction({ w: W, h: H, data: rgba(gpu) })).toFixed(1)}% of the image`);
    t.diagnostic(`${name}: PSNR ${r.db.toFixed(1)} dB over RGB, ${r.off} of ${gpu.length} channel values differ, max |diff| ${r.max}`);
    if (!(r.db >= MIN_PSNR_DB)) {
      const dir = tempDir();
      writeFileSync(join(dir, `${name}.gpu.png`), mod.png.encodePng(W, H, gpu));
      writeFileSync(join(dir, `${name}.cpu.png`), mod.png.encodePng(W, H, cpu));
      t.diagnostic(`images written to ${dir}`);
    }
    assert.ok(r.db >= MIN_PSNR_DB, `${name}: PSNR ${r.db.toFixed(2)} dB < ${MIN_PSNR_DB} dB`);
  }

  test('procedural 64^3 sample, point light', async (t) => {
    const fragment = 'src=sample:procedural&light=40,30,10&camera=0,-3.5,1.5&target=0,0,0&up=z&fov=50&slices=100&jitter=0.5';
    const { img, state, background } = await gpuImage(fragment);
    assert.ok(cloudFraction(img) > 0.2, 'the cloud fills a good part of the view');
    assert.deepEqual(state.light, { kind: 'point', xyz: [40, 30, 10] });
    const values = mod.procedural.proceduralCloud(64, 64, 64, 7); // DEFAULT_SAMPLES.procedural
    compare(t, 'procedural', flipToRgb(img), cpuImage(values, [64, 64, 64], state, background));
  });

  test('non-cubic grid (64x32x16), sun, y up, off-centre target, coloured light', async (t) => {
    const path = join(fixtures, 'grids', 'cluster64x32x16.nrrd');
    const fragment = 'src=sample:procedural&sun=1,2,-3&camera=2.2,1.2,-2&target=0.1,0,0.05&up=y&fov=40&slices=80'
      + '&jitter=0.25&color=1,0.9,0.8&intensity=1.2';
    const { img, state, background, dims } = await gpuImage(fragment, { bytes: readFileSync(path), name: 'cluster64x32x16.nrrd' });
    assert.deepEqual(dims, [64, 32, 16]);
    assert.equal(state.up, 'y');
    assert.deepEqual(state.light, { kind: 'directional', xyz: [1, 2, -3] });
    assert.ok(cloudFraction(img) > 0.05, 'the cloud is in view');
    const grid = await readNrrdFile(path);
    compare(t, 'cluster64x32x16', flipToRgb(img), cpuImage(grid.data, grid.dims, state, background));
  });
});
