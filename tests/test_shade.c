/*
 * test_shade.c - shading, scattering, 2D TFs and Sabella's exposure (issue 12): the fixed-point
 * core against the double-precision reference (host-sim/ref/reference.c, ref_render, which
 * evaluates qvr.h's models at every point of its quadrature with exact gradients and shadow rays
 * integrated to the domain's edge), and unit tests of the core's pieces:
 *   a. the reference's lit path against closed forms (a linear ramp under a world light: one
 *      shaded colour everywhere; a uniform slab lit from +x: T_l = exp(-sigma d); a 2D TF
 *      between its gradient nodes; Sabella's exposure E: min(E B, 1));
 *   b. the core's gradient (qvr__gradient_at) against the same operator in double on the same
 *      voxels, and against the analytic gradient of the blobs field;
 *   c. the core's Blinn-Phong colour (qvr__shade_color) against ref_shade_color;
 *   d. whole frames: ml41, blobs and brainsmall, shaded with central and Sobel gradients, on the
 *      fly and precomputed, uniform and cell, front to back and back to front, orthographic and
 *      perspective, one and two lights (camera and world), scattering, 2D TFs, Sabella's
 *      exposure. Each row prints the max error (8-bit LSB) and the PSNR of the core's RGBA16
 *      (premultiplied, no background, all four channels, as tests/test_render.c compares) and
 *      the same figures of the unshaded frame of the same scene, so the shading's own share is
 *      visible. The lines starting "fig" form the accuracy table.
 * Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
 */
#include "test_render_util.h"
#include "test_volumes.h"

#include <time.h>

#include "qvr_internal.h"
#include "ref/reference.h"

#define Q16(x) ((qvr_q16)llround((x) * 65536.0))
/* The reference's target error per channel in the frame comparisons: 1e-4 = 0.026 LSB8, well
 * below every bound, and it keeps the shadow rays of the scattering rows affordable. */
#define REF_TOL 1e-4

/* ---- scenes ------------------------------------------------------------------------------------ */

typedef struct {
    qvr_volume vol;
    void *store;
    qvr_tf_point tf[8];
    size_t tf_n;
    const char *name;
} shscene;

/* TF points from value, r, g, b, a (value 0..255 for u8). */
static qvr_tf_point tfp(double v, double r, double g, double b, double a)
{
    qvr_tf_point p = {(uint32_t)llround(v * 256.0), (uint32_t)llround(r * 65536.0),
                      (uint32_t)llround(g * 65536.0), (uint32_t)llround(b * 65536.0),
                      (uint32_t)llround(a * 65536.0)};
    return p;
}

/* The TFs: vtk-ramp's for ml41 (blue-green-red, opacity from 80), a ramp from 60 for blobs (so
 * each blob shows a lit shell, not a tent's thin band), the mri preset's for brainsmall. Written
 * here so the test does not depend on the preset tables. */
static void tf_ml41(shscene *s)
{
    s->tf[0] = tfp(0, 0, 0, 1, 0), s->tf[1] = tfp(80, 0, 0.625, 0.375, 0);
    s->tf[2] = tfp(128, 0, 1, 0, 0.15), s->tf[3] = tfp(160, 0.25, 0.75, 0, 0.3);
    s->tf[4] = tfp(255, 1, 0, 0, 0.8);
    s->tf_n = 5;
}
static void tf_blobs(shscene *s)
{
    s->tf[0] = tfp(0, 0.9, 0.8, 0.6, 0), s->tf[1] = tfp(60, 0.9, 0.8, 0.6, 0);
    s->tf[2] = tfp(140, 0.9, 0.5, 0.3, 0.6), s->tf[3] = tfp(255, 1, 1, 1, 0.9);
    s->tf_n = 4;
}
static void tf_mri(shscene *s)
{
    s->tf[0] = tfp(0, 0, 0, 0, 0), s->tf[1] = tfp(30, 0.275, 0.125, 0.075, 0);
    s->tf[2] = tfp(60, 0.55, 0.25, 0.15, 0.02), s->tf[3] = tfp(80, 0.667, 0.383, 0.267, 0.05);
    s->tf[4] = tfp(120, 0.9, 0.65, 0.5, 0.193), s->tf[5] = tfp(150, 0.921, 0.721, 0.608, 0.3);
    s->tf[6] = tfp(255, 1, 1, 1, 0.6);
    s->tf_n = 7;
}

static void scene_demo(shscene *s, const char *demo)
{
    memset(s, 0, sizeof *s);
    s->store = test_volume_demo(demo, &s->vol);
    s->name = demo;
    if (strcmp(demo, "ml41") == 0)
        tf_ml41(s);
    else
        tf_blobs(s);
}

/* brainsmall with the mri TF; false when absent (test_volume_brainsmall). */
static bool scene_brainsmall(shscene *s)
{
    memset(s, 0, sizeof *s);
    s->store = test_volume_brainsmall(&s->vol);
    if (!s->store) return false;
    s->name = "brainsmall";
    tf_mri(s);
    return true;
}

static void scene_free(shscene *s)
{
    free(s->store);
    s->store = NULL;
}

static qvr_camera mkcam(qvr_projection p, double az, double el)
{
    qvr_camera c = qvr_camera_default();
    c.projection = p;
    c.azimuth_deg = Q16(az);
    c.elevation_deg = Q16(el);
    return c;
}

static qvr_light mklight(double az, double el, bool world)
{
    qvr_light l = {Q16(az), Q16(el), world};
    return l;
}

/* ---- rendering --------------------------------------------------------------------------------- */

/* The core's RGBA16 frame (premultiplied, no background); the status of the first call that
 * fails, else QVR_OK with *out malloc'd. With cfg->scatter the light grid is built first. */
static qvr_status core_frame(const shscene *s, const qvr_render_config *cfg, const qvr_camera *cam,
                             const qvr_tf2d *t2, uint16_t **out, qvr_stats *stats)
{
    *out = NULL;
    size_t need = qvr_mem_required(&s->vol, cfg);
    if (need == 0) return QVR_ERR_PARAM;
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    assert_non_null(mem);
    assert_non_null(ctx);
    qvr_status st = qvr_init(ctx, mem, need, &s->vol, cfg);
    if (st == QVR_OK) st = t2 ? qvr_set_tf2d(ctx, t2) : qvr_set_tf(ctx, s->tf, s->tf_n);
    if (st == QVR_OK && cfg->scatter) st = qvr_light_volume(ctx, cam, NULL);
    test_sink sink;
    memset(&sink, 0, sizeof sink);
    sink.width = cfg->width, sink.height = cfg->height, sink.strip_rows = cfg->strip_rows;
    sink.bpp = qvr_pixel_bytes(cfg->format);
    sink.pixels = calloc((size_t)cfg->width * cfg->height, sink.bpp);
    assert_non_null(sink.pixels);
    if (st == QVR_OK) st = qvr_render(ctx, cam, test_sink_fn, &sink, stats);
    free(mem);
    free(ctx);
    if (sink.protocol_error) fail_msg("%s", sink.msg);
    if (st != QVR_OK) {
        free(sink.pixels);
        return st;
    }
    *out = (uint16_t *)(void *)sink.pixels;
    return QVR_OK;
}

