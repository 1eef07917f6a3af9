/*
 * v4l2_out.c - V4L2 output device through the write() path (see v4l2_out.h).
 */
#include "video/v4l2_out.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const char *v4l2o_fourcc_str(uint32_t fourcc, char buf[5])
{
    for (int i = 0; i < 4; i++) {
        char c = (char)((fourcc >> (8 * i)) & 0xffu);
        buf[i] = (c >= 32 && c < 127) ? c : '?';
    }
    buf[4] = '\0';
    return buf;
}

const char *v4l2o_strerror(int errnum)
{
    switch (errnum) {
    case ENOENT: return "no such device (for v4l2loopback: modprobe v4l2loopback)";
    case ENODEV:
    case ENXIO: return "the device is gone (driver unloaded or device removed)";
    case EIO: return "I/O error: the device failed or was removed";
    case EBUSY: return "device busy: another program holds it";
    case EPIPE: return "broken pipe: the consumer side went away";
    case EACCES:
    case EPERM: return "permission denied (is the user in group video?)";
    case EAGAIN: return "device not ready";
    default: return strerror(errnum);
    }
}

/* ioctl that retries on EINTR (a signal, e.g. SIGINT, may arrive at any time). */
static int xioctl(int fd, unsigned long req, void *arg)
{
    int r;
    do {
        r = ioctl(fd, req, arg);
    } while (r < 0 && errno == EINTR);
    return r;
}

static v4l2o_error fail(v4l2o_device *d, v4l2o_error kind, char *err, size_t errlen,
                        const char *fmt, const char *detail)
{
    char what[400];
    snprintf(what, sizeof what, fmt, detail ? detail : "");
    snprintf(err, errlen, "%s: %s", d->path, what);
    v4l2o_close(d);
    return kind;
}


int v4l2o_io_parse(const char *name, v4l2o_io *out)
{
    if (!strcmp(name, "auto"))
        *out = V4L2O_IO_AUTO;
    else if (!strcmp(name, "write"))
        *out = V4L2O_IO_WRITE;
    else if (!strcmp(name, "mmap"))
        *out = V4L2O_IO_MMAP;
    else
        return -1;
    return 0;
}

static v4l2o_error errno_kind(int e)
{
    return (e == ENODEV || e == EIO || e == ENXIO) ? V4L2O_ERR_GONE : V4L2O_ERR_IO;
}

/* mmap streaming: REQBUFS, QUERYBUF and mmap of each buffer. */
static v4l2o_error setup_mmap(v4l2o_device *d, char *err, size_t errlen)
{
    struct v4l2_requestbuffers req;
    memset(&req, 0, sizeof req);
    req.count = V4L2O_MAX_BUFFERS;
    req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(d->fd, VIDIOC_REQBUFS, &req) != 0) {
        int e = errno;
        return fail(d, e == EBUSY ? V4L2O_ERR_OPEN : errno_kind(e), err, errlen,
                    "VIDIOC_REQBUFS (mmap buffers) failed: %s", v4l2o_strerror(e));
    }
    if (req.count < 1)
        return fail(d, V4L2O_ERR_IO, err, errlen, "the driver granted no mmap buffers%s", NULL);
    d->nbuf = req.count < V4L2O_MAX_BUFFERS ? req.count : V4L2O_MAX_BUFFERS;
    for (unsigned i = 0; i < d->nbuf; i++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (xioctl(d->fd, VIDIOC_QUERYBUF, &b) != 0) {
            int e = errno;
            d->nbuf = i;
            return fail(d, errno_kind(e), err, errlen, "VIDIOC_QUERYBUF failed: %s",
                        v4l2o_strerror(e));
        }
        if (b.length < d->frame_bytes) {
            d->nbuf = i;
            return fail(d, V4L2O_ERR_FORMAT, err, errlen,
                        "the driver's mmap buffer is smaller than a frame%s", NULL);
        }
        void *p = mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, d->fd, b.m.offset);
        if (p == MAP_FAILED) {
            int e = errno;
            d->nbuf = i;
            return fail(d, errno_kind(e), err, errlen, "mmap of a buffer failed: %s",
                        v4l2o_strerror(e));
        }
        d->buf[i].start = p;
        d->buf[i].length = b.length;
    }
    d->nfresh = d->nbuf;
    return V4L2O_OK;
}

