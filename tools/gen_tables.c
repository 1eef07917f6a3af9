/*
 * gen_tables.c - generates src/qvr_tables.c, the core's constant tables, on standard output.
 *   cc -O2 -o build/gen_tables tools/gen_tables.c -lm && build/gen_tables > src/qvr_tables.c
 * tests/test_fixed.c checks that the committed file equals this program's output byte for byte,
 * and measures each function's error against double.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>

/* The shading log table's entries are rounded at 2^-58 from logl(): a long double of at least
 * 64 mantissa bits (x86-64's x87 format, or aarch64's quad) makes them the correctly rounded
 * values on every host that builds this program; a double alone would not. */
#if LDBL_MANT_DIG < 64
#error "gen_tables needs a long double of at least 64 mantissa bits (the shading log table)"
#endif

#define EXP_KNOTS_PER_UNIT 32
#define EXP_X_MAX 24
#define LN_INTERVALS 256
#define SIN_INTERVALS 256
#define SPLAT_LOG2 8                          /* QVR_SPLAT_TABLE_LOG2 */
#define SPLAT_N (1 << SPLAT_LOG2)              /* QVR_SPLAT_TABLE_N: intervals of q = d^2/R^2 */
#define GAIN_KNOTS_LOG2 5                      /* QVR_GAIN_KNOTS_LOG2 */
#define GAIN_X_MAX 24
#define GAIN_N (GAIN_X_MAX << GAIN_KNOTS_LOG2)  /* QVR_GAIN_TABLE_N */
#define RSQRT_LOG2 8                           /* QVR_RSQRT_TABLE_LOG2 */
#define RSQRT_N (1 << RSQRT_LOG2)              /* QVR_RSQRT_TABLE_N: intervals over [1, 4) */
#define LOGR_LOG2 7                            /* QVR_LOG_RECIP_LOG2 */
#define LOGR_N (1 << LOGR_LOG2)                /* QVR_LOG_RECIP_N: intervals over [1/2, 1) */

/* The knots of the reciprocal square root table: N/2 intervals of 2/N over [1, 2), then N/2 of
 * 4/N over [2, 4) (the same relative step, so both octaves interpolate equally well). */
static double rsqrt_knot(int j)
{
    return j <= RSQRT_N / 2 ? 1.0 + 2.0 * j / RSQRT_N : 2.0 + 4.0 * (j - RSQRT_N / 2) / RSQRT_N;
}

/* ---- splatting: footprint shapes (R = 1, q = d^2 in [0, 1]) and the slab gain ---- */

/* Gaussian, s = R/3: F(d)/F(0) = exp(-d^2/(2 s^2)) erf(L/(s sqrt 2)) / erf(R/(s sqrt 2)),
 * L = sqrt(R^2 - d^2); with R = 1: exp(-4.5 q) erf(3 sqrt((1 - q)/2)) / erf(3/sqrt 2). */
static double gauss_shape(double q)
{
    if (q >= 1.0) return 0.0;
    return exp(-4.5 * q) * erf(3.0 * sqrt((1.0 - q) / 2.0)) / erf(3.0 / sqrt(2.0));
}

/* Cone: F(d)/F(0) = [L - (d^2/R) ln((R + L)/d)] / R; with R = 1: L - q ln((1 + L)/sqrt q). */
static double cone_shape(double q)
{
    if (q <= 0.0) return 1.0;
    if (q >= 1.0) return 0.0;
    double l = sqrt(1.0 - q);
    return l - q * log((1.0 + l) / sqrt(q));
}

/* The core's qvr__footprint_shape (src/qvr_fixed.h), bit for bit: q in UQ8.24, result UQ1.15. */
static uint32_t shape_fx(const uint16_t *t, uint32_t q)
{
    if (q >= (1u << 24)) return 0;
    uint32_t i = q >> (24 - SPLAT_LOG2), r = (q >> (24 - SPLAT_LOG2 - 8)) & 255u;
    return (uint32_t)((int32_t)t[i] + ((((int32_t)t[i + 1] - (int32_t)t[i]) * (int32_t)r) >> 8));
}

