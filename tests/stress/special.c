/*
 * special.c - the campaign's fixed tests: the API under bad arguments, the exp and -ln tables at
 * their edges, long DDA rays (drift and end point), random DDA rays against a brute-force
 * enumeration, and the "no holes" constant-density boxes.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "qvr_dda.h"
#include "qvr_fixed.h"
#include "qvr_tables.h"
#include "rng.h"
#include "stress.h"

static int fails;

#define EXPECT(cond, ...) do { if (!(cond)) { fails++; printf("FAIL %s:%d: ", __FILE__, __LINE__); \
    printf(__VA_ARGS__); printf("\n"); } } while (0)

/* ------------------------------------------------------------------------------------------ */
/* API under bad arguments: each call returns its documented status (qvr.h), and with exactly
 * sized heap buffers ASan sees any write outside them. */

static bool count_sink(void *user, uint32_t y0, uint32_t rows, const void *px, size_t stride)
{
    (void)y0; (void)rows; (void)px; (void)stride;
    (*(int *)user)++;
    return true;
}

static bool abort_sink(void *user, uint32_t y0, uint32_t rows, const void *px, size_t stride)
{
    (void)y0; (void)rows; (void)px; (void)stride;
    (*(int *)user)++;
    return false;
}

typedef struct {
    uint8_t vox[27];
    qvr_volume vol;
    qvr_render_config cfg;
    qvr_camera cam;
    qvr_tf_point tf[2];
} api_scene;

static void api_default(api_scene *a)
{
    for (int i = 0; i < 27; i++) a->vox[i] = (uint8_t)(i * 9);
    a->vol = (qvr_volume){a->vox, QVR_VOXEL_U8, 3, 3, 3, {65536, 65536, 65536}};
    a->cfg = qvr_config_default(4, 4);
    a->cfg.format = QVR_PIXEL_RGBA16;
    a->cam = qvr_camera_default();
    a->tf[0] = (qvr_tf_point){0, 65536, 0, 0, 0};
    a->tf[1] = (qvr_tf_point){255 << 8, 0, 0, 65536, 30000};
}

/* init + set_tf + render with exact-size buffers; returns the first non-OK status */
static qvr_status api_run(const api_scene *a, qvr_sink_fn sink, int *calls)
{
    size_t need = qvr_mem_required(&a->vol, &a->cfg);
    if (need == 0) {
        /* invalid arguments: qvr_init must say which */
        qvr_context *ctx = malloc(sizeof *ctx);
        void *mem = malloc(64);
        qvr_status s = qvr_init(ctx, mem, 64, &a->vol, &a->cfg);
        free(mem);
        free(ctx);
        return s == QVR_OK ? QVR_ERR_PARAM : s;
    }
    qvr_context *ctx = malloc(qvr_context_size());
    void *mem = malloc(need);
    qvr_status s = qvr_init(ctx, mem, need, &a->vol, &a->cfg);
    if (s == QVR_OK) s = qvr_set_tf(ctx, a->tf, 2);
    if (s == QVR_OK) s = qvr_render(ctx, &a->cam, sink, calls, NULL);
    free(mem);
    free(ctx);
    return s;
}

