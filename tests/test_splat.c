/*
 * test_splat.c - accuracy of the core's splatting (issue 11: QVR_METHOD_SPLAT, QVR_METHOD_HSPLAT)
 * against its yardsticks:
 *   ref_splat (host-sim/ref/splat_ref.c): the same method in double, so core - ref_splat is the
 *     fixed-point error alone;
 *   ref_render (host-sim/ref/reference.c): the exact ray integral of the trilinear field, so
 *     ref_splat - ref_render is the method's own approximation (another reconstruction kernel,
 *     pre-classified voxels, sheets).
 * Cases (each prints its figures; the lines starting "fig" form the table for the closing note):
 *   a. closed form: one non-zero voxel's footprint (optical depth per pixel) against the kernel's
 *      analytic line integral, and (Gaussian) against w sqrt(2 pi) times a 2D Gaussian;
 *   b. constant block seen along an axis: the box formula within the kernel's partition-of-unity
 *      ripple;
 *   c. core against ref_splat: ml41, blobs, blobs16 (u16), ml41 with anisotropic spacing,
 *      brainsmall (real MRI, when present); orthographic and perspective, both kernels, front to
 *      back and back to front, RGB888;
 *   d. core against ref_render on ml41, blobs and brainsmall with the derived tolerance, and the
 *      size of the core's perspective approximation (ref_splat local against exact);
 *   e. the hierarchy: lod 0 = the flat splatter byte for byte; the lod_error table;
 *   f. banding: splat_rows 1, 7, 0 and two workers on qvr_render_rows give the same bytes;
 *   g. popping across the principal-axis switch at 45 degrees, splatting and ray casting.
 * A core that refuses the splatting methods fails every case (the host core is built with
 * QVR_ENABLE_SPLAT).
 */
#include "test_render_util.h"
#include "test_volumes.h"

#include <pthread.h>

#include "io/tf.h"
#include "qvr_tables.h"
#include "ref/reference.h"
#include "ref/splat_ref.h"

#define LSB8 255.0

/* ---- scenes ---------------------------------------------------------------------------------- */

typedef test_scene sscene;


/* A u8 volume of n^3 zeros (the caller sets voxels) with spacing sp. */
static uint8_t *scene_empty(sscene *s, uint32_t n, const double sp[3], const char *name)
{
    memset(s, 0, sizeof *s);
    uint8_t *v = calloc((size_t)n * n * n, 1);
    assert_non_null(v);
    s->store = v;
    s->vol.voxels = v;
    s->vol.type = QVR_VOXEL_U8;
    s->vol.nx = s->vol.ny = s->vol.nz = n;
    for (int a = 0; a < 3; a++) s->vol.spacing[a] = (qvr_q16)llround(sp[a] * 65536.0);
    snprintf(s->name, sizeof s->name, "%s", name);
    return v;
}

static void scene_free_s(sscene *s) { free(s->store); s->store = NULL; }

static const uint16_t test_bg[3] = {16384, 32768, 49152}; /* 0.25, 0.5, 0.75 of 65535 */

static qvr_render_config splat_cfg(uint32_t W, uint32_t H, qvr_method m, qvr_splat_kernel k,
                                   qvr_pixel_format fmt, qvr_order order)
{
    qvr_render_config c = qvr_config_default(W, H);
    c.method = m;
    c.format = fmt;
    c.order = order;
    /* no early termination: the reference is the full sum (the default ERT would leave up to
     * 2^-9 of the light out, another 0.5 LSB8 that is not fixed-point error) */
    c.ert = 65536;
    memcpy(c.background, test_bg, sizeof test_bg);
    c.splat_kernel = k;
    c.splat_radius = 0;
    c.splat_rows = 0;
    c.lod_error = 0;
    c.lod_pixels = 0;
    return c;
}


static const char *kname(qvr_splat_kernel k) { return k == QVR_KERNEL_CONE ? "cone" : "gauss"; }
static const char *pname(qvr_projection p) { return p == QVR_PERSPECTIVE ? "persp" : "ortho"; }

/* Whether the core renders splatting yet: QVR_ERR_PARAM from qvr_mem_required/qvr_init (the
 * method not implemented) means no. Cached. */
static int core_splat_state = -1;
static bool core_has_splat(void)
{
    if (core_splat_state < 0) {
        uint8_t vox[27] = {0};
        vox[13] = 255;
        qvr_volume v = {vox, QVR_VOXEL_U8, 3, 3, 3, {65536, 65536, 65536}, NULL};
        qvr_render_config c = splat_cfg(8, 8, QVR_METHOD_SPLAT, QVR_KERNEL_GAUSS, QVR_PIXEL_RGB888,
                                        QVR_ORDER_FRONT_TO_BACK);
        qvr_tf_point tf[2] = {tf_point(0, 1, 1, 1, 0), tf_point(255, 1, 1, 1, 0.5)};
        qvr_camera cam = qvr_camera_default();
        void *img = NULL;
        qvr_status st = test_render(&v, tf, 2, &cam, &c, &img, NULL);
        free(img);
        core_splat_state = st == QVR_OK;
        if (st != QVR_OK)
            printf("    core: splatting not available (%s): the core parts of the cases are "
                   "not run\n", qvr_status_str(st));
    }
    return core_splat_state == 1;
}

/* The host core is built with QVR_ENABLE_SPLAT: a core that refuses splatting fails the test. */
#define SKIP_WITHOUT_CORE()                                                                        \
    do {                                                                                           \
        if (!core_has_splat()) fail_msg("the core refuses QVR_METHOD_SPLAT (QVR_ENABLE_SPLAT=%d)", \
                                        QVR_ENABLE_SPLAT);                                         \
    } while (0)

/* Renders with the core; fails the test on an error status. */
static void *core_img(const sscene *s, const qvr_camera *cam, const qvr_render_config *cfg,
                      qvr_stats *stats)
{
    void *img = NULL;
    qvr_stats st_local;
    qvr_status st = test_render(&s->vol, s->tf, s->tf_n, cam, cfg, &img, stats ? stats : &st_local);
    if (st != QVR_OK)
        fail_msg("core: %s (%s %s method %d kernel %d)", qvr_status_str(st), s->name,
                 pname(cam->projection), (int)cfg->method, (int)cfg->splat_kernel);
    return img;
}

/* ref_splat's perspective footprints: the core's (the ray through the voxel's centre), each
 * pixel's own ray, or the forward footprint scaled by the magnification. */
enum { PERSP_LOCAL, PERSP_EXACT, PERSP_SCALE };

static double *splat_ref_img(const sscene *s, const qvr_camera *cam, const qvr_render_config *cfg,
                             int mode, ref_splat_options *o_out)
{
    double *r = malloc((size_t)cfg->width * cfg->height * 4 * sizeof *r);
    assert_non_null(r);
    ref_splat_options o;
    memset(&o, 0, sizeof o);
    o.exact_perspective = mode == PERSP_EXACT;
    o.local_perspective = mode == PERSP_LOCAL;
    qvr_status st = ref_splat_render(&s->vol, s->tf, s->tf_n, cam, cfg, r, &o);
    if (st != QVR_OK) fail_msg("ref_splat: %s", qvr_status_str(st));
    if (o_out) *o_out = o;
    return r;
}

