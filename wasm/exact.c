/* The exact reference transmittance (see cloudview.h, "Exact reference transmittance").
 *
 * T_K = exp(-sigma_t * integral of rho ds) along the segment from the voxel centre K to the
 * light, rho trilinear between voxel centres with clamp-to-edge inside the box, 0 outside.
 *
 * Everything is done in voxel units: a point's voxel coordinate is q_a = (x_a + e_a) / h_a, so
 * the box is [0, n] per axis, voxel centre K is exactly (i + 0.5, j + 0.5, k + 0.5), and the
 * trilinear texel coordinate is u = q - 0.5. The ray is q(tau) = K + tau d with d a unit vector
 * in voxel units (d_a proportional to the world direction's component over h_a); a voxel-unit
 * length tau is the world length tau * |(h_a d_a)| along that ray (tau * h for cubic voxels).
 *
 * Marching: steps [m s, min((m + 1) s, tau_end)], s = step_h, rho at each step's midpoint,
 * tau_end = min(box exit, |L - K| / h) (the box exit for a sun). The steps are fixed by m alone,
 * so skipping never moves a sample: with bricks, a sample whose trilinear base voxel lies in an
 * empty brick makes the march jump over every later sample that is still inside that brick's
 * region (computed exit, less a small margin for rounding). Those samples are exactly 0 (see
 * bricks.c), so the skipped and unskipped sums are the same numbers added to the same zeros.
 */
#include <math.h>
#include "internal.h"

/* Direction components below this are treated as 0 (their reciprocal would overflow). Over
 * a ray of at most ~1e10 voxels they would move the sample by less than 1e-190 voxels. */
#define CV_EXACT_TINY 1e-200

typedef struct {
    const float *rho;
    const uint8_t *bricks; /* NULL: no skipping */
    int32_t n[3];
    double nd[3];          /* n as double: the box is [0, n] in voxel units */
    uint32_t nx, nxy;      /* index strides */
    uint32_t bnx, bnxy;    /* brick index strides */
    double step;           /* step_h, in voxels */
} exact_t;

/* Texel coordinate u (already clamped to the box, [-0.5, n - 0.5]) -> clamped base index,
 * stride to the second texel (0 at the edges: clamp-to-edge) and fraction. u + 1 > 0, so the
 * cast floors. Not cv_texel (internal.h): this one keeps the fraction of the unclamped floor,
 * and its base voxel is the one the brick skipping is proved for; the value it samples through
 * cv_trilinear is the same clamp-to-edge field (up to the rounding of u + 1 near u = 0). */
static inline void texel(double u, int32_t n, int32_t *i0, int32_t *di, double *f) {
    int32_t fl = (int32_t)(u + 1.0) - 1;
    *f = u - (double)fl;
    int32_t a = fl < 0 ? 0 : fl > n - 1 ? n - 1 : fl;
    int32_t b = fl + 1 > n - 1 ? n - 1 : fl + 1;
    *i0 = a;
    *di = b - a;
}

static inline double clampu(double u, double hi) { return u < -0.5 ? -0.5 : u > hi ? hi : u; }


/* Exit distance from texel coordinate u along d (inv = 1/d) of the region whose samples have
 * their trilinear base voxel in brick b: per axis u in [8 b, 8 b + 8], unbounded below for
 * b = 0 (clamp-to-edge; the box exit ends the ray there anyway). */
static inline double brick_exit(double u, double d, double inv, int32_t b) {
    if (d > 0.0) return ((double)(CV_BRICK * b) + CV_BRICK - u) * inv;
    if (d < 0.0 && b > 0) return ((double)(CV_BRICK * b) - u) * inv;
    return INFINITY;
}

static inline double dmin(double a, double b) { return a < b ? a : b; }

/* Fast-path texel: u in [0, n - 1] (up to rounding), n >= 2: base index in [0, n - 2] (the cast
 * truncates, which is floor for u > -1), second texel at +1, fraction u - base. */
