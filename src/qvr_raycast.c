/*
 * qvr_raycast.c - one ray through the volume: DDA cell walk with block leaping, and the two
 * integration schemes (uniform trilinear samples; per-cell pre-integrated segments), the three
 * models (emission-absorption, Sabella, MIP) and both compositing orders.
 *
 * Formats: positions Q16.32 (samples) or Q16.16 (cell ends), trilinear fractions UQ0.11,
 * interpolated values Q.11 (value * 2048), table positions Q.11, extinction UQ4.28, segment
 * lengths in unit distances UQ16.16, optical depth UQ6.26, transmittance / opacity / colour
 * UQ1.31. Compositing front to back: w = T*alpha (floor), T -= w, C += w*c, so T never rises,
 * sum(w) = 1 - T exactly and C <= 1 - T.
 */
#include "qvr_internal.h"

typedef struct {
    const qvr_context *ctx;
    const qvr_ray *ray;
    qvr_stats *st;
    size_t sy, sz;             /* voxel strides */
    uint32_t n[3];
    uint64_t ds_q32;           /* uniform: unit distances per full sample, UQ32.32 */
    qvr__len ds;               /* the same, normalised */
    bool f2b;
    uint32_t t_stop;           /* F2B: stop once T < t_stop (UQ1.31); 0 = never */
    /* accumulation */
    uint32_t T, A;             /* F2B uses T, B2F uses A = opacity */
    uint32_t c[3];
    int32_t mip;               /* MIP: largest value so far, Q.11; -1 = none */
    bool stopped;
} qvr__acc;

/* Trilinear value at fractions (UQ0.11, 0..2048) inside the cell whose first voxel is at
 * index i, Q.11. u8 is a constant at every call, so each caller gets one specialised copy. */
QVR__INLINE int32_t qvr__trilinear_at(const void *voxels, size_t i, size_t dy, size_t dz,
                                      int32_t fx, int32_t fy, int32_t fz, bool u8)
{
    if (u8) {
        const uint8_t *p = (const uint8_t *)voxels + i;
        int32_t a00 = ((int32_t)p[0] << 11) + ((int32_t)p[1] - p[0]) * fx;
        int32_t a10 = ((int32_t)p[dy] << 11) + ((int32_t)p[dy + 1] - p[dy]) * fx;
        int32_t a01 = ((int32_t)p[dz] << 11) + ((int32_t)p[dz + 1] - p[dz]) * fx;
        int32_t a11 = ((int32_t)p[dz + dy] << 11) + ((int32_t)p[dz + dy + 1] - p[dz + dy]) * fx;
        int32_t b0 = a00 + (((a10 - a00) * fy) >> 11);
        int32_t b1 = a01 + (((a11 - a01) * fy) >> 11);
        return b0 + (((b1 - b0) * fz) >> 11);
    }
    const uint16_t *p = (const uint16_t *)voxels + i;
    int32_t a00 = ((int32_t)p[0] << 11) + ((int32_t)p[1] - p[0]) * fx;
    int32_t a10 = ((int32_t)p[dy] << 11) + ((int32_t)p[dy + 1] - p[dy]) * fx;
    int32_t a01 = ((int32_t)p[dz] << 11) + ((int32_t)p[dz + 1] - p[dz]) * fx;
    int32_t a11 = ((int32_t)p[dz + dy] << 11) + ((int32_t)p[dz + dy + 1] - p[dz + dy]) * fx;
    int32_t b0 = a00 + (int32_t)(qvr__smul64(a10 - a00, fy) >> 11);
    int32_t b1 = a01 + (int32_t)(qvr__smul64(a11 - a01, fy) >> 11);
    return b0 + (int32_t)(qvr__smul64(b1 - b0, fz) >> 11);
}

static inline int32_t qvr__trilinear(const qvr__acc *s, const int32_t cell[3], int32_t fx,
                                     int32_t fy, int32_t fz)
{
    size_t i = (size_t)cell[0] + s->sy * (size_t)cell[1] + s->sz * (size_t)cell[2];
#if QVR_ENABLE_U16
    if (s->ctx->vol.type != QVR_VOXEL_U8)
        return qvr__trilinear_at(s->ctx->vol.voxels, i, s->sy, s->sz, fx, fy, fz, false);
#endif
    return qvr__trilinear_at(s->ctx->vol.voxels, i, s->sy, s->sz, fx, fy, fz, true);
}

QVR__INLINE int32_t qvr__frac11(int64_t pos_q32, int32_t cell)
{
    int64_t f = (pos_q32 - ((int64_t)cell << 32)) >> 21;
    return f < 0 ? 0 : f > 2048 ? 2048 : (int32_t)f;
}

