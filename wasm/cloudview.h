/*
 * cloudview core: the C API.
 *
 * Flat, prefixed, caller-owned memory, integer error codes. The same source builds to
 * WebAssembly (no imports) and natively. See docs/models.md for the equations.
 *
 * Grid convention: nx, ny, nz voxels, value index i + nx*(j + ny*k) (x fastest).
 * World frame: the grid is a box centred at the origin whose longest side is 2. Every shading
 * and render function takes `spacing`, the voxel's relative size per axis (s_x, s_y, s_z: any
 * positive units, e.g. metres from the file; NULL means cubic voxels). The world voxel sizes
 * are h_a = 2 s_a / max_b(n_b s_b), and voxel centre
 * K = ((i+0.5)h_x - nx*h_x/2, (j+0.5)h_y - ny*h_y/2, (k+0.5)h_z - nz*h_z/2).
 * With NULL (or equal) spacing, h = 2 / max(nx, ny, nz) on every axis.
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

/* Error codes (negative), of every function of this header; CV_OK is 0. cv_error_name() gives
 * each one's name and meaning. (The decoders, zstd.h, lz4.h, blosc.h, inflate.h, have their own
 * int64 codes and *_error_name functions.) */
enum {
    CV_OK = 0,
    CV_ERR_NULL = -1,     /* a required pointer is NULL */
    CV_ERR_DIMS = -2,     /* a dimension < 1, or nx*ny*nz does not fit in 32 bits */
    CV_ERR_LIGHT = -3,    /* light position not finite or beyond its bound, or a zero / non-finite direction */
    CV_ERR_ORDER = -4,    /* unknown processing order */
    CV_ERR_KIND = -5,     /* unknown light kind */
    CV_ERR_WORK = -6,     /* work buffer smaller than the function's *_work_bytes() (or misaligned) */
    CV_ERR_VIEW = -7,     /* a view (or sky) value is not finite or out of range (see CV_VIEW_DOUBLES) */
    CV_ERR_IMAGE = -8,    /* width or height < 1, or width * height > CV_RENDER_MAX_PIXELS */
    CV_ERR_PARAM = -9,    /* a model parameter (sigma_t, step, ...) is not finite or out of range */
    CV_ERR_SPACING = -10, /* spacing not finite and > 0, or its axes differ by more than 1e6 */
    CV_ERR_MEDIUM = -16   /* a medium value is not finite or out of range (see CV_MEDIUM_DOUBLES) */
};

/* "CV_ERR_NAME: what it means" for a code above ("CV_OK: no error" for 0), or a text starting
 * "unknown" for any other code. A static string: never NULL, never to be freed. */
CV_API(cv_error_name) const char *cv_error_name(int32_t code);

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

/* The memory-bandwidth floor of a light model: reads density once and writes one float per
 * voxel (out = 1 - density / 2). The benchmark reports each model's time as a multiple of it. */
CV_API(cv_bandwidth_floor) int32_t cv_bandwidth_floor(const float *density, uint32_t n, float *out);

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
int32_t cv_shade_thesis(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                        int32_t light_kind, double lx, double ly, double lz, int32_t order,
                        float *transmittance, float *intensity, void *work, size_t work_bytes);

/* thesis-physical: the same scheme with c = 1 and alpha_K = 1 - exp(-sigma_t rho_K h), which
 * turns eq. 3 into Beer-Lambert along the neighbour graph (sigma_t: extinction per unit density
 * per world unit, in [0, 1e6], else CV_ERR_PARAM). transmittance and intensity as above. */
CV_API(cv_shade_thesis_physical)
int32_t cv_shade_thesis_physical(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                                 int32_t light_kind, double lx, double ly, double lz,
                                 double sigma_t, int32_t order, float *transmittance,
                                 float *intensity, void *work, size_t work_bytes);

