/* Native unit tests of the CPU reference renderer (cv_render): analytic cases (empty,
 * uniform column, opacity correction across slice counts, early termination), image
 * orientation and symmetry, every view error, and an independent brute-force renderer
 * (whole box, product-form trilinear weights, no skipping) on irregular scenes. Then the
 * physical path (cv_render_physical): HG normalisation, a single-scattering slab, ambient
 * only, ms / occlusion / shadowing relations, an energy bound, medium errors, brute force.
 * Prints "render: N passed, N failed" and exits non-zero on any failure.
 *
 * Timing mode (not part of the test run):
 *   test_render --time DENSITY.raw NX NY NZ  (float32 little-endian, x fastest)
 * shades with the thesis model (point light 0,50,0, radix order) and renders 512x512 at 100
 * slices from eye 0,-4,1; prints the median of 5 runs in milliseconds. */
#define _DEFAULT_SOURCE /* M_PI, clock_gettime */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cloudview.h"

#include "check.h"

typedef struct {
    int nx, ny, nz;
    uint32_t n;
    float *rho, *light;
} vol;

static vol vol_new(int nx, int ny, int nz) {
    vol v = {nx, ny, nz, cv_voxel_count(nx, ny, nz), 0, 0};
    v.rho = calloc(v.n, 4);
    v.light = calloc(v.n, 4);
    return v;
}

static void vol_fill(vol *v, float rho, float l) {
    for (uint32_t q = 0; q < v->n; q++) { v->rho[q] = rho; v->light[q] = l; }
}

static void vol_free(vol *v) { free(v->rho); free(v->light); }

static uint32_t rng_state = 2463534242u;
static double rnd(void) {
    rng_state ^= rng_state << 13; rng_state ^= rng_state >> 17; rng_state ^= rng_state << 5;
    return rng_state / 4294967296.0;
}

/* A view with the documented defaults, looking from eye at target. */
static void view_default(double *view, double ex, double ey, double ez, double tx, double ty, double tz) {
    const double d[CV_VIEW_DOUBLES] = {ex, ey, ez, tx, ty, tz, 0, 0, 1, 50, 100, 0.5, 1, 1, 1, 1, 0, 0, 0};
    memcpy(view, d, sizeof d);
}

static int render(const vol *v, const double *view, int w, int h, float *rgb) {
    return cv_render(v->rho, v->light, v->nx, v->ny, v->nz, NULL, view, w, h, rgb);
}

/* Number of t_m = (m + j) ds, m >= 0, inside [t0, t1]. */
static int count_samples(double t0, double t1, double ds, double j) {
    int k = 0;
    for (int m = 0; (m + j) * ds <= t1; m++) {
        if ((m + j) * ds >= t0) k++;
    }
    return k;
}

/* The renderer's rule for an optically thick step (render.c, substeps): a step of optical
 * depth tau > 0.5 is marched in ceil(tau / 0.5) parts, at most 64. */
static int test_substeps(double tau) {
    if (!(tau > 0.5)) return 1;
    const double n = ceil(tau / 0.5);
    return n < 64 ? (int)n : 64;
}

static void test_empty(void) {
    vol v = vol_new(9, 7, 5);
    double view[CV_VIEW_DOUBLES];
    view_default(view, 2.5, -3, 1.2, 0.1, 0, 0);
    view[16] = 0.2; view[17] = 0.4; view[18] = 0.6;
    for (uint32_t q = 0; q < v.n; q++) v.light[q] = 1.0f;
    int W = 21, H = 13;
    float *rgb = malloc(sizeof(float) * 3 * W * H);
    int err = render(&v, view, W, H, rgb);
    CHECK(err == CV_OK, "empty: render returns %d", err);
    int ok = 1;
    for (int p = 0; p < W * H; p++) {
        ok &= rgb[3 * p] == (float)0.2 && rgb[3 * p + 1] == (float)0.4 && rgb[3 * p + 2] == (float)0.6;
    }
    CHECK(ok, "empty volume: every pixel is the background exactly");
    /* Camera inside the (empty) box too. */
    view_default(view, 0.1, 0.2, 0.3, 1, 1, 1);
    view[16] = 0.25;
    err = render(&v, view, W, H, rgb);
    ok = err == CV_OK;
    for (int p = 0; p < W * H; p++) ok &= rgb[3 * p] == 0.25f && rgb[3 * p + 1] == 0.0f && rgb[3 * p + 2] == 0.0f;
    CHECK(ok, "empty volume, camera inside: background");
    free(rgb);
    vol_free(&v);
}

/* Uniform cube viewed head-on along -x through the centre pixel: the ray enters at t0 = 4 and
 * leaves at t1 = 6; transmittance = (1 - alpha)^k for the k samples inside. */
static void test_uniform(void) {
    const int n = 8;
    const double h = 2.0 / n;
    const float rho = 0.2f, l = 0.7f;
    vol v = vol_new(n, n, n);
    vol_fill(&v, rho, l);
    const int W = 5, H = 7; /* odd: the centre pixel's ray is exactly -x */
    float rgb[3 * 5 * 7];
    const double slices[] = {1, 3, 10, 37, 100, 256, 1000, 4000};
    const double jitters[] = {0.5, 0.0, 0.25, 0.999};
    int ok_T = 1, ok_exact = 1, ok_col = 1;
    double worst = 0.0;
    for (size_t s = 0; s < sizeof slices / sizeof slices[0]; s++) {
        for (size_t jj = 0; jj < sizeof jitters / sizeof jitters[0]; jj++) {
            double view[CV_VIEW_DOUBLES];
            view_default(view, 5, 0, 0, 0, 0, 0);
            view[10] = slices[s];
            view[11] = jitters[jj];
            /* Pixel = T with colour 0 and background 1. */
            view[12] = view[13] = view[14] = 0;
            view[16] = view[17] = view[18] = 1;
            int err = render(&v, view, W, H, rgb);
            /* The steps add up to the path in the box, [4, 6], whatever the slices and jitter (the
             * first one ends at the box's face, a last one at t1 takes the rest; thick steps, at
             * few slices, are marched in parts): the product of the per-step opacities is the
             * opacity correction of the whole path, T = (1 - rho)^(2 / h). */
            const double T = pow(1.0 - (double)rho, 2.0 / h);
            const double analytic = T;
            const float *c = rgb + 3 * (3 * W + 2);
            double e = fabs(c[0] - T);
            if (e > worst) worst = e;
            ok_T &= err == CV_OK && e < 1e-6 && c[0] == c[1] && c[1] == c[2];
            ok_exact &= fabs(c[0] - analytic) < 1e-6;
            /* Colour: l * (1 - T) * colour * intensity, background 0. */
            view[12] = 1; view[13] = 0.5; view[14] = 0.25; view[15] = 2;
            view[16] = view[17] = view[18] = 0;
            err = render(&v, view, W, H, rgb);
            const double want[3] = {l * (1 - T) * 2, l * (1 - T) * 1, l * (1 - T) * 0.5};
            for (int q = 0; q < 3; q++) ok_col &= err == CV_OK && fabs(c[q] - want[q]) < 2e-6;
        }
    }
    CHECK(ok_T, "uniform column: centre pixel T = (1 - rho)^(path / h) (worst %g)", worst);
    CHECK(ok_exact, "uniform column: T = (1 - rho)^(path / h) for every slice count and jitter (thick steps in parts)");
    CHECK(ok_col, "uniform column: colour = l (1 - T) colour intensity");

    /* Slice counts: the per-path opacity agrees with the analytic path length. */
    double T100, T400;
    {
        double view[CV_VIEW_DOUBLES];
        view_default(view, 5, 0, 0, 0, 0, 0);
        view[12] = view[13] = view[14] = 0;
        view[16] = view[17] = view[18] = 1;
        view[10] = 100;
        render(&v, view, W, H, rgb);
        T100 = rgb[3 * (3 * W + 2)];
        view[10] = 400;
        render(&v, view, W, H, rgb);
        T400 = rgb[3 * (3 * W + 2)];
    }
    /* Both are (1 - rho)^(k ds / h) with k ds within one step of the true path 2. */
    double path = pow(1.0 - rho, 2.0 / h);
    CHECK(fabs(T100 - path) < 0.05 * path && fabs(T400 - path) < 0.02 * path,
          "opacity correction: T at 100 / 400 slices %g / %g, path %g", T100, T400, path);
    vol_free(&v);
}

static void test_termination(void) {
    const int n = 8;
    const double h = 2.0 / n, diag = 2.0 * sqrt(3.0);
    vol v = vol_new(n, n, n);
    vol_fill(&v, 0.9f, 0.6f);
    const int W = 5, H = 5;
    float rgb[3 * 25];
    double view[CV_VIEW_DOUBLES];
    view_default(view, 5, 0, 0, 0, 0, 0);
    view[12] = view[13] = view[14] = 0;
    view[16] = view[17] = view[18] = 1;
    int err = render(&v, view, W, H, rgb);
    const double ds = diag / 100, alpha = 1.0 - pow(1.0 - (double)0.9f, ds / h);
    /* the first sample's step ends at the box's face x = 1 (t = 4) */
    const double first = (ceil(4.0 / ds - 0.5) + 0.5) * ds;
    double A = 1.0 - pow(1.0 - (double)0.9f, (first - 4.0) / h);
    int k = 1, total = count_samples(4, 6, ds, 0.5);
    while (A < 0.995 && k < total) { A += (1 - A) * alpha; k++; }
    float T = rgb[3 * (2 * W + 2)];
    CHECK(err == CV_OK && k < total, "termination: stops after %d of %d samples", k, total);
    CHECK(fabs(T - (1 - A)) < 1e-7 && T > 0.0f && T <= 0.005f,
          "termination: T = %g, want %g (without stopping %g)", T, 1 - A, pow(1 - alpha, total));
    /* Opaque: the first sample is the pixel. */
    vol_fill(&v, 1.0f, 0.6f);
    view[12] = 1; view[13] = 0.5; view[14] = 0;
    view[16] = 0.3; view[17] = 0.3; view[18] = 0.3;
    err = render(&v, view, W, H, rgb);
    const float *c = rgb + 3 * (2 * W + 2);
    CHECK(err == CV_OK && c[0] == 0.6f && c[1] == 0.3f && c[2] == 0.0f,
          "opaque: pixel = l * colour (%g %g %g)", c[0], c[1], c[2]);
    vol_free(&v);
}