int stress_test_api(bool verbose)
{
    fails = 0;
    api_scene a;
    int calls = 0;
    api_default(&a);
    {
        uint32_t want = (a.cfg.height + a.cfg.strip_rows - 1) / a.cfg.strip_rows;
        EXPECT(api_run(&a, count_sink, &calls) == QVR_OK && calls == (int)want, "valid scene: %u strips expected, got %d", want, calls);
    }

    /* image size */
    api_default(&a); a.cfg.width = 0;
    EXPECT(qvr_mem_required(&a.vol, &a.cfg) == 0, "mem_required of a 0-wide image must be 0");
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_IMAGE_SIZE, "width 0 -> QVR_ERR_IMAGE_SIZE");
    api_default(&a); a.cfg.height = 0; a.cfg.strip_rows = 0;
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_IMAGE_SIZE, "height 0 -> QVR_ERR_IMAGE_SIZE");
    api_default(&a); a.cfg.width = QVR_MAX_IMAGE_DIM + 1;
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_IMAGE_SIZE, "width above max -> QVR_ERR_IMAGE_SIZE");
    /* strips */
    api_default(&a); a.cfg.strip_rows = 0;
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_STRIP, "strip 0 -> QVR_ERR_STRIP");
    api_default(&a); a.cfg.strip_rows = 5;
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_STRIP, "strip taller than the image -> QVR_ERR_STRIP");
    api_default(&a); a.cfg.strip_rows = 3; calls = 0;
    EXPECT(api_run(&a, count_sink, &calls) == QVR_OK && calls == 2, "strip 3 of 4 rows: 2 strips, got %d", calls);
    /* format */
    api_default(&a); a.cfg.format = (qvr_pixel_format)17;
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_FORMAT, "unknown format -> QVR_ERR_FORMAT");
    EXPECT(qvr_pixel_bytes((qvr_pixel_format)17) == 0, "qvr_pixel_bytes(unknown) == 0");
    /* volume */
    api_default(&a); a.vol.nx = 0;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_DIMS, "0 voxels -> QVR_ERR_DIMS");
    EXPECT(api_run(&a, count_sink, &calls) == QVR_ERR_DIMS, "init with 0 voxels -> QVR_ERR_DIMS");
    api_default(&a); a.vol.nz = QVR_MAX_DIM + 1;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_DIMS, "dim above max -> QVR_ERR_DIMS");
    api_default(&a); a.vol.spacing[1] = 0;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_SPACING, "spacing 0 -> QVR_ERR_SPACING");
    api_default(&a); a.vol.spacing[2] = -65536;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_SPACING, "negative spacing -> QVR_ERR_SPACING");
    api_default(&a); a.vol.spacing[0] = (QVR_MAX_SPACING + 1) * 65536;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_SPACING, "spacing above max -> QVR_ERR_SPACING");
    api_default(&a); a.vol.type = (qvr_voxel_type)9;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_VOXEL_TYPE, "voxel type 9 -> QVR_ERR_VOXEL_TYPE");
    api_default(&a); a.vol.voxels = NULL;
    EXPECT(qvr_volume_check(&a.vol) == QVR_ERR_NULL, "NULL voxels -> QVR_ERR_NULL");
    EXPECT(qvr_volume_check(NULL) == QVR_ERR_NULL, "NULL volume -> QVR_ERR_NULL");
    /* parameters */
    struct { const char *what; int field; int32_t value; } bad[] = {
        {"step below 1/1024", 0, 63}, {"step above 4", 0, 262145}, {"ert 0", 1, 0},
        {"ert above 1", 1, 65537}, {"gamma below 0.1", 2, 6553}, {"gamma above 8", 2, 8 * 65536 + 1},
        {"tau below 1e-3", 3, 65}, {"tau above 1e3", 3, 1000 * 65536 + 1}, {"method 7", 4, 7},
        {"integration 5", 5, 5}, {"order 3", 6, 3}, {"unit distance below 1/16", 7, 4095},
        {"unit distance above 1024", 7, 1024 * 65536 + 1}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        api_default(&a);
        switch (bad[i].field) {
        case 0: a.cfg.step = bad[i].value; break;
        case 1: a.cfg.ert = (uint32_t)bad[i].value; break;
        case 2: a.cfg.method = QVR_METHOD_SABELLA; a.cfg.sabella_gamma = bad[i].value; break;
        case 3: a.cfg.method = QVR_METHOD_SABELLA; a.cfg.sabella_tau = bad[i].value; break;
        case 4: a.cfg.method = (qvr_method)bad[i].value; break;
        case 5: a.cfg.integration = (qvr_integration)bad[i].value; break;
        case 6: a.cfg.order = (qvr_order)bad[i].value; break;
        default: a.cfg.unit_distance = bad[i].value; break;
        }
        qvr_status s = api_run(&a, count_sink, &calls);
        EXPECT(s == QVR_ERR_PARAM, "%s -> QVR_ERR_PARAM, got %d (%s)", bad[i].what, (int)s, qvr_status_str(s));
    }
    /* camera */
    struct { const char *what; int field; int32_t value; qvr_projection proj; } badcam[] = {
        {"fov below 1", 0, 65535, QVR_PERSPECTIVE}, {"fov above 170", 0, 170 * 65536 + 1, QVR_PERSPECTIVE},
        {"negative distance (eye behind the target)", 1, -65536, QVR_PERSPECTIVE},
        {"negative view height", 2, -1, QVR_ORTHOGRAPHIC},
        {"negative distance, ortho", 1, -1, QVR_ORTHOGRAPHIC}};
    for (size_t i = 0; i < sizeof badcam / sizeof badcam[0]; i++) {
        api_default(&a);
        a.cam.projection = badcam[i].proj;
        if (badcam[i].field == 0) a.cam.fov_deg = badcam[i].value;
        else if (badcam[i].field == 1) a.cam.distance_r = badcam[i].value;
        else a.cam.view_height_r = badcam[i].value;
        qvr_status s = api_run(&a, count_sink, &calls);
        EXPECT(s == QVR_ERR_CAMERA, "%s -> QVR_ERR_CAMERA, got %d (%s)", badcam[i].what, (int)s, qvr_status_str(s));
    }
    api_default(&a); a.cam.projection = (qvr_projection)4;
    {
        qvr_status s = api_run(&a, count_sink, &calls);
        EXPECT(s == QVR_ERR_CAMERA || s == QVR_ERR_PARAM, "unknown projection -> CAMERA or PARAM, got %d", (int)s);
    }
    /* the eye (almost) at the target: the smallest positive distance; the view direction is still
     * defined by the angles, so OK is allowed, and so is QVR_ERR_CAMERA; nothing else */
    for (int proj = 0; proj < 2; proj++) {
        api_default(&a); a.cam.projection = (qvr_projection)proj; a.cam.distance_r = 1;
        qvr_status s = api_run(&a, count_sink, &calls);
        EXPECT(s == QVR_OK || s == QVR_ERR_CAMERA, "distance 2^-16 R (%s) -> OK or CAMERA, got %d",
               proj ? "perspective" : "ortho", (int)s);
        if (verbose) printf("api: distance 2^-16 R %s -> %s\n", proj ? "persp" : "ortho", qvr_status_str(s));
    }
    /* transfer function */
    {
        api_default(&a);
        size_t need = qvr_mem_required(&a.vol, &a.cfg);
        qvr_context *ctx = malloc(qvr_context_size());
        void *mem = malloc(need);
        /* too little memory, NULLs */
        EXPECT(qvr_init(ctx, mem, need - 1, &a.vol, &a.cfg) == QVR_ERR_MEM, "mem_required - 1 bytes -> QVR_ERR_MEM");
        EXPECT(qvr_init(ctx, NULL, need, &a.vol, &a.cfg) == QVR_ERR_NULL, "NULL mem -> QVR_ERR_NULL");
        EXPECT(qvr_init(NULL, mem, need, &a.vol, &a.cfg) == QVR_ERR_NULL, "NULL ctx -> QVR_ERR_NULL");
        EXPECT(qvr_init(ctx, mem, need, NULL, &a.cfg) == QVR_ERR_NULL, "NULL volume -> QVR_ERR_NULL");
        EXPECT(qvr_init(ctx, mem, need, &a.vol, NULL) == QVR_ERR_NULL, "NULL config -> QVR_ERR_NULL");
        /* call order: a context that was never initialised */
        memset(ctx, 0, qvr_context_size());
        EXPECT(qvr_set_tf(ctx, a.tf, 2) == QVR_ERR_STATE, "set_tf before init -> QVR_ERR_STATE");
        EXPECT(qvr_render(ctx, &a.cam, count_sink, &calls, NULL) == QVR_ERR_STATE, "render before init -> QVR_ERR_STATE");
        EXPECT(qvr_init(ctx, mem, need, &a.vol, &a.cfg) == QVR_OK, "init");
        EXPECT(qvr_render(ctx, &a.cam, count_sink, &calls, NULL) == QVR_ERR_STATE, "render before set_tf -> QVR_ERR_STATE");
        EXPECT(qvr_set_tf(ctx, a.tf, 0) == QVR_ERR_TF, "0 TF points -> QVR_ERR_TF");
        EXPECT(qvr_set_tf(ctx, a.tf, QVR_MAX_TF_POINTS + 1) == QVR_ERR_TF, "too many TF points -> QVR_ERR_TF");
        EXPECT(qvr_set_tf(ctx, NULL, 2) == QVR_ERR_NULL, "NULL TF -> QVR_ERR_NULL");
        qvr_tf_point t2[2] = {a.tf[1], a.tf[0]};
        EXPECT(qvr_set_tf(ctx, t2, 2) == QVR_ERR_TF, "descending TF values -> QVR_ERR_TF");
        t2[0] = a.tf[0]; t2[1] = a.tf[1]; t2[1].g = 65537;
        EXPECT(qvr_set_tf(ctx, t2, 2) == QVR_ERR_TF, "TF channel above 1 -> QVR_ERR_TF");
        EXPECT(qvr_set_tf(ctx, a.tf, 2) == QVR_OK, "set_tf");
        EXPECT(qvr_render(ctx, &a.cam, NULL, &calls, NULL) == QVR_ERR_NULL, "NULL sink -> QVR_ERR_NULL");
        EXPECT(qvr_render(ctx, NULL, count_sink, &calls, NULL) == QVR_ERR_NULL, "NULL camera -> QVR_ERR_NULL");
        calls = 0;
        EXPECT(qvr_render(ctx, &a.cam, abort_sink, &calls, NULL) == QVR_ERR_SINK_ABORT && calls == 1,
               "sink returning false -> QVR_ERR_SINK_ABORT after 1 call (%d)", calls);
        free(mem);
        free(ctx);
    }
    for (int s = 0; s <= (int)QVR_ERR_SINK_ABORT + 1; s++)
        EXPECT(qvr_status_str((qvr_status)s) != NULL, "qvr_status_str(%d) is NULL", s);
    printf("stress-api: %s (%d failure(s))\n", fails ? "FAIL" : "ok", fails);
    return fails;
}

