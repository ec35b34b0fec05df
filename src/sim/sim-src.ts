// A simulation in a link: src=sim:CASE[,seed=S][,size=NXxNYxNZ], read and written here only.
import { SIM_CASES, SIM_DEFAULT_SEED, SIM_DEFAULT_SIZE, SIM_MAX_SOURCES, type SimCase, type SimSource } from './simulation.js';

/** The moisture flux a source carries with its heat flux (w'qt' per w'thl', m/s per K m/s: a
 * moist patch, about equal latent and sensible heat). */
export const SOURCE_MOISTURE_PER_HEAT = 5e-4;

export function sourceOf(x: number, y: number, radius: number, heatFlux: number): SimSource {
  return { x, y, radius, heatFlux, moistureFlux: Math.min(2e-3, heatFlux * SOURCE_MOISTURE_PER_HEAT) };
}
import type { SimSetup } from './protocol.js';

/** Largest grid a link may ask for (the page's simulation worker holds it in wasm memory). */
export const SIM_MAX_CELLS = 128 * 128 * 96;

export function isSimSrc(src: string | null | undefined): src is string {
  return typeof src === 'string' && src.startsWith('sim:');
}

/** Throws with the part that is wrong. */
export function parseSimSrc(src: string): SimSetup {
  const m = /^sim:([a-z]+)((?:,[a-z]+=[0-9x._+]+)*)$/.exec(src);
  if (!m) throw new Error('src: a simulation is sim:CASE[,seed=S][,size=NXxNYxNZ][,src=X_Y_R_H+...]');
  const caseName = m[1] as SimCase;
  if (!SIM_CASES.includes(caseName)) throw new Error(`src: unknown simulation case "${caseName}" (one of ${SIM_CASES.join(', ')})`);
  let seed = SIM_DEFAULT_SEED, size = SIM_DEFAULT_SIZE[caseName];
  let sources: SimSource[] | undefined;
  for (const part of m[2].split(',').slice(1)) {
    const [k, v] = part.split('=');
    if (k === 'seed' && /^[0-9]{1,10}$/.test(v) && Number(v) <= 0xffffffff) seed = Number(v);
    else if (k === 'size' && /^[0-9]{1,4}x[0-9]{1,4}x[0-9]{1,4}$/.test(v)) {
      size = v.split('x').map(Number) as [number, number, number];
      if (size[0] * size[1] * size[2] > SIM_MAX_CELLS) throw new Error(`src: simulation size ${v} is above ${SIM_MAX_CELLS} cells`);
    } else if (k === 'src' && /^[0-9._]+(\+[0-9._]+)*$/.test(v)) {
      sources = v.split('+').map((q) => {
        const n = q.split('_').map(Number);
        if (n.length !== 4 || !n.every(Number.isFinite) || !(n[2] > 0) || !(n[3] >= 0 && n[3] <= 2)) {
          throw new Error(`src: a simulation source is X_Y_R_H (metres, metres, radius > 0 m, heat flux 0..2 K m/s), found "${q}"`);
        }
        return sourceOf(n[0], n[1], n[2], n[3]);
      });
      if (sources.length > SIM_MAX_SOURCES) throw new Error(`src: at most ${SIM_MAX_SOURCES} simulation sources`);
    } else throw new Error(`src: bad simulation parameter "${part}"`);
  }
  return { caseName, seed, size, ...(sources ? { sources } : {}) };
}

export function formatSimSrc(s: SimSetup): string {
  const d = SIM_DEFAULT_SIZE[s.caseName];
  const parts = [`sim:${s.caseName}`];
  if (s.seed !== SIM_DEFAULT_SEED) parts.push(`seed=${s.seed}`);
  if (s.size.some((v, i) => v !== d[i])) parts.push(`size=${s.size.join('x')}`);
  if (s.sources) parts.push(`src=${s.sources.map((q) => [q.x, q.y, q.radius, q.heatFlux].map((v) => +v.toFixed(3)).join('_')).join('+')}`);
  return parts.join(',');
}
