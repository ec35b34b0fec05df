/* Subgrid diffusion: the Smagorinsky-Lilly model with a buoyancy correction,
 *   nu = l^2 sqrt(max(0, S^2 - N^2 / Pr_t)),  1/l^2 = 1/(cs Delta)^2 + 1/(kappa (z + z0))^2
 * (Mason's wall damping), Delta = (dx dy dz)^(1/3), S^2 = 2 S_ij S_ij, and the full stress
 * tensor tau_ij = -nu (d_j u_i + d_i u_j) for momentum; scalars diffuse with nu / Pr_t. The
 * surface fluxes (forcing.c) enter as the fluxes through the bottom faces, the lid has none.
 * Also the time-step limit (CFL and diffusion numbers). */
#include <math.h>
#include "les_internal.h"

#define LES_CS 0.17      /* Smagorinsky constant */
#define LES_PRT (1.0 / 3.0) /* turbulent Prandtl number */
#define LES_CFL_MAX 1.2  /* RK3 with centred advection is stable to about sqrt(3) */
#define LES_DN_MAX 0.3   /* dt nu_h (1/dx^2 + 1/dy^2 + 1/dz^2); RK3's bound is about 0.6 */

static inline double sq(double x) { return x * x; }

void les_eddy_viscosity(les_state *s) {
    const les_grid *g = &s->g;
    const int32_t sx = g->sx, sy = g->sy, nz = g->nz;
    const double idx = 1.0 / g->dx, idy = 1.0 / g->dy, idz = 1.0 / g->dz;
    const double delta = les_pow(g->dx * g->dy * g->dz, 1.0 / 3.0);
    const double *u = s->u, *v = s->v, *w = s->w;
    for (int32_t k = 0; k < nz; k++) {
        const double zk = s->pr.z[k];
        const double l2 = 1.0 / (1.0 / sq(LES_CS * delta) + 1.0 / sq(LES_KAPPA * (zk + s->z0)));
        const double bcoef = LES_G / s->pr.thvref[k];
        const int32_t k0 = k == 0 ? 0 : k - 1, k1 = k == nz - 1 ? nz - 1 : k + 1;
        const double idzn = 1.0 / ((double)(k1 - k0) * g->dz);
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double s11 = (u[n + 1] - u[n]) * idx, s22 = (v[n + sx] - v[n]) * idy, s33 = (w[n + sy] - w[n]) * idz;
                /* (d_y u + d_x v)^2 on the four vertical edges around the centre */
                double sxy = 0.0;
                for (int e = 0; e < 4; e++) {
                    const size_t m = n + (size_t)(e & 1) + (size_t)(e >> 1) * (size_t)sx;
                    sxy += sq((u[m] - u[m - sx]) * idy + (v[m] - v[m - 1]) * idx);
                }
                /* (d_z u + d_x w)^2, (d_z v + d_y w)^2 on the edges below and above; the surface
                 * edges take the log-law shear of the wind (forcing.c's stress direction), the
                 * lid's are free slip */
                double sxz = 0.0, syz = 0.0;
                for (int e = 0; e < 4; e++) {
                    const size_t m = n + (size_t)(e & 1) + (size_t)(e >> 1) * (size_t)sy;
                    const int32_t km = k + (e >> 1);
                    if (km == 0 || km == nz) continue;
                    sxz += sq((u[m] - u[m - sy]) * idz + (w[m] - w[m - 1]) * idx);
                }
                for (int e = 0; e < 4; e++) {
                    const size_t m = n + (size_t)(e & 1) * (size_t)sx + (size_t)(e >> 1) * (size_t)sy;
                    const int32_t km = k + (e >> 1);
                    if (km == 0 || km == nz) continue;
                    syz += sq((v[m] - v[m - sy]) * idz + (w[m] - w[m - sx]) * idy);
                }
                double S2 = 2.0 * (s11 * s11 + s22 * s22 + s33 * s33) + 0.25 * (sxy + sxz + syz);
                if (k == 0) S2 += sq(s->ustar_eff / (LES_KAPPA * zk)) * 0.5; /* the two surface edges of four */
                const double N2 = bcoef * (s->thv[n + (size_t)((k1 - k) * sy)] - s->thv[n - (size_t)((k - k0) * sy)]) * idzn;
                const double arg = S2 - N2 / LES_PRT;
                s->nu[n] = arg > 0.0 ? l2 * sqrt(arg) : 0.0;
            }
        }
    }
    les_ghosts(g, s->nu, 0);
}

