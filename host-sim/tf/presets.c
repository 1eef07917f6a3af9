/*
 * presets.c - the preset database and the curve conversion (presets.h).
 *
 * Every table below is qvr's own: the shapes follow the named presets of 3D Slicer (whose volume
 * rendering presets descend from Kitware's VolView) and ParaView, re-drawn by hand on the tissue
 * values of the literature (air -1000 HU, lung -900..-500, fat -100..-50, water 0, muscle and
 * blood 30..60, iodine-enhanced vessels 150..500, cancellous bone 300..700, cortical bone above
 * 1000), not copied from their files.
 */
#include "tf/presets.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/err_line.h"

#define N(a) (sizeof(a) / sizeof((a)[0]))
#define CURVES(c, a) {c, N(c), a, N(a)}

/* ---- the six first presets, on 0..255 (their output is fixed: golden images use them) ---- */
static const tf_colour_point vtk_colour[] = {{0, {0, 0, 1}}, {128, {0, 1, 0}}, {255, {1, 0, 0}}};
static const tf_alpha_point vtk_ramp_alpha[] = {{0, 0}, {80, 0}, {160, 0.3}, {255, 0.8}};
static const tf_alpha_point vtk_tent_alpha[] = {{100, 0}, {128, 0.5}, {156, 0}};
static const tf_colour_point gray_colour[] = {{0, {0, 0, 0}}, {255, {1, 1, 1}}};
static const tf_alpha_point gray_alpha[] = {{0, 0}, {255, 0.5}};
static const tf_colour_point bone_colour[] = {
    {0, {0.5, 0.35, 0.25}}, {110, {0.85, 0.75, 0.6}}, {255, {1, 1, 0.95}}};
static const tf_alpha_point bone_alpha[] = {{0, 0}, {110, 0}, {160, 0.6}, {255, 0.9}};
static const tf_colour_point skin_colour[] = {
    {0, {0.6, 0.3, 0.2}}, {80, {0.95, 0.7, 0.6}}, {110, {0.95, 0.8, 0.7}}, {255, {1, 1, 0.95}}};
static const tf_alpha_point skin_alpha[] = {
    {0, 0}, {60, 0}, {80, 0.15}, {110, 0.05}, {160, 0.6}, {255, 0.9}};
static const tf_colour_point mri_colour[] = {
    {0, {0, 0, 0}}, {60, {0.55, 0.25, 0.15}}, {120, {0.9, 0.65, 0.5}}, {255, {1, 1, 1}}};
static const tf_alpha_point mri_alpha[] = {{0, 0}, {30, 0}, {80, 0.05}, {150, 0.3}, {255, 0.6}};

/* ---- generic, 0..255 ---- */
/* black, dark red, orange, yellow, white: the black-body radiation ramp */
static const tf_colour_point bbr_colour[] = {{0, {0, 0, 0}},
                                             {90, {0.75, 0.12, 0.05}},
                                             {170, {0.93, 0.62, 0.1}},
                                             {220, {0.98, 0.92, 0.45}},
                                             {255, {1, 1, 1}}};
static const tf_alpha_point bbr_alpha[] = {{0, 0}, {40, 0}, {255, 0.6}};

/* ---- CT, in HU, defined on -1000..2000 (the window of ct-bone and ct-skin) ---- */
/* muscle red and opaque enough to show the muscle masses; fat and air transparent, bone white */
static const tf_colour_point ct_muscle_colour[] = {{-1000, {0, 0, 0}},
                                                   {-100, {0.6, 0.45, 0.25}},
                                                   {0, {0.72, 0.3, 0.22}},
                                                   {50, {0.85, 0.25, 0.2}},
                                                   {150, {0.92, 0.5, 0.4}},
                                                   {400, {0.95, 0.9, 0.82}},
                                                   {2000, {1, 1, 1}}};
static const tf_alpha_point ct_muscle_alpha[] = {
    {-1000, 0}, {-20, 0}, {40, 0.25}, {90, 0.3}, {250, 0.45}, {600, 0.7}, {2000, 0.8}};
