/*
 * bounds.c - the per-pixel tolerance of the fixed-point image against the double reference.
 * The derivation is in README.md ("The bound"); the code follows it term by term:
 *
 *   tol = arith + min(1, disc + table + geom)
 *
 *   arith  the core's rounding (src/qvr_raycast.c, qvr_tf.c, qvr_render.c): per step the optical
 *          depth is truncated to UQ6.26, exp(-x) is off by <= 4 LSB of 2^-31, the compositing
 *          products are floored; sigma table entries carry the -ln error; the per-sample length
 *          ds (UQ16.16) and the cell scheme's k (UQ16.16) and mean-sigma division are relative
 *          errors of the optical depth. See stress_arith().
 *   disc   the scheme's discretisation: each uniform sample stands for a segment of length
 *          <= h, so the value it samples is within grad*h of every point it represents and its
 *          extinction within omega_sigma(grad*h); the cell scheme's linear interpolant is within
 *          lin_dev of the field. Optical-depth error delta <= L * omega_sigma(df); colour error
 *          <= omega_c(df) + 4 delta.
 *   table  the core's TF tables (knots 1 value apart for u8, 16 for u16, linear between) against
 *          the exact TF of qvr.h: L * sigma error and the colour error, measured on the data range;
 *          plus the per-step opacity table's interpolation (uniform scheme).
 *   geom   the ray's chord length can change by dlen when the ray moves by the core's
 *          position error (stress_pixel_ray): sigma_max * dlen.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stress.h"

/* Channel ch (0..2 colour, 3 alpha) of the exact TF at value f, as the reference defines it:
 * alpha clamped to 1 - 2^-16 at the control points, then linear; constant beyond the ends. */
static double tf_exact(const qvr_tf_point *tf, size_t n, double f, int ch)
{
#define CH(p) (ch == 0 ? (p).r : ch == 1 ? (p).g : ch == 2 ? (p).b : ((p).a > 65535u ? 65535u : (p).a))
    if (f <= tf[0].value / 256.0 || n == 1) return CH(tf[0]) / 65536.0;
    if (f >= tf[n - 1].value / 256.0) return CH(tf[n - 1]) / 65536.0;
    size_t lo = 0, hi = n - 1;                 /* tf[lo].value <= f < tf[hi].value */
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (tf[mid].value / 256.0 <= f) lo = mid; else hi = mid;
    }
    double v0 = tf[lo].value / 256.0, v1 = tf[hi].value / 256.0;
    if (v1 <= v0) return CH(tf[hi]) / 65536.0;
    double w = (f - v0) / (v1 - v0);
    return ((1 - w) * CH(tf[lo]) + w * CH(tf[hi])) / 65536.0;
#undef CH
}

double stress_tf_channel(const stress_scene *s, double f, int ch)
{
    return tf_exact(s->tf, s->tf_n, f, ch);
}

/* Extinction per unit distance at value f, as qvr.h defines it. */
double stress_sigma_at(const stress_scene *s, double f)
{
    if (s->cfg.method == QVR_METHOD_SABELLA) {
        double fmx = s->vol.type == QVR_VOXEL_U8 ? 255.0 : 65535.0;
        if (f <= 0) return 0;
        /* qvr.h: Sabella's extinction is min(tau rho^gamma, 16 ln 2), as the EA clamp */
        double sg = (s->cfg.sabella_tau / 65536.0) * pow(f / fmx, s->cfg.sabella_gamma / 65536.0);
        return fmin(sg, 16.0 * 0.69314718055994530942);
    }
    return -log1p(-tf_exact(s->tf, s->tf_n, f, 3));
}

/* The core's table at knot position i (value i*knot), per its documented design (qvr_tf.c):
 * channels interpolated between control points and rounded to UQ16.16, alpha clamped to
 * 65535, sigma = -ln(1 - alpha), colour to UQ1.15. Sabella: sigma = tau (v/f_max)^gamma at the
 * knot's value v (the convention; the table is meant to sample it). */
