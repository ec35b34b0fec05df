// Where a dataset's chunks are (format spec IV.A.2.i and VII): the version-1 B-tree of layout
// message 3, and for layout message 4 the single-chunk, implicit, fixed-array, extensible-array
// and version-2 B-tree indexes. Each index is turned into a lookup from a chunk's grid
// coordinates to its address, stored size and filter mask; a chunk the index does not hold
// (never written) is null and reads as the fill value.
import { walkBTreeV1, readBTreeV2Header, walkBTreeV2 } from './btree.js';
import { verifyChecksum } from './checksum.js';
import type { ChunkIndexSpec } from './object-header.js';
import { type Context, Cursor, UNDEF, fail, hex, log2Floor, tick } from './reader.js';

export interface ChunkRef {
  address: number;
  /** Stored (possibly filtered) size in bytes. */
  size: number;
  filterMask: number;
}

export interface ChunkGeometry {
  dims: number[];
  /** Maximum sizes, -1 for unlimited. */
  maxDims: number[];
  chunk: number[];
  /** Bytes of one unfiltered chunk. */
  chunkBytes: number;
  filtered: boolean;
}

export type ChunkLookup = (scaled: number[]) => ChunkRef | null;

/** Builds the lookup for a dataset's chunk index. */
export function chunkLookup(ctx: Context, spec: ChunkIndexSpec, g: ChunkGeometry): ChunkLookup {
  const rank = g.dims.length;
  if (spec.address === UNDEF) return () => null; // no chunk written yet
  switch (spec.type) {
    case 'btree-v1': {
      const map = new Map<string, ChunkRef>();
      walkBTreeV1(ctx, spec.address, 1, rank, (child, key) => {
        if (!key) return;
        const scaled = key.offsets.map((o, d) => o / g.chunk[d]);
        if (scaled.some((s) => !Number.isInteger(s))) {
          fail(ctx, 'chunk B-tree key', 'chunk offset is not a multiple of the chunk size', `multiples of ${g.chunk.join('x')}`, key.offsets.join(','));
        }
        map.set(scaled.join(','), { address: child, size: key.size, filterMask: key.filterMask });
      });
      return (scaled) => map.get(scaled.join(',')) ?? null;
    }
    case 'single': {
      const ref: ChunkRef = {
        address: spec.address,
        size: spec.filteredSize >= 0 ? spec.filteredSize : g.chunkBytes,
        filterMask: spec.filterMask,
      };
      return (scaled) => (scaled.every((s) => s === 0) ? ref : null);
    }
    case 'implicit': {
      const down = downChunks(g, maxChunks(g));
      return (scaled) => ({ address: spec.address + linear(scaled, down) * g.chunkBytes, size: g.chunkBytes, filterMask: 0 });
    }
    case 'fixed-array': {
      const fa = openFixedArray(ctx, spec.address, g);
      const down = downChunks(g, maxChunks(g));
      return (scaled) => fa(linear(scaled, down));
    }
    case 'extensible-array': {
      const ea = openExtensibleArray(ctx, spec.address, g);
      // The unlimited dimension is moved first ("swizzled") before the linear index is taken.
      const unlimited = g.maxDims.findIndex((m) => m === -1);
      if (unlimited < 0) fail(ctx, 'extensible array index', 'extensible array index without an unlimited dimension', 'one unlimited dimension', 'none');
      const swz = <T>(a: T[]): T[] => [a[unlimited], ...a.slice(0, unlimited), ...a.slice(unlimited + 1)];
      const max = maxChunks(g);
      const down = downChunks(g, swz(max));
      return (scaled) => ea(linear(swz(scaled), down));
    }
    case 'btree-v2': {
      const map = new Map<string, ChunkRef>();
      const tree = readBTreeV2Header(ctx, spec.address);
      const filteredType = g.filtered ? 11 : 10;
      if (tree.type !== filteredType) {
        fail(ctx, `v2 B-tree at ${hex(spec.address)} type`, 'wrong chunk B-tree type for the dataset', String(filteredType), String(tree.type));
      }
      const sizeBytes = tree.recordSize - ctx.offsetSize - 4 - 8 * rank;
      if (g.filtered ? sizeBytes < 1 || sizeBytes > 8 : tree.recordSize !== ctx.offsetSize + 8 * rank) {
        fail(ctx, `v2 B-tree at ${hex(spec.address)} record size`, 'record size does not match the dataset rank', 'address, sizes and offsets', String(tree.recordSize));
      }
      walkBTreeV2(ctx, tree, (at) => {
        const c = Cursor.over(ctx, at, tree.recordSize, 'chunk record');
        const address = c.offset('chunk address');
        const size = g.filtered ? c.uint(sizeBytes, 'chunk size') : g.chunkBytes;
        const filterMask = g.filtered ? c.u32('filter mask') : 0;
        const scaled: number[] = [];
        for (let d = 0; d < rank; d++) scaled.push(c.u64('scaled offset'));
        map.set(scaled.join(','), { address, size, filterMask });
      });
      return (scaled) => map.get(scaled.join(',')) ?? null;
    }
  }
}

