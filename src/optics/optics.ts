// Optics from the file's own variables: a known cloud water or ice amount becomes extinction
// in 1/m (droplets.ts), which the models take as a normalised density beta / beta_max and an
// extinction sigma_t = beta_max * (metres per world unit) per world unit; optical depth is then
// the integral of beta over metres, whatever the grid's size. Unknown quantities keep the
// density path (values are densities, sigma_t is the user's).
import type { Dataset } from '../formats/dataset.js';
import type { Grid } from '../formats/grid.js';
import { standardAtmosphereDensity, wrfAirDensity } from './atmosphere.js';
import { DROPLET_PRESETS, PARTICLES, dropletK, extinction, reffFromNumber, type DropletPreset } from './droplets.js';
import { reffFactor, selectionQuantity, type Quantity } from './quantity.js';

export const OPTICS_MODES = ['auto', 'droplets', 'density'] as const;
export type OpticsMode = (typeof OPTICS_MODES)[number];

export interface OpticsOptions {
  mode: OpticsMode;
  /** A constant effective radius (micron) instead of the file's or the default. */
  reffMicron?: number;
  /** Droplet number (per cm^3) or a preset: the effective radius follows the water content. */
  droplets?: number | DropletPreset;
  /** A constant air density (kg/m^3) instead of the derived one. */
  airDensity?: number;
}

export interface OpticsInfo {
  optics: 'droplets' | 'density';
  /** Why the density path was kept, when it was. */
  reason: string | null;
  phase: Quantity['phase'] | null;
  /** The file's quantity when known (also on the density path, when that was kept for another
   * reason: e.g. cloud water on levels of unknown height). */
  quantity: Quantity['kind'] | null;
  /** A constant radius, or null when it varies (file radius, droplet number). */
  reffMicron: number | null;
  reffSource: string | null;
  airDensitySource: string | null;
  albedo: number | null;
  g: number | null;
}

/** A grid of extinction (1/m) on the file's levels, with what was assumed. */
export interface ExtinctionGrid {
  grid: Grid;
  info: OpticsInfo;
}

/** The density path, with why; q: the file's quantity when it is a known one (the density path
 * kept for another reason: it is still cloud water, which the view's ground default asks). */
function densityPath(grid: Grid, reason: string, q: Quantity | null = null): ExtinctionGrid {
  return {
    grid,
    info: { optics: 'density', reason, phase: q?.phase ?? null, quantity: q?.kind ?? null, reffMicron: null, reffSource: null,
      airDensitySource: null, albedo: null, g: null },
  };
}

/** Level heights in metres (the file's levels, else even levels from half a gap above 0). */
function levelHeights(grid: Grid): number[] {
  const nz = grid.dims[2];
  if (grid.levels && grid.levels.length === nz) return grid.levels;
  return Array.from({ length: nz }, (_, k) => (k + 0.5) * grid.spacing[2]);
}

/** Whether the grid's spacing is in metres on every axis (needed for physical optical depth). */
export function spacingInMetres(grid: Grid): boolean {
  return grid.meta.spacingUnits === 'm' && grid.spacing.every((s) => Number.isFinite(s) && s > 0);
}

/** A same-dims companion variable of the selection at this time step, or null. */
async function companion(ds: Dataset | null, grid: Grid, time: number, pick: (name: string, units?: string) => boolean) {
  if (!ds) return null;
  const v = ds.variables.find((x) => pick(x.name, x.units) && x.dims.join() === grid.dims.join());
  if (!v) return null;
  return { info: v, grid: await ds.read(v.name, Math.min(time, v.times - 1)) };
}

/**
 * Turns the selected field into extinction (1/m) when its name and units say what it is
 * (mode auto or droplets); mode droplets refuses a field it cannot convert. `ds` (may be null)
 * provides the companions: WRF state for air density, an effective radius variable.
 */
