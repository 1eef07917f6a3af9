/*
 * volume_write.c - raw, NRRD (Teem) and C-source output of a core-ready volume, each through a
 * temporary file in the destination's folder and a rename (volume_write.h).
 */
#include "io/volume_write.h"

#include "common/err_line.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <teem/nrrd.h>

#define BAD(...) do { err_set(err, errlen, __VA_ARGS__); return -1; } while (0)

static size_t voxel_count(const vio_volume *v)
{
    return (size_t)v->dims[0] * v->dims[1] * v->dims[2];
}

static uint32_t voxel_at(const vio_volume *v, size_t idx)
{
    return v->type == QVR_VOXEL_U8 ? ((const uint8_t *)v->voxels)[idx]
                                   : ((const uint16_t *)v->voxels)[idx];
}

static bool ends_with(const char *s, const char *suffix);
static int dir_of(const char *path, char *dir, size_t len);

/* True if the file so describes is one of the data files of the detached NRRD header in (read with Teem,
 * header only), so that converting x.nhdr into x.raw does not replace the data it reads. */
static bool is_nrrd_data_file_of(const struct stat *so, const char *in)
{
    if (!ends_with(in, ".nhdr"))
        return false;
    Nrrd *n = nrrdNew();
    NrrdIoState *nio = nrrdIoStateNew();
    bool same = false;
    char dir[4096];
    if (n && nio && dir_of(in, dir, sizeof dir) == 0) {
        nio->skipData = AIR_TRUE;
        if (nrrdLoad(n, in, nio) == 0) {
            for (unsigned k = 0; k < nio->dataFNArr->len && !same; k++) {
                const char *fn = nio->dataFN[k];
                char full[8300];
                snprintf(full, sizeof full, "%s/%s", fn[0] == '/' ? "" : dir, fn);
                struct stat sd;
                same = stat(full, &sd) == 0 && sd.st_dev == so->st_dev && sd.st_ino == so->st_ino;
            }
        } else {
            free(biffGetDone(NRRD)); /* the loader reports a bad header; not our concern here */
        }
    }
    if (nio)
        nrrdIoStateNix(nio);
    if (n)
        nrrdNuke(n);
    return same;
}

int vio_check_output(const char *out, const char *in, char *err, size_t errlen)
{
    if (!strcmp(out, "-"))
        BAD("output -: writing to stdout is not supported; give a file name");
    if (in && !strcmp(out, in))
        BAD("%s: the output is the input file", out);
    struct stat so, si;
    if (lstat(out, &so) == 0) {
        if (!S_ISREG(so.st_mode))
            BAD("%s: exists and is not a regular file; refusing to replace it", out);
        if (in && stat(in, &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino)
            BAD("%s: the output is the input file (%s)", out, in);
        if (in && is_nrrd_data_file_of(&so, in))
            BAD("%s: the output is the data file of the input %s", out, in);
    }
    return 0;
}

/* The folder of path ("." if none) into dir; 0, or -1 if too long. */
static int dir_of(const char *path, char *dir, size_t len)
{
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 1;
    if (n + 1 > len)
        return -1;
    if (!slash)
        memcpy(dir, ".", 2);
    else if (n == 0)
        memcpy(dir, "/", 2);
    else {
        memcpy(dir, path, n);
        dir[n] = '\0';
    }
    return 0;
}

static const char *base_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* Creates a temporary file next to final (DIR/.qvr-BASE.XXXXXX) and opens it for writing;
 * its name goes into tmp. NULL with err set on failure. */
static FILE *tmp_open(const char *final, char *tmp, size_t len, char *err, size_t errlen)
{
    char dir[4096];
    if (dir_of(final, dir, sizeof dir) != 0 ||
        snprintf(tmp, len, "%s/.qvr-%s.XXXXXX", dir, base_of(final)) >= (int)len) {
        err_set(err, errlen, "%s: path too long", final);
        return NULL;
    }
    int fd = mkstemp(tmp);
    if (fd < 0) {
        err_set(err, errlen, "%s: cannot create a temporary file in %s: %s", final, dir,
                strerror(errno));
        return NULL;
    }
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        err_set(err, errlen, "%s: %s", final, strerror(errno));
        close(fd);
        unlink(tmp);
        return NULL;
    }
    return f;
}

