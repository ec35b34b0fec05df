// Reads an HTTP response body with a size cap, chunk by chunk, so a response larger than the
// cap is never held in full (the page's remote `src` and the Zarr HTTP store both use it).

/**
 * The body's bytes, or null when it passes `cap` (the stream is then cancelled). onProgress
 * gets the bytes read so far after each chunk.
 */
export async function readBodyCapped(response: Response, cap: number,
  onProgress?: (loaded: number) => void): Promise<Uint8Array | null> {
  if (!response.body) {
    const b = new Uint8Array(await response.arrayBuffer());
    return b.length > cap ? null : b;
  }
  const reader = response.body.getReader();
  const chunks: Uint8Array[] = [];
  let loaded = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    loaded += value.length;
    if (loaded > cap) {
      await reader.cancel().catch(() => undefined);
      return null;
    }
    chunks.push(value);
    onProgress?.(loaded);
  }
  if (chunks.length === 1) return chunks[0];
  const out = new Uint8Array(loaded);
  let offset = 0;
  for (const c of chunks) {
    out.set(c, offset);
    offset += c.length;
  }
  return out;
}
