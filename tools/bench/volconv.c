/*
 * volconv.c - makes the bench's u8 raw volumes (x fastest, no header), so that qvr, VTK and
 * VolPack all read the very same voxels.
 *
 *   volconv ml N OUT.raw               Marschner-Lobb signal, N^3 on [-1,1]^3 (fM 6, alpha 0.25),
 *                                      u8 = round(255 rho): qvr's ml41/ml128 demo definition
 *   volconv embed N K OUT.raw          a K^3 Marschner-Lobb in the centre of an empty N^3 volume
 *                                      (the scaling run: same visible content, growing volume)
 *   volconv den IN.den OUT.raw         VolPack's brainsmall.den: 62-byte header, 128x128x84 u8
 *   volconv i16 IN NX NY NZ LO HI OUT.raw
 *                                      headerless int16 LE (x fastest), window [LO,HI] -> 0..255
 *   volconv nifti IN.nii[.gz] OUT.raw  NIfTI-1 u8/i16/u16/f32 (window data min..max unless u8);
 *                                      prints "dims NX NY NZ" and "spacing SX SY SZ" on stdout
 * Exit status 2 with one line on stderr for bad input; output written to a temp name and renamed.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static int fail(const char *msg, const char *what)
{
    fprintf(stderr, "volconv: %s%s%s\n", msg, what ? ": " : "", what ? what : "");
    return 2;
}

static int write_raw(const char *path, const uint8_t *v, size_t n)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f || fwrite(v, 1, n, f) != n || fclose(f) != 0 || rename(tmp, path) != 0) {
        remove(tmp);
        return fail("cannot write", path);
    }
    return 0;
}

static uint8_t quantise(double x) /* x in [0,1] -> round(255 x) */
{
    if (x <= 0)
        return 0;
    if (x >= 1)
        return 255;
    return (uint8_t)floor(255.0 * x + 0.5);
}

static double marschner_lobb(double x, double y, double z)
{
    const double fm = 6.0, alpha = 0.25;
    double r = sqrt(x * x + y * y);
    double pr = cos(2.0 * M_PI * fm * cos(M_PI * r / 2.0));
    return (1.0 - sin(M_PI * z / 2.0) + alpha * (1.0 + pr)) / (2.0 * (1.0 + alpha));
}

/* Writes an N^3 volume, zero except a K^3 Marschner-Lobb block starting at voxel (N-K)/2. */
static int make_ml(long n, long k, const char *out)
{
    if (n < 2 || n > 1024 || k < 2 || k > n)
        return fail("sizes must satisfy 2 <= K <= N <= 1024", NULL);
    size_t total = (size_t)n * n * n;
    uint8_t *v = calloc(total, 1);
    if (!v)
        return fail("out of memory", NULL);
    long o = (n - k) / 2;
    for (long kz = 0; kz < k; kz++)
        for (long ky = 0; ky < k; ky++)
            for (long kx = 0; kx < k; kx++) {
                double x = -1.0 + 2.0 * kx / (k - 1), y = -1.0 + 2.0 * ky / (k - 1),
                       z = -1.0 + 2.0 * kz / (k - 1);
                v[(size_t)(kx + o) + (size_t)n * ((size_t)(ky + o) + (size_t)n * (size_t)(kz + o))] =
                    quantise(marschner_lobb(x, y, z));
            }
    int rc = write_raw(out, v, total);
    free(v);
    return rc;
}

