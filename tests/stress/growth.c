/*
 * growth.c - error growth, measured (make stress-growth): the fixed-point image against the
 * closed form of a constant-density box, as a function of the ray length in cells, the number
 * of samples, the opacity level and the step, for both integration schemes; and, for a smooth
 * non-constant field, against the double reference as a function of the step.
 *
 * The box: 3 x N x 3 voxels of value 128, spacing 1, a one-point TF (colour 1, 0.5, 0.25,
 * opacity a per unit distance), an orthographic camera looking along +Y with a 4x4 image whose
 * 16 rays all run the full length N - 1 through the box. Exact: A = 1 - (1-a)^(N-1), C = c A.
 * With a constant integrand neither scheme has a discretisation error, so what is measured is
 * the core's arithmetic alone. Each row also gives the bound the campaign asserts for that ray
 * (bounds.c), so the observed growth stands next to the predicted one.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ref/reference.h"
#include "stress.h"

typedef struct { double max, rms; } err_stat;

static err_stat box_error(uint32_t N, qvr_q16 step, uint32_t alpha_raw, qvr_integration integ,
                          double *bound_lsb, double *samples)
{
    err_stat e = {0, 0};
    stress_scene s;
    memset(&s, 0, sizeof s);
    s.vol.nx = 3; s.vol.ny = N; s.vol.nz = 3;
    s.vol.type = QVR_VOXEL_U8;
    s.vol.spacing[0] = s.vol.spacing[1] = s.vol.spacing[2] = 65536;
    size_t nv = (size_t)3 * N * 3;
    s.voxels = malloc(nv);
    memset(s.voxels, 128, nv);
    s.vol.voxels = s.voxels;
    s.tf[0] = (qvr_tf_point){128 << 8, 65536, 32768, 16384, alpha_raw};
    s.tf_n = 1;
    s.cfg = qvr_config_default(4, 4);
    s.cfg.format = QVR_PIXEL_RGBA16;
    s.cfg.integration = integ;
    s.cfg.step = step;
    s.cfg.ert = 65536;
    s.cfg.leap = false;
    s.cam = qvr_camera_default();
    double R = stress_radius(&s.vol);
    s.cam.view_height_r = (qvr_q16)floor(1.0 / R * 65536 + 0.5);   /* 1 world unit: inside */
    s.constant_box = true;
    s.vox_kind = VOX_CONSTANT;
    uint16_t img[4 * 16];
    stress_core_result r = stress_render_core(&s.vol, s.tf, 1, &s.cam, &s.cfg, img);
    if (r.status != QVR_OK) { e.max = -1; free(s.voxels); return e; }
    *samples = (double)r.stats.samples / 16.0;
    double sigma = -log1p(-(double)(alpha_raw > 65535u ? 65535u : alpha_raw) / 65536.0);
    double c[3] = {1.0, 0.5, 0.25};
    stress_bounds b;
    stress_bounds_init(&b, &s);
    double sum2 = 0, bound = 0;
    for (int p = 0; p < 16; p++) {
        stress_ray ray;
        stress_pixel_ray(&s.vol, &s.cam, &s.cfg, (uint32_t)(p % 4), (uint32_t)(p / 4), &ray);
        double A = -expm1(-sigma * ray.len_ud);
        stress_tol t = stress_pixel_tolerance(&s, &b, &ray);
        bound = fmax(bound, fmax(t.total_a, t.total_c) * 65535 + 0.5);
        for (int ch = 0; ch < 4; ch++) {
            double want = ch == 3 ? A : c[ch] * A;
            double d = fabs(img[4 * p + ch] - want * 65535.0);
            if (d > e.max) e.max = d;
            sum2 += d * d;
        }
    }
    e.rms = sqrt(sum2 / 64);
    *bound_lsb = bound;
    stress_bounds_free(&b);
    free(s.voxels);
    return e;
}

/* least squares of y = a + b x */
static void fit(const double *x, const double *y, int n, double *a, double *b, double *resid)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) { sx += x[i]; sy += y[i]; sxx += x[i] * x[i]; sxy += x[i] * y[i]; }
    double d = n * sxx - sx * sx;
    *b = d != 0 ? (n * sxy - sx * sy) / d : 0;
    *a = (sy - *b * sx) / n;
    double r = 0;
    for (int i = 0; i < n; i++) { double e = y[i] - (*a + *b * x[i]); r += e * e; }
    *resid = sqrt(r / n);
}

