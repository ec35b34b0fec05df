// NetCDF-3 reader tests. The files are written by hand with DataView (tests/netcdf3-writer.mjs, a small
// independent writer for CDF-1, CDF-2 and CDF-5), and the expected values come from the same
// formulas that generated the data, not from the reader.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { parseNetcdf3, listNetcdf3 } from '../../dist/formats/netcdf3.js';
import { GridError, MAX_VOXELS } from '../../dist/formats/grid.js';
import { openGrid } from '../../dist/formats/open.js';
import { writeNc, cValues } from '../netcdf3-writer.mjs';

// The writer (CDF-1, CDF-2, CDF-5, written with DataView independently of the reader) is
// tests/netcdf3-writer.mjs, shared with the page tests.

// ---- the test file: a WRF-like QCLOUD [Time][bottom_top][south_north][west_east] 2x3x4x5 ----

const NT = 2, NZ = 3, NY = 4, NX = 5;
const FILL = -999;
/** QCLOUD(t, k, j, i), with one fill value at (1, 2, 3, 4). */
const q = (t, k, j, i) => (t === 1 && k === 2 && j === 3 && i === 4 ? FILL : t * 1000 + k * 100 + j * 10 + i + 0.25);
const tempK = (t, k, j, i) => 280 + t + k * 0.5 + j * 0.01 + i * 0.001;
/** Packed short soil values; -1 is the fill. */
const soilRaw = (k, j, i) => (k === 1 && j === 0 && i === 0 ? -1 : k * 20 + j * 5 + i);

const cVals = cValues;

function spec(version, { withQcloud = true, soilType = 'short', extra = [] } = {}) {
  const vars = [
    { name: 'HGT', dims: [2, 3], type: 'float', atts: [['units', 'char', 'm']], data: cVals((j, i) => j * 7 + i, NY, NX) },
    { name: 'SOIL3', dims: [4, 2, 3], type: soilType,
      atts: [['units', 'char', 'K'], ['scale_factor', 'float', [0.5]], ['add_offset', 'double', [10]], ['_FillValue', soilType, [soilType === 'short' ? -1 : 65535]]],
      data: cVals((k, j, i) => (soilType === 'short' ? soilRaw(k, j, i) : soilRaw(k, j, i) === -1 ? 65535 : soilRaw(k, j, i)), 2, NY, NX) },
    { name: 'T', dims: [0, 1, 2, 3], type: 'double', atts: [['units', 'char', 'K']], data: cVals(tempK, NT, NZ, NY, NX) },
  ];
  if (withQcloud) {
    vars.push({ name: 'QCLOUD', dims: [0, 1, 2, 3], type: 'float',
      atts: [['description', 'char', 'Cloud water mixing ratio'], ['units', 'char', 'kg kg-1'], ['_FillValue', 'float', [FILL]]],
      data: cVals(q, NT, NZ, NY, NX) });
  }
  vars.push(...extra);
  return {
    version,
    dims: [['Time', 0], ['bottom_top', NZ], ['south_north', NY], ['west_east', NX], ['soil_layers', 2]],
    gatts: [['TITLE', 'char', 'OUTPUT FROM TEST'], ['DX', 'float', [3000]], ['DY', 'float', [2500]]],
    vars,
  };
}

/** Expected grid (x fastest) from a C-order function over [k][j][i]. */
function expectGrid(f, nz, ny, nx) {
  const out = new Float32Array(nx * ny * nz);
  for (let k = 0; k < nz; k++) for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++) out[i + nx * (j + ny * k)] = f(k, j, i);
  return Array.from(out);
}

function throwsGrid(fn, check) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    if (check) check(e);
    return true;
  });
}

const files = {
  1: writeNc(spec(1)),
  2: writeNc(spec(2)),
  5: writeNc(spec(5, { soilType: 'ushort', extra: [
    { name: 'N64', dims: [2, 3], type: 'int64', atts: [], data: cVals((j, i) => (j - 2) * 1e12 + i, NY, NX) },
    { name: 'U64', dims: [2, 3], type: 'uint64', atts: [], data: cVals((j, i) => 2 ** 40 + j * 10 + i, NY, NX) },
  ] })),
};