/* ------------------------------------------------------------------------------------------ */
/* exp(-x) and -ln(x) tables at their edges */

int stress_test_exp(bool full, bool verbose)
{
    fails = 0;
    (void)verbose;
    EXPECT(qvr_exp_neg_uq26(0) == QVR_UQ31_ONE, "exp(0) = %u, not 2^31", qvr_exp_neg_uq26(0));
    double maxerr = 0;
    uint32_t prev = QVR_UQ31_ONE, worst_x = 0;
    /* monotone over the whole domain up to the clamp and a bit beyond; error vs double on a
     * stride (and densely near 0 and the clamp) */
    uint64_t stride = full ? 1 : 61;
    uint64_t xend = (uint64_t)QVR_EXP_X_MAX_UQ26 + (1u << 22);
    int nonmono = 0;
    for (uint64_t x = 0; x < xend; x += (x < (1u << 20) || x + (1u << 20) > QVR_EXP_X_MAX_UQ26) ? 1 : stride) {
        uint32_t y = qvr_exp_neg_uq26((uint32_t)x);
        if (y > prev && nonmono++ < 3) {
            /* find the exact step */
            uint64_t xs = x;
            while (xs > 0 && qvr_exp_neg_uq26((uint32_t)(xs - 1)) >= y) xs--;
            EXPECT(0, "exp not monotone: exp(%llu) = %u < exp(%llu) = %u (x = %.9f)", (unsigned long long)xs - 1,
                   qvr_exp_neg_uq26((uint32_t)(xs - 1)), (unsigned long long)xs, qvr_exp_neg_uq26((uint32_t)xs),
                   xs / 67108864.0);
        }
        if (y > QVR_UQ31_ONE) EXPECT(0, "exp above 1 at %llu", (unsigned long long)x);
        prev = y;
        if ((x & 15) == 0 || x < (1u << 20) || x + (1u << 20) > QVR_EXP_X_MAX_UQ26) {
            double want = x >= QVR_EXP_X_MAX_UQ26 ? 0 : exp(-(double)x / 67108864.0) * 2147483648.0;
            double e = fabs(y - want);
            if (x >= QVR_EXP_X_MAX_UQ26) e = fabs((double)y); /* beyond the clamp: exactly 0 */
            if (e > maxerr) { maxerr = e; worst_x = (uint32_t)x; }
        }
    }
    if (nonmono > 3) fails += nonmono - 3;
    EXPECT(maxerr <= QVR_EXP_MAX_ERR_LSB + 0.5, "exp error %.2f LSB at x = %u > stated %d", maxerr, worst_x,
           QVR_EXP_MAX_ERR_LSB);
    /* the clamp: 0 from QVR_EXP_X_MAX on, and the value just below it is below 2^-34 */
    for (uint64_t x = QVR_EXP_X_MAX_UQ26; x <= 0xFFFFFFFFull; x += 65521)
        if (qvr_exp_neg_uq26((uint32_t)x) != 0) { EXPECT(0, "exp(%llu) != 0 beyond the clamp", (unsigned long long)x); break; }
    EXPECT(qvr_exp_neg_uq26(0xFFFFFFFFu) == 0, "exp(max) != 0");
    EXPECT(qvr_exp_neg_uq26(QVR_EXP_X_MAX_UQ26 - 1) <= 1, "exp just below the clamp = %u",
           qvr_exp_neg_uq26(QVR_EXP_X_MAX_UQ26 - 1));
    /* -ln over its whole domain */
    double lmax = 0;
    uint32_t lprev = 0xFFFFFFFFu;
    for (uint32_t x = 1; x <= 65536; x++) {
        uint32_t y = qvr_neglog_uq16(x);
        double want = -log(x / 65536.0) * 67108864.0;
        double e = fabs(y - want);
        if (e > lmax) lmax = e;
        if (y > lprev) { EXPECT(0, "-ln not monotone at %u", x); break; }
        lprev = y;
    }
    EXPECT(lmax <= QVR_NEGLOG_MAX_ERR_LSB + 0.5, "-ln error %.2f LSB > stated %d", lmax, QVR_NEGLOG_MAX_ERR_LSB);
    printf("stress-exp: %s: exp max error %.3f LSB of 2^-31 (stated %d) at x=%u, clamp at %u; -ln max error %.3f LSB of 2^-26 (stated %d)%s\n",
           fails ? "FAIL" : "ok", maxerr, QVR_EXP_MAX_ERR_LSB, worst_x, QVR_EXP_X_MAX_UQ26, lmax,
           QVR_NEGLOG_MAX_ERR_LSB, full ? "; every x checked for monotonicity" : "");
    return fails;
}

