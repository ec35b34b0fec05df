// cloudview render FILE (--light X,Y,Z | --sun X,Y,Z) --camera EX,EY,EZ -o OUT.png|OUT.pfm
//   [--target X,Y,Z] [--up X,Y,Z] [--fov DEG] [--size WxH] [--slices N] [--jitter J]
//   [--color R,G,B] [--intensity X] [--background R,G,B] [--no-quantize] [--model thesis]
//   [--order quick|radix|slab] [--json]
// Shades with the thesis model, then draws the image with the CPU reference renderer
// (cv_render, the same math as the WebGL2 viewer).
import { writeFile } from 'node:fs/promises';
import { ORDERS, RENDER_DEFAULTS, RENDER_MAX_PIXELS, RENDER_MAX_SLICES, quantize8, type Order,
  type RenderView } from '../../core/cloudview.js';
import { loadCore } from '../load-core.js';
import { flagString, oneOf, parseArgs, parseVec3, UsageError, type ParsedArgs } from '../args.js';
import { INPUT_FLAGS, readGrid } from '../input.js';
import { encodePfm, encodePng, toRgb8 } from '../png.js';
import type { Output } from '../output.js';
import { MODELS, parseLight } from './shade.js';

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

function number(args: ParsedArgs, flag: string, fallback: number, ok: (x: number) => boolean, range: string): number {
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

export async function render(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--light', '--sun', '--model', '--order', '--camera', '--target', '--up', '--fov',
    '--size', '--slices', '--jitter', '--color', '--intensity', '--background', '-o', '--out', ...INPUT_FLAGS],
  ['--json', '--no-quantize']);
  const light = parseLight(args);
  const model = oneOf('--model', flagString(args, '--model'), MODELS, 'thesis');
  const order: Order = oneOf('--order', flagString(args, '--order'), ORDERS, 'radix');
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
  const lightIntensity = number(args, '--intensity', RENDER_DEFAULTS.lightIntensity, (x) => x >= 0, 'a number >= 0');
  const background = nonNegative('--background', vec(args, '--background', [...RENDER_DEFAULTS.background])!);
  const [width, height] = parseSize(flagString(args, '--size'));
  const quantize = !args.flags.has('--no-quantize');
  const outFile = flagString(args, '-o') ?? flagString(args, '--out');
  if (outFile === undefined) throw new UsageError('missing -o OUT.png (or OUT.pfm)');
  const lower = outFile.toLowerCase();
  const format = lower.endsWith('.png') ? 'png' : lower.endsWith('.pfm') ? 'pfm' : null;
  if (!format) throw new UsageError(`-o must name a .png or .pfm file, found "${outFile}"`);

  const grid = await readGrid(args);
  const core = await loadCore();
  const density = grid.data.slice();
  const { replaced, clamped } = core.sanitize(density);
  const shaded = core.shadeThesis(density, grid.dims, light, order);
  let lightField = shaded.intensity;
  if (quantize) {
    lightField = quantize8(lightField);
  } else {
    for (let i = 0; i < lightField.length; i++) lightField[i] = Math.min(1, Math.max(0, lightField[i]));
  }
  const rho = quantize ? quantize8(density) : density;
  const view: RenderView = { eye, target, up, fovDeg, slices, jitter, lightColor, lightIntensity, background };
  const image = core.render(rho, lightField, grid.dims, view, width, height);
  const bytes = format === 'png' ? encodePng(width, height, toRgb8(image.rgb)) : encodePfm(width, height, image.rgb);
  await writeFile(outFile, bytes);

  out.line(`${grid.name}: ${grid.dims.join(' x ')}, ${light.kind} light at ${light.xyz.join(', ')}`);
  if (replaced || clamped) out.line(`  replaced ${replaced} NaN/Inf values, clamped ${clamped} values outside [0, 1]`);
  out.line(`  ${model} model, ${order} order: ${shaded.ms.toFixed(2)} ms`);
  out.line(`  render ${width}x${height}, ${slices} slices, camera ${eye.join(',')} -> ${target.join(',')}, fov ${fovDeg}: ${image.ms.toFixed(1)} ms${quantize ? '' : ' (not quantized)'}`);
  out.line(`  wrote ${outFile}`);
  out.json({
    command: 'render', file: grid.name, format: grid.format, model, order, dims: grid.dims, light,
    camera: eye, target, up, fovDeg, size: [width, height], slices, jitter, lightColor, lightIntensity,
    background, quantized: quantize, replaced, clamped, shadeMs: shaded.ms, renderMs: image.ms,
    out: outFile, outFormat: format,
  }, args.flags.has('--json'));
  return 0;
}