/* iodine-enhanced lumen (150..500 HU) red, bone ivory; soft tissue and fat transparent */
static const tf_colour_point ct_vessels_colour[] = {{-1000, {0, 0, 0}},
                                                    {100, {0.5, 0.05, 0.04}},
                                                    {200, {0.85, 0.15, 0.1}},
                                                    {420, {1, 0.55, 0.45}},
                                                    {700, {0.95, 0.9, 0.84}},
                                                    {2000, {1, 1, 1}}};
static const tf_alpha_point ct_vessels_alpha[] = {
    {-1000, 0}, {110, 0}, {180, 0.4}, {350, 0.6}, {600, 0.5}, {1200, 0.7}, {2000, 0.8}};
/* lung parenchyma (-900..-500 HU) translucent; air and everything denser transparent */
static const tf_colour_point ct_lung_colour[] = {{-1000, {0.3, 0.45, 0.75}},
                                                 {-820, {0.55, 0.7, 0.92}},
                                                 {-600, {0.9, 0.7, 0.65}},
                                                 {-400, {0.95, 0.55, 0.5}},
                                                 {2000, {1, 1, 1}}};
static const tf_alpha_point ct_lung_alpha[] = {
    {-1000, 0}, {-930, 0}, {-820, 0.1}, {-600, 0.15}, {-450, 0}, {2000, 0}};

/* ---- MRI, in percent of a robust window (--window-pct 1,99) ---- */
/* a soft ramp over the tissue range, for any weighting */
static const tf_colour_point mri_brain_colour[] = {{0, {0, 0, 0}},
                                                   {20, {0.45, 0.22, 0.12}},
                                                   {45, {0.85, 0.58, 0.42}},
                                                   {75, {0.96, 0.86, 0.76}},
                                                   {100, {1, 1, 1}}};
static const tf_alpha_point mri_brain_alpha[] = {{0, 0}, {12, 0}, {25, 0.05}, {45, 0.2},
                                                 {70, 0.35}, {100, 0.5}};
/* T1: CSF dark and transparent, grey and white matter and fat increasingly opaque */
static const tf_colour_point mri_t1_colour[] = {{0, {0, 0, 0}},
                                                {40, {0.62, 0.47, 0.42}},
                                                {65, {0.9, 0.8, 0.74}},
                                                {100, {1, 0.98, 0.92}}};
static const tf_alpha_point mri_t1_alpha[] = {{0, 0}, {22, 0}, {40, 0.1}, {65, 0.35},
                                              {85, 0.5}, {100, 0.6}};
/* T2: tissue faint and warm, fluid (CSF, oedema) bright and light blue */
static const tf_colour_point mri_t2_colour[] = {{0, {0, 0, 0}},
                                                {45, {0.62, 0.5, 0.45}},
                                                {68, {0.82, 0.7, 0.6}},
                                                {85, {0.55, 0.75, 1}},
                                                {100, {0.82, 0.92, 1}}};
static const tf_alpha_point mri_t2_alpha[] = {{0, 0}, {25, 0}, {45, 0.05}, {68, 0.1},
                                              {80, 0.4}, {100, 0.6}};

#define CORE_RANGE 0, 255, "core value"
#define CT_WINDOW "render with --window -1000,2000"
#define MRI_WINDOW "render with --window-pct 1,99 (the 1st and 99th percentiles)"

