/* The light, and the view and medium arrays (CV_VIEW_DOUBLES, CV_MEDIUM_DOUBLES; layouts in
 * cloudview.h): validated and decoded once, here. cv_light_make serves every function that
 * takes a light (the models and the medium array); cv_parse_view and cv_parse_medium every
 * function that takes the arrays (cv_render and cv_render_physical in render.c,
 * cv_render_pathtrace in pathtrace.c), so the renderers accept exactly the same arrays and build
 * exactly the same camera (bit for bit). */
#include <math.h>
#include "internal.h"

#define CV_RENDER_MIN_SIN 1e-6    /* |F x up| / |up| below this: up is parallel to the view */
#define CV_DEG_TO_RAD 0.017453292519943295769

static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static inline void cross3(const double a[3], const double b[3], double out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Unit vector along v, or 0 when v is zero or not finite. Rescales by the largest component
 * first, so tiny and huge vectors normalise without underflow or overflow. */
static int normalize3(const double v[3], double out[3]) {
    const double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    out[0] = out[1] = out[2] = 0.0;
    if (!(m > 0.0) || !isfinite(m)) return 0;
    const double s = 1.0 / m;
    const double w[3] = {v[0] * s, v[1] * s, v[2] * s};
    const double k = 1.0 / sqrt(dot3(w, w));
    out[0] = w[0] * k; out[1] = w[1] * k; out[2] = w[2] * k;
    return 1;
}

static int in_range(double v, double lo, double hi) { return v >= lo && v <= hi; }

int32_t cv_light_make(int32_t kind, double x, double y, double z, double max_coord, cv_light_t *out) {
    if (kind != CV_LIGHT_POINT && kind != CV_LIGHT_DIRECTIONAL) return CV_ERR_KIND;
    if (!isfinite(x) || !isfinite(y) || !isfinite(z)) return CV_ERR_LIGHT;
    if (kind == CV_LIGHT_POINT) {
        if (fabs(x) > max_coord || fabs(y) > max_coord || fabs(z) > max_coord) return CV_ERR_LIGHT;
        out->kind = kind;
        out->xyz[0] = x; out->xyz[1] = y; out->xyz[2] = z;
        return CV_OK;
    }
    const double m = fmax(fabs(x), fmax(fabs(y), fabs(z)));
    if (!(m > 0.0)) return CV_ERR_LIGHT;
    x /= m; y /= m; z /= m; /* rescale first so tiny or huge vectors normalise cleanly */
    const double len = sqrt(x * x + y * y + z * z);
    out->kind = kind;
    out->xyz[0] = x / len; out->xyz[1] = y / len; out->xyz[2] = z / len;
    return CV_OK;
}

int32_t cv_parse_view(const double *view, cv_view_t *out) {
    for (int i = 0; i < CV_VIEW_DOUBLES; i++) {
        if (!isfinite(view[i])) return CV_ERR_VIEW;
    }
    for (int i = CV_VIEW_EYE; i < CV_VIEW_TARGET + 3; i++) {
        if (fabs(view[i]) > CV_RENDER_MAX_COORD) return CV_ERR_VIEW;
    }
    const double fov = view[CV_VIEW_FOV], slices = view[CV_VIEW_SLICES], jitter = view[CV_VIEW_JITTER];
    if (!(fov > 0.0 && fov < 180.0)) return CV_ERR_VIEW;
    if (!(slices >= 1.0 && slices <= CV_RENDER_MAX_SLICES) || floor(slices) != slices) return CV_ERR_VIEW;
    if (!(jitter >= 0.0 && jitter < 1.0)) return CV_ERR_VIEW;
    for (int i = CV_VIEW_COLOR; i < CV_VIEW_DOUBLES; i++) {
        if (!(view[i] >= 0.0)) return CV_ERR_VIEW;
    }
    const double *eye = view + CV_VIEW_EYE, *target = view + CV_VIEW_TARGET;
    const double diff[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double f[3], up[3], r[3], fxu[3];
    if (!normalize3(diff, f)) return CV_ERR_VIEW; /* eye == target */
    if (!normalize3(view + CV_VIEW_UP, up)) return CV_ERR_VIEW;
    cross3(f, up, fxu);
    if (!(sqrt(dot3(fxu, fxu)) >= CV_RENDER_MIN_SIN)) return CV_ERR_VIEW; /* up parallel to F */
    normalize3(fxu, r);
    for (int a = 0; a < 3; a++) {
        out->eye[a] = eye[a];
        out->f[a] = f[a];
        out->r[a] = r[a];
    }
    cross3(r, f, out->v);
    out->tan_half = tan(fov * 0.5 * CV_DEG_TO_RAD);
    out->slices = slices;
    out->jitter = jitter;
    for (int c = 0; c < 3; c++) {
        out->col[c] = view[CV_VIEW_COLOR + c] * view[CV_VIEW_INTENSITY];
        out->bg[c] = view[CV_VIEW_BACKGROUND + c];
    }
    return CV_OK;
}

int32_t cv_parse_medium(const double *m, cv_medium_t *md) {
    /* The order of the checks decides which code a medium with several bad values gets: the
     * kind, the light's finiteness, the other values' finiteness, then the light's bound or
     * zero direction (cv_light_make), then the ranges. */
    const double kind = m[CV_MEDIUM_KIND], *xyz = m + CV_MEDIUM_LIGHT;
    if (!(kind == CV_LIGHT_POINT || kind == CV_LIGHT_DIRECTIONAL)) return CV_ERR_KIND;
    for (int i = 0; i < 3; i++) {
        if (!isfinite(xyz[i])) return CV_ERR_LIGHT;
    }
    for (int i = CV_MEDIUM_SIGMA_T; i < CV_MEDIUM_DOUBLES; i++) {
        if (!isfinite(m[i])) return CV_ERR_MEDIUM;
    }
    cv_light_t L;
    const int32_t err = cv_light_make((int32_t)kind, xyz[0], xyz[1], xyz[2], CV_RENDER_MAX_COORD, &L);
    if (err) return err;
    md->point = L.kind == CV_LIGHT_POINT;
    for (int a = 0; a < 3; a++) md->pos[a] = xyz[a];
    if (md->point) {
        md->travel[0] = md->travel[1] = md->travel[2] = 0.0;
    } else {
        /* Normalised as the camera's vectors are (normalize3: products with reciprocals), not
         * taken from L.xyz (quotients), which differs in the last bit: the renderers' images
         * stay what they were, bit for bit. */
        double u[3];
        normalize3(xyz, u);
        for (int a = 0; a < 3; a++) md->travel[a] = u[a] * -1.0;
    }
    const double sigma_t = m[CV_MEDIUM_SIGMA_T], albedo = m[CV_MEDIUM_ALBEDO], g = m[CV_MEDIUM_G];
    const double power = m[CV_MEDIUM_POWER], ms = m[CV_MEDIUM_MS], octaves = m[CV_MEDIUM_OCTAVES];
    const double a = m[CV_MEDIUM_OCTAVE_A], b = m[CV_MEDIUM_OCTAVE_B], c = m[CV_MEDIUM_OCTAVE_C];
    const double ambient = m[CV_MEDIUM_AMBIENT], ao = m[CV_MEDIUM_AO];
    if (!in_range(sigma_t, 0.0, 1e6) || !in_range(albedo, 0.0, 1.0) || !(fabs(g) < 1.0) ||
        !in_range(power, 0.0, CV_MEDIUM_MAX_VALUE) || !(ms == 0.0 || ms == 1.0) ||
        !in_range(octaves, 1.0, CV_MEDIUM_MAX_OCTAVES) || floor(octaves) != octaves ||
        !in_range(a, 0.0, 1.0) || !in_range(b, 0.0, 1.0) || !in_range(c, 0.0, 1.0) ||
        !in_range(ambient, 0.0, CV_MEDIUM_MAX_VALUE) || !in_range(ao, 0.0, 64.0)) {
        return CV_ERR_MEDIUM;
    }
    md->sigma_t = sigma_t;
    md->albedo = albedo;
    md->g = g;
    md->power = power;
    md->ms = (int32_t)ms;
    md->octaves = (int32_t)octaves;
    md->a = a;
    md->b = b;
    md->c = c;
    md->ambient = ambient;
    md->ao = ao;
    return CV_OK;
}
