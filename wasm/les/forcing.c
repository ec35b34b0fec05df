/* The forcings of the cases: Coriolis with a geostrophic wind, the large-scale subsidence and
 * tendencies (BOMEX), the sponge under the lid, and the surface fluxes (heat and moisture per
 * column; momentum by a fixed friction velocity or a bulk drag). */
#include <math.h>
#include "les_internal.h"

#define LES_WIND_FLOOR 0.1 /* m/s: the surface wind's direction is taken from at least this */

void les_horizontal_means(les_state *s) {
    const les_grid *g = &s->g;
    const double *f[4] = { s->u, s->v, s->thl, s->qt };
    const double inv = 1.0 / ((double)g->nx * (double)g->ny);
    for (int q = 0; q < 4; q++)
        for (int32_t k = 0; k < g->nz; k++) {
            double sum = 0.0;
            for (int32_t j = 0; j < g->ny; j++) {
                const double *row = f[q] + les_ix(g, 0, j, k);
                for (int32_t i = 0; i < g->nx; i++) sum += row[i];
            }
            s->pr.mean[q][k] = sum * inv;
        }
}

void les_coriolis(les_state *s) {
    if (s->fc == 0.0) return;
    const les_grid *g = &s->g;
    const int32_t sx = g->sx;
    for (int32_t k = 0; k < g->nz; k++) {
        const double ug = s->pr.ug[k] - s->utrans, vg = s->pr.vg[k] - s->vtrans;
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double v_at_u = 0.25 * (s->v[n] + s->v[n - 1] + s->v[n + sx] + s->v[n + sx - 1]);
                const double u_at_v = 0.25 * (s->u[n] + s->u[n + 1] + s->u[n - sx] + s->u[n + 1 - sx]);
                s->ut[n] += s->fc * (v_at_u - vg);
                s->vt[n] -= s->fc * (u_at_v - ug);
            }
        }
    }
}

/* d(mean)/dz at level k: centred inside, one-sided at the surface and the lid */
static double mean_gradient(const les_state *s, const double *m, int32_t k) {
    const int32_t nz = s->g.nz;
    if (nz < 2) return 0.0;
    const int32_t k0 = k == 0 ? 0 : k - 1, k1 = k == nz - 1 ? nz - 1 : k + 1;
    return (m[k1] - m[k0]) / ((double)(k1 - k0) * s->g.dz);
}

/* Subsidence acts on the horizontal means (the usual LES practice: it is a large-scale
 * velocity), plus the prescribed tendencies of thl and qt. Needs les_horizontal_means. */
void les_large_scale(les_state *s) {
    const les_grid *g = &s->g;
    double *f[4] = { s->ut, s->vt, s->thlt, s->qtt };
    for (int32_t k = 0; k < g->nz; k++) {
        double add[4];
        for (int q = 0; q < 4; q++) add[q] = -s->pr.wls[k] * mean_gradient(s, s->pr.mean[q], k);
        add[2] += s->pr.thlls[k];
        add[3] += s->pr.qtls[k];
        for (int q = 0; q < 4; q++) {
            if (add[q] == 0.0) continue;
            for (int32_t j = 0; j < g->ny; j++) {
                double *row = f[q] + les_ix(g, 0, j, k);
                for (int32_t i = 0; i < g->nx; i++) row[i] += add[q];
            }
        }
    }
}

/* Relaxes the deviations from the horizontal mean (w: w itself) under the lid, so that gravity
 * waves do not reflect from it. Leaves every level's mean unchanged. */
void les_sponge(les_state *s) {
    const les_grid *g = &s->g;
    const double *f[4] = { s->u, s->v, s->thl, s->qt };
    double *ft[4] = { s->ut, s->vt, s->thlt, s->qtt };
    for (int32_t k = 0; k < g->nz; k++) {
        const double r = s->pr.sponge[k];
        if (r == 0.0) continue;
        for (int q = 0; q < 4; q++) {
            const double m = s->pr.mean[q][k];
            for (int32_t j = 0; j < g->ny; j++) {
                const size_t n = les_ix(g, 0, j, k);
                for (int32_t i = 0; i < g->nx; i++) ft[q][n + (size_t)i] -= r * (f[q][n + (size_t)i] - m);
            }
        }
        if (k > 0)
            for (int32_t j = 0; j < g->ny; j++) {
                const size_t n = les_ix(g, 0, j, k);
                for (int32_t i = 0; i < g->nx; i++) s->wt[n + (size_t)i] -= r * s->w[n + (size_t)i];
            }
    }
}

/* Momentum fluxes u'w', v'w' at the surface (at the u and v points of the lowest level) and
 * the domain's friction velocity for the eddy viscosity's surface shear. */
void les_surface_fluxes(les_state *s) {
    const les_grid *g = &s->g;
    const int32_t sx = g->sx;
    double speed_sum = 0.0;
    for (int32_t j = 0; j < g->ny; j++) {
        size_t n = les_ix(g, 0, j, 0);
        for (int32_t i = 0; i < g->nx; i++, n++) {
            const size_t col = (size_t)j * (size_t)g->nx + (size_t)i;
            for (int c = 0; c < 2; c++) {
                double uu, vv;
                if (c == 0) {
                    uu = s->u[n] + s->utrans;
                    vv = 0.25 * (s->v[n] + s->v[n - 1] + s->v[n + sx] + s->v[n + sx - 1]) + s->vtrans;
                } else {
                    uu = 0.25 * (s->u[n] + s->u[n + 1] + s->u[n - sx] + s->u[n + 1 - sx]) + s->utrans;
                    vv = s->v[n] + s->vtrans;
                }
                double speed = sqrt(uu * uu + vv * vv);
                if (c == 0) speed_sum += speed;
                if (speed < LES_WIND_FLOOR) speed = LES_WIND_FLOOR;
                const double comp = c == 0 ? uu : vv;
                const double flux = s->ustar > 0.0 ? -s->ustar * s->ustar * comp / speed : -s->cd * speed * comp;
                if (c == 0) s->tau_x[col] = flux; else s->tau_y[col] = flux;
            }
        }
    }
    s->ustar_eff = s->ustar > 0.0 ? s->ustar : sqrt(s->cd) * speed_sum / ((double)g->nx * (double)g->ny);
}
