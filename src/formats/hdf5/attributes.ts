// Attributes (format spec IV.A.2.m): attribute messages in the object header ("compact") and,
// for objects with many attributes, attribute messages kept in a fractal heap and indexed by a
// v2 B-tree of name records ("dense", type 8). Values are decoded on demand: numbers, fixed and
// variable-length strings, and the variable-length object references of DIMENSION_LIST.
import { readBTreeV2Header, walkBTreeV2 } from './btree.js';
import { type Dataspace, elementCount, parseDataspace } from './dataspace.js';
import { type Datatype, parseDatatype } from './datatype.js';
import { type GlobalHeapCollection, fractalHeapObject, globalHeapObject, readFractalHeap } from './heap.js';
import { FLAG_SHARED, MSG, type ObjectHeader, cursorOf, parseAttributeInfo } from './object-header.js';
import { type Context, Cursor, UNDEF, decodeText, fail, hex } from './reader.js';

export interface Attribute {
  name: string;
  type: Datatype;
  space: Dataspace;
  /** Absolute position and size of the raw value bytes. */
  at: number;
  size: number;
}

/** Attribute values decoded per attribute at most (scale_factor, _FillValue, ... need one). */
const MAX_VALUES = 64;

/** Parses an attribute message body at absolute [at, at + size). */
export function parseAttribute(ctx: Context, at: number, size: number, what: string): Attribute {
  const c = Cursor.over(ctx, at, size, what);
  const version = c.u8('version');
  if (version < 1 || version > 3) fail(ctx, `${what} version`, 'unsupported attribute message version', '1, 2 or 3', String(version));
  const flags = c.u8('flags');
  if (flags & 0x03) fail(ctx, `${what} flags`, 'shared attribute datatypes or dataspaces are not supported', 'no shared parts', hex(flags));
  const nameSize = c.u16('name size');
  const typeSize = c.u16('datatype size');
  const spaceSize = c.u16('dataspace size');
  if (version === 3) c.u8('name character set');
  const pad = (n: number) => (version === 1 ? Math.ceil(n / 8) * 8 : n);
  const nameBytes = c.bytes(pad(nameSize), 'name');
  const z = nameBytes.indexOf(0);
  const name = decodeText(nameBytes.subarray(0, z >= 0 ? Math.min(z, nameSize) : nameSize));
  const typeAt = c.pos;
  c.need(pad(typeSize), 'datatype');
  const type = parseDatatype(Cursor.over(ctx, typeAt, typeSize, `${what} ${JSON.stringify(name)}`));
  c.pos = typeAt + pad(typeSize);
  const spaceAt = c.pos;
  c.need(pad(spaceSize), 'dataspace');
  const space = parseDataspace(Cursor.over(ctx, spaceAt, spaceSize, `${what} ${JSON.stringify(name)}`));
  c.pos = spaceAt + pad(spaceSize);
  const bytes = elementCount(space) * type.size;
  if (!Number.isSafeInteger(bytes) || bytes > c.left) {
    fail(ctx, `${what} ${JSON.stringify(name)} data`, 'attribute data larger than its message', `at most ${c.left} bytes`, `${bytes} bytes`);
  }
  return { name, type, space, at: c.pos, size: bytes };
}

/** Every attribute of an object: its attribute messages, then its dense storage, if any. */
export function readAttributes(ctx: Context, header: ObjectHeader): Attribute[] {
  const out: Attribute[] = [];
  const what = `attribute of the object at ${hex(header.address)}`;
  for (const m of header.messages) {
    if (m.type === MSG.ATTRIBUTE && !(m.flags & FLAG_SHARED)) out.push(parseAttribute(ctx, m.at, m.size, what));
  }
  const info = header.messages.find((m) => m.type === MSG.ATTRIBUTE_INFO);
  if (info) {
    const ai = parseAttributeInfo(cursorOf(ctx, info, `attribute info of the object at ${hex(header.address)}`));
    if (ai.heap !== UNDEF && ai.nameIndex !== UNDEF) {
      const heap = readFractalHeap(ctx, ai.heap);
      const tree = readBTreeV2Header(ctx, ai.nameIndex);
      if (tree.type !== 8) fail(ctx, `attribute name index at ${hex(ai.nameIndex)} type`, 'not an attribute name index', '8', String(tree.type));
      if (tree.recordSize < heap.idLength) fail(ctx, `attribute name index at ${hex(ai.nameIndex)} record size`, 'records shorter than a heap ID', `>= ${heap.idLength}`, String(tree.recordSize));
      walkBTreeV2(ctx, tree, (at) => {
        // Record: heap ID, message flags (1), creation order (4), name hash (4).
        const flags = ctx.bytes[at + heap.idLength];
        if (flags & FLAG_SHARED) return; // in the shared message heap: not supported, skipped
        const obj = fractalHeapObject(ctx, heap, ctx.bytes.subarray(at, at + heap.idLength));
        out.push(parseAttribute(ctx, obj.byteOffset - ctx.bytes.byteOffset, obj.length, `dense ${what}`));
      });
    }
  }
  return out;
}