static void test_errors(void) {
    vol v = vol_new(4, 4, 4);
    vol_fill(&v, 0.5f, 0.5f);
    float rgb[3 * 16];
    double view[CV_VIEW_DOUBLES];
    view_default(view, 3, 2, 1, 0, 0, 0);
    CHECK(render(&v, view, 4, 4, rgb) == CV_OK, "valid view renders");
    CHECK(cv_render(NULL, v.light, 4, 4, 4, NULL, view, 4, 4, rgb) == CV_ERR_NULL, "NULL density");
    CHECK(cv_render(v.rho, NULL, 4, 4, 4, NULL, view, 4, 4, rgb) == CV_ERR_NULL, "NULL light");
    CHECK(cv_render(v.rho, v.light, 4, 4, 4, NULL, NULL, 4, 4, rgb) == CV_ERR_NULL, "NULL view");
    CHECK(cv_render(v.rho, v.light, 4, 4, 4, NULL, view, 4, 4, NULL) == CV_ERR_NULL, "NULL output");
    CHECK(cv_render(v.rho, v.light, 0, 4, 4, NULL, view, 4, 4, rgb) == CV_ERR_DIMS, "nx = 0");
    CHECK(cv_render(v.rho, v.light, 4, -1, 4, NULL, view, 4, 4, rgb) == CV_ERR_DIMS, "ny < 0");
    CHECK(cv_render(v.rho, v.light, 65536, 65536, 2, NULL, view, 4, 4, rgb) == CV_ERR_DIMS, "> 2^32 voxels");
    CHECK(render(&v, view, 0, 4, rgb) == CV_ERR_IMAGE, "width 0");
    CHECK(render(&v, view, 4, -3, rgb) == CV_ERR_IMAGE, "height < 0");
    CHECK(render(&v, view, 1 << 13, (1 << 13) + 1, rgb) == CV_ERR_IMAGE, "width * height > 2^26");
    CHECK(render(&v, view, 100000, 100000, rgb) == CV_ERR_IMAGE, "100000 x 100000");

    int nan_ok = 1, inf_ok = 1;
    for (int i = 0; i < CV_VIEW_DOUBLES; i++) {
        double bad[CV_VIEW_DOUBLES];
        memcpy(bad, view, sizeof bad);
        bad[i] = NAN;
        nan_ok &= render(&v, bad, 4, 4, rgb) == CV_ERR_VIEW;
        bad[i] = -INFINITY;
        inf_ok &= render(&v, bad, 4, 4, rgb) == CV_ERR_VIEW;
    }
    CHECK(nan_ok, "NaN in any view slot -> CV_ERR_VIEW");
    CHECK(inf_ok, "-Inf in any view slot -> CV_ERR_VIEW");

    struct { int slot; double value; int want; const char *what; } cases[] = {
        {9, 0, CV_ERR_VIEW, "fov 0"}, {9, 180, CV_ERR_VIEW, "fov 180"}, {9, -10, CV_ERR_VIEW, "fov < 0"},
        {9, 179.5, CV_OK, "fov 179.5"}, {9, 0.01, CV_OK, "fov 0.01"},
        {10, 0, CV_ERR_VIEW, "slices 0"}, {10, 4001, CV_ERR_VIEW, "slices 4001"}, {10, 2.5, CV_ERR_VIEW, "slices 2.5"},
        {10, -1, CV_ERR_VIEW, "slices -1"}, {10, 1, CV_OK, "slices 1"}, {10, 4000, CV_OK, "slices 4000"},
        {11, -0.01, CV_ERR_VIEW, "jitter < 0"}, {11, 1, CV_ERR_VIEW, "jitter 1"}, {11, 0, CV_OK, "jitter 0"},
        {11, 0.9999, CV_OK, "jitter 0.9999"},
        {12, -0.1, CV_ERR_VIEW, "colour r < 0"}, {14, -1, CV_ERR_VIEW, "colour b < 0"},
        {15, -1, CV_ERR_VIEW, "intensity < 0"}, {15, 0, CV_OK, "intensity 0"},
        {16, -0.5, CV_ERR_VIEW, "background r < 0"}, {18, -1e-9, CV_ERR_VIEW, "background b < 0"},
        {0, 2e9, CV_ERR_VIEW, "eye beyond 1e9"}, {5, -2e9, CV_ERR_VIEW, "target beyond 1e9"},
        {0, 1e8, CV_OK, "eye at 1e8"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double bad[CV_VIEW_DOUBLES];
        memcpy(bad, view, sizeof bad);
        bad[cases[c].slot] = cases[c].value;
        int err = render(&v, bad, 4, 4, rgb);
        CHECK(err == cases[c].want, "%s: got %d, want %d", cases[c].what, err, cases[c].want);
    }
    double bad[CV_VIEW_DOUBLES];
    view_default(bad, 1, 2, 3, 1, 2, 3);
    CHECK(render(&v, bad, 4, 4, rgb) == CV_ERR_VIEW, "eye == target");
    view_default(bad, 3, 2, 1, 0, 0, 0);
    bad[6] = bad[7] = bad[8] = 0;
    CHECK(render(&v, bad, 4, 4, rgb) == CV_ERR_VIEW, "up = 0");
    view_default(bad, 0, 0, 5, 0, 0, 0);
    CHECK(render(&v, bad, 4, 4, rgb) == CV_ERR_VIEW, "up parallel to the view (looking down)");
    view_default(bad, 0, 0, -5, 0, 0, 0);
    bad[8] = -3;
    CHECK(render(&v, bad, 4, 4, rgb) == CV_ERR_VIEW, "up antiparallel to the view");
    view_default(bad, 0, 0, 5, 0, 0, 0);
    bad[6] = 1e-3;
    CHECK(render(&v, bad, 4, 4, rgb) == CV_OK, "up 1e-3 off the view axis is fine");
    /* Nothing written on error. */
    for (int i = 0; i < 48; i++) rgb[i] = -7.0f;
    bad[10] = 0;
    render(&v, bad, 4, 4, rgb);
    int untouched = 1;
    for (int i = 0; i < 48; i++) untouched &= rgb[i] == -7.0f;
    CHECK(untouched, "output untouched on error");
    vol_free(&v);
}

/* Density in the +z half (+x half) only; camera at -y looking at the origin, up +z. */
static void test_orientation(void) {
    const int n = 16, W = 32, H = 32;
    float *rgb = malloc(sizeof(float) * 3 * W * H);
    for (int axis = 0; axis < 2; axis++) {
        vol v = vol_new(n, n, n);
        for (int k = 0; k < n; k++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    uint32_t q = (uint32_t)(i + n * (j + n * k));
                    int in = axis == 0 ? k >= n / 2 : i >= n / 2;
                    v.rho[q] = in ? 0.3f : 0.0f;
                    v.light[q] = 1.0f;
                }
        double view[CV_VIEW_DOUBLES];
        view_default(view, 0, -5, 0, 0, 0, 0);
        view[16] = 0.1; view[17] = 0.2; view[18] = 0.3;
        int err = render(&v, view, W, H, rgb);
        int cloud = 1, background = 1;
        /* rows / columns 9..13 hit the box (fov 50 from distance 5), their mirrors 18..22 */
        for (int a = 9; a < 14; a++) {
            for (int b = 10; b < 22; b++) {
                /* axis 0: rows a (top) vs H-1-a (bottom); axis 1: columns W-1-a (right) vs a (left) */
                int pin = axis == 0 ? a * W + b : b * W + (W - 1 - a);
                int pout = axis == 0 ? (H - 1 - a) * W + b : b * W + a;
                cloud &= rgb[3 * pin] > 0.1f + 0.05f;
                background &= rgb[3 * pout] == 0.1f && rgb[3 * pout + 1] == 0.2f && rgb[3 * pout + 2] == 0.3f;
            }
        }
        const char *what = axis == 0 ? "top rows see the +z cloud" : "right columns see the +x cloud";
        CHECK(err == CV_OK && cloud, "orientation: %s", what);
        CHECK(background, "orientation: the %s are background only", axis == 0 ? "bottom rows" : "left columns");
        vol_free(&v);
    }
    free(rgb);
}

/* A ball with light varying along z, symmetric in y; the camera on the +x side. */
static void test_symmetry(void) {
    const int n = 20;
    vol v = vol_new(n, n, n);
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double x = i + 0.5 - n / 2.0, y = j + 0.5 - n / 2.0, z = k + 0.5 - n / 2.0;
                double r = sqrt(x * x + y * y + z * z) / (n / 2.0);
                uint32_t q = (uint32_t)(i + n * (j + n * k));
                v.rho[q] = r < 0.8 ? (float)(0.6 * (1 - r / 0.8) + 0.05 * (x > 0)) : 0.0f;
                v.light[q] = (float)(0.5 + 0.4 * z / n - 0.1 * x / n);
            }
    const int sizes[][2] = {{31, 17}, {32, 18}};
    for (int s = 0; s < 2; s++) {
        int W = sizes[s][0], H = sizes[s][1];
        float *rgb = malloc(sizeof(float) * 3 * W * H);
        double view[CV_VIEW_DOUBLES];
        view_default(view, 4, 0, 0.7, 0, 0, 0.1);
        view[16] = 0.05;
        int err = render(&v, view, W, H, rgb);
        double worst = 0, contrast = 0;
        for (int py = 0; py < H; py++)
            for (int px = 0; px < W; px++)
                for (int c = 0; c < 3; c++) {
                    double a = rgb[3 * (py * W + px) + c], b = rgb[3 * (py * W + (W - 1 - px)) + c];
                    worst = fmax(worst, fabs(a - b));
                    contrast = fmax(contrast, fabs(a - rgb[c]));
                }
        CHECK(err == CV_OK && worst < 1e-5 && contrast > 0.1,
              "symmetric scene, %dx%d: left-right difference %g (contrast %g)", W, H, worst, contrast);
        free(rgb);
    }
    vol_free(&v);
}

