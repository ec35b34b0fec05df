/* The LES's memory layout, boundaries and time stepping: a low-storage third-order
 * Runge-Kutta scheme (Williamson 1980, as MicroHH uses it) with the pressure projection in
 * every stage, and a step from the CFL and diffusion limits. */
#include <math.h>
#include <string.h>
#include "les_internal.h"

#define LES_DT_CAP 60.0   /* s: no step longer, however calm */
#define LES_DT_MIN 1e-3   /* s: a shorter step means the run has blown up */
#define LES_SPEED_MAX 300.0 /* m/s: beyond it a field is not weather any more: unstable */

static const double RK_A[3] = { 0.0, -5.0 / 9.0, -153.0 / 128.0 };
static const double RK_B[3] = { 1.0 / 3.0, 15.0 / 16.0, 8.0 / 15.0 };

typedef struct { size_t ncell, nxy, nprof, nfft, nscratch, total; } les_sizes;

static int sizes_of(int32_t nx, int32_t ny, int32_t nz, les_sizes *z) {
    if (nx < 4 || ny < 4 || nz < 4 || nx > 1024 || ny > 1024 || nz > 512) return 0;
    if (!les_fft_size_ok(nx) || !les_fft_size_ok(ny)) return 0;
    z->ncell = (size_t)(nx + 2) * (size_t)(ny + 2) * (size_t)(nz + 2);
    z->nxy = (size_t)nx * (size_t)ny;
    z->nprof = (size_t)nz + 1;
    z->nfft = 2 * z->nxy * (size_t)nz;
    z->nscratch = 4 * z->nxy;
    const uint64_t doubles = 14 * (uint64_t)z->ncell + 4 * (uint64_t)z->nxy + 17 * (uint64_t)z->nprof + z->nfft + z->nscratch
                           + 3 * (uint64_t)nx + 3 * (uint64_t)ny + (uint64_t)nz * z->nxy;
    const uint64_t bytes = ((sizeof(les_state) + 7) & ~(uint64_t)7) + 8 * doubles;
    if (bytes > (uint64_t)SIZE_MAX) return 0;
    z->total = (size_t)bytes;
    return 1;
}

size_t cv_les_state_bytes(int32_t nx, int32_t ny, int32_t nz) {
    les_sizes z;
    return sizes_of(nx, ny, nz, &z) ? z.total : 0;
}

void les_ghosts(const les_grid *g, double *f, int w_like) {
    const int32_t nx = g->nx, ny = g->ny, nz = g->nz;
    for (int32_t k = 0; k < nz; k++)
        for (int32_t j = 0; j < ny; j++) {
            f[les_ix(g, -1, j, k)] = f[les_ix(g, nx - 1, j, k)];
            f[les_ix(g, nx, j, k)] = f[les_ix(g, 0, j, k)];
        }
    for (int32_t k = 0; k < nz; k++) {
        memcpy(&f[les_ix(g, -1, -1, k)], &f[les_ix(g, -1, ny - 1, k)], sizeof(double) * (size_t)(nx + 2));
        memcpy(&f[les_ix(g, -1, ny, k)], &f[les_ix(g, -1, 0, k)], sizeof(double) * (size_t)(nx + 2));
    }
    const size_t plane = (size_t)(nx + 2) * (size_t)(ny + 2);
    double *below = &f[les_ix(g, -1, -1, -1)], *top = &f[les_ix(g, -1, -1, nz)];
    if (w_like) {
        memset(below, 0, sizeof(double) * plane);
        memset(top, 0, sizeof(double) * plane);      /* the lid */
        memset(&f[les_ix(g, -1, -1, 0)], 0, sizeof(double) * plane); /* the surface */
    } else {
        memcpy(below, &f[les_ix(g, -1, -1, 0)], sizeof(double) * plane);
        memcpy(top, &f[les_ix(g, -1, -1, nz - 1)], sizeof(double) * plane);
    }
}

static les_state *state_of(void *mem) {
    les_state *s = (les_state *)mem;
    return s && s->magic == LES_MAGIC ? s : NULL;
}

static void all_ghosts(les_state *s) {
    les_ghosts(&s->g, s->u, 0);
    les_ghosts(&s->g, s->v, 0);
    les_ghosts(&s->g, s->w, 1);
    les_ghosts(&s->g, s->thl, 0);
    les_ghosts(&s->g, s->qt, 0);
}