/* The blur term B_K of eq. 2 for one world-space point, with the clamp documented in
 * docs/models.md (identical to eq. 2 wherever 1.5*theta <= 60 degrees). Exposed for tests. */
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
 * Marching: the lattice step 2 |e| / slices, and per ray ds = that step shortened so that no
 * axis advances more than k = max(1, step / max(h)) voxels per sample (the same for cubic
 * voxels; flat voxels at a grazing angle: one thin level per sample); samples at
 * t_m = (m + jitter) ds (m >= 0) from the eye, those inside the ray's intersection with the box
 * (t >= 0), in increasing t, each standing for the step w = min(ds, t_m - entry) of the ray in
 * the box, and a last one at the exit for the rest (the steps add up to the path). A step of
 * optical depth tau > 0.5 is marched in min(ceil(tau / 0.5), 64) equal parts. Per sample
 * alpha = rho >= 1 ? 1 : 1 - (1 - rho)^(w / chord) (chord = h for cubic voxels),
 * c = l * colour * intensity; C += (1 - A) alpha c, A += (1 - A) alpha; the ray stops once
 * A >= 0.995. render.c (ray_step, march_ray) has the details; docs/sampling.md the reasons.
 * Pixel = C + (1 - A) background. Only the sub-box holding voxels with rho > 0 (expanded by
 * one voxel) is marched, which skips only zero-density samples and changes no result. */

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
/* Offsets into the view array (mirrored once in src/core/cloudview.ts, VIEW). */
enum {
    CV_VIEW_EYE = 0,         /* 3 doubles */
    CV_VIEW_TARGET = 3,      /* 3 */
    CV_VIEW_UP = 6,          /* 3 */
    CV_VIEW_FOV = 9,
    CV_VIEW_SLICES = 10,
    CV_VIEW_JITTER = 11,
    CV_VIEW_COLOR = 12,      /* 3 */
    CV_VIEW_INTENSITY = 15,
    CV_VIEW_BACKGROUND = 16  /* 3 */
};
#define CV_RENDER_MAX_SLICES 4000
#define CV_RENDER_MAX_PIXELS (1 << 26)

/* Renders a width x height image.
 *   density, light  n = nx*ny*nz floats each (x fastest); light is normally clamp(I_K, 0, 1)
 *   view            CV_VIEW_DOUBLES doubles, as above
 *   rgb_out         3 * width * height floats out: RGB per pixel, rows from the top
 * No allocation, no scratch memory. Returns CV_OK, CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_VIEW or
 * CV_ERR_IMAGE (nothing is written on error). */
CV_API(cv_render)
int32_t cv_render(const float *density, const float *light, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                  const double *view, int32_t width, int32_t height, float *rgb_out);

/* ---- Physically based radiance (render.c, cv_render_physical) ---------------------------
 * Single scattering plus an octave approximation of multiple scattering (Wrenninge 2013,
 * "Oz: the great and volumetric"; Hillaire 2016), over the same camera, sample positions and
 * empty-space skipping as cv_render. Everything is linear radiance (no tone mapping).
 *
 * Medium: extinction sigma_t(x) = sigma_t rho(x) (sigma_t per unit density per world unit;
 * the grid's longest side is 2 world units), scattering albedo sigma_t(x). Phase function:
 * Henyey-Greenstein p(cos, g) = (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^1.5), with cos the dot
 * product of the direction the light travels (-u for a sun toward u, (x - L) / |x - L| for a
 * point light at L; cos = 0 at x = L) and the direction from the sample toward the camera.
 * Light at x: a sun gives irradiance E on a plane facing it; a point light of radiant
 * intensity I gives E(x) = I / max(|x - L|^2, CV_MEDIUM_MIN_R2). T(x), the light's
 * transmittance to x, is the renderer's second input (per voxel, e.g. from cv_shade_thesis's
 * transmittance output or a physical model's); the renderer does not march toward the light.
 *
 * Per sample t_m = (m + j) ds standing for a step w (as cv_render, thick steps in parts): rho
 * and T trilinear (clamp(v, 0, 1), NaN -> 0),
 *   dtau  = sigma_t rho w,   alpha = 1 - exp(-dtau)
 *   P     = sum_{i=0}^{N-1} b^i T^(c^i) p(cos, g a^i)   (N = octaves when ms = 1, else 1)
 *   S     = albedo (E(x) P + A T^q)                     (A: sky radiance; q: its occlusion)
 *   C    += Tv alpha S;  Tv *= 1 - alpha;  stop once Tv < 0.005
 * Pixel = C * colour * intensity (view[12..15]) + Tv * background (view[16..18]), where
 * x^0 = 1 also for x = 0. With ms = 0 and A = 0 this is the single-scattering solution of the
 * discretised medium. The octave terms i >= 1 brighten the shadowed interior as multiple
 * scattering does: T^(c^i) > T, and a flatter phase function. The ambient term is isotropic
 * sky light scattered once, attenuated by T^q (q = 0: unoccluded, so with E = 0 the pixel is
 * albedo A (1 - Tv) exactly).
 *
 * The medium array, CV_MEDIUM_DOUBLES = 15 doubles (defaults in src/core/cloudview.ts):
 *   [0]      light kind: CV_LIGHT_POINT or CV_LIGHT_DIRECTIONAL       (else CV_ERR_KIND)
 *   [1..3]   point: position (|coordinates| <= 1e9); sun: direction toward it, not zero
 *                                                                      (else CV_ERR_LIGHT)
 *   [4]      sigma_t in [0, 1e6], per unit density per world unit; default 30
 *   [5]      albedo in [0, 1]; default 0.9
 *   [6]      g in (-1, 1), HG asymmetry; default 0.6
 *   [7]      sun: irradiance E; point: radiant intensity I; in [0, 1e30]; default E = 3,
 *            I = 3 * 50^2 (a point light 50 units away matches the sun)
 *   [8]      ms: 0 single scattering only, 1 the octave sum, 2 the multiple-scattering
 *            volume (cv_shade_multiscatter; octaves are then not used); default 1
 *   [9]      octaves N: an integer in [1, CV_MEDIUM_MAX_OCTAVES]; default 4 (used when ms = 1)
 *   [10]     a in [0, 1]: octave i's phase asymmetry is g a^i; default 0.5
 *   [11]     b in [0, 1]: octave i's energy weight b^i; default 0.5
 *   [12]     c in [0, 1]: octave i sees T^(c^i); default 0.5
 *   [13]     A, sky radiance, in [0, 1e30]; default 0.15
 *   [14]     q in [0, 64], the ambient occlusion exponent (T^q; 0 unoccluded); default 0.5
 * Any other non-finite or out-of-range value gives CV_ERR_MEDIUM. */
