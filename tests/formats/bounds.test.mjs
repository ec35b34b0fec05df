// The non-empty box: formats/grid.ts voxelBounds (the scan) and core/voxel-size.ts worldBox (its
// world box) give what the renderer's nonEmptyBox (src/render/renderer.ts) and the first camera
// (src/view/first-camera.ts, which now calls worldBox) compute, bit for bit.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const { voxelBounds, nonEmptyBox } = await import(join(root, 'dist', 'formats', 'grid.js'));
const { worldBox, voxelSizes } = await import(join(root, 'dist', 'core', 'voxel-size.js'));
const renderer = await import(join(root, 'dist', 'render', 'renderer.js'));

function rng(seed) {
  let s = seed >>> 0;
  return () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32);
}

/** A grid with a few filled voxels (or none), values including the odd ones. */
function grid(rand, dims, odd) {
  const n = dims[0] * dims[1] * dims[2];
  const data = new Float32Array(n);
  const count = Math.floor(rand() * 6);
  for (let c = 0; c < count; c++) data[Math.floor(rand() * n)] = odd ? [NaN, -1, Infinity, -Infinity, 0.5][c % 5] : 0.1 + rand();
  return data;
}

test('voxelBounds is nonEmptyBox\'s scan: finite values > 0', () => {
  const rand = rng(7);
  for (let t = 0; t < 200; t++) {
    const dims = [1 + Math.floor(rand() * 9), 1 + Math.floor(rand() * 9), 1 + Math.floor(rand() * 9)];
    const data = grid(rand, dims, t % 2 === 1);
    const b = voxelBounds(data, dims);
    assert.deepEqual(nonEmptyBox(data, dims), b);
    let expect = null;
    for (let k = 0, idx = 0; k < dims[2]; k++) for (let j = 0; j < dims[1]; j++) for (let i = 0; i < dims[0]; i++, idx++) {
      const v = data[idx];
      if (!(v > 0 && v < Infinity)) continue;
      expect = expect ? [Math.min(expect[0], i), Math.min(expect[1], j), Math.min(expect[2], k), Math.max(expect[3], i),
        Math.max(expect[4], j), Math.max(expect[5], k)] : [i, j, k, i, j, k];
    }
    assert.deepEqual(b, expect);
  }
});

test('worldBox(voxelBounds(texels, dims, stride, \'nonzero\'), dims, spacing, 0.5) is the renderer\'s nonEmptyBox', () => {
  const rand = rng(11);
  for (let t = 0; t < 300; t++) {
    const dims = [1 + Math.floor(rand() * 12), 1 + Math.floor(rand() * 12), 1 + Math.floor(rand() * 12)];
    const spacing = t % 3 === 0 ? undefined : [0.5 + rand() * 3, 0.5 + rand() * 3, 0.01 + rand() * 5];
    const data = grid(rand, dims, t % 4 === 3);
    const n = data.length;
    const cases = [[data, 1]];
    const rg8 = new Uint8Array(2 * n), rg16 = new Uint16Array(2 * n);
    for (let i = 0; i < n; i++) {
      const v = data[i] > 0 ? Math.min(1, data[i]) : 0;
      rg8[2 * i] = Math.round(v * 255); rg8[2 * i + 1] = 255;
      rg16[2 * i] = v > 0 ? 0x3c00 : 0; rg16[2 * i + 1] = 0x3c00;
    }
    cases.push([rg8, 2], [rg16, 2]);
    for (const [texels, stride] of cases) {
      const b = voxelBounds(texels, dims, stride, 'nonzero');
      const ours = b && worldBox(b, dims, spacing, 0.5);
      assert.deepEqual(ours, renderer.nonEmptyBox(dims, texels, spacing, stride), `dims ${dims}, stride ${stride}`);
    }
  }
});

test('worldBox(bounds, dims, spacing) is the framing\'s box of the voxels\' faces', () => {
  const rand = rng(3);
  for (let t = 0; t < 300; t++) {
    const dims = [1 + Math.floor(rand() * 300), 1 + Math.floor(rand() * 300), 1 + Math.floor(rand() * 80)];
    const spacing = t % 3 === 0 ? undefined : [100 + rand() * 3000, 100 + rand() * 3000, 10 + rand() * 500];
    const b = [0, 1, 2].map((a) => Math.floor(rand() * dims[a]));
    for (let a = 0; a < 3; a++) b.push(b[a] + Math.floor(rand() * (dims[a] - b[a])));
    // as src/view/first-camera.ts wrote it before it called worldBox
    const h = voxelSizes(dims, spacing);
    const lo = [0, 1, 2].map((a) => b[a] * h[a] - (dims[a] * h[a]) / 2);
    const hi = [0, 1, 2].map((a) => (b[a + 3] + 1) * h[a] - (dims[a] * h[a]) / 2);
    assert.deepEqual(worldBox(b, dims, spacing), { min: lo, max: hi });
  }
});
