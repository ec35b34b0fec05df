// The JS face of the C core: one method per export of cloudview.wasm, taking and returning
// typed arrays. Memory inside the wasm heap is taken with cv_sbrk for the duration of a
// call and given back afterwards (last in, first out), as meshoptimizer's JS glue does.
import type { CoreExports } from './wasm.js';

export type LightKind = 'point' | 'directional';
export type Order = 'quick' | 'radix' | 'slab';

export interface Light {
  kind: LightKind;
  /** Point: position in world units. Directional: a vector toward the light (any length). */
  xyz: [number, number, number];
}

export const ORDERS: readonly Order[] = ['quick', 'radix', 'slab'];
const ORDER_CODE: Record<Order, number> = { quick: 0, radix: 1, slab: 2 };
const LIGHT_CODE: Record<LightKind, number> = { point: 0, directional: 1 };

const ERRORS: Record<number, string> = {
  [-1]: 'CV_ERR_NULL: a required buffer is missing',
  [-2]: 'CV_ERR_DIMS: a dimension is < 1 or the grid has more than 2^32 voxels',
  [-3]: 'CV_ERR_LIGHT: the light position or direction is not finite, or the direction is zero',
  [-4]: 'CV_ERR_ORDER: unknown order',
  [-5]: 'CV_ERR_KIND: unknown light kind',
  [-6]: 'CV_ERR_WORK: work buffer too small',
  [-9]: 'CV_ERR_PARAM: a model parameter (sigma_t, step, ...) is not finite or out of range',
  [-7]: 'CV_ERR_VIEW: a view value is not finite or out of range (eye = target, up parallel to the view, fov, slices, jitter, colours)',
  [-8]: 'CV_ERR_IMAGE: width or height < 1, or more than 2^26 pixels',
};

/** An error code returned by the core, with its name and meaning. */
export class CoreError extends Error {
  constructor(readonly fn: string, readonly code: number) {
    super(`${fn}: ${ERRORS[code] ?? `error ${code}`}`);
    this.name = 'CoreError';
  }
}

export interface ShadeResult {
  transmittance: Float32Array;
  intensity: Float32Array;
  /** Time of the cv_shade_thesis call alone, in milliseconds. */
  ms: number;
  /** Highest wasm heap use during the call, in bytes (all buffers). */
  peakBytes: number;
}

export class Core {
  constructor(readonly exports: CoreExports) {}

  /** Runs fn with `bytes` of wasm heap; the heap is given back afterwards, even on throw. */
  private withHeap<T>(bytes: number, fn: (ptr: number) => T): T {
    const x = this.exports;
    const base = x.cv_sbrk(0);
    const ptr = x.cv_sbrk(bytes);
    if (ptr === -1) throw new Error(`out of wasm memory: could not allocate ${bytes} bytes`);
    try {
      return fn(ptr);
    } finally {
      x.cv_sbrk(base - x.cv_sbrk(0));
    }
  }

  private f32(ptr: number, n: number): Float32Array {
    return new Float32Array(this.exports.memory.buffer, ptr, n);
  }

  voxelCount(nx: number, ny: number, nz: number): number {
    return this.exports.cv_voxel_count(nx, ny, nz) >>> 0;
  }

  /** Clamps in place to [0, 1] (NaN, -Inf -> 0; +Inf -> 1); returns what was changed. */
  sanitize(density: Float32Array): { replaced: number; clamped: number } {
    const n = density.length;
    return this.withHeap(n * 4 + 16, (ptr) => {
      this.f32(ptr, n).set(density);
      const err = this.exports.cv_sanitize(ptr, n, ptr + n * 4, ptr + n * 4 + 4);
      if (err) throw new CoreError('cv_sanitize', err);
      density.set(this.f32(ptr, n));
      const counts = new Uint32Array(this.exports.memory.buffer, ptr + n * 4, 2);
      return { replaced: counts[0], clamped: counts[1] };
    });
  }

  thesisWorkBytes(nx: number, ny: number, nz: number): number {
    return this.exports.cv_thesis_work_bytes(nx, ny, nz) >>> 0;
  }

  shadeThesis(density: Float32Array, dims: readonly [number, number, number], light: Light,
    order: Order): ShadeResult {
    return this.thesisVariant('cv_shade_thesis', density, dims, light, order, (args) =>
      this.exports.cv_shade_thesis(...args));
  }

  /** thesis-physical: c = 1 and alpha_K = 1 - exp(-sigmaT rho_K h) (Beer-Lambert per voxel). */
  shadeThesisPhysical(density: Float32Array, dims: readonly [number, number, number], light: Light,
    sigmaT: number, order: Order): ShadeResult {
    return this.thesisVariant('cv_shade_thesis_physical', density, dims, light, order, ([d, nx, ny, nz, k, lx, ly, lz, o, t, i, w, wb]) =>
      this.exports.cv_shade_thesis_physical(d, nx, ny, nz, k, lx, ly, lz, sigmaT, o, t, i, w, wb));
  }

