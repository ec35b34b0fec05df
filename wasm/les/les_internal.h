/* The LES's state and the helpers its rooms share. Not part of the API. */
#ifndef CLOUDVIEW_LES_INTERNAL_H
#define CLOUDVIEW_LES_INTERNAL_H

#include "les.h"

/* Physical constants (SI) */
#define LES_G 9.81          /* gravity (m s-2) */
#define LES_RD 287.04       /* gas constant of dry air (J kg-1 K-1) */
#define LES_RV 461.5        /* gas constant of water vapour */
#define LES_CP 1005.0       /* heat capacity of dry air at constant pressure */
#define LES_LV 2.5e6        /* latent heat of vaporisation (J kg-1) */
#define LES_P00 1.0e5       /* reference pressure of the potential temperature (Pa) */
#define LES_EP (LES_RD / LES_RV)
#define LES_KAPPA 0.4       /* von Karman */

#define LES_MAGIC 0x4c455331u /* "LES1" */

/* A cell-centred or staggered field with one ghost cell on every side: index (i, j, k) for
 * i in [-1, nx], j in [-1, ny], k in [-1, nz]. */
typedef struct {
    int32_t nx, ny, nz;
    int32_t sx, sy;          /* strides of i and j are 1 and sx; of k, sy */
    size_t ncell;            /* (nx+2)(ny+2)(nz+2) */
    size_t off;              /* index of (0, 0, 0) */
    double dx, dy, dz;
} les_grid;

static inline size_t les_ix(const les_grid *g, int32_t i, int32_t j, int32_t k) {
    return g->off + (size_t)((ptrdiff_t)i + (ptrdiff_t)j * g->sx + (ptrdiff_t)k * g->sy);
}

/* Profiles of the reference state and the forcings, per level (centre k) or face (kh: the
 * face below centre k, kh = 0 the surface, kh = nz the top). */
typedef struct {
    double *z, *zh;          /* heights of centres [nz] and faces [nz+1] */
    double *rho, *rhoh;      /* reference density at centres and faces */
    double *exner, *p;       /* Exner function and pressure at centres */
    double *thvref;          /* reference virtual potential temperature */
    double *ug, *vg;         /* geostrophic wind (ground-relative) */
    double *wls;             /* large-scale vertical velocity at centres */
    double *thlls, *qtls;    /* large-scale tendencies of thl (K/s) and qt (1/s) */
    double *sponge;          /* sponge rate (1/s) at centres */
    double *mean[4];         /* scratch: horizontal means of u, v, thl, qt */
} les_profiles;

typedef struct {
    double x, y, radius, wthl, wqt;
} les_source;

typedef struct {
    uint32_t magic;
    int32_t case_id;
    les_grid g;
    les_profiles pr;
    /* prognostic fields (u relative to the grid, which moves at utrans, vtrans) and their
     * accumulated RK3 tendencies */
    double *u, *v, *w, *thl, *qt;
    double *ut, *vt, *wt, *thlt, *qtt;
    /* diagnostics: cloud water, virtual potential temperature, eddy viscosity, pressure */
    double *ql, *thv, *nu, *pi;
    /* surface fluxes per column [nx ny]: w'thl' (K m/s), w'qt' (m/s) */
    double *wthl_s, *wqt_s;
    /* surface momentum fluxes u'w' at the u points, v'w' at the v points [nx ny] */
    double *tau_x, *tau_y;
    /* pressure solver: complex work [2 nx ny nz], FFT scratch, twiddles, eigenvalues */
    double *fft_work, *fft_scratch, *tw_x, *tw_y, *lambda_x, *lambda_y;
    double *tri;             /* the tridiagonal solves' modified upper diagonals [nz nx ny] */
    /* case constants */
    double utrans, vtrans, fc, ustar, cd, z0;
    double ustar_eff;        /* friction velocity of the last surface-flux update */
    double wthl_bg, wqt_bg;  /* background surface fluxes (thermal) */
    int32_t nsources;
    les_source sources[CV_LES_MAX_SOURCES];
    /* time */
    double time, dt_last, div_max;
    int32_t steps;
} les_state;

/* ---- les_math.c: deterministic exp, log, pow, sin, cos ---- */
double les_exp(double x);
double les_log(double x);
double les_pow(double x, double a);
void les_sincos(double x, double *s, double *c);

/* ---- thermo.c ---- */
/* Saturation specific humidity over water (Clausius-Clapeyron with constant L). */
double les_qsat(double p, double T);
/* Saturation adjustment: ql for given thl, qt at pressure p and Exner function exner. */
double les_sat_adjust(double thl, double qt, double p, double exner);
/* Virtual potential temperature from thl, qt, ql at Exner exner. */
double les_thv(double thl, double qt, double ql, double exner);
/* The reference state (rho, rhoh, exner, p, thvref) from the initial profiles thl0, qt0 and
 * the surface pressure ps, by hydrostatic integration. */
void les_base_state(les_state *s, const double *thl0, const double *qt0, double ps);
/* ql and thv everywhere (interior cells). */
void les_diagnose(les_state *s);
/* Buoyancy tendency of w. */
void les_buoyancy(les_state *s);

/* ---- advection.c / diffusion.c ---- */
void les_advect(les_state *s);
void les_eddy_viscosity(les_state *s);
void les_diffuse(les_state *s);
/* Largest stable dt for the diffusion (uses nu) and the advection (CFL). */
double les_dt_limit(const les_state *s);

/* ---- pressure.c / fft.c ---- */
void les_fft_twiddles(double *tw, int32_t n);
/* In-place complex FFT of n vectors of `batch` contiguous complex values each (every
 * component transformed alike), sign -1 forward, +1 inverse (unnormalised); scratch holds
 * 4 n batch doubles. */
void les_fft(double *data, int32_t n, size_t batch, const double *tw, int sign, double *scratch);
int les_fft_size_ok(int32_t n);
void les_pressure_setup(les_state *s);
/* Makes (ut + u / dtsub, ...) divergence free (anelastic: div(rho u) = 0). */
void les_project(les_state *s, double dtsub);
double les_divergence_max(const les_state *s);

/* ---- forcing.c ---- */
void les_coriolis(les_state *s);
void les_large_scale(les_state *s);
void les_sponge(les_state *s);
void les_surface_fluxes(les_state *s);
void les_horizontal_means(les_state *s);

/* ---- boundaries (les.c) ---- */
void les_ghosts(const les_grid *g, double *f, int w_like);

/* ---- cases.c ---- */
int32_t les_case_init(les_state *s, uint32_t seed);
void les_case_extent(int32_t case_id, double *lx, double *ly, double *lz);

/* A small deterministic generator (SplitMix64) for the initial perturbations. */
static inline uint64_t les_rand_next(uint64_t *st) {
    uint64_t z = (*st += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
/* Uniform in [-1, 1). */
static inline double les_rand_sym(uint64_t *st) {
    return (double)(les_rand_next(st) >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

#endif
