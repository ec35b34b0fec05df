/* Internal helpers shared by the core's sources. Not part of the API. */
#ifndef CLOUDVIEW_INTERNAL_H
#define CLOUDVIEW_INTERNAL_H

#include <math.h>
#include "cloudview.h"

/* The ordering key of voxel (i, j, k) is an exact integer, the sum of three per-axis terms
 * key = ax[i] + ay[j] + az[k]. Point light: a[i] = round(S * K_a (K_a - 2 L_a)), so key / S =
 * |L - K|^2 - |L|^2 (the squared distance less a constant: no cancellation however far the
 * light). Directional light: a[i] = round(S * -(K_a u_a)), key / S = -K.u. S is a power of
 * two as large as the int64 range allows, so for dyadic voxel sizes and lights the terms are
 * exact and symmetric ties stay exact ties. Integer sums are associative: the sort and the
 * upstream test, key(N) - key(K) = (ax[i'] - ax[i]) + (ay[j'] - ay[j]) + (az[k'] - az[k]),
 * can never disagree, which is what makes every valid order give bit-identical output. */
typedef struct {
    int32_t nx, ny, nz;
    uint32_t n, nxy;
    double inv_nx, inv_nxy; /* 1/nx, 1/(nx*ny) for cv_decode */
    double h[3]; /* world voxel sizes (cv_voxel_sizes) */
    const int64_t *ax, *ay, *az;
    int64_t kmin, kmax;
    /* Slab order only: slab index = (key - kmin) / width, clamped to [0, nslabs). */
    int64_t width;
    uint32_t nslabs;
} cv_keys;

static inline int64_t cv_key(const cv_keys *t, int32_t i, int32_t j, int32_t k) {
    return t->ax[i] + t->ay[j] + t->az[k];
}

static inline uint32_t cv_slab_of_key(const cv_keys *t, int64_t key) {
    int64_t s = (key - t->kmin) / t->width;
    return s < 0 ? 0u : (uint64_t)s < t->nslabs ? (uint32_t)s : t->nslabs - 1;
}

/* idx / d for idx < 2^32 by a floating-point reciprocal and one correction step (an integer
 * division per voxel is several times slower, and the sweep decodes every voxel). */
static inline uint32_t cv_div(uint32_t idx, uint32_t d, double inv_d) {
    uint32_t q = (uint32_t)((double)idx * inv_d);
    if ((uint64_t)q * d > idx) q--;
    else if ((uint64_t)(q + 1) * d <= idx) q++;
    return q;
}

static inline void cv_decode(const cv_keys *t, uint32_t idx, int32_t *i, int32_t *j, int32_t *k) {
    uint32_t kk = cv_div(idx, t->nxy, t->inv_nxy);
    uint32_t r = idx - kk * t->nxy;
    uint32_t jj = cv_div(r, (uint32_t)t->nx, t->inv_nx);
    *i = (int32_t)(r - jj * (uint32_t)t->nx);
    *j = (int32_t)jj;
    *k = (int32_t)kk;
}

/* Largest ratio between the spacing of two axes (beyond it the thin axis has no voxel volume
 * left to shade: 1e6 is a 10 km forecast cell over a 1 cm level). */
#define CV_SPACING_MAX_RATIO 1e6

/* World voxel sizes h[3] from the caller's relative spacing (NULL: cubic voxels): the box's
 * longest side is 2. CV_ERR_SPACING when a spacing is not finite and > 0 or the ratio between
 * two axes exceeds CV_SPACING_MAX_RATIO. */
static inline int32_t cv_voxel_sizes(int32_t nx, int32_t ny, int32_t nz, const double *spacing, double h[3]) {
    const double s[3] = {spacing ? spacing[0] : 1.0, spacing ? spacing[1] : 1.0, spacing ? spacing[2] : 1.0};
    double smin = s[0], smax = s[0];
    for (int a = 0; a < 3; a++) {
        if (!(s[a] > 0.0 && s[a] <= 1e300)) return CV_ERR_SPACING;
        if (s[a] < smin) smin = s[a];
        if (s[a] > smax) smax = s[a];
    }
    if (smax > smin * CV_SPACING_MAX_RATIO) return CV_ERR_SPACING;
    /* Relative to the smallest, so n * s cannot overflow. */
    const double r[3] = {s[0] / smin, s[1] / smin, s[2] / smin};
    const double len[3] = {(double)nx * r[0], (double)ny * r[1], (double)nz * r[2]};
    const double lmax = len[0] > len[1] ? (len[0] > len[2] ? len[0] : len[2]) : (len[1] > len[2] ? len[1] : len[2]);
    /* Cubic voxels (r = 1) give exactly 2 / max(n). */
    for (int a = 0; a < 3; a++) h[a] = 2.0 * r[a] / lmax;
    return CV_OK;
}