#define CV_MEDIUM_DOUBLES 15
/* Offsets into the medium array (mirrored once in src/core/cloudview.ts, MEDIUM). */
enum {
    CV_MEDIUM_KIND = 0,
    CV_MEDIUM_LIGHT = 1,     /* 3 doubles: point position or sun direction */
    CV_MEDIUM_SIGMA_T = 4,
    CV_MEDIUM_ALBEDO = 5,
    CV_MEDIUM_G = 6,
    CV_MEDIUM_POWER = 7,     /* E (sun) or I (point light) */
    CV_MEDIUM_MS = 8,
    CV_MEDIUM_OCTAVES = 9,
    CV_MEDIUM_OCTAVE_A = 10,
    CV_MEDIUM_OCTAVE_B = 11,
    CV_MEDIUM_OCTAVE_C = 12,
    CV_MEDIUM_AMBIENT = 13,
    CV_MEDIUM_AO = 14
};
#define CV_MEDIUM_MAX_OCTAVES 8
#define CV_MEDIUM_MIN_R2 1e-4   /* point light: E(x) = I / max(r^2, this) (r >= 0.01 units) */

/* Renders a width x height image of linear radiance.
 *   density, transmittance  n = nx*ny*nz floats each (x fastest), read as clamp(v, 0, 1)
 *   multiscatter  with ms = 2: CV_MS_CHANNELS n floats, (M0, M1x, M1y, M1z) per voxel from cv_shade_multiscatter for
 *            the same light and medium (trilinear, not clamped; non-finite reads as 0), and the
 *            source becomes S = albedo (E(x) (T p(cos, g) + B p(cos, g_b)) + power max(0, M0 +
 *            M1 . w) + A T^q) (w toward the camera) with the forward beam B = max(0, T^(1 - albedo f) - T), f = max(g, 0),
 *            g_b = CV_MS_BEAM_G f (power = medium[7]); NULL allowed (ignored) when ms != 2, else
 *            CV_ERR_NULL
 *   view     CV_VIEW_DOUBLES doubles, as for cv_render (slot 15, intensity, scales the colour)
 *   medium   CV_MEDIUM_DOUBLES doubles, as above
 *   rgb_out  3 * width * height floats out, rows from the top
 * No allocation. Returns CV_OK, CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_VIEW, CV_ERR_IMAGE, CV_ERR_KIND,
 * CV_ERR_LIGHT or CV_ERR_MEDIUM (nothing is written on error). */
CV_API(cv_render_physical)
int32_t cv_render_physical(const float *density, const float *transmittance, const float *multiscatter,
                           int32_t nx, int32_t ny, int32_t nz, const double *spacing, const double *view,
                           const double *medium, int32_t width, int32_t height, float *rgb_out);

