/*
 * qvr_fixed.h - fixed-point primitives of the core (internal, but tested directly).
 *
 * Formats used across the core:
 *   Q16.16   int32   positions in index space, ray parameter t, step sizes, camera angles
 *   Q2.30    int32   unit vectors (directions, camera basis), sin/cos
 *   UQ1.31   uint32  transmittance T and opacities in the compositing loop (1.0 = 2^31)
 *   UQ6.26   uint32  optical depth tau fed to the exponential (saturates at 64 - 2^-26)
 *   UQ4.28   uint32  extinction sigma per unit distance (at most 16 ln 2 ~ 11.09)
 *   UQ1.15   uint16  TF colour channels (1.0 = 32768)
 *   UQ16.16  uint32  TF control-point channels (1.0 = 65536)
 *
 * Every function states its rounding and what it does at the edges of its range. The 64-bit
 * products are exact 32x32->64 multiplies: one UMULL on Cortex-M3/M4 and 64-bit hosts; on
 * Cortex-M0 (QVR_HAVE_MUL64 = 0) they are assembled from 16-bit halves, so no __aeabi_lmul is
 * called, with bit-identical results.
 */
#ifndef QVR_FIXED_H
#define QVR_FIXED_H

#include <stdbool.h>
#include <stdint.h>

#include "qvr_config.h"

#define QVR_UQ31_ONE ((uint32_t)0x80000000u)

/** Exact unsigned 32x32 -> 64 product. */
static inline uint64_t qvr__umul64(uint32_t a, uint32_t b)
{
#if QVR_HAVE_MUL64
    return (uint64_t)a * b;
#else
    uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    uint32_t mid = (ll >> 16) + (lh & 0xFFFFu) + (hl & 0xFFFFu);
    uint32_t lo = (ll & 0xFFFFu) | (mid << 16);
    uint32_t hi = hh + (lh >> 16) + (hl >> 16) + (mid >> 16);
    return ((uint64_t)hi << 32) | lo;
#endif
}

/** Exact signed 32x32 -> 64 product. */
static inline int64_t qvr__smul64(int32_t a, int32_t b)
{
#if QVR_HAVE_MUL64
    return (int64_t)a * b;
#else
    bool neg = (a < 0) != (b < 0);
    uint32_t ua = a < 0 ? 0u - (uint32_t)a : (uint32_t)a;
    uint32_t ub = b < 0 ? 0u - (uint32_t)b : (uint32_t)b;
    uint64_t p = qvr__umul64(ua, ub);
    return neg ? (int64_t)(0u - p) : (int64_t)p;
#endif
}

/** UQ1.31 x UQ1.31 -> UQ1.31, truncated (floor). Inputs <= 1.0 give a result <= min(a, b). */
static inline uint32_t qvr__mul_uq31(uint32_t a, uint32_t b)
{
    return (uint32_t)(qvr__umul64(a, b) >> 31);
}

/** UQ1.31 x UQ1.15 -> UQ1.31, truncated. b <= 1.0 (32768) gives a result <= a. */
static inline uint32_t qvr__mul_uq31_uq15(uint32_t a, uint32_t b)
{
#if QVR_HAVE_MUL64
    return (uint32_t)(qvr__umul64(a, b) >> 15);
#else
    /* (a*b) >> 15 exactly from two 32-bit products: a = ah*2^16 + al (the same bits). */
    uint32_t ah = a >> 16, al = a & 0xFFFFu;
    return (ah * b << 1) + ((al * b) >> 15);
#endif
}

/**
 * Q16.16 x Q16.16 -> Q16.16 with rounding to nearest (ties away from zero), saturating to
 * [INT32_MIN, INT32_MAX] on overflow.
 */
static inline int32_t qvr__mul_q16(int32_t a, int32_t b)
{
    int64_t p = qvr__smul64(a, b);
    p = p >= 0 ? (p + 32768) >> 16 : -((-p + 32768) >> 16);
    if (p > INT32_MAX) return INT32_MAX;
    if (p < INT32_MIN) return INT32_MIN;
    return (int32_t)p;
}

/** Q2.30 x Q2.30 -> Q2.30, rounded to nearest; no overflow for |a|, |b| <= 1.0. */
static inline int32_t qvr__mul_q30(int32_t a, int32_t b)
{
    int64_t p = qvr__smul64(a, b);
    return (int32_t)((p + ((int64_t)1 << 29)) >> 30);
}

/**
 * a + (b - a) * r / 2048 for unsigned 32-bit a, b and r in 0..2048 (UQ0.11), the product exact
 * and truncated toward a: the result lies between a and b. Any a, b (their difference may need
 * 33 bits), no 64 x 64 product.
 */