// ---- values ---------------------------------------------------------------------------------

/** The first values of a numeric attribute, or undefined for other types. */
export function attributeNumbers(ctx: Context, a: Attribute): number[] | undefined {
  const t = a.type;
  if (t.cls !== 'int' && t.cls !== 'float') return undefined;
  const n = Math.min(elementCount(a.space), MAX_VALUES);
  const out: number[] = [];
  for (let i = 0; i < n; i++) out.push(readNumber(ctx.view, a.at + i * t.size, t));
  return out;
}

/** A numeric value of type t at absolute position `at` (the caller has checked the bounds). */
export function readNumber(view: DataView, at: number, t: Datatype): number {
  if (t.cls === 'float') return t.size === 4 ? view.getFloat32(at, !t.big) : view.getFloat64(at, !t.big);
  if (t.cls !== 'int') return NaN;
  const le = !t.big;
  switch (t.size) {
    case 1: return t.signed ? view.getInt8(at) : view.getUint8(at);
    case 2: return t.signed ? view.getInt16(at, le) : view.getUint16(at, le);
    case 4: return t.signed ? view.getInt32(at, le) : view.getUint32(at, le);
    default: {
      const hi = le ? at + 4 : at;
      const lo = le ? at : at + 4;
      return (t.signed ? view.getInt32(hi, le) : view.getUint32(hi, le)) * 2 ** 32 + view.getUint32(lo, le);
    }
  }
}

/** A stored string up to its first NUL (null-terminated and null-padded strings). */
function trimString(b: Uint8Array): string {
  const z = b.indexOf(0);
  return decodeText(z >= 0 ? b.subarray(0, z) : b);
}

/** Text of a string attribute (fixed-length, or variable-length from the global heap). */
export function attributeText(ctx: Context, a: Attribute, heaps: Map<number, GlobalHeapCollection>): string | undefined {
  const n = elementCount(a.space);
  if (n === 0) return '';
  if (a.type.cls === 'string') {
    // A NetCDF text attribute is one string of its length; arrays of strings are joined.
    const parts: string[] = [];
    for (let i = 0; i < Math.min(n, MAX_VALUES); i++) {
      parts.push(trimString(ctx.bytes.subarray(a.at + i * a.type.size, a.at + (i + 1) * a.type.size)));
    }
    return parts.join(',');
  }
  if (a.type.cls === 'vlen-string') {
    const parts: string[] = [];
    for (let i = 0; i < Math.min(n, MAX_VALUES); i++) parts.push(trimString(vlenBytes(ctx, a, i, heaps)));
    return parts.join(',');
  }
  return undefined;
}

/** The bytes of variable-length element `i`: length (4), global heap collection address, object index (4). */
function vlenBytes(ctx: Context, a: Attribute, i: number, heaps: Map<number, GlobalHeapCollection>): Uint8Array {
  const c = Cursor.over(ctx, a.at + i * a.type.size, a.type.size, `attribute ${JSON.stringify(a.name)}`);
  const length = c.u32('sequence length');
  const collection = c.offset('global heap address');
  const index = c.u32('global heap index');
  if (length === 0 || collection === UNDEF || index === 0) return new Uint8Array(0);
  const obj = globalHeapObject(ctx, collection, index, heaps);
  return obj.subarray(0, Math.min(length, obj.length));
}

/**
 * Object references of a variable-length-of-references attribute (DIMENSION_LIST: one
 * sequence per dimension), as object header addresses; null for other types.
 */
export function attributeReferenceLists(ctx: Context, a: Attribute, heaps: Map<number, GlobalHeapCollection>): number[][] | null {
  if (a.type.cls !== 'vlen' || a.type.base.cls !== 'reference' || a.type.base.kind !== 0) return null;
  const refSize = a.type.base.size;
  if (refSize !== ctx.offsetSize) return null;
  const out: number[][] = [];
  const n = Math.min(elementCount(a.space), MAX_VALUES);
  for (let i = 0; i < n; i++) {
    const c = Cursor.over(ctx, a.at + i * a.type.size, a.type.size, `attribute ${JSON.stringify(a.name)}`);
    const length = c.u32('sequence length');
    const collection = c.offset('global heap address');
    const index = c.u32('global heap index');
    if (length === 0 || collection === UNDEF) {
      out.push([]);
      continue;
    }
    const obj = globalHeapObject(ctx, collection, index, heaps);
    if (length * refSize > obj.length) {
      fail(ctx, `attribute ${JSON.stringify(a.name)}`, 'reference list longer than its heap object', `at most ${Math.floor(obj.length / refSize)}`, String(length));
    }
    const r = new Cursor(ctx, obj.byteOffset - ctx.bytes.byteOffset, obj.byteOffset - ctx.bytes.byteOffset + obj.length, 'global heap object');
    const refs: number[] = [];
    for (let k = 0; k < Math.min(length, MAX_VALUES); k++) refs.push(r.offset('object reference'));
    out.push(refs);
  }
  return out;
}
