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

/**
 * Relative voxel size per axis (any positive units, e.g. metres); the core scales the grid so
 * its longest side is 2 world units. Omitted: cubic voxels.
 */
export type Spacing = readonly [number, number, number];

/** Bytes a call reserves for its spacing (3 doubles, 8-aligned). */
const SPACING_BYTES = 32;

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
  [-10]: 'CV_ERR_SPACING: a voxel spacing is not finite and > 0, or two axes differ by more than 1e6',
  [-7]: 'CV_ERR_VIEW: a view value is not finite or out of range (eye = target, up parallel to the view, fov, slices, jitter, colours)',
  [-8]: 'CV_ERR_IMAGE: width or height < 1, or more than 2^26 pixels',
  [-16]: 'CV_ERR_MEDIUM: a medium value is not finite or out of range (sigma_t, albedo, g, power, ms, octaves, a/b/c, ambient, occlusion)',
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

  /** Writes spacing at the 8-aligned address at or after `at`; returns its pointer, or 0 (NULL) for cubic voxels. */
  private spacingAt(at: number, spacing: Spacing | undefined): number {
    if (!spacing) return 0;
    if (spacing.length !== 3) throw new CoreError('spacing', -10);
    const p = (at + 7) & ~7;
    new Float64Array(this.exports.memory.buffer, p, 3).set(spacing);
    return p;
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
    order: Order, spacing?: Spacing): ShadeResult {
    return this.thesisVariant('cv_shade_thesis', density, dims, light, order, spacing, (args) =>
      this.exports.cv_shade_thesis(...args));
  }

  /** thesis-physical: c = 1 and alpha_K = 1 - exp(-sigmaT rho_K h) (Beer-Lambert per voxel). */
  shadeThesisPhysical(density: Float32Array, dims: readonly [number, number, number], light: Light,
    sigmaT: number, order: Order, spacing?: Spacing): ShadeResult {
    return this.thesisVariant('cv_shade_thesis_physical', density, dims, light, order, spacing, ([d, nx, ny, nz, s, k, lx, ly, lz, o, t, i, w, wb]) =>
      this.exports.cv_shade_thesis_physical(d, nx, ny, nz, s, k, lx, ly, lz, sigmaT, o, t, i, w, wb));
  }

  /** Shared buffer handling of the two thesis exports (same arguments, sigma_t aside). */
  private thesisVariant(fn: string, density: Float32Array, dims: readonly [number, number, number], light: Light,
    order: Order, spacing: Spacing | undefined,
    call: (args: [number, number, number, number, number, number, number, number, number, number, number, number, number, number]) => number): ShadeResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError(fn, -2);
    if (density.length !== n) {
      throw new Error(`${fn}: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    if (!(order in ORDER_CODE)) throw new CoreError(fn, -4);
    const work = this.thesisWorkBytes(nx, ny, nz);
    const bytes4 = (n * 4 + 15) & ~15;
    return this.withHeap(3 * bytes4 + work + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pI = ptr + 2 * bytes4, pWork = (ptr + 3 * bytes4 + 7) & ~7;
      const pSpacing = this.spacingAt(pWork + work, spacing);
      this.f32(pDensity, n).set(density);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = call([pDensity, nx, ny, nz, pSpacing, LIGHT_CODE[light.kind], lx, ly, lz, ORDER_CODE[order], pT, pI, pWork, work]);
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

  /** The memory-bandwidth floor: one read of density and one write per voxel; returns ms. */
  bandwidthFloor(density: Float32Array): { ms: number } {
    const n = density.length;
    const bytes4 = (n * 4 + 15) & ~15;
    return this.withHeap(2 * bytes4, (ptr) => {
      this.f32(ptr, n).set(density);
      const t0 = performance.now();
      const err = this.exports.cv_bandwidth_floor(ptr, n, ptr + bytes4);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_bandwidth_floor', err);
      return { ms };
    });
  }

  /**
   * Renders a width x height image of the volume with the CPU reference renderer (cv_render;
   * the WebGL2 viewer does the same math). density and light are per voxel (x fastest), each
   * read as clamp(v, 0, 1); light is normally clamp(I_K, 0, 1) from shadeThesis. Returns RGB
   * floats, 3 per pixel, rows from the top-left, no gamma.
   */
  render(density: Float32Array, light: Float32Array, dims: readonly [number, number, number],
    view: RenderView, width: number, height: number, spacing?: Spacing): RenderResult {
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
    return this.withHeap(2 * bytes4 + viewBytes + pixels * 12 + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pLight = ptr + bytes4, pView = (ptr + 2 * bytes4 + 7) & ~7;
      const pRgb = pView + viewBytes;
      const pSpacing = this.spacingAt(pRgb + pixels * 12, spacing);
      this.f32(pDensity, n).set(density);
      this.f32(pLight, n).set(light);
      new Float64Array(this.exports.memory.buffer, pView, VIEW_DOUBLES).set(values);
      const t0 = performance.now();
      const err = this.exports.cv_render(pDensity, pLight, nx, ny, nz, pSpacing, pView, width, height, pRgb);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_render', err);
      return { rgb: this.f32(pRgb, 3 * pixels).slice(), ms };
    });
  }

  // --- physically based radiance (cv_render_physical; model and layout in wasm/cloudview.h) ---

  /**
   * Renders linear radiance (no tone mapping; see src/render/tonemap.ts for display) with the
   * CPU reference of the physical path: Beer-Lambert extinction, HG single scattering of the
   * light with its per-voxel transmittance T (0..1, x fastest: the light reaching each voxel,
   * from a shading model), the octave multiple-scattering approximation and sky ambient.
   * The view's light colour times intensity scales the radiance; its background is radiance.
   */
  renderPhysical(density: Float32Array, transmittance: Float32Array, dims: readonly [number, number, number],
    view: RenderView, medium: Medium, width: number, height: number, spacing?: Spacing): RenderResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_render_physical', -2);
    if (density.length !== n || transmittance.length !== n) {
      throw new Error(`cv_render_physical: density and transmittance need ${n} values for dims ${nx}x${ny}x${nz}, have ${density.length} and ${transmittance.length}`);
    }
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 ||
      width * height > RENDER_MAX_PIXELS) {
      throw new CoreError('cv_render_physical', -8);
    }
    const values = renderViewArray(view);
    if (values.length !== VIEW_DOUBLES) throw new CoreError('cv_render_physical', -7);
    const med = mediumArray(medium);
    const bytes4 = (n * 4 + 15) & ~15;
    const viewBytes = (VIEW_DOUBLES + MEDIUM_DOUBLES) * 8 + 8;
    const pixels = width * height;
    return this.withHeap(2 * bytes4 + viewBytes + pixels * 12 + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pView = (ptr + 2 * bytes4 + 7) & ~7;
      const pMedium = pView + VIEW_DOUBLES * 8, pRgb = pView + viewBytes;
      const pSpacing = this.spacingAt(pRgb + pixels * 12, spacing);
      this.f32(pDensity, n).set(density);
      this.f32(pT, n).set(transmittance);
      new Float64Array(this.exports.memory.buffer, pView, VIEW_DOUBLES).set(values);
      new Float64Array(this.exports.memory.buffer, pMedium, MEDIUM_DOUBLES).set(med);
      const t0 = performance.now();
      const err = this.exports.cv_render_physical(pDensity, pT, nx, ny, nz, pSpacing, pView, pMedium, width, height, pRgb);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_render_physical', err);
      return { rgb: this.f32(pRgb, 3 * pixels).slice(), ms };
    });
  }

  /** The Henyey-Greenstein phase function (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^1.5). */
  phaseHG(cosTheta: number, g: number): number {
    return this.exports.cv_phase_hg(cosTheta, g);
  }

  // --- exact reference transmittance and empty-space bricks (cv_build_bricks, cv_shade_exact;
  // model in wasm/cloudview.h) ---

  /** ceil(nx/8) * ceil(ny/8) * ceil(nz/8): the bricks of a grid (0 for invalid dims). */
  brickCount(nx: number, ny: number, nz: number): number {
    return this.exports.cv_brick_count(nx, ny, nz) >>> 0;
  }

  /**
   * The empty-space bricks of a grid (8^3 voxels each, x fastest; 1 where a voxel in the brick
   * or within one voxel of it has density > 0) and the inclusive voxel bounding box
   * [i0, j0, k0, i1, j1, k1] of the voxels with density > 0 (null when there are none).
   * Build once per grid and pass to shadeExact.
   */
  buildBricks(density: Float32Array, dims: readonly [number, number, number]): BricksResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_build_bricks', -2);
    if (density.length !== n) {
      throw new Error(`cv_build_bricks: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    const nb = this.brickCount(nx, ny, nz);
    const bytes4 = (n * 4 + 15) & ~15;
    return this.withHeap(bytes4 + 32 + nb + 16, (ptr) => {
      const pDensity = ptr, pBox = ptr + bytes4, pBricks = pBox + 32;
      this.f32(pDensity, n).set(density);
      const err = this.exports.cv_build_bricks(pDensity, nx, ny, nz, pBricks, pBox);
      if (err) throw new CoreError('cv_build_bricks', err);
      const box = new Int32Array(this.exports.memory.buffer, pBox, 6);
      const bbox: BricksResult['bbox'] = box[0] < 0 ? null : [box[0], box[1], box[2], box[3], box[4], box[5]];
      return { bricks: new Uint8Array(this.exports.memory.buffer, pBricks, nb).slice(), bbox };
    });
  }

  /**
   * The exact reference model: T = exp(-sigmaT * integral of density ds) from each voxel centre
   * to the light (a point light: up to L; a sun: to the box exit), density trilinear with
   * clamp-to-edge, marched in steps of stepH voxels (in [0.001, 1]; 0.25 is typical). sigmaT is
   * per unit density per world unit, in [0, 1e6]. options.bricks (from buildBricks for the same
   * grid) skips empty space without changing the result; options.voxels restricts the work to
   * those voxel indices, and transmittance then has one value per listed voxel, in that order.
   */
  shadeExact(density: Float32Array, dims: readonly [number, number, number], light: Light, sigmaT: number,
    stepH: number, options: ExactOptions = {}): ExactResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_shade_exact', -2);
    if (density.length !== n) {
      throw new Error(`cv_shade_exact: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    const { bricks, voxels, spacing } = options;
    const nb = this.brickCount(nx, ny, nz);
    if (bricks && bricks.length !== nb) {
      throw new Error(`cv_shade_exact: bricks has ${bricks.length} values, dims ${nx}x${ny}x${nz} need ${nb}`);
    }
    if (voxels) {
      for (let c = 0; c < voxels.length; c++) {
        if (voxels[c] >= n) throw new Error(`cv_shade_exact: voxel index ${voxels[c]} is not below ${n}`);
      }
    }
    const count = voxels ? voxels.length : n;
    const bytes4 = (n * 4 + 15) & ~15;
    const bytesB = bricks ? (nb + 15) & ~15 : 0;
    const bytesV = voxels ? (count * 4 + 15) & ~15 : 0;
    return this.withHeap(bytes4 + bytesB + bytesV + count * 4 + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pBricks = ptr + bytes4, pVoxels = pBricks + bytesB, pT = pVoxels + bytesV;
      const pSpacing = this.spacingAt(pT + count * 4, spacing);
      this.f32(pDensity, n).set(density);
      if (bricks) new Uint8Array(this.exports.memory.buffer, pBricks, nb).set(bricks);
      if (voxels) new Uint32Array(this.exports.memory.buffer, pVoxels, count).set(voxels);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = this.exports.cv_shade_exact(pDensity, nx, ny, nz, pSpacing, LIGHT_CODE[light.kind], lx, ly, lz, sigmaT,
        stepH, bricks ? pBricks : 0, voxels ? pVoxels : 0, voxels ? count : 0, pT);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_shade_exact', err);
      return { transmittance: this.f32(pT, count).slice(), ms };
    });
  }

  // --- physical model: O(n) transmittance sweep (cv_shade_physical; model in wasm/cloudview.h) ---

  /** Bytes of work memory cv_shade_physical needs for a grid (0 for invalid dims). */
  physicalWorkBytes(nx: number, ny: number, nz: number): number {
    return this.exports.cv_physical_work_bytes(nx, ny, nz) >>> 0;
  }

  /**
   * The physical model: T = exp(-sigmaT * integral of density ds) from each voxel centre toward
   * the light (a point light: up to L; a sun: to the box exit), propagated through the grid in
   * one O(n) sweep away from the light (slabs across the light direction, bilinear between
   * voxel centres, trapezoid rule along the ray). sigmaT is per unit density per world unit,
   * in [0, 1e6]. options.bricks (from buildBricks) is accepted and, by this model, ignored.
   * peakBytes counts the wasm heap the call uses: density, transmittance and work.
   */
  shadePhysical(density: Float32Array, dims: readonly [number, number, number], light: Light, sigmaT: number,
    options: PhysicalOptions = {}): PhysicalResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_shade_physical', -2);
    if (density.length !== n) {
      throw new Error(`cv_shade_physical: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    const { bricks, spacing } = options;
    const work = this.physicalWorkBytes(nx, ny, nz);
    const bytes4 = (n * 4 + 15) & ~15;
    const bytesW = (work + 15) & ~15;
    const bytesB = bricks ? (bricks.length + 15) & ~15 : 0;
    return this.withHeap(2 * bytes4 + bytesW + bytesB + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pWork = pT + bytes4, pBricks = pWork + bytesW;
      const pSpacing = this.spacingAt(pBricks + bytesB, spacing);
      this.f32(pDensity, n).set(density);
      if (bricks) new Uint8Array(this.exports.memory.buffer, pBricks, bricks.length).set(bricks);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = this.exports.cv_shade_physical(pDensity, nx, ny, nz, pSpacing, LIGHT_CODE[light.kind] ?? -1, lx, ly, lz,
        sigmaT, bricks ? pBricks : 0, pT, work ? pWork : 0, work);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_shade_physical', err);
      return { transmittance: this.f32(pT, n).slice(), ms, peakBytes: 2 * bytes4 + bytesW + bytesB };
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

// --- physically based radiance: the medium (cv_render_physical's medium array) -----------
// World units: the grid's longest side spans [-1, 1]. All radiance is linear; the full model
// (per-sample equations, octave sum, ambient) is documented in wasm/cloudview.h.

/** Doubles in cv_render_physical's medium array (CV_MEDIUM_DOUBLES). */
export const MEDIUM_DOUBLES = 15;
/** Most multiple-scattering octaves (CV_MEDIUM_MAX_OCTAVES). */
export const MEDIUM_MAX_OCTAVES = 8;
/** A point light's irradiance is I / max(r^2, this) (CV_MEDIUM_MIN_R2). */
export const MEDIUM_MIN_R2 = 1e-4;

export interface Medium {
  /** Point light (position) or sun (direction toward it), as for the shading models. */
  light: Light;
  /** Extinction per unit density per world unit, in [0, 1e6]. Default 30. */
  sigmaT?: number;
  /** Single-scattering albedo in [0, 1]. Default 0.9. */
  albedo?: number;
  /** Henyey-Greenstein asymmetry in (-1, 1); > 0 scatters forward. Default 0.6. */
  g?: number;
  /** Sun: irradiance E on a plane facing it. Default 3. Ignored for a point light. */
  irradiance?: number;
  /** Point light: radiant intensity I (irradiance I / r^2). Default 3 * 50^2. Ignored for a sun. */
  intensity?: number;
  /** Multiple-scattering octaves on (true) or single scattering only (false). Default true. */
  ms?: boolean;
  /** Octave count N in 1..8 (with ms). Default 4. */
  octaves?: number;
  /** Octave i's phase asymmetry g a^i, energy b^i and transmittance T^(c^i); each in [0, 1]. Default 0.5. */
  octaveA?: number;
  octaveB?: number;
  octaveC?: number;
  /** Sky radiance A, scattered isotropically (>= 0). Default 0.15. */
  ambient?: number;
  /** Ambient occlusion exponent q in [0, 64]: the sky term is A T^q (0: unoccluded). Default 0.5. */
  ambientOcclusion?: number;
}

export const MEDIUM_DEFAULTS = {
  sigmaT: 30,
  albedo: 0.9,
  g: 0.6,
  irradiance: 3,
  intensity: 3 * 50 * 50,
  ms: true,
  octaves: 4,
  octaveA: 0.5,
  octaveB: 0.5,
  octaveC: 0.5,
  ambient: 0.15,
  ambientOcclusion: 0.5,
};

/** A medium with every default filled in. */
export type FullMedium = Required<Medium>;

export function fullMedium(m: Medium): FullMedium {
  const d = MEDIUM_DEFAULTS;
  return {
    light: m.light, sigmaT: m.sigmaT ?? d.sigmaT, albedo: m.albedo ?? d.albedo, g: m.g ?? d.g,
    irradiance: m.irradiance ?? d.irradiance, intensity: m.intensity ?? d.intensity, ms: m.ms ?? d.ms,
    octaves: m.octaves ?? d.octaves, octaveA: m.octaveA ?? d.octaveA, octaveB: m.octaveB ?? d.octaveB,
    octaveC: m.octaveC ?? d.octaveC, ambient: m.ambient ?? d.ambient, ambientOcclusion: m.ambientOcclusion ?? d.ambientOcclusion,
  };
}

/** The medium array cv_render_physical takes (layout in wasm/cloudview.h), defaults filled in. */
export function mediumArray(medium: Medium): Float64Array {
  const m = fullMedium(medium);
  const point = m.light.kind === 'point';
  return Float64Array.from([
    LIGHT_CODE[m.light.kind] ?? -1, ...m.light.xyz, m.sigmaT, m.albedo, m.g, point ? m.intensity : m.irradiance,
    m.ms ? 1 : 0, m.octaves, m.octaveA, m.octaveB, m.octaveC, m.ambient, m.ambientOcclusion,
  ]);
}

/** Per-octave constants, as the C core and the shader use them: weight b^i, exponent c^i, and
 * HG as k1 / (k2 - k3 cos)^1.5 with g_i = g a^i (N entries; N = 1 without ms). */
export function octaveTable(medium: Medium): { weight: number[]; exponent: number[]; k1: number[]; k2: number[]; k3: number[] } {
  const m = fullMedium(medium);
  const n = m.ms ? m.octaves : 1;
  const t = { weight: [] as number[], exponent: [] as number[], k1: [] as number[], k2: [] as number[], k3: [] as number[] };
  let w = 1, e = 1, g = m.g;
  for (let i = 0; i < n; i++) {
    t.weight.push(w); t.exponent.push(e);
    t.k1.push((1 - g * g) / (4 * Math.PI)); t.k2.push(1 + g * g); t.k3.push(2 * g);
    w *= m.octaveB; e *= m.octaveC; g *= m.octaveA;
  }
  return t;
}

// --- exact reference transmittance and empty-space bricks: types ---------------------------

export interface BricksResult {
  /** One byte per 8^3 brick (x fastest): 1 non-empty, 0 empty. */
  bricks: Uint8Array;
  /** Inclusive voxel bounding box [i0, j0, k0, i1, j1, k1] of density > 0, or null if none. */
  bbox: [number, number, number, number, number, number] | null;
}

export interface ExactOptions {
  /** Bricks from buildBricks for the same grid: empty space is skipped (same results). */
  bricks?: Uint8Array;
  /** Only these voxel indices (each < nx*ny*nz); the result has one value per entry. */
  voxels?: Uint32Array;
  /** Relative voxel size per axis; omitted: cubic voxels. */
  spacing?: Spacing;
}

export interface ExactResult {
  /** The light reaching each voxel, in [0, 1] (per listed voxel when options.voxels is given). */
  transmittance: Float32Array;
  /** Time of the cv_shade_exact call alone, in milliseconds. */
  ms: number;
}

// --- physical model: types ------------------------------------------------------------------

export interface PhysicalOptions {
  /** Bricks from buildBricks for the same grid; accepted, not used by this model. */
  bricks?: Uint8Array;
  /** Relative voxel size per axis; omitted: cubic voxels. */
  spacing?: Spacing;
}

export interface PhysicalResult {
  /** The light reaching each voxel, in [0, 1] (x fastest). */
  transmittance: Float32Array;
  /** Time of the cv_shade_physical call alone, in milliseconds. */
  ms: number;
  /** Wasm heap used by the call, in bytes (density, transmittance, work). */
  peakBytes: number;
}
