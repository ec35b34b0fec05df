// The HDF5 superblock (format spec II.A), versions 0 and 1 (HDF5 1.6-era files: WRF, older
// netCDF-4) and 2 and 3 (HDF5 1.8+ with new-style groups; 'latest'). It sits at offset 0 or
// after a user block, at 512, 1024, 2048, ... bytes.
import { verifyChecksum } from './checksum.js';
import { type Context, Cursor, UNDEF, fail, hex } from './reader.js';

export const SIGNATURE = [0x89, 0x48, 0x44, 0x46, 0x0d, 0x0a, 0x1a, 0x0a];

export interface Superblock {
  version: number;
  /** Absolute position of the superblock. */
  at: number;
  /** Object header address of the root group (relative). */
  root: number;
  /** End-of-file address (absolute, as stored). */
  eof: number;
}

function signatureAt(bytes: Uint8Array, at: number): boolean {
  if (at + SIGNATURE.length > bytes.length) return false;
  for (let i = 0; i < SIGNATURE.length; i++) if (bytes[at + i] !== SIGNATURE[i]) return false;
  return true;
}

/** Absolute offset of the HDF5 signature (0, 512, 1024, 2048, ...), or -1 when there is none. */
export function findSignature(bytes: Uint8Array): number {
  if (signatureAt(bytes, 0)) return 0;
  for (let at = 512; at + SIGNATURE.length <= bytes.length; at *= 2) if (signatureAt(bytes, at)) return at;
  return -1;
}

function sizeField(ctx: Context, c: Cursor, field: string): number {
  const n = c.u8(field);
  if (n !== 2 && n !== 4 && n !== 8) fail(ctx, `superblock ${field}`, 'unsupported size', '2, 4 or 8', String(n));
  return n;
}

/** Reads the superblock and sets the context's base address and offset/length sizes. */
export function readSuperblock(ctx: Context): Superblock {
  const at = findSignature(ctx.bytes);
  if (at < 0) {
    const found = Array.from(ctx.bytes.subarray(0, 8), (b) => b.toString(16).padStart(2, '0')).join(' ');
    fail(ctx, 'magic', 'not an HDF5 (NetCDF-4) file', '89 48 44 46 0d 0a 1a 0a ("\\x89HDF\\r\\n\\x1a\\n") at offset 0, 512, 1024, ...',
      found ? `bytes ${found}` : 'an empty file');
  }
  const c = new Cursor(ctx, at + 8, ctx.bytes.length, 'superblock');
  const version = c.u8('version');
  let root: number;
  let eof: number;
  if (version === 0 || version === 1) {
    c.skip(4, 'versions'); // free-space, root group symbol table, reserved, shared header message
    ctx.offsetSize = sizeField(ctx, c, 'size of offsets');
    ctx.lengthSize = sizeField(ctx, c, 'size of lengths');
    c.skip(1, 'reserved');
    const leafK = c.u16('group leaf node K');
    const internalK = c.u16('group internal node K');
    if (leafK === 0 || internalK === 0) {
      fail(ctx, 'superblock group node K', 'must be positive', '>= 1', `${leafK}, ${internalK}`);
    }
    c.u32('file consistency flags');
    if (version === 1) c.skip(4, 'indexed storage internal node K');
    c.offset('base address');
    c.offset('free-space info address');
    eof = c.offset('end of file address');
    c.offset('driver information block address');
    // Root group symbol table entry: link name offset, object header address, cache type, ...
    c.offset('root link name offset');
    root = c.offset('root group object header address');
    c.skip(4 + 4 + 16, 'root group symbol table entry');
  } else if (version === 2 || version === 3) {
    ctx.offsetSize = sizeField(ctx, c, 'size of offsets');
    ctx.lengthSize = sizeField(ctx, c, 'size of lengths');
    c.u8('file consistency flags');
    c.offset('base address');
    c.offset('superblock extension address');
    eof = c.offset('end of file address');
    root = c.offset('root group object header address');
    verifyChecksum(ctx, at, c.pos, 'superblock');
  } else {
    fail(ctx, 'superblock version', 'unsupported superblock version', '0, 1, 2 or 3', String(version));
  }
  // Like the HDF5 library, take the superblock's own position as the base address (the stored
  // one is normally equal to it; it differs only in files whose user block was changed later).
  ctx.base = at;
  if (root === UNDEF) fail(ctx, 'superblock root group address', 'undefined root group', 'an address', 'undefined');
  // The stored end-of-file address is absolute; HDF5 itself refuses a file shorter than it
  // ("truncated file").
  if (eof === UNDEF || eof > ctx.bytes.length) {
    fail(ctx, 'superblock end of file address', 'file is truncated (shorter than the superblock says)',
      `${eof === UNDEF ? '?' : eof} bytes`, `${ctx.bytes.length} bytes`);
  }
  if (at + root >= eof) fail(ctx, 'superblock root group address', 'root group past the end of file', `< ${eof - at}`, hex(root));
  return { version, at, root, eof };
}