/* cv_render_physical with a sky behind the cloud instead of the flat background (the page's
 * opt-in sky, CLI --sky / --ground). sky: CV_SKY_DOUBLES doubles,
 *   [0..2]   up axis (any length > 0; normalised)
 *   [3..5]   zenith radiance, [6..8] horizon radiance (linear, >= 0): a ray along d sees
 *            mix(horizon, zenith, sqrt(clamp(d . up, 0, 1)))
 *   [9]      1: a Lambertian ground (the plane d . up = [13] below the eye), 0: none
 *   [10..12] ground albedo per channel, in [0, 1]
 *   [13]     the ground's height along up (world units)
 * The ground's radiance is albedo / pi (E cos T_g + pi A) times the light colour, E the sun's
 * irradiance (or the point light's I / r^2 at the hit point), A the medium's sky ambient, T_g
 * the cloud's shadow: the transmittance (the second input, trilinear) where the ray from the
 * ground point toward the light enters the box, 1 if it misses the box (or, point light,
 * meets it only beyond the light). As the page's shader; the path tracer has no sky. sky = NULL
 * is cv_render_physical. CV_ERR_VIEW for a bad sky value. */
#define CV_SKY_DOUBLES 14
CV_API(cv_render_physical_sky)
int32_t cv_render_physical_sky(const float *density, const float *transmittance, const float *multiscatter,
                               int32_t nx, int32_t ny, int32_t nz, const double *spacing, const double *view,
                               const double *medium, const double *sky, int32_t width, int32_t height, float *rgb_out);

/* The Henyey-Greenstein phase function p(cos, g) above (per steradian); exposed for tests.
 * NaN when |g| >= 1 or an argument is not finite. */
CV_API(cv_phase_hg) double cv_phase_hg(double cos_theta, double g);

/* ---- Exact reference transmittance and empty-space bricks (exact.c, bricks.c) ------------
 * Medium: sigma_t(x) = sigma_t rho(x) (Mitsuba 3 style; sigma_t per unit density per world
 * unit), rho trilinear between voxel centres, clamp-to-edge inside the box [-e, e] (GL LINEAR +
 * CLAMP_TO_EDGE) and 0 outside it, each voxel read as clamp(v, 0, 1) (NaN -> 0).
 *
 * Bricks: blocks of CV_BRICK^3 voxels, brick b = bx + bnx (by + bny bz), bnx = ceil(nx / 8),
 * covering voxels [8 bx, 8 bx + 7] x ... A brick is non-empty (1) when any voxel in it or
 * within one voxel of it (the trilinear reach) has rho > 0, so rho is exactly 0 everywhere in
 * an empty (0) brick's region. Built once per grid; models that take bricks (NULL = none)
 * skip empty ones at no cost and with no change to their results. */
#define CV_BRICK 8

/* ceil(nx/8) * ceil(ny/8) * ceil(nz/8), or 0 for invalid dimensions. */
CV_API(cv_brick_count) uint32_t cv_brick_count(int32_t nx, int32_t ny, int32_t nz);

/* Fills bricks[cv_brick_count()] with 1 (non-empty) or 0 (empty) as above; bbox6 (may be NULL)
 * gets the inclusive voxel bounding box i0, j0, k0, i1, j1, k1 of the voxels with rho > 0, or
 * six -1 when there are none. Returns CV_OK, CV_ERR_NULL or CV_ERR_DIMS. */
CV_API(cv_build_bricks)
int32_t cv_build_bricks(const float *density, int32_t nx, int32_t ny, int32_t nz,
                        uint8_t *bricks, int32_t *bbox6);

#define CV_EXACT_MAX_SIGMA 1e6  /* sigma_t in [0, this] */
#define CV_EXACT_MIN_STEP 1e-3  /* step_h in [this, 1] */

