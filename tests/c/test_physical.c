/* Native unit tests of the physical model (cv_shade_physical). Independent checks: analytic
 * slabs and columns, an exact line integral of the trilinear density written here (Gauss-
 * Legendre between the ray's crossings of the voxel-centre planes and box faces, where the
 * trilinear density along a line is a cubic), convergence under refinement, the geometry of a
 * point light's shadows, symmetry, and extremes.
 * Prints "physical: N passed, N failed" and exits non-zero on any failure.
 *
 * Timing mode (not part of the test run):
 *   test_physical --time N   shades an N^3 seeded cloud under three suns and four point lights
 *                            (outside and inside the grid); prints the median and the
 *                            minimum of 7 runs in ms. */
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
    int n[3];
    uint32_t count;
    double h;
    float *rho, *T;
    void *work;
    size_t work_bytes;
} grid;

static grid grid_new(int nx, int ny, int nz) {
    grid g;
    g.n[0] = nx; g.n[1] = ny; g.n[2] = nz;
    g.count = cv_voxel_count(nx, ny, nz);
    int m = nx > ny ? (nx > nz ? nx : nz) : (ny > nz ? ny : nz);
    g.h = 2.0 / m;
    g.rho = calloc(g.count, 4);
    g.T = calloc(g.count, 4);
    g.work_bytes = cv_physical_work_bytes(nx, ny, nz);
    g.work = malloc(g.work_bytes + 8);
    return g;
}

static void grid_free(grid *g) { free(g->rho); free(g->T); free(g->work); }

static uint32_t at(const grid *g, int i, int j, int k) {
    return (uint32_t)i + (uint32_t)g->n[0] * ((uint32_t)j + (uint32_t)g->n[1] * (uint32_t)k);
}

static double centre(int i, int n, double h) { return ((double)i + 0.5) * h - (double)n * h * 0.5; }

static int shade(grid *g, int kind, double x, double y, double z, double sigma) {
    return cv_shade_physical(g->rho, g->n[0], g->n[1], g->n[2], NULL, kind, x, y, z, sigma, g->T,
                             g->work, g->work_bytes);
}

static uint32_t rng_state = 88172645u;
static double rnd(void) {
    rng_state ^= rng_state << 13; rng_state ^= rng_state >> 17; rng_state ^= rng_state << 5;
    return rng_state / 4294967296.0;
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* ---- independent reference: the exact line integral of the trilinear density ------------- */

/* rho at voxel coordinate u (voxel centre i at u = i): 0 outside the box [-0.5, n - 0.5],
 * clamp-to-edge trilinear inside. */
static double ref_rho(const grid *g, const double u[3]) {
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; a++) {
        if (u[a] < -0.5 || u[a] > g->n[a] - 0.5) return 0.0;
        double c = u[a] < 0 ? 0 : u[a] > g->n[a] - 1 ? g->n[a] - 1 : u[a];
        i0[a] = (int)floor(c);
        if (i0[a] > g->n[a] - 1) i0[a] = g->n[a] - 1;
        i1[a] = i0[a] + 1 < g->n[a] ? i0[a] + 1 : g->n[a] - 1;
        f[a] = c - i0[a];
    }
    double s = 0.0;
    for (int c = 0; c < 8; c++) {
        int ii = c & 1 ? i1[0] : i0[0], jj = c & 2 ? i1[1] : i0[1], kk = c & 4 ? i1[2] : i0[2];
        double w = (c & 1 ? f[0] : 1 - f[0]) * (c & 2 ? f[1] : 1 - f[1]) * (c & 4 ? f[2] : 1 - f[2]);
        float v = g->rho[at(g, ii, jj, kk)];
        double r = !(v > 0.0f) ? 0.0 : v > 1.0f ? 1.0 : v;
        s += w * r;
    }
    return s;
}

/* Next breakpoint of axis a (voxel centres 0..n-1 and faces -0.5, n - 0.5) strictly beyond u
 * in direction dir, or NAN when there is none. */
static double next_break(double u, int dir, int n) {
    if (dir > 0) {
        if (u < -0.5) return -0.5;
        double c = floor(u) + 1.0;
        if (c <= n - 1) return c;
        return u < n - 0.5 ? n - 0.5 : NAN;
    }
    if (u > n - 0.5) return n - 0.5;
    double c = ceil(u) - 1.0;
    if (c >= 0) return c;
    return u > -0.5 ? -0.5 : NAN;
}

/* Integral of rho along u0 + t d (d a unit vector in voxel units), t in [0, tend], in voxel
 * units. Between breakpoints the density is a polynomial of degree <= 3 in t, which 3-point
 * Gauss-Legendre integrates exactly. */