/* ------------------------------------------------------------------------------------------ */
/* DDA: exact enumeration in double (the quantised direction taken as exact) */

typedef struct { int cell[3]; double t0, t1; } ref_seg;

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Brute force: all plane crossings in (0, tlen), sorted; a cell per interval (its midpoint). */
static int brute_cells(const double p[3], const double d[3], double tlen, const uint32_t n[3],
                       ref_seg *out, int cap)
{
    if (n[0] < 2 || n[1] < 2 || n[2] < 2) return 0;   /* no cells (qvr_dda.h) */
    int nt = 0;
    double *ts = malloc(sizeof(double) * (size_t)(n[0] + n[1] + n[2] + 8));
    ts[nt++] = 0;
    for (int a = 0; a < 3; a++) {
        if (d[a] == 0) continue;
        for (uint32_t k = 1; k + 1 < n[a]; k++) {
            double t = (k - p[a]) / d[a];
            if (t > 0 && t < tlen) ts[nt++] = t;
        }
    }
    ts[nt++] = tlen;
    qsort(ts, (size_t)nt, sizeof(double), cmp_d);
    int ns = 0;
    for (int i = 0; i + 1 < nt; i++) {
        if (ts[i + 1] - ts[i] < 1e-9) continue;
        double tm = 0.5 * (ts[i] + ts[i + 1]);
        ref_seg s;
        for (int a = 0; a < 3; a++) {
            double x = p[a] + tm * d[a];
            int c = (int)floor(x);
            if (c > (int)n[a] - 2) c = (int)n[a] - 2;
            if (c < 0) c = 0;
            s.cell[a] = c;
        }
        s.t0 = ts[i]; s.t1 = ts[i + 1];
        if (ns < cap) out[ns] = s;
        ns++;
    }
    free(ts);
    return ns;
}

