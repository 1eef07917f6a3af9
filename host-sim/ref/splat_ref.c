/*
 * splat_ref.c - the double-precision splatter (see splat_ref.h): the yardstick that separates the
 * core's splatting error into the method's own approximation (ref_splat against ref_render) and
 * the fixed-point error (the core against ref_splat).
 *
 * METHOD (the core's, in double; every quantity from the integer scene converted exactly)
 *  Classification. Voxel v with value f_v: alpha_v = alpha_TF(f_v) clamped to 1 - 2^-16,
 *  sigma_v = -ln(1 - alpha_v) per unit distance (unit distance = cfg.unit_distance times the
 *  smallest spacing), colour c_v = c_TF(f_v) (clamped to [0,1]). No interpolation: the voxel's
 *  own value. Voxels with sigma_v = 0 throw nothing.
 *  Kernel, isotropic in index space (voxel steps), radius R = cfg.splat_radius / 65536 or the
 *  kernel's default (QVR_SPLAT_RADIUS_GAUSS 1.8, QVR_SPLAT_RADIUS_CONE 1.5):
 *    Gaussian: K(r) = C exp(-r^2 / (2 s^2)) for r < R, s = R/3,
 *              C = 1 / ((2 pi)^(3/2) s^3 [erf(R/(s sqrt 2)) - sqrt(2/pi) (R/s) exp(-R^2/(2 s^2))])
 *              (the truncated ball's integral renormalised to 1);
 *    cone:     K(r) = C (1 - r/R) for r < R, C = 3 / (pi R^3).
 *  Footprint: the kernel's line integral along the ray, in index arc length, at index-space
 *  distance d from the voxel centre to the ray's line, L = sqrt(R^2 - d^2):
 *    Gaussian: F(d) = C exp(-d^2/(2 s^2)) s sqrt(2 pi) erf(L / (s sqrt 2));
 *    cone:     F(d) = C [L - (d^2/R) ln((R + L)/d)]   (F(0) = C R).
 *  Optical depth of v on the ray: sigma_v F(d) k, k = unit distances per index-space length
 *  along the ray's direction (the world length of one index unit along the ray over the unit
 *  distance: k = 1 / (|D / spacing| unit) for a world direction D of length 1). Emission:
 *  c_v times that.
 *  Sheets (Westover 1990). Principal axis p: the volume axis with the largest |world forward
 *  component| (ties: the lowest axis). Slices k = 0..n_p-1 perpendicular to p are taken front to
 *  back: orthographic, increasing k when forward / spacing has a positive p component, else
 *  decreasing; perspective, by increasing |k - k_eye| (k_eye: the eye's index coordinate along
 *  p; equal keys: lower k first). Each slice sums tau and E (3 channels) of all its voxels per
 *  pixel, and is composited as one slab: alpha_s = 1 - exp(-tau), premultiplied colour
 *  E (1 - exp(-tau)) / tau (E when tau = 0), C += T colour, T *= exp(-tau); A = 1 - T. No early
 *  termination (the reference is the full sum). Back to front composites the same slabs to the
 *  same result in exact arithmetic, so one order suffices.
 *  Camera: qvr.h's (the same computation as ref_render, in the same operation order, so pixel
 *  (px,py)'s ray is ref_render's ray). Orthographic: d and k from that ray exactly (the ray's
 *  direction is forward for every pixel). Perspective: the voxel at depth z = (X - eye).forward
 *  projects to the screen point (u_v, v_v) of its centre; with local_perspective (the core's
 *  method) pixel (u, v) sees the orthographic footprint of the direction from the eye to the
 *  voxel (d and k from that direction) at the world offset ((u - u_v) tan(fov/2) aspect z) right
 *  + ((v - v_v) tan(fov/2) z) up; with neither option the same with the forward direction (the
 *  orthographic footprint scaled by the magnification only); exact_perspective: d and k from
 *  each pixel's own ray. Voxels at z <= 0 (behind the eye) are skipped in all three.
 *
 * ACCURACY: closed forms (libm erf, exp, log: ~1 ulp), and sums of at most a few thousand terms
 *  per pixel: relative error ~1e-13, far below anything a 16-bit output can show.
 *
 * SHARED WITH reference.c: the TF evaluation and the camera (ref_tf_eval, ref_camera_setup)
 *  are reference.c's own code. tests/test_splat.c checks them through the closed forms (case a
 *  uses the test's own camera) and ref_splat against ref_render (case d).
 */
