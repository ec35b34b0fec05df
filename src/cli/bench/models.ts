// The speed/accuracy benchmark of the light models: for each grid and model, median ms in
// wasm (this process) and native, peak bytes per voxel, the time as a multiple of the memory-
// bandwidth floor, and the error against the exact model at its finest step (RMSE and max of
// transmittance over non-empty voxels; PSNR of a CPU render made with the model's light
// against the render made with the exact light).
import { execFileSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Core } from '../../core/cloudview.js';
import { ORDER_CODE, type Light, type Order } from '../../core/scene.js';
import { quantizeHalf } from '../../render/half.js';
import { toneMapRgb8 } from '../../render/tonemap.js';
import { downsample2, upsampleTrilinear } from '../../formats/downsample.js';
import { mulberry32 } from '../../formats/procedural.js';

export interface BenchGrid { name: string; dims: [number, number, number]; density: Float32Array }

export interface Variant {
  id: string;
  model: 'thesis' | 'thesis-physical' | 'physical' | 'exact';
  order?: Order;
  stepH?: number;
  half?: boolean;
}

export const VARIANTS: readonly Variant[] = [
  { id: 'thesis-quick', model: 'thesis', order: 'quick' },
  { id: 'thesis-radix', model: 'thesis', order: 'radix' },
  { id: 'thesis-slab', model: 'thesis', order: 'slab' },
  { id: 'thesis-physical', model: 'thesis-physical', order: 'radix' },
  { id: 'physical', model: 'physical' },
  { id: 'physical-half', model: 'physical', half: true },
  { id: 'exact-h', model: 'exact', stepH: 1 },
  { id: 'exact-h/2', model: 'exact', stepH: 0.5 },
  { id: 'exact-h/4', model: 'exact', stepH: 0.25 },
];

export interface ModelRow {
  grid: string; voxels: number; variant: string; wasmMs: number; nativeMs: number | null; ratio: number | null;
  floorMultiple: number; bytesPerVoxel: number; rmseT: number; maxT: number; psnr: number | null;
  /** exact on big grids is timed on a voxel subset and scaled to the grid (marked). */
  estimated: boolean;
}

export interface ModelBenchOptions {
  repeats: number;
  sigmaT: number;
  light: Light;
  native: string | null;
  tmp: string;
  /** Largest voxel count for which exact runs on the whole grid (beyond: a subset, scaled). */
  exactFullMax: number;
  /** Largest voxel count for which the images (PSNR) are rendered. */
  imageMax: number;
  log(line: string): void;
}

