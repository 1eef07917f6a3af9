/*
 * reference.c - the double-precision reference renderer (the accuracy yardstick).
 *
 * It shares the scene description with the core (qvr.h conventions) and none of its code.
 *
 * METHOD
 *  Scene. Integer fields are converted exactly: Q16.16 / 65536, TF values UQ24.8 / 256, TF
 *  channels UQ16.16 / 65536. TF opacities are clamped at the control points to at most
 *  1 - 2^-16 (raw 65535), so the clamped TF is still piecewise linear. Angles are reduced modulo
 *  360 degrees exactly in the integer domain and to an octant, then libm sin/cos/tan are used;
 *  multiples of 90 degrees therefore give exact 0 and +-1 (axis-parallel rays stay exactly
 *  axis-parallel).
 *  Rays. One ray per pixel, built literally from the qvr.h camera formulas; only t >= 0 counts
 *  (perspective: from the eye; orthographic: from the eye-plane point). The ray is clipped to the
 *  closed domain box in voxel-index space (slab test), re-based at its entry point, and its cells
 *  are walked exactly: the crossings with every integer plane are computed directly as
 *  t = (k - u0) / du (no accumulated increments), segments are processed in t order, and each
 *  segment's cell is found from its midpoint (clamped into the grid), so rounding can at worst
 *  hand a sliver of ~1e-16 of a cell to its neighbour; the field is continuous across cell faces,
 *  so that costs nothing measurable.
 *  Field. In a cell the trilinear interpolant along the ray is an exact cubic
 *  f(s) = c0 + c1 s + c2 s^2 + c3 s^3 in the segment parameter s in [0,1] (coefficients expanded
 *  from the 8 corner values).
 *  Emission-absorption. The TF is piecewise linear in f, so each segment is split at every s where
 *  f crosses a TF control value (the cubic is split into monotone pieces at the roots of f', and
 *  each crossing is found by safeguarded Newton/bisection to full precision). On a sub-piece the TF
 *  is one linear function: alpha(f) = a0 + a1 f, colour c(f) = c0 + c1 f (vector), and
 *  sigma = -log1p(-alpha(f(s))) / unit distance. With tau(s) the optical depth from the sub-piece
 *  start, dtau its total and phi(x) = 1 - exp(-x) = -expm1(-x), integration by parts gives
 *      E = int c sigma e^(-tau) ds = c(f(end)) phi(dtau) - c1 * int f'(s) phi(tau(s)) ds,
 *  which is exact for constant colour whatever the quadrature, and keeps full relative accuracy
 *  for thin media (no 1 - e^(-x) cancellation). dtau and the last integral are computed with a
 *  nested pair of Clenshaw-Curtis rules (9 and 5 Chebyshev-Lobatto nodes; tau at the nodes from
 *  the spectral integration matrix of the interpolant through the same nodes), and the leaf is
 *  bisected recursively until the difference of the two rules is within the leaf's share of the
 *  tolerance; the 9-node result is kept. Closed forms are used where the integrand is constant
 *  (constant cells: all 8 corners equal; TF constant over the cell's value range), and cells whose
 *  value range is fully transparent are skipped (the trilinear field lies between the corner
 *  minimum and maximum, and voxel values are integers, so the test is exact).
 *  Front-to-back accumulation, exact: C += T_start * E, tau_total += dtau, T = exp(-tau_total);
 *  A = -expm1(-tau_total).
 *  Sabella (qvr.h): extinction sigma = min(tau g, 16 ln 2), g = rho^gamma, emission sigma / tau.
 *  Emission and extinction are proportional, so B = (1 - T) / tau exactly with
 *  T = exp(-int sigma): only the optical depth, a plain integral, is computed. Segments are split
 *  where f crosses the clamp value f_c = f_max (16 ln 2 / tau)^(1/gamma) (only when tau > 16 ln 2);
 *  clamped pieces and constant cells are closed forms, gamma = 1 integrates the cubic exactly,
 *  other gammas use the same adaptive Clenshaw-Curtis pair.
 *  MIP. The maximum of the cubic on each segment is taken exactly at the segment ends and at the
 *  real roots of f' inside it; cells whose corner maximum cannot beat the current maximum are
 *  skipped. A ray that meets the domain in a single point (a flat nz = 1 volume seen across it,
 *  a corner) takes the field value there. The output uses the clamped TF alpha, as the core.
 *  TF steps (repeated values) are right-continuous: at the value itself the later point counts.
 *  Sabella's exposure E (cfg.sabella_exposure): the grey output is min(E B, 1); the error weights
 *  of the optical depth become T max(1, E / tau).
 *  Lit path (emission-absorption with cfg.shade, cfg.scatter or a 2D TF, opts->tf2d; qvr.h's
 *  models, the unlit path above is untouched by it). The integrand c'(s) sigma(s) exp(-tau(s))
 *  has no closed form (c' depends on the normal and on T_l), so every TF piece of a segment (the
 *  1D TF's control values, the 2D TF's value nodes, crossed by the cubic) is integrated with the
 *  nested Clenshaw-Curtis pair directly: sigma and c' at the nodes, tau at the nodes from the
 *  integration matrix, E = int c' sigma exp(-tau), bisected like the unlit leaves. At every node:
 *  the value (the cubic), the gradient (the trilinear interpolant, at the value's cell and
 *  fractions, of the voxel gradients of cfg.gradient's operator computed exactly in double once
 *  per volume, world scaled; never the core's quantised normals), the TF (1D, or the 2D TF
 *  bilinear in value and |g|), then ref_shade_color. V is the ray's own (-d/|d|).
 *  Shadows: T_l(x) = exp(-int sigma) along a shadow ray from x towards the light, walked cell by
 *  cell to where it leaves the domain (the same exact walk and TF splits as the primary rays;
 *  constant pieces in closed form, the others by the adaptive pair on sigma, accepted when
 *  T |tau9 - tau5| is within the ray's share of tol_shadow; stopped once T < tol_shadow / 8).
 *  Along each TF piece of a primary ray, T_l is represented by the interpolants through T_l at
 *  the 9 Chebyshev-Lobatto nodes of intervals that are bisected until the 5-node interpolant
 *  misses the other 4 nodes by at most tol_shadow (T_l is smooth along the ray, the shaded
 *  integrand is not: this keeps the shadow rays off the integrand's refinement). tol_shadow =
 *  tol / (16 max(1, gain)), gain = a (kd + ks) (or a, unshaded) times the lights: T_l's error
 *  (the ray's plus the interpolation's) moves a pixel by at most tol/8, and the leaves' error test
 *  allows for it (T dtau gain 2 tol_shadow, which bisection cannot remove), at most as much again.
 *
 * ERROR CONTROL (tol = opts->tolerance, default 1e-5, absolute, on each output channel)
 *  - A leaf [sa,sb] is accepted when T_start * (max_channel |E9 - E5| + |phi(dtau9) - phi(dtau5)|)
 *    <= (tol/2) * (its length / the ray's clipped length). The first term is the error of the
 *    leaf's own light, the second bounds both the alpha error and the change it makes to all the
 *    light behind it (which is at most T_after <= T_start). Summed over the ray: <= tol/2
 *    (as far as the 5-vs-9 difference over-estimates the 9-node error, which for these smooth
 *    integrands it does by orders of magnitude). Bisection also stops at depth 48 (a leaf of
 *    2^-48 of a cell, whose contribution is negligible).
 *  - A ray stops once T < tol/8 (emission-absorption) or T * max(1, 1/tau) < tol/8 (Sabella):
 *    what is left can change no channel by more than that.
 *  - Sabella leaves use the weight T * max(1, 1/tau) on the optical-depth difference
 *    (dB/dtau_opt = T / tau, dA/dtau_opt = T).
 *  - Two rules that agree to 64 ulp of their values are accepted (rounding floor), and a ray that
 *    spends REF_RAY_BUDGET field evaluations on refinement stops refining (a safeguard that
 *    should never trigger; if it does, one line on stderr says how many rays were affected).
 *  - MIP, the camera, clipping and the closed forms have rounding error only (~1e-15).
 *  Tolerances below 1e-12 are raised to 1e-12 (double rounding of long rays would dominate).
 *
 * VERIFIED by tests/test_reference.c against closed forms (to 1e-9) and an independent
 *  brute-force integrator: at tolerance 1e-9 the reference agreed with 1.28e6-step brute force to
 *  1.3e-10 on ML41 rays (vtk-ramp, both projections) and to 2e-12 for Sabella. Speed (one core,
 *  -O2, tol 1e-5): 256x256 of ML128 with vtk-ramp ~0.9 s, 128x128 of ML41 ~0.15 s.
 *  The lit path by tests/test_shade.c (case a) against closed forms to 2e-16: a shaded linear
 *  ramp under a world and a camera light (central and Sobel), a 2D TF between gradient nodes,
 *  the shadows of a uniform slab, Sabella's exposure; T_l by ref_light_transmittance. Speed
 *  (one core, -O2, tol 1e-5): 64x64 of ML41 shaded ~1.1 s (kinks of max(0, .) and the facing
 *  flip cost refinement); with scattering, tol 1e-4, 32x32 ~2.3 s.
 *
 * ARGUMENTS are checked like the core checks them, in its order (qvr_init: volume, then
 * configuration; qvr_set_tf or qvr_set_tf2d; qvr_render: camera), so the same bad input gives the
 * same status. opts->tolerance: 0 = default; negative, NaN or infinite is QVR_ERR_PARAM.
 * opts->tf2d without cfg->tf2d, or cfg->tf2d without opts->tf2d: QVR_ERR_STATE.
 */
#include "ref/reference.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define REF_DEFAULT_TOLERANCE 1e-5
#define REF_MIN_TOLERANCE 1e-12
#define REF_MAX_DEPTH 48
/* Field evaluations one ray may spend on refinement (typical rays need 10..2000; 256x256 rays
 * at the budget would take minutes, not hours). */
#define REF_RAY_BUDGET 200000ull
/* The TF opacity clamp of qvr.h: 1 - 2^-16, as raw UQ16.16. */
#define REF_ALPHA_MAX_RAW 65535u
#define REF_PI 3.14159265358979323846

/* ---- quadrature rules -------------------------------------------------------------------- */

/* Nested Clenshaw-Curtis pair on [-1,1]: 9 Chebyshev-Lobatto nodes (ascending) and the 5 nodes
 * at even indices. w: weights; m[j][i] = int_{-1}^{x_j} L_i(x) dx (integration matrix of the
 * interpolant), so tau(x_j) = sum_i m[j][i] sigma_i. */
typedef struct {
    double x9[9], w9[9], m9[9][9];
    double w5[5], m5[5][5];
} ref_rule;

static double lagrange(const double *x, int n, int i, double t)
{
    double p = 1.0;
    for (int m = 0; m < n; m++)
        if (m != i) p *= (t - x[m]) / (x[i] - x[m]);
    return p;
}

/* int_{-1}^{b} L_i over nodes x[0..n-1] (degree n-1 <= 8) by 5-point Gauss-Legendre, exact to
 * degree 9. */
