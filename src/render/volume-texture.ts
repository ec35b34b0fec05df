// The shaded volume on the GPU: one RG8 3D texture (R = density, G = light fraction), with a
// mip chain so that far views can sample the half-resolution level (thesis section 7.2).
// Light colour and intensity are uniforms: changing them needs no re-shade and no upload.
// The physical path stores (density, transmittance T) as RG16F half floats instead (see
// half.ts for why 8 bits are too coarse for T): texels given as a Uint16Array of binary16
// bits are uploaded as RG16F with type HALF_FLOAT, bit for bit.
// With ms 'volume' a second texture, RGBA16F, holds the multiple-scattering volume (M0 and the
// vector M1; Core.shadeMultiscatter): the texels are then planar, the RG16F (density, T) part
// followed by the RGBA16F part (packRG16FWithVolume), so one buffer travels and is cached.
import { halfBits } from './half.js';

export interface VolumeTexture {
  texture: WebGLTexture;
  dims: [number, number, number];
  /** Bytes on the GPU, all levels. */
  bytes: number;
  levels: number;
  /** RG16F (half floats) rather than RG8. */
  half?: boolean;
  /** Values per voxel: 2 (RG8, RG16F) or 6 (RG16F and the RGBA16F multiple-scattering volume). */
  channels?: number;
  /** With 6 channels: the multiple-scattering volume's texture (M0, M1x, M1y, M1z). */
  ms?: WebGLTexture;
}

/** Packs density and light (both in [0, 1]) into interleaved RG8, rounding as the CPU reference does. */
export function packRG8(density: Float32Array, light: Float32Array): Uint8Array {
  const out = new Uint8Array(density.length * 2);
  for (let i = 0; i < density.length; i++) {
    const d = density[i], l = light[i];
    out[2 * i] = Math.round((d > 0 ? (d < 1 ? d : 1) : 0) * 255);
    out[2 * i + 1] = Math.round((l > 0 ? (l < 1 ? l : 1) : 0) * 255);
  }
  return out;
}

/** Packs density and transmittance (read as clamp(v, 0, 1), NaN -> 0) into interleaved RG16F
 * bits, rounding to nearest as quantizeHalf does for the CPU reference. */
export function packRG16F(density: Float32Array, transmittance: Float32Array): Uint16Array {
  const out = new Uint16Array(density.length * 2);
  for (let i = 0; i < density.length; i++) {
    const d = density[i], t = transmittance[i];
    out[2 * i] = halfBits(d > 0 ? (d < 1 ? d : 1) : 0);
    out[2 * i + 1] = halfBits(t > 0 ? (t < 1 ? t : 1) : 0);
  }
  return out;
}

/** Packs density, transmittance and the multiple-scattering volume (Core.shadeMultiscatter:
 * MS_CHANNELS = 4 floats per voxel) into planar half-float bits: 2 n values as packRG16F, then
 * 4 n values (M0, M1x, M1y, M1z) unclamped (M1 is signed; non-finite -> 0), rounded as
 * quantizeHalfSigned. */
export function packRG16FWithVolume(density: Float32Array, transmittance: Float32Array, multiscatter: Float32Array): Uint16Array {
  const n = density.length;
  if (multiscatter.length !== 4 * n) throw new Error(`packRG16FWithVolume: ${multiscatter.length} volume values for ${n} voxels (4 per voxel)`);
  const out = new Uint16Array(n * 6);
  out.set(packRG16F(density, transmittance));
  for (let i = 0; i < 4 * n; i++) {
    const m = multiscatter[i];
    out[2 * n + i] = halfBits(Number.isFinite(m) ? m : 0);
  }
  return out;
}

/** Packs up to four transmittances (flashes, src/scene/flashes.ts) into RGBA16F bits, four per
 * voxel; channels without a flash hold 1. */
export function packFlashT(ts: readonly Float32Array[], n: number): Uint16Array {
  if (ts.length > 4) throw new Error(`packFlashT: ${ts.length} transmittances, at most 4`);
  const out = new Uint16Array(4 * n).fill(halfBits(1));
  ts.forEach((t, c) => {
    if (t.length !== n) throw new Error(`packFlashT: ${t.length} values for ${n} voxels`);
    for (let i = 0; i < n; i++) { const v = t[i]; out[4 * i + c] = halfBits(v > 0 ? (v < 1 ? v : 1) : 0); }
  });
  return out;
}

