/*
 * qvr_fixed.c - table-driven elementary functions of the core (formats in qvr_fixed.h).
 */
#include "qvr_fixed.h"
#include "qvr_tables.h"

uint32_t qvr_exp_neg_uq26(uint32_t x)
{
    if (x >= QVR_EXP_X_MAX_UQ26) return 0;
    uint32_t k = x >> (26 - QVR_EXP_KNOTS_LOG2);
    /* r = x - knot in UQ0.31 (r < 1/32, so at most 2^26). */
    uint32_t r = (x & ((1u << (26 - QVR_EXP_KNOTS_LOG2)) - 1u)) << 5;
    /* Horner in UQ1.31: p = 1 - r(1 - r(1/2 - r(1/6 - r/24))). Every partial value lies in
     * [0, 1], so no step over- or underflows. */
    uint32_t p = 0x05555555u - qvr__mul_uq31(r, 17895697u); /* 1/24 - r/120 */
    p = 0x15555555u - qvr__mul_uq31(r, p);          /* 1/6 - r*(...) */
    p = 0x40000000u - qvr__mul_uq31(r, p);          /* 1/2 - r*(...) */
    p = QVR_UQ31_ONE - qvr__mul_uq31(r, p);         /* 1 - r*(...) */
    p = QVR_UQ31_ONE - qvr__mul_uq31(r, p);         /* exp(-r) */
    /* Never below the next knot's value, so the function cannot rise across a knot where the
     * polynomial's truncation falls under the rounded table entry. */
    uint32_t e = qvr__mul_uq31(qvr_exp_table[k], p);
    return e < qvr_exp_table[k + 1] ? qvr_exp_table[k + 1] : e;
}

/* ln(m) for m in [1, 2), m in UQ1.31 (2^31 <= m < 2^32). Result UQ0.32. */
static uint32_t qvr__ln_1to2(uint32_t m)
{
    uint32_t i = (m - QVR_UQ31_ONE) >> 23;                 /* knot index: 256 intervals */
    uint32_t knot = QVR_UQ31_ONE + (i << 23);               /* 1 + i/256 in UQ1.31 */
    /* y = m/knot - 1 in UQ0.32, y < 2^-8 (set-up only: one 64-bit division). */
    uint64_t y = ((uint64_t)(m - knot) << 32) / knot;
    uint64_t y2 = (y * y) >> 32;
    uint64_t y3 = (y2 * y) >> 32;
    uint64_t s = y - y2 / 2 + y3 / 3;                       /* ln(1+y), error < y^4/4 */
    return (uint32_t)(qvr_ln_table[i] + s);
}

uint32_t qvr_neglog_uq16(uint32_t x)
{
    if (x >= 65536u) return 0;
    if (x == 0) x = 1;
    /* x = m * 2^-e with m in [1, 2): -ln x = e ln 2 - ln m. */
    uint32_t e = 0;
    uint32_t m = x << 15;                                   /* UQ1.31 */
    while (m < QVR_UQ31_ONE) { m <<= 1; e++; }
    const uint64_t ln2_q32 = 2977044472u;                   /* round(2^32 ln 2) */
    uint64_t v = (uint64_t)e * ln2_q32 - qvr__ln_1to2(m);   /* UQ32.32, >= 0 */
    return (uint32_t)((v + (1u << 5)) >> 6);                /* UQ6.26, rounded */
}

void qvr_sincos_deg_q16(int32_t deg, int32_t *sin_q30, int32_t *cos_q30)
{
    const int32_t full = 360 * 65536, step = 23040;         /* 90/256 degree in Q16.16 */
    int32_t a = deg % full;
    if (a < 0) a += full;
    uint32_t idx = (uint32_t)a / (uint32_t)step;            /* 0..1023 */
    uint32_t rem = (uint32_t)a % (uint32_t)step;
    uint32_t quadrant = idx >> 8, i = idx & 255u;
    /* d in radians, Q2.30, rounded. */
    int32_t d = (int32_t)((qvr__umul64(rem, qvr_rad_per_deg_lsb_q46) + (1u << 15)) >> 16);
    int32_t d2 = qvr__mul_q30(d, d);
    int32_t sd = d - qvr__mul_q30(d2, d) / 6;
    int32_t cd = (1 << 30) - d2 / 2;
    int32_t s0 = qvr_sin_table[i], c0 = qvr_sin_table[256 - i];
    int32_t s = qvr__mul_q30(s0, cd) + qvr__mul_q30(c0, sd);
    int32_t c = qvr__mul_q30(c0, cd) - qvr__mul_q30(s0, sd);
    switch (quadrant) {
    case 0: *sin_q30 = s; *cos_q30 = c; break;
    case 1: *sin_q30 = c; *cos_q30 = -s; break;
    case 2: *sin_q30 = -s; *cos_q30 = -c; break;
    default: *sin_q30 = -c; *cos_q30 = s; break;
    }
}

