/* The CPU reference renderer: ray marching with front-to-back compositing (see cloudview.h,
 * "CPU reference renderer", for the full definition). The WebGL2 fragment shader in
 * src/render/ does the same math in float; this is the double-precision reference.
 *
 * Per pixel: a ray from the eye, samples at fixed distances t_m = (m + jitter) ds, each one
 * trilinear in density and light (clamp-to-edge), opacity corrected from the per-voxel-length
 * value to the step: alpha = 1 - (1 - rho)^(ds / h). Only the sub-box of voxels with rho > 0
 * (grown by one voxel, which is more than the half-voxel reach of the trilinear filter) is
 * marched: the samples sit at fixed t_m, so this skips exactly the samples with rho = 0.
 *
 * The step ds is the ray's own (ray_step): the lattice step 2 |e| / slices, shortened where the
 * voxels are uneven so that no axis advances more than about one voxel per step (a forecast
 * grid's thin levels, seen at a grazing angle, would otherwise get a few samples per layer,
 * their count toggling from pixel to pixel: a cross-hatch under per-pixel jitter). For cubic
 * voxels the step is always the lattice step. An optically thick step is marched in parts
 * (substeps, march_ray). See docs/sampling.md.
 */
#include <math.h>
#include "internal.h"

#define CV_RENDER_STOP 0.995      /* early ray termination: accumulated opacity */
#define CV_RENDER_TAU_MAX 0.5     /* a step of more optical depth is marched in parts (substeps) */
#define CV_RENDER_MAX_SUBSTEPS 64 /* at most this many parts */

typedef struct { double x, y, z; } vec3;

static inline vec3 v3(double x, double y, double z) { vec3 v = {x, y, z}; return v; }
static inline vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline double v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3 v3_scale(vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }

typedef struct {
    const float *rho, *light;
    int32_t nx, ny, nz;
    uint32_t nxy;
    vec3 e;        /* half extents of the box */
    vec3 inv2e;    /* 1 / (2 e): world -> texture coordinates */
    double lo[3], hi[3]; /* the marched sub-box (within the box) */
    int empty;     /* no voxel has rho > 0 */
} volume;

typedef struct {
    vec3 eye, f, r, v;
    double tan_half, aspect; /* tan(fov / 2) and H / W */
    double ds, jitter;       /* lattice step 2 |e| / slices, sample offset */
    double h[3];             /* voxel sizes: the thesis opacity exponent is ds / cv_chord(h, d) */
    double inv_h[3];         /* 1 / h per axis */
    double inv_hmax;         /* 1 / max(h) */
    int32_t max_samples;     /* per ray: more than ray_step allows, with the last (a guard, never reached) */
    double col[3], bg[3];    /* colour * intensity, background */
} camera;

/* Index bounds of the voxels with clamp(rho) > 0, grown by one voxel and clipped to the grid,
 * as a world-space box. */
static void find_sub_box(volume *vol, const double h[3]) {
    int32_t lo[3] = {vol->nx, vol->ny, vol->nz}, hi[3] = {-1, -1, -1};
    uint32_t idx = 0;
    for (int32_t k = 0; k < vol->nz; k++) {
        for (int32_t j = 0; j < vol->ny; j++, idx += (uint32_t)vol->nx) {
            const float *row = vol->rho + idx;
            int32_t first = -1, last = -1;
            for (int32_t i = 0; i < vol->nx; i++) {
                if (cv_clamp_density(row[i]) > 0.0f) { first = i; break; }
            }
            if (first < 0) continue;
            for (int32_t i = vol->nx - 1; i >= first; i--) {
                if (cv_clamp_density(row[i]) > 0.0f) { last = i; break; }
            }
            if (first < lo[0]) lo[0] = first;
            if (last > hi[0]) hi[0] = last;
            if (j < lo[1]) lo[1] = j;
            if (j > hi[1]) hi[1] = j;
            if (k < lo[2]) lo[2] = k;
            if (k > hi[2]) hi[2] = k;
        }
    }
    vol->empty = hi[0] < 0;
    if (vol->empty) return;
    const int32_t n[3] = {vol->nx, vol->ny, vol->nz};
    const double e[3] = {vol->e.x, vol->e.y, vol->e.z};
    for (int a = 0; a < 3; a++) {
        int32_t a0 = lo[a] > 0 ? lo[a] - 1 : 0;
        int32_t a1 = hi[a] < n[a] - 1 ? hi[a] + 1 : n[a] - 1;
        /* Voxel i spans [i h - e, (i + 1) h - e]; the outer faces are exactly -e and e. */
        vol->lo[a] = a0 == 0 ? -e[a] : (double)a0 * h[a] - e[a];
        vol->hi[a] = a1 == n[a] - 1 ? e[a] : (double)(a1 + 1) * h[a] - e[a];
    }
}