static inline int32_t qvr__frac11_q16(int32_t pos_q16, int32_t cell)
{
    int32_t f = (pos_q16 - (cell << 16)) >> 5;
    return f < 0 ? 0 : f > 2048 ? 2048 : f;
}

/* Extinction (UQ4.28) at table position u (Q.11), linear between entries. */
static inline uint32_t qvr__sigma_at(const qvr_context *ctx, uint32_t u)
{
    uint32_t i = u >> 11, r = u & 2047u;
    const uint32_t *t = ctx->tf_sigma + i;
    return qvr__lerp_u32(t[0], t[1], r);
}

static inline uint32_t qvr__color_at(const qvr_context *ctx, uint32_t u, int ch)
{
    uint32_t i = u >> 11, r = u & 2047u;
    const uint16_t *t = ctx->tf_color + 3 * i + ch;
    return (uint32_t)((int32_t)t[0] + ((((int32_t)t[3] - (int32_t)t[0]) * (int32_t)r) >> 11));
}

/* Composites one segment of opacity alpha (UQ1.31) and colour c (UQ1.15 each). */
QVR__INLINE void qvr__composite(qvr__acc *s, uint32_t alpha, const uint32_t c[3])
{
    if (s->f2b) {
        uint32_t w = qvr__mul_uq31(s->T, alpha);
        s->T -= w;
        s->c[0] += qvr__mul_uq31_uq15(w, c[0]);
        s->c[1] += qvr__mul_uq31_uq15(w, c[1]);
        s->c[2] += qvr__mul_uq31_uq15(w, c[2]);
        if (s->T < s->t_stop) s->stopped = true;
    } else {
        uint32_t keep = QVR_UQ31_ONE - alpha;
        s->A = qvr__mul_uq31(s->A, keep) + alpha;
        for (int ch = 0; ch < 3; ch++)
            s->c[ch] = qvr__mul_uq31(s->c[ch], keep) + qvr__mul_uq31_uq15(alpha, c[ch]);
    }
}



/* ---- uniform scheme: one trilinear sample ---- */
QVR__INLINE void qvr__uniform_sample(qvr__acc *s, const int32_t cell[3], size_t cell_index,
                                     const int64_t pos[3], bool full, qvr__len ds, bool u8)
{
    const qvr_context *ctx = s->ctx;
    int32_t f = qvr__trilinear_at(ctx->vol.voxels, cell_index, s->sy, s->sz,
                                  qvr__frac11(pos[0], cell[0]), qvr__frac11(pos[1], cell[1]),
                                  qvr__frac11(pos[2], cell[2]), u8);
    if (ctx->cfg.method == QVR_METHOD_MIP) {
        if (f > s->mip) s->mip = f;
        return;
    }
    uint32_t u = (uint32_t)f >> ctx->value_shift;
    uint32_t i = u >> 11, r = u & 2047u;
    uint32_t alpha;
    if (full) {
        /* a full step: the frame's opacity table, linear between entries */
        const uint32_t *t = ctx->tf_alpha_step + i;
        if ((t[0] | t[1]) == 0) return;
        alpha = qvr__lerp_u32(t[0], t[1], r);
    } else {
        uint32_t sigma = qvr__sigma_at(ctx, u);
        if (sigma == 0) return;
        alpha = qvr__alpha(sigma, ds);
    }
    const uint16_t *ct = ctx->tf_color + 3 * i;
    uint32_t c[3];
    for (int ch = 0; ch < 3; ch++)
        c[ch] = (uint32_t)((int32_t)ct[ch] + ((((int32_t)ct[ch + 3] - (int32_t)ct[ch]) * (int32_t)r) >> 11));
    qvr__composite(s, alpha, c);
}

/* ---- cell scheme: pre-integrated segment with a linear interpolant ---- */
#if QVR_ENABLE_CELL
/* Integral of sigma (ch < 0) or c_ch*sigma from 0 to table position u (Q.11), UQ36.28. */
static inline uint64_t qvr__integral_at(const qvr_context *ctx, uint32_t u, int ch)
{
    uint32_t i = u >> 11;
    int32_t r = (int32_t)(u & 2047u);
    uint32_t s0, s1;
    uint64_t base;
    if (ch < 0) {
        s0 = ctx->tf_sigma[i];
        s1 = ctx->tf_sigma[i + 1];
        base = ctx->tf_sigma_int[i];
    } else {
        s0 = ctx->tf_color_sigma[3 * i + ch];
        s1 = ctx->tf_color_sigma[3 * (i + 1) + ch];
        base = ctx->tf_color_int[3 * i + ch];
    }
    /* int_0^r (s0 + (s1-s0) x) dx = r s0 + r^2/2 (s1 - s0), r = raw/2048, in UQ4.28 */
    uint64_t lin = qvr__umul64(s0, (uint32_t)r) >> 11;
    uint64_t quad = qvr__umul64(s1 >= s0 ? s1 - s0 : s0 - s1, (uint32_t)(r * r)) >> 23;
    return s1 >= s0 ? base + lin + quad : base + (lin > quad ? lin - quad : 0);
}