static double ref_integral(const grid *g, const double u0[3], const double d[3], double tend) {
    static const double gx = 0.77459666924148337704, w0 = 5.0 / 9.0, w1 = 8.0 / 9.0;
    double tb[3];
    for (int a = 0; a < 3; a++) {
        int dir = d[a] > 0 ? 1 : d[a] < 0 ? -1 : 0;
        double b = dir ? next_break(u0[a], dir, g->n[a]) : NAN;
        tb[a] = isnan(b) ? INFINITY : (b - u0[a]) / d[a];
    }
    double t = 0.0, sum = 0.0;
    while (t < tend) {
        int a = tb[0] <= tb[1] ? (tb[0] <= tb[2] ? 0 : 2) : (tb[1] <= tb[2] ? 1 : 2);
        double t1 = tb[a] < tend ? tb[a] : tend;
        if (t1 > t) {
            double m = 0.5 * (t + t1), r = 0.5 * (t1 - t);
            const double ts[3] = {m - gx * r, m, m + gx * r}, ws[3] = {w0, w1, w0};
            for (int q = 0; q < 3; q++) {
                double u[3] = {u0[0] + ts[q] * d[0], u0[1] + ts[q] * d[1], u0[2] + ts[q] * d[2]};
                sum += ws[q] * r * ref_rho(g, u);
            }
        }
        t = t1;
        if (tb[a] <= tend) {
            /* advance axis a to its next breakpoint after the one just reached */
            int dir = d[a] > 0 ? 1 : -1;
            double ua = u0[a] + tb[a] * d[a];
            double bnow = round(2.0 * ua) / 2.0; /* breakpoints are multiples of 0.5 */
            double b = next_break(bnow, dir, g->n[a]);
            tb[a] = isnan(b) ? INFINITY : (b - u0[a]) / d[a];
        }
    }
    return sum;
}

/* Exit distance (voxel units) from u0 along unit d of the box [-0.5, n - 0.5]. */
static double ref_box_exit(const grid *g, const double u0[3], const double d[3]) {
    double t = INFINITY;
    for (int a = 0; a < 3; a++) {
        double ta = d[a] > 0 ? (g->n[a] - 0.5 - u0[a]) / d[a] : d[a] < 0 ? (-0.5 - u0[a]) / d[a] : INFINITY;
        if (ta < t) t = ta;
    }
    return t;
}

/* The reference T at voxel (i, j, k). */
static double ref_T(const grid *g, int kind, const double L[3], double sigma, int i, int j, int k) {
    const double u0[3] = {i, j, k};
    double d[3], tend;
    if (kind == SUN) {
        double len = sqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
        for (int a = 0; a < 3; a++) d[a] = L[a] / len;
        tend = ref_box_exit(g, u0, d);
    } else {
        double K[3] = {centre(i, g->n[0], g->h), centre(j, g->n[1], g->h), centre(k, g->n[2], g->h)};
        double v[3] = {L[0] - K[0], L[1] - K[1], L[2] - K[2]};
        double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (len == 0.0) return 1.0;
        for (int a = 0; a < 3; a++) d[a] = v[a] / len;
        tend = fmin(ref_box_exit(g, u0, d), len / g->h);
    }
    if (tend <= 0) return 1.0;
    return exp(-sigma * g->h * ref_integral(g, u0, d, tend));
}

/* ---- tests -------------------------------------------------------------------------------- */

static int all_in_unit(const grid *g) {
    for (uint32_t q = 0; q < g->count; q++)
        if (!(g->T[q] >= 0.0f && g->T[q] <= 1.0f)) return 0;
    return 1;
}

