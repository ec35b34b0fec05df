/* Tests of the multiple-scattering volume (wasm/multiscatter.c, cv_shade_multiscatter) and of
 * the renderer's ms = 2 path. Expected values come from closed forms computed here (the 1-D
 * diffusion equation with Marshak boundaries and an exponential source), from the discrete
 * system's own balance (injected = absorbed + escaped), from symmetry and from refinement.
 *
 * Output convention (cloudview.h): C = CV_MS_CHANNELS floats per voxel, M0 = phi / (4 pi) and
 * the vector M1 = 3 g F / (4 pi); the forward beam T^(1 - albedo max(g, 0)) - T is the renderer's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cloudview.h"
#include "check.h"

#define PI 3.14159265358979323846
#define C CV_MS_CHANNELS

typedef struct { float *out; double st[CV_MS_STATS]; int err; } ms_run;

static ms_run run_ms(const float *rho, const float *T, int nx, int ny, int nz, const double *sp, int kind,
                     double lx, double ly, double lz, double sig, double alb, double g, int level, int cycles) {
    ms_run r;
    const size_t n = (size_t)nx * ny * nz;
    const size_t wb = cv_multiscatter_work_bytes(nx, ny, nz, level);
    void *w = malloc(wb + 16);
    r.out = malloc(n * C * sizeof(float) + 8);
    r.err = cv_shade_multiscatter(rho, nx, ny, nz, sp, kind, lx, ly, lz, sig, alb, g, T, level, cycles, r.out, r.st, w, wb);
    free(w);
    return r;
}

/* ---- 1-D slab: nx = ny = 1 with huge lateral voxels (side leakage ~1e-8) ---------------- */
/* -D phi'' + sa phi = S0 exp(-k (Z - z)) on [0, Z], phi - 2D phi' = 0 at 0, phi + 2D phi' = 0 at Z. */
typedef struct { double A, B, P, k, kap, D; } slab_sol;

static slab_sol slab_solution(double sig, double alb, double g, double Z) {
    slab_sol s;
    const double f = g > 0 ? g : 0;
    s.k = sig * (1 - alb * f);
    s.D = 1 / (3 * sig * (1 - alb * g));
    const double sa = sig * (1 - alb), S0 = sig * alb * (1 - f);
    s.kap = sqrt(sa / s.D);
    s.P = S0 / (sa - s.D * s.k * s.k);
    const double D = s.D, kap = s.kap, P = s.P, k = s.k;
    const double ch = cosh(kap * Z), sh = sinh(kap * Z), ekz = exp(-k * Z);
    const double a11 = 1, a12 = -2 * D * kap, b1 = -(P * ekz - 2 * D * P * k * ekz);
    const double a21 = ch + 2 * D * kap * sh, a22 = sh + 2 * D * kap * ch, b2 = -(P + 2 * D * P * k);
    const double det = a11 * a22 - a12 * a21;
    s.A = (b1 * a22 - a12 * b2) / det;
    s.B = (a11 * b2 - a21 * b1) / det;
    return s;
}

