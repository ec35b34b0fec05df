/* Grid bookkeeping: voxel counts, density sanitising; and the error codes' names. */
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

const char *cv_error_name(int32_t code) {
    switch (code) {
    case CV_OK: return "CV_OK: no error";
    case CV_ERR_NULL: return "CV_ERR_NULL: a required buffer is missing";
    case CV_ERR_DIMS: return "CV_ERR_DIMS: a dimension is < 1 or the grid has more than 2^32 voxels";
    case CV_ERR_LIGHT: return "CV_ERR_LIGHT: the light position or direction is not finite, or the direction is zero";
    case CV_ERR_ORDER: return "CV_ERR_ORDER: unknown order";
    case CV_ERR_KIND: return "CV_ERR_KIND: unknown light kind";
    case CV_ERR_WORK: return "CV_ERR_WORK: work buffer too small";
    case CV_ERR_VIEW:
        return "CV_ERR_VIEW: a view value is not finite or out of range (eye = target, up parallel to the view, fov, "
               "slices, jitter, colours)";
    case CV_ERR_IMAGE: return "CV_ERR_IMAGE: width or height < 1, or more than 2^26 pixels";
    case CV_ERR_PARAM: return "CV_ERR_PARAM: a model parameter (sigma_t, step, ...) is not finite or out of range";
    case CV_ERR_SPACING:
        return "CV_ERR_SPACING: a voxel spacing is not finite and > 0, or two axes differ by more than 1e6";
    case CV_ERR_MEDIUM:
        return "CV_ERR_MEDIUM: a medium value is not finite or out of range (sigma_t, albedo, g, power, ms, octaves, "
               "a/b/c, ambient, occlusion)";
    default: return "unknown cloudview error code";
    }
}
