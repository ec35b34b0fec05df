// Instantiates the cloudview core from the bytes of cloudview.wasm. The module has no
// imports; the caller fetches or reads the bytes (src/cli/load-core.ts, the page's worker).

/** The raw exports of cloudview.wasm (see wasm/cloudview.h for each function's contract). */
export interface CoreExports {
  memory: WebAssembly.Memory;
  cv_sbrk(delta: number): number;
  cv_voxel_count(nx: number, ny: number, nz: number): number;
  /** "CV_ERR_X: meaning" for an error code (a pointer to a NUL-terminated static string). */
  cv_error_name(code: number): number;
  cv_sanitize(density: number, n: number, replaced: number, clamped: number): number;
  cv_thesis_work_bytes(nx: number, ny: number, nz: number): number;
  cv_shade_thesis(density: number, nx: number, ny: number, nz: number, spacing: number, lightKind: number,
    lx: number, ly: number, lz: number, order: number, transmittance: number, intensity: number,
    work: number, workBytes: number): number;
  cv_thesis_blur(lightKind: number, lx: number, ly: number, lz: number,
    kx: number, ky: number, kz: number): number;
  cv_thesis_constant(): number;
  cv_bandwidth_floor(density: number, n: number, out: number): number;
  cv_shade_thesis_physical(density: number, nx: number, ny: number, nz: number, spacing: number, lightKind: number,
    lx: number, ly: number, lz: number, sigmaT: number, order: number, transmittance: number,
    intensity: number, work: number, workBytes: number): number;
  cv_render(density: number, light: number, nx: number, ny: number, nz: number, spacing: number, view: number,
    width: number, height: number, rgbOut: number): number;
  // physically based radiance (render.c)
  cv_render_physical(density: number, transmittance: number, multiscatter: number, nx: number, ny: number, nz: number,
    spacing: number, view: number, medium: number, width: number, height: number, rgbOut: number): number;
  cv_render_physical_sky(density: number, transmittance: number, multiscatter: number, nx: number, ny: number, nz: number,
    spacing: number, view: number, medium: number, sky: number, width: number, height: number, rgbOut: number): number;
  cv_phase_hg(cosTheta: number, g: number): number;
  // exact reference transmittance and empty-space bricks (exact.c, bricks.c)
  cv_brick_count(nx: number, ny: number, nz: number): number;
  cv_build_bricks(density: number, nx: number, ny: number, nz: number, bricks: number, bbox6: number): number;
  cv_shade_exact(density: number, nx: number, ny: number, nz: number, spacing: number, lightKind: number,
    lx: number, ly: number, lz: number, sigmaT: number, stepH: number, bricks: number,
    voxels: number, count: number, transmittance: number): number;
  // physical model: O(n) transmittance sweep (physical.c)
  cv_physical_work_bytes(nx: number, ny: number, nz: number): number;
  cv_shade_physical(density: number, nx: number, ny: number, nz: number, spacing: number, lightKind: number,
    lx: number, ly: number, lz: number, sigmaT: number, transmittance: number,
    work: number, workBytes: number): number;
  // multiple scattering volume (multiscatter.c)
  cv_multiscatter_work_bytes(nx: number, ny: number, nz: number, level: number): number;
  cv_shade_multiscatter(density: number, nx: number, ny: number, nz: number, spacing: number, lightKind: number,
    lx: number, ly: number, lz: number, sigmaT: number, albedo: number, g: number, transmittance: number,
    level: number, cycles: number, out: number, stats: number, work: number, workBytes: number): number;
  // path tracer: the ground truth for multiple scattering (pathtrace.c)
  cv_pathtrace_majorant_count(nx: number, ny: number, nz: number): number;
  cv_pathtrace_majorants(density: number, nx: number, ny: number, nz: number, majorants: number): number;
  cv_render_pathtrace(density: number, nx: number, ny: number, nz: number, spacing: number, majorants: number,
    view: number, medium: number, width: number, height: number, x0: number, y0: number, x1: number, y1: number,
    seed: number, sppBegin: number, sppCount: number, maxDepth: number, accum: number, accumSq: number,
    stats: number): number;
  cv_pathtrace_slab(tau: number, albedo: number, g: number, mu0: number, photons: number, seed: number,
    maxDepth: number, out: number): number;
  // decoders for the readers (zstd.c, lz4.c, blosc.c; bound in src/core/codecs.ts). int64_t
  // arguments and results are BigInt; size_t and pointers are numbers.
  cv_zstd_work_bytes(): number;
  cv_zstd_frame_content_size(src: number, n: number): bigint;
  cv_zstd_decompress(src: number, n: number, dst: number, cap: number, work: number, workBytes: number): bigint;
  cv_zstd_error_name(code: bigint): number;
  cv_lz4_block_decompress(src: number, n: number, dst: number, cap: number): bigint;
  cv_lz4_error_name(code: bigint): number;
  cv_blosc_nbytes(src: number, n: number): bigint;
  cv_blosc_work_bytes(src: number, n: number): number;
  cv_blosc_decompress(src: number, n: number, dst: number, cap: number, work: number, workBytes: number): bigint;
  cv_blosc_error_name(code: bigint): number;
  cv_bitunshuffle(src: number, dst: number, n: number, typesize: number): number;
}

/** The NUL-terminated string at ptr in the module's memory (at most max bytes; UTF-8). */
export function readCString(memory: WebAssembly.Memory, ptr: number, max = 400): string {
  const mem = new Uint8Array(memory.buffer);
  const start = ptr >>> 0;
  let end = start;
  while (end < mem.length && mem[end] !== 0 && end - start < max) end++;
  return new TextDecoder().decode(mem.subarray(start, end));
}

export async function instantiateCore(bytes: BufferSource): Promise<CoreExports> {
  const module = await WebAssembly.compile(bytes);
  if (WebAssembly.Module.imports(module).length !== 0) {
    throw new Error('cloudview.wasm must not have imports');
  }
  const instance = await WebAssembly.instantiate(module, {});
  return instance.exports as unknown as CoreExports;
}