/* Relative L2 errors of phi and F.omega over the slab's cells; *inj gets the injected power. */
static void slab_errors(int N, double tau, double alb, double g, int level, double *ephi, double *eflux, double *bal,
                        double *inj_err) {
    const double sp[3] = {1e4, 1e4, 1};
    const double hz = 2.0 / 1e4, Z = N * hz, sig = tau / Z;
    float *rho = malloc(N * sizeof(float)), *T = malloc(N * sizeof(float));
    for (int k = 0; k < N; k++) { rho[k] = 1; T[k] = (float)exp(-sig * (Z - (k + 0.5) * hz)); }
    ms_run r = run_ms(rho, T, 1, 1, N, sp, CV_LIGHT_DIRECTIONAL, 0, 0, 1, sig, alb, g, level, 32);
    CHECK(r.err == CV_OK, "slab N %d: err %d", N, r.err);
    const slab_sol s = slab_solution(sig, alb, g, Z);
    const double f = g > 0 ? g : 0;
    double se = 0, sn = 0, fe = 0, fn = 0;
    for (int k = 0; k < N; k++) {
        const double z = (k + 0.5) * hz, ez = exp(-s.k * (Z - z));
        const double phi = s.A * cosh(s.kap * z) + s.B * sinh(s.kap * z) + s.P * ez;
        const double dphi = s.kap * (s.A * sinh(s.kap * z) + s.B * cosh(s.kap * z)) + s.P * s.k * ez;
        const double Fw = s.D * dphi; /* F_z = -D phi', omega = -z */
        const double pn = 4 * PI * r.out[C * k];
        se += (pn - phi) * (pn - phi); sn += phi * phi;
        if (g != 0) {
            const double fnum = -r.out[C * k + 3] * 4 * PI / (3 * g); /* F.omega = -F_z */
            fe += (fnum - Fw) * (fnum - Fw); fn += Fw * Fw;
        }
    }
    *ephi = sqrt(se / sn);
    *eflux = fn > 0 ? sqrt(fe / fn) : 0;
    *bal = fabs(r.st[0] - r.st[1] - r.st[2]) / r.st[0];
    /* the source integrates exactly over each uniform voxel: injected = area S0 / k (1 - e^-kZ) */
    const double S0 = sig * alb * (1 - f), area = 2.0 * 2.0;
    *inj_err = fabs(r.st[0] - area * S0 / s.k * (1 - exp(-s.k * Z))) / r.st[0];
    free(rho); free(T); free(r.out);
}

static void test_slab(void) {
    const struct { double tau, alb, g; } cases[] = {{10, 0.99, 0.85}, {30, 0.999, 0.0}, {5, 0.9, 0.5}, {20, 0.99999, 0.85}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double e[4], ef[4], bal, inj;
        const int Ns[4] = {8, 16, 32, 64};
        for (int q = 0; q < 4; q++) {
            slab_errors(Ns[q], cases[c].tau, cases[c].alb, cases[c].g, 0, &e[q], &ef[q], &bal, &inj);
            CHECK(bal < 2e-4, "slab tau %g: balance %.2e", cases[c].tau, bal);
            CHECK(inj < 1e-5, "slab tau %g N %d: injected vs closed form %.2e", cases[c].tau, Ns[q], inj);
        }
        printf("slab tau %g albedo %g g %g: phi rel L2 %.2e %.2e %.2e %.2e, F.omega %.2e %.2e %.2e %.2e\n", cases[c].tau,
               cases[c].alb, cases[c].g, e[0], e[1], e[2], e[3], ef[0], ef[1], ef[2], ef[3]);
        CHECK(e[3] < (cases[c].g == 0 ? 2e-2 : 2e-3), "slab tau %g: phi error at N 64 %.2e", cases[c].tau, e[3]);
        CHECK(e[1] / e[2] > 3.0, "slab tau %g: second order (errors %.2e -> %.2e)", cases[c].tau, e[1], e[2]);
        if (cases[c].g != 0) {
            CHECK(ef[3] < 5e-3, "slab tau %g: flux error at N 64 %.2e", cases[c].tau, ef[3]);
            CHECK(ef[1] / ef[2] > 3.0, "slab tau %g: flux second order (%.2e -> %.2e)", cases[c].tau, ef[1], ef[2]);
        }
    }
    /* half resolution: 2 voxels per solve cell, upsampled */
    double e, ef, bal, inj;
    slab_errors(64, 10, 0.99, 0.85, 1, &e, &ef, &bal, &inj);
    printf("slab tau 10, level 1 (N 64 on 32 cells): phi %.2e, F.omega %.2e\n", e, ef);
    CHECK(e < 1e-2 && ef < 3e-2, "slab level 1: phi %.2e F %.2e", e, ef);
}

/* ---- a uniform ball (radius R, centred) under a sun along +z: T analytic ---------------- */
static void ball(int N, double R, double sig, float *rho, float *T) {
    const double h = 2.0 / N;
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                const size_t c = (size_t)i + (size_t)N * (j + (size_t)N * k);
                const double x = (i + 0.5) * h - 1, y = (j + 0.5) * h - 1, z = (k + 0.5) * h - 1;
                const double r2 = x * x + y * y + z * z;
                rho[c] = r2 < R * R ? 1.0f : 0.0f;
                const double disc = z * z - (r2 - R * R);
                double t = disc > 0 ? -z + sqrt(disc) : 0; /* path inside the ball toward +z */
                if (t < 0) t = 0;
                if (r2 >= R * R && z > 0) t = 0;
                T[c] = (float)exp(-sig * t);
            }
}