/* Slab method: the part of the ray eye + t d (t >= 0) inside [lo, hi]; 0 when it misses. */
static int intersect(vec3 o, vec3 d, const double lo[3], const double hi[3], double *t0, double *t1) {
    const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
    double a = 0.0, b = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (dd[k] == 0.0) {
            if (oo[k] < lo[k] || oo[k] > hi[k]) return 0;
            continue;
        }
        double inv = 1.0 / dd[k];
        double ta = (lo[k] - oo[k]) * inv, tb = (hi[k] - oo[k]) * inv;
        if (ta > tb) { double s = ta; ta = tb; tb = s; }
        if (ta > a) a = ta;
        if (tb < b) b = tb;
    }
    if (!(a <= b)) return 0;
    *t0 = a;
    *t1 = b;
    return 1;
}

/* A sample's trilinear footprint: the base voxel, the strides to the second texel along x, y, z
 * (0 at a clamped edge) and the fractions (cv_texel, cv_trilinear in internal.h). */
typedef struct {
    uint32_t base, ox, oy, oz;
    double fx, fy, fz;
} footprint;

/* The footprint of world point x (clamp-to-edge: OpenGL LINEAR + CLAMP_TO_EDGE). */
static inline void footprint_at(const volume *vol, vec3 x, footprint *s) {
    const double u = (x.x + vol->e.x) * vol->inv2e.x * vol->nx - 0.5;
    const double v = (x.y + vol->e.y) * vol->inv2e.y * vol->ny - 0.5;
    const double w = (x.z + vol->e.z) * vol->inv2e.z * vol->nz - 0.5;
    int32_t i0, j0, k0, di, dj, dk;
    cv_texel(u, vol->nx, &i0, &di, &s->fx);
    cv_texel(v, vol->ny, &j0, &dj, &s->fy);
    cv_texel(w, vol->nz, &k0, &dk, &s->fz);
    s->base = (uint32_t)i0 + (uint32_t)j0 * (uint32_t)vol->nx + (uint32_t)k0 * vol->nxy;
    s->ox = (uint32_t)di;
    s->oy = (uint32_t)dj * (uint32_t)vol->nx;
    s->oz = (uint32_t)dk * vol->nxy;
}

/* Trilinear clamp(v, 0, 1) of a per-voxel array (density, light, transmittance) at s. */
static inline double sample01(const float *v, const footprint *s) {
    return cv_trilinear(v + s->base, s->ox, s->oy, s->oz, s->fx, s->fy, s->fz);
}

/* What a renderer does with a sample of density rho > 0 at x, ds the ray's step (acc: its
 * running sums); 1 stops the ray. */
typedef int (*sample_fn)(void *acc, const volume *vol, vec3 x, const footprint *s, double rho, double ds);
/* The optical depth of a step ds at density rho (infinite for an opaque sample). */
typedef double (*tau_fn)(const void *acc, double rho, double ds);

/* How many equal parts a step of optical depth tau is marched in: 1 up to CV_RENDER_TAU_MAX,
 * else ceil(tau / CV_RENDER_TAU_MAX), at most CV_RENDER_MAX_SUBSTEPS (the shaders' substeps). */
static inline int substeps(double tau) {
    if (!(tau > CV_RENDER_TAU_MAX)) return 1;
    const double n = ceil(tau / CV_RENDER_TAU_MAX);
    return n < CV_RENDER_MAX_SUBSTEPS ? (int)n : CV_RENDER_MAX_SUBSTEPS;
}

/* The step along the unit ray d, which spans [t0, t1] of the marched sub-box (the shaders'
 * rayStep, src/render/shaders.ts, does the same in float):
 *   q = max_a |d_a| / h_a     (1 / q: the length over which the ray crosses one voxel along the
 *                              axis it crosses fastest)
 *   k = max(1, ds / max(h))   (voxels per step the lattice allows along its coarsest axis)
 *   ds_ray = min(ds, k / q), then at least (t1 - t0) / CV_RENDER_MAX_SLICES.
 * So no axis advances more than k voxels per step. Cubic voxels: k / q >= k h >= ds, the lattice
 * step. Flat voxels seen at a grazing angle: the step crosses exactly one thin level (k = 1),
 * and samples one level apart sum a trilinear (tent) profile exactly whatever their offset, so
 * the layer's optical depth no longer depends on the jitter or the pixel. The floor bounds the
 * samples per ray by CV_RENDER_MAX_SLICES + 2. */
