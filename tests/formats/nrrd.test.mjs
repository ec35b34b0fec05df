// NRRD reader/writer tests. Expected values are built here, independently of the reader:
// headers written by hand, data encoded with DataView, gzip from node:zlib.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { gzipSync, deflateSync } from 'node:zlib';
import { parseNrrd, writeNrrd } from '../../dist/formats/nrrd.js';
import { GridError } from '../../dist/formats/grid.js';
import { openGrid } from '../../dist/formats/open.js';

const enc = new TextEncoder();

function concat(...parts) {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/** A NRRD file: magic and field lines, a blank line, then the data bytes. */
function nrrd(lines, data = new Uint8Array(0), magic = 'NRRD0004') {
  return concat(enc.encode([magic, ...lines].join('\n') + '\n\n'), data);
}

/** name: NRRD spellings; set: DataView setter; values: test values (exactly representable or not). */
const TYPES = [
  { type: 'int8', size: 1, set: 'setInt8', names: ['char', 'signed char', 'int8', 'int8_t'], values: [-128, -1, 0, 1, 127, 5, -7, 100] },
  { type: 'uint8', size: 1, set: 'setUint8', names: ['uchar', 'unsigned char', 'uint8', 'uint8_t'], values: [0, 1, 2, 127, 128, 200, 254, 255] },
  { type: 'int16', size: 2, set: 'setInt16', names: ['short', 'short int', 'signed short', 'signed short int', 'int16', 'int16_t'], values: [-32768, -300, -1, 0, 1, 258, 1000, 32767] },
  { type: 'uint16', size: 2, set: 'setUint16', names: ['ushort', 'unsigned short', 'unsigned short int', 'uint16', 'uint16_t'], values: [0, 1, 258, 1000, 32768, 40000, 65534, 65535] },
  { type: 'int32', size: 4, set: 'setInt32', names: ['int', 'signed int', 'int32', 'int32_t'], values: [-2147483648, -70000, -1, 0, 1, 16777217, 70000, 2147483647] },
  { type: 'uint32', size: 4, set: 'setUint32', names: ['uint', 'unsigned int', 'uint32', 'uint32_t'], values: [0, 1, 258, 70000, 16777217, 2147483648, 4000000000, 4294967295] },
  { type: 'float32', size: 4, set: 'setFloat32', names: ['float'], values: [-1.5, 0, 0.1, 1, 3.25, -0, 1e30, -2.5e-20] },
  { type: 'float64', size: 8, set: 'setFloat64', names: ['double'], values: [-1.5, 0, 0.1, 1, 1e300, -1e-300, 123456789.123, -3] },
];

function encodeValues(t, values, little) {
  const b = new Uint8Array(values.length * t.size);
  const v = new DataView(b.buffer);
  values.forEach((x, i) => v[t.set](i * t.size, x, little));
  return b;
}

/** What float32 conversion of each value must give (no clamping: 1e300 becomes Infinity). */
function expectedFloats(values) {
  return values.map((x) => Math.fround(x));
}

function assertData(grid, values) {
  assert.equal(grid.data.constructor, Float32Array);
  assert.deepEqual(Array.from(grid.data), expectedFloats(values));
}

async function rejectsGrid(promiseOrFn, check) {
  await assert.rejects(promiseOrFn, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    if (check) check(e);
    return true;
  });
}

function fieldIs(field, ...words) {
  return (e) => {
    assert.equal(e.field, field, e.message);
    assert.ok(e.message.includes(field), e.message);
    for (const w of words) assert.ok(e.message.includes(w), `"${w}" not in: ${e.message}`);
  };
}

// ---- every type, both byte orders, raw and gzip --------------------------------------------

for (const t of TYPES) {
  for (const little of [true, false]) {
    const endian = little ? 'little' : 'big';
    test(`raw ${t.type} ${endian}, all spellings`, async () => {
      for (const typeName of t.names) {
        const f = nrrd([`type: ${typeName}`, 'dimension: 3', 'sizes: 2 2 2', `endian: ${endian}`, 'encoding: raw'],
          encodeValues(t, t.values, little));
        const g = await parseNrrd(f, 'a.nrrd');
        assert.deepEqual(g.dims, [2, 2, 2]);
        assert.equal(g.valueType, t.type);
        assert.equal(g.format, 'nrrd');
        assert.equal(g.name, 'a.nrrd');
        assert.deepEqual(g.spacing, [1, 1, 1]);
        assert.equal(g.meta.encoding, 'raw');
        assertData(g, t.values);
      }
    });
    test(`gzip ${t.type} ${endian}`, async () => {
      for (const encName of ['gzip', 'gz']) {
        const f = nrrd([`type: ${t.names[0]}`, 'dimension: 3', 'sizes: 2 4 1', `endian: ${endian}`, `encoding: ${encName}`],
          gzipSync(encodeValues(t, t.values, little)));
        const g = await parseNrrd(f, 'a.nrrd');
        assert.deepEqual(g.dims, [2, 4, 1]);
        assert.equal(g.meta.encoding, 'gzip');
        assertData(g, t.values);
      }
    });
  }
}

