/* The physical model's point-light sweep: six pyramids (the scheme: physical.c's opening comment). */
#include "physical.h"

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


void cv_physical_point(const float *rho, int32_t nx, int32_t ny, int32_t nz, const double h[3], double sigma,
                       double lx, double ly, double lz, float *T, void *work, const exp_table *E) {
    point_t P;
    P.rho = rho;
    P.T = T;
    P.n[0] = nx; P.n[1] = ny; P.n[2] = nz;
    P.st[0] = 1; P.st[1] = nx; P.st[2] = (ptrdiff_t)nx * ny;
    P.h[0] = h[0]; P.h[1] = h[1]; P.h[2] = h[2];
    P.sigma = sigma;
    P.p[0] = lx / h[0] + 0.5 * (double)nx - 0.5;
    P.p[1] = ly / h[1] + 0.5 * (double)ny - 0.5;
    P.p[2] = lz / h[2] + 0.5 * (double)nz - 0.5;
    P.rho_l = density_at_light(&P);
    P.E = E;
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
}
