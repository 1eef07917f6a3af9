/*
 * test_fixed.c - the fixed-point primitives of src/qvr_fixed.h against exact or long-double
 * arithmetic, on edge values and seeded random inputs.
 *
 * This file is compiled twice (see mk/tests.mk):
 *  - normally, as the test program;
 *  - with -DQVR_HAVE_MUL64=0 -DQVR_TEST_M0_SHIM, which turns it into a handful of wrappers
 *    (m0_*) around the inline primitives as a Cortex-M0 build compiles them (products from
 *    16-bit halves). The test program links both and requires bit-identical results.
 * The out-of-line functions (exp, neglog, sincos, isqrt, udiv, normalize3, pow) are likewise linked twice: from
 * the core library and from a copy of the core built with -DQVR_HAVE_MUL64=0 whose symbols are
 * renamed qvr_* -> m0_qvr_* (QVR_TEST_HAVE_M0_CORE).
 *
 * QVR_TEST_HAVE_CORE: the core's .c files exist, so the out-of-line functions can be tested.
 */
#include "test_common.h"

#include <math.h>
#include <string.h>

#include "qvr_fixed.h"

/* ------------------------------------------------------------------------------------------ */
#ifdef QVR_TEST_M0_SHIM
#if QVR_HAVE_MUL64
#error "the shim must be compiled with -DQVR_HAVE_MUL64=0"
#endif
uint64_t m0_umul64(uint32_t a, uint32_t b);
int64_t m0_smul64(int32_t a, int32_t b);
int32_t m0_mul_q16(int32_t a, int32_t b);
int32_t m0_mul_q30(int32_t a, int32_t b);
uint32_t m0_mul_uq31(uint32_t a, uint32_t b);
uint64_t m0_umul64(uint32_t a, uint32_t b) { return qvr__umul64(a, b); }
int64_t m0_smul64(int32_t a, int32_t b) { return qvr__smul64(a, b); }
int32_t m0_mul_q16(int32_t a, int32_t b) { return qvr__mul_q16(a, b); }
int32_t m0_mul_q30(int32_t a, int32_t b) { return qvr__mul_q30(a, b); }
uint32_t m0_mul_uq31(uint32_t a, uint32_t b) { return qvr__mul_uq31(a, b); }
uint64_t m0_mulhi_u64(uint64_t a, uint64_t b);
uint64_t m0_divisor_divmod(uint64_t n, uint64_t m, uint64_t *rem);
uint32_t m0_lerp_u32(uint32_t a, uint32_t b, uint32_t r);
uint32_t m0_mul_uq31_uq15(uint32_t a, uint32_t b);
int64_t m0_mul_count_i64(int64_t n, int64_t a);
uint64_t m0_mulhi_u64(uint64_t a, uint64_t b) { return qvr__mulhi_u64(a, b); }
uint64_t m0_divisor_divmod(uint64_t n, uint64_t m, uint64_t *rem)
{
    qvr__divisor d = qvr__divisor_make(m);
    return qvr__divisor_divmod(&d, n, rem);
}
uint32_t m0_lerp_u32(uint32_t a, uint32_t b, uint32_t r) { return qvr__lerp_u32(a, b, r); }
uint32_t m0_mul_uq31_uq15(uint32_t a, uint32_t b) { return qvr__mul_uq31_uq15(a, b); }
int64_t m0_mul_count_i64(int64_t n, int64_t a) { return qvr__mul_count_i64(n, a); }
uint32_t m0_footprint_shape(const uint16_t *table, uint32_t q);
uint32_t m0_footprint_shape(const uint16_t *table, uint32_t q) { return qvr__footprint_shape(table, q); }
#else /* the test program */
/* ------------------------------------------------------------------------------------------ */

#if !QVR_HAVE_MUL64
#error "the test program itself is built with the native multiply; the shim covers MUL64=0"
#endif

uint64_t m0_umul64(uint32_t a, uint32_t b);
int64_t m0_smul64(int32_t a, int32_t b);
int32_t m0_mul_q16(int32_t a, int32_t b);
int32_t m0_mul_q30(int32_t a, int32_t b);
uint32_t m0_mul_uq31(uint32_t a, uint32_t b);
uint64_t m0_mulhi_u64(uint64_t a, uint64_t b);
uint64_t m0_divisor_divmod(uint64_t n, uint64_t m, uint64_t *rem);
uint32_t m0_lerp_u32(uint32_t a, uint32_t b, uint32_t r);
uint32_t m0_mul_uq31_uq15(uint32_t a, uint32_t b);
int64_t m0_mul_count_i64(int64_t n, int64_t a);
uint32_t m0_footprint_shape(const uint16_t *table, uint32_t q);

#define RANDOM_PAIRS 2000000 /* per primitive; about 0.1 s natively, a few s under ASan */

static const uint32_t edge_u32[] = {
    0u,          1u,          2u,          3u,          0x7FFFu,     0x8000u,     0xFFFFu,
    0x10000u,    0x10001u,    0x1FFFFu,    0xFFFF0000u, 0xFFFF0001u, 0x0000FFFFu, 0x00FF00FFu,
    0x3FFFFFFFu, 0x40000000u, 0x40000001u, 0x7FFFFFFEu, 0x7FFFFFFFu, 0x80000000u, 0x80000001u,
    0xC0000000u, 0xFFFFFFFEu, 0xFFFFFFFFu, 0x12345678u, 0x9ABCDEF0u, 0xDEADBEEFu};
#define N_EDGE (sizeof edge_u32 / sizeof edge_u32[0])

static const int32_t edge_i32[] = {0,          1,          -1,         2,          -2,
                                   32767,      32768,      -32768,     65535,      65536,
                                   -65536,     65537,      -65537,     0x7FFF8000, -0x7FFF8000,
                                   0x3FFFFFFF, 0x40000000, -0x40000000, INT32_MAX, INT32_MIN,
                                   INT32_MIN + 1, INT32_MAX - 1, 0x12345678, -0x12345678};
#define N_EDGE_I (sizeof edge_i32 / sizeof edge_i32[0])

/* ---- exact products (the reference is the compiler's own 64-bit multiply) ------------------ */

static void check_umul(uint32_t a, uint32_t b)
{
    uint64_t want = (uint64_t)a * (uint64_t)b;
    uint64_t got = qvr__umul64(a, b);
    uint64_t got_m0 = m0_umul64(a, b);
    if (got != want || got_m0 != want) {
        fail_msg("umul64(%#x, %#x) = %#llx (M0 path %#llx), want %#llx", a, b,
                 (unsigned long long)got, (unsigned long long)got_m0, (unsigned long long)want);
    }
}

static void check_smul(int32_t a, int32_t b)
{
    int64_t want = (int64_t)a * (int64_t)b;
    int64_t got = qvr__smul64(a, b);
    int64_t got_m0 = m0_smul64(a, b);
    if (got != want || got_m0 != want) {
        fail_msg("smul64(%d, %d) = %lld (M0 path %lld), want %lld", a, b, (long long)got,
                 (long long)got_m0, (long long)want);
    }
}

static void test_umul64_exact(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_EDGE; i++)
        for (size_t j = 0; j < N_EDGE; j++) check_umul(edge_u32[i], edge_u32[j]);
    /* Every carry pattern of the 16-bit-halves path: all four partial products at their
     * maximum, and halves that are all ones or just above/below a carry. */
    for (uint32_t ah = 0xFFF0u; ah <= 0xFFFFu; ah++)
        for (uint32_t bl = 0xFFF0u; bl <= 0xFFFFu; bl++)
            check_umul((ah << 16) | 0xFFFFu, 0xFFFF0000u | bl);
    test_rng r = {test_seed(1)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        check_umul(rng_u32(&r), rng_u32(&r));
        check_umul(rng_u32_spread(&r), rng_u32_spread(&r));
    }
}

static void test_smul64_exact(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_EDGE_I; i++)
        for (size_t j = 0; j < N_EDGE_I; j++) check_smul(edge_i32[i], edge_i32[j]);
    test_rng r = {test_seed(2)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        check_smul((int32_t)rng_u32(&r), (int32_t)rng_u32(&r));
        int32_t a = (int32_t)rng_u32_spread(&r), b = (int32_t)rng_u32_spread(&r);
        check_smul(rng_u32(&r) & 1 ? -a : a, rng_u32(&r) & 1 ? -b : b);
    }
}

/* ---- rounding multiplies against long double ------------------------------------------------
 * long double is at least the 64-bit x87 / 113-bit quad mantissa on Debian's hosts, so a*b (62
 * bits) and its scaling by a power of two are exact: the reference has no error of its own. */

static void check_mul_q16(int32_t a, int32_t b)
{
    long double exact = (long double)a * (long double)b / 65536.0L;
    int32_t got = qvr__mul_q16(a, b);
    int32_t got_m0 = m0_mul_q16(a, b);
    if (got != got_m0) fail_msg("mul_q16(%d, %d): native %d, M0 path %d", a, b, got, got_m0);
    if (exact >= (long double)INT32_MAX + 0.5L) {
        if (got != INT32_MAX) fail_msg("mul_q16(%d, %d) = %d, want saturation", a, b, got);
        return;
    }
    if (exact <= (long double)INT32_MIN - 0.5L) {
        if (got != INT32_MIN) fail_msg("mul_q16(%d, %d) = %d, want saturation", a, b, got);
        return;
    }
    /* Round to nearest: at most half an LSB; exact ties go away from zero (documented). */
    long double err = (long double)got - exact;
    if (fabsl(err) > 0.5L) fail_msg("mul_q16(%d, %d) = %d, exact %.6Lf", a, b, got, exact);
    if (fabsl(err) == 0.5L && ((err > 0) != (exact > 0)))
        fail_msg("mul_q16(%d, %d) = %d: tie %.1Lf not rounded away from zero", a, b, got, exact);
}

static void test_mul_q16(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_EDGE_I; i++)
        for (size_t j = 0; j < N_EDGE_I; j++) check_mul_q16(edge_i32[i], edge_i32[j]);
    /* Exact ties: odd multiples of 2^15 in the product, both signs. */
    check_mul_q16(1, 32768);
    check_mul_q16(-1, 32768);
    check_mul_q16(3, 32768);
    check_mul_q16(-3, -32768);
    check_mul_q16(32768 * 5, 1);
    test_rng r = {test_seed(3)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        check_mul_q16((int32_t)rng_u32(&r), (int32_t)rng_u32(&r));
        int32_t a = (int32_t)rng_u32_spread(&r), b = (int32_t)rng_u32_spread(&r);
        check_mul_q16(rng_u32(&r) & 1 ? -a : a, rng_u32(&r) & 1 ? -b : b);
    }
}