static double *ref_frame(const shscene *s, const qvr_render_config *cfg, const qvr_camera *cam,
                         const qvr_tf2d *t2, double tol)
{
    qvr_render_config c = *cfg;
    c.integration = QVR_INTEGRATE_UNIFORM; /* ignored by the reference (it integrates exactly) */
    double *r = malloc((size_t)c.width * c.height * 4 * sizeof *r);
    assert_non_null(r);
    ref_options ro;
    memset(&ro, 0, sizeof ro);
    ro.tolerance = tol;
    ro.tf2d = t2;
    qvr_status st = ref_render(&s->vol, t2 ? NULL : s->tf, t2 ? 0 : s->tf_n, cam, &c, r, &ro);
    if (st != QVR_OK) fail_msg("ref_render: %s (%s)", qvr_status_str(st), s->name);
    if (ro.rays_over_budget) fail_msg("ref_render: %llu rays over budget", ro.rays_over_budget);
    return r;
}

typedef struct {
    double max_lsb8, psnr_db;
    uint32_t wx, wy;
} shmetric;

/* RGBA16 against the reference, all four channels, in 8-bit LSB; PSNR = 10 log10(1 / MSE). */
static shmetric compare16(const uint16_t *img, const double *ref, uint32_t W, uint32_t H)
{
    shmetric m = {0, 0, 0, 0};
    double sse = 0;
    size_t n = (size_t)W * H * 4;
    for (size_t i = 0; i < n; i++) {
        double d = img[i] / 65535.0 - ref[i];
        sse += d * d;
        if (fabs(d) * 255.0 > m.max_lsb8)
            m.max_lsb8 = fabs(d) * 255.0, m.wx = (uint32_t)((i / 4) % W),
            m.wy = (uint32_t)((i / 4) / W);
    }
    double mse = sse / (double)n;
    m.psnr_db = mse > 0 ? 10 * log10(1 / mse) : INFINITY;
    return m;
}

static qvr_render_config base_cfg(uint32_t W)
{
    qvr_render_config c = qvr_config_default(W, W);
    c.format = QVR_PIXEL_RGBA16;
    c.strip_rows = W < 16 ? W : 16;
    /* no early termination: the reference is the full integral (the default ERT would leave
     * up to 2^-9 of the light out, 0.5 LSB8 that is not the shading's error) */
    c.ert = 65536;
    return c;
}

/* A 2D TF for a scene: the scene's 1D TF at each value node, its opacity scaled by a ramp in |g|
 * (0 at |g| = 0 to 1 at gmag_max / 2: boundary emphasis, Levoy/Kindlmann style) and its colour
 * tinted towards white with |g|; gmag_max = the volume's largest |g| (central differences),
 * rounded up to UQ24.8. rgba: TF2D table (caller frees). */
static qvr_tf2d make_tf2d(const shscene *s)
{
    const size_t VN = QVR_TF2D_VALUE_NODES, GN = QVR_TF2D_GRAD_NODES;
    uint16_t *rgba = malloc(4 * VN * GN * sizeof *rgba);
    assert_non_null(rgba);
    double *g = ref_gradient_volume(&s->vol, QVR_GRADIENT_CENTRAL), gmax = 0;
    assert_non_null(g);
    size_t nv = (size_t)s->vol.nx * s->vol.ny * s->vol.nz;
    for (size_t i = 0; i < nv; i++)
        gmax = fmax(
            gmax,
            sqrt(g[3 * i] * g[3 * i] + g[3 * i + 1] * g[3 * i + 1] + g[3 * i + 2] * g[3 * i + 2]));
    free(g);
    qvr_tf2d t = {rgba, (uint32_t)ceil(gmax * 256.0)};
    for (size_t j = 0; j < GN; j++) {
        double u = (double)j / (GN - 1), ramp = fmin(1.0, 2.0 * u);
        for (size_t i = 0; i < VN; i++) {
            double a, rgb[3];
            double f = (double)i * (s->vol.type == QVR_VOXEL_U8 ? 1.0 : 256.0);
            ref_tf_eval(s->tf, s->tf_n, fmin(f, s->vol.type == QVR_VOXEL_U8 ? 255.0 : 65535.0), &a,
                        rgb);
            uint16_t *n = rgba + 4 * (i + VN * j);
            for (int ch = 0; ch < 3; ch++)
                n[ch] = (uint16_t)lround(65535.0 * (rgb[ch] + (1.0 - rgb[ch]) * 0.3 * u));
            n[3] = (uint16_t)lround(65535.0 * fmin(1.0, a) * ramp);
        }
    }
    return t;
}

/* ---- a. the reference's lit path against closed forms ----------------------------------------- */

static double *ref_img(const qvr_volume *vol, const qvr_tf_point *tf, size_t n,
                       const qvr_camera *cam, const qvr_render_config *cfg, const qvr_tf2d *t2,
                       double tol)
{
    double *r = malloc((size_t)cfg->width * cfg->height * 4 * sizeof *r);
    assert_non_null(r);
    ref_options ro;
    memset(&ro, 0, sizeof ro);
    ro.tolerance = tol;
    ro.tf2d = t2;
    assert_int_equal(ref_render(vol, tf, n, cam, cfg, r, &ro), QVR_OK);
    return r;
}

/* Ramp along x (v = 4i, i = 0..32, 33 x 17 x 17 u8, spacing 1): central and Sobel both give the
 * world gradient (4, 0, 0) at every voxel away from the x faces, so cells 1..30 in x have N =
 * (1,0,0) exactly. Camera at azimuth 0 (looking along +y, V = (0,-1,0)), a world light at
 * azimuth 90 (L = (1,0,0)): D = 1, H = (1,-1,0)/sqrt 2, S = 2^(-n/2), so with a constant TF
 * (colour c, opacity a) a ray through those cells gives c' (1 - (1-a)^len) with
 * c' = min(1, ka c + kd c + ks 2^(-n/2)), len = 16 unit distances. A second, camera light at
 * 0,0 (L = V) adds nothing (N.L = 0). With a 2D TF whose opacity is linear in |g| between two
 * nodes, the opacity at |g| = 4 is the interpolated one. Scattering, unshaded, albedo 1, light
 * from +x: T_l = exp(-sigma (32 - x)), constant along each ray, so the pixel is
 * c T_l (1 - (1-a)^len). */