static double *ray_ref_img(const sscene *s, const qvr_camera *cam, const qvr_render_config *cfg)
{
    qvr_render_config c = *cfg;
    c.method = QVR_METHOD_EMISSION_ABSORPTION;
    c.splat_kernel = QVR_KERNEL_GAUSS;
    double *r = malloc((size_t)c.width * c.height * 4 * sizeof *r);
    assert_non_null(r);
    ref_options ro = {1e-5, 0, 0, NULL}; /* 1e-5 per channel: 0.003 LSB8 */
    qvr_status st = ref_render(&s->vol, s->tf, s->tf_n, cam, &c, r, &ro);
    if (st != QVR_OK) fail_msg("ref_render: %s", qvr_status_str(st));
    return r;
}

/* ---- metrics, 8-bit LSB ------------------------------------------------------------------------ */

typedef struct {
    double max, rmse;
    uint32_t wx, wy;
} smetric;

/* Composited colour (x = C + bg (1 - A)) of a double image at pixel i, channel ch, in [0,1]. */
static inline double comp(const double *r, size_t i, int ch)
{
    return r[4 * i + ch] + test_bg[ch] / 65535.0 * (1.0 - r[4 * i + 3]);
}

/* core RGB888 against a double image composited on the background */
static smetric cmp888(const uint8_t *img, const double *ref, uint32_t W, uint32_t H)
{
    smetric m = {0, 0, 0, 0};
    double sse = 0;
    for (size_t i = 0; i < (size_t)W * H; i++)
        for (int ch = 0; ch < 3; ch++) {
            double e = fabs(img[3 * i + ch] - LSB8 * comp(ref, i, ch));
            sse += e * e;
            if (e > m.max) m.max = e, m.wx = (uint32_t)(i % W), m.wy = (uint32_t)(i / W);
        }
    m.rmse = sqrt(sse / ((double)W * H * 3));
    return m;
}

/* two double images, both composited */
static smetric cmp_dd(const double *a, const double *b, uint32_t W, uint32_t H)
{
    smetric m = {0, 0, 0, 0};
    double sse = 0;
    for (size_t i = 0; i < (size_t)W * H; i++)
        for (int ch = 0; ch < 3; ch++) {
            double e = LSB8 * fabs(comp(a, i, ch) - comp(b, i, ch));
            sse += e * e;
            if (e > m.max) m.max = e, m.wx = (uint32_t)(i % W), m.wy = (uint32_t)(i / W);
        }
    m.rmse = sqrt(sse / ((double)W * H * 3));
    return m;
}

/* core RGBA16 (premultiplied, no background) against a double image, all four channels: the
 * fixed-point error without the 8-bit output rounding */
static smetric cmp16(const uint16_t *img, const double *ref, uint32_t W, uint32_t H)
{
    smetric m = {0, 0, 0, 0};
    double sse = 0;
    for (size_t i = 0; i < (size_t)W * H * 4; i++) {
        double e = LSB8 * fabs(img[i] / 65535.0 - ref[i]);
        sse += e * e;
        if (e > m.max) m.max = e, m.wx = (uint32_t)((i / 4) % W), m.wy = (uint32_t)((i / 4) / W);
    }
    m.rmse = sqrt(sse / ((double)W * H * 4));
    return m;
}

/* largest byte difference of two RGB888 images */
static int maxdiff888(const uint8_t *a, const uint8_t *b, uint32_t W, uint32_t H)
{
    int m = 0;
    for (size_t i = 0; i < (size_t)W * H * 3; i++) {
        int d = abs((int)a[i] - (int)b[i]);
        if (d > m) m = d;
    }
    return m;
}

/* ---- footprint-table error bounds (src/qvr_tables.h, LSB of 2^-15 of the footprint's peak) ---- */
#ifdef QVR_SPLAT_GAUSS_MAX_ERR_LSB
#define SPLAT_GAUSS_ERR ((double)QVR_SPLAT_GAUSS_MAX_ERR_LSB)
#else
#define SPLAT_GAUSS_ERR 4.0 /* stated bound until qvr_tables.h names it */
#endif
#ifdef QVR_SPLAT_CONE_MAX_ERR_LSB
#define SPLAT_CONE_ERR ((double)QVR_SPLAT_CONE_MAX_ERR_LSB)
#else
#define SPLAT_CONE_ERR 4.0
#endif

/* ---- a. closed form: one voxel ---------------------------------------------------------------- */

/* Index-space distance of voxel centre P (index coordinates) from pixel (px,py)'s ray, computed
 * independently of splat_ref.c: the test's own camera (test_render_util.h), the line in index
 * space, d^2 = |w|^2 - (w.n)^2. Also k (unit distances per index length along the ray). */
static double index_dist(const test_cam *tc, const qvr_volume *v, const double P[3], uint32_t px,
                         uint32_t py, double unit_world, double *k)
{
    double o[3], d[3], sp[3], n[3] = {v->nx, v->ny, v->nz}, oi[3], di[3];
    test_cam_ray(tc, px, py, o, d);
    for (int a = 0; a < 3; a++) {
        sp[a] = v->spacing[a] / 65536.0;
        oi[a] = o[a] / sp[a] + (n[a] - 1) / 2;
        di[a] = d[a] / sp[a];
    }
    double dl = sqrt(di[0] * di[0] + di[1] * di[1] + di[2] * di[2]);
    *k = 1.0 / (dl * unit_world);
    double w[3], wn = 0, ww = 0;
    for (int a = 0; a < 3; a++) {
        w[a] = P[a] - oi[a];
        wn += w[a] * di[a] / dl;
        ww += w[a] * w[a];
    }
    double d2 = ww - wn * wn;
    return d2 > 0 ? sqrt(d2) : 0;
}

typedef struct {
    const char *name;
    double sp[3];
    double az, el;
    qvr_projection proj;
    qvr_splat_kernel kern;
} onevox_case;

