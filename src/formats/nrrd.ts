// NRRD reader and writer (http://teem.sourceforge.net/nrrd/format.html), attached headers only.
// Runs in the page as well as in Node: no Node imports; gzip goes through DecompressionStream.
import { type Grid, GridError, type ValueType, checkDims } from './grid.js';
import { type Endian, bytesPerValue, decodeValues, encodeValues } from './values.js';
import { InflateError, inflateCapped } from './inflate.js';

type Encoding = 'raw' | 'gzip' | 'ascii';

interface Field { label: string; value: string; }

interface Header {
  magic: string;
  /** Fields by normalized identifier (lower case, no spaces: "byteskip", "spacedirections"). */
  fields: Map<string, Field>;
  keyValues: Map<string, string>;
  /** Offset of the first byte after the blank line ending the header; -1 when there is none. */
  dataStart: number;
}

interface Layout {
  dims: [number, number, number];
  count: number;
  valueType: ValueType;
  encoding: Encoding;
  endian: Endian;
  byteSkip: number;
  lineSkip: number;
  spacing: [number, number, number];
}

/** The spellings the format allows for each type (lower case, single spaces). */
const TYPES: Record<string, ValueType> = {};
function addType(type: ValueType, names: string[]): void {
  for (const n of names) TYPES[n] = type;
}
addType('int8', ['char', 'signed char', 'int8', 'int8_t']);
addType('uint8', ['uchar', 'unsigned char', 'uint8', 'uint8_t']);
addType('int16', ['short', 'short int', 'signed short', 'signed short int', 'int16', 'int16_t']);
addType('uint16', ['ushort', 'unsigned short', 'unsigned short int', 'uint16', 'uint16_t']);
addType('int32', ['int', 'signed int', 'int32', 'int32_t']);
addType('uint32', ['uint', 'unsigned int', 'uint32', 'uint32_t']);
addType('float32', ['float']);
addType('float64', ['double']);
const UNSUPPORTED_TYPES = new Set(['longlong', 'long long', 'long long int', 'signed long long',
  'signed long long int', 'int64', 'int64_t', 'ulonglong', 'unsigned long long',
  'unsigned long long int', 'uint64', 'uint64_t', 'block']);
const SUPPORTED_TYPES = 'int8, uint8, int16, uint16, int32, uint32, float, double';

const ENCODINGS: Record<string, Encoding> = {
  raw: 'raw', gzip: 'gzip', gz: 'gzip', ascii: 'ascii', text: 'ascii', txt: 'ascii',
};
const UNSUPPORTED_ENCODINGS = new Set(['hex', 'bzip2', 'bz2', 'zrl']);

/** Largest byte skip accepted inside gzip data (those bytes are inflated and dropped). */
const MAX_GZIP_SKIP = 2 ** 26;

/** The format allows at most 16 axes. */
const MAX_DIMENSION = 16;

export async function parseNrrd(bytes: Uint8Array, name: string): Promise<Grid> {
  const header = readHeader(bytes, name);
  const layout = readLayout(header, name);
  const data = await readData(bytes, header.dataStart, layout, name);
  return {
    dims: layout.dims,
    data,
    valueType: layout.valueType,
    spacing: layout.spacing,
    format: 'nrrd',
    name,
    meta: buildMeta(header, layout),
  };
}

// ---- header text -------------------------------------------------------------------------

/** Shows a piece of file text in a message: quoted, control characters escaped, short. */
function show(s: string): string {
  const t = s.length > 40 ? `${s.slice(0, 40)}...` : s;
  return JSON.stringify(t);
}

function readHeader(bytes: Uint8Array, name: string): Header {
  const magicEnd = bytes.indexOf(0x0a);
  const magic = latin1(bytes.subarray(0, magicEnd < 0 ? Math.min(bytes.length, 16) : Math.min(magicEnd, 64))).replace(/\r$/, '');
  if (!/^NRRD000[1-5]$/.test(magic)) {
    throw new GridError(name, 'magic', 'not a NRRD file', 'NRRD0001 to NRRD0005', show(magic));
  }
  if (magicEnd < 0) throw new GridError(name, 'header', 'file ends after the magic', 'header fields', 'end of file');
  // The header ends at the first empty line ("\n\n" or "\n\r\n").
  let lineStart = magicEnd + 1;
  let dataStart = -1;
  let end = bytes.length;
  for (;;) {
    const nl = bytes.indexOf(0x0a, lineStart);
    if (nl < 0) break;
    if (nl === lineStart || (nl === lineStart + 1 && bytes[lineStart] === 0x0d)) {
      dataStart = nl + 1;
      end = lineStart;
      break;
    }
    lineStart = nl + 1;
  }
  const text = new TextDecoder('utf-8').decode(bytes.subarray(magicEnd + 1, end));
  const fields = new Map<string, Field>();
  const keyValues = new Map<string, string>();
  text.split('\n').forEach((raw, i) => {
    const line = raw.replace(/\r$/, '');
    if (line === '' || line.startsWith('#')) return;
    parseLine(line, i + 2, fields, keyValues, name);
  });
  return { magic, fields, keyValues, dataStart };
}

