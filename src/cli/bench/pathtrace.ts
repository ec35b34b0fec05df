// cloudview bench --suite pathtrace: time against image error of every real-time radiance model,
// measured against a converged render of the unbiased path tracer (Core.renderPathtrace) at the
// same camera, sun and medium, on real clouds at cloud optical depths, for a high and a low sun.
//
// Per (cloud, sun): one reference (its own noise estimated from the per-pixel second moments and
// reported), the cloud pixels (primary-ray optical depth > CLOUD_TAU, marched here in JS through
// the trilinear field, independently of the core), then every model's image (the CLI's render
// path: the model's transmittance, half-float textures, cv_render_physical) and its errors: the
// mean radiance ratio over cloud pixels, the RMSE over cloud pixels and the RMSE of 8x8 block
// means, both relative to the reference's mean radiance over cloud pixels (raw, and with the
// reference's own noise variance subtracted). Sky and background are 0: only sunlight, so single
// scattering, the octave sum and the multiple-scattering volume answer the same question.
// A check of the comparison itself: the path tracer limited to one scattering event against the
// real-time single-scattering images (--no-single skips it).
// Writes bench/results/pathtrace.{json,md}, pathtrace-pareto.svg and, for the high sun,
// side-by-side PNGs in bench/results/images/.
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { fileURLToPath } from 'node:url';
import { join, basename } from 'node:path';
import type { Core } from '../../core/cloudview.js';
import type { Light, Medium, RenderView, Spacing } from '../../core/scene.js';
import { upAxisOf } from '../../formats/grid.js';
import { voxelSizes } from '../../core/voxel-size.js';
import { quantizeHalf, quantizeHalfSigned } from '../../render/half.js';
import { toneMapRgb8 } from '../../render/tonemap.js';
import { flagString, parseArgs, UsageError } from '../args.js';
import { INPUT_FLAGS, readInput } from '../input.js';
import { loadCore } from '../load-core.js';
import { OPTICS_FLAGS, modelField, parseOptics } from '../optics.js';
import type { Output } from '../output.js';
import { encodePng } from '../png.js';
import { SPACING_BARE_FLAGS, SPACING_FLAGS } from '../spacing.js';
import { paretoFront, plot, type Series } from './svg.js';

type Vec3 = [number, number, number];

/** A cloud pixel: optical depth along its primary ray above this. */
export const CLOUD_TAU = 0.1;
/** Block size of the block-mean error. */
export const BLOCK = 8;
/** A block counts when at least this fraction of its pixels are cloud pixels. */
export const BLOCK_MIN_FRACTION = 0.5;
/** The issue's targets. */
export const TARGETS = { meanRatio: 0.1, relRmse: 0.2, blockRelRmse: 0.2 };
/** Droplets (and the Disney cloud's stated medium): albedo and HG g. */
export const ALBEDO = 0.99999;
export const G = 0.85;
/** The Disney cloud's density path: extinction per unit density per world unit. */
export const DISNEY_SIGMA_T = 300;
/** Sun elevations (degrees above the horizon); the sun's azimuth is the camera's plus SUN_AZIMUTH_DEG. */
export const SUNS = [{ name: 'high', elevationDeg: 60 }, { name: 'low', elevationDeg: 15 }] as const;
export const SUN_AZIMUTH_DEG = 90;
/** Irradiance of the sun (the CLI's default). */
const IRRADIANCE = 3;
const FOV_DEG = 45;
/** The camera: this far above the horizontal through the box centre, from the south-west (degrees). */
const CAMERA_ELEVATION_DEG = 30;
const CAMERA_AZIMUTH_DEG = 35;
const FIT = 0.85;
/** Ray-marcher samples per voxel (along the finest axis) of the real-time images (default). */
export const SAMPLES_PER_VOXEL = 2;

export interface PtCloud {
  name: string;
  /** Path relative to the repository root. */
  file: string;
  /** Extra CLI flags for reading it (--var, --optics ...). */
  argv: string[];
  /** sigma_t of the density path (ignored with physical optics). */
  sigmaT: number;
  /** In --quick. */
  quick: boolean;
  /** Samples per pixel of the full run's reference. */
  spp: number;
  /** The path as listed (for the report). */
  rel?: string;
}

const SHARED = '../shared/data/real/les_at3d/';
export const CLOUDS: readonly PtCloud[] = [
  { name: 'Disney cloud', file: 'tests/fixtures/real/wdas_cloud_sixteenth.vdb', argv: ['--optics', 'density'], sigmaT: DISNEY_SIGMA_T, quick: true, spp: 256 },
  { name: 'RICO LES 32x37x26', file: 'tests/fixtures/real/rico32x37x26.txt', argv: [], sigmaT: 0, quick: true, spp: 1024 },
  { name: 'RICO LES 122x106x39', file: `${SHARED}rico122x106x39.txt`, argv: [], sigmaT: 0, quick: false, spp: 1536 },
  { name: 'SHDOM stratocumulus', file: `${SHARED}les_stcu.txt`, argv: [], sigmaT: 0, quick: false, spp: 512 },
];

export interface Variant {
  id: string;
  /** The transmittance model. */
  t: 'physical' | 'exact' | 'thesis-physical';
  ms: false | true | 'volume';
}

export const PT_VARIANTS: readonly Variant[] = [
  { id: 'physical, single', t: 'physical', ms: false },
  { id: 'physical, octaves', t: 'physical', ms: true },
  { id: 'physical, ms volume', t: 'physical', ms: 'volume' },
  { id: 'exact, single', t: 'exact', ms: false },
  { id: 'exact, octaves', t: 'exact', ms: true },
  { id: 'exact, ms volume', t: 'exact', ms: 'volume' },
  { id: 'thesis-physical, octaves', t: 'thesis-physical', ms: true },
  { id: 'thesis-physical, ms volume', t: 'thesis-physical', ms: 'volume' },
];

// --- the error metric ----------------------------------------------------------------------

