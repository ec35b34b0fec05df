/* Native unit tests of the core's shared validation: cv_error_name (every code of cloudview.h's
 * one error enum has its own non-empty name, starting with the code's name; any other code is
 * named unknown) and the one light constructor, cv_light_make (internal.h): kinds, finiteness,
 * the coordinate bounds the callers pass, zero and huge or tiny sun directions, and that every
 * model and renderer answers the same codes through it.
 * Prints "errors: N passed, N failed" and exits non-zero on any failure. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cloudview.h"
#include "internal.h"

#include "check.h"

static const struct { int32_t code; const char *name; } CODES[] = {
    {CV_OK, "CV_OK"}, {CV_ERR_NULL, "CV_ERR_NULL"}, {CV_ERR_DIMS, "CV_ERR_DIMS"}, {CV_ERR_LIGHT, "CV_ERR_LIGHT"},
    {CV_ERR_ORDER, "CV_ERR_ORDER"}, {CV_ERR_KIND, "CV_ERR_KIND"}, {CV_ERR_WORK, "CV_ERR_WORK"},
    {CV_ERR_VIEW, "CV_ERR_VIEW"}, {CV_ERR_IMAGE, "CV_ERR_IMAGE"}, {CV_ERR_PARAM, "CV_ERR_PARAM"},
    {CV_ERR_SPACING, "CV_ERR_SPACING"}, {CV_ERR_MEDIUM, "CV_ERR_MEDIUM"},
};
#define NCODES ((int)(sizeof CODES / sizeof CODES[0]))

static int is_code(int32_t c) {
    for (int i = 0; i < NCODES; i++) if (CODES[i].code == c) return 1;
    return 0;
}

static void test_error_names(void) {
    for (int i = 0; i < NCODES; i++) {
        const char *s = cv_error_name(CODES[i].code);
        const size_t len = strlen(CODES[i].name);
        CHECK(s && s[0], "code %d has a name", CODES[i].code);
        if (!s) continue;
        /* "CV_ERR_X: meaning": the code's own name, then a colon and a meaning */
        CHECK(strncmp(s, CODES[i].name, len) == 0 && s[len] == ':' && strlen(s) > len + 2,
              "code %d is named '%s' (want %s: ...)", CODES[i].code, s, CODES[i].name);
        for (int j = 0; j < i; j++) {
            const char *t = cv_error_name(CODES[j].code);
            CHECK(strcmp(s, t) != 0, "codes %d and %d share the name '%s'", CODES[i].code, CODES[j].code, s);
        }
        CHECK(strstr(s, "unknown") != s, "code %d is not named unknown", CODES[i].code);
    }
    /* every other code, including the gap -11 .. -15 and positive values */
    const int32_t others[] = {1, 2, 7, -11, -12, -13, -14, -15, -17, -100, INT32_MIN, INT32_MAX};
    int unknown_ok = 1;
    for (size_t i = 0; i < sizeof others / sizeof others[0]; i++) {
        const char *s = cv_error_name(others[i]);
        if (is_code(others[i]) || !s || strncmp(s, "unknown", 7) != 0) unknown_ok = 0;
    }
    CHECK(unknown_ok, "codes outside the enum are named unknown");
    int range_ok = 1;
    for (int32_t c = -64; c <= 64; c++) {
        const char *s = cv_error_name(c);
        if (!s || !s[0] || (strncmp(s, "unknown", 7) == 0) == is_code(c)) range_ok = 0;
    }
    CHECK(range_ok, "-64 .. 64: exactly the enum's codes have names");
}

static int make(int32_t kind, double x, double y, double z, double bound, cv_light_t *L) {
    return cv_light_make(kind, x, y, z, bound, L);
}

