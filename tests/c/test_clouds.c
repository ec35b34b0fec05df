/* Separate clouds (wasm/clouds.c): connected components against a breadth-first flood fill on
 * random grids (6 and 26 connectivity, thresholds), hand-made cases (touching at a corner or an
 * edge, NaN, a grid of one voxel), the boxes, counts and masses against a direct computation,
 * and the errors. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "check.h"
#include "clouds.h"

/* The reference: flood fill from each unlabelled non-empty voxel in memory order. */
static int32_t flood(const float *d, int nx, int ny, int nz, float thr, int conn, uint32_t *lab) {
    const int n = nx * ny * nz;
    int *queue = malloc(sizeof(int) * (size_t)n);
    memset(lab, 0, sizeof(uint32_t) * (size_t)n);
    int32_t count = 0;
    for (int s = 0; s < n; s++) {
        float r = d[s] != d[s] ? 0.0f : d[s] < 0 ? 0.0f : d[s] > 1 ? 1.0f : d[s];
        if (!(r > thr) || lab[s]) continue;
        count++;
        int head = 0, tail = 0;
        queue[tail++] = s;
        lab[s] = (uint32_t)count;
        while (head < tail) {
            const int v = queue[head++], i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
            for (int dk = -1; dk <= 1; dk++)
                for (int dj = -1; dj <= 1; dj++)
                    for (int di = -1; di <= 1; di++) {
                        const int m = (di != 0) + (dj != 0) + (dk != 0);
                        if (m == 0 || (conn == 6 && m != 1)) continue;
                        const int a = i + di, b = j + dj, c = k + dk;
                        if (a < 0 || a >= nx || b < 0 || b >= ny || c < 0 || c >= nz) continue;
                        const int u = a + nx * (b + ny * c);
                        float q = d[u] != d[u] ? 0.0f : d[u] < 0 ? 0.0f : d[u] > 1 ? 1.0f : d[u];
                        if (q > thr && !lab[u]) { lab[u] = (uint32_t)count; queue[tail++] = u; }
                    }
        }
    }
    free(queue);
    return count;
}

static void test_random(void) {
    uint64_t st = 12345;
    for (int t = 0; t < 60; t++) {
        const int nx = 3 + t % 17, ny = 2 + (t * 7) % 13, nz = 1 + (t * 5) % 11, n = nx * ny * nz;
        float *d = malloc(sizeof(float) * (size_t)n);
        uint32_t *a = malloc(sizeof(uint32_t) * (size_t)n), *b = malloc(sizeof(uint32_t) * (size_t)n);
        const double fill = 0.2 + 0.05 * (t % 10);
        for (int i = 0; i < n; i++) {
            st = st * 6364136223846793005ull + 1442695040888963407ull;
            const double u = (double)(st >> 11) / 9007199254740992.0;
            d[i] = u < fill ? (float)(u / fill) : (t % 3 == 0 && u > 0.98 ? NAN : -0.5f);
        }
        const int conn = t % 2 ? 26 : 6;
        const float thr = t % 4 == 0 ? 0.3f : 0.0f;
        const int32_t ca = cv_label_clouds(d, nx, ny, nz, thr, conn, a), cb = flood(d, nx, ny, nz, thr, conn, b);
        CHECK(ca == cb, "grid %dx%dx%d conn %d: %d clouds vs flood fill %d", nx, ny, nz, conn, ca, cb);
        CHECK(memcmp(a, b, sizeof(uint32_t) * (size_t)n) == 0, "grid %dx%dx%d conn %d: same labels as the flood fill", nx, ny, nz, conn);
        /* boxes, counts and masses against a direct pass */
        int32_t *box = malloc(sizeof(int32_t) * 6 * (size_t)(ca + 1));
        uint32_t *vox = malloc(sizeof(uint32_t) * (size_t)(ca + 1));
        double *mass = malloc(sizeof(double) * (size_t)(ca + 1));
        CHECK(cv_cloud_boxes(a, d, nx, ny, nz, ca, box, vox, mass) == CV_OK, "boxes");
        uint32_t total = 0;
        int ok = 1;
        for (int v = 0; v < n; v++) {
            if (!a[v]) continue;
            const int c = (int)a[v] - 1, i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
            total++;
            if (i < box[6 * c] || i > box[6 * c + 3] || j < box[6 * c + 1] || j > box[6 * c + 4] || k < box[6 * c + 2] || k > box[6 * c + 5]) ok = 0;
        }
        uint32_t sum = 0;
        double msum = 0.0, mref = 0.0;
        for (int c = 0; c < ca; c++) { sum += vox[c]; msum += mass[c]; }
        for (int v = 0; v < n; v++) if (a[v]) mref += d[v] > 1 ? 1.0 : d[v];
        CHECK(ok && sum == total && fabs(msum - mref) < 1e-9 * (1 + mref), "boxes hold their voxels; counts %u/%u; mass %g/%g", sum, total, msum, mref);
        free(d); free(a); free(b); free(box); free(vox); free(mass);
    }
}

static void test_cases(void) {
    /* two voxels touching at a corner: one cloud with 26, two with 6 */
    float d[8] = { 1, 0, 0, 0, 0, 0, 0, 1 };
    uint32_t l[8];
    CHECK(cv_label_clouds(d, 2, 2, 2, 0.0f, 6, l) == 2 && l[0] == 1 && l[7] == 2, "corner, 6-connected: two clouds");
    CHECK(cv_label_clouds(d, 2, 2, 2, 0.0f, 26, l) == 1 && l[0] == 1 && l[7] == 1, "corner, 26-connected: one cloud");
    /* a U shape: joined late (the second arm's root is merged into the first's) */
    float u[9] = { 1, 0, 1,
                   1, 0, 1,
                   1, 1, 1 };
    uint32_t lu[9];
    CHECK(cv_label_clouds(u, 3, 3, 1, 0.0f, 6, lu) == 1 && lu[2] == 1 && lu[0] == 1, "a U is one cloud");
    float e[4] = { 0, NAN, -1, 0 };
    uint32_t le[4];
    CHECK(cv_label_clouds(e, 4, 1, 1, 0.0f, 6, le) == 0 && le[1] == 0, "NaN and negatives are empty");
    float one = 0.5f;
    uint32_t lo;
    CHECK(cv_label_clouds(&one, 1, 1, 1, 0.0f, 26, &lo) == 1 && lo == 1, "one voxel");
    CHECK(cv_label_clouds(&one, 1, 1, 1, 0.5f, 26, &lo) == 0, "threshold is strict");
    CHECK(cv_label_clouds(NULL, 1, 1, 1, 0.0f, 6, &lo) == CV_ERR_NULL, "null");
    CHECK(cv_label_clouds(&one, 0, 1, 1, 0.0f, 6, &lo) == CV_ERR_DIMS, "dims");
    CHECK(cv_label_clouds(&one, 1, 1, 1, 0.0f, 18, &lo) == CV_ERR_PARAM, "connectivity 18");
    CHECK(cv_label_clouds(&one, 1, 1, 1, NAN, 6, &lo) == CV_ERR_PARAM, "NaN threshold");
    int32_t box[6];
    uint32_t vox;
    double mass;
    lo = 2;
    CHECK(cv_cloud_boxes(&lo, &one, 1, 1, 1, 1, box, &vox, &mass) == CV_ERR_PARAM, "a label above count");
}

int main(void) {
    test_random();
    test_cases();
    printf("clouds: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
