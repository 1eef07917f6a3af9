/*
 * bounds.c - the per-pixel tolerance of the fixed-point image against the double reference.
 * The derivation is in README.md ("The bound"); the code follows it term by term:
 *
 *   tol = arith + min(1, disc + table + geom)
 *
 *   arith  the core's rounding, a + b*n LSB of 2^-16 for n steps (stress_arith_lsb16)
 *   disc   the scheme's discretisation: each uniform sample stands for a segment of length
 *          <= h, so the value it samples is within grad*h of every point it represents and its
 *          extinction within omega_sigma(grad*h); the cell scheme's linear interpolant is within
 *          lin_dev of the field. Optical-depth error delta <= L * omega_sigma(df); colour error
 *          <= omega_c(df) + 4 delta (README: |C - C~| <= omega_c + delta + delta e^delta).
 *   table  the TF resampled into the core's tables (knots 1 value apart for u8, 16 for u16):
 *          L * omega_sigma(knot) and omega_c(knot).
 *   geom   the ray's chord length can change by dlen when the ray moves by the core's
 *          position error (stress_pixel_ray): sigma_max * dlen.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stress.h"

static double tf_alpha_at(const qvr_tf_point *tf, size_t n, double f, int ch)
{
    /* channel ch of the piecewise-linear TF at value f (value units), constant beyond the ends;
     * ch 0..2 colour, 3 alpha; UQ16.16 -> [0,1] */
    const uint32_t *base0 = &tf[0].r;
    (void)base0;
#define CH(p) (ch == 0 ? (p).r : ch == 1 ? (p).g : ch == 2 ? (p).b : (p).a)
    double v0 = tf[0].value / 256.0;
    if (f <= v0 || n == 1) return CH(tf[0]) / 65536.0;
    for (size_t i = 1; i < n; i++) {
        double v1 = tf[i].value / 256.0;
        if (f <= v1) {
            double w = (f - v0) / (v1 - v0);
            return ((1 - w) * CH(tf[i - 1]) + w * CH(tf[i])) / 65536.0;
        }
        v0 = v1;
    }
    return CH(tf[n - 1]) / 65536.0;
#undef CH
}

double stress_tf_channel(const stress_scene *s, double f, int ch)
{
    return tf_alpha_at(s->tf, s->tf_n, f, ch);
}

