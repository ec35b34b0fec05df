/* The cases: domain, initial profiles, perturbations, forcings and surface fluxes.
 *   bomex    Siebesma et al. 2003 (J. Atmos. Sci. 60, 1201-1219), Appendix B, in the form of
 *            MicroHH's cases/bomex input (the radiative cooling decreases to 0 at the lid).
 *   thermal  one cumulus over warm, moist surface patches in a conditionally unstable sounding.
 *   dry      the thermal without any water (a dry run forms no cloud).
 *   bubble   a warm, moist bubble in a still, dry-neutral atmosphere (the cloud-base test). */
#include <math.h>
#include "les_internal.h"

void les_case_extent(int32_t case_id, double *lx, double *ly, double *lz) {
    switch (case_id) {
    case CV_LES_CASE_BOMEX: *lx = 6400.0; *ly = 6400.0; *lz = 3000.0; break;
    case CV_LES_CASE_BUBBLE: *lx = 2000.0; *ly = 2000.0; *lz = 2000.0; break;
    default: *lx = 1600.0; *ly = 1600.0; *lz = 2400.0; break;
    }
}

/* piecewise-linear profile through (zs[i], vs[i]), constant beyond the ends */
static double interp(const double *zs, const double *vs, int n, double z) {
    if (z <= zs[0]) return vs[0];
    for (int i = 1; i < n; i++)
        if (z <= zs[i]) return vs[i - 1] + (z - zs[i - 1]) * (vs[i] - vs[i - 1]) / (zs[i] - zs[i - 1]);
    return vs[n - 1];
}

static void fill_profile(les_state *s, double *field, const double *prof) {
    const les_grid *g = &s->g;
    for (int32_t k = 0; k < g->nz; k++)
        for (int32_t j = 0; j < g->ny; j++)
            for (int32_t i = 0; i < g->nx; i++) field[les_ix(g, i, j, k)] = prof[k];
}

static void sponge_profile(les_state *s, double zstart, double rate) {
    const double top = s->pr.zh[s->g.nz];
    for (int32_t k = 0; k < s->g.nz; k++) {
        const double z = s->pr.z[k];
        const double f = z > zstart ? (z - zstart) / (top - zstart) : 0.0;
        s->pr.sponge[k] = rate * f * f;
    }
}

static void uniform_fluxes(les_state *s, double wthl, double wqt) {
    const size_t n = (size_t)s->g.nx * (size_t)s->g.ny;
    for (size_t c = 0; c < n; c++) { s->wthl_s[c] = wthl; s->wqt_s[c] = wqt; }
}

static void perturb(les_state *s, uint32_t seed, double zmax, double a_thl, double a_qt) {
    uint64_t st = 0x1234567ull + (uint64_t)seed * 0x100000001b3ull;
    const les_grid *g = &s->g;
    for (int32_t k = 0; k < g->nz; k++) {
        if (s->pr.z[k] >= zmax) break;
        for (int32_t j = 0; j < g->ny; j++)
            for (int32_t i = 0; i < g->nx; i++) {
                const size_t n = les_ix(g, i, j, k);
                s->thl[n] += a_thl * les_rand_sym(&st);
                s->qt[n] += a_qt * les_rand_sym(&st);
            }
    }
}

static int32_t init_bomex(les_state *s, uint32_t seed, double *thl0, double *qt0, double *u0) {
    static const double zt[] = { 0, 520, 1480, 2000, 3000 }, thl[] = { 298.7, 298.7, 302.4, 308.2, 311.85 };
    static const double qt[] = { 17.0e-3, 16.3e-3, 10.7e-3, 4.2e-3, 3.0e-3 };
    static const double zu[] = { 0, 700, 3000 }, uu[] = { -8.75, -8.75, -4.61 };
    static const double zw[] = { 0, 1500, 2100 }, ww[] = { 0, -0.65e-2, 0 };
    static const double zr[] = { 1500, 3000 }, rr[] = { -2.0 / 86400.0, 0 };
    static const double zq[] = { 300, 500 }, qq[] = { -1.2e-8, 0 };
    les_profiles *pr = &s->pr;
    for (int32_t k = 0; k < s->g.nz; k++) {
        const double z = pr->z[k];
        thl0[k] = interp(zt, thl, 5, z);
        qt0[k] = interp(zt, qt, 5, z);
        u0[k] = interp(zu, uu, 3, z);
        pr->ug[k] = -10.0 + 1.8e-3 * z;
        pr->vg[k] = 0.0;
        pr->wls[k] = interp(zw, ww, 3, z);
        pr->thlls[k] = interp(zr, rr, 2, z);
        pr->qtls[k] = interp(zq, qq, 2, z);
    }
    s->utrans = -8.0; s->vtrans = 0.0; s->fc = 0.376e-4; s->ustar = 0.28; s->cd = 0.0; s->z0 = 0.1;
    les_base_state(s, thl0, qt0, 101500.0);
    sponge_profile(s, 2250.0, 0.00223); /* MicroHH's buffer: sigma ((z - 2250) / 750)^2 */
    uniform_fluxes(s, 8.0e-3, 5.2e-5);
    fill_profile(s, s->thl, thl0);
    fill_profile(s, s->qt, qt0);
    for (int32_t k = 0; k < s->g.nz; k++) u0[k] -= s->utrans;
    fill_profile(s, s->u, u0);
    perturb(s, seed, 1600.0, 0.1, 2.5e-5);
    return CV_LES_OK;
}

