/*
 * test_tf.c - the TF preset database, the curve conversion and the 2D TFs (make test-tf).
 *
 *   test_tf                 unit checks, exit 0 or 1:
 *                           1. the six first presets give exactly the control points they gave
 *                              before the database (golden images depend on them; the table
 *                              below was printed by the old io/tf.c);
 *                           2. TF_PRESET_NAMES names every preset of the database, in order;
 *                              every preset converts for u8 and u16, ascending, from 0 to M,
 *                              states its modality, range, usage and source;
 *                           3. steps and clipping in tf_curves_to_points;
 *                           4. tf2d_from_iso: Levoy's formula node by node, its properties
 *                              (band width r |g|, symmetry, alpha_v on the iso-value, several
 *                              iso-values as 1 - prod(1 - alpha)), colours, refusals;
 *                           5. tf2d_volume_gmag_max on linear fields (central and Sobel,
 *                              isotropic and anisotropic, u8 and u16);
 *                           6. tf2d_load of tests/data/tf/iso-and-rect.tf2d node by node.
 *   test_tf preset NAME u8|u16   prints the preset's control points, one `value r g b a` line of
 *                                raw integers (UQ24.8, UQ16.16) each
 *   test_tf points FILE u8|u16   the same for a TF file read by tf_parse_file (exit 2 with its
 *                                message on a parse error)
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/tf.h"
#include "tf/presets.h"
#include "tf/tf2d.h"

static int failures, checks;

static void fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("test_tf: FAIL: ");
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    failures++;
}

#define CHECK(cond, ...)                                                                         \
    do {                                                                                         \
        checks++;                                                                                \
        if (!(cond))                                                                             \
            fail(__VA_ARGS__);                                                                   \
    } while (0)

typedef struct {
    const char *name;
    qvr_voxel_type type;
    size_t n;
    qvr_tf_point pts[8];
} old_preset;

static const old_preset old_presets[] = {
    {"vtk-ramp", QVR_VOXEL_U8, 5, {
        {0, 0, 0, 65536, 0}, {20480, 0, 40960, 24576, 0},
        {32768, 0, 65536, 0, 11796}, {40960, 16513, 49023, 0, 19661},
        {65280, 65536, 0, 0, 52429},}},
    {"vtk-tent", QVR_VOXEL_U8, 5, {
        {0, 0, 0, 65536, 0}, {25600, 0, 51200, 14336, 0},
        {32768, 0, 65536, 0, 32768}, {39936, 14449, 51087, 0, 0},
        {65280, 65536, 0, 0, 0},}},
    {"gray-ramp", QVR_VOXEL_U8, 2, {
        {0, 0, 0, 0, 0}, {65280, 65536, 65536, 65536, 32768},}},
    {"ct-bone", QVR_VOXEL_U8, 4, {
        {0, 32768, 22938, 16384, 0}, {28160, 55706, 49152, 39322, 0},
        {40960, 59095, 54802, 47231, 39322}, {65280, 65536, 65536, 62259, 58982},}},
    {"ct-skin", QVR_VOXEL_U8, 6, {
        {0, 39322, 19661, 13107, 0}, {15360, 56525, 39322, 32768, 0},
        {20480, 62259, 45875, 39322, 9830}, {28160, 62259, 52429, 45875, 3277},
        {40960, 63389, 56949, 51525, 39322}, {65280, 65536, 65536, 62259, 58982},}},
    {"mri", QVR_VOXEL_U8, 7, {
        {0, 0, 0, 0, 0}, {7680, 18022, 8192, 4915, 0},
        {15360, 36045, 16384, 9830, 1966}, {20480, 43691, 25122, 17476, 3277},
        {30720, 58982, 42598, 32768, 12639}, {38400, 60439, 47696, 40050, 19661},
        {65280, 65536, 65536, 65536, 39322},}},
    {"vtk-ramp", QVR_VOXEL_U16, 5, {
        {0, 0, 0, 65536, 0}, {5263360, 0, 40960, 24576, 0},
        {8421376, 0, 65536, 0, 11796}, {10526720, 16513, 49023, 0, 19661},
        {16776960, 65536, 0, 0, 52429},}},
    {"vtk-tent", QVR_VOXEL_U16, 5, {
        {0, 0, 0, 65536, 0}, {6579200, 0, 51200, 14336, 0},
        {8421376, 0, 65536, 0, 32768}, {10263552, 14449, 51087, 0, 0},
        {16776960, 65536, 0, 0, 0},}},
    {"gray-ramp", QVR_VOXEL_U16, 2, {
        {0, 0, 0, 0, 0}, {16776960, 65536, 65536, 65536, 32768},}},
    {"ct-bone", QVR_VOXEL_U16, 4, {
        {0, 32768, 22938, 16384, 0}, {7237120, 55706, 49152, 39322, 0},
        {10526720, 59095, 54802, 47231, 39322}, {16776960, 65536, 65536, 62259, 58982},}},
    {"ct-skin", QVR_VOXEL_U16, 6, {
        {0, 39322, 19661, 13107, 0}, {3947520, 56525, 39322, 32768, 0},
        {5263360, 62259, 45875, 39322, 9830}, {7237120, 62259, 52429, 45875, 3277},
        {10526720, 63389, 56949, 51525, 39322}, {16776960, 65536, 65536, 62259, 58982},}},
    {"mri", QVR_VOXEL_U16, 7, {
        {0, 0, 0, 0, 0}, {1973760, 18022, 8192, 4915, 0},
        {3947520, 36045, 16384, 9830, 1966}, {5263360, 43691, 25122, 17476, 3277},
        {7895040, 58982, 42598, 32768, 12639}, {9868800, 60439, 47696, 40050, 19661},
        {16776960, 65536, 65536, 65536, 39322},}},
};

static void print_points(const qvr_tf_point *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        printf("%u %u %u %u %u\n", p[i].value, p[i].r, p[i].g, p[i].b, p[i].a);
}

static void check_old_presets(void)
{
    for (size_t k = 0; k < sizeof old_presets / sizeof old_presets[0]; k++) {
        const old_preset *o = &old_presets[k];
        qvr_tf_point p[QVR_MAX_TF_POINTS];
        size_t n = 0;
        int rc = tf_preset(o->name, o->type, p, &n);
        CHECK(rc == 0 && n == o->n && !memcmp(p, o->pts, n * sizeof *p),
              "preset %s (%s): control points differ from the ones golden images were made with",
              o->name, o->type == QVR_VOXEL_U16 ? "u16" : "u8");
    }
}

static void check_database(void)
{
    char names[1024] = "";
    for (size_t i = 0; i < tf_preset_count(); i++) {
        const tf_preset_def *d = tf_preset_at(i);
        snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", i ? ", " : "",
                 d->name);
        CHECK(tf_preset_find(d->name) == d, "tf_preset_find(%s)", d->name);
        CHECK(d->modality && d->description && d->source && d->phys_unit && d->usage &&
                  d->phys_lo < d->phys_hi && d->def_lo < d->def_hi && strlen(d->source) > 5,
              "preset %s: modality, description, source, range or usage missing", d->name);
        for (int t = 0; t < 2; t++) {
            qvr_tf_point p[QVR_MAX_TF_POINTS];
            size_t n = 0;
            char err[256] = "";
            int rc = tf_curves_to_points(&d->curves, d->def_lo, d->def_hi, (qvr_voxel_type)t, p,
                                         QVR_MAX_TF_POINTS, &n, err, sizeof err);
            const uint32_t top = t ? 65535u * 256u : 255u * 256u;
            CHECK(rc == 0 && n >= 2 && p[0].value == 0 && p[n - 1].value == top,
                  "preset %s (%s): rc %d, %zu points, ends %u..%u (%s)", d->name, t ? "u16" : "u8",
                  rc, n, n ? p[0].value : 0, n ? p[n - 1].value : 0, err);
            for (size_t m = 1; m < n; m++)
                CHECK(p[m].value >= p[m - 1].value, "preset %s: point %zu descends", d->name, m);
        }
    }
    CHECK(!strncmp(TF_PRESET_NAMES, names, strlen(names)) &&
              !strcmp(TF_PRESET_NAMES + strlen(names), "; qvr tf list"),
          "TF_PRESET_NAMES \"%s\" is not the database's \"%s; qvr tf list\"", TF_PRESET_NAMES,
          names);
    CHECK(tf_preset_find("no-such-preset") == NULL, "tf_preset_find of an unknown name");
}

static void check_conversion(void)
{
    /* a step in the opacity at x = 5, colour clipped to [2, 8] */
    static const tf_colour_point col[] = {{0, {0, 0, 0}}, {10, {1, 1, 1}}};
    static const tf_alpha_point alp[] = {{0, 0}, {5, 0.25}, {5, 0.75}, {10, 1}};
    tf_curves c = {col, 2, alp, 4};
    qvr_tf_point p[16];
    size_t n = 0;
    char err[256];
    int rc = tf_curves_to_points(&c, 2, 8, QVR_VOXEL_U8, p, 16, &n, err, sizeof err);
    /* breakpoints 2, 5 (left), 5 (right), 8 -> values 0, 127.5, 127.5, 255 */
    CHECK(rc == 0 && n == 4, "step: rc %d, %zu points (expected 4)", rc, n);
    if (rc == 0 && n == 4) {
        CHECK(p[0].value == 0 && p[1].value == 32640 && p[2].value == 32640 &&
                  p[3].value == 65280, "step: values %u %u %u %u", p[0].value, p[1].value,
              p[2].value, p[3].value);
        /* opacity at 2: 0.1 (6553.6 -> 6554), left of the step 0.25, right 0.75, at 8: 0.9 */
        CHECK(p[0].a == 6554 && p[1].a == 16384 && p[2].a == 49152 && p[3].a == 58982,
              "step: opacities %u %u %u %u", p[0].a, p[1].a, p[2].a, p[3].a);
        CHECK(p[0].r == 13107 && p[3].r == 52429, "clipping: colours at the ends %u %u", p[0].r,
              p[3].r);
    }
    static const tf_alpha_point down[] = {{0, 0}, {5, 0.5}, {4, 1}};
    tf_curves d = {col, 2, down, 3};
    err[0] = '\0';
    rc = tf_curves_to_points(&d, 0, 10, QVR_VOXEL_U8, p, 16, &n, err, sizeof err);
    CHECK(rc != 0 && strstr(err, "must not decrease"), "descending x accepted (%s)", err);
    static const tf_alpha_point big[] = {{0, 0}, {5, 1.5}};
    tf_curves e = {col, 2, big, 2};
    rc = tf_curves_to_points(&e, 0, 10, QVR_VOXEL_U8, p, 16, &n, err, sizeof err);
    CHECK(rc != 0 && strstr(err, "outside [0,1]"), "opacity 1.5 accepted (%s)", err);
    rc = tf_curves_to_points(&c, 3, 3, QVR_VOXEL_U8, p, 16, &n, err, sizeof err);
    CHECK(rc != 0, "an empty range accepted");
    rc = tf_curves_to_points(&c, 0, 10, QVR_VOXEL_U8, p, 2, &n, err, sizeof err);
    CHECK(rc != 0 && strstr(err, "more than 2"), "more points than room accepted (%s)", err);
}