static const tf_preset_def presets[] = {
    {"vtk-ramp", "any", "blue-green-red colours, opacity ramp from 80",
     "after VTK's volume rendering examples (a colour ramp and a linear opacity ramp)", CORE_RANGE,
     "the voxel values as the core sees them (any window)", 0, 255, CURVES(vtk_colour, vtk_ramp_alpha)},
    {"vtk-tent", "any", "blue-green-red colours, opacity tent 100..156 (an iso-band)",
     "after VTK's examples (a tent opacity isolating one value band)", CORE_RANGE,
     "the voxel values as the core sees them (any window)", 0, 255, CURVES(vtk_colour, vtk_tent_alpha)},
    {"gray-ramp", "any", "grey ramp, opacity 0..0.5 linear",
     "after ParaView's Grayscale colour map with its default linear opacity", CORE_RANGE,
     "the voxel values as the core sees them (any window)", 0, 255, CURVES(gray_colour, gray_alpha)},
    {"blackbody", "any", "black-red-yellow-white, opacity ramp from 40 (simulations, MIP)",
     "after ParaView's Black-Body Radiation colour map", CORE_RANGE,
     "the voxel values as the core sees them (any window)", 0, 255, CURVES(bbr_colour, bbr_alpha)},
    {"ct-bone", "CT", "bone opaque (above about 300 HU), soft tissue transparent",
     "after 3D Slicer's CT-Bone preset", -1000, 2000, "HU", CT_WINDOW, 0, 255,
     CURVES(bone_colour, bone_alpha)},
    {"ct-skin", "CT", "a soft skin layer (about -300..300 HU) over opaque bone",
     "after 3D Slicer's CT-Soft-Tissue and CT-Bone presets", -1000, 2000, "HU", CT_WINDOW, 0, 255,
     CURVES(skin_colour, skin_alpha)},
    {"ct-muscle", "CT", "muscle red (30..90 HU), fat and air transparent, bone white",
     "after 3D Slicer's CT-Muscle preset", -1000, 2000, "HU", CT_WINDOW, -1000, 2000,
     CURVES(ct_muscle_colour, ct_muscle_alpha)},
    {"ct-vessels", "CT", "contrast-enhanced vessels red (150..500 HU), bone ivory",
     "after 3D Slicer's CT-Chest-Contrast-Enhanced and CT-Coronary-Arteries presets", -1000, 2000,
     "HU", CT_WINDOW, -1000, 2000, CURVES(ct_vessels_colour, ct_vessels_alpha)},
    {"ct-lung", "CT", "lung parenchyma (-930..-450 HU) translucent, all else transparent",
     "after 3D Slicer's CT-Lung preset", -1000, 2000, "HU", CT_WINDOW, -1000, 2000,
     CURVES(ct_lung_colour, ct_lung_alpha)},
    {"mri", "MRI", "warm ramp, opacity from 30 (the brainsmall head as stored, max 202)",
     "qvr's own, for the brainsmall MRI head", 0, 255, "stored u8 value",
     "render the u8 file as stored (no window)", 0, 255, CURVES(mri_colour, mri_alpha)},
    {"mri-brain", "MRI", "warm ramp over the tissue range, any weighting",
     "after 3D Slicer's MR-Default preset", 0, 100, "% of window", MRI_WINDOW, 0, 100,
     CURVES(mri_brain_colour, mri_brain_alpha)},
    {"mri-t1", "MRI", "T1: CSF transparent, grey/white matter and fat opaque",
     "after 3D Slicer's MR-Default preset, shifted for T1 contrast", 0, 100, "% of window",
     MRI_WINDOW, 0, 100, CURVES(mri_t1_colour, mri_t1_alpha)},
    {"mri-t2", "MRI", "T2: tissue faint, fluid (CSF) bright light blue",
     "after 3D Slicer's MR-T2-Brain preset", 0, 100, "% of window", MRI_WINDOW, 0, 100,
     CURVES(mri_t2_colour, mri_t2_alpha)},
};

size_t tf_preset_count(void)
{
    return N(presets);
}

const tf_preset_def *tf_preset_at(size_t i)
{
    return i < N(presets) ? &presets[i] : NULL;
}

const tf_preset_def *tf_preset_find(const char *name)
{
    for (size_t i = 0; i < N(presets); i++)
        if (strcmp(name, presets[i].name) == 0)
            return &presets[i];
    return NULL;
}

/* A curve read through a stride, so one evaluator serves both point types: x at offset 0,
 * channel ch at offset off. */
typedef struct {
    const char *base;
    size_t n, stride, off;
} curve_view;

