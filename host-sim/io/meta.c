/*
 * meta.c - MetaImage files (ITK's MetaIO format): .mha with the samples after the header
 * (ElementDataFile = LOCAL) and .mhd with the samples in a separate file named relative to the
 * header, raw or zlib-compressed (CompressedData = True), into a vio_source (vio_source.h).
 * A hand parser (Debian has no separate MetaIO library; ITK is a large C++ dependency for a
 * few "Key = value" lines): every line bounded, every number checked, unknown keys ignored.
 *
 * Keys read: NDims (1..3), DimSize, ElementType (MET_UCHAR MET_CHAR MET_USHORT MET_SHORT
 * MET_UINT MET_INT MET_ULONG MET_LONG (4 bytes, as MetaIO defines them) MET_ULONG_LONG
 * MET_LONG_LONG MET_FLOAT MET_DOUBLE), ElementSpacing (or ElementSize when there is none),
 * ElementByteOrderMSB / BinaryDataByteOrderMSB, CompressedData, CompressedDataSize,
 * HeaderSize (bytes skipped in the data file; -1: the samples are its last bytes),
 * TransformMatrix (row a = the direction of index axis a, in ITK's LPS+ world, as ITK reads it),
 * Offset / Position / Origin, AnatomicalOrientation (noted), ElementNumberOfChannels (1 only),
 * BinaryData (True only), ObjectType (Image only), ElementDataFile (the last key: LOCAL or a
 * file name; LIST and printf-style file patterns are refused by name).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <zlib.h>

#include "common/err_line.h"
#include "io/vio_source.h"
#include "io/volume_io.h"

#define META_LINE_MAX 4096
#define META_HEADER_LINES 200

/* Parses up to max numbers; *count is how many. 0, or -1 if something else is in s. */
static int parse_list(const char *s, int max, double *v, int *count)
{
    int k = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '\0')
            break;
        if (k == max)
            return -1;
        char *end;
        errno = 0;
        v[k] = strtod(s, &end);
        if (end == s || errno == ERANGE)
            return -1;
        k++;
        s = end;
    }
    *count = k;
    return 0;
}

static int parse_bool(const char *s, bool *b)
{
    if (!strcasecmp(s, "True") || !strcmp(s, "1")) {
        *b = true;
        return 0;
    }
    if (!strcasecmp(s, "False") || !strcmp(s, "0")) {
        *b = false;
        return 0;
    }
    return -1;
}

static const struct {
    const char *name;
    vio_sample_type t;
} met_types[] = {
    {"MET_UCHAR", VIO_S_U8}, {"MET_CHAR", VIO_S_I8}, {"MET_USHORT", VIO_S_U16},
    {"MET_SHORT", VIO_S_I16}, {"MET_UINT", VIO_S_U32}, {"MET_INT", VIO_S_I32},
    {"MET_ULONG", VIO_S_U32}, {"MET_LONG", VIO_S_I32}, {"MET_ULONG_LONG", VIO_S_U64},
    {"MET_LONG_LONG", VIO_S_I64}, {"MET_FLOAT", VIO_S_F32}, {"MET_DOUBLE", VIO_S_F64},
    {"MET_UINT8", VIO_S_U8}, {"MET_INT8", VIO_S_I8}, {"MET_UINT16", VIO_S_U16},
    {"MET_INT16", VIO_S_I16}, {"MET_UINT32", VIO_S_U32}, {"MET_INT32", VIO_S_I32},
    {"MET_UINT64", VIO_S_U64}, {"MET_INT64", VIO_S_I64},
};

typedef struct {
    int ndims;
    double dimsize[3];
    int ndimsize;
    bool have_type;
    vio_sample_type type;
    double spacing[3], size[3];
    int nspacing, nsize;
    bool msb, compressed;
    double compressed_size; /* < 0: not given */
    double header_size;     /* 0 by default; -1: data at the end */
    double matrix[9];
    int nmatrix;
    double origin[3];
    int norigin;
    char orientation[8];
    char datafile[1024];
} meta_header;

