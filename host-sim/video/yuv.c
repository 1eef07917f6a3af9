/*
 * yuv.c - stream pixel formats and conversions (see yuv.h for the matrix and the rounding).
 */
#include "video/yuv.h"

#include <linux/videodev2.h>
#include <stdio.h>
#include <string.h>

int yuv_pix_parse(const char *name, yuv_pix *out)
{
    static const struct {
        const char *name;
        yuv_pix pix;
    } names[] = {{"yuyv", YUV_PIX_YUYV},   {"rgb24", YUV_PIX_RGB24}, {"grey", YUV_PIX_GREY},
                 {"gray", YUV_PIX_GREY},   {"rgb565", YUV_PIX_RGB565}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        if (strcmp(name, names[i].name) == 0) {
            *out = names[i].pix;
            return 0;
        }
    }
    return -1;
}

const char *yuv_pix_name(yuv_pix p)
{
    switch (p) {
    case YUV_PIX_YUYV: return "yuyv";
    case YUV_PIX_RGB24: return "rgb24";
    case YUV_PIX_GREY: return "grey";
    case YUV_PIX_RGB565: return "rgb565";
    }
    return "?";
}

uint32_t yuv_pix_fourcc(yuv_pix p)
{
    switch (p) {
    case YUV_PIX_YUYV: return V4L2_PIX_FMT_YUYV;
    case YUV_PIX_RGB24: return V4L2_PIX_FMT_RGB24;
    case YUV_PIX_GREY: return V4L2_PIX_FMT_GREY;
    case YUV_PIX_RGB565: return V4L2_PIX_FMT_RGB565;
    }
    return 0;
}

uint32_t yuv_pix_bytes(yuv_pix p)
{
    switch (p) {
    case YUV_PIX_YUYV: return 2;
    case YUV_PIX_RGB24: return 3;
    case YUV_PIX_GREY: return 1;
    case YUV_PIX_RGB565: return 2;
    }
    return 0;
}

qvr_pixel_format yuv_pix_core_format(yuv_pix p)
{
    switch (p) {
    case YUV_PIX_GREY: return QVR_PIXEL_GRAY8;
    case YUV_PIX_RGB565: return QVR_PIXEL_RGB565;
    case YUV_PIX_YUYV:
    case YUV_PIX_RGB24: break;
    }
    return QVR_PIXEL_RGB888;
}

int yuv_check_size(yuv_pix p, uint32_t w, uint32_t h, char *err, size_t errlen)
{
    if (w == 0 || h == 0) {
        snprintf(err, errlen, "frame size %ux%u is empty", w, h);
        return -1;
    }
    if (p == YUV_PIX_YUYV && (w & 1u)) {
        snprintf(err, errlen,
                 "--pix yuyv needs an even width (4:2:2 shares chroma between pixel pairs); "
                 "width %u is odd: use %u or %u, or another --pix", w, w - 1, w + 1);
        return -1;
    }
    return 0;
}

void yuv_pair_to_yuyv(const uint8_t rgb0[3], const uint8_t rgb1[3], uint8_t out[4])
{
    const int32_t r0 = rgb0[0], g0 = rgb0[1], b0 = rgb0[2];
    const int32_t r1 = rgb1[0], g1 = rgb1[1], b1 = rgb1[2];
    /* Luma sums are non-negative, so the shifts are plain divisions rounding half up. */
    out[0] = (uint8_t)(16 + ((66 * r0 + 129 * g0 + 25 * b0 + 128) >> 8));
    out[2] = (uint8_t)(16 + ((66 * r1 + 129 * g1 + 25 * b1 + 128) >> 8));
    const int32_t rs = r0 + r1, gs = g0 + g1, bs = b0 + b1;
    /* 128 << 9 = 65536 folds the chroma offset in before the shift; the weighted sums lie in
     * [-57120, 57120], so the shifted operand is positive. */
    out[1] = (uint8_t)((-38 * rs - 74 * gs + 112 * bs + 65536 + 256) >> 9);
    out[3] = (uint8_t)((112 * rs - 94 * gs - 18 * bs + 65536 + 256) >> 9);
}

void yuv_convert(yuv_pix p, const void *core_pixels, uint32_t w, uint32_t h, uint8_t *out)
{
    const size_t npix = (size_t)w * h;
    switch (p) {
    case YUV_PIX_RGB24:
        memcpy(out, core_pixels, npix * 3);
        return;
    case YUV_PIX_GREY:
        memcpy(out, core_pixels, npix);
        return;
    case YUV_PIX_RGB565: {
        const uint16_t *in = core_pixels;
        for (size_t i = 0; i < npix; i++) { /* V4L2 RGB565 is little-endian in memory */
            out[2 * i] = (uint8_t)(in[i] & 0xffu);
            out[2 * i + 1] = (uint8_t)(in[i] >> 8);
        }
        return;
    }
    case YUV_PIX_YUYV: {
        const uint8_t *in = core_pixels;
        for (size_t i = 0; i + 1 < npix; i += 2) /* w is even: pairs never straddle rows */
            yuv_pair_to_yuyv(in + 3 * i, in + 3 * (i + 1), out + 2 * i);
        return;
    }
    }
}
