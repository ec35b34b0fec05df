// CloudView: one lit, self-shadowed cloud in a canvas. It owns the WebGL2 renderer, a
// shading worker (the wasm core), the camera and the view state, and reports what happens as
// events: load, shade, step, frame, error, notice, statechange, playstate, ready. The page and
// <cloud-view> use it. A file with several variables shows one (or a sum) at a time; a time
// series (a file's time axis, or several files) shows one step, and plays.
// Its parts: the worker client (worker-client.ts), input (orbit-controls.ts), playback
// (player.ts), the path-traced still (pathtrace-still.ts), load inputs (load-input.ts), frame
// timing and statistics (frame-timer.ts, frame-stats.ts), what a shade depends on
// (shade-request.ts), the light's exposure and sky (lighting.ts), the first camera
// (first-camera.ts), the GPU sweep while a field changes (gpu-shading.ts). It keeps loading
// and variable selection, when to re-shade, when it is ready, and drawing.
import { radianceShownAs } from '../sky/sky-colours.js';
import { PATHTRACE_DEFAULTS, type Light, type Medium, type RenderView } from '../core/scene.js';
import { VolumeRenderer } from '../render/renderer.js';
import { FrameTimer } from './frame-timer.js';
import { chooseSlices, type SliceChoice } from '../render/slices.js';
import { distance, type Camera, type Vec3 } from '../render/camera.js';
import { DEFAULT_STATE, opticsOptions, scattering, type ViewState } from './state.js';
import { upAxisOf } from '../formats/grid.js';
import { voxelSizes } from '../core/voxel-size.js';
import type { TransferFunction } from './transfer.js';
import { DEFAULT_FETCH_LIMIT } from './fetch-limited.js';
import { LatestWins } from './shade-scheduler.js';
import { PATHTRACE_BATCH_MS, type LoadedInfo, type LoadSource } from './protocol.js';
import { WorkerClient } from './worker-client.js';
import { DEFAULT_SAMPLES, resolveLoadInput, type LoadInput, type SampleSource } from './load-input.js';
import { PATHTRACE_MAX_SPP, PathtraceStill, type PathtraceRequest, type TracedImage } from './pathtrace-still.js';
import { OrbitControls } from './orbit-controls.js';
import { Player } from './player.js';
import { GpuShading } from './gpu-shading.js';
import { emptyStats, recordFrame, type ViewStats } from './frame-stats.js';
import { followingExposure, skyFor } from './lighting.js';
import { sceneTurns, shadeKey, shadeParams } from './shade-request.js';
import { firstCamera } from './first-camera.js';
import { groundFraction } from '../render/picking.js';
import { SceneLayer } from './scene-layer.js';
import type { ImpostorOptions } from '../scene/lod.js';
import type { ShadedClouds } from './protocol.js';
import type { TurnedShadings } from '../scene/atlas.js';

export type Controls = 'none' | 'minimal' | 'full';

export interface CloudViewOptions {
  state?: Partial<ViewState>;
  /** none: no input; minimal: orbit and zoom; full: also pan, fly (keys), light drag. */
  controls?: Controls;
  /** URL of the bundled worker (dist/public/worker.js); default next to this module's bundle. */
  workerUrl?: string | URL;
  background?: Vec3;
  /** Largest remote file fetched, in bytes. */
  fetchLimit?: number;
  /** Sample catalogue: id -> how to load it. */
  samples?: Record<string, SampleSource>;
  /** The transfer function a newly loaded grid starts with (default: keep the current one). */
  autoTransfer?: (info: LoadedInfo) => TransferFunction;
}

export { DEFAULT_SAMPLES, PATHTRACE_MAX_SPP, type LoadInput, type SampleSource };

/** The variable (or "A+B" sum; null: the file's default) and time step a load opens at. */
export interface LoadSelection {
  variable?: string | null;
  time?: number;
  /** What a link (or the element's attributes) set and a new file must not reset; everything
   * else that belongs to the old file is reset: camera (framed on the new one), up axis (the
   * file's convention), vertical exaggeration (1), light (the file's sun). */
  keep?: { camera?: boolean; up?: boolean; zscale?: boolean; light?: boolean };
}

/** Playback speeds offered by the page, in steps per second. */
export const PLAY_SPEEDS = [0.5, 1, 2, 4, 8] as const;
/** Most steps shaded ahead of the one shown (the worker caches at most 8 steps, 512 MB). */
const MAX_AHEAD = 7;