static void test_multigrid_and_balance(void) {
    const int N = 32;
    const size_t n = (size_t)N * N * N;
    float *rho = malloc(n * 4), *T = malloc(n * 4);
    ball(N, 0.8, 200, rho, T);
    for (int level = 0; level <= 1; level++) {
        ms_run r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, 200, 0.99999, 0.85, level, 10);
        CHECK(r.err == CV_OK, "ball: err %d", r.err);
        printf("ball 32^3 level %d: residual per cycle", level);
        int ok = 1;
        for (int c = 0; c < 10; c++) {
            const double prev = c ? r.st[6 + c] : r.st[6], now = r.st[7 + c];
            printf(" %.3f", now / prev);
            if (prev > 1e-5 * r.st[6] && !(now < 0.45 * prev)) ok = 0;
        }
        printf("\n");
        CHECK(ok, "ball level %d: every V-cycle cuts the residual below 0.45x (until 1e-5 |b|)", level);
        const double bal = fabs(r.st[0] - r.st[1] - r.st[2]) / r.st[0];
        printf("ball level %d: injected %.5g absorbed %.5g escaped %.5g balance %.2e\n", level, r.st[0], r.st[1], r.st[2], bal);
        CHECK(bal < 1e-4, "ball level %d: injected = absorbed + escaped (%.2e)", level, bal);
        free(r.out);
    }
    /* absorbing: albedo 0.5, more absorbed than for 0.99999 */
    ms_run r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, 200, 0.5, 0.3, 0, 12);
    const double bal = fabs(r.st[0] - r.st[1] - r.st[2]) / r.st[0];
    CHECK(bal < 1e-4 && r.st[1] > 0.3 * r.st[0], "ball albedo 0.5: balance %.2e, absorbed fraction %.3f", bal, r.st[1] / r.st[0]);
    free(r.out);
    free(rho); free(T);
}

/* ---- symmetry ------------------------------------------------------------------------------ */
static void test_symmetry(void) {
    const int N = 24;
    const size_t n = (size_t)N * N * N;
    float *rho = malloc(n * 4), *T = malloc(n * 4);
    ball(N, 0.7, 150, rho, T);
    for (int pass = 0; pass < 2; pass++) {
        ms_run r = pass == 0 ? run_ms(rho, T, N, N, N, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, 150, 0.999, 0.85, 0, 16)
                             : run_ms(rho, T, N, N, N, NULL, CV_LIGHT_POINT, 0, 0, 3, 150, 0.999, 0.85, 0, 16);
        double mx = 0, d = 0;
        for (int k = 0; k < N; k++)
            for (int j = 0; j < N; j++)
                for (int i = 0; i < N; i++) {
                    const size_t c = (size_t)i + N * (j + (size_t)N * k);
                    const size_t cm = (size_t)(N - 1 - i) + N * (j + (size_t)N * k); /* x mirror */
                    const size_t ct = (size_t)j + N * (i + (size_t)N * k);           /* x <-> y */
                    const float *o = r.out + C * c, *om = r.out + C * cm, *ot = r.out + C * ct;
                    for (int q = 0; q < C; q++) mx = fmax(mx, fabs(o[q]));
                    /* M0 and M1z are even under both; M1x is odd under the mirror; x <-> y swaps M1x, M1y */
                    d = fmax(d, fmax(fabs(o[0] - om[0]), fabs(o[0] - ot[0])));
                    d = fmax(d, fmax(fabs(o[3] - om[3]), fabs(o[3] - ot[3])));
                    d = fmax(d, fmax(fabs(o[1] + om[1]), fabs(o[2] - om[2])));
                    d = fmax(d, fmax(fabs(o[1] - ot[2]), fabs(o[2] - ot[1])));
                }
        printf("symmetry (%s): max |M - mirror(M)| / max M = %.2e\n", pass ? "point light on the axis" : "sun along z", d / mx);
        CHECK(r.err == CV_OK && d < 1e-4 * mx, "symmetry %d: %.2e", pass, d / mx);
        free(r.out);
    }
    free(rho); free(T);
}