/* Number of significant bits of x (0 for 0). */
static inline int qvr__bitlen64(uint64_t x)
{
#if defined(__GNUC__)
    return x ? 64 - __builtin_clzll(x) : 0;
#else
    int b = 0;
    for (int sh = 32; sh; sh >>= 1)
        if (x >> sh) { b += sh; x >>= sh; }
    return b + (int)x;
#endif
}

/* num / den in UQ1.15 for num <= den (clamped), from a 32-bit division of 16-bit operands. */
static inline uint32_t qvr__ratio_uq15(uint64_t num, uint64_t den)
{
    int sh = qvr__bitlen64(den) - 16;
    if (sh > 0) { num >>= sh; den >>= sh; }
    if (den == 0) return 0;
    if (num > den) return 32768u;
    return (uint32_t)(((uint32_t)num << 15) / (uint32_t)den);
}

/* Mean extinction dS / du in UQ4.28: dS in UQ36.28, du in Q.11 table units (du >= 256). One
 * 32-bit division of a 31..32-bit numerator by a divisor of at most 16 bits: relative error
 * below 2^-15. */
static inline uint32_t qvr__mean_sigma(uint64_t ds, uint32_t du)
{
    if (ds == 0) return 0;
    int e = 11;                         /* mean_q28 = (ds_q28 / du_raw) * 2^11 */
    int b = qvr__bitlen64(ds);
    uint32_t num = b > 32 ? (uint32_t)(ds >> (b - 32)) : (uint32_t)(ds << (32 - b));
    e += b - 32;
    int sd = qvr__bitlen64(du) - 16;
    if (sd < 0) sd = 0;
    if (sd > 0) du = (du + (1u << (sd - 1))) >> sd;
    e -= sd;
    uint32_t q = num / du;
    uint64_t m = e >= 0 ? (e > 31 ? UINT64_MAX : (uint64_t)q << e) : (uint64_t)q >> (e < -63 ? 63 : -e);
    return m > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)m;
}

/* The four integrals (sigma and c*sigma) at one table position, remembered so that a segment
 * starting where the previous one ended does not evaluate them again. */
typedef struct {
    uint32_t u;
    bool valid;
    uint64_t v[4];
} qvr__integrals;

static inline void qvr__integrals_at(const qvr_context *ctx, uint32_t u, qvr__integrals *I)
{
    if (I->valid && I->u == u) return;
    I->u = u;
    I->valid = true;
    I->v[0] = qvr__integral_at(ctx, u, -1);
    for (int ch = 0; ch < 3; ch++) I->v[ch + 1] = qvr__integral_at(ctx, u, ch);
}

/* One cell segment from value f0 to f1 (Q.11). prev holds the integrals at the segment's start
 * (or nothing) and is left holding those at its end. */
static void qvr__cell_segment(qvr__acc *s, int32_t f0, int32_t f1, qvr__len ds,
                              qvr__integrals *prev)
{
    if (s->ctx->cfg.method == QVR_METHOD_MIP) {
        if (f0 > s->mip) s->mip = f0;
        if (f1 > s->mip) s->mip = f1;
        return;
    }
    const qvr_context *ctx = s->ctx;
    uint32_t u0 = (uint32_t)f0 >> ctx->value_shift, u1 = (uint32_t)f1 >> ctx->value_shift;
    uint32_t lo = u0 < u1 ? u0 : u1, du = u0 < u1 ? u1 - u0 : u0 - u1, sigma, c[3];
    if (du < 256) {
        /* within an eighth of a table interval sigma is linear: the midpoint is exact */
        uint32_t um = lo + (du >> 1);
        sigma = qvr__sigma_at(ctx, um);
        if (sigma == 0) return;
        for (int ch = 0; ch < 3; ch++) c[ch] = qvr__color_at(ctx, um, ch);
    } else {
        qvr__integrals end;
        qvr__integrals_at(ctx, u0, prev);
        end.valid = false;
        qvr__integrals_at(ctx, u1, &end);
        /* S and K are non-decreasing in u, so every difference has the sign of u1 - u0 */
        const qvr__integrals *a = u0 < u1 ? prev : &end, *b = u0 < u1 ? &end : prev;
        uint64_t dS = b->v[0] - a->v[0];
        sigma = qvr__mean_sigma(dS, du);
        for (int ch = 0; ch < 3; ch++) c[ch] = qvr__ratio_uq15(b->v[ch + 1] - a->v[ch + 1], dS);
        *prev = end;
        if (dS == 0) return;
    }
    qvr__composite(s, qvr__alpha(sigma, ds), c);
}
#endif

