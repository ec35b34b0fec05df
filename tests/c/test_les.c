/* The large-eddy simulation (wasm/les/): its own maths against libm, the FFT against a direct
 * DFT, the saturation adjustment against a bisection of the Clausius-Clapeyron balance, the
 * projection's divergence, conservation, long-run stability, a dry run, the warm bubble's rise
 * and cloud base against the lifting condensation level, determinism, errors, and a reduced
 * BOMEX against loose bounds from Siebesma et al. 2003. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "check.h"
#include "les/les_internal.h"

static void *new_state(int32_t c, int32_t nx, int32_t ny, int32_t nz, uint32_t seed) {
    const size_t b = cv_les_state_bytes(nx, ny, nz);
    void *m = aligned_alloc(8, (b + 7) / 8 * 8);
    const int32_t rc = cv_les_init(m, b, c, nx, ny, nz, seed);
    CHECK(rc == 0, "init case %d %dx%dx%d: %s", c, nx, ny, nz, cv_les_error_name(rc));
    return m;
}

static double rel(double a, double b) { return fabs(a - b) / (fabs(b) > 1e-300 ? fabs(b) : 1.0); }

static void test_math(void) {
    double worst = 0.0;
    for (double x = -700.0; x <= 700.0; x += 0.731) worst = fmax(worst, rel(les_exp(x), exp(x)));
    for (double x = -1.0; x <= 1.0; x += 0.00131) worst = fmax(worst, rel(les_exp(x), exp(x)));
    CHECK(worst < 4e-16 * 4, "les_exp: worst relative error %.3g", worst);
    worst = 0.0;
    for (double x = 1e-300; x < 1e300; x *= 1.7) worst = fmax(worst, fabs(les_log(x) - log(x)) / fmax(1.0, fabs(log(x))));
    for (double x = 0.5; x < 2.0; x += 0.000731) worst = fmax(worst, fabs(les_log(x) - log(x)));
    CHECK(worst < 1e-15, "les_log: worst error %.3g", worst);
    worst = 0.0;
    for (double x = 0.3; x < 1.1; x += 0.001) worst = fmax(worst, rel(les_pow(x, 0.2857), pow(x, 0.2857)));
    CHECK(worst < 1e-15, "les_pow: worst relative error %.3g", worst);
    worst = 0.0;
    for (double x = -20.0; x <= 20.0; x += 0.00917) {
        double s, c;
        les_sincos(x, &s, &c);
        worst = fmax(worst, fmax(fabs(s - sin(x)), fabs(c - cos(x))));
    }
    CHECK(worst < 1e-14, "les_sincos: worst error %.3g", worst);
    CHECK(les_exp(-800.0) == 0.0 && isinf(les_exp(800.0)) && isnan(les_log(-1.0)) && les_log(0.0) == -INFINITY, "exp/log edges");
}

static void test_fft(void) {
    static const int32_t sizes[] = { 1, 2, 3, 5, 8, 12, 30, 45, 64, 100 };
    for (size_t t = 0; t < sizeof sizes / sizeof sizes[0]; t++) {
        const int32_t n = sizes[t];
        const size_t B = 3;
        double *x = malloc(sizeof(double) * 2 * n * B), *ref = malloc(sizeof(double) * 2 * n * B);
        double *tw = malloc(sizeof(double) * 2 * n), *scratch = malloc(sizeof(double) * 4 * n * B);
        uint64_t st = 7;
        for (size_t i = 0; i < 2 * (size_t)n * B; i++) x[i] = les_rand_sym(&st);
        for (int sign = -1; sign <= 1; sign += 2) {
            /* direct DFT with libm's sin and cos: X_k = sum_j x_j e^(sign 2 pi i j k / n) */
            for (int32_t k = 0; k < n; k++)
                for (size_t b = 0; b < B; b++) {
                    double re = 0.0, im = 0.0;
                    for (int32_t j = 0; j < n; j++) {
                        const double a = sign * 6.283185307179586 * (double)((int64_t)j * k % n) / n;
                        const double xr = x[2 * (j * B + b)], xi = x[2 * (j * B + b) + 1];
                        re += xr * cos(a) - xi * sin(a);
                        im += xr * sin(a) + xi * cos(a);
                    }
                    ref[2 * (k * B + b)] = re;
                    ref[2 * (k * B + b) + 1] = im;
                }
            double *y = malloc(sizeof(double) * 2 * n * B);
            memcpy(y, x, sizeof(double) * 2 * n * B);
            les_fft_twiddles(tw, n);
            les_fft(y, n, B, tw, sign, scratch);
            double err = 0.0;
            for (size_t i = 0; i < 2 * (size_t)n * B; i++) err = fmax(err, fabs(y[i] - ref[i]));
            CHECK(err < 1e-12 * n, "fft n=%d sign=%d: max error %.3g", n, sign, err);
            free(y);
        }
        CHECK(les_fft_size_ok(n), "size %d accepted", n);
        free(x); free(ref); free(tw); free(scratch);
    }
    CHECK(!les_fft_size_ok(7) && !les_fft_size_ok(14) && !les_fft_size_ok(0), "sizes with a factor 7 or none refused");
}

