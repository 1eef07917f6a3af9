/*
 * fuzz_tf_import.h - what the harnesses of the two preset importers (fuzz_tf_paraview.c,
 * fuzz_tf_slicer.c) share: the input's layout, the call of the importer, and the checks of what
 * `qvr tf import` relies on afterwards.
 *
 * Input: byte 0, bit 0: the value range (0: u8, 1: u16, as --type); bit 1: a --name (1: the
 * next line of the input, up to its '\n', is the name; 0: no --name, the first preset); bit 2:
 * the way in (0: the parser's buffer entry, tf_import_paraview or tf_import_slicer, on an
 * exact-size malloc'd copy without a terminating NUL, so that a read past len is an ASan report;
 * 1: tf_import_file on the file in.json or in.xml, as the command calls it, which also covers its
 * byte-order mark, NUL and format checks; that way costs about 10 ms per input under ASan, the
 * 16 MiB buffer tf_import_file allocates, so the seeds take it rarely). The rest is the preset
 * file. On the file way, an input whose file starts (after a UTF-8 byte-order mark and blanks)
 * with the other format's first byte is skipped: tf_import_file would hand it to the other
 * parser, which has its own harness.
 *
 * Checks (either way), besides the error contract (fuzz_check_err): a preset that is read has
 * its format named, a terminated name (the one asked for), at least one colour and one opacity
 * point, a finite range lo < hi, at most TF_IMPORT_MAX_NOTES notes, each one terminated line;
 * after a failure nothing is left allocated. Then, as the command does without --range, the
 * curves become control points on lo..hi (tf_curves_to_points: 1..QVR_MAX_TF_POINTS points,
 * values not decreasing and within the type's range, channels within [0,1]), and those points
 * written as a TF file (tf_write_points) must parse back (tf_parse_file) to exactly the same
 * points (presets.h).
 */
#ifndef QVR_FUZZ_TF_IMPORT_H
#define QVR_FUZZ_TF_IMPORT_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

#include "io/tf.h"
#include "tf/import.h"
#include "tf/presets.h"

static void fuzz_tf_check_points(const char *what, qvr_voxel_type type, const qvr_tf_point *pts,
                                 size_t n)
{
    if (n < 1 || n > QVR_MAX_TF_POINTS)
        fuzz_fail(what, "%zu points, not 1..%d", n, QVR_MAX_TF_POINTS);
    uint32_t vmax = (type == QVR_VOXEL_U16 ? 65535u : 255u) << 8;
    for (size_t i = 0; i < n; i++) {
        if (i > 0 && pts[i].value < pts[i - 1].value)
            fuzz_fail(what, "point %zu decreases", i);
        if (pts[i].value > vmax)
            fuzz_fail(what, "point %zu value %u above %u", i, pts[i].value, vmax);
        if (pts[i].r > 65536 || pts[i].g > 65536 || pts[i].b > 65536 || pts[i].a > 65536)
            fuzz_fail(what, "point %zu has a component above 1", i);
    }
}

/* format: "ParaView" (in.json, skips inputs starting with '<') or "3D Slicer" (in.xml, skips
 * inputs starting with '[' or '{'). */
