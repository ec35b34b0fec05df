// The scene the core, the CPU reference and the WebGL renderer all draw: the light, the thesis
// orders, the voxel spacing, the camera view and the medium, with their defaults. Plain types and
// constants, no wasm: src/core/cloudview.ts (the binding) packs them into the core's arrays, and
// src/render, src/view and src/cli import them from here without loading the binding.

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

export const ORDERS: readonly Order[] = ['quick', 'radix', 'slab'];
/** The core's code for each order (CV_ORDER_* in wasm/cloudview.h): the binding and the native
 * benchmark runners pass these. */
export const ORDER_CODE: Readonly<Record<Order, number>> = { quick: 0, radix: 1, slab: 2 };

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

/** Most pixels cv_render draws in one call (CV_RENDER_MAX_PIXELS). */
export const RENDER_MAX_PIXELS = 2 ** 26;
/** Most slices per box diagonal (CV_RENDER_MAX_SLICES). */
export const RENDER_MAX_SLICES = 4000;

export const RENDER_DEFAULTS = {
  up: [0, 0, 1] as const,
  fovDeg: 50,
  slices: 100,
  jitter: 0.5,
  lightColor: [1, 1, 1] as const,
  lightIntensity: 1,
  background: [0, 0, 0] as const,
};

/** The sky behind the cloud for Core.renderPhysical (cv_render_physical_sky): radiances (linear)
 * at the zenith and the horizon along `up`, and a Lambertian ground (albedo per channel, or
 * null for none) at height `groundLevel` along `up` (world units), lit by the light and the
 * medium's ambient; its direct light is shadowed by the cloud (the light's T where the ray
 * from the ground toward the light enters the grid's box). */
export interface Sky {
  up: readonly [number, number, number];
  zenith: readonly [number, number, number];
  horizon: readonly [number, number, number];
  groundAlbedo: readonly [number, number, number] | null;
  groundLevel: number;
}

// --- physically based radiance: the medium ----------------------------------------------
// World units: the grid's longest side spans [-1, 1]. All radiance is linear; the full model
// (per-sample equations, octave sum, ambient) is documented in wasm/cloudview.h.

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
  /** Multiple scattering: the octave sum (true), single scattering only (false), or 'volume', the
   * view-independent diffusion volume from Core.shadeMultiscatter (renderPhysical's multiscatter
   * argument; the GPU's fourth texture channels). Default true. */
  ms?: boolean | 'volume';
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

/** Per-octave constants, as the C core and the shader use them: weight b^i, exponent c^i, and
 * HG as k1 / (k2 - k3 cos)^1.5 with g_i = g a^i (N entries; N = 1 without ms). */
export function octaveTable(medium: Medium): { weight: number[]; exponent: number[]; k1: number[]; k2: number[]; k3: number[] } {
  const m = fullMedium(medium);
  const n = m.ms === true ? m.octaves : 1;
  const t = { weight: [] as number[], exponent: [] as number[], k1: [] as number[], k2: [] as number[], k3: [] as number[] };
  let w = 1, e = 1, g = m.g;
  for (let i = 0; i < n; i++) {
    t.weight.push(w); t.exponent.push(e);
    t.k1.push((1 - g * g) / (4 * Math.PI)); t.k2.push(1 + g * g); t.k3.push(2 * g);
    w *= m.octaveB; e *= m.octaveC; g *= m.octaveA;
  }
  return t;
}

/** The forward beam's phase asymmetry is MS_BEAM_G max(g, 0) (CV_MS_BEAM_G). */
export const MS_BEAM_G = 0.65;

/** ms 'volume', as cv_render_physical and the shader compute it: the reduced beam
 * T* = T^exponent and HG(g_b) of its forward-scattered part T* - T as k1 / (k2 - k3 cos)^1.5. */
export function msBeam(albedo: number, g: number): { exponent: number; k1: number; k2: number; k3: number } {
  const f = g > 0 ? g : 0, gb = MS_BEAM_G * f;
  return { exponent: 1 - albedo * f, k1: (1 - gb * gb) / (4 * Math.PI), k2: 1 + gb * gb, k3: 2 * gb };
}

/** The path tracer's defaults (Core.renderPathtrace's options): samples per pixel, seed, and
 * scattering events per path (0: unlimited). */
export const PATHTRACE_DEFAULTS = { spp: 64, seed: 1, maxDepth: 0 };
