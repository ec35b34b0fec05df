// cloudview bench: time against accuracy for the thesis model's processing orders, in wasm
// (this process) and native (the same C built with cc), on seeded procedural clouds.
// Prints a Markdown table and writes bench/results/thesis-orders.{json,md}.
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync, mkdtempSync, rmSync, existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { proceduralCloud } from '../../formats/procedural.js';
import type { Core } from '../../core/cloudview.js';
import { ORDERS, ORDER_CODE, MEDIUM_DEFAULTS, type Light, type Order } from '../../core/scene.js';
import { benchGrid, fastPathRows, modelsTable, sliceRows, type BenchGrid, type ModelBenchOptions, type ModelRow } from '../bench/models.js';
import { paretoFront, plot, type Series } from '../bench/svg.js';
import { benchPathtrace, wantsPathtraceSuite } from '../bench/pathtrace.js';
import { loadCore } from '../load-core.js';
import { flagString, oneOf, parseArgs, UsageError } from '../args.js';
import type { Output } from '../output.js';

export function median(xs: readonly number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

/** RMSE and max abs difference of a against b over voxels where mask > 0. */
export function errorOver(a: Float32Array, b: Float32Array, mask: Float32Array): { rmse: number; max: number } {
  let sum = 0, max = 0, count = 0;
  for (let i = 0; i < a.length; i++) {
    if (!(mask[i] > 0)) continue;
    const d = Math.abs(a[i] - b[i]);
    sum += d * d;
    if (d > max) max = d;
    count++;
  }
  return { rmse: count ? Math.sqrt(sum / count) : 0, max };
}

interface Row {
  grid: string; voxels: number; order: Order; wasmMs: number; nativeMs: number | null;
  ratio: number | null; bytesPerVoxel: number; rmseT: number; maxT: number; wasmRuns: number[]; nativeRuns: number[];
}

function nativeRuns(exe: string, file: string, n: number, light: Light, order: Order, repeats: number): number[] {
  const args = [file, String(n), String(n), String(n), 'thesis', light.kind === 'point' ? '0' : '1',
    ...light.xyz.map(String), String(ORDER_CODE[order]), '0', '1', String(repeats)];
  const out = execFileSync(exe, args, { encoding: 'utf8', maxBuffer: 1 << 20 });
  return (JSON.parse(out) as { ms: number[] }).ms;
}

/** What the native side needs from the repository (dist/cli/commands/ -> ../../../): an installed
 * package has dist/ alone, so there the bench times wasm only. */
const NATIVE_NEEDS = ['scripts/native.mjs', 'bench/native_bench.c', 'wasm/cloudview.h'];

/** Builds the native bench (cc, same flags as the wasm build) when the repository is here;
 * otherwise, or when the build fails, says why on stderr and returns null (wasm only). */
async function findNative(): Promise<string | null> {
  const repo = new URL('../../../', import.meta.url);
  const missing = NATIVE_NEEDS.filter((f) => !existsSync(new URL(f, repo)));
  if (missing.length) {
    process.stderr.write(`bench: native side skipped: ${missing.join(', ')} not found (the C sources come with the repository, not the package); timing wasm only\n`);
    return null;
  }
  try {
    const mod = await import(new URL('scripts/native.mjs', repo).href) as { buildNative(main: string, name: string): string };
    return mod.buildNative('bench/native_bench.c', 'native_bench');
  } catch (e) {
    process.stderr.write(`bench: native build failed (${(e as Error).message}); timing wasm only\n`);
    return null;
  }
}

function fmt(x: number | null, digits = 2): string {
  return x === null ? '-' : x.toFixed(digits);
}

export function table(rows: readonly Row[]): string {
  const head = '| grid | order | wasm ms (median) | native ms (median) | wasm/native | bytes/voxel | T RMSE vs exact order | T max err |';
  const sep = '|---|---|---:|---:|---:|---:|---:|---:|';
  const lines = rows.map((r) => `| ${r.grid} | ${r.order} | ${fmt(r.wasmMs, 1)} | ${fmt(r.nativeMs, 1)} | ${fmt(r.ratio)} | ${fmt(r.bytesPerVoxel)} | ${r.rmseT.toExponential(2)} | ${r.maxT.toExponential(2)} |`);
  return [head, sep, ...lines].join('\n');
}

async function benchOrders(core: Core, exe: string | null, sizes: number[], repeats: number, outDir: string, out: Output): Promise<string> {
  const light: Light = { kind: 'point', xyz: [0, 50, 0] };
  const tmp = mkdtempSync(join(tmpdir(), 'cloudview-bench-'));
  const rows: Row[] = [];
  try {
    for (const n of sizes) {
      const density = proceduralCloud(n, n, n);
      const file = join(tmp, `cloud${n}.raw`);
      writeFileSync(file, new Uint8Array(density.buffer));
      const exact = core.shadeThesis(density, [n, n, n], light, 'radix');
      for (const order of ORDERS) {
        const wasmRuns: number[] = [];
        let last = exact;
        for (let r = 0; r < repeats; r++) {
          last = core.shadeThesis(density, [n, n, n], light, order);
          wasmRuns.push(last.ms);
        }
        const native = exe ? nativeRuns(exe, file, n, light, order, repeats) : [];
        const wasmMs = median(wasmRuns);
        const nativeMs = native.length ? median(native) : null;
        const err = errorOver(last.transmittance, exact.transmittance, density);
        rows.push({
          grid: `${n}^3`, voxels: n ** 3, order, wasmMs, nativeMs, ratio: nativeMs ? wasmMs / nativeMs : null,
          bytesPerVoxel: last.peakBytes / n ** 3, rmseT: err.rmse, maxT: err.max, wasmRuns, nativeRuns: native,
        });
        out.line(`${n}^3 ${order}: wasm ${wasmMs.toFixed(1)} ms, native ${fmt(nativeMs, 1)} ms`);
      }
    }
  } finally {
    rmSync(tmp, { recursive: true, force: true });
  }
  const md = table(rows);
  writeFileSync(join(outDir, 'thesis-orders.json'), JSON.stringify({ date: new Date().toISOString(), node: process.version,
    light, repeats, model: 'thesis', grid: 'proceduralCloud(n, n, n, seed 7)', rows }, null, 1) + '\n');
  writeFileSync(join(outDir, 'thesis-orders.md'), md + '\n');
  return md;
}

/** Real grids from ../shared/data/real when present, as densities in [0, 1] (LES and WRF
 * fields divided by their maximum: a linear transfer function). */
function realGrids(): BenchGrid[] {
  const base = fileURLToPath(new URL('../../../../shared/data/real/', import.meta.url));
  const list: [string, string, [number, number, number]][] = [
    ['Disney cloud', 'wdas_cloud/wdas_cloud_sixteenth_dense_126x86x154_f32le_xfastest.raw', [126, 86, 154]],
    ['RICO LES lwc', 'les_at3d/rico122x106x39_lwc_122x106x39_f32le.raw', [122, 106, 39]],
    ['WRF QCLOUD', 'wrf_katrina_wrfpython/QCLOUD_t2_48x48x14_f32le.raw', [48, 48, 14]],
  ];
  const out: BenchGrid[] = [];
  for (const [name, rel, dims] of list) {
    const path = join(base, rel);
    if (!existsSync(path)) continue;
    const buf = readFileSync(path);
    const raw = new Float32Array(buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength));
    let max = 0;
    for (const v of raw) if (v > max) max = v;
    const density = max > 1 || max < 0.1 ? raw.map((v) => v / max) : raw;
    out.push({ name, dims, density });
  }
  return out;
}

