/*
 * fuzz_common.c - the harnesses' shared helpers (fuzz_common.h).
 */
#include "fuzz_common.h"

#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "qvr.h"

static char g_dir[4096];

void fuzz_fail(const char *what, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "qvr-fuzz: CONTRACT: %s: ", what);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    abort();
}

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st; (void)flag;
    if (ftw->level == 0)
        return 0; /* keep the folder itself */
    return remove(path) == 0 || errno == ENOENT ? 0 : -1;
}

void fuzz_reset(void)
{
    /* FTW_DEPTH: children before their folder; FTW_PHYS: never follow a symlink out. */
    nftw(fuzz_dir(), remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

static void remove_dir_at_exit(void)
{
    if (g_dir[0]) {
        fuzz_reset();
        rmdir(g_dir);
    }
}

const char *fuzz_dir(void)
{
    if (!g_dir[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(g_dir, sizeof g_dir, "%s/qvr-fuzz-%ld-XXXXXX", tmp && *tmp ? tmp : "/tmp",
                 (long)getpid());
        if (!mkdtemp(g_dir)) {
            fprintf(stderr, "qvr-fuzz: cannot create %s: %s\n", g_dir, strerror(errno));
            exit(1);
        }
        atexit(remove_dir_at_exit);
    }
    return g_dir;
}

const char *fuzz_path(const char *name)
{
    static char path[4096 + 256];
    snprintf(path, sizeof path, "%s/%s", fuzz_dir(), name);
    return path;
}

const char *fuzz_write(const char *name, const uint8_t *data, size_t size)
{
    const char *path = fuzz_path(name);
    /* Create the folders of name (e.g. "series/slice1.dcm"). */
    for (char *p = strchr((char *)path + strlen(fuzz_dir()) + 1, '/'); p; p = strchr(p + 1, '/')) {
        *p = '\0';
        if (mkdir(path, 0700) != 0 && errno != EEXIST) {
            fprintf(stderr, "qvr-fuzz: cannot create %s: %s\n", path, strerror(errno));
            abort();
        }
        *p = '/';
    }
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        fprintf(stderr, "qvr-fuzz: cannot write %s: %s\n", path, strerror(errno));
        abort();
    }
    return path;
}

int fuzz_split(const uint8_t *data, size_t size, const uint8_t **head, size_t *head_size,
               const uint8_t **tail, size_t *tail_size)
{
    const size_t n = sizeof FUZZ_SEPARATOR - 1;
    const uint8_t *sep = size >= n ? memmem(data, size, FUZZ_SEPARATOR, n) : NULL;
    *head = data;
    if (!sep) {
        *head_size = size;
        *tail = data + size;
        *tail_size = 0;
        return 0;
    }
    *head_size = (size_t)(sep - data);
    *tail = sep + n;
    *tail_size = size - *head_size - n;
    return 1;
}

void fuzz_gzip(const uint8_t *in, size_t size, uint8_t **out, size_t *out_size)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    /* 15 + 16: a gzip wrapper (what .nii.gz and .inv3 files carry), not a zlib one. */
    if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        abort();
    size_t cap = deflateBound(&z, (uLong)size) + 64;
    uint8_t *buf = malloc(cap);
    if (!buf)
        abort();
    z.next_in = (Bytef *)in;
    z.avail_in = (uInt)size;
    z.next_out = buf;
    z.avail_out = (uInt)cap;
    if (deflate(&z, Z_FINISH) != Z_STREAM_END)
        abort();
    *out_size = cap - z.avail_out;
    *out = buf;
    deflateEnd(&z);
}

void fuzz_check_err(const char *what, int rc, const char *err, size_t errlen)
{
    if (rc != 0 && rc != -1)
        fuzz_fail(what, "returned %d, not 0 or -1", rc);
    if (rc == 0)
        return;
    const char *nul = memchr(err, '\0', errlen);
    if (!nul)
        fuzz_fail(what, "failed with an unterminated error message");
    if (nul == err)
        fuzz_fail(what, "failed with an empty error message");
    if (strpbrk(err, "\n\r"))
        fuzz_fail(what, "error message is not one line: \"%s\"", err);
}

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

void fuzz_check_volume(const char *what, int rc, vio_volume *v, const char *err, size_t errlen)
{
    fuzz_check_err(what, rc, err, errlen);
    if (rc != 0) {
        if (v->voxels)
            fuzz_fail(what, "failed but left voxels allocated");
        return;
    }
    if (!v->voxels)
        fuzz_fail(what, "succeeded without voxels");
    if (v->type != QVR_VOXEL_U8 && v->type != QVR_VOXEL_U16)
        fuzz_fail(what, "voxel type %d is not u8/u16", (int)v->type);
    size_t count = 1;
    for (int a = 0; a < 3; a++) {
        if (v->dims[a] < 1 || v->dims[a] > QVR_MAX_DIM)
            fuzz_fail(what, "dims[%d] = %u outside 1..%d", a, v->dims[a], QVR_MAX_DIM);
        if (!(v->spacing[a] > 0) || !isfinite(v->spacing[a]))
            fuzz_fail(what, "spacing[%d] = %g is not a positive finite number", a, v->spacing[a]);
        count *= v->dims[a];
    }
    size_t bytes = count * (v->type == QVR_VOXEL_U16 ? 2u : 1u);
    /* Read every byte: ASan reports a buffer shorter than the dims say. */
    const volatile uint8_t *p = v->voxels;
    uint8_t acc = 0;
    for (size_t i = 0; i < bytes; i++)
        acc ^= p[i];
    (void)acc;
    vio_free(v);
}

void fuzz_check_source(const char *what, int rc, vio_source *s, const char *err, size_t errlen)
{
    fuzz_check_err(what, rc, err, errlen);
    if (rc != 0) {
        if (s->data)
            fuzz_fail(what, "failed but left data allocated (the source must be zeroed)");
        return;
    }
    if (!s->data)
        fuzz_fail(what, "succeeded without data");
    if ((unsigned)s->type > VIO_S_F64)
        fuzz_fail(what, "sample type %d out of range", (int)s->type);
    if ((unsigned)s->format >= VIO_FMT_COUNT || s->format == VIO_FMT_AUTO)
        fuzz_fail(what, "format %d is not a reader's", (int)s->format);
    for (int a = 0; a < 3; a++) {
        if (s->dims[a] < 1 || s->dims[a] > QVR_MAX_DIM)
            fuzz_fail(what, "dims[%d] = %llu outside 1..%d", a, (unsigned long long)s->dims[a],
                      QVR_MAX_DIM);
        if (!(s->spacing[a] > 0) || !isfinite(s->spacing[a]))
            fuzz_fail(what, "spacing[%d] = %g is not a positive finite number", a, s->spacing[a]);
    }
    if (!isfinite(s->slope) || !isfinite(s->intercept))
        fuzz_fail(what, "slope %g / intercept %g not finite", s->slope, s->intercept);
    if (s->has_orientation) {
        for (int a = 0; a < 3; a++) {
            if (!finite3(s->direction[a]))
                fuzz_fail(what, "direction[%d] not finite", a);
            double n = sqrt(s->direction[a][0] * s->direction[a][0] +
                            s->direction[a][1] * s->direction[a][1] +
                            s->direction[a][2] * s->direction[a][2]);
            /* vio_source.h: unit vectors. 1e-3 leaves room for files that store directions
             * in single precision or to 6 decimals. */
            if (fabs(n - 1.0) > 1e-3)
                fuzz_fail(what, "direction[%d] has length %g, not 1", a, n);
        }
        if (!finite3(s->origin))
            fuzz_fail(what, "origin not finite");
    }
    if (!memchr(s->note, '\0', sizeof s->note))
        fuzz_fail(what, "note is not terminated");
    /* The checksum reads every sample: ASan reports a buffer shorter than dims x type. */
    (void)vio_source_fnv1a(s);

    /* What --volume does next: orientation, then the core's types. */
    char axes[48], err2[512];
    memset(err2, 0x7f, sizeof err2);
    int rc2 = vio_orient(s, axes, sizeof axes, err2, sizeof err2);
    fuzz_check_err("vio_orient", rc2, err2, sizeof err2);
    if (rc2 == 0) {
        if (!memchr(axes, '\0', sizeof axes))
            fuzz_fail("vio_orient", "axes statement not terminated");
        vio_window w;
        memset(&w, 0, sizeof w);
        vio_volume v;
        memset(&v, 0, sizeof v);
        memset(err2, 0x7f, sizeof err2);
        rc2 = vio_to_core(s, &w, &v, err2, sizeof err2);
        fuzz_check_volume("vio_to_core", rc2, &v, err2, sizeof err2);
    }
    vio_source_free(s);
}

void fuzz_run_reader(const char *what, fuzz_reader_fn reader, const char *path)
{
    char file[4096 + 256];
    snprintf(file, sizeof file, "%s", path); /* path may be fuzz_path()'s static buffer */
    vio_source s;
    memset(&s, 0, sizeof s);
    char err[512];
    memset(err, 0x7f, sizeof err); /* an unterminated message shows as no NUL */
    int rc = reader(file, &s, err, sizeof err);
    fuzz_check_source(what, rc, &s, err, sizeof err);
}
