/*
 * test_composite.c - compositing through the public API (qvr_init, qvr_set_tf, qvr_render)
 * against closed forms, the invariances the core promises, and the documented status codes.
 *
 * Images are rendered as premultiplied RGBA16 (no background), so a channel x is compared with
 * the closed form as |round(65535 x) - 65535 x_exact|, in LSB of 16 bits ("LSB16"; one 8-bit
 * LSB is 257 LSB16).
 *
 * Geometry tolerance: near the silhouette of a box a chord length changes fast with the ray's
 * position, and the core's camera is fixed point (basis Q2.30, positions Q16.16: ray origins
 * within ~1e-4 index units of the double camera). So every expected value is the interval of
 * the closed form over the pixel's ray shifted by up to GEOM_SHIFT = 2e-3 world units in the
 * image plane (ten times that bound); away from silhouettes the interval is a single value.
 */
#include "test_render_util.h"

#include "qvr_tables.h"

#define LSB16 (1.0 / 65535.0)
#define GEOM_SHIFT 2e-3

/* ---- volumes --------------------------------------------------------------------------------- */

typedef struct {
    qvr_volume vol;
    void *data;
} test_volume;

static test_volume make_volume(uint32_t nx, uint32_t ny, uint32_t nz, qvr_voxel_type type,
                               const double spacing[3])
{
    test_volume t;
    memset(&t, 0, sizeof t);
    size_t bytes = type == QVR_VOXEL_U16 ? 2 : 1;
    t.data = calloc((size_t)nx * ny * nz, bytes);
    assert_non_null(t.data);
    t.vol.voxels = t.data;
    t.vol.type = type;
    t.vol.nx = nx, t.vol.ny = ny, t.vol.nz = nz;
    for (int k = 0; k < 3; k++) t.vol.spacing[k] = (qvr_q16)llround((spacing ? spacing[k] : 1.0) * 65536);
    return t;
}

static void set_u8(test_volume *t, uint32_t i, uint32_t j, uint32_t k, uint8_t v)
{
    ((uint8_t *)t->data)[i + t->vol.nx * (j + (size_t)t->vol.ny * k)] = v;
}

/* World position of voxel index i on axis a. */
static double world_of(const qvr_volume *v, int a, double i)
{
    uint32_t n = a == 0 ? v->nx : a == 1 ? v->ny : v->nz;
    return (i - (n - 1) / 2.0) * v->spacing[a] / 65536.0;
}

static qvr_camera camera(qvr_projection p, double az, double el)
{
    qvr_camera c = qvr_camera_default();
    c.projection = p;
    c.azimuth_deg = (qvr_q16)llround(az * 65536);
    c.elevation_deg = (qvr_q16)llround(el * 65536);
    return c;
}

static qvr_render_config rgba16_config(uint32_t w, uint32_t h)
{
    qvr_render_config c = qvr_config_default(w, h);
    c.format = QVR_PIXEL_RGBA16;
    c.ert = 65536; /* closed forms include all the light; ERT is tested on its own */
    return c;
}

/* ---- comparing an image with a closed form ---------------------------------------------------- */

/* The closed form: premultiplied RGBA of the ray o + t d (|d| = 1, world units). */
typedef void (*closed_form_fn)(const void *scene, const double o[3], const double d[3],
                               double rgba[4]);

typedef struct {
    double max_err_lsb16; /* beyond the geometric interval */
    uint32_t worst_px, worst_py;
    int worst_ch;
    unsigned long pixels;
} cmp_result;

/* Compares every pixel (or those with mask true) with the closed form's interval over shifted
 * rays; returns the largest distance outside the interval in LSB16. */
static cmp_result compare_closed_form(const uint16_t *img, const qvr_volume *vol,
                                      const qvr_camera *cam, uint32_t W, uint32_t H,
                                      closed_form_fn f, const void *scene)
{
    test_cam tc;
    test_cam_setup(&tc, vol, cam, W, H);
    /* Shifts in pixel units equivalent to GEOM_SHIFT world units at the volume centre. */
    double world_per_px = 2 * tc.half_h / H;
    if (tc.persp) world_per_px *= sqrt(tc.eye[0] * tc.eye[0] + tc.eye[1] * tc.eye[1] + tc.eye[2] * tc.eye[2]);
    double sp = GEOM_SHIFT / world_per_px;
    const double shifts[5][2] = {{0, 0}, {sp, 0}, {-sp, 0}, {0, sp}, {0, -sp}};
    cmp_result r = {0, 0, 0, 0, 0};
    for (uint32_t py = 0; py < H; py++)
        for (uint32_t px = 0; px < W; px++) {
            double lo[4] = {1e9, 1e9, 1e9, 1e9}, hi[4] = {-1e9, -1e9, -1e9, -1e9};
            for (int s = 0; s < 5; s++) {
                double o[3], d[3], v[4];
                test_cam_ray(&tc, px + shifts[s][0], py + shifts[s][1], o, d);
                f(scene, o, d, v);
                for (int c = 0; c < 4; c++) lo[c] = fmin(lo[c], v[c]), hi[c] = fmax(hi[c], v[c]);
            }
            r.pixels++;
            for (int c = 0; c < 4; c++) {
                double got = img[((size_t)py * W + px) * 4 + c] / 65535.0;
                double e = got < lo[c] ? lo[c] - got : got > hi[c] ? got - hi[c] : 0;
                e /= LSB16;
                if (e > r.max_err_lsb16) {
                    r.max_err_lsb16 = e, r.worst_px = px, r.worst_py = py, r.worst_ch = c;
                }
            }
        }
    return r;
}

/* Every comparison of a test runs and prints its figure; failures are collected and reported
 * together at the end of the test (check_failures), so one run shows the whole picture. */
static int n_failures;
static char first_failure[256];

static void record_failure(const char *fmt, ...)
{
    va_list ap;
    char buf[256];
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    printf("    FAIL: %s\n", buf);
    if (n_failures++ == 0) snprintf(first_failure, sizeof first_failure, "%s", buf);
}

static void check_failures(void)
{
    int n = n_failures;
    n_failures = 0;
    if (n) fail_msg("%d comparison(s) failed; first: %s", n, first_failure);
}

/* known_bug: a core bug already reported, named by its QVR_TEST_KNOWN_BUG_* define in
 * mk/tests.mk; while defined, exceeding the tolerance prints "KNOWN CORE BUG" instead of failing
 * (so `make test` stays usable for everyone). Delete the define when the core is fixed. */
static void expect_within_known(const char *what, cmp_result r, double tol_lsb16, bool known_bug)
{
    printf("    %-46s max error %8.2f LSB16 (tolerance %g) at (%u,%u) ch %d\n", what,
           r.max_err_lsb16, tol_lsb16, r.worst_px, r.worst_py, r.worst_ch);
    if (r.max_err_lsb16 <= tol_lsb16) return;
    if (known_bug) {
        printf("    KNOWN CORE BUG (not failing): %s exceeds its tolerance\n", what);
        return;
    }
    record_failure("%s: error %.2f LSB16 at pixel (%u,%u) channel %d exceeds %g", what,
                   r.max_err_lsb16, r.worst_px, r.worst_py, r.worst_ch, tol_lsb16);
}

static void expect_within(const char *what, cmp_result r, double tol_lsb16)
{
    expect_within_known(what, r, tol_lsb16, false);
}

#ifdef QVR_TEST_KNOWN_BUG_SABELLA_RHO
#define KNOWN_BUG_SABELLA_RHO true
#else
#define KNOWN_BUG_SABELLA_RHO false
#endif
#ifdef QVR_TEST_KNOWN_BUG_CELL_LOW_DENSITY
#define KNOWN_BUG_CELL_LOW_DENSITY true
#else
#define KNOWN_BUG_CELL_LOW_DENSITY false
#endif

/* Largest channel difference between two RGBA16 images, in LSB16. */
static unsigned max_diff16(const uint16_t *a, const uint16_t *b, size_t n_channels)
{
    unsigned m = 0;
    for (size_t i = 0; i < n_channels; i++) {
        unsigned d = (unsigned)abs((int)a[i] - (int)b[i]);
        if (d > m) m = d;
    }
    return m;
}

/* The schemes and orders every closed-form scene is rendered with. */
typedef struct {
    const char *name;
    qvr_integration integ;
    qvr_order order;
    double step; /* uniform only, in smallest spacings */
} scheme;