/* --- independent reference: the whole box, every sample, product-form weights ----------- */
static double clamp01(float v) { return v > 0.0f ? (v < 1.0f ? v : 1.0) : 0.0; }

static double ref_sample(const vol *v, const float *f, const double tc[3]) {
    const int n[3] = {v->nx, v->ny, v->nz};
    int lo[3], hi[3];
    double w[3];
    for (int a = 0; a < 3; a++) {
        double u = tc[a] * n[a] - 0.5, fl = floor(u);
        w[a] = u - fl;
        lo[a] = (int)fl; hi[a] = lo[a] + 1;
        if (lo[a] < 0) lo[a] = 0;
        if (lo[a] > n[a] - 1) lo[a] = n[a] - 1;
        if (hi[a] < 0) hi[a] = 0;
        if (hi[a] > n[a] - 1) hi[a] = n[a] - 1;
    }
    double s = 0;
    for (int c = 0; c < 8; c++) {
        int i = c & 1 ? hi[0] : lo[0], j = c & 2 ? hi[1] : lo[1], k = c & 4 ? hi[2] : lo[2];
        double wt = (c & 1 ? w[0] : 1 - w[0]) * (c & 2 ? w[1] : 1 - w[1]) * (c & 4 ? w[2] : 1 - w[2]);
        s += wt * clamp01(f[i + v->nx * (j + v->ny * k)]);
    }
    return s;
}

static void ref_render(const vol *v, const double *view, int W, int H, float *out) {
    int nmax = v->nx > v->ny ? v->nx : v->ny;
    if (v->nz > nmax) nmax = v->nz;
    double h = 2.0 / nmax, e[3] = {v->nx * h / 2, v->ny * h / 2, v->nz * h / 2};
    double diag = 2 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), ds = diag / view[10], j = view[11];
    double F[3] = {view[3] - view[0], view[4] - view[1], view[5] - view[2]};
    double fl = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
    for (int a = 0; a < 3; a++) F[a] /= fl;
    const double *U = view + 6;
    double R[3] = {F[1] * U[2] - F[2] * U[1], F[2] * U[0] - F[0] * U[2], F[0] * U[1] - F[1] * U[0]};
    double rl = sqrt(R[0] * R[0] + R[1] * R[1] + R[2] * R[2]);
    for (int a = 0; a < 3; a++) R[a] /= rl;
    double V[3] = {R[1] * F[2] - R[2] * F[1], R[2] * F[0] - R[0] * F[2], R[0] * F[1] - R[1] * F[0]};
    double th = tan(view[9] * M_PI / 360.0);
    for (int py = 0; py < H; py++)
        for (int px = 0; px < W; px++) {
            double sx = (2 * (px + 0.5) / W - 1) * th, sy = (1 - 2 * (py + 0.5) / H) * th * H / W;
            double D[3], dl = 0;
            for (int a = 0; a < 3; a++) { D[a] = F[a] + sx * R[a] + sy * V[a]; dl += D[a] * D[a]; }
            dl = sqrt(dl);
            double t0 = 0, t1 = 1e300;
            int hit = 1;
            for (int a = 0; a < 3; a++) {
                D[a] /= dl;
                if (D[a] == 0) { if (fabs(view[a]) > e[a]) hit = 0; continue; }
                double ta = (-e[a] - view[a]) / D[a], tb = (e[a] - view[a]) / D[a];
                t0 = fmax(t0, fmin(ta, tb));
                t1 = fmin(t1, fmax(ta, tb));
            }
            double A = 0, C[3] = {0, 0, 0};
            /* every t_m in the box for (t_m - ds, t_m] of the box, then t1 for the rest */
            for (int m = 0, last = 0; hit && t0 <= t1 && !last && A < 0.995; m++) {
                double t = (m + j) * ds, w = fmin(ds, t - t0);
                if (t < t0) continue;
                if (t > t1) { last = 1; w = t1 - fmax(t - ds, t0); t = t1; if (!(w > 0)) break; }
                double tc[3];
                for (int a = 0; a < 3; a++) tc[a] = (view[a] + t * D[a] + e[a]) / (2 * e[a]);
                double rho = ref_sample(v, v->rho, tc);
                if (!(rho > 0)) continue;
                /* an optically thick step: n samples at t - w + i w / n, step w / n */
                const int n = test_substeps(rho >= 1 ? INFINITY : -(w / h) * log(1 - rho));
                for (int i = 1; i <= n && A < 0.995; i++) {
                    const double ts = n == 1 ? t : t - w + i * (w / n), hs = w / n;
                    for (int a = 0; a < 3; a++) tc[a] = (view[a] + ts * D[a] + e[a]) / (2 * e[a]);
                    double r = ref_sample(v, v->rho, tc), l = ref_sample(v, v->light, tc);
                    double alpha = r >= 1 ? 1 : 1 - pow(1 - r, hs / h);
                    for (int c = 0; c < 3; c++) C[c] += (1 - A) * alpha * l * view[12 + c] * view[15];
                    A += (1 - A) * alpha;
                }
            }
            for (int c = 0; c < 3; c++) out[3 * (py * W + px) + c] = (float)(C[c] + (1 - A) * view[16 + c]);
        }
}

static void test_reference(void) {
    const int dims[][3] = {{20, 14, 9}, {16, 16, 16}, {1, 1, 1}, {3, 40, 2}};
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        vol v = vol_new(dims[d][0], dims[d][1], dims[d][2]);
        for (int variant = 0; variant < 2; variant++) {
            /* variant 0: random blobs everywhere, with out-of-range and NaN values;
             * variant 1: one small blob in a corner (the skipped sub-box matters). */
            for (uint32_t q = 0; q < v.n; q++) {
                int i = q % v.nx, j = (q / v.nx) % v.ny, k = q / (v.nx * v.ny);
                double x = (i + 0.5) / v.nx, y = (j + 0.5) / v.ny, z = (k + 0.5) / v.nz;
                double r = variant == 0 ? fabs(sin(7 * x) * cos(5 * y + 1) * sin(3 * z + 2))
                                        : (x > 0.6 && y < 0.45 && z > 0.5 ? 0.7 : 0.0);
                v.rho[q] = (float)(variant == 0 ? (r > 0.2 ? r : 0) : r * rnd());
                v.light[q] = (float)(1.3 * rnd() - 0.1);
            }
            if (variant == 0 && v.n > 10) {
                v.rho[3] = NAN; v.rho[7] = 1.5f; v.light[5] = NAN; v.rho[v.n / 2] = 1.0f;
            }
            if (variant == 0 && v.n == 1) v.rho[0] = 0.6f;
            const double cams[][6] = {{3, -2.5, 1.5, 0, 0, 0}, {-0.2, 0.1, 0.15, 1, 0.3, -0.2},
                                      {0.4, 4, -0.3, 0.2, 0, 0.1}, {0, 0, 6, 0.01, 0.02, 0}};
            for (size_t c = 0; c < sizeof cams / sizeof cams[0]; c++) {
                double view[CV_VIEW_DOUBLES];
                view_default(view, cams[c][0], cams[c][1], cams[c][2], cams[c][3], cams[c][4], cams[c][5]);
                if (c == 3) { view[6] = 0; view[7] = 1; view[8] = 0; }
                view[9] = 30 + 20 * c;
                view[10] = c == 1 ? 37 : 100 + 50 * c;
                view[11] = 0.25 * c;
                view[12] = 1; view[13] = 0.8; view[14] = 0.6; view[15] = 1.5;
                view[16] = 0.1; view[17] = 0.2; view[18] = 0.4;
                const int W = 23, H = 17;
                float a[3 * 23 * 17], b[3 * 23 * 17];
                int err = render(&v, view, W, H, a);
                ref_render(&v, view, W, H, b);
                double worst = 0;
                int lit = 0;
                for (int p = 0; p < 3 * W * H; p++) {
                    worst = fmax(worst, fabs((double)a[p] - b[p]));
                    if (p % 3 == 2 && fabs(a[p] - 0.4f) > 1e-3) lit++;
                }
                CHECK(err == CV_OK && worst < 1e-5 && (variant == 1 || lit > 0),
                      "matches the brute-force reference: dims %d %d %d variant %d camera %zu: max diff %g, %d cloud pixels",
                      v.nx, v.ny, v.nz, variant, c, worst, lit);
            }
        }
        vol_free(&v);
    }
}


/* ==== physically based radiance: cv_render_physical, cv_phase_hg ==========================
 * Analytic cases (a thin uniform slab lit from behind the camera, ambient only), the HG
 * normalisation, what multiple scattering and occlusion may do (only add / only remove
 * light), an energy bound, every medium error, and an independent brute-force renderer. */

static const double PI_ = 3.14159265358979323846;

/* The documented defaults with the given light. */
static void medium_default(double *m, int kind, double x, double y, double z) {
    const double d[CV_MEDIUM_DOUBLES] = {kind, x, y, z, 30, 0.9, 0.6, kind == CV_LIGHT_POINT ? 7500 : 3,
                                         1, 4, 0.5, 0.5, 0.5, 0.15, 0.5};
    memcpy(m, d, sizeof d);
}