static double lagrange_integral(const double *x, int n, int i, double b)
{
    const double r1 = sqrt(5.0 - 2.0 * sqrt(10.0 / 7.0)) / 3.0;
    const double r2 = sqrt(5.0 + 2.0 * sqrt(10.0 / 7.0)) / 3.0;
    const double gx[5] = { -r2, -r1, 0.0, r1, r2 };
    const double gw[5] = { (322.0 - 13.0 * sqrt(70.0)) / 900.0, (322.0 + 13.0 * sqrt(70.0)) / 900.0,
                           128.0 / 225.0, (322.0 + 13.0 * sqrt(70.0)) / 900.0,
                           (322.0 - 13.0 * sqrt(70.0)) / 900.0 };
    double h = 0.5 * (b + 1.0), sum = 0.0;
    for (int g = 0; g < 5; g++) sum += gw[g] * lagrange(x, n, i, -1.0 + h * (gx[g] + 1.0));
    return h * sum;
}

static void rule_init(ref_rule *r)
{
    double x5[5];
    for (int j = 0; j < 9; j++) r->x9[j] = -cos(REF_PI * j / 8.0);
    r->x9[0] = -1.0; r->x9[8] = 1.0; r->x9[4] = 0.0;
    for (int j = 0; j < 4; j++) r->x9[8 - j] = -r->x9[j];
    for (int j = 0; j < 5; j++) x5[j] = r->x9[2 * j];
    for (int j = 0; j < 9; j++)
        for (int i = 0; i < 9; i++) r->m9[j][i] = lagrange_integral(r->x9, 9, i, r->x9[j]);
    for (int j = 0; j < 5; j++)
        for (int i = 0; i < 5; i++) r->m5[j][i] = lagrange_integral(x5, 5, i, x5[j]);
    for (int i = 0; i < 9; i++) r->w9[i] = r->m9[8][i];
    for (int i = 0; i < 5; i++) r->w5[i] = r->m5[4][i];
}

/* ---- the scene in double ----------------------------------------------------------------- */

/* One linear piece of the TF: alpha(f) = a0 + da (f - f0), colour c0 + dc (f - f0). */
typedef struct {
    double f0, a0, da, c0[3], dc[3];
    int colour_varies, alpha_varies;
} tf_lin;

/* T_l along a piece of a primary ray as piecewise polynomials: on each interval [a,b] of the
 * segment parameter, the interpolant through T_l at the 9 Chebyshev-Lobatto nodes. */
#define REF_TL_INTERVALS 64
#define REF_TL_DEPTH 12
typedef struct {
    double a, b;
    double T[QVR_MAX_LIGHTS][9];
} ref_tl_interval;
typedef struct {
    int n;
    ref_tl_interval iv[REF_TL_INTERVALS];
} ref_tl_cache;

typedef struct {
    /* volume */
    const uint8_t *v8;
    const uint16_t *v16;
    int n[3];
    size_t stride[3];
    double sp[3];
    int vmax;              /* largest voxel value of the type: 255 or 65535 */
    /* transfer function (alpha clamped) */
    int tf_n;
    double tv[QVR_MAX_TF_POINTS], ta[QVR_MAX_TF_POINTS], tc[QVR_MAX_TF_POINTS][3];
    int *nz_prefix;        /* [b] = number of unit bins [j,j+1], j < b, where alpha is not 0 */
    int *ctrl_lt, *ctrl_le;/* [b] = number of control values < b, <= b */
    /* model */
    qvr_method method;
    double unit_world;     /* unit distance in world units */
    double gamma, tau_s;   /* Sabella */
    int gamma_is_one;
    double sigma_max;      /* 16 ln 2: the extinction clamp (alpha <= 1 - 2^-16) */
    double f_clamp;        /* Sabella: the value above which tau g > sigma_max (inf if none) */
    /* error control */
    double tol_q, t_term;
    ref_rule rule;
    unsigned long long evals, budget_rays;
    /* shading, scattering and 2D TFs (the "lit" path: shade_ref.c's model at every node) */
    int lit;               /* shade, scatter or a 2D TF: the lit path integrates the segments */
    int shade, scatter;
    double *grad;          /* per voxel world gradient (3 doubles; shading and 2D TFs), or NULL */
    ref_shade_model model; /* coefficients and lights */
    const qvr_tf2d *t2;    /* the 2D TF, or NULL (the 1D TF) */
    double t2_vstep;       /* voxel values per value node: 1 (u8) or 256 (u16) */
    int t2_nz_prefix[QVR_TF2D_VALUE_NODES + 1]; /* [i] = value nodes < i with an opacity > 0 */
    double tol_shadow;     /* absolute error of each T_l */
    double shadow_gain;    /* the most one unit of T_l error changes c' (all lights together) */
    ref_tl_cache tl;       /* T_l along the current piece of the primary ray */
    double sab_exposure;   /* Sabella's E */
    double sab_wgt;        /* Sabella: d(output)/d(optical depth) <= T * sab_wgt */
    unsigned long long shadow_evals;
} ref_ctx;

/* Per-ray state. */
typedef struct {
    double u0[3], du[3];   /* voxel-index position at t = 0 and per unit t */
    double t_len;          /* clipped ray length in t */
    double dist_per_t;     /* unit distances per unit t */
    /* accumulation */
    double c[3], tau, T, mip;
    int done, mip_seen, over_budget;
    unsigned long long evals_start;
    /* lit path */
    int shadow;            /* a shadow ray: only its optical depth is integrated */
    double V[3];           /* unit vector towards the eye */
} ref_ray;

/* One cell segment: the cubic of the field in s in [0,1] and its length. */
typedef struct {
    double k[4];           /* f(s) = k0 + k1 s + k2 s^2 + k3 s^3 */
    double length;         /* unit distances */
    double t_share;        /* segment t length / ray t length (tolerance share) */
    /* lit path: the cell and the segment in it (index-space fractions x0 + s dx) */
    int ci[3];
    double x0[3], dx[3];
    double G[8][3];        /* the corners' world gradients (when needed), corner bx + 2 by + 4 bz */
} ref_seg;

static inline double cubic(const double *k, double s) { return k[0] + s * (k[1] + s * (k[2] + s * k[3])); }
static inline double cubic_d(const double *k, double s) { return k[1] + s * (2.0 * k[2] + s * 3.0 * k[3]); }
static inline double phi(double x) { return -expm1(-x); }
static inline double clamp01(double x) { return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x; }

static inline double voxel(const ref_ctx *c, size_t idx) { return c->v8 ? c->v8[idx] : c->v16[idx]; }

/* Number of TF values <= f: the piece of f is that minus 1 (-1: below the first point). With
 * repeated values this picks the last point, so the TF is right-continuous at a step. */
static int tf_upper(const ref_ctx *c, double f)
{
    int lo = 0, hi = c->tf_n;
    while (lo < hi) {
        int m = (lo + hi) / 2;
        if (c->tv[m] <= f) lo = m + 1; else hi = m;
    }
    return lo;
}

static tf_lin tf_piece(const ref_ctx *c, double f)
{
    tf_lin L;
    int p = tf_upper(c, f) - 1;
    if (p < 0) p = 0;
    L.f0 = c->tv[p];
    L.a0 = c->ta[p];
    for (int ch = 0; ch < 3; ch++) L.c0[ch] = c->tc[p][ch];
    if (p >= c->tf_n - 1 || f < c->tv[0]) {
        L.da = 0.0;
        for (int ch = 0; ch < 3; ch++) L.dc[ch] = 0.0;
    } else {
        double w = c->tv[p + 1] - c->tv[p]; /* > 0: f in [tv[p], tv[p+1]) */
        L.da = (c->ta[p + 1] - c->ta[p]) / w;
        for (int ch = 0; ch < 3; ch++) L.dc[ch] = (c->tc[p + 1][ch] - c->tc[p][ch]) / w;
    }
    L.alpha_varies = L.da != 0.0;
    L.colour_varies = L.dc[0] != 0.0 || L.dc[1] != 0.0 || L.dc[2] != 0.0;
    return L;
}

static inline double lin_alpha(const ref_ctx *c, const tf_lin *L, double f)
{
    double a = L->a0 + L->da * (f - L->f0);
    double amax = REF_ALPHA_MAX_RAW / 65536.0;
    (void)c;
    return a < 0.0 ? 0.0 : a > amax ? amax : a;
}

static inline double lin_colour(const tf_lin *L, int ch, double f)
{
    return clamp01(L->c0[ch] + L->dc[ch] * (f - L->f0));
}

/* The scene's TF in double: values UQ24.8 / 256, channels UQ16.16 / 65536, alpha clamped at the
 * control points to 1 - 2^-16. */
static void tf_load(ref_ctx *c, const qvr_tf_point *tf, size_t tf_n)
{
    c->tf_n = (int)tf_n;
    for (size_t i = 0; i < tf_n; i++) {
        c->tv[i] = tf[i].value / 256.0;
        c->ta[i] = (tf[i].a < REF_ALPHA_MAX_RAW ? tf[i].a : REF_ALPHA_MAX_RAW) / 65536.0;
        c->tc[i][0] = tf[i].r / 65536.0;
        c->tc[i][1] = tf[i].g / 65536.0;
        c->tc[i][2] = tf[i].b / 65536.0;
    }
}

void ref_tf_eval(const qvr_tf_point *tf, size_t tf_n, double f, double *alpha, double rgb[3])
{
    ref_ctx c; /* only the TF fields are used */
    tf_load(&c, tf, tf_n);
    tf_lin L = tf_piece(&c, f);
    *alpha = lin_alpha(&c, &L, f);
    for (int ch = 0; ch < 3; ch++) rgb[ch] = lin_colour(&L, ch, f);
}

/* ---- emission-absorption ----------------------------------------------------------------- */

/* Whether bisection must stop without meeting the tolerance: at the depth limit, when the leaf
 * is at the resolution of double, or when the ray has used its evaluation budget (a safeguard
 * against an integrand whose error estimate never converges; it is counted in budget_rays). */
static int refine_stop(ref_ctx *c, ref_ray *r, int depth, double half, double mid)
{
    if (depth >= REF_MAX_DEPTH || !(half > 4.0 * DBL_EPSILON * fmax(1.0, fabs(mid)))) return 1;
    if (c->evals - r->evals_start > REF_RAY_BUDGET) {
        if (!r->over_budget) c->budget_rays++;
        r->over_budget = 1;
        return 1;
    }
    return 0;
}

static void ea_accumulate(const ref_ctx *c, ref_ray *r, const double E[3], double dtau)
{
    for (int ch = 0; ch < 3; ch++) r->c[ch] += r->T * E[ch];
    r->tau += dtau;
    r->T = exp(-r->tau);
    if (r->T < c->t_term) r->done = 1;
}

