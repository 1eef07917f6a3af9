/*
 * pixels.h - pixel conversions on the host: a double-precision premultiplied RGBA image (the
 * reference's output) plus a background to the core's pixel formats with the rounding qvr.h
 * documents, and the core's pixel formats to 8-bit PNG rows and to the --raw16 file layout.
 *
 * Rounding (qvr.h): composited x = min(1, max(0, C + bg (1 - A))) per channel;
 *   RGB888: floor(255 x + 0.5);  RGB565: floor(31 r + 0.5), floor(63 g + 0.5), floor(31 b + 0.5)
 *   packed R<<11 | G<<5 | B (native-endian uint16);  GRAY8: floor(255 Y + 0.5) with
 *   Y = 0.299 R + 0.587 G + 0.114 B (BT.601) of the composited colour;
 *   RGBA16: floor(65535 x + 0.5) of the premultiplied colour and alpha, clamped to [0,1], without
 *   background (native-endian uint16 x 4).
 */
#ifndef QVR_HOST_PIXELS_H
#define QVR_HOST_PIXELS_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

/** rgba: npix x 4 doubles (premultiplied, no background); bg: UQ0.16 (65535 = 1.0);
 *  out: npix x qvr_pixel_bytes(format) bytes. Returns 0, -1 for an unknown format. */
int pixels_from_double(const double *rgba, size_t npix, const uint16_t bg[3],
                       qvr_pixel_format format, void *out);

/** Core pixels (GRAY8, RGB565 or RGB888) to 8-bit PNG samples: GRAY8 -> 1 channel; RGB888 ->
 *  3; RGB565 -> 3, expanded by bit replication (r8 = r5<<3 | r5>>2, g8 = g6<<2 | g6>>4).
 *  out holds npix x 3 bytes. Returns the channel count, or 0 for another format. */
int pixels_to_png8(const void *pixels, size_t npix, qvr_pixel_format format, uint8_t *out);

/** RGBA16 native-endian pixels to the --raw16 layout: 16-bit little-endian per channel. */
void pixels_rgba16_to_le(const uint16_t *in, size_t npix, uint8_t *out);

#endif