int stress_growth(const char *dir, bool quick)
{
    char path[512];
    snprintf(path, sizeof path, "%s/growth.dat", dir);
    FILE *dat = fopen(path, "w");
    snprintf(path, sizeof path, "%s/growth.md", dir);
    FILE *md = fopen(path, "w");
    if (!dat || !md) { fprintf(stderr, "stress: cannot write into %s\n", dir); return 2; }
    static const uint32_t cells[] = {1, 4, 16, 64, 256, 1024, 2047};
    /* 97 and 3001 raw: steps whose per-sample optical depth is not a whole number of UQ6.26
     * LSB, so the floor in qvr__alpha shows its full bias (64, 1024, 8192: powers of two, exact) */
    static const qvr_q16 steps[] = {64, 97, 1024, 3001, 8192, 65536, 262144};
    static const uint32_t alphas[] = {7, 66, 655, 6554, 32768, 58982, 65535};
    int nc = quick ? 4 : 7;
    fprintf(dat, "# scheme cells step samples alpha_per_unit tau_total max_err_lsb16 rms_err_lsb16 bound_lsb16\n");
    fprintf(md, "| scheme | cells | step | samples/ray | opacity/unit | tau | max err (LSB16) | RMS (LSB16) | bound (LSB16) |\n");
    fprintf(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    int bad = 0;
    for (int integ = 0; integ < 2; integ++) {
        for (size_t ai = 0; ai < sizeof alphas / sizeof alphas[0]; ai++) {
            double xs[64], ys[64], xq[64];
            int nfit = 0;
            for (int ci = 0; ci < nc; ci++) {
                for (size_t si = 0; si < sizeof steps / sizeof steps[0]; si++) {
                    if (integ == 1 && si > 0) break;          /* the cell scheme has no step */
                    double n_est = cells[ci] * 65536.0 / steps[si];
                    if (n_est > (quick ? 2e5 : 2.2e6)) continue;
                    double bound, samples = 0;
                    err_stat e = box_error(cells[ci] + 1, steps[si], alphas[ai],
                                           integ ? QVR_INTEGRATE_CELL : QVR_INTEGRATE_UNIFORM, &bound, &samples);
                    if (e.max < 0) { bad++; continue; }
                    double a = alphas[ai] / 65536.0, tau = -log1p(-fmin(a, 65535 / 65536.0)) * cells[ci];
                    fprintf(dat, "%s %u %.6g %.0f %.6g %.6g %.3f %.3f %.3f\n", integ ? "cell" : "uniform",
                            cells[ci], steps[si] / 65536.0, samples, a, tau, e.max, e.rms, bound);
                    fprintf(md, "| %s | %u | %.6g | %.0f | %.6g | %.4g | %.2f | %.2f | %.1f |\n",
                            integ ? "cell" : "uniform", cells[ci], steps[si] / 65536.0, samples, a, tau,
                            e.max, e.rms, bound);
                    if (e.max > bound) {
                        bad++;
                        printf("stress-growth: VIOLATION: %s cells %u step %g alpha %g: max error %.2f > bound %.2f LSB16\n",
                               integ ? "cell" : "uniform", cells[ci], steps[si] / 65536.0, a, e.max, bound);
                    }
                    if (nfit < 64) { xs[nfit] = samples; xq[nfit] = sqrt(samples); ys[nfit] = e.max; nfit++; }
                }
            }
            if (nfit >= 3) {
                double a1, b1, r1, a2, b2, r2;
                fit(xs, ys, nfit, &a1, &b1, &r1);
                fit(xq, ys, nfit, &a2, &b2, &r2);
                printf("stress-growth: %-7s opacity %-9.6g max err ~ %.3g + %.3g n (rms resid %.3g) | ~ %.3g + %.3g sqrt(n) (resid %.3g) LSB16\n",
                       integ ? "cell" : "uniform", alphas[ai] / 65536.0, a1, b1, r1, a2, b2, r2);
                fprintf(dat, "# fit %s alpha %g: linear a=%.4g b=%.4g resid=%.4g; sqrt a=%.4g b=%.4g resid=%.4g\n",
                        integ ? "cell" : "uniform", alphas[ai] / 65536.0, a1, b1, r1, a2, b2, r2);
            }
        }
    }
    fclose(dat);
    fclose(md);
    printf("stress-growth: %s (%d row(s) above their bound)\n", bad ? "FAIL" : "ok", bad);
    return bad;
}
