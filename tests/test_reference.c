/*
 * test_reference.c - the double-precision reference renderer (host-sim/ref/reference.c) against
 * closed forms and against an independent brute-force integrator written here.
 *
 * Build: cc $(HOST_CFLAGS) tests/test_reference.c host-sim/ref/reference.c -lcmocka -lm
 * (needs no core library: the reference shares no code with the core).
 *
 * The test has its own implementation of the qvr.h camera and of ray/box clipping (plain
 * sin/cos/tan of radians, a slab test in world space), so every closed-form check also checks
 * the reference's camera and clipping against the written conventions.
 */
#include <math.h>
#include <string.h>

#include "test_common.h"

#include "ref/reference.h"

#define PI 3.14159265358979323846
#define Q16(x) ((qvr_q16)lround((x) * 65536.0))
/* The tolerance the closed-form tests ask the reference for. Every one of them asserts the
 * reference is within this (or a stated multiple) of the exact value: the closed forms are
 * exact up to double rounding (~1e-14 here), so this checks the reference's own error control. */
#define TIGHT 1e-9

/* ---- scene helpers ----------------------------------------------------------------------- */

typedef struct {
    qvr_volume vol;
    void *data;
} test_vol;

static test_vol vol_new(int nx, int ny, int nz, qvr_voxel_type type, double sx, double sy, double sz)
{
    test_vol v;
    size_t n = (size_t)nx * ny * nz, bytes = type == QVR_VOXEL_U8 ? 1 : 2;
    v.data = calloc(n, bytes);
    assert_non_null(v.data);
    v.vol.voxels = v.data;
    v.vol.type = type;
    v.vol.nx = (uint32_t)nx;
    v.vol.ny = (uint32_t)ny;
    v.vol.nz = (uint32_t)nz;
    v.vol.spacing[0] = Q16(sx);
    v.vol.spacing[1] = Q16(sy);
    v.vol.spacing[2] = Q16(sz);
    return v;
}

static void vol_set(test_vol *v, int i, int j, int k, unsigned value)
{
    size_t idx = (size_t)i + v->vol.nx * ((size_t)j + v->vol.ny * (size_t)k);
    if (v->vol.type == QVR_VOXEL_U8) ((uint8_t *)v->data)[idx] = (uint8_t)value;
    else ((uint16_t *)v->data)[idx] = (uint16_t)value;
}

static double vol_get(const test_vol *v, int i, int j, int k)
{
    size_t idx = (size_t)i + v->vol.nx * ((size_t)j + v->vol.ny * (size_t)k);
    return v->vol.type == QVR_VOXEL_U8 ? ((const uint8_t *)v->data)[idx]
                                       : ((const uint16_t *)v->data)[idx];
}

static double spacing(const test_vol *v, int a) { return v->vol.spacing[a] / 65536.0; }

static int dim(const test_vol *v, int a)
{
    return (int)(a == 0 ? v->vol.nx : a == 1 ? v->vol.ny : v->vol.nz);
}

static double min_spacing(const test_vol *v)
{
    return fmin(spacing(v, 0), fmin(spacing(v, 1), spacing(v, 2)));
}

static qvr_render_config cfg_new(uint32_t w, uint32_t h, qvr_method method)
{
    qvr_render_config c;
    memset(&c, 0, sizeof c);
    c.width = w;
    c.height = h;
    c.strip_rows = h;
    c.format = QVR_PIXEL_RGBA16;
    c.method = method;
    c.integration = QVR_INTEGRATE_CELL;
    c.order = QVR_ORDER_FRONT_TO_BACK;
    c.step = 65536;
    c.unit_distance = 0;
    c.ert = 65536;
    c.leap = true;
    c.sabella_gamma = 65536;
    c.sabella_tau = 65536;
    return c;
}

static qvr_camera cam_new(qvr_projection p, double az, double el, double dist_r)
{
    qvr_camera c;
    memset(&c, 0, sizeof c);
    c.projection = p;
    c.azimuth_deg = Q16(az);
    c.elevation_deg = Q16(el);
    c.distance_r = Q16(dist_r);
    return c;
}

/* A TF with constant colour and opacity over all values. */
static void tf_const(qvr_tf_point tf[2], double r, double g, double b, double a, double vmax)
{
    for (int i = 0; i < 2; i++) {
        tf[i].value = (uint32_t)(i ? vmax * 256 : 0);
        tf[i].r = (uint32_t)lround(r * 65536);
        tf[i].g = (uint32_t)lround(g * 65536);
        tf[i].b = (uint32_t)lround(b * 65536);
        tf[i].a = (uint32_t)lround(a * 65536);
    }
}

static double *render(const test_vol *v, const qvr_tf_point *tf, size_t n, const qvr_camera *cam,
                      const qvr_render_config *cfg, double tol)
{
    double *img = malloc(sizeof(double) * 4 * cfg->width * cfg->height);
    assert_non_null(img);
    ref_options o = { tol, 0, 0, NULL };
    assert_int_equal(ref_render(&v->vol, tf, n, cam, cfg, img, &o), QVR_OK);
    assert_true(o.evaluations > 0);
    return img;
}

/* A volume with a single voxel along an axis renders as all zeros (qvr.h). */
static void expect_empty_image(const test_vol *v, const qvr_camera *cam, qvr_method method)
{
    qvr_render_config cfg = cfg_new(16, 16, method);
    qvr_tf_point tf[2];
    tf_const(tf, 1.0, 1.0, 1.0, 0.5, 255);
    double *img = malloc(sizeof(double) * 4 * 16 * 16);
    assert_non_null(img);
    for (size_t i = 0; i < 4 * 16 * 16; i++) img[i] = -1.0;
    assert_int_equal(ref_render(&v->vol, tf, 2, cam, &cfg, img, NULL), QVR_OK);
    for (size_t i = 0; i < 4 * 16 * 16; i++)
        if (img[i] != 0.0) fail_msg("flat volume: channel %zu is %g, not 0", i, img[i]);
    free(img);
}

/* ---- the test's own camera, clipping and field ------------------------------------------- */

typedef struct {
    double eye[3], fwd[3], right[3], up[3], hview, tanh, R;
    int persp;
    uint32_t w, h;
} test_cam;

static double radius(const test_vol *v)
{
    double r2 = 0.0, smax = 0.0;
    for (int a = 0; a < 3; a++) {
        double e = (dim(v, a) - 1) * spacing(v, a);
        r2 += e * e;
        smax = fmax(smax, spacing(v, a));
    }
    return r2 > 0.0 ? 0.5 * sqrt(r2) : 0.5 * smax;
}

static test_cam tcam(const test_vol *v, const qvr_camera *c, const qvr_render_config *cfg)
{
    test_cam t;
    double a = c->azimuth_deg / 65536.0 * PI / 180.0, e = c->elevation_deg / 65536.0 * PI / 180.0;
    double fov = (c->fov_deg ? c->fov_deg / 65536.0 : 30.0) * PI / 180.0;
    t.R = radius(v);
    t.persp = c->projection == QVR_PERSPECTIVE;
    double d = c->distance_r ? c->distance_r / 65536.0 * t.R : t.persp ? t.R / sin(fov / 2) : 2 * t.R;
    t.eye[0] = d * cos(e) * sin(a);
    t.eye[1] = -d * cos(e) * cos(a);
    t.eye[2] = d * sin(e);
    for (int i = 0; i < 3; i++) t.fwd[i] = -t.eye[i] / d;
    double rx = t.fwd[1], ry = -t.fwd[0], rn = hypot(rx, ry);
    if (rn < 1e-12) { rx = cos(a); ry = sin(a); rn = 1.0; }
    t.right[0] = rx / rn; t.right[1] = ry / rn; t.right[2] = 0.0;
    t.up[0] = t.right[1] * t.fwd[2] - t.right[2] * t.fwd[1];
    t.up[1] = t.right[2] * t.fwd[0] - t.right[0] * t.fwd[2];
    t.up[2] = t.right[0] * t.fwd[1] - t.right[1] * t.fwd[0];
    t.hview = c->view_height_r ? c->view_height_r / 65536.0 * t.R : 2 * t.R;
    t.tanh = tan(fov / 2);
    t.w = cfg->width;
    t.h = cfg->height;
    return t;
}

static void tray(const test_cam *t, uint32_t px, uint32_t py, double o[3], double d[3])
{
    double u = 2.0 * (px + 0.5) / t->w - 1.0, v = 1.0 - 2.0 * (py + 0.5) / t->h;
    double asp = (double)t->w / t->h;
    for (int i = 0; i < 3; i++) {
        if (t->persp) {
            o[i] = t->eye[i];
            d[i] = t->fwd[i] + u * t->tanh * asp * t->right[i] + v * t->tanh * t->up[i];
        } else {
            o[i] = t->eye[i] + u * t->hview * asp / 2 * t->right[i] + v * t->hview / 2 * t->up[i];
            d[i] = t->fwd[i];
        }
    }
}

