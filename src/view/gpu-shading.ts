// Shading on the GPU while a field changes every few frames (a running simulation; thesis
// section 7.3): the view asks the worker for densities instead of T, and this sweeps the sun's
// transmittance with WebGL2 passes (src/render/gpu-sweep.ts) into the textures the renderer
// draws from. Only the physical model under a sun at full resolution; everything else, and a
// context without float render targets, stays on the wasm path (the fallback).
import { GpuSweep } from '../render/gpu-sweep.js';
import type { VolumeRenderer } from '../render/renderer.js';
import type { Light } from '../core/scene.js';

export class GpuShading {
  /** Asked for (CloudView.setLiveShading); used only where it applies. */
  enabled = false;
  /** false once the context could not make a sweep: the wasm path from then on. */
  private usable = true;
  private sweep: GpuSweep | null = null;

  constructor(private readonly gl: WebGL2RenderingContext) {}

  /** Whether a shade request should ask the worker for densities. */
  wanted(model: string): boolean {
    return this.enabled && this.usable && model === 'physical';
  }

  /** Sweeps and hands the textures to the renderer; the submit time in ms, or null when the
   * context cannot (then the caller shades again on the wasm path). */
  show(renderer: VolumeRenderer, dims: [number, number, number], density: Float32Array, light: Light, sigmaT: number,
    spacing: [number, number, number]): number | null {
    const t0 = performance.now();
    if (!this.sweep || this.sweep.dims.join() !== dims.join()) {
      this.sweep?.dispose();
      this.sweep = GpuSweep.create(this.gl, dims);
      if (!this.sweep) { this.usable = false; return null; }
    }
    this.sweep.setDensity(density);
    if (!this.sweep.sweep(light, sigmaT, spacing)) return null;
    renderer.setGpuVolume({ dims, density: this.sweep.density, transmittance: this.sweep.transmittance }, density, spacing);
    return performance.now() - t0;
  }

  /** The context was lost: its textures went with it. */
  lost(): void { this.sweep = null; }

  dispose(): void {
    this.sweep?.dispose();
    this.sweep = null;
  }
}
