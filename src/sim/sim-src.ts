// A simulation in a link: src=sim:CASE[,seed=S][,size=NXxNYxNZ], read and written here only.
import { SIM_CASES, SIM_DEFAULT_SEED, SIM_DEFAULT_SIZE, type SimCase } from './simulation.js';
import type { SimSetup } from './protocol.js';

/** Largest grid a link may ask for (the page's simulation worker holds it in wasm memory). */
export const SIM_MAX_CELLS = 128 * 128 * 96;

export function isSimSrc(src: string | null | undefined): src is string {
  return typeof src === 'string' && src.startsWith('sim:');
}

/** Throws with the part that is wrong. */
export function parseSimSrc(src: string): SimSetup {
  const m = /^sim:([a-z]+)((?:,[a-z]+=[0-9x]+)*)$/.exec(src);
  if (!m) throw new Error('src: a simulation is sim:CASE[,seed=S][,size=NXxNYxNZ]');
  const caseName = m[1] as SimCase;
  if (!SIM_CASES.includes(caseName)) throw new Error(`src: unknown simulation case "${caseName}" (one of ${SIM_CASES.join(', ')})`);
  let seed = SIM_DEFAULT_SEED, size = SIM_DEFAULT_SIZE[caseName];
  for (const part of m[2].split(',').slice(1)) {
    const [k, v] = part.split('=');
    if (k === 'seed' && /^[0-9]{1,10}$/.test(v) && Number(v) <= 0xffffffff) seed = Number(v);
    else if (k === 'size' && /^[0-9]{1,4}x[0-9]{1,4}x[0-9]{1,4}$/.test(v)) {
      size = v.split('x').map(Number) as [number, number, number];
      if (size[0] * size[1] * size[2] > SIM_MAX_CELLS) throw new Error(`src: simulation size ${v} is above ${SIM_MAX_CELLS} cells`);
    } else throw new Error(`src: bad simulation parameter "${part}"`);
  }
  return { caseName, seed, size };
}

export function formatSimSrc(s: SimSetup): string {
  const d = SIM_DEFAULT_SIZE[s.caseName];
  const parts = [`sim:${s.caseName}`];
  if (s.seed !== SIM_DEFAULT_SEED) parts.push(`seed=${s.seed}`);
  if (s.size.some((v, i) => v !== d[i])) parts.push(`size=${s.size.join('x')}`);
  return parts.join(',');
}
