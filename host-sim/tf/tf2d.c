/*
 * tf2d.c - 2D transfer functions on (value, gradient magnitude): the file format, Levoy's
 * iso-surface opacity, and the volume's largest gradient magnitude (tf/tf2d.h).
 *
 * The 2D TF file (text; `#` starts a comment to the end of the line, blank lines are skipped,
 * numbers separated by blanks):
 *
 *   qvr-tf2d 1                       the first line that is not blank or a comment
 *   gmag-max G                       |g| of the last gradient node, (0, 65536] value units per
 *                                    smallest spacing (qvr.h's world gradient); exactly once
 *   rect V0 V1 G0 G1 r g b a         a rectangle: opacity a and colour r g b wherever
 *                                    V0 <= value <= V1 and G0 <= |g| <= G1
 *   iso  V W r g b a                 Levoy's iso-surface band around value V with transition
 *                                    thickness W > 0: opacity a (1 - |V - value| / (W |g|))
 *                                    where that is >= 0 and |g| > 0 (a at |g| = 0, value = V)
 *
 * Values are voxel values as the core sees them (0..255 u8, 0..65535 u16, after --window), |g|
 * in value units per smallest spacing, r g b a in [0,1] (a is opacity per unit distance, like the
 * 1D TF's). At least one rect or iso line, at most TF2D_MAX_SHAPES. Every node of the table
 * (value node i at min(i, 255) for u8 or min(256 i, 65535) for u16, gradient node j at
 * |g| = j G / 32) gets from the shapes k covering it with opacities a_k:
 *   opacity 1 - prod_k (1 - a_k), colour sum_k a_k c_k / sum_k a_k,
 * and where no shape adds opacity, the colour of the shape nearest in value (a rect's distance is
 * 0 inside [V0, V1]; the first of equals), so that the bilinear interpolation of colour between
 * nodes never pulls towards black at a shape's edge. The core interpolates bilinearly between
 * nodes, so a rect's edges spread over one node spacing (1 value for u8, 256 for u16, G/32 in |g|).
 * Channels are stored as UQ0.16 floor(65535 x + 0.5).
 *
 * Example (a bone surface and a skin band in a CT windowed to u8):
 *   qvr-tf2d 1
 *   gmag-max 60
 *   iso  40 1.5   0.9 0.6 0.5 0.4     # skin
 *   rect 120 255 8 60   1 1 0.95 0.9   # bone, only where the gradient is steep
 */
#include "tf/tf2d.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "common/err_line.h"

typedef struct {
    int iso;            /* 1: iso band, 0: rectangle */
    double v0, v1;      /* rect: value range; iso: v0 = V */
    double g0, g1;      /* rect: |g| range */
    double width;       /* iso: W */
    double rgb[3], a;
} tf2d_shape;

static double shape_alpha(const tf2d_shape *s, double v, double g)
{
    if (!s->iso)
        return (v >= s->v0 && v <= s->v1 && g >= s->g0 && g <= s->g1) ? s->a : 0.0;
    double d = fabs(s->v0 - v);
    if (g > 0)
        return d <= s->width * g ? s->a * (1.0 - d / (s->width * g)) : 0.0;
    return d == 0 ? s->a : 0.0;
}

static double shape_distance(const tf2d_shape *s, double v)
{
    if (s->iso)
        return fabs(s->v0 - v);
    return v < s->v0 ? s->v0 - v : v > s->v1 ? v - s->v1 : 0.0;
}

static uint16_t unit16(double x)
{
    double q = floor(x * 65535.0 + 0.5);
    return (uint16_t)(q < 0 ? 0 : q > 65535 ? 65535 : q);
}