static const scheme schemes[] = {
    {"uniform step 1 f2b", QVR_INTEGRATE_UNIFORM, QVR_ORDER_FRONT_TO_BACK, 1.0},
    {"uniform step 0.37 f2b", QVR_INTEGRATE_UNIFORM, QVR_ORDER_FRONT_TO_BACK, 0.37},
    {"uniform step 1 b2f", QVR_INTEGRATE_UNIFORM, QVR_ORDER_BACK_TO_FRONT, 1.0},
    {"cell f2b", QVR_INTEGRATE_CELL, QVR_ORDER_FRONT_TO_BACK, 1.0},
    {"cell b2f", QVR_INTEGRATE_CELL, QVR_ORDER_BACK_TO_FRONT, 1.0},
    {"preint step 1 f2b", QVR_INTEGRATE_PREINT, QVR_ORDER_FRONT_TO_BACK, 1.0},
    {"preint step 0.37 b2f", QVR_INTEGRATE_PREINT, QVR_ORDER_BACK_TO_FRONT, 0.37},
};
#define N_SCHEMES (sizeof schemes / sizeof schemes[0])

static void apply_scheme(qvr_render_config *cfg, const scheme *s)
{
    cfg->integration = s->integ;
    cfg->order = s->order;
    cfg->step = (qvr_q16)llround(s->step * 65536);
}

/* ---- 1. constant-density box: I = c (1 - e^(-sigma l)) ---------------------------------------- */

typedef struct {
    double h[3];        /* half extents of the domain, world */
    double sigma;       /* per world unit */
    double c[3];
} box_scene;

static void box_closed_form(const void *sp, const double o[3], const double d[3], double rgba[4])
{
    const box_scene *s = sp;
    double l = box_chord(o, d, s->h, NULL);
    double a = 1 - exp(-s->sigma * l);
    for (int k = 0; k < 3; k++) rgba[k] = s->c[k] * a;
    rgba[3] = a;
}

/* Tolerance for the box, all schemes: the field is constant, so neither the step nor the
 * interpolation enters; what is left is the output rounding (0.5 LSB16), sigma's quantisation
 * (-ln(1-a) in UQ6.26 then UQ4.28: < 2^-26 relative to 1, times l < 60: < 1e-6, 0.06 LSB16),
 * exp(-x) (1.5 LSB of 2^-31, i.e. 1e-4 LSB16, per step) and the per-step truncations of the
 * UQ1.31 transmittance and the colour accumulators (< 1 LSB of their format per step;
 * at most ~200 steps here). 3 LSB16 covers all of it with margin. */
#define BOX_TOL_LSB16 3.0

static void test_constant_box(void **state)
{
    (void)state;
    const double alphas[] = {0.05, 0.3, 0.7, 0.95};
    struct {
        uint32_t n[3];
        double spacing[3];
        double az, el;
        double unit; /* unit distance in smallest spacings */
    } geoms[] = {
        {{17, 17, 17}, {1, 1, 1}, 0, 0, 1},
        {{9, 33, 9}, {1, 1, 1}, 0, 0, 1},      /* long chord along y */
        {{17, 17, 17}, {1, 1, 1}, 30, 20, 1},  /* oblique */
        {{12, 20, 9}, {1.5, 0.5, 1}, -50, 35, 2}, /* anisotropic, unit distance 2 x 0.5 */
    };
    for (size_t g = 0; g < sizeof geoms / sizeof geoms[0]; g++) {
        test_volume tv = make_volume(geoms[g].n[0], geoms[g].n[1], geoms[g].n[2], QVR_VOXEL_U8,
                                     geoms[g].spacing);
        memset(tv.data, 200, (size_t)geoms[g].n[0] * geoms[g].n[1] * geoms[g].n[2]);
        for (size_t ai = 0; ai < sizeof alphas / sizeof alphas[0]; ai++) {
            box_scene bs;
            vol_half_extent(&tv.vol, bs.h);
            bs.c[0] = 1.0, bs.c[1] = 0.5, bs.c[2] = 0.25; /* exact in UQ1.15 */
            qvr_tf_point tf = tf_point(0, bs.c[0], bs.c[1], bs.c[2], alphas[ai]);
            double a_q = tf.a / 65536.0; /* the alpha the core is given */
            double unit_world = geoms[g].unit * min_spacing(&tv.vol);
            bs.sigma = -log(1 - a_q) / unit_world;
            for (size_t si = 0; si < N_SCHEMES; si++) {
                qvr_render_config cfg = rgba16_config(40, 32);
                apply_scheme(&cfg, &schemes[si]);
                cfg.unit_distance = (qvr_q16)llround(geoms[g].unit * 65536);
                qvr_camera cam = camera(QVR_ORTHOGRAPHIC, geoms[g].az, geoms[g].el);
                void *img;
                assert_int_equal(test_render(&tv.vol, &tf, 1, &cam, &cfg, &img, NULL), QVR_OK);
                cmp_result r = compare_closed_form(img, &tv.vol, &cam, 40, 32, box_closed_form, &bs);
                char what[128];
                snprintf(what, sizeof what, "box %ux%ux%u az %g a %.2f %s", geoms[g].n[0],
                         geoms[g].n[1], geoms[g].n[2], geoms[g].az, alphas[ai], schemes[si].name);
                expect_within(what, r, BOX_TOL_LSB16);
                free(img);
            }
        }
        free(tv.data);
    }
    check_failures();
}

/* ---- 2. linear ramp --------------------------------------------------------------------------- */

typedef struct {
    const qvr_volume *vol;
    double h[3];
    double f0, df_per_j;   /* voxel value f = f0 + df_per_j * j along y */
    int tf_kind;           /* 0: alpha linear in f; 1: sigma linear in f */
    double a0, a1;         /* kind 0: alpha at f = 0 and f = 255 */
    double s0, s1;         /* kind 1: sigma = s0 + s1 f (per unit distance) */
    double unit_world;
    double c[3];
} ramp_scene;

static double ramp_value_at(const ramp_scene *s, const double p[3])
{
    double j = p[1] / (s->vol->spacing[1] / 65536.0) + (s->vol->ny - 1) / 2.0;
    return s->f0 + s->df_per_j * j;
}

static void ramp_closed_form(const void *sp, const double o[3], const double d[3], double rgba[4])
{
    const ramp_scene *s = sp;
    double t_in;
    double l = box_chord(o, d, s->h, &t_in);
    double tau = 0;
    if (l > 0) {
        double p0[3], p1[3];
        for (int k = 0; k < 3; k++) p0[k] = o[k] + t_in * d[k], p1[k] = p0[k] + l * d[k];
        double f0 = ramp_value_at(s, p0), f1 = ramp_value_at(s, p1);
        double L = l / s->unit_world;
        if (s->tf_kind == 0) {
            /* sigma = -ln u, u = 1 - alpha(f) linear along the ray from u0 to u1:
             * int_0^L -ln u ds = L (G(u1) - G(u0)) / (u1 - u0), G(u) = u - u ln u. */
            double u0 = 1 - (s->a0 + (s->a1 - s->a0) * f0 / 255);
            double u1 = 1 - (s->a0 + (s->a1 - s->a0) * f1 / 255);
            if (fabs(u1 - u0) < 1e-12) {
                tau = -L * log(u0);
            } else {
                tau = L * ((u1 - u1 * log(u1)) - (u0 - u0 * log(u0))) / (u1 - u0);
            }
        } else {
            /* sigma linear along the ray: tau = L (sigma0 + sigma1) / 2 */
            tau = L * ((s->s0 + s->s1 * f0) + (s->s0 + s->s1 * f1)) / 2;
        }
    }
    double a = 1 - exp(-tau);
    for (int k = 0; k < 3; k++) rgba[k] = s->c[k] * a;
    rgba[3] = a;
}

/* Tolerances for the ramp. Besides what the box has (3 LSB16):
 *  - TF resolution: the core tabulates the TF per integer voxel value and the contract's sigma
 *    = -ln(1 - alpha(f)) is not linear between integers. With alpha linear in f from 0.02 to
 *    0.4, sigma'' = (alpha' / (1 - alpha))^2 <= (0.38/255/0.6)^2 = 6.2e-6 per value^2, so
 *    linear interpolation between integer values is off by at most sigma''/8 = 7.7e-7 per unit
 *    distance: over 32 units tau moves by 2.5e-5, 1.6 LSB16.
 *  - step discretisation (uniform scheme, midpoint rule on sigma(f(s))): the local error is
 *    h^2/24 * d^2 sigma/ds^2 per unit length, with f changing by 7 per unit distance:
 *    sigma_ss = 49 sigma'' <= 49 * (0.38/255)^2 / (1 - alpha)^2, 1.1e-4 where the light comes
 *    from (alpha ~ 0.02-0.1 near the entry, T ~ 1) and 3e-4 at the far end (T small there).
 *    Weighted by the transmittance (int T ds < 8 unit distances on these rays), h = 1 gives
 *    < 8 * 1.1e-4 / 24 = 3.7e-5 in tau, 2.4 LSB16.
 * The cell scheme integrates the linear interpolant analytically (error only from its tables).
 * Bounds: the estimates above plus the 3 LSB16 of the box, rounded up. */