export function median(xs: readonly number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

function psnr8(a: Uint8Array, b: Uint8Array): number {
  let se = 0;
  for (let i = 0; i < a.length; i++) { const d = a[i] - b[i]; se += d * d; }
  return se === 0 ? Infinity : 10 * Math.log10((255 * 255) / (se / a.length));
}

/** Up to `count` non-empty voxel indices, seeded, sorted (the error sample and exact's subset). */
export function sampleVoxels(density: Float32Array, count: number, seed = 11): Uint32Array {
  const nonEmpty: number[] = [];
  for (let i = 0; i < density.length; i++) if (density[i] > 0) nonEmpty.push(i);
  if (nonEmpty.length <= count) return Uint32Array.from(nonEmpty);
  const rand = mulberry32(seed);
  for (let i = 0; i < count; i++) {
    const j = i + Math.floor(rand() * (nonEmpty.length - i));
    [nonEmpty[i], nonEmpty[j]] = [nonEmpty[j], nonEmpty[i]];
  }
  return Uint32Array.from(nonEmpty.slice(0, count)).sort();
}

function nativeMs(o: ModelBenchOptions, file: string, g: BenchGrid, v: Variant | 'floor', dims = g.dims, repeats = o.repeats): number | null {
  if (!o.native) return null;
  const model = v === 'floor' ? 'floor' : v.model;
  const args = [file, ...dims.map(String), model, o.light.kind === 'point' ? '0' : '1', ...o.light.xyz.map(String),
    String(v === 'floor' ? 1 : ORDER_CODE[v.order ?? 'radix']), String(o.sigmaT), String(v === 'floor' ? 1 : v.stepH ?? 1), String(repeats)];
  const out = execFileSync(o.native, args, { encoding: 'utf8', maxBuffer: 1 << 20 });
  return median((JSON.parse(out) as { ms: number[] }).ms);
}

export function benchGrid(core: Core, g: BenchGrid, o: ModelBenchOptions): ModelRow[] {
  const [nx, ny, nz] = g.dims;
  const n = nx * ny * nz;
  const density = g.density;
  core.sanitize(density);
  const file = join(o.tmp, `${g.name.replace(/[^a-z0-9]+/gi, '_')}.raw`);
  writeFileSync(file, new Uint8Array(density.buffer, density.byteOffset, density.byteLength));
  const bricks = core.buildBricks(density, g.dims).bricks;
  const sample = sampleVoxels(density, 20000);
  const fullExact = n <= o.exactFullMax;
  const images = n <= o.imageMax;

  // The reference: exact at its finest step, on the sample (and the whole grid for images).
  const refFull = fullExact || images ? core.shadeExact(density, g.dims, o.light, o.sigmaT, 0.25, { bricks }).transmittance : null;
  const refSample = refFull ? Float32Array.from(sample, (i) => refFull[i])
    : core.shadeExact(density, g.dims, o.light, o.sigmaT, 0.25, { bricks, voxels: sample }).transmittance;

  // A fixed view for the image error: physical radiance with default medium, tone-mapped.
  const W = 160, H = 120;
  const view = { eye: [0, -3.4, 1.4] as [number, number, number], target: [0, 0, 0] as [number, number, number], slices: 150 };
  const medium = { light: o.light, sigmaT: o.sigmaT };
  const image = (T: Float32Array) => toneMapRgb8(core.renderPhysical(quantizeHalf(density), quantizeHalf(T), g.dims, view, medium, W, H).rgb, 1.5);
  const refImage = images && refFull ? image(refFull) : null;

  const floorWasm = median(Array.from({ length: Math.max(3, o.repeats) }, () => core.bandwidthFloor(density).ms));
  const floorNative = nativeMs(o, file, g, 'floor', g.dims, Math.max(3, o.repeats));
  o.log(`${g.name}: bandwidth floor wasm ${floorWasm.toFixed(2)} ms, native ${floorNative?.toFixed(2) ?? '-'} ms`);

  const rows: ModelRow[] = [];
  for (const v of VARIANTS) {
    let T: Float32Array | null = null, Tsample: Float32Array;
    const runs: number[] = [];
    let bytes = 0, estimated = false;
    // The slow baselines get fewer repeats on big grids; every time is a median of what ran.
    const reps = n > 2e6 ? ((v.order === 'quick' || v.model === 'exact') ? 1 : Math.min(3, o.repeats)) : o.repeats;
    let natMs: number | null = null;
    if (v.model === 'exact' && !fullExact) {
      // Timed on the sample and scaled to the grid: exact's cost is per voxel.
      for (let r = 0; r < reps; r++) {
        const res = core.shadeExact(density, g.dims, o.light, o.sigmaT, v.stepH!, { bricks, voxels: sample });
        runs.push(res.ms * (n / sample.length));
        Tsample = res.transmittance;
      }
      Tsample = Tsample!;
      estimated = true;
      bytes = 8;
    } else if (v.half) {
      const half = downsample2(density, g.dims);
      // Timed: shading the half grid (the page uploads it as is and the GPU's trilinear
      // sampling upsamples it); the upsampled T here only serves the error measurement.
      for (let r = 0; r < reps; r++) {
        const res = core.shadePhysical(half.data, half.dims, o.light, o.sigmaT);
        T = upsampleTrilinear(res.transmittance, half.dims, g.dims);
        runs.push(res.ms);
        bytes = res.peakBytes / n; // per full-resolution voxel
      }
      natMs = o.native ? nativeHalf(o, g, half) : null;
      Tsample = Float32Array.from(sample, (i) => T![i]);
    } else {
      for (let r = 0; r < reps; r++) {
        const res = v.model === 'thesis' ? core.shadeThesis(density, g.dims, o.light, v.order!)
          : v.model === 'thesis-physical' ? core.shadeThesisPhysical(density, g.dims, o.light, o.sigmaT, v.order!)
            : v.model === 'physical' ? core.shadePhysical(density, g.dims, o.light, o.sigmaT)
              : core.shadeExact(density, g.dims, o.light, o.sigmaT, v.stepH!, { bricks });
        runs.push(res.ms);
        T = res.transmittance;
        bytes = 'peakBytes' in res ? (res.peakBytes as number) / n : 8;
      }
      Tsample = Float32Array.from(sample, (i) => T![i]);
    }
    if (!v.half) natMs = estimated ? null : nativeMs(o, file, g, v, g.dims, reps);
    let se = 0, max = 0;
    for (let i = 0; i < sample.length; i++) {
      const d = Math.abs(Tsample[i] - refSample[i]);
      se += d * d;
      if (d > max) max = d;
    }
    const wasmMs = median(runs);
    const row: ModelRow = {
      grid: g.name, voxels: n, variant: v.id, wasmMs, nativeMs: natMs, ratio: natMs ? wasmMs / natMs : null,
      floorMultiple: wasmMs / floorWasm, bytesPerVoxel: bytes, rmseT: sample.length ? Math.sqrt(se / sample.length) : 0, maxT: max,
      psnr: refImage && T ? psnr8(image(T), refImage) : null, estimated,
    };
    rows.push(row);
    o.log(`  ${v.id}: wasm ${wasmMs.toFixed(1)} ms${estimated ? ' (est.)' : ''}, native ${natMs?.toFixed(1) ?? '-'} ms, T RMSE ${row.rmseT.toExponential(2)}, PSNR ${row.psnr?.toFixed(1) ?? '-'}`);
  }
  return rows;

  function nativeHalf(o2: ModelBenchOptions, g2: BenchGrid, half: { dims: [number, number, number]; data: Float32Array }): number | null {
    const f = join(o2.tmp, `${g2.name.replace(/[^a-z0-9]+/gi, '_')}_half.raw`);
    writeFileSync(f, new Uint8Array(half.data.buffer, half.data.byteOffset, half.data.byteLength));
    return nativeMs(o2, f, { ...g2, dims: half.dims }, { id: 'physical', model: 'physical' }, half.dims);
  }
}

const fmt = (x: number | null, d = 1) => (x === null || !Number.isFinite(x) ? (x === Infinity ? 'inf' : '-') : x.toFixed(d));
const sci = (x: number) => (x === 0 ? '0' : x.toExponential(2));

export function modelsTable(rows: readonly ModelRow[]): string {
  const head = '| grid | model | wasm ms | native ms | wasm/native | x bandwidth floor | bytes/voxel | T RMSE vs exact | T max err | image PSNR dB |';
  const sep = '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|';
  return [head, sep, ...rows.map((r) => `| ${r.grid} | ${r.variant} | ${fmt(r.wasmMs)}${r.estimated ? '*' : ''} | ${fmt(r.nativeMs)} | ${fmt(r.ratio, 2)} | ${fmt(r.floorMultiple, 0)} | ${fmt(r.bytesPerVoxel, 2)} | ${sci(r.rmseT)} | ${sci(r.maxT)} | ${fmt(r.psnr)} |`)].join('\n');
}

export interface FastPathRow { distance: number; modelError: number; sunError: number }

/** Directional fast path: a far point light shaded as a sun. For each distance, the physical
 * model's own error (point light, against exact with the point light) and the error of
 * shading it as a sun instead (against the same exact). */
export function fastPathRows(core: Core, g: BenchGrid, sigmaT: number, direction: [number, number, number],
  distances: readonly number[]): FastPathRow[] {
  const len = Math.hypot(...direction);
  const u = direction.map((x) => x / len) as [number, number, number];
  const sample = sampleVoxels(g.density, 20000, 5);
  const bricks = core.buildBricks(g.density, g.dims).bricks;
  const sun = core.shadePhysical(g.density, g.dims, { kind: 'directional', xyz: u }, sigmaT).transmittance;
  const rmse = (a: Float32Array, b: Float32Array) => {
    let se = 0;
    for (let i = 0; i < sample.length; i++) { const d = a[sample[i]] - b[i]; se += d * d; }
    return Math.sqrt(se / Math.max(1, sample.length));
  };
  return distances.map((d) => {
    const light: Light = { kind: 'point', xyz: u.map((x) => x * d) as [number, number, number] };
    const exact = core.shadeExact(g.density, g.dims, light, sigmaT, 0.25, { bricks, voxels: sample }).transmittance;
    const point = core.shadePhysical(g.density, g.dims, light, sigmaT).transmittance;
    return { distance: d, modelError: rmse(point, exact), sunError: rmse(sun, exact) };
  });
}

export interface SliceRow { slices: number; ms: number; psnr: number }

/** The render side on the CPU: frame ms and image error (against 400 slices) by slice count. */
export function sliceRows(core: Core, g: BenchGrid, T: Float32Array, light: Light, sigmaT: number, counts: readonly number[]): SliceRow[] {
  const W = 240, H = 180;
  const d = quantizeHalf(g.density), t = quantizeHalf(T);
  const render = (slices: number) => core.renderPhysical(d, t, g.dims, { eye: [0, -3.4, 1.4], target: [0, 0, 0], slices }, { light, sigmaT }, W, H);
  const ref = toneMapRgb8(render(400).rgb, 1.5);
  return counts.map((s) => {
    const r = render(s);
    return { slices: s, ms: r.ms, psnr: psnr8(toneMapRgb8(r.rgb, 1.5), ref) };
  });
}
