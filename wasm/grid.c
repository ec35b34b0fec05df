/* Grid bookkeeping: voxel counts and density sanitising. */
#include "internal.h"

uint32_t cv_voxel_count(int32_t nx, int32_t ny, int32_t nz) {
    if (nx < 1 || ny < 1 || nz < 1) return 0;
    uint64_t n = (uint64_t)nx * (uint64_t)ny;
    if (n > UINT32_MAX) return 0;
    n *= (uint64_t)nz;
    if (n > UINT32_MAX) return 0;
    return (uint32_t)n;
}

int32_t cv_sanitize(float *density, uint32_t n, uint32_t *replaced, uint32_t *clamped) {
    if (!density && n) return CV_ERR_NULL;
    uint32_t nonfinite = 0, outside = 0;
    for (uint32_t i = 0; i < n; i++) {
        float v = density[i];
        float c = cv_clamp_density(v);
        if (c != v || v != v) {
            /* v - v is NaN for NaN and +-Inf, 0 for finite values. */
            if ((v - v) != 0.0f) nonfinite++;
            else outside++;
            density[i] = c;
        }
    }
    if (replaced) *replaced = nonfinite;
    if (clamped) *clamped = outside;
    return CV_OK;
}

int32_t cv_bandwidth_floor(const float *density, uint32_t n, float *out) {
    if (n && (!density || !out)) return CV_ERR_NULL;
    /* One read and one write per voxel: what any light model must at least cost. */
    for (uint32_t i = 0; i < n; i++) out[i] = 1.0f - 0.5f * density[i];
    return CV_OK;
}