/* Clips o + t d, t >= 0, to the domain box; returns the world-space chord length. */
static double chord(const test_vol *v, const double o[3], const double d[3], double *t0o, double *t1o)
{
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3; a++) {
        double h = 0.5 * (dim(v, a) - 1) * spacing(v, a);
        if (d[a] == 0.0) {
            if (o[a] < -h || o[a] > h) return 0.0;
        } else {
            double ta = (-h - o[a]) / d[a], tb = (h - o[a]) / d[a];
            if (ta > tb) { double x = ta; ta = tb; tb = x; }
            t0 = fmax(t0, ta);
            t1 = fmin(t1, tb);
        }
    }
    if (t0o) *t0o = t0;
    if (t1o) *t1o = t1;
    if (!(t1 > t0)) return 0.0;
    return (t1 - t0) * sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* The trilinear field at a world point (clamped into the grid). */
static double field(const test_vol *v, const double p[3])
{
    int i0[3];
    double w[3];
    for (int a = 0; a < 3; a++) {
        double u = p[a] / spacing(v, a) + 0.5 * (dim(v, a) - 1);
        int hi = dim(v, a) > 1 ? dim(v, a) - 2 : 0;
        int c = (int)floor(u);
        c = c < 0 ? 0 : c > hi ? hi : c;
        i0[a] = c;
        w[a] = fmin(1.0, fmax(0.0, u - c));
    }
    double f = 0.0;
    for (int n = 0; n < 8; n++) {
        int idx[3];
        double wt = 1.0;
        for (int a = 0; a < 3; a++) {
            int b = (n >> a) & 1;
            idx[a] = i0[a] + b < dim(v, a) ? i0[a] + b : i0[a];
            wt *= b ? w[a] : 1.0 - w[a];
        }
        f += wt * vol_get(v, idx[0], idx[1], idx[2]);
    }
    return f;
}

/* The TF as written in qvr.h: piecewise linear in value, constant beyond the end points, alpha
 * clamped to 1 - 2^-16 at the points. */
static void tf_eval(const qvr_tf_point *tf, size_t n, double f, double rgba[4])
{
    double v0 = tf[0].value / 256.0;
    size_t k = 0;
    if (f <= v0) k = 0;
    else {
        while (k + 1 < n && tf[k + 1].value / 256.0 <= f) k++;
    }
    const qvr_tf_point *p = &tf[k], *q = k + 1 < n ? &tf[k + 1] : &tf[k];
    double fp = p->value / 256.0, fq = q->value / 256.0;
    double s = (fq > fp && f > fp) ? (f - fp) / (fq - fp) : 0.0;
    double pa = fmin(p->a, 65535) / 65536.0, qa = fmin(q->a, 65535) / 65536.0;
    rgba[0] = (p->r + s * ((double)q->r - p->r)) / 65536.0;
    rgba[1] = (p->g + s * ((double)q->g - p->g)) / 65536.0;
    rgba[2] = (p->b + s * ((double)q->b - p->b)) / 65536.0;
    rgba[3] = pa + s * (qa - pa);
}

/* Brute-force error bounds. The midpoint-layer scheme below converges as h^2, but with a
 * constant that oscillates (the kinks at cell faces and TF points fall anywhere inside a step),
 * so |b(n) - b(2n)| is no safe error estimate. Measured on the rays of these tests (ML41,
 * vtk-ramp, axis-parallel and oblique, both projections) against 1.28e6 steps: at most 1.1e-7
 * at 4e4 steps (and the reference agreed with the 1.28e6-step values to 1.3e-10). The bounds
 * leave a factor ~10 (40k) and, for 1.28e6 steps, the h^2 scaling 1.1e-7 / 32^2 = 1.1e-10 plus
 * TIGHT. A structural error (a cell missed or counted twice, a wrong TF piece or crossing)
 * changes a ray through 41^3 voxels by ~1e-2, far above both. */
#define BRUTE_40K 1e-6
#define BRUTE_1280K (TIGHT + 1e-9)

/* Brute-force emission-absorption along one ray: n midpoint steps, each step a homogeneous
 * layer (exact for piecewise-constant media, O(h^2) for the continuous one). */
static void brute_ea(const test_vol *v, const qvr_tf_point *tf, size_t ntf, double ud,
                     const double o[3], const double d[3], int n, double out[4])
{
    double t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.0;
    double len = chord(v, o, d, &t0, &t1);
    if (len <= 0.0) return;
    double dt = (t1 - t0) / n, ds = len / n / ud, T = 1.0, tau = 0.0;
    for (int i = 0; i < n; i++) {
        double t = t0 + (i + 0.5) * dt, p[3], c[4];
        for (int a = 0; a < 3; a++) p[a] = o[a] + t * d[a];
        tf_eval(tf, ntf, field(v, p), c);
        double dtau = -log1p(-c[3]) * ds;
        for (int ch = 0; ch < 3; ch++) out[ch] += T * c[ch] * -expm1(-dtau);
        tau += dtau;
        T = exp(-tau);
    }
    out[3] = -expm1(-tau);
}

/* ---- volumes ----------------------------------------------------------------------------- */

static double ml_rho(double x, double y, double z)
{
    double r = sqrt(x * x + y * y);
    double pr = cos(2 * PI * 6 * cos(PI * r / 2));
    return (1 - sin(PI * z / 2) + 0.25 * (1 + pr)) / (2 * 1.25);
}

static test_vol vol_ml(int n)
{
    test_vol v = vol_new(n, n, n, QVR_VOXEL_U8, 1, 1, 1);
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double x = -1 + 2.0 * i / (n - 1), y = -1 + 2.0 * j / (n - 1), z = -1 + 2.0 * k / (n - 1);
                vol_set(&v, i, j, k, (unsigned)floor(255 * ml_rho(x, y, z) + 0.5));
            }
    return v;
}

/* vtk-ramp as in issue 2 (colours blue 0, green 128, red 255; alpha 0 to 80, 0.3 at 160, 0.8 at
 * 255), with the colour and alpha knots merged into one point list. */
static size_t tf_vtk_ramp(qvr_tf_point tf[8])
{
    static const double p[][5] = {
        { 0, 0, 0, 1, 0 },          { 80, 0, 80. / 128, 48. / 128, 0 },
        { 128, 0, 1, 0, 0.3 * 48 / 80 }, { 160, 32. / 127, 95. / 127, 0, 0.3 },
        { 255, 1, 0, 0, 0.8 },
    };
    for (size_t i = 0; i < 5; i++) {
        tf[i].value = (uint32_t)(p[i][0] * 256);
        tf[i].r = (uint32_t)lround(p[i][1] * 65536);
        tf[i].g = (uint32_t)lround(p[i][2] * 65536);
        tf[i].b = (uint32_t)lround(p[i][3] * 65536);
        tf[i].a = (uint32_t)lround(p[i][4] * 65536);
    }
    return 5;
}

/* ---- constant-density box: I = c (1 - e^(-sigma l)) for every pixel ----------------------- */

static void check_constant_box(const test_vol *v, const qvr_camera *cam, uint32_t w, uint32_t h,
                               double alpha, int *hits)
{
    const double col[3] = { 0.2, 0.5, 0.9 };
    qvr_tf_point tf[2];
    tf_const(tf, col[0], col[1], col[2], alpha, 255);
    qvr_render_config cfg = cfg_new(w, h, QVR_METHOD_EMISSION_ABSORPTION);
    double *img = render(v, tf, 2, cam, &cfg, TIGHT);
    test_cam tc = tcam(v, cam, &cfg);
    double a_q = fmin(tf[0].a, 65535) / 65536.0; /* the quantised, clamped opacity */
    const double cq[3] = { tf[0].r / 65536.0, tf[0].g / 65536.0, tf[0].b / 65536.0 };
    double sigma = -log1p(-a_q) / min_spacing(v);  /* per world unit */
    for (uint32_t py = 0; py < h; py++)
        for (uint32_t px = 0; px < w; px++) {
            double o[3], d[3];
            tray(&tc, px, py, o, d);
            double l = chord(v, o, d, NULL, NULL), A = -expm1(-sigma * l);
            const double *got = img + 4 * ((size_t)py * w + px);
            if (l > 0.0) (*hits)++;
            for (int ch = 0; ch < 3; ch++) {
                double want = cq[ch] * A;
                if (fabs(got[ch] - want) > TIGHT)
                    fail_msg("pixel (%u,%u) ch %d: got %.12f want %.12f (chord %g)", px, py, ch, got[ch],
                             want, l);
            }
            if (fabs(got[3] - A) > TIGHT)
                fail_msg("pixel (%u,%u) alpha: got %.12f want %.12f (chord %g)", px, py, got[3], A, l);
        }
    free(img);
}