for (const version of [1, 2, 5]) {
  const { bytes } = files[version];

  test(`CDF-${version}: default variable QCLOUD, dims, values, fill -> NaN, meta, spacing`, () => {
    const g = parseNetcdf3(bytes, 'wrf.nc');
    assert.deepEqual(g.dims, [NX, NY, NZ]);
    assert.equal(g.data.constructor, Float32Array);
    assert.deepEqual(Array.from(g.data), expectGrid((k, j, i) => q(0, k, j, i), NZ, NY, NX));
    assert.equal(g.valueType, 'float32');
    assert.equal(g.format, 'netcdf3');
    assert.equal(g.meta.format, 'netcdf3');
    assert.equal(g.meta.variable, 'QCLOUD');
    assert.equal(g.meta.units, 'kg kg-1');
    assert.equal(g.meta.times, '2');
    assert.equal(g.meta.cdf, String(version));
    assert.deepEqual(g.spacing, [3000, 2500, 1]);

    const g1 = parseNetcdf3(bytes, 'wrf.nc', { time: 1 });
    const want1 = expectGrid((k, j, i) => q(1, k, j, i), NZ, NY, NX);
    const fillAt = 4 + NX * (3 + NY * 2);
    assert.ok(Number.isNaN(g1.data[fillAt]));
    want1[fillAt] = 0; const got1 = Array.from(g1.data); got1[fillAt] = 0;
    assert.deepEqual(got1, want1);
    assert.equal(g1.data.filter(Number.isNaN).length, 1);
  });

  test(`CDF-${version}: second record variable (interleaved), doubles, time 1`, () => {
    const g = parseNetcdf3(bytes, 'wrf.nc', { variable: 'T', time: 1 });
    assert.deepEqual(g.dims, [NX, NY, NZ]);
    assert.deepEqual(Array.from(g.data), expectGrid((k, j, i) => tempK(1, k, j, i), NZ, NY, NX));
    assert.equal(g.valueType, 'float64');
    assert.equal(g.meta.units, 'K');
  });

  test(`CDF-${version}: non-record variables, scale/offset, fill, 2-D padded to 3-D`, () => {
    const s = parseNetcdf3(bytes, 'wrf.nc', { variable: 'SOIL3' });
    assert.deepEqual(s.dims, [NX, NY, 2]);
    const want = expectGrid((k, j, i) => (soilRaw(k, j, i) === -1 ? NaN : soilRaw(k, j, i) * 0.5 + 10), 2, NY, NX);
    assert.deepEqual(Array.from(s.data).map((x) => (Number.isNaN(x) ? 'NaN' : x)), want.map((x) => (Number.isNaN(x) ? 'NaN' : x)));
    assert.equal(s.valueType, 'float32', 'unpacked values are physical floats');
    const h = parseNetcdf3(bytes, 'wrf.nc', { variable: 'HGT' });
    assert.deepEqual(h.dims, [NX, NY, 1]);
    assert.deepEqual(Array.from(h.data), expectGrid((_k, j, i) => j * 7 + i, 1, NY, NX));
  });

  test(`CDF-${version}: listing`, () => {
    const l = listNetcdf3(bytes, 'wrf.nc');
    assert.equal(l.times, 2);
    assert.deepEqual(l.dims, { Time: 2, bottom_top: 3, south_north: 4, west_east: 5, soil_layers: 2 });
    const qc = l.variables.find((v) => v.name === 'QCLOUD');
    assert.deepEqual(qc, { name: 'QCLOUD', dims: ['Time', 'bottom_top', 'south_north', 'west_east'], shape: [2, 3, 4, 5], type: 'float', units: 'kg kg-1' });
    assert.deepEqual(l.variables.map((v) => v.name), version === 5 ? ['HGT', 'SOIL3', 'T', 'QCLOUD', 'N64', 'U64'] : ['HGT', 'SOIL3', 'T', 'QCLOUD']);
  });

  test(`CDF-${version}: time out of range names the range`, () => {
    for (const time of [2, -1, 0.5, 99]) {
      throwsGrid(() => parseNetcdf3(bytes, 'wrf.nc', { time }), (e) => {
        assert.equal(e.field, 'time');
        assert.equal(e.expected, '0..1');
        assert.equal(e.file, 'wrf.nc');
      });
    }
  });
}

