// The JS face of the C core: one method per export of cloudview.wasm, taking and returning
// typed arrays. Memory inside the wasm heap is taken with cv_sbrk for the duration of a
// call and given back afterwards (last in, first out), as meshoptimizer's JS glue does.
import { readCString, type CoreExports } from './wasm.js';
import { ORDER_CODE, PATHTRACE_DEFAULTS, RENDER_DEFAULTS, RENDER_MAX_PIXELS, fullMedium, type LightKind, type Light, type Medium,
  type Order, type RenderView, type Sky, type Spacing } from './scene.js';

// The scene's types and constants live in ./scene.ts (no wasm); re-exported here for the callers
// that still import them from the binding.
export {
  ORDERS, ORDER_CODE, RENDER_DEFAULTS, RENDER_MAX_PIXELS, RENDER_MAX_SLICES, MEDIUM_DEFAULTS, MEDIUM_MAX_OCTAVES,
  MEDIUM_MIN_R2, MS_BEAM_G, PATHTRACE_DEFAULTS, fullMedium, octaveTable, msBeam,
} from './scene.js';
export type { LightKind, Light, Order, Spacing, RenderView, Sky, Medium, FullMedium } from './scene.js';

/** Bytes a call reserves for its spacing (3 doubles, 8-aligned). */
const SPACING_BYTES = 32;

const LIGHT_CODE: Record<LightKind, number> = { point: 0, directional: 1 };

/**
 * The core's error codes: the one enum of wasm/cloudview.h, mirrored here once. What each one
 * means is the core's own text, cv_error_name.
 */
export const CV_ERR = {
  NULL: -1, DIMS: -2, LIGHT: -3, ORDER: -4, KIND: -5, WORK: -6, VIEW: -7, IMAGE: -8, PARAM: -9, SPACING: -10, MEDIUM: -16,
} as const;

/** cv_error_name of every code in CV_ERR ("CV_ERR_X: meaning"), read from the first Core made. */
const ERROR_NAMES = new Map<number, string>();

function readErrorNames(x: CoreExports): void {
  if (ERROR_NAMES.size) return;
  for (const code of Object.values(CV_ERR)) ERROR_NAMES.set(code, readCString(x.memory, x.cv_error_name(code)));
}

/** The core's name and meaning of a code; before any Core is made (mediumArray, lightCode on
 * their own), the bare name from CV_ERR. */
function errorName(code: number): string {
  const known = ERROR_NAMES.get(code);
  if (known) return known;
  const key = (Object.keys(CV_ERR) as (keyof typeof CV_ERR)[]).find((k) => CV_ERR[k] === code);
  return key ? `CV_ERR_${key}` : `error ${code}`;
}

/** An error code returned by the core, with its name and meaning (and what was wrong, when known). */
export class CoreError extends Error {
  constructor(readonly fn: string, readonly code: number, detail?: string) {
    super(`${fn}: ${errorName(code)}${detail ? ` (${detail})` : ''}`);
    this.name = 'CoreError';
  }
}

/**
 * The core's code for a light's kind. Every call that passes a light to wasm goes through here:
 * an unknown kind is refused by name, where LIGHT_CODE[kind] would be undefined and wasm would
 * read it as 0, a point light.
 */
