/*
 * strip_sink.c - the host's strip sink (see strip_sink.h).
 */
#include "render/strip_sink.h"

#include <string.h>

bool strip_sink_copy(void *user, uint32_t y0, uint32_t rows, const void *pixels,
                     size_t stride_bytes)
{
    const strip_image *im = user;
    if (y0 > im->height || rows > im->height - y0 || stride_bytes < im->row_bytes)
        return false;
    for (uint32_t r = 0; r < rows; r++)
        memcpy(im->image + (size_t)(y0 + r) * im->row_bytes,
               (const uint8_t *)pixels + (size_t)r * stride_bytes, im->row_bytes);
    return true;
}
