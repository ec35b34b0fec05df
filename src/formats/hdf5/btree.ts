// B-trees (format spec III.A): version 1 ("TREE": group nodes pointing at symbol table nodes,
// and raw-data chunk nodes) and version 2 ("BTHD"/"BTIN"/"BTLF": link names, attribute names,
// chunk records). Traversal visits every record once; node addresses already visited, levels
// that do not decrease and counts larger than a node can hold are refused, so a crafted file
// cannot loop or allocate without bound.
import { verifyChecksum } from './checksum.js';
import { type Context, Cursor, UNDEF, absolute, fail, hex, limitEncSize, tick } from './reader.js';

// ---- version 1 -------------------------------------------------------------------------------

/** A chunk B-tree key: stored size, filter mask and the chunk's element offsets (rank values). */
export interface ChunkKey { size: number; filterMask: number; offsets: number[]; }

const MAX_V1_ENTRIES = 65536;

/**
 * Walks a v1 B-tree of node type `type` (0: group, 1: chunks with `rank` dimensions plus the
 * element dimension); calls `leaf` for each child of a level-0 node with the key to its left.
 */
export function walkBTreeV1(ctx: Context, root: number, type: 0 | 1, rank: number,
  leaf: (child: number, key: ChunkKey | null) => void): void {
  const keySize = type === 0 ? ctx.lengthSize : 8 + 8 * (rank + 1);
  const seen = new Set<number>();
  const visit = (address: number, expectLevel: number): void => {
    const what = `v1 B-tree node at ${hex(address)}`;
    if (seen.has(address)) fail(ctx, what, 'B-tree node visited twice (cyclic B-tree)', 'a tree', 'a cycle');
    seen.add(address);
    tick(ctx, what);
    const head = 8 + 2 * ctx.offsetSize;
    const c = new Cursor(ctx, absolute(ctx, address, head, what), ctx.bytes.length, what);
    c.signature('TREE');
    const nodeType = c.u8('node type');
    if (nodeType !== type) fail(ctx, `${what} node type`, 'wrong B-tree node type', String(type), String(nodeType));
    const level = c.u8('node level');
    if (expectLevel >= 0 && level !== expectLevel) {
      fail(ctx, `${what} node level`, 'child level is not one less than its parent', String(expectLevel), String(level));
    }
    const entries = c.u16('entries used');
    c.offset('left sibling');
    c.offset('right sibling');
    if (entries > MAX_V1_ENTRIES || entries * (keySize + ctx.offsetSize) + keySize > c.left) {
      fail(ctx, `${what} entries used`, 'more entries than the node holds', `at most ${Math.floor(c.left / (keySize + ctx.offsetSize))}`, String(entries));
    }
    const children: { child: number; key: ChunkKey | null }[] = [];
    for (let e = 0; e < entries; e++) {
      const key = type === 0 ? (c.length('key'), null) : chunkKey(c, rank);
      const child = c.offset('child address');
      children.push({ child, key });
    }
    for (const { child, key } of children) {
      if (level > 0) visit(child, level - 1);
      else leaf(child, key);
    }
  };
  visit(root, -1);
}

function chunkKey(c: Cursor, rank: number): ChunkKey {
  const size = c.u32('chunk size');
  const filterMask = c.u32('filter mask');
  const offsets: number[] = [];
  for (let d = 0; d < rank; d++) offsets.push(c.u64('chunk offset'));
  c.u64('element offset');
  return { size, filterMask, offsets };
}

/** Symbol table node ("SNOD"): the entries' link name offsets and object header addresses. */
export function readSymbolNode(ctx: Context, address: number): { nameOffset: number; address: number }[] {
  const what = `symbol table node at ${hex(address)}`;
  const c = new Cursor(ctx, absolute(ctx, address, 8, what), ctx.bytes.length, what);
  c.signature('SNOD');
  const version = c.u8('version');
  if (version !== 1) fail(ctx, `${what} version`, 'unsupported symbol table node version', '1', String(version));
  c.skip(1, 'reserved');
  const count = c.u16('number of symbols');
  const entrySize = 2 * ctx.offsetSize + 24;
  if (count * entrySize > c.left) fail(ctx, `${what} number of symbols`, 'more symbols than the file holds', `at most ${Math.floor(c.left / entrySize)}`, String(count));
  const out: { nameOffset: number; address: number }[] = [];
  for (let i = 0; i < count; i++) {
    tick(ctx, what);
    const nameOffset = c.length('link name offset');
    const objectAddress = c.offset('object header address');
    c.skip(24, 'cache type and scratch pad');
    out.push({ nameOffset, address: objectAddress });
  }
  return out;
}

// ---- version 2 -------------------------------------------------------------------------------

export interface BTreeV2 {
  address: number;
  type: number;
  nodeSize: number;
  recordSize: number;
  depth: number;
  root: number;
  rootRecords: number;
  totalRecords: number;
}

