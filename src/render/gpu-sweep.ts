// The physical model's sun sweep (wasm/physical.c, shade_sun) as WebGL2 passes: the light
// volume is written slab by slab (Kniss et al. 2003's propagation; thesis section 7.3), one
// draw per slab, each slab reading only the previous one. Same scheme as the wasm: slabs
// perpendicular to the dominant axis a of the direction toward the sun (in voxel index space),
// visited from the sun outward; per voxel K
//   T_K = H_K * bilinear(G_V over the 4 stencil voxels V of the previous slab),
//   G_K = H_K T_K,   H = exp(-sigma_t len rho / 2),
// G = 1 for stencil voxels outside the grid (and for the whole first slab). The only
// differences are float32 arithmetic and GLSL's exp where the wasm uses doubles (see
// tests/browser/gpu-sweep.test.mjs for the bound).
//
// Feedback loops: WebGL2 forbids sampling a texture level that is being rendered into, so G
// lives in two ping-pong R32F 2D textures (slab size), read from one and written to the other
// (a second colour attachment beside T's layer). T's 3D texture is only ever a render target
// here. A slab is a layer of a 3D texture only when a = z; for a sun along x or y the slabs go
// into a scratch 3D texture laid out (n_b, n_c, n_a), and one more draw per z layer copies
// them into T in the grid's (x, y, z) layout, so that the renderer samples T as it samples the
// density.
//
// Formats: the density is uploaded as R32F (clamped to [0, 1] as cv_clamp_density, NaN -> 0),
// not R16F, so that the sweep reads the very float32 densities the wasm reads (R16F would
// change rho by up to 2^-11 relatively, far above float rounding in T); T is R32F for the same
// reason. Rendering into R32F needs EXT_color_buffer_float and sampling it with LINEAR (the
// renderer does) needs OES_texture_float_linear: without either, or for a grid beyond the
// device's 3D texture size, GpuSweep.create returns null and the caller shades with the wasm
// (Core.shadePhysical) and uploads RG16F as before. Point lights are not swept here
// (sweep() returns false): their six pyramids with per-voxel segment lengths stay on the wasm.
import { createProgram, type Program } from './gl-util.js';
import { VERTEX_SHADER } from './shaders.js';
import { voxelSizes } from '../core/voxel-size.js';
import type { Light, Spacing } from '../core/scene.js';

type Dims = [number, number, number];

const SWEEP_SHADER = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler3D;
uniform sampler3D uDensity;  // R32F, clamped to [0, 1]
uniform sampler2D uG;        // G of the previous slab, (n_b, n_c)
uniform bool uFirst;         // the previous slab is outside the grid: G = 1
uniform ivec3 uAxis;         // a, b, c
uniform int uSlab;           // index along a
uniform ivec2 uSize;         // n_b, n_c
uniform ivec2 uOff;          // stencil base offset (ob, oc) from K, laterally
uniform vec2 uFrac;          // lerp fractions (fb, fc)
uniform float uK;            // -sigma_t len / 2
layout(location = 0) out float outT;
layout(location = 1) out float outG;

float gAt(ivec2 v) {
  if (uFirst || any(lessThan(v, ivec2(0))) || any(greaterThanEqual(v, uSize))) return 1.0;
  return texelFetch(uG, v, 0).r;
}

void main() {
  ivec2 q = ivec2(gl_FragCoord.xy);
  ivec2 v = q + uOff;
  float g0 = gAt(v), g1 = gAt(v + ivec2(1, 0)), g2 = gAt(v + ivec2(0, 1)), g3 = gAt(v + ivec2(1, 1));
  // lerp as physical.c's lerpf: a + (b - a) f
  float lo = g0 + (g1 - g0) * uFrac.x, hi = g2 + (g3 - g2) * uFrac.x;
  float g = lo + (hi - lo) * uFrac.y;
  ivec3 p;
  p[uAxis.x] = uSlab;
  p[uAxis.y] = q.x;
  p[uAxis.z] = q.y;
  float r = texelFetch(uDensity, p, 0).r;
  float t = g, gk = g;
  if (r > 0.0) {
    float H = exp(uK * r);
    t = g * H;
    gk = t * H;
    // as CV_T_MIN: far below anything visible
    if (!(t >= 1e-30)) t = 0.0;
    if (!(gk >= 1e-30)) gk = 0.0;
  }
  outT = t;
  outG = gk;
}`;

/** Copies the slabs (n_b, n_c, n_a) into layer z of T in (x, y, z) layout. */
const TRANSPOSE_SHADER = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler3D;
uniform sampler3D uSlabs;
uniform ivec3 uAxis;         // a, b, c
uniform int uZ;
layout(location = 0) out float outT;
void main() {
  ivec3 p = ivec3(ivec2(gl_FragCoord.xy), uZ);
  outT = texelFetch(uSlabs, ivec3(p[uAxis.y], p[uAxis.z], p[uAxis.x]), 0).r;
}`;