test('CDF-5 types: ushort packed, int64, uint64', () => {
  const { bytes } = files[5];
  const s = parseNetcdf3(bytes, 'a.nc', { variable: 'SOIL3' });
  assert.ok(Number.isNaN(s.data[0 + NX * (0 + NY * 1)]));
  assert.equal(s.data[1], Math.fround(1 * 0.5 + 10));
  const n = parseNetcdf3(bytes, 'a.nc', { variable: 'N64' });
  assert.deepEqual(Array.from(n.data), expectGrid((_k, j, i) => Math.fround((j - 2) * 1e12 + i), 1, NY, NX));
  const u = parseNetcdf3(bytes, 'a.nc', { variable: 'U64' });
  assert.deepEqual(Array.from(u.data), expectGrid((_k, j, i) => Math.fround(2 ** 40 + j * 10 + i), 1, NY, NX));
});

test('default choice without QCLOUD: the first variable with >= 3 non-record dims', () => {
  const { bytes } = writeNc(spec(1, { withQcloud: false }));
  assert.equal(parseNetcdf3(bytes, 'a.nc').meta.variable, 'SOIL3');
  const { bytes: only2d } = writeNc({ version: 1, dims: [['y', 2], ['x', 3]], gatts: [], vars: [
    { name: 'A', dims: [0, 1], type: 'float', atts: [], data: [1, 2, 3, 4, 5, 6] }] });
  throwsGrid(() => parseNetcdf3(only2d, 'a.nc'), (e) => assert.equal(e.field, 'variable'));
  assert.deepEqual(parseNetcdf3(only2d, 'a.nc', { variable: 'A' }).dims, [3, 2, 1]);
  // CLDFRA is preferred over a 3-D variable listed before it.
  const { bytes: cf } = writeNc({ version: 2, dims: [['z', 1], ['y', 1], ['x', 2]], gatts: [], vars: [
    { name: 'W', dims: [0, 1, 2], type: 'float', atts: [], data: [1, 2] },
    { name: 'CLDFRA', dims: [0, 1, 2], type: 'float', atts: [], data: [0.5, 1] }] });
  assert.deepEqual(Array.from(parseNetcdf3(cf, 'a.nc').data), [0.5, 1]);
});

test('a single record variable is not padded between records; STREAMING numrecs', () => {
  const mk = (streaming) => writeNc({ version: 1, streaming, dims: [['Time', 0], ['z', 1], ['y', 1], ['x', 3]], gatts: [], vars: [
    { name: 'B', dims: [0, 1, 2, 3], type: 'short', atts: [], data: [1, 2, 3, 4, 5, 6, 7, 8, 9] }] }).bytes;
  const b = mk(false);
  assert.deepEqual(Array.from(parseNetcdf3(b, 'a.nc', { time: 2 }).data), [7, 8, 9]);
  const s = mk(true);
  assert.equal(listNetcdf3(s, 'a.nc').times, 3);
  assert.deepEqual(Array.from(parseNetcdf3(s, 'a.nc', { time: 1 }).data), [4, 5, 6]);
});