/* Geometric mean of the three voxel sizes: the one length a per-voxel constant refers to
 * (the thesis opacity exponent, thesis-physical's one-voxel Beer-Lambert). */
static inline double cv_mean_voxel(const double h[3]) {
    return h[0] == h[1] && h[1] == h[2] ? h[0] : cbrt(h[0] * h[1] * h[2]);
}

/* The length of one voxel along direction w: 1 / |(w_a / h_a)| for unit w, the step that
 * advances one voxel in the voxel-index metric. Exactly h for cubic voxels (any w); the mean
 * voxel for w = 0. Per-voxel opacities (the thesis alpha, thesis-physical's Beer-Lambert over
 * one voxel) refer to this length. */
static inline double cv_chord(const double h[3], double wx, double wy, double wz) {
    if (h[0] == h[1] && h[1] == h[2]) return h[0];
    const double mx = fmax(fabs(wx), fmax(fabs(wy), fabs(wz)));
    if (!(mx > 0.0) || !isfinite(mx)) return cv_mean_voxel(h);
    wx /= mx; wy /= mx; wz /= mx;
    const double qx = wx / h[0], qy = wy / h[1], qz = wz / h[2];
    return sqrt(wx * wx + wy * wy + wz * wz) / sqrt(qx * qx + qy * qy + qz * qz);
}

/* World coordinate of the centre of voxel i along an axis of n voxels of size h. */
static inline double cv_centre(int32_t i, int32_t n, double h) {
    return ((double)i + 0.5) * h - (double)n * h * 0.5;
}

/* ---- Density: the one clamp and the one trilinear sampler ---------------------------------
 * Every model and renderer reads a voxel as clamp(v, 0, 1): NaN and -Inf -> 0, +Inf -> 1
 * (cv_sanitize's rule, without counting). Done on the bits, without branches (a data-dependent
 * branch per voxel mispredicts at every cloud edge): negatives (and -0, -NaN) -> +0, +NaN -> 0,
 * above 1 (and +Inf) -> 1. */
static inline float cv_clamp_density(float v) {
    union { float f; int32_t i; } u;
    u.f = v;
    int32_t b = u.i;
    b = b < 0 ? 0 : b;
    b = b > 0x7f800000 ? 0 : b;
    b = b > 0x3f800000 ? 0x3f800000 : b;
    u.i = b;
    return u.f;
}

static inline double cv_lerp(double a, double b, double f) { return a + (b - a) * f; }

/* Texel coordinate u (voxel centre i at u = i) along an axis of n voxels, clamp-to-edge (GL
 * CLAMP_TO_EDGE; NaN -> 0): base voxel *i0, step *di (1, or 0 at the last voxel) to the second
 * texel, fraction *f in [0, 1). */
static inline void cv_texel(double u, int32_t n, int32_t *i0, int32_t *di, double *f) {
    const double hi = (double)(n - 1);
    u = u > 0.0 ? (u < hi ? u : hi) : 0.0;
    int32_t b = (int32_t)u;
    if (b > n - 1) b = n - 1;
    *i0 = b;
    *di = b < n - 1 ? 1 : 0;
    *f = u - (double)b;
}

/* Trilinear clamp(rho, 0, 1) from the base voxel p0, with strides ox, oy, oz to the second texel
 * along x, y, z (0 at a clamped edge) and fractions fx, fy, fz: x first, then y, then z (every
 * caller's order, so all give the same bits). */
static inline double cv_trilinear(const float *p0, uint32_t ox, uint32_t oy, uint32_t oz,
                                  double fx, double fy, double fz) {
    const float *p1 = p0 + oz;
    const double c00 = cv_lerp(cv_clamp_density(p0[0]), cv_clamp_density(p0[ox]), fx);
    const double c10 = cv_lerp(cv_clamp_density(p0[oy]), cv_clamp_density(p0[oy + ox]), fx);
    const double c01 = cv_lerp(cv_clamp_density(p1[0]), cv_clamp_density(p1[ox]), fx);
    const double c11 = cv_lerp(cv_clamp_density(p1[oy]), cv_clamp_density(p1[oy + ox]), fx);
    return cv_lerp(cv_lerp(c00, c10, fy), cv_lerp(c01, c11, fy), fz);
}

/* Orders (orders.c). Each fills order[0..n) with voxel indices such that every voxel comes
 * after all voxels with a strictly smaller key (quick, radix) or slab (slab). */
void cv_order_quick(const cv_keys *t, uint32_t *order, uint32_t *key_hi, uint32_t *key_lo);
void cv_order_radix(const cv_keys *t, uint32_t *order, uint32_t *qkey, uint32_t *tmp, uint32_t *hist);
void cv_order_slab(const cv_keys *t, uint32_t *order, uint32_t *counts);