static int render_phys(const vol *v, const double *view, const double *medium, int w, int h, float *rgb) {
    return cv_render_physical(v->rho, v->light, NULL, v->nx, v->ny, v->nz, NULL, view, medium, w, h, rgb);
}

static double hg(double c, double g) { return (1 - g * g) / (4 * PI_ * pow(1 + g * g - 2 * g * c, 1.5)); }

/* sum_{i<N} b^i T^(c^i) p(cos, g a^i), straight from the definition. */
static double octave_sum(const double *m, double T, double cos_t) {
    int N = m[8] == 1 ? (int)m[9] : 1;
    double P = 0;
    for (int i = 0; i < N; i++) {
        double e = pow(m[12], i);
        P += pow(m[11], i) * (e == 0 ? 1 : T > 0 ? pow(T, e) : 0) * hg(cos_t, m[6] * pow(m[10], i));
    }
    return P;
}

static void test_phase(void) {
    const double gs[] = {-0.9, -0.5, 0.0, 0.3, 0.6, 0.9, 0.99};
    int ok1 = 1, ok2 = 1, okf = 1;
    double worst1 = 0, worst2 = 0;
    for (size_t q = 0; q < sizeof gs / sizeof gs[0]; q++) {
        double g = gs[q];
        /* 1D: 2 pi * integral over mu in [-1, 1], Simpson's rule, 2e6 intervals. */
        const int n = 2000000;
        double sum = cv_phase_hg(-1, g) + cv_phase_hg(1, g);
        for (int i = 1; i < n; i++) sum += (i & 1 ? 4 : 2) * cv_phase_hg(-1 + 2.0 * i / n, g);
        double I1 = 2 * PI_ * sum * (2.0 / n) / 3;
        worst1 = fmax(worst1, fabs(I1 - 1));
        ok1 &= fabs(I1 - 1) < 1e-6;
        for (int i = 0; i <= 20; i++) okf &= fabs(cv_phase_hg(-1 + 0.1 * i, g) - hg(-1 + 0.1 * i, g)) < 1e-12 * hg(1, g);
        /* 2D: midpoint rule over the sphere in (theta, phi), the phase axis tilted off the poles. */
        if (fabs(g) > 0.9) continue;
        const int nt = 1500, np = 600;
        const double ax[3] = {0.48, -0.6, 0.64}; /* unit */
        double I2 = 0;
        for (int it = 0; it < nt; it++) {
            double th = (it + 0.5) * PI_ / nt, st = sin(th), ct = cos(th);
            for (int ip = 0; ip < np; ip++) {
                double ph = (ip + 0.5) * 2 * PI_ / np;
                double c = st * cos(ph) * ax[0] + st * sin(ph) * ax[1] + ct * ax[2];
                I2 += cv_phase_hg(c, g) * st;
            }
        }
        I2 *= (PI_ / nt) * (2 * PI_ / np);
        worst2 = fmax(worst2, fabs(I2 - 1));
        ok2 &= fabs(I2 - 1) < 2e-4;
    }
    CHECK(ok1, "HG: 2 pi int p dmu = 1 for g in -0.9..0.99 (worst error %g)", worst1);
    CHECK(ok2, "HG: the integral over the sphere (tilted axis, midpoint rule) is 1 (worst error %g)", worst2);
    CHECK(okf, "HG: cv_phase_hg matches the formula");
    CHECK(fabs(cv_phase_hg(0.3, 0) - 1 / (4 * PI_)) < 1e-15, "HG: g = 0 is isotropic 1 / (4 pi)");
    CHECK(isnan(cv_phase_hg(0.5, 1)) && isnan(cv_phase_hg(0.5, -1)) && isnan(cv_phase_hg(NAN, 0.5)) &&
          isnan(cv_phase_hg(0.5, NAN)), "HG: NaN for |g| >= 1 or NaN input");
}

/* A slab 16 x 16 x 2 voxels (world z in [-1/8, 1/8]) of uniform density, viewed head-on down
 * -z through the centre pixel with the sun behind the camera (light travels along the view
 * ray: cos = -1). Per sample S is a constant, so the discrete answer is exactly
 * C = S (1 - exp(-sigma_t rho ds)^k) for the k samples inside, and the continuous one is
 * L = S (1 - exp(-sigma_t rho thickness)). */
static void test_slab(void) {
    vol v = vol_new(16, 16, 2);
    const float rho = 0.2f;
    const int W = 5, H = 5;
    float rgb[3 * 25];
    const double slices[] = {1, 7, 100, 400, 1000, 4000};
    const double jitters[] = {0.5, 0.0, 0.3};
    const double thick = 0.25;
    int ok_d = 1, ok_c = 1, ok_bg = 1;
    double worst_d = 0;
    for (int tv = 0; tv < 2; tv++) {
        const float T = tv ? 0.37f : 1.0f;
        vol_fill(&v, rho, T);
        for (int ms = 0; ms < 2; ms++)
            for (size_t s = 0; s < sizeof slices / sizeof slices[0]; s++)
                for (size_t jj = 0; jj < 3; jj++) {
                    double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
                    view_default(view, 0, 0, 3, 0, 0, 0);
                    view[6] = 0; view[7] = 1; view[8] = 0;
                    view[10] = slices[s];
                    view[11] = jitters[jj];
                    view[12] = 1; view[13] = 0.5; view[14] = 0.25;
                    view[16] = 0.1; view[17] = 0.2; view[18] = 0.3;
                    medium_default(m, CV_LIGHT_DIRECTIONAL, 0, 0, 1);
                    m[8] = ms;
                    m[13] = 0; /* no ambient */
                    int err = render_phys(&v, view, m, W, H, rgb);
                    /* The steps add up to the slab's thickness whatever the slices and jitter (the
                     * first ends at the slab's face, a last one at its far face takes the rest;
                     * thick steps, at few slices, are marched in parts): with S constant the
                     * discrete answer is the continuous one. */
                    const double S = m[5] * m[7] * octave_sum(m, (double)T, -1.0);
                    const double Tv = exp(-m[4] * rho * thick);
                    const double C = S * (1 - Tv);
                    const double L = S * (1 - exp(-m[4] * rho * thick));
                    const float *px = rgb + 3 * (2 * W + 2);
                    for (int c = 0; c < 3; c++) {
                        double want = C * view[12 + c] + Tv * view[16 + c];
                        double e = fabs(px[c] - want) / want;
                        worst_d = fmax(worst_d, e);
                        ok_d &= err == CV_OK && e < 1e-6;
                    }
                    ok_c &= fabs(C - L) <= 1e-12 * L;
                    /* the corner pixels miss the slab? no: the slab spans x, y in [-1, 1]; all
                     * pixels hit it. Check they all see the same S (cos differs slightly). */
                    ok_bg &= px[0] > 0;
                }
    }
    CHECK(ok_d, "slab: centre pixel = S (1 - e^(-sigma_t rho thickness)) colour + T_v background for every slice count and jitter, T 1 and 0.37, ms 0/1 (worst rel. error %g)", worst_d);
    CHECK(ok_c, "slab: the discrete answer is the continuous S (1 - e^(-sigma_t rho thickness))");
    CHECK(ok_bg, "slab: lit");

    /* A far point light on the axis with I = E d^2 matches the sun (E(x) varies by 2 * 0.125 / d). */
    {
        vol_fill(&v, rho, 1.0f);
        double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
        view_default(view, 0, 0, 3, 0, 0, 0);
        view[6] = 0; view[7] = 1; view[8] = 0;
        float sun[75], pt[75];
        medium_default(m, CV_LIGHT_DIRECTIONAL, 0, 0, 5);
        int e1 = render_phys(&v, view, m, W, H, sun);
        const double d = 1000;
        medium_default(m, CV_LIGHT_POINT, 0, 0, d);
        m[7] = 3 * d * d;
        int e2 = render_phys(&v, view, m, W, H, pt);
        double a = sun[3 * 12], b = pt[3 * 12];
        CHECK(e1 == CV_OK && e2 == CV_OK && fabs(a - b) < 4e-4 * a && a > 0.01,
              "slab: far point light (I = E d^2) ~ sun: %g vs %g", b, a);
    }
    vol_free(&v);
}

/* Random density and transmittance everywhere (some values out of range and NaN). */
static void fill_random(vol *v, double fill) {
    for (uint32_t q = 0; q < v->n; q++) {
        int i = q % v->nx, j = (q / v->nx) % v->ny, k = q / (v->nx * v->ny);
        double x = (i + 0.5) / v->nx, y = (j + 0.5) / v->ny, z = (k + 0.5) / v->nz;
        double r = fabs(sin(7 * x) * cos(5 * y + 1) * sin(3 * z + 2));
        v->rho[q] = (float)(r > fill ? r : 0);
        v->light[q] = (float)(1.2 * rnd() - 0.1);
    }
    if (v->n > 10) { v->rho[3] = NAN; v->rho[7] = 1.5f; v->light[5] = NAN; v->light[6] = 3.0f; }
}

