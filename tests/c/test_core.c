/* Native unit tests of the C core. Independent checks: analytic cases, a memoised recursion
 * over the upstream graph (no sorting at all), and the blur formula with atan2/tan.
 * Prints "N passed, N failed" and exits non-zero on any failure. */
#define _DEFAULT_SOURCE /* M_PI */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cloudview.h"

#include "check.h"

static const double C_THESIS = 0.375 * (1.0 - 0.88622692545275801365);

typedef struct {
    int nx, ny, nz;
    uint32_t n;
    float *rho, *T, *I;
    void *work;
    size_t work_bytes;
} grid;

static grid grid_new(int nx, int ny, int nz) {
    grid g = {nx, ny, nz, cv_voxel_count(nx, ny, nz), 0, 0, 0, 0, 0};
    g.rho = calloc(g.n, 4);
    g.T = calloc(g.n, 4);
    g.I = calloc(g.n, 4);
    g.work_bytes = cv_thesis_work_bytes(nx, ny, nz);
    g.work = malloc(g.work_bytes);
    return g;
}

static void grid_free(grid *g) {
    free(g->rho); free(g->T); free(g->I); free(g->work);
}

static int shade(grid *g, int kind, double x, double y, double z, int order) {
    return cv_shade_thesis(g->rho, g->nx, g->ny, g->nz, NULL, kind, x, y, z, order, g->T, g->I, g->work, g->work_bytes);
}

static uint32_t rng_state = 12345u;
static double rnd(void) {
    rng_state ^= rng_state << 13; rng_state ^= rng_state >> 17; rng_state ^= rng_state << 5;
    return rng_state / 4294967296.0;
}

static double centre(int i, int n, double h) { return ((double)i + 0.5) * h - (double)n * h * 0.5; }

/* --- independent reference: memoised recursion over the upstream graph ------------------ */
typedef struct {
    const grid *g;
    int kind;
    double L[3];
    double h;
    double *avg; /* NAN = not computed yet */
} ref_ctx;

static void ref_pos(const ref_ctx *r, int i, int j, int k, double K[3]) {
    K[0] = centre(i, r->g->nx, r->h); K[1] = centre(j, r->g->ny, r->h); K[2] = centre(k, r->g->nz, r->h);
}

static double ref_rho(const grid *g, uint32_t idx) {
    float v = g->rho[idx];
    return !(v > 0.0f) ? 0.0 : (v > 1.0f ? 1.0 : v);
}

/* Upstream test exactly as the issue states it: (N-K).(N+K-2L) < 0, or (N-K).u > 0. */
static int ref_upstream(const ref_ctx *r, const double N[3], const double K[3]) {
    double s = 0.0;
    for (int a = 0; a < 3; a++) {
        double d = N[a] - K[a];
        s += r->kind == CV_LIGHT_POINT ? d * (N[a] + K[a] - 2.0 * r->L[a]) : -d * r->L[a];
    }
    return s < 0.0;
}

static double ref_avg(ref_ctx *r, int i, int j, int k) {
    const grid *g = r->g;
    uint32_t idx = (uint32_t)i + (uint32_t)g->nx * ((uint32_t)j + (uint32_t)g->ny * (uint32_t)k);
    if (!isnan(r->avg[idx])) return r->avg[idx];
    double K[3], N[3], sum = 0.0;
    int cnt = 0;
    ref_pos(r, i, j, k, K);
    for (int dk = -1; dk <= 1; dk++)
        for (int dj = -1; dj <= 1; dj++)
            for (int di = -1; di <= 1; di++) {
                int a = i + di, b = j + dj, c = k + dk;
                if (!(di | dj | dk) || a < 0 || b < 0 || c < 0 || a >= g->nx || b >= g->ny || c >= g->nz) continue;
                ref_pos(r, a, b, c, N);
                if (!ref_upstream(r, N, K)) continue;
                uint32_t nidx = (uint32_t)a + (uint32_t)g->nx * ((uint32_t)b + (uint32_t)g->ny * (uint32_t)c);
                sum += (1.0 - C_THESIS * ref_rho(g, nidx)) * ref_avg(r, a, b, c);
                cnt++;
            }
    return r->avg[idx] = cnt ? sum / cnt : 1.0;
}

