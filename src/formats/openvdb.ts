// OpenVDB reader (.vdb): float and double grids (Tree_float_5_4_3, Tree_double_5_4_3), stored
// as full or half floats, uncompressed, zip or active-mask compressed; file format 222 to 224
// (the versions with per-grid compression flags and per-node compression metadata).
// Blosc-compressed grids and streams without grid offsets are refused.
// The active voxels' bounding box (index space) is written out densely, x fastest.
//
// The stream, as written by openvdb/io/Archive.cc, File.cc, GridDescriptor.cc, MetaMap.cc,
// math/Maps.h, tree/RootNode.h, InternalNode.h, LeafNode.h and io/Compression.h/.cc (little
// endian throughout; a string is a uint32 length and that many bytes):
//   header     int64 magic 0x56444220 (" BDV"), uint32 file version, uint32 library major and
//              minor, uint8 has-grid-offsets, 36-character uuid, file metadata, int32 grid count
//   metadata   uint32 count, then per item: string name, string type, uint32 size, value
//   descriptor string unique name (name + "\x1e" + n for duplicates), string type ("_HalfFloat"
//              suffix: values saved as half floats), string instance parent, int64 grid
//              position, block position, end position; the grid itself lies at grid position
//   grid       uint32 compression (1 zip, 2 active mask, 4 blosc), metadata, transform (string
//              map type, then the map's doubles), then, unless it is an instance of another
//              grid, its topology and buffers
//   topology   int32 buffer count, root: value background, uint32 tile count, uint32 child
//              count, tiles (int32 x,y,z, value, uint8 active), children (int32 x,y,z, then the
//              upper internal node); internal node (log2 dim 5, then 4): child mask, value mask,
//              compressed values (all 32^3 or 16^3), then its children in mask order; leaf
//              (log2 dim 3): value mask (64 bytes)
//   buffers    per leaf (root children in coordinate order, then mask order): value mask again,
//              compressed values (512)
//   compressed values: int8 per-node metadata (0 NO_MASK_OR_INACTIVE_VALS ... 6
//              NO_MASK_AND_ALL_VALS), up to two inactive values, a selection mask, then the
//              active values only (when mask compressed) or all; with zip, an int64 byte count
//              (negative: stored uncompressed) and a zlib stream.
// Runs in the page as well as in Node: no Node imports; zip goes through DecompressionStream.
import { type Grid, GridError, type ValueType, checkDims } from './grid.js';
import { halfToFloat } from './mitsuba.js';
import { decodeValues } from './values.js';
import { InflateError, inflateCapped } from './inflate.js';

export interface VdbOptions {
  /** The grid to read, by name (default: "density", else the first float grid). */
  grid?: string;
}

const MAGIC = 0x56444220;
/** FILE_VERSION_NODE_MASK_COMPRESSION (per-grid compression, per-node metadata) .. MULTIPASS_IO. */
const MIN_VERSION = 222;
const MAX_VERSION = 224;
const COMPRESS_ZIP = 0x1;
const COMPRESS_ACTIVE_MASK = 0x2;
const COMPRESS_BLOSC = 0x4;
const HALF_SUFFIX = '_HalfFloat';
/** Root children span 4096^3 voxels (5 + 4 + 3 bits), upper children 128^3, lower children 8^3. */
const ROOT_CHILD_LOG2 = 12;
/** Longest name or type string accepted (metadata values may be longer, up to the bytes left). */
const MAX_NAME = 4096;
/** Largest zip chunk inflated: one upper node's values as doubles. */
const MAX_CHUNK = 32768 * 8;

const METADATA_NAMES = ['NO_MASK_OR_INACTIVE_VALS', 'NO_MASK_AND_MINUS_BG', 'NO_MASK_AND_ONE_INACTIVE_VAL',
  'MASK_AND_NO_INACTIVE_VALS', 'MASK_AND_ONE_INACTIVE_VAL', 'MASK_AND_TWO_INACTIVE_VALS', 'NO_MASK_AND_ALL_VALS'];

// ---- bounds-checked reading ----------------------------------------------------------------

const utf8 = new TextDecoder('utf-8');

/** Sequential little-endian reads that never pass `end`; each failure names the field. */
export class ByteReader {
  pos: number;
  end: number;
  readonly bytes: Uint8Array;
  readonly file: string;
  private readonly view: DataView;

  constructor(bytes: Uint8Array, file: string, pos = 0, end = bytes.length) {
    this.bytes = bytes;
    this.file = file;
    this.pos = pos;
    this.end = end;
    this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  }

  left(): number {
    return this.end - this.pos;
  }

  need(n: number, field: string): void {
    if (!(n >= 0 && n <= this.end - this.pos)) {
      throw new GridError(this.file, field, `file ends early at byte ${this.pos} (truncated?)`,
        `${n} more bytes`, `${Math.max(0, this.end - this.pos)}`);
    }
  }

  u8(field: string): number {
    this.need(1, field);
    return this.bytes[this.pos++];
  }

  u32(field: string): number {
    this.need(4, field);
    const v = this.view.getUint32(this.pos, true);
    this.pos += 4;
    return v;
  }