test('byte order is honoured: the same bytes read differently as little and big', async () => {
  const bytes = new Uint8Array([1, 2, 3, 4]);
  const head = (e) => ['type: uint16', 'dimension: 1', 'sizes: 2', `endian: ${e}`, 'encoding: raw'];
  assert.deepEqual(Array.from((await parseNrrd(nrrd(head('little'), bytes), 'x')).data), [0x0201, 0x0403]);
  assert.deepEqual(Array.from((await parseNrrd(nrrd(head('big'), bytes), 'x')).data), [0x0102, 0x0304]);
});

test('single-byte types need no endian field; multi-byte raw types do', async () => {
  const g = await parseNrrd(nrrd(['type: uchar', 'dimension: 3', 'sizes: 2 1 1', 'encoding: raw'], new Uint8Array([7, 9])), 'u');
  assert.deepEqual(Array.from(g.data), [7, 9]);
  await rejectsGrid(parseNrrd(nrrd(['type: short', 'dimension: 3', 'sizes: 2 1 1', 'encoding: raw'], new Uint8Array(4)), 's'),
    fieldIs('endian'));
  await rejectsGrid(parseNrrd(nrrd(['type: short', 'dimension: 3', 'sizes: 2 1 1', 'endian: middle', 'encoding: raw'], new Uint8Array(4)), 's'),
    fieldIs('endian', 'middle'));
});

test('a zlib stream labelled gzip is accepted', async () => {
  const t = TYPES[6];
  const f = nrrd(['type: float', 'dimension: 3', 'sizes: 8 1 1', 'endian: little', 'encoding: gzip'],
    deflateSync(encodeValues(t, t.values, true)));
  assertData(await parseNrrd(f, 'z.nrrd'), t.values);
});

// ---- ascii ---------------------------------------------------------------------------------

test('ascii/text encoding', async () => {
  for (const e of ['ascii', 'text', 'txt']) {
    const text = '1 2.5 -3\n4e2\t0.1\r\n-0.25, 7 nan\n';
    const g = await parseNrrd(nrrd(['type: float', 'dimension: 2', 'sizes: 4 2', `encoding: ${e}`], enc.encode(text)), 'a');
    assert.deepEqual(g.dims, [4, 2, 1]);
    assert.equal(g.meta.encoding, 'ascii');
    assert.deepEqual(Array.from(g.data).slice(0, 7), [1, 2.5, -3, 400, Math.fround(0.1), -0.25, 7]);
    assert.ok(Number.isNaN(g.data[7]));
  }
  const head = ['type: int', 'dimension: 1', 'sizes: 4', 'encoding: ascii'];
  await rejectsGrid(parseNrrd(nrrd(head, enc.encode('1 2 3')), 'a'), fieldIs('data', 'truncated'));
  await rejectsGrid(parseNrrd(nrrd(head, enc.encode('1 2 3 4 5')), 'a'), fieldIs('data'));
  await rejectsGrid(parseNrrd(nrrd(head, enc.encode('1 2 x 4')), 'a'), fieldIs('data', '"x"'));
});

// ---- spacing, metadata, header syntax -------------------------------------------------------

const F8 = encodeValues(TYPES[6], TYPES[6].values, true);
const F8_HEAD = ['type: float', 'dimension: 3', 'sizes: 2 2 2', 'endian: little', 'encoding: raw'];

test('spacings: values, nan for unknown, negative keeps magnitude', async () => {
  let g = await parseNrrd(nrrd([...F8_HEAD, 'spacings: 0.5 2 3'], F8), 's');
  assert.deepEqual(g.spacing, [0.5, 2, 3]);
  g = await parseNrrd(nrrd([...F8_HEAD, 'spacings: 0.5 nan -4'], F8), 's');
  assert.deepEqual(g.spacing, [0.5, 1, 4]);
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'spacings: 1 1'], F8), 's'), fieldIs('spacings'));
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'spacings: 1 one 1'], F8), 's'), fieldIs('spacings', 'one'));
});