/* ---- refinement: a cube [-0.5, 0.5]^3 (faces on voxel faces) under an oblique sun ---------- */
static void cube(int N, double sig, const double u[3], float *rho, float *T) {
    const double h = 2.0 / N;
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                const size_t c = (size_t)i + (size_t)N * (j + (size_t)N * k);
                const double x[3] = {(i + 0.5) * h - 1, (j + 0.5) * h - 1, (k + 0.5) * h - 1};
                const int in = fabs(x[0]) < 0.5 && fabs(x[1]) < 0.5 && fabs(x[2]) < 0.5;
                rho[c] = in ? 1.0f : 0.0f;
                double t = 0; /* path inside the cube from x toward the light */
                if (in) {
                    t = 1e9;
                    for (int a = 0; a < 3; a++)
                        if (u[a] != 0) t = fmin(t, ((u[a] > 0 ? 0.5 : -0.5) - x[a]) / u[a]);
                } else {
                    t = 0; /* outside: only its shadow matters little; take the entry chord */
                    double t0 = 0, t1 = 1e9;
                    for (int a = 0; a < 3; a++) {
                        const double ta = (-0.5 - x[a]) / u[a], tb = (0.5 - x[a]) / u[a];
                        t0 = fmax(t0, fmin(ta, tb)); t1 = fmin(t1, fmax(ta, tb));
                    }
                    if (t1 > t0) t = t1 - t0;
                }
                T[c] = (float)exp(-sig * t);
            }
}

static void test_refinement(void) {
    double mean[3], mean1[3];
    const int Ns[3] = {16, 32, 64};
    const double l = sqrt(0.09 + 0.04 + 1), u[3] = {0.3 / l, 0.2 / l, 1 / l};
    for (int q = 0; q < 3; q++) {
        const int N = Ns[q];
        const size_t n = (size_t)N * N * N;
        float *rho = malloc(n * 4), *T = malloc(n * 4);
        cube(N, 60, u, rho, T);
        for (int level = 0; level < 2; level++) {
            ms_run r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_DIRECTIONAL, u[0], u[1], u[2], 60, 0.999, 0.85, level, 12);
            const double h = 2.0 / N;
            double s = 0;
            long m = 0;
            for (int k = 0; k < N; k++)
                for (int j = 0; j < N; j++)
                    for (int i = 0; i < N; i++) {
                        const double x = (i + 0.5) * h - 1, y = (j + 0.5) * h - 1, z = (k + 0.5) * h - 1;
                        if (fabs(x) < 0.25 && fabs(y) < 0.25 && fabs(z) < 0.25) { s += r.out[C * ((size_t)i + N * (j + (size_t)N * k))]; m++; }
                    }
            (level ? mean1 : mean)[q] = s / m;
            free(r.out);
        }
        free(rho); free(T);
    }
    const double d1 = fabs(mean[1] - mean[0]), d2 = fabs(mean[2] - mean[1]);
    printf("refinement (cube, oblique sun, inner mean M0): %.5f %.5f %.5f (changes %.2e, %.2e); level 1: %.5f %.5f %.5f\n",
           mean[0], mean[1], mean[2], d1, d2, mean1[0], mean1[1], mean1[2]);
    CHECK(d2 < 0.5 * d1, "refinement: the change shrinks (%.2e -> %.2e)", d1, d2);
    CHECK(fabs(mean1[2] - mean[2]) < 0.03 * mean[2], "level 1 vs level 0 at 64^3: %.5f vs %.5f", mean1[2], mean[2]);
}

/* ---- extremes ------------------------------------------------------------------------------- */
static int all_finite(const float *o, size_t n) {
    for (size_t q = 0; q < n; q++) {
        for (int c = 0; c < C; c++) if (!isfinite(o[C * q + c])) return 0;
        if (o[C * q] < 0) return 0;
    }
    return 1;
}

