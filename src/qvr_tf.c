/*
 * qvr_tf.c - transfer-function tables.
 *
 * The TF is sampled at N+1 table positions (N = 256 for u8: one per value; N = 2^QVR_TF16_LOG2
 * for u16: position i is value i * 2^(16 - QVR_TF16_LOG2)), and is linear between positions.
 * For u8 data whose control points sit on integer values this is the TF exactly; for u16 data
 * features narrower than one table interval (16 values by default) are smoothed out.
 *
 * Per entry: extinction sigma = -ln(1 - alpha) per unit distance (UQ4.28, alpha clamped to
 * 1 - 2^-16), colour (UQ1.15), alpha (UQ0.16, for MIP). For the cell scheme also the integrals
 * S(i) = int_0^i sigma and K_c(i) = int_0^i c*sigma over table positions (trapezoids of the
 * linear pieces), in UQ36.28 (uint64, the full precision of sigma even for faint segments): a
 * segment's mean extinction and colour are differences of them.
 */
#include "qvr_internal.h"

uint32_t qvr__tf_entries(const qvr_volume *vol)
{
    return vol->type == QVR_VOXEL_U8 ? 256u : (1u << QVR_TF16_LOG2);
}

/* Linear interpolation of one channel between control points a and b at value v (UQ24.8). */
static uint32_t qvr__lerp_channel(uint32_t va, uint32_t ca, uint32_t vb, uint32_t cb, uint32_t v)
{
    if (vb == va) return cb;
    int64_t num = (int64_t)((int64_t)cb - (int64_t)ca) * (int64_t)(v - va);
    int64_t den = (int64_t)(vb - va);
    int64_t q = num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
    return (uint32_t)((int64_t)ca + q);
}

static void qvr__tf_eval(const qvr_tf_point *p, size_t n, uint32_t v, uint32_t out[4])
{
    if (v <= p[0].value) { out[0] = p[0].r; out[1] = p[0].g; out[2] = p[0].b; out[3] = p[0].a; return; }
    if (v >= p[n - 1].value) {
        out[0] = p[n - 1].r; out[1] = p[n - 1].g; out[2] = p[n - 1].b; out[3] = p[n - 1].a;
        return;
    }
    size_t i = 0;
    while (i + 1 < n && p[i + 1].value <= v) i++;
    const qvr_tf_point *a = &p[i], *b = &p[i + 1];
    out[0] = qvr__lerp_channel(a->value, a->r, b->value, b->r, v);
    out[1] = qvr__lerp_channel(a->value, a->g, b->value, b->g, v);
    out[2] = qvr__lerp_channel(a->value, a->b, b->value, b->b, v);
    out[3] = qvr__lerp_channel(a->value, a->a, b->value, b->a, v);
}

static void qvr__build_integrals(qvr_context *ctx, uint32_t entries)
{
    if (!ctx->tf_sigma_int) return;
    for (uint32_t i = 0; i < 3 * entries; i++)
        ctx->tf_color_sigma[i] = (uint32_t)(qvr__umul64(ctx->tf_sigma[i / 3], ctx->tf_color[i]) >> 15);
    uint64_t s = 0, k[3] = {0, 0, 0}; /* twice the trapezoid sums, UQ36.28 */
    for (uint32_t i = 0; i < entries; i++) {
        ctx->tf_sigma_int[i] = (s + 1u) >> 1;
        for (int c = 0; c < 3; c++) ctx->tf_color_int[3 * i + c] = (k[c] + 1u) >> 1;
        if (i + 1 < entries) {
            s += (uint64_t)ctx->tf_sigma[i] + ctx->tf_sigma[i + 1];
            for (int c = 0; c < 3; c++)
                k[c] += (uint64_t)ctx->tf_color_sigma[3 * i + c] + ctx->tf_color_sigma[3 * (i + 1) + c];
        }
    }
}

/* Sabella's extinction table: sigma_i = min(tau * rho_i^gamma, 16 ln 2), UQ4.28, with
 * rho_i = v_i / f_max for the entry's value v_i (capped at 1 beyond f_max). */
