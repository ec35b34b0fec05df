// The wasm core, run through the CLI's code path (`cloudview shade ... -o OUT.nrrd`), against
// the independent float64 NumPy reference in tests/fixtures (scripts/fixtures/).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fixtures, runCli, readNrrdFile, tempDir, maxAbsDiff } from '../helpers.mjs';

const manifest = JSON.parse(readFileSync(join(fixtures, 'manifest.json'), 'utf8'));
const TOLERANCE = 1e-4;

for (const c of manifest.cases) {
  const lightFlag = c.light.kind === 'point' ? '--light' : '--sun';
  for (const order of ['quick', 'radix', 'slab']) {
    test(`${c.name} (${order}) matches the NumPy reference`, async (t) => {
      const dir = tempDir();
      const errors = {};
      for (const field of ['intensity', 'transmittance']) {
        const out = join(dir, `${field}.nrrd`);
        const r = await runCli(['shade', join(fixtures, c.grid), lightFlag, c.light.xyz.join(','),
          '--order', order, '--field', field, '-o', out, '--json']);
        assert.equal(r.code, 0);
        assert.deepEqual(r.json.dims, c.dims);
        assert.equal(r.json.order, order);
        const got = await readNrrdFile(out);
        const want = await readNrrdFile(join(fixtures, c[field]));
        assert.deepEqual(got.dims, want.dims);
        errors[field] = maxAbsDiff(got.data, want.data);
      }
      t.diagnostic(`max abs error: intensity ${errors.intensity.toExponential(2)}, transmittance ${errors.transmittance.toExponential(2)}`);
      const axisSun = c.light.kind === 'directional' && c.light.xyz.filter((v) => v !== 0).length === 1;
      if (order === 'slab' && !axisSun) {
        // The sort-free order is an approximation, measured (here and in the benchmark), not
        // matched; it must still give a transmittance in [0, 1].
        const got = await readNrrdFile(join(dir, 'transmittance.nrrd'));
        assert.ok(got.data.every((v) => v >= 0 && v <= 1));
      } else {
        // quick and radix are exact; so is slab under an axis-aligned sun, where the planes
        // perpendicular to the light are exactly the distance order.
        assert.ok(errors.intensity <= TOLERANCE, `intensity error ${errors.intensity}`);
        assert.ok(errors.transmittance <= TOLERANCE, `transmittance error ${errors.transmittance}`);
      }
    });
  }
}
