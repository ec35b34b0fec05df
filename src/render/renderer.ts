// The WebGL2 ray-slicer: one full-screen pass that marches each pixel's ray through the
// shaded 3D texture, front to back, skipping the empty space around the cloud. Two paths:
// the thesis model's emission (texture: density, light fraction) and, when DrawParams.medium
// is given, physically based radiance (texture: density, the light's transmittance T),
// tone-mapped as src/render/tonemap.ts does. The physical path also draws from the GPU sweep's
// textures (setGpuVolume: density and T in two R32F textures, src/render/gpu-sweep.ts).
import { createProgram, setRayUniforms, type Program } from './gl-util.js';
import { FRAGMENT_SHADER, IMAGE_FRAGMENT_SHADER, PHYSICAL_FRAGMENT_SHADER, VERTEX_SHADER } from './shaders.js';
import { hazeLayer, setFlashUniforms, setMediumUniforms, setSkyUniforms, upAxisIndex, type SkyParams } from './physical-uniforms.js';
import { uploadRGBA16F } from './volume-texture.js';
import type { Flash } from '../scene/flashes.js';
import { uploadVolume, type VolumeTexture } from './volume-texture.js';
import { cameraRays, type Camera, type Vec3 } from './camera.js';
import { fullMedium, type Medium } from '../core/scene.js';
import { EXPOSURE_DEFAULT, toneMap } from './tonemap.js';
import { voxelSizes, worldBox } from '../core/voxel-size.js';
import { voxelBounds } from '../formats/grid.js';
import type { Spacing } from '../core/scene.js';

export interface DrawParams {
  slices: number;
  /** Texture level: 0 full resolution, 1 half. */
  lod: 0 | 1;
  /** Sample offset j in [0, 1); negative for per-pixel jitter (hides slicing artefacts). */
  jitter: number;
  lightColor: Vec3;
  lightIntensity: number;
  /** Thesis path: the background colour. Physical path: background radiance (linear). */
  background: Vec3;
  /** Physically based radiance (cv_render_physical's math) instead of the thesis emission;
   * the texture's second channel must then hold the light's transmittance T. */
  medium?: Medium;
  /** Physical path: the tone map's exposure (1 - exp(-exposure L), then sRGB). Default 1. */
  exposure?: number;
  /** Physical path: a sky and a ground instead of the flat background (the page's view; the
   * CPU reference has none, so the reference tests leave it out). */
  sky?: SkyParams;
  /** Physical path: point lights besides medium.light, lit through the T given to setVolume. */
  flashes?: readonly Flash[];
  /** Physical path with the sky: light shafts in a haze from the ground to the cloud's base (the
   * non-empty box's bottom), of this vertical optical depth (0 or absent: none). */
  haze?: number;
}

export type { SkyParams };

/** The GPU sweep's textures (GpuSweep): R32F density and transmittance, (nx, ny, nz). */
export interface GpuVolume {
  dims: [number, number, number];
  density: WebGLTexture;
  transmittance: WebGLTexture;
}

/** World-space box of the voxels with density > 0, grown by one voxel (trilinear reach).
 * texels: RG8 bytes or RG16F bits (either way, 0 in the first channel is density 0), or with
 * stride 1 the densities themselves. */
export function nonEmptyBox(dims: readonly [number, number, number], rg8: Uint8Array | Uint16Array | Float32Array,
  spacing?: Spacing, stride = 2): { min: Vec3; max: Vec3 } | null {
  const b = voxelBounds(rg8, dims, stride, 'nonzero');
  return b && worldBox(b, dims, spacing, 0.5);
}

export class VolumeRenderer {
  private program: Program;
  /** The physical path's program, compiled on first use. */
  private physical: Program | null = null;
  /** drawImage's program and texture, made on first use. */
  private imageProgram: Program | null = null;
  private image: { texture: WebGLTexture; w: number; h: number } | null = null;
  private vao: WebGLVertexArrayObject | null;
  private volume: VolumeTexture | null = null;
  /** Set by setGpuVolume (owned by the caller's GpuSweep); it replaces volume. */
  private gpu: GpuVolume | null = null;
  private box: { min: Vec3; max: Vec3 } | null = null;
  /** The flashes' T (RGBA16F), from setVolume's flashT. */
  private flashT: { texture: WebGLTexture; dims: [number, number, number] } | null = null;
  private haveFlashT = false;
  private spacing: Spacing | undefined;

