// Object headers (format spec IV.A): version 1 (8-byte aligned messages) and version 2
// ("OHDR", checksummed), with their continuation blocks, and the small messages that locate
// other structures (links, link info, symbol table, attribute info, layout, fill value).
import { verifyChecksum } from './checksum.js';
import { type Context, Cursor, UNDEF, absolute, decodeText, fail, hex, tick } from './reader.js';

export const MSG = {
  NIL: 0x00, DATASPACE: 0x01, LINK_INFO: 0x02, DATATYPE: 0x03, FILL_OLD: 0x04, FILL: 0x05,
  LINK: 0x06, EXTERNAL_FILES: 0x07, LAYOUT: 0x08, GROUP_INFO: 0x0a, FILTERS: 0x0b, ATTRIBUTE: 0x0c,
  CONTINUATION: 0x10, SYMBOL_TABLE: 0x11, ATTRIBUTE_INFO: 0x15,
} as const;

export interface Message {
  type: number;
  flags: number;
  /** Absolute position and size of the message body. */
  at: number;
  size: number;
}

export interface ObjectHeader {
  address: number;
  version: number;
  messages: Message[];
  /** Header blocks read: 1 plus the continuation blocks. */
  blocks: number;
}

/** Continuation blocks followed per object header (the format has no limit; real files use a few). */
const MAX_BLOCKS = 4096;

/** Message flag: the body is a reference to a shared message, not the message itself. */
export const FLAG_SHARED = 0x02;

export function readObjectHeader(ctx: Context, address: number, cache?: Map<number, ObjectHeader>): ObjectHeader {
  const cached = cache?.get(address);
  if (cached) return cached;
  tick(ctx, 'object header');
  const at = absolute(ctx, address, 4, `object header at ${hex(address)}`);
  const header: ObjectHeader = ctx.bytes[at] === 1 ? readV1(ctx, address, at) : readV2(ctx, address, at);
  cache?.set(address, header);
  return header;
}

interface Block { at: number; end: number; }

function continuation(ctx: Context, m: Message, what: string): Block & { address: number } {
  const c = Cursor.over(ctx, m.at, m.size, `${what} continuation message`);
  const address = c.offset('offset');
  const length = c.length('length');
  const at = absolute(ctx, address, length, `${what} continuation block`);
  return { address, at, end: at + length };
}

function readV1(ctx: Context, address: number, at: number): ObjectHeader {
  const what = `object header at ${hex(address)}`;
  const c = new Cursor(ctx, at, ctx.bytes.length, what);
  c.u8('version');
  c.skip(1, 'reserved');
  const count = c.u16('number of messages');
  c.u32('object reference count');
  const size = c.u32('header size');
  c.skip(4, 'alignment padding'); // the 12-byte prefix is padded to 16
  const first: Block = { at: c.pos, end: c.pos + size };
  if (first.end > ctx.bytes.length) {
    fail(ctx, `${what} header size`, 'object header past the end of the file', `at most ${ctx.bytes.length - c.pos}`, String(size));
  }
  const messages: Message[] = [];
  const blocks: Block[] = [first];
  const seen = new Set<number>([first.at]);
  for (let b = 0; b < blocks.length; b++) {
    if (b >= MAX_BLOCKS) fail(ctx, what, 'too many continuation blocks', `at most ${MAX_BLOCKS}`, 'more');
    const blk = blocks[b];
    const m = new Cursor(ctx, blk.at, blk.end, what);
    while (m.left >= 8) {
      tick(ctx, what);
      const type = m.u16('message type');
      const msize = m.u16('message size');
      const flags = m.u8('message flags');
      m.skip(3, 'reserved');
      m.need(msize, `message ${hex(type)} body`);
      const msg = { type, flags, at: m.pos, size: msize };
      m.pos += msize;
      if (type === MSG.CONTINUATION) {
        const next = continuation(ctx, msg, what);
        if (!seen.has(next.at)) {
          seen.add(next.at);
          blocks.push(next);
        }
      } else if (type !== MSG.NIL) messages.push(msg);
    }
  }
  void count; // informational: NIL and continuation messages are counted too
  return { address, version: 1, messages, blocks: blocks.length };
}