/* Adaptive integration of one sub-piece [sa,sb] (TF linear there). */
static void ea_adapt(ref_ctx *c, ref_ray *r, const ref_seg *g, const tf_lin *L, double sa,
                     double sb, int depth)
{
    const ref_rule *R = &c->rule;
    double half = 0.5 * (sb - sa), mid = 0.5 * (sa + sb);
    double sig[9], f[9];
    for (int j = 0; j < 9; j++) {
        double s = mid + half * R->x9[j];
        f[j] = cubic(g->k, s);
        sig[j] = -log1p(-lin_alpha(c, L, f[j]));
    }
    c->evals += 9;
    double scale = g->length * half;
    double dt9 = 0.0, dt5 = 0.0;
    for (int j = 0; j < 9; j++) dt9 += R->w9[j] * sig[j];
    for (int j = 0; j < 5; j++) dt5 += R->w5[j] * sig[2 * j];
    dt9 *= scale;
    dt5 *= scale;
    if (dt9 < 0.0) dt9 = 0.0;
    if (dt5 < 0.0) dt5 = 0.0;
    double p9 = phi(dt9), p5 = phi(dt5);
    double k9 = 0.0, k5 = 0.0;
    if (L->colour_varies) {
        for (int j = 0; j < 9; j++) {
            double tj = 0.0;
            for (int i = 0; i < 9; i++) tj += R->m9[j][i] * sig[i];
            k9 += R->w9[j] * cubic_d(g->k, mid + half * R->x9[j]) * phi(scale * tj);
        }
        for (int j = 0; j < 5; j++) {
            double tj = 0.0;
            for (int i = 0; i < 5; i++) tj += R->m5[j][i] * sig[2 * i];
            k5 += R->w5[j] * cubic_d(g->k, mid + half * R->x9[2 * j]) * phi(scale * tj);
        }
        k9 *= half;
        k5 *= half;
    }
    double E9[3], diff = fabs(p9 - p5);
    double de = 0.0;
    for (int ch = 0; ch < 3; ch++) {
        double cend = lin_colour(L, ch, f[8]);
        E9[ch] = cend * p9 - L->dc[ch] * k9;
        double e5 = cend * p5 - L->dc[ch] * k5;
        double d = fabs(E9[ch] - e5);
        if (d > de) de = d;
        if (E9[ch] < 0.0) E9[ch] = 0.0;
    }
    double err = r->T * (de + diff);
    double allowed = c->tol_q * (sb - sa) * g->t_share;
    /* the two rules cannot agree better than their rounding: accept differences at that level */
    double noise = 0.0;
    for (int ch = 0; ch < 3; ch++)
        noise = fmax(noise, fabs(lin_colour(L, ch, f[8]) * p9) + fabs(L->dc[ch] * k9));
    noise = 64.0 * DBL_EPSILON * r->T * (noise + p9 + dt9);
    if (err <= allowed || err <= noise || refine_stop(c, r, depth, half, mid)) {
        ea_accumulate(c, r, E9, dt9);
        return;
    }
    ea_adapt(c, r, g, L, sa, mid, depth + 1);
    if (!r->done) ea_adapt(c, r, g, L, mid, sb, depth + 1);
}

/* Root of f(s) = v in [a,b], where f(a) - v and f(b) - v have opposite signs (f monotone). */
static double cubic_solve(const double *k, double v, double a, double b)
{
    double ga = cubic(k, a) - v;
    double s = 0.5 * (a + b);
    for (int it = 0; it < 200; it++) {
        double gs = cubic(k, s) - v;
        if (gs == 0.0) return s;
        if ((gs < 0.0) == (ga < 0.0)) { a = s; ga = gs; } else b = s;
        if (b - a <= 2.0 * DBL_EPSILON * fmax(1.0, fabs(a))) break;
        double d = cubic_d(k, s), sn = d != 0.0 ? s - gs / d : a - 1.0;
        s = (sn > a && sn < b) ? sn : 0.5 * (a + b);
    }
    return s;
}

/* Roots of k1 + 2 k2 s + 3 k3 s^2 strictly inside (0,1), ascending; returns their count. */
static int cubic_critical(const double *k, double out[2])
{
    double qa = 3.0 * k[3], qb = 2.0 * k[2], qc = k[1];
    double r[2];
    int n = 0;
    if (qa == 0.0) {
        if (qb != 0.0) r[n++] = -qc / qb;
    } else {
        double disc = qb * qb - 4.0 * qa * qc;
        if (disc > 0.0) {
            double q = -0.5 * (qb + (qb >= 0.0 ? sqrt(disc) : -sqrt(disc)));
            r[n++] = q / qa;
            if (q != 0.0) r[n++] = qc / q;
        }
    }
    int m = 0;
    for (int i = 0; i < n; i++)
        if (r[i] > 0.0 && r[i] < 1.0) out[m++] = r[i];
    if (m == 2 && out[0] > out[1]) { double t = out[0]; out[0] = out[1]; out[1] = t; }
    return m;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The points of [0,1] where the cubic crosses any of the values vals[0..nv) (ascending; repeats
 * are skipped), plus the interior critical points, plus 0 and 1: sorted into split[], count
 * returned. The cubic is cut into monotone pieces at the roots of f', so each value crosses each
 * piece at most once and is found by bracketed Newton/bisection. split[] must hold 3 nv + 4. */
static int cubic_splits(const double *k, const double *vals, int nv, double *split)
{
    double crit[2], bnd[4];
    int nc = cubic_critical(k, crit), nb = 0, ns = 0;
    split[ns++] = 0.0;
    bnd[nb++] = 0.0;
    for (int i = 0; i < nc; i++) bnd[nb++] = split[ns++] = crit[i];
    bnd[nb++] = 1.0;
    for (int b = 0; b + 1 < nb; b++) {
        double fa = cubic(k, bnd[b]), fb = cubic(k, bnd[b + 1]);
        double lo = fmin(fa, fb), hi = fmax(fa, fb);
        for (int p = 0; p < nv; p++)
            if (vals[p] > lo && vals[p] < hi && (p == 0 || vals[p] != vals[p - 1]))
                split[ns++] = cubic_solve(k, vals[p], bnd[b], bnd[b + 1]);
    }
    qsort(split + 1, (size_t)(ns - 1), sizeof split[0], cmp_double);
    split[ns++] = 1.0;
    return ns;
}

static void ea_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g)
{
    if (vlo < vhi && c->nz_prefix[vhi] - c->nz_prefix[vlo] == 0) return; /* transparent */
    tf_lin L = tf_piece(c, 0.5 * ((double)vlo + (double)vhi));
    int inner = vlo < vhi ? c->ctrl_lt[vhi] - c->ctrl_le[vlo] : 0;
    if (vlo == vhi || (inner == 0 && !L.alpha_varies && !L.colour_varies)) {
        /* constant integrand: closed form */
        if (vlo == vhi) L = tf_piece(c, (double)vlo);
        double sigma = -log1p(-lin_alpha(c, &L, (double)vlo));
        double dtau = sigma * g->length, E[3];
        for (int ch = 0; ch < 3; ch++) E[ch] = lin_colour(&L, ch, (double)vlo) * phi(dtau);
        c->evals++;
        ea_accumulate(c, r, E, dtau);
        return;
    }
    double split[3 * QVR_MAX_TF_POINTS + 4];
    int ns = 2;
    split[0] = 0.0;
    split[1] = 1.0;
    if (inner > 0) ns = cubic_splits(g->k, c->tv + c->ctrl_le[vlo], inner, split);
    for (int i = 0; i + 1 < ns && !r->done; i++) {
        double sa = split[i], sb = split[i + 1];
        if (!(sb > sa)) continue;
        L = tf_piece(c, cubic(g->k, 0.5 * (sa + sb)));
        if (!L.alpha_varies && !L.colour_varies) {
            double sigma = -log1p(-lin_alpha(c, &L, L.f0));
            double dtau = sigma * g->length * (sb - sa), E[3];
            for (int ch = 0; ch < 3; ch++) E[ch] = lin_colour(&L, ch, L.f0) * phi(dtau);
            c->evals++;
            ea_accumulate(c, r, E, dtau);
            continue;
        }
        if (!L.alpha_varies && L.a0 <= 0.0) continue; /* transparent piece */
        ea_adapt(c, r, g, &L, sa, sb, 0);
    }
}

/* ---- Sabella ----------------------------------------------------------------------------- */

/* Optical depth of Sabella's medium: sigma = min(tau g, 16 ln 2) per unit distance. */
static void sab_accumulate(const ref_ctx *c, ref_ray *r, double dtau)
{
    r->tau += dtau;
    r->T = exp(-r->tau);
    if (r->T * c->sab_wgt < c->t_term) r->done = 1;
}

static inline double sab_sigma(const ref_ctx *c, double f)
{
    double rho = f / c->vmax;
    if (rho <= 0.0) return 0.0;
    double s = c->tau_s * (c->gamma_is_one ? rho : pow(rho, c->gamma));
    return s < c->sigma_max ? s : c->sigma_max;
}

static void sab_adapt(ref_ctx *c, ref_ray *r, const ref_seg *g, double sa, double sb, int depth)
{
    const ref_rule *R = &c->rule;
    double half = 0.5 * (sb - sa), mid = 0.5 * (sa + sb), y[9];
    for (int j = 0; j < 9; j++) y[j] = sab_sigma(c, cubic(g->k, mid + half * R->x9[j]));
    c->evals += 9;
    double t9 = 0.0, t5 = 0.0;
    for (int j = 0; j < 9; j++) t9 += R->w9[j] * y[j];
    for (int j = 0; j < 5; j++) t5 += R->w5[j] * y[2 * j];
    t9 *= g->length * half;
    t5 *= g->length * half;
    /* dB/dtau = T/tau_s (times the exposure E), dA/dtau = T */
    double wgt = r->T * c->sab_wgt;
    double err = wgt * fabs(t9 - t5);
    double allowed = c->tol_q * (sb - sa) * g->t_share;
    double noise = 64.0 * DBL_EPSILON * wgt * fabs(t9);
    if (err <= allowed || err <= noise || refine_stop(c, r, depth, half, mid)) {
        sab_accumulate(c, r, t9 > 0.0 ? t9 : 0.0);
        return;
    }
    sab_adapt(c, r, g, sa, mid, depth + 1);
    if (!r->done) sab_adapt(c, r, g, mid, sb, depth + 1);
}

/* int_sa^sb of the cubic, exactly */
static double cubic_integral(const double *k, double sa, double sb)
{
    double pa = sa * (k[0] + sa * (k[1] / 2.0 + sa * (k[2] / 3.0 + sa * k[3] / 4.0)));
    double pb = sb * (k[0] + sb * (k[1] / 2.0 + sb * (k[2] / 3.0 + sb * k[3] / 4.0)));
    return pb - pa;
}

static void sab_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g)
{
    if (vhi == 0) return;
    if (vlo == vhi) {
        c->evals++;
        sab_accumulate(c, r, sab_sigma(c, (double)vlo) * g->length);
        return;
    }
    /* the clamp at 16 ln 2 applies above f_clamp (only when tau_s > 16 ln 2) */
    if (vlo >= c->f_clamp) {
        sab_accumulate(c, r, c->sigma_max * g->length);
        return;
    }
    double split[8];
    int ns = 2;
    split[0] = 0.0;
    split[1] = 1.0;
    if (vhi > c->f_clamp) ns = cubic_splits(g->k, &c->f_clamp, 1, split);
    for (int i = 0; i + 1 < ns && !r->done; i++) {
        double sa = split[i], sb = split[i + 1];
        if (!(sb > sa)) continue;
        c->evals++;
        if (cubic(g->k, 0.5 * (sa + sb)) >= c->f_clamp) {
            sab_accumulate(c, r, c->sigma_max * (sb - sa) * g->length);
        } else if (c->gamma_is_one) {
            double m = cubic_integral(g->k, sa, sb);
            sab_accumulate(c, r, (m > 0.0 ? m : 0.0) * c->tau_s / c->vmax * g->length);
        } else {
            sab_adapt(c, r, g, sa, sb, 0);
        }
    }
}

/* ---- MIP --------------------------------------------------------------------------------- */