export interface ImageErrors {
  /** Cloud pixels and the blocks that count. */
  pixels: number;
  blocks: number;
  /** Mean of the reference over cloud pixels (the unit of the relative errors). */
  refMean: number;
  /** sum(model) / sum(reference) over cloud pixels. */
  meanRatio: number;
  /** RMSE over cloud pixels / refMean; Corrected: with the reference's noise variance subtracted. */
  relRmse: number;
  relRmseCorrected: number;
  /** RMSE of 8x8 block means (over each block's cloud pixels) / refMean. */
  blockRelRmse: number;
  blockRelRmseCorrected: number;
}

/** Mean of the channels per pixel (the light is white and the background black: they agree). */
export function luminance(rgb: Float32Array): Float64Array {
  const out = new Float64Array(rgb.length / 3);
  for (let p = 0; p < out.length; p++) out[p] = (rgb[3 * p] + rgb[3 * p + 1] + rgb[3 * p + 2]) / 3;
  return out;
}

/** The variance of each pixel's mean (luminance) from the path tracer's sums over spp samples. */
export function pixelVariance(sum: Float32Array, sumSq: Float32Array, spp: number): Float64Array {
  const out = new Float64Array(sum.length / 3);
  if (spp < 2) return out;
  for (let p = 0; p < out.length; p++) {
    let se = 0;
    for (let c = 0; c < 3; c++) {
      const m = sum[3 * p + c] / spp;
      const v = Math.max(0, sumSq[3 * p + c] / spp - m * m) * spp / (spp - 1);
      se += Math.sqrt(v / spp) / 3; // channels of one sample are correlated: the mean of their se
    }
    out[p] = se * se;
  }
  return out;
}

/** The 8x8 blocks of a width x height mask that count: their cloud pixel indices. */
export function cloudBlocks(mask: Uint8Array, width: number, height: number): number[][] {
  const blocks: number[][] = [];
  for (let by = 0; by + BLOCK <= height; by += BLOCK) {
    for (let bx = 0; bx + BLOCK <= width; bx += BLOCK) {
      const px: number[] = [];
      for (let y = by; y < by + BLOCK; y++) for (let x = bx; x < bx + BLOCK; x++) if (mask[y * width + x]) px.push(y * width + x);
      if (px.length >= BLOCK_MIN_FRACTION * BLOCK * BLOCK) blocks.push(px);
    }
  }
  return blocks;
}

/**
 * The errors of an image against the reference over the cloud pixels (mask 1). `refVar`: the
 * variance of each reference pixel (zeros: no correction).
 */
export function imageErrors(image: Float64Array, ref: Float64Array, mask: Uint8Array, width: number, height: number,
  refVar: Float64Array = new Float64Array(ref.length)): ImageErrors {
  let n = 0, sm = 0, sr = 0, se2 = 0, sv = 0;
  for (let p = 0; p < ref.length; p++) {
    if (!mask[p]) continue;
    n++; sm += image[p]; sr += ref[p];
    const d = image[p] - ref[p];
    se2 += d * d; sv += refVar[p];
  }
  const refMean = n ? sr / n : 0;
  const blocks = cloudBlocks(mask, width, height);
  let be2 = 0, bv = 0;
  for (const px of blocks) {
    let a = 0, b = 0, v = 0;
    for (const p of px) { a += image[p]; b += ref[p]; v += refVar[p]; }
    const d = (a - b) / px.length;
    be2 += d * d; bv += v / (px.length * px.length);
  }
  const rel = (x: number) => (refMean > 0 ? Math.sqrt(Math.max(0, x)) / refMean : NaN);
  return {
    pixels: n, blocks: blocks.length, refMean, meanRatio: sr > 0 ? sm / sr : NaN,
    relRmse: rel(n ? se2 / n : 0), relRmseCorrected: rel(n ? (se2 - sv) / n : 0),
    blockRelRmse: rel(blocks.length ? be2 / blocks.length : 0), blockRelRmseCorrected: rel(blocks.length ? (be2 - bv) / blocks.length : 0),
  };
}

/** The reference's own noise, relative to its mean over cloud pixels: of that mean, of block means, per pixel (RMS). */
export function referenceNoise(ref: Float64Array, refVar: Float64Array, mask: Uint8Array, width: number, height: number) {
  let n = 0, sr = 0, sv = 0;
  for (let p = 0; p < ref.length; p++) if (mask[p]) { n++; sr += ref[p]; sv += refVar[p]; }
  const refMean = n ? sr / n : 0;
  const blocks = cloudBlocks(mask, width, height);
  let bv = 0;
  for (const px of blocks) {
    let v = 0;
    for (const p of px) v += refVar[p];
    bv += v / (px.length * px.length);
  }
  return {
    mean: n && refMean > 0 ? Math.sqrt(sv) / n / refMean : NaN,
    block: blocks.length && refMean > 0 ? Math.sqrt(bv / blocks.length) / refMean : NaN,
    pixel: n && refMean > 0 ? Math.sqrt(sv / n) / refMean : NaN,
  };
}

// --- geometry: the world box, the camera rays, the primary-ray optical depth -----------------

const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a: Vec3): Vec3 => { const l = Math.hypot(a[0], a[1], a[2]); return [a[0] / l, a[1] / l, a[2] / l]; };

/** The primary ray of pixel (px, py), cv_render's convention (cloudview.h). */
export function cameraRay(eye: Vec3, target: Vec3, up: Vec3, fovDeg: number, width: number, height: number, px: number, py: number): Vec3 {
  const f = norm(sub(target, eye)), r = norm(cross(f, up)), v = cross(r, f);
  const t = Math.tan((fovDeg * Math.PI) / 360);
  const sx = (2 * (px + 0.5) / width - 1) * t, sy = (1 - 2 * (py + 0.5) / height) * t * height / width;
  return norm([f[0] + sx * r[0] + sy * v[0], f[1] + sx * r[1] + sy * v[1], f[2] + sx * r[2] + sy * v[2]]);
}