static double cv_x(const curve_view *c, size_t i)
{
    double x;
    memcpy(&x, c->base + i * c->stride, sizeof x);
    return x;
}

static double cv_y(const curve_view *c, size_t i)
{
    double y;
    memcpy(&y, c->base + i * c->stride + c->off, sizeof y);
    return y;
}

/* The curve at v approached from below: piecewise linear, constant beyond the ends. (This is the
 * arithmetic of the first presets' evaluator, kept so their output stays the same bits.) */
static double cv_left(const curve_view *c, double v)
{
    if (v <= cv_x(c, 0))
        return cv_y(c, 0);
    if (v >= cv_x(c, c->n - 1))
        return cv_y(c, c->n - 1);
    size_t i = 1;
    while (cv_x(c, i) < v)
        i++;
    double t = (v - cv_x(c, i - 1)) / (cv_x(c, i) - cv_x(c, i - 1));
    return cv_y(c, i - 1) + t * (cv_y(c, i) - cv_y(c, i - 1));
}

/* Points of the curve at exactly v. */
static size_t cv_count_at(const curve_view *c, double v)
{
    size_t k = 0;
    for (size_t i = 0; i < c->n; i++)
        k += cv_x(c, i) == v;
    return k;
}

/* The curve at v approached from above: the last point at v where it has a step there. */
static double cv_right(const curve_view *c, double v)
{
    if (cv_count_at(c, v) < 2)
        return cv_left(c, v);
    size_t i = c->n;
    while (cv_x(c, i - 1) != v)
        i--;
    return cv_y(c, i - 1);
}

