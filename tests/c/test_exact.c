/* Native unit tests of the exact reference transmittance (cv_shade_exact) and the empty-space
 * bricks (cv_brick_count, cv_build_bricks). Independent checks: analytic slabs, a sphere's
 * chords (convergence under refinement), a single dense voxel under a point light, hand-made
 * brick maps, and an independent reference integrator that integrates the trilinear density
 * exactly (Simpson's rule between the ray's crossings of the voxel-centre planes, where the
 * trilinear density along a line is a cubic).
 * Prints "exact: N passed, N failed" and exits non-zero on any failure.
 *
 * Timing mode (not part of the test run):
 *   test_exact --time N   shades an N^3 grid (a dense random field, then a sparse cloud with
 *                         and without bricks) under a sun at step_h 1, 0.5 and 0.25; prints
 *                         the median of 3 runs (one run above 64^3) in milliseconds. */
#define _DEFAULT_SOURCE /* clock_gettime */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cloudview.h"

#include "check.h"

enum { PT = CV_LIGHT_POINT, SUN = CV_LIGHT_DIRECTIONAL };

typedef struct {
    int nx, ny, nz;
    uint32_t n;
    double h;
    float *rho, *T;
    uint8_t *bricks;
} grid;

static grid grid_new(int nx, int ny, int nz) {
    grid g;
    g.nx = nx; g.ny = ny; g.nz = nz;
    g.n = cv_voxel_count(nx, ny, nz);
    int m = nx > ny ? (nx > nz ? nx : nz) : (ny > nz ? ny : nz);
    g.h = 2.0 / m;
    g.rho = calloc(g.n, 4);
    g.T = calloc(g.n, 4);
    g.bricks = calloc(cv_brick_count(nx, ny, nz) + 1, 1);
    return g;
}

static void grid_free(grid *g) { free(g->rho); free(g->T); free(g->bricks); }

static uint32_t at(const grid *g, int i, int j, int k) {
    return (uint32_t)i + (uint32_t)g->nx * ((uint32_t)j + (uint32_t)g->ny * (uint32_t)k);
}

static double centre(int i, int n, double h) { return ((double)i + 0.5) * h - (double)n * h * 0.5; }

static int shade(grid *g, int kind, double x, double y, double z, double sigma, double step, int bricks) {
    if (bricks) cv_build_bricks(g->rho, g->nx, g->ny, g->nz, g->bricks, NULL);
    return cv_shade_exact(g->rho, g->nx, g->ny, g->nz, NULL, kind, x, y, z, sigma, step,
                          bricks ? g->bricks : NULL, NULL, 0, g->T);
}

static uint32_t rng_state = 2463534242u;
static double rnd(void) {
    rng_state ^= rng_state << 13; rng_state ^= rng_state >> 17; rng_state ^= rng_state << 5;
    return rng_state / 4294967296.0;
}

/* A sparse cloud: a few thresholded Gaussian blobs (most voxels exactly 0) and a few isolated
 * voxels, with non-uniform values. */
static void sparse_cloud(grid *g, int blobs) {
    double c[8][4];
    for (int b = 0; b < blobs; b++) {
        for (int a = 0; a < 3; a++) c[b][a] = rnd() * 1.4 - 0.7;
        c[b][3] = 0.08 + 0.12 * rnd();
    }
    for (int k = 0; k < g->nz; k++)
        for (int j = 0; j < g->ny; j++)
            for (int i = 0; i < g->nx; i++) {
                double x = centre(i, g->nx, g->h), y = centre(j, g->ny, g->h), z = centre(k, g->nz, g->h), v = 0;
                for (int b = 0; b < blobs; b++) {
                    double d2 = (x - c[b][0]) * (x - c[b][0]) + (y - c[b][1]) * (y - c[b][1]) + (z - c[b][2]) * (z - c[b][2]);
                    v += exp(-d2 / (c[b][3] * c[b][3]));
                }
                v = 1.25 * v - 0.25;
                g->rho[at(g, i, j, k)] = v > 0 ? (float)v : 0.0f;
            }
    for (int s = 0; s < 6; s++) g->rho[(uint32_t)(rnd() * g->n) % g->n] = (float)(0.2 + 0.8 * rnd());
}

/* --- independent reference: exact integral of the trilinear density along a segment ----- */
static double ref_density(const grid *g, const double p[3]) {
    const int n[3] = {g->nx, g->ny, g->nz};
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; a++) {
        double u = (p[a] + n[a] * g->h * 0.5) / g->h - 0.5;
        if (u <= 0) { i0[a] = i1[a] = 0; f[a] = 0; }
        else if (u >= n[a] - 1) { i0[a] = i1[a] = n[a] - 1; f[a] = 0; }
        else { i0[a] = (int)floor(u); i1[a] = i0[a] + 1; f[a] = u - i0[a]; }
    }
    double s = 0;
    for (int c = 0; c < 8; c++) {
        int ii = c & 1 ? i1[0] : i0[0], jj = c & 2 ? i1[1] : i0[1], kk = c & 4 ? i1[2] : i0[2];
        double w = (c & 1 ? f[0] : 1 - f[0]) * (c & 2 ? f[1] : 1 - f[1]) * (c & 4 ? f[2] : 1 - f[2]);
        float v = g->rho[at(g, ii, jj, kk)];
        double r = !(v > 0) ? 0 : v > 1 ? 1 : v;
        s += w * r;
    }
    return s;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Integral of rho (world units) from voxel (i, j, k)'s centre toward the light. */