/* One ray through the DDA against the brute force: returns the number of problems; reports the
 * largest drift of the DDA's Q16.32 crossing parameter from the exact one, in 2^-32 units. */
static int dda_ray(const int32_t p_in[3], const int32_t dir[3], int32_t t_len, const uint32_t n[3],
                   double *drift_q32, double *end_err, int *ncells, bool verbose, const char *what)
{
    int bad = 0;
    double p[3], d[3];
    for (int a = 0; a < 3; a++) { p[a] = p_in[a] / 65536.0; d[a] = dir[a] / 1073741824.0; }
    double tlen = t_len / 65536.0;
    int cap = (int)(n[0] + n[1] + n[2] + 8);
    ref_seg *rs = malloc(sizeof(ref_seg) * (size_t)cap);
    int nref = brute_cells(p, d, tlen, n, rs, cap);
    qvr_dda dda;
    qvr_dda_init(&dda, p_in, dir, t_len, n);
    qvr_dda_segment seg;
    int k = 0;
    int32_t prev_t1 = 0;
    double sum = 0, drift = 0;
    while (qvr_dda_next(&dda, &seg)) {
        if (seg.t0 != prev_t1) { if (!bad++ && verbose) printf("  %s: segment %d starts at %d, previous ended at %d\n", what, k, seg.t0, prev_t1); }
        if (seg.t1 <= seg.t0) bad++;
        prev_t1 = seg.t1;
        sum += (seg.t1 - seg.t0) / 65536.0;
        /* the DDA's own crossing parameter (Q16.32) vs the exact one at this crossing */
        if (k < nref) {
            double exact_t1 = rs[k].t1;
            double got = (double)dda.t_cur / 4294967296.0;
            if (!dda.done && k + 1 < nref) {
                double dr = fabs(got - exact_t1) * 4294967296.0;
                if (dr > drift) drift = dr;
            }
            if (memcmp(seg.cell, rs[k].cell, sizeof seg.cell) != 0) {
                /* a cell boundary within rounding of a crossing (ties at corners) is fine only if
                 * the exact segment is shorter than the Q16.16 resolution */
                if (rs[k].t1 - rs[k].t0 > 4.0 / 65536) {
                    if (!bad++ && verbose)
                        printf("  %s: segment %d cell %d,%d,%d, exact %d,%d,%d (t %.6f..%.6f)\n", what, k,
                               seg.cell[0], seg.cell[1], seg.cell[2], rs[k].cell[0], rs[k].cell[1],
                               rs[k].cell[2], rs[k].t0, rs[k].t1);
                }
            }
        }
        k++;
    }
    /* segment counts may differ by the sub-LSB segments at exact corner crossings */
    int tiny = 0;
    for (int i = 0; i < nref; i++) if (rs[i].t1 - rs[i].t0 <= 4.0 / 65536) tiny++;
    if (k < nref - tiny || k > nref) {
        if (!bad++ && verbose) printf("  %s: %d segments, exact %d (%d tiny)\n", what, k, nref, tiny);
    }
    /* lengths add up: the last segment ends at t_len unless the ray left the grid */
    double exact_len = nref ? rs[nref - 1].t1 : 0;
    double e = fabs(sum - exact_len);
    if (e > 2.0 / 65536) { if (!bad++ && verbose) printf("  %s: lengths sum to %.8f, chord %.8f\n", what, sum, exact_len); }
    if (drift_q32) *drift_q32 = drift;
    if (end_err) {
        /* end point p_in + t_end * dir against the exact end point (exact dir, exact length) */
        double ee = 0;
        for (int a = 0; a < 3; a++) {
            double x = p[a] + (prev_t1 / 65536.0) * d[a], xe = p[a] + exact_len * d[a];
            ee = fmax(ee, fabs(x - xe));
        }
        *end_err = ee;
    }
    if (ncells) *ncells = k;
    free(rs);
    return bad;
}