#define RAMP_TOL_UNIFORM_LSB16 8.0
#define RAMP_TOL_CELL_LSB16 8.0

static void test_linear_ramp(void **state)
{
    (void)state;
    test_volume tv = make_volume(9, 33, 9, QVR_VOXEL_U8, NULL);
    for (uint32_t k = 0; k < 9; k++)
        for (uint32_t j = 0; j < 33; j++)
            for (uint32_t i = 0; i < 9; i++) set_u8(&tv, i, j, k, (uint8_t)(4 + 7 * j));
    ramp_scene rs;
    memset(&rs, 0, sizeof rs);
    rs.vol = &tv.vol;
    vol_half_extent(&tv.vol, rs.h);
    rs.f0 = 4, rs.df_per_j = 7;
    rs.unit_world = 1;
    rs.c[0] = 0.75, rs.c[1] = 1.0, rs.c[2] = 0.5;

    /* TF kind 0: two points, alpha linear in f. */
    qvr_tf_point tf0[2] = {tf_point(0, 0.75, 1, 0.5, 0.02), tf_point(255, 0.75, 1, 0.5, 0.4)};
    /* TF kind 1: 256 points with alpha = 1 - exp(-(s0 + s1 f)): sigma linear at the knots. */
    qvr_tf_point tf1[256];
    const double s0 = 0.002, s1 = 0.06 / 255;
    for (int v = 0; v < 256; v++) tf1[v] = tf_point(v, 0.75, 1, 0.5, 1 - exp(-(s0 + s1 * v)));
    const double views[][2] = {{0, 0}, {180, 0}, {25, 30}, {-60, -15}};
    for (int kind = 0; kind < 2; kind++) {
        rs.tf_kind = kind;
        rs.a0 = tf0[0].a / 65536.0, rs.a1 = tf0[1].a / 65536.0;
        rs.s0 = s0, rs.s1 = s1;
        for (size_t vi = 0; vi < sizeof views / sizeof views[0]; vi++)
            for (size_t si = 0; si < N_SCHEMES; si++) {
                qvr_render_config cfg = rgba16_config(36, 36);
                apply_scheme(&cfg, &schemes[si]);
                qvr_camera cam = camera(QVR_ORTHOGRAPHIC, views[vi][0], views[vi][1]);
                void *img;
                assert_int_equal(test_render(&tv.vol, kind ? tf1 : tf0, kind ? 256 : 2, &cam, &cfg,
                                             &img, NULL), QVR_OK);
                cmp_result r = compare_closed_form(img, &tv.vol, &cam, 36, 36, ramp_closed_form, &rs);
                char what[128];
                snprintf(what, sizeof what, "ramp %s az %g el %g %s",
                         kind ? "L(s0+s1)/2" : "alpha-linear", views[vi][0], views[vi][1],
                         schemes[si].name);
                expect_within(what, r, schemes[si].integ == QVR_INTEGRATE_CELL ? RAMP_TOL_CELL_LSB16
                                                                               : RAMP_TOL_UNIFORM_LSB16);
                free(img);
            }
    }
    free(tv.data);
    check_failures();
}

/* ---- 3. Gaussian blob: tau = k A w sqrt(2 pi) e^(-d^2 / (2 w^2)) ------------------------------- */

#define BLOB_N 65
#define BLOB_W 6.0
#define BLOB_A 1.0
#define BLOB_K 0.2 /* sigma = K f per unit distance */

typedef struct {
    double c[3];
} blob_scene;

