// The GPU sun sweep (src/render/gpu-sweep.ts, WebGL2 in SwiftShader) against the wasm sweep
// (Core.shadePhysical, wasm/physical.c) in the same page: same scheme, same float32 densities,
// so T may differ only by rounding.
//
// The bound: the sweep is non-expansive (T_K = H_K times a convex combination of the previous
// slab's G, H <= 1), so an error made in one slab is carried on, never amplified, and the
// errors of the n_a slabs along a path add up. Per slab the GPU rounds three lerps (<= 1.5 ulp
// of 1 each), exp (GLSL ES 3.00 highp: 3 + 2|x| ulp relative, times T e^x, at most ~3 ulp of
// 1 in absolute terms), two products (0.5 ulp each) and uK = -sigma_t len / 2 (relative 2^-24,
// i.e. tau 2^-24 relative in T, at most 2^-24 / e); the wasm works in doubles but stores T
// and G as floats (0.5 ulp each). About 10 ulp of 1 per slab: |T_gpu - T_wasm| <= 10 n_a 2^-24
// (2.9e-5 for 48 slabs). Measured (SwiftShader in Debian's Chromium): at most 2.5e-6 on the
// procedural cloud (oblique sun along +x, tau 1), 1.2e-6 on RICO and 9.5e-7 on the WRF field,
// about 1 ulp per slab: the rounding errors do not all point the same way. A sweep in the
// wrong direction along the dominant axis (its sign flipped) or with a lateral component's
// sign flipped is off by 0.71 to 1.0 (asserted > 0.05), four orders beyond the bound.
//
// Then the renderer: the physical path drawn from the GPU textures (setGpuVolume) against the
// same path drawn from RG16F texels of the wasm T (setVolume). They differ by the half-float
// rounding of density and T in the RG16F texture (a few 8-bit levels at most; measured 69 dB),
// while the image of another sun differs by ~100 levels (< 35 dB).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { root, fixtures, readNrrdFile } from '../helpers.mjs';
import { launch } from './harness.mjs';
import { openSweepPage } from './gpu-sweep-page.mjs';
import { skipNoChromium } from './util.mjs';

const { sunSweep } = await import(join(root, 'dist', 'render', 'gpu-sweep.js'));

const ULP1 = 2 ** -24;
const bound = (slabs) => 10 * slabs * ULP1;
const WRONG_MIN = 0.05;

const sun = (x, y, z) => ({ kind: 'directional', xyz: [x, y, z] });
const LIGHTS = {
  'straight down': sun(0, 0, 1),
  'oblique, along +z': sun(0.3, 0.2, 1),
  'oblique, along +x': sun(1, 0.4, 0.3),
  'oblique, along -x': sun(-1, -0.5, 0.2),
  'oblique, along -y': sun(-0.2, -1, 0.5),
  'from below': sun(0.1, -0.3, -1),
};
const TAUS = [0, 1, 10, 100];

const base64 = (f32) => Buffer.from(f32.buffer, f32.byteOffset, f32.byteLength).toString('base64');

/** Densities scaled to [0, 1] by their maximum (what the page's unit transfer function gives). */
function normalised(values) {
  let max = 0;
  for (const v of values) if (v > max) max = v;
  return Float32Array.from(values, (v) => (v > 0 ? v / max : 0));
}

