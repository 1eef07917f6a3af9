/*
 * port_semihost_frames.c - frame sink, arguments and exit over semihosting, shared by the
 * bare-metal ports: a frame becomes the file NAME.raw in QEMU's current directory.
 * Semihosting has no rename, so a frame cannot be written under a temporary name; instead the
 * host-side runner accepts a frame file only if the image reported it complete on the console
 * after port_frame_end() succeeded (tests/targets/run.sh).
 */
#include "port.h"
#include "semihost.h"

#define SH_MODE_WB 5 /* fopen mode "wb" */

static int frame_handle = -1;
static size_t frame_row_bytes;
static bool frame_error;

bool port_frame_begin(const char *name, uint32_t width, uint32_t height, uint32_t bytes_per_pixel)
{
    (void)height;
    char path[80];
    size_t n = 0;
    while (name[n] && n < sizeof path - 5) {
        path[n] = name[n];
        n++;
    }
    if (name[n])
        return false;
    path[n++] = '.';
    path[n++] = 'r';
    path[n++] = 'a';
    path[n++] = 'w';
    path[n] = '\0';
    if (frame_handle >= 0)
        return false;
    frame_handle = semihost_open(path, SH_MODE_WB);
    frame_row_bytes = (size_t)width * bytes_per_pixel;
    frame_error = frame_handle < 0;
    return !frame_error;
}

bool port_frame_strip(uint32_t y0, uint32_t rows, const void *pixels, size_t stride_bytes)
{
    (void)y0;
    if (frame_handle < 0)
        return false;
    const unsigned char *p = pixels;
    if (stride_bytes == frame_row_bytes) {
        if (semihost_write(frame_handle, p, rows * frame_row_bytes) != 0)
            frame_error = true;
    } else {
        for (uint32_t r = 0; r < rows; r++)
            if (semihost_write(frame_handle, p + (size_t)r * stride_bytes, frame_row_bytes) != 0)
                frame_error = true;
    }
    return !frame_error;
}

bool port_frame_end(void)
{
    if (frame_handle < 0)
        return false;
    bool ok = !frame_error && semihost_close(frame_handle) == 0;
    frame_handle = -1;
    return ok;
}

int port_args(char *buf, size_t size) { return semihost_cmdline(buf, size); }