uint32_t qvr_isqrt64(uint64_t x)
{
    uint64_t res = 0, bit = (uint64_t)1 << 62;
    while (bit > x) bit >>= 2;
    while (bit) {
        if (x >= res + bit) { x -= res + bit; res = (res >> 1) + bit; }
        else res >>= 1;
        bit >>= 2;
    }
    return (uint32_t)res;
}

uint64_t qvr_udiv64(uint64_t n, uint64_t d)
{
    if (d == 0) return UINT64_MAX;
#ifdef __SIZEOF_INT128__
    /* 64-bit targets divide 64 bits natively: the same exact quotient, without the loop */
    return n / d;
#endif
    uint64_t q = 0, r = 0;
    for (int i = 63; i >= 0; i--) {
        r = (r << 1) | ((n >> i) & 1u);
        if (r >= d) { r -= d; q |= (uint64_t)1 << i; }
    }
    return q;
}

uint64_t qvr_udiv64_32(uint64_t n, uint32_t d)
{
    return qvr_udiv64(n, d);
}

/* 128-bit helpers: __int128 where the compiler has it (64-bit hosts), 32-bit limbs elsewhere;
 * both exact, so the results are the same bits on every target. */
typedef struct { uint64_t hi, lo; } qvr__u128;

static qvr__u128 qvr__mul_u64_u64(uint64_t a, uint64_t b)
{
    qvr__u128 r;
#ifdef __SIZEOF_INT128__
    unsigned __int128 p = (unsigned __int128)a * b;
    r.hi = (uint64_t)(p >> 64);
    r.lo = (uint64_t)p;
#else
    uint32_t a0 = (uint32_t)a, a1 = (uint32_t)(a >> 32), b0 = (uint32_t)b, b1 = (uint32_t)(b >> 32);
    uint64_t p00 = qvr__umul64(a0, b0), p01 = qvr__umul64(a0, b1);
    uint64_t p10 = qvr__umul64(a1, b0), p11 = qvr__umul64(a1, b1);
    uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10;
    r.lo = (mid << 32) | (uint32_t)p00;
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
#endif
    return r;
}

uint64_t qvr_muldiv_u64(uint64_t a, uint64_t b, uint64_t c)
{
    if (c == 0) return UINT64_MAX;
    qvr__u128 p = qvr__mul_u64_u64(a, b);
    if (p.hi >= c) return UINT64_MAX;           /* quotient does not fit 64 bits */
#ifdef __SIZEOF_INT128__
    unsigned __int128 n = ((unsigned __int128)p.hi << 64) | p.lo;
    return (uint64_t)(n / c);
#else
    /* restoring division of a 128-bit numerator whose high half is below c */
    uint64_t r = p.hi, q = 0;
    for (int i = 63; i >= 0; i--) {
        uint64_t carry = r >> 63;
        r = (r << 1) | ((p.lo >> i) & 1u);
        if (carry || r >= c) { r -= c; q |= (uint64_t)1 << i; }
    }
    return q;
#endif
}

#undef qvr_mul_shr_i64
int64_t qvr_mul_shr_i64(int64_t a, int64_t b, unsigned s)
{
    bool neg = (a < 0) != (b < 0);
    uint64_t ua = a < 0 ? 0u - (uint64_t)a : (uint64_t)a;
    uint64_t ub = b < 0 ? 0u - (uint64_t)b : (uint64_t)b;
    qvr__u128 p = qvr__mul_u64_u64(ua, ub);
    uint64_t hi = s ? p.hi >> s : p.hi;
    uint64_t lo = s ? (p.lo >> s) | (p.hi << (64 - s)) : p.lo;
    if (hi || lo > (uint64_t)INT64_MAX) return neg ? -INT64_MAX : INT64_MAX;
    return neg ? -(int64_t)lo : (int64_t)lo;
}