/* Inflates exactly want bytes from f (at most in_limit compressed bytes) into dst. */
static int inflate_exact(const char *path, FILE *f, unsigned long long in_limit, uint8_t *dst,
                         size_t want, char *err, size_t errlen)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    if (inflateInit2(&z, 15 + 32) != Z_OK) { /* zlib or gzip header, as MetaIO writes zlib */
        err_set(err, errlen, "%s: MetaImage: zlib initialisation failed", path);
        return -1;
    }
    uint8_t in[65536];
    size_t produced = 0;
    int zr = Z_OK;
    while (zr != Z_STREAM_END) {
        if (z.avail_in == 0) {
            size_t chunk = in_limit < sizeof in ? (size_t)in_limit : sizeof in;
            size_t got = chunk ? fread(in, 1, chunk, f) : 0;
            if (got == 0)
                break; /* the compressed bytes end before the stream does */
            in_limit -= got;
            z.next_in = in;
            z.avail_in = (uInt)got;
        }
        const size_t room = want - produced;
        z.next_out = dst + produced;
        z.avail_out = (uInt)(room > (1u << 30) ? (1u << 30) : room);
        if (z.avail_out == 0) {
            /* all samples inflated: the stream must end here */
            uint8_t extra;
            z.next_out = &extra;
            z.avail_out = 1;
            zr = inflate(&z, Z_NO_FLUSH);
            if (zr == Z_STREAM_END && z.avail_out == 1)
                break;
            inflateEnd(&z);
            err_set(err, errlen, "%s: MetaImage: the zlib stream holds more than the %zu bytes "
                    "of the samples", path, want);
            return -1;
        }
        const uInt before = z.avail_out;
        zr = inflate(&z, Z_NO_FLUSH);
        produced += before - z.avail_out;
        if (zr != Z_OK && zr != Z_STREAM_END && zr != Z_BUF_ERROR) {
            inflateEnd(&z);
            err_set(err, errlen, "%s: MetaImage: corrupt zlib data after %zu of %zu bytes (%s)",
                    path, produced, want, z.msg ? z.msg : "zlib error");
            return -1;
        }
    }
    inflateEnd(&z);
    if (produced != want) {
        err_set(err, errlen, "%s: MetaImage: the zlib stream ends after %zu of the %zu bytes of "
                "the samples", path, produced, want);
        return -1;
    }
    return 0;
}