static void test_extremes(void) {
    const int N = 12;
    const size_t n = (size_t)N * N * N;
    float *rho = malloc(n * 4), *T = malloc(n * 4);
    /* empty grid */
    for (size_t q = 0; q < n; q++) { rho[q] = 0; T[q] = 1; }
    ms_run r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_DIRECTIONAL, 1, 2, 3, 30, 0.9, 0.6, 0, 4);
    int zero = r.err == CV_OK;
    for (size_t q = 0; q < C * n; q++) zero &= r.out[q] == 0.0f;
    CHECK(zero, "empty grid: all zero");
    free(r.out);
    /* opaque, sigma 1e6, T = 0 inside */
    for (size_t q = 0; q < n; q++) { rho[q] = 1; T[q] = q >= n - (size_t)N * N ? 1e-3f : 0; }
    const double sigmas[] = {0, 1e-6, 1, 30, 1e6};
    const double albs[] = {0, 0.5, 1};
    const double gs[] = {-0.9, 0, 0.85, 0.999};
    int ok = 1;
    for (int a = 0; a < 5; a++)
        for (int b = 0; b < 3; b++)
            for (int c = 0; c < 4; c++)
                for (int level = 0; level <= 2; level++) {
                    r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, sigmas[a], albs[b], gs[c], level, 3);
                    if (r.err != CV_OK || !all_finite(r.out, n)) { ok = 0; printf("  opaque sigma %g albedo %g g %g level %d\n", sigmas[a], albs[b], gs[c], level); }
                    free(r.out);
                }
    CHECK(ok, "opaque grid: finite for sigma 0..1e6, albedo 0..1, g -0.9..0.999, levels 0..2");
    /* NaN and infinities in density and T */
    for (size_t q = 0; q < n; q++) {
        rho[q] = q % 7 == 0 ? NAN : q % 11 == 0 ? INFINITY : q % 13 == 0 ? -INFINITY : (float)(q % 5) / 4;
        T[q] = q % 3 == 0 ? NAN : q % 17 == 0 ? INFINITY : (float)(q % 9) / 8;
    }
    r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_POINT, 0.1, 0.05, -0.02, 300, 0.99999, 0.85, 1, 4);
    CHECK(r.err == CV_OK && all_finite(r.out, n), "NaN / Inf inputs, point light inside: finite");
    free(r.out);
    /* a point light exactly at a voxel centre, inside the cloud */
    for (size_t q = 0; q < n; q++) { rho[q] = 1; T[q] = 0.5f; }
    const double h = 2.0 / N;
    r = run_ms(rho, T, N, N, N, NULL, CV_LIGHT_POINT, 0.5 * h, 0.5 * h, 0.5 * h, 30, 0.9, 0.6, 0, 4);
    CHECK(r.err == CV_OK && all_finite(r.out, n), "point light at a voxel centre: finite");
    free(r.out);
    /* 1x1x1, and thin grids */
    const int dims[][3] = {{1, 1, 1}, {1, 1, 2}, {3, 1, 1}, {1, 7, 1}, {5, 3, 2}, {130, 1, 3}};
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        const size_t m = (size_t)dims[d][0] * dims[d][1] * dims[d][2];
        for (int level = 0; level <= 2; level++) {
            r = run_ms(rho, T, dims[d][0], dims[d][1], dims[d][2], NULL, CV_LIGHT_DIRECTIONAL, 0.3, 0.2, 1, 50, 0.99, 0.85, level, 2);
            CHECK(r.err == CV_OK && all_finite(r.out, m) && r.out[0] > 0, "%dx%dx%d level %d: finite, lit", dims[d][0], dims[d][1], dims[d][2], level);
            free(r.out);
        }
    }
    /* errors */
    const size_t wb = cv_multiscatter_work_bytes(N, N, N, 0);
    void *w = malloc(wb);
    float *out = malloc(n * C * sizeof(float));
    CHECK(cv_multiscatter_work_bytes(0, 1, 1, 0) == 0 && cv_multiscatter_work_bytes(1, 1, 1, 3) == 0 &&
          cv_multiscatter_work_bytes(1, 1, 1, -1) == 0, "work bytes: 0 for bad dims or level");
    CHECK(cv_shade_multiscatter(NULL, N, N, N, NULL, 1, 0, 0, 1, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb) == CV_ERR_NULL, "NULL density");
    CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 1, 0, 0, 1, 30, 0.9, 0.6, NULL, 0, 4, out, NULL, w, wb) == CV_ERR_NULL, "NULL T");
    CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 1, 0, 0, 1, 30, 0.9, 0.6, T, 0, 4, NULL, NULL, w, wb) == CV_ERR_NULL, "NULL out");
    CHECK(cv_shade_multiscatter(rho, 0, N, N, NULL, 1, 0, 0, 1, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb) == CV_ERR_DIMS, "dims");
    CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 2, 0, 0, 1, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb) == CV_ERR_KIND, "kind");
    CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 1, 0, 0, 0, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb) == CV_ERR_LIGHT, "zero sun");
    CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 0, NAN, 0, 0, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb) == CV_ERR_LIGHT, "NaN light");
    const double badp[][5] = {{-1, 0.9, 0.6, 0, 4}, {2e6, 0.9, 0.6, 0, 4}, {NAN, 0.9, 0.6, 0, 4}, {30, 1.1, 0.6, 0, 4},
                              {30, 0.9, 1, 0, 4}, {30, 0.9, -1, 0, 4}, {30, 0.9, 0.6, 3, 4}, {30, 0.9, 0.6, -1, 4},
                              {30, 0.9, 0.6, 0, 0}, {30, 0.9, 0.6, 0, 33}, {30, NAN, 0.6, 0, 4}};
    for (size_t q = 0; q < sizeof badp / sizeof badp[0]; q++)
        CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 1, 0, 0, 1, badp[q][0], badp[q][1], badp[q][2], T, (int)badp[q][3],
                                    (int)badp[q][4], out, NULL, w, wb) == CV_ERR_PARAM, "bad parameter %zu", q);
    CHECK(cv_shade_multiscatter(rho, N, N, N, NULL, 1, 0, 0, 1, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb - 1) == CV_ERR_WORK, "small work");
    const double bad_sp[3] = {1, 0, 1};
    CHECK(cv_shade_multiscatter(rho, N, N, N, bad_sp, 1, 0, 0, 1, 30, 0.9, 0.6, T, 0, 4, out, NULL, w, wb) == CV_ERR_SPACING, "spacing");
    free(w); free(out);
    free(rho); free(T);
}

