// Seeded mutation fuzz (tests/formats/fuzz-harness.mjs) for the readers whose own tests have
// truncation loops but no fuzz: NRRD (raw and gzip, and the bundled Disney sample), Mitsuba
// .vol and headerless raw. Every case must parse to a well-formed grid or throw a GridError.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { root } from '../helpers.mjs';
import { mutationFuzz, fuzzCases, truncationLoop } from './fuzz-harness.mjs';
import { parseNrrd } from '../../dist/formats/nrrd.js';
import { parseMitsubaVol } from '../../dist/formats/mitsuba.js';
import { parseRaw } from '../../dist/formats/raw.js';
import { openGrid } from '../../dist/formats/open.js';

const enc = new TextEncoder();
const values = new Float32Array(4 * 3 * 2).map((_, i) => (i % 5) / 4);
const le = new Uint8Array(values.buffer);
const concat = (a, b) => { const o = new Uint8Array(a.length + b.length); o.set(a); o.set(b, a.length); return o; };
const nrrdHead = (encoding) => enc.encode(['NRRD0004', 'type: float', 'dimension: 3', 'sizes: 4 3 2', 'spacings: 1 2 0.5',
  `encoding: ${encoding}`, 'endian: little', '', ''].join('\n'));

function vol() {
  const h = new Uint8Array(48);
  const v = new DataView(h.buffer);
  h.set(enc.encode('VOL'));
  v.setUint8(3, 3); v.setInt32(4, 1, true); v.setInt32(8, 4, true); v.setInt32(12, 3, true); v.setInt32(16, 2, true); v.setInt32(20, 1, true);
  for (let i = 0; i < 6; i++) v.setFloat32(24 + 4 * i, i < 3 ? 0 : 1, true);
  return concat(h, le);
}

const cases = [
  ['NRRD raw', concat(nrrdHead('raw'), le), (b) => parseNrrd(b, 'f.nrrd')],
  ['NRRD gzip', concat(nrrdHead('gzip'), gzipSync(le)), (b) => parseNrrd(b, 'f.nrrd')],
  ['Mitsuba .vol', vol(), (b) => parseMitsubaVol(b, 'f.vol')],
  ['raw through openGrid', le, (b) => openGrid(b, 'f.raw', { dims: [4, 3, 2], type: 'float32' })],
];

for (const [name, bytes, parse] of cases) {
  test(`${name}: seeded mutation fuzz`, async (t) => {
    const r = await mutationFuzz(parse, bytes, { cases: fuzzCases(1500), seed: 7, headerBytes: 128 });
    t.diagnostic(`${r.parsed} parsed, ${r.errors} GridErrors`);
    assert.ok(r.errors > 0, 'some mutations must be refused');
  });
}

test('NRRD truncation loop through the shared harness, and fuzz on the bundled Disney sample', async (t) => {
  const n = await truncationLoop((b) => parseNrrd(b, 'f.nrrd'), concat(nrrdHead('gzip'), gzipSync(le)));
  const sample = new Uint8Array(readFileSync(join(root, 'public/samples/wdas_cloud.nrrd')));
  const r = await mutationFuzz((b) => parseNrrd(b, 'wdas_cloud.nrrd'), sample, { cases: fuzzCases(150), seed: 3, headerBytes: 400 });
  t.diagnostic(`${n} prefixes; sample: ${r.parsed} parsed, ${r.errors} GridErrors`);
  assert.ok(r.errors > 0);
});