export async function extinctionOf(grid: Grid, ds: Dataset | null, time: number, o: OpticsOptions): Promise<ExtinctionGrid> {
  if (o.mode === 'density') return densityPath(grid, 'optics density chosen');
  const q = selectionQuantity(grid.meta.variable, grid.meta.units);
  const refuse = (why: string): ExtinctionGrid => {
    if (o.mode === 'droplets') throw new Error(`${grid.name}: optics droplets: ${why}`);
    return densityPath(grid, why, q);
  };
  if (!q) {
    return refuse(`variable ${JSON.stringify(grid.meta.variable ?? 'density')} with units ${JSON.stringify(grid.meta.units ?? 'none')} is not a known cloud water or ice amount (expected e.g. QCLOUD/ql in kg/kg or lwc in g/m^3)`);
  }
  if (!spacingInMetres(grid)) return refuse('the voxel spacing is not known in metres (optical depth needs it)');
  const n = grid.data.length;
  const plane = grid.dims[0] * grid.dims[1];
  const heights = levelHeights(grid);

  // Water content W in kg/m^3.
  const w = new Float32Array(n);
  let airDensitySource: string | null = null;
  if (q.kind === 'content') {
    for (let i = 0; i < n; i++) w[i] = grid.data[i] * q.toSI;
  } else {
    let rho: Float32Array | null = null;
    if (o.airDensity !== undefined) {
      airDensitySource = `constant ${o.airDensity} kg/m^3`;
    } else if (ds && (rho = await wrfAirDensity(ds, time, grid.dims))) {
      airDensitySource = 'WRF state (P+PB, T+300, QVAPOR; virtual temperature)';
    } else {
      airDensitySource = 'US Standard Atmosphere 1976 at each level height';
    }
    for (let k = 0, i = 0; k < grid.dims[2]; k++) {
      const level = o.airDensity ?? standardAtmosphereDensity(heights[k]);
      for (let p = 0; p < plane; p++, i++) {
        const r = rho ? (Number.isFinite(rho[i]) ? rho[i] : standardAtmosphereDensity(heights[k])) : level;
        w[i] = grid.data[i] * q.toSI * r;
      }
    }
  }

  // Effective radius: --reff, a droplet number, the file's radius, else the default.
  const defaults = PARTICLES[q.phase];
  let reffMicron: number | null = null;
  let reffSource: string;
  const beta = new Float32Array(n);
  const fileReff = o.reffMicron === undefined && o.droplets === undefined
    ? await companion(ds, grid, time, (name, units) => reffFactor(name, units) !== null) : null;
  if (o.reffMicron !== undefined) {
    reffMicron = o.reffMicron;
    reffSource = 'constant (--reff)';
    for (let i = 0; i < n; i++) beta[i] = extinction(w[i], reffMicron * 1e-6, q.phase);
  } else if (o.droplets !== undefined) {
    if (q.phase !== 'liquid') throw new Error(`${grid.name}: optics: a droplet number applies to liquid water, not ${q.phase}`);
    const preset = typeof o.droplets === 'string' ? DROPLET_PRESETS[o.droplets] : null;
    const perCm3 = preset ? preset.perCm3 : (o.droplets as number);
    const k = preset ? preset.k : dropletK(perCm3);
    reffSource = `from ${perCm3} droplets per cm^3 (k = ${k}, Martin et al. 1994)`;
    for (let i = 0; i < n; i++) beta[i] = w[i] > 0 ? extinction(w[i], reffFromNumber(w[i], perCm3 * 1e6, k), 'liquid') : 0;
  } else if (fileReff) {
    const f = reffFactor(fileReff.info.name, fileReff.info.units)!;
    reffSource = `file variable ${fileReff.info.name} (default ${defaults.reffMicron} micron where it is 0)`;
    for (let i = 0; i < n; i++) {
      const r = fileReff.grid.data[i] * f;
      beta[i] = extinction(w[i], Number.isFinite(r) && r > 0 ? r : defaults.reffMicron * 1e-6, q.phase);
    }
  } else {
    reffMicron = defaults.reffMicron;
    reffSource = 'default';
    for (let i = 0; i < n; i++) beta[i] = extinction(w[i], reffMicron * 1e-6, q.phase);
  }
  for (let i = 0; i < n; i++) if (!Number.isFinite(w[i])) beta[i] = NaN;

  return {
    grid: { ...grid, data: beta, valueType: 'float32', meta: { ...grid.meta, units: '1/m', quantity: `extinction of ${grid.meta.variable}` } },
    info: { optics: 'droplets', reason: null, phase: q.phase, quantity: q.kind, reffMicron, reffSource,
      airDensitySource, albedo: defaults.albedo, g: defaults.g },
  };
}

/** What the shading models take from an extinction grid on even levels. */
export interface ModelExtinction {
  /** beta / beta_max, in [0, 1] (NaN stays NaN: the core reads it as 0). */
  density: Float32Array;
  /** Largest extinction in the grid (1/m). */
  betaMax: number;
  /** Largest optical depth of a vertical column (the up axis), sum of beta dz over metres. */
  tauMax: number;
}

/** Normalises an extinction grid (1/m, even levels, spacing in metres) for the models. */
export function modelExtinction(beta: Grid, upAxis: 0 | 1 | 2 = 2): ModelExtinction {
  const [nx, ny, nz] = beta.dims;
  let betaMax = 0;
  for (const v of beta.data) if (v > betaMax) betaMax = v;
  const density = new Float32Array(beta.data.length);
  const inv = betaMax > 0 ? 1 / betaMax : 0;
  for (let i = 0; i < density.length; i++) density[i] = beta.data[i] * inv;
  // Column sums along the up axis.
  const dims = [nx, ny, nz];
  const stride = [1, nx, nx * ny][upAxis];
  const len = dims[upAxis];
  const du = beta.spacing[upAxis];
  let tauMax = 0;
  for (let i = 0; i < beta.data.length; i++) {
    const c = Math.floor(i / stride) % len;
    if (c !== 0) continue; // start of a column
    let tau = 0;
    for (let m = 0; m < len; m++) {
      const v = beta.data[i + m * stride];
      if (v > 0) tau += v * du;
    }
    if (tau > tauMax) tauMax = tau;
  }
  return { density, betaMax, tauMax };
}

/**
 * Metres per world unit along the up axis, for the grid as the core lays it out (`spacing` the
 * core gets, possibly exaggerated; undefined = cubic voxels) with `metres` the true spacing.
 * With a vertical exaggeration the vertical optical depth stays physical (docs/models.md, "Physical optics").
 */
export function metresPerWorldUnit(dims: readonly number[], metres: readonly number[], spacing: readonly number[] | undefined, upAxis: 0 | 1 | 2 = 2): number {
  const s = spacing ?? [1, 1, 1];
  const longest = Math.max(dims[0] * s[0], dims[1] * s[1], dims[2] * s[2]);
  const h = (2 * s[upAxis]) / longest; // world size of one voxel along the up axis
  return metres[upAxis] / h;
}
