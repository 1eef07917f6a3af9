/*
 * qvr_sabella.c - Sabella's per-ray quantities (M, D, C, S, I) finished into their records, and
 * the HSV colour mapping of records into pixels (qvr.h's conventions), shared by qvr_render
 * (mapping while it renders) and qvr_sabella_remap (mapping stored records: no volume, no ray).
 *
 * Formats: accumulated sums as in qvr__quant (qvr_internal.h); mapping inputs as UQ.32 fractions
 * (M: m 2^32 / 65535; D, C: d 2^16; tau I: a), positions along a channel and curve values UQ1.31,
 * hue in degrees Q.32 (int64), saturation and value UQ1.31, colours UQ1.31. Every step floors
 * except where a rounding is named; the errors are a few 2^-31, far below the output's LSB
 * (make test-sabella checks HSV -> RGB against double).
 */
#include "qvr_internal.h"

#if QVR_ENABLE_SABELLA_MAP

/* ---- records ---- */

/* round(x * l * 2^sh / div) for a qvr__len l = m 2^-e, saturating at UINT32_MAX: x m / div is
 * floored exactly (128-bit) first, so the result is within one unit of the rounded exact value
 * when the final shift is to the right (every use here: e >> sh). */
static uint32_t qvr__scale_len(uint64_t x, qvr__len l, int32_t sh, uint64_t div)
{
    if (x == 0 || l.m == 0 || div == 0) return 0;
    const uint64_t p = qvr_muldiv_u64(x, l.m, div);
    const int32_t e = sh - l.e;
    if (e >= 0) {
        if (e >= 32 || p > (0xFFFFFFFFull >> e)) return 0xFFFFFFFFu;
        return (uint32_t)(p << e);
    }
    const int32_t r = -e;
    if (r >= 64) return 0;
    const uint64_t v = (p >> r) + ((p >> (r - 1)) & 1u);
    return v > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)v;
}

/* A t (Q16.14 index-space length) as a fraction of 2R, UQ0.16 (capped at 65535):
 * 65536 t k U / (2R 2^20 ... ) = t U k 2^6 / two_r_q20, U = unit distance in smallest spacings
 * (Q16.16): t k unit distances are t k U smallest spacings, 2R = two_r_q20 2^-20 of them. */
static uint16_t qvr__fraction_of_2r(int32_t t_q14, qvr__len k, uint32_t unit_q16, int64_t two_r_q20)
{
    if (t_q14 <= 0 || two_r_q20 <= 0) return 0;
    const uint32_t v = qvr__scale_len((uint64_t)(uint32_t)t_q14 * unit_q16, k, 6, (uint64_t)two_r_q20);
    return (uint16_t)(v > 65535u ? 65535u : v);
}

void qvr__sabella_record(const qvr_context *ctx, const qvr__quant *q, qvr__len k, const qvr__len *ds_step,
                         int64_t two_r_q20, uint32_t T, bool stopped, qvr_sabella_q *out)
{
    out->m = out->d = out->c = out->flags = 0;
    out->s = out->a = 0;
    if (q->peak_f <= 0 && q->mass2 == 0) return;   /* no density met: all zero */
    const bool u8 = ctx->vol.type == QVR_VOXEL_U8;
    const uint64_t f_full = (u8 ? 255ull : 65535ull) << QVR__FRAC_BITS;
    const uint32_t rho_one = u8 ? QVR__RHO16_U8 : QVR__RHO16_U16;
    const uint32_t unit = (uint32_t)ctx->cfg.unit_distance;
    /* M = peak / f_max, UQ0.16 with 65535 = 1, rounded */
    const uint64_t m = qvr_udiv64((uint64_t)(uint32_t)q->peak_f * 65535u + f_full / 2u, f_full);
    out->m = (uint16_t)(m > 65535u ? 65535u : m);
    out->d = qvr__fraction_of_2r(q->peak_t, k, unit, two_r_q20);
    /* S: mass2 / 2 weights of rho16 / rho_one; a uniform weight is ds / 256, a cell weight
     * 2^-16 index-space lengths (k unit distances each); UQ16.16 */
    out->s = ds_step ? qvr__scale_len(q->mass2, *ds_step, 7, rho_one) : qvr__scale_len(q->mass2, k, -1, rho_one);
    /* C: t = mom6 / (3 mass2), Q16.14, from the 128-bit moment (shifted down to 64 bits with the
     * divisor: mom6 < 3 * 2^48 * 2^27, so hi < 2^13 and the divisor keeps >= 35 bits) */
    if (q->mass2) {
        uint64_t lo = q->mom6_lo, den = 3u * q->mass2;
        const int sh = q->mom6_hi ? qvr__bitlen64(q->mom6_hi) : 0;
        if (sh) {
            lo = (lo >> sh) | (q->mom6_hi << (64 - sh));
            den >>= sh;
        }
        if (den) {
            uint64_t tc = qvr_udiv64(lo, den);
            const uint64_t rem = lo - tc * den;
            if (2u * rem >= den) tc++;
            out->c = qvr__fraction_of_2r(tc > 0x7FFFFFFFu ? 0x7FFFFFFF : (int32_t)tc, k, unit, two_r_q20);
        }
    }
    /* tau I = 1 - T: UQ1.31 -> UQ0.32 (exact; 1 saturates) */
    const uint32_t A = QVR_UQ31_ONE - T;
    out->a = A >= QVR_UQ31_ONE ? 0xFFFFFFFFu : A << 1;
    out->flags = (uint16_t)(QVR_SABELLA_Q_DENSITY | (stopped ? QVR_SABELLA_Q_STOPPED : 0u));
}