static void blob_closed_form(const void *sp, const double o[3], const double d[3], double rgba[4])
{
    const blob_scene *s = sp;
    /* distance of the line from the centre (the origin) */
    double t = -(o[0] * d[0] + o[1] * d[1] + o[2] * d[2]);
    double q[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    double d2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
    double h[3] = {(BLOB_N - 1) / 2.0, (BLOB_N - 1) / 2.0, (BLOB_N - 1) / 2.0};
    double tau = box_chord(o, d, h, NULL) > 0
                     ? BLOB_K * BLOB_A * BLOB_W * sqrt(2 * M_PI) * exp(-d2 / (2 * BLOB_W * BLOB_W))
                     : 0;
    double a = 1 - exp(-tau);
    for (int k = 0; k < 3; k++) rgba[k] = s->c[k] * a;
    rgba[3] = a;
}

/* Tolerances for the blob (u16 volume, 65^3, w = 6 voxels, view along an axis with one pixel
 * per voxel row so rays run along rows of voxel centres):
 *  - u16 quantisation of f: |df| <= 0.5/65535 per voxel, the line integral over 64 voxels
 *    moves by < 64 * 7.6e-6 * K = 1e-4 in tau: 6.4 LSB16 (in practice the errors average).
 *  - trilinear interpolation along a row is the piecewise linear interpolant of the samples,
 *    whose integral is the trapezoid rule: for a Gaussian of 6 voxels width that is accurate
 *    to ~1e-30 (spectral); the domain truncation at 5.3 w loses e^-14 ~ 1e-6 of tau.
 *  - TF resolution: 256 points (every 257 values) with alpha = 1 - exp(-K f); between points
 *    sigma deviates by <= K^2 / (4 * 255^2) = 1.5e-7 per unit distance: negligible. But the
 *    core rounds alpha to UQ0.16 at each of its 4096 u16 table entries before taking -ln(1-a):
 *    a relative sigma error of up to 2^-17 / alpha, 0.8% in the faint tail (alpha ~ 1e-3 at
 *    value 300), i.e. up to ~8 LSB16 on a pixel of alpha 0.015 (measured: 8.0 there).
 *  - uniform step 1: the samples sit at the cell midpoints (t = (k + 1/2) h from a voxel
 *    plane), where the midpoint rule integrates each linear piece exactly: no step error.
 *    Other steps: intervals straddling a kink (a voxel centre) err by <= h^2/8 |slope jump|;
 *    summed over the row <= h^2/8 int|f''| ~ h^2/8 * 4 A e^(-1/2) / w = 0.0069 for h = 0.37,
 *    times K: 1.4e-3 in tau, 90 LSB16.
 * So: uniform step 1 and cell 12 LSB16 (6.4 + 8 do not both peak on one pixel: measured 8.0),
 * uniform step 0.37: 12 + 90 = 100 LSB16. */
#define BLOB_TOL_CELL_LSB16 12.0

static void test_gaussian_blob(void **state)
{
    (void)state;
    test_volume tv = make_volume(BLOB_N, BLOB_N, BLOB_N, QVR_VOXEL_U16, NULL);
    uint16_t *v16 = tv.data;
    for (uint32_t k = 0; k < BLOB_N; k++)
        for (uint32_t j = 0; j < BLOB_N; j++)
            for (uint32_t i = 0; i < BLOB_N; i++) {
                double x = world_of(&tv.vol, 0, i), y = world_of(&tv.vol, 1, j),
                       z = world_of(&tv.vol, 2, k);
                double f = BLOB_A * exp(-(x * x + y * y + z * z) / (2 * BLOB_W * BLOB_W));
                v16[i + BLOB_N * (j + (size_t)BLOB_N * k)] = (uint16_t)floor(65535 * f + 0.5);
            }
    qvr_tf_point tf[256];
    for (int p = 0; p < 256; p++) {
        double v = p * 257.0; /* 0..65535 */
        tf[p] = tf_point(v, 0.5, 0.75, 1.0, 1 - exp(-BLOB_K * v / 65535));
    }
    blob_scene bs = {{0.5, 0.75, 1.0}};
    const double R = vol_radius(&tv.vol);
    const double views[][2] = {{0, 0}, {90, 0}, {0, 90}};
    for (size_t vi = 0; vi < sizeof views / sizeof views[0]; vi++)
        for (size_t si = 0; si < N_SCHEMES; si++) {
            qvr_render_config cfg = rgba16_config(BLOB_N, BLOB_N);
            apply_scheme(&cfg, &schemes[si]);
            qvr_camera cam = camera(QVR_ORTHOGRAPHIC, views[vi][0], views[vi][1]);
            /* one pixel per voxel row: view height BLOB_N world units */
            cam.view_height_r = (qvr_q16)llround(BLOB_N / R * 65536);
            void *img;
            assert_int_equal(test_render(&tv.vol, tf, 256, &cam, &cfg, &img, NULL), QVR_OK);
            cmp_result r = compare_closed_form(img, &tv.vol, &cam, BLOB_N, BLOB_N, blob_closed_form, &bs);
            char what[128];
            snprintf(what, sizeof what, "blob az %g el %g %s", views[vi][0], views[vi][1],
                     schemes[si].name);
            double tol = schemes[si].integ == QVR_INTEGRATE_CELL || schemes[si].step == 1.0
                             ? BLOB_TOL_CELL_LSB16 : 100.0;
            /* History: this found the cell scheme losing relative precision at low density
             * (32-bit integral tables: faint segments off by 35 LSB16, mirror pixels
             * differing); fixed in the core with 64-bit pre-integration tables. */
            expect_within_known(what, r, tol,
                                KNOWN_BUG_CELL_LOW_DENSITY && schemes[si].integ == QVR_INTEGRATE_CELL);
            free(img);
        }
    free(tv.data);
    check_failures();
}

/* ---- 4. Sabella on a constant box: B = (1 - e^(-tau g l)) / tau ------------------------------- */

typedef struct {
    double h[3];
    double g, tau; /* g = rho^gamma; tau per world unit */
} sabella_scene;

static void sabella_closed_form(const void *sp, const double o[3], const double d[3], double rgba[4])
{
    const sabella_scene *s = sp;
    double l = box_chord(o, d, s->h, NULL);
    double a = 1 - exp(-s->tau * s->g * l);
    double b = fmin(1.0, a / s->tau); /* B = int g e^(-tau g s) ds = (1 - e^(-tau g l)) / tau */
    rgba[0] = rgba[1] = rgba[2] = b;
    rgba[3] = a;
}

static void test_sabella_box(void **state)
{
    (void)state;
    test_volume tv = make_volume(17, 17, 17, QVR_VOXEL_U8, NULL);
    memset(tv.data, 160, 17 * 17 * 17);
    const double params[][2] = {{1.0, 1.5}, {2.0, 0.2}, {0.5, 4.0}}; /* gamma, tau */
    qvr_tf_point tf = tf_point(0, 1, 1, 1, 0.5); /* unused by Sabella */
    for (size_t p = 0; p < 3; p++) {
        sabella_scene ss;
        vol_half_extent(&tv.vol, ss.h);
        qvr_render_config cfg = rgba16_config(32, 32);
        cfg.method = QVR_METHOD_SABELLA;
        cfg.sabella_gamma = (qvr_q16)llround(params[p][0] * 65536);
        cfg.sabella_tau = (qvr_q16)llround(params[p][1] * 65536);
        ss.g = pow(160.0 / 255.0, cfg.sabella_gamma / 65536.0);
        ss.tau = cfg.sabella_tau / 65536.0;
        for (size_t si = 0; si < N_SCHEMES; si++) {
            apply_scheme(&cfg, &schemes[si]);
            qvr_camera cam = camera(QVR_ORTHOGRAPHIC, 20, 10);
            void *img;
            assert_int_equal(test_render(&tv.vol, &tf, 1, &cam, &cfg, &img, NULL), QVR_OK);
            cmp_result r = compare_closed_form(img, &tv.vol, &cam, 32, 32, sabella_closed_form, &ss);
            char what[128];
            snprintf(what, sizeof what, "sabella gamma %g tau %g %s", params[p][0], params[p][1],
                     schemes[si].name);
            /* Tolerance: as for the box (constant field), plus rho^gamma: computed by the core
             * from a table per voxel value, UQ1.15 or finer: 2^-16 relative error of g moves
             * B by < 2^-16 * B: 1 LSB16.
             * History: this found qvr__build_sabella taking rho = i / 256 for u8 instead of
             * f / f_max = i / 255 (g 0.4% low; B 190 LSB16 off at gamma 2, tau 0.2); fixed. */
            expect_within_known(what, r, BOX_TOL_LSB16 + 1, KNOWN_BUG_SABELLA_RHO);
            free(img);
        }
    }
    free(tv.data);
    check_failures();
}

/* ---- 5. MIP of a known volume ---------------------------------------------------------------- */

/* Background 20; column A (x 4..10, z 4..10, all y) = 100; behind it, at y 20..26, a block of
 * 180 (so rays along +y through A see max 180 there); block B (x 16..22, z 4..10, y 4..10) =
 * 250. The plateaus are >= 6 voxels wide, so a ray through their interior meets the plateau
 * value on a segment of positive length in every scheme. */
static uint8_t mip_value(int i, int j, int k)
{
    if (i >= 4 && i <= 10 && k >= 4 && k <= 10) return j >= 20 && j <= 26 ? 180 : 100;
    if (i >= 16 && i <= 22 && k >= 4 && k <= 10 && j >= 4 && j <= 10) return 250;
    return 20;
}

static void test_mip(void **state)
{
    (void)state;
    const int N = 30;
    test_volume tv = make_volume(N, N, N, QVR_VOXEL_U8, NULL);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) set_u8(&tv, i, j, k, mip_value(i, j, k));
    /* TF: colour and alpha both vary with the value, so a wrong m shows. */
    qvr_tf_point tf[2] = {tf_point(0, 0, 0.25, 1, 0.0), tf_point(255, 1, 0.5, 0, 1.0)};
    const double R = vol_radius(&tv.vol);
    unsigned long checked = 0;
    for (size_t si = 0; si < N_SCHEMES; si++) {
        if (schemes[si].integ == QVR_INTEGRATE_PREINT) continue; /* refused for MIP: below */
        qvr_render_config cfg = rgba16_config(N, N);
        apply_scheme(&cfg, &schemes[si]);
        cfg.method = QVR_METHOD_MIP;
        qvr_camera cam = camera(QVR_ORTHOGRAPHIC, 0, 0);
        cam.view_height_r = (qvr_q16)llround(N / R * 65536); /* one pixel per world unit */
        void *img;
        assert_int_equal(test_render(&tv.vol, tf, 2, &cam, &cfg, &img, NULL), QVR_OK);
        test_cam tc;
        test_cam_setup(&tc, &tv.vol, &cam, N, N);
        const uint16_t *px = img;
        for (int py = 0; py < N; py++)
            for (int pxi = 0; pxi < N; pxi++) {
                double o[3], d[3];
                test_cam_ray(&tc, pxi, py, o, d);
                /* index coordinates of the ray (along +y): i from x, k from z */
                double fi = o[0] + (N - 1) / 2.0, fk = o[2] + (N - 1) / 2.0;
                /* only rays at least 1 voxel inside a region of constant column content */
                int i0 = (int)floor(fi - 1), k0 = (int)floor(fk - 1);
                bool uniform_col = fi >= 1 && fk >= 1 && fi <= N - 2 && fk <= N - 2;
                int m = -1;
                for (int di = 0; di <= 3 && uniform_col; di++)
                    for (int dk = 0; dk <= 3; dk++) {
                        int mm = 0;
                        for (int j = 0; j < N; j++) {
                            int v = mip_value(i0 + di, j, k0 + dk);
                            if (v > mm) mm = v;
                        }
                        if (m >= 0 && mm != m) uniform_col = false;
                        m = mm;
                    }
                if (!uniform_col) continue;
                double a = m / 255.0; /* TF alpha at m (linear from 0 to 1) */
                double want[4] = {a * (m / 255.0), a * (0.25 + 0.25 * m / 255.0), a * (1 - m / 255.0), a};
                for (int c = 0; c < 4; c++) {
                    double got = px[((size_t)py * N + pxi) * 4 + c] / 65535.0;
                    /* Tolerance: m is exact (a plateau of the field); the TF lookup at an
                     * integer value is exact up to its UQ1.15 colour (2^-16 relative) and the
                     * output rounding: 2 LSB16. */
                    if (fabs(got - want[c]) > 2 * LSB16)
                        fail_msg("MIP %s pixel (%d,%d) channel %d: %.6f, want %.6f (max %d)",
                                 schemes[si].name, pxi, py, c, got, want[c], m);
                }
                checked++;
            }
        free(img);
    }
    printf("    MIP: %lu pixels checked against the known maxima (100, 180, 250, 20)\n", checked);
    assert_true(checked > 200);
    free(tv.data);
}

/* ---- 6. invariances: leaping, early termination, order, strips -------------------------------- */

/* A sparse scene: the Gaussian blob (u8) with a TF that is transparent below 40, so many blocks
 * are empty. */