export type { ViewStats } from './frame-stats.js';

type ShadeJob = { generation: number; half: boolean };

const HALF_RES_ABOVE_MS = 60; // re-shade at half resolution while dragging when a full shade takes longer

export class CloudView extends EventTarget {
  readonly canvas: HTMLCanvasElement;
  state: ViewState;
  info: LoadedInfo | null = null;
  readonly stats: ViewStats = emptyStats();
  /** The (selection, time) on screen: what the last shade that was drawn showed. */
  shown: { selection: string; time: number } | null = null;

  private gl: WebGL2RenderingContext;
  private renderer: VolumeRenderer | null;
  private worker: WorkerClient;
  private generation = 0;
  private shadedGeneration = -1;
  private lastUpload: { dims: [number, number, number]; spacing: [number, number, number]; texels: Uint8Array | Uint16Array;
    half: boolean; model: ViewState['model']; sigmaT: number; light: Light; gpu: boolean; clouds?: ShadedClouds; flashT?: Uint16Array; turned?: TurnedShadings } | null = null;
  /** The scene of clouds (scene-layer.ts): draws the upload instead of the renderer while active. */
  private scene: SceneLayer;
  /** The upload the single-volume renderer holds. */
  private singleHolds: unknown = null;
  private gpuShading: GpuShading;
  private lastFullShadeMs = 0;
  /** Reading plus shading one step at full resolution, last time it was not cached (ms). */
  private lastStepMs = 0;
  private loadCount = 0;
  private selectSeq = 0;
  private player: Player;
  private scheduler: LatestWins<ShadeJob>;
  private timer: FrameTimer;
  private redrawQueued = false;
  private disposed = false;
  private lost = false;
  private dragging = false;
  private controls: OrbitControls | null = null;
  /** Impostors the last frame drawn left for later frames (SceneStats.deferred; 0 unless it drew the scene). */
  private deferredCaptures = 0;
  private background: Vec3;
  private backgroundRadiance: Vec3;
  private fetchLimit: number;
  private samples: Record<string, SampleSource>;
  private abort: AbortController | null = null;
  private resizeObserver: ResizeObserver | null = null;
  private cleanups: (() => void)[] = [];
  private isReady = false;
  private autoTransfer: ((info: LoadedInfo) => TransferFunction) | null;
  private still: PathtraceStill;
  /** About how long one path tracer batch may keep the worker (ms; tests set it low to split passes into rows). */
  pathtraceBatchMs = PATHTRACE_BATCH_MS;