static void core_knot(const stress_scene *s, double v, double out[5])
{
    /* out: sigma, r, g, b, alpha */
    if (s->cfg.method == QVR_METHOD_SABELLA) {
        out[0] = stress_sigma_at(s, v);
        out[1] = out[2] = out[3] = out[4] = 0;
        return;
    }
    const qvr_tf_point *p = s->tf;
    size_t n = s->tf_n;
    uint32_t vr = (uint32_t)floor(v * 256 + 0.5);
    double ch[4];
    for (int c = 0; c < 4; c++) {
        double x;
        if (vr <= p[0].value || n == 1) x = c == 0 ? p[0].r : c == 1 ? p[0].g : c == 2 ? p[0].b : p[0].a;
        else if (vr >= p[n - 1].value) x = c == 0 ? p[n - 1].r : c == 1 ? p[n - 1].g : c == 2 ? p[n - 1].b : p[n - 1].a;
        else {
            size_t i = 0;
            while (i + 1 < n && p[i + 1].value <= vr) i++;
            double ca = c == 0 ? p[i].r : c == 1 ? p[i].g : c == 2 ? p[i].b : p[i].a;
            double cb = c == 0 ? p[i + 1].r : c == 1 ? p[i + 1].g : c == 2 ? p[i + 1].b : p[i + 1].a;
            double w = (double)(vr - p[i].value) / (double)(p[i + 1].value - p[i].value);
            x = floor(ca + (cb - ca) * w + 0.5);
        }
        ch[c] = x;
    }
    double a = ch[3] > 65535 ? 65535 : ch[3];
    out[0] = -log1p(-a / 65536.0);
    for (int c = 0; c < 3; c++) out[1 + c] = floor((ch[c] + 1) / 2) / 32768.0;
    out[4] = a / 65536.0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The table error over the data's value range: max |core table - exact| sampled at the knots,
 * the control points and 16 points per knot interval, plus a margin for between the samples:
 * the exact function's spread over 1/16 interval and 1/16 of the largest knot-to-knot step. */
static void table_errors(stress_bounds *b, const stress_scene *s)
{
    double knot = s->vol.type == QVR_VOXEL_U8 ? 1.0 : 65536.0 / (1 << QVR_TF16_LOG2);
    long k0 = (long)floor(b->vmin / knot), k1 = (long)ceil(b->vmax / knot);
    if (k1 == k0) k1 = k0 + 1;
    double e_sig = 0, e_col = 0, e_alp = 0, step_sig = 0, step_col = 0, step_alp = 0;
    double prev[5], cur[5];
    bool mip = s->cfg.method == QVR_METHOD_MIP;
    core_knot(s, k0 * knot, prev);
    for (long k = k0; k < k1; k++) {
        core_knot(s, (k + 1) * knot, cur);
        step_sig = fmax(step_sig, fabs(cur[0] - prev[0]));
        step_alp = fmax(step_alp, fabs(cur[4] - prev[4]));
        for (int c = 1; c < 4; c++) step_col = fmax(step_col, fabs(mip ? cur[c] * cur[4] - prev[c] * prev[4] : cur[c] - prev[c]));
        for (int j = 0; j <= 16; j++) {
            double w = j / 16.0, f = (k + w) * knot;
            if (f < b->vmin - knot || f > b->vmax + knot) continue;
            double sm = prev[0] + (cur[0] - prev[0]) * w;
            e_sig = fmax(e_sig, fabs(sm - stress_sigma_at(s, f)));
            double am = prev[4] + (cur[4] - prev[4]) * w, ae = tf_exact(s->tf, s->tf_n, f, 3);
            e_alp = fmax(e_alp, fabs(am - ae));
            for (int c = 0; c < 3; c++) {
                double cm = prev[1 + c] + (cur[1 + c] - prev[1 + c]) * w, ce = tf_exact(s->tf, s->tf_n, f, c);
                e_col = fmax(e_col, mip ? fabs(cm * am - ce * ae) : fabs(cm - ce));
            }
        }
        memcpy(prev, cur, sizeof prev);
    }
    /* control points inside the range: the exact function's kinks */
    for (size_t i = 0; i < s->tf_n; i++) {
        double f = s->tf[i].value / 256.0;
        if (f < b->vmin || f > b->vmax) continue;
        long k = (long)floor(f / knot);
        double a[5], c5[5];
        core_knot(s, k * knot, a);
        core_knot(s, (k + 1) * knot, c5);
        double w = f / knot - k;
        e_sig = fmax(e_sig, fabs(a[0] + (c5[0] - a[0]) * w - stress_sigma_at(s, f)));
    }
    double mg_sig = stress_omega(b, b->sig, knot / 16) + step_sig / 16;
    double mg_alp = stress_omega(b, b->alp, knot / 16) + step_alp / 16;
    double mg_col = step_col / 16;
    for (int c = 0; c < 3; c++) mg_col = fmax(mg_col, stress_omega(b, b->col[c], knot / 16) + step_col / 16);
    b->knot_sigma_step = step_sig;
    b->table_sigma_err = e_sig + mg_sig;
    b->table_col_err = e_col + mg_col;
    b->table_alp_err = e_alp + mg_alp;
}

void stress_bounds_init(stress_bounds *b, const stress_scene *s)
{
    memset(b, 0, sizeof *b);
    const qvr_volume *v = &s->vol;
    uint32_t n[3] = {v->nx, v->ny, v->nz};
    double lo_v = 1e300, hi_v = -1e300, D[3] = {0, 0, 0}, lin = 0, crange = 0;
    for (uint32_t k = 0; k < n[2]; k++)
        for (uint32_t j = 0; j < n[1]; j++)
            for (uint32_t i = 0; i < n[0]; i++) {
                double f = stress_voxel(v, i, j, k);
                lo_v = fmin(lo_v, f);
                hi_v = fmax(hi_v, f);
                if (i + 1 < n[0]) D[0] = fmax(D[0], fabs(stress_voxel(v, i + 1, j, k) - f));
                if (j + 1 < n[1]) D[1] = fmax(D[1], fabs(stress_voxel(v, i, j + 1, k) - f));
                if (k + 1 < n[2]) D[2] = fmax(D[2], fabs(stress_voxel(v, i, j, k + 1) - f));
                if (i + 1 < n[0] && j + 1 < n[1] && k + 1 < n[2]) {
                    /* |f''| along a unit direction <= |f_xy| + |f_xz| + |f_yz| (u_a u_b <= 1/2,
                     * twice); linear interpolation over a chord <= sqrt(3): <= 3/8 max|f''| */
                    double c[2][2][2], clo = 1e300, chi = -1e300;
                    for (int dz = 0; dz < 2; dz++)
                        for (int dy = 0; dy < 2; dy++)
                            for (int dx = 0; dx < 2; dx++) {
                                c[dz][dy][dx] = stress_voxel(v, i + dx, j + dy, k + dz);
                                clo = fmin(clo, c[dz][dy][dx]);
                                chi = fmax(chi, c[dz][dy][dx]);
                            }
                    double mxy = 0, mxz = 0, myz = 0;
                    for (int t = 0; t < 2; t++) {
                        mxy = fmax(mxy, fabs(c[t][0][0] - c[t][0][1] - c[t][1][0] + c[t][1][1]));
                        mxz = fmax(mxz, fabs(c[0][t][0] - c[0][t][1] - c[1][t][0] + c[1][t][1]));
                        myz = fmax(myz, fabs(c[0][0][t] - c[0][1][t] - c[1][0][t] + c[1][1][t]));
                    }
                    lin = fmax(lin, fmin(chi - clo, 3.0 / 8.0 * (mxy + mxz + myz)));
                    crange = fmax(crange, chi - clo);
                }
            }
    b->vmin = lo_v;
    b->vmax = hi_v;
    b->lin_dev = lin;
    b->cell_range = crange;
    double uw = stress_unit_world(v, &s->cfg), g2 = 0;
    for (int a = 0; a < 3; a++) { double q = D[a] / (v->spacing[a] / 65536.0); g2 += q * q; }
    b->grad_ud = sqrt(g2) * uw;

    /* the value grid: uniform over [vmin - knot, vmax + knot] plus every control point */
    double knot = v->type == QVR_VOXEL_U8 ? 1.0 : 65536.0 / (1 << QVR_TF16_LOG2);
    double g_lo = fmax(0.0, lo_v - knot), g_hi = hi_v + knot;
    int M = 4096, cap = M + 1 + (int)s->tf_n, g = 0;
    b->grid_f = malloc(sizeof(double) * (size_t)cap);
    for (int i = 0; i <= M; i++) b->grid_f[g++] = g_lo + (g_hi - g_lo) * i / M;
    for (size_t i = 0; i < s->tf_n; i++) {
        double f = s->tf[i].value / 256.0;
        if (f > g_lo && f < g_hi) b->grid_f[g++] = f;
    }
    qsort(b->grid_f, (size_t)g, sizeof(double), cmp_double);
    b->n_grid = g;
    b->sig = malloc(sizeof(double) * (size_t)g);
    b->alp = malloc(sizeof(double) * (size_t)g);
    for (int c = 0; c < 3; c++) b->col[c] = malloc(sizeof(double) * (size_t)g);
    bool mip = s->cfg.method == QVR_METHOD_MIP;
    for (int i = 0; i < g; i++) {
        double f = b->grid_f[i];
        b->sig[i] = stress_sigma_at(s, f);
        double a = tf_exact(s->tf, s->tf_n, f, 3);
        b->alp[i] = a;
        for (int c = 0; c < 3; c++) {
            double col = tf_exact(s->tf, s->tf_n, f, c);
            b->col[c][i] = mip ? col * a : col;
        }
        /* sigma_max over the data's own range only */
        if (f >= lo_v && f <= hi_v && b->sig[i] > b->sigma_max) b->sigma_max = b->sig[i];
    }
    if (b->sigma_max == 0) b->sigma_max = fmax(stress_sigma_at(s, lo_v), stress_sigma_at(s, hi_v));
    table_errors(b, s);

    /* the scheme's value error: uniform samples stand for segments of length <= h; the cell
     * scheme interpolates linearly. Both start from positions rounded to Q16.16 and fractions
     * truncated to 2^-11 of a cell (qvr__frac11), and the interpolation truncates to 2^-11 of a
     * value three times: (D_x + D_y + D_z + 3) 2^-11 */
    double smin = fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2])) / 65536.0;
    double h_ud = (s->cfg.step / 65536.0) * smin / uw;
    double pos = (D[0] + D[1] + D[2] + 3) / 2048.0;
    if (v->type == QVR_VOXEL_U16) pos += knot / 2048.0;   /* table position Q.11 of 16 values */
    b->df_disc = (s->cfg.integration == QVR_INTEGRATE_UNIFORM ? b->grad_ud * h_ud : b->lin_dev) + pos;
    b->om_sig_disc = stress_omega(b, b->sig, b->df_disc);
    b->om_alp_disc = stress_omega(b, b->alp, b->df_disc);
    double cd = 0;
    for (int c = 0; c < 3; c++) cd = fmax(cd, stress_omega(b, b->col[c], b->df_disc));
    b->om_col_disc = cd;
    /* the cell scheme colours a whole segment with its extinction-weighted mean colour, where
     * the exact integral weights it by the attenuation inside the segment too: both are
     * averages of c over the segment's values, so they differ by at most omega_c(cell range) */
    cd = 0;
    for (int c = 0; c < 3; c++) cd = fmax(cd, stress_omega(b, b->col[c], crange + pos));
    b->om_col_cell = cd;
    /* ds = floor(step * 2^32 / unit) in UQ32.32 (qvr__uniform_ds_q32), then normalised to 32
     * significant bits (qvr__len): relative error < 1 / ds_raw + 2^-32 */
    uint32_t unit = s->cfg.unit_distance ? (uint32_t)s->cfg.unit_distance : 65536u;
    uint64_t num = (uint64_t)(uint32_t)s->cfg.step << 32;
    uint64_t ds_raw = num / unit;
    b->ds_rel_err = ((num % unit) ? 1.0 / (double)(ds_raw ? ds_raw : 1) : 0.0) + ldexp(1.0, -32);
    /* full uniform steps take their opacity from a per-step table alpha_k = 1 - exp(-sigma_k h),
     * linear between knots (qvr_render.c, qvr_raycast.c): 1 - e^-x is concave with |g''| <= 1,
     * so the lerp is within (h dsigma)^2 / 8 of 1 - exp(-h lerp(sigma)) per step, n = L/h steps:
     * L h dsigma^2 / 8 */
    b->alpha_lerp_err = s->cfg.integration == QVR_INTEGRATE_UNIFORM && s->cfg.method != QVR_METHOD_MIP
                      ? h_ud * b->knot_sigma_step * b->knot_sigma_step / 8 : 0.0;
}

