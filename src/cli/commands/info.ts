// cloudview info FILE [--json] [--clouds [--connectivity 6|26] [--threshold T]]: what a grid
// file holds; --clouds also counts its separate clouds (connected non-empty voxels, wasm/clouds.c).
import { gridStats } from '../../formats/grid.js';
import { labelClouds, type CloudExports } from '../../core/clouds.js';
import { instantiateCore } from '../../core/wasm.js';
import { coreWasmBytes } from '../../core/wasm-bytes.js';
import { flagString, parseArgs, UsageError } from '../args.js';
import { INPUT_FLAGS, readInput } from '../input.js';
import { timePlaceInfo } from '../light-default.js';
import type { Output } from '../output.js';

export async function info(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, [...INPUT_FLAGS, '--connectivity', '--threshold'], ['--json', '--clouds']);
  if (!args.flags.has('--clouds') && (args.flags.has('--connectivity') || args.flags.has('--threshold'))) {
    throw new UsageError('--connectivity and --threshold go with --clouds');
  }
  const input = await readInput(args);
  const grid = input.grid;
  const s = gridStats(grid.data);
  const where = await timePlaceInfo(input);
  // Multi-variable files (NetCDF) list their variables; single-field formats have one.
  const m = grid.meta;
  const result = {
    command: 'info', file: grid.name, format: grid.format, dims: grid.dims, valueType: grid.valueType,
    variables: m.variables ? m.variables.split(',') : [m.variable ?? 'density'],
    variable: m.variable ?? 'density', units: m.units ?? null, times: m.times ? Number(m.times) : 1,
    spacing: grid.spacing, spacingUnits: m.spacingUnits ?? null,
    // Heights of uneven levels (WRF eta levels, stretched LES grids), rising, in spacing units.
    levels: grid.levels ?? null,
    // Where the spacing and levels came from (src/formats/coordinates.ts, wrf.ts): meta lines, or null.
    coordinates: {
      horizontal: m.horizontal ?? null, vertical: m.vertical ?? null, flipped: m.flipped ?? null,
      notes: m.coordinates ?? null, horizontalSpacing: m.horizontalSpacing ?? null,
    },
    min: s.min, max: s.max, mean: s.mean, nonEmpty: s.nonEmpty, nonFinite: s.nonFinite,
    // Where and when (src/sky/file-time-place.ts): place, time per step, the sun per step, or why not.
    ...where.json,
    ...(args.flags.has('--clouds') ? { clouds: await cloudsOf(grid, args) } : {}),
  };
  out.line(`${grid.name}: ${grid.format}, ${grid.dims.join(' x ')} ${grid.valueType}, spacing ${grid.spacing.join(', ')}`);
  if (m.variables) out.line(`  variables: ${m.variables.split(',').join(', ')}; showing ${m.variable ?? '?'}${m.units ? ` (${m.units})` : ''}, ${m.times ?? 1} time step(s)`);
  if (grid.levels) out.line(`  level heights: ${grid.levels.length}, ${grid.levels[0].toPrecision(4)} .. ${grid.levels[grid.levels.length - 1].toPrecision(4)}${m.spacingUnits ? ` ${m.spacingUnits}` : ''}`);
  for (const key of ['horizontal', 'vertical', 'flipped', 'coordinates'] as const) if (m[key]) out.line(`  ${key}: ${m[key]}`);
  for (const l of where.lines) out.line(l);
  out.line(`  min ${s.min}  max ${s.max}  mean ${s.mean}`);
  out.line(`  non-empty ${(s.nonEmpty * 100).toFixed(2)}%${s.nonFinite ? `, ${s.nonFinite} NaN/Inf values` : ''}`);
  if (result.clouds) {
    const c = result.clouds;
    out.line(`  clouds: ${c.count} (${c.connectivity}-connected, values > ${c.threshold})${c.count ? `; largest ${c.largest.map((l) => `${l.voxels} voxels in ${l.box.slice(3).map((v, a) => v - l.box[a] + 1).join('x')}`).join(', ')}` : ''}`);
  }
  out.json(result, args.flags.has('--json'));
  return 0;
}

/** The field's separate clouds: how many, and the largest five (voxels, box, mass). */
async function cloudsOf(grid: { data: Float32Array; dims: [number, number, number] }, args: ReturnType<typeof parseArgs>) {
  const conn = flagString(args, '--connectivity') ?? '26';
  if (conn !== '6' && conn !== '26') throw new UsageError(`--connectivity must be 6 or 26, found "${conn}"`);
  const t = flagString(args, '--threshold') ?? '0';
  const threshold = Number(t);
  if (!(threshold >= 0 && threshold < 1)) throw new UsageError(`--threshold must be a number in [0, 1), found "${t}"`);
  const x = (await instantiateCore(await coreWasmBytes())) as unknown as CloudExports;
  const r = labelClouds(x, grid.data, grid.dims, { threshold, connectivity: conn === '6' ? 6 : 26 });
  const largest = [...r.clouds].sort((a, b) => b.voxels - a.voxels || a.label - b.label).slice(0, 5);
  return { count: r.count, connectivity: Number(conn), threshold, largest };
}