static void test_a_closed_form(void **state)
{
    (void)state;
    const onevox_case cases[] = {
        {"axis", {1, 1, 1}, 0, 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS},
        {"oblique", {1, 1, 1}, 30, 20, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS},
        {"aniso 1,1,2", {1, 1, 2}, 30, 35, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS},
        {"axis", {1, 1, 1}, 0, 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_CONE},
        {"oblique", {1, 1, 1}, 30, 20, QVR_ORTHOGRAPHIC, QVR_KERNEL_CONE},
        {"aniso 1,1,2", {1, 1, 2}, 30, 35, QVR_ORTHOGRAPHIC, QVR_KERNEL_CONE},
    };
    const uint32_t N = 9, W = 64, H = 64;
    const double a_tf = 0.5; /* alpha of the voxel: sigma = ln 2 per unit distance */
    bool core = core_has_splat();
    int bad = 0;
    for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ci++) {
        const onevox_case *oc = &cases[ci];
        sscene s;
        uint8_t *v = scene_empty(&s, N, oc->sp, "onevox");
        v[(N * N * N) / 2] = 255;
        s.tf[0] = tf_point(0, 1, 1, 1, 0);
        s.tf[1] = tf_point(255, 1, 1, 1, a_tf);
        s.tf_n = 2;
        qvr_camera cam = test_camera(oc->proj, oc->az, oc->el);
        qvr_render_config cfg = splat_cfg(W, H, QVR_METHOD_SPLAT, oc->kern, QVR_PIXEL_RGBA16,
                                          QVR_ORDER_FRONT_TO_BACK);
        double alpha, rgb[3];
        ref_splat_tf_eval(s.tf, s.tf_n, 255.0, &alpha, rgb);
        const double sigma = -log1p(-alpha), R = ref_splat_radius(&cfg);
        const double smin = fmin(oc->sp[0], fmin(oc->sp[1], oc->sp[2]));
        const double P[3] = {(N - 1) / 2.0, (N - 1) / 2.0, (N - 1) / 2.0};
        test_cam tc;
        test_cam_setup(&tc, &s.vol, &cam, W, H);
        double *ref = splat_ref_img(&s, &cam, &cfg, PERSP_LOCAL, NULL);
        uint16_t *img = core ? core_img(&s, &cam, &cfg, NULL) : NULL;

        /* Bounds on the core's optical depth tau = -ln(1 - A):
         *  - the footprint table: its helper's worst error, ERR LSB of 2^-15 of the peak F(0)
         *    (qvr_tables.h), plus 1 LSB for the sigma, k and peak roundings and the product;
         *  - the footprint's position: the core computes d from Q16.16 positions through its
         *    camera (sin/cos table error 3e-9); an allowance of 2^-12 voxel for d, times the
         *    footprint's largest slope |F'| (measured in double below);
         *  - the RGBA16 alpha: +-0.5 LSB16, so tau moves by 0.5/65535/(1 - A).
         * Against the 2D Gaussian (untruncated): plus the truncation's largest effect on F,
         * max_d |F_trunc(d) - exp(-d^2/2s^2)/(2 pi s^2)|, computed here. */
        double f0 = ref_splat_footprint(oc->kern, R, 0.0), slope = 0, trunc = 0;
        double s_g = R / 3.0;
        for (int i = 0; i <= 4000; i++) {
            double d = R * 1.2 * i / 4000.0, h = 1e-6;
            if (d + h < R && d > h)
                slope = fmax(slope, fabs(ref_splat_footprint(oc->kern, R, d + h) -
                                         ref_splat_footprint(oc->kern, R, d - h)) / (2 * h));
            double g2 = exp(-d * d / (2 * s_g * s_g)) / (2 * M_PI * s_g * s_g);
            trunc = fmax(trunc, fabs(ref_splat_footprint(oc->kern, R, d) - g2));
        }
        double err_lsb = oc->kern == QVR_KERNEL_CONE ? SPLAT_CONE_ERR : SPLAT_GAUSS_ERR;
        double ref_worst = 0, core_worst = 0, core_worst_ratio = 0, g2_worst = 0, g2_ratio = 0;
        double tau_peak = 0;
        for (uint32_t py = 0; py < H; py++)
            for (uint32_t px = 0; px < W; px++) {
                size_t i = (size_t)py * W + px;
                double k;
                double d = index_dist(&tc, &s.vol, P, px, py, 1.0 * smin, &k);
                double want = sigma * k * ref_splat_footprint(oc->kern, R, d);
                tau_peak = fmax(tau_peak, want);
                /* the reference itself: its optical depth is the closed form (one slice) */
                double tref = -log1p(-ref[4 * i + 3]);
                ref_worst = fmax(ref_worst, fabs(tref - want));
                if (!img) continue;
                double A = img[4 * i + 3] / 65535.0;
                double tcore = -log1p(-fmin(A, 1 - 1e-9));
                double tol = sigma * k * (f0 * (err_lsb + 1) / 32768.0 + slope / 4096.0) +
                             0.5 / 65535.0 / (1 - A) + 1e-12;
                double e = fabs(tcore - want);
                core_worst = fmax(core_worst, e);
                core_worst_ratio = fmax(core_worst_ratio, e / tol);
                if (e > tol && bad++ < 5)
                    printf("    FAIL a %s %s pixel (%u,%u): d %.4f core tau %.6g closed form %.6g "
                           "(|diff| %.3g > bound %.3g)\n", kname(oc->kern), oc->name, px, py, d,
                           tcore, want, e, tol);
                if (oc->kern == QVR_KERNEL_GAUSS) {
                    double g2 = sigma * k * exp(-d * d / (2 * s_g * s_g)) / (2 * M_PI * s_g * s_g);
                    double e2 = fabs(tcore - g2), tol2 = tol + sigma * k * trunc;
                    g2_worst = fmax(g2_worst, e2);
                    g2_ratio = fmax(g2_ratio, e2 / tol2);
                    if (e2 > tol2 && bad++ < 5)
                        printf("    FAIL a gauss-2D %s pixel (%u,%u): core tau %.6g 2D Gaussian "
                               "%.6g (bound %.3g)\n", oc->name, px, py, tcore, g2, tol2);
                }
            }
        printf("fig a  %-5s %-12s tau peak %.5f  ref_splat-closed %.1e  ", kname(oc->kern),
               oc->name, tau_peak, ref_worst);
        if (img) {
            printf("core-closed %.2e (%.2f of bound)", core_worst, core_worst_ratio);
            if (oc->kern == QVR_KERNEL_GAUSS)
                printf("  core-2D-Gaussian %.2e (%.2f of bound incl. truncation %.2e)", g2_worst,
                       g2_ratio, sigma * trunc / smin);
        } else
            printf("core: skipped");
        printf("\n");
        /* the reference's own closed form: double rounding only */
        if (ref_worst > 1e-12) {
            printf("    FAIL a ref_splat %s %s: %.3g from the closed form\n", kname(oc->kern),
                   oc->name, ref_worst);
            bad++;
        }
        free(ref);
        free(img);
        scene_free_s(&s);
    }
    if (bad) fail_msg("case a: %d pixel(s) outside the bounds (listed above)", bad);
    if (!core) SKIP_WITHOUT_CORE();
}

/* ---- b. constant block ------------------------------------------------------------------------ */

/* The kernel's footprint summed over the 2D integer lattice at position x (the projection of the
 * 3D partition of unity along an axis); its mean over the unit cell is the kernel's integral, 1.
 * Returns max |S - 1| over a 64 x 64 grid of the cell (S is smooth: finer grids change the 4th
 * digit only). */
static double lattice_ripple(qvr_splat_kernel kern, double R)
{
    double worst = 0;
    int m = (int)ceil(R) + 1;
    for (int a = 0; a < 64; a++)
        for (int b = 0; b < 64; b++) {
            double x = a / 64.0, y = b / 64.0, S = 0;
            for (int i = -m; i <= m; i++)
                for (int j = -m; j <= m; j++)
                    S += ref_splat_footprint(kern, R, sqrt((x - i) * (x - i) + (y - j) * (y - j)));
            worst = fmax(worst, fabs(S - 1));
        }
    return worst;
}