static void check_mul_q30(int32_t a, int32_t b)
{
    long double exact = (long double)a * (long double)b / 1073741824.0L;
    int32_t got = qvr__mul_q30(a, b);
    if (got != m0_mul_q30(a, b)) fail_msg("mul_q30(%d, %d): native and M0 paths differ", a, b);
    /* Documented: rounded to nearest; the implementation's ties go up (+2^29 then floor), so
     * the error lies in (-1/2, 1/2]. */
    long double err = (long double)got - exact;
    if (err > 0.5L || err <= -0.5L)
        fail_msg("mul_q30(%d, %d) = %d, exact %.6Lf", a, b, got, exact);
}

static void test_mul_q30(void **state)
{
    (void)state;
    const int32_t one = 1 << 30;
    const int32_t e[] = {0, 1, -1, one, -one, one - 1, -one + 1, one / 2, -one / 2, 46341, 3};
    for (size_t i = 0; i < sizeof e / sizeof e[0]; i++)
        for (size_t j = 0; j < sizeof e / sizeof e[0]; j++) check_mul_q30(e[i], e[j]);
    test_rng r = {test_seed(4)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        /* Documented domain |a|, |b| <= 1.0 */
        int32_t a = (int32_t)(rng_u64(&r) % (2u * (uint32_t)one + 1u)) - one;
        int32_t b = (int32_t)(rng_u64(&r) % (2u * (uint32_t)one + 1u)) - one;
        check_mul_q30(a, b);
    }
}

static void check_mul_uq31(uint32_t a, uint32_t b)
{
    long double exact = (long double)a * (long double)b / 2147483648.0L;
    uint32_t got = qvr__mul_uq31(a, b);
    if (got != m0_mul_uq31(a, b)) fail_msg("mul_uq31(%#x, %#x): native and M0 differ", a, b);
    /* Documented truncation: 0 <= exact - got < 1 LSB, and never above either factor (so
     * transmittance can only decrease). */
    long double d = exact - (long double)got;
    if (d < 0 || d >= 1.0L) fail_msg("mul_uq31(%#x, %#x) = %#x, exact %.4Lf", a, b, got, exact);
    if (got > a || got > b) fail_msg("mul_uq31(%#x, %#x) = %#x exceeds a factor", a, b, got);
}

static void test_mul_uq31(void **state)
{
    (void)state;
    const uint32_t e[] = {0, 1, 2, QVR_UQ31_ONE, QVR_UQ31_ONE - 1, QVR_UQ31_ONE / 2, 0x40000001u,
                          0xFFFFu, 0x10000u};
    for (size_t i = 0; i < sizeof e / sizeof e[0]; i++)
        for (size_t j = 0; j < sizeof e / sizeof e[0]; j++) check_mul_uq31(e[i], e[j]);
    assert_int_equal(qvr__mul_uq31(QVR_UQ31_ONE, QVR_UQ31_ONE), QVR_UQ31_ONE); /* 1*1 = 1 */
    test_rng r = {test_seed(5)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        uint32_t a = (uint32_t)(rng_u64(&r) % (QVR_UQ31_ONE + 1ull));
        uint32_t b = (uint32_t)(rng_u64(&r) % (QVR_UQ31_ONE + 1ull));
        check_mul_uq31(a, b);
    }
}

static void check_mul_uq31_uq15(uint32_t a, uint32_t b)
{
    uint64_t want = ((uint64_t)a * b) >> 15; /* documented: truncated, exact */
    uint32_t got = qvr__mul_uq31_uq15(a, b);
    if (got != want) fail_msg("mul_uq31_uq15(%#x, %#x) = %#x, want %#llx", a, b, got,
                              (unsigned long long)want);
    if (got > a) fail_msg("mul_uq31_uq15(%#x, %#x) = %#x exceeds a", a, b, got);
}

static void test_mul_uq31_uq15(void **state)
{
    (void)state;
    const uint32_t ea[] = {0, 1, 0xFFFFu, 0x10000u, QVR_UQ31_ONE, QVR_UQ31_ONE - 1, 0x7FFF8000u};
    for (size_t i = 0; i < sizeof ea / sizeof ea[0]; i++)
        for (uint32_t b = 0; b <= 32768u; b += (b < 8 || b > 32760) ? 1 : 4093)
            check_mul_uq31_uq15(ea[i], b);
    test_rng r = {test_seed(6)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        uint32_t a = (uint32_t)(rng_u64(&r) % (QVR_UQ31_ONE + 1ull));
        uint32_t b = (uint32_t)(rng_u64(&r) % 32769u);
        check_mul_uq31_uq15(a, b);
    }
}

static void test_saturating_add(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_EDGE_I; i++)
        for (size_t j = 0; j < N_EDGE_I; j++) {
            int64_t s = (int64_t)edge_i32[i] + edge_i32[j];
            int32_t want = s > INT32_MAX ? INT32_MAX : s < INT32_MIN ? INT32_MIN : (int32_t)s;
            assert_int_equal(qvr__sat_add_i32(edge_i32[i], edge_i32[j]), want);
        }
    for (size_t i = 0; i < N_EDGE; i++)
        for (size_t j = 0; j < N_EDGE; j++) {
            uint64_t s = (uint64_t)edge_u32[i] + edge_u32[j];
            uint32_t want = s > UINT32_MAX ? UINT32_MAX : (uint32_t)s;
            assert_int_equal(qvr__sat_add_u32(edge_u32[i], edge_u32[j]), want);
        }
    test_rng r = {test_seed(7)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        int32_t a = (int32_t)rng_u32(&r), b = (int32_t)rng_u32(&r);
        int64_t s = (int64_t)a + b;
        int32_t want = s > INT32_MAX ? INT32_MAX : s < INT32_MIN ? INT32_MIN : (int32_t)s;
        if (qvr__sat_add_i32(a, b) != want) fail_msg("sat_add_i32(%d, %d)", a, b);
        uint32_t ua = rng_u32(&r), ub = rng_u32(&r);
        uint64_t us = (uint64_t)ua + ub;
        if (qvr__sat_add_u32(ua, ub) != (us > UINT32_MAX ? UINT32_MAX : (uint32_t)us))
            fail_msg("sat_add_u32(%u, %u)", ua, ub);
    }
}

static void test_q16_conversions(void **state)
{
    (void)state;
    for (int32_t i = -40000; i <= 40000; i++) {
        int32_t out = 0x5A5A5A5A;
        bool ok = qvr__q16_from_int(i, &out);
        if (i > -32768 && i < 32768) {
            if (!ok || out != i * 65536) fail_msg("q16_from_int(%d) = %d, ok %d", i, out, ok);
        } else if (ok || out != 0x5A5A5A5A) {
            fail_msg("q16_from_int(%d) accepted an out-of-range value or wrote *out", i);
        }
    }
    const int32_t big[] = {INT32_MAX, INT32_MIN, INT32_MIN + 1};
    for (size_t k = 0; k < 3; k++) {
        int32_t out = 7;
        assert_false(qvr__q16_from_int(big[k], &out));
        assert_int_equal(out, 7);
    }
    /* q16_round: nearest integer, ties away from zero, against long double. INT32_MIN has its
     * own test below (test_q16_round_int32_min). */
    for (size_t i = 0; i < N_EDGE_I; i++) {
        if (edge_i32[i] == INT32_MIN) continue;
        long double x = edge_i32[i] / 65536.0L;
        assert_int_equal(qvr__q16_round(edge_i32[i]), (int32_t)roundl(x));
    }
    test_rng r = {test_seed(8)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        int32_t v = (int32_t)rng_u32(&r);
        if (n & 1) v = (v & ~0xFFFF) | 0x8000; /* exact ties half of the time */
        if (v == INT32_MIN) continue;           /* see test_q16_round_int32_min */
        int32_t want = (int32_t)roundl(v / 65536.0L); /* roundl: ties away from zero */
        if (qvr__q16_round(v) != want) fail_msg("q16_round(%d) = %d, want %d", v,
                                                qvr__q16_round(v), want);
    }
}

/* q16_round(INT32_MIN) = -32768 exactly. History: this found qvr__q16_round computing
 * (int64_t)-x, where -x overflows int32 for x = INT32_MIN (UB; in practice +32768); fixed in
 * the core (-(int64_t)x). QVR_TEST_KNOWN_BUG_Q16_ROUND (a define in mk/tests.mk) would turn it
 * into a visible SKIP again, should a regression need reporting without blocking `make test`. */
static void test_q16_round_int32_min(void **state)
{
    (void)state;
#ifdef QVR_TEST_KNOWN_BUG_Q16_ROUND
    printf("    KNOWN CORE BUG (skipped): qvr__q16_round(INT32_MIN) overflows in (int64_t)-x\n");
    skip();
#endif
    assert_int_equal(qvr__q16_round(INT32_MIN), -32768);
}

/* ---- out-of-line functions (need the core library) ----------------------------------------- */
#ifdef QVR_TEST_HAVE_CORE
#include "qvr_tables.h"

#ifdef QVR_TEST_HAVE_M0_CORE
uint32_t m0_qvr_exp_neg_uq26(uint32_t x);
uint32_t m0_qvr_neglog_uq16(uint32_t x);
void m0_qvr_sincos_deg_q16(int32_t d, int32_t *s, int32_t *c);
uint32_t m0_qvr_isqrt64(uint64_t x);
uint64_t m0_qvr_udiv64_32(uint64_t n, uint32_t d);
uint64_t m0_qvr_udiv64(uint64_t n, uint64_t d);
uint32_t m0_qvr_slab_gain_uq31(uint32_t x);
#define M0_SAME(expr_native, expr_m0, what, arg)                                               \
    do {                                                                                       \
        if ((expr_native) != (expr_m0))                                                        \
            fail_msg("%s(%#llx): native and MUL64=0 core builds differ", what,                 \
                     (unsigned long long)(arg));                                               \
    } while (0)
#else
#define M0_SAME(a, b, what, arg) ((void)0)
#endif

static double exp_err_lsb(uint32_t x, uint32_t got)
{
    double want = exp(-(double)x / 67108864.0) * 2147483648.0;
    return fabs((double)got - want);
}

