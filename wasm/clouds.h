/* Separate clouds in one field: connected components of the non-empty voxels, and each one's
 * tight box, voxel count and mass (the first step toward a scene of clouds, each with its own
 * box and texture, so that empty sky costs nothing). Exported from cloudview.wasm; see
 * wasm/clouds.c. */
#ifndef CLOUDVIEW_CLOUDS_H
#define CLOUDVIEW_CLOUDS_H

#include "cloudview.h"

/* Labels the clouds of density[nx ny nz] (x fastest): voxels with rho > threshold (rho =
 * clamp(v, 0, 1), NaN -> 0) joined through faces (connectivity 6) or also edges and corners
 * (26). labels[n] = 0 for empty voxels, else 1 .. count, numbered by each cloud's first voxel in
 * memory order (so the labelling is unique). No other memory is needed. Returns count, or
 * CV_ERR_NULL, CV_ERR_DIMS (no voxels, or 2^31 or more), CV_ERR_PARAM (connectivity not 6 or 26,
 * threshold not finite in [0, 1)). */
CV_API(cv_label_clouds)
int32_t cv_label_clouds(const float *density, int32_t nx, int32_t ny, int32_t nz, float threshold,
                        int32_t connectivity, uint32_t *labels);

/* For clouds 1 .. count of cv_label_clouds' labels: box6[6 (c - 1) ...] = i0, j0, k0, i1, j1, k1
 * (inclusive voxel bounds), voxels[c - 1] = its voxel count, mass[c - 1] = the sum of its rho.
 * Returns 0 or CV_ERR_NULL, CV_ERR_DIMS, CV_ERR_PARAM (a label above count). */
CV_API(cv_cloud_boxes)
int32_t cv_cloud_boxes(const uint32_t *labels, const float *density, int32_t nx, int32_t ny, int32_t nz,
                       int32_t count, int32_t *box6, uint32_t *voxels, double *mass);

#endif
