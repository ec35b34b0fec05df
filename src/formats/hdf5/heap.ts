// Heaps (format spec III.D, III.E, III.G): the local heap holding link names of symbol-table
// groups, the global heap holding variable-length attribute data (string units, the
// DIMENSION_LIST references), and the fractal heap holding links and attributes of new-style
// groups and objects with many attributes ("dense" storage).
import { lookup3, verifyChecksum } from './checksum.js';
import { type Context, Cursor, UNDEF, absolute, fail, hex, isPowerOfTwo, limitEncSize, log2Floor, tick } from './reader.js';

// ---- local heap ------------------------------------------------------------------------------

export interface LocalHeap { at: number; size: number; }

export function readLocalHeap(ctx: Context, address: number): LocalHeap {
  const c = Cursor.at(ctx, address, 8 + 2 * ctx.lengthSize + ctx.offsetSize, `local heap at ${hex(address)}`);
  c.signature('HEAP');
  const version = c.u8('version');
  if (version !== 0) fail(ctx, `${c.what} version`, 'unsupported local heap version', '0', String(version));
  c.skip(3, 'reserved');
  const size = c.length('data segment size');
  c.length('free list offset');
  const data = c.offset('data segment address');
  return { at: absolute(ctx, data, size, `${c.what} data segment`), size };
}

/** The NUL-terminated name at `offset` in a local heap's data segment. */
export function localHeapName(ctx: Context, heap: LocalHeap, offset: number): string {
  if (offset >= heap.size) fail(ctx, 'local heap name offset', 'offset past the heap', `< ${heap.size}`, String(offset));
  return new Cursor(ctx, heap.at + offset, heap.at + heap.size, 'local heap').cstring(heap.size, 'name');
}

// ---- global heap -----------------------------------------------------------------------------

/** Objects of one global heap collection by index: absolute position and size. */
export type GlobalHeapCollection = Map<number, { at: number; size: number }>;

export function readGlobalHeap(ctx: Context, address: number, cache: Map<number, GlobalHeapCollection>): GlobalHeapCollection {
  const cached = cache.get(address);
  if (cached) return cached;
  tick(ctx, 'global heap');
  const what = `global heap collection at ${hex(address)}`;
  const head = Cursor.at(ctx, address, 8 + ctx.lengthSize, what);
  head.signature('GCOL');
  const version = head.u8('version');
  if (version !== 1) fail(ctx, `${what} version`, 'unsupported global heap version', '1', String(version));
  head.skip(3, 'reserved');
  const size = head.length('collection size');
  const start = absolute(ctx, address, size, what);
  const c = new Cursor(ctx, head.pos, start + size, what);
  const objects: GlobalHeapCollection = new Map();
  // Each object: index (2), reference count (2), reserved (4), size (L), data padded to 8 bytes.
  while (c.left >= 8 + ctx.lengthSize) {
    tick(ctx, what);
    const index = c.u16('object index');
    c.skip(6, 'reference count');
    const osize = c.length('object size');
    if (index === 0) break; // free space: the rest of the collection
    c.need(osize, `object ${index}`);
    objects.set(index, { at: c.pos, size: osize });
    c.skip(Math.min(c.left, Math.ceil(osize / 8) * 8), `object ${index}`);
  }
  cache.set(address, objects);
  return objects;
}

export function globalHeapObject(ctx: Context, address: number, index: number, cache: Map<number, GlobalHeapCollection>): Uint8Array {
  const obj = readGlobalHeap(ctx, address, cache).get(index);
  if (!obj) fail(ctx, 'global heap object', 'no such object in the collection', `an object of the collection at ${hex(address)}`, `index ${index}`);
  return ctx.bytes.subarray(obj.at, obj.at + obj.size);
}

// ---- fractal heap ----------------------------------------------------------------------------

export interface FractalHeap {
  address: number;
  idLength: number;
  maxManaged: number;
  width: number;
  startBlock: number;
  maxDirectBlock: number;
  maxHeapBits: number;
  root: number;
  rootRows: number;
  checksumDirect: boolean;
  /** Bytes of a block offset in block headers and of an object offset in heap IDs. */
  offsetBytes: number;
  lengthBytes: number;
  maxDirectRows: number;
  firstRowBits: number;
  managedSize: number;
}