  i32(field: string): number {
    this.need(4, field);
    const v = this.view.getInt32(this.pos, true);
    this.pos += 4;
    return v;
  }

  /** An int64 that must fit a double exactly (file positions and byte counts do). */
  i64(field: string): number {
    this.need(8, field);
    const lo = this.view.getUint32(this.pos, true);
    const hi = this.view.getInt32(this.pos + 4, true);
    this.pos += 8;
    const v = hi * 4294967296 + lo;
    if (!Number.isSafeInteger(v)) {
      throw new GridError(this.file, field, 'number too large', `at most 2^53`, `0x${(hi >>> 0).toString(16)}${lo.toString(16).padStart(8, '0')}`);
    }
    return v;
  }

  f32(field: string): number {
    this.need(4, field);
    const v = this.view.getFloat32(this.pos, true);
    this.pos += 4;
    return v;
  }

  f64(field: string): number {
    this.need(8, field);
    const v = this.view.getFloat64(this.pos, true);
    this.pos += 8;
    return v;
  }

  take(n: number, field: string): Uint8Array {
    this.need(n, field);
    const b = this.bytes.subarray(this.pos, this.pos + n);
    this.pos += n;
    return b;
  }

  /** A uint32 length, then that many bytes of UTF-8 text. */
  string(field: string, max = MAX_NAME): string {
    const n = this.u32(`${field} length`);
    if (n > max) throw new GridError(this.file, field, 'string too long', `at most ${max} bytes`, `${n} bytes`);
    return utf8.decode(this.take(n, field));
  }
}

/** Shows file text in a message: quoted, escaped, short. */
export function show(s: string): string {
  return JSON.stringify(s.length > 60 ? `${s.slice(0, 60)}...` : s);
}

// ---- masks and the dense box (shared with the NanoVDB reader) -------------------------------

const POPCOUNT = new Uint8Array(256);
for (let i = 1; i < 256; i++) POPCOUNT[i] = (i & 1) + POPCOUNT[i >> 1];

/** Set bits of a little-endian bit mask (bit n is bit n&7 of byte n>>3). */
export function countOn(mask: Uint8Array): number {
  let n = 0;
  for (let i = 0; i < mask.length; i++) n += POPCOUNT[mask[i]];
  return n;
}

const bits32 = new Float32Array(2);
const bitsU32 = new Uint32Array(bits32.buffer);
/** Same float32 bit pattern (so -0 differs from 0, and a NaN equals itself). */
function sameFloat32(a: number, b: number): boolean {
  bits32[0] = a;
  bits32[1] = b;
  return bitsU32[0] === bitsU32[1];
}

/** The bounding box of a tree's active voxels, in index space, and how many there are. */
export class ActiveBox {
  min = [Infinity, Infinity, Infinity];
  max = [-Infinity, -Infinity, -Infinity];
  voxels = 0;

  /** An active tile: the cube of side 2^log2 at (x, y, z). */
  addTile(x: number, y: number, z: number, log2: number): void {
    const d = 2 ** log2;
    this.extend(x, y, z, x + d - 1, y + d - 1, z + d - 1);
    this.voxels += d * d * d;
  }

  /** A leaf's active voxels: its 64-byte mask, byte b holding x = b>>3, y = b&7, z = bit. */
  addLeaf(x: number, y: number, z: number, mask: Uint8Array): void {
    for (let b = 0; b < 64; b++) {
      const m = mask[b];
      if (m === 0) continue;
      this.voxels += POPCOUNT[m];
      const zLo = 31 - Math.clz32(m & -m);
      const zHi = 31 - Math.clz32(m);
      const vx = x + (b >> 3);
      const vy = y + (b & 7);
      this.extend(vx, vy, z + zLo, vx, vy, z + zHi);
    }
  }

  /** The active tiles of an internal node at (x, y, z): value-mask bits that are not children. */
  addNodeTiles(x: number, y: number, z: number, log2: number, childLog2: number, valueMask: Uint8Array, childMask: Uint8Array): void {
    const low = (1 << log2) - 1;
    for (let b = 0; b < valueMask.length; b++) {
      const m = valueMask[b] & ~childMask[b];
      if (m === 0) continue;
      for (let bit = 0; bit < 8; bit++) {
        if (!(m & (1 << bit))) continue;
        const n = (b << 3) | bit;
        this.addTile(x + ((n >> (2 * log2)) << childLog2), y + (((n >> log2) & low) << childLog2), z + ((n & low) << childLog2), childLog2);
      }
    }
  }

  private extend(x0: number, y0: number, z0: number, x1: number, y1: number, z1: number): void {
    if (x0 < this.min[0]) this.min[0] = x0;
    if (y0 < this.min[1]) this.min[1] = y0;
    if (z0 < this.min[2]) this.min[2] = z0;
    if (x1 > this.max[0]) this.max[0] = x1;
    if (y1 > this.max[1]) this.max[1] = y1;
    if (z1 > this.max[2]) this.max[2] = z1;
  }

  empty(): boolean {
    return this.voxels === 0;
  }