v4l2o_error v4l2o_open(v4l2o_device *d, const char *path, v4l2o_io io, uint32_t fourcc,
                       uint32_t width, uint32_t height, uint32_t packed_bpl, double fps,
                       int timeout_ms, char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    d->fd = -1;
    d->timeout_ms = timeout_ms > 0 ? timeout_ms : 2000;
    snprintf(d->path, sizeof d->path, "%s", path);

    int fd;
    do {
        fd = open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    } while (fd < 0 && errno == EINTR);
    if (fd < 0) {
        int e = errno;
        return fail(d, V4L2O_ERR_OPEN, err, errlen, "cannot open: %s", v4l2o_strerror(e));
    }
    d->fd = fd;
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode))
        return fail(d, V4L2O_ERR_NOT_OUTPUT, err, errlen,
                    "not a V4L2 device (not a character device)%s", NULL);

    struct v4l2_capability cap;
    memset(&cap, 0, sizeof cap);
    if (xioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
        int e = errno;
        if (e == ENOTTY || e == EINVAL)
            return fail(d, V4L2O_ERR_NOT_OUTPUT, err, errlen,
                        "not a V4L2 device (VIDIOC_QUERYCAP unsupported)%s", NULL);
        return fail(d, e == ENODEV || e == EIO ? V4L2O_ERR_GONE : V4L2O_ERR_OPEN, err, errlen,
                    "VIDIOC_QUERYCAP failed: %s", v4l2o_strerror(e));
    }
    snprintf(d->driver, sizeof d->driver, "%.*s", (int)sizeof cap.driver, (const char *)cap.driver);
    snprintf(d->card, sizeof d->card, "%.*s", (int)sizeof cap.card, (const char *)cap.card);
    uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    const int loopback = strstr(d->driver, "loopback") != NULL;
    if (!(caps & V4L2_CAP_VIDEO_OUTPUT)) {
        if (loopback && (caps & V4L2_CAP_VIDEO_CAPTURE))
            return fail(d, V4L2O_ERR_NOT_OUTPUT, err, errlen,
                        "device busy: this v4l2loopback device (exclusive_caps=1) is a capture "
                        "device now because another program is writing to it%s", NULL);
        return fail(d, V4L2O_ERR_NOT_OUTPUT, err, errlen,
                    "not a video output device (driver '%s' offers no VIDEO_OUTPUT)", d->driver);
    }
    if (io == V4L2O_IO_AUTO)
        io = (caps & V4L2_CAP_READWRITE) ? V4L2O_IO_WRITE : V4L2O_IO_MMAP;
    if (io == V4L2O_IO_WRITE && !(caps & V4L2_CAP_READWRITE))
        return fail(d, V4L2O_ERR_NOT_OUTPUT, err, errlen,
                    "driver '%s' has no write() I/O (use --io mmap)", d->driver);
    if (io == V4L2O_IO_MMAP && !(caps & V4L2_CAP_STREAMING))
        return fail(d, V4L2O_ERR_NOT_OUTPUT, err, errlen,
                    "driver '%s' has no streaming I/O (use --io write)", d->driver);
    d->io = io;

    /* A v4l2loopback device that already has a negotiated format is being written by another
     * program (or keeps the format of an earlier one); say so rather than mixing two streams. */
    struct v4l2_format cur;
    memset(&cur, 0, sizeof cur);
    cur.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    int busy_hint = loopback && xioctl(fd, VIDIOC_G_FMT, &cur) == 0;

    struct v4l2_format fmt;
    memset(&fmt, 0, sizeof fmt);
    fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    fmt.fmt.pix.width = width;
    fmt.fmt.pix.height = height;
    fmt.fmt.pix.pixelformat = fourcc;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    fmt.fmt.pix.bytesperline = packed_bpl;
    fmt.fmt.pix.sizeimage = packed_bpl * height;
    fmt.fmt.pix.colorspace = (fourcc == V4L2_PIX_FMT_YUYV) ? V4L2_COLORSPACE_SMPTE170M
                                                           : V4L2_COLORSPACE_SRGB;
    if (xioctl(fd, VIDIOC_S_FMT, &fmt) != 0) {
        int e = errno;
        if (e == EBUSY)
            return fail(d, V4L2O_ERR_OPEN, err, errlen,
                        "format cannot be set: %s", v4l2o_strerror(e));
        if (e == ENODEV || e == EIO)
            return fail(d, V4L2O_ERR_GONE, err, errlen, "VIDIOC_S_FMT: %s", v4l2o_strerror(e));
        return fail(d, V4L2O_ERR_FORMAT, err, errlen, "the driver refused the format: %s",
                    strerror(e));
    }
    char want[5], got[5];
    v4l2o_fourcc_str(fourcc, want);
    v4l2o_fourcc_str(fmt.fmt.pix.pixelformat, got);
    if (fmt.fmt.pix.pixelformat != fourcc || fmt.fmt.pix.width != width ||
        fmt.fmt.pix.height != height) {
        char msg[200];
        snprintf(msg, sizeof msg, "%s %ux%u requested, driver '%s' gave %s %ux%u", want, width,
                 height, d->driver, got, fmt.fmt.pix.width, fmt.fmt.pix.height);
        if (busy_hint)
            return fail(d, V4L2O_ERR_FORMAT, err, errlen,
                        "device busy: another writer has fixed its format (%s)", msg);
        return fail(d, V4L2O_ERR_FORMAT, err, errlen, "format not supported (%s)", msg);
    }
    if (busy_hint)
        fprintf(stderr, "qvr: warning: %s already had format %s %ux%u before we set it "
                        "(another writer, or a kept format)\n", path, got, width, height);
    uint32_t bpl = fmt.fmt.pix.bytesperline ? fmt.fmt.pix.bytesperline : packed_bpl;
    if (bpl < packed_bpl)
        return fail(d, V4L2O_ERR_FORMAT, err, errlen,
                    "driver row stride is shorter than a row of pixels%s", NULL);
    d->fourcc = fourcc;
    d->width = width;
    d->height = height;
    d->bytesperline = bpl;
    d->frame_bytes = (size_t)bpl * height;
    if (bpl != packed_bpl && io == V4L2O_IO_WRITE) {
        d->padded = calloc(1, d->frame_bytes);
        if (!d->padded)
            return fail(d, V4L2O_ERR_IO, err, errlen, "out of memory%s", NULL);
    }

    if (io == V4L2O_IO_MMAP) {
        v4l2o_error e = setup_mmap(d, err, errlen);
        if (e != V4L2O_OK)
            return e;
    } else if (loopback) {
        /* v4l2loopback 0.12.7 counts an opener as its writer only after VIDIOC_STREAMON on the
         * output queue, even on the write() path; without it, an exclusive_caps=1 device stays
         * neither output nor capture after we close, until the module is reloaded. Its
         * STREAMON needs no buffers; the call is skipped for other drivers, where it would. */
        int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        if (xioctl(fd, VIDIOC_STREAMON, &type) != 0) {
            int e = errno;
            return fail(d, e == ENODEV || e == EIO ? V4L2O_ERR_GONE : V4L2O_ERR_OPEN, err,
                        errlen, "VIDIOC_STREAMON failed: %s", v4l2o_strerror(e));
        }
    }
    if (fps > 0) { /* informational for readers (ffmpeg shows it); drivers may ignore it */
        struct v4l2_streamparm parm;
        memset(&parm, 0, sizeof parm);
        parm.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        uint32_t den = (uint32_t)(fps * 1000.0 + 0.5);
        parm.parm.output.timeperframe.numerator = 1000;
        parm.parm.output.timeperframe.denominator = den ? den : 1;
        (void)xioctl(fd, VIDIOC_S_PARM, &parm);
    }
    return V4L2O_OK;
}

