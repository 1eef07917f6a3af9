/*
 * png_out.c - atomic PNG and raw output files (libpng).
 */
#include "io/png_out.h"

#include <errno.h>
#include <fcntl.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void free_pending(out_pending *p)
{
    free(p->final_path);
    free(p->tmp_path);
    free(p->data);
    memset(p, 0, sizeof *p);
}

/* Where the output of path goes (png_out.h): fills p->final_path and p->direct; 0, or -1 with
 * the message. */
static int classify(out_pending *p, const char *path, char *err, size_t errlen)
{
    struct stat lst, st;
    if (!strcmp(path, "-")) {
        p->direct = 2;
        p->final_path = strdup("standard output");
    } else if (lstat(path, &lst) != 0) {
        if (errno != ENOENT) {
            snprintf(err, errlen, "%s: %s", path, strerror(errno));
            return -1;
        }
        p->final_path = strdup(path); /* a new file */
    } else if (stat(path, &st) != 0) {
        snprintf(err, errlen, "%s: a symbolic link to nothing (%s); not replacing the link", path,
                 strerror(errno));
        return -1;
    } else if (S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s is a folder; give a file name", path);
        return -1;
    } else if (S_ISREG(st.st_mode)) {
        p->final_path = S_ISLNK(lst.st_mode) ? realpath(path, NULL) : strdup(path);
    } else {
        p->direct = 1; /* a device, FIFO or socket: written in place */
        p->final_path = strdup(path);
    }
    if (!p->final_path) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

/* Creates "<path>.tmpXXXXXX" next to path, with the permissions a new file would get. */
static FILE *open_temp(out_pending *p, const char *path, char *err, size_t errlen)
{
    if (classify(p, path, err, errlen) != 0) {
        free_pending(p);
        return NULL;
    }
    if (p->direct) {
        FILE *m = open_memstream(&p->data, &p->len);
        if (!m) {
            snprintf(err, errlen, "%s: out of memory", path);
            free_pending(p);
        }
        return m;
    }
    path = p->final_path; /* the link's target for a link */
    size_t len = strlen(path) + 16;
    p->tmp_path = malloc(len);
    if (!p->tmp_path) {
        snprintf(err, errlen, "%s: out of memory", path);
        free_pending(p);
        return NULL;
    }
    snprintf(p->tmp_path, len, "%s.tmpXXXXXX", path);
    int fd = mkstemp(p->tmp_path);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create a file there: %s", path, strerror(errno));
        free_pending(p);
        return NULL;
    }
    mode_t mask = umask(0);
    umask(mask);
    (void)fchmod(fd, 0666 & ~mask); /* mkstemp makes 0600; a plain new file would be 0666&~umask */
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        close(fd);
        unlink(p->tmp_path);
        free_pending(p);
    }
    return f;
}

/* Closes f; on failure (or when failed is set) removes the temp file. */
static int close_temp(out_pending *p, FILE *f, int failed, char *err, size_t errlen)
{
    int write_err = ferror(f);
    int close_err = fclose(f);
    if (!failed && (write_err || close_err)) {
        snprintf(err, errlen, "%s: write failed: %s", p->final_path, strerror(errno));
        failed = 1;
    }
    if (failed) {
        out_abort(p);
        return -1;
    }
    return 0;
}

typedef struct {
    char msg[200];
    jmp_buf jmp;
} png_err_state;

static void png_error_cb(png_structp png, png_const_charp msg)
{
    png_err_state *st = png_get_error_ptr(png);
    snprintf(st->msg, sizeof st->msg, "%s", msg);
    longjmp(st->jmp, 1);
}

static void png_warn_cb(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

int out_png_prepare(out_pending *p, const char *path, const uint8_t *pixels, uint32_t width,
                    uint32_t height, int channels, char *err, size_t errlen)
{
    memset(p, 0, sizeof *p);
    FILE *f = open_temp(p, path, err, errlen);
    if (!f)
        return -1;
    /* volatile: modified between setjmp and longjmp */
    png_err_state st;
    png_structp volatile png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, png_error_cb,
                                                       png_warn_cb);
    png_infop volatile info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        snprintf(err, errlen, "%s: libpng: out of memory", path);
        png_structp pp = png;
        png_infop ip = info;
        png_destroy_write_struct(&pp, &ip);
        return close_temp(p, f, 1, err, errlen);
    }
    if (setjmp(st.jmp)) {
        snprintf(err, errlen, "%s: libpng: %s", path, st.msg);
        png_structp pp = png;
        png_infop ip = info;
        png_destroy_write_struct(&pp, &ip);
        return close_temp(p, f, 1, err, errlen);
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, width, height, 8, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    const size_t stride = (size_t)width * (size_t)channels;
    for (uint32_t y = 0; y < height; y++)
        png_write_row(png, pixels + (size_t)y * stride);
    png_write_end(png, NULL);
    png_structp pp = png;
    png_infop ip = info;
    png_destroy_write_struct(&pp, &ip);
    return close_temp(p, f, 0, err, errlen);
}

