/*
 * import_slicer.c - 3D Slicer's volume-property presets (<VolumeProperty .../> in presets.xml or
 * a scene, through expat); the subset is documented in tf/import.h.
 */
#include <errno.h>
#include <expat.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/err_line.h"
#include "tf/import.h"

enum { A_NAME, A_OPACITY, A_COLOUR, A_GRADIENT, A_RANGE, A_SHADE, A_AMBIENT, A_DIFFUSE,
       A_SPECULAR, A_POWER, A_INTERP, A_COUNT };
static const char *const attr_names[A_COUNT] = {
    "name", "scalarOpacity", "colorTransfer", "gradientOpacity", "effectiveRange", "shade",
    "ambient", "diffuse", "specular", "specularPower", "interpolation"};

typedef struct {
    const char *want;          /* --name, or NULL */
    size_t found;              /* VolumeProperty elements seen */
    bool chosen;
    char *attr[A_COUNT];       /* the chosen element's attributes (malloc'd), NULL if absent */
    bool oom;
} slicer_state;

static void XMLCALL on_start(void *user, const XML_Char *el, const XML_Char **atts)
{
    slicer_state *s = user;
    if (strcmp(el, "VolumeProperty") != 0)
        return;
    s->found++;
    if (s->chosen)
        return;
    const char *nm = NULL;
    for (size_t i = 0; atts[i]; i += 2)
        if (!strcmp(atts[i], "name"))
            nm = atts[i + 1];
    if (s->want && (!nm || strcmp(nm, s->want) != 0))
        return;
    s->chosen = true;
    for (size_t i = 0; atts[i]; i += 2)
        for (int a = 0; a < A_COUNT; a++)
            if (!strcmp(atts[i], attr_names[a]) && !s->attr[a]) {
                s->attr[a] = strdup(atts[i + 1]);
                s->oom = s->oom || !s->attr[a];
            }
}

/* Larger magnitudes are refused: tf_curves_to_points (presets.c) takes differences of values
 * (x - lo, hi - lo, x1 - x0), which overflow to inf beyond DBL_MAX / 2 and give NaN (inf / inf),
 * an undefined conversion to the integer control points. No preset needs more than 1e300 (the
 * ranges are Hounsfield units, intensities, percents). */
#define SLICER_MAX_ABS 1e300

/* "N v1 v2 ... vN" (Slicer's counted lists): the N numbers (each within +-SLICER_MAX_ABS) in a
 * malloc'd list; N must be a positive multiple of per. 0, or -1 with one line. */
static int counted_list(const char *path, const char *pname, const char *attr, const char *text,
                        size_t per, double **out, size_t *n, char *err, size_t errlen)
{
    *out = NULL;
    const char *s = text;
    char *end;
    errno = 0;
    double count = strtod(s, &end);
    if (end == s || errno || count != floor(count) || count < (double)per || count > 1e6 ||
        fmod(count, (double)per) != 0) {
        err_set(err, errlen, "%s: VolumeProperty \"%s\": %s must start with the count of the "
                "numbers that follow, a positive multiple of %zu", path, pname, attr, per);
        return -1;
    }
    size_t want = (size_t)count;
    double *v = malloc(want * sizeof *v);
    if (!v) {
        err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    size_t got = 0;
    s = end;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
            s++;
        if (!*s)
            break;
        errno = 0;
        double x = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(x) ||
            (*end && !strchr(" \t\r\n", *end))) {
            size_t wl = strcspn(s, " \t\r\n");
            err_set(err, errlen, "%s: VolumeProperty \"%s\": %s: not a number: \"%.*s\"", path,
                    pname, attr, (int)(wl > 20 ? 20 : wl), s);
            free(v);
            return -1;
        }
        if (fabs(x) > SLICER_MAX_ABS) {
            err_set(err, errlen, "%s: VolumeProperty \"%s\": %s: %g is outside -1e300..1e300",
                    path, pname, attr, x);
            free(v);
            return -1;
        }
        if (got < want)
            v[got] = x;
        got++;
        s = end;
    }
    if (got != want) {
        err_set(err, errlen, "%s: VolumeProperty \"%s\": %s announces %zu numbers and holds %zu",
                path, pname, attr, want, got);
        free(v);
        return -1;
    }
    *out = v;
    *n = want;
    return 0;
}