/**
 * Optical depth along every primary ray: sigma_t times the integral of the trilinear density
 * (clamp-to-edge inside the box, 0 outside), midpoint rule with a quarter of the smallest voxel.
 */
export function primaryOpticalDepth(density: Float32Array, dims: readonly [number, number, number], spacing: Spacing | undefined,
  sigmaT: number, eye: Vec3, target: Vec3, up: Vec3, fovDeg: number, width: number, height: number): Float64Array {
  const [nx, ny, nz] = dims;
  const h = voxelSizes(dims, spacing);
  const e: Vec3 = [nx * h[0] / 2, ny * h[1] / 2, nz * h[2] / 2];
  const ds = Math.min(h[0], h[1], h[2]) / 4;
  const rho = (x: number, y: number, z: number) => {
    const u = [(x + e[0]) / h[0] - 0.5, (y + e[1]) / h[1] - 0.5, (z + e[2]) / h[2] - 0.5];
    const n = [nx, ny, nz];
    const i0 = [0, 0, 0], i1 = [0, 0, 0], f = [0, 0, 0];
    for (let a = 0; a < 3; a++) {
      const c = Math.min(Math.max(u[a], 0), n[a] - 1);
      i0[a] = Math.floor(c); f[a] = c - i0[a]; i1[a] = Math.min(i0[a] + 1, n[a] - 1);
    }
    const at = (i: number, j: number, k: number) => { const v = density[i + nx * (j + ny * k)]; return v > 0 ? (v < 1 ? v : 1) : 0; };
    const c00 = at(i0[0], i0[1], i0[2]) * (1 - f[0]) + at(i1[0], i0[1], i0[2]) * f[0];
    const c10 = at(i0[0], i1[1], i0[2]) * (1 - f[0]) + at(i1[0], i1[1], i0[2]) * f[0];
    const c01 = at(i0[0], i0[1], i1[2]) * (1 - f[0]) + at(i1[0], i0[1], i1[2]) * f[0];
    const c11 = at(i0[0], i1[1], i1[2]) * (1 - f[0]) + at(i1[0], i1[1], i1[2]) * f[0];
    return (c00 * (1 - f[1]) + c10 * f[1]) * (1 - f[2]) + (c01 * (1 - f[1]) + c11 * f[1]) * f[2];
  };
  const out = new Float64Array(width * height);
  for (let py = 0; py < height; py++) {
    for (let px = 0; px < width; px++) {
      const d = cameraRay(eye, target, up, fovDeg, width, height, px, py);
      let t0 = 0, t1 = Infinity;
      for (let a = 0; a < 3; a++) {
        if (d[a] === 0) { if (Math.abs(eye[a]) > e[a]) t1 = -1; continue; }
        let ta = (-e[a] - eye[a]) / d[a], tb = (e[a] - eye[a]) / d[a];
        if (ta > tb) [ta, tb] = [tb, ta];
        t0 = Math.max(t0, ta); t1 = Math.min(t1, tb);
      }
      let tau = 0;
      if (t1 > t0) {
        const steps = Math.ceil((t1 - t0) / ds), dt = (t1 - t0) / steps;
        for (let m = 0; m < steps; m++) {
          const t = t0 + (m + 0.5) * dt;
          tau += rho(eye[0] + t * d[0], eye[1] + t * d[1], eye[2] + t * d[2]);
        }
        tau *= sigmaT * dt;
      }
      out[py * width + px] = tau;
    }
  }
  return out;
}

// --- the suite ---------------------------------------------------------------------------------

export interface PtRow {
  cloud: string; sun: string; model: string; transmittance: Variant['t']; ms: Variant['ms'];
  /** Shading (transmittance), the multiple-scattering volume (null when not used), the render; total. */
  shadeMs: number; msVolumeMs: number | null; renderMs: number; totalMs: number;
  errors: ImageErrors;
  pass: { meanRatio: boolean; relRmse: boolean; blockRelRmse: boolean; all: boolean };
}

export interface PtReference {
  cloud: string; sun: string; spp: number; seed: number; ms: number; usPerSample: number; meanEvents: number; capped: number;
  cloudPixels: number; cloudBlocks: number;
  /** The reference's light outside the cloud pixels, as a fraction of all of it. */
  lightOutsideMask: number;
  /** Relative noise of the mean over cloud pixels, of 8x8 block means (RMS) and per pixel (RMS). */
  noise: { mean: number; block: number; pixel: number };
  /**
   * The path tracer limited to one scattering event (max depth 1, its own seed): the true
   * single-scattering share of the light (mean over cloud pixels / the reference's, with its
   * relative noise), and the real-time single-scattering images against it (a check of the
   * comparison itself: camera, light and medium agree when these are close).
   */
  single: { spp: number; ms: number; fraction: number; fractionNoise: number;
    check: { model: string; meanRatio: number; blockRelRmseCorrected: number; relRmseCorrected: number }[] } | null;
}

/** True when argv asks for `--suite pathtrace` (bench.ts hands the command here). */
export function wantsPathtraceSuite(argv: readonly string[]): boolean {
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--suite' && argv[i + 1] === 'pathtrace') return true;
    if (argv[i] === '--suite=pathtrace') return true;
  }
  return false;
}

/** The targets, judged on the RMSEs less the reference's own noise (a perfect model would miss the raw pixel RMSE). */
export function passOf(e: ImageErrors) {
  const meanRatio = Math.abs(e.meanRatio - 1) <= TARGETS.meanRatio;
  const relRmse = e.relRmseCorrected <= TARGETS.relRmse;
  const blockRelRmse = e.blockRelRmseCorrected <= TARGETS.blockRelRmse;
  return { meanRatio, relRmse, blockRelRmse, all: meanRatio && relRmse && blockRelRmse };
}

const median = (xs: number[]) => { const s = [...xs].sort((a, b) => a - b); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };
const pct = (x: number) => (Number.isFinite(x) ? `${(100 * x).toFixed(1)}%` : '-');

