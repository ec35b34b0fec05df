/* The physical model (see cloudview.h, "Physical model"): transmittance toward the light,
 *   T_K = exp(-sigma_t * integral of rho ds along the segment from K to the light),
 * by an O(n) sweep that carries the light through the grid away from it (the light-volume
 * propagation of Kniss et al. 2003, done on the CPU as a semi-Lagrangian scheme).
 *
 * Slabs are perpendicular to a sweep axis a and visited from the light outward. For voxel K in
 * a slab, the ray from K toward the light meets the plane of the previous slab (one voxel
 * spacing toward the light along a) at the entry point E, after a segment of length
 * len = h |w| / |w_a| (w: direction toward the light; |w_a| >= |w_b|, |w_c|, so E is within one
 * voxel of K laterally). The four voxel centres V of the previous slab around E, with bilinear
 * weights w_V, give
 *   T_K = sum_V w_V T_V exp(-sigma_t len (rho_K + rho_V) / 2)
 *       = H_K * sum_V w_V G_V,   H_V = exp(-sigma_t len rho_V / 2),   G_V = T_V H_V,
 * i.e. the bilinear mix of the trapezoid rule along the four paths K -> V. The sweep carries
 * G (the light leaving V toward the next slab), so each voxel costs one bilinear interpolation
 * and, only where rho_K > 0, one exp. Along a ray this is the trapezoid rule, second order and
 * exact where rho is piecewise linear along the ray (any axis-aligned sun, any laterally uniform
 * medium); across rays the bilinear interpolation diffuses shadows by about a voxel, which makes
 * the scheme first order overall (measured in tests/c/test_physical.c). A stencil voxel outside
 * the grid reads T = 1, rho = 0 (G = 1): light arrives unattenuated from outside the box, and
 * rho's linear ramp to 0 over that last voxel spacing integrates to the same as the clamped edge
 * value up to the box face, half a voxel out.
 *
 * Sun: one sweep along the dominant axis of u; entry offsets, weights and len are the same for
 * every voxel, and every stencil voxel lies toward the light on each axis, so the grid is
 * visited in memory order (each axis from the light's side), G kept in two x-y planes.
 *
 * Point light: every voxel belongs to the pyramid (apex L) of the axis a where |L_a - K_a| is
 * largest (ties: x, then y), on L's side +a or -a; there are up to six. Each pyramid is swept
 * outward from L's plane with its own a. len varies from voxel to voxel; G_V uses V's own len
 * (the neighbours' lens differ by O(h / |L - K|), an error of the scheme's order). A voxel whose
 * ray reaches L before the previous slab (|L_a - K_a| <= h) gets T = exp(-sigma_t |L - K|
 * (rho_K + rho(L)) / 2) directly. The stencil of a voxel near a pyramid's edge reaches one voxel
 * outside the pyramid, so each sweep also computes, with its own axis, a margin around its
 * pyramid: per slab, the rectangle covering the pyramid's cross section plus one voxel, grown to
 * contain the stencil of the next slab's rectangle (computed backward first, so every stencil
 * voxel of the sweep is computed or outside the grid). Only the pyramid's own voxels are written
 * to the output. A far point light converges to the sun (tested).
 *
 * exp: a 64-entry table of 2^(j/64) and a degree-4 polynomial (relative error < 1e-13). Only
 * IEEE basic operations, so native and wasm builds agree bit for bit.
 */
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

