// Converts stored binary values of any reader-supported type to float32.
import type { ValueType } from './grid.js';

export type Endian = 'little' | 'big';

const BYTES: Record<ValueType, number> = {
  int8: 1, uint8: 1, int16: 2, uint16: 2, int32: 4, uint32: 4, float32: 4, float64: 8,
};

export function bytesPerValue(type: ValueType): number {
  return BYTES[type];
}

/** True on little-endian hosts (every browser and Node platform in practice). */
const HOST_LITTLE = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

type ArrayCtor = new (buffer: ArrayBuffer) => ArrayLike<number>;
const CTORS: Record<ValueType, ArrayCtor> = {
  int8: Int8Array, uint8: Uint8Array, int16: Int16Array, uint16: Uint16Array,
  int32: Int32Array, uint32: Uint32Array, float32: Float32Array, float64: Float64Array,
};

/**
 * Decodes `count` values of `type` from the start of `bytes` (the caller has checked the
 * length). Copies into an aligned buffer, swaps bytes in place when the file's order differs
 * from the host's, then lets typed-array `set` do the numeric conversion (no clamping).
 */
export function decodeValues(bytes: Uint8Array, type: ValueType, endian: Endian, count: number): Float32Array {
  const size = BYTES[type];
  const out = new Float32Array(count);
  if (type === 'float32' && (endian === 'little') === HOST_LITTLE) {
    new Uint8Array(out.buffer).set(bytes.subarray(0, count * 4));
    return out;
  }
  const copy = bytes.slice(0, count * size);
  if (size > 1 && (endian === 'little') !== HOST_LITTLE) swapBytes(copy, size);
  out.set(new CTORS[type](copy.buffer));
  return out;
}

function swapBytes(b: Uint8Array, size: number): void {
  for (let i = 0; i + size <= b.length; i += size) {
    for (let lo = i, hi = i + size - 1; lo < hi; lo++, hi--) {
      const t = b[lo];
      b[lo] = b[hi];
      b[hi] = t;
    }
  }
}

/** The bytes of float32 values in the given byte order. */
export function encodeValues(data: Float32Array, endian: Endian): Uint8Array {
  const bytes = new Uint8Array(data.length * 4);
  bytes.set(new Uint8Array(data.buffer, data.byteOffset, data.length * 4));
  if ((endian === 'little') !== HOST_LITTLE) swapBytes(bytes, 4);
  return bytes;
}
