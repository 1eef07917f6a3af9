/*
 * v4l2_out.h - a V4L2 video output device, through linux/videodev2.h: the write() path, or mmap
 * streaming (REQBUFS/QBUF/DQBUF) for drivers whose write() is missing or broken (vivid on Linux
 * 6.1: its vb2 write emulation queues buffers with a payload of 0, which vivid rejects).
 *
 * v4l2o_open: open (non-blocking), VIDIOC_QUERYCAP (the device must offer VIDEO_OUTPUT and the
 * read/write I/O method now), VIDIOC_S_FMT, then checks what the driver really accepted:
 * v4l2loopback 0.12.7 silently substitutes another format (BGR4) for one it does not support,
 * and hands a second writer the format the first one negotiated. A different pixel format or size
 * is an error naming both. S_FMT's sizeimage is page-rounded by v4l2loopback, while every frame a
 * reader receives is exactly as long as the write() and ffmpeg drops frames that are not
 * bytesperline x height long: so a frame is always written as exactly bytesperline x height
 * bytes (rows padded if the driver's bytesperline exceeds the packed row).
 *
 * On v4l2loopback, VIDIOC_STREAMON is called on the output queue after S_FMT (0.12.7 treats an
 * opener as its writer only after it; see v4l2_out.c).
 *
 * Never hangs: the descriptor is non-blocking; when the driver says EAGAIN the writer waits with
 * poll() for at most timeout_ms and then gives up with a message. (v4l2loopback's poll() never
 * reports POLLOUT to a write()-path writer, so poll is used only after EAGAIN.)
 *
 * Errors come back as -1 with ONE line in err naming the device and the problem; errno values
 * that mean something specific for a video output are spelled out (v4l2o_strerror).
 */
#ifndef QVR_HOST_V4L2_OUT_H
#define QVR_HOST_V4L2_OUT_H

#include <stddef.h>
#include <stdint.h>

/** I/O method: auto = write() when the driver offers it, else mmap streaming. */
typedef enum { V4L2O_IO_AUTO = 0, V4L2O_IO_WRITE, V4L2O_IO_MMAP } v4l2o_io;

#define V4L2O_MAX_BUFFERS 4

typedef struct {
    int fd;
    v4l2o_io io;            /* the method in use (WRITE or MMAP) */
    struct {
        void *start;
        size_t length;
    } buf[V4L2O_MAX_BUFFERS]; /* mmap: the driver's buffers */
    unsigned nbuf;          /* mmap: buffers mapped */
    unsigned nfresh;        /* mmap: buffers never queued yet (used before any DQBUF) */
    int streaming;          /* mmap: STREAMON done */
    char path[256];
    char driver[32];        /* VIDIOC_QUERYCAP driver name, e.g. "v4l2 loopback" */
    char card[64];          /* card label */
    uint32_t fourcc;        /* accepted pixel format */
    uint32_t width, height; /* accepted size */
    uint32_t bytesperline;  /* accepted row stride */
    size_t frame_bytes;     /* bytesperline x height: the length of every write() */
    uint8_t *padded;        /* scratch frame when rows need padding (bytesperline > packed row) */
    int timeout_ms;         /* longest wait for the device to accept a frame */
} v4l2o_device;

/** Kinds of failure, for callers that react differently (and for the exit status). */
typedef enum {
    V4L2O_OK = 0,
    V4L2O_ERR_OPEN,      /* no such device, permission, busy at open */
    V4L2O_ERR_NOT_OUTPUT,/* not a V4L2 output device (or not writable now) */
    V4L2O_ERR_FORMAT,    /* format or size refused or substituted */
    V4L2O_ERR_GONE,      /* device removed or failed mid-stream (ENODEV, EIO, ENXIO) */
    V4L2O_ERR_TIMEOUT,   /* device did not accept a frame within timeout_ms */
    V4L2O_ERR_IO         /* any other write failure (EPIPE, short write, ...) */
} v4l2o_error;

/**
 * Opens path as a V4L2 output for frames of width x height in fourcc with row stride
 * packed_bpl (what the caller's frames use), sets the frame interval to 1/fps when fps > 0
 * (informational; ignored if the driver does not support it).
 */
v4l2o_error v4l2o_open(v4l2o_device *d, const char *path, v4l2o_io io, uint32_t fourcc,
                       uint32_t width, uint32_t height, uint32_t packed_bpl, double fps,
                       int timeout_ms, char *err, size_t errlen);

/** Parses an --io name (auto, write, mmap); 0, or -1. */
int v4l2o_io_parse(const char *name, v4l2o_io *out);

/** Writes one packed frame (height rows of packed_bpl bytes) as exactly frame_bytes bytes
 *  (write(): one call of that length; mmap: a buffer with bytesused = frame_bytes). */
v4l2o_error v4l2o_write_frame(v4l2o_device *d, const uint8_t *frame, uint32_t packed_bpl,
                              char *err, size_t errlen);

/** Closes the device (safe on a device that failed to open). */
void v4l2o_close(v4l2o_device *d);

/** A message for an errno seen on a video output (EBUSY, ENODEV, EIO, EPIPE, ...). */
const char *v4l2o_strerror(int errnum);

/** fourcc as 4 printable characters into buf[5]. */
const char *v4l2o_fourcc_str(uint32_t fourcc, char buf[5]);

#endif
