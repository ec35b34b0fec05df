/* Statistics of a state, as the LES intercomparisons report them: cloud base and top (the
 * lowest and highest cell centres holding cloud water), cloud cover (the fraction of columns
 * with any ql > 0), the cloud fraction profile, the liquid water path, and the mean profiles. */
#include <math.h>
#include "les_internal.h"

int32_t cv_les_stats(void *state, double *out) {
    les_state *s = (les_state *)state;
    if (!s || s->magic != LES_MAGIC) return CV_LES_ERR_STATE;
    const les_grid *g = &s->g;
    const int32_t nx = g->nx, ny = g->ny, nz = g->nz;
    const double ncol = (double)nx * (double)ny;
    double *thl_m = out + CV_LES_STATS, *qt_m = thl_m + nz, *ql_m = qt_m + nz, *cf = ql_m + nz;
    double base = NAN, top = NAN, cover = 0.0, cf_max = 0.0, cf_z = NAN, lwp = 0.0, ql_max = 0.0, w_max = 0.0;
    double water = 0.0, heat = 0.0;
    for (int32_t k = 0; k < nz; k++) {
        double a = 0.0, b = 0.0, c = 0.0, cloudy = 0.0;
        for (int32_t j = 0; j < ny; j++) {
            const size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < nx; i++) {
                const double ql = s->ql[n + (size_t)i];
                a += s->thl[n + (size_t)i];
                b += s->qt[n + (size_t)i];
                c += ql;
                if (ql > 0.0) cloudy += 1.0;
                if (ql > ql_max) ql_max = ql;
                const double w = fabs(s->w[n + (size_t)i]);
                if (w > w_max) w_max = w;
            }
        }
        thl_m[k] = a / ncol; qt_m[k] = b / ncol; ql_m[k] = c / ncol; cf[k] = cloudy / ncol;
        const double mass = s->pr.rho[k] * g->dz;
        lwp += mass * ql_m[k];
        water += mass * qt_m[k];
        heat += mass * thl_m[k];
        if (cloudy > 0.0) {
            if (base != base) base = s->pr.z[k];
            top = s->pr.z[k];
        }
        if (cf[k] > cf_max) { cf_max = cf[k]; cf_z = s->pr.z[k]; }
    }
    for (int32_t j = 0; j < ny; j++)
        for (int32_t i = 0; i < nx; i++)
            for (int32_t k = 0; k < nz; k++)
                if (s->ql[les_ix(g, i, j, k)] > 0.0) { cover += 1.0; break; }
    out[0] = base; out[1] = top; out[2] = cover / ncol; out[3] = cf_max; out[4] = cf_z;
    out[5] = lwp * 1000.0; out[6] = ql_max; out[7] = w_max; out[8] = water; out[9] = heat; out[10] = s->div_max;
    return CV_LES_OK;
}
