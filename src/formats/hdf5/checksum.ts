// Checksums HDF5 stores: Jenkins' lookup3 (hashlittle) on version-2 metadata (superblock 2/3,
// object header v2, B-tree v2, fractal heap, fixed and extensible arrays), as in H5checksum.c.
import { type Context, fail, hex } from './reader.js';

function rot(x: number, k: number): number {
  return ((x << k) | (x >>> (32 - k))) >>> 0;
}

/** lookup3 hashlittle of bytes[start, end) with initial value `init`. */
export function lookup3(bytes: Uint8Array, start: number, end: number, init = 0): number {
  let length = end - start;
  let a = (0xdeadbeef + length + init) >>> 0;
  let b = a;
  let c = a;
  let k = start;
  while (length > 12) {
    a = (a + bytes[k] + (bytes[k + 1] << 8) + (bytes[k + 2] << 16) + ((bytes[k + 3] << 24) >>> 0)) >>> 0;
    b = (b + bytes[k + 4] + (bytes[k + 5] << 8) + (bytes[k + 6] << 16) + ((bytes[k + 7] << 24) >>> 0)) >>> 0;
    c = (c + bytes[k + 8] + (bytes[k + 9] << 8) + (bytes[k + 10] << 16) + ((bytes[k + 11] << 24) >>> 0)) >>> 0;
    a = (a - c) >>> 0; a = (a ^ rot(c, 4)) >>> 0; c = (c + b) >>> 0;
    b = (b - a) >>> 0; b = (b ^ rot(a, 6)) >>> 0; a = (a + c) >>> 0;
    c = (c - b) >>> 0; c = (c ^ rot(b, 8)) >>> 0; b = (b + a) >>> 0;
    a = (a - c) >>> 0; a = (a ^ rot(c, 16)) >>> 0; c = (c + b) >>> 0;
    b = (b - a) >>> 0; b = (b ^ rot(a, 19)) >>> 0; a = (a + c) >>> 0;
    c = (c - b) >>> 0; c = (c ^ rot(b, 4)) >>> 0; b = (b + a) >>> 0;
    length -= 12;
    k += 12;
  }
  if (length === 0) return c;
  // The tail: up to 12 bytes, added little-endian into a, b, c (the switch fall-through).
  const add = (i: number): number => (i < length ? bytes[k + i] : 0);
  a = (a + add(0) + (add(1) << 8) + (add(2) << 16) + ((add(3) << 24) >>> 0)) >>> 0;
  b = (b + add(4) + (add(5) << 8) + (add(6) << 16) + ((add(7) << 24) >>> 0)) >>> 0;
  c = (c + add(8) + (add(9) << 8) + (add(10) << 16) + ((add(11) << 24) >>> 0)) >>> 0;
  c = (c ^ b) >>> 0; c = (c - rot(b, 14)) >>> 0;
  a = (a ^ c) >>> 0; a = (a - rot(c, 11)) >>> 0;
  b = (b ^ a) >>> 0; b = (b - rot(a, 25)) >>> 0;
  c = (c ^ b) >>> 0; c = (c - rot(b, 16)) >>> 0;
  a = (a ^ c) >>> 0; a = (a - rot(c, 4)) >>> 0;
  b = (b ^ a) >>> 0; b = (b - rot(a, 14)) >>> 0;
  c = (c ^ b) >>> 0; c = (c - rot(b, 24)) >>> 0;
  return c;
}

/**
 * Verifies the metadata checksum stored (little-endian) at absolute position `at`, computed
 * over bytes [start, at).
 */
export function verifyChecksum(ctx: Context, start: number, at: number, field: string): void {
  if (at + 4 > ctx.bytes.length || at < start) {
    fail(ctx, `${field} checksum`, 'structure is truncated', `4 checksum bytes at offset ${at}`, 'end of file');
  }
  if (ctx.verified.get(start) === at) return;
  const stored = ctx.view.getUint32(at, true);
  const computed = lookup3(ctx.bytes, start, at);
  if (stored !== computed) {
    fail(ctx, `${field} checksum`, 'checksum mismatch (corrupt file)', hex(computed), hex(stored));
  }
  ctx.verified.set(start, at);
}
