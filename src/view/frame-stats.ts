// What the view reports about its frames (the HUD shows it): frame time and its source, the
// last shade, slices and texture level, the grid, the step of a time series, the path-traced
// still; and the one place that fills the per-frame part after a draw.
import type { FrameTimer, FrameTimeSource } from './frame-timer.js';
import type { SliceChoice } from '../render/slices.js';
import type { SceneStats } from '../render/scene-renderer.js';

export interface ViewStats {
  /** Median frame time over the last second, ms, of the kind frameSource names (src/view/frame-timer.ts). */
  frameMs: number;
  /** 'gpu': the GPU time of the draw (EXT_disjoint_timer_query_webgl2); 'frame': the time from one
   * requestAnimationFrame frame to the next (without that extension). */
  frameSource: FrameTimeSource;
  /** 1000 / frameMs with frameSource 'frame'; 0 with 'gpu' (a GPU time is not a frame rate). */
  fps: number;
  shadeMs: number;
  shadeHalf: boolean;
  /** The last shade swept the light on the GPU (shadeMs: the time to queue its passes). */
  shadeGpu: boolean;
  slices: number;
  lod: 0 | 1;
  textureBytes: number;
  dims: [number, number, number] | null;
  /** The step shown of a time series (null without one); cached: it was shaded ahead. */
  step: { time: number; times: number; cached: boolean } | null;
  /** The path-traced still on screen (null: the real-time image): its samples per pixel, the
   * cap it stops at and its size (half the canvas). */
  pathtrace: { spp: number; maxSpp: number; width: number; height: number } | null;
  /** The scene of clouds, when it draws the field (src/render/scene-renderer.ts): instances,
   * impostors drawn and captured in the last frame, atlas size. */
  scene: SceneStats | null;
}

export function emptyStats(): ViewStats {
  return { frameMs: 0, frameSource: 'frame', fps: 0, shadeMs: 0, shadeHalf: false, shadeGpu: false, slices: 0, lod: 0, textureBytes: 0, dims: null, step: null, pathtrace: null, scene: null };
}

/** After a draw: the frame time (median of the last second, per the timer's source), slices,
 * texture level, texture memory and grid. now: the frame's timestamp. */
export function recordFrame(stats: ViewStats, timer: FrameTimer, now: number, choice: SliceChoice, textureBytes: number,
  dims: [number, number, number] | null): void {
  stats.frameMs = timer.median(now);
  stats.frameSource = timer.source;
  stats.fps = timer.source === 'frame' && stats.frameMs > 0 ? 1000 / stats.frameMs : 0;
  stats.slices = choice.slices;
  stats.lod = choice.lod;
  stats.textureBytes = textureBytes;
  stats.dims = dims;
}
