// The one grid type every reader returns, and the error every reader throws.

/** Value types a file can store; readers convert every value to float32. */
export type ValueType =
  | 'int8' | 'uint8' | 'int16' | 'uint16' | 'int32' | 'uint32' | 'float32' | 'float64';

export interface Grid {
  /** Voxel counts [nx, ny, nz]; value index i + nx*(j + ny*k) (x fastest). */
  dims: [number, number, number];
  /** Values as stored (converted to float32, not clamped), length nx*ny*nz. */
  data: Float32Array;
  /** The type the file stored the values in. */
  valueType: ValueType;
  /** Per-axis voxel spacing in the file's units; [1, 1, 1] when the file gives none. */
  spacing: [number, number, number];
  /**
   * Heights of the nz levels (file units, rising) when they are not evenly spaced (WRF eta
   * levels, LES stretched grids); spacing[2] is then their mean gap. resampleLevels() turns
   * such a grid into an evenly spaced one for shading and the texture.
   */
  levels?: number[];
  /** Reader that produced it: 'nrrd', 'raw', ... */
  format: string;
  /** File name, for messages. Always shown as text, never as HTML. */
  name: string;
  /** Header fields the reader kept (units, encoding, ...). */
  meta: Record<string, string>;
}

/**
 * A clear, structured error for bad input: which file, which field, what was expected and
 * what was found. Readers throw only this (never a bare TypeError or RangeError).
 */
export class GridError extends Error {
  readonly file: string;
  readonly field: string;
  readonly expected?: string;
  readonly found?: string;
  constructor(file: string, field: string, problem: string, expected?: string, found?: string) {
    const detail = expected !== undefined || found !== undefined
      ? ` (expected ${expected ?? '?'}, found ${found ?? '?'})`
      : '';
    super(`${file}: ${field}: ${problem}${detail}`);
    this.name = 'GridError';
    this.file = file;
    this.field = field;
    this.expected = expected;
    this.found = found;
  }
}

/** Largest grid a reader accepts (voxels); the wasm heap tops out at 4 GiB and shading needs 16 B/voxel. */
export const MAX_VOXELS = 2 ** 28;

/** Checks dims are positive integers whose product fits in memory; returns the voxel count. */
export function checkDims(file: string, field: string, dims: readonly number[]): number {
  if (dims.length !== 3) {
    throw new GridError(file, field, 'wrong number of dimensions', '3', String(dims.length));
  }
  let n = 1;
  for (const d of dims) {
    if (!Number.isSafeInteger(d) || d < 1) {
      throw new GridError(file, field, 'each size must be a positive integer', 'NX,NY,NZ >= 1', dims.join(','));
    }
    n *= d;
  }
  if (n > MAX_VOXELS) {
    throw new GridError(file, field, 'grid too large', `at most ${MAX_VOXELS} voxels`, `${dims.join('x')} = ${n}`);
  }
  return n;
}

export interface GridStats {
  min: number;
  max: number;
  mean: number;
  /** Fraction of voxels whose value is finite and > 0. */
  nonEmpty: number;
  /** Count of NaN or infinite values (excluded from min, max, mean). */
  nonFinite: number;
}

export function gridStats(data: Float32Array): GridStats {
  let min = Infinity, max = -Infinity, sum = 0, finite = 0, nonEmpty = 0;
  for (let i = 0; i < data.length; i++) {
    const v = data[i];
    if (!Number.isFinite(v)) continue;
    finite++;
    sum += v;
    if (v < min) min = v;
    if (v > max) max = v;
    if (v > 0) nonEmpty++;
  }
  return {
    min: finite ? min : NaN,
    max: finite ? max : NaN,
    mean: finite ? sum / finite : NaN,
    nonEmpty: data.length ? nonEmpty / data.length : 0,
    nonFinite: data.length - finite,
  };
}

/** Largest value of each integer type: integer grids are normalised densities (like UNORM textures). */
const INTEGER_MAX: Partial<Record<ValueType, number>> = { uint8: 255, uint16: 65535, int8: 127, int16: 32767 };

/**
 * The densities the shading models take: float grids as stored (the core clamps to [0, 1]),
 * 8- and 16-bit integer grids divided by their type's maximum, so that a uchar cloud (0..255)
 * spans 0..1 instead of clamping to an opaque block. A copy; the grid is unchanged.
 */
export function densityOf(grid: Pick<Grid, 'data' | 'valueType'>): Float32Array {
  const max = INTEGER_MAX[grid.valueType];
  if (max === undefined) return grid.data.slice();
  const out = new Float32Array(grid.data.length);
  const inv = 1 / max;
  for (let i = 0; i < out.length; i++) out[i] = grid.data[i] * inv;
  return out;
}

/** Inclusive voxel bounds [i0, j0, k0, i1, j1, k1]. */
export type VoxelBounds = [number, number, number, number, number, number];

/**
 * Inclusive voxel bounds of the filled voxels, or null when none is. Voxel idx (x fastest) is
 * values[stride * idx]; filled 'positive': finite and > 0 (a file's values), 'nonzero': anything
 * but 0 (texels: RG8 bytes or RG16F bits, where 0 in the first channel is density 0). The one
 * scan behind nonEmptyBox and the renderer's box to skip to (with core/voxel-size.ts worldBox).
 */
export function voxelBounds(values: ArrayLike<number>, dims: readonly [number, number, number], stride = 1,
  filled: 'positive' | 'nonzero' = 'positive'): VoxelBounds | null {
  const [nx, ny, nz] = dims;
  const nonzero = filled === 'nonzero';
  const lo = [nx, ny, nz], hi = [-1, -1, -1];
  for (let k = 0, idx = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++, idx++) {
        const v = values[stride * idx];
        if (v === 0 || (!nonzero && (!(v > 0) || v === Infinity))) continue;
        if (i < lo[0]) lo[0] = i;
        if (i > hi[0]) hi[0] = i;
        if (j < lo[1]) lo[1] = j;
        if (j > hi[1]) hi[1] = j;
        if (k < lo[2]) lo[2] = k;
        if (k > hi[2]) hi[2] = k;
      }
    }
  }
  return hi[0] < 0 ? null : [lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]];
}

/** Inclusive voxel bounds [i0, j0, k0, i1, j1, k1] of the values that are finite and > 0, or null. */
export function nonEmptyBox(data: Float32Array, dims: readonly [number, number, number]): VoxelBounds | null {
  return voxelBounds(data, dims);
}

/** The up axis a file's format implies: OpenVDB, NanoVDB and Mitsuba are y-up (and a sidecar's
 * up_axis says); NetCDF, Zarr, LES and the rest z-up. */
export function upAxisOf(format: string, meta: Record<string, string> = {}): 'y' | 'z' {
  const declared = (meta.up_axis ?? '').toLowerCase();
  if (declared === 'y' || declared === 'z') return declared;
  return format === 'openvdb' || format === 'nanovdb' || format === 'mitsuba-vol' ? 'y' : 'z';
}