static void test_b_constant_block(void **state)
{
    (void)state;
    const uint32_t N = 24, W = 64, H = 64;
    const int lo = 4, hi = 19, ylo = 8, yhi = 15; /* x, z in [4,19]; 8 voxels deep along y */
    const double depth = yhi - ylo + 1;
    bool core = core_has_splat();
    int bad = 0;
    for (int kk = 0; kk < 2; kk++) {
        qvr_splat_kernel kern = kk ? QVR_KERNEL_CONE : QVR_KERNEL_GAUSS;
        sscene s;
        const double sp[3] = {1, 1, 1};
        uint8_t *v = scene_empty(&s, N, sp, "block");
        for (int z = lo; z <= hi; z++)
            for (int y = ylo; y <= yhi; y++)
                for (int x = lo; x <= hi; x++) v[x + N * (y + N * z)] = 200;
        /* alpha 0.1 per unit distance from value 1 up: the block's voxels all have it */
        s.tf[0] = tf_point(0, 1, 0.5, 0.25, 0);
        s.tf[1] = tf_point(1, 1, 0.5, 0.25, 0.1);
        s.tf_n = 2;
        qvr_camera cam = test_camera(QVR_ORTHOGRAPHIC, 0, 0); /* forward = +y exactly */
        qvr_render_config cfg = splat_cfg(W, H, QVR_METHOD_SPLAT, kern, QVR_PIXEL_RGBA16,
                                          QVR_ORDER_FRONT_TO_BACK);
        double alpha, rgb[3];
        ref_splat_tf_eval(s.tf, s.tf_n, 200, &alpha, rgb);
        const double sigma = -log1p(-alpha), R = ref_splat_radius(&cfg);
        const double box = sigma * depth; /* the box formula: sigma times the thickness (unit
                                             distances: 8 voxel steps of spacing 1) */
        const double ripple = lattice_ripple(kern, R);
        double *ref = splat_ref_img(&s, &cam, &cfg, PERSP_LOCAL, NULL);
        uint16_t *img = core ? core_img(&s, &cam, &cfg, NULL) : NULL;
        test_cam tc;
        test_cam_setup(&tc, &s.vol, &cam, W, H);
        /* Interior pixels: every lattice column within R of the ray is inside the block, so the
         * ray sees the infinite lattice's sum S(x): tau = box * S(x), |S - 1| <= ripple.
         * Core bound: the ripple, plus the footprint table's error on each of the columns that
         * reach the ray (at most pi (R+1)^2 of them, each at most ERR+1 LSB of 2^-15 of F(0),
         * as in case a), plus the RGBA16 alpha rounding 0.5/65535/(1 - A). */
        double f0 = ref_splat_footprint(kern, R, 0);
        double cols = M_PI * (R + 1) * (R + 1);
        double err_lsb = kern == QVR_KERNEL_CONE ? SPLAT_CONE_ERR : SPLAT_GAUSS_ERR;
        double ref_dev = 0, ref_ripple = 0, core_dev = 0, core_ratio = 0;
        int interior = 0;
        for (uint32_t py = 0; py < H; py++)
            for (uint32_t px = 0; px < W; px++) {
                double o[3], d[3];
                test_cam_ray(&tc, px, py, o, d);
                /* index coordinates of the ray's x and z (it runs along y) */
                double xi = o[0] + (N - 1) / 2.0, zi = o[2] + (N - 1) / 2.0;
                if (xi - R < lo || xi + R > hi || zi - R < lo || zi + R > hi) continue;
                interior++;
                size_t i = (size_t)py * W + px;
                /* the exact lattice sum at this ray, for the reference's own check */
                double S = 0;
                for (int z = lo; z <= hi; z++)
                    for (int x = lo; x <= hi; x++)
                        S += ref_splat_footprint(kern, R, sqrt((xi - x) * (xi - x) + (zi - z) * (zi - z)));
                double tref = -log1p(-ref[4 * i + 3]);
                ref_dev = fmax(ref_dev, fabs(tref - box * S));
                ref_ripple = fmax(ref_ripple, fabs(tref / box - 1));
                if (!img) continue;
                double A = img[4 * i + 3] / 65535.0, tcore = -log1p(-A);
                double tol = box * (ripple + cols * f0 * (err_lsb + 1) / 32768.0) +
                             0.5 / 65535.0 / (1 - A);
                double e = fabs(tcore - box);
                core_dev = fmax(core_dev, e / box);
                core_ratio = fmax(core_ratio, e / tol);
                if (e > tol && bad++ < 5)
                    printf("    FAIL b %s pixel (%u,%u): core tau %.6g, box %.6g (bound %.3g)\n",
                           kname(kern), px, py, tcore, box, tol);
            }
        printf("fig b  %-5s box tau %.5f  lattice ripple %.2e  interior px %d  ref_splat: "
               "|tau/box-1| %.2e, vs lattice sum %.1e  ", kname(kern), box, ripple, interior,
               ref_ripple, ref_dev);
        if (img)
            printf("core: |tau/box-1| %.2e (%.2f of bound)\n", core_dev, core_ratio);
        else
            printf("core: skipped\n");
        if (ref_dev > 1e-11 || ref_ripple > ripple + 1e-9) {
            printf("    FAIL b ref_splat %s: %.3g from the lattice sum, ripple %.3g > %.3g\n",
                   kname(kern), ref_dev, ref_ripple, ripple);
            bad++;
        }
        if (interior < 100) {
            printf("    FAIL b: only %d interior pixels\n", interior);
            bad++;
        }
        free(ref);
        free(img);
        scene_free_s(&s);
    }
    if (bad) fail_msg("case b: %d failure(s) (listed above)", bad);
    if (!core) SKIP_WITHOUT_CORE();
}

/* ---- c, d. scenes ------------------------------------------------------------------------------ */

typedef struct {
    const char *label;
    const char *demo;
    const char *tf;
    double az, el;
    double sp[3]; /* 0 = the demo's spacing */
    bool zoom;    /* the volume overflows the image (footprints cut by every image edge):
                     orthographic view height 1 R instead of 2, perspective fov 15 instead of 30 */
} vol_case;

static const vol_case c_scenes[] = {
    {"ml41", "ml41", "vtk-ramp", 30, 20, {0, 0, 0}, false},
    {"blobs", "blobs", "vtk-tent", -40, 15, {0, 0, 0}, false},
    {"blobs16", "blobs16", "vtk-tent", -40, 15, {0, 0, 0}, false},
    {"ml41-sp1,1,1.5", "ml41", "vtk-ramp", 30, 20, {1, 1, 1.5}, false},
    {"ml41-zoom", "ml41", "vtk-ramp", 30, 20, {0, 0, 0}, true},
    {"brainsmall", "brainsmall", "mri", 110, 10, {0, 0, 0}, false},
};
#define N_C_SCENES (sizeof c_scenes / sizeof c_scenes[0])

static bool load_case(sscene *s, const vol_case *vc)
{
    if (strcmp(vc->demo, "brainsmall") == 0) {
        memset(s, 0, sizeof *s);
        s->store = test_volume_brainsmall(&s->vol);
        if (!s->store) return false;
        if (tf_preset(vc->tf, QVR_VOXEL_U8, s->tf, &s->tf_n) != 0) fail_msg("no TF %s", vc->tf);
        snprintf(s->name, sizeof s->name, "%s", vc->label);
        return true;
    }
    test_scene_demo(s, vc->demo, vc->tf);
    if (vc->sp[0] > 0)
        for (int a = 0; a < 3; a++) s->vol.spacing[a] = (qvr_q16)llround(vc->sp[a] * 65536.0);
    snprintf(s->name, sizeof s->name, "%s", vc->label);
    return true;
}

