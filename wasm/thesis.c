/* The thesis self-shadowing model (Walkington 2004, section 4.2 and Appendix A).
 *
 * For each voxel K, in an order where every upstream voxel comes first:
 *   alpha_avg_K   = mean of alpha_accum_N over upstream neighbours N, or 1 if there are none
 *   alpha_accum_K = (1 - c * alpha_K) * alpha_avg_K                     (eq. 3)
 *   I_K           = (1 - exp(-alpha_avg_K * rho'_K)) * (1 + B_K)         (eq. 1)
 * with alpha_K = rho_K, rho'_K = kappa * rho_K (kappa = 1), c = 3/8 (1 - sqrt(pi)/2).
 * Upstream neighbours: the in-grid members of the 26-neighbourhood with a strictly smaller key
 * (see internal.h), or for the slab order a strictly earlier slab.
 */
#include <math.h>
#include "internal.h"

#define CV_SQRT_PI_HALF 0.88622692545275801365
#define CV_TAN_20_DEG 0.36397023426620236135
#define CV_SQRT_3 1.73205080756887729353

double cv_thesis_constant(void) { return 0.375 * (1.0 - CV_SQRT_PI_HALF); }

/* The light (cv_light_make, with the shading models' bound) and |L|: a point light's distance
 * from the grid centre, 1 for a sun. */
typedef struct {
    cv_light_t l;
    double lnorm;
} light_t;

/* eq. 2 with a clamp: B = |d| tan(min(1.5 theta, 60 deg)). theta is the angle between L and
 * d = L - K. tan(1.5 theta) is evaluated from the half angle, u = tan(theta / 2) =
 * |L x d| / (|L||d| + L.d) (stable for all theta), and tan(3x) = (3u - u^3) / (1 - 3u^2),
 * whose denominator stays above 0.6 up to the clamp at theta / 2 = 20 deg. */
static inline double blur(const light_t *L, double kx, double ky, double kz) {
    const double lx = L->l.xyz[0], ly = L->l.xyz[1], lz = L->l.xyz[2];
    if (L->l.kind == CV_LIGHT_DIRECTIONAL) {
        /* The limit of eq. 2 for a light at infinity: 1.5 times the distance from the axis. */
        double p = kx * lx + ky * ly + kz * lz;
        double ex = kx - p * lx, ey = ky - p * ly, ez = kz - p * lz;
        return 1.5 * sqrt(ex * ex + ey * ey + ez * ez);
    }
    double dx = lx - kx, dy = ly - ky, dz = lz - kz;
    double dn = sqrt(dx * dx + dy * dy + dz * dz);
    if (dn == 0.0) return 0.0;
    /* L x d = K x L exactly (L x L = 0); K x L avoids cancelling two huge products. */
    double cx = ky * lz - kz * ly, cy = kz * lx - kx * lz, cz = kx * ly - ky * lx;
    double s = sqrt(cx * cx + cy * cy + cz * cz);
    double den = L->lnorm * dn + (lx * dx + ly * dy + lz * dz);
    double t;
    if (s > CV_TAN_20_DEG * den) {
        t = CV_SQRT_3;
    } else if (den > 0.0) {
        double u = s / den;
        t = (3.0 * u - u * u * u) / (1.0 - 3.0 * u * u);
    } else {
        t = 0.0; /* L = 0: theta = atan2(0, 0) = 0 */
    }
    return dn * t;
}

static int32_t make_light(int32_t kind, double x, double y, double z, light_t *L) {
    const int32_t err = cv_light_make(kind, x, y, z, CV_LIGHT_MAX_COORD, &L->l);
    if (err) return err;
    L->lnorm = kind == CV_LIGHT_POINT ? sqrt(x * x + y * y + z * z) : 1.0;
    return CV_OK;
}

double cv_thesis_blur(int32_t light_kind, double lx, double ly, double lz,
                      double kx, double ky, double kz) {
    light_t L;
    if (make_light(light_kind, lx, ly, lz, &L) != CV_OK) return NAN;
    return blur(&L, kx, ky, kz);
}

static inline size_t align8(size_t x) { return (x + 7u) & ~(size_t)7u; }

static uint64_t work_bytes_u64(int32_t nx, int32_t ny, int32_t nz) {
    uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return 0;
    uint64_t axes = (uint64_t)nx + (uint64_t)ny + (uint64_t)nz;
    uint64_t counts = cv_count_entries(n, axes);
    return ((4 * (uint64_t)n + 7) & ~(uint64_t)7) + 8 * axes + 4 * counts;
}