static test_vol vol_constant(int nx, int ny, int nz, double sx, double sy, double sz, unsigned value)
{
    test_vol v = vol_new(nx, ny, nz, QVR_VOXEL_U8, sx, sy, sz);
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) vol_set(&v, i, j, k, value);
    return v;
}

static void test_constant_box_ortho(void **state)
{
    (void)state;
    /* anisotropic spacing: the unit distance is the smallest spacing (0.5) */
    test_vol v = vol_constant(21, 17, 13, 1.0, 0.5, 2.0, 100);
    static const double views[][2] = { { 0, 0 }, { 30, 20 }, { 90, 0 }, { 45, 35.264 },
                                       { -120, -60 }, { 0, 90 }, { 200, -90 }, { 721, 400 } };
    for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
        int hits = 0;
        qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, views[i][0], views[i][1], 0);
        check_constant_box(&v, &cam, 33, 33, 0.3, &hits);
        check_constant_box(&v, &cam, 40, 24, 0.3, &hits);
        assert_true(hits > 100); /* the box is really in view */
    }
    free(v.data);
}

static void test_constant_box_perspective(void **state)
{
    (void)state;
    test_vol v = vol_constant(21, 17, 13, 1.0, 0.5, 2.0, 100);
    static const double views[][3] = { { 0, 0, 0 }, { 30, 20, 0 }, { -75, 50, 0 }, { 10, 10, 1.5 },
                                       /* eye inside the volume: */ { 90, 0, 0.4 }, { 0, 90, 0.2 } };
    for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
        int hits = 0;
        qvr_camera cam = cam_new(QVR_PERSPECTIVE, views[i][0], views[i][1], views[i][2]);
        check_constant_box(&v, &cam, 33, 33, 0.3, &hits);
        cam.fov_deg = Q16(75);
        check_constant_box(&v, &cam, 40, 24, 0.3, &hits);
        assert_true(hits > 100);
    }
    /* the eye-inside cases really are inside */
    qvr_camera cam = cam_new(QVR_PERSPECTIVE, 90, 0, 0.4);
    qvr_render_config cfg = cfg_new(8, 8, QVR_METHOD_EMISSION_ABSORPTION);
    test_cam tc = tcam(&v, &cam, &cfg);
    assert_true(fabs(tc.eye[0]) < 10.0 && fabs(tc.eye[1]) < 4.0 && fabs(tc.eye[2]) < 12.0);
    free(v.data);
}

/* Very opaque (alpha 1, clamped to 1 - 2^-16: sigma = 16 ln 2 per unit distance, rays of up to
 * ~60 unit distances, tau up to ~700) and very thin (alpha = 2^-16) media. */
static void test_opaque_and_thin(void **state)
{
    (void)state;
    test_vol v = vol_constant(21, 17, 13, 1.0, 0.5, 2.0, 100);
    int hits = 0;
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 30, 20, 0);
    check_constant_box(&v, &cam, 33, 33, 1.0, &hits);
    cam = cam_new(QVR_PERSPECTIVE, 30, 20, 0.3);
    check_constant_box(&v, &cam, 33, 33, 1.0, &hits);
    cam = cam_new(QVR_ORTHOGRAPHIC, 30, 20, 0);
    check_constant_box(&v, &cam, 33, 33, 1.0 / 65536, &hits);

    /* thin: relative accuracy. Closed form exact up to rounding; the reference's relative error
     * is limited by its absolute tolerance 1e-12 against values of ~1e-4 (so 1e-7 relative). */
    qvr_tf_point tf[2];
    tf_const(tf, 1, 1, 1, 1.0 / 65536, 255);
    qvr_render_config cfg = cfg_new(33, 33, QVR_METHOD_EMISSION_ABSORPTION);
    double *img = render(&v, tf, 2, &cam, &cfg, 1e-12);
    test_cam tc = tcam(&v, &cam, &cfg);
    double sigma = -log1p(-1.0 / 65536) / 0.5;
    int checked = 0;
    for (uint32_t p = 0; p < 33 * 33; p++) {
        double o[3], d[3];
        tray(&tc, p % 33, p / 33, o, d);
        double l = chord(&v, o, d, NULL, NULL), A = -expm1(-sigma * l);
        if (l < 1.0) continue;
        assert_true(fabs(img[4 * p + 3] - A) <= 1e-7 * A);
        assert_true(fabs(img[4 * p + 0] - A) <= 1e-7 * A);
        checked++;
    }
    assert_true(checked > 100);
    free(img);
    free(v.data);
}

/* Eye very far away (10^4 R): orthographic images do not depend on the distance; perspective
 * ones still match the closed form. */
static void test_far_eye(void **state)
{
    (void)state;
    test_vol v = vol_ml(41);
    qvr_tf_point tf[8];
    size_t n = tf_vtk_ramp(tf);
    qvr_render_config cfg = cfg_new(48, 40, QVR_METHOD_EMISSION_ABSORPTION);
    qvr_camera near = cam_new(QVR_ORTHOGRAPHIC, 25, 15, 0), far = cam_new(QVR_ORTHOGRAPHIC, 25, 15, 10000);
    double *a = render(&v, tf, n, &near, &cfg, 1e-7), *b = render(&v, tf, n, &far, &cfg, 1e-7);
    double worst = 0.0;
    for (size_t i = 0; i < 4u * 48 * 40; i++) worst = fmax(worst, fabs(a[i] - b[i]));
    /* both within 1e-7 of the exact value, and the exact values are equal (the rays are the same
     * lines; only t >= 0 differs, which cuts nothing here): at most 2e-7 apart. */
    assert_true(worst <= 2e-7);
    free(a);
    free(b);
    free(v.data);

    test_vol box = vol_constant(21, 17, 13, 1.0, 0.5, 2.0, 100);
    int hits = 0;
    qvr_camera cam = cam_new(QVR_PERSPECTIVE, 30, 20, 10000);
    cam.fov_deg = Q16(1);
    check_constant_box(&box, &cam, 255, 255, 0.3, &hits); /* the box covers only the centre */
    assert_true(hits > 0);
    free(box.data);
}

/* A flat volume (nx = 1): the domain is the plane x = 0. The centre column's rays (W odd, u = 0)
 * lie exactly in it and see its full length; all others meet it in a point (zero length). Also
 * rays exactly on interior voxel planes (odd dims, odd image). */
static void test_grazing_and_flat(void **state)
{
    (void)state;
    /* A volume one voxel thick has no cells (qvr.h): it renders empty, seen edge-on or not. */
    test_vol flat = vol_constant(1, 20, 15, 1.0, 1.0, 1.0, 100);
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    expect_empty_image(&flat, &cam, QVR_METHOD_EMISSION_ABSORPTION);
    qvr_camera side = cam_new(QVR_ORTHOGRAPHIC, 90, 0, 0);
    expect_empty_image(&flat, &side, QVR_METHOD_EMISSION_ABSORPTION);
    free(flat.data);

    /* ML with an odd grid seen along an axis: the centre rays run along the planes i = 20 and
     * k = 20 and through voxel centres; compare with brute force there (tolerance BRUTE_40K). */
    test_vol v = vol_ml(41);
    qvr_tf_point tf[8];
    size_t n = tf_vtk_ramp(tf);
    qvr_render_config cfg = cfg_new(41, 41, QVR_METHOD_EMISSION_ABSORPTION);
    double *img = render(&v, tf, n, &cam, &cfg, TIGHT);
    test_cam tc = tcam(&v, &cam, &cfg);
    for (uint32_t p = 0; p < 41; p++) {
        uint32_t px = p, py = 20; /* centre row, then centre column */
        if (p % 2) { px = 20; py = p; }
        double o[3], d[3], b[4];
        tray(&tc, px, py, o, d);
        brute_ea(&v, tf, n, 1.0, o, d, 40000, b);
        for (int ch = 0; ch < 4; ch++) {
            double got = img[4 * (py * 41 + px) + ch];
            if (fabs(got - b[ch]) > BRUTE_40K)
                fail_msg("(%u,%u) ch %d: ref %.10f brute %.10f", px, py, ch, got, b[ch]);
        }
    }
    free(img);
    free(v.data);
}

/* ---- linear ramps ------------------------------------------------------------------------ */

/* Values ramp linearly along y (f = 4 j, 0..252) and are constant across x and z, so the
 * trilinear field along a ray parallel to +Y is exactly linear in distance. */
static test_vol vol_ramp_y(qvr_voxel_type type, double sy)
{
    test_vol v = vol_new(5, 64, 5, type, 1.0, sy, 1.0);
    for (int k = 0; k < 5; k++)
        for (int j = 0; j < 64; j++)
            for (int i = 0; i < 5; i++) vol_set(&v, i, j, k, (unsigned)(4 * j));
    return v;
}