/* Closes f (written to tmp) and renames tmp to final; removes tmp on any failure. */
static int tmp_commit(FILE *f, const char *tmp, const char *final, char *err, size_t errlen)
{
    bool ok = !ferror(f);
    int saved = errno;
    if (fclose(f) != 0)
        ok = false, saved = errno;
    if (!ok) {
        unlink(tmp);
        BAD("%s: write error: %s", final, strerror(saved));
    }
    /* mkstemp makes the file 0600; give it the usual mode of a new file. */
    mode_t mask = umask(0);
    umask(mask);
    if (chmod(tmp, 0666 & ~mask) != 0 || rename(tmp, final) != 0) {
        saved = errno;
        unlink(tmp);
        BAD("%s: cannot write: %s", final, strerror(saved));
    }
    return 0;
}

int vio_write_raw(const char *path, const vio_volume *v, char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = tmp_open(path, tmp, sizeof tmp, err, errlen);
    if (!f)
        return -1;
    const size_t n = voxel_count(v);
    if (v->type == QVR_VOXEL_U8) {
        fwrite(v->voxels, 1, n, f);
    } else {
        /* little-endian whatever the host's order */
        uint8_t buf[8192];
        size_t used = 0;
        for (size_t i = 0; i < n; i++) {
            uint16_t val = ((const uint16_t *)v->voxels)[i];
            buf[used++] = (uint8_t)(val & 0xFF);
            buf[used++] = (uint8_t)(val >> 8);
            if (used == sizeof buf) {
                fwrite(buf, 1, used, f);
                used = 0;
            }
        }
        fwrite(buf, 1, used, f);
    }
    return tmp_commit(f, tmp, path, err, errlen);
}

/* Teem's biff message as one line. */
static void teem_error(const char *path, char *err, size_t errlen)
{
    char *msg = biffGetDone(NRRD);
    if (!msg) {
        err_set(err, errlen, "%s: NRRD write failed", path);
        return;
    }
    for (char *c = msg; *c; c++)
        if (*c == '\n' || (*c > 0 && *c < 0x20))
            *c = ' ';
    err_set(err, errlen, "%s: NRRD write failed: %s", path, msg);
    free(msg);
}

static bool ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcmp(s + n - m, suffix);
}