void stress_bounds_free(stress_bounds *b)
{
    free(b->grid_f); free(b->sig); free(b->alp);
    for (int c = 0; c < 3; c++) free(b->col[c]);
    memset(b, 0, sizeof *b);
}

double stress_omega(const stress_bounds *b, const double *q, double d)
{
    /* sliding windows [i-1, j(i)+1] with j(i) the last grid point below f_i + d (both ends only
     * move forward; q is monotone between grid points, so the widened window's grid points bound
     * the spread over the true window): monotone deques, O(1) amortised per window */
    int g = b->n_grid;
    if (g < 2) return 0;
    int *dmax = malloc(sizeof(int) * (size_t)g), *dmin = malloc(sizeof(int) * (size_t)g);
    int hmax = 0, tmax = 0, hmin = 0, tmin = 0, j = -1;
    double w = 0;
    for (int i = 0; i < g; i++) {
        int lo_idx = i > 0 ? i - 1 : 0;
        while (j + 1 < g && (j + 1 <= i || b->grid_f[j + 1] < b->grid_f[i] + d)) {
            j++;
            while (tmax > hmax && q[dmax[tmax - 1]] <= q[j]) tmax--;
            dmax[tmax++] = j;
            while (tmin > hmin && q[dmin[tmin - 1]] >= q[j]) tmin--;
            dmin[tmin++] = j;
        }
        int jj = j + 1 < g ? j + 1 : j;
        while (hmax < tmax && dmax[hmax] < lo_idx) hmax++;
        while (hmin < tmin && dmin[hmin] < lo_idx) hmin++;
        double hi = fmax(q[dmax[hmax]], q[jj]), lo = fmin(q[dmin[hmin]], q[jj]);
        hi = fmax(hi, q[lo_idx]);
        lo = fmin(lo, q[lo_idx]);
        if (hi - lo > w) w = hi - lo;
    }
    free(dmax);
    free(dmin);
    return w;
}