/* The balance T = exner thl + L/cp (qt - qsat(p, T)) solved by bisection, with libm's exp in
 * the Clausius-Clapeyron vapour pressure (es(T) = 611.2 exp(L/Rv (1/273.15 - 1/T))). */
static double ref_qsat(double p, double T) {
    const double es = 611.2 * exp(LES_LV / LES_RV * (1.0 / 273.15 - 1.0 / T));
    return LES_EP * es / (p - (1.0 - LES_EP) * es);
}
static double ref_ql(double thl, double qt, double p, double exner) {
    const double tl = exner * thl;
    if (qt <= ref_qsat(p, tl)) return 0.0;
    double lo = tl, hi = tl + LES_LV / LES_CP * (qt - ref_qsat(p, tl)); /* f(lo) < 0 < f(hi): qsat grows with T */
    for (int it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi);
        const double f = mid - tl - LES_LV / LES_CP * (qt - ref_qsat(p, mid));
        if (f > 0.0) hi = mid; else lo = mid;
    }
    return qt - ref_qsat(p, 0.5 * (lo + hi));
}

static void test_saturation(void) {
    double worst = 0.0;
    int cloudy = 0;
    for (double T = 230.0; T <= 310.0; T += 2.5)
        for (double p = 50000.0; p <= 105000.0; p += 5000.0)
            for (double f = 0.5; f <= 1.5; f += 0.125) {
                const double exner = pow(p / LES_P00, LES_RD / LES_CP);
                const double qt = f * ref_qsat(p, T), thl = T / exner;
                const double ql = les_sat_adjust(thl, qt, p, exner), want = ref_ql(thl, qt, p, exner);
                worst = fmax(worst, fabs(ql - want));
                if (want > 0.0) cloudy++;
                if (f < 1.0) CHECK(ql == 0.0, "no cloud when unsaturated: T %g p %g f %g ql %g", T, p, f, ql);
            }
    CHECK(worst < 1e-10, "saturation adjustment vs bisection: worst |ql error| %.3g kg/kg", worst);
    CHECK(cloudy > 100, "saturated cases checked: %d", cloudy);
    printf("saturation adjustment: %d saturated cases, worst |ql - bisection| %.2e kg/kg\n", cloudy, worst);
}