/** The sweep's constants for a sun, computed in doubles exactly as shade_sun does. */
export interface SunSweep {
  /** Sweep axis a and the lateral axes b, c. */
  axis: [number, number, number];
  /** Index step toward the sun along a (+1 or -1): slabs are visited against it. */
  sa: 1 | -1;
  off: [number, number];
  frac: [number, number];
  k: number;
}

export function sunSweep(dims: Dims, towardSun: readonly [number, number, number], sigmaT: number, spacing?: Spacing): SunSweep {
  const [lx, ly, lz] = towardSun;
  const mx = Math.max(Math.abs(lx), Math.abs(ly), Math.abs(lz));
  if (!(mx > 0) || !Number.isFinite(mx)) throw new Error(`GpuSweep: sun direction ${towardSun.join(',')} is not a finite non-zero vector`);
  if (!(sigmaT >= 0 && sigmaT <= 1e6)) throw new Error(`GpuSweep: sigma_t ${sigmaT} outside [0, 1e6]`);
  const w = [lx / mx, ly / mx, lz / mx];
  const len = Math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  const h = voxelSizes(dims, spacing);
  const u = [w[0] / len / h[0], w[1] / len / h[1], w[2] / len / h[2]];
  let a = 0;
  for (let q = 1; q < 3; q++) if (Math.abs(u[q]) > Math.abs(u[a])) a = q;
  const b = a === 0 ? 1 : 0, c = a === 2 ? 1 : 2;
  const rb = u[b] / Math.abs(u[a]), rc = u[c] / Math.abs(u[a]);
  const ob = rb >= 0 ? 0 : -1, oc = rc >= 0 ? 0 : -1;
  return {
    axis: [a, b, c], sa: u[a] > 0 ? 1 : -1, off: [ob, oc], frac: [rb - ob, rc - oc],
    k: -0.5 * sigmaT * Math.sqrt(h[a] * h[a] + h[b] * h[b] * rb * rb + h[c] * h[c] * rc * rc),
  };
}

function texture3D(gl: WebGL2RenderingContext, [nx, ny, nz]: readonly number[], filter: number): WebGLTexture {
  const t = gl.createTexture();
  if (!t) throw new Error('createTexture failed (context lost?)');
  gl.bindTexture(gl.TEXTURE_3D, t);
  gl.texStorage3D(gl.TEXTURE_3D, 1, gl.R32F, nx, ny, nz);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, filter);
  for (const p of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(gl.TEXTURE_3D, p, gl.CLAMP_TO_EDGE);
  return t;
}

function texture2D(gl: WebGL2RenderingContext, w: number, h: number): WebGLTexture {
  const t = gl.createTexture();
  if (!t) throw new Error('createTexture failed (context lost?)');
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.R32F, w, h);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  return t;
}

/**
 * The physical model's transmittance toward a sun, computed on the GPU. `density` and
 * `transmittance` are R32F 3D textures (nx, ny, nz) with LINEAR filtering, owned by this
 * object: VolumeRenderer.setGpuVolume draws the physical path from them.
 */
export class GpuSweep {
  readonly density: WebGLTexture;
  readonly transmittance: WebGLTexture;
  private sweepProgram: Program;
  private transposeProgram: Program | null = null;
  private fbo: WebGLFramebuffer;
  private vao: WebGLVertexArrayObject | null;
  /** Ping-pong G slabs and the scratch slab volume, made for the slab size in use. */
  private g: { size: [number, number]; tex: [WebGLTexture, WebGLTexture] } | null = null;
  private slabs: { dims: Dims; tex: WebGLTexture } | null = null;
  /** The clamped densities as uploaded (reused from one setDensity to the next). */
  private rho: Float32Array;
  private checked = false;

