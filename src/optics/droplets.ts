// Cloud particles' optics at visible wavelengths, in the geometric-optics limit (size parameter
// 2 pi r / lambda ~ 100 for 10 micron droplets): extinction efficiency 2, so
//   beta = 3 W / (2 rho_p r_eff)   [1/m]   (W: condensate content in kg/m^3)
// (Hansen & Travis 1974; Stephens 1978). Defaults documented in docs/models.md "Physical optics".
import type { Phase } from './quantity.js';

/** Densities of liquid water and of ice (kg/m^3). */
export const RHO_WATER = 1000;
export const RHO_ICE = 917;

export interface ParticleDefaults {
  /** Effective radius used when the file gives neither a radius nor a droplet number (micron). */
  reffMicron: number;
  /** Single-scattering albedo in visible light. */
  albedo: number;
  /** Henyey-Greenstein asymmetry of the phase function. */
  g: number;
}

/** Liquid: 10 micron droplets, g 0.85 (Mie for 10 micron at 550 nm gives 0.86); ice: 30 micron,
 * g 0.75 (the range of Baum et al. 2005 for mid-latitude cirrus). Absorption by water and ice
 * at 550 nm is negligible: albedo 0.99999. */
export const PARTICLES: Record<Phase, ParticleDefaults> = {
  liquid: { reffMicron: 10, albedo: 0.99999, g: 0.85 },
  ice: { reffMicron: 30, albedo: 0.99999, g: 0.75 },
};

/** Droplet number presets (per cm^3) and the ratio k = r_v^3 / r_e^3 (Martin et al. 1994). */
export const DROPLET_PRESETS = {
  maritime: { perCm3: 100, k: 0.8 },
  continental: { perCm3: 300, k: 0.67 },
} as const;
export type DropletPreset = keyof typeof DROPLET_PRESETS;

/** k for a droplet number given as a number: maritime below 300 per cm^3, continental from it. */
export function dropletK(perCm3: number): number {
  return perCm3 < DROPLET_PRESETS.continental.perCm3 ? DROPLET_PRESETS.maritime.k : DROPLET_PRESETS.continental.k;
}

/** Effective radius (m) of liquid water W (kg/m^3) in N droplets per m^3: r_e = (3 W / (4 pi rho_w N k))^(1/3). */
export function reffFromNumber(w: number, perM3: number, k: number): number {
  return Math.cbrt((3 * w) / (4 * Math.PI * RHO_WATER * perM3 * k));
}

/** Extinction (1/m) of W kg/m^3 of particles of effective radius r (m). */
export function extinction(w: number, reffM: number, phase: Phase): number {
  if (!(w > 0) || !(reffM > 0)) return 0;
  return (3 * w) / (2 * (phase === 'ice' ? RHO_ICE : RHO_WATER) * reffM);
}
