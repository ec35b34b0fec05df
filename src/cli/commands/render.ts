// cloudview render FILE [--light X,Y,Z | --sun X,Y,Z|auto (default: the file's sun)] --camera EX,EY,EZ -o OUT.png|OUT.pfm
//   [--target X,Y,Z] [--up X,Y,Z] [--fov DEG] [--size WxH] [--slices N] [--jitter J]
//   [--color R,G,B] [--intensity X] [--background R,G,B] [--no-quantize]
//   [--model thesis|physical|exact] [--order quick|radix|slab] [--json]
//   physical and exact only: [--irradiance E (sun) | --intensity I (point light)] [--sigma-t S]
//   [--albedo A] [--g G] [--ms 0|1|volume] [--octaves N] [--ambient A] [--ambient-occlusion Q]
//   [--exposure X] [--sky] [--ground]
// thesis: shades with the thesis model, then draws the emission image with the CPU reference
// renderer (cv_render, the same math as the WebGL2 viewer). physical / exact: the model gives
// the light's transmittance T per voxel, then cv_render_physical draws linear radiance
// (single scattering + octave multiple scattering + sky ambient, the viewer's physical path);
// .pfm is that radiance, .png is tone-mapped (src/render/tonemap.ts).
import { PARTICLES } from '../../optics/droplets.js';
import { writeFile } from 'node:fs/promises';
import { quantize8, type Core } from '../../core/cloudview.js';
import { MEDIUM_DEFAULTS, MEDIUM_MAX_OCTAVES, MEDIUM_MIN_R2, ORDERS, RENDER_DEFAULTS, RENDER_MAX_PIXELS, RENDER_MAX_SLICES,
  type Light, type Medium, type Order, type RenderView, type Sky, type Spacing } from '../../core/scene.js';
import { voxelSizes } from '../../core/voxel-size.js';
import { densityOf, upAxisOf, type Grid } from '../../formats/grid.js';
import { SKY_COLOURS, skyRadiances } from '../../sky/sky-colours.js';
import { loadCore } from '../load-core.js';
import { flagString, oneOf, parseArgs, parseVec3, UsageError, type ParsedArgs } from '../args.js';
import { INPUT_FLAGS, readInput } from '../input.js';
import { OPTICS_FLAGS, modelField, opticsJson, opticsLine, parseOptics, type ModelField } from '../optics.js';
import { SPACING_BARE_FLAGS, SPACING_FLAGS, shadingGrid } from '../spacing.js';
import { encodePfm, encodePng, toRgb8 } from '../png.js';
import type { Output } from '../output.js';
import { parseLight } from './shade.js';
import { fileSunLight } from '../light-default.js';
import { EXPOSURE_DEFAULT, toneMapRgb8 } from '../../render/tonemap.js';
import { quantizeHalf, quantizeHalfSigned } from '../../render/half.js';
import { renderPathtrace, wantsPathtrace } from './render-pathtrace.js';

/** thesis: the 2004 emission model; physical, exact: radiance from the light's transmittance. */
export const RENDER_MODELS = ['thesis', 'physical', 'exact', 'pathtrace'] as const;
type RenderModel = (typeof RENDER_MODELS)[number];
/** Flags of the radiance path only. */
/** Opt-in sky behind the cloud (the page's): a horizon-to-zenith gradient; --ground adds the
 * ground plane at the bottom of the grid's box (and implies --sky). */
export const SKY_FLAGS = ['--sky', '--ground'] as const;

export const MEDIUM_FLAGS = ['--irradiance', '--sigma-t', '--albedo', '--g', '--ms', '--octaves', '--ambient',
  '--ambient-occlusion', '--exposure'] as const;

type Vec3 = [number, number, number];

/** The core rejects eye and target coordinates beyond this (CV_RENDER_MAX_COORD). */
const MAX_COORD = 1e9;
const DEFAULT_SIZE: [number, number] = [512, 512];

