// Raw files with a JSON sidecar (foo.raw + foo.json, the shared/data/real convention): the pure
// parser, the raw read with it, and the CLI finding the sidecar beside a .raw given without --dims.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { parseRawSidecar, readRawWithSidecar, sidecarNameFor, MAX_SIDECAR_BYTES } from '../../dist/formats/raw-sidecar.js';
import { GridError } from '../../dist/formats/grid.js';
import { root, spawnCli, tempDir } from '../helpers.mjs';

const enc = new TextEncoder();
const json = (o) => enc.encode(JSON.stringify(o));
const lastJson = (stdout) => JSON.parse(stdout.trim().split('\n').at(-1));
const sharedReal = resolve(root, '../shared/data/real');

function throwsGrid(fn, check) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    check?.(e);
    return true;
  });
}

const full = {
  dims_xyz: [4, 3, 5], dtype: 'uint16', byte_order: 'big', units: 'g m-3', variable: 'lwc',
  dx_m: 20.0, dy_m: 25.0, z_levels_km: [0.438, 0.463, 0.488, 0.512, 0.538], source: 'test', license: 'MIT',
};

test('a full sidecar: dims, type, byte order, metres, uneven levels, meta', () => {
  const s = parseRawSidecar(json(full), 'foo.json');
  assert.deepEqual(s.dims, [4, 3, 5]);
  assert.equal(s.type, 'uint16');
  assert.equal(s.endian, 'big');
  assert.deepEqual(s.levels, [438, 463, 488, 512, 538]);
  assert.equal(s.spacing[0], 20);
  assert.equal(s.spacing[1], 25);
  assert.ok(Math.abs(s.spacing[2] - 25) < 1e-12);
  assert.equal(s.meta.units, 'g m-3');
  assert.equal(s.meta.variable, 'lwc');
  assert.equal(s.meta.spacingUnits, 'm');
  assert.equal(s.meta.sidecar, 'foo.json');
  assert.equal(s.meta.source, 'test');
});

test('defaults and the other spacing keys', () => {
  const min = parseRawSidecar(json({ dims_xyz: [2, 2, 2] }), 'min.json');
  assert.equal(min.type, 'float32');
  assert.equal(min.endian, 'little');
  assert.deepEqual(min.spacing, [1, 1, 1]);
  assert.equal(min.levels, undefined);
  // Even levels: no levels, spacing[2] the gap.
  const even = parseRawSidecar(json({ dims_xyz: [2, 2, 3], dx_m: 20, dy_m: 20, z_levels_km: [0.44, 0.48, 0.52] }), 'e.json');
  assert.equal(even.levels, undefined);
  assert.deepEqual(even.spacing, [20, 20, 40]);
  const world = parseRawSidecar(json({ dims_xyz: [2, 2, 2], voxel_size_world: 3.33, up_axis: 'y' }), 'w.json');
  assert.deepEqual(world.spacing, [3.33, 3.33, 3.33]);
  assert.equal(world.meta.spacingUnits, undefined);
  assert.equal(world.meta.up_axis, 'y');
  const dz = parseRawSidecar(json({ dims_xyz: [2, 2, 2], dx_m: 100, dy_m: 100, dz_m: 50 }), 'dz.json');
  assert.deepEqual(dz.spacing, [100, 100, 50]);
  // Horizontal spacing only: left at 1,1,1 (a 10 km : 1 aspect would be wrong), and meta says so.
  const horiz = parseRawSidecar(json({ dims_xyz: [48, 48, 14], dx_m: 10000, dy_m: 10000, vertical: 'WRF eta levels' }), 'h.json');
  assert.deepEqual(horiz.spacing, [1, 1, 1]);
  assert.match(horiz.meta.spacing, /no z_levels_km or dz_m/);
  assert.equal(horiz.meta.vertical, 'WRF eta levels');
  for (const [t, want] of [['f32', 'float32'], ['u8', 'uint8'], ['UINT16', 'uint16'], ['float', 'float32']]) {
    assert.equal(parseRawSidecar(json({ dims_xyz: [1, 1, 1], dtype: t }), 't.json').type, want);
  }
  assert.equal(sidecarNameFor('a/b/foo.raw'), 'a/b/foo.json');
  assert.equal(sidecarNameFor('FOO.RAW'), 'FOO.json');
  assert.equal(sidecarNameFor('foo.nrrd'), null);
});

