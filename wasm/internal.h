/* Internal helpers shared by the core's sources. Not part of the API. */
#ifndef CLOUDVIEW_INTERNAL_H
#define CLOUDVIEW_INTERNAL_H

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
    double h;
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

/* World coordinate of the centre of voxel i along an axis of n voxels of size h. */
static inline double cv_centre(int32_t i, int32_t n, double h) {
    return ((double)i + 0.5) * h - (double)n * h * 0.5;
}

static inline float cv_clamp_density(float v) {
    /* NaN fails both comparisons and becomes 0; -Inf -> 0, +Inf -> 1. */
    if (!(v > 0.0f)) return 0.0f;
    if (v > 1.0f) return 1.0f;
    return v;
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

#endif
