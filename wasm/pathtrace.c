/* An unbiased volumetric path tracer: the ground truth for multiple scattering (model,
 * conventions and estimators in cloudview.h, "Path tracer").
 *
 * One scattering kernel serves both entry points:
 *   - pt_track     free-flight sampling by delta tracking against a piecewise-constant majorant
 *                  (per CV_BRICK^3 brick, walked with a DDA; or one global majorant);
 *   - pt_transmit  ratio tracking (with Russian roulette below CV_PT_RR_T) for shadow rays;
 *   - pt_collide   a real collision: the scattering count and the albedo weight;
 *   - pt_continue  the depth limit, Russian roulette on the throughput and HG direction sampling.
 * cv_render_pathtrace runs them in the voxel grid (with next-event estimation toward the light
 * at every real collision); cv_pathtrace_slab runs the very same functions in a plane-parallel
 * uniform slab (a scene whose majorant segment is the slab and whose extinction is 1 per unit
 * optical depth), which validates them against adding-doubling.
 *
 * Random numbers are counter based: a path's stream key is a hash of (seed, pixel, sample), its
 * k-th number the splitmix64 output of key + k * golden gamma. A pixel sample therefore does not
 * depend on which call, row order or tile computes it.
 */
#include <math.h>
#include "internal.h"

#define CV_PT_INV_4PI 0.079577471545947667884
#define CV_PT_TWO_PI 6.283185307179586476925
#define CV_PT_RR_T 0.1 /* ratio tracking: below this the transmittance estimate plays roulette */
#define CV_PT_GAMMA 0x9E3779B97F4A7C15ull

/* ---- random numbers ------------------------------------------------------------------------ */

static inline uint64_t pt_mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

typedef struct {
    uint64_t key, k;       /* stream key and counter */
    uint64_t steps;        /* tracking steps of this path (free flight, shadow rays, DDA cells) */
    uint32_t events;       /* real (scattering) collisions */
    int capped;            /* hit the step cap */
    double beta;           /* throughput */
} pt_path;

static inline void pt_start(pt_path *P, uint32_t seed, uint64_t pixel, uint64_t sample) {
    P->key = pt_mix(pt_mix(pt_mix((uint64_t)seed ^ 0x6A09E667F3BCC909ull) ^ pixel) ^ (sample * CV_PT_GAMMA));
    P->k = 0;
    P->steps = 0;
    P->events = 0;
    P->capped = 0;
    P->beta = 1.0;
}

static inline uint64_t pt_next(pt_path *P) { return pt_mix(P->key + (++P->k) * CV_PT_GAMMA); }

/* Uniform in [0, 1) and in (0, 1] (53 bits). */
static inline double pt_u01(pt_path *P) { return (double)(pt_next(P) >> 11) * 0x1p-53; }
static inline double pt_u01_open(pt_path *P) { return (double)((pt_next(P) >> 11) + 1) * 0x1p-53; }

/* ---- the scene: a voxel grid or a slab ----------------------------------------------------- */

typedef struct {
    int slab;               /* 1: plane-parallel slab z in [0, tau], extinction 1 */
    /* grid (world units; the box is [-e, e]) */
    const float *rho;
    int32_t n[3];
    uint32_t sy, sz;        /* index strides */
    double e[3], inv_h[3];
    double sigma_t;
    /* majorant cells: cn[] cells of cell[] voxels; mu = sigma_t * maj[cell] (maj NULL: gmax) */
    const float *maj;
    int32_t cn[3];
    uint32_t csy, csz;
    double cell[3];
    double gmax;
    /* slab */
    double tau;
    /* optics and limits */
    double albedo, g;
    int32_t max_depth;      /* scattering events allowed; 0: unlimited */
    int32_t stop_after;     /* pt_continue ends a path after this many events (0: never) */
    uint64_t max_steps;
} pt_scene;


