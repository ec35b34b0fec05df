// The physical model through the wasm core (Core.shadePhysical): closed forms, agreement with
// the exact reference, errors, and the options. The scheme itself is tested natively in
// tests/c/test_physical.c.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { core } from '../helpers.mjs';

const sun = (x, y, z) => ({ kind: 'directional', xyz: [x, y, z] });
const point = (x, y, z) => ({ kind: 'point', xyz: [x, y, z] });

test('empty grid and sigma_t = 0 give T = 1; peakBytes counts density, T and work', async () => {
  const c = await core();
  const dims = [9, 7, 5], n = 9 * 7 * 5;
  for (const light of [sun(0.2, -1, 0.4), point(3, -40, 20), point(0.1, 0.05, -0.1)]) {
    const r = c.shadePhysical(new Float32Array(n), dims, light, 5);
    assert.ok(r.transmittance.every((t) => t === 1));
    assert.ok(Number.isFinite(r.ms) && r.ms >= 0);
    assert.ok(r.peakBytes >= 2 * 4 * n + c.physicalWorkBytes(...dims));
    assert.ok(r.peakBytes <= 16 * n + 256, `peak ${r.peakBytes} bytes for ${n} voxels`);
  }
  const full = new Float32Array(n).fill(0.7);
  assert.ok(c.shadePhysical(full, dims, point(1, 2, 3), 0).transmittance.every((t) => t === 1));
});

test('a column under a sun straight above: Beer-Lambert of the piecewise linear density', async () => {
  const c = await core();
  const n = 40, h = 2 / n, sigma = 2.5;
  const d = Float32Array.from({ length: n }, (_, k) => (k % 7 === 0 ? 0 : ((k * 37) % 11) / 10));
  const r = c.shadePhysical(d, [1, 1, n], sun(0, 0, 1), sigma);
  for (let k = 0; k < n; k++) {
    let tau = 0.5 * d[n - 1];
    for (let m = k; m < n - 1; m++) tau += 0.5 * (d[m] + d[m + 1]);
    const want = Math.exp(-sigma * h * tau);
    assert.ok(Math.abs(r.transmittance[k] - want) <= 1e-6 * want, `k ${k}: ${r.transmittance[k]} vs ${want}`);
  }
});

test('agrees with the exact reference on a sphere (sun and point light)', async () => {
  const c = await core();
  const n = 32, h = 2 / n, dims = [n, n, n];
  const d = new Float32Array(n * n * n);
  for (let k = 0, q = 0; k < n; k++) for (let j = 0; j < n; j++) for (let i = 0; i < n; i++, q++) {
    const x = (i + 0.5) * h - 1, y = (j + 0.5) * h - 1, z = (k + 0.5) * h - 1;
    d[q] = x * x + y * y + z * z <= 0.36 ? 1 : 0;
  }
  for (const light of [sun(0.31, 0.53, 0.79), point(3, 2, 4), point(0.1, -0.05, 0.2)]) {
    const p = c.shadePhysical(d, dims, light, 2).transmittance;
    const e = c.shadeExact(d, dims, light, 2, 0.05).transmittance;
    let s = 0, cnt = 0;
    for (let q = 0; q < d.length; q++) if (d[q] > 0) { s += (p[q] - e[q]) ** 2; cnt++; }
    const rmse = Math.sqrt(s / cnt);
    assert.ok(rmse < 0.03, `${light.kind} ${light.xyz}: RMSE ${rmse}`);
  }
});

test('errors and options', async () => {
  const c = await core();
  const dims = [4, 4, 4], d = new Float32Array(64).fill(0.5);
  assert.throws(() => c.shadePhysical(d, dims, sun(0, 0, 1), -1), (e) => e.code === -9);
  assert.throws(() => c.shadePhysical(d, dims, sun(0, 0, 1), NaN), (e) => e.code === -9);
  assert.throws(() => c.shadePhysical(d, dims, sun(0, 0, 1), 2e6), (e) => e.code === -9);
  assert.throws(() => c.shadePhysical(d, dims, sun(0, 0, 0), 1), (e) => e.code === -3);
  assert.throws(() => c.shadePhysical(d, dims, point(NaN, 0, 0), 1), (e) => e.code === -3);
  assert.throws(() => c.shadePhysical(d, dims, { kind: 'spot', xyz: [0, 0, 1] }, 1), (e) => e.code === -5);
  assert.throws(() => c.shadePhysical(d, [4, 0, 4], sun(0, 0, 1), 1), (e) => e.code === -2);
  assert.throws(() => c.shadePhysical(d.subarray(1), dims, sun(0, 0, 1), 1), /need 64/);
  assert.equal(c.physicalWorkBytes(0, 1, 1), 0);
  const { bricks } = c.buildBricks(d, dims);
  const a = c.shadePhysical(d, dims, point(2, 1, 3), 3).transmittance;
  const b = c.shadePhysical(d, dims, point(2, 1, 3), 3, { bricks }).transmittance;
  assert.deepEqual(b, a, 'bricks change nothing');
});