static void diffuse_scalar(const les_state *s, const double *f, double *ft, const double *flux_s) {
    const les_grid *g = &s->g;
    const int32_t sx = g->sx, sy = g->sy, nz = g->nz;
    const double c = 0.5 / LES_PRT, idx2 = 1.0 / (g->dx * g->dx), idy2 = 1.0 / (g->dy * g->dy), idz = 1.0 / g->dz;
    const double *nu = s->nu;
    for (int32_t k = 0; k < nz; k++) {
        const double irho = idz / s->pr.rho[k], rk = s->pr.rhoh[k] * idz, rk1 = s->pr.rhoh[k + 1] * idz;
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double fx = (nu[n] + nu[n + 1]) * (f[n + 1] - f[n]) - (nu[n - 1] + nu[n]) * (f[n] - f[n - 1]);
                const double fy = (nu[n] + nu[n + sx]) * (f[n + sx] - f[n]) - (nu[n - sx] + nu[n]) * (f[n] - f[n - sx]);
                /* upward fluxes through the top and bottom faces of the cell */
                const double ftop = k == nz - 1 ? 0.0 : -c * rk1 * (nu[n] + nu[n + sy]) * (f[n + sy] - f[n]);
                const double fbot = k == 0 ? s->pr.rhoh[0] * flux_s[(size_t)i + (size_t)j * (size_t)g->nx]
                                           : -c * rk * (nu[n - sy] + nu[n]) * (f[n] - f[n - sy]);
                ft[n] += c * (fx * idx2 + fy * idy2) - (ftop - fbot) * irho;
            }
        }
    }
}

