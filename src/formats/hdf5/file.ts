// An HDF5 file opened for reading: the superblock, then the group tree walked from the root
// (symbol-table groups with a v1 B-tree and local heap; new-style groups with link messages or
// a fractal heap + v2 B-tree name index), listing every dataset with its datatype, dataspace
// and attributes. Layout, filters and fill value are parsed when a dataset is read.
import { type Attribute, readAttributes } from './attributes.js';
import { readBTreeV2Header, readSymbolNode, walkBTreeV1, walkBTreeV2 } from './btree.js';
import { type Dataspace, parseDataspace } from './dataspace.js';
import { type Datatype, parseDatatype } from './datatype.js';
import { type Filter, parsePipeline } from './filters.js';
import { type GlobalHeapCollection, fractalHeapObject, localHeapName, readFractalHeap, readLocalHeap } from './heap.js';
import {
  FLAG_SHARED, type Layout, type Link, MSG, type ObjectHeader, cursorOf, find, parseFillValue, parseLayout, parseLink,
  parseLinkInfo, parseSymbolTable, readObjectHeader,
} from './object-header.js';
import { type Context, Cursor, UNDEF, fail, hex, newContext, tick } from './reader.js';
import { type Superblock, readSuperblock } from './superblock.js';

export interface DatasetInfo {
  /** Path from the root without the leading slash ("QCLOUD", "model/level2/cloud"). */
  path: string;
  /** The link name (last path component). */
  name: string;
  address: number;
  header: ObjectHeader;
  type: Datatype;
  space: Dataspace;
  attributes: Attribute[];
}

export interface StorageInfo {
  layout: Layout;
  filters: Filter[];
  /** The fill value's raw bytes when the file defines one. */
  fill: Uint8Array | null;
}

const MAX_DEPTH = 64;
const MAX_OBJECTS = 200_000;

export class H5File {
  readonly ctx: Context;
  readonly superblock: Superblock;
  readonly headers = new Map<number, ObjectHeader>();
  readonly globalHeaps = new Map<number, GlobalHeapCollection>();
  private listing: DatasetInfo[] | null = null;

  constructor(bytes: Uint8Array, name: string) {
    this.ctx = newContext(bytes, name);
    this.superblock = readSuperblock(this.ctx);
  }

  header(address: number): ObjectHeader {
    return readObjectHeader(this.ctx, address, this.headers);
  }

  rootAttributes(): Attribute[] {
    return readAttributes(this.ctx, this.header(this.superblock.root));
  }

  /** Every dataset reachable from the root group (each object once, in storage order). */
  datasets(): DatasetInfo[] {
    if (this.listing) return this.listing;
    const out: DatasetInfo[] = [];
    const seen = new Set<number>([this.superblock.root]);
    const walk = (header: ObjectHeader, prefix: string, depth: number): void => {
      if (depth > MAX_DEPTH) fail(this.ctx, `group ${JSON.stringify(prefix)}`, 'groups nested too deeply', `at most ${MAX_DEPTH} levels`, 'more');
      for (const link of this.links(header, prefix)) {
        if (link.address === UNDEF || seen.has(link.address)) continue; // soft/external links; hard links seen before
        seen.add(link.address);
        if (seen.size > MAX_OBJECTS) fail(this.ctx, 'groups', 'too many objects', `at most ${MAX_OBJECTS}`, 'more');
        const path = prefix ? `${prefix}/${link.name}` : link.name;
        const h = this.header(link.address);
        if (find(h, MSG.LAYOUT)) out.push(this.describe(path, link.name, h));
        else if (find(h, MSG.SYMBOL_TABLE) || find(h, MSG.LINK_INFO) || find(h, MSG.LINK)) walk(h, path, depth + 1);
        // Anything else (a named datatype, an empty group) holds no data.
      }
    };
    walk(this.header(this.superblock.root), '', 0);
    this.listing = out;
    return out;
  }