/* Parses the header lines up to ElementDataFile; f is left at the byte after that line. */
static int parse_header(const char *path, FILE *f, meta_header *h, char *err, size_t errlen)
{
    char line[META_LINE_MAX];
    for (int lines = 0;; lines++) {
        if (lines >= META_HEADER_LINES) {
            err_set(err, errlen, "%s: MetaImage: no ElementDataFile within %d header lines", path,
                    META_HEADER_LINES);
            return -1;
        }
        int r = vio_read_header_line(f, line, META_LINE_MAX);
        if (r < 0) {
            err_set(err, errlen, "%s: MetaImage: a header line longer than %d bytes or holding a "
                    "NUL byte", path, META_LINE_MAX - 1);
            return -1;
        }
        if (r == 0) {
            err_set(err, errlen, "%s: MetaImage: the header ends without ElementDataFile", path);
            return -1;
        }
        char *s = line;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '\0')
            continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            err_set(err, errlen, "%s: MetaImage: header line \"%.40s\" is not Key = value", path,
                    s);
            return -1;
        }
        char *ke = eq;
        while (ke > s && (ke[-1] == ' ' || ke[-1] == '\t'))
            ke--;
        *ke = '\0';
        char *v = eq + 1;
        while (*v == ' ' || *v == '\t')
            v++;
        const char *key = s;
        int cnt = 0;
        bool b;
        if (!strcmp(key, "NDims")) {
            double nd;
            if (parse_list(v, 1, &nd, &cnt) != 0 || cnt != 1 || nd != floor(nd) || nd < 1 || nd > 3) {
                err_set(err, errlen, "%s: MetaImage: NDims %.20s: qvr reads 1 to 3 dimensions",
                        path, v);
                return -1;
            }
            h->ndims = (int)nd;
        } else if (!strcmp(key, "DimSize")) {
            if (parse_list(v, 3, h->dimsize, &h->ndimsize) != 0) {
                err_set(err, errlen, "%s: MetaImage: DimSize %.60s: expected 1 to 3 integers",
                        path, v);
                return -1;
            }
        } else if (!strcmp(key, "ElementType")) {
            size_t i = 0;
            while (i < sizeof met_types / sizeof met_types[0] && strcmp(met_types[i].name, v))
                i++;
            if (i == sizeof met_types / sizeof met_types[0]) {
                err_set(err, errlen, "%s: MetaImage: ElementType %.30s is not a scalar type "
                        "(MET_UCHAR MET_CHAR MET_USHORT MET_SHORT MET_UINT MET_INT MET_ULONG "
                        "MET_LONG MET_ULONG_LONG MET_LONG_LONG MET_FLOAT MET_DOUBLE)", path, v);
                return -1;
            }
            h->type = met_types[i].t;
            h->have_type = true;
        } else if (!strcmp(key, "ElementSpacing")) {
            if (parse_list(v, 3, h->spacing, &h->nspacing) != 0) {
                err_set(err, errlen, "%s: MetaImage: ElementSpacing %.60s: expected 1 to 3 "
                        "numbers", path, v);
                return -1;
            }
        } else if (!strcmp(key, "ElementSize")) {
            if (parse_list(v, 3, h->size, &h->nsize) != 0) {
                err_set(err, errlen, "%s: MetaImage: ElementSize %.60s: expected 1 to 3 numbers",
                        path, v);
                return -1;
            }
        } else if (!strcmp(key, "ElementByteOrderMSB") || !strcmp(key, "BinaryDataByteOrderMSB")) {
            if (parse_bool(v, &h->msb) != 0) {
                err_set(err, errlen, "%s: MetaImage: %s %.20s: expected True or False", path, key, v);
                return -1;
            }
        } else if (!strcmp(key, "CompressedData")) {
            if (parse_bool(v, &h->compressed) != 0) {
                err_set(err, errlen, "%s: MetaImage: CompressedData %.20s: expected True or False",
                        path, v);
                return -1;
            }
        } else if (!strcmp(key, "CompressedDataSize")) {
            if (parse_list(v, 1, &h->compressed_size, &cnt) != 0 || cnt != 1 ||
                !(h->compressed_size >= 1 && h->compressed_size <= 1e18 &&
                  h->compressed_size == floor(h->compressed_size))) {
                err_set(err, errlen, "%s: MetaImage: CompressedDataSize %.30s: expected a byte "
                        "count", path, v);
                return -1;
            }
        } else if (!strcmp(key, "HeaderSize")) {
            if (parse_list(v, 1, &h->header_size, &cnt) != 0 || cnt != 1 ||
                !((h->header_size >= 0 && h->header_size <= 1e18 &&
                   h->header_size == floor(h->header_size)) || h->header_size == -1)) {
                err_set(err, errlen, "%s: MetaImage: HeaderSize %.30s: expected a byte count or -1",
                        path, v);
                return -1;
            }
        } else if (!strcmp(key, "TransformMatrix") || !strcmp(key, "Rotation") ||
                   !strcmp(key, "Orientation")) {
            if (parse_list(v, 9, h->matrix, &h->nmatrix) != 0) {
                err_set(err, errlen, "%s: MetaImage: %s %.60s: expected NDims x NDims numbers",
                        path, key, v);
                return -1;
            }
        } else if (!strcmp(key, "Offset") || !strcmp(key, "Position") || !strcmp(key, "Origin")) {
            if (parse_list(v, 3, h->origin, &h->norigin) != 0) {
                err_set(err, errlen, "%s: MetaImage: %s %.60s: expected NDims numbers", path, key,
                        v);
                return -1;
            }
        } else if (!strcmp(key, "AnatomicalOrientation")) {
            snprintf(h->orientation, sizeof h->orientation, "%.7s", v);
        } else if (!strcmp(key, "ElementNumberOfChannels")) {
            if (strcmp(v, "1") != 0) {
                err_set(err, errlen, "%s: MetaImage: ElementNumberOfChannels %.20s; qvr reads "
                        "one channel (scalar volumes)", path, v);
                return -1;
            }
        } else if (!strcmp(key, "BinaryData")) {
            if (parse_bool(v, &b) != 0 || !b) {
                err_set(err, errlen, "%s: MetaImage: BinaryData %.20s: qvr reads binary samples "
                        "only (BinaryData = True)", path, v);
                return -1;
            }
        } else if (!strcmp(key, "ObjectType")) {
            if (strcmp(v, "Image") != 0) {
                err_set(err, errlen, "%s: MetaImage: ObjectType %.30s; qvr reads Image", path, v);
                return -1;
            }
        } else if (!strcmp(key, "ElementDataFile")) {
            if (strlen(v) >= sizeof h->datafile) {
                err_set(err, errlen, "%s: MetaImage: ElementDataFile is longer than %zu bytes",
                        path, sizeof h->datafile - 1);
                return -1;
            }
            strcpy(h->datafile, v);
            return 0;
        }
        /* other keys (Comment, CenterOfRotation, ElementMin, ...) say nothing qvr uses */
    }
}

