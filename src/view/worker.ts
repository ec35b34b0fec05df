// The shading worker: opens files (a Dataset: variables and time steps) and runs the wasm core
// off the main thread. It keeps the open dataset, the field shown (one variable or sum at one
// time step, resampled to even levels) with its last transfer function's densities, so a light
// move re-shades only; and a small cache of shaded steps, filled ahead of the one shown, so
// that playing a time series does not stall.
import { coreWasmBytes } from '../core/wasm-bytes.js';
import { instantiateCore } from '../core/wasm.js';
import { Core } from '../core/cloudview.js';
import type { Dataset } from '../formats/dataset.js';
import { timesOf } from '../formats/dataset.js';
import { applyTransfer, formatTransfer } from './transfer.js';
import { packFlashT, packRG8, packRG16F, packRG16FWithVolume } from '../render/volume-texture.js';
import { downsample2 } from '../formats/downsample.js';
import { shadeModel } from '../core/models.js';
import { displaySpacing } from '../core/voxel-size.js';
import { metresPerWorldUnit, modelExtinction, type OpticsOptions } from '../optics/optics.js';
import { checkSelection, chooseSelection, openSource, readField, type Field } from './datasets.js';
import { StepCache, aheadSteps, stepKey } from './step-cache.js';
import { FILE_SUN, type FromWorker, type ShadedClouds, type StepInfo, type ToWorker } from './protocol.js';
import { labelClouds, type CloudExports } from '../core/clouds.js';
import type { TurnedShadings } from '../scene/atlas.js';
import { lightForTurn } from '../scene/placement.js';
import type { Light, Medium, RenderView } from '../core/scene.js';
import { defaultSun, enuToWorld, fileSuns, type SunChoice } from '../sky/sun-light.js';

let corePromise: Promise<Core> | null = null;
function core(): Promise<Core> {
  // Where the wasm is: src/core/wasm-bytes.ts, as for the readers' decoders (which keep an
  // instance of their own: the two heaps are managed apart).
  corePromise ??= coreWasmBytes()
    .then((b) => instantiateCore(b))
    .then((x) => new Core(x));
  return corePromise;
}

type ShadeMsg = Extract<ToWorker, { type: 'shade' }>;
type PathtraceMsg = Extract<ToWorker, { type: 'pathtrace' }>;
type Texels = Uint8Array | Uint16Array;

interface Densities { tf: string; full: Float32Array; betaMax?: number; half: { dims: [number, number, number]; data: Float32Array } | null;
  fullBricks?: Uint8Array; halfBricks?: Uint8Array;
  /** The path tracer's input: the full densities sanitized, and their majorant grid (built once). */
  traced?: { density: Float32Array; majorants: Float32Array } }

/** The open dataset; `generation` counts loads, so nothing cached outlives its dataset. */
let dataset: Dataset | null = null;
let generation = 0;
/** The field last shaded from (not necessarily the step shown: cached steps need no field). */
let current: (Field & { key: string; densities: Densities | null }) | null = null;
/** The sun of each time step of the selection shown (the file's, else the default). */
let suns: SunChoice[] = [];

/** The light of a request for step `time`: its own, or the file's sun in the view's world frame. */
function lightFor(m: Pick<ShadeMsg, 'light' | 'up'>, time: number): Light {
  if (m.light !== FILE_SUN) return m.light;
  return { kind: 'directional', xyz: enuToWorld((suns[time] ?? defaultSun(null)).enu, m.up) };
}

interface Shaded { dims: [number, number, number]; spacing: [number, number, number]; texels: Texels; ms: number; density?: Float32Array;
  replaced: number; model: ShadeMsg['model']; step: StepInfo; sigmaT: number; light: Light; clouds?: ShadedClouds; flashT?: Uint16Array; turned?: TurnedShadings }
const steps = new StepCache<Shaded>();

const post = (m: FromWorker, transfer: Transferable[] = []) => (self as unknown as Worker).postMessage(m, transfer);