function latin1(b: Uint8Array): string {
  let s = '';
  for (const c of b) s += String.fromCharCode(c);
  return s;
}

function parseLine(line: string, lineNo: number, fields: Map<string, Field>,
  keyValues: Map<string, string>, name: string): void {
  const kv = line.indexOf(':=');
  let colon = line.indexOf(': ');
  if (colon < 0 && line.endsWith(':')) colon = line.length - 1;
  if (kv >= 0 && (colon < 0 || kv < colon)) {
    keyValues.set(line.slice(0, kv), unescapeValue(line.slice(kv + 2)));
    return;
  }
  if (colon <= 0) {
    throw new GridError(name, `header line ${lineNo}`, 'not a field or key/value pair',
      '"field: value" or "key:=value"', show(line));
  }
  const label = line.slice(0, colon).trim();
  const id = label.toLowerCase().replace(/\s+/g, '');
  if (fields.has(id)) {
    throw new GridError(name, label, 'field given twice', 'one line', `lines with "${fields.get(id)?.label}" and "${label}"`);
  }
  fields.set(id, { label, value: line.slice(colon + 1).trim() });
}

/** Key/value values escape newline as \n and backslash as \\. */
function unescapeValue(v: string): string {
  return v.replace(/\\(\\|n)/g, (_m, c: string) => (c === 'n' ? '\n' : '\\'));
}

// ---- fields ------------------------------------------------------------------------------

function readLayout(h: Header, name: string): Layout {
  const detached = h.fields.get('datafile');
  if (detached) {
    throw new GridError(name, detached.label, 'detached data files are not supported',
      'data in the same file after the header', show(detached.value));
  }
  const required = (id: string): Field => {
    const f = h.fields.get(id);
    if (!f) throw new GridError(name, id, 'missing required field', `a line "${id}: ..."`, 'none');
    return f;
  };
  const valueType = readType(required('type'), name);
  const dimension = readInteger(required('dimension'), name, 1, MAX_DIMENSION);
  const sizes = readSizes(required('sizes'), dimension, name);
  const encoding = readEncoding(required('encoding'), name);
  if (h.dataStart < 0) {
    throw new GridError(name, 'header', 'no blank line ends the header (file truncated?)', 'an empty line before the data', 'end of file');
  }
  const endian = readEndian(h.fields.get('endian'), valueType, encoding, name);
  const skip = h.fields.get('byteskip');
  const byteSkip = skip ? readInteger(skip, name, -1, Number.MAX_SAFE_INTEGER) : 0;
  if (skip && byteSkip === -1 && encoding !== 'raw') {
    throw new GridError(name, skip.label, '-1 (data at the end of the file) needs raw encoding', 'byte skip >= 0', `-1 with encoding ${encoding}`);
  }
  if (skip && encoding === 'gzip' && byteSkip > MAX_GZIP_SKIP) {
    // Skipped bytes must be inflated too: bound the work a lying header can ask for.
    throw new GridError(name, skip.label, 'too large for gzip data', `at most ${MAX_GZIP_SKIP}`, String(byteSkip));
  }
  const lines = h.fields.get('lineskip');
  const lineSkip = lines ? readInteger(lines, name, 0, Number.MAX_SAFE_INTEGER) : 0;
  const axisSpacing = readSpacings(h, dimension, name);
  const kept = keptAxes(sizes, name);
  const dims = pad3(kept.map((a) => sizes[a]));
  const spacing = pad3(kept.map((a) => axisSpacing[a]));
  const count = checkDims(name, 'sizes', dims);
  return { dims, count, valueType, encoding, endian, byteSkip, lineSkip, spacing };
}