static void test_exp_neg_uq26(void **state)
{
    (void)state;
    assert_int_equal(qvr_exp_neg_uq26(0), QVR_UQ31_ONE); /* documented: exactly 1.0 at 0 */
    double max_err = 0;
    uint32_t worst = 0, prev = QVR_UQ31_ONE;
    unsigned long n_increase = 0;
    /* The whole range in order, with a stride prime to the table step so every phase within a
     * table interval is hit, plus every input near 0 (where the slope is steepest). Checks the
     * error bound, monotonicity (non-increasing), the range [0, 1.0], and the clamp. */
    const uint32_t stride = 251;
    for (uint64_t x = 0; x <= UINT32_MAX; x += (x < 1u << 20) ? 1 : stride) {
        uint32_t xi = (uint32_t)x;
        uint32_t got = qvr_exp_neg_uq26(xi);
        M0_SAME(got, m0_qvr_exp_neg_uq26(xi), "exp_neg_uq26", xi);
        if (got > QVR_UQ31_ONE) fail_msg("exp_neg_uq26(%#x) = %#x above 1.0 (garbage)", xi, got);
        if (got > prev) {
            if (n_increase < 3)
                printf("    exp_neg_uq26 increases at x = %#x (%.6f): %#x > %#x\n", xi,
                       xi / 67108864.0, got, prev);
            n_increase++;
        }
        prev = got;
        if ((uint64_t)xi >= (uint64_t)QVR_EXP_X_MAX_UQ26 && got != 0)
            fail_msg("exp_neg_uq26(%#x) = %#x, want 0 at and beyond the clamp", xi, got);
        double e = exp_err_lsb(xi, got);
        if (e > max_err) max_err = e, worst = xi;
    }
    /* Every input within 256 LSB of every table knot (x = k/32 = k * 2^21 in UQ6.26): where
     * one interval's polynomial hands over to the next entry, the place where monotonicity and
     * accuracy break first. */
    for (uint32_t k = 1; k <= QVR_EXP_TABLE_N; k++) {
        uint32_t knot = k << (26 - QVR_EXP_KNOTS_LOG2);
        uint32_t before = qvr_exp_neg_uq26(knot - 257);
        for (uint32_t xi = knot - 256; xi <= knot + 256; xi++) {
            uint32_t got = qvr_exp_neg_uq26(xi);
            if (got > before) {
                if (n_increase < 3)
                    printf("    exp_neg_uq26 increases at x = %#x (knot %u): %#x > %#x\n", xi,
                           k, got, before);
                n_increase++;
            }
            before = got;
            double e = exp_err_lsb(xi, got);
            if (e > max_err) max_err = e, worst = xi;
        }
    }
    /* Every input around the clamp, and the very top. */
    for (int64_t x = (int64_t)QVR_EXP_X_MAX_UQ26 - 4096; x <= (int64_t)QVR_EXP_X_MAX_UQ26 + 4096; x++) {
        if (x < 0 || x > UINT32_MAX) continue;
        uint32_t got = qvr_exp_neg_uq26((uint32_t)x);
        if (x >= (int64_t)QVR_EXP_X_MAX_UQ26) assert_int_equal(got, 0);
        double e = exp_err_lsb((uint32_t)x, got);
        if (e > max_err) max_err = e, worst = (uint32_t)x;
    }
    assert_int_equal(qvr_exp_neg_uq26(UINT32_MAX), 0);
    printf("    exp_neg_uq26: max error %.3f LSB of 2^-31 at x = %#x (documented bound %g)\n",
           max_err, worst, (double)QVR_EXP_MAX_ERR_LSB);
    /* Monotonic (documented: non-increasing). Transmittance that grows with depth would make
     * a thicker slab look more transparent. History: this found 1-LSB rises at 154 table knots
     * (the polynomial from knot k-1 truncated below the rounded entry k); fixed in the core.
     * QVR_TEST_KNOWN_BUG_EXP_MONOTONIC would report it without failing. */
    if (n_increase) {
        printf("    %s: exp_neg_uq26 increases at %lu of the inputs tried\n",
#ifdef QVR_TEST_KNOWN_BUG_EXP_MONOTONIC
               "KNOWN CORE BUG (not failing)",
#else
               "FAIL",
#endif
               n_increase);
#ifndef QVR_TEST_KNOWN_BUG_EXP_MONOTONIC
        fail_msg("exp_neg_uq26 is not monotonic");
#endif
    }
    /* The documented bound is what callers rely on (qvr_fixed.h, qvr_tables.c header). */
    if (max_err > (double)QVR_EXP_MAX_ERR_LSB)
        fail_msg("exp_neg_uq26 error %.3f LSB at %#x exceeds QVR_EXP_MAX_ERR_LSB = %g", max_err,
                 worst, (double)QVR_EXP_MAX_ERR_LSB);
}

static void test_neglog_uq16(void **state)
{
    (void)state;
    assert_int_equal(qvr_neglog_uq16(65536), 0); /* -ln 1 = 0 */
    double max_err = 0;
    uint32_t worst = 0, prev = UINT32_MAX;
    for (uint32_t x = 1; x <= 65536; x++) { /* exhaustive over the documented domain */
        uint32_t got = qvr_neglog_uq16(x);
        M0_SAME(got, m0_qvr_neglog_uq16(x), "neglog_uq16", x);
        double want = -log((double)x / 65536.0) * 67108864.0;
        double e = fabs((double)got - want);
        if (e > max_err) max_err = e, worst = x;
        if (got > prev) fail_msg("neglog_uq16 increases at %u", x);
        prev = got;
    }
    printf("    neglog_uq16: max error %.3f LSB of 2^-26 at x = %u (documented bound %g)\n",
           max_err, worst, (double)QVR_NEGLOG_MAX_ERR_LSB);
    if (max_err > (double)QVR_NEGLOG_MAX_ERR_LSB)
        fail_msg("neglog_uq16 error %.3f LSB at %u exceeds QVR_NEGLOG_MAX_ERR_LSB = %g", max_err,
                 worst, (double)QVR_NEGLOG_MAX_ERR_LSB);
}

static void check_sincos(int32_t deg, double *max_err, int32_t *worst)
{
    int32_t s = 0x11111111, c = 0x11111111;
    qvr_sincos_deg_q16(deg, &s, &c);
#ifdef QVR_TEST_HAVE_M0_CORE
    int32_t s0, c0;
    m0_qvr_sincos_deg_q16(deg, &s0, &c0);
    if (s0 != s || c0 != c) fail_msg("sincos(%d): native and MUL64=0 core builds differ", deg);
#endif
    /* Exact reduction in long double: deg/65536 mod 360 has no rounding error (the Q16.16
     * value and 360 are exact, fmodl is exact), then the angle in radians. */
    long double a = fmodl((long double)deg / 65536.0L, 360.0L) * (3.14159265358979323846264338L / 180.0L);
    double ws = (double)(sinl(a) * 1073741824.0L), wc = (double)(cosl(a) * 1073741824.0L);
    double e = fmax(fabs(s - ws), fabs(c - wc));
    if (e > *max_err) *max_err = e, *worst = deg;
}

static void test_sincos(void **state)
{
    (void)state;
    double max_err = 0;
    int32_t worst = 0;
    /* One full turn at every 1/256 degree, then integer multiples of 90 at huge magnitudes
     * (reduction), the extremes, and random angles. */
    for (int32_t d = -360 * 65536; d <= 360 * 65536; d += 256) check_sincos(d, &max_err, &worst);
    for (int32_t k = -364; k <= 364; k++) check_sincos(k * 90 * 65536, &max_err, &worst);
    check_sincos(INT32_MAX, &max_err, &worst);
    check_sincos(INT32_MIN, &max_err, &worst);
    check_sincos(INT32_MIN + 1, &max_err, &worst);
    test_rng r = {test_seed(9)};
    for (int n = 0; n < 200000; n++) check_sincos((int32_t)rng_u32(&r), &max_err, &worst);
    printf("    sincos_deg_q16: max error %.3f LSB of 2^-30 at %d/65536 deg (bound %g)\n",
           max_err, worst, (double)QVR_SIN_MAX_ERR_LSB);
    if (max_err > (double)QVR_SIN_MAX_ERR_LSB)
        fail_msg("sincos error %.3f LSB at deg raw %d exceeds QVR_SIN_MAX_ERR_LSB = %g", max_err,
                 worst, (double)QVR_SIN_MAX_ERR_LSB);
    /* The cardinal angles are exact: the camera's axis-aligned views depend on it. */
    int32_t s, c;
    qvr_sincos_deg_q16(0, &s, &c);
    assert_int_equal(s, 0);
    assert_int_equal(c, 1 << 30);
    qvr_sincos_deg_q16(90 * 65536, &s, &c);
    assert_int_equal(s, 1 << 30);
    assert_int_equal(c, 0);
    qvr_sincos_deg_q16(-90 * 65536, &s, &c);
    assert_int_equal(s, -(1 << 30));
    assert_int_equal(c, 0);
    qvr_sincos_deg_q16(180 * 65536, &s, &c);
    assert_int_equal(s, 0);
    assert_int_equal(c, -(1 << 30));
}

static void check_isqrt(uint64_t x)
{
    uint32_t r = qvr_isqrt64(x);
    M0_SAME(r, m0_qvr_isqrt64(x), "isqrt64", x);
    unsigned __int128 r2 = (unsigned __int128)r * r, r12 = (unsigned __int128)(r + 1ull) * (r + 1ull);
    if (!(r2 <= x && x < r12)) fail_msg("isqrt64(%#llx) = %u is not the floor", (unsigned long long)x, r);
}

static void test_isqrt64(void **state)
{
    (void)state;
    check_isqrt(0);
    check_isqrt(1);
    check_isqrt(2);
    check_isqrt(3);
    check_isqrt(4);
    check_isqrt(UINT64_MAX);
    check_isqrt(UINT64_MAX - 1);
    for (uint64_t k = 0; k < 64; k++) {
        uint64_t p = 1ull << k;
        check_isqrt(p);
        check_isqrt(p - 1);
        check_isqrt(p + 1);
    }
    test_rng r = {test_seed(10)};
    for (int n = 0; n < 200000; n++) {
        uint32_t s = rng_u32(&r);
        uint64_t sq = (uint64_t)s * s; /* perfect squares and their neighbours */
        check_isqrt(sq);
        check_isqrt(sq - 1);
        check_isqrt(sq + 1);
        check_isqrt(rng_u64(&r) >> (rng_u32(&r) % 64));
    }
}

