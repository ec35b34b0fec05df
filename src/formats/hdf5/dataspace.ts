// Dataspace messages (format spec IV.A.2.b), versions 1 and 2: scalar, null or simple
// (rank 1..32) with current and maximum sizes; H5S_UNLIMITED maximum sizes become -1.
import { type Cursor, fail } from './reader.js';

export interface Dataspace {
  kind: 'scalar' | 'simple' | 'null';
  dims: number[];
  /** Maximum sizes (-1: unlimited), or the current sizes when the file gives none. */
  maxDims: number[];
}

const MAX_RANK = 32;

export function parseDataspace(c: Cursor): Dataspace {
  const version = c.u8('version');
  if (version !== 1 && version !== 2) fail(c.ctx, `${c.what} version`, 'unsupported dataspace version', '1 or 2', String(version));
  const rank = c.u8('dimensionality');
  if (rank > MAX_RANK) fail(c.ctx, `${c.what} dimensionality`, 'too many dimensions', `at most ${MAX_RANK}`, String(rank));
  const flags = c.u8('flags');
  let kind: Dataspace['kind'] = rank === 0 ? 'scalar' : 'simple';
  if (version === 1) c.skip(5, 'reserved');
  else {
    const type = c.u8('type');
    if (type === 2) kind = 'null';
    else if (type > 2) fail(c.ctx, `${c.what} type`, 'unknown dataspace type', '0 (scalar), 1 (simple) or 2 (null)', String(type));
  }
  const dims: number[] = [];
  for (let d = 0; d < rank; d++) dims.push(c.length('dimension size'));
  let maxDims = dims.slice();
  if (flags & 0x01) {
    maxDims = [];
    for (let d = 0; d < rank; d++) {
      if (c.allOnes(c.ctx.lengthSize)) {
        c.skip(c.ctx.lengthSize, 'maximum dimension size');
        maxDims.push(-1);
      } else maxDims.push(c.length('maximum dimension size'));
    }
  }
  return { kind, dims, maxDims };
}

/** Number of elements (1 for scalar, 0 for null). */
export function elementCount(s: Dataspace): number {
  if (s.kind === 'null') return 0;
  let n = 1;
  for (const d of s.dims) n *= d;
  return n;
}
