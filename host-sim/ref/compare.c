/*
 * compare.c - `qvr compare`: error metrics between two --raw16 images (see compare.h).
 * The raw files have no header, so the size is given with --size WxH and the file lengths must
 * be exactly W*H*8 bytes.
 */
#include "ref/compare.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void compare_rgba16_le(const uint8_t *a, const uint8_t *b, size_t npix, compare_metrics m[5])
{
    double maxd[5] = {0}, sq[5] = {0};
    for (size_t i = 0; i < npix; i++) {
        for (int c = 0; c < 4; c++) {
            size_t o = 8 * i + 2 * (size_t)c;
            int va = a[o] | (a[o + 1] << 8), vb = b[o] | (b[o + 1] << 8);
            double d = fabs((double)(va - vb)) / 65535.0;
            if (d > maxd[c]) maxd[c] = d;
            sq[c] += d * d;
        }
    }
    for (int c = 0; c < 4; c++) {
        if (maxd[c] > maxd[4]) maxd[4] = maxd[c];
        sq[4] += sq[c];
    }
    for (int c = 0; c < 5; c++) {
        double count = (double)npix * (c == 4 ? 4.0 : 1.0);
        double mse = count > 0 ? sq[c] / count : 0.0;
        m[c].max_lsb8 = maxd[c] * 255.0;
        m[c].rmse_lsb8 = sqrt(mse) * 255.0;
        m[c].psnr_db = mse > 0.0 ? 10.0 * log10(1.0 / mse) : INFINITY;
    }
}

/* Reads a whole file of exactly len bytes; prints the error itself. */
static uint8_t *read_exact(const char *path, size_t len, unsigned w, unsigned h)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "qvr compare: %s: cannot open: %s\n", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fprintf(stderr, "qvr compare: %s: not a regular file\n", path);
        fclose(f);
        return NULL;
    }
    if ((unsigned long long)st.st_size != (unsigned long long)len) {
        fprintf(stderr, "qvr compare: %s: %lld bytes, but --size %ux%u RGBA16 needs %zu\n", path,
                (long long)st.st_size, w, h, len);
        fclose(f);
        return NULL;
    }
    uint8_t *buf = malloc(len ? len : 1);
    if (!buf || fread(buf, 1, len, f) != len) {
        fprintf(stderr, "qvr compare: %s: %s\n", path, buf ? "read error" : "out of memory");
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    return buf;
}

static void print_num(double x, const char *fmt)
{
    if (isinf(x))
        printf(" %9s", "inf");
    else
        printf(fmt, x);
}

int compare_main(int argc, char **argv)
{
    const char *files[2] = {NULL, NULL};
    int nfiles = 0;
    unsigned w = 0, h = 0;
    bool json = false;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *val = NULL;
        if (strcmp(a, "--size") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "qvr compare: --size needs a value WxH\n");
                return 2;
            }
            val = argv[++i];
        } else if (strncmp(a, "--size=", 7) == 0) {
            val = a + 7;
        } else if (strcmp(a, "--json") == 0) {
            json = true;
            continue;
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "qvr compare: unknown option %s (usage: qvr compare A.rgba B.rgba "
                    "--size WxH [--json])\n", a);
            return 2;
        } else {
            if (nfiles == 2) {
                fprintf(stderr, "qvr compare: more than two files given\n");
                return 2;
            }
            files[nfiles++] = a;
            continue;
        }
        char *end;
        errno = 0;
        unsigned long pw = strtoul(val, &end, 10), ph = 0;
        bool ok = val[0] >= '0' && val[0] <= '9' && *end == 'x' && end[1] >= '0' && end[1] <= '9';
        if (ok) {
            ph = strtoul(end + 1, &end, 10);
            ok = *end == '\0' && errno == 0 && pw >= 1 && ph >= 1 && pw <= 65536 && ph <= 65536;
        }
        if (!ok) {
            fprintf(stderr, "qvr compare: --size %s: expected WxH with 1 <= W, H <= 65536\n", val);
            return 2;
        }
        w = (unsigned)pw;
        h = (unsigned)ph;
    }
    if (nfiles != 2 || w == 0) {
        fprintf(stderr, "qvr compare: usage: qvr compare A.rgba B.rgba --size WxH [--json] "
                "(raw16 files have no header, so --size is required)\n");
        return 2;
    }
    const size_t npix = (size_t)w * h, len = npix * 8;
    uint8_t *a = read_exact(files[0], len, w, h);
    if (!a)
        return 2;
    uint8_t *b = read_exact(files[1], len, w, h);
    if (!b) {
        free(a);
        return 2;
    }
    compare_metrics m[5];
    compare_rgba16_le(a, b, npix, m);
    free(a);
    free(b);
    static const char *const names[5] = {"R", "G", "B", "A", "all"};
    if (json) {
        printf("{\"width\":%u,\"height\":%u", w, h);
        for (int c = 0; c < 5; c++) {
            printf(",\"%s\":{\"max_lsb8\":%.6f,\"rmse_lsb8\":%.6f,\"psnr_db\":", names[c],
                   m[c].max_lsb8, m[c].rmse_lsb8);
            if (isinf(m[c].psnr_db))
                printf("null}"); /* identical: infinite PSNR has no JSON number */
            else
                printf("%.3f}", m[c].psnr_db);
        }
        printf("}\n");
        return 0;
    }
    printf("%-7s %9s %9s %9s\n", "channel", "max_lsb8", "rmse_lsb8", "psnr_db");
    for (int c = 0; c < 5; c++) {
        printf("%-7s", names[c]);
        printf(" %9.4f %9.4f", m[c].max_lsb8, m[c].rmse_lsb8);
        print_num(m[c].psnr_db, " %9.2f");
        printf("\n");
    }
    return 0;
}