static double ref_depth(const grid *g, int i, int j, int k, int kind, double lx, double ly, double lz) {
    const int n[3] = {g->nx, g->ny, g->nz};
    const double K[3] = {centre(i, g->nx, g->h), centre(j, g->ny, g->h), centre(k, g->nz, g->h)};
    double w[3], len, tend = INFINITY;
    if (kind == SUN) {
        len = sqrt(lx * lx + ly * ly + lz * lz);
        w[0] = lx / len; w[1] = ly / len; w[2] = lz / len;
    } else {
        double d[3] = {lx - K[0], ly - K[1], lz - K[2]};
        len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (len == 0) return 0;
        for (int a = 0; a < 3; a++) w[a] = d[a] / len;
        tend = len;
    }
    for (int a = 0; a < 3; a++) {
        double e = n[a] * g->h * 0.5;
        if (w[a] > 0) tend = fmin(tend, (e - K[a]) / w[a]);
        if (w[a] < 0) tend = fmin(tend, (-e - K[a]) / w[a]);
    }
    int cap = 2 * (g->nx + g->ny + g->nz) + 4, m = 0;
    double *t = malloc(sizeof(double) * (size_t)cap);
    t[m++] = 0;
    t[m++] = tend;
    for (int a = 0; a < 3; a++) {
        if (w[a] == 0) continue;
        for (int c = 0; c < n[a]; c++) {
            double tc = (centre(c, n[a], g->h) - K[a]) / w[a];
            if (tc > 0 && tc < tend) t[m++] = tc;
        }
    }
    qsort(t, (size_t)m, sizeof(double), cmp_double);
    double s = 0;
    for (int q = 0; q + 1 < m; q++) {
        double a = t[q], b = t[q + 1], fa[3], fm[3], fb[3], mid = 0.5 * (a + b);
        if (b <= a) continue;
        for (int c = 0; c < 3; c++) { fa[c] = K[c] + a * w[c]; fm[c] = K[c] + mid * w[c]; fb[c] = K[c] + b * w[c]; }
        s += (b - a) / 6 * (ref_density(g, fa) + 4 * ref_density(g, fm) + ref_density(g, fb));
    }
    free(t);
    return s;
}

static int all_valid(const float *T, uint32_t n) {
    for (uint32_t q = 0; q < n; q++) if (!(T[q] >= 0.0f && T[q] <= 1.0f)) return 0;
    return 1;
}

/* ---------------------------------------------------------------------------------------- */

static void test_brick_count(void) {
    CHECK(cv_brick_count(8, 8, 8) == 1, "8^3");
    CHECK(cv_brick_count(9, 8, 8) == 2, "9x8x8");
    CHECK(cv_brick_count(17, 1, 1) == 3, "17x1x1");
    CHECK(cv_brick_count(1, 1, 1) == 1, "1^3");
    CHECK(cv_brick_count(3, 200, 7) == 25, "3x200x7");
    CHECK(cv_brick_count(256, 256, 8) == 1024, "256x256x8");
    CHECK(cv_brick_count(0, 1, 1) == 0 && cv_brick_count(1, -3, 1) == 0, "bad dims");
    CHECK(cv_brick_count(65536, 65536, 2) == 0, "more than 2^32 voxels");
}

static void test_build_bricks(void) {
    /* 20x9x3: bricks 3x2x1 (index bx + 3 by). */
    grid g = grid_new(20, 9, 3);
    int32_t bb[6];
    uint8_t *b = g.bricks;
    memset(b, 7, 6);
    int err = cv_build_bricks(g.rho, 20, 9, 3, b, bb);
    CHECK(err == CV_OK, "build returned %d", err);
    CHECK(!b[0] && !b[1] && !b[2] && !b[3] && !b[4] && !b[5], "empty grid: no bricks");
    CHECK(bb[0] == -1 && bb[1] == -1 && bb[2] == -1 && bb[3] == -1 && bb[4] == -1 && bb[5] == -1, "empty bbox");
    CHECK(cv_build_bricks(g.rho, 20, 9, 3, b, NULL) == CV_OK, "bbox may be NULL");

    /* (7, 8, 1): voxels 6..8 x 7..8 x 0..2 reach bricks bx 0-1, by 0-1. */
    g.rho[at(&g, 7, 8, 1)] = 0.5f;
    g.rho[at(&g, 16, 0, 2)] = NAN;      /* reads as 0 */
    g.rho[at(&g, 12, 2, 0)] = -1.0f;    /* reads as 0 */
    g.rho[at(&g, 3, 3, 0)] = -INFINITY; /* reads as 0 */
    err = cv_build_bricks(g.rho, 20, 9, 3, b, bb);
    CHECK(err == CV_OK && b[0] == 1 && b[1] == 1 && b[2] == 0 && b[3] == 1 && b[4] == 1 && b[5] == 0,
          "one voxel at a brick corner: %d %d %d / %d %d %d", b[0], b[1], b[2], b[3], b[4], b[5]);
    CHECK(bb[0] == 7 && bb[1] == 8 && bb[2] == 1 && bb[3] == 7 && bb[4] == 8 && bb[5] == 1, "bbox of one voxel");

    /* (19, 4, 0), value 2 (reads as 1): voxels 18..19 x 3..5 -> brick (2, 0) only. */
    g.rho[at(&g, 19, 4, 0)] = 2.0f;
    err = cv_build_bricks(g.rho, 20, 9, 3, b, bb);
    CHECK(err == CV_OK && b[0] == 1 && b[1] == 1 && b[2] == 1 && b[3] == 1 && b[4] == 1 && b[5] == 0,
          "second voxel: %d %d %d / %d %d %d", b[0], b[1], b[2], b[3], b[4], b[5]);
    CHECK(bb[0] == 7 && bb[1] == 4 && bb[2] == 0 && bb[3] == 19 && bb[4] == 8 && bb[5] == 1,
          "bbox %d %d %d %d %d %d", bb[0], bb[1], bb[2], bb[3], bb[4], bb[5]);
    grid_free(&g);

    /* 24x8x8: a voxel in the middle of brick 1 reaches no other brick; one at local x = 7 of
     * brick 1 reaches brick 2; local x = 0 of brick 1 reaches brick 0. */
    g = grid_new(24, 8, 8);
    g.rho[at(&g, 12, 4, 4)] = 1e-30f;
    cv_build_bricks(g.rho, 24, 8, 8, g.bricks, bb);
    CHECK(g.bricks[0] == 0 && g.bricks[1] == 1 && g.bricks[2] == 0, "interior voxel");
    g.rho[at(&g, 12, 4, 4)] = 0; g.rho[at(&g, 15, 0, 7)] = 1;
    cv_build_bricks(g.rho, 24, 8, 8, g.bricks, bb);
    CHECK(g.bricks[0] == 0 && g.bricks[1] == 1 && g.bricks[2] == 1, "voxel at x = 15");
    g.rho[at(&g, 15, 0, 7)] = 0; g.rho[at(&g, 8, 7, 0)] = 1;
    cv_build_bricks(g.rho, 24, 8, 8, g.bricks, bb);
    CHECK(g.bricks[0] == 1 && g.bricks[1] == 1 && g.bricks[2] == 0, "voxel at x = 8");
    grid_free(&g);

    /* Brute force on a random sparse grid: brick b is set iff some voxel within one voxel of
     * it has rho > 0. */
    g = grid_new(27, 18, 11);
    for (uint32_t q = 0; q < g.n; q++) g.rho[q] = rnd() < 0.01 ? (float)rnd() : 0.0f;
    cv_build_bricks(g.rho, g.nx, g.ny, g.nz, g.bricks, bb);
    int bad = 0, bnx = 4, bny = 3, bnz = 2;
    for (int bz = 0; bz < bnz; bz++)
        for (int by = 0; by < bny; by++)
            for (int bx = 0; bx < bnx; bx++) {
                int want = 0;
                for (int k = 8 * bz - 1; k <= 8 * bz + 8; k++)
                    for (int j = 8 * by - 1; j <= 8 * by + 8; j++)
                        for (int i = 8 * bx - 1; i <= 8 * bx + 8; i++)
                            if (i >= 0 && j >= 0 && k >= 0 && i < g.nx && j < g.ny && k < g.nz && g.rho[at(&g, i, j, k)] > 0) want = 1;
                if (g.bricks[bx + bnx * (by + bny * bz)] != want) bad++;
            }
    CHECK(bad == 0, "random grid: %d bricks wrong", bad);
    grid_free(&g);

    uint8_t one;
    float v = 1;
    CHECK(cv_build_bricks(NULL, 1, 1, 1, &one, NULL) == CV_ERR_NULL, "NULL density");
    CHECK(cv_build_bricks(&v, 1, 1, 1, NULL, NULL) == CV_ERR_NULL, "NULL bricks");
    CHECK(cv_build_bricks(&v, 0, 1, 1, &one, NULL) == CV_ERR_DIMS, "bad dims");
    CHECK(cv_build_bricks(&v, 1, 1, 1, &one, NULL) == CV_OK && one == 1, "1^3");
}

