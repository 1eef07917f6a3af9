/*
 * tf.c - TF files and presets (formats and preset definitions in tf.h).
 */
#include "io/tf.h"

#include <errno.h>
#include <sys/types.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    double v, x[3];
} curve3_point; /* colour curve point: value, r g b */
typedef struct {
    double v, a;
} curve1_point; /* opacity curve point */

typedef struct {
    const char *name;
    const curve3_point *colour;
    size_t ncolour;
    const curve1_point *alpha;
    size_t nalpha;
} preset;

#define N(a) (sizeof(a) / sizeof((a)[0]))

static const curve3_point vtk_colour[] = {{0, {0, 0, 1}}, {128, {0, 1, 0}}, {255, {1, 0, 0}}};
static const curve1_point vtk_ramp_alpha[] = {{0, 0}, {80, 0}, {160, 0.3}, {255, 0.8}};
static const curve1_point vtk_tent_alpha[] = {{100, 0}, {128, 0.5}, {156, 0}};
static const curve3_point gray_colour[] = {{0, {0, 0, 0}}, {255, {1, 1, 1}}};
static const curve1_point gray_alpha[] = {{0, 0}, {255, 0.5}};
static const curve3_point bone_colour[] = {
    {0, {0.5, 0.35, 0.25}}, {110, {0.85, 0.75, 0.6}}, {255, {1, 1, 0.95}}};
static const curve1_point bone_alpha[] = {{0, 0}, {110, 0}, {160, 0.6}, {255, 0.9}};
static const curve3_point skin_colour[] = {
    {0, {0.6, 0.3, 0.2}}, {80, {0.95, 0.7, 0.6}}, {110, {0.95, 0.8, 0.7}}, {255, {1, 1, 0.95}}};
static const curve1_point skin_alpha[] = {
    {0, 0}, {60, 0}, {80, 0.15}, {110, 0.05}, {160, 0.6}, {255, 0.9}};
static const curve3_point mri_colour[] = {
    {0, {0, 0, 0}}, {60, {0.55, 0.25, 0.15}}, {120, {0.9, 0.65, 0.5}}, {255, {1, 1, 1}}};
static const curve1_point mri_alpha[] = {{0, 0}, {30, 0}, {80, 0.05}, {150, 0.3}, {255, 0.6}};

static const preset presets[] = {
    {"vtk-ramp", vtk_colour, N(vtk_colour), vtk_ramp_alpha, N(vtk_ramp_alpha)},
    {"vtk-tent", vtk_colour, N(vtk_colour), vtk_tent_alpha, N(vtk_tent_alpha)},
    {"gray-ramp", gray_colour, N(gray_colour), gray_alpha, N(gray_alpha)},
    {"ct-bone", bone_colour, N(bone_colour), bone_alpha, N(bone_alpha)},
    {"ct-skin", skin_colour, N(skin_colour), skin_alpha, N(skin_alpha)},
    {"mri", mri_colour, N(mri_colour), mri_alpha, N(mri_alpha)},
};

/* Piecewise-linear interpolation of channel c of a curve at v, constant beyond the ends.
 * The curves are read through a stride so one function serves both point types. */
static double interp(const void *pts, size_t n, size_t stride, size_t off, double v)
{
#define PV(i) (*(const double *)((const char *)pts + (i) * stride))
#define PX(i) (*(const double *)((const char *)pts + (i) * stride + off))
    if (v <= PV(0))
        return PX(0);
    if (v >= PV(n - 1))
        return PX(n - 1);
    size_t i = 1;
    while (PV(i) < v)
        i++;
    double t = (v - PV(i - 1)) / (PV(i) - PV(i - 1));
    return PX(i - 1) + t * (PX(i) - PX(i - 1));
#undef PV
#undef PX
}

static uint32_t q16_unit(double x)
{
    double q = floor(x * 65536.0 + 0.5);
    return (uint32_t)(q < 0 ? 0 : (q > 65536 ? 65536 : q));
}

int tf_preset(const char *name, qvr_voxel_type type, qvr_tf_point *pts, size_t *n)
{
    const preset *p = NULL;
    for (size_t i = 0; i < N(presets); i++)
        if (strcmp(name, presets[i].name) == 0)
            p = &presets[i];
    if (!p)
        return -1;
    /* The union of both curves' breakpoints, ascending (both lists are ascending: merge). */
    double vals[32];
    size_t nv = 0, ic = 0, ia = 0;
    while (ic < p->ncolour || ia < p->nalpha) {
        double v;
        if (ia >= p->nalpha || (ic < p->ncolour && p->colour[ic].v <= p->alpha[ia].v))
            v = p->colour[ic++].v;
        else
            v = p->alpha[ia++].v;
        if (nv == 0 || v > vals[nv - 1])
            vals[nv++] = v;
    }
    const uint32_t scale = type == QVR_VOXEL_U16 ? 257u : 1u;
    for (size_t i = 0; i < nv; i++) {
        double v = vals[i];
        pts[i].value = (uint32_t)v * scale * 256u; /* preset values are integers */
        pts[i].r = q16_unit(interp(p->colour, p->ncolour, sizeof *p->colour,
                                   offsetof(curve3_point, x[0]), v));
        pts[i].g = q16_unit(interp(p->colour, p->ncolour, sizeof *p->colour,
                                   offsetof(curve3_point, x[1]), v));
        pts[i].b = q16_unit(interp(p->colour, p->ncolour, sizeof *p->colour,
                                   offsetof(curve3_point, x[2]), v));
        pts[i].a = q16_unit(interp(p->alpha, p->nalpha, sizeof *p->alpha,
                                   offsetof(curve1_point, a), v));
    }
    *n = nv;
    return 0;
}

