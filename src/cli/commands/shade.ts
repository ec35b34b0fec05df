// cloudview shade FILE [--light X,Y,Z | --sun X,Y,Z|auto (default: the file's sun)] [--model thesis|thesis-physical|physical|exact]
//                      [--order quick|radix|slab] [--sigma-t S] [--step H]
//                      [--field intensity|transmittance] [-o OUT.nrrd] [--json]
import { writeFile } from 'node:fs/promises';
import { gridStats } from '../../formats/grid.js';
import { writeNrrd } from '../../formats/nrrd.js';
import { ORDERS, MEDIUM_DEFAULTS, type Light, type Order } from '../../core/scene.js';
import { MODELS, shadeModel } from '../../core/models.js';
import { loadCore } from '../load-core.js';
import { flagString, oneOf, parseArgs, parseVec3, UsageError, type ParsedArgs } from '../args.js';
import { INPUT_FLAGS, readInput } from '../input.js';
import { SPACING_BARE_FLAGS, SPACING_FLAGS } from '../spacing.js';
import { OPTICS_FLAGS, modelField, opticsJson, opticsLine, parseOptics } from '../optics.js';
import type { Output } from '../output.js';
import { fileSunLight, provisionalSun, wantsFileSun } from '../light-default.js';

export { MODELS };
/** render's radiance flags, accepted by shade too (see render --help). */
const RADIANCE_FLAGS = ['--irradiance', '--intensity', '--albedo', '--g', '--ms', '--octaves', '--ambient', '--ambient-occlusion'];
export const FIELDS = ['intensity', 'transmittance'] as const;

export function parseLight(args: ParsedArgs): Light {
  const point = flagString(args, '--light');
  const sun = flagString(args, '--sun');
  if (point !== undefined && sun !== undefined) {
    throw new UsageError('give at most one of --light X,Y,Z (point light) or --sun X,Y,Z|auto (direction toward the sun; neither: the file\'s sun)');
  }
  // Neither, or --sun auto: the file's sun, set once the file is read (fileSunLight, src/cli/light-default.ts).
  if (wantsFileSun(args)) return provisionalSun();
  if (point !== undefined) return { kind: 'point', xyz: parseVec3('--light', point) };
  const xyz = parseVec3('--sun', sun!);
  if (xyz.every((v) => v === 0)) throw new UsageError('--sun must not be the zero vector');
  return { kind: 'directional', xyz };
}