/* Extinction at o + t d. */
static inline double pt_sigma(const pt_scene *S, const double o[3], const double d[3], double t) {
    if (S->slab) return 1.0;
    int32_t i0[3], di[3];
    double f[3];
    for (int a = 0; a < 3; a++)
        cv_texel((o[a] + t * d[a] + S->e[a]) * S->inv_h[a] - 0.5, S->n[a], &i0[a], &di[a], &f[a]);
    const float *p = S->rho + ((uint32_t)i0[0] + S->sy * (uint32_t)i0[1] + S->sz * (uint32_t)i0[2]);
    return S->sigma_t * cv_trilinear(p, (uint32_t)di[0], (uint32_t)di[1] * S->sy, (uint32_t)di[2] * S->sz, f[0], f[1], f[2]);
}

/* ---- majorant segments: a DDA over the majorant cells (or the slab's one segment) --------- */

typedef struct {
    double qo[3], inv[3];   /* voxel coordinates of the origin; 1 / (d / h) (0 where d_a = 0) */
    int32_t c[3], dir[3];
    double t, tend;
    int done;
} pt_seg;

static void seg_init(const pt_scene *S, pt_seg *G, const double o[3], const double d[3], double t0, double t1) {
    G->t = t0;
    G->tend = t1;
    G->done = !(t1 > t0);
    if (S->slab || G->done) return;
    for (int a = 0; a < 3; a++) {
        const double qd = d[a] * S->inv_h[a];
        G->qo[a] = (o[a] + S->e[a]) * S->inv_h[a];
        G->inv[a] = qd != 0.0 ? 1.0 / qd : 0.0;
        G->dir[a] = qd > 0.0 ? 1 : qd < 0.0 ? -1 : 0;
        /* The cell of the segment's first point (rounding may put it just outside: clamp). */
        const double q = G->qo[a] + t0 * qd;
        double c = floor(q / S->cell[a]);
        if (!(c >= 0.0)) c = 0.0;
        if (c > (double)(S->cn[a] - 1)) c = (double)(S->cn[a] - 1);
        G->c[a] = (int32_t)c;
    }
}

/* The next segment [*a, *b] of constant majorant *mu; 0 when the ray has ended. */
static inline int seg_next(const pt_scene *S, pt_seg *G, double *a, double *b, double *mu) {
    if (G->done) return 0;
    if (S->slab) {
        *a = G->t; *b = G->tend; *mu = 1.0;
        G->done = 1;
        return 1;
    }
    /* The exit of the current cell: the nearest boundary ahead, computed from the cell index
     * (no accumulated increments). */
    double tn = G->tend;
    int axis = -1;
    for (int k = 0; k < 3; k++) {
        if (!G->dir[k]) continue;
        const double bound = (double)(G->c[k] + (G->dir[k] > 0)) * S->cell[k];
        const double tk = (bound - G->qo[k]) * G->inv[k];
        if (tk < tn) { tn = tk; axis = k; }
    }
    *a = G->t;
    *b = tn > G->t ? tn : G->t;
    *mu = S->sigma_t * (S->maj ? (double)S->maj[(uint32_t)G->c[0] + S->csy * (uint32_t)G->c[1] + S->csz * (uint32_t)G->c[2]]
                               : S->gmax);
    G->t = *b;
    if (axis < 0) {
        G->done = 1;
    } else {
        G->c[axis] += G->dir[axis];
        if (G->c[axis] < 0 || G->c[axis] >= S->cn[axis]) G->done = 1;
    }
    return 1;
}

/* ---- the scattering kernel (shared by the grid and the slab) ------------------------------- */

/* Delta tracking from o along d over t in [t0, t1]: 1 and *t_hit at a real collision, 0 when
 * the ray reaches t1 (leaves the medium), -1 at the step cap. */