#define CV_RADIX_BITS 11
#define CV_RADIX_BUCKETS (1u << CV_RADIX_BITS)
/* From this many voxels on, radix sorts 24-bit keys in two 12-bit passes. */
#define CV_RADIX_LARGE (1u << 20)

/* Entries of the counts table in the work buffer: radix histograms or slab counts. */
static inline uint64_t cv_count_entries(uint32_t n, uint64_t axes) {
    uint64_t radix = n >= CV_RADIX_LARGE ? 2u * 4096u : 3u * CV_RADIX_BUCKETS;
    return axes + 2 > radix ? axes + 2 : radix;
}

/* ---- The light (medium.c): the one constructor and validator ------------------------------
 * Every function that takes a light (the models' light_kind, lx, ly, lz; the medium array's
 * kind and xyz) builds it with cv_light_make: the kind (else CV_ERR_KIND), finite coordinates
 * (else CV_ERR_LIGHT), a point light within the caller's coordinate bound, a sun direction not
 * zero, normalised (else CV_ERR_LIGHT). The bounds, by what the caller computes with a point
 * light's position:
 *   CV_LIGHT_MAX_COORD (1e150): the shading models (thesis, thesis-physical, physical,
 *     multiscatter) square coordinates and distances (thesis's keys K (K - 2L), the sweeps'
 *     |L - K|^2 in voxel units, up to (1e150 / h)^2 h^2 ~ 1e300): beyond it they overflow, and
 *     such a light is a sun anyway.
 *   CV_RENDER_MAX_COORD (1e9): the renderers' medium array (cv_render_physical[_sky],
 *     cv_render_pathtrace), the bound of their eye and target (see below).
 *   CV_LIGHT_ANY_COORD (no bound): the exact model works along unit vectors rescaled by their
 *     largest component, so any finite position is shaded (1e300 matches the sun, tested).
 * Three bounds, not one, in this one place: each is what its functions document in cloudview.h
 * and their tests pin; one bound for all would change what some of them accept (the renderers
 * would take lights up to 1e150, or the exact model refuse those beyond it). */
#define CV_LIGHT_MAX_COORD 1e150
#define CV_LIGHT_ANY_COORD INFINITY
#define CV_RENDER_MAX_COORD 1e9   /* |eye|, |target|, |point light| bound: keeps t_m / ds far below 2^53 */

typedef struct {
    int32_t kind;   /* CV_LIGHT_POINT or CV_LIGHT_DIRECTIONAL */
    double xyz[3];  /* point: the position (world units); sun: the unit vector toward the light */
} cv_light_t;

/* CV_OK, CV_ERR_KIND or CV_ERR_LIGHT (checked in that order); *out is written on CV_OK only. A
 * sun's (x, y, z) is rescaled by its largest |component| first (no overflow or underflow for
 * huge or tiny vectors), then divided by its length. */
int32_t cv_light_make(int32_t kind, double x, double y, double z, double max_coord, cv_light_t *out);

/* ---- The view and medium arrays, decoded (medium.c; used by render.c and pathtrace.c) ----
 * One validation for every function that takes CV_VIEW_DOUBLES / CV_MEDIUM_DOUBLES arrays, so
 * they accept the same values and build the same camera bit for bit. */
#define CV_MEDIUM_MAX_VALUE 1e30  /* E, I and A bound: keeps every product finite */

typedef struct {
    double eye[3], f[3], r[3], v[3]; /* eye and the camera basis F, R = F x up, V = R x F (unit) */
    double tan_half;                 /* tan(fov / 2) */
    double slices, jitter;           /* view[10], view[11] (validated) */
    double col[3], bg[3];            /* light colour * intensity, background */
} cv_view_t;

/* CV_OK or CV_ERR_VIEW (the checks documented with CV_VIEW_DOUBLES). */
int32_t cv_parse_view(const double *view, cv_view_t *out);

typedef struct {
    int point;                 /* 1: point light at pos; 0: sun, light travels along travel */
    double pos[3], travel[3];  /* travel = -u (unit) for a sun, 0 for a point light */
    double sigma_t, albedo, g, power, a, b, c, ambient, ao;
    int32_t ms, octaves;       /* as given (ms 0 or 1; octaves 1..CV_MEDIUM_MAX_OCTAVES) */
} cv_medium_t;

/* CV_OK, CV_ERR_KIND, CV_ERR_LIGHT or CV_ERR_MEDIUM (the checks documented with
 * CV_MEDIUM_DOUBLES). */
int32_t cv_parse_medium(const double *medium, cv_medium_t *out);

#endif
