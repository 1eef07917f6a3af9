/*
 * qvr_raycast.c - one ray through the volume: the uniform sample walk (midpoint samples, or
 * pre-integrated segments between samples) with block leaping, the per-cell DDA walk, the three
 * models (emission-absorption, Sabella, MIP) and both compositing orders.
 *
 * Formats: sample positions Q16.32 (int64: cell in the high word, fraction in the low word),
 * cell ends Q16.16, trilinear fractions UQ0.11, interpolated values and table positions Q.11
 * (value * 2048), extinction UQ4.28, segment lengths in unit distances as qvr__len, optical
 * depth UQ6.26, transmittance / opacity / colour UQ1.31. Compositing front to back:
 * w = T*alpha (floor), T -= w, C += w*c, so T never rises, sum(w) = 1 - T exactly and
 * C <= 1 - T.
 *
 * The uniform walk. Sample j of a ray lies at base + j*inc (exact 64-bit arithmetic, so the
 * position never drifts and a leap lands exactly where stepping would have). Each ray is split
 * once into
 *  - the samples inside the box of the blocks that can add light (outside it nothing can: the
 *    walk starts and stops there),
 *  - of those, the interior run, whose eight voxels all lie inside the grid (no clamping of cells
 *    or fractions per sample), and the few samples before and after it (clamped),
 *  - within the interior run, runs of samples inside one min-max block: per axis the index of the
 *    first sample in the next block is kept as floor(M / D) + 1 with its remainder, and moves
 *    to the next block face by adding the block's length (q8, r8 = 2^35 divmod D): the exact
 *    plane test of every sample, without a division or a comparison per sample.
 * A transparent block's run is skipped whole; with the distance map a leap leaves the whole cube
 * of blocks around it that are known to be transparent. Per sample there is only the trilinear
 * fetch, the table lookup and the composite.
 */
#include "qvr_internal.h"

/* A walk index that is never reached. */
#define QVR__NEVER ((int64_t)INT64_MAX / 4)
/* Q16.32 length of one min-max block along an axis. */
#define QVR__BLOCK_Q32_LOG2 (32 + QVR_BLOCK_LOG2)

/* Accumulated along one ray. The walk keeps a copy in locals while it runs through a block
 * (qvr__run), so the hot loop never stores it to memory. */
typedef struct {
    uint32_t T;                /* front to back: transmittance, UQ1.31 */
    uint32_t A;                /* back to front: opacity, UQ1.31 */
    uint32_t c[3];             /* premultiplied colour, UQ1.31 */
    int32_t mip;               /* MIP: largest value so far, Q.11; -1 = none */
    uint32_t t_stop;           /* F2B: stop once T < t_stop (UQ1.31); 0 = never */
    bool stopped;
    bool hit;                  /* some sample or segment was evaluated inside the content */
    /* pre-integration along uniform steps */
    bool have_prev;            /* f_prev holds the value at the previous point */
    int32_t f_prev;            /* Q.11 */
    qvr__len seg_ds;           /* length of the segment that ends at the next point */
#if QVR_ENABLE_SHADE
    uint64_t grads;            /* gradients evaluated */
    int64_t prev_pos[3];       /* pre-integration, lit: the previous point (Q16.32) */
#endif
#if QVR_ENABLE_SABELLA_MAP
    qvr__quant q;              /* Sabella's quantities (quantity mode) */
    int32_t q_prev_t;          /* pre-integration: t of the previous point, Q16.14 */
    uint32_t q_seg_w;          /* pre-integration: weight of the segment that ends at the next
                                  point (the short last one first, back to front), as seg_ds */
    bool i_done;               /* early termination ended I; the quantities go on */
#endif
} qvr__acc;

/* What the walk of one ray shares. */
typedef struct {
    const qvr_context *ctx;
    qvr_stats *st;
    size_t sy, sz;             /* voxel strides */
    uint32_t n[3];
    int32_t last[3];           /* last cell per axis (n - 2) */
    qvr__len ds;               /* unit distances per full uniform step */
    bool f2b, u8, mip, preint;
    bool lit;                  /* shading, scattering or a 2D TF: the lit sample path */
    bool tf2d;                 /* the 2D TF classifies (needs the gradient) */
#if QVR_ENABLE_SHADE
    const qvr__shade_ray *sh;  /* the ray's shading and scattering, or NULL */
#endif
    void *integrals;           /* pre-integration: the integrals at the previous point */
#if QVR_ENABLE_SABELLA_MAP
    bool quant;                /* Sabella's quantities are accumulated */
    bool stop_all;             /* cfg.sabella_stop_all: early termination ends the whole ray */
    int64_t q_origin[3];       /* the ray's entry point, Q16.32 (t = (pos - origin) . dir) */
    int32_t q_dir[3];          /* the ray's direction (entry to exit), Q2.30 */
#endif
} qvr__walk;

/* The walk's flags, folded to constants where a feature is not built, so the shared code drops
 * its branches. */
#define QVR__W_MIP(w) (QVR_ENABLE_MIP && (w)->mip)
#define QVR__W_PREINT(w) (QVR_ENABLE_PREINT && QVR_ENABLE_CELL && (w)->preint)
#define QVR__W_F2B(w) (!QVR_ENABLE_B2F || (w)->f2b)
#define QVR__W_U8(w) (!QVR_ENABLE_U16 || (w)->u8)
#define QVR__W_LIT(w) (QVR_ENABLE_SHADE && (w)->lit)
#if QVR_ENABLE_SABELLA_MAP
#define QVR__W_QUANT(w) ((w)->quant)
#else
#define QVR__W_QUANT(w) false
#endif

/* Trilinear value at fractions (UQ0.11, 0..2048) inside the cell whose first voxel is at
 * index i, Q.11 (qvr__trilinear8 of its eight voxels). */
QVR__INLINE int32_t qvr__trilinear_at(const void *voxels, size_t i, size_t dy, size_t dz,
                                      int32_t fx, int32_t fy, int32_t fz, bool u8)
{
    int32_t v[8];
    qvr__cell_voxels(voxels, i, dy, dz, u8, v);
    return qvr__trilinear8(v, fx, fy, fz, u8);
}

/* Fraction (UQ0.11) of a Q16.32 position inside a cell whose index is its high word. */
QVR__INLINE int32_t qvr__frac_of(int64_t pos_q32)
{
    return (int32_t)((uint32_t)pos_q32 >> (32 - QVR__FRAC_BITS));
}

/* Clamped cell of a sample position (Q16.32) on one axis. */
QVR__INLINE int32_t qvr__cell_of(int64_t pos_q32, int32_t last)
{
    int32_t c = (int32_t)(pos_q32 >> 32);
    return c < 0 ? 0 : c > last ? last : c;
}

/* Fraction (UQ0.11) of a position in a given (clamped) cell, clamped to [0, 1]. */
QVR__INLINE int32_t qvr__frac11(int64_t pos_q32, int32_t cell)
{
    int64_t f = (pos_q32 - ((int64_t)cell << 32)) >> (32 - QVR__FRAC_BITS);
    return f < 0 ? 0 : f > QVR__FRAC_ONE ? QVR__FRAC_ONE : (int32_t)f;
}

static inline int32_t qvr__frac11_q16(int32_t pos_q16, int32_t cell)
{
    int32_t f = (pos_q16 - (cell << 16)) >> (16 - QVR__FRAC_BITS);
    return f < 0 ? 0 : f > QVR__FRAC_ONE ? QVR__FRAC_ONE : f;
}

/* The value at a position anywhere on the ray (clamped to the grid), Q.11. */
QVR__INLINE int32_t qvr__value_clamped(const qvr__walk *w, const int64_t pos[3], bool u8)
{
    const int32_t c0 = qvr__cell_of(pos[0], w->last[0]), c1 = qvr__cell_of(pos[1], w->last[1]),
                  c2 = qvr__cell_of(pos[2], w->last[2]);
    const size_t idx = (size_t)c0 + w->sy * (size_t)c1 + w->sz * (size_t)c2;
    return qvr__trilinear_at(w->ctx->vol.voxels, idx, w->sy, w->sz, qvr__frac11(pos[0], c0),
                             qvr__frac11(pos[1], c1), qvr__frac11(pos[2], c2), u8);
}

/* The value at an interior position (its cell and the next lie in the grid), Q.11. */
QVR__INLINE int32_t qvr__value_interior(const void *vox, size_t sy, size_t sz, const int64_t pos[3],
                                        bool u8)
{
    const size_t idx = (size_t)(pos[0] >> 32) + sy * (size_t)(pos[1] >> 32) + sz * (size_t)(pos[2] >> 32);
    return qvr__trilinear_at(vox, idx, sy, sz, qvr__frac_of(pos[0]), qvr__frac_of(pos[1]),
                             qvr__frac_of(pos[2]), u8);
}

/* Extinction (UQ4.28) at table position u (Q.11), linear between entries. */
static inline uint32_t qvr__sigma_at(const qvr_context *ctx, uint32_t u)
{
    uint32_t i = u >> QVR__FRAC_BITS, r = u & QVR__FRAC_MASK;
    const uint32_t *t = ctx->tf_sigma + i;
    return qvr__lerp_u32(t[0], t[1], r);
}

/* TF colour channel ch (UQ1.15) at table position u (Q.11), linear between entries. */
QVR__INLINE uint32_t qvr__color_at(const qvr_context *ctx, uint32_t u, int ch)
{
    uint32_t i = u >> QVR__FRAC_BITS, r = u & QVR__FRAC_MASK;
    const uint16_t *t = ctx->tf_color + 3 * i + ch;
    return (uint32_t)((int32_t)t[0] + ((((int32_t)t[3] - (int32_t)t[0]) * (int32_t)r) >> QVR__FRAC_BITS));
}

/* Composites one sample or segment of opacity alpha (UQ1.31) and colour c (UQ1.15 each): the
 * one compositor of the ray caster (Sabella's table colours are 0, so it adds no colour). */
