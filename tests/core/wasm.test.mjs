// The wasm module itself: no imports, the exports the wrapper mirrors, and its constants.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { root, core } from '../helpers.mjs';

test('cloudview.wasm has no imports and exports the C API', async () => {
  const m = await WebAssembly.compile(readFileSync(join(root, 'dist', 'cloudview.wasm')));
  assert.equal(WebAssembly.Module.imports(m).length, 0);
  const names = WebAssembly.Module.exports(m).map((e) => e.name);
  for (const fn of ['cv_sbrk', 'cv_voxel_count', 'cv_sanitize', 'cv_thesis_work_bytes', 'cv_shade_thesis',
    'cv_thesis_blur', 'cv_thesis_constant', 'memory']) {
    assert.ok(names.includes(fn), `missing export ${fn}`);
  }
});

test('thesis constant is 3/8 (1 - sqrt(pi)/2)', async () => {
  const c = await core();
  assert.ok(Math.abs(c.thesisConstant() - 0.375 * (1 - Math.sqrt(Math.PI) / 2)) < 1e-15);
});

test('sanitize replaces NaN/Inf and clamps, counting each', async () => {
  const c = await core();
  const v = new Float32Array([0.5, NaN, Infinity, -Infinity, -0.25, 1.5, 0, 1]);
  const r = c.sanitize(v);
  assert.deepEqual([...v], [0.5, 0, 1, 0, 0, 1, 0, 1]);
  assert.deepEqual(r, { replaced: 3, clamped: 2 });
});

test('heap is given back after each call (no leak across 50 shades)', async () => {
  const c = await core();
  const before = c.exports.cv_sbrk(0);
  const d = new Float32Array(16 * 16 * 16).fill(0.5);
  for (let i = 0; i < 50; i++) c.shadeThesis(d, [16, 16, 16], { kind: 'point', xyz: [0, 50, 0] }, 'radix');
  assert.equal(c.exports.cv_sbrk(0), before);
});

test('core errors surface as CoreError with the code name', async () => {
  const c = await core();
  const d = new Float32Array(8);
  assert.throws(() => c.shadeThesis(d, [2, 2, 2], { kind: 'point', xyz: [NaN, 0, 0] }, 'radix'), /CV_ERR_LIGHT/);
  assert.throws(() => c.shadeThesis(d, [2, 2, 2], { kind: 'directional', xyz: [0, 0, 0] }, 'radix'), /CV_ERR_LIGHT/);
  assert.throws(() => c.shadeThesis(d, [2, 2, 0], { kind: 'point', xyz: [0, 0, 5] }, 'radix'), /CV_ERR_DIMS/);
  assert.throws(() => c.shadeThesis(d, [3, 2, 2], { kind: 'point', xyz: [0, 0, 5] }, 'radix'), /density has 8 values/);
});