test('space directions: vector lengths become spacing, none means unknown', async () => {
  const g = await parseNrrd(nrrd([...F8_HEAD, 'space: left-posterior-superior',
    'space directions: (3,4,0) (0, 0, -2) (0.5,0,0)', 'space origin: (1,2,3)', 'space units: "mm" "mm" "mm"'], F8), 'd');
  assert.deepEqual(g.spacing, [5, 2, 0.5]);
  assert.equal(g.meta.space, 'left-posterior-superior');
  assert.equal(g.meta['space units'], '"mm" "mm" "mm"');
  assert.equal(g.meta['space origin'], '(1,2,3)');
  const g2 = await parseNrrd(nrrd([...F8_HEAD, 'space dimension: 2', 'space directions: none (0,3) (4,0)'], F8), 'd');
  assert.deepEqual(g2.spacing, [1, 3, 4]);
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'space directions: (1,0,0) (0,1,0)'], F8), 'd'), fieldIs('space directions'));
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'space directions: (1,0,0) (0,x,0) (0,0,1)'], F8), 'd'), fieldIs('space directions'));
});

test('comments, key:=value pairs, content and units are kept', async () => {
  const g = await parseNrrd(nrrd(['# first comment', 'type: float', '#another: comment', 'dimension: 3',
    'content: cloud density', 'sizes: 2 2 2', 'my key:=a: b := c', 'multi:=line 1\\nline 2 \\\\ end',
    'units: "m" "m" "km"', 'endian: little', '# last', 'encoding: raw'], F8), 'c');
  assertData(g, TYPES[6].values);
  assert.equal(g.meta.content, 'cloud density');
  assert.equal(g.meta.units, '"m" "m" "km"');
  assert.equal(g.meta['my key'], 'a: b := c');
  assert.equal(g.meta.multi, 'line 1\nline 2 \\ end');
  assert.equal(g.meta.endian, 'little');
  assert.equal(g.meta.encoding, 'raw');
});

test('magics NRRD0001..NRRD0005; field names are case and space tolerant; CRLF headers', async () => {
  for (const m of ['NRRD0001', 'NRRD0002', 'NRRD0003', 'NRRD0004', 'NRRD0005']) {
    assertData(await parseNrrd(nrrd(F8_HEAD, F8, m), 'm'), TYPES[6].values);
  }
  const crlf = concat(enc.encode(['NRRD0004', 'Type: float', 'dimension: 3', 'sizes: 2 2 2', 'Endian: LITTLE',
    'encoding: RAW', 'byteskip: 0'].join('\r\n') + '\r\n\r\n'), F8);
  assertData(await parseNrrd(crlf, 'crlf'), TYPES[6].values);
});

test('byte skip and line skip', async () => {
  const junk = enc.encode('JUNK!');
  let g = await parseNrrd(nrrd([...F8_HEAD, 'byte skip: 5'], concat(junk, F8)), 'b');
  assertData(g, TYPES[6].values);
  // -1: the data is the last bytes of the file, whatever precedes it.
  g = await parseNrrd(nrrd([...F8_HEAD, 'byte skip: -1'], concat(junk, junk, F8)), 'b');
  assertData(g, TYPES[6].values);
  g = await parseNrrd(nrrd([...F8_HEAD, 'line skip: 2'], concat(enc.encode('line one\nline two\n'), F8)), 'l');
  assertData(g, TYPES[6].values);
  g = await parseNrrd(nrrd([...F8_HEAD, 'line skip: 1', 'byte skip: 3'], concat(enc.encode('skip me\nabc'), F8)), 'l');
  assertData(g, TYPES[6].values);
  // With gzip the byte skip counts decompressed bytes.
  g = await parseNrrd(nrrd(['type: float', 'dimension: 3', 'sizes: 2 2 2', 'endian: little', 'encoding: gzip', 'byte skip: 5'],
    gzipSync(concat(junk, F8))), 'gz');
  assertData(g, TYPES[6].values);
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'byte skip: 6'], concat(junk, F8)), 'b'), fieldIs('data', 'truncated'));
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'byte skip: -2'], F8), 'b'), fieldIs('byte skip'));
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'byte skip: 1.5'], F8), 'b'), fieldIs('byte skip'));
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'byte skip: -1'], F8.subarray(1)), 'b'), fieldIs('data', 'truncated'));
  await rejectsGrid(parseNrrd(nrrd(['type: float', 'dimension: 3', 'sizes: 2 2 2', 'endian: little', 'encoding: gzip', 'byte skip: -1'],
    gzipSync(F8)), 'b'), fieldIs('byte skip', 'raw'));
  await rejectsGrid(parseNrrd(nrrd([...F8_HEAD, 'line skip: 3'], enc.encode('one\ntwo\n')), 'l'), fieldIs('line skip'));
});