static int pt_track(const pt_scene *S, pt_path *P, const double o[3], const double d[3], double t0,
                    double t1, double *t_hit) {
    pt_seg G;
    seg_init(S, &G, o, d, t0, t1);
    double a, b, mu;
    double tau = -log(pt_u01_open(P)); /* optical depth (in majorant units) to the next tentative collision */
    while (seg_next(S, &G, &a, &b, &mu)) {
        if (++P->steps > S->max_steps) { P->capped = 1; return -1; }
        if (!(mu > 0.0)) continue;
        double t = a;
        for (;;) {
            const double dt = tau / mu;
            if (!(dt < b - t)) { /* beyond this segment: carry the rest of tau over */
                tau -= (b - t) * mu;
                if (tau < 0.0) tau = 0.0;
                break;
            }
            t += dt;
            if (++P->steps > S->max_steps) { P->capped = 1; return -1; }
            const double sig = pt_sigma(S, o, d, t);
            if (sig >= mu || pt_u01(P) * mu < sig) { *t_hit = t; return 1; }
            tau = -log(pt_u01_open(P)); /* null collision */
        }
    }
    return 0;
}

/* Ratio tracking from o along d over t in [t0, t1]: an unbiased estimate of the transmittance
 * (the product of 1 - sigma / mu over tentative collisions; below CV_PT_RR_T it survives with
 * probability T / CV_PT_RR_T and is then set to CV_PT_RR_T). Sets P->capped at the step cap. */
static double pt_transmit(const pt_scene *S, pt_path *P, const double o[3], const double d[3], double t0,
                          double t1) {
    pt_seg G;
    seg_init(S, &G, o, d, t0, t1);
    double a, b, mu, T = 1.0;
    while (seg_next(S, &G, &a, &b, &mu)) {
        if (++P->steps > S->max_steps) { P->capped = 1; return 0.0; }
        if (!(mu > 0.0)) continue;
        double t = a;
        for (;;) {
            t += -log(pt_u01_open(P)) / mu;
            if (!(t < b)) break;
            if (++P->steps > S->max_steps) { P->capped = 1; return 0.0; }
            const double sig = pt_sigma(S, o, d, t);
            if (sig >= mu) return 0.0;
            T *= 1.0 - sig / mu;
            if (T < CV_PT_RR_T) {
                if (pt_u01(P) * CV_PT_RR_T >= T) return 0.0;
                T = CV_PT_RR_T;
            }
        }
    }
    return T;
}

/* A real collision: one more scattering event, throughput times the albedo. */
static inline void pt_collide(const pt_scene *S, pt_path *P) {
    P->events++;
    P->beta *= S->albedo;
}

/* The HG phase function p(cos, g) (per steradian). */
static inline double pt_phase(double g, double cos_t) {
    const double q = (1.0 + g * g) - 2.0 * g * cos_t;
    return (1.0 - g * g) * CV_PT_INV_4PI / (q * sqrt(q));
}

/* Samples cos(theta) from the HG distribution p(cos) = (1 - g^2) / (2 (1 + g^2 - 2 g cos)^1.5)
 * by inverting its CDF exactly: with xi = 2 u - 1 the classic inverse
 * (1 + g^2 - ((1 - g^2) / (1 + g xi))^2) / (2 g), rewritten without the division by g:
 * cos = (2 xi (1 + g^2) + g (xi^2 + 3) + g^3 (xi^2 - 1)) / (2 (1 + g xi)^2), which is
 * exactly xi at g = 0 (isotropic; taken separately) and has no cancellation for small g. */
static inline double pt_sample_hg_cos(double g, double u) {
    const double xi = 2.0 * u - 1.0;
    if (g == 0.0) return xi;
    const double D = 1.0 + g * xi;
    const double c = (2.0 * xi * (1.0 + g * g) + g * (xi * xi + 3.0) + g * g * g * (xi * xi - 1.0)) / (2.0 * D * D);
    return c < -1.0 ? -1.0 : c > 1.0 ? 1.0 : c;
}

/* d <- a direction at cos(theta) = c from d, azimuth 2 pi u (Duff et al. 2017 basis). */
static void pt_rotate(double d[3], double c, double u) {
    const double s = sqrt(fmax(0.0, 1.0 - c * c)), phi = CV_PT_TWO_PI * u;
    const double sx = s * cos(phi), sy = s * sin(phi);
    const double sign = d[2] >= 0.0 ? 1.0 : -1.0;
    const double a = -1.0 / (sign + d[2]), b = d[0] * d[1] * a;
    const double t[3] = {1.0 + sign * d[0] * d[0] * a, sign * b, -sign * d[0]};
    const double bb[3] = {b, sign + d[1] * d[1] * a, -d[1]};
    double w[3];
    for (int k = 0; k < 3; k++) w[k] = sx * t[k] + sy * bb[k] + c * d[k];
    const double len = 1.0 / sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int k = 0; k < 3; k++) d[k] = w[k] * len;
}

