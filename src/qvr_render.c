/*
 * qvr_render.c - the frame loop: rays for the pixels inside the projected bounding box, pixel
 * conversion to the output format, and strips handed to the sink.
 */
#include "qvr_internal.h"

#if QVR_ENABLE_DITHER
/* 4x4 ordered-dither thresholds (Bayer), in 16ths. */
static const uint8_t qvr__bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
#endif

/* round(x * scale) for x in UQ1.31 (0..1), with threshold thr (UQ1.31; 2^30 = rounding). */
static inline uint32_t qvr__quantise(uint32_t x, uint32_t scale, uint32_t thr)
{
    uint32_t q = (uint32_t)((qvr__umul64(x, scale) + thr) >> 31);
    return q > scale ? scale : q;
}

static void qvr__write_pixel(const qvr_context *ctx, const uint32_t bg31[3], const qvr_ray_result *r,
                             uint32_t px, uint32_t py, uint8_t *dst)
{
    const qvr_render_config *cfg = &ctx->cfg;
    uint32_t c[3] = {r->c[0], r->c[1], r->c[2]};
    const uint32_t T = r->T, A = QVR_UQ31_ONE - T;
    if (cfg->method == QVR_METHOD_SABELLA) {
        /* B = (1 - T) / tau, grey, capped at 1 */
        uint64_t b = ((uint64_t)A << 16) / (uint32_t)cfg->sabella_tau;
        uint32_t g = b > QVR_UQ31_ONE ? QVR_UQ31_ONE : (uint32_t)b;
        c[0] = c[1] = c[2] = g;
    }
    if (cfg->format == QVR_PIXEL_RGBA16) {
        uint16_t *o = (uint16_t *)(void *)dst;
        for (int ch = 0; ch < 3; ch++) o[ch] = (uint16_t)qvr__quantise(c[ch], 65535u, 1u << 30);
        o[3] = (uint16_t)qvr__quantise(A, 65535u, 1u << 30);
        return;
    }
    uint32_t x[3];
    for (int ch = 0; ch < 3; ch++) {
        uint32_t v = c[ch] + qvr__mul_uq31(bg31[ch], T);
        x[ch] = v > QVR_UQ31_ONE ? QVR_UQ31_ONE : v;
    }
    switch (cfg->format) {
    case QVR_PIXEL_GRAY8: {
        uint64_t y = (qvr__umul64(x[0], 19595u) + qvr__umul64(x[1], 38470u) + qvr__umul64(x[2], 7471u)) >> 16;
        dst[0] = (uint8_t)qvr__quantise((uint32_t)y, 255u, 1u << 30);
        break;
    }
    case QVR_PIXEL_RGB565: {
        uint32_t thr = 1u << 30;
#if QVR_ENABLE_DITHER
        if (cfg->dither) thr = (2u * qvr__bayer4[py & 3][px & 3] + 1u) << 26;
#endif
        uint32_t v = (qvr__quantise(x[0], 31u, thr) << 11) | (qvr__quantise(x[1], 63u, thr) << 5) |
                     qvr__quantise(x[2], 31u, thr);
        *(uint16_t *)(void *)dst = (uint16_t)v;
        break;
    }
    default:
        dst[0] = (uint8_t)qvr__quantise(x[0], 255u, 1u << 30);
        dst[1] = (uint8_t)qvr__quantise(x[1], 255u, 1u << 30);
        dst[2] = (uint8_t)qvr__quantise(x[2], 255u, 1u << 30);
        break;
    }
    (void)px;
    (void)py;
}

qvr_status qvr_render(qvr_context *ctx, const qvr_camera *cam, qvr_sink_fn sink, void *user,
                      qvr_stats *stats)
{
    if (!ctx || !cam || !sink) return QVR_ERR_NULL;
    if (ctx->magic != QVR__MAGIC || !ctx->tf_ready) return QVR_ERR_STATE;
    qvr_stats local;
    qvr_stats *st = stats ? stats : &local;
    st->rays_cast = st->pixels_skipped = st->rays_terminated_early = 0;
    st->samples = st->cells_visited = st->blocks_leapt = 0;
    qvr_frame fr;
    qvr_status s = qvr__frame_setup(ctx, cam, &fr);
    if (s != QVR_OK) return s;
    const qvr_render_config *cfg = &ctx->cfg;
    const uint32_t W = cfg->width, H = cfg->height, bpp = qvr_pixel_bytes(cfg->format);
    if (ctx->tf_alpha_step) {
        /* Every full uniform step has the same length in unit distances, so its opacity per
         * TF entry is tabulated once (and kept while the TF and step stay the same). */
        uint64_t ds_q32 = ctx->uniform_ds_q32;
        if (!ctx->alpha_step_valid || ctx->alpha_step_ds_q32 != ds_q32) {
            const qvr__len ds = qvr__len_from_u64(ds_q32, 32);
            const uint32_t entries = (1u << ctx->tf_log2) + 1u;
            for (uint32_t i = 0; i < entries; i++)
                ctx->tf_alpha_step[i] = qvr__alpha(ctx->tf_sigma[i], ds);
            ctx->alpha_step_ds_q32 = ds_q32;
            ctx->alpha_step_valid = true;
        }
    }
    uint32_t bg31[3];
    for (int ch = 0; ch < 3; ch++)
        bg31[ch] = (uint32_t)(((uint64_t)cfg->background[ch] << 31) / 65535u);
    const size_t stride = (size_t)W * bpp;
    const qvr_ray_result empty = {{0, 0, 0}, QVR_UQ31_ONE};
    uint32_t y0 = 0, rows = 0;
    for (uint32_t py = 0; py < H; py++) {
        uint8_t *row = ctx->strip + (size_t)rows * stride;
        bool row_in = (int32_t)py >= fr.py0 && (int32_t)py <= fr.py1;
        for (uint32_t px = 0; px < W; px++) {
            qvr_ray_result r = empty;
            if (row_in && (int32_t)px >= fr.px0 && (int32_t)px <= fr.px1) {
                qvr_ray ray;
                if (qvr__ray_setup(&fr, px, py, W, H, &ray)) qvr__cast(ctx, &ray, &r, st);
            } else {
                st->pixels_skipped++;
            }
            qvr__write_pixel(ctx, bg31, &r, px, py, row + (size_t)px * bpp);
        }
        rows++;
        if (rows == cfg->strip_rows || py + 1 == H) {
            if (!sink(user, y0, rows, ctx->strip, stride)) return QVR_ERR_SINK_ABORT;
            y0 += rows;
            rows = 0;
        }
    }
    return QVR_OK;
}
