/* Native side of the LES benchmark and of the wasm-vs-native determinism test:
 *   les_native CASE NX NY NZ SEED STEPS
 * CASE is 0 bomex, 1 thermal, 2 bubble, 3 dry (wasm/les/les.h). Runs STEPS steps and prints one
 * JSON object: {"hash": "<hex>", "ms": [per step], "time_s": T, "steps": N}. */
#include "now_ms.h"
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include "les/les.h"

int main(int argc, char **argv) {
    if (argc != 7) {
        fprintf(stderr, "usage: les_native CASE NX NY NZ SEED STEPS\n");
        return 2;
    }
    const int c = atoi(argv[1]), nx = atoi(argv[2]), ny = atoi(argv[3]), nz = atoi(argv[4]), steps = atoi(argv[6]);
    const uint32_t seed = (uint32_t)strtoul(argv[5], NULL, 10);
    const size_t bytes = cv_les_state_bytes(nx, ny, nz);
    void *m = bytes ? malloc(bytes) : NULL;
    int rc = m ? cv_les_init(m, bytes, c, nx, ny, nz, seed) : CV_LES_ERR_SIZE;
    if (rc) { fprintf(stderr, "les_native: %s\n", cv_les_error_name(rc)); return 1; }
    double *ms = malloc(sizeof(double) * (size_t)(steps > 0 ? steps : 1));
    for (int n = 0; n < steps; n++) {
        const double t0 = now_ms();
        rc = cv_les_step(m, 1e9);
        ms[n] = now_ms() - t0;
        if (rc) { fprintf(stderr, "les_native: step %d: %s\n", n + 1, cv_les_error_name(rc)); return 1; }
    }
    printf("{\"hash\": \"%016" PRIx64 "\", \"time_s\": %.17g, \"steps\": %d, \"ms\": [", cv_les_hash(m), cv_les_time(m), steps);
    for (int n = 0; n < steps; n++) printf("%s%.4f", n ? ", " : "", ms[n]);
    printf("]}\n");
    free(ms);
    free(m);
    return 0;
}