/* Fills the table from the shapes (the rules at the top of this file). */
static void rasterise(const tf2d_shape *sh, size_t n, qvr_voxel_type type, uint32_t gmag_max_q8,
                      uint16_t *rgba)
{
    const double vmax = type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    const double vstep = type == QVR_VOXEL_U16 ? 256.0 : 1.0;
    const double gmax = gmag_max_q8 / 256.0;
    const double gnodes = (double)(QVR_TF2D_GRAD_NODES - 1);
    for (uint32_t j = 0; j < QVR_TF2D_GRAD_NODES; j++) {
        double g = j * gmax / gnodes;
        for (uint32_t i = 0; i < QVR_TF2D_VALUE_NODES; i++) {
            double v = fmin(i * vstep, vmax);
            double transmit = 1.0, wsum = 0.0, c[3] = {0, 0, 0}, best = INFINITY;
            const double *nearest = sh[0].rgb;
            for (size_t k = 0; k < n; k++) {
                double a = shape_alpha(&sh[k], v, g);
                transmit *= 1.0 - a;
                wsum += a;
                for (int ch = 0; ch < 3; ch++)
                    c[ch] += a * sh[k].rgb[ch];
                double d = shape_distance(&sh[k], v);
                if (d < best) {
                    best = d;
                    nearest = sh[k].rgb;
                }
            }
            uint16_t *node = rgba + 4u * (j * QVR_TF2D_VALUE_NODES + i);
            for (int ch = 0; ch < 3; ch++)
                node[ch] = unit16(wsum > 0 ? c[ch] / wsum : nearest[ch]);
            node[3] = unit16(1.0 - transmit);
        }
    }
}

/* A line's numbers after its keyword: 0 and *k, or -1 with the message. */
static int line_numbers(const char *path, unsigned long lineno, char *s, double *num, int max,
                        int *k, char *err, size_t errlen)
{
    *k = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
            s++;
        if (!*s)
            return 0;
        if (*k == max) {
            err_set(err, errlen, "%s:%lu: more than %d numbers", path, lineno, max);
            return -1;
        }
        char *end;
        errno = 0;
        num[*k] = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(num[*k]) ||
            (*end && !strchr(" \t\r\n", *end))) {
            size_t wl = strcspn(s, " \t\r\n");
            err_set(err, errlen, "%s:%lu: not a number: \"%.*s\"%s", path, lineno,
                    (int)(wl > 20 ? 20 : wl), s, wl > 20 ? "..." : "");
            return -1;
        }
        (*k)++;
        s = end;
    }
}

static int check_unit(const char *path, unsigned long lineno, const double *c, char *err,
                      size_t errlen)
{
    static const char *const nm[4] = {"r", "g", "b", "a"};
    for (int i = 0; i < 4; i++)
        if (!(c[i] >= 0 && c[i] <= 1)) {
            err_set(err, errlen, "%s:%lu: %s = %g outside [0,1]", path, lineno, nm[i], c[i]);
            return -1;
        }
    return 0;
}