/* ---- the mapping ---- */

qvr_sabella_mapping qvr_sabella_mapping_default(void)
{
    qvr_sabella_mapping m;
    qvr_sabella_channel *ch[3] = {&m.hue, &m.sat, &m.val};
    for (int i = 0; i < 3; i++) {
        ch[i]->in_lo = 0;
        ch[i]->in_hi = QVR_Q16_ONE;
        ch[i]->curve_points = 0;
        for (uint32_t k = 0; k < QVR_SABELLA_CURVE_POINTS; k++) ch[i]->curve_x[k] = ch[i]->curve_y[k] = 0;
    }
    m.hue.out_lo = 240 * QVR_Q16_ONE;   /* blue at M = 0 */
    m.hue.out_hi = 0;                   /* red at M = 1 */
    m.sat.out_lo = QVR_Q16_ONE;         /* saturated at the nearest */
    m.sat.out_hi = 0;                   /* white fog at the farthest */
    m.val.out_lo = 0;
    m.val.out_hi = QVR_Q16_ONE;
    return m;
}

static bool qvr__channel_ok(const qvr_sabella_channel *c, qvr_q16 in_max, qvr_q16 out_max)
{
    if (c->in_lo < 0 || c->in_lo >= c->in_hi || c->in_hi > in_max) return false;
    if (c->out_lo < 0 || c->out_lo > out_max || c->out_hi < 0 || c->out_hi > out_max) return false;
    const uint32_t n = c->curve_points;
    if (n == 0) return true;
    if (n < 2 || n > QVR_SABELLA_CURVE_POINTS) return false;
    if (c->curve_x[0] != 0 || c->curve_x[n - 1] != QVR_Q16_ONE) return false;
    for (uint32_t i = 0; i < n; i++) {
        if (c->curve_y[i] < 0 || c->curve_y[i] > QVR_Q16_ONE) return false;
        if (i && c->curve_x[i] <= c->curve_x[i - 1]) return false;
    }
    return true;
}

/* tau I may be given a range beyond 1 (a darker value scale): up to this. */
#define QVR__SABELLA_VAL_IN_MAX ((qvr_q16)(64 * 65536))

qvr_status qvr_sabella_mapping_check(const qvr_sabella_mapping *m)
{
    if (!m) return QVR_ERR_NULL;
    if (!qvr__channel_ok(&m->hue, QVR_Q16_ONE, QVR_SABELLA_HUE_MAX) ||
        !qvr__channel_ok(&m->sat, QVR_Q16_ONE, QVR_Q16_ONE) ||
        !qvr__channel_ok(&m->val, QVR__SABELLA_VAL_IN_MAX, QVR_Q16_ONE))
        return QVR_ERR_PARAM;
    return QVR_OK;
}

qvr_status qvr__sabella_config_check(const qvr_render_config *c)
{
    if (c->sabella_map > QVR_SABELLA_MAP_MCI) return QVR_ERR_PARAM;
    const bool quant = qvr__sabella_quantities(c);
    if (c->sabella_map != QVR_SABELLA_MAP_NONE && c->method != QVR_METHOD_SABELLA) return QVR_ERR_PARAM;
    if (c->format == QVR_PIXEL_SABELLA_Q && c->method != QVR_METHOD_SABELLA) return QVR_ERR_PARAM;
    if (c->sabella_mapping && c->sabella_map == QVR_SABELLA_MAP_NONE) return QVR_ERR_PARAM;
    if (c->sabella_mapping && qvr_sabella_mapping_check(c->sabella_mapping) != QVR_OK) return QVR_ERR_PARAM;
    if (c->sabella_stop_all && !quant) return QVR_ERR_PARAM;
    /* a record does not interpolate (D jumps between surfaces): no refinement */
    if (quant && c->refine_tol != 0) return QVR_ERR_PARAM;
    /* the grey exposure is the plain output's; a map has its value range instead */
    if (quant && c->sabella_map != QVR_SABELLA_MAP_NONE && c->sabella_exposure != 0) return QVR_ERR_PARAM;
    return QVR_OK;
}

