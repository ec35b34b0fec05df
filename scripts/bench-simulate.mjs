// npm run bench:simulate: the core's LES. (1) ms per step against grid size, wasm (Node) and
// native (cc) in the same run; (2) the full BOMEX case (64 x 64 x 75, 3 simulated hours, wasm)
// with its statistics beside the ranges of Siebesma et al. 2003. Prints Markdown tables and
// writes bench/results/simulate.{json,md}. --quick: smaller grids and a 1-hour BOMEX at 32x32x75.
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { buildNative } from './native.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const { instantiateCore } = await import(join(root, 'dist', 'core', 'wasm.js'));
const { coreWasmBytes } = await import(join(root, 'dist', 'core', 'wasm-bytes.js'));
const { Simulation, SIM_CASES } = await import(join(root, 'dist', 'sim', 'simulation.js'));
const quick = process.argv.includes('--quick');
const outDir = join(root, 'bench', 'results');
mkdirSync(outDir, { recursive: true });

const median = (a) => { const s = [...a].sort((x, y) => x - y); const m = s.length >> 1; return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]); };
const exports = await instantiateCore(await coreWasmBytes());
const exe = buildNative('bench/les_native.c', 'les_native');

// (1) ms per step: BOMEX's physics (every term active) on each grid, a few spun-up steps
const sizes = quick ? [[32, 32, 32], [64, 64, 75]] : [[32, 32, 32], [64, 64, 75], [128, 128, 75]];
const WARM = 2, STEPS = quick ? 3 : 5;
const rows = [];
for (const size of sizes) {
  const sim = Simulation.create(exports, 'bomex', size, 1);
  const ms = [];
  for (let i = 0; i < WARM + STEPS; i++) {
    const t0 = performance.now();
    sim.step();
    if (i >= WARM) ms.push(performance.now() - t0);
  }
  sim.dispose();
  const nat = JSON.parse(execFileSync(exe, [String(SIM_CASES.indexOf('bomex')), ...size.map(String), '1', String(WARM + STEPS)]).toString());
  const nms = nat.ms.slice(WARM);
  const cells = size[0] * size[1] * size[2];
  rows.push({ size: size.join('x'), cells, wasm_ms: median(ms), native_ms: median(nms), ratio: median(ms) / median(nms),
    wasm_ns_per_cell: 1e6 * median(ms) / cells });
}
const t1 = ['| grid | cells | wasm ms/step | native ms/step | wasm/native | wasm ns/cell/step |', '|---|---:|---:|---:|---:|---:|',
  ...rows.map((r) => `| ${r.size} | ${r.cells} | ${r.wasm_ms.toFixed(1)} | ${r.native_ms.toFixed(1)} | ${r.ratio.toFixed(2)} | ${r.wasm_ns_per_cell.toFixed(0)} |`)].join('\n');
console.log(`LES ms per step (BOMEX physics, median of ${STEPS} steps after ${WARM}; one thread):\n\n${t1}\n`);

// (2) the full case
const size = quick ? [32, 32, 75] : [64, 64, 75], hours = quick ? 1 : 3, every = 600;
const sim = Simulation.create(exports, 'bomex', size, 1);
const records = [];
const wall0 = performance.now();
while (sim.time < hours * 3600 - 1e-6) {
  const next = (Math.floor(sim.time / every + 1e-9) + 1) * every;
  sim.step(next - sim.time);
  if (Math.abs(sim.time - next) < 1e-6) { const s = sim.stats(); delete s.profiles; records.push(s); }
}
const wall = (performance.now() - wall0) / 1000;
const last = sim.stats();
sim.dispose();
const from = Math.max(0, hours - 1) * 3600; // the last simulated hour
const window = records.filter((r) => r.time_s > from + 1e-6);
const mean = (k) => { const v = window.map((r) => r[k]).filter((x) => x !== null); return v.reduce((a, x) => a + x, 0) / v.length; };
// The intercomparison (Siebesma et al. 2003, J. Atmos. Sci. 60, 1201-1219): cloud base and top
// as issue 11 quotes them; the other ranges as recalled from its figures 2-4 (the paper is not
// in ../shared: not verified here, see docs/simulation.md).
const paper = {
  cloud_base_m: '~500', cloud_top_m: '1500-2000', cloud_cover: '~0.1-0.2 (recalled)', max_cloud_fraction: '~0.06-0.08 (recalled)',
  max_cloud_fraction_height_m: 'just above cloud base', lwp_g_m2: 'a few to ~10 (recalled)',
};
const stats = Object.fromEntries(Object.keys(paper).map((k) => [k, mean(k)]));
const t2 = ['| statistic (mean of the last simulated hour) | cloudview | Siebesma et al. 2003 |', '|---|---:|---|',
  ...Object.keys(paper).map((k) => `| ${k} | ${stats[k].toFixed(k === 'cloud_cover' || k === 'max_cloud_fraction' ? 3 : k === 'lwp_g_m2' ? 2 : 0)} | ${paper[k]} |`)].join('\n');
const head = `BOMEX ${size.join('x')}, ${hours} simulated hours (wasm, one thread): ${wall.toFixed(0)} s wall, ${last.step} steps, ${(1000 * wall / last.step).toFixed(0)} ms/step`;
console.log(`${head}\n\n${t2}\n`);
writeFileSync(join(outDir, 'simulate.json'), JSON.stringify({ date: new Date().toISOString(), node: process.version, quick,
  ms_per_step: rows, bomex: { size, hours, wall_s: wall, steps: last.step, stats, records } }, null, 1) + '\n');
writeFileSync(join(outDir, 'simulate.md'), `# LES\n\nWritten by \`npm run bench:simulate\` on ${new Date().toISOString()}${quick ? ' (--quick)' : ''}.\n\n` +
  `LES ms per step (BOMEX physics, median of ${STEPS} steps after ${WARM}; one thread):\n\n${t1}\n\n${head}\n\n${t2}\n`);
