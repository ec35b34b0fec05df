// AT3D / SHDOM LES cloud-field text files (CloudTomography/AT3D at3d/data/synthetic_cloud_fields):
// a sparse list of voxels with one or more value columns. Two layouts are read:
//
//   JPL-LES (AT3D's load_from_csv), comma separated, 1-based indices:
//     # comment
//     32,37,26      # nx,ny,nz
//     0.020,0.020   # dx,dy [km, km]
//     0.440,0.480,...   # nz altitude levels [km]
//     x,y,z,lwc,reff          (column header; the index columns may be named i,j,k)
//     2,2,4,0.00675,12.52100  (one row per listed voxel)
//
//   SHDOM, whitespace separated, 0-based indices, no column header:
//     # comment
//     64 64 16
//     0.055 0.055 0.438 0.463 ...   (dx dy [km] and the nz levels [km] on one line)
//     0 0 0 0.00000 0.000           (x y z lwc reff)
//
// The index bases are not written in the files: they were determined against the dense raw +
// JSON references in shared/data/real/les_at3d (RICO files: 1-based; les_stcu: 0-based, it lists
// index 0); options.indexBase overrides. Voxels not listed are 0. Units are not in the files
// either: lwc in g m-3 and reff in micron are the AT3D/SHDOM conventions (AT3D's Mie tables take
// reff in micron; the references' JSON says "g m-3" for lwc). Runs in the page: no Node imports.
import { type Dataset, type VariableInfo } from './dataset.js';
import { type Grid, GridError, checkDims } from './grid.js';
import { levelsAreEven } from './resample.js';

export interface LesTextOptions {
  /** Value column to read, by header name (default: lwc, else the first value column). */
  variable?: string;
  /** Index base of the x,y,z columns (default: 1 in the JPL-LES layout, 0 in the SHDOM layout). */
  indexBase?: 0 | 1;
}

export interface LesTextHeader {
  layout: 'jpl-les' | 'shdom';
  /** The first line, without its '#'. */
  comment: string;
  dims: [number, number, number];
  /** Horizontal spacing in metres. */
  dx: number;
  dy: number;
  /** The nz altitude levels in metres (rising). */
  levels: number[];
  /** Column names, the three index columns first (from the header line, else x,y,z,lwc,reff,veff,...). */
  columns: string[];
  /** True when the file has a column header line. */
  namedColumns: boolean;
  indexBase: 0 | 1;
}

/** Units of the value columns AT3D/SHDOM write (by lower-case name). */
const UNITS: Record<string, string> = { lwc: 'g m-3', reff: 'micron' };
/** Names of unnamed value columns (SHDOM: lwc, reff, veff). */
const DEFAULT_VALUE_COLUMNS = ['lwc', 'reff', 'veff'];
const NUMBER = /^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$/;
const INTEGER = /^[+-]?\d+$/;
const NAME = /^[A-Za-z_][A-Za-z0-9_.-]*$/;

/**
 * Cheap check that a file looks like this format (for .txt files): a first line starting with
 * '#', a second line of exactly three positive integers (nx ny nz, comma or space separated,
 * an optional trailing # comment), and a third line (when within the first 4 KiB) starting with
 * a number.
 */
