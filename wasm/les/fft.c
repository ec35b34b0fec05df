/* Complex FFT of any length 2^a 3^b 5^c (the horizontal sizes the pressure solver accepts):
 * recursive decimation in time by the smallest factor, twiddles from a table of the full
 * length. Batched: each of the n elements is a vector of `batch` contiguous complex values
 * transformed alike, so that the y transform of a level runs along memory rows (batch = nx)
 * and the x transform of one row is batch = 1. Out of place into scratch, then copied back. */
#include <string.h>
#include "les_internal.h"

int les_fft_size_ok(int32_t n) {
    if (n < 1) return 0;
    while (n % 2 == 0) n /= 2;
    while (n % 3 == 0) n /= 3;
    while (n % 5 == 0) n /= 5;
    return n == 1;
}

/* tw[2j], tw[2j+1] = cos, sin of 2 pi j / n */
void les_fft_twiddles(double *tw, int32_t n) {
    for (int32_t j = 0; j < n; j++) les_sincos(6.28318530717958647693 * (double)j / (double)n, &tw[2 * j + 1], &tw[2 * j]);
}

/* in: n elements at element stride istride (in vectors); out: n contiguous vectors of B */
static void fft_rec(const double *in, ptrdiff_t istride, double *out, int32_t n, size_t B, const double *tw,
                    int32_t twstep, int sign) {
    const size_t v = 2 * B; /* doubles per vector */
    if (n == 1) { memcpy(out, in, sizeof(double) * v); return; }
    const int32_t p = n % 2 == 0 ? 2 : n % 3 == 0 ? 3 : 5, m = n / p;
    for (int32_t r = 0; r < p; r++) fft_rec(in + (size_t)r * (size_t)istride * v, istride * p, out + (size_t)r * (size_t)m * v, m, B, tw, twstep * p, sign);
    if (p == 2) { /* the butterfly */
        for (int32_t k = 0; k < m; k++) {
            const double c = tw[2 * k * twstep], s = sign * tw[2 * k * twstep + 1];
            double *a = out + (size_t)k * v, *b = out + (size_t)(k + m) * v;
            for (size_t e = 0; e < v; e += 2) {
                const double br = b[e] * c - b[e + 1] * s, bi = b[e] * s + b[e + 1] * c;
                const double ar = a[e], ai = a[e + 1];
                a[e] = ar + br; a[e + 1] = ai + bi;
                b[e] = ar - br; b[e + 1] = ai - bi;
            }
        }
        return;
    }
    /* W_p^j, j < p: the p-th roots of unity from the table */
    double root[10];
    for (int32_t j = 0; j < p; j++) { root[2 * j] = tw[2 * j * m * twstep]; root[2 * j + 1] = sign * tw[2 * j * m * twstep + 1]; }
    for (int32_t k = 0; k < m; k++) {
        double tc[5], ts[5];
        for (int32_t r = 0; r < p; r++) { const int32_t j = r * k * twstep; tc[r] = tw[2 * j]; ts[r] = sign * tw[2 * j + 1]; }
        for (size_t e = 0; e < v; e += 2) {
            double y[10];
            /* twiddled sub-results t_r = W_n^(r k) Y_r[k]; r k twstep < n twstep, within the table */
            for (int32_t r = 0; r < p; r++) {
                const double *Y = out + (size_t)(k + r * m) * v + e;
                y[2 * r] = Y[0] * tc[r] - Y[1] * ts[r];
                y[2 * r + 1] = Y[0] * ts[r] + Y[1] * tc[r];
            }
            /* X[k + q m] = sum_r W_p^(r q) t_r */
            for (int32_t q = 0; q < p; q++) {
                double re = 0.0, im = 0.0;
                for (int32_t r = 0; r < p; r++) {
                    const int32_t j = (r * q) % p;
                    re += y[2 * r] * root[2 * j] - y[2 * r + 1] * root[2 * j + 1];
                    im += y[2 * r] * root[2 * j + 1] + y[2 * r + 1] * root[2 * j];
                }
                double *X = out + (size_t)(k + q * m) * v + e;
                X[0] = re; X[1] = im;
            }
        }
    }
}

/* data: n vectors of batch complex values, contiguous; scratch: 4 n batch doubles */
void les_fft(double *data, int32_t n, size_t batch, const double *tw, int sign, double *scratch) {
    const size_t len = 2 * (size_t)n * batch;
    double *a = scratch, *b = scratch + len;
    memcpy(a, data, sizeof(double) * len);
    fft_rec(a, 1, b, n, batch, tw, 1, sign);
    memcpy(data, b, sizeof(double) * len);
}