static void test_empty(void) {
    grid g = grid_new(10, 9, 8);
    g.rho[3] = NAN; g.rho[40] = -2.0f; g.rho[100] = -INFINITY; /* all read as 0 */
    const double lights[][4] = {
        {PT, 0.3, -2.0, 4.0}, {PT, 0.1, -0.05, 0.2}, {PT, 1e9, 3e8, -2e8},
        {SUN, 0.3, -0.4, 0.5}, {SUN, 0, 0, 1}, {SUN, -1, 0, 0},
    };
    int ok = 1;
    for (int l = 0; l < 6; l++)
        for (int br = 0; br < 2; br++) {
            int err = shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 5.0, 0.25, br);
            if (err) ok = 0;
            for (uint32_t q = 0; q < g.n; q++) if (g.T[q] != 1.0f) ok = 0;
        }
    CHECK(ok, "empty grid: T = 1 everywhere (point outside, inside, far; suns; with and without bricks)");
    grid_free(&g);
}

/* Slab of density 1 in z-voxels [k0, k1] of the whole x-y extent. */
static void fill_slab(grid *g, int k0, int k1) {
    for (int k = k0; k <= k1; k++)
        for (int j = 0; j < g->ny; j++)
            for (int i = 0; i < g->nx; i++) g->rho[at(g, i, j, k)] = 1.0f;
}