static inline double ray_step(const camera *cam, vec3 d, double t0, double t1) {
    double ds = cam->ds;
    const double q = fmax(fabs(d.x) * cam->inv_h[0], fmax(fabs(d.y) * cam->inv_h[1], fabs(d.z) * cam->inv_h[2]));
    const double k = fmax(1.0, ds * cam->inv_hmax);
    if (q > 0.0 && k < ds * q) ds = k / q;
    const double floor_ds = (t1 - t0) / CV_RENDER_MAX_SLICES;
    return ds < floor_ds ? floor_ds : ds;
}

/* The marching loop of both renderers. Samples at t_m = (m + jitter) ds (m >= 0, ds the ray's
 * step) inside the ray's intersection [t0, t1] with the marched sub-box, in increasing t, at
 * most max_samples of them; sample t_m stands for the part (t_m - ds, t_m] of the ray inside the
 * grid's box, so its step is w = min(ds, t_m - b0) with b0 the ray's entry into the box, and a
 * last sample at t1 stands for (t_last, t1]: the steps add up to the ray's length in the box,
 * whatever the jitter (a cloud cut by the grid's face, as a cropped forecast's bottom level, no
 * longer has its last step counted or not by the jitter). Samples with rho = 0 change nothing
 * and are not passed on; they sit outside the sub-box too, so marching the sub-box alone
 * changes no result. A sample whose step is optically thick (tau > CV_RENDER_TAU_MAX: a cloud
 * top that absorbs the ray within the step) stands instead for n = substeps(tau) samples at
 * t - w + i w / n, i = 1..n, each of step w / n: where the ray is absorbed within the step is
 * resolved to w / n, not left to the jitter (a per-pixel jitter showed it as a cross-hatch on
 * WRF's thick cloud decks, whose 100 m levels hold optical depths of 10 or more). */
static inline void march_ray(const volume *vol, const camera *cam, vec3 d, sample_fn fn, tau_fn tau, void *acc) {
    double t0, t1, b0, b1;
    if (vol->empty || !intersect(cam->eye, d, vol->lo, vol->hi, &t0, &t1)) return;
    const double blo[3] = {-vol->e.x, -vol->e.y, -vol->e.z}, bhi[3] = {vol->e.x, vol->e.y, vol->e.z};
    if (!intersect(cam->eye, d, blo, bhi, &b0, &b1) || b0 > t0) b0 = t0; /* the sub-box is inside the box */
    const double ds = ray_step(cam, d, t0, t1), j = cam->jitter;
    double m = ceil(t0 / ds - j);
    if (m < 0.0) m = 0.0;
    int last = 0;
    for (int32_t count = 0; count < cam->max_samples && !last; m += 1.0) {
        const double tl = (m + j) * ds;
        if (tl < t0) continue; /* ceil() rounded down: at most one step */
        double t = tl, w;
        if (tl > t1) { /* the rest of the span: (t_last, t1] */
            last = 1;
            t = t1;
            w = t1 - fmax(tl - ds, b0);
            if (!(w > 0.0)) break;
        } else {
            w = fmin(ds, tl - b0);
        }
        count++;
        const vec3 x = v3(cam->eye.x + t * d.x, cam->eye.y + t * d.y, cam->eye.z + t * d.z);
        footprint s;
        footprint_at(vol, x, &s);
        const double rho = sample01(vol->rho, &s);
        if (!(rho > 0.0)) continue; /* alpha = 0: nothing changes */
        const int n = substeps(tau(acc, rho, w));
        if (n == 1) {
            if (fn(acc, vol, x, &s, rho, w)) break;
            continue;
        }
        const double h = w / n;
        int stop = 0;
        for (int i = 1; i <= n && !stop; i++) {
            const double ts = t - w + i * h;
            const vec3 xs = v3(cam->eye.x + ts * d.x, cam->eye.y + ts * d.y, cam->eye.z + ts * d.z);
            footprint ss;
            footprint_at(vol, xs, &ss);
            const double rs = sample01(vol->rho, &ss);
            if (rs > 0.0) stop = fn(acc, vol, xs, &ss, rs, h);
        }
        if (stop) break;
    }
}

