/*
 * compare.h - `qvr compare A.rgba B.rgba --size WxH [--json]`: the error between two --raw16
 * images (premultiplied RGBA, 16-bit little-endian per channel).
 */
#ifndef QVR_HOST_COMPARE_H
#define QVR_HOST_COMPARE_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    double max_lsb8;   /* max |a - b| in 8-bit LSB (1/255 of full scale) */
    double rmse_lsb8;  /* root mean square error in 8-bit LSB */
    double psnr_db;    /* 10 log10(1 / MSE), values in [0,1]; INFINITY when identical */
} compare_metrics;

/** Metrics per channel (R, G, B, A) and overall ([4]) for two RGBA16 images of npix pixels
 *  in the --raw16 byte layout. */
void compare_rgba16_le(const uint8_t *a, const uint8_t *b, size_t npix, compare_metrics m[5]);

/** The command; returns the exit status (0, or 2 on bad usage or input). */
int compare_main(int argc, char **argv);

#endif
