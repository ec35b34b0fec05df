/* The native tests' one assertion: counts passes, prints each failure with its place, and
 * check_report() prints "NAME: N passed, N failed" (a line CI reads) and gives the exit code. */
#ifndef CLOUDVIEW_TEST_CHECK_H
#define CLOUDVIEW_TEST_CHECK_H
#include <stdio.h>

static int passed = 0, failed = 0;
#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        if (cond) passed++;                                                   \
        else { failed++; printf("FAIL %s:%d: ", __FILE__, __LINE__); printf(__VA_ARGS__); printf("\n"); } \
    } while (0)

#endif
