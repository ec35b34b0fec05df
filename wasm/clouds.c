/* Connected clouds (see clouds.h): union-find in the labels array itself. Pass 1 visits voxels
 * in memory order and joins each non-empty voxel with its already visited non-empty neighbours
 * (3 of the 6 face neighbours, or 13 of the 26); a parent is always an earlier voxel (the root
 * of a set is its first voxel), stored as index + 1 (0: empty). Pass 2, again in memory order,
 * gives each root the next label and every other voxel its parent's (already final) label,
 * marked by the top bit until the end. */
#include <math.h>
#include "clouds.h"
#include "internal.h"

#define FINAL 0x80000000u

static uint32_t find_root(uint32_t *p, uint32_t i) {
    while (p[i] - 1 != i) {
        const uint32_t up = p[i] - 1;
        p[i] = p[up]; /* path halving: point at the grandparent */
        i = up;
    }
    return i;
}

static void join(uint32_t *p, uint32_t a, uint32_t b) {
    const uint32_t ra = find_root(p, a), rb = find_root(p, b);
    if (ra < rb) p[rb] = ra + 1;
    else if (rb < ra) p[ra] = rb + 1;
}

int32_t cv_label_clouds(const float *density, int32_t nx, int32_t ny, int32_t nz, float threshold,
                        int32_t connectivity, uint32_t *labels) {
    if (!density || !labels) return CV_ERR_NULL;
    const uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n || n >= FINAL) return CV_ERR_DIMS;
    if ((connectivity != 6 && connectivity != 26) || !(threshold >= 0.0f && threshold < 1.0f)) return CV_ERR_PARAM;
    const uint32_t sx = 1, sy = (uint32_t)nx, sz = (uint32_t)nx * (uint32_t)ny;
    for (int32_t k = 0; k < nz; k++)
        for (int32_t j = 0; j < ny; j++)
            for (int32_t i = 0; i < nx; i++) {
                const uint32_t v = (uint32_t)i * sx + (uint32_t)j * sy + (uint32_t)k * sz;
                if (!(cv_clamp_density(density[v]) > threshold)) { labels[v] = 0; continue; }
                labels[v] = v + 1;
                /* the earlier neighbours: offsets (di, dj, dk) before (0, 0, 0) in memory order */
                for (int32_t dk = -1; dk <= 0; dk++)
                    for (int32_t dj = -1; dj <= 1; dj++)
                        for (int32_t di = -1; di <= 1; di++) {
                            if (dk == 0 && (dj > 0 || (dj == 0 && di >= 0))) continue;
                            if (connectivity == 6 && (di != 0) + (dj != 0) + (dk != 0) != 1) continue;
                            const int32_t a = i + di, b = j + dj, c = k + dk;
                            if (a < 0 || a >= nx || b < 0 || b >= ny || c < 0) continue;
                            const uint32_t u = (uint32_t)a * sx + (uint32_t)b * sy + (uint32_t)c * sz;
                            if (labels[u]) join(labels, v, u);
                        }
            }
    uint32_t count = 0;
    for (uint32_t v = 0; v < n; v++) {
        if (!labels[v]) continue;
        const uint32_t parent = labels[v] - 1;
        labels[v] = parent == v ? FINAL | ++count : labels[parent]; /* parent < v: already final */
    }
    for (uint32_t v = 0; v < n; v++) labels[v] &= ~FINAL;
    return (int32_t)count;
}

int32_t cv_cloud_boxes(const uint32_t *labels, const float *density, int32_t nx, int32_t ny, int32_t nz,
                       int32_t count, int32_t *box6, uint32_t *voxels, double *mass) {
    if (!labels || !density || !box6 || !voxels || !mass) return CV_ERR_NULL;
    if (!cv_voxel_count(nx, ny, nz)) return CV_ERR_DIMS;
    if (count < 0) return CV_ERR_PARAM;
    for (int32_t c = 0; c < count; c++) {
        box6[6 * c] = nx; box6[6 * c + 1] = ny; box6[6 * c + 2] = nz;
        box6[6 * c + 3] = -1; box6[6 * c + 4] = -1; box6[6 * c + 5] = -1;
        voxels[c] = 0;
        mass[c] = 0.0;
    }
    uint32_t v = 0;
    for (int32_t k = 0; k < nz; k++)
        for (int32_t j = 0; j < ny; j++)
            for (int32_t i = 0; i < nx; i++, v++) {
                const uint32_t l = labels[v];
                if (!l) continue;
                if (l > (uint32_t)count) return CV_ERR_PARAM;
                int32_t *b = box6 + 6 * (l - 1);
                if (i < b[0]) b[0] = i;
                if (j < b[1]) b[1] = j;
                if (k < b[2]) b[2] = k;
                if (i > b[3]) b[3] = i;
                if (j > b[4]) b[4] = j;
                if (k > b[5]) b[5] = k;
                voxels[l - 1]++;
                mass[l - 1] += (double)cv_clamp_density(density[v]);
            }
    return CV_OK;
}