static test_volume sparse_volume(void)
{
    test_volume tv = make_volume(48, 40, 44, QVR_VOXEL_U8, NULL);
    for (uint32_t k = 0; k < 44; k++)
        for (uint32_t j = 0; j < 40; j++)
            for (uint32_t i = 0; i < 48; i++) {
                double x = i - 30.0, y = j - 18.0, z = k - 20.0;
                double f = exp(-(x * x + y * y + z * z) / (2 * 25.0)) +
                           0.6 * exp(-((x + 18) * (x + 18) + y * y + (z - 10) * (z - 10)) / 18.0);
                set_u8(&tv, i, j, k, (uint8_t)fmin(255, floor(255 * f + 0.5)));
            }
    return tv;
}

static const qvr_tf_point sparse_tf_init[4] = {
    {40 * 256, 0, 0, 65536, 0}, {90 * 256, 0, 65536, 0, 19661}, {160 * 256, 65536, 0, 0, 45875},
    {255 * 256, 65536, 65536, 65536, 65536}};

static void test_leap_changes_nothing(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    const uint32_t W = 48, H = 40;
    for (size_t si = 0; si < N_SCHEMES; si++)
        for (int persp = 0; persp < 2; persp++) {
            qvr_render_config cfg = rgba16_config(W, H);
            apply_scheme(&cfg, &schemes[si]);
            qvr_camera cam = camera(persp ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 35, 25);
            void *a, *b;
            qvr_stats sa, sb;
            cfg.leap = true;
            assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &cfg, &a, &sa), QVR_OK);
            cfg.leap = false;
            assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &cfg, &b, &sb), QVR_OK);
            unsigned d = max_diff16(a, b, (size_t)W * H * 4);
            printf("    leap on/off %-24s %s: max diff %u LSB16, blocks leapt %llu / %llu\n",
                   schemes[si].name, persp ? "persp" : "ortho", d,
                   (unsigned long long)sa.blocks_leapt, (unsigned long long)sb.blocks_leapt);
            /* Leaping skips only blocks where the TF gives alpha 0 over the block's whole
             * min..max range: their contribution is exactly 0 (and their transmittance 1).
             * Uniform scheme: the core re-synchronises its samples on the same grid
             * t_k = (k + 1/2) h after a leap, so the image must be identical: tolerance 0.
             * Cell scheme: after a leap the first cell's entry value is evaluated afresh in
             * that cell's coordinates instead of being carried over from the previous cell's
             * exit value (the same point, rounded differently in the Q.11 trilinear
             * interpolation: 1-2 Q.11 LSB of the value), which moves a pixel by at most about
             * 1 LSB16: tolerance 2. */
            unsigned tol = schemes[si].integ == QVR_INTEGRATE_CELL ? 2 : 0;
            if (d > tol)
                record_failure("leaping changed the image by %u LSB16 (%s, tolerance %u)", d,
                               schemes[si].name, tol);
            assert_true(sa.blocks_leapt > 0);   /* it did leap: the test means something */
            assert_int_equal(sb.blocks_leapt, 0);
            free(a);
            free(b);
        }
    free(tv.data);
    check_failures();
}


/* ---- row ranges and adaptive refinement ---- */

/* Renders the frame through qvr_render_rows in the given row ranges (cuts ascending, ending at
 * H), each range with fresh worker memory, all on one context. */
static void *render_in_ranges(const qvr_volume *vol, const qvr_tf_point *tf, size_t n,
                              const qvr_camera *cam, const qvr_render_config *cfg, const uint32_t *cuts,
                              size_t ncuts, qvr_stats *total)
{
    size_t need = qvr_mem_required(vol, cfg), wneed = qvr_worker_mem_required(cfg);
    assert_true(need > 0 && wneed > 0);
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    assert_int_equal(qvr_init(ctx, mem, need, vol, cfg), QVR_OK);
    assert_int_equal(qvr_set_tf(ctx, tf, n), QVR_OK);
    test_rows_sink s = {calloc((size_t)cfg->width * cfg->height, qvr_pixel_bytes(cfg->format)), cfg->width,
                   qvr_pixel_bytes(cfg->format)};
    memset(total, 0, sizeof *total);
    uint32_t y = 0;
    for (size_t c = 0; c < ncuts; c++) {
        void *wm = malloc(wneed);
        qvr_stats st;
        assert_int_equal(qvr_render_rows(ctx, cam, y, cuts[c], wm, wneed, test_rows_sink_fn, &s, &st), QVR_OK);
        total->rays_cast += st.rays_cast;
        total->pixels_interpolated += st.pixels_interpolated;
        free(wm);
        y = cuts[c];
    }
    free(mem);
    free(ctx);
    return s.img;
}

static void test_rows_and_refinement(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    const uint32_t W = 45, H = 37;
    const uint32_t cuts_a[] = {H}, cuts_b[] = {5, 6, 19, 24, H}, cuts_c[] = {8, 16, 32, H};
    const struct { qvr_integration integ; qvr_method method; } ms[] = {
        {QVR_INTEGRATE_UNIFORM, QVR_METHOD_EMISSION_ABSORPTION}, {QVR_INTEGRATE_CELL, QVR_METHOD_EMISSION_ABSORPTION},
        {QVR_INTEGRATE_PREINT, QVR_METHOD_EMISSION_ABSORPTION}, {QVR_INTEGRATE_UNIFORM, QVR_METHOD_MIP}};
    for (size_t m = 0; m < sizeof ms / sizeof ms[0]; m++)
        for (int refine = 0; refine < 3; refine++) {
            qvr_render_config cfg = rgba16_config(W, H);
            cfg.integration = ms[m].integ;
            cfg.method = ms[m].method;
            cfg.strip_rows = 3;
            if (refine) {
                cfg.refine_tol = refine == 1 ? 65536 : 8 * 65536;
                cfg.refine_levels = refine == 1 ? 2 : 4;
            }
            qvr_camera cam = camera(QVR_ORTHOGRAPHIC, 35, 25);
            void *full;
            qvr_stats sf;
            assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &cfg, &full, &sf), QVR_OK);
            qvr_stats sa, sb, sc;
            void *a = render_in_ranges(&tv.vol, sparse_tf_init, 4, &cam, &cfg, cuts_a, 1, &sa);
            void *b = render_in_ranges(&tv.vol, sparse_tf_init, 4, &cam, &cfg, cuts_b, 5, &sb);
            void *c = render_in_ranges(&tv.vol, sparse_tf_init, 4, &cam, &cfg, cuts_c, 4, &sc);
            /* any split of the rows gives the bytes of the whole frame */
            const size_t bytes = (size_t)W * H * 8;
            assert_memory_equal(full, a, bytes);
            assert_memory_equal(full, b, bytes);
            assert_memory_equal(full, c, bytes);
            assert_int_equal(sa.pixels_interpolated, sf.pixels_interpolated);
            if (!refine) {
                assert_int_equal(sf.pixels_interpolated, 0);
            } else {
                /* refinement really skipped rays, and the rest of the frame is cast */
                assert_true(sf.pixels_interpolated > 0);
                qvr_render_config c0 = cfg;
                c0.refine_tol = 0;
                void *exact;
                qvr_stats se;
                assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &c0, &exact, &se), QVR_OK);
                assert_true(sf.rays_cast <= se.rays_cast + (W / 4 + H / 4 + 2) * 2);
                printf("    refine %s tol %u levels %u: rays %u of %u, interpolated %u, max diff %u LSB16\n",
                       ms[m].method == QVR_METHOD_MIP ? "mip" : ms[m].integ == QVR_INTEGRATE_CELL ? "cell" :
                       ms[m].integ == QVR_INTEGRATE_PREINT ? "preint" : "uniform",
                       (unsigned)(cfg.refine_tol >> 16), cfg.refine_levels, sf.rays_cast, se.rays_cast,
                       sf.pixels_interpolated, max_diff16(full, exact, (size_t)W * H * 4));
                free(exact);
            }
            free(full);
            free(a);
            free(b);
            free(c);
        }
    /* refinement off is the old path, bit for bit; bad refinement settings are refused */
    qvr_render_config bad = rgba16_config(W, H);
    bad.refine_tol = 256 * 65536;
    assert_int_equal(qvr_mem_required(&tv.vol, &bad), 0);
    bad.refine_tol = 65536;
    bad.refine_levels = 0;
    assert_int_equal(qvr_mem_required(&tv.vol, &bad), 0);
    bad.refine_levels = QVR_MAX_REFINE_LEVELS + 1;
    assert_int_equal(qvr_worker_mem_required(&bad), 0);
    bad.refine_levels = 3;
    bad.refine_tol = 0;
    bad.integration = QVR_INTEGRATE_PREINT;
    bad.method = QVR_METHOD_MIP;
    assert_int_equal(qvr_mem_required(&tv.vol, &bad), 0);
    free(tv.data);
}