size_t cv_thesis_work_bytes(int32_t nx, int32_t ny, int32_t nz) {
    uint64_t b = work_bytes_u64(nx, ny, nz);
    return b > (uint64_t)SIZE_MAX ? 0 : (size_t)b;
}

/* Per-axis key terms in double: K_a (K_a - 2 l) for a point light, -(K_a l) for a direction. */
static double axis_term(int32_t i, int32_t n, double h, double l, int32_t kind) {
    double k = cv_centre(i, n, h);
    return kind == CV_LIGHT_POINT ? k * (k - 2.0 * l) : -(k * l);
}

static double axis_max_abs(int32_t n, double h, double l, int32_t kind) {
    double m = 0.0;
    for (int32_t i = 0; i < n; i++) m = fmax(m, fabs(axis_term(i, n, h, l, kind)));
    return m;
}

/* The fixed-point scale: the largest power of two with 3 * max|term| * S <= 2^60, so a key
 * (three terms) and any neighbour difference (two keys) stay far inside int64. */
static double key_scale(double max_abs) {
    if (!(max_abs > 0.0)) return 1.0;
    int e;
    frexp(ldexp(1.0, 60) / (3.0 * max_abs), &e);
    return ldexp(1.0, e - 1);
}

static void fill_axis(int64_t *a, int32_t n, double h, double l, int32_t kind, double scale) {
    for (int32_t i = 0; i < n; i++) a[i] = (int64_t)rint(axis_term(i, n, h, l, kind) * scale);
}

static void axis_range(const int64_t *a, int32_t n, int64_t *lo, int64_t *hi) {
    int64_t mn = a[0], mx = a[0];
    for (int32_t i = 1; i < n; i++) {
        if (a[i] < mn) mn = a[i];
        if (a[i] > mx) mx = a[i];
    }
    *lo += mn;
    *hi += mx;
}

/* Fills ax, ay, az and the key range for light direction/position (lx, ly, lz). */
static void fill_keys(cv_keys *t, int64_t *ax, int64_t *ay, int64_t *az, double lx, double ly,
                      double lz, int32_t kind, double *scale_out) {
    double m = fmax(axis_max_abs(t->nx, t->h[0], lx, kind),
                    fmax(axis_max_abs(t->ny, t->h[1], ly, kind), axis_max_abs(t->nz, t->h[2], lz, kind)));
    double scale = key_scale(m);
    fill_axis(ax, t->nx, t->h[0], lx, kind, scale);
    fill_axis(ay, t->ny, t->h[1], ly, kind, scale);
    fill_axis(az, t->nz, t->h[2], lz, kind, scale);
    t->ax = ax; t->ay = ay; t->az = az;
    t->kmin = 0; t->kmax = 0;
    axis_range(ax, t->nx, &t->kmin, &t->kmax);
    axis_range(ay, t->ny, &t->kmin, &t->kmax);
    axis_range(az, t->nz, &t->kmin, &t->kmax);
    *scale_out = scale;
}

/* The two variants of the scheme: the 2004 constants (cv_shade_thesis) and thesis-physical
 * (cv_shade_thesis_physical, with its sigma_t). */
typedef enum { THESIS_2004, THESIS_PHYSICAL } thesis_variant;

/* Beyond the grid's faces: a key difference so large that no neighbour there is upstream. */
#define CV_OUTSIDE ((int64_t)1 << 61)

#define CV_BIT(di, dj, dk) ((uint32_t)(dab[di][dj] + dc[dk] < threshold) << ((di) + 3 * (dj) + 9 * (dk)))
#define CV_ROW_BITS(dj, dk) (CV_BIT(0, dj, dk) | CV_BIT(1, dj, dk) | CV_BIT(2, dj, dk))
#define CV_PLANE_BITS(dk) (CV_ROW_BITS(0, dk) | CV_ROW_BITS(1, dk) | CV_ROW_BITS(2, dk))

/* Visits voxels in `order`; writes alpha_accum into accum[] and alpha_avg into avg_out[].
 * Neighbour N is upstream of K when key(N) - key(K) < threshold: 0 for the exact orders, the
 * start of K's slab (relative to key(K)) for the slab order. The 27 tests make a bit mask
 * without branches (past a face the difference is CV_OUTSIDE, so only neighbours inside the
 * grid can be upstream, and the centre's difference 0 never is); the upstream values are then
 * summed in increasing offset order, so every valid order gives bit-identical results. */