function vec(args: ParsedArgs, flag: string, fallback: Vec3 | undefined): Vec3 | undefined {
  const s = flagString(args, flag);
  return s === undefined ? fallback : parseVec3(flag, s);
}

function nonNegative(flag: string, v: Vec3): Vec3 {
  if (v.some((x) => x < 0)) throw new UsageError(`${flag} components must be >= 0, found "${v.join(',')}"`);
  return v;
}

export function number(args: ParsedArgs, flag: string, fallback: number, ok: (x: number) => boolean, range: string): number {
  const s = flagString(args, flag);
  if (s === undefined) return fallback;
  const x = s.trim() === '' ? NaN : Number(s);
  if (!Number.isFinite(x) || !ok(x)) throw new UsageError(`${flag} must be ${range}, found "${s}"`);
  return x;
}

export function parseSize(s: string | undefined): [number, number] {
  if (s === undefined) return DEFAULT_SIZE;
  const m = /^(\d+)[xX](\d+)$/.exec(s.trim());
  const w = m ? Number(m[1]) : NaN, h = m ? Number(m[2]) : NaN;
  if (!m || !(w >= 1) || !(h >= 1) || w * h > RENDER_MAX_PIXELS) {
    throw new UsageError(`--size expects WxH with W, H >= 1 and at most ${RENDER_MAX_PIXELS} pixels (e.g. 512x512), found "${s}"`);
  }
  return [w, h];
}

const len = (v: Vec3) => Math.hypot(v[0], v[1], v[2]);

/** The checks cv_render makes on the camera, as usage errors. */
function checkCamera(eye: Vec3, target: Vec3, up: Vec3): void {
  for (const [flag, v] of [['--camera', eye], ['--target', target]] as const) {
    if (v.some((x) => Math.abs(x) > MAX_COORD)) throw new UsageError(`${flag} coordinates must be within +-${MAX_COORD}`);
  }
  const f: Vec3 = [target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]];
  if (len(f) === 0) throw new UsageError('--camera and --target must differ');
  if (len(up) === 0) throw new UsageError('--up must not be the zero vector');
  const fl = len(f), ul = len(up);
  const c: Vec3 = [(f[1] * up[2] - f[2] * up[1]) / (fl * ul), (f[2] * up[0] - f[0] * up[2]) / (fl * ul),
    (f[0] * up[1] - f[1] * up[0]) / (fl * ul)];
  if (!(len(c) >= 1e-6)) throw new UsageError('--up must not be parallel to the view direction (--target minus --camera)');
}

/** The camera, image and output flags both paths share. */
export function commonArgs(args: ParsedArgs) {
  const eye = vec(args, '--camera', undefined);
  if (!eye) throw new UsageError('missing --camera EX,EY,EZ (the eye position in world units)');
  const target = vec(args, '--target', [0, 0, 0])!;
  const up = vec(args, '--up', [...RENDER_DEFAULTS.up])!;
  checkCamera(eye, target, up);
  const fovDeg = number(args, '--fov', RENDER_DEFAULTS.fovDeg, (x) => x > 0 && x < 180, 'a number of degrees in (0, 180)');
  const slices = number(args, '--slices', RENDER_DEFAULTS.slices,
    (x) => Number.isInteger(x) && x >= 1 && x <= RENDER_MAX_SLICES, `an integer in 1..${RENDER_MAX_SLICES}`);
  const jitter = number(args, '--jitter', RENDER_DEFAULTS.jitter, (x) => x >= 0 && x < 1, 'a number in [0, 1)');
  const lightColor = nonNegative('--color', vec(args, '--color', [...RENDER_DEFAULTS.lightColor])!);
  const background = nonNegative('--background', vec(args, '--background', [...RENDER_DEFAULTS.background])!);
  const [width, height] = parseSize(flagString(args, '--size'));
  const quantize = !args.flags.has('--no-quantize');
  const outFile = flagString(args, '-o') ?? flagString(args, '--out');
  if (outFile === undefined) throw new UsageError('missing -o OUT.png (or OUT.pfm)');
  const lower = outFile.toLowerCase();
  const format = lower.endsWith('.png') ? 'png' : lower.endsWith('.pfm') ? 'pfm' : null;
  if (!format) throw new UsageError(`-o must name a .png or .pfm file, found "${outFile}"`);
  return { eye, target, up, fovDeg, slices, jitter, lightColor, background, width, height, quantize, outFile, format };
}