static void unit_dir_q30(const double v[3], int32_t out[3])
{
    double m = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int a = 0; a < 3; a++) out[a] = (int32_t)floor(v[a] / m * 1073741824.0 + 0.5);
}

int stress_test_dda_long(bool verbose)
{
    fails = 0;
    struct { uint32_t n[3]; double from[3], to[3]; const char *what; } rays[] = {
        {{2048, 4, 4}, {0, 0, 0}, {2047, 3, 3}, "2048x4x4 diagonal"},
        {{2048, 4, 4}, {2047, 3, 3}, {0, 0, 0}, "2048x4x4 diagonal, negative"},
        {{2048, 2048, 4}, {0, 0, 0}, {2047, 2047, 3}, "2048x2048x4 diagonal (through cell edges)"},
        {{2048, 2048, 4}, {0, 0, 0}, {2047, 2040.3, 3}, "2048x2048x4 near-diagonal (4096 cells)"},
        {{2048, 2048, 4}, {0, 2047, 0.5}, {2047, 0, 2.5}, "2048x2048x4 anti-diagonal"},
        {{2048, 2048, 2048}, {0, 0, 0}, {2047, 2047, 2047}, "2048^3 main diagonal (corners)"},
        {{2048, 4, 4}, {0, 1.5, 1.5}, {2047, 1.5, 1.5}, "2048x4x4 axis-parallel"},
    };
    for (size_t i = 0; i < sizeof rays / sizeof rays[0]; i++) {
        double v[3];
        int32_t p[3], dir[3];
        for (int a = 0; a < 3; a++) { v[a] = rays[i].to[a] - rays[i].from[a]; p[a] = (int32_t)(rays[i].from[a] * 65536); }
        unit_dir_q30(v, dir);
        double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        int32_t t_len = (int32_t)floor(len * 65536 + 0.5);
        double drift, end_err;
        int ncells;
        int bad = dda_ray(p, dir, t_len, rays[i].n, &drift, &end_err, &ncells, true, rays[i].what);
        /* the true end (the unquantised direction) */
        double true_err = 0;
        for (int a = 0; a < 3; a++) {
            double x = rays[i].from[a] + (t_len / 65536.0) * (dir[a] / 1073741824.0);
            true_err = fmax(true_err, fabs(x - rays[i].to[a]));
        }
        EXPECT(bad == 0, "%s: %d traversal problems", rays[i].what, bad);
        EXPECT(true_err <= 1.0 / 256, "%s: ends %.6f voxel from the exact end point (> 1/256)", rays[i].what, true_err);
        printf("stress-dda-long: %s: %d cells, crossing-parameter drift max %.3f x 2^-32 (%.2e voxel), "
               "end point %.2e voxel from exact (bound 1/256)%s\n", rays[i].what, ncells, drift,
               drift / 4294967296.0, true_err, bad ? " FAIL" : "");
    }
    (void)verbose;
    return fails;
}