test('bad sidecars: GridError naming the JSON file and field, expected and found', () => {
  const cases = [
    [{ ...full, dims_xyz: undefined }, 'dims_xyz', ['missing', 'NX, NY, NZ']],
    [{ dtype: 'float32' }, 'dims_xyz', ['missing']],
    [{ ...full, dims_xyz: [4, 3] }, 'dims_xyz', ['three positive integers', '[4,3]']],
    [{ ...full, dims_xyz: [4, 0, 5] }, 'dims_xyz', ['bad grid size']],
    [{ ...full, dims_xyz: [4, 2.5, 5] }, 'dims_xyz', ['bad grid size']],
    [{ ...full, dims_xyz: '4,3,5' }, 'dims_xyz', ['bad grid size']],
    [{ ...full, dims_xyz: [100000, 100000, 100000] }, 'dims_xyz', ['grid too large']],
    [{ ...full, dtype: 'float64' }, 'dtype', ['unsupported raw type', 'float32, uint8 or uint16', 'float64']],
    [{ ...full, dtype: 7 }, 'dtype', ['unsupported raw type']],
    [{ ...full, byte_order: 'middle' }, 'byte_order', ['little or big', 'middle']],
    [{ ...full, z_levels_km: [0.4, 0.5] }, 'z_levels_km', ['5 levels', '2 levels']],
    [{ ...full, z_levels_km: [0.4, 0.5, 0.5, 0.6, 0.7] }, 'z_levels_km[2]', ['rise']],
    [{ ...full, z_levels_km: [0.4, 'x', 0.5, 0.6, 0.7] }, 'z_levels_km', ['not a list of numbers']],
    [{ ...full, dx_m: -20 }, 'dx_m', ['positive']],
    [{ ...full, dy_m: '20' }, 'dy_m', ['positive']],
    [{ ...full, voxel_size_world: 0 }, 'voxel_size_world', ['positive']],
    [{ ...full, units: 3 }, 'units', ['not a string']],
    [{ ...full, memory_order: 'z fastest, then y, then x' }, 'memory_order', ['x fastest']],
  ];
  for (const [obj, field, words] of cases) {
    throwsGrid(() => parseRawSidecar(json(obj), 'bad.json'), (e) => {
      assert.equal(e.file, 'bad.json');
      assert.equal(e.field, field, e.message);
      for (const w of words) assert.ok(e.message.includes(w), `"${w}" not in: ${e.message}`);
    });
  }
  throwsGrid(() => parseRawSidecar(enc.encode('{"dims_xyz": [1,'), 'trunc.json'), (e) => assert.equal(e.field, 'json'));
  throwsGrid(() => parseRawSidecar(enc.encode('[1,2,3]'), 'arr.json'), (e) => assert.equal(e.field, 'json'));
  throwsGrid(() => parseRawSidecar(new Uint8Array(MAX_SIDECAR_BYTES + 1).fill(32), 'big.json'), (e) => assert.equal(e.field, 'json'));
  // Every prefix of a sidecar is refused (a cut JSON document never parses).
  const b = json(full);
  for (let n = 0; n < b.length; n++) throwsGrid(() => parseRawSidecar(b.subarray(0, n), 'p.json'));
});

/** uint16 big-endian values v(i) = i * 257 + 3, encoded here with DataView. */
function rawU16(count) {
  const b = new Uint8Array(count * 2);
  const v = new DataView(b.buffer);
  for (let i = 0; i < count; i++) v.setUint16(2 * i, (i * 257 + 3) & 0xffff, false);
  return b;
}

test('readRawWithSidecar: decodes with the sidecar; a length that disagrees names the sidecar', () => {
  const s = parseRawSidecar(json(full), 'foo.json');
  const g = readRawWithSidecar(rawU16(60), 'foo.raw', s);
  assert.equal(g.format, 'raw');
  assert.equal(g.valueType, 'uint16');
  assert.deepEqual(g.dims, [4, 3, 5]);
  assert.deepEqual(Array.from(g.data), Array.from({ length: 60 }, (_x, i) => (i * 257 + 3) & 0xffff));
  assert.deepEqual(g.levels, [438, 463, 488, 512, 538]);
  assert.equal(g.meta.units, 'g m-3');
  for (const n of [59, 61, 0, 120]) {
    throwsGrid(() => readRawWithSidecar(rawU16(n), 'foo.raw', s), (e) => {
      assert.equal(e.file, 'foo.raw');
      assert.equal(e.field, 'data');
      for (const w of ['foo.json', '4x3x5 uint16', '120 bytes', `${2 * n} bytes`]) assert.ok(e.message.includes(w), e.message);
    });
  }
});

// ---- CLI -------------------------------------------------------------------------------------

