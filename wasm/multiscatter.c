/* Multiple scattering as a diffusion process (see cloudview.h, "Multiple scattering volume"):
 * a view-independent volume computed with the light (a light move recomputes it, a camera move
 * only samples it).
 *
 * Model. Delta-isotropic scaling (similarity relation; Jensen et al. 2001's reduced
 * coefficients, Stam 1995's diffusion): the forward fraction f = max(g, 0) of every scattering
 * is treated as no scattering at all, which leaves a reduced medium
 *   sigma_tr = sigma_t rho (1 - albedo g)      (transport extinction, >= sigma_t' of Jensen)
 *   sigma_s' = sigma_t rho albedo (1 - f),  sigma_a = sigma_t rho (1 - albedo)
 * with an isotropic phase function (no first-moment source term is needed). The reduced
 * uncollided beam is T* = exp(-sigma_t (1 - albedo f) tau) = T^(1 - albedo f), from the
 * caller's T, and its scattering is the source of the diffuse fluence phi:
 *   -div(D grad phi) + sigma_a phi = Q = sigma_s' e(x) T*,   D = 1 / (3 sigma_tr),
 *   F = -D grad phi,   vacuum (Marshak) faces: F.n = phi / 2
 * (e = 1 for a sun, 1 / max(|x - L|^2, CV_MEDIUM_MIN_R2) for a point light: everything is per
 * unit of the light's power, medium[7]). The radiance at x is then approximately
 *   L(x, w) = E T delta(w - omega) + E (T* - T) [forward beam] + phi / (4 pi) + 3 F.w / (4 pi)
 * (true uncollided beam, the forward-scattered part of the reduced beam, the P1 diffuse field).
 * Its in-scattering toward the camera with the true HG phase function is, beyond the single
 * scattering E T p(cos, g) the renderer already does,
 *   E (T* - T) p(cos, g_b) + power (M0 + M1 . w),
 *   M0 = phi / (4 pi),   M1 = 3 g F / (4 pi)
 * (omega: the direction the light travels at x; w: toward the camera). The forward beam has
 * been scattered at least once and is broader than a delta: its term uses HG(g_b), g_b =
 * CV_MS_BEAM_G max(g, 0), and the renderer computes it from T (T* = T^(1 - albedo f)), so the
 * volume holds only the diffuse field. The renderer's source is albedo (E(x) (T p(cos, g) +
 * (T* - T) p(cos, g_b)) + power max(0, M0 + M1 . w) + A T^q). The whole vector F is kept
 * (CV_MS_CHANNELS = 4 floats per voxel): light leaves a cloud's faces outward, so a face turned
 * toward the camera is brighter than phi alone says, for any sun (F . omega alone, the first
 * version, vanished under a side sun).
 *
 * Discretisation: cell-centred finite volumes on the solve grid (the voxels, or 2^level voxel
 * blocks with the block mean density), conservative fluxes with the harmonic mean of the two
 * half cells, C_f = area / (h / (2 D_i) + h / (2 D_j)). Cells with density 0 are vacuum: a
 * medium cell's face to one (or to the grid's edge) is a Marshak face with conductance
 * area / (h / (2 D_i) + 2) to phi = 0 (the extrapolated-boundary flux phi_f / 2, with phi_f the
 * face value; empty space inside a concave cloud is thereby a sink: light that leaves never
 * comes back). sigma_tr has a floor of CV_MS_SIGMA_FLOOR per world unit, so a tenuous wisp has
 * D <= 1/3 (a mean free path of half the box), not D -> infinity: its light diffuses a finite
 * distance and leaks out through its faces instead of short-circuiting the whole cloud. The
 * source per cell is the reduced beam's loss within it, sigma_s' e T*_c sinh(x)/x V with
 * x = sigma_tr chord / 2 (T*'s mean over the voxel's chord along the light, exact for a
 * uniform voxel), so optically thick voxels inject the right energy.
 *
 * Solver: geometric multigrid, V(2,2) cycles of red-black Gauss-Seidel; coarse levels merge
 * 2x2x2 cells (axes of one cell are not coarsened) with the absorption and vacuum sinks summed
 * and the conductance of the fine faces across a coarse face summed and halved (the scaled
 * piecewise-constant Galerkin operator), piecewise-constant prolongation and restriction by
 * summation; the coarsest level (<= CV_MS_COARSEST cells) is solved exactly by a Cholesky
 * factorisation made once. A fixed number of cycles (bounded) from phi = 0.
 *
 * Output: phi and F on the solve grid (F from the two face fluxes of each axis),
 * extended by one cell into the vacuum (mean of the medium neighbours, so the renderer's
 * trilinear reads at the cloud's edge do not fall to 0), then trilinear between solve-cell
 * centres onto the voxels (only valid cells weigh; separable: a plane, a row, then 2 taps).
 *
 * Vacuum: empty cells connected to the grid's edge through empty cells (flood fill). Empty
 * cells enclosed by the cloud are a medium at the sigma_tr floor (light crosses a hole).
 *
 * Cost (wasm, one thread, measured on a loaded machine where cv_shade_physical took 24 ms at
 * 128^3; docs/models.md "Multiple scattering volume"): 128^3 procedural cloud 146 to 203 ms at level 1
 * and 4 cycles, 75 ms at level 2; the Disney cloud (126x86x154) 85 ms at level 1; 64^3 21 ms at
 * level 1, 115 ms at level 0. Work memory 28 to 36 bytes per solve cell over all levels: about
 * 41 bytes per voxel at level 0, 5 at level 1, 0.7 at level 2, plus the 8-byte-per-voxel output.
 * Accuracy against the path tracer: docs/models.md and docs/benchmarks.md.
 */
