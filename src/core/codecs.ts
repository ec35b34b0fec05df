// The core's decoders for the readers: Zstandard frames, raw LZ4 blocks, Blosc 1 chunks, and
// sequences of such blocks with an optional bit unshuffle (HDF5's lz4 and bitshuffle filters),
// over the exports of cloudview.wasm (wasm/zstd.h, lz4.h, blosc.h). Every call decodes to
// exactly the size the caller expects: the input is copied into the wasm heap, the size the
// data declares (zstd content size, Blosc nbytes) is checked against it before any memory is
// taken for the output, and the output is copied out. Heap is taken with cv_sbrk and given
// back afterwards, last in first out, as Core does. Failures are CodecErrors naming the codec
// and the decoder's own error name (cv_*_error_name).
import { readCString, type CoreExports } from './wasm.js';

export type CodecName = 'zstd' | 'lz4' | 'blosc';

/** A decoding failure: the codec, what went wrong, and what was expected and found. */
export class CodecError extends Error {
  constructor(readonly codec: string, readonly problem: string, readonly expected?: string, readonly found?: string) {
    super(`${codec}: ${problem}${expected !== undefined || found !== undefined ? ` (expected ${expected ?? '?'}, found ${found ?? '?'})` : ''}`);
    this.name = 'CodecError';
  }
}

/** One block of a block sequence: input bytes [at, at + length) decode to `size` bytes. */
export interface Block {
  /** raw: the bytes are stored as they are. */
  codec: 'zstd' | 'lz4' | 'raw';
  at: number;
  length: number;
  size: number;
  /** Element size: the decoded block is bit-shuffled (bitshuffle's layout) and is unshuffled. */
  bitshuffle?: number;
}

/** Largest output of one call (bytes); readers refuse larger chunks before they get here. */
export const MAX_DECODED_BYTES = 2 ** 31;

const align = (n: number) => (n + 15) & ~15;

export class Codecs {
  constructor(readonly exports: CoreExports) {}

  /**
   * Decodes concatenated Zstandard frames to exactly `size` bytes, or, with exact false, to at
   * most `size` bytes (what the frames hold).
   */
  zstd(src: Uint8Array, size: number, exact = true): Uint8Array {
    checkSize('zstd', size);
    const x = this.exports;
    return this.withInput(src, (pIn) => {
      const declared = x.cv_zstd_frame_content_size(pIn, src.length);
      if (declared < -1n) throw this.failure('zstd', declared);
      if (declared >= 0n) declaredSize('zstd', 'frame', declared, size, exact);
      const cap = declared >= 0n ? Number(declared) : size;
      const work = x.cv_zstd_work_bytes();
      return this.withHeap(align(cap) + work, (pOut) => {
        const r = x.cv_zstd_decompress(pIn, src.length, pOut, cap, pOut + align(cap), work);
        return this.output('zstd', r, pOut, exact || declared >= 0n ? cap : -1);
      });
    });
  }

  /** Decodes one raw LZ4 block (all of `src`) to exactly `size` bytes. */
  lz4(src: Uint8Array, size: number): Uint8Array {
    checkSize('lz4', size);
    return this.withInput(src, (pIn) => this.withHeap(align(size), (pOut) =>
      this.output('lz4', this.exports.cv_lz4_block_decompress(pIn, src.length, pOut, size), pOut, size)));
  }

  /**
   * Decodes a Blosc 1 chunk to exactly `size` bytes, or, with exact false, to at most `size`
   * (its header's nbytes is checked first, before memory is taken for the output).
   */
  blosc(src: Uint8Array, size: number, exact = true): Uint8Array {
    checkSize('blosc', size);
    const x = this.exports;
    return this.withInput(src, (pIn) => {
      const nbytes = x.cv_blosc_nbytes(pIn, src.length);
      if (nbytes < 0n) throw this.failure('blosc', nbytes);
      declaredSize('blosc', 'chunk header', nbytes, size, exact);
      const n = Number(nbytes);
      const work = x.cv_blosc_work_bytes(pIn, src.length);
      return this.withHeap(align(n) + work, (pOut) => {
        const r = x.cv_blosc_decompress(pIn, src.length, pOut, n, pOut + align(n), work);
        return this.output('blosc', r, pOut, n);
      });
    });
  }