static long ms_since(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long)(t.tv_sec - t0->tv_sec) * 1000 + (t.tv_nsec - t0->tv_nsec) / 1000000;
}

/* Copies a packed frame into a buffer of bytesperline rows (padding zeroed). */
static void pack_rows(const v4l2o_device *d, uint8_t *dst, const uint8_t *frame,
                      uint32_t packed_bpl)
{
    if (d->bytesperline == packed_bpl) {
        memcpy(dst, frame, d->frame_bytes);
        return;
    }
    for (uint32_t y = 0; y < d->height; y++) {
        memcpy(dst + (size_t)y * d->bytesperline, frame + (size_t)y * packed_bpl, packed_bpl);
        memset(dst + (size_t)y * d->bytesperline + packed_bpl, 0, d->bytesperline - packed_bpl);
    }
}

/* mmap streaming: take a never-used buffer or DQBUF one the driver is done with (waiting with
 * poll at most timeout_ms), fill it, QBUF it; STREAMON after the first. */
static v4l2o_error write_frame_mmap(v4l2o_device *d, const uint8_t *frame, uint32_t packed_bpl,
                                    char *err, size_t errlen)
{
    struct v4l2_buffer b;
    memset(&b, 0, sizeof b);
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (d->nfresh > 0) {
        b.index = d->nbuf - d->nfresh;
        d->nfresh--;
    } else {
        struct timespec t0;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (;;) {
            if (xioctl(d->fd, VIDIOC_DQBUF, &b) == 0)
                break;
            int e = errno;
            if (e != EAGAIN) {
                snprintf(err, errlen, "%s: VIDIOC_DQBUF failed: %s", d->path, v4l2o_strerror(e));
                return errno_kind(e);
            }
            long left = d->timeout_ms - ms_since(&t0);
            if (left <= 0) {
                snprintf(err, errlen, "%s: the device returned no buffer for %d ms; giving up",
                         d->path, d->timeout_ms);
                return V4L2O_ERR_TIMEOUT;
            }
            struct pollfd p = {.fd = d->fd, .events = POLLOUT};
            int pr = poll(&p, 1, (int)(left < 50 ? left : 50));
            if (pr > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLOUT)) {
                snprintf(err, errlen, "%s: %s", d->path, v4l2o_strerror(ENODEV));
                return V4L2O_ERR_GONE;
            }
        }
        if (b.index >= d->nbuf) {
            snprintf(err, errlen, "%s: the driver returned an unknown buffer", d->path);
            return V4L2O_ERR_IO;
        }
    }
    pack_rows(d, d->buf[b.index].start, frame, packed_bpl);
    b.bytesused = (uint32_t)d->frame_bytes;
    b.field = V4L2_FIELD_NONE;
    if (xioctl(d->fd, VIDIOC_QBUF, &b) != 0) {
        int e = errno;
        snprintf(err, errlen, "%s: VIDIOC_QBUF failed: %s", d->path, v4l2o_strerror(e));
        return errno_kind(e);
    }
    if (!d->streaming) {
        int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        if (xioctl(d->fd, VIDIOC_STREAMON, &type) != 0) {
            int e = errno;
            snprintf(err, errlen, "%s: VIDIOC_STREAMON failed: %s", d->path, v4l2o_strerror(e));
            return errno_kind(e);
        }
        d->streaming = 1;
    }
    return V4L2O_OK;
}