#include <math.h>
#include <string.h>
#include "internal.h"

#define INV_4PI 0.079577471545947667884
/* Upsampled quantities: the weight, phi and the flux's three components. */
#define MS_PLANES 5

/* ---- fast exp and log (IEEE basic operations only: native and wasm agree bit for bit) ---- */

typedef struct { double t[64]; } ms_exp_table;

static void exp_init(ms_exp_table *E) {
    for (int j = 0; j < 64; j++) {
        const double x = (double)j * (6.93147180559945309417e-01 / 64.0);
        double p = 1.0;
        for (int m = 22; m >= 1; m--) p = 1.0 + p * x / (double)m;
        E->t[j] = p;
    }
}

/* e^x for x <= 0 (relative error < 1e-13); 0 below -700. */
static inline double exp_neg(const ms_exp_table *E, double x) {
    if (!(x > -700.0)) return 0.0;
    if (x > 0.0) x = 0.0;
    const double shift = 6755399441055744.0;
    const double kd = (x * 92.332482616893656554 + shift) - shift;
    const double r = (x - kd * 0x1.62e42feep-7) - kd * 2.98158582698529328128e-12;
    const double p = 1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0)))));
    const int32_t k = (int32_t)kd, j = k & 63, m = (k - j) / 64;
    const uint64_t bits = (uint64_t)(int64_t)(m + 1023) << 52;
    double scale;
    memcpy(&scale, &bits, sizeof scale);
    return E->t[j] * p * scale;
}

/* ln x for normal x > 0 (absolute error < 1e-12). */
static inline double log_pos(double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    int32_t e = (int32_t)((bits >> 52) & 0x7ff) - 1023;
    bits = (bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull;
    double m;
    memcpy(&m, &bits, sizeof m);
    if (m > 1.41421356237309504880) { m *= 0.5; e++; }
    const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
    const double p = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0 + s2 * (1.0 / 11.0))))));
    return (double)e * 6.93147180559945309417e-01 + p;
}

/* ---- levels and work memory --------------------------------------------------------------- */

typedef struct {
    int32_t m[3];
    uint32_t n, mxy;
    int32_t cf[3];    /* 1 where the next level halves this axis */
    double h[3];      /* cell sizes (world) */
    float *cx, *cy, *cz; /* conductance of the face to the +x, +y, +z neighbour (0: none) */
    float *id;        /* 1 / diagonal; 0 for a vacuum cell (phi stays 0) */
    float *dg;        /* the diagonal (0 for vacuum) */
    float *b, *phi, *r;
    float *rho;       /* level 0: the cell's mean density */
    float *ex;        /* level 0: one more output plane (the flux's z component) */
} ms_level;

typedef struct {
    int32_t levels;
    ms_level L[CV_MS_MAX_LEVELS];
    double *chol;     /* coarsest: CV_MS_COARSEST^2 doubles (Cholesky factor) */
    double *y;        /* CV_MS_COARSEST doubles */
    int32_t *tab_i;   /* nx + ny + nz */
    float *tab_f;
    float *plane, *row;
    uint64_t bytes;
} ms_layout;

static uint64_t align16(uint64_t b) { return (b + 15) & ~(uint64_t)15; }

/* Levels, sizes and (with base != NULL) pointers into the work buffer. */
static void layout(int32_t nx, int32_t ny, int32_t nz, int32_t level, ms_layout *Y, char *base) {
    const int32_t f = 1 << level;
    int32_t m[3] = {(nx + f - 1) / f, (ny + f - 1) / f, (nz + f - 1) / f};
    uint64_t off = align16((uint64_t)CV_MS_COARSEST * CV_MS_COARSEST * 8 + CV_MS_COARSEST * 8);
    if (base) {
        Y->chol = (double *)base;
        Y->y = (double *)base + CV_MS_COARSEST * CV_MS_COARSEST;
    }
    int32_t l = 0;
    for (;;) {
        ms_level *L = &Y->L[l];
        L->m[0] = m[0]; L->m[1] = m[1]; L->m[2] = m[2];
        L->mxy = (uint32_t)m[0] * (uint32_t)m[1];
        L->n = L->mxy * (uint32_t)m[2];
        const uint64_t a = align16((uint64_t)L->n * 4);
        if (base) {
            float **arr[10] = {&L->cx, &L->cy, &L->cz, &L->id, &L->dg, &L->b, &L->phi, &L->r, &L->rho, &L->ex};
            for (int q = 0; q < 10; q++) *arr[q] = (float *)(base + off + (uint64_t)q * a);
        }
        off += (l == 0 ? 10 : 8) * a;
        l++;
        const int last = L->n <= CV_MS_COARSEST || l == CV_MS_MAX_LEVELS;
        for (int q = 0; q < 3; q++) L->cf[q] = !last && m[q] > 1;
        if (last) break;
        for (int q = 0; q < 3; q++) if (m[q] > 1) m[q] = (m[q] + 1) / 2;
    }
    Y->levels = l;
    /* upsampling tables: per voxel of each axis, the lower solve cell and the fraction */
    if (base) {
        Y->tab_i = (int32_t *)(base + off);
        Y->tab_f = (float *)(base + off + align16(4 * ((uint64_t)nx + ny + nz)));
    }
    off += 2 * align16(4 * ((uint64_t)nx + ny + nz));
    /* separable upsampling buffers: MS_PLANES quantities on one solve plane and one solve row */
    const uint64_t m0 = (uint64_t)Y->L[0].m[0], m1 = (uint64_t)Y->L[0].m[1];
    if (base) {
        Y->plane = (float *)(base + off);
        Y->row = (float *)(base + off + align16(4 * MS_PLANES * m0 * m1));
    }
    off += align16(4 * MS_PLANES * m0 * m1) + align16(4 * MS_PLANES * m0);
    Y->bytes = off;
}

