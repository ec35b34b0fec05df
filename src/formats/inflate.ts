// One inflater for every reader (NRRD gzip, Zarr zlib/gzip chunks, OpenVDB zip, HDF5 deflate):
// the platform's DecompressionStream, fed in slices, stopped as soon as the output passes a cap
// so a small crafted stream never inflates in full. Readers turn an InflateError into their
// own GridError (file, field, expected vs found).

/** Input fed to the inflater at a time (bounds the work done past a too-large output). */
const INFLATE_SLICE = 65536;

export class InflateError extends Error {
  /** unavailable: no DecompressionStream; over: more than `cap` bytes; corrupt: the stream failed. */
  readonly reason: 'unavailable' | 'over' | 'corrupt';
  /** Bytes produced before the failure. */
  readonly produced: number;
  constructor(reason: InflateError['reason'], produced: number, message: string) {
    super(message);
    this.name = 'InflateError';
    this.reason = reason;
    this.produced = produced;
  }
}

/**
 * Inflates zlib ('deflate') or gzip data to at most `cap` bytes and returns what it gave (the
 * caller checks for a short result). Throws InflateError when the environment has no
 * DecompressionStream, the output would pass `cap`, or the stream is corrupt or cut.
 */
export async function inflateCapped(src: Uint8Array, format: 'deflate' | 'gzip', cap: number): Promise<Uint8Array> {
  if (typeof DecompressionStream !== 'function') throw new InflateError('unavailable', 0, 'no DecompressionStream');
  const ds = new DecompressionStream(format);
  const writer = ds.writable.getWriter();
  void (async () => {
    try {
      // Copies: the caller's (possibly shared) buffer is never handed to the stream.
      for (let i = 0; i < src.length; i += INFLATE_SLICE) await writer.write(src.slice(i, i + INFLATE_SLICE));
      await writer.close();
    } catch {
      // The readable side reports the error.
    }
  })();
  const reader = ds.readable.getReader();
  const parts: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    let step: ReadableStreamReadResult<Uint8Array>;
    try {
      step = await reader.read();
    } catch (e) {
      writer.abort().catch(() => undefined);
      throw new InflateError('corrupt', total, e instanceof Error ? e.message : String(e));
    }
    if (step.done) break;
    if (total + step.value.length > cap) {
      reader.cancel().catch(() => undefined);
      writer.abort().catch(() => undefined);
      throw new InflateError('over', total, `more than ${cap} bytes`);
    }
    parts.push(step.value);
    total += step.value.length;
  }
  if (parts.length === 1) return parts[0];
  const out = new Uint8Array(total);
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}
