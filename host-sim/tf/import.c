/*
 * import.c - reading a preset file and telling its format (tf/import.h).
 */
#include "tf/import.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/err_line.h"

/* Larger preset files do not exist (Slicer's presets.xml of 28 presets is 30 KB); the limit
 * keeps a wrong file (a volume) from being read whole. */
#define TF_IMPORT_MAX_BYTES (16u << 20)

void tf_import_note(tf_import *t, const char *fmt, ...)
{
    if (t->nnotes >= TF_IMPORT_MAX_NOTES)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->notes[t->nnotes], TF_IMPORT_NOTE_LEN, fmt, ap);
    va_end(ap);
    for (char *c = t->notes[t->nnotes]; *c; c++)
        if ((unsigned char)*c < 0x20 || *c == 0x7f)
            *c = '?';
    t->nnotes++;
}

void tf_import_free(tf_import *t)
{
    free(t->colour);
    free(t->alpha);
    t->colour = NULL;
    t->alpha = NULL;
    t->ncolour = t->nalpha = 0;
}

int tf_import_file(const char *path, const char *name, tf_import *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "rb");
    if (!f) {
        err_set(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    char *buf = malloc(TF_IMPORT_MAX_BYTES + 1);
    if (!buf) {
        fclose(f);
        err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    size_t len = fread(buf, 1, TF_IMPORT_MAX_BYTES + 1, f);
    int rd_err = ferror(f), saved = errno;
    fclose(f);
    int rc = -1;
    if (rd_err) {
        err_set(err, errlen, "%s: cannot read: %s", path, strerror(saved));
        goto out;
    }
    if (len > TF_IMPORT_MAX_BYTES) {
        err_set(err, errlen, "%s: larger than %u MiB: not a preset file", path,
                TF_IMPORT_MAX_BYTES >> 20);
        goto out;
    }
    buf[len] = '\0';
    if (memchr(buf, '\0', len)) {
        err_set(err, errlen, "%s: not a text file (a NUL byte)", path);
        goto out;
    }
    size_t i = 0;
    if (len >= 3 && !memcmp(buf, "\xef\xbb\xbf", 3))
        i = 3; /* a UTF-8 byte-order mark */
    while (i < len && strchr(" \t\r\n", buf[i]))
        i++;
    if (i < len && (buf[i] == '[' || buf[i] == '{'))
        rc = tf_import_paraview(path, buf + i, len - i, name, out, err, errlen);
    else if (i < len && buf[i] == '<')
        rc = tf_import_slicer(path, buf, len, name, out, err, errlen);
    else
        err_set(err, errlen, "%s: neither ParaView JSON (starting with [ or {) nor 3D Slicer XML "
                "(starting with <)", path);
out:
    free(buf);
    if (rc != 0)
        tf_import_free(out);
    return rc;
}
