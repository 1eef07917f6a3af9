/*
 * nrrd.c - NRRD files through Teem (the reference NRRD implementation: every encoding, type and
 * endianness, attached .nrrd and detached .nhdr headers), into a vio_source (vio_source.h).
 *
 * Orientation: with a "space" (left-posterior-superior, right-anterior-superior,
 * left-anterior-superior, scanner-xyz = DICOM's LPS, 3D-right-handed taken as LPS) the "space
 * directions" give each axis's direction (made LPS+) and spacing (its length); "space origin"
 * the origin. Without a space, the per-axis "spacings" give the spacing, and a negative spacing
 * flips its axis here (NRRD's meaning), since there is no orientation for vio_orient to use.
 * A non-spatial axis ("kinds": vector, RGB-color, time, list, ...) of more than one sample is
 * refused, naming it: qvr renders scalar volumes.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <teem/nrrd.h>

#include "common/err_line.h"
#include "io/vio_source.h"
#include "io/volume_io.h"

/* Teem's biff message made one line: its last line, the innermost cause (the outer lines
 * only say which function called which), without the "[nrrd] " and "_nrrdFunction: " prefixes:
 * "[nrrd] nrrdLoad: trouble ...\n...[nrrd] _nrrdSizeCheck: axis 0 size is zero!" ->
 * "axis 0 size is zero!". */