export function sniffLesText(bytes: Uint8Array): boolean {
  let start = 0;
  if (bytes[0] === 0xef && bytes[1] === 0xbb && bytes[2] === 0xbf) start = 3;
  const end = Math.min(bytes.length, start + 4096);
  let s = '';
  for (let i = start; i < end; i++) s += String.fromCharCode(bytes[i]);
  const lines = s.split('\n').map((l) => l.replace(/\r$/, ''));
  if (lines.length < 2 || !lines[0].startsWith('#')) return false;
  if (!/^\s*\d+(\s*,\s*|\s+)\d+(\s*,\s*|\s+)\d+\s*(#.*)?$/.test(lines[1])) return false;
  if (lines.length >= 3) {
    const first = lines[2].trim().split(/[\s,]+/)[0];
    if (lines.length > 3 || first.length > 0) return NUMBER.test(first);
  }
  return true;
}

// ---- lines ----------------------------------------------------------------------------------

interface Line {
  /** 1-based line number. */
  n: number;
  /** Text without the comment ('#' to the end) and surrounding space. */
  text: string;
  raw: string;
}

class Lines {
  private pos = 0;
  private n = 0;
  constructor(private readonly s: string) {}
  /** The next line, or null at the end of the text. */
  next(): Line | null {
    if (this.pos >= this.s.length) return null;
    let e = this.s.indexOf('\n', this.pos);
    if (e < 0) e = this.s.length;
    let raw = this.s.slice(this.pos, e);
    this.pos = e + 1;
    this.n++;
    if (raw.endsWith('\r')) raw = raw.slice(0, -1);
    const hash = raw.indexOf('#');
    return { n: this.n, raw, text: (hash >= 0 ? raw.slice(0, hash) : raw).trim() };
  }
  get lineNumber(): number {
    return this.n;
  }
}

function show(s: string): string {
  return JSON.stringify(s.length > 40 ? `${s.slice(0, 40)}...` : s);
}

/** Decimal km to metres without binary rounding noise ("0.020" -> 20, "0.438" -> 438). */
function kmToMetres(token: string): number {
  const m = /^([+-]?(?:\d+\.?\d*|\.\d+))(?:[eE]([+-]?\d+))?$/.exec(token);
  if (!m) return NaN;
  return Number(`${m[1]}e${(m[2] ? Number(m[2]) : 0) + 3}`);
}

function decode(bytes: Uint8Array): string {
  let s = new TextDecoder('utf-8').decode(bytes);
  if (s.charCodeAt(0) === 0xfeff) s = s.slice(1);
  return s;
}

// ---- header ---------------------------------------------------------------------------------

interface Parsed {
  header: LesTextHeader;
  lines: Lines;
  split: (text: string) => string[];
  /** The first data row when it was read while looking for a header. */
  firstRow: Line | null;
}

function parseHeader(text: string, name: string, options: LesTextOptions): Parsed {
  // A file that does not end in a newline was cut off (the last row may be missing digits).
  if (text.length > 0 && !text.endsWith('\n')) {
    let lastLine = 1;
    for (let i = text.indexOf('\n'); i >= 0; i = text.indexOf('\n', i + 1)) lastLine++;
    const tail = text.slice(Math.max(0, text.lastIndexOf('\n') + 1));
    throw new GridError(name, `line ${lastLine}, end of file`, 'no newline after the last line: the file looks truncated',
      'every line (the last one too) ending in a newline', show(tail));
  }
  const lines = new Lines(text);
  const need = (what: string): Line => {
    const l = lines.next();
    if (!l) {
      const n = lines.lineNumber + 1;
      throw new GridError(name, `line ${n}, ${what}`, `missing (the file ends after line ${n - 1})`, what, 'end of file');
    }
    return l;
  };
  const l1 = need('comment');
  if (!l1.raw.startsWith('#')) {
    throw new GridError(name, 'line 1, comment', 'not a comment line', 'a first line starting with #', show(l1.raw));
  }
  const comment = l1.raw.slice(1).trim();

  const l2 = need('nx,ny,nz');
  const comma = l2.text.includes(',');
  const split = comma
    ? (t: string) => t.split(',').map((x) => x.trim())
    : (t: string) => (t === '' ? [''] : t.split(/\s+/));
  const d = split(l2.text);
  if (d.length !== 3 || !d.every((x) => /^\d+$/.test(x))) {
    throw new GridError(name, `line 2, nx,ny,nz`, 'bad grid size', 'three positive integers nx,ny,nz', show(l2.raw));
  }
  const dims: [number, number, number] = [Number(d[0]), Number(d[1]), Number(d[2])];
  checkDims(name, 'line 2, nx,ny,nz', dims);
  const nz = dims[2];

  const l3 = need('dx,dy');
  const t3 = split(l3.text);
  let layout: LesTextHeader['layout'];
  let levelTokens: string[];
  let levelLine: Line;
  if (t3.length === 2) {
    layout = 'jpl-les';
    levelLine = need('altitude levels');
    levelTokens = split(levelLine.text);
  } else if (t3.length === 2 + nz) {
    layout = 'shdom';
    levelLine = l3;
    levelTokens = t3.slice(2);
  } else {
    throw new GridError(name, 'line 3, dx,dy', 'wrong number of values',
      `2 (dx,dy [km]) or ${2 + nz} (dx dy [km] and the ${nz} levels)`, `${t3.length}: ${show(l3.raw)}`);
  }
  const horiz = t3.slice(0, 2).map((t, i) => {
    const v = NUMBER.test(t) ? kmToMetres(t) : NaN;
    if (!(Number.isFinite(v) && v > 0)) {
      throw new GridError(name, `line 3, ${i === 0 ? 'dx' : 'dy'}`, 'not a positive number (km)', 'a positive decimal number', show(t));
    }
    return v;
  });
  if (levelTokens.length !== nz) {
    throw new GridError(name, `line ${levelLine.n}, altitude levels`, 'wrong number of levels',
      `nz = ${nz} levels [km]`, `${levelTokens.length}: ${show(levelLine.raw)}`);
  }
  const levels = levelTokens.map((t, k) => {
    const v = NUMBER.test(t) ? kmToMetres(t) : NaN;
    if (!Number.isFinite(v)) {
      throw new GridError(name, `line ${levelLine.n}, altitude level ${k + 1}`, 'not a number (km)', 'a decimal number', show(t));
    }
    return v;
  });
  for (let k = 1; k < nz; k++) {
    if (!(levels[k] > levels[k - 1])) {
      throw new GridError(name, `line ${levelLine.n}, altitude level ${k + 1}`, 'levels must rise',
        `more than ${levelTokens[k - 1]} km`, levelTokens[k]);
    }
  }
  const indexBase = options.indexBase ?? (layout === 'jpl-les' ? 1 : 0);
  if (indexBase !== 0 && indexBase !== 1) {
    throw new GridError(name, 'indexBase', 'unknown index base', '0 or 1', String(indexBase));
  }

  // The column header (optional): the first non-blank line, when its first field is not a number.
  let firstRow: Line | null = null;
  let columns: string[] | null = null;
  for (let l = lines.next(); l; l = lines.next()) {
    if (l.text === '') continue;
    const t = split(l.text);
    if (NUMBER.test(t[0])) {
      firstRow = l;
      break;
    }
    if (t.length < 4) {
      throw new GridError(name, `line ${l.n}, column header`, 'too few columns', 'x,y,z and at least one value column', show(l.raw));
    }
    for (const c of t) {
      if (!NAME.test(c)) throw new GridError(name, `line ${l.n}, column header`, 'bad column name', 'names like x,y,z,lwc,reff', show(c));
    }
    if (new Set(t).size !== t.length) {
      throw new GridError(name, `line ${l.n}, column header`, 'a column name repeats', 'distinct names', show(l.raw));
    }
    columns = t;
    break;
  }
  const namedColumns = columns !== null;
  if (!columns) {
    const count = firstRow ? split(firstRow.text).length : 4;
    columns = ['x', 'y', 'z'];
    for (let c = 3; c < Math.max(4, count); c++) columns.push(DEFAULT_VALUE_COLUMNS[c - 3] ?? `column${c + 1}`);
  }
  return {
    header: { layout, comment, dims, dx: horiz[0], dy: horiz[1], levels, columns, namedColumns, indexBase },
    lines, split, firstRow,
  };
}

/** The header (layout, dims, spacing, levels, columns) without reading the rows. */
export function readLesTextHeader(bytes: Uint8Array, name: string, options: LesTextOptions = {}): LesTextHeader {
  return parseHeader(decode(bytes), name, options).header;
}

function pickColumn(h: LesTextHeader, name: string, variable: string | undefined): number {
  const values = h.columns.slice(3);
  if (variable === undefined) {
    const lwc = values.indexOf('lwc');
    return 3 + (lwc >= 0 ? lwc : 0);
  }
  const i = values.indexOf(variable);
  if (i < 0) throw new GridError(name, 'variable', 'no such column', `one of ${values.join(', ')}`, JSON.stringify(variable));
  return 3 + i;
}

function unitsOf(column: string): string | undefined {
  return UNITS[column.toLowerCase()];
}

// ---- rows -----------------------------------------------------------------------------------

/** Reads one value column as a Grid (dims [nx, ny, nz], spacing in metres, uneven levels kept). */
export function parseLesText(bytes: Uint8Array, name: string, options: LesTextOptions = {}): Grid {
  const { header: h, lines, split, firstRow } = parseHeader(decode(bytes), name, options);
  const col = pickColumn(h, name, options.variable);
  const [nx, ny, nz] = h.dims;
  const count = nx * ny * nz;
  const data = new Float32Array(count);
  const seen = new Uint8Array(count);
  const ncol = h.columns.length;
  const base = h.indexBase;
  const sizes = [nx, ny, nz];
  let rows = 0;
  for (let l = firstRow ?? lines.next(); l; l = lines.next()) {
    if (l.text === '') continue;
    const t = split(l.text);
    if (t.length !== ncol) {
      throw new GridError(name, `line ${l.n}, row`, 'wrong number of columns', `${ncol} (${h.columns.join(',')})`, `${t.length}: ${show(l.raw)}`);
    }
    let flat = 0;
    for (let a = 2; a >= 0; a--) {
      const tok = t[a];
      if (!INTEGER.test(tok)) {
        throw new GridError(name, `line ${l.n}, ${h.columns[a]}`, 'not an integer index', 'an integer', show(tok));
      }
      const i = Number(tok) - base;
      if (!(i >= 0 && i < sizes[a])) {
        throw new GridError(name, `line ${l.n}, ${h.columns[a]}`, `index out of range (${base}-based)`,
          `${base}..${sizes[a] - 1 + base}`, tok);
      }
      flat = flat * sizes[a] + i;
    }
    let value = 0;
    for (let c = 3; c < ncol; c++) {
      const tok = t[c];
      const v = NUMBER.test(tok) ? Number(tok) : NaN;
      if (!Number.isFinite(v)) {
        throw new GridError(name, `line ${l.n}, ${h.columns[c]}`, 'not a number', 'a finite decimal number', show(tok));
      }
      if (c === col) value = v;
    }
    if (seen[flat]) {
      throw new GridError(name, `line ${l.n}, ${h.columns.slice(0, 3).join(',')}`, 'voxel listed twice',
        'each voxel at most once', t.slice(0, 3).join(','));
    }
    seen[flat] = 1;
    data[flat] = value;
    rows++;
  }
  if (rows === 0) {
    throw new GridError(name, `line ${lines.lineNumber + 1}, row`, 'no data rows (the file may be truncated)',
      `rows of ${h.columns.join(',')}`, 'end of file');
  }
  const even = levelsAreEven(h.levels);
  const dz = nz > 1 ? (h.levels[nz - 1] - h.levels[0]) / (nz - 1) : h.dx;
  const column = h.columns[col];
  const meta: Record<string, string> = {
    variable: column,
    spacingUnits: 'm',
    layout: h.layout === 'jpl-les' ? 'JPL-LES text (AT3D load_from_csv)' : 'SHDOM LES text',
    indexBase: String(base),
    columns: h.columns.join(','),
    rows: String(rows),
    'z levels': `${h.levels[0]}..${h.levels[nz - 1]} m${nz > 1 ? (even ? `, every ${dz}` : ', uneven') : ''}`,
  };
  const units = unitsOf(column);
  if (units) meta.units = units;
  if (h.comment) meta.comment = h.comment.length > 200 ? `${h.comment.slice(0, 200)}...` : h.comment;
  const grid: Grid = {
    dims: [nx, ny, nz], data, valueType: 'float32', spacing: [h.dx, h.dy, dz], format: 'les-text', name, meta,
  };
  if (!even) grid.levels = h.levels.slice();
  return grid;
}

/** The file as a Dataset: one variable per value column (lwc, reff, ...), no time axis. */
export function lesTextDataset(bytes: Uint8Array, name: string, options: LesTextOptions = {}): Dataset {
  const h = readLesTextHeader(bytes, name, options);
  const values = h.columns.slice(3);
  const dimNames = [h.columns[2], h.columns[1], h.columns[0]];
  const variables: VariableInfo[] = values.map((v) => {
    const info: VariableInfo = { name: v, dims: h.dims, times: 1, dimNames };
    const units = unitsOf(v);
    if (units) info.units = units;
    return info;
  });
  const defaultVariable = h.columns[pickColumn(h, name, undefined)];
  return {
    name,
    format: 'les-text',
    variables,
    defaultVariable,
    read: async (variable, time) => {
      if (time !== 0) throw new GridError(name, 'time', 'time index out of range', '0 (the file has no time axis)', String(time));
      return parseLesText(bytes, name, { ...options, variable });
    },
  };
}
