// Per-axis voxel spacing through the wasm wrappers (the schemes themselves are tested natively
// in tests/c/test_spacing.c): a homogeneous box has a closed form for every model that follows
// Beer-Lambert; the JS voxelSizes() matches the core's placement; bad spacing is refused; and
// the CPU render of a flat box has the box's proportions.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { core } from '../helpers.mjs';
import { voxelSizes, boxHalf, displaySpacing, spacingIsValid } from '../../dist/core/voxel-size.js';

const sun = (x, y, z) => ({ kind: 'directional', xyz: [x, y, z] });
const point = (x, y, z) => ({ kind: 'point', xyz: [x, y, z] });

/** Closed form: T = exp(-sigma c * path length inside the box toward the light). */
function homogeneousT(dims, spacing, light, sigma, c) {
  // Independent of voxelSizes(): the box's longest side is 2, in proportion to n * s.
  const len = dims.map((n, a) => n * spacing[a]);
  const m = Math.max(...len);
  const e = len.map((l) => l / m);
  const h = dims.map((n, a) => (2 * e[a]) / n);
  const out = [];
  for (let k = 0; k < dims[2]; k++) for (let j = 0; j < dims[1]; j++) for (let i = 0; i < dims[0]; i++) {
    const p = [(i + 0.5) * h[0] - e[0], (j + 0.5) * h[1] - e[1], (k + 0.5) * h[2] - e[2]];
    let u, limit = Infinity;
    if (light.kind === 'directional') u = light.xyz;
    else { u = light.xyz.map((v, a) => v - p[a]); limit = Math.hypot(...u); }
    const norm = Math.hypot(...u);
    u = u.map((v) => v / norm);
    let t = limit;
    for (let a = 0; a < 3; a++) {
      if (u[a] > 0) t = Math.min(t, (e[a] - p[a]) / u[a]);
      if (u[a] < 0) t = Math.min(t, (-e[a] - p[a]) / u[a]);
    }
    out.push(Math.exp(-sigma * c * t));
  }
  return out;
}

test('homogeneous box with uneven voxels: exact (any light) and physical (axis suns) match the closed form', async () => {
  const cv = await core();
  const dims = [7, 5, 4];
  const n = 7 * 5 * 4;
  const rho = new Float32Array(n).fill(0.4);
  for (const spacing of [[1, 1, 1], [3000, 3000, 100], [0.5, 2, 1.5]]) {
    for (const light of [sun(0, 0, 1), sun(0.3, -0.4, 0.85), point(0.2, 0.1, -0.05), point(2, -3, 1)]) {
      const want = homogeneousT(dims, spacing, light, 2, 0.4);
      const got = cv.shadeExact(rho, dims, light, 2, 0.25, { spacing }).transmittance;
      for (let q = 0; q < n; q++) assert.ok(Math.abs(got[q] - want[q]) < 2e-6, `exact ${spacing} ${JSON.stringify(light)} voxel ${q}: ${got[q]} vs ${want[q]}`);
    }
    for (const light of [sun(0, 0, 1), sun(-1, 0, 0), sun(0, 1, 0)]) {
      const want = homogeneousT(dims, spacing, light, 2, 0.4);
      const got = cv.shadePhysical(rho, dims, light, 2, { spacing }).transmittance;
      for (let q = 0; q < n; q++) assert.ok(Math.abs(got[q] - want[q]) < 2e-6, `physical ${spacing} voxel ${q}`);
    }
  }
});

test('spacing changes the result where it should, and scaling it changes nothing', async () => {
  const cv = await core();
  const dims = [8, 8, 8], n = 512;
  const rho = Float32Array.from({ length: n }, (_, q) => ((q * 7919) % 13) / 13);
  const light = point(0.3, 0.9, 1.7);
  const a = cv.shadePhysical(rho, dims, light, 5, { spacing: [1, 1, 0.2] }).transmittance;
  const b = cv.shadePhysical(rho, dims, light, 5, { spacing: [5, 5, 1] }).transmittance;
  const cube = cv.shadePhysical(rho, dims, light, 5).transmittance;
  assert.deepEqual(a, b);
  assert.ok(a.some((v, q) => Math.abs(v - cube[q]) > 1e-3), 'a flattened box shades differently from a cube');
  for (const [fn, run] of [
    ['thesis', (s) => cv.shadeThesis(rho, dims, light, 'radix', s).intensity],
    ['thesis-physical', (s) => cv.shadeThesisPhysical(rho, dims, light, 5, 'quick', s).intensity],
    ['exact', (s) => cv.shadeExact(rho, dims, light, 5, 0.5, { spacing: s }).transmittance],
  ]) assert.deepEqual(run([2, 4, 6]), run([1, 2, 3]), `${fn}: scale invariance`);
});

test('bad spacing is CV_ERR_SPACING from every export; voxelSizes mirrors the core', async () => {
  const cv = await core();
  const dims = [2, 2, 2], rho = new Float32Array(8);
  for (const s of [[0, 1, 1], [1, -2, 1], [1, 1, NaN], [1, Infinity, 1], [1, 1, 1e-7]]) {
    assert.equal(spacingIsValid(s), false);
    assert.throws(() => cv.shadeThesis(rho, dims, sun(0, 0, 1), 'quick', s), /CV_ERR_SPACING/);
    assert.throws(() => cv.shadePhysical(rho, dims, sun(0, 0, 1), 1, { spacing: s }), /CV_ERR_SPACING/);
    assert.throws(() => cv.shadeExact(rho, dims, sun(0, 0, 1), 1, 0.5, { spacing: s }), /CV_ERR_SPACING/);
    assert.throws(() => cv.render(rho, rho, dims, { eye: [0, -4, 0], target: [0, 0, 0] }, 2, 2, s), /CV_ERR_SPACING/);
  }
  assert.deepEqual(voxelSizes([4, 8, 2]), [0.25, 0.25, 0.25]);
  const flat = voxelSizes([10, 10, 10], [1, 1, 0.1]);
  [0.2, 0.2, 0.02].forEach((v, a) => assert.ok(Math.abs(flat[a] - v) < 1e-15, `voxelSizes axis ${a}: ${flat[a]}`));
  assert.deepEqual(boxHalf([48, 48, 56], [10000, 10000, 100]), [1, 1, 56 * 100 / 480000]);
  assert.deepEqual(displaySpacing([10000, 10000, 100], 'z', 10), [10000, 10000, 1000]);
  assert.deepEqual(displaySpacing([1, 50, 1], 'y', 2), [1, 100, 1]);
  assert.deepEqual(displaySpacing([1, 1, 0], 'z'), [1, 1, 1], 'unusable spacing falls back to cubic');
});

test('CPU render of a flat box: its silhouette has the box proportions', async () => {
  const cv = await core();
  const dims = [16, 16, 16], n = 4096;
  const ones = new Float32Array(n).fill(1);
  const W = 160, H = 160;
  const view = { eye: [0, -400, 0], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 0.5, slices: 100 };
  const img = cv.render(ones, ones, dims, view, W, H, [1, 1, 0.25]).rgb;
  let rows = 0, cols = 0;
  for (let y = 0; y < H; y++) if (img[3 * (y * W + W / 2)] > 0.5) rows++;
  for (let x = 0; x < W; x++) if (img[3 * ((H / 2) * W + x)] > 0.5) cols++;
  assert.ok(cols > 40, `${cols} columns`);
  assert.ok(Math.abs(rows * 4 - cols) <= 4, `${rows} rows x ${cols} columns: want a 4:1 box`);
});
