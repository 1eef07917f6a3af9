/*
 * volume_io.c - format detection (vio_open), orientation to LPS+ (vio_orient), windowing into
 * the core's types (vio_to_core, the mapping at the top of volume_io.h), percentiles, and the
 * raw reader. The format readers live in io/<format>.c and fill a vio_source (vio_source.h).
 */
#include "io/volume_io.h"

#include "common/err_line.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static const char *const type_names[] = {"u8", "u16le", "u16be", "i16le", "i16be", "f32le"};

int vio_parse_type(const char *name, vio_raw_type *out)
{
    for (size_t i = 0; i < sizeof type_names / sizeof type_names[0]; i++) {
        if (strcmp(name, type_names[i]) == 0) {
            *out = (vio_raw_type)i;
            return 0;
        }
    }
    return -1;
}

size_t vio_type_bytes(vio_raw_type t)
{
    switch (t) {
    case VIO_U8: return 1;
    case VIO_U16LE: case VIO_U16BE: case VIO_I16LE: case VIO_I16BE: return 2;
    case VIO_F32LE: return 4;
    }
    return 0;
}

void vio_free(vio_volume *v)
{
    if (!v)
        return;
    free(v->voxels);
    v->voxels = NULL;
}

bool vio_is_nrrd(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    char magic[4];
    size_t got = fread(magic, 1, 4, f);
    fclose(f);
    return got == 4 && memcmp(magic, "NRRD", 4) == 0;
}

static size_t source_count(const vio_source *s)
{
    return (size_t)(s->dims[0] * s->dims[1] * s->dims[2]);
}

static bool is_float_type(vio_sample_type t)
{
    return t == VIO_S_F32 || t == VIO_S_F64;
}

int vio_check_finite(const char *what, const vio_source *s, char *err, size_t errlen)
{
    const size_t n = source_count(s);
    if (s->type == VIO_S_F32) {
        const float *p = s->data;
        for (size_t i = 0; i < n; i++)
            if (!isfinite(p[i])) {
                err_set(err, errlen, "%s: voxel %zu is %s; float samples must be finite", what,
                        i, isnan(p[i]) ? "NaN" : "infinite");
                return -1;
            }
    } else if (s->type == VIO_S_F64) {
        const double *p = s->data;
        for (size_t i = 0; i < n; i++)
            if (!isfinite(p[i])) {
                err_set(err, errlen, "%s: voxel %zu is %s; float samples must be finite", what,
                        i, isnan(p[i]) ? "NaN" : "infinite");
                return -1;
            }
    }
    return 0;
}

int vio_check_spacing(const char *what, const double sp[3], char *err, size_t errlen)
{
    for (int a = 0; a < 3; a++) {
        if (!(isfinite(sp[a]) && sp[a] > 0.0 && sp[a] <= VIO_MAX_SPACING)) {
            err_set(err, errlen, "%s: spacing %g,%g,%g: each must be in (0, %g]", what, sp[0],
                    sp[1], sp[2], VIO_MAX_SPACING);
            return -1;
        }
    }
    return 0;
}

/* ---- raw files ------------------------------------------------------------------------------ */

