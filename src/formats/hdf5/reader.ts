// Bounds-checked little-endian reads over an HDF5 file held in memory. Every structure in the
// file is read through a Cursor, so a truncated or corrupt file ends in a GridError naming the
// structure, never in a RangeError or an out-of-range typed-array read. 64-bit offsets and
// lengths are returned as numbers only when they are safe integers.
import { GridError } from '../grid.js';

/** The "undefined address" (all bits set) in any offset size. */
export const UNDEF = -1;

/** Structures visited per file before the reader gives up (a guard against crafted loops). */
const WORK_LIMIT = 5_000_000;

export interface Context {
  /** The whole file. */
  readonly bytes: Uint8Array;
  readonly view: DataView;
  /** File name, for messages. */
  readonly file: string;
  /** Absolute position of relative address 0 (the superblock's base address). */
  base: number;
  /** Size of offsets (addresses) and of lengths in bytes: 2, 4 or 8. */
  offsetSize: number;
  lengthSize: number;
  /** Counts structures read, against WORK_LIMIT. */
  work: number;
  /** Blocks whose checksum has been verified: absolute start -> absolute checksum position. */
  readonly verified: Map<number, number>;
}

export function newContext(bytes: Uint8Array, file: string): Context {
  return {
    bytes, view: new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength), file,
    base: 0, offsetSize: 8, lengthSize: 8, work: 0, verified: new Map(),
  };
}

/** Throws a GridError for this file. */
export function fail(ctx: Context, field: string, problem: string, expected?: string, found?: string): never {
  throw new GridError(ctx.file, field, problem, expected, found);
}

/** Counts one unit of work; throws once a file has needed an implausible amount of it. */
export function tick(ctx: Context, field: string, n = 1): void {
  ctx.work += n;
  if (ctx.work > WORK_LIMIT) {
    fail(ctx, field, 'too many structures to read (corrupt or cyclic file?)', `at most ${WORK_LIMIT}`, `more`);
  }
}

export function hex(n: number): string {
  return `0x${n.toString(16)}`;
}

/** Absolute position of a relative address, checked to lie inside the file with `need` bytes after it. */
export function absolute(ctx: Context, address: number, need: number, field: string): number {
  if (address === UNDEF) fail(ctx, field, 'undefined address', 'a defined address', 'the undefined address');
  const at = ctx.base + address;
  if (!Number.isSafeInteger(at) || at < 0 || need < 0 || at + need > ctx.bytes.length) {
    fail(ctx, field, 'address past the end of the file (truncated?)',
      `${need} bytes at or before byte ${ctx.bytes.length - need}`, `address ${address} (${hex(address)})`);
  }
  return at;
}

export class Cursor {
  pos: number;
  /** Absolute end (exclusive) of the structure being read. */
  readonly end: number;
  constructor(readonly ctx: Context, pos: number, end: number, readonly what: string) {
    this.pos = pos;
    this.end = Math.min(end, ctx.bytes.length);
  }

  /** A cursor over `length` bytes at relative address `address`. */
  static at(ctx: Context, address: number, length: number, what: string): Cursor {
    const at = absolute(ctx, address, length, what);
    return new Cursor(ctx, at, at + length, what);
  }

  /** A cursor over a message body or other byte range already in memory at absolute `pos`. */
  static over(ctx: Context, pos: number, length: number, what: string): Cursor {
    return new Cursor(ctx, pos, pos + length, what);
  }

  get left(): number {
    return this.end - this.pos;
  }

  need(n: number, field: string): void {
    if (!(n >= 0) || n > this.left) {
      fail(this.ctx, `${this.what} ${field}`, 'structure is truncated', `${n} more bytes at offset ${this.pos}`,
        `${Math.max(0, this.left)} bytes left in the ${this.what}`);
    }
  }

  skip(n: number, field: string): void {
    this.need(n, field);
    this.pos += n;
  }

  u8(field: string): number {
    this.need(1, field);
    return this.ctx.bytes[this.pos++];
  }