size_t cv_multiscatter_work_bytes(int32_t nx, int32_t ny, int32_t nz, int32_t level) {
    if (!cv_voxel_count(nx, ny, nz) || level < 0 || level > CV_MS_MAX_LEVEL) return 0;
    ms_layout Y;
    layout(nx, ny, nz, level, &Y, NULL);
    return Y.bytes > (uint64_t)SIZE_MAX ? 0 : (size_t)Y.bytes;
}

/* ---- smoothing, residual, transfers ------------------------------------------------------- */

/* The weighted neighbour sum b_c + sum_f C_f phi_f of cell c = (i, j, k). */
static inline double nb_sum(const ms_level *L, uint32_t c, int32_t i, int ym, int yp, int zm, int zp) {
    const float *phi = L->phi;
    double s = L->b[c];
    if (i > 0) s += (double)L->cx[c - 1] * phi[c - 1];
    if (i < L->m[0] - 1) s += (double)L->cx[c] * phi[c + 1];
    if (ym) s += (double)L->cy[c - (uint32_t)L->m[0]] * phi[c - (uint32_t)L->m[0]];
    if (yp) s += (double)L->cy[c] * phi[c + (uint32_t)L->m[0]];
    if (zm) s += (double)L->cz[c - L->mxy] * phi[c - L->mxy];
    if (zp) s += (double)L->cz[c] * phi[c + L->mxy];
    return s;
}

static void gs_colour(const ms_level *L, int colour) {
    const int32_t mx = L->m[0], my = L->m[1], mz = L->m[2];
    const uint32_t sy = (uint32_t)mx, sz = L->mxy;
    for (int32_t k = 0; k < mz; k++) {
        for (int32_t j = 0; j < my; j++) {
            const uint32_t row = (uint32_t)mx * ((uint32_t)j + (uint32_t)my * (uint32_t)k);
            const int ym = j > 0, yp = j < my - 1, zm = k > 0, zp = k < mz - 1;
            int32_t i = (colour + j + k) & 1;
            if (ym && yp && zm && zp && mx >= 3) {
                /* interior row: no bounds checks between the first and last cell */
                if (i == 0) {
                    const uint32_t c = row;
                    if (L->id[c] != 0.0f) L->phi[c] = (float)(nb_sum(L, c, 0, 1, 1, 1, 1) * (double)L->id[c]);
                    i = 2;
                }
                const float *cx = L->cx, *cy = L->cy, *cz = L->cz, *id = L->id, *b = L->b;
                float *phi = L->phi;
                for (; i < mx - 1; i += 2) {
                    const uint32_t c = row + (uint32_t)i;
                    const float idc = id[c];
                    if (idc == 0.0f) continue;
                    const float s = b[c] + cx[c - 1] * phi[c - 1] + cx[c] * phi[c + 1] + cy[c - sy] * phi[c - sy] +
                                    cy[c] * phi[c + sy] + cz[c - sz] * phi[c - sz] + cz[c] * phi[c + sz];
                    phi[c] = s * idc;
                }
                if (i == mx - 1) {
                    const uint32_t c = row + (uint32_t)i;
                    if (L->id[c] != 0.0f) L->phi[c] = (float)(nb_sum(L, c, i, 1, 1, 1, 1) * (double)L->id[c]);
                }
                continue;
            }
            for (; i < mx; i += 2) {
                const uint32_t c = row + (uint32_t)i;
                const float idc = L->id[c];
                if (idc == 0.0f) continue;
                L->phi[c] = (float)(nb_sum(L, c, i, ym, yp, zm, zp) * (double)idc);
            }
        }
    }
}

/* r = b - A phi; returns sum r^2. */
static double residual(const ms_level *L) {
    const int32_t mx = L->m[0], my = L->m[1], mz = L->m[2];
    double ss = 0.0;
    for (int32_t k = 0; k < mz; k++) {
        for (int32_t j = 0; j < my; j++) {
            const uint32_t row = (uint32_t)mx * ((uint32_t)j + (uint32_t)my * (uint32_t)k);
            const int ym = j > 0, yp = j < my - 1, zm = k > 0, zp = k < mz - 1;
            for (int32_t i = 0; i < mx; i++) {
                const uint32_t c = row + (uint32_t)i;
                const float idc = L->id[c];
                if (idc == 0.0f) { L->r[c] = 0.0f; continue; }
                const double rv = nb_sum(L, c, i, ym, yp, zm, zp) - (double)L->phi[c] * (double)L->dg[c];
                L->r[c] = (float)rv;
                ss += rv * rv;
            }
        }
    }
    return ss;
}

static inline uint32_t parent(const ms_level *F, const ms_level *C, int32_t i, int32_t j, int32_t k) {
    return (uint32_t)(i >> F->cf[0]) + (uint32_t)C->m[0] * ((uint32_t)(j >> F->cf[1]) + (uint32_t)C->m[1] * (uint32_t)(k >> F->cf[2]));
}

/* Coarse b = sum of the children's residuals. */
static void restrict_residual(const ms_level *F, ms_level *C) {
    memset(C->b, 0, (size_t)C->n * sizeof(float));
    uint32_t c = 0;
    for (int32_t k = 0; k < F->m[2]; k++)
        for (int32_t j = 0; j < F->m[1]; j++) {
            const uint32_t prow = parent(F, C, 0, j, k);
            for (int32_t i = 0; i < F->m[0]; i++, c++) C->b[prow + (uint32_t)(i >> F->cf[0])] += F->r[c];
        }
}