static void check_udiv(uint64_t n, uint64_t d)
{
    uint64_t want = n / d;
    uint64_t got = qvr_udiv64(n, d);
    M0_SAME(got, m0_qvr_udiv64(n, d), "udiv64", n);
    if (got != want) fail_msg("udiv64(%#llx, %#llx) = %#llx, want %#llx", (unsigned long long)n,
                              (unsigned long long)d, (unsigned long long)got, (unsigned long long)want);
    if (d <= UINT32_MAX) {
        uint64_t got32 = qvr_udiv64_32(n, (uint32_t)d);
        M0_SAME(got32, m0_qvr_udiv64_32(n, (uint32_t)d), "udiv64_32", n);
        if (got32 != want)
            fail_msg("udiv64_32(%#llx, %#llx) = %#llx, want %#llx", (unsigned long long)n,
                     (unsigned long long)d, (unsigned long long)got32, (unsigned long long)want);
    }
}

static void test_udiv64(void **state)
{
    (void)state;
    const uint64_t e[] = {0, 1, 2, 3, 0xFFFFFFFFull, 0x100000000ull, 0x100000001ull,
                          0x7FFFFFFFFFFFFFFFull, 0x8000000000000000ull, UINT64_MAX, UINT64_MAX - 1,
                          1000000007ull};
    for (size_t i = 0; i < sizeof e / sizeof e[0]; i++)
        for (size_t j = 0; j < sizeof e / sizeof e[0]; j++)
            if (e[j] != 0) check_udiv(e[i], e[j]);
    test_rng r = {test_seed(11)};
    for (int k = 0; k < 300000; k++) {
        uint64_t n = rng_u64(&r) >> (rng_u32(&r) % 64);
        uint64_t d = rng_u64(&r) >> (rng_u32(&r) % 64);
        if (d == 0) d = 1;
        check_udiv(n, d);
        check_udiv(n, d & 0xFFFFFFFFull ? d & 0xFFFFFFFFull : 7);
    }
}

/* ---- the primitives the ray walk calls (issue 9): against exact 128-bit integer arithmetic
 * and double, on edge and random inputs, native and Cortex-M0 (16-bit halves) paths ---------- */

static uint64_t rnd_bits(test_rng *r) { return rng_u64(r) >> (rng_u32(r) % 64); }

static void test_mulhi_u64(void **state)
{
    (void)state;
    const uint64_t e[] = {0, 1, 2, 0xFFFFFFFFull, 0x100000000ull, 0x7FFFFFFFFFFFFFFFull,
                          0x8000000000000000ull, UINT64_MAX, UINT64_MAX - 1, 0x123456789ABCDEFull};
    test_rng r = {test_seed(21)};
    for (int k = 0; k < 400000; k++) {
        uint64_t a = k < 100 ? e[k % 10] : rnd_bits(&r), b = k < 100 ? e[k / 10] : rnd_bits(&r);
        uint64_t want = (uint64_t)(((unsigned __int128)a * b) >> 64);
        uint64_t got = qvr__mulhi_u64(a, b), got_m0 = m0_mulhi_u64(a, b);
        if (got != want || got_m0 != want)
            fail_msg("mulhi(%#llx, %#llx) = %#llx (M0 %#llx), want %#llx", (unsigned long long)a,
                     (unsigned long long)b, (unsigned long long)got, (unsigned long long)got_m0,
                     (unsigned long long)want);
    }
}

/* qvr__divisor_divmod must be C's floor division exactly for every n < 2^63 and m in
 * [1, 2^63): the walk's plane tests depend on it being exact. */
static void test_divisor(void **state)
{
    (void)state;
    const uint64_t em[] = {1, 2, 3, 7, 1ull << 31, (1ull << 32) - 1, 1ull << 32, (1ull << 32) + 1,
                           (1ull << 34) + 12345, 1ull << 62, (1ull << 63) - 1};
    const uint64_t en[] = {0, 1, 2, (1ull << 35) - 1, 1ull << 35, 1ull << 44, (1ull << 63) - 1,
                           (1ull << 62) + 1};
    test_rng r = {test_seed(22)};
    for (int k = 0; k < 600000; k++) {
        uint64_t m, n;
        if (k < (int)(sizeof em / sizeof em[0] * sizeof en / sizeof en[0])) {
            m = em[k % (sizeof em / sizeof em[0])];
            n = en[k / (sizeof em / sizeof em[0])];
        } else {
            m = rnd_bits(&r) >> 1;
            n = rnd_bits(&r) >> 1;
            if (m == 0) m = 1 + (rng_u32(&r) & 7);
        }
        qvr__divisor d = qvr__divisor_make(m);
        uint64_t rem, rem_m0;
        uint64_t q = qvr__divisor_divmod(&d, n, &rem), q_m0 = m0_divisor_divmod(n, m, &rem_m0);
        if (q != n / m || rem != n % m || q_m0 != q || rem_m0 != rem)
            fail_msg("divmod(%llu, %llu) = %llu r %llu (M0 %llu r %llu), want %llu r %llu",
                     (unsigned long long)n, (unsigned long long)m, (unsigned long long)q,
                     (unsigned long long)rem, (unsigned long long)q_m0, (unsigned long long)rem_m0,
                     (unsigned long long)(n / m), (unsigned long long)(n % m));
        if (qvr__divisor_div(&d, n) != q) fail_msg("divisor_div disagrees with divmod");
    }
}

/* a + (b - a) r / 2048, truncated toward a: exact integer reference, and within 1 LSB of double. */
static void test_lerp_u32(void **state)
{
    (void)state;
    test_rng r = {test_seed(23)};
    for (int k = 0; k < 1000000; k++) {
        uint32_t a = k < 729 ? edge_u32[k % 27] : rng_u32(&r), b = k < 729 ? edge_u32[(k / 27) % 27] : rng_u32(&r);
        uint32_t f = k < 729 ? (uint32_t)(k % 3) * 1024u : rng_u32(&r) % 2049u;
        int64_t d = (int64_t)b - (int64_t)a, p = d * (int64_t)f;
        int64_t want = (int64_t)a + (p >= 0 ? p / 2048 : -((-p) / 2048));
        uint32_t got = qvr__lerp_u32(a, b, f), got_m0 = m0_lerp_u32(a, b, f);
        double exact = (double)a + ((double)b - (double)a) * f / 2048.0;
        if ((int64_t)got != want || got_m0 != got || fabs((double)got - exact) >= 1.0)
            fail_msg("lerp_u32(%u, %u, %u) = %u (M0 %u), want %lld", a, b, f, got, got_m0, (long long)want);
        if ((got < a && got < b) || (got > a && got > b)) fail_msg("lerp_u32 left [a, b]");
        /* opacity tables hold exactly 2^31 for alpha = 1 (the stress campaign's scene 93599 once
         * broke a signed form of this lerp at a = 0, b = 2^31): every r between 0 and 2^31 */
        if (k < 2049) {
            uint32_t up = qvr__lerp_u32(0, 0x80000000u, (uint32_t)k), down = qvr__lerp_u32(0x80000000u, 0, (uint32_t)k);
            if (up != (uint32_t)(((uint64_t)k << 31) >> 11) || down != 0x80000000u - up)
                fail_msg("lerp_u32 between 0 and 2^31 at r = %d: %u, %u", k, up, down);
        }
    }
}

static void test_mul_count_and_shr(void **state)
{
    (void)state;
    test_rng r = {test_seed(24)};
    for (int k = 0; k < 600000; k++) {
        /* qvr__mul_count_i64: n >= 0 and a product that fits int64 */
        int64_t n = (int64_t)(rnd_bits(&r) >> 33), a = (int64_t)(rnd_bits(&r) >> 33);
        if (rng_u32(&r) & 1) a = -a;
        int64_t want = n * a;
        if (qvr__mul_count_i64(n, a) != want || m0_mul_count_i64(n, a) != want)
            fail_msg("mul_count(%lld, %lld) = %lld, want %lld", (long long)n, (long long)a,
                     (long long)qvr__mul_count_i64(n, a), (long long)want);
        /* qvr_mul_shr_i64: any a, b, shift; toward zero, saturating */
        int64_t x = (int64_t)rng_u64(&r) >> (rng_u32(&r) % 64), y = (int64_t)rng_u64(&r) >> (rng_u32(&r) % 64);
        unsigned sh = rng_u32(&r) % 64;
        __int128 p = (__int128)x * y;
        __int128 q = p >= 0 ? p >> sh : -((-p) >> sh);
        int64_t w = q > INT64_MAX ? INT64_MAX : q < -INT64_MAX ? -INT64_MAX : (int64_t)q;
        if (qvr_mul_shr_i64(x, y, sh) != w || (qvr_mul_shr_i64)(x, y, sh) != w)
            fail_msg("mul_shr(%lld, %lld, %u) = %lld, want %lld", (long long)x, (long long)y, sh,
                     (long long)qvr_mul_shr_i64(x, y, sh), (long long)w);
        /* qvr_muldiv_u64: floor(a b / c), saturating */
        uint64_t ua = rnd_bits(&r), ub = rnd_bits(&r), uc = rnd_bits(&r);
        if (uc == 0) uc = 1;
        unsigned __int128 m = (unsigned __int128)ua * ub / uc;
        uint64_t mw = m > UINT64_MAX ? UINT64_MAX : (uint64_t)m;
        if (qvr_muldiv_u64(ua, ub, uc) != mw) fail_msg("muldiv(%llu, %llu, %llu)", (unsigned long long)ua,
                                                       (unsigned long long)ub, (unsigned long long)uc);
    }
}

static void test_bitlen_len_alpha(void **state)
{
    (void)state;
    for (int b = 0; b < 64; b++) {
        assert_int_equal(qvr__bitlen64((uint64_t)1 << b), b + 1);
        assert_int_equal(qvr__bitlen64(((uint64_t)1 << b) | 1u), b + 1 + (b == 0 ? 0 : 0));
    }
    assert_int_equal(qvr__bitlen64(0), 0);
    test_rng r = {test_seed(25)};
    double worst_len = 0, worst_alpha = 0;
    for (int k = 0; k < 300000; k++) {
        /* qvr__len_from_u64: v 2^-f to 32 significant bits, rounded: relative error <= 2^-32 */
        uint64_t v = rnd_bits(&r);
        int32_t f = (int32_t)(rng_u32(&r) % 64);
        qvr__len l = qvr__len_from_u64(v, f);
        if (v == 0) { assert_int_equal(l.m, 0); continue; }
        double exact = ldexp((double)v, -f), got = ldexp((double)l.m, -l.e);
        double rel = fabs(got - exact) / exact;
        if (rel > worst_len) worst_len = rel;
        if (l.m < 0x80000000u) fail_msg("len mantissa not normalised");
        /* qvr__alpha: 1 - exp(-sigma ds), sigma UQ4.28 up to 16 ln 2, ds in [2^-12, 2^6] */
        uint32_t sigma = rng_u32(&r) % 0xB17217F9u;
        qvr__len ds = qvr__len_from_u64(rng_u64(&r) >> (rng_u32(&r) % 40 + 6), 32);
        double dsd = ldexp((double)ds.m, -ds.e);
        if (dsd > 64 || ds.m == 0) continue;
        double want = -expm1(-(sigma / 268435456.0) * dsd) * 2147483648.0;
        double err = fabs((double)qvr__alpha(sigma, ds) - want);
        if (err > worst_alpha) worst_alpha = err;
    }
    printf("    len_from_u64 worst relative error %.3g (bound 2^-32 = %.3g); alpha worst %.2f LSB of 2^-31\n",
           worst_len, ldexp(1, -32), worst_alpha);
    /* len: one rounding to 32 bits; alpha: tau rounded to 2^-26 (at most 2^-27 of optical depth,
     * i.e. 16 LSB of 2^-31 in 1 - e^-tau) plus the exponential's QVR_EXP_MAX_ERR_LSB */
    assert_true(worst_len <= ldexp(1, -32));
    assert_true(worst_alpha <= 16.0 + QVR_EXP_MAX_ERR_LSB + 1.0);
}