static void qvr__build_sabella(qvr_context *ctx, uint32_t entries)
{
    const uint32_t sigma_max = 0xB17217F8u; /* 16 ln 2 in UQ4.28 (11.09) */
    const uint32_t f_max = ctx->vol.type == QVR_VOXEL_U8 ? 255u : 65535u;
    for (uint32_t i = 0; i < entries; i++) {
        uint32_t sigma = 0;
        if (i > 0) {
            uint64_t rho = (((uint64_t)i << ctx->value_shift) << 16) / f_max;
            uint32_t rho_q16 = rho > 65536u ? 65536u : (uint32_t)rho; /* (0, 1] */
            uint32_t lnr = qvr_neglog_uq16(rho_q16);                 /* -ln rho, UQ6.26 */
            uint64_t x = qvr__umul64(lnr, (uint32_t)ctx->cfg.sabella_gamma) >> 16;
            uint32_t g = qvr_exp_neg_uq26(x > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)x); /* UQ1.31 */
            /* tau (Q16.16) * g (UQ1.31) -> UQ4.28: >> 19 */
            uint64_t s = qvr__umul64((uint32_t)ctx->cfg.sabella_tau, g) >> 19;
            sigma = s > sigma_max ? sigma_max : (uint32_t)s;
        }
        ctx->tf_sigma[i] = sigma;
        ctx->tf_color[3 * i] = ctx->tf_color[3 * i + 1] = ctx->tf_color[3 * i + 2] = 0;
        ctx->tf_alpha[i] = 0;
#if QVR_ENABLE_SABELLA_MAP
        /* quantity mode: tf_alpha flags the entries with rho > 0 (the block classification's
         * "not transparent": M, C and S count densities whose rho^gamma tau is below sigma's
         * resolution too) */
        if (qvr__sabella_quantities(&ctx->cfg)) ctx->tf_alpha[i] = i > 0;
#endif
    }
}

qvr_status qvr_set_tf(qvr_context *ctx, const qvr_tf_point *p, size_t n)
{
    if (!ctx || !p) return QVR_ERR_NULL;
    if (ctx->magic != QVR__MAGIC) return QVR_ERR_STATE;
#if QVR_ENABLE_TF2D
    if (ctx->cfg.tf2d) return QVR_ERR_STATE; /* a 2D TF comes through qvr_set_tf2d */
#endif
    if (n < 1 || n > QVR_MAX_TF_POINTS) return QVR_ERR_TF;
    for (size_t i = 0; i < n; i++) {
        if (p[i].r > 65536 || p[i].g > 65536 || p[i].b > 65536 || p[i].a > 65536) return QVR_ERR_TF;
        if (i && p[i].value < p[i - 1].value) return QVR_ERR_TF;
        if (p[i].value > (65536u << 8)) return QVR_ERR_TF;
    }
    const uint32_t entries = qvr__tf_entries(&ctx->vol) + 1u;
    const uint32_t value_step = ctx->vol.type == QVR_VOXEL_U8 ? 256u : (256u << ctx->value_shift);
    if (ctx->cfg.method == QVR_METHOD_SABELLA) {
        qvr__build_sabella(ctx, entries);
    } else {
        for (uint32_t i = 0; i < entries; i++) {
            uint32_t ch[4];
            qvr__tf_eval(p, n, i * value_step, ch);
            uint32_t a = ch[3] > 65535u ? 65535u : ch[3];     /* alpha <= 1 - 2^-16 */
            ctx->tf_sigma[i] = qvr_neglog_uq16(65536u - a) << 2; /* UQ6.26 -> UQ4.28 */
            for (int c = 0; c < 3; c++) ctx->tf_color[3 * i + c] = (uint16_t)((ch[c] + 1u) >> 1);
            ctx->tf_alpha[i] = (uint16_t)a;
        }
    }
    qvr__build_integrals(ctx, entries);
    if (ctx->tf_alpha_step) {
        /* Every full uniform step has the same length in unit distances (fixed per context),
         * so its opacity per TF entry is tabulated once here, not per frame. */
        const qvr__len ds = qvr__len_from_u64(ctx->uniform_ds_q32, 32);
        for (uint32_t i = 0; i < entries; i++) ctx->tf_alpha_step[i] = qvr__alpha(ctx->tf_sigma[i], ds);
    }
    qvr__blocks_classify(ctx);
#if QVR_ENABLE_HSPLAT
    if (ctx->lod_nodes) qvr__lod_build(ctx);
#endif
#if QVR_ENABLE_SHADE
    ctx->light_ready = false;   /* the light grid was made with the previous TF */
#endif
    ctx->tf_ready = true;
    return QVR_OK;
}