/* Compares the core (order `order`) with the recursion; returns the max abs error of T and I. */
static void compare_with_reference(grid *g, int kind, double x, double y, double z, int order,
                                   double *errT, double *errI) {
    ref_ctx r = {g, kind, {x, y, z}, 0, 0};
    if (kind == CV_LIGHT_DIRECTIONAL) {
        double len = sqrt(x * x + y * y + z * z);
        r.L[0] = x / len; r.L[1] = y / len; r.L[2] = z / len;
    }
    int nmax = g->nx > g->ny ? (g->nx > g->nz ? g->nx : g->nz) : (g->ny > g->nz ? g->ny : g->nz);
    r.h = 2.0 / nmax;
    r.avg = malloc(sizeof(double) * g->n);
    for (uint32_t q = 0; q < g->n; q++) r.avg[q] = NAN;
    int err = shade(g, kind, x, y, z, order);
    CHECK(err == CV_OK, "shade returned %d", err);
    *errT = 0; *errI = 0;
    uint32_t idx = 0;
    for (int k = 0; k < g->nz; k++)
        for (int j = 0; j < g->ny; j++)
            for (int i = 0; i < g->nx; i++, idx++) {
                double avg = ref_avg(&r, i, j, k), K[3];
                ref_pos(&r, i, j, k, K);
                double rho = ref_rho(g, idx);
                double B;
                if (kind == CV_LIGHT_POINT) {
                    double d[3] = {x - K[0], y - K[1], z - K[2]};
                    double cr[3] = {y * d[2] - z * d[1], z * d[0] - x * d[2], x * d[1] - y * d[0]};
                    double theta = atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]),
                                         x * d[0] + y * d[1] + z * d[2]);
                    double a = 1.5 * theta < M_PI / 3 ? 1.5 * theta : M_PI / 3;
                    B = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * tan(a);
                } else {
                    double p = K[0] * r.L[0] + K[1] * r.L[1] + K[2] * r.L[2];
                    double e[3] = {K[0] - p * r.L[0], K[1] - p * r.L[1], K[2] - p * r.L[2]};
                    B = 1.5 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                }
                double I = (1.0 - exp(-avg * rho)) * (1.0 + B);
                double eT = fabs(avg - g->T[idx]), eI = fabs(I - g->I[idx]) / (1.0 + B);
                if (eT > *errT) *errT = eT;
                if (eI > *errI) *errI = eI;
            }
    free(r.avg);
}

/* ------------------------------------------------------------------------------------------ */

static void test_voxel_count(void) {
    CHECK(cv_voxel_count(2, 3, 4) == 24, "2x3x4");
    CHECK(cv_voxel_count(0, 3, 4) == 0, "zero dim");
    CHECK(cv_voxel_count(-1, 3, 4) == 0, "negative dim");
    CHECK(cv_voxel_count(65536, 65536, 1) == 0, "2^32 overflows");
    CHECK(cv_voxel_count(65536, 65535, 1) == 65536u * 65535u, "just under 2^32");
    CHECK(cv_voxel_count(2000, 2000, 2000) == 0, "8e9 overflows");
    CHECK(cv_thesis_work_bytes(0, 1, 1) == 0, "work bytes of invalid dims");
    CHECK(cv_thesis_work_bytes(64, 64, 64) >= 4u * 64 * 64 * 64, "work holds the order");
    CHECK(cv_thesis_work_bytes(64, 64, 64) <= 4u * 64 * 64 * 64 + 65536, "work is ~4 bytes/voxel");
}

static void test_sanitize(void) {
    float v[8] = {0.5f, NAN, INFINITY, -INFINITY, -0.25f, 1.5f, 0.0f, 1.0f};
    uint32_t replaced = 99, clamped = 99;
    CHECK(cv_sanitize(v, 8, &replaced, &clamped) == CV_OK, "sanitize ok");
    float want[8] = {0.5f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 1.0f};
    for (int i = 0; i < 8; i++) CHECK(v[i] == want[i], "sanitize value %d: %g", i, v[i]);
    CHECK(replaced == 3, "replaced %u", replaced);
    CHECK(clamped == 2, "clamped %u", clamped);
    CHECK(cv_sanitize(NULL, 1, NULL, NULL) == CV_ERR_NULL, "null");
}

