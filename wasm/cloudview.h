/*
 * cloudview core: the C API.
 *
 * Flat, prefixed, caller-owned memory, integer error codes. The same source builds to
 * WebAssembly (no imports) and natively. See README.md "The model" for the equations.
 *
 * Grid convention: nx, ny, nz voxels, value index i + nx*(j + ny*k) (x fastest).
 * World frame: voxel size h = 2 / max(nx, ny, nz), grid centred at the origin, voxel centre
 * K = ((i+0.5)h - nx*h/2, (j+0.5)h - ny*h/2, (k+0.5)h - nz*h/2).
 */
#ifndef CLOUDVIEW_H
#define CLOUDVIEW_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__wasm__)
#define CV_API(name) __attribute__((export_name(#name)))
#else
#define CV_API(name)
#endif

/* Error codes (negative); CV_OK is 0. */
enum {
    CV_OK = 0,
    CV_ERR_NULL = -1,    /* a required pointer is NULL */
    CV_ERR_DIMS = -2,    /* a dimension < 1, or nx*ny*nz does not fit in 32 bits */
    CV_ERR_LIGHT = -3,   /* light position not finite, or a zero / non-finite direction */
    CV_ERR_ORDER = -4,   /* unknown processing order */
    CV_ERR_KIND = -5,    /* unknown light kind */
    CV_ERR_WORK = -6,    /* work buffer smaller than cv_thesis_work_bytes() */
    CV_ERR_PARAM = -9    /* a model parameter (sigma_t, step, ...) is not finite or out of range */
};

/* Light kinds. */
enum {
    CV_LIGHT_POINT = 0,       /* (x, y, z) is the light position in world units */
    CV_LIGHT_DIRECTIONAL = 1  /* (x, y, z) points toward the light (normalised by the core) */
};

/* Processing orders of the thesis model. quick and radix give bit-identical output;
 * slab is the sort-free approximation (planes perpendicular to the light). */
enum {
    CV_ORDER_QUICK = 0,
    CV_ORDER_RADIX = 1,
    CV_ORDER_SLAB = 2
};

/* Number of voxels, or 0 when a dimension is < 1 or the product exceeds UINT32_MAX. */
CV_API(cv_voxel_count) uint32_t cv_voxel_count(int32_t nx, int32_t ny, int32_t nz);

/* Clamps densities in place to [0, 1]: NaN and -Inf become 0, +Inf becomes 1.
 * Writes the number of non-finite values replaced to *replaced and the number of finite
 * values outside [0, 1] clamped to *clamped (either may be NULL). */
CV_API(cv_sanitize)
int32_t cv_sanitize(float *density, uint32_t n, uint32_t *replaced, uint32_t *clamped);

/* Bytes of caller-owned work memory cv_shade_thesis needs (processing order + small tables),
 * or 0 when the dimensions are invalid. About 4 bytes per voxel. */
CV_API(cv_thesis_work_bytes)
size_t cv_thesis_work_bytes(int32_t nx, int32_t ny, int32_t nz);

/* The thesis self-shadowing model (Walkington 2004, eqs. 1-3, Appendix A).
 *   density        n floats, read as clamp(v, 0, 1) (NaN -> 0, +Inf -> 1)
 *   light_kind     CV_LIGHT_POINT or CV_LIGHT_DIRECTIONAL; (lx, ly, lz) as described there
 *   order          CV_ORDER_QUICK, CV_ORDER_RADIX or CV_ORDER_SLAB
 *   transmittance  n floats out: alpha_avg_K, the light reaching voxel K
 *   intensity      n floats out: I_K (unclamped); also used as sort scratch before it is written
 *   work           cv_thesis_work_bytes() bytes, 8-byte aligned
 * Peak memory: density + transmittance + intensity + work = 16 bytes per voxel (+ tables). */
CV_API(cv_shade_thesis)
int32_t cv_shade_thesis(const float *density, int32_t nx, int32_t ny, int32_t nz,
                        int32_t light_kind, double lx, double ly, double lz, int32_t order,
                        float *transmittance, float *intensity, void *work, size_t work_bytes);

/* thesis-physical: the same scheme with c = 1 and alpha_K = 1 - exp(-sigma_t rho_K h), which
 * turns eq. 3 into Beer-Lambert along the neighbour graph (sigma_t: extinction per unit density
 * per world unit, in [0, 1e6], else CV_ERR_PARAM). transmittance and intensity as above. */