  /** null when the context cannot render R32F (EXT_color_buffer_float), filter it
   * (OES_texture_float_linear) or hold a 3D texture of these dims: shade with the wasm then. */
  static create(gl: WebGL2RenderingContext, dims: Dims): GpuSweep | null {
    if (!gl.getExtension('EXT_color_buffer_float') || !gl.getExtension('OES_texture_float_linear')) return null;
    const max3 = gl.getParameter(gl.MAX_3D_TEXTURE_SIZE) as number, max2 = gl.getParameter(gl.MAX_TEXTURE_SIZE) as number;
    if (!dims.every((n) => Number.isInteger(n) && n >= 1 && n <= Math.min(max3, max2))) return null;
    return new GpuSweep(gl, dims);
  }

  private constructor(private gl: WebGL2RenderingContext, readonly dims: Dims) {
    this.sweepProgram = createProgram(gl, VERTEX_SHADER, SWEEP_SHADER);
    this.density = texture3D(gl, dims, gl.LINEAR);
    this.transmittance = texture3D(gl, dims, gl.LINEAR);
    const fbo = gl.createFramebuffer();
    if (!fbo) throw new Error('createFramebuffer failed (context lost?)');
    this.fbo = fbo;
    this.vao = gl.createVertexArray();
    this.rho = new Float32Array(dims[0] * dims[1] * dims[2]);
  }