QVR__INLINE void qvr__composite(qvr__acc *s, uint32_t alpha, const uint32_t c[3], bool f2b)
{
    if (f2b) {
        uint32_t w = qvr__mul_uq31(s->T, alpha);
        s->T -= w;
        s->c[0] += qvr__mul_uq31_uq15(w, c[0]);
        s->c[1] += qvr__mul_uq31_uq15(w, c[1]);
        s->c[2] += qvr__mul_uq31_uq15(w, c[2]);
        if (s->T < s->t_stop) s->stopped = true;
    } else {
        uint32_t keep = QVR_UQ31_ONE - alpha;
        s->A = qvr__mul_uq31(s->A, keep) + alpha;
        s->c[0] = qvr__mul_uq31(s->c[0], keep) + qvr__mul_uq31_uq15(alpha, c[0]);
        s->c[1] = qvr__mul_uq31(s->c[1], keep) + qvr__mul_uq31_uq15(alpha, c[1]);
        s->c[2] = qvr__mul_uq31(s->c[2], keep) + qvr__mul_uq31_uq15(alpha, c[2]);
    }
}

/* One full uniform step at value f (Q.11): the context's opacity table for the step, linear
 * between entries, and the TF colour there. */
QVR__INLINE void qvr__sample_full(const qvr_context *ctx, qvr__acc *s, int32_t f, bool u8, bool f2b)
{
    const uint32_t u = u8 ? (uint32_t)f : (uint32_t)f >> ctx->value_shift;
    const uint32_t i = u >> QVR__FRAC_BITS;
    const int32_t r = (int32_t)(u & QVR__FRAC_MASK);
    const uint32_t *t = ctx->tf_alpha_step + i;
    const uint32_t a0 = t[0], a1 = t[1];
    if ((a0 | a1) == 0) return;
    const uint32_t alpha = qvr__lerp_u32(a0, a1, (uint32_t)r);
    const uint16_t *ct = ctx->tf_color + 3 * i;
    const int32_t c0 = ct[0], c1 = ct[1], c2 = ct[2];
    const uint32_t c[3] = {(uint32_t)(c0 + (((ct[3] - c0) * r) >> QVR__FRAC_BITS)),
                           (uint32_t)(c1 + (((ct[4] - c1) * r) >> QVR__FRAC_BITS)),
                           (uint32_t)(c2 + (((ct[5] - c2) * r) >> QVR__FRAC_BITS))};
    qvr__composite(s, alpha, c, f2b);
}