test('CLI: FILE.raw without --dims uses FILE.json', () => {
  const dir = tempDir();
  writeFileSync(join(dir, 'foo.raw'), rawU16(60));
  writeFileSync(join(dir, 'foo.json'), JSON.stringify(full));
  const r = spawnCli(['info', join(dir, 'foo.raw'), '--json']);
  assert.equal(r.status, 0, r.stderr);
  const j = lastJson(r.stdout);
  assert.equal(j.format, 'raw');
  assert.deepEqual(j.dims, [4, 3, 5]);
  assert.equal(j.valueType, 'uint16');
  assert.equal(j.variable, 'lwc');
  assert.deepEqual(j.variables, ['lwc']);
  assert.equal(j.units, 'g m-3');
  assert.equal(j.min, 3);
  assert.equal(j.max, (59 * 257 + 3) & 0xffff);
  // --var must name the sidecar's variable; --time must be 0.
  assert.equal(spawnCli(['info', join(dir, 'foo.raw'), '--var', 'lwc']).status, 0);
  const wrongVar = spawnCli(['info', join(dir, 'foo.raw'), '--var', 'reff']);
  assert.equal(wrongVar.status, 1);
  assert.match(wrongVar.stderr, /no such variable/);
  assert.equal(spawnCli(['info', join(dir, 'foo.raw'), '--time', '1']).status, 1);
  // --dims still wins over a sidecar.
  const d = spawnCli(['info', join(dir, 'foo.raw'), '--dims', '10,3,1', '--type', 'float32', '--json']);
  assert.equal(d.status, 0, d.stderr);
  assert.deepEqual(lastJson(d.stdout).dims, [10, 3, 1]);
});

test('CLI: bad sidecars and lengths exit 1 with a message naming the file and field', () => {
  const dir = tempDir();
  const cases = [
    [{ ...full, dims_xyz: undefined }, ['bar.json: dims_xyz: missing']],
    [{ ...full, dtype: 'int64' }, ['bar.json: dtype: unsupported raw type']],
    [{ ...full, dims_xyz: [4, 3, 6], z_levels_km: undefined }, ['bar.raw: data', 'bar.json', '144 bytes', '120 bytes']],
  ];
  writeFileSync(join(dir, 'bar.raw'), rawU16(60));
  for (const [obj, words] of cases) {
    writeFileSync(join(dir, 'bar.json'), JSON.stringify(obj));
    const r = spawnCli(['info', join(dir, 'bar.raw')]);
    assert.equal(r.status, 1, r.stderr);
    for (const w of words) assert.ok(r.stderr.includes(w), `"${w}" not in: ${r.stderr}`);
  }
  writeFileSync(join(dir, 'bar.json'), '{"dims_xyz": [4, 3,');
  const r = spawnCli(['info', join(dir, 'bar.raw')]);
  assert.equal(r.status, 1);
  assert.match(r.stderr, /bar\.json: json: not valid JSON/);
  // No sidecar: the raw reader's message, as before.
  writeFileSync(join(dir, 'lone.raw'), rawU16(8));
  const lone = spawnCli(['info', join(dir, 'lone.raw')]);
  assert.equal(lone.status, 1);
  assert.match(lone.stderr, /raw files need --dims NX,NY,NZ and --type/);
});

/** Every FOO.raw with a FOO.json beside it under a folder. */
function pairs(dir) {
  const out = [];
  if (!existsSync(dir)) return out;
  for (const name of readdirSync(dir)) {
    const p = join(dir, name);
    if (statSync(p).isDirectory()) out.push(...pairs(p));
    else if (name.endsWith('.raw') && existsSync(`${p.slice(0, -4)}.json`)) out.push(p);
  }
  return out;
}

/** min/max of a float32 LE raw, computed here. */
function rawStats(path) {
  const b = readFileSync(path);
  const v = new DataView(b.buffer, b.byteOffset, b.length);
  let min = Infinity, max = -Infinity;
  for (let i = 0; i < b.length; i += 4) {
    const x = v.getFloat32(i, true);
    if (x < min) min = x;
    if (x > max) max = x;
  }
  return { min, max };
}

function checkPairThroughCli(raw) {
  const ref = JSON.parse(readFileSync(`${raw.slice(0, -4)}.json`, 'utf8'));
  const r = spawnCli(['info', raw, '--json']);
  assert.equal(r.status, 0, `${raw}: ${r.stderr}`);
  const j = lastJson(r.stdout);
  assert.deepEqual(j.dims, ref.dims_xyz, raw);
  const want = ref.min !== undefined && ref.max !== undefined ? ref : rawStats(raw);
  assert.equal(j.min, want.min, raw);
  assert.equal(j.max, want.max, raw);
  if (ref.units) assert.equal(j.units, ref.units);
  if (ref.variable) assert.equal(j.variable, ref.variable);
  if (ref.voxel_size_world) assert.deepEqual(j.spacing, [ref.voxel_size_world, ref.voxel_size_world, ref.voxel_size_world]);
  if (ref.dx_m && ref.z_levels_km) assert.deepEqual(j.spacing.slice(0, 2), [ref.dx_m, ref.dy_m]);
}

test('CLI: every real .raw/.json pair in ../shared gives the JSON\'s dims, min and max',
  { skip: !existsSync(sharedReal) && 'no ../shared/data/real' }, () => {
    const found = pairs(sharedReal);
    assert.ok(found.length >= 5, `found ${found.length} pairs`);
    for (const raw of found) checkPairThroughCli(raw);
  });

test('CLI: the committed .raw/.json pairs under tests/fixtures/real', () => {
  for (const raw of pairs(join(root, 'tests', 'fixtures', 'real'))) checkPairThroughCli(raw);
});