static void qvr__channel_prepare(const qvr_sabella_channel *c, qvr__sabella_channel_prep *p)
{
    p->lo32 = (uint64_t)(uint32_t)c->in_lo << 16;
    p->span32 = (uint64_t)(uint32_t)(c->in_hi - c->in_lo) << 16;   /* >= 2^16 */
    p->recip = ((uint64_t)1 << 62) / p->span32;
    p->out_lo = c->out_lo;
    p->out_span = (int64_t)c->out_hi - c->out_lo;
    p->points = c->curve_points;
    for (uint32_t i = 0; i < c->curve_points; i++) {
        p->x[i] = (uint32_t)c->curve_x[i] << 15;
        p->y[i] = (uint32_t)c->curve_y[i] << 15;
    }
    for (uint32_t i = 0; i + 1 < c->curve_points; i++)
        p->rdx[i] = ((uint64_t)1 << 62) / (p->x[i + 1] - p->x[i]);   /* x ascending: >= 2^15 */
}

void qvr__sabella_prepare(const qvr_sabella_mapping *m, qvr_sabella_map map, qvr__sabella_prep *p)
{
    qvr_sabella_mapping def;
    if (!m) {
        def = qvr_sabella_mapping_default();
        m = &def;
    }
    p->map = map;
    qvr__channel_prepare(&m->hue, &p->ch[0]);
    qvr__channel_prepare(&m->sat, &p->ch[1]);
    qvr__channel_prepare(&m->val, &p->ch[2]);
    p->sixty = qvr__divisor_make(60u);
}

/* A channel's position u = clamp((x - lo) / span, 0, 1) (x UQ.32) through its curve: UQ1.31.
 * (x - lo) recip < span 2^62 / span: no overflow; a curve segment likewise. */
static inline uint32_t qvr__channel_curve(const qvr__sabella_channel_prep *p, uint64_t x)
{
    uint32_t u;
    if (x <= p->lo32) u = 0;
    else if (x - p->lo32 >= p->span32) u = QVR_UQ31_ONE;
    else {
        const uint64_t v = ((x - p->lo32) * p->recip) >> 31;
        u = v > QVR_UQ31_ONE ? QVR_UQ31_ONE : (uint32_t)v;
    }
    if (p->points == 0) return u;
    uint32_t i = 0;
    while (i + 2 < p->points && u >= p->x[i + 1]) i++;
    uint64_t f = ((uint64_t)(u - p->x[i]) * p->rdx[i]) >> 31;       /* UQ1.31 within the segment */
    if (f > QVR_UQ31_ONE) f = QVR_UQ31_ONE;
    const int64_t dy = (int64_t)p->y[i + 1] - (int64_t)p->y[i];
    const int64_t y = (int64_t)p->y[i] + ((dy * (int64_t)f) >> 31);  /* floor (toward -inf) */
    return y < 0 ? 0 : y > (int64_t)QVR_UQ31_ONE ? QVR_UQ31_ONE : (uint32_t)y;
}

/* out_lo + out_span y: hue in degrees Q.32 (y UQ1.31, out Q16.16: >> 15), at most 360 2^32. */
static inline uint64_t qvr__out_q32(const qvr__sabella_channel_prep *p, uint32_t y)
{
    const int64_t v = (p->out_lo << 16) + ((p->out_span * (int64_t)y) >> 15);
    return v < 0 ? 0 : (uint64_t)v;
}

/* out_lo + out_span y in UQ1.31 (saturation, value), clamped to [0, 1]. */
static inline uint32_t qvr__out_uq31(const qvr__sabella_channel_prep *p, uint32_t y)
{
    const int64_t v = (p->out_lo << 15) + ((p->out_span * (int64_t)y) >> 16);
    return v < 0 ? 0 : v > (int64_t)QVR_UQ31_ONE ? QVR_UQ31_ONE : (uint32_t)v;
}