/* Case c tolerance (8-bit LSB, RGB888 against ref_splat composited on the background):
 *  - the output rounding: 0.5 (the background alone, 0.25/0.5/0.75 of 255, leaves 0.25 or 0.5);
 *  - the fixed-point path, at most 0.5 together:
 *    the footprint table: QVR_SPLAT_GAUSS_MAX_ERR_LSB / _CONE_ (15 and 25 LSB of 2^-15 of the
 *    peak: a relative error of each footprint, so of every pixel's optical depth, below 7.6e-4;
 *    the light it moves is below 7.6e-4 of full scale, 0.2 LSB8);
 *    the slab gain (1 - e^-tau)/tau: QVR_GAIN_MAX_ERR_LSB (4.0e-5 of 1: 0.01 LSB8) and the exp
 *    table (QVR_EXP_MAX_ERR_LSB of 2^-31 per sheet: < 0.001 LSB8 over 100 sheets);
 *    sigma (UQ4.28) and colour (UQ1.15) per voxel, the sheet's UQ6.26 sums and the image's
 *    UQ1.31 accumulator: rounding of 2^-16 or finer per step, < 100 * 2^-16 = 0.4 LSB8 over
 *    100 sheets in the worst case (typically ~0.01);
 *    the footprint's position: Q.32 pixel coordinates, negligible.
 * So max <= 1.0 (the ray caster's bar). RMSE: rounding alone gives 1/sqrt(12) = 0.29 on varied
 * pixels and 0.25 to 0.5 on the background; 0.40 leaves the fixed-point path 0.2 in quadrature.
 * The RGBA16 column (no 8-bit rounding, premultiplied, no background) shows the fixed-point
 * error itself. */
#define TOL_C_MAX 1.0
#define TOL_C_RMSE 0.40

static qvr_camera case_cam(const vol_case *vc, qvr_projection proj)
{
    qvr_camera c = test_camera(proj, vc->az, vc->el);
    if (vc->zoom) {
        if (proj == QVR_PERSPECTIVE) c.fov_deg = 15 * 65536;
        else c.view_height_r = 65536;
    }
    return c;
}

static void test_c_fixed_vs_ref_splat(void **state)
{
    (void)state;
    SKIP_WITHOUT_CORE();
    const uint32_t W = 64, H = 64;
    int bad = 0;
    printf("fig c  %-15s %-5s %-5s %-3s  %8s %8s  %9s\n", "scene", "proj", "kern", "ord",
           "max", "rmse", "max(16b)");
    for (size_t si = 0; si < N_C_SCENES; si++) {
        sscene s;
        if (!load_case(&s, &c_scenes[si])) continue;
        for (int pj = 0; pj < 2; pj++)
            for (int kk = 0; kk < 2; kk++) {
                qvr_projection proj = pj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
                qvr_splat_kernel kern = kk ? QVR_KERNEL_CONE : QVR_KERNEL_GAUSS;
                qvr_camera cam = case_cam(&c_scenes[si], proj);
                qvr_render_config cfg = splat_cfg(W, H, QVR_METHOD_SPLAT, kern, QVR_PIXEL_RGB888,
                                                  QVR_ORDER_FRONT_TO_BACK);
                double *ref = splat_ref_img(&s, &cam, &cfg, PERSP_LOCAL, NULL);
                for (int ord = 0; ord < 2; ord++) {
                    cfg.order = ord ? QVR_ORDER_BACK_TO_FRONT : QVR_ORDER_FRONT_TO_BACK;
                    cfg.format = QVR_PIXEL_RGB888;
                    uint8_t *img = core_img(&s, &cam, &cfg, NULL);
                    cfg.format = QVR_PIXEL_RGBA16;
                    uint16_t *img16 = core_img(&s, &cam, &cfg, NULL);
                    smetric m = cmp888(img, ref, W, H), m16 = cmp16(img16, ref, W, H);
                    printf("fig c  %-15s %-5s %-5s %-3s  %8.3f %8.3f  %9.3f\n", s.name,
                           pname(proj), kname(kern), ord ? "b2f" : "f2b", m.max, m.rmse, m16.max);
                    if (m.max > TOL_C_MAX || m.rmse > TOL_C_RMSE) {
                        bad++;
                        printf("    FAIL c %s %s %s %s: max %.3f LSB8 at (%u,%u), RMSE %.3f "
                               "(bounds %.2f, %.2f)\n", s.name, pname(proj), kname(kern),
                               ord ? "b2f" : "f2b", m.max, m.wx, m.wy, m.rmse, TOL_C_MAX, TOL_C_RMSE);
                    }
                    free(img);
                    free(img16);
                }
                free(ref);
            }
        scene_free_s(&s);
    }

    /* Variants on ml41 and blobs: kernel radii, unit distances, a non-square image, a close wide
     * perspective, the default early termination (which leaves out less than 2^-9 of the light:
     * +0.5 LSB8 on the bound). */
    typedef struct {
        const char *label;
        size_t scene;
        qvr_projection proj;
        qvr_splat_kernel kern;
        double radius, unit;
        uint32_t w, h;
        double dist_r, fov;
        bool ert_default;
    } c_variant;
    const c_variant vars[] = {
        {"gauss R 0.5", 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS, 0.5, 0, 64, 64, 0, 0, false},
        {"gauss R 1.2", 0, QVR_PERSPECTIVE, QVR_KERNEL_GAUSS, 1.2, 0, 64, 64, 0, 0, false},
        {"gauss R 3", 1, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS, 3.0, 0, 64, 64, 0, 0, false},
        {"cone R 0.75", 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_CONE, 0.75, 0, 64, 64, 0, 0, false},
        {"cone R 4", 0, QVR_PERSPECTIVE, QVR_KERNEL_CONE, 4.0, 0, 64, 64, 0, 0, false},
        {"unit 0.25", 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS, 0, 0.25, 64, 64, 0, 0, false},
        {"unit 4", 1, QVR_PERSPECTIVE, QVR_KERNEL_CONE, 0, 4.0, 64, 64, 0, 0, false},
        {"80x48", 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS, 0, 0, 80, 48, 0, 0, false},
        {"48x80 persp", 1, QVR_PERSPECTIVE, QVR_KERNEL_GAUSS, 0, 0, 48, 80, 0, 0, false},
        {"close d1.2 fov60", 0, QVR_PERSPECTIVE, QVR_KERNEL_GAUSS, 0, 0, 64, 64, 1.2, 60, false},
        {"close d1.2 fov60", 1, QVR_PERSPECTIVE, QVR_KERNEL_CONE, 0, 0, 64, 64, 1.2, 60, false},
        {"default ERT", 0, QVR_ORTHOGRAPHIC, QVR_KERNEL_GAUSS, 0, 0, 64, 64, 0, 0, true},
        {"default ERT", 0, QVR_PERSPECTIVE, QVR_KERNEL_CONE, 0, 0, 64, 64, 0, 0, true},
    };
    printf("fig c  %-15s %-16s %-5s %-5s  %8s %8s  %9s  %s\n", "variant", "", "proj", "kern",
           "max", "rmse", "max(16b)", "persp local-exact max/rms");
    for (size_t vi = 0; vi < sizeof vars / sizeof vars[0]; vi++) {
        const c_variant *cv = &vars[vi];
        sscene s;
        assert_true(load_case(&s, &c_scenes[cv->scene]));
        qvr_camera cam = case_cam(&c_scenes[cv->scene], cv->proj);
        if (cv->dist_r > 0) cam.distance_r = (qvr_q16)llround(cv->dist_r * 65536.0);
        if (cv->fov > 0) cam.fov_deg = (qvr_q16)llround(cv->fov * 65536.0);
        qvr_render_config cfg = splat_cfg(cv->w, cv->h, QVR_METHOD_SPLAT, cv->kern, QVR_PIXEL_RGB888,
                                          QVR_ORDER_FRONT_TO_BACK);
        cfg.splat_radius = (qvr_q16)llround(cv->radius * 65536.0);
        cfg.unit_distance = (qvr_q16)llround(cv->unit * 65536.0);
        if (cv->ert_default) cfg.ert = QVR_ERT_DEFAULT;
        double *ref = splat_ref_img(&s, &cam, &cfg, PERSP_LOCAL, NULL);
        uint8_t *img = core_img(&s, &cam, &cfg, NULL);
        cfg.format = QVR_PIXEL_RGBA16;
        uint16_t *img16 = core_img(&s, &cam, &cfg, NULL);
        smetric m = cmp888(img, ref, cv->w, cv->h), m16 = cmp16(img16, ref, cv->w, cv->h);
        printf("fig c  %-15s %-16s %-5s %-5s  %8.3f %8.3f  %9.3f", s.name, cv->label,
               pname(cv->proj), kname(cv->kern), m.max, m.rmse, m16.max);
        if (cv->proj == QVR_PERSPECTIVE) {
            double *ex = splat_ref_img(&s, &cam, &cfg, PERSP_EXACT, NULL); /* each pixel's own ray */
            smetric mx = cmp_dd(ref, ex, cv->w, cv->h);
            printf("  %7.2f / %6.3f", mx.max, mx.rmse);
            free(ex);
        }
        printf("\n");
        double tol_max = TOL_C_MAX + (cv->ert_default ? 0.5 : 0.0);
        if (m.max > tol_max || m.rmse > TOL_C_RMSE) {
            bad++;
            printf("    FAIL c %s %s: max %.3f LSB8 at (%u,%u), RMSE %.3f (bounds %.2f, %.2f)\n",
                   s.name, cv->label, m.max, m.wx, m.wy, m.rmse, tol_max, TOL_C_RMSE);
        }
        free(ref);
        free(img);
        free(img16);
        scene_free_s(&s);
    }
    if (bad) fail_msg("case c: %d render(s) outside the fixed-point tolerance (listed above)", bad);
}

