// NanoVDB reader (.nvdb): float grids, codec none, NanoVDB 32.x files (the layout of
// nanovdb/NanoVDB.h and nanovdb/util/IO.h as of 32.3 / 32.4). ZIP and BLOSC files are refused.
// The active voxels' bounding box (index space) is written out densely, x fastest, like the
// OpenVDB reader does.
//
// A file is one or more segments, all little endian:
//   header   8 bytes "NanoVDB0", uint32 version (major << 21 | minor << 10 | patch),
//            uint16 grid count, uint16 codec (0 none, 1 zip, 2 blosc)
//   per grid 176 bytes of metadata (uint64 grid size, file size, name key, voxel count, uint32
//            grid type, grid class, 6 double world bbox, 6 int32 index bbox, 3 double voxel
//            size, uint32 name size, 4 uint32 node counts, 3 uint32 tile counts, uint16 codec,
//            uint16 padding, uint32 version), then the name (name size bytes, NUL included)
//   then     each grid's bytes (file size of them), which are the grid as it lies in memory:
//   GridData (672 bytes): magic, checksum, version, flags, index, count, uint64 size, 256-byte
//            name, map (264), world bbox (48), double voxel size x3 at 608, uint32 class at
//            632, type at 636, blind data ...
//   TreeData (64, right after): uint64 node offsets from the tree (leaf, lower, upper, root),
//            uint32 node counts (leaf, lower, upper), tile counts, uint64 voxel count
//   RootData (64 for float): int32 bbox x6, uint32 table size, float background, min, max,
//            average, std dev; then table size tiles of 32 bytes: uint64 key (x, y, z >> 12 in
//            21 bits each, x highest), int64 child offset from the root (0: a tile), uint32
//            state, float value
//   upper    InternalData<5> (270400): bbox, uint64 flags, value mask (4096) at 32, child mask
//            at 4128, stats, table of 32768 8-byte entries at 8256: float value or int64 child
//            offset from this node
//   lower    InternalData<4> (33856): value mask at 32, child mask at 544, table of 4096 at 1088
//   leaf     LeafData (2144): int32 bbox min x3, uint8 bbox dif x3, flags, value mask (64) at
//            16, stats, 512 float values at 96
// Runs in the page as well as in Node: no Node imports.
import { type Grid, GridError } from './grid.js';
import { ActiveBox, DenseBox, pickGrid, show } from './openvdb.js';
import { decodeValues } from './values.js';

export interface NanoVdbOptions {
  /** The grid to read, by name (default: "density", else the first float grid). */
  grid?: string;
}

const MAGIC = 'NanoVDB0';
/** NanoVDB 32.6 and later tag grids (not files) "NanoVDB1". */
const GRID_MAGICS = ['NanoVDB0', 'NanoVDB1'];
const MAJOR = 32;
const HEADER_BYTES = 16;
const META_BYTES = 176;
const MAX_NAME = 1 << 16;

const GRID_BYTES = 672;
const GRID_VERSION = 16;
const GRID_FLAGS = 20;
const GRID_SIZE = 32;
const GRID_VOXEL_SIZE = 608;
const GRID_CLASS = 632;
const GRID_TYPE = 636;
const FLAG_HAS_BBOX = 1 << 1;
const TREE_BYTES = 64;
const ROOT_BYTES = 64;
const TILE_BYTES = 32;
const UPPER = { bytes: 270400, valueMask: 32, childMask: 4128, table: 8256, log2: 5, childLog2: 7 };
const LOWER = { bytes: 33856, valueMask: 32, childMask: 544, table: 1088, log2: 4, childLog2: 3 };
const LEAF = { bytes: 2144, valueMask: 16, values: 96 };
const ALIGN = 32;

const GRID_TYPES = ['Unknown', 'Float', 'Double', 'Int16', 'Int32', 'Int64', 'Vec3f', 'Vec3d', 'Mask', 'Half',
  'UInt32', 'Boolean', 'RGBA8', 'Fp4', 'Fp8', 'Fp16', 'FpN', 'Vec4f', 'Vec4d', 'Index'];
const GRID_CLASSES = ['Unknown', 'LevelSet', 'FogVolume', 'Staggered', 'PointIndex', 'PointData', 'Topology',
  'VoxelVolume', 'IndexGrid', 'TensorGrid'];
const CODECS = ['none', 'ZIP', 'BLOSC'];
const FLOAT = 1;
const HOST_LITTLE = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