/* Smooth content: with a tolerance below one 8-bit LSB and small squares, the interpolated
 * pixels stay within a few LSB of the cast image (bilinear interpolation of a smooth image
 * between corners that agree within the tolerance). */
static void test_refinement_smooth(void **state)
{
    (void)state;
    test_volume tv = make_volume(32, 32, 32, QVR_VOXEL_U8, NULL);
    for (uint32_t k = 0; k < 32; k++)
        for (uint32_t j = 0; j < 32; j++)
            for (uint32_t i = 0; i < 32; i++) {
                double x = i - 15.5, y = j - 15.5, z = k - 15.5;
                ((uint8_t *)tv.data)[i + 32 * (j + 32 * k)] =
                    (uint8_t)floor(255 * exp(-(x * x + y * y + z * z) / (2 * 6.0 * 6.0)) + 0.5);
            }
    qvr_tf_point tf[2] = {tf_point(0, 1, 0.6, 0.2, 0.0), tf_point(255, 0.3, 0.8, 1.0, 0.9)};
    qvr_render_config cfg = rgba16_config(64, 64);
    qvr_camera cam = camera(QVR_ORTHOGRAPHIC, 20, 10);
    void *exact, *ref;
    qvr_stats se, sr;
    assert_int_equal(test_render(&tv.vol, tf, 2, &cam, &cfg, &exact, &se), QVR_OK);
    cfg.refine_tol = 32768; /* 0.5 LSB */
    cfg.refine_levels = 2;
    assert_int_equal(test_render(&tv.vol, tf, 2, &cam, &cfg, &ref, &sr), QVR_OK);
    unsigned d = max_diff16(exact, ref, 64 * 64 * 4);
    printf("    smooth blob, refine 0.5 LSB levels 2: rays %u of %u, max diff %u LSB16 (%.2f LSB8)\n",
           sr.rays_cast, se.rays_cast, d, d / 257.0);
    assert_true(sr.pixels_interpolated > 0);
    assert_true(d <= 4 * 257);
    free(exact);
    free(ref);
    free(tv.data);
}

static void test_ert_changes_nothing_beyond_tolerance(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    /* a dense TF so that rays do saturate */
    qvr_tf_point tf[2] = {tf_point(20, 1, 0.5, 0.25, 0.0), tf_point(120, 1, 0.5, 0.25, 0.9)};
    const uint32_t W = 48, H = 40;
    for (size_t si = 0; si < N_SCHEMES; si++) {
        if (schemes[si].order != QVR_ORDER_FRONT_TO_BACK) continue; /* ERT is f2b only */
        qvr_render_config cfg = rgba16_config(W, H);
        apply_scheme(&cfg, &schemes[si]);
        qvr_camera cam = camera(QVR_ORTHOGRAPHIC, -20, 15);
        void *a, *b;
        qvr_stats sa, sb;
        cfg.ert = QVR_ERT_DEFAULT;
        assert_int_equal(test_render(&tv.vol, tf, 2, &cam, &cfg, &a, &sa), QVR_OK);
        cfg.ert = 65536;
        assert_int_equal(test_render(&tv.vol, tf, 2, &cam, &cfg, &b, &sb), QVR_OK);
        unsigned d = max_diff16(a, b, (size_t)W * H * 4);
        /* A ray stops once its opacity reaches 1 - 2^-9: what it leaves out is at most the
         * remaining transmittance 2^-9 times a colour <= 1, i.e. 65535 / 512 = 128 LSB16, plus
         * 1 for rounding. In 8-bit output that is < 0.5 LSB. */
        printf("    ERT default vs off %-22s: max diff %u LSB16 (bound 129), %u rays stopped early\n",
               schemes[si].name, d, sa.rays_terminated_early);
        if (d > 129) record_failure("early termination changed a channel by %u LSB16", d);
        assert_true(sa.rays_terminated_early > 0);
        assert_int_equal(sb.rays_terminated_early, 0);
        free(a);
        free(b);
    }
    free(tv.data);
    check_failures();
}

/* Front to back vs back to front, ERT off.
 * Cell scheme: both orders integrate the same DDA segments; b2f starts from the exit point
 * p_in + t_len dir rounded to Q16.16 and walks back, so its segment ends (hence entry/exit
 * values) differ from f2b's by up to ~1 LSB of Q16.16 (~1 Q.11 LSB of the value), and the two
 * accumulate with different truncations (f2b: T and C once per segment in UQ1.31; b2f: C and A
 * once per segment): measured 5 LSB16, tolerance ORDER_TOL_CELL_LSB16 = 8.
 * Uniform scheme: b2f walks the very same samples as f2b (the same positions, in the opposite
 * order), so the orders differ only by their compositing truncations: each of the ~60 samples
 * truncates one UQ1.31 product per channel in either order (< 2^-31 each, 1e-5 LSB16 in all),
 * and the final rounding to 16 bits can flip by 1 LSB16 where the two land on either side of a
 * half. Measured 1 LSB16; tolerance ORDER_TOL_UNIFORM_LSB16 = 2 (anything larger means the two
 * orders no longer sample the same points). */
#define ORDER_TOL_CELL_LSB16 8
#define ORDER_TOL_UNIFORM_LSB16 2

static unsigned order_diff(const qvr_volume *vol, const qvr_camera *cam, qvr_integration integ,
                           double step, uint32_t W, uint32_t H)
{
    qvr_render_config cfg = rgba16_config(W, H);
    cfg.integration = integ;
    cfg.step = (qvr_q16)llround(step * 65536);
    void *a, *b;
    cfg.order = QVR_ORDER_FRONT_TO_BACK;
    assert_int_equal(test_render(vol, sparse_tf_init, 4, cam, &cfg, &a, NULL), QVR_OK);
    cfg.order = QVR_ORDER_BACK_TO_FRONT;
    assert_int_equal(test_render(vol, sparse_tf_init, 4, cam, &cfg, &b, NULL), QVR_OK);
    unsigned d = max_diff16(a, b, (size_t)W * H * 4);
    free(a);
    free(b);
    return d;
}

static void test_f2b_equals_b2f(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    const uint32_t W = 48, H = 40;
    for (int persp = 0; persp < 2; persp++) {
        const char *pn = persp ? "persp" : "ortho";
        qvr_camera cam = camera(persp ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 125, -30);
        unsigned dc = order_diff(&tv.vol, &cam, QVR_INTEGRATE_CELL, 1, W, H);
        printf("    f2b vs b2f cell %s: max diff %u LSB16 (tolerance %d)\n", pn, dc, ORDER_TOL_CELL_LSB16);
        if (dc > ORDER_TOL_CELL_LSB16) record_failure("cell f2b and b2f differ by %u LSB16 (%s)", dc, pn);
        const double steps[] = {1, 0.5, 0.25};
        for (int si = 0; si < 3; si++) {
            unsigned du = order_diff(&tv.vol, &cam, QVR_INTEGRATE_UNIFORM, steps[si], W, H);
            printf("    f2b vs b2f uniform %s step %g: max diff %u LSB16 (tolerance %d)\n", pn,
                   steps[si], du, ORDER_TOL_UNIFORM_LSB16);
            if (du > ORDER_TOL_UNIFORM_LSB16)
                record_failure("uniform f2b and b2f differ by %u LSB16 at step %g (%s)", du,
                               steps[si], pn);
        }
    }
    free(tv.data);
    check_failures();
}

/* A volume that brings its own min-max blocks (qvr_volume.block_minmax, as `qvr export-c
 * --blocks` writes them) renders byte-identically to one whose blocks qvr_init builds, in every
 * scheme and method, and needs that table's bytes less working memory. A table that does not
 * match the voxels (random values) may change the image but must render without touching
 * memory outside the tables (ASan/UBSan check that in the SAN=1 run). */
