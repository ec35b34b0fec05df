// Messages between a view (main thread) and its shading worker.
import type { Light, Order } from '../core/cloudview.js';
import type { TransferFunction } from './transfer.js';
import type { Model } from './state.js';

export type LoadSource =
  | { kind: 'bytes'; bytes: Uint8Array; name: string; dims?: [number, number, number]; type?: string }
  | { kind: 'procedural'; dims: [number, number, number]; seed: number }
  | { kind: 'grid'; dims: [number, number, number]; data: Float32Array; name: string };

export type ToWorker =
  | { type: 'load'; id: number; source: LoadSource }
  | { type: 'shade'; id: number; tf: TransferFunction; light: Light; order: Order; half: boolean;
      model: Model; sigmaT: number };

export interface LoadedInfo {
  name: string;
  format: string;
  dims: [number, number, number];
  spacing: [number, number, number];
  valueType: string;
  min: number;
  max: number;
  mean: number;
  nonFinite: number;
  /** 128-bin histogram of the finite values over [min, max]. */
  histogram: Uint32Array;
  meta: Record<string, string>;
  parseMs: number;
}

export type FromWorker =
  | { type: 'loaded'; id: number; info: LoadedInfo }
  | { type: 'shaded'; id: number; dims: [number, number, number];
      /** RG8 (density, light fraction) for the thesis model; RG16F bits (density, T) otherwise. */
      texels: Uint8Array | Uint16Array; ms: number; half: boolean; replaced: number; model: Model }
  | { type: 'error'; id: number; message: string };