/* Extinction per unit distance at value f, as qvr.h defines it (alpha clamped to 1 - 2^-16). */
double stress_sigma_at(const stress_scene *s, double f)
{
    if (s->cfg.method == QVR_METHOD_SABELLA) {
        double fmax = s->vol.type == QVR_VOXEL_U8 ? 255.0 : 65535.0;
        return (s->cfg.sabella_tau / 65536.0) * pow(f / fmax, s->cfg.sabella_gamma / 65536.0);
    }
    double a = tf_alpha_at(s->tf, s->tf_n, f, 3);
    if (a > 1 - 1.0 / 65536) a = 1 - 1.0 / 65536;
    return -log1p(-a);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

void stress_bounds_init(stress_bounds *b, const stress_scene *s)
{
    memset(b, 0, sizeof *b);
    const qvr_volume *v = &s->vol;
    uint32_t n[3] = {v->nx, v->ny, v->nz};
    double fmin = 1e300, fmax = -1e300, D[3] = {0, 0, 0}, lin = 0;
    for (uint32_t k = 0; k < n[2]; k++)
        for (uint32_t j = 0; j < n[1]; j++)
            for (uint32_t i = 0; i < n[0]; i++) {
                double f = stress_voxel(v, i, j, k);
                if (f < fmin) fmin = f;
                if (f > fmax) fmax = f;
                if (i + 1 < n[0]) D[0] = fmax(D[0], fabs(stress_voxel(v, i + 1, j, k) - f));
                if (j + 1 < n[1]) D[1] = fmax(D[1], fabs(stress_voxel(v, i, j + 1, k) - f));
                if (k + 1 < n[2]) D[2] = fmax(D[2], fabs(stress_voxel(v, i, j, k + 1) - f));
                if (i + 1 < n[0] && j + 1 < n[1] && k + 1 < n[2]) {
                    double c[2][2][2], lo = 1e300, hi = -1e300;
                    for (int dz = 0; dz < 2; dz++)
                        for (int dy = 0; dy < 2; dy++)
                            for (int dx = 0; dx < 2; dx++) {
                                c[dz][dy][dx] = stress_voxel(v, i + dx, j + dy, k + dz);
                                lo = fmin(lo, c[dz][dy][dx]);
                                hi = fmax(hi, c[dz][dy][dx]);
                            }
                    double mxy = 0, mxz = 0, myz = 0;
                    for (int t = 0; t < 2; t++) {
                        mxy = fmax(mxy, fabs(c[t][0][0] - c[t][0][1] - c[t][1][0] + c[t][1][1]));
                        mxz = fmax(mxz, fabs(c[0][t][0] - c[0][t][1] - c[1][t][0] + c[1][t][1]));
                        myz = fmax(myz, fabs(c[0][0][t] - c[0][1][t] - c[1][0][t] + c[1][1][t]));
                    }
                    double dev = fmin(hi - lo, 3.0 / 8.0 * (mxy + mxz + myz));
                    if (dev > lin) lin = dev;
                }
            }
    /* lower-dimensional grids (an axis with one voxel) are bilinear or linear: same bound with
     * the missing cross terms 0, taken as the range of a face or an edge */
    if (n[0] < 2 || n[1] < 2 || n[2] < 2) lin = fmax(lin, 0.0);
    b->fmin = fmin; b->fmax = fmax;
    b->lin_dev = lin;
    double uw = stress_unit_world(v, &s->cfg), g2 = 0;
    for (int a = 0; a < 3; a++) { double q = D[a] / (v->spacing[a] / 65536.0); g2 += q * q; }
    b->grad_ud = sqrt(g2) * uw;
    if ((n[0] < 2 || n[1] < 2 || n[2] < 2) && b->lin_dev == 0) {
        /* bilinear faces: deviation bounded by the range of the values */
        b->lin_dev = (n[0] >= 2) + (n[1] >= 2) + (n[2] >= 2) >= 2 ? fmax - fmin : 0;
    }

    /* the grid of values for the moduli: uniform plus every control point in range */
    int M = 4096;
    int cap = M + 1 + (int)s->tf_n;
    b->grid_f = malloc(sizeof(double) * (size_t)cap);
    int g = 0;
    for (int i = 0; i <= M; i++) b->grid_f[g++] = fmin + (fmax - fmin) * i / M;
    for (size_t i = 0; i < s->tf_n; i++) {
        double f = s->tf[i].value / 256.0;
        if (f > fmin && f < fmax) b->grid_f[g++] = f;
    }
    qsort(b->grid_f, (size_t)g, sizeof(double), cmp_double);
    b->n_grid = g;
    b->sig = malloc(sizeof(double) * (size_t)g);
    b->alp = malloc(sizeof(double) * (size_t)g);
    for (int c = 0; c < 3; c++) b->col[c] = malloc(sizeof(double) * (size_t)g);
    b->sigma_max = 0;
    for (int i = 0; i < g; i++) {
        double f = b->grid_f[i];
        b->sig[i] = stress_sigma_at(s, f);
        if (b->sig[i] > b->sigma_max) b->sigma_max = b->sig[i];
        double a = tf_alpha_at(s->tf, s->tf_n, f, 3);
        b->alp[i] = a;
        for (int c = 0; c < 3; c++) {
            double col = tf_alpha_at(s->tf, s->tf_n, f, c);
            b->col[c][i] = s->cfg.method == QVR_METHOD_MIP ? col * a : col;
        }
    }
    /* the knot spacing of the core's TF tables (qvr_config.h: 256 entries for u8, 2^QVR_TF16_LOG2
     * intervals for u16) */
    double knot = v->type == QVR_VOXEL_U8 ? 1.0 : 65536.0 / (1 << QVR_TF16_LOG2);
    b->table_sigma_err = stress_omega(b, b->sig, knot);
    double ce = 0;
    for (int c = 0; c < 3; c++) ce = fmax(ce, stress_omega(b, b->col[c], knot));
    b->table_col_err = ce;
    b->table_alp_err = stress_omega(b, b->alp, knot);

    /* the scheme's value error: uniform samples stand for segments of length <= h; the cell
     * scheme interpolates linearly; both start from positions off by the core's position error
     * (8 Q16.16 LSB of index space, README) */
    double smax = fmax(v->spacing[0], fmax(v->spacing[1], v->spacing[2])) / 65536.0;
    double pos = b->grad_ud * (smax / uw) * (8.0 / 65536);
    double h_ud = (s->cfg.step / 65536.0) * (fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2])) / 65536.0) / uw;
    b->df_disc = (s->cfg.integration == QVR_INTEGRATE_UNIFORM ? b->grad_ud * h_ud : b->lin_dev) + pos;
    b->om_sig_disc = stress_omega(b, b->sig, b->df_disc);
    b->om_alp_disc = stress_omega(b, b->alp, b->df_disc);
    double cd = 0;
    for (int c = 0; c < 3; c++) cd = fmax(cd, stress_omega(b, b->col[c], b->df_disc));
    b->om_col_disc = cd;
}