static inline int32_t texel_in(double u, int32_t n, double *f) {
    int32_t a = (int32_t)u;
    if (a > n - 2) a = n - 2;
    *f = u - (double)a;
    return a;
}

/* Integral of rho d tau (voxel units) from o (voxel coordinates) along d, tau in [0, tend]. */
static double optical_depth(const exact_t *X, const double o[3], const double d[3],
                            const double inv[3], double tend) {
    const float *rho = X->rho;
    const uint8_t *bricks = X->bricks;
    const double st = X->step;
    const int32_t nx = X->n[0], ny = X->n[1], nz = X->n[2];
    const uint32_t sy = X->nx, sz = X->nxy, bsy = X->bnx, bsz = X->bnxy;
    /* Texel coordinates u = q - 0.5: K sits at the integers (i, j, k); the box is
     * [-0.5, n - 0.5], where clampu keeps the general path. */
    const double ux0 = o[0] - 0.5, uy0 = o[1] - 0.5, uz0 = o[2] - 0.5;
    const double dx = d[0], dy = d[1], dz = d[2];
    const double hx = X->nd[0] - 0.5, hy = X->nd[1] - 0.5, hz = X->nd[2] - 0.5;
    /* Up to tfast every u lies in [0, n - 1]: no clamp-to-edge, fixed strides (needs n >= 2
     * on every axis). Both paths give the same trilinear value there (up to rounding at
     * u = n - 1); which one a sample takes depends on its tm alone, so skipping cannot
     * change it. */
    double tfast = -1.0;
    if (nx > 1 && ny > 1 && nz > 1) {
        tfast = INFINITY;
        if (dx > 0.0) tfast = dmin(tfast, ((double)(nx - 1) - ux0) * inv[0]);
        if (dx < 0.0) tfast = dmin(tfast, -ux0 * inv[0]);
        if (dy > 0.0) tfast = dmin(tfast, ((double)(ny - 1) - uy0) * inv[1]);
        if (dy < 0.0) tfast = dmin(tfast, -uy0 * inv[1]);
        if (dz > 0.0) tfast = dmin(tfast, ((double)(nz - 1) - uz0) * inv[2]);
        if (dz < 0.0) tfast = dmin(tfast, -uz0 * inv[2]);
    }
    /* Samples within this of a computed brick exit are never skipped (rounding of u and of the
     * exit is ~1e-16 times these magnitudes). */
    const double margin = 1e-9 * (4.0 + tend + hx + hy + hz);
    double sum = 0.0, m = 0.0, tnext = -1.0;
    int32_t i0, j0, k0;
    uint32_t ox, oy, oz;
    double fx, fy, fz, ux, uy, uz;
/* The texel of the sample at tm: base voxel, strides to the second texels, fractions. */
#define CV_LOCATE(tm)                                                                        \
    ux = ux0 + (tm) * dx; uy = uy0 + (tm) * dy; uz = uz0 + (tm) * dz;                        \
    if ((tm) <= tfast) {                                                                     \
        i0 = texel_in(ux, nx, &fx); j0 = texel_in(uy, ny, &fy); k0 = texel_in(uz, nz, &fz);  \
        ox = 1; oy = sy; oz = sz;                                                            \
    } else {                                                                                 \
        int32_t di, dj, dk;                                                                  \
        texel(clampu(ux, hx), nx, &i0, &di, &fx);                                            \
        texel(clampu(uy, hy), ny, &j0, &dj, &fy);                                            \
        texel(clampu(uz, hz), nz, &k0, &dk, &fz);                                            \
        ox = (uint32_t)di; oy = (uint32_t)dj * sy; oz = (uint32_t)dk * sz;                   \
    }
    /* Full steps [m s, (m + 1) s], midpoint (m + 1/2) s; their sum is scaled by s at the end. */
    for (;;) {
        if ((m + 1.0) * st > tend) break;
        const double tm = (m + 0.5) * st;
        CV_LOCATE(tm)
        if (bricks && tm >= tnext) {
            const int32_t bx = i0 / CV_BRICK, by = j0 / CV_BRICK, bz = k0 / CV_BRICK;
            const double ex = brick_exit(ux, dx, inv[0], bx);
            const double ey = brick_exit(uy, dy, inv[1], by);
            const double ez = brick_exit(uz, dz, inv[2], bz);
            const double exit = tm + dmin(ex, dmin(ey, ez));
            if (!bricks[(uint32_t)bx + bsy * (uint32_t)by + bsz * (uint32_t)bz]) {
                const double lim = exit - margin;
                if (lim >= tend) return sum * st; /* the rest of the ray is in this empty brick */
                /* Skip to after the last step whose midpoint is <= lim: all the skipped
                 * midpoints lie in [tm, lim], inside the brick (a shortened last step's
                 * midpoint is earlier still). */
                const double last = floor(lim / st - 0.5);
                m = (last > m ? last : m) + 1.0;
                continue;
            }
            tnext = exit;
        }
        sum += cv_trilinear(rho + ((uint32_t)i0 + sy * (uint32_t)j0 + sz * (uint32_t)k0), ox, oy, oz, fx, fy, fz);
        m += 1.0;
    }
    sum *= st;
    /* The last step, shortened to end exactly at tend. */
    const double t0 = m * st;
    if (t0 < tend) {
        const double tm = 0.5 * (t0 + tend);
        CV_LOCATE(tm)
        sum += cv_trilinear(rho + ((uint32_t)i0 + sy * (uint32_t)j0 + sz * (uint32_t)k0), ox, oy, oz, fx, fy, fz) * (tend - t0);
    }
#undef CV_LOCATE
    return sum;
}