static void mip_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g)
{
    double crit[2], m = fmax(cubic(g->k, 0.0), cubic(g->k, 1.0));
    int nc = cubic_critical(g->k, crit);
    for (int i = 0; i < nc; i++) m = fmax(m, cubic(g->k, crit[i]));
    c->evals += 2 + (unsigned)nc;
    /* the trilinear field lies within the corner range: remove rounding beyond it */
    if (m > vhi) m = vhi;
    if (m < vlo) m = vlo;
    if (!r->mip_seen || m > r->mip) r->mip = m;
    r->mip_seen = 1;
}

/* ---- the cell walk ----------------------------------------------------------------------- */

/* Trilinear value at voxel-index position u (clamped into the grid). */
static double field_at(const ref_ctx *c, const double u[3])
{
    int i0[3], i1[3];
    double w[3];
    for (int a = 0; a < 3; a++) {
        int hi = c->n[a] > 1 ? c->n[a] - 2 : 0;
        double fl = floor(u[a]);
        int ci = fl < 0.0 ? 0 : fl > hi ? hi : (int)fl;
        i0[a] = ci;
        i1[a] = ci + 1 < c->n[a] ? ci + 1 : ci;
        w[a] = clamp01(u[a] - ci);
    }
    double f = 0.0;
    for (int corner = 0; corner < 8; corner++) {
        double wt = 1.0;
        size_t idx = 0;
        for (int a = 0; a < 3; a++) {
            int bit = (corner >> a) & 1;
            wt *= bit ? w[a] : 1.0 - w[a];
            idx += (size_t)(bit ? i1[a] : i0[a]) * c->stride[a];
        }
        f += wt * voxel(c, idx);
    }
    return f;
}

static void lit_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g);
static void shadow_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g);

static void process_segment(ref_ctx *c, ref_ray *r, double ta, double tb)
{
    double tm = 0.5 * (ta + tb), x0[3], dx[3];
    int ci[3], i1[3];
    for (int a = 0; a < 3; a++) {
        int hi = c->n[a] > 1 ? c->n[a] - 2 : 0;
        double fl = floor(r->u0[a] + tm * r->du[a]);
        ci[a] = fl < 0.0 ? 0 : fl > hi ? hi : (int)fl;
        i1[a] = ci[a] + 1 < c->n[a] ? ci[a] + 1 : ci[a];
        x0[a] = r->u0[a] + ta * r->du[a] - ci[a];
        dx[a] = (tb - ta) * r->du[a];
    }
    /* corners v[bx + 2 by + 4 bz] */
    double v[8];
    int vmin = INT32_MAX, vmaxc = -1;
    for (int corner = 0; corner < 8; corner++) {
        size_t idx = (size_t)((corner & 1) ? i1[0] : ci[0]) * c->stride[0] +
                     (size_t)((corner & 2) ? i1[1] : ci[1]) * c->stride[1] +
                     (size_t)((corner & 4) ? i1[2] : ci[2]) * c->stride[2];
        v[corner] = voxel(c, idx);
        int iv = (int)v[corner];
        if (iv < vmin) vmin = iv;
        if (iv > vmaxc) vmaxc = iv;
    }
    if (c->method == QVR_METHOD_MIP && r->mip_seen && vmaxc <= r->mip) return;
    if (c->method == QVR_METHOD_SABELLA && vmaxc == 0) return;

    ref_seg g;
    g.length = (tb - ta) * r->dist_per_t;
    g.t_share = (tb - ta) / r->t_len;
    if (vmin == vmaxc) {
        g.k[0] = v[0]; g.k[1] = g.k[2] = g.k[3] = 0.0;
    } else {
        double A = v[0], Bx = v[1] - v[0], By = v[2] - v[0], Bz = v[4] - v[0];
        double Cxy = v[3] - v[1] - v[2] + v[0];
        double Cxz = v[5] - v[1] - v[4] + v[0];
        double Cyz = v[6] - v[2] - v[4] + v[0];
        double D = v[7] - v[3] - v[5] - v[6] + v[1] + v[2] + v[4] - v[0];
        double x = x0[0], y = x0[1], z = x0[2], p = dx[0], q = dx[1], s = dx[2];
        g.k[0] = A + Bx * x + By * y + Bz * z + Cxy * x * y + Cxz * x * z + Cyz * y * z + D * x * y * z;
        g.k[1] = Bx * p + By * q + Bz * s + Cxy * (x * q + y * p) + Cxz * (x * s + z * p) +
                 Cyz * (y * s + z * q) + D * (x * y * s + x * q * z + p * y * z);
        g.k[2] = Cxy * p * q + Cxz * p * s + Cyz * q * s + D * (x * q * s + p * y * s + p * q * z);
        g.k[3] = D * p * q * s;
    }
    if (c->lit) {
        for (int a = 0; a < 3; a++) {
            g.ci[a] = ci[a];
            g.x0[a] = x0[a];
            g.dx[a] = dx[a];
        }
        if (c->grad)
            for (int corner = 0; corner < 8; corner++) {
                size_t idx = (size_t)((corner & 1) ? i1[0] : ci[0]) * c->stride[0] +
                             (size_t)((corner & 2) ? i1[1] : ci[1]) * c->stride[1] +
                             (size_t)((corner & 4) ? i1[2] : ci[2]) * c->stride[2];
                for (int a = 0; a < 3; a++) g.G[corner][a] = c->grad[3 * idx + (size_t)a];
            }
        if (r->shadow) shadow_segment(c, r, vmin, vmaxc, &g);
        else lit_segment(c, r, vmin, vmaxc, &g);
        return;
    }
    switch (c->method) {
    case QVR_METHOD_EMISSION_ABSORPTION: ea_segment(c, r, vmin, vmaxc, &g); break;
    case QVR_METHOD_SABELLA: sab_segment(c, r, vmin, vmaxc, &g); break;
    default: mip_segment(c, r, vmin, vmaxc, &g); break;
    }
}

void ref_walk_cells(const double u0[3], const double du[3], double t_len, const int n[3],
                    bool (*segment)(void *user, double t0, double t1), void *user)
{
    double tn[3];
    long k[3];
    int step[3];
    for (int a = 0; a < 3; a++) {
        if (du[a] > 0.0) {
            step[a] = 1;
            k[a] = (long)floor(u0[a]) + 1;
        } else if (du[a] < 0.0) {
            step[a] = -1;
            k[a] = (long)ceil(u0[a]) - 1;
        } else {
            step[a] = 0;
            k[a] = 0;
        }
        tn[a] = step[a] ? ((double)k[a] - u0[a]) / du[a] : INFINITY;
    }
    double t = 0.0;
    long guard = (long)n[0] + n[1] + n[2] + 8;
    while (t < t_len && guard-- > 0) {
        double tb = fmin(fmin(tn[0], tn[1]), fmin(tn[2], t_len));
        if (tb > t && !segment(user, t, tb)) return;
        for (int a = 0; a < 3; a++)
            while (step[a] && tn[a] <= tb) {
                k[a] += step[a];
                tn[a] = ((double)k[a] - u0[a]) / du[a];
            }
        t = tb;
    }
}

typedef struct {
    ref_ctx *c;
    ref_ray *r;
} walk_job;

static bool walk_segment(void *user, double t0, double t1)
{
    walk_job *j = user;
    process_segment(j->c, j->r, t0, t1);
    return !j->r->done;
}

static void walk(ref_ctx *c, ref_ray *r)
{
    walk_job j = {c, r};
    if (!r->done) ref_walk_cells(r->u0, r->du, r->t_len, c->n, walk_segment, &j);
}

int ref_clip_ray(const int n[3], const double sp[3], const double o[3], const double d[3], double u0[3],
                 double du[3], double *t_len)
{
    double t0 = 0.0, t1 = INFINITY, ua[3];
    for (int a = 0; a < 3; a++) {
        double hi = n[a] - 1;
        ua[a] = o[a] / sp[a] + 0.5 * hi;
        du[a] = d[a] / sp[a];
        if (du[a] == 0.0) {
            if (ua[a] < 0.0 || ua[a] > hi) return 0;
        } else {
            double ta = (0.0 - ua[a]) / du[a], tb = (hi - ua[a]) / du[a];
            if (ta > tb) { double x = ta; ta = tb; tb = x; }
            if (ta > t0) t0 = ta;
            if (tb < t1) t1 = tb;
        }
    }
    if (!(t0 <= t1)) return 0;
    /* re-base at the entry point to keep the index coordinates small */
    for (int a = 0; a < 3; a++) u0[a] = (o[a] + t0 * d[a]) / sp[a] + 0.5 * (n[a] - 1);
    *t_len = t1 - t0;
    return 1;
}

/* Clips o + t d (world), t >= 0, to the domain; fills the ray. Returns 0 on a miss. */
static int ray_setup(const ref_ctx *c, const double o[3], const double d[3], ref_ray *r)
{
    double u0[3], du[3], t_len;
    if (!ref_clip_ray(c->n, c->sp, o, d, u0, du, &t_len)) return 0;
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    memset(r, 0, sizeof *r);
    for (int a = 0; a < 3; a++) {
        r->u0[a] = u0[a];
        r->du[a] = du[a];
    }
    r->t_len = t_len;
    r->dist_per_t = len / c->unit_world;
    r->T = 1.0;
    r->evals_start = c->evals;
    return 1;
}

/* ---- shading, scattering and 2D-TF models (qvr.h) ----------------------------------------- */

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void ref_shade_setup(const qvr_render_config *cfg, const ref_camera *k, ref_shade_model *m)
{
    memset(m, 0, sizeof *m);
    m->shade = cfg->shade;
    m->scatter = cfg->scatter;
    m->ka = cfg->ambient / 65536.0;
    m->kd = cfg->diffuse / 65536.0;
    m->ks = cfg->specular / 65536.0;
    m->shininess = cfg->shininess / 65536.0;
    m->albedo = cfg->albedo / 65536.0;
    m->lights = cfg->light_count;
    for (unsigned l = 0; l < m->lights && l < QVR_MAX_LIGHTS; l++) {
        double sa, ca, se, ce;
        ref_sincos_deg_q16(cfg->lights[l].azimuth_deg, &sa, &ca);
        ref_sincos_deg_q16(cfg->lights[l].elevation_deg, &se, &ce);
        for (int a = 0; a < 3; a++)
            m->L[l][a] = cfg->lights[l].world
                             ? (a == 0 ? ce * sa : a == 1 ? -ce * ca : se)
                             : ce * sa * k->right[a] + se * k->up[a] - ce * ca * k->fwd[a];
        double n = sqrt(dot3(m->L[l], m->L[l])); /* 1 up to rounding: make it unit exactly-ish */
        for (int a = 0; a < 3; a++) m->L[l][a] /= n;
    }
}

void ref_shade_color(const ref_shade_model *m, const double c[3], const double g[3],
                     const double V[3], const double *T, double out[3])
{
    if (!m->shade) {
        double w = 1.0;
        if (m->scatter) {
            double sum = 0.0;
            for (unsigned l = 0; l < m->lights; l++) sum += T[l];
            w = (1.0 - m->albedo) + m->albedo * sum;
        }
        for (int ch = 0; ch < 3; ch++) out[ch] = fmin(1.0, c[ch] * w);
        return;
    }
    double gl = sqrt(dot3(g, g)), N[3] = { 0.0, 0.0, 0.0 };
    if (gl > 0.0) {
        double sgn = dot3(g, V) < 0.0 ? -1.0 : 1.0; /* turned to face the viewer */
        for (int a = 0; a < 3; a++) N[a] = sgn * g[a] / gl;
    }
    double diff = 0.0, spec = 0.0; /* sum_l w_l D_l, sum_l w_l S_l */
    for (unsigned l = 0; l < m->lights && gl > 0.0; l++) {
        double w = m->scatter ? (1.0 - m->albedo) + m->albedo * T[l] : 1.0;
        double nl = dot3(N, m->L[l]);
        if (!(nl > 0.0)) continue;
        double H[3], hn;
        for (int a = 0; a < 3; a++) H[a] = m->L[l][a] + V[a];
        hn = sqrt(dot3(H, H));
        double nh = hn > 0.0 ? dot3(N, H) / hn : 0.0;
        diff += w * nl;
        if (nh > 0.0) spec += w * pow(nh, m->shininess);
    }
    for (int ch = 0; ch < 3; ch++)
        out[ch] = fmin(1.0, m->ka * c[ch] + m->kd * diff * c[ch] + m->ks * spec);
}

