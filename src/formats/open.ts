// Picks the reader for a grid file. Each reader says whether it claims the file (magic bytes
// first, then the name's extension); add new formats to READERS.
import { type Grid, GridError } from './grid.js';
import { parseMitsubaVol } from './mitsuba.js';
import { parseNetcdf3 } from './netcdf3.js';
import { parseNrrd } from './nrrd.js';
import { parseRaw, parseTypeOption } from './raw.js';

export interface OpenOptions {
  /** Voxel counts for headerless raw files. */
  dims?: [number, number, number];
  /** Value type for raw files: float32, uint8 or uint16 (or f32, u8, u16). */
  type?: string;
  endian?: 'little' | 'big';
  /** NetCDF: the variable to read (default: QCLOUD, CLDFRA, ... or the first 3-D one). */
  variable?: string;
  /** NetCDF: the record (time) index, default 0. */
  time?: number;
}

interface Reader {
  /** Shown in the "unrecognized file" message. */
  describe: string;
  claims(bytes: Uint8Array, ext: string, options: OpenOptions): boolean;
  open(bytes: Uint8Array, name: string, options: OpenOptions): Grid | Promise<Grid>;
}

const READERS: Reader[] = [
  {
    describe: 'NRRD (.nrrd, .nhdr)',
    // By extension too, so a .nrrd file with a bad magic gets the NRRD reader's message.
    claims: (bytes, ext) => startsWith(bytes, 'NRRD') || ext === '.nrrd' || ext === '.nhdr',
    open: (bytes, name) => parseNrrd(bytes, name),
  },
  {
    describe: 'Mitsuba grid volume (.vol)',
    // Magic "VOL" (unless raw --dims were given), or the extension so a bad magic gets this reader's message.
    claims: (bytes, ext, options) => ext === '.vol' || (startsWith(bytes, 'VOL') && options.dims === undefined),
    open: (bytes, name) => parseMitsubaVol(bytes, name),
  },
  {
    describe: 'NetCDF-3 (.nc, classic, 64-bit offset or CDF-5)',
    // Magic "CDF", or the extension so a bad magic (or a NetCDF-4 file) gets this reader's message.
    claims: (bytes, ext) => startsWith(bytes, 'CDF') || ext === '.nc' || ext === '.nc3' || ext === '.cdf',
    open: (bytes, name, options) => parseNetcdf3(bytes, name, { variable: options.variable, time: options.time }),
  },
  {
    describe: 'raw (with --dims NX,NY,NZ and --type float32|uint8|uint16)',
    claims: (_bytes, ext, options) => options.dims !== undefined || ext === '.raw',
    open: openRaw,
  },
];

export async function openGrid(bytes: Uint8Array, name: string, options: OpenOptions = {}): Promise<Grid> {
  const ext = extension(name);
  const reader = READERS.find((r) => r.claims(bytes, ext, options));
  if (!reader) {
    throw new GridError(name, 'format', 'unrecognized grid file', READERS.map((r) => r.describe).join(' or '),
      ext ? `extension ${JSON.stringify(ext)}` : 'no known magic or extension');
  }
  return reader.open(bytes, name, options);
}

function openRaw(bytes: Uint8Array, name: string, options: OpenOptions): Grid {
  if (!options.dims || options.type === undefined) {
    throw new GridError(name, 'format', 'raw files need --dims NX,NY,NZ and --type float32|uint8|uint16',
      '--dims and --type', options.dims ? '--dims only' : options.type !== undefined ? '--type only' : 'neither');
  }
  return parseRaw(bytes, name, options.dims, parseTypeOption(options.type), options.endian ?? 'little');
}

function startsWith(bytes: Uint8Array, magic: string): boolean {
  if (bytes.length < magic.length) return false;
  for (let i = 0; i < magic.length; i++) if (bytes[i] !== magic.charCodeAt(i)) return false;
  return true;
}

/** Lower-case extension with the dot ("" when none). */
function extension(name: string): string {
  const base = name.slice(Math.max(name.lastIndexOf('/'), name.lastIndexOf('\\')) + 1);
  const dot = base.lastIndexOf('.');
  return dot > 0 ? base.slice(dot).toLowerCase() : '';
}