/* The core's rounding on one ray (README "arith"), in output units, for alpha and colour. */
static void stress_arith(const stress_scene *s, const stress_bounds *b, const stress_ray *ray,
                         double *ea, double *ec)
{
    double L = ray->len_ud, n, dtau, rel;
    bool cell = s->cfg.integration == QVR_INTEGRATE_CELL;
    if (cell) {
        n = ray->cells + 3;
        /* k (UQ16.16 unit distances per index length) truncated; mean-sigma division 2^-15;
         * each segment's length (t1 - t0) k >> 16 truncated: 2^-16 unit distances */
        double k_raw = ray->ud_per_index * 65536.0;
        rel = 1.0 / fmax(k_raw, 1.0) + 1.0 / 32768;
        dtau = n * (2.0 / 2147483648.0 + 1.0 / 134217728.0) + n * b->sigma_max / 65536.0;
        /* the integral tables (qvr_tf.c) hold int sigma in UQ(4+Lg).(28-Lg), Lg = log2 of the
         * table intervals (8 for u8, 12 for u16); two lookups are off by <= 1.5 LSB each, and
         * the mean dS/du divides by du >= 1/8 table interval: sigma off by <= 3 * 8 LSB (of 2^-28) */
        dtau += L * 24.0 / 268435456.0;   /* integrals UQ36.28 */
    } else {
        double smin = fmin(s->vol.spacing[0], fmin(s->vol.spacing[1], s->vol.spacing[2])) / 65536.0;
        double h_ud = (s->cfg.step / 65536.0) * smin / stress_unit_world(&s->vol, &s->cfg);
        n = L / h_ud + 2;
        rel = b->ds_rel_err + 1.0 / 1048576;   /* h (Q16.32 index length) is exact to ~2^-32 */
        /* alpha per step (qvr__alpha): thin steps straight from sigma*ds rounded to 2^-31, plus
         * the dropped tau^3/6 < 2^-31; thicker ones via tau rounded to UQ6.26 (2^-27) */
        dtau = n * (2.0 / 2147483648.0) + (b->sigma_max * h_ud >= 1.0 / 1024 ? n / 134217728.0 : 0);
    }
    /* sigma entries: -ln error 2 LSB of 2^-26, lerp truncation 2^-28, over the length L */
    dtau += L * (2.0 / 67108864 + 1.0 / 268435456);
    /* T: exp error 4 + 1 (alpha = 1 - e) + 1 (w = T alpha floor) LSB of 2^-31 per step; colour
     * products floored (1 per channel per step) and colour in UQ1.15 (2^-16) */
    double comp = n * 6.0 / 2147483648.0;
    /* a relative error eps of every step's optical depth moves alpha by at most
     * max_tau |e^-tau - e^-(1-eps)tau| <= eps / (e (1 - eps)), and colour by twice that */
    double relout = rel >= 0.5 ? 1.0 : rel / (M_E * (1 - rel));
    *ea = dtau + relout + comp + 0.5 / 65535;
    *ec = 4 * dtau + 2 * relout + n * 8.0 / 2147483648.0 + 1.0 / 32768 + 0.5 / 65535;
    if (s->cfg.method == QVR_METHOD_MIP) {
        /* alpha lerp truncation (1 LSB of 2^-16), colour UQ1.15, products */
        *ea = 2.0 / 65536;
        *ec = 3.0 / 65536;
    } else if (s->cfg.method == QVR_METHOD_SABELLA) {
        /* grey = A / tau (64/32 division, floor), so the alpha's error is divided by tau */
        double tau = s->cfg.sabella_tau / 65536.0;
        *ec = *ea / tau + 1.0 / 2147483648.0 * 65536 / tau + 0.5 / 65535;
    }
}