/* cv_render's sums: A, the opacity, and C, the sum of (1 - A) alpha l (times colour at the end). */
typedef struct {
    double A, C;
    double chord; /* one voxel along this ray: the thesis opacity's exponent is ds / chord */
} opacity_acc;

static int opacity_sample(void *p, const volume *vol, vec3 x, const footprint *s, double rho, double ds) {
    opacity_acc *a = (opacity_acc *)p;
    (void)x;
    double alpha = rho >= 1.0 ? 1.0 : 1.0 - pow(1.0 - rho, ds / a->chord);
    double l = sample01(vol->light, s);
    double wgt = (1.0 - a->A) * alpha;
    a->C += wgt * l;
    a->A += wgt;
    return a->A >= CV_RENDER_STOP;
}

/* The thesis opacity's optical depth over ds: -ln((1 - rho)^(ds / chord)). */
static double opacity_tau(const void *p, double rho, double ds) {
    const opacity_acc *a = (const opacity_acc *)p;
    return rho >= 1.0 ? INFINITY : -(ds / a->chord) * log(1.0 - rho);
}

static void march(const volume *vol, const camera *cam, vec3 d, float *out) {
    opacity_acc a = {0.0, 0.0, 1.0};
    if (!vol->empty) a.chord = cv_chord(cam->h, d.x, d.y, d.z);
    march_ray(vol, cam, d, opacity_sample, opacity_tau, &a);
    double T = 1.0 - a.A;
    out[0] = (float)(a.C * cam->col[0] + T * cam->bg[0]);
    out[1] = (float)(a.C * cam->col[1] + T * cam->bg[1]);
    out[2] = (float)(a.C * cam->col[2] + T * cam->bg[2]);
}

static int32_t make_camera(const double *view, int32_t width, int32_t height, double box_diagonal,
                           const double h[3], camera *cam) {
    /* Validation and the camera basis: medium.c (shared with the path tracer). */
    cv_view_t pv;
    const int32_t err = cv_parse_view(view, &pv);
    if (err) return err;
    cam->eye = v3(pv.eye[0], pv.eye[1], pv.eye[2]);
    cam->f = v3(pv.f[0], pv.f[1], pv.f[2]);
    cam->r = v3(pv.r[0], pv.r[1], pv.r[2]);
    cam->v = v3(pv.v[0], pv.v[1], pv.v[2]);
    cam->tan_half = pv.tan_half;
    cam->aspect = (double)height / (double)width;
    cam->ds = box_diagonal / pv.slices;
    cam->jitter = pv.jitter;
    cam->h[0] = h[0]; cam->h[1] = h[1]; cam->h[2] = h[2];
    for (int a = 0; a < 3; a++) cam->inv_h[a] = 1.0 / h[a];
    cam->inv_hmax = 1.0 / fmax(h[0], fmax(h[1], h[2]));
    cam->max_samples = CV_RENDER_MAX_SLICES + 3;
    for (int c = 0; c < 3; c++) {
        cam->col[c] = pv.col[c];
        cam->bg[c] = pv.bg[c];
    }
    return CV_OK;
}

/* The prologue both renderers share: checks the grid and image size, describes the volume
 * (second channel: the light fraction or the transmittance) and builds the camera. */
static int32_t setup_render(const float *density, const float *second, int32_t nx, int32_t ny,
                            int32_t nz, const double *spacing, const double *view, int32_t width,
                            int32_t height, volume *vol, camera *cam, double h[3]) {
    uint32_t n = cv_voxel_count(nx, ny, nz);
    if (!n) return CV_ERR_DIMS;
    if (width < 1 || height < 1 || (int64_t)width * (int64_t)height > CV_RENDER_MAX_PIXELS) {
        return CV_ERR_IMAGE;
    }
    const int32_t serr = cv_voxel_sizes(nx, ny, nz, spacing, h);
    if (serr) return serr;
    vol->rho = density;
    vol->light = second;
    vol->nx = nx; vol->ny = ny; vol->nz = nz;
    vol->nxy = (uint32_t)nx * (uint32_t)ny;
    vol->e = v3((double)nx * h[0] * 0.5, (double)ny * h[1] * 0.5, (double)nz * h[2] * 0.5);
    vol->inv2e = v3(1.0 / (2.0 * vol->e.x), 1.0 / (2.0 * vol->e.y), 1.0 / (2.0 * vol->e.z));
    return make_camera(view, width, height, 2.0 * sqrt(v3_dot(vol->e, vol->e)), h, cam);
}