test('dimension 1 and 2 pad to 3; extra axes of size 1 are dropped', async () => {
  const t = TYPES[1];
  const u8 = encodeValues(t, t.values, true);
  let g = await parseNrrd(nrrd(['type: uchar', 'dimension: 1', 'sizes: 8', 'spacings: 0.25', 'encoding: raw'], u8), 'd1');
  assert.deepEqual(g.dims, [8, 1, 1]);
  assert.deepEqual(g.spacing, [0.25, 1, 1]);
  assertData(g, t.values);
  g = await parseNrrd(nrrd(['type: uchar', 'dimension: 2', 'sizes: 4 2', 'spacings: 2 3', 'encoding: raw'], u8), 'd2');
  assert.deepEqual(g.dims, [4, 2, 1]);
  assert.deepEqual(g.spacing, [2, 3, 1]);
  assertData(g, t.values);
  g = await parseNrrd(nrrd(['type: uchar', 'dimension: 4', 'sizes: 2 2 2 1', 'spacings: 2 3 4 nan', 'encoding: raw'], u8), 'd4');
  assert.deepEqual(g.dims, [2, 2, 2]);
  assert.deepEqual(g.spacing, [2, 3, 4]);
  g = await parseNrrd(nrrd(['type: uchar', 'dimension: 5', 'sizes: 1 2 4 1 1', 'spacings: nan 2 3 nan nan', 'encoding: raw'], u8), 'd5');
  assert.deepEqual(g.dims, [2, 4, 1]);
  assert.deepEqual(g.spacing, [2, 3, 1]);
  assertData(g, t.values);
  g = await parseNrrd(nrrd(['type: uchar', 'dimension: 4', 'sizes: 2 1 4 1', 'spacings: 2 3 4 5', 'encoding: raw'], u8), 'd4');
  assert.deepEqual(g.dims, [2, 1, 4]);
  assert.deepEqual(g.spacing, [2, 3, 4]);
  await rejectsGrid(parseNrrd(nrrd(['type: uchar', 'dimension: 4', 'sizes: 2 2 2 2', 'encoding: raw'], concat(u8, u8)), 'd4'),
    fieldIs('dimension', '2 2 2 2'));
  await rejectsGrid(parseNrrd(nrrd(['type: uchar', 'dimension: 0', 'sizes: 8', 'encoding: raw'], u8), 'd0'), fieldIs('dimension'));
  await rejectsGrid(parseNrrd(nrrd(['type: uchar', 'dimension: 17', 'sizes: 8', 'encoding: raw'], u8), 'd17'), fieldIs('dimension'));
});

// ---- writer --------------------------------------------------------------------------------

test('writeNrrd writes the documented header and little-endian float32 data', () => {
  const values = [0, 1.5, -2, 1e-7, 3, 4, 5, 6, 7, 8, 9, 10];
  const out = writeNrrd({ dims: [3, 2, 2], data: new Float32Array(values), spacing: [0.5, 1, 2] });
  const header = 'NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 2\nspacings: 0.5 1 2\nendian: little\nencoding: raw\n\n';
  assert.equal(new TextDecoder().decode(out.subarray(0, header.length)), header);
  assert.deepEqual(Array.from(out.subarray(header.length)), Array.from(encodeValues(TYPES[6], values, true)));
  const noSpacing = new TextDecoder().decode(writeNrrd({ dims: [12, 1, 1], data: new Float32Array(values) }).subarray(0, 100));
  assert.ok(!noSpacing.includes('spacings'));
  assert.throws(() => writeNrrd({ dims: [2, 2, 2], data: new Float32Array(7) }), GridError);
});