static void test_errors(void) {
    grid g = grid_new(4, 4, 4);
    CHECK(shade(&g, CV_LIGHT_POINT, NAN, 0, 0, CV_ORDER_RADIX) == CV_ERR_LIGHT, "NaN light");
    CHECK(shade(&g, CV_LIGHT_POINT, INFINITY, 0, 0, CV_ORDER_RADIX) == CV_ERR_LIGHT, "Inf light");
    CHECK(shade(&g, CV_LIGHT_DIRECTIONAL, 0, 0, 0, CV_ORDER_RADIX) == CV_ERR_LIGHT, "zero sun");
    CHECK(shade(&g, 7, 0, 0, 5, CV_ORDER_RADIX) == CV_ERR_KIND, "bad kind");
    CHECK(shade(&g, CV_LIGHT_POINT, 0, 0, 5, 9) == CV_ERR_ORDER, "bad order");
    CHECK(cv_shade_thesis(g.rho, 4, 4, 4, NULL, 0, 0, 0, 5, 1, g.T, g.I, g.work, g.work_bytes - 1) == CV_ERR_WORK, "small work");
    CHECK(cv_shade_thesis(g.rho, 4, 0, 4, NULL, 0, 0, 0, 5, 1, g.T, g.I, g.work, g.work_bytes) == CV_ERR_DIMS, "bad dims");
    CHECK(cv_shade_thesis(NULL, 4, 4, 4, NULL, 0, 0, 0, 5, 1, g.T, g.I, g.work, g.work_bytes) == CV_ERR_NULL, "null density");
    CHECK(shade(&g, CV_LIGHT_DIRECTIONAL, 1e-300, 0, 1e-300, CV_ORDER_RADIX) == CV_OK, "tiny sun vector normalises");
    CHECK(shade(&g, CV_LIGHT_DIRECTIONAL, 1e300, 1e300, 0, CV_ORDER_RADIX) == CV_OK, "huge sun vector normalises");
    grid_free(&g);
}

static void test_single_voxel(void) {
    grid g = grid_new(1, 1, 1);
    g.rho[0] = 0.7f;
    CHECK(shade(&g, CV_LIGHT_POINT, 0, 50, 0, CV_ORDER_RADIX) == CV_OK, "1x1x1");
    /* The voxel centre is the origin: theta = 0, B = 0. No neighbours: alpha_avg = 1. */
    CHECK(g.T[0] == 1.0f, "T = 1, got %g", g.T[0]);
    CHECK(fabs(g.I[0] - (1.0 - exp(-0.7f))) < 1e-6, "I = 1 - exp(-rho), got %g", g.I[0]);
    grid_free(&g);
}

static void test_column(void) {
    /* 1x1xN column, sun straight above: each voxel's only upstream neighbour is the one above,
     * so T_k = prod_{m > k} (1 - c rho_m) exactly. Non-dyadic sizes too (voxel size 2/N). */
    const int sizes[] = {64, 48, 37};
    for (int s = 0; s < 3; s++) {
    const int n = sizes[s];
    grid g = grid_new(1, 1, n);
    for (int k = 0; k < n; k++) g.rho[k] = (float)rnd();
    for (int order = 0; order < 3; order++) {
        CHECK(shade(&g, CV_LIGHT_DIRECTIONAL, 0, 0, 1, order) == CV_OK, "column");
        double T = 1.0, worst = 0.0;
        for (int k = n - 1; k >= 0; k--) {
            double e = fabs(g.T[k] - T);
            if (e > worst) worst = e;
            double B = 0.0; /* on the axis */
            double I = (1.0 - exp(-T * g.rho[k])) * (1.0 + B);
            CHECK(fabs(g.I[k] - I) < 1e-6, "column I[%d] %g vs %g", k, g.I[k], I);
            T *= 1.0 - C_THESIS * g.rho[k];
        }
        CHECK(worst < 1e-6, "column %d, order %d: max |T - product| = %g", n, order, worst);
    }
    grid_free(&g);
    }
}

static void test_empty_and_full(void) {
    grid g = grid_new(9, 7, 5);
    CHECK(shade(&g, CV_LIGHT_POINT, 3, -40, 20, CV_ORDER_QUICK) == CV_OK, "empty");
    int ok = 1;
    for (uint32_t q = 0; q < g.n; q++) ok &= g.T[q] == 1.0f && g.I[q] == 0.0f;
    CHECK(ok, "empty grid: T = 1 and I = 0 everywhere");
    for (uint32_t q = 0; q < g.n; q++) g.rho[q] = 1.0f;
    CHECK(shade(&g, CV_LIGHT_POINT, 3, -40, 20, CV_ORDER_RADIX) == CV_OK, "full");
    float mn = 2, mx = -1;
    for (uint32_t q = 0; q < g.n; q++) { if (g.T[q] < mn) mn = g.T[q]; if (g.T[q] > mx) mx = g.T[q]; }
    CHECK(mx == 1.0f && mn > 0.0f && mn < 1.0f, "full grid: T in (0, 1], got [%g, %g]", mn, mx);
    grid_free(&g);
}