/* ---- lengths (qvr_fixed.h) ---- */

qvr__len qvr__len_from_u64(uint64_t v, int32_t frac_bits)
{
    qvr__len l = {0, 0};
    if (v == 0) return l;
    int b = qvr__bitlen64(v);
    if (b > 32) {
        uint64_t m = (v >> (b - 32)) + ((v >> (b - 33)) & 1u);
        if (m >> 32) { m >>= 1; b++; }
        l.m = (uint32_t)m;
        l.e = frac_bits - (b - 32);
    } else {
        l.m = (uint32_t)(v << (32 - b));
        l.e = frac_bits + (32 - b);
    }
    return l;
}

uint32_t qvr__tau(uint32_t sigma_q28, qvr__len len)
{
    /* tau_q26 = sigma_raw 2^-28 * m 2^-e * 2^26 = (sigma_raw * m) >> (e + 2) */
    uint64_t p = qvr__umul64(sigma_q28, len.m);
    int32_t sh = len.e + 2;
    if (sh >= 64) return 0;
    if (sh <= 0) return p ? 0xFFFFFFFFu : 0;
    uint64_t t = (p >> sh) + ((p >> (sh - 1)) & 1u);
    return t > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)t;
}

/* ---- splatting: footprint shape and slab gain ---- */

uint32_t qvr_slab_gain_uq31(uint32_t x)
{
    if (x >= QVR_GAIN_X_MAX_UQ26) return (uint32_t)qvr_udiv64((uint64_t)1 << 57, x);
    const uint32_t k = x >> (26 - QVR_GAIN_KNOTS_LOG2);
    const uint32_t f = x & ((1u << (26 - QVR_GAIN_KNOTS_LOG2)) - 1u);
    const uint32_t a = qvr_slab_gain_table[k];
    /* the table falls (g is decreasing), so a - b >= 0; (a - b) f < 2^25 * 2^21 */
    const uint64_t p = qvr__umul64(a - qvr_slab_gain_table[k + 1], f);
    return a - (uint32_t)((p + (1u << (25 - QVR_GAIN_KNOTS_LOG2))) >> (26 - QVR_GAIN_KNOTS_LOG2));
}

/* ---- signed scaling ---- */

int64_t qvr_shift_sat_i64(int64_t v, int s)
{
    if (v == 0) return 0;
    const uint64_t m = (uint64_t)qvr__abs64(v);
    uint64_t r;
    if (s >= 0) r = s >= 63 || qvr__bitlen64(m) + s > 63 ? (uint64_t)INT64_MAX : m << s;
    else r = -s >= 64 ? 0 : m >> -s;
    return v < 0 ? -(int64_t)r : (int64_t)r;
}

int64_t qvr_signed_muldiv_i64(int64_t a, uint64_t b, uint64_t c)
{
    const uint64_t m = qvr_muldiv_u64((uint64_t)qvr__abs64(a), b, c);
    const int64_t v = m > (uint64_t)INT64_MAX ? INT64_MAX : (int64_t)m;
    return a < 0 ? -v : v;
}

#if QVR_ENABLE_SHADE
/* ---- shading: unit normals and the specular power (qvr_fixed.h) ---- */