export async function bench(argv: readonly string[], out: Output): Promise<number> {
  // --suite pathtrace (minutes; not part of 'all'): src/cli/bench/pathtrace.ts.
  if (wantsPathtraceSuite(argv)) return benchPathtrace(argv, out);
  const args = parseArgs(argv, ['--sizes', '--repeats', '--out', '--suite'], ['--quick', '--no-native', '--no-real']);
  const quick = args.flags.has('--quick');
  const suite = oneOf('--suite', flagString(args, '--suite'), ['all', 'orders', 'models'] as const, 'all');
  const sizes = (flagString(args, '--sizes') ?? (quick ? '32,64' : '32,64,128,256')).split(',').map(Number);
  if (sizes.some((s) => !Number.isInteger(s) || s < 1 || s > 512)) throw new UsageError('--sizes takes sizes 1..512, e.g. 64,128');
  const repeats = Number(flagString(args, '--repeats') ?? (quick ? 3 : 5));
  if (!Number.isInteger(repeats) || repeats < 1) throw new UsageError('--repeats must be a positive integer');
  const outDir = flagString(args, '--out') ?? 'bench/results';
  mkdirSync(outDir, { recursive: true });
  const core: Core = await loadCore();
  const exe = args.flags.has('--no-native') ? null : await findNative();
  const t0 = performance.now();
  const report: string[] = [];
  if (suite !== 'models') {
    // Up to 128^3: the models suite times the orders at 256^3 too (fewer repeats).
    const md = await benchOrders(core, exe, sizes.filter((s) => s <= (quick ? 64 : 128)), repeats, outDir, out);
    report.push('## Thesis orders (point light at 0,50,0)', '', md, '');
  }
  if (suite !== 'orders') {
    const tmp = mkdtempSync(join(tmpdir(), 'cloudview-bench-'));
    try {
      const light: Light = { kind: 'point', xyz: [30, 20, 40] };
      const sigmaT = MEDIUM_DEFAULTS.sigmaT;
      const grids: BenchGrid[] = sizes.map((n) => ({ name: `procedural ${n}^3`, dims: [n, n, n], density: proceduralCloud(n, n, n) }));
      if (!args.flags.has('--no-real') && !quick) grids.push(...realGrids());
      const opts: ModelBenchOptions = { repeats, sigmaT, light, native: exe, tmp,
        exactFullMax: 100 ** 3, imageMax: 140 ** 3, log: (l) => out.line(l) };
      const rows: ModelRow[] = [];
      for (const g of grids) rows.push(...benchGrid(core, g, opts));
      const mid = grids.find((g) => g.name === 'procedural 128^3') ?? grids[Math.min(grids.length - 1, 1)];
      const fast = fastPathRows(core, { ...mid, density: mid.density.slice() }, sigmaT, [3, 2, 4], [3, 10, 30, 100, 300, 1000, 1e4, 1e5]);
      const Tmid = core.shadeExact(mid.density, mid.dims, light, sigmaT, 0.25, { bricks: core.buildBricks(mid.density, mid.dims).bricks }).transmittance;
      const slices = sliceRows(core, mid, Tmid, light, sigmaT, [20, 50, 100, 200, 400]);
      const md = modelsTable(rows);
      const fastMd = ['| point light distance | physical model error (T RMSE vs exact) | shaded as a sun instead (T RMSE vs exact) |', '|---:|---:|---:|',
        ...fast.map((f) => `| ${f.distance} | ${f.modelError.toExponential(2)} | ${f.sunError.toExponential(2)} |`)].join('\n');
      const sliceMd = ['| slices | CPU render ms (240x180) | PSNR vs 400 slices (dB) |', '|---:|---:|---:|',
        ...slices.map((s) => `| ${s.slices} | ${s.ms.toFixed(1)} | ${Number.isFinite(s.psnr) ? s.psnr.toFixed(1) : 'inf'} |`)].join('\n');
      writeFileSync(join(outDir, 'models.json'), JSON.stringify({ date: new Date().toISOString(), node: process.version, light, sigmaT,
        repeats, rows, fastPath: fast, slices, sliceGrid: mid.name }, null, 1) + '\n');
      writeFileSync(join(outDir, 'models.md'), [md, '', fastMd, '', sliceMd, ''].join('\n'));
      writePlots(rows, outDir, mid.name);
      report.push(`## Light models (point light at 30,20,40; sigma_t ${sigmaT}); * = timed on a 20000-voxel subset and scaled`, '', md, '',
        `## Directional fast path (physical model, ${mid.name})`, '', fastMd, '', `## Render side (CPU renderer, ${mid.name}, exact light)`, '', sliceMd, '');
    } finally {
      rmSync(tmp, { recursive: true, force: true });
    }
  }
  // A single suite leaves the other suite's last tables in the report.
  if (suite === 'models' && existsSync(join(outDir, 'thesis-orders.md'))) {
    report.unshift('## Thesis orders (point light at 0,50,0)', '', readFileSync(join(outDir, 'thesis-orders.md'), 'utf8'), '');
  }
  const all = report.join('\n');
  writeFileSync(join(outDir, 'README.md'), `# Benchmark results\n\nWritten by \`npm run bench\` on ${new Date().toISOString()}, ${((performance.now() - t0) / 1000).toFixed(0)} s.\n\n${all}`);
  out.line('');
  out.line(all);
  out.line(`wrote ${outDir}/ (${((performance.now() - t0) / 1000).toFixed(0)} s)`);
  return 0;
}