static inline uint32_t qvr__lerp_u32(uint32_t a, uint32_t b, uint32_t r)
{
    /* branch-free: m is all ones when b < a; (x ^ m) - m negates x then */
    const uint32_t m = 0u - (uint32_t)(b < a);
    const uint32_t d = ((b - a) ^ m) - m;                  /* |b - a| */
    const uint32_t p = (uint32_t)(qvr__umul64(d, r) >> 11);
    return a + ((p ^ m) - m);
}

/** (a * b) >> s for signed 64-bit a, b and s in 0..63, exact through a 128-bit intermediate,
 *  rounded toward zero (symmetric, so mirrored scenes stay mirrored); saturates at the int64
 *  range. */
int64_t qvr_mul_shr_i64(int64_t a, int64_t b, unsigned s);

#if defined(__SIZEOF_INT128__) && QVR_HAVE_MUL64
/* The same function inline where the compiler has 128-bit products (64-bit hosts): the ray
 * set-up calls it a dozen times per ray. Bit-identical to qvr_fixed.c's version (tested). */
static inline int64_t qvr__mul_shr_i64_fast(int64_t a, int64_t b, unsigned s)
{
    const __int128 p = (__int128)a * b;
    const unsigned __int128 m = (unsigned __int128)(p < 0 ? -p : p) >> s;
    if (m > (unsigned __int128)INT64_MAX) return (p < 0) ? -INT64_MAX : INT64_MAX;
    return p < 0 ? -(int64_t)m : (int64_t)m;
}
#define qvr_mul_shr_i64(a, b, s) qvr__mul_shr_i64_fast((a), (b), (s))
#endif

/**
 * n * a for a count n >= 0 and a signed 64-bit a whose product fits int64 (exact). Two 32x32->64
 * products when n < 2^32 (so the Cortex-M0 calls no __aeabi_lmul), the 128-bit path otherwise.
 */
static inline int64_t qvr__mul_count_i64(int64_t n, int64_t a)
{
    if ((uint64_t)n >> 32) return qvr_mul_shr_i64(n, a, 0);
    uint64_t ua = a < 0 ? 0u - (uint64_t)a : (uint64_t)a;
    uint64_t p = (qvr__umul64((uint32_t)(ua >> 32), (uint32_t)n) << 32) +
                 qvr__umul64((uint32_t)ua, (uint32_t)n);
    return a < 0 ? -(int64_t)p : (int64_t)p;
}

/** |x| for int64 x > INT64_MIN (every caller's values are far inside the range). */
static inline int64_t qvr__abs64(int64_t x) { return x < 0 ? -x : x; }

/** Number of significant bits of x (0 for 0): the one bit-length helper of the core. */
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

/** High 64 bits of the exact 128-bit product a * b (four 32x32->64 products). */
static inline uint64_t qvr__mulhi_u64(uint64_t a, uint64_t b)
{
#if defined(__SIZEOF_INT128__) && QVR_HAVE_MUL64
    return (uint64_t)(((unsigned __int128)a * b) >> 64);
#else
    const uint32_t a0 = (uint32_t)a, a1 = (uint32_t)(a >> 32), b0 = (uint32_t)b, b1 = (uint32_t)(b >> 32);
    const uint64_t p00 = qvr__umul64(a0, b0), p01 = qvr__umul64(a0, b1);
    const uint64_t p10 = qvr__umul64(a1, b0), p11 = qvr__umul64(a1, b1);
    const uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10;
    return p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
#endif
}

/** Low 64 bits of a * b, from three 32x32->64 products (no __aeabi_lmul on the Cortex-M0). */
static inline uint64_t qvr__mul_lo_u64(uint64_t a, uint64_t b)
{
#if QVR_HAVE_MUL64
    return a * b;
#else
    const uint32_t a0 = (uint32_t)a, a1 = (uint32_t)(a >> 32), b0 = (uint32_t)b, b1 = (uint32_t)(b >> 32);
    return qvr__umul64(a0, b0) + ((uint64_t)(a0 * b1 + a1 * b0) << 32);
#endif
}

/**
 * A divisor with its reciprocal, for exact divisions without a division instruction (one
 * per frame or per ray to make it, then a few multiplies per quotient): m in [1, 2^63), recip =
 * floor((2^64 - 1) / m). m = 0 marks "no divisor".
 */
typedef struct {
    uint64_t m;
    uint64_t recip;
} qvr__divisor;