/* ql, thv, the surface fluxes and nu of the current fields */
static void diagnostics(les_state *s) {
    all_ghosts(s);
    les_diagnose(s);
    les_surface_fluxes(s);
    les_eddy_viscosity(s);
}

int32_t cv_les_init(void *mem, size_t bytes, int32_t case_id, int32_t nx, int32_t ny, int32_t nz, uint32_t seed) {
    les_sizes z;
    if (!sizes_of(nx, ny, nz, &z)) return CV_LES_ERR_SIZE;
    if (!mem || bytes < z.total || ((uintptr_t)mem & 7u)) return CV_LES_ERR_MEMORY;
    if (case_id < 0 || case_id >= CV_LES_CASE_COUNT) return CV_LES_ERR_CASE;
    memset(mem, 0, z.total);
    les_state *s = (les_state *)mem;
    double *p = (double *)((char *)mem + ((sizeof(les_state) + 7) & ~(size_t)7));
#define TAKE(n) (p += (n), p - (n))
    double **fields[14] = { &s->u, &s->v, &s->w, &s->thl, &s->qt, &s->ut, &s->vt, &s->wt, &s->thlt, &s->qtt,
                            &s->ql, &s->thv, &s->nu, &s->pi };
    for (int f = 0; f < 14; f++) *fields[f] = TAKE(z.ncell);
    s->wthl_s = TAKE(z.nxy); s->wqt_s = TAKE(z.nxy); s->tau_x = TAKE(z.nxy); s->tau_y = TAKE(z.nxy);
    les_profiles *pr = &s->pr;
    double **profs[17] = { &pr->z, &pr->zh, &pr->rho, &pr->rhoh, &pr->exner, &pr->p, &pr->thvref, &pr->ug, &pr->vg,
                           &pr->wls, &pr->thlls, &pr->qtls, &pr->sponge, &pr->mean[0], &pr->mean[1], &pr->mean[2], &pr->mean[3] };
    for (int f = 0; f < 17; f++) *profs[f] = TAKE(z.nprof);
    s->fft_work = TAKE(z.nfft); s->fft_scratch = TAKE(z.nscratch);
    s->tw_x = TAKE(2 * (size_t)nx); s->tw_y = TAKE(2 * (size_t)ny);
    s->lambda_x = TAKE((size_t)nx); s->lambda_y = TAKE((size_t)ny); s->tri = TAKE((size_t)nz * z.nxy);
#undef TAKE
    s->case_id = case_id;
    les_grid *g = &s->g;
    double lx, ly, lz;
    les_case_extent(case_id, &lx, &ly, &lz);
    g->nx = nx; g->ny = ny; g->nz = nz;
    g->sx = nx + 2; g->sy = (nx + 2) * (ny + 2);
    g->ncell = z.ncell;
    g->off = (size_t)1 + (size_t)g->sx + (size_t)g->sy;
    g->dx = lx / nx; g->dy = ly / ny; g->dz = lz / nz;
    for (int32_t k = 0; k < nz; k++) pr->z[k] = ((double)k + 0.5) * g->dz;
    for (int32_t k = 0; k <= nz; k++) pr->zh[k] = (double)k * g->dz;
    s->magic = LES_MAGIC;
    const int32_t rc = les_case_init(s, seed);
    if (rc != CV_LES_OK) { s->magic = 0; return rc; }
    les_pressure_setup(s);
    diagnostics(s);
    return CV_LES_OK;
}

static int fields_sane(const les_state *s) {
    const les_grid *g = &s->g;
    const double *f[5] = { s->u, s->v, s->w, s->thl, s->qt };
    for (int q = 0; q < 5; q++)
        for (int32_t k = 0; k < g->nz; k++)
            for (int32_t j = 0; j < g->ny; j++) {
                const double *row = f[q] + les_ix(g, 0, j, k);
                for (int32_t i = 0; i < g->nx; i++) {
                    const double x = row[i];
                    if (!(x == x) || (q < 3 && !(fabs(x) < LES_SPEED_MAX)) || (q == 3 && !(x > 0.0 && x < 1000.0))) return 0;
                }
            }
    return 1;
}