static void test_slab(void) {
    /* Straight up: the trilinear ramps between centres average to the sharp step, and the
     * steps (from a voxel centre, step_h dividing 1/2) end at the centres and the top face. */
    grid g = grid_new(12, 10, 32);
    const int k0 = 14, k1 = 19;
    fill_slab(&g, k0, k1);
    const double thick = (k1 - k0 + 1) * g.h, steps[3] = {1, 0.5, 0.25};
    const double sigmas[4] = {1e-3, 1, 3.3, 1e4};
    for (int s = 0; s < 3; s++) {
        for (int si = 0; si < 4; si++) {
            double sigma = sigmas[si], worst = 0;
            int err = shade(&g, SUN, 0, 0, 1, sigma, steps[s], si & 1);
            CHECK(err == CV_OK, "slab returned %d", err);
            int above_ok = 1;
            for (int k = 0; k < g.nz; k++)
                for (int j = 0; j < g.ny; j++)
                    for (int i = 0; i < g.nx; i++) {
                        float T = g.T[at(&g, i, j, k)];
                        if (k > k1) { if (T != 1.0f) above_ok = 0; continue; }
                        if (k >= k0 - 1) continue;
                        double want = exp(-sigma * thick);
                        worst = fmax(worst, fabs(T - want));
                    }
            CHECK(above_ok, "slab: T = 1 above it");
            CHECK(worst <= 1e-7, "slab, sigma %g, step_h %g: |T - exp(-sigma d)| = %.3g", sigma, steps[s], worst);
        }
        /* T is a float (relative precision 6e-8): with sigma_t d = 75, T ~ 3e-33, -log(T) / sigma_t
         * recovers the integral to ~1e-9 of d, which is what the march must get right. */
        const double sigma = 200.0;
        shade(&g, SUN, 0, 0, 1, sigma, steps[s], s & 1);
        double worst_int = 0;
        for (int k = 0; k < k0 - 1; k++)
            for (int j = 0; j < g.ny; j++)
                for (int i = 0; i < g.nx; i++)
                    worst_int = fmax(worst_int, fabs(-log(g.T[at(&g, i, j, k)]) / sigma - thick) / thick);
        CHECK(worst_int <= 2e-9, "slab, step_h %g: integral rel. error %.3g", steps[s], worst_int);
        printf("  slab (sun up), step_h %-4g: integral of rho rel. error %.2e (sigma_t 200; float T resolves ~8e-10)\n",
               steps[s], worst_int);
    }
    /* sigma_t = 0: T = 1 everywhere; 1e4: 0 below, not NaN. */
    shade(&g, SUN, 0, 0, 1, 0.0, 0.25, 1);
    int ones = 1;
    for (uint32_t q = 0; q < g.n; q++) if (g.T[q] != 1.0f) ones = 0;
    CHECK(ones, "sigma_t 0: T = 1");
    shade(&g, SUN, 0, 0, 1, 1e4, 0.25, 1);
    CHECK(g.T[at(&g, 3, 3, 2)] == 0.0f && all_valid(g.T, g.n), "sigma_t 1e4: T = 0 below, all valid");
    shade(&g, SUN, 0, 0, 1, 1e6, 0.25, 0);
    CHECK(g.T[at(&g, 3, 3, 2)] == 0.0f && all_valid(g.T, g.n), "sigma_t 1e6: T = 0 below, all valid");

    /* Grazing: sun along +x, parallel to the slab's faces: inside the slab rho = 1 all the way
     * to the x face, outside it rho = 0 exactly (the ray runs along a plane of centres). */
    double worst = 0;
    int outside_ok = 1;
    for (int br = 0; br < 2; br++) {
        shade(&g, SUN, 1, 0, 0, 1.0, 0.25, br);
        for (int k = 0; k < g.nz; k++)
            for (int j = 0; j < g.ny; j++)
                for (int i = 0; i < g.nx; i++) {
                    float T = g.T[at(&g, i, j, k)];
                    if (k < k0 || k > k1) { if (T != 1.0f) outside_ok = 0; continue; }
                    worst = fmax(worst, fabs(T - exp(-(g.nx - i - 0.5) * g.h)));
                }
    }
    CHECK(outside_ok, "grazing sun: T = 1 outside the slab");
    CHECK(worst < 1e-7, "grazing sun: T = exp(-distance to the face) in the slab, error %.3g", worst);
    grid_free(&g);

    /* Tilted sun through an x-y-infinite slab: chord = thickness / u_z. rho depends on z only
     * (clamp-to-edge keeps it so up to the x, y faces), piecewise linear with four kinks; the
     * midpoint rule errs by at most J s^2 / 8 per kink, J = u_z the slope change per step. */
    g = grid_new(64, 64, 32);
    fill_slab(&g, 20, 25);
    const double u[3] = {0.3, 0.2, 1.0}, ul = sqrt(0.3 * 0.3 + 0.2 * 0.2 + 1.0);
    const double uz = 1.0 / ul, chord = 6 * g.h / uz;
    for (int s = 0; s < 3; s++) {
        double worst_tau = 0;
        int err = shade(&g, SUN, u[0], u[1], u[2], 1.0, steps[s], s & 1);
        CHECK(err == CV_OK, "tilted slab returned %d", err);
        for (int k = 0; k <= 18; k++)
            for (int j = 4; j < 48; j += 3)
                for (int i = 4; i < 48; i += 3) worst_tau = fmax(worst_tau, fabs(-log(g.T[at(&g, i, j, k)]) - chord));
        if (s == 0) {
            /* The exact integral (independent reference) is the chord, for a few voxels. */
            double ref_err = 0;
            for (int k = 0; k <= 18; k += 6) ref_err = fmax(ref_err, fabs(ref_depth(&g, 30, 20, k, SUN, u[0], u[1], u[2]) - chord));
            CHECK(ref_err < 1e-12, "tilted slab: reference integral vs chord %.3g", ref_err);
        }
        const double bound = 4 * uz * steps[s] * steps[s] / 8 * g.h + 1e-6;
        CHECK(worst_tau <= bound, "tilted slab, step_h %g: optical depth error %.3g > bound %.3g", steps[s], worst_tau, bound);
        printf("  slab (sun 0.3,0.2,1), step_h %-4g: max optical depth error %.2e (rel. %.2e; bound %.2e)\n",
               steps[s], worst_tau, worst_tau / chord, bound);
    }
    grid_free(&g);
}

static void test_sphere(void) {
    /* Density 1 at the centres within R = 0.6; sun +z; voxels with |K| <= 0.25. The trilinear
     * filter smears the surface over ~h, so the chord error is O(h). */
    const double R = 0.6;
    const int sizes[3] = {32, 64, 128};
    double mean[3], worst[3];
    for (int s = 0; s < 3; s++) {
        int n = sizes[s];
        grid g = grid_new(n, n, n);
        uint32_t *vox = malloc(4 * (size_t)g.n), cnt = 0;
        for (int k = 0; k < n; k++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    double x = centre(i, n, g.h), y = centre(j, n, g.h), z = centre(k, n, g.h), r2 = x * x + y * y + z * z;
                    if (r2 <= R * R) g.rho[at(&g, i, j, k)] = 1.0f;
                    if (r2 <= 0.25 * 0.25) vox[cnt++] = at(&g, i, j, k);
                }
        cv_build_bricks(g.rho, n, n, n, g.bricks, NULL);
        int err = cv_shade_exact(g.rho, n, n, n, NULL, SUN, 0, 0, 1, 1.0, 0.25, g.bricks, vox, cnt, g.T);
        CHECK(err == CV_OK, "sphere returned %d", err);
        double sum = 0;
        worst[s] = 0;
        for (uint32_t c = 0; c < cnt; c++) {
            uint32_t idx = vox[c];
            int i = (int)(idx % (uint32_t)n), j = (int)(idx / (uint32_t)n % (uint32_t)n), k = (int)(idx / ((uint32_t)n * (uint32_t)n));
            double x = centre(i, n, g.h), y = centre(j, n, g.h), z = centre(k, n, g.h);
            double ch = sqrt(R * R - x * x - y * y) - z;
            double e = fabs(-log(g.T[c]) - ch);
            sum += e;
            worst[s] = fmax(worst[s], e);
        }
        mean[s] = sum / cnt;
        free(vox);
        grid_free(&g);
    }
    printf("  sphere R 0.6, step_h 0.25: mean |tau - chord| %.2e, %.2e, %.2e (max %.2e, %.2e, %.2e) at 32, 64, 128;"
           " order %.2f, %.2f\n", mean[0], mean[1], mean[2], worst[0], worst[1], worst[2],
           log2(mean[0] / mean[1]), log2(mean[1] / mean[2]));
    CHECK(mean[1] < 0.7 * mean[0] && mean[2] < 0.7 * mean[1], "sphere error does not shrink: %.3g %.3g %.3g", mean[0], mean[1], mean[2]);
    for (int s = 0; s < 3; s++) CHECK(worst[s] <= 1.0 * 2.0 / sizes[s], "sphere max error %.3g above h at %d", worst[s], sizes[s]);
}