  /** Throws unless this box lies inside [lo, hi] (the bounding box the file itself states). */
  checkInside(file: string, field: string, lo: readonly number[], hi: readonly number[]): void {
    for (let a = 0; a < 3; a++) {
      if (this.min[a] < lo[a] || this.max[a] > hi[a]) {
        throw new GridError(file, field, 'active voxels lie outside the bounding box the file gives',
          `inside ${lo.join(',')} to ${hi.join(',')}`, `${this.min.join(',')} to ${this.max.join(',')}`);
      }
    }
  }
}

/** The dense copy of the active box: x fastest; starts as the background value. */
export class DenseBox {
  readonly min: [number, number, number];
  readonly dims: [number, number, number];
  readonly data: Float32Array;
  private readonly background: number;

  constructor(file: string, box: ActiveBox, background: number) {
    this.min = [box.min[0], box.min[1], box.min[2]];
    this.dims = [0, 1, 2].map((a) => box.max[a] - box.min[a] + 1) as [number, number, number];
    const n = checkDims(file, 'active bounding box', this.dims);
    this.data = new Float32Array(n);
    this.background = Math.fround(background);
    if (!sameFloat32(this.background, 0)) this.data.fill(this.background);
  }

  /** A tile: the cube of side 2^log2 at (x, y, z), clipped to the box (background tiles are skipped). */
  fillTile(x: number, y: number, z: number, log2: number, value: number): void {
    if (sameFloat32(value, this.background)) return;
    const d = 2 ** log2;
    const [nx, ny, nz] = this.dims;
    const x0 = Math.max(0, x - this.min[0]), x1 = Math.min(nx, x + d - this.min[0]);
    const y0 = Math.max(0, y - this.min[1]), y1 = Math.min(ny, y + d - this.min[1]);
    const z0 = Math.max(0, z - this.min[2]), z1 = Math.min(nz, z + d - this.min[2]);
    if (x0 >= x1 || y0 >= y1 || z0 >= z1) return;
    for (let k = z0; k < z1; k++) {
      for (let j = y0; j < y1; j++) {
        const row = nx * (j + ny * k);
        this.data.fill(value, row + x0, row + x1);
      }
    }
  }

  /**
   * The tiles of an internal node at (x, y, z) (entries without a child), clipped to the box:
   * only the entries whose cubes meet the box are looked at.
   */
  fillNodeTiles(x: number, y: number, z: number, log2: number, childLog2: number, childMask: Uint8Array,
    valueAt: (n: number) => number): void {
    const o = [x, y, z];
    const lo = [0, 0, 0];
    const hi = [0, 0, 0];
    const last = (1 << log2) - 1;
    for (let a = 0; a < 3; a++) {
      lo[a] = Math.max(0, Math.floor((this.min[a] - o[a]) / 2 ** childLog2));
      hi[a] = Math.min(last, Math.floor((this.min[a] + this.dims[a] - 1 - o[a]) / 2 ** childLog2));
    }
    for (let i = lo[0]; i <= hi[0]; i++) {
      for (let j = lo[1]; j <= hi[1]; j++) {
        for (let k = lo[2]; k <= hi[2]; k++) {
          const n = (i << (2 * log2)) | (j << log2) | k;
          if (childMask[n >> 3] & (1 << (n & 7))) continue;
          this.fillTile(x + (i << childLog2), y + (j << childLog2), z + (k << childLog2), childLog2, valueAt(n));
        }
      }
    }
  }

  /** A leaf's 512 values (values[offset + ((x<<6)|(y<<3)|z)]) at (x, y, z), clipped to the box. */
  setLeaf(x: number, y: number, z: number, values: Float32Array, offset = 0): void {
    const [nx, ny, nz] = this.dims;
    const bx = x - this.min[0], by = y - this.min[1], bz = z - this.min[2];
    if (bx >= nx || by >= ny || bz >= nz || bx + 8 <= 0 || by + 8 <= 0 || bz + 8 <= 0) return;
    const data = this.data;
    if (bx >= 0 && by >= 0 && bz >= 0 && bx + 8 <= nx && by + 8 <= ny && bz + 8 <= nz) {
      // Inside the box: rows along x are contiguous in the output.
      for (let k = 0; k < 8; k++) {
        for (let j = 0; j < 8; j++) {
          const at = bx + nx * (by + j + ny * (bz + k));
          const base = (j << 3) | k;
          for (let i = 0; i < 8; i++) data[at + i] = values[offset + ((i << 6) | base)];
        }
      }
      return;
    }
    for (let i = 0; i < 8; i++) {
      const gx = bx + i;
      if (gx < 0 || gx >= nx) continue;
      for (let j = 0; j < 8; j++) {
        const gy = by + j;
        if (gy < 0 || gy >= ny) continue;
        const base = offset + ((i << 6) | (j << 3));
        for (let k = 0; k < 8; k++) {
          const gz = bz + k;
          if (gz < 0 || gz >= nz) continue;
          data[gx + nx * (gy + ny * gz)] = values[base + k];
        }
      }
    }
  }
}