/* The exact (reference) model: T_K = exp(-sigma_t * integral of rho ds) along the segment from
 * voxel centre K to the light: to L for a point light (a light inside the box integrates only up
 * to L; outside the box rho = 0), to the box exit along u for a sun (CV_LIGHT_DIRECTIONAL,
 * (lx, ly, lz) toward the light, normalised here). Marched in double precision with step
 * s = step_h * h from K, rho at each step's midpoint, the last step shortened to end exactly at
 * the segment's end. Samples never move: with bricks, whole runs of samples in empty bricks
 * are skipped, which changes no result (tested).
 *   density        n = nx*ny*nz floats
 *   sigma_t        in [0, CV_EXACT_MAX_SIGMA], finite (else CV_ERR_PARAM)
 *   step_h         in [CV_EXACT_MIN_STEP, 1], step in voxels; 0.25 is typical (else CV_ERR_PARAM)
 *   bricks         cv_build_bricks() output for this grid, or NULL (no skipping)
 *   voxels, count  NULL: every voxel, transmittance gets n values in index order; else the
 *                  count voxel indices listed (each < n, else CV_ERR_PARAM), and transmittance
 *                  gets count values in that order
 *   transmittance  out, in [0, 1], always finite (a point light exactly at K gives 1)
 * No allocation. Returns CV_OK, CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_KIND, CV_ERR_LIGHT (not
 * finite, or a zero sun direction) or CV_ERR_PARAM; nothing is written on error. */
CV_API(cv_shade_exact)
int32_t cv_shade_exact(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                       int32_t light_kind, double lx, double ly, double lz, double sigma_t,
                       double step_h, const uint8_t *bricks, const uint32_t *voxels,
                       uint32_t count, float *transmittance);
/* ---- end of exact / bricks ------------------------------------------------------------ */

/* ---- Physical model (physical.c) ---------------------------------------------------------
 * T_K = exp(-sigma_t * integral of rho ds) along the segment from voxel centre K to the light
 * (to L for a point light, to the box exit along u for a sun), with the medium of the exact
 * model above (sigma_t per unit density per world unit; rho trilinear, clamp-to-edge inside the
 * box, 0 outside), computed in O(n) by a sweep away from the light: slabs perpendicular to the
 * dominant axis a of the direction w toward the light (for a point light, per voxel: up to six
 * pyramids with apex L). A voxel's ray meets the previous slab's plane after len = h |w| / |w_a|
 * at E; with V the four voxel centres around E and w_V their bilinear weights,
 *   T_K = sum_V w_V T_V exp(-sigma_t len (rho_K + rho_V) / 2)   (T = 1, rho = 0 outside the grid)
 * (the trapezoid rule along each path K -> V). A voxel whose ray reaches L within one slab gets
 * exp(-sigma_t |L - K| (rho_K + rho(L)) / 2). Second order along rays, first order across them
 * (the bilinear mix diffuses shadow edges by ~1 voxel); exact for rho piecewise linear along an
 * axis-aligned sun. Details: wasm/physical.c.
 *   density        n = nx*ny*nz floats, read as clamp(v, 0, 1) (NaN -> 0)
 *   light_kind     CV_LIGHT_POINT ((lx, ly, lz) the position, |coordinates| <= 1e150) or
 *                  CV_LIGHT_DIRECTIONAL ((lx, ly, lz) toward the light, not zero); else
 *                  CV_ERR_KIND / CV_ERR_LIGHT
 *   sigma_t        in [0, CV_PHYSICAL_MAX_SIGMA], finite (else CV_ERR_PARAM)
 *   transmittance  n floats out, in [0, 1], finite for every input (below 1e-30 stored as 0)
 *   work           cv_physical_work_bytes() bytes, 4-byte aligned (NULL allowed when that is 0)
 * Peak memory: density + transmittance + work <= 12 bytes per voxel plus 16 bytes per slab of
 * one axis (work: for a sun two x-y planes, for a point light two slabs per pyramid axis, 16
 * gathered x slabs, per-slab rectangles). No allocation. Returns CV_OK, CV_ERR_NULL,
 * CV_ERR_DIMS, CV_ERR_KIND, CV_ERR_LIGHT, CV_ERR_PARAM or CV_ERR_WORK; nothing is written on
 * error. */
#define CV_PHYSICAL_MAX_SIGMA 1e6

/* Bytes of work memory cv_shade_physical needs (either light kind), or 0 for invalid
 * dimensions. At most 4 bytes per voxel plus 16 bytes per slab of one axis. */
CV_API(cv_physical_work_bytes)
size_t cv_physical_work_bytes(int32_t nx, int32_t ny, int32_t nz);

CV_API(cv_shade_physical)
int32_t cv_shade_physical(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                          int32_t light_kind, double lx, double ly, double lz, double sigma_t,
                          float *transmittance, void *work, size_t work_bytes);
/* ---- end of physical model ---------------------------------------------------------------- */