/* ---- the walk ---- */

static bool qvr__block_skippable(const qvr__acc *s, const int32_t cell[3])
{
    const qvr_context *ctx = s->ctx;
    size_t b = (size_t)(cell[0] >> QVR_BLOCK_LOG2) +
               ctx->nblk[0] * ((size_t)(cell[1] >> QVR_BLOCK_LOG2) +
                               ctx->nblk[1] * (size_t)(cell[2] >> QVR_BLOCK_LOG2));
    if (ctx->cfg.method == QVR_METHOD_MIP)
        return s->mip >= 0 && ((int32_t)ctx->block_minmax[2 * b + 1] << 11) <= s->mip;
    return ctx->block_dist[b] != 0;
}

#if QVR_ENABLE_CELL
/* Leaps the DDA over the rest of the current block: the same plane crossings, in the same
 * exact arithmetic, as walking it cell by cell. */
static void qvr__leap(qvr_dda *d)
{
    int64_t t_exit = QVR_DDA_T_NEVER;
    for (int a = 0; a < 3; a++) {
        if (!d->step[a]) continue;
        int32_t in = d->cell[a] & (int32_t)(QVR__BLOCK - 1);
        int32_t more = d->step[a] > 0 ? (int32_t)QVR__BLOCK - 1 - in : in;
        int64_t t = d->t_next[a];
        for (int32_t m = 0; m < more && t < QVR_DDA_T_NEVER; m++) t += d->t_delta[a];
        if (t < t_exit) t_exit = t;
    }
    if (t_exit >= d->t_end) { d->done = true; return; }
    for (int a = 0; a < 3; a++) {
        while (d->step[a] && d->t_next[a] <= t_exit) {
            d->cell[a] += d->step[a];
            d->t_next[a] += d->t_delta[a];
        }
        if (d->cell[a] < 0 || d->cell[a] > d->last[a]) d->done = true;
    }
    d->t_cur = t_exit;
}
#endif

/* Clamped cell of a sample position (Q16.32) on one axis. */
QVR__INLINE int32_t qvr__cell_of(int64_t pos_q32, int32_t last)
{
    int32_t c = (int32_t)(pos_q32 >> 32);
    return c < 0 ? 0 : c > last ? last : c;
}

static bool qvr__sample_in_block(const int64_t pos[3], const int64_t inc[3], int64_t s,
                                 const int32_t last[3], const int32_t blk[3])
{
    for (int a = 0; a < 3; a++)
        if ((qvr__cell_of(pos[a] + qvr__mul_count_i64(s, inc[a]), last[a]) >> QVR_BLOCK_LOG2) != blk[a])
            return false;
    return true;
}

/* How many samples, from the current one, lie in block blk: an estimate from the plane
 * distances, then corrected with the very position arithmetic the samples use, so that a leap
 * skips exactly the samples of the block and no other. Per leap, not per sample. The products
 * s * inc stay below the ray's length in Q16.32 (< 2^44), so they are exact in int64. */
static int64_t QVR__NOINLINE
qvr__samples_in_block(const int64_t pos[3], const int64_t inc[3], int64_t remaining,
                      const int32_t last[3], const int32_t blk[3])
{
    int64_t s = remaining;
    for (int a = 0; a < 3; a++) {
        int64_t sa;
        if (inc[a] > 0) {
            int64_t bound = (int64_t)(blk[a] + 1) << (32 + QVR_BLOCK_LOG2);
            sa = (bound - pos[a] + inc[a] - 1) / inc[a];
        } else if (inc[a] < 0) {
            int64_t bound = (int64_t)blk[a] << (32 + QVR_BLOCK_LOG2);
            sa = (pos[a] - bound) / -inc[a] + 1;
        } else {
            continue;
        }
        if (sa < s) s = sa;
    }
    if (s < 1) s = 1;
    while (s > 1 && !qvr__sample_in_block(pos, inc, s - 1, last, blk)) s--;
    while (s < remaining && qvr__sample_in_block(pos, inc, s, last, blk)) s++;
    return s;
}

/* Whether sample s (from pos) lies in a block of the content box. */
static bool qvr__sample_in_box(const qvr_context *ctx, const int64_t pos[3], const int64_t inc[3],
                               int64_t s, const int32_t last[3])
{
    for (int a = 0; a < 3; a++) {
        uint32_t b = (uint32_t)qvr__cell_of(pos[a] + qvr__mul_count_i64(s, inc[a]), last[a]) >> QVR_BLOCK_LOG2;
        if (b < ctx->content_blk_lo[a] || b > ctx->content_blk_hi[a]) return false;
    }
    return true;
}