v4l2o_error v4l2o_write_frame(v4l2o_device *d, const uint8_t *frame, uint32_t packed_bpl,
                              char *err, size_t errlen)
{
    if (d->fd < 0) {
        snprintf(err, errlen, "%s: device is not open", d->path);
        return V4L2O_ERR_IO;
    }
    if (d->io == V4L2O_IO_MMAP)
        return write_frame_mmap(d, frame, packed_bpl, err, errlen);
    const uint8_t *buf = frame;
    if (d->padded) {
        for (uint32_t y = 0; y < d->height; y++)
            memcpy(d->padded + (size_t)y * d->bytesperline, frame + (size_t)y * packed_bpl,
                   packed_bpl);
        buf = d->padded;
    }
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) {
        ssize_t n = write(d->fd, buf, d->frame_bytes);
        if (n == (ssize_t)d->frame_bytes)
            return V4L2O_OK;
        if (n >= 0) {
            /* Writing the rest would make the reader see two frames of wrong length. */
            snprintf(err, errlen, "%s: short write (%zd of %zu bytes): the driver's buffer is "
                     "smaller than a frame", d->path, n, d->frame_bytes);
            return V4L2O_ERR_IO;
        }
        int e = errno;
        if (e == EINTR)
            continue;
        if (e == EAGAIN) {
            long left = d->timeout_ms - ms_since(&t0);
            if (left <= 0) {
                snprintf(err, errlen, "%s: the device accepted no frame for %d ms; giving up",
                         d->path, d->timeout_ms);
                return V4L2O_ERR_TIMEOUT;
            }
            struct pollfd p = {.fd = d->fd, .events = POLLOUT};
            int pr = poll(&p, 1, (int)(left < 50 ? left : 50)); /* re-try write at least 20/s */
            if (pr > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL))) {
                snprintf(err, errlen, "%s: %s", d->path, v4l2o_strerror(ENODEV));
                return V4L2O_ERR_GONE;
            }
            continue;
        }
        snprintf(err, errlen, "%s: write failed: %s", d->path, v4l2o_strerror(e));
        return errno_kind(e);
    }
}

void v4l2o_close(v4l2o_device *d)
{
    if (d->fd >= 0 && d->streaming) {
        int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        (void)xioctl(d->fd, VIDIOC_STREAMOFF, &type);
    }
    for (unsigned i = 0; i < d->nbuf; i++)
        if (d->buf[i].start)
            munmap(d->buf[i].start, d->buf[i].length);
    d->nbuf = 0;
    d->streaming = 0;
    if (d->fd >= 0)
        close(d->fd);
    d->fd = -1;
    free(d->padded);
    d->padded = NULL;
}