uint64_t qvr_normalize3_q30(const int64_t v[3], int32_t n_q30[3])
{
    uint64_t a[3];
    for (int i = 0; i < 3; i++) a[i] = (uint64_t)qvr__abs64(v[i]);
    const uint64_t all = a[0] | a[1] | a[2];
    if (all == 0) {
        n_q30[0] = n_q30[1] = n_q30[2] = 0;
        return 0;
    }
    /* u = |v| 2^-sh with the largest component in [2^31, 2^32): exact for sh <= 0; rounded to
     * nearest for sh > 0 (a largest component that rounds up to 2^32 is kept at 2^32 - 1). */
    const int sh = qvr__bitlen64(all) - 32;
    uint32_t u[3];
    for (int i = 0; i < 3; i++) {
        if (sh > 0) {
            const uint64_t t = (a[i] + ((uint64_t)1 << (sh - 1))) >> sh;
            u[i] = t > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)t;
        } else {
            u[i] = (uint32_t)(a[i] << -sh);
        }
    }
    /* s4 = |u|^2 / 4 in [2^60, 3 2^62), each square truncated by 2 bits (2^-59 relative):
     * s4 = x 4^k with x in [1, 4), k = 30 or 31. X = x in UQ2.30 (truncated) and xf the next
     * 16 bits of x, kept for the Newton residual. */
    const uint64_t s4 = (qvr__umul64(u[0], u[0]) >> 2) + (qvr__umul64(u[1], u[1]) >> 2) +
                        (qvr__umul64(u[2], u[2]) >> 2);
    const int k = qvr__bitlen64(s4) > 62 ? 31 : 30;
    const int xs = 2 * k - 30;
    const uint32_t X = (uint32_t)(s4 >> xs);
    const uint32_t xf = (uint32_t)(s4 >> (xs - 16)) & 0xFFFFu;
    /* y0 ~ 1/sqrt(x), UQ1.31: the table's octave o (x in [1, 2) or [2, 4)), its interval j and
     * the fraction f (23 or 24 bits), interpolated linearly and rounded (the entries fall). */
    const uint32_t o = X >> 31;
    const int fb = 30 - (QVR_RSQRT_TABLE_LOG2 - 1) + (int)o;
    const uint32_t off = X - ((uint32_t)1 << (30 + o));
    const uint32_t j = (o << (QVR_RSQRT_TABLE_LOG2 - 1)) + (off >> fb);
    const uint32_t f = off & (((uint32_t)1 << fb) - 1u);
    const uint32_t t0 = qvr_rsqrt_table[j];
    const uint32_t y0 = t0 - (uint32_t)((qvr__umul64(t0 - qvr_rsqrt_table[j + 1], f) +
                                         ((uint64_t)1 << (fb - 1))) >> fb);
    /* x y0^2 in 2^-61 units (about 1.0): X y0 (< 2^63) is split at bit 31 so that both parts
     * multiply y0 exactly; xf adds the part of x below X's LSB (< 2^-30 of x) through
     * y0^2 2^15 from y0's top 16 bits (error < 2^-45). */
    const uint64_t q = qvr__umul64(X, y0);
    const uint32_t yh = y0 >> 16;
    const uint64_t xyy = qvr__umul64((uint32_t)(q >> 31), y0) +
                         (qvr__umul64((uint32_t)q & 0x7FFFFFFFu, y0) >> 31) + xf * ((yh * yh) >> 15);
    /* Newton: y1 = y0 + y0 d/2, d = 1 - x y0^2 (|d| < 2^-16, so d in 2^-47 units fits 31 bits);
     * y1 = 1/sqrt(x) (1 - (3/2) e^2 - e^3/2) for y0 = (1 + e)/sqrt(x). Y = y1 in UQ0.32, rounded;
     * y1 = 1.0 (x = 1 exactly) is kept at 2^32 - 1. */
    const int64_t d = (int64_t)((uint64_t)1 << 61) - (int64_t)xyy;
    const int32_t d47 = (int32_t)(d >> 14);
    const uint32_t ad = d47 < 0 ? 0u - (uint32_t)d47 : (uint32_t)d47;
    const uint64_t c = (qvr__umul64(y0, ad) + ((uint64_t)1 << 46)) >> 47;
    const uint64_t y1 = d47 < 0 ? ((uint64_t)y0 << 1) - c : ((uint64_t)y0 << 1) + c;
    const uint32_t Y = y1 > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)y1;
    /* |u| = 2 sqrt(x) 2^k, so n_a = 2^30 u_a / |u| = u_a Y 2^-(k + 3), rounded. */
    const int ns = k + 3;
    for (int i = 0; i < 3; i++) {
        const int32_t m = (int32_t)((qvr__umul64(u[i], Y) + ((uint64_t)1 << (ns - 1))) >> ns);
        n_q30[i] = v[i] < 0 ? -m : m;
    }
    /* |v| = |u| 2^sh = 2 s4 y1 2^(sh - k): P = s4 Y 2^-32 (< 2^63, truncated), then 2^(sh + 1 - k),
     * rounded (a left shift only for components above 2^61). */
    const uint64_t P = qvr__umul64((uint32_t)(s4 >> 32), Y) + (qvr__umul64((uint32_t)s4, Y) >> 32);
    const int t = k - 1 - sh;
    return t > 0 ? (P + ((uint64_t)1 << (t - 1))) >> t : P << -t;
}