/* After a real collision (and its next-event estimate): 0 ends the path (S->stop_after events
 * reached, or Russian roulette: the path survives with probability min(1, beta), its throughput
 * then divided by that), else samples the next direction from HG around d and returns 1. */
static int pt_continue(const pt_scene *S, pt_path *P, double d[3]) {
    if (S->stop_after && P->events >= (uint32_t)S->stop_after) return 0;
    if (!(P->beta > 0.0)) return 0;
    if (P->beta < 1.0) {
        if (pt_u01(P) >= P->beta) return 0;
        P->beta = 1.0;
    }
    const double c = pt_sample_hg_cos(S->g, pt_u01(P));
    pt_rotate(d, c, pt_u01(P));
    return 1;
}

/* ---- the grid: camera paths with next-event estimation ------------------------------------- */

/* Part of the ray o + t d (t >= 0) inside the box [-e, e]; 0 when it misses. */
static int pt_box(const pt_scene *S, const double o[3], const double d[3], double *t0, double *t1) {
    double a = 0.0, b = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0.0) {
            if (o[k] < -S->e[k] || o[k] > S->e[k]) return 0;
            continue;
        }
        const double inv = 1.0 / d[k];
        double ta = (-S->e[k] - o[k]) * inv, tb = (S->e[k] - o[k]) * inv;
        if (ta > tb) { const double s = ta; ta = tb; tb = s; }
        if (ta > a) a = ta;
        if (tb < b) b = tb;
    }
    if (!(a <= b)) return 0;
    *t0 = a;
    *t1 = b;
    return 1;
}

/* Distance from x (inside the box, up to rounding) along d to the box's boundary (>= 0). */
static double pt_exit(const pt_scene *S, const double x[3], const double d[3]) {
    double t = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (d[k] > 0.0) t = fmin(t, (S->e[k] - x[k]) / d[k]);
        else if (d[k] < 0.0) t = fmin(t, (-S->e[k] - x[k]) / d[k]);
    }
    return t > 0.0 ? t : 0.0;
}

/* Next-event estimate at x for a path travelling along d: E(x) p(cos) T(x -> light). */
static double pt_nee(const pt_scene *S, pt_path *P, const cv_medium_t *md, const double x[3], const double d[3]) {
    double E, cos_t, w[3], tmax;
    if (md->point) {
        const double r[3] = {x[0] - md->pos[0], x[1] - md->pos[1], x[2] - md->pos[2]};
        const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2], len = sqrt(r2);
        E = md->power / (r2 > CV_MEDIUM_MIN_R2 ? r2 : CV_MEDIUM_MIN_R2);
        /* the light travels along r / len; toward the camera is -d (cos = 0 at x = L) */
        cos_t = len > 0.0 ? -(r[0] * d[0] + r[1] * d[1] + r[2] * d[2]) / len : 0.0;
        if (!(len > 0.0)) return E * pt_phase(S->g, cos_t); /* the light sits at x */
        for (int k = 0; k < 3; k++) w[k] = -r[k] / len;
        tmax = pt_exit(S, x, w);
        if (len < tmax) tmax = len;
    } else {
        E = md->power;
        cos_t = -(md->travel[0] * d[0] + md->travel[1] * d[1] + md->travel[2] * d[2]);
        for (int k = 0; k < 3; k++) w[k] = -md->travel[k];
        tmax = pt_exit(S, x, w);
    }
    const double f = E * pt_phase(S->g, cos_t);
    if (!(f > 0.0)) return 0.0;
    return f * pt_transmit(S, P, x, w, 0.0, tmax);
}