  private describe(path: string, name: string, header: ObjectHeader): DatasetInfo {
    const what = `dataset ${JSON.stringify(path)}`;
    const typeMsg = find(header, MSG.DATATYPE);
    const spaceMsg = find(header, MSG.DATASPACE);
    if (!typeMsg || !spaceMsg) {
      fail(this.ctx, what, 'dataset without a datatype or dataspace message', 'both', typeMsg ? 'no dataspace' : 'no datatype');
    }
    let type: Datatype;
    if (typeMsg.flags & FLAG_SHARED) type = { cls: 'other', size: 0, name: 'committed (shared) datatype' };
    else type = parseDatatype(cursorOf(this.ctx, typeMsg, `${what} datatype`));
    if (spaceMsg.flags & FLAG_SHARED) fail(this.ctx, `${what} dataspace`, 'shared dataspaces are not supported', 'a dataspace message', 'a shared one');
    const space = parseDataspace(cursorOf(this.ctx, spaceMsg, `${what} dataspace`));
    return { path, name, address: header.address, header, type, space, attributes: readAttributes(this.ctx, header) };
  }

  /** Layout, filter pipeline and fill value of a dataset (parsed only for the one being read). */
  storage(ds: DatasetInfo): StorageInfo {
    const what = `dataset ${JSON.stringify(ds.path)}`;
    const layoutMsg = find(ds.header, MSG.LAYOUT);
    if (!layoutMsg) fail(this.ctx, what, 'dataset without a layout message', 'a data layout message', 'none');
    const layout = parseLayout(cursorOf(this.ctx, layoutMsg, `${what} layout`), ds.space.dims.length);
    const filterMsg = find(ds.header, MSG.FILTERS);
    const filters = filterMsg ? parsePipeline(cursorOf(this.ctx, filterMsg, `${what} filter pipeline`)) : [];
    if (find(ds.header, MSG.EXTERNAL_FILES)) {
      fail(this.ctx, `${what} storage`, 'data in external files is not supported', 'data inside this file', 'an external file list');
    }
    const fillMsg = find(ds.header, MSG.FILL) ?? find(ds.header, MSG.FILL_OLD);
    const fill = fillMsg ? parseFillValue(cursorOf(this.ctx, fillMsg, `${what} fill value`), fillMsg.type) : null;
    return { layout, filters, fill };
  }

  /** The links of a group, in the order the group keeps them. */
  private links(header: ObjectHeader, prefix: string): Link[] {
    const ctx = this.ctx;
    const what = `group ${JSON.stringify(prefix || '/')}`;
    const out: Link[] = [];
    const st = find(header, MSG.SYMBOL_TABLE);
    if (st) {
      const { btree, heap } = parseSymbolTable(cursorOf(ctx, st, `${what} symbol table`));
      const names = readLocalHeap(ctx, heap);
      walkBTreeV1(ctx, btree, 0, 0, (node) => {
        for (const e of readSymbolNode(ctx, node)) {
          out.push({ name: localHeapName(ctx, names, e.nameOffset), address: e.address, order: -1 });
        }
      });
    }
    for (const m of header.messages) {
      if (m.type === MSG.LINK) out.push(parseLink(cursorOf(ctx, m, `${what} link message`)));
    }
    const li = find(header, MSG.LINK_INFO);
    if (li) {
      const info = parseLinkInfo(cursorOf(ctx, li, `${what} link info`));
      if (info.heap !== UNDEF && info.nameIndex !== UNDEF) {
        const heap = readFractalHeap(ctx, info.heap);
        const tree = readBTreeV2Header(ctx, info.nameIndex);
        if (tree.type !== 5) fail(ctx, `${what} name index type`, 'not a link name index', '5', String(tree.type));
        const idLength = tree.recordSize - 4; // record: name hash (4), heap ID
        if (idLength < 1 || idLength > heap.idLength) {
          fail(ctx, `${what} name index record size`, 'records do not hold a heap ID', `4 + ${heap.idLength}`, String(tree.recordSize));
        }
        const dense: Link[] = [];
        walkBTreeV2(ctx, tree, (at) => {
          tick(ctx, what);
          const obj = fractalHeapObject(ctx, heap, ctx.bytes.subarray(at + 4, at + 4 + idLength));
          const pos = obj.byteOffset - ctx.bytes.byteOffset;
          dense.push(parseLink(new Cursor(ctx, pos, pos + obj.length, `${what} link`)));
        });
        // The name index is in hash order: list by creation order when tracked, else by name.
        dense.sort((a, b) => (a.order >= 0 && b.order >= 0 ? a.order - b.order : a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
        out.push(...dense);
      }
    }
    return out;
  }
}

export function describeLayout(s: StorageInfo): string {
  const l = s.layout;
  if (l.kind !== 'chunked') return l.kind;
  return `chunked ${l.chunk.join('x')}, ${l.index.type} index`;
}

export { hex };
