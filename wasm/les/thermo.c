/* Moist thermodynamics: saturation (Clausius-Clapeyron with a constant latent heat), the
 * saturation adjustment that gives cloud water from the conserved variables, the virtual
 * potential temperature and buoyancy, and the anelastic reference state. */
#include <math.h>
#include "les_internal.h"

/* Saturation vapour pressure: d ln es / dT = L / (Rv T^2) integrated from es(T0) = 611.2 Pa at
 * T0 = 273.15 K. */
static double esat(double T) { return 611.2 * les_exp(LES_LV / LES_RV * (1.0 / 273.15 - 1.0 / T)); }

double les_qsat(double p, double T) {
    const double es = esat(T);
    const double d = p - (1.0 - LES_EP) * es;
    return d > es ? LES_EP * es / d : 1.0; /* es near p: fully saturated vapour */
}

/* Solves T = exner thl + L / cp (qt - qsat(p, T)) by Newton's method kept inside the bracket
 * [Tl, Tl + L (qt - qsat(p, Tl)) / cp], Tl = exner thl (f < 0 at Tl; f > 0 at the upper end,
 * since qsat grows with T): a step that leaves the bracket bisects it instead. thl is
 * the linearised liquid-water potential temperature, thl = theta - L ql / (cp exner). */
double les_sat_adjust(double thl, double qt, double p, double exner) {
    const double tl = exner * thl;
    const double qs_tl = les_qsat(p, tl);
    if (!(qt > qs_tl)) return 0.0;
    double lo = tl, hi = tl + LES_LV / LES_CP * (qt - qs_tl), T = tl;
    for (int it = 0; it < 60; it++) {
        const double es = esat(T), d = p - (1.0 - LES_EP) * es;
        const double qs = d > es ? LES_EP * es / d : 1.0;
        const double f = T - tl - LES_LV / LES_CP * (qt - qs);
        if (f > 0.0) hi = T; else lo = T;
        const double dqs = d > es ? qs * (LES_LV / (LES_RV * T * T)) * p / d : 0.0;
        double next = T - f / (1.0 + LES_LV / LES_CP * dqs);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        const double step = next - T;
        T = next;
        if (fabs(step) < 1e-12 * T) break;
    }
    const double ql = qt - les_qsat(p, T);
    return ql > 0.0 ? ql : 0.0;
}

double les_thv(double thl, double qt, double ql, double exner) {
    const double th = thl + LES_LV / (LES_CP * exner) * ql;
    return th * (1.0 - (1.0 - LES_RV / LES_RD) * qt - LES_RV / LES_RD * ql);
}

/* Hydrostatic base state from the surface pressure: d exner / dz = -g / (cp thv), integrated
 * cell by cell with thv of the initial profile (with its saturation adjustment, two passes). */
void les_base_state(les_state *s, const double *thl0, const double *qt0, double ps) {
    les_profiles *pr = &s->pr;
    const int32_t nz = s->g.nz;
    const double dz = s->g.dz, kappa = LES_RD / LES_CP;
    double *exh = pr->mean[0]; /* nz + 1 values of scratch */
    for (int pass = 0; pass < 2; pass++) {
        exh[0] = les_pow(ps / LES_P00, kappa);
        for (int32_t k = 0; k < nz; k++) {
            const double thv = pass == 0 ? les_thv(thl0[k], qt0[k], 0.0, 1.0) : pr->thvref[k];
            pr->exner[k] = exh[k] - LES_G * 0.5 * dz / (LES_CP * thv);
            exh[k + 1] = exh[k] - LES_G * dz / (LES_CP * thv);
        }
        for (int32_t k = 0; k < nz; k++) {
            pr->p[k] = LES_P00 * les_pow(pr->exner[k], 1.0 / kappa);
            const double ql = les_sat_adjust(thl0[k], qt0[k], pr->p[k], pr->exner[k]);
            pr->thvref[k] = les_thv(thl0[k], qt0[k], ql, pr->exner[k]);
        }
    }
    for (int32_t k = 0; k < nz; k++) pr->rho[k] = pr->p[k] / (LES_RD * pr->exner[k] * pr->thvref[k]);
    for (int32_t k = 0; k <= nz; k++) {
        const double ph = LES_P00 * les_pow(exh[k], 1.0 / kappa);
        const double thv = k == 0 ? pr->thvref[0] : k == nz ? pr->thvref[nz - 1] : 0.5 * (pr->thvref[k - 1] + pr->thvref[k]);
        pr->rhoh[k] = ph / (LES_RD * exh[k] * thv);
    }
}

void les_diagnose(les_state *s) {
    const les_grid *g = &s->g;
    for (int32_t k = 0; k < g->nz; k++) {
        const double p = s->pr.p[k], ex = s->pr.exner[k];
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double ql = les_sat_adjust(s->thl[n], s->qt[n], p, ex);
                s->ql[n] = ql;
                s->thv[n] = les_thv(s->thl[n], s->qt[n], ql, ex);
            }
        }
    }
}

/* w's buoyancy g (thv - thvref) / thvref, averaged from the two centres beside each interior
 * face (w = 0 on the surface and the lid). */
void les_buoyancy(les_state *s) {
    const les_grid *g = &s->g;
    for (int32_t k = 1; k < g->nz; k++) {
        const double r0 = LES_G / s->pr.thvref[k - 1], r1 = LES_G / s->pr.thvref[k];
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double b0 = r0 * (s->thv[n - g->sy] - s->pr.thvref[k - 1]);
                const double b1 = r1 * (s->thv[n] - s->pr.thvref[k]);
                s->wt[n] += 0.5 * (b0 + b1);
            }
        }
    }
}