static void test_errors(void) {
    grid g = grid_new(5, 4, 3);
    for (uint32_t q = 0; q < g.count; q++) g.T[q] = 7.0f;
    CHECK(shade(&g, PT, NAN, 0, 0, 1) == CV_ERR_LIGHT, "NaN light");
    CHECK(shade(&g, PT, 0, INFINITY, 0, 1) == CV_ERR_LIGHT, "Inf light");
    CHECK(shade(&g, PT, 0, 0, 1e151, 1) == CV_ERR_LIGHT, "point light beyond 1e150");
    CHECK(shade(&g, SUN, 0, 0, 0, 1) == CV_ERR_LIGHT, "zero sun");
    CHECK(shade(&g, SUN, NAN, 0, 1, 1) == CV_ERR_LIGHT, "NaN sun");
    CHECK(shade(&g, 7, 0, 0, 5, 1) == CV_ERR_KIND, "bad kind");
    CHECK(shade(&g, PT, 0, 0, 5, -1.0) == CV_ERR_PARAM, "negative sigma_t");
    CHECK(shade(&g, PT, 0, 0, 5, NAN) == CV_ERR_PARAM, "NaN sigma_t");
    CHECK(shade(&g, PT, 0, 0, 5, INFINITY) == CV_ERR_PARAM, "Inf sigma_t");
    CHECK(shade(&g, SUN, 0, 0, 5, 1e6 * (1 + 1e-15)) == CV_ERR_PARAM, "sigma_t above 1e6");
    CHECK(g.work_bytes > 0, "5x4x3 needs work (%zu)", g.work_bytes);
    CHECK(cv_shade_physical(g.rho, 5, 4, 3, NULL, PT, 0, 0, 5, 1, g.T, g.work, g.work_bytes - 1) == CV_ERR_WORK, "small work");
    CHECK(cv_shade_physical(g.rho, 5, 4, 3, NULL, PT, 0, 0, 5, 1, g.T, NULL, g.work_bytes) == CV_ERR_NULL, "null work");
    CHECK(cv_shade_physical(NULL, 5, 4, 3, NULL, PT, 0, 0, 5, 1, g.T, g.work, g.work_bytes) == CV_ERR_NULL, "null density");
    CHECK(cv_shade_physical(g.rho, 5, 4, 3, NULL, PT, 0, 0, 5, 1, NULL, g.work, g.work_bytes) == CV_ERR_NULL, "null output");
    CHECK(cv_shade_physical(g.rho, 5, 0, 3, NULL, PT, 0, 0, 5, 1, g.T, g.work, g.work_bytes) == CV_ERR_DIMS, "zero dim");
    CHECK(cv_shade_physical(g.rho, 65536, 65536, 1, NULL, PT, 0, 0, 5, 1, g.T, g.work, g.work_bytes) == CV_ERR_DIMS, "2^32 voxels");
    int untouched = 1;
    for (uint32_t q = 0; q < g.count; q++) untouched &= g.T[q] == 7.0f;
    CHECK(untouched, "nothing written on error");
    CHECK(cv_physical_work_bytes(0, 1, 1) == 0, "work bytes of invalid dims");
    CHECK(cv_physical_work_bytes(1, 1, 1) == 4, "1x1x1 needs one plane of one float");
    CHECK(shade(&g, SUN, 1e-300, 0, 1e-300, 1) == CV_OK, "tiny sun vector normalises");
    CHECK(shade(&g, SUN, 1e300, 1e300, 0, 1) == CV_OK, "huge sun vector normalises");
    CHECK(shade(&g, PT, 1e150, -1e150, 1e150, 1e6) == CV_OK && all_in_unit(&g), "point light at 1e150");
    grid_free(&g);
}

static void test_memory(void) {
    /* Peak = density + transmittance + work <= 16 bytes per voxel; by construction <= 12 plus
     * 16 bytes per slab of one axis, i.e. <= 12.25 where slabs have >= 64 voxels, and the work
     * <= 4 bytes per voxel plus 16 per slab everywhere. */
    const int dims[][3] = {{64, 64, 64}, {128, 128, 128}, {256, 256, 256}, {256, 256, 8}, {3, 200, 7},
                           {1, 1, 1}, {2, 2, 2}, {1, 300, 1}, {256, 256, 1}, {1, 1, 100000}, {40, 17, 2},
                           {18, 64, 64}, {17, 64, 64}, {19, 5, 3}, {100000, 1, 1}, {1, 2, 3}};
    int ok = 1;
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        double n = (double)dims[d][0] * dims[d][1] * dims[d][2];
        double work = (double)cv_physical_work_bytes(dims[d][0], dims[d][1], dims[d][2]);
        double per = 8.0 + work / n, maxn = fmax(dims[d][0], fmax(dims[d][1], dims[d][2]));
        if (d < 3) printf("  peak memory %dx%dx%d: %.3f bytes/voxel\n", dims[d][0], dims[d][1], dims[d][2], per);
        if (!(per <= 16.0 && work <= 4.0 * n + 16.0 * maxn)) {
            ok = 0;
            printf("  %dx%dx%d: %.3f bytes/voxel\n", dims[d][0], dims[d][1], dims[d][2], per);
        }
    }
    CHECK(ok, "peak memory <= 16 bytes per voxel (work <= 4 per voxel + 16 per slab)");
}

static void test_empty_and_zero_sigma(void) {
    grid g = grid_new(9, 7, 5);
    const double lights[][4] = {{PT, 3, -40, 20}, {PT, 0.1, 0.05, -0.1}, {SUN, 0.2, -1, 0.4}, {SUN, 0, 0, -1}};
    for (int l = 0; l < 4; l++) {
        CHECK(shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 5.0) == CV_OK, "empty");
        int ok = 1;
        for (uint32_t q = 0; q < g.count; q++) ok &= g.T[q] == 1.0f;
        CHECK(ok, "empty grid: T = 1 everywhere (light %d)", l);
    }
    for (uint32_t q = 0; q < g.count; q++) g.rho[q] = (float)rnd();
    for (int l = 0; l < 4; l++) {
        CHECK(shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 0.0) == CV_OK, "sigma 0");
        int ok = 1;
        for (uint32_t q = 0; q < g.count; q++) ok &= g.T[q] == 1.0f;
        CHECK(ok, "sigma_t = 0: T = 1 everywhere (light %d)", l);
    }
    grid_free(&g);
}

