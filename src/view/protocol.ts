// Messages between a view (main thread) and its shading worker.
import type { Light, Order, RenderView } from '../core/scene.js';
import type { VariableInfo } from '../formats/dataset.js';
import type { TransferFunction } from './transfer.js';
import type { Model } from './state.js';
import type { OpticsInfo, OpticsOptions } from '../optics/optics.js';
import type { SunChoice } from '../sky/sun-light.js';
import type { Flash } from '../scene/flashes.js';
import type { TurnedShadings } from '../scene/atlas.js';

/** A file of a dropped folder, with its path inside the folder ("cloud.zarr/QCLOUD/.zarray"). */
export interface FolderFile { path: string; file: File }

export type LoadSource =
  | { kind: 'bytes'; bytes: Uint8Array; name: string; dims?: [number, number, number]; type?: string }
  | { kind: 'procedural'; dims: [number, number, number]; seed: number }
  | { kind: 'grid'; dims: [number, number, number]; data: Float32Array; name: string }
  /** Several files at once: the time steps of one series, in name order (sorted by the worker);
   * foo.raw with its JSON sidecar foo.json is one file (one step). */
  | { kind: 'files'; files: File[] }
  /** A dropped folder: a Zarr store when it holds Zarr metadata, else its files as a series. */
  | { kind: 'folder'; name: string; files: FolderFile[] }
  /** A Zarr store over HTTP (`src=` ending in .zarr): keys fetched by the worker when needed,
   * byte ranges for sharded arrays, at most maxBytes in all. */
  | { kind: 'zarr-url'; url: string; name: string; maxBytes: number };

/** What to show of a dataset: a variable (or "A+B" sum) and a time step. */
export interface Selection {
  /** null: the dataset's default variable. */
  selection: string | null;
  time: number;
}

export type ToWorker =
  /** Opens a source; a selection the file lacks (from a link) falls back to the default with a notice. */
  | { type: 'load'; id: number; source: LoadSource; selection: string | null; time: number; optics: OpticsOptions }
  /** Shows another variable (or sum) of the open dataset; an unknown one is an error. */
  | { type: 'select'; id: number; selection: string; time: number; optics: OpticsOptions }
  | { type: 'shade'; id: number; tf: TransferFunction;
      /** A light, or the file's sun at each step (the worker resolves it per step, so shading
       * ahead keeps working while the sun moves with the time bar). */
      light: Light | typeof FILE_SUN; order: Order; half: boolean;
      model: Model; sigmaT: number; selection: string; time: number;
      /** How the field becomes extinction (src/optics), and the physical extinction's multiplier. */
      optics: OpticsOptions; extinction: number;
      /** The view's up axis and its vertical exaggeration: the voxel proportions to shade with. */
      up: 'y' | 'z'; zscale: number;
      /** Steps after `time` to shade ahead into the worker's cache (0: none); they wrap around. */
      ahead: number;
      /** ms 'volume' (physical models): also compute the multiple-scattering volume with these
       * scattering parameters; the texels are then RG16F followed by the volume (packRG16FWithVolume). */
      multiscatter?: { albedo: number; g: number };
      /** The page sweeps the light on the GPU (src/render/gpu-sweep.ts): for the physical model
       * and a sun at full resolution, reply with the sanitised densities instead of T. */
      gpu?: boolean;
      /** Physical models: also label the field's separate clouds (the scene, src/scene). */
      clouds?: boolean;
      /** Physical models: point lights besides the main one, each shaded into its own T. */
      flashes?: Flash[];
      /** Physical models: the scene's turned copies (degrees about `up`, src/scene/placement.ts):
       * the field shaded once more per turn, with the light as that turn sees it. */
      turns?: number[] }
  /** One batch of the progressive path-traced still: one sample per pixel of some rows (as
   * many as take about PATHTRACE_BATCH_MS), added to the worker's running sums. A new `key`
   * (any change of field, light, medium, camera or size) starts the sums afresh. The field,
   * sigma_t and light are those a shade request with `shade`'s fields would use. */
  | { type: 'pathtrace'; id: number; key: string; shade: Omit<Extract<ToWorker, { type: 'shade' }>, 'type' | 'id'>;
      view: RenderView; albedo: number; g: number; ambient: number; width: number; height: number; seed: number; maxSpp: number;
      /** About how long the batch may take (ms): it traces as many rows as fit, at least one. */
      batchMs: number };