/** The divisor m (0 allowed: an unusable divisor). One 64-bit division. */
static inline qvr__divisor qvr__divisor_make(uint64_t m)
{
    qvr__divisor d;
    d.m = m;
    d.recip = m ? UINT64_MAX / m : 0;
    return d;
}

/**
 * floor(n / d.m), and n mod d.m in *rem, exactly, for n < 2^63 and d.m >= 1. The estimate
 * mulhi(n, recip) is floor(n/m) or one less (recip = (2^64 - 1 - e)/m with e < m, so the
 * estimate falls short of n/m by n(1 + e)/(m 2^64) < 1/2), and one correction makes it exact.
 */
static inline uint64_t qvr__divisor_divmod(const qvr__divisor *d, uint64_t n, uint64_t *rem)
{
    uint64_t q = qvr__mulhi_u64(n, d->recip);
    uint64_t r = n - qvr__mul_lo_u64(q, d->m);
    if (r >= d->m) { q++; r -= d->m; }
    *rem = r;
    return q;
}

/** floor(n / d.m) exactly, as qvr__divisor_divmod. */
static inline uint64_t qvr__divisor_div(const qvr__divisor *d, uint64_t n)
{
    uint64_t r;
    return qvr__divisor_divmod(d, n, &r);
}

/** Saturating signed 32-bit add. */
static inline int32_t qvr__sat_add_i32(int32_t a, int32_t b)
{
    int64_t s = (int64_t)a + b;
    if (s > INT32_MAX) return INT32_MAX;
    if (s < INT32_MIN) return INT32_MIN;
    return (int32_t)s;
}

/** Saturating unsigned 32-bit add. */
static inline uint32_t qvr__sat_add_u32(uint32_t a, uint32_t b)
{
    uint32_t s = a + b;
    return s < a ? UINT32_MAX : s;
}

/** Integer -> Q16.16, range-checked: false (and *out untouched) if |i| >= 32768. */
static inline bool qvr__q16_from_int(int32_t i, int32_t *out)
{
    if (i >= 32768 || i <= -32768) return false;
    *out = (int32_t)((uint32_t)i << 16);
    return true;
}

/** Q16.16 -> nearest integer (ties away from zero). */
static inline int32_t qvr__q16_round(int32_t x)
{
    return x >= 0 ? (int32_t)(((int64_t)x + 32768) >> 16) : -(int32_t)((-(int64_t)x + 32768) >> 16);
}

/**
 * exp(-x) for x >= 0. x: UQ6.26 (x = raw / 2^26, so x < 64). Result: UQ1.31, in [0, 2^31],
 * non-increasing in x, exactly 2^31 at x = 0, and 0 for x >= QVR_EXP_X_MAX (where exp(-x) is
 * below 2^-34, an eighth of an output LSB). Error: see the table's header in qvr_tables.c
 * (at most QVR_EXP_MAX_ERR_LSB LSB of 2^-31, checked by tests/test_fixed.c against double).
 */
uint32_t qvr_exp_neg_uq26(uint32_t x_uq26);

/**
 * -ln(x) for x in (0, 1], x: UQ16.16 (1..65536). Result: UQ6.26 (at most 16 ln 2 for
 * x = 2^-16). Used at transfer-function set-up only. Error at most QVR_NEGLOG_MAX_ERR_LSB LSB.
 */
uint32_t qvr_neglog_uq16(uint32_t x_uq16);

/**
 * sin and cos of an angle in Q16.16 degrees (any value; reduced modulo 360 exactly).
 * Results Q2.30. Error at most QVR_SIN_MAX_ERR_LSB LSB of 2^-30.
 */
void qvr_sincos_deg_q16(int32_t deg_q16, int32_t *sin_q30, int32_t *cos_q30);

/** floor(sqrt(x)) for a 64-bit unsigned x (set-up only; bit-by-bit, no division). */
uint32_t qvr_isqrt64(uint64_t x);

/** Unsigned 64 / 32 -> 64 division by shift and subtract (set-up only; no libgcc call). */
uint64_t qvr_udiv64_32(uint64_t n, uint32_t d);

/** Unsigned 64 / 64 -> 64 division, floor (UINT64_MAX for d = 0): shift and subtract on 32-bit
 *  targets (no libgcc call), the native division on 64-bit ones: the same quotient. */
uint64_t qvr_udiv64(uint64_t n, uint64_t d);

#if QVR_ENABLE_SHADE
/* ---- shading: unit normals and the specular power (QVR_ENABLE_SHADE) ---- */