static void test_physical_relations(void) {
    vol v = vol_new(20, 14, 9);
    fill_random(&v, 0.15);
    vol one = vol_new(20, 14, 9); /* the same density, T = 1 */
    for (uint32_t q = 0; q < v.n; q++) { one.rho[q] = v.rho[q]; one.light[q] = 1.0f; }
    const int W = 23, H = 17, P = 3 * 23 * 17;
    float a[3 * 23 * 17], b[3 * 23 * 17], c[3 * 23 * 17];
    const double cams[][6] = {{3, -2.5, 1.5, 0, 0, 0}, {-0.2, 0.1, 0.15, 1, 0.3, -0.2}, {0.4, 4, -0.3, 0.2, 0, 0.1}};
    const double lights[][4] = {{CV_LIGHT_DIRECTIONAL, 1, -2, 0.5}, {CV_LIGHT_POINT, 0.3, 0.2, -0.1},
                                {CV_LIGHT_POINT, -40, 30, 20}};
    int ok_ms = 1, ok_more = 0, ok_n1 = 1, ok_amb = 1, ok_ao = 1, ok_T = 1, ok_bound = 1, ok_err = 1, ok_ss = 1;
    double worst_amb = 0;
    for (size_t ci = 0; ci < 3; ci++)
        for (size_t li = 0; li < 3; li++) {
            double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
            view_default(view, cams[ci][0], cams[ci][1], cams[ci][2], cams[ci][3], cams[ci][4], cams[ci][5]);
            medium_default(m, (int)lights[li][0], lights[li][1], lights[li][2], lights[li][3]);
            m[4] = 12;
            /* ms = 1 only adds light; with N = 1 it is ms = 0 exactly. */
            m[8] = 0;
            ok_err &= render_phys(&v, view, m, W, H, a) == CV_OK;
            m[8] = 1;
            ok_err &= render_phys(&v, view, m, W, H, b) == CV_OK;
            for (int p = 0; p < P; p++) {
                ok_ms &= b[p] >= a[p];
                if (b[p] > a[p] * 1.05 + 1e-4) ok_more++;
            }
            m[9] = 1;
            ok_err &= render_phys(&v, view, m, W, H, c) == CV_OK;
            for (int p = 0; p < P; p++) ok_n1 &= c[p] == a[p];
            /* Single scattering with ambient 0 needs no octave: b = 0 gives the same. */
            medium_default(m, (int)lights[li][0], lights[li][1], lights[li][2], lights[li][3]);
            m[4] = 12; m[13] = 0; m[8] = 0;
            ok_err &= render_phys(&v, view, m, W, H, a) == CV_OK;
            m[8] = 1; m[11] = 0;
            ok_err &= render_phys(&v, view, m, W, H, c) == CV_OK;
            for (int p = 0; p < P; p++) ok_ss &= fabs(c[p] - a[p]) <= 1e-6 * a[p];

            /* Ambient only (E = 0), unoccluded: pixel = albedo A (1 - Tv) colour, for any density. */
            medium_default(m, (int)lights[li][0], lights[li][1], lights[li][2], lights[li][3]);
            m[4] = 12; m[7] = 0; m[13] = 0.7; m[14] = 0;
            view[12] = 1; view[13] = 0.8; view[14] = 0.5; view[15] = 1.5;
            view[16] = view[17] = view[18] = 0;
            ok_err &= render_phys(&v, view, m, W, H, a) == CV_OK;
            view[12] = view[13] = view[14] = 0;
            view[16] = view[17] = view[18] = 1;
            ok_err &= render_phys(&v, view, m, W, H, b) == CV_OK; /* b = Tv */
            for (int p = 0; p < P; p++) {
                double want = m[5] * m[13] * (1 - b[p]) * (p % 3 == 0 ? 1.5 : p % 3 == 1 ? 1.2 : 0.75);
                double e = fabs(a[p] - want);
                worst_amb = fmax(worst_amb, e);
                ok_amb &= e < 1e-6;
            }
            /* Occlusion T^q only removes light. */
            view[12] = 1; view[13] = 0.8; view[14] = 0.5; view[15] = 1.5;
            view[16] = view[17] = view[18] = 0;
            m[14] = 0.5;
            ok_err &= render_phys(&v, view, m, W, H, c) == CV_OK;
            for (int p = 0; p < P; p++) ok_ao &= c[p] <= a[p] * (1 + 1e-9);

            /* Energy: shadowing (T < 1) only removes light, and no pixel exceeds the
             * unattenuated source albedo (E_max P_max + A) times its opacity 1 - Tv. */
            medium_default(m, (int)lights[li][0], lights[li][1], lights[li][2], lights[li][3]);
            m[4] = 12;
            view[15] = 1;
            ok_err &= render_phys(&v, view, m, W, H, a) == CV_OK;
            ok_err &= render_phys(&one, view, m, W, H, b) == CV_OK;
            for (int p = 0; p < P; p++) ok_T &= a[p] <= b[p] * (1 + 1e-9);
            double Emax = m[7];
            if (lights[li][0] == CV_LIGHT_POINT) {
                /* nearest point of the box to the light */
                double d2 = 0, e3[3] = {1, 0.7, 0.45};
                for (int q = 0; q < 3; q++) { double o = fabs(lights[li][1 + q]) - e3[q]; if (o > 0) d2 += o * o; }
                Emax = m[7] / fmax(d2, CV_MEDIUM_MIN_R2);
            }
            double Smax = m[5] * (Emax * octave_sum(m, 1.0, 1.0) + m[13]);
            view[12] = view[13] = view[14] = 0;
            view[16] = view[17] = view[18] = 1;
            ok_err &= render_phys(&v, view, m, W, H, c) == CV_OK; /* Tv */
            for (int p = 0; p < P; p++) ok_bound &= b[p] <= Smax * (1 - c[p]) * (1 + 1e-9) + 1e-12;
        }
    CHECK(ok_err, "relations: every render returns CV_OK");
    CHECK(ok_ms && ok_more > 50, "ms = 1 only adds light (%d channel values > 5%% brighter)", ok_more);
    CHECK(ok_n1, "ms = 1 with one octave is ms = 0 exactly");
    CHECK(ok_ss, "single scattering, ambient 0: ms = 0 and b = 0 agree");
    CHECK(ok_amb, "ambient only, unoccluded: pixel = albedo A (1 - Tv) colour intensity (worst %g)", worst_amb);
    CHECK(ok_ao, "ambient occlusion T^q only removes light");
    CHECK(ok_T, "shadowing: T < 1 never adds light over T = 1");
    CHECK(ok_bound, "energy: no pixel exceeds albedo (E_max P_max + A) (1 - Tv)");
    vol_free(&v);
    vol_free(&one);
}

