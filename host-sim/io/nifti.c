/*
 * nifti.c - vio_read_nifti: NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img pairs, and ANALYZE 7.5
 * .hdr/.img, which nifticlib also reads) through Debian's nifticlib (libnifti2: nifti2_io.h and
 * znzlib.h, the gzip-transparent file layer).
 *
 * The order matters for the "refuse before allocating" rule: the raw header is read first
 * (nifti_read_header, no validity check, so that zero or negative dims get our own message
 * naming them), its dims and datatype are checked with vio_check_dims, and only then is the
 * header turned into a nifti_image (nifti_image_read with read_data = 0) and the samples read.
 * The samples are read here through znzlib rather than with nifti_image_load because
 * nifticlib's loader silently replaces NaN and infinities with 0 (qvr refuses them instead)
 * and does not say how many bytes a short file held.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <nifti2_io.h>

#include "io/vio_source.h"
#include "qvr.h"

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* The NIfTI datatype codes qvr keeps exactly, and their vio types. */
static int nifti_sample_type(int datatype, vio_sample_type *t)
{
    switch (datatype) {
    case NIFTI_TYPE_UINT8: *t = VIO_S_U8; return 0;
    case NIFTI_TYPE_INT8: *t = VIO_S_I8; return 0;
    case NIFTI_TYPE_UINT16: *t = VIO_S_U16; return 0;
    case NIFTI_TYPE_INT16: *t = VIO_S_I16; return 0;
    case NIFTI_TYPE_UINT32: *t = VIO_S_U32; return 0;
    case NIFTI_TYPE_INT32: *t = VIO_S_I32; return 0;
    case NIFTI_TYPE_UINT64: *t = VIO_S_U64; return 0;
    case NIFTI_TYPE_INT64: *t = VIO_S_I64; return 0;
    case NIFTI_TYPE_FLOAT32: *t = VIO_S_F32; return 0;
    case NIFTI_TYPE_FLOAT64: *t = VIO_S_F64; return 0;
    }
    return -1;
}

/* The fields of the raw header qvr checks before anything is allocated: the same for both
 * versions once widened (NIfTI-1 stores short dims, NIfTI-2 int64). */
typedef struct {
    int version; /* 1 (NIfTI-1 or ANALYZE) or 2 */
    int64_t dim[8];
    int datatype;
} raw_header;

/* Reads the raw header of path (byte-swapped to host order by nifticlib); 0 on success. */
static int read_raw_header(const char *path, raw_header *h, char *err, size_t errlen)
{
    int nver = 0;
    void *hdr = nifti_read_header(path, &nver, 0);
    if (!hdr) {
        snprintf(err, errlen, "%s: not a NIfTI-1, NIfTI-2 or ANALYZE 7.5 file (nifticlib reads "
                 "no header: wrong size or magic, or the file is shorter than 348 bytes)", path);
        return -1;
    }
    /* Without its check, nifti_read_header returns the header as stored: the byte order is
     * told by dim[0] (1..7 when read in the right order, NIfTI's own rule). */
    memset(h, 0, sizeof *h);
    /* sizeof_hdr, the first int of both versions, is what makes a file NIfTI (or ANALYZE). */
    int32_t size_field;
    memcpy(&size_field, hdr, sizeof size_field);
    const int32_t swapped = (int32_t)__builtin_bswap32((uint32_t)size_field);
    const int32_t want = nver == 2 ? 540 : 348;
    if (size_field != want && swapped != want) {
        snprintf(err, errlen, "%s: not a NIfTI-1, NIfTI-2 or ANALYZE 7.5 file (sizeof_hdr is "
                 "%d, must be 348 or 540 in either byte order)", path, (int)size_field);
        free(hdr);
        return -1;
    }
    if (nver == 2) {
        const nifti_2_header *n2 = hdr;
        const bool swap = n2->dim[0] < 0 || n2->dim[0] > 7;
        h->version = 2;
        for (int i = 0; i < 8; i++)
            h->dim[i] = swap ? (int64_t)__builtin_bswap64((uint64_t)n2->dim[i]) : n2->dim[i];
        h->datatype = swap ? (int16_t)__builtin_bswap16((uint16_t)n2->datatype) : n2->datatype;
    } else {
        const nifti_1_header *n1 = hdr;
        const bool swap = n1->dim[0] < 0 || n1->dim[0] > 7;
        h->version = 1;
        for (int i = 0; i < 8; i++)
            h->dim[i] = swap ? (int16_t)__builtin_bswap16((uint16_t)n1->dim[i]) : n1->dim[i];
        h->datatype = swap ? (int16_t)__builtin_bswap16((uint16_t)n1->datatype) : n1->datatype;
    }
    free(hdr);
    return 0;
}