#include "ref/splat_ref.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ref/reference.h"

#define SR_PI 3.14159265358979323846
#define SR_ALPHA_MAX_RAW 65535u /* the TF opacity clamp of qvr.h: 1 - 2^-16 */

/* ---- transfer function and camera: ref_render's ------------------------------------------- */

void ref_splat_tf_eval(const qvr_tf_point *tf, size_t tf_n, double f, double *alpha, double rgb[3])
{
    ref_tf_eval(tf, tf_n, f, alpha, rgb);
}

typedef ref_camera sr_camera;

static void sr_camera_setup(sr_camera *k, const qvr_volume *vol, const qvr_camera *cam,
                            const qvr_render_config *cfg)
{
    ref_camera_setup(vol, cam, cfg, k);
}

/* ---- kernel ---------------------------------------------------------------------------------- */

double ref_splat_radius(const qvr_render_config *cfg)
{
    if (cfg->splat_radius) return cfg->splat_radius / 65536.0;
    return (cfg->splat_kernel == QVR_KERNEL_CONE ? QVR_SPLAT_RADIUS_CONE : QVR_SPLAT_RADIUS_GAUSS) /
           65536.0;
}

static double gauss_norm(double R)
{
    double s = R / 3.0;
    double mass = erf(R / (s * sqrt(2.0))) - sqrt(2.0 / SR_PI) * (R / s) * exp(-R * R / (2.0 * s * s));
    return 1.0 / (pow(2.0 * SR_PI, 1.5) * s * s * s * mass);
}

double ref_splat_kernel(qvr_splat_kernel kernel, double R, double r)
{
    if (!(r < R)) return 0.0;
    if (kernel == QVR_KERNEL_CONE) return 3.0 / (SR_PI * R * R * R) * (1.0 - r / R);
    double s = R / 3.0;
    return gauss_norm(R) * exp(-r * r / (2.0 * s * s));
}

/* The footprint from d^2, with the kernel's constant C precomputed. */
static double footprint_d2(qvr_splat_kernel kernel, double R, double C, double d2)
{
    if (!(d2 < R * R)) return 0.0;
    double L = sqrt(R * R - d2);
    if (kernel == QVR_KERNEL_CONE) {
        if (d2 <= 0.0) return C * R;
        double d = sqrt(d2);
        return C * (L - (d2 / R) * log((R + L) / d));
    }
    double s = R / 3.0;
    return C * exp(-d2 / (2.0 * s * s)) * s * sqrt(2.0 * SR_PI) * erf(L / (s * sqrt(2.0)));
}

static double kernel_const(qvr_splat_kernel kernel, double R)
{
    return kernel == QVR_KERNEL_CONE ? 3.0 / (SR_PI * R * R * R) : gauss_norm(R);
}

double ref_splat_footprint(qvr_splat_kernel kernel, double R, double d)
{
    return footprint_d2(kernel, R, kernel_const(kernel, R), d * d);
}

/* Pixel (px,py)'s screen coordinates u, v (qvr.h). */
static inline double sr_u(const sr_camera *k, double px) { return 2.0 * (px + 0.5) / k->W - 1.0; }
static inline double sr_v(const sr_camera *k, double py) { return 1.0 - 2.0 * (py + 0.5) / k->H; }

/* ---- the splatter ------------------------------------------------------------------------------ */

static inline double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* |w x n|^2 for a unit n: the squared distance of w from the line along n. */
static inline double perp2(const double w[3], const double n[3])
{
    double c0 = w[1] * n[2] - w[2] * n[1], c1 = w[2] * n[0] - w[0] * n[2], c2 = w[0] * n[1] - w[1] * n[0];
    return c0 * c0 + c1 * c1 + c2 * c2;
}