static double vol_at(const qvr_volume *vol, int i, int j, int k)
{
    int n[3] = { (int)vol->nx, (int)vol->ny, (int)vol->nz }, p[3] = { i, j, k };
    for (int a = 0; a < 3; a++) p[a] = p[a] < 0 ? 0 : p[a] >= n[a] ? n[a] - 1 : p[a];
    size_t idx = (size_t)p[0] + vol->nx * ((size_t)p[1] + vol->ny * (size_t)p[2]);
    return vol->type == QVR_VOXEL_U8 ? ((const uint8_t *)vol->voxels)[idx]
                                     : ((const uint16_t *)vol->voxels)[idx];
}

void ref_voxel_gradient(const qvr_volume *vol, qvr_gradient op, int i, int j, int k, double g[3])
{
    static const int w[3] = { 1, 2, 1 };
    for (int a = 0; a < 3; a++) {
        if (op != QVR_GRADIENT_SOBEL) {
            int p[3] = { i, j, k }, q[3] = { i, j, k };
            p[a]++;
            q[a]--;
            g[a] = (vol_at(vol, p[0], p[1], p[2]) - vol_at(vol, q[0], q[1], q[2])) / 2.0;
            continue;
        }
        int b1 = (a + 1) % 3, b2 = (a + 2) % 3; /* the two cross axes */
        double D = 0.0;
        for (int u = -1; u <= 1; u++)
            for (int v = -1; v <= 1; v++) {
                int p[3] = { i, j, k }, q[3];
                p[b1] += u;
                p[b2] += v;
                memcpy(q, p, sizeof q);
                p[a]++;
                q[a]--;
                D += w[u + 1] * w[v + 1] *
                     (vol_at(vol, p[0], p[1], p[2]) - vol_at(vol, q[0], q[1], q[2]));
            }
        g[a] = D / 32.0;
    }
}

double *ref_gradient_volume(const qvr_volume *vol, qvr_gradient op)
{
    size_t n = (size_t)vol->nx * vol->ny * vol->nz;
    double *g = malloc(n * 3 * sizeof *g), smin = INFINITY, wgt[3];
    if (!g) return NULL;
    for (int a = 0; a < 3; a++) smin = fmin(smin, vol->spacing[a] / 65536.0);
    for (int a = 0; a < 3; a++) wgt[a] = smin / (vol->spacing[a] / 65536.0);
    size_t idx = 0;
    for (int k = 0; k < (int)vol->nz; k++)
        for (int j = 0; j < (int)vol->ny; j++)
            for (int i = 0; i < (int)vol->nx; i++, idx++) {
                ref_voxel_gradient(vol, op, i, j, k, g + 3 * idx);
                for (int a = 0; a < 3; a++) g[3 * idx + a] *= wgt[a];
            }
    return g;
}

/* Node (i, j) channel ch of a 2D TF, in [0,1], opacity clamped to 1 - 2^-16. */
static double tf2d_node(const qvr_tf2d *tf, int i, int j, int ch)
{
    double x = tf->rgba[4 * ((size_t)i + QVR_TF2D_VALUE_NODES * (size_t)j) + (size_t)ch] / 65535.0;
    return ch == 3 ? fmin(x, REF_ALPHA_MAX_RAW / 65536.0) : x;
}

void ref_tf2d_eval(const qvr_tf2d *tf, qvr_voxel_type type, double f, double gmag, double *alpha,
                   double rgb[3])
{
    const int vlast = (int)QVR_TF2D_VALUE_NODES - 1, glast = (int)QVR_TF2D_GRAD_NODES - 1;
    double pv = f / (type == QVR_VOXEL_U8 ? 1.0 : 256.0);
    double pg = gmag / (tf->gmag_max / 256.0 / glast);
    pv = pv < 0.0 ? 0.0 : pv;
    pg = pg < 0.0 ? 0.0 : pg;
    int i = pv >= vlast ? vlast - 1 : (int)pv, j = pg >= glast ? glast - 1 : (int)pg;
    double fv = fmin(pv - i, 1.0), fg = fmin(pg - j, 1.0), out[4];
    for (int ch = 0; ch < 4; ch++)
        out[ch] = (1.0 - fg) * ((1.0 - fv) * tf2d_node(tf, i, j, ch) + fv * tf2d_node(tf, i + 1, j, ch)) +
                  fg * ((1.0 - fv) * tf2d_node(tf, i, j + 1, ch) + fv * tf2d_node(tf, i + 1, j + 1, ch));
    *alpha = fmin(fmax(out[3], 0.0), REF_ALPHA_MAX_RAW / 65536.0);
    for (int ch = 0; ch < 3; ch++) rgb[ch] = clamp01(out[ch]);
}

/* ---- the lit path: shading, scattering and 2D TFs ----------------------------------------- */

/* Whether the TF is 0 over the cell's value range [vlo, vhi] (integers): then the cell adds
 * nothing, to the colour or to a shadow ray's optical depth. The field stays within the
 * corner range; the 2D TF is a convex combination of the nodes of that range at any |g|. */
static int lit_transparent(const ref_ctx *c, int vlo, int vhi)
{
    if (c->t2) {
        int i0 = (int)floor(vlo / c->t2_vstep), i1 = (int)ceil(vhi / c->t2_vstep);
        if (i1 > (int)QVR_TF2D_VALUE_NODES - 1) i1 = (int)QVR_TF2D_VALUE_NODES - 1;
        return c->t2_nz_prefix[i1 + 1] - c->t2_nz_prefix[i0] == 0;
    }
    if (vlo < vhi) return c->nz_prefix[vhi] - c->nz_prefix[vlo] == 0;
    tf_lin L = tf_piece(c, (double)vlo);
    return !(lin_alpha(c, &L, (double)vlo) > 0.0);
}

/* The split points of a segment where the TF's pieces change: the 1D TF's control values, the
 * 2D TF's value nodes, crossed by the cubic inside (vlo, vhi). split[] holds 3 * 257 + 4. */
static int lit_splits(const ref_ctx *c, int vlo, int vhi, const ref_seg *g, double *split)
{
    if (vlo < vhi) {
        if (c->t2) {
            double vals[QVR_TF2D_VALUE_NODES];
            int nv = 0;
            for (int i = (int)floor(vlo / c->t2_vstep) + 1; i * c->t2_vstep < vhi; i++)
                if (i * c->t2_vstep > vlo) vals[nv++] = i * c->t2_vstep;
            if (nv > 0) return cubic_splits(g->k, vals, nv, split);
        } else {
            int inner = c->ctrl_lt[vhi] - c->ctrl_le[vlo];
            if (inner > 0) return cubic_splits(g->k, c->tv + c->ctrl_le[vlo], inner, split);
        }
    }
    split[0] = 0.0;
    split[1] = 1.0;
    return 2;
}

/* One point of a segment: value, world gradient (the trilinear interpolant of the cell's corner
 * gradients at the value's fractions), extinction per unit distance and the TF colour. */
typedef struct {
    double f, g[3], sigma, col[3], u[3];
} lit_point;

static void lit_eval(const ref_ctx *c, const ref_seg *g, const tf_lin *L, double s, int need_grad,
                     lit_point *p)
{
    double w[3], alpha;
    p->f = cubic(g->k, s);
    for (int a = 0; a < 3; a++) {
        w[a] = clamp01(g->x0[a] + s * g->dx[a]);
        p->u[a] = g->ci[a] + w[a];
        p->g[a] = 0.0;
    }
    if (need_grad) {
        for (int corner = 0; corner < 8; corner++) {
            double wt = ((corner & 1) ? w[0] : 1.0 - w[0]) * ((corner & 2) ? w[1] : 1.0 - w[1]) *
                        ((corner & 4) ? w[2] : 1.0 - w[2]);
            for (int a = 0; a < 3; a++) p->g[a] += wt * g->G[corner][a];
        }
    }
    if (c->t2) {
        ref_tf2d_eval(c->t2, c->v8 ? QVR_VOXEL_U8 : QVR_VOXEL_U16, p->f, sqrt(dot3(p->g, p->g)),
                      &alpha, p->col);
    } else {
        alpha = lin_alpha(c, L, p->f);
        for (int ch = 0; ch < 3; ch++) p->col[ch] = lin_colour(L, ch, p->f);
    }
    p->sigma = -log1p(-alpha);
}

static int lit_refine_stop(ref_ctx *c, ref_ray *r, int depth, double half, double mid,
                           unsigned long long used)
{
    if (depth >= REF_MAX_DEPTH || !(half > 4.0 * DBL_EPSILON * fmax(1.0, fabs(mid)))) return 1;
    if (used - r->evals_start > REF_RAY_BUDGET) {
        if (!r->over_budget) c->budget_rays++;
        r->over_budget = 1;
        return 1;
    }
    return 0;
}

/* A shadow ray's optical depth over [sa,sb] of a segment, adaptively (as sab_adapt): the error of
 * T is T |tau9 - tau5|. */
static void shadow_adapt(ref_ctx *c, ref_ray *r, const ref_seg *g, const tf_lin *L, double sa,
                         double sb, int depth)
{
    const ref_rule *R = &c->rule;
    double half = 0.5 * (sb - sa), mid = 0.5 * (sa + sb), y[9];
    for (int j = 0; j < 9; j++) {
        lit_point p;
        lit_eval(c, g, L, mid + half * R->x9[j], c->t2 != NULL, &p);
        y[j] = p.sigma;
    }
    c->shadow_evals += 9;
    double t9 = 0.0, t5 = 0.0;
    for (int j = 0; j < 9; j++) t9 += R->w9[j] * y[j];
    for (int j = 0; j < 5; j++) t5 += R->w5[j] * y[2 * j];
    t9 *= g->length * half;
    t5 *= g->length * half;
    double err = r->T * fabs(t9 - t5);
    double allowed = 0.5 * c->tol_shadow * (sb - sa) * g->t_share;
    double noise = 64.0 * DBL_EPSILON * r->T * fabs(t9);
    if (err <= allowed || err <= noise || lit_refine_stop(c, r, depth, half, mid, c->shadow_evals)) {
        r->tau += t9 > 0.0 ? t9 : 0.0;
        r->T = exp(-r->tau);
        if (r->T < c->tol_shadow / 8.0) r->done = 1;
        return;
    }
    shadow_adapt(c, r, g, L, sa, mid, depth + 1);
    if (!r->done) shadow_adapt(c, r, g, L, mid, sb, depth + 1);
}