static void test_light_make(void) {
    cv_light_t L;
    /* finite */
    CHECK(make(CV_LIGHT_POINT, 1, -2, 3, CV_LIGHT_MAX_COORD, &L) == CV_OK && L.kind == CV_LIGHT_POINT &&
          L.xyz[0] == 1 && L.xyz[1] == -2 && L.xyz[2] == 3, "point light kept as given");
    CHECK(make(CV_LIGHT_DIRECTIONAL, 0, 0, 5, CV_LIGHT_MAX_COORD, &L) == CV_OK && L.kind == CV_LIGHT_DIRECTIONAL &&
          L.xyz[0] == 0 && L.xyz[1] == 0 && L.xyz[2] == 1, "sun normalised");
    CHECK(make(CV_LIGHT_DIRECTIONAL, 3, 0, 4, CV_LIGHT_MAX_COORD, &L) == CV_OK && fabs(L.xyz[0] - 0.6) < 1e-15 &&
          fabs(L.xyz[2] - 0.8) < 1e-15, "sun (3, 0, 4) -> (0.6, 0, 0.8)");
    CHECK(make(CV_LIGHT_POINT, 0, 0, 0, CV_LIGHT_MAX_COORD, &L) == CV_OK, "point light at the origin");
    /* huge: the bounds, inclusive */
    CHECK(make(CV_LIGHT_POINT, 1e150, -1e150, 1e150, CV_LIGHT_MAX_COORD, &L) == CV_OK, "point at 1e150: models accept");
    CHECK(make(CV_LIGHT_POINT, 0, 0, 1e151, CV_LIGHT_MAX_COORD, &L) == CV_ERR_LIGHT, "point beyond 1e150: models refuse");
    CHECK(make(CV_LIGHT_POINT, -1.0000001e150, 0, 0, CV_LIGHT_MAX_COORD, &L) == CV_ERR_LIGHT, "just beyond -1e150");
    CHECK(make(CV_LIGHT_POINT, 1e9, 0, 0, CV_RENDER_MAX_COORD, &L) == CV_OK, "point at 1e9: renderers accept");
    CHECK(make(CV_LIGHT_POINT, 0, 2e9, 0, CV_RENDER_MAX_COORD, &L) == CV_ERR_LIGHT, "point beyond 1e9: renderers refuse");
    CHECK(make(CV_LIGHT_POINT, 1e300, 2e300, -1.7e308, CV_LIGHT_ANY_COORD, &L) == CV_OK && L.xyz[2] == -1.7e308,
          "no bound: any finite position");
    CHECK(make(CV_LIGHT_DIRECTIONAL, 1e300, 1e300, 0, CV_LIGHT_MAX_COORD, &L) == CV_OK &&
          fabs(L.xyz[0] - sqrt(0.5)) < 1e-15 && fabs(L.xyz[1] - sqrt(0.5)) < 1e-15 && L.xyz[2] == 0,
          "huge sun vector normalises (no bound on a direction)");
    CHECK(make(CV_LIGHT_DIRECTIONAL, 1.7e308, -1.7e308, 1.7e308, CV_RENDER_MAX_COORD, &L) == CV_OK &&
          fabs(L.xyz[0] - 1 / sqrt(3.0)) < 1e-15, "sun near DBL_MAX normalises");
    CHECK(make(CV_LIGHT_DIRECTIONAL, 1e-300, 0, -1e-300, CV_LIGHT_MAX_COORD, &L) == CV_OK &&
          fabs(L.xyz[0] - sqrt(0.5)) < 1e-15 && fabs(L.xyz[2] + sqrt(0.5)) < 1e-15, "tiny sun vector normalises");
    CHECK(make(CV_LIGHT_DIRECTIONAL, 4.9e-324, 0, 0, CV_LIGHT_MAX_COORD, &L) == CV_OK && L.xyz[0] == 1, "denormal sun");
    /* NaN and Inf, in every slot and for both kinds */
    int nonfinite_ok = 1;
    const double bad[] = {NAN, -NAN, INFINITY, -INFINITY};
    for (int kind = 0; kind < 2; kind++)
        for (int slot = 0; slot < 3; slot++)
            for (int b = 0; b < 4; b++) {
                double v[3] = {0.5, 0.25, 1};
                v[slot] = bad[b];
                L.kind = 99;
                if (make(kind, v[0], v[1], v[2], CV_LIGHT_ANY_COORD, &L) != CV_ERR_LIGHT || L.kind != 99) nonfinite_ok = 0;
            }
    CHECK(nonfinite_ok, "NaN / Inf in any coordinate -> CV_ERR_LIGHT, nothing written");
    /* zero direction */
    CHECK(make(CV_LIGHT_DIRECTIONAL, 0, 0, 0, CV_LIGHT_MAX_COORD, &L) == CV_ERR_LIGHT, "zero sun direction");
    CHECK(make(CV_LIGHT_DIRECTIONAL, -0.0, 0, -0.0, CV_LIGHT_MAX_COORD, &L) == CV_ERR_LIGHT, "-0 sun direction");
    /* kinds: checked first */
    CHECK(make(2, 0, 0, 1, CV_LIGHT_MAX_COORD, &L) == CV_ERR_KIND, "kind 2");
    CHECK(make(-1, 0, 0, 1, CV_LIGHT_MAX_COORD, &L) == CV_ERR_KIND, "kind -1");
    CHECK(make(7, NAN, 0, 0, CV_LIGHT_MAX_COORD, &L) == CV_ERR_KIND, "an unknown kind is refused before its coordinates");
}