/* The core's qvr_slab_gain_uq31 (src/qvr_fixed.c), bit for bit: x in UQ6.26, result UQ1.31. */
static uint32_t gain_fx(const uint32_t *t, uint32_t x)
{
    if (x >= ((uint32_t)GAIN_X_MAX << 26)) return (uint32_t)(((uint64_t)1 << 57) / x);
    uint32_t k = x >> (26 - GAIN_KNOTS_LOG2), f = x & ((1u << (26 - GAIN_KNOTS_LOG2)) - 1u);
    uint64_t p = (uint64_t)(t[k] - t[k + 1]) * f;
    return t[k] - (uint32_t)((p + (1u << (25 - GAIN_KNOTS_LOG2))) >> (26 - GAIN_KNOTS_LOG2));
}

static double gain(double x) { return x == 0.0 ? 1.0 : -expm1(-x) / x; }

typedef struct {
    double interp, interp_first, interp_second, interp_last; /* exact knots and fraction */
    double round;                             /* entry rounding */
    double fx, fx_first, fx_mid, fx_last;     /* qvr__footprint_shape, every UQ8.24 input */
    uint32_t fx_worst_q;
    double integral_table, integral_fx;       /* 2D integral of F over the disc */
} shape_stats;

static void make_shape(double (*f)(double), uint16_t *t, double peak, shape_stats *st)
{
    static double exact_knot[SPLAT_N + 1];
    for (int k = 0; k <= SPLAT_N; k++) {
        exact_knot[k] = ldexp(f((double)k / SPLAT_N), 15);
        t[k] = (uint16_t)floor(exact_knot[k] + 0.5);
        st->round = fmax(st->round, fabs(t[k] - exact_knot[k]));
    }
    /* Every UQ8.24 input below 1.0: 2^16 points per interval. The exact shape at each, against
     * (a) the straight line between the exact (unrounded) knots at the exact fraction, and (b)
     * the core's helper on the rounded table (8 fraction bits, floor). */
    const uint32_t per = 1u << (24 - SPLAT_LOG2);
    double sum_fx = 0;
    for (uint32_t q = 0; q < (1u << 24); q++) {
        uint32_t i = q / per;
        double u = (double)(q % per) / per;
        double want = ldexp(f(ldexp((double)q, -24)), 15);
        double lin = exact_knot[i] + (exact_knot[i + 1] - exact_knot[i]) * u;
        double e_lin = fabs(lin - want);
        uint32_t got = shape_fx(t, q);
        double e_fx = fabs((double)got - want);
        if (q % 256u == 0) sum_fx += got;
        st->interp = fmax(st->interp, e_lin);
        if (e_fx > st->fx) st->fx = e_fx, st->fx_worst_q = q;
        if (i == 0) st->interp_first = fmax(st->interp_first, e_lin), st->fx_first = fmax(st->fx_first, e_fx);
        if (i == 1) st->interp_second = fmax(st->interp_second, e_lin);
        if (i != 0 && i != SPLAT_N - 1) st->fx_mid = fmax(st->fx_mid, e_fx);
        if (i == SPLAT_N - 1) st->interp_last = fmax(st->interp_last, e_lin), st->fx_last = fmax(st->fx_last, e_fx);
    }
    /* Disc area element 2 pi d dd = pi dq: integral = F(0) pi int_0^1 shape(q) dq. The table's
     * piecewise-linear shape integrates exactly by the trapezoid rule; the helper is constant on
     * each 2^-16 step of q. */
    double trap = 0;
    for (int k = 0; k <= SPLAT_N; k++) trap += (k == 0 || k == SPLAT_N) ? t[k] / 2.0 : t[k];
    st->integral_table = peak * 3.14159265358979323846 * trap / SPLAT_N / 32768.0;
    st->integral_fx = peak * 3.14159265358979323846 * sum_fx / 65536.0 / 32768.0;
}

static void row_u16(const uint16_t *v, int n)
{
    for (int i = 0; i < n; i++)
        printf("%s%5u,%s", (i % 12) ? " " : "    ", (unsigned)v[i], (i % 12 == 11 || i == n - 1) ? "\n" : "");
}