static void shadow_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g)
{
    if (lit_transparent(c, vlo, vhi)) return;
    double split[3 * QVR_TF2D_VALUE_NODES + 4];
    int ns = lit_splits(c, vlo, vhi, g, split);
    for (int i = 0; i + 1 < ns && !r->done; i++) {
        double sa = split[i], sb = split[i + 1];
        if (!(sb > sa)) continue;
        tf_lin L;
        if (!c->t2) {
            L = tf_piece(c, vlo == vhi ? (double)vlo : cubic(g->k, 0.5 * (sa + sb)));
            if (!L.alpha_varies) { /* constant extinction: closed form */
                double f = vlo == vhi ? (double)vlo : L.f0;
                c->shadow_evals++;
                r->tau += -log1p(-lin_alpha(c, &L, f)) * g->length * (sb - sa);
                r->T = exp(-r->tau);
                if (r->T < c->tol_shadow / 8.0) r->done = 1;
                continue;
            }
        }
        shadow_adapt(c, r, g, c->t2 ? NULL : &L, sa, sb, 0);
    }
}

/* T_l at the index-space point u: exp(-int_0^inf sigma(x + s L) ds), the shadow ray walked to
 * where it leaves the domain (the volume is empty outside it). */
static double shadow_T(ref_ctx *c, const double u[3], const double L[3])
{
    ref_ray sr;
    memset(&sr, 0, sizeof sr);
    double t1 = INFINITY;
    for (int a = 0; a < 3; a++) {
        double hi = c->n[a] - 1;
        sr.u0[a] = u[a];
        sr.du[a] = L[a] / c->sp[a];
        if (sr.du[a] > 0.0) t1 = fmin(t1, (hi - u[a]) / sr.du[a]);
        else if (sr.du[a] < 0.0) t1 = fmin(t1, (0.0 - u[a]) / sr.du[a]);
    }
    if (!(t1 > 0.0) || isinf(t1)) return 1.0;
    sr.t_len = t1;
    sr.dist_per_t = 1.0 / c->unit_world; /* L is a unit world vector: t is world distance */
    sr.T = 1.0;
    sr.shadow = 1;
    sr.evals_start = c->shadow_evals;
    walk(c, &sr);
    return sr.T;
}

/* The barycentric interpolant through f[0..n) at Chebyshev-Lobatto nodes x (ascending, n = 9 or
 * 5: weights (-1)^j, halved at the ends), at t in [-1,1]. */
static double cl_interp(const double *x, const double *f, int n, int xstep, double t)
{
    double num = 0.0, den = 0.0;
    for (int j = 0; j < n; j++) {
        double d = t - x[j * xstep];
        if (d == 0.0) return f[j];
        double w = ((j & 1) ? -1.0 : 1.0) * (j == 0 || j == n - 1 ? 0.5 : 1.0) / d;
        num += w * f[j];
        den += w;
    }
    return num / den;
}

/* Builds the T_l intervals over [sa,sb] of segment g: T_l by shadow rays at the 9 nodes of an
 * interval; accepted when the 5-node interpolant misses the other 4 nodes by at most tol_shadow
 * (the 9-node interpolant is far better than that on a smooth T_l), else bisected. */
static void tl_build(ref_ctx *c, const ref_seg *g, double sa, double sb, int depth)
{
    const ref_rule *R = &c->rule;
    ref_tl_interval iv;
    double half = 0.5 * (sb - sa), mid = 0.5 * (sa + sb), est = 0.0;
    iv.a = sa;
    iv.b = sb;
    for (int j = 0; j < 9; j++) {
        double u[3], s = mid + half * R->x9[j];
        for (int a = 0; a < 3; a++) u[a] = g->ci[a] + clamp01(g->x0[a] + s * g->dx[a]);
        for (unsigned l = 0; l < c->model.lights; l++) iv.T[l][j] = shadow_T(c, u, c->model.L[l]);
    }
    for (unsigned l = 0; l < c->model.lights; l++) {
        double f5[5];
        for (int j = 0; j < 5; j++) f5[j] = iv.T[l][2 * j];
        for (int j = 1; j < 9; j += 2)
            est = fmax(est, fabs(iv.T[l][j] - cl_interp(R->x9, f5, 5, 2, R->x9[j])));
    }
    if (est <= c->tol_shadow || depth >= REF_TL_DEPTH || c->tl.n + 2 > REF_TL_INTERVALS ||
        !(half > 4.0 * DBL_EPSILON * fmax(1.0, fabs(mid)))) {
        c->tl.iv[c->tl.n++] = iv;
        return;
    }
    tl_build(c, g, sa, mid, depth + 1);
    tl_build(c, g, mid, sb, depth + 1);
}

/* T_l at segment parameter s from the intervals (the one holding s, the nearest at the ends). */
static double tl_eval(const ref_ctx *c, unsigned l, double s)
{
    int i = 0;
    while (i + 1 < c->tl.n && s > c->tl.iv[i].b) i++;
    const ref_tl_interval *iv = &c->tl.iv[i];
    double t = (s - 0.5 * (iv->a + iv->b)) / (0.5 * (iv->b - iv->a));
    t = t < -1.0 ? -1.0 : t > 1.0 ? 1.0 : t;
    return clamp01(cl_interp(c->rule.x9, iv->T[l], 9, 1, t));
}

/* The integrand's colour part at the point p (segment parameter s): the shaded colour, T_l
 * from the intervals of the piece. */
static void lit_colour(ref_ctx *c, const ref_ray *r, const lit_point *p, double s, double out[3])
{
    double T[QVR_MAX_LIGHTS] = { 1.0, 1.0 };
    if (c->scatter)
        for (unsigned l = 0; l < c->model.lights; l++) T[l] = tl_eval(c, l, s);
    ref_shade_color(&c->model, p->col, p->g, r->V, T, out);
}

/* Adaptive integration of emission and optical depth over [sa,sb] (one TF piece): the nested
 * Clenshaw-Curtis pair on the integrand c'(s) sigma(s) exp(-tau(s)) with tau at the nodes from the
 * integration matrix. Accepted when T (max_ch |E9 - E5| + |phi9 - phi5|) is within the leaf's share
 * of the tolerance, plus what the shadow rays' own error can change (gain * tol_shadow per unit
 * of optical depth), which refinement cannot remove. */
static void lit_adapt(ref_ctx *c, ref_ray *r, const ref_seg *g, const tf_lin *L, double sa,
                      double sb, int depth)
{
    const ref_rule *R = &c->rule;
    double half = 0.5 * (sb - sa), mid = 0.5 * (sa + sb), scale = g->length * half;
    double sig[9], col[9][3];
    for (int j = 0; j < 9; j++) {
        lit_point p;
        lit_eval(c, g, L, mid + half * R->x9[j], c->grad != NULL, &p);
        sig[j] = p.sigma;
        if (p.sigma > 0.0) lit_colour(c, r, &p, mid + half * R->x9[j], col[j]);
        else col[j][0] = col[j][1] = col[j][2] = 0.0;
    }
    c->evals += 9;
    double dt9 = 0.0, dt5 = 0.0, E9[3] = { 0.0, 0.0, 0.0 }, E5[3] = { 0.0, 0.0, 0.0 };
    for (int j = 0; j < 9; j++) {
        dt9 += R->w9[j] * sig[j];
        if (!(sig[j] > 0.0)) continue;
        double tj = 0.0;
        for (int i = 0; i < 9; i++) tj += R->m9[j][i] * sig[i];
        double wt = R->w9[j] * sig[j] * exp(-scale * tj);
        for (int ch = 0; ch < 3; ch++) E9[ch] += wt * col[j][ch];
    }
    for (int j = 0; j < 5; j++) {
        dt5 += R->w5[j] * sig[2 * j];
        if (!(sig[2 * j] > 0.0)) continue;
        double tj = 0.0;
        for (int i = 0; i < 5; i++) tj += R->m5[j][i] * sig[2 * i];
        double wt = R->w5[j] * sig[2 * j] * exp(-scale * tj);
        for (int ch = 0; ch < 3; ch++) E5[ch] += wt * col[2 * j][ch];
    }
    dt9 = fmax(0.0, dt9 * scale);
    dt5 = fmax(0.0, dt5 * scale);
    double de = 0.0, emax = 0.0;
    for (int ch = 0; ch < 3; ch++) {
        E9[ch] = fmax(0.0, E9[ch] * scale);
        E5[ch] *= scale;
        de = fmax(de, fabs(E9[ch] - E5[ch]));
        emax = fmax(emax, E9[ch]);
    }
    double p9 = phi(dt9), err = r->T * (de + fabs(p9 - phi(dt5)));
    double allowed = c->tol_q * (sb - sa) * g->t_share +
                     r->T * dt9 * c->shadow_gain * 2.0 * c->tol_shadow;
    double noise = 64.0 * DBL_EPSILON * r->T * (emax + p9 + dt9);
    if (err <= allowed || err <= noise || lit_refine_stop(c, r, depth, half, mid, c->evals)) {
        ea_accumulate(c, r, E9, dt9);
        return;
    }
    lit_adapt(c, r, g, L, sa, mid, depth + 1);
    if (!r->done) lit_adapt(c, r, g, L, mid, sb, depth + 1);
}

static void lit_segment(ref_ctx *c, ref_ray *r, int vlo, int vhi, const ref_seg *g)
{
    if (lit_transparent(c, vlo, vhi)) return;
    double split[3 * QVR_TF2D_VALUE_NODES + 4];
    int ns = lit_splits(c, vlo, vhi, g, split);
    for (int i = 0; i + 1 < ns && !r->done; i++) {
        double sa = split[i], sb = split[i + 1];
        if (!(sb > sa)) continue;
        tf_lin L;
        if (!c->t2) {
            L = tf_piece(c, vlo == vhi ? (double)vlo : cubic(g->k, 0.5 * (sa + sb)));
            if (!L.alpha_varies && !(lin_alpha(c, &L, L.f0) > 0.0)) continue; /* transparent */
        }
        if (c->scatter) {
            c->tl.n = 0;
            tl_build(c, g, sa, sb, 0);
        }
        lit_adapt(c, r, g, c->t2 ? NULL : &L, sa, sb, 0);
    }
}

static void trace(ref_ctx *c, const double o[3], const double d[3], double out[4])
{
    ref_ray r;
    out[0] = out[1] = out[2] = out[3] = 0.0;
    if (!ray_setup(c, o, d, &r)) return;
    if (c->method == QVR_METHOD_MIP) {
        if (r.t_len > 0.0) walk(c, &r);
        if (!r.mip_seen) { /* the ray touches the domain in a point (or a flat domain) */
            r.mip = field_at(c, r.u0);
            c->evals++;
        }
        tf_lin L = tf_piece(c, r.mip);
        double a = lin_alpha(c, &L, r.mip);
        for (int ch = 0; ch < 3; ch++) out[ch] = lin_colour(&L, ch, r.mip) * a;
        out[3] = a;
        return;
    }
    if (c->lit) {
        double len = sqrt(dot3(d, d));
        for (int a = 0; a < 3; a++) r.V[a] = -d[a] / len;
    }
    if (r.t_len > 0.0) walk(c, &r);
    if (c->method == QVR_METHOD_SABELLA) {
        double A = phi(r.tau), B = A / c->tau_s;
        if (c->sab_exposure != 1.0) B *= c->sab_exposure;
        out[0] = out[1] = out[2] = B < 1.0 ? B : 1.0;
        out[3] = A;
    } else {
        for (int ch = 0; ch < 3; ch++) out[ch] = clamp01(r.c[ch]);
        out[3] = phi(r.tau);
    }
}