/* ---- Path tracer (pathtrace.c): the ground truth for multiple scattering --------------------
 * An unbiased volumetric path tracer (Mitsuba 3 `volpath` conventions) over exactly the medium,
 * camera and light of cv_render_physical: the same view array (CV_VIEW_DOUBLES; slices and
 * jitter are validated but unused) and medium array (CV_MEDIUM_DOUBLES, validated the same way;
 * ms, octaves, a, b, c and q, medium[8..12] and [14], are ignored).
 *
 * Medium (as cv_shade_exact's): extinction sigma_t(x) = sigma_t rho(x), rho trilinear between
 * voxel centres, clamp-to-edge inside the box [-e, e], 0 outside, each voxel read as
 * clamp(v, 0, 1) (NaN -> 0); scattering sigma_s = albedo sigma_t(x); HG phase p(cos, g).
 * Light: a sun (medium[0] = CV_LIGHT_DIRECTIONAL, medium[1..3] toward it) of irradiance
 * E = medium[7], or a point light at L of intensity I = medium[7], E(x) = I / max(|x - L|^2,
 * CV_MEDIUM_MIN_R2); a uniform sky of radiance A = medium[13] over the whole sphere.
 * Camera: one ray per pixel sample through the pixel centre, the direction of cv_render (no
 * sub-pixel jitter), so images align pixel for pixel with cv_render_physical.
 *
 * What is estimated, per pixel: the radiance of the volume rendering equation
 *   L(x, w) = int_0^{t_exit} Tv(t) sigma_s(x_t) [ E(x_t) p(cos_t, g) T(x_t)
 *             + int_{4pi} p(w.w', g) L(x_t, w') dw' ] dt + Tv(t_exit) L_out,
 * with T(x) the light's transmittance (to the box exit along u for a sun, to L for a point
 * light), L_out = the background view[16..18] for the primary ray and A for a scattered one,
 * and cos_t between the direction the light travels and the direction toward the camera (as in
 * cv_render_physical). The pixel is colour * (everything but the background term)
 * + background * Tv (colour = view[12..14] * view[15]; the background is not multiplied).
 * Estimator (per path): free flights by delta tracking with the majorant mu = sigma_t *
 * max rho over a CV_BRICK^3 brick (+ one voxel: the trilinear reach; walked with a DDA) or over
 * the grid (majorants NULL); at every real collision the throughput is multiplied by the albedo
 * and the next-event estimate E p T is added, T by ratio tracking (with Russian roulette on the
 * estimate below 0.1); then Russian roulette on the throughput beta (survival min(1, beta),
 * beta / survival after) and a new direction sampled exactly from HG (cos inverted in closed
 * form; g = 0 isotropic). A path that leaves the box after at least one scattering collects A;
 * a primary ray that leaves unscattered sees the background. max_depth = the number of
 * scattering events allowed (0 unlimited; 1 = single scattering: NEE at the first collision
 * only, no sky). With max_depth 1 and A = 0 the expectation is cv_render_physical's
 * single-scattering image (ms = 0, ambient 0) with the exact transmittance, in the limit of
 * many slices and a small step.
 *
 * Random numbers: counter based (splitmix64 of a key hashed from seed, pixel index
 * py * width + px and sample index, plus a per-path counter), so a pixel sample is the same
 * bits whichever call, tile or row order computes it, and progressive accumulation over
 * [spp_begin, spp_begin + spp_count) ranges gives the same sums as one call (each sample is
 * added to the float accumulator on its own, in sample order).
 *
 * Bounded work: at most CV_PATHTRACE_MAX_STEPS tracking steps per path (tentative collisions of
 * free flights and shadow rays, and majorant cells crossed); a path reaching it stops, keeps
 * what it had collected and is counted in stats[1]. */
#define CV_PATHTRACE_MAX_STEPS 1000000
#define CV_PATHTRACE_STATS 4       /* doubles of stats */
#define CV_PATHTRACE_MAX_TAU 1e6   /* cv_pathtrace_slab: tau in [0, this] */
#define CV_PATHTRACE_SLAB_OUT 8    /* doubles of cv_pathtrace_slab's out */

/* Entries of the majorant grid (one float per CV_BRICK^3 brick, = cv_brick_count()). */
CV_API(cv_pathtrace_majorant_count)
uint32_t cv_pathtrace_majorant_count(int32_t nx, int32_t ny, int32_t nz);