function readType(f: Field, name: string): ValueType {
  const t = f.value.toLowerCase().replace(/\s+/g, ' ');
  const type = TYPES[t];
  if (type) return type;
  if (UNSUPPORTED_TYPES.has(t)) {
    throw new GridError(name, f.label, `unsupported type "${f.value}" (64-bit integers and blocks are not read)`, SUPPORTED_TYPES, show(f.value));
  }
  throw new GridError(name, f.label, 'unknown type', SUPPORTED_TYPES, show(f.value));
}

function readInteger(f: Field, name: string, min: number, max: number): number {
  const v = /^[-+]?\d+$/.test(f.value) ? Number(f.value) : NaN;
  if (!Number.isSafeInteger(v) || v < min || v > max) {
    throw new GridError(name, f.label, 'bad integer', `an integer from ${min} to ${max}`, show(f.value));
  }
  return v;
}

function readSizes(f: Field, dimension: number, name: string): number[] {
  const parts = f.value.split(/\s+/).filter((s) => s !== '');
  if (parts.length !== dimension) {
    throw new GridError(name, f.label, `wrong number of sizes for dimension ${dimension}`, `${dimension} sizes`, `${parts.length}: ${show(f.value)}`);
  }
  return parts.map((p) => {
    const v = /^\+?\d+$/.test(p) ? Number(p) : NaN;
    if (!Number.isSafeInteger(v) || v < 1) {
      throw new GridError(name, f.label, 'each size must be a positive integer', 'integers >= 1', show(f.value));
    }
    return v;
  });
}

function readEncoding(f: Field, name: string): Encoding {
  const e = f.value.toLowerCase();
  const enc = ENCODINGS[e];
  if (enc) return enc;
  const why = UNSUPPORTED_ENCODINGS.has(e) ? `encoding "${f.value}" is not supported` : 'unknown encoding';
  throw new GridError(name, f.label, why, 'raw, gzip or ascii', show(f.value));
}

function readEndian(f: Field | undefined, type: ValueType, encoding: Encoding, name: string): Endian {
  if (!f) {
    if (bytesPerValue(type) > 1 && encoding !== 'ascii') {
      throw new GridError(name, 'endian', `missing, required for ${type} values with ${encoding} encoding`, 'little or big', 'none');
    }
    return 'little';
  }
  const e = f.value.toLowerCase();
  if (e !== 'little' && e !== 'big') throw new GridError(name, f.label, 'unknown byte order', 'little or big', show(f.value));
  return e;
}

/** Per-axis spacing: lengths of the space direction vectors, else "spacings", else 1. */
function readSpacings(h: Header, dimension: number, name: string): number[] {
  const dirs = h.fields.get('spacedirections');
  const spacings = h.fields.get('spacings');
  let values: number[];
  if (dirs) values = readDirections(dirs, dimension, name);
  else if (spacings) values = readSpacingList(spacings, dimension, name);
  else values = new Array<number>(dimension).fill(NaN);
  // Negative spacing flips an axis; we keep the magnitude. Unknown or zero: 1.
  return values.map((v) => (Number.isFinite(v) && v !== 0 ? Math.abs(v) : 1));
}

function readSpacingList(f: Field, dimension: number, name: string): number[] {
  const parts = f.value.split(/\s+/).filter((s) => s !== '');
  if (parts.length !== dimension) {
    throw new GridError(name, f.label, `wrong number of spacings for dimension ${dimension}`, `${dimension} numbers`, `${parts.length}: ${show(f.value)}`);
  }
  return parts.map((p) => {
    if (/^(nan|none)$/i.test(p)) return NaN;
    const v = Number(p);
    if (!Number.isFinite(v)) throw new GridError(name, f.label, 'bad number', 'numbers or nan', show(p));
    return v;
  });
}

function readDirections(f: Field, dimension: number, name: string): number[] {
  const parts = f.value.match(/\([^()]*\)|[^\s()]+/g) ?? [];
  if (parts.length !== dimension) {
    throw new GridError(name, f.label, `wrong number of vectors for dimension ${dimension}`, `${dimension} vectors or none`, `${parts.length}: ${show(f.value)}`);
  }
  return parts.map((p) => {
    if (p.toLowerCase() === 'none') return NaN;
    const comps = p.startsWith('(') ? p.slice(1, -1).split(',').map((c) => c.trim()) : [];
    const bad = () => new GridError(name, f.label, 'bad vector', '"(x,y,z)" or none', show(p));
    if (comps.length === 0) throw bad();
    // A NaN component marks an unknown direction (spacing 1); anything else must be a number.
    const nums = comps.map((c) => {
      if (/^[-+]?nan$/i.test(c)) return NaN;
      const v = c === '' ? NaN : Number(c);
      if (!Number.isFinite(v)) throw bad();
      return v;
    });
    return Math.hypot(...nums);
  });
}