int stress_test_dda_random(uint64_t seed, int count, bool verbose)
{
    fails = 0;
    stress_rng r = {seed ^ 0xDDAull};
    int bad_rays = 0;
    double max_drift = 0;
    for (int i = 0; i < count; i++) {
        uint32_t n[3];
        for (int a = 0; a < 3; a++) n[a] = (uint32_t)rng_range(&r, 1, rng_chance(&r, 0.1) ? 300 : 12);
        int32_t p[3], dir[3];
        double v[3];
        int kind = (int)rng_range(&r, 0, 3);
        for (int a = 0; a < 3; a++) {
            double mx = n[a] - 1.0;
            double x = rng_uniform(&r, 0, mx);
            if (kind == 1 || rng_chance(&r, 0.2)) x = floor(x + 0.5);   /* on a lattice plane */
            if (rng_chance(&r, 0.1)) x = rng_chance(&r, 0.5) ? 0 : mx;  /* on a face */
            p[a] = (int32_t)floor(x * 65536 + 0.5);
            v[a] = rng_uniform(&r, -1, 1);
            if (kind == 2 && rng_chance(&r, 0.5)) v[a] = 0;             /* axis / plane parallel */
            if (kind == 3) v[a] = rng_chance(&r, 0.5) ? 1 : -1;          /* diagonal: corners */
        }
        if (v[0] == 0 && v[1] == 0 && v[2] == 0) v[0] = 1;
        unit_dir_q30(v, dir);
        /* clip to the domain in double to get t_len */
        double lo = 0, hi = 1e30;
        for (int a = 0; a < 3; a++) {
            double d = dir[a] / 1073741824.0, o = p[a] / 65536.0, mx = n[a] - 1.0;
            if (d == 0) continue;
            double ta = (0 - o) / d, tb = (mx - o) / d;
            if (ta > tb) { double x = ta; ta = tb; tb = x; }
            lo = fmax(lo, ta); hi = fmin(hi, tb);
        }
        if (hi > 32767) hi = 32767;
        int32_t t_len = hi > lo ? (int32_t)floor(hi * 65536) : 0;
        double drift;
        char what[64];
        snprintf(what, sizeof what, "random ray %d (seed %llu)", i, (unsigned long long)seed);
        int bad = dda_ray(p, dir, t_len, n, &drift, NULL, NULL, bad_rays < 3, what);
        if (bad) {
            if (bad_rays < 3)
                printf("  ray: n=%u,%u,%u p=%d,%d,%d dir=%d,%d,%d t_len=%d\n", n[0], n[1], n[2], p[0], p[1],
                       p[2], dir[0], dir[1], dir[2], t_len);
            bad_rays++;
        }
        if (drift > max_drift) max_drift = drift;
    }
    (void)verbose;
    printf("stress-dda-random: %s: %d rays, %d with problems; largest crossing drift %.2f x 2^-32\n",
           bad_rays ? "FAIL" : "ok", count, bad_rays, max_drift);
    return bad_rays;
}

/* ------------------------------------------------------------------------------------------ */
/* No holes: random scenes with the field made constant, so every pixel has the closed form
 * A = 1 - exp(-sigma chord); checked without the reference. */

/* The constant-density variant of scene `seed` (replay: make stress BOX=seed). */
void stress_box_scene(stress_scene *s, uint64_t seed)
{
    stress_generate(s, seed);
    size_t nv = (size_t)s->vol.nx * s->vol.ny * s->vol.nz;
    uint32_t v0 = stress_voxel(&s->vol, 0, 0, 0);
    for (size_t k = 0; k < nv; k++) {
        if (s->vol.type == QVR_VOXEL_U8) ((uint8_t *)s->voxels)[k] = (uint8_t)v0;
        else ((uint16_t *)s->voxels)[k] = (uint16_t)v0;
    }
    s->vox_kind = VOX_CONSTANT;
    s->constant_box = true;
    s->family = 1;
}

int stress_test_boxes(uint64_t seed, int count, bool verbose)
{
    stress_totals t;
    memset(&t, 0, sizeof t);
    stress_options o = {false, verbose, false, 1e-5, 2};
    for (int i = 0; i < count; i++) {
        stress_scene s;
        stress_box_scene(&s, seed * 1000003u + 0xB0Bu + (uint64_t)i);
        stress_check_scene(&s, &o, &t);
        stress_scene_free(&s);
    }
    printf("stress-boxes: %s: %ld constant-density scenes, %ld pixels, %ld violation(s)\n",
           t.violations ? "FAIL" : "ok", t.scenes, t.pixels, t.violations);
    return (int)t.violations;
}