static uint8_t *read_all(const char *path, size_t *len)
{
    gzFile g = gzopen(path, "rb"); /* reads plain files too */
    if (!g)
        return NULL;
    size_t cap = 1 << 20, n = 0;
    uint8_t *buf = malloc(cap);
    for (;;) {
        if (!buf)
            break;
        if (n == cap) {
            uint8_t *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb, cap *= 2;
        }
        int got = gzread(g, buf + n, (unsigned)(cap - n));
        if (got < 0) {
            free(buf);
            buf = NULL;
            break;
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    gzclose(g);
    *len = n;
    return buf;
}

static int conv_den(const char *in, const char *out)
{
    const size_t header = 62, n = 128u * 128u * 84u;
    size_t len = 0;
    uint8_t *d = read_all(in, &len);
    if (!d)
        return fail("cannot read", in);
    if (len != header + n) {
        free(d);
        return fail("not a brainsmall.den (expected 62 + 128*128*84 bytes)", in);
    }
    int rc = write_raw(out, d + header, n);
    free(d);
    return rc;
}

static int window_i16(const uint8_t *src, size_t n, double lo, double hi, uint8_t *dst)
{
    for (size_t i = 0; i < n; i++) {
        int16_t s = (int16_t)(uint16_t)(src[2 * i] | (src[2 * i + 1] << 8));
        dst[i] = quantise((s - lo) / (hi - lo));
    }
    return 0;
}

static int conv_i16(int argc, char **argv)
{
    long nx = atol(argv[3]), ny = atol(argv[4]), nz = atol(argv[5]);
    double lo = atof(argv[6]), hi = atof(argv[7]);
    if (nx < 1 || ny < 1 || nz < 1 || nx > 2048 || ny > 2048 || nz > 2048 || !(hi > lo))
        return fail("dims must be 1..2048 and HI > LO", NULL);
    (void)argc;
    size_t n = (size_t)nx * ny * nz, len = 0;
    uint8_t *d = read_all(argv[2], &len);
    if (!d)
        return fail("cannot read", argv[2]);
    if (len != 2 * n) {
        free(d);
        return fail("size is not NX*NY*NZ*2 bytes", argv[2]);
    }
    uint8_t *v = malloc(n);
    if (!v) {
        free(d);
        return fail("out of memory", NULL);
    }
    window_i16(d, n, lo, hi, v);
    int rc = write_raw(argv[8], v, n);
    free(v);
    free(d);
    return rc;
}

static int16_t rd16(const uint8_t *p) { return (int16_t)(uint16_t)(p[0] | (p[1] << 8)); }
static int32_t rd32(const uint8_t *p)
{
    return (int32_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24));
}
static float rdf(const uint8_t *p)
{
    int32_t i = rd32(p);
    float f;
    memcpy(&f, &i, sizeof f);
    return f;
}

static int conv_nifti(const char *in, const char *out)
{
    size_t len = 0;
    uint8_t *d = read_all(in, &len);
    if (!d)
        return fail("cannot read", in);
    int rc = 2;
    if (len < 352 || rd32(d) != 348) {
        fail("not a little-endian NIfTI-1 file", in);
        goto done;
    }
    int ndim = rd16(d + 40);
    long nx = rd16(d + 42), ny = rd16(d + 44), nz = ndim >= 3 ? rd16(d + 46) : 1;
    int dtype = rd16(d + 70);
    double sx = rdf(d + 80), sy = rdf(d + 84), sz = rdf(d + 88);
    size_t off = (size_t)rdf(d + 108);
    if (ndim < 3 || nx < 1 || ny < 1 || nz < 1 || nx > 2048 || ny > 2048 || nz > 2048 ||
        (ndim > 3 && rd16(d + 48) > 1)) {
        fail("NIfTI dims must be one 3D volume of 1..2048 per axis", in);
        goto done;
    }
    if (!(sx > 0) || !(sy > 0) || !(sz > 0))
        sx = sy = sz = 1.0;
    size_t n = (size_t)nx * ny * nz;
    size_t bpv = dtype == 2 ? 1 : dtype == 4 || dtype == 512 ? 2 : dtype == 16 ? 4 : 0;
    if (!bpv) {
        fail("NIfTI datatype not supported (u8, i16, u16, f32)", in);
        goto done;
    }
    if (off < 352 || off > len || len - off < n * bpv) {
        fail("NIfTI file truncated", in);
        goto done;
    }
    uint8_t *v = malloc(n);
    if (!v) {
        fail("out of memory", NULL);
        goto done;
    }
    const uint8_t *p = d + off;
    if (dtype == 2) {
        memcpy(v, p, n);
    } else {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < n; i++) {
            double x = dtype == 4 ? rd16(p + 2 * i) : dtype == 512 ? (uint16_t)rd16(p + 2 * i) : rdf(p + 4 * i);
            if (x < lo) lo = x;
            if (x > hi) hi = x;
        }
        if (!(hi > lo))
            hi = lo + 1;
        for (size_t i = 0; i < n; i++) {
            double x = dtype == 4 ? rd16(p + 2 * i) : dtype == 512 ? (uint16_t)rd16(p + 2 * i) : rdf(p + 4 * i);
            v[i] = quantise((x - lo) / (hi - lo));
        }
    }
    rc = write_raw(out, v, n);
    free(v);
    if (rc == 0) {
        printf("dims %ld %ld %ld\n", nx, ny, nz);
        printf("spacing %.9g %.9g %.9g\n", sx, sy, sz);
    }
done:
    free(d);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc == 4 && !strcmp(argv[1], "ml"))
        return make_ml(atol(argv[2]), atol(argv[2]), argv[3]);
    if (argc == 5 && !strcmp(argv[1], "embed"))
        return make_ml(atol(argv[2]), atol(argv[3]), argv[4]);
    if (argc == 4 && !strcmp(argv[1], "den"))
        return conv_den(argv[2], argv[3]);
    if (argc == 9 && !strcmp(argv[1], "i16"))
        return conv_i16(argc, argv);
    if (argc == 4 && !strcmp(argv[1], "nifti"))
        return conv_nifti(argv[2], argv[3]);
    fprintf(stderr, "usage: volconv ml N OUT | embed N K OUT | den IN OUT | i16 IN NX NY NZ LO HI OUT | nifti IN OUT\n");
    return 2;
}