function writePlots(rows: readonly ModelRow[], outDir: string, paretoGrid: string): void {
  const variants = [...new Set(rows.map((r) => r.variant))];
  const at = rows.filter((r) => r.grid === paretoGrid && r.rmseT > 0);
  const front = paretoFront(at.map((r) => ({ x: r.wasmMs, y: r.rmseT, label: r.variant })));
  // The front first (a line under the markers), then one marker colour per model.
  const series: Series[] = [{ name: 'Pareto front', points: front, markers: false },
    ...variants.map((v) => ({ name: v, line: false, points: at.filter((r) => r.variant === v).map((r) => ({ x: r.wasmMs, y: r.rmseT })) }))];
  writeFileSync(join(outDir, 'pareto.svg'), plot(series, { title: `Time vs error, ${paretoGrid} (wasm)`, xLabel: 'shading ms (log)',
    yLabel: 'transmittance RMSE vs exact h/4 (log)', logX: true, logY: true }));
  const growth: Series[] = variants.map((v) => ({ name: v, points: rows.filter((r) => r.variant === v && r.grid.startsWith('procedural'))
    .map((r) => ({ x: r.voxels, y: r.wasmMs })) }));
  writeFileSync(join(outDir, 'growth.svg'), plot(growth, { title: 'Shading time vs grid size (wasm)', xLabel: 'voxels (log)',
    yLabel: 'ms (log)', logX: true, logY: true }));
}