/** Chunks along each dimension at the maximum size (unlimited: at the current size). */
function maxChunks(g: ChunkGeometry): number[] {
  return g.dims.map((n, d) => Math.ceil((g.maxDims[d] === -1 ? n : g.maxDims[d]) / g.chunk[d]));
}

/** "Down" products: the linear-index stride of each dimension over `counts` chunks. */
function downChunks(g: ChunkGeometry, counts: number[]): number[] {
  const down = new Array<number>(g.dims.length).fill(1);
  for (let d = g.dims.length - 2; d >= 0; d--) down[d] = down[d + 1] * counts[d + 1];
  return down;
}

function linear(scaled: number[], down: number[]): number {
  let i = 0;
  for (let d = 0; d < scaled.length; d++) i += scaled[d] * down[d];
  return i;
}

/** Decodes one index element: an address, and for filtered chunks a size and filter mask. */
function element(c: Cursor, g: ChunkGeometry, elementSize: number): ChunkRef | null {
  const address = c.offset('chunk address');
  if (!g.filtered) return address === UNDEF ? null : { address, size: g.chunkBytes, filterMask: 0 };
  const size = c.uint(elementSize - c.ctx.offsetSize - 4, 'chunk size');
  const filterMask = c.u32('filter mask');
  return address === UNDEF ? null : { address, size, filterMask };
}

function checkElementSize(ctx: Context, what: string, size: number, g: ChunkGeometry, clientId: number): void {
  const sizeBytes = size - ctx.offsetSize - 4;
  const ok = g.filtered ? clientId === 1 && sizeBytes >= 1 && sizeBytes <= 8 : clientId === 0 && size === ctx.offsetSize;
  if (!ok) {
    fail(ctx, `${what} element size`, 'element size does not match the dataset', g.filtered ? 'address + size + filter mask (client 1)'
      : `${ctx.offsetSize} (an address, client 0)`, `${size} (client ${clientId})`);
  }
}

// ---- fixed array ---------------------------------------------------------------------------