/**
 * Which axes become x, y, z: all of them for dimension <= 3. Beyond that, size-1 axes are
 * dropped: leading ones first (a one-component axis, as in "sizes: 1 64 64 64"), then from
 * the end.
 */
function keptAxes(sizes: number[], name: string): number[] {
  const axes = sizes.map((_s, i) => i);
  while (axes.length > 3 && sizes[axes[0]] === 1) axes.shift();
  for (let i = axes.length - 1; i >= 0 && axes.length > 3; i--) {
    if (sizes[axes[i]] === 1) axes.splice(i, 1);
  }
  if (axes.length > 3) {
    throw new GridError(name, 'dimension', 'at most 3 axes may have a size above 1', '3 or fewer axes', `sizes ${sizes.join(' ')}`);
  }
  return axes;
}

function pad3(v: number[]): [number, number, number] {
  return [v[0] ?? 1, v[1] ?? 1, v[2] ?? 1];
}

function buildMeta(h: Header, layout: Layout): Record<string, string> {
  const meta: Record<string, string> = {};
  for (const [k, v] of h.keyValues) meta[k] = v;
  meta.magic = h.magic;
  meta.encoding = layout.encoding;
  if (bytesPerValue(layout.valueType) > 1 && layout.encoding !== 'ascii') meta.endian = layout.endian;
  const keep: [string, string][] = [['content', 'content'], ['space', 'space'], ['spaceunits', 'space units'],
    ['units', 'units'], ['spaceorigin', 'space origin'], ['labels', 'labels'], ['kinds', 'kinds'],
    ['spacedirections', 'space directions'], ['spacings', 'spacings'], ['sizes', 'sizes']];
  for (const [id, key] of keep) {
    const f = h.fields.get(id);
    if (f) meta[key] = f.value;
  }
  return meta;
}

// ---- data --------------------------------------------------------------------------------

async function readData(bytes: Uint8Array, dataStart: number, layout: Layout, name: string): Promise<Float32Array> {
  const start = skipLines(bytes, dataStart, layout.lineSkip, name);
  const need = layout.count * bytesPerValue(layout.valueType);
  if (layout.encoding === 'ascii') return readAscii(bytes.subarray(Math.min(bytes.length, start + layout.byteSkip)), layout.count, name);
  let payload: Uint8Array;
  if (layout.encoding === 'gzip') {
    // Byte skip counts decompressed bytes here, so it is part of what must come out.
    payload = await inflate(bytes.subarray(start), layout.byteSkip, need, name);
  } else {
    const offset = layout.byteSkip === -1 ? bytes.length - need : start + layout.byteSkip;
    const found = layout.byteSkip === -1 ? bytes.length - start : bytes.length - offset;
    if (offset < start || found < need) throw truncated(name, need, Math.max(0, found));
    payload = bytes.subarray(offset, offset + need);
  }
  return decodeValues(payload, layout.valueType, layout.endian, layout.count);
}

function truncated(name: string, need: number, found: number): GridError {
  return new GridError(name, 'data', 'truncated', `${need} bytes`, `${found} bytes`);
}

function skipLines(bytes: Uint8Array, start: number, lines: number, name: string): number {
  let pos = start;
  for (let i = 0; i < lines; i++) {
    const nl = bytes.indexOf(0x0a, pos);
    if (nl < 0) throw new GridError(name, 'line skip', 'file ends before the data', `${lines} lines`, `${i} lines`);
    pos = nl + 1;
  }
  return pos;
}

/** Text data: numbers separated by white space (or commas). */
function readAscii(text: Uint8Array, count: number, name: string): Float32Array {
  // Each value takes at least one character and a separator: check before allocating.
  if (text.length < 2 * count - 1) {
    throw new GridError(name, 'data', 'truncated', `${count} values`, `${text.length} bytes, too few for them`);
  }
  const out = new Float32Array(count);
  let n = 0;
  let i = 0;
  while (i < text.length) {
    while (i < text.length && isSeparator(text[i])) i++;
    if (i >= text.length) break;
    const s = i;
    while (i < text.length && !isSeparator(text[i])) i++;
    if (n === count) throw new GridError(name, 'data', 'more values than the sizes hold', `${count} values`, 'more');
    if (i - s > 100) throw new GridError(name, 'data', `value ${n + 1} is too long`, 'a number', `${i - s} characters`);
    out[n] = parseAsciiValue(latin1(text.subarray(s, i)), n + 1, name);
    n++;
  }
  if (n < count) throw new GridError(name, 'data', 'truncated', `${count} values`, `${n} values`);
  return out;
}

