// Reads a grid file for the CLI: size-checked read from disk, then the shared readers.
import { readFile, stat } from 'node:fs/promises';
import { basename } from 'node:path';
import { openGrid } from '../formats/open.js';
import { parseDimsOption, parseTypeOption } from '../formats/raw.js';
import type { Grid } from '../formats/grid.js';
import { flagString, type ParsedArgs, UsageError } from './args.js';

/** Largest file the CLI reads into memory (the wasm heap is 4 GiB at most). */
const MAX_FILE_BYTES = 2 ** 31;

export const INPUT_FLAGS = ['--dims', '--type', '--endian', '--var', '--time'] as const;

export async function readGrid(args: ParsedArgs): Promise<Grid> {
  const file = args.positional[0];
  if (!file) throw new UsageError('missing FILE');
  if (args.positional.length > 1) throw new UsageError(`unexpected argument "${args.positional[1]}"`);
  let size: number;
  try {
    const st = await stat(file);
    if (!st.isFile()) throw new Error('not a regular file');
    size = st.size;
  } catch (e) {
    throw new Error(`${file}: cannot read: ${(e as Error).message}`);
  }
  if (size > MAX_FILE_BYTES) throw new Error(`${file}: file too large (${size} bytes, limit ${MAX_FILE_BYTES})`);
  const bytes = new Uint8Array(await readFile(file));
  const dims = flagString(args, '--dims');
  const type = flagString(args, '--type');
  const endian = flagString(args, '--endian');
  if (endian !== undefined && endian !== 'little' && endian !== 'big') {
    throw new UsageError(`--endian must be little or big, found "${endian}"`);
  }
  if (type !== undefined && dims === undefined) throw new UsageError('--type needs --dims NX,NY,NZ');
  const variable = flagString(args, '--var');
  const timeText = flagString(args, '--time');
  const time = timeText === undefined ? undefined : Number(timeText);
  if (time !== undefined && !(Number.isInteger(time) && time >= 0)) throw new UsageError(`--time must be a 0-based integer, found "${timeText}"`);
  return openGrid(bytes, basename(file), {
    dims: dims !== undefined ? parseDimsOption(dims) : undefined,
    type: type !== undefined ? parseTypeOption(type) : undefined,
    endian: endian as 'little' | 'big' | undefined,
    variable,
    time,
  });
}