static void test_prebuilt_blocks(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    const uint32_t W = 40, H = 36;
    qvr_render_config cfg = rgba16_config(W, H);
    size_t need = qvr_mem_required(&tv.vol, &cfg);
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    assert_int_equal(qvr_init(ctx, mem, need, &tv.vol, &cfg), QVR_OK);
    const size_t blocks = (size_t)ctx->nblk[0] * ctx->nblk[1] * ctx->nblk[2];
    uint16_t *table = malloc(blocks * 2 * sizeof *table);
    memcpy(table, ctx->block_minmax, blocks * 2 * sizeof *table);
    free(mem);
    free(ctx);
    qvr_volume own = tv.vol;
    own.block_minmax = table;
    const size_t table_bytes = (blocks * 2 * sizeof *table + 7) & ~(size_t)7;
    assert_int_equal(qvr_mem_required(&own, &cfg) + table_bytes, need);

    const qvr_camera cam = camera(QVR_PERSPECTIVE, 125, -30);
    const struct { qvr_method m; qvr_integration i; } modes[] = {
        {QVR_METHOD_EMISSION_ABSORPTION, QVR_INTEGRATE_UNIFORM},
        {QVR_METHOD_EMISSION_ABSORPTION, QVR_INTEGRATE_CELL},
        {QVR_METHOD_EMISSION_ABSORPTION, QVR_INTEGRATE_PREINT},
        {QVR_METHOD_MIP, QVR_INTEGRATE_UNIFORM},
    };
    for (size_t k = 0; k < sizeof modes / sizeof modes[0]; k++) {
        qvr_render_config c = cfg;
        c.method = modes[k].m;
        c.integration = modes[k].i;
        void *a, *b;
        assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &c, &a, NULL), QVR_OK);
        assert_int_equal(test_render(&own, sparse_tf_init, 4, &cam, &c, &b, NULL), QVR_OK);
        assert_memory_equal(a, b, (size_t)W * H * 8);
        free(a);
        free(b);
    }
    uint32_t x = 12345u;
    for (size_t i = 0; i < blocks * 2; i++) {
        x = x * 1103515245u + 12345u;
        table[i] = (uint16_t)(x >> 16);
    }
    for (size_t k = 0; k < sizeof modes / sizeof modes[0]; k++) {
        qvr_render_config c = cfg;
        c.method = modes[k].m;
        c.integration = modes[k].i;
        void *b;
        assert_int_equal(test_render(&own, sparse_tf_init, 4, &cam, &c, &b, NULL), QVR_OK);
        free(b);
    }
    free(table);
    free(tv.data);
}

/* Every pixel is computed independently of the strip it is in: the image is byte-identical for
 * every strip height, in every pixel format (with the background, and dithering for RGB565,
 * whose pattern depends on the absolute pixel position). */
static void test_strip_height_invariance(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    const uint32_t W = 37, H = 29;
    const qvr_pixel_format fmts[] = {QVR_PIXEL_GRAY8, QVR_PIXEL_RGB565, QVR_PIXEL_RGB888,
                                     QVR_PIXEL_RGBA16};
    const uint32_t strips[] = {1, 2, 7, 28, 29};
    for (size_t f = 0; f < 4; f++) {
        void *ref = NULL;
        size_t bytes = (size_t)W * H * qvr_pixel_bytes(fmts[f]);
        for (size_t s = 0; s < sizeof strips / sizeof strips[0]; s++) {
            qvr_render_config cfg = qvr_config_default(W, H);
            cfg.format = fmts[f];
            cfg.dither = fmts[f] == QVR_PIXEL_RGB565;
            cfg.background[0] = 20000, cfg.background[1] = 0, cfg.background[2] = 65535;
            cfg.strip_rows = strips[s];
            qvr_camera cam = camera(QVR_PERSPECTIVE, 200, 40);
            void *img;
            assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &cfg, &img, NULL), QVR_OK);
            if (!ref) {
                ref = img;
                continue;
            }
            if (memcmp(ref, img, bytes))
                fail_msg("format %d: strip height %u changes the image", fmts[f], strips[s]);
            free(img);
        }
        free(ref);
    }
    free(tv.data);
}

/* ---- 6b. pixel formats: the 8-bit outputs follow from the premultiplied RGBA ----------------
 * qvr.h: composited x = C + bg (1 - A) per channel; RGB888 round(255 x); GRAY8 round(255 Y) with
 * Y the BT.601 luma 0.299 R + 0.587 G + 0.114 B of the composited colour; RGB565 round(31 r),
 * round(63 g), round(31 b); with dithering each channel is rounded up or down (ordered
 * thresholds in (0, 1)). The same scene is rendered as RGBA16 and in each format; the expected
 * value is computed from the RGBA16 image. Tolerance: exact, except one code where the value
 * lies within the RGBA16 image's own rounding (C and A to 1/65535, so x to +-1/65535) of a
 * rounding tie; any other error (wrong weights, missing background, no rounding) fails. */
static void test_pixel_formats(void **state)
{
    (void)state;
    test_volume tv = sparse_volume();
    const uint32_t W = 40, H = 36;
    const uint16_t bg16[3] = {13107, 45875, 65535}; /* 0.2, 0.7, 1.0 */
    qvr_camera cam = camera(QVR_ORTHOGRAPHIC, 35, 25);
    cam.view_height_r = 65536; /* zoom in: the blobs fill most of the image */
    qvr_render_config cfg = qvr_config_default(W, H);
    cfg.format = QVR_PIXEL_RGBA16;
    for (int c = 0; c < 3; c++) cfg.background[c] = bg16[c];
    void *ref;
    assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &cfg, &ref, NULL), QVR_OK);
    const uint16_t *rgba = ref;
    const struct {
        qvr_pixel_format f;
        bool dither;
        const char *name;
    } fmts[] = {{QVR_PIXEL_RGB888, false, "rgb888"}, {QVR_PIXEL_GRAY8, false, "gray8"},
                {QVR_PIXEL_RGB565, false, "rgb565"}, {QVR_PIXEL_RGB565, true, "rgb565 dither"}};
    for (size_t f = 0; f < sizeof fmts / sizeof fmts[0]; f++) {
        cfg.format = fmts[f].f;
        cfg.dither = fmts[f].dither;
        void *img;
        assert_int_equal(test_render(&tv.vol, sparse_tf_init, 4, &cam, &cfg, &img, NULL), QVR_OK);
        double worst = 0;
        unsigned long covered = 0, ties = 0;
        for (uint32_t p = 0; p < W * H; p++) {
            double x[3], A = rgba[4 * p + 3] / 65535.0;
            for (int c = 0; c < 3; c++) x[c] = fmin(1.0, rgba[4 * p + c] / 65535.0 + bg16[c] / 65535.0 * (1 - A));
            covered += A > 0;
            double want[3], got[3], scale[3] = {255, 255, 255};
            int nch = 3;
            if (fmts[f].f == QVR_PIXEL_RGB888) {
                const uint8_t *q = (const uint8_t *)img + 3 * p;
                for (int c = 0; c < 3; c++) got[c] = q[c];
            } else if (fmts[f].f == QVR_PIXEL_GRAY8) {
                nch = 1;
                x[0] = 0.299 * x[0] + 0.587 * x[1] + 0.114 * x[2];
                got[0] = ((const uint8_t *)img)[p];
            } else {
                uint16_t v = ((const uint16_t *)img)[p];
                got[0] = v >> 11, got[1] = (v >> 5) & 63, got[2] = v & 31;
                scale[0] = 31, scale[1] = 63, scale[2] = 31;
            }
            for (int c = 0; c < nch; c++) {
                want[c] = x[c] * scale[c];
                /* dithered: floor or ceil of the exact value; otherwise its rounding */
                double e = fmts[f].dither ? (fabs(got[c] - want[c]) < 1 ? 0 : fabs(got[c] - want[c]))
                                          : fabs(got[c] - floor(want[c] + 0.5));
                /* x known to +-1/65535 (C and A rounded to 16 bits): a value that close to a
                 * rounding tie may go either way */
                if (e == 1 && fabs(want[c] - floor(want[c]) - 0.5) <= scale[c] / 65535.0) {
                    ties++;
                    e = 0;
                }
                if (e > worst) worst = e;
            }
        }
        printf("    format %-14s max deviation %.3f codes over %u pixels (%lu covered, %lu ties)\n",
               fmts[f].name, worst, W * H, covered, ties);
        if (worst > 0) record_failure("format %s deviates by %.3f codes", fmts[f].name, worst);
        free(img);
    }
    free(ref);
    free(tv.data);
    check_failures();
}

/* ---- 7. bad arguments: the documented status codes -------------------------------------------- */

static bool sink_ok(void *u, uint32_t y0, uint32_t rows, const void *px, size_t stride)
{
    (void)u, (void)y0, (void)rows, (void)px, (void)stride;
    return true;
}

