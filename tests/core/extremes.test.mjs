// Numerical stability of the wasm core at the extremes: light very near, inside, far, at
// infinity; tiny and thin grids; empty, opaque and NaN/Inf-laden densities.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { core, maxAbsDiff } from '../helpers.mjs';

const DISTANCES = [1.01, 2, 25, 75, 1e2, 1e3, 1e6, 1e9];
const DIRECTIONS = {
  '+x': [1, 0, 0], '-y': [0, -1, 0], '+z': [0, 0, 1], 'diag': [1, 1, 1], 'diag2': [-1, 1, -1],
  'irrational': [Math.E / 4, 1 / Math.PI, -Math.SQRT1_2],
};
const unit = (v) => { const l = Math.hypot(...v); return v.map((x) => x / l); };

function seeded(seed) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s ^ (s >>> 15), 0x2c1b3c6d) + 0x9e3779b9) >>> 0) / 4294967296);
}

function fill(n, kind, rand) {
  const d = new Float32Array(n);
  for (let i = 0; i < n; i++) {
    if (kind === 'empty') d[i] = 0;
    else if (kind === 'one') d[i] = 1;
    else if (kind === 'nan') d[i] = i % 7 === 0 ? NaN : i % 11 === 0 ? Infinity : i % 13 === 0 ? -Infinity : rand();
    else d[i] = rand() < 0.3 ? 0 : rand();
  }
  return d;
}

function assertInRange(r, label) {
  for (let i = 0; i < r.transmittance.length; i++) {
    const T = r.transmittance[i], I = r.intensity[i];
    if (!(Number.isFinite(T) && T >= 0 && T <= 1 && Number.isFinite(I) && I >= 0)) {
      assert.fail(`${label}: voxel ${i} has T=${T}, I=${I}`);
    }
  }
}

test('every output is finite and in range at every distance, direction, grid and fill', async () => {
  const c = await core();
  const rand = seeded(1);
  const grids = [[1, 1, 1], [1, 1, 64], [64, 1, 1], [200, 3, 7], [12, 12, 12]];
  let cases = 0;
  for (const dims of grids) {
    const n = dims[0] * dims[1] * dims[2];
    for (const kind of ['empty', 'one', 'nan', 'random']) {
      const density = fill(n, kind, rand);
      for (const [name, dir] of Object.entries(DIRECTIONS)) {
        const u = unit(dir);
        const lights = [...DISTANCES.map((r) => ({ kind: 'point', xyz: u.map((x) => x * r) })), { kind: 'directional', xyz: u }];
        for (const light of lights) {
          for (const order of ['quick', 'radix', 'slab']) {
            assertInRange(c.shadeThesis(density, dims, light, order), `${dims} ${kind} ${name} ${light.kind} ${light.xyz} ${order}`);
            cases++;
          }
        }
      }
    }
  }
  assert.ok(cases > 2000);
});

test('light inside the grid and at its centre stays finite; quick and radix agree bit for bit', async () => {
  const c = await core();
  const rand = seeded(2);
  const dims = [17, 13, 11];
  const density = fill(17 * 13 * 11, 'random', rand);
  for (const xyz of [[0, 0, 0], [0.1, -0.2, 0.05], [0.5, 0.5, 0.3], [-0.99, 0.7, -0.6]]) {
    const light = { kind: 'point', xyz };
    const q = c.shadeThesis(density, dims, light, 'quick');
    const r = c.shadeThesis(density, dims, light, 'radix');
    assertInRange(q, `inside ${xyz}`);
    assert.deepEqual(new Uint8Array(q.transmittance.buffer), new Uint8Array(r.transmittance.buffer));
    assert.deepEqual(new Uint8Array(q.intensity.buffer), new Uint8Array(r.intensity.buffer));
    // The voxels nearest the light see it unshadowed.
    let maxT = 0;
    for (const t of r.transmittance) maxT = Math.max(maxT, t);
    assert.equal(maxT, 1);
  }
});

test('quick and radix are bit-identical on many grids and lights', async () => {
  const c = await core();
  const rand = seeded(3);
  for (const dims of [[32, 32, 32], [64, 1, 1], [3, 200, 7], [31, 17, 9]]) {
    const density = fill(dims[0] * dims[1] * dims[2], 'random', rand);
    for (const light of [{ kind: 'point', xyz: [0, 50, 0] }, { kind: 'point', xyz: [40, 30, 10] },
      { kind: 'point', xyz: [1e6, 2e6, -3e6] }, { kind: 'directional', xyz: [0, 0, 1] },
      { kind: 'directional', xyz: [0.31, -0.53, 0.79] }]) {
      const q = c.shadeThesis(density, dims, light, 'quick');
      const r = c.shadeThesis(density, dims, light, 'radix');
      assert.equal(maxAbsDiff(q.transmittance, r.transmittance), 0, `${dims} ${light.xyz}`);
      assert.equal(Buffer.compare(Buffer.from(q.intensity.buffer), Buffer.from(r.intensity.buffer)), 0);
    }
  }
});

test('as the point light recedes, results converge to the directional light', async (t) => {
  const c = await core();
  const rand = seeded(4);
  const dims = [24, 24, 24];
  const density = fill(24 ** 3, 'random', rand);
  const report = [];
  for (const [name, dir] of Object.entries(DIRECTIONS)) {
    const u = unit(dir);
    const sun = c.shadeThesis(density, dims, { kind: 'directional', xyz: u }, 'radix');
    const errs = DISTANCES.map((r) => {
      const p = c.shadeThesis(density, dims, { kind: 'point', xyz: u.map((x) => x * r) }, 'radix');
      return { r, T: maxAbsDiff(p.transmittance, sun.transmittance), I: maxAbsDiff(p.intensity, sun.intensity) };
    });
    report.push(`${name}: ` + errs.map((e) => `R=${e.r}: T ${e.T.toExponential(1)} I ${e.I.toExponential(1)}`).join(', '));
    if (name === 'irrational') {
      // A generic direction has no neighbour exactly perpendicular to it: far enough away the
      // upstream sets agree with the sun's, and only the blur's 1/R term remains.
      const at = (r) => errs.find((e) => e.r === r);
      assert.ok(at(1e3).T < 1e-6, `T at 1e3: ${at(1e3).T}`);
      assert.ok(at(1e9).T === 0, `T at 1e9: ${at(1e9).T}`);
      assert.ok(at(1e9).I < 1e-5, `I at 1e9: ${at(1e9).I}`);
      assert.ok(at(1e6).I < at(1e2).I, 'intensity error shrinks with distance');
    }
  }
  // Along an axis or a diagonal, neighbours exactly perpendicular to the light tie for the
  // sun (neither is upstream) but never for a point light, however far: there the limit is
  // not the sun's result (see docs/models.md, "Far lights"). Reported, not asserted.
  t.diagnostic('max |point - directional| by distance:\n' + report.join('\n'));
});