/* Exact optical depth of one linear-alpha piece over a length L (unit distances) on which alpha
 * goes linearly from a0 to a1: int -ln(1 - alpha) = L/(w1-w0) [w - w ln w]_{w0}^{w1}, w = 1-alpha. */
static double tau_linear_alpha(double L, double a0, double a1)
{
    double w0 = 1 - a0, w1 = 1 - a1;
    if (fabs(w1 - w0) < 1e-14) return -log(w0) * L;
    return L / (w1 - w0) * ((w1 - w1 * log(w1)) - (w0 - w0 * log(w0)));
}

/* For each pixel: the rays run along +Y through the whole ramp or miss. */
static void ramp_expect_pixels(const test_vol *v, const qvr_camera *cam, const qvr_render_config *cfg,
                               const double *img, const double want[4], double tol, int *hits)
{
    test_cam tc = tcam(v, cam, cfg);
    for (uint32_t py = 0; py < cfg->height; py++)
        for (uint32_t px = 0; px < cfg->width; px++) {
            double o[3], d[3];
            tray(&tc, px, py, o, d);
            double l = chord(v, o, d, NULL, NULL);
            const double *got = img + 4 * ((size_t)py * cfg->width + px);
            for (int ch = 0; ch < 4; ch++) {
                double w = l > 0.0 ? want[ch] : 0.0;
                if (fabs(got[ch] - w) > tol)
                    fail_msg("(%u,%u) ch %d: got %.12f want %.12f tol %g", px, py, ch, got[ch], w, tol);
            }
            if (l > 0.0) (*hits)++;
        }
}

static void test_linear_ramp_exact_tf(void **state)
{
    (void)state;
    test_vol v = vol_ramp_y(QVR_VOXEL_U8, 0.75);
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    cam.view_height_r = Q16(0.2); /* zoom on the thin ramp: R is ~23.6, the box is 4 x 4 */
    qvr_render_config cfg = cfg_new(15, 15, QVR_METHOD_EMISSION_ABSORPTION);
    double L = 63 * spacing(&v, 1) / min_spacing(&v); /* unit distances */

    /* (a) one linear alpha piece, constant colour: C = c A, tau from the log closed form */
    qvr_tf_point tf[12];
    memset(tf, 0, sizeof tf);
    tf[0].value = 0; tf[0].a = 0;
    tf[1].value = 252 * 256; tf[1].a = Q16(0.6);
    for (int i = 0; i < 2; i++) { tf[i].r = Q16(0.25); tf[i].g = Q16(0.5); tf[i].b = Q16(1); }
    double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    double A = -expm1(-tau_linear_alpha(L, 0.0, tf[1].a / 65536.0));
    double want[4] = { 0.25 * A, 0.5 * A, A, A };
    int hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want, TIGHT, &hits);
    assert_true(hits >= 9);
    free(img);

    /* (b) many pieces at non-integer values (TF crossings inside cells), opacities up to the
     * clamp: tau = sum of the pieces' log closed forms (f = 4 j is linear in distance, so a piece
     * [v_k, v_k+1] covers the length L (v_k+1 - v_k) / 252). */
    static const double pv[] = { 0, 10.5, 37.25, 64, 99.75, 130, 171.5, 200.125, 230, 252 };
    static const double pa[] = { 0, 0.05, 0.01, 0.2, 0.1, 0.9, 1.0, 0.3, 0.0, 0.4 };
    size_t np = sizeof pv / sizeof pv[0];
    for (size_t i = 0; i < np; i++) {
        tf[i].value = (uint32_t)(pv[i] * 256);
        tf[i].a = (uint32_t)lround(pa[i] * 65536);
        tf[i].r = tf[i].g = tf[i].b = Q16(0.5);
    }
    img = render(&v, tf, np, &cam, &cfg, TIGHT);
    double tau = 0.0;
    for (size_t i = 0; i + 1 < np; i++)
        tau += tau_linear_alpha(L * (pv[i + 1] - pv[i]) / 252.0, fmin(tf[i].a, 65535) / 65536.0,
                                fmin(tf[i + 1].a, 65535) / 65536.0);
    A = -expm1(-tau);
    double want2[4] = { 0.5 * A, 0.5 * A, 0.5 * A, A };
    hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want2, TIGHT, &hits);
    free(img);

    /* (c) constant opacity, colour linear in value (so linear in distance s):
     * I = c0 (1 - e^(-sL)) + beta ((1 - e^(-sL))/s - L e^(-sL)), beta = dc/ds. */
    tf_const(tf, 0, 0, 0, 0.05, 252);
    tf[0].r = Q16(1.0); tf[1].r = Q16(0.0);
    tf[0].g = Q16(0.1); tf[1].g = Q16(0.9);
    img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    double s = -log1p(-(tf[0].a / 65536.0)), E = exp(-s * L), P = -expm1(-s * L);
    double want3[4];
    want3[0] = 1.0 * P + (-1.0 / L) * (P / s - L * E);
    double g0 = tf[0].g / 65536.0, g1 = tf[1].g / 65536.0; /* quantised 0.1 and 0.9 */
    want3[1] = g0 * P + ((g1 - g0) / L) * (P / s - L * E);
    want3[2] = 0.0;
    want3[3] = P;
    hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want3, TIGHT, &hits);
    free(img);

    /* (d) the TF is constant beyond its end points: points at 60 (alpha 0.02) and 200 (0.06):
     * constant 0.02 on [0,60], linear to 0.06 on [60,200], constant 0.06 on [200,252]
     * (tau ~ 2.8). */
    memset(tf, 0, sizeof tf);
    tf[0].value = 60 * 256; tf[0].a = Q16(0.02);
    tf[1].value = 200 * 256; tf[1].a = Q16(0.06);
    tf[0].g = tf[1].g = Q16(1.0);
    img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    double a0 = tf[0].a / 65536.0, a1 = tf[1].a / 65536.0;
    tau = tau_linear_alpha(L * 60 / 252, a0, a0) + tau_linear_alpha(L * 140 / 252, a0, a1) +
          tau_linear_alpha(L * 52 / 252, a1, a1);
    A = -expm1(-tau);
    assert_true(A > 0.5 && A < 0.99);
    double want4[4] = { 0.0, A, 0.0, A };
    hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want4, TIGHT, &hits);
    free(img);

    /* (e) a step (two points at the same value 130): opacity 0 below 130, 0.03 from there on
     * (cells [128,132] are split at the step) */
    memset(tf, 0, sizeof tf);
    tf[0].value = 0; tf[1].value = 130 * 256; tf[2].value = 130 * 256; tf[3].value = 252 * 256;
    tf[2].a = tf[3].a = Q16(0.03);
    for (int i = 0; i < 4; i++) tf[i].b = Q16(1.0);
    img = render(&v, tf, 4, &cam, &cfg, TIGHT);
    A = -expm1(-tau_linear_alpha(L * 122 / 252, tf[2].a / 65536.0, tf[2].a / 65536.0));
    double want5[4] = { 0.0, 0.0, A, A };
    hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want5, TIGHT, &hits);
    free(img);
    free(v.data);
}

/* tau = L (sigma0 + sigma1) / 2 for a linear extinction: (a) exactly, with Sabella gamma = 1
 * (extinction tau_s * f / f_max is linear in f); (b) for emission-absorption with a TF whose
 * alpha samples 1 - exp(-k f) at every 4th value, within a derived bound. */
static void test_linear_ramp_sigma(void **state)
{
    (void)state;
    test_vol v = vol_ramp_y(QVR_VOXEL_U16, 0.5);
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    cam.view_height_r = Q16(0.2);
    qvr_render_config cfg = cfg_new(15, 15, QVR_METHOD_SABELLA);
    cfg.sabella_tau = Q16(7.0);
    double L = 63 * 0.5 / 0.5;
    qvr_tf_point tf[64];
    tf_const(tf, 1, 1, 1, 0.5, 65535);
    double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    double ts = cfg.sabella_tau / 65536.0, rho0 = 0.0, rho1 = 252.0 / 65535.0;
    double tau = ts * L * (rho0 + rho1) / 2, A = -expm1(-tau), B = A / ts;
    double want[4] = { B, B, B, A };
    int hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want, TIGHT, &hits);
    assert_true(hits >= 9);
    free(img);

    /* (b) u16 values 0..252, k chosen so sigma1 = k 252 = 0.25 per unit distance (tau = 7.9:
     * far from the reference's early termination at T < tol/8). */
    double k = 0.25 / 252.0;
    size_t n = 0;
    for (int f = 0; f <= 252; f += 4, n++) {
        tf[n].value = (uint32_t)(f * 256);
        tf[n].a = (uint32_t)lround(-expm1(-k * f) * 65536);
        tf[n].r = tf[n].g = tf[n].b = 65536;
    }
    cfg.method = QVR_METHOD_EMISSION_ABSORPTION;
    img = render(&v, tf, n, &cam, &cfg, TIGHT);
    double want_tau = L * (0.0 + k * 252) / 2;
    /* Bound on |tau_ref - want_tau| (tau_ref is exact for the sampled TF to 1e-9):
     *  interpolation: alpha is concave, linear interpolation at spacing h = 4 errs by at most
     *    h^2/8 max|alpha''| = h^2 k^2 / 8 e^(-kf), and dsigma/dalpha = 1/(1-alpha) = e^(kf), so
     *    |dsigma| <= h^2 k^2 / 8 per unit distance;
     *  quantisation: alpha rounded to 2^-17, |dsigma| <= 2^-17 e^(k 252);
     *  over the length L; plus the reference's TIGHT on A, divided by 1 - A = e^(-tau). */
    double bound = L * (16 * k * k / 8 + exp(k * 252) / 131072.0) + TIGHT * exp(want_tau) * 1.01;
    hits = 0;
    test_cam tc = tcam(&v, &cam, &cfg);
    for (uint32_t p = 0; p < 15 * 15; p++) {
        double o[3], d[3];
        tray(&tc, p % 15, p / 15, o, d);
        if (chord(&v, o, d, NULL, NULL) <= 0.0) continue;
        double got_tau = -log1p(-img[4 * p + 3]);
        assert_true(fabs(got_tau - want_tau) <= bound);
        hits++;
    }
    assert_true(hits >= 9);
    free(img);
    free(v.data);
}

