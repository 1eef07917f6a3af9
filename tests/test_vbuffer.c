/*
 * test_vbuffer.c - the V-buffer (QVR_METHOD_VBUFFER, issue 14) against the cell-scheme ray
 * caster and against the exact reference.
 *
 * The V-buffer integrates the same segments as the ray caster's cell scheme (the same points,
 * values, lengths, in-cell integral and compositor, in each ray's own order), so the tolerance
 * between the two is zero: every case compares bytes, and the pixel-segment count equals the
 * ray caster's segment count.
 *   a. equality over the demo volumes (u8 and u16, anisotropic spacing, zoomed) and brainsmall,
 *      orthographic and perspective, both orders, ert default / 0.5 / never, leaping on and
 *      off, RGB888, RGBA16, RGB565 dithered and GRAY8;
 *   b. equality over 200 random cameras (azimuth, elevation, distance down to inside the
 *      volume, field of view, view height), axis-aligned views among them, on small images;
 *   c. bands (vbuffer_rows 1, 7, whole), strips and two workers give the same bytes;
 *   d. the statistics: pixel-segments = the ray caster's segments, saturated pixels = its early
 *      stops, cells projected and pixel tests plausible, early termination saves work;
 *   e. against ref_render (the exact emission-absorption integral): the cell scheme's own
 *      accuracy, figures printed;
 *   f. refusals: what the V-buffer does not do;
 *   g. the eye inside the volume, on a plane of cells: rays cast instead (fallback), same bytes.
 * Environment: QVR_BRAINSMALL=path (default build/data/brainsmall.den).
 */
#include "test_render_util.h"
#include "test_volumes.h"

#include "io/tf.h"
#include "ref/reference.h"

typedef test_scene vscene;


/* brainsmall with the mri preset; false when it is absent (test_volume_brainsmall). */
static bool scene_brainsmall(vscene *s)
{
    memset(s, 0, sizeof *s);
    s->store = test_volume_brainsmall(&s->vol);
    if (!s->store) return false;
    if (tf_preset("mri", QVR_VOXEL_U8, s->tf, &s->tf_n) != 0) fail_msg("no TF mri");
    snprintf(s->name, sizeof s->name, "brainsmall");
    return true;
}

static void scene_free(vscene *s) { free(s->store); s->store = NULL; }

static const uint16_t test_bg[3] = {16384, 32768, 49152};


/* The V-buffer configuration and its ray-casting twin (cell scheme, same everything else). */
static qvr_render_config vb_cfg(uint32_t W, uint32_t H, qvr_pixel_format fmt, qvr_order order, uint32_t ert)
{
    qvr_render_config c = qvr_config_default(W, H);
    c.method = QVR_METHOD_VBUFFER;
    c.integration = QVR_INTEGRATE_CELL;
    c.format = fmt;
    c.order = order;
    c.ert = ert;
    memcpy(c.background, test_bg, sizeof test_bg);
    return c;
}

static qvr_render_config ray_twin(const qvr_render_config *vb)
{
    qvr_render_config c = *vb;
    c.method = QVR_METHOD_EMISSION_ABSORPTION;
    c.vbuffer_rows = 0;
    return c;
}

static void *render_ok(const vscene *s, const qvr_camera *cam, const qvr_render_config *cfg, qvr_stats *st)
{
    void *img = NULL;
    qvr_stats local;
    qvr_status r = test_render(&s->vol, s->tf, s->tf_n, cam, cfg, &img, st ? st : &local);
    if (r != QVR_OK) fail_msg("%s: method %d: %s", s->name, (int)cfg->method, qvr_status_str(r));
    return img;
}

/* Renders both and compares bytes; returns the number of differing bytes (0 expected) and the
 * two statistics. */
static size_t compare_twins(const vscene *s, const qvr_camera *cam, const qvr_render_config *vb, qvr_stats *svb,
                            qvr_stats *sray, const char *what)
{
    const qvr_render_config rc = ray_twin(vb);
    uint8_t *a = render_ok(s, cam, vb, svb);
    uint8_t *b = render_ok(s, cam, &rc, sray);
    const size_t n = (size_t)vb->width * vb->height * qvr_pixel_bytes(vb->format);
    size_t diff = 0, first = n;
    for (size_t i = 0; i < n; i++)
        if (a[i] != b[i]) {
            if (first == n) first = i;
            diff++;
        }
    if (diff) {
        const size_t bpp = qvr_pixel_bytes(vb->format), px = first / bpp;
        printf("    DIFF %s %s: %zu bytes, first at pixel (%zu, %zu): %u vs %u\n", s->name, what, diff,
               px % vb->width, px / vb->width, a[first], b[first]);
    }
    free(a);
    free(b);
    return diff;
}