int32_t cv_render(const float *density, const float *light, int32_t nx, int32_t ny, int32_t nz,
                  const double *spacing, const double *view, int32_t width, int32_t height, float *rgb_out) {
    if (!density || !light || !view || !rgb_out) return CV_ERR_NULL;
    volume vol;
    camera cam = {0};
    double h[3];
    int32_t err = setup_render(density, light, nx, ny, nz, spacing, view, width, height, &vol, &cam, h);
    if (err) return err;
    find_sub_box(&vol, h);

    for (int32_t py = 0; py < height; py++) {
        double sy = (1.0 - 2.0 * ((double)py + 0.5) / (double)height) * cam.tan_half * cam.aspect;
        for (int32_t px = 0; px < width; px++) {
            double sx = (2.0 * ((double)px + 0.5) / (double)width - 1.0) * cam.tan_half;
            vec3 d = v3(cam.f.x + sx * cam.r.x + sy * cam.v.x,
                        cam.f.y + sx * cam.r.y + sy * cam.v.y,
                        cam.f.z + sx * cam.r.z + sy * cam.v.z);
            d = v3_scale(d, 1.0 / sqrt(v3_dot(d, d)));
            march(&vol, &cam, d, rgb_out + 3 * ((size_t)py * (size_t)width + (size_t)px));
        }
    }
    return CV_OK;
}

/* ---- Physically based radiance: cv_render_physical (model in cloudview.h) --------------
 * The same camera, sample positions and sub-box skipping as cv_render; only the per-sample
 * optics differ: Beer-Lambert opacity 1 - exp(-sigma_t rho ds) and an in-scattered source
 * built from the light's transmittance T (second input), the HG phase function and the
 * octave sum. src/render/shaders.ts (PHYSICAL_FRAGMENT_SHADER) mirrors this in float. */

#define CV_RADIANCE_STOP 0.005    /* early termination: view transmittance below this */
#define CV_INV_4PI 0.079577471545947667884
#define CV_PI 3.14159265358979323846

double cv_phase_hg(double cos_theta, double g) {
    if (!isfinite(cos_theta) || !(fabs(g) < 1.0)) return NAN;
    double x = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) * CV_INV_4PI / (x * sqrt(x));
}

typedef struct {
    int point;            /* 1: point light at pos; 0: sun, light travels along travel */
    vec3 pos, travel;
    double sigma_t, albedo, power, ambient, ao;
    int32_t octaves;
    /* Octave i: weight b^i, exponent c^i, and HG as k1 / (k2 - k3 cos)^1.5 with g_i = g a^i. */
    double w[CV_MEDIUM_MAX_OCTAVES], e[CV_MEDIUM_MAX_OCTAVES];
    double k1[CV_MEDIUM_MAX_OCTAVES], k2[CV_MEDIUM_MAX_OCTAVES], k3[CV_MEDIUM_MAX_OCTAVES];
} medium_t;

/* x^y for x in [0, 1], y >= 0, with x^0 = 1 (also for x = 0) and 0^y = 0 otherwise. */
static inline double pow01(double x, double y) {
    if (y == 0.0) return 1.0;
    return x > 0.0 ? pow(x, y) : 0.0;
}

static int32_t make_medium(const double *m, medium_t *md) {
    /* Validation: medium.c (shared with the path tracer). */
    cv_medium_t pm;
    const int32_t err = cv_parse_medium(m, &pm);
    if (err) return err;
    md->point = pm.point;
    md->pos = v3(pm.pos[0], pm.pos[1], pm.pos[2]);
    md->travel = v3(pm.travel[0], pm.travel[1], pm.travel[2]);
    const double sigma_t = pm.sigma_t, albedo = pm.albedo, g = pm.g, power = pm.power, ms = pm.ms;
    const double octaves = pm.octaves, a = pm.a, b = pm.b, c = pm.c, ambient = pm.ambient, ao = pm.ao;
    md->sigma_t = sigma_t;
    md->albedo = albedo;
    md->power = power;
    md->ambient = ambient;
    md->ao = ao;
    md->octaves = ms == 1.0 ? (int32_t)octaves : 1;
    double wi = 1.0, ei = 1.0, gi = g;
    for (int32_t i = 0; i < md->octaves; i++) {
        md->w[i] = wi;
        md->e[i] = ei;
        md->k1[i] = (1.0 - gi * gi) * CV_INV_4PI;
        md->k2[i] = 1.0 + gi * gi;
        md->k3[i] = 2.0 * gi;
        wi *= b;
        ei *= c;
        gi *= a;
    }
    return CV_OK;
}