test('round trip writeNrrd -> parseNrrd', async () => {
  const n = 5 * 4 * 3;
  const data = new Float32Array(n);
  for (let i = 0; i < n; i++) data[i] = Math.fround(Math.sin(i) * 1000);
  data[7] = NaN;
  data[8] = -Infinity;
  const out = writeNrrd({ dims: [5, 4, 3], data, spacing: [0.1, 0.2, 0.3] }, { content: 'density\nsecond line' });
  const g = await parseNrrd(out, 'rt.nrrd');
  assert.deepEqual(g.dims, [5, 4, 3]);
  assert.deepEqual(g.spacing, [0.1, 0.2, 0.3]);
  assert.equal(g.valueType, 'float32');
  assert.equal(g.meta.content, 'density second line');
  assert.equal(g.data.length, n);
  for (let i = 0; i < n; i++) assert.ok(Object.is(g.data[i], data[i]), `value ${i}`);
});

// ---- truncation: every proper prefix is a GridError, the full file parses -------------------

function smallFile(encoding) {
  const values = [];
  for (let i = 0; i < 3 * 2 * 2; i++) values.push(i * 0.75 - 3);
  const t = TYPES[3]; // uint16 big endian: data bytes are not all zero
  const ints = values.map((v, i) => (i * 4099) % 65536);
  const bytes = encodeValues(t, ints, false);
  const head = ['# truncation test', 'type: ushort', 'dimension: 3', 'sizes: 3 2 2', 'spacings: 1 2 3',
    'endian: big', `encoding: ${encoding}`, 'note:=hello'];
  return { file: nrrd(head, encoding === 'gzip' ? gzipSync(bytes) : bytes), ints };
}

for (const encoding of ['raw', 'gzip']) {
  test(`truncation loop (${encoding}): every prefix throws GridError, full file parses`, async () => {
    const { file, ints } = smallFile(encoding);
    const g = await parseNrrd(file, 't.nrrd');
    assertData(g, ints);
    for (let len = 0; len < file.length; len++) {
      await rejectsGrid(parseNrrd(file.slice(0, len), 't.nrrd'), (e) => assert.ok(e.message.startsWith('t.nrrd: '), e.message));
    }
  });
}

// ---- bad and lying headers ------------------------------------------------------------------

const BASE = ['type: float', 'dimension: 3', 'sizes: 2 2 2', 'endian: little', 'encoding: raw'];
function withField(field, value) {
  return BASE.map((l) => (l.startsWith(`${field}:`) ? (value === null ? null : `${field}: ${value}`) : l)).filter((l) => l !== null);
}

test('lying sizes throw GridError naming sizes, without allocating', async () => {
  for (const sizes of ['1000000000000 1 1', '1e12 1 1', '-4 2 2', '3 3', '2 2 2 2', '0 2 2', 'nan 2 2', '2.5 2 2',
    '65536 65536 65536', '99999999999999999999 1 1']) {
    await rejectsGrid(parseNrrd(nrrd(withField('sizes', sizes), F8), 'lie.nrrd'), fieldIs('sizes'));
  }
  // Within MAX_VOXELS but far beyond the file: truncated, reported with both byte counts.
  await rejectsGrid(parseNrrd(nrrd(withField('sizes', '1000 1000 200'), F8), 'lie.nrrd'),
    fieldIs('data', 'truncated', '800000000 bytes', '32 bytes'));
  const gz = ['type: double', 'dimension: 3', 'sizes: 16384 16384 1', 'endian: little', 'encoding: gzip'];
  await rejectsGrid(parseNrrd(nrrd(gz, gzipSync(F8)), 'lie.nrrd'), fieldIs('data', 'truncated'));
});

test('missing required fields name the field', async () => {
  for (const f of ['type', 'dimension', 'sizes', 'encoding']) {
    await rejectsGrid(parseNrrd(nrrd(withField(f, null), F8), 'm.nrrd'), fieldIs(f, 'missing'));
  }
});

test('unsupported or unknown types and encodings name the value', async () => {
  for (const t of ['int64', 'uint64', 'long long', 'unsigned long long int', 'block', 'float128', 'uint12']) {
    await rejectsGrid(parseNrrd(nrrd(withField('type', t), F8), 't.nrrd'), fieldIs('type', t));
  }
  for (const e of ['bzip2', 'bz2', 'hex', 'zrl', 'lzma']) {
    await rejectsGrid(parseNrrd(nrrd(withField('encoding', e), F8), 'e.nrrd'), fieldIs('encoding', e));
  }
});

test('detached data files are refused, naming the field', async () => {
  for (const field of ['data file', 'datafile']) {
    const lines = [...BASE.filter((l) => !l.startsWith('encoding')), 'encoding: raw', `${field}: ./other.raw`];
    const file = enc.encode(['NRRD0004', ...lines].join('\n') + '\n'); // a .nhdr: no blank line, no data
    await rejectsGrid(parseNrrd(file, 'd.nhdr'), fieldIs(field, 'detached data files are not supported'));
  }
});