/* Steps a ray takes: uniform samples, or cells for the cell scheme. */
static double ray_steps(const stress_scene *s, const stress_ray *ray)
{
    if (s->cfg.integration == QVR_INTEGRATE_CELL) return ray->cells + 3;
    double uw = stress_unit_world(&s->vol, &s->cfg);
    double smin = fmin(s->vol.spacing[0], fmin(s->vol.spacing[1], s->vol.spacing[2])) / 65536.0;
    double h_ud = (s->cfg.step / 65536.0) * smin / uw;
    return ray->len_ud / h_ud + 2;
}

stress_tol stress_pixel_tolerance(const stress_scene *s, const stress_bounds *b,
                                  const stress_ray *ray)
{
    stress_tol t = {0, 0, 0, 0, 0};
    t.arith = stress_arith_lsb16(s, ray_steps(s, ray)) / 65535.0;
    double L = ray->len_ud;
    if (s->cfg.method == QVR_METHOD_MIP) {
        t.disc = fmax(b->om_col_disc, b->om_alp_disc);
        t.table = fmax(b->table_col_err, b->table_alp_err);
        /* a ray that a small shift makes miss (or hit) the domain can change completely */
        t.geom = (ray->dlen_ud > 0 && ray->dlen_ud >= 0.5 * L) ? 1.0 : 0.0;
        if (ray->dlen_ud > 0 && t.geom == 0) {
            /* the chord's ends move by dlen: the max can change by the field change there */
            double mv = stress_omega(b, b->alp, b->grad_ud * ray->dlen_ud);
            double mc = 0;
            for (int c = 0; c < 3; c++) mc = fmax(mc, stress_omega(b, b->col[c], b->grad_ud * ray->dlen_ud));
            t.geom = fmax(mv, mc);
        }
    } else {
        double delta = L * b->om_sig_disc, dtab = L * b->table_sigma_err;
        double dg = b->sigma_max * ray->dlen_ud;
        if (s->cfg.method == QVR_METHOD_SABELLA) {
            /* alpha = 1 - exp(-tau G): error <= delta; grey B = int g exp(-tau G) = alpha/tau:
             * error <= 4 delta / tau (README) */
            double tau = s->cfg.sabella_tau / 65536.0;
            double k = fmax(1.0, 4.0 / tau);
            t.disc = k * delta;
            t.table = k * dtab;
            t.geom = k * dg;
        } else {
            t.disc = 4 * delta + b->om_col_disc;
            t.table = 4 * dtab + b->table_col_err;
            t.geom = dg;
        }
    }
    t.total = t.arith + fmin(1.0, t.disc + t.table + t.geom);
    return t;
}

void stress_bounds_free(stress_bounds *b)
{
    free(b->grid_f); free(b->sig); free(b->alp);
    for (int c = 0; c < 3; c++) free(b->col[c]);
    memset(b, 0, sizeof *b);
}

/* omega(d): the largest spread of q over any value window of width d (plus one grid cell on
 * each side, since the window ends need not be grid points; q is monotone between grid points,
 * so the spread over grid points in the widened window bounds the true one). */
double stress_omega(const stress_bounds *b, const double *q, double d)
{
    /* sliding windows [i-1, j(i)] with j(i) the last grid point below f_i + d (both ends only
     * move forward): monotone deques give each window's max and min in O(1) amortised */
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
        /* one more grid point past the window end, since f_i + d need not be a grid point */
        int jj = j + 1 < g ? j + 1 : j;
        while (hmax < tmax && dmax[hmax] < lo_idx) hmax++;
        while (hmin < tmin && dmin[hmin] < lo_idx) hmin++;
        double hi = q[dmax[hmax]], lo = q[dmin[hmin]];
        if (q[jj] > hi) hi = q[jj];
        if (q[jj] < lo) lo = q[jj];
        if (hi - lo > w) w = hi - lo;
    }
    free(dmax);
    free(dmin);
    return w;
}