static void test_projection_and_stability(void) {
    void *m = new_state(CV_LES_CASE_THERMAL, 16, 16, 24, 3);
    double st[CV_LES_STATS + 4 * 24], div = 0.0;
    for (int n = 0; n < 60; n++) {
        CHECK(cv_les_step(m, 1e9) == 0, "thermal step %d", n);
        cv_les_stats(m, st);
        div = fmax(div, st[10]);
    }
    /* the tolerance: rounding of div(rho u) for |u| ~ 10 m/s over 50 m cells is ~1e-16 1/s */
    CHECK(div < 1e-12, "max |div u| after projection %.3g 1/s", div);
    printf("projection: max |div u| over 60 thermal steps %.2e 1/s\n", div);
    free(m);
    /* 10,000 steps of a small thermal: finite and bounded */
    m = new_state(CV_LES_CASE_THERMAL, 8, 8, 16, 1);
    int ok = 1;
    double wmax = 0.0, thl_lo = 1e9, thl_hi = -1e9;
    float *thl = malloc(sizeof(float) * 8 * 8 * 16);
    for (int n = 0; n < 10000 && ok; n++) {
        ok = cv_les_step(m, 1e9) == 0;
        if (n % 500 == 499) {
            cv_les_stats(m, st);
            wmax = fmax(wmax, st[7]);
            cv_les_field(m, 0, thl);
            for (int i = 0; i < 8 * 8 * 16; i++) { thl_lo = fmin(thl_lo, thl[i]); thl_hi = fmax(thl_hi, thl[i]); }
        }
    }
    CHECK(ok, "10,000 steps ran (stopped at %d: %s)", cv_les_steps(m), cv_les_error_name(ok ? 0 : -5));
    CHECK(wmax < 30.0 && thl_lo > 290.0 && thl_hi < 330.0, "bounded: max |w| %.2f m/s, thl in [%.2f, %.2f] K", wmax, thl_lo, thl_hi);
    printf("10,000 steps (%.0f s simulated): max |w| %.2f m/s, thl in [%.2f, %.2f] K\n", cv_les_time(m), wmax, thl_lo, thl_hi);
    free(thl);
    free(m);
}

/* Without sources (the bubble: no surface fluxes, no forcing, no sponge) the domain totals of
 * rho qt and rho thl change only by rounding. */
static void test_conservation(void) {
    void *m = new_state(CV_LES_CASE_BUBBLE, 16, 16, 20, 1);
    double st[CV_LES_STATS + 4 * 20];
    cv_les_stats(m, st);
    const double water0 = st[8], heat0 = st[9];
    for (int n = 0; n < 200; n++) cv_les_step(m, 1e9);
    cv_les_stats(m, st);
    const double dw = rel(st[8], water0), dh = rel(st[9], heat0);
    CHECK(dw < 1e-12 && dh < 1e-12, "conservation over 200 steps: water %.3g, thl %.3g (relative)", dw, dh);
    CHECK(st[6] > 0.0 || st[7] > 0.5, "the bubble moved (w max %.2f)", st[7]);
    printf("conservation over 200 bubble steps: total water %.1e, total thl %.1e (relative change)\n", dw, dh);
    free(m);
}

static void test_dry(void) {
    void *m = new_state(CV_LES_CASE_DRY, 16, 16, 24, 1);
    double st[CV_LES_STATS + 4 * 24];
    double qlmax = 0.0, wmax = 0.0;
    while (cv_les_time(m) < 1800.0) {
        CHECK(cv_les_step(m, 1e9) == 0, "dry step");
        cv_les_stats(m, st);
        qlmax = fmax(qlmax, st[6]);
        wmax = fmax(wmax, st[7]);
    }
    CHECK(qlmax == 0.0, "a dry run forms no cloud (ql max %.3g)", qlmax);
    CHECK(wmax > 1.0, "while its thermal rises (w max %.2f m/s)", wmax);
}

/* Lifting condensation level of air (thl, qt) in the reference state: where qsat at the
 * parcel's clear-air temperature falls to qt (bisection on the height, p and exner linear
 * between the cell centres). */
