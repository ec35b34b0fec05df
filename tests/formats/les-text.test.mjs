// AT3D/SHDOM LES text reader. Synthetic files are written here from a formula; the real files
// are checked against the dense raw + JSON references in shared/data/real/les_at3d (when
// present) and the committed fixture tests/fixtures/real/rico32x37x26.txt against
// rico32x37x26_lwc.nrrd, which was made from the reference raw.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { lesTextDataset, parseLesText, readLesTextHeader, sniffLesText } from '../../dist/formats/les-text.js';
import { GridError } from '../../dist/formats/grid.js';
import { openDataset, openGrid } from '../../dist/formats/open.js';
import { readSelection } from '../../dist/formats/dataset.js';
import { fuzzCases, mutationFuzz, outcome } from './fuzz-harness.mjs';
import { fixtures, readNrrdFile, root, runCli, spawnCli } from '../helpers.mjs';

const enc = new TextEncoder();
const real = path => resolve(root, '../shared/data/real', path);
const haveShared = existsSync(real('les_at3d'));
const fixtureTxt = join(fixtures, 'real', 'rico32x37x26.txt');

// ---- synthetic files ---------------------------------------------------------------------------

/** The formula: which voxels are listed, and their values (exact in float32 after 5 decimals). */
const listed = (i, j, k) => (i * 3 + j * 5 + k * 7) % 4 !== 0;
const lwcAt = (i, j, k) => ((i * 7 + j * 3 + k * 11) % 23) / 16;
const reffAt = (i, j, k) => 5 + ((i + 2 * j + 3 * k) % 9) / 4;

/** A JPL-LES layout file (commas, 1-based, column header) and the expected dense arrays. */
function jplFile({ nx = 6, ny = 5, nz = 4, levels = [0.44, 0.48, 0.52, 0.56], dx = '0.020', dy = '0.025', names = 'x,y,z,lwc,reff' } = {}) {
  const lines = ['# synthetic LES field, JPL-LES layout', `${nx},${ny},${nz}      # nx,ny,nz`, `${dx},${dy}   # dx,dy [km, km]`,
    `${levels.map((z) => z.toFixed(3)).join(',')}  # altitude levels [km]`, names];
  const lwc = new Float32Array(nx * ny * nz), reff = new Float32Array(nx * ny * nz);
  for (let i = 0; i < nx; i++) for (let j = 0; j < ny; j++) for (let k = 0; k < nz; k++) {
    if (!listed(i, j, k)) continue;
    lines.push(`${i + 1},${j + 1},${k + 1},${lwcAt(i, j, k).toFixed(5)},${reffAt(i, j, k).toFixed(5)}`);
    lwc[i + nx * (j + ny * k)] = lwcAt(i, j, k);
    reff[i + nx * (j + ny * k)] = reffAt(i, j, k);
  }
  return { bytes: enc.encode(`${lines.join('\n')}\n`), lwc, reff, dims: [nx, ny, nz], lines };
}

/** A SHDOM layout file (spaces, 0-based, dx dy and levels on one line, no header). */
function shdomFile({ nx = 5, ny = 4, nz = 5, levels = [0.438, 0.463, 0.488, 0.512, 0.538] } = {}) {
  const lines = ['# synthetic SHDOM field', `${nx} ${ny} ${nz}`, `0.055 0.055 ${levels.join(' ')}`];
  const lwc = new Float32Array(nx * ny * nz);
  for (let i = 0; i < nx; i++) for (let j = 0; j < ny; j++) for (let k = 0; k < nz; k++) {
    lines.push(`${i} ${j} ${k} ${lwcAt(i, j, k).toFixed(5)} ${reffAt(i, j, k).toFixed(3)}`);
    lwc[i + nx * (j + ny * k)] = lwcAt(i, j, k);
  }
  return { bytes: enc.encode(`${lines.join('\n')}\n`), lwc, dims: [nx, ny, nz], lines };
}