void qvr__sabella_pixel(const qvr__sabella_prep *p, const qvr_sabella_q *q, uint32_t c[3], uint32_t *V_out)
{
    /* inputs as UQ.32 fractions: M = m / 65535 (m 65537 is m 2^32 / 65535 within 2^-32, exact
     * at 65535 with the + 1), D and C of 2R, tau I */
    const uint64_t xm = (uint64_t)q->m * 65537u + (q->m == 65535u);
    const uint64_t xs = (uint64_t)(p->map == QVR_SABELLA_MAP_MCI ? q->c : q->d) << 16;
    const uint64_t H = qvr__out_q32(&p->ch[0], qvr__channel_curve(&p->ch[0], xm));
    const uint32_t S = qvr__out_uq31(&p->ch[1], qvr__channel_curve(&p->ch[1], xs));
    const uint32_t V = qvr__out_uq31(&p->ch[2], qvr__channel_curve(&p->ch[2], q->a));
    /* HSV -> RGB: h = H / 60, sector i = floor(h) mod 6, f = h - floor(h) */
    const uint64_t h = qvr__divisor_div(&p->sixty, H);                  /* UQ.32 sectors */
    uint32_t i = (uint32_t)(h >> 32);
    if (i >= 6) i -= 6;
    const uint32_t f = (uint32_t)(h & 0xFFFFFFFFu) >> 1;                 /* UQ1.31, < 1 */
    const uint32_t P = qvr__mul_uq31(V, QVR_UQ31_ONE - S);
    const uint32_t Q = qvr__mul_uq31(V, QVR_UQ31_ONE - qvr__mul_uq31(S, f));
    const uint32_t Tt = qvr__mul_uq31(V, QVR_UQ31_ONE - qvr__mul_uq31(S, QVR_UQ31_ONE - f));
    uint32_t r, g, b;
    switch (i) {
    case 0: r = V; g = Tt; b = P; break;
    case 1: r = Q; g = V; b = P; break;
    case 2: r = P; g = V; b = Tt; break;
    case 3: r = P; g = Q; b = V; break;
    case 4: r = Tt; g = P; b = V; break;
    default: r = V; g = P; b = Q; break;
    }
    c[0] = r;
    c[1] = g;
    c[2] = b;
    *V_out = V;
}

qvr_status qvr_sabella_remap(const qvr_render_config *cfg, const qvr_sabella_q *q, size_t q_stride, uint32_t y0,
                             uint32_t rows, void *dst, size_t stride)
{
    if (!cfg || !q || !dst) return QVR_ERR_NULL;
    if (qvr__config_check(cfg) != QVR_OK || cfg->method != QVR_METHOD_SABELLA ||
        cfg->sabella_map == QVR_SABELLA_MAP_NONE || cfg->format == QVR_PIXEL_SABELLA_Q)
        return QVR_ERR_PARAM;
    if (rows == 0 || y0 >= cfg->height || rows > cfg->height - y0) return QVR_ERR_IMAGE_SIZE;
    qvr__sabella_prep prep;
    qvr__sabella_prepare(cfg->sabella_mapping, cfg->sabella_map, &prep);
    uint32_t bg31[3];
    qvr__background31(cfg, bg31);
    const uint32_t bpp = qvr_pixel_bytes(cfg->format);
    for (uint32_t row = 0; row < rows; row++) {
        const qvr_sabella_q *src = (const qvr_sabella_q *)(const void *)((const uint8_t *)q + row * q_stride);
        uint8_t *out = (uint8_t *)dst + row * stride;
        for (uint32_t px = 0; px < cfg->width; px++) {
            uint32_t c[3], V;
            qvr__sabella_pixel(&prep, &src[px], c, &V);
            qvr__pixel_out(cfg, bg31, c, QVR_UQ31_ONE - V, px, y0 + row, out + (size_t)px * bpp);
        }
    }
    return QVR_OK;
}

#else

qvr_sabella_mapping qvr_sabella_mapping_default(void)
{
    qvr_sabella_mapping m;
    qvr_sabella_channel z;
    z.in_lo = z.in_hi = z.out_lo = z.out_hi = 0;
    z.curve_points = 0;
    for (uint32_t k = 0; k < QVR_SABELLA_CURVE_POINTS; k++) z.curve_x[k] = z.curve_y[k] = 0;
    m.hue = m.sat = m.val = z;
    return m;
}

qvr_status qvr_sabella_mapping_check(const qvr_sabella_mapping *m)
{
    return m ? QVR_ERR_PARAM : QVR_ERR_NULL;
}

qvr_status qvr_sabella_remap(const qvr_render_config *cfg, const qvr_sabella_q *q, size_t q_stride, uint32_t y0,
                             uint32_t rows, void *dst, size_t stride)
{
    (void)cfg, (void)q, (void)q_stride, (void)y0, (void)rows, (void)dst, (void)stride;
    return QVR_ERR_PARAM;
}

#endif
