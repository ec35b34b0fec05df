// Messages between the page and the simulation worker (src/sim/sim-worker.ts).
import type { SimCase, SimSource, SimStats } from './simulation.js';

export interface SimSetup { caseName: SimCase; size: [number, number, number]; seed: number; sources?: SimSource[] }

export type ToSim =
  | { type: 'reset'; setup: SimSetup }     // a new simulation (paused), its first field sent
  | { type: 'run'; stepsPerSecond: number } // steps as fast as allowed (0: unlimited)
  | { type: 'pause' }
  | { type: 'step' }                        // one step, then paused
  | { type: 'sources'; sources: SimSource[] }
  | { type: 'shown' };                      // the last field is on screen: the next may come

export type FromSim =
  | { type: 'field'; ql: Float32Array; dims: [number, number, number]; spacing: [number, number, number];
      stats: Omit<SimStats, 'profiles'>; stepsPerSecond: number; running: boolean; sources: SimSource[] }
  | { type: 'error'; message: string };