function throwsGrid(fn, check) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof GridError, `expected GridError, got ${e?.constructor?.name}: ${e?.message}`);
    check?.(e);
    return true;
  });
}

const mentions = (...words) => (e) => {
  for (const w of words) assert.ok(e.message.includes(w), `"${w}" not in: ${e.message}`);
  return true;
};

test('JPL-LES layout: dims, 1-based indices, lwc by default, metres, even levels dropped', () => {
  const f = jplFile();
  const g = parseLesText(f.bytes, 'syn.txt');
  assert.deepEqual(g.dims, f.dims);
  assert.equal(g.format, 'les-text');
  assert.equal(g.valueType, 'float32');
  assert.deepEqual(Array.from(g.data), Array.from(f.lwc));
  assert.deepEqual(g.spacing, [20, 25, 40]);
  assert.equal(g.levels, undefined);
  assert.equal(g.meta.units, 'g m-3');
  assert.equal(g.meta.variable, 'lwc');
  assert.equal(g.meta.spacingUnits, 'm');
  assert.equal(g.meta.indexBase, '1');
  const r = parseLesText(f.bytes, 'syn.txt', { variable: 'reff' });
  assert.deepEqual(Array.from(r.data), Array.from(f.reff));
  assert.equal(r.meta.units, 'micron');
  const h = readLesTextHeader(f.bytes, 'syn.txt');
  assert.deepEqual(h.columns, ['x', 'y', 'z', 'lwc', 'reff']);
  assert.equal(h.layout, 'jpl-les');
  assert.deepEqual(h.levels, [440, 480, 520, 560]);
});

test('JPL-LES layout with i,j,k column names and other value columns', () => {
  const f = jplFile({ names: 'i,j,k,reff_um,lwc' });
  // Columns swapped by name: "lwc" is now the second value column, still the default.
  const g = parseLesText(f.bytes, 'ijk.txt');
  assert.deepEqual(Array.from(g.data), Array.from(f.reff));
  assert.equal(g.meta.variable, 'lwc');
  const first = parseLesText(f.bytes, 'ijk.txt', { variable: 'reff_um' });
  assert.deepEqual(Array.from(first.data), Array.from(f.lwc));
  assert.equal(first.meta.units, undefined);
  throwsGrid(() => parseLesText(f.bytes, 'ijk.txt', { variable: 'qv' }), mentions('variable', 'reff_um, lwc', '"qv"'));
});

test('SHDOM layout: 0-based, uneven levels kept in metres, spacing[2] their mean gap', () => {
  const f = shdomFile();
  const g = parseLesText(f.bytes, 'stcu.txt');
  assert.deepEqual(g.dims, f.dims);
  assert.deepEqual(Array.from(g.data), Array.from(f.lwc));
  assert.deepEqual(g.levels, [438, 463, 488, 512, 538]);
  assert.equal(g.spacing[0], 55);
  assert.equal(g.spacing[1], 55);
  assert.ok(Math.abs(g.spacing[2] - 25) < 1e-12);
  assert.equal(g.meta.indexBase, '0');
  assert.deepEqual(readLesTextHeader(f.bytes, 'stcu.txt').columns, ['x', 'y', 'z', 'lwc', 'reff']);
  // An index base given by the caller wins (here 1-based reads index 0 as out of range).
  throwsGrid(() => parseLesText(f.bytes, 'stcu.txt', { indexBase: 1 }), mentions('line 4, z', 'out of range', '1..5'));
});

test('nz = 1 and a single value column', () => {
  const text = '# one layer\n3,2,1\n0.1,0.1\n1.0\nx,y,z,lwc\n1,1,1,0.5\n3,2,1,2.25\n';
  const g = parseLesText(enc.encode(text), 'flat.txt');
  assert.deepEqual(g.dims, [3, 2, 1]);
  assert.deepEqual(Array.from(g.data), [0.5, 0, 0, 0, 0, 2.25]);
  assert.deepEqual(g.spacing, [100, 100, 100]);
});