CV_API(cv_shade_thesis_physical)
int32_t cv_shade_thesis_physical(const float *density, int32_t nx, int32_t ny, int32_t nz,
                                 int32_t light_kind, double lx, double ly, double lz,
                                 double sigma_t, int32_t order, float *transmittance,
                                 float *intensity, void *work, size_t work_bytes);

/* The blur term B_K of eq. 2 for one world-space point, with the clamp documented in
 * README.md (identical to eq. 2 wherever 1.5*theta <= 60 degrees). Exposed for tests. */
CV_API(cv_thesis_blur)
double cv_thesis_blur(int32_t light_kind, double lx, double ly, double lz,
                      double kx, double ky, double kz);

/* The accumulation constant c = 3/8 * (1 - sqrt(pi)/2) of eq. 3. */
CV_API(cv_thesis_constant) double cv_thesis_constant(void);


/* ---- CPU reference renderer (render.c) --------------------------------------------------
 * Ray-marches the grid with front-to-back compositing; the WebGL2 viewer's fragment shader
 * (src/render/) implements the same math, and the tests compare the two images.
 *
 * World frame as above: box [-e, e], e = (nx, ny, nz) * h / 2, h = 2 / max(nx, ny, nz).
 * Sampling: trilinear between voxel centres with clamp-to-edge (OpenGL LINEAR + CLAMP_TO_EDGE
 * on a 3D texture) of density rho and light l, each read as clamp(v, 0, 1) (NaN -> 0).
 * Camera: F = normalize(target - eye), R = normalize(F x up), V = R x F; pixel (px, py), with
 * (0, 0) the top-left, looks along normalize(F + sx R + sy V), sx = (2 (px + 0.5) / W - 1)
 * tan(fov / 2), sy = (1 - 2 (py + 0.5) / H) tan(fov / 2) H / W (fov is horizontal).
 * Marching: ds = 2 |e| / slices; samples at t_m = (m + jitter) ds (m >= 0) from the eye, those
 * inside the ray's intersection with the box (t >= 0), in increasing t. Per sample
 * alpha = rho >= 1 ? 1 : 1 - (1 - rho)^(ds / h), c = l * colour * intensity;
 * C += (1 - A) alpha c, A += (1 - A) alpha; the ray stops once A >= 0.995.
 * Pixel = C + (1 - A) background. Only the sub-box holding voxels with rho > 0 (expanded by
 * one voxel) is marched, which skips only zero-density samples and changes no result. */

/* Error codes of cv_render (beyond CV_ERR_NULL and CV_ERR_DIMS). */
enum {
    CV_ERR_VIEW = -7,  /* a view value is not finite or out of range (see CV_VIEW_DOUBLES) */
    CV_ERR_IMAGE = -8  /* width or height < 1, or width * height > CV_RENDER_MAX_PIXELS */
};

/* The view array of cv_render, CV_VIEW_DOUBLES = 19 doubles (3+3+3+1+1+1+3+1+3):
 *   [0..2]   eye xyz (world units)
 *   [3..5]   target xyz (!= eye)
 *   [6..8]   up xyz (not parallel to target - eye; the usual value is 0, 0, 1)
 *   [9]      horizontal field of view in degrees, in (0, 180); usual 50
 *   [10]     slices: an integer in [1, CV_RENDER_MAX_SLICES]; usual 100
 *   [11]     jitter: the sample offset, in [0, 1); usual 0.5
 *   [12..14] light colour rgb (>= 0); usual 1, 1, 1
 *   [15]     light intensity (>= 0); usual 1
 *   [16..18] background rgb (>= 0); usual 0, 0, 0 */
#define CV_VIEW_DOUBLES 19
#define CV_RENDER_MAX_SLICES 4000
#define CV_RENDER_MAX_PIXELS (1 << 26)

/* Renders a width x height image.
 *   density, light  n = nx*ny*nz floats each (x fastest); light is normally clamp(I_K, 0, 1)
 *   view            CV_VIEW_DOUBLES doubles, as above
 *   rgb_out         3 * width * height floats out: RGB per pixel, rows from the top
 * No allocation, no scratch memory. Returns CV_OK, CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_VIEW or
 * CV_ERR_IMAGE (nothing is written on error). */
CV_API(cv_render)
int32_t cv_render(const float *density, const float *light, int32_t nx, int32_t ny, int32_t nz,
                  const double *view, int32_t width, int32_t height, float *rgb_out);

#ifdef __cplusplus
}
#endif
#endif