/* Checks the raw dims and datatype; fills dims[3] and the type. 0 on success. */
static int check_raw_header(const char *path, const raw_header *h, uint64_t dims[3],
                            vio_sample_type *type, size_t *count, char *err, size_t errlen)
{
    const int64_t ndim = h->dim[0];
    if (ndim < 1 || ndim > 7) {
        snprintf(err, errlen, "%s: dim[0] (the number of dimensions) is %lld (must be 1..7, and "
                 "at most 3 spatial dimensions are used)", path, (long long)ndim);
        return -1;
    }
    for (int64_t i = 1; i <= ndim; i++) {
        if (h->dim[i] < 1) {
            snprintf(err, errlen, "%s: dim[%lld] is %lld (each dimension must be 1..%d)", path,
                     (long long)i, (long long)h->dim[i], QVR_MAX_DIM);
            return -1;
        }
    }
    for (int64_t i = 4; i <= ndim; i++) {
        if (h->dim[i] != 1) {
            snprintf(err, errlen, "%s: dim[%lld] is %lld: qvr reads one 3D volume (dimensions "
                     "4..7 must be 1; extract a single volume first)", path, (long long)i,
                     (long long)h->dim[i]);
            return -1;
        }
    }
    if (nifti_sample_type(h->datatype, type) != 0) {
        snprintf(err, errlen, "%s: NIfTI datatype %d (%s) is not supported (allowed: uint8, "
                 "int8, uint16, int16, uint32, int32, uint64, int64, float32, float64)", path,
                 h->datatype, nifti_is_valid_datatype(h->datatype)
                                  ? nifti_datatype_string(h->datatype) : "not a NIfTI code");
        return -1;
    }
    for (int a = 0; a < 3; a++)
        dims[a] = a + 1 <= ndim ? (uint64_t)h->dim[a + 1] : 1;
    return vio_check_dims(path, dims, *type, count, err, errlen);
}

/* Sets direction/origin (LPS+) from a NIfTI RAS+ voxel-to-world matrix; false (nothing set) if
 * a column is zero or not finite, which no usable orientation has. */
static bool set_orientation(vio_source *s, const nifti_dmat44 *m)
{
    double dir[3][3];
    for (int a = 0; a < 3; a++) {
        double n = 0.0;
        for (int r = 0; r < 3; r++)
            n += m->m[r][a] * m->m[r][a];
        n = sqrt(n);
        if (!(n > 0.0) || !isfinite(n))
            return false;
        /* RAS+ -> LPS+: world x and y change sign. */
        dir[a][0] = -m->m[0][a] / n;
        dir[a][1] = -m->m[1][a] / n;
        dir[a][2] = m->m[2][a] / n;
    }
    if (!isfinite(m->m[0][3]) || !isfinite(m->m[1][3]) || !isfinite(m->m[2][3]))
        return false;
    memcpy(s->direction, dir, sizeof dir);
    s->origin[0] = -m->m[0][3];
    s->origin[1] = -m->m[1][3];
    s->origin[2] = m->m[2][3];
    s->has_orientation = true;
    return true;
}

/* Reads the samples of nim (count samples of w bytes) into data through znzlib; swaps them to
 * host order. 0 on success. */
static int read_samples(const char *path, const nifti_image *nim, void *data, size_t count,
                        size_t w, char *err, size_t errlen)
{
    const size_t want = count * w; /* vio_check_dims bounded it */
    const int gz = nifti_is_gzfile(nim->iname);
    if (!gz) {
        /* Uncompressed: compare the file size with the claim before reading anything. */
        struct stat st;
        if (stat(nim->iname, &st) != 0) {
            snprintf(err, errlen, "%s: cannot open its image data file %s", path,
                     base_name(nim->iname));
            return -1;
        }
        const uint64_t have = (uint64_t)st.st_size > (uint64_t)nim->iname_offset
                                  ? (uint64_t)st.st_size - (uint64_t)nim->iname_offset : 0;
        if (have < want) {
            snprintf(err, errlen, "%s: the data holds %llu bytes after offset %lld, the header "
                     "claims %zu", path, (unsigned long long)have, (long long)nim->iname_offset,
                     want);
            return -1;
        }
    }
    znzFile f = znzopen(nim->iname, "rb", gz);
    if (znz_isnull(f)) {
        snprintf(err, errlen, "%s: cannot open its image data file %s", path,
                 base_name(nim->iname));
        return -1;
    }
    if (znzseek(f, (long)nim->iname_offset, SEEK_SET) < 0) { /* gzseek returns the offset */
        znzclose(f);
        snprintf(err, errlen, "%s: the data ends before the data offset %lld", path,
                 (long long)nim->iname_offset);
        return -1;
    }
    size_t got = 0;
    while (got < want) {
        /* znzread takes a size_t count but zlib reads at most UINT_MAX at once. */
        size_t chunk = want - got > (1u << 30) ? (1u << 30) : want - got;
        size_t r = znzread((char *)data + got, 1, chunk, f);
        if (r == 0)
            break;
        got += r;
    }
    znzclose(f);
    if (got < want) {
        snprintf(err, errlen, "%s: the data ends after %zu of the %zu bytes the header claims%s",
                 path, got, want, gz ? " (gzip stream ends early or is corrupt)" : "");
        return -1;
    }
    if (nim->byteorder != nifti_short_order() && w > 1)
        nifti_swap_Nbytes((int64_t)count, (int)w, data);
    return 0;
}