static void test_a_reference_closed_forms(void **state)
{
    (void)state;
    const uint32_t NX = 33, NY = 17, NZ = 17, W = 33, H = 17;
    uint8_t *v = malloc((size_t)NX * NY * NZ);
    assert_non_null(v);
    for (uint32_t k = 0; k < NZ; k++)
        for (uint32_t j = 0; j < NY; j++)
            for (uint32_t i = 0; i < NX; i++) v[i + NX * (j + NY * k)] = (uint8_t)(4 * i);
    qvr_volume vol = {v, QVR_VOXEL_U8, NX, NY, NZ, {65536, 65536, 65536}, NULL};
    qvr_tf_point tf[2] = {tfp(0, 0.8, 0.5, 0.25, 0.1), tfp(255, 0.8, 0.5, 0.25, 0.1)};
    /* the scene's values as the reference sees them (UQ16.16 / 65536) */
    const double c[3] = {tf[0].r / 65536.0, tf[0].g / 65536.0, tf[0].b / 65536.0};
    const double a = tf[0].a / 65536.0, len = NY - 1;
    /* orthographic along +y with about one world unit per pixel: pixel px's ray runs at index
     * x = (px + 0.5 - W/2) Hv/H + 16, Hv the (quantised) view height */
    qvr_camera cam = mkcam(QVR_ORTHOGRAPHIC, 0, 0);
    const double R = 0.5 * sqrt(32.0 * 32 + 16 * 16 + 16 * 16);
    cam.view_height_r = Q16(17.0 / R);
    const double Hv = cam.view_height_r / 65536.0 * R;
#define RAY_X(px) (((px) + 0.5 - W / 2.0) * Hv / H + 16.0)
    qvr_render_config cfg = base_cfg(W);
    cfg.height = H, cfg.strip_rows = H;
    cfg.shade = true;
    cfg.light_count = 2;
    cfg.lights[0] = mklight(90, 0, true);
    cfg.lights[1] = mklight(0, 0, false);
    cfg.ambient = Q16(0.2), cfg.diffuse = Q16(0.6), cfg.specular = Q16(0.3), cfg.shininess = Q16(6);
    const double want_c = cfg.ambient / 65536.0 + cfg.diffuse / 65536.0;
    const double spec = cfg.specular / 65536.0 * pow(0.5, cfg.shininess / 65536.0 / 2.0);
    double worst = 0;
    const qvr_gradient ops[2] = {QVR_GRADIENT_CENTRAL, QVR_GRADIENT_SOBEL};
    for (int op = 0; op < 2; op++) {
        cfg.gradient = ops[op];
        double *r = ref_img(&vol, tf, 2, &cam, &cfg, NULL, 1e-9);
        for (uint32_t px = 0; px < W; px++) {
            double x = RAY_X(px);
            if (x < 1.5 || x > 30.5) continue; /* cells whose corners all have g = (4,0,0) */
            for (uint32_t py = 2; py < H - 2; py++) {
                size_t i = (size_t)py * W + px;
                double A = 1 - pow(1 - a, len);
                for (int ch = 0; ch < 3; ch++) {
                    double e = fabs(r[4 * i + ch] - fmin(1.0, want_c * c[ch] + spec) * A);
                    worst = fmax(worst, e);
                }
                worst = fmax(worst, fabs(r[4 * i + 3] - A));
            }
        }
        free(r);
    }
    printf("fig a  reference shaded ramp (central, Sobel; world + camera light): |ref - closed| "
           "%.2e\n",
           worst);
    /* the closed form is exact; the reference's own target error is 1e-9 per channel */
    assert_true(worst < 1e-8);

    /* 2D TF: opacity linear in the gradient node j (0.04 j / 7, rounded to UQ0.16), colour c;
     * gmag_max 15 puts node j at |g| = 15 j / 32, so |g| = 4 lies between nodes 8 and 9. */
    {
        const size_t VN = QVR_TF2D_VALUE_NODES, GN = QVR_TF2D_GRAD_NODES;
        uint16_t *rgba = calloc(4 * VN * GN, sizeof *rgba);
        assert_non_null(rgba);
        for (size_t j = 0; j < GN; j++)
            for (size_t i = 0; i < VN; i++) {
                uint16_t *n = rgba + 4 * (i + VN * j);
                for (int ch = 0; ch < 3; ch++) n[ch] = (uint16_t)lround(c[ch] * 65535.0);
                n[3] = (uint16_t)lround(65535.0 * 0.04 * (double)j / 7.0);
            }
        qvr_tf2d t2 = {rgba, 15 * 256};
        qvr_render_config c2 = cfg;
        c2.shade = false;
        c2.tf2d = true;
        c2.gradient = QVR_GRADIENT_CENTRAL;
        const double pg = 4.0 / (15.0 / 32.0), fg = pg - 8.0;
        double a2 = ((1 - fg) * round(65535.0 * 0.04 * 8.0 / 7.0) +
                     fg * round(65535.0 * 0.04 * 9.0 / 7.0)) /
            65535.0,
               w2 = 0;
        double *r = ref_img(&vol, NULL, 0, &cam, &c2, &t2, 1e-9);
        for (uint32_t px = 0; px < W; px++) {
            double x = RAY_X(px);
            if (x < 1.5 || x > 30.5) continue;
            for (uint32_t py = 2; py < H - 2; py++) {
                size_t i = (size_t)py * W + px;
                double A = 1 - pow(1 - a2, len);
                w2 = fmax(w2, fabs(r[4 * i + 3] - A));
                for (int ch = 0; ch < 3; ch++)
                    w2 = fmax(w2, fabs(r[4 * i + ch] - round(c[ch] * 65535.0) / 65535.0 * A));
            }
        }
        free(r);
        printf("fig a  reference 2D TF on the ramp (|g| = 4 between nodes): |ref - closed| %.2e\n",
               w2);
        assert_true(w2 < 1e-8);
        free(rgba);
    }

    /* scattering, unshaded, albedo 1, world light from +x: T_l = (1 - a)^(32 - x) */
    {
        qvr_render_config c3 = cfg;
        c3.shade = false;
        c3.scatter = true;
        c3.albedo = 65536;
        c3.light_count = 1;
        double w3 = 0;
        double *r = ref_img(&vol, tf, 2, &cam, &c3, NULL, 1e-8);
        for (uint32_t px = 0; px < W; px++) {
            double x = RAY_X(px);
            if (x < 0 || x > 32) continue;
            for (uint32_t py = 2; py < H - 2; py++) {
                size_t i = (size_t)py * W + px;
                double A = 1 - pow(1 - a, len), T = pow(1 - a, 32 - x);
                for (int ch = 0; ch < 3; ch++) w3 = fmax(w3, fabs(r[4 * i + ch] - c[ch] * T * A));
            }
        }
        free(r);
        printf("fig a  reference shadows of a uniform slab: |ref - closed| %.2e\n", w3);
        /* target 1e-8 per channel (the shadow rays get a share of it) */
        assert_true(w3 < 1e-7);
    }

    /* Sabella's exposure: E = 3 gives min(3 B, 1) of the E = 1 frame (same optical depth) */
    {
        qvr_tf_point t1[2] = {tfp(0, 1, 1, 1, 0), tfp(255, 1, 1, 1, 1)};
        qvr_render_config c4 = base_cfg(W);
        c4.height = H, c4.strip_rows = H;
        c4.method = QVR_METHOD_SABELLA;
        c4.sabella_tau = Q16(0.05);
        double *r1 = ref_img(&vol, t1, 2, &cam, &c4, NULL, 1e-9);
        c4.sabella_exposure = Q16(3);
        double *r3 = ref_img(&vol, t1, 2, &cam, &c4, NULL, 1e-9), w4 = 0;
        for (size_t i = 0; i < (size_t)W * H; i++) {
            w4 = fmax(w4, fabs(r3[4 * i + 3] - r1[4 * i + 3]));
            for (int ch = 0; ch < 3; ch++)
                w4 = fmax(w4, fabs(r3[4 * i + ch] - fmin(1.0, 3 * r1[4 * i + ch])));
        }
        printf("fig a  reference Sabella exposure 3: |ref - min(3 B, 1)| %.2e\n", w4);
        assert_true(w4 < 1e-8);
        free(r1);
        free(r3);
    }
#undef RAY_X
    free(v);
}

/* ---- b. the core's gradient ------------------------------------------------------------------- */

/* The operator's gradient in double at index position u (the value's cell and fractions,
 * clamped like the value), from the volume's voxel gradients (ref_voxel_gradient), world
 * scaled. */
