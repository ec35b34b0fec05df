// Headerless raw grids: the caller supplies dims, value type and byte order (CLI --dims/--type/--endian).
import { type Grid, GridError, checkDims } from './grid.js';
import { type Endian, bytesPerValue, decodeValues } from './values.js';

export type RawType = 'float32' | 'uint8' | 'uint16';

export function parseRaw(bytes: Uint8Array, name: string, dims: [number, number, number], type: RawType,
  endian: Endian = 'little'): Grid {
  const count = checkDims(name, 'dims', dims);
  const size = bytesPerValue(type);
  if (size === undefined) throw new GridError(name, 'type', 'unsupported raw type', RAW_TYPES, String(type));
  if (endian !== 'little' && endian !== 'big') throw new GridError(name, 'endian', 'unknown byte order', 'little or big', String(endian));
  const need = count * size;
  // A raw file has no header to check, so its length is the only sign the dims are right.
  if (bytes.length < need) {
    throw new GridError(name, 'data', `truncated for ${dims.join('x')} ${type}`, `${need} bytes`, `${bytes.length} bytes`);
  }
  if (bytes.length > need) {
    throw new GridError(name, 'data', `file is longer than ${dims.join('x')} ${type}`, `${need} bytes`, `${bytes.length} bytes`);
  }
  return {
    dims: [dims[0], dims[1], dims[2]],
    data: decodeValues(bytes, type, endian, count),
    valueType: type,
    spacing: [1, 1, 1],
    format: 'raw',
    name,
    meta: size > 1 ? { endian } : {},
  };
}

const RAW_TYPES = 'float32, uint8 or uint16';
const TYPE_NAMES: Record<string, RawType> = {
  float32: 'float32', f32: 'float32', float: 'float32',
  uint8: 'uint8', u8: 'uint8',
  uint16: 'uint16', u16: 'uint16',
};

/** Parses a --dims value: three positive integers separated by commas or x ("126,86,154", "126x86x154"). */
export function parseDimsOption(s: string): [number, number, number] {
  const parts = s.trim().split(/\s*[,x×]\s*|\s+/i);
  if (parts.length !== 3 || parts.some((p) => !/^\d+$/.test(p))) {
    throw new GridError('command line', '--dims', 'bad grid size', 'NX,NY,NZ (three positive integers)', JSON.stringify(s));
  }
  const dims: [number, number, number] = [Number(parts[0]), Number(parts[1]), Number(parts[2])];
  checkDims('command line', '--dims', dims);
  return dims;
}

/** Parses a --type value for raw files. */
export function parseTypeOption(s: string): RawType {
  const t = TYPE_NAMES[s.trim().toLowerCase()];
  if (!t) throw new GridError('command line', '--type', 'unsupported raw type', RAW_TYPES, JSON.stringify(s));
  return t;
}
