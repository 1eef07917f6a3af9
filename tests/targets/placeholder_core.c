/* TEMPORARY placeholder for the core API until src/*.c lands; deleted afterwards. */
#include "qvr.h"
typedef struct { const qvr_volume *vol; qvr_render_config cfg; unsigned char *strip; } ph_ctx;
static ph_ctx ph;
#define ctx (&ph)
qvr_render_config qvr_config_default(uint32_t w, uint32_t h)
{ qvr_render_config c = {0}; c.width = w; c.height = h; c.strip_rows = 8; c.step = 65536; c.ert = QVR_ERT_DEFAULT; return c; }
qvr_camera qvr_camera_default(void) { qvr_camera c = {0}; return c; }
uint32_t qvr_pixel_bytes(qvr_pixel_format f) { return f == QVR_PIXEL_GRAY8 ? 1 : f == QVR_PIXEL_RGB565 ? 2 : f == QVR_PIXEL_RGB888 ? 3 : f == QVR_PIXEL_RGBA16 ? 8 : 0; }
size_t qvr_mem_required(const qvr_volume *v, const qvr_render_config *c) { (void)v; return (size_t)c->width * qvr_pixel_bytes(c->format) * c->strip_rows + 64; }
size_t qvr_context_size(void) { return sizeof(qvr_context); }
qvr_status qvr_init(qvr_context *c0, void *mem, size_t n, const qvr_volume *v, const qvr_render_config *c)
{ (void)c0; (void)n; ctx->vol = v; ctx->cfg = *c; ctx->strip = mem; return QVR_OK; }
qvr_status qvr_set_tf(qvr_context *c0, const qvr_tf_point *p, size_t n) { (void)c0; (void)p; (void)n; return QVR_OK; }
qvr_status qvr_render(qvr_context *c0, const qvr_camera *cam, qvr_sink_fn sink, void *user, qvr_stats *st)
{
    (void)cam; (void)c0;
    const qvr_volume *v = ctx->vol; const qvr_render_config *c = &ctx->cfg;
    uint32_t bpp = qvr_pixel_bytes(c->format);
    for (uint32_t y0 = 0; y0 < c->height; y0 += c->strip_rows) {
        uint32_t rows = c->height - y0 < c->strip_rows ? c->height - y0 : c->strip_rows;
        for (uint32_t r = 0; r < rows; r++)
            for (uint32_t x = 0; x < c->width; x++) {
                uint32_t i = x * v->nx / c->width, j = (y0 + r) * v->ny / c->height, k = v->nz / 2;
                uint32_t idx = i + v->nx * (j + v->ny * k);
                uint32_t val = v->type == QVR_VOXEL_U8 ? ((const uint8_t *)v->voxels)[idx] : ((const uint16_t *)v->voxels)[idx] >> 8;
                unsigned char *px = ctx->strip + ((size_t)r * c->width + x) * bpp;
                for (uint32_t b = 0; b < bpp; b++) px[b] = (unsigned char)(val + b);
                if (bpp == 2) *(uint16_t *)(void *)px = (uint16_t)(val * 257u);
            }
        if (st) st->samples += rows * c->width;
        if (!sink(user, y0, rows, ctx->strip, (size_t)c->width * bpp)) return QVR_ERR_SINK_ABORT;
    }
    return QVR_OK;
}
const char *qvr_status_str(qvr_status s) { return s == QVR_OK ? "ok" : "error"; }