/* One camera path: *L gets the radiance scattered by the cloud (before the light colour: sun
 * or point light by NEE, the sky A on leaving after a scattering), *esc 1 when the primary ray
 * leaves unscattered (it then sees the background). */
static void pt_camera_path(const pt_scene *S, pt_path *P, const cv_medium_t *md, const double eye[3],
                           const double dir[3], double *L, double *esc) {
    double o[3] = {eye[0], eye[1], eye[2]}, d[3] = {dir[0], dir[1], dir[2]};
    double t0, t1, t;
    *L = 0.0;
    *esc = 0.0;
    if (!pt_box(S, o, d, &t0, &t1)) { *esc = 1.0; return; }
    for (;;) {
        const int hit = pt_track(S, P, o, d, t0, t1, &t);
        if (hit < 0) return;
        if (hit == 0) {
            if (P->events == 0) *esc = 1.0;
            else *L += P->beta * md->ambient;
            return;
        }
        for (int k = 0; k < 3; k++) o[k] += t * d[k];
        pt_collide(S, P);
        if (md->power > 0.0 && P->beta > 0.0) *L += P->beta * pt_nee(S, P, md, o, d);
        if (P->capped || !pt_continue(S, P, d)) return;
        t0 = 0.0;
        t1 = pt_exit(S, o, d);
    }
}

uint32_t cv_pathtrace_majorant_count(int32_t nx, int32_t ny, int32_t nz) { return cv_brick_count(nx, ny, nz); }

int32_t cv_pathtrace_majorants(const float *density, int32_t nx, int32_t ny, int32_t nz, float *majorants) {
    if (!density || !majorants) return CV_ERR_NULL;
    const uint32_t nb = cv_brick_count(nx, ny, nz);
    if (!nb) return CV_ERR_DIMS;
    const int32_t bn[3] = {(int32_t)(((uint32_t)nx + CV_BRICK - 1) / CV_BRICK),
                           (int32_t)(((uint32_t)ny + CV_BRICK - 1) / CV_BRICK),
                           (int32_t)(((uint32_t)nz + CV_BRICK - 1) / CV_BRICK)};
    const int32_t n[3] = {nx, ny, nz};
    const uint32_t sy = (uint32_t)nx, sz = (uint32_t)nx * (uint32_t)ny;
    uint32_t b = 0;
    for (int32_t bz = 0; bz < bn[2]; bz++) {
        for (int32_t by = 0; by < bn[1]; by++) {
            for (int32_t bx = 0; bx < bn[0]; bx++, b++) {
                /* Voxels 8 b - 1 .. 8 b + 8: every trilinear sample in the brick's region
                 * (voxel coordinates [8 b, 8 b + 8], with half a voxel to spare) reads only these. */
                const int32_t c[3] = {bx, by, bz};
                int32_t lo[3], hi[3];
                for (int a = 0; a < 3; a++) {
                    lo[a] = CV_BRICK * c[a] - 1;
                    hi[a] = CV_BRICK * c[a] + CV_BRICK;
                    if (lo[a] < 0) lo[a] = 0;
                    if (hi[a] > n[a] - 1) hi[a] = n[a] - 1;
                }
                float m = 0.0f;
                for (int32_t k = lo[2]; k <= hi[2]; k++) {
                    for (int32_t j = lo[1]; j <= hi[1]; j++) {
                        const float *row = density + sy * (uint32_t)j + sz * (uint32_t)k;
                        for (int32_t i = lo[0]; i <= hi[0]; i++) {
                            const float v = cv_clamp_density(row[i]);
                            m = v > m ? v : m;
                        }
                    }
                }
                majorants[b] = m;
            }
        }
    }
    return CV_OK;
}