/**
 * Unit vector of v in Q2.30 and its length. v: any fixed-point vector with |v_a| < 2^62 (the
 * shading code's gradients stay below 2^46). n_q30[a] ~ 2^30 v_a / |v|, each component within
 * QVR_NORMALIZE_MAX_ERR_LSB LSB of 2^-30 of the exact value; |n_a| <= 2^30, 0 where v_a = 0,
 * otherwise v_a's sign or 0; exactly +-2^30 along an axis (the error there is below 0.3 before
 * the rounding). The result is mirrored for -v and permuted for permuted v. Returns |v| rounded to nearest, in v's own units (below 2^63), within
 * 0.5 + QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32 2^-32 |v| (qvr_tables.h). v = (0, 0, 0): n = (0, 0, 0),
 * returns 0.
 * Method: v is scaled by a power of two so that its largest component lies in [2^31, 2^32)
 * (exact when it is below 2^31, rounded to nearest otherwise); |v|^2 = x 4^k with x in [1, 4);
 * 1/sqrt(x) from qvr_rsqrt_table (linear, ~2^-17.4 relative) and one Newton step, whose residual
 * 1 - x y^2 is formed from the full 64-bit |v|^2 (so it is exact to 2^-45); then three products.
 * No division; thirteen 32x32->64 products (qvr__umul64: bit-identical on the Cortex-M0).
 */
uint64_t qvr_normalize3_q30(const int64_t v[3], int32_t n_q30[3]);

/**
 * x^n for x in UQ1.31 [0, 2^31] (2^31 = 1.0) and n in Q16.16 [1, 128] (65536 .. 8388608; n
 * outside is clamped to that range). Result UQ1.31 in [0, 2^31]: x = 0 gives 0, x >= 1.0 gives
 * exactly 2^31; within QVR_POW_MAX_ERR_LSB LSB of 2^-31 of the exact power (qvr_tables.h), a
 * result below half an LSB (x^n < 2^-32) may be 0.
 * Method: x^n = exp(-n L), L = -ln x in UQ6.58 by reciprocals (qvr_log_recip_table: x = M 2^-e,
 * y = M r_i - 1 exact, |y| <= 2^-8, a four-term series for ln(1 + y) in 2^-39 units; an x
 * within 2^-8 of 1.0 has e = 0 and r = 1, so L keeps its relative precision there, where the
 * highlight is); tau = n L with a 32-bit mantissa of L; exp(-tau) = qvr_exp_neg_uq26(tau
 * truncated to UQ6.26) times (1 - the truncated rest), the last step rounded to nearest.
 * No division; eight 32x32->64 products here and qvr_exp_neg_uq26's six.
 */
uint32_t qvr_pow_uq31(uint32_t x_uq31, int32_t n_q16);
#endif

/* ---- lengths with a normalised mantissa (the optical depth of a segment) ---- */

/* A positive length (in unit distances) or scale factor as m * 2^-e, m normalised to
 * [2^31, 2^32) (or 0): full 32-bit relative precision at any size, so neither a tiny step nor a
 * huge unit distance loses the optical depth. */
typedef struct {
    uint32_t m;
    int32_t e;
} qvr__len;

/* v * 2^-frac_bits as a qvr__len (rounded to 32 significant bits). */
qvr__len qvr__len_from_u64(uint64_t v, int32_t frac_bits);

/* Optical depth sigma * len in UQ6.26, rounded to nearest, saturating at UINT32_MAX.
 * sigma: UQ4.28. */
uint32_t qvr__tau(uint32_t sigma_q28, qvr__len len);

/* Opacity 1 - exp(-sigma ds) of a segment (UQ1.31): sigma UQ4.28. A thin segment
 * (tau < 2^-10) takes 1 - e^-tau = tau - tau^2/2 (+ tau^3/6 < 2^-31) straight from the
 * product sigma*ds at 2^-31 resolution, so that millions of faint steps do not add up the
 * UQ6.26 rounding of tau; a thicker one goes through the exponential table. */
static inline uint32_t qvr__alpha(uint32_t sigma, qvr__len ds)
{
    uint64_t p = qvr__umul64(sigma, ds.m);
    int32_t sh = ds.e - 3;             /* tau_q31 = sigma_raw 2^-28 m 2^-e 2^31 */
    if (sh >= 64) return 0;
    if (sh >= 1) {
        uint64_t t31 = (p >> sh) + ((p >> (sh - 1)) & 1u);
        if (t31 < (1u << 21)) return (uint32_t)t31 - (uint32_t)(qvr__umul64((uint32_t)t31, (uint32_t)t31) >> 32);
    }
    return QVR_UQ31_ONE - qvr_exp_neg_uq26(qvr__tau(sigma, ds));
}

#endif /* QVR_FIXED_H */

/* ---- wide set-up arithmetic (per frame and per ray, never per sample) ---- */

