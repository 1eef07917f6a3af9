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