/* ---- a. equality over scenes and settings ---- */

typedef struct {
    const char *demo, *tf;
    double az, el;
    double sp[3];
    bool zoom;
} vcase;

static const vcase a_cases[] = {
    {"ml41", "vtk-ramp", 30, 20, {0, 0, 0}, false},
    {"blobs", "vtk-tent", -40, 15, {0, 0, 0}, false},
    {"blobs16", "vtk-tent", -40, 15, {0, 0, 0}, false},
    {"ml41", "vtk-ramp", 30, 20, {1, 1, 1.5}, false},
    {"ml41", "vtk-ramp", 200, -35, {0, 0, 0}, true},
    {"brainsmall", "mri", 110, 10, {0, 0, 0}, false},
};

static bool load_vcase(vscene *s, const vcase *c)
{
    if (strcmp(c->demo, "brainsmall") == 0) return scene_brainsmall(s);
    test_scene_demo(s, c->demo, c->tf);
    if (c->sp[0] > 0)
        for (int a = 0; a < 3; a++) s->vol.spacing[a] = (qvr_q16)llround(c->sp[a] * 65536.0);
    return true;
}

static void test_a_equal(void **state)
{
    (void)state;
    const uint32_t erts[3] = {QVR_ERT_DEFAULT, 32768, 65536};
    const qvr_pixel_format fmts[4] = {QVR_PIXEL_RGB888, QVR_PIXEL_RGBA16, QVR_PIXEL_RGB565, QVR_PIXEL_GRAY8};
    unsigned runs = 0;
    size_t bad = 0;
    for (size_t ci = 0; ci < sizeof a_cases / sizeof a_cases[0]; ci++) {
        vscene s;
        if (!load_vcase(&s, &a_cases[ci])) continue;
        for (int proj = 0; proj < 2; proj++)
            for (int order = 0; order < 2; order++)
                for (int e = 0; e < 3; e++)
                    for (int leap = 0; leap < 2; leap++) {
                        if (order == 1 && e != 2) continue;        /* back to front has no ert */
                        const qvr_pixel_format fmt = fmts[(ci + (size_t)e + (size_t)leap) % 4];
                        qvr_render_config c = vb_cfg(96, 80, fmt, (qvr_order)order, erts[e]);
                        c.leap = leap == 0;
                        c.dither = fmt == QVR_PIXEL_RGB565;
                        qvr_camera cam = test_camera(proj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, a_cases[ci].az,
                                               a_cases[ci].el);
                        if (a_cases[ci].zoom) {
                            if (proj) cam.fov_deg = 15 * 65536;
                            else cam.view_height_r = 65536;
                        }
                        char what[96];
                        snprintf(what, sizeof what, "%s %s ert %u leap %d fmt %d", proj ? "persp" : "ortho",
                                 order ? "b2f" : "f2b", erts[e], c.leap, (int)fmt);
                        qvr_stats sv, sr;
                        bad += compare_twins(&s, &cam, &c, &sv, &sr, what) ? 1 : 0;
                        /* the same segments, the same early stops (with leaping the ray caster
                         * also counts a segment it meets in a transparent block right after a
                         * zero-length cell, which adds nothing: at most as many then) */
                        if ((c.leap ? sv.samples > sr.samples : sv.samples != sr.samples) ||
                            sv.rays_terminated_early != sr.rays_terminated_early)
                            fail_msg("%s %s: pixel-segments %llu vs ray segments %llu, stops %u vs %u", s.name,
                                     what, (unsigned long long)sv.samples, (unsigned long long)sr.samples,
                                     sv.rays_terminated_early, sr.rays_terminated_early);
                        runs++;
                    }
        scene_free(&s);
    }
    printf("fig a: %u scene configurations, %zu differ from the cell-scheme ray caster\n", runs, bad);
    assert_int_equal(bad, 0);
}

/* ---- b. random cameras ---- */

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

