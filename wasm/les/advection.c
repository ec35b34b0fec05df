/* Advection in flux form, second order on the staggered grid (the energy-conserving centred
 * scheme: momentum and scalars are carried by face velocities, with face values the averages
 * of their neighbours). Anelastic: vertical fluxes carry the reference density, so that the
 * domain integrals of rho phi change only through the boundaries (they do not: w = 0 there).
 * Velocities are relative to the grid, which moves with (utrans, vtrans). */
#include "les_internal.h"

static void advect_scalar(const les_state *s, const double *f, double *ft) {
    const les_grid *g = &s->g;
    const double idx = 1.0 / g->dx, idy = 1.0 / g->dy, idz = 1.0 / g->dz;
    const int32_t sx = g->sx, sy = g->sy;
    for (int32_t k = 0; k < g->nz; k++) {
        const double rk = s->pr.rhoh[k], rk1 = s->pr.rhoh[k + 1], irho = idz / s->pr.rho[k];
        const double bot = k == 0 ? 0.0 : 1.0, top = k == g->nz - 1 ? 0.0 : 1.0;
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double fx = s->u[n + 1] * (f[n] + f[n + 1]) - s->u[n] * (f[n - 1] + f[n]);
                const double fy = s->v[n + sx] * (f[n] + f[n + sx]) - s->v[n] * (f[n - sx] + f[n]);
                const double fz = top * rk1 * s->w[n + sy] * (f[n] + f[n + sy]) - bot * rk * s->w[n] * (f[n - sy] + f[n]);
                ft[n] -= 0.5 * (fx * idx + fy * idy + fz * irho);
            }
        }
    }
}

void les_advect(les_state *s) {
    const les_grid *g = &s->g;
    const double idx = 1.0 / g->dx, idy = 1.0 / g->dy, idz = 1.0 / g->dz;
    const int32_t sx = g->sx, sy = g->sy;
    const double *u = s->u, *v = s->v, *w = s->w;
    for (int32_t k = 0; k < g->nz; k++) {
        const double rk = s->pr.rhoh[k], rk1 = s->pr.rhoh[k + 1], irho = idz / s->pr.rho[k];
        const double bot = k == 0 ? 0.0 : 1.0, top = k == g->nz - 1 ? 0.0 : 1.0;
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                /* u at (i - 1/2, j, k): x fluxes at centres i, i - 1; y at corners; z at edges */
                const double uc1 = u[n] + u[n + 1], uc0 = u[n - 1] + u[n];
                const double ux = uc1 * uc1 - uc0 * uc0; /* 4 (F_i - F_i-1) */
                const double uy = (v[n + sx] + v[n + sx - 1]) * (u[n] + u[n + sx]) - (v[n] + v[n - 1]) * (u[n - sx] + u[n]);
                const double uz = top * rk1 * (w[n + sy] + w[n + sy - 1]) * (u[n] + u[n + sy])
                                - bot * rk * (w[n] + w[n - 1]) * (u[n - sy] + u[n]);
                s->ut[n] -= 0.25 * (ux * idx + uy * idy + uz * irho);
                /* v at (i, j - 1/2, k) */
                const double vc1 = v[n] + v[n + sx], vc0 = v[n - sx] + v[n];
                const double vy = vc1 * vc1 - vc0 * vc0;
                const double vx = (u[n + 1] + u[n + 1 - sx]) * (v[n] + v[n + 1]) - (u[n] + u[n - sx]) * (v[n - 1] + v[n]);
                const double vz = top * rk1 * (w[n + sy] + w[n + sy - sx]) * (v[n] + v[n + sy])
                                - bot * rk * (w[n] + w[n - sx]) * (v[n - sy] + v[n]);
                s->vt[n] -= 0.25 * (vx * idx + vy * idy + vz * irho);
            }
        }
    }
    /* w at the interior faces (i, j, k - 1/2), k = 1 .. nz - 1 */
    for (int32_t k = 1; k < g->nz; k++) {
        const double rc = s->pr.rho[k], rc0 = s->pr.rho[k - 1], irho = idz / s->pr.rhoh[k];
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double wx = (u[n + 1] + u[n + 1 - sy]) * (w[n] + w[n + 1]) - (u[n] + u[n - sy]) * (w[n - 1] + w[n]);
                const double wy = (v[n + sx] + v[n + sx - sy]) * (w[n] + w[n + sx]) - (v[n] + v[n - sy]) * (w[n - sx] + w[n]);
                const double wc1 = w[n] + w[n + sy], wc0 = w[n - sy] + w[n];
                const double wz = rc * wc1 * wc1 - rc0 * wc0 * wc0;
                s->wt[n] -= 0.25 * (wx * idx + wy * idy + wz * irho);
            }
        }
    }
    advect_scalar(s, s->thl, s->thlt);
    advect_scalar(s, s->qt, s->qtt);
}