static double lcl(const les_state *s, double thl, double qt) {
    const int32_t nz = s->g.nz;
    double lo = s->pr.z[0], hi = s->pr.z[nz - 1];
    for (int it = 0; it < 100; it++) {
        const double z = 0.5 * (lo + hi);
        const double f = (z - s->pr.z[0]) / s->g.dz;
        int32_t k = (int32_t)f;
        if (k > nz - 2) k = nz - 2;
        const double t = f - k;
        const double p = s->pr.p[k] + t * (s->pr.p[k + 1] - s->pr.p[k]);
        const double ex = s->pr.exner[k] + t * (s->pr.exner[k + 1] - s->pr.exner[k]);
        if (ref_qsat(p, ex * thl) > qt) lo = z; else hi = z;
    }
    return 0.5 * (lo + hi);
}

static void test_bubble(void) {
    void *m = new_state(CV_LES_CASE_BUBBLE, 32, 32, 40, 1);
    les_state *s = (les_state *)m;
    /* the bubble's core air: the warmest cell */
    double thl_b = 0.0, qt_b = 0.0;
    for (int32_t k = 0; k < s->g.nz; k++)
        for (int32_t j = 0; j < s->g.ny; j++)
            for (int32_t i = 0; i < s->g.nx; i++) {
                const size_t n = les_ix(&s->g, i, j, k);
                if (s->thl[n] > thl_b) { thl_b = s->thl[n]; qt_b = s->qt[n]; }
            }
    const double z_lcl = lcl(s, thl_b, qt_b);
    double last = -1.0, base = NAN;
    int rising = 1;
    double st[CV_LES_STATS + 4 * 40];
    while (cv_les_time(m) < 900.0 && base != base) {
        CHECK(cv_les_step(m, 1e9) == 0, "bubble step");
        /* centroid of the positive thl anomaly */
        double wsum = 0.0, zsum = 0.0;
        for (int32_t k = 0; k < s->g.nz; k++)
            for (int32_t j = 0; j < s->g.ny; j++)
                for (int32_t i = 0; i < s->g.nx; i++) {
                    const double a = s->thl[les_ix(&s->g, i, j, k)] - 300.0;
                    if (a > 0.0) { wsum += a; zsum += a * s->pr.z[k]; }
                }
        const double zc = zsum / wsum;
        if (cv_les_steps(m) % 5 == 0) {
            if (zc <= last) rising = 0;
            last = zc;
        }
        cv_les_stats(m, st);
        base = st[0];
    }
    CHECK(rising, "the bubble's centroid rises");
    CHECK(base == base && fabs(base - z_lcl) <= s->g.dz, "cloud base %.0f m vs LCL %.0f m (dz %.0f m)", base, z_lcl, s->g.dz);
    printf("bubble: cloud base %.0f m after %.0f s; lifting condensation level of its core air %.0f m (dz %.0f m)\n",
           base, cv_les_time(m), z_lcl, s->g.dz);
    free(m);
}

