// Raw grid reader and CLI option parsing. Expected data is encoded here with DataView.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseRaw, parseDimsOption, parseTypeOption } from '../../dist/formats/raw.js';
import { GridError } from '../../dist/formats/grid.js';
import { openGrid } from '../../dist/formats/open.js';

const TYPES = {
  float32: { size: 4, set: 'setFloat32', values: [0, 0.1, -2.5, 1e30, 7, 0.5, -0, 3.75] },
  uint8: { size: 1, set: 'setUint8', values: [0, 1, 2, 127, 128, 200, 254, 255] },
  uint16: { size: 2, set: 'setUint16', values: [0, 1, 258, 1000, 32768, 40000, 65534, 65535] },
};

function encode(type, values, little) {
  const t = TYPES[type];
  const b = new Uint8Array(values.length * t.size);
  const v = new DataView(b.buffer);
  values.forEach((x, i) => v[t.set](i * t.size, x, little));
  return b;
}

function throwsGrid(fn, ...words) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    for (const w of words) assert.ok(e.message.includes(w), `"${w}" not in: ${e.message}`);
    return true;
  });
}

for (const type of Object.keys(TYPES)) {
  for (const endian of ['little', 'big']) {
    test(`parseRaw ${type} ${endian}`, () => {
      const { values } = TYPES[type];
      const g = parseRaw(encode(type, values, endian === 'little'), 'v.raw', [2, 2, 2], type, endian);
      assert.deepEqual(g.dims, [2, 2, 2]);
      assert.equal(g.valueType, type);
      assert.equal(g.format, 'raw');
      assert.equal(g.name, 'v.raw');
      assert.deepEqual(g.spacing, [1, 1, 1]);
      assert.ok(g.data instanceof Float32Array);
      assert.deepEqual(Array.from(g.data), values.map((x) => Math.fround(x)));
    });
  }
}

test('parseRaw defaults to little endian', () => {
  const g = parseRaw(new Uint8Array([1, 2, 3, 4]), 'le.raw', [2, 1, 1], 'uint16');
  assert.deepEqual(Array.from(g.data), [0x0201, 0x0403]);
});

test('parseRaw: the length must match dims x type exactly', () => {
  const bytes = encode('float32', TYPES.float32.values, true);
  throwsGrid(() => parseRaw(bytes.subarray(0, 31), 's.raw', [2, 2, 2], 'float32'), 's.raw', 'data', 'truncated', '32 bytes', '31 bytes');
  throwsGrid(() => parseRaw(new Uint8Array(0), 's.raw', [2, 2, 2], 'float32'), 'truncated', '32 bytes', '0 bytes');
  throwsGrid(() => parseRaw(new Uint8Array(33), 's.raw', [2, 2, 2], 'float32'), 'data', 'longer', '32 bytes', '33 bytes');
  throwsGrid(() => parseRaw(new Uint8Array(18), 's.raw', [2, 2, 2], 'uint16'), 'longer', '16 bytes', '18 bytes');
  throwsGrid(() => parseRaw(new Uint8Array(7), 's.raw', [2, 2, 2], 'uint8'), 'truncated', '8 bytes', '7 bytes');
  for (let len = 0; len < bytes.length; len++) {
    throwsGrid(() => parseRaw(bytes.subarray(0, len), 's.raw', [2, 2, 2], 'float32'), 's.raw');
  }
});

test('parseRaw: bad dims, type or endian', () => {
  throwsGrid(() => parseRaw(new Uint8Array(0), 'd.raw', [0, 1, 1], 'uint8'), 'dims');
  throwsGrid(() => parseRaw(new Uint8Array(8), 'd.raw', [2, 2.5, 2], 'uint8'), 'dims');
  throwsGrid(() => parseRaw(new Uint8Array(8), 'd.raw', [65536, 65536, 65536], 'uint8'), 'dims', 'too large');
  throwsGrid(() => parseRaw(new Uint8Array(8), 'd.raw', [2, 2, 2], 'int64'), 'type', 'int64');
  throwsGrid(() => parseRaw(new Uint8Array(16), 'd.raw', [2, 2, 2], 'uint16', 'middle'), 'endian', 'middle');
});

test('parseDimsOption', () => {
  assert.deepEqual(parseDimsOption('126,86,154'), [126, 86, 154]);
  assert.deepEqual(parseDimsOption('126x86x154'), [126, 86, 154]);
  assert.deepEqual(parseDimsOption('126X86X154'), [126, 86, 154]);
  assert.deepEqual(parseDimsOption(' 1, 2 ,3 '), [1, 2, 3]);
  for (const bad of ['', '126,86', '1,2,3,4', 'a,b,c', '-1,2,3', '1.5,2,3', '0,1,1', '1,,2', '1e3,1,1', '2,2,2x']) {
    throwsGrid(() => parseDimsOption(bad), '--dims');
  }
  throwsGrid(() => parseDimsOption('100000,100000,100000'), '--dims', 'too large');
});

test('parseTypeOption', () => {
  const cases = { float32: 'float32', f32: 'float32', F32: 'float32', uint8: 'uint8', u8: 'uint8', uint16: 'uint16', u16: 'uint16', ' U16 ': 'uint16' };
  for (const [s, t] of Object.entries(cases)) assert.equal(parseTypeOption(s), t, s);
  for (const bad of ['', 'int8', 'float64', 'double', 'u32', 'uint8x']) {
    throwsGrid(() => parseTypeOption(bad), '--type', 'float32');
  }
});

test('openGrid reads raw files with dims and type, refuses them without', async () => {
  const values = TYPES.uint16.values;
  const g = await openGrid(encode('uint16', values, false), 'cloud.raw', { dims: [4, 2, 1], type: 'u16', endian: 'big' });
  assert.equal(g.format, 'raw');
  assert.deepEqual(g.dims, [4, 2, 1]);
  assert.deepEqual(Array.from(g.data), values);
  // dims make any file raw, whatever its name.
  assert.equal((await openGrid(new Uint8Array(8), 'cloud.dat', { dims: [2, 2, 2], type: 'uint8' })).format, 'raw');
  for (const options of [{}, { type: 'uint8' }]) {
    await assert.rejects(openGrid(new Uint8Array(8), 'cloud.RAW', options), (e) => {
      assert.ok(e instanceof GridError);
      assert.match(e.message, /^cloud\.RAW: /);
      assert.match(e.message, /raw files need --dims NX,NY,NZ and --type/);
      return true;
    });
  }
  await assert.rejects(openGrid(new Uint8Array(8), 'cloud.raw', { dims: [2, 2, 2] }), GridError);
  await assert.rejects(openGrid(new Uint8Array(8), 'cloud.raw', { dims: [2, 2, 2], type: 'int32' }), GridError);
  await assert.rejects(openGrid(new Uint8Array(9), 'cloud.raw', { dims: [2, 2, 2], type: 'uint8' }), /longer/);
});

test('densityOf: integer grids become 0..1 densities, float grids stay as stored', async () => {
  const { densityOf } = await import('../../dist/formats/grid.js');
  assert.deepEqual([...densityOf({ data: new Float32Array([0, 51, 255]), valueType: 'uint8' })], [0, Math.fround(51 / 255), 1]);
  assert.deepEqual([...densityOf({ data: new Float32Array([0, 65535]), valueType: 'uint16' })], [0, 1]);
  const f = new Float32Array([0.5, 2, NaN]);
  const d = densityOf({ data: f, valueType: 'float32' });
  assert.notEqual(d, f, 'a copy');
  assert.deepEqual([...d], [0.5, 2, NaN]);
});