/* Index-space unit direction of the world direction d (any length) and k = unit distances per
 * index length along it. */
static void index_dir(const double d[3], const double sp[3], double unit_world, double n[3], double *k)
{
    double len = sqrt(dot3(d, d)), m[3];
    for (int a = 0; a < 3; a++) m[a] = d[a] / len / sp[a];
    double ml = sqrt(dot3(m, m));
    for (int a = 0; a < 3; a++) n[a] = m[a] / ml;
    *k = 1.0 / (ml * unit_world);
}

typedef struct {
    int k;
    double key;
} sr_slice;

static int slice_cmp(const void *a, const void *b)
{
    const sr_slice *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return (x->k > y->k) - (x->k < y->k);
}

qvr_status ref_splat_render(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                            const qvr_camera *cam, const qvr_render_config *cfg, double *rgba,
                            ref_splat_options *opts)
{
    if (!vol || !tf || !cam || !cfg || !rgba || !vol->voxels) return QVR_ERR_NULL;
    if (tf_n < 1 || tf_n > QVR_MAX_TF_POINTS) return QVR_ERR_PARAM;
    if (cfg->splat_kernel != QVR_KERNEL_GAUSS && cfg->splat_kernel != QVR_KERNEL_CONE)
        return QVR_ERR_PARAM;
    if (cfg->splat_radius != 0 &&
        (cfg->splat_radius < QVR_SPLAT_RADIUS_MIN || cfg->splat_radius > QVR_SPLAT_RADIUS_MAX))
        return QVR_ERR_PARAM;
    if (cam->projection != QVR_ORTHOGRAPHIC && cam->projection != QVR_PERSPECTIVE)
        return QVR_ERR_PARAM;
    if (cfg->width < 1 || cfg->height < 1) return QVR_ERR_PARAM;
    const bool exact = opts && opts->exact_perspective;
    const bool local = !exact && opts && opts->local_perspective;
    const qvr_splat_kernel kern = cfg->splat_kernel;
    const double R = ref_splat_radius(cfg), C = kernel_const(kern, R);
    const size_t W = cfg->width, H = cfg->height, npix = W * H;
    const int n[3] = { (int)vol->nx, (int)vol->ny, (int)vol->nz };
    const size_t stride[3] = { 1, vol->nx, (size_t)vol->nx * vol->ny };
    double sp[3], smin = INFINITY, smax = 0.0;
    for (int a = 0; a < 3; a++) {
        sp[a] = vol->spacing[a] / 65536.0;
        smin = fmin(smin, sp[a]);
        smax = fmax(smax, sp[a]);
    }
    const double unit_world = (cfg->unit_distance ? cfg->unit_distance / 65536.0 : 1.0) * smin;

    /* classification per voxel value */
    const int vmax = vol->type == QVR_VOXEL_U16 ? 65535 : 255;
    double *sig = malloc((size_t)(vmax + 1) * 4 * sizeof *sig);
    double *sheet = calloc(npix * 4, sizeof *sheet); /* tau, E[3] of the current slice */
    double *acc = calloc(npix * 4, sizeof *acc);     /* C[3], tau_total */
    sr_slice *order = malloc((size_t)n[0] * sizeof *order + (size_t)n[1] * sizeof *order +
                             (size_t)n[2] * sizeof *order);
    if (!sig || !sheet || !acc || !order) {
        free(sig); free(sheet); free(acc); free(order);
        return QVR_ERR_MEM;
    }
    for (int f = 0; f <= vmax; f++) {
        double alpha, rgb[3];
        ref_splat_tf_eval(tf, tf_n, (double)f, &alpha, rgb);
        double s = -log1p(-alpha);
        sig[4 * f] = s;
        for (int ch = 0; ch < 3; ch++) sig[4 * f + 1 + ch] = rgb[ch];
    }

    sr_camera k;
    sr_camera_setup(&k, vol, cam, cfg);
    const double hw = k.hview * k.aspect / 2.0, hh = k.hview / 2.0; /* ortho half extents */
    const double tw = k.tanh_fov * k.aspect, th = k.tanh_fov;        /* persp */
    double nfwd[3], kfwd;
    index_dir(k.fwd, sp, unit_world, nfwd, &kfwd);
    double eye_idx[3];
    for (int a = 0; a < 3; a++) eye_idx[a] = k.eye[a] / sp[a] + 0.5 * (n[a] - 1);

    /* principal axis: largest |world forward component|, ties to the lowest axis */
    int p = 0;
    for (int a = 1; a < 3; a++)
        if (fabs(k.fwd[a]) > fabs(k.fwd[p])) p = a;
    int q1 = p == 0 ? 1 : 0, q2 = p == 2 ? 1 : 2;
    for (int s = 0; s < n[p]; s++) {
        order[s].k = s;
        if (k.persp) order[s].key = fabs(s - eye_idx[p]);
        else order[s].key = nfwd[p] >= 0.0 ? (double)s : (double)-s;
    }
    qsort(order, (size_t)n[p], sizeof *order, slice_cmp);

    unsigned long long n_splats = 0, n_pix = 0;
    unsigned n_sheets = 0;
    const double rho = R * smax; /* world radius of any line reaching the kernel's support */
    for (int si = 0; si < n[p]; si++) {
        int s = order[si].k;
        int bx0 = (int)W, bx1 = -1, by0 = (int)H, by1 = -1; /* the sheet's touched box */
        for (int i2 = 0; i2 < n[q2]; i2++)
            for (int i1 = 0; i1 < n[q1]; i1++) {
                int idx[3];
                idx[p] = s; idx[q1] = i1; idx[q2] = i2;
                size_t off = idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2];
                int f = vol->type == QVR_VOXEL_U16 ? ((const uint16_t *)vol->voxels)[off]
                                                   : ((const uint8_t *)vol->voxels)[off];
                const double *cls = sig + 4 * f;
                if (!(cls[0] > 0.0)) continue;
                double X[3], rel[3];
                for (int a = 0; a < 3; a++) {
                    X[a] = (idx[a] - 0.5 * (n[a] - 1)) * sp[a];
                    rel[a] = X[a] - k.eye[a];
                }
                double z = dot3(rel, k.fwd), xr = dot3(rel, k.right), yu = dot3(rel, k.up);
                /* the footprint's pixel box, conservatively from the world radius rho */
                double u_lo, u_hi, v_lo, v_hi, uc = 0, vc = 0;
                if (!k.persp) {
                    uc = xr / hw; vc = yu / hh;
                    u_lo = (xr - rho) / hw; u_hi = (xr + rho) / hw;
                    v_lo = (yu - rho) / hh; v_hi = (yu + rho) / hh;
                } else {
                    if (!(z > 0.0)) continue;
                    uc = xr / (z * tw); vc = yu / (z * th);
                    if (!exact && !local) {
                        u_lo = uc - rho / (z * tw); u_hi = uc + rho / (z * tw);
                        v_lo = vc - rho / (z * th); v_hi = vc + rho / (z * th);
                    } else if (z - rho > 0.0) {
                        /* (exact and local) the ball lies in the cube of half edge rho: extremes of x/z' */
                        double za = z - rho, zb = z + rho;
                        u_lo = fmin((xr - rho) / za, (xr - rho) / zb) / tw;
                        u_hi = fmax((xr + rho) / za, (xr + rho) / zb) / tw;
                        v_lo = fmin((yu - rho) / za, (yu - rho) / zb) / th;
                        v_hi = fmax((yu + rho) / za, (yu + rho) / zb) / th;
                    } else {
                        u_lo = v_lo = -2.0; u_hi = v_hi = 2.0; /* the whole image */
                    }
                }
                /* u = 2 (px + 0.5)/W - 1  ->  px = (u + 1) W/2 - 0.5; v = 1 - 2 (py + 0.5)/H */
                double px_lo = (u_lo + 1.0) * k.W / 2.0 - 0.5, px_hi = (u_hi + 1.0) * k.W / 2.0 - 0.5;
                double py_lo = (1.0 - v_hi) * k.H / 2.0 - 0.5, py_hi = (1.0 - v_lo) * k.H / 2.0 - 0.5;
                px_lo = fmax(ceil(px_lo) - 1.0, 0.0); px_hi = fmin(floor(px_hi) + 1.0, k.W - 1.0);
                py_lo = fmax(ceil(py_lo) - 1.0, 0.0); py_hi = fmin(floor(py_hi) + 1.0, k.H - 1.0);
                if (px_lo > px_hi || py_lo > py_hi) continue;
                n_splats++;
                /* local perspective: the direction (and k) of the ray through the voxel's centre */
                double nloc[3], kloc = kfwd;
                for (int c = 0; c < 3; c++) nloc[c] = nfwd[c];
                if (k.persp && local) index_dir(rel, sp, unit_world, nloc, &kloc);
                for (int py = (int)py_lo; py <= (int)py_hi; py++) {
                    double v = sr_v(&k, py);
                    for (int px = (int)px_lo; px <= (int)px_hi; px++) {
                        double u = sr_u(&k, px), d2, kk;
                        if (!k.persp || !exact) {
                            /* the world offset from the voxel's line to the pixel's, across
                             * forward, in index space, and its distance from forward's line */
                            double a, b, w[3];
                            if (!k.persp) { a = u * hw - xr; b = v * hh - yu; }
                            else { a = (u - uc) * tw * z; b = (v - vc) * th * z; }
                            for (int c = 0; c < 3; c++) w[c] = (a * k.right[c] + b * k.up[c]) / sp[c];
                            d2 = perp2(w, nloc);
                            kk = kloc;
                        } else {
                            double dir[3], nd[3], w[3];
                            for (int c = 0; c < 3; c++)
                                dir[c] = k.fwd[c] + u * tw * k.right[c] + v * th * k.up[c];
                            index_dir(dir, sp, unit_world, nd, &kk);
                            for (int c = 0; c < 3; c++) w[c] = idx[c] - eye_idx[c];
                            d2 = perp2(w, nd);
                        }
                        if (!(d2 < R * R)) continue;
                        double t = cls[0] * footprint_d2(kern, R, C, d2) * kk;
                        double *sh = sheet + 4 * ((size_t)py * W + px);
                        sh[0] += t;
                        for (int c = 0; c < 3; c++) sh[1 + c] += cls[1 + c] * t;
                        n_pix++;
                        if (px < bx0) bx0 = px;
                        if (px > bx1) bx1 = px;
                        if (py < by0) by0 = py;
                        if (py > by1) by1 = py;
                    }
                }
            }
        if (bx1 < 0) continue;
        n_sheets++;
        /* composite the sheet front to back, and clear it */
        for (int py = by0; py <= by1; py++)
            for (int px = bx0; px <= bx1; px++) {
                double *sh = sheet + 4 * ((size_t)py * W + px), *ac = acc + 4 * ((size_t)py * W + px);
                double tau = sh[0];
                if (tau > 0.0) {
                    double T = exp(-ac[3]), scale = -expm1(-tau) / tau;
                    for (int c = 0; c < 3; c++) ac[c] += T * sh[1 + c] * scale;
                    ac[3] += tau;
                }
                sh[0] = sh[1] = sh[2] = sh[3] = 0.0;
            }
    }
    for (size_t i = 0; i < npix; i++) {
        for (int c = 0; c < 3; c++) {
            double x = acc[4 * i + c];
            rgba[4 * i + c] = x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
        }
        rgba[4 * i + 3] = -expm1(-acc[4 * i + 3]);
    }
    if (opts) {
        opts->splats = n_splats;
        opts->splat_pixels = n_pix;
        opts->sheets = n_sheets;
        opts->principal_axis = p;
    }
    free(sig); free(sheet); free(acc); free(order);
    return QVR_OK;
}