async function load(msg: Extract<ToWorker, { type: 'load' }>): Promise<void> {
  const t0 = performance.now();
  const opened = await openSource(msg.source, msg.selection);
  const ds = opened.dataset;
  const choice = chooseSelection(ds, msg.selection, msg.time);
  const field = await readField(ds, choice.selection, choice.time, msg.optics);
  // Only now, with the first field read, does the new dataset replace the old one.
  dataset = ds;
  generation++;
  current = { ...field, key: fieldKey(choice.selection, choice.time, msg.optics), densities: null };
  steps.clear();
  plan = null;
  suns = await fileSuns(ds, timesOf(ds, choice.selection));
  post({ type: 'loaded', id: msg.id, info: { suns,
    ...field.info, name: ds.name, format: ds.format, parseMs: performance.now() - t0,
    variables: ds.variables, defaultVariable: ds.defaultVariable, times: timesOf(ds, choice.selection),
    ...(opened.files ? { files: opened.files } : {}), notices: choice.notices,
  } });
}

async function select(msg: Extract<ToWorker, { type: 'select' }>): Promise<void> {
  const ds = need();
  const t0 = performance.now();
  checkSelection(ds, msg.selection);
  const times = timesOf(ds, msg.selection);
  const time = Math.min(Math.max(0, msg.time), times - 1);
  const field = await readField(ds, msg.selection, time, msg.optics);
  current = { ...field, key: fieldKey(msg.selection, time, msg.optics), densities: null };
  plan = null;
  suns = await fileSuns(ds, times);
  post({ type: 'loaded', id: msg.id, info: { suns,
    ...field.info, name: ds.name, format: ds.format, parseMs: performance.now() - t0,
    variables: ds.variables, defaultVariable: ds.defaultVariable, times, notices: [],
  } });
}

function need(): Dataset {
  if (!dataset) throw new Error('no grid loaded');
  return dataset;
}

/** Everything but (selection, time) that a shaded step depends on. */
function contextOf(m: ShadeMsg): string {
  return JSON.stringify([generation, formatTransfer(m.tf), m.light, m.model, m.model === 'thesis' ? 0 : m.sigmaT, m.optics, m.extinction,
    m.model === 'thesis' || m.model === 'thesis-physical' ? m.order : '', m.up, m.zscale, m.multiscatter ?? null, m.flashes ?? [], m.turns ?? []]);
}

/** A field read with some optics (the optics decide its values: densities or extinction). */
function fieldKey(selection: string, time: number, optics: OpticsOptions): string {
  return `${stepKey(selection, time)} ${JSON.stringify(optics)}`;
}

/** The field for (selection, time): the current one, or read (and made current). */
async function fieldFor(selection: string, time: number, optics: OpticsOptions): Promise<{ field: NonNullable<typeof current>; readMs: number }> {
  const key = fieldKey(selection, time, optics);
  if (current && current.key === key) return { field: current, readMs: 0 };
  const f = await readField(need(), selection, time, optics);
  current = { ...f, key, densities: null };
  return { field: current, readMs: f.readMs };
}

/** The field's densities for a request (cached per transfer function; physical optics: the
 * normalised extinction) and its sigma_t per world unit. */
function densitiesOf(field: NonNullable<typeof current>, m: ShadeMsg | PathtraceMsg['shade']): { cache: Densities; physical: boolean; sigmaT: number } {
  // Physical optics: the values are extinction (1/m), normalised to [0, 1]; the transfer
  // function is not applied. Otherwise the transfer function maps values to densities.
  const physical = field.info.optics.optics === 'droplets';
  const key = physical ? 'extinction' : formatTransfer(m.tf);
  if (!field.densities || field.densities.tf !== key) {
    if (physical) {
      const e = modelExtinction(field.grid);
      field.densities = { tf: key, full: e.density, betaMax: e.betaMax, half: null };
    } else {
      field.densities = { tf: key, full: applyTransfer(m.tf, field.grid.data), half: null };
    }
  }
  const cache = field.densities;
  // sigma_t per world unit: physical optics convert beta_max (1/m) with the metres per world
  // unit of the grid as laid out (vertical optical depth physical at any exaggeration).
  const upAxis = m.up === 'y' ? 1 : 2;
  const sigmaT = physical
    ? cache.betaMax! * metresPerWorldUnit(field.grid.dims, field.grid.spacing, displaySpacing(field.grid.spacing, m.up, m.zscale), upAxis) * m.extinction
    : m.sigmaT;
  return { cache, physical, sigmaT };
}