static void test_against_recursion(void) {
    struct { int nx, ny, nz; int kind; double x, y, z; } cases[] = {
        {8, 8, 8, CV_LIGHT_POINT, 0, 50, 0},
        {8, 8, 8, CV_LIGHT_POINT, 3.3, -1.7, 2.9},
        {7, 5, 9, CV_LIGHT_POINT, 0.21, -0.13, 0.37},   /* inside the grid */
        {6, 9, 4, CV_LIGHT_POINT, 1e6 * 0.3, 1e6 * 0.5, 1e6 * 0.81},
        {8, 8, 8, CV_LIGHT_DIRECTIONAL, 0.31, 0.53, 0.79},
        {10, 3, 7, CV_LIGHT_DIRECTIONAL, -0.2, 0.9, -0.4},
        {8, 8, 8, CV_LIGHT_DIRECTIONAL, 0, 0, 1},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        grid g = grid_new(cases[c].nx, cases[c].ny, cases[c].nz);
        for (uint32_t q = 0; q < g.n; q++) g.rho[q] = rnd() < 0.2 ? 0.0f : (float)rnd();
        for (int order = 0; order < 2; order++) {
            double eT, eI;
            compare_with_reference(&g, cases[c].kind, cases[c].x, cases[c].y, cases[c].z, order, &eT, &eI);
            CHECK(eT < 1e-5 && eI < 1e-5, "case %zu order %d vs recursion: T err %g, I err %g", c, order, eT, eI);
        }
        grid_free(&g);
    }
}

static void test_orders_identical(void) {
    const double lights[][4] = {
        {0, 0, 50, 0}, {0, 40, 30, 10}, {0, 1.01, 0, 0}, {0, 0.1, 0.2, -0.05}, {0, 1e9, 1e9 * 0.7, -1e9 * 0.2},
        {0, 0, 0, 0}, {1, 0, 0, 1}, {1, 1, 1, 1}, {1, 0.31, -0.53, 0.79},
    };
    /* 128x128x64 = 2^20 voxels takes the radix sort's large-grid path (24-bit keys). */
    const int dims[][3] = {{32, 32, 32}, {17, 5, 23}, {1, 1, 64}, {64, 1, 1}, {200, 3, 7}, {128, 128, 64}};
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        grid g = grid_new(dims[d][0], dims[d][1], dims[d][2]);
        for (uint32_t q = 0; q < g.n; q++) g.rho[q] = rnd() < 0.3 ? 0.0f : (float)rnd();
        float *T0 = malloc(4 * g.n), *I0 = malloc(4 * g.n);
        for (size_t l = 0; l < sizeof lights / sizeof lights[0]; l++) {
            if (g.n > 100000 && l % 3) continue; /* the large grid: three lights are enough */
            shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], CV_ORDER_QUICK);
            memcpy(T0, g.T, 4 * g.n);
            memcpy(I0, g.I, 4 * g.n);
            shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], CV_ORDER_RADIX);
            CHECK(!memcmp(T0, g.T, 4 * g.n) && !memcmp(I0, g.I, 4 * g.n),
                  "quick and radix differ: grid %d %d %d, light %zu", dims[d][0], dims[d][1], dims[d][2], l);
        }
        free(T0); free(I0);
        grid_free(&g);
    }
}