int vio_read_raw(const char *path, const vio_raw_params *p, vio_source *out, char *err,
                 size_t errlen)
{
    memset(out, 0, sizeof *out);
    const size_t bpv = vio_type_bytes(p->type);
    if (bpv == 0) {
        err_set(err, errlen, "%s: unknown raw type", path);
        return -1;
    }
    static const vio_sample_type stype[] = {VIO_S_U8, VIO_S_U16, VIO_S_U16, VIO_S_I16, VIO_S_I16,
                                            VIO_S_F32};
    size_t n;
    if (vio_check_dims(path, p->dims, stype[p->type], &n, err, errlen) != 0)
        return -1;
    const size_t nbytes = n * bpv;

    unsigned long long fsize = 0;
    FILE *f = vio_open_regular(path, &fsize, err, errlen);
    if (!f)
        return -1;
    const unsigned long long off = p->offset;
    if (off > fsize || fsize - off != (unsigned long long)nbytes) {
        err_set(err, errlen, "%s: %s: dims %llu,%llu,%llu of %s need %zu bytes after offset %llu, "
                "but the file has %llu bytes%s", path,
                off > fsize || fsize - off < nbytes ? "truncated" : "too long",
                (unsigned long long)p->dims[0], (unsigned long long)p->dims[1],
                (unsigned long long)p->dims[2], type_names[p->type], nbytes, off,
                fsize, off > fsize ? " (offset beyond the end)" : "");
        fclose(f);
        return -1;
    }
    uint8_t *buf = malloc(nbytes);
    if (!buf) {
        err_set(err, errlen, "%s: out of memory for %zu bytes of voxels", path, nbytes);
        fclose(f);
        return -1;
    }
    if (fseeko(f, (off_t)off, SEEK_SET) != 0 || fread(buf, 1, nbytes, f) != nbytes) {
        err_set(err, errlen, "%s: read error%s%s", path, ferror(f) ? ": " : " (short read)",
                ferror(f) ? strerror(errno) : "");
        free(buf);
        fclose(f);
        return -1;
    }
    fclose(f);

    /* Decode to host byte order in place: each voxel's bytes are rewritten where they were. */
    for (size_t i = 0; i < n && bpv == 2; i++) {
        uint8_t *b = buf + 2 * i;
        bool le = p->type == VIO_U16LE || p->type == VIO_I16LE;
        uint16_t v = le ? (uint16_t)(b[0] | (b[1] << 8)) : (uint16_t)((b[0] << 8) | b[1]);
        memcpy(b, &v, 2);
    }
    for (size_t i = 0; i < n && p->type == VIO_F32LE; i++) {
        uint8_t *b = buf + 4 * i;
        uint32_t bits = (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) |
                        ((uint32_t)b[3] << 24);
        memcpy(b, &bits, 4);
    }
    out->data = buf;
    out->type = stype[p->type];
    for (int a = 0; a < 3; a++) {
        out->dims[a] = p->dims[a];
        out->spacing[a] = 1.0;
        out->direction[a][a] = 1.0;
    }
    out->slope = 1.0;
    out->format = VIO_FMT_RAW;
    snprintf(out->note, sizeof out->note, "raw %s, offset %llu", type_names[p->type], off);
    if (vio_check_finite(path, out, err, errlen) != 0) {
        vio_source_free(out);
        return -1;
    }
    return 0;
}

/* ---- format detection ----------------------------------------------------------------------- */

static bool ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcasecmp(s + a - b, suffix) == 0;
}

/* The format a file's first bytes name, VIO_FMT_AUTO if none. strong: only magic that raw
 * sample data cannot plausibly start with (used to refuse --dims on a self-describing file). */
static vio_format detect_content(const char *path, const uint8_t *h, size_t n, bool strong)
{
    if (n >= 4 && memcmp(h, "NRRD", 4) == 0)
        return VIO_FMT_NRRD;
    if (n >= 14 && memcmp(h, "# vtk DataFile", 14) == 0)
        return VIO_FMT_VTK;
    /* DICOM Part 10: a 128-byte preamble, then "DICM" */
    if (n >= 132 && memcmp(h + 128, "DICM", 4) == 0)
        return VIO_FMT_DICOM;
    if (n >= 2 && h[0] == 0x1f && h[1] == 0x8b) {
        if (ends_with(path, ".inv3"))
            return VIO_FMT_INV3;
        if (ends_with(path, ".nii.gz"))
            return VIO_FMT_NIFTI;
        return VIO_FMT_AUTO;
    }
    if (n >= 4) {
        const uint32_t le = (uint32_t)h[0] | (uint32_t)h[1] << 8 | (uint32_t)h[2] << 16 |
                            (uint32_t)h[3] << 24;
        const uint32_t be = (uint32_t)h[3] | (uint32_t)h[2] << 8 | (uint32_t)h[1] << 16 |
                            (uint32_t)h[0] << 24;
        const bool n1 = le == 348 || be == 348, n2 = le == 540 || be == 540;
        if (!strong && (n1 || n2))
            return VIO_FMT_NIFTI;
        if (n1 && n >= 348 && (!memcmp(h + 344, "n+1", 4) || !memcmp(h + 344, "ni1", 4)))
            return VIO_FMT_NIFTI;
        if (n2 && n >= 12 && (!memcmp(h + 4, "n+2", 4) || !memcmp(h + 4, "ni2", 4)))
            return VIO_FMT_NIFTI;
    }
    /* MetaImage: the first line is a "Key = value" line with one of the keys that start a
     * header (ObjectType by convention; NDims in headers written by hand). */
    size_t i = 0;
    while (i < n && (h[i] == ' ' || h[i] == '\t' || h[i] == '\r' || h[i] == '\n'))
        i++;
    static const char *const meta_keys[] = {"ObjectType", "NDims"};
    for (size_t k = 0; k < 2; k++) {
        size_t kl = strlen(meta_keys[k]);
        if (n - i > kl && memcmp(h + i, meta_keys[k], kl) == 0) {
            size_t j = i + kl;
            while (j < n && (h[j] == ' ' || h[j] == '\t'))
                j++;
            if (j < n && h[j] == '=')
                return VIO_FMT_META;
        }
    }
    return VIO_FMT_AUTO;
}