static void discrete_gradient(const qvr_volume *vol, qvr_gradient op, const double u[3],
                              double g[3])
{
    int n[3] = {(int)vol->nx, (int)vol->ny, (int)vol->nz}, ci[3];
    double w[3], smin = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    for (int a = 0; a < 3; a++) {
        int last = n[a] - 2 < 0 ? 0 : n[a] - 2;
        double fl = floor(u[a]);
        ci[a] = fl < 0 ? 0 : fl > last ? last : (int)fl;
        w[a] = fmin(1.0, fmax(0.0, u[a] - ci[a]));
        g[a] = 0;
    }
    for (int q = 0; q < 8; q++) {
        double gv[3], wt = 1;
        int p[3];
        for (int a = 0; a < 3; a++) {
            int bit = (q >> a) & 1;
            p[a] = ci[a] + bit < n[a] ? ci[a] + bit : ci[a];
            wt *= bit ? w[a] : 1 - w[a];
        }
        ref_voxel_gradient(vol, op, p[0], p[1], p[2], gv);
        for (int a = 0; a < 3; a++) g[a] += wt * gv[a] * smin / vol->spacing[a];
    }
}

/* The same operator applied in double to the unquantised blobs field 255 f at the voxel centres
 * (world = index - 32): what the core's gradient would be without the u8 rounding. */
static void blobs_ideal_gradient(qvr_gradient op, const double u[3], double g[3])
{
    static const int w[3] = {1, 2, 1};
    double ci[3], fr[3];
    for (int a = 0; a < 3; a++) {
        ci[a] = fmin(floor(u[a]), DEMO_BLOBS_DIM - 2);
        fr[a] = u[a] - ci[a];
        g[a] = 0;
    }
    for (int q = 0; q < 8; q++) {
        double p[3], wt = 1, gv[3];
        for (int a = 0; a < 3; a++) {
            int bit = (q >> a) & 1;
            p[a] = ci[a] + bit - 32;
            wt *= bit ? fr[a] : 1 - fr[a];
        }
        for (int a = 0; a < 3; a++) {
            double D = 0;
            int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
            for (int s = -1; s <= 1; s++)
                for (int t = -1; t <= 1; t++) {
                    if (op == QVR_GRADIENT_CENTRAL && (s || t)) continue;
                    double x1[3] = {p[0], p[1], p[2]}, x0[3];
                    x1[b1] += s, x1[b2] += t;
                    memcpy(x0, x1, sizeof x0);
                    x1[a] += 1, x0[a] -= 1;
                    double d = 255 *
                        (demo_blobs_field(x1[0], x1[1], x1[2]) -
                         demo_blobs_field(x0[0], x0[1], x0[2]));
                    D += (op == QVR_GRADIENT_CENTRAL ? 1 : w[s + 1] * w[t + 1]) * d;
                }
            gv[a] = D / (op == QVR_GRADIENT_CENTRAL ? 2.0 : 32.0);
        }
        for (int a = 0; a < 3; a++) g[a] += wt * gv[a];
    }
}

/* The analytic gradient of 255 f (world units = index steps, spacing 1), where the min(1, .)
 * clamp is not active. */
static void blobs_analytic_gradient(const double p[3], double g[3])
{
    g[0] = g[1] = g[2] = 0;
    for (size_t b = 0; b < demo_blobs_count; b++) {
        const demo_blob *B = &demo_blobs[b];
        double d2 = 0, dx[3];
        for (int a = 0; a < 3; a++) dx[a] = p[a] - B->centre[a], d2 += dx[a] * dx[a];
        double e = B->amplitude * exp(-d2 / (2 * B->width * B->width));
        for (int a = 0; a < 3; a++) g[a] += 255 * e * (-dx[a] / (B->width * B->width));
    }
}

static void test_b_gradient(void **state)
{
    (void)state;
    shscene s;
    scene_demo(&s, "blobs");
    const qvr_gradient ops[2] = {QVR_GRADIENT_CENTRAL, QVR_GRADIENT_SOBEL};
    const qvr_normals nrm[2] = {QVR_NORMALS_ON_THE_FLY, QVR_NORMALS_PRECOMPUTED};
    for (int oi = 0; oi < 2; oi++)
        for (int ni = 0; ni < 2; ni++) {
            qvr_render_config cfg = base_cfg(16);
            cfg.shade = true;
            cfg.gradient = ops[oi];
            cfg.normals = nrm[ni];
            size_t need = qvr_mem_required(&s.vol, &cfg);
            assert_true(need > 0);
            void *mem = malloc(need);
            qvr_context *ctx = malloc(qvr_context_size());
            assert_non_null(mem);
            assert_non_null(ctx);
            assert_int_equal(qvr_init(ctx, mem, need, &s.vol, &cfg), QVR_OK);
            test_rng rng = {test_seed(12 + (uint64_t)(2 * oi + ni))};
            double w_disc = 0, w_disc_rel = 0, w_ana = 0, w_ana_bound = 0, gmax = 0;
            int bad = 0;
            for (int it = 0; it < 20000; it++) {
                double u[3], pw[3];
                int64_t pos[3];
                for (int a = 0; a < 3; a++) {
                    pos[a] = (int64_t)(rng_unit(&rng) * 64.0 * 4294967296.0);
                    u[a] = (double)pos[a] / 4294967296.0;
                    pw[a] = u[a] - 32;
                }
                if (demo_blobs_field(pw[0], pw[1], pw[2]) > 0.97) continue; /* near the clamp */
                int32_t g8[3];
                qvr__gradient_at(ctx, pos, g8);
                double gc[3] = {g8[0] / 256.0, g8[1] / 256.0, g8[2] / 256.0}, gd[3], gi[3], ga[3];
                discrete_gradient(&s.vol, ops[oi], u, gd);
                blobs_ideal_gradient(ops[oi], u, gi);
                blobs_analytic_gradient(pw, ga);
                double gl = sqrt(gd[0] * gd[0] + gd[1] * gd[1] + gd[2] * gd[2]);
                gmax = fmax(gmax, gl);
                for (int a = 0; a < 3; a++) {
                    double e = fabs(gc[a] - gd[a]);
                    /* Bound against the same operator on the same voxels. On the fly: the
                     * fractions are floored to 2^-11 of a cell (QVR__FRAC_BITS), which moves the
                     * blend by at most 2^-11 times the corner gradients' spread per axis (on the
                     * smooth blobs within a few |g| at the point: 4 |g| allowed) for 3 axes, 7
                     * blends floor in Q.11 (7 * 2^-11 of a difference unit, at most 1/2 of a
                     * value unit each: under 7/2048), and the result is rounded to 2^-8 (2^-9).
                     * Precomputed: qvr.h's quantisation, m to 1/255 of g_max and n to 1/127 per
                     * component, so per component at most g_max (0.5/255 + 0.5/127 +
                     * 0.25/(127*255)) plus |n| != 1 after rounding (sqrt(3) 0.5/127 relative):
                     * 0.0105 g_max, plus 0.01 for the scaling's own rounding. */
                    double tol = ni ? 0.0105 * ctx->grad_gmax_q8 / 256.0 + 0.01
                                    : 7.0 * gl * 4.0 / 2048.0 + 7.0 / 2048.0 + 1.0 / 512.0;
                    w_disc = fmax(w_disc, e);
                    w_disc_rel = fmax(w_disc_rel, e / tol);
                    if (e > tol && bad++ < 5)
                        printf("    FAIL b %s %s at (%.4f %.4f %.4f) axis %d: core %.5f double "
                               "%.5f (bound %.4f)\n",
                               ops[oi] ? "sobel" : "central", ni ? "precomputed" : "on the fly",
                               u[0], u[1], u[2], a, gc[a], gd[a], tol);
                    /* Against the analytic gradient: the operator's own truncation and smoothing
                     * (the ideal-discrete - analytic difference, computed here exactly), the
                     * voxels' u8 rounding (each voxel within 0.5: central (0.5 + 0.5) / 2,
                     * Sobel 16 (0.5 + 0.5) / 32: 0.5 either way, kept by the convex blend),
                     * plus the fixed-point bound above. */
                    double ea = fabs(gc[a] - ga[a]), ba = fabs(gi[a] - ga[a]) + 0.5 + tol;
                    w_ana = fmax(w_ana, ea);
                    w_ana_bound = fmax(w_ana_bound, ea / ba);
                    if (ea > ba && bad++ < 5)
                        printf("    FAIL b %s %s analytic at (%.3f %.3f %.3f) axis %d: core %.4f "
                               "analytic %.4f "
                               "(bound %.4f)\n",
                               ops[oi] ? "sobel" : "central", ni ? "precomputed" : "on the fly",
                               pw[0], pw[1], pw[2], a, gc[a], ga[a], ba);
                }
            }
            printf("fig b  gradient %-7s %-11s max |core - double operator| %.4f (%.2f of bound), "
                   "max |core - analytic| %.3f (%.2f of bound), max |g| %.1f value/voxel\n",
                   ops[oi] ? "sobel" : "central", ni ? "precomputed" : "on-the-fly", w_disc,
                   w_disc_rel, w_ana, w_ana_bound, gmax);
            free(mem);
            free(ctx);
            if (bad)
                fail_msg("case b: %d gradient components outside the bounds (listed above)", bad);
        }
    scene_free(&s);
}