static void test_blur(void) {
    /* Against atan2/tan wherever 1.5 theta <= 60 deg, and the clamp elsewhere. */
    double worst = 0.0;
    int clamp_ok = 1, nonneg = 1;
    for (int t = 0; t < 20000; t++) {
        double L[3] = {(rnd() - 0.5) * 8, (rnd() - 0.5) * 8, (rnd() - 0.5) * 8};
        double K[3] = {rnd() * 2 - 1, rnd() * 2 - 1, rnd() * 2 - 1};
        double d[3] = {L[0] - K[0], L[1] - K[1], L[2] - K[2]};
        double cr[3] = {L[1] * d[2] - L[2] * d[1], L[2] * d[0] - L[0] * d[2], L[0] * d[1] - L[1] * d[0]};
        double theta = atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]), L[0] * d[0] + L[1] * d[1] + L[2] * d[2]);
        double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        double B = cv_thesis_blur(CV_LIGHT_POINT, L[0], L[1], L[2], K[0], K[1], K[2]);
        nonneg &= B >= 0.0 && isfinite(B);
        if (1.5 * theta <= M_PI / 3 - 1e-9) {
            double want = dn * tan(1.5 * theta);
            double e = fabs(B - want) / (1.0 + want);
            if (e > worst) worst = e;
        } else if (1.5 * theta > M_PI / 3 + 1e-9) {
            clamp_ok &= fabs(B - dn * sqrt(3.0)) <= 1e-12 * (1.0 + dn);
        }
    }
    CHECK(worst < 1e-12, "blur vs |d| tan(1.5 theta): relative error %g", worst);
    CHECK(clamp_ok, "blur clamps to |d| tan(60 deg) past 1.5 theta = 60 deg");
    CHECK(nonneg, "blur finite and non-negative");
    /* Continuity across the clamp: approach theta = 40 deg from both sides. */
    double a = 40.0 * M_PI / 180.0, r = 30.0;
    double Lp[3] = {0, 0, r};
    for (int s = -1; s <= 1; s += 2) {
        double th = a + s * 1e-7;
        /* K on a ray from L at angle th from the L axis, at distance 29 from L */
        double K[3] = {29.0 * sin(th), 0, r - 29.0 * cos(th)};
        /* angle between L and d = L - K is th by construction */
        double B = cv_thesis_blur(CV_LIGHT_POINT, Lp[0], Lp[1], Lp[2], K[0], K[1], K[2]);
        CHECK(fabs(B - 29.0 * sqrt(3.0)) < 1e-4, "continuous at the clamp (side %d): %g", s, B);
    }
    /* Light at the origin: theta = 0 by convention, B = 0. Voxel at the light: B = 0. */
    CHECK(cv_thesis_blur(CV_LIGHT_POINT, 0, 0, 0, 0.3, 0.2, 0.1) == 0.0, "L = 0");
    CHECK(cv_thesis_blur(CV_LIGHT_POINT, 0.3, 0.2, 0.1, 0.3, 0.2, 0.1) == 0.0, "K = L");
    /* Far light converges to the directional limit 1.5 |K_perp|. */
    double u[3] = {0.31, 0.53, 0.79}, len = sqrt(0.31 * 0.31 + 0.53 * 0.53 + 0.79 * 0.79);
    double K[3] = {0.4, -0.7, 0.2};
    double Bd = cv_thesis_blur(CV_LIGHT_DIRECTIONAL, u[0], u[1], u[2], K[0], K[1], K[2]);
    double prev = INFINITY;
    for (double R = 1e2; R <= 1e9; R *= 10) {
        double Bp = cv_thesis_blur(CV_LIGHT_POINT, R * u[0] / len, R * u[1] / len, R * u[2] / len, K[0], K[1], K[2]);
        double e = fabs(Bp - Bd);
        CHECK(e <= prev * 0.2 || e < 1e-9, "blur converges to directional: R %g err %g", R, e);
        prev = e;
    }
    CHECK(prev < 1e-7, "blur at 1e9 within 1e-7 of directional: %g", prev);
}

