// cloudview shade FILE (--light X,Y,Z | --sun X,Y,Z) [--model thesis] [--order quick|radix|slab]
//                      [--field intensity|transmittance] [-o OUT.nrrd] [--json]
import { writeFile } from 'node:fs/promises';
import { gridStats } from '../../formats/grid.js';
import { writeNrrd } from '../../formats/nrrd.js';
import { ORDERS, type Light, type Order } from '../../core/cloudview.js';
import { loadCore } from '../load-core.js';
import { flagString, oneOf, parseArgs, parseVec3, UsageError, type ParsedArgs } from '../args.js';
import { INPUT_FLAGS, readGrid } from '../input.js';
import type { Output } from '../output.js';

export const MODELS = ['thesis'] as const;
export const FIELDS = ['intensity', 'transmittance'] as const;

export function parseLight(args: ParsedArgs): Light {
  const point = flagString(args, '--light');
  const sun = flagString(args, '--sun');
  if ((point === undefined) === (sun === undefined)) {
    throw new UsageError('give exactly one of --light X,Y,Z (point light) or --sun X,Y,Z (direction toward the sun)');
  }
  if (point !== undefined) return { kind: 'point', xyz: parseVec3('--light', point) };
  const xyz = parseVec3('--sun', sun!);
  if (xyz.every((v) => v === 0)) throw new UsageError('--sun must not be the zero vector');
  return { kind: 'directional', xyz };
}

export async function shade(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--light', '--sun', '--model', '--order', '--field', '-o', '--out', ...INPUT_FLAGS], ['--json']);
  const light = parseLight(args);
  const model = oneOf('--model', flagString(args, '--model'), MODELS, 'thesis');
  const order: Order = oneOf('--order', flagString(args, '--order'), ORDERS, 'radix');
  const field = oneOf('--field', flagString(args, '--field'), FIELDS, 'intensity');
  const outFile = flagString(args, '-o') ?? flagString(args, '--out');
  if (outFile !== undefined && !outFile.endsWith('.nrrd')) throw new UsageError(`-o must name a .nrrd file, found "${outFile}"`);

  const grid = await readGrid(args);
  const core = await loadCore();
  const density = grid.data.slice();
  const { replaced, clamped } = core.sanitize(density);
  const result = core.shadeThesis(density, grid.dims, light, order);
  const values = field === 'intensity' ? result.intensity : result.transmittance;
  if (outFile !== undefined) {
    await writeFile(outFile, writeNrrd({ dims: grid.dims, data: values, spacing: grid.spacing },
      { content: `cloudview ${model} ${field} (${light.kind} ${light.xyz.join(',')}, order ${order})` }));
  }
  const s = gridStats(values);
  const n = density.length;
  out.line(`${grid.name}: ${grid.dims.join(' x ')}, ${light.kind} light at ${light.xyz.join(', ')}`);
  if (replaced || clamped) out.line(`  replaced ${replaced} NaN/Inf values, clamped ${clamped} values outside [0, 1]`);
  out.line(`  ${model} model, ${order} order: ${result.ms.toFixed(2)} ms (${(result.peakBytes / n).toFixed(2)} bytes/voxel)`);
  out.line(`  ${field}: min ${s.min.toPrecision(6)}  max ${s.max.toPrecision(6)}  mean ${s.mean.toPrecision(6)}`);
  if (outFile !== undefined) out.line(`  wrote ${outFile}`);
  out.json({
    command: 'shade', file: grid.name, format: grid.format, model, order, field, dims: grid.dims,
    light, ms: result.ms, replaced, clamped, bytesPerVoxel: result.peakBytes / n,
    min: s.min, max: s.max, mean: s.mean, out: outFile ?? null,
  }, args.flags.has('--json'));
  return 0;
}
