// cloudview bench: time against accuracy for the thesis model's processing orders, in wasm
// (this process) and native (the same C built with cc), on seeded procedural clouds.
// Prints a Markdown table and writes bench/results/thesis-orders.{json,md}.
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { proceduralCloud } from '../../formats/procedural.js';
import { ORDERS, type Core, type Light, type Order } from '../../core/cloudview.js';
import { loadCore } from '../load-core.js';
import { flagString, parseArgs, UsageError } from '../args.js';
import type { Output } from '../output.js';

const ORDER_CODE: Record<Order, number> = { quick: 0, radix: 1, slab: 2 };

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
  const args = [file, String(n), String(n), String(n), light.kind === 'point' ? '0' : '1',
    ...light.xyz.map(String), String(ORDER_CODE[order]), String(repeats)];
  const out = execFileSync(exe, args, { encoding: 'utf8', maxBuffer: 1 << 20 });
  return (JSON.parse(out) as { ms: number[] }).ms;
}

async function findNative(): Promise<string | null> {
  try {
    // scripts/native.mjs lives outside dist/; the path is resolved at run time.
    const url = new URL('../../../scripts/native.mjs', import.meta.url);
    const mod = await import(url.href) as { buildNative(main: string, name: string): string };
    return mod.buildNative('bench/native_bench.c', 'native_bench');
  } catch (e) {
    process.stderr.write(`bench: native build unavailable (${(e as Error).message}); wasm only\n`);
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

export async function bench(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--sizes', '--repeats', '--out'], ['--quick', '--no-native']);
  const quick = args.flags.has('--quick');
  const sizes = (flagString(args, '--sizes') ?? (quick ? '32,64' : '64,128')).split(',').map(Number);
  if (sizes.some((s) => !Number.isInteger(s) || s < 1 || s > 512)) throw new UsageError('--sizes takes sizes 1..512, e.g. 64,128');
  const repeats = Number(flagString(args, '--repeats') ?? (quick ? 3 : 5));
  if (!Number.isInteger(repeats) || repeats < 1) throw new UsageError('--repeats must be a positive integer');
  const outDir = flagString(args, '--out') ?? 'bench/results';
  const light: Light = { kind: 'point', xyz: [0, 50, 0] };

  const core: Core = await loadCore();
  const exe = args.flags.has('--no-native') ? null : await findNative();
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
  out.line('');
  out.line(md);
  mkdirSync(outDir, { recursive: true });
  const meta = { date: new Date().toISOString(), node: process.version, light, repeats, model: 'thesis',
    grid: 'proceduralCloud(n, n, n, seed 7)' };
  writeFileSync(join(outDir, 'thesis-orders.json'), JSON.stringify({ ...meta, rows }, null, 1) + '\n');
  writeFileSync(join(outDir, 'thesis-orders.md'), md + '\n');
  out.line(`\nwrote ${join(outDir, 'thesis-orders.json')} and thesis-orders.md`);
  return 0;
}