static double seg_dist(const double K[3], const double L[3], const double D[3]) {
    double v[3], w[3], vv = 0, wv = 0, d2 = 0;
    for (int a = 0; a < 3; a++) { v[a] = L[a] - K[a]; w[a] = D[a] - K[a]; vv += v[a] * v[a]; wv += w[a] * v[a]; }
    double t = vv > 0 ? fmin(1, fmax(0, wv / vv)) : 0;
    for (int a = 0; a < 3; a++) { double e = K[a] + t * v[a] - D[a]; d2 += e * e; }
    return sqrt(d2);
}

static void test_point_shadow(void) {
    /* One dense voxel D at (8, 8, 8) of a 17^3 grid; a light at voxel (8, 8, 2)'s centre (inside
     * the grid, in empty space) and one outside. Along the axis the tent of D integrates to h. */
    grid g = grid_new(17, 17, 17);
    g.rho[at(&g, 8, 8, 8)] = 1.0f;
    const double h = g.h, sigma = 10.0;
    const double Dp[3] = {centre(8, 17, h), centre(8, 17, h), centre(8, 17, h)};
    const double lights[2][3] = {{Dp[0], Dp[1], centre(2, 17, h)}, {0.7, -0.4, -3.0}};
    for (int l = 0; l < 2; l++) {
        int err = shade(&g, PT, lights[l][0], lights[l][1], lights[l][2], sigma, 0.25, l);
        CHECK(err == CV_OK, "point shadow returned %d", err);
        int lit_ok = 1, behind_ok = 1, shadowed = 0;
        for (int k = 0; k < 17; k++)
            for (int j = 0; j < 17; j++)
                for (int i = 0; i < 17; i++) {
                    double K[3] = {centre(i, 17, h), centre(j, 17, h), centre(k, 17, h)};
                    float T = g.T[at(&g, i, j, k)];
                    /* Farther than sqrt(3) h from D, the segment sees no density at all. */
                    if (seg_dist(K, lights[l], Dp) >= sqrt(3.0) * h) { if (T != 1.0f) lit_ok = 0; continue; }
                    if (T == 1.0f) continue;
                    shadowed++;
                    /* Shadowed voxels beyond D's neighbourhood lie behind it, away from L. */
                    double dot = 0;
                    for (int a = 0; a < 3; a++) dot += (K[a] - Dp[a]) * (Dp[a] - lights[l][a]);
                    if (abs(i - 8) > 1 || abs(j - 8) > 1 || abs(k - 8) > 1) if (!(dot > 0)) behind_ok = 0;
                }
        CHECK(lit_ok, "light %d: voxels whose segment misses D's support are unshadowed", l);
        CHECK(behind_ok, "light %d: shadowed voxels are behind D", l);
        CHECK(shadowed > 10, "light %d: only %d shadowed voxels", l, shadowed);
        if (l == 0) {
            const double full = exp(-sigma * h), half = exp(-sigma * h / 2);
            CHECK(fabs(g.T[at(&g, 8, 8, 12)] - full) < 1e-6, "behind D on the axis: %g vs %g", g.T[at(&g, 8, 8, 12)], full);
            CHECK(fabs(g.T[at(&g, 8, 8, 16)] - full) < 1e-6, "far behind D: %g vs %g", g.T[at(&g, 8, 8, 16)], full);
            CHECK(fabs(g.T[at(&g, 8, 8, 9)] - full) < 1e-6, "next to D: %g vs %g", g.T[at(&g, 8, 8, 9)], full);
            CHECK(fabs(g.T[at(&g, 8, 8, 8)] - half) < 1e-6, "D itself (half the tent): %g vs %g", g.T[at(&g, 8, 8, 8)], half);
            CHECK(g.T[at(&g, 8, 8, 5)] == 1.0f && g.T[at(&g, 8, 8, 0)] == 1.0f && g.T[at(&g, 8, 8, 2)] == 1.0f,
                  "between the light and D, behind the light, at the light: unshadowed");
        }
    }
    grid_free(&g);
}