int out_bytes_prepare(out_pending *p, const char *path, const void *data, size_t len, char *err,
                      size_t errlen)
{
    memset(p, 0, sizeof *p);
    FILE *f = open_temp(p, path, err, errlen);
    if (!f)
        return -1;
    int failed = 0;
    if (fwrite(data, 1, len, f) != len) {
        snprintf(err, errlen, "%s: write failed: %s", path, strerror(errno));
        failed = 1;
    }
    return close_temp(p, f, failed, err, errlen);
}

/* Writes a direct output's bytes in place. */
static int write_direct(out_pending *p, char *err, size_t errlen)
{
    int fd = STDOUT_FILENO;
    if (p->direct == 1) {
        /* O_NONBLOCK: a FIFO without a reader fails (ENXIO) instead of waiting for one */
        fd = open(p->final_path, O_WRONLY | O_NOCTTY | O_NONBLOCK);
        if (fd < 0) {
            snprintf(err, errlen, "%s: cannot open for writing: %s", p->final_path,
                     errno == ENXIO ? "a FIFO without a reader" : strerror(errno));
            return -1;
        }
        int fl = fcntl(fd, F_GETFL);
        if (fl >= 0)
            (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    } else {
        fflush(stdout);
    }
    size_t done = 0;
    int rc = 0;
    while (done < p->len) {
        ssize_t w = write(fd, p->data + done, p->len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            snprintf(err, errlen, "%s: write failed: %s", p->final_path,
                     w < 0 ? strerror(errno) : "no progress");
            rc = -1;
            break;
        }
        done += (size_t)w;
    }
    if (p->direct == 1 && close(fd) != 0 && rc == 0) {
        snprintf(err, errlen, "%s: write failed: %s", p->final_path, strerror(errno));
        rc = -1;
    }
    return rc;
}

int out_commit_all(out_pending *const *p, size_t n, char *err, size_t errlen)
{
    for (size_t k = 0; k < n; k++)
        if (p[k] && p[k]->final_path && p[k]->direct) {
            if (write_direct(p[k], err, errlen) != 0) {
                for (size_t j = 0; j < n; j++)
                    if (p[j])
                        out_abort(p[j]);
                return -1;
            }
            free_pending(p[k]);
        }
    char *renamed[8];
    size_t nren = 0;
    for (size_t k = 0; k < n; k++) {
        if (!p[k] || !p[k]->tmp_path)
            continue;
        char *final = strdup(p[k]->final_path);
        if (out_commit(p[k], err, errlen) != 0) {
            free(final);
            for (size_t j = k + 1; j < n; j++)
                if (p[j])
                    out_abort(p[j]);
            for (size_t j = 0; j < nren; j++) {
                remove(renamed[j]); /* all or nothing: only files this call put there */
                free(renamed[j]);
            }
            return -1;
        }
        if (final && nren < sizeof renamed / sizeof *renamed)
            renamed[nren++] = final;
        else
            free(final);
    }
    for (size_t j = 0; j < nren; j++)
        free(renamed[j]);
    return 0;
}

int out_commit(out_pending *p, char *err, size_t errlen)
{
    if (p->direct && p->final_path) {
        int rc = write_direct(p, err, errlen);
        free_pending(p);
        return rc;
    }
    if (!p->tmp_path)
        return 0;
    if (rename(p->tmp_path, p->final_path) != 0) {
        snprintf(err, errlen, "%s: cannot rename the finished file into place: %s",
                 p->final_path, strerror(errno));
        out_abort(p);
        return -1;
    }
    free_pending(p);
    return 0;
}

void out_abort(out_pending *p)
{
    if (p->tmp_path)
        unlink(p->tmp_path);
    free_pending(p);
}