test('CRLF line ends, blank lines and # comments between rows', () => {
  const f = jplFile();
  const lines = [...f.lines];
  lines.splice(7, 0, '', '# a comment row');
  lines[9] = `${lines[9]}   # trailing comment`;
  const g = parseLesText(enc.encode(`${lines.join('\r\n')}\r\n`), 'crlf.txt');
  assert.deepEqual(Array.from(g.data), Array.from(f.lwc));
});

test('the dataset lists the value columns as variables; open.ts claims matching .txt only', async () => {
  const f = jplFile();
  const ds = lesTextDataset(f.bytes, 'syn.txt');
  assert.equal(ds.format, 'les-text');
  assert.equal(ds.defaultVariable, 'lwc');
  assert.deepEqual(ds.variables.map((v) => [v.name, v.units, v.dims, v.times]),
    [['lwc', 'g m-3', f.dims, 1], ['reff', 'micron', f.dims, 1]]);
  assert.deepEqual(ds.variables[0].dimNames, ['z', 'y', 'x']);
  assert.deepEqual(Array.from((await ds.read('reff', 0)).data), Array.from(f.reff));
  const sum = await readSelection(ds, 'lwc+reff', 0);
  assert.deepEqual(Array.from(sum.data), Array.from(f.lwc).map((v, i) => Math.fround(v + f.reff[i])));

  const viaOpen = await openDataset(f.bytes, 'syn.txt');
  assert.deepEqual(viaOpen.variables.map((v) => v.name), ['lwc', 'reff']);
  const g = await openGrid(f.bytes, 'syn.txt', { variable: 'reff' });
  assert.equal(g.meta.variables, 'lwc,reff');
  assert.deepEqual(Array.from(g.data), Array.from(f.reff));
  // Other .txt files are not claimed: nobody's, so the "unrecognized" message lists the formats.
  await assert.rejects(openGrid(enc.encode('just some notes\n1 2 3\n'), 'notes.txt'), (e) => {
    assert.ok(e instanceof GridError);
    mentions('unrecognized grid file', 'LES text', '".txt"')(e);
    return true;
  });
  // This layout under another extension is not claimed either.
  await assert.rejects(openGrid(f.bytes, 'syn.dat'), mentions('unrecognized grid file'));
});

test('sniffLesText: the first lines decide', () => {
  assert.equal(sniffLesText(jplFile().bytes), true);
  assert.equal(sniffLesText(shdomFile().bytes), true);
  assert.equal(sniffLesText(readFileSync(fixtureTxt)), true);
  for (const t of ['', '#', '# c\n', 'x\n1,2,3\n', '# c\n1,2\n', '# c\n1,2,3,4\n', '# c\na,b,c\n', '# c\n1,2,3\nabc\n',
    '# c\n1.5,2,3\n', 'NRRD0004\n', '# c\n\n1,2,3\n']) {
    assert.equal(sniffLesText(enc.encode(t)), false, JSON.stringify(t));
  }
  assert.equal(sniffLesText(enc.encode('# c\n1,2,3\n')), true);
  assert.equal(sniffLesText(enc.encode('# c\n 4 5 6  # n\n0.1 0.1 1')), true);
});

// ---- refusals --------------------------------------------------------------------------------