static void test_slab(void) {
    /* Density 1 for every (i, j) and k in [k0, k1]. The trilinear ramps (0 at centre k0 - 1 to
     * 1 at k0, and above k1) integrate to the sharp step: the optical depth across is
     * sigma_t (k1 - k0 + 1) h / u_z. */
    const int n = 32, k0 = 12, k1 = 19;
    grid g = grid_new(n, n, n);
    for (int k = k0; k <= k1; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) g.rho[at(&g, i, j, k)] = 1.0f;
    const double sigma = 3.0, thick = (k1 - k0 + 1) * g.h;
    CHECK(shade(&g, SUN, 0, 0, 1, sigma) == CV_OK, "slab +z");
    double want = exp(-sigma * thick), worst = 0.0;
    for (int k = 0; k < k0 - 1; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) worst = fmax(worst, fabs(g.T[at(&g, i, j, k)] - want));
    CHECK(worst < 1e-6, "slab, sun +z: T below = exp(-sigma thickness) = %.8f, max error %.3g", want, worst);
    double above = 0.0;
    for (int k = k1 + 1; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) above = fmax(above, fabs(g.T[at(&g, i, j, k)] - 1.0));
    CHECK(above == 0.0, "slab, sun +z: T = 1 above the slab (error %g)", above);
    /* Inside the slab, at centre k: depth (k1 - k) + 1/2 voxels. */
    double inside = 0.0;
    for (int k = k0; k <= k1; k++)
        inside = fmax(inside, fabs(g.T[at(&g, 5, 7, k)] - exp(-sigma * g.h * (k1 - k + 0.5))));
    CHECK(inside < 1e-6, "slab, sun +z: T inside the slab, error %.3g", inside);

    /* Tilted sun (0.3, 0.2, 1). Voxel K depends only on voxels toward the light by at most one
     * voxel per slab on each axis; where that region (up to the slab's top ramp, k1 + 1) stays
     * clear of the +x and +y faces the field it sees is laterally uniform, so the bilinear
     * interpolation is exact and the trapezoid rule is exact for the piecewise linear profile
     * along z: only float rounding (~6e-8 per step) remains, hence 1e-6. */
    const double u[3] = {0.3, 0.2, 1.0};
    CHECK(shade(&g, SUN, u[0], u[1], u[2], sigma) == CV_OK, "slab tilted");
    const double uz = u[2] / sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    want = exp(-sigma * thick / uz);
    worst = 0.0;
    int count = 0;
    for (int k = 0; k < k0 - 1; k++) {
        int reach = (k1 + 1) - k; /* slabs up to the top of the ramp */
        for (int j = 0; j + reach <= n - 1; j++)
            for (int i = 0; i + reach <= n - 1; i++) {
                worst = fmax(worst, fabs(g.T[at(&g, i, j, k)] - want));
                count++;
            }
    }
    CHECK(count > 1000 && worst < 1e-6, "slab, tilted sun: T below = exp(-sigma thickness / u_z) = %.8f over %d voxels, max error %.3g",
          want, count, worst);
    /* Everywhere against the exact integral: light also enters through the +x and +y faces,
     * and the shadow edge that starts at the slab's edge on those faces is a discontinuity,
     * which the first-order scheme smears over a few voxels (RMSE 0.037, 0.026, 0.017 at 32^3,
     * 64^3, 128^3; max error ~0.25 next to the faces). */
    double L[3] = {u[0], u[1], u[2]}, rms = 0.0;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double e = g.T[at(&g, i, j, k)] - ref_T(&g, SUN, L, sigma, i, j, k);
                rms += e * e;
            }
    rms = sqrt(rms / g.count);
    CHECK(rms < 0.045, "slab, tilted sun: RMSE against the exact integral %.4f", rms);
    grid_free(&g);
}

static void test_column(void) {
    /* 1x1xN (and Nx1x1) with random densities and a sun along the column: T_k = exp(-sigma
     * integral), the integral of the piecewise linear profile from centre k to the box face
     * (the last half voxel at the clamped edge value), written out here. */
    const int n = 50;
    const double sigma = 2.5;
    for (int axis = 0; axis < 3; axis += 2) {
        grid g = axis == 2 ? grid_new(1, 1, n) : grid_new(n, 1, 1);
        for (int k = 0; k < n; k++) g.rho[k] = k % 9 == 0 ? 0.0f : (float)rnd();
        for (int s = -1; s <= 1; s += 2) {
            double L[3] = {0, 0, 0};
            L[axis] = s;
            CHECK(shade(&g, SUN, L[0], L[1], L[2], sigma) == CV_OK, "column");
            double worst = 0.0, worst_ref = 0.0;
            for (int k = 0; k < n; k++) {
                double tau = 0.0;
                int m = k;
                for (; m + s >= 0 && m + s < n; m += s) tau += 0.5 * ((double)g.rho[m] + (double)g.rho[m + s]);
                tau += 0.5 * g.rho[m];
                double want = exp(-sigma * g.h * tau);
                worst = fmax(worst, fabs(g.T[k] - want) / want);
                int ii = axis == 0 ? k : 0, kk = axis == 2 ? k : 0;
                worst_ref = fmax(worst_ref, fabs(want - ref_T(&g, SUN, L, sigma, ii, 0, kk)) / want);
            }
            CHECK(worst < 1e-6, "column axis %d dir %d: relative error %.3g", axis, s, worst);
            CHECK(worst_ref < 1e-12, "column: the test's two integrals agree (%.3g)", worst_ref);
        }
        grid_free(&g);
    }
}