async function shadeField(field: NonNullable<typeof current>, m: ShadeMsg, half: boolean): Promise<Shaded> {
  const c = await core();
  const { cache, sigmaT } = densitiesOf(field, m);
  let dims = field.grid.dims, density = cache.full;
  // True proportions: the file's spacing, the up axis stretched by the exaggeration (cubic
  // voxels when the file's spacing is unusable). The same spacing goes to the renderer.
  let spacing = displaySpacing(field.grid.spacing, m.up, m.zscale);
  if (half && Math.min(...dims) >= 2) {
    cache.half ??= downsample2(cache.full, dims);
    dims = cache.half.dims;
    density = cache.half.data;
    spacing = spacing.map((s) => 2 * s) as [number, number, number];
  }
  const copy = density.slice();
  const { replaced } = c.sanitize(copy);
  // Bricks (empty space) depend on the densities only: built once per transfer function, for
  // the one model that skips them (exact).
  const bricksKey = half ? 'halfBricks' : 'fullBricks';
  if (m.model === 'exact' && !cache[bricksKey]) cache[bricksKey] = c.buildBricks(copy, dims).bricks;
  const light = lightFor(m, field.info.time);
  // The GPU sweeps this one (the physical sun scheme, src/render/gpu-sweep.ts): densities only.
  if (m.gpu && m.model === 'physical' && !half && light.kind === 'directional') {
    return { dims, spacing, texels: new Uint16Array(0), density: copy, ms: 0, replaced, model: m.model, step: field.info, sigmaT, light };
  }
  /** The field shaded under one light: texels, and the ms it took. */
  const shadeUnder = (l: Light): { texels: Uint8Array | Uint16Array; ms: number } => {
    const r = shadeModel(c, m.model, copy, dims, l, { order: m.order, sigmaT, stepH: 0.5, bricks: cache[bricksKey], spacing });
    // ms 'volume': the multiple-scattering volume, computed with the light (wasm/multiscatter.c).
    const msv = m.multiscatter && m.model !== 'thesis'
      ? c.shadeMultiscatter(copy, r.transmittance, dims, l, sigmaT, m.multiscatter.albedo, m.multiscatter.g, { spacing })
      : null;
    const texels = m.model === 'thesis' ? packRG8(copy, r.intensity!)
      : msv ? packRG16FWithVolume(copy, r.transmittance, msv.multiscatter) : packRG16F(copy, r.transmittance);
    return { texels, ms: r.ms + (msv?.ms ?? 0) };
  };
  const main = shadeUnder(light);
  const texels = main.texels;
  // Turned copies of the scene: the field again under the light as each turn sees it.
  let turned: TurnedShadings | undefined, turnMs = 0;
  if (m.turns?.length && m.model !== 'thesis') {
    const shadings = m.turns.map((deg) => shadeUnder(lightForTurn(light, deg, m.up)));
    turnMs = shadings.reduce((sum, x) => sum + x.ms, 0);
    turned = { turns: [...m.turns], texels: shadings.map((x) => x.texels as Uint16Array) };
  }
  // The scene's clouds: connected components of the non-empty voxels (wasm/clouds.c).
  const clouds = m.clouds && m.model !== 'thesis' ? cloudsOf(c.exports as unknown as CloudExports, copy, dims) : undefined;
  // Flashes: each point light's own T, by the same model (four half floats per voxel).
  let flashT: Uint16Array | undefined, flashMs = 0;
  if (m.flashes?.length && m.model !== 'thesis') {
    const ts = m.flashes.map((f) => {
      const fr = shadeModel(c, m.model, copy, dims, { kind: 'point', xyz: f.xyz }, { order: m.order, sigmaT, stepH: 0.5, bricks: cache[bricksKey], spacing });
      flashMs += fr.ms;
      return fr.transmittance;
    });
    flashT = packFlashT(ts, copy.length);
  }
  return { dims, spacing, texels, ms: main.ms + turnMs + flashMs, replaced, model: m.model, step: field.info, sigmaT, light,
    ...(clouds ? { clouds } : {}), ...(flashT ? { flashT } : {}), ...(turned ? { turned } : {}) };
}

/** What a shaded step holds in the cache (bytes). */
function shadedBytes(s: Shaded): number {
  return s.texels.byteLength + (s.clouds?.labels.byteLength ?? 0) + (s.flashT?.byteLength ?? 0)
    + (s.turned?.texels.reduce((sum, t) => sum + t.byteLength, 0) ?? 0);
}

function cloudsOf(x: CloudExports, density: Float32Array, dims: [number, number, number]): ShadedClouds {
  const r = labelClouds(x, density, dims);
  return { labels: r.labels, list: r.clouds.map((c) => ({ label: c.label, bounds: c.box })) };
}

