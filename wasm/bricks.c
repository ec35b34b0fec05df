/* Empty-space bricks: a coarse occupancy grid of CV_BRICK^3 voxel blocks (see cloudview.h).
 *
 * Brick b = bx + bnx * (by + bny * bz) covers voxels [8 bx, 8 bx + 7] x ... (clipped to the
 * grid). It is marked non-empty when any voxel inside it or within one voxel of it (26-
 * neighbourhood, the reach of the trilinear filter between voxel centres) has rho > 0, rho =
 * clamp(v, 0, 1) with NaN -> 0. So a trilinear sample taken anywhere in an unmarked brick's
 * region (clamp-to-edge included) is exactly 0, which is what lets the exact model skip it.
 */
#include "internal.h"

uint32_t cv_brick_count(int32_t nx, int32_t ny, int32_t nz) {
    if (!cv_voxel_count(nx, ny, nz)) return 0;
    /* (n + 7) / 8 without overflow at n = INT32_MAX; the product is at most nx * ny * nz. */
    const uint32_t bx = (uint32_t)nx / CV_BRICK + ((uint32_t)nx % CV_BRICK != 0);
    const uint32_t by = (uint32_t)ny / CV_BRICK + ((uint32_t)ny % CV_BRICK != 0);
    const uint32_t bz = (uint32_t)nz / CV_BRICK + ((uint32_t)nz % CV_BRICK != 0);
    return bx * by * bz;
}

/* The bricks holding voxel coordinates a - 1 .. a + 1 (clipped to [0, n)): first and last. */
static inline void brick_span(int32_t a, int32_t n, int32_t *b0, int32_t *b1) {
    *b0 = (a > 0 ? a - 1 : 0) / CV_BRICK;
    *b1 = (a < n - 1 ? a + 1 : n - 1) / CV_BRICK;
}

int32_t cv_build_bricks(const float *density, int32_t nx, int32_t ny, int32_t nz,
                        uint8_t *bricks, int32_t *bbox6) {
    if (!density || !bricks) return CV_ERR_NULL;
    const uint32_t nb = cv_brick_count(nx, ny, nz);
    if (!nb) return CV_ERR_DIMS;
    const int32_t bnx = (int32_t)(((uint32_t)nx + CV_BRICK - 1) / CV_BRICK);
    const int32_t bny = (int32_t)(((uint32_t)ny + CV_BRICK - 1) / CV_BRICK);
    for (uint32_t b = 0; b < nb; b++) bricks[b] = 0;
    int32_t lo[3] = {nx, ny, nz}, hi[3] = {-1, -1, -1};
    const float *p = density;
    for (int32_t k = 0; k < nz; k++) {
        int32_t bz0, bz1;
        brick_span(k, nz, &bz0, &bz1);
        for (int32_t j = 0; j < ny; j++, p += nx) {
            int32_t by0, by1;
            brick_span(j, ny, &by0, &by1);
            for (int32_t i = 0; i < nx; i++) {
                if (!(cv_clamp_density(p[i]) > 0.0f)) continue;
                if (i < lo[0]) lo[0] = i;
                if (i > hi[0]) hi[0] = i;
                if (j < lo[1]) lo[1] = j;
                if (j > hi[1]) hi[1] = j;
                if (k < lo[2]) lo[2] = k;
                if (k > hi[2]) hi[2] = k;
                int32_t bx0, bx1;
                brick_span(i, nx, &bx0, &bx1);
                for (int32_t bz = bz0; bz <= bz1; bz++)
                    for (int32_t by = by0; by <= by1; by++)
                        for (int32_t bx = bx0; bx <= bx1; bx++)
                            bricks[(uint32_t)bx + (uint32_t)bnx * ((uint32_t)by + (uint32_t)bny * (uint32_t)bz)] = 1;
            }
        }
    }
    if (bbox6) {
        const int empty = hi[0] < 0;
        for (int a = 0; a < 3; a++) {
            bbox6[a] = empty ? -1 : lo[a];
            bbox6[3 + a] = empty ? -1 : hi[a];
        }
    }
    return CV_OK;
}