export async function render(argv: readonly string[], out: Output): Promise<number> {
  if (wantsPathtrace(argv)) return renderPathtrace(argv, out); // --model pathtrace: render-pathtrace.ts
  const args = parseArgs(argv, ['--light', '--sun', '--model', '--order', '--camera', '--target', '--up', '--fov',
    '--size', '--slices', '--jitter', '--color', '--intensity', '--background', '-o', '--out', ...MEDIUM_FLAGS,
    ...INPUT_FLAGS, ...SPACING_FLAGS, ...OPTICS_FLAGS], ['--json', '--no-quantize', ...SKY_FLAGS, ...SPACING_BARE_FLAGS]);
  let light = parseLight(args);
  const model = oneOf('--model', flagString(args, '--model'), RENDER_MODELS, 'thesis');
  if (model !== 'thesis') return renderRadiance(args, out, model, light);
  for (const f of [...MEDIUM_FLAGS, ...OPTICS_FLAGS, ...SKY_FLAGS]) {
    if (args.flags.has(f)) throw new UsageError(`${f} applies to --model physical|exact, not thesis`);
  }
  const order: Order = oneOf('--order', flagString(args, '--order'), ORDERS, 'radix');
  const { eye, target, up, fovDeg, slices, jitter, lightColor, background, width, height, quantize, outFile, format } = commonArgs(args);
  const lightIntensity = number(args, '--intensity', RENDER_DEFAULTS.lightIntensity, (x) => x >= 0, 'a number >= 0');

  const input = await readInput(args);
  const sun = await fileSunLight(args, input);
  if (sun) light = sun.light;
  const { grid, spacing } = shadingGrid(input.grid, args);
  const core = await loadCore();
  const density = densityOf(grid);
  const { replaced, clamped } = core.sanitize(density);
  const shaded = core.shadeThesis(density, grid.dims, light, order, spacing);
  let lightField = shaded.intensity;
  if (quantize) {
    lightField = quantize8(lightField);
  } else {
    for (let i = 0; i < lightField.length; i++) lightField[i] = Math.min(1, Math.max(0, lightField[i]));
  }
  const rho = quantize ? quantize8(density) : density;
  const view: RenderView = { eye, target, up, fovDeg, slices, jitter, lightColor, lightIntensity, background };
  const image = core.render(rho, lightField, grid.dims, view, width, height, spacing);
  const bytes = format === 'png' ? encodePng(width, height, toRgb8(image.rgb)) : encodePfm(width, height, image.rgb);
  await writeFile(outFile, bytes);

  out.line(`${grid.name}: ${grid.dims.join(' x ')}, ${light.kind} light at ${light.xyz.join(', ')}`);
  if (sun) out.line(sun.line);
  if (replaced || clamped) out.line(`  replaced ${replaced} NaN/Inf values, clamped ${clamped} values outside [0, 1]`);
  out.line(`  ${model} model, ${order} order: ${shaded.ms.toFixed(2)} ms`);
  out.line(`  render ${width}x${height}, ${slices} slices, camera ${eye.join(',')} -> ${target.join(',')}, fov ${fovDeg}: ${image.ms.toFixed(1)} ms${quantize ? '' : ' (not quantized)'}`);
  out.line(`  wrote ${outFile}`);
  out.json({
    command: 'render', file: grid.name, format: grid.format, model, order, dims: grid.dims, spacing: spacing ?? null, light, sun: sun?.sun ?? null,
    camera: eye, target, up, fovDeg, size: [width, height], slices, jitter, lightColor, lightIntensity,
    background, quantized: quantize, replaced, clamped, shadeMs: shaded.ms, renderMs: image.ms,
    out: outFile, outFormat: format,
  }, args.flags.has('--json'));
  return 0;
}