static vio_format detect_extension(const char *path)
{
    static const struct { const char *ext; vio_format f; } exts[] = {
        {".nrrd", VIO_FMT_NRRD}, {".nhdr", VIO_FMT_NRRD}, {".nii", VIO_FMT_NIFTI},
        {".nii.gz", VIO_FMT_NIFTI}, {".hdr", VIO_FMT_NIFTI}, {".img", VIO_FMT_NIFTI},
        {".mhd", VIO_FMT_META}, {".mha", VIO_FMT_META}, {".vtk", VIO_FMT_VTK},
        {".den", VIO_FMT_DEN}, {".inv3", VIO_FMT_INV3}, {".dcm", VIO_FMT_DICOM},
    };
    for (size_t i = 0; i < sizeof exts / sizeof exts[0]; i++)
        if (ends_with(path, exts[i].ext))
            return exts[i].f;
    return VIO_FMT_AUTO;
}

static int read_with(vio_format f, const char *path, const vio_load_opts *o, vio_source *out,
                     char *err, size_t errlen)
{
    switch (f) {
    case VIO_FMT_RAW:
        if (!o->have_raw) {
            err_set(err, errlen, "%s: a raw file needs --dims X,Y,Z (and --type, --offset)", path);
            return -1;
        }
        return vio_read_raw(path, &o->raw, out, err, errlen);
    case VIO_FMT_NRRD: return vio_read_nrrd(path, out, err, errlen);
    case VIO_FMT_NIFTI: return vio_read_nifti(path, out, err, errlen);
    case VIO_FMT_META: return vio_read_meta(path, out, err, errlen);
    case VIO_FMT_VTK: return vio_read_vtk(path, out, err, errlen);
    case VIO_FMT_DICOM: return vio_read_dicom(path, out, err, errlen);
    case VIO_FMT_DEN: return vio_read_den(path, out, err, errlen);
    case VIO_FMT_INV3: return vio_read_inv3(path, out, err, errlen);
    case VIO_FMT_AUTO: case VIO_FMT_COUNT: break;
    }
    err_set(err, errlen, "%s: no reader for format %d", path, (int)f);
    return -1;
}