void les_diffuse(les_state *s) {
    const les_grid *g = &s->g;
    const int32_t sx = g->sx, sy = g->sy, nz = g->nz;
    const double idx = 1.0 / g->dx, idy = 1.0 / g->dy, idz = 1.0 / g->dz;
    const double *u = s->u, *v = s->v, *w = s->w, *nu = s->nu;
    for (int32_t k = 0; k < nz; k++) {
        const double irho = idz / s->pr.rho[k], rk = s->pr.rhoh[k], rk1 = s->pr.rhoh[k + 1];
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            const size_t col0 = (size_t)j * (size_t)g->nx;
            for (int32_t i = 0; i < g->nx; i++, n++) {
                /* u at (i - 1/2, j, k) */
                {
                    const double fx = 2.0 * (nu[n] * (u[n + 1] - u[n]) - nu[n - 1] * (u[n] - u[n - 1])) * idx * idx;
                    const double e0 = 0.25 * (nu[n] + nu[n - 1] + nu[n - sx] + nu[n - 1 - sx]);
                    const double e1 = 0.25 * (nu[n + sx] + nu[n + sx - 1] + nu[n] + nu[n - 1]);
                    const double s0 = (u[n] - u[n - sx]) * idy + (v[n] - v[n - 1]) * idx;
                    const double s1 = (u[n + sx] - u[n]) * idy + (v[n + sx] - v[n + sx - 1]) * idx;
                    const double fy = (e1 * s1 - e0 * s0) * idy;
                    double fbot, ftop = 0.0; /* upward fluxes rho u'w' */
                    if (k == 0) fbot = rk * s->tau_x[col0 + (size_t)i];
                    else {
                        const double ez = 0.25 * (nu[n] + nu[n - 1] + nu[n - sy] + nu[n - 1 - sy]);
                        fbot = -rk * ez * ((u[n] - u[n - sy]) * idz + (w[n] - w[n - 1]) * idx);
                    }
                    if (k < nz - 1) {
                        const double ez = 0.25 * (nu[n + sy] + nu[n + sy - 1] + nu[n] + nu[n - 1]);
                        ftop = -rk1 * ez * ((u[n + sy] - u[n]) * idz + (w[n + sy] - w[n + sy - 1]) * idx);
                    }
                    s->ut[n] += fx + fy - (ftop - fbot) * irho;
                }
                /* v at (i, j - 1/2, k) */
                {
                    const double fy = 2.0 * (nu[n] * (v[n + sx] - v[n]) - nu[n - sx] * (v[n] - v[n - sx])) * idy * idy;
                    const double e0 = 0.25 * (nu[n] + nu[n - 1] + nu[n - sx] + nu[n - 1 - sx]);
                    const double e1 = 0.25 * (nu[n + 1] + nu[n + 1 - sx] + nu[n] + nu[n - sx]);
                    const double s0 = (u[n] - u[n - sx]) * idy + (v[n] - v[n - 1]) * idx;
                    const double s1 = (u[n + 1] - u[n + 1 - sx]) * idy + (v[n + 1] - v[n]) * idx;
                    const double fx = (e1 * s1 - e0 * s0) * idx;
                    double fbot, ftop = 0.0;
                    if (k == 0) fbot = rk * s->tau_y[col0 + (size_t)i];
                    else {
                        const double ez = 0.25 * (nu[n] + nu[n - sx] + nu[n - sy] + nu[n - sx - sy]);
                        fbot = -rk * ez * ((v[n] - v[n - sy]) * idz + (w[n] - w[n - sx]) * idy);
                    }
                    if (k < nz - 1) {
                        const double ez = 0.25 * (nu[n + sy] + nu[n + sy - sx] + nu[n] + nu[n - sx]);
                        ftop = -rk1 * ez * ((v[n + sy] - v[n]) * idz + (w[n + sy] - w[n + sy - sx]) * idy);
                    }
                    s->vt[n] += fx + fy - (ftop - fbot) * irho;
                }
            }
        }
    }
    /* w at the interior faces (i, j, k - 1/2) */
    for (int32_t k = 1; k < nz; k++) {
        const double irho = idz / s->pr.rhoh[k], rc = s->pr.rho[k], rc0 = s->pr.rho[k - 1];
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double ex0 = 0.25 * (nu[n] + nu[n - 1] + nu[n - sy] + nu[n - 1 - sy]);
                const double ex1 = 0.25 * (nu[n + 1] + nu[n] + nu[n + 1 - sy] + nu[n - sy]);
                const double sx0 = (u[n] - u[n - sy]) * idz + (w[n] - w[n - 1]) * idx;
                const double sx1 = (u[n + 1] - u[n + 1 - sy]) * idz + (w[n + 1] - w[n]) * idx;
                const double ey0 = 0.25 * (nu[n] + nu[n - sx] + nu[n - sy] + nu[n - sx - sy]);
                const double ey1 = 0.25 * (nu[n + sx] + nu[n] + nu[n + sx - sy] + nu[n - sy]);
                const double sy0 = (v[n] - v[n - sy]) * idz + (w[n] - w[n - sx]) * idy;
                const double sy1 = (v[n + sx] - v[n + sx - sy]) * idz + (w[n + sx] - w[n]) * idy;
                const double fz = 2.0 * (rc * nu[n] * (w[n + sy] - w[n]) - rc0 * nu[n - sy] * (w[n] - w[n - sy])) * idz;
                s->wt[n] += (ex1 * sx1 - ex0 * sx0) * idx + (ey1 * sy1 - ey0 * sy0) * idy + fz * irho;
            }
        }
    }
    diffuse_scalar(s, s->thl, s->thlt, s->wthl_s);
    diffuse_scalar(s, s->qt, s->qtt, s->wqt_s);
}

double les_dt_limit(const les_state *s) {
    const les_grid *g = &s->g;
    const int32_t sx = g->sx, sy = g->sy;
    const double idx = 1.0 / g->dx, idy = 1.0 / g->dy, idz = 1.0 / g->dz;
    double cfl = 0.0, numax = 0.0;
    for (int32_t k = 0; k < g->nz; k++)
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double c = fabs(0.5 * (s->u[n] + s->u[n + 1])) * idx + fabs(0.5 * (s->v[n] + s->v[n + sx])) * idy
                               + fabs(0.5 * (s->w[n] + s->w[n + sy])) * idz;
                if (c > cfl) cfl = c;
                if (s->nu[n] > numax) numax = s->nu[n];
            }
        }
    double dt = cfl > 0.0 ? LES_CFL_MAX / cfl : INFINITY;
    const double dn = numax / LES_PRT * (idx * idx + idy * idy + idz * idz);
    if (dn > 0.0 && LES_DN_MAX / dn < dt) dt = LES_DN_MAX / dn;
    return dt;
}
