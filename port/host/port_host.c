/*
 * port_host.c - the hosted port (any C11 + stdio system): x86-64 natively, and aarch64, armhf,
 * s390x and powerpc through qemu-user. Frames go to NAME.raw in the current directory, written to
 * a temporary name and renamed when complete, so a crash never leaves a half-written frame.
 */
#include "port.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int saved_argc;
static char **saved_argv;
static FILE *frame_file;
static char frame_path[256];
static char frame_tmp[272];
static size_t frame_row_bytes;
static bool frame_error;

void port_init(void) { setvbuf(stdout, NULL, _IOLBF, 0); }

uint32_t port_cycles(void)
{
    /* Nanoseconds of CLOCK_MONOTONIC: a "cycle" of 1 ns. */
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0)
        return 0;
    return (uint32_t)((uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec);
}

uint32_t port_cycles_hz(void) { return 1000000000u; }

/* 8 MiB: far more than any test scene needs (the largest, 160x120 over 64^3, needs tens of KiB). */
static _Alignas(8) unsigned char work_memory[8u << 20];

void *port_work_memory(size_t *size)
{
    *size = sizeof work_memory;
    return work_memory;
}

/* The operating system's stack: not measured here. */
size_t port_stack_peak(size_t *limit)
{
    *limit = 0;
    return 0;
}

void port_console_write(const char *s) { fputs(s, stdout); }

bool port_frame_begin(const char *name, uint32_t width, uint32_t height, uint32_t bytes_per_pixel)
{
    (void)height;
    if (frame_file)
        return false;
    if (snprintf(frame_path, sizeof frame_path, "%s.raw", name) >= (int)sizeof frame_path)
        return false;
    snprintf(frame_tmp, sizeof frame_tmp, "%s.tmp", frame_path);
    frame_file = fopen(frame_tmp, "wb");
    frame_row_bytes = (size_t)width * bytes_per_pixel;
    frame_error = frame_file == NULL;
    return frame_file != NULL;
}

bool port_frame_strip(uint32_t y0, uint32_t rows, const void *pixels, size_t stride_bytes)
{
    (void)y0;
    if (!frame_file)
        return false;
    const unsigned char *p = pixels;
    for (uint32_t r = 0; r < rows; r++)
        if (fwrite(p + (size_t)r * stride_bytes, 1, frame_row_bytes, frame_file) != frame_row_bytes)
            frame_error = true;
    return !frame_error;
}

bool port_frame_end(void)
{
    if (!frame_file)
        return false;
    bool ok = !frame_error;
    if (fclose(frame_file) != 0)
        ok = false;
    frame_file = NULL;
    if (ok && rename(frame_tmp, frame_path) != 0)
        ok = false;
    if (!ok)
        remove(frame_tmp);
    return ok;
}

int port_args(char *buf, size_t size)
{
    if (size == 0)
        return -1;
    buf[0] = '\0';
    if (saved_argc < 2)
        return -1;
    size_t len = 0;
    for (int i = 1; i < saved_argc; i++) {
        size_t n = strlen(saved_argv[i]);
        if (len + n + 2 > size)
            break;
        if (i > 1)
            buf[len++] = ' ';
        memcpy(buf + len, saved_argv[i], n);
        len += n;
        buf[len] = '\0';
    }
    return (int)len;
}

void port_exit(int status)
{
    fflush(stdout);
    exit(status);
}

int main(int argc, char **argv)
{
    saved_argc = argc;
    saved_argv = argv;
    port_init();
    port_exit(app_main());
}