static void test_b_random_cameras(void **state)
{
    (void)state;
    vscene s[2];
    test_scene_demo(&s[0], "ml41", "vtk-ramp");
    test_scene_demo(&s[1], "blobs16", "vtk-tent");
    unsigned runs = 0, fallback_frames = 0;
    uint64_t fallback = 0, rays = 0;
    size_t bad = 0;
    for (int i = 0; i < 200; i++) {
        const vscene *sc = &s[i & 1];
        const bool persp = (i % 3) != 0;
        double az = rnd() * 360 - 180, el = rnd() * 180 - 90;
        if (i % 10 == 0) { az = 90.0 * (i / 10 % 4); el = 0; }      /* axis-aligned views */
        if (i % 10 == 5) { az = 45.0 * (i / 10 % 8); el = i % 20 == 5 ? 90 : -45; }
        qvr_camera cam = test_camera(persp ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, az, el);
        if (persp) {
            cam.fov_deg = (qvr_q16)llround((10 + rnd() * 100) * 65536.0);
            /* from far away down to inside the volume (distance below R) */
            if (i % 4 == 1) cam.distance_r = (qvr_q16)llround((0.2 + rnd() * 3.0) * 65536.0);
        } else {
            cam.view_height_r = (qvr_q16)llround((0.5 + rnd() * 2.5) * 65536.0);
        }
        const uint32_t W = 24 + (uint32_t)(rnd() * 40), H = 20 + (uint32_t)(rnd() * 40);
        qvr_render_config c = vb_cfg(W, H, (i & 2) ? QVR_PIXEL_RGBA16 : QVR_PIXEL_RGB888,
                                     (i % 5 == 4) ? QVR_ORDER_BACK_TO_FRONT : QVR_ORDER_FRONT_TO_BACK,
                                     (i % 7 == 3) ? 65536 : QVR_ERT_DEFAULT);
        char what[128];
        snprintf(what, sizeof what, "#%d %s az %d el %d dist %d fov %d (raw Q16.16) %ux%u order %d", i,
                 persp ? "persp" : "ortho", cam.azimuth_deg, cam.elevation_deg, cam.distance_r, cam.fov_deg, W, H,
                 (int)c.order);
        c.leap = (i & 4) != 0;
        qvr_stats sv, sr;
        bad += compare_twins(sc, &cam, &c, &sv, &sr, what) ? 1 : 0;
        if (c.leap ? sv.samples > sr.samples : sv.samples != sr.samples)
            fail_msg("%s: pixel-segments %llu vs %llu", what, (unsigned long long)sv.samples,
                     (unsigned long long)sr.samples);
        fallback += sv.fallback_rays;
        rays += sv.rays_cast + sv.fallback_rays;
        fallback_frames += sv.fallback_rays > 0;
        runs++;
    }
    printf("fig b: %u random cameras, %zu differ; fallback rays %llu of %llu (%u frames)\n", runs, bad,
           (unsigned long long)fallback, (unsigned long long)rays, fallback_frames);
    scene_free(&s[0]);
    scene_free(&s[1]);
    assert_int_equal(bad, 0);
}

/* ---- c. bands, strips and workers ---- */

/* Two workers on one context, rows [0, split) and [split, H). */
static uint8_t *render_two_workers(const vscene *s, const qvr_camera *cam, const qvr_render_config *cfg,
                                   uint32_t split)
{
    const size_t need = qvr_mem_required(&s->vol, cfg);
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    assert_non_null(mem);
    assert_non_null(ctx);
    assert_int_equal(qvr_init(ctx, mem, need, &s->vol, cfg), QVR_OK);
    assert_int_equal(qvr_set_tf(ctx, s->tf, s->tf_n), QVR_OK);
    test_rows_sink w = {calloc((size_t)cfg->width * cfg->height, qvr_pixel_bytes(cfg->format)), cfg->width,
                        qvr_pixel_bytes(cfg->format)};
    const size_t wb = qvr_worker_mem_required(cfg);
    void *wm = malloc(wb);
    assert_non_null(wm);
    assert_int_equal(qvr_render_rows(ctx, cam, 0, split, wm, wb, test_rows_sink_fn, &w, NULL), QVR_OK);
    assert_int_equal(qvr_render_rows(ctx, cam, split, cfg->height, wm, wb, test_rows_sink_fn, &w, NULL), QVR_OK);
    free(wm);
    free(mem);
    free(ctx);
    return w.img;
}

