// Mitsuba .vol reader and writer. Test files are built here byte by byte with DataView,
// independently of the code under test.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseMitsubaVol, writeMitsubaVol, halfToFloat } from '../../dist/formats/mitsuba.js';
import { GridError } from '../../dist/formats/grid.js';
import { openGrid } from '../../dist/formats/open.js';

const ENC = {
  1: { size: 4, put: (v, o, x) => v.setFloat32(o, x, true) },
  2: { size: 2, put: (v, o, x) => v.setUint16(o, x, true) }, // x is the half's bit pattern
  3: { size: 1, put: (v, o, x) => v.setUint8(o, x) },
};

/** A .vol file; values[voxel][channel] (or values[voxel] for one channel), voxel = x + nx*(y + ny*z). */
function makeVol({ dims = [2, 3, 4], encoding = 1, channels = 1, bbox = [0, 0, 0, 1, 1, 1], values,
  version = 3, magic = 'VOL', extra = 0 } = {}) {
  const n = dims[0] * dims[1] * dims[2];
  // Unknown encodings and channel counts: the values are written as one float32 channel.
  const enc = ENC[encoding] ?? ENC[1];
  const size = enc.size;
  const stored = channels >= 1 && channels <= 64 ? channels : 1;
  const count = values ? values.length : n;
  const b = new Uint8Array(48 + count * stored * size + extra);
  const v = new DataView(b.buffer);
  for (let i = 0; i < 3; i++) b[i] = magic.charCodeAt(i);
  b[3] = version;
  v.setInt32(4, encoding, true);
  dims.forEach((d, i) => v.setInt32(8 + 4 * i, d, true));
  v.setInt32(20, channels, true);
  bbox.forEach((x, i) => v.setFloat32(24 + 4 * i, x, true));
  if (values) {
    values.forEach((vox, i) => {
      const chans = Array.isArray(vox) ? vox : [vox];
      chans.forEach((x, c) => enc.put(v, 48 + (i * stored + c) * size, x));
    });
  }
  return b;
}

/** A value depending on x, y, z separately, so any axis mix-up shows. */
const f = (x, y, z) => x + 10 * y + 100 * z + 0.25;

function gridValues(dims, fn) {
  const out = [];
  for (let z = 0; z < dims[2]; z++) for (let y = 0; y < dims[1]; y++) for (let x = 0; x < dims[0]; x++) out.push(fn(x, y, z));
  return out;
}

function throwsGrid(fn, ...words) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    for (const w of words) assert.ok(e.message.includes(w), `"${w}" not in: ${e.message}`);
    return true;
  });
}

async function rejectsGrid(promise, ...words) {
  await assert.rejects(promise, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    for (const w of words) assert.ok(e.message.includes(w), `"${w}" not in: ${e.message}`);
    return true;
  });
}

test('float32, one channel: values, axes, spacing, meta', () => {
  const dims = [2, 3, 4];
  const values = gridValues(dims, f);
  const g = parseMitsubaVol(makeVol({ dims, values, bbox: [-1, 0, 2, 1, 3, 10] }), 'a.vol');
  assert.deepEqual(g.dims, [2, 3, 4]);
  assert.equal(g.format, 'mitsuba-vol');
  assert.equal(g.valueType, 'float32');
  assert.equal(g.name, 'a.vol');
  assert.ok(g.data instanceof Float32Array);
  assert.deepEqual(Array.from(g.data), values);
  // x + nx*(y + ny*z)
  assert.equal(g.data[1 + 2 * (2 + 3 * 3)], f(1, 2, 3));
  assert.deepEqual(g.spacing, [1, 1, 2]);
  assert.equal(g.meta.encoding, 'float32');
  assert.equal(g.meta.channels, '1');
  assert.equal(g.meta.version, '3');
  assert.equal(g.meta.bbox, '-1 0 2 1 3 10');
  assert.equal(g.meta.channel, undefined);
});

test('float32 keeps odd values as stored (negative, huge, NaN, Inf)', () => {
  const values = [0, -2.5, 1e30, NaN, Infinity, -Infinity, Math.fround(0.1), -0];
  const g = parseMitsubaVol(makeVol({ dims: [2, 2, 2], values }), 'odd.vol');
  assert.deepEqual(Array.from(g.data), values.map((x) => Math.fround(x)));
});

test('uint8: stored values 0..255', () => {
  const values = [0, 1, 2, 127, 128, 200, 254, 255];
  const g = parseMitsubaVol(makeVol({ dims: [2, 2, 2], encoding: 3, values }), 'u8.vol');
  assert.equal(g.valueType, 'uint8');
  assert.equal(g.meta.encoding, 'uint8');
  assert.deepEqual(Array.from(g.data), values);
});

