// cloudview render FILE --model pathtrace [--spp N (64)] [--seed S (1)] [--max-depth D (0: unlimited)]
//   with the camera, image and radiance flags of --model physical (--sigma-t --albedo --g
//   --irradiance E (sun) | --intensity I (point light) --ambient A --exposure X --background R,G,B
//   --color R,G,B --optics ...), except the ray marcher's --slices, --jitter, --no-quantize and the
//   octave model's --ms, --octaves, --ambient-occlusion.
// The unbiased path tracer of the core (cv_render_pathtrace, Core.renderPathtrace): the ground
// truth for multiple scattering over exactly cv_render_physical's medium, light and camera
// (pixel for pixel). .pfm is linear radiance, .png the physical path's tone map. --json adds
// spp, seed, maxDepth, ms, capped paths and a noise estimate from the per-pixel second moments.
import { writeFile } from 'node:fs/promises';
import { PATHTRACE_DEFAULTS, type RenderView } from '../../core/scene.js';
import { loadCore } from '../load-core.js';
import { parseArgs, UsageError, type ParsedArgs } from '../args.js';
import { INPUT_FLAGS, readInput } from '../input.js';
import { OPTICS_FLAGS, modelField, opticsJson, opticsLine, parseOptics } from '../optics.js';
import { SPACING_BARE_FLAGS, SPACING_FLAGS } from '../spacing.js';
import { encodePfm, encodePng } from '../png.js';
import type { Output } from '../output.js';
import { parseLight } from './shade.js';
import { fileSunLight } from '../light-default.js';
import { EXPOSURE_DEFAULT, toneMapRgb8 } from '../../render/tonemap.js';
import { MEDIUM_FLAGS, commonArgs, mediumJson, number, parseMedium } from './render.js';

/** The path tracer's own flags. */
export const PATHTRACE_FLAGS = ['--spp', '--seed', '--max-depth'] as const;

/** Flags of the other render models that mean nothing to the path tracer. */
const NOT_PATHTRACE: Record<string, string> = {
  '--order': 'the thesis model\'s processing order',
  '--slices': 'the ray marcher\'s sample count (the path tracer samples free flights)',
  '--jitter': 'the ray marcher\'s sample offset',
  '--no-quantize': 'the viewer\'s texture quantisation (the path tracer reads the density unquantised)',
  '--ms': 'the octave approximation of multiple scattering (the path tracer scatters for real)',
  '--octaves': 'the octave approximation of multiple scattering',
  '--ambient-occlusion': 'the octave model\'s sky occlusion (the path tracer occludes the sky for real)',
  '--sky': 'the page\'s sky gradient (the path tracer\'s scene is the medium alone, on --background)',
  '--ground': 'the page\'s ground plane (the path tracer\'s scene is the medium alone, on --background)',
};

/**
 * True when argv asks for `--model pathtrace` (render.ts then hands the whole command here);
 * a usage error when it gives a path tracer flag to another model.
 */
export function wantsPathtrace(argv: readonly string[]): boolean {
  let model: string | undefined;
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--') break;
    if (a === '--model') model = argv[++i];
    else if (a.startsWith('--model=')) model = a.slice('--model='.length);
  }
  if (model === 'pathtrace') return true;
  const given = argv.find((a) => PATHTRACE_FLAGS.some((f) => a === f || a.startsWith(`${f}=`)));
  if (given) throw new UsageError(`${given.split('=')[0]} applies to --model pathtrace, not ${model ?? 'thesis'}`);
  return false;
}

function integer(args: ParsedArgs, flag: string, fallback: number, lo: number, hi: number): number {
  return number(args, flag, fallback, (x) => Number.isInteger(x) && x >= lo && x <= hi, `an integer in ${lo}..${hi}`);
}

export interface NoiseEstimate {
  /** Mean radiance over pixels and channels, and its standard error (null below 2 spp). */
  imageMean: number;
  imageMeanSe: number | null;
  /** Median over pixels with radiance > 0 of the relative standard error of the pixel (null below 2 spp or none lit). */
  medianRelSe: number | null;
  pixelsLit: number;
}

/**
 * The noise of a path-traced image from its per-pixel sums and sums of squares (spp samples):
 * per channel se = sqrt((sumSq / spp - mean^2) / (spp - 1)); a pixel's se is the mean of its
 * channels' (the channels of one sample are correlated: an upper bound for their mean);
 * the image mean's se is sqrt(sum of pixel se^2) / pixels (pixels are independent).
 */
export function noiseEstimate(sum: Float32Array, sumSq: Float32Array, spp: number): NoiseEstimate {
  const pixels = sum.length / 3;
  let total = 0, variance = 0, lit = 0;
  const rel: number[] = [];
  for (let p = 0; p < pixels; p++) {
    let m = 0, se = 0;
    for (let c = 0; c < 3; c++) {
      const mc = sum[3 * p + c] / spp;
      const vc = spp > 1 ? Math.max(0, sumSq[3 * p + c] / spp - mc * mc) * spp / (spp - 1) : 0;
      m += mc / 3;
      se += Math.sqrt(vc / spp) / 3;
    }
    total += m;
    variance += se * se;
    if (m > 0) {
      lit++;
      rel.push(se / m);
    }
  }
  rel.sort((a, b) => a - b);
  const median = rel.length ? (rel.length % 2 ? rel[(rel.length - 1) / 2] : (rel[rel.length / 2 - 1] + rel[rel.length / 2]) / 2) : null;
  return {
    imageMean: total / pixels,
    imageMeanSe: spp > 1 ? Math.sqrt(variance) / pixels : null,
    medianRelSe: spp > 1 ? median : null,
    pixelsLit: lit,
  };
}