/* majorants[b] = the largest clamp(rho, 0, 1) over the voxels of brick b and one voxel around
 * it (bx, by, bz: voxels 8 b - 1 .. 8 b + 8, clipped), an upper bound of the trilinear density
 * anywhere in the brick's region. Build once per grid. Returns CV_OK, CV_ERR_NULL or
 * CV_ERR_DIMS. */
CV_API(cv_pathtrace_majorants)
int32_t cv_pathtrace_majorants(const float *density, int32_t nx, int32_t ny, int32_t nz, float *majorants);

/* Adds spp_count path samples per pixel (sample indices spp_begin .. spp_begin + spp_count - 1)
 * of the pixels px in [x0, x1), py in [y0, y1) of a width x height image.
 *   density    n = nx*ny*nz floats (x fastest), read as clamp(v, 0, 1)
 *   majorants  cv_pathtrace_majorants() of this density (values in [0, 1], else CV_ERR_PARAM),
 *              or NULL: one majorant, the largest density (scanned per call; slower)
 *   view, medium  as cv_render_physical
 *   seed       any; (seed, pixel, sample) fixes a sample's random numbers
 *   max_depth  >= 0: scattering events allowed (0 unlimited, 1 single scattering)
 *   accum      3 * width * height floats, rows from the top: each sample's RGB radiance is
 *              added (the estimate is accum / samples)
 *   accum_sq   NULL, or 3 * width * height floats: each sample's squared RGB added
 *   stats      NULL, or CV_PATHTRACE_STATS doubles out (this call): paths, paths that hit
 *              CV_PATHTRACE_MAX_STEPS, scattering events (all paths), tracking steps
 * No allocation. Returns CV_OK, CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_SPACING, CV_ERR_IMAGE,
 * CV_ERR_VIEW, CV_ERR_KIND, CV_ERR_LIGHT, CV_ERR_MEDIUM or CV_ERR_PARAM (tile outside the image
 * or x1 < x0, max_depth < 0, spp_begin + spp_count > 2^32 - 1, a bad majorant); nothing is
 * written on error. */
CV_API(cv_render_pathtrace)
int32_t cv_render_pathtrace(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                            const float *majorants, const double *view, const double *medium,
                            int32_t width, int32_t height, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
                            uint32_t seed, uint32_t spp_begin, uint32_t spp_count, int32_t max_depth,
                            float *accum, float *accum_sq, double *stats);

/* The same kernel (delta tracking, albedo weight, roulette, HG sampling; shared functions) in a
 * plane-parallel uniform slab of optical thickness tau, lit on the top by a collimated beam at
 * cosine mu0 (photons start at the top going down; every photon carries the same share of the
 * incident flux). Escaping photons are tallied (their throughput): out[0] R, the reflected
 * fraction of the incident flux; out[1] T_diffuse, transmitted after >= 1 scattering; out[2]
 * T_direct, transmitted unscattered (expectation exp(-tau / mu0)); out[3..5] their standard
 * errors; out[6] photons that hit the step cap; out[7] mean scattering events per photon.
 * With albedo 1 and no capped photons R + T_diffuse + T_direct = 1 exactly.
 *   tau in [0, CV_PATHTRACE_MAX_TAU], albedo in [0, 1], g in (-1, 1), mu0 in (0, 1], photons >= 1,
 *   max_depth >= 0: scattering events allowed (0 unlimited; a photon's collision beyond them
 *   absorbs it, so max_depth 1 tallies the singly scattered light); else CV_ERR_PARAM.
 *   out: CV_PATHTRACE_SLAB_OUT doubles. */
CV_API(cv_pathtrace_slab)
int32_t cv_pathtrace_slab(double tau, double albedo, double g, double mu0, uint32_t photons, uint32_t seed,
                          int32_t max_depth, double *out);
/* ---- end of path tracer ------------------------------------------------------------------- */