/** Picks the grid: by name when asked, else "density", else the first usable one. */
export function pickGrid<T extends { name: string; usable: boolean }>(file: string, grids: T[], want: string | undefined,
  usableWhat: string, describe: (g: T) => string): T {
  const names = grids.map((g) => show(g.name)).join(', ');
  if (want !== undefined) {
    const g = grids.find((x) => x.name === want);
    if (!g) throw new GridError(file, 'grid', `no grid named ${show(want)}`, `one of ${names}`, show(want));
    if (!g.usable) throw new GridError(file, 'grid', `grid ${show(want)} is not a ${usableWhat}`, usableWhat, describe(g));
    return g;
  }
  const g = grids.find((x) => x.name === 'density' && x.usable) ?? grids.find((x) => x.usable);
  if (!g) {
    throw new GridError(file, 'grid', `no ${usableWhat} in the file`, usableWhat,
      grids.map((x) => `${show(x.name)}: ${describe(x)}`).join(', '));
  }
  return g;
}

// ---- metadata --------------------------------------------------------------------------------

interface MetaValue {
  type: string;
  text: string;
  /** vec3i values, for the file's bounding box. */
  ints?: number[];
}

/** Fixed sizes of the metadata types decoded here; others are kept as "<type, N bytes>". */
const META_SIZES: Record<string, number> = {
  bool: 1, int32: 4, int64: 8, float: 4, double: 8, vec3i: 12, vec3s: 12, vec3d: 24,
};

function readMetaMap(r: ByteReader, where: string): Map<string, MetaValue> {
  const count = r.u32(`${where} metadata count`);
  // Each item takes at least its three uint32 lengths.
  if (count * 12 > r.left()) {
    throw new GridError(r.file, `${where} metadata count`, 'more items than the bytes left hold',
      `at most ${Math.floor(r.left() / 12)}`, String(count));
  }
  const out = new Map<string, MetaValue>();
  for (let i = 0; i < count; i++) {
    const key = r.string(`${where} metadata item ${i} name`);
    const type = r.string(`${where} metadata ${show(key)} type`);
    const size = r.u32(`${where} metadata ${show(key)} size`);
    const field = `${where} metadata ${show(key)}`;
    const value = r.take(size, field);
    const fixed = META_SIZES[type];
    if (fixed !== undefined && size !== fixed) {
      throw new GridError(r.file, field, `wrong size for a ${type}`, `${fixed} bytes`, `${size} bytes`);
    }
    out.set(key, decodeMeta(type, value));
  }
  return out;
}

function decodeMeta(type: string, b: Uint8Array): MetaValue {
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  switch (type) {
    case 'string': return { type, text: utf8.decode(b) };
    case 'bool': return { type, text: b[0] ? 'true' : 'false' };
    case 'int32': return { type, text: String(v.getInt32(0, true)) };
    case 'int64': return { type, text: String(v.getBigInt64(0, true)) };
    case 'float': return { type, text: String(v.getFloat32(0, true)) };
    case 'double': return { type, text: String(v.getFloat64(0, true)) };
    case 'vec3i': {
      const ints = [0, 1, 2].map((i) => v.getInt32(4 * i, true));
      return { type, text: ints.join(','), ints };
    }
    case 'vec3s': return { type, text: [0, 1, 2].map((i) => v.getFloat32(4 * i, true)).join(',') };
    case 'vec3d': return { type, text: [0, 1, 2].map((i) => v.getFloat64(8 * i, true)).join(',') };
    default: return { type, text: `<${type}, ${b.length} bytes>` };
  }
}

// ---- transform -------------------------------------------------------------------------------

interface Transform { type: string; voxelSize: [number, number, number]; translation: [number, number, number] }

function vec3d(r: ByteReader, field: string): [number, number, number] {
  return [r.f64(field), r.f64(field), r.f64(field)];
}

function readTransform(r: ByteReader): Transform {
  const type = r.string('transform type', 256);
  let voxelSize: [number, number, number] = [1, 1, 1];
  let translation: [number, number, number] = [0, 0, 0];
  switch (type) {
    case 'UniformScaleMap':
    case 'ScaleMap':
      vec3d(r, 'transform scale');
      voxelSize = vec3d(r, 'transform voxel size');
      r.take(3 * 24, 'transform inverse scales');
      break;
    case 'UniformScaleTranslateMap':
    case 'ScaleTranslateMap':
      translation = vec3d(r, 'transform translation');
      vec3d(r, 'transform scale');
      voxelSize = vec3d(r, 'transform voxel size');
      r.take(3 * 24, 'transform inverse scales');
      break;
    case 'TranslationMap':
      translation = vec3d(r, 'transform translation');
      break;
    case 'AffineMap':
    case 'UnitaryMap': {
      // A 4x4 row-major matrix applied to row vectors: row a is the image of axis a.
      const m: number[] = [];
      for (let i = 0; i < 16; i++) m.push(r.f64('transform matrix'));
      voxelSize = [0, 1, 2].map((a) => Math.hypot(m[4 * a], m[4 * a + 1], m[4 * a + 2])) as [number, number, number];
      translation = [m[12], m[13], m[14]];
      break;
    }
    case 'NonlinearFrustumMap':
      throw new GridError(r.file, 'transform', 'frustum transforms are not supported',
        'a linear map (ScaleMap, ScaleTranslateMap, AffineMap, ...)', show(type));
    default:
      throw new GridError(r.file, 'transform', 'unknown transform type',
        'UniformScaleMap, ScaleMap, UniformScaleTranslateMap, ScaleTranslateMap, TranslationMap, AffineMap or UnitaryMap', show(type));
  }
  if (!voxelSize.every((s) => Number.isFinite(s) && s > 0)) {
    throw new GridError(r.file, 'transform', 'bad voxel size', 'three finite numbers > 0', voxelSize.join(','));
  }
  return { type, voxelSize, translation };
}