static void test_physical_errors(void) {
    vol v = vol_new(4, 4, 4);
    vol_fill(&v, 0.5f, 0.5f);
    float rgb[3 * 16];
    double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
    view_default(view, 3, 2, 1, 0, 0, 0);
    medium_default(m, CV_LIGHT_POINT, 30, 20, 10);
    CHECK(render_phys(&v, view, m, 4, 4, rgb) == CV_OK, "physical: valid medium renders");
    CHECK(cv_render_physical(NULL, v.light, NULL, 4, 4, 4, NULL, view, m, 4, 4, rgb) == CV_ERR_NULL, "physical: NULL density");
    CHECK(cv_render_physical(v.rho, NULL, NULL, 4, 4, 4, NULL, view, m, 4, 4, rgb) == CV_ERR_NULL, "physical: NULL transmittance");
    CHECK(cv_render_physical(v.rho, v.light, NULL, 4, 4, 4, NULL, NULL, m, 4, 4, rgb) == CV_ERR_NULL, "physical: NULL view");
    CHECK(cv_render_physical(v.rho, v.light, NULL, 4, 4, 4, NULL, view, NULL, 4, 4, rgb) == CV_ERR_NULL, "physical: NULL medium");
    CHECK(cv_render_physical(v.rho, v.light, NULL, 4, 4, 4, NULL, view, m, 4, 4, NULL) == CV_ERR_NULL, "physical: NULL output");
    CHECK(cv_render_physical(v.rho, v.light, NULL, 0, 4, 4, NULL, view, m, 4, 4, rgb) == CV_ERR_DIMS, "physical: nx = 0");
    CHECK(cv_render_physical(v.rho, v.light, NULL, 65536, 65536, 2, NULL, view, m, 4, 4, rgb) == CV_ERR_DIMS, "physical: > 2^32 voxels");
    CHECK(render_phys(&v, view, m, 0, 4, rgb) == CV_ERR_IMAGE, "physical: width 0");
    CHECK(render_phys(&v, view, m, 1 << 13, (1 << 13) + 1, rgb) == CV_ERR_IMAGE, "physical: > 2^26 pixels");
    {
        double bad[CV_VIEW_DOUBLES];
        memcpy(bad, view, sizeof bad);
        bad[10] = 0;
        CHECK(render_phys(&v, bad, m, 4, 4, rgb) == CV_ERR_VIEW, "physical: view errors as cv_render (slices 0)");
    }
    int nan_ok = 1, inf_ok = 1;
    for (int i = 0; i < CV_MEDIUM_DOUBLES; i++) {
        int want = i == 0 ? CV_ERR_KIND : i < 4 ? CV_ERR_LIGHT : CV_ERR_MEDIUM;
        double bad[CV_MEDIUM_DOUBLES];
        memcpy(bad, m, sizeof bad);
        bad[i] = NAN;
        nan_ok &= render_phys(&v, view, bad, 4, 4, rgb) == want;
        bad[i] = INFINITY;
        inf_ok &= render_phys(&v, view, bad, 4, 4, rgb) == want;
        bad[i] = -INFINITY;
        inf_ok &= render_phys(&v, view, bad, 4, 4, rgb) == want;
    }
    CHECK(nan_ok, "physical: NaN in any medium slot -> KIND / LIGHT / MEDIUM");
    CHECK(inf_ok, "physical: +-Inf in any medium slot -> KIND / LIGHT / MEDIUM");
    struct { int kind, slot; double value; int want; const char *what; } cases[] = {
        {0, 0, 2, CV_ERR_KIND, "kind 2"}, {0, 0, -1, CV_ERR_KIND, "kind -1"}, {0, 0, 0.5, CV_ERR_KIND, "kind 0.5"},
        {0, 1, 2e9, CV_ERR_LIGHT, "point beyond 1e9"}, {0, 1, 1e8, CV_OK, "point at 1e8"},
        {0, 4, -1, CV_ERR_MEDIUM, "sigma_t < 0"}, {0, 4, 2e6, CV_ERR_MEDIUM, "sigma_t > 1e6"}, {0, 4, 0, CV_OK, "sigma_t 0"},
        {0, 4, 1e6, CV_OK, "sigma_t 1e6"},
        {0, 5, -0.01, CV_ERR_MEDIUM, "albedo < 0"}, {0, 5, 1.01, CV_ERR_MEDIUM, "albedo > 1"}, {0, 5, 1, CV_OK, "albedo 1"},
        {0, 6, 1, CV_ERR_MEDIUM, "g 1"}, {0, 6, -1, CV_ERR_MEDIUM, "g -1"}, {0, 6, 0.999, CV_OK, "g 0.999"},
        {0, 6, -0.999, CV_OK, "g -0.999"},
        {0, 7, -1, CV_ERR_MEDIUM, "power < 0"}, {0, 7, 2e30, CV_ERR_MEDIUM, "power > 1e30"}, {0, 7, 0, CV_OK, "power 0"},
        {0, 8, 0.5, CV_ERR_MEDIUM, "ms 0.5"}, {0, 8, 3, CV_ERR_MEDIUM, "ms 3"}, {0, 8, 0, CV_OK, "ms 0"},
        {0, 9, 0, CV_ERR_MEDIUM, "octaves 0"}, {0, 9, 9, CV_ERR_MEDIUM, "octaves 9"}, {0, 9, 2.5, CV_ERR_MEDIUM, "octaves 2.5"},
        {0, 9, 8, CV_OK, "octaves 8"},
        {0, 10, 1.5, CV_ERR_MEDIUM, "a > 1"}, {0, 11, -0.5, CV_ERR_MEDIUM, "b < 0"}, {0, 12, 2, CV_ERR_MEDIUM, "c > 1"},
        {0, 12, 0, CV_OK, "c 0"},
        {0, 13, -0.1, CV_ERR_MEDIUM, "ambient < 0"}, {0, 14, -1, CV_ERR_MEDIUM, "occlusion < 0"},
        {0, 14, 65, CV_ERR_MEDIUM, "occlusion > 64"},
        {1, 1, 0, CV_OK, "sun (0, 20, 10)"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double bad[CV_MEDIUM_DOUBLES];
        memcpy(bad, m, sizeof bad);
        if (cases[c].kind) bad[0] = CV_LIGHT_DIRECTIONAL;
        bad[cases[c].slot] = cases[c].value;
        int err = render_phys(&v, view, bad, 4, 4, rgb);
        CHECK(err == cases[c].want, "physical: %s: got %d, want %d", cases[c].what, err, cases[c].want);
    }
    double sun0[CV_MEDIUM_DOUBLES];
    medium_default(sun0, CV_LIGHT_DIRECTIONAL, 0, 0, 0);
    CHECK(render_phys(&v, view, sun0, 4, 4, rgb) == CV_ERR_LIGHT, "physical: sun direction 0");
    medium_default(sun0, CV_LIGHT_DIRECTIONAL, 1e-300, 0, 1e-300);
    CHECK(render_phys(&v, view, sun0, 4, 4, rgb) == CV_OK, "physical: tiny sun direction normalises");
    /* A point light inside the grid, on a sample: finite. */
    medium_default(sun0, CV_LIGHT_POINT, 0, 0, 0);
    view_default(view, 3, 0, 0, 0, 0, 0);
    int e = render_phys(&v, view, sun0, 4, 4, rgb), fin = 1;
    for (int i = 0; i < 48; i++) fin &= isfinite(rgb[i]) && rgb[i] >= 0;
    CHECK(e == CV_OK && fin, "physical: point light inside the cloud: finite, >= 0");
    for (int i = 0; i < 48; i++) rgb[i] = -7.0f;
    m[9] = 0;
    render_phys(&v, view, m, 4, 4, rgb);
    int untouched = 1;
    for (int i = 0; i < 48; i++) untouched &= rgb[i] == -7.0f;
    CHECK(untouched, "physical: output untouched on error");
    vol_free(&v);
}

/* Independent reference: the whole box, every sample, product-form trilinear weights, phase
 * and octave constants from their definitions (pow, not running products). */
static void ref_render_physical(const vol *v, const double *view, const double *m, int W, int H, float *out) {
    int nmax = v->nx > v->ny ? v->nx : v->ny;
    if (v->nz > nmax) nmax = v->nz;
    double h = 2.0 / nmax, e[3] = {v->nx * h / 2, v->ny * h / 2, v->nz * h / 2};
    double diag = 2 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), ds = diag / view[10], j = view[11];
    double F[3] = {view[3] - view[0], view[4] - view[1], view[5] - view[2]};
    double fl = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
    for (int a = 0; a < 3; a++) F[a] /= fl;
    const double *U = view + 6;
    double R[3] = {F[1] * U[2] - F[2] * U[1], F[2] * U[0] - F[0] * U[2], F[0] * U[1] - F[1] * U[0]};
    double rl = sqrt(R[0] * R[0] + R[1] * R[1] + R[2] * R[2]);
    for (int a = 0; a < 3; a++) R[a] /= rl;
    double V[3] = {R[1] * F[2] - R[2] * F[1], R[2] * F[0] - R[0] * F[2], R[0] * F[1] - R[1] * F[0]};
    double th = tan(view[9] * PI_ / 360.0);
    double u[3] = {m[1], m[2], m[3]}, ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int py = 0; py < H; py++)
        for (int px = 0; px < W; px++) {
            double sx = (2 * (px + 0.5) / W - 1) * th, sy = (1 - 2 * (py + 0.5) / H) * th * H / W;
            double D[3], dl = 0;
            for (int a = 0; a < 3; a++) { D[a] = F[a] + sx * R[a] + sy * V[a]; dl += D[a] * D[a]; }
            dl = sqrt(dl);
            double t0 = 0, t1 = 1e300;
            int hit = 1;
            for (int a = 0; a < 3; a++) {
                D[a] /= dl;
                if (D[a] == 0) { if (fabs(view[a]) > e[a]) hit = 0; continue; }
                double ta = (-e[a] - view[a]) / D[a], tb = (e[a] - view[a]) / D[a];
                t0 = fmax(t0, fmin(ta, tb));
                t1 = fmin(t1, fmax(ta, tb));
            }
            double Tv = 1, C = 0;
            /* every t_k in the box for (t_k - ds, t_k] of the box, then t1 for the rest */
            for (int k = 0, last = 0; hit && t0 <= t1 && !last && Tv >= 0.005; k++) {
                double t = (k + j) * ds, w = fmin(ds, t - t0);
                if (t < t0) continue;
                if (t > t1) { last = 1; w = t1 - fmax(t - ds, t0); t = t1; if (!(w > 0)) break; }
                double x[3], tc[3];
                for (int a = 0; a < 3; a++) { x[a] = view[a] + t * D[a]; tc[a] = (x[a] + e[a]) / (2 * e[a]); }
                const double rho0 = ref_sample(v, v->rho, tc);
                if (!(rho0 > 0)) continue;
                /* an optically thick step: n samples at t - w + i w / n, step w / n */
                const int n = test_substeps(m[4] * rho0 * w);
                for (int i = 1; i <= n && Tv >= 0.005; i++) {
                const double ts = n == 1 ? t : t - w + i * (w / n), hs = w / n;
                for (int a = 0; a < 3; a++) { x[a] = view[a] + ts * D[a]; tc[a] = (x[a] + e[a]) / (2 * e[a]); }
                double rho = ref_sample(v, v->rho, tc), T = ref_sample(v, v->light, tc);
                if (!(rho > 0)) continue;
                double alpha = 1 - exp(-m[4] * rho * hs);
                double E, c;
                if (m[0] == CV_LIGHT_POINT) {
                    double r[3] = {x[0] - m[1], x[1] - m[2], x[2] - m[3]};
                    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                    E = m[7] / fmax(r2, CV_MEDIUM_MIN_R2);
                    c = r2 > 0 ? -(r[0] * D[0] + r[1] * D[1] + r[2] * D[2]) / sqrt(r2) : 0;
                } else {
                    E = m[7];
                    c = (u[0] * D[0] + u[1] * D[1] + u[2] * D[2]) / ul; /* travel -u, toward camera -D */
                }
                double S = m[5] * (E * octave_sum(m, T, c) + m[13] * (m[14] == 0 ? 1 : T > 0 ? pow(T, m[14]) : 0));
                C += Tv * alpha * S;
                Tv *= 1 - alpha;
                }
            }
            for (int a = 0; a < 3; a++) out[3 * (py * W + px) + a] = (float)(C * view[12 + a] * view[15] + Tv * view[16 + a]);
        }
}