/* ---- c. the core's Blinn-Phong colour --------------------------------------------------------- */

static void rand_unit(test_rng *r, double v[3])
{
    double n;
    do {
        for (int a = 0; a < 3; a++) v[a] = rng_range(r, -1, 1);
        n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    } while (n < 0.1 || n > 1);
    for (int a = 0; a < 3; a++) v[a] /= n;
}

static void test_c_blinn_phong(void **state)
{
    (void)state;
    test_rng rng = {test_seed(1234)};
    double worst = 0, worst_spec_n = 0;
    int bad = 0;
    for (int it = 0; it < 200000; it++) {
        qvr__shade_frame f;
        memset(&f, 0, sizeof f);
        f.shade = (it & 3) != 3;
        f.scatter = (it & 1) != 0;
        f.lights = 1 + (uint32_t)(rng_u32(&rng) & 1);
        qvr_render_config cfg = qvr_config_default(1, 1);
        cfg.shade = f.shade, cfg.scatter = f.scatter, cfg.light_count = f.lights;
        cfg.ambient = (qvr_q16)(rng_u32(&rng) % 65537),
        cfg.diffuse = (qvr_q16)(rng_u32(&rng) % 65537);
        cfg.specular = (qvr_q16)(rng_u32(&rng) % 65537);
        cfg.shininess = (qvr_q16)(65536 + rng_u32(&rng) % (127u * 65536u + 1));
        cfg.albedo = (qvr_q16)(rng_u32(&rng) % 65537);
        f.ka_q30 = (uint32_t)cfg.ambient << 14, f.kd_q30 = (uint32_t)cfg.diffuse << 14;
        f.ks_q30 = (uint32_t)cfg.specular << 14, f.shininess_q16 = cfg.shininess;
        f.albedo_q30 = f.scatter ? (uint32_t)cfg.albedo << 14 : 0;
        f.unscattered_q30 = (1u << 30) - f.albedo_q30;
        for (int a = 0; a < 3; a++) f.ratio_q16[a] = 65536;
        double L[2][3], V[3], dirv[3];
        for (uint32_t l = 0; l < f.lights; l++) {
            rand_unit(&rng, L[l]);
            for (int a = 0; a < 3; a++) f.L[l][a] = (int32_t)lround(L[l][a] * 1073741824.0);
        }
        rand_unit(&rng, dirv);
        int32_t dir[3];
        for (int a = 0; a < 3; a++) dir[a] = (int32_t)lround(dirv[a] * 1073741824.0);
        f.view_fixed = false;
        qvr__shade_ray r;
        qvr__shade_ray_setup(&f, dir, &r);
        /* the double model with the core's own unit vectors, so this measures the colour
         * arithmetic (normalisation of g, dot products, the power, the sums and the clamp) */
        ref_shade_model m;
        memset(&m, 0, sizeof m);
        m.shade = f.shade, m.scatter = f.scatter, m.lights = f.lights;
        m.ka = cfg.ambient / 65536.0, m.kd = cfg.diffuse / 65536.0, m.ks = cfg.specular / 65536.0;
        m.shininess = cfg.shininess / 65536.0, m.albedo = f.scatter ? cfg.albedo / 65536.0 : 0;
        for (uint32_t l = 0; l < f.lights; l++)
            for (int a = 0; a < 3; a++) m.L[l][a] = f.L[l][a] / 1073741824.0;
        for (int a = 0; a < 3; a++) V[a] = r.V[a] / 1073741824.0;
        double gu[3], gmag = exp(rng_range(&rng, log(1.0 / 256), log(2e4)));
        rand_unit(&rng, gu);
        int32_t g8[3];
        double g[3];
        for (int a = 0; a < 3; a++)
            g8[a] = (int32_t)lround(gu[a] * gmag * 256.0), g[a] = g8[a] / 256.0;
        uint32_t T[QVR_MAX_LIGHTS], cin[3], cout[3];
        double Td[QVR_MAX_LIGHTS], cd[3], want[3];
        for (uint32_t l = 0; l < QVR_MAX_LIGHTS; l++)
            T[l] = rng_u32(&rng) >> 1, Td[l] = T[l] / 2147483648.0;
        for (int ch = 0; ch < 3; ch++) cin[ch] = rng_u32(&rng) % 32769u, cd[ch] = cin[ch] / 32768.0;
        qvr__shade_color(&r, g8, T, cin, cout);
        ref_shade_color(&m, cd, g, V, Td, want);
        for (int ch = 0; ch < 3; ch++) {
            double e = fabs(cout[ch] / 32768.0 - want[ch]) * 32768.0; /* LSB of UQ1.15 */
            /* Bound: the UQ1.15 output is floored (1 LSB), the white specular term floored
             * separately to UQ1.15 (1 LSB), the products and dot products floor in Q2.30
             * (< 0.01 LSB), the power's error (qvr_pow_uq31, a few 2^-31 relative: < 0.01
             * LSB) and the normalisation of g (QVR_NORMALIZE_MAG_MAX_REL_ERR_Q32: ~2^-31
             * per component) amplified by the power's slope n (N.H)^(n-1) <= n <= 128 and by
             * the coefficient sum (< 4): < 0.01 LSB. 2.5 LSB leaves room for those and for the
             * case where N.L or N.H sits within rounding of 0 (the core and double then take
             * different sides of max(0, .) with a difference that is itself tiny). */
            worst = fmax(worst, e);
            if (e > 2.5 && bad++ < 5)
                printf("    FAIL c shade %d scatter %d lights %u n %.2f: channel %d core %u double "
                       "%.2f "
                       "(LSB of UQ1.15)\n",
                       f.shade, f.scatter, f.lights, m.shininess, ch, cout[ch], want[ch] * 32768.0);
        }
        worst_spec_n = fmax(worst_spec_n, m.shininess);
    }
    printf("fig c  Blinn-Phong colour: max |core - double| %.3f LSB of UQ1.15 (%.4f LSB8) over "
           "200000 random cases (n up to %.1f)\n",
           worst, worst / 128.5, worst_spec_n);
    if (bad) fail_msg("case c: %d colours outside 2.5 LSB of UQ1.15 (listed above)", bad);
}