// ---- tree ------------------------------------------------------------------------------------

interface Leaf { x: number; y: number; z: number; mask: Uint8Array }
interface Internal {
  x: number; y: number; z: number;
  /** 5 (upper) or 4 (lower). */
  log2: number;
  childMask: Uint8Array;
  valueMask: Uint8Array;
  values: Float32Array;
  /** In mask order: lower nodes of an upper node, leaves of a lower one. */
  children: (Internal | Leaf)[];
}
interface RootTile { x: number; y: number; z: number; value: number; active: boolean }

interface Codec {
  /** 4 (float) or 8 (double) */
  valueSize: number;
  half: boolean;
  zip: boolean;
  maskCompressed: boolean;
  background: number;
}

class TreeReader {
  constructor(readonly r: ByteReader, readonly codec: Codec) {}

  value(field: string): number {
    return this.codec.valueSize === 8 ? Math.fround(this.r.f64(field)) : this.r.f32(field);
  }

  mask(bytes: number, field: string): Uint8Array {
    return this.r.take(bytes, field);
  }

  /**
   * io::readCompressedValues: `count` values of a node whose active values `valueMask` marks.
   * Synchronous unless a zip chunk has to be inflated.
   */
  compressedValues(count: number, valueMask: Uint8Array, field: string): Float32Array | Promise<Float32Array> {
    const r = this.r;
    const metadata = r.u8(`${field} compression metadata`);
    if (metadata > 6) {
      throw new GridError(r.file, `${field} compression metadata`, 'unknown per-node compression metadata',
        `0 to 6 (${METADATA_NAMES[0]} ... ${METADATA_NAMES[6]})`, String(metadata));
    }
    const bg = this.codec.background;
    let inactive1 = bg;
    let inactive0 = metadata === 0 ? bg : -bg;
    if (metadata === 2 || metadata === 4 || metadata === 5) {
      inactive0 = this.value(`${field} inactive value`);
      if (metadata === 5) inactive1 = this.value(`${field} second inactive value`);
    }
    let selection: Uint8Array | undefined;
    if (metadata === 3 || metadata === 4 || metadata === 5) selection = this.mask(count / 8, `${field} selection mask`);
    const active = this.codec.maskCompressed && metadata !== 6 ? countOn(valueMask) : count;
    const stored = this.data(active, field);
    if (active === count) return stored;
    const expand = (s: Float32Array) => expandInactive(s, count, valueMask, selection, inactive0, inactive1);
    return stored instanceof Promise ? stored.then(expand) : expand(stored);
  }

  /** io::readData (or HalfReader): `count` values, zipped or not. */
  private data(count: number, field: string): Float32Array | Promise<Float32Array> {
    const { half, zip, valueSize } = this.codec;
    // HalfReader reads nothing at all for an empty array (not even a zip chunk header).
    if (half && count === 0) return new Float32Array(0);
    const size = half ? 2 : valueSize;
    const need = count * size;
    const decode = (raw: Uint8Array): Float32Array => {
      if (!half) return decodeValues(raw, valueSize === 8 ? 'float64' : 'float32', 'little', count);
      const v = new DataView(raw.buffer, raw.byteOffset, raw.byteLength);
      const out = new Float32Array(count);
      for (let i = 0; i < count; i++) out[i] = halfToFloat(v.getUint16(2 * i, true));
      return out;
    };
    if (!zip) return decode(this.r.take(need, `${field} values`));
    const n = this.r.i64(`${field} zip chunk size`);
    if (n > 0) return inflate(this.r.take(n, `${field} zip data`), need, this.r.file, `${field} zip data`).then(decode);
    // A chunk that did not deflate smaller is stored as is, its size negated.
    if (-n !== need) {
      throw new GridError(this.r.file, `${field} zip chunk size`, 'stored chunk of the wrong size', `${need} bytes`, `${-n} bytes`);
    }
    return decode(this.r.take(need, `${field} values`));
  }

  /** InternalNode::readTopology for log2 dim 5 (upper) or 4 (lower). */
  async internal(x: number, y: number, z: number, log2: number): Promise<Internal> {
    const size = 2 ** (3 * log2);
    const what = log2 === 5 ? `upper node at ${x},${y},${z}` : `lower node at ${x},${y},${z}`;
    const childMask = this.mask(size / 8, `${what} child mask`);
    const valueMask = this.mask(size / 8, `${what} value mask`);
    const read = this.compressedValues(size, valueMask, what);
    const values = read instanceof Promise ? await read : read;
    const node: Internal = { x, y, z, log2, childMask, valueMask, values, children: [] };
    const childLog2 = log2 === 5 ? 7 : 3;
    const mask = (1 << log2) - 1;
    for (let b = 0; b < childMask.length; b++) {
      if (childMask[b] === 0) continue;
      for (let bit = 0; bit < 8; bit++) {
        if (!(childMask[b] & (1 << bit))) continue;
        const n = (b << 3) | bit;
        const cx = x + ((n >> (2 * log2)) << childLog2);
        const cy = y + (((n >> log2) & mask) << childLog2);
        const cz = z + ((n & mask) << childLog2);
        if (log2 === 5) node.children.push(await this.internal(cx, cy, cz, 4));
        else node.children.push({ x: cx, y: cy, z: cz, mask: this.mask(64, `leaf at ${cx},${cy},${cz} value mask`) });
      }
    }
    return node;
  }
}