  /** Shared buffer handling of the two thesis exports (same arguments, sigma_t aside). */
  private thesisVariant(fn: string, density: Float32Array, dims: readonly [number, number, number], light: Light,
    order: Order, call: (args: [number, number, number, number, number, number, number, number, number, number, number, number, number]) => number): ShadeResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError(fn, -2);
    if (density.length !== n) {
      throw new Error(`${fn}: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    if (!(order in ORDER_CODE)) throw new CoreError(fn, -4);
    const work = this.thesisWorkBytes(nx, ny, nz);
    const bytes4 = (n * 4 + 15) & ~15;
    return this.withHeap(3 * bytes4 + work + 16, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pI = ptr + 2 * bytes4, pWork = (ptr + 3 * bytes4 + 7) & ~7;
      this.f32(pDensity, n).set(density);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = call([pDensity, nx, ny, nz, LIGHT_CODE[light.kind], lx, ly, lz, ORDER_CODE[order], pT, pI, pWork, work]);
      const ms = performance.now() - t0;
      if (err) throw new CoreError(fn, err);
      return {
        transmittance: this.f32(pT, n).slice(),
        intensity: this.f32(pI, n).slice(),
        ms,
        peakBytes: 3 * bytes4 + work,
      };
    });
  }

  thesisBlur(light: Light, k: readonly [number, number, number]): number {
    const [lx, ly, lz] = light.xyz;
    return this.exports.cv_thesis_blur(LIGHT_CODE[light.kind], lx, ly, lz, k[0], k[1], k[2]);
  }

  thesisConstant(): number {
    return this.exports.cv_thesis_constant();
  }

  /**
   * Renders a width x height image of the volume with the CPU reference renderer (cv_render;
   * the WebGL2 viewer does the same math). density and light are per voxel (x fastest), each
   * read as clamp(v, 0, 1); light is normally clamp(I_K, 0, 1) from shadeThesis. Returns RGB
   * floats, 3 per pixel, rows from the top-left, no gamma.
   */
  render(density: Float32Array, light: Float32Array, dims: readonly [number, number, number],
    view: RenderView, width: number, height: number): RenderResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_render', -2);
    if (density.length !== n || light.length !== n) {
      throw new Error(`cv_render: density and light need ${n} values for dims ${nx}x${ny}x${nz}, have ${density.length} and ${light.length}`);
    }
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 ||
      width * height > RENDER_MAX_PIXELS) {
      throw new CoreError('cv_render', -8);
    }
    const values = renderViewArray(view);
    if (values.length !== VIEW_DOUBLES) throw new CoreError('cv_render', -7);
    const bytes4 = (n * 4 + 15) & ~15;
    const viewBytes = VIEW_DOUBLES * 8 + 8;
    const pixels = width * height;
    return this.withHeap(2 * bytes4 + viewBytes + pixels * 12 + 16, (ptr) => {
      const pDensity = ptr, pLight = ptr + bytes4, pView = (ptr + 2 * bytes4 + 7) & ~7;
      const pRgb = pView + viewBytes;
      this.f32(pDensity, n).set(density);
      this.f32(pLight, n).set(light);
      new Float64Array(this.exports.memory.buffer, pView, VIEW_DOUBLES).set(values);
      const t0 = performance.now();
      const err = this.exports.cv_render(pDensity, pLight, nx, ny, nz, pView, width, height, pRgb);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_render', err);
      return { rgb: this.f32(pRgb, 3 * pixels).slice(), ms };
    });
  }
}

/** Doubles in cv_render's view array (CV_VIEW_DOUBLES). */
export const VIEW_DOUBLES = 19;
/** Most pixels cv_render draws in one call (CV_RENDER_MAX_PIXELS). */
export const RENDER_MAX_PIXELS = 2 ** 26;
/** Most slices per box diagonal (CV_RENDER_MAX_SLICES). */
export const RENDER_MAX_SLICES = 4000;

/** A view for Core.render. World units: the grid's longest side spans [-1, 1]. */
export interface RenderView {
  eye: readonly [number, number, number];
  target: readonly [number, number, number];
  /** Default 0, 0, 1. Must not be parallel to target - eye. */
  up?: readonly [number, number, number];
  /** Horizontal field of view in degrees, in (0, 180). Default 50. */
  fovDeg?: number;
  /** Samples per box diagonal, an integer in 1..4000. Default 100. */
  slices?: number;
  /** Sample offset: samples at (m + jitter) * step from the eye; in [0, 1). Default 0.5. */
  jitter?: number;
  /** Light colour RGB (>= 0). Default 1, 1, 1. */
  lightColor?: readonly [number, number, number];
  /** Multiplies the light colour (>= 0). Default 1. */
  lightIntensity?: number;
  /** Background RGB (>= 0), seen through (1 - opacity). Default 0, 0, 0. */
  background?: readonly [number, number, number];
}

export const RENDER_DEFAULTS = {
  up: [0, 0, 1] as const,
  fovDeg: 50,
  slices: 100,
  jitter: 0.5,
  lightColor: [1, 1, 1] as const,
  lightIntensity: 1,
  background: [0, 0, 0] as const,
};

export interface RenderResult {
  /** RGB floats, 3 per pixel, rows from the top-left. */
  rgb: Float32Array;
  /** Time of the cv_render call alone, in milliseconds. */
  ms: number;
}

/** The view array cv_render takes (layout in wasm/cloudview.h), defaults filled in. */
export function renderViewArray(view: RenderView): Float64Array {
  const d = RENDER_DEFAULTS;
  return Float64Array.from([
    ...view.eye, ...view.target, ...(view.up ?? d.up), view.fovDeg ?? d.fovDeg, view.slices ?? d.slices,
    view.jitter ?? d.jitter, ...(view.lightColor ?? d.lightColor), view.lightIntensity ?? d.lightIntensity,
    ...(view.background ?? d.background),
  ]);
}

/**
 * What an 8-bit UNORM texture stores: round(clamp(v, 0, 1) * 255) / 255 (NaN -> 0). The GPU
 * samples density and light from such textures, so the CPU reference quantizes the same way.
 */
export function quantize8(values: Float32Array): Float32Array {
  const out = new Float32Array(values.length);
  for (let i = 0; i < values.length; i++) {
    const v = values[i];
    const c = v > 0 ? (v < 1 ? v : 1) : 0;
    out[i] = Math.round(c * 255) / 255;
  }
  return out;
}