// --- physically based radiance: --model physical|exact ------------------------------------

type ShadeT = (density: Float32Array, dims: readonly [number, number, number], light: Light, sigmaT: number,
  spacing: Spacing | undefined) => { transmittance: Float32Array; ms?: number };

/** The exact model's march step, in voxels (Core.shadeExact's stepH; 0.25 is its typical value). */
const EXACT_STEP_VOXELS = 0.25;

/** The model's transmittance function on Core, or a clear error while that model is not in
 * this build. physical: Core.shadePhysical(density, dims, light, sigmaT); exact:
 * Core.shadeExact(density, dims, light, sigmaT, stepH, { bricks }) with the grid's bricks. */
function transmittanceModel(core: Core, model: Exclude<RenderModel, 'thesis'>): ShadeT {
  const name = model === 'physical' ? 'shadePhysical' : 'shadeExact';
  const c = core as unknown as Record<string, unknown>;
  const fn = c[name];
  if (typeof fn !== 'function' || (model === 'exact' && typeof c.buildBricks !== 'function')) {
    throw new Error(`model ${model} is not built yet (Core.${name} is missing from this build); --model thesis works`);
  }
  if (model === 'physical') return (density, dims, light, sigmaT, spacing) => fn.call(core, density, dims, light, sigmaT, { spacing });
  return (density, dims, light, sigmaT, spacing) => {
    const { bricks } = (c.buildBricks as (d: Float32Array, g: readonly [number, number, number]) => { bricks: Uint8Array })
      .call(core, density, dims);
    return fn.call(core, density, dims, light, sigmaT, EXACT_STEP_VOXELS, { bricks, spacing });
  };
}

/**
 * The medium flags; each value checked as cv_render_physical does, as a usage error. With
 * physical optics (`field.sigmaT` set) sigma_t is the field's and albedo and g default to the
 * particles' (src/optics/droplets.ts); --sigma-t is then refused (--extinction-scale scales it).
 */
export function parseMedium(args: ParsedArgs, light: Light, field?: Pick<ModelField, 'sigmaT' | 'optics'>): Medium {
  const d = {
    ...MEDIUM_DEFAULTS,
    // As the page draws (src/view/state.ts scattering(), DEFAULT_STATE.ms): cloud droplets'
    // albedo and g, and the multiple-scattering volume, for a density field too.
    albedo: PARTICLES.liquid.albedo, g: PARTICLES.liquid.g, ms: 'volume' as const,
    // Physical optics: real optical depths, and the field's own particles.
    ...(field?.sigmaT != null ? { sigmaT: field.sigmaT, albedo: field.optics.albedo!, g: field.optics.g! } : {}),
  };
  if (field?.sigmaT != null && args.flags.has('--sigma-t')) {
    throw new UsageError('--sigma-t is per unit density; this field has physical optics (extinction from its water content): scale it with --extinction-scale K, or use --optics density');
  }
  const point = light.kind === 'point';
  if (point && args.flags.has('--irradiance')) {
    throw new UsageError('--irradiance is the sun\'s (--sun); a point light (--light) takes --intensity I (radiant intensity)');
  }
  if (!point && args.flags.has('--intensity')) {
    throw new UsageError('--intensity is a point light\'s radiant intensity (--light); the sun (--sun) takes --irradiance E');
  }
  const big = 1e30;
  const ms = flagString(args, '--ms');
  if (ms !== undefined && ms !== '0' && ms !== '1' && ms !== 'volume') throw new UsageError(`--ms must be 0, 1 or volume, found "${ms}"`);
  return {
    light,
    irradiance: number(args, '--irradiance', d.irradiance, (x) => x >= 0 && x <= big, 'a number in [0, 1e30]'),
    intensity: number(args, '--intensity', d.intensity, (x) => x >= 0 && x <= big, 'a number in [0, 1e30]'),
    sigmaT: number(args, '--sigma-t', d.sigmaT, (x) => x >= 0 && x <= 1e6, 'a number in [0, 1e6]'),
    albedo: number(args, '--albedo', d.albedo, (x) => x >= 0 && x <= 1, 'a number in [0, 1]'),
    g: number(args, '--g', d.g, (x) => x > -1 && x < 1, 'a number in (-1, 1)'),
    ms: ms === undefined ? d.ms : ms === 'volume' ? 'volume' : ms === '1',
    octaves: number(args, '--octaves', d.octaves, (x) => Number.isInteger(x) && x >= 1 && x <= MEDIUM_MAX_OCTAVES,
      `an integer in 1..${MEDIUM_MAX_OCTAVES}`),
    ambient: number(args, '--ambient', d.ambient, (x) => x >= 0 && x <= big, 'a number in [0, 1e30]'),
    ambientOcclusion: number(args, '--ambient-occlusion', d.ambientOcclusion, (x) => x >= 0 && x <= 64, 'a number in [0, 64]'),
  };
}