/* The in-scattered radiance S at world point x for a ray along d, light transmittance T;
 * ms: with the multiple-scattering volume (ms = 2), {M0, M1x, M1y, M1z} at x and the forward
 * beam's {exponent 1 - albedo max(g, 0), k1, k2, k3 of HG(g_b)}, else NULL. */
static inline double source(const medium_t *md, vec3 x, vec3 d, double T, const double *ms) {
    double E, cos_t;
    if (md->point) {
        vec3 r = v3_sub(x, md->pos);
        double r2 = v3_dot(r, r), len = sqrt(r2);
        E = md->power / (r2 > CV_MEDIUM_MIN_R2 ? r2 : CV_MEDIUM_MIN_R2);
        /* toward the camera is -d */
        cos_t = len > 0.0 ? -v3_dot(r, d) / len : 0.0;
    } else {
        E = md->power;
        cos_t = -v3_dot(md->travel, d);
    }
    double P = 0.0;
    for (int32_t i = 0; i < md->octaves; i++) {
        double q = md->k2[i] - md->k3[i] * cos_t;
        P += md->w[i] * pow01(T, md->e[i]) * (md->k1[i] / (q * sqrt(q)));
    }
    if (ms) {
        /* multiple scattering (multiscatter.c): the forward-scattered beam T* - T (T* = T^exponent)
         * in-scattered with HG(g_b), and the diffuse field power * max(0, M0 + M1 . w), w = -d */
        const double beam = pow01(T, ms[4]) - T;
        if (beam > 0.0) {
            const double q = ms[6] - ms[7] * cos_t;
            P += beam * (ms[5] / (q * sqrt(q)));
        }
        const double M = ms[0] - (ms[1] * d.x + ms[2] * d.y + ms[3] * d.z);
        return md->albedo * (E * P + md->power * (M > 0.0 ? M : 0.0) + md->ambient * pow01(T, md->ao));
    }
    return md->albedo * (E * P + md->ambient * pow01(T, md->ao));
}

/* Trilinear (M0, M1) of the multiple-scattering volume at s (CV_MS_CHANNELS floats per voxel,
 * not clamped; a non-finite value reads as 0). */
static inline void trilinear_ms(const float *v, const footprint *s, double out[CV_MS_CHANNELS]) {
    const uint32_t b = s->base, ox = s->ox, oy = s->oy, oz = s->oz;
    const uint32_t c[8] = {b, b + ox, b + oy, b + oy + ox, b + oz, b + oz + ox, b + oz + oy, b + oz + oy + ox};
    for (int q = 0; q < CV_MS_CHANNELS; q++) {
        double t[8];
        for (int k = 0; k < 8; k++) {
            const float a = v[CV_MS_CHANNELS * (size_t)c[k] + (size_t)q];
            t[k] = isfinite(a) ? (double)a : 0.0;
        }
        out[q] = cv_lerp(cv_lerp(cv_lerp(t[0], t[1], s->fx), cv_lerp(t[2], t[3], s->fx), s->fy),
                         cv_lerp(cv_lerp(t[4], t[5], s->fx), cv_lerp(t[6], t[7], s->fx), s->fy), s->fz);
    }
}

/* The sky of cv_render_physical_sky (layout in cloudview.h); on = 0: the flat background. */
typedef struct {
    int on, ground;
    vec3 up;
    double zenith[3], horizon[3], albedo_pi[3], level;
} sky_t;

static int32_t make_sky(const double *s, sky_t *k) {
    k->on = 0;
    if (!s) return CV_OK;
    for (int i = 0; i < CV_SKY_DOUBLES; i++) if (!isfinite(s[i])) return CV_ERR_VIEW;
    const double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(len > 0.0) || !(s[9] == 0.0 || s[9] == 1.0)) return CV_ERR_VIEW;
    for (int c = 0; c < 3; c++) {
        if (!(s[3 + c] >= 0.0) || !(s[6 + c] >= 0.0) || !(s[10 + c] >= 0.0 && s[10 + c] <= 1.0)) return CV_ERR_VIEW;
        k->zenith[c] = s[3 + c];
        k->horizon[c] = s[6 + c];
        k->albedo_pi[c] = s[10 + c] / CV_PI;
    }
    k->on = 1;
    k->up = v3(s[0] / len, s[1] / len, s[2] / len);
    k->ground = s[9] == 1.0;
    k->level = s[13];
    return CV_OK;
}