/* RMSE over non-empty voxels (within radius rmax of the centre) against the exact integral,
 * at every `stride`-th voxel. */
static double rmse_vs_ref(grid *g, int kind, const double L[3], double sigma, int stride, double rmax) {
    double s = 0.0;
    long cnt = 0;
    for (int k = 0; k < g->n[2]; k++)
        for (int j = 0; j < g->n[1]; j++)
            for (int i = 0; i < g->n[0]; i++) {
                uint32_t q = at(g, i, j, k);
                if (!(g->rho[q] > 0.0f) || q % (uint32_t)stride) continue;
                double x = centre(i, g->n[0], g->h), y = centre(j, g->n[1], g->h), z = centre(k, g->n[2], g->h);
                if (x * x + y * y + z * z > rmax * rmax) continue;
                double e = g->T[q] - ref_T(g, kind, L, sigma, i, j, k);
                s += e * e;
                cnt++;
            }
    return sqrt(s / (double)cnt);
}

static void sphere(grid *g, double R) {
    for (int k = 0; k < g->n[2]; k++)
        for (int j = 0; j < g->n[1]; j++)
            for (int i = 0; i < g->n[0]; i++) {
                double x = centre(i, g->n[0], g->h), y = centre(j, g->n[1], g->h), z = centre(k, g->n[2], g->h);
                g->rho[at(g, i, j, k)] = x * x + y * y + z * z <= R * R ? 1.0f : 0.0f;
            }
}

static void test_convergence(void) {
    /* Uniform sphere (density 1 inside R = 0.6), sigma_t = 2: RMSE over non-empty voxels against
     * the exact line integral of the same (trilinear) field, at 32^3, 64^3 and 128^3 (every 5th
     * voxel at 128^3). The scheme is first order (bilinear interpolation of the light across
     * rays) where the field is smooth; the voxel staircase of the sphere's surface makes the
     * exact T jump by O(sigma h) between neighbouring grazing rays, which no interpolating
     * scheme follows, so near the terminator the error falls more slowly and the order over all
     * voxels comes out at ~0.7. Asserted: >= 0.6 over all voxels, >= 0.85 over the interior
     * (|K| <= 0.45, at least 0.15 inside the surface). */
    const double sigma = 2.0;
    const double lights[2][4] = {{SUN, 0.31, 0.53, 0.79}, {PT, 3, 2, 4}};
    const char *names[2] = {"sun (0.31, 0.53, 0.79)", "point (3, 2, 4)"};
    for (int l = 0; l < 2; l++) {
        double e[3], ei[3];
        for (int r = 0; r < 3; r++) {
            int n = 32 << r;
            grid g = grid_new(n, n, n);
            sphere(&g, 0.6);
            const double L[3] = {lights[l][1], lights[l][2], lights[l][3]};
            CHECK(shade(&g, (int)lights[l][0], L[0], L[1], L[2], sigma) == CV_OK, "sphere");
            e[r] = rmse_vs_ref(&g, (int)lights[l][0], L, sigma, r == 2 ? 5 : 1, 1.0);
            ei[r] = rmse_vs_ref(&g, (int)lights[l][0], L, sigma, r == 2 ? 5 : 1, 0.45);
            grid_free(&g);
        }
        double o = 0.5 * log2(e[0] / e[2]), oi = 0.5 * log2(ei[0] / ei[2]);
        printf("  convergence, %s: RMSE %.5f (32^3) %.5f (64^3) %.5f (128^3), order %.2f; interior %.5f %.5f %.5f, order %.2f\n",
               names[l], e[0], e[1], e[2], o, ei[0], ei[1], ei[2], oi);
        CHECK(e[1] < e[0] && e[2] < e[1] && ei[1] < ei[0] && ei[2] < ei[1], "%s: error decreases under refinement", names[l]);
        CHECK(o >= 0.6, "%s: observed order %.2f >= 0.6", names[l], o);
        CHECK(oi >= 0.85, "%s: observed order in the interior %.2f >= 0.85", names[l], oi);
    }
}