/** The medium for --json, without the octave model's numbers (the path tracer ignores them). */
function pathtraceMedium(m: Parameters<typeof mediumJson>[0]) {
  const { ms: _ms, octaves: _octaves, octaveA: _a, octaveB: _b, octaveC: _c, ambientOcclusion: _q, ...rest } = mediumJson(m);
  return rest;
}

export async function renderPathtrace(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--light', '--sun', '--model', '--order', '--camera', '--target', '--up', '--fov',
    '--size', '--slices', '--jitter', '--color', '--intensity', '--background', '-o', '--out', ...MEDIUM_FLAGS,
    ...INPUT_FLAGS, ...SPACING_FLAGS, ...OPTICS_FLAGS, ...PATHTRACE_FLAGS], ['--json', '--no-quantize', '--sky', '--ground', ...SPACING_BARE_FLAGS]);
  for (const [flag, what] of Object.entries(NOT_PATHTRACE)) {
    if (args.flags.has(flag)) throw new UsageError(`${flag} does not apply to --model pathtrace (it sets ${what})`);
  }
  let light = parseLight(args);
  const spp = integer(args, '--spp', PATHTRACE_DEFAULTS.spp, 1, 0xffffffff);
  const seed = integer(args, '--seed', PATHTRACE_DEFAULTS.seed, 0, 0xffffffff);
  const maxDepth = integer(args, '--max-depth', PATHTRACE_DEFAULTS.maxDepth, 0, 0x7fffffff);
  const { eye, target, up, fovDeg, lightColor, background, width, height, outFile, format } = commonArgs(args);
  const exposure = number(args, '--exposure', EXPOSURE_DEFAULT, (x) => x >= 0 && x <= 1e6, 'a number in [0, 1e6]');
  if (format === 'pfm' && args.flags.has('--exposure')) {
    throw new UsageError('--exposure tone-maps .png output; a .pfm holds linear radiance');
  }
  const opticsFlags = parseOptics(args);
  const input = await readInput(args);
  const sun = await fileSunLight(args, input);
  if (sun) light = sun.light;
  const field = await modelField(input, args, true, opticsFlags);
  const medium = parseMedium(args, light, field);

  const core = await loadCore();
  const { grid, spacing, density } = field;
  const { replaced, clamped } = core.sanitize(density);
  const majorants = core.pathtraceMajorants(density, grid.dims);
  const view: RenderView = { eye, target, up, fovDeg, lightColor, lightIntensity: 1, background };
  const image = core.renderPathtrace(density, grid.dims, view, medium, width, height, { spp, seed, maxDepth, majorants, spacing });
  const noise = noiseEstimate(image.sum, image.sumSq, spp);
  const bytes = format === 'png' ? encodePng(width, height, toneMapRgb8(image.rgb, exposure)) : encodePfm(width, height, image.rgb);
  await writeFile(outFile, bytes);

  const power = light.kind === 'point' ? `intensity ${medium.intensity}` : `irradiance ${medium.irradiance}`;
  out.line(`${grid.name}: ${grid.dims.join(' x ')}, ${light.kind} light at ${light.xyz.join(', ')}, ${power}`);
  if (sun) out.line(sun.line);
  if (replaced || clamped) out.line(`  replaced ${replaced} NaN/Inf values, clamped ${clamped} values outside [0, 1]`);
  out.line(opticsLine(field));
  out.line(`  medium: sigma_t ${medium.sigmaT}, albedo ${medium.albedo}, g ${medium.g}, sky ${medium.ambient}`);
  out.line(`  path tracer: ${spp} spp, seed ${seed}, ${maxDepth ? `at most ${maxDepth} scattering events` : 'unlimited scattering'}; `
    + `${image.ms.toFixed(0)} ms (${image.usPerSample.toFixed(2)} us per sample per pixel), ${image.meanEvents.toFixed(2)} scattering events per path`
    + `${image.capped ? `, ${image.capped} paths cut at the step cap` : ''}`);
  if (noise.medianRelSe !== null) {
    out.line(`  noise: image mean ${noise.imageMean.toPrecision(5)} +- ${noise.imageMeanSe!.toPrecision(2)}, median relative error per lit pixel ${(100 * noise.medianRelSe).toFixed(2)}%`);
  }
  out.line(`  render ${width}x${height}, camera ${eye.join(',')} -> ${target.join(',')}, fov ${fovDeg}`);
  out.line(`  wrote ${outFile} (${format === 'png' ? `tone-mapped, exposure ${exposure}` : 'linear radiance'})`);
  out.json({
    command: 'render', file: grid.name, format: grid.format, model: 'pathtrace', dims: grid.dims, spacing: spacing ?? null, light,
    sun: sun?.sun ?? null, medium: pathtraceMedium(medium), camera: eye, target, up, fovDeg, size: [width, height], lightColor, background,
    exposure: format === 'png' ? exposure : null, replaced, clamped,
    spp, seed, maxDepth, ms: image.ms, majorantMs: image.majorantMs, usPerSample: image.usPerSample, paths: image.paths,
    capped: image.capped, meanEvents: image.meanEvents, noise,
    out: outFile, outFormat: format, ...opticsJson(field, opticsFlags),
  }, args.flags.has('--json'));
  return 0;
}