export async function shade(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--light', '--sun', '--model', '--order', '--field', '--sigma-t', '--step', '-o', '--out',
    ...RADIANCE_FLAGS, ...INPUT_FLAGS, ...SPACING_FLAGS, ...OPTICS_FLAGS], ['--json', ...SPACING_BARE_FLAGS]);
  let light = parseLight(args);
  const model = oneOf('--model', flagString(args, '--model'), MODELS, 'thesis');
  const order: Order = oneOf('--order', flagString(args, '--order'), ORDERS, 'radix');
  const thesisLike = model === 'thesis' || model === 'thesis-physical';
  const field = oneOf('--field', flagString(args, '--field'), FIELDS, thesisLike ? 'intensity' : 'transmittance');
  if (!thesisLike && field === 'intensity') throw new UsageError(`--field intensity is the thesis models' I_K; model ${model} gives transmittance`);
  if (!thesisLike && flagString(args, '--order') !== undefined) throw new UsageError(`--order applies to the thesis models, not ${model}`);
  const userSigmaT = positive(args, '--sigma-t', MEDIUM_DEFAULTS.sigmaT, 1e6);
  const opticsFlags = parseOptics(args);
  if (model === 'thesis' && flagString(args, '--sigma-t') !== undefined) throw new UsageError('--sigma-t applies to thesis-physical, physical and exact (the thesis model has its own constant)');
  const stepH = positive(args, '--step', 0.25, 1);
  // render's light and medium flags are accepted, so that one command line serves both; they
  // shape the radiance, not the transmittance, and are only checked and echoed here.
  const radiance: Record<string, number> = {};
  for (const f of RADIANCE_FLAGS) {
    if (flagString(args, f) !== undefined) radiance[f.slice(2)] = positive(args, f, 0, 1e12);
  }
  if (radiance.irradiance !== undefined && light.kind === 'point') throw new UsageError('--irradiance goes with --sun; a point light takes --intensity');
  if (model !== 'exact' && flagString(args, '--step') !== undefined) throw new UsageError('--step applies to the exact model');
  if (model === 'exact' && !(stepH >= 1e-3)) throw new UsageError('--step must be in [0.001, 1] voxels');
  const outFile = flagString(args, '-o') ?? flagString(args, '--out');
  if (outFile !== undefined && !outFile.endsWith('.nrrd')) throw new UsageError(`-o must name a .nrrd file, found "${outFile}"`);

  const input = await readInput(args);
  const sun = await fileSunLight(args, input);
  if (sun) light = sun.light;
  const mf = await modelField(input, args, model !== 'thesis', opticsFlags);
  const { grid, spacing, note, density } = mf;
  if (mf.sigmaT !== null && flagString(args, '--sigma-t') !== undefined) {
    throw new UsageError(`--sigma-t is per unit density; ${grid.meta.variable} has physical optics (extinction from its water): scale it with --extinction-scale K, or use --optics density`);
  }
  const sigmaT = mf.sigmaT ?? userSigmaT;
  const core = await loadCore();
  const { replaced, clamped } = core.sanitize(density);
  const result = shadeModel(core, model, density, grid.dims, light, { order, sigmaT, stepH, spacing });
  const values = field === 'intensity' ? result.intensity! : result.transmittance;
  if (outFile !== undefined) {
    await writeFile(outFile, writeNrrd({ dims: grid.dims, data: values, spacing: grid.spacing },
      { content: `cloudview ${model} ${field} (${light.kind} ${light.xyz.join(',')}${thesisLike ? `, order ${order}` : ''}${model !== 'thesis' ? `, sigma_t ${sigmaT}` : ''})` }));
  }
  const s = gridStats(values);
  const n = density.length;
  out.line(`${grid.name}: ${grid.dims.join(' x ')}, ${light.kind} light at ${light.xyz.join(', ')}`);
  if (sun) out.line(sun.line);
  if (replaced || clamped) out.line(`  replaced ${replaced} NaN/Inf values, clamped ${clamped} values outside [0, 1]`);
  if (grid.meta.resampled) out.line(`  resampled: ${grid.meta.resampled}`);
  if (model !== 'thesis') out.line(opticsLine(mf));
  out.line(`  voxels: ${spacing ? `spacing ${spacing.join(', ')} (true proportions)` : 'cubic'}${note ? ` (${note})` : ''}`);
  out.line(`  ${model} model${thesisLike ? `, ${order} order` : ''}: ${result.ms.toFixed(2)} ms (${(result.peakBytes / n).toFixed(2)} bytes/voxel)`);
  out.line(`  ${field}: min ${s.min.toPrecision(6)}  max ${s.max.toPrecision(6)}  mean ${s.mean.toPrecision(6)}`);
  if (outFile !== undefined) out.line(`  wrote ${outFile}`);
  out.json({
    command: 'shade', file: grid.name, format: grid.format, model, order: thesisLike ? order : null, field, dims: grid.dims,
    sigmaT: model === 'thesis' ? null : sigmaT, step: model === 'exact' ? stepH : null, radiance,
    light, sun: sun?.sun ?? null, spacing: spacing ?? null, resampled: grid.meta.resampled ?? null, ms: result.ms, replaced, clamped, bytesPerVoxel: result.peakBytes / n,
    min: s.min, max: s.max, mean: s.mean, out: outFile ?? null, ...opticsJson(mf, opticsFlags),
  }, args.flags.has('--json'));
  return 0;
}

function positive(args: ParsedArgs, flag: string, fallback: number, max: number): number {
  const s = flagString(args, flag);
  if (s === undefined) return fallback;
  const v = Number(s);
  if (s.trim() === '' || !Number.isFinite(v) || v < 0 || v > max) throw new UsageError(`${flag} must be a number in [0, ${max}], found "${s}"`);
  return v;
}