test('bad magic and malformed headers', async () => {
  for (const m of ['NRRD0006', 'NRRD0000', 'NRRD', 'nrrd0004', 'PNG', '\x89PNG\r\n']) {
    await rejectsGrid(parseNrrd(nrrd(BASE, F8, m), 'x.nrrd'), fieldIs('magic'));
  }
  await rejectsGrid(parseNrrd(new Uint8Array(0), 'x.nrrd'), fieldIs('magic'));
  await rejectsGrid(parseNrrd(nrrd([...BASE, 'this line has no colon'], F8), 'x.nrrd'), (e) => assert.match(e.message, /header line 7/));
  await rejectsGrid(parseNrrd(nrrd([...BASE, 'type: uchar'], F8), 'x.nrrd'), fieldIs('type', 'twice'));
  // No blank line after the fields: the data cannot be found.
  await rejectsGrid(parseNrrd(enc.encode(['NRRD0004', ...BASE].join('\n') + '\n'), 'x.nrrd'), fieldIs('header'));
});

test('gzip bomb: 2x2x2 header, stream inflating to 10 MB, stops early', async () => {
  const bomb = gzipSync(new Uint8Array(10 * 1024 * 1024));
  const f = nrrd(['type: float', 'dimension: 3', 'sizes: 2 2 2', 'endian: little', 'encoding: gzip'], bomb);
  const t0 = performance.now();
  await rejectsGrid(parseNrrd(f, 'bomb.nrrd'), fieldIs('data', 'more than', '32 bytes'));
  assert.ok(performance.now() - t0 < 2000, 'took too long');
  // One byte too many is also refused.
  const one = nrrd(['type: uchar', 'dimension: 3', 'sizes: 2 2 2', 'encoding: gzip'], gzipSync(new Uint8Array(9)));
  await rejectsGrid(parseNrrd(one, 'one.nrrd'), fieldIs('data', 'more than'));
});

test('corrupt and short gzip data', async () => {
  const head = ['type: float', 'dimension: 3', 'sizes: 2 2 2', 'endian: little', 'encoding: gzip'];
  const z = gzipSync(F8);
  const flipped = z.slice();
  flipped[12] ^= 0xff;
  await rejectsGrid(parseNrrd(nrrd(head, flipped), 'c.nrrd'), fieldIs('data'));
  const badCrc = z.slice();
  badCrc[badCrc.length - 6] ^= 0x01;
  await rejectsGrid(parseNrrd(nrrd(head, badCrc), 'c.nrrd'), fieldIs('data'));
  await rejectsGrid(parseNrrd(nrrd(head, enc.encode('not gzip at all')), 'c.nrrd'), fieldIs('data'));
  await rejectsGrid(parseNrrd(nrrd(head, gzipSync(F8.subarray(0, 28))), 'c.nrrd'), fieldIs('data', 'truncated', '32 bytes', '28 bytes'));
  await rejectsGrid(parseNrrd(nrrd(head), 'c.nrrd'), fieldIs('data'));
});

// ---- openGrid --------------------------------------------------------------------------------

test('openGrid picks NRRD by magic or extension', async () => {
  const f = nrrd(F8_HEAD, F8);
  const g = await openGrid(f, 'cloud.bin');
  assert.equal(g.format, 'nrrd');
  assertData(g, TYPES[6].values);
  // The header wins over raw options.
  assert.equal((await openGrid(f, 'cloud.raw', { dims: [2, 2, 2], type: 'uint8' })).format, 'nrrd');
  await rejectsGrid(openGrid(enc.encode('hello'), 'cloud.nrrd'), fieldIs('magic'));
  await rejectsGrid(openGrid(enc.encode('hello'), 'cloud.NHDR'), fieldIs('magic'));
});

test('openGrid refuses unknown files, listing the supported formats', async () => {
  await rejectsGrid(openGrid(enc.encode('hello world'), 'cloud.xyz'), (e) => {
    assert.equal(e.field, 'format');
    assert.ok(e.message.startsWith('cloud.xyz: '));
    assert.match(e.message, /NRRD/);
    assert.match(e.message, /raw/);
    assert.match(e.message, /\.xyz/);
  });
  await rejectsGrid(openGrid(new Uint8Array(0), 'noext'), fieldIs('format'));
});