/** Puts stored active values where the mask says, and the inactive values elsewhere. */
function expandInactive(stored: Float32Array, count: number, valueMask: Uint8Array, selection: Uint8Array | undefined,
  inactive0: number, inactive1: number): Float32Array {
  const out = new Float32Array(count);
  if (!selection && !sameFloat32(inactive0, 0)) out.fill(inactive0);
  for (let b = 0, t = 0; b < count >> 3; b++) {
    const m = valueMask[b];
    const sel = selection ? selection[b] : 0;
    if (m === 0 && !selection) continue;
    if (m === 0xff) {
      for (let bit = 0; bit < 8; bit++) out[(b << 3) | bit] = stored[t++];
      continue;
    }
    for (let bit = 0; bit < 8; bit++) {
      const i = (b << 3) | bit;
      if (m & (1 << bit)) out[i] = stored[t++];
      else out[i] = sel & (1 << bit) ? inactive1 : inactive0;
    }
  }
  return out;
}

/** Inflates one zlib stream to exactly `expected` bytes, stopping as soon as it would give more. */
async function inflate(src: Uint8Array, expected: number, file: string, field: string): Promise<Uint8Array> {
  if (expected > MAX_CHUNK) throw new GridError(file, field, 'zip chunk too large', `at most ${MAX_CHUNK} bytes`, `${expected} bytes`);
  let out: Uint8Array;
  try {
    out = await inflateCapped(src, 'deflate', expected);
  } catch (e) {
    if (!(e instanceof InflateError)) throw e;
    if (e.reason === 'unavailable') throw new GridError(file, field, 'zip needs DecompressionStream, which this environment lacks');
    if (e.reason === 'over') throw new GridError(file, field, 'zip data inflates to more than the node holds', `${expected} bytes`, `over ${expected} bytes`);
    throw new GridError(file, field, `corrupt or truncated zip data (${e.message})`,
      `${expected} bytes after inflating`, `${e.produced} bytes, then an error`);
  }
  if (out.length < expected) throw new GridError(file, field, 'truncated zip data', `${expected} bytes after inflating`, `${out.length} bytes`);
  return out;
}

// ---- the file --------------------------------------------------------------------------------

interface Descriptor {
  /** The grid's name (the unique name less any "\x1e" suffix). */
  name: string;
  uniqueName: string;
  type: string;
  half: boolean;
  parent: string;
  gridPos: number;
  endPos: number;
  usable: boolean;
}

const TREE_TYPES: Record<string, number> = { Tree_float_5_4_3: 4, Tree_double_5_4_3: 8 };