function isSeparator(c: number): boolean {
  return c === 0x20 || c === 0x2c || (c >= 0x09 && c <= 0x0d);
}

function parseAsciiValue(tok: string, index: number, name: string): number {
  const t = tok.toLowerCase();
  if (t === 'nan') return NaN;
  if (t === 'inf' || t === '+inf') return Infinity;
  if (t === '-inf') return -Infinity;
  const v = Number(tok);
  if (Number.isNaN(v)) throw new GridError(name, 'data', `value ${index} is not a number`, 'a number', show(tok));
  return v;
}

/**
 * Inflates gzip (or zlib) data, drops the first `skip` bytes and returns the next `need`,
 * which must be all there is. Stops as soon as the output would exceed that (a zip bomb is
 * never inflated in full); a truncated or corrupt stream throws.
 */
async function inflate(src: Uint8Array, skip: number, need: number, name: string): Promise<Uint8Array> {
  const expected = skip + need;
  let out: Uint8Array;
  try {
    // Some writers emit a zlib stream (first byte 0x78) and call it gzip.
    out = await inflateCapped(src, src[0] === 0x78 ? 'deflate' : 'gzip', expected);
  } catch (e) {
    if (!(e instanceof InflateError)) throw e;
    if (e.reason === 'unavailable') throw new GridError(name, 'encoding', 'gzip needs DecompressionStream, which this environment lacks');
    if (e.reason === 'over') throw new GridError(name, 'data', 'gzip data inflates to more than the sizes hold', `${expected} bytes`, `over ${expected} bytes`);
    throw new GridError(name, 'data', `corrupt or truncated gzip data (${e.message})`,
      `${expected} bytes after inflating`, `${e.produced} bytes, then an error`);
  }
  if (out.length < expected) throw new GridError(name, 'data', 'truncated gzip data', `${expected} bytes after inflating`, `${out.length} bytes`);
  return skip ? out.subarray(skip) : out;
}

// ---- writer ------------------------------------------------------------------------------

export interface WriteNrrdOptions {
  /** A one-line description stored in the "content" field. */
  content?: string;
  /** key:=value lines (the readers put them in meta: variable and units name the quantity). */
  keyValues?: Record<string, string>;
}

/** Writes float32 values as an attached-header NRRD: little endian, raw encoding. */
export function writeNrrd(grid: { dims: readonly [number, number, number] | number[]; data: Float32Array; spacing?: readonly number[] },
  options: WriteNrrdOptions = {}): Uint8Array {
  const dims = [...grid.dims];
  const count = checkDims('writeNrrd', 'dims', dims);
  if (grid.data.length !== count) {
    throw new GridError('writeNrrd', 'data', 'length does not match dims', `${count} values`, `${grid.data.length} values`);
  }
  const lines = ['NRRD0004'];
  // The content field is one line of text; newlines would end the header early.
  if (options.content !== undefined) lines.push(`content: ${options.content.replace(/[\r\n]+/g, ' ')}`);
  lines.push('type: float', 'dimension: 3', `sizes: ${dims.join(' ')}`);
  if (grid.spacing) {
    if (grid.spacing.length !== 3 || !grid.spacing.every((s) => Number.isFinite(s))) {
      throw new GridError('writeNrrd', 'spacing', 'bad spacing', '3 finite numbers', grid.spacing.join(','));
    }
    lines.push(`spacings: ${grid.spacing.map((s) => String(s)).join(' ')}`);
  }
  lines.push('endian: little', 'encoding: raw');
  for (const [k, v] of Object.entries(options.keyValues ?? {})) {
    if (!/^[A-Za-z0-9_.-]+$/.test(k)) throw new GridError('writeNrrd', 'keyValues', 'bad key', 'letters, digits, _ . -', k);
    lines.push(`${k}:=${v.replace(/[\r\n]+/g, ' ')}`);
  }
  lines.push('', '');
  const head = new TextEncoder().encode(lines.join('\n'));
  const out = new Uint8Array(head.length + count * 4);
  out.set(head);
  out.set(encodeValues(grid.data, 'little'), head.length);
  return out;
}
