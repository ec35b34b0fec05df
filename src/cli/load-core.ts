// Node side of the core loader: reads dist/cloudview.wasm next to the compiled modules.
import { readFile } from 'node:fs/promises';
import { instantiateCore } from '../core/wasm.js';
import { Core } from '../core/cloudview.js';

export const WASM_URL = new URL('../cloudview.wasm', import.meta.url);

export async function loadCore(): Promise<Core> {
  return new Core(await instantiateCore(await readFile(WASM_URL)));
}