int vio_open(const char *path, const vio_load_opts *o, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    struct stat st;
    if (stat(path, &st) != 0) {
        err_set(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    vio_format f = o->format;
    if (f == VIO_FMT_AUTO && S_ISDIR(st.st_mode)) {
        if (o->have_raw) {
            err_set(err, errlen, "%s: a folder (a DICOM series); --dims, --type and --offset "
                    "describe raw files only", path);
            return -1;
        }
        f = VIO_FMT_DICOM;
    }
    if (f == VIO_FMT_AUTO) {
        if (!S_ISREG(st.st_mode)) {
            err_set(err, errlen, "%s: not a regular file or a folder", path);
            return -1;
        }
        uint8_t head[512];
        size_t got = 0;
        FILE *fp = fopen(path, "rb");
        if (!fp) {
            err_set(err, errlen, "%s: cannot open: %s", path, strerror(errno));
            return -1;
        }
        got = fread(head, 1, sizeof head, fp);
        fclose(fp);
        if (o->have_raw) {
            vio_format c = detect_content(path, head, got, true);
            if (c != VIO_FMT_AUTO) {
                err_set(err, errlen, "%s: a %s file; --dims, --type and --offset describe raw "
                        "files only", path, vio_format_name(c));
                return -1;
            }
            f = VIO_FMT_RAW;
        } else {
            f = detect_content(path, head, got, false);
            if (f == VIO_FMT_AUTO)
                f = detect_extension(path);
        }
        if (f == VIO_FMT_AUTO) {
            err_set(err, errlen, "%s: not a recognised volume format (NRRD .nrrd/.nhdr, NIfTI "
                    ".nii/.nii.gz/.hdr/.img, MetaImage .mhd/.mha, VTK legacy .vtk, VolPack .den, "
                    "InVesalius .inv3, DICOM .dcm or a folder of slices); a raw file needs --dims X,Y,Z (and "
                    "--type, --offset)", path);
            return -1;
        }
    } else if (o->have_raw && f != VIO_FMT_RAW) {
        err_set(err, errlen, "%s: --dims, --type and --offset describe raw files only, not %s",
                path, vio_format_name(f));
        return -1;
    }
    if (read_with(f, path, o, out, err, errlen) != 0) {
        memset(out, 0, sizeof *out);
        return -1;
    }
    out->format = f;
    return 0;
}

/* ---- orientation ------------------------------------------------------------------------------ */

/* Copies s's samples into a new order: new axis c walks old axis from[c], backwards if flip[c]. */
static int reorder_samples(vio_source *s, const int from[3], const bool flip[3], char *err,
                           size_t errlen)
{
    const size_t w = vio_sample_bytes(s->type), n = source_count(s);
    uint8_t *dst = malloc(n * w);
    if (!dst) {
        err_set(err, errlen, "vio_orient: out of memory for %zu samples", n);
        return -1;
    }
    const int64_t old_stride[3] = {1, (int64_t)s->dims[0], (int64_t)(s->dims[0] * s->dims[1])};
    int64_t step[3], start = 0;
    uint64_t nd[3];
    for (int c = 0; c < 3; c++) {
        const int a = from[c];
        nd[c] = s->dims[a];
        step[c] = flip[c] ? -old_stride[a] : old_stride[a];
        if (flip[c])
            start += (int64_t)(s->dims[a] - 1) * old_stride[a];
    }
    const uint8_t *src = s->data;
    size_t o = 0;
    for (uint64_t z = 0; z < nd[2]; z++) {
        for (uint64_t y = 0; y < nd[1]; y++) {
            int64_t idx = start + (int64_t)z * step[2] + (int64_t)y * step[1];
            switch (w) {
            case 1:
                for (uint64_t x = 0; x < nd[0]; x++, idx += step[0])
                    dst[o++] = src[idx];
                break;
            case 2:
                for (uint64_t x = 0; x < nd[0]; x++, idx += step[0], o++)
                    ((uint16_t *)dst)[o] = ((const uint16_t *)src)[idx];
                break;
            case 4:
                for (uint64_t x = 0; x < nd[0]; x++, idx += step[0], o++)
                    ((uint32_t *)dst)[o] = ((const uint32_t *)src)[idx];
                break;
            default:
                for (uint64_t x = 0; x < nd[0]; x++, idx += step[0], o++)
                    ((uint64_t *)dst)[o] = ((const uint64_t *)src)[idx];
                break;
            }
        }
    }
    free(s->data);
    s->data = dst;
    return 0;
}

int vio_orient(vio_source *s, char *axes, size_t axeslen, char *err, size_t errlen)
{
    if (!s->has_orientation) {
        err_set(axes, axeslen, "x,y,z as stored");
        return 0;
    }
    for (int a = 0; a < 3; a++) {
        const double *d = s->direction[a];
        const double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!(isfinite(len) && fabs(len - 1.0) < 1e-3)) {
            err_set(err, errlen, "orientation: the direction of index axis %d (%g,%g,%g) is not "
                    "a unit vector", a, d[0], d[1], d[2]);
            return -1;
        }
    }
    /* The axis permutation whose world axes the index axes follow best: the largest sum of
     * |cosines| over the six permutations (robust for oblique scans, unlike a per-axis argmax
     * that can pick one world axis twice). perm[a] = the world axis (0 L, 1 P, 2 S) of axis a. */
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    int best = 0;
    double best_sum = -1.0;
    for (int p = 0; p < 6; p++) {
        double sum = 0.0;
        for (int a = 0; a < 3; a++)
            sum += fabs(s->direction[a][perms[p][a]]);
        if (sum > best_sum + 1e-12) {
            best_sum = sum;
            best = p;
        }
    }
    const int *perm = perms[best];
    int from[3];
    bool flip[3], moved = false, oblique = false;
    char stored[3];
    for (int a = 0; a < 3; a++) {
        const int c = perm[a];
        const double cosv = s->direction[a][c];
        from[c] = a;
        flip[c] = cosv < 0.0;
        stored[a] = flip[c] ? "RAI"[c] : "LPS"[c];
        if (c != a || flip[c])
            moved = true;
        if (fabs(cosv) < 0.9999) /* cos(0.81 degrees) */
            oblique = true;
    }
    if (moved) {
        if (reorder_samples(s, from, flip, err, errlen) != 0)
            return -1;
        uint64_t nd[3];
        double nsp[3], ndir[3][3], norigin[3];
        memcpy(norigin, s->origin, sizeof norigin);
        for (int c = 0; c < 3; c++) {
            const int a = from[c];
            nd[c] = s->dims[a];
            nsp[c] = s->spacing[a];
            for (int k = 0; k < 3; k++) {
                ndir[c][k] = flip[c] ? -s->direction[a][k] : s->direction[a][k];
                /* a flipped axis starts at the stored axis's far end */
                if (flip[c])
                    norigin[k] += (double)(s->dims[a] - 1) * s->spacing[a] * s->direction[a][k];
            }
        }
        memcpy(s->dims, nd, sizeof nd);
        memcpy(s->spacing, nsp, sizeof nsp);
        memcpy(s->direction, ndir, sizeof ndir);
        memcpy(s->origin, norigin, sizeof norigin);
    }
    if (moved)
        err_set(axes, axeslen, "x=L y=P z=S (stored %c,%c,%c%s)", stored[0], stored[1], stored[2],
                oblique ? ", oblique" : "");
    else
        err_set(axes, axeslen, "x=L y=P z=S (as stored%s)", oblique ? ", oblique" : "");
    return 0;
}

/* ---- values: range, percentiles ------------------------------------------------------------ */

void vio_source_range(const vio_source *s, double *lo_out, double *hi_out)
{
    const size_t n = source_count(s);
    double lo = INFINITY, hi = -INFINITY;
#define RANGE_OF(T)                                                                            \
    do {                                                                                       \
        const T *p = s->data;                                                                  \
        T a = p[0], b = p[0];                                                                  \
        for (size_t i = 1; i < n; i++) {                                                       \
            if (p[i] < a) a = p[i];                                                            \
            if (p[i] > b) b = p[i];                                                            \
        }                                                                                      \
        lo = (double)a;                                                                        \
        hi = (double)b;                                                                        \
    } while (0)
    if (n > 0) {
        switch (s->type) {
        case VIO_S_U8: RANGE_OF(uint8_t); break;
        case VIO_S_I8: RANGE_OF(int8_t); break;
        case VIO_S_U16: RANGE_OF(uint16_t); break;
        case VIO_S_I16: RANGE_OF(int16_t); break;
        case VIO_S_U32: RANGE_OF(uint32_t); break;
        case VIO_S_I32: RANGE_OF(int32_t); break;
        case VIO_S_U64: RANGE_OF(uint64_t); break;
        case VIO_S_I64: RANGE_OF(int64_t); break;
        case VIO_S_F32: RANGE_OF(float); break;
        case VIO_S_F64: RANGE_OF(double); break;
        }
    }
#undef RANGE_OF
    double a = s->slope * lo + s->intercept, b = s->slope * hi + s->intercept;
    *lo_out = a < b ? a : b;
    *hi_out = a < b ? b : a;
}

/* Order-keeping integer key of sample i (key(a) < key(b) iff stored a < stored b). */
static inline uint64_t sample_key(const vio_source *s, size_t i)
{
    switch (s->type) {
    case VIO_S_U8: return ((const uint8_t *)s->data)[i];
    case VIO_S_I8: return (uint64_t)(((const int8_t *)s->data)[i] + 128);
    case VIO_S_U16: return ((const uint16_t *)s->data)[i];
    case VIO_S_I16: return (uint64_t)(((const int16_t *)s->data)[i] + 32768);
    case VIO_S_U32: return ((const uint32_t *)s->data)[i];
    case VIO_S_I32: return (uint32_t)((const int32_t *)s->data)[i] ^ 0x80000000u;
    case VIO_S_U64: return ((const uint64_t *)s->data)[i];
    case VIO_S_I64: return (uint64_t)((const int64_t *)s->data)[i] ^ (1ull << 63);
    case VIO_S_F32: {
        uint32_t b;
        memcpy(&b, (const float *)s->data + i, 4);
        return (b & 0x80000000u) ? (uint32_t)~b : (b | 0x80000000u);
    }
    case VIO_S_F64: {
        uint64_t b;
        memcpy(&b, (const double *)s->data + i, 8);
        return (b & (1ull << 63)) ? ~b : (b | (1ull << 63));
    }
    }
    return 0;
}

/* The stored value of a key (the inverse of sample_key). */
static double key_value(vio_sample_type t, uint64_t k)
{
    switch (t) {
    case VIO_S_U8: case VIO_S_U16: case VIO_S_U32: return (double)k;
    case VIO_S_U64: return (double)k;
    case VIO_S_I8: return (double)k - 128.0;
    case VIO_S_I16: return (double)k - 32768.0;
    case VIO_S_I32: return (double)(int32_t)(uint32_t)(k ^ 0x80000000u);
    case VIO_S_I64: return (double)(int64_t)(k ^ (1ull << 63));
    case VIO_S_F32: {
        uint32_t b = (k & 0x80000000u) ? (uint32_t)(k ^ 0x80000000u) : (uint32_t)~k;
        float f;
        memcpy(&f, &b, 4);
        return f;
    }
    case VIO_S_F64: {
        uint64_t b = (k & (1ull << 63)) ? (k ^ (1ull << 63)) : ~k;
        double d;
        memcpy(&d, &b, 8);
        return d;
    }
    }
    return 0.0;
}

static unsigned key_bits(vio_sample_type t)
{
    switch (vio_sample_bytes(t)) {
    case 1: case 2: return 16;
    case 4: return 32;
    default: return 64;
    }
}

/* Counts the 16-bit digit at shift of the keys whose bits above shift + 16 equal prefix. */
static void count_digits(const vio_source *s, size_t n, unsigned shift, unsigned bits,
                         uint64_t prefix, uint64_t *counts)
{
    memset(counts, 0, 65536 * sizeof *counts);
    const unsigned top = shift + 16;
    if (top >= bits) { /* the first pass: every key */
        if (s->type == VIO_S_U8) {
            const uint8_t *p = s->data;
            for (size_t i = 0; i < n; i++)
                counts[p[i]]++;
        } else if (s->type == VIO_S_U16) {
            const uint16_t *p = s->data;
            for (size_t i = 0; i < n; i++)
                counts[p[i]]++;
        } else {
            for (size_t i = 0; i < n; i++)
                counts[(sample_key(s, i) >> shift) & 0xffff]++;
        }
        return;
    }
    for (size_t i = 0; i < n; i++) {
        const uint64_t k = sample_key(s, i);
        if ((k >> top) == prefix)
            counts[(k >> shift) & 0xffff]++;
    }
}

/* The key of rank r (1-based, ascending). first: the counts of the first pass, reused. */
static uint64_t select_rank(const vio_source *s, size_t n, uint64_t r, const uint64_t *first,
                            uint64_t *counts)
{
    const unsigned bits = key_bits(s->type);
    uint64_t prefix = 0;
    for (int shift = (int)bits - 16; shift >= 0; shift -= 16) {
        const uint64_t *c = first;
        if (shift != (int)bits - 16) {
            count_digits(s, n, (unsigned)shift, bits, prefix, counts);
            c = counts;
        }
        unsigned d = 0;
        while (d < 65535 && c[d] < r) {
            r -= c[d];
            d++;
        }
        prefix = (prefix << 16) | d;
    }
    return prefix;
}

int vio_percentiles(const vio_source *s, const double *pct, size_t npct, double *out, char *err,
                    size_t errlen)
{
    const size_t n = source_count(s);
    uint64_t *first = malloc(2 * 65536 * sizeof *first);
    if (!first) {
        err_set(err, errlen, "percentiles: out of memory");
        return -1;
    }
    uint64_t *counts = first + 65536;
    const unsigned bits = key_bits(s->type);
    count_digits(s, n, bits - 16, bits, 0, first);
    for (size_t i = 0; i < npct; i++) {
        double p = pct[i] < 0 ? 0 : (pct[i] > 100 ? 100 : pct[i]);
        double rr = ceil(p / 100.0 * (double)n);
        uint64_t r = rr < 1.0 ? 1 : (rr > (double)n ? (uint64_t)n : (uint64_t)rr);
        /* a negative slope reverses the order of the physical values */
        if (s->slope < 0)
            r = (uint64_t)n + 1 - r;
        const double stored = key_value(s->type, select_rank(s, n, r, first, counts));
        out[i] = s->slope * stored + s->intercept;
    }
    free(first);
    return 0;
}

/* ---- windowing into the core's types ------------------------------------------------------- */

int vio_auto_window(const vio_source *s, double *lo, double *hi, bool *from_range, char *err,
                    size_t errlen)
{
    const double pct[2] = {VIO_AUTO_PCT_LO, VIO_AUTO_PCT_HI};
    double v[2];
    if (vio_percentiles(s, pct, 2, v, err, errlen) != 0)
        return -1;
    *from_range = !(v[1] > v[0]);
    if (*from_range)
        vio_source_range(s, &v[0], &v[1]);
    *lo = v[0];
    *hi = v[1];
    return 0;
}

/* The window mapping of volume_io.h for one physical value. */
static inline double window_map(double v, double lo, double range, double m)
{
    if (!(range > 0.0))
        return 0.0;
    double t = floor((v - lo) * m / range + 0.5); /* round half up */
    return t < 0.0 ? 0.0 : (t > m ? m : t);
}

int vio_to_core(const vio_source *s, const vio_window *w, vio_volume *out, char *err,
                size_t errlen)
{
    memset(out, 0, sizeof *out);
    for (int a = 0; a < 3; a++) {
        if (s->dims[a] == 0 || s->dims[a] > QVR_MAX_DIM) {
            err_set(err, errlen, "volume: dims %llu,%llu,%llu: each must be 1..%d",
                    (unsigned long long)s->dims[0], (unsigned long long)s->dims[1],
                    (unsigned long long)s->dims[2], QVR_MAX_DIM);
            return -1;
        }
        out->dims[a] = (uint32_t)s->dims[a];
        out->spacing[a] = s->spacing[a];
    }
    out->spacing_from_file = s->spacing_from_file;
    out->format = s->format;
    const size_t n = source_count(s);
    const bool identity = s->slope == 1.0 && s->intercept == 0.0;
    const bool want_window = w && (w->enabled || w->percentile);
    const bool narrow = s->type == VIO_S_U8 || s->type == VIO_S_U16;
    out->type = s->type == VIO_S_U8 ? QVR_VOXEL_U8 : QVR_VOXEL_U16;
    const size_t ob = out->type == QVR_VOXEL_U8 ? 1 : 2;
    out->voxels = malloc(n * ob);
    if (!out->voxels) {
        err_set(err, errlen, "volume: out of memory for %zu voxels", n);
        return -1;
    }
    if (narrow && identity && !want_window) {
        memcpy(out->voxels, s->data, n * ob);
        return 0;
    }
    double lo, hi;
    bool from_range = false;
    if (w && w->enabled && w->automatic) {
        if (vio_auto_window(s, &lo, &hi, &from_range, err, errlen) != 0) {
            vio_free(out);
            return -1;
        }
    } else if (w && w->enabled) {
        lo = w->lo;
        hi = w->hi;
        if (!(isfinite(lo) && isfinite(hi) && hi > lo)) {
            err_set(err, errlen, "--window %g,%g: need LO < HI", lo, hi);
            vio_free(out);
            return -1;
        }
    } else if (w && w->percentile) {
        const double pct[2] = {w->pct_lo, w->pct_hi};
        double v[2];
        if (vio_percentiles(s, pct, 2, v, err, errlen) != 0) {
            vio_free(out);
            return -1;
        }
        lo = v[0];
        hi = v[1];
        if (!(hi > lo)) {
            err_set(err, errlen, "--window-pct %g,%g: both percentiles are %g (an empty window); "
                    "widen P1,P2 or give --window LO,HI", w->pct_lo, w->pct_hi, lo);
            vio_free(out);
            return -1;
        }
    } else {
        vio_source_range(s, &lo, &hi);
    }
    const double m = out->type == QVR_VOXEL_U8 ? 255.0 : 65535.0, range = hi - lo;
    if (vio_sample_bytes(s->type) <= 2 && !is_float_type(s->type)) {
        /* 8/16-bit stored values: map each possible value once */
        uint16_t *lut = malloc(65536 * sizeof *lut);
        if (!lut) {
            err_set(err, errlen, "volume: out of memory");
            vio_free(out);
            return -1;
        }
        const double base = s->type == VIO_S_I8 ? -128.0 : (s->type == VIO_S_I16 ? -32768.0 : 0.0);
        const unsigned nk = s->type == VIO_S_U8 || s->type == VIO_S_I8 ? 256 : 65536;
        for (unsigned k = 0; k < nk; k++)
            lut[k] = (uint16_t)window_map(s->slope * (base + k) + s->intercept, lo, range, m);
        for (size_t i = 0; i < n; i++) {
            const uint16_t q = lut[sample_key(s, i)];
            if (ob == 1)
                ((uint8_t *)out->voxels)[i] = (uint8_t)q;
            else
                ((uint16_t *)out->voxels)[i] = q;
        }
        free(lut);
    } else {
        for (size_t i = 0; i < n; i++)
            ((uint16_t *)out->voxels)[i] =
                (uint16_t)window_map(vio_source_value(s, i), lo, range, m);
    }
    out->windowed = true;
    out->window_lo = lo;
    out->window_hi = hi;
    return 0;
}

int vio_window_inplace(vio_volume *v, const vio_window *w, char *err, size_t errlen)
{
    if (!w || (!w->enabled && !w->percentile))
        return 0;
    vio_source s;
    memset(&s, 0, sizeof s);
    s.data = v->voxels;
    s.type = v->type == QVR_VOXEL_U8 ? VIO_S_U8 : VIO_S_U16;
    for (int a = 0; a < 3; a++)
        s.dims[a] = v->dims[a];
    s.slope = 1.0;
    vio_volume mapped;
    if (vio_to_core(&s, w, &mapped, err, errlen) != 0)
        return -1;
    free(v->voxels);
    v->voxels = mapped.voxels;
    v->windowed = true;
    v->window_lo = mapped.window_lo;
    v->window_hi = mapped.window_hi;
    return 0;
}

int vio_load(const char *path, const vio_load_opts *o, vio_volume *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    vio_source s;
    char axes[sizeof out->axes];
    if (vio_open(path, o, &s, err, errlen) != 0)
        return -1;
    if (vio_orient(&s, axes, sizeof axes, err, errlen) != 0 ||
        vio_to_core(&s, &o->window, out, err, errlen) != 0) {
        vio_source_free(&s);
        return -1;
    }
    vio_source_free(&s);
    memcpy(out->axes, axes, sizeof axes);
    return 0;
}

/* ---- the former entry points, kept until the CLI calls vio_load ---------------------------- */

int vio_load_raw(const char *path, const vio_raw_params *p, const vio_window *w, vio_volume *out,
                 char *err, size_t errlen)
{
    vio_load_opts o;
    memset(&o, 0, sizeof o);
    o.format = VIO_FMT_RAW;
    o.have_raw = true;
    o.raw = *p;
    if (w)
        o.window = *w;
    return vio_load(path, &o, out, err, errlen);
}

int vio_load_nrrd(const char *path, const vio_window *w, vio_volume *out, char *err,
                  size_t errlen)
{
    vio_load_opts o;
    memset(&o, 0, sizeof o);
    o.format = VIO_FMT_NRRD;
    if (w)
        o.window = *w;
    return vio_load(path, &o, out, err, errlen);
}
