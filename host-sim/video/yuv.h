/*
 * yuv.h - the pixel formats `qvr stream` writes to a V4L2 device, and the conversions from the
 * core's pixel formats to them.
 *
 * Each stream format is rendered by the core in the format closest to it, then converted:
 *   yuyv    (V4L2 YUYV, 'YUYV', 2 bytes/pixel)   from the core's RGB888, BT.601 limited range:
 *   rgb24   (V4L2 RGB24, 'RGB3', 3 bytes R,G,B)  the core's RGB888 unchanged
 *   grey    (V4L2 GREY, 'GREY', 1 byte)          the core's GRAY8 unchanged (full-range BT.601
 *                                                luma of the composited colour, qvr.h)
 *   rgb565  (V4L2 RGB565, 'RGBP', 2 bytes)       the core's RGB565 (the framebuffer format, with
 *                                                the core's own rounding and optional dither),
 *                                                stored little-endian as V4L2 defines it
 *
 * RGB888 -> YUYV (BT.601, limited "studio" range: Y in [16,235], Cb and Cr in [16,240]).
 * The matrix is BT.601's (Kr = 0.299, Kb = 0.114) scaled by 219/255 for Y and 224/255 for
 * chroma, in units of 1/256, each coefficient rounded to the nearest integer and each row
 * adjusted so that white maps to Y = 235 and grey has chroma exactly 128:
 *   Y  = 16  + ((  66 R + 129 G +  25 B + 128) >> 8)
 *   Cb = 128 + (( -38 R -  74 G + 112 B + 128) >> 8)
 *   Cr = 128 + (( 112 R -  94 G -  18 B + 128) >> 8)
 * (the integer form used e.g. by Microsoft's "Converting 8-bit YUV formats"). The +128 before the
 * shift rounds half up. YUYV carries one Cb,Cr pair per two horizontal pixels: it is computed
 * from the SUM of the pair's R, G and B, with the same coefficients and one more bit of shift:
 *   Cb = 128 + ((-38 (R0+R1) - 74 (G0+G1) + 112 (B0+B1) + 256) >> 9), and likewise Cr,
 * i.e. the chroma of the pair's mean colour, rounded once. To keep the shifts on non-negative
 * numbers (a right shift of a negative int is implementation-defined in C), the offsets are
 * folded in before shifting: Cb = (sum + 128*512 + 256) >> 9; the sum is never below -57120, so
 * the shifted value is non-negative. Against the exact BT.601 values (16 + 219 Y'/255 etc. in
 * double), over all 2^24 colours, Y is within 0.76 LSB and Cb, Cr within 0.99 LSB (coefficient
 * quantisation plus the final rounding); the test asserts <= 1 LSB for every colour.
 * The 4:2:2 layout needs an even width; odd widths are refused (yuv_check_size).
 */
#ifndef QVR_HOST_YUV_H
#define QVR_HOST_YUV_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

typedef enum { YUV_PIX_YUYV = 0, YUV_PIX_RGB24, YUV_PIX_GREY, YUV_PIX_RGB565 } yuv_pix;

/** The names --pix accepts, for messages. */
#define YUV_PIX_NAMES "yuyv, rgb24, grey, rgb565"

/** Parses a --pix name (yuyv, rgb24, grey or gray, rgb565); 0, or -1 for an unknown name. */
int yuv_pix_parse(const char *name, yuv_pix *out);

/** The canonical name of a format ("yuyv", ...). */
const char *yuv_pix_name(yuv_pix p);

/** The V4L2 fourcc of a format (V4L2_PIX_FMT_YUYV, _RGB24, _GREY, _RGB565). */
uint32_t yuv_pix_fourcc(yuv_pix p);

/** Bytes per pixel of a stream format (2, 3, 1, 2). */
uint32_t yuv_pix_bytes(yuv_pix p);

/** The core format the stream format is converted from. */
qvr_pixel_format yuv_pix_core_format(yuv_pix p);

/** 0 if a frame of w x h can be carried in format p; -1 with one line in err (odd width for
 *  yuyv, zero size). */
int yuv_check_size(yuv_pix p, uint32_t w, uint32_t h, char *err, size_t errlen);

/** One RGB888 pixel pair to YUYV bytes Y0 Cb Y1 Cr (the matrix above). */
void yuv_pair_to_yuyv(const uint8_t rgb0[3], const uint8_t rgb1[3], uint8_t out[4]);

/**
 * Converts a tightly packed w x h frame in the core format yuv_pix_core_format(p) (native-endian
 * uint16 for RGB565) to format p, tightly packed (w * yuv_pix_bytes(p) bytes per row) into out.
 * The size must have passed yuv_check_size.
 */
void yuv_convert(yuv_pix p, const void *core_pixels, uint32_t w, uint32_t h, uint8_t *out);

#endif
