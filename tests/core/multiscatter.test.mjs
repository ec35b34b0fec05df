// Core.shadeMultiscatter (cv_shade_multiscatter, wasm/multiscatter.c) through the wasm build: the
// binding's buffers and defaults, the discrete energy balance, and errors. The physics is tested
// natively in tests/c/test_multiscatter.c.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root, core } from '../helpers.mjs';

const cv = await import(join(root, 'dist', 'core', 'cloudview.js'));
const { proceduralCloud } = await import(join(root, 'dist', 'formats', 'procedural.js'));

test('shadeMultiscatter: (M0, M1 vector) per voxel, balanced, level and cycles defaults', async () => {
  const c = await core();
  const dims = [32, 32, 32];
  const d = proceduralCloud(32, 32, 32, 3);
  c.sanitize(d);
  const light = { kind: 'directional', xyz: [0.4, -0.5, 0.8] };
  const T = c.shadePhysical(d, dims, light, 200).transmittance;
  const r = c.shadeMultiscatter(d, T, dims, light, 200, 0.999, 0.85);
  assert.equal(cv.MS_CHANNELS, 4);
  assert.equal(r.multiscatter.length, 4 * d.length);
  assert.equal(r.level, 0);
  assert.equal(r.cycles, cv.MULTISCATTER_CYCLES);
  assert.equal(r.stats.residuals.length, r.cycles);
  assert.ok(r.stats.residuals.at(-1) < 0.01 * r.stats.rhsNorm, 'the V-cycles converge');
  const s = r.stats;
  assert.ok(Math.abs(s.injected - s.absorbed - s.escaped) < 1e-3 * s.injected, `balance ${JSON.stringify(s)}`);
  let lit = 0;
  for (let i = 0; i < d.length; i++) {
    for (let q = 0; q < 4; q++) assert.ok(Number.isFinite(r.multiscatter[4 * i + q]));
    assert.ok(r.multiscatter[4 * i] >= 0);
    if (d[i] > 0 && r.multiscatter[4 * i] > 0) lit++;
  }
  assert.ok(lit > 0);
  // level 1: the same field on 2x2x2 blocks
  const h = c.shadeMultiscatter(d, T, dims, light, 200, 0.999, 0.85, { level: 1, cycles: 6 });
  let a = 0, b = 0;
  for (let i = 0; i < d.length; i++) if (d[i] > 0) { a += r.multiscatter[4 * i]; b += h.multiscatter[4 * i]; }
  // level 1 is brighter (its coarse boundary cells sit deeper; docs/models.md: 9 % RMS at 128^3, more here at 16^3)
  assert.ok(b > a && b < 1.5 * a, `level 1 mean ${b} vs level 0 ${a}`);
  assert.ok(h.peakBytes < r.peakBytes);
});

test('shadeMultiscatter: errors name the function', async () => {
  const c = await core();
  const d = new Float32Array(8).fill(0.5), T = new Float32Array(8).fill(1);
  const sun = { kind: 'directional', xyz: [0, 0, 1] };
  assert.throws(() => c.shadeMultiscatter(d, T, [2, 2, 2], sun, -1, 0.9, 0.6), /cv_shade_multiscatter: CV_ERR_PARAM/);
  assert.throws(() => c.shadeMultiscatter(d, T, [2, 2, 2], sun, 30, 0.9, 0.6, { cycles: 99 }), /CV_ERR_PARAM/);
  assert.throws(() => c.shadeMultiscatter(d, T, [2, 2, 2], { kind: 'directional', xyz: [0, 0, 0] }, 30, 0.9, 0.6), /CV_ERR_LIGHT/);
  assert.throws(() => c.shadeMultiscatter(d, T.subarray(1), [2, 2, 2], sun, 30, 0.9, 0.6), /need 8 values/);
  assert.throws(() => c.renderPhysical(d, T, [2, 2, 2], { eye: [3, 0, 0], target: [0, 0, 0] }, { light: sun, ms: 'volume' }, 4, 4),
    /ms 'volume' needs the multiscatter volume/);
});