int32_t cv_les_step(void *state, double dt_max) {
    les_state *s = state_of(state);
    if (!s) return CV_LES_ERR_STATE;
    if (!(dt_max > 0.0)) return CV_LES_ERR_ARG;
    double dt = les_dt_limit(s);
    if (dt > LES_DT_CAP) dt = LES_DT_CAP;
    if (dt > dt_max) dt = dt_max;
    if (!(dt >= LES_DT_MIN) && dt_max >= LES_DT_MIN) { s->magic = 0; return CV_LES_ERR_UNSTABLE; }
    const les_grid *g = &s->g;
    double *f[5] = { s->u, s->v, s->w, s->thl, s->qt }, *ft[5] = { s->ut, s->vt, s->wt, s->thlt, s->qtt };
    for (int stage = 0; stage < 3; stage++) {
        if (stage > 0) diagnostics(s); /* stage 0's are those left by the last step */
        les_horizontal_means(s);
        les_advect(s);
        les_diffuse(s);
        les_buoyancy(s);
        les_coriolis(s);
        les_large_scale(s);
        les_sponge(s);
        les_ghosts(g, s->ut, 0);
        les_ghosts(g, s->vt, 0);
        les_ghosts(g, s->wt, 1);
        const double dts = RK_B[stage] * dt;
        les_project(s, dts);
        const double a_next = stage < 2 ? RK_A[stage + 1] : 0.0;
        for (int q = 0; q < 5; q++)
            for (int32_t k = q == 2 ? 1 : 0; k < g->nz; k++)
                for (int32_t j = 0; j < g->ny; j++) {
                    const size_t n = les_ix(g, 0, j, k);
                    double *x = f[q] + n, *xt = ft[q] + n;
                    for (int32_t i = 0; i < g->nx; i++) {
                        x[i] += dts * xt[i];
                        xt[i] *= a_next;
                    }
                }
    }
    diagnostics(s);
    s->div_max = les_divergence_max(s);
    s->time += dt;
    s->dt_last = dt;
    s->steps++;
    if (!fields_sane(s)) { s->magic = 0; return CV_LES_ERR_UNSTABLE; }
    return CV_LES_OK;
}

double cv_les_time(const void *state) { const les_state *s = state_of((void *)state); return s ? s->time : NAN; }
int32_t cv_les_steps(const void *state) { const les_state *s = state_of((void *)state); return s ? s->steps : CV_LES_ERR_STATE; }
double cv_les_last_dt(const void *state) { const les_state *s = state_of((void *)state); return s ? s->dt_last : NAN; }

int32_t cv_les_spacing(const void *state, double *out) {
    const les_state *s = state_of((void *)state);
    if (!s) return CV_LES_ERR_STATE;
    out[0] = s->g.dx; out[1] = s->g.dy; out[2] = s->g.dz;
    return CV_LES_OK;
}

int32_t cv_les_heights(const void *state, double *out) {
    const les_state *s = state_of((void *)state);
    if (!s) return CV_LES_ERR_STATE;
    for (int32_t k = 0; k < s->g.nz; k++) out[k] = s->pr.z[k];
    return CV_LES_OK;
}

int32_t cv_les_ql(void *state, float *out) { return cv_les_field(state, -1, out); }

int32_t cv_les_field(void *state, int32_t which, float *out) {
    les_state *s = state_of(state);
    if (!s) return CV_LES_ERR_STATE;
    if (which < -1 || which > 4) return CV_LES_ERR_ARG;
    const les_grid *g = &s->g;
    size_t o = 0;
    for (int32_t k = 0; k < g->nz; k++)
        for (int32_t j = 0; j < g->ny; j++) {
            const size_t n = les_ix(g, 0, j, k);
            for (int32_t i = 0; i < g->nx; i++) {
                const size_t m = n + (size_t)i;
                double x;
                switch (which) {
                case -1: x = s->ql[m]; break;
                case 0: x = s->thl[m]; break;
                case 1: x = s->qt[m]; break;
                case 2: x = 0.5 * (s->w[m] + s->w[m + (size_t)g->sy]); break;
                case 3: x = 0.5 * (s->u[m] + s->u[m + 1]) + s->utrans; break;
                default: x = 0.5 * (s->v[m] + s->v[m + (size_t)g->sx]) + s->vtrans; break;
                }
                out[o++] = (float)x;
            }
        }
    return CV_LES_OK;
}

