// The LES through wasm (src/sim/simulation.ts) and the CLI: the same fields as the native
// build bit for bit, `cloudview simulate`'s NRRD series and statistics, and its errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { readFile, readdir } from 'node:fs/promises';
import { join } from 'node:path';
import { root, spawnCli, tempDir, readNrrdFile } from '../helpers.mjs';
import { buildNative } from '../../scripts/native.mjs';
import { instantiateCore } from '../../dist/core/wasm.js';
import { coreWasmBytes } from '../../dist/core/wasm-bytes.js';
import { Simulation, SIM_CASES } from '../../dist/sim/simulation.js';

const exports = await instantiateCore(await coreWasmBytes());

test('wasm and native give bit-identical fields (same case, size, seed, steps)', () => {
  const exe = buildNative('bench/les_native.c', 'les_native');
  for (const [caseName, seed, steps] of [['thermal', 5, 30], ['bomex', 2, 4]]) {
    const size = caseName === 'bomex' ? [16, 16, 20] : [16, 16, 24];
    const native = JSON.parse(execFileSync(exe, [String(SIM_CASES.indexOf(caseName)), ...size.map(String), String(seed), String(steps)], { cwd: root }).toString());
    const sim = Simulation.create(exports, caseName, size, seed);
    for (let i = 0; i < steps; i++) sim.step();
    assert.equal(sim.hash().toString(16).padStart(16, '0'), native.hash, `${caseName}: wasm vs native hash`);
    assert.equal(sim.time, native.time_s, `${caseName}: simulated time`);
    sim.dispose();
  }
});

test('a different seed gives a different field; dispose returns the memory', () => {
  const before = exports.cv_sbrk(0);
  const a = Simulation.create(exports, 'thermal', [16, 16, 24], 1);
  for (let i = 0; i < 5; i++) a.step();
  const ha = a.hash();
  a.dispose();
  assert.equal(exports.cv_sbrk(0), before);
  const b = Simulation.create(exports, 'thermal', [16, 16, 24], 2);
  for (let i = 0; i < 5; i++) b.step();
  assert.notEqual(b.hash(), ha);
  b.dispose();
  assert.throws(() => b.step(), /disposed/);
});

test('bad sizes, cases and sources are named', () => {
  assert.throws(() => Simulation.create(exports, 'thermal', [14, 16, 16]), /14x16x16 not accepted.*prime factors 2, 3 and 5/);
  assert.throws(() => Simulation.create(exports, 'storm', [16, 16, 16]), /unknown case "storm"/);
  const s = Simulation.create(exports, 'thermal', [16, 16, 16]);
  assert.throws(() => s.setSources([{ x: 0, y: 0, radius: 0, heatFlux: 0.1, moistureFlux: 0 }]), /radius > 0/);
  s.setSources([{ x: 400, y: 400, radius: 100, heatFlux: 0.3, moistureFlux: 1e-4 }]);
  s.dispose();
});

test('cloudview simulate writes a ql time series with metre spacings and its statistics', async () => {
  const dir = tempDir();
  const prefix = join(dir, 'th');
  const r = spawnCli(['simulate', '--case', 'thermal', '--size', '16,16,24', '--steps', '20', '--every', '10', '-o', prefix]);
  assert.equal(r.status, 0, r.stderr);
  const files = (await readdir(dir)).sort();
  assert.deepEqual(files, ['th-0000.nrrd', 'th-0001.nrrd', 'th-0002.nrrd', 'th.json']);
  const grid = await readNrrdFile(join(dir, 'th-0002.nrrd'));
  assert.deepEqual([...grid.dims], [16, 16, 24]);
  assert.deepEqual([...grid.spacing], [100, 100, 100]); // 1600 x 1600 x 2400 m over 16 x 16 x 24
  const stats = JSON.parse(await readFile(`${prefix}.json`, 'utf8'));
  assert.equal(stats.outputs.length, 3);
  assert.deepEqual(stats.outputs.map((o) => o.step), [0, 10, 20]);
  const last = stats.outputs[2];
  for (const k of ['time_s', 'cloud_cover', 'max_cloud_fraction', 'lwp_g_m2', 'ql_max', 'ms_per_step']) assert.equal(typeof last[k], 'number', k);
  assert.equal(last.profiles.thl.length, 24);
  assert.ok(last.profiles.thl[0] > 299 && last.profiles.thl[0] < 302, `surface thl ${last.profiles.thl[0]}`);
  // the field in the file is the simulation's: its maximum is the statistics' ql_max
  let m = 0;
  for (const v of grid.data) m = Math.max(m, v);
  assert.equal(m, Math.fround(last.ql_max));
});

test('cloudview simulate --json prints one line per output; usage errors name the flag', async () => {
  const dir = tempDir();
  const r = spawnCli(['simulate', '--case', 'bubble', '--size', '16,16,16', '--hours', '0.01', '--every-s', '18', '--json', '-o', join(dir, 'b')]);
  assert.equal(r.status, 0, r.stderr);
  const lines = r.stdout.trim().split('\n').map((l) => JSON.parse(l));
  assert.deepEqual(lines.map((l) => l.time_s), [0, 18, 36]);
  for (const [argv, re] of [
    [['--steps', '3', '--hours', '1'], /one of --steps N or --hours H/],
    [['--steps', '3'], /-o PREFIX is required/],
    [['--steps', '0', '-o', 'x'], /--steps must be an integer/],
    [['--steps', '3', '--case', 'storm', '-o', 'x'], /--case/],
    [['--steps', '3', '--size', '16,16', '-o', 'x'], /--size must be NX,NY,NZ/],
  ]) {
    const e = spawnCli(['simulate', ...argv]);
    assert.equal(e.status, 2, argv.join(' '));
    assert.match(e.stderr, re);
  }
  const bad = spawnCli(['simulate', '--steps', '3', '--size', '14,16,16', '-o', join(dir, 'x')]);
  assert.equal(bad.status, 1);
  assert.match(bad.stderr, /14x16x16 not accepted/);
});