/* ---- the renderer with ms = 2 ------------------------------------------------------------ */
static void view_at(double *v, double ex, double ey, double ez) {
    const double d[CV_VIEW_DOUBLES] = {ex, ey, ez, 0, 0, 0, 0, 0, 1, 40, 80, 0.5, 1, 1, 1, 1, 0, 0, 0};
    memcpy(v, d, sizeof d);
    if (ex == 0 && ey == 0) { v[6] = 0; v[7] = 1; v[8] = 0; }
}

static void test_render_ms(void) {
    const int N = 10, W = 12, H = 10;
    const size_t n = (size_t)N * N * N;
    float *rho = malloc(n * 4), *T = malloc(n * 4), *M = malloc(n * C * sizeof(float));
    float *a = malloc(W * H * 12), *b = malloc(W * H * 12);
    for (size_t q = 0; q < n; q++) { rho[q] = (float)((q * 7) % 10) / 10; T[q] = (float)((q * 3) % 8) / 8; for (int c = 0; c < C; c++) M[C * q + c] = 0; }
    /* g < 0: no forward beam (f = max(g, 0) = 0) */
    double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES] = {1, 0.3, 0.2, 1, 20, 0.9, -0.3, 3, 0, 4, 0.5, 0.5, 0.5, 0.15, 0.5};
    view_at(view, 2.5, -2, 1.5);
    /* M = 0, g < 0: exactly single scattering (ms = 0) */
    CHECK(cv_render_physical(rho, T, NULL, N, N, N, NULL, view, m, W, H, a) == CV_OK, "ms 0");
    m[8] = 2;
    CHECK(cv_render_physical(rho, T, M, N, N, N, NULL, view, m, W, H, b) == CV_OK, "ms 2");
    CHECK(memcmp(a, b, W * H * 12) == 0, "ms 2 with M = 0 and g < 0 is ms 0 bit for bit");
    /* g > 0: the forward beam (T^(1 - albedo g) - T) HG(0.65 g) adds light, more toward the sun */
    {
        double mb[CV_MEDIUM_DOUBLES];
        memcpy(mb, m, sizeof mb);
        mb[6] = 0.85; mb[8] = 0;
        float *c0 = malloc(W * H * 12), *c2 = malloc(W * H * 12);
        cv_render_physical(rho, T, NULL, N, N, N, NULL, view, mb, W, H, c0);
        mb[8] = 2;
        cv_render_physical(rho, T, M, N, N, N, NULL, view, mb, W, H, c2);
        double s0 = 0, s2 = 0;
        int ge = 1;
        for (int q = 0; q < W * H * 3; q++) { s0 += c0[q]; s2 += c2[q]; ge &= c2[q] >= c0[q]; }
        CHECK(ge && s2 > 1.05 * s0, "forward beam: ms 2 (M = 0) >= ms 0 everywhere, brighter in all (%.4g vs %.4g)", s2, s0);
        free(c0); free(c2);
    }
    CHECK(cv_render_physical(rho, T, NULL, N, N, N, NULL, view, m, W, H, b) == CV_ERR_NULL, "ms 2 needs the volume");
    m[8] = 3;
    CHECK(cv_render_physical(rho, T, M, N, N, N, NULL, view, m, W, H, b) == CV_ERR_MEDIUM, "ms 3");
    /* M0 = c, M1 = 0, T = 0, A = 0 equals the ambient term A = power c with q = 0 (ms 0) */
    const double c = 0.0625, power = 3;
    for (size_t q = 0; q < n; q++) { T[q] = 0; M[C * q] = (float)c; }
    m[7] = power; m[8] = 2; m[13] = 0;
    CHECK(cv_render_physical(rho, T, M, N, N, N, NULL, view, m, W, H, a) == CV_OK, "ms 2 constant");
    m[8] = 0; m[13] = power * c; m[14] = 0;
    CHECK(cv_render_physical(rho, T, NULL, N, N, N, NULL, view, m, W, H, b) == CV_OK, "ms 0 ambient");
    double dmax = 0, vmax = 0;
    for (int q = 0; q < W * H * 3; q++) { dmax = fmax(dmax, fabs(a[q] - b[q])); vmax = fmax(vmax, a[q]); }
    CHECK(dmax <= 1e-6 * vmax && vmax > 0, "ms 2 constant M0 = ambient: %.2e of %.3g", dmax, vmax);
    /* M1 = (0, 0, -0.05), along the light's travel (toward the light is +z, travel -z): a
     * camera below (w = -z) sees M0 + 0.05, a camera above (w = +z) M0 - 0.05 */
    for (size_t q = 0; q < n; q++) { rho[q] = 0.5f; M[C * q] = 0.1f; M[C * q + 1] = 0; M[C * q + 2] = 0; M[C * q + 3] = -0.05f; }
    double m2[CV_MEDIUM_DOUBLES] = {1, 0, 0, 1, 20, 1, 0.6, 1, 2, 4, 0.5, 0.5, 0.5, 0, 0.5};
    view_at(view, 0, 0, -3);
    cv_render_physical(rho, T, M, N, N, N, NULL, view, m2, W, H, a);
    view_at(view, 0, 0, 3);
    cv_render_physical(rho, T, M, N, N, N, NULL, view, m2, W, H, b);
    const int centre = 3 * ((H / 2) * W + W / 2);
    printf("render ms 2: below (forward) %.4f, above (backward) %.4f\n", a[centre], b[centre]);
    CHECK(fabs(a[centre] / b[centre] - 3.0) < 0.02, "M1: forward / backward = (0.1 + 0.05) / (0.1 - 0.05), got %.4f", a[centre] / b[centre]);
    free(rho); free(T); free(M); free(a); free(b);
}