  constructor(private gl: WebGL2RenderingContext) {
    this.program = createProgram(gl, VERTEX_SHADER, FRAGMENT_SHADER);
    this.vao = gl.createVertexArray();
  }

  get dims(): [number, number, number] | null {
    return this.gpu?.dims ?? this.volume?.dims ?? null;
  }

  get textureBytes(): number {
    return this.gpu ? 8 * this.gpu.dims[0] * this.gpu.dims[1] * this.gpu.dims[2] : this.volume ? this.volume.bytes : 0;
  }

  /** Uploads interleaved RG8 (density, light; packRG8) or, as a Uint16Array, RG16F bits
   * (density, transmittance; packRG16F), or those followed by the multiple-scattering volume
   * (packRG16FWithVolume, for medium.ms 'volume'); the box to skip to is found here once. */
  setVolume(dims: [number, number, number], texels: Uint8Array | Uint16Array, spacing?: Spacing, flashT?: Uint16Array): void {
    this.gpu = null;
    this.haveFlashT = !!flashT;
    if (flashT) this.flashT = uploadRGBA16F(this.gl, this.flashT, dims, flashT);
    this.volume = uploadVolume(this.gl, this.volume, dims, texels);
    this.spacing = spacing;
    this.box = nonEmptyBox(dims, texels.subarray(0, 2 * dims[0] * dims[1] * dims[2]), spacing);
  }

  /** The physical path from the GPU sweep's textures (one level, no multiple-scattering
   * volume); density: the values uploaded to it, for the box to skip to. The textures stay the
   * caller's; setVolume switches back to uploaded texels. */
  setGpuVolume(gpu: GpuVolume, density: Float32Array, spacing?: Spacing): void {
    if (this.volume) {
      this.gl.deleteTexture(this.volume.texture);
      if (this.volume.ms) this.gl.deleteTexture(this.volume.ms);
      this.volume = null;
    }
    this.gpu = gpu;
    this.spacing = spacing;
    this.box = nonEmptyBox(gpu.dims, density, spacing, 1);
  }