test('bad inputs: each throws GridError naming the field, expected and found', () => {
  const { bytes } = files[1];
  const mod = (f) => { const c = bytes.slice(); f(new DataView(c.buffer), c); return c; };
  throwsGrid(() => parseNetcdf3(new Uint8Array(0), 'e.nc'), (e) => { assert.equal(e.field, 'magic'); assert.equal(e.file, 'e.nc'); });
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint8(0, 0x58)), 'x.nc'), (e) => assert.equal(e.field, 'magic'));
  throwsGrid(() => parseNetcdf3(new Uint8Array([0x89, 0x48, 0x44, 0x46, 13, 10, 26, 10]), 'h5.nc'),
    (e) => { assert.equal(e.field, 'magic'); assert.match(e.message, /HDF5/); });
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint8(3, 3)), 'x.nc'), (e) => { assert.equal(e.field, 'version'); assert.equal(e.found, '3'); });
  // dim_list count (offset 12) absurd, and negative.
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(12, 0x7fffffff)), 'x.nc'), (e) => assert.equal(e.field, 'dim_list count'));
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(12, 0xfffffffe)), 'x.nc'), (e) => { assert.equal(e.field, 'dim_list count'); assert.equal(e.found, '-2'); });
  // First dimension's name length (offset 16) longer than the file.
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(16, 0x7ffffff0)), 'x.nc'), (e) => assert.match(e.field, /name length/));
  // bottom_top length (after "Time" + 0, name "bottom_top" padded to 12): negative and huge.
  const btLen = 16 + 4 + 4 + 4 + 4 + 12;
  assert.equal(new DataView(bytes.buffer).getUint32(btLen), NZ);
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(btLen, 0x80000000)), 'x.nc'), (e) => assert.match(e.field, /bottom_top/));
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(btLen, 0x7fffffff)), 'x.nc'), (e) => {
    assert.match(e.field, /shape/); assert.match(e.expected, new RegExp(String(MAX_VOXELS)));
  });
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(btLen, 1000)), 'x.nc'), (e) => assert.match(e.field, /begin/));
  throwsGrid(() => parseNetcdf3(bytes, 'x.nc', { variable: 'NOPE' }), (e) => {
    assert.equal(e.field, 'variable'); assert.equal(e.found, '"NOPE"'); assert.match(e.expected, /HGT, SOIL3, T, QCLOUD/);
  });
  // Unknown nc_type: QCLOUD's type code (the float code after its attributes) changed to 7 in CDF-1.
  const text = new TextEncoder().encode('kg kg-1');
  let at = -1;
  for (let i = 0; i < bytes.length - text.length && at < 0; i++) if (text.every((c, k) => bytes[i + k] === c)) at = i;
  const typeAt = at + 8 + 4 + 12 + 4 + 4 + 4; // "kg kg-1" padded, then _FillValue attr (name len, name, type, count, value)
  assert.equal(new DataView(bytes.buffer).getUint32(typeAt), 5);
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(typeAt, 7)), 'x.nc'), (e) => { assert.match(e.field, /QCLOUD.*nc_type/); assert.equal(e.found, '7'); });
  // Data offset past the end.
  throwsGrid(() => parseNetcdf3(mod((v) => v.setUint32(typeAt + 8, bytes.length)), 'x.nc'), (e) => assert.match(e.field, /begin/));
});

test('truncation: every proper prefix throws GridError, the full file parses', () => {
  for (const version of [1, 2, 5]) {
    const { bytes } = files[version];
    for (let n = 0; n < bytes.length; n++) {
      const prefix = bytes.subarray(0, n);
      throwsGrid(() => parseNetcdf3(prefix, 't.nc'));
      throwsGrid(() => listNetcdf3(prefix, 't.nc'));
    }
    assert.deepEqual(parseNetcdf3(bytes, 't.nc').dims, [NX, NY, NZ]);
  }
});

test('mutation fuzz: 2000 seeded cases only ever throw GridError or return a valid grid', () => {
  let seed = 0x9e3779b9;
  const rand = () => { seed = (seed + 0x6d2b79f5) >>> 0; let t = seed; t = Math.imul(t ^ (t >>> 15), t | 1); t ^= t + Math.imul(t ^ (t >>> 7), t | 61); return ((t ^ (t >>> 14)) >>> 0) / 2 ** 32; };
  const WORDS = [0xffffffff, 0x7fffffff, 0x80000000, 0xfffffffe, 0x10000000, 0x00010000, 0, 1, 2, 5, 0x0a, 0x0b, 0x0c, 11, 12];
  const started = performance.now();
  let grids = 0, errors = 0;
  for (let c = 0; c < 2000; c++) {
    const version = [1, 2, 5][c % 3];
    const { bytes, headerLength } = files[version];
    const m = bytes.slice();
    const dv = new DataView(m.buffer);
    const kind = rand();
    const words = Math.floor(headerLength / 4);
    if (kind < 0.4) {
      for (let f = 1 + Math.floor(rand() * 4); f > 0; f--) m[Math.floor(rand() * headerLength)] ^= 1 << Math.floor(rand() * 8);
    } else if (kind < 0.85) {
      dv.setUint32(4 * Math.floor(rand() * words), rand() < 0.7 ? WORDS[Math.floor(rand() * WORDS.length)] : Math.floor(rand() * 2 ** 32));
    } else {
      m[Math.floor(rand() * m.length)] = Math.floor(rand() * 256);
      dv.setUint32(4 * Math.floor(rand() * words), Math.floor(rand() * 2 ** 32));
    }
    const options = rand() < 0.5 ? {} : { time: 1, variable: ['T', 'SOIL3', 'HGT', 'QCLOUD'][Math.floor(rand() * 4)] };
    for (const run of [() => parseNetcdf3(m, 'f.nc', options), () => listNetcdf3(m, 'f.nc')]) {
      try {
        const g = run();
        if (g.data) {
          assert.ok(g.dims.every((d) => Number.isSafeInteger(d) && d >= 1), `case ${c}: dims ${g.dims}`);
          assert.equal(g.data.length, g.dims[0] * g.dims[1] * g.dims[2], `case ${c}`);
          assert.ok(g.data instanceof Float32Array);
          grids++;
        } else {
          assert.ok(Array.isArray(g.variables));
        }
      } catch (e) {
        if (!(e instanceof GridError)) assert.fail(`case ${c}: ${e?.constructor?.name}: ${e?.message}`);
        errors++;
      }
    }
  }
  const ms = performance.now() - started;
  assert.ok(ms < 10000, `fuzz took ${ms} ms`);
  assert.ok(grids > 50 && errors > 500, `both outcomes exercised (grids ${grids}, errors ${errors})`);
});