/** The page's sky for --sky / --ground: its colours shown as at the page at this exposure, scaled
 * with the light's irradiance at the grid's centre (src/sky/sky-colours.ts); up is the grid's
 * up axis, the ground the bottom of its box. */
function cliSky(grid: Grid, spacing: Spacing | undefined, medium: Medium, lightColor: readonly number[], exposure: number, ground: boolean): Sky {
  const upAxis = upAxisOf(grid.format, grid.meta) === 'y' ? 1 : 2;
  const up: [number, number, number] = upAxis === 1 ? [0, 1, 0] : [0, 0, 1];
  const h = voxelSizes(grid.dims, spacing);
  const l = medium.light.xyz, r2 = l[0] ** 2 + l[1] ** 2 + l[2] ** 2;
  const E = medium.light.kind === 'point' ? (medium.intensity ?? MEDIUM_DEFAULTS.intensity) / Math.max(r2, MEDIUM_MIN_R2)
    : medium.irradiance ?? MEDIUM_DEFAULTS.irradiance;
  const scale = (E * Math.max(...lightColor)) / MEDIUM_DEFAULTS.irradiance;
  return { up, ...skyRadiances(exposure, scale), groundAlbedo: ground ? SKY_COLOURS.groundAlbedo : null,
    groundLevel: -grid.dims[upAxis] * h[upAxis] / 2 };
}

/** The medium's numbers for --json (the light is reported on its own). */
export function mediumJson(m: Medium): Omit<Medium, 'light'> {
  const { light: _light, ...rest } = m;
  return rest;
}