export function readFractalHeap(ctx: Context, address: number): FractalHeap {
  tick(ctx, 'fractal heap');
  const what = `fractal heap at ${hex(address)}`;
  const c = Cursor.at(ctx, address, 22 + 12 * ctx.lengthSize + 3 * ctx.offsetSize, what);
  const start = c.pos;
  c.signature('FRHP');
  const version = c.u8('version');
  if (version !== 0) fail(ctx, `${what} version`, 'unsupported fractal heap version', '0', String(version));
  const idLength = c.u16('heap ID length');
  const filterLength = c.u16('I/O filters encoded length');
  const flags = c.u8('flags');
  const maxManaged = c.u32('maximum size of managed objects');
  c.length('next huge object ID');
  c.offset('huge objects v2 B-tree address');
  c.length('free space in managed blocks');
  c.offset('free space manager address');
  const managedSize = c.length('managed space');
  c.length('allocated managed space');
  c.length('direct block allocation iterator');
  c.length('number of managed objects');
  c.length('size of huge objects');
  c.length('number of huge objects');
  c.length('size of tiny objects');
  c.length('number of tiny objects');
  const width = c.u16('table width');
  const startBlock = c.length('starting block size');
  const maxDirectBlock = c.length('maximum direct block size');
  const maxHeapBits = c.u16('maximum heap size');
  c.u16('starting rows in root indirect block');
  const root = c.offset('root block address');
  const rootRows = c.u16('rows in root indirect block');
  if (filterLength > 0) {
    fail(ctx, `${what} I/O filters`, 'filtered fractal heaps are not supported', 'no I/O filters', `${filterLength} bytes of filter information`);
  }
  verifyChecksum(ctx, start, c.pos, what);
  if (!isPowerOfTwo(width) || !isPowerOfTwo(startBlock) || !isPowerOfTwo(maxDirectBlock) || maxDirectBlock < startBlock
    || maxHeapBits < 1 || maxHeapBits > 64 || idLength < 2) {
    fail(ctx, `${what} doubling table`, 'invalid doubling table parameters', 'powers of two, max direct >= start block',
      `width ${width}, start ${startBlock}, max direct ${maxDirectBlock}, heap bits ${maxHeapBits}, ID length ${idLength}`);
  }
  const offsetBytes = Math.ceil(maxHeapBits / 8);
  const lengthBytes = Math.min(Math.ceil(log2Floor(maxDirectBlock) / 8), limitEncSize(maxManaged));
  return {
    address, idLength, maxManaged, width, startBlock, maxDirectBlock, maxHeapBits, root, rootRows,
    checksumDirect: (flags & 0x02) !== 0, offsetBytes, lengthBytes,
    maxDirectRows: log2Floor(maxDirectBlock) - log2Floor(startBlock) + 2,
    firstRowBits: log2Floor(startBlock) + log2Floor(width), managedSize,
  };
}

function rowBlockSize(h: FractalHeap, row: number): number {
  return row === 0 ? h.startBlock : h.startBlock * 2 ** (row - 1);
}

/** The heap object a heap ID names: managed objects (in direct blocks) and tiny ones (in the ID). */
export function fractalHeapObject(ctx: Context, h: FractalHeap, id: Uint8Array): Uint8Array {
  const what = `fractal heap at ${hex(h.address)}`;
  if (id.length < 1) fail(ctx, `${what} heap ID`, 'empty heap ID', `${h.idLength} bytes`, '0 bytes');
  const flags = id[0];
  if (flags >> 6 !== 0) fail(ctx, `${what} heap ID version`, 'unsupported heap ID version', '0', String(flags >> 6));
  const type = (flags >> 4) & 0x03;
  if (type === 2) { // tiny: the object is inside the ID
    const extended = h.idLength > 18;
    const len = extended ? (((flags & 0x0f) << 8) | (id[1] ?? 0)) + 1 : (flags & 0x0f) + 1;
    const from = extended ? 2 : 1;
    if (from + len > id.length) fail(ctx, `${what} tiny object`, 'tiny object longer than its ID', `<= ${id.length - from} bytes`, `${len} bytes`);
    return id.subarray(from, from + len);
  }
  if (type === 1) fail(ctx, `${what} heap ID`, 'huge fractal heap objects are not supported', 'a managed or tiny object', 'a huge object');
  if (type !== 0) fail(ctx, `${what} heap ID type`, 'unknown heap ID type', '0 (managed), 1 (huge) or 2 (tiny)', String(type));
  if (1 + h.offsetBytes + h.lengthBytes > id.length) {
    fail(ctx, `${what} heap ID`, 'heap ID too short', `${1 + h.offsetBytes + h.lengthBytes} bytes`, `${id.length} bytes`);
  }
  let offset = 0;
  for (let i = h.offsetBytes; i >= 1; i--) offset = offset * 256 + id[i];
  let length = 0;
  for (let i = h.offsetBytes + h.lengthBytes; i > h.offsetBytes; i--) length = length * 256 + id[i];
  if (length === 0 || length > h.maxDirectBlock || length > h.maxManaged || !Number.isSafeInteger(offset)) {
    fail(ctx, `${what} heap ID`, 'bad managed object length', `1..${Math.min(h.maxDirectBlock, h.maxManaged)}`, String(length));
  }
  const block = locateDirectBlock(ctx, h, offset, what);
  if (offset + length > block.offset + block.size) {
    fail(ctx, `${what} object`, 'object runs past its direct block', `<= ${block.offset + block.size}`, String(offset + length));
  }
  const at = block.at + (offset - block.offset);
  if (at + length > ctx.bytes.length) fail(ctx, `${what} object`, 'object past the end of the file', `<= ${ctx.bytes.length}`, String(at + length));
  return ctx.bytes.subarray(at, at + length);
}

interface DirectBlock { at: number; offset: number; size: number; }