test('float16: half floats decoded (normal, subnormal, zero, inf, nan)', () => {
  // bit pattern -> value, worked out by hand from the binary16 layout
  const cases = [
    [0x0000, 0], [0x3c00, 1], [0xc000, -2], [0x3800, 0.5], [0x3555, 0.333251953125],
    [0x7bff, 65504], [0x0001, 2 ** -24], [0x03ff, 1023 * 2 ** -24], [0x0400, 2 ** -14],
    [0x7c00, Infinity], [0xfc00, -Infinity], [0x7e00, NaN],
  ];
  for (const [h, x] of cases) assert.equal(halfToFloat(h), x, `0x${h.toString(16)}`);
  const bits = cases.slice(0, 8).map(([h]) => h);
  const g = parseMitsubaVol(makeVol({ dims: [2, 2, 2], encoding: 2, values: bits }), 'h.vol');
  assert.equal(g.meta.encoding, 'float16');
  assert.deepEqual(Array.from(g.data), cases.slice(0, 8).map(([, x]) => x));
});

test('three channels: channel 0 taken, and meta says so', () => {
  const dims = [3, 2, 2];
  const values = gridValues(dims, (x, y, z) => [f(x, y, z), -1, 1000 + x]);
  for (const encoding of [1, 3]) {
    const vals = encoding === 3 ? gridValues(dims, (x, y, z) => [x + 3 * y + 6 * z, 250, 7]) : values;
    const g = parseMitsubaVol(makeVol({ dims, channels: 3, encoding, values: vals }), 'rgb.vol');
    assert.deepEqual(Array.from(g.data), vals.map((v) => v[0]));
    assert.equal(g.meta.channels, '3');
    assert.match(g.meta.channel, /^0 of 3/);
  }
  const halves = gridValues(dims, () => [0x3c00, 0x4000, 0x4200]);
  const g = parseMitsubaVol(makeVol({ dims, channels: 3, encoding: 2, values: halves }), 'h3.vol');
  assert.deepEqual(Array.from(g.data), new Array(12).fill(1));
});

test('six channels (Mitsuba 3 can write any count)', () => {
  const values = gridValues([2, 1, 1], (x) => [x + 0.5, 9, 9, 9, 9, 9]);
  const g = parseMitsubaVol(makeVol({ dims: [2, 1, 1], channels: 6, values }), 'c6.vol');
  assert.deepEqual(Array.from(g.data), [0.5, 1.5]);
});

test('truncation: every prefix of a valid file throws GridError; the full file parses', () => {
  const dims = [2, 3, 2];
  const file = makeVol({ dims, values: gridValues(dims, f) });
  for (let len = 0; len < file.length; len++) {
    throwsGrid(() => parseMitsubaVol(file.subarray(0, len), 'cut.vol'), 'cut.vol');
  }
  assert.equal(parseMitsubaVol(file, 'cut.vol').data.length, 12);
  // Inside the header: the field and the byte counts.
  throwsGrid(() => parseMitsubaVol(file.subarray(0, 10), 'cut.vol'), 'resolution', 'at least 20 bytes', 'found 10 bytes');
  throwsGrid(() => parseMitsubaVol(file.subarray(0, 30), 'cut.vol'), 'bounding box', 'found 30 bytes');
  // Inside the data: expected vs found data bytes.
  throwsGrid(() => parseMitsubaVol(file.subarray(0, file.length - 1), 'cut.vol'), 'data', 'truncated', '48 bytes', '47 bytes');
  throwsGrid(() => parseMitsubaVol(file.subarray(0, 48), 'cut.vol'), 'data', 'truncated', '48 bytes', '0 bytes');
});

test('trailing bytes are an error', () => {
  const values = gridValues([2, 2, 2], f);
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [2, 2, 2], values, extra: 1 }), 'long.vol'),
    'long.vol', 'data', 'longer', '32 bytes', '33 bytes');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [2, 2, 2], encoding: 3, values: [1, 2, 3, 4, 5, 6, 7, 8], extra: 4 }), 'long.vol'),
    'longer', '8 bytes', '12 bytes');
});

test('wrong magic, version, encoding', () => {
  const ok = { dims: [1, 1, 1], values: [1] };
  throwsGrid(() => parseMitsubaVol(makeVol({ ...ok, magic: 'VOX' }), 'm.vol'), 'm.vol', 'magic', 'not a Mitsuba', '"VOL"', '"VOX"');
  throwsGrid(() => parseMitsubaVol(new TextEncoder().encode('NRRD0004\n'), 'm.vol'), 'magic', '"NRR"');
  throwsGrid(() => parseMitsubaVol(makeVol({ ...ok, version: 2 }), 'v.vol'), 'v.vol', 'version', 'expected 3', 'found 2');
  throwsGrid(() => parseMitsubaVol(makeVol({ ...ok, version: 4 }), 'v.vol'), 'version', 'found 4');
  throwsGrid(() => parseMitsubaVol(makeVol({ ...ok, encoding: 4 }), 'e.vol'), 'e.vol', 'encoding', 'quantized', 'found 4');
  for (const e of [0, 5, -1, 1 << 30]) {
    throwsGrid(() => parseMitsubaVol(makeVol({ ...ok, encoding: e }), 'e.vol'), 'encoding', `unknown encoding ${e}`, `found ${e}`);
  }
});