export function lightCode(fn: string, light: Light): number {
  const kind: unknown = light?.kind;
  if (typeof kind === 'string' && Object.hasOwn(LIGHT_CODE, kind)) return LIGHT_CODE[kind as LightKind];
  throw new CoreError(fn, CV_ERR.KIND, `got ${typeof kind === 'string' ? `'${kind}'` : String(kind)}; accepted: ${Object.keys(LIGHT_CODE).map((k) => `'${k}'`).join(', ')}`);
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
  constructor(readonly exports: CoreExports) {
    readErrorNames(exports);
  }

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
    if (spacing.length !== 3) throw new CoreError('spacing', CV_ERR.SPACING);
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
    if (!n) throw new CoreError(fn, CV_ERR.DIMS);
    if (density.length !== n) {
      throw new Error(`${fn}: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    if (!(order in ORDER_CODE)) throw new CoreError(fn, CV_ERR.ORDER);
    const kind = lightCode(fn, light);
    const work = this.thesisWorkBytes(nx, ny, nz);
    const bytes4 = (n * 4 + 15) & ~15;
    return this.withHeap(3 * bytes4 + work + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pI = ptr + 2 * bytes4, pWork = (ptr + 3 * bytes4 + 7) & ~7;
      const pSpacing = this.spacingAt(pWork + work, spacing);
      this.f32(pDensity, n).set(density);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = call([pDensity, nx, ny, nz, pSpacing, kind, lx, ly, lz, ORDER_CODE[order], pT, pI, pWork, work]);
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
    const kind = lightCode('cv_thesis_blur', light);
    const [lx, ly, lz] = light.xyz;
    return this.exports.cv_thesis_blur(kind, lx, ly, lz, k[0], k[1], k[2]);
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
    if (!n) throw new CoreError('cv_render', CV_ERR.DIMS);
    if (density.length !== n || light.length !== n) {
      throw new Error(`cv_render: density and light need ${n} values for dims ${nx}x${ny}x${nz}, have ${density.length} and ${light.length}`);
    }
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 ||
      width * height > RENDER_MAX_PIXELS) {
      throw new CoreError('cv_render', CV_ERR.IMAGE);
    }
    const values = renderViewArray(view, 'cv_render');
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
   * The view's light colour times intensity scales the radiance; its background is radiance,
   * or with `sky` the sky and ground behind the cloud (cv_render_physical_sky).
   */
  renderPhysical(density: Float32Array, transmittance: Float32Array, dims: readonly [number, number, number],
    view: RenderView, medium: Medium, width: number, height: number, spacing?: Spacing,
    multiscatter?: Float32Array, sky?: Sky): RenderResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_render_physical', CV_ERR.DIMS);
    if (density.length !== n || transmittance.length !== n) {
      throw new Error(`cv_render_physical: density and transmittance need ${n} values for dims ${nx}x${ny}x${nz}, have ${density.length} and ${transmittance.length}`);
    }
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 ||
      width * height > RENDER_MAX_PIXELS) {
      throw new CoreError('cv_render_physical', CV_ERR.IMAGE);
    }
    const values = renderViewArray(view, 'cv_render_physical');
    const med = mediumArray(medium, 'cv_render_physical');
    // ms 'volume': the multiple-scattering volume (shadeMultiscatter), two floats per voxel.
    const msVol = med[MEDIUM.MS] === 2 ? multiscatter : undefined;
    if (med[MEDIUM.MS] === 2 && (!msVol || msVol.length !== MS_CHANNELS * n)) {
      throw new Error(`cv_render_physical: ms 'volume' needs the multiscatter volume, ${MS_CHANNELS * n} values for dims ${nx}x${ny}x${nz}, have ${msVol?.length ?? 0}`);
    }
    const bytes4 = (n * 4 + 15) & ~15;
    const bytesM = msVol ? MS_CHANNELS * bytes4 : 0;
    const viewBytes = (VIEW_DOUBLES + MEDIUM_DOUBLES + SKY_DOUBLES) * 8 + 8;
    const pixels = width * height;
    return this.withHeap(2 * bytes4 + bytesM + viewBytes + pixels * 12 + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pM = ptr + 2 * bytes4, pView = (pM + bytesM + 7) & ~7;
      const pMedium = pView + VIEW_DOUBLES * 8, pSky = pMedium + MEDIUM_DOUBLES * 8, pRgb = pView + viewBytes;
      const pSpacing = this.spacingAt(pRgb + pixels * 12, spacing);
      this.f32(pDensity, n).set(density);
      this.f32(pT, n).set(transmittance);
      if (msVol) this.f32(pM, MS_CHANNELS * n).set(msVol);
      new Float64Array(this.exports.memory.buffer, pView, VIEW_DOUBLES).set(values);
      new Float64Array(this.exports.memory.buffer, pMedium, MEDIUM_DOUBLES).set(med);
      if (sky) new Float64Array(this.exports.memory.buffer, pSky, SKY_DOUBLES).set(skyArray(sky));
      const t0 = performance.now();
      const err = this.exports.cv_render_physical_sky(pDensity, pT, msVol ? pM : 0, nx, ny, nz, pSpacing, pView, pMedium,
        sky ? pSky : 0, width, height, pRgb);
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
    if (!n) throw new CoreError('cv_build_bricks', CV_ERR.DIMS);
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
    if (!n) throw new CoreError('cv_shade_exact', CV_ERR.DIMS);
    if (density.length !== n) {
      throw new Error(`cv_shade_exact: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    const kind = lightCode('cv_shade_exact', light);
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
      const err = this.exports.cv_shade_exact(pDensity, nx, ny, nz, pSpacing, kind, lx, ly, lz, sigmaT,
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
   * in [0, 1e6]. peakBytes counts the wasm heap the call uses: density, transmittance and work.
   */
  shadePhysical(density: Float32Array, dims: readonly [number, number, number], light: Light, sigmaT: number,
    options: PhysicalOptions = {}): PhysicalResult {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_shade_physical', CV_ERR.DIMS);
    if (density.length !== n) {
      throw new Error(`cv_shade_physical: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    const kind = lightCode('cv_shade_physical', light);
    const { spacing } = options;
    const work = this.physicalWorkBytes(nx, ny, nz);
    const bytes4 = (n * 4 + 15) & ~15;
    const bytesW = (work + 15) & ~15;
    return this.withHeap(2 * bytes4 + bytesW + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pT = ptr + bytes4, pWork = pT + bytes4;
      const pSpacing = this.spacingAt(pWork + bytesW, spacing);
      this.f32(pDensity, n).set(density);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = this.exports.cv_shade_physical(pDensity, nx, ny, nz, pSpacing, kind, lx, ly, lz,
        sigmaT, pT, work ? pWork : 0, work);
      const ms = performance.now() - t0;
      if (err) throw new CoreError('cv_shade_physical', err);
      return { transmittance: this.f32(pT, n).slice(), ms, peakBytes: 2 * bytes4 + bytesW };
    });
  }

  // --- multiple scattering volume (cv_shade_multiscatter; model in wasm/cloudview.h) ---

  /** Bytes of work memory cv_shade_multiscatter needs at a level (0 for invalid dims or level). */
  multiscatterWorkBytes(nx: number, ny: number, nz: number, level: number): number {
    return this.exports.cv_multiscatter_work_bytes(nx, ny, nz, level) >>> 0;
  }

  /**
   * The multiple-scattering volume for a light: per voxel (M0, M1x, M1y, M1z), interleaved
   * (MS_CHANNELS floats), the radiance of light scattered at least once per unit of the light's
   * power (the sun's irradiance or the point light's intensity), toward a camera direction w
   * (unit, world frame) as max(0, M0 + M1 . w):
   * delta-isotropic diffusion solved by multigrid (wasm/multiscatter.c). transmittance is the
   * light's T per voxel (shadePhysical). level: the solve grid is 2^level voxel blocks
   * (default: 1 above 96^3 voxels, else 0); cycles: V-cycles (default MULTISCATTER_CYCLES, 3).
   */
  shadeMultiscatter(density: Float32Array, transmittance: Float32Array, dims: readonly [number, number, number],
    light: Light, sigmaT: number, albedo: number, g: number, options: MultiscatterOptions = {}): MultiscatterResult {
    const fn = 'cv_shade_multiscatter';
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError(fn, CV_ERR.DIMS);
    if (density.length !== n || transmittance.length !== n) {
      throw new Error(`${fn}: density and transmittance need ${n} values for dims ${nx}x${ny}x${nz}, have ${density.length} and ${transmittance.length}`);
    }
    const kind = lightCode(fn, light);
    const level = options.level ?? (n > 96 ** 3 ? 1 : 0);
    const cycles = options.cycles ?? MULTISCATTER_CYCLES;
    const work = this.multiscatterWorkBytes(nx, ny, nz, level);
    if (!work) throw new CoreError(fn, CV_ERR.PARAM);
    const bytes4 = (n * 4 + 15) & ~15;
    const bytesW = (work + 15) & ~15;
    const statsBytes = MULTISCATTER_STATS * 8;
    return this.withHeap((2 + MS_CHANNELS) * bytes4 + bytesW + statsBytes + 16 + SPACING_BYTES, (ptr) => {
      const pWork = (ptr + 15) & ~15, pDensity = pWork + bytesW, pT = pDensity + bytes4, pOut = pT + bytes4;
      const pStats = pOut + MS_CHANNELS * bytes4;
      const pSpacing = this.spacingAt(pStats + statsBytes, options.spacing);
      this.f32(pDensity, n).set(density);
      this.f32(pT, n).set(transmittance);
      const [lx, ly, lz] = light.xyz;
      const t0 = performance.now();
      const err = this.exports.cv_shade_multiscatter(pDensity, nx, ny, nz, pSpacing, kind, lx, ly, lz,
        sigmaT, albedo, g, pT, level, cycles, pOut, pStats, pWork, work);
      const ms = performance.now() - t0;
      if (err) throw new CoreError(fn, err);
      const st = new Float64Array(this.exports.memory.buffer, pStats, MULTISCATTER_STATS);
      const residuals = Array.from(st.subarray(7, 7 + cycles));
      return {
        multiscatter: this.f32(pOut, MS_CHANNELS * n).slice(), ms, peakBytes: (2 + MS_CHANNELS) * bytes4 + bytesW, level, cycles,
        stats: { injected: st[0], absorbed: st[1], escaped: st[2], levels: st[3], cells: st[4], rhsNorm: st[6], residuals },
      };
    });
  }

  // --- path tracer: the ground truth for multiple scattering (cv_render_pathtrace,
  // cv_pathtrace_slab; model in wasm/cloudview.h) ---

  /**
   * The path tracer's majorant grid for a density (one float per 8^3 brick: the largest density
   * of the brick and one voxel around it). Build once per grid and pass as
   * PathtraceOptions.majorants to skip the per-call scan.
   */
  pathtraceMajorants(density: Float32Array, dims: readonly [number, number, number]): Float32Array {
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError('cv_pathtrace_majorants', CV_ERR.DIMS);
    if (density.length !== n) {
      throw new Error(`cv_pathtrace_majorants: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    }
    const nb = this.exports.cv_pathtrace_majorant_count(nx, ny, nz) >>> 0;
    const bytes4 = (n * 4 + 15) & ~15;
    return this.withHeap(bytes4 + nb * 4 + 16, (ptr) => {
      const pDensity = ptr, pMaj = ptr + bytes4;
      this.f32(pDensity, n).set(density);
      const err = this.exports.cv_pathtrace_majorants(pDensity, nx, ny, nz, pMaj);
      if (err) throw new CoreError('cv_pathtrace_majorants', err);
      return this.f32(pMaj, nb).slice();
    });
  }

  /**
   * Unbiased volumetric path tracing (delta tracking, next-event estimation, Russian roulette)
   * of the medium, light and camera of renderPhysical: linear radiance, the ground truth for
   * multiple scattering. Adds options.spp samples per pixel (sample indices sppBegin ..
   * sppBegin + spp - 1) of the pixels in options.tile to options.accum / accumSq (fresh zeros
   * when omitted), so a caller can render progressively or in tiles: each (seed, pixel, sample)
   * gives the same bits whichever call computes it. rgb is sum / (sppBegin + spp): the mean when
   * accum already held samples 0 .. sppBegin - 1 of those pixels.
   */
  renderPathtrace(density: Float32Array, dims: readonly [number, number, number], view: RenderView, medium: Medium,
    width: number, height: number, options: PathtraceOptions = {}): PathtraceResult {
    const fn = 'cv_render_pathtrace';
    const [nx, ny, nz] = dims;
    const n = this.voxelCount(nx, ny, nz);
    if (!n) throw new CoreError(fn, CV_ERR.DIMS);
    if (density.length !== n) throw new Error(`${fn}: density has ${density.length} values, dims ${nx}x${ny}x${nz} need ${n}`);
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 ||
      width * height > RENDER_MAX_PIXELS) {
      throw new CoreError(fn, CV_ERR.IMAGE);
    }
    const spp = options.spp ?? PATHTRACE_DEFAULTS.spp, sppBegin = options.sppBegin ?? 0;
    const seed = options.seed ?? PATHTRACE_DEFAULTS.seed, maxDepth = options.maxDepth ?? PATHTRACE_DEFAULTS.maxDepth;
    const u32 = (x: number) => Number.isInteger(x) && x >= 0 && x <= 0xffffffff;
    if (!u32(spp) || !u32(sppBegin) || !u32(seed) || !Number.isInteger(maxDepth) || maxDepth < 0 || maxDepth > 0x7fffffff) {
      throw new CoreError(fn, CV_ERR.PARAM);
    }
    const [x0, y0, x1, y1] = options.tile ?? [0, 0, width, height];
    const pixels = width * height;
    for (const [name, a] of [['accum', options.accum], ['accumSq', options.accumSq]] as const) {
      if (a && a.length !== 3 * pixels) throw new Error(`${fn}: ${name} has ${a.length} values, a ${width}x${height} image needs ${3 * pixels}`);
    }
    const nb = this.exports.cv_pathtrace_majorant_count(nx, ny, nz) >>> 0;
    if (options.majorants && options.majorants.length !== nb) {
      throw new Error(`${fn}: majorants has ${options.majorants.length} values, dims ${nx}x${ny}x${nz} need ${nb}`);
    }
    const values = renderViewArray(view, fn);
    const med = mediumArray(medium, fn);
    const bytes4 = (n * 4 + 15) & ~15, bytesM = (nb * 4 + 15) & ~15, bytesI = (pixels * 12 + 15) & ~15;
    const fixed = (VIEW_DOUBLES + MEDIUM_DOUBLES + PATHTRACE_STATS) * 8 + 8;
    return this.withHeap(bytes4 + bytesM + 2 * bytesI + fixed + 16 + SPACING_BYTES, (ptr) => {
      const pDensity = ptr, pMaj = ptr + bytes4, pAcc = pMaj + bytesM, pAccSq = pAcc + bytesI;
      const pView = (pAccSq + bytesI + 7) & ~7, pMedium = pView + VIEW_DOUBLES * 8, pStats = pMedium + MEDIUM_DOUBLES * 8;
      const pSpacing = this.spacingAt(pStats + PATHTRACE_STATS * 8, options.spacing);
      this.f32(pDensity, n).set(density);
      const t0 = performance.now();
      let err = 0;
      if (options.majorants) this.f32(pMaj, nb).set(options.majorants);
      else err = this.exports.cv_pathtrace_majorants(pDensity, nx, ny, nz, pMaj);
      if (err) throw new CoreError('cv_pathtrace_majorants', err);
      const majorantMs = performance.now() - t0;
      const acc = this.f32(pAcc, 3 * pixels), accSq = this.f32(pAccSq, 3 * pixels);
      if (options.accum) acc.set(options.accum); else acc.fill(0);
      if (options.accumSq) accSq.set(options.accumSq); else accSq.fill(0);
      new Float64Array(this.exports.memory.buffer, pView, VIEW_DOUBLES).set(values);
      new Float64Array(this.exports.memory.buffer, pMedium, MEDIUM_DOUBLES).set(med);
      const t1 = performance.now();
      err = this.exports.cv_render_pathtrace(pDensity, nx, ny, nz, pSpacing, pMaj, pView, pMedium, width, height,
        x0, y0, x1, y1, seed >>> 0, sppBegin >>> 0, spp >>> 0, maxDepth, pAcc, pAccSq, pStats);
      const ms = performance.now() - t1;
      if (err) throw new CoreError(fn, err);
      const st = new Float64Array(this.exports.memory.buffer, pStats, PATHTRACE_STATS);
      const stats = { paths: st[0], capped: st[1], events: st[2], steps: st[3] };
      const sum = this.f32(pAcc, 3 * pixels).slice(), sumSq = this.f32(pAccSq, 3 * pixels).slice();
      const total = sppBegin + spp;
      const rgb = new Float32Array(3 * pixels);
      if (total > 0) for (let i = 0; i < rgb.length; i++) rgb[i] = sum[i] / total;
      const tilePixels = (x1 - x0) * (y1 - y0);
      return {
        rgb, sum, sumSq, spp: total, ms, majorantMs,
        usPerSample: tilePixels * spp > 0 ? (1e3 * ms) / (tilePixels * spp) : 0,
        meanEvents: stats.paths > 0 ? stats.events / stats.paths : 0,
        ...stats,
      };
    });
  }

  /**
   * The path tracer's scattering kernel in a plane-parallel uniform slab of optical thickness
   * tau (albedo, HG g, collimated incidence at cosine mu0 on the top): the reflected flux R, the
   * diffusely transmitted flux and the direct transmission as fractions of the incident flux,
   * from `photons` photons, with their standard errors.
   */
  pathtraceSlab(tau: number, albedo: number, g: number, mu0: number, photons: number, seed = 1, maxDepth = 0): SlabResult {
    const fn = 'cv_pathtrace_slab';
    if (!Number.isInteger(photons) || photons < 1 || photons > 0xffffffff || !Number.isInteger(seed) || seed < 0 ||
      seed > 0xffffffff || !Number.isInteger(maxDepth) || maxDepth < 0 || maxDepth > 0x7fffffff) {
      throw new CoreError(fn, CV_ERR.PARAM);
    }
    return this.withHeap(PATHTRACE_SLAB_OUT * 8 + 8, (ptr) => {
      const p = (ptr + 7) & ~7;
      const t0 = performance.now();
      const err = this.exports.cv_pathtrace_slab(tau, albedo, g, mu0, photons >>> 0, seed >>> 0, maxDepth, p);
      const ms = performance.now() - t0;
      if (err) throw new CoreError(fn, err);
      const o = new Float64Array(this.exports.memory.buffer, p, PATHTRACE_SLAB_OUT);
      return { R: o[0], Tdiffuse: o[1], Tdirect: o[2], seR: o[3], seTdiffuse: o[4], seTdirect: o[5], capped: o[6],
        meanEvents: o[7], photons, ms };
    });
  }
}

/** Doubles in cv_render's view array (CV_VIEW_DOUBLES). */
export const VIEW_DOUBLES = 19;
/** Offsets into the view array (CV_VIEW_* in wasm/cloudview.h; vectors take 3 doubles). */
export const VIEW = {
  EYE: 0, TARGET: 3, UP: 6, FOV: 9, SLICES: 10, JITTER: 11, COLOR: 12, INTENSITY: 15, BACKGROUND: 16,
} as const;

/** Doubles of cv_render_physical_sky's sky array (CV_SKY_DOUBLES). */
export const SKY_DOUBLES = 14;

/** The sky array of cv_render_physical_sky (layout in wasm/cloudview.h). */
export function skyArray(s: Sky): Float64Array {
  const g = s.groundAlbedo;
  return Float64Array.from([...s.up, ...s.zenith, ...s.horizon, g ? 1 : 0, ...(g ?? [0, 0, 0]), s.groundLevel]);
}

export interface RenderResult {
  /** RGB floats, 3 per pixel, rows from the top-left. */
  rgb: Float32Array;
  /** Time of the cv_render call alone, in milliseconds. */
  ms: number;
}

/** The view array cv_render takes (layout in wasm/cloudview.h, offsets VIEW), defaults filled
 * in; a vector that is not 3 numbers is CV_ERR_VIEW (fn names the caller in the error). */
export function renderViewArray(view: RenderView, fn = 'renderViewArray'): Float64Array {
  const d = RENDER_DEFAULTS;
  const a = new Float64Array(VIEW_DOUBLES);
  const vec = (at: number, v: readonly number[]) => {
    if (v.length !== 3) throw new CoreError(fn, CV_ERR.VIEW);
    a.set(v, at);
  };
  vec(VIEW.EYE, view.eye);
  vec(VIEW.TARGET, view.target);
  vec(VIEW.UP, view.up ?? d.up);
  a[VIEW.FOV] = view.fovDeg ?? d.fovDeg;
  a[VIEW.SLICES] = view.slices ?? d.slices;
  a[VIEW.JITTER] = view.jitter ?? d.jitter;
  vec(VIEW.COLOR, view.lightColor ?? d.lightColor);
  a[VIEW.INTENSITY] = view.lightIntensity ?? d.lightIntensity;
  vec(VIEW.BACKGROUND, view.background ?? d.background);
  return a;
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
/** Offsets into the medium array (CV_MEDIUM_* in wasm/cloudview.h; LIGHT takes 3 doubles). */
export const MEDIUM = {
  KIND: 0, LIGHT: 1, SIGMA_T: 4, ALBEDO: 5, G: 6, POWER: 7, MS: 8, OCTAVES: 9, OCTAVE_A: 10, OCTAVE_B: 11, OCTAVE_C: 12,
  AMBIENT: 13, AO: 14,
} as const;

/** The medium array cv_render_physical takes (layout in wasm/cloudview.h, offsets MEDIUM),
 * defaults filled in; fn names the caller in its errors. The light's xyz is read as the models
 * read it (a missing coordinate is NaN: CV_ERR_LIGHT from the core). */
export function mediumArray(medium: Medium, fn = 'mediumArray'): Float64Array {
  const m = fullMedium(medium);
  const point = m.light.kind === 'point';
  const a = new Float64Array(MEDIUM_DOUBLES);
  a[MEDIUM.KIND] = lightCode(fn, m.light);
  const [lx, ly, lz] = m.light.xyz;
  a[MEDIUM.LIGHT] = lx; a[MEDIUM.LIGHT + 1] = ly; a[MEDIUM.LIGHT + 2] = lz;
  a[MEDIUM.SIGMA_T] = m.sigmaT;
  a[MEDIUM.ALBEDO] = m.albedo;
  a[MEDIUM.G] = m.g;
  a[MEDIUM.POWER] = point ? m.intensity : m.irradiance;
  a[MEDIUM.MS] = m.ms === 'volume' ? 2 : m.ms ? 1 : 0;
  a[MEDIUM.OCTAVES] = m.octaves;
  a[MEDIUM.OCTAVE_A] = m.octaveA;
  a[MEDIUM.OCTAVE_B] = m.octaveB;
  a[MEDIUM.OCTAVE_C] = m.octaveC;
  a[MEDIUM.AMBIENT] = m.ambient;
  a[MEDIUM.AO] = m.ambientOcclusion;
  return a;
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

// --- multiple scattering volume: types -------------------------------------------------------

/** V-cycles shadeMultiscatter runs by default (each cuts the residual about 4x). */
export const MULTISCATTER_CYCLES = 3;
/** Floats per voxel of the multiple-scattering volume, (M0, M1x, M1y, M1z) (CV_MS_CHANNELS). */
export const MS_CHANNELS = 4;
/** Doubles of cv_shade_multiscatter's stats (CV_MS_STATS). */
export const MULTISCATTER_STATS = 7 + 32;

export interface MultiscatterOptions {
  /** The solve grid is 2^level voxel blocks, 0..2 (default 1 above 96^3 voxels, else 0). */
  level?: number;
  /** Multigrid V-cycles, 1..32 (default MULTISCATTER_CYCLES). */
  cycles?: number;
  /** Relative voxel size per axis; omitted: cubic voxels. */
  spacing?: Spacing;
}

export interface MultiscatterResult {
  /** (M0, M1x, M1y, M1z) per voxel, interleaved (MS_CHANNELS n floats), per unit of the light's power. */
  multiscatter: Float32Array;
  /** Time of the cv_shade_multiscatter call alone, in milliseconds. */
  ms: number;
  /** Wasm heap used by the call (density, transmittance, output, work). */
  peakBytes: number;
  level: number;
  cycles: number;
  /** The discrete solution's energy balance and the residual after each cycle (L2). */
  stats: { injected: number; absorbed: number; escaped: number; levels: number; cells: number; rhsNorm: number; residuals: number[] };
}

// --- path tracer: types --------------------------------------------------------------------

/** Doubles of cv_render_pathtrace's stats (CV_PATHTRACE_STATS) and cv_pathtrace_slab's out. */
export const PATHTRACE_STATS = 4;
export const PATHTRACE_SLAB_OUT = 8;
/** Tracking steps one path may take before it is cut short (CV_PATHTRACE_MAX_STEPS). */
export const PATHTRACE_MAX_STEPS = 1000000;

export interface PathtraceOptions {
  /** Samples per pixel to add (default 64; 0 adds nothing). */
  spp?: number;
  /** Index of the first sample (default 0): sppBegin .. sppBegin + spp - 1 are added. */
  sppBegin?: number;
  /** Any 32-bit unsigned integer (default 1). */
  seed?: number;
  /** Scattering events allowed per path: 0 unlimited (default), 1 single scattering. */
  maxDepth?: number;
  /** Pixels px in [x0, x1), py in [y0, y1) (default: the whole image). */
  tile?: readonly [number, number, number, number];
  /** From pathtraceMajorants for the same density (default: built for this call). */
  majorants?: Float32Array;
  /** Running sums (3 floats per pixel) to add to; default zeros. */
  accum?: Float32Array;
  /** Running sums of squared samples; default zeros. */
  accumSq?: Float32Array;
  /** Relative voxel size per axis; omitted: cubic voxels. */
  spacing?: Spacing;
}

export interface PathtraceResult {
  /** Linear RGB radiance, sum / spp (3 floats per pixel, rows from the top-left). */
  rgb: Float32Array;
  /** The running sums after this call (pass back as accum / accumSq to continue). */
  sum: Float32Array;
  sumSq: Float32Array;
  /** sppBegin + spp: the samples per pixel rgb divides by. */
  spp: number;
  /** Time of the cv_render_pathtrace call alone, and of building the majorants, in ms. */
  ms: number;
  majorantMs: number;
  /** Microseconds per sample per pixel (this call). */
  usPerSample: number;
  /** Paths traced, paths cut at PATHTRACE_MAX_STEPS, scattering events and tracking steps (this call). */
  paths: number;
  capped: number;
  events: number;
  steps: number;
  /** Mean scattering events per path. */
  meanEvents: number;
}

export interface SlabResult {
  /** Reflected, diffusely transmitted and directly transmitted fractions of the incident flux. */
  R: number;
  Tdiffuse: number;
  Tdirect: number;
  /** Their standard errors. */
  seR: number;
  seTdiffuse: number;
  seTdirect: number;
  /** Photons cut at PATHTRACE_MAX_STEPS. */
  capped: number;
  /** Mean scattering events per photon. */
  meanEvents: number;
  photons: number;
  ms: number;
}
