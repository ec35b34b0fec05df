// Fetches a remote grid with a size limit and progress; errors say what went wrong (CORS or
// network, HTTP status, too large) instead of a bare TypeError.

export const DEFAULT_FETCH_LIMIT = 512 * 1024 * 1024;

export async function fetchLimited(url: string, limit = DEFAULT_FETCH_LIMIT,
  onProgress?: (loaded: number, total: number | null) => void, signal?: AbortSignal): Promise<Uint8Array> {
  let response: Response;
  try {
    response = await fetch(url, { signal, credentials: 'omit' });
  } catch (e) {
    if ((e as Error).name === 'AbortError') throw e;
    throw new Error(`${url}: could not fetch (network error, or the server does not allow cross-origin requests (CORS))`);
  }
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status} ${response.statusText || ''}`.trim());
  const header = response.headers.get('content-length');
  const total = header !== null && /^\d+$/.test(header) ? Number(header) : null;
  if (total !== null && total > limit) throw new Error(`${url}: file too large (${total} bytes, limit ${limit})`);
  if (!response.body) return new Uint8Array(await response.arrayBuffer());
  const reader = response.body.getReader();
  const chunks: Uint8Array[] = [];
  let loaded = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    loaded += value.length;
    if (loaded > limit) {
      await reader.cancel();
      throw new Error(`${url}: file too large (over the ${limit}-byte limit)`);
    }
    chunks.push(value);
    onProgress?.(loaded, total);
  }
  const out = new Uint8Array(loaded);
  let offset = 0;
  for (const c of chunks) {
    out.set(c, offset);
    offset += c.length;
  }
  return out;
}