/* ---- camera ------------------------------------------------------------------------------ */

/* sin and cos of a Q16.16 angle in degrees: exact reduction modulo 360 and to [-45, 45]. */
void ref_sincos_deg_q16(qvr_q16 deg, double *s, double *co)
{
    const int64_t full = 360LL * 65536, quarter = 90LL * 65536;
    int64_t a = (int64_t)deg % full;
    if (a < 0) a += full;
    int q = (int)(a / quarter);
    int64_t rem = a - q * quarter;
    if (rem > quarter / 2) { rem -= quarter; q++; }
    double x = (double)rem / 65536.0 * (REF_PI / 180.0), sx = sin(x), cx = cos(x);
    switch (q & 3) {
    case 0: *s = sx; *co = cx; break;
    case 1: *s = cx; *co = -sx; break;
    case 2: *s = -sx; *co = -cx; break;
    default: *s = -cx; *co = sx; break;
    }
}

/* ---- camera ------------------------------------------------------------------------------ */

void ref_camera_setup(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                      ref_camera *k)
{
    double r2 = 0.0, smaxs = 0.0;
    uint32_t n[3] = { vol->nx, vol->ny, vol->nz };
    for (int a = 0; a < 3; a++) {
        double sp = vol->spacing[a] / 65536.0;
        smaxs = fmax(smaxs, sp);
        double ext = (n[a] - 1) * sp;
        r2 += ext * ext;
    }
    double R = r2 > 0.0 ? 0.5 * sqrt(r2) : 0.5 * smaxs;
    double sa, ca, se, ce;
    ref_sincos_deg_q16(cam->azimuth_deg, &sa, &ca);
    ref_sincos_deg_q16(cam->elevation_deg, &se, &ce);
    k->persp = cam->projection == QVR_PERSPECTIVE;
    double fov = (cam->fov_deg ? cam->fov_deg / 65536.0 : 30.0) * (REF_PI / 180.0);
    k->tanh_fov = tan(0.5 * fov);
    k->dist = cam->distance_r ? cam->distance_r / 65536.0 * R
                              : (k->persp ? R / sin(0.5 * fov) : 2.0 * R);
    k->hview = cam->view_height_r ? cam->view_height_r / 65536.0 * R : 2.0 * R;
    k->eye[0] = k->dist * ce * sa; k->eye[1] = -k->dist * ce * ca; k->eye[2] = k->dist * se;
    k->fwd[0] = -ce * sa; k->fwd[1] = ce * ca; k->fwd[2] = -se;
    k->right[0] = k->fwd[1]; k->right[1] = -k->fwd[0]; k->right[2] = 0.0; /* forward x Z */
    double rn = sqrt(k->right[0] * k->right[0] + k->right[1] * k->right[1]);
    if (rn > 0.0) { k->right[0] /= rn; k->right[1] /= rn; }
    else { k->right[0] = ca; k->right[1] = sa; }
    k->up[0] = k->right[1] * k->fwd[2] - k->right[2] * k->fwd[1];
    k->up[1] = k->right[2] * k->fwd[0] - k->right[0] * k->fwd[2];
    k->up[2] = k->right[0] * k->fwd[1] - k->right[1] * k->fwd[0];
    k->W = cfg->width;
    k->H = cfg->height;
    k->aspect = k->W / k->H;
}

void ref_camera_ray(const ref_camera *k, uint32_t px, uint32_t py, double o[3], double d[3])
{
    double u = 2.0 * (px + 0.5) / k->W - 1.0, v = 1.0 - 2.0 * (py + 0.5) / k->H;
    for (int a = 0; a < 3; a++) {
        if (k->persp) {
            o[a] = k->eye[a];
            d[a] = k->fwd[a] + u * k->tanh_fov * k->aspect * k->right[a] + v * k->tanh_fov * k->up[a];
        } else {
            o[a] = k->eye[a] + u * (k->hview * k->aspect) / 2.0 * k->right[a] + v * (k->hview / 2.0) * k->up[a];
            d[a] = k->fwd[a];
        }
    }
}

/* ---- validation -------------------------------------------------------------------------- */

/* The same checks, in the same order, as the core: qvr_init (volume, then configuration),
 * qvr_set_tf, qvr_render (camera). */
static qvr_status check_volume(const qvr_volume *vol)
{
    if (!vol->voxels) return QVR_ERR_NULL;
    if (vol->type != QVR_VOXEL_U8 && vol->type != QVR_VOXEL_U16) return QVR_ERR_VOXEL_TYPE;
    if (vol->type == QVR_VOXEL_U16 && !QVR_ENABLE_U16) return QVR_ERR_VOXEL_TYPE;
    if (vol->nx < 1 || vol->nx > QVR_MAX_DIM || vol->ny < 1 || vol->ny > QVR_MAX_DIM ||
        vol->nz < 1 || vol->nz > QVR_MAX_DIM)
        return QVR_ERR_DIMS;
    int64_t lo = INT64_MAX, hi = 0;
    for (int a = 0; a < 3; a++) {
        int64_t sp = vol->spacing[a];
        if (sp <= 0 || sp > (int64_t)QVR_MAX_SPACING * 65536) return QVR_ERR_SPACING;
        if (sp < lo) lo = sp;
        if (sp > hi) hi = sp;
    }
#ifdef QVR_MAX_ANISOTROPY
    if (hi > lo * (int64_t)QVR_MAX_ANISOTROPY) return QVR_ERR_SPACING;
#endif
    return QVR_OK;
}

static qvr_status check_config(const qvr_render_config *cfg)
{
    if (cfg->width < 1 || cfg->width > QVR_MAX_IMAGE_DIM || cfg->height < 1 ||
        cfg->height > QVR_MAX_IMAGE_DIM)
        return QVR_ERR_IMAGE_SIZE;
    if (cfg->strip_rows < 1 || cfg->strip_rows > cfg->height) return QVR_ERR_STRIP;
    if ((unsigned)cfg->format > (unsigned)QVR_PIXEL_RGBA16) return QVR_ERR_FORMAT;
    if ((unsigned)cfg->method > (unsigned)QVR_METHOD_MIP ||
        (unsigned)cfg->integration > (unsigned)QVR_INTEGRATE_CELL ||
        (unsigned)cfg->order > (unsigned)QVR_ORDER_BACK_TO_FRONT)
        return QVR_ERR_PARAM;
    if ((cfg->integration == QVR_INTEGRATE_CELL && !QVR_ENABLE_CELL) ||
        (cfg->method == QVR_METHOD_MIP && !QVR_ENABLE_MIP) ||
        (cfg->method == QVR_METHOD_SABELLA && !QVR_ENABLE_SABELLA) ||
        (cfg->order == QVR_ORDER_BACK_TO_FRONT && !QVR_ENABLE_B2F) ||
        (cfg->dither && !QVR_ENABLE_DITHER))
        return QVR_ERR_PARAM;
    if (cfg->step < 64 || cfg->step > 262144) return QVR_ERR_PARAM; /* [1/1024, 4] */
    /* unit distance: 0 = default 1, else [1/16, 1024] */
    if (cfg->unit_distance != 0 && (cfg->unit_distance < 4096 || cfg->unit_distance > 1024 * 65536))
        return QVR_ERR_PARAM;
    if (cfg->ert < 1 || cfg->ert > 65536) return QVR_ERR_PARAM; /* (0, 1] */
    /* Sabella gamma in [0.1, 8], tau in [1e-3, 1e3] (raw: the smallest values >= the bounds) */
    if (cfg->method == QVR_METHOD_SABELLA &&
        (cfg->sabella_gamma < 6554 || cfg->sabella_gamma > 8 * 65536 || cfg->sabella_tau < 66 ||
         cfg->sabella_tau > 1000 * 65536))
        return QVR_ERR_PARAM;
    /* Sabella exposure: 0 = default 1, else [1/1024, 1024], Sabella only */
    if (cfg->sabella_exposure != 0 &&
        (!QVR_ENABLE_SABELLA || cfg->method != QVR_METHOD_SABELLA || cfg->sabella_exposure < 64 ||
         cfg->sabella_exposure > (1 << 26)))
        return QVR_ERR_PARAM;
    /* shading, scattering, 2D TFs: emission-absorption by ray casting, every field of the three
     * in range (read only when one of them is on), a 2D TF not pre-integrated */
    if (cfg->shade || cfg->scatter || cfg->tf2d) {
        if (!QVR_ENABLE_SHADE || (cfg->tf2d && !QVR_ENABLE_TF2D)) return QVR_ERR_PARAM;
        if (cfg->method != QVR_METHOD_EMISSION_ABSORPTION) return QVR_ERR_PARAM;
        if ((unsigned)cfg->gradient > (unsigned)QVR_GRADIENT_SOBEL ||
            (unsigned)cfg->normals > (unsigned)QVR_NORMALS_PRECOMPUTED)
            return QVR_ERR_PARAM;
        if (cfg->light_count < 1 || cfg->light_count > QVR_MAX_LIGHTS) return QVR_ERR_PARAM;
        for (uint32_t l = 0; l < cfg->light_count; l++)
            if (cfg->lights[l].elevation_deg < -90 * 65536 || cfg->lights[l].elevation_deg > 90 * 65536)
                return QVR_ERR_PARAM;
        if (cfg->ambient < 0 || cfg->ambient > 65536 || cfg->diffuse < 0 || cfg->diffuse > 65536 ||
            cfg->specular < 0 || cfg->specular > 65536 || cfg->shininess < 65536 ||
            cfg->shininess > QVR_SHININESS_MAX)
            return QVR_ERR_PARAM;
        if (cfg->albedo < 0 || cfg->albedo > 65536 || cfg->light_grid_log2 > QVR_LIGHT_GRID_LOG2_MAX)
            return QVR_ERR_PARAM;
        if (cfg->tf2d && cfg->integration == QVR_INTEGRATE_PREINT) return QVR_ERR_PARAM;
    }
    return QVR_OK;
}

/* The 2D TF: a table only with cfg->tf2d (and cfg->tf2d only with a table), its fields in
 * range. */
static qvr_status check_tf2d(const qvr_render_config *cfg, const qvr_tf2d *t2)
{
    if (!cfg->tf2d || !t2) return QVR_ERR_STATE;
    if (!t2->rgba || t2->gmag_max == 0 || t2->gmag_max > 65536u * 256u) return QVR_ERR_TF;
    return QVR_OK;
}

static qvr_status check_tf(const qvr_tf_point *tf, size_t n)
{
    if (n < 1 || n > QVR_MAX_TF_POINTS) return QVR_ERR_TF;
    for (size_t i = 0; i < n; i++) {
        if (tf[i].r > 65536 || tf[i].g > 65536 || tf[i].b > 65536 || tf[i].a > 65536)
            return QVR_ERR_TF;
        if (i > 0 && tf[i].value < tf[i - 1].value) return QVR_ERR_TF; /* equal: a step */
        if (tf[i].value > (65536u << 8)) return QVR_ERR_TF;
    }
    return QVR_OK;
}

static qvr_status check_camera(const qvr_camera *cam)
{
    if (cam->projection != QVR_ORTHOGRAPHIC && cam->projection != QVR_PERSPECTIVE)
        return QVR_ERR_CAMERA;
    if (cam->projection == QVR_PERSPECTIVE && !QVR_ENABLE_PERSPECTIVE) return QVR_ERR_PARAM;
    if (cam->projection == QVR_PERSPECTIVE && cam->fov_deg != 0 &&
        (cam->fov_deg < 65536 || cam->fov_deg > 170 * 65536))
        return QVR_ERR_CAMERA;
    if (cam->distance_r < 0) return QVR_ERR_CAMERA;
    /* view height: 0 = default 2, else (0, 1024] */
    if (cam->view_height_r < 0 || cam->view_height_r > 1024 * 65536) return QVR_ERR_CAMERA;
    return QVR_OK;
}

