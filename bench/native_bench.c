/* Native side of `cloudview bench`: times cv_shade_thesis on a raw float32 grid.
 *   native_bench FILE NX NY NZ KIND LX LY LZ ORDER REPEATS
 * Prints one JSON object: {"ms": [...], "peak_bytes": B, "sum_T": S}. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "cloudview.h"

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

int main(int argc, char **argv) {
    if (argc != 11) {
        fprintf(stderr, "usage: native_bench FILE NX NY NZ KIND LX LY LZ ORDER REPEATS\n");
        return 2;
    }
    int nx = atoi(argv[2]), ny = atoi(argv[3]), nz = atoi(argv[4]), kind = atoi(argv[5]);
    double lx = atof(argv[6]), ly = atof(argv[7]), lz = atof(argv[8]);
    int order = atoi(argv[9]), repeats = atoi(argv[10]);
    uint32_t n = cv_voxel_count(nx, ny, nz);
    size_t work_bytes = cv_thesis_work_bytes(nx, ny, nz);
    if (!n || !work_bytes || repeats < 1) { fprintf(stderr, "native_bench: bad dims or repeats\n"); return 2; }
    float *rho = malloc(4 * (size_t)n), *T = malloc(4 * (size_t)n), *I = malloc(4 * (size_t)n);
    void *work = malloc(work_bytes);
    FILE *f = fopen(argv[1], "rb");
    if (!f || !rho || !T || !I || !work || fread(rho, 4, n, f) != n) {
        fprintf(stderr, "native_bench: cannot read %u floats from %s\n", n, argv[1]);
        return 1;
    }
    fclose(f);
    cv_sanitize(rho, n, NULL, NULL);
    printf("{\"ms\": [");
    for (int r = 0; r < repeats; r++) {
        double t0 = now_ms();
        int err = cv_shade_thesis(rho, nx, ny, nz, kind, lx, ly, lz, order, T, I, work, work_bytes);
        double t1 = now_ms();
        if (err) { fprintf(stderr, "native_bench: error %d\n", err); return 1; }
        printf("%s%.4f", r ? ", " : "", t1 - t0);
    }
    double sum = 0;
    for (uint32_t q = 0; q < n; q++) sum += T[q];
    printf("], \"peak_bytes\": %zu, \"sum_T\": %.9g}\n", 12 * (size_t)n + work_bytes, sum);
    return 0;
}
