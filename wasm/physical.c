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
#include "physical.h"

/* ---- work memory -------------------------------------------------------------------------- */

/* Point light, per sweep axis a with lateral axes b, c: two float slabs of G (none when n_a = 1:
 * the only slab's previous slab is outside the grid), for x 2 CV_BATCH gathered slabs, and for
 * slabs of at least CV_RECT_MIN_AREA voxels four int32 rectangle bounds per slab. Sun: two x-y
 * planes of G (one when nz = 1). The work is the most of these: at most 4 bytes per voxel plus
 * 16 bytes per slab of one axis. */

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
        cv_physical_sun(density, nx, ny, nz, L.xyz, sigma_t, h, transmittance, G0, G1, &E);
        return CV_OK;
    }

    cv_physical_point(density, nx, ny, nz, h, sigma_t, lx, ly, lz, transmittance, work, &E);
    return CV_OK;
}