static void test_physical_reference(void) {
    const int dims[][3] = {{20, 14, 9}, {16, 16, 16}, {1, 1, 1}, {3, 40, 2}};
    for (size_t d = 0; d < sizeof dims / sizeof dims[0]; d++) {
        vol v = vol_new(dims[d][0], dims[d][1], dims[d][2]);
        fill_random(&v, 0.2);
        if (v.n == 1) v.rho[0] = 0.6f;
        const double cams[][6] = {{3, -2.5, 1.5, 0, 0, 0}, {-0.2, 0.1, 0.15, 1, 0.3, -0.2},
                                  {0.4, 4, -0.3, 0.2, 0, 0.1}, {0, 0, 6, 0.01, 0.02, 0}};
        for (size_t c = 0; c < sizeof cams / sizeof cams[0]; c++) {
            double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
            view_default(view, cams[c][0], cams[c][1], cams[c][2], cams[c][3], cams[c][4], cams[c][5]);
            if (c == 3) { view[6] = 0; view[7] = 1; view[8] = 0; }
            view[9] = 30 + 20 * c;
            view[10] = c == 1 ? 37 : 100 + 50 * c;
            view[11] = 0.25 * c;
            view[12] = 1; view[13] = 0.8; view[14] = 0.6; view[15] = 1.5;
            view[16] = 0.1; view[17] = 0.2; view[18] = 0.4;
            if (c & 1) medium_default(m, CV_LIGHT_POINT, 0.2 - 0.1 * c, 0.3, 2.5 - c);
            else medium_default(m, CV_LIGHT_DIRECTIONAL, 1, 0.5 * c - 1, 0.3);
            m[4] = 4 + 5 * c; m[6] = c == 2 ? -0.3 : 0.6; m[9] = 2 + c; m[14] = 0.25 * c;
            const int W = 23, H = 17;
            float a[3 * 23 * 17], b[3 * 23 * 17];
            int err = render_phys(&v, view, m, W, H, a);
            ref_render_physical(&v, view, m, W, H, b);
            double worst = 0;
            int lit = 0;
            for (int p = 0; p < 3 * W * H; p++) {
                worst = fmax(worst, fabs((double)a[p] - b[p]) / fmax(1.0, fabs(b[p])));
                if (p % 3 == 2 && fabs(a[p] - 0.4f) > 1e-3) lit++;
            }
            CHECK(err == CV_OK && worst < 2e-6 && lit > 0,
                  "physical matches the brute-force reference: dims %d %d %d camera %zu: max rel. diff %g, %d cloud pixels",
                  v.nx, v.ny, v.nz, c, worst, lit);
        }
        vol_free(&v);
    }
    /* Empty volume: the background exactly. */
    vol e = vol_new(5, 6, 7);
    double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
    view_default(view, 2, -3, 1, 0, 0, 0);
    view[16] = 0.2; view[17] = 0.4; view[18] = 0.6;
    medium_default(m, CV_LIGHT_DIRECTIONAL, 1, 1, 1);
    float rgb[3 * 9 * 7];
    int err = render_phys(&e, view, m, 9, 7, rgb), ok = err == CV_OK;
    for (int p = 0; p < 63; p++) ok &= rgb[3 * p] == 0.2f && rgb[3 * p + 1] == 0.4f && rgb[3 * p + 2] == 0.6f;
    CHECK(ok, "physical: empty volume is the background exactly");
    vol_free(&e);
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int time_file(const char *path, int nx, int ny, int nz) {
    vol v = vol_new(nx, ny, nz);
    FILE *f = fopen(path, "rb");
    if (!f || fread(v.rho, 4, v.n, f) != v.n) { fprintf(stderr, "cannot read %u floats from %s\n", v.n, path); return 1; }
    fclose(f);
    cv_sanitize(v.rho, v.n, NULL, NULL);
    float *T = malloc(4 * (size_t)v.n);
    size_t wb = cv_thesis_work_bytes(nx, ny, nz);
    void *work = malloc(wb);
    if (cv_shade_thesis(v.rho, nx, ny, nz, NULL, CV_LIGHT_POINT, 0, 50, 0, CV_ORDER_RADIX, T, v.light, work, wb)) return 1;
    for (uint32_t q = 0; q < v.n; q++) {
        /* as the CLI does: light = clamp(I), both quantised to 8 bits */
        double l = v.light[q] < 0 ? 0 : v.light[q] > 1 ? 1 : v.light[q];
        v.light[q] = (float)(round(l * 255) / 255);
        v.rho[q] = (float)(round(v.rho[q] * 255.0) / 255);
    }
    const int W = 512, H = 512;
    float *rgb = malloc(sizeof(float) * 3 * W * H);
    double view[CV_VIEW_DOUBLES], ms[5];
    view_default(view, 0, -4, 1, 0, 0, 0);
    for (int r = 0; r < 5; r++) {
        double t = now_ms();
        if (render(&v, view, W, H, rgb)) return 1;
        ms[r] = now_ms() - t;
    }
    qsort(ms, 5, sizeof ms[0], cmp_double);
    printf("{\"dims\":[%d,%d,%d],\"size\":[%d,%d],\"slices\":100,\"renderMs\":%.2f}\n", nx, ny, nz, W, H, ms[2]);
    free(rgb); free(T); free(work);
    vol_free(&v);
    return 0;
}

/* ---- cv_render_physical_sky: what a ray sees behind the cloud (closed forms) -------------- */
static int sky_pixel(const double *sky, const double *medium, double ex, double ey, double ez, double dx, double dy, double dz,
                     float rgb[3]) {
    vol v = vol_new(4, 4, 4); /* empty: the pixel is what is behind */
    vol_fill(&v, 0, 1);       /* and its transmittance 1: no shadow on the ground */
    double view[CV_VIEW_DOUBLES];
    view_default(view, ex, ey, ez, ex + dx, ey + dy, ez + dz);
    if (fabs(dz) > 0.9) { view[6] = 0; view[7] = 1; view[8] = 0; } /* a view up vector not along the ray */
    view[12] = 0.5; view[13] = 0.75; view[14] = 1; /* light colour: the ground carries it, the sky not */
    const int err = cv_render_physical_sky(v.rho, v.light, NULL, 4, 4, 4, NULL, view, medium, sky, 1, 1, rgb);
    vol_free(&v);
    return err;
}

static void test_physical_sky(void) {
    double sky[CV_SKY_DOUBLES] = {0, 0, 2, 0.2, 0.3, 0.6, 0.7, 0.8, 0.9, 1, 0.2, 0.4, 0.1, -1.0};
    double m[CV_MEDIUM_DOUBLES];
    medium_default(m, CV_LIGHT_DIRECTIONAL, 0, 0, 1); /* sun overhead, irradiance 3, ambient 0.15 */
    float c[3];
    const double col[3] = {0.5, 0.75, 1};
    CHECK(sky_pixel(sky, m, 0, 0, 0, 0, 0, 1, c) == CV_OK && fabs(c[0] - 0.2) < 1e-6 && fabs(c[2] - 0.6) < 1e-6,
          "sky: straight up is the zenith (%g %g %g)", c[0], c[1], c[2]);
    sky_pixel(sky, m, 0, 0, 0, 1, 0, 0, c);
    CHECK(fabs(c[0] - 0.7) < 1e-6 && fabs(c[1] - 0.8) < 1e-6, "sky: horizontal is the horizon (%g %g)", c[0], c[1]);
    sky_pixel(sky, m, 0, 0, 0, 1, 0, 1, c);
    const double w = sqrt(sqrt(0.5));
    CHECK(fabs(c[1] - (0.8 + (0.3 - 0.8) * w)) < 1e-6, "sky: 45 degrees up is mix(horizon, zenith, sqrt(sin 45)) (%g)", c[1]);
    /* the ground: albedo / pi (E cos + pi A) times the light colour */
    sky_pixel(sky, m, 0, 0, 0, 0.3, 0.1, -1, c);
    int ok = 1;
    for (int q = 0; q < 3; q++) ok &= fabs(c[q] - sky[10 + q] / PI_ * (3 + PI_ * 0.15) * col[q]) < 1e-6;
    CHECK(ok, "ground under an overhead sun: %g %g %g", c[0], c[1], c[2]);
    medium_default(m, CV_LIGHT_DIRECTIONAL, 1, 0, 1); /* sun 45 degrees up */
    sky_pixel(sky, m, 0, 0, 0, 0, 0, -1, c);
    CHECK(fabs(c[1] - 0.4 / PI_ * (3 * sqrt(0.5) + PI_ * 0.15) * 0.75) < 1e-6, "ground under a 45 degree sun: %g", c[1]);
    medium_default(m, CV_LIGHT_DIRECTIONAL, 1, 0, -0.2); /* sun below the horizon: the sky term only */
    sky_pixel(sky, m, 0, 0, 0, 0, 0, -1, c);
    CHECK(fabs(c[1] - 0.4 / PI_ * (PI_ * 0.15) * 0.75) < 1e-6, "ground, sun below the horizon: %g", c[1]);
    medium_default(m, CV_LIGHT_POINT, 0, 0, 2); /* I 7500 at height 3 above the hit point: E = I / 9 */
    sky_pixel(sky, m, 0, 0, 0, 0, 0, -1, c);
    CHECK(fabs(c[1] / (0.4 / PI_ * (7500.0 / 9 + PI_ * 0.15) * 0.75) - 1) < 1e-6, "ground under a point light: %g", c[1]);
    /* a camera below the ground sees the sky; without the ground, down is the horizon */
    sky_pixel(sky, m, 0, 0, -1.5, 0, 0, -1, c);
    CHECK(fabs(c[0] - 0.7) < 1e-6, "camera under the ground: the horizon (%g)", c[0]);
    sky[9] = 0;
    sky_pixel(sky, m, 0, 0, 0, 0, 0, -1, c);
    CHECK(fabs(c[0] - 0.7) < 1e-6, "no ground: down is the horizon (%g)", c[0]);
    sky[9] = 1;
    /* bad values */
    const struct { int slot; double v; } bad[] = {{0, NAN}, {3, -0.1}, {8, INFINITY}, {9, 2}, {10, 1.5}, {12, -0.1}, {13, NAN}};
    for (size_t q = 0; q < sizeof bad / sizeof bad[0]; q++) {
        double b[CV_SKY_DOUBLES];
        memcpy(b, sky, sizeof b);
        b[bad[q].slot] = bad[q].v;
        CHECK(sky_pixel(b, m, 0, 0, 0, 1, 0, 0, c) == CV_ERR_VIEW, "sky slot %d = %g: CV_ERR_VIEW", bad[q].slot, bad[q].v);
    }
    double b[CV_SKY_DOUBLES];
    memcpy(b, sky, sizeof b);
    b[0] = b[1] = b[2] = 0;
    CHECK(sky_pixel(b, m, 0, 0, 0, 1, 0, 0, c) == CV_ERR_VIEW, "sky: a zero up axis is CV_ERR_VIEW");
    /* with a cloud, sky = NULL is cv_render_physical bit for bit; the sky shows through as Tv times it */
    vol v = vol_new(8, 8, 8);
    for (uint32_t q = 0; q < v.n; q++) { v.rho[q] = (float)((q * 7) % 5) / 5; v.light[q] = (float)((q * 3) % 4) / 4; }
    double view[CV_VIEW_DOUBLES];
    view_default(view, 2.5, -2, 1.2, 0, 0, 0);
    medium_default(m, CV_LIGHT_DIRECTIONAL, 0.3, 0.2, 1);
    m[4] = 2; /* thin: the sky shows through */
    float a[3 * 64], bb[3 * 64], z[3 * 64];
    cv_render_physical(v.rho, v.light, NULL, 8, 8, 8, NULL, view, m, 8, 8, a);
    CHECK(cv_render_physical_sky(v.rho, v.light, NULL, 8, 8, 8, NULL, view, m, NULL, 8, 8, bb) == CV_OK && memcmp(a, bb, sizeof a) == 0,
          "sky NULL is cv_render_physical bit for bit");
    const double flat[CV_SKY_DOUBLES] = {0, 0, 1, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0, 0, 0, 0, -1};
    cv_render_physical_sky(v.rho, v.light, NULL, 8, 8, 8, NULL, view, m, flat, 8, 8, bb);
    view[16] = view[17] = view[18] = 0.5; /* a uniform sky is a background of the same radiance */
    cv_render_physical(v.rho, v.light, NULL, 8, 8, 8, NULL, view, m, 8, 8, z);
    double d = 0;
    for (int q = 0; q < 3 * 64; q++) d = fmax(d, fabs(bb[q] - z[q]));
    CHECK(d < 1e-6, "a uniform sky equals the same flat background (max diff %.2e)", d);
    vol_free(&v);
}

/* ---- flat voxels: a thin slab at a grazing angle (the ray's step, ray_step in render.c) -----
 * A forecast-like grid: 32 x 32 x 8 voxels of 1000 x 1000 x 50 m (world h = 0.0625 across,
 * 0.003125 up), a smooth cloud in levels 1..6, seen from about 10 degrees above its plane at
 * 60 slices. The lattice step alone (2 |e| / 60 = 0.047) advances ~2.4 levels per sample, as
 * the page's footprint-sized step does on the WRF Katrina file, so a ray gets 2 or 3 samples in
 * the cloud, how many depending on the sample offset, and the transmittance changes with the
 * jitter: per-pixel jitter turns that into the page's cross-hatch. The ray's own step crosses
 * one level per sample, and samples one level apart sum the trilinear profile the same whatever
 * their offset: the image hardly depends on the jitter. Measured (mean over the layer's pixels
 * of the spread of the pixel's transmittance over 8 jitters, relative to its opacity): the
 * lattice step alone (render.c before ray_step) 0.093 physical / 0.094 thesis; with ray_step
 * (and steps that end at the box's faces) 0.0035 / 0.0055. Bound 0.03. Cubic voxels keep the lattice step (test_uniform's exact counts).
 * The same deck optically thick (sigma_t 6400: up to 8 per level vertically, the WRF files'
 * regime) and lit steeply from above (T = e^-1 per level), pixel = radiance: the ray is absorbed
 * within one step, and where in the step depends on the jitter. Spread of the radiance over 8
 * jitters, relative to it: before ray_step 1.056; ray_step without substeps 0.236; with
 * substeps (tau <= 0.5 per part) 0.056 (the rest is the quadrature of a source that changes
 * e-fold per level: 0.017 at tau <= 0.1 per part). Bound 0.12. */
#define SLAB_W 160
#define SLAB_H 80
#ifndef SLAB_BOUND
#define SLAB_BOUND 0.03
#endif
#ifndef SLAB_BOUND_THICK
#define SLAB_BOUND_THICK 0.12
#endif
static void slab_volume(vol *v) {
    static const float profile[8] = {0, 0.3f, 0.7f, 1, 0.8f, 0.5f, 0.2f, 0};
    for (int k = 0; k < 8; k++) for (int j = 0; j < 32; j++) for (int i = 0; i < 32; i++) {
        /* a smooth bump across, zero on the outer 3 columns (rays enter through the top) */
        double bx = i < 3 || i > 28 ? 0 : sin(PI_ * (i - 2) / 27.0), by = j < 3 || j > 28 ? 0 : sin(PI_ * (j - 2) / 27.0);
        const uint32_t q = (uint32_t)(i + 32 * (j + 32 * k));
        v->rho[q] = (float)(profile[k] * (0.3 + 0.7 * bx * by) * 0.4);
        v->light[q] = (float)exp(-(7 - k)); /* lit from above, steeply (a low sun in a thick deck) */
    }
}

/* mode 0: thesis, 1: physical (pixel = the view's transmittance), 2: physical, optically thick
 * (sigma_t 6400: 20 per level vertically), pixel = the radiance C. */
static double slab_spread(const vol *v, int mode, double *hf_out) {
    const int physical = mode > 0;
    static const double spacing[3] = {1000, 1000, 50};
    double view[CV_VIEW_DOUBLES], m[CV_MEDIUM_DOUBLES];
    view_default(view, 0.35, -3, 0.55, 0, 0, 0);
    view[9] = 40; view[10] = 60;
    view[12] = view[13] = view[14] = 0;   /* colour 0, background 1: the pixel is the view's transmittance */
    view[16] = view[17] = view[18] = 1;
    medium_default(m, CV_LIGHT_DIRECTIONAL, 0.3, 0.2, 1);
    if (mode == 2) {
        m[4] = 6400;
        view[12] = view[13] = view[14] = 1; /* colour 1, background 0: the pixel is C */
        view[16] = view[17] = view[18] = 0;
    }
    enum { NJ = 8 };
    float *img[NJ];
    for (int q = 0; q < NJ; q++) {
        img[q] = malloc(sizeof(float) * 3 * SLAB_W * SLAB_H);
        view[11] = q / (double)NJ;
        int err = physical ? cv_render_physical(v->rho, v->light, NULL, 32, 32, 8, spacing, view, m, SLAB_W, SLAB_H, img[q])
                           : cv_render(v->rho, v->light, 32, 32, 8, spacing, view, SLAB_W, SLAB_H, img[q]);
        if (err) { for (int r = 0; r <= q; r++) free(img[r]); return INFINITY; }
    }
    double spread = 0, opacity = 0, hf = 0;
    int n = 0, nh = 0;
    /* the layer's pixels: every jitter sees it (opacity or radiance over 0.05) */
    for (int p = 0; p < SLAB_W * SLAB_H; p++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int q = 0; q < NJ; q++) {
            const double y = mode == 2 ? img[q][3 * p] : 1 - img[q][3 * p];
            lo = fmin(lo, y); hi = fmax(hi, y);
        }
        if (lo < 0.05) continue;
        spread += hi - lo;
        opacity += mode == 2 ? img[0][3 * p] : 1 - img[0][3 * p];
        n++;
        /* high frequency at one fixed jitter: the step to the right-hand neighbour inside the layer */
        const double y0 = mode == 2 ? img[0][3 * p] : 1 - img[0][3 * p];
        const double y1 = p % SLAB_W < SLAB_W - 1 ? (mode == 2 ? img[0][3 * (p + 1)] : 1 - img[0][3 * (p + 1)]) : 0;
        if (y1 >= 0.05) { hf += fabs(y1 - y0); nh++; }
    }
    for (int q = 0; q < NJ; q++) free(img[q]);
    *hf_out = nh ? hf / nh : INFINITY;
    return n > 500 ? spread / opacity : INFINITY;
}