describe('GPU sweep vs wasm sweep', { skip: skipNoChromium }, () => {
  let b, page;
  before(async () => {
    b = await launch();
    page = await openSweepPage(b);
  });
  after(async () => { await b?.close(); });

  async function check(t, name, src, spacing) {
    const cases = [];
    for (const [label, light] of Object.entries(LIGHTS)) {
      const { axis: [a, lateral] } = sunSweep(src.dims, light.xyz, 1, spacing);
      for (const tau of TAUS) {
        // at tau 10: a wrong sweep, the dominant axis's sign flipped (or a lateral one's, for an oblique sun)
        const wrong = tau !== 10 ? undefined : label.startsWith('oblique') && light.xyz[lateral] !== 0 ? lateral : a;
        cases.push({ label, light, tau, wrong });
      }
    }
    const results = await page.evaluate(([s, sp, c]) => window.sweepPage.compare(s, sp, c), [src, spacing, cases]);
    assert.ok(results, 'EXT_color_buffer_float and OES_texture_float_linear (SwiftShader has both)');
    let worst = 0;
    for (let i = 0; i < cases.length; i++) {
      const c = cases[i], r = results[i], B = bound(r.slabs);
      worst = Math.max(worst, r.max);
      t.diagnostic(`${name}, ${c.label}, tau ${c.tau}: axis ${'xyz'[r.axis]}${r.sa > 0 ? '+' : '-'}, ${r.slabs} slabs, ` +
        `sigma_t ${r.sigmaT.toPrecision(4)}, min T ${r.minT.toExponential(1)}: max |dT| ${r.max.toExponential(2)} (bound ${B.toExponential(2)})` +
        (r.wrongMax !== undefined ? `; ${'xyz'[c.wrong]} sign flipped: ${r.wrongMax.toFixed(3)}` : ''));
      assert.ok(r.max <= B, `${name}, ${c.label}, tau ${c.tau}: max |dT| ${r.max} > ${B}`);
      if (c.tau === 0) assert.equal(r.max, 0, 'sigma_t 0: T = 1 everywhere');
      if (r.wrongMax !== undefined) assert.ok(r.wrongMax > WRONG_MIN, `${name}, ${c.label}: a wrong sweep is only ${r.wrongMax} off`);
    }
    t.diagnostic(`${name}: worst max |dT| ${worst.toExponential(2)}`);
    assert.deepEqual(page.errors, []);
  }

  test('procedural cloud 48^3', async (t) => {
    await check(t, 'procedural 48^3', { procedural: 7, dims: [48, 48, 48] });
  });

  test('RICO LES 32x37x26 (liquid water, spacing 20, 20, 40 m)', async (t) => {
    const grid = await readNrrdFile(join(fixtures, 'real', 'rico32x37x26_lwc.nrrd'));
    assert.deepEqual(grid.dims, [32, 37, 26]);
    await check(t, 'RICO', { dims: grid.dims, base64: base64(normalised(grid.data)) }, [20, 20, 40]);
  });

  test('WRF Katrina QCLOUD 48x48x14 (cubic voxels)', async (t) => {
    const raw = readFileSync(join(fixtures, 'real', 'QCLOUD_t2_48x48x14_f32le.raw'));
    const values = new Float32Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.byteLength));
    await check(t, 'WRF', { dims: [48, 48, 14], base64: base64(normalised(values)) });
  });

  test('the renderer draws the physical path from the GPU textures', async (t) => {
    const camera = { eye: [0, -3.5, 1.5], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 45 };
    const r = await page.evaluate(([cam]) => window.sweepPage.images({ procedural: 7, dims: [48, 48, 48] }, undefined,
      { kind: 'directional', xyz: [0.3, 0.2, 1] }, 30, cam, { kind: 'directional', xyz: [1, 0.4, -0.3] }), [camera]);
    assert.equal(r.error, 0, 'no GL error');
    const psnr = (x, y) => {
      let se = 0, n = 0, max = 0;
      for (let i = 0; i < x.length; i++) {
        if (i % 4 === 3) continue;
        const d = x[i] - y[i];
        se += d * d; n++; max = Math.max(max, Math.abs(d));
      }
      return { db: se ? 10 * Math.log10((255 * 255 * n) / se) : Infinity, max };
    };
    const lit = r.wasm.filter((v, i) => i % 4 !== 3 && v > 10).length / (0.75 * r.wasm.length);
    const same = psnr(r.gpu, r.wasm), other = psnr(r.gpuOther, r.wasm);
    t.diagnostic(`cloud covers ${(100 * lit).toFixed(0)}% of the image; GPU textures vs RG16F of the wasm T: ${same.db.toFixed(1)} dB, `
      + `max ${same.max} levels; another sun: ${other.db.toFixed(1)} dB, max ${other.max}`);
    assert.ok(lit > 0.2, 'the cloud fills a good part of the view');
    assert.ok(same.db >= 55 && same.max <= 6, `GPU textures vs wasm texels: ${same.db} dB, max ${same.max}`);
    assert.ok(other.db < 35, `another sun's T shows (${other.db} dB)`);
    assert.deepEqual(page.errors, []);
  });
});