/* ---- e. the light-attenuation grid at its grid points ---------------------------------------- */

/* The core's T_l at each grid point (qvr_light_volume: a shadow ray from the point through the
 * ray caster's uniform walk) against the exact T_l there (ref_light_transmittance), so the
 * shadow rays' own error is seen apart from the grid's trilinear interpolation. */
static void test_e_light_grid(void **state)
{
    (void)state;
    const char *demos[2] = {"ml41", "blobs"};
    int bad = 0;
    for (int di = 0; di < 2; di++)
        for (int li = 0; li < 2; li++)
            for (int gi = 0; gi < 2; gi++) {
                shscene s;
                scene_demo(&s, demos[di]);
                qvr_render_config cfg = base_cfg(16);
                cfg.scatter = true;
                cfg.step = Q16(0.25);
                cfg.light_grid_log2 = (uint32_t)gi;
                cfg.light_count = 1;
                cfg.lights[0] = li ? mklight(20, 30, false) : mklight(-60, 45, true);
                qvr_camera cam = mkcam(QVR_ORTHOGRAPHIC, 30, 20);
                size_t need = qvr_mem_required(&s.vol, &cfg);
                assert_true(need > 0);
                void *mem = malloc(need);
                qvr_context *ctx = malloc(qvr_context_size());
                assert_non_null(mem);
                assert_non_null(ctx);
                assert_int_equal(qvr_init(ctx, mem, need, &s.vol, &cfg), QVR_OK);
                assert_int_equal(qvr_set_tf(ctx, s.tf, s.tf_n), QVR_OK);
                assert_int_equal(qvr_light_volume(ctx, &cam, NULL), QVR_OK);
                const uint32_t *m = ctx->light_dims;
                size_t np = (size_t)m[0] * m[1] * m[2];
                double *u = malloc(np * 3 * sizeof *u), *T = malloc(np * sizeof *T);
                uint32_t *Tc = malloc(np * sizeof *Tc);
                assert_non_null(u);
                assert_non_null(T);
                assert_non_null(Tc);
                const uint32_t n[3] = {s.vol.nx, s.vol.ny, s.vol.nz};
                size_t i = 0;
                for (uint32_t z = 0; z < m[2]; z++)
                    for (uint32_t y = 0; y < m[1]; y++)
                        for (uint32_t x = 0; x < m[0]; x++, i++) {
                            const uint32_t g[3] = {x, y, z};
                            int64_t pos[3];
                            for (int a = 0; a < 3; a++) {
                                uint32_t at = g[a] << cfg.light_grid_log2;
                                if (at > n[a] - 1) at = n[a] - 1;
                                u[3 * i + a] = at;
                                pos[a] = (int64_t)at << 32;
                            }
                            uint32_t tl[QVR_MAX_LIGHTS];
                            qvr__light_at(ctx, pos, tl);
                            Tc[i] = tl[0];
                        }
                ref_options ro;
                memset(&ro, 0, sizeof ro);
                ro.tolerance = 1e-7;
                assert_int_equal(
                    ref_light_transmittance(&s.vol, s.tf, s.tf_n, &cam, &cfg, u, np, T, &ro),
                    QVR_OK);
                double worst = 0, wsum = 0;
                size_t wi = 0;
                for (i = 0; i < np; i++) {
                    double e = fabs(Tc[i] / 2147483648.0 - T[i]);
                    wsum += e;
                    if (e > worst) worst = e, wi = i;
                }
                printf("fig e  light grid %-5s %-6s light, grid 2^%d: at grid points max |T_core - "
                       "T_exact| %.5f at (%g %g %g) "
                       "(core %.5f exact %.5f), mean %.6f over %zu points\n",
                       demos[di], li ? "camera" : "world", gi, worst, u[3 * wi], u[3 * wi + 1],
                       u[3 * wi + 2], Tc[wi] / 2147483648.0, T[wi], wsum / (double)np, np);
                /* between grid points: the grid's trilinear interpolation of T_l */
                double cworst = 0;
                test_rng rng = {test_seed(99 + (uint64_t)(2 * di + li))};
                const size_t nr = 4000;
                double *ur = malloc(nr * 3 * sizeof *ur), *Tr = malloc(nr * sizeof *Tr), iworst = 0;
                uint32_t *Tcr = malloc(nr * sizeof *Tcr);
                assert_non_null(ur);
                assert_non_null(Tr);
                assert_non_null(Tcr);
                for (size_t r = 0; r < nr; r++) {
                    int64_t pos[3];
                    for (int a = 0; a < 3; a++) {
                        pos[a] = (int64_t)(rng_unit(&rng) * (n[a] - 1) * 4294967296.0);
                        ur[3 * r + a] = (double)pos[a] / 4294967296.0;
                    }
                    uint32_t tl[QVR_MAX_LIGHTS];
                    qvr__light_at(ctx, pos, tl);
                    Tcr[r] = tl[0];
                }
                assert_int_equal(
                    ref_light_transmittance(&s.vol, s.tf, s.tf_n, &cam, &cfg, ur, nr, Tr, &ro),
                    QVR_OK);
                /* the same interpolation of the exact T_l at the grid points around each point: what
             * the grid can do at best */
                double *uc = malloc(nr * 8 * 3 * sizeof *uc), *Tg = malloc(nr * 8 * sizeof *Tg),
                       gworst = 0;
                assert_non_null(uc);
                assert_non_null(Tg);
                const double G = (double)(1u << cfg.light_grid_log2);
                for (size_t r = 0; r < nr; r++)
                    for (int q = 0; q < 8; q++)
                        for (int a = 0; a < 3; a++) {
                            double c0 = fmin(floor(ur[3 * r + a] / G), m[a] - 2.0);
                            uc[3 * (8 * r + (size_t)q) + a] =
                                fmin((c0 + ((q >> a) & 1)) * G, n[a] - 1.0);
                        }
                assert_int_equal(
                    ref_light_transmittance(&s.vol, s.tf, s.tf_n, &cam, &cfg, uc, nr * 8, Tg, &ro),
                    QVR_OK);
                for (size_t r = 0; r < nr; r++) {
                    double Ti = 0;
                    for (int q = 0; q < 8; q++) {
                        double w = 1;
                        for (int a = 0; a < 3; a++) {
                            double c0 = fmin(floor(ur[3 * r + a] / G), m[a] - 2.0);
                            double f = fmin(1.0, (ur[3 * r + a] - c0 * G) / G);
                            w *= ((q >> a) & 1) ? f : 1 - f;
                        }
                        Ti += w * Tg[8 * r + (size_t)q];
                    }
                    iworst = fmax(iworst, fabs(Tcr[r] / 2147483648.0 - Tr[r]));
                    gworst = fmax(gworst, fabs(Ti - Tr[r]));
                    cworst = fmax(cworst, fabs(Tcr[r] / 2147483648.0 - Ti));
                }
                printf(
                    "fig e  light grid %-5s %-6s light, grid 2^%d: between grid points max |T_core "
                    "- T_exact| %.5f, "
                    "interpolated exact grid - exact %.5f, core - interpolated exact grid %.5f\n",
                    demos[di], li ? "camera" : "world", gi, iworst, gworst, cworst);
                free(uc);
                free(Tg);
                free(ur);
                free(Tr);
                free(Tcr);
                /* Bounds. At the grid points: the shadow rays are the ray caster's uniform walk at
             * cfg.step = 0.25, whose midpoint rule on a smooth optical depth errs like h^2, plus
             * the UQ1.15 storage (2^-16): measured 0.0020 at most (ml41, blobs; both lights, grids
             * 2^0 and 2^1); 0.005 leaves a margin of 2.5, and a shadow ray that loses or doubles
             * a stretch of its medium is off by far more. Between them: the core's lookup against
             * the same trilinear interpolation of the exact grid values (so the lookup's
             * fractions, UQ1.15 blends and the grid values' own error): measured 0.0014, bound
             * 0.005 as well. The grid's interpolation itself (interpolated exact - exact, printed:
             * up to 0.57 on ml41 at 2^1, where a shadow's edge or an opaque layer of a voxel
             * falls between grid points) is the method's approximation, stated, not bounded. */
                if (worst > 0.005 || cworst > 0.005) {
                    bad++;
                    printf("    FAIL e %s %s light: grid points %.5f, lookup %.5f (bounds 0.005)\n",
                           demos[di], li ? "camera" : "world", worst, cworst);
                }
                free(u);
                free(T);
                free(Tc);
                free(mem);
                free(ctx);
                scene_free(&s);
            }
    if (bad) fail_msg("case e: %d light grid(s) off the exact T_l by more than 0.01", bad);
}