/* ---- Gaussian blob: tau = A w sqrt(2 pi) e^(-d^2/(2 w^2)) -------------------------------- */

static void test_gaussian_blob(void **state)
{
    (void)state;
    /* u16 64^3, spacing 1, w = 6 voxels, centre off the grid. Sabella gamma = 1 makes the
     * extinction exactly linear in the field, so -ln(1 - A) / tau_s is the line integral of rho. */
    const int N = 64;
    const double w = 6.0, amp = 60000.0 / 65535.0, cx = 0.3, cy = -0.2, cz = 0.1;
    test_vol v = vol_new(N, N, N, QVR_VOXEL_U16, 1, 1, 1);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                double x = i - 31.5 - cx, y = j - 31.5 - cy, z = k - 31.5 - cz;
                double f = amp * exp(-(x * x + y * y + z * z) / (2 * w * w));
                vol_set(&v, i, j, k, (unsigned)floor(65535 * f + 0.5));
            }
    qvr_tf_point tf[2];
    tf_const(tf, 1, 1, 1, 0.5, 65535);
    qvr_render_config cfg = cfg_new(24, 24, QVR_METHOD_SABELLA);
    cfg.sabella_tau = Q16(0.05);
    double ts = cfg.sabella_tau / 65536.0;
    static const double views[][2] = { { 0, 0 }, { 30, 20 }, { 63, -41 } };
    for (size_t vi = 0; vi < 3; vi++) {
        qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, views[vi][0], views[vi][1], 0);
        cam.view_height_r = Q16(0.9); /* R ~ 54.6: the central ~49 world units */
        double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
        test_cam tc = tcam(&v, &cam, &cfg);
        int checked = 0;
        for (uint32_t p = 0; p < 24 * 24; p++) {
            double o[3], d[3], t0, t1;
            tray(&tc, p % 24, p / 24, o, d);
            double l = chord(&v, o, d, &t0, &t1);
            if (l <= 0.0) continue;
            /* distance from the centre to the ray's line, and how deep the ray's chord end points
             * lie in the blob's tails (in widths) */
            double cc[3] = { cx, cy, cz }, q[3], dd = 0.0, pe[3], pb[3], re = 0.0, rb = 0.0;
            for (int a = 0; a < 3; a++) q[a] = o[a] - cc[a];
            double qd = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
            for (int a = 0; a < 3; a++) {
                double r = q[a] - qd * d[a];
                dd += r * r;
                pe[a] = o[a] + t0 * d[a] - cc[a];
                pb[a] = o[a] + t1 * d[a] - cc[a];
                re += pe[a] * pe[a];
                rb += pb[a] * pb[a];
            }
            if (sqrt(fmin(re, rb)) < 4.5 * w) continue; /* chord cut short inside the blob */
            double G = -log1p(-img[4 * p + 3]) / ts;
            double want = amp * w * sqrt(2 * PI) * exp(-dd / (2 * w * w));
            /* Error bound of the closed form against the trilinear field:
             *  trilinear interpolation (h = 1): |f_tri - f| <= h^2/8 sum_a |f_aa| and, for the
             *    Gaussian, sum_a |f_aa| <= amp/w^2 (3 + r^2/w^2) e^(-r^2/(2w^2)); integrated along
             *    the line: <= want * h^2/(8 w^2) (4 + d^2/w^2);
             *  u16 rounding: 0.5/65535 per voxel over the chord;
             *  the tails beyond the chord ends (>= 4.5 w away): 2 amp w sqrt(2pi) e^(-4.5^2/2)/...
             *    bounded by erfc(4.5/sqrt 2) * amp w sqrt(2 pi) < 7e-6 amp w sqrt(2 pi). */
            double bound = want * (4 + dd / (w * w)) / (8 * w * w) + l * 0.5 / 65535 +
                           7e-6 * amp * w * sqrt(2 * PI) + 1e-6;
            if (fabs(G - want) > bound)
                fail_msg("view %zu pixel %u: G %.8f closed form %.8f bound %.3g", vi, p, G, want, bound);
            checked++;
        }
        assert_true(checked > 50);
        free(img);
    }

    /* Axis-parallel rays: the exact line integral of the trilinear field is the bilinear blend
     * of the four neighbouring voxel columns' trapezoid sums; the reference must hit it to the
     * requested tolerance (dG = dA / (tau_s e^(-tau_s G)) <= TIGHT / (0.05 * 0.5)). */
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    cam.view_height_r = Q16(0.9);
    double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    test_cam tc = tcam(&v, &cam, &cfg);
    for (uint32_t p = 0; p < 24 * 24; p++) {
        double o[3], d[3];
        tray(&tc, p % 24, p / 24, o, d);
        if (chord(&v, o, d, NULL, NULL) <= 0.0) continue;
        double ux = o[0] + 31.5, uz = o[2] + 31.5;
        int i0 = (int)floor(ux), k0 = (int)floor(uz);
        double fx = ux - i0, fz = uz - k0, G = 0.0;
        for (int b = 0; b < 4; b++) {
            int i = i0 + (b & 1), k = k0 + (b >> 1);
            double wt = ((b & 1) ? fx : 1 - fx) * ((b >> 1) ? fz : 1 - fz), col = 0.0;
            if (wt == 0.0) continue;
            for (int j = 0; j < N; j++) col += vol_get(&v, i, j, k) * ((j == 0 || j == N - 1) ? 0.5 : 1.0);
            G += wt * col / 65535.0;
        }
        double Gref = -log1p(-img[4 * p + 3]) / ts;
        assert_true(fabs(Gref - G) <= TIGHT / (ts * 0.5) + 1e-12 * G);
    }
    free(img);
    free(v.data);
}

/* ---- perspective vs orthographic --------------------------------------------------------- */

/* A volume that varies only along y: every ray crossing both y faces sees the same field as a
 * function of y, over a path longer by 1/cos(theta), so tau_persp = tau_ortho / cos(theta):
 * A_persp = 1 - (1 - A_ortho)^(1/cos theta). */
static void test_perspective_vs_ortho(void **state)
{
    (void)state;
    test_vol v = vol_new(33, 40, 33, QVR_VOXEL_U8, 1.0, 0.5, 1.0);
    for (int k = 0; k < 33; k++)
        for (int j = 0; j < 40; j++)
            for (int i = 0; i < 33; i++) vol_set(&v, i, j, k, (unsigned)lround(127.5 + 127.5 * sin(j / 5.0)));
    qvr_tf_point tf[8];
    size_t n = tf_vtk_ramp(tf);
    qvr_render_config cfg = cfg_new(31, 31, QVR_METHOD_EMISSION_ABSORPTION);
    cfg.unit_distance = Q16(16.0); /* moderate opacity: no ray reaches the termination threshold */
    qvr_camera ortho = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    double *io = render(&v, tf, n, &ortho, &cfg, TIGHT);
    double Ao = io[4 * (15 * 31 + 15) + 3];
    assert_true(Ao > 0.1 && Ao < 0.99);
    /* all ortho rays through the slab agree */
    for (uint32_t p = 0; p < 31 * 31; p++)
        if (io[4 * p + 3] > 0.0) assert_true(fabs(io[4 * p + 3] - Ao) <= 2 * TIGHT);

    qvr_camera persp = cam_new(QVR_PERSPECTIVE, 0, 0, 0);
    double *ip = render(&v, tf, n, &persp, &cfg, TIGHT);
    test_cam tc = tcam(&v, &persp, &cfg);
    int checked = 0;
    for (uint32_t p = 0; p < 31 * 31; p++) {
        double o[3], d[3], t0, t1;
        tray(&tc, p % 31, p / 31, o, d);
        if (chord(&v, o, d, &t0, &t1) <= 0.0) continue;
        double y0 = o[1] + t0 * d[1], y1 = o[1] + t1 * d[1];
        if (fabs(y0 + 9.75) > 1e-9 || fabs(y1 - 9.75) > 1e-9) continue; /* leaves by a side */
        double cos_t = d[1] / sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        double want = -expm1(log1p(-Ao) / cos_t);
        /* each image within TIGHT of exact; the ortho error is scaled by at most
         * (1/cos)(1-A_p)/(1-A_o) <= 1/cos < 1.1 through the formula */
        assert_true(fabs(ip[4 * p + 3] - want) <= 3 * TIGHT);
        checked++;
    }
    assert_true(checked > 200);
    free(io);
    free(ip);
    free(v.data);
}