/* Core vs the exact-integral reference on a random sparse cloud, for many lights. */
static void test_reference(void) {
    grid g = grid_new(13, 11, 9);
    sparse_cloud(&g, 4);
    for (uint32_t q = 0; q < g.n; q++) if (rnd() < 0.15) g.rho[q] = (float)rnd(); /* denser, rougher */
    const double dir[3] = {0.37, -0.52, 0.77};
    double lights[12][4];
    int nl = 0;
    const double dists[6] = {1.01, 2, 25, 1e3, 1e6, 1e9};
    for (int d = 0; d < 6; d++) {
        double l = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        lights[nl][0] = PT;
        for (int a = 0; a < 3; a++) lights[nl][1 + a] = dists[d] * dir[a] / l;
        nl++;
    }
    const double more[6][4] = {
        {PT, 0.11, -0.23, 0.05}, {PT, -0.9, 0.6, -0.5}, {PT, 0.5, 3.0, 0.0},
        {SUN, 0.37, -0.52, 0.77}, {SUN, 0, -1, 0}, {SUN, -0.2, 0.1, -1},
    };
    for (int l = 0; l < 6; l++, nl++) memcpy(lights[nl], more[l], sizeof more[l]);
    const double steps[3] = {0.25, 0.0625, 1.0 / 64};
    double errs[3] = {0, 0, 0};
    int ok_valid = 1;
    for (int l = 0; l < nl; l++) {
        double *ref = malloc(sizeof(double) * g.n);
        for (int k = 0; k < g.nz; k++)
            for (int j = 0; j < g.ny; j++)
                for (int i = 0; i < g.nx; i++)
                    ref[at(&g, i, j, k)] = ref_depth(&g, i, j, k, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3]);
        for (int s = 0; s < 3; s++) {
            int err = shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 1.0, steps[s], s != 1);
            CHECK(err == CV_OK, "reference run returned %d", err);
            if (!all_valid(g.T, g.n)) ok_valid = 0;
            for (uint32_t q = 0; q < g.n; q++) errs[s] = fmax(errs[s], fabs(-log(g.T[q]) - ref[q]));
        }
        free(ref);
    }
    printf("  random cloud vs exact integral (12 lights: distances 1.01..1e9, inside, suns): max optical depth"
           " error %.2e, %.2e, %.2e at step_h 1/4, 1/16, 1/64 (h = %.3f)\n", errs[0], errs[1], errs[2], g.h);
    CHECK(ok_valid, "all T valid");
    CHECK(errs[0] < 0.02 * g.h, "step 1/4 error %.3g", errs[0]);
    CHECK(errs[1] < errs[0] / 8, "error does not shrink with the step: %.3g -> %.3g", errs[0], errs[1]);
    CHECK(errs[2] < 1e-4 * g.h + 1e-6, "step 1/64 error %.3g", errs[2]);

    /* Far lights converge to the sun. */
    float sun_T[13 * 11 * 9];
    shade(&g, SUN, dir[0], dir[1], dir[2], 1.0, 0.25, 1);
    memcpy(sun_T, g.T, sizeof sun_T);
    double l = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]), dev = 0;
    shade(&g, PT, 1e9 * dir[0] / l, 1e9 * dir[1] / l, 1e9 * dir[2] / l, 1.0, 0.25, 1);
    for (uint32_t q = 0; q < g.n; q++) dev = fmax(dev, fabs(g.T[q] - sun_T[q]));
    CHECK(dev < 1e-6, "point light at 1e9 vs sun: %.3g", dev);
    grid_free(&g);
}

static void test_skipping(void) {
    grid g = grid_new(40, 37, 29);
    sparse_cloud(&g, 5);
    int32_t bb[6];
    cv_build_bricks(g.rho, g.nx, g.ny, g.nz, g.bricks, bb);
    uint32_t nb = cv_brick_count(g.nx, g.ny, g.nz), empty = 0;
    for (uint32_t b = 0; b < nb; b++) empty += !g.bricks[b];
    CHECK(empty > nb / 4, "test cloud too dense: %u of %u bricks empty", empty, nb);
    const double lights[][4] = {
        {SUN, 0.31, -0.72, 0.4}, {SUN, 0, 0, 1}, {SUN, -1, 0, 0}, {SUN, 1, 1, 1}, {SUN, 0, -1, 1e-9},
        {PT, 0.1, -0.2, 0.05}, {PT, 3, -2, 4}, {PT, 4e5, 6e5, -1e5}, {PT, 1.0, 0.0, 0.0},
        {PT, centre(16, 40, g.h), centre(8, 37, g.h), centre(24, 29, g.h)},
    };
    const int nl = (int)(sizeof lights / sizeof lights[0]);
    float *plain = malloc(4 * (size_t)g.n);
    int worst_bad = 0;
    uint32_t identical = 0, total = 0;
    for (int l = 0; l < nl; l++) {
        for (int s = 0; s < 3; s++) {
            const double step = s == 0 ? 0.25 : s == 1 ? 1.0 : 0.37;
            shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 2.5, step, 0);
            memcpy(plain, g.T, 4 * (size_t)g.n);
            shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 2.5, step, 1);
            int bad = 0;
            for (uint32_t q = 0; q < g.n; q++) {
                if (fabs((double)g.T[q] - plain[q]) > 1e-12 * plain[q]) bad++;
                identical += g.T[q] == plain[q];
                total++;
            }
            if (bad > worst_bad) worst_bad = bad;
        }
    }
    CHECK(worst_bad == 0, "bricks change %d results", worst_bad);
    printf("  skipping: %u of %u bricks empty; with vs without bricks: %u of %u values bit-identical\n",
           empty, nb, identical, total);
    free(plain);
    grid_free(&g);
}

static void test_subset(void) {
    grid g = grid_new(21, 14, 17);
    sparse_cloud(&g, 3);
    uint32_t vox[300];
    for (int c = 0; c < 300; c++) vox[c] = (uint32_t)(rnd() * g.n) % g.n;
    vox[0] = 0; vox[1] = g.n - 1; vox[2] = vox[3]; /* ends, a repeat */
    float sub[300];
    int ok = 1;
    for (int l = 0; l < 2; l++)
        for (int br = 0; br < 2; br++) {
            int kind = l ? PT : SUN;
            shade(&g, kind, 0.3, -0.9, 0.4, 1.7, 0.25, br);
            int err = cv_shade_exact(g.rho, g.nx, g.ny, g.nz, NULL, kind, 0.3, -0.9, 0.4, 1.7, 0.25,
                                     br ? g.bricks : NULL, vox, 300, sub);
            if (err) ok = 0;
            for (int c = 0; c < 300; c++) if (sub[c] != g.T[vox[c]]) ok = 0;
        }
    CHECK(ok, "voxel subset = full run at those voxels");
    float sentinel = 5.0f;
    CHECK(cv_shade_exact(g.rho, g.nx, g.ny, g.nz, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, vox, 0, &sentinel) == CV_OK
          && sentinel == 5.0f, "empty subset writes nothing");
    grid_free(&g);
}