static void teem_error(const char *path, char *err, size_t errlen)
{
    char *msg = biffGetDone(NRRD);
    if (!msg) {
        err_set(err, errlen, "%s: NRRD read failed", path);
        return;
    }
    const char *cause = "";
    char *save = NULL;
    for (char *line = strtok_r(msg, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        if (strncmp(line, "[nrrd] ", 7) == 0)
            line += 7;
        size_t id = strspn(line, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_");
        if (id > 0 && line[id] == ':')
            line += id + 1;
        while (*line == ' ')
            line++;
        if (*line)
            cause = line;
    }
    char one[512];
    size_t j = 0;
    for (; cause[j] && j + 1 < sizeof one; j++)
        one[j] = (cause[j] >= 0 && cause[j] < 0x20) || cause[j] == 0x7f ? ' ' : cause[j];
    one[j] = '\0';
    err_set(err, errlen, "%s: NRRD: %s", path, one[0] ? one : "read failed");
    free(msg);
}

static bool sample_type(int nt, vio_sample_type *t)
{
    switch (nt) {
    case nrrdTypeChar: *t = VIO_S_I8; return true;
    case nrrdTypeUChar: *t = VIO_S_U8; return true;
    case nrrdTypeShort: *t = VIO_S_I16; return true;
    case nrrdTypeUShort: *t = VIO_S_U16; return true;
    case nrrdTypeInt: *t = VIO_S_I32; return true;
    case nrrdTypeUInt: *t = VIO_S_U32; return true;
    case nrrdTypeLLong: *t = VIO_S_I64; return true;
    case nrrdTypeULLong: *t = VIO_S_U64; return true;
    case nrrdTypeFloat: *t = VIO_S_F32; return true;
    case nrrdTypeDouble: *t = VIO_S_F64; return true;
    default: return false;
    }
}

static bool spatial_kind(int kind)
{
    return kind == nrrdKindUnknown || kind == nrrdKindDomain || kind == nrrdKindSpace;
}

/* The LPS+ sign of each world coordinate of a NRRD space; false: no anatomical frame. */
static bool space_to_lps(int space, double sign[3], const char **name)
{
    sign[0] = sign[1] = sign[2] = 1.0;
    switch (space) {
    case nrrdSpaceLeftPosteriorSuperior: case nrrdSpaceLeftPosteriorSuperiorTime:
        *name = "left-posterior-superior"; return true;
    case nrrdSpaceRightAnteriorSuperior: case nrrdSpaceRightAnteriorSuperiorTime:
        sign[0] = sign[1] = -1.0; *name = "right-anterior-superior"; return true;
    case nrrdSpaceLeftAnteriorSuperior: case nrrdSpaceLeftAnteriorSuperiorTime:
        sign[1] = -1.0; *name = "left-anterior-superior"; return true;
    case nrrdSpaceScannerXYZ: case nrrdSpaceScannerXYZTime:
        *name = "scanner-xyz (LPS)"; return true;
    case nrrdSpace3DRightHanded: case nrrdSpace3DRightHandedTime:
        *name = "3D-right-handed (taken as LPS)"; return true;
    default:
        *name = "no anatomical space"; return false;
    }
}

/* Flips index axis a of s in place (reverses the samples along it). */
static void flip_axis(vio_source *s, int a)
{
    const size_t w = vio_sample_bytes(s->type);
    const uint64_t d[3] = {s->dims[0], s->dims[1], s->dims[2]};
    const uint64_t stride[3] = {1, d[0], d[0] * d[1]};
    uint8_t *p = s->data, tmp[8];
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    for (uint64_t u = 0; u < d[b]; u++)
        for (uint64_t v = 0; v < d[c]; v++)
            for (uint64_t i = 0, j = d[a] - 1; i < j; i++, j--) {
                uint8_t *x = p + (u * stride[b] + v * stride[c] + i * stride[a]) * w;
                uint8_t *y = p + (u * stride[b] + v * stride[c] + j * stride[a]) * w;
                memcpy(tmp, x, w);
                memcpy(x, y, w);
                memcpy(y, tmp, w);
            }
}

/* Header checks that need no data: axes, kinds, type and dims (before Teem allocates). */
static int check_header(const char *path, const Nrrd *nin, unsigned *first, uint64_t d[3],
                        vio_sample_type *t, size_t *count, char *err, size_t errlen)
{
    if (!sample_type(nin->type, t)) {
        err_set(err, errlen, "%s: NRRD type %s is not a scalar number type", path,
                airEnumStr(nrrdType, nin->type));
        return -1;
    }
    /* A leading non-spatial axis of one sample (e.g. "kinds: scalar domain domain domain")
     * carries nothing; any other non-spatial axis is refused. */
    *first = 0;
    if (nin->dim >= 1 && nin->axis[0].size == 1 && !spatial_kind(nin->axis[0].kind))
        *first = 1;
    for (unsigned a = *first; a < nin->dim; a++) {
        if (!spatial_kind(nin->axis[a].kind) && nin->axis[a].size > 1) {
            err_set(err, errlen, "%s: NRRD axis %u is a %s axis of %zu samples (kinds); qvr "
                    "reads scalar volumes of spatial axes", path, a,
                    airEnumStr(nrrdKind, nin->axis[a].kind), nin->axis[a].size);
            return -1;
        }
    }
    if (nin->dim - *first < 1 || nin->dim - *first > 3) {
        err_set(err, errlen, "%s: NRRD has %u axes; need a scalar volume of 1 to 3 axes", path,
                nin->dim);
        return -1;
    }
    d[0] = d[1] = d[2] = 1;
    for (unsigned a = *first; a < nin->dim; a++)
        d[a - *first] = nin->axis[a].size;
    return vio_check_dims(path, d, *t, count, err, errlen);
}

int vio_read_nrrd(const char *path, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    /* Only NRRD files: Teem's nrrdLoad also reads plain-text tables of numbers (and leaks its
     * parse state on bad ones: tests/fuzz/regress/nrrd/teem-text-format-leak), so a file is
     * handed to Teem only when it starts with the magic "NRRD000". */
    {
        unsigned long long size = 0;
        FILE *f = vio_open_regular(path, &size, err, errlen);
        if (!f)
            return -1;
        char magic[7];
        const bool is_nrrd = fread(magic, 1, sizeof magic, f) == sizeof magic &&
                             memcmp(magic, "NRRD000", sizeof magic) == 0;
        fclose(f);
        if (!is_nrrd) {
            err_set(err, errlen, "%s: not a NRRD file (it does not start with \"NRRD000\")", path);
            return -1;
        }
    }
    Nrrd *nin = nrrdNew();
    NrrdIoState *nio = nrrdIoStateNew();
    int rc = -1;
    if (!nin || !nio) {
        err_set(err, errlen, "%s: out of memory", path);
        goto done;
    }
    /* Header first (Teem's skipData), so that oversized or inconsistent dims are reported
     * before Teem tries to allocate the data. */
    nio->skipData = AIR_TRUE;
    if (nrrdLoad(nin, path, nio) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    unsigned first;
    uint64_t d[3];
    vio_sample_type t;
    size_t n;
    if (check_header(path, nin, &first, d, &t, &n, err, errlen) != 0)
        goto done;
    nrrdEmpty(nin);
    if (nrrdLoad(nin, path, NULL) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    if (check_header(path, nin, &first, d, &t, &n, err, errlen) != 0)
        goto done;
    if (!nin->data) {
        err_set(err, errlen, "%s: NRRD has no data", path);
        goto done;
    }
    const size_t nbytes = n * vio_sample_bytes(t);
    out->data = malloc(nbytes);
    if (!out->data) {
        err_set(err, errlen, "%s: out of memory for %zu bytes of voxels", path, nbytes);
        goto done;
    }
    memcpy(out->data, nin->data, nbytes);
    out->type = t;
    memcpy(out->dims, d, sizeof d);
    out->slope = 1.0;
    out->intercept = 0.0;
    out->format = VIO_FMT_NRRD;
    for (int a = 0; a < 3; a++) {
        out->spacing[a] = 1.0;
        out->direction[a][a] = 1.0;
    }
    if (vio_check_finite(path, out, err, errlen) != 0)
        goto fail;

    const unsigned naxes = nin->dim - first;
    double sign[3];
    const char *space_name = "";
    bool anatomical = nin->space != nrrdSpaceUnknown &&
                      space_to_lps(nin->space, sign, &space_name);
    if (nin->spaceDim > 0) {
        /* space directions: the length is the spacing, the unit vector the direction */
        if (nin->spaceDim < naxes || (anatomical && nin->spaceDim < 3)) {
            err_set(err, errlen, "%s: NRRD space dimension %u is less than the %u spatial axes",
                    path, nin->spaceDim, naxes);
            goto fail;
        }
        if (nin->spaceDim > 3) {
            err_set(err, errlen, "%s: NRRD space dimension %u: qvr reads 3D spaces", path,
                    nin->spaceDim);
            goto fail;
        }
        double dir[3][3] = {{0}};
        for (unsigned a = 0; a < naxes; a++) {
            const double *v = nin->axis[first + a].spaceDirection;
            double len2 = 0.0;
            for (unsigned k = 0; k < nin->spaceDim; k++)
                len2 += v[k] * v[k];
            const double len = sqrt(len2);
            if (!(isfinite(len) && len > 0.0 && len <= VIO_MAX_SPACING)) {
                err_set(err, errlen, "%s: NRRD space direction of axis %u has length %g; each "
                        "must be in (0, %g]", path, first + a, len, VIO_MAX_SPACING);
                goto fail;
            }
            out->spacing[a] = len;
            for (unsigned k = 0; k < nin->spaceDim; k++)
                dir[a][k] = v[k] / len;
        }
        out->spacing_from_file = true;
        if (anatomical && naxes == 3) {
            for (int a = 0; a < 3; a++)
                for (int k = 0; k < 3; k++)
                    out->direction[a][k] = sign[k] * dir[a][k];
            for (int k = 0; k < 3; k++)
                out->origin[k] = isfinite(nin->spaceOrigin[k]) ? sign[k] * nin->spaceOrigin[k] : 0.0;
            out->has_orientation = true;
        }
        snprintf(out->note, sizeof out->note, "space %s%s",
                 nin->space != nrrdSpaceUnknown ? (anatomical ? space_name
                                                  : airEnumStr(nrrdSpace, nin->space))
                                                : "dimension only",
                 out->has_orientation ? "" : ", directions give spacing only");
    } else {
        int flips = 0;
        for (unsigned a = 0; a < naxes; a++) {
            const double sp = nin->axis[first + a].spacing;
            if (isnan(sp))
                continue; /* not given: 1 */
            if (!(isfinite(sp) && sp != 0.0 && fabs(sp) <= VIO_MAX_SPACING)) {
                err_set(err, errlen, "%s: NRRD spacing %g of axis %u: each must be in (0, %g] "
                        "(negative: a flip)", path, sp, first + a, VIO_MAX_SPACING);
                goto fail;
            }
            out->spacing[a] = fabs(sp);
            out->spacing_from_file = true;
            if (sp < 0.0) {
                flip_axis(out, (int)a);
                flips |= 1 << a;
            }
        }
        snprintf(out->note, sizeof out->note, "no space%s%s%s%s", flips ? ", flipped (negative "
                 "spacing):" : "", flips & 1 ? " x" : "", flips & 2 ? " y" : "",
                 flips & 4 ? " z" : "");
    }
    if (vio_check_spacing(path, out->spacing, err, errlen) != 0)
        goto fail;
    rc = 0;
    goto done;
fail:
    vio_source_free(out);
done:
    if (nio)
        nrrdIoStateNix(nio);
    if (nin)
        nrrdNuke(nin);
    return rc;
}