function readV2(ctx: Context, address: number, at: number): ObjectHeader {
  const what = `object header at ${hex(address)}`;
  const c = new Cursor(ctx, at, ctx.bytes.length, what);
  c.signature('OHDR');
  const version = c.u8('version');
  if (version !== 2) fail(ctx, `${what} version`, 'unsupported object header version', '1 or 2', String(version));
  const flags = c.u8('flags');
  if (flags & 0x20) c.skip(16, 'times');
  if (flags & 0x10) c.skip(4, 'attribute phase change values');
  const size0 = c.uint(1 << (flags & 0x03), 'size of chunk 0');
  const orderTracked = (flags & 0x04) !== 0;
  c.need(size0 + 4, 'chunk 0');
  verifyChecksum(ctx, at, c.pos + size0, what);
  const messages: Message[] = [];
  const blocks: Block[] = [{ at: c.pos, end: c.pos + size0 }];
  const seen = new Set<number>([at]);
  const headerBytes = orderTracked ? 6 : 4;
  for (let b = 0; b < blocks.length; b++) {
    if (b >= MAX_BLOCKS) fail(ctx, what, 'too many continuation blocks', `at most ${MAX_BLOCKS}`, 'more');
    const blk = blocks[b];
    const m = new Cursor(ctx, blk.at, blk.end, what);
    while (m.left >= headerBytes) {
      tick(ctx, what);
      const type = m.u8('message type');
      const msize = m.u16('message size');
      const mflags = m.u8('message flags');
      if (orderTracked) m.skip(2, 'creation order');
      m.need(msize, `message ${hex(type)} body`);
      const msg = { type, flags: mflags, at: m.pos, size: msize };
      m.pos += msize;
      if (type === MSG.CONTINUATION) {
        const next = continuation(ctx, msg, what);
        if (seen.has(next.at)) continue;
        seen.add(next.at);
        const k = new Cursor(ctx, next.at, next.end, `${what} continuation block`);
        k.signature('OCHK');
        if (next.end - next.at < 8) fail(ctx, `${what} continuation block`, 'block too small', '>= 8 bytes', String(next.end - next.at));
        verifyChecksum(ctx, next.at, next.end - 4, `${what} continuation block`);
        blocks.push({ at: next.at + 4, end: next.end - 4 });
      } else if (type !== MSG.NIL) messages.push(msg);
    }
  }
  return { address, version: 2, messages, blocks: blocks.length };
}

export function cursorOf(ctx: Context, m: Message, what: string): Cursor {
  return Cursor.over(ctx, m.at, m.size, what);
}

export function find(header: ObjectHeader, type: number): Message | undefined {
  return header.messages.find((m) => m.type === type);
}

// ---- link messages (new-style groups) ------------------------------------------------------

export interface Link {
  name: string;
  /** Object header address for hard links; UNDEF for soft and external links (not followed). */
  address: number;
  /** Creation order when the group tracks it (-1 otherwise). */
  order: number;
}

/** A link message body (0x0006), also the object stored for each link in dense storage. */
export function parseLink(c: Cursor): Link {
  const version = c.u8('version');
  if (version !== 1) fail(c.ctx, `${c.what} version`, 'unsupported link message version', '1', String(version));
  const flags = c.u8('flags');
  const type = flags & 0x08 ? c.u8('link type') : 0;
  const order = flags & 0x04 ? c.u64('creation order') : -1;
  if (flags & 0x10) c.u8('character set');
  const nameLength = c.uint(1 << (flags & 0x03), 'name length');
  if (nameLength === 0) fail(c.ctx, `${c.what} name length`, 'empty link name', '>= 1', '0');
  const name = decodeText(c.bytes(nameLength, 'name'));
  let address = UNDEF;
  if (type === 0) address = c.offset('object header address');
  else if (type === 1 || type === 64) {
    const n = c.u16('link value length');
    c.skip(n, 'link value');
  } else fail(c.ctx, `${c.what} link type`, 'unknown link type', '0 (hard), 1 (soft) or 64 (external)', String(type));
  return { name, address, order };
}