function openFixedArray(ctx: Context, address: number, g: ChunkGeometry): (index: number) => ChunkRef | null {
  const what = `fixed array at ${hex(address)}`;
  const h = Cursor.at(ctx, address, 12 + ctx.lengthSize + ctx.offsetSize, what);
  const start = h.pos;
  h.signature('FAHD');
  const version = h.u8('version');
  if (version !== 0) fail(ctx, `${what} version`, 'unsupported fixed array version', '0', String(version));
  const clientId = h.u8('client ID');
  const elementSize = h.u8('element size');
  const pageBits = h.u8('page bits');
  const count = h.length('number of elements');
  const dblock = h.offset('data block address');
  verifyChecksum(ctx, start, h.pos, what);
  checkElementSize(ctx, what, elementSize, g, clientId);
  if (pageBits > 32) fail(ctx, `${what} page bits`, 'out of range', '<= 32', String(pageBits));
  if (dblock === UNDEF) return () => null;
  const pageElements = 2 ** pageBits;
  const pages = count > pageElements ? Math.ceil(count / pageElements) : 0;
  const bitmapBytes = Math.ceil(pages / 8);
  const dwhat = `fixed array data block at ${hex(dblock)}`;
  const prefix = 6 + ctx.offsetSize + bitmapBytes;
  // Unpaged: the elements follow the prefix, then a checksum over all of it.
  // Paged: the prefix has its own checksum, then each page holds elements and a checksum.
  const total = pages === 0 ? prefix + count * elementSize + 4 : prefix + 4 + count * elementSize + pages * 4;
  const d = Cursor.at(ctx, dblock, total, dwhat);
  const dstart = d.pos;
  d.signature('FADB');
  const dversion = d.u8('version');
  if (dversion !== 0) fail(ctx, `${dwhat} version`, 'unsupported data block version', '0', String(dversion));
  if (d.u8('client ID') !== clientId) fail(ctx, `${dwhat} client ID`, 'client ID differs from the header', String(clientId), 'another');
  const owner = d.offset('header address');
  if (owner !== address) fail(ctx, `${dwhat} header address`, 'data block of another array', hex(address), hex(owner));
  const bitmap = d.bytes(bitmapBytes, 'page bitmap');
  const elementsAt = d.pos;
  if (pages === 0) verifyChecksum(ctx, dstart, elementsAt + count * elementSize, dwhat);
  else verifyChecksum(ctx, dstart, elementsAt, dwhat);
  const checkedPages = new Set<number>();
  return (index) => {
    if (index >= count) fail(ctx, `${what} number of elements`, 'chunk index past the fixed array', `< ${count}`, String(index));
    let at = elementsAt + index * elementSize;
    if (pages > 0) {
      const page = Math.floor(index / pageElements);
      if (!(bitmap[page >> 3] & (0x80 >> (page & 7)))) return null; // page never initialised
      const pageAt = elementsAt + 4 + page * (pageElements * elementSize + 4);
      const inPage = Math.min(pageElements, count - page * pageElements);
      if (!checkedPages.has(page)) {
        verifyChecksum(ctx, pageAt, pageAt + inPage * elementSize, `${dwhat} page ${page}`);
        checkedPages.add(page);
      }
      at = pageAt + (index - page * pageElements) * elementSize;
    }
    return element(Cursor.over(ctx, at, elementSize, dwhat), g, elementSize);
  };
}

// ---- extensible array ----------------------------------------------------------------------

interface SuperBlockInfo { dataBlocks: number; blockElements: number; startIndex: number; startBlock: number; }