static void test_d_vs_reference(void **state)
{
    (void)state;
    const uint32_t W = 64, H = 64;
    bool core = core_has_splat();
    int bad = 0;
    printf("fig d  %-10s %-5s %-5s  %-17s  %-17s  %-17s  %s\n", "scene", "proj", "kern",
           "splat-ref max/rms", "core-ref max/rms", "persp local-exact", "core-ref excess");
    const size_t d_scenes[] = {0, 1, N_C_SCENES - 1}; /* ml41, blobs, brainsmall */
    for (size_t di = 0; di < 3; di++) {
        size_t si = d_scenes[di];
        sscene s;
        if (!load_case(&s, &c_scenes[si])) continue;
        for (int pj = 0; pj < 2; pj++) {
            qvr_projection proj = pj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
            qvr_camera cam = case_cam(&c_scenes[si], proj);
            qvr_render_config cfg0 = splat_cfg(W, H, QVR_METHOD_SPLAT, QVR_KERNEL_GAUSS,
                                               QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK);
            double *ray = ray_ref_img(&s, &cam, &cfg0);
            for (int kk = 0; kk < 2; kk++) {
                qvr_render_config cfg = cfg0;
                cfg.splat_kernel = kk ? QVR_KERNEL_CONE : QVR_KERNEL_GAUSS;
                double *spl = splat_ref_img(&s, &cam, &cfg, PERSP_LOCAL, NULL);
                smetric ms = cmp_dd(spl, ray, W, H), mx = {0, 0, 0, 0};
                if (proj == QVR_PERSPECTIVE) {
                    double *ex = splat_ref_img(&s, &cam, &cfg, PERSP_EXACT, NULL); /* each pixel's own ray */
                    mx = cmp_dd(spl, ex, W, H);
                    free(ex);
                }
                printf("fig d  %-10s %-5s %-5s  %7.2f / %6.3f  ", s.name, pname(proj),
                       kname(cfg.splat_kernel), ms.max, ms.rmse);
                if (core) {
                    /* The derived tolerance, per pixel and channel: |core - ref| <= |ref_splat -
                     * ref| (the method's approximation, measured in double) + TOL_C_MAX (the
                     * fixed-point tolerance of case c). */
                    uint8_t *img = core_img(&s, &cam, &cfg, NULL);
                    smetric mc = cmp888(img, ray, W, H);
                    double excess = -INFINITY;
                    for (size_t i = 0; i < (size_t)W * H; i++)
                        for (int ch = 0; ch < 3; ch++) {
                            double ec = fabs(img[3 * i + ch] - LSB8 * comp(ray, i, ch));
                            double es = LSB8 * fabs(comp(spl, i, ch) - comp(ray, i, ch));
                            excess = fmax(excess, ec - es);
                        }
                    printf("%7.2f / %6.3f  ", mc.max, mc.rmse);
                    if (proj == QVR_PERSPECTIVE) printf("%7.2f / %6.3f   ", mx.max, mx.rmse);
                    else printf("%17s  ", "-");
                    printf("%.3f (bound %.2f)\n", excess, TOL_C_MAX);
                    if (excess > TOL_C_MAX) {
                        bad++;
                        printf("    FAIL d %s %s %s: |core-ref| exceeds |ref_splat-ref| by %.3f "
                               "LSB8 > %.2f\n", s.name, pname(proj), kname(cfg.splat_kernel),
                               excess, TOL_C_MAX);
                    }
                    free(img);
                } else {
                    printf("%17s  ", "core skipped");
                    if (proj == QVR_PERSPECTIVE) printf("%7.2f / %6.3f\n", mx.max, mx.rmse);
                    else printf("%17s\n", "-");
                }
                free(spl);
            }
            free(ray);
        }
        scene_free_s(&s);
    }
    if (bad) fail_msg("case d: %d render(s) outside the derived tolerance", bad);
    if (!core) SKIP_WITHOUT_CORE();
}

/* ---- e. hierarchy ------------------------------------------------------------------------------- */

