/*
 * render.c - renders through the core's public API into a tightly packed image, with exactly
 * sized heap buffers (working memory, context, image) so ASan sees any overrun, and a sink that
 * asserts the strip protocol: strips arrive top first, contiguous, never more rows than
 * strip_rows, inside the image, with a stride that holds a row.
 */
#include <stdlib.h>
#include <string.h>

#include "stress.h"

typedef struct {
    unsigned char *out;
    uint32_t width, height, strip_rows, bpp, next_row;
    stress_core_result *res;
} sink_state;

static void protocol_error(stress_core_result *r, const char *msg, uint32_t y0, uint32_t rows)
{
    if (r->protocol_errors++ == 0)
        snprintf(r->protocol_msg, sizeof r->protocol_msg, "%s (y0=%u rows=%u)", msg, y0, rows);
}

static bool capture_sink(void *user, uint32_t y0, uint32_t rows, const void *pixels, size_t stride)
{
    sink_state *s = (sink_state *)user;
    if (pixels == NULL) { protocol_error(s->res, "sink got NULL pixels", y0, rows); return true; }
    if (y0 != s->next_row) protocol_error(s->res, "strip out of order", y0, rows);
    if (rows == 0 || rows > s->strip_rows) protocol_error(s->res, "strip rows out of range", y0, rows);
    if ((uint64_t)y0 + rows > s->height) { protocol_error(s->res, "strip past the image", y0, rows); return true; }
    if (stride < (size_t)s->width * s->bpp) { protocol_error(s->res, "stride below a row", y0, rows); return true; }
    for (uint32_t r = 0; r < rows; r++)
        memcpy(s->out + (size_t)(y0 + r) * s->width * s->bpp,
               (const unsigned char *)pixels + (size_t)r * stride, (size_t)s->width * s->bpp);
    s->next_row = y0 + rows;
    return true;
}

unsigned char stress_poison = 0xA5;

stress_core_result stress_render_core(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                                      const qvr_camera *cam, const qvr_render_config *cfg,
                                      void *out)
{
    stress_core_result res;
    memset(&res, 0, sizeof res);
    size_t need = qvr_mem_required(vol, cfg);
    if (need == 0) {
        /* invalid arguments (documented): qvr_init says which, and must not touch memory */
        qvr_context *c0 = (qvr_context *)malloc(qvr_context_size());
        unsigned char guard[16];
        res.status = qvr_init(c0, guard, 0, vol, cfg);
        if (res.status == QVR_OK) res.status = QVR_ERR_MEM; /* mem_required said invalid */
        free(c0);
        return res;
    }
    void *mem = malloc(need);
    qvr_context *ctx = (qvr_context *)malloc(qvr_context_size());
    if (!mem || !ctx) { free(mem); free(ctx); res.status = QVR_ERR_MEM; return res; }
    /* poisoned working memory and context: a core that reads memory it never wrote gives
     * different images for different poisons (checks.c renders the strip variant with another) */
    memset(mem, stress_poison, need);
    memset(ctx, stress_poison ^ 0xFF, qvr_context_size());
    res.status = qvr_init(ctx, mem, need, vol, cfg);
    if (res.status == QVR_OK) res.status = qvr_set_tf(ctx, tf, tf_n);
    if (res.status == QVR_OK) {
        sink_state st = {(unsigned char *)out, cfg->width, cfg->height, cfg->strip_rows,
                         qvr_pixel_bytes(cfg->format), 0, &res};
        res.status = qvr_render(ctx, cam, capture_sink, &st, &res.stats);
        if (res.status == QVR_OK && st.next_row != cfg->height)
            protocol_error(&res, "strips do not cover the image", st.next_row, 0);
    }
    free(ctx);
    free(mem);
    return res;
}