/* phi += the parent's correction, medium cells only. */
static void prolong(const ms_level *C, ms_level *F) {
    uint32_t c = 0;
    for (int32_t k = 0; k < F->m[2]; k++)
        for (int32_t j = 0; j < F->m[1]; j++) {
            const uint32_t prow = parent(F, C, 0, j, k);
            for (int32_t i = 0; i < F->m[0]; i++, c++)
                if (F->id[c] != 0.0f) F->phi[c] += C->phi[prow + (uint32_t)(i >> F->cf[0])];
        }
}

/* Diagonal from the absorption (in r) and the six conductances; id = 1 / diagonal for medium
 * cells (medium[c] != 0), 0 otherwise. */
static void finish_diagonal(ms_level *L, const float *medium_flag) {
    const int32_t mx = L->m[0], my = L->m[1], mz = L->m[2];
    uint32_t c = 0;
    for (int32_t k = 0; k < mz; k++)
        for (int32_t j = 0; j < my; j++)
            for (int32_t i = 0; i < mx; i++, c++) {
                if (medium_flag[c] == 0.0f) { L->id[c] = 0.0f; L->dg[c] = 0.0f; continue; }
                double d = (double)L->r[c] + L->cx[c] + L->cy[c] + L->cz[c];
                if (i > 0) d += L->cx[c - 1];
                if (j > 0) d += L->cy[c - (uint32_t)mx];
                if (k > 0) d += L->cz[c - L->mxy];
                L->id[c] = d > 0.0 ? (float)(1.0 / d) : 0.0f;
                L->dg[c] = d > 0.0 ? (float)d : 0.0f;
            }
}

/* The next level's operator from this one's (r must still hold the absorption + sinks). */
static void coarsen(const ms_level *F, ms_level *C) {
    memset(C->cx, 0, (size_t)C->n * sizeof(float));
    memset(C->cy, 0, (size_t)C->n * sizeof(float));
    memset(C->cz, 0, (size_t)C->n * sizeof(float));
    memset(C->r, 0, (size_t)C->n * sizeof(float));
    memset(C->phi, 0, (size_t)C->n * sizeof(float)); /* medium flags, for now */
    uint32_t c = 0;
    for (int32_t k = 0; k < F->m[2]; k++)
        for (int32_t j = 0; j < F->m[1]; j++)
            for (int32_t i = 0; i < F->m[0]; i++, c++) {
                if (F->id[c] == 0.0f) continue;
                const uint32_t p = parent(F, C, i, j, k);
                C->r[p] += F->r[c];
                C->phi[p] = 1.0f;
                /* faces across the coarse cell's +x, +y, +z faces */
                if (i < F->m[0] - 1 && ((i + 1) >> F->cf[0]) != (i >> F->cf[0])) C->cx[p] += 0.5f * F->cx[c];
                if (j < F->m[1] - 1 && ((j + 1) >> F->cf[1]) != (j >> F->cf[1])) C->cy[p] += 0.5f * F->cy[c];
                if (k < F->m[2] - 1 && ((k + 1) >> F->cf[2]) != (k >> F->cf[2])) C->cz[p] += 0.5f * F->cz[c];
            }
    finish_diagonal(C, C->phi);
    memset(C->phi, 0, (size_t)C->n * sizeof(float));
}

/* Coarsest level: Cholesky of the (SPD) matrix, vacuum rows as identity. */
static void factor_coarsest(const ms_level *L, double *A) {
    const uint32_t n = L->n;
    const int32_t mx = L->m[0], my = L->m[1];
    memset(A, 0, (size_t)n * n * sizeof(double));
    for (uint32_t c = 0; c < n; c++) {
        if (L->id[c] == 0.0f) { A[c * n + c] = 1.0; continue; }
        A[c * n + c] = (double)L->dg[c];
        const int32_t i = (int32_t)(c % (uint32_t)mx), j = (int32_t)((c / (uint32_t)mx) % (uint32_t)my);
        const int32_t k = (int32_t)(c / L->mxy);
        if (i < mx - 1) { A[c * n + c + 1] = -(double)L->cx[c]; A[(c + 1) * n + c] = -(double)L->cx[c]; }
        if (j < my - 1) { A[c * n + c + (uint32_t)mx] = -(double)L->cy[c]; A[(c + (uint32_t)mx) * n + c] = -(double)L->cy[c]; }
        if (k < L->m[2] - 1) { A[c * n + c + L->mxy] = -(double)L->cz[c]; A[(c + L->mxy) * n + c] = -(double)L->cz[c]; }
    }
    /* conductances to vacuum cells are 0, so vacuum rows stay decoupled */
    for (uint32_t p = 0; p < n; p++) {
        double d = A[p * n + p];
        for (uint32_t q = 0; q < p; q++) d -= A[p * n + q] * A[p * n + q];
        d = d > 1e-300 ? sqrt(d) : 1e-150;
        A[p * n + p] = d;
        for (uint32_t r = p + 1; r < n; r++) {
            double s = A[r * n + p];
            for (uint32_t q = 0; q < p; q++) s -= A[r * n + q] * A[p * n + q];
            A[r * n + p] = s / d;
        }
    }
}

