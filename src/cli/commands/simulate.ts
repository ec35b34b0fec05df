// cloudview simulate [--case bomex|thermal|bubble|dry] [--size NX,NY,NZ] (--steps N | --hours H)
//                    [--every K | --every-s SECONDS] [--seed S] -o PREFIX [--json]
// Runs the core's large-eddy simulation and writes ql (kg/kg) as float32 NRRD PREFIX-NNNN.nrrd
// (z up, spacings in metres: a time series for the viewer and the other commands) and the
// statistics of every output to PREFIX.json.
import { mkdir, writeFile } from 'node:fs/promises';
import { dirname } from 'node:path';
import { writeNrrd } from '../../formats/nrrd.js';
import { instantiateCore } from '../../core/wasm.js';
import { coreWasmBytes } from '../../core/wasm-bytes.js';
import { SIM_CASES, SIM_DEFAULT_CASE, SIM_DEFAULT_SEED, SIM_DEFAULT_SIZE, SIM_FIELD_META, Simulation, type LesExports, type SimStats } from '../../sim/simulation.js';
import { flagString, oneOf, parseArgs, UsageError } from '../args.js';
import type { Output } from '../output.js';

/** Simulated seconds between outputs when neither --every nor --every-s is given. */
const DEFAULT_EVERY_S: Record<string, number> = { bomex: 600, thermal: 60, bubble: 30, dry: 60 };
const MAX_STEPS = 10_000_000;
const MAX_HOURS = 240;

function positiveNumber(flag: string, s: string | undefined, max: number, integer: boolean): number | undefined {
  if (s === undefined) return undefined;
  const v = Number(s);
  if (!Number.isFinite(v) || v <= 0 || v > max || (integer && !Number.isInteger(v))) {
    throw new UsageError(`${flag} must be ${integer ? 'an integer' : 'a number'} in (0, ${max}], found "${s}"`);
  }
  return v;
}

function parseSize(s: string | undefined): [number, number, number] | undefined {
  if (s === undefined) return undefined;
  const parts = s.split(',').map(Number);
  if (parts.length !== 3 || !parts.every((v) => Number.isInteger(v) && v >= 4)) {
    throw new UsageError(`--size must be NX,NY,NZ (integers >= 4), found "${s}"`);
  }
  return parts as [number, number, number];
}

export async function simulate(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--case', '--size', '--steps', '--hours', '--every', '--every-s', '--seed', '-o', '--out'], ['--json']);
  if (args.positional.length) throw new UsageError(`simulate takes no file, found "${args.positional[0]}"`);
  const caseName = oneOf('--case', flagString(args, '--case'), SIM_CASES, SIM_DEFAULT_CASE);
  const size = parseSize(flagString(args, '--size')) ?? SIM_DEFAULT_SIZE[caseName];
  const steps = positiveNumber('--steps', flagString(args, '--steps'), MAX_STEPS, true);
  const hours = positiveNumber('--hours', flagString(args, '--hours'), MAX_HOURS, false);
  if ((steps === undefined) === (hours === undefined)) throw new UsageError('give one of --steps N or --hours H');
  const everySteps = positiveNumber('--every', flagString(args, '--every'), MAX_STEPS, true);
  let everyS = positiveNumber('--every-s', flagString(args, '--every-s'), MAX_HOURS * 3600, false);
  if (everySteps !== undefined && everyS !== undefined) throw new UsageError('give at most one of --every K or --every-s SECONDS');
  if (everySteps === undefined && everyS === undefined) everyS = DEFAULT_EVERY_S[caseName];
  const seedText = flagString(args, '--seed');
  const seed = seedText === undefined ? SIM_DEFAULT_SEED : Number(seedText);
  if (!Number.isInteger(seed) || seed < 0 || seed > 0xffffffff) throw new UsageError(`--seed must be an integer in [0, 4294967295], found "${seedText}"`);
  const prefix = flagString(args, '-o') ?? flagString(args, '--out');
  if (!prefix) throw new UsageError('-o PREFIX is required (writes PREFIX-NNNN.nrrd and PREFIX.json)');
  const json = args.flags.has('--json');

  const core = (await instantiateCore(await coreWasmBytes())) as unknown as LesExports;
  const sim = Simulation.create(core, caseName, size, seed);
  const [dx, dy, dz] = sim.spacing;
  if (!json) out.line(`simulate ${caseName} ${size.join('x')} (${dx} x ${dy} x ${dz} m cells), seed ${seed}`);
  await mkdir(dirname(prefix) || '.', { recursive: true });
  const records: SimStats[] = [];
  const endTime = hours !== undefined ? hours * 3600 : Infinity;
  const done = () => (steps !== undefined ? sim.steps >= steps : sim.time >= endTime - 1e-6);
  const emit = async () => {
    const index = records.length;
    const file = `${prefix}-${String(index).padStart(4, '0')}.nrrd`;
    await writeFile(file, writeNrrd({ dims: sim.dims, data: sim.ql(), spacing: sim.spacing },
      { content: `cloudview simulate ${caseName} t=${sim.time.toFixed(1)}s step=${sim.steps}`, keyValues: SIM_FIELD_META }));
    const rec = sim.stats();
    records.push(rec);
    if (json) out.line(JSON.stringify({ file, ...rec, profiles: undefined }));
    else out.line(`${file}: t ${rec.time_s.toFixed(0)} s, step ${rec.step}, cloud base ${fmt(rec.cloud_base_m)} m, top ${fmt(rec.cloud_top_m)} m, cover ${rec.cloud_cover.toFixed(3)}, LWP ${rec.lwp_g_m2.toFixed(2)} g/m2, ${rec.ms_per_step.toFixed(1)} ms/step`);
  };
  await emit(); // the initial state
  let nextTime = everyS !== undefined ? everyS : Infinity;
  while (!done()) {
    // Steps end exactly on output times and on the end time.
    const cap = Math.min(nextTime, endTime) - sim.time;
    sim.step(cap > 1e-9 ? cap : 1e9);
    const due = everySteps !== undefined ? sim.steps % everySteps === 0 : sim.time >= nextTime - 1e-6;
    if (due || done()) {
      await emit();
      if (everyS !== undefined) while (nextTime <= sim.time + 1e-6) nextTime += everyS;
    }
  }
  const summary = { case: caseName, size, spacing_m: sim.spacing, seed, steps: sim.steps, time_s: sim.time, ms_per_step: sim.msPerStep, outputs: records };
  await writeFile(`${prefix}.json`, JSON.stringify(summary, null, 1) + '\n');
  if (!json) out.line(`${records.length} outputs, ${sim.steps} steps, ${sim.msPerStep.toFixed(1)} ms/step; statistics in ${prefix}.json`);
  sim.dispose();
  return 0;
}

function fmt(v: number | null): string { return v === null ? '-' : v.toFixed(0); }