/** The sun toward which a camera at `eye` (looking at `target`) sees the cloud side-lit. */
export function sunDirection(eye: Vec3, target: Vec3, upAxis: 'y' | 'z', elevationDeg: number, azimuthDeg = SUN_AZIMUTH_DEG): Vec3 {
  const u = upAxis === 'z' ? 2 : 1;
  const [a, b] = upAxis === 'z' ? [0, 1] : [0, 2];
  const hx = eye[a] - target[a], hy = eye[b] - target[b];
  const l = Math.hypot(hx, hy) || 1;
  const az = (azimuthDeg * Math.PI) / 180, el = (elevationDeg * Math.PI) / 180;
  // Rotate the horizontal direction toward the camera by azimuthDeg about the up axis.
  const c = Math.cos(az), s = Math.sin(az);
  const dx = (hx * c - hy * s) / l, dy = (hx * s + hy * c) / l;
  const out: Vec3 = [0, 0, 0];
  out[a] = Math.cos(el) * dx; out[b] = Math.cos(el) * dy; out[u] = Math.sin(el);
  return out.map((x) => Number(x.toPrecision(9))) as Vec3;
}

/**
 * A camera that looks at the centre of the world box [lo, hi] from CAMERA_ELEVATION_DEG above
 * and the south-west (as src/render/framing.ts, z-up x east; y-up: x east, -z north), as close
 * as keeps the box's eight corners inside the image.
 */
export function frameTight(lo: Vec3, hi: Vec3, upAxis: 'y' | 'z', fovDeg: number, width: number, height: number): { eye: Vec3; target: Vec3 } {
  const u = upAxis === 'z' ? 2 : 1;
  const [a, b] = upAxis === 'z' ? [0, 1] : [0, 2];
  const target: Vec3 = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  const el = (CAMERA_ELEVATION_DEG * Math.PI) / 180, az = (CAMERA_AZIMUTH_DEG * Math.PI) / 180;
  const dir: Vec3 = [0, 0, 0];
  dir[a] = -Math.cos(el) * Math.sin(az);
  dir[b] = -Math.cos(el) * Math.cos(az);
  dir[u] = Math.sin(el);
  const up: Vec3 = [0, 0, 0];
  up[u] = 1;
  const tx = Math.tan((fovDeg * Math.PI) / 360), ty = tx * height / width;
  const fits = (d: number) => {
    const eye: Vec3 = [target[0] + d * dir[0], target[1] + d * dir[1], target[2] + d * dir[2]];
    const f = norm(sub(target, eye)), r = norm(cross(f, up)), v = cross(r, f);
    for (let c = 0; c < 8; c++) {
      const p = [c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]].map((x, k) => target[k] + FIT * (x - target[k])) as Vec3;
      const q = sub(p, eye);
      const z = q[0] * f[0] + q[1] * f[1] + q[2] * f[2];
      if (!(z > 0)) return false;
      const x = (q[0] * r[0] + q[1] * r[1] + q[2] * r[2]) / z, y = (q[0] * v[0] + q[1] * v[1] + q[2] * v[2]) / z;
      if (Math.abs(x) > tx / 1.02 || Math.abs(y) > ty / 1.02) return false;
    }
    return true;
  };
  let dLo = 0, dHi = 1;
  while (!fits(dHi) && dHi < 1e6) dHi *= 2;
  for (let i = 0; i < 50; i++) { const m = (dLo + dHi) / 2; if (fits(m)) dHi = m; else dLo = m; }
  const r6 = (x: number) => Number(x.toPrecision(6));
  return { eye: [0, 1, 2].map((k) => r6(target[k] + dHi * dir[k])) as Vec3, target: target.map(r6) as Vec3 };
}

/** Side-by-side tone-mapped panels (a 2-pixel white gap), one PNG. */
function sideBySide(panels: Float32Array[], width: number, height: number, exposure: number): Uint8Array {
  const gap = 2, W = panels.length * width + (panels.length - 1) * gap;
  const out = new Uint8Array(W * height * 3).fill(255);
  panels.forEach((rgb, k) => {
    const t = toneMapRgb8(rgb, exposure);
    for (let y = 0; y < height; y++) out.set(t.subarray(y * width * 3, (y + 1) * width * 3), (y * W + k * (width + gap)) * 3);
  });
  return encodePng(W, height, out);
}