/* The range [*first, *end) of sample indices in 0..K that lie in the content box (the box of
 * non-transparent blocks): estimated from the plane distances, then corrected with the samples'
 * own position arithmetic. The box is convex, so along a ray its samples are one run, and the
 * samples outside it lie in transparent blocks: skipping them changes nothing. Per ray. */
static QVR__NOINLINE void qvr__content_range(const qvr_context *ctx, const int64_t pos[3],
                                             const int64_t inc[3], int64_t K, const int32_t last[3],
                                             int64_t *first, int64_t *end)
{
    int64_t k0 = 0, k1 = K;
    for (int a = 0; a < 3; a++) {
        int64_t lo = (int64_t)ctx->content_blk_lo[a] << (32 + QVR_BLOCK_LOG2);
        int64_t hi = (int64_t)(ctx->content_blk_hi[a] + 1) << (32 + QVR_BLOCK_LOG2);
        if (inc[a] > 0) {
            if (pos[a] < lo) { int64_t e = (lo - pos[a]) / inc[a]; if (e > k0) k0 = e; }
            int64_t x = hi > pos[a] ? (hi - pos[a]) / inc[a] + 1 : 0;
            if (x < k1) k1 = x;
        } else if (inc[a] < 0) {
            if (pos[a] >= hi) { int64_t e = (pos[a] - hi) / -inc[a]; if (e > k0) k0 = e; }
            int64_t x = pos[a] >= lo ? (pos[a] - lo) / -inc[a] + 1 : 0;
            if (x < k1) k1 = x;
        }
    }
    if (k0 > K) k0 = K;
    if (k1 < k0) k1 = k0;
    /* exact edges: the first sample in the box, the first one after it that is not */
    while (k0 > 0 && qvr__sample_in_box(ctx, pos, inc, k0 - 1, last)) k0--;
    while (k0 < K && !qvr__sample_in_box(ctx, pos, inc, k0, last)) k0++;
    if (k1 < k0) k1 = k0;
    while (k1 > k0 && !qvr__sample_in_box(ctx, pos, inc, k1 - 1, last)) k1--;
    while (k1 < K && qvr__sample_in_box(ctx, pos, inc, k1, last)) k1++;
    *first = k0;
    *end = k1;
}

/* Number of whole steps h in t_end: one 64-bit division per ray, kept out of the sample loop. */
static int64_t QVR__NOINLINE qvr__full_steps(int64_t t_end, int64_t h)
{
    return t_end / h;
}

/*
 * The uniform scheme: samples at the midpoints t_k = (k + 1/2) h of the intervals
 * [k h, (k+1) h] from the entry point, pos_k = p_in + t_k dir, stepped by exact 64-bit
 * additions (so after k steps pos is exactly base + k * inc, whichever samples a leap skipped).
 * The last, shorter interval [K h, t_len] is sampled at its midpoint with its own length.
 * Back to front walks the very same samples in the opposite order (the short one first), so the
 * two orders differ only by the rounding of their compositing.
 */
