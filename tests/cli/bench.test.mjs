// The benchmark runs end to end on tiny grids and writes its tables, JSON and plots (speed is
// not asserted anywhere: timings are for the benchmark, not the tests).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { spawnCli, tempDir } from '../helpers.mjs';

test('cloudview bench writes orders and models results, with errors against exact', () => {
  const out = tempDir();
  const r = spawnCli(['bench', '--quick', '--sizes', '8,16', '--repeats', '1', '--no-real', '--out', out], { timeout: 120000 });
  assert.equal(r.status, 0, r.stderr);
  for (const f of ['thesis-orders.json', 'thesis-orders.md', 'models.json', 'models.md', 'pareto.svg', 'growth.svg', 'README.md']) {
    assert.ok(existsSync(join(out, f)), f);
  }
  const m = JSON.parse(readFileSync(join(out, 'models.json'), 'utf8'));
  assert.equal(m.rows.length, 2 * 9);
  const row = (grid, v) => m.rows.find((x) => x.grid === grid && x.variant === v);
  // The reference against itself is exact; everything else is measured against it.
  assert.equal(row('procedural 16^3', 'exact-h/4').rmseT, 0);
  assert.ok(row('procedural 16^3', 'exact-h/2').rmseT < row('procedural 16^3', 'exact-h').rmseT, 'a finer step is closer');
  assert.ok(row('procedural 16^3', 'physical').rmseT < row('procedural 16^3', 'thesis-radix').rmseT);
  assert.equal(row('procedural 16^3', 'thesis-quick').rmseT, row('procedural 16^3', 'thesis-radix').rmseT, 'quick and radix are identical');
  // 16 bytes per voxel plus fixed tables (the radix histogram: 24 KiB), which dominate tiny grids.
  for (const x of m.rows) assert.ok(x.wasmMs >= 0 && x.bytesPerVoxel > 0 && x.bytesPerVoxel <= 16 + 32768 / x.voxels, `${x.grid} ${x.variant}: ${x.bytesPerVoxel}`);
  assert.match(readFileSync(join(out, 'pareto.svg'), 'utf8'), /^<svg [^>]*>[\s\S]*Pareto front[\s\S]*<\/svg>\n$/);
  assert.equal(m.fastPath.length, 8);
  assert.match(readFileSync(join(out, 'README.md'), 'utf8'), /## Thesis orders[\s\S]*## Light models[\s\S]*## Directional fast path/);
});