static void test_determinism_and_errors(void) {
    void *a = new_state(CV_LES_CASE_THERMAL, 16, 16, 24, 5), *b = new_state(CV_LES_CASE_THERMAL, 16, 16, 24, 5);
    void *c = new_state(CV_LES_CASE_THERMAL, 16, 16, 24, 6);
    for (int n = 0; n < 40; n++) { cv_les_step(a, 1e9); cv_les_step(b, 1e9); cv_les_step(c, 1e9); }
    CHECK(cv_les_hash(a) == cv_les_hash(b), "same seed: same fields");
    CHECK(cv_les_hash(a) != cv_les_hash(c), "another seed: other fields");
    free(a); free(b); free(c);

    CHECK(cv_les_state_bytes(7, 16, 16) == 0 && cv_les_state_bytes(16, 16, 3) == 0 && cv_les_state_bytes(2048, 16, 16) == 0, "sizes refused");
    const size_t need = cv_les_state_bytes(16, 16, 16);
    void *m = aligned_alloc(8, need + 8);
    CHECK(cv_les_init(m, need - 8, 0, 16, 16, 16, 1) == CV_LES_ERR_MEMORY, "too little memory");
    CHECK(cv_les_init((char *)m + 4, need, 0, 16, 16, 16, 1) == CV_LES_ERR_MEMORY, "misaligned memory");
    CHECK(cv_les_init(m, need, 9, 16, 16, 16, 1) == CV_LES_ERR_CASE, "unknown case");
    CHECK(cv_les_step(m, 1.0) == CV_LES_ERR_STATE, "a failed init leaves no state");
    CHECK(cv_les_init(m, need, CV_LES_CASE_THERMAL, 16, 16, 16, 1) == 0, "init");
    const double bad[5] = { 100, 100, 0, 0.1, 1e-4 }, good[10] = { 100, 100, 50, 0.1, 1e-4, 800, 800, 100, 2.0, 2e-3 };
    CHECK(cv_les_set_sources(m, 1, bad) == CV_LES_ERR_ARG, "zero radius refused");
    CHECK(cv_les_set_sources(m, 17, good) == CV_LES_ERR_ARG, "too many sources refused");
    CHECK(cv_les_set_sources(m, 2, good) == 0, "two sources");
    CHECK(cv_les_step(m, 0.0) == CV_LES_ERR_ARG, "dt_max 0 refused");
    CHECK(strcmp(cv_les_error_name(CV_LES_ERR_SIZE), cv_les_error_name(CV_LES_ERR_CASE)) != 0 && strstr(cv_les_error_name(42), "unknown"), "error names");
    free(m);
}

/* BOMEX at 32 x 32 x 75 (200 m cells) for 90 minutes (statistics of minutes 60-90): loose bounds around the intercomparison's
 * cloud base (~500 m), cloud top (1.5-2 km), cloud cover and the cloud-fraction peak just above
 * cloud base. The full case (64 x 64 x 75, 3 h) is in the benchmark. */
static void test_bomex_small(void) {
    void *m = new_state(CV_LES_CASE_BOMEX, 32, 32, 75, 1);
    double st[CV_LES_STATS + 4 * 75], base = 0, top = 0, cover = 0, lwp = 0, cfz = 0;
    int samples = 0;
    while (cv_les_time(m) < 5400.0 - 1e-6) {
        const double next = floor(cv_les_time(m) / 600.0 + 1.0) * 600.0;
        CHECK(cv_les_step(m, next - cv_les_time(m)) == 0, "bomex step");
        if (cv_les_time(m) >= 3600.0 && fabs(cv_les_time(m) - next) < 1e-6) {
            cv_les_stats(m, st);
            base += st[0]; top += st[1]; cover += st[2]; cfz += st[4]; lwp += st[5];
            samples++;
        }
    }
    base /= samples; top /= samples; cover /= samples; cfz /= samples; lwp /= samples;
    printf("bomex 32x32x75, minutes 60-90: cloud base %.0f m, top %.0f m, cover %.3f, max cloud fraction at %.0f m, LWP %.2f g/m2, %d steps\n",
           base, top, cover, cfz, lwp, cv_les_steps(m));
    CHECK(base > 350 && base < 750, "cloud base %.0f m", base);
    CHECK(top > 900 && top < 2300, "cloud top %.0f m", top);
    CHECK(cover > 0.02 && cover < 0.5, "cloud cover %.3f", cover);
    CHECK(cfz > base - 1 && cfz < 1000, "cloud fraction peaks just above cloud base: %.0f m", cfz);
    CHECK(lwp > 0.2 && lwp < 40, "LWP %.2f g/m2", lwp);
    free(m);
}

int main(void) {
    test_math();
    test_fft();
    test_saturation();
    test_projection_and_stability();
    test_conservation();
    test_dry();
    test_bubble();
    test_determinism_and_errors();
    test_bomex_small();
    printf("test_les: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