export interface LinkInfo { heap: number; nameIndex: number; }

export function parseLinkInfo(c: Cursor): LinkInfo {
  const version = c.u8('version');
  if (version !== 0) fail(c.ctx, `${c.what} version`, 'unsupported link info version', '0', String(version));
  const flags = c.u8('flags');
  if (flags & 0x01) c.u64('maximum creation index');
  const heap = c.offset('fractal heap address');
  const nameIndex = c.offset('name index v2 B-tree address');
  return { heap, nameIndex };
}

export interface AttributeInfo { heap: number; nameIndex: number; }

export function parseAttributeInfo(c: Cursor): AttributeInfo {
  const version = c.u8('version');
  if (version !== 0) fail(c.ctx, `${c.what} version`, 'unsupported attribute info version', '0', String(version));
  const flags = c.u8('flags');
  if (flags & 0x01) c.u16('maximum creation index');
  const heap = c.offset('fractal heap address');
  const nameIndex = c.offset('name index v2 B-tree address');
  return { heap, nameIndex };
}

export interface SymbolTable { btree: number; heap: number; }

export function parseSymbolTable(c: Cursor): SymbolTable {
  return { btree: c.offset('v1 B-tree address'), heap: c.offset('local heap address') };
}

// ---- data layout ------------------------------------------------------------------------------

export type ChunkIndexSpec =
  | { type: 'btree-v1'; address: number }
  | { type: 'single'; address: number; filteredSize: number; filterMask: number }
  | { type: 'implicit'; address: number }
  | { type: 'fixed-array'; address: number; pageBits: number }
  | { type: 'extensible-array'; address: number }
  | { type: 'btree-v2'; address: number };

export type Layout =
  | { kind: 'compact'; at: number; size: number }
  | { kind: 'contiguous'; address: number; size: number }
  | { kind: 'chunked'; version: number; flags: number; chunk: number[]; elementSize: number; index: ChunkIndexSpec };

/** Layout flag (version 4): partial edge chunks are stored unfiltered. */
export const DONT_FILTER_PARTIAL_CHUNKS = 0x01;

const INDEX_NAMES = ['?', 'single chunk', 'implicit', 'fixed array', 'extensible array', 'v2 B-tree'];