static void test_extremes(void) {
    /* 1x1x1 of density 1: h = 2, rho = 1 throughout the box (clamp-to-edge). */
    grid g = grid_new(1, 1, 1);
    g.rho[0] = 1.0f;
    shade(&g, SUN, 0, 0, 1, 0.7, 0.25, 1);
    CHECK(fabs(g.T[0] - exp(-0.7)) < 1e-7, "1^3 sun: %g", g.T[0]);
    shade(&g, PT, 0, 0, 5, 0.7, 1, 0);
    CHECK(fabs(g.T[0] - exp(-0.7)) < 1e-7, "1^3 point above: %g", g.T[0]);
    shade(&g, SUN, 1, 1, 1, 0.7, 0.3, 0);
    CHECK(fabs(g.T[0] - exp(-0.7 * sqrt(3.0))) < 1e-7, "1^3 sun diagonal: %g", g.T[0]);
    shade(&g, PT, 0.25, 0, 0, 0.7, 0.3, 1);
    CHECK(fabs(g.T[0] - exp(-0.7 * 0.25)) < 1e-7, "1^3 light inside: %g", g.T[0]);
    shade(&g, PT, 0, 0, 0, 0.7, 0.3, 1);
    CHECK(g.T[0] == 1.0f, "1^3 light at the centre: %g", g.T[0]);
    grid_free(&g);

    /* 3x200x7 against the reference. */
    g = grid_new(3, 200, 7);
    for (uint32_t q = 0; q < g.n; q++) g.rho[q] = rnd() < 0.3 ? (float)rnd() : 0.0f;
    double worst = 0;
    const double L[3][4] = {{SUN, 0.2, 1, 0.1}, {PT, 0.01, 0.3, -0.02}, {PT, 5, -30, 2}};
    for (int l = 0; l < 3; l++) {
        shade(&g, (int)L[l][0], L[l][1], L[l][2], L[l][3], 1.0, 1.0 / 16, l != 1);
        CHECK(all_valid(g.T, g.n), "3x200x7 valid");
        for (int c = 0; c < 60; c++) {
            int i = c % 3, j = (c * 37) % 200, k = c % 7;
            worst = fmax(worst, fabs(-log(g.T[at(&g, i, j, k)]) - ref_depth(&g, i, j, k, (int)L[l][0], L[l][1], L[l][2], L[l][3])));
        }
    }
    CHECK(worst < 1e-3 * g.h, "3x200x7 vs reference: %.3g", worst);
    grid_free(&g);

    /* 256x256x8, a voxel subset, grazing suns along x and y and a point light at the face. */
    g = grid_new(256, 256, 8);
    sparse_cloud(&g, 6);
    for (uint32_t q = 0; q < g.n; q += 97) g.rho[q] = (float)rnd();
    cv_build_bricks(g.rho, g.nx, g.ny, g.nz, g.bricks, NULL);
    uint32_t vox[64];
    int ivox[64][3];
    for (int c = 0; c < 64; c++) {
        ivox[c][0] = (int)(rnd() * 256); ivox[c][1] = (int)(rnd() * 256); ivox[c][2] = c % 8;
        vox[c] = at(&g, ivox[c][0], ivox[c][1], ivox[c][2]);
    }
    const double L2[4][4] = {{SUN, 1, 0, 0}, {SUN, 0, -1, 0}, {SUN, 0.6, 0.3, 0.05}, {PT, 0.2, -1.0, 0.0}};
    float sub[64];
    worst = 0;
    for (int l = 0; l < 4; l++) {
        int err = cv_shade_exact(g.rho, 256, 256, 8, NULL, (int)L2[l][0], L2[l][1], L2[l][2], L2[l][3], 1.0, 0.125,
                                 g.bricks, vox, 64, sub);
        CHECK(err == CV_OK && all_valid(sub, 64), "256x256x8 subset");
        for (int c = 0; c < 64; c++)
            worst = fmax(worst, fabs(-log(sub[c]) - ref_depth(&g, ivox[c][0], ivox[c][1], ivox[c][2], (int)L2[l][0], L2[l][1], L2[l][2], L2[l][3])));
    }
    CHECK(worst < 5e-3 * g.h, "256x256x8 vs reference: %.3g", worst);
    printf("  3x200x7 and 256x256x8 (subset) vs reference: max optical depth error %.2e at step_h 1/8\n", worst);
    grid_free(&g);

    /* NaN-laden input: same as the sanitised copy, all valid, for many lights and sigmas. */
    g = grid_new(15, 12, 10);
    float *clean = malloc(4 * (size_t)g.n), *Tc = malloc(4 * (size_t)g.n);
    for (uint32_t q = 0; q < g.n; q++) {
        double r = rnd();
        g.rho[q] = r < 0.2 ? NAN : r < 0.3 ? INFINITY : r < 0.4 ? -INFINITY : r < 0.5 ? -3.0f : r < 0.6 ? 7.0f : (float)rnd();
        clean[q] = g.rho[q];
    }
    cv_sanitize(clean, g.n, NULL, NULL);
    int ok = 1;
    const double L3[6][4] = {{PT, 1.01, 0, 0}, {PT, 0, 0, 0}, {PT, -1e9, 1, 1}, {SUN, 1, 0, 0}, {SUN, 1e-300, 0, -1e-300}, {SUN, 1e300, 1e300, 1}};
    const double sig[4] = {0, 1e-3, 1, 1e4};
    for (int l = 0; l < 6; l++)
        for (int s = 0; s < 4; s++) {
            int e1 = shade(&g, (int)L3[l][0], L3[l][1], L3[l][2], L3[l][3], sig[s], 0.5, s & 1);
            int e2 = cv_shade_exact(clean, g.nx, g.ny, g.nz, NULL, (int)L3[l][0], L3[l][1], L3[l][2], L3[l][3], sig[s], 0.5, NULL, NULL, 0, Tc);
            if (e1 || e2 || !all_valid(g.T, g.n) || memcmp(g.T, Tc, 4 * (size_t)g.n)) ok = 0;
        }
    CHECK(ok, "NaN / Inf / out-of-range densities: valid T, same as the sanitised grid");
    free(clean); free(Tc);
    grid_free(&g);

    /* Huge point-light coordinates are accepted (no overflow) and match the sun. */
    g = grid_new(9, 9, 9);
    sparse_cloud(&g, 3);
    float sunT[729];
    shade(&g, SUN, 1, 2, 3, 3.0, 0.25, 1);
    memcpy(sunT, g.T, sizeof sunT);
    int e = shade(&g, PT, 1e300, 2e300, 3e300, 3.0, 0.25, 1);
    double dev = 0;
    for (int q = 0; q < 729; q++) dev = fmax(dev, fabs(g.T[q] - sunT[q]));
    CHECK(e == CV_OK && dev < 1e-6, "point light at 1e300: err %d, vs sun %.3g", e, dev);
    grid_free(&g);
}