/* ---- splatting (issue 11): footprint shape tables, peaks, qvr__footprint_shape, slab gain ----
 * References: the line integrals by Simpson quadrature of the kernels themselves (independent of
 * the closed forms that tools/gen_tables.c uses), the closed forms checked against them, then the
 * closed forms at every input of the helper. R = 1, q = d^2. */

static const double test_pi = 3.14159265358979323846;

/* Unnormalised kernels h(r), r in [0, 1]: Gaussian with s = 1/3 (r^2/(2 s^2) = 4.5 r^2), cone. */
static double kern_gauss(double r) { return exp(-4.5 * r * r); }
static double kern_cone(double r) { return 1.0 - r; }

/* Composite Simpson, n even. For these smooth integrands with n = 4000 the error is below 1e-11
 * (the cone's worst, d = 1/16: fourth derivative of sqrt(d^2 + t^2) ~ 3/d^3, h^4/180 * 3/d^3 * L). */
static double simpson(double (*h)(double), double d2, double a, double b, int n, int radial)
{
    double step = (b - a) / n, acc = 0;
    for (int i = 0; i <= n; i++) {
        double t = a + i * step, w = (i == 0 || i == n) ? 1 : (i & 1) ? 4 : 2;
        acc += w * (radial ? 4.0 * test_pi * t * t * h(t) : h(sqrt(d2 + t * t)));
    }
    return acc * step / 3.0;
}

/* The line integral of h at squared distance q (unnormalised): 2 int_0^L h(sqrt(q + t^2)) dt. */
static double line_quad(double (*h)(double), double q)
{
    return q >= 1.0 ? 0.0 : 2.0 * simpson(h, q, 0.0, sqrt(1.0 - q), 4000, 0);
}

/* Closed forms of the shape F(d)/F(0) (as in tools/gen_tables.c; checked against line_quad). */
static double shape_gauss(double q)
{
    return q >= 1.0 ? 0.0 : exp(-4.5 * q) * erf(3.0 * sqrt((1.0 - q) / 2.0)) / erf(3.0 / sqrt(2.0));
}
static double shape_cone(double q)
{
    if (q <= 0.0) return 1.0;
    if (q >= 1.0) return 0.0;
    double l = sqrt(1.0 - q);
    return l - q * log((1.0 + l) / sqrt(q));
}

typedef struct {
    const char *name;
    const uint16_t *table;
    double (*kernel)(double);
    double (*shape)(double);
    double max_err_lsb; /* QVR_SPLAT_*_MAX_ERR_LSB */
    uint32_t peak_q24;
} splat_kernel;

static splat_kernel splat_kernels(int which)
{
    splat_kernel k = {"gauss", qvr_splat_gauss_table, kern_gauss, shape_gauss,
                      QVR_SPLAT_GAUSS_MAX_ERR_LSB, qvr_splat_peak_q24[0]};
    if (which) {
        splat_kernel c = {"cone", qvr_splat_cone_table, kern_cone, shape_cone,
                          QVR_SPLAT_CONE_MAX_ERR_LSB, qvr_splat_peak_q24[1]};
        k = c;
    }
    return k;
}

/* F(0) for R = 1 from quadrature alone: the 3D mass normalises, the line through the centre. */
static double peak_quad(double (*h)(double))
{
    return 2.0 * simpson(h, 0.0, 0.0, 1.0, 4000, 0) / simpson(h, 0.0, 0.0, 1.0, 4000, 1);
}

static void test_splat_tables(void **state)
{
    (void)state;
    assert_int_equal(QVR_SPLAT_TABLE_N, 256);
    for (int w = 0; w < 2; w++) {
        splat_kernel k = splat_kernels(w);
        double f0 = line_quad(k.kernel, 0.0), worst_entry = 0, worst_form = 0;
        assert_int_equal(k.table[0], 32768);
        assert_int_equal(k.table[QVR_SPLAT_TABLE_N], 0);
        for (int i = 0; i <= QVR_SPLAT_TABLE_N; i++) {
            double q = (double)i / QVR_SPLAT_TABLE_N;
            double ref = line_quad(k.kernel, q) / f0;
            /* every entry is the rounded reference: 0.5 LSB, plus the quadrature's < 1e-11 */
            double e = fabs(k.table[i] - 32768.0 * ref);
            if (e > worst_entry) worst_entry = e;
            if (e > 0.5 + 1e-6) fail_msg("%s table[%d] = %u, reference %.6f", k.name, i, k.table[i], 32768.0 * ref);
            if (i && k.table[i] > k.table[i - 1]) fail_msg("%s table rises at %d", k.name, i);
            /* the closed form against quadrature at the knot and mid-interval (1e-9: quadrature
             * < 1e-11, the closed forms' double rounding ~1e-15) */
            double qm = (i + 0.5) / QVR_SPLAT_TABLE_N;
            double fe = fmax(fabs(k.shape(q) - ref),
                             i < QVR_SPLAT_TABLE_N ? fabs(k.shape(qm) - line_quad(k.kernel, qm) / f0) : 0.0);
            if (fe > worst_form) worst_form = fe;
        }
        printf("    splat %s table: entries within %.4f LSB of the quadrature; closed form within %.2g\n",
               k.name, worst_entry, worst_form);
        if (worst_form > 1e-9) fail_msg("%s closed form disagrees with quadrature by %g", k.name, worst_form);
        /* peak: round(2^24 F(0)); the quadrature's relative error < 1e-11 is < 1e-3 LSB */
        double f0_ref = peak_quad(k.kernel);
        double pe = fabs((double)k.peak_q24 - ldexp(f0_ref, 24));
        printf("    splat %s peak: %u = 2^24 * %.9f (quadrature %.9f), off %.4f LSB\n", k.name,
               k.peak_q24, ldexp((double)k.peak_q24, -24), f0_ref, pe);
        if (pe > 0.5 + 1e-3) fail_msg("%s peak %u off by %.4f LSB of 2^-24", k.name, k.peak_q24, pe);
    }
    /* closed-form cross-checks: cone F(0) = 3/pi; Gaussian 9 erf(3/sqrt 2) / (2 pi P) */
    const double p_in = erf(3.0 / sqrt(2.0)) - 3.0 * sqrt(2.0 / test_pi) * exp(-4.5);
    assert_true(fabs(ldexp((double)qvr_splat_peak_q24[1], -24) - 3.0 / test_pi) <= ldexp(0.5, -24) + 1e-12);
    assert_true(fabs(ldexp((double)qvr_splat_peak_q24[0], -24) - 9.0 * erf(3.0 / sqrt(2.0)) / (2.0 * test_pi * p_in)) <=
                ldexp(0.5, -24) + 1e-12);
}

static void test_footprint_shape(void **state)
{
    (void)state;
    for (int w = 0; w < 2; w++) {
        splat_kernel k = splat_kernels(w);
        double max_err = 0, sum_abs_fx = 0, sum_abs_lin = 0, sum_fx = 0;
        uint32_t worst = 0, prev = 32768;
        /* Every UQ8.24 input below 1.0: all 256 intervals and all 256 fractions, each with its
         * ignored low 8 bits. */
        for (uint32_t q = 0; q < (1u << 24); q++) {
            uint32_t got = qvr__footprint_shape(k.table, q);
            if (got != m0_footprint_shape(k.table, q))
                fail_msg("%s footprint_shape(%#x): native and MUL64=0 builds differ", k.name, q);
            if (got > prev) fail_msg("%s footprint_shape rises at q = %#x: %u > %u", k.name, q, got, prev);
            prev = got;
            double want = 32768.0 * k.shape(ldexp((double)q, -24));
            double e = fabs((double)got - want);
            if (e > max_err) max_err = e, worst = q;
            sum_abs_fx += e;
            uint32_t i = q >> 16;
            double lin = k.table[i] + ((double)k.table[i + 1] - k.table[i]) * ldexp((double)(q & 0xFFFFu), -16);
            sum_abs_lin += fabs(lin - want);
            sum_fx += got;
        }
        assert_int_equal(qvr__footprint_shape(k.table, 0), 32768);
        const uint32_t beyond[] = {1u << 24, (1u << 24) + 1, 0x01FFFFFFu, 0x80000000u, UINT32_MAX};
        for (size_t j = 0; j < sizeof beyond / sizeof beyond[0]; j++) {
            assert_int_equal(qvr__footprint_shape(k.table, beyond[j]), 0);
            assert_int_equal(m0_footprint_shape(k.table, beyond[j]), 0);
        }
        test_rng r = {test_seed(31)};
        for (int n = 0; n < 100000; n++) {
            uint32_t q = rng_u32(&r) | (1u << 24);
            if (qvr__footprint_shape(k.table, q) != 0) fail_msg("%s footprint_shape(%#x) != 0", k.name, q);
        }
        printf("    footprint_shape %s: max error %.3f LSB of 2^-15 at q = %#x (bound %g)\n", k.name,
               max_err, worst, k.max_err_lsb);
        /* The bound is the measured worst rounded up (an exhaustive measurement here): above it
         * fails, and so does a bound that has become loose by a whole LSB. */
        if (max_err > k.max_err_lsb || max_err <= k.max_err_lsb - 1.0)
            fail_msg("%s footprint_shape error %.3f LSB at %#x: QVR_SPLAT_*_MAX_ERR_LSB = %g is not its ceiling",
                     k.name, max_err, worst, k.max_err_lsb);

        /* The 2D integral over the disc, pi F(0) int_0^1 shape(q) dq, must be 1 (the kernel's 3D
         * integral). The helper is constant on each 2^-16 step of q, the table's interpolant is
         * linear (trapezoid rule). Bound: |I - 1| <= pi F(0) int |shape~ - shape| dq + pi |F~(0) -
         * F(0)| int shape~, the first from the mean absolute error over the 2^24 inputs (a left sum
         * of a function of total variation <= 2, off by at most 2^-23) and the second from the
         * peak's rounding (2^-25). */
        const double f0 = ldexp((double)k.peak_q24, -24);
        double trap = 0;
        for (int i = 0; i <= QVR_SPLAT_TABLE_N; i++) trap += (i == 0 || i == QVR_SPLAT_TABLE_N) ? k.table[i] / 2.0 : k.table[i];
        double i_table = f0 * test_pi * trap / QVR_SPLAT_TABLE_N / 32768.0;
        double i_fx = f0 * test_pi * ldexp(sum_fx, -24) / 32768.0;
        double tol_table = test_pi * f0 * (ldexp(sum_abs_lin, -24) / 32768.0 + ldexp(1, -23)) + test_pi * ldexp(1, -25);
        double tol_fx = test_pi * f0 * (ldexp(sum_abs_fx, -24) / 32768.0 + ldexp(1, -23)) + test_pi * ldexp(1, -25);
        printf("    footprint_shape %s: 2D integral table %.7f (bound %.1e), helper %.7f (bound %.1e)\n",
               k.name, i_table, tol_table, i_fx, tol_fx);
        if (fabs(i_table - 1.0) > tol_table || fabs(i_fx - 1.0) > tol_fx)
            fail_msg("%s footprint does not integrate to 1: table %.7f, helper %.7f", k.name, i_table, i_fx);
    }
}