const typeName = (t: number) => GRID_TYPES[t] ?? `type ${t}`;
const versionText = (v: number) => `${v >>> 21}.${(v >>> 10) & 2047}.${v & 1023}`;

/** Bounds-checked random access inside [lo, hi) of the file. */
class Span {
  readonly view: DataView;
  constructor(readonly bytes: Uint8Array, readonly file: string, readonly lo: number, readonly hi: number, readonly what: string) {
    this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  }

  check(at: number, n: number, field: string): void {
    if (!(at >= this.lo && at + n <= this.hi)) {
      throw new GridError(this.file, field, `reaches outside the ${this.what} (truncated or corrupt?)`,
        `bytes ${this.lo} to ${this.hi}`, `${n} bytes at ${at}`);
    }
  }

  u16(at: number, field: string): number { this.check(at, 2, field); return this.view.getUint16(at, true); }
  u32(at: number, field: string): number { this.check(at, 4, field); return this.view.getUint32(at, true); }
  i32(at: number, field: string): number { this.check(at, 4, field); return this.view.getInt32(at, true); }
  f32(at: number, field: string): number { this.check(at, 4, field); return this.view.getFloat32(at, true); }
  f64(at: number, field: string): number { this.check(at, 8, field); return this.view.getFloat64(at, true); }

  /** A signed 64-bit integer that must fit a double exactly. */
  i64(at: number, field: string): number {
    this.check(at, 8, field);
    const lo = this.view.getUint32(at, true);
    const hi = this.view.getInt32(at + 4, true);
    const v = hi * 4294967296 + lo;
    if (!Number.isSafeInteger(v)) {
      throw new GridError(this.file, field, 'number too large', 'at most 2^53', `0x${(hi >>> 0).toString(16)}${lo.toString(16).padStart(8, '0')}`);
    }
    return v;
  }

  /** An unsigned 64-bit size or offset. */
  u64(at: number, field: string): number {
    const v = this.i64(at, field);
    if (v < 0) throw new GridError(this.file, field, 'number too large', 'at most 2^53', `${v + 2 ** 64}`);
    return v;
  }

  text(at: number, n: number, field: string): string {
    this.check(at, n, field);
    let end = at;
    while (end < at + n && this.bytes[end] !== 0) end++;
    return new TextDecoder('utf-8').decode(this.bytes.subarray(at, end));
  }

  ascii(at: number, n: number): string {
    return String.fromCharCode(...this.bytes.subarray(at, Math.min(this.hi, at + n)));
  }
}

interface Entry {
  name: string;
  gridType: number;
  gridClass: number;
  gridSize: number;
  voxelCount: number;
  version: number;
  dataStart: number;
  usable: boolean;
}

export function parseNanoVdb(bytes: Uint8Array, name: string, options: NanoVdbOptions = {}): Grid {
  const file = new Span(bytes, name, 0, bytes.length, 'file');
  const entries = readSegments(file);
  const e = pickGrid(name, entries, options.grid, 'float grid (NanoVDB type Float)', (x) => typeName(x.gridType));
  return readGrid(bytes, name, e, entries);
}

