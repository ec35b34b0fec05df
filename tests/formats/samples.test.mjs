// The committed real-data samples: public/samples/wdas_cloud.nrrd (the page's Disney cloud) and
// tests/fixtures/real/rico32x37x26_lwc.nrrd. Expected numbers are copied from the sidecar JSON
// files in shared/data/real (dims, RICO min/max/non-zero fraction) or computed once from the
// float32 source with round(v*255) (Disney: the sidecar gives no statistics), so these tests
// need nothing outside the repository.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { openGrid } from '../../dist/formats/open.js';
import { writeMitsubaVol } from '../../dist/formats/mitsuba.js';

const root = fileURLToPath(new URL('../../', import.meta.url));

async function load(rel) {
  return openGrid(new Uint8Array(readFileSync(root + rel)), rel);
}

/** Computed here, not with the code under test. */
function stats(data) {
  let min = Infinity, max = -Infinity, sum = 0, nonZero = 0;
  for (const v of data) {
    if (v < min) min = v;
    if (v > max) max = v;
    if (v > 0) nonZero++;
    sum += v;
  }
  return { min, max, sum, nonZero };
}

const at = (g, x, y, z) => g.data[x + g.dims[0] * (y + g.dims[1] * z)];

test('Disney cloud sample: dims, uchar values 0..255, header', async () => {
  const g = await load('public/samples/wdas_cloud.nrrd');
  assert.equal(g.format, 'nrrd');
  assert.deepEqual(g.dims, [126, 86, 154]); // sidecar dims_xyz
  assert.equal(g.valueType, 'uint8');
  assert.equal(g.meta.encoding, 'gzip');
  assert.deepEqual(g.spacing, [1, 1, 1]);
  assert.equal(g.meta.up, 'y');
  assert.equal(g.meta.content, 'Walt Disney Animation Studios cloud, 1/16 resolution (CC BY-SA 3.0)');
  const s = stats(g.data);
  // Source density spans 0..1 exactly, so the stored bytes span 0..255.
  assert.equal(s.min, 0);
  assert.equal(s.max, 255);
  assert.equal(s.nonZero, 352750);
  assert.equal(s.sum, 48160739);
  assert.equal(at(g, 60, 40, 80), 128);
  const size = readFileSync(root + 'public/samples/wdas_cloud.nrrd').length;
  assert.ok(size < 512 * 1024, `sample is ${size} bytes`);
});

test('RICO LES fixture: dims, g m-3 values, spacing, units', async () => {
  const g = await load('tests/fixtures/real/rico32x37x26_lwc.nrrd');
  assert.deepEqual(g.dims, [32, 37, 26]); // sidecar dims_xyz
  assert.equal(g.valueType, 'float32');
  assert.equal(g.meta.encoding, 'gzip');
  assert.deepEqual(g.spacing, [20, 20, 40]);
  assert.equal(g.meta.units, 'g m-3');
  const s = stats(g.data);
  assert.equal(s.min, 0); // sidecar min
  assert.equal(s.max, 1.517799973487854); // sidecar max (a float32)
  assert.equal(s.nonZero / g.data.length, 0.1280860187110187); // sidecar nonzero_fraction
  assert.equal(s.nonZero, 3943);
  // Rows of the AT3D text file (x,y,z,lwc,... with 1-based indices): "2,2,4,0.00675" and "2,11,4,0.01115".
  assert.equal(at(g, 1, 1, 3), Math.fround(0.00675));
  assert.equal(at(g, 1, 10, 3), Math.fround(0.01115));
  // Round trip through the Mitsuba writer and reader.
  const v = await openGrid(writeMitsubaVol(g), 'rico.vol');
  assert.equal(v.format, 'mitsuba-vol');
  assert.deepEqual(v.dims, g.dims);
  assert.deepEqual(v.data, g.data);
});

test('gallery index lists the procedural cloud and the Disney sample', () => {
  const list = JSON.parse(readFileSync(root + 'public/samples/index.json', 'utf8'));
  assert.deepEqual(list.map((e) => e.id), ['procedural', 'wdas']);
  assert.deepEqual(list[0], { id: 'procedural', title: 'Procedural cumulus (64^3)', kind: 'procedural', dims: [64, 64, 64], seed: 7, up: 'z' });
  for (const e of list.filter((x) => x.kind === 'file')) {
    assert.ok(existsSync(root + 'public/' + e.file), e.file);
    assert.ok(existsSync(root + 'public/' + e.licenceFile), e.licenceFile);
  }
});