/* The cloud's shadow on the ground point g: the light's transmittance T at the point where the
 * ray from g toward the light enters the grid's box (slab method; the point clamped into the
 * box, sampled trilinear as the march samples T). Exact to the sweep's accuracy: T at a point
 * is the light's transmittance through everything between the light and that point, and below
 * the entry the ray is outside the box, where there is no cloud. A ray that misses the box, or
 * (point light) meets it only beyond the light, is unshadowed: 1. A point light inside the box
 * is met the same way (the entry before the light). The shader's groundShadow(). */
static double ground_shadow(const volume *vol, const medium_t *md, vec3 g) {
    const vec3 l = md->point ? v3_sub(md->pos, g) : v3_scale(md->travel, -1.0); /* point: the light at t = 1 */
    const double lo[3] = {-vol->e.x, -vol->e.y, -vol->e.z}, hi[3] = {vol->e.x, vol->e.y, vol->e.z};
    double te, tx;
    if (!intersect(g, l, lo, hi, &te, &tx) || (md->point && !(te < 1.0))) return 1.0;
    const vec3 x = v3(fmin(fmax(g.x + te * l.x, lo[0]), hi[0]), fmin(fmax(g.y + te * l.y, lo[1]), hi[1]),
                      fmin(fmax(g.z + te * l.z, lo[2]), hi[2]));
    footprint s;
    footprint_at(vol, x, &s);
    return sample01(vol->light, &s);
}

/* What a ray from the eye along d sees behind the cloud (before the light colour for the sky;
 * the ground is lit, so its radiance carries the colour): the shader's behind(). The ground's
 * direct light is shadowed by the cloud (ground_shadow), the sky's is not. */
static void behind(const sky_t *k, const camera *cam, const volume *vol, const medium_t *md, vec3 d, double out[3]) {
    if (!k->on) {
        for (int c = 0; c < 3; c++) out[c] = cam->bg[c];
        return;
    }
    const double up = v3_dot(d, k->up), height = v3_dot(cam->eye, k->up) - k->level;
    if (k->ground && up < 0.0 && height > 0.0) {
        const double s = height / -up;
        const vec3 hit = v3(cam->eye.x + s * d.x, cam->eye.y + s * d.y, cam->eye.z + s * d.z);
        double E;
        if (md->point) {
            const vec3 r = v3_sub(md->pos, hit);
            const double r2 = v3_dot(r, r), cu = v3_dot(r, k->up);
            E = cu > 0.0 ? md->power * cu / (sqrt(r2) * (r2 > CV_MEDIUM_MIN_R2 ? r2 : CV_MEDIUM_MIN_R2)) : 0.0;
        } else {
            const double cu = -v3_dot(md->travel, k->up);
            E = cu > 0.0 ? md->power * cu : 0.0;
        }
        if (E > 0.0) E *= ground_shadow(vol, md, hit);
        for (int c = 0; c < 3; c++) out[c] = k->albedo_pi[c] * (E + CV_PI * md->ambient) * cam->col[c];
        return;
    }
    const double w = sqrt(up < 0.0 ? 0.0 : up > 1.0 ? 1.0 : up);
    for (int c = 0; c < 3; c++) out[c] = k->horizon[c] + (k->zenith[c] - k->horizon[c]) * w;
}

/* cv_render_physical's sums: C, the radiance before the light colour, and Tv, the view's
 * transmittance. */
typedef struct {
    const medium_t *md;
    const float *msv;   /* the multiple-scattering volume (ms = 2), or NULL */
    const double *msp;  /* its forward beam's constants (see source()) */
    vec3 d;
    double Tv, C;
} radiance_acc;

static int radiance_sample(void *p, const volume *vol, vec3 x, const footprint *s, double rho, double ds) {
    radiance_acc *a = (radiance_acc *)p;
    double keep = exp(-a->md->sigma_t * rho * ds); /* 1 - alpha */
    double T = sample01(vol->light, s);
    double msx[CV_MS_CHANNELS + 4];
    if (a->msv) {
        trilinear_ms(a->msv, s, msx);
        for (int q = 0; q < 4; q++) msx[CV_MS_CHANNELS + q] = a->msp[q];
    }
    a->C += a->Tv * (1.0 - keep) * source(a->md, x, a->d, T, a->msv ? msx : NULL);
    a->Tv *= keep;
    return a->Tv < CV_RADIANCE_STOP;
}