int32_t cv_render_pathtrace(const float *density, int32_t nx, int32_t ny, int32_t nz, const double *spacing,
                            const float *majorants, const double *view, const double *medium,
                            int32_t width, int32_t height, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
                            uint32_t seed, uint32_t spp_begin, uint32_t spp_count, int32_t max_depth,
                            float *accum, float *accum_sq, double *stats) {
    if (!density || !view || !medium || !accum) return CV_ERR_NULL;
    const uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return CV_ERR_DIMS;
    if (width < 1 || height < 1 || (int64_t)width * (int64_t)height > CV_RENDER_MAX_PIXELS) return CV_ERR_IMAGE;
    double h[3];
    int32_t err = cv_voxel_sizes(nx, ny, nz, spacing, h);
    if (err) return err;
    cv_view_t cam;
    err = cv_parse_view(view, &cam);
    if (err) return err;
    /* Validated as cv_render_physical does (ms, medium[8], may also be 2 there, the
     * multiple-scattering volume; the path tracer ignores ms). */
    double med[CV_MEDIUM_DOUBLES];
    for (int q = 0; q < CV_MEDIUM_DOUBLES; q++) med[q] = medium[q];
    if (med[CV_MEDIUM_MS] == 2.0) med[CV_MEDIUM_MS] = 0.0;
    cv_medium_t md;
    err = cv_parse_medium(med, &md);
    if (err) return err;
    if (!(0 <= x0 && x0 <= x1 && x1 <= width && 0 <= y0 && y0 <= y1 && y1 <= height)) return CV_ERR_PARAM;
    if (max_depth < 0 || (uint64_t)spp_begin + spp_count > UINT32_MAX) return CV_ERR_PARAM;
    const uint32_t nb = cv_brick_count(nx, ny, nz);
    if (majorants) {
        for (uint32_t b = 0; b < nb; b++) {
            if (!(majorants[b] >= 0.0f && majorants[b] <= 1.0f)) return CV_ERR_PARAM;
        }
    }

    pt_scene S = {0};
    S.slab = 0;
    S.rho = density;
    S.n[0] = nx; S.n[1] = ny; S.n[2] = nz;
    S.sy = (uint32_t)nx;
    S.sz = (uint32_t)nx * (uint32_t)ny;
    for (int a = 0; a < 3; a++) {
        S.e[a] = (double)S.n[a] * h[a] * 0.5;
        S.inv_h[a] = 1.0 / h[a];
    }
    S.sigma_t = md.sigma_t;
    S.albedo = md.albedo;
    S.g = md.g;
    S.max_depth = max_depth;
    S.stop_after = max_depth; /* the light is collected by NEE: nothing to gain after the last event */
    S.max_steps = CV_PATHTRACE_MAX_STEPS;
    if (majorants) {
        S.maj = majorants;
        for (int a = 0; a < 3; a++) {
            S.cn[a] = (int32_t)(((uint32_t)S.n[a] + CV_BRICK - 1) / CV_BRICK);
            S.cell[a] = CV_BRICK;
        }
        S.csy = (uint32_t)S.cn[0];
        S.csz = (uint32_t)S.cn[0] * (uint32_t)S.cn[1];
    } else {
        /* One cell, the whole box, with the largest density as its majorant. */
        float m = 0.0f;
        for (uint32_t i = 0; i < n; i++) {
            const float v = cv_clamp_density(density[i]);
            m = v > m ? v : m;
        }
        S.gmax = m;
        for (int a = 0; a < 3; a++) {
            S.cn[a] = 1;
            S.cell[a] = (double)S.n[a];
        }
        S.csy = S.csz = 1;
    }

    const double aspect = (double)height / (double)width;
    double paths = 0.0, capped = 0.0, events = 0.0, steps = 0.0;
    for (int32_t py = y0; py < y1; py++) {
        const double sy = (1.0 - 2.0 * ((double)py + 0.5) / (double)height) * cam.tan_half * aspect;
        for (int32_t px = x0; px < x1; px++) {
            /* The pixel centre's ray, as cv_render and cv_render_physical build it. */
            const double sx = (2.0 * ((double)px + 0.5) / (double)width - 1.0) * cam.tan_half;
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = cam.f[k] + sx * cam.r[k] + sy * cam.v[k];
            const double inv = 1.0 / sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int k = 0; k < 3; k++) d[k] *= inv;
            const uint64_t pixel = (uint64_t)py * (uint64_t)width + (uint64_t)px;
            float *acc = accum + 3 * pixel;
            float *acc2 = accum_sq ? accum_sq + 3 * pixel : NULL;
            for (uint32_t s = spp_begin; s < spp_begin + spp_count; s++) {
                pt_path P;
                pt_start(&P, seed, pixel, s);
                double L, esc;
                pt_camera_path(&S, &P, &md, cam.eye, d, &L, &esc);
                for (int c = 0; c < 3; c++) {
                    const double v = L * cam.col[c] + esc * cam.bg[c];
                    acc[c] += (float)v;
                    if (acc2) acc2[c] += (float)(v * v);
                }
                paths += 1.0;
                capped += P.capped ? 1.0 : 0.0;
                events += (double)P.events;
                steps += (double)P.steps;
            }
        }
    }
    if (stats) {
        stats[0] = paths;
        stats[1] = capped;
        stats[2] = events;
        stats[3] = steps;
    }
    return CV_OK;
}