/** A path tracer batch should take about this long, so shade requests wait little behind it. */
export const PATHTRACE_BATCH_MS = 50;

/** One field (variable, time step) as read and resampled to even levels. */
export interface StepInfo {
  /** The grid's own name (a series: this step's file). */
  name: string;
  /** Voxel counts after resampling uneven levels. */
  dims: [number, number, number];
  /** Per-axis voxel size in the file's units (after resampling). */
  spacing: [number, number, number];
  valueType: string;
  min: number;
  max: number;
  mean: number;
  nonFinite: number;
  /** 128-bin histogram of the finite values over [min, max]. */
  histogram: Uint32Array;
  meta: Record<string, string>;
  selection: string;
  time: number;
  /** A series: the file this step comes from. */
  stepName?: string;
  /** What the optics made of the field (droplets: the values are extinction in 1/m). */
  optics: FieldOptics;
  /** Inclusive voxel bounds of the values > 0 (the first view frames them), or null when none are. */
  box: [number, number, number, number, number, number] | null;
}

/** The optics of a field as read: OpticsInfo plus its largest extinction and column optical depth. */
export interface FieldOptics extends OpticsInfo {
  betaMaxPerM: number | null;
  tauMax: number | null;
}

export interface LoadedInfo extends StepInfo {
  /** The dataset's name (the file, the folder, or the series). */
  name: string;
  format: string;
  parseMs: number;
  /** What the dataset offers; the page lists them in its variable picker. */
  variables: VariableInfo[];
  defaultVariable: string;
  /** Time steps of the selection (1: no time axis). */
  times: number;
  /** A series: its files in step order. */
  files?: string[];
  /** Problems with the requested selection (from a link) that fell back to the defaults. */
  notices: string[];
  /** The sun of each time step: the file's (place and time), else the default sun with the reason. */
  suns: SunChoice[];
}

/** The light of a shade request that follows the file's sun. */
export const FILE_SUN = 'file-sun';

export type FromWorker =
  | { type: 'loaded'; id: number; info: LoadedInfo }
  | { type: 'shaded'; id: number; dims: [number, number, number];
      /** Per-axis voxel size of the shaded grid (file units; half resolution: doubled). */
      spacing: [number, number, number];
      /** RG8 (density, light fraction) for the thesis model; RG16F bits (density, T) otherwise. */
      texels: Uint8Array | Uint16Array; ms: number; half: boolean; replaced: number; model: Model;
      /** With `gpu`: the densities for the GPU sweep (texels then empty, ms 0). */
      density?: Float32Array;
      /** The extinction per unit density per world unit shaded with (physical optics: computed). */
      sigmaT: number;
      /** The light shaded with (the file's sun resolved for this step). */
      light: Light;
      selection: string; time: number;
      /** True when the step came from the worker's cache of shaded steps (shaded ahead). */
      cached: boolean;
      /** With `clouds`: the field's separate clouds. */
      clouds?: ShadedClouds;
      /** With `flashes`: their transmittances, four half floats per voxel (flash 0, 1, 2, then 1). */
      flashT?: Uint16Array;
      /** With `turns`: the field shaded for each turn, texels in the layout of `texels`. */
      turned?: TurnedShadings;
      /** Reading the step (0 when it was already in memory), ms. */
      readMs: number;
      /** The step's values (min, max, histogram, ...). */
      step: StepInfo }
  /** The running mean after a path tracer batch: rows above `rows` have spp + 1 samples, the
   * rest spp (rgb: 3 floats per pixel, rows from the top; all zeros while spp is 0). */
  | { type: 'traced'; id: number; key: string; spp: number; rows: number; width: number; height: number; rgb: Float32Array;
      ms: number; sigmaT: number; light: Light; spacing: [number, number, number] }
  | { type: 'error'; id: number; message: string };

/** A shaded field's separate clouds (wasm/clouds.c, 26-connected non-empty voxels): one label per
 * voxel (0: empty), and each cloud's label and inclusive voxel bounds. */
export interface ShadedClouds {
  labels: Uint32Array;
  list: { label: number; bounds: [number, number, number, number, number, number] }[];
}