export async function benchPathtrace(argv: readonly string[], out: Output): Promise<number> {
  const args = parseArgs(argv, ['--suite', '--out', '--size', '--spp', '--seed', '--clouds', '--repeats', '--sigma-t', '--models', '--samples-per-voxel', '--reference-cache'],
    ['--quick', '--no-real', '--no-native', '--no-single']);
  const quick = args.flags.has('--quick');
  const outDir = flagString(args, '--out') ?? 'bench/results';
  const sizeText = flagString(args, '--size') ?? (quick ? '120x90' : '160x120');
  const sm = /^(\d+)x(\d+)$/.exec(sizeText);
  if (!sm || !(Number(sm[1]) >= 1 && Number(sm[2]) >= 1 && Number(sm[1]) * Number(sm[2]) <= 1 << 20)) throw new UsageError(`--size expects WxH (at most 2^20 pixels), found "${sizeText}"`);
  const W = Number(sm[1]), H = Number(sm[2]);
  const intFlag = (flag: string, lo: number, hi: number): number | undefined => {
    const s = flagString(args, flag);
    if (s === undefined) return undefined;
    const v = Number(s);
    if (!Number.isInteger(v) || v < lo || v > hi) throw new UsageError(`${flag} must be an integer in ${lo}..${hi}, found "${s}"`);
    return v;
  };
  const sppFlag = intFlag('--spp', 2, 1 << 20);
  const seed = intFlag('--seed', 0, 0xffffffff) ?? 1;
  const repeats = intFlag('--repeats', 1, 100) ?? (quick ? 1 : 3);
  const spv = intFlag('--samples-per-voxel', 1, 64) ?? SAMPLES_PER_VOXEL;
  const sigmaFlag = flagString(args, '--sigma-t');
  const sigmaDensity = sigmaFlag === undefined ? DISNEY_SIGMA_T : Number(sigmaFlag);
  if (!(sigmaDensity >= 0 && sigmaDensity <= 1e6)) throw new UsageError(`--sigma-t must be a number in [0, 1e6], found "${sigmaFlag}"`);
  const cacheDir = flagString(args, '--reference-cache');
  let cached = 0;
  const modelsText = flagString(args, '--models');
  const variants = modelsText === undefined ? PT_VARIANTS : modelsText.split(',').map((id) => {
    const v = PT_VARIANTS.find((x) => x.id.replace(/[ ,]+/g, '-') === id.trim() || x.id === id.trim());
    if (!v) throw new UsageError(`--models: unknown model "${id}" (one of ${PT_VARIANTS.map((x) => x.id.replace(/[ ,]+/g, '-')).join(', ')})`);
    return v;
  });

  // Paths in the cloud list are relative to the repository root (dist/cli/bench/ -> ../../../).
  const root = fileURLToPath(new URL('../../../', import.meta.url));
  const cloudsText = flagString(args, '--clouds');
  let clouds: PtCloud[];
  if (cloudsText !== undefined) {
    clouds = cloudsText.split(',').map((f) => ({ name: basename(f), file: f, argv: [], sigmaT: sigmaDensity, quick: true, spp: sppFlag ?? 64 }));
  } else {
    clouds = CLOUDS.filter((c) => (!quick || c.quick) && !(args.flags.has('--no-real') && c.file.startsWith('../')))
      .map((c) => ({ ...c, file: join(root, c.file), rel: c.file, sigmaT: c.sigmaT ? (sigmaFlag === undefined ? c.sigmaT : sigmaDensity) : 0 }))
      .filter((c) => {
        if (existsSync(c.file)) return true;
        out.line(`pathtrace bench: ${c.name}: ${c.file} not found, skipped`);
        return false;
      });
  }

  const core: Core = await loadCore();
  const hasVolume = typeof (core as unknown as Record<string, unknown>).shadeMultiscatter === 'function'
    && typeof (core.exports as unknown as Record<string, unknown>).cv_shade_multiscatter === 'function';
  const runVariants = variants.filter((v) => v.ms !== 'volume' || hasVolume);
  if (runVariants.length < variants.length) out.line('pathtrace bench: the multiple-scattering volume (Core.shadeMultiscatter) is not in this build: its rows are skipped');

  mkdirSync(join(outDir, 'images'), { recursive: true });
  const t0 = performance.now();
  const rows: PtRow[] = [];
  const refs: PtReference[] = [];
  const cloudInfo: Record<string, unknown>[] = [];
  const images: { cloud: string; file: string; panels: string[]; exposure: number; bytes: number }[] = [];

  for (const cloud of clouds) {
    const cargs = parseArgs([cloud.file, ...cloud.argv], [...INPUT_FLAGS, ...SPACING_FLAGS, ...OPTICS_FLAGS], [...SPACING_BARE_FLAGS]);
    const input = await readInput(cargs);
    const field = await modelField(input, cargs, true, parseOptics(cargs));
    const { grid, spacing } = field;
    const dims = grid.dims as [number, number, number];
    const density = field.density;
    core.sanitize(density);
    const sigmaT = field.sigmaT ?? cloud.sigmaT;
    const upAxis = upAxisOf(grid.format, grid.meta);
    const upVec: Vec3 = upAxis === 'z' ? [0, 0, 1] : [0, 1, 0];
    // The camera frames the non-empty voxels' box tightly.
    const h = voxelSizes(dims, spacing);
    const { bbox, bricks } = core.buildBricks(density, dims);
    if (!bbox) { out.line(`pathtrace bench: ${cloud.name} is empty, skipped`); continue; }
    const lo: Vec3 = [0, 1, 2].map((a) => (bbox[a] - dims[a] / 2) * h[a]) as Vec3;
    const hi: Vec3 = [0, 1, 2].map((a) => (bbox[a + 3] + 1 - dims[a] / 2) * h[a]) as Vec3;
    const { eye, target } = frameTight(lo, hi, upAxis, FOV_DEG, W, H);
    const diagVoxels = Math.hypot(dims[0] * h[0], dims[1] * h[1], dims[2] * h[2]) / Math.min(...h);
    const slices = Math.min(4000, Math.ceil(spv * diagVoxels));
    const view: RenderView = { eye, target, up: upVec, fovDeg: FOV_DEG, slices, jitter: 0.5, background: [0, 0, 0] };
    const spp = cloudsText !== undefined ? cloud.spp : sppFlag ?? (quick ? Math.max(16, cloud.spp >> 4) : cloud.spp);
    const majorants = core.pathtraceMajorants(density, dims);
    const tau = primaryOpticalDepth(density, dims, spacing, sigmaT, eye, target, upVec, FOV_DEG, W, H);
    const mask = Uint8Array.from(tau, (t) => (t > CLOUD_TAU ? 1 : 0));
    cloudInfo.push({ name: cloud.name, file: cloud.rel ?? cloud.file, dims, spacing: spacing ?? null,
      optics: field.optics.optics, sigmaT, albedo: ALBEDO, g: G, tauMaxVertical: field.tauMax, betaMaxPerKm: field.betaMaxPerM === null ? null : field.betaMaxPerM * 1000,
      camera: { eye, target, up: upVec, fovDeg: FOV_DEG }, slices, maxPrimaryTau: Math.max(...tau) });
    out.line(`${cloud.name}: ${dims.join('x')}, sigma_t ${sigmaT.toPrecision(5)} per world unit (${field.optics.optics}), ${mask.reduce((s, m) => s + m, 0)} cloud pixels of ${W * H}, largest primary-ray optical depth ${Math.max(...tau).toFixed(1)}`);

    for (const sun of SUNS) {
      const light: Light = { kind: 'directional', xyz: sunDirection(eye, target, upAxis, sun.elevationDeg) };
      const medium: Medium = { light, sigmaT, albedo: ALBEDO, g: G, irradiance: IRRADIANCE, ambient: 0, ambientOcclusion: 0 };
      // The reference, in chunks (progress), one per (cloud, sun) for every model.
      const chunk = Math.max(1, Math.min(32, spp));
      let accum: Float32Array | undefined, accumSq: Float32Array | undefined;
      let ptMs = 0, events = 0, paths = 0, capped = 0;
      // --reference-cache DIR: a reference made once is read back (keyed by everything it depends
      // on), so a change to a real-time model is measured in seconds, not minutes.
      const cacheFile = cacheDir === undefined ? null : join(cacheDir, `${createHash('sha256')
        .update(JSON.stringify([cloud.file, cloud.argv, density.length, sigmaT, view, medium, W, H, spp, seed, spacing ?? null]))
        .update(new Uint8Array(density.buffer, density.byteOffset, density.byteLength)).digest('hex').slice(0, 24)}.json`);
      if (cacheFile && existsSync(cacheFile)) {
        const c = JSON.parse(readFileSync(cacheFile, 'utf8')) as { sum: number[]; sumSq: number[]; ms: number; events: number; paths: number; capped: number };
        accum = Float32Array.from(c.sum); accumSq = Float32Array.from(c.sumSq);
        ptMs = c.ms; events = c.events; paths = c.paths; capped = c.capped;
        out.line(`  ${sun.name} sun: reference ${spp} spp read from ${cacheFile}`);
        cached++;
      }
      for (let begin = accum ? spp : 0; begin < spp; begin += chunk) {
        const r = core.renderPathtrace(density, dims, view, medium, W, H,
          { spp: Math.min(chunk, spp - begin), sppBegin: begin, seed, majorants, accum, accumSq, spacing });
        accum = r.sum; accumSq = r.sumSq; ptMs += r.ms; events += r.events; paths += r.paths; capped += r.capped;
        if (begin === 0 || begin + chunk >= spp || (begin / chunk) % 8 === 7) {
          out.line(`  ${sun.name} sun: reference ${Math.min(begin + chunk, spp)}/${spp} spp, ${(ptMs / 1000).toFixed(1)} s`);
        }
      }
      if (cacheFile && !existsSync(cacheFile)) {
        mkdirSync(cacheDir!, { recursive: true });
        writeFileSync(cacheFile, JSON.stringify({ sum: Array.from(accum!), sumSq: Array.from(accumSq!), ms: ptMs, events, paths, capped }));
      }
      const refRgb = Float32Array.from(accum!, (v) => v / spp);
      const ref = luminance(refRgb);
      const refVar = pixelVariance(accum!, accumSq!, spp);
      let total = 0, outside = 0;
      for (let p = 0; p < ref.length; p++) { total += ref[p]; if (!mask[p]) outside += ref[p]; }
      const noise = referenceNoise(ref, refVar, mask, W, H);
      // Single scattering by the path tracer (a quarter of the samples; such paths are short).
      let single: PtReference['single'] = null, ssLum: Float64Array | null = null, ssVar: Float64Array | null = null;
      if (!args.flags.has('--no-single')) {
        const sspp = Math.max(16, spp >> 2);
        const ss = core.renderPathtrace(density, dims, view, medium, W, H, { spp: sspp, seed: seed ^ 0x5eed, maxDepth: 1, majorants, spacing });
        ssLum = luminance(ss.rgb);
        ssVar = pixelVariance(ss.sum, ss.sumSq, sspp);
        const f = imageErrors(ssLum, ref, mask, W, H);
        const fn = referenceNoise(ssLum, ssVar, mask, W, H);
        single = { spp: sspp, ms: ss.ms, fraction: f.meanRatio, fractionNoise: fn.mean, check: [] };
      }
      const reference: PtReference = { cloud: cloud.name, sun: sun.name, spp, seed, ms: ptMs, usPerSample: (1e3 * ptMs) / (W * H * spp), meanEvents: paths ? events / paths : 0,
        capped, cloudPixels: mask.reduce((s, m) => s + m, 0), cloudBlocks: cloudBlocks(mask, W, H).length,
        lightOutsideMask: total > 0 ? outside / total : 0, noise, single };
      refs.push(reference);
      if (single) out.line(`  ${sun.name} sun: path-traced single scattering (${single.spp} spp, ${(single.ms / 1000).toFixed(1)} s): ${pct(single.fraction)} of the light`);
      out.line(`  ${sun.name} sun: reference ${spp} spp in ${(ptMs / 1000).toFixed(1)} s; relative noise: mean ${pct(noise.mean)}, 8x8 blocks ${pct(noise.block)}, pixels ${pct(noise.pixel)}; light outside the cloud pixels ${pct(total > 0 ? outside / total : 0)}`);

      // The transmittance of each model, shaded once (median time of `repeats`, exact once).
      const shadeT: Record<string, { T: Float32Array; ms: number }> = {};
      const shade = (t: Variant['t']) => {
        if (shadeT[t]) return shadeT[t];
        const times: number[] = [];
        let T: Float32Array | null = null;
        const n = t === 'exact' ? 1 : repeats;
        for (let r = 0; r < n; r++) {
          const res = t === 'physical' ? core.shadePhysical(density, dims, light, sigmaT, { spacing })
            : t === 'exact' ? core.shadeExact(density, dims, light, sigmaT, 0.25, { bricks, spacing })
              : core.shadeThesisPhysical(density, dims, light, sigmaT, 'radix', spacing);
          T = res.transmittance; times.push(res.ms);
        }
        return (shadeT[t] = { T: T!, ms: median(times) });
      };
      const msVolume: Record<string, { M: Float32Array; ms: number }> = {};
      const panels: Record<string, Float32Array> = {};
      for (const v of runVariants) {
        const s = shade(v.t);
        let vol: { M: Float32Array; ms: number } | null = null;
        if (v.ms === 'volume') {
          vol = msVolume[v.t] ??= (() => {
            const times: number[] = [];
            let M: Float32Array | null = null;
            for (let r = 0; r < repeats; r++) {
              const res = core.shadeMultiscatter(density, s.T, dims, light, sigmaT, ALBEDO, G, { spacing });
              M = res.multiscatter; times.push(res.ms);
            }
            return { M: quantizeHalfSigned(M!), ms: median(times) };
          })();
        }
        const rho = quantizeHalf(density), T = quantizeHalf(s.T);
        const times: number[] = [];
        let rgb: Float32Array | null = null;
        for (let r = 0; r < repeats; r++) {
          const img = core.renderPhysical(rho, T, dims, view, { ...medium, ms: v.ms }, W, H, spacing, vol?.M);
          rgb = img.rgb; times.push(img.ms);
        }
        panels[v.id] = rgb!;
        const renderMs = median(times);
        const errors = imageErrors(luminance(rgb!), ref, mask, W, H, refVar);
        if (v.ms === false && reference.single && ssLum && ssVar) {
          const c = imageErrors(luminance(rgb!), ssLum, mask, W, H, ssVar);
          reference.single.check.push({ model: v.id, meanRatio: c.meanRatio, blockRelRmseCorrected: c.blockRelRmseCorrected, relRmseCorrected: c.relRmseCorrected });
          out.line(`    ${v.id} against the path-traced single scattering: mean ratio ${c.meanRatio.toFixed(3)}, 8x8 blocks ${pct(c.blockRelRmseCorrected)}`);
        }
        const row: PtRow = { cloud: cloud.name, sun: sun.name, model: v.id, transmittance: v.t, ms: v.ms, shadeMs: s.ms, msVolumeMs: vol ? vol.ms : null,
          renderMs, totalMs: s.ms + (vol ? vol.ms : 0) + renderMs, errors, pass: passOf(errors) };
        rows.push(row);
        out.line(`    ${v.id}: ${row.totalMs.toFixed(0)} ms; mean ratio ${errors.meanRatio.toFixed(3)}, RMSE ${pct(errors.relRmse)} (${pct(errors.relRmseCorrected)} less the reference's noise), 8x8 blocks ${pct(errors.blockRelRmse)}${row.pass.all ? '' : ' (misses a target)'}`);
      }
      if (sun.name === 'high') {
        // Reference | the real-time models (those run), tone-mapped with the CLI's operator.
        // Exposure: the reference's 95th percentile over cloud pixels shows as 1 - exp(-1.5).
        const lit = Array.from(ref).filter((_, p) => mask[p]).sort((a, b) => a - b);
        const p95 = lit.length ? lit[Math.floor(0.95 * (lit.length - 1))] : 0;
        const exposure = Number((p95 > 0 ? 1.5 / p95 : 1).toPrecision(3));
        const order = ['physical, ms volume', 'physical, octaves', 'physical, single'].filter((id) => panels[id]);
        const name = `pathtrace-${cloud.name.toLowerCase().replace(/[^a-z0-9]+/g, '-').replace(/^-|-$/g, '')}.png`;
        const png = sideBySide([refRgb, ...order.map((id) => panels[id])], W, H, exposure);
        writeFileSync(join(outDir, 'images', name), png);
        images.push({ cloud: cloud.name, file: `images/${name}`, panels: ['path tracer', ...order], exposure, bytes: png.length });
      }
    }
  }

  const seconds = (performance.now() - t0) / 1000;
  const md = markdown(rows, refs, cloudInfo, images, { W, H, seed, seconds, quick, hasVolume, spv, cached });
  writeFileSync(join(outDir, 'pathtrace.json'), JSON.stringify({ date: new Date().toISOString(), node: process.version, size: [W, H], seed, repeats, quick,
    albedo: ALBEDO, g: G, irradiance: IRRADIANCE, ambient: 0, background: [0, 0, 0], suns: SUNS, sunAzimuthFromCameraDeg: SUN_AZIMUTH_DEG,
    cloudTau: CLOUD_TAU, block: BLOCK, blockMinFraction: BLOCK_MIN_FRACTION, targets: TARGETS, samplesPerVoxel: spv,
    multiscatterVolume: hasVolume, seconds, clouds: cloudInfo, references: refs, rows, images }, null, 1) + '\n');
  writeFileSync(join(outDir, 'pathtrace.md'), md);
  writeFileSync(join(outDir, 'pathtrace-pareto.svg'), paretoSvg(rows));
  out.line('');
  out.line(md);
  out.line(`wrote ${outDir}/pathtrace.{json,md}, pathtrace-pareto.svg, ${images.length} images (${seconds.toFixed(0)} s)`);
  return 0;
}

