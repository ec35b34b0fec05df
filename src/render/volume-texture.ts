// The shaded volume on the GPU: one RG8 3D texture (R = density, G = light fraction), with a
// mip chain so that far views can sample the half-resolution level (thesis section 7.2).
// Light colour and intensity are uniforms: changing them needs no re-shade and no upload.
// The physical path stores (density, transmittance T) as RG16F half floats instead (see
// half.ts for why 8 bits are too coarse for T): texels given as a Uint16Array of binary16
// bits are uploaded as RG16F with type HALF_FLOAT, bit for bit.
import { halfBits } from './half.js';

export interface VolumeTexture {
  texture: WebGLTexture;
  dims: [number, number, number];
  /** Bytes on the GPU, all levels. */
  bytes: number;
  levels: number;
  /** RG16F (half floats) rather than RG8. */
  half?: boolean;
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

/** Uploads RG8 (Uint8Array) or RG16F bits (Uint16Array), two values per voxel. */
export function uploadVolume(gl: WebGL2RenderingContext, previous: VolumeTexture | null,
  dims: [number, number, number], texels: Uint8Array | Uint16Array): VolumeTexture {
  const [nx, ny, nz] = dims;
  const half = texels instanceof Uint16Array;
  // generateMipmap needs a colour-renderable format: RG16F is one only with EXT_color_buffer_float.
  const mips = !half || gl.getExtension('EXT_color_buffer_float') !== null;
  const levels = mips ? Math.max(1, Math.min(2, Math.floor(Math.log2(Math.max(nx, ny, nz))) + 1)) : 1;
  let tex = previous;
  // Storage is immutable: reuse the texture only when the size and format match.
  if (!tex || tex.dims[0] !== nx || tex.dims[1] !== ny || tex.dims[2] !== nz || (tex.half ?? false) !== half || tex.levels !== levels) {
    if (tex) gl.deleteTexture(tex.texture);
    const texture = gl.createTexture();
    if (!texture) throw new Error('createTexture failed (context lost?)');
    gl.bindTexture(gl.TEXTURE_3D, texture);
    gl.texStorage3D(gl.TEXTURE_3D, levels, half ? gl.RG16F : gl.RG8, nx, ny, nz);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, levels > 1 ? gl.LINEAR_MIPMAP_NEAREST : gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    for (const p of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T, gl.TEXTURE_WRAP_R]) {
      gl.texParameteri(gl.TEXTURE_3D, p, gl.CLAMP_TO_EDGE);
    }
    let bytes = 0;
    for (let l = 0; l < levels; l++) {
      bytes += Math.max(1, nx >> l) * Math.max(1, ny >> l) * Math.max(1, nz >> l) * (half ? 4 : 2);
    }
    tex = { texture, dims: [nx, ny, nz], bytes, levels, half };
  }
  gl.bindTexture(gl.TEXTURE_3D, tex.texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texSubImage3D(gl.TEXTURE_3D, 0, 0, 0, 0, nx, ny, nz, gl.RG, half ? gl.HALF_FLOAT : gl.UNSIGNED_BYTE, texels);
  if (tex.levels > 1) gl.generateMipmap(gl.TEXTURE_3D);
  return tex;
}