  draw(camera: Camera, params: DrawParams, width: number, height: number): void {
    const gl = this.gl;
    gl.viewport(0, 0, width, height);
    const bg = params.background;
    const volume = this.gpu ? { texture: this.gpu.density, dims: this.gpu.dims, levels: 1 } : this.volume;
    if (this.gpu && !params.medium) throw new Error('VolumeRenderer: the GPU sweep\'s textures need the physical path (DrawParams.medium)');
    if (!volume || !this.box) {
      // Nothing to march: the background (tone-mapped on the physical path, as the shader does).
      const c = params.medium ? bg.map((v) => toneMap(v, params.exposure ?? EXPOSURE_DEFAULT)) : bg;
      gl.clearColor(c[0], c[1], c[2], 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
      return;
    }
    const [nx, ny, nz] = volume.dims;
    const hs = voxelSizes(volume.dims, this.spacing);
    const half: Vec3 = [nx * hs[0] / 2, ny * hs[1] / 2, nz * hs[2] / 2];
    const diagonal = 2 * Math.hypot(half[0], half[1], half[2]);
    const p = params.medium ? (this.physical ??= createProgram(gl, VERTEX_SHADER, PHYSICAL_FRAGMENT_SHADER)) : this.program;
    gl.useProgram(p.program);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_3D, volume.texture);
    gl.uniform1i(p.uniform('uVolume'), 0);
    setRayUniforms(gl, p, cameraRays(camera), width, height);
    gl.uniform3fv(p.uniform('uBoxHalf'), half);
    gl.uniform3fv(p.uniform('uSkipMin'), this.box.min);
    gl.uniform3fv(p.uniform('uSkipMax'), this.box.max);
    gl.uniform1f(p.uniform('uStep'), diagonal / Math.max(1, params.slices));
    gl.uniform3f(p.uniform('uInvVoxel'), 1 / hs[0], 1 / hs[1], 1 / hs[2]);
    gl.uniform1f(p.uniform('uJitter'), params.jitter);
    gl.uniform1f(p.uniform('uLod'), Math.min(params.lod, volume.levels - 1));
    gl.uniform3fv(p.uniform('uLightColor'), params.lightColor.map((c) => c * params.lightIntensity));
    gl.uniform3fv(p.uniform('uBackground'), bg);
    if (params.medium) {
      // ms 'volume': the second texture holds M0 and the vector M1 (packRG16FWithVolume).
      const ms = fullMedium(params.medium).ms === 'volume' ? this.volume?.ms : undefined;
      if (ms) {
        gl.activeTexture(gl.TEXTURE1);
        gl.bindTexture(gl.TEXTURE_3D, ms);
        gl.uniform1i(p.uniform('uMs'), 1);
      }
      setMediumUniforms(gl, p, params.medium, params.exposure ?? EXPOSURE_DEFAULT, !!ms);
      const flashes = this.haveFlashT && !this.gpu ? params.flashes : undefined;
      setFlashUniforms(gl, p, flashes, !!flashes);
      gl.activeTexture(gl.TEXTURE3);
      gl.bindTexture(gl.TEXTURE_3D, flashes ? this.flashT!.texture : null);
      gl.uniform1i(p.uniform('uFlashT'), 3);
      gl.uniform1i(p.uniform('uSplitT'), this.gpu ? 1 : 0);
      gl.activeTexture(gl.TEXTURE2);
      gl.bindTexture(gl.TEXTURE_3D, this.gpu ? this.gpu.transmittance : null);
      gl.uniform1i(p.uniform('uLightT'), 2);
      gl.activeTexture(gl.TEXTURE0);
      // The ground is the bottom of the grid's box along the up axis.
      const axis = params.sky ? upAxisIndex(params.sky.up) : 2;
      // The haze fills the air under the cloud: from the ground to the non-empty box's bottom.
      setSkyUniforms(gl, p, params.sky, -half[axis], hazeLayer(params.haze ?? 0, half, axis, this.box.min[axis]));
    }
    gl.disable(gl.BLEND);
    gl.disable(gl.DEPTH_TEST);
    gl.bindVertexArray(this.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
  }

  /** Draws an RGBA8 image (w x h, rows from the top) over the whole width x height canvas,
   * each canvas pixel showing its nearest texel (the progressive path-traced still). */
  drawImage(rgba8: Uint8Array, w: number, h: number, width: number, height: number): void {
    const gl = this.gl;
    if (rgba8.length !== 4 * w * h) throw new Error(`drawImage: ${rgba8.length} bytes for a ${w}x${h} RGBA8 image`);
    const p = (this.imageProgram ??= createProgram(gl, VERTEX_SHADER, IMAGE_FRAGMENT_SHADER));
    gl.activeTexture(gl.TEXTURE0);
    if (!this.image || this.image.w !== w || this.image.h !== h) {
      if (this.image) gl.deleteTexture(this.image.texture);
      const texture = gl.createTexture();
      if (!texture) return;
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, w, h);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      this.image = { texture, w, h };
    }
    gl.bindTexture(gl.TEXTURE_2D, this.image.texture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, rgba8);
    gl.viewport(0, 0, width, height);
    gl.useProgram(p.program);
    gl.uniform1i(p.uniform('uImage'), 0);
    gl.uniform2f(p.uniform('uViewport'), width, height);
    gl.disable(gl.BLEND);
    gl.disable(gl.DEPTH_TEST);
    gl.bindVertexArray(this.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
    gl.bindTexture(gl.TEXTURE_2D, null);
  }

  dispose(): void {
    const gl = this.gl;
    if (this.volume) gl.deleteTexture(this.volume.texture);
    if (this.volume?.ms) gl.deleteTexture(this.volume.ms);
    if (this.flashT) gl.deleteTexture(this.flashT.texture);
    this.flashT = null;
    gl.deleteProgram(this.program.program);
    if (this.physical) gl.deleteProgram(this.physical.program);
    this.physical = null;
    if (this.imageProgram) gl.deleteProgram(this.imageProgram.program);
    this.imageProgram = null;
    if (this.image) gl.deleteTexture(this.image.texture);
    this.image = null;
    gl.deleteVertexArray(this.vao);
    this.volume = null;
    this.gpu = null;
  }
}