function readSegments(f: Span): Entry[] {
  const name = f.file;
  const entries: Entry[] = [];
  let off = 0;
  while (off < f.hi) {
    const where = entries.length ? `segment at byte ${off}` : 'header';
    const magic = f.ascii(off, 8);
    if (magic !== MAGIC) {
      if (magic === '0BDVonaN') throw new GridError(name, 'magic', 'big-endian NanoVDB files are not supported', JSON.stringify(MAGIC), JSON.stringify(magic));
      const why = entries.length ? 'trailing bytes after the last grid' : 'not a NanoVDB file';
      throw new GridError(name, entries.length ? where : 'magic', why, JSON.stringify(MAGIC), JSON.stringify(magic));
    }
    const version = f.u32(off + 8, `${where} version`);
    if (version >>> 21 !== MAJOR) {
      throw new GridError(name, `${where} version`, 'unsupported NanoVDB version', `${MAJOR}.x`, versionText(version));
    }
    const count = f.u16(off + 12, `${where} grid count`);
    const codec = f.u16(off + 14, `${where} codec`);
    if (codec !== 0) {
      const c = CODECS[codec];
      throw new GridError(name, `${where} codec`, c ? `${c}-compressed NanoVDB files are not supported` : `unknown codec ${codec}`,
        '0 (none)', c ? `${codec} (${c})` : String(codec));
    }
    if (count === 0) throw new GridError(name, `${where} grid count`, 'a segment without grids', 'at least 1', '0');
    let pos = off + HEADER_BYTES;
    const segment: { entry: Entry; fileSize: number }[] = [];
    for (let i = 0; i < count; i++) {
      const m = pos;
      const field = `grid ${entries.length + i} metadata`;
      f.check(m, META_BYTES, field);
      const gridSize = f.u64(m, `${field} grid size`);
      const fileSize = f.u64(m + 8, `${field} file size`);
      const voxelCount = f.u64(m + 24, `${field} voxel count`);
      const gridType = f.u32(m + 32, `${field} grid type`);
      const gridClass = f.u32(m + 36, `${field} grid class`);
      const nameSize = f.u32(m + 136, `${field} name size`);
      const metaCodec = f.u16(m + 168, `${field} codec`);
      if (metaCodec !== codec) {
        throw new GridError(name, `${field} codec`, 'grid codec differs from the segment header', String(codec), `${metaCodec} (${CODECS[metaCodec] ?? 'unknown'})`);
      }
      if (nameSize < 1 || nameSize > MAX_NAME) {
        throw new GridError(name, `${field} name size`, 'bad name size', `1 to ${MAX_NAME} (the NUL included)`, String(nameSize));
      }
      const gridName = f.text(m + META_BYTES, nameSize, `${field} name`);
      if (fileSize !== gridSize) {
        throw new GridError(name, `${field} file size`, 'an uncompressed grid takes its grid size on disk', String(gridSize), String(fileSize));
      }
      segment.push({
        entry: { name: gridName, gridType, gridClass, gridSize, voxelCount, version, dataStart: 0, usable: gridType === FLOAT },
        fileSize,
      });
      pos = m + META_BYTES + nameSize;
    }
    for (const s of segment) {
      if (s.fileSize > f.hi - pos) {
        throw new GridError(name, `grid ${JSON.stringify(s.entry.name)}`, 'file ends inside the grid (truncated?)',
          `${s.fileSize} bytes from byte ${pos}`, `${f.hi - pos} bytes`);
      }
      s.entry.dataStart = pos;
      pos += s.fileSize;
      entries.push(s.entry);
    }
    off = pos;
  }
  if (entries.length === 0) throw new GridError(name, 'magic', 'empty file', JSON.stringify(MAGIC), 'no bytes');
  return entries;
}

interface Section { start: number; count: number; bytes: number; seen: Uint8Array; what: string }

