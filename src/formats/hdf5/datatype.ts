// Datatype messages (format spec IV.A.2.d): the classes NetCDF-4 files use. Fixed-point
// (1, 2, 4, 8 bytes, signed or not, either byte order) and IEEE floating point (4, 8 bytes,
// either order) hold variable values; strings (fixed and variable-length), variable-length
// sequences and object references appear in attributes (units, DIMENSION_LIST). Other classes
// are recognised and described, so a variable of such a type is refused by name.
import { type Cursor, fail } from './reader.js';

export type Datatype =
  | { cls: 'int'; size: number; signed: boolean; big: boolean }
  | { cls: 'float'; size: number; big: boolean }
  | { cls: 'string'; size: number }
  | { cls: 'vlen-string'; size: number }
  | { cls: 'vlen'; size: number; base: Datatype }
  | { cls: 'reference'; size: number; kind: number }
  | { cls: 'other'; size: number; name: string };

const CLASS_NAMES = ['fixed-point', 'floating-point', 'time', 'string', 'bitfield', 'opaque', 'compound',
  'reference', 'enumerated', 'variable-length', 'array', 'complex'];

/** Deepest nesting of variable-length types followed (each level holds another datatype). */
const MAX_NESTING = 8;

export function parseDatatype(c: Cursor, depth = 0): Datatype {
  const classAndVersion = c.u8('class and version');
  const cls = classAndVersion & 0x0f;
  const version = classAndVersion >> 4;
  if (version < 1 || version > 5) fail(c.ctx, `${c.what} datatype version`, 'unsupported datatype version', '1..5', String(version));
  const bits0 = c.u8('class bit field');
  c.skip(2, 'class bit field');
  const size = c.u32('size');
  const name = CLASS_NAMES[cls] ?? `class ${cls}`;
  switch (cls) {
    case 0: { // fixed-point
      const offset = c.u16('bit offset');
      const precision = c.u16('bit precision');
      if (offset !== 0 || precision !== size * 8 || ![1, 2, 4, 8].includes(size)) {
        return { cls: 'other', size, name: `${size}-byte integer with ${precision} bits at offset ${offset}` };
      }
      return { cls: 'int', size, signed: (bits0 & 0x08) !== 0, big: (bits0 & 0x01) !== 0 };
    }
    case 1: { // floating-point
      const offset = c.u16('bit offset');
      const precision = c.u16('bit precision');
      const expLocation = c.u8('exponent location');
      const expSize = c.u8('exponent size');
      const mantLocation = c.u8('mantissa location');
      const mantSize = c.u8('mantissa size');
      const bias = c.u32('exponent bias');
      const order = (bits0 & 0x01) | ((bits0 >> 5) & 0x02);
      const ieee = (size === 4 && expLocation === 23 && expSize === 8 && mantSize === 23 && bias === 127)
        || (size === 8 && expLocation === 52 && expSize === 11 && mantSize === 52 && bias === 1023);
      if (!ieee || offset !== 0 || precision !== size * 8 || mantLocation !== 0 || order > 1) {
        return { cls: 'other', size, name: size === 2 ? '16-bit float' : order > 1 ? 'VAX-order float' : `${size}-byte non-IEEE float` };
      }
      return { cls: 'float', size, big: order === 1 };
    }
    case 3: // string
      return { cls: 'string', size };
    case 7: // reference: 0 object, 1 dataset region (versions 1-3); version 4 references are refused below
      if (version >= 4) return { cls: 'other', size, name: 'reference (HDF5 1.12 style)' };
      return { cls: 'reference', size, kind: bits0 & 0x0f };
    case 9: { // variable-length
      const kind = bits0 & 0x0f;
      if (depth >= MAX_NESTING) fail(c.ctx, `${c.what} datatype`, 'variable-length types nested too deeply', `at most ${MAX_NESTING}`, 'more');
      const base = parseDatatype(c, depth + 1);
      if (kind === 1) return { cls: 'vlen-string', size };
      return { cls: 'vlen', size, base };
    }
    default:
      return { cls: 'other', size, name };
  }
}

/** The NetCDF name of a type ("float", "short", "char", ...), as listNetcdf3 reports them. */
export function netcdfTypeName(t: Datatype): string {
  switch (t.cls) {
    case 'int':
      return ({ 1: t.signed ? 'byte' : 'ubyte', 2: t.signed ? 'short' : 'ushort', 4: t.signed ? 'int' : 'uint',
        8: t.signed ? 'int64' : 'uint64' } as Record<number, string>)[t.size];
    case 'float':
      return t.size === 4 ? 'float' : 'double';
    case 'string':
      return t.size === 1 ? 'char' : 'string';
    case 'vlen-string':
      return 'string';
    case 'vlen':
      return 'vlen';
    case 'reference':
      return 'reference';
    default:
      return t.name;
  }
}

/** A short description for messages ("big-endian 2-byte signed integer"). */
export function describeType(t: Datatype): string {
  switch (t.cls) {
    case 'int':
      return `${t.big ? 'big' : 'little'}-endian ${t.size}-byte ${t.signed ? 'signed' : 'unsigned'} integer`;
    case 'float':
      return `${t.big ? 'big' : 'little'}-endian ${t.size * 8}-bit float`;
    case 'string':
      return `${t.size}-byte string`;
    case 'vlen-string':
      return 'variable-length string';
    case 'vlen':
      return 'variable-length sequence';
    case 'reference':
      return 'reference';
    default:
      return t.name;
  }
}