QVR__INLINE void qvr__walk_uniform_body(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3],
                                        bool u8, bool fast)
{
    const qvr_context *ctx = s->ctx;
    const int64_t h = s->ray->h_q32, t_end = (int64_t)s->ray->t_len << 16;
    const int32_t last[3] = {(int32_t)s->n[0] - 2, (int32_t)s->n[1] - 2, (int32_t)s->n[2] - 2};
    if (last[0] < 0 || last[1] < 0 || last[2] < 0 || t_end <= 0) return;
    const int64_t K = qvr__full_steps(t_end, h);
    const bool leap = ctx->cfg.leap, backwards = !s->f2b;
    int64_t inc[3], pos[3];
    for (int a = 0; a < 3; a++) {
        inc[a] = qvr_mul_shr_i64(h, dir[a], 30);
        pos[a] = ((int64_t)p_in[a] << 16) + qvr_mul_shr_i64(h / 2, dir[a], 30);
    }
    int64_t k_lo = 0, k_hi = K;
    if (leap && ctx->cfg.method != QVR_METHOD_MIP) {
        /* emission-absorption and Sabella: only the samples inside the content box count */
        if (!ctx->content_any) return;
        qvr__content_range(ctx, pos, inc, K, last, &k_lo, &k_hi);
    }
    uint64_t samples = 0, cells = 0, leapt = 0;
    /* the shorter last interval, if any */
    const int64_t full_end = qvr_mul_shr_i64(K, h, 0);
    bool have_tail = full_end < t_end;
    int64_t tail_pos[3];
    int32_t tail_cell[3];
    qvr__len tail_ds = {0, 0};
    size_t tail_index = 0;
    if (have_tail) {
        int64_t len = t_end - full_end, mid = full_end + len / 2;
        for (int a = 0; a < 3; a++) {
            tail_pos[a] = ((int64_t)p_in[a] << 16) + qvr_mul_shr_i64(mid, dir[a], 30);
            tail_cell[a] = qvr__cell_of(tail_pos[a], last[a]);
        }
        tail_ds = qvr__len_from_u64(qvr_muldiv_u64(s->ds_q32, (uint64_t)len, (uint64_t)h), 32);
        tail_index = (size_t)tail_cell[0] + s->sy * (size_t)tail_cell[1] + s->sz * (size_t)tail_cell[2];
        have_tail = tail_ds.m != 0;
    }
    if (backwards && have_tail) {
        samples++;
        qvr__uniform_sample(s, tail_cell, tail_index, tail_pos, false, tail_ds, u8);
    }
    /* the full samples k_lo..k_hi-1, forwards or backwards */
    int64_t step[3];
    int64_t first = backwards ? k_hi - 1 : k_lo;
    for (int a = 0; a < 3; a++) {
        step[a] = backwards ? -inc[a] : inc[a];
        pos[a] += qvr__mul_count_i64(first, inc[a]);
    }
    int64_t left = k_hi - k_lo;
    int32_t blk[3] = {-1, -1, -1};
    size_t prev_cell = (size_t)-1;
    /* The fast path (front to back, emission-absorption or Sabella) keeps the accumulation in
     * locals; it computes exactly what qvr__uniform_sample and qvr__composite do. */
    uint32_t T = s->T, C0 = s->c[0], C1 = s->c[1], C2 = s->c[2];
    const uint32_t *astep = ctx->tf_alpha_step;
    const uint16_t *col = ctx->tf_color;
    const void *vox = ctx->vol.voxels;
    const size_t sy = s->sy, sz = s->sz;
    const uint32_t vshift = ctx->value_shift, t_stop = s->t_stop;
    while (left > 0 && !s->stopped) {
        int32_t c[3] = {qvr__cell_of(pos[0], last[0]), qvr__cell_of(pos[1], last[1]),
                        qvr__cell_of(pos[2], last[2])};
        if (leap && ((c[0] >> QVR_BLOCK_LOG2) != blk[0] || (c[1] >> QVR_BLOCK_LOG2) != blk[1] ||
                     (c[2] >> QVR_BLOCK_LOG2) != blk[2])) {
            blk[0] = c[0] >> QVR_BLOCK_LOG2;
            blk[1] = c[1] >> QVR_BLOCK_LOG2;
            blk[2] = c[2] >> QVR_BLOCK_LOG2;
            if (qvr__block_skippable(s, c)) {
                int64_t n = qvr__samples_in_block(pos, step, left, last, blk);
                left -= n;
                for (int a = 0; a < 3; a++) pos[a] += qvr__mul_count_i64(n, step[a]);
                leapt++;
                continue;
            }
        }
        size_t cell = (size_t)c[0] + sy * (size_t)c[1] + sz * (size_t)c[2];
        if (cell != prev_cell) { cells++; prev_cell = cell; }
        samples++;
        if (fast) {
            int32_t f = qvr__trilinear_at(vox, cell, sy, sz, qvr__frac11(pos[0], c[0]),
                                          qvr__frac11(pos[1], c[1]), qvr__frac11(pos[2], c[2]), u8);
            uint32_t u = (uint32_t)f >> vshift, i = u >> 11, r = u & 2047u;
            uint32_t a0 = astep[i], a1 = astep[i + 1];
            if (a0 | a1) {
                uint32_t alpha = qvr__lerp_u32(a0, a1, r);
                uint32_t w = qvr__mul_uq31(T, alpha);
                const uint16_t *ct = col + 3 * i;
                T -= w;
                C0 += qvr__mul_uq31_uq15(w, (uint32_t)((int32_t)ct[0] + ((((int32_t)ct[3] - (int32_t)ct[0]) * (int32_t)r) >> 11)));
                C1 += qvr__mul_uq31_uq15(w, (uint32_t)((int32_t)ct[1] + ((((int32_t)ct[4] - (int32_t)ct[1]) * (int32_t)r) >> 11)));
                C2 += qvr__mul_uq31_uq15(w, (uint32_t)((int32_t)ct[2] + ((((int32_t)ct[5] - (int32_t)ct[2]) * (int32_t)r) >> 11)));
                if (T < t_stop) s->stopped = true;
            }
        } else {
            qvr__uniform_sample(s, c, cell, pos, true, s->ds, u8);
        }
        left--;
        pos[0] += step[0];
        pos[1] += step[1];
        pos[2] += step[2];
    }
    if (fast) {
        s->T = T;
        s->c[0] = C0;
        s->c[1] = C1;
        s->c[2] = C2;
    }
    if (!backwards && have_tail && !s->stopped) {
        samples++;
        qvr__uniform_sample(s, tail_cell, tail_index, tail_pos, false, tail_ds, u8);
    }
    s->st->samples += samples;
    s->st->cells_visited += cells;
    s->st->blocks_leapt += leapt;
    if (s->stopped) s->st->rays_terminated_early++;
}

