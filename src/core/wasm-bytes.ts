// Where cloudview.wasm is, for code that loads it itself (the CLI's loadCore, the readers'
// decoders): one place for the location. Compiled modules in Node live one folder below it
// (dist/core/*.js, dist/cloudview.wasm); the page's bundles are served next to it
// (dist/public/worker.js, dist/public/cloudview.wasm), and so are the npm package's entries
// (dist/public/index.js, readers.js and their chunks: in Node they too find dist/cloudview.wasm
// one folder up). Which one applies is told by the module's own URL: file: in Node, http(s): in
// the page. A host page that bundles the package makes its own bundle "this module": its folder
// then needs cloudview.wasm (README, "Embedding").

/** The URL of cloudview.wasm as seen from this module (or from the bundle it was built into). */
export function coreWasmUrl(): URL {
  const here = new URL(import.meta.url);
  return new URL(here.protocol === 'file:' ? '../cloudview.wasm' : './cloudview.wasm', here);
}

/** The bytes of cloudview.wasm: read from disk in Node, fetched in the page. */
export async function coreWasmBytes(): Promise<Uint8Array<ArrayBuffer>> {
  const url = coreWasmUrl();
  if (url.protocol === 'file:') {
    // A computed specifier, so that the page's bundler leaves this Node-only import alone.
    const fsName = 'node:fs/promises';
    const fs = (await import(fsName)) as { readFile(u: URL): Promise<Uint8Array> };
    const b = await fs.readFile(url);
    return new Uint8Array(b.buffer as ArrayBuffer, b.byteOffset, b.byteLength);
  }
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url.href}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}