/* Unit vector along (x, y, z), rescaled by the largest component first (no overflow or
 * underflow), components below CV_EXACT_TINY flushed to 0. Returns the length, or 0 when the
 * vector is zero. */
static inline double sq(double x) { return x * x; }

static double unit(double x, double y, double z, double u[3]) {
    const double mx = fmax(fabs(x), fmax(fabs(y), fabs(z)));
    if (!(mx > 0.0)) return 0.0;
    x /= mx; y /= mx; z /= mx;
    const double len = sqrt(x * x + y * y + z * z);
    u[0] = x / len; u[1] = y / len; u[2] = z / len;
    for (int a = 0; a < 3; a++) if (fabs(u[a]) < CV_EXACT_TINY) u[a] = 0.0;
    return mx * len; /* may be +Inf for lights near DBL_MAX: only compared with the box exit */
}

/* Distance (voxel units) from o along unit d to the box [0, n]; inv[] gets 1/d (0 where d = 0). */
static double box_exit(const exact_t *X, const double o[3], const double d[3], double inv[3]) {
    double t = INFINITY;
    for (int a = 0; a < 3; a++) {
        inv[a] = d[a] != 0.0 ? 1.0 / d[a] : 0.0;
        double ta = d[a] > 0.0 ? (X->nd[a] - o[a]) * inv[a] : d[a] < 0.0 ? -o[a] * inv[a] : INFINITY;
        if (ta < t) t = ta;
    }
    return t; /* finite: some |d_a| >= 1/sqrt(3) */
}