static void test_c_bands(void **state)
{
    (void)state;
    vscene s;
    test_scene_demo(&s, "blobs", "vtk-tent");
    for (int proj = 0; proj < 2; proj++) {
        const qvr_camera cam = test_camera(proj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, 25, 35);
        qvr_render_config c = vb_cfg(70, 53, QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK, QVR_ERT_DEFAULT);
        uint8_t *whole = render_ok(&s, &cam, &c, NULL);
        const size_t n = (size_t)70 * 53 * 3;
        const uint32_t bands[3] = {1, 7, 53};
        const uint32_t strips[3] = {1, 5, 53};
        uint64_t tests[3], cells[3];
        for (int b = 0; b < 3; b++) {
            qvr_render_config cb = c;
            cb.vbuffer_rows = bands[b];
            cb.strip_rows = strips[b];
            qvr_stats st;
            uint8_t *img = render_ok(&s, &cam, &cb, &st);
            assert_memory_equal(img, whole, n);
            tests[b] = st.pixel_tests;
            cells[b] = st.cells_visited;
            free(img);
        }
        printf("fig c: %s: bands of 1, 7, 53 rows give the same bytes; cells projected %llu, %llu, %llu "
               "(once per band its block reaches), pixel tests %llu each\n",
               proj ? "persp" : "ortho", (unsigned long long)cells[0], (unsigned long long)cells[1],
               (unsigned long long)cells[2], (unsigned long long)tests[2]);
        /* a cell's rectangle is clipped to each band, so the (cell, pixel) pairs are the same
         * however the rows are cut; the projections are repeated per band */
        assert_true(cells[0] > cells[1] && cells[1] > cells[2]);
        assert_true(tests[0] == tests[2] && tests[1] == tests[2]);
        qvr_render_config cw = c;
        cw.vbuffer_rows = 9;
        uint8_t *two = render_two_workers(&s, &cam, &cw, 30);
        assert_memory_equal(two, whole, n);
        free(two);
        free(whole);
    }
    scene_free(&s);
}

/* ---- d. statistics ---- */

static void test_d_stats(void **state)
{
    (void)state;
    vscene s;
    test_scene_demo(&s, "ml41", "vtk-ramp");
    const qvr_camera cam = test_camera(QVR_ORTHOGRAPHIC, 30, 20);
    qvr_render_config never = vb_cfg(128, 128, QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK, 65536);
    qvr_render_config early = never;
    early.ert = 16384;                                       /* stop at opacity 0.25 */
    qvr_stats a, b;
    free(render_ok(&s, &cam, &never, &a));
    free(render_ok(&s, &cam, &early, &b));
    printf("fig d: ml41 128x128: cells projected %llu, pixel tests %llu, pixel-segments %llu "
           "(%.2f per test), blocks skipped %llu; ert 0.25: %u pixels saturated, segments %llu\n",
           (unsigned long long)a.cells_visited, (unsigned long long)a.pixel_tests, (unsigned long long)a.samples,
           (double)a.samples / (double)a.pixel_tests, (unsigned long long)a.blocks_leapt, b.rays_terminated_early,
           (unsigned long long)b.samples);
    /* every pixel-segment comes from a test; a projected cell tests at least one pixel */
    assert_true(a.samples <= a.pixel_tests && a.cells_visited <= a.pixel_tests && a.cells_visited > 0);
    /* 40^3 cells at most */
    assert_true(a.cells_visited <= 40u * 40u * 40u);
    assert_int_equal(a.rays_terminated_early, 0);
    assert_true(b.rays_terminated_early > 0 && b.samples < a.samples);
    assert_int_equal(a.fallback_rays, 0);                  /* orthographic: never */
    scene_free(&s);
}

/* ---- e. against the exact reference ---- */

static void test_e_reference(void **state)
{
    (void)state;
    vscene s;
    test_scene_demo(&s, "blobs", "vtk-tent");
    for (int proj = 0; proj < 2; proj++) {
        const qvr_camera cam = test_camera(proj ? QVR_PERSPECTIVE : QVR_ORTHOGRAPHIC, -40, 15);
        qvr_render_config c = vb_cfg(96, 80, QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK, 65536);
        uint8_t *img = render_ok(&s, &cam, &c, NULL);
        qvr_render_config rc = ray_twin(&c);
        double *ref = malloc((size_t)96 * 80 * 4 * sizeof *ref);
        assert_non_null(ref);
        ref_options ro = {1e-5, 0, 0, NULL};
        assert_int_equal(ref_render(&s.vol, s.tf, s.tf_n, &cam, &rc, ref, &ro), QVR_OK);
        double mx = 0, se = 0;
        for (size_t i = 0; i < (size_t)96 * 80; i++)
            for (int ch = 0; ch < 3; ch++) {
                const double x = ref[4 * i + ch] + test_bg[ch] / 65535.0 * (1.0 - ref[4 * i + 3]);
                const double d = fabs(img[3 * i + ch] - 255.0 * x);
                if (d > mx) mx = d;
                se += d * d;
            }
        const double rmse = sqrt(se / (96.0 * 80 * 3));
        printf("fig e: blobs %s: V-buffer against the exact integral: max %.2f LSB8, RMSE %.3f\n",
               proj ? "persp" : "ortho", mx, rmse);
        /* The cell scheme's own error (the V-buffer's bytes are the cell ray caster's): the
         * linear in-cell interpolant against the trilinear field's curvature, which
         * tests/test_render.c bounds by 5.0 LSB8 on its 128x128 orthographic blobs; at this
         * resolution a perspective silhouette pixel reaches 7.5. RMSE 0.5: rounding (0.29)
         * and the curvature error in quadrature. */
        assert_true(mx <= 8.0);
        assert_true(rmse <= 0.5);
        free(ref);
        free(img);
    }
    scene_free(&s);
}

