/* Per-axis voxel spacing (the `spacing` argument of every shading and render function):
 * analytic transmittance through a homogeneous box with uneven voxels, for the exact reference
 * and (along the axes) the physical sweep; the physical sweep against the exact reference for a
 * smooth cloud; scale invariance; the thesis orders staying bit-identical; CPU-rendered
 * proportions; and the error code for bad spacing. World voxel sizes are recomputed here from
 * the header's formula h_a = 2 s_a / max_b(n_b s_b). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "../../wasm/cloudview.h"
#include "check.h"

static void sizes(const int n[3], const double s[3], double h[3]) {
    double m = 0;
    for (int a = 0; a < 3; a++) if (n[a] * s[a] > m) m = n[a] * s[a];
    for (int a = 0; a < 3; a++) h[a] = 2.0 * s[a] / m;
}

/* Distance from p (inside the box [-e, e]) along unit u to the box face. */
static double exit_dist(const double p[3], const double u[3], const double e[3]) {
    double t = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (u[a] > 0) t = fmin(t, (e[a] - p[a]) / u[a]);
        else if (u[a] < 0) t = fmin(t, (-e[a] - p[a]) / u[a]);
    }
    return t;
}

static float *filled(int n, float v) {
    float *d = malloc(sizeof(float) * (size_t)n);
    for (int i = 0; i < n; i++) d[i] = v;
    return d;
}

/* Homogeneous box, density c: T_K = exp(-sigma c * length of the path to the light inside the box). */
static void homogeneous(const int n[3], const double s[3], int kind, const double l[3], int physical, double tol) {
    const int nv = n[0] * n[1] * n[2];
    const double c = 0.5, sigma = 3.0;
    float *rho = filled(nv, (float)c), *T = malloc(sizeof(float) * (size_t)nv);
    int err;
    if (physical) {
        size_t wb = cv_physical_work_bytes(n[0], n[1], n[2]);
        void *work = malloc(wb ? wb : 1);
        err = cv_shade_physical(rho, n[0], n[1], n[2], s, kind, l[0], l[1], l[2], sigma, T, work, wb);
        free(work);
    } else {
        err = cv_shade_exact(rho, n[0], n[1], n[2], s, kind, l[0], l[1], l[2], sigma, 0.25, NULL, NULL, 0, T);
    }
    CHECK(err == CV_OK, "%s: error %d", physical ? "physical" : "exact", err);
    double h[3], e[3];
    sizes(n, s, h);
    for (int a = 0; a < 3; a++) e[a] = n[a] * h[a] / 2;
    double worst = 0;
    for (int k = 0; k < n[2]; k++)
        for (int j = 0; j < n[1]; j++)
            for (int i = 0; i < n[0]; i++) {
                const double p[3] = {(i + 0.5) * h[0] - e[0], (j + 0.5) * h[1] - e[1], (k + 0.5) * h[2] - e[2]};
                double u[3], len;
                if (kind == CV_LIGHT_DIRECTIONAL) {
                    const double m = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
                    for (int a = 0; a < 3; a++) u[a] = l[a] / m;
                    len = exit_dist(p, u, e);
                } else {
                    const double w[3] = {l[0] - p[0], l[1] - p[1], l[2] - p[2]};
                    const double m = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
                    for (int a = 0; a < 3; a++) u[a] = w[a] / m;
                    len = fmin(m, exit_dist(p, u, e));
                }
                const double want = exp(-sigma * c * len);
                const double got = T[i + n[0] * (j + n[1] * k)];
                if (fabs(got - want) > worst) worst = fabs(got - want);
            }
    CHECK(worst <= tol, "%s homogeneous %dx%dx%d spacing (%g,%g,%g) light %d (%g,%g,%g): max |T - exact| %.3g > %.3g",
          physical ? "physical" : "exact", n[0], n[1], n[2], s[0], s[1], s[2], kind, l[0], l[1], l[2], worst, tol);
    free(rho);
    free(T);
}