static void test_e_hierarchy(void **state)
{
    (void)state;
    SKIP_WITHOUT_CORE();
    const uint32_t W = 64, H = 64;
    int bad = 0;
    /* lod_error 0 and lod_pixels 0: the flat splatter, byte for byte */
    const size_t e_scenes[] = {0, 1, 2, 4}; /* ml41, blobs, blobs16, ml41-zoom */
    for (size_t ei = 0; ei < 4; ei++) {
        size_t si = e_scenes[ei];
        sscene s;
        assert_true(load_case(&s, &c_scenes[si]));
        for (int pj = 0; pj < 2; pj++)
            for (int kk = 0; kk < 2; kk++)
                for (int ord = 0; ord < 2; ord++) {
                    qvr_projection proj = pj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
                    qvr_camera cam = case_cam(&c_scenes[si], proj);
                    qvr_render_config cfg = splat_cfg(W, H, QVR_METHOD_SPLAT,
                                                      kk ? QVR_KERNEL_CONE : QVR_KERNEL_GAUSS,
                                                      QVR_PIXEL_RGB888,
                                                      ord ? QVR_ORDER_BACK_TO_FRONT : QVR_ORDER_FRONT_TO_BACK);
                    uint8_t *flat = core_img(&s, &cam, &cfg, NULL);
                    cfg.method = QVR_METHOD_HSPLAT;
                    uint8_t *hier = core_img(&s, &cam, &cfg, NULL);
                    if (memcmp(flat, hier, (size_t)W * H * 3) != 0) {
                        bad++;
                        printf("    FAIL e %s %s %s %s: HSPLAT at lod 0 differs from SPLAT (max "
                               "%d LSB8)\n", s.name, pname(proj), kname(cfg.splat_kernel),
                               ord ? "b2f" : "f2b", maxdiff888(flat, hier, W, H));
                    }
                    free(flat);
                    free(hier);
                }
        scene_free_s(&s);
    }
    printf("fig e  HSPLAT lod_error 0 = SPLAT byte for byte: %s (4 scenes x 2 projections x 2 "
           "kernels x 2 orders)\n", bad ? "NO" : "yes");

    /* the quality knob on ml41: splats fall, the error against ref_splat grows */
    const double E[] = {0, 0.5, 1, 2, 4, 8, 16, 32, 64};
    const size_t nE = sizeof E / sizeof E[0];
    sscene s;
    assert_true(load_case(&s, &c_scenes[0]));
    for (int pj = 0; pj < 2; pj++) {
        qvr_projection proj = pj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
        qvr_camera cam = case_cam(&c_scenes[0], proj);
        qvr_render_config cfg = splat_cfg(W, H, QVR_METHOD_HSPLAT, QVR_KERNEL_GAUSS,
                                          QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK);
        double *ref = splat_ref_img(&s, &cam, &cfg, PERSP_LOCAL, NULL);
        printf("fig e  ml41 %s gauss: %6s %9s %9s %8s %8s\n", pname(proj), "E", "splats",
               "nodes", "rmse", "max");
        uint64_t prev_splats = UINT64_MAX, splats0 = 0;
        double prev_rmse = -1;
        for (size_t e = 0; e < nE; e++) {
            cfg.lod_error = (qvr_q16)llround(E[e] * 65536.0);
            qvr_stats st;
            memset(&st, 0, sizeof st);
            uint8_t *img = core_img(&s, &cam, &cfg, &st);
            smetric m = cmp888(img, ref, W, H);
            printf("fig e  ml41 %s gauss: %6.1f %9llu %9llu %8.3f %8.3f\n", pname(proj), E[e],
                   (unsigned long long)st.splats, (unsigned long long)st.nodes_visited, m.rmse, m.max);
            if (e == 0) splats0 = st.splats;
            /* splats never increase with E; the RMSE never decreases by more than rounding
             * noise (0.05 LSB8: merged nodes move which pixels round up; the RMSE of the 8-bit
             * rounding alone is 0.29) */
            if (st.splats > prev_splats) {
                bad++;
                printf("    FAIL e: splats rose from %llu to %llu at E = %g\n",
                       (unsigned long long)prev_splats, (unsigned long long)st.splats, E[e]);
            }
            if (m.rmse < prev_rmse - 0.05) {
                bad++;
                printf("    FAIL e: RMSE fell from %.3f to %.3f at E = %g\n", prev_rmse, m.rmse, E[e]);
            }
            prev_splats = st.splats;
            prev_rmse = m.rmse;
            if (e + 1 == nE && !(st.splats < splats0)) {
                bad++;
                printf("    FAIL e: lod_error %g draws no fewer splats than 0 (%llu)\n", E[e],
                       (unsigned long long)splats0);
            }
            free(img);
        }
        /* the pixel threshold alone (printed; its effect depends on the image scale) */
        cfg.lod_error = 0;
        for (int lp = 2; lp <= 32; lp *= 2) {
            cfg.lod_pixels = lp * 65536;
            qvr_stats st;
            memset(&st, 0, sizeof st);
            uint8_t *img = core_img(&s, &cam, &cfg, &st);
            smetric m = cmp888(img, ref, W, H);
            printf("fig e  ml41 %s gauss: lod_pixels %d: splats %llu rmse %.3f max %.3f\n",
                   pname(proj), lp, (unsigned long long)st.splats, m.rmse, m.max);
            free(img);
        }
        cfg.lod_pixels = 0;
        free(ref);
    }
    scene_free_s(&s);
    if (bad) fail_msg("case e: %d failure(s) (listed above)", bad);
}

/* ---- f. banding and workers ---------------------------------------------------------------------- */

typedef struct {
    const qvr_context *ctx;
    const qvr_camera *cam;
    uint32_t row0, row1, width, bpp;
    uint8_t *image;
    void *wmem;
    size_t wsize;
    uint32_t next;
    bool bad;
    qvr_status st;
} worker_job;

static bool worker_sink(void *user, uint32_t y0, uint32_t rows, const void *pixels, size_t stride)
{
    worker_job *j = user;
    if (y0 != j->next || y0 + rows > j->row1 || rows == 0) {
        j->bad = true;
        return false;
    }
    for (uint32_t r = 0; r < rows; r++)
        memcpy(j->image + (size_t)(y0 + r) * j->width * j->bpp,
               (const uint8_t *)pixels + r * stride, (size_t)j->width * j->bpp);
    j->next = y0 + rows;
    return true;
}

static void *worker_main(void *arg)
{
    worker_job *j = arg;
    j->next = j->row0;
    j->st = qvr_render_rows(j->ctx, j->cam, j->row0, j->row1, j->wmem, j->wsize, worker_sink, j, NULL);
    return NULL;
}

/* Two threads render [0, split) and [split, H) of one frame on one context. */
static uint8_t *render_two_workers(const sscene *s, const qvr_camera *cam,
                                   const qvr_render_config *cfg, uint32_t split)
{
    size_t need = qvr_mem_required(&s->vol, cfg), wneed = qvr_worker_mem_required(cfg);
    assert_true(need > 0 && wneed > 0);
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    uint32_t bpp = qvr_pixel_bytes(cfg->format);
    uint8_t *image = calloc((size_t)cfg->width * cfg->height, bpp);
    assert_true(mem && ctx && image);
    assert_int_equal(qvr_init(ctx, mem, need, &s->vol, cfg), QVR_OK);
    assert_int_equal(qvr_set_tf(ctx, s->tf, s->tf_n), QVR_OK);
    worker_job jobs[2];
    pthread_t th[2];
    for (int w = 0; w < 2; w++) {
        memset(&jobs[w], 0, sizeof jobs[w]);
        jobs[w].ctx = ctx;
        jobs[w].cam = cam;
        jobs[w].row0 = w ? split : 0;
        jobs[w].row1 = w ? cfg->height : split;
        jobs[w].width = cfg->width;
        jobs[w].bpp = bpp;
        jobs[w].image = image;
        jobs[w].wmem = malloc(wneed);
        jobs[w].wsize = wneed;
        assert_non_null(jobs[w].wmem);
        assert_int_equal(pthread_create(&th[w], NULL, worker_main, &jobs[w]), 0);
    }
    for (int w = 0; w < 2; w++) pthread_join(th[w], NULL);
    for (int w = 0; w < 2; w++) {
        free(jobs[w].wmem);
        if (jobs[w].st != QVR_OK || jobs[w].bad || jobs[w].next != jobs[w].row1)
            fail_msg("qvr_render_rows [%u,%u): %s%s", jobs[w].row0, jobs[w].row1,
                     qvr_status_str(jobs[w].st), jobs[w].bad ? ", sink protocol broken" : "");
    }
    free(mem);
    free(ctx);
    return image;
}

