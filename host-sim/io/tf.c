/*
 * tf.c - TF files, and presets by name (the format in tf.h; the preset database is
 * tf/presets.c).
 */
#include "io/tf.h"

#include "tf/presets.h"

#include <errno.h>
#include <sys/types.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint32_t q16_unit(double x)
{
    double q = floor(x * 65536.0 + 0.5);
    return (uint32_t)(q < 0 ? 0 : (q > 65536 ? 65536 : q));
}

int tf_preset(const char *name, qvr_voxel_type type, qvr_tf_point *pts, size_t *n)
{
    const tf_preset_def *p = tf_preset_find(name);
    if (!p)
        return -1;
    /* the database's curves are checked by tests/host/test_tf.c: this cannot fail */
    return tf_curves_to_points(&p->curves, p->def_lo, p->def_hi, type, pts, QVR_MAX_TF_POINTS, n,
                               NULL, 0) == 0 ? 0 : -1;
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
