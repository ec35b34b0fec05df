/* What the physical model's two sweeps share (physical.c: the API and the work memory;
 * physical_sun.c: the sun; physical_point.c: point lights). Not part of the API. */
#ifndef CLOUDVIEW_PHYSICAL_H
#define CLOUDVIEW_PHYSICAL_H

#include <math.h>
#include <string.h>
#include "internal.h"

/* Voxels per slab below which a pyramid computes whole slabs instead of storing rectangles. */
#define CV_RECT_MIN_AREA 64u

/* Lateral voxels per chunk of the point-light sweep's entry tables (on the stack). */
#define CV_CHUNK 256

/* Rows of a sun along x swept together. */
#define CV_SUN_ROWS 4

/* Point light: x slabs gathered per batch (see sweep_pyramid). */
#define CV_BATCH 8

/* Transmittance below this is stored as 0: it is far below anything visible, and it keeps
 * float denormals (slow on most CPUs) out of the sweep. */
#define CV_T_MIN 1e-30

/* e^x for x <= 0: x = (64 m + j) ln2 / 64 + r, |r| <= ln2 / 128, e^x = 2^m 2^(j/64) e^r with a
 * degree-4 polynomial for e^r (relative error < 1e-13). 0 below -80 (T < CV_T_MIN anyway). */
typedef struct { double t[64]; } exp_table;

static inline void exp_table_init(exp_table *E) {
    /* 2^(j/64) = e^(j ln2 / 64) by its Taylor series (22 terms: error < 1e-17) */
    for (int j = 0; j < 64; j++) {
        const double x = (double)j * (6.93147180559945309417e-01 / 64.0);
        double p = 1.0;
        for (int m = 22; m >= 1; m--) p = 1.0 + p * x / (double)m;
        E->t[j] = p;
    }
}

static inline double exp_neg(const exp_table *E, double x) {
    if (!(x > -80.0)) return 0.0;
    const double shift = 6755399441055744.0; /* 1.5 * 2^52: adding it rounds to an integer */
    const double kd = (x * 92.332482616893656554 + shift) - shift; /* round(x * 64 / ln2) */
    /* ln2/64 split so that kd * hi is exact (|kd| < 2^13) */
    const double r = (x - kd * 0x1.62e42feep-7) - kd * 2.98158582698529328128e-12;
    const double p = 1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0))));
    const int32_t k = (int32_t)kd, j = k & 63, m = (k - j) / 64;
    const uint64_t bits = (uint64_t)(int64_t)(m + 1023) << 52;
    double scale;
    memcpy(&scale, &bits, sizeof scale);
    return E->t[j] * p * scale;
}

/* The sweep interpolates G in float (cv_lerp is the double one). */
static inline float lerpf(float a, float b, float f) { return a + (b - a) * f; }

static inline int32_t imax32(int32_t a, int32_t b) { return a > b ? a : b; }
static inline int32_t imin32(int32_t a, int32_t b) { return a < b ? a : b; }

/* Slabs gathered per batch of an x pyramid (0: none, slabs are read in place): CV_BATCH when
 * the 2 CV_BATCH gathered slabs stay within 4 bytes per voxel with the two G slabs. */
static inline uint64_t x_batch(uint64_t nx) { return 2 * CV_BATCH + 2 <= nx ? CV_BATCH : 0; }

/* The sun's sweep along the dominant axis of uw (toward the sun, world frame): T for every
 * voxel; G0, G1: two x-y planes of work (G1 NULL when nz = 1). */
void cv_physical_sun(const float *rho, int32_t nx, int32_t ny, int32_t nz, const double uw[3],
                     double sigma, const double h[3], float *T, float *G0, float *G1, const exp_table *E);

/* A point light at (lx, ly, lz) (world units): the six pyramids; work as physical.c lays it out. */
void cv_physical_point(const float *rho, int32_t nx, int32_t ny, int32_t nz, const double h[3], double sigma,
                       double lx, double ly, double lz, float *T, void *work, const exp_table *E);

#endif