#define NODE(t, i, j, ch) (t)[4u * ((j) * QVR_TF2D_VALUE_NODES + (i)) + (ch)]

static uint16_t unit16(double x)
{
    double q = floor(x * 65535.0 + 0.5);
    return (uint16_t)(q < 0 ? 0 : q > 65535 ? 65535 : q);
}

/* Levoy 1988, eq. (3), written out independently of tf2d.c */
static double levoy(double fv, double av, double r, double v, double g)
{
    if (g == 0)
        return v == fv ? av : 0;
    double lo = v - r * g, hi = v + r * g;
    if (fv < lo || fv > hi)
        return 0;
    return av * (1 - fabs(fv - v) / (r * g));
}

static void check_iso(void)
{
    uint16_t *t = malloc(TF2D_TABLE_VALUES * sizeof *t);
    uint16_t *t2 = malloc(TF2D_TABLE_VALUES * sizeof *t2);
    if (!t || !t2) {
        fail("out of memory");
        return;
    }
    /* colour ramps from black to (1, 0.5, 0.25) over 0..255, opacity 0.6 everywhere */
    const qvr_tf_point tf[2] = {{0, 0, 0, 0, 39322}, {255 * 256, 65536, 32768, 16384, 39322}};
    const double av = 39322 / 65536.0, r = 2.0, gmax = 64.0;
    const uint32_t gq8 = 64 * 256;
    char err[256];
    double iso = 100;
    int rc = tf2d_from_iso(&iso, 1, r, tf, 2, QVR_VOXEL_U8, gq8, t, err, sizeof err);
    CHECK(rc == 0, "tf2d_from_iso: %s", err);
    int worst = 0;
    for (uint32_t j = 0; j < QVR_TF2D_GRAD_NODES; j++)
        for (uint32_t i = 0; i < QVR_TF2D_VALUE_NODES; i++) {
            double v = i > 255 ? 255 : i, g = j * gmax / 32;
            int d = abs((int)NODE(t, i, j, 3) - (int)unit16(levoy(iso, av, r, v, g)));
            worst = d > worst ? d : worst;
        }
    /* 1 LSB of UQ0.16: the two evaluations may round a product differently at a .5 boundary */
    CHECK(worst <= 1, "tf2d_from_iso: opacity differs from Levoy's formula by %d LSB", worst);
    /* properties */
    for (uint32_t j = 0; j < QVR_TF2D_GRAD_NODES; j++) {
        CHECK(NODE(t, 100, j, 3) == unit16(av), "node (100, %u): %u, expected alpha_v", j,
              NODE(t, 100, j, 3));
        double band = r * j * gmax / 32; /* opacity > 0 exactly where |v - 100| < r |g| */
        for (uint32_t d = 1; d <= 100; d++) {
            uint16_t lo = NODE(t, 100 - d, j, 3), hi = NODE(t, 100 + d, j, 3);
            CHECK(lo == hi, "node %u vs %u at j %u: not symmetric (%u, %u)", 100 - d, 100 + d, j,
                  lo, hi);
            CHECK((d < band) == (lo > 0), "node %u at j %u: opacity %u, band half-width %g",
                  100 - d, j, lo, band);
            if (j > 0)
                CHECK(lo >= NODE(t, 100 - d, j - 1, 3), "node %u: opacity falls with |g|",
                      100 - d);
            if (d > 1)
                CHECK(lo <= NODE(t, 100 - d + 1, j, 3), "node %u: opacity rises away from the "
                      "iso-value", 100 - d);
        }
    }
    /* the iso's colour is the TF's at 100: 100/255 * (1, 0.5, 0.25), on every node */
    CHECK(NODE(t, 100, 5, 0) == unit16(100 / 255.0 * 65536 / 65536.0) &&
              NODE(t, 140, 0, 0) == NODE(t, 100, 5, 0),
          "iso colour %u (node 140 at |g| 0: %u), expected %u", NODE(t, 100, 5, 0),
          NODE(t, 140, 0, 0), unit16(100 / 255.0));
    /* two iso-values: 1 - (1 - a1)(1 - a2), colour weighted by the opacities */
    double isos[2] = {100, 104};
    rc = tf2d_from_iso(isos, 2, r, tf, 2, QVR_VOXEL_U8, gq8, t2, err, sizeof err);
    CHECK(rc == 0, "tf2d_from_iso (2): %s", err);
    worst = 0;
    int worst_c = 0;
    for (uint32_t j = 0; j < QVR_TF2D_GRAD_NODES; j++)
        for (uint32_t i = 90; i < 115; i++) {
            double g = j * gmax / 32, a1 = levoy(100, av, r, i, g), a2 = levoy(104, av, r, i, g);
            int d = abs((int)NODE(t2, i, j, 3) - (int)unit16(1 - (1 - a1) * (1 - a2)));
            worst = d > worst ? d : worst;
            if (a1 + a2 > 0) {
                double c = (a1 * 100 / 255.0 + a2 * 104 / 255.0) / (a1 + a2);
                d = abs((int)NODE(t2, i, j, 0) - (int)unit16(c));
                worst_c = d > worst_c ? d : worst_c;
            }
        }
    /* 1 LSB: rounding, as above */
    CHECK(worst <= 1 && worst_c <= 1, "two iso-values: opacity off by %d LSB, colour by %d",
          worst, worst_c);
    /* u16: value node i at 256 i; an iso at 25600 is node 100 */
    iso = 25600;
    rc = tf2d_from_iso(&iso, 1, r, tf, 2, QVR_VOXEL_U16, gq8, t, err, sizeof err);
    CHECK(rc == 0 && NODE(t, 100, 0, 3) == unit16(av) && NODE(t, 99, 0, 3) == 0 &&
              NODE(t, 99, 32, 3) == 0 && NODE(t, 99, 1, 3) == 0,
          "u16 iso at 25600: nodes %u %u %u (%s)", NODE(t, 100, 0, 3), NODE(t, 99, 0, 3),
          NODE(t, 99, 32, 3), rc ? err : "");
    /* refusals */
    iso = 300;
    CHECK(tf2d_from_iso(&iso, 1, r, tf, 2, QVR_VOXEL_U8, gq8, t, err, sizeof err) != 0 &&
              strstr(err, "0..255"), "iso-value 300 for u8 accepted (%s)", err);
    iso = 100;
    CHECK(tf2d_from_iso(&iso, 1, 0, tf, 2, QVR_VOXEL_U8, gq8, t, err, sizeof err) != 0,
          "width 0 accepted");
    CHECK(tf2d_from_iso(&iso, 0, r, tf, 2, QVR_VOXEL_U8, gq8, t, err, sizeof err) != 0,
          "no iso-values accepted");
    CHECK(tf2d_from_iso(&iso, 1, r, tf, 2, QVR_VOXEL_U8, 0, t, err, sizeof err) != 0,
          "gmag-max 0 accepted");
    free(t);
    free(t2);
}

