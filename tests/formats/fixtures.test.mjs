// Parses the shared fixture grids and checks them against tests/fixtures/manifest.json
// (dims, type, min/max/mean computed by the fixture generator, not by our readers).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { basename } from 'node:path';
import { openGrid } from '../../dist/formats/open.js';

const root = fileURLToPath(new URL('../fixtures/', import.meta.url));
const manifestPath = `${root}manifest.json`;
const manifest = existsSync(manifestPath) ? JSON.parse(readFileSync(manifestPath, 'utf8')) : null;
const skip = manifest ? false : 'tests/fixtures/manifest.json is absent (fixtures not generated)';

async function load(entry) {
  const bytes = new Uint8Array(readFileSync(root + entry.file));
  const options = entry.format === 'raw' ? { dims: entry.dims, type: entry.type, endian: entry.endian } : {};
  return openGrid(bytes, basename(entry.file), options);
}

/** min, max and mean, computed here rather than with the code under test. */
function stats(data) {
  let min = Infinity, max = -Infinity, sum = 0;
  for (const v of data) {
    if (v < min) min = v;
    if (v > max) max = v;
    sum += v;
  }
  return { min, max, mean: sum / data.length };
}

for (const entry of manifest?.grids ?? [{ name: 'fixtures', file: '' }]) {
  test(`fixture ${entry.name}`, { skip: skip || (!existsSync(root + entry.file) && `${entry.file} is absent`) }, async () => {
    const g = await load(entry);
    assert.deepEqual(g.dims, entry.dims);
    assert.equal(g.valueType, entry.type);
    assert.equal(g.format, entry.format ?? 'nrrd');
    if (entry.encoding && g.format === 'nrrd') assert.equal(g.meta.encoding, entry.encoding);
    assert.equal(g.data.length, entry.dims[0] * entry.dims[1] * entry.dims[2]);
    const s = stats(g.data);
    assert.equal(s.min, entry.min);
    assert.equal(s.max, entry.max);
    assert.ok(Math.abs(s.mean - entry.mean) <= 1e-6 * Math.max(1, Math.abs(entry.mean)), `mean ${s.mean} vs ${entry.mean}`);
  });
}

test('sphere32 is the same grid in gzip NRRD, raw NRRD and headerless raw', { skip }, async () => {
  const byName = Object.fromEntries(manifest.grids.map((e) => [e.name, e]));
  const names = ['sphere32', 'sphere32_raw', 'sphere32_rawfile'].filter((n) => byName[n] && existsSync(root + byName[n].file));
  if (names.length < 2) return;
  const grids = await Promise.all(names.map((n) => load(byName[n])));
  for (const g of grids.slice(1)) assert.deepEqual(g.data, grids[0].data);
});

test('expected outputs parse with the case dims', { skip }, async () => {
  for (const c of manifest.cases ?? []) {
    for (const file of [c.intensity, c.transmittance]) {
      if (!file || !existsSync(root + file)) continue;
      const g = await openGrid(new Uint8Array(readFileSync(root + file)), basename(file));
      assert.deepEqual(g.dims, c.dims, file);
    }
  }
});