/* ---- against the path tracer (wasm/pathtrace.c, an unbiased estimate of the same medium) ---- */
static void test_pathtrace(void) {
    /* fluxes of a thick slab: diffuse reflectance and transmittance (cv_pathtrace_slab) */
    const double taus[2] = {20, 80}, g = 0.85, alb = 0.99999;
    for (int q = 0; q < 2; q++) {
        const int N = 128;
        const double sp[3] = {1e4, 1e4, 1}, hz = 2.0 / 1e4, Z = N * hz, sig = taus[q] / Z;
        float *rho = malloc(N * 4), *T = malloc(N * 4);
        for (int k = 0; k < N; k++) { rho[k] = 1; T[k] = (float)exp(-sig * (Z - (k + 0.5) * hz)); }
        ms_run r = run_ms(rho, T, 1, 1, N, sp, CV_LIGHT_DIRECTIONAL, 0, 0, 1, sig, alb, g, 0, 32);
        const double D = 1 / (3 * sig * (1 - alb * g));
        const double Rd = 4 * PI * r.out[C * (N - 1)] / (hz / (2 * D) + 2), Td = 4 * PI * r.out[0] / (hz / (2 * D) + 2);
        double pt[16];
        cv_pathtrace_slab(taus[q], alb, g, 1.0, 40000, 3, 0, pt);
        printf("slab tau %g vs path tracer: R %.4f vs %.4f +- %.4f, T_diffuse %.4f vs %.4f\n", taus[q], Rd, pt[0], pt[3], Td, pt[1]);
        CHECK(fabs(Rd - pt[0]) < 0.03 && fabs(Td - pt[1]) < 0.06, "slab tau %g: diffusion fluxes vs path tracer", taus[q]);
        free(rho); free(T); free(r.out);
    }
    /* radiance of a wide slab (tau 20) seen along the sun from above and below: ms 2 vs the
     * path tracer, pixel for pixel over the same camera */
    const int nx = 64, ny = 64, nz = 8;
    const size_t n = (size_t)nx * ny * nz;
    const double h = 2.0 / 64, sig = 20 / (nz * h);
    float *rho = malloc(n * 4), *T = malloc(n * 4);
    for (size_t c = 0; c < n; c++) rho[c] = 1;
    const size_t pw = cv_physical_work_bytes(nx, ny, nz);
    void *w = malloc(pw + 16);
    cv_shade_physical(rho, nx, ny, nz, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, sig, T, w, pw);
    free(w);
    ms_run r = run_ms(rho, T, nx, ny, nz, NULL, CV_LIGHT_DIRECTIONAL, 0, 0, 1, sig, alb, g, 0, 8);
    for (int v = 0; v < 2; v++) {
        double view[CV_VIEW_DOUBLES] = {0.001, 0.0013, v ? -1.2 : 1.2, 0, 0, 0, 0, 1, 0, 10, 400, 0.5, 1, 1, 1, 1, 0, 0, 0};
        double med[CV_MEDIUM_DOUBLES] = {1, 0, 0, 1, sig, alb, g, 1, 2, 4, 0.5, 0.5, 0.5, 0, 0.5};
        float rgb[48], acc[48] = {0};
        double pst[64] = {0};
        cv_render_physical(rho, T, r.out, nx, ny, nz, NULL, view, med, 4, 4, rgb);
        med[8] = 1; /* the path tracer scatters for real; ms is not its */
        cv_render_pathtrace(rho, nx, ny, nz, NULL, NULL, view, med, 4, 4, 0, 0, 4, 4, 7, 0, 1000, 0, acc, NULL, pst);
        double a = 0, b = 0;
        for (int q = 0; q < 16; q++) { a += rgb[3 * q]; b += acc[3 * q] / 1000.0; }
        printf("slab tau 20 radiance, %s: ms volume %.4f, path tracer %.4f (ratio %.3f)\n", v ? "below" : "above", a / 16, b / 16, a / b);
        CHECK(a / b > 0.8 && a / b < 1.3, "slab radiance %s: ratio %.3f", v ? "below" : "above", a / b);
    }
    free(r.out); free(rho); free(T);
}

int main(void) {
    test_slab();
    test_multigrid_and_balance();
    test_symmetry();
    test_refinement();
    test_extremes();
    test_render_ms();
    test_pathtrace();
    printf("multiscatter: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
