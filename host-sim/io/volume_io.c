/*
 * volume_io.c - raw and NRRD volume loading and windowing (see volume_io.h for the mapping).
 */
#include "io/volume_io.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <teem/nrrd.h>

static void set_err(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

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

/*
 * Checks dims: none 0, the voxel count (times bytes per voxel) does not overflow size_t, each at
 * most QVR_MAX_DIM. On success *count is the voxel count.
 */
static int check_dims(const char *what, const uint64_t d[3], size_t bytes_per_voxel,
                      size_t *count, char *err, size_t errlen)
{
    unsigned long long a = d[0], b = d[1], c = d[2];
    if (a == 0 || b == 0 || c == 0) {
        set_err(err, errlen, "%s: dims %llu,%llu,%llu: a dimension is 0", what, a, b, c);
        return -1;
    }
    size_t n;
    if (a > SIZE_MAX || b > SIZE_MAX || c > SIZE_MAX ||
        __builtin_mul_overflow((size_t)a, (size_t)b, &n) ||
        __builtin_mul_overflow(n, (size_t)c, &n) ||
        __builtin_mul_overflow(n, bytes_per_voxel, &(size_t){0})) {
        set_err(err, errlen, "%s: dims %llu,%llu,%llu: the voxel count overflows", what, a, b, c);
        return -1;
    }
    for (int i = 0; i < 3; i++) {
        if (d[i] > QVR_MAX_DIM) {
            set_err(err, errlen, "%s: dims %llu,%llu,%llu: %llu exceeds the core's maximum of %d "
                    "per axis", what, a, b, c, (unsigned long long)d[i], QVR_MAX_DIM);
            return -1;
        }
    }
    *count = n;
    return 0;
}

/* Value getters for the window pass: the voxel i of a native array, as double. */
static double get_u8(const void *p, size_t i) { return ((const uint8_t *)p)[i]; }
static double get_u16(const void *p, size_t i) { return ((const uint16_t *)p)[i]; }
static double get_i16(const void *p, size_t i) { return ((const int16_t *)p)[i]; }
static double get_f32(const void *p, size_t i) { return ((const float *)p)[i]; }

/*
 * Maps n values (read through get) to 0..max_out (255: u8 dst, 65535: u16 dst) with the window
 * w, or the data's min..max when w is not enabled. dst may be src when both have the same type
 * (each voxel is read before it is written). is_float: reject NaN and infinities.
 */
static int window_values(const char *what, const void *src, double (*get)(const void *, size_t),
                         bool is_float, size_t n, const vio_window *w, uint32_t max_out,
                         void *dst, double *lo_out, double *hi_out, char *err, size_t errlen)
{
    double lo, hi;
    if (is_float) {
        for (size_t i = 0; i < n; i++) {
            if (!isfinite(get(src, i))) {
                set_err(err, errlen, "%s: voxel %zu is not a finite number", what, i);
                return -1;
            }
        }
    }
    if (w && w->enabled) {
        lo = w->lo;
        hi = w->hi;
        if (!(isfinite(lo) && isfinite(hi) && hi > lo)) {
            set_err(err, errlen, "%s: window %g,%g: need LO < HI", what, lo, hi);
            return -1;
        }
    } else {
        lo = INFINITY;
        hi = -INFINITY;
        for (size_t i = 0; i < n; i++) {
            double v = get(src, i);
            if (v < lo) lo = v;
            if (v > hi) hi = v;
        }
    }
    const double range = hi - lo;
    const double m = (double)max_out;
    for (size_t i = 0; i < n; i++) {
        double q = 0.0;
        if (range > 0.0) {
            double t = floor((get(src, i) - lo) * m / range + 0.5); /* round half up */
            q = t < 0.0 ? 0.0 : (t > m ? m : t);
        }
        if (max_out == 255)
            ((uint8_t *)dst)[i] = (uint8_t)q;
        else
            ((uint16_t *)dst)[i] = (uint16_t)q;
    }
    *lo_out = lo;
    *hi_out = hi;
    return 0;
}

int vio_window_inplace(vio_volume *v, const vio_window *w, char *err, size_t errlen)
{
    if (!w || !w->enabled)
        return 0;
    size_t n = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    bool u8 = v->type == QVR_VOXEL_U8;
    if (window_values("--window", v->voxels, u8 ? get_u8 : get_u16, false, n, w,
                      u8 ? 255u : 65535u, v->voxels, &v->window_lo, &v->window_hi, err,
                      errlen) != 0)
        return -1;
    v->windowed = true;
    return 0;
}

int vio_load_raw(const char *path, const vio_raw_params *p, const vio_window *w, vio_volume *out,
                 char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    const size_t bpv = vio_type_bytes(p->type);
    size_t n;
    if (bpv == 0) {
        set_err(err, errlen, "%s: unknown raw type", path);
        return -1;
    }
    if (check_dims(path, p->dims, bpv, &n, err, errlen) != 0)
        return -1;
    const size_t nbytes = n * bpv;

    FILE *f = fopen(path, "rb");
    if (!f) {
        set_err(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        set_err(err, errlen, "%s: not a regular file", path);
        fclose(f);
        return -1;
    }
    const unsigned long long fsize = (unsigned long long)st.st_size;
    const unsigned long long off = p->offset;
    if (off > fsize || fsize - off != (unsigned long long)nbytes) {
        set_err(err, errlen, "%s: %s: dims %llu,%llu,%llu of %s need %zu bytes after offset %llu, "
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
        set_err(err, errlen, "%s: out of memory for %zu bytes of voxels", path, nbytes);
        fclose(f);
        return -1;
    }
    if (fseeko(f, (off_t)off, SEEK_SET) != 0 || fread(buf, 1, nbytes, f) != nbytes) {
        set_err(err, errlen, "%s: read error%s%s", path, ferror(f) ? ": " : " (short read)",
                ferror(f) ? strerror(errno) : "");
        free(buf);
        fclose(f);
        return -1;
    }
    fclose(f);

    /* Decode to native byte order in place: each voxel's bytes are rewritten where they were. */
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

    out->dims[0] = (uint32_t)p->dims[0];
    out->dims[1] = (uint32_t)p->dims[1];
    out->dims[2] = (uint32_t)p->dims[2];
    out->spacing[0] = out->spacing[1] = out->spacing[2] = 1.0;

    if (p->type == VIO_U8 || p->type == VIO_U16LE || p->type == VIO_U16BE) {
        out->voxels = buf;
        out->type = p->type == VIO_U8 ? QVR_VOXEL_U8 : QVR_VOXEL_U16;
        if (vio_window_inplace(out, w, err, errlen) != 0) {
            vio_free(out);
            return -1;
        }
        return 0;
    }
    uint16_t *dst = malloc(n * sizeof *dst);
    if (!dst) {
        set_err(err, errlen, "%s: out of memory for %zu voxels", path, n);
        free(buf);
        return -1;
    }
    bool is_f32 = p->type == VIO_F32LE;
    if (window_values(path, buf, is_f32 ? get_f32 : get_i16, is_f32, n, w, 65535u, dst,
                      &out->window_lo, &out->window_hi, err, errlen) != 0) {
        free(buf);
        free(dst);
        return -1;
    }
    free(buf);
    out->voxels = dst;
    out->type = QVR_VOXEL_U16;
    out->windowed = true;
    return 0;
}

/* Teem's biff message, made one line: "[nrrd] a:\n[nrrd] b:\n" -> "a: b". */
static void teem_error(const char *path, char *err, size_t errlen)
{
    char *msg = biffGetDone(NRRD);
    if (!msg) {
        set_err(err, errlen, "%s: NRRD read failed", path);
        return;
    }
    /* Strip "[nrrd] " prefixes and join lines with "; ". */
    char joined[1024];
    size_t j = 0;
    for (char *line = strtok(msg, "\n"); line && j + 4 < sizeof joined; line = strtok(NULL, "\n")) {
        if (strncmp(line, "[nrrd] ", 7) == 0)
            line += 7;
        if (*line == '\0')
            continue;
        if (j > 0) {
            joined[j++] = ';';
            joined[j++] = ' ';
        }
        for (; *line && j + 1 < sizeof joined; line++)
            joined[j++] = (*line >= 0 && *line < 0x20) || *line == 0x7f ? ' ' : *line;
    }
    joined[j] = '\0';
    set_err(err, errlen, "%s: NRRD error: %s", path, joined);
    free(msg);
}

int vio_load_nrrd(const char *path, const vio_window *w, vio_volume *out, char *err,
                  size_t errlen)
{
    memset(out, 0, sizeof *out);
    Nrrd *nin = nrrdNew();
    if (!nin) {
        set_err(err, errlen, "%s: out of memory", path);
        return -1;
    }
    int rc = -1;
    /* Header first (Teem's skipData), so that oversized or inconsistent dims are reported
     * before Teem tries to allocate the data. */
    NrrdIoState *nio = nrrdIoStateNew();
    if (!nio) {
        set_err(err, errlen, "%s: out of memory", path);
        goto done;
    }
    nio->skipData = AIR_TRUE;
    int hdr_rc = nrrdLoad(nin, path, nio);
    nrrdIoStateNix(nio);
    if (hdr_rc != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    if (nin->dim >= 1 && nin->dim <= 3 && nin->type > nrrdTypeUnknown && nin->type < nrrdTypeLast &&
        nin->type != nrrdTypeBlock) {
        uint64_t hd[3] = {1, 1, 1};
        size_t hn;
        for (unsigned a = 0; a < nin->dim; a++)
            hd[a] = nin->axis[a].size;
        if (check_dims(path, hd, nrrdTypeSize[nin->type], &hn, err, errlen) != 0)
            goto done;
    }
    nrrdEmpty(nin);
    if (nrrdLoad(nin, path, NULL) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    if (nin->dim < 1 || nin->dim > 3) {
        set_err(err, errlen, "%s: NRRD has %u axes; need a scalar volume of 1 to 3 axes", path,
                nin->dim);
        goto done;
    }
    if (nin->type == nrrdTypeBlock || nin->type <= nrrdTypeUnknown || nin->type >= nrrdTypeLast) {
        set_err(err, errlen, "%s: NRRD type %s is not a scalar number type", path,
                airEnumStr(nrrdType, nin->type));
        goto done;
    }
    uint64_t d[3] = {1, 1, 1};
    for (unsigned a = 0; a < nin->dim; a++)
        d[a] = nin->axis[a].size;
    size_t n;
    if (check_dims(path, d, nrrdTypeSize[nin->type], &n, err, errlen) != 0)
        goto done;
    if (!nin->data) {
        set_err(err, errlen, "%s: NRRD has no data", path);
        goto done;
    }
    for (int a = 0; a < 3; a++) {
        out->dims[a] = (uint32_t)d[a];
        out->spacing[a] = 1.0;
    }
    for (unsigned a = 0; a < nin->dim; a++) {
        double sp = NAN, vec[NRRD_SPACE_DIM_MAX];
        int status = nrrdSpacingCalculate(nin, a, &sp, vec);
        /* A negative spacing flips the axis in NRRD; qvr's world space is centred and has no
         * orientation, so only the length is used. */
        if ((status == nrrdSpacingStatusScalarNoSpace || status == nrrdSpacingStatusScalarWithSpace ||
             status == nrrdSpacingStatusDirection) && isfinite(sp) && sp != 0.0) {
            out->spacing[a] = fabs(sp);
            out->spacing_from_file = true;
        }
    }
    if (nin->type == nrrdTypeUChar || nin->type == nrrdTypeUShort) {
        size_t bytes = n * nrrdTypeSize[nin->type];
        out->voxels = malloc(bytes);
        if (!out->voxels) {
            set_err(err, errlen, "%s: out of memory for %zu bytes of voxels", path, bytes);
            goto done;
        }
        memcpy(out->voxels, nin->data, bytes);
        out->type = nin->type == nrrdTypeUChar ? QVR_VOXEL_U8 : QVR_VOXEL_U16;
        if (vio_window_inplace(out, w, err, errlen) != 0) {
            vio_free(out);
            goto done;
        }
        rc = 0;
        goto done;
    }
    uint16_t *dst = malloc(n * sizeof *dst);
    if (!dst) {
        set_err(err, errlen, "%s: out of memory for %zu voxels", path, n);
        goto done;
    }
    bool is_float = nin->type == nrrdTypeFloat || nin->type == nrrdTypeDouble;
    if (window_values(path, nin->data, nrrdDLookup[nin->type], is_float, n, w, 65535u, dst,
                      &out->window_lo, &out->window_hi, err, errlen) != 0) {
        free(dst);
        goto done;
    }
    out->voxels = dst;
    out->type = QVR_VOXEL_U16;
    out->windowed = true;
    rc = 0;
done:
    nrrdNuke(nin);
    return rc;
}

/* PLACEHOLDERS (replaced by the owner of io/volume_io.c before the session ends). */
int vio_open(const char *path, const vio_load_opts *o, vio_source *out, char *err, size_t errlen)
{
    (void)o; (void)out;
    set_err(err, errlen, "%s: vio_open is not written yet", path);
    return -1;
}
int vio_orient(vio_source *s, char *axes, size_t axeslen, char *err, size_t errlen)
{
    (void)s; (void)axes; (void)axeslen;
    set_err(err, errlen, "vio_orient is not written yet");
    return -1;
}
int vio_to_core(const vio_source *s, const vio_window *w, vio_volume *out, char *err,
                size_t errlen)
{
    (void)s; (void)w; (void)out;
    set_err(err, errlen, "vio_to_core is not written yet");
    return -1;
}
int vio_load(const char *path, const vio_load_opts *o, vio_volume *out, char *err, size_t errlen)
{
    (void)o; (void)out;
    set_err(err, errlen, "%s: vio_load is not written yet", path);
    return -1;
}