static void exp_table_init(exp_table *E) {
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

/* ---- work memory -------------------------------------------------------------------------- */

/* Point light, per sweep axis a with lateral axes b, c: two float slabs of G (none when n_a = 1:
 * the only slab's previous slab is outside the grid), for x 2 CV_BATCH gathered slabs, and for
 * slabs of at least CV_RECT_MIN_AREA voxels four int32 rectangle bounds per slab. Sun: two x-y
 * planes of G (one when nz = 1). The work is the most of these: at most 4 bytes per voxel plus
 * 16 bytes per slab of one axis. */

/* Slabs gathered per batch of an x pyramid (0: none, slabs are read in place): CV_BATCH when
 * the 2 CV_BATCH gathered slabs stay within 4 bytes per voxel with the two G slabs. */
static uint64_t x_batch(uint64_t nx) { return 2 * CV_BATCH + 2 <= nx ? CV_BATCH : 0; }

static uint64_t axis_work(uint64_t na, uint64_t nb, uint64_t nc, int x) {
    const uint64_t area = nb * nc;
    return 4 * area * (na >= 2 ? 2 : 0) + (x ? 8 * area * x_batch(na) : 0) + (area >= CV_RECT_MIN_AREA ? 16 * na : 0);
}

static uint64_t physical_work_u64(int32_t nx, int32_t ny, int32_t nz) {
    if (!cv_voxel_count(nx, ny, nz)) return 0;
    const uint64_t x = (uint64_t)nx, y = (uint64_t)ny, z = (uint64_t)nz;
    uint64_t w = axis_work(x, y, z, 1), t = axis_work(y, x, z, 0);
    if (t > w) w = t;
    t = axis_work(z, x, y, 0);
    if (t > w) w = t;
    t = 4 * x * y * (z >= 2 ? 2 : 1);
    if (t > w) w = t;
    return w;
}

size_t cv_physical_work_bytes(int32_t nx, int32_t ny, int32_t nz) {
    const uint64_t b = physical_work_u64(nx, ny, nz);
    return b > (uint64_t)SIZE_MAX ? 0 : (size_t)b;
}

/* ---- sun ------------------------------------------------------------------------------------ */

/* With the segment length the same for every voxel, the trapezoid factor splits into half-
 * segment factors H_V = exp(-sigma_t len rho_V / 2), and the sun's sweep interpolates
 * G_V = T_V H_V (the light leaving V toward the next slab) instead of T and rho separately:
 *   T_K = H_K * bilinear(G_V),   G_K = H_K T_K,
 * i.e. T_K is the bilinear mix of the four trapezoid estimates T_V exp(-sigma_t len (rho_K +
 * rho_V) / 2) along the paths from K to the four stencil voxels V. One exp per non-empty voxel,
 * none per empty one. G lives in two plane buffers (x-y planes, in visiting order). */
typedef struct {
    const float *rho;
    float *T;
    float *G[2];       /* planes of G: current and previous (in visiting order) */
    int32_t n[3];
    ptrdiff_t st[3];
    int O, I;          /* in-plane axes: rows run along I; O is the row index */
    int32_t nO, nI;
    int32_t off[4][3]; /* stencil voxel (beta, gamma) = s = beta + 2 gamma: offset from K */
    float fb, fc;      /* lerp fractions along the lateral axes (beta and gamma) */
    double k;          /* -sigma_t len / 2 */
    const exp_table *E;
} sun_t;

/* Finishes voxel K from the interpolated G: writes T_K and G_K. */
static inline void sun_finish(const exp_table *E, double k, float *T, float g, float r, ptrdiff_t idx,
                              float *gout) {
    float t = g, gk = g;
    if (r > 0.0f) {
        const double H = exp_neg(E, k * (double)r);
        const double tk = (double)g * H;
        t = (float)tk;
        gk = (float)(tk * H);
        if (!(t >= (float)CV_T_MIN)) t = 0.0f;
        if (!(gk >= (float)CV_T_MIN)) gk = 0.0f;
    }
    T[idx] = t;
    *gout = gk;
}

/* One voxel at plane coordinates (o, t) of plane kk, with bounds checks: stencil voxels outside
 * the grid read G = 1 (T = 1, rho = 0). */
static void sun_voxel_checked(const sun_t *S, const float *Gc, const float *Gp, float *gout,
                              int32_t o, int32_t t, int32_t kk, ptrdiff_t idx) {
    float g[4];
    for (int s = 0; s < 4; s++) {
        const int32_t vo = o + S->off[s][S->O], vt = t + S->off[s][S->I], vz = kk + S->off[s][2];
        const int in = vo >= 0 && vo < S->nO && vt >= 0 && vt < S->nI && vz >= 0 && vz < S->n[2];
        g[s] = in ? (S->off[s][2] ? Gp : Gc)[(ptrdiff_t)vo * S->nI + vt] : 1.0f;
    }
    const float ge = lerpf(lerpf(g[0], g[1], S->fb), lerpf(g[2], g[3], S->fb), S->fc);
    sun_finish(S->E, S->k, S->T, ge, cv_clamp_density(S->rho[idx]), idx, gout);
}

static void shade_sun(const float *rho, int32_t nx, int32_t ny, int32_t nz, const double uw[3],
                      double sigma, const double h[3], float *T, float *G0, float *G1, const exp_table *E) {
    /* The sweep works in voxel index space, where the light's direction is u_a = uw_a / h_a;
     * a step of one voxel along a moves (rb, rc) voxels laterally and covers the world length
     * sqrt(h_a^2 + (h_b rb)^2 + (h_c rc)^2). */
    const double u[3] = {uw[0] / h[0], uw[1] / h[1], uw[2] / h[2]};
    sun_t S;
    S.rho = rho;
    S.T = T;
    S.G[0] = G0; S.G[1] = G1;
    S.n[0] = nx; S.n[1] = ny; S.n[2] = nz;
    S.st[0] = 1; S.st[1] = nx; S.st[2] = (ptrdiff_t)nx * ny;
    S.E = E;
    int a = 0;
    for (int q = 1; q < 3; q++) if (fabs(u[q]) > fabs(u[a])) a = q;
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    const int32_t sa = u[a] > 0.0 ? 1 : -1; /* index step toward the light along a */
    const double rb = u[b] / fabs(u[a]), rc = u[c] / fabs(u[a]); /* lateral moves, in [-1, 1] */
    /* Entry at lateral offset rb: between voxels 0 and +1 (rb >= 0) or -1 and 0. */
    const int32_t ob = rb >= 0.0 ? 0 : -1, oc = rc >= 0.0 ? 0 : -1;
    S.fb = (float)(rb - (double)ob);
    S.fc = (float)(rc - (double)oc);
    S.k = -0.5 * sigma * sqrt(h[a] * h[a] + h[b] * h[b] * rb * rb + h[c] * h[c] * rc * rc);
    for (int s = 0; s < 4; s++) {
        S.off[s][a] = sa;
        S.off[s][b] = ob + (s & 1);
        S.off[s][c] = oc + (s >> 1);
    }
    /* Planes (z) and rows (y) are visited from the light's side, so every stencil voxel is done
     * first; rows run along x. A row depends on itself only for a sun along x (its stencil is at
     * x + s_a in the same row): then groups of CV_SUN_ROWS rows advance together, one voxel of
     * each per step from the light's side, which keeps every step's voxels independent. */
    S.I = 0;
    S.O = 1;
    S.nO = ny;
    S.nI = nx;
    int32_t dir[3], lo[3], hi[3];
    for (int ax = 0; ax < 3; ax++) {
        int32_t mn = S.off[0][ax], mx = S.off[0][ax];
        for (int s = 1; s < 4; s++) { mn = imin32(mn, S.off[s][ax]); mx = imax32(mx, S.off[s][ax]); }
        dir[ax] = mx > 0 ? -1 : 1;
        lo[ax] = -mn; /* interior: every stencil voxel inside the grid */
        hi[ax] = S.n[ax] - 1 - mx;
    }
    const int32_t group = a == 0 ? CV_SUN_ROWS : 1, dI = a == 0 ? dir[0] : 1;
    const int32_t tlo = imax32(lo[0], 0), thi = imin32(hi[0], nx - 1);
    const float fb = S.fb, fc = S.fc;
    const double kk2 = S.k;
    ptrdiff_t q[4]; /* in-plane offsets of the stencil voxels */
    for (int s = 0; s < 4; s++) q[s] = (ptrdiff_t)S.off[s][1] * nx + S.off[s][0];
    for (int32_t tk = 0; tk < nz; tk++) {
        const int32_t kk = dir[2] > 0 ? tk : nz - 1 - tk;
        float *Gc = S.G[tk & 1];
        const float *Gp = S.G[(tk & 1) ^ 1]; /* only read for kk + off_z inside the grid */
        const ptrdiff_t zoff = (ptrdiff_t)kk * S.st[2];
        const int zin = kk >= lo[2] && kk <= hi[2] && tlo <= thi;
        int32_t to = 0;
        while (to < ny) {
            const int32_t o = dir[1] > 0 ? to : ny - 1 - to;
            if (!(zin && o >= lo[1] && o <= hi[1])) {
                for (int32_t u = 0; u < nx; u++) {
                    const int32_t t = dI > 0 ? u : nx - 1 - u;
                    sun_voxel_checked(&S, Gc, Gp, Gc + (ptrdiff_t)o * nx + t, o, t, kk, zoff + (ptrdiff_t)o * nx + t);
                }
                to++;
                continue;
            }
            /* a group of interior rows o_r = o + r dir_y */
            int32_t cnt = 0;
            while (cnt < group && to < ny) {
                const int32_t oo = dir[1] > 0 ? to : ny - 1 - to;
                if (!(oo >= lo[1] && oo <= hi[1])) break;
                cnt++;
                to++;
            }
            const ptrdiff_t rs = (ptrdiff_t)dir[1] * nx; /* from one row of the group to the next */
            /* head and tail: the voxels before and after the interior, in visiting order */
            const int32_t h0 = dI > 0 ? 0 : thi + 1, h1 = dI > 0 ? tlo - 1 : nx - 1;
            const int32_t e0 = dI > 0 ? thi + 1 : 0, e1 = dI > 0 ? nx - 1 : tlo - 1;
            for (int32_t r = 0; r < cnt; r++)
                for (int32_t u = 0; u <= h1 - h0; u++) {
                    const int32_t t = dI > 0 ? h0 + u : h1 - u, oo = o + r * dir[1];
                    sun_voxel_checked(&S, Gc, Gp, Gc + (ptrdiff_t)oo * nx + t, oo, t, kk, zoff + (ptrdiff_t)oo * nx + t);
                }
            const float *B0 = (S.off[0][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[0];
            const float *B1 = (S.off[1][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[1];
            const float *B2 = (S.off[2][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[2];
            const float *B3 = (S.off[3][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[3];
            const float *rr = rho + zoff + (ptrdiff_t)o * nx;
            float *gr = Gc + (ptrdiff_t)o * nx;
            const ptrdiff_t toff = zoff + (ptrdiff_t)o * nx;
            if (cnt == 1) {
                for (int32_t u = 0; u <= thi - tlo; u++) {
                    const int32_t t = dI > 0 ? tlo + u : thi - u;
                    const float ge = lerpf(lerpf(B0[t], B1[t], fb), lerpf(B2[t], B3[t], fb), fc);
                    sun_finish(E, kk2, T, ge, cv_clamp_density(rr[t]), toff + t, gr + t);
                }
            } else {
                for (int32_t u = 0; u <= thi - tlo; u++) {
                    const int32_t t = dI > 0 ? tlo + u : thi - u;
                    for (int32_t r = 0; r < cnt; r++) {
                        const ptrdiff_t v = t + r * rs;
                        const float ge = lerpf(lerpf(B0[v], B1[v], fb), lerpf(B2[v], B3[v], fb), fc);
                        sun_finish(E, kk2, T, ge, cv_clamp_density(rr[v]), toff + v, gr + v);
                    }
                }
            }
            for (int32_t r = 0; r < cnt; r++)
                for (int32_t u = 0; u <= e1 - e0; u++) {
                    const int32_t t = dI > 0 ? e0 + u : e1 - u, oo = o + r * dir[1];
                    sun_voxel_checked(&S, Gc, Gp, Gc + (ptrdiff_t)oo * nx + t, oo, t, kk, zoff + (ptrdiff_t)oo * nx + t);
                }
        }
    }
}

/* ---- point light -------------------------------------------------------------------------- */

typedef struct {
    const float *rho;
    float *T;
    int32_t n[3];
    ptrdiff_t st[3];
    double p[3];      /* the light in voxel index coordinates (voxel centre i is at i) */
    double h[3], sigma; /* world voxel sizes */
    double rho_l;     /* trilinear density at the light (0 outside the box) */
    float *slabs;     /* nbuf slab buffers of area = n_b n_c floats (none when n_a = 1) */
    int32_t nbuf;
    size_t area;
    float *gather;    /* x pyramids: 2 CV_BATCH slabs (density, T) when xbatch >= 2 */
    int32_t xbatch;
    int32_t *rects;   /* 4 int32 per slab, or NULL: whole slabs */
    const exp_table *E;
} point_t;

/* Entry of lateral index j for a step toward the light that moves it by (p - j) / D voxels:
 * base voxel jb (floor) and fraction f. Positions beyond [-2, n + 1] are clamped there (both
 * stencil voxels are then outside the grid anyway). */
static inline void entry(double p, int32_t j, double inv, int32_t n, int32_t *jb, double *f, double *r) {
    double m = (p - (double)j) * inv;
    double e = (double)j + m;
    if (e < -2.0) e = -2.0;
    if (e > (double)n + 1.0) e = (double)n + 1.0;
    const double e2 = e + 2.0;            /* >= 0: truncation floors it */
    const int32_t fl = (int32_t)e2;
    *jb = fl - 2;
    *f = e2 - (double)fl;                 /* in [0, 1) */
    *r = m;
}

/* Voxels j with |p - j| <= D + 1 (the pyramid's cross section plus a margin), clipped. */
static void cone_range(double p, double D, int32_t n, int32_t *lo, int32_t *hi) {
    double l = ceil(p - D - 1.0), u = floor(p + D + 1.0);
    if (l < 0.0) l = 0.0;
    if (u > (double)(n - 1)) u = (double)(n - 1);
    if (!(l <= u)) { *lo = 1; *hi = 0; return; }
    *lo = (int32_t)l;
    *hi = (int32_t)u;
}

/* Voxels j in [lo, hi] with |p - j| <= D (strict: < D), as [*o0, *o1] (empty: *o0 > *o1). */
static void own_range(double p, double D, int strict, int32_t lo, int32_t hi, int32_t *o0, int32_t *o1) {
    int32_t a = lo, b = hi;
    /* the set is an interval; find its ends by the same test the definition uses */
    while (a <= b && !(strict ? fabs(p - (double)a) < D : fabs(p - (double)a) <= D)) a++;
    while (b >= a && !(strict ? fabs(p - (double)b) < D : fabs(p - (double)b) <= D)) b--;
    *o0 = a;
    *o1 = b;
}

/* The stencil range, in the previous slab, of lateral voxels [lo, hi] (widened into [*slo, *shi]). */
static void stencil_range(double p, double inv, int32_t n, int32_t lo, int32_t hi, int32_t *slo, int32_t *shi) {
    for (int32_t j = lo; j <= hi; j++) {
        int32_t jb; double f, r;
        entry(p, j, inv, n, &jb, &f, &r);
        const int32_t a = imax32(jb, 0), b = imin32(jb + 1, n - 1);
        if (a > b) continue; /* both outside the grid */
        *slo = imin32(*slo, a);
        *shi = imax32(*shi, b);
    }
}

/* Trilinear density at the light, clamp-to-edge inside the box, 0 outside. */
static double density_at_light(const point_t *P) {
    int32_t i0[3], di[3];
    double f[3];
    for (int ax = 0; ax < 3; ax++) {
        const double u = P->p[ax];
        if (!(u >= -0.5 && u <= (double)P->n[ax] - 0.5)) return 0.0;
        cv_texel(u, P->n[ax], &i0[ax], &di[ax], &f[ax]);
    }
    const float *p0 = P->rho + ((ptrdiff_t)i0[0] + (ptrdiff_t)i0[1] * P->st[1] + (ptrdiff_t)i0[2] * P->st[2]);
    return cv_trilinear(p0, (uint32_t)di[0], (uint32_t)di[1] * (uint32_t)P->st[1], (uint32_t)di[2] * (uint32_t)P->st[2],
                        f[0], f[1], f[2]);
}

/* One slab of a pyramid sweep. */
typedef struct {
    int32_t ca, cp;          /* slab index, previous slab index (one step toward the light) */
    double D, inv;           /* |p_a - ca| (voxels), 1 / D (when D > 1) */
    int32_t j0, j1, k0, k1;  /* rectangle of lateral voxels computed */
    int32_t ob0, ob1;        /* this pyramid's own voxels along b (those along c: per row) */
    int prev_in;
    float *cur;              /* G of this slab (NULL when n_a = 1) */
    const float *prev;       /* G of the previous slab */
    const float *rho;        /* density of voxel (j, kk) of the slab: rho[kk * st_row + j * st_j] */
    float *T;                /* and its transmittance (own voxels only) */
    ptrdiff_t st_row, st_j;
} slab_t;

/* Entry tables along b for lateral voxels jc .. je of a slab (1 / D = inv): base voxel, lerp
 * fraction, squared lateral move. Computed apart from the interpolation so that they pipeline
 * and the interpolation's loads get their addresses early. */
static void entry_table(double pb, double inv, int32_t nb, int32_t jc, int32_t je, int32_t *tb, float *tf, float *tr) {
    for (int32_t j = jc; j <= je; j++) {
        double f, r;
        entry(pb, j, inv, nb, &tb[j - jc], &f, &r);
        tf[j - jc] = (float)f;
        tr[j - jc] = (float)(r * r);
    }
}

/* Voxels jc .. je of row kk (lateral index along c) of slab S in the pyramid of axis a (lateral
 * axes b, c); tb, tf, tr from entry_table (unused for a slab within one voxel of the light). */
static void slab_row(const point_t *P, const slab_t *S, int a, int b, int c, int32_t kk, int32_t jc,
                     int32_t je, const int32_t *tb, const float *tf, const float *tr) {
    const int strict_c = c < a; /* ties go to the lower axis */
    const int32_t nb = P->n[b], nc = P->n[c];
    const double pb = P->p[b], pc = P->p[c], D = S->D;
    const ptrdiff_t stb = S->st_j;
    const float *rho = S->rho + (ptrdiff_t)kk * S->st_row;
    float *T = S->T + (ptrdiff_t)kk * S->st_row;
    /* World lengths from index-space moves: squared voxel sizes along a, b, c. */
    const double ha2 = P->h[a] * P->h[a], hb2 = P->h[b] * P->h[b], hc2 = P->h[c] * P->h[c];
    const float hb2f = (float)hb2;
    const double ks = -0.5 * P->sigma;
    const double dc = pc - (double)kk, adc = fabs(dc);
    const int own_c = strict_c ? adc < D : adc <= D;
    const int32_t oj0 = own_c ? S->ob0 : 1, oj1 = own_c ? S->ob1 : 0;
    float *crow = S->cur ? S->cur + (ptrdiff_t)kk * nb : NULL;
    if (D <= 1.0) {
        /* The ray reaches the light before the previous slab: T straight from the light, G
         * with the lateral moves of a step from D = 1. */
        for (int32_t j = jc; j <= je; j++) {
            const double db = pb - (double)j;
            const float rk = cv_clamp_density(rho[(ptrdiff_t)j * stb]);
            const double sum = (double)rk + P->rho_l;
            double te = sum > 0.0 ? exp_neg(P->E, ks * sqrt(ha2 * D * D + hb2 * db * db + hc2 * dc * dc) * sum) : 1.0;
            double gk = rk > 0.0f ? te * exp_neg(P->E, ks * sqrt(ha2 + hb2 * db * db + hc2 * dc * dc) * (double)rk) : te;
            if (!(te >= CV_T_MIN)) te = 0.0;
            if (!(gk >= CV_T_MIN)) gk = 0.0;
            if (crow) crow[j] = (float)gk;
            if (j >= oj0 && j <= oj1) T[(ptrdiff_t)j * stb] = (float)te;
        }
        return;
    }
    const double inv = S->inv;
    int32_t kb;
    double fc, rc;
    entry(pc, kk, inv, nc, &kb, &fc, &rc);
    const int vc0 = S->prev_in && kb >= 0 && kb < nc;
    const int vc1 = S->prev_in && kb + 1 >= 0 && kb + 1 < nc;
    const float *p0 = S->prev + (vc0 ? (ptrdiff_t)kb * nb : 0);      /* row kb of the previous slab */
    const float *p1 = S->prev + (vc1 ? (ptrdiff_t)(kb + 1) * nb : 0); /* row kb + 1 */
    const float fcf = (float)fc;
    const double rc2 = ha2 + hc2 * rc * rc;
    for (int32_t j = jc; j <= je; j++) {
        const int32_t q = j - jc, jb = tb[q];
        const float fbf = tf[q];
        float g;
        if (vc0 & vc1 & (jb >= 0) & (jb + 1 < nb)) {
            g = lerpf(lerpf(p0[jb], p0[jb + 1], fbf), lerpf(p1[jb], p1[jb + 1], fbf), fcf);
        } else {
            /* stencil voxels outside the grid read G = 1 */
            const int vb0 = jb >= 0 && jb < nb, vb1 = jb + 1 >= 0 && jb + 1 < nb;
            const float g00 = vb0 & vc0 ? p0[jb] : 1.0f, g01 = vb1 & vc0 ? p0[jb + 1] : 1.0f;
            const float g10 = vb0 & vc1 ? p1[jb] : 1.0f, g11 = vb1 & vc1 ? p1[jb + 1] : 1.0f;
            g = lerpf(lerpf(g00, g01, fbf), lerpf(g10, g11, fbf), fcf);
        }
        const float rk = cv_clamp_density(rho[(ptrdiff_t)j * stb]);
        float te = g, gk = g;
        if (rk > 0.0f) {
            const double H = exp_neg(P->E, ks * sqrt(rc2 + (double)(hb2f * tr[q])) * (double)rk);
            const double tt = (double)g * H;
            te = (float)tt;
            gk = (float)(tt * H);
            if (!(te >= (float)CV_T_MIN)) te = 0.0f;
            if (!(gk >= (float)CV_T_MIN)) gk = 0.0f;
        }
        if (crow) crow[j] = gk;
        if (j >= oj0 && j <= oj1) T[(ptrdiff_t)j * stb] = te;
    }
}

/* Sweeps the pyramid of axis a on side `side` (+1: voxels with index >= p_a, the light toward
 * lower indices; -1: index < p_a). */
static void sweep_pyramid(const point_t *P, int a, int side) {
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    const int32_t na = P->n[a], nb = P->n[b], nc = P->n[c];
    const double pa = P->p[a], pb = P->p[b], pc = P->p[c];
    /* First slab and slab count. p_a is finite and |p_a| < 1e153, so the clamps are safe. */
    int32_t first, m;
    if (side > 0) {
        double f = ceil(pa);
        if (f < 0.0) f = 0.0;
        if (f > (double)na) return;
        first = (int32_t)f;
        m = na - first;
    } else {
        double f = ceil(pa) - 1.0;
        if (f > (double)(na - 1)) f = (double)(na - 1);
        if (f < 0.0) return;
        first = (int32_t)f;
        m = first + 1;
    }
    if (m <= 0) return;
    const int strict_b = b < a; /* ties go to the lower axis */

    /* Rectangles, from the far end back toward the light. */
    int32_t *R = P->rects;
    if (R) {
        for (int32_t t = m - 1; t >= 0; t--) {
            const int32_t ca = first + side * t;
            const double D = fabs((double)ca - pa);
            int32_t *r = R + 4 * t;
            cone_range(pb, D, nb, &r[0], &r[1]);
            cone_range(pc, D, nc, &r[2], &r[3]);
            if (t + 1 < m) {
                const int32_t *nx = R + 4 * (t + 1);
                const double Dn = fabs((double)(ca + side) - pa);
                if (Dn > 1.0 && nx[0] <= nx[1] && nx[2] <= nx[3]) {
                    const double inv = 1.0 / Dn;
                    int32_t blo = nb, bhi = -1, clo = nc, chi = -1;
                    stencil_range(pb, inv, nb, nx[0], nx[1], &blo, &bhi);
                    stencil_range(pc, inv, nc, nx[2], nx[3], &clo, &chi);
                    if (blo <= bhi && clo <= chi) {
                        if (r[0] > r[1] || r[2] > r[3]) {
                            r[0] = blo; r[1] = bhi; r[2] = clo; r[3] = chi;
                        } else {
                            r[0] = imin32(r[0], blo); r[1] = imax32(r[1], bhi);
                            r[2] = imin32(r[2], clo); r[3] = imax32(r[3], chi);
                        }
                    }
                }
            }
        }
    }

    /* The x pyramids' slabs are strided in memory (one cache line per voxel), so they go in
     * batches of up to P->xbatch consecutive slabs: the batch's density is gathered into
     * contiguous slabs first (one cache line serves the whole batch), the slabs are swept there,
     * and their own voxels' T scattered back. Slabs along y and z are swept in place. */
    const int32_t batch = a == 0 && P->xbatch >= 2 ? P->xbatch : 1;
    int32_t tb[CV_CHUNK];
    float tf[CV_CHUNK], tr[CV_CHUNK];
    for (int32_t t0 = 0, cnt; t0 < m; t0 += cnt) {
        cnt = batch;
        if (batch == CV_BATCH) {
            /* batches end where the slab index is a multiple of CV_BATCH (cache-line aligned) */
            const int32_t ca0 = first + side * t0;
            const int32_t left = side > 0 ? CV_BATCH - ca0 % CV_BATCH : ca0 % CV_BATCH + 1;
            if (left < cnt) cnt = left;
        }
        if (m - t0 < cnt) cnt = m - t0;
        slab_t S[CV_BATCH];
        int32_t J0 = nb, J1 = -1, K0 = nc, K1 = -1; /* the batch's bounding rectangle */
        for (int32_t s = 0; s < cnt; s++) {
            const int32_t t = t0 + s;
            slab_t *q = &S[s];
            q->ca = first + side * t;
            q->cp = q->ca - side;
            q->D = fabs((double)q->ca - pa);
            q->j0 = 0; q->j1 = nb - 1; q->k0 = 0; q->k1 = nc - 1;
            if (R) { q->j0 = R[4 * t]; q->j1 = R[4 * t + 1]; q->k0 = R[4 * t + 2]; q->k1 = R[4 * t + 3]; }
            if (q->j0 > q->j1 || q->k0 > q->k1) { q->k0 = 1; q->k1 = 0; q->ob0 = 1; q->ob1 = 0; continue; }
            q->cur = P->nbuf ? P->slabs + (size_t)(t & 1) * P->area : NULL;
            q->prev = P->nbuf ? P->slabs + (size_t)((t & 1) ^ 1) * P->area : NULL;
            q->inv = q->D > 1.0 ? 1.0 / q->D : 0.0;
            q->prev_in = q->cp >= 0 && q->cp < na; /* the previous slab is computed, or outside */
            own_range(pb, q->D, strict_b, q->j0, q->j1, &q->ob0, &q->ob1);
            if (batch > 1) {
                q->rho = P->gather + (size_t)s * P->area;
                q->T = P->gather + (size_t)(CV_BATCH + s) * P->area;
                q->st_row = nb;
                q->st_j = 1;
            } else {
                q->rho = P->rho + (ptrdiff_t)q->ca * P->st[a];
                q->T = P->T + (ptrdiff_t)q->ca * P->st[a];
                q->st_row = P->st[c];
                q->st_j = P->st[b];
            }
            J0 = imin32(J0, q->j0); J1 = imax32(J1, q->j1);
            K0 = imin32(K0, q->k0); K1 = imax32(K1, q->k1);
        }
        if (K1 < 0) continue;
        const ptrdiff_t st0 = side; /* x step from slab s to slab s + 1 of a batch */
        if (batch > 1) {
            /* gather: voxels (ca_0 + side s, j, k) for s = 0 .. cnt - 1 are adjacent in memory */
            for (int32_t kk = K0; kk <= K1; kk++)
                for (int32_t j = J0; j <= J1; j++) {
                    const float *src = P->rho + (ptrdiff_t)S[0].ca + (ptrdiff_t)j * P->st[b] + (ptrdiff_t)kk * P->st[c];
                    float *dst = P->gather + (ptrdiff_t)kk * nb + j;
                    for (int32_t s = 0; s < cnt; s++) dst[(size_t)s * P->area] = src[s * st0];
                }
        }
        for (int32_t s = 0; s < cnt; s++) {
            /* each chunk's entry table serves every row of the slab */
            const slab_t *q = &S[s];
            if (q->k0 > q->k1) continue;
            for (int32_t jc = q->j0; jc <= q->j1; jc += CV_CHUNK) {
                const int32_t je = q->j1 - jc >= CV_CHUNK ? jc + CV_CHUNK - 1 : q->j1;
                if (q->D > 1.0) entry_table(pb, q->inv, nb, jc, je, tb, tf, tr);
                for (int32_t kk = q->k0; kk <= q->k1; kk++) slab_row(P, q, a, b, c, kk, jc, je, tb, tf, tr);
            }
        }
        if (batch > 1) {
            /* scatter the batch's own voxels */
            const int strict_c = c < a;
            for (int32_t kk = K0; kk <= K1; kk++) {
                int32_t o0[CV_BATCH], o1[CV_BATCH];
                for (int32_t s = 0; s < cnt; s++) {
                    const double adc = fabs(pc - (double)kk);
                    const int own_c = kk >= S[s].k0 && kk <= S[s].k1 && (strict_c ? adc < S[s].D : adc <= S[s].D);
                    o0[s] = own_c ? S[s].ob0 : 1;
                    o1[s] = own_c ? S[s].ob1 : 0;
                }
                for (int32_t j = J0; j <= J1; j++) {
                    float *dst = P->T + (ptrdiff_t)S[0].ca + (ptrdiff_t)j * P->st[b] + (ptrdiff_t)kk * P->st[c];
                    const float *src = P->gather + (size_t)CV_BATCH * P->area + (ptrdiff_t)kk * nb + j;
                    for (int32_t s = 0; s < cnt; s++)
                        if (j >= o0[s] && j <= o1[s]) dst[s * st0] = src[(size_t)s * P->area];
                }
            }
        }
    }
}

/* ---- API ---------------------------------------------------------------------------------- */

int32_t cv_shade_physical(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                          int32_t light_kind, double lx, double ly, double lz, double sigma_t,
                          float *transmittance, void *work, size_t work_bytes) {
    const uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return CV_ERR_DIMS;
    const uint64_t need = physical_work_u64(nx, ny, nz);
    if (!density || !transmittance || (need && !work)) return CV_ERR_NULL;
    cv_light_t L;
    const int32_t lerr = cv_light_make(light_kind, lx, ly, lz, CV_LIGHT_MAX_COORD, &L);
    if (lerr) return lerr;
    if (!(sigma_t >= 0.0 && sigma_t <= CV_PHYSICAL_MAX_SIGMA)) return CV_ERR_PARAM;
    if ((uint64_t)work_bytes < need) return CV_ERR_WORK;
    double h[3];
    const int32_t serr = cv_voxel_sizes(nx, ny, nz, spacing, h);
    if (serr) return serr;

    if (sigma_t == 0.0) {
        for (uint32_t q = 0; q < n; q++) transmittance[q] = 1.0f;
        return CV_OK;
    }
    exp_table E;
    exp_table_init(&E);
    if (light_kind == CV_LIGHT_DIRECTIONAL) {
        float *G0 = (float *)work;
        float *G1 = nz >= 2 ? G0 + (size_t)nx * (size_t)ny : NULL;
        shade_sun(density, nx, ny, nz, L.xyz, sigma_t, h, transmittance, G0, G1, &E);
        return CV_OK;
    }

    point_t P;
    P.rho = density;
    P.T = transmittance;
    P.n[0] = nx; P.n[1] = ny; P.n[2] = nz;
    P.st[0] = 1; P.st[1] = nx; P.st[2] = (ptrdiff_t)nx * ny;
    P.h[0] = h[0]; P.h[1] = h[1]; P.h[2] = h[2];
    P.sigma = sigma_t;
    P.p[0] = lx / h[0] + 0.5 * (double)nx - 0.5;
    P.p[1] = ly / h[1] + 0.5 * (double)ny - 0.5;
    P.p[2] = lz / h[2] + 0.5 * (double)nz - 0.5;
    P.rho_l = density_at_light(&P);
    P.E = &E;
    for (int a = 0; a < 3; a++) {
        const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
        const uint32_t area = (uint32_t)P.n[b] * (uint32_t)P.n[c];
        /* Work layout for this axis: 2 G slabs | 2 CV_BATCH gathered slabs (x) | rectangles. */
        P.nbuf = P.n[a] >= 2 ? 2 : 0;
        P.area = area;
        P.slabs = P.nbuf ? (float *)work : NULL;
        P.xbatch = a == 0 ? (int32_t)x_batch((uint64_t)nx) : 0;
        P.gather = P.xbatch ? (float *)work + (size_t)P.nbuf * area : NULL;
        P.rects = area >= CV_RECT_MIN_AREA
            ? (int32_t *)((float *)work + (size_t)P.nbuf * area + (P.xbatch ? 2 * (size_t)CV_BATCH * area : 0))
            : NULL;
        sweep_pyramid(&P, a, 1);
        sweep_pyramid(&P, a, -1);
    }
    return CV_OK;
}