static void check_gmag_max(void)
{
    enum { NX = 5, NY = 4, NZ = 3 };
    static uint8_t v8[NX * NY * NZ];
    static uint16_t v16[NX * NY * NZ];
    for (int k = 0; k < NZ; k++)
        for (int j = 0; j < NY; j++)
            for (int i = 0; i < NX; i++) {
                v8[i + NX * (j + NY * k)] = (uint8_t)(3 * i + 2 * j + k);
                v16[i + NX * (j + NY * k)] = (uint16_t)(3000 * i + 2000 * j + 1000 * k);
            }
    qvr_volume vol = {v8, QVR_VOXEL_U8, NX, NY, NZ, {65536, 65536, 65536}, NULL};
    /* interior gradient (3, 2, 1): |g| = sqrt(14) = 3.7417 -> 256 |g| = 957.9 -> 958; the
     * clamped border gradients are smaller; Sobel gives a linear field's central difference */
    uint32_t c = tf2d_volume_gmag_max(&vol, QVR_GRADIENT_CENTRAL);
    uint32_t s = tf2d_volume_gmag_max(&vol, QVR_GRADIENT_SOBEL);
    CHECK(c == 958 && s == 958, "gmag max of 3i+2j+k: central %u, Sobel %u (expected 958)", c, s);
    /* spacing x 2: g_x = 3 * 1/2 -> sqrt(2.25 + 4 + 1) = 2.6926 -> 689.3 -> 690 */
    vol.spacing[0] = 2 * 65536;
    c = tf2d_volume_gmag_max(&vol, QVR_GRADIENT_CENTRAL);
    CHECK(c == 690, "anisotropic: %u (expected 690)", c);
    qvr_volume v2 = {v16, QVR_VOXEL_U16, NX, NY, NZ, {65536, 65536, 65536}, NULL};
    /* 1000 sqrt(14) = 3741.657 -> 957864.2 -> 957865 */
    c = tf2d_volume_gmag_max(&v2, QVR_GRADIENT_SOBEL);
    CHECK(c == 957865, "u16: %u (expected 957865)", c);
    static const uint8_t flat[8] = {7, 7, 7, 7, 7, 7, 7, 7};
    qvr_volume v3 = {flat, QVR_VOXEL_U8, 2, 2, 2, {65536, 65536, 65536}, NULL};
    c = tf2d_volume_gmag_max(&v3, QVR_GRADIENT_CENTRAL);
    CHECK(c == 1, "a flat volume: %u (expected the minimum 1)", c);
}