function reply(m: ShadeMsg, s: Shaded, half: boolean, cached: boolean, readMs: number, keepCopy: boolean): void {
  // The cache keeps its texels; the page gets a copy it owns.
  const texels = keepCopy ? s.texels.slice() : s.texels;
  const density = s.density && keepCopy ? s.density.slice() : s.density;
  // Clouds shaded ahead without being asked for are not sent (the page did not ask for them).
  const clouds = m.clouds && s.clouds ? (keepCopy ? { labels: s.clouds.labels.slice(), list: s.clouds.list } : s.clouds) : undefined;
  const flashT = s.flashT && keepCopy ? s.flashT.slice() : s.flashT;
  const turned = s.turned && keepCopy ? { turns: s.turned.turns, texels: s.turned.texels.map((t) => t.slice()) } : s.turned;
  const transfer: Transferable[] = [texels.buffer];
  if (turned) transfer.push(...turned.texels.map((t) => t.buffer));
  if (density) transfer.push(density.buffer);
  if (clouds) transfer.push(clouds.labels.buffer);
  if (flashT) transfer.push(flashT.buffer);
  post({ type: 'shaded', id: m.id, dims: s.dims, spacing: s.spacing, texels, ms: s.ms, half, replaced: s.replaced, model: s.model, sigmaT: s.sigmaT, light: s.light,
    selection: m.selection, time: m.time, cached, readMs, step: s.step, ...(density ? { density } : {}), ...(clouds ? { clouds } : {}), ...(flashT ? { flashT } : {}), ...(turned ? { turned } : {}) }, transfer);
}

async function shade(m: ShadeMsg): Promise<void> {
  need();
  steps.setContext(contextOf(m));
  const key = stepKey(m.selection, m.time);
  // A GPU request wants densities, not a cached T.
  // A cached step shaded without its clouds labelled does not answer a request for them.
  const cached = m.gpu ? undefined : steps.get(key);
  const hit = cached && (!m.clouds || cached.clouds || cached.model === 'thesis') ? cached : undefined;
  if (hit) {
    // A full-resolution step shaded ahead also answers a half-resolution request.
    reply(m, hit, false, true, 0, true);
  } else {
    const { field, readMs } = await fieldFor(m.selection, m.time, m.optics);
    const s = await shadeField(field, m, m.half);
    // Densities for the GPU are not a shaded step: not cached.
    const stored = !m.half && !s.density && steps.put(key, s, shadedBytes(s), keepSet(m));
    reply(m, s, m.half, false, readMs, stored);
  }
  planAhead(m);
}

// --- shading ahead ----------------------------------------------------------------------------

/** What to shade next while no request waits: the steps after the one shown. */
let plan: { m: ShadeMsg; context: string; times: number[] } | null = null;
let pending = 0;
let pumping = false;

function keepSet(m: ShadeMsg): Set<string> {
  const times = dataset ? timesOf(dataset, m.selection) : 1;
  return new Set([m.time, ...aheadSteps(m.time, times, m.ahead)].map((t) => stepKey(m.selection, t)));
}

function planAhead(m: ShadeMsg): void {
  const times = dataset ? timesOf(dataset, m.selection) : 1;
  const ahead = m.half ? [] : aheadSteps(m.time, times, m.ahead);
  plan = ahead.length ? { m, context: steps.context!, times: ahead } : null;
}

function schedulePump(): void {
  if (pumping || !plan || pending > 0) return;
  pumping = true;
  setTimeout(() => {
    pumping = false;
    queue = queue.then(pumpOne);
  }, 0);
}

/** Shades one planned step (never while a request waits), then schedules the next. */
async function pumpOne(): Promise<void> {
  if (!plan || pending > 0) return;
  const p = plan;
  const t = p.times.find((x) => !steps.has(stepKey(p.m.selection, x)));
  if (t === undefined || steps.context !== p.context) {
    plan = null;
    return;
  }
  try {
    const f = await readField(need(), p.m.selection, t, p.m.optics);
    const s = await shadeField({ ...f, key: fieldKey(p.m.selection, t, p.m.optics), densities: null }, p.m, false);
    // Stored only if the plan still holds (no newer request changed the light or the data).
    if (plan === p && steps.context === p.context && !steps.put(stepKey(p.m.selection, t), s, shadedBytes(s), keepSet(p.m))) plan = null;
  } catch {
    // A step that cannot be read is reported when it is shown, not ahead of time.
    if (plan === p) plan = null;
  }
  schedulePump();
}

// --- the progressive path-traced still ----------------------------------------------------------