/* ---- MIP --------------------------------------------------------------------------------- */

static void test_mip(void **state)
{
    (void)state;
    /* One hot voxel (200) in zeros: along +Y the field's maximum on a ray at index-space offsets
     * (dx, dz) from the hot column is 200 (1-|dx|)(1-|dz|). TF: alpha = f/255, colour fixed. */
    test_vol v = vol_new(9, 9, 9, QVR_VOXEL_U8, 1, 1, 1);
    vol_set(&v, 4, 5, 4, 200);
    qvr_tf_point tf[2];
    memset(tf, 0, sizeof tf);
    tf[1].value = 255 * 256;
    tf[1].a = 65536; /* clamped to 65535 */
    tf[0].r = tf[1].r = Q16(1.0);
    tf[0].g = tf[1].g = Q16(0.5);
    tf[0].b = tf[1].b = Q16(0.25);
    qvr_render_config cfg = cfg_new(27, 27, QVR_METHOD_MIP);
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    cam.view_height_r = Q16(0.5);
    double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    test_cam tc = tcam(&v, &cam, &cfg);
    int peak = 0;
    for (uint32_t p = 0; p < 27 * 27; p++) {
        double o[3], d[3];
        tray(&tc, p % 27, p / 27, o, d);
        double l = chord(&v, o, d, NULL, NULL);
        double dx = fabs(o[0]), dz = fabs(o[2]);
        double m = (dx < 1 && dz < 1) ? 200 * (1 - dx) * (1 - dz) : 0.0;
        double a = l > 0.0 ? m / 255.0 * (65535.0 / 65536.0) : 0.0;
        assert_true(fabs(img[4 * p + 3] - a) <= 1e-12);
        assert_true(fabs(img[4 * p + 1] - 0.5 * a) <= 1e-12);
        if (m > 150) peak++;
    }
    assert_true(peak > 0);
    free(img);
    free(v.data);

    /* ML volume, oblique views, both projections: the reference's maximum is at least every
     * densely sampled value and at most the best sample plus the Lipschitz bound of the field
     * between samples (|grad f| <= 255 sqrt(3) per voxel, step ds: ds/2 * 255 sqrt 3). */
    test_vol ml = vol_ml(41);
    memset(tf, 0, sizeof tf);
    tf[1].value = 255 * 256;
    tf[1].a = 65535;
    tf[0].r = tf[1].r = 65536;
    cfg = cfg_new(20, 20, QVR_METHOD_MIP);
    for (int pr = 0; pr < 2; pr++) {
        cam = cam_new(pr ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 37, 23, pr ? 1.2 : 0);
        img = render(&ml, tf, 2, &cam, &cfg, TIGHT);
        tc = tcam(&ml, &cam, &cfg);
        for (uint32_t p = 0; p < 400; p++) {
            double o[3], d[3], t0, t1;
            tray(&tc, p % 20, p / 20, o, d);
            double l = chord(&ml, o, d, &t0, &t1), best = 0.0;
            if (l <= 0.0) { assert_true(img[4 * p + 3] == 0.0); continue; }
            const int ns = 4000;
            for (int s = 0; s <= ns; s++) {
                double t = t0 + (t1 - t0) * s / ns, q[3];
                for (int a = 0; a < 3; a++) q[a] = o[a] + t * d[a];
                best = fmax(best, field(&ml, q));
            }
            double m = img[4 * p + 3] / (65535.0 / 65536.0) * 255.0;
            double lip = 0.5 * l / ns * 255 * sqrt(3.0);
            if (m < best - 1e-9 || m > best + lip)
                fail_msg("pixel %u: mip %.9f sampled %.9f (+%.3g)", p, m, best, lip);
        }
        free(img);
    }
    free(ml.data);
}

/* ---- Sabella ----------------------------------------------------------------------------- */

static void test_sabella_constant(void **state)
{
    (void)state;
    /* gamma = 1, constant rho: B = (1 - e^(-tau rho L)) / tau, alpha = 1 - e^(-tau rho L); B is
     * clamped to 1 in the output. */
    test_vol v = vol_constant(21, 17, 13, 1.0, 0.5, 2.0, 51); /* rho = 0.2 */
    qvr_tf_point tf[2];
    tf_const(tf, 1, 1, 1, 0.5, 255);
    static const double taus[] = { 0.001, 0.05, 1.0, 30.0 };
    for (int ti = 0; ti < 4; ti++) {
        qvr_render_config cfg = cfg_new(25, 25, QVR_METHOD_SABELLA);
        cfg.sabella_tau = Q16(taus[ti]);
        double ts = cfg.sabella_tau / 65536.0;
        qvr_camera cam = cam_new(ti % 2 ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 40, 25, 0);
        double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
        test_cam tc = tcam(&v, &cam, &cfg);
        int clamped = 0;
        for (uint32_t p = 0; p < 625; p++) {
            double o[3], d[3];
            tray(&tc, p % 25, p / 25, o, d);
            double L = chord(&v, o, d, NULL, NULL) / 0.5;
            double A = -expm1(-ts * 0.2 * L), B = fmin(1.0, A / ts);
            assert_true(fabs(img[4 * p + 3] - A) <= TIGHT);
            assert_true(fabs(img[4 * p + 0] - B) <= TIGHT);
            assert_true(img[4 * p + 0] == img[4 * p + 2]);
            clamped += A / ts > 1.0;
        }
        if (ti == 0) assert_true(clamped > 0); /* tau 0.001: B = rho L > 1 on long chords */
        free(img);
    }
    free(v.data);
}

/* Sabella's extinction is clamped like the TF's: sigma = min(tau g, 16 ln 2). (a) constant rho
 * = 0.8, tau = 30: sigma = 16 ln 2 everywhere; (b) the y ramp (rho = f/255 linear in distance,
 * 0 .. 252/255), tau = 20, gamma = 1: clamped beyond s_c where 20 rho(s_c) = 16 ln 2:
 * tau_opt = 20 r1 s_c^2 / (2 L) + 16 ln 2 (L - s_c), r1 = 252/255. */
static void test_sabella_clamp(void **state)
{
    (void)state;
    const double smax = 16 * log(2.0);
    qvr_tf_point tf[2];
    tf_const(tf, 1, 1, 1, 0.5, 255);
    test_vol v = vol_constant(21, 17, 13, 1.0, 0.5, 2.0, 204);
    qvr_render_config cfg = cfg_new(25, 25, QVR_METHOD_SABELLA);
    cfg.sabella_tau = Q16(30);
    cfg.unit_distance = Q16(64); /* short paths in unit distances: A stays well below 1 */
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 40, 25, 0);
    double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    test_cam tc = tcam(&v, &cam, &cfg);
    int mid = 0;
    for (uint32_t p = 0; p < 625; p++) {
        double o[3], d[3];
        tray(&tc, p % 25, p / 25, o, d);
        double L = chord(&v, o, d, NULL, NULL) / (0.5 * 64);
        double A = -expm1(-smax * L), B = fmin(1.0, A / 30.0);
        assert_true(fabs(img[4 * p + 3] - A) <= TIGHT);
        assert_true(fabs(img[4 * p + 0] - B) <= TIGHT);
        mid += A > 0.2 && A < 0.99;
    }
    assert_true(mid > 50);
    free(img);
    free(v.data);

    v = vol_ramp_y(QVR_VOXEL_U8, 0.75);
    cfg = cfg_new(15, 15, QVR_METHOD_SABELLA);
    cfg.sabella_tau = Q16(20);
    cfg.unit_distance = Q16(64);
    cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    cam.view_height_r = Q16(0.2);
    img = render(&v, tf, 2, &cam, &cfg, TIGHT);
    double L = 63.0 / 64.0, r1 = 252.0 / 255.0, sc = L * smax / (20 * r1);
    assert_true(sc > 0.3 * L && sc < 0.8 * L);
    double tau = 20 * r1 * sc * sc / (2 * L) + smax * (L - sc), A = -expm1(-tau);
    double want[4] = { A / 20, A / 20, A / 20, A };
    int hits = 0;
    ramp_expect_pixels(&v, &cam, &cfg, img, want, TIGHT, &hits);
    assert_true(hits >= 9);
    free(img);
    free(v.data);
}

