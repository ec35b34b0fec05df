// What the C core is made of and how it is compiled, shared by the wasm build (build.mjs)
// and the native builds (native.mjs).

/** Sources of the core, in link order (all in wasm/). */
export const CORE_SOURCES = ['grid.c', 'orders.c', 'thesis.c', 'render.c'];
/** The wasm build's allocator (cv_sbrk); native callers use malloc. */
export const WASM_ONLY = ['alloc_wasm.c'];
export const CORE_HEADERS = ['cloudview.h', 'internal.h'];
/** Strict C11, no FMA contraction (wasm has none, so native rounds the same way). */
export const C_FLAGS = ['-std=c11', '-O3', '-ffp-contract=off', '-Wall', '-Wextra', '-Werror'];

// ---- exact reference transmittance and empty-space bricks (wasm/exact.c, wasm/bricks.c) ----
CORE_SOURCES.push('bricks.c', 'exact.c');

// ---- physical model: O(n) transmittance sweep (wasm/physical.c) ----
CORE_SOURCES.push('physical.c', 'physical_sun.c', 'physical_point.c');
CORE_HEADERS.push('physical.h');

// ---- view and medium arrays, decoded once for render.c and pathtrace.c (wasm/medium.c) ----
CORE_SOURCES.push('medium.c');

// ---- path tracer: the ground truth for multiple scattering (wasm/pathtrace.c) ----
CORE_SOURCES.push('pathtrace.c');

// ---- multiple scattering volume: diffusion by multigrid (wasm/multiscatter.c) ----
CORE_SOURCES.push('multiscatter.c');

// ---- LZ4 and Blosc 1 decoders (wasm/lz4.c, wasm/blosc.c) ----
CORE_SOURCES.push('lz4.c', 'blosc.c');
CORE_HEADERS.push('lz4.h', 'blosc.h');

// ---- Zstandard decoder (RFC 8878) (wasm/zstd.c, wasm/zstd_entropy.c) ----
CORE_SOURCES.push('zstd.c', 'zstd_entropy.c');
CORE_HEADERS.push('zstd.h', 'zstd_internal.h');

// ---- DEFLATE / zlib decoder (wasm/inflate.c) ----
CORE_SOURCES.push('inflate.c');
CORE_HEADERS.push('inflate.h');

// ---- large-eddy simulation (wasm/les/: one file per physics term; public API les/les.h) ----
CORE_SOURCES.push('les/les.c', 'les/les_math.c', 'les/fft.c', 'les/thermo.c', 'les/advection.c', 'les/diffusion.c',
  'les/pressure.c', 'les/forcing.c', 'les/cases.c', 'les/stats.c');
CORE_HEADERS.push('les/les.h', 'les/les_internal.h');

// ---- separate clouds: connected components and their boxes (wasm/clouds.c) ----
CORE_SOURCES.push('clouds.c');
CORE_HEADERS.push('clouds.h');
