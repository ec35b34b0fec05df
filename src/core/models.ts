// The shading models behind one call, for the CLI, the page's worker and the benchmark.
import type { Core } from './cloudview.js';
import type { Light, Order, Spacing } from './scene.js';

/** thesis: the 2004 method; thesis-physical: its scheme with Beer-Lambert weights; physical:
 * O(n) propagation toward the light; exact: the ray-marched reference. */
export const MODELS = ['thesis', 'thesis-physical', 'physical', 'exact'] as const;
export type Model = (typeof MODELS)[number];

export interface ModelOptions {
  /** Processing order of the thesis models. */
  order: Order;
  /** Extinction per unit density per world unit (all but thesis). */
  sigmaT: number;
  /** exact: march step in voxels. */
  stepH: number;
  /** exact: empty-space bricks (Core.buildBricks), built once per grid and reused (built here when omitted). */
  bricks?: Uint8Array;
  /** Relative voxel size per axis (true proportions); omitted: cubic voxels. */
  spacing?: Spacing;
}

export interface ModelResult {
  /** The light reaching each voxel (alpha_avg for the thesis model). */
  transmittance: Float32Array;
  /** I_K of eq. 1 (thesis models only). */
  intensity: Float32Array | null;
  ms: number;
  /** wasm heap bytes the call used (exact: density and output only). */
  peakBytes: number;
}

/** Beyond this distance from the grid centre (world units; the grid spans 2) the physical model
 * shades a point light as a sun in its direction: the benchmark's fast-path table shows the
 * extra error falling below 1% of the model's own error from ~100 units on. */
export const FAST_PATH_DISTANCE = 300;

/** The light a model actually shades with (the directional fast path for far point lights). */
export function effectiveLight(model: Model, light: Light): Light {
  if (model !== 'physical' || light.kind !== 'point') return light;
  const d = Math.hypot(...light.xyz);
  return d > FAST_PATH_DISTANCE ? { kind: 'directional', xyz: light.xyz } : light;
}

export function shadeModel(core: Core, model: Model, density: Float32Array, dims: [number, number, number],
  light: Light, o: ModelOptions): ModelResult {
  switch (model) {
    case 'thesis': {
      const r = core.shadeThesis(density, dims, light, o.order, o.spacing);
      return { transmittance: r.transmittance, intensity: r.intensity, ms: r.ms, peakBytes: r.peakBytes };
    }
    case 'thesis-physical': {
      const r = core.shadeThesisPhysical(density, dims, light, o.sigmaT, o.order, o.spacing);
      return { transmittance: r.transmittance, intensity: r.intensity, ms: r.ms, peakBytes: r.peakBytes };
    }
    case 'physical': {
      const r = core.shadePhysical(density, dims, effectiveLight(model, light), o.sigmaT, { spacing: o.spacing });
      return { transmittance: r.transmittance, intensity: null, ms: r.ms, peakBytes: r.peakBytes };
    }
    case 'exact': {
      const r = core.shadeExact(density, dims, light, o.sigmaT, o.stepH, { bricks: o.bricks ?? core.buildBricks(density, dims).bricks, spacing: o.spacing });
      return { transmittance: r.transmittance, intensity: null, ms: r.ms, peakBytes: 8 * density.length };
    }
  }
}