int tf2d_load(const char *path, qvr_voxel_type type, uint16_t *rgba, uint32_t *gmag_max_q8,
              char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        err_set(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    const double vmax = type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    const char *tname = type == QVR_VOXEL_U16 ? "u16" : "u8";
    tf2d_shape *sh = malloc(TF2D_MAX_SHAPES * sizeof *sh);
    char *line = NULL;
    size_t cap = 0, nsh = 0;
    unsigned long lineno = 0;
    bool have_header = false, have_gmax = false;
    double gmax = 0;
    int rc = -1;
    ssize_t got;
    if (!sh) {
        err_set(err, errlen, "%s: out of memory", path);
        goto out;
    }
    while ((got = getline(&line, &cap, f)) >= 0) {
        lineno++;
        if (memchr(line, '\0', (size_t)got)) {
            err_set(err, errlen, "%s:%lu: not a text file (a NUL byte)", path, lineno);
            goto out;
        }
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char *s = line;
        while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
            s++;
        if (!*s)
            continue;
        size_t kl = strcspn(s, " \t\r\n");
        char kw[16];
        snprintf(kw, sizeof kw, "%.*s", (int)(kl < 15 ? kl : 15), s);
        double num[9];
        int k;
        if (!have_header) {
            if (strcmp(kw, "qvr-tf2d") != 0 || kl > 8) {
                err_set(err, errlen, "%s:%lu: not a 2D TF file: the first line must be `qvr-tf2d "
                        "1`", path, lineno);
                goto out;
            }
            if (line_numbers(path, lineno, s + kl, num, 1, &k, err, errlen) != 0)
                goto out;
            if (k != 1 || num[0] != 1) {
                err_set(err, errlen, "%s:%lu: qvr-tf2d version %s: only version 1 is known",
                        path, lineno, k ? "other than 1" : "missing");
                goto out;
            }
            have_header = true;
            continue;
        }
        int want;
        if (!strcmp(kw, "gmag-max") && kl == 8)
            want = 1;
        else if (!strcmp(kw, "rect") && kl == 4)
            want = 8;
        else if (!strcmp(kw, "iso") && kl == 3)
            want = 6;
        else {
            err_set(err, errlen, "%s:%lu: unknown line \"%.20s\" (expected gmag-max G, rect V0 V1 "
                    "G0 G1 r g b a, or iso V W r g b a)", path, lineno, kw);
            goto out;
        }
        if (line_numbers(path, lineno, s + kl, num, want, &k, err, errlen) != 0)
            goto out;
        if (k != want) {
            err_set(err, errlen, "%s:%lu: %s takes %d numbers, not %d (%s)", path, lineno, kw,
                    want, k, want == 1 ? "gmag-max G" : want == 8 ? "rect V0 V1 G0 G1 r g b a"
                                                                  : "iso V W r g b a");
            goto out;
        }
        if (want == 1) {
            if (have_gmax) {
                err_set(err, errlen, "%s:%lu: gmag-max given twice", path, lineno);
                goto out;
            }
            if (!(num[0] > 0 && num[0] <= 65536)) {
                err_set(err, errlen, "%s:%lu: gmag-max %g outside (0, 65536]", path, lineno,
                        num[0]);
                goto out;
            }
            gmax = num[0];
            have_gmax = true;
            continue;
        }
        if (nsh == TF2D_MAX_SHAPES) {
            err_set(err, errlen, "%s:%lu: more than %d rect and iso lines", path, lineno,
                    TF2D_MAX_SHAPES);
            goto out;
        }
        tf2d_shape *p = &sh[nsh];
        memset(p, 0, sizeof *p);
        const double *c;
        if (want == 8) {
            if (!(num[0] >= 0 && num[0] <= num[1] && num[1] <= vmax)) {
                err_set(err, errlen, "%s:%lu: rect values %g..%g: need 0 <= V0 <= V1 <= %g (the "
                        "%s voxel range)", path, lineno, num[0], num[1], vmax, tname);
                goto out;
            }
            if (!(num[2] >= 0 && num[2] <= num[3])) {
                err_set(err, errlen, "%s:%lu: rect |g| %g..%g: need 0 <= G0 <= G1", path, lineno,
                        num[2], num[3]);
                goto out;
            }
            p->v0 = num[0];
            p->v1 = num[1];
            p->g0 = num[2];
            p->g1 = num[3];
            c = num + 4;
        } else {
            p->iso = 1;
            if (!(num[0] >= 0 && num[0] <= vmax)) {
                err_set(err, errlen, "%s:%lu: iso value %g outside 0..%g (the %s voxel range)",
                        path, lineno, num[0], vmax, tname);
                goto out;
            }
            if (!(num[1] > 0 && num[1] <= 65536)) {
                err_set(err, errlen, "%s:%lu: iso width %g outside (0, 65536]", path, lineno,
                        num[1]);
                goto out;
            }
            p->v0 = num[0];
            p->width = num[1];
            c = num + 2;
        }
        if (check_unit(path, lineno, c, err, errlen) != 0)
            goto out;
        memcpy(p->rgb, c, sizeof p->rgb);
        p->a = c[3];
        nsh++;
    }
    if (ferror(f)) {
        err_set(err, errlen, "%s: cannot read: %s", path, strerror(errno));
        goto out;
    }
    if (!have_header) {
        err_set(err, errlen, "%s: empty: expected a first line `qvr-tf2d 1`", path);
        goto out;
    }
    if (!have_gmax) {
        err_set(err, errlen, "%s: no gmag-max line (gmag-max G, G in (0, 65536])", path);
        goto out;
    }
    if (nsh == 0) {
        err_set(err, errlen, "%s: no rect or iso line", path);
        goto out;
    }
    /* UQ24.8 rounded half up; at least 1 (a G below 1/512 still names a non-empty axis) */
    double q = floor(gmax * 256.0 + 0.5);
    *gmag_max_q8 = q < 1 ? 1u : (uint32_t)q;
    rasterise(sh, nsh, type, *gmag_max_q8, rgba);
    rc = 0;
out:
    free(line);
    free(sh);
    fclose(f);
    return rc;
}

/* The 1D TF at core value v (UQ24.8 control points): piecewise linear, constant beyond the
 * ends, the later point at a repeated value (qvr.h). ch: 0..3 = r g b a, result in [0,1]. */
static double tf_eval(const qvr_tf_point *tf, size_t n, double v, int ch)
{
#define CH(p) ((ch == 0 ? (p).r : ch == 1 ? (p).g : ch == 2 ? (p).b : (p).a) / 65536.0)
    if (v <= tf[0].value / 256.0) {
        size_t i = 0; /* the later of points repeated at the first value */
        while (i + 1 < n && tf[i + 1].value == tf[0].value && v == tf[0].value / 256.0)
            i++;
        return CH(tf[i]);
    }
    for (size_t i = 1; i < n; i++) {
        double x0 = tf[i - 1].value / 256.0, x1 = tf[i].value / 256.0;
        if (v < x1) {
            double t = (v - x0) / (x1 - x0);
            return CH(tf[i - 1]) + t * (CH(tf[i]) - CH(tf[i - 1]));
        }
        if (v == x1) {
            size_t k = i;
            while (k + 1 < n && tf[k + 1].value == tf[i].value)
                k++;
            return CH(tf[k]);
        }
    }
    return CH(tf[n - 1]);
#undef CH
}

int tf2d_from_iso(const double *iso, size_t n, double width, const qvr_tf_point *tf, size_t tf_n,
                  qvr_voxel_type type, uint32_t gmag_max_q8, uint16_t *rgba, char *err,
                  size_t errlen)
{
    const double vmax = type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    if (n == 0 || n > TF2D_MAX_SHAPES) {
        err_set(err, errlen, "%zu iso-values: expected 1..%d", n, TF2D_MAX_SHAPES);
        return -1;
    }
    if (!(width > 0 && width <= 65536)) {
        err_set(err, errlen, "iso width %g outside (0, 65536]", width);
        return -1;
    }
    if (tf_n == 0 || tf_n > QVR_MAX_TF_POINTS) {
        err_set(err, errlen, "%zu TF points: expected 1..%d", tf_n, QVR_MAX_TF_POINTS);
        return -1;
    }
    if (gmag_max_q8 == 0 || gmag_max_q8 > 65536u * 256u) {
        err_set(err, errlen, "gmag-max %g outside (0, 65536] (0: pass tf2d_volume_gmag_max)",
                gmag_max_q8 / 256.0);
        return -1;
    }
    for (size_t i = 1; i < tf_n; i++)
        if (tf[i].value < tf[i - 1].value) {
            err_set(err, errlen, "TF point %zu: values must not decrease", i + 1);
            return -1;
        }
    tf2d_shape *sh = malloc(n * sizeof *sh);
    if (!sh) {
        err_set(err, errlen, "out of memory");
        return -1;
    }
    for (size_t k = 0; k < n; k++) {
        if (!(iso[k] >= 0 && iso[k] <= vmax)) {
            err_set(err, errlen, "iso-value %g outside 0..%g (the %s voxel range)", iso[k], vmax,
                    type == QVR_VOXEL_U16 ? "u16" : "u8");
            free(sh);
            return -1;
        }
        memset(&sh[k], 0, sizeof sh[k]);
        sh[k].iso = 1;
        sh[k].v0 = iso[k];
        sh[k].width = width;
        for (int ch = 0; ch < 3; ch++)
            sh[k].rgb[ch] = tf_eval(tf, tf_n, iso[k], ch);
        sh[k].a = fmin(tf_eval(tf, tf_n, iso[k], 3), 1.0);
    }
    rasterise(sh, n, type, gmag_max_q8, rgba);
    free(sh);
    return 0;
}

static double voxel(const qvr_volume *vol, long i, long j, long k)
{
    /* indices clamped to the grid per axis: the border voxel repeats (qvr.h) */
    long nx = vol->nx, ny = vol->ny, nz = vol->nz;
    i = i < 0 ? 0 : i >= nx ? nx - 1 : i;
    j = j < 0 ? 0 : j >= ny ? ny - 1 : j;
    k = k < 0 ? 0 : k >= nz ? nz - 1 : k;
    size_t idx = (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
    return vol->type == QVR_VOXEL_U16 ? ((const uint16_t *)vol->voxels)[idx]
                                      : ((const uint8_t *)vol->voxels)[idx];
}

uint32_t tf2d_volume_gmag_max(const qvr_volume *vol, qvr_gradient op)
{
    double s[3], smin;
    for (int a = 0; a < 3; a++)
        s[a] = vol->spacing[a] / 65536.0;
    smin = fmin(s[0], fmin(s[1], s[2]));
    static const double w[3] = {1, 2, 1};
    double best = 0;
    for (long k = 0; k < (long)vol->nz; k++)
        for (long j = 0; j < (long)vol->ny; j++)
            for (long i = 0; i < (long)vol->nx; i++) {
                double g[3];
                if (op == QVR_GRADIENT_SOBEL) {
                    double d[3] = {0, 0, 0};
                    for (int b = -1; b <= 1; b++)
                        for (int c = -1; c <= 1; c++) {
                            double wt = w[b + 1] * w[c + 1];
                            d[0] += wt * (voxel(vol, i + 1, j + b, k + c) -
                                          voxel(vol, i - 1, j + b, k + c));
                            d[1] += wt * (voxel(vol, i + b, j + 1, k + c) -
                                          voxel(vol, i + b, j - 1, k + c));
                            d[2] += wt * (voxel(vol, i + b, j + c, k + 1) -
                                          voxel(vol, i + b, j + c, k - 1));
                        }
                    for (int a = 0; a < 3; a++)
                        g[a] = d[a] / 32.0;
                } else {
                    g[0] = (voxel(vol, i + 1, j, k) - voxel(vol, i - 1, j, k)) / 2.0;
                    g[1] = (voxel(vol, i, j + 1, k) - voxel(vol, i, j - 1, k)) / 2.0;
                    g[2] = (voxel(vol, i, j, k + 1) - voxel(vol, i, j, k - 1)) / 2.0;
                }
                double m2 = 0;
                for (int a = 0; a < 3; a++) {
                    double ga = g[a] * smin / s[a]; /* per smallest spacing */
                    m2 += ga * ga;
                }
                double m = sqrt(m2);
                best = m > best ? m : best;
            }
    /* The trilinear interpolant of the voxel gradients never exceeds the largest of them (the
     * norm is convex), so this bounds every sample's |g|. UQ24.8, rounded up, at least 1. */
    double q = ceil(best * 256.0);
    if (q < 1)
        q = 1;
    if (q > 65536.0 * 256.0)
        q = 65536.0 * 256.0;
    return (uint32_t)q;
}