int vio_read_meta(const char *path, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    meta_header h;
    memset(&h, 0, sizeof h);
    h.compressed_size = -1;
    FILE *f = fopen(path, "rb"), *df = NULL;
    if (!f) {
        err_set(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (parse_header(path, f, &h, err, errlen) != 0)
        goto fail;
    if (h.ndims == 0 || !h.have_type || h.ndimsize == 0) {
        err_set(err, errlen, "%s: MetaImage: the header lacks %s", path,
                h.ndims == 0 ? "NDims" : (h.ndimsize == 0 ? "DimSize" : "ElementType"));
        goto fail;
    }
    if (h.ndimsize != h.ndims) {
        err_set(err, errlen, "%s: MetaImage: DimSize has %d values for NDims %d", path,
                h.ndimsize, h.ndims);
        goto fail;
    }
    uint64_t d[3] = {1, 1, 1};
    for (int a = 0; a < h.ndims; a++) {
        if (!(h.dimsize[a] >= 1 && h.dimsize[a] <= 1e15 && h.dimsize[a] == floor(h.dimsize[a]))) {
            err_set(err, errlen, "%s: MetaImage: DimSize %g %g %g: each must be an integer 1..%d",
                    path, h.dimsize[0], h.ndims > 1 ? h.dimsize[1] : 1.0,
                    h.ndims > 2 ? h.dimsize[2] : 1.0, QVR_MAX_DIM);
            goto fail;
        }
        d[a] = (uint64_t)h.dimsize[a];
    }
    size_t n;
    if (vio_check_dims(path, d, h.type, &n, err, errlen) != 0)
        goto fail;
    double spacing[3] = {1, 1, 1};
    const double *sp = h.nspacing ? h.spacing : (h.nsize ? h.size : NULL);
    const int nsp = h.nspacing ? h.nspacing : h.nsize;
    if (sp) {
        /* MetaIO reads the first NDims values and ignores the rest (foot.mha of mayavi2 has
         * NDims 2 and three spacings): so does qvr */
        if (nsp < h.ndims) {
            err_set(err, errlen, "%s: MetaImage: %s has %d values for NDims %d", path,
                    h.nspacing ? "ElementSpacing" : "ElementSize", nsp, h.ndims);
            goto fail;
        }
        for (int a = 0; a < h.ndims; a++)
            spacing[a] = sp[a];
    }
    if (vio_check_spacing(path, spacing, err, errlen) != 0)
        goto fail;
    if (h.nmatrix && h.nmatrix != h.ndims * h.ndims) {
        err_set(err, errlen, "%s: MetaImage: TransformMatrix has %d values for NDims %d", path,
                h.nmatrix, h.ndims);
        goto fail;
    }
    if (h.nmatrix && h.ndims == 3) {
        /* row a is the world direction of index axis a: a unit vector (found by the fuzzer:
         * a zero row, tests/fuzz/regress/meta/transform-zero-row) */
        for (int a = 0; a < 3; a++) {
            const double *r = &h.matrix[3 * a];
            const double len = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
            if (!(fabs(len - 1.0) <= 1e-3)) {
                err_set(err, errlen, "%s: MetaImage: TransformMatrix row %d has length %g; each "
                        "row must be a unit direction vector (length 1 +- 0.001)", path, a, len);
                goto fail;
            }
        }
    }
    if (h.norigin && h.norigin != h.ndims) {
        err_set(err, errlen, "%s: MetaImage: Offset has %d values for NDims %d", path, h.norigin,
                h.ndims);
        goto fail;
    }

    /* the data file */
    const char *name = h.datafile;
    if (!strcmp(name, "LIST") || !strncmp(name, "LIST ", 5)) {
        err_set(err, errlen, "%s: MetaImage: ElementDataFile LIST (one file per slice) is not "
                "supported; convert it to one .mha", path);
        goto fail;
    }
    if (strchr(name, '%') || strchr(name, ' ')) {
        err_set(err, errlen, "%s: MetaImage: ElementDataFile \"%.60s\" is a file pattern (one "
                "file per slice), not supported; convert it to one .mha", path, name);
        goto fail;
    }
    if (name[0] == '\0') {
        err_set(err, errlen, "%s: MetaImage: ElementDataFile is empty", path);
        goto fail;
    }
    const bool local = !strcmp(name, "LOCAL");
    char dpath[4096];
    if (local) {
        df = f;
        f = NULL;
    } else {
        const char *slash = strrchr(path, '/');
        const int dirlen = slash && name[0] != '/' ? (int)(slash - path + 1) : 0;
        if ((size_t)snprintf(dpath, sizeof dpath, "%.*s%s", dirlen, path, name) >= sizeof dpath) {
            err_set(err, errlen, "%s: MetaImage: the data file path is too long", path);
            goto fail;
        }
        df = fopen(dpath, "rb");
        if (!df) {
            err_set(err, errlen, "%s: MetaImage: ElementDataFile %s%s: cannot open: %s", path,
                    name, name[0] == '/' ? "" : " (beside the header)", strerror(errno));
            goto fail;
        }
    }
    struct stat st;
    if (fstat(fileno(df), &st) != 0 || !S_ISREG(st.st_mode)) {
        err_set(err, errlen, "%s: MetaImage: the data file is not a regular file", path);
        goto fail;
    }
    const unsigned long long fsize = (unsigned long long)st.st_size;
    const size_t w = vio_sample_bytes(h.type), nbytes = n * w;
    unsigned long long start = local ? (unsigned long long)ftello(df) : 0;
    if (h.header_size > 0)
        start += (unsigned long long)h.header_size;
    if (h.header_size == -1) {
        if (h.compressed) {
            if (h.compressed_size < 0) {
                err_set(err, errlen, "%s: MetaImage: HeaderSize -1 with CompressedData needs "
                        "CompressedDataSize", path);
                goto fail;
            }
            start = fsize >= (unsigned long long)h.compressed_size
                        ? fsize - (unsigned long long)h.compressed_size : fsize + 1;
        } else {
            start = fsize >= nbytes ? fsize - nbytes : fsize + 1;
        }
    }
    if (start > fsize) {
        err_set(err, errlen, "%s: MetaImage: the samples would start at byte %llu, past the end "
                "of the %llu-byte data file", path, start, fsize);
        goto fail;
    }
    const unsigned long long left = fsize - start;
    if (!h.compressed && left != nbytes) {
        err_set(err, errlen, "%s: MetaImage: %s: dims %llu,%llu,%llu of %s need %zu bytes, the "
                "data file has %llu from byte %llu", path, left < nbytes ? "truncated" : "too long",
                (unsigned long long)d[0], (unsigned long long)d[1], (unsigned long long)d[2],
                vio_sample_name(h.type), nbytes, left, start);
        goto fail;
    }
    if (h.compressed && h.compressed_size >= 0 && (unsigned long long)h.compressed_size > left) {
        err_set(err, errlen, "%s: MetaImage: CompressedDataSize %.0f is more than the %llu bytes "
                "left in the data file", path, h.compressed_size, left);
        goto fail;
    }
    if (fseeko(df, (off_t)start, SEEK_SET) != 0) {
        err_set(err, errlen, "%s: MetaImage: cannot seek in the data file", path);
        goto fail;
    }
    out->data = malloc(nbytes);
    if (!out->data) {
        err_set(err, errlen, "%s: out of memory for %zu bytes of voxels", path, nbytes);
        goto fail;
    }
    if (h.compressed) {
        if (inflate_exact(path, df, h.compressed_size >= 0 ? (unsigned long long)h.compressed_size
                                                           : left,
                          out->data, nbytes, err, errlen) != 0)
            goto fail_free;
    } else if (fread(out->data, 1, nbytes, df) != nbytes) {
        err_set(err, errlen, "%s: MetaImage: read error (short read)", path);
        goto fail_free;
    }
    fclose(df);
    df = NULL;
    if (h.msb)
        vio_swap_bytes(out->data, n, w); /* big-endian file, little-endian host (vio_source.c) */
    out->type = h.type;
    memcpy(out->dims, d, sizeof d);
    memcpy(out->spacing, spacing, sizeof spacing);
    out->spacing_from_file = sp != NULL;
    out->slope = 1.0;
    out->format = VIO_FMT_META;
    for (int a = 0; a < 3; a++)
        out->direction[a][a] = 1.0;
    if (h.nmatrix && h.ndims == 3) {
        for (int a = 0; a < 3; a++)
            for (int k = 0; k < 3; k++)
                out->direction[a][k] = h.matrix[3 * a + k];
        for (int k = 0; k < 3; k++)
            out->origin[k] = h.norigin ? h.origin[k] : 0.0;
        out->has_orientation = true;
    }
    snprintf(out->note, sizeof out->note, "%s%s%s%s%s", local ? "LOCAL data" : "detached data",
             h.compressed ? ", zlib" : "", h.msb ? ", big-endian" : "",
             h.orientation[0] ? ", AnatomicalOrientation " : "", h.orientation);
    if (vio_check_finite(path, out, err, errlen) != 0)
        goto fail_free;
    return 0;
fail_free:
    free(out->data);
fail:
    if (f)
        fclose(f);
    if (df)
        fclose(df);
    memset(out, 0, sizeof *out);
    return -1;
}