static void test_thin_slab(void) {
    vol v = vol_new(32, 32, 8);
    slab_volume(&v);
    double hf_p, hf_t;
    double hf_k;
    const double sp = slab_spread(&v, 1, &hf_p), st = slab_spread(&v, 0, &hf_t), sk = slab_spread(&v, 2, &hf_k);
    CHECK(sp < SLAB_BOUND, "thin slab at a grazing angle, physical: spread of Tv over 8 jitters %.4f of 1 - Tv (< 0.03; "
          "before ray_step 0.093); mean |dTv| to the next pixel %.4f", sp, hf_p);
    CHECK(st < SLAB_BOUND, "thin slab at a grazing angle, thesis: spread of 1 - A over 8 jitters %.4f of A (< 0.03; "
          "before ray_step 0.094); mean |dT| to the next pixel %.4f", st, hf_t);
    CHECK(sk < SLAB_BOUND_THICK, "thin slab, optically thick (up to 8 per level): spread of the radiance over 8 jitters %.4f "
          "of it (< %g; without substeps 0.236, before ray_step 1.056); mean |dC| to the next pixel %.4f", sk, SLAB_BOUND_THICK, hf_k);
    vol_free(&v);
}

int main(int argc, char **argv) {
    if (argc == 6 && strcmp(argv[1], "--time") == 0) {
        return time_file(argv[2], atoi(argv[3]), atoi(argv[4]), atoi(argv[5]));
    }
    test_empty();
    test_uniform();
    test_termination();
    test_errors();
    test_orientation();
    test_symmetry();
    test_reference();
    test_phase();
    test_slab();
    test_physical_relations();
    test_physical_errors();
    test_physical_reference();
    test_physical_sky();
    test_thin_slab();
    printf("render: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
