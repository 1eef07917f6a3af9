/*
 * test-writer.c - a small stand-alone V4L2 writer for the guest infrastructure check: it writes a
 * deterministic test pattern through the same v4l2_out.c and yuv.c that `qvr stream` uses, so the
 * kernel, module, initramfs, 9p chroot and the three readers can be tested without the renderer.
 *
 *   test-writer --device DEV --pix FMT --size WxH [--frames N] [--fps F] [--period P]
 *   test-writer --dump-dir DIR --pix FMT --size WxH [--period P]
 * Frame k shows pattern k mod P (default P = 30); --frames 0 = until SIGTERM/SIGINT.
 * --dump-dir writes frame-0000.FMT ... (P files): the bytes each frame index must read back as.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "video/v4l2_out.h"
#include "video/yuv.h"

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig) { (void)sig; stop_requested = 1; }

/* Pattern k: every pixel depends on x, y and k, so frames differ and misplaced bytes show. */
static void pattern(yuv_pix pix, uint32_t w, uint32_t h, uint32_t k, uint8_t *core)
{
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            uint8_t r = (uint8_t)(x * 7 + k * 13), g = (uint8_t)(y * 11 + k * 3),
                    b = (uint8_t)(x ^ y ^ (k * 5));
            size_t i = (size_t)y * w + x;
            switch (yuv_pix_core_format(pix)) {
            case QVR_PIXEL_GRAY8: core[i] = (uint8_t)(r ^ g ^ b); break;
            case QVR_PIXEL_RGB565: {
                uint16_t v = (uint16_t)(((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3));
                memcpy(core + 2 * i, &v, 2);
                break;
            }
            default: core[3 * i] = r; core[3 * i + 1] = g; core[3 * i + 2] = b; break;
            }
        }
}

int main(int argc, char **argv)
{
    const char *dev = NULL, *dump = NULL, *pixname = "yuyv";
    unsigned w = 64, h = 48, frames = 30, period = 30;
    double fps = 15;
    v4l2o_io io = V4L2O_IO_AUTO;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v) { fprintf(stderr, "test-writer: %s needs a value\n", a); return 2; }
        if (!strcmp(a, "--device")) dev = v;
        else if (!strcmp(a, "--dump-dir")) dump = v;
        else if (!strcmp(a, "--pix")) pixname = v;
        else if (!strcmp(a, "--size")) { if (sscanf(v, "%ux%u", &w, &h) != 2) return 2; }
        else if (!strcmp(a, "--frames")) frames = (unsigned)strtoul(v, NULL, 10);
        else if (!strcmp(a, "--period")) period = (unsigned)strtoul(v, NULL, 10);
        else if (!strcmp(a, "--fps")) fps = strtod(v, NULL);
        else if (!strcmp(a, "--io")) { if (v4l2o_io_parse(v, &io) != 0) return 2; }
        else if (!strcmp(a, "--late")) { /* qvr stream option; this writer never renders late */ }
        else { fprintf(stderr, "test-writer: unknown option %s\n", a); return 2; }
        i++;
    }
    yuv_pix pix;
    char err[512];
    if (yuv_pix_parse(pixname, &pix) != 0 || period == 0 || fps <= 0) {
        fprintf(stderr, "test-writer: bad --pix, --period or --fps\n");
        return 2;
    }
    if (yuv_check_size(pix, w, h, err, sizeof err) != 0) {
        fprintf(stderr, "test-writer: %s\n", err);
        return 2;
    }
    uint32_t bpl = w * yuv_pix_bytes(pix);
    uint8_t *core = malloc((size_t)w * h * 3), *out = malloc((size_t)bpl * h);
    if (!core || !out) return 1;
    if (dump) {
        for (uint32_t k = 0; k < period; k++) {
            char path[4096];
            pattern(pix, w, h, k, core);
            yuv_convert(pix, core, w, h, out);
            snprintf(path, sizeof path, "%s/frame-%04u.%s", dump, k, yuv_pix_name(pix));
            FILE *f = fopen(path, "wb");
            if (!f || fwrite(out, 1, (size_t)bpl * h, f) != (size_t)bpl * h || fclose(f) != 0) {
                fprintf(stderr, "test-writer: cannot write %s\n", path);
                return 1;
            }
        }
        return 0;
    }
    if (!dev) { fprintf(stderr, "test-writer: --device or --dump-dir needed\n"); return 2; }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    v4l2o_device d;
    if (v4l2o_open(&d, dev, io, yuv_pix_fourcc(pix), w, h, bpl, fps, 2000, err, sizeof err) != V4L2O_OK) {
        fprintf(stderr, "test-writer: %s\n", err);
        return 1;
    }
    struct timespec t0, now;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    uint32_t k;
    for (k = 0; !stop_requested && (frames == 0 || k < frames); k++) {
        pattern(pix, w, h, k % period, core);
        yuv_convert(pix, core, w, h, out);
        if (v4l2o_write_frame(&d, out, bpl, err, sizeof err) != V4L2O_OK) {
            fprintf(stderr, "test-writer: frame %u: %s\n", k, err);
            v4l2o_close(&d);
            return 1;
        }
        /* frame k+1 is due at t0 + (k+1)/fps */
        double due = (k + 1) / fps;
        clock_gettime(CLOCK_MONOTONIC, &now);
        double el = (double)(now.tv_sec - t0.tv_sec) + (double)(now.tv_nsec - t0.tv_nsec) / 1e9;
        if (due > el) {
            struct timespec ts = {(time_t)(due - el), (long)((due - el - (time_t)(due - el)) * 1e9)};
            nanosleep(&ts, NULL);
        }
    }
    v4l2o_close(&d);
    fprintf(stderr, "test-writer: %u frames written\n", k);
    return 0;
}