uint32_t qvr_pow_uq31(uint32_t x, int32_t n_q16)
{
    if (x >= QVR_UQ31_ONE) return QVR_UQ31_ONE;
    if (x == 0) return 0;
    const uint32_t n = n_q16 < 65536 ? 65536u : n_q16 > (128 << 16) ? (128u << 16) : (uint32_t)n_q16;
    /* x = M 2^-e, M = m 2^-32 in [1/2, 1), e in 0..30; M in interval i of [1/2, 1). */
    const int b = qvr__bitlen64(x);
    const uint32_t e = (uint32_t)(31 - b);
    const uint32_t m = x << (32 - b);
    const uint32_t i = (m >> (31 - QVR_LOG_RECIP_LOG2)) - (1u << QVR_LOG_RECIP_LOG2);
    /* y = M r_i - 1 (the product UQ1.63, exact), |y| <= 2^-8, in 2^-39 units (rounded): |y39| <=
     * 2^31, INT32_MIN only for y = -2^-8 exactly. */
    const int64_t y62 = (int64_t)(qvr__umul64(m, qvr_log_recip_table[i]) >> 1) - ((int64_t)1 << 62);
    const int32_t y39 = (int32_t)((y62 + ((int64_t)1 << 22)) >> 23);
    /* ln(1 + y) = y (1 + p), p = y (-1/2 + y (1/3 - y/4)) in Q0.31 (truncated, error < 2^-31;
     * the series' truncation y^4/5 < 2^-34 of 1.0). */
    const int32_t p1 = 715827883 - (y39 >> 10);                              /* 1/3 - y/4 */
    const int32_t p2 = (int32_t)(qvr__smul64(y39, p1) >> 39) - (1 << 30);    /* -1/2 + y p1 */
    const int32_t p = (int32_t)(qvr__smul64(y39, p2) >> 39);                 /* y p2 */
    /* ln(1 + y) = y + y p in 2^-70 units (|.| < 2^63), then rounded to 2^-58 */
    const uint32_t ay = y39 < 0 ? 0u - (uint32_t)y39 : (uint32_t)y39;
    const int64_t y70 = y39 < 0 ? -(int64_t)((uint64_t)ay << 31) : (int64_t)((uint64_t)ay << 31);
    const int64_t ln1py = (y70 + qvr__smul64(y39, p) + 2048) >> 12;
    /* L = -ln x = e ln 2 + ln r_i - ln(1 + y), UQ6.58 (at most 31 ln 2 < 2^62.5) */
    const uint64_t eln2 = (qvr__umul64(e, (uint32_t)(qvr_ln2_uq58 >> 32)) << 32) +
                          qvr__umul64(e, (uint32_t)qvr_ln2_uq58);
    const uint64_t L = (uint64_t)((int64_t)(eln2 + qvr_log_recip_ln_table[i]) - ln1py);
    /* L's top 32 bits, rounded: L ~ lm 2^(ls - 58) (L >= 2^-31 for x <= 1 - 2^-31, so L > 2^27) */
    const int lb = qvr__bitlen64(L);
    int ls = lb > 32 ? lb - 32 : 0;
    uint64_t lm = ls ? (L + ((uint64_t)1 << (ls - 1))) >> ls : L;
    if (lm >> 32) { lm >>= 1; ls++; }
    /* tau = n L = nm 2^(ls - 74): in UQ6.26 the product's bits above 48 - ls (>= 16), and the
     * rest below 2^-26 in 2^-58 units */
    const uint64_t nm = qvr__umul64(n, (uint32_t)lm);
    const int ts = 48 - ls;
    const uint64_t tau26 = nm >> ts;
    if (tau26 >= QVR_EXP_X_MAX_UQ26) return 0;
    const uint64_t rest = nm & (((uint64_t)1 << ts) - 1u);
    const uint32_t rest58 = ts <= 32 ? (uint32_t)(rest << (32 - ts)) : (uint32_t)(rest >> (ts - 32));
    /* exp(-tau) = exp(-tau26) exp(-rest), exp(-rest) = 1 - rest within rest^2/2 < 2^-53 */
    const uint32_t ex = qvr_exp_neg_uq26((uint32_t)tau26);
    return ex - (uint32_t)((qvr__umul64(ex, rest58) + ((uint64_t)1 << 57)) >> 58);
}
#endif /* QVR_ENABLE_SHADE */
