/*
 * strip_sink.h - the one strip sink of the host: the core hands finished strips (rows
 * [y0, y0+rows) in the configured pixel format) to a sink; this one copies them into a whole,
 * tightly packed image. The render pool (render_pool.c) uses it for every worker (the rows of
 * different workers' chunks are disjoint, so no lock is needed).
 */
#ifndef QVR_HOST_STRIP_SINK_H
#define QVR_HOST_STRIP_SINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/** The image a strip_sink_copy fills: height rows of row_bytes bytes, tightly packed. */
typedef struct {
    uint8_t *image;
    size_t row_bytes;
    uint32_t height;
} strip_image;

/** A qvr sink (user = a strip_image): copies the strip's rows into the image. Returns false,
 *  aborting the frame, for rows outside the image or a stride shorter than a row. */
bool strip_sink_copy(void *user, uint32_t y0, uint32_t rows, const void *pixels,
                     size_t stride_bytes);

#endif