static void test_f_banding(void **state)
{
    (void)state;
    SKIP_WITHOUT_CORE();
    const uint32_t W = 64, H = 64;
    int bad = 0, runs = 0;
    const size_t f_scenes[] = {0, 1, 4}; /* ml41, blobs, ml41-zoom (footprints cut by the edges) */
    for (size_t fi = 0; fi < 3; fi++) {
        size_t si = f_scenes[fi];
        sscene s;
        assert_true(load_case(&s, &c_scenes[si]));
        for (int v = 0; v < 4; v++) {
            qvr_projection proj = (v & 1) ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
            qvr_method meth = (v & 2) ? QVR_METHOD_HSPLAT : QVR_METHOD_SPLAT;
            qvr_camera cam = case_cam(&c_scenes[si], proj);
            qvr_render_config cfg = splat_cfg(W, H, meth, si == 1 ? QVR_KERNEL_CONE : QVR_KERNEL_GAUSS,
                                              QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK);
            if (meth == QVR_METHOD_HSPLAT) cfg.lod_error = 4 * 65536;
            uint8_t *whole = core_img(&s, &cam, &cfg, NULL);
            const uint32_t rows[] = {1, 7, 0};
            for (int r = 0; r < 3; r++) {
                cfg.splat_rows = rows[r];
                qvr_stats st;
                memset(&st, 0, sizeof st);
                uint8_t *img = core_img(&s, &cam, &cfg, &st);
                runs++;
                if (memcmp(img, whole, (size_t)W * H * 3) != 0) {
                    bad++;
                    printf("    FAIL f %s %s %s: splat_rows %u differs from the whole frame "
                           "(max %d)\n", s.name, pname(proj), meth == QVR_METHOD_HSPLAT ? "hsplat" : "splat",
                           rows[r], maxdiff888(img, whole, W, H));
                }
                if (si == 0 && v == 0)
                    printf("fig f  ml41 ortho splat: splat_rows %u: bands %u, splats %llu, "
                           "voxels skipped %llu\n", rows[r], st.bands, (unsigned long long)st.splats,
                           (unsigned long long)st.voxels_skipped);
                free(img);
            }
            cfg.splat_rows = 0;
            const uint32_t splits[] = {H / 2, 13};
            for (int sp = 0; sp < 2; sp++) {
                uint8_t *two = render_two_workers(&s, &cam, &cfg, splits[sp]);
                runs++;
                if (memcmp(two, whole, (size_t)W * H * 3) != 0) {
                    bad++;
                    printf("    FAIL f %s %s: two workers split at row %u differ from qvr_render "
                           "(max %d)\n", s.name, pname(proj), splits[sp], maxdiff888(two, whole, W, H));
                }
                free(two);
            }
            free(whole);
        }
        scene_free_s(&s);
    }
    printf("fig f  banding and workers: %d of %d renders identical to the whole frame\n", runs - bad, runs);
    if (bad) fail_msg("case f: %d render(s) differ", bad);
}

/* ---- g. popping ----------------------------------------------------------------------------------- */

static void test_g_popping(void **state)
{
    (void)state;
    const uint32_t W = 64, H = 64;
    bool core = core_has_splat();
    sscene s;
    assert_true(load_case(&s, &c_scenes[0]));
    /* the principal axis is y below 45 degrees of azimuth (elevation 0) and x above it:
     * 44/46 are the views 1 degree on each side of the switch (the measure); 44.9/45.1
     * isolates the jump (the views barely move, so the ray caster hardly changes); 30/32 is a
     * pair 2 degrees apart without a switch, for scale */
    const double pairs[3][2] = {{44, 46}, {44.9, 45.1}, {30, 32}};
    printf("fig g  %-16s %-5s  %8s %8s %8s %8s\n", "views", "proj", "splat", "ref_spl", "raycast",
           "ref_ray");
    for (int pj = 0; pj < 2; pj++)
        for (int pr = 0; pr < 3; pr++) {
            qvr_projection proj = pj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC;
            int d_splat = -1, d_ray = -1;
            double d_rs = 0, d_rr = 0;
            uint8_t *img[2][2] = {{NULL, NULL}, {NULL, NULL}};
            double *rs[2], *rr[2];
            int axis[2];
            for (int v = 0; v < 2; v++) {
                qvr_camera cam = test_camera(proj, pairs[pr][v], 0);
                qvr_render_config cs = splat_cfg(W, H, QVR_METHOD_SPLAT, QVR_KERNEL_GAUSS,
                                                 QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK);
                qvr_render_config cr = splat_cfg(W, H, QVR_METHOD_EMISSION_ABSORPTION,
                                                 QVR_KERNEL_GAUSS, QVR_PIXEL_RGB888,
                                                 QVR_ORDER_FRONT_TO_BACK);
                ref_splat_options o;
                rs[v] = splat_ref_img(&s, &cam, &cs, PERSP_LOCAL, &o);
                axis[v] = o.principal_axis;
                rr[v] = ray_ref_img(&s, &cam, &cr);
                if (core) img[v][0] = core_img(&s, &cam, &cs, NULL);
                img[v][1] = core_img(&s, &cam, &cr, NULL);
            }
            if (core) d_splat = maxdiff888(img[0][0], img[1][0], W, H);
            d_ray = maxdiff888(img[0][1], img[1][1], W, H);
            d_rs = cmp_dd(rs[0], rs[1], W, H).max;
            d_rr = cmp_dd(rr[0], rr[1], W, H).max;
            char views[48];
            snprintf(views, sizeof views, "%g/%g%s", pairs[pr][0], pairs[pr][1],
                     axis[0] != axis[1] ? " switch" : "");
            if (core)
                printf("fig g  %-16s %-5s  %8d %8.2f %8d %8.2f\n", views, pname(proj), d_splat,
                       d_rs, d_ray, d_rr);
            else
                printf("fig g  %-16s %-5s  %8s %8.2f %8d %8.2f\n", views, pname(proj), "skipped",
                       d_rs, d_ray, d_rr);
            /* computed, not judged: the figures go in the note */
            assert_true(d_ray >= 0 && d_ray <= 255);
            assert_true(isfinite(d_rs) && d_rs >= 0 && isfinite(d_rr) && d_rr >= 0);
            if (core) assert_true(d_splat >= 0 && d_splat <= 255);
            if (pr < 2 && axis[0] == axis[1])
                fail_msg("views %g/%g: ref_splat's principal axis did not switch", pairs[pr][0],
                         pairs[pr][1]);
            for (int v = 0; v < 2; v++) {
                free(img[v][0]);
                free(img[v][1]);
                free(rs[v]);
                free(rr[v]);
            }
        }
    scene_free_s(&s);
    if (!core) SKIP_WITHOUT_CORE();
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_a_closed_form),
        cmocka_unit_test(test_b_constant_block),
        cmocka_unit_test(test_c_fixed_vs_ref_splat),
        cmocka_unit_test(test_d_vs_reference),
        cmocka_unit_test(test_e_hierarchy),
        cmocka_unit_test(test_f_banding),
        cmocka_unit_test(test_g_popping),
    };
    return cmocka_run_group_tests_name("test_splat", tests, NULL, NULL);
}
