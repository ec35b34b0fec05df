/* cloudview's large-eddy simulation: public API (exported from cloudview.wasm and linked
 * into the native tests and benchmarks).
 *
 * An anelastic LES of the moist atmosphere on a staggered (Arakawa C) grid, periodic in x and
 * y, rigid lid at the top, prescribed fluxes at the surface. Prognostic: the three velocity
 * components, the liquid-water potential temperature thl (K) and the total water specific
 * humidity qt (kg/kg); cloud water ql (kg/kg) comes from a saturation adjustment. Each room of
 * the model is one file in wasm/les/: thermo.c (base state, saturation, buoyancy),
 * advection.c, diffusion.c (Smagorinsky), pressure.c (FFT + tridiagonal projection), fft.c,
 * forcing.c (Coriolis, large-scale forcing, sponge, surface fluxes), cases.c (bomex, thermal,
 * bubble), stats.c, les.c (memory layout, the time step, RK3). See docs/simulation.md.
 *
 * Memory is the caller's: cv_les_state_bytes() tells the size, cv_les_init() lays the state
 * out in it (8-byte aligned). Everything is deterministic: the same case, size, seed and step
 * count give bit-identical fields, native and wasm (only IEEE basic operations and sqrt; the
 * exp, log and sin/cos it needs are its own, les_math.c). */
#ifndef CLOUDVIEW_LES_H
#define CLOUDVIEW_LES_H

#include <stddef.h>
#include <stdint.h>

#ifdef __wasm__
#define CV_LES_EXPORT(name) __attribute__((export_name(#name)))
#else
#define CV_LES_EXPORT(name)
#endif

/* Cases (cv_les_init's case_id). */
enum {
    CV_LES_CASE_BOMEX = 0,   /* Siebesma et al. 2003 shallow cumulus, 6.4 x 6.4 x 3 km */
    CV_LES_CASE_THERMAL = 1, /* one cumulus from warm, moist surface patches (sources) */
    CV_LES_CASE_BUBBLE = 2,  /* a warm moist bubble in a still, stable atmosphere (tests) */
    CV_LES_CASE_DRY = 3,     /* the thermal case with no moisture at all (tests) */
    CV_LES_CASE_COUNT = 4
};

/* Errors (negative results). */
enum {
    CV_LES_OK = 0,
    CV_LES_ERR_SIZE = -1,     /* nx, ny < 4 or > 1024, nz < 4 or > 512, or nx, ny not 2^a 3^b 5^c */
    CV_LES_ERR_MEMORY = -2,   /* the buffer is smaller than cv_les_state_bytes() or not 8-byte aligned */
    CV_LES_ERR_CASE = -3,     /* unknown case */
    CV_LES_ERR_STATE = -4,    /* not a state made by cv_les_init (or overwritten) */
    CV_LES_ERR_UNSTABLE = -5, /* a field went non-finite or the time step collapsed: stopped */
    CV_LES_ERR_ARG = -6       /* an argument out of its range (named in the function's comment) */
};

/* Bytes of state for a grid; 0 when the size is not accepted (see CV_LES_ERR_SIZE). */
CV_LES_EXPORT(cv_les_state_bytes) size_t cv_les_state_bytes(int32_t nx, int32_t ny, int32_t nz);

/* Lays out and initialises a case in mem. The domain's extent is the case's (bomex: 6400 x
 * 6400 x 3000 m; thermal, dry: 3200 x 3200 x 2400 m; bubble: 2000 x 2000 x 2000 m) and the
 * grid divides it; seed picks the random perturbations. 0 or a CV_LES_ERR_*. */
CV_LES_EXPORT(cv_les_init) int32_t cv_les_init(void *mem, size_t bytes, int32_t case_id,
    int32_t nx, int32_t ny, int32_t nz, uint32_t seed);

/* Advances one time step (three Runge-Kutta stages); dt_max > 0 caps the step (seconds; pass
 * a large value for none), so that outputs can fall on exact times. Returns 0 or an error;
 * after CV_LES_ERR_UNSTABLE the state is invalid (reset it with cv_les_init). */
CV_LES_EXPORT(cv_les_step) int32_t cv_les_step(void *state, double dt_max);

/* Simulated time (s), steps taken, and the last step's dt (s). */
CV_LES_EXPORT(cv_les_time) double cv_les_time(const void *state);
CV_LES_EXPORT(cv_les_steps) int32_t cv_les_steps(const void *state);
CV_LES_EXPORT(cv_les_last_dt) double cv_les_last_dt(const void *state);

/* Grid spacings dx, dy, dz (m) into out[3]. */
CV_LES_EXPORT(cv_les_spacing) int32_t cv_les_spacing(const void *state, double *out);

/* Cloud water ql (kg/kg) of the current state, x fastest then y then z (z up), as float32
 * into out[nx ny nz]. */
CV_LES_EXPORT(cv_les_ql) int32_t cv_les_ql(void *state, float *out);

/* One more cell-centred field as float32 (x fastest): 0 thl (K), 1 qt (kg/kg), 2 w at the
 * cell centre (m/s), 3 u, 4 v (ground-relative, at the centre). */
CV_LES_EXPORT(cv_les_field) int32_t cv_les_field(void *state, int32_t which, float *out);

/* Statistics of the current state (stats.c) into out[CV_LES_STATS + 4 nz]:
 *   [0] cloud_base_m   lowest cell centre with ql > 0 (NaN when cloudless)
 *   [1] cloud_top_m    highest cell centre with ql > 0 (NaN when cloudless)
 *   [2] cloud_cover    fraction of columns with any ql > 0
 *   [3] max_cloud_fraction, [4] its height (m; NaN when cloudless)
 *   [5] lwp_g_m2       domain-mean liquid water path (g/m2)
 *   [6] ql_max (kg/kg), [7] w_max (m/s), [8] total water (kg/m2, column mean of rho qt),
 *   [9] total rho thl (K kg/m2, column mean), [10] max |divergence| (1/s) after the last step
 *   then the horizontal means per level (z up): thl[nz], qt[nz], ql[nz], cloud fraction[nz]. */
#define CV_LES_STATS 11
CV_LES_EXPORT(cv_les_stats) int32_t cv_les_stats(void *state, double *out);

/* Cell-centre heights (m) into out[nz]. */
CV_LES_EXPORT(cv_les_heights) int32_t cv_les_heights(const void *state, double *out);

/* Surface sources of the thermal case: count patches of 5 values each, (x m, y m, radius m,
 * heat flux w'thl' K m/s, moisture flux w'qt' m/s), Gaussian in the distance from (x, y).
 * Replaces the case's sources; count 0 leaves only the background flux. count <= 16;
 * radius > 0; fluxes in [0, 2] K m/s and [0, 2e-3] m/s (CV_LES_ERR_ARG otherwise). */
#define CV_LES_MAX_SOURCES 16
CV_LES_EXPORT(cv_les_set_sources) int32_t cv_les_set_sources(void *state, int32_t count, const double *sources);

/* The current surface sources (5 values each, as cv_les_set_sources takes them) into
 * out[5 CV_LES_MAX_SOURCES]; returns their count (or CV_LES_ERR_STATE). */
CV_LES_EXPORT(cv_les_sources) int32_t cv_les_sources(const void *state, double *out);

/* FNV-1a 64-bit hash of the prognostic fields' bits (determinism tests). */
CV_LES_EXPORT(cv_les_hash) uint64_t cv_les_hash(const void *state);

/* The name of a CV_LES_* error code. */
CV_LES_EXPORT(cv_les_error_name) const char *cv_les_error_name(int32_t code);

#endif