static long double gain_ref_lsb(uint32_t x)
{
    long double xl = (long double)x / 67108864.0L;
    return x == 0 ? 2147483648.0L : -expm1l(-xl) / xl * 2147483648.0L;
}

static void check_gain(uint32_t x, double *max_err, uint32_t *worst)
{
    uint32_t got = qvr_slab_gain_uq31(x);
    M0_SAME(got, m0_qvr_slab_gain_uq31(x), "slab_gain_uq31", x);
    if (got == 0 || got > QVR_UQ31_ONE) fail_msg("slab_gain_uq31(%#x) = %#x outside (0, 2^31]", x, got);
    double e = (double)fabsl((long double)got - gain_ref_lsb(x));
    if (e > *max_err) *max_err = e, *worst = x;
}

static void test_slab_gain(void **state)
{
    (void)state;
    /* the table: every entry the rounded long-double value (0.5 LSB; long double's own error
     * is ~1e-19 relative, 1e-9 LSB) */
    for (int k = 0; k <= QVR_GAIN_TABLE_N; k++) {
        uint32_t x = (uint32_t)k << (26 - QVR_GAIN_KNOTS_LOG2);
        long double want = gain_ref_lsb(x);
        if (fabsl((long double)qvr_slab_gain_table[k] - want) > 0.5L + 1e-6L)
            fail_msg("slab gain table[%d] = %u, want %.3Lf", k, qvr_slab_gain_table[k], want);
        if (k && qvr_slab_gain_table[k] >= qvr_slab_gain_table[k - 1]) fail_msg("gain table not falling at %d", k);
        /* at a knot the function is the entry itself */
        assert_int_equal(qvr_slab_gain_uq31(x), qvr_slab_gain_table[k]);
    }
    assert_int_equal(qvr_slab_gain_uq31(0), QVR_UQ31_ONE);
    assert_int_equal(qvr_slab_gain_uq31(QVR_GAIN_X_MAX_UQ26), (uint32_t)((1ull << 57) / QVR_GAIN_X_MAX_UQ26));
    assert_int_equal(qvr_slab_gain_uq31(UINT32_MAX), (uint32_t)((1ull << 57) / UINT32_MAX));
    double max_err = 0, first_interval = 0;
    uint32_t worst = 0;
    const uint32_t edges[] = {0, 1, 2, 1u << 20, (1u << 21) - 1, 1u << 21, (1u << 21) + 1, 1u << 26,
                              QVR_GAIN_X_MAX_UQ26 - 2, QVR_GAIN_X_MAX_UQ26 - 1, QVR_GAIN_X_MAX_UQ26,
                              QVR_GAIN_X_MAX_UQ26 + 1, 0x80000000u, UINT32_MAX - 1, UINT32_MAX};
    for (size_t j = 0; j < sizeof edges / sizeof edges[0]; j++) check_gain(edges[j], &max_err, &worst);
    /* the first interval exhaustively: g'' is largest there (g is completely monotone), so it
     * holds the worst error, which the documented bound must be the ceiling of */
    for (uint32_t x = 0; x < (1u << 21); x++) check_gain(x, &first_interval, &worst);
    /* non-increasing across every knot and across the switch to 2^57/x at 24 */
    for (uint32_t k = 1; k <= QVR_GAIN_TABLE_N; k++) {
        uint32_t knot = k << (26 - QVR_GAIN_KNOTS_LOG2);
        for (uint32_t x = knot - 64; x < knot + 64; x++)
            if (qvr_slab_gain_uq31(x + 1) > qvr_slab_gain_uq31(x)) fail_msg("slab_gain_uq31 rises at %#x", x + 1);
    }
    test_rng r = {test_seed(32)};
    for (int n = 0; n < RANDOM_PAIRS; n++) {
        uint32_t x = rng_u32(&r);
        check_gain(n & 1 ? x : x % QVR_GAIN_X_MAX_UQ26, &max_err, &worst); /* half below 24 */
        check_gain(rng_u32_spread(&r), &max_err, &worst);
    }
    max_err = fmax(max_err, first_interval);
    printf("    slab_gain_uq31: max error %.1f LSB of 2^-31 at x = %#x (first interval %.1f; bound %g)\n",
           max_err, worst, first_interval, (double)QVR_GAIN_MAX_ERR_LSB);
    if (max_err > (double)QVR_GAIN_MAX_ERR_LSB || first_interval <= (double)QVR_GAIN_MAX_ERR_LSB - 1.0)
        fail_msg("slab_gain_uq31 error %.1f LSB (first interval %.1f): QVR_GAIN_MAX_ERR_LSB = %g is not its ceiling",
                 max_err, first_interval, (double)QVR_GAIN_MAX_ERR_LSB);
}
/* qvr_shift_sat_i64 and qvr_signed_muldiv_i64 (the splatter's set-up scaling) against 128-bit
 * arithmetic on edge and random inputs, native and MUL64=0 builds alike. */
#ifdef QVR_TEST_HAVE_M0_CORE
int64_t m0_qvr_shift_sat_i64(int64_t v, int s);
int64_t m0_qvr_signed_muldiv_i64(int64_t a, uint64_t b, uint64_t c);
#endif
static int64_t want_shift(int64_t v, int s)
{
    __int128 m = v < 0 ? -(__int128)v : (__int128)v, r;
    if (s >= 0) r = s >= 64 ? (m ? (__int128)INT64_MAX : 0) : m << s;
    else r = -s >= 64 ? 0 : m >> -s;
    if (r > INT64_MAX) r = INT64_MAX;
    return v < 0 ? -(int64_t)r : (int64_t)r;
}
static void test_signed_scaling(void **state)
{
    (void)state;
    test_rng r = {test_seed(31)};
    const int64_t edge[] = {0, 1, -1, 2, -3, INT64_MAX, -INT64_MAX, (int64_t)1 << 62, -((int64_t)1 << 62), 12345678901LL};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (int sh = -70; sh <= 70; sh++) {
            int64_t got = qvr_shift_sat_i64(edge[i], sh);
            if (got != want_shift(edge[i], sh)) fail_msg("shift_sat(%lld, %d) = %lld", (long long)edge[i], sh, (long long)got);
            M0_SAME(got, m0_qvr_shift_sat_i64(edge[i], sh), "shift_sat", edge[i]);
        }
    for (int k = 0; k < 400000; k++) {
        int64_t v = (int64_t)(rng_u64(&r) >> (rng_u32(&r) % 63 + 1));
        if (rng_u32(&r) & 1) v = -v;
        int sh = (int)(rng_u32(&r) % 129) - 64;
        int64_t got = qvr_shift_sat_i64(v, sh);
        if (got != want_shift(v, sh)) fail_msg("shift_sat(%lld, %d) = %lld", (long long)v, sh, (long long)got);
        M0_SAME(got, m0_qvr_shift_sat_i64(v, sh), "shift_sat", v);
        uint64_t b = rng_u64(&r) >> (rng_u32(&r) % 64), c = rng_u64(&r) >> (rng_u32(&r) % 64);
        if (c == 0) c = 1;
        unsigned __int128 m = (unsigned __int128)(uint64_t)(v < 0 ? -v : v) * b / c;
        int64_t w = m > (unsigned __int128)INT64_MAX ? INT64_MAX : (int64_t)m;
        if (v < 0) w = -w;
        int64_t gm = qvr_signed_muldiv_i64(v, b, c);
        if (gm != w) fail_msg("signed_muldiv(%lld, %llu, %llu) = %lld, want %lld", (long long)v,
                              (unsigned long long)b, (unsigned long long)c, (long long)gm, (long long)w);
        M0_SAME(gm, m0_qvr_signed_muldiv_i64(v, b, c), "signed_muldiv", v);
    }
}

#if QVR_ENABLE_SHADE
/* ---- shading: qvr_normalize3_q30 and qvr_pow_uq31 against long double ----------------------
 * long double (64-bit x87 or 113-bit quad mantissa) squares components below 2^62 and sums them
 * with a relative error of 2^-63, and powl/sqrtl are within an ulp of that: the references'
 * own error is below 1e-9 LSB of every figure checked here. */
#ifdef QVR_TEST_HAVE_M0_CORE
uint64_t m0_qvr_normalize3_q30(const int64_t v[3], int32_t n_q30[3]);
uint32_t m0_qvr_pow_uq31(uint32_t x, int32_t n_q16);
#endif

typedef struct {
    double comp;       /* worst component error, LSB of 2^-30 */
    double comp_small; /* the same for inputs below 2^31 (scaled exactly) */
    double mag;        /* worst relative magnitude error beyond the final rounding, units of 2^-32 */
    int64_t worst[3];
} norm_stats;