#if QVR_ENABLE_TF2D
/* The 2D TF's tables per node: opacity of a full uniform step (UQ1.31), extinction (UQ4.28),
 * colour (3 x UQ1.15). */
size_t qvr__tf2d_bytes(const qvr_render_config *cfg)
{
    if (!cfg->tf2d) return 0;
    return (size_t)QVR_TF2D_VALUE_NODES * QVR_TF2D_GRAD_NODES * (2 * sizeof(uint32_t) + 3 * sizeof(uint16_t));
}

/* UQ0.16 with 65535 = 1.0 -> UQ16.16 (65536 = 1.0): round(x 65536 / 65535) = x + (x >= 2^15). */
static uint32_t qvr__unit16_to_q16(uint16_t x) { return (uint32_t)x + ((uint32_t)x >> 15); }

qvr_status qvr_set_tf2d(qvr_context *ctx, const qvr_tf2d *tf)
{
    if (!ctx || !tf) return QVR_ERR_NULL;
    if (ctx->magic != QVR__MAGIC || !ctx->cfg.tf2d) return QVR_ERR_STATE;
    if (!tf->rgba || tf->gmag_max == 0 || tf->gmag_max > (65536u << 8)) return QVR_ERR_TF;
    const uint32_t VN = QVR_TF2D_VALUE_NODES, GN = QVR_TF2D_GRAD_NODES;
    const qvr__len ds = qvr__len_from_u64(ctx->uniform_ds_q32, 32);
    /* per value node the largest extinction over the gradient nodes: the envelope that
     * classifies blocks (a block whose values see only zero envelope adds nothing) */
    uint32_t env_prev = 0;
    const uint32_t entries = qvr__tf_entries(&ctx->vol) + 1u;
    /* 1D entries per 2D value interval: 1 (u8) or 2^(QVR_TF16_LOG2 - 8) (u16) */
    const uint32_t per = (entries - 1u) / (VN - 1u);
    for (uint32_t i = 0; i < VN; i++) {
        uint32_t env = 0;
        for (uint32_t j = 0; j < GN; j++) {
            const size_t node = (size_t)j * VN + i;
            const uint16_t *q = tf->rgba + 4 * node;
            uint32_t a = qvr__unit16_to_q16(q[3]);
            if (a > 65535u) a = 65535u;                     /* alpha <= 1 - 2^-16 */
            const uint32_t sigma = qvr_neglog_uq16(65536u - a) << 2; /* UQ6.26 -> UQ4.28 */
            ctx->tf2d_sigma[node] = sigma;
            ctx->tf2d_alpha_step[node] = qvr__alpha(sigma, ds);
            for (int c = 0; c < 3; c++)
                ctx->tf2d_color[3 * node + c] = (uint16_t)((qvr__unit16_to_q16(q[c]) + 1u) >> 1);
            if (sigma > env) env = sigma;
        }
        /* the 1D entries of interval [i-1, i]: nonzero where either end node is */
        if (i > 0) {
            const uint32_t m = env > env_prev ? env : env_prev;
            for (uint32_t e = (i - 1) * per; e < i * per; e++) ctx->tf_sigma[e] = m;
        }
        env_prev = env;
    }
    for (uint32_t e = (VN - 1u) * per; e < entries; e++) ctx->tf_sigma[e] = env_prev;
    for (uint32_t e = 0; e < entries; e++) {
        ctx->tf_color[3 * e] = ctx->tf_color[3 * e + 1] = ctx->tf_color[3 * e + 2] = 0;
        ctx->tf_alpha[e] = 0;
    }
    qvr__build_integrals(ctx, entries);
    if (ctx->tf_alpha_step)
        for (uint32_t e = 0; e < entries; e++) ctx->tf_alpha_step[e] = qvr__alpha(ctx->tf_sigma[e], ds);
    ctx->tf2d_gmag_max_q8 = tf->gmag_max;
    qvr__blocks_classify(ctx);
    ctx->light_ready = false;
    ctx->tf_ready = true;
    return QVR_OK;
}
#else
/* Not built: the call exists and refuses (qvr_config.h). */
qvr_status qvr_set_tf2d(qvr_context *ctx, const qvr_tf2d *tf)
{
    (void)ctx;
    (void)tf;
    return QVR_ERR_PARAM;
}
#endif