/* ---- g. the eye inside the volume: rays that do not follow the order ---- */

/* The eye at the centre of ml41 (41^3: the centre 20.0 lies on a plane of cells on every axis)
 * and off it: every ray starts at the eye. Back to front, the rays moving up an axis from the
 * plane through the eye end their backward walks within rounding of that plane, on either side
 * of it: they are cast as rays (fallback_rays), and the image must still be the ray caster's. */
static void test_g_eye_inside(void **state)
{
    (void)state;
    vscene s;
    test_scene_demo(&s, "ml41", "vtk-ramp");
    const double views[3][2] = {{0, 0}, {90, 0}, {33, 21}};
    uint32_t fb[2] = {0, 0};
    for (int v = 0; v < 3; v++)
        for (int order = 0; order < 2; order++) {
            qvr_camera cam = test_camera(QVR_PERSPECTIVE, views[v][0], views[v][1]);
            cam.distance_r = v == 2 ? 16384 : 1;           /* 0.25 R from the centre, or at it */
            cam.fov_deg = 90 * 65536;
            qvr_render_config c = vb_cfg(45, 37, QVR_PIXEL_RGBA16, (qvr_order)order, QVR_ERT_DEFAULT);
            qvr_stats sv, sr;
            char what[64];
            snprintf(what, sizeof what, "eye inside view %d order %d", v, order);
            assert_int_equal(compare_twins(&s, &cam, &c, &sv, &sr, what), 0);
            fb[order] += sv.fallback_rays;
            /* the cells behind the eye, and those cut by its plane outside the view's frustum,
             * are culled: without that every one of them tested the whole frame (4 000 pairs per
             * segment); with it about 2 */
            if (sv.pixel_tests > 8 * sv.samples + 1000)
                fail_msg("%s: %llu pixel tests for %llu pixel-segments", what, (unsigned long long)sv.pixel_tests,
                         (unsigned long long)sv.samples);
        }
    printf("fig g: eye inside ml41: fallback rays f2b %u, b2f %u (of 3 x %u pixels)\n", fb[0], fb[1], 45u * 37u);
    assert_true(fb[1] > 0);                                 /* the path is exercised */
    scene_free(&s);
}

/* ---- f. refusals ---- */

static void test_f_refusals(void **state)
{
    (void)state;
    uint8_t vox[27] = {0};
    vox[13] = 200;
    const qvr_volume v = {vox, QVR_VOXEL_U8, 3, 3, 3, {65536, 65536, 65536}, NULL};
    const qvr_render_config ok = vb_cfg(16, 16, QVR_PIXEL_RGB888, QVR_ORDER_FRONT_TO_BACK, QVR_ERT_DEFAULT);
    assert_true(qvr_mem_required(&v, &ok) > 0);
    qvr_render_config c;
    c = ok; c.integration = QVR_INTEGRATE_UNIFORM;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.integration = QVR_INTEGRATE_PREINT;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.step = 32768;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.refine_tol = 65536;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.vbuffer_rows = 17;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.method = QVR_METHOD_EMISSION_ABSORPTION; c.vbuffer_rows = 4;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.shade = true;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.format = QVR_PIXEL_SABELLA_Q;
    assert_int_equal(qvr_mem_required(&v, &c), 0);
    c = ok; c.vbuffer_rows = 4;
    /* a band of 4 rows needs 4 rows of pixels, not 16 */
    assert_true(qvr_worker_mem_required(&c) < qvr_worker_mem_required(&ok));
    assert_true(qvr_worker_mem_required(&c) >= (size_t)4 * 16 * QVR_VBUFFER_PIXEL_BYTES);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_a_equal),     cmocka_unit_test(test_b_random_cameras),
        cmocka_unit_test(test_c_bands),     cmocka_unit_test(test_d_stats),
        cmocka_unit_test(test_e_reference), cmocka_unit_test(test_f_refusals),
        cmocka_unit_test(test_g_eye_inside),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