test('lying headers: huge, zero and negative resolution; bad channels; bad bbox', () => {
  const big = makeVol({ dims: [1e9, 1e9, 1e9], values: [1] });
  throwsGrid(() => parseMitsubaVol(big, 'big.vol'), 'big.vol', 'resolution', 'too large');
  // Fits MAX_VOXELS but the file is far too short: caught before allocating.
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [512, 512, 512], values: [1] }), 'big.vol'),
    'data', 'truncated', `${512 ** 3 * 4} bytes`, '4 bytes');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1e9, 1], values: [1] }), 'big.vol'), 'resolution', 'too large');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [2, -3, 2], values: [1] }), 'neg.vol'), 'neg.vol', 'resolution', 'positive', '2,-3,2');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [0, 1, 1], values: [1] }), 'zero.vol'), 'resolution', 'positive');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1, 1], values: [1], channels: 0 }), 'c.vol'), 'channels', 'found 0');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1, 1], values: [1], channels: -3 }), 'c.vol'), 'channels', 'found -3');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1, 1], values: [1], channels: 1e9 }), 'c.vol'), 'channels', 'found 1000000000');
  // 2 channels declared, data for 1: truncated, with the sizes.
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [2, 1, 1], values: [1, 2], channels: 1 }).fill(2, 20, 21), 'c.vol'),
    'data', 'truncated', '16 bytes', '8 bytes');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1, 1], values: [1], bbox: [0, 0, 0, 1, NaN, 1] }), 'b.vol'), 'b.vol', 'bounding box', 'finite');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1, 1], values: [1], bbox: [0, 0, 0, 1, 0, 1] }), 'b.vol'), 'bounding box', 'max must exceed');
  throwsGrid(() => parseMitsubaVol(makeVol({ dims: [1, 1, 1], values: [1], bbox: [0, 0, 0, 1, 1, -1] }), 'b.vol'), 'bounding box', 'max must exceed');
});

test('writeMitsubaVol: bytes as the format says; bbox is the world frame', () => {
  const dims = [4, 2, 8];
  const data = Float32Array.from(gridValues(dims, f));
  const b = writeMitsubaVol({ dims, data });
  assert.equal(b.length, 48 + 64 * 4);
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  assert.equal(String.fromCharCode(b[0], b[1], b[2]), 'VOL');
  assert.equal(b[3], 3);
  assert.equal(v.getInt32(4, true), 1);
  assert.deepEqual([8, 12, 16, 20].map((o) => v.getInt32(o, true)), [4, 2, 8, 1]);
  // h = 2 / 8 = 0.25: x spans 1, y 0.5, z 2 (the longest side is [-1, 1]).
  assert.deepEqual([0, 1, 2, 3, 4, 5].map((i) => v.getFloat32(24 + 4 * i, true)), [-0.5, -0.25, -1, 0.5, 0.25, 1]);
  for (let i = 0; i < 64; i++) assert.equal(v.getFloat32(48 + 4 * i, true), Math.fround(data[i]));
  throwsGrid(() => writeMitsubaVol({ dims: [2, 2, 2], data: new Float32Array(7) }), 'writeMitsubaVol', 'data', '8 values', '7 values');
  throwsGrid(() => writeMitsubaVol({ dims: [2, 0, 2], data: new Float32Array(0) }), 'dims');
});

test('round trip through writeMitsubaVol and openGrid', async () => {
  const dims = [5, 3, 7];
  const data = Float32Array.from(gridValues(dims, (x, y, z) => Math.sin(x + 2 * y + 3 * z)));
  const g = await openGrid(writeMitsubaVol({ dims, data }), 'rt.vol');
  assert.equal(g.format, 'mitsuba-vol');
  assert.deepEqual(g.dims, dims);
  assert.deepEqual(g.data, data);
  const h = Math.fround(2 / 7);
  for (const s of g.spacing) assert.ok(Math.abs(s - h) < 1e-6, `spacing ${s}`);
});

test('openGrid picks the reader by magic or by .vol extension', async () => {
  const file = makeVol({ dims: [2, 1, 1], values: [3, 4] });
  assert.equal((await openGrid(file, 'cloud.vol')).format, 'mitsuba-vol');
  assert.equal((await openGrid(file, 'cloud.VOL')).format, 'mitsuba-vol');
  assert.equal((await openGrid(file, 'no-extension')).format, 'mitsuba-vol');
  assert.equal((await openGrid(file, 'cloud.bin')).format, 'mitsuba-vol');
  // A .vol with a bad magic gets this reader's message, not "unrecognized".
  await rejectsGrid(openGrid(makeVol({ dims: [1, 1, 1], values: [1], magic: 'XYZ' }), 'bad.vol'), 'bad.vol', 'magic', 'not a Mitsuba');
  // Raw options win over the magic for files without the extension.
  const raw = await openGrid(file.subarray(0, 48), 'x.raw', { dims: [4, 3, 1], type: 'float32' });
  assert.equal(raw.format, 'raw');
});