static void test_point_inside(void) {
    /* Light at the centre of voxel (16, 16, 16) of a 33^3 grid (the origin). */
    const int n = 33, c = 16;
    grid g = grid_new(n, n, n);
    const double sigma = 40.0;
    /* empty grid, then one dense voxel 4 voxels away along +x */
    g.rho[at(&g, c + 4, c, c)] = 1.0f;
    for (uint32_t q = 0; q < g.count; q++) g.T[q] = NAN;
    CHECK(shade(&g, PT, 0, 0, 0, sigma) == CV_OK, "inside");
    int finite = 1;
    for (uint32_t q = 0; q < g.count; q++) finite &= isfinite(g.T[q]) && g.T[q] >= 0.0f && g.T[q] <= 1.0f;
    CHECK(finite, "light inside: every voxel written, finite, in [0, 1]");
    int near = 1;
    for (int dk = -1; dk <= 1; dk++)
        for (int dj = -1; dj <= 1; dj++)
            for (int di = -1; di <= 1; di++) near &= g.T[at(&g, c + di, c + dj, c + dk)] == 1.0f;
    CHECK(near, "T = 1 at the light and its 26 neighbours");
    double behind = g.T[at(&g, c + 8, c, c)], far = g.T[at(&g, c + 15, c, c)];
    double opposite = g.T[at(&g, c - 8, c, c)], side = g.T[at(&g, c + 8, c + 8, c)];
    double exact = ref_T(&g, PT, (double[3]){0, 0, 0}, sigma, c + 8, c, c);
    printf("  dense voxel 4 voxels from a light inside: T behind %.4f (exact %.4f), 15 voxels out %.4f, opposite %.4f, 45 deg off %.4f\n",
           behind, exact, far, opposite, side);
    CHECK(behind < 0.5 && far < 0.8, "shadow behind the dense voxel (%g, %g)", behind, far);
    CHECK(opposite == 1.0f, "no shadow on the light's other side (%g)", opposite);
    CHECK(side > 0.999, "no shadow 45 degrees off (%g)", side);

    /* An off-axis dense voxel at (+4, +2, +1) from a light off the voxel centres: the shadow's
     * minimum in each slab i = c + 4m lies on the radial line, within a voxel. */
    memset(g.rho, 0, 4 * g.count);
    const double Lw[3] = {0.3 * g.h, -0.2 * g.h, 0.1 * g.h};
    g.rho[at(&g, c + 4, c + 2, c + 1)] = 1.0f;
    CHECK(shade(&g, PT, Lw[0], Lw[1], Lw[2], sigma) == CV_OK, "inside, off-axis");
    int radial = 1;
    for (int m = 2; m <= 3; m++) {
        int i = c + 4 * m;
        double best = 2.0;
        int bj = -1, bk = -1;
        for (int k = 0; k < n; k++)
            for (int j = 0; j < n; j++)
                if (g.T[at(&g, i, j, k)] < best) { best = g.T[at(&g, i, j, k)]; bj = j; bk = k; }
        /* the radial line from L through the dense voxel's centre, at slab i */
        double Lu[3] = {Lw[0] / g.h + c, Lw[1] / g.h + c, Lw[2] / g.h + c};
        double t = (i - Lu[0]) / (c + 4 - Lu[0]);
        double yj = Lu[1] + t * (c + 2 - Lu[1]), zk = Lu[2] + t * (c + 1 - Lu[2]);
        printf("  off-axis shadow at slab +%d: min T %.4f at (%d, %d), radial line at (%.2f, %.2f)\n",
               4 * m, best, bj - c, bk - c, yj - c, zk - c);
        radial &= best < 0.9 && fabs(bj - yj) <= 1.0 && fabs(bk - zk) <= 1.0;
    }
    CHECK(radial, "off-axis dense voxel: shadow minimum on the radial line");
    grid_free(&g);
}