export async function parseOpenVdb(bytes: Uint8Array, name: string, options: VdbOptions = {}): Promise<Grid> {
  const r = new ByteReader(bytes, name);
  // Header.
  r.need(8, 'magic');
  const magicLo = r.u32('magic');
  const magicHi = r.u32('magic');
  if (magicLo !== MAGIC || magicHi !== 0) {
    const found = Array.from(bytes.subarray(0, 8), (b) => b.toString(16).padStart(2, '0')).join(' ');
    throw new GridError(name, 'magic', 'not an OpenVDB file', 'int64 0x56444220 (bytes 20 42 44 56 00 00 00 00)', found);
  }
  const version = r.u32('file version');
  if (version < MIN_VERSION || version > MAX_VERSION) {
    throw new GridError(name, 'file version', 'unsupported OpenVDB file version', `${MIN_VERSION} to ${MAX_VERSION}`, String(version));
  }
  const libMajor = r.u32('library version');
  const libMinor = r.u32('library version');
  const hasOffsets = r.u8('has grid offsets');
  if (hasOffsets === 0) {
    throw new GridError(name, 'has grid offsets', 'streams without grid offsets are not supported', '1 (a .vdb file)', '0');
  }
  const uuid = String.fromCharCode(...r.take(36, 'uuid'));
  const fileMeta = readMetaMap(r, 'file');
  const count = r.i32('grid count');
  // A descriptor takes at least three lengths and three positions.
  if (count < 0 || count * 36 > r.left()) {
    throw new GridError(name, 'grid count', 'bad grid count', `0 to ${Math.floor(r.left() / 36)}`, String(count));
  }
  if (count === 0) throw new GridError(name, 'grid count', 'the file holds no grids', 'at least 1', '0');

  // Grid descriptors: each is followed by its grid, which ends at its end position.
  const grids: Descriptor[] = [];
  for (let i = 0; i < count; i++) {
    const field = `grid descriptor ${i}`;
    const uniqueName = r.string(`${field} name`);
    let type = r.string(`${field} type`);
    const half = type.endsWith(HALF_SUFFIX);
    if (half) type = type.slice(0, -HALF_SUFFIX.length);
    const parent = r.string(`${field} instance parent`);
    const gridPos = r.i64(`${field} grid position`);
    const blockPos = r.i64(`${field} block position`);
    const endPos = r.i64(`${field} end position`);
    if (gridPos < r.pos || blockPos < gridPos || endPos < blockPos) {
      throw new GridError(name, `${field} positions`, 'grid positions out of order',
        `descriptor end (${r.pos}) <= grid <= block <= end`, `${gridPos}, ${blockPos}, ${endPos}`);
    }
    if (endPos > bytes.length) {
      throw new GridError(name, `${field} end position`, 'the grid ends past the end of the file (truncated?)',
        `at most ${bytes.length}`, String(endPos));
    }
    const sep = uniqueName.indexOf('\x1e');
    const gridName = sep >= 0 ? uniqueName.slice(0, sep) : uniqueName;
    grids.push({ name: gridName, uniqueName, type, half, parent, gridPos, endPos, usable: TREE_TYPES[type] !== undefined });
    r.pos = endPos;
  }

  const chosen = pickGrid(name, grids, options.grid, 'float grid (Tree_float_5_4_3 or Tree_double_5_4_3)',
    (g) => show(g.type + (g.half ? HALF_SUFFIX : '')));

  // The grid: compression, metadata, transform.
  const head = readGridHead(bytes, name, chosen);
  let treeSource = chosen;
  let treeHead = head;
  if (chosen.parent !== '') {
    // An instance shares its parent's tree (and reads it with the parent's compression).
    const parent = grids.find((g) => g.uniqueName === chosen.parent);
    if (!parent) {
      throw new GridError(name, 'instance parent', `grid ${show(chosen.name)} is an instance of a grid the file lacks`,
        `one of ${grids.map((g) => show(g.uniqueName)).join(', ')}`, show(chosen.parent));
    }
    if (parent.parent !== '' || parent.type !== chosen.type || parent.half !== chosen.half) {
      throw new GridError(name, 'instance parent', 'an instance must refer to a grid of its own type that is no instance',
        `${show(chosen.type)}, not an instance`, `${show(parent.type)}${parent.parent ? `, instance of ${show(parent.parent)}` : ''}`);
    }
    treeSource = parent;
    treeHead = readGridHead(bytes, name, parent);
  }

  const valueSize = TREE_TYPES[treeSource.type];
  const tr = treeHead.reader;
  tr.i32('buffer count');
  const background = valueSize === 8 ? Math.fround(tr.f64('background')) : tr.f32('background');
  const codec: Codec = {
    valueSize, half: treeSource.half, background,
    zip: (treeHead.compression & COMPRESS_ZIP) !== 0,
    maskCompressed: (treeHead.compression & COMPRESS_ACTIVE_MASK) !== 0,
  };
  const tree = new TreeReader(tr, codec);

  // Root: tiles, then children (upper nodes and everything below them).
  const numTiles = tr.u32('root tile count');
  const numChildren = tr.u32('root child count');
  const tileBytes = 13 + valueSize;
  if (numTiles * tileBytes > tr.left()) {
    throw new GridError(name, 'root tile count', 'more tiles than the bytes left hold', `at most ${Math.floor(tr.left() / tileBytes)}`, String(numTiles));
  }
  // An upper node takes two 4096-byte masks and a metadata byte at least.
  if (numChildren * (12 + 8193) > tr.left() - numTiles * tileBytes) {
    throw new GridError(name, 'root child count', 'more child nodes than the bytes left hold',
      `at most ${Math.floor((tr.left() - numTiles * tileBytes) / 8205)}`, String(numChildren));
  }
  const seen = new Set<string>();
  const origin = (field: string): [number, number, number] => {
    const c: [number, number, number] = [tr.i32(field), tr.i32(field), tr.i32(field)];
    if (c.some((v) => (v & 4095) !== 0)) {
      throw new GridError(name, field, 'root entry not on the 4096-voxel grid', 'multiples of 4096', c.join(','));
    }
    const key = c.join(',');
    if (seen.has(key)) throw new GridError(name, field, 'two root entries at the same place', 'distinct origins', key);
    seen.add(key);
    return c;
  };
  const tiles: RootTile[] = [];
  for (let i = 0; i < numTiles; i++) {
    const [x, y, z] = origin(`root tile ${i} origin`);
    const value = tree.value(`root tile ${i} value`);
    const active = tr.u8(`root tile ${i} active`) !== 0;
    tiles.push({ x, y, z, value, active });
  }
  const uppers: Internal[] = [];
  for (let i = 0; i < numChildren; i++) {
    const [x, y, z] = origin(`root child ${i} origin`);
    uppers.push(await tree.internal(x, y, z, 5));
  }

  // The active bounding box, from the topology alone, then the dense copy.
  const box = new ActiveBox();
  for (const t of tiles) if (t.active) box.addTile(t.x, t.y, t.z, ROOT_CHILD_LOG2);
  forEachNode(uppers, (n) => box.addNodeTiles(n.x, n.y, n.z, n.log2, n.log2 === 5 ? 7 : 3, n.valueMask, n.childMask),
    (leaf) => box.addLeaf(leaf.x, leaf.y, leaf.z, leaf.mask));
  if (box.empty()) throw new GridError(name, 'tree', `grid ${show(chosen.name)} has no active voxels`, 'at least one active voxel', '0');
  const fileMin = head.meta.get('file_bbox_min')?.ints;
  const fileMax = head.meta.get('file_bbox_max')?.ints;
  if (fileMin && fileMax) box.checkInside(name, 'file_bbox_min/max', fileMin, fileMax);
  const dense = new DenseBox(name, box, background);
  for (const t of tiles) dense.fillTile(t.x, t.y, t.z, ROOT_CHILD_LOG2, t.value);
  forEachNode(uppers, (n) => dense.fillNodeTiles(n.x, n.y, n.z, n.log2, n.log2 === 5 ? 7 : 3, n.childMask, (i) => n.values[i]),
    () => undefined);

  // Buffers: the leaves' values, root children in coordinate order.
  const sorted = uppers.slice().sort((a, b) => a.x - b.x || a.y - b.y || a.z - b.z);
  for (const upper of sorted) {
    for (const lower of upper.children as Internal[]) {
      for (const leaf of lower.children as Leaf[]) {
        const what = `leaf at ${leaf.x},${leaf.y},${leaf.z}`;
        tr.take(64, `${what} buffer value mask`);
        const read = tree.compressedValues(512, leaf.mask, what);
        dense.setLeaf(leaf.x, leaf.y, leaf.z, read instanceof Promise ? await read : read);
      }
    }
  }

  const names = grids.map((g) => g.name);
  const meta: Record<string, string> = {};
  for (const [k, v] of head.meta) meta[k] = v.text.length > 200 ? `${v.text.slice(0, 200)}...` : v.text;
  const units = head.meta.get('units') ?? head.meta.get('unit');
  Object.assign(meta, {
    format: 'openvdb',
    variable: chosen.name,
    variables: names.join(','),
    units: units?.type === 'string' && units.text !== '' ? units.text : 'density',
    gridType: chosen.type + (chosen.half ? HALF_SUFFIX : ''),
    encoding: treeSource.half ? 'half float' : valueSize === 8 ? 'double' : 'float',
    compression: compressionText(treeHead.compression),
    fileVersion: String(version),
    libraryVersion: `${libMajor}.${libMinor}`,
    uuid,
    transform: head.transform.type,
    voxelSize: head.transform.voxelSize.join(','),
    translation: head.transform.translation.join(','),
    bboxMin: box.min.join(','),
    bboxMax: box.max.join(','),
    activeVoxels: String(box.voxels),
    background: String(background),
  });
  if (chosen.parent !== '') meta.instanceOf = chosen.parent;
  const creator = fileMeta.get('creator');
  if (creator && meta.creator === undefined) meta.creator = creator.text;
  const valueType: ValueType = valueSize === 8 && !treeSource.half ? 'float64' : 'float32';
  return {
    dims: dense.dims,
    data: dense.data,
    valueType,
    spacing: head.transform.voxelSize,
    format: 'openvdb',
    name,
    meta,
  };
}

