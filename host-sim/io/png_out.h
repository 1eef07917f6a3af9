/*
 * png_out.h - output files written atomically: each is written to a temporary file in the same
 * folder and renamed into place only when every output of the command has been written, so an
 * error never leaves a half-written (or a stale-looking new) file behind.
 *
 * What a path names decides how it is written:
 *  - a new name or a regular file: the temporary file and the rename (above);
 *  - a symbolic link to a regular file: the same in the link's target's folder, onto the target
 *    (realpath), so the link stays a link;
 *  - "-": standard output; an existing device, FIFO or socket (or a link to one): written in
 *    place, never renamed over (the data is kept in memory until out_commit). A FIFO without a
 *    reader is an error, not a wait;
 *  - a folder, or a link to nothing: refused.
 *
 * Use: out_*_prepare() for each output, then out_commit() for each (or out_abort() for each on
 * an error). All return 0, or -1 with one line in err.
 */
#ifndef QVR_HOST_PNG_OUT_H
#define QVR_HOST_PNG_OUT_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    char *final_path; /* malloc'd copies; NULL when nothing is pending */
    char *tmp_path;   /* NULL when written in place (direct) */
    char *data;       /* direct: the bytes to write at commit (open_memstream) */
    size_t len;
    int direct;       /* 1: write final_path in place; 2: standard output */
} out_pending;

/** Writes an 8-bit PNG (channels 1: grey, 3: RGB; rows top-down, tightly packed) to a temp file. */
int out_png_prepare(out_pending *p, const char *path, const uint8_t *pixels, uint32_t width,
                    uint32_t height, int channels, char *err, size_t errlen);

/** Writes len bytes to a temp file. */
int out_bytes_prepare(out_pending *p, const char *path, const void *data, size_t len, char *err,
                      size_t errlen);

/** Renames the temp file to its final name. */
int out_commit(out_pending *p, char *err, size_t errlen);

/** Commits the n outputs (NULL or empty ones are skipped) as one: the in-place writes first
 *  (they are the ones that can fail, e.g. /dev/full), then the renames; on a failure the rest
 *  are aborted and the files this call renamed into place are removed. */
int out_commit_all(out_pending *const *p, size_t n, char *err, size_t errlen);

/** Removes the temp file (if any); safe on a zeroed or committed out_pending. */
void out_abort(out_pending *p);

#endif
