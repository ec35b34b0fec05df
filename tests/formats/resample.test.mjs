// Uneven vertical levels onto an even grid (src/formats/resample.ts) and WRF heights
// (src/formats/wrf.ts): a field linear in height must come out exactly linear (linear
// interpolation reproduces it), the new level count follows the documented rule, and even
// levels pass through untouched.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { resampleLevels, levelsAreEven, evenLevelCount, MAX_LEVEL_FACTOR } from '../../dist/formats/resample.js';
import { wrfLevels } from '../../dist/formats/wrf.js';

function grid(dims, levels, f) {
  const [nx, ny, nz] = dims;
  const data = new Float32Array(nx * ny * nz);
  for (let k = 0; k < nz; k++) for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++) data[i + nx * (j + ny * k)] = f(i, j, levels[k]);
  return { dims, data, valueType: 'float32', spacing: [100, 100, (levels[nz - 1] - levels[0]) / (nz - 1)], format: 'test', name: 't', meta: {}, levels };
}

test('a field linear in height survives resampling exactly; spacing and count follow the rule', () => {
  const levels = [30, 90, 180, 320, 520, 800, 1200, 1800, 2700, 4000];
  const g = grid([3, 2, levels.length], levels, (i, j, z) => i + 10 * j + 0.001 * z);
  const r = resampleLevels(g);
  const mz = evenLevelCount(levels);
  assert.equal(mz, Math.min(Math.ceil((4000 - 30) / 60) + 1, MAX_LEVEL_FACTOR * levels.length));
  assert.deepEqual(r.dims, [3, 2, mz]);
  assert.equal(r.levels, undefined);
  const dz = (4000 - 30) / (mz - 1);
  assert.ok(Math.abs(r.spacing[2] - dz) < 1e-9);
  for (let m = 0; m < mz; m++) for (let j = 0; j < 2; j++) for (let i = 0; i < 3; i++) {
    const want = i + 10 * j + 0.001 * (30 + m * dz);
    assert.ok(Math.abs(r.data[i + 3 * (j + 2 * m)] - want) < 1e-4, `level ${m}`);
  }
  assert.match(r.meta.resampled, /10 uneven levels/);
});

test('even levels, no levels, and two levels pass through', () => {
  const even = grid([2, 2, 5], [0, 10, 20, 30, 40], () => 1);
  assert.ok(levelsAreEven(even.levels));
  const r = resampleLevels(even);
  assert.equal(r.data, even.data);
  assert.equal(r.levels, undefined);
  const none = { ...even, levels: undefined };
  assert.equal(resampleLevels(none), none);
  assert.ok(levelsAreEven([0, 5]));
});

test('WRF heights: mass levels halfway between the w levels of (PH + PHB) / 9.81, domain mean', async () => {
  const [nx, ny, ns] = [3, 2, 5];
  const wz = [0, 100, 300, 700, 1500];
  // PH varies over the domain; its mean per level plus PHB gives wz * 9.81.
  const ph = new Float32Array(nx * ny * ns), phb = new Float32Array(nx * ny * ns);
  for (let k = 0; k < ns; k++) for (let q = 0; q < nx * ny; q++) {
    const wiggle = (q % 2 === 0 ? 1 : -1) * 5;
    ph[k * nx * ny + q] = wiggle;
    phb[k * nx * ny + q] = wz[k] * 9.81;
  }
  const vars = {
    PH: { dims: [nx, ny, ns], data: ph }, PHB: { dims: [nx, ny, ns], data: phb },
  };
  const ds = {
    name: 'wrf', format: 'test', defaultVariable: 'QCLOUD',
    variables: [{ name: 'QCLOUD', dims: [nx, ny, ns - 1], times: 1 }, { name: 'PH', dims: [nx, ny, ns], times: 1 }, { name: 'PHB', dims: [nx, ny, ns], times: 1 }],
    read: async (v) => ({ dims: vars[v].dims, data: vars[v].data, valueType: 'float32', spacing: [1, 1, 1], format: 'test', name: 'wrf', meta: {} }),
  };
  const q = { dims: [nx, ny, ns - 1], data: new Float32Array(nx * ny * (ns - 1)), valueType: 'float32', spacing: [10000, 10000, 1], format: 'test', name: 'wrf', meta: {} };
  const g = await wrfLevels(ds, q, 'QCLOUD', 0);
  const want = [50, 200, 500, 1100];
  g.levels.forEach((z, k) => assert.ok(Math.abs(z - want[k]) < 1e-3, `level ${k}: ${z}`));
  assert.ok(Math.abs(g.spacing[2] - (1100 - 50) / 3) < 1e-3);
  assert.equal(g.spacing[0], 10000);
  // A staggered variable gets the w levels themselves; other shapes pass through.
  const w = await wrfLevels(ds, { ...q, dims: [nx, ny, ns], data: new Float32Array(nx * ny * ns) }, 'W', 0);
  w.levels.forEach((z, k) => assert.ok(Math.abs(z - wz[k]) < 1e-3));
  const other = { ...q, dims: [7, 7, 4] };
  assert.equal(await wrfLevels(ds, other, 'X', 0), other);
});