/** The running sums of the still being traced, for one key (field, light, medium, camera, size). */
let traced: { key: string; density: Float32Array; majorants: Float32Array; dims: [number, number, number];
  spacing: [number, number, number]; view: RenderView; medium: Medium; width: number; height: number;
  sum: Float32Array; spp: number; rows: number;
  /** Measured ms per row of one sample (the first pass: a guess, or the last batch's when larger). */
  rowMs: Float64Array; measured: boolean[]; lastRowMs: number } | null = null;

/** One batch: one sample per pixel of the next rows (about msg.batchMs of them), then the running mean. */
async function pathtrace(msg: PathtraceMsg): Promise<void> {
  need();
  const c = await core();
  if (!traced || traced.key !== msg.key) {
    traced = null;
    const m = msg.shade;
    const { field } = await fieldFor(m.selection, m.time, m.optics);
    const { cache, sigmaT } = densitiesOf(field, m);
    if (!cache.traced) {
      const density = cache.full.slice();
      c.sanitize(density);
      cache.traced = { density, majorants: c.pathtraceMajorants(density, field.grid.dims) };
    }
    const light = lightFor(m, field.info.time);
    const { width, height } = msg;
    // A first guess of 3 us per sample per pixel; each batch's time then gives its rows' cost.
    traced = { key: msg.key, ...cache.traced, dims: field.grid.dims, spacing: displaySpacing(field.grid.spacing, m.up, m.zscale),
      view: msg.view, medium: { light, sigmaT, albedo: msg.albedo, g: msg.g, ambient: msg.ambient }, width, height,
      sum: new Float32Array(3 * width * height), spp: 0, rows: 0,
      rowMs: new Float64Array(height).fill((3 * width) / 1000), measured: new Array<boolean>(height).fill(false), lastRowMs: 0 };
  }
  const t = traced;
  let ms = 0;
  if (t.spp < msg.maxSpp) {
    // As many rows as take about batchMs by their measured cost (at least one).
    const y0 = t.rows;
    let y1 = y0, cost = 0;
    while (y1 < t.height) {
      const c1 = t.measured[y1] ? t.rowMs[y1] : Math.max(t.rowMs[y1], t.lastRowMs);
      if (y1 > y0 && cost + c1 > msg.batchMs) break;
      cost += c1;
      y1++;
    }
    const r = c.renderPathtrace(t.density, t.dims, t.view, t.medium, t.width, t.height,
      { spp: 1, sppBegin: t.spp, seed: msg.seed, majorants: t.majorants, spacing: t.spacing, tile: [0, y0, t.width, y1], accum: t.sum });
    t.sum = r.sum;
    ms = r.ms;
    const msPerRow = Math.max(1e-3, r.ms / (y1 - y0));
    for (let y = y0; y < y1; y++) {
      t.rowMs[y] = msPerRow;
      t.measured[y] = true;
    }
    t.lastRowMs = msPerRow;
    t.rows = y1;
    if (y1 >= t.height) {
      t.spp++;
      t.rows = 0;
    }
  }
  // The running mean: rows above t.rows have one sample more (the sum / n of Core.renderPathtrace).
  const rgb = new Float32Array(t.sum.length);
  const row = 3 * t.width;
  for (let y = 0; y < t.height; y++) {
    const n = t.spp + (y < t.rows ? 1 : 0);
    if (n === 0) continue;
    for (let i = y * row, e = i + row; i < e; i++) rgb[i] = t.sum[i] / n;
  }
  post({ type: 'traced', id: msg.id, key: t.key, spp: t.spp, rows: t.rows, width: t.width, height: t.height, rgb, ms,
    sigmaT: t.medium.sigmaT!, light: t.medium.light, spacing: t.spacing }, [rgb.buffer]);
}

// --- messages -----------------------------------------------------------------------------------

/** Requests run one at a time, in order; shading ahead runs only between them. */
let queue: Promise<void> = Promise.resolve();

self.onmessage = (e: MessageEvent<ToWorker>) => {
  const msg = e.data;
  pending++;
  queue = queue.then(async () => {
    try {
      if (msg.type === 'load') await load(msg);
      else if (msg.type === 'select') await select(msg);
      else if (msg.type === 'pathtrace') await pathtrace(msg);
      else await shade(msg);
    } catch (err) {
      post({ type: 'error', id: msg.id, message: (err as Error).message ?? String(err) });
    } finally {
      pending--;
      schedulePump();
    }
  });
};