/* ---- Multiple scattering volume (multiscatter.c) -----------------------------------------
 * The in-scattered radiance of light that has scattered at least once, per voxel and per unit
 * of the light's power (medium[7]: E for a sun, I for a point light), computed with the light
 * and independent of the view: a light move recomputes it, a camera move only samples it
 * (cv_render_physical with ms = 2). CV_MS_CHANNELS floats per voxel, (M0, M1x, M1y, M1z),
 * interleaved; toward the camera direction w at x the diffuse light scattered is
 * albedo * power * max(0, M0 + M1 . w) (M1 a world-frame vector); the renderer adds the
 * forward-scattered beam E(x) (T* - T) p(cos, g_b) itself (from T).
 *
 * Model (delta-isotropic diffusion; details and equations in wasm/multiscatter.c and docs/models.md
 * "Multiple scattering volume"): forward fraction f = max(g, 0); reduced beam
 * T* = T^(1 - albedo f) (T: the caller's transmittance, e.g. cv_shade_physical's); diffusion
 *   -div(D grad phi) + sigma_a phi = sigma_t rho albedo (1 - f) e(x) T*,
 *   D = 1 / (3 max(sigma_t rho (1 - albedo g), CV_MS_SIGMA_FLOOR)),  sigma_a = sigma_t rho (1 - albedo),
 * e = 1 (sun) or 1 / max(|x - L|^2, CV_MEDIUM_MIN_R2) (point); voxels with rho = 0 are vacuum
 * and a medium voxel's faces to them or to the grid's edge are Marshak faces (F.n = phi / 2);
 * F = -D grad phi. Then
 *   M0 = phi / (4 pi),   M1 = 3 g F / (4 pi)
 * (the P1 radiance phi / 4pi + 3 F.w / 4pi in-scattered with HG(g)). The forward-scattered part
 * of the reduced beam, E(x) (T* - T), is the renderer's: it needs no volume (T* from T).
 * Solved on the grid of 2^level voxel blocks (level 0: every voxel; 1: 2x2x2 blocks, upsampled
 * trilinearly) by `cycles` multigrid V(2,2) cycles (red-black Gauss-Seidel) from phi = 0.
 *   density        n floats, read as clamp(v, 0, 1) (NaN -> 0)
 *   light_kind, lx, ly, lz   as cv_shade_physical (CV_ERR_KIND, CV_ERR_LIGHT)
 *   sigma_t        in [0, CV_PHYSICAL_MAX_SIGMA]; albedo in [0, 1]; g in (-1, 1)
 *   transmittance  n floats, the light's transmittance to each voxel centre, clamp(v, 0, 1)
 *   level          0 .. CV_MS_MAX_LEVEL;  cycles  1 .. CV_MS_MAX_CYCLES (else CV_ERR_PARAM)
 *   out            CV_MS_CHANNELS n floats out, (M0, M1x, M1y, M1z) per voxel, finite, M0 >= 0
 *   stats          NULL or CV_MS_STATS doubles out: [0] power injected (sum of the source
 *                  times volume), [1] absorbed, [2] escaped through vacuum faces (of the
 *                  discrete solution), [3] levels, [4] solve cells, [5] cycles, [6] |b|,
 *                  [7 + c] |b - A phi| after cycle c (L2, solve grid)
 *   work           cv_multiscatter_work_bytes() bytes, 8-byte aligned
 * No allocation. Returns CV_OK, CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_KIND, CV_ERR_LIGHT,
 * CV_ERR_PARAM, CV_ERR_SPACING or CV_ERR_WORK. */
#define CV_MS_CHANNELS 4         /* floats per voxel of the volume: M0 and the vector M1 */
#define CV_MS_MAX_LEVEL 2
#define CV_MS_MAX_CYCLES 32
#define CV_MS_STATS (7 + CV_MS_MAX_CYCLES)
#define CV_MS_COARSEST 64        /* cells of the coarsest level, solved directly */
#define CV_MS_MAX_LEVELS 40
#define CV_MS_SIGMA_FLOOR 1.0    /* per world unit: D <= 1/3 */
#define CV_MS_BEAM_G 0.65        /* the forward beam's in-scattering phase is HG(0.65 max(g, 0)) */

/* Work bytes of cv_shade_multiscatter (0 for invalid dims or level): 36 bytes per level-0 solve
 * cell, 32 per coarser cell, plus 33 KiB and a few rows (about 41 bytes per voxel at level 0, 5 at
 * level 1, 0.7 at level 2). */
CV_API(cv_multiscatter_work_bytes)
size_t cv_multiscatter_work_bytes(int32_t nx, int32_t ny, int32_t nz, int32_t level);

CV_API(cv_shade_multiscatter)
int32_t cv_shade_multiscatter(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                              int32_t light_kind, double lx, double ly, double lz, double sigma_t,
                              double albedo, double g, const float *transmittance, int32_t level,
                              int32_t cycles, float *out, double *stats, void *work, size_t work_bytes);
/* ---- end of multiple scattering volume ------------------------------------------------------ */

#ifdef __cplusplus
}
#endif
#endif
