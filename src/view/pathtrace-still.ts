// PathtraceStill: the progressive path-traced still. The view says each frame what the still
// should show (a pathtrace request and its key); this asks the worker for the next batch of
// samples when none is in flight and the still is not done (at most one batch at a time; a key
// the worker failed on is not asked again), keeps the running mean it returns, and tone-maps it
// for the screen when the exposure changes.
import type { Light } from '../core/scene.js';
import { toneMapRgb8 } from '../render/tonemap.js';
import type { ToWorker } from './protocol.js';
import type { WithoutId, WorkerClient } from './worker-client.js';

/** The path-traced still stops here, so an idle page stops using the CPU. */
export const PATHTRACE_MAX_SPP = 1024;

export type PathtraceRequest = WithoutId<Extract<ToWorker, { type: 'pathtrace' }>>;

/** What the path tracer last returned for a key: the running mean, and its tone-mapped bytes. */
export interface TracedImage { key: string; spp: number; rows: number; width: number; height: number; rgb: Float32Array;
  sigmaT: number; light: Light; spacing: [number, number, number]; request: PathtraceRequest;
  rgba: Uint8Array | null; exposure: number }

export interface StillHost {
  disposed(): boolean;
  /** A batch came back (or failed): the next frame shows it and asks for more. */
  redraw(): void;
  fail(message: string): void;
}

export class PathtraceStill {
  /** The request id of the batch in flight (0: none). */
  private requestId = 0;
  private image: TracedImage | null = null;
  private failedKey: string | null = null;

  constructor(private worker: WorkerClient, private host: StillHost) {}

  /** A batch is in flight (it does not make the view busy: the still refines while it is ready). */
  get inFlight(): boolean {
    return this.requestId !== 0 && this.worker.isPending(this.requestId);
  }

  /** The latest image for this key, or null. */
  imageFor(key: string): TracedImage | null {
    return this.image !== null && this.image.key === key ? this.image : null;
  }

  /** Asks for the next batch when none is in flight and the still is not done; returns the
   * still to show (tone-mapped at exposure()), or null for the real-time image. */
  frame(req: PathtraceRequest, exposure: () => number): TracedImage | null {
    const img = this.imageFor(req.key);
    if (!this.requestId && this.failedKey !== req.key && (!img || img.spp < PATHTRACE_MAX_SPP)) this.send(req);
    if (!img || img.spp < 1) return null;
    const e = exposure();
    if (!img.rgba || img.exposure !== e) {
      const rgb8 = toneMapRgb8(img.rgb, e);
      const rgba = new Uint8Array(4 * img.width * img.height);
      for (let i = 0, j = 0; j < rgb8.length; i += 4, j += 3) {
        rgba[i] = rgb8[j]; rgba[i + 1] = rgb8[j + 1]; rgba[i + 2] = rgb8[j + 2]; rgba[i + 3] = 255;
      }
      img.rgba = rgba;
      img.exposure = e;
    }
    return img;
  }

  private send(req: PathtraceRequest): void {
    this.requestId = this.worker.nextId;
    this.worker.request(req).then((reply) => {
      this.requestId = 0;
      if (this.host.disposed() || reply.type !== 'traced') return;
      this.image = { key: reply.key, spp: reply.spp, rows: reply.rows, width: reply.width, height: reply.height, rgb: reply.rgb,
        sigmaT: reply.sigmaT, light: reply.light, spacing: reply.spacing, request: req, rgba: null, exposure: NaN };
      this.host.redraw();
    }, (e: Error) => {
      this.requestId = 0;
      if (this.host.disposed()) return;
      this.failedKey = req.key;
      this.host.fail(`path tracer: ${e.message}`);
      this.host.redraw();
    });
  }
}