/** An RGBA16F 3D texture of half-float bits (four per voxel; the flashes' T), one level. */
export function uploadRGBA16F(gl: WebGL2RenderingContext, previous: { texture: WebGLTexture; dims: [number, number, number] } | null,
  dims: [number, number, number], bits: Uint16Array): { texture: WebGLTexture; dims: [number, number, number] } {
  const [nx, ny, nz] = dims;
  if (bits.length !== 4 * nx * ny * nz) throw new Error(`uploadRGBA16F: ${bits.length} values for ${nx}x${ny}x${nz} voxels (4 per voxel)`);
  let tex = previous;
  if (!tex || tex.dims.some((d, a) => d !== dims[a])) {
    if (tex) gl.deleteTexture(tex.texture);
    const texture = gl.createTexture();
    if (!texture) throw new Error('createTexture failed (context lost?)');
    gl.bindTexture(gl.TEXTURE_3D, texture);
    gl.texStorage3D(gl.TEXTURE_3D, 1, gl.RGBA16F, nx, ny, nz);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    for (const p of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) gl.texParameteri(gl.TEXTURE_3D, p, gl.CLAMP_TO_EDGE);
    tex = { texture, dims: [nx, ny, nz] };
  }
  gl.bindTexture(gl.TEXTURE_3D, tex.texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, nx, ny, nz, gl.RGBA, gl.HALF_FLOAT, bits);
  return tex;
}

/** Uploads RG8 (Uint8Array) or RG16F bits (Uint16Array), two values per voxel, or six half
 * floats per voxel (packRG16FWithVolume: RG16F, then the RGBA16F multiple-scattering volume). */
export function uploadVolume(gl: WebGL2RenderingContext, previous: VolumeTexture | null,
  dims: [number, number, number], texels: Uint8Array | Uint16Array): VolumeTexture {
  const [nx, ny, nz] = dims;
  const half = texels instanceof Uint16Array;
  const n = nx * ny * nz;
  const channels = half && texels.length === 6 * n ? 6 : 2;
  const internal = half ? gl.RG16F : gl.RG8;
  // generateMipmap needs a colour-renderable format: RG16F is one only with EXT_color_buffer_float.
  const mips = !half || gl.getExtension('EXT_color_buffer_float') !== null;
  const levels = mips ? Math.max(1, Math.min(2, Math.floor(Math.log2(Math.max(nx, ny, nz))) + 1)) : 1;
  let tex = previous;
  // Storage is immutable: reuse the texture only when the size and format match.
  if (!tex || tex.dims[0] !== nx || tex.dims[1] !== ny || tex.dims[2] !== nz || (tex.half ?? false) !== half ||
    (tex.channels ?? 2) !== channels || tex.levels !== levels) {
    if (tex) {
      gl.deleteTexture(tex.texture);
      if (tex.ms) gl.deleteTexture(tex.ms);
    }
    const make = (format: number): WebGLTexture => {
      const texture = gl.createTexture();
      if (!texture) throw new Error('createTexture failed (context lost?)');
      gl.bindTexture(gl.TEXTURE_3D, texture);
      gl.texStorage3D(gl.TEXTURE_3D, levels, format, nx, ny, nz);
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, levels > 1 ? gl.LINEAR_MIPMAP_NEAREST : gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      for (const p of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) {
        gl.texParameteri(gl.TEXTURE_3D, p, gl.CLAMP_TO_EDGE);
      }
      return texture;
    };
    let bytes = 0;
    for (let l = 0; l < levels; l++) {
      bytes += Math.max(1, nx >> l) * Math.max(1, ny >> l) * Math.max(1, nz >> l) * (half ? 2 : 1) * channels;
    }
    tex = { texture: make(internal), dims: [nx, ny, nz], bytes, levels, half, channels, ...(channels === 6 ? { ms: make(gl.RGBA16F) } : {}) };
  }
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  const upload = (texture: WebGLTexture, format: number, data: Uint8Array | Uint16Array) => {
    gl.bindTexture(gl.TEXTURE_3D, texture);
    gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, nx, ny, nz, format, half ? gl.HALF_FLOAT : gl.UNSIGNED_BYTE, data);
    if (tex!.levels > 1) gl.generateMipmap(gl.TEXTURE_3D);
  };
  upload(tex.texture, gl.RG, channels === 6 ? texels.subarray(0, 2 * n) : texels);
  if (tex.ms) upload(tex.ms, gl.RGBA, texels.subarray(2 * n));
  return tex;
}