static void solve_coarsest(ms_level *L, const double *A, double *y) {
    const uint32_t n = L->n;
    for (uint32_t p = 0; p < n; p++) {
        double s = L->id[p] == 0.0f ? 0.0 : (double)L->b[p];
        for (uint32_t q = 0; q < p; q++) s -= A[p * n + q] * y[q];
        y[p] = s / A[p * n + p];
    }
    for (uint32_t p = n; p-- > 0;) {
        double s = y[p];
        for (uint32_t q = p + 1; q < n; q++) s -= A[q * n + p] * y[q];
        y[p] = s / A[p * n + p];
    }
    for (uint32_t p = 0; p < n; p++) L->phi[p] = L->id[p] == 0.0f ? 0.0f : (float)y[p];
}

static void vcycle(ms_layout *Y) {
    const int32_t nl = Y->levels;
    for (int32_t l = 0; l < nl - 1; l++) {
        ms_level *L = &Y->L[l];
        if (l > 0) memset(L->phi, 0, (size_t)L->n * sizeof(float));
        for (int s = 0; s < 2; s++) { gs_colour(L, 0); gs_colour(L, 1); }
        residual(L);
        restrict_residual(L, &Y->L[l + 1]);
    }
    solve_coarsest(&Y->L[nl - 1], Y->chol, Y->y);
    for (int32_t l = nl - 2; l >= 0; l--) {
        ms_level *L = &Y->L[l];
        prolong(&Y->L[l + 1], L);
        for (int s = 0; s < 2; s++) { gs_colour(L, 1); gs_colour(L, 0); }
    }
}

/* ---- the model ---------------------------------------------------------------------------- */

typedef struct {
    const float *rho, *T;
    int32_t n[3];
    int32_t f;             /* solve cell = f^3 voxels */
    double h[3];           /* voxel sizes */
    int point;
    double u[3];           /* sun: direction toward the light (unit) */
    double L[3];           /* point light position */
    double sigma, albedo, g, fwd; /* fwd = max(g, 0) */
} ms_model;

static inline double sigma_tr(const ms_model *M, double rho) {
    const double s = M->sigma * rho * (1.0 - M->albedo * M->g);
    return s > CV_MS_SIGMA_FLOOR ? s : CV_MS_SIGMA_FLOOR;
}

/* 1 / max(|x - L|^2, CV_MEDIUM_MIN_R2) for a point light, 1 for a sun; and omega, the
 * direction the light travels at x. */
static inline double light_at(const ms_model *M, const double x[3], double omega[3]) {
    if (!M->point) {
        for (int a = 0; a < 3; a++) omega[a] = -M->u[a];
        return 1.0;
    }
    const double d[3] = {x[0] - M->L[0], x[1] - M->L[1], x[2] - M->L[2]};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double len = sqrt(r2);
    for (int a = 0; a < 3; a++) omega[a] = len > 0.0 ? d[a] / len : 0.0;
    return 1.0 / (r2 > CV_MEDIUM_MIN_R2 ? r2 : CV_MEDIUM_MIN_R2);
}

