/* The physical model's sun sweep (the scheme: physical.c's opening comment). */
#include "physical.h"

/* ---- sun ------------------------------------------------------------------------------------ */

/* With the segment length the same for every voxel, the trapezoid factor splits into half-
 * segment factors H_V = exp(-sigma_t len rho_V / 2), and the sun's sweep interpolates
 * G_V = T_V H_V (the light leaving V toward the next slab) instead of T and rho separately:
 *   T_K = H_K * bilinear(G_V),   G_K = H_K T_K,
 * i.e. T_K is the bilinear mix of the four trapezoid estimates T_V exp(-sigma_t len (rho_K +
 * rho_V) / 2) along the paths from K to the four stencil voxels V. One exp per non-empty voxel,
 * none per empty one. G lives in two plane buffers (x-y planes, in visiting order). */
typedef struct {
    const float *rho;
    float *T;
    float *G[2];       /* planes of G: current and previous (in visiting order) */
    int32_t n[3];
    ptrdiff_t st[3];
    int O, I;          /* in-plane axes: rows run along I; O is the row index */
    int32_t nO, nI;
    int32_t off[4][3]; /* stencil voxel (beta, gamma) = s = beta + 2 gamma: offset from K */
    float fb, fc;      /* lerp fractions along the lateral axes (beta and gamma) */
    double k;          /* -sigma_t len / 2 */
    const exp_table *E;
} sun_t;

/* Finishes voxel K from the interpolated G: writes T_K and G_K. */
static inline void sun_finish(const exp_table *E, double k, float *T, float g, float r, ptrdiff_t idx,
                              float *gout) {
    float t = g, gk = g;
    if (r > 0.0f) {
        const double H = exp_neg(E, k * (double)r);
        const double tk = (double)g * H;
        t = (float)tk;
        gk = (float)(tk * H);
        if (!(t >= (float)CV_T_MIN)) t = 0.0f;
        if (!(gk >= (float)CV_T_MIN)) gk = 0.0f;
    }
    T[idx] = t;
    *gout = gk;
}

/* One voxel at plane coordinates (o, t) of plane kk, with bounds checks: stencil voxels outside
 * the grid read G = 1 (T = 1, rho = 0). */
static void sun_voxel_checked(const sun_t *S, const float *Gc, const float *Gp, float *gout,
                              int32_t o, int32_t t, int32_t kk, ptrdiff_t idx) {
    float g[4];
    for (int s = 0; s < 4; s++) {
        const int32_t vo = o + S->off[s][S->O], vt = t + S->off[s][S->I], vz = kk + S->off[s][2];
        const int in = vo >= 0 && vo < S->nO && vt >= 0 && vt < S->nI && vz >= 0 && vz < S->n[2];
        g[s] = in ? (S->off[s][2] ? Gp : Gc)[(ptrdiff_t)vo * S->nI + vt] : 1.0f;
    }
    const float ge = lerpf(lerpf(g[0], g[1], S->fb), lerpf(g[2], g[3], S->fb), S->fc);
    sun_finish(S->E, S->k, S->T, ge, cv_clamp_density(S->rho[idx]), idx, gout);
}