test('openGrid picks the NetCDF-3 reader by magic and by extension, with variable and time', async () => {
  const { bytes } = files[2];
  const g = await openGrid(bytes, 'some.dat', { variable: 'T', time: 1 });
  assert.equal(g.format, 'netcdf3');
  assert.equal(g.data[0], Math.fround(tempK(1, 0, 0, 0)));
  await assert.rejects(openGrid(new Uint8Array([1, 2, 3, 4]), 'bad.nc'), (e) => e instanceof GridError && e.field === 'magic');
});

// ---- the real file ------------------------------------------------------------------------
// NCAR/wrf-python test/ci_tests/ci_test_file.nc (Apache-2.0) converted to NetCDF-3 classic.
// 3.3 MB, so it is not copied into tests/fixtures; read from the shared data folder when present.
// Expected statistics of QCLOUD at time 2 (48x48x14), from QCLOUD_t2_48x48x14_f32le.json
// (computed by the data set's producer, not by this reader).
const REAL = fileURLToPath(new URL('../../../shared/data/real/wrf_katrina_wrfpython/', import.meta.url)); // ../shared beside the repo
const realFile = `${REAL}ci_test_file_classic.nc`;
const EXPECTED = { min: 0, max: 0.0013983792159706354, nonzeroFraction: 0.043092757936507936 };

test('real WRF file (Katrina, wrf-python): QCLOUD at time 2', { skip: !existsSync(realFile) && `${realFile} is absent` }, () => {
  const bytes = new Uint8Array(readFileSync(realFile));
  const l = listNetcdf3(bytes, 'ci_test_file_classic.nc');
  assert.equal(l.times, 4);
  assert.deepEqual(l.variables.find((v) => v.name === 'QCLOUD').shape, [4, 14, 48, 48]);
  const started = performance.now();
  const g = parseNetcdf3(bytes, 'ci_test_file_classic.nc', { time: 2 });
  const ms = performance.now() - started;
  assert.ok(ms < 2000, `parse took ${ms} ms`);
  assert.equal(g.meta.variable, 'QCLOUD');
  assert.equal(g.meta.units, 'kg kg-1');
  assert.deepEqual(g.dims, [48, 48, 14]);
  assert.deepEqual(g.spacing, [10000, 10000, 1]);
  let min = Infinity, max = -Infinity, nonzero = 0;
  for (const v of g.data) { if (v < min) min = v; if (v > max) max = v; if (v > 0) nonzero++; }
  assert.equal(min, EXPECTED.min);
  assert.equal(max, EXPECTED.max);
  assert.equal(nonzero / g.data.length, EXPECTED.nonzeroFraction);
  const rawPath = `${REAL}QCLOUD_t2_48x48x14_f32le.raw`;
  if (existsSync(rawPath)) {
    const raw = readFileSync(rawPath);
    const dv = new DataView(raw.buffer, raw.byteOffset, raw.byteLength);
    assert.equal(raw.length, g.data.length * 4);
    for (let i = 0; i < g.data.length; i++) if (dv.getFloat32(i * 4, true) !== g.data[i]) assert.fail(`value ${i} differs`);
  }
  const t0 = parseNetcdf3(bytes, 'ci_test_file_classic.nc', { time: 0 });
  assert.ok(t0.data.some((v, i) => v !== g.data[i]), 'time 0 differs from time 2');
});