/* Sounding of the thermal case: a mixed layer to 600 m (thl 300 K, qt 16 g/kg: lifting
 * condensation level near 800 m), above it a dry-stable, moist-unstable layer (3.5 K/km, the
 * moisture falling to 5 g/kg at 2.4 km). */
static int32_t init_thermal(les_state *s, uint32_t seed, double *thl0, double *qt0, int dry) {
    static const double zt[] = { 0, 600, 2400 }, thl[] = { 300.0, 300.0, 306.3 };
    static const double qt[] = { 16.0e-3, 16.0e-3, 5.0e-3 };
    for (int32_t k = 0; k < s->g.nz; k++) {
        thl0[k] = interp(zt, thl, 3, s->pr.z[k]);
        qt0[k] = dry ? 0.0 : interp(zt, qt, 3, s->pr.z[k]);
    }
    s->utrans = 0.0; s->vtrans = 0.0; s->fc = 0.0; s->ustar = 0.0; s->cd = 1.0e-3; s->z0 = 0.1;
    les_base_state(s, thl0, qt0, 101500.0);
    const double top = s->pr.zh[s->g.nz];
    sponge_profile(s, top - 400.0, 0.02);
    fill_profile(s, s->thl, thl0);
    fill_profile(s, s->qt, qt0);
    s->wthl_bg = 0.01; s->wqt_bg = dry ? 0.0 : 1.0e-5;
    double lx, ly, lz;
    les_case_extent(s->case_id, &lx, &ly, &lz);
    const double src[5] = { 0.5 * lx, 0.5 * ly, 200.0, 0.4, dry ? 0.0 : 2.0e-4 };
    perturb(s, seed, 600.0, 0.05, dry ? 0.0 : 1.0e-5);
    return cv_les_set_sources(s, 1, src);
}

/* A bubble of air 2 K warmer and 14 g/kg moist, radius 300 m, centred 350 m up, in thl = 300 K
 * with qt falling from 12 g/kg at the ground by 3 g/kg per km (unsaturated everywhere). */
static int32_t init_bubble(les_state *s, double *thl0, double *qt0) {
    const les_grid *g = &s->g;
    for (int32_t k = 0; k < g->nz; k++) { thl0[k] = 300.0; qt0[k] = 12.0e-3 - 3.0e-6 * s->pr.z[k]; }
    s->utrans = 0.0; s->vtrans = 0.0; s->fc = 0.0; s->ustar = 0.0; s->cd = 0.0; s->z0 = 0.1;
    les_base_state(s, thl0, qt0, 100000.0);
    fill_profile(s, s->thl, thl0);
    fill_profile(s, s->qt, qt0);
    uniform_fluxes(s, 0.0, 0.0);
    for (int32_t k = 0; k < g->nz; k++)
        for (int32_t j = 0; j < g->ny; j++)
            for (int32_t i = 0; i < g->nx; i++) {
                const double x = ((double)i + 0.5) * g->dx - 1000.0, y = ((double)j + 0.5) * g->dy - 1000.0;
                const double z = s->pr.z[k] - 350.0;
                const double r = sqrt(x * x + y * y + z * z) / 300.0;
                if (r >= 1.0) continue;
                double sn, cs;
                les_sincos(3.14159265358979323846 * r, &sn, &cs);
                const double c = 0.5 + 0.5 * cs; /* smooth edge */
                const size_t n = les_ix(g, i, j, k);
                s->thl[n] += 2.0 * c;
                s->qt[n] += (14.0e-3 - s->qt[n]) * c;
            }
    return CV_LES_OK;
}

int32_t les_case_init(les_state *s, uint32_t seed) {
    double *thl0 = s->pr.mean[1], *qt0 = s->pr.mean[2], *u0 = s->pr.mean[3];
    for (int32_t k = 0; k < s->g.nz; k++) u0[k] = 0.0;
    switch (s->case_id) {
    case CV_LES_CASE_BOMEX: return init_bomex(s, seed, thl0, qt0, u0);
    case CV_LES_CASE_THERMAL: return init_thermal(s, seed, thl0, qt0, 0);
    case CV_LES_CASE_DRY: return init_thermal(s, seed, thl0, qt0, 1);
    case CV_LES_CASE_BUBBLE: return init_bubble(s, thl0, qt0);
    default: return CV_LES_ERR_CASE;
    }
}
