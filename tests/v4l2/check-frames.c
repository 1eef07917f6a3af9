/*
 * check-frames.c - checks the frames a V4L2 reader captured in the guest against the frames the
 * host wrote for the same format without any device.
 *
 *   check-frames REFDIR EXT PERIOD FRAME_BYTES MIN_FRAMES CAPTURE.raw
 *
 * REFDIR/frame-%04u.EXT for u in [0, PERIOD) are the host's frames (one animation period; the
 * streamed frame k shows frame k mod PERIOD). CAPTURE.raw is the concatenation of the captured
 * frames. Passes when:
 *  - its length is a whole number of FRAME_BYTES frames (each read frame exactly bytesperline x
 *    height long) and there are at least MIN_FRAMES of them;
 *  - every captured frame equals, byte for byte, one of the host frames (the index is found by
 *    comparing with all of them; the host frames are checked to be pairwise distinct first, so the
 *    index is unambiguous);
 *  - the indices never go backwards: each next frame is 0 to PERIOD/2 frames after the previous
 *    one (mod PERIOD). A reader may miss frames when it starts late or is slow, and ffmpeg has
 *    been seen to deliver one frame twice right after it starts (17, 19, 19, 20, ...), so gaps
 *    and repeats are allowed and counted (this is not a timing assertion); a frame older than
 *    its predecessor fails.
 * Prints one line: what was checked, or the first problem. Exit 0 pass, 1 fail, 2 usage.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = malloc(cap);
    for (;;) {
        if (!buf) {
            fclose(f);
            return NULL;
        }
        size_t r = fread(buf + n, 1, cap - n, f);
        n += r;
        if (n < cap)
            break;
        cap *= 2;
        unsigned char *nb = realloc(buf, cap);
        if (!nb)
            free(buf);
        buf = nb;
    }
    fclose(f);
    *len = n;
    return buf;
}

int main(int argc, char **argv)
{
    if (argc != 7) {
        fprintf(stderr, "usage: check-frames REFDIR EXT PERIOD FRAME_BYTES MIN_FRAMES CAPTURE.raw\n");
        return 2;
    }
    const char *refdir = argv[1], *ext = argv[2], *cap_path = argv[6];
    long period = strtol(argv[3], NULL, 10), fb = strtol(argv[4], NULL, 10),
         min_frames = strtol(argv[5], NULL, 10);
    if (period < 2 || fb < 1 || min_frames < 1) {
        fprintf(stderr, "check-frames: PERIOD >= 2, FRAME_BYTES >= 1, MIN_FRAMES >= 1\n");
        return 2;
    }
    unsigned char **ref = calloc((size_t)period, sizeof *ref);
    if (!ref)
        return 1;
    for (long u = 0; u < period; u++) {
        char path[4096];
        size_t len = 0;
        snprintf(path, sizeof path, "%s/frame-%04ld.%s", refdir, u, ext);
        ref[u] = read_file(path, &len);
        if (!ref[u] || len != (size_t)fb) {
            printf("FAIL %s: host frame %s missing or not %ld bytes\n", cap_path, path, fb);
            return 1;
        }
        for (long v = 0; v < u; v++)
            if (memcmp(ref[u], ref[v], (size_t)fb) == 0) {
                printf("FAIL %s: host frames %ld and %ld are identical: indices would be "
                       "ambiguous (choose an animation whose frames all differ)\n", cap_path, v, u);
                return 1;
            }
    }
    size_t len = 0;
    unsigned char *cap = read_file(cap_path, &len);
    if (!cap) {
        printf("FAIL %s: no capture file\n", cap_path);
        return 1;
    }
    if (len % (size_t)fb != 0) {
        printf("FAIL %s: %zu bytes is not a whole number of %ld-byte frames\n", cap_path, len, fb);
        return 1;
    }
    long n = (long)(len / (size_t)fb);
    if (n < min_frames) {
        printf("FAIL %s: %ld frames captured, at least %ld expected\n", cap_path, n, min_frames);
        return 1;
    }
    long prev = -1, first = -1, gaps = 0, repeats = 0;
    for (long i = 0; i < n; i++) {
        const unsigned char *fr = cap + (size_t)i * (size_t)fb;
        long idx = -1;
        for (long u = 0; u < period && idx < 0; u++)
            if (memcmp(fr, ref[u], (size_t)fb) == 0)
                idx = u;
        if (idx < 0) {
            /* Say how far it is from the nearest host frame, to tell corruption from a mix-up. */
            long best = fb + 1, bestu = 0;
            for (long u = 0; u < period; u++) {
                long d = 0;
                for (long b = 0; b < fb; b++)
                    d += fr[b] != ref[u][b];
                if (d < best) {
                    best = d;
                    bestu = u;
                }
            }
            printf("FAIL %s: captured frame %ld equals no host frame (nearest: host frame %ld, "
                   "%ld of %ld bytes differ)\n", cap_path, i, bestu, best, fb);
            return 1;
        }
        if (prev >= 0) {
            long step = (idx - prev + period) % period;
            if (step > period / 2) {
                printf("FAIL %s: captured frame %ld is host frame %ld after host frame %ld "
                       "(out of order)\n", cap_path, i, idx, prev);
                return 1;
            }
            if (step == 0)
                repeats++;
            else
                gaps += step - 1;
        } else {
            first = idx;
        }
        prev = idx;
    }
    if (n > 1 && repeats == n - 1) {
        printf("FAIL %s: all %ld captured frames are host frame %ld: the stream did not advance\n",
               cap_path, n, first);
        return 1;
    }
    printf("ok   %s: %ld frames of %ld bytes, each byte-identical to host frames %ld..%ld "
           "(mod %ld), %ld skipped, %ld repeated by the reader\n", cap_path, n, fb, first, prev,
           period, gaps, repeats);
    free(cap);
    for (long u = 0; u < period; u++)
        free(ref[u]);
    free(ref);
    return 0;
}