function openExtensibleArray(ctx: Context, address: number, g: ChunkGeometry): (index: number) => ChunkRef | null {
  const what = `extensible array at ${hex(address)}`;
  const h = Cursor.at(ctx, address, 16 + 6 * ctx.lengthSize + ctx.offsetSize, what);
  const start = h.pos;
  h.signature('EAHD');
  const version = h.u8('version');
  if (version !== 0) fail(ctx, `${what} version`, 'unsupported extensible array version', '0', String(version));
  const clientId = h.u8('client ID');
  const elementSize = h.u8('element size');
  const maxBits = h.u8('maximum number of elements bits');
  const indexElements = h.u8('index block elements');
  const minBlockElements = h.u8('data block minimum elements');
  const minPointers = h.u8('secondary block minimum data block pointers');
  const pageBits = h.u8('data block page bits');
  for (let i = 0; i < 5; i++) h.length('statistics');
  const maxIndexSet = h.length('maximum index set');
  const iblock = h.offset('index block address');
  verifyChecksum(ctx, start, h.pos, what);
  checkElementSize(ctx, what, elementSize, g, clientId);
  const pow2 = (n: number) => n > 0 && (n & (n - 1)) === 0;
  if (maxBits < 1 || maxBits > 64 || !pow2(minBlockElements) || !pow2(minPointers) || minPointers < 2
    || log2Floor(minBlockElements) > maxBits || pageBits > 32) {
    fail(ctx, `${what} parameters`, 'invalid extensible array parameters', 'powers of two within the element bits',
      `bits ${maxBits}, data block ${minBlockElements}, pointers ${minPointers}, page bits ${pageBits}`);
  }
  if (iblock === UNDEF) return () => null;
  // Super block table (H5EA__hdr_init).
  const nsblks = 1 + maxBits - log2Floor(minBlockElements);
  const sblk: SuperBlockInfo[] = [];
  let startIndex = 0;
  let startBlock = 0;
  for (let s = 0; s < nsblks; s++) {
    const dataBlocks = 2 ** Math.floor(s / 2);
    const blockElements = 2 ** Math.floor((s + 1) / 2) * minBlockElements;
    sblk.push({ dataBlocks, blockElements, startIndex, startBlock });
    startIndex += dataBlocks * blockElements;
    startBlock += dataBlocks;
  }
  const iblockSupers = Math.min(2 * log2Floor(minPointers), nsblks);
  const iblockDataPointers = 2 * (minPointers - 1);
  const iblockSuperPointers = nsblks - iblockSupers;
  const arrayOffsetBytes = Math.ceil(maxBits / 8);
  const pageElements = 2 ** pageBits;

  const iwhat = `extensible array index block at ${hex(iblock)}`;
  const ib = Cursor.at(ctx, iblock, 6 + ctx.offsetSize + indexElements * elementSize
    + (iblockDataPointers + iblockSuperPointers) * ctx.offsetSize + 4, iwhat);
  const istart = ib.pos;
  ib.signature('EAIB');
  if (ib.u8('version') !== 0) fail(ctx, `${iwhat} version`, 'unsupported index block version', '0', 'another');
  if (ib.u8('client ID') !== clientId) fail(ctx, `${iwhat} client ID`, 'client ID differs from the header', String(clientId), 'another');
  const owner = ib.offset('header address');
  if (owner !== address) fail(ctx, `${iwhat} header address`, 'index block of another array', hex(address), hex(owner));
  const elementsAt = ib.pos;
  ib.skip(indexElements * elementSize, 'elements');
  const dataPointers: number[] = [];
  for (let i = 0; i < iblockDataPointers; i++) dataPointers.push(ib.offset('data block address'));
  const superPointers: number[] = [];
  for (let i = 0; i < iblockSuperPointers; i++) superPointers.push(ib.offset('secondary block address'));
  verifyChecksum(ctx, istart, ib.pos, iwhat);

  const checked = new Set<number>();
  /** Element `k` of the data block at `daddr` holding `n` elements. */
  const fromDataBlock = (daddr: number, n: number, k: number): ChunkRef | null => {
    const dwhat = `extensible array data block at ${hex(daddr)}`;
    tick(ctx, dwhat);
    const paged = n > pageElements;
    const pages = paged ? n / pageElements : 0;
    const prefix = 6 + ctx.offsetSize + arrayOffsetBytes;
    const d = Cursor.at(ctx, daddr, prefix + (paged ? 4 + n * elementSize + pages * 4 : n * elementSize + 4), dwhat);
    const dstart = d.pos;
    d.signature('EADB');
    if (d.u8('version') !== 0) fail(ctx, `${dwhat} version`, 'unsupported data block version', '0', 'another');
    if (d.u8('client ID') !== clientId) fail(ctx, `${dwhat} client ID`, 'client ID differs from the header', String(clientId), 'another');
    const downer = d.offset('header address');
    if (downer !== address) fail(ctx, `${dwhat} header address`, 'data block of another array', hex(address), hex(downer));
    // The block offset is informational (HDF5 stores an index-block-relative value for the
    // data blocks the index block points at), so it is not checked.
    d.uint(arrayOffsetBytes, 'block offset');
    const at = d.pos;
    if (!paged) {
      if (!checked.has(daddr)) {
        verifyChecksum(ctx, dstart, at + n * elementSize, dwhat);
        checked.add(daddr);
      }
      return element(Cursor.over(ctx, at + k * elementSize, elementSize, dwhat), g, elementSize);
    }
    if (!checked.has(daddr)) {
      verifyChecksum(ctx, dstart, at, dwhat);
      checked.add(daddr);
    }
    const page = Math.floor(k / pageElements);
    const pageAt = at + 4 + page * (pageElements * elementSize + 4);
    if (!checked.has(pageAt)) {
      verifyChecksum(ctx, pageAt, pageAt + pageElements * elementSize, `${dwhat} page ${page}`);
      checked.add(pageAt);
    }
    return element(Cursor.over(ctx, pageAt + (k % pageElements) * elementSize, elementSize, dwhat), g, elementSize);
  };

  const superBlocks = new Map<number, { pointers: number[]; bitmap: Uint8Array; pagesPerBlock: number }>();
  const readSuperBlock = (saddr: number, s: number) => {
    const got = superBlocks.get(saddr);
    if (got) return got;
    const swhat = `extensible array secondary block at ${hex(saddr)}`;
    tick(ctx, swhat);
    const info = sblk[s];
    const pagesPerBlock = info.blockElements > pageElements ? info.blockElements / pageElements : 0;
    const bitmapBytes = Math.ceil((info.dataBlocks * pagesPerBlock) / 8);
    const c = Cursor.at(ctx, saddr, 6 + ctx.offsetSize + arrayOffsetBytes + bitmapBytes + info.dataBlocks * ctx.offsetSize + 4, swhat);
    const sstart = c.pos;
    c.signature('EASB');
    if (c.u8('version') !== 0) fail(ctx, `${swhat} version`, 'unsupported secondary block version', '0', 'another');
    if (c.u8('client ID') !== clientId) fail(ctx, `${swhat} client ID`, 'client ID differs from the header', String(clientId), 'another');
    const sowner = c.offset('header address');
    if (sowner !== address) fail(ctx, `${swhat} header address`, 'secondary block of another array', hex(address), hex(sowner));
    c.uint(arrayOffsetBytes, 'block offset');
    const bitmap = c.bytes(bitmapBytes, 'page bitmap');
    const pointers: number[] = [];
    for (let i = 0; i < info.dataBlocks; i++) pointers.push(c.offset('data block address'));
    verifyChecksum(ctx, sstart, c.pos, swhat);
    const sb = { pointers, bitmap, pagesPerBlock };
    superBlocks.set(saddr, sb);
    return sb;
  };

  return (index) => {
    if (index >= maxIndexSet) return null; // past the highest element ever set (stored as that index + 1)
    if (index < indexElements) return element(Cursor.over(ctx, elementsAt + index * elementSize, elementSize, iwhat), g, elementSize);
    const rel = index - indexElements;
    const s = log2Floor(Math.floor(rel / minBlockElements) + 1);
    if (s >= nsblks) fail(ctx, `${what} element index`, 'chunk index past the extensible array', `< ${sblk[nsblks - 1].startIndex + indexElements}`, String(index));
    const info = sblk[s];
    const inSuper = rel - info.startIndex;
    const block = Math.floor(inSuper / info.blockElements);
    const k = inSuper % info.blockElements;
    if (s < iblockSupers) {
      const daddr = dataPointers[info.startBlock + block];
      if (daddr === undefined || daddr === UNDEF) return null;
      return fromDataBlock(daddr, info.blockElements, k);
    }
    const saddr = superPointers[s - iblockSupers];
    if (saddr === undefined || saddr === UNDEF) return null;
    const sb = readSuperBlock(saddr, s);
    const daddr = sb.pointers[block];
    if (daddr === undefined || daddr === UNDEF) return null;
    if (sb.pagesPerBlock > 0) {
      const bit = block * sb.pagesPerBlock + Math.floor(k / pageElements);
      if (!(sb.bitmap[bit >> 3] & (0x80 >> (bit & 7)))) return null;
    }
    return fromDataBlock(daddr, info.blockElements, k);
  };
}