int32_t cv_les_set_sources(void *state, int32_t count, const double *src) {
    les_state *s = state_of(state);
    if (!s) return CV_LES_ERR_STATE;
    if (count < 0 || count > CV_LES_MAX_SOURCES || (count > 0 && !src)) return CV_LES_ERR_ARG;
    for (int32_t c = 0; c < count; c++) {
        const double *q = src + 5 * c;
        if (!(q[0] == q[0] && q[1] == q[1] && fabs(q[0]) < 1e7 && fabs(q[1]) < 1e7)) return CV_LES_ERR_ARG;
        if (!(q[2] > 0.0 && q[2] < 1e7) || !(q[3] >= 0.0 && q[3] <= 2.0) || !(q[4] >= 0.0 && q[4] <= 2e-3)) return CV_LES_ERR_ARG;
    }
    s->nsources = count;
    for (int32_t c = 0; c < count; c++) {
        les_source *d = &s->sources[c];
        d->x = src[5 * c]; d->y = src[5 * c + 1]; d->radius = src[5 * c + 2]; d->wthl = src[5 * c + 3]; d->wqt = src[5 * c + 4];
    }
    const les_grid *g = &s->g;
    const double lx = g->dx * g->nx, ly = g->dy * g->ny;
    for (int32_t j = 0; j < g->ny; j++)
        for (int32_t i = 0; i < g->nx; i++) {
            const double x = ((double)i + 0.5) * g->dx, y = ((double)j + 0.5) * g->dy;
            double a = s->wthl_bg, b = s->wqt_bg;
            for (int32_t c = 0; c < count; c++) {
                const les_source *d = &s->sources[c];
                /* nearest periodic image */
                double ddx = fmod(fabs(x - d->x), lx), ddy = fmod(fabs(y - d->y), ly);
                if (ddx > 0.5 * lx) ddx = lx - ddx;
                if (ddy > 0.5 * ly) ddy = ly - ddy;
                const double r2 = (ddx * ddx + ddy * ddy) / (d->radius * d->radius);
                const double wgt = r2 < 40.0 ? les_exp(-r2) : 0.0;
                a += d->wthl * wgt;
                b += d->wqt * wgt;
            }
            s->wthl_s[(size_t)j * (size_t)g->nx + (size_t)i] = a;
            s->wqt_s[(size_t)j * (size_t)g->nx + (size_t)i] = b;
        }
    return CV_LES_OK;
}

int32_t cv_les_sources(const void *state, double *out) {
    const les_state *s = state_of((void *)state);
    if (!s) return CV_LES_ERR_STATE;
    for (int32_t c = 0; c < s->nsources; c++) {
        const les_source *d = &s->sources[c];
        out[5 * c] = d->x; out[5 * c + 1] = d->y; out[5 * c + 2] = d->radius; out[5 * c + 3] = d->wthl; out[5 * c + 4] = d->wqt;
    }
    return s->nsources;
}

uint64_t cv_les_hash(const void *state) {
    const les_state *s = state_of((void *)state);
    if (!s) return 0;
    const les_grid *g = &s->g;
    const double *f[5] = { s->u, s->v, s->w, s->thl, s->qt };
    uint64_t h = 0xcbf29ce484222325ull;
    for (int q = 0; q < 5; q++)
        for (int32_t k = 0; k < g->nz; k++)
            for (int32_t j = 0; j < g->ny; j++) {
                const unsigned char *b = (const unsigned char *)(f[q] + les_ix(g, 0, j, k));
                for (size_t i = 0; i < sizeof(double) * (size_t)g->nx; i++) { h ^= b[i]; h *= 0x100000001b3ull; }
            }
    return h;
}

const char *cv_les_error_name(int32_t code) {
    switch (code) {
    case CV_LES_OK: return "ok";
    case CV_LES_ERR_SIZE: return "grid size not accepted (nx, ny in 4..1024 with factors 2, 3, 5 only; nz in 4..512)";
    case CV_LES_ERR_MEMORY: return "state buffer too small or not 8-byte aligned";
    case CV_LES_ERR_CASE: return "unknown case";
    case CV_LES_ERR_STATE: return "not an initialised simulation state";
    case CV_LES_ERR_UNSTABLE: return "the simulation became unstable (non-finite or runaway field); reset it";
    case CV_LES_ERR_ARG: return "argument out of range";
    default: return "unknown error";
    }
}
