/*
 * import_paraview.c - ParaView's exported colour-map and opacity presets (JSON, through json-c);
 * the subset is documented in tf/import.h.
 */
#include <json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/err_line.h"
#include "tf/import.h"

/* Larger magnitudes are refused: tf_curves_to_points (presets.c) takes differences of values
 * (x - lo, hi - lo, x1 - x0), which overflow to inf beyond DBL_MAX / 2 and give NaN (inf / inf),
 * an undefined conversion to the integer control points. No preset needs more than 1e300 (the
 * ranges are Hounsfield units, intensities, percents). */
#define PV_MAX_ABS 1e300

/* The numbers of an array member key of obj, in a malloc'd list; 1 and *n, 0 when the key is
 * absent, -1 (one line in err) when it is not an array of finite numbers within +-PV_MAX_ABS
 * whose count is a multiple of per (and at least per). */
static int number_array(const char *path, const char *pname, json_object *obj, const char *key,
                        size_t per, double **out, size_t *n, char *err, size_t errlen)
{
    json_object *a;
    *out = NULL;
    *n = 0;
    if (!json_object_object_get_ex(obj, key, &a))
        return 0;
    if (!json_object_is_type(a, json_type_array)) {
        err_set(err, errlen, "%s: preset \"%s\": \"%s\" is not an array of numbers", path, pname,
                key);
        return -1;
    }
    size_t len = json_object_array_length(a);
    if (len < per || len % per != 0) {
        err_set(err, errlen, "%s: preset \"%s\": \"%s\" has %zu numbers; expected a positive "
                "multiple of %zu (%s per point)", path, pname, key, len, per,
                per == 4 && !strcmp(key, "RGBPoints") ? "x r g b" : "x alpha midpoint sharpness");
        return -1;
    }
    double *v = malloc(len * sizeof *v);
    if (!v) {
        err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    for (size_t i = 0; i < len; i++) {
        json_object *e = json_object_array_get_idx(a, i);
        if (!json_object_is_type(e, json_type_double) && !json_object_is_type(e, json_type_int)) {
            err_set(err, errlen, "%s: preset \"%s\": \"%s\"[%zu] is not a number", path, pname,
                    key, i);
            free(v);
            return -1;
        }
        v[i] = json_object_get_double(e);
        if (!isfinite(v[i])) {
            err_set(err, errlen, "%s: preset \"%s\": \"%s\"[%zu] is not finite", path, pname, key,
                    i);
            free(v);
            return -1;
        }
        if (fabs(v[i]) > PV_MAX_ABS) {
            err_set(err, errlen, "%s: preset \"%s\": \"%s\"[%zu] = %g is outside -1e300..1e300",
                    path, pname, key, i, v[i]);
            free(v);
            return -1;
        }
    }
    *out = v;
    *n = len;
    return 1;
}

static const char *preset_name(json_object *o)
{
    json_object *nm;
    if (json_object_is_type(o, json_type_object) && json_object_object_get_ex(o, "Name", &nm) &&
        json_object_is_type(nm, json_type_string))
        return json_object_get_string(nm);
    return NULL;
}

/* Builds the curves from the chosen preset object. */
static int read_preset(const char *path, json_object *o, tf_import *t, char *err, size_t errlen)
{
    const char *pname = t->name;
    double *rgb = NULL, *op = NULL;
    size_t nrgb = 0, nop = 0;
    int have_rgb = number_array(path, pname, o, "RGBPoints", 4, &rgb, &nrgb, err, errlen);
    if (have_rgb < 0)
        return -1;
    if (have_rgb == 0) {
        json_object *x;
        err_set(err, errlen, "%s: preset \"%s\": no \"RGBPoints\"%s", path, pname,
                json_object_object_get_ex(o, "IndexedColors", &x)
                    ? " (a categorical map with IndexedColors only is not supported)"
                    : " (expected [x r g b ...])");
        return -1;
    }
    int have_op = number_array(path, pname, o, "Points", 4, &op, &nop, err, errlen);
    if (have_op < 0) {
        free(rgb);
        return -1;
    }
    int rc = -1;
    size_t nc = nrgb / 4;
    t->colour = malloc(nc * sizeof *t->colour);
    /* each opacity segment may gain one point (the midpoint) or two (a step) */
    size_t np = have_op ? nop / 4 : 0;
    t->alpha = malloc((np ? 3 * np : 2) * sizeof *t->alpha);
    if (!t->colour || !t->alpha) {
        err_set(err, errlen, "%s: out of memory", path);
        goto out;
    }
    for (size_t i = 0; i < nc; i++) {
        t->colour[i].x = rgb[4 * i];
        for (int c = 0; c < 3; c++)
            t->colour[i].rgb[c] = rgb[4 * i + 1 + (size_t)c];
    }
    t->ncolour = nc;
    double lo = t->colour[0].x, hi = t->colour[nc - 1].x;
    size_t na = 0, approximated = 0;
    for (size_t i = 0; i < np; i++) {
        double x = op[4 * i], a = op[4 * i + 1], mid = op[4 * i + 2], sharp = op[4 * i + 3];
        if (!(mid >= 0 && mid <= 1) || !(sharp >= 0 && sharp <= 1)) {
            err_set(err, errlen, "%s: preset \"%s\": \"Points\" point %zu: midpoint %g, "
                    "sharpness %g; both must be in [0,1]", path, pname, i + 1, mid, sharp);
            goto out;
        }
        if (i > 0 && x < op[4 * (i - 1)]) {
            err_set(err, errlen, "%s: preset \"%s\": \"Points\" point %zu: x = %g is below the "
                    "previous point's %g; values must not decrease", path, pname, i + 1, x,
                    op[4 * (i - 1)]);
            goto out;
        }
        t->alpha[na++] = (tf_alpha_point){x, a};
        if (i + 1 == np)
            break;
        /* VTK keeps a point's midpoint and sharpness for the segment to the next point */
        double x1 = op[4 * (i + 1)], a1 = op[4 * (i + 1) + 1];
        if (x1 <= x)
            continue;
        double xm = x + (mid < 1e-5 ? 1e-5 : mid > 1 - 1e-5 ? 1 - 1e-5 : mid) * (x1 - x);
        if (sharp > 0.99) {
            t->alpha[na++] = (tf_alpha_point){xm, a};
            t->alpha[na++] = (tf_alpha_point){xm, a1};
        } else {
            if (sharp >= 0.01)
                approximated++;
            if (mid != 0.5)
                t->alpha[na++] = (tf_alpha_point){xm, 0.5 * (a + a1)};
        }
    }
    if (approximated)
        tf_import_note(t, "%zu opacity segment(s) with sharpness between 0.01 and 0.99: VTK's "
                       "Hermite curve approximated by the linear one (sharpness 0)", approximated);
    if (np) {
        if (op[0] < lo)
            lo = op[0];
        if (op[4 * (np - 1)] > hi)
            hi = op[4 * (np - 1)];
    }
    if (!(lo < hi)) {
        err_set(err, errlen, "%s: preset \"%s\": all points at x = %g; the preset needs a range "
                "(LO < HI)", path, pname, lo);
        goto out;
    }
    if (!np) {
        t->alpha[na++] = (tf_alpha_point){lo, 0};
        t->alpha[na++] = (tf_alpha_point){hi, 1};
        tf_import_note(t, "no \"Points\" (opacity): ParaView's default, 0 at %g to 1 at %g", lo,
                       hi);
    }
    t->nalpha = na;
    t->lo = lo;
    t->hi = hi;
    json_object *x;
    if (json_object_object_get_ex(o, "ColorSpace", &x) && json_object_is_type(x, json_type_string)
        && strcmp(json_object_get_string(x), "RGB") != 0)
        tf_import_note(t, "ColorSpace \"%s\" ignored: colours are interpolated in RGB",
                       json_object_get_string(x));
    if (json_object_object_get_ex(o, "IndexedColors", &x) ||
        json_object_object_get_ex(o, "Annotations", &x))
        tf_import_note(t, "IndexedColors/Annotations ignored (categorical colours)");
    if (json_object_object_get_ex(o, "UseLogScale", &x) && json_object_get_boolean(x))
        tf_import_note(t, "UseLogScale ignored: values map linearly");
    rc = 0;
out:
    free(rgb);
    free(op);
    return rc;
}

int tf_import_paraview(const char *path, const char *buf, size_t len, const char *name,
                       tf_import *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    snprintf(out->format, sizeof out->format, "ParaView");
    json_tokener *tok = json_tokener_new();
    if (!tok) {
        err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    json_tokener_set_flags(tok, JSON_TOKENER_STRICT);
    json_object *root = json_tokener_parse_ex(tok, buf, (int)len);
    enum json_tokener_error jerr = json_tokener_get_error(tok);
    size_t end = json_tokener_get_parse_end(tok);
    json_tokener_free(tok);
    int rc = -1;
    if (!root || jerr != json_tokener_success) {
        size_t line = 1;
        for (size_t i = 0; i < end && i < len; i++)
            line += buf[i] == '\n';
        err_set(err, errlen, "%s: line %zu: not valid JSON: %s", path, line,
                jerr == json_tokener_continue ? "unexpected end of file"
                                              : json_tokener_error_desc(jerr));
        goto done;
    }
    for (size_t i = end; i < len; i++)
        if (!strchr(" \t\r\n", buf[i])) {
            err_set(err, errlen, "%s: text after the JSON value (at byte %zu)", path, i);
            goto done;
        }
    json_object *chosen = NULL;
    size_t count = 1, objects = 0;
    if (json_object_is_type(root, json_type_array)) {
        count = json_object_array_length(root);
        for (size_t i = 0; i < count; i++) {
            json_object *e = json_object_array_get_idx(root, i);
            if (!json_object_is_type(e, json_type_object))
                continue;
            objects++;
            const char *nm = preset_name(e);
            if (!chosen && (!name || (nm && !strcmp(nm, name))))
                chosen = e;
        }
    } else if (json_object_is_type(root, json_type_object)) {
        objects = 1;
        const char *nm = preset_name(root);
        if (!name || (nm && !strcmp(nm, name)))
            chosen = root;
    }
    if (objects == 0) {
        err_set(err, errlen, "%s: no preset: expected a JSON list of objects with \"Name\" and "
                "\"RGBPoints\"", path);
        goto done;
    }
    if (!chosen) {
        err_set(err, errlen, "%s: no preset named \"%s\" (the file holds %zu; qvr tf import "
                "without --name takes the first)", path, name, objects);
        goto done;
    }
    const char *nm = preset_name(chosen);
    if (!nm) {
        err_set(err, errlen, "%s: the preset has no \"Name\" string", path);
        goto done;
    }
    snprintf(out->name, sizeof out->name, "%s", nm);
    if (!name && objects > 1)
        tf_import_note(out, "the file holds %zu presets; took the first, \"%s\" (--name picks "
                       "another)", objects, out->name);
    rc = read_preset(path, chosen, out, err, errlen);
done:
    if (root)
        json_object_put(root);
    if (rc != 0)
        tf_import_free(out);
    return rc;
}