/** floor(a * b / c) for unsigned 64-bit a, b, c (c > 0), exact through a 128-bit
 *  intermediate; saturates at UINT64_MAX. c = 0 gives UINT64_MAX. */
uint64_t qvr_muldiv_u64(uint64_t a, uint64_t b, uint64_t c);

/* ---- splatting: footprint shape and slab gain ---- */
/* (Its own guard: this part of the file lies after QVR_FIXED_H's #endif.) */
#ifndef QVR_FIXED_SPLAT_H
#define QVR_FIXED_SPLAT_H

/** log2 of the intervals of the footprint shape tables (qvr_splat_*_table, qvr_tables.h):
 *  q = d^2/R^2 in [0, 1] in 2^8 = 256 steps. Defined here, once; qvr_tables.h includes this. */
#define QVR_SPLAT_TABLE_LOG2 8
#define QVR_SPLAT_TABLE_N (1 << QVR_SPLAT_TABLE_LOG2)

/**
 * A footprint's shape F(d)/F(0) at q = d^2/R^2 from a shape table (qvr_splat_gauss_table or
 * qvr_splat_cone_table: QVR_SPLAT_TABLE_N + 1 entries in UQ1.15, non-increasing). q: UQ8.24
 * (any value; q >= 1.0 = 2^24, outside the kernel, gives 0). Result: UQ1.15 in [0, 32768],
 * exactly table[0] = 32768 at q = 0, non-increasing in q for a non-increasing table.
 * Linear between entries with exactly 8 fraction bits: i = q >> 16, r = (q >> 8) & 255,
 * t[i] + floor((t[i+1] - t[i]) r / 256), the floor by an arithmetic right shift (as the core
 * assumes elsewhere, e.g. qvr__mul_q30); the product fits 25 bits, no overflow. The low 8 bits
 * of q are ignored (truncation of q, at most slope * 2^-16). Error against the exact shape: at
 * most QVR_SPLAT_GAUSS_MAX_ERR_LSB / QVR_SPLAT_CONE_MAX_ERR_LSB LSB of 2^-15 (qvr_tables.h).
 * The splatter's inner loop: one compare, two loads, one multiply.
 */
static inline uint32_t qvr__footprint_shape(const uint16_t *table, uint32_t q_uq24)
{
    if (q_uq24 >= ((uint32_t)1 << 24)) return 0;
    const uint32_t i = q_uq24 >> (24 - QVR_SPLAT_TABLE_LOG2);
    const int32_t r = (int32_t)((q_uq24 >> (24 - QVR_SPLAT_TABLE_LOG2 - 8)) & 255u);
    const int32_t t0 = table[i];
    return (uint32_t)(t0 + ((((int32_t)table[i + 1] - t0) * r) >> 8));
}

/**
 * Slab gain g(x) = (1 - exp(-x)) / x (g(0) = 1): the factor that turns a slab's emission
 * integral into its premultiplied colour. x: UQ6.26 (any value). Result: UQ1.31 in (0, 2^31],
 * exactly 2^31 at x = 0, non-increasing in x.
 * x < 24: linear between the knots of qvr_slab_gain_table (32 per unit): k = x >> 21, fraction
 * f = the 21 bits below; t[k] - round((t[k] - t[k+1]) f / 2^21), the product exact in 64 bits
 * (at most 2^46), ties rounded toward t[k+1]; the result lies in [t[k+1], t[k]].
 * x >= 24: floor(2^57 / x_raw) = 2^31 / x (truncated), g = 1/x there within e^-24 < 2^-34
 * relative; one division (qvr_udiv64, no libgcc call), at most 2^31/24.
 * Error at most QVR_GAIN_MAX_ERR_LSB LSB of 2^-31 (qvr_tables.h), the linear interpolation's
 * in the first interval; at most 1 LSB for x >= 24.
 */
uint32_t qvr_slab_gain_uq31(uint32_t x_uq26);

#endif /* QVR_FIXED_SPLAT_H */

#ifndef QVR_FIXED_SCALE_H
#define QVR_FIXED_SCALE_H
/** v * 2^s for a signed 64-bit v and any s (negative: a right shift rounding toward zero, so
 *  mirrored values stay mirrored), saturating at +-INT64_MAX. */
int64_t qvr_shift_sat_i64(int64_t v, int s);

/** sign(a) * floor(|a| * b / c) for signed a and unsigned b, c > 0, exact through a 128-bit
 *  intermediate (qvr_muldiv_u64), saturating at +-INT64_MAX. */
int64_t qvr_signed_muldiv_i64(int64_t a, uint64_t b, uint64_t c);
#endif