static void row_u32(const uint32_t *v, int n)
{
    for (int i = 0; i < n; i++)
        printf("%s0x%08lXu,%s", (i % 6) ? " " : "    ", (unsigned long)v[i],
               (i % 6 == 5 || i == n - 1) ? "\n" : "");
}

static void row_i32(const int32_t *v, int n)
{
    for (int i = 0; i < n; i++)
        printf("%s%ld,%s", (i % 8) ? " " : "    ", (long)v[i], (i % 8 == 7 || i == n - 1) ? "\n" : "");
}

static void row_u64(const uint64_t *v, int n)
{
    for (int i = 0; i < n; i++)
        printf("%s0x%016llXull,%s", (i % 3) ? " " : "    ", (unsigned long long)v[i],
               (i % 3 == 2 || i == n - 1) ? "\n" : "");
}

/* ---- shading (QVR_ENABLE_SHADE): qvr_normalize3_q30 and qvr_pow_uq31 ---- */
static void emit_shade_tables(void)
{
    /* 1/sqrt(x) at the knots, UQ1.31. The linear interpolant's relative error is largest in the
     * first interval of each octave (where (x^-1/2)'' / x^-1/2 = 3/(4 x^2) is largest): measured
     * on a fine grid of every interval against the exact knots. */
    static uint32_t rs_t[RSQRT_N + 1];
    double rs_round = 0, rs_chord = 0;
    for (int j = 0; j <= RSQRT_N; j++) {
        double v = ldexp(1.0 / sqrt(rsqrt_knot(j)), 31);
        rs_t[j] = (uint32_t)floor(v + 0.5);
        rs_round = fmax(rs_round, fabs(rs_t[j] - v));
    }
    for (int j = 0; j < RSQRT_N; j++) {
        double a = rsqrt_knot(j), b = rsqrt_knot(j + 1);
        for (int q = 1; q < 1024; q++) {
            double x = a + (b - a) * q / 1024.0, y = 1.0 / sqrt(x);
            double lin = 1.0 / sqrt(a) + (1.0 / sqrt(b) - 1.0 / sqrt(a)) * q / 1024.0;
            rs_chord = fmax(rs_chord, fabs(lin - y) / y);
        }
    }
    const double newton = 1.5 * (rs_chord + ldexp(rs_round + 1.0, -30)) * (rs_chord + ldexp(rs_round + 1.0, -30));
    printf("\n#if QVR_ENABLE_SHADE\n");
    printf("/*\n * Shading (QVR_ENABLE_SHADE). Reciprocal square root 1/sqrt(x) over x in [1, 4), UQ1.31, at\n"
           " * %d + 1 knots: %d intervals of 2/%d over [1, 2), then %d of 4/%d over [2, 4):\n"
           " *   qvr_rsqrt_table[j] = round(2^31 / sqrt(x_j)), x_j = 1 + 2j/%d (j <= %d), 2 + 4(j - %d)/%d (j >= %d).\n"
           " * qvr_normalize3_q30 interpolates linearly (23 or 24 fraction bits, rounded) and takes one\n"
           " * Newton step y <- y (3 - x y^2)/2, which turns a relative error e into -(3/2) e^2 - e^3/2.\n"
           " * Entry rounding at most %.3f LSB of 2^-31; the chord's relative error at most %.3e\n"
           " * (2^%.2f; 3 h^2 / (32 x^2) at the first knot of each octave); after the Newton step\n"
           " * %.2e (2^%.1f) relative, %.3f LSB of a 2^30 component. Worst case of the whole\n"
           " * function, measured by tests/test_fixed.c: QVR_NORMALIZE_MAX_ERR_LSB (qvr_tables.h).\n */\n",
           RSQRT_N, RSQRT_N / 2, RSQRT_N, RSQRT_N / 2, RSQRT_N, RSQRT_N, RSQRT_N / 2, RSQRT_N / 2, RSQRT_N,
           RSQRT_N / 2, rs_round, rs_chord, log2(rs_chord), newton, log2(newton), ldexp(newton, 30));
    printf("const uint32_t qvr_rsqrt_table[QVR_RSQRT_TABLE_N + 1] = {\n");
    row_u32(rs_t, RSQRT_N + 1);
    printf("};\n\n");

    /* -ln x by reciprocals: M in [1/2, 1) falls in interval i = [1/2 + i/2N, 1/2 + (i+1)/2N);
     * r_i = 1/centre rounded to UQ1.31 (the last interval: exactly 1, so that inputs within
     * 2^-8 of 1.0 take the series alone and keep their relative precision); y = M r_i - 1 is
     * exact, and ln r_i is tabulated for the rounded r_i. */
    static uint32_t lr_t[LOGR_N];
    static uint64_t ll_t[LOGR_N];
    long double ll_round = 0, y_max = 0;
    for (int i = 0; i < LOGR_N; i++) {
        long double c = 0.5L + (i + 0.5L) / (2.0L * LOGR_N);
        lr_t[i] = i == LOGR_N - 1 ? 0x80000000u : (uint32_t)floorl(ldexpl(1.0L / c, 31) + 0.5L);
        long double r = ldexpl((long double)lr_t[i], -31);
        long double v = ldexpl(logl(r), 58);
        ll_t[i] = (uint64_t)floorl(v + 0.5L);
        ll_round = fmaxl(ll_round, fabsl((long double)ll_t[i] - v));
        long double lo = 0.5L + (long double)i / (2.0L * LOGR_N), hi = lo + 1.0L / (2.0L * LOGR_N);
        y_max = fmaxl(y_max, fmaxl(fabsl(lo * r - 1.0L), fabsl(hi * r - 1.0L)));
    }
    const uint64_t ln2_58 = (uint64_t)floorl(ldexpl(logl(2.0L), 58) + 0.5L);
    const double trunc5 = (double)(y_max * y_max * y_max * y_max * y_max) / 5.0;
    printf("/*\n * -ln x for qvr_pow_uq31, by reciprocals: x = M 2^-e with M in [1/2, 1), M in interval i of\n"
           " * %d (width 1/%d), r_i ~ 1/M and y = M r_i - 1 (exact in 64 bits); then\n"
           " *   -ln x = e ln 2 + ln r_i - ln(1 + y),  ln(1 + y) = y (1 - y/2 + y^2/3 - y^3/4).\n"
           " * qvr_log_recip_table[i] = r_i in UQ1.31 = round(2^31 / (1/2 + (i + 1/2)/%d)), except the\n"
           " * last: exactly 1.0 (2^31), so that every x in [1 - 2^-%d, 1) has e = 0 and ln r = 0 and keeps\n"
           " * its relative precision near 1 (where Blinn-Phong's highlight is).\n"
           " * qvr_log_recip_ln_table[i] = round(2^58 ln(r_i)) for the rounded r_i, UQ6.58 (entry rounding at\n"
           " * most %.3Lf LSB of 2^-58, computed in long double); |y| <= %.6Lf (2^%.4f), so the series'\n"
           " * truncation |y|^5/5 is below %.2e (2^%.1f). qvr_ln2_uq58 = round(2^58 ln 2).\n"
           " * Worst case of qvr_pow_uq31, measured by tests/test_fixed.c: QVR_POW_MAX_ERR_LSB (qvr_tables.h).\n */\n",
           LOGR_N, 2 * LOGR_N, 2 * LOGR_N, LOGR_LOG2 + 1, ll_round, y_max, log2((double)y_max), trunc5,
           log2(trunc5));
    printf("const uint32_t qvr_log_recip_table[QVR_LOG_RECIP_N] = {\n");
    row_u32(lr_t, LOGR_N);
    printf("};\n");
    printf("const uint64_t qvr_log_recip_ln_table[QVR_LOG_RECIP_N] = {\n");
    row_u64(ll_t, LOGR_N);
    printf("};\n");
    printf("const uint64_t qvr_ln2_uq58 = 0x%016llXull;\n", (unsigned long long)ln2_58);
    printf("#endif /* QVR_ENABLE_SHADE */\n");
}