stress_tol stress_pixel_tolerance(const stress_scene *s, const stress_bounds *b,
                                  const stress_ray *ray)
{
    stress_tol t;
    memset(&t, 0, sizeof t);
    stress_arith(s, b, ray, &t.arith_a, &t.arith_c);
    double L = ray->len_ud;
    double ta, tc;
    if (s->cfg.method == QVR_METHOD_MIP) {
        t.disc = fmax(b->om_col_disc, b->om_alp_disc);
        t.table = fmax(b->table_col_err, b->table_alp_err);
        /* a ray that a small shift makes miss (or hit) the domain can change completely */
        t.geom = (ray->dlen_ud > 0 && ray->dlen_ud >= 0.5 * L) ? 1.0 : 0.0;
        if (ray->dlen_ud > 0 && t.geom == 0) {
            double df = b->grad_ud * ray->dlen_ud;
            double mc = stress_omega(b, b->alp, df);
            for (int c = 0; c < 3; c++) mc = fmax(mc, stress_omega(b, b->col[c], df));
            t.geom = mc;
        }
        ta = tc = t.disc + t.table + t.geom;
    } else {
        double delta = L * b->om_sig_disc, dtab = L * (b->table_sigma_err + b->alpha_lerp_err);
        double dg = b->sigma_max * ray->dlen_ud;
        ta = delta + dtab + dg;
        if (s->cfg.method == QVR_METHOD_SABELLA) {
            /* B = alpha / tau exactly (qvr.h), so grey's error is alpha's divided by tau */
            tc = ta / (s->cfg.sabella_tau / 65536.0);
        } else {
            /* |C - C~| <= omega_c + delta + delta e^delta <= omega_c + 4 delta (delta <= 1) */
            tc = 4 * (delta + dtab + dg) + b->table_col_err +
                 (s->cfg.integration == QVR_INTEGRATE_CELL ? b->om_col_cell : b->om_col_disc);
        }
        t.disc = delta;
        t.table = dtab;
        t.geom = dg;
    }
    t.total_a = t.arith_a + fmin(1.0, ta);
    t.total_c = t.arith_c + fmin(1.0, tc);
    return t;
}