/* A smooth blob (Gaussian) sampled on the grid. */
static float *blob(const int n[3], const double s[3]) {
    double h[3], e[3];
    sizes(n, s, h);
    for (int a = 0; a < 3; a++) e[a] = n[a] * h[a] / 2;
    float *d = malloc(sizeof(float) * (size_t)n[0] * n[1] * n[2]);
    for (int k = 0, q = 0; k < n[2]; k++)
        for (int j = 0; j < n[1]; j++)
            for (int i = 0; i < n[0]; i++, q++) {
                const double x = ((i + 0.5) * h[0] - e[0]) / e[0], y = ((j + 0.5) * h[1] - e[1]) / e[1],
                             z = ((k + 0.5) * h[2] - e[2]) / e[2];
                d[q] = (float)(0.8 * exp(-3.0 * (x * x + y * y + z * z)));
            }
    return d;
}

static double physical_vs_exact(const int n[3], const double s[3], int kind, const double l[3], double sigma) {
    const int nv = n[0] * n[1] * n[2];
    float *rho = blob(n, s), *Tp = malloc(sizeof(float) * (size_t)nv), *Te = malloc(sizeof(float) * (size_t)nv);
    size_t wb = cv_physical_work_bytes(n[0], n[1], n[2]);
    void *work = malloc(wb ? wb : 1);
    int e1 = cv_shade_physical(rho, n[0], n[1], n[2], s, kind, l[0], l[1], l[2], sigma, Tp, work, wb);
    int e2 = cv_shade_exact(rho, n[0], n[1], n[2], s, kind, l[0], l[1], l[2], sigma, 0.1, NULL, NULL, 0, Te);
    CHECK(e1 == CV_OK && e2 == CV_OK, "physical/exact errors %d %d", e1, e2);
    double worst = 0;
    for (int q = 0; q < nv; q++) worst = fmax(worst, fabs((double)Tp[q] - Te[q]));
    free(rho); free(Tp); free(Te); free(work);
    return worst;
}

static int same(const float *a, const float *b, int n) { return memcmp(a, b, sizeof(float) * (size_t)n) == 0; }

