/*
 * vtk.c - VTK legacy files (the "# vtk DataFile" format of vtkDataReader), DATASET
 * STRUCTURED_POINTS with one SCALARS array of one component, BINARY (big-endian, as the format
 * defines) or ASCII, into a vio_source (vio_source.h). A hand parser: Debian's VTK is a large
 * C++ dependency for a few header lines; the parser is strict (every line bounded, every
 * number checked) and refuses, naming them, the other datasets (STRUCTURED_GRID, POLYDATA,
 * RECTILINEAR_GRID, UNSTRUCTURED_GRID, FIELD), CELL_DATA and non-scalar attributes.
 *
 * DIMENSIONS nx ny nz; SPACING (or the older ASPECT_RATIO) sx sy sz, 1 when absent; ORIGIN
 * (kept only in the note: VTK images have no orientation, so the axes are as stored);
 * POINT_DATA n = nx*ny*nz; SCALARS name type [1], types unsigned_char char unsigned_short short
 * unsigned_int int unsigned_long long (8 bytes: VTK's sizeof(long) on the LP64 hosts that
 * write them) vtktypeuint64 vtktypeint64 float double; an optional LOOKUP_TABLE line.
 * Bytes after the samples (further arrays) are ignored: the first scalar array is the volume.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "common/err_line.h"
#include "io/vio_source.h"
#include "io/volume_io.h"

#define VTK_LINE_MAX 1024
#define VTK_HEADER_LINES 64 /* keyword lines before the samples; real files have about 8 */