test('bad files: GridError naming the line and field, with expected and found', () => {
  const base = jplFile({ nx: 3, ny: 3, nz: 2, levels: [0.4, 0.44] });
  const L = base.lines;
  const withLine = (n, text) => { const c = [...L]; c[n - 1] = text; return `${c.join('\n')}\n`; };
  const cases = [
    // [text, field fragment, more words]
    [withLine(6, '4,1,1,0.5,1'), 'line 6, x', 'out of range (1-based)', '1..3', 'found 4'],
    [withLine(6, '0,1,1,0.5,1'), 'line 6, x', 'out of range'],
    [withLine(6, '1,1,3,0.5,1'), 'line 6, z', '1..2'],
    [withLine(6, '1,-1,1,0.5,1'), 'line 6, y', 'out of range'],
    [withLine(6, '1.5,1,1,0.5,1'), 'line 6, x', 'not an integer'],
    [withLine(7, '1,1,2,abc,1'), 'line 7, lwc', 'not a number', '"abc"'],
    [withLine(7, '1,1,2,0.5,1e999'), 'line 7, reff', 'not a number'],
    [withLine(7, '1,1,2,0x10,1'), 'line 7, lwc', 'not a number'],
    [withLine(7, '1,1,2,,1'), 'line 7, lwc', 'not a number'],
    [withLine(7, '1,1,2,0.5'), 'line 7, row', 'wrong number of columns', 'expected 5'],
    [withLine(7, '1,1,2,0.5,1,7'), 'line 7, row', 'found 6'],
    [withLine(2, '100000,100000,100000'), 'line 2, nx,ny,nz', 'grid too large'],
    [withLine(2, '3,0,2'), 'line 2, nx,ny,nz', 'positive'],
    [withLine(2, '3,3'), 'line 2, nx,ny,nz', 'three positive integers'],
    [withLine(3, '0.02'), 'line 3, dx,dy', 'wrong number of values'],
    [withLine(3, '0.02,-1'), 'line 3, dy', 'positive'],
    [withLine(4, '0.4'), 'line 4, altitude levels', 'nz = 2'],
    [withLine(4, '0.44,0.4'), 'line 4, altitude level 2', 'rise'],
    [withLine(4, '0.4,x'), 'line 4, altitude level 2', 'not a number'],
    [withLine(1, 'no comment'), 'line 1, comment', 'starting with #'],
    [withLine(5, 'x,y,z,l-w c'), 'line 5, column header', 'bad column name'],
    [withLine(5, 'x,y,z,lwc,lwc'), 'line 5, column header', 'repeats'],
    [withLine(5, 'x,y,z'), 'line 5, column header', 'too few'],
    [`${L.slice(0, 5).join('\n')}\n`, 'row', 'no data rows'],
    [`${L.slice(0, 3).join('\n')}\n`, 'line 4, altitude levels', 'missing', 'ends after line 3'],
    [`${L.join('\n')}`, `line ${L.length}, end of file`, 'truncated'],
    [`${L.join('\n')}\n${L[6]}\n`, `line ${L.length + 1}, x,y,z`, 'listed twice'],
  ];
  for (const [text, field, ...words] of cases) {
    throwsGrid(() => parseLesText(enc.encode(text), 'bad.txt'), (e) => {
      assert.equal(e.file, 'bad.txt');
      assert.ok(e.field.includes(field), `field "${e.field}" lacks "${field}" (${e.message})`);
      mentions(...words)(e);
    });
  }
});

// ---- truncation and fuzz -----------------------------------------------------------------------

/**
 * Independent expectation for a prefix that ends at a line end after the header: the rows so
 * far (a sparse list has no row count, so such a prefix is a valid, smaller file).
 */
