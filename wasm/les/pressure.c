/* The pressure projection (anelastic): find pi = p' / rho0 such that the tendencies
 * (ut - d_x pi, vt - d_y pi, wt - d_z pi) make the velocity after the stage divergence free,
 *   div(rho0 (u + dtsub (ut - grad pi))) = 0
 *   <=>  rho0 Lh pi + d_z(rho0h d_z pi) = div(rho0 (ut + u / dtsub)) = D,
 * discretised exactly as the divergence and the gradients are (so the projected field is
 * divergence free to rounding). Horizontally periodic: a 2-D FFT per level turns the
 * horizontal second differences into their exact eigenvalues
 *   lambda_m = -(2 - 2 cos(2 pi m / nx)) / dx^2,
 * leaving one tridiagonal system in z per wavenumber (w = 0 on the surface and the lid, so the
 * boundary faces drop out); the mean mode fixes pi at the bottom level. */
#include <math.h>
#include "les_internal.h"

void les_pressure_setup(les_state *s) {
    const les_grid *g = &s->g;
    les_fft_twiddles(s->tw_x, g->nx);
    les_fft_twiddles(s->tw_y, g->ny);
    for (int32_t m = 0; m < g->nx; m++) s->lambda_x[m] = -(2.0 - 2.0 * s->tw_x[2 * m]) / (g->dx * g->dx);
    for (int32_t m = 0; m < g->ny; m++) s->lambda_y[m] = -(2.0 - 2.0 * s->tw_y[2 * m]) / (g->dy * g->dy);
}

static void fft2_level(les_state *s, double *level, int sign) {
    const les_grid *g = &s->g;
    for (int32_t j = 0; j < g->ny; j++) les_fft(level + 2 * (size_t)j * (size_t)g->nx, g->nx, 1, s->tw_x, sign, s->fft_scratch);
    les_fft(level, g->ny, (size_t)g->nx, s->tw_y, sign, s->fft_scratch); /* columns, a row of them at a time */
}

void les_project(les_state *s, double dtsub) {
    const les_grid *g = &s->g;
    const int32_t nx = g->nx, ny = g->ny, nz = g->nz, sx = g->sx, sy = g->sy;
    const size_t nxy = (size_t)nx * (size_t)ny;
    const double idx = 1.0 / g->dx, idy = 1.0 / g->dy, idz = 1.0 / g->dz, idt = 1.0 / dtsub;
    double *c = s->fft_work;
    /* D at the centres, into the real parts */
    for (int32_t k = 0; k < nz; k++) {
        const double r = s->pr.rho[k], rb = k == 0 ? 0.0 : s->pr.rhoh[k], rt = k == nz - 1 ? 0.0 : s->pr.rhoh[k + 1];
        for (int32_t j = 0; j < ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            double *row = c + 2 * ((size_t)k * nxy + (size_t)j * (size_t)nx);
            for (int32_t i = 0; i < nx; i++, n++) {
                const double du = (s->ut[n + 1] + s->u[n + 1] * idt) - (s->ut[n] + s->u[n] * idt);
                const double dv = (s->vt[n + sx] + s->v[n + sx] * idt) - (s->vt[n] + s->v[n] * idt);
                const double dw = rt * (s->wt[n + sy] + s->w[n + sy] * idt) - rb * (s->wt[n] + s->w[n] * idt);
                row[2 * i] = r * (du * idx + dv * idy) + dw * idz;
                row[2 * i + 1] = 0.0;
            }
        }
    }
    for (int32_t k = 0; k < nz; k++) fft2_level(s, c + 2 * (size_t)k * nxy, -1);
    /* one tridiagonal solve per wavenumber (Thomas; real coefficients, complex right side),
     * all wavenumbers of a level at once so that memory is read in order */
    const double idz2 = idz * idz;
    for (int32_t k = 0; k < nz; k++) {
        const double a = k == 0 ? 0.0 : s->pr.rhoh[k] * idz2;
        const double cc = k == nz - 1 ? 0.0 : s->pr.rhoh[k + 1] * idz2;
        double *x = c + 2 * (size_t)k * nxy, *cp = s->tri + (size_t)k * nxy;
        const double *xp = x - 2 * nxy, *cpp = cp - nxy; /* the level below (k > 0) */
        for (int32_t mj = 0; mj < ny; mj++)
            for (int32_t mi = 0; mi < nx; mi++) {
                const size_t col = (size_t)mj * (size_t)nx + (size_t)mi;
                double b = s->pr.rho[k] * (s->lambda_x[mi] + s->lambda_y[mj]) - a - cc, cu = cc;
                double re = x[2 * col], im = x[2 * col + 1];
                if (col == 0 && k == 0) { b = 1.0; cu = 0.0; re = 0.0; im = 0.0; } /* the mean mode: pi = 0 at k = 0 */
                const double prev_c = k == 0 ? 0.0 : cpp[col];
                const double inv = 1.0 / (b - a * prev_c);
                cp[col] = cu * inv;
                if (k > 0) { re -= a * xp[2 * col]; im -= a * xp[2 * col + 1]; }
                x[2 * col] = re * inv;
                x[2 * col + 1] = im * inv;
            }
    }
    for (int32_t k = nz - 2; k >= 0; k--) {
        double *x = c + 2 * (size_t)k * nxy;
        const double *xn = x + 2 * nxy, *cp = s->tri + (size_t)k * nxy;
        for (size_t col = 0; col < nxy; col++) {
            x[2 * col] -= cp[col] * xn[2 * col];
            x[2 * col + 1] -= cp[col] * xn[2 * col + 1];
        }
    }
    const double norm = 1.0 / (double)nxy;
    for (int32_t k = 0; k < nz; k++) {
        fft2_level(s, c + 2 * (size_t)k * nxy, +1);
        for (int32_t j = 0; j < ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            const double *row = c + 2 * ((size_t)k * nxy + (size_t)j * (size_t)nx);
            for (int32_t i = 0; i < nx; i++, n++) s->pi[n] = row[2 * i] * norm;
        }
    }
    les_ghosts(g, s->pi, 0);
    /* the pressure gradient into the tendencies */
    for (int32_t k = 0; k < nz; k++)
        for (int32_t j = 0; j < ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < nx; i++, n++) {
                s->ut[n] -= (s->pi[n] - s->pi[n - 1]) * idx;
                s->vt[n] -= (s->pi[n] - s->pi[n - sx]) * idy;
                if (k > 0) s->wt[n] -= (s->pi[n] - s->pi[n - sy]) * idz;
            }
        }
}

/* max |div(rho0 u)| / rho0 over the cells (1/s) */
double les_divergence_max(const les_state *s) {
    const les_grid *g = &s->g;
    const int32_t nz = g->nz, sx = g->sx, sy = g->sy;
    double m = 0.0;
    for (int32_t k = 0; k < nz; k++) {
        const double r = s->pr.rho[k], rb = s->pr.rhoh[k], rt = s->pr.rhoh[k + 1];
        for (int32_t j = 0; j < g->ny; j++) {
            size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++, n++) {
                const double d = (s->u[n + 1] - s->u[n]) / g->dx + (s->v[n + sx] - s->v[n]) / g->dy
                               + (rt * s->w[n + sy] - rb * s->w[n]) / (r * g->dz);
                if (fabs(d) > m) m = fabs(d);
            }
        }
    }
    return m;
}