static void check_load(const char *path)
{
    uint16_t *t = malloc(TF2D_TABLE_VALUES * sizeof *t);
    if (!t) {
        fail("out of memory");
        return;
    }
    uint32_t g = 0;
    char err[512] = "";
    int rc = tf2d_load(path, QVR_VOXEL_U8, t, &g, err, sizeof err);
    CHECK(rc == 0 && g == 64 * 256, "tf2d_load %s: rc %d, gmag-max %u (%s)", path, rc, g, err);
    if (rc == 0) {
        /* iso 100 width 2, red, 0.5: alpha_v on the iso-value at |g| = 0 */
        CHECK(NODE(t, 100, 0, 3) == 32768 && NODE(t, 100, 0, 0) == 65535,
              "node (100, 0): a %u r %u", NODE(t, 100, 0, 3), NODE(t, 100, 0, 0));
        /* j = 2: |g| = 4, band 8: value 96 gets 0.5 (1 - 4/8) = 0.25 */
        CHECK(NODE(t, 96, 2, 3) == unit16(0.25), "node (96, 2): %u", NODE(t, 96, 2, 3));
        /* the rect: 200..255 x 16..64, opaque blue; j = 8 is |g| = 16 (inside), j = 7 outside */
        CHECK(NODE(t, 230, 8, 3) == 65535 && NODE(t, 230, 8, 2) == 65535 &&
                  NODE(t, 230, 8, 0) == 0, "node (230, 8): %u %u", NODE(t, 230, 8, 3),
              NODE(t, 230, 8, 2));
        CHECK(NODE(t, 230, 7, 3) == 0 && NODE(t, 230, 7, 2) == 65535,
              "node (230, 7): a %u b %u (transparent, the nearest shape's colour)",
              NODE(t, 230, 7, 3), NODE(t, 230, 7, 2));
        CHECK(NODE(t, 50, 5, 3) == 0 && NODE(t, 50, 5, 0) == 65535 && NODE(t, 50, 5, 2) == 0,
              "node (50, 5): transparent and red (the iso is nearest)");
        CHECK(NODE(t, 256, 32, 3) == 65535, "node (256, 32): the last node is at value 255");
    }
    free(t);
}