export function readBTreeV2Header(ctx: Context, address: number): BTreeV2 {
  const what = `v2 B-tree at ${hex(address)}`;
  const c = Cursor.at(ctx, address, 16 + ctx.offsetSize + 2 + ctx.lengthSize + 4, what);
  const start = c.pos;
  c.signature('BTHD');
  const version = c.u8('version');
  if (version !== 0) fail(ctx, `${what} version`, 'unsupported v2 B-tree version', '0', String(version));
  const type = c.u8('type');
  const nodeSize = c.u32('node size');
  const recordSize = c.u16('record size');
  const depth = c.u16('depth');
  c.skip(2, 'split and merge percents');
  const root = c.offset('root node address');
  const rootRecords = c.u16('records in root node');
  const totalRecords = c.length('total records');
  verifyChecksum(ctx, start, c.pos, what);
  if (recordSize === 0 || nodeSize < 10 + recordSize || depth > 64) {
    fail(ctx, `${what} node size`, 'invalid v2 B-tree parameters', 'node size > record size, depth <= 64',
      `node ${nodeSize}, record ${recordSize}, depth ${depth}`);
  }
  return { address, type, nodeSize, recordSize, depth, root, rootRecords, totalRecords };
}

/** Calls `record` with the absolute position of each record of a v2 B-tree (in key order). */
export function walkBTreeV2(ctx: Context, tree: BTreeV2, record: (at: number) => void): void {
  if (tree.root === UNDEF || tree.totalRecords === 0) return;
  // Per depth: most records a node holds, and the bytes of the child record counts (H5B2__hdr_init).
  const maxRecords: number[] = [Math.floor((tree.nodeSize - 10) / tree.recordSize)];
  const cumulative: number[] = [maxRecords[0]];
  const cumulativeBytes: number[] = [0];
  const countBytes = limitEncSize(maxRecords[0]);
  for (let d = 1; d <= tree.depth; d++) {
    const pointer = ctx.offsetSize + countBytes + cumulativeBytes[d - 1];
    const n = Math.floor((tree.nodeSize - (10 + pointer)) / (tree.recordSize + pointer));
    if (n < 1) fail(ctx, `v2 B-tree at ${hex(tree.address)} node size`, 'nodes too small for the tree depth', '>= 1 record per internal node', String(n));
    maxRecords.push(n);
    cumulative.push((n + 1) * cumulative[d - 1] + n);
    cumulativeBytes.push(limitEncSize(cumulative[d]));
  }
  const seen = new Set<number>();
  let seenRecords = 0;
  const visit = (address: number, depth: number, nrec: number): void => {
    const what = `v2 B-tree node at ${hex(address)}`;
    if (seen.has(address)) fail(ctx, what, 'B-tree node visited twice (cyclic B-tree)', 'a tree', 'a cycle');
    seen.add(address);
    tick(ctx, what);
    if (nrec > maxRecords[depth]) fail(ctx, `${what} record count`, 'more records than a node holds', `at most ${maxRecords[depth]}`, String(nrec));
    const c = Cursor.at(ctx, address, Math.min(tree.nodeSize, ctx.bytes.length - ctx.base - address), what);
    const start = c.pos;
    c.signature(depth > 0 ? 'BTIN' : 'BTLF');
    const version = c.u8('version');
    if (version !== 0) fail(ctx, `${what} version`, 'unsupported v2 B-tree node version', '0', String(version));
    const type = c.u8('type');
    if (type !== tree.type) fail(ctx, `${what} type`, 'node of another B-tree type', String(tree.type), String(type));
    c.need(nrec * tree.recordSize, 'records');
    const records = c.pos;
    c.pos += nrec * tree.recordSize;
    const children: { address: number; nrec: number }[] = [];
    if (depth > 0) {
      for (let i = 0; i <= nrec; i++) {
        const child = c.offset('child node address');
        const n = c.uint(countBytes, 'child record count');
        if (cumulativeBytes[depth - 1] > 0) c.uint(cumulativeBytes[depth - 1], 'child total record count');
        children.push({ address: child, nrec: n });
      }
    }
    verifyChecksum(ctx, start, c.pos, what);
    seenRecords += nrec;
    if (seenRecords > tree.totalRecords) {
      fail(ctx, `v2 B-tree at ${hex(tree.address)} total records`, 'more records than the header says', String(tree.totalRecords), `over ${tree.totalRecords}`);
    }
    // In-order: child 0, record 0, child 1, record 1, ...
    for (let i = 0; i <= nrec; i++) {
      if (depth > 0) visit(children[i].address, depth - 1, children[i].nrec);
      if (i < nrec) record(records + i * tree.recordSize);
    }
  };
  visit(tree.root, tree.depth, tree.rootRecords);
}