static void test_errors(void) {
    float rho[8] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f}, T[8];
    uint32_t vox[2] = {0, 8};
#define RUN(kind, x, y, z, sigma, step) cv_shade_exact(rho, 2, 2, 2, NULL, kind, x, y, z, sigma, step, NULL, NULL, 0, T)
    for (int q = 0; q < 8; q++) T[q] = -7.0f;
    CHECK(RUN(PT, NAN, 0, 0, 1, 0.25) == CV_ERR_LIGHT, "NaN point light");
    CHECK(RUN(PT, 0, INFINITY, 0, 1, 0.25) == CV_ERR_LIGHT, "Inf point light");
    CHECK(RUN(SUN, 0, 0, NAN, 1, 0.25) == CV_ERR_LIGHT, "NaN sun");
    CHECK(RUN(SUN, 0, 0, 0, 1, 0.25) == CV_ERR_LIGHT, "zero sun");
    CHECK(RUN(SUN, -INFINITY, 0, 1, 1, 0.25) == CV_ERR_LIGHT, "Inf sun");
    CHECK(RUN(7, 0, 0, 1, 1, 0.25) == CV_ERR_KIND, "unknown kind");
    CHECK(RUN(-1, 0, 0, 1, 1, 0.25) == CV_ERR_KIND, "kind -1");
    CHECK(RUN(SUN, 0, 0, 1, -1, 0.25) == CV_ERR_PARAM, "negative sigma_t");
    CHECK(RUN(SUN, 0, 0, 1, NAN, 0.25) == CV_ERR_PARAM, "NaN sigma_t");
    CHECK(RUN(SUN, 0, 0, 1, INFINITY, 0.25) == CV_ERR_PARAM, "Inf sigma_t");
    CHECK(RUN(SUN, 0, 0, 1, 1.0000001e6, 0.25) == CV_ERR_PARAM, "sigma_t above 1e6");
    CHECK(RUN(SUN, 0, 0, 1, 1, 0) == CV_ERR_PARAM, "step 0");
    CHECK(RUN(SUN, 0, 0, 1, 1, 2) == CV_ERR_PARAM, "step 2");
    CHECK(RUN(SUN, 0, 0, 1, 1, -0.25) == CV_ERR_PARAM, "negative step");
    CHECK(RUN(SUN, 0, 0, 1, 1, NAN) == CV_ERR_PARAM, "NaN step");
    CHECK(RUN(SUN, 0, 0, 1, 1, 1e-4) == CV_ERR_PARAM, "step below CV_EXACT_MIN_STEP");
    CHECK(cv_shade_exact(NULL, 2, 2, 2, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, NULL, 0, T) == CV_ERR_NULL, "NULL density");
    CHECK(cv_shade_exact(rho, 2, 2, 2, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, NULL, 0, NULL) == CV_ERR_NULL, "NULL transmittance");
    CHECK(cv_shade_exact(rho, 0, 2, 2, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, NULL, 0, T) == CV_ERR_DIMS, "nx 0");
    CHECK(cv_shade_exact(rho, 2, -2, 2, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, NULL, 0, T) == CV_ERR_DIMS, "ny < 0");
    CHECK(cv_shade_exact(rho, 65536, 65536, 2, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, NULL, 0, T) == CV_ERR_DIMS, "over 2^32 voxels");
    CHECK(cv_shade_exact(rho, 2, 2, 2, NULL, SUN, 0, 0, 1, 1, 0.25, NULL, vox, 2, T) == CV_ERR_PARAM, "voxel index >= n");
    int untouched = 1;
    for (int q = 0; q < 8; q++) if (T[q] != -7.0f) untouched = 0;
    CHECK(untouched, "nothing written on error");
    CHECK(RUN(SUN, 0, 0, 1, 1e6, 1) == CV_OK && RUN(PT, 1e9, 0, 0, 0, CV_EXACT_MIN_STEP) == CV_OK, "limits accepted");
#undef RUN
}

/* ---- timing mode ---------------------------------------------------------------------- */
static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

/* Median of 3 runs (1 run above 64^3); with bricks, their build is included. */
static double median3(grid *g, double step, int br) {
    double t[3];
    const int runs = g->n > 64 * 64 * 64 ? 1 : 3;
    for (int r = 0; r < runs; r++) {
        double t0 = now_ms();
        if (br) cv_build_bricks(g->rho, g->nx, g->ny, g->nz, g->bricks, NULL);
        cv_shade_exact(g->rho, g->nx, g->ny, g->nz, NULL, SUN, 0.31, -0.52, 0.8, 5.0, step, br ? g->bricks : NULL, NULL, 0, g->T);
        t[r] = now_ms() - t0;
    }
    if (runs == 1) return t[0];
    double a = fmin(t[0], t[1]), b = fmax(t[0], t[1]);
    return t[2] < a ? a : t[2] > b ? b : t[2];
}

static int timing(int n) {
    grid g = grid_new(n, n, n);
    for (uint32_t q = 0; q < g.n; q++) g.rho[q] = (float)rnd();
    const double steps[3] = {1, 0.5, 0.25};
    for (int s = 0; s < 3; s++) printf("%d^3 dense, step_h %g: %.1f ms\n", n, steps[s], median3(&g, steps[s], 0));
    sparse_cloud(&g, 6);
    uint32_t nz = 0;
    for (uint32_t q = 0; q < g.n; q++) nz += g.rho[q] > 0;
    for (int s = 0; s < 3; s++)
        printf("%d^3 sparse (%.0f%% non-zero), step_h %g: %.1f ms without bricks, %.1f ms with (build included)\n",
               n, 100.0 * nz / g.n, steps[s], median3(&g, steps[s], 0), median3(&g, steps[s], 1));
    grid_free(&g);
    return 0;
}

int main(int argc, char **argv) {
    if (argc == 3 && !strcmp(argv[1], "--time")) return timing(atoi(argv[2]));
    test_brick_count();
    test_build_bricks();
    test_empty();
    test_slab();
    test_sphere();
    test_point_shadow();
    test_reference();
    test_skipping();
    test_subset();
    test_extremes();
    test_errors();
    printf("exact: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