/* ---- set-up and the pixel loop ----------------------------------------------------------- */

static int build_tables(ref_ctx *c)
{
    int F = c->vmax;
    c->nz_prefix = malloc((size_t)(F + 1) * sizeof(int));
    c->ctrl_lt = malloc((size_t)(F + 1) * sizeof(int));
    c->ctrl_le = malloc((size_t)(F + 1) * sizeof(int));
    char *nz = calloc((size_t)F + 1, 1);
    if (!c->nz_prefix || !c->ctrl_lt || !c->ctrl_le || !nz) {
        free(nz);
        return 0;
    }
    /* alpha is not 0 somewhere on [j, j+1] iff it is at an end or at a control point inside */
    for (int j = 0; j < F; j++) {
        tf_lin a = tf_piece(c, (double)j), b = tf_piece(c, (double)j + 1.0);
        /* left limit at j+1 matters too: evaluate the piece of [j, j+1)'s end with a's line */
        if (lin_alpha(c, &a, (double)j) > 0.0 || lin_alpha(c, &a, (double)j + 1.0) > 0.0 ||
            lin_alpha(c, &b, (double)j + 1.0) > 0.0)
            nz[j] = 1;
    }
    /* a control point with alpha > 0 marks the bin(s) holding it (both, if on a bin edge: it
     * may be the left limit of a step) */
    for (int p = 0; p < c->tf_n; p++) {
        double fl = floor(c->tv[p]);
        if (!(c->ta[p] > 0.0) || fl > F) continue;
        if (fl < F) nz[(int)fl] = 1;
        if (fl == c->tv[p] && fl >= 1.0) nz[(int)fl - 1] = 1;
    }
    c->nz_prefix[0] = 0;
    for (int b = 1; b <= F; b++) c->nz_prefix[b] = c->nz_prefix[b - 1] + nz[b - 1];
    free(nz);
    for (int b = 0; b <= F; b++) {
        c->ctrl_le[b] = tf_upper(c, (double)b);
        int lo = 0, hi = c->tf_n;
        while (lo < hi) {
            int m = (lo + hi) / 2;
            if (c->tv[m] < (double)b) lo = m + 1; else hi = m;
        }
        c->ctrl_lt[b] = lo;
    }
    return 1;
}

/* The lit path's set-up: gradients (shading, 2D TFs), the model, the 2D TF's transparent value
 * nodes and the shadow rays' tolerance. 0 when out of memory. */
static int lit_setup(ref_ctx *c, const qvr_volume *vol, const qvr_render_config *cfg,
                     const ref_camera *k, const qvr_tf2d *t2, double tol)
{
    c->shade = cfg->shade;
    c->scatter = cfg->scatter;
    ref_shade_setup(cfg, k, &c->model);
    if (cfg->shade || t2) {
        c->grad = ref_gradient_volume(vol, cfg->gradient);
        if (!c->grad) return 0;
    }
    c->t2 = t2;
    if (t2) {
        c->t2_vstep = vol->type == QVR_VOXEL_U8 ? 1.0 : 256.0;
        c->t2_nz_prefix[0] = 0;
        for (unsigned i = 0; i < QVR_TF2D_VALUE_NODES; i++) {
            int nz = 0;
            for (unsigned j = 0; j < QVR_TF2D_GRAD_NODES && !nz; j++)
                nz = t2->rgba[4 * ((size_t)i + QVR_TF2D_VALUE_NODES * j) + 3] != 0;
            c->t2_nz_prefix[i + 1] = c->t2_nz_prefix[i] + nz;
        }
    }
    /* dc'/dT_l <= a (kd + ks) shaded, a unshaded; all lights: times their count. T_l's error,
     * the shadow ray's (tol_shadow) plus the interpolation's (tol_shadow), then moves a pixel by
     * at most shadow_gain * 2 tol_shadow <= tol/8, and the leaves' allowance for it
     * (lit_adapt) adds at most as much again. */
    c->shadow_gain = cfg->scatter ? c->model.albedo * c->model.lights *
                                        (cfg->shade ? c->model.kd + c->model.ks : 1.0)
                                  : 0.0;
    c->tol_shadow = tol / (16.0 * fmax(1.0, c->shadow_gain));
    return 1;
}

static void ctx_free(ref_ctx *c)
{
    free(c->nz_prefix); free(c->ctrl_lt); free(c->ctrl_le); free(c->grad); free(c);
}

/* Checks the arguments as the core would and builds the context (with the camera in *k);
 * NULL with *st set on bad arguments or no memory, and NULL with *st = QVR_OK for a volume
 * without cells (it renders empty). force_lit: the lit path even for an unlit cfg (shadow rays
 * for ref_light_transmittance). */
static ref_ctx *ctx_create(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                           const qvr_camera *cam, const qvr_render_config *cfg,
                           const ref_options *opts, int force_lit, ref_camera *k, double *tol_out,
                           qvr_status *st_out)
{
    const qvr_tf2d *t2 = opts ? opts->tf2d : NULL;
    qvr_status st = check_volume(vol);
    if (st == QVR_OK) st = check_config(cfg);
    if (st == QVR_OK && (t2 || cfg->tf2d)) st = check_tf2d(cfg, t2);
    else if (st == QVR_OK) st = tf ? check_tf(tf, tf_n) : QVR_ERR_NULL;
    if (st == QVR_OK) st = cam ? check_camera(cam) : QVR_ERR_NULL;
    double tol = REF_DEFAULT_TOLERANCE;
    if (st == QVR_OK && opts) {
        if (!(opts->tolerance >= 0.0) || isinf(opts->tolerance)) st = QVR_ERR_PARAM;
        if (opts->tolerance > 0.0) tol = opts->tolerance;
        if (tol < REF_MIN_TOLERANCE) tol = REF_MIN_TOLERANCE;
    }
    *st_out = st;
    *tol_out = tol;
    if (st != QVR_OK || vol->nx < 2 || vol->ny < 2 || vol->nz < 2) return NULL;
    ref_ctx *c = calloc(1, sizeof *c);
    if (!c) {
        *st_out = QVR_ERR_MEM;
        return NULL;
    }
    c->n[0] = (int)vol->nx; c->n[1] = (int)vol->ny; c->n[2] = (int)vol->nz;
    c->stride[0] = 1;
    c->stride[1] = vol->nx;
    c->stride[2] = (size_t)vol->nx * vol->ny;
    if (vol->type == QVR_VOXEL_U8) { c->v8 = vol->voxels; c->vmax = 255; }
    else { c->v16 = vol->voxels; c->vmax = 65535; }
    double smin = INFINITY;
    for (int a = 0; a < 3; a++) {
        c->sp[a] = vol->spacing[a] / 65536.0;
        smin = fmin(smin, c->sp[a]);
    }
    if (!t2) tf_load(c, tf, tf_n);
    c->method = cfg->method;
    c->unit_world = (cfg->unit_distance ? cfg->unit_distance / 65536.0 : 1.0) * smin;
    c->gamma = cfg->sabella_gamma / 65536.0;
    c->gamma_is_one = cfg->sabella_gamma == 65536;
    c->tau_s = cfg->sabella_tau / 65536.0;
    c->sigma_max = 16.0 * log(2.0);
    c->f_clamp = c->tau_s > c->sigma_max ? c->vmax * pow(c->sigma_max / c->tau_s, 1.0 / c->gamma)
                                          : INFINITY;
    c->sab_exposure = cfg->sabella_exposure ? cfg->sabella_exposure / 65536.0 : 1.0;
    c->sab_wgt = fmax(1.0, c->sab_exposure / c->tau_s);
    c->tol_q = tol / 2.0;
    c->t_term = tol / 8.0;
    rule_init(&c->rule);
    ref_camera_setup(vol, cam, cfg, k);
    c->lit = force_lit ||
             (cfg->method == QVR_METHOD_EMISSION_ABSORPTION && (cfg->shade || cfg->scatter || t2));
    if ((c->lit && !lit_setup(c, vol, cfg, k, t2, tol)) || (!t2 && !build_tables(c))) {
        ctx_free(c);
        *st_out = QVR_ERR_MEM;
        return NULL;
    }
    return c;
}

static void ctx_report(const ref_ctx *c, ref_options *opts, double tol)
{
    if (opts) {
        opts->evaluations = c->evals + c->shadow_evals;
        opts->rays_over_budget = c->budget_rays;
    }
    if (c->budget_rays)
        fprintf(stderr, "qvr reference: %llu rays used up the refinement budget; their error may "
                        "exceed the tolerance %g\n", c->budget_rays, tol);
}

qvr_status ref_render(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                          const qvr_camera *cam, const qvr_render_config *cfg, double *rgba,
                          ref_options *opts)
{
    if (!rgba || !vol || !cfg) return QVR_ERR_NULL;
    qvr_status st;
    ref_camera k;
    double tol;
    ref_ctx *c = ctx_create(vol, tf, tf_n, cam, cfg, opts, 0, &k, &tol, &st);
    if (!c) {
        if (st == QVR_OK) {
            /* qvr.h: a volume with a single voxel along an axis has no cells and renders empty */
            memset(rgba, 0, (size_t)cfg->width * cfg->height * 4 * sizeof *rgba);
            if (opts) { opts->evaluations = 0; opts->rays_over_budget = 0; }
        }
        return st;
    }
    for (uint32_t py = 0; py < cfg->height; py++)
        for (uint32_t px = 0; px < cfg->width; px++) {
            double o[3], d[3];
            ref_camera_ray(&k, px, py, o, d);
            trace(c, o, d, rgba + 4 * ((size_t)py * cfg->width + px));
        }
    ctx_report(c, opts, tol);
    ctx_free(c);
    return QVR_OK;
}

qvr_status ref_light_transmittance(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                                   const qvr_camera *cam, const qvr_render_config *cfg,
                                   const double *u, size_t n, double *T, ref_options *opts)
{
    if (!vol || !cfg || (n && (!u || !T))) return QVR_ERR_NULL;
    if (cfg->method != QVR_METHOD_EMISSION_ABSORPTION || cfg->light_count < 1 ||
        cfg->light_count > QVR_MAX_LIGHTS)
        return QVR_ERR_PARAM;
    qvr_status st;
    ref_camera k;
    double tol;
    ref_ctx *c = ctx_create(vol, tf, tf_n, cam, cfg, opts, 1, &k, &tol, &st);
    if (!c) {
        for (size_t i = 0; st == QVR_OK && i < n * cfg->light_count; i++) T[i] = 1.0;
        return st;
    }
    c->tol_shadow = tol;
    for (size_t i = 0; i < n; i++) {
        double p[3];
        for (int a = 0; a < 3; a++) p[a] = fmin(fmax(u[3 * i + (size_t)a], 0.0), c->n[a] - 1.0);
        for (unsigned l = 0; l < cfg->light_count; l++)
            T[i * cfg->light_count + l] = shadow_T(c, p, c->model.L[l]);
    }
    ctx_report(c, opts, tol);
    ctx_free(c);
    return QVR_OK;
}