static const char *skip_ws(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

/* Parses exactly k numbers from s (whitespace separated, nothing after); 0 on success. */
static int parse_numbers(const char *s, int k, double *v)
{
    for (int i = 0; i < k; i++) {
        char *end;
        s = skip_ws(s);
        errno = 0;
        v[i] = strtod(s, &end);
        if (end == s || errno == ERANGE)
            return -1;
        s = end;
    }
    return *skip_ws(s) == '\0' ? 0 : -1;
}

static const struct {
    const char *name;
    vio_sample_type t;
} vtk_types[] = {
    {"unsigned_char", VIO_S_U8}, {"char", VIO_S_I8}, {"unsigned_short", VIO_S_U16},
    {"short", VIO_S_I16}, {"unsigned_int", VIO_S_U32}, {"int", VIO_S_I32},
    {"unsigned_long", VIO_S_U64}, {"long", VIO_S_I64}, {"vtktypeuint64", VIO_S_U64},
    {"vtktypeint64", VIO_S_I64}, {"float", VIO_S_F32}, {"double", VIO_S_F64},
};

/* Reads one whitespace-separated token of at most 63 characters; 0 at the end, -1 too long. */
static int read_token(FILE *f, char *tok)
{
    int c;
    while ((c = getc(f)) != EOF && isspace(c))
        ;
    if (c == EOF)
        return 0;
    size_t n = 0;
    do {
        if (n + 1 >= 64)
            return -1;
        tok[n++] = (char)c;
    } while ((c = getc(f)) != EOF && !isspace(c));
    tok[n] = '\0';
    for (size_t i = 0; i < n; i++) /* quoted in messages: keep them one line */
        if ((unsigned char)tok[i] < 0x20 || tok[i] == 0x7f)
            tok[i] = '?';
    return 1;
}

/* Stores the ASCII value tok as sample i of type t; 0, or -1 if it is not a number of t. */
static int store_ascii(const char *tok, vio_sample_type t, void *data, size_t i)
{
    char *end;
    errno = 0;
    if (t == VIO_S_F32 || t == VIO_S_F64) {
        double v = strtod(tok, &end);
        if (*end || end == tok)
            return -1;
        if (t == VIO_S_F32) {
            if (isfinite(v) && fabs(v) > 3.4028234663852886e38)
                return -1;
            ((float *)data)[i] = (float)v;
        } else {
            ((double *)data)[i] = v;
        }
        return 0;
    }
    if (t == VIO_S_U64) {
        if (tok[0] == '-')
            return -1;
        unsigned long long u = strtoull(tok, &end, 10);
        if (*end || end == tok || errno == ERANGE)
            return -1;
        ((uint64_t *)data)[i] = u;
        return 0;
    }
    long long v = strtoll(tok, &end, 10);
    if (*end || end == tok || errno == ERANGE)
        return -1;
    switch (t) {
    case VIO_S_U8: if (v < 0 || v > 255) return -1; ((uint8_t *)data)[i] = (uint8_t)v; break;
    case VIO_S_I8: if (v < -128 || v > 127) return -1; ((int8_t *)data)[i] = (int8_t)v; break;
    case VIO_S_U16: if (v < 0 || v > 65535) return -1; ((uint16_t *)data)[i] = (uint16_t)v; break;
    case VIO_S_I16: if (v < -32768 || v > 32767) return -1; ((int16_t *)data)[i] = (int16_t)v; break;
    case VIO_S_U32: if (v < 0 || v > 4294967295ll) return -1; ((uint32_t *)data)[i] = (uint32_t)v; break;
    case VIO_S_I32: if (v < INT32_MIN || v > INT32_MAX) return -1; ((int32_t *)data)[i] = (int32_t)v; break;
    case VIO_S_I64: ((int64_t *)data)[i] = v; break;
    default: return -1;
    }
    return 0;
}

int vio_read_vtk(const char *path, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    unsigned long long fsize = 0;
    FILE *f = vio_open_regular(path, &fsize, err, errlen);
    if (!f)
        return -1;
    char line[VTK_LINE_MAX], title[VTK_LINE_MAX];
    int r = vio_read_header_line(f, line, VTK_LINE_MAX);
    if (r != 1 || strncmp(line, "# vtk DataFile Version", 22) != 0) {
        err_set(err, errlen, "%s: VTK legacy: the first line is not \"# vtk DataFile Version "
                "x.y\"", path);
        goto fail;
    }
    if (vio_read_header_line(f, title, VTK_LINE_MAX) != 1) {
        err_set(err, errlen, "%s: VTK legacy: the title line is missing or longer than %d bytes",
                path, VTK_LINE_MAX - 1);
        goto fail;
    }
    if (vio_read_header_line(f, line, VTK_LINE_MAX) != 1) {
        err_set(err, errlen, "%s: VTK legacy: the ASCII/BINARY line is missing", path);
        goto fail;
    }
    bool binary;
    const char *mode = skip_ws(line);
    if (!strcasecmp(mode, "BINARY"))
        binary = true;
    else if (!strcasecmp(mode, "ASCII"))
        binary = false;
    else {
        err_set(err, errlen, "%s: VTK legacy: line 3 is \"%.40s\", expected ASCII or BINARY",
                path, mode);
        goto fail;
    }
    bool have_dataset = false, have_dims = false, have_spacing = false, have_points = false;
    double dims_d[3] = {0}, spacing[3] = {1, 1, 1}, origin[3] = {0, 0, 0}, npoints = -1;
    vio_sample_type type = VIO_S_U8;
    bool have_scalars = false;
    for (int lines = 0; !have_scalars; lines++) {
        if (lines >= VTK_HEADER_LINES) {
            err_set(err, errlen, "%s: VTK legacy: no SCALARS within %d header lines", path,
                    VTK_HEADER_LINES);
            goto fail;
        }
        r = vio_read_header_line(f, line, VTK_LINE_MAX);
        if (r < 0) {
            err_set(err, errlen, "%s: VTK legacy: a header line longer than %d bytes", path,
                    VTK_LINE_MAX - 1);
            goto fail;
        }
        if (r == 0) {
            err_set(err, errlen, "%s: VTK legacy: the file ends before %s", path,
                    !have_dataset ? "DATASET" : (!have_points ? "POINT_DATA" : "SCALARS"));
            goto fail;
        }
        const char *s = skip_ws(line);
        if (*s == '\0')
            continue;
        char key[32];
        size_t kl = strcspn(s, " \t");
        if (kl >= sizeof key)
            kl = sizeof key - 1;
        memcpy(key, s, kl);
        key[kl] = '\0';
        const char *rest = skip_ws(s + strcspn(s, " \t"));
        if (!strcasecmp(key, "DATASET")) {
            if (strcasecmp(rest, "STRUCTURED_POINTS") != 0) {
                err_set(err, errlen, "%s: VTK legacy: DATASET %.40s; qvr reads STRUCTURED_POINTS "
                        "(image data) only", path, rest);
                goto fail;
            }
            have_dataset = true;
        } else if (!have_dataset) {
            err_set(err, errlen, "%s: VTK legacy: \"%.40s\" before DATASET", path, key);
            goto fail;
        } else if (!strcasecmp(key, "DIMENSIONS")) {
            if (parse_numbers(rest, 3, dims_d) != 0) {
                err_set(err, errlen, "%s: VTK legacy: DIMENSIONS %.60s: expected three integers",
                        path, rest);
                goto fail;
            }
            have_dims = true;
        } else if (!strcasecmp(key, "SPACING") || !strcasecmp(key, "ASPECT_RATIO")) {
            if (parse_numbers(rest, 3, spacing) != 0) {
                err_set(err, errlen, "%s: VTK legacy: %s %.60s: expected three numbers", path,
                        key, rest);
                goto fail;
            }
            have_spacing = true;
        } else if (!strcasecmp(key, "ORIGIN")) {
            if (parse_numbers(rest, 3, origin) != 0) {
                err_set(err, errlen, "%s: VTK legacy: ORIGIN %.60s: expected three numbers", path,
                        rest);
                goto fail;
            }
        } else if (!strcasecmp(key, "POINT_DATA")) {
            if (parse_numbers(rest, 1, &npoints) != 0) {
                err_set(err, errlen, "%s: VTK legacy: POINT_DATA %.60s: expected a count", path,
                        rest);
                goto fail;
            }
            have_points = true;
        } else if (!strcasecmp(key, "SCALARS")) {
            if (!have_points) {
                err_set(err, errlen, "%s: VTK legacy: SCALARS before POINT_DATA", path);
                goto fail;
            }
            char name[64], tname[64];
            int ncomp = 1, consumed = 0;
            int got = sscanf(rest, "%63s %63s %d %n", name, tname, &ncomp, &consumed);
            if (got < 2) {
                err_set(err, errlen, "%s: VTK legacy: SCALARS %.60s: expected a name and a type",
                        path, rest);
                goto fail;
            }
            if (got == 3 && (ncomp != 1 || rest[consumed] != '\0')) {
                err_set(err, errlen, "%s: VTK legacy: SCALARS %s has %d components; qvr reads "
                        "one", path, name, ncomp);
                goto fail;
            }
            size_t ti = 0;
            while (ti < sizeof vtk_types / sizeof vtk_types[0] && strcmp(vtk_types[ti].name, tname))
                ti++;
            if (ti == sizeof vtk_types / sizeof vtk_types[0]) {
                err_set(err, errlen, "%s: VTK legacy: SCALARS type %.30s is not one of "
                        "unsigned_char char unsigned_short short unsigned_int int unsigned_long "
                        "long float double", path, tname);
                goto fail;
            }
            type = vtk_types[ti].t;
            have_scalars = true;
            /* an optional LOOKUP_TABLE line; anything else is the first sample */
            off_t mark = ftello(f);
            char lt[VTK_LINE_MAX];
            r = vio_read_header_line(f, lt, VTK_LINE_MAX);
            if (!(r == 1 && !strncasecmp(skip_ws(lt), "LOOKUP_TABLE", 12)))
                fseeko(f, mark, SEEK_SET);
        } else if (!strcasecmp(key, "CELL_DATA")) {
            err_set(err, errlen, "%s: VTK legacy: CELL_DATA (values per cell); qvr reads "
                    "POINT_DATA SCALARS", path);
            goto fail;
        } else if (!strcasecmp(key, "COLOR_SCALARS") || !strcasecmp(key, "VECTORS") ||
                   !strcasecmp(key, "NORMALS") || !strcasecmp(key, "TENSORS") ||
                   !strcasecmp(key, "TEXTURE_COORDINATES") || !strcasecmp(key, "FIELD") ||
                   !strcasecmp(key, "LOOKUP_TABLE")) {
            err_set(err, errlen, "%s: VTK legacy: %s data before any SCALARS; qvr reads one "
                    "SCALARS array", path, key);
            goto fail;
        } else {
            err_set(err, errlen, "%s: VTK legacy: unknown keyword \"%.40s\"", path, key);
            goto fail;
        }
    }
    if (!have_dims) {
        err_set(err, errlen, "%s: VTK legacy: no DIMENSIONS before the samples", path);
        goto fail;
    }
    uint64_t d[3];
    for (int a = 0; a < 3; a++) {
        if (!(dims_d[a] >= 1 && dims_d[a] <= 1e15 && dims_d[a] == floor(dims_d[a]))) {
            err_set(err, errlen, "%s: VTK legacy: DIMENSIONS %g %g %g: each must be an integer "
                    "1..%d", path, dims_d[0], dims_d[1], dims_d[2], QVR_MAX_DIM);
            goto fail;
        }
        d[a] = (uint64_t)dims_d[a];
    }
    size_t n;
    if (vio_check_dims(path, d, type, &n, err, errlen) != 0)
        goto fail;
    if (npoints != (double)n) {
        err_set(err, errlen, "%s: VTK legacy: POINT_DATA %.0f is not the %zu points of "
                "DIMENSIONS %llu %llu %llu", path, npoints, n, (unsigned long long)d[0],
                (unsigned long long)d[1], (unsigned long long)d[2]);
        goto fail;
    }
    if (vio_check_spacing(path, spacing, err, errlen) != 0)
        goto fail;
    const size_t w = vio_sample_bytes(type);
    if (binary) {
        const off_t pos = ftello(f);
        const unsigned long long left = fsize - (unsigned long long)pos;
        if (left < (unsigned long long)n * w) {
            err_set(err, errlen, "%s: VTK legacy: truncated: %zu samples of %s need %zu bytes, "
                    "the file has %llu after the header", path, n, vio_sample_name(type), n * w,
                    left);
            goto fail;
        }
    } else if (fsize < (unsigned long long)n * 2 - 1) {
        /* each ASCII sample takes at least a digit and a separator: refuse before allocating */
        err_set(err, errlen, "%s: VTK legacy: truncated: %zu ASCII samples cannot fit in %lld "
                "bytes", path, n, (long long)fsize);
        goto fail;
    }
    out->data = malloc(n * w);
    if (!out->data) {
        err_set(err, errlen, "%s: out of memory for %zu bytes of voxels", path, n * w);
        goto fail;
    }
    if (binary) {
        if (fread(out->data, w, n, f) != n) {
            err_set(err, errlen, "%s: VTK legacy: read error (short read)", path);
            goto fail_free;
        }
        vio_swap_bytes(out->data, n, w);
    } else {
        char tok[64];
        for (size_t i = 0; i < n; i++) {
            r = read_token(f, tok);
            if (r == 0) {
                err_set(err, errlen, "%s: VTK legacy: truncated: the file ends after %zu of %zu "
                        "ASCII samples", path, i, n);
                goto fail_free;
            }
            if (r < 0 || store_ascii(tok, type, out->data, i) != 0) {
                err_set(err, errlen, "%s: VTK legacy: ASCII sample %zu \"%.20s\" is not a valid %s "
                        "sample", path, i, r < 0 ? "(too long)" : tok, vio_sample_name(type));
                goto fail_free;
            }
        }
    }
    fclose(f);
    f = NULL;
    out->type = type;
    memcpy(out->dims, d, sizeof d);
    memcpy(out->spacing, spacing, sizeof spacing);
    out->spacing_from_file = have_spacing;
    for (int a = 0; a < 3; a++)
        out->direction[a][a] = 1.0;
    out->slope = 1.0;
    out->format = VIO_FMT_VTK;
    snprintf(out->note, sizeof out->note, "STRUCTURED_POINTS %s, origin %g,%g,%g",
             binary ? "BINARY" : "ASCII", origin[0], origin[1], origin[2]);
    if (vio_check_finite(path, out, err, errlen) != 0)
        goto fail_free;
    return 0;
fail_free:
    vio_source_free(out);
fail:
    if (f)
        fclose(f);
    memset(out, 0, sizeof *out);
    return -1;
}