/* The cell scheme: the DDA walk, leaping transparent blocks, one pre-integrated segment per
 * cell. */
static void qvr__walk_cells(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
#if QVR_ENABLE_CELL
    const qvr_ray *ray = s->ray;
    const bool leap = s->ctx->cfg.leap;
    qvr_dda d;
    qvr_dda_init(&d, p_in, dir, ray->t_len, s->n);
    int32_t blk[3] = {-1, -1, -1};
    qvr__integrals integrals;
    integrals.valid = false;
    uint64_t cells = 0, leapt = 0, segments = 0;
    while (!d.done && !s->stopped) {
        if (leap && ((d.cell[0] >> QVR_BLOCK_LOG2) != blk[0] || (d.cell[1] >> QVR_BLOCK_LOG2) != blk[1] ||
                     (d.cell[2] >> QVR_BLOCK_LOG2) != blk[2])) {
            blk[0] = d.cell[0] >> QVR_BLOCK_LOG2;
            blk[1] = d.cell[1] >> QVR_BLOCK_LOG2;
            blk[2] = d.cell[2] >> QVR_BLOCK_LOG2;
            if (qvr__block_skippable(s, d.cell)) {
                qvr__leap(&d);
                leapt++;
                continue;
            }
        }
        int a = 0;
        if (d.t_next[1] < d.t_next[a]) a = 1;
        if (d.t_next[2] < d.t_next[a]) a = 2;
        int64_t t_exit = d.t_next[a];
        /* The cell where the ray leaves the grid is the last one and ends exactly at t_len,
         * even when rounding put the plane crossing a hair before it. */
        int32_t next_cell = d.cell[a] + d.step[a];
        bool last = t_exit >= d.t_end || next_cell < 0 || next_cell > d.last[a];
        if (last) t_exit = d.t_end;
        cells++;
        int32_t t0 = (int32_t)(d.t_cur >> 16), t1 = (int32_t)(t_exit >> 16);
        if (t1 > t0) {
            /* Both ends are evaluated inside this cell (fractions clamped to it), so both values
             * lie within the cell's voxel range: a cell of a transparent block adds exactly
             * nothing, walked or leapt. */
            int32_t f0, f1, pos[3];
            for (int b = 0; b < 3; b++) pos[b] = p_in[b] + (int32_t)(qvr__smul64(t0, dir[b]) >> 30);
            f0 = qvr__trilinear(s, d.cell, qvr__frac11_q16(pos[0], d.cell[0]),
                                qvr__frac11_q16(pos[1], d.cell[1]), qvr__frac11_q16(pos[2], d.cell[2]));
            for (int b = 0; b < 3; b++) pos[b] = p_in[b] + (int32_t)(qvr__smul64(t1, dir[b]) >> 30);
            f1 = qvr__trilinear(s, d.cell, qvr__frac11_q16(pos[0], d.cell[0]),
                                qvr__frac11_q16(pos[1], d.cell[1]), qvr__frac11_q16(pos[2], d.cell[2]));
            /* ds = (t1 - t0) * k: a Q16.16 length times the ray's normalised scale */
            qvr__len ds = qvr__len_from_u64(qvr__umul64((uint32_t)(t1 - t0), ray->k.m), ray->k.e + 16);
            segments++;
            qvr__cell_segment(s, f0, f1, ds, &integrals);
        }
        if (last) break;
        d.t_cur = t_exit;
        d.cell[a] = next_cell;
        d.t_next[a] += d.t_delta[a];
    }
    s->st->samples += segments;
    s->st->cells_visited += cells;
    s->st->blocks_leapt += leapt;
    if (s->stopped) s->st->rays_terminated_early++;
#else
    (void)s; (void)p_in; (void)dir;
#endif
}

static void qvr__walk_uniform_u8(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
    qvr__walk_uniform_body(s, p_in, dir, true, false);
}

static void qvr__walk_uniform_u8_fast(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
    qvr__walk_uniform_body(s, p_in, dir, true, true);
}