  constructor(canvas: HTMLCanvasElement, options: CloudViewOptions = {}) {
    super();
    this.canvas = canvas;
    this.state = { ...structuredClone(DEFAULT_STATE), ...(options.state ?? {}) };
    this.background = options.background ?? [0.36, 0.52, 0.74];
    // The physical path composites over a radiance: the one the tone map (exposure 1) turns
    // into the thesis path's background colour.
    this.backgroundRadiance = radianceShownAs(this.background, 1);
    this.fetchLimit = options.fetchLimit ?? DEFAULT_FETCH_LIMIT;
    this.samples = options.samples ?? DEFAULT_SAMPLES;
    this.autoTransfer = options.autoTransfer ?? null;
    const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true, alpha: false });
    if (!gl) throw new Error('WebGL2 is not available in this browser');
    this.gl = gl;
    this.renderer = new VolumeRenderer(gl);
    this.scene = new SceneLayer(gl);
    this.gpuShading = new GpuShading(gl);
    this.timer = new FrameTimer(gl);
    this.stats.frameSource = this.timer.source;
    this.worker = new WorkerClient(options.workerUrl ?? new URL('./worker.js', import.meta.url),
      (message) => this.fail(`shading worker failed: ${message}`));
    this.still = new PathtraceStill(this.worker, {
      disposed: () => this.disposed,
      redraw: () => this.requestRedraw(),
      fail: (message) => this.fail(message),
    });
    this.player = new Player({
      times: () => this.info?.times ?? 1,
      onScreen: () => this.shown !== null && this.shown.time === this.state.time && !this.scheduler.busy,
      advance: (n) => this.setState({ time: (this.state.time + 1) % n }),
      // Shade further ahead now that it plays.
      started: () => this.reshade(false),
      changed: (playing, speed) => this.emit('playstate', { playing, speed }),
    });
    this.scheduler = new LatestWins((job) => this.runShade(job));
    this.listen(canvas, 'webglcontextlost', (e) => { e.preventDefault(); this.lost = true; });
    this.listen(canvas, 'webglcontextrestored', () => this.restoreContext());
    if (typeof ResizeObserver !== 'undefined') {
      this.resizeObserver = new ResizeObserver(() => this.requestRedraw());
      this.resizeObserver.observe(canvas);
    }
    const controls = options.controls ?? 'full';
    if (controls !== 'none') {
      this.controls = new OrbitControls(canvas, {
        getCamera: () => this.camera,
        setCamera: (cam) => this.setState({ camera: cam.eye, target: cam.target }),
        getLight: () => this.state.light,
        setLight: (light) => this.setLight(light),
        setDragging: (on) => this.setDragging(on),
        requestRedraw: () => this.requestRedraw(),
      }, controls);
    }
  }

  // --- public API ------------------------------------------------------------------------

  get ready(): boolean {
    return this.isReady;
  }

  /** Loads a grid: a URL or sample:ID, a File, several Files (a time series), a folder, or
   * bytes with a name; at `select`'s variable and time (a link's: one the file lacks falls back to
   * the default with a `notice` event). Rejects with a clear message; the previous cloud stays
   * on screen when it fails. */
  async load(src: LoadInput, onProgress?: (loaded: number, total: number | null) => void, keepTransfer = false,
    select: LoadSelection = {}): Promise<LoadedInfo> {
    this.setReady(false);
    this.loadCount++;
    this.abort?.abort();
    const abort = (this.abort = new AbortController());
    try {
      const { source, up } = await resolveLoadInput(src, { samples: this.samples, fetchLimit: this.fetchLimit, onProgress, signal: abort.signal });
      const info = await this.loadSource(source, abort.signal, select.variable ?? null, select.time ?? 0);
      if (typeof src === 'string') this.state.src = src;
      else this.state.src = null;
      const keep = select.keep ?? {};
      if (!keep.up) this.state.up = up ?? upAxisOf(info.format, info.meta);
      if (!keep.zscale) this.state.zscale = 1;
      if (!keep.light) this.state.lightAuto = true;
      if (!keep.camera) this.frameCamera(info);
      this.applySelection(info);
      for (const n of info.notices) this.emit('notice', { message: n });
      if (this.autoTransfer && !keepTransfer) this.state.tf = this.autoTransfer(info);
      this.afterLoad(info);
      return info;
    } catch (e) {
      // A view disposed mid-load (an element removed) rejects quietly: nobody is left to tell.
      if ((e as Error).name !== 'AbortError' && !this.disposed) this.fail((e as Error).message);
      this.maybeReady();
      throw e;
    }
  }

  /** The physical path's exposure, following the light's irradiance at the grid's centre. */
  followingExposure(): number {
    return followingExposure(this.state);
  }

  /** Puts the camera where a person would first look at this field. */
  private frameCamera(info: LoadedInfo): void {
    const aspect = this.canvas.clientWidth > 0 ? this.canvas.clientHeight / this.canvas.clientWidth : 0.75;
    const f = firstCamera(info, this.state, aspect);
    this.state.camera = f.eye;
    this.state.target = f.target;
  }

  /** Module API: shows a density grid given as values (x fastest). */
  async setVolume(data: Float32Array, dims: [number, number, number], name = 'volume'): Promise<LoadedInfo> {
    this.setReady(false);
    this.loadCount++;
    const info = await this.loadSource({ kind: 'grid', dims, data: data.slice(), name }, undefined, null, 0);
    this.state.src = null;
    this.applySelection(info);
    if (this.autoTransfer) this.state.tf = this.autoTransfer(info);
    this.afterLoad(info);
    return info;
  }

  /** The ground point under a client (CSS) position on the canvas, as fractions (0..1) of the
   * grid along its two horizontal axes; null off the ground or with nothing shown. */
  pickGround(clientX: number, clientY: number): [number, number] | null {
    const up = this.lastUpload;
    if (!up) return null;
    const r = this.canvas.getBoundingClientRect();
    const h = voxelSizes(up.dims, up.spacing);
    const half = [0, 1, 2].map((a) => (up.dims[a] * h[a]) / 2) as Vec3;
    return groundFraction(this.camera, clientX - r.left, clientY - r.top, r.width, r.height, half, this.state.up === 'y' ? 1 : 2);
  }

  /** While on, the physical model's sun transmittance is swept on the GPU (src/view/gpu-shading.ts)
   * and multiple scattering is the shader's octave sum: for a field that changes every few frames
   * (a running simulation). Off again, the next shade is the full wasm model. */
  setLiveShading(on: boolean): void {
    if (this.gpuShading.enabled === on) return;
    this.gpuShading.enabled = on;
    if (this.info) this.reshade(false);
  }

  /** Sets the light (it no longer follows the file's sun; setState({ lightAuto: true }) returns to it). */
  setLight(light: Light): void {
    this.setState({ light, lightAuto: false });
  }

  setCamera(camera: Camera): void {
    this.setState({ camera: camera.eye, target: camera.target, fov: camera.fovDeg });
  }

  get camera(): Camera {
    return { eye: [...this.state.camera], target: [...this.state.target], up: this.upVector(), fovDeg: this.state.fov };
  }

  /** Applies part of a state; re-shades only when the light, transfer function, model, order or
   * time step changed, re-reads when the variable changed, reloads only when src changed;
   * anything else just redraws. */
  setState(partial: Partial<ViewState>): void {
    const before = this.state;
    this.state = { ...before, ...partial };
    const times = this.info?.times ?? 1;
    if (!Number.isInteger(this.state.time) || this.state.time < 0) this.state.time = 0;
    if (this.info && this.state.time >= times) this.state.time = times - 1;
    const stepChanged = this.state.time !== before.time;
    const variableChanged = partial.variable !== undefined && partial.variable !== before.variable;
    // What the shading depends on (src/view/shade-request.ts); the rest is applied when drawing.
    const reshade = shadeKey(before, this.info?.optics) !== shadeKey(this.state, this.info?.optics);
    if (partial.src !== undefined && partial.src !== before.src && partial.src !== null) {
      this.load(partial.src, undefined, partial.tf !== undefined, { variable: this.state.variable, time: this.state.time }).catch(() => undefined);
    } else if (variableChanged && this.info) {
      this.selectVariable(this.state.variable, before.variable, partial.tf !== undefined);
    } else if ((reshade || stepChanged) && this.info) {
      this.setReady(false);
      this.reshade(this.dragging && !stepChanged);
    } else if (partial.clouds !== undefined || partial.place !== undefined) {
      this.uploadShown();
    }
    this.emit('statechange', this.state);
    this.requestRedraw();
  }

  /** Plays the time series at `speed` steps per second (looping); each step is shaded ahead. */
  play(speed = this.player.speed): void {
    this.player.play(speed);
  }

  pause(): void {
    this.player.pause();
  }

  get playing(): boolean {
    return this.player.playing;
  }

  get playSpeed(): number {
    return this.player.speed;
  }

  /** While true, light changes re-shade at half resolution if full shading is slow. */
  setDragging(on: boolean): void {
    const was = this.dragging;
    this.dragging = on;
    // On release: the full grid after a half-resolution preview, and (a time series) the steps ahead.
    if (was && !on && (this.lastUpload?.half || (this.info?.times ?? 1) > 1)) this.reshade(false);
  }

  requestRedraw(): void {
    if (this.redrawQueued || this.disposed) return;
    this.redrawQueued = true;
    requestAnimationFrame((now) => this.frame(now));
  }

  /** Draws synchronously now (tests, benchmarks) and returns the frame time in ms: this one
   * waits for the GPU (one pixel read back), which the frames the page draws never do. */
  drawNow(override: Partial<SliceChoice> = {}): number {
    return this.draw(override);
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.player.dispose();
    this.abort?.abort();
    this.worker.terminate();
    this.timer.dispose();
    this.gpuShading.dispose();
    this.scene.dispose();
    this.renderer?.dispose();
    this.renderer = null;
    this.resizeObserver?.disconnect();
    this.controls?.dispose();
    this.controls = null;
    for (const c of this.cleanups) c();
    this.cleanups = [];
    this.gl.getExtension('WEBGL_lose_context')?.loseContext();
  }

  // --- loading and shading ------------------------------------------------------------------

  private async loadSource(source: LoadSource, signal: AbortSignal | undefined, selection: string | null, time: number): Promise<LoadedInfo> {
    const transfer = source.kind === 'bytes' ? [source.bytes.buffer] : source.kind === 'grid' ? [source.data.buffer] : [];
    const reply = await this.worker.request({ type: 'load', source, selection, time, optics: opticsOptions(this.state) }, transfer);
    if (signal?.aborted) throw Object.assign(new Error('aborted'), { name: 'AbortError' });
    if (reply.type !== 'loaded') throw new Error('unexpected worker reply');
    return reply.info;
  }

  /** The state follows what was opened: the variable (kept in links when there is a choice) and step. */
  private applySelection(info: LoadedInfo): void {
    this.state.variable = info.variables.length > 1 || info.selection !== info.defaultVariable ? info.selection : null;
    this.state.time = info.time;
    if (info.times < 2) this.pause();
  }

  /** Shows another variable or sum of the open dataset; on failure the previous one stays. */
  private async selectVariable(variable: string | null, before: string | null, keepTransfer: boolean): Promise<void> {
    const info0 = this.info!;
    const seq = ++this.selectSeq, loads = this.loadCount;
    const selection = variable ?? info0.defaultVariable;
    if (selection === info0.selection) {
      this.state.variable = info0.variables.length > 1 ? selection : null;
      return;
    }
    this.setReady(false);
    try {
      const reply = await this.worker.request({ type: 'select', selection, time: this.state.time, optics: opticsOptions(this.state) });
      if (reply.type !== 'loaded') throw new Error('unexpected worker reply');
      // A newer file, or a newer choice of variable, wins.
      if (seq !== this.selectSeq || loads !== this.loadCount || this.disposed) return;
      const info: LoadedInfo = { ...reply.info, ...(info0.files ? { files: info0.files } : {}) };
      this.applySelection(info);
      if (this.autoTransfer && !keepTransfer) this.state.tf = this.autoTransfer(info);
      this.afterLoad(info);
    } catch (e) {
      if (this.disposed) return;
      if (seq !== this.selectSeq || loads !== this.loadCount) return;
      this.state.variable = before;
      this.emit('statechange', this.state);
      this.fail((e as Error).message);
      this.maybeReady();
    }
  }

  private afterLoad(info: LoadedInfo): void {
    this.info = info;
    this.shown = null;
    this.generation++;
    this.emit('load', info);
    this.emit('statechange', this.state);
    this.reshade(false);
  }

  private reshade(half: boolean): void {
    this.scheduler.submit({ generation: this.generation, half: half && this.lastFullShadeMs > HALF_RES_ABOVE_MS });
  }

  /** Steps to shade ahead of the one asked for: the next one when paused, more when playing fast. */
  private aheadCount(): number {
    const n = this.info?.times ?? 1;
    // Not while the light is dragged: each move would shade the next steps too.
    if (n < 2 || this.dragging) return 0;
    if (!this.player.playing) return 1;
    const need = Math.ceil((this.player.speed * Math.max(1, this.lastStepMs)) / 1000) + 1;
    return Math.min(MAX_AHEAD, n - 1, Math.max(2, need));
  }

  private async runShade(job: ShadeJob): Promise<void> {
    if (this.disposed || !this.info) return;
    const info = this.info;
    const time = Math.min(this.state.time, info.times - 1);
    const turns = sceneTurns(this.state);
    try {
      const reply = await this.worker.request({ type: 'shade', ...shadeParams(this.state, info, time, job.half, this.aheadCount()),
        ...(this.gpuShading.wanted(this.state.model) ? { gpu: true }
          : this.state.ms === 'volume' && this.state.model !== 'thesis' ? { multiscatter: scattering(this.state, this.info.optics) } : {}),
        ...(SceneLayer.wantsClouds(this.state) && !this.gpuShading.wanted(this.state.model) ? { clouds: true } : {}),
        ...(this.state.flashes.length && this.state.model !== 'thesis' ? { flashes: this.state.flashes } : {}),
        ...(turns.length && !this.gpuShading.wanted(this.state.model) ? { turns } : {}) });
      if (reply.type !== 'shaded' || job.generation !== this.generation || this.disposed) return;
      if (!reply.half) this.lastFullShadeMs = reply.ms;
      if (!reply.half && !reply.cached) this.lastStepMs = reply.ms + reply.readMs;
      this.stats.shadeMs = reply.ms;
      this.stats.shadeHalf = reply.half;
      this.stats.step = info.times > 1 ? { time: reply.time, times: info.times, cached: reply.cached } : null;
      // Densities for the GPU sweep: swept here (or, if this context cannot, shaded again on the wasm).
      let gpuMs: number | null = null;
      if (reply.density) {
        if (this.lost || !this.renderer) return;
        gpuMs = this.gpuShading.show(this.renderer, reply.dims, reply.density, reply.light, reply.sigmaT, reply.spacing);
        if (gpuMs === null) { this.reshade(false); return; }
        this.stats.shadeMs = gpuMs;
      }
      this.stats.shadeGpu = gpuMs !== null;
      this.lastUpload = { dims: reply.dims, spacing: reply.spacing, texels: reply.texels, half: reply.half, model: reply.model, sigmaT: reply.sigmaT, light: reply.light, gpu: gpuMs !== null,
        ...(reply.clouds ? { clouds: reply.clouds } : {}), ...(reply.flashT ? { flashT: reply.flashT } : {}), ...(reply.turned ? { turned: reply.turned } : {}) };
      // Following the file's sun: the state shows the light of the step on screen (no re-shade).
      if (this.state.lightAuto && JSON.stringify(this.state.light) !== JSON.stringify(reply.light)) {
        this.state.light = reply.light;
        this.emit('statechange', this.state);
      }
      // The spacing the worker shaded with (true proportions, exaggerated up axis).
      if (!this.lost && this.renderer && gpuMs === null) this.uploadShown();
      this.shadedGeneration = job.generation;
      const stepChanged = this.shown?.time !== reply.time;
      this.shown = { selection: reply.selection, time: reply.time };
      // The step's own values (range, histogram) replace the previous step's, all at once.
      this.info = { ...info, ...reply.step, name: info.name };
      this.emit('shade', { ms: reply.ms, half: reply.half, dims: reply.dims, replaced: reply.replaced, time: reply.time, cached: reply.cached });
      if (stepChanged) this.emit('step', { time: reply.time, times: info.times, stepName: reply.step.stepName ?? null });
      // A half-resolution preview that is no longer needed is replaced by the full grid.
      if (reply.half && !this.dragging) this.reshade(false);
      this.requestRedraw();
    } catch (e) {
      if (this.disposed) return;
      // A step that cannot be read: the last good frame stays, and so does its time.
      if (job.generation === this.generation && this.shown && this.state.time !== this.shown.time) {
        this.pause();
        this.state = { ...this.state, time: this.shown.time };
        this.emit('statechange', this.state);
      }
      this.fail((e as Error).message);
      // The frame after this job ends sets the ready flag again (the last good frame is drawn).
      this.requestRedraw();
    }
  }

  private fail(message: string): void {
    this.emit('error', { message });
  }

  private restoreContext(): void {
    this.lost = false;
    this.renderer = new VolumeRenderer(this.gl);
    this.timer = new FrameTimer(this.gl);
    this.stats.frameSource = this.timer.source;
    this.gpuShading.lost();
    this.scene.lost();
    this.singleHolds = null;
    if (this.lastUpload?.gpu) this.reshade(false);
    else if (this.lastUpload) this.uploadShown();
    this.requestRedraw();
  }

  /** Gives the last upload to the scene (when it draws it) or to the single-volume renderer. */
  private uploadShown(): void {
    const up = this.lastUpload;
    if (!up || !this.renderer || up.gpu) return;
    let scene = false;
    try {
      scene = this.scene.update(up, this.state);
    } catch (e) {
      // A scene the context cannot hold (the atlas over its 3D texture limit): one volume instead.
      this.fail(`scene: ${(e as Error).message}; drawing the field as one volume`);
      this.scene.active = false;
    }
    if (!scene && this.singleHolds !== up) {
      this.renderer.setVolume(up.dims, up.texels, up.spacing, up.flashT);
      this.singleHolds = up;
    }
  }

  /** The scene's impostor policy (src/scene/lod.ts), live: benchmarks and tests tune it. */
  get impostorOptions(): ImpostorOptions {
    return this.scene.impostorOptions;
  }

  /** The world position of the centre of the largest cloud shown (the largest labelled cloud's
   * box, else the non-empty voxels' box, else the origin): where the page puts a new flash. */
  largestCloudCentre(): [number, number, number] {
    const up = this.lastUpload;
    if (!up) return [0, 0, 0];
    const vol = (b: readonly number[]) => (b[3] - b[0] + 1) * (b[4] - b[1] + 1) * (b[5] - b[2] + 1);
    const b = up.clouds?.list.length ? [...up.clouds.list].sort((p, q) => vol(q.bounds) - vol(p.bounds))[0].bounds : this.info?.box;
    if (!b) return [0, 0, 0];
    const h = voxelSizes(up.dims, up.spacing);
    // info.box is in the field's voxels; a half-resolution upload's are half as many.
    const k = up.clouds ? 1 : up.half ? 0.5 : 1;
    return [0, 1, 2].map((a) => ((b[a] + b[a + 3] + 1) / 2) * k * h[a] - (up.dims[a] * h[a]) / 2) as [number, number, number];
  }

  /** Whether the ground is drawn under the sky: the state's choice, else on for cloud water or ice
   * (a known quantity, whatever optics it got) in a z-up grid: an atmospheric field, whose box's
   * bottom is the ground. A density field (the Disney cloud, any file whose quantity is unknown)
   * has none by default: its box's bottom is the cloud's base, and its stray wisps would make a
   * count of clouds call it a sky. */
  get groundShown(): boolean {
    return this.state.ground ?? (!!this.info && this.info.optics.quantity !== null && this.state.up === 'z');
  }

  // --- drawing ----------------------------------------------------------------------------

  private upVector(): Vec3 {
    return this.state.up === 'y' ? [0, 1, 0] : [0, 0, 1];
  }

  private frame(now: number): void {
    this.redrawQueued = false;
    if (this.disposed) return;
    if (this.controls?.update()) this.requestRedraw();
    this.draw({}, now);
    // Far clouds' impostors still to capture (a few per frame): draw again until all are.
    if (this.deferredCaptures > 0) this.requestRedraw();
    this.maybeReady();
  }

  /** Draws the view; frameTime: the requestAnimationFrame timestamp of a page frame (timed by
   * the frame timer, never synced), or undefined for drawNow (synced, returns its time). */
  private draw(override: Partial<SliceChoice>, frameTime?: number): number {
    if (this.lost || !this.renderer) return 0;
    const dpr = Math.min(2, globalThis.devicePixelRatio || 1);
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr) || this.canvas.width);
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr) || this.canvas.height);
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
    const cam = this.camera;
    const dims = this.lastUpload?.dims ?? [1, 1, 1];
    const s = this.state.slices;
    const choice = { ...chooseSlices(typeof s === 'number' ? 'manual' : s, typeof s === 'number' ? s : 0,
      dims, distance(cam), cam.fovDeg, w, this.state.lod, this.lastUpload ? voxelSizes(dims, this.lastUpload.spacing) : undefined), ...override };
    const t0 = performance.now();
    // Draw as the texture was shaded (its model), so a model switch never mixes meanings.
    const physical = this.lastUpload !== null && this.lastUpload.model !== 'thesis';
    const st = this.state;
    const still = this.pathtraceFrame(w, h);
    this.stats.pathtrace = still ? { spp: still.spp, maxSpp: PATHTRACE_MAX_SPP, width: still.width, height: still.height } : null;
    if (frameTime !== undefined) this.timer.begin();
    const medium: Medium | undefined = physical ? { light: this.lastUpload!.light, sigmaT: this.lastUpload!.sigmaT, ...scattering(st, this.info?.optics),
      ms: this.lastUpload!.gpu && st.ms === 'volume' ? true : st.ms, ambient: st.ambient } : undefined;
    const sky = physical && st.sky ? skyFor({ ...st, ground: this.groundShown }) : undefined;
    if (still) this.renderer.drawImage(still.rgba!, still.width, still.height, w, h);
    else if (this.scene.active && medium) this.scene.draw(cam, { slices: choice.slices, jitter: st.jitter, lightColor: st.color, lightIntensity: st.intensity,
      background: this.backgroundRadiance, medium, exposure: this.followingExposure(), sky, impostors: st.impostors, flashes: st.flashes, haze: st.haze, lod: st.lod }, w, h);
    else this.renderer.draw(cam, { slices: choice.slices, lod: choice.lod, jitter: st.jitter,
      lightColor: st.color, lightIntensity: st.intensity,
      background: physical ? this.backgroundRadiance : this.background,
      medium, exposure: physical ? this.followingExposure() : st.exposure, sky, flashes: st.flashes, haze: st.haze }, w, h);
    // drawNow: one pixel read back waits for the GPU, so its time is the frame's, not the call's.
    // A page frame never waits (a readback per frame stalls a GPU's pipeline): the frame timer
    // reads a GPU timer query frames later, or takes the time since the last frame.
    if (frameTime === undefined) this.gl.readPixels(0, 0, 1, 1, this.gl.RGBA, this.gl.UNSIGNED_BYTE, new Uint8Array(4));
    else this.timer.end(frameTime);
    const ms = performance.now() - t0;
    this.deferredCaptures = !still && this.scene.active && medium ? this.scene.deferredCaptures : 0;
    this.stats.scene = this.scene.stats;
    recordFrame(this.stats, this.timer, frameTime ?? performance.now(), choice, this.scene.active ? this.scene.textureBytes : this.renderer.textureBytes, this.lastUpload?.dims ?? null);
    this.emit('frame', { ms: this.stats.frameMs, source: this.stats.frameSource, slices: choice.slices, lod: choice.lod });
    return ms;
  }

  // --- the progressive path-traced still ------------------------------------------------------

  /** The path tracer's request for the view as it is now (null: not a physical model, or nothing
   * loaded): the field, light and medium shaded, the camera, at half the canvas's width x height. */
  private pathtraceRequest(w: number, h: number): PathtraceRequest | null {
    const st = this.state, info = this.info;
    if (!st.pathtrace || st.model === 'thesis' || !info) return null;
    const time = Math.min(st.time, info.times - 1);
    const view: RenderView = { eye: st.camera, target: st.target, up: this.upVector(), fovDeg: st.fov,
      lightColor: st.color, lightIntensity: st.intensity, background: this.backgroundRadiance };
    const { albedo, g } = scattering(st, info.optics);
    const width = Math.max(1, Math.ceil(w / 2)), height = Math.max(1, Math.ceil(h / 2));
    const body = { shade: shadeParams(st, info, time, false, 0), view, albedo, g, ambient: st.ambient, width, height,
      seed: PATHTRACE_DEFAULTS.seed, maxSpp: PATHTRACE_MAX_SPP };
    // The generation: the same file loaded again is new data.
    return { type: 'pathtrace', key: JSON.stringify([this.generation, body]), ...body, batchMs: this.pathtraceBatchMs };
  }

  /** The still to show (src/view/pathtrace-still.ts), or null for the real-time image. */
  private pathtraceFrame(w: number, h: number): TracedImage | null {
    const req = this.pathtraceRequest(w, h);
    return req ? this.still.frame(req, () => this.followingExposure()) : null;
  }

  /** The path-traced still on screen, or null: its samples per pixel, size, and the exact view,
   * medium, seed and voxel spacing it traces (Core.renderPathtrace reproduces it bit for bit). */
  get pathtraceStatus(): { spp: number; rows: number; width: number; height: number; seed: number; view: RenderView;
    medium: Medium; spacing: [number, number, number]; exposure: number } | null {
    const w = this.canvas.width, h = this.canvas.height;
    const req = this.pathtraceRequest(w, h);
    const img = req ? this.still.imageFor(req.key) : null;
    if (!req || !img) return null;
    return { spp: img.spp, rows: img.rows, width: img.width, height: img.height, seed: req.seed, view: req.view,
      medium: { light: img.light, sigmaT: img.sigmaT, albedo: req.albedo, g: req.g, ambient: req.ambient },
      spacing: img.spacing, exposure: this.followingExposure() };
  }

  private setReady(on: boolean): void {
    if (this.isReady === on) return;
    this.isReady = on;
    this.emit(on ? 'ready' : 'busy', null);
  }

  /** Ready: loaded, the latest request shaded at full resolution, and drawn since. */
  private maybeReady(): void {
    // A path tracer batch in flight does not count: the still refines while the view is ready.
    const pending = this.worker.pendingCount - (this.still.inFlight ? 1 : 0);
    const ok = this.info !== null && this.shadedGeneration === this.generation && !this.scheduler.busy
      && this.lastUpload !== null && !this.lastUpload.half && pending === 0
      // Becoming ready waits for the far clouds' impostors (the image is then final); once ready,
      // a camera move that makes some stale does not clear it (nothing is re-shaded).
      && (this.isReady || this.deferredCaptures === 0);
    this.setReady(ok);
  }

  private emit(type: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }

  private listen(target: EventTarget, type: 'webglcontextlost' | 'webglcontextrestored', fn: (e: Event) => void): void {
    target.addEventListener(type, fn);
    this.cleanups.push(() => target.removeEventListener(type, fn));
  }
}