/* Beer-Lambert's optical depth over ds: sigma_t rho ds. */
static double radiance_tau(const void *p, double rho, double ds) {
    return ((const radiance_acc *)p)->md->sigma_t * rho * ds;
}

static void march_physical(const volume *vol, const camera *cam, const medium_t *md, const sky_t *sky, const float *msv,
                           const double *msp, vec3 d, float *out) {
    radiance_acc a = {md, msv, msp, d, 1.0, 0.0};
    if (md->sigma_t > 0.0) march_ray(vol, cam, d, radiance_sample, radiance_tau, &a);
    double bg[3];
    behind(sky, cam, vol, md, d, bg);
    out[0] = (float)(a.C * cam->col[0] + a.Tv * bg[0]);
    out[1] = (float)(a.C * cam->col[1] + a.Tv * bg[1]);
    out[2] = (float)(a.C * cam->col[2] + a.Tv * bg[2]);
}

int32_t cv_render_physical(const float *density, const float *transmittance, const float *multiscatter,
                           int32_t nx, int32_t ny, int32_t nz, const double *spacing, const double *view,
                           const double *medium, int32_t width, int32_t height, float *rgb_out) {
    return cv_render_physical_sky(density, transmittance, multiscatter, nx, ny, nz, spacing, view, medium, NULL,
                                  width, height, rgb_out);
}

int32_t cv_render_physical_sky(const float *density, const float *transmittance, const float *multiscatter,
                               int32_t nx, int32_t ny, int32_t nz, const double *spacing, const double *view,
                               const double *medium, const double *sky_values, int32_t width, int32_t height, float *rgb_out) {
    if (!density || !transmittance || !view || !medium || !rgb_out) return CV_ERR_NULL;
    sky_t sky = {0};
    const int32_t serr = make_sky(sky_values, &sky);
    if (serr) return serr;
    /* ms = 2, the multiple-scattering volume: validated as single scattering (ms = 0, one
     * octave) plus the volume's term in source(). */
    double med[CV_MEDIUM_DOUBLES];
    for (int q = 0; q < CV_MEDIUM_DOUBLES; q++) med[q] = medium[q];
    const int ms_volume = med[CV_MEDIUM_MS] == 2.0;
    if (ms_volume) {
        if (!multiscatter) return CV_ERR_NULL;
        med[CV_MEDIUM_MS] = 0.0;
    }
    medium = med;
    /* the forward beam's exponent and HG(g_b), g_b = CV_MS_BEAM_G g: light scattered forward at
     * least once and in-scattered once more is broader than HG(g) (calibrated on the path
     * tracer's slab, see docs/models.md "Multiple scattering volume") */
    const double gf = medium[CV_MEDIUM_G] > 0.0 ? medium[CV_MEDIUM_G] : 0.0, gb = CV_MS_BEAM_G * gf;
    const double msp[4] = {1.0 - medium[CV_MEDIUM_ALBEDO] * gf, (1.0 - gb * gb) * CV_INV_4PI, 1.0 + gb * gb, 2.0 * gb};
    volume vol;
    camera cam = {0};
    double h[3];
    int32_t err = setup_render(density, transmittance, nx, ny, nz, spacing, view, width, height, &vol, &cam, h);
    if (err) return err;
    medium_t md;
    err = make_medium(medium, &md);
    if (err) return err;
    find_sub_box(&vol, h);

    for (int32_t py = 0; py < height; py++) {
        double sy = (1.0 - 2.0 * ((double)py + 0.5) / (double)height) * cam.tan_half * cam.aspect;
        for (int32_t px = 0; px < width; px++) {
            double sx = (2.0 * ((double)px + 0.5) / (double)width - 1.0) * cam.tan_half;
            vec3 d = v3(cam.f.x + sx * cam.r.x + sy * cam.v.x,
                        cam.f.y + sx * cam.r.y + sy * cam.v.y,
                        cam.f.z + sx * cam.r.z + sy * cam.v.z);
            d = v3_scale(d, 1.0 / sqrt(v3_dot(d, d)));
            march_physical(&vol, &cam, &md, &sky, ms_volume ? multiscatter : NULL, msp, d, rgb_out + 3 * ((size_t)py * (size_t)width + (size_t)px));
        }
    }
    return CV_OK;
}