function expectedPrefix(text, header, col, base) {
  const { dims: [nx, ny, nz], columns } = header;
  const out = new Float32Array(nx * ny * nz);
  const sep = header.layout === 'jpl-les' ? ',' : /\s+/;
  let rows = 0;
  const lines = text.split('\n').slice(header.layout === 'jpl-les' ? 4 : 3);
  for (const l of lines) {
    const t = l.replace(/#.*/, '').trim();
    if (!t || /^[A-Za-z]/.test(t)) continue;
    const p = t.split(sep).map((x) => x.trim());
    assert.equal(p.length, columns.length);
    out[(p[0] - base) + nx * ((p[1] - base) + ny * (p[2] - base))] = Number(p[col]);
    rows++;
  }
  return rows ? out : null;
}

/**
 * Every prefix (all up to `exhaustive` bytes, then `steps` spread ones and the ends of a few
 * lines and the bytes around them) fails with a GridError -- unless it ends at a line end
 * after at least one row, when it must parse to exactly the rows so far.
 */
async function truncations(bytes, { exhaustive = 1024, steps = 300 } = {}) {
  const text = new TextDecoder().decode(bytes);
  const header = readLesTextHeader(bytes, 'full.txt');
  const col = header.columns.indexOf('lwc');
  const lengths = new Set();
  for (let n = 0; n < Math.min(exhaustive, bytes.length); n++) lengths.add(n);
  for (let s = 0; s < steps; s++) lengths.add(Math.floor((bytes.length * s) / steps));
  let nl = 0;
  for (let i = 0, count = 0; i < bytes.length && count < 60; i++) {
    if (bytes[i] !== 10) continue;
    nl++;
    if (nl % Math.max(1, Math.floor(text.length / 40 / 30)) !== 0) continue;
    for (const d of [-2, -1, 0, 1, 2]) if (i + 1 + d >= 0 && i + 1 + d < bytes.length) lengths.add(i + 1 + d);
    count++;
  }
  lengths.add(bytes.length - 1);
  let parsed = 0, failed = 0;
  for (const n of lengths) {
    const prefix = bytes.subarray(0, n);
    const r = await outcome((b) => parseLesText(b, 'prefix.txt'), prefix, `prefix ${n}/${bytes.length}`);
    const want = n > 0 && bytes[n - 1] === 10 ? expectedPrefix(text.slice(0, n), header, col, header.indexBase) : null;
    if (want) {
      assert.equal(r, 'parsed', `prefix ${n} ends a row: it must parse`);
      assert.deepEqual(Array.from(parseLesText(prefix, 'prefix.txt').data), Array.from(want), `prefix ${n}`);
      parsed++;
    } else {
      assert.equal(r, 'error', `prefix of ${n} of ${bytes.length} bytes parsed; it must fail`);
      failed++;
    }
  }
  return { parsed, failed };
}

test('truncation: synthetic files', async () => {
  for (const f of [jplFile(), shdomFile()]) {
    const { parsed, failed } = await truncations(f.bytes, { exhaustive: f.bytes.length });
    assert.equal(parsed + failed, f.bytes.length);
    // Every row end but the last (the whole file is not a prefix).
    assert.equal(parsed, f.lines.length - (f.lines[4] === 'x,y,z,lwc,reff' ? 5 : 3) - 1);
  }
});

test('truncation: rico32x37x26.txt', async () => {
  const { parsed, failed } = await truncations(new Uint8Array(readFileSync(fixtureTxt)));
  assert.ok(parsed > 10 && failed > 1000, `${parsed} parsed, ${failed} failed`);
});

test(`mutation fuzz: synthetic JPL-LES and SHDOM files (${fuzzCases(1500)} cases each)`, async () => {
  for (const [i, f] of [jplFile(), shdomFile()].entries()) {
    const r = await mutationFuzz((b) => parseLesText(b, 'fuzz.txt'), f.bytes, { cases: fuzzCases(1500), seed: 31 + i });
    assert.equal(r.parsed + r.errors, fuzzCases(1500));
    assert.ok(r.errors > 0);
  }
});

test(`mutation fuzz: rico32x37x26.txt (${fuzzCases(1500)} cases)`, async () => {
  const bytes = new Uint8Array(readFileSync(fixtureTxt));
  const r = await mutationFuzz((b) => parseLesText(b, 'fuzz.txt'), bytes, { cases: fuzzCases(1500), seed: 7 });
  assert.equal(r.parsed + r.errors, fuzzCases(1500));
  assert.ok(r.errors > 0, JSON.stringify(r));
});

// ---- real files --------------------------------------------------------------------------------

test('fixture rico32x37x26.txt equals rico32x37x26_lwc.nrrd exactly', async () => {
  const g = parseLesText(new Uint8Array(readFileSync(fixtureTxt)), 'rico32x37x26.txt');
  const n = await readNrrdFile(join(fixtures, 'real', 'rico32x37x26_lwc.nrrd'));
  assert.deepEqual(g.dims, n.dims);
  assert.deepEqual(g.spacing, n.spacing);
  assert.equal(g.levels, undefined); // 0.44..1.44 km every 40 m: even
  assert.equal(g.data.length, n.data.length);
  for (let i = 0; i < g.data.length; i++) {
    if (!Object.is(g.data[i], n.data[i])) assert.fail(`voxel ${i}: ${g.data[i]} != ${n.data[i]}`);
  }
  assert.equal(g.meta.units, n.meta.units);
});

test('CLI (in-process): info on the fixture lists lwc and reff; --var reff', async () => {
  const r = await runCli(['info', fixtureTxt, '--json']);
  assert.equal(r.code, 0);
  const j = r.json;
  assert.equal(j.format, 'les-text');
  assert.deepEqual(j.variables, ['lwc', 'reff']);
  assert.equal(j.variable, 'lwc');
  assert.equal(j.units, 'g m-3');
  assert.deepEqual(j.dims, [32, 37, 26]);
  assert.deepEqual(j.spacing, [20, 20, 40]);
  const reff = (await runCli(['info', fixtureTxt, '--var', 'reff', '--json'])).json;
  assert.equal(reff.variable, 'reff');
  assert.equal(reff.units, 'micron');
});

test('CLI: a wrong --var exits 1 naming the columns', () => {
  const bad = spawnCli(['info', fixtureTxt, '--var', 'qc']);
  assert.equal(bad.status, 1, bad.stderr);
  assert.match(bad.stderr, /no such variable \(expected one of lwc, reff, found "qc"\)/);
});

test('real LES text files equal their dense raw + JSON references', { skip: !haveShared && 'no ../shared/data/real' }, () => {
  const dir = real('les_at3d');
  const txts = readdirSync(dir).filter((f) => f.endsWith('.txt'));
  assert.ok(txts.length >= 3);
  for (const txt of txts) {
    const stem = txt.slice(0, -4);
    const json = readdirSync(dir).find((f) => f.startsWith(`${stem}_`) && f.endsWith('.json'));
    assert.ok(json, `reference for ${txt}`);
    const ref = JSON.parse(readFileSync(join(dir, json), 'utf8'));
    const raw = readFileSync(join(dir, ref.file));
    const want = new Float32Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.length));
    const bytes = new Uint8Array(readFileSync(join(dir, txt)));
    assert.equal(sniffLesText(bytes), true, txt);
    const g = parseLesText(bytes, txt);
    assert.deepEqual(g.dims, ref.dims_xyz, txt);
    assert.equal(g.meta.units, ref.units);
    assert.equal(g.meta.variable, ref.variable);
    assert.deepEqual(g.spacing.slice(0, 2), [ref.dx_m, ref.dy_m]);
    const z = ref.z_levels_km.map((v) => Math.round(v * 1e6) / 1e3);
    if (g.levels) assert.deepEqual(g.levels, z, txt);
    assert.ok(Math.abs(g.spacing[2] - (z.at(-1) - z[0]) / (z.length - 1)) < 1e-9);
    let min = Infinity, max = -Infinity;
    for (let i = 0; i < want.length; i++) {
      if (!Object.is(g.data[i], want[i])) assert.fail(`${txt}: voxel ${i}: ${g.data[i]} != ${want[i]}`);
      min = Math.min(min, g.data[i]);
      max = Math.max(max, g.data[i]);
    }
    assert.equal(min, ref.min);
    assert.equal(max, ref.max);
  }
});