int tf_import_slicer(const char *path, const char *buf, size_t len, const char *name,
                     tf_import *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    snprintf(out->format, sizeof out->format, "3D Slicer");
    slicer_state st;
    memset(&st, 0, sizeof st);
    st.want = name;
    XML_Parser p = XML_ParserCreate(NULL);
    if (!p) {
        err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    XML_SetUserData(p, &st);
    XML_SetStartElementHandler(p, on_start);
    int rc = -1;
    double *op = NULL, *col = NULL, *grad = NULL;
    if (XML_Parse(p, buf, (int)len, 1) == XML_STATUS_ERROR) {
        err_set(err, errlen, "%s:%lu: not valid XML: %s", path,
                (unsigned long)XML_GetCurrentLineNumber(p), XML_ErrorString(XML_GetErrorCode(p)));
        goto done;
    }
    if (st.oom) {
        err_set(err, errlen, "%s: out of memory", path);
        goto done;
    }
    if (st.found == 0) {
        err_set(err, errlen, "%s: no <VolumeProperty> element (expected 3D Slicer's presets.xml)",
                path);
        goto done;
    }
    if (!st.chosen) {
        err_set(err, errlen, "%s: no VolumeProperty named \"%s\" (the file holds %zu; qvr tf "
                "import without --name takes the first)", path, name, st.found);
        goto done;
    }
    snprintf(out->name, sizeof out->name, "%s", st.attr[A_NAME] ? st.attr[A_NAME] : "");
    const char *pname = out->name;
    if (!name && st.found > 1)
        tf_import_note(out, "the file holds %zu presets; took the first, \"%s\" (--name picks "
                       "another)", st.found, pname);
    for (int a = A_OPACITY; a <= A_COLOUR; a++)
        if (!st.attr[a]) {
            err_set(err, errlen, "%s: VolumeProperty \"%s\": no %s attribute", path, pname,
                    attr_names[a]);
            goto done;
        }
    size_t nop, ncol;
    if (counted_list(path, pname, "scalarOpacity", st.attr[A_OPACITY], 2, &op, &nop, err,
                     errlen) != 0 ||
        counted_list(path, pname, "colorTransfer", st.attr[A_COLOUR], 4, &col, &ncol, err,
                     errlen) != 0)
        goto done;
    out->nalpha = nop / 2;
    out->ncolour = ncol / 4;
    out->alpha = malloc(out->nalpha * sizeof *out->alpha);
    out->colour = malloc(out->ncolour * sizeof *out->colour);
    if (!out->alpha || !out->colour) {
        err_set(err, errlen, "%s: out of memory", path);
        goto done;
    }
    for (size_t i = 0; i < out->nalpha; i++)
        out->alpha[i] = (tf_alpha_point){op[2 * i], op[2 * i + 1]};
    for (size_t i = 0; i < out->ncolour; i++)
        out->colour[i] = (tf_colour_point){col[4 * i], {col[4 * i + 1], col[4 * i + 2],
                                                        col[4 * i + 3]}};
    double lo = fmin(out->alpha[0].x, out->colour[0].x);
    double hi = fmax(out->alpha[out->nalpha - 1].x, out->colour[out->ncolour - 1].x);
    if (st.attr[A_RANGE]) {
        double r[2];
        char *e1, *e2;
        r[0] = strtod(st.attr[A_RANGE], &e1);
        r[1] = strtod(e1, &e2);
        while (*e2 == ' ' || *e2 == '\t')
            e2++;
        if (e1 == st.attr[A_RANGE] || e2 == e1 || *e2 || !(fabs(r[0]) <= SLICER_MAX_ABS) ||
            !(fabs(r[1]) <= SLICER_MAX_ABS) || !(r[0] < r[1])) {
            err_set(err, errlen, "%s: VolumeProperty \"%s\": effectiveRange \"%.40s\": expected "
                    "two numbers LO HI with LO < HI, within -1e300..1e300", path, pname,
                    st.attr[A_RANGE]);
            goto done;
        }
        lo = r[0];
        hi = r[1];
    }
    if (!(lo < hi)) {
        err_set(err, errlen, "%s: VolumeProperty \"%s\": all points at x = %g; the preset needs a "
                "range (LO < HI)", path, pname, lo);
        goto done;
    }
    out->lo = lo;
    out->hi = hi;
    if (st.attr[A_GRADIENT]) {
        size_t ng;
        if (counted_list(path, pname, "gradientOpacity", st.attr[A_GRADIENT], 2, &grad, &ng, err,
                         errlen) != 0)
            goto done;
        bool ones = true;
        for (size_t i = 1; i < ng; i += 2)
            ones = ones && grad[i] == 1;
        if (!ones)
            tf_import_note(out, "gradientOpacity ignored (qvr's 1D TF has no gradient term; a 2D "
                           "TF file can express one)");
    }
    if (st.attr[A_SHADE] && strtol(st.attr[A_SHADE], NULL, 10) != 0)
        tf_import_note(out, "shade=1 ignored: for its lighting render with --shade --ambient %.6s "
                       "--diffuse %.6s --specular %.6s --shininess %.6s",
                       st.attr[A_AMBIENT] ? st.attr[A_AMBIENT] : "0.1",
                       st.attr[A_DIFFUSE] ? st.attr[A_DIFFUSE] : "0.9",
                       st.attr[A_SPECULAR] ? st.attr[A_SPECULAR] : "0.2",
                       st.attr[A_POWER] ? st.attr[A_POWER] : "10");
    if (st.attr[A_INTERP] && strtol(st.attr[A_INTERP], NULL, 10) == 0)
        tf_import_note(out, "interpolation=0 (nearest) ignored: qvr interpolates trilinearly");
    rc = 0;
done:
    XML_ParserFree(p);
    for (int a = 0; a < A_COUNT; a++)
        free(st.attr[a]);
    free(op);
    free(col);
    free(grad);
    if (rc != 0)
        tf_import_free(out);
    return rc;
}