static void sweep(const cv_keys *t, int slab_mode, thesis_variant variant, double sigma_t_h,
                  const float *density, const uint32_t *order, float *accum, float *avg_out) {
    /* eq. 3's attenuation (1 - c alpha_K); thesis-physical: c = 1 and
     * alpha_K = 1 - exp(-sigma_t rho_K h), i.e. Beer-Lambert over one voxel (sigma_t_h =
     * sigma_t h; unused by THESIS_2004). */
    const double c = cv_thesis_constant();
    const int32_t nx = t->nx, ny = t->ny, nz = t->nz, sz = (int32_t)t->nxy;
    int32_t offset[27];
    for (int dk = 0; dk < 3; dk++)
        for (int dj = 0; dj < 3; dj++)
            for (int di = 0; di < 3; di++) offset[di + 3 * dj + 9 * dk] = (di - 1) + (dj - 1) * nx + (dk - 1) * sz;
    for (uint32_t m = 0; m < t->n; m++) {
        const uint32_t idx = order[m];
        int32_t i, j, k;
        cv_decode(t, idx, &i, &j, &k);
        const int64_t ka = t->ax[i], kb = t->ay[j], kc = t->az[k];
        const int64_t da[3] = {i > 0 ? t->ax[i - 1] - ka : CV_OUTSIDE, 0, i < nx - 1 ? t->ax[i + 1] - ka : CV_OUTSIDE};
        const int64_t db[3] = {j > 0 ? t->ay[j - 1] - kb : CV_OUTSIDE, 0, j < ny - 1 ? t->ay[j + 1] - kb : CV_OUTSIDE};
        const int64_t dc[3] = {k > 0 ? t->az[k - 1] - kc : CV_OUTSIDE, 0, k < nz - 1 ? t->az[k + 1] - kc : CV_OUTSIDE};
        int64_t dab[3][3];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) dab[a][b] = da[a] + db[b];
        int64_t threshold = 0;
        if (slab_mode) {
            const int64_t key = ka + kb + kc;
            threshold = t->kmin + (int64_t)cv_slab_of_key(t, key) * t->width - key;
        }
        uint32_t mask = CV_PLANE_BITS(0) | CV_PLANE_BITS(1) | CV_PLANE_BITS(2);
        const uint32_t cnt = (uint32_t)__builtin_popcount(mask);
        const float *p = accum + idx;
        double sum = 0.0;
        while (mask) {
            sum += (double)p[offset[__builtin_ctz(mask)]];
            mask &= mask - 1;
        }
        const double avg = cnt ? sum / (double)cnt : 1.0;
        const double alpha = (double)cv_clamp_density(density[idx]);
        const double keep = variant == THESIS_2004 ? 1.0 - c * alpha : (alpha > 0.0 ? exp(-sigma_t_h * alpha) : 1.0);
        accum[idx] = (float)(keep * avg);
        avg_out[idx] = (float)avg;
    }
}
#undef CV_PLANE_BITS
#undef CV_ROW_BITS
#undef CV_BIT