/* ---- pre-integrated segments (cell scheme, and uniform steps with QVR_INTEGRATE_PREINT) ---- */
#if QVR_ENABLE_CELL
/* Integral of sigma (ch < 0) or c_ch*sigma from 0 to table position u (Q.11), UQ36.28. */
static inline uint64_t qvr__integral_at(const qvr_context *ctx, uint32_t u, int ch)
{
    uint32_t i = u >> QVR__FRAC_BITS;
    int32_t r = (int32_t)(u & QVR__FRAC_MASK);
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
    uint64_t lin = qvr__umul64(s0, (uint32_t)r) >> QVR__FRAC_BITS;
    uint64_t quad = qvr__umul64(s1 >= s0 ? s1 - s0 : s0 - s1, (uint32_t)(r * r)) >> (2 * QVR__FRAC_BITS + 1);
    return s1 >= s0 ? base + lin + quad : base + (lin > quad ? lin - quad : 0);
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
    int e = QVR__FRAC_BITS;             /* mean_q28 = (ds_q28 / du_raw) * 2^11 */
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


static inline void qvr__integrals_at(const qvr_context *ctx, uint32_t u, qvr__integrals *I)
{
    if (I->valid && I->u == u) return;
    I->u = u;
    I->valid = true;
    I->v[0] = qvr__integral_at(ctx, u, -1);
    for (int ch = 0; ch < 3; ch++) I->v[ch + 1] = qvr__integral_at(ctx, u, ch);
}

/* One segment from value f0 to f1 (Q.11), the field linear along it: its mean extinction
 * (UQ4.28) and sigma-weighted mean colour (UQ1.15), through the integral tables; false if it
 * adds nothing. prev holds the integrals at the segment's start (or nothing) and is left
 * holding those at its end. */
static QVR__NOINLINE bool qvr__segment_eval(const qvr_context *ctx, int32_t f0, int32_t f1,
                                            qvr__integrals *prev, uint32_t *sigma_out, uint32_t c[3])
{
    uint32_t u0 = (uint32_t)f0 >> ctx->value_shift, u1 = (uint32_t)f1 >> ctx->value_shift;
    uint32_t lo = u0 < u1 ? u0 : u1, du = u0 < u1 ? u1 - u0 : u0 - u1, sigma;
    if (du < 256) {
        /* within an eighth of a table interval sigma is linear: the midpoint is exact */
        uint32_t um = lo + (du >> 1);
        sigma = qvr__sigma_at(ctx, um);
        if (sigma == 0) return false;
        for (int ch = 0; ch < 3; ch++) c[ch] = qvr__color_at(ctx, um, ch);
    } else {
        qvr__integrals end;
        qvr__integrals_at(ctx, u0, prev);
        end.valid = false;
        qvr__integrals_at(ctx, u1, &end);
        /* S and K are non-decreasing in u, so every difference has the sign of u1 - u0; but
         * each value is rounded on its own (the table's entry plus the truncated partial
         * interval), so where the integrand is zero two of them can come out one LSB out of
         * order across a table entry: such a difference is 0, not a wrapped 2^64 - 1 (which
         * made a colourless range's colour 1) */
        const qvr__integrals *a = u0 < u1 ? prev : &end, *b = u0 < u1 ? &end : prev;
        const uint64_t dS = b->v[0] > a->v[0] ? b->v[0] - a->v[0] : 0u;
        sigma = qvr__mean_sigma(dS, du);
        for (int ch = 0; ch < 3; ch++)
            c[ch] = qvr__ratio_uq15(b->v[ch + 1] > a->v[ch + 1] ? b->v[ch + 1] - a->v[ch + 1] : 0u, dS);
        *prev = end;
        if (dS == 0) return false;
    }
    *sigma_out = sigma;
    return true;
}

/* Composites the segment from f0 to f1 of length ds. */
QVR__INLINE void qvr__segment(const qvr_context *ctx, qvr__acc *s, int32_t f0, int32_t f1, qvr__len ds,
                              void *integrals, bool f2b)
{
    uint32_t sigma, c[3];
    if (qvr__segment_eval(ctx, f0, f1, (qvr__integrals *)integrals, &sigma, c))
        qvr__composite(s, qvr__alpha(sigma, ds), c, f2b);
}
#endif

/* ---- lit samples: shading, scattering and 2D TFs (QVR_ENABLE_SHADE) ---- */
#if QVR_ENABLE_SHADE
/* Shades the colour c (UQ1.15) of a sample or segment whose shading position is pos (Q16.32):
 * the gradient there (g, when the 2D TF already has it), the light factors, Blinn-Phong. */
static QVR__NOINLINE void qvr__light_color(const qvr__walk *w, qvr__acc *s, const int64_t pos[3],
                                           const int32_t *g_known, uint32_t c[3])
{
    const qvr__shade_frame *f = w->sh->f;
    int32_t g[3] = {0, 0, 0};
    uint32_t T_l[QVR_MAX_LIGHTS];
    for (uint32_t l = 0; l < QVR_MAX_LIGHTS; l++) T_l[l] = QVR_UQ31_ONE;
    if (f->shade) {
        if (g_known) {
            for (int a = 0; a < 3; a++) g[a] = g_known[a];
        } else {
            qvr__gradient_at(w->ctx, pos, g);
            s->grads++;
        }
    }
    if (f->scatter) qvr__light_at(w->ctx, pos, T_l);
    qvr__shade_color(w->sh, g, T_l, c, c);
}

#if QVR_ENABLE_TF2D
/* The 2D TF at value f (Q.11) and the gradient at pos: a full step's opacity (UQ1.31) or the
 * extinction (UQ4.28) into *x, the colour (UQ1.15) into c, the gradient into g; bilinear
 * between nodes, the last node's beyond it. False when it is transparent. */
static QVR__NOINLINE bool qvr__classify_2d(const qvr__walk *w, qvr__acc *s, int32_t f, const int64_t pos[3],
                                           bool full, uint32_t *x, uint32_t c[3], int32_t g[3])
{
    const qvr_context *ctx = w->ctx;
    const uint32_t VN = QVR_TF2D_VALUE_NODES, GN = QVR_TF2D_GRAD_NODES;
    qvr__gradient_at(ctx, pos, g);
    s->grads++;
    /* |g| (UQ24.8, floor) and its node position j = 32 |g| / gmag_max in Q.11 */
    const uint64_t g2 = (uint64_t)qvr__smul64(g[0], g[0]) + (uint64_t)qvr__smul64(g[1], g[1]) +
                        (uint64_t)qvr__smul64(g[2], g[2]);
    const uint64_t mag = qvr_isqrt64(g2);
    uint64_t gp = qvr_udiv64(mag << 16, ctx->tf2d_gmag_max_q8);
    const uint32_t gmax_pos = (GN - 1u) << QVR__FRAC_BITS, vmax_pos = (VN - 1u) << QVR__FRAC_BITS;
    uint32_t gpos = gp > gmax_pos ? gmax_pos : (uint32_t)gp;
    uint32_t vpos = QVR__W_U8(w) ? (uint32_t)f : (uint32_t)f >> 8; /* u16: value node i at 256 i */
    if (vpos > vmax_pos) vpos = vmax_pos;
    uint32_t i = vpos >> QVR__FRAC_BITS, j = gpos >> QVR__FRAC_BITS;
    uint32_t rv = vpos & QVR__FRAC_MASK, rg = gpos & QVR__FRAC_MASK;
    if (i == VN - 1u) { i--; rv = QVR__FRAC_ONE; }
    if (j == GN - 1u) { j--; rg = QVR__FRAC_ONE; }
    const size_t n00 = (size_t)j * VN + i, n01 = n00 + VN;
    const uint32_t *t = full ? ctx->tf2d_alpha_step : ctx->tf2d_sigma;
    const uint32_t lo = qvr__lerp_u32(t[n00], t[n00 + 1], rv), hi = qvr__lerp_u32(t[n01], t[n01 + 1], rv);
    *x = qvr__lerp_u32(lo, hi, rg);
    if (*x == 0) return false;
    for (int ch = 0; ch < 3; ch++) {
        const uint16_t *k = ctx->tf2d_color + ch;
        const int32_t a0 = k[3 * n00], a1 = k[3 * (n00 + 1)], b0 = k[3 * n01], b1 = k[3 * (n01 + 1)];
        const int32_t e0 = a0 + (((a1 - a0) * (int32_t)rv) >> QVR__FRAC_BITS);
        const int32_t e1 = b0 + (((b1 - b0) * (int32_t)rv) >> QVR__FRAC_BITS);
        c[ch] = (uint32_t)(e0 + (((e1 - e0) * (int32_t)rg) >> QVR__FRAC_BITS));
    }
    return true;
}
#endif

/* A lit sample at value f (Q.11), position pos: a full uniform step (its opacity from the step
 * tables) or a length ds (1 - exp(-sigma ds)); classified by the 1D or 2D TF, shaded and
 * scattered, composited. The 1D table (the 2D TF's envelope with a 2D TF) rejects transparent
 * values before any gradient is touched. */
QVR__INLINE void qvr__lit_sample(const qvr__walk *w, qvr__acc *s, int32_t f, const int64_t pos[3], bool full,
                                 qvr__len ds, bool u8, bool f2b)
{
    const qvr_context *ctx = w->ctx;
    const uint32_t u = u8 ? (uint32_t)f : (uint32_t)f >> ctx->value_shift;
    const uint32_t i = u >> QVR__FRAC_BITS, r = u & QVR__FRAC_MASK;
    const uint32_t *t = full ? ctx->tf_alpha_step : ctx->tf_sigma;
    if ((t[i] | t[i + 1]) == 0) return;
    uint32_t x, c[3];
    const int32_t *g_known = NULL;
    int32_t g[3];
#if QVR_ENABLE_TF2D
    if (w->tf2d) {
        if (!qvr__classify_2d(w, s, f, pos, full, &x, c, g)) return;
        g_known = g;
    } else
#endif
    {
        x = qvr__lerp_u32(t[i], t[i + 1], r);
        for (int ch = 0; ch < 3; ch++) c[ch] = qvr__color_at(ctx, u, ch);
    }
    (void)g;
    if (w->sh) qvr__light_color(w, s, pos, g_known, c);
    qvr__composite(s, full ? x : qvr__alpha(x, ds), c, f2b);
}

#if QVR_ENABLE_CELL
/* A pre-integrated segment (1D TF) from f0 to f1, shaded at its midpoint mid (Q16.32). */
QVR__INLINE void qvr__lit_segment(const qvr__walk *w, qvr__acc *s, int32_t f0, int32_t f1, const int64_t mid[3],
                                  qvr__len ds, void *integrals, bool f2b)
{
    uint32_t sigma, c[3];
    if (!qvr__segment_eval(w->ctx, f0, f1, (qvr__integrals *)integrals, &sigma, c)) return;
    if (w->sh) qvr__light_color(w, s, mid, NULL, c);
    qvr__composite(s, qvr__alpha(sigma, ds), c, f2b);
}
#endif

/* The midpoint of two Q16.32 positions. */
static inline void qvr__midpoint(const int64_t a[3], const int64_t b[3], int64_t m[3])
{
    for (int k = 0; k < 3; k++) m[k] = a[k] + ((b[k] - a[k]) >> 1);
}
#endif

/* ---- Sabella's quantities (QVR_ENABLE_SABELLA_MAP) ---- */
#if QVR_ENABLE_SABELLA_MAP
/* rho16 of a value f (Q.11): u8 the value in UQ8.8 (rho = 1 at QVR__RHO16_U8), u16 the value
 * (QVR__RHO16_U16), both rounded to nearest; at most 65535. */
QVR__INLINE uint32_t qvr__rho16(int32_t f, bool u8)
{
    if (u8) return ((uint32_t)f + 4u) >> 3;
    const uint32_t r = ((uint32_t)f + 1024u) >> QVR__FRAC_BITS;
    return r > 65535u ? 65535u : r;
}

/* t of a walk position (Q16.32) from the ray's entry, Q16.14: the dot product of its offset
 * (truncated to Q16.16, < 2^29) with the unit direction (Q2.30); < 2^61 summed, so no overflow.
 * Clamped at 0 (a point at the entry may round below it). */
QVR__INLINE int32_t qvr__q_t(const qvr__walk *w, const int64_t pos[3])
{
    int64_t t = 0;
    for (int a = 0; a < 3; a++) t += ((pos[a] - w->q_origin[a]) >> 16) * (int64_t)w->q_dir[a];
    t >>= 32;
    return t < 0 ? 0 : (int32_t)t;
}

/* Adds an unsigned 64-bit term to the 128-bit moment. */
static inline void qvr__q_moment_add(qvr__quant *q, uint64_t term)
{
    q->mom6_lo += term;
    q->mom6_hi += q->mom6_lo < term;
}

/* A point of value f at t (Q16.14) as a candidate for the peak: front to back the first of equal
 * values wins, back to front the last, so both orders keep the nearest. */
QVR__INLINE void qvr__q_peak(qvr__quant *q, int32_t f, int32_t t, bool f2b)
{
    if (f > q->peak_f || (!f2b && f == q->peak_f)) {
        q->peak_f = f;
        q->peak_t = t;
    }
}

/* A midpoint sample of value f at t (Q16.14) standing for the weight W (<= 2^8 * 4, a full step
 * 256): M, D, and the midpoint rule's mass and moment. Term bounds: rho16 W <= 2^26, 6 t rho16
 * W < 2^56. */
QVR__INLINE void qvr__q_sample(qvr__acc *s, int32_t f, int32_t t, uint32_t W, bool u8, bool f2b)
{
    qvr__q_peak(&s->q, f, t, f2b);
    const uint64_t rw = (uint64_t)qvr__rho16(f, u8) * W;
    s->q.mass2 += 2u * rw;
    qvr__q_moment_add(&s->q, 6u * (uint64_t)(uint32_t)t * rw);
}

/* A segment with rho linear from fa at ta to fb at tb (Q16.14), weight W (its length: <= 2^17):
 * int rho = W (ra + rb) / 2 and int t rho = W (ta (2 ra + rb) + tb (ra + 2 rb)) / 6 exactly (the
 * order of the ends does not matter). Term bound: 2^17 * 2 * 2^27 * 3 * 2^16 < 2^63. */
QVR__INLINE void qvr__q_segment(qvr__acc *s, int32_t fa, int32_t ta, int32_t fb, int32_t tb, uint32_t W, bool u8)
{
    const uint64_t ra = qvr__rho16(fa, u8), rb = qvr__rho16(fb, u8);
    s->q.mass2 += (uint64_t)W * (ra + rb);
    const uint64_t inner = (uint64_t)(uint32_t)ta * (2u * ra + rb) + (uint64_t)(uint32_t)tb * (ra + 2u * rb);
    qvr__q_moment_add(&s->q, inner * W);
}

/* The weight of the ray's short last interval, round(256 ds / ds_step) (ds <= ds_step, both
 * unit distances with 32-bit mantissas: 2^-24 relative), at most QVR__Q_STEP_W. */
static uint32_t qvr__q_tail_weight(qvr__len ds, qvr__len ds_step)
{
    if (ds.m == 0 || ds_step.m == 0) return 0;
    const int32_t sh = 8 + ds_step.e - ds.e;
    if (sh < -40) return 0;
    const uint64_t num = sh >= 0 ? (sh > 31 ? (uint64_t)1 << 63 : (uint64_t)ds.m << sh) : (uint64_t)ds.m >> -sh;
    const uint64_t W = qvr_udiv64(num + ds_step.m / 2u, ds_step.m);
    return W > QVR__Q_STEP_W ? QVR__Q_STEP_W : (uint32_t)W;
}

/* After a composite in quantity mode: an early stop ends only I unless stop_all. */
QVR__INLINE void qvr__q_after_composite(const qvr__walk *w, qvr__acc *s)
{
    if (s->stopped && !w->stop_all) {
        s->stopped = false;
        s->i_done = true;
    }
}
#endif

/* One point of the uniform walk at value f: a midpoint sample (composited with the step's
 * opacity table), or, with pre-integration, the end of the segment from the previous point;
 * MIP keeps the largest value. */
QVR__INLINE void qvr__point(const qvr__walk *w, qvr__acc *s, int32_t f, const int64_t pos[3], bool u8,
                            bool f2b, bool mip, bool preint, bool lit, bool quant)
{
    (void)pos;
    (void)lit;
    (void)quant;
#if QVR_ENABLE_SABELLA_MAP
    if (quant) {
        /* Sabella's quantities: every point counts; I until early termination ends it */
        const int32_t t = qvr__q_t(w, pos);
        if (!preint) {
            qvr__q_sample(s, f, t, QVR__Q_STEP_W, u8, f2b);
            if (!s->i_done) {
                qvr__sample_full(w->ctx, s, f, u8, f2b);
                qvr__q_after_composite(w, s);
            }
            return;
        }
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
        qvr__q_peak(&s->q, f, t, f2b);
        if (s->have_prev) {
            qvr__q_segment(s, s->f_prev, s->q_prev_t, f, t, s->q_seg_w, u8);
            if (!s->i_done) {
                qvr__segment(w->ctx, s, s->f_prev, f, s->seg_ds, w->integrals, f2b);
                qvr__q_after_composite(w, s);
            }
        }
        s->q_prev_t = t;
        s->q_seg_w = QVR__Q_STEP_W;
        s->seg_ds = w->ds;
        s->f_prev = f;
        s->have_prev = true;
#endif
        return;
    }
#endif
    if (mip) {
        if (f > s->mip) s->mip = f;
    } else if (!preint) {
#if QVR_ENABLE_SHADE
        if (lit) {
            qvr__lit_sample(w, s, f, pos, true, w->ds, u8, f2b);
            return;
        }
#endif
        qvr__sample_full(w->ctx, s, f, u8, f2b);
    } else {
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
#if QVR_ENABLE_SHADE
        if (lit) {
            if (s->have_prev) {
                int64_t mid[3];
                qvr__midpoint(s->prev_pos, pos, mid);
                qvr__lit_segment(w, s, s->f_prev, f, mid, s->seg_ds, w->integrals, f2b);
            }
            for (int a = 0; a < 3; a++) s->prev_pos[a] = pos[a];
        } else
#endif
        if (s->have_prev) qvr__segment(w->ctx, s, s->f_prev, f, s->seg_ds, w->integrals, f2b);
#endif
        s->seg_ds = w->ds;
        s->f_prev = f;
        s->have_prev = true;
    }
}

/* The value at any position of the ray (clamped), for the few points outside the interior
 * run: one copy, not inlined. */
static QVR__NOINLINE int32_t qvr__value_any(const qvr__walk *w, const int64_t pos[3])
{
#if QVR_ENABLE_U16
    if (!QVR__W_U8(w)) return qvr__value_clamped(w, pos, false);
#endif
    return qvr__value_clamped(w, pos, true);
}

/* A point outside the interior run (cell and fraction clamped to the grid): the walk's own
 * model, not specialised (a few per ray). */
static QVR__NOINLINE void qvr__point_clamped(const qvr__walk *w, qvr__acc *s, const int64_t pos[3])
{
    qvr__point(w, s, qvr__value_any(w, pos), pos, QVR__W_U8(w), QVR__W_F2B(w), QVR__W_MIP(w), QVR__W_PREINT(w),
               QVR__W_LIT(w), QVR__W_QUANT(w));
}

/* The ray's short last interval [K h, t_len]: its midpoint sample with opacity
 * 1 - exp(-sigma ds), or the segment to (or from, back to front) its end point. */
static QVR__NOINLINE void qvr__tail(const qvr__walk *w, qvr__acc *s, const int64_t pos[3], qvr__len ds,
                                    bool first)
{
    const qvr_context *ctx = w->ctx;
    const int32_t f = qvr__value_any(w, pos);
    if (QVR__W_MIP(w)) {
        if (f > s->mip) s->mip = f;
        return;
    }
#if QVR_ENABLE_SABELLA_MAP
    if (QVR__W_QUANT(w)) {
        /* the short last interval: weight W (h/256 units) instead of a full step's */
        const int32_t t = qvr__q_t(w, pos);
        const bool u8 = QVR__W_U8(w), f2b = QVR__W_F2B(w);
        const uint32_t W = qvr__q_tail_weight(ds, w->ds);
        if (!QVR__W_PREINT(w)) {
            qvr__q_sample(s, f, t, W, u8, f2b);
        } else {
            qvr__q_peak(&s->q, f, t, f2b);
            if (first) {
                s->q_prev_t = t;
                s->q_seg_w = W;
            } else if (s->have_prev) {
                qvr__q_segment(s, s->f_prev, s->q_prev_t, f, t, W, u8);
            }
        }
        if (s->i_done) {
            /* I has ended: keep only the segment state for the points still to come */
            if (QVR__W_PREINT(w) && first) {
                s->f_prev = f;
                s->have_prev = true;
                s->seg_ds = ds;
            }
            return;
        }
    }
#endif
    if (QVR__W_PREINT(w)) {
        if (first) {
            s->f_prev = f;
            s->have_prev = true;
            s->seg_ds = ds;
#if QVR_ENABLE_SHADE
            for (int a = 0; a < 3; a++) s->prev_pos[a] = pos[a];
#endif
        }
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
        else if (s->have_prev) {
#if QVR_ENABLE_SHADE
            if (QVR__W_LIT(w)) {
                int64_t mid[3];
                qvr__midpoint(s->prev_pos, pos, mid);
                qvr__lit_segment(w, s, s->f_prev, f, mid, ds, w->integrals, w->f2b);
                return;
            }
#endif
            qvr__segment(ctx, s, s->f_prev, f, ds, w->integrals, w->f2b);
#if QVR_ENABLE_SABELLA_MAP
            if (QVR__W_QUANT(w)) qvr__q_after_composite(w, s);
#endif
        }
#endif
        return;
    }
#if QVR_ENABLE_SHADE
    if (QVR__W_LIT(w)) {
        qvr__lit_sample(w, s, f, pos, false, ds, QVR__W_U8(w), QVR__W_F2B(w));
        return;
    }
#endif
    const uint32_t u = (uint32_t)f >> ctx->value_shift;
    const uint32_t sigma = qvr__sigma_at(ctx, u);
    if (sigma == 0) return;
    uint32_t c[3];
    for (int ch = 0; ch < 3; ch++) c[ch] = qvr__color_at(ctx, u, ch);
    qvr__composite(s, qvr__alpha(sigma, ds), c, QVR__W_F2B(w));
#if QVR_ENABLE_SABELLA_MAP
    if (QVR__W_QUANT(w)) qvr__q_after_composite(w, s);
#endif
}

/* ---- the uniform walk ---- */

void qvr__samples_set_step(qvr__samples *S, const int64_t inc[3])
{
    for (int a = 0; a < 3; a++) {
        S->inc[a] = inc[a];
        S->D[a] = qvr__divisor_make((uint64_t)(inc[a] < 0 ? -inc[a] : inc[a]));
        S->q8[a] = S->r8[a] = 0;
        if (S->D[a].m) S->q8[a] = qvr__divisor_divmod(&S->D[a], (uint64_t)1 << QVR__BLOCK_Q32_LOG2, &S->r8[a]);
    }
}

/* The first walk index j >= 0 whose position lies beyond X in the direction of travel (at or
 * above X moving up, below X moving down); QVR__NEVER if there is none. */
static int64_t qvr__first_beyond(const qvr__samples *S, int a, int64_t X)
{
    const int64_t b = S->base[a];
    uint64_t r, q;
    if (S->inc[a] > 0) {
        if (b >= X) return 0;
        q = qvr__divisor_divmod(&S->D[a], (uint64_t)(X - b - 1), &r);
    } else if (S->inc[a] < 0) {
        if (b < X) return 0;
        q = qvr__divisor_divmod(&S->D[a], (uint64_t)(b - X), &r);
    } else {
        return QVR__NEVER;
    }
    return q >= (uint64_t)QVR__NEVER ? QVR__NEVER : (int64_t)q + 1;
}

/* Narrows [*j0, *j1) to the walk indices whose position on axis a lies in [L, U); lo_open /
 * hi_open drop the bound on that side. */
static void qvr__clip_axis(const qvr__samples *S, int a, int64_t L, bool lo_open, int64_t U,
                           bool hi_open, int64_t *j0, int64_t *j1)
{
    int64_t first, end;
    if (S->inc[a] == 0) {
        const int64_t b = S->base[a];
        if ((!lo_open && b < L) || (!hi_open && b >= U)) *j1 = *j0;
        return;
    }
    if (S->inc[a] > 0) {
        first = lo_open ? 0 : qvr__first_beyond(S, a, L);
        end = hi_open ? QVR__NEVER : qvr__first_beyond(S, a, U);
    } else {
        first = hi_open ? 0 : qvr__first_beyond(S, a, U);
        end = lo_open ? QVR__NEVER : qvr__first_beyond(S, a, L);
    }
    if (first > *j0) *j0 = first;
    if (end < *j1) *j1 = end;
    if (*j1 < *j0) *j1 = *j0;
}

/* Block stepping: per axis, the walk index of the first sample in the next block along the
 * direction of travel is k_next = floor(M / D) + 1, with M mod D kept in rem. */
typedef struct {
    int64_t k_next[3];
    uint64_t rem[3];
    size_t blin;               /* linear index of the current block */
    int64_t bstride[3];        /* linear index step per block along the direction, signed */
} qvr__blockwalk;

/* Starts block stepping at the (interior) position pos. Three exact divisions by reciprocal. */
static QVR__NOINLINE void qvr__blockwalk_init(const qvr_context *ctx, const qvr__samples *S,
                                              const int64_t pos[3], qvr__blockwalk *B)
{
    const int64_t stride[3] = {1, (int64_t)ctx->nblk[0], (int64_t)qvr__umul64(ctx->nblk[0], ctx->nblk[1])};
    B->blin = 0;
    for (int a = 0; a < 3; a++) {
        const int32_t blk = (int32_t)(pos[a] >> QVR__BLOCK_Q32_LOG2);
        B->blin += (size_t)blk * (size_t)stride[a];
        const int64_t b = S->base[a];
        if (S->inc[a] > 0) {
            const int64_t X = (int64_t)(blk + 1) << QVR__BLOCK_Q32_LOG2;
            B->k_next[a] = (int64_t)qvr__divisor_divmod(&S->D[a], (uint64_t)(X - b - 1), &B->rem[a]) + 1;
            B->bstride[a] = stride[a];
        } else if (S->inc[a] < 0) {
            const int64_t X = (int64_t)blk << QVR__BLOCK_Q32_LOG2;
            B->k_next[a] = (int64_t)qvr__divisor_divmod(&S->D[a], (uint64_t)(b - X), &B->rem[a]) + 1;
            B->bstride[a] = -stride[a];
        } else {
            B->k_next[a] = QVR__NEVER;
            B->rem[a] = 0;
            B->bstride[a] = 0;
        }
    }
}

/* Moves every axis whose next block starts at walk index j into that block: add the block's
 * length q8*D + r8 to M (no division). */
QVR__INLINE void qvr__blockwalk_cross(const qvr__samples *S, qvr__blockwalk *B, int64_t j)
{
    for (int a = 0; a < 3; a++) {
        if (B->k_next[a] != j) continue;
        B->blin = (size_t)((int64_t)B->blin + B->bstride[a]);
        B->rem[a] += S->r8[a];
        B->k_next[a] += (int64_t)S->q8[a];
        if (B->rem[a] >= S->D[a].m) {
            B->rem[a] -= S->D[a].m;
            B->k_next[a]++;
        }
    }
}

/* The walk index where the ray leaves the cube of blocks within Chebyshev distance r of the
 * current block (r >= 1): per axis the first sample r blocks past the next face. */
static QVR__NOINLINE int64_t qvr__cube_exit(const qvr__samples *S, const qvr__blockwalk *B, uint32_t r)
{
    int64_t k = QVR__NEVER;
    for (int a = 0; a < 3; a++) {
        if (B->bstride[a] == 0) continue;
        /* M + r 2^35 = (k_next - 1 + r q8) D + rem + r r8 */
        uint64_t rr, q = qvr__divisor_divmod(&S->D[a], (uint64_t)qvr__mul_count_i64(r, (int64_t)S->r8[a]) + B->rem[a], &rr);
        int64_t ka = B->k_next[a] + qvr__mul_count_i64(r, (int64_t)S->q8[a]) + (int64_t)q;
        if (ka < k) k = ka;
    }
    return k;
}

/* Whether the current block can be skipped, and how far (the Chebyshev radius plus one of the
 * cube of transparent blocks around it; 1 = just this block). 0: the block must be walked. */
QVR__INLINE uint32_t qvr__block_skip(const qvr_context *ctx, const qvr__acc *s, size_t blin, bool mip)
{
    if (mip) return s->mip >= 0 && ((int32_t)ctx->block_minmax[2 * blin + 1] << QVR__FRAC_BITS) <= s->mip;
    return ctx->block_dist[blin];
}

/* A ray's uniform walk, planned once: the walk frame, the interior run and the tail. */
typedef struct {
    qvr__samples S;            /* walk frame: j = 0..n-1 */
    int64_t n, i0, i1;         /* interior run [i0, i1) */
    bool have_tail;
    int64_t tail_pos[3];
    qvr__len tail_ds;
} qvr__plan;

/*
 * Plans the uniform walk of one ray. Midpoint samples lie at t_k = (k + 1/2) h, k = 0..K-1,
 * from the entry point; the shorter last interval [K h, t_len] is sampled at its midpoint with
 * its own length. Pre-integration takes the points t_k = k h, k = 0..K, and the end point
 * t_len, and integrates each segment between consecutive points with the field linear along
 * it. Back to front walks the same samples (or segments) in the opposite order. False when the
 * ray has nothing to walk.
 */
static QVR__NOINLINE bool qvr__plan_ray(const qvr__walk *w, qvr__acc *s, const qvr_ray *ray,
                                        qvr__plan *P)
{
    const qvr_context *ctx = w->ctx;
    const bool preint = QVR__W_PREINT(w), mip = QVR__W_MIP(w), f2b = QVR__W_F2B(w);
    const qvr__ray_steps *shared = ray->shared;
    const int64_t h = ray->h_q32, t_end = (int64_t)ray->t_len << 16;
    if (w->last[0] < 0 || w->last[1] < 0 || w->last[2] < 0 || t_end <= 0) return false;
    const int64_t K = shared ? (int64_t)qvr__divisor_div(&shared->h, (uint64_t)t_end) : t_end / h;
    qvr__samples *S = &P->S;
    int64_t inc_f[3], p0[3];
    for (int a = 0; a < 3; a++) {
        inc_f[a] = shared ? shared->S.inc[a] : qvr_mul_shr_i64(h, ray->dir[a], 30);
        p0[a] = ((int64_t)ray->p_in[a] << 16) +
                (preint ? 0 : shared ? shared->half[a] : qvr_mul_shr_i64(h / 2, ray->dir[a], 30));
    }
    if (shared) *S = shared->S;
    else qvr__samples_set_step(S, inc_f);
    for (int a = 0; a < 3; a++) S->base[a] = p0[a];
    /* points: midpoint samples 0..K-1, or segment ends 0..K */
    const int64_t n_points = preint ? K + 1 : K;
    int64_t k_lo = 0, k_hi = n_points;
    if (ctx->cfg.leap && !mip) {
        /* emission-absorption and Sabella: only the content box adds light; outside it every
         * block is transparent (with pre-integration one point more on each side, for the
         * segments that cross into the box) */
        if (!ctx->content_any) return false;
        for (int a = 0; a < 3 && k_lo < k_hi; a++) {
            const uint32_t lo = ctx->content_blk_lo[a], hi = ctx->content_blk_hi[a];
            qvr__clip_axis(S, a, (int64_t)lo << QVR__BLOCK_Q32_LOG2, lo == 0,
                           (int64_t)(hi + 1) << QVR__BLOCK_Q32_LOG2, hi + 1 >= ctx->nblk[a], &k_lo, &k_hi);
        }
        /* an empty range keeps its place: at the end of the points the tail may still lie in
         * the box */
        if (k_lo > n_points) k_lo = n_points;
        if (k_hi < k_lo) k_hi = k_lo;
        if (k_hi > n_points) k_hi = n_points;
        if (preint) {
            if (k_lo > 0) k_lo--;
            if (k_hi < n_points) k_hi++;
        }
    }
    /* the shorter last interval: its sample (midpoint) or its end point (pre-integration) */
    const int64_t full_end = qvr_mul_shr_i64(K, h, 0);
    P->have_tail = full_end < t_end && k_hi == n_points;
    if (P->have_tail) {
        const int64_t len = t_end - full_end, at = preint ? t_end : full_end + len / 2;
        for (int a = 0; a < 3; a++)
            P->tail_pos[a] = ((int64_t)ray->p_in[a] << 16) + qvr_mul_shr_i64(at, ray->dir[a], 30);
        P->tail_ds = qvr__len_from_u64(qvr_muldiv_u64(ctx->uniform_ds_q32, (uint64_t)len, (uint64_t)h), 32);
        P->have_tail = P->tail_ds.m != 0;
    }
    /* the walk frame */
    P->n = k_hi - k_lo;
    if (P->n <= 0 && !P->have_tail) return false;
    s->hit = true;
    const int64_t first = f2b ? k_lo : k_hi - 1;
    for (int a = 0; a < 3; a++) {
        S->base[a] = p0[a] + qvr__mul_count_i64(first, inc_f[a]);
        S->inc[a] = f2b ? inc_f[a] : -inc_f[a];
    }
    /* the interior run [i0, i1): all three axes in [0, last + 1); positions move monotonically,
     * so when the first and last samples are inside, all are */
    P->i0 = 0;
    P->i1 = P->n > 0 ? P->n : 0;
    bool inside = P->n > 0;
    for (int a = 0; a < 3 && inside; a++) {
        const int64_t top = (int64_t)(w->last[a] + 1) << 32;
        const int64_t pa = S->base[a], pb = S->base[a] + qvr__mul_count_i64(P->n - 1, S->inc[a]);
        inside = pa >= 0 && pa < top && pb >= 0 && pb < top;
    }
    if (!inside)
        for (int a = 0; a < 3 && P->i0 < P->i1; a++)
            qvr__clip_axis(S, a, 0, false, (int64_t)(w->last[a] + 1) << 32, false, &P->i0, &P->i1);
    return true;
}

/* Position of walk index j. */
static inline void qvr__pos_at(const qvr__samples *S, int64_t j, int64_t pos[3])
{
    for (int a = 0; a < 3; a++) pos[a] = S->base[a] + qvr__mul_count_i64(j, S->inc[a]);
}

/* The hot loops keep three positions in scalar registers; GCC's vectoriser would pack two of
 * them into one SSE register and pay more to take them apart than it saves. */
#if defined(__GNUC__) && !defined(__clang__)
#define QVR__HOT __attribute__((optimize("no-tree-vectorize")))
#else
#define QVR__HOT
#endif

/* A run of count interior samples from pos, front to back, emission-absorption (also Sabella,
 * whose table colours are 0): the same arithmetic as qvr__sample_full and qvr__composite,
 * written with the accumulation and the positions in scalar locals so that the loop keeps them
 * in registers. Leaves pos at the next sample; returns the samples taken (fewer than count when
 * the ray stops early). */
QVR__INLINE int64_t qvr__run_f2b(const qvr_context *ctx, qvr__acc *s, const void *vox, size_t sy,
                                 size_t sz, int64_t pos[3], const int64_t inc[3], int64_t count, bool u8)
{
    int64_t px = pos[0], py = pos[1], pz = pos[2];
    const int64_t ix = inc[0], iy = inc[1], iz = inc[2];
    const uint32_t *const astep = ctx->tf_alpha_step;
    const uint16_t *const col = ctx->tf_color;
    const uint32_t vshift = ctx->value_shift, t_stop = s->t_stop;
    uint32_t T = s->T, C0 = s->c[0], C1 = s->c[1], C2 = s->c[2];
    int64_t k = 0;
    while (k < count) {
        const size_t idx = (size_t)(px >> 32) + sy * (size_t)(py >> 32) + sz * (size_t)(pz >> 32);
        const int32_t f = qvr__trilinear_at(vox, idx, sy, sz, qvr__frac_of(px), qvr__frac_of(py),
                                            qvr__frac_of(pz), u8);
        px += ix;
        py += iy;
        pz += iz;
        k++;
        const uint32_t u = u8 ? (uint32_t)f : (uint32_t)f >> vshift;
        const uint32_t i = u >> QVR__FRAC_BITS;
        const int32_t r = (int32_t)(u & QVR__FRAC_MASK);
        const uint32_t a0 = astep[i], a1 = astep[i + 1];
        if ((a0 | a1) == 0) continue;
        const uint32_t w = qvr__mul_uq31(T, qvr__lerp_u32(a0, a1, (uint32_t)r));
        const uint16_t *ct = col + 3 * i;
        const int32_t c0 = ct[0], c1 = ct[1], c2 = ct[2];
        T -= w;
        C0 += qvr__mul_uq31_uq15(w, (uint32_t)(c0 + (((ct[3] - c0) * r) >> QVR__FRAC_BITS)));
        C1 += qvr__mul_uq31_uq15(w, (uint32_t)(c1 + (((ct[4] - c1) * r) >> QVR__FRAC_BITS)));
        C2 += qvr__mul_uq31_uq15(w, (uint32_t)(c2 + (((ct[5] - c2) * r) >> QVR__FRAC_BITS)));
        if (T < t_stop) {
            s->stopped = true;
            break;
        }
    }
    s->T = T;
    s->c[0] = C0;
    s->c[1] = C1;
    s->c[2] = C2;
    pos[0] = px;
    pos[1] = py;
    pos[2] = pz;
    return k;
}

/*
 * The interior run of a ray, block by block: the loop the work of a frame is spent in,
 * specialised by inlining for the voxel type, the order, MIP and pre-integration. Per sample:
 * the trilinear fetch, the table lookup and the composite; per block face: the next block's
 * flag; per transparent block (or cube of them): one leap.
 */
QVR__INLINE void qvr__walk_interior(const qvr__walk *w, qvr__acc *sp, const qvr__samples *S, int64_t j,
                                    int64_t i1, bool u8, bool f2b, bool mip, bool preint, bool lit, bool quant)
{
    const qvr_context *ctx = w->ctx;
    const bool leap = ctx->cfg.leap;
    const void *vox = ctx->vol.voxels;
    const size_t sy = w->sy, sz = w->sz;
    uint64_t samples = 0, leapt = 0;
    int64_t pos[3];
    qvr__pos_at(S, j, pos);
    qvr__blockwalk B;
    qvr__blockwalk_init(ctx, S, pos, &B);
    qvr__acc s = *sp;            /* in locals while the run goes on */
    while (j < i1 && !s.stopped) {
        int64_t kn = B.k_next[0];
        if (B.k_next[1] < kn) kn = B.k_next[1];
        if (B.k_next[2] < kn) kn = B.k_next[2];
        if (kn > i1) kn = i1;
        const uint32_t skip = leap ? qvr__block_skip(ctx, &s, B.blin, mip) : 0;
        if (skip) {
            leapt++;
            int64_t k_exit = kn;
            if (skip > 1) {
                k_exit = qvr__cube_exit(S, &B, skip - 1);
                if (k_exit > i1) k_exit = i1;
            }
            if (preint) {
                /* the segments into and out of a transparent stretch may add light: keep its
                 * first point, and its last one as the start of the next segment */
                samples++;
                qvr__point(w, &s, qvr__value_interior(vox, sy, sz, pos, u8), pos, u8, f2b, mip, preint, lit, quant);
                if (k_exit - 1 > j) {
                    int64_t q[3];
                    qvr__pos_at(S, k_exit - 1, q);
                    samples++;
                    s.f_prev = qvr__value_interior(vox, sy, sz, q, u8);
#if QVR_ENABLE_SABELLA_MAP
                    if (quant) s.q_prev_t = qvr__q_t(w, q);
#endif
#if QVR_ENABLE_SHADE
                    if (lit)
                        for (int a = 0; a < 3; a++) s.prev_pos[a] = q[a];
#endif
                }
            }
            if (k_exit >= i1) break;
            if (k_exit != kn) {
                j = k_exit;
                qvr__pos_at(S, j, pos);
                qvr__blockwalk_init(ctx, S, pos, &B);
                continue;
            }
            for (int a = 0; a < 3; a++) pos[a] += qvr__mul_count_i64(kn - j, S->inc[a]);
            j = kn;
        } else if (f2b && !mip && !preint && !lit && !quant) {
            const int64_t done = qvr__run_f2b(ctx, &s, vox, sy, sz, pos, S->inc, kn - j, u8);
            samples += (uint64_t)done;
            j += done;
            if (s.stopped || j >= i1) break;
        } else {
            const int64_t i0 = j;
            for (; j < kn; j++) {
                qvr__point(w, &s, qvr__value_interior(vox, sy, sz, pos, u8), pos, u8, f2b, mip, preint, lit, quant);
                pos[0] += S->inc[0];
                pos[1] += S->inc[1];
                pos[2] += S->inc[2];
                if (!mip && f2b && s.stopped) { j++; break; }
            }
            samples += (uint64_t)(j - i0);
            if (s.stopped || j >= i1) break;
        }
        qvr__blockwalk_cross(S, &B, j);
    }
    *sp = s;
    w->st->samples += samples;
    w->st->blocks_leapt += leapt;
}

#define QVR__INTERIOR_LQ(NAME, U8, F2B, MIP, PREINT, LIT, QUANT)                              \
    static QVR__NOINLINE QVR__HOT void NAME(const qvr__walk *w, qvr__acc *s, const qvr__samples *S,    \
                                   int64_t j, int64_t i1)                                    \
    {                                                                                        \
        qvr__walk_interior(w, s, S, j, i1, U8, F2B, MIP, PREINT, LIT, QUANT);                \
    }
#define QVR__INTERIOR_L(NAME, U8, F2B, MIP, PREINT, LIT) QVR__INTERIOR_LQ(NAME, U8, F2B, MIP, PREINT, LIT, false)
#define QVR__INTERIOR(NAME, U8, F2B, MIP, PREINT) QVR__INTERIOR_L(NAME, U8, F2B, MIP, PREINT, false)
/* One set of specialised interior loops per voxel type T (u8, u16); NAME_b2f / NAME_preint_b2f
 * are the back-to-front twins. */
#if QVR_ENABLE_B2F
#define QVR__INTERIOR_B2F(NAME, U8, PREINT) QVR__INTERIOR(NAME, U8, false, false, PREINT)
#else
#define QVR__INTERIOR_B2F(NAME, U8, PREINT)
#endif
#if QVR_ENABLE_MIP
#define QVR__INTERIOR_MIP(NAME, U8) QVR__INTERIOR(NAME, U8, true, true, false)
#else
#define QVR__INTERIOR_MIP(NAME, U8)
#endif
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
#define QVR__INTERIOR_PREINT(F2B_NAME, B2F_NAME, U8)                                          \
    QVR__INTERIOR(F2B_NAME, U8, true, false, true)                                            \
    QVR__INTERIOR_B2F(B2F_NAME, U8, true)
#else
#define QVR__INTERIOR_PREINT(F2B_NAME, B2F_NAME, U8)
#endif
/* The lit twins (shading, scattering, 2D TFs): the generic per-point path, never the fast run. */
#if QVR_ENABLE_SHADE
#if QVR_ENABLE_B2F
#define QVR__INTERIOR_LIT_B2F(NAME, U8, PREINT) QVR__INTERIOR_L(NAME, U8, false, false, PREINT, true)
#else
#define QVR__INTERIOR_LIT_B2F(NAME, U8, PREINT)
#endif
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
#define QVR__INTERIOR_LIT_PREINT(F2B_NAME, B2F_NAME, U8)                                      \
    QVR__INTERIOR_L(F2B_NAME, U8, true, false, true, true)                                    \
    QVR__INTERIOR_LIT_B2F(B2F_NAME, U8, true)
#else
#define QVR__INTERIOR_LIT_PREINT(F2B_NAME, B2F_NAME, U8)
#endif
#define QVR__INTERIORS_LIT(T, U8)                                                             \
    QVR__INTERIOR_L(qvr__interior_##T##_lit_f2b, U8, true, false, false, true)                \
    QVR__INTERIOR_LIT_B2F(qvr__interior_##T##_lit_b2f, U8, false)                             \
    QVR__INTERIOR_LIT_PREINT(qvr__interior_##T##_lit_preint_f2b, qvr__interior_##T##_lit_preint_b2f, U8)
#else
#define QVR__INTERIORS_LIT(T, U8)
#endif
/* The quantity twins (Sabella's M, D, C, S beside I): the generic per-point path too. */
#if QVR_ENABLE_SABELLA_MAP
#if QVR_ENABLE_B2F
#define QVR__INTERIOR_Q_B2F(NAME, U8, PREINT) QVR__INTERIOR_LQ(NAME, U8, false, false, PREINT, false, true)
#else
#define QVR__INTERIOR_Q_B2F(NAME, U8, PREINT)
#endif
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
#define QVR__INTERIOR_Q_PREINT(F2B_NAME, B2F_NAME, U8)                                        \
    QVR__INTERIOR_LQ(F2B_NAME, U8, true, false, true, false, true)                            \
    QVR__INTERIOR_Q_B2F(B2F_NAME, U8, true)
#else
#define QVR__INTERIOR_Q_PREINT(F2B_NAME, B2F_NAME, U8)
#endif
#define QVR__INTERIORS_Q(T, U8)                                                               \
    QVR__INTERIOR_LQ(qvr__interior_##T##_q_f2b, U8, true, false, false, false, true)          \
    QVR__INTERIOR_Q_B2F(qvr__interior_##T##_q_b2f, U8, false)                                 \
    QVR__INTERIOR_Q_PREINT(qvr__interior_##T##_q_preint_f2b, qvr__interior_##T##_q_preint_b2f, U8)
#else
#define QVR__INTERIORS_Q(T, U8)
#endif
#define QVR__INTERIORS(T, U8)                                                                 \
    QVR__INTERIOR(qvr__interior_##T##_f2b, U8, true, false, false)                            \
    QVR__INTERIOR_B2F(qvr__interior_##T##_b2f, U8, false)                                     \
    QVR__INTERIOR_MIP(qvr__interior_##T##_mip, U8)                                            \
    QVR__INTERIOR_PREINT(qvr__interior_##T##_preint_f2b, qvr__interior_##T##_preint_b2f, U8)  \
    QVR__INTERIORS_LIT(T, U8)                                                                 \
    QVR__INTERIORS_Q(T, U8)
QVR__INTERIORS(u8, true)
#if QVR_ENABLE_U16
QVR__INTERIORS(u16, false)
#endif
#undef QVR__INTERIORS
#undef QVR__INTERIORS_Q
#undef QVR__INTERIOR_Q_PREINT
#undef QVR__INTERIOR_Q_B2F
#undef QVR__INTERIOR_LQ
#undef QVR__INTERIORS_LIT
#undef QVR__INTERIOR_LIT_PREINT
#undef QVR__INTERIOR_LIT_B2F
#undef QVR__INTERIOR_L
#undef QVR__INTERIOR_PREINT
#undef QVR__INTERIOR_MIP
#undef QVR__INTERIOR_B2F
#undef QVR__INTERIOR

typedef void (*qvr__interior_fn)(const qvr__walk *, qvr__acc *, const qvr__samples *, int64_t, int64_t);

/* The specialised interior loops per voxel type (NULL where a feature is not built). */
typedef struct {
    qvr__interior_fn f2b, b2f, mip, preint_f2b, preint_b2f;
#if QVR_ENABLE_SHADE
    qvr__interior_fn lit_f2b, lit_b2f, lit_preint_f2b, lit_preint_b2f;
#endif
#if QVR_ENABLE_SABELLA_MAP
    qvr__interior_fn q_f2b, q_b2f, q_preint_f2b, q_preint_b2f;
#endif
} qvr__interior_set;

#if QVR_ENABLE_B2F
#define QVR__IF_B2F(f) f
#else
#define QVR__IF_B2F(f) NULL
#endif
#if QVR_ENABLE_MIP
#define QVR__IF_MIP(f) f
#else
#define QVR__IF_MIP(f) NULL
#endif
#if QVR_ENABLE_PREINT && QVR_ENABLE_CELL
#define QVR__IF_PREINT(f) f
#if QVR_ENABLE_B2F
#define QVR__IF_PREINT_B2F(f) f
#else
#define QVR__IF_PREINT_B2F(f) NULL
#endif
#else
#define QVR__IF_PREINT(f) NULL
#define QVR__IF_PREINT_B2F(f) NULL
#endif
#if QVR_ENABLE_SHADE
#define QVR__LIT_SET(T)                                                                       \
    , qvr__interior_##T##_lit_f2b, QVR__IF_B2F(qvr__interior_##T##_lit_b2f),                  \
        QVR__IF_PREINT(qvr__interior_##T##_lit_preint_f2b), QVR__IF_PREINT_B2F(qvr__interior_##T##_lit_preint_b2f)
#else
#define QVR__LIT_SET(T)
#endif
#if QVR_ENABLE_SABELLA_MAP
#define QVR__Q_SET(T)                                                                         \
    , qvr__interior_##T##_q_f2b, QVR__IF_B2F(qvr__interior_##T##_q_b2f),                      \
        QVR__IF_PREINT(qvr__interior_##T##_q_preint_f2b), QVR__IF_PREINT_B2F(qvr__interior_##T##_q_preint_b2f)
#else
#define QVR__Q_SET(T)
#endif
static const qvr__interior_set qvr__interiors[] = {
    {qvr__interior_u8_f2b, QVR__IF_B2F(qvr__interior_u8_b2f), QVR__IF_MIP(qvr__interior_u8_mip),
     QVR__IF_PREINT(qvr__interior_u8_preint_f2b), QVR__IF_PREINT_B2F(qvr__interior_u8_preint_b2f) QVR__LIT_SET(u8)
         QVR__Q_SET(u8)},
#if QVR_ENABLE_U16
    {qvr__interior_u16_f2b, QVR__IF_B2F(qvr__interior_u16_b2f), QVR__IF_MIP(qvr__interior_u16_mip),
     QVR__IF_PREINT(qvr__interior_u16_preint_f2b), QVR__IF_PREINT_B2F(qvr__interior_u16_preint_b2f) QVR__LIT_SET(u16)
         QVR__Q_SET(u16)},
#endif
};
#undef QVR__LIT_SET
#undef QVR__Q_SET

/* The specialised interior loop for this walk (qvr__config_check refuses what is not built). */
static qvr__interior_fn qvr__interior_for(const qvr__walk *w)
{
    const qvr__interior_set *set = &qvr__interiors[QVR__W_U8(w) ? 0 : 1];
    if (QVR__W_MIP(w)) return set->mip;
#if QVR_ENABLE_SABELLA_MAP
    if (QVR__W_QUANT(w)) {
        if (QVR__W_PREINT(w)) return QVR__W_F2B(w) ? set->q_preint_f2b : set->q_preint_b2f;
        return QVR__W_F2B(w) ? set->q_f2b : set->q_b2f;
    }
#endif
#if QVR_ENABLE_SHADE
    if (QVR__W_LIT(w)) {
        if (QVR__W_PREINT(w)) return QVR__W_F2B(w) ? set->lit_preint_f2b : set->lit_preint_b2f;
        return QVR__W_F2B(w) ? set->lit_f2b : set->lit_b2f;
    }
#endif
    if (QVR__W_PREINT(w)) return QVR__W_F2B(w) ? set->preint_f2b : set->preint_b2f;
    return QVR__W_F2B(w) ? set->f2b : set->b2f;
}

/* The uniform walk of one ray: the plan, the clamped points at both ends, the interior run. */
static void qvr__walk_uniform(const qvr__walk *w, qvr__acc *s, const qvr_ray *ray)
{
    qvr__plan P;
    if (!qvr__plan_ray(w, s, ray, &P)) return;
    uint64_t edge = 0;
    if (!QVR__W_F2B(w) && P.have_tail) { edge++; qvr__tail(w, s, P.tail_pos, P.tail_ds, true); }
    int64_t pos[3], j = 0;
    for (; j < P.i0 && !s->stopped; j++, edge++) {
        qvr__pos_at(&P.S, j, pos);
        qvr__point_clamped(w, s, pos);
    }
    if (P.i0 < P.i1 && !s->stopped) qvr__interior_for(w)(w, s, &P.S, P.i0, P.i1);
    for (j = P.i1 > P.i0 ? P.i1 : P.i0; j < P.n && !s->stopped; j++, edge++) {
        qvr__pos_at(&P.S, j, pos);
        qvr__point_clamped(w, s, pos);
    }
    if (QVR__W_F2B(w) && P.have_tail && !s->stopped) { edge++; qvr__tail(w, s, P.tail_pos, P.tail_ds, false); }
    w->st->samples += edge;
}

/* ---- the cell scheme: the DDA's own stepping, leaping transparent blocks, one pre-integrated
 * segment per cell ---- */
#if QVR_ENABLE_CELL
static inline int32_t qvr__trilinear_cell(const qvr__walk *w, const int32_t cell[3], const int32_t pos[3])
{
    const size_t i = (size_t)cell[0] + w->sy * (size_t)cell[1] + w->sz * (size_t)cell[2];
    const int32_t fx = qvr__frac11_q16(pos[0], cell[0]), fy = qvr__frac11_q16(pos[1], cell[1]),
                  fz = qvr__frac11_q16(pos[2], cell[2]);
#if QVR_ENABLE_U16
    if (w->ctx->vol.type != QVR_VOXEL_U8)
        return qvr__trilinear_at(w->ctx->vol.voxels, i, w->sy, w->sz, fx, fy, fz, false);
#endif
    return qvr__trilinear_at(w->ctx->vol.voxels, i, w->sy, w->sz, fx, fy, fz, true);
}

/* The point p + t dir (Q16.16) of a walk from p (Q16.16) along dir (Q2.30) at t (Q16.16): the
 * product truncated (floor) to Q16.16, as the cell scheme evaluates its segment ends. */
QVR__INLINE void qvr__cell_point(const int32_t p[3], const int32_t dir[3], int32_t t, int32_t pos[3])
{
    for (int b = 0; b < 3; b++) pos[b] = p[b] + (int32_t)(qvr__smul64(t, dir[b]) >> 30);
}

/* Unit distances of the segment [t0, t1] (Q16.16): (t1 - t0) k, k the ray's unit distances
 * per index-space length (qvr__len; rounded to 32 significant bits). */
QVR__INLINE qvr__len qvr__cell_ds(int32_t t0, int32_t t1, qvr__len k)
{
    return qvr__len_from_u64(qvr__umul64((uint32_t)(t1 - t0), k.m), k.e + 16);
}

static void qvr__walk_cells(const qvr__walk *w, qvr__acc *s, const int32_t p_in[3],
                            const int32_t dir[3], int32_t t_len, qvr__len k)
{
    const qvr_context *ctx = w->ctx;
    const bool leap = ctx->cfg.leap, mip = ctx->cfg.method == QVR_METHOD_MIP;
    qvr_dda d;
    qvr_dda_init(&d, p_in, dir, t_len, w->n);
    int32_t blk[3] = {-1, -1, -1};
    qvr__integrals integrals;
    integrals.valid = false;
    uint64_t cells = 0, leapt = 0, segments = 0;
    qvr_dda_segment seg;
    while (!d.done && !s->stopped) {
        if (leap && ((d.cell[0] >> QVR_BLOCK_LOG2) != blk[0] || (d.cell[1] >> QVR_BLOCK_LOG2) != blk[1] ||
                     (d.cell[2] >> QVR_BLOCK_LOG2) != blk[2])) {
            for (int a = 0; a < 3; a++) blk[a] = d.cell[a] >> QVR_BLOCK_LOG2;
            const size_t b = (size_t)blk[0] + ctx->nblk[0] * ((size_t)blk[1] + ctx->nblk[1] * (size_t)blk[2]);
            const uint32_t skip = qvr__block_skip(ctx, s, b, mip);
            if (skip) {
                qvr_dda_leap(&d, QVR_BLOCK_LOG2, skip);
                leapt++;
                continue;
            }
        }
        cells++;
        if (!qvr_dda_next(&d, &seg)) break;
        /* Both ends are evaluated inside this cell (fractions clamped to it), so both values
         * lie within the cell's voxel range: a cell of a transparent block adds exactly
         * nothing, walked or leapt. */
        int32_t pos[3];
        qvr__cell_point(p_in, dir, seg.t0, pos);
        const int32_t f0 = qvr__trilinear_cell(w, seg.cell, pos);
        qvr__cell_point(p_in, dir, seg.t1, pos);
        const int32_t f1 = qvr__trilinear_cell(w, seg.cell, pos);
        const qvr__len ds = qvr__cell_ds(seg.t0, seg.t1, k);
        segments++;
        s->hit = true;
        if (mip) {
            if (f0 > s->mip) s->mip = f0;
            if (f1 > s->mip) s->mip = f1;
        }
#if QVR_ENABLE_SHADE
        else if (QVR__W_LIT(w)) {
            /* shaded at the segment's midpoint; a 2D TF classifies there too (midpoint rule) */
            int64_t mid[3];
            const int32_t tm = seg.t0 + ((seg.t1 - seg.t0) >> 1);
            for (int b = 0; b < 3; b++)
                mid[b] = ((int64_t)p_in[b] << 16) + qvr_mul_shr_i64(tm, dir[b], 14);
            if (w->tf2d) qvr__lit_sample(w, s, f0 + ((f1 - f0) >> 1), mid, false, ds, QVR__W_U8(w), w->f2b);
            else qvr__lit_segment(w, s, f0, f1, mid, ds, &integrals, w->f2b);
        }
#endif
#if QVR_ENABLE_SABELLA_MAP
        else if (QVR__W_QUANT(w)) {
            /* t from the ray's entry (back to front walks from the exit), Q16.16 -> Q16.14 */
            int32_t ta = w->f2b ? seg.t0 : t_len - seg.t0, tb = w->f2b ? seg.t1 : t_len - seg.t1;
            ta = (ta < 0 ? 0 : ta) >> 2;
            tb = (tb < 0 ? 0 : tb) >> 2;
            qvr__q_peak(&s->q, f0, ta, w->f2b);
            qvr__q_peak(&s->q, f1, tb, w->f2b);
            qvr__q_segment(s, f0, ta, f1, tb, (uint32_t)(seg.t1 - seg.t0), QVR__W_U8(w));
            if (!s->i_done) {
                qvr__segment(ctx, s, f0, f1, ds, &integrals, w->f2b);
                qvr__q_after_composite(w, s);
            }
        }
#endif
        else {
            qvr__segment(ctx, s, f0, f1, ds, &integrals, w->f2b);
        }
    }
    w->st->samples += segments;
    w->st->cells_visited += cells;
    w->st->blocks_leapt += leapt;
}
#endif

#if QVR_ENABLE_VBUFFER
/* The V-buffer's pixel-segment (qvr_vbuffer.c): the emission-absorption segment [t0, t1] of a
 * pixel ray inside one cell, evaluated and composited exactly as qvr__walk_cells does it (the
 * same points, trilinear values, length, in-cell integral and compositor), from the cell's
 * eight voxels v loaded once for all the pixels it covers. */
static bool qvr__vbuffer_segment_t(const qvr_context *ctx, const int32_t v[8], const int32_t cell[3],
                                   const int32_t p[3], const int32_t dir[3], int32_t t0, int32_t t1,
                                   qvr__len k, qvr__integrals *integrals, qvr__pixel_acc *px, uint32_t t_stop,
                                   bool f2b, bool u8)
{
    int32_t pos[3];
    qvr__cell_point(p, dir, t0, pos);
    const int32_t f0 = qvr__trilinear8(v, qvr__frac11_q16(pos[0], cell[0]), qvr__frac11_q16(pos[1], cell[1]),
                                       qvr__frac11_q16(pos[2], cell[2]), u8);
    qvr__cell_point(p, dir, t1, pos);
    const int32_t f1 = qvr__trilinear8(v, qvr__frac11_q16(pos[0], cell[0]), qvr__frac11_q16(pos[1], cell[1]),
                                       qvr__frac11_q16(pos[2], cell[2]), u8);
    qvr__acc s;
    s.T = s.A = px->T;
    s.c[0] = px->c[0];
    s.c[1] = px->c[1];
    s.c[2] = px->c[2];
    s.t_stop = t_stop;
    s.stopped = false;
    qvr__segment(ctx, &s, f0, f1, qvr__cell_ds(t0, t1, k), integrals, f2b);
    px->T = f2b ? s.T : s.A;
    px->c[0] = s.c[0];
    px->c[1] = s.c[1];
    px->c[2] = s.c[2];
    return s.stopped;
}

bool qvr__vbuffer_segment(const qvr_context *ctx, const int32_t v[8], const int32_t cell[3], const int32_t p[3],
                          const int32_t dir[3], int32_t t0, int32_t t1, qvr__len k, qvr__integrals *integrals,
                          qvr__pixel_acc *px, uint32_t t_stop, bool f2b)
{
#if QVR_ENABLE_U16
    if (ctx->vol.type != QVR_VOXEL_U8)
        return qvr__vbuffer_segment_t(ctx, v, cell, p, dir, t0, t1, k, integrals, px, t_stop, f2b, false);
#endif
    return qvr__vbuffer_segment_t(ctx, v, cell, p, dir, t0, t1, k, integrals, px, t_stop, f2b, true);
}

#endif

/* One ray; q (quantity mode only, else NULL) receives its Sabella record. */
static void qvr__cast_ray(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, void *q, qvr_stats *st)
{
    (void)q;
    qvr__walk w;
    w.ctx = ctx;
    w.st = st;
    w.n[0] = ctx->vol.nx;
    w.n[1] = ctx->vol.ny;
    w.n[2] = ctx->vol.nz;
    for (int a = 0; a < 3; a++) w.last[a] = (int32_t)w.n[a] - 2;
    w.sy = ctx->vol.nx;
    w.sz = (size_t)ctx->vol.nx * ctx->vol.ny;
    w.ds.m = ctx->uniform_ds_m;
    w.ds.e = ctx->uniform_ds_e;
    w.f2b = !QVR_ENABLE_B2F || ctx->cfg.order == QVR_ORDER_FRONT_TO_BACK || ctx->cfg.method == QVR_METHOD_MIP;
    w.u8 = !QVR_ENABLE_U16 || ctx->vol.type == QVR_VOXEL_U8;
    w.mip = QVR_ENABLE_MIP && ctx->cfg.method == QVR_METHOD_MIP;
    w.preint = QVR_ENABLE_PREINT && QVR_ENABLE_CELL && ctx->cfg.integration == QVR_INTEGRATE_PREINT;
#if QVR_ENABLE_SHADE
    qvr__shade_ray sh;
    w.sh = NULL;
    if (ray->shade) {
        qvr__shade_ray_setup(ray->shade, ray->dir, &sh);
        w.sh = &sh;
    }
    w.tf2d = QVR_ENABLE_TF2D && ctx->cfg.tf2d;
    w.lit = w.sh != NULL || w.tf2d;
#endif
#if QVR_ENABLE_CELL
    qvr__integrals integrals;
    integrals.valid = false;
    w.integrals = &integrals;
#else
    w.integrals = NULL;
#endif
    qvr__acc s;
    s.have_prev = false;
    s.f_prev = 0;
    s.seg_ds = w.ds;
    /* stop once T <= 1 - ert, i.e. T < 1 - ert + 2^-31; ert = 1 never stops */
    s.t_stop = ctx->cfg.ert >= 65536u || !w.f2b ? 0u : QVR_UQ31_ONE - (ctx->cfg.ert << 15) + 1u;
    s.T = QVR_UQ31_ONE;
    s.A = 0;
    s.c[0] = s.c[1] = s.c[2] = 0;
    s.mip = -1;
    s.stopped = false;
    s.hit = false;
#if QVR_ENABLE_SABELLA_MAP
    w.quant = q != NULL;
    w.stop_all = ctx->cfg.sabella_stop_all;
    for (int a = 0; a < 3; a++) {
        w.q_origin[a] = (int64_t)ray->p_in[a] << 16;
        w.q_dir[a] = ray->dir[a];
    }
    s.q.peak_f = -1;
    s.q.peak_t = 0;
    s.q.mass2 = s.q.mom6_lo = s.q.mom6_hi = 0;
    s.q_prev_t = 0;
    s.q_seg_w = QVR__Q_STEP_W;
    s.i_done = false;
#endif
#if QVR_ENABLE_SHADE
    s.grads = 0;
    s.prev_pos[0] = s.prev_pos[1] = s.prev_pos[2] = 0;
#endif
    st->rays_cast++;
    if (ctx->cfg.integration != QVR_INTEGRATE_CELL) {
        /* the uniform walk goes backwards itself */
        qvr__walk_uniform(&w, &s, ray);
    } else {
#if QVR_ENABLE_CELL
        if (w.f2b) {
            qvr__walk_cells(&w, &s, ray->p_in, ray->dir, ray->t_len, ray->k);
        } else {
            int32_t p_out[3], back[3];
            for (int a = 0; a < 3; a++) {
                int64_t p = (int64_t)ray->p_in[a] + (qvr__smul64(ray->t_len, ray->dir[a]) >> 30);
                int64_t hi = ((int64_t)w.n[a] - 1) << 16;
                p_out[a] = (int32_t)(p < 0 ? 0 : p > hi ? hi : p);
                back[a] = -ray->dir[a];
            }
            qvr__walk_cells(&w, &s, p_out, back, ray->t_len, ray->k);
        }
#endif
    }
    if (!w.f2b) s.T = QVR_UQ31_ONE - s.A;
#if QVR_ENABLE_SABELLA_MAP
    if (w.quant) {
        const bool cell = ctx->cfg.integration == QVR_INTEGRATE_CELL;
        qvr__sabella_record(ctx, &s.q, ray->k, cell ? NULL : &w.ds, ray->two_r_q20, s.T, s.stopped || s.i_done,
                            (qvr_sabella_q *)q);
        if (s.i_done) s.stopped = true;   /* counted and flagged as an early stop of I */
    }
#endif
    if (s.stopped) st->rays_terminated_early++;
#if QVR_ENABLE_SHADE
    st->gradients += s.grads;
#endif
    out->flags = (s.stopped ? QVR__RAY_EARLY : 0u) | (s.hit ? QVR__RAY_HIT : 0u);
    if (QVR__W_MIP(&w)) {
        out->flags = s.mip >= 0 ? QVR__RAY_HIT : 0u;
        out->T = QVR_UQ31_ONE;
        out->c[0] = out->c[1] = out->c[2] = 0;
        if (s.mip >= 0) {
            uint32_t u = (uint32_t)s.mip >> ctx->value_shift, i = u >> QVR__FRAC_BITS, r = u & QVR__FRAC_MASK;
            const uint16_t *at = ctx->tf_alpha + i;
            uint32_t a16 = (uint32_t)((int32_t)at[0] + ((((int32_t)at[1] - at[0]) * (int32_t)r) >> QVR__FRAC_BITS));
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

void qvr__cast(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, qvr_stats *st)
{
    qvr__cast_ray(ctx, ray, out, NULL, st);
}

#if QVR_ENABLE_SABELLA_MAP
void qvr__cast_quantities(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, qvr_sabella_q *q,
                          qvr_stats *st)
{
    qvr__cast_ray(ctx, ray, out, q, st);
}
#endif

uint64_t qvr__uniform_ds_q32(const qvr_render_config *cfg)
{
    return ((uint64_t)(uint32_t)cfg->step << 32) / (uint32_t)cfg->unit_distance;
}