  /**
   * Decodes a sequence of blocks, each to its `size`, one after the other into `size` bytes in
   * all. `codec` names the container in messages ("lz4", "bitshuffle"). The plan is checked
   * against the input and the total before any memory is taken for the output.
   */
  blocks(codec: string, src: Uint8Array, size: number, blocks: readonly Block[]): Uint8Array {
    checkSize(codec, size);
    let total = 0;
    let scratch = 0;
    let zstd = false;
    for (const [i, b] of blocks.entries()) {
      if (!(b.at >= 0 && b.length >= 0 && b.at + b.length <= src.length)) {
        throw new CodecError(codec, `block ${i} lies outside the data (truncated?)`, `at most ${src.length} bytes`,
          `bytes ${b.at} to ${b.at + b.length}`);
      }
      if (b.codec === 'raw' && b.length !== b.size) {
        throw new CodecError(codec, `stored block ${i} has the wrong length`, `${b.size} bytes`, `${b.length} bytes`);
      }
      total += b.size;
      if (b.bitshuffle && b.codec !== 'raw') scratch = Math.max(scratch, b.size);
      if (b.codec === 'zstd') zstd = true;
    }
    if (total !== size) throw new CodecError(codec, 'blocks add up to the wrong size', `${size} bytes`, `${total} bytes`);
    const x = this.exports;
    const zwork = zstd ? x.cv_zstd_work_bytes() : 0;
    return this.withInput(src, (pIn) => this.withHeap(align(size) + align(scratch) + zwork, (pOut) => {
      const pTmp = pOut + align(size);
      const pWork = pTmp + align(scratch);
      let at = pOut;
      for (const [i, b] of blocks.entries()) {
        const into = b.bitshuffle && b.codec !== 'raw' ? pTmp : at;
        if (b.codec !== 'raw') {
          const r = b.codec === 'lz4'
            ? x.cv_lz4_block_decompress(pIn + b.at, b.length, into, b.size)
            : x.cv_zstd_decompress(pIn + b.at, b.length, into, b.size, pWork, zwork);
          if (r < 0n) throw this.failure(b.codec, r, `${codec} block ${i}`);
          if (r !== BigInt(b.size)) {
            throw new CodecError(b.codec, `${codec} block ${i} decoded to the wrong size`, `${b.size} bytes`, `${r} bytes`);
          }
        }
        const from = b.codec === 'raw' ? pIn + b.at : into;
        if (b.bitshuffle) {
          if (x.cv_bitunshuffle(from, at, b.size, b.bitshuffle) !== 0) {
            throw new CodecError(codec, `block ${i}: bad element size for the bit unshuffle`, 'at least 1', String(b.bitshuffle));
          }
        } else if (from !== at) {
          this.u8(at, b.size).set(this.u8(from, b.size));
        }
        at += b.size;
      }
      return this.u8(pOut, size).slice();
    }));
  }

  // ---- heap -----------------------------------------------------------------------------------

  /** Runs fn with `bytes` of wasm heap; the heap is given back afterwards, even on throw. */
  private withHeap<T>(bytes: number, fn: (ptr: number) => T): T {
    const x = this.exports;
    const base = x.cv_sbrk(0);
    const ptr = x.cv_sbrk(bytes);
    if (ptr === -1) throw new CodecError('wasm', `out of memory: could not take ${bytes} bytes`);
    try {
      return fn(ptr >>> 0);
    } finally {
      x.cv_sbrk(base - x.cv_sbrk(0));
    }
  }

  /** withHeap holding a copy of src. */
  private withInput<T>(src: Uint8Array, fn: (ptr: number) => T): T {
    return this.withHeap(align(src.length), (p) => {
      this.u8(p, src.length).set(src);
      return fn(p);
    });
  }

  private u8(ptr: number, n: number): Uint8Array {
    return new Uint8Array(this.exports.memory.buffer, ptr >>> 0, n);
  }

  /** The decoded bytes, once the decoder's result says it wrote exactly `size` (any size for -1). */
  private output(codec: CodecName, r: bigint, ptr: number, size: number): Uint8Array {
    if (r < 0n) throw this.failure(codec, r);
    if (size >= 0 && r !== BigInt(size)) throw new CodecError(codec, 'decoded to the wrong size', `${size} bytes`, `${r} bytes`);
    return this.u8(ptr, Number(r)).slice();
  }

  /** A CodecError carrying the decoder's name for an error code. */
  private failure(codec: CodecName, code: bigint, where?: string): CodecError {
    const x = this.exports;
    const ptr = codec === 'zstd' ? x.cv_zstd_error_name(code) : codec === 'lz4' ? x.cv_lz4_error_name(code) : x.cv_blosc_error_name(code);
    const name = readCString(x.memory, ptr, 200).replace(/^[a-z0-9]+: /, '');
    return new CodecError(codec, `${where ? `${where}: ` : ''}${name} (decoder error ${code})`);
  }
}

function checkSize(codec: string, size: number): void {
  if (!Number.isSafeInteger(size) || size < 0 || size > MAX_DECODED_BYTES) {
    throw new CodecError(codec, 'output size out of range', `0 to ${MAX_DECODED_BYTES} bytes`, String(size));
  }
}

/**
 * Refuses data declaring another size than the caller expects (more than it, when not exact),
 * before the output is allocated.
 */
function declaredSize(codec: CodecName, what: string, declared: bigint, size: number, exact = true): void {
  const more = declared > BigInt(size);
  if (declared === BigInt(size) || (!exact && !more)) return;
  throw new CodecError(codec, `${what} declares ${more ? 'more' : 'fewer'} bytes than the chunk holds${more ? ' (refused before decoding)' : ''}`,
    `${exact ? '' : 'at most '}${size} bytes`, `${declared} bytes`);
}