  /** Uploads the densities (x fastest), clamped to [0, 1] with NaN -> 0 as the core does. */
  setDensity(density: Float32Array): void {
    const gl = this.gl, [nx, ny, nz] = this.dims;
    if (density.length !== nx * ny * nz) throw new Error(`GpuSweep: ${density.length} densities for ${nx}x${ny}x${nz}`);
    const rho = this.rho;
    for (let i = 0; i < rho.length; i++) {
      const v = density[i];
      rho[i] = v > 0 ? (v < 1 ? v : 1) : 0;
    }
    gl.bindTexture(gl.TEXTURE_3D, this.density);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, nx, ny, nz, gl.RED, gl.FLOAT, rho);
  }

  /**
   * Computes T for `light` (the same light, sigma_t and spacing as Core.shadePhysical takes; a
   * sun's xyz points toward it, world frame). false for a point light: not swept on the GPU.
   * The draws are queued; finish() waits for them.
   */
  sweep(light: Light, sigmaT: number, spacing?: Spacing): boolean {
    if (light.kind !== 'directional') return false;
    const gl = this.gl, s = sunSweep(this.dims, light.xyz, sigmaT, spacing);
    const [a, b, c] = s.axis, n = this.dims, na = n[a], nb = n[b], nc = n[c];
    const direct = a === 2; // slabs are z layers: write T's layers directly
    const G = this.gTextures(nb, nc);
    const target = direct ? this.transmittance : this.slabTexture([nb, nc, na]);
    const p = this.sweepProgram;
    this.begin(p);
    gl.uniform1i(p.uniform('uDensity'), 0);
    gl.uniform1i(p.uniform('uG'), 1);
    gl.uniform3i(p.uniform('uAxis'), a, b, c);
    gl.uniform2i(p.uniform('uSize'), nb, nc);
    gl.uniform2i(p.uniform('uOff'), s.off[0], s.off[1]);
    gl.uniform2f(p.uniform('uFrac'), s.frac[0], s.frac[1]);
    gl.uniform1f(p.uniform('uK'), s.k);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_3D, this.density);
    gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1]);
    gl.viewport(0, 0, nb, nc);
    for (let step = 0; step < na; step++) {
      const ia = s.sa > 0 ? na - 1 - step : step; // from the sun's side
      const prev = G[step & 1], next = G[(step & 1) ^ 1];
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, target, 0, ia);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT1, gl.TEXTURE_2D, next, 0);
      gl.activeTexture(gl.TEXTURE1);
      gl.bindTexture(gl.TEXTURE_2D, prev);
      gl.uniform1i(p.uniform('uFirst'), step === 0 ? 1 : 0);
      gl.uniform1i(p.uniform('uSlab'), ia);
      if (!this.checked) this.checkFramebuffer();
      gl.drawArrays(gl.TRIANGLES, 0, 3);
    }
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT1, gl.TEXTURE_2D, null, 0);
    gl.bindTexture(gl.TEXTURE_2D, null);
    gl.activeTexture(gl.TEXTURE0);
    if (!direct) this.transpose(target, s.axis);
    this.end();
    return true;
  }

  /** Waits until T is written (a one-texel readback), for timing. */
  finish(): void {
    this.readLayer(0, new Float32Array(4), 1, 1);
  }

  /** T read back into floats (x fastest): for the tests, or the wasm's multiple-scattering volume. */
  readTransmittance(): Float32Array {
    const [nx, ny, nz] = this.dims, out = new Float32Array(nx * ny * nz), px = new Float32Array(4 * nx * ny);
    for (let z = 0; z < nz; z++) {
      this.readLayer(z, px, nx, ny);
      for (let i = 0; i < nx * ny; i++) out[z * nx * ny + i] = px[4 * i];
    }
    return out;
  }

  dispose(): void {
    const gl = this.gl;
    gl.deleteTexture(this.density);
    gl.deleteTexture(this.transmittance);
    if (this.g) for (const t of this.g.tex) gl.deleteTexture(t);
    if (this.slabs) gl.deleteTexture(this.slabs.tex);
    gl.deleteFramebuffer(this.fbo);
    gl.deleteVertexArray(this.vao);
    gl.deleteProgram(this.sweepProgram.program);
    if (this.transposeProgram) gl.deleteProgram(this.transposeProgram.program);
    this.g = this.slabs = null;
  }

  private transpose(slabs: WebGLTexture, axis: [number, number, number]): void {
    const gl = this.gl, [nx, ny, nz] = this.dims;
    const p = (this.transposeProgram ??= createProgram(gl, VERTEX_SHADER, TRANSPOSE_SHADER));
    gl.useProgram(p.program);
    gl.uniform1i(p.uniform('uSlabs'), 0);
    gl.uniform3i(p.uniform('uAxis'), axis[0], axis[1], axis[2]);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_3D, slabs);
    gl.drawBuffers([gl.COLOR_ATTACHMENT0]);
    gl.viewport(0, 0, nx, ny);
    for (let z = 0; z < nz; z++) {
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, this.transmittance, 0, z);
      gl.uniform1i(p.uniform('uZ'), z);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
    }
  }

  private readLayer(z: number, px: Float32Array, w: number, h: number): void {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
    gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, this.transmittance, 0, z);
    gl.readBuffer(gl.COLOR_ATTACHMENT0);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.FLOAT, px);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  /** Once: a float target the driver cannot render to would otherwise fail silently. */
  private checkFramebuffer(): void {
    const status = this.gl.checkFramebufferStatus(this.gl.FRAMEBUFFER);
    if (status !== this.gl.FRAMEBUFFER_COMPLETE) throw new Error(`GpuSweep: framebuffer incomplete (0x${status.toString(16)})`);
    this.checked = true;
  }

  private begin(p: Program): void {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
    gl.useProgram(p.program);
    gl.bindVertexArray(this.vao);
    gl.disable(gl.BLEND);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.SCISSOR_TEST);
  }

  private end(): void {
    const gl = this.gl;
    gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, null, 0, 0);
    gl.bindVertexArray(null);
    gl.bindTexture(gl.TEXTURE_3D, null);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  private gTextures(w: number, h: number): [WebGLTexture, WebGLTexture] {
    if (this.g && this.g.size[0] === w && this.g.size[1] === h) return this.g.tex;
    if (this.g) for (const t of this.g.tex) this.gl.deleteTexture(t);
    this.g = { size: [w, h], tex: [texture2D(this.gl, w, h), texture2D(this.gl, w, h)] };
    return this.g.tex;
  }

  private slabTexture(dims: Dims): WebGLTexture {
    const s = this.slabs;
    if (s && s.dims.every((d, i) => d === dims[i])) return s.tex;
    if (s) this.gl.deleteTexture(s.tex);
    this.slabs = { dims, tex: texture3D(this.gl, dims, this.gl.NEAREST) };
    return this.slabs.tex;
  }
}
