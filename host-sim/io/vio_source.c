/*
 * vio_source.c - what every format reader shares: sample sizes and names, the physical value of
 * a sample, the dims check before allocation, the voxel checksum and freeing (vio_source.h).
 */
#include "io/vio_source.h"

#include "common/err_line.h"

_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "vio_source_fnv1a assumes a little-endian host");

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <sys/stat.h>

#include "qvr.h"

size_t vio_sample_bytes(vio_sample_type t)
{
    switch (t) {
    case VIO_S_U8: case VIO_S_I8: return 1;
    case VIO_S_U16: case VIO_S_I16: return 2;
    case VIO_S_U32: case VIO_S_I32: case VIO_S_F32: return 4;
    case VIO_S_U64: case VIO_S_I64: case VIO_S_F64: return 8;
    }
    return 0;
}

const char *vio_sample_name(vio_sample_type t)
{
    static const char *const names[] = {"u8", "i8", "u16", "i16", "u32", "i32", "u64", "i64",
                                        "f32", "f64"};
    return (unsigned)t < sizeof names / sizeof names[0] ? names[t] : "?";
}

const char *vio_format_name(vio_format f)
{
    static const char *const names[VIO_FMT_COUNT] = {
        "auto", "raw", "NRRD", "NIfTI", "MetaImage", "VTK legacy", "DICOM", "VolPack den",
        "InVesalius"};
    return (unsigned)f < VIO_FMT_COUNT ? names[f] : "?";
}

double vio_source_value(const vio_source *s, size_t i)
{
    const void *p = s->data;
    double v = 0.0;
    switch (s->type) {
    case VIO_S_U8: v = ((const uint8_t *)p)[i]; break;
    case VIO_S_I8: v = ((const int8_t *)p)[i]; break;
    case VIO_S_U16: v = ((const uint16_t *)p)[i]; break;
    case VIO_S_I16: v = ((const int16_t *)p)[i]; break;
    case VIO_S_U32: v = ((const uint32_t *)p)[i]; break;
    case VIO_S_I32: v = ((const int32_t *)p)[i]; break;
    case VIO_S_U64: v = (double)((const uint64_t *)p)[i]; break;
    case VIO_S_I64: v = (double)((const int64_t *)p)[i]; break;
    case VIO_S_F32: v = ((const float *)p)[i]; break;
    case VIO_S_F64: v = ((const double *)p)[i]; break;
    }
    return s->slope * v + s->intercept;
}

int vio_check_dims(const char *what, const uint64_t d[3], vio_sample_type t, size_t *count,
                   char *err, size_t errlen)
{
    const unsigned long long a = d[0], b = d[1], c = d[2];
    if (a == 0 || b == 0 || c == 0) {
        err_set(err, errlen, "%s: dims %llu,%llu,%llu: a dimension is 0 (each must be 1..%d)",
                what, a, b, c, QVR_MAX_DIM);
        return -1;
    }
    uint64_t n, bytes;
    if (__builtin_mul_overflow(d[0], d[1], &n) || __builtin_mul_overflow(n, d[2], &n) ||
        __builtin_mul_overflow(n, (uint64_t)vio_sample_bytes(t), &bytes)) {
        err_set(err, errlen, "%s: dims %llu,%llu,%llu: the byte count overflows 64 bits", what,
                a, b, c);
        return -1;
    }
    for (int i = 0; i < 3; i++) {
        if (d[i] > QVR_MAX_DIM) {
            err_set(err, errlen, "%s: dims %llu,%llu,%llu: %llu exceeds the core's maximum of %d "
                    "per axis", what, a, b, c, (unsigned long long)d[i], QVR_MAX_DIM);
            return -1;
        }
    }
    if (bytes > VIO_MAX_BYTES || bytes > SIZE_MAX) {
        err_set(err, errlen, "%s: dims %llu,%llu,%llu of %s claim %llu bytes, more than the "
                "limit of %llu (8 GiB)", what, a, b, c, vio_sample_name(t),
                (unsigned long long)bytes, (unsigned long long)VIO_MAX_BYTES);
        return -1;
    }
    *count = (size_t)n;
    return 0;
}

uint64_t vio_source_fnv1a(const vio_source *s)
{
    const size_t n = (size_t)(s->dims[0] * s->dims[1] * s->dims[2]);
    const size_t w = vio_sample_bytes(s->type);
    const uint8_t *p = s->data;
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) {
        uint64_t v = 0;
        memcpy(&v, p + i * w, w); /* host order: little-endian on every host qvr builds on */
        for (size_t b = 0; b < w; b++) {
            h ^= (uint8_t)(v >> (8 * b));
            h *= 0x100000001b3ull;
        }
    }
    return h;
}

FILE *vio_open_regular(const char *path, unsigned long long *size, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        err_set(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        err_set(err, errlen, "%s: not a regular file", path);
        fclose(f);
        return NULL;
    }
    *size = (unsigned long long)st.st_size;
    return f;
}

void vio_swap_bytes(uint8_t *p, size_t n, size_t w)
{
    if (w == 1)
        return;
    for (size_t i = 0; i < n; i++, p += w)
        for (size_t a = 0, b = w - 1; a < b; a++, b--) {
            uint8_t t = p[a];
            p[a] = p[b];
            p[b] = t;
        }
}

int vio_read_header_line(FILE *f, char *buf, size_t cap)
{
    size_t n = 0;
    int c;
    while ((c = getc(f)) != EOF && c != '\n') {
        if (n + 1 >= cap || c == '\0')
            return -1;
        buf[n++] = (char)c;
    }
    if (c == EOF && n == 0)
        return 0;
    while (n > 0 && (buf[n - 1] == '\r' || buf[n - 1] == ' ' || buf[n - 1] == '\t'))
        n--;
    buf[n] = '\0';
    for (size_t i = 0; i < n; i++)
        if (((unsigned char)buf[i] < 0x20 && buf[i] != '\t') || buf[i] == 0x7f)
            buf[i] = '?';
    return 1;
}

void vio_source_free(vio_source *s)
{
    if (s) {
        free(s->data);
        memset(s, 0, sizeof *s);
    }
}