interface GridHead { reader: ByteReader; compression: number; meta: Map<string, MetaValue>; transform: Transform }

/** A grid's compression flags, metadata and transform; the reader is left at its topology. */
function readGridHead(bytes: Uint8Array, name: string, d: Descriptor): GridHead {
  const r = new ByteReader(bytes, name, d.gridPos, d.endPos);
  const compression = r.u32('grid compression');
  if (compression & COMPRESS_BLOSC) {
    throw new GridError(name, 'grid compression', `grid ${show(d.name)} is blosc-compressed; blosc is not supported`,
      'none, zip or active mask', compressionText(compression));
  }
  if (compression & ~(COMPRESS_ZIP | COMPRESS_ACTIVE_MASK)) {
    throw new GridError(name, 'grid compression', 'unknown compression flags', 'bits 0x1 (zip), 0x2 (active mask), 0x4 (blosc)', `0x${compression.toString(16)}`);
  }
  const meta = readMetaMap(r, `grid ${show(d.name)}`);
  const transform = readTransform(r);
  return { reader: r, compression, meta, transform };
}

function compressionText(c: number): string {
  const parts: string[] = [];
  if (c & COMPRESS_ZIP) parts.push('zip');
  if (c & COMPRESS_ACTIVE_MASK) parts.push('active mask');
  if (c & COMPRESS_BLOSC) parts.push('blosc');
  return parts.length ? parts.join(' + ') : 'none';
}

/** Visits every internal node (upper, then its lower nodes) and every leaf. */
function forEachNode(uppers: Internal[], onInternal: (n: Internal) => void, onLeaf: (l: Leaf) => void): void {
  for (const u of uppers) {
    onInternal(u);
    for (const lower of u.children as Internal[]) {
      onInternal(lower);
      for (const leaf of lower.children as Leaf[]) onLeaf(leaf);
    }
  }
}
