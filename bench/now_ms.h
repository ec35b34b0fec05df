/* The native benchmarks' clock: monotonic milliseconds. Include first (it asks for POSIX). */
#ifndef CLOUDVIEW_BENCH_NOW_MS_H
#define CLOUDVIEW_BENCH_NOW_MS_H
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 199309L
#endif
#include <time.h>

static inline double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}
#endif