function readGrid(bytes: Uint8Array, name: string, e: Entry, entries: Entry[]): Grid {
  const g = e.dataStart;
  const end = g + e.gridSize;
  const s = new Span(bytes, name, g, end, `grid ${JSON.stringify(e.name)}`);
  if (e.gridSize < GRID_BYTES + TREE_BYTES + ROOT_BYTES) {
    throw new GridError(name, 'grid size', 'too small for a grid', `at least ${GRID_BYTES + TREE_BYTES + ROOT_BYTES} bytes`, String(e.gridSize));
  }
  const gridMagic = s.ascii(g, 8);
  if (!GRID_MAGICS.includes(gridMagic)) {
    throw new GridError(name, 'grid magic', 'not a NanoVDB grid', GRID_MAGICS.map((m) => JSON.stringify(m)).join(' or '), JSON.stringify(gridMagic));
  }
  const version = s.u32(g + GRID_VERSION, 'grid version');
  if (version >>> 21 !== MAJOR) throw new GridError(name, 'grid version', 'unsupported NanoVDB version', `${MAJOR}.x`, versionText(version));
  const flags = s.u32(g + GRID_FLAGS, 'grid flags');
  const size = s.u64(g + GRID_SIZE, 'grid size');
  if (size !== e.gridSize) throw new GridError(name, 'grid size', 'grid and file metadata disagree', String(e.gridSize), String(size));
  const gridType = s.u32(g + GRID_TYPE, 'grid type');
  if (gridType !== FLOAT) throw new GridError(name, 'grid type', 'only float grids are read', 'Float (1)', `${typeName(gridType)} (${gridType})`);
  const gridClass = s.u32(g + GRID_CLASS, 'grid class');
  const voxelSize = [0, 1, 2].map((a) => s.f64(g + GRID_VOXEL_SIZE + 8 * a, 'voxel size')) as [number, number, number];
  if (!voxelSize.every((v) => Number.isFinite(v) && v > 0)) {
    throw new GridError(name, 'voxel size', 'bad voxel size', 'three finite numbers > 0', voxelSize.join(','));
  }

  // The tree: where each level's nodes lie.
  const t = g + GRID_BYTES;
  const offset = [0, 1, 2, 3].map((i) => s.u64(t + 8 * i, `tree node offset ${i}`));
  const nodeCount = [0, 1, 2].map((i) => s.u32(t + 32 + 4 * i, `tree node count ${i}`));
  const treeVoxels = s.u64(t + 56, 'tree voxel count');
  const section = (level: number, nodeBytes: number, what: string): Section => {
    const start = t + offset[level];
    const count = nodeCount[level];
    if (count > 0) {
      if ((start - g) % ALIGN !== 0 || start < t + TREE_BYTES || count > (end - start) / nodeBytes) {
        throw new GridError(name, `tree ${what} nodes`, `${what} nodes lie outside the grid or off the 32-byte grid`,
          `${count} x ${nodeBytes} bytes between byte ${t + TREE_BYTES} and ${end}`, `offset ${offset[level]} from the tree at ${t}`);
      }
    }
    return { start, count, bytes: nodeBytes, seen: new Uint8Array(count), what };
  };
  const uppers = section(2, UPPER.bytes, 'upper');
  const lowers = section(1, LOWER.bytes, 'lower');
  const leaves = section(0, LEAF.bytes, 'leaf');
  const root = t + offset[3];
  if ((root - g) % ALIGN !== 0 || root < t + TREE_BYTES) {
    throw new GridError(name, 'tree root offset', 'root lies off the 32-byte grid or before the tree ends', `a multiple of 32 >= ${TREE_BYTES}`, String(offset[3]));
  }
  s.check(root, ROOT_BYTES, 'root');
  const rootBox = [0, 1, 2, 3, 4, 5].map((i) => s.i32(root + 4 * i, 'root bbox'));
  const tableSize = s.u32(root + 24, 'root table size');
  const background = s.f32(root + 28, 'root background');
  if (tableSize > (end - root - ROOT_BYTES) / TILE_BYTES) {
    throw new GridError(name, 'root table size', 'more root tiles than the grid holds', `at most ${Math.floor((end - root - ROOT_BYTES) / TILE_BYTES)}`, String(tableSize));
  }

  /** A child pointer: must land on a node of its level that no other pointer reached (no cycles, no sharing). */
  const child = (sec: Section, addr: number, field: string): number => {
    const rel = addr - sec.start;
    const idx = rel / sec.bytes;
    if (!Number.isInteger(idx) || idx < 0 || idx >= sec.count) {
      throw new GridError(name, field, `child pointer misses the ${sec.what} nodes`,
        `one of ${sec.count} ${sec.what} nodes from byte ${sec.start}`, `byte ${addr}`);
    }
    if (sec.seen[idx]) throw new GridError(name, field, `two pointers to one ${sec.what} node`, 'each node reached once', `node ${idx}`);
    sec.seen[idx] = 1;
    return addr;
  };
  const v = s.view;

  // First pass: the nodes, from the root down, and the active bounding box.
  const box = new ActiveBox();
  const rootTiles: { x: number; y: number; z: number; value: number }[] = [];
  const upperNodes: { x: number; y: number; z: number; addr: number }[] = [];
  const lowerNodes: { x: number; y: number; z: number; addr: number }[] = [];
  const leafNodes: { x: number; y: number; z: number; addr: number }[] = [];
  const origins = new Set<string>();
  for (let i = 0; i < tableSize; i++) {
    const p = root + ROOT_BYTES + TILE_BYTES * i;
    const field = `root tile ${i}`;
    const lo = s.u32(p, `${field} key`);
    const hi = s.u32(p + 4, `${field} key`);
    const x = ((hi >>> 10) & 0x1fffff) << 12;
    const y = (((hi << 11) | (lo >>> 21)) & 0x1fffff) << 12;
    const z = (lo & 0x1fffff) << 12;
    const key = `${x},${y},${z}`;
    if (origins.has(key)) throw new GridError(name, `${field} key`, 'two root tiles at the same place', 'distinct keys', key);
    origins.add(key);
    const childOffset = s.i64(p + 8, `${field} child`);
    if (childOffset === 0) {
      const value = s.f32(p + 20, `${field} value`);
      if (s.u32(p + 16, `${field} state`) !== 0) box.addTile(x, y, z, 12);
      rootTiles.push({ x, y, z, value });
    } else {
      upperNodes.push({ x, y, z, addr: child(uppers, root + childOffset, `${field} child`) });
    }
  }
  const walk = (node: { x: number; y: number; z: number; addr: number }, kind: typeof UPPER,
    below: Section, out: { x: number; y: number; z: number; addr: number }[]) => {
    const vm = node.addr + kind.valueMask;
    const cm = node.addr + kind.childMask;
    const dim = 1 << kind.log2;
    for (let b = 0; b < (dim * dim * dim) >> 3; b++) {
      const children = bytes[cm + b];
      const activeTiles = bytes[vm + b] & ~children;
      if ((children | activeTiles) === 0) continue;
      for (let bit = 0; bit < 8; bit++) {
        const m = 1 << bit;
        if (!((children | activeTiles) & m)) continue;
        const n = (b << 3) | bit;
        const x = node.x + ((n >> (2 * kind.log2)) << kind.childLog2);
        const y = node.y + (((n >> kind.log2) & (dim - 1)) << kind.childLog2);
        const z = node.z + ((n & (dim - 1)) << kind.childLog2);
        if (children & m) {
          const off = s.i64(node.addr + kind.table + 8 * n, `${below.what === 'leaf' ? 'lower' : 'upper'} node child ${n}`);
          out.push({ x, y, z, addr: child(below, node.addr + off, `child ${n} of the node at ${node.x},${node.y},${node.z}`) });
        } else {
          box.addTile(x, y, z, kind.childLog2);
        }
      }
    }
  };
  for (const u of upperNodes) walk(u, UPPER, lowers, lowerNodes);
  for (const l of lowerNodes) walk(l, LOWER, leaves, leafNodes);
  for (const leaf of leafNodes) box.addLeaf(leaf.x, leaf.y, leaf.z, bytes.subarray(leaf.addr + LEAF.valueMask, leaf.addr + LEAF.valueMask + 64));
  if (box.empty()) throw new GridError(name, 'tree', `grid ${show(e.name)} has no active voxels`, 'at least one active voxel', '0');
  if (flags & FLAG_HAS_BBOX) box.checkInside(name, 'root bbox', rootBox.slice(0, 3), rootBox.slice(3));

  // Second pass: tiles (inactive ones too, they hold values), then the leaves.
  const dense = new DenseBox(name, box, background);
  for (const tile of rootTiles) dense.fillTile(tile.x, tile.y, tile.z, 12, tile.value);
  const fill = (node: { x: number; y: number; z: number; addr: number }, kind: typeof UPPER) => {
    const dim = 1 << kind.log2;
    const table = node.addr + kind.table;
    const childMask = bytes.subarray(node.addr + kind.childMask, node.addr + kind.childMask + ((dim * dim * dim) >> 3));
    dense.fillNodeTiles(node.x, node.y, node.z, kind.log2, kind.childLog2, childMask, (n) => v.getFloat32(table + 8 * n, true));
  };
  for (const u of upperNodes) fill(u, UPPER);
  for (const l of lowerNodes) fill(l, LOWER);
  if (leafNodes.length) {
    // The leaf nodes' bytes as floats: a view when aligned on a little-endian host, else a copy.
    const first = leaves.start, n = (leaves.count * LEAF.bytes) / 4;
    const floats = HOST_LITTLE && (bytes.byteOffset + first) % 4 === 0
      ? new Float32Array(bytes.buffer, bytes.byteOffset + first, n)
      : decodeValues(bytes.subarray(first, first + 4 * n), 'float32', 'little', n);
    for (const leaf of leafNodes) dense.setLeaf(leaf.x, leaf.y, leaf.z, floats, (leaf.addr - first + LEAF.values) / 4);
  }

  const meta: Record<string, string> = {
    format: 'nanovdb',
    variable: e.name,
    variables: entries.map((x) => x.name).join(','),
    units: 'density',
    gridType: typeName(gridType),
    class: GRID_CLASSES[gridClass] ?? `class ${gridClass}`,
    version: versionText(version),
    codec: 'none',
    voxelSize: voxelSize.join(','),
    bboxMin: box.min.join(','),
    bboxMax: box.max.join(','),
    activeVoxels: String(box.voxels),
    treeVoxelCount: String(treeVoxels),
    background: String(background),
  };
  return { dims: dense.dims, data: dense.data, valueType: 'float32', spacing: voxelSize, format: 'nanovdb', name, meta };
}