static void test_symmetry(void) {
    /* Mirror-symmetric density (x -> -x) and light on the mirror plane: T mirror-symmetric. Then
     * the grid transposed (x <-> z) with the light transposed: T transposed. Both exercise the
     * pyramid bookkeeping on every axis and side. */
    const int nx = 24, ny = 19, nz = 21;
    grid g = grid_new(nx, ny, nz);
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx / 2; i++) {
                float v = rnd() < 0.4 ? (float)rnd() : 0.0f;
                g.rho[at(&g, i, j, k)] = v;
                g.rho[at(&g, nx - 1 - i, j, k)] = v;
            }
    const double lights[][4] = {{PT, 0, 0.1, -0.05}, {PT, 0, 2.5, 1.5}, {PT, 0, -0.93, 0.2}, {SUN, 0, 0.4, -0.7}};
    double worst = 0.0;
    for (int l = 0; l < 4; l++) {
        CHECK(shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 3.0) == CV_OK, "symmetric");
        for (int k = 0; k < nz; k++)
            for (int j = 0; j < ny; j++)
                for (int i = 0; i < nx; i++)
                    worst = fmax(worst, fabs(g.T[at(&g, i, j, k)] - g.T[at(&g, nx - 1 - i, j, k)]));
    }
    CHECK(worst < 1e-5, "mirror symmetry: max difference %.3g", worst);

    grid t = grid_new(nz, ny, nx); /* t(k, j, i) = g(i, j, k) */
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) t.rho[at(&t, k, j, i)] = g.rho[at(&g, i, j, k)];
    /* (lights in the original frame; x batches of the x pyramid against the z pyramid, lights
     * close to a face whose margins reach far) */
    const double tl[][4] = {{PT, 0.13, -0.2, 0.31}, {PT, -1.7, 0.4, 2.2}, {SUN, 0.3, -0.5, 0.2},
                            {PT, -1.03, 0.3, 0.2}, {PT, 1.01, -0.77, 0.9}, {PT, 0.999, 0.0, 0.01}, {PT, 5, 0.3, -4}};
    worst = 0.0;
    for (int l = 0; l < 7; l++) {
        CHECK(shade(&g, (int)tl[l][0], tl[l][1], tl[l][2], tl[l][3], 3.0) == CV_OK, "transposed a");
        CHECK(shade(&t, (int)tl[l][0], tl[l][3], tl[l][2], tl[l][1], 3.0) == CV_OK, "transposed b");
        for (int k = 0; k < nz; k++)
            for (int j = 0; j < ny; j++)
                for (int i = 0; i < nx; i++)
                    worst = fmax(worst, fabs(g.T[at(&g, i, j, k)] - t.T[at(&t, k, j, i)]));
    }
    CHECK(worst < 1e-5, "transposed grid and light: max difference %.3g", worst);
    grid_free(&t);
    grid_free(&g);
}

static void test_far_light(void) {
    /* A point light receding along a direction converges to the sun. */
    grid g = grid_new(20, 20, 20);
    for (uint32_t q = 0; q < g.count; q++) g.rho[q] = rnd() < 0.5 ? (float)rnd() : 0.0f;
    const double u[3] = {0.31, 0.53, 0.79};
    const double len = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    float *sun = malloc(4 * g.count);
    CHECK(shade(&g, SUN, u[0], u[1], u[2], 2.0) == CV_OK, "far: sun");
    memcpy(sun, g.T, 4 * g.count);
    double prev = INFINITY;
    int conv = 1;
    for (double R = 10; R <= 1e9; R *= 10) {
        CHECK(shade(&g, PT, R * u[0] / len, R * u[1] / len, R * u[2] / len, 2.0) == CV_OK, "far: point");
        double e = 0.0;
        for (uint32_t q = 0; q < g.count; q++) e = fmax(e, fabs(g.T[q] - sun[q]));
        conv &= e <= prev || e < 1e-6;
        prev = e;
    }
    CHECK(conv && prev < 1e-5, "point light -> sun as the distance grows (1e9: %.3g)", prev);
    free(sun);
    grid_free(&g);
}

static void test_extremes(void) {
    const int dims[][3] = {{1, 1, 1}, {3, 200, 7}, {256, 256, 8}, {1, 1, 64}, {17, 1, 9}};
    const double dist[] = {1.01, 2, 25, 1e3, 1e6, 1e9};
    const double dirs[][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {1, 1, 1}, {-1, 1, -1}, {0.5772156649, 0.3183098862, -0.7071067812}};
    const double sigmas[] = {0.0, 1e-3, 1.0, 1e4};
    int all_ok = 1, runs = 0;
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        grid g = grid_new(dims[d][0], dims[d][1], dims[d][2]);
        const double ex = dims[d][0] * g.h / 2, ey = dims[d][1] * g.h / 2, ez = dims[d][2] * g.h / 2;
        /* inside, at a voxel centre, on a face, grazing a face from outside, at a corner */
        const double special[][3] = {{0.01, -0.02, 0.003}, {centre(0, dims[d][0], g.h), centre(0, dims[d][1], g.h), centre(0, dims[d][2], g.h)},
                                     {ex, 0.1 * ey, -0.2 * ez}, {0.3 * ex, ey + 1e-9, 0.1}, {-ex, -ey, ez}, {0.5 * ex, -0.5 * ey, ez + 0.3 * g.h}};
        const int nspecial = sizeof special / sizeof special[0];
        for (int fill = 0; fill < 3; fill++) {
            for (uint32_t q = 0; q < g.count; q++)
                g.rho[q] = fill == 0 ? 0.0f : fill == 1 ? 1.0f : (q % 7 == 0 ? NAN : q % 11 == 0 ? INFINITY : q % 13 == 0 ? -INFINITY : (float)(3 * rnd() - 1));
            for (size_t s = 0; s < sizeof sigmas / sizeof sigmas[0]; s++) {
                const int big = g.count > 100000;
                for (size_t a = 0; a < sizeof dirs / sizeof dirs[0]; a++) {
                    if (big && a % 2) continue;
                    double len = sqrt(dirs[a][0] * dirs[a][0] + dirs[a][1] * dirs[a][1] + dirs[a][2] * dirs[a][2]);
                    const size_t nd = sizeof dist / sizeof dist[0];
                    for (size_t r = 0; r <= nd + (size_t)nspecial; r++) {
                        if (r > nd && a > 0) continue; /* special positions once per fill/sigma */
                        if (big && r > 0 && r < nd && r % 2) continue;
                        int kind = r == nd ? SUN : PT;
                        double L[3];
                        for (int c = 0; c < 3; c++)
                            L[c] = r < nd ? dirs[a][c] * dist[r] / len : r == nd ? dirs[a][c] : special[r - nd - 1][c];
                        for (uint32_t q = 0; q < g.count; q++) g.T[q] = NAN;
                        int err = shade(&g, kind, L[0], L[1], L[2], sigmas[s]);
                        int ok = err == CV_OK && all_in_unit(&g);
                        if (ok && fill == 0) for (uint32_t q = 0; q < g.count; q++) ok &= g.T[q] == 1.0f;
                        if (!ok) printf("  extreme failed: dims %d %d %d fill %d sigma %g light %d (%g, %g, %g) err %d\n",
                                        dims[d][0], dims[d][1], dims[d][2], fill, sigmas[s], kind, L[0], L[1], L[2], err);
                        all_ok &= ok;
                        runs++;
                    }
                }
            }
        }
        grid_free(&g);
    }
    CHECK(all_ok, "all %d extreme cases: every voxel written, finite, in [0, 1] (and 1 when empty)", runs);
}

