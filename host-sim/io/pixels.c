/*
 * pixels.c - host pixel conversions (rounding rules in pixels.h, from qvr.h).
 */
#include "io/pixels.h"

#include <math.h>
#include <string.h>

static double clamp01(double x)
{
    return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

/* floor(m x + 0.5) for x in [0,1]: round half up. */
static unsigned round_scale(double x, double m)
{
    return (unsigned)floor(m * x + 0.5);
}

int pixels_from_double(const double *rgba, size_t npix, const uint16_t bg[3],
                       qvr_pixel_format format, void *out)
{
    const double bgd[3] = {bg[0] / 65535.0, bg[1] / 65535.0, bg[2] / 65535.0};
    for (size_t i = 0; i < npix; i++) {
        const double *p = rgba + 4 * i;
        if (format == QVR_PIXEL_RGBA16) {
            uint16_t q[4];
            for (int c = 0; c < 4; c++)
                q[c] = (uint16_t)round_scale(clamp01(p[c]), 65535.0);
            memcpy((uint8_t *)out + 8 * i, q, sizeof q);
            continue;
        }
        double x[3];
        for (int c = 0; c < 3; c++)
            x[c] = clamp01(p[c] + bgd[c] * (1.0 - p[3]));
        switch (format) {
        case QVR_PIXEL_RGB888:
            for (int c = 0; c < 3; c++)
                ((uint8_t *)out)[3 * i + c] = (uint8_t)round_scale(x[c], 255.0);
            break;
        case QVR_PIXEL_GRAY8:
            ((uint8_t *)out)[i] =
                (uint8_t)round_scale(clamp01(0.299 * x[0] + 0.587 * x[1] + 0.114 * x[2]), 255.0);
            break;
        case QVR_PIXEL_RGB565: {
            uint16_t v = (uint16_t)((round_scale(x[0], 31.0) << 11) |
                                    (round_scale(x[1], 63.0) << 5) | round_scale(x[2], 31.0));
            memcpy((uint8_t *)out + 2 * i, &v, 2);
            break;
        }
        default:
            return -1;
        }
    }
    return 0;
}

int pixels_to_png8(const void *pixels, size_t npix, qvr_pixel_format format, uint8_t *out)
{
    switch (format) {
    case QVR_PIXEL_GRAY8:
        memcpy(out, pixels, npix);
        return 1;
    case QVR_PIXEL_RGB888:
        memcpy(out, pixels, npix * 3);
        return 3;
    case QVR_PIXEL_RGB565:
        for (size_t i = 0; i < npix; i++) {
            uint16_t v;
            memcpy(&v, (const uint8_t *)pixels + 2 * i, 2);
            unsigned r = v >> 11, g = (v >> 5) & 63u, b = v & 31u;
            out[3 * i + 0] = (uint8_t)((r << 3) | (r >> 2));
            out[3 * i + 1] = (uint8_t)((g << 2) | (g >> 4));
            out[3 * i + 2] = (uint8_t)((b << 3) | (b >> 2));
        }
        return 3;
    default:
        return 0;
    }
}

void pixels_rgba16_to_le(const uint16_t *in, size_t npix, uint8_t *out)
{
    for (size_t i = 0; i < 4 * npix; i++) {
        out[2 * i] = (uint8_t)(in[i] & 0xff);
        out[2 * i + 1] = (uint8_t)(in[i] >> 8);
    }
}