int32_t cv_shade_multiscatter(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                              int32_t light_kind, double lx, double ly, double lz, double sigma_t,
                              double albedo, double g, const float *transmittance, int32_t level,
                              int32_t cycles, float *out, double *stats, void *work, size_t work_bytes) {
    const uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return CV_ERR_DIMS;
    if (!density || !transmittance || !out || !work) return CV_ERR_NULL;
    cv_light_t L;
    const int32_t lerr = cv_light_make(light_kind, lx, ly, lz, CV_LIGHT_MAX_COORD, &L);
    if (lerr) return lerr;
    ms_model M = {0};
    M.point = light_kind == CV_LIGHT_POINT;
    if (!M.point) {
        for (int a = 0; a < 3; a++) M.u[a] = L.xyz[a];
    }
    if (!(sigma_t >= 0.0 && sigma_t <= CV_PHYSICAL_MAX_SIGMA) || !(albedo >= 0.0 && albedo <= 1.0) ||
        !(fabs(g) < 1.0) || level < 0 || level > CV_MS_MAX_LEVEL || cycles < 1 || cycles > CV_MS_MAX_CYCLES) {
        return CV_ERR_PARAM;
    }
    ms_layout Y;
    layout(nx, ny, nz, level, &Y, NULL);
    if ((uint64_t)work_bytes < Y.bytes) return CV_ERR_WORK;
    if (((uintptr_t)work & 7) != 0) return CV_ERR_WORK;
    double h[3];
    const int32_t serr = cv_voxel_sizes(nx, ny, nz, spacing, h);
    if (serr) return serr;
    layout(nx, ny, nz, level, &Y, (char *)work);

    if (stats) for (int q = 0; q < CV_MS_STATS; q++) stats[q] = 0.0;
    if (sigma_t == 0.0 || albedo == 0.0) {
        memset(out, 0, (size_t)n * CV_MS_CHANNELS * sizeof(float));
        return CV_OK;
    }
    M.rho = density; M.T = transmittance;
    M.n[0] = nx; M.n[1] = ny; M.n[2] = nz;
    M.f = 1 << level;
    for (int a = 0; a < 3; a++) M.h[a] = h[a];
    M.L[0] = lx; M.L[1] = ly; M.L[2] = lz;
    M.sigma = sigma_t; M.albedo = albedo; M.g = g; M.fwd = g > 0.0 ? g : 0.0;
    ms_exp_table E;
    exp_init(&E);

    ms_level *L0 = &Y.L[0];
    const int32_t f = M.f;
    /* a solve cell spans f voxels, or the whole axis where it has fewer */
    const int32_t fa[3] = {nx < f ? nx : f, ny < f ? ny : f, nz < f ? nz : f};
    for (int a = 0; a < 3; a++) L0->h[a] = h[a] * (double)fa[a];
    const double Vf = h[0] * h[1] * h[2];
    const double kexp = 1.0 - albedo * M.fwd; /* T* = T^kexp */
    float *tstar = out + (size_t)3 * n; /* T* per voxel, in the output's last quarter until pass A ends */

    /* Pass A (voxels): T*, the source, the density sums. */
    memset(L0->b, 0, (size_t)L0->n * sizeof(float));
    memset(L0->rho, 0, (size_t)L0->n * sizeof(float));
    const double chord_sun = M.point ? 0.0 : cv_chord(h, M.u[0], M.u[1], M.u[2]);
    double injected = 0.0;
    uint32_t idx = 0;
    for (int32_t k = 0; k < nz; k++) {
        const double zc = cv_centre(k, nz, h[2]);
        for (int32_t j = 0; j < ny; j++) {
            const double yc = cv_centre(j, ny, h[1]);
            const uint32_t prow = (uint32_t)(j >> level) * (uint32_t)L0->m[0] + (uint32_t)(k >> level) * L0->mxy;
            for (int32_t i = 0; i < nx; i++, idx++) {
                const float rf = cv_clamp_density(density[idx]);
                const uint32_t p = prow + (uint32_t)(i >> level);
                if (!(rf > 0.0f)) { tstar[idx] = 0.0f; continue; }
                L0->rho[p] += rf;
                const float Tf = cv_clamp_density(transmittance[idx]);
                const double T = (double)Tf;
                const double lt = T > 0.0 ? log_pos(T) * kexp : -1e300;
                tstar[idx] = Tf >= 1.0f ? 1.0f : T > 0.0 ? (float)exp_neg(&E, lt) : 0.0f;
                if (!(T > 0.0)) continue;
                const double rho = (double)rf;
                const double x[3] = {cv_centre(i, nx, h[0]), yc, zc};
                double om[3];
                const double e = light_at(&M, x, om);
                const double chord = M.point ? cv_chord(h, om[0], om[1], om[2]) : chord_sun;
                const double xx = 0.5 * sigma_t * rho * kexp * chord;
                /* T*_c sinh(x) / x = (T*_c e^x - T*_c e^-x) / (2x), the entering T*_c e^x <= 1 */
                const double ts = (double)tstar[idx];
                double tm = ts;
                if (xx > 1e-4) {
                    const double q = exp_neg(&E, -xx);
                    const double tin = ts < q ? ts / q : 1.0;
                    tm = (tin - ts * q) / (2.0 * xx);
                }
                const double q = sigma_t * rho * albedo * (1.0 - M.fwd) * e * tm * Vf;
                L0->b[p] += (float)q;
                injected += q;
            }
        }
    }
    /* Pass B (solve cells): mean densities; the vacuum (empty cells connected to the grid's
     * edge through empty cells, flood-filled; flag 1 in id, the stack in dg); D into phi (0:
     * vacuum), absorption into r. Empty cells enclosed by the cloud are not vacuum: light
     * crosses a hole and re-enters the cloud, so a hole is a medium cell with sigma_tr at the
     * floor (no source, no absorption) rather than a sink. */
    const int32_t m0 = L0->m[0], m1 = L0->m[1], m2 = L0->m[2];
    const double Vc = L0->h[0] * L0->h[1] * L0->h[2];
    {
        uint32_t c = 0;
        for (int32_t k = 0; k < m2; k++) {
            const int32_t ck = (k + 1) * f <= nz ? f : nz - k * f;
            for (int32_t j = 0; j < m1; j++) {
                const int32_t cj = (j + 1) * f <= ny ? f : ny - j * f;
                for (int32_t i = 0; i < m0; i++, c++) {
                    const int32_t ci = (i + 1) * f <= nx ? f : nx - i * f;
                    const double rho = (double)L0->rho[c] / (double)(ci * cj * ck);
                    L0->rho[c] = rho > 0.0 ? (float)rho : 0.0f;
                    L0->id[c] = 0.0f;
                }
            }
        }
        uint32_t *stack = (uint32_t *)(void *)L0->dg, top = 0;
        c = 0;
        for (int32_t k = 0; k < m2; k++)
            for (int32_t j = 0; j < m1; j++)
                for (int32_t i = 0; i < m0; i++, c++) {
                    const int edge = i == 0 || j == 0 || k == 0 || i == m0 - 1 || j == m1 - 1 || k == m2 - 1;
                    if (edge && L0->rho[c] == 0.0f) { L0->id[c] = 1.0f; stack[top++] = c; }
                }
        const uint32_t st3[3] = {1u, (uint32_t)m0, L0->mxy};
        while (top > 0) {
            const uint32_t q = stack[--top];
            const int32_t pos[3] = {(int32_t)(q % (uint32_t)m0), (int32_t)((q / (uint32_t)m0) % (uint32_t)m1), (int32_t)(q / L0->mxy)};
            for (int a = 0; a < 3; a++) {
                if (pos[a] > 0) {
                    const uint32_t v = q - st3[a];
                    if (L0->rho[v] == 0.0f && L0->id[v] == 0.0f) { L0->id[v] = 1.0f; stack[top++] = v; }
                }
                if (pos[a] < L0->m[a] - 1) {
                    const uint32_t v = q + st3[a];
                    if (L0->rho[v] == 0.0f && L0->id[v] == 0.0f) { L0->id[v] = 1.0f; stack[top++] = v; }
                }
            }
        }
        for (c = 0; c < L0->n; c++) {
            const double rho = (double)L0->rho[c];
            if (L0->id[c] != 0.0f) { L0->phi[c] = 0.0f; L0->r[c] = 0.0f; continue; }
            L0->phi[c] = (float)(1.0 / (3.0 * sigma_tr(&M, rho)));
            L0->r[c] = (float)(sigma_t * rho * (1.0 - albedo) * Vc);
        }
    }
    /* Pass C: conductances and vacuum sinks; the medium flags go to id for finish_diagonal. */
    const double area[3] = {L0->h[1] * L0->h[2], L0->h[0] * L0->h[2], L0->h[0] * L0->h[1]};
    {
        uint32_t c = 0;
        for (int32_t k = 0; k < m2; k++)
            for (int32_t j = 0; j < m1; j++)
                for (int32_t i = 0; i < m0; i++, c++) {
                    const double D = (double)L0->phi[c];
                    float *cc[3] = {L0->cx + c, L0->cy + c, L0->cz + c};
                    const int32_t pos[3] = {i, j, k};
                    const uint32_t st[3] = {1u, (uint32_t)m0, L0->mxy};
                    double sink = 0.0;
                    for (int a = 0; a < 3; a++) {
                        *cc[a] = 0.0f;
                        if (D == 0.0) continue;
                        const double hh = L0->h[a];
                        const int hasp = pos[a] < L0->m[a] - 1, hasm = pos[a] > 0;
                        const double Dp = hasp ? (double)L0->phi[c + st[a]] : 0.0;
                        const double Dm = hasm ? (double)L0->phi[c - st[a]] : 0.0;
                        if (Dp > 0.0) *cc[a] = (float)(area[a] / (0.5 * hh / D + 0.5 * hh / Dp));
                        else sink += area[a] / (0.5 * hh / D + 2.0);
                        if (!(Dm > 0.0)) sink += area[a] / (0.5 * hh / D + 2.0);
                    }
                    L0->r[c] += (float)sink;
                    L0->id[c] = D > 0.0 ? 1.0f : 0.0f;
                }
    }
    memcpy(L0->phi, L0->id, (size_t)L0->n * sizeof(float)); /* flags */
    finish_diagonal(L0, L0->phi);
    memset(L0->phi, 0, (size_t)L0->n * sizeof(float));
    for (int32_t l = 0; l + 1 < Y.levels; l++) coarsen(&Y.L[l], &Y.L[l + 1]);
    factor_coarsest(&Y.L[Y.levels - 1], Y.chol);

    double bnorm = 0.0;
    for (uint32_t c = 0; c < L0->n; c++) bnorm += (double)L0->b[c] * L0->b[c];
    if (stats) {
        stats[0] = injected;
        stats[3] = (double)Y.levels;
        stats[4] = (double)L0->n;
        stats[5] = (double)cycles;
        stats[6] = sqrt(bnorm);
    }
    for (int32_t cyc = 0; cyc < cycles; cyc++) {
        vcycle(&Y);
        if (stats) stats[7 + cyc] = sqrt(residual(L0));
    }

    /* Flux and outputs on the solve grid: phi -> b, F -> (r, dg, ex) (D from the cell's mean
     * density; the diagonal is not needed any more). */
    double absorbed = 0.0, escaped = 0.0;
    {
        uint32_t c = 0;
        for (int32_t k = 0; k < m2; k++) {
            for (int32_t j = 0; j < m1; j++) {
                for (int32_t i = 0; i < m0; i++, c++) {
                    if (L0->id[c] == 0.0f) { L0->b[c] = 0.0f; L0->r[c] = 0.0f; L0->dg[c] = 0.0f; L0->ex[c] = 0.0f; continue; }
                    const double rho = (double)L0->rho[c];
                    const double D = 1.0 / (3.0 * sigma_tr(&M, rho));
                    const double ph = (double)L0->phi[c];
                    absorbed += sigma_t * rho * (1.0 - albedo) * Vc * ph;
                    const int32_t pos[3] = {i, j, k};
                    const uint32_t st[3] = {1u, (uint32_t)m0, L0->mxy};
                    const float *cc[3] = {L0->cx, L0->cy, L0->cz};
                    double F[3];
                    for (int a = 0; a < 3; a++) {
                        const double vac = ph / (0.5 * L0->h[a] / D + 2.0); /* outward flux per area */
                        double fp, fm;
                        const int hasp = pos[a] < L0->m[a] - 1, hasm = pos[a] > 0;
                        if (hasp && L0->id[c + st[a]] != 0.0f) fp = (double)cc[a][c] * (ph - (double)L0->phi[c + st[a]]) / area[a];
                        else { fp = vac; escaped += vac * area[a]; }
                        if (hasm && L0->id[c - st[a]] != 0.0f) fm = (double)cc[a][c - st[a]] * (ph - (double)L0->phi[c - st[a]]) / area[a];
                        else { fm = vac; escaped += vac * area[a]; }
                        F[a] = 0.5 * (fp - fm);
                    }
                    L0->b[c] = ph > 0.0 ? (float)ph : 0.0f;
                    L0->r[c] = (float)F[0];
                    L0->dg[c] = (float)F[1];
                    L0->ex[c] = (float)F[2];
                }
            }
        }
    }
    if (stats) { stats[1] = absorbed; stats[2] = escaped; }

    /* Valid cells: medium, or vacuum next to medium (the mean of those neighbours). Inputs
     * (phi, F) in (b, r, dg, ex); outputs Q = (weight, phi, F) in arrays free by now. */
    const float *in[4] = {L0->b, L0->r, L0->dg, L0->ex};
    float *Q[MS_PLANES] = {L0->phi, L0->cx, L0->cy, L0->cz, L0->rho};
    /* out = (phi / 4pi, 3 g F / 4pi): scaled here, on the solve grid, so the voxels only lerp */
    const double cq[4] = {INV_4PI, 3.0 * g * INV_4PI, 3.0 * g * INV_4PI, 3.0 * g * INV_4PI};
    {
        uint32_t c = 0;
        for (int32_t k = 0; k < m2; k++)
            for (int32_t j = 0; j < m1; j++)
                for (int32_t i = 0; i < m0; i++, c++) {
                    if (L0->id[c] != 0.0f) {
                        Q[0][c] = 1.0f;
                        for (int q = 0; q < 4; q++) {
                            const double v = cq[q] * (double)in[q][c];
                            Q[1 + q][c] = fabs(v) < 1e30 ? (float)v : 0.0f;
                        }
                        continue;
                    }
                    const int32_t pos[3] = {i, j, k};
                    const uint32_t st[3] = {1u, (uint32_t)m0, L0->mxy};
                    double sum[4] = {0.0, 0.0, 0.0, 0.0};
                    int cnt = 0;
                    for (int a = 0; a < 3; a++) {
                        for (int side = 0; side < 2; side++) {
                            if (side ? pos[a] == 0 : pos[a] == L0->m[a] - 1) continue;
                            const uint32_t v = side ? c - st[a] : c + st[a];
                            if (L0->id[v] == 0.0f) continue;
                            for (int q = 0; q < 4; q++) sum[q] += in[q][v];
                            cnt++;
                        }
                    }
                    Q[0][c] = cnt ? 1.0f : 0.0f;
                    for (int q = 0; q < 4; q++) {
                        const double v = cnt ? cq[q] * sum[q] / cnt : 0.0;
                        Q[1 + q][c] = fabs(v) < 1e30 ? (float)v : 0.0f;
                    }
                }
    }

    /* Voxels: trilinear between valid solve-cell centres (weighted by the valid flags). */
    {
        const int32_t nn[3] = {nx, ny, nz}, mm[3] = {m0, m1, m2};
        int32_t off = 0;
        for (int a = 0; a < 3; a++) {
            for (int32_t i = 0; i < nn[a]; i++) {
                const double uu = ((double)i + 0.5) / (double)fa[a] - 0.5, fl = floor(uu);
                int32_t i0 = (int32_t)fl;
                double fr = uu - fl;
                if (i0 < 0) { i0 = 0; fr = 0.0; }
                if (i0 >= mm[a] - 1) { i0 = mm[a] - 1; fr = 0.0; }
                Y.tab_i[off + i] = i0;
                Y.tab_f[off + i] = (float)fr;
            }
            off += nn[a];
        }
    }
    const int32_t *ti = Y.tab_i, *tj = Y.tab_i + nx, *tk = Y.tab_i + nx + ny;
    const float *tfx = Y.tab_f, *tfy = Y.tab_f + nx, *tfz = Y.tab_f + nx + ny;
    const uint32_t mp = (uint32_t)m0 * (uint32_t)m1;
    float *pl = Y.plane, *rw = Y.row;
    idx = 0;
    for (int32_t k = 0; k < nz; k++) {
        {
            /* the solve plane at this voxel's z: lerp of planes k0 and k1 */
            const uint32_t k0 = (uint32_t)tk[k], k1 = k0 + (tfz[k] > 0.0f ? 1u : 0u);
            const float fz = tfz[k], gz = 1.0f - fz;
            const uint32_t o0 = k0 * mp, o1 = k1 * mp;
            for (int q = 0; q < MS_PLANES; q++) {
                const float *src = Q[q];
                float *dst = pl + (uint32_t)q * mp;
                for (uint32_t e = 0; e < mp; e++) dst[e] = gz * src[o0 + e] + fz * src[o1 + e];
            }
        }
        for (int32_t j = 0; j < ny; j++) {
            {
                const uint32_t j0 = (uint32_t)tj[j], j1 = j0 + (tfy[j] > 0.0f ? 1u : 0u);
                const float fy = tfy[j], gy = 1.0f - fy;
                const uint32_t o0 = j0 * (uint32_t)m0, o1 = j1 * (uint32_t)m0;
                for (uint32_t q = 0; q < MS_PLANES; q++)
                    for (uint32_t e = 0; e < (uint32_t)m0; e++)
                        rw[q * (uint32_t)m0 + e] = gy * pl[q * mp + o0 + e] + fy * pl[q * mp + o1 + e];
            }
            const float *rW = rw;
            {
                /* a row with no valid cell is all zero */
                int any = 0;
                for (int32_t q = 0; q < m0 && !any; q++) any = rW[q] > 0.0f;
                if (!any) {
                    memset(out + (size_t)CV_MS_CHANNELS * idx, 0, (size_t)CV_MS_CHANNELS * (size_t)nx * sizeof(float));
                    idx += (uint32_t)nx;
                    continue;
                }
            }
            for (int32_t i = 0; i < nx; i++, idx++) {
                const uint32_t i0 = (uint32_t)ti[i], i1 = i0 + (tfx[i] > 0.0f ? 1u : 0u);
                const float fx = tfx[i], gx = 1.0f - fx;
                const float ws = gx * rW[i0] + fx * rW[i1];
                float *o = out + (size_t)CV_MS_CHANNELS * idx;
                if (!(ws > 0.0f)) { o[0] = o[1] = o[2] = o[3] = 0.0f; continue; }
                const float iw = 1.0f / ws;
                for (uint32_t q = 0; q < 4; q++) {
                    const float *r = rw + (q + 1) * (uint32_t)m0;
                    o[q] = (gx * r[i0] + fx * r[i1]) * iw;
                }
                if (!(o[0] >= 0.0f)) o[0] = 0.0f;
            }
        }
    }
    return CV_OK;
}