/* ------------------------------------------------------------------------------------------ */
/* The leaping variant of scene `seed` (replay: make stress LEAP=seed). */
void stress_leap_scene(stress_scene *sp, uint64_t seed)
{
    stress_scene *const s = sp;
    stress_generate(s, seed);
    uint64_t i = seed * 0x9E3779B97F4A7C15ull >> 40;   /* the variant's own choices */
    free(s->voxels);
    qvr_volume *v = &s->vol;
    v->nx = v->ny = v->nz = 40;
    size_t nv = 40 * 40 * 40;
    uint32_t vmax = v->type == QVR_VOXEL_U8 ? 255u : 65535u;
    s->voxels = calloc(nv, v->type == QVR_VOXEL_U8 ? 1 : 2);
    v->voxels = s->voxels;
    for (uint32_t k = 0; k < 40; k++)
        for (uint32_t j = 0; j < 40; j++)
            for (uint32_t x = 0; x < 40; x++) {
                uint32_t val = 0;
                /* slabs ending right at block faces (x = 8, 24): steep values next to empty blocks */
                if ((x >= 5 && x <= 7) || (x >= 20 && x <= 23)) val = vmax * 3 / 4;
                if (x >= 30 && x <= 33 && j >= 30 && j <= 33 && k >= 5 && k <= 8) val = vmax;
                size_t idx = x + 40u * (j + 40u * k);
                if (v->type == QVR_VOXEL_U8) ((uint8_t *)s->voxels)[idx] = (uint8_t)val;
                else ((uint16_t *)s->voxels)[idx] = (uint16_t)val;
            }
    s->vox_kind = VOX_BLOCK;
    s->constant_box = false;
    s->tf_kind = TF_RANDOM;
    s->tf_n = 2;
    s->tf[0] = (qvr_tf_point){(vmax / 4) << 8, 65536, 30000, 0, 0};
    s->tf[1] = (qvr_tf_point){vmax << 8, 0, 40000, 65536, (uint32_t)(1000 + (i * 7919) % 60000)};
    s->cfg.leap = true;   /* expect_status stays the generator's (its spacing may be refused) */
    if (i % 2 == 0) {
        /* Sabella with a small gamma: extinction rises steeply just above 0, so a wrong value
         * at the face of an empty block shows */
        s->cfg.method = QVR_METHOD_SABELLA;
        s->cfg.integration = (i % 4 == 0) ? QVR_INTEGRATE_CELL : QVR_INTEGRATE_UNIFORM;
        s->cfg.sabella_gamma = 6554 + (qvr_q16)((i * 2654435761u) % 13107);   /* 0.1 .. 0.3 */
        s->cfg.sabella_tau = 65536 * (1 + (qvr_q16)(i % 50));
    }
    /* the generator sized the image for its own volume: keep this one cheap */
    if (s->cfg.integration == QVR_INTEGRATE_UNIFORM && s->cfg.step < 16384) s->cfg.step = 16384;
    if (s->cfg.width > 8) s->cfg.width = 8;
    if (s->cfg.height > 8) s->cfg.height = 8;
    if (s->cfg.strip_rows > s->cfg.height) s->cfg.strip_rows = s->cfg.height;
    s->family = 2;
}

/* Leaping: a 40^3 volume that is empty (value 0, transparent) except two slabs ending at block
 * faces and a small cube, so rays cross several transparent 8^3 blocks before, between and
 * after content. Cameras and configurations from the generator; every invariant of the campaign
 * applies (leap on = leap off byte for byte, and the reference). */
int stress_test_leap(uint64_t seed, int count, bool verbose)
{
    stress_totals t;
    memset(&t, 0, sizeof t);
    stress_options o = {true, verbose, false, 1e-5, 2};
    for (int i = 0; i < count; i++) {
        stress_scene s;
        stress_leap_scene(&s, seed * 7919u + 0x1EAFu + (uint64_t)i);
        stress_check_scene(&s, &o, &t);
        stress_scene_free(&s);
    }
    printf("stress-leap: %s: %ld scenes over transparent blocks (%ld leapt in the main render), %ld violation(s)\n",
           t.violations ? "FAIL" : "ok", t.scenes, t.leap_scenes, t.violations);
    return (int)t.violations;
}