/* gamma = 1 (closed-form cubic integral), 2.5 and 0.5 (adaptive path) on oblique rays against
 * brute force (midpoint rule on G, O(h^2); measured against 1.28e6 steps its error at 4e4 steps
 * is below 3e-9 on these rays for all three gammas: bound 1e-7). */
static void test_sabella_gamma(void **state)
{
    (void)state;
    test_vol v = vol_ml(41);
    qvr_tf_point tf[2];
    tf_const(tf, 1, 1, 1, 0.5, 255);
    static const double gammas[] = { 1.0, 2.5, 0.5 };
    for (int gi = 0; gi < 3; gi++) {
        qvr_render_config cfg = cfg_new(12, 12, QVR_METHOD_SABELLA);
        cfg.sabella_gamma = Q16(gammas[gi]);
        cfg.sabella_tau = Q16(0.1);
        double ts = cfg.sabella_tau / 65536.0, g = cfg.sabella_gamma / 65536.0;
        qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 20, 30, 0);
        double *img = render(&v, tf, 2, &cam, &cfg, TIGHT);
        test_cam tc = tcam(&v, &cam, &cfg);
        for (uint32_t p = 0; p < 144; p++) {
            double o[3], d[3], t0, t1, G = 0.0;
            tray(&tc, p % 12, p / 12, o, d);
            double l = chord(&v, o, d, &t0, &t1);
            const int ns = 40000;
            for (int s = 0; s < ns && l > 0.0; s++) {
                double t = t0 + (t1 - t0) * (s + 0.5) / ns, q[3];
                for (int a = 0; a < 3; a++) q[a] = o[a] + t * d[a];
                G += pow(field(&v, q) / 255.0, g) * l / ns;
            }
            double A = -expm1(-ts * G), B = fmin(1.0, A / ts);
            if (fabs(img[4 * p + 3] - A) > 1e-7 || fabs(img[4 * p + 0] - B) > 1e-7 / ts)
                fail_msg("gamma %g pixel %u: ref %.10f %.10f brute %.10f %.10f", g, p, img[4 * p],
                         img[4 * p + 3], B, A);
        }
        free(img);
    }
    free(v.data);
}

/* MIP of a flat volume (nz = 1) seen face-on: no cells, so an empty image (qvr.h), as in the
 * core, even though every ray meets the flat domain in one point. */
static void test_mip_flat(void **state)
{
    (void)state;
    test_vol v = vol_new(7, 5, 1, QVR_VOXEL_U8, 1, 1, 1);
    test_rng rng = { test_seed(777) };
    for (int j = 0; j < 5; j++)
        for (int i = 0; i < 7; i++) vol_set(&v, i, j, 0, rng_u32(&rng) % 256);
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 90, 0);
    expect_empty_image(&v, &cam, QVR_METHOD_MIP);
    free(v.data);
}

/* ---- general accuracy -------------------------------------------------------------------- */

/* The ML volume with vtk-ramp (crossings of TF points inside cells, varying colour): the
 * reference against the brute-force integrator for oblique orthographic and perspective rays
 * (bounds: BRUTE_40K, BRUTE_1280K). */
static void test_against_brute_force(void **state)
{
    (void)state;
    test_vol v = vol_ml(41);
    qvr_tf_point tf[8];
    size_t n = tf_vtk_ramp(tf);
    qvr_render_config cfg = cfg_new(10, 10, QVR_METHOD_EMISSION_ABSORPTION);
    for (int pr = 0; pr < 2; pr++) {
        qvr_camera cam = cam_new(pr ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 33, -27, pr ? 1.1 : 0);
        double *img = render(&v, tf, n, &cam, &cfg, TIGHT);
        test_cam tc = tcam(&v, &cam, &cfg);
        for (uint32_t p = 0; p < 100; p++) {
            double o[3], d[3], b[4];
            /* every pixel at 4e4 steps; three of them at 1.28e6 steps */
            int fine = p == 44 || p == 47 || p == 63;
            double bound = fine ? BRUTE_1280K : BRUTE_40K;
            tray(&tc, p % 10, p / 10, o, d);
            brute_ea(&v, tf, n, 1.0, o, d, fine ? 1280000 : 40000, b);
            if (fine) assert_true(b[3] > 0.1); /* a ray that really crosses the volume */
            for (int ch = 0; ch < 4; ch++) {
                double got = img[4 * p + ch];
                if (fabs(got - b[ch]) > bound)
                    fail_msg("proj %d pixel %u ch %d: ref %.10f brute %.10f bound %.3g", pr, p, ch,
                             got, b[ch], bound);
            }
        }
        free(img);
    }
    free(v.data);
}

/* Coarse cells (3^3 voxels, spacing 10, unit distance 1): one cell holds up to ~50 unit
 * distances and optical depths ~10 with steep colour and opacity changes, so a single quadrature
 * rule per cell is far off (~2e-5 measured) and the result depends on the adaptive refinement.
 * Brute force with 3.2e5 steps: measured errors at 4e4 steps were below 2e-9 on these rays, so
 * with h^2 below 2e-9/64; bound TIGHT + 1e-9. */
static void test_coarse_cells(void **state)
{
    (void)state;
    test_rng rng = { test_seed(12345) };
    test_vol v = vol_new(3, 3, 3, QVR_VOXEL_U8, 10, 10, 10);
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < 3; j++)
            for (int i = 0; i < 3; i++) vol_set(&v, i, j, k, rng_u32(&rng) % 256);
    qvr_tf_point tf[8];
    size_t n = tf_vtk_ramp(tf);
    qvr_render_config cfg = cfg_new(6, 6, QVR_METHOD_EMISSION_ABSORPTION);
    cfg.unit_distance = Q16(0.1);
    double ud = 10 * cfg.unit_distance / 65536.0;
    for (int pr = 0; pr < 2; pr++) {
        qvr_camera cam = cam_new(pr ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 31, 17, 0);
        double *img = render(&v, tf, n, &cam, &cfg, TIGHT);
        test_cam tc = tcam(&v, &cam, &cfg);
        for (uint32_t p = 0; p < 36; p++) {
            double o[3], d[3], b[4];
            tray(&tc, p % 6, p / 6, o, d);
            brute_ea(&v, tf, n, ud, o, d, 320000, b);
            for (int ch = 0; ch < 4; ch++)
                if (fabs(img[4 * p + ch] - b[ch]) > TIGHT + 1e-9)
                    fail_msg("proj %d pixel %u ch %d: ref %.12f brute %.12f", pr, p, ch, img[4 * p + ch], b[ch]);
        }
        free(img);
    }
    free(v.data);
}

/* The default tolerance is honoured: at 1e-5 the image is within 1e-5 of the one at 1e-11. */
static void test_tolerance_honoured(void **state)
{
    (void)state;
    test_vol v = vol_ml(41);
    qvr_tf_point tf[8];
    size_t n = tf_vtk_ramp(tf);
    qvr_render_config cfg = cfg_new(64, 64, QVR_METHOD_EMISSION_ABSORPTION);
    cfg.unit_distance = Q16(0.25); /* 4x more opaque: terminations and steep exp() too */
    for (int pr = 0; pr < 2; pr++) {
        qvr_camera cam = cam_new(pr ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 30, 20, 0);
        double *lo = malloc(sizeof(double) * 4 * 64 * 64);
        assert_non_null(lo);
        assert_int_equal(ref_render(&v.vol, tf, n, &cam, &cfg, lo, NULL), QVR_OK);
        double *hi = render(&v, tf, n, &cam, &cfg, 1e-11);
        double worst = 0.0;
        for (size_t i = 0; i < 4u * 64 * 64; i++) worst = fmax(worst, fabs(lo[i] - hi[i]));
        assert_true(worst <= 1e-5);
        free(lo);
        free(hi);
    }
    free(v.data);
}

/* ---- argument validation ----------------------------------------------------------------- */