/* ---- the slab: the same kernel, photons from the top --------------------------------------- */

int32_t cv_pathtrace_slab(double tau, double albedo, double g, double mu0, uint32_t photons, uint32_t seed,
                          int32_t max_depth, double *out) {
    if (!out) return CV_ERR_NULL;
    if (!(tau >= 0.0 && tau <= CV_PATHTRACE_MAX_TAU) || !(albedo >= 0.0 && albedo <= 1.0) || !(fabs(g) < 1.0) ||
        !(mu0 > 0.0 && mu0 <= 1.0) || photons < 1 || max_depth < 0) {
        return CV_ERR_PARAM;
    }
    pt_scene S = {0};
    S.slab = 1;
    S.tau = tau;
    S.albedo = albedo;
    S.g = g;
    S.max_depth = max_depth;
    S.max_steps = CV_PATHTRACE_MAX_STEPS;
    double sum[3] = {0.0, 0.0, 0.0}, sq[3] = {0.0, 0.0, 0.0}, capped = 0.0, events = 0.0;
    for (uint32_t i = 0; i < photons; i++) {
        pt_path P;
        pt_start(&P, seed, i, 0);
        /* Optical depth from the top z = tau down to z = 0; the beam enters going down. */
        double o[3] = {0.0, 0.0, tau};
        double d[3] = {sqrt(fmax(0.0, 1.0 - mu0 * mu0)), 0.0, -mu0};
        int where = -1; /* 0 reflected, 1 diffusely transmitted, 2 directly transmitted */
        for (;;) {
            const double tmax = d[2] < 0.0 ? o[2] / -d[2] : d[2] > 0.0 ? (tau - o[2]) / d[2] : INFINITY;
            double t;
            const int hit = pt_track(&S, &P, o, d, 0.0, tmax > 0.0 ? tmax : 0.0, &t);
            if (hit < 0) break;
            if (hit == 0) {
                where = d[2] > 0.0 ? 0 : P.events == 0 ? 2 : 1;
                break;
            }
            for (int k = 0; k < 3; k++) o[k] += t * d[k];
            if (o[2] < 0.0) o[2] = 0.0;
            if (o[2] > tau) o[2] = tau;
            /* Photons are tallied when they leave: a collision beyond the depth limit absorbs. */
            if (S.max_depth && P.events >= (uint32_t)S.max_depth) break;
            pt_collide(&S, &P);
            if (!pt_continue(&S, &P, d)) break;
        }
        if (where >= 0) {
            sum[where] += P.beta;
            sq[where] += P.beta * P.beta;
        }
        capped += P.capped ? 1.0 : 0.0;
        events += (double)P.events;
    }
    const double N = (double)photons;
    for (int k = 0; k < 3; k++) {
        const double m = sum[k] / N;
        const double var = sq[k] / N - m * m;
        out[k] = m;
        out[3 + k] = photons > 1 && var > 0.0 ? sqrt(var / (N - 1.0)) : 0.0;
    }
    out[6] = capped;
    out[7] = events / N;
    return CV_OK;
}