int main(void)
{
    const double pi = 3.14159265358979323846;
    enum { EXP_N = EXP_KNOTS_PER_UNIT * EXP_X_MAX };
    static uint32_t exp_t[EXP_N + 1], ln_t[LN_INTERVALS + 1];
    static int32_t sin_t[SIN_INTERVALS + 1];
    double exp_round = 0, ln_round = 0, sin_round = 0;

    for (int k = 0; k <= EXP_N; k++) {
        double v = ldexp(exp(-(double)k / EXP_KNOTS_PER_UNIT), 31);
        exp_t[k] = (uint32_t)floor(v + 0.5);
        exp_round = fmax(exp_round, fabs(exp_t[k] - v));
    }
    for (int i = 0; i <= LN_INTERVALS; i++) {
        double v = ldexp(log(1.0 + (double)i / LN_INTERVALS), 32);
        ln_t[i] = (uint32_t)floor(v + 0.5);
        ln_round = fmax(ln_round, fabs(ln_t[i] - v));
    }
    for (int i = 0; i <= SIN_INTERVALS; i++) {
        double v = ldexp(sin(pi / 2 * i / SIN_INTERVALS), 30);
        sin_t[i] = (int32_t)floor(v + 0.5);
        sin_round = fmax(sin_round, fabs(sin_t[i] - v));
    }
    /* One table step of the sine, 90/256 degrees = 23040 Q16.16 LSB, in radians Q2.46 per LSB. */
    double rad_per_lsb = pi / 180.0 / 65536.0;
    uint64_t k46 = (uint64_t)floor(ldexp(rad_per_lsb, 46) + 0.5);

    printf("/*\n * qvr_tables.c - constant tables of the qvr core.\n"
           " * GENERATED by tools/gen_tables.c; do not edit. Regenerate with `make tables`.\n"
           " * tests/test_fixed.c checks this file against the generator.\n */\n"
           "#include \"qvr_tables.h\"\n\n");

    printf("/*\n * exp(-x) at the knots x = k/%d, k = 0..%d (N+1 entries), UQ1.31:\n"
           " *   qvr_exp_table[k] = round(2^31 * exp(-k/%d)).\n"
           " * qvr_exp_neg_uq26 multiplies the knot below x by a degree-4 Taylor polynomial of\n"
           " * exp(-r), r = x - knot < 1/%d: truncation error r^5/120 < 2^-39; entry rounding at most\n"
           " * %.3f LSB (of 2^-31); each truncating product adds at most 1 LSB. Worst case of the\n"
           " * whole function, measured by tests/test_fixed.c: QVR_EXP_MAX_ERR_LSB (qvr_tables.h).\n */\n",
           EXP_KNOTS_PER_UNIT, EXP_N, EXP_KNOTS_PER_UNIT, EXP_KNOTS_PER_UNIT, exp_round);
    printf("const uint32_t qvr_exp_table[QVR_EXP_TABLE_N + 1] = {\n");
    row_u32(exp_t, EXP_N + 1);
    printf("};\n\n");

    printf("/*\n * ln(1 + i/%d), i = 0..%d (N+1 entries), UQ0.32:\n"
           " *   qvr_ln_table[i] = round(2^32 * ln(1 + i/%d)).\n"
           " * qvr_neglog_uq16 adds ln(m / knot) from a cubic series in y = m/knot - 1 < 2^-8\n"
           " * (truncation y^4/4 < 2^-34); entry rounding at most %.3f LSB of 2^-32.\n */\n",
           LN_INTERVALS, LN_INTERVALS, LN_INTERVALS, ln_round);
    printf("const uint32_t qvr_ln_table[QVR_LN_TABLE_N + 1] = {\n");
    row_u32(ln_t, LN_INTERVALS + 1);
    printf("};\n\n");

    printf("/*\n * sin(i * 90/%d degrees), i = 0..%d (N+1 entries, a quarter wave), Q2.30:\n"
           " *   qvr_sin_table[i] = round(2^30 * sin(pi/2 * i/%d)).\n"
           " * qvr_sincos_deg_q16 rotates from the knot below by d < 90/%d degrees with\n"
           " * sin d ~ d - d^3/6, cos d ~ 1 - d^2/2 (truncation < 2^-33); entry rounding at most\n"
           " * %.3f LSB of 2^-30.\n */\n",
           SIN_INTERVALS, SIN_INTERVALS, SIN_INTERVALS, SIN_INTERVALS, sin_round);
    printf("const int32_t qvr_sin_table[QVR_SIN_TABLE_N + 1] = {\n");
    row_i32(sin_t, SIN_INTERVALS + 1);
    printf("};\n\n");

    printf("/* Radians per Q16.16 degree LSB in Q2.46: round(2^46 * pi / (180 * 65536)). */\n"
           "const uint32_t qvr_rad_per_deg_lsb_q46 = %lluu;\n",
           (unsigned long long)k46);

    /* ---- splatting ---- */
    static uint16_t gauss_t[SPLAT_N + 1], cone_t[SPLAT_N + 1];
    static shape_stats gs, cs;
    /* Gaussian with s = R/3 truncated at R = 3 s: the untruncated mass inside radius 3 s is
     * P = erf(3/sqrt 2) - 3 sqrt(2/pi) exp(-9/2) (chi distribution, 3 degrees of freedom), so
     * C = 1 / ((2 pi)^(3/2) s^3 P) and F(0) = C s sqrt(2 pi) erf(3/sqrt 2) = erf(3/sqrt 2) / (2 pi s^2 P). */
    const double erf3 = erf(3.0 / sqrt(2.0));
    const double p_in = erf3 - 3.0 * sqrt(2.0 / pi) * exp(-4.5);
    const double s1 = 1.0 / 3.0;
    const double gauss_f0 = erf3 / (2.0 * pi * s1 * s1 * p_in);
    const double cone_f0 = 3.0 / pi; /* C R with C = 3/(pi R^3), R = 1 */
    uint32_t gauss_peak = (uint32_t)floor(ldexp(gauss_f0, 24) + 0.5);
    uint32_t cone_peak = (uint32_t)floor(ldexp(cone_f0, 24) + 0.5);
    make_shape(gauss_shape, gauss_t, ldexp((double)gauss_peak, -24), &gs);
    make_shape(cone_shape, cone_t, ldexp((double)cone_peak, -24), &cs);

    printf("\n/*\n"
           " * Splatting footprints (issue 11). A kernel h(r), isotropic in index space with radius R,\n"
           " * integrated along a line at distance d from its centre: F(d) = 2 int_0^L h(sqrt(d^2 + t^2)) dt,\n"
           " * L = sqrt(R^2 - d^2). Tabulated by q = d^2/R^2 at q_k = k/%d, k = 0..%d (N+1 entries), as\n"
           " * the shape F(d)/F(0) in UQ1.15: entry k = round(32768 F(d_k)/F(0)); entry 0 = 32768, entry N = 0.\n"
           " * qvr__footprint_shape (qvr_fixed.h) interpolates linearly in q with 8 fraction bits (floor).\n"
           " * Errors in LSB of 2^-15, against the double formula: \"interpolation\" is the straight line\n"
           " * between the exact knots at the exact fraction, measured at all 2^24 UQ8.24 inputs below 1\n"
           " * (2^16 per interval); \"helper\" is qvr__footprint_shape on this table at the same inputs\n"
           " * (interpolation + entry rounding + 8-bit fraction + floor), the figure in qvr_tables.h.\n"
           " * The 2D integral of F over the disc (= the kernel's 3D integral, 1) is computed from the\n"
           " * table with the peak below: pi F(0) int_0^1 shape(q) dq (the disc's area element is pi dq).\n"
           " */\n\n", SPLAT_N, SPLAT_N);

    printf("/*\n * Gaussian: h(r) = C exp(-r^2 / (2 s^2)) for r < R, 0 beyond, s = R/3;\n"
           " *   F(d) = C exp(-d^2/(2 s^2)) s sqrt(2 pi) erf(L / (s sqrt 2)),\n"
           " *   shape(q) = exp(-4.5 q) erf(3 sqrt((1 - q)/2)) / erf(3/sqrt 2).\n"
           " * Truncation: the kernel at R is exp(-4.5) = %.2f%% of its peak; the untruncated Gaussian\n"
           " * has %.2f%% of its mass outside R, which C gives back: C = 1 / ((2 pi)^(3/2) s^3 P),\n"
           " * P = erf(3/sqrt 2) - 3 sqrt(2/pi) exp(-4.5) = %.6f. The kernel's step at R makes the\n"
           " * footprint fall like %.4f sqrt(1 - q) at the rim (infinite slope in q at q = 1).\n"
           " * Errors (LSB of 2^-15): interpolation %.3f worst (last interval %.3f, the rim's square\n"
           " * root; first %.3f); entry rounding %.3f; helper %.3f worst (at q = %#x UQ8.24; last\n"
           " * interval %.3f, first %.3f, the others at most %.3f): QVR_SPLAT_GAUSS_MAX_ERR_LSB.\n"
           " * 2D integral over the disc: table %.7f (error %+.2e), helper %.7f (error %+.2e).\n */\n",
           100.0 * exp(-4.5), 100.0 * (1.0 - p_in), p_in,
           exp(-4.5) * 2.0 / sqrt(pi) * 3.0 / sqrt(2.0) / erf3,
           gs.interp, gs.interp_last, gs.interp_first, gs.round, gs.fx, gs.fx_worst_q, gs.fx_last,
           gs.fx_first, gs.fx_mid, gs.integral_table, gs.integral_table - 1.0, gs.integral_fx, gs.integral_fx - 1.0);
    printf("const uint16_t qvr_splat_gauss_table[QVR_SPLAT_TABLE_N + 1] = {\n");
    row_u16(gauss_t, SPLAT_N + 1);
    printf("};\n\n");

    printf("/*\n * Cone (tent): h(r) = C (1 - r/R) for r < R, C = 3/(pi R^3);\n"
           " *   F(d) = C [L - (d^2/R) ln((R + L)/d)] (F(0) = C R),\n"
           " *   shape(q) = sqrt(1 - q) - q ln((1 + sqrt(1 - q))/sqrt q)\n"
           " *            = sqrt(1 - q) - q ln(1 + sqrt(1 - q)) + (q/2) ln q.\n"
           " * No truncation (the kernel is 0 at R). The (q/2) ln q term has an infinite slope at\n"
           " * q = 0 (and curvature 1/(2q)): the chord of the first interval [0, 1/%d] lies above it\n"
           " * by up to h/(2e) = %.2f LSB (h = 1/%d, at q = h/e), which no finer fraction removes;\n"
           " * the second interval's chord is off by %.2f. At the rim the shape falls like\n"
           " * (2/3)(1 - q)^(3/2) (finite slope).\n"
           " * Errors (LSB of 2^-15): interpolation %.3f worst (first interval %.3f, last %.3f);\n"
           " * entry rounding %.3f; helper %.3f worst (at q = %#x UQ8.24; first interval %.3f, last\n"
           " * %.3f, the others at most %.3f): QVR_SPLAT_CONE_MAX_ERR_LSB.\n"
           " * 2D integral over the disc: table %.7f (error %+.2e), helper %.7f (error %+.2e).\n */\n",
           SPLAT_N, ldexp(1.0 / (2.0 * exp(1.0) * SPLAT_N), 15), SPLAT_N, cs.interp_second,
           cs.interp, cs.interp_first, cs.interp_last, cs.round, cs.fx, cs.fx_worst_q, cs.fx_first,
           cs.fx_last, cs.fx_mid, cs.integral_table, cs.integral_table - 1.0, cs.integral_fx, cs.integral_fx - 1.0);
    printf("const uint16_t qvr_splat_cone_table[QVR_SPLAT_TABLE_N + 1] = {\n");
    row_u16(cone_t, SPLAT_N + 1);
    printf("};\n\n");

    printf("/*\n * Footprint peaks F(0) for R = 1 in UQ8.24, [0] Gaussian, [1] cone: round(2^24 F(0));\n"
           " * the core divides by R^2 (F(0) scales as 1/R^2). Gaussian erf(3/sqrt 2) / (2 pi s^2 P)\n"
           " * = %.9f, cone 3/pi = %.9f; rounding at most 0.5 LSB of 2^-24.\n */\n",
           gauss_f0, cone_f0);
    printf("const uint32_t qvr_splat_peak_q24[2] = {%lluu, %lluu};\n", (unsigned long long)gauss_peak,
           (unsigned long long)cone_peak);

    /* ---- slab gain g(x) = (1 - exp(-x))/x ---- */
    static uint32_t gain_t[GAIN_N + 1];
    double gain_round = 0, gain_interp = 0, gain_fx_err = 0, gain_tail = 0;
    uint32_t gain_worst = 0;
    for (int k = 0; k <= GAIN_N; k++) {
        double v = ldexp(gain((double)k / (1 << GAIN_KNOTS_LOG2)), 31);
        gain_t[k] = (uint32_t)floor(v + 0.5);
        gain_round = fmax(gain_round, fabs(gain_t[k] - v));
    }
    /* g is completely monotone (g(x) = int_0^1 e^(-x t) dt), so g'' falls with x and the chord
     * error is largest in the first interval: every input there (2^21), every 2^9-th elsewhere. */
    const uint32_t gper = 1u << (26 - GAIN_KNOTS_LOG2);
    for (uint32_t x = 0; x < ((uint32_t)GAIN_X_MAX << 26); x += (x < gper) ? 1u : 512u) {
        uint32_t k = x / gper;
        double u = (double)(x % gper) / gper;
        double want = ldexp(gain(ldexp((double)x, -26)), 31);
        double a = ldexp(gain((double)k / (1 << GAIN_KNOTS_LOG2)), 31);
        double b = ldexp(gain((double)(k + 1) / (1 << GAIN_KNOTS_LOG2)), 31);
        gain_interp = fmax(gain_interp, fabs(a + (b - a) * u - want));
        double e = fabs((double)gain_fx(gain_t, x) - want);
        if (e > gain_fx_err) gain_fx_err = e, gain_worst = x;
    }
    /* x >= 24: floor(2^57 / x) against 2^31 g(x) (= 2^31/x - 2^31 e^-x/x). */
    for (uint64_t x = (uint64_t)GAIN_X_MAX << 26; x <= UINT32_MAX; x += 4099u) {
        double want = ldexp(gain(ldexp((double)x, -26)), 31);
        gain_tail = fmax(gain_tail, fabs((double)gain_fx(gain_t, (uint32_t)x) - want));
    }
    printf("\n/*\n * Slab gain g(x) = (1 - exp(-x)) / x (g(0) = 1) at the knots x = k/%d, k = 0..%d (N+1\n"
           " * entries), UQ1.31: qvr_slab_gain_table[k] = round(2^31 g(k/%d)). The factor that turns a\n"
           " * slab's emission integral into its premultiplied colour: int_0^x e^-t dt / x.\n"
           " * qvr_slab_gain_uq31 interpolates linearly between knots for x < %d (21 fraction bits,\n"
           " * rounded to nearest) and returns floor(2^57 / x_raw) = 2^31/x beyond (g = 1/x within\n"
           " * e^-24 = 2^-34.6 relative). Errors in LSB of 2^-31: entry rounding %.3f; linear\n"
           " * interpolation between exact knots %.1f worst (first interval, where g'' = 1/3 is\n"
           " * largest: h^2 g''/8 = %.2e of 1.0); the whole function %.1f worst (at x = %#x UQ6.26),\n"
           " * %.3f for x >= %d: QVR_GAIN_MAX_ERR_LSB. Measured at every input of the first interval\n"
           " * and every 512th elsewhere.\n */\n",
           1 << GAIN_KNOTS_LOG2, GAIN_N, 1 << GAIN_KNOTS_LOG2, GAIN_X_MAX, gain_round, gain_interp,
           ldexp(gain_interp, -31), gain_fx_err, gain_worst, gain_tail, GAIN_X_MAX);
    printf("const uint32_t qvr_slab_gain_table[QVR_GAIN_TABLE_N + 1] = {\n");
    row_u32(gain_t, GAIN_N + 1);
    printf("};\n");

    emit_shade_tables();
    return 0;
}