/* ---- timing ------------------------------------------------------------------------------- */

/* A seeded cloud: thresholded sum of Gaussian blobs with value noise; about a third non-empty. */
static void cloud(grid *g) {
    double c[12][4];
    for (int b = 0; b < 12; b++) {
        for (int a = 0; a < 3; a++) c[b][a] = rnd() * 1.2 - 0.6;
        c[b][3] = 0.15 + 0.2 * rnd();
    }
    for (int k = 0; k < g->n[2]; k++)
        for (int j = 0; j < g->n[1]; j++)
            for (int i = 0; i < g->n[0]; i++) {
                double x = centre(i, g->n[0], g->h), y = centre(j, g->n[1], g->h), z = centre(k, g->n[2], g->h);
                double s = 0.0;
                for (int b = 0; b < 12; b++) {
                    double dx = x - c[b][0], dy = y - c[b][1], dz = z - c[b][2];
                    s += exp(-(dx * dx + dy * dy + dz * dz) / (2 * c[b][3] * c[b][3]));
                }
                s += 0.3 * (rnd() - 0.5);
                g->rho[at(g, i, j, k)] = s > 0.6 ? (float)fmin(1.0, s - 0.6) : 0.0f;
            }
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void time_grid(int n, int runs) {
    grid g = grid_new(n, n, n);
    cloud(&g);
    uint32_t full = 0;
    for (uint32_t q = 0; q < g.count; q++) full += g.rho[q] > 0.0f;
    const double lights[][4] = {{SUN, 0.31, 0.53, 0.79}, {SUN, 0, 0, 1}, {SUN, 1, 0.2, 0.1}, {PT, 3, 2, 4},
                                {PT, 0.3, 0.2, 4}, {PT, 4, 0.3, 0.2}, {PT, 0.1, -0.2, 0.05}};
    const char *names[] = {"sun (0.31,0.53,0.79)", "sun +z", "sun ~x", "point (3,2,4)", "point ~z", "point ~x", "point inside"};
    const int nl = sizeof names / sizeof names[0];
    printf("  %d^3 (%.0f%% non-empty), median (min) of %d:", n, 100.0 * full / g.count, runs);
    for (int l = 0; l < nl; l++) {
        double t[15];
        for (int r = 0; r < runs; r++) {
            double t0 = now_ms();
            shade(&g, (int)lights[l][0], lights[l][1], lights[l][2], lights[l][3], 8.0);
            t[r] = now_ms() - t0;
        }
        qsort(t, (size_t)runs, sizeof t[0], cmp_double);
        printf(" %s %.1f (%.1f) ms;", names[l], t[runs / 2], t[0]);
    }
    printf("\n");
    grid_free(&g);
}

int main(int argc, char **argv) {
    if (argc == 3 && strcmp(argv[1], "--time") == 0) {
        time_grid(atoi(argv[2]), 7);
        return 0;
    }
    test_errors();
    test_memory();
    test_empty_and_zero_sigma();
    test_slab();
    test_column();
    test_convergence();
    test_point_inside();
    test_symmetry();
    test_far_light();
    test_extremes();
    time_grid(64, 3);
    printf("physical: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
