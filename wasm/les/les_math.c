/* exp, log, pow and sin/cos from IEEE basic operations only, so that the native and the wasm
 * builds of the LES agree bit for bit (libm's last bit differs between glibc and the wasm
 * libc). Accuracy: a few ulp over the ranges the model uses (checked in tests/c/test_les.c
 * against libm). */
#include <math.h>
#include <string.h>
#include "les_internal.h"

static double scale2(double x, int32_t k) { /* x 2^k for k in [-2044, 2046] */
    while (k > 1023) { x *= 8.98846567431158e307; k -= 1023; }   /* 2^1023 */
    while (k < -1022) { x *= 2.2250738585072014e-308; k += 1022; } /* 2^-1022 */
    const uint64_t bits = (uint64_t)(int64_t)(k + 1023) << 52;
    double f;
    memcpy(&f, &bits, sizeof f);
    return x * f;
}

double les_exp(double x) {
    if (x != x) return x;
    if (x > 709.78) return INFINITY;
    if (x < -745.2) return 0.0;
    static const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
    const double shift = 6755399441055744.0; /* 1.5 2^52: adding it rounds to an integer */
    const double kd = (x * 1.44269504088896338700 + shift) - shift;
    const double r = (x - kd * ln2_hi) - kd * ln2_lo; /* |r| <= 0.35 */
    /* Taylor to r^13 (error < 1e-17), coefficients 1/m! */
    static const double c[14] = { 1.0, 1.0, 0.5, 1.6666666666666666e-01, 4.1666666666666664e-02,
        8.3333333333333332e-03, 1.3888888888888889e-03, 1.9841269841269841e-04, 2.4801587301587302e-05,
        2.7557319223985893e-06, 2.7557319223985888e-07, 2.5052108385441720e-08, 2.0876756987868100e-09,
        1.6059043836821613e-10 };
    double p = c[13];
    for (int m = 12; m >= 0; m--) p = p * r + c[m];
    return scale2(p, (int32_t)kd);
}

double les_log(double x) {
    if (x != x || x < 0.0) return NAN;
    if (x == 0.0) return -INFINITY;
    if (x == INFINITY) return x;
    int32_t e = 0;
    if (x < 2.2250738585072014e-308) { x *= 18014398509481984.0; e = -54; } /* subnormal: 2^54 */
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    e += (int32_t)((bits >> 52) & 0x7ff) - 1023;
    bits = (bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull; /* m in [1, 2) */
    double m;
    memcpy(&m, &bits, sizeof m);
    if (m > 1.41421356237309504880) { m *= 0.5; e += 1; }
    /* log m = 2 atanh(f), f = (m - 1) / (m + 1), |f| <= 0.172 */
    const double f = (m - 1.0) / (m + 1.0), f2 = f * f;
    double s = 0.0;
    for (int n = 12; n >= 1; n--) s = f2 * (1.0 / (double)(2 * n + 1) + s);
    static const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
    return ((double)e * ln2_hi + (2.0 * f + 2.0 * f * s)) + (double)e * ln2_lo;
}

double les_pow(double x, double a) { return les_exp(a * les_log(x)); }

void les_sincos(double x, double *s, double *c) {
    const double two_pi = 6.28318530717958647693, pi = 3.14159265358979323846, half_pi = 1.57079632679489661923;
    x -= two_pi * ((x / two_pi + 6755399441055744.0) - 6755399441055744.0); /* [-pi, pi] */
    double sign_c = 1.0;
    if (x > half_pi) { x = pi - x; sign_c = -1.0; }
    else if (x < -half_pi) { x = -pi - x; sign_c = -1.0; }
    const double x2 = x * x;
    double ps = 1.0, pc = 1.0;
    for (int m = 12; m >= 1; m--) {
        ps = 1.0 - ps * x2 / (double)((2 * m) * (2 * m + 1));
        pc = 1.0 - pc * x2 / (double)((2 * m - 1) * (2 * m));
    }
    *s = x * ps;
    *c = sign_c * pc;
}