static void fuzz_tf_import_one(const char *format, const uint8_t *data, size_t size)
{
    if (size < 1)
        return;
    const int paraview = !strcmp(format, "ParaView");
    qvr_voxel_type type = (data[0] & 1) ? QVR_VOXEL_U16 : QVR_VOXEL_U8;
    const uint8_t *file = data + 1;
    size_t file_size = size - 1;
    char namebuf[512];
    const char *name = NULL;
    if (data[0] & 2) {
        const uint8_t *nl = memchr(file, '\n', file_size);
        size_t nlen = nl ? (size_t)(nl - file) : file_size;
        if (nlen >= sizeof namebuf)
            nlen = sizeof namebuf - 1;
        memcpy(namebuf, file, nlen);
        namebuf[nlen] = '\0'; /* a NUL inside ends the name early, as in argv */
        name = namebuf;
        size_t skip = nl ? (size_t)(nl - file) + 1 : file_size;
        file += skip;
        file_size -= skip;
    }
    const int via_file = (data[0] & 4) != 0;
    const char *what = via_file ? "tf_import_file" : paraview ? "tf_import_paraview"
                                                             : "tf_import_slicer";
    if (via_file) {
        size_t i = file_size >= 3 && !memcmp(file, "\xef\xbb\xbf", 3) ? 3 : 0;
        while (i < file_size && file[i] && strchr(" \t\r\n", file[i]))
            i++;
        if (i < file_size && (paraview ? file[i] == '<' : (file[i] == '[' || file[i] == '{')))
            return;
    }

    fuzz_reset();
    char path[4096 + 256];
    tf_import t;
    char err[512];
    memset(&t, 0x5a, sizeof t); /* the importers zero it first */
    memset(err, 0x7f, sizeof err);
    int rc;
    if (via_file) {
        snprintf(path, sizeof path, "%s",
                 fuzz_write(paraview ? "in.json" : "in.xml", file, file_size));
        rc = tf_import_file(path, name, &t, err, sizeof err);
    } else {
        snprintf(path, sizeof path, "%s", paraview ? "in.json" : "in.xml");
        char *buf = malloc(file_size ? file_size : 1);
        if (!buf)
            abort();
        memcpy(buf, file, file_size);
        rc = paraview ? tf_import_paraview(path, buf, file_size, name, &t, err, sizeof err)
                      : tf_import_slicer(path, buf, file_size, name, &t, err, sizeof err);
        free(buf);
    }
    fuzz_check_err(what, rc, err, sizeof err);
    if (rc != 0) {
        if (t.colour || t.alpha || t.ncolour || t.nalpha)
            fuzz_fail(what, "failed but left curves allocated");
        return;
    }
    if (strcmp(t.format, format) != 0)
        fuzz_fail(what, "read as \"%.16s\", not %s", t.format, format);
    if (!memchr(t.name, '\0', sizeof t.name))
        fuzz_fail(what, "unterminated preset name");
    /* the name is kept to sizeof t.name - 1 bytes (import.h) */
    if (name && strncmp(t.name, name, sizeof t.name - 1) != 0)
        fuzz_fail(what, "asked for \"%s\", read \"%s\"", name, t.name);
    if (!t.colour || !t.alpha || t.ncolour < 1 || t.nalpha < 1)
        fuzz_fail(what, "%zu colour and %zu opacity points", t.ncolour, t.nalpha);
    if (!(t.lo < t.hi) || !isfinite(t.lo) || !isfinite(t.hi))
        fuzz_fail(what, "range %g..%g is not finite with lo < hi", t.lo, t.hi);
    if (t.nnotes > TF_IMPORT_MAX_NOTES)
        fuzz_fail(what, "%zu notes", t.nnotes);
    for (size_t k = 0; k < t.nnotes; k++) {
        const char *nul = memchr(t.notes[k], '\0', TF_IMPORT_NOTE_LEN);
        if (!nul || nul == t.notes[k] || strpbrk(t.notes[k], "\n\r"))
            fuzz_fail(what, "note %zu is not one non-empty terminated line", k);
    }
    /* what qvr tf import does next (no --range: the preset's own range) */
    qvr_tf_point pts[QVR_MAX_TF_POINTS + 1];
    size_t n = 0;
    tf_curves c = {t.colour, t.ncolour, t.alpha, t.nalpha};
    memset(err, 0x7f, sizeof err);
    rc = tf_curves_to_points(&c, t.lo, t.hi, type, pts, QVR_MAX_TF_POINTS, &n, err, sizeof err);
    fuzz_check_err("tf_curves_to_points", rc, err, sizeof err);
    const double lo = t.lo, hi = t.hi;
    tf_import_free(&t);
    if (rc != 0)
        return;
    fuzz_tf_check_points("tf_curves_to_points", type, pts, n);

    char *text = NULL;
    size_t text_len = 0;
    FILE *m = open_memstream(&text, &text_len);
    if (!m)
        abort();
    tf_write_points(m, pts, n, type, lo, hi, "in the preset");
    if (fclose(m) != 0)
        abort();
    snprintf(path, sizeof path, "%s", fuzz_write("out.tf", (const uint8_t *)text, text_len));
    free(text);
    qvr_tf_point back[QVR_MAX_TF_POINTS + 1];
    size_t nback = 0;
    memset(err, 0x7f, sizeof err);
    rc = tf_parse_file(path, type, back, &nback, err, sizeof err);
    fuzz_check_err("tf_parse_file", rc, err, sizeof err);
    if (rc != 0)
        fuzz_fail("tf_write_points", "its output does not parse: %s", err);
    if (nback != n)
        fuzz_fail("tf_write_points", "%zu points written, %zu read back", n, nback);
    for (size_t k = 0; k < n; k++)
        if (back[k].value != pts[k].value || back[k].r != pts[k].r || back[k].g != pts[k].g ||
            back[k].b != pts[k].b || back[k].a != pts[k].a)
            fuzz_fail("tf_write_points", "point %zu does not read back the same", k);
}

#endif