/** The time-vs-error plot of the rows (bench/results/pathtrace-pareto.svg). */
export function paretoSvg(rows: readonly PtRow[]): string {
  const models = [...new Set(rows.map((r) => r.model))];
  const ok = rows.filter((r) => r.errors.blockRelRmse > 0 && r.totalMs > 0);
  // Every (cloud, sun) has its own front; the line is the front of each model's medians.
  const med = models.map((m) => {
    const rs = ok.filter((r) => r.model === m);
    return { x: median(rs.map((r) => r.totalMs)), y: median(rs.map((r) => r.errors.blockRelRmse)), label: `${m} (median)` };
  }).filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
  const series: Series[] = [{ name: 'front of the medians', points: paretoFront(med), markers: false },
    ...models.map((m) => ({ name: m, line: false, points: ok.filter((r) => r.model === m)
      .map((r) => ({ x: r.totalMs, y: r.errors.blockRelRmse, label: `${r.cloud}, ${r.sun} sun` })) }))];
  return plot(series, { title: 'Time vs error against the path tracer (wasm)', xLabel: 'shade + volume + render ms (log)',
    yLabel: 'relative RMSE of 8x8 block means (log)', logX: true, logY: true, width: 820 });
}

function markdown(rows: readonly PtRow[], refs: readonly PtReference[], clouds: readonly Record<string, unknown>[],
  images: readonly { cloud: string; file: string; panels: string[]; exposure: number; bytes: number }[],
  o: { W: number; H: number; seed: number; seconds: number; quick: boolean; hasVolume: boolean; spv: number; cached: number }): string {
  const lines: string[] = [];
  lines.push(`Against the path tracer (\`cloudview bench --suite pathtrace${o.quick ? ' --quick' : ''}\`, ${new Date().toISOString().slice(0, 10)}, ${o.seconds.toFixed(0)} s${o.cached ? `, ${o.cached} of ${refs.length} references read from --reference-cache (their seconds below are those of the run that made them)` : ''}): ${o.W}x${o.H} pixels, sun only (irradiance ${IRRADIANCE}, no sky, black background), albedo ${ALBEDO}, g ${G}; high sun ${SUNS[0].elevationDeg} deg, low sun ${SUNS[1].elevationDeg} deg above the horizon, ${SUN_AZIMUTH_DEG} deg in azimuth from the camera (side light). Cloud pixels: primary-ray optical depth > ${CLOUD_TAU}; errors relative to the reference's mean radiance over them; blocks: ${BLOCK}x${BLOCK} pixels with at least ${BLOCK_MIN_FRACTION * 100}% cloud pixels, their means over those. In brackets: with the reference's own noise variance subtracted (the targets are judged on these). Targets: mean within ${TARGETS.meanRatio * 100}%, RMSE and block RMSE <= ${TARGETS.relRmse * 100}%. Times: wasm, median of the runs, shade (transmittance) + multiple-scattering volume + CPU render at ${o.W}x${o.H}, ${o.spv} samples per voxel.${o.hasVolume ? '' : ' The multiple-scattering volume is not in this build: its rows are missing.'}`);
  lines.push('');
  lines.push('| cloud | sun | model | shade ms | volume ms | render ms | total ms | mean ratio | RMSE | block RMSE | targets |');
  lines.push('|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|');
  for (const r of rows) {
    const e = r.errors;
    lines.push(`| ${r.cloud} | ${r.sun} | ${r.model} | ${r.shadeMs.toFixed(1)} | ${r.msVolumeMs === null ? '-' : r.msVolumeMs.toFixed(1)} | ${r.renderMs.toFixed(0)} | ${r.totalMs.toFixed(0)} | ${e.meanRatio.toFixed(3)} | ${pct(e.relRmse)} (${pct(e.relRmseCorrected)}) | ${pct(e.blockRelRmse)} (${pct(e.blockRelRmseCorrected)}) | ${r.pass.all ? 'met' : [r.pass.meanRatio ? '' : 'mean', r.pass.relRmse ? '' : 'RMSE', r.pass.blockRelRmse ? '' : 'blocks'].filter(Boolean).join(', ') + ' missed'} |`);
  }
  lines.push('');
  lines.push('References (path tracer, wasm; noise relative to the mean radiance over cloud pixels: of that mean, of 8x8 block means and of single pixels, RMS):');
  lines.push('');
  lines.push('| cloud | sun | spp | seconds | us per sample | scattering events per path | cloud pixels | blocks | noise of the mean | of block means | per pixel | light outside cloud pixels |');
  lines.push('|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
  for (const r of refs) {
    lines.push(`| ${r.cloud} | ${r.sun} | ${r.spp} | ${(r.ms / 1000).toFixed(0)} | ${r.usPerSample.toFixed(1)} | ${r.meanEvents.toFixed(1)} | ${r.cloudPixels} | ${r.cloudBlocks} | ${pct(r.noise.mean)} | ${pct(r.noise.block)} | ${pct(r.noise.pixel)} | ${pct(r.lightOutsideMask)} |`);
  }
  if (refs.some((r) => r.single)) {
    lines.push('');
    lines.push('Single scattering: the path tracer with one scattering event (max depth 1), its share of the reference\'s light, and the real-time single-scattering images against it (mean ratio; 8x8 block RMSE less its noise): a check that camera, light and medium agree, and the size of the renderer\'s own discretisation error.');
    lines.push('');
    lines.push('| cloud | sun | spp | single-scattering share | physical, single vs it | exact, single vs it |');
    lines.push('|---|---|---:|---:|---:|---:|');
    for (const r of refs) {
      if (!r.single) continue;
      const c = (m: string) => { const x = r.single!.check.find((k) => k.model === m); return x ? `${x.meanRatio.toFixed(3)}; ${pct(x.blockRelRmseCorrected)}` : '-'; };
      lines.push(`| ${r.cloud} | ${r.sun} | ${r.single.spp} | ${pct(r.single.fraction)} (noise ${pct(r.single.fractionNoise)} of it) | ${c('physical, single')} | ${c('exact, single')} |`);
    }
  }
  lines.push('');
  lines.push('Clouds:');
  lines.push('');
  for (const c of clouds) {
    const cam = c.camera as { eye: number[]; target: number[] };
    lines.push(`- ${c.name} (\`${c.file}\`, ${(c.dims as number[]).join('x')}, ${c.optics === 'droplets' ? `droplet optics: beta max ${(c.betaMaxPerKm as number).toFixed(0)} per km, largest vertical optical depth ${(c.tauMaxVertical as number).toFixed(1)}` : 'density path'}, sigma_t ${(c.sigmaT as number).toPrecision(4)} per world unit; camera ${cam.eye.map((x) => x.toFixed(2)).join(',')} -> ${cam.target.map((x) => x.toFixed(2)).join(',')}, largest primary-ray optical depth ${(c.maxPrimaryTau as number).toFixed(0)}, ${c.slices} slices)`);
  }
  if (images.length) {
    lines.push('');
    lines.push('Images (high sun; tone map of src/render/tonemap.ts with the exposure given):');
    lines.push('');
    for (const im of images) lines.push(`- ${im.cloud}: [${im.file}](${im.file}), ${im.panels.join(' | ')}, exposure ${im.exposure} (${(im.bytes / 1024).toFixed(0)} KB)`);
  }
  lines.push('');
  return lines.join('\n');
}
