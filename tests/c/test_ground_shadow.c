/* Native tests of the cloud's shadow on the ground (cv_render_physical_sky, ground_shadow in
 * wasm/render.c): a slab of cloud in the middle of the box, its transmittance from the core's
 * physical sweep (cv_shade_physical), seen on the ground at the box's bottom by one-pixel views
 * from below the slab (so the view ray meets no cloud: the pixel is the ground's radiance
 * albedo / pi (E cos T_g + pi A) times the light colour, here with A = 0 so the pixel is
 * proportional to T_g).
 *   - sun overhead: a ground point under the slab is darker than one beside it by exp(-tau),
 *     tau = sigma_t rho thickness computed here (the sweep is exact along an axis-aligned sun for
 *     a density piecewise linear along it, as trilinear is; so the tolerance is float rounding);
 *   - sun 30 degrees from the zenith: the shadow moves sideways by the slab's height above the
 *     ground times tan(30 degrees), so of two ground points (under the slab, and displaced by
 *     that much away from the sun) which one is shadowed flips;
 *   - a point light above the slab shadows the ground under it, one below it does not;
 *   - the sky's term on the ground (A > 0) is not shadowed.
 * Prints "ground_shadow: N passed, N failed" and exits non-zero on any failure. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cloudview.h"

#include "check.h"

#define N 32               /* cubic grid: h = 2 / N, box [-1, 1]^3 */
#define RHO 0.8            /* the slab's density */
#define SIGMA 6.0          /* extinction per unit density per world unit */
#define K0 20              /* the slab: levels K0 .. K0 + NK - 1, columns I0 .. I0 + NI - 1 in x and y */
#define NK 4
#define I0 8
#define NI 16
static const double PI_ = 3.14159265358979323846;
static const double H = 2.0 / N;

static float *rho, *T;

/* The slab's optical depth straight down, by hand: the trilinear density of NK voxels of RHO
 * along a vertical line through voxel centres is a sum of tents of area H each, all inside the
 * box: sigma_t RHO NK H. */
static double slab_tau(void) { return SIGMA * RHO * NK * H; }

static void shade(int kind, double x, double y, double z) {
    const size_t work_bytes = cv_physical_work_bytes(N, N, N);
    void *work = malloc(work_bytes + 8);
    const int err = cv_shade_physical(rho, N, N, N, NULL, kind, x, y, z, SIGMA, T, work, work_bytes);
    CHECK(err == CV_OK, "cv_shade_physical: %d", err);
    free(work);
}

/* The green channel of one pixel looking straight down at the ground point (gx, gy, -1) from
 * (gx, gy, -0.5), below the slab; light kind and (x, y, z) as the medium array's, ambient A. */
static double ground(int kind, double x, double y, double z, double ambient, double gx, double gy) {
    double view[CV_VIEW_DOUBLES] = {gx, gy, -0.5, gx, gy, -1, 0, 1, 0, 50, 100, 0.5, 1, 1, 1, 1, 0, 0, 0};
    double m[CV_MEDIUM_DOUBLES] = {kind, x, y, z, SIGMA, 0.9, 0.6, kind == CV_LIGHT_POINT ? 7500 : 3, 1, 4, 0.5, 0.5,
                                   0.5, ambient, 0.5};
    const double sky[CV_SKY_DOUBLES] = {0, 0, 1, 0.2, 0.3, 0.6, 0.7, 0.8, 0.9, 1, 0.2, 0.4, 0.1, -1.0};
    float rgb[3];
    const int err = cv_render_physical_sky(rho, T, NULL, N, N, N, NULL, view, m, sky, 1, 1, rgb);
    CHECK(err == CV_OK, "cv_render_physical_sky: %d", err);
    return rgb[1];
}