/* ---- d. whole frames -------------------------------------------------------------------------- */

enum { SC_ML41, SC_BLOBS, SC_BRAIN, SC_COUNT };

typedef struct {
    const char *label;
    int scene;
    bool shade, scatter, tf2d;
    qvr_gradient grad;
    qvr_normals normals;
    qvr_integration integ;
    qvr_order order;
    qvr_projection proj;
    int lights; /* 1: a camera light at (20, 30); 2: plus a world light at (-60, 45) */
    double step; /* uniform step (voxels) */
    uint32_t grid; /* light_grid_log2 (scattering) */
    double exposure; /* > 0: Sabella (gamma 1, tau 1) with this exposure instead */
    uint32_t size;
    double max_lsb8; /* bound on the max error, 8-bit LSB */
    double psnr_db; /* bound on the PSNR (at least) */
} frame_case;

#define FT QVR_ORDER_FRONT_TO_BACK
#define BT QVR_ORDER_BACK_TO_FRONT
#define UNI QVR_INTEGRATE_UNIFORM
#define CEL QVR_INTEGRATE_CELL
#define CEN QVR_GRADIENT_CENTRAL
#define SOB QVR_GRADIENT_SOBEL
#define FLY QVR_NORMALS_ON_THE_FLY
#define PRE QVR_NORMALS_PRECOMPUTED
#define ORT QVR_ORTHOGRAPHIC
#define PER QVR_PERSPECTIVE

/* Bounds (max error in 8-bit LSB, PSNR in dB of the RGBA16 frame against ref_render). Error
 * sources of the lit core beyond the unshaded ones (tests/test_render.c's, printed in the
 * "unshaded" column of each row):
 *  - shading where the colour is evaluated: one shaded colour per uniform step (its midpoint
 *    sample) or per DDA cell segment (its midpoint), while the reference shades every point of
 *    its quadrature. The shaded colour varies much faster along a ray than the TF colour: it
 *    follows the normal, which turns within a voxel or two on ml41 (fM = 6 on 41^3, near the
 *    grid's Nyquist limit), and it jumps where the normal is turned to face the viewer (N.V = 0
 *    with a light off the view axis) and where |g| passes near 0. Convergence measured with the
 *    camera light of the rows: ml41 shaded 17.7 / 6.3 / 2.1 LSB8 at steps 1/4, 1/16, 1/64
 *    (about h^0.8: the jumps), blobs 2.09 / 0.55 / 0.14 (h^1), so the core and the reference
 *    agree on the model and the remainder is the per-step evaluation. The cell scheme shades
 *    once per segment (up to sqrt 3 voxels): like step 1.
 *  - precomputed normals: the quantisation (case b: 0.11 to 0.14 value/voxel of |g| <= 48):
 *    +0.15 LSB8 on ml41, within the rows' margin.
 *  - scattering: the light grid's trilinear interpolation of T_l between grid points (case e:
 *    up to 0.57 of T on ml41 at grid 2^1, 0.39 at 2^0, where a shadow's edge or an opaque layer
 *    lies between grid points) dominates: 78 LSB8 / 29 dB on ml41 at 2^1, 43 LSB8 at 2^0; the
 *    grid values themselves are within 0.002 of the exact T_l (case e).
 *  - 2D TFs: opacity and colour from |g| at the sample as well (the same per-step evaluation of
 *    a quantity that varies with the normal field), bilinear 257 x 33 table.
 *  - Sabella's exposure E multiplies B and so B's error by E (ml41: 0.48 LSB8 unexposed, 1.9 at
 *    E = 4; blobs: 1.17 and 6.5 at E = 8).
 *  - the reference: target 1e-4 per channel (0.026 LSB8).
 * Each bound is the measured max of the core as of this writing times 1.5 (rounded up to two
 * digits), and the PSNR bound 3 dB below the measured one (rounded down to 0.5 dB), as in
 * tests/test_render.c: room for harmless changes of rounding, while a real regression (a wrong
 * normal, light direction or shadow, a lost segment) moves these figures by far more. f2b and
 * b2f take the same samples here; their frames differ by compositing rounding only (the same
 * figures to the printed digits), so each pair shares its bounds. */