async function renderRadiance(args: ParsedArgs, out: Output, model: Exclude<RenderModel, 'thesis'>, light: Light): Promise<number> {
  if (args.flags.has('--order')) throw new UsageError('--order applies to --model thesis only');
  const { eye, target, up, fovDeg, slices, jitter, lightColor, background, width, height, quantize, outFile, format } = commonArgs(args);
  const opticsFlags = parseOptics(args);
  const input = await readInput(args);
  const sun = await fileSunLight(args, input);
  if (sun) light = sun.light;
  const field = await modelField(input, args, true, opticsFlags);
  const medium = parseMedium(args, light, field);
  const exposure = number(args, '--exposure', EXPOSURE_DEFAULT, (x) => x >= 0 && x <= 1e6, 'a number in [0, 1e6]');
  if (format === 'pfm' && args.flags.has('--exposure')) {
    throw new UsageError('--exposure tone-maps .png output; a .pfm holds linear radiance');
  }

  const core = await loadCore();
  const shadeT = transmittanceModel(core, model);
  const { grid, spacing, density } = field;
  const { replaced, clamped } = core.sanitize(density);
  const t0 = performance.now();
  const shaded = shadeT(density, grid.dims, light, medium.sigmaT!, spacing);
  const shadeMs = shaded.ms ?? performance.now() - t0;
  // What the viewer's RG16F texture holds (src/render/half.ts), unless --no-quantize.
  const rho = quantize ? quantizeHalf(density) : density;
  const T = quantize ? quantizeHalf(shaded.transmittance) : shaded.transmittance;
  const view: RenderView = { eye, target, up, fovDeg, slices, jitter, lightColor, lightIntensity: 1, background };
  // --ms volume: the multiple-scattering volume for this light (wasm/multiscatter.c).
  const msv = medium.ms === 'volume'
    ? core.shadeMultiscatter(density, shaded.transmittance, grid.dims, light, medium.sigmaT!, medium.albedo!, medium.g!, { spacing })
    : null;
  const M = msv ? (quantize ? quantizeHalfSigned(msv.multiscatter) : msv.multiscatter) : undefined;
  const sky = args.flags.has('--sky') || args.flags.has('--ground') ? cliSky(grid, spacing, medium, lightColor, exposure, args.flags.has('--ground')) : undefined;
  if (sky && args.flags.has('--background')) throw new UsageError('--background is the flat background; --sky and --ground replace it');
  const image = core.renderPhysical(rho, T, grid.dims, view, medium, width, height, spacing, M, sky);
  const bytes = format === 'png' ? encodePng(width, height, toneMapRgb8(image.rgb, exposure)) : encodePfm(width, height, image.rgb);
  await writeFile(outFile, bytes);

  const power = light.kind === 'point' ? `intensity ${medium.intensity}` : `irradiance ${medium.irradiance}`;
  out.line(`${grid.name}: ${grid.dims.join(' x ')}, ${light.kind} light at ${light.xyz.join(', ')}, ${power}`);
  if (sun) out.line(sun.line);
  if (replaced || clamped) out.line(`  replaced ${replaced} NaN/Inf values, clamped ${clamped} values outside [0, 1]`);
  out.line(opticsLine(field));
  out.line(`  ${model} model (transmittance): ${shadeMs.toFixed(2)} ms`);
  if (msv) out.line(`  multiple-scattering volume: ${msv.ms.toFixed(2)} ms (level ${msv.level}, ${msv.cycles} V-cycles)`);
  out.line(`  medium: sigma_t ${medium.sigmaT}, albedo ${medium.albedo}, g ${medium.g}, ${medium.ms === 'volume' ? 'multiple-scattering volume' : medium.ms ? `${medium.octaves} octaves` : 'single scattering'}, ambient ${medium.ambient} (occlusion T^${medium.ambientOcclusion})`);
  out.line(`  render ${width}x${height}, ${slices} slices, camera ${eye.join(',')} -> ${target.join(',')}, fov ${fovDeg}: ${image.ms.toFixed(1)} ms${quantize ? '' : ' (not quantized)'}`);
  out.line(`  wrote ${outFile} (${format === 'png' ? `tone-mapped, exposure ${exposure}` : 'linear radiance'})`);
  out.json({
    command: 'render', file: grid.name, format: grid.format, model, dims: grid.dims, spacing: spacing ?? null, light, sun: sun?.sun ?? null, medium: mediumJson(medium),
    camera: eye, target, up, fovDeg, size: [width, height], slices, jitter, lightColor, background, sky: sky ?? null,
    exposure: format === 'png' ? exposure : null, quantized: quantize, replaced, clamped, shadeMs, renderMs: image.ms,
    ...(msv ? { multiscatterMs: msv.ms } : {}),
    out: outFile, outFormat: format, ...opticsJson(field, opticsFlags),
  }, args.flags.has('--json'));
  return 0;
}