int main(void) {
    rho = calloc((size_t)N * N * N, sizeof *rho);
    T = calloc((size_t)N * N * N, sizeof *T);
    for (int k = K0; k < K0 + NK; k++) for (int j = I0; j < I0 + NI; j++) for (int i = I0; i < I0 + NI; i++) {
        rho[i + N * (j + N * k)] = (float)RHO;
    }
    /* the slab spans x, y in [-0.5, 0.5], z in [0.25, 0.5]: its bottom 1.25 above the ground */
    const double bottom = K0 * H, top = bottom + NK * H, half = NI * H / 2;
    const double unshadowed = 0.4 / PI_ * 3; /* albedo / pi E, sun overhead, A = 0 */

    /* sun overhead */
    shade(CV_LIGHT_DIRECTIONAL, 0, 0, 1);
    const double under = ground(CV_LIGHT_DIRECTIONAL, 0, 0, 1, 0, 0.05, -0.03);
    const double beside = ground(CV_LIGHT_DIRECTIONAL, 0, 0, 1, 0, 0.7, -0.03);
    const double want = exp(-slab_tau());
    CHECK(fabs(beside / unshadowed - 1) < 1e-6, "sun overhead, beside the slab: unshadowed (%g, want %g)", beside, unshadowed);
    CHECK(fabs(under / beside - want) < 1e-4, "sun overhead, under the slab: darker by %g, want exp(-tau) = %g (tau %g)",
          under / beside, want, slab_tau());

    /* sun 30 degrees from the zenith, toward +x: the shadow moves by bottom tan(30) toward -x.
     * A ground point x_g sees the full slab when its ray crosses the slab's bottom and top within
     * [-half, half]: x_g in [-half - bottom tan, half - top tan]; its middle is shadowed, the point
     * under the slab no longer is. */
    const double zen = PI_ / 6, sx = sin(zen), sz = cos(zen), tn = tan(zen);
    const double moved = 0.5 * ((-half - bottom * tn) + (half - top * tn));
    CHECK(moved < -half, "the moved shadow (x %g) is beside the slab (x >= %g)", moved, -half);
    const double over_a = ground(CV_LIGHT_DIRECTIONAL, 0, 0, 1, 0, 0.0, 0.0) / unshadowed;
    const double over_b = ground(CV_LIGHT_DIRECTIONAL, 0, 0, 1, 0, moved, 0.0) / unshadowed;
    shade(CV_LIGHT_DIRECTIONAL, sx, 0, sz);
    const double sun_cos = 0.4 / PI_ * 3 * sz;
    const double tilt_a = ground(CV_LIGHT_DIRECTIONAL, sx, 0, sz, 0, 0.0, 0.0) / sun_cos;
    const double tilt_b = ground(CV_LIGHT_DIRECTIONAL, sx, 0, sz, 0, moved, 0.0) / sun_cos;
    /* lit: above 0.9 (the sweep diffuses the shadow's edge over a few voxels: 0.97 at x = 0) */
    CHECK(over_a < 0.5 && over_b > 0.9, "sun overhead: x = 0 shadowed (%g), x = %g lit (%g)", over_a, moved, over_b);
    CHECK(tilt_a > 0.9 && tilt_b < 0.5, "sun 30 degrees: x = 0 lit (%g), x = %g shadowed (%g)", tilt_a, moved, tilt_b);
    /* the slanted path through the slab is tau / cos(30) (measured 0.250187 for 0.250163; the
     * sweep is first order across rays: on a slab half as wide 0.282, its edges diffused) */
    CHECK(fabs(tilt_b / exp(-slab_tau() / sz) - 1) < 0.01, "sun 30 degrees: shadow %g, want exp(-tau / cos) = %g", tilt_b,
          exp(-slab_tau() / sz));

    /* point lights: above the slab it shadows the ground below, below the slab it does not */
    shade(CV_LIGHT_POINT, 0, 0, 0.9);
    const double p_under = ground(CV_LIGHT_POINT, 0, 0, 0.9, 0, 0.0, 0.0), p_free = 0.4 / PI_ * 7500 / (1.9 * 1.9);
    CHECK(fabs(p_under / p_free - want) < 0.05 * want, "point light above the slab: ground darker by %g, want %g",
          p_under / p_free, want);
    shade(CV_LIGHT_POINT, 0, 0, -0.3);
    const double p_below = ground(CV_LIGHT_POINT, 0, 0, -0.3, 0, 0.0, 0.0), p_below_free = 0.4 / PI_ * 7500 / (0.7 * 0.7);
    CHECK(fabs(p_below / p_below_free - 1) < 1e-6, "point light under the slab: the ground is unshadowed (%g)",
          p_below / p_below_free);

    /* the sky's term is not shadowed: under the slab, E cos T_g + pi A with A = 0.15 */
    shade(CV_LIGHT_DIRECTIONAL, 0, 0, 1);
    const double with_sky = ground(CV_LIGHT_DIRECTIONAL, 0, 0, 1, 0.15, 0.05, -0.03);
    const double sky_want = 0.4 / PI_ * (3 * (under / beside) + PI_ * 0.15);
    CHECK(fabs(with_sky / sky_want - 1) < 1e-6, "sun overhead, under the slab, with sky light: %g, want %g", with_sky, sky_want);

    free(rho);
    free(T);
    printf("ground_shadow: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
