// The shading worker: parses files and runs the wasm core off the main thread. It keeps the
// loaded grid and the last transfer function's densities, so a light move re-shades only.
import { instantiateCore } from '../core/wasm.js';
import { Core } from '../core/cloudview.js';
import { openGrid } from '../formats/open.js';
import { gridStats } from '../formats/grid.js';
import { proceduralCloud } from '../formats/procedural.js';
import { parseTypeOption } from '../formats/raw.js';
import { applyTransfer, formatTransfer, histogram } from './transfer.js';
import { packRG8, packRG16F } from '../render/volume-texture.js';
import { downsample2 } from './downsample.js';
import { shadeModel } from '../core/models.js';
import type { FromWorker, ToWorker } from './protocol.js';

let corePromise: Promise<Core> | null = null;
function core(): Promise<Core> {
  corePromise ??= fetch(new URL('./cloudview.wasm', import.meta.url))
    .then((r) => {
      if (!r.ok) throw new Error(`cloudview.wasm: HTTP ${r.status}`);
      return r.arrayBuffer();
    })
    .then((b) => instantiateCore(b))
    .then((x) => new Core(x));
  return corePromise;
}

interface Loaded { dims: [number, number, number]; data: Float32Array }
let grid: Loaded | null = null;
let cache: { tf: string; full: Float32Array; half: { dims: [number, number, number]; data: Float32Array } | null;
  fullBricks?: Uint8Array; halfBricks?: Uint8Array } | null = null;

const post = (m: FromWorker, transfer: Transferable[] = []) => (self as unknown as Worker).postMessage(m, transfer);

async function load(msg: Extract<ToWorker, { type: 'load' }>): Promise<void> {
  const t0 = performance.now();
  const s = msg.source;
  let g: { dims: [number, number, number]; data: Float32Array; name: string; format: string;
    spacing: [number, number, number]; valueType: string; meta: Record<string, string> };
  if (s.kind === 'procedural') {
    g = { dims: s.dims, data: proceduralCloud(...s.dims, s.seed), name: `procedural ${s.dims.join('x')}`,
      format: 'procedural', spacing: [1, 1, 1], valueType: 'float32', meta: {} };
  } else if (s.kind === 'grid') {
    g = { dims: s.dims, data: s.data, name: s.name, format: 'array', spacing: [1, 1, 1], valueType: 'float32', meta: {} };
  } else {
    g = await openGrid(s.bytes, s.name, { dims: s.dims, type: s.type !== undefined ? parseTypeOption(s.type) : undefined });
  }
  const st = gridStats(g.data);
  grid = { dims: g.dims, data: g.data };
  cache = null;
  post({ type: 'loaded', id: msg.id, info: {
    name: g.name, format: g.format, dims: g.dims, spacing: g.spacing, valueType: g.valueType,
    min: st.min, max: st.max, mean: st.mean, nonFinite: st.nonFinite,
    histogram: histogram(g.data, st.min, st.max), meta: g.meta, parseMs: performance.now() - t0,
  } });
}

async function shade(msg: Extract<ToWorker, { type: 'shade' }>): Promise<void> {
  if (!grid) throw new Error('no grid loaded');
  const c = await core();
  const key = formatTransfer(msg.tf);
  if (!cache || cache.tf !== key) cache = { tf: key, full: applyTransfer(msg.tf, grid.data), half: null };
  let dims = grid.dims, density = cache.full;
  if (msg.half && Math.min(...dims) >= 2) {
    cache.half ??= downsample2(cache.full, dims);
    dims = cache.half.dims;
    density = cache.half.data;
  }
  const copy = density.slice();
  const { replaced } = c.sanitize(copy);
  // Bricks (empty space) depend on the densities only: built once per transfer function.
  const bricksKey = msg.half ? 'halfBricks' : 'fullBricks';
  if (msg.model !== 'thesis' && !cache[bricksKey]) cache[bricksKey] = c.buildBricks(copy, dims).bricks;
  const r = shadeModel(c, msg.model, copy, dims, msg.light, { order: msg.order, sigmaT: msg.sigmaT, stepH: 0.5, bricks: cache[bricksKey] });
  const texels = msg.model === 'thesis' ? packRG8(copy, r.intensity!) : packRG16F(copy, r.transmittance);
  const ms = r.ms;
  post({ type: 'shaded', id: msg.id, dims, texels, ms, half: msg.half, replaced, model: msg.model }, [texels.buffer]);
}

self.onmessage = (e: MessageEvent<ToWorker>) => {
  const msg = e.data;
  const run = msg.type === 'load' ? load(msg) : shade(msg);
  run.catch((err: unknown) => post({ type: 'error', id: msg.id, message: (err as Error).message ?? String(err) }));
};