static void check_normalize(int64_t x, int64_t y, int64_t z, norm_stats *st)
{
    const int64_t v[3] = {x, y, z};
    int32_t n[3] = {0x11111111, 0x11111111, 0x11111111};
    const uint64_t m = qvr_normalize3_q30(v, n);
#ifdef QVR_TEST_HAVE_M0_CORE
    int32_t n0[3] = {0, 0, 0};
    const uint64_t m0 = m0_qvr_normalize3_q30(v, n0);
    if (m0 != m || memcmp(n, n0, sizeof n))
        fail_msg("normalize3(%lld, %lld, %lld): native and MUL64=0 core builds differ", (long long)x,
                 (long long)y, (long long)z);
#endif
    const long double len = sqrtl((long double)x * x + (long double)y * y + (long double)z * z);
    const bool small = qvr__abs64(x) < (1ll << 31) && qvr__abs64(y) < (1ll << 31) && qvr__abs64(z) < (1ll << 31);
    for (int a = 0; a < 3; a++) {
        /* documented: |n_a| <= 2^30, 0 where v_a = 0, otherwise v_a's sign or 0 (a component
         * below 2^-31 of |v| rounds to 0) */
        if (n[a] > (1 << 30) || n[a] < -(1 << 30) || (v[a] == 0 && n[a] != 0) || (v[a] < 0 && n[a] > 0) ||
            (v[a] > 0 && n[a] < 0))
            fail_msg("normalize3(%lld, %lld, %lld)[%d] = %d: outside [-2^30, 2^30] or wrong sign",
                     (long long)x, (long long)y, (long long)z, a, n[a]);
        const double e = (double)fabsl((long double)n[a] - ldexpl((long double)v[a] / len, 30));
        if (e > st->comp) {
            st->comp = e;
            st->worst[0] = x, st->worst[1] = y, st->worst[2] = z;
        }
        if (small && e > st->comp_small) st->comp_small = e;
    }
    const double me = (double)((fabsl((long double)m - len) - 0.5L) / len * 4294967296.0L);
    if (me > st->mag) st->mag = me;
}

static int64_t rng_sign(test_rng *r, int64_t v) { return rng_u32(r) & 1 ? -v : v; }

/* A component with a random number of significant bits, 0..max_bits. */
static int64_t rng_comp(test_rng *r, int max_bits)
{
    const unsigned bits = (unsigned)(rng_u64(r) % (uint64_t)(max_bits + 1));
    return rng_sign(r, bits ? (int64_t)(rng_u64(r) >> (64 - bits)) : 0);
}

static void test_normalize3(void **state)
{
    (void)state;
    norm_stats st = {0, 0, 0, {0, 0, 0}};
    /* zero: documented as n = 0 and length 0 */
    {
        const int64_t v[3] = {0, 0, 0};
        int32_t n[3] = {7, 7, 7};
        assert_int_equal(qvr_normalize3_q30(v, n), 0);
        assert_int_equal(n[0], 0);
        assert_int_equal(n[1], 0);
        assert_int_equal(n[2], 0);
    }
    /* axis-aligned, both signs, every axis, lengths from 1 to the 2^46 limit: exactly +-2^30 on
     * the axis (the camera's axis-aligned views and flat faces need exact normals; the error
     * bound alone allows 2^30 - 1), and the exact length below 2^29, where the documented bound
     * 0.5 + QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32 2^-32 |v| (< 1 there) leaves no other integer */
    const int64_t lens[] = {1, 2, 3, 5, 255, 256, 65535, 65536, 0x7FFFFFFF, 0x80000000ll, 0xFFFFFFFFll,
                            0x100000000ll, 0x123456789ABll, (1ll << 45) + 1, (1ll << 46) - 1};
    for (size_t i = 0; i < sizeof lens / sizeof lens[0]; i++)
        for (int axis = 0; axis < 3; axis++)
            for (int sg = -1; sg <= 1; sg += 2) {
                int64_t v[3] = {0, 0, 0};
                int32_t n[3];
                v[axis] = sg * lens[i];
                const uint64_t m = qvr_normalize3_q30(v, n);
                for (int a = 0; a < 3; a++)
                    if (n[a] != (a == axis ? sg * (1 << 30) : 0))
                        fail_msg("normalize3 of %lld on axis %d: n[%d] = %d", (long long)v[axis], axis, a, n[a]);
                if (lens[i] < (1ll << 29) && m != (uint64_t)lens[i])
                    fail_msg("normalize3 of %lld on axis %d: length %llu", (long long)v[axis], axis,
                             (unsigned long long)m);
                check_normalize(v[0], v[1], v[2], &st);
            }
    /* small integer vectors with exact lengths: (3,4,0) has length 5 and n = (0.6, 0.8, 0) */
    {
        const int64_t v[3] = {3, -4, 0};
        int32_t n[3];
        assert_int_equal(qvr_normalize3_q30(v, n), 5);
        assert_int_equal(n[0], 644245094);  /* round(0.6 2^30) */
        assert_int_equal(n[1], -858993459); /* -round(0.8 2^30) */
        assert_int_equal(n[2], 0);
        const int64_t w[3] = {2, -3, 6}; /* length 7 */
        assert_int_equal(qvr_normalize3_q30(w, n), 7);
    }
    /* tiny, diagonal, huge, huge next to tiny, and the 2^46 limit in every sign pattern; then
     * components up to 2^62 (the documented domain) */
    const int64_t big = (1ll << 46) - 1;
    const int64_t edge[][3] = {{1, 1, 1},         {1, -1, 0},       {0, 1, -1},          {1, 2, 3},
                               {big, 1, -1},      {big, big, 1},    {1, 0, big},         {big, big - 1, big - 2},
                               {0x7FFFFFFF, 0x7FFFFFFF, 0x7FFFFFFF}, {0x80000000ll, 1, 0}, {0xFFFFFFFFll, 0xFFFFFFFFll, 1},
                               {(1ll << 62) - 1, (1ll << 62) - 1, (1ll << 62) - 1}, {(1ll << 62) - 1, 1, 0},
                               {3037000499ll, 0, 0}, {3037000500ll, 1, 1}, {(1ll << 33) + 1, (1ll << 33) - 1, 1}};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (int sg = 0; sg < 8; sg++)
            check_normalize(sg & 1 ? -edge[i][0] : edge[i][0], sg & 2 ? -edge[i][1] : edge[i][1],
                            sg & 4 ? -edge[i][2] : edge[i][2], &st);
    {
        const int64_t v[3] = {(1ll << 62) - 1, (1ll << 62) - 1, (1ll << 62) - 1};
        int32_t n[3];
        const uint64_t m = qvr_normalize3_q30(v, n);
        assert_true(m > (uint64_t)INT64_MAX / 2 && m < (uint64_t)INT64_MAX); /* sqrt 3 2^62 fits 63 bits */
    }
    /* random: component widths drawn independently (0..46 bits), near-axis vectors (one large
     * component, two of at most its width), vectors at the 2^46 limit, vectors below 2^31 (the
     * exact scaling), and up to 2^62; with two invariances the method has by construction: a
     * mirrored vector gives the mirrored normal and a permuted one the permuted normal */
    test_rng r = {test_seed(40)};
    for (int k = 0; k < 300000; k++) {
        int64_t v[3];
        switch (k % 5) {
        case 0:
            for (int a = 0; a < 3; a++) v[a] = rng_comp(&r, 46);
            break;
        case 1: {
            const int w = (int)(rng_u32(&r) % 46) + 1;
            v[0] = rng_sign(&r, (int64_t)(rng_u64(&r) >> (64 - w)) | 1);
            v[1] = rng_comp(&r, w);
            v[2] = rng_comp(&r, w);
            break;
        }
        case 2:
            for (int a = 0; a < 3; a++) v[a] = rng_sign(&r, big - (int64_t)(rng_u32(&r) >> 8));
            break;
        case 3:
            for (int a = 0; a < 3; a++) v[a] = rng_comp(&r, 31);
            break;
        default:
            for (int a = 0; a < 3; a++) v[a] = rng_comp(&r, 62);
            break;
        }
        check_normalize(v[0], v[1], v[2], &st);
        if (k % 16 == 0) {
            int32_t n[3], nm[3], np[3];
            const int64_t mv[3] = {-v[0], -v[1], -v[2]}, pv[3] = {v[2], v[0], v[1]};
            const uint64_t m = qvr_normalize3_q30(v, n);
            if (qvr_normalize3_q30(mv, nm) != m || nm[0] != -n[0] || nm[1] != -n[1] || nm[2] != -n[2])
                fail_msg("normalize3(%lld, %lld, %lld): the mirrored vector's result is not mirrored",
                         (long long)v[0], (long long)v[1], (long long)v[2]);
            if (qvr_normalize3_q30(pv, np) != m || np[0] != n[2] || np[1] != n[0] || np[2] != n[1])
                fail_msg("normalize3(%lld, %lld, %lld): the permuted vector's result is not permuted",
                         (long long)v[0], (long long)v[1], (long long)v[2]);
        }
    }
    printf("    normalize3_q30: max error %.3f LSB of 2^-30 (%.3f below 2^31) at (%lld, %lld, %lld); "
           "length %.3f 2^-32 |v| beyond rounding (bounds %g, %g)\n",
           st.comp, st.comp_small, (long long)st.worst[0], (long long)st.worst[1], (long long)st.worst[2],
           st.mag, (double)QVR_NORMALIZE_MAX_ERR_LSB, (double)QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32);
    if (st.comp > (double)QVR_NORMALIZE_MAX_ERR_LSB)
        fail_msg("normalize3_q30 error %.3f LSB exceeds QVR_NORMALIZE_MAX_ERR_LSB = %g", st.comp,
                 (double)QVR_NORMALIZE_MAX_ERR_LSB);
    if (st.mag > (double)QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32)
        fail_msg("normalize3_q30 length error %.3f 2^-32 |v| exceeds QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32 = %g",
                 st.mag, (double)QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32);
}

typedef struct {
    double all, near1; /* worst errors, LSB of 2^-31; near1: x in [1 - 2^-8, 1) */
    uint32_t worst_x;
    int32_t worst_n;
} pow_stats;

static void check_pow(uint32_t x, int32_t n, pow_stats *st)
{
    const uint32_t got = qvr_pow_uq31(x, n);
#ifdef QVR_TEST_HAVE_M0_CORE
    if (got != m0_qvr_pow_uq31(x, n))
        fail_msg("pow_uq31(%#x, %d): native and MUL64=0 core builds differ", x, n);
#endif
    if (got > QVR_UQ31_ONE) fail_msg("pow_uq31(%#x, %d) = %#x above 1.0", x, n, got);
    const long double want = powl((long double)x / 2147483648.0L, (long double)n / 65536.0L) * 2147483648.0L;
    const double e = (double)fabsl((long double)got - want);
    if (e > st->all) st->all = e, st->worst_x = x, st->worst_n = n;
    if (x >= QVR_UQ31_ONE - (QVR_UQ31_ONE >> 8) && e > st->near1) st->near1 = e;
}