/* Every function that takes a light answers what cv_light_make answers for its bound. */
static void test_callers_agree(void) {
    float rho[8] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f}, T[8], I[8], ms[32], rgb[12];
    static char work[1 << 16] __attribute__((aligned(8)));
    const double view[CV_VIEW_DOUBLES] = {2.5, -1.7, 1.2, 0, 0, 0, 0, 0, 1, 50, 20, 0.5, 1, 1, 1, 1, 0, 0, 0};
    const double vals[] = {0.5, 0.0, NAN, INFINITY, 1e8, 2e9, 1e150, 1e151, 1e300};
    const int nv = (int)(sizeof vals / sizeof vals[0]);
    int models = 1, exact = 1, renderers = 1;
    for (int kind = -1; kind <= 2; kind++)
        for (int a = 0; a < nv; a++)
            for (int c = 0; c < nv; c++) {
                const double x = vals[a], z = vals[c];
                cv_light_t L;
                const int32_t want = make(kind, x, 0, z, CV_LIGHT_MAX_COORD, &L);
                const int32_t want_exact = make(kind, x, 0, z, CV_LIGHT_ANY_COORD, &L);
                const int32_t want_render = make(kind, x, 0, z, CV_RENDER_MAX_COORD, &L);
                const int32_t got[4] = {
                    cv_shade_thesis(rho, 2, 2, 2, NULL, kind, x, 0, z, CV_ORDER_RADIX, T, I, work, sizeof work),
                    cv_shade_thesis_physical(rho, 2, 2, 2, NULL, kind, x, 0, z, 2.0, CV_ORDER_QUICK, T, I, work, sizeof work),
                    cv_shade_physical(rho, 2, 2, 2, NULL, kind, x, 0, z, 2.0, T, work, sizeof work),
                    cv_shade_multiscatter(rho, 2, 2, 2, NULL, kind, x, 0, z, 2.0, 0.9, 0.6, T, 0, 1, ms, NULL, work, sizeof work),
                };
                for (int q = 0; q < 4; q++) if (got[q] != want) models = 0;
                if (isnan(cv_thesis_blur(kind, x, 0, z, 0.1, 0.2, 0.3)) != (want != CV_OK)) models = 0;
                if (cv_shade_exact(rho, 2, 2, 2, NULL, kind, x, 0, z, 1.0, 0.25, NULL, NULL, 0, T) != want_exact) exact = 0;
                double med[CV_MEDIUM_DOUBLES] = {kind, x, 0, z, 20, 0.9, 0.6, 3, 1, 4, 0.5, 0.5, 0.5, 0.15, 0.5};
                float acc[12] = {0};
                if (cv_render_physical(rho, T, NULL, 2, 2, 2, NULL, view, med, 2, 2, rgb) != want_render) renderers = 0;
                if (cv_render_pathtrace(rho, 2, 2, 2, NULL, NULL, view, med, 2, 2, 0, 0, 2, 2, 1, 0, 1, 0, acc, NULL, NULL) !=
                    want_render) renderers = 0;
            }
    CHECK(models, "thesis, thesis-physical, blur, physical, multiscatter: cv_light_make's codes (bound 1e150)");
    CHECK(exact, "exact: cv_light_make's codes (no bound)");
    CHECK(renderers, "render_physical, pathtrace: cv_light_make's codes (bound 1e9)");
}

int main(void) {
    test_error_names();
    test_light_make();
    test_callers_agree();
    printf("errors: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