static void test_extremes(void) {
    const int dims[][3] = {{1, 1, 1}, {1, 1, 64}, {64, 1, 1}, {200, 3, 7}, {16, 16, 16}};
    const double dist[] = {1.01, 2, 25, 75, 1e2, 1e3, 1e6, 1e9};
    const double dirs[][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {1, 1, 1}, {-1, 1, -1}, {0.5772156649, 0.3183098862, -0.7071067812}};
    int all_ok = 1;
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        grid g = grid_new(dims[d][0], dims[d][1], dims[d][2]);
        for (int fill = 0; fill < 3; fill++) {
            for (uint32_t q = 0; q < g.n; q++)
                g.rho[q] = fill == 0 ? 0.0f : fill == 1 ? 1.0f : (q % 7 == 0 ? NAN : q % 11 == 0 ? INFINITY : (float)rnd());
            for (size_t a = 0; a < sizeof dirs / sizeof dirs[0]; a++) {
                double len = sqrt(dirs[a][0] * dirs[a][0] + dirs[a][1] * dirs[a][1] + dirs[a][2] * dirs[a][2]);
                for (int order = 0; order < 3; order++) {
                    for (size_t r = 0; r <= sizeof dist / sizeof dist[0]; r++) {
                        int kind = r == sizeof dist / sizeof dist[0] ? CV_LIGHT_DIRECTIONAL : CV_LIGHT_POINT;
                        double s = kind == CV_LIGHT_POINT ? dist[r] / len : 1.0;
                        int err = shade(&g, kind, dirs[a][0] * s, dirs[a][1] * s, dirs[a][2] * s, order);
                        int ok = err == CV_OK;
                        for (uint32_t q = 0; q < g.n && ok; q++)
                            ok = isfinite(g.T[q]) && g.T[q] >= 0.0f && g.T[q] <= 1.0f && isfinite(g.I[q]) && g.I[q] >= 0.0f;
                        if (!ok) printf("  extreme failed: dims %d %d %d fill %d dir %zu order %d r %zu\n",
                                        dims[d][0], dims[d][1], dims[d][2], fill, a, order, r);
                        all_ok &= ok;
                    }
                }
            }
        }
        grid_free(&g);
    }
    CHECK(all_ok, "all extreme cases finite, T in [0, 1], I >= 0");
}

static void test_thesis_physical(void) {
    /* c = 1, alpha = 1 - exp(-sigma_t rho h): down a column under a sun straight above, each
     * voxel's only upstream neighbour is the one above, so T_k = exp(-sigma_t h sum_{m>k} rho_m),
     * Beer-Lambert at voxel resolution. */
    const int n = 48;
    grid g = grid_new(1, 1, n);
    for (int k = 0; k < n; k++) g.rho[k] = (float)rnd();
    const double sigma = 7.5, h = 2.0 / n;
    for (int order = 0; order < 3; order++) {
        int err = cv_shade_thesis_physical(g.rho, 1, 1, n, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, sigma, order, g.T, g.I, g.work, g.work_bytes);
        CHECK(err == CV_OK, "thesis-physical returned %d", err);
        double tau = 0.0, worst = 0.0;
        for (int k = n - 1; k >= 0; k--) {
            double e = fabs(g.T[k] - exp(-sigma * h * tau)) / exp(-sigma * h * tau);
            if (e > worst) worst = e;
            tau += g.rho[k];
        }
        CHECK(worst < 1e-5, "thesis-physical column, order %d: relative error %g", order, worst);
    }
    CHECK(cv_shade_thesis_physical(g.rho, 1, 1, n, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, -1.0, 1, g.T, g.I, g.work, g.work_bytes) == CV_ERR_PARAM, "negative sigma_t");
    CHECK(cv_shade_thesis_physical(g.rho, 1, 1, n, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, NAN, 1, g.T, g.I, g.work, g.work_bytes) == CV_ERR_PARAM, "NaN sigma_t");
    grid_free(&g);
    /* sigma_t = 0: light passes everything; sigma_t = 1e4 through a full grid: 0 behind, finite. */
    grid f = grid_new(6, 6, 6);
    for (uint32_t q = 0; q < f.n; q++) f.rho[q] = 1.0f;
    cv_shade_thesis_physical(f.rho, 6, 6, 6, NULL, CV_LIGHT_POINT, 30, 20, 10, 0.0, CV_ORDER_RADIX, f.T, f.I, f.work, f.work_bytes);
    int ones = 1;
    for (uint32_t q = 0; q < f.n; q++) ones &= f.T[q] == 1.0f;
    CHECK(ones, "sigma_t 0: T = 1 everywhere");
    cv_shade_thesis_physical(f.rho, 6, 6, 6, NULL, CV_LIGHT_POINT, 30, 20, 10, 1e4, CV_ORDER_QUICK, f.T, f.I, f.work, f.work_bytes);
    int ok = 1;
    for (uint32_t q = 0; q < f.n; q++) ok &= isfinite(f.T[q]) && f.T[q] >= 0.0f && f.T[q] <= 1.0f;
    CHECK(ok && f.T[0] == 0.0f, "sigma_t 1e4: finite, far corner dark (%g)", f.T[0]);
    grid_free(&f);
}

int main(void) {
    test_voxel_count();
    test_sanitize();
    test_errors();
    test_single_voxel();
    test_column();
    test_empty_and_full();
    test_against_recursion();
    test_orders_identical();
    test_blur();
    test_extremes();
    test_thesis_physical();
    printf("core: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