static uint32_t q16_unit(double x)
{
    double q = floor(x * 65536.0 + 0.5);
    return (uint32_t)(q < 0 ? 0 : (q > 65536 ? 65536 : q));
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int tf_curves_to_points(const tf_curves *c, double def_lo, double def_hi, qvr_voxel_type type,
                        qvr_tf_point *pts, size_t max_pts, size_t *n, char *err, size_t errlen)
{
    /* the width must be finite too: every (x - lo) / (hi - lo) below then is (a range such as
     * -1e308,1e308 has finite ends and an infinite width) */
    if (!(def_lo < def_hi) || !isfinite(def_lo) || !isfinite(def_hi) || !isfinite(def_hi - def_lo)) {
        err_set(err, errlen, "range %g,%g: expected LO,HI with LO < HI", def_lo, def_hi);
        return -1;
    }
    if (c->ncolour == 0 || c->nalpha == 0) {
        err_set(err, errlen, "no %s points (at least one is needed)",
                c->ncolour == 0 ? "colour" : "opacity");
        return -1;
    }
    curve_view cv[4];
    for (int ch = 0; ch < 3; ch++)
        cv[ch] = (curve_view){(const char *)c->colour, c->ncolour, sizeof *c->colour,
                              offsetof(tf_colour_point, rgb) + (size_t)ch * sizeof(double)};
    cv[3] = (curve_view){(const char *)c->alpha, c->nalpha, sizeof *c->alpha,
                         offsetof(tf_alpha_point, a)};
    static const char *const chname[4] = {"red", "green", "blue", "opacity"};
    for (int ch = 0; ch < 4; ch++) {
        const curve_view *v = &cv[ch];
        for (size_t i = 0; i < v->n; i++) {
            double x = cv_x(v, i), y = cv_y(v, i);
            if (!isfinite(x) || (i > 0 && x < cv_x(v, i - 1))) {
                err_set(err, errlen, "%s point %zu: x = %g is below the previous point's %g; "
                        "values must not decrease", ch == 3 ? "opacity" : "colour", i + 1, x,
                        i > 0 ? cv_x(v, i - 1) : x);
                return -1;
            }
            if (!(y >= 0 && y <= 1)) {
                err_set(err, errlen, "%s point %zu (x = %g): %s %g outside [0,1]",
                        ch == 3 ? "opacity" : "colour", i + 1, x, chname[ch], y);
                return -1;
            }
        }
    }
    /* the breakpoints: the range's ends and every x strictly inside it, sorted, unique */
    size_t cap = 2 + c->ncolour + c->nalpha, nb = 0;
    double *bp = malloc(cap * sizeof *bp);
    if (!bp) {
        err_set(err, errlen, "out of memory");
        return -1;
    }
    bp[nb++] = def_lo;
    bp[nb++] = def_hi;
    for (size_t i = 0; i < c->ncolour; i++)
        if (c->colour[i].x > def_lo && c->colour[i].x < def_hi)
            bp[nb++] = c->colour[i].x;
    for (size_t i = 0; i < c->nalpha; i++)
        if (c->alpha[i].x > def_lo && c->alpha[i].x < def_hi)
            bp[nb++] = c->alpha[i].x;
    qsort(bp, nb, sizeof *bp, cmp_double);
    size_t nu = 0;
    for (size_t i = 0; i < nb; i++)
        if (nu == 0 || bp[i] > bp[nu - 1])
            bp[nu++] = bp[i];
    const double vmax = type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    size_t count = 0;
    int rc = 0;
    for (size_t i = 0; i < nu; i++) {
        double x = bp[i];
        bool step = false;
        if (x > def_lo && x < def_hi)
            for (int ch = 0; ch < 4; ch++)
                step = step || cv_count_at(&cv[ch], x) >= 2;
        /* at the low end only the right limit is seen, at the high end only the left one;
         * a step inside gives both, left first */
        int side0 = x == def_lo ? 1 : 0, side1 = x == def_lo || step ? 1 : 0;
        for (int side = side0; side <= side1; side++) {
            if (count == max_pts) {
                err_set(err, errlen, "more than %zu control points after merging the colour and "
                        "opacity curves", max_pts);
                rc = -1;
                goto out;
            }
            double y[4];
            for (int ch = 0; ch < 4; ch++)
                y[ch] = side ? cv_right(&cv[ch], x) : cv_left(&cv[ch], x);
            double v = (x - def_lo) / (def_hi - def_lo) * vmax;
            double q = floor(v * 256.0 + 0.5);
            q = q < 0 ? 0 : (q > vmax * 256.0 ? vmax * 256.0 : q);
            pts[count].value = (uint32_t)q;
            pts[count].r = q16_unit(y[0]);
            pts[count].g = q16_unit(y[1]);
            pts[count].b = q16_unit(y[2]);
            pts[count].a = q16_unit(y[3]);
            count++;
        }
    }
    *n = count;
out:
    free(bp);
    return rc;
}

/* The shortest fixed-point text of x (fewest decimals) whose parse satisfies quant() == want. */
static void shortest(char *buf, size_t len, double x, uint32_t want, uint32_t (*quant)(double))
{
    for (int prec = 0; prec <= 17; prec++) {
        snprintf(buf, len, "%.*f", prec, x);
        if (quant(strtod(buf, NULL)) == want)
            return;
    }
}

static uint32_t q8_value(double v)
{
    return (uint32_t)floor(v * 256.0 + 0.5); /* io/tf.c's parse of a value (v >= 0) */
}

void tf_write_points(FILE *f, const qvr_tf_point *pts, size_t n, qvr_voxel_type type,
                     double phys_lo, double phys_hi, const char *phys_unit)
{
    const double vmax = type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    for (size_t i = 0; i < n; i++) {
        char t[5][32];
        shortest(t[0], sizeof t[0], pts[i].value / 256.0, pts[i].value, q8_value);
        const uint32_t ch[4] = {pts[i].r, pts[i].g, pts[i].b, pts[i].a};
        for (int k = 0; k < 4; k++)
            shortest(t[k + 1], sizeof t[k + 1], ch[k] / 65536.0, ch[k], q16_unit);
        fprintf(f, "%-10s %-8s %-8s %-8s %-8s", t[0], t[1], t[2], t[3], t[4]);
        if (phys_unit)
            fprintf(f, "  # %.6g %s", phys_lo + pts[i].value / 256.0 / vmax * (phys_hi - phys_lo),
                    phys_unit);
        fputc('\n', f);
    }
}