int tf_parse_file(const char *path, qvr_voxel_type type, qvr_tf_point *pts, size_t *n,
                  char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "--tf %s: not a preset (%s) and cannot open as a file: %s", path,
                 TF_PRESET_NAMES, strerror(errno));
        return -1;
    }
    const double vmax = type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    char *line = NULL;
    size_t cap = 0, count = 0;
    unsigned long lineno = 0;
    int rc = 0;
    ssize_t got;
    while ((got = getline(&line, &cap, f)) >= 0) {
        lineno++;
        if (memchr(line, '\0', (size_t)got)) {
            /* the C string functions below would stop there: a binary file, not a TF */
            snprintf(err, errlen, "%s:%lu: not a text file (a NUL byte)", path, lineno);
            rc = -1;
            goto out;
        }
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        double num[5];
        int k = 0;
        char *s = line, *end;
        for (;;) {
            while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n' || *s == ',')
                s++;
            if (*s == '\0')
                break;
            if (k == 5) {
                snprintf(err, errlen, "%s:%lu: more than 5 numbers (expected `value r g b alpha`)",
                         path, lineno);
                rc = -1;
                goto out;
            }
            errno = 0;
            num[k] = strtod(s, &end);
            if (end == s || errno == ERANGE || !isfinite(num[k]) ||
                (*end && !strchr(" \t\r\n,", *end))) {
                /* the offending word only, at most 20 bytes: the line's CR/LF never reaches
                 * the one-line message */
                size_t wlen = strcspn(s, " \t\r\n,");
                snprintf(err, errlen, "%s:%lu: not a number: \"%.*s\"%s (expected `value r g b "
                         "alpha`)", path, lineno, (int)(wlen > 20 ? 20 : wlen), s,
                         wlen > 20 ? "..." : "");
                rc = -1;
                goto out;
            }
            k++;
            s = end;
        }
        if (k == 0)
            continue;
        if (k != 5) {
            snprintf(err, errlen, "%s:%lu: %d numbers; expected 5: `value r g b alpha`", path,
                     lineno, k);
            rc = -1;
            goto out;
        }
        if (num[0] < 0 || num[0] > vmax) {
            snprintf(err, errlen, "%s:%lu: value %g outside 0..%g (the %s voxel range)", path,
                     lineno, num[0], vmax, type == QVR_VOXEL_U16 ? "u16" : "u8");
            rc = -1;
            goto out;
        }
        for (int c = 1; c < 5; c++) {
            if (num[c] < 0 || num[c] > 1) {
                snprintf(err, errlen, "%s:%lu: %s = %g outside [0,1]", path, lineno,
                         (const char *[]){"", "r", "g", "b", "alpha"}[c], num[c]);
                rc = -1;
                goto out;
            }
        }
        if (count == QVR_MAX_TF_POINTS) {
            snprintf(err, errlen, "%s:%lu: more than %d control points", path, lineno,
                     QVR_MAX_TF_POINTS);
            rc = -1;
            goto out;
        }
        qvr_tf_point p;
        p.value = (uint32_t)floor(num[0] * 256.0 + 0.5);
        p.r = q16_unit(num[1]);
        p.g = q16_unit(num[2]);
        p.b = q16_unit(num[3]);
        p.a = q16_unit(num[4]);
        if (count > 0 && p.value < pts[count - 1].value) {
            snprintf(err, errlen, "%s:%lu: value %g is below the previous point's; values must "
                     "not decrease", path, lineno, num[0]);
            rc = -1;
            goto out;
        }
        pts[count++] = p;
    }
    if (ferror(f)) {
        snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
        rc = -1;
    } else if (count == 0) {
        snprintf(err, errlen, "%s: no control points (expected lines `value r g b alpha`)", path);
        rc = -1;
    }
out:
    free(line);
    fclose(f);
    if (rc == 0)
        *n = count;
    return rc;
}

int tf_load(const char *spec, qvr_voxel_type type, qvr_tf_point *pts, size_t *n, char *err,
            size_t errlen)
{
    if (tf_preset(spec, type, pts, n) == 0)
        return 0;
    return tf_parse_file(spec, type, pts, n, err, errlen);
}