#if QVR_ENABLE_U16
static void qvr__walk_uniform_u16(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
    qvr__walk_uniform_body(s, p_in, dir, false, false);
}

static void qvr__walk_uniform_u16_fast(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
    qvr__walk_uniform_body(s, p_in, dir, false, true);
}
#endif

static void qvr__walk_uniform(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
    const bool fast = s->f2b && s->ctx->cfg.method != QVR_METHOD_MIP;
#if QVR_ENABLE_U16
    if (s->ctx->vol.type != QVR_VOXEL_U8) {
        if (fast) qvr__walk_uniform_u16_fast(s, p_in, dir);
        else qvr__walk_uniform_u16(s, p_in, dir);
        return;
    }
#endif
    if (fast) qvr__walk_uniform_u8_fast(s, p_in, dir);
    else qvr__walk_uniform_u8(s, p_in, dir);
}

static void qvr__walk(qvr__acc *s, const int32_t p_in[3], const int32_t dir[3])
{
    if (s->ctx->cfg.integration == QVR_INTEGRATE_UNIFORM) qvr__walk_uniform(s, p_in, dir);
    else qvr__walk_cells(s, p_in, dir);
}

uint64_t qvr__uniform_ds_q32(const qvr_render_config *cfg)
{
    return ((uint64_t)(uint32_t)cfg->step << 32) / (uint32_t)cfg->unit_distance;
}

void qvr__cast(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, qvr_stats *st)
{
    qvr__acc s;
    s.ctx = ctx;
    s.ray = ray;
    s.st = st;
    s.n[0] = ctx->vol.nx;
    s.n[1] = ctx->vol.ny;
    s.n[2] = ctx->vol.nz;
    s.sy = ctx->vol.nx;
    s.sz = (size_t)ctx->vol.nx * ctx->vol.ny;
    s.ds_q32 = ctx->uniform_ds_q32;
    s.ds = qvr__len_from_u64(s.ds_q32, 32);
    s.f2b = ctx->cfg.order == QVR_ORDER_FRONT_TO_BACK || ctx->cfg.method == QVR_METHOD_MIP;
    /* stop once T <= 1 - ert, i.e. T < 1 - ert + 2^-31; ert = 1 never stops */
    s.t_stop = ctx->cfg.ert >= 65536u ? 0u : QVR_UQ31_ONE - (ctx->cfg.ert << 15) + 1u;
    s.T = QVR_UQ31_ONE;
    s.A = 0;
    s.c[0] = s.c[1] = s.c[2] = 0;
    s.mip = -1;
    s.stopped = false;
    st->rays_cast++;
    if (s.f2b || ctx->cfg.integration == QVR_INTEGRATE_UNIFORM) {
        /* the uniform scheme walks its samples backwards itself (qvr__walk_uniform_body) */
        qvr__walk(&s, ray->p_in, ray->dir);
        if (!s.f2b) s.T = QVR_UQ31_ONE - s.A;
    } else {
        int32_t p_out[3], back[3];
        for (int a = 0; a < 3; a++) {
            int64_t p = (int64_t)ray->p_in[a] + (qvr__smul64(ray->t_len, ray->dir[a]) >> 30);
            int64_t hi = ((int64_t)s.n[a] - 1) << 16;
            p_out[a] = (int32_t)(p < 0 ? 0 : p > hi ? hi : p);
            back[a] = -ray->dir[a];
        }
        qvr__walk(&s, p_out, back);
        s.T = QVR_UQ31_ONE - s.A;
    }
    out->flags = s.stopped ? QVR__RAY_EARLY : 0;
    if (ctx->cfg.method == QVR_METHOD_MIP) {
        if (s.mip >= 0) out->flags |= QVR__RAY_HIT;
        out->T = QVR_UQ31_ONE;
        out->c[0] = out->c[1] = out->c[2] = 0;
        if (s.mip >= 0) {
            uint32_t u = (uint32_t)s.mip >> ctx->value_shift, i = u >> 11, r = u & 2047u;
            const uint16_t *at = ctx->tf_alpha + i;
            uint32_t a16 = (uint32_t)((int32_t)at[0] + ((((int32_t)at[1] - at[0]) * (int32_t)r) >> 11));
            uint32_t a31 = a16 << 15;                                  /* UQ0.16 -> UQ1.31 */
            out->T = QVR_UQ31_ONE - a31;
            for (int ch = 0; ch < 3; ch++) out->c[ch] = qvr__mul_uq31_uq15(a31, qvr__color_at(ctx, u, ch));
        }
        return;
    }
    out->T = s.T;
    out->c[0] = s.c[0];
    out->c[1] = s.c[1];
    out->c[2] = s.c[2];
}