/* Saves v with Teem to path (detached when nhdr); 0 or -1 with err. */
static int nrrd_save(const char *path, const vio_volume *v, const char *source, bool nhdr,
                     char *err, size_t errlen)
{
    Nrrd *n = nrrdNew();
    NrrdIoState *nio = nrrdIoStateNew();
    int rc = -1;
    if (!n || !nio) {
        err_set(err, errlen, "%s: out of memory", path);
        goto done;
    }
    /* nrrdWrap only points at the voxels; nrrdSave reads them and nrrdNix leaves them alone */
    if (nrrdWrap_va(n, v->voxels, v->type == QVR_VOXEL_U8 ? nrrdTypeUChar : nrrdTypeUShort, 3,
                    (size_t)v->dims[0], (size_t)v->dims[1], (size_t)v->dims[2]) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    nrrdAxisInfoSet_va(n, nrrdAxisInfoSpacing, v->spacing[0], v->spacing[1], v->spacing[2]);
    /* a header line ends at a newline: control characters in the path become '?' */
    char src[512], line[600];
    snprintf(src, sizeof src, "%s", source);
    for (char *c = src; *c; c++)
        if ((unsigned char)*c < 0x20 || *c == 0x7f)
            *c = '?';
    snprintf(line, sizeof line, "written by qvr convert from %s", src);
    if (nrrdCommentAdd(n, line) != 0 || nrrdKeyValueAdd(n, "qvr_source", src) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    /* the loader's axis statement (e.g. "x=L y=P z=S (stored R,A,S)"): the index axes were
     * turned toward patient LPS+ when the file stated an orientation */
    if (v->axes[0] && nrrdKeyValueAdd(n, "qvr_axes", v->axes) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    if (v->windowed) {
        char w[128];
        snprintf(w, sizeof w, "%.17g,%.17g", v->window_lo, v->window_hi);
        snprintf(line, sizeof line, "window %s (physical values mapped onto 0..%u)", w,
                 v->type == QVR_VOXEL_U8 ? 255u : 65535u);
        if (nrrdKeyValueAdd(n, "qvr_window", w) != 0 || nrrdCommentAdd(n, line) != 0) {
            teem_error(path, err, errlen);
            goto done;
        }
    }
    nio->format = nrrdFormatNRRD;
    nio->encoding = nrrdEncodingRaw;
    nio->detachedHeader = nhdr ? AIR_TRUE : AIR_FALSE;
    if (nrrdSave(path, n, nio) != 0) {
        teem_error(path, err, errlen);
        goto done;
    }
    rc = 0;
done:
    if (nio)
        nrrdIoStateNix(nio);
    if (n)
        nrrdNix(n);
    return rc;
}

int vio_write_nrrd(const char *path, const vio_volume *v, const char *source, char *err,
                   size_t errlen)
{
    const bool nhdr = ends_with(path, ".nhdr");
    if (!nhdr) {
        char tmp[4200];
        FILE *f = tmp_open(path, tmp, sizeof tmp, err, errlen);
        if (!f)
            return -1;
        fclose(f);
        /* a temporary name without the .nrrd ending: nio->format says NRRD explicitly */
        if (nrrd_save(tmp, v, source, false, err, errlen) != 0) {
            unlink(tmp);
            return -1;
        }
        FILE *again = fopen(tmp, "ab");
        if (!again) {
            unlink(tmp);
            BAD("%s: cannot reopen the temporary file: %s", path, strerror(errno));
        }
        return tmp_commit(again, tmp, path, err, errlen);
    }
    /* .nhdr: Teem writes STEM.nhdr and STEM.raw ("data file: STEM.raw", relative) into a fresh
     * temporary folder next to the destination; both are then renamed into place, data first. */
    char dir[4096], tdir[4200], th[8400], td[8400], fd[8400];
    const char *base = base_of(path);
    size_t stem_len = strlen(base) - strlen(".nhdr");
    if (stem_len == 0)
        BAD("%s: the .nhdr file needs a name before the extension", path);
    if (dir_of(path, dir, sizeof dir) != 0 ||
        snprintf(tdir, sizeof tdir, "%s/.qvr-%s.XXXXXX", dir, base) >= (int)sizeof tdir)
        BAD("%s: path too long", path);
    snprintf(fd, sizeof fd, "%.*s.raw", (int)(strlen(path) - strlen(".nhdr")), path);
    if (vio_check_output(fd, source, err, errlen) != 0)
        return -1;
    if (!mkdtemp(tdir))
        BAD("%s: cannot create a temporary folder in %s: %s", path, dir, strerror(errno));
    snprintf(th, sizeof th, "%s/%s", tdir, base);
    snprintf(td, sizeof td, "%s/%.*s.raw", tdir, (int)stem_len, base);
    int rc = nrrd_save(th, v, source, true, err, errlen);
    if (rc == 0) {
        struct stat st;
        if (stat(td, &st) != 0) {
            err_set(err, errlen, "%s: Teem did not write the data file %s", path, td);
            rc = -1;
        } else if (rename(td, fd) != 0 || rename(th, path) != 0) {
            err_set(err, errlen, "%s: cannot write: %s", path, strerror(errno));
            unlink(fd);
            rc = -1;
        }
    }
    unlink(th);
    unlink(td);
    rmdir(tdir);
    return rc;
}

bool vio_is_c_identifier(const char *s)
{
    /* the keywords of C99 and C11 (and C23's), which are not identifiers */
    static const char *const keywords[] = {
        "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
        "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
        "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch",
        "typedef", "union", "unsigned", "void", "volatile", "while", "_Alignas", "_Alignof",
        "_Atomic", "_Bool", "_Complex", "_Generic", "_Imaginary", "_Noreturn", "_Static_assert",
        "_Thread_local", "alignas", "alignof", "bool", "constexpr", "false", "nullptr",
        "static_assert", "thread_local", "true", "typeof", "typeof_unqual"};
    size_t n = strlen(s);
    if (n == 0 || n > 200)
        return false;
    for (size_t k = 0; k < sizeof keywords / sizeof *keywords; k++)
        if (!strcmp(s, keywords[k]))
            return false;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
        if (!alpha && !(i > 0 && c >= '0' && c <= '9'))
            return false;
    }
    return true;
}

int vio_block_minmax(const vio_volume *v, uint32_t nblk[3], uint16_t **out, char *err,
                     size_t errlen)
{
    const uint32_t B = 1u << QVR_BLOCK_LOG2;
    const uint32_t *n = v->dims;
    for (int a = 0; a < 3; a++) {
        uint32_t cells = n[a] > 1 ? n[a] - 1 : 1; /* qvr_context.c: qvr__blocks_per_axis */
        nblk[a] = (cells + B - 1) >> QVR_BLOCK_LOG2;
    }
    const size_t blocks = (size_t)nblk[0] * nblk[1] * nblk[2];
    uint16_t *mm = malloc(2 * blocks * sizeof *mm);
    if (!mm)
        BAD("out of memory for %zu min-max blocks", blocks);
    size_t b = 0;
    for (uint32_t bz = 0; bz < nblk[2]; bz++)
        for (uint32_t by = 0; by < nblk[1]; by++)
            for (uint32_t bx = 0; bx < nblk[0]; bx++, b++) {
                /* block (bx,by,bz) spans the voxels [b B, b B + B] per axis, clipped */
                const uint32_t lo[3] = {bx * B, by * B, bz * B};
                uint32_t hi[3];
                for (int a = 0; a < 3; a++)
                    hi[a] = lo[a] + B > n[a] - 1 ? n[a] - 1 : lo[a] + B;
                uint32_t vmin = 0xFFFFu, vmax = 0;
                for (uint32_t z = lo[2]; z <= hi[2]; z++)
                    for (uint32_t y = lo[1]; y <= hi[1]; y++)
                        for (uint32_t x = lo[0]; x <= hi[0]; x++) {
                            uint32_t val = voxel_at(v, ((size_t)z * n[1] + y) * n[0] + x);
                            if (val < vmin) vmin = val;
                            if (val > vmax) vmax = val;
                        }
                mm[2 * b] = (uint16_t)vmin;
                mm[2 * b + 1] = (uint16_t)vmax;
            }
    *out = mm;
    return 0;
}

/* Writes s into a C comment: "*" "/" and "??" (a trigraph under -std=c99) are broken up,
 * anything but printable ASCII becomes '_'. */
static void put_comment_text(FILE *f, const char *s)
{
    char prev = 0;
    for (; *s; s++) {
        char c = *s;
        if (c < 0x20 || c > 0x7e)
            c = '_';
        if ((prev == '*' && c == '/') || (prev == '?' && c == '?'))
            fputc(' ', f);
        fputc(c, f);
        prev = c;
    }
}

/* A double as a C floating literal (always with a '.' or an exponent). */
static void put_double(FILE *f, double x)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.17g", x);
    fputs(buf, f);
    if (!strpbrk(buf, ".eEn"))
        fputs(".0", f);
}

static void put_values(FILE *f, const uint32_t *vals, size_t n, size_t per_line)
{
    for (size_t i = 0; i < n; i++)
        fprintf(f, "%s%" PRIu32 "%s", i % per_line == 0 ? "    " : "", vals[i],
                i + 1 == n ? "\n" : (i % per_line == per_line - 1 ? ",\n" : ","));
}

int vio_write_c(const char *c_path, const vio_volume *v, const vio_c_opts *o, char *err,
                size_t errlen)
{
    if (!ends_with(c_path, ".c") || strlen(base_of(c_path)) < 3)
        BAD("-o %s: the output must be a file name ending in .c (the header goes next to it)",
            c_path);
    /* the .c includes the header by its file name, inside "..." */
    for (const char *ch = base_of(c_path); *ch; ch++)
        if (!((*ch >= 'a' && *ch <= 'z') || (*ch >= 'A' && *ch <= 'Z') ||
              (*ch >= '0' && *ch <= '9') || *ch == '_' || *ch == '-' || *ch == '.' || *ch == '+'))
            BAD("-o %s: the file name may hold only letters, digits and _ - . + (the .c "
                "includes the header by that name)", c_path);
    if (!vio_is_c_identifier(o->name))
        BAD("--name %s: not a C identifier (a letter or _, then letters, digits or _, not a "
            "keyword; at most 200 characters)", o->name);
    for (const char *c = o->label; *c; c++)
        if (*c < 0x20 || *c > 0x7e)
            BAD("--label: only printable ASCII characters are allowed");
    qvr_volume qv = {v->voxels, v->type, v->dims[0], v->dims[1], v->dims[2], {0, 0, 0}, NULL};
    for (int a = 0; a < 3; a++) {
        double q = floor(v->spacing[a] * 65536.0 + 0.5); /* Q16.16, rounded half up */
        if (!(q >= 1 && q <= (double)QVR_MAX_SPACING * 65536.0))
            BAD("spacing %g along %c: outside the core's (0, %d] in Q16.16", v->spacing[a],
                "xyz"[a], QVR_MAX_SPACING);
        qv.spacing[a] = (qvr_q16)q;
    }
    qvr_status st = qvr_volume_check(&qv);
    if (st != QVR_OK)
        BAD("the volume %ux%ux%u with spacing %g,%g,%g is not one the core takes: %s", v->dims[0],
            v->dims[1], v->dims[2], v->spacing[0], v->spacing[1], v->spacing[2],
            qvr_status_str(st));

    char h_path[4200];
    snprintf(h_path, sizeof h_path, "%.*s.h", (int)(strlen(c_path) - 2), c_path);
    const char *h_base = base_of(h_path);
    const bool u8 = v->type == QVR_VOXEL_U8;
    const char *ctype = u8 ? "uint8_t" : "uint16_t";
    const size_t count = voxel_count(v);
    const char *N = o->name;

    uint32_t nblk[3] = {0, 0, 0};
    uint16_t *mm = NULL;
    if (o->blocks && vio_block_minmax(v, nblk, &mm, err, errlen) != 0)
        return -1;
    const size_t nb = (size_t)nblk[0] * nblk[1] * nblk[2];
    uint32_t *vals = malloc((count > 2 * nb ? count : 2 * nb) * sizeof *vals);
    if (!vals) {
        free(mm);
        BAD("out of memory");
    }

    char htmp[4300], ctmp[4300];
    FILE *h = tmp_open(h_path, htmp, sizeof htmp, err, errlen);
    if (!h) {
        free(mm);
        free(vals);
        return -1;
    }
    fprintf(h, "/* Generated by qvr export-c from ");
    put_comment_text(h, o->source);
    fprintf(h, ": do not edit. */\n#ifndef QVR_EXPORT_%s_H\n#define QVR_EXPORT_%s_H\n\n", N, N);
    fprintf(h, "#include <stdint.h>\n\n#include \"qvr.h\"\n\n");
    fprintf(h, "/* %ux%ux%u %s voxels, x fastest (voxel (i,j,k) at i + nx*(j + ny*k)); spacing ",
            v->dims[0], v->dims[1], v->dims[2], u8 ? "u8" : "u16");
    fprintf(h, "%.17g,%.17g,%.17g in Q16.16 rounded half up. */\n", v->spacing[0], v->spacing[1],
            v->spacing[2]);
    fprintf(h, "#define %s_NX %uu\n#define %s_NY %uu\n#define %s_NZ %uu\n", N, v->dims[0], N,
            v->dims[1], N, v->dims[2]);
    fprintf(h, "#define %s_BYTES %zuu\n", N, count * (u8 ? 1 : 2));
    if (v->windowed) {
        fprintf(h, "/* physical values LO..HI were mapped onto 0..%u (round half up, clamped) */\n",
                u8 ? 255u : 65535u);
        fprintf(h, "#define %s_WINDOW_LO ", N);
        put_double(h, v->window_lo);
        fprintf(h, "\n#define %s_WINDOW_HI ", N);
        put_double(h, v->window_hi);
        fprintf(h, "\n");
    }
    fprintf(h, "\nextern const %s %s_voxels[%zu];\nextern const qvr_volume %s;\n"
            "extern const char %s_name[];\n", ctype, N, count, N, N);
    if (o->blocks) {
        fprintf(h, "\n/* The core's min-max blocks of 2^%d cells per edge: per block (x fastest "
                "over the\n * block grid) its min then max voxel value, as qvr_init builds them. */\n",
                QVR_BLOCK_LOG2);
        fprintf(h, "#define %s_BLOCK_LOG2 %d\n#define %s_NBLK_X %uu\n#define %s_NBLK_Y %uu\n"
                "#define %s_NBLK_Z %uu\n#define %s_NBLK %zuu\n", N, QVR_BLOCK_LOG2, N, nblk[0], N,
                nblk[1], N, nblk[2], N, nb);
        fprintf(h, "extern const uint16_t %s_block_minmax[%zu];\n", N, 2 * nb);
    }
    fprintf(h, "\n#endif\n");

    FILE *c = tmp_open(c_path, ctmp, sizeof ctmp, err, errlen);
    if (!c) {
        fclose(h);
        unlink(htmp);
        free(mm);
        free(vals);
        return -1;
    }
    fprintf(c, "/* Generated by qvr export-c from ");
    put_comment_text(c, o->source);
    fprintf(c, ": do not edit. */\n#include \"%s\"\n\n", h_base);
    for (size_t i = 0; i < count; i++)
        vals[i] = voxel_at(v, i);
    fprintf(c, "const %s %s_voxels[%zu] = {\n", ctype, N, count);
    put_values(c, vals, count, u8 ? 24 : 16);
    fprintf(c, "};\n\n");
    /* the last field is qvr_volume.block_minmax: the exported table, or NULL (qvr_init builds
     * the blocks in working memory) */
    fprintf(c, "const qvr_volume %s = {%s_voxels, %s, %uu, %uu, %uu, {%" PRId32 ", %" PRId32
            ", %" PRId32 "}, %s%s};\n", N, N, u8 ? "QVR_VOXEL_U8" : "QVR_VOXEL_U16", v->dims[0],
            v->dims[1], v->dims[2], qv.spacing[0], qv.spacing[1], qv.spacing[2],
            o->blocks ? N : "NULL", o->blocks ? "_block_minmax" : "");
    fprintf(c, "const char %s_name[] = \"", N);
    for (const char *s = o->label; *s; s++) {
        if (*s == '"' || *s == '\\' || *s == '?') /* \? keeps "??x" from being a trigraph */
            fputc('\\', c);
        fputc(*s, c);
    }
    fprintf(c, "\";\n");
    if (o->blocks) {
        fprintf(c, "\n#if QVR_BLOCK_LOG2 != %d\n#error \"%s_block_minmax was exported for "
                "QVR_BLOCK_LOG2 %d\"\n#endif\n", QVR_BLOCK_LOG2, N, QVR_BLOCK_LOG2);
        for (size_t i = 0; i < 2 * nb; i++)
            vals[i] = mm[i];
        fprintf(c, "const uint16_t %s_block_minmax[%zu] = {\n", N, 2 * nb);
        put_values(c, vals, 2 * nb, 16);
        fprintf(c, "};\n");
    }
    free(mm);
    free(vals);
    /* the header first: the .c includes it */
    if (tmp_commit(h, htmp, h_path, err, errlen) != 0) {
        fclose(c);
        unlink(ctmp);
        return -1;
    }
    if (tmp_commit(c, ctmp, c_path, err, errlen) != 0) {
        unlink(h_path);
        return -1;
    }
    return 0;
}