/** Finds the direct block holding heap offset `offset`, walking indirect blocks from the root. */
function locateDirectBlock(ctx: Context, h: FractalHeap, offset: number, what: string): DirectBlock {
  if (h.root === UNDEF) fail(ctx, `${what} root block`, 'the heap is empty', 'a root block', 'none');
  if (h.rootRows === 0) {
    // The root is a single direct block of the starting size.
    if (offset >= h.startBlock) fail(ctx, `${what} object offset`, 'offset past the root direct block', `< ${h.startBlock}`, String(offset));
    return checkDirectBlock(ctx, h, h.root, 0, h.startBlock, what);
  }
  let blockAddress = h.root;
  let blockOffset = 0;
  let rows = h.rootRows;
  for (let depth = 0; ; depth++) {
    if (depth > 64) fail(ctx, `${what} indirect blocks`, 'indirect blocks nested too deeply', 'at most 64 levels', 'more');
    tick(ctx, what);
    const rel = offset - blockOffset;
    // Row and column of the offset in this indirect block (H5HF__dtable_lookup).
    let row: number;
    let col: number;
    if (rel < h.startBlock * h.width) {
      row = 0;
      col = Math.floor(rel / h.startBlock);
    } else {
      const high = log2Floor(rel);
      row = high - h.firstRowBits + 1;
      col = Math.floor((rel - 2 ** high) / rowBlockSize(h, row));
    }
    if (row >= rows || col >= h.width) {
      fail(ctx, `${what} object offset`, 'offset outside the indirect block', `< ${rows} rows`, `row ${row}, column ${col}`);
    }
    const entry = row * h.width + col;
    const directRows = Math.min(rows, h.maxDirectRows);
    const entries = rows * h.width;
    const ib = readIndirectBlock(ctx, h, blockAddress, directRows, entries, what);
    const child = ib.children[entry];
    if (child === UNDEF) fail(ctx, `${what} block`, 'object in an unallocated block', 'an allocated block', `row ${row}, column ${col}`);
    // Offset of the child block: the sum of the sizes before it in this block.
    let childOffset = blockOffset;
    for (let r = 0; r < row; r++) childOffset += rowBlockSize(h, r) * h.width;
    childOffset += col * rowBlockSize(h, row);
    if (row < h.maxDirectRows) return checkDirectBlock(ctx, h, child, childOffset, rowBlockSize(h, row), what);
    // An indirect child: its rows follow from its size.
    rows = log2Floor(rowBlockSize(h, row)) - h.firstRowBits + 1;
    blockAddress = child;
    blockOffset = childOffset;
  }
}

function readIndirectBlock(ctx: Context, h: FractalHeap, address: number, directRows: number, entries: number, what: string): { children: number[] } {
  const size = 5 + ctx.offsetSize + h.offsetBytes + entries * ctx.offsetSize + 4;
  const c = Cursor.at(ctx, address, size, `${what} indirect block`);
  const start = c.pos;
  c.signature('FHIB');
  const version = c.u8('version');
  if (version !== 0) fail(ctx, `${c.what} version`, 'unsupported indirect block version', '0', String(version));
  const owner = c.offset('heap header address');
  if (owner !== h.address) fail(ctx, `${c.what} heap header address`, 'block belongs to another heap', hex(h.address), hex(owner));
  c.uint(h.offsetBytes, 'block offset');
  const children: number[] = [];
  for (let e = 0; e < entries; e++) children.push(c.offset(e < directRows * h.width ? 'direct block address' : 'indirect block address'));
  verifyChecksum(ctx, start, c.pos, c.what);
  return { children };
}

function checkDirectBlock(ctx: Context, h: FractalHeap, address: number, offset: number, size: number, what: string): DirectBlock {
  const c = Cursor.at(ctx, address, size, `${what} direct block`);
  const at = c.pos;
  c.signature('FHDB');
  const version = c.u8('version');
  if (version !== 0) fail(ctx, `${c.what} version`, 'unsupported direct block version', '0', String(version));
  const owner = c.offset('heap header address');
  if (owner !== h.address) fail(ctx, `${c.what} heap header address`, 'block belongs to another heap', hex(h.address), hex(owner));
  const stored = c.uint(h.offsetBytes, 'block offset');
  if (stored !== offset) fail(ctx, `${c.what} block offset`, 'direct block at the wrong heap offset', String(offset), String(stored));
  if (h.checksumDirect && ctx.verified.get(at) !== at + size) {
    // The checksum covers the whole block with the checksum field itself taken as zero.
    const sumAt = c.pos;
    const copy = ctx.bytes.slice(at, at + size);
    copy.fill(0, sumAt - at, sumAt - at + 4);
    const stored32 = ctx.view.getUint32(sumAt, true);
    const computed = lookup3Of(copy);
    if (stored32 !== computed) fail(ctx, `${c.what} checksum`, 'checksum mismatch (corrupt file)', hex(computed), hex(stored32));
    ctx.verified.set(at, at + size);
  }
  return { at, offset, size };
}

function lookup3Of(b: Uint8Array): number {
  return lookup3(b, 0, b.length);
}
