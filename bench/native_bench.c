/* Native side of `cloudview bench`: times one shading model on a raw float32 grid.
 *   native_bench FILE NX NY NZ MODEL KIND LX LY LZ ORDER SIGMA_T STEP_H REPEATS
 * MODEL: thesis | thesis-physical | physical | exact | floor (read density, write one value
 * per voxel: the memory-bandwidth floor). Prints one JSON object: {"ms": [...]}. */
#include "now_ms.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cloudview.h"

int main(int argc, char **argv) {
    if (argc != 14) {
        fprintf(stderr, "usage: native_bench FILE NX NY NZ MODEL KIND LX LY LZ ORDER SIGMA_T STEP_H REPEATS\n");
        return 2;
    }
    int nx = atoi(argv[2]), ny = atoi(argv[3]), nz = atoi(argv[4]);
    const char *model = argv[5];
    int kind = atoi(argv[6]);
    double lx = atof(argv[7]), ly = atof(argv[8]), lz = atof(argv[9]);
    int order = atoi(argv[10]);
    double sigma = atof(argv[11]), step = atof(argv[12]);
    int repeats = atoi(argv[13]);
    uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n || repeats < 1) { fprintf(stderr, "native_bench: bad dims or repeats\n"); return 2; }
    size_t wt = cv_thesis_work_bytes(nx, ny, nz), wp = cv_physical_work_bytes(nx, ny, nz);
    size_t work_bytes = wt > wp ? wt : wp;
    float *rho = malloc(4 * (size_t)n), *T = malloc(4 * (size_t)n), *I = malloc(4 * (size_t)n);
    void *work = malloc(work_bytes);
    uint8_t *bricks = malloc(cv_brick_count(nx, ny, nz));
    FILE *f = fopen(argv[1], "rb");
    if (!f || !rho || !T || !I || !work || !bricks || fread(rho, 4, n, f) != n) {
        fprintf(stderr, "native_bench: cannot read %u floats from %s\n", n, argv[1]);
        return 1;
    }
    fclose(f);
    cv_sanitize(rho, n, NULL, NULL);
    cv_build_bricks(rho, nx, ny, nz, bricks, NULL);
    printf("{\"ms\": [");
    for (int r = 0; r < repeats; r++) {
        double t0 = now_ms();
        int err = 0;
        if (!strcmp(model, "thesis"))
            err = cv_shade_thesis(rho, nx, ny, nz, NULL, kind, lx, ly, lz, order, T, I, work, work_bytes);
        else if (!strcmp(model, "thesis-physical"))
            err = cv_shade_thesis_physical(rho, nx, ny, nz, NULL, kind, lx, ly, lz, sigma, order, T, I, work, work_bytes);
        else if (!strcmp(model, "physical"))
            err = cv_shade_physical(rho, nx, ny, nz, NULL, kind, lx, ly, lz, sigma, T, work, work_bytes);
        else if (!strcmp(model, "exact"))
            err = cv_shade_exact(rho, nx, ny, nz, NULL, kind, lx, ly, lz, sigma, step, bricks, NULL, 0, T);
        else if (!strcmp(model, "floor"))
            err = cv_bandwidth_floor(rho, n, T);
        else { fprintf(stderr, "native_bench: unknown model %s\n", model); return 2; }
        double t1 = now_ms();
        if (err) { fprintf(stderr, "native_bench: %s error %d\n", model, err); return 1; }
        printf("%s%.4f", r ? ", " : "", t1 - t0);
    }
    printf("]}\n");
    return 0;
}