/* Index of the first NaN or infinity in float samples, or -1. */
static long long first_nonfinite(const void *data, vio_sample_type t, size_t count)
{
    if (t == VIO_S_F32) {
        const float *p = data;
        for (size_t i = 0; i < count; i++)
            if (!isfinite(p[i]))
                return (long long)i;
    } else if (t == VIO_S_F64) {
        const double *p = data;
        for (size_t i = 0; i < count; i++)
            if (!isfinite(p[i]))
                return (long long)i;
    }
    return -1;
}

int vio_read_nifti(const char *path, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    /* nifticlib reports its own errors on stderr at debug level 1; qvr prints one line. */
    nifti_set_debug_level(0);
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: cannot open (no such regular file)", path);
        return -1;
    }
    raw_header rh;
    if (read_raw_header(path, &rh, err, errlen) != 0)
        return -1;
    uint64_t dims[3];
    vio_sample_type type;
    size_t count = 0;
    if (check_raw_header(path, &rh, dims, &type, &count, err, errlen) != 0)
        return -1;

    nifti_image *nim = nifti_image_read(path, 0);
    if (!nim) {
        snprintf(err, errlen, "%s: nifticlib refuses the header (inconsistent fields or a "
                 "missing .img file)", path);
        return -1;
    }
    const size_t w = vio_sample_bytes(type);
    void *data = malloc(count * w);
    if (!data) {
        snprintf(err, errlen, "%s: out of memory for %zu bytes of samples", path, count * w);
        nifti_image_free(nim);
        return -1;
    }
    if (read_samples(path, nim, data, count, w, err, errlen) != 0) {
        free(data);
        nifti_image_free(nim);
        return -1;
    }
    const long long bad = first_nonfinite(data, type, count);
    if (bad >= 0) {
        snprintf(err, errlen, "%s: sample %lld is NaN or infinite (float data must be finite)",
                 path, bad);
        free(data);
        nifti_image_free(nim);
        return -1;
    }

    out->data = data;
    out->type = type;
    memcpy(out->dims, dims, sizeof dims);
    out->format = VIO_FMT_NIFTI;
    out->spacing_from_file = false;
    for (int a = 0; a < 3; a++) {
        const double p = fabs(nim->pixdim[a + 1]);
        out->spacing[a] = (a < nim->ndim && p > 0.0 && isfinite(p)) ? p : 1.0;
        out->spacing_from_file |= (a < nim->ndim && p > 0.0 && isfinite(p));
    }
    /* NIfTI: scl_slope 0 (or not finite) means the samples are unscaled. */
    if (nim->scl_slope != 0.0 && isfinite(nim->scl_slope)) {
        out->slope = nim->scl_slope;
        out->intercept = isfinite(nim->scl_inter) ? nim->scl_inter : 0.0;
    } else {
        out->slope = 1.0;
        out->intercept = 0.0;
    }
    for (int a = 0; a < 3; a++)
        out->direction[a][a] = 1.0;
    const char *from = "no orientation";
    if (nim->sform_code > 0 && set_orientation(out, &nim->sto_xyz))
        from = "sform";
    else if (nim->qform_code > 0 && set_orientation(out, &nim->qto_xyz))
        from = "qform";
    const char *kind = nim->nifti_type == NIFTI_FTYPE_ANALYZE ? "ANALYZE 7.5"
                       : rh.version == 2 ? "NIfTI-2" : "NIfTI-1";
    snprintf(out->note, sizeof out->note, "%s%s, %s%s, %s", kind,
             nim->nifti_type == NIFTI_FTYPE_NIFTI1_2 || nim->nifti_type == NIFTI_FTYPE_NIFTI2_2
                 ? " pair" : "",
             nim->byteorder != nifti_short_order() ? "byte-swapped" : "host byte order",
             nifti_is_gzfile(nim->iname) ? " gzip" : "", from);
    nifti_image_free(nim);
    return 0;
}