/* clang-format off */
static const frame_case frame_cases[] = {
    /* label                      scene     shade  scat   tf2d   grad nrm  integ ord proj L step grid E size max psnr */
    {"shade central fly uni f2b", SC_ML41, true, false, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 64, 18.0, 48.5},
    {"shade central fly uni b2f", SC_ML41, true, false, false, CEN, FLY, UNI, BT, ORT, 1, 0.25, 1, 0, 64, 18.0, 48.5},
    {"shade central fly step1", SC_ML41, true, false, false, CEN, FLY, UNI, FT, ORT, 1, 1, 1, 0, 64, 110.0, 32.5},
    {"shade central fly cell f2b", SC_ML41, true, false, false, CEN, FLY, CEL, FT, ORT, 1, 1, 1, 0, 64, 140.0, 32.5},
    {"shade sobel fly uni b2f", SC_ML41, true, false, false, SOB, FLY, UNI, BT, ORT, 1, 0.25, 1, 0, 64, 12.0, 51.5},
    {"shade central pre uni f2b", SC_ML41, true, false, false, CEN, PRE, UNI, FT, ORT, 1, 0.25, 1, 0, 64, 19.0, 48.5},
    {"shade sobel pre cell b2f 2L", SC_ML41, true, false, false, SOB, PRE, CEL, BT, ORT, 2, 1, 1, 0, 64, 95.0, 32.5},
    {"shade central fly persp 2L", SC_ML41, true, false, false, CEN, FLY, UNI, FT, PER, 2, 0.25, 1, 0, 64, 21.0, 45.0},
    {"scatter unshaded uni f2b", SC_ML41, false, true, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 48, 120.0, 26.0},
    {"scatter unshaded grid 2^0", SC_ML41, false, true, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 0, 0, 48, 64.0, 32.5},
    {"scatter shaded cell b2f 2L", SC_ML41, true, true, false, CEN, FLY, CEL, BT, ORT, 2, 1, 1, 0, 32, 180.0, 27.5},
    {"tf2d unshaded uni f2b", SC_ML41, false, false, true, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 64, 3.9, 64.5},
    {"tf2d shaded sobel cell b2f", SC_ML41, true, false, true, SOB, FLY, CEL, BT, ORT, 1, 1, 1, 0, 64, 66.0, 37.0},
    {"sabella exposure 4 uni", SC_ML41, false, false, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 4, 64, 2.9, 73.5},
    {"shade central fly uni f2b", SC_BLOBS, true, false, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 64, 3.2, 68.0},
    {"shade sobel fly cell b2f 2L", SC_BLOBS, true, false, false, SOB, FLY, CEL, BT, ORT, 2, 1, 1, 0, 64, 24.0, 52.0},
    {"shade central pre uni persp", SC_BLOBS, true, false, false, CEN, PRE, UNI, FT, PER, 1, 0.25, 1, 0, 64, 2.2, 70.0},
    {"scatter shaded uni f2b", SC_BLOBS, true, true, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 48, 19.0, 56.5},
    {"tf2d shaded uni f2b", SC_BLOBS, true, false, true, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 64, 2.9, 68.0},
    {"sabella exposure 8 cell", SC_BLOBS, false, false, false, CEN, FLY, CEL, FT, ORT, 1, 1, 1, 8, 64, 9.9, 54.0},
    {"shade central fly uni f2b", SC_BRAIN, true, false, false, CEN, FLY, UNI, FT, ORT, 1, 0.25, 1, 0, 64, 5.1, 62.5},
    {"shade sobel pre cell b2f 2L", SC_BRAIN, true, false, false, SOB, PRE, CEL, BT, ORT, 2, 1, 1, 0, 64, 24.0, 45.5},
    {"scatter shaded uni f2b", SC_BRAIN, true, true, false, CEN, FLY, UNI, FT, ORT, 1, 0.5, 1, 0, 32, 9.5, 56.5},
};
/* clang-format on */

static const char *scene_names[SC_COUNT] = {"ml41", "blobs", "brainsmall"};

static void test_d_frames(void **state)
{
    (void)state;
    shscene scenes[SC_COUNT];
    bool have[SC_COUNT];
    scene_demo(&scenes[SC_ML41], "ml41");
    scene_demo(&scenes[SC_BLOBS], "blobs");
    have[SC_ML41] = have[SC_BLOBS] = true;
    have[SC_BRAIN] = scene_brainsmall(&scenes[SC_BRAIN]);
    const double cam_az[SC_COUNT] = {30, -40, 110}, cam_el[SC_COUNT] = {20, 15, 10};
    int bad = 0;
    printf("fig d  %-10s %-28s %4s  %9s %8s  %9s %8s  %s\n", "scene", "case", "size", "max LSB8",
           "PSNR dB", "unshaded", "PSNR", "bounds");
    for (size_t ci = 0; ci < sizeof frame_cases / sizeof frame_cases[0]; ci++) {
        const frame_case *fc = &frame_cases[ci];
        if (!have[fc->scene]) continue;
        shscene *s = &scenes[fc->scene];
        qvr_camera cam = mkcam(fc->proj, cam_az[fc->scene], cam_el[fc->scene]);
        qvr_render_config cfg = base_cfg(fc->size);
        cfg.integration = fc->integ;
        cfg.order = fc->order;
        cfg.step = Q16(fc->step);
        cfg.gradient = fc->grad;
        cfg.normals = fc->normals;
        cfg.light_count = (uint32_t)fc->lights;
        cfg.lights[0] = mklight(20, 30, false);
        cfg.lights[1] = mklight(-60, 45, true);
        cfg.light_grid_log2 = fc->grid;
        if (fc->exposure > 0) {
            cfg.method = QVR_METHOD_SABELLA;
            cfg.sabella_exposure = Q16(fc->exposure);
        }
        qvr_tf2d t2 = {NULL, 0};
        if (fc->tf2d) t2 = make_tf2d(s);
        /* the unshaded frame of the same scene: the core's error without the lit model */
        qvr_render_config plain = cfg;
        uint16_t *img0 = NULL, *img = NULL;
        plain.tf2d = fc->tf2d;
        plain.sabella_exposure = 0; /* Sabella rows: the exposure is what they add */
        qvr_status st0 = core_frame(s, &plain, &cam, fc->tf2d ? &t2 : NULL, &img0, NULL);
        if (st0 != QVR_OK)
            fail_msg("core (unshaded) %s %s: %s", s->name, fc->label, qvr_status_str(st0));
        double *ref0 = ref_frame(s, &plain, &cam, fc->tf2d ? &t2 : NULL, REF_TOL);
        shmetric m0 = compare16(img0, ref0, cfg.width, cfg.height);
        cfg.shade = fc->shade;
        cfg.scatter = fc->scatter;
        cfg.tf2d = fc->tf2d;
        qvr_stats stats;
        qvr_status st = core_frame(s, &cfg, &cam, fc->tf2d ? &t2 : NULL, &img, &stats);
        if (st != QVR_OK) fail_msg("core %s %s: %s", s->name, fc->label, qvr_status_str(st));
        double *ref = ref_frame(s, &cfg, &cam, fc->tf2d ? &t2 : NULL, REF_TOL);
        shmetric m = compare16(img, ref, cfg.width, cfg.height);
        bool fail = m.max_lsb8 > fc->max_lsb8 || m.psnr_db < fc->psnr_db;
        printf("fig d  %-10s %-28s %4u  %9.3f %8.2f  %9.3f %8.2f  (%.1f, %.1f)%s\n",
               scene_names[fc->scene], fc->label, fc->size, m.max_lsb8, m.psnr_db, m0.max_lsb8,
               m0.psnr_db, fc->max_lsb8, fc->psnr_db, fail ? "  FAIL" : "");
        if (fail) {
            bad++;
            printf("    worst pixel (%u,%u)\n", m.wx, m.wy);
        }
        /* the core counts gradient evaluations exactly when a gradient is needed (none is
         * touched when shading and 2D TFs are off) */
        if ((fc->shade || fc->tf2d) != (stats.gradients > 0)) {
            bad++;
            printf("    FAIL %s %s: stats.gradients %llu\n", s->name, fc->label,
                   (unsigned long long)stats.gradients);
        }
        free(img0);
        free(ref0);
        free(img);
        free(ref);
        free((void *)t2.rgba);
    }
    for (int i = 0; i < SC_COUNT; i++)
        if (have[i]) scene_free(&scenes[i]);
    if (bad) fail_msg("case d: %d frame(s) outside their bounds (listed above)", bad);
}

int main(void)
{
    clock_t t0 = clock();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_a_reference_closed_forms),
        cmocka_unit_test(test_b_gradient),
        cmocka_unit_test(test_c_blinn_phong),
        cmocka_unit_test(test_e_light_grid),
        cmocka_unit_test(test_d_frames),
    };
    /* QVR_TEST_FILTER=pattern runs the matching cases only (cmocka's test filter) */
    const char *filter = getenv("QVR_TEST_FILTER");
    if (filter && *filter) cmocka_set_test_filter(filter);
    int r = cmocka_run_group_tests_name("test_shade", tests, NULL, NULL);
    printf("test_shade: %.1f s CPU\n", (double)(clock() - t0) / CLOCKS_PER_SEC);
    return r;
}