int main(int argc, char **argv)
{
    if (argc == 4 && (!strcmp(argv[1], "preset") || !strcmp(argv[1], "points"))) {
        qvr_voxel_type type = !strcmp(argv[3], "u16") ? QVR_VOXEL_U16 : QVR_VOXEL_U8;
        qvr_tf_point p[QVR_MAX_TF_POINTS];
        size_t n = 0;
        char err[1024];
        if (!strcmp(argv[1], "preset")) {
            if (tf_preset(argv[2], type, p, &n) != 0) {
                fprintf(stderr, "test_tf: %s: not a preset\n", argv[2]);
                return 2;
            }
        } else if (tf_parse_file(argv[2], type, p, &n, err, sizeof err) != 0) {
            fprintf(stderr, "test_tf: %s\n", err);
            return 2;
        }
        print_points(p, n);
        return 0;
    }
    if (argc != 2) {
        fprintf(stderr, "usage: test_tf TF2D-SAMPLE | test_tf preset NAME u8|u16 | test_tf "
                "points FILE u8|u16\n");
        return 2;
    }
    check_old_presets();
    check_database();
    check_conversion();
    check_iso();
    check_gmag_max();
    check_load(argv[1]);
    printf("test_tf: %d checks, %d failed\n", checks, failures);
    return failures ? 1 : 0;
}