int32_t cv_shade_exact(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                       int32_t light_kind, double lx, double ly, double lz, double sigma_t,
                       double step_h, const uint8_t *bricks, const uint32_t *voxels,
                       uint32_t count, float *transmittance) {
    if (!density || !transmittance) return CV_ERR_NULL;
    const uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return CV_ERR_DIMS;
    cv_light_t L;
    const int32_t lerr = cv_light_make(light_kind, lx, ly, lz, CV_LIGHT_ANY_COORD, &L);
    if (lerr) return lerr;
    /* the sun's unit vector, as unit() gives it (components below CV_EXACT_TINY flushed) */
    double sun[3] = {0.0, 0.0, 0.0};
    if (light_kind == CV_LIGHT_DIRECTIONAL) {
        for (int a = 0; a < 3; a++) sun[a] = fabs(L.xyz[a]) < CV_EXACT_TINY ? 0.0 : L.xyz[a];
    }
    if (!(sigma_t >= 0.0 && sigma_t <= CV_EXACT_MAX_SIGMA)) return CV_ERR_PARAM;
    if (!(step_h >= CV_EXACT_MIN_STEP && step_h <= 1.0)) return CV_ERR_PARAM;
    if (voxels) {
        for (uint32_t c = 0; c < count; c++) if (voxels[c] >= n) return CV_ERR_PARAM;
    }

    double h[3];
    const int32_t serr = cv_voxel_sizes(nx, ny, nz, spacing, h);
    if (serr) return serr;
    /* The sun in voxel units, and the world length of one voxel-unit step along it. */
    double sun_q[3] = {0.0, 0.0, 0.0};
    double sun_len = 0.0;
    /* Cubic voxels keep the plain formulas (voxel-unit direction = world direction). */
    const int cubic = h[0] == h[1] && h[1] == h[2];
    if (light_kind == CV_LIGHT_DIRECTIONAL) {
        if (cubic) {
            sun_q[0] = sun[0]; sun_q[1] = sun[1]; sun_q[2] = sun[2];
            sun_len = h[0];
        } else {
            unit(sun[0] / h[0], sun[1] / h[1], sun[2] / h[2], sun_q);
            sun_len = sqrt(sq(sun_q[0] * h[0]) + sq(sun_q[1] * h[1]) + sq(sun_q[2] * h[2]));
        }
    }
    exact_t X;
    X.rho = density;
    X.bricks = bricks;
    X.n[0] = nx; X.n[1] = ny; X.n[2] = nz;
    X.nd[0] = nx; X.nd[1] = ny; X.nd[2] = nz;
    X.nx = (uint32_t)nx;
    X.nxy = (uint32_t)nx * (uint32_t)ny;
    X.bnx = ((uint32_t)nx + CV_BRICK - 1) / CV_BRICK;
    X.bnxy = X.bnx * (((uint32_t)ny + CV_BRICK - 1) / CV_BRICK);
    X.step = step_h;

    const uint32_t total = voxels ? count : n;
    for (uint32_t c = 0; c < total; c++) {
        const uint32_t idx = voxels ? voxels[c] : c;
        if (sigma_t == 0.0) { transmittance[c] = 1.0f; continue; }
        const uint32_t k = idx / X.nxy, r = idx - k * X.nxy;
        const uint32_t j = r / X.nx, i = r - j * X.nx;
        const double o[3] = {(double)i + 0.5, (double)j + 0.5, (double)k + 0.5};
        double d[3], inv[3], tend, len;
        if (light_kind == CV_LIGHT_DIRECTIONAL) {
            d[0] = sun_q[0]; d[1] = sun_q[1]; d[2] = sun_q[2];
            len = sun_len;
            tend = box_exit(&X, o, d, inv);
        } else {
            /* The light in voxel units relative to K; its distance there and in the world. */
            const double wx = lx - cv_centre((int32_t)i, nx, h[0]), wy = ly - cv_centre((int32_t)j, ny, h[1]),
                         wz = lz - cv_centre((int32_t)k, nz, h[2]);
            const double dq = cubic ? unit(wx, wy, wz, d) / h[0] : unit(wx / h[0], wy / h[1], wz / h[2], d);
            if (dq == 0.0) { transmittance[c] = 1.0f; continue; } /* the light sits at K */
            len = cubic ? h[0] : sqrt(sq(d[0] * h[0]) + sq(d[1] * h[1]) + sq(d[2] * h[2]));
            tend = box_exit(&X, o, d, inv);
            if (dq < tend) tend = dq;
        }
        const double T = exp(-sigma_t * len * optical_depth(&X, o, d, inv, tend));
        transmittance[c] = (float)(T > 1.0 ? 1.0 : T);
    }
    return CV_OK;
}