static void test_validation(void **state)
{
    (void)state;
    test_vol v = vol_constant(4, 4, 4, 1, 1, 1, 10);
    qvr_tf_point tf[2];
    tf_const(tf, 1, 1, 1, 0.5, 255);
    qvr_render_config cfg = cfg_new(4, 4, QVR_METHOD_EMISSION_ABSORPTION);
    qvr_camera cam = cam_new(QVR_ORTHOGRAPHIC, 0, 0, 0);
    double img[64];
#define EXPECT(st, ...) assert_int_equal(ref_render(__VA_ARGS__), st)
    EXPECT(QVR_OK, &v.vol, tf, 2, &cam, &cfg, img, NULL);
    EXPECT(QVR_ERR_NULL, NULL, tf, 2, &cam, &cfg, img, NULL);
    EXPECT(QVR_ERR_NULL, &v.vol, NULL, 2, &cam, &cfg, img, NULL);
    EXPECT(QVR_ERR_NULL, &v.vol, tf, 2, NULL, &cfg, img, NULL);
    EXPECT(QVR_ERR_NULL, &v.vol, tf, 2, &cam, NULL, img, NULL);
    EXPECT(QVR_ERR_NULL, &v.vol, tf, 2, &cam, &cfg, NULL, NULL);
    qvr_volume bad = v.vol;
    bad.voxels = NULL;
    EXPECT(QVR_ERR_NULL, &bad, tf, 2, &cam, &cfg, img, NULL);
    bad = v.vol; bad.ny = 0;
    EXPECT(QVR_ERR_DIMS, &bad, tf, 2, &cam, &cfg, img, NULL);
    bad = v.vol; bad.nz = QVR_MAX_DIM + 1;
    EXPECT(QVR_ERR_DIMS, &bad, tf, 2, &cam, &cfg, img, NULL);
    bad = v.vol; bad.spacing[1] = 0;
    EXPECT(QVR_ERR_SPACING, &bad, tf, 2, &cam, &cfg, img, NULL);
    bad = v.vol; bad.spacing[2] = -65536;
    EXPECT(QVR_ERR_SPACING, &bad, tf, 2, &cam, &cfg, img, NULL);
    bad = v.vol; bad.spacing[0] = QVR_MAX_SPACING * 65536; /* the core's bound: < 10000 */
    EXPECT(QVR_ERR_SPACING, &bad, tf, 2, &cam, &cfg, img, NULL);
    bad = v.vol; bad.spacing[0] = 65536 * 4096 / 64; bad.spacing[1] = 65536 / 64 - 1;
    EXPECT(QVR_ERR_SPACING, &bad, tf, 2, &cam, &cfg, img, NULL); /* anisotropy > 4096 */
    /* checks run in the core's order: type before dims */
    bad = v.vol; bad.type = (qvr_voxel_type)7; bad.nx = 0;
    EXPECT(QVR_ERR_VOXEL_TYPE, &bad, tf, 2, &cam, &cfg, img, NULL);
    /* ... and the volume before the config, the config before the TF and the TF before the
     * camera (qvr_init, qvr_set_tf, qvr_render) */
    bad = v.vol; bad.nx = 0;
    qvr_render_config bad_cfg = cfg;
    bad_cfg.width = 0;
    EXPECT(QVR_ERR_DIMS, &bad, NULL, 2, NULL, &bad_cfg, img, NULL);
    EXPECT(QVR_ERR_IMAGE_SIZE, &v.vol, NULL, 2, NULL, &bad_cfg, img, NULL);
    EXPECT(QVR_ERR_TF, &v.vol, tf, 0, NULL, &cfg, img, NULL);
    bad = v.vol; bad.type = (qvr_voxel_type)7;
    EXPECT(QVR_ERR_VOXEL_TYPE, &bad, tf, 2, &cam, &cfg, img, NULL);

    qvr_render_config bc = cfg;
    bc.width = 0;
    EXPECT(QVR_ERR_IMAGE_SIZE, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.height = QVR_MAX_IMAGE_DIM + 1; bc.strip_rows = 1;
    EXPECT(QVR_ERR_IMAGE_SIZE, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.strip_rows = 0;
    EXPECT(QVR_ERR_STRIP, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.strip_rows = 5;
    EXPECT(QVR_ERR_STRIP, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.format = (qvr_pixel_format)9;
    EXPECT(QVR_ERR_FORMAT, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.method = (qvr_method)3;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.step = 63;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.step = 262145;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.ert = 0;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.ert = 65537;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    /* Sabella's parameters are checked (like the core does) only for the Sabella method */
    bc = cfg; bc.sabella_gamma = 0; bc.sabella_tau = 0;
    EXPECT(QVR_OK, &v.vol, tf, 2, &cam, &bc, img, NULL);
    qvr_render_config sab = cfg;
    sab.method = QVR_METHOD_SABELLA;
    EXPECT(QVR_OK, &v.vol, tf, 2, &cam, &sab, img, NULL);
    bc = sab; bc.sabella_gamma = 6553; /* < 0.1 */
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = sab; bc.sabella_gamma = 6554;
    EXPECT(QVR_OK, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = sab; bc.sabella_gamma = 8 * 65536 + 1;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = sab; bc.sabella_tau = 65; /* < 1e-3 */
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = sab; bc.sabella_tau = 1000 * 65536 + 1;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.unit_distance = -1;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.unit_distance = 4095; /* < 1/16 */
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.unit_distance = 1024 * 65536 + 1;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.unit_distance = 4096;
    EXPECT(QVR_OK, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.order = (qvr_order)2;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);
    bc = cfg; bc.integration = (qvr_integration)2;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &bc, img, NULL);

    EXPECT(QVR_ERR_TF, &v.vol, tf, 0, &cam, &cfg, img, NULL);
    EXPECT(QVR_ERR_TF, &v.vol, tf, QVR_MAX_TF_POINTS + 1, &cam, &cfg, img, NULL);
    qvr_tf_point bt[2] = { tf[0], tf[1] };
    bt[0].value = 300 * 256; /* descending */
    EXPECT(QVR_ERR_TF, &v.vol, bt, 2, &cam, &cfg, img, NULL);
    bt[0] = tf[0];
    bt[1].g = 65537;
    EXPECT(QVR_ERR_TF, &v.vol, bt, 2, &cam, &cfg, img, NULL);
    bt[1] = tf[1];
    bt[1].value = (65536u << 8) + 1;
    EXPECT(QVR_ERR_TF, &v.vol, bt, 2, &cam, &cfg, img, NULL);
    bt[1].value = bt[0].value; /* equal values (a step) are allowed */
    EXPECT(QVR_OK, &v.vol, bt, 2, &cam, &cfg, img, NULL);

    qvr_camera bcam = cam;
    bcam.projection = QVR_PERSPECTIVE;
    bcam.fov_deg = Q16(0.5);
    EXPECT(QVR_ERR_CAMERA, &v.vol, tf, 2, &bcam, &cfg, img, NULL);
    bcam.fov_deg = Q16(170.5);
    EXPECT(QVR_ERR_CAMERA, &v.vol, tf, 2, &bcam, &cfg, img, NULL);
    bcam = cam; bcam.fov_deg = Q16(0.5); /* fov is not checked for orthographic cameras */
    EXPECT(QVR_OK, &v.vol, tf, 2, &bcam, &cfg, img, NULL);
    bcam = cam; bcam.view_height_r = -1;
    EXPECT(QVR_ERR_CAMERA, &v.vol, tf, 2, &bcam, &cfg, img, NULL);
    bcam = cam; bcam.view_height_r = 1024 * 65536 + 1;
    EXPECT(QVR_ERR_CAMERA, &v.vol, tf, 2, &bcam, &cfg, img, NULL);
    bcam = cam; bcam.distance_r = -65536;
    EXPECT(QVR_ERR_CAMERA, &v.vol, tf, 2, &bcam, &cfg, img, NULL);
    bcam = cam; bcam.projection = (qvr_projection)5;
    EXPECT(QVR_ERR_CAMERA, &v.vol, tf, 2, &bcam, &cfg, img, NULL);

    ref_options o = { -1.0, 0, 0, NULL };
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &cfg, img, &o);
    o.tolerance = NAN;
    EXPECT(QVR_ERR_PARAM, &v.vol, tf, 2, &cam, &cfg, img, &o);
    o.tolerance = 0.0; /* default */
    EXPECT(QVR_OK, &v.vol, tf, 2, &cam, &cfg, img, &o);
    assert_true(o.evaluations > 0);
#undef EXPECT
    free(v.data);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_validation),
        cmocka_unit_test(test_constant_box_ortho),
        cmocka_unit_test(test_constant_box_perspective),
        cmocka_unit_test(test_opaque_and_thin),
        cmocka_unit_test(test_far_eye),
        cmocka_unit_test(test_grazing_and_flat),
        cmocka_unit_test(test_linear_ramp_exact_tf),
        cmocka_unit_test(test_linear_ramp_sigma),
        cmocka_unit_test(test_gaussian_blob),
        cmocka_unit_test(test_perspective_vs_ortho),
        cmocka_unit_test(test_mip),
        cmocka_unit_test(test_mip_flat),
        cmocka_unit_test(test_sabella_constant),
        cmocka_unit_test(test_sabella_gamma),
        cmocka_unit_test(test_sabella_clamp),
        cmocka_unit_test(test_against_brute_force),
        cmocka_unit_test(test_coarse_cells),
        cmocka_unit_test(test_tolerance_honoured),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