export function parseLayout(c: Cursor, rank: number): Layout {
  const version = c.u8('version');
  // Version 5 (HDF5 2.0) is encoded as version 4; only the width of filtered chunk sizes in the
  // chunk index differs, and that width is taken from the index's element / record size.
  if (version < 3 || version > 5) {
    fail(c.ctx, `${c.what} version`, 'unsupported data layout message version (HDF5 1.4-era files are not read)', '3, 4 or 5', String(version));
  }
  const cls = c.u8('layout class');
  if (cls === 0) {
    const size = c.u16('compact data size');
    c.need(size, 'compact data');
    return { kind: 'compact', at: c.pos, size };
  }
  if (cls === 1) {
    const address = c.offset('contiguous data address');
    const size = c.length('contiguous data size');
    return { kind: 'contiguous', address, size };
  }
  if (cls === 3) fail(c.ctx, `${c.what} layout class`, 'virtual datasets are not supported', 'compact, contiguous or chunked', 'virtual');
  if (cls !== 2) fail(c.ctx, `${c.what} layout class`, 'unknown layout class', '0, 1 or 2', String(cls));
  let flags = 0;
  let ndims: number;
  const chunk: number[] = [];
  let index: ChunkIndexSpec;
  if (version === 3) {
    ndims = c.u8('dimensionality');
    checkChunkRank(c, ndims, rank);
    const address = c.offset('v1 B-tree address');
    for (let d = 0; d < ndims; d++) chunk.push(c.u32('chunk dimension'));
    index = { type: 'btree-v1', address };
  } else {
    flags = c.u8('flags');
    if (flags & ~0x03) fail(c.ctx, `${c.what} flags`, 'unknown chunked layout flags', 'bits 0 and 1 only', hex(flags));
    ndims = c.u8('dimensionality');
    checkChunkRank(c, ndims, rank);
    const enc = c.u8('dimension size encoded length');
    if (enc < 1 || enc > 8) fail(c.ctx, `${c.what} dimension size encoded length`, 'out of range', '1..8', String(enc));
    for (let d = 0; d < ndims; d++) chunk.push(c.uint(enc, 'chunk dimension'));
    const type = c.u8('chunk indexing type');
    switch (type) {
      case 1: {
        let filteredSize = -1;
        let filterMask = 0;
        if (flags & 0x02) {
          filteredSize = c.length('filtered chunk size');
          filterMask = c.u32('filter mask');
        }
        index = { type: 'single', address: c.offset('chunk address'), filteredSize, filterMask };
        break;
      }
      case 2:
        index = { type: 'implicit', address: c.offset('chunk array address') };
        break;
      case 3: {
        const pageBits = c.u8('page bits');
        if (pageBits === 0 || pageBits > 32) fail(c.ctx, `${c.what} page bits`, 'out of range', '1..32', String(pageBits));
        index = { type: 'fixed-array', address: c.offset('fixed array address'), pageBits };
        break;
      }
      case 4:
        c.skip(5, 'extensible array parameters'); // repeated in the array's own header
        index = { type: 'extensible-array', address: c.offset('extensible array address') };
        break;
      case 5:
        c.skip(6, 'v2 B-tree parameters'); // repeated in the B-tree's own header
        index = { type: 'btree-v2', address: c.offset('v2 B-tree address') };
        break;
      default:
        fail(c.ctx, `${c.what} chunk indexing type`, 'unknown chunk index type', `1..5 (${INDEX_NAMES.slice(1).join(', ')})`, String(type));
    }
  }
  for (const n of chunk) {
    if (!(n >= 1)) fail(c.ctx, `${c.what} chunk dimension`, 'chunk dimensions must be positive', '>= 1', chunk.join('x'));
  }
  const elementSize = chunk.pop() as number;
  return { kind: 'chunked', version, flags, chunk, elementSize, index };
}

function checkChunkRank(c: Cursor, ndims: number, rank: number): void {
  if (ndims !== rank + 1) {
    fail(c.ctx, `${c.what} dimensionality`, 'chunk rank does not match the dataspace', `${rank + 1} (rank + 1)`, String(ndims));
  }
}

// ---- fill value ---------------------------------------------------------------------------

/** The fill value's bytes when the file defines one (user-defined), else null (HDF5's default 0). */
export function parseFillValue(c: Cursor, type: number): Uint8Array | null {
  if (type === MSG.FILL_OLD) {
    const size = c.u32('size');
    return size > 0 ? c.bytes(size, 'value') : null;
  }
  const version = c.u8('version');
  if (version === 1 || version === 2) {
    c.skip(2, 'allocation and fill write times');
    const defined = c.u8('fill value defined');
    if (version === 1 || defined) {
      const size = c.u32('size');
      if (size > 0) return c.bytes(size, 'value');
    }
    return null;
  }
  if (version === 3) {
    const flags = c.u8('flags');
    if (flags & 0x20) {
      const size = c.u32('size');
      if (size > 0) return c.bytes(size, 'value');
    }
    return null;
  }
  fail(c.ctx, `${c.what} version`, 'unsupported fill value message version', '1, 2 or 3', String(version));
}