/* Both thesis variants (sigma_t: thesis-physical's, unused by THESIS_2004). */
static int32_t shade_thesis(const float *density, int32_t nx, int32_t ny, int32_t nz,
                            const double *spacing, int32_t light_kind, double lx, double ly, double lz,
                            thesis_variant variant, double sigma_t, int32_t order, float *transmittance,
                            float *intensity, void *work, size_t work_bytes) {
    const uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return CV_ERR_DIMS;
    if (!density || !transmittance || !intensity || !work) return CV_ERR_NULL;
    if (order != CV_ORDER_QUICK && order != CV_ORDER_RADIX && order != CV_ORDER_SLAB) return CV_ERR_ORDER;
    if ((uint64_t)work_bytes < work_bytes_u64(nx, ny, nz)) return CV_ERR_WORK;
    light_t L;
    int32_t err = make_light(light_kind, lx, ly, lz, &L);
    if (err) return err;
    double hs[3];
    if ((err = cv_voxel_sizes(nx, ny, nz, spacing, hs)) != CV_OK) return err;

    /* Work layout: order[n] | ax[nx] ay[ny] az[nz] (int64) | counts[] */
    uint32_t *ord = (uint32_t *)work;
    int64_t *ax = (int64_t *)((char *)work + align8(4 * (size_t)n));
    int64_t *ay = ax + nx, *az = ay + ny;
    uint32_t *counts = (uint32_t *)(az + nz);

    cv_keys t = {0};
    t.nx = nx; t.ny = ny; t.nz = nz; t.n = n; t.nxy = (uint32_t)nx * (uint32_t)ny;
    t.inv_nx = 1.0 / (double)nx;
    t.inv_nxy = 1.0 / (double)t.nxy;
    t.h[0] = hs[0]; t.h[1] = hs[1]; t.h[2] = hs[2];
    const double hmin = fmin(hs[0], fmin(hs[1], hs[2]));

    double scale;
    if (order == CV_ORDER_SLAB) {
        /* Planes perpendicular to the direction toward the light (from the grid centre for a
         * point light; +z when the light sits exactly at the centre), one voxel thick. */
        double wx = L.l.xyz[0], wy = L.l.xyz[1], wz = L.l.xyz[2];
        if (light_kind == CV_LIGHT_POINT) {
            if (L.lnorm > 0.0) { wx /= L.lnorm; wy /= L.lnorm; wz /= L.lnorm; }
            else { wx = 0.0; wy = 0.0; wz = 1.0; }
        }
        fill_keys(&t, ax, ay, az, wx, wy, wz, CV_LIGHT_DIRECTIONAL, &scale);
        /* One (smallest) voxel thick, a hair less: each per-axis term carries the rounding of
         * a double near 2^60 (up to ~2^-53 relative), so voxels one spacing apart along an
         * axis-aligned light must stay more than one width apart to land in different slabs. */
        t.width = (int64_t)(hmin * scale * (1.0 - 1e-9));
        if (t.width < 1) t.width = 1;
        uint64_t ns = (uint64_t)((t.kmax - t.kmin) / t.width) + 1;
        uint64_t cap = (uint64_t)nx + (uint64_t)ny + (uint64_t)nz + 2;
        t.nslabs = (uint32_t)(ns < cap ? ns : cap);
        cv_order_slab(&t, ord, counts);
    } else {
        fill_keys(&t, ax, ay, az, L.l.xyz[0], L.l.xyz[1], L.l.xyz[2], light_kind, &scale);
        /* The output buffers are free until the sweep: they hold the sort's scratch. */
        if (order == CV_ORDER_QUICK)
            cv_order_quick(&t, ord, (uint32_t *)transmittance, (uint32_t *)intensity);
        else
            cv_order_radix(&t, ord, (uint32_t *)transmittance, (uint32_t *)intensity, counts);
    }

    /* accum lives in transmittance[], alpha_avg in intensity[] until the final pass. */
    /* thesis-physical: Beer-Lambert over one voxel along the light (from the grid centre for a
     * point light): h for cubic voxels. */
    const double sigma_t_h = variant == THESIS_PHYSICAL ? sigma_t * cv_chord(hs, L.l.xyz[0], L.l.xyz[1], L.l.xyz[2]) : 0.0;
    sweep(&t, order == CV_ORDER_SLAB, variant, sigma_t_h, density, ord, transmittance, intensity);

    uint32_t idx = 0;
    for (int32_t k = 0; k < nz; k++) {
        const double kz = cv_centre(k, nz, hs[2]);
        for (int32_t j = 0; j < ny; j++) {
            const double ky = cv_centre(j, ny, hs[1]);
            for (int32_t i = 0; i < nx; i++, idx++) {
                const float avg = intensity[idx];
                const double rho = (double)cv_clamp_density(density[idx]);
                transmittance[idx] = avg;
                intensity[idx] = rho > 0.0
                    ? (float)(-expm1(-(double)avg * rho) * (1.0 + blur(&L, cv_centre(i, nx, hs[0]), ky, kz)))
                    : 0.0f;
            }
        }
    }
    return CV_OK;
}

int32_t cv_shade_thesis(const float *density, int32_t nx, int32_t ny, int32_t nz,
                        const double *spacing, int32_t light_kind, double lx, double ly, double lz, int32_t order,
                        float *transmittance, float *intensity, void *work, size_t work_bytes) {
    return shade_thesis(density, nx, ny, nz, spacing, light_kind, lx, ly, lz, THESIS_2004, 0.0, order,
                        transmittance, intensity, work, work_bytes);
}

int32_t cv_shade_thesis_physical(const float *density, int32_t nx, int32_t ny, int32_t nz,
                                 const double *spacing, int32_t light_kind, double lx, double ly, double lz,
                                 double sigma_t, int32_t order, float *transmittance,
                                 float *intensity, void *work, size_t work_bytes) {
    if (!(sigma_t >= 0.0 && sigma_t <= 1e6)) return CV_ERR_PARAM;
    return shade_thesis(density, nx, ny, nz, spacing, light_kind, lx, ly, lz, THESIS_PHYSICAL, sigma_t, order,
                        transmittance, intensity, work, work_bytes);
}