  u16(field: string): number {
    this.need(2, field);
    const v = this.ctx.view.getUint16(this.pos, true);
    this.pos += 2;
    return v;
  }

  u32(field: string): number {
    this.need(4, field);
    const v = this.ctx.view.getUint32(this.pos, true);
    this.pos += 4;
    return v;
  }

  /** An unsigned little-endian integer of `n` bytes (0..8), refused past 2^53. */
  uint(n: number, field: string): number {
    this.need(n, field);
    let v = 0;
    for (let i = n - 1; i >= 0; i--) {
      v = v * 256 + this.ctx.bytes[this.pos + i];
    }
    if (!Number.isSafeInteger(v)) {
      fail(this.ctx, `${this.what} ${field}`, 'value too large', '< 2^53', `${n}-byte value ${v}`);
    }
    this.pos += n;
    return v;
  }

  u64(field: string): number {
    return this.uint(8, field);
  }

  /** True when the next `n` bytes are all 0xff (an undefined address or an unlimited size). */
  allOnes(n: number): boolean {
    if (n > this.left) return false;
    for (let i = 0; i < n; i++) if (this.ctx.bytes[this.pos + i] !== 0xff) return false;
    return true;
  }

  /** A file address (relative), or UNDEF. */
  offset(field: string): number {
    const n = this.ctx.offsetSize;
    if (this.allOnes(n)) {
      this.pos += n;
      return UNDEF;
    }
    return this.uint(n, field);
  }

  /** A length field (size of lengths bytes). */
  length(field: string): number {
    return this.uint(this.ctx.lengthSize, field);
  }

  bytes(n: number, field: string): Uint8Array {
    this.need(n, field);
    const b = this.ctx.bytes.subarray(this.pos, this.pos + n);
    this.pos += n;
    return b;
  }

  /** Checks a 4-byte structure signature ("OHDR", "TREE", ...). */
  signature(sig: string, field = 'signature'): void {
    this.need(sig.length, field);
    let ok = true;
    for (let i = 0; i < sig.length; i++) if (this.ctx.bytes[this.pos + i] !== sig.charCodeAt(i)) ok = false;
    if (!ok) {
      const found = Array.from(this.ctx.bytes.subarray(this.pos, this.pos + sig.length),
        (b) => (b >= 0x20 && b < 0x7f ? String.fromCharCode(b) : `\\x${b.toString(16).padStart(2, '0')}`)).join('');
      fail(this.ctx, `${this.what} ${field}`, `not a ${this.what} (bad signature)`, JSON.stringify(sig), JSON.stringify(found));
    }
    this.pos += sig.length;
  }

  /** A null-terminated string of at most `max` bytes (the terminator is consumed when present). */
  cstring(max: number, field: string): string {
    const limit = Math.min(this.end, this.pos + max);
    let z = this.pos;
    while (z < limit && this.ctx.bytes[z] !== 0) z++;
    const s = decodeText(this.ctx.bytes.subarray(this.pos, z));
    if (z < limit) this.pos = z + 1;
    else if (limit >= this.end) {
      fail(this.ctx, `${this.what} ${field}`, 'string is not terminated', 'a NUL byte', `end of the ${this.what}`);
    } else this.pos = limit;
    return s;
  }
}

const UTF8 = new TextDecoder('utf-8');

export function decodeText(b: Uint8Array): string {
  return UTF8.decode(b);
}

/** Bytes needed for an unsigned value up to `max` (at least 1): H5VM_limit_enc_size. */
export function limitEncSize(max: number): number {
  return Math.floor(log2Floor(max) / 8) + 1;
}

/** floor(log2(n)) for n >= 1 (0 for n < 1). */
export function log2Floor(n: number): number {
  let b = 0;
  while (n >= 2) {
    n = Math.floor(n / 2);
    b++;
  }
  return b;
}

/** True for 1, 2, 4, 8, ... */
export function isPowerOfTwo(n: number): boolean {
  return Number.isSafeInteger(n) && n > 0 && 2 ** log2Floor(n) === n;
}