static void test_pow_uq31(void **state)
{
    (void)state;
    pow_stats st = {0, 0, 0, 0};
    const int32_t n_edge[] = {65536, 65537, 98304, 131072, 10 << 16, (64 << 16) + 1, (128 << 16) - 1, 128 << 16};
    const size_t n_ne = sizeof n_edge / sizeof n_edge[0];
    /* documented exact values: 0 -> 0, 1.0 -> 1.0 for every n; x above 1.0 is 1.0 */
    for (size_t j = 0; j < n_ne; j++) {
        assert_int_equal(qvr_pow_uq31(0, n_edge[j]), 0);
        assert_int_equal(qvr_pow_uq31(QVR_UQ31_ONE, n_edge[j]), QVR_UQ31_ONE);
        assert_int_equal(qvr_pow_uq31(QVR_UQ31_ONE + 1, n_edge[j]), QVR_UQ31_ONE);
        assert_int_equal(qvr_pow_uq31(UINT32_MAX, n_edge[j]), QVR_UQ31_ONE);
    }
    /* n outside [1, 128] is clamped (documented) */
    const uint32_t xs[] = {1, 0x12345678u, 0x40000000u, 0x7FFFFFFFu, 0x7FF00000u};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        assert_int_equal(qvr_pow_uq31(xs[i], 0), qvr_pow_uq31(xs[i], 65536));
        assert_int_equal(qvr_pow_uq31(xs[i], -65536), qvr_pow_uq31(xs[i], 65536));
        assert_int_equal(qvr_pow_uq31(xs[i], INT32_MIN), qvr_pow_uq31(xs[i], 65536));
        assert_int_equal(qvr_pow_uq31(xs[i], 65535), qvr_pow_uq31(xs[i], 65536));
        assert_int_equal(qvr_pow_uq31(xs[i], (128 << 16) + 1), qvr_pow_uq31(xs[i], 128 << 16));
        assert_int_equal(qvr_pow_uq31(xs[i], INT32_MAX), qvr_pow_uq31(xs[i], 128 << 16));
    }
    /* near 1.0, where the highlight is: the last 2^16 inputs exhaustively for n = 1, 1 + 2^-16,
     * 10 and 128; then every 2^8-th input of the rest of the series-only interval [1 - 2^-8, 1) */
    const int32_t n_near[] = {65536, 65537, 10 << 16, 128 << 16};
    for (size_t j = 0; j < 4; j++) {
        for (uint32_t d = 1; d <= 65536; d++) check_pow(QVR_UQ31_ONE - d, n_near[j], &st);
        for (uint32_t d = 65536; d <= (QVR_UQ31_ONE >> 8) + 256; d += 256) check_pow(QVR_UQ31_ONE - d, n_near[j], &st);
    }
    /* near 0: tiny x, where x^1 is a few LSB and x^128 underflows to 0 */
    for (uint32_t x = 1; x <= 4096; x++) {
        check_pow(x, 65536, &st);
        check_pow(x, 2 << 16, &st);
        check_pow(x, 128 << 16, &st);
    }
    /* every reciprocal-table interval edge (M = 1/2 + i/256) at every binary exponent, +-2 LSB */
    for (uint32_t i = 0; i <= QVR_LOG_RECIP_N; i++)
        for (int e = 0; e <= 30; e++) {
            const uint64_t m = ((uint64_t)QVR_UQ31_ONE + ((uint64_t)i << 24)) >> (e + 1);
            for (int64_t dx = -2; dx <= 2; dx++) {
                const int64_t x = (int64_t)m + dx;
                if (x <= 0 || x > (int64_t)QVR_UQ31_ONE) continue;
                for (size_t j = 0; j < n_ne; j++) check_pow((uint32_t)x, n_edge[j], &st);
            }
        }
    /* random: x uniform in [0, 1], with a random number of significant bits, or 1.0 minus such
     * a value; n uniform in [1, 128], or one of the edges */
    test_rng r = {test_seed(41)};
    for (int k = 0; k < 300000; k++) {
        uint32_t x;
        switch (k % 3) {
        case 0: x = (uint32_t)(rng_u64(&r) % ((uint64_t)QVR_UQ31_ONE + 1)); break;
        case 1: x = rng_u32_spread(&r) >> 1; break;
        default: x = QVR_UQ31_ONE - (rng_u32_spread(&r) >> 1); break;
        }
        const int32_t n = k % 4 == 0 ? n_edge[rng_u32(&r) % n_ne]
                                     : (int32_t)(65536u + rng_u32(&r) % (127u * 65536u + 1u));
        check_pow(x, n, &st);
    }
    printf("    pow_uq31: max error %.3f LSB of 2^-31 at x = %#x, n = %d/65536 (%.3f in [1 - 2^-8, 1); "
           "bound %g)\n", st.all, st.worst_x, st.worst_n, st.near1, (double)QVR_POW_MAX_ERR_LSB);
    if (st.all > (double)QVR_POW_MAX_ERR_LSB)
        fail_msg("pow_uq31 error %.3f LSB at x = %#x, n = %d exceeds QVR_POW_MAX_ERR_LSB = %g", st.all,
                 st.worst_x, st.worst_n, (double)QVR_POW_MAX_ERR_LSB);
}

/* The shading tables against their formulas in long double (generated by tools/gen_tables.c;
 * test-tables checks the file against the generator byte for byte, this checks the generator). */
static void test_shade_tables(void **state)
{
    (void)state;
    for (int j = 0; j <= QVR_RSQRT_TABLE_N; j++) {
        const long double x = j <= QVR_RSQRT_TABLE_N / 2 ? 1.0L + 2.0L * j / QVR_RSQRT_TABLE_N
                                                           : 2.0L + 4.0L * (j - QVR_RSQRT_TABLE_N / 2) / QVR_RSQRT_TABLE_N;
        const long double want = 2147483648.0L / sqrtl(x);
        if (fabsl((long double)qvr_rsqrt_table[j] - want) > 0.5L + 1e-9L)
            fail_msg("rsqrt table[%d] = %#x, want %.3Lf", j, qvr_rsqrt_table[j], want);
        if (j && qvr_rsqrt_table[j] >= qvr_rsqrt_table[j - 1]) fail_msg("rsqrt table not falling at %d", j);
    }
    assert_int_equal(qvr_rsqrt_table[0], QVR_UQ31_ONE);
    assert_int_equal(qvr_rsqrt_table[QVR_RSQRT_TABLE_N], QVR_UQ31_ONE >> 1);
    /* the reciprocals: the rounded 1/centre, the last exactly 1.0; ln r_i at 2^-58 (long double's
     * logl is within 2^-63 of 1.0 here, 2^-5 of the 2^-58 LSB) */
    for (int i = 0; i < QVR_LOG_RECIP_N; i++) {
        const long double c = 0.5L + (i + 0.5L) / (2.0L * QVR_LOG_RECIP_N);
        const uint32_t want_r = i == QVR_LOG_RECIP_N - 1 ? QVR_UQ31_ONE : (uint32_t)floorl(2147483648.0L / c + 0.5L);
        if (qvr_log_recip_table[i] != want_r) fail_msg("log recip table[%d] = %#x, want %#x", i, qvr_log_recip_table[i], want_r);
        const long double ln = ldexpl(logl(ldexpl((long double)qvr_log_recip_table[i], -31)), 58);
        if (fabsl((long double)qvr_log_recip_ln_table[i] - ln) > 0.5L + 1.0L / 32)
            fail_msg("log recip ln table[%d] = %#llx, want %.3Lf", i, (unsigned long long)qvr_log_recip_ln_table[i], ln);
        /* every M of the interval gives |M r_i - 1| <= 2^-8 (the series' and y39's range) */
        const long double lo = 0.5L + (long double)i / (2 * QVR_LOG_RECIP_N), r_i = ldexpl((long double)qvr_log_recip_table[i], -31);
        assert_true(fabsl(lo * r_i - 1.0L) <= 1.0L / 256 && fabsl((lo + 1.0L / (2 * QVR_LOG_RECIP_N)) * r_i - 1.0L) <= 1.0L / 256);
    }
    assert_int_equal(qvr_log_recip_ln_table[QVR_LOG_RECIP_N - 1], 0);
    assert_true(fabsl((long double)qvr_ln2_uq58 - ldexpl(logl(2.0L), 58)) <= 0.5L + 1.0L / 32);
}
#endif /* QVR_ENABLE_SHADE */
#endif /* QVR_TEST_HAVE_CORE */

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_umul64_exact),
        cmocka_unit_test(test_smul64_exact),
        cmocka_unit_test(test_mul_q16),
        cmocka_unit_test(test_mul_q30),
        cmocka_unit_test(test_mul_uq31),
        cmocka_unit_test(test_mul_uq31_uq15),
        cmocka_unit_test(test_saturating_add),
        cmocka_unit_test(test_q16_conversions),
        cmocka_unit_test(test_q16_round_int32_min),
#ifdef QVR_TEST_HAVE_CORE
        cmocka_unit_test(test_exp_neg_uq26),
        cmocka_unit_test(test_neglog_uq16),
        cmocka_unit_test(test_sincos),
        cmocka_unit_test(test_isqrt64),
        cmocka_unit_test(test_udiv64),
        cmocka_unit_test(test_mulhi_u64),
        cmocka_unit_test(test_divisor),
        cmocka_unit_test(test_lerp_u32),
        cmocka_unit_test(test_mul_count_and_shr),
        cmocka_unit_test(test_bitlen_len_alpha),
        cmocka_unit_test(test_splat_tables),
        cmocka_unit_test(test_footprint_shape),
        cmocka_unit_test(test_slab_gain),
        cmocka_unit_test(test_signed_scaling),
#if QVR_ENABLE_SHADE
        cmocka_unit_test(test_normalize3),
        cmocka_unit_test(test_pow_uq31),
        cmocka_unit_test(test_shade_tables),
#endif
#endif
    };
#ifndef QVR_TEST_HAVE_CORE
    printf("test_fixed: core sources not present yet: only the inline primitives are tested\n");
#endif
    return cmocka_run_group_tests_name("test_fixed", tests, NULL, NULL);
}
#endif /* QVR_TEST_M0_SHIM */