static qvr_status init_with(const qvr_volume *vol, const qvr_render_config *cfg, size_t mem_delta)
{
    size_t need = qvr_mem_required(vol, cfg);
    if (need == 0) {
        /* invalid arguments: qvr_init must say why, with any memory */
        need = 1 << 20;
    }
    size_t size = need - mem_delta;
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    qvr_status st = qvr_init(ctx, mem, size, vol, cfg);
    free(mem);
    free(ctx);
    return st;
}

static void test_bad_arguments(void **state)
{
    (void)state;
    uint8_t vox[4 * 4 * 4] = {0};
    qvr_volume vol = {vox, QVR_VOXEL_U8, 4, 4, 4, {65536, 65536, 65536}, NULL};
    qvr_render_config cfg = qvr_config_default(16, 16);
    assert_int_equal(qvr_volume_check(&vol), QVR_OK);
    assert_int_equal(init_with(&vol, &cfg, 0), QVR_OK);

    /* image size */
    qvr_render_config c = cfg;
    c.width = 0;
    assert_int_equal(qvr_mem_required(&vol, &c), 0);
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_IMAGE_SIZE);
    c = cfg, c.height = 0;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_IMAGE_SIZE);
    c = cfg, c.width = QVR_MAX_IMAGE_DIM + 1;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_IMAGE_SIZE);
    /* strip height */
    c = cfg, c.strip_rows = 0;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_STRIP);
    c = cfg, c.strip_rows = 17;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_STRIP);
    c = cfg, c.strip_rows = 16;
    assert_int_equal(init_with(&vol, &c, 0), QVR_OK);
    /* pixel format, parameters */
    c = cfg, c.format = (qvr_pixel_format)17;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_FORMAT);
    assert_int_equal(qvr_pixel_bytes((qvr_pixel_format)17), 0);
    c = cfg, c.step = 63; /* below 1/1024 */
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_PARAM);
    c = cfg, c.step = 262145; /* above 4 */
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_PARAM);
    c = cfg, c.ert = 0;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_PARAM);
    c = cfg, c.ert = 65537;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_PARAM);
    c = cfg, c.method = (qvr_method)9;
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_PARAM);
    c = cfg, c.method = QVR_METHOD_SABELLA, c.sabella_gamma = 65536 / 20; /* 0.05 < 0.1 */
    assert_int_equal(init_with(&vol, &c, 0), QVR_ERR_PARAM);
    /* memory: one byte too little */
    assert_int_equal(init_with(&vol, &cfg, 1), QVR_ERR_MEM);
    /* volume */
    qvr_volume v = vol;
    v.nx = 0;
    assert_int_equal(qvr_volume_check(&v), QVR_ERR_DIMS);
    assert_int_equal(qvr_mem_required(&v, &cfg), 0);
    assert_int_equal(init_with(&v, &cfg, 0), QVR_ERR_DIMS);
    v = vol, v.nz = QVR_MAX_DIM + 1;
    assert_int_equal(qvr_volume_check(&v), QVR_ERR_DIMS);
    v = vol, v.spacing[1] = 0;
    assert_int_equal(qvr_volume_check(&v), QVR_ERR_SPACING);
    v = vol, v.spacing[2] = -65536;
    assert_int_equal(qvr_volume_check(&v), QVR_ERR_SPACING);
    v = vol, v.type = (qvr_voxel_type)5;
    assert_int_equal(qvr_volume_check(&v), QVR_ERR_VOXEL_TYPE);
    v = vol, v.voxels = NULL;
    assert_int_equal(qvr_volume_check(&v), QVR_ERR_NULL);
    assert_int_equal(qvr_volume_check(NULL), QVR_ERR_NULL);
    /* NULL arguments of init */
    {
        size_t need = qvr_mem_required(&vol, &cfg);
        void *mem = malloc(need);
        qvr_context *ctx = malloc(qvr_context_size());
        assert_int_equal(qvr_init(NULL, mem, need, &vol, &cfg), QVR_ERR_NULL);
        assert_int_equal(qvr_init(ctx, NULL, need, &vol, &cfg), QVR_ERR_NULL);
        assert_int_equal(qvr_init(ctx, mem, need, NULL, &cfg), QVR_ERR_NULL);
        assert_int_equal(qvr_init(ctx, mem, need, &vol, NULL), QVR_ERR_NULL);
        free(mem);
        free(ctx);
    }
    /* call order, TF, camera, sink */
    size_t need = qvr_mem_required(&vol, &cfg);
    void *mem = malloc(need);
    qvr_context *ctx = calloc(1, qvr_context_size());
    qvr_camera cam = qvr_camera_default();
    qvr_tf_point tf[2] = {tf_point(0, 1, 1, 1, 0), tf_point(255, 1, 1, 1, 1)};
    assert_int_equal(qvr_render(ctx, &cam, sink_ok, NULL, NULL), QVR_ERR_STATE); /* zeroed ctx */
    assert_int_equal(qvr_init(ctx, mem, need, &vol, &cfg), QVR_OK);
    assert_int_equal(qvr_render(ctx, &cam, sink_ok, NULL, NULL), QVR_ERR_STATE); /* no TF yet */
    assert_int_equal(qvr_set_tf(ctx, tf, 0), QVR_ERR_TF);
    assert_int_equal(qvr_set_tf(ctx, NULL, 2), QVR_ERR_NULL);
    assert_int_equal(qvr_set_tf(ctx, tf, QVR_MAX_TF_POINTS + 1), QVR_ERR_TF);
    qvr_tf_point bad[2] = {tf[1], tf[0]}; /* values descending */
    assert_int_equal(qvr_set_tf(ctx, bad, 2), QVR_ERR_TF);
    bad[0] = tf[0], bad[1] = tf[1], bad[1].g = 65537; /* channel above 1 */
    assert_int_equal(qvr_set_tf(ctx, bad, 2), QVR_ERR_TF);
    assert_int_equal(qvr_set_tf(ctx, tf, 2), QVR_OK);
    assert_int_equal(qvr_render(ctx, &cam, NULL, NULL, NULL), QVR_ERR_NULL);
    assert_int_equal(qvr_render(ctx, NULL, sink_ok, NULL, NULL), QVR_ERR_NULL);
    qvr_camera bc = cam;
    bc.projection = QVR_PERSPECTIVE, bc.fov_deg = 65536 / 2; /* 0.5 deg < 1 */
    assert_int_equal(qvr_render(ctx, &bc, sink_ok, NULL, NULL), QVR_ERR_CAMERA);
    bc.fov_deg = 171 * 65536;
    assert_int_equal(qvr_render(ctx, &bc, sink_ok, NULL, NULL), QVR_ERR_CAMERA);
    bc = cam, bc.view_height_r = -65536;
    assert_int_equal(qvr_render(ctx, &bc, sink_ok, NULL, NULL), QVR_ERR_CAMERA);
    bc = cam, bc.distance_r = -65536;
    assert_int_equal(qvr_render(ctx, &bc, sink_ok, NULL, NULL), QVR_ERR_CAMERA);
    assert_int_equal(qvr_render(ctx, &cam, sink_ok, NULL, NULL), QVR_OK);
    /* a sink that aborts on the first strip */
    test_sink s;
    memset(&s, 0, sizeof s);
    s.width = 16, s.height = 16, s.bpp = qvr_pixel_bytes(cfg.format), s.strip_rows = cfg.strip_rows;
    s.pixels = calloc(16 * 16, s.bpp);
    s.abort_after = 1;
    assert_int_equal(qvr_render(ctx, &cam, test_sink_fn, &s, NULL), QVR_ERR_SINK_ABORT);
    assert_int_equal(s.strips, 1); /* no strip after the abort */
    free(s.pixels);
    /* every status has a name */
    for (int st = QVR_OK; st <= QVR_ERR_SINK_ABORT; st++) {
        const char *n = qvr_status_str((qvr_status)st);
        assert_non_null(n);
        assert_true(strlen(n) > 0);
    }
    free(mem);
    free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_constant_box),
        cmocka_unit_test(test_linear_ramp),
        cmocka_unit_test(test_gaussian_blob),
        cmocka_unit_test(test_sabella_box),
        cmocka_unit_test(test_mip),
        cmocka_unit_test(test_leap_changes_nothing),
        cmocka_unit_test(test_rows_and_refinement),
        cmocka_unit_test(test_refinement_smooth),
        cmocka_unit_test(test_ert_changes_nothing_beyond_tolerance),
        cmocka_unit_test(test_f2b_equals_b2f),
        cmocka_unit_test(test_strip_height_invariance),
        cmocka_unit_test(test_prebuilt_blocks),
        cmocka_unit_test(test_pixel_formats),
    };
    return cmocka_run_group_tests_name("test_composite", tests, NULL, NULL);
}