void cv_physical_sun(const float *rho, int32_t nx, int32_t ny, int32_t nz, const double uw[3],
                      double sigma, const double h[3], float *T, float *G0, float *G1, const exp_table *E) {
    /* The sweep works in voxel index space, where the light's direction is u_a = uw_a / h_a;
     * a step of one voxel along a moves (rb, rc) voxels laterally and covers the world length
     * sqrt(h_a^2 + (h_b rb)^2 + (h_c rc)^2). */
    const double u[3] = {uw[0] / h[0], uw[1] / h[1], uw[2] / h[2]};
    sun_t S;
    S.rho = rho;
    S.T = T;
    S.G[0] = G0; S.G[1] = G1;
    S.n[0] = nx; S.n[1] = ny; S.n[2] = nz;
    S.st[0] = 1; S.st[1] = nx; S.st[2] = (ptrdiff_t)nx * ny;
    S.E = E;
    int a = 0;
    for (int q = 1; q < 3; q++) if (fabs(u[q]) > fabs(u[a])) a = q;
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    const int32_t sa = u[a] > 0.0 ? 1 : -1; /* index step toward the light along a */
    const double rb = u[b] / fabs(u[a]), rc = u[c] / fabs(u[a]); /* lateral moves, in [-1, 1] */
    /* Entry at lateral offset rb: between voxels 0 and +1 (rb >= 0) or -1 and 0. */
    const int32_t ob = rb >= 0.0 ? 0 : -1, oc = rc >= 0.0 ? 0 : -1;
    S.fb = (float)(rb - (double)ob);
    S.fc = (float)(rc - (double)oc);
    S.k = -0.5 * sigma * sqrt(h[a] * h[a] + h[b] * h[b] * rb * rb + h[c] * h[c] * rc * rc);
    for (int s = 0; s < 4; s++) {
        S.off[s][a] = sa;
        S.off[s][b] = ob + (s & 1);
        S.off[s][c] = oc + (s >> 1);
    }
    /* Planes (z) and rows (y) are visited from the light's side, so every stencil voxel is done
     * first; rows run along x. A row depends on itself only for a sun along x (its stencil is at
     * x + s_a in the same row): then groups of CV_SUN_ROWS rows advance together, one voxel of
     * each per step from the light's side, which keeps every step's voxels independent. */
    S.I = 0;
    S.O = 1;
    S.nO = ny;
    S.nI = nx;
    int32_t dir[3], lo[3], hi[3];
    for (int ax = 0; ax < 3; ax++) {
        int32_t mn = S.off[0][ax], mx = S.off[0][ax];
        for (int s = 1; s < 4; s++) { mn = imin32(mn, S.off[s][ax]); mx = imax32(mx, S.off[s][ax]); }
        dir[ax] = mx > 0 ? -1 : 1;
        lo[ax] = -mn; /* interior: every stencil voxel inside the grid */
        hi[ax] = S.n[ax] - 1 - mx;
    }
    const int32_t group = a == 0 ? CV_SUN_ROWS : 1, dI = a == 0 ? dir[0] : 1;
    const int32_t tlo = imax32(lo[0], 0), thi = imin32(hi[0], nx - 1);
    const float fb = S.fb, fc = S.fc;
    const double kk2 = S.k;
    ptrdiff_t q[4]; /* in-plane offsets of the stencil voxels */
    for (int s = 0; s < 4; s++) q[s] = (ptrdiff_t)S.off[s][1] * nx + S.off[s][0];
    for (int32_t tk = 0; tk < nz; tk++) {
        const int32_t kk = dir[2] > 0 ? tk : nz - 1 - tk;
        float *Gc = S.G[tk & 1];
        const float *Gp = S.G[(tk & 1) ^ 1]; /* only read for kk + off_z inside the grid */
        const ptrdiff_t zoff = (ptrdiff_t)kk * S.st[2];
        const int zin = kk >= lo[2] && kk <= hi[2] && tlo <= thi;
        int32_t to = 0;
        while (to < ny) {
            const int32_t o = dir[1] > 0 ? to : ny - 1 - to;
            if (!(zin && o >= lo[1] && o <= hi[1])) {
                for (int32_t u = 0; u < nx; u++) {
                    const int32_t t = dI > 0 ? u : nx - 1 - u;
                    sun_voxel_checked(&S, Gc, Gp, Gc + (ptrdiff_t)o * nx + t, o, t, kk, zoff + (ptrdiff_t)o * nx + t);
                }
                to++;
                continue;
            }
            /* a group of interior rows o_r = o + r dir_y */
            int32_t cnt = 0;
            while (cnt < group && to < ny) {
                const int32_t oo = dir[1] > 0 ? to : ny - 1 - to;
                if (!(oo >= lo[1] && oo <= hi[1])) break;
                cnt++;
                to++;
            }
            const ptrdiff_t rs = (ptrdiff_t)dir[1] * nx; /* from one row of the group to the next */
            /* head and tail: the voxels before and after the interior, in visiting order */
            const int32_t h0 = dI > 0 ? 0 : thi + 1, h1 = dI > 0 ? tlo - 1 : nx - 1;
            const int32_t e0 = dI > 0 ? thi + 1 : 0, e1 = dI > 0 ? nx - 1 : tlo - 1;
            for (int32_t r = 0; r < cnt; r++)
                for (int32_t u = 0; u <= h1 - h0; u++) {
                    const int32_t t = dI > 0 ? h0 + u : h1 - u, oo = o + r * dir[1];
                    sun_voxel_checked(&S, Gc, Gp, Gc + (ptrdiff_t)oo * nx + t, oo, t, kk, zoff + (ptrdiff_t)oo * nx + t);
                }
            const float *B0 = (S.off[0][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[0];
            const float *B1 = (S.off[1][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[1];
            const float *B2 = (S.off[2][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[2];
            const float *B3 = (S.off[3][2] ? Gp : Gc) + (ptrdiff_t)o * nx + q[3];
            const float *rr = rho + zoff + (ptrdiff_t)o * nx;
            float *gr = Gc + (ptrdiff_t)o * nx;
            const ptrdiff_t toff = zoff + (ptrdiff_t)o * nx;
            if (cnt == 1) {
                for (int32_t u = 0; u <= thi - tlo; u++) {
                    const int32_t t = dI > 0 ? tlo + u : thi - u;
                    const float ge = lerpf(lerpf(B0[t], B1[t], fb), lerpf(B2[t], B3[t], fb), fc);
                    sun_finish(E, kk2, T, ge, cv_clamp_density(rr[t]), toff + t, gr + t);
                }
            } else {
                for (int32_t u = 0; u <= thi - tlo; u++) {
                    const int32_t t = dI > 0 ? tlo + u : thi - u;
                    for (int32_t r = 0; r < cnt; r++) {
                        const ptrdiff_t v = t + r * rs;
                        const float ge = lerpf(lerpf(B0[v], B1[v], fb), lerpf(B2[v], B3[v], fb), fc);
                        sun_finish(E, kk2, T, ge, cv_clamp_density(rr[v]), toff + v, gr + v);
                    }
                }
            }
            for (int32_t r = 0; r < cnt; r++)
                for (int32_t u = 0; u <= e1 - e0; u++) {
                    const int32_t t = dI > 0 ? e0 + u : e1 - u, oo = o + r * dir[1];
                    sun_voxel_checked(&S, Gc, Gp, Gc + (ptrdiff_t)oo * nx + t, oo, t, kk, zoff + (ptrdiff_t)oo * nx + t);
                }
        }
    }
}