int main(void) {
    /* Exact reference: analytic for suns and point lights (inside and outside), several spacings. */
    const int n1[3] = {6, 5, 4};
    const double sp[][3] = {{1, 1, 1}, {1, 2.5, 0.3}, {10000, 10000, 50}, {0.2, 3, 1}};
    const double suns[][3] = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}, {0.3, -0.5, 0.8}, {-1, 1, 0.2}};
    const double points[][3] = {{0.1, -0.05, 0.02}, {3, 2, 5}, {-0.4, 0.3, -2}};
    for (size_t a = 0; a < sizeof sp / sizeof sp[0]; a++) {
        for (size_t b = 0; b < sizeof suns / sizeof suns[0]; b++) homogeneous(n1, sp[a], CV_LIGHT_DIRECTIONAL, suns[b], 0, 2e-6);
        for (size_t b = 0; b < sizeof points / sizeof points[0]; b++) homogeneous(n1, sp[a], CV_LIGHT_POINT, points[b], 0, 2e-6);
        /* The physical sweep is exact for a homogeneous box under an axis-aligned sun. */
        for (size_t b = 0; b < 3; b++) homogeneous(n1, sp[a], CV_LIGHT_DIRECTIONAL, suns[b], 1, 2e-6);
    }

    /* Physical vs exact on a smooth blob: uneven voxels keep the scheme's accuracy. */
    {
        const int nc[3] = {24, 24, 24}, na[3] = {24, 24, 48};
        const double cubic[3] = {1, 1, 1}, flat[3] = {1, 1, 0.25}, tall[3] = {1, 1, 3};
        const double sun[3] = {0.4, 0.3, 0.85}, pt[3] = {0.6, -0.9, 1.4};
        const double ec = physical_vs_exact(nc, cubic, CV_LIGHT_DIRECTIONAL, sun, 4.0);
        const double ef = physical_vs_exact(na, flat, CV_LIGHT_DIRECTIONAL, sun, 4.0);
        const double et = physical_vs_exact(nc, tall, CV_LIGHT_DIRECTIONAL, sun, 4.0);
        const double pf = physical_vs_exact(na, flat, CV_LIGHT_POINT, pt, 4.0);
        printf("  physical vs exact, max |dT|: cubic sun %.4f, flat (1,1,0.25) sun %.4f, tall (1,1,3) sun %.4f, flat point %.4f\n",
               ec, ef, et, pf);
        /* The scheme's own (first-order, cross-ray) error at this size is ~0.05 for cubic voxels;
         * uneven voxels must not make it worse. */
        CHECK(ec < 0.06 && ef <= 1.3 * ec && et <= 1.3 * ec && pf <= 1.3 * ec,
              "physical vs exact with spacing: cubic %.4f, flat %.4f, tall %.4f, flat point %.4f", ec, ef, et, pf);
    }

    /* Scale invariance and the NULL default: bit-identical results. */
    {
        const int n[3] = {9, 7, 5};
        const int nv = n[0] * n[1] * n[2];
        float *rho = blob(n, (const double[3]){1, 2, 3});
        float *A = malloc(sizeof(float) * nv), *B = malloc(sizeof(float) * nv), *I = malloc(sizeof(float) * nv);
        const double s1[3] = {1, 2, 3}, s10[3] = {10, 20, 30}, s2[3] = {2, 2, 2};
        size_t wb = cv_physical_work_bytes(n[0], n[1], n[2]), tb = cv_thesis_work_bytes(n[0], n[1], n[2]);
        void *work = malloc(wb > tb ? wb : tb);
        cv_shade_physical(rho, n[0], n[1], n[2], s1, CV_LIGHT_POINT, 0.3, 1.5, 0.7, 5.0, A, work, wb);
        cv_shade_physical(rho, n[0], n[1], n[2], s10, CV_LIGHT_POINT, 0.3, 1.5, 0.7, 5.0, B, work, wb);
        CHECK(same(A, B, nv), "physical: spacing (1,2,3) and (10,20,30) differ");
        cv_shade_physical(rho, n[0], n[1], n[2], s2, CV_LIGHT_POINT, 0.3, 1.5, 0.7, 5.0, A, work, wb);
        cv_shade_physical(rho, n[0], n[1], n[2], NULL, CV_LIGHT_POINT, 0.3, 1.5, 0.7, 5.0, B, work, wb);
        CHECK(same(A, B, nv), "physical: spacing (2,2,2) and NULL differ");
        cv_shade_exact(rho, n[0], n[1], n[2], s1, CV_LIGHT_DIRECTIONAL, 1, 2, 3, 5.0, 0.25, NULL, NULL, 0, A);
        cv_shade_exact(rho, n[0], n[1], n[2], s10, CV_LIGHT_DIRECTIONAL, 1, 2, 3, 5.0, 0.25, NULL, NULL, 0, B);
        CHECK(same(A, B, nv), "exact: spacing (1,2,3) and (10,20,30) differ");
        /* Thesis: quick and radix stay bit-identical with uneven voxels (integer keys). */
        const double odd[3] = {1, 0.37, 2.2};
        for (int kind = 0; kind < 2; kind++) {
            float *I2 = malloc(sizeof(float) * nv);
            int e1 = cv_shade_thesis(rho, n[0], n[1], n[2], odd, kind, 0.7, -1.3, 2.1, CV_ORDER_QUICK, A, I, work, tb);
            int e2 = cv_shade_thesis(rho, n[0], n[1], n[2], odd, kind, 0.7, -1.3, 2.1, CV_ORDER_RADIX, B, I2, work, tb);
            CHECK(e1 == CV_OK && e2 == CV_OK && same(A, B, nv) && same(I, I2, nv), "thesis quick != radix with spacing (kind %d)", kind);
            free(I2);
        }
        free(rho); free(A); free(B); free(I); free(work);
    }

    /* thesis-physical down a 1x1xN column along a sun from +z: T_k is the product of
     * exp(-sigma rho h_z) over the voxels above (one voxel along the light is h_z long). */
    {
        const int nz = 6;
        const double s[3] = {1, 1, 0.1};
        float rho[6] = {0.2f, 0.5f, 0.1f, 0.9f, 0.3f, 0.7f}, T[6], I[6];
        size_t tb = cv_thesis_work_bytes(1, 1, nz);
        void *work = malloc(tb);
        int err = cv_shade_thesis_physical(rho, 1, 1, nz, s, CV_LIGHT_DIRECTIONAL, 0, 0, 1, 2.0, CV_ORDER_QUICK, T, I, work, tb);
        const double hz = 2.0 * 0.1 / fmax(1.0, nz * 0.1);
        double want = 1.0, worst = 0;
        for (int k = nz - 1; k >= 0; k--) {
            worst = fmax(worst, fabs(T[k] - want));
            want *= exp(-2.0 * rho[k] * hz);
        }
        CHECK(err == CV_OK && worst < 1e-6, "thesis-physical column with h_z %.3f: max error %.3g (error %d)", hz, worst, err);
        free(work);
    }

    /* CPU render: a full box with spacing (1, 1, 0.25) seen from the side fills a quarter as
     * many rows as columns (a long, narrow lens so the projection is nearly orthographic). */
    {
        const int n[3] = {16, 16, 16};
        const int nv = n[0] * n[1] * n[2];
        float *rho = filled(nv, 1.0f), *light = filled(nv, 1.0f);
        const double s[3] = {1, 1, 0.25};
        double view[CV_VIEW_DOUBLES] = {0, -400, 0, 0, 0, 0, 0, 0, 1, 0.5, 100, 0.5, 1, 1, 1, 1, 0, 0, 0};
        const int W = 200, H = 200;
        float *rgb = malloc(sizeof(float) * 3 * W * H);
        int err = cv_render(rho, light, n[0], n[1], n[2], s, view, W, H, rgb);
        int rows = 0, cols = 0;
        for (int y = 0; y < H; y++) if (rgb[3 * (y * W + W / 2)] > 0.5f) rows++;
        for (int x = 0; x < W; x++) if (rgb[3 * ((H / 2) * W + x)] > 0.5f) cols++;
        /* Box 2 x 0.5 world units at distance 400 under a 0.5 degree fov: 2 / (400 tan 0.25 deg) = 0.573 of the width. */
        const double want_cols = W * 2.0 / (2 * 400 * tan(0.25 * 3.14159265358979323846 / 180));
        CHECK(err == CV_OK && abs(cols - (int)lround(want_cols)) <= 2 && abs(rows * 4 - cols) <= 4,
              "render proportions: %d rows x %d columns (want %.1f columns, rows = columns / 4), error %d", rows, cols, want_cols, err);
        free(rgb); free(rho); free(light);
    }

    /* Bad spacing: every function refuses it with CV_ERR_SPACING. */
    {
        const double bad[][3] = {{0, 1, 1}, {1, -1, 1}, {1, 1, NAN}, {INFINITY, 1, 1}, {1, 1, 1e-7}};
        float rho[8] = {0}, T[8], I[8], rgb[12];
        static unsigned char work[1 << 16]; /* >= cv_thesis_work_bytes(2, 2, 2) */
        double view[CV_VIEW_DOUBLES] = {0, -4, 0, 0, 0, 0, 0, 0, 1, 50, 100, 0.5, 1, 1, 1, 1, 0, 0, 0};
        double medium[CV_MEDIUM_DOUBLES];
        memset(medium, 0, sizeof medium);
        for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
            const double *s = bad[b];
            int e = cv_shade_thesis(rho, 2, 2, 2, s, 0, 0, 0, 5, 0, T, I, work, sizeof work);
            CHECK(e == CV_ERR_SPACING, "thesis spacing %zu: %d", b, e);
            CHECK(cv_shade_thesis_physical(rho, 2, 2, 2, s, 0, 0, 0, 5, 1.0, 0, T, I, work, sizeof work) == CV_ERR_SPACING, "thesis-physical spacing %zu", b);
            CHECK(cv_shade_physical(rho, 2, 2, 2, s, 0, 0, 0, 5, 1.0, T, work, sizeof work) == CV_ERR_SPACING, "physical spacing %zu", b);
            CHECK(cv_shade_exact(rho, 2, 2, 2, s, 0, 0, 0, 5, 1.0, 0.25, NULL, NULL, 0, T) == CV_ERR_SPACING, "exact spacing %zu", b);
            CHECK(cv_render(rho, T, 2, 2, 2, s, view, 2, 2, rgb) == CV_ERR_SPACING, "render spacing %zu", b);
            CHECK(cv_render_physical(rho, T, NULL, 2, 2, 2, s, view, medium, 2, 2, rgb) == CV_ERR_SPACING, "render-physical spacing %zu", b);
        }
    }

    printf("spacing: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
