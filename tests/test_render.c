/*
 * test_render.c - fixed-point renders against the double-precision reference
 * (host-sim/ref/reference.c, ref_render) for the demo volumes ml41 and blobs and the real MRI
 * head brainsmall (VolPack's example, fetched by tests/data/fetch-brainsmall.sh): both
 * integration schemes, both orders, orthographic and perspective, plus Sabella and MIP.
 *
 * Scenes are built from command-line options by the host's own parser (cli_parse +
 * cli_make_scene), so they are quantised exactly as `qvr render` quantises them, and the core
 * and the reference render the same integer scene. Images are compared as premultiplied RGBA
 * (the core's RGBA16 output / 65535 against the reference's doubles, no background), all four
 * channels, in 8-bit LSB (1/255): the max error and the PSNR (10 log10(1/MSE)).
 *
 * Environment: QVR_BRAINSMALL=path overrides build/data/brainsmall.den.
 */
#include "test_render_util.h"

#include "cli/cli.h"
#include "ref/reference.h"
#include "render/scene.h"

typedef struct {
    double max_lsb8, psnr_db;
    uint32_t worst_px, worst_py;
    int worst_ch;
} err_metrics;

static err_metrics compare_to_ref(const uint16_t *core, const double *ref, uint32_t W, uint32_t H)
{
    err_metrics m = {0, 0, 0, 0, 0};
    double sse = 0;
    size_t n = (size_t)W * H * 4;
    for (size_t i = 0; i < n; i++) {
        double d = core[i] / 65535.0 - ref[i];
        sse += d * d;
        double e = fabs(d) * 255.0;
        if (e > m.max_lsb8) {
            m.max_lsb8 = e;
            m.worst_px = (uint32_t)((i / 4) % W), m.worst_py = (uint32_t)((i / 4) / W);
            m.worst_ch = (int)(i % 4);
        }
    }
    double mse = sse / (double)n;
    m.psnr_db = mse > 0 ? 10 * log10(1 / mse) : INFINITY;
    return m;
}

static int build_scene(const char *opts, scene_desc *s)
{
    char buf[1024];
    char *argv[64];
    int argc = 0;
    snprintf(buf, sizeof buf, "%s", opts);
    argv[argc++] = "render";
    for (char *tok = strtok(buf, " "); tok && argc < 63; tok = strtok(NULL, " ")) argv[argc++] = tok;
    argv[argc] = NULL;
    cli_options o;
    cli_defaults(&o);
    char err[256] = "";
    memset(s, 0, sizeof *s);
    if (cli_parse(&o, argc, argv, 1, err, sizeof err) != 0 || cli_make_scene(&o, s, err, sizeof err) != 0) {
        print_error("scene '%s': %s\n", opts, err);
        return -1;
    }
    return 0;
}

/* One row of the comparison matrix: options added to the volume's, and the bounds. */
typedef struct {
    const char *name;
    const char *opts;
    double max_lsb8;  /* bound on the max error, 8-bit LSB */
    double psnr_db;   /* bound on the PSNR (at least) */
} render_case;

typedef struct {
    const char *name;
    const char *volume_opts;
    const char *tf_opts;      /* the TF options, left out for Sabella (which has no TF) */
    const render_case *cases;
    size_t n_cases;
} volume_case;

static double ref_tolerance(void)
{
    /* the reference's target absolute error per channel: 1e-5 = 0.0026 8-bit LSB, negligible
     * against every bound below */
    return 1e-5;
}

static void run_volume(const volume_case *vc)
{
    const char *projections[2] = {"--ortho", "--perspective"};
    int n_bad = 0;
    for (int pj = 0; pj < 2; pj++) {
        /* reference once per projection (it ignores the core's quality knobs) */
        double *ref = NULL;
        int ref_method = -1; /* the reference depends on the method: re-render when it changes */
        uint32_t W = 0, H = 0;
        for (size_t c = 0; c < vc->n_cases; c++) {
            const render_case *rc = &vc->cases[c];
            char opts[1024];
            /* Sabella has no TF (qvr refuses --tf with it): the volume's TF only for the others */
            const bool sabella = strstr(rc->opts, "--method sabella") != NULL;
            snprintf(opts, sizeof opts, "%s %s %s %s", vc->volume_opts, sabella ? "" : vc->tf_opts,
                     projections[pj], rc->opts);
            scene_desc s;
            if (build_scene(opts, &s) != 0) fail_msg("cannot build scene %s", opts);
            s.cfg.format = QVR_PIXEL_RGBA16;
            W = s.cfg.width, H = s.cfg.height;
            /* the V-buffer's model is emission-absorption: the reference of that method */
            const int model = s.cfg.method == QVR_METHOD_VBUFFER ? (int)QVR_METHOD_EMISSION_ABSORPTION : (int)s.cfg.method;
            if (!ref || ref_method != model) {
                free(ref);
                ref = malloc((size_t)W * H * 4 * sizeof *ref);
                assert_non_null(ref);
                ref_options ro = {ref_tolerance(), 0, 0, NULL};
                qvr_render_config rcfg = s.cfg;
                rcfg.method = (qvr_method)model;
                rcfg.vbuffer_rows = 0;
                qvr_status st = ref_render(&s.vol, s.tf, s.tf_n, &s.cam, &rcfg, ref, &ro);
                if (st != QVR_OK) fail_msg("reference: %s", qvr_status_str(st));
                ref_method = model;
            }
            void *img;
            qvr_stats stats;
            qvr_status st = test_render(&s.vol, s.tf, s.tf_n, &s.cam, &s.cfg, &img, &stats);
            if (st != QVR_OK) fail_msg("core: %s for %s", qvr_status_str(st), opts);
            err_metrics m = compare_to_ref(img, ref, W, H);
            printf("    %-9s %-5s %-34s max %6.3f LSB8 (bound %5.2f)  PSNR %6.2f dB (bound %5.1f)\n",
                   vc->name, pj ? "persp" : "ortho", rc->name, m.max_lsb8, rc->max_lsb8,
                   m.psnr_db, rc->psnr_db);
            bool bad = m.max_lsb8 > rc->max_lsb8 || m.psnr_db < rc->psnr_db;
            free(img);
            scene_free(&s);
            if (bad) {
                n_bad++;
                printf("    FAIL: %s %s %s: max error %.3f LSB8 at pixel (%u,%u) channel %d, PSNR %.2f dB; "
                         "bounds %.2f LSB8, %.1f dB\n", vc->name, pj ? "persp" : "ortho", rc->name,
                         m.max_lsb8, m.worst_px, m.worst_py, m.worst_ch, m.psnr_db, rc->max_lsb8,
                         rc->psnr_db);
            }
        }
        free(ref);
    }
    if (n_bad) fail_msg("%s: %d render(s) outside their bounds (listed above)", vc->name, n_bad);
}

/* ---- bounds ------------------------------------------------------------------------------------
 * Error sources of the core against the exact integral of the continuous trilinear field:
 *  - step discretisation (uniform scheme): sigma and colour are integrated by the midpoint rule
 *    at the sample spacing h; the error falls like h^2 (measured on ml41, emission-absorption:
 *    10.9 / 4.1 / 0.68 / 0.06 LSB8 at h = 1 / 0.5 / 0.25 / 0.0625). It is largest where the TF
 *    is steep (the vtk-tent's flanks turn a blob's iso-shell ~1 voxel thick into a thin layer
 *    that steps of 1 under- or over-sample: tens of LSB8 on single pixels) and where the data
 *    have edges. f2b and b2f sample at different phases (b2f from the exit point), so they get
 *    different errors of the same size: one bound for both. MIP at step h misses the true
 *    maximum, which for the piecewise-trilinear field usually sits on a cell face (a kink), so
 *    its error falls like h (ml41: 55.9 / 14.9 / 3.8 / 0.96 LSB8 at h = 1 / 0.25 / 1/16 / 1/64).
 *  - cell scheme: each DDA segment is integrated exactly for the linear interpolant of the
 *    values at its ends, while the trilinear field along it is a cubic: the error is the
 *    field's in-cell curvature, large for the Marschner-Lobb signal (fM = 6 on 41^3 is near
 *    the grid's Nyquist limit: measured 18 LSB8 max, PSNR 45 dB) and small for smooth data
 *    (blobs: 3.4 LSB8, PSNR 69 dB). MIP over cells takes the values at the segment ends only:
 *    an interior maximum of the cubic is missed (12.5 LSB8 on ml41).
 *  - TF table resolution: 256 entries for u8 (4096 intervals for u16) with alpha rounded to
 *    UQ0.16 per entry, and the pre-integration tables of the cell scheme at their own
 *    resolution; the reference evaluates the piecewise-linear TF exactly. At most a few tenths
 *    of an LSB8 (tests/test_composite.c measures these on closed forms: < 2.2 LSB16).
 *  - exp table: <= QVR_EXP_MAX_ERR_LSB (4) LSB of 2^-31 per evaluation (measured 1.5): even
 *    over 1000 steps < 2e-6, 0.0005 LSB8: negligible. Fixed-point accumulation and RGBA16 output
 *    rounding: < 0.01 LSB8.
 *  - the reference itself: target error 1e-5 per channel, 0.003 LSB8.
 *  - early termination (default ERT): < 2^-9 of the light, < 0.5 LSB8.
 * Each bound is the measured worst case over both projections (printed by every run; figures
 * of the core as of this writing) times about 1.5, and the PSNR bound 3 dB below the measured
 * one: room for harmless changes of rounding, but a real regression (a scheme twice as wrong,
 * a lost segment, a shifted ray) fails. */

static const render_case ml41_cases[] = {
    /* ml41 with vtk-ramp, step discretisation dominates the uniform cases, the in-cell
     * curvature of the ML signal the cell cases. */
    {"ea uniform step 1 f2b", "--integrate uniform --order f2b --ert 1", 18.0, 45.0},
    {"ea uniform step 1 b2f", "--integrate uniform --order b2f", 18.0, 45.0},
    {"ea uniform step 0.25 f2b", "--integrate uniform --step 0.25 --ert 1", 1.2, 68.0},
    {"ea uniform step 0.25 b2f", "--integrate uniform --step 0.25 --order b2f", 1.2, 68.0},
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 27.0, 42.0},
    {"ea cell b2f", "--integrate cell --order b2f", 27.0, 42.0},
    /* the V-buffer: the cell scheme's segments in cell order, the cell rows' bounds */
    {"vbuffer f2b", "--method vbuffer --order f2b --ert 1", 27.0, 42.0},
    {"vbuffer b2f", "--method vbuffer --order b2f", 27.0, 42.0},
    {"ea uniform default ERT", "--integrate uniform", 18.0, 45.0},
    {"sabella cell", "--method sabella --integrate cell", 19.0, 44.0},
    {"mip uniform step 0.25", "--method mip --step 0.25", 22.0, 40.0},
    {"mip cell", "--method mip --integrate cell", 19.0, 50.0},
};

static const render_case blobs_cases[] = {
    /* blobs with vtk-tent: smooth field, narrow TF; step 1 under-samples the thin iso-shells
     * (largest single-pixel errors of the suite), the cell scheme does well. */
    {"ea uniform step 1 f2b", "--integrate uniform --order f2b --ert 1", 75.0, 47.0},
    {"ea uniform step 1 b2f", "--integrate uniform --order b2f", 75.0, 47.0},
    {"ea uniform step 0.25 f2b", "--integrate uniform --step 0.25 --ert 1", 5.0, 71.0},
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 5.0, 66.0},
    {"ea cell b2f", "--integrate cell --order b2f", 5.0, 66.0},
    {"vbuffer f2b", "--method vbuffer --order f2b --ert 1", 5.0, 66.0},
    {"sabella uniform", "--method sabella --integrate uniform", 0.8, 73.0},
    {"mip cell", "--method mip --integrate cell", 12.0, 66.0},
};

static const render_case blobs16_cases[] = {
    /* blobs16 (u16) with vtk-ramp at the accuracy table's view (azimuth 30, elevation 20): the
     * cell scheme and the V-buffer; the bound is blobs's. Under perspective one segment's
     * colour integrals used to come out one LSB out of order in a colourless range and wrap
     * (its colour 1: 23 LSB8 of blue on one pixel, now 0.35). */
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 5.0, 66.0},
    {"ea cell b2f", "--integrate cell --order b2f", 5.0, 66.0},
    {"vbuffer f2b", "--method vbuffer --order f2b --ert 1", 5.0, 66.0},
};

static const render_case brain_cases[] = {
    /* brainsmall (128x128x84 u8 MRI) with the mri preset: noisy real data, sharp skin/air
     * boundary; a wide TF, so step 1 is already close. */
    {"ea uniform step 1 f2b", "--integrate uniform --order f2b --ert 1", 7.5, 59.0},
    {"ea uniform step 1 b2f", "--integrate uniform --order b2f", 7.5, 59.0},
    {"ea uniform step 0.25 f2b", "--integrate uniform --step 0.25 --ert 1", 0.35, 84.0},
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 4.5, 62.0},
    {"ea cell b2f", "--integrate cell --order b2f", 4.5, 62.0},
    {"vbuffer b2f", "--method vbuffer --order b2f", 4.5, 62.0},
    {"mip cell", "--method mip --integrate cell", 11.0, 59.0},
};

static void test_ml41(void **state)
{
    (void)state;
    volume_case vc = {"ml41", "--demo ml41 --azimuth 30 --elevation 20 --size 64x64", "--tf vtk-ramp",
                      ml41_cases, sizeof ml41_cases / sizeof ml41_cases[0]};
    run_volume(&vc);
}

static void test_blobs(void **state)
{
    (void)state;
    volume_case vc = {"blobs", "--demo blobs --azimuth -40 --elevation 15 --size 64x64", "--tf vtk-tent",
                      blobs_cases, sizeof blobs_cases / sizeof blobs_cases[0]};
    run_volume(&vc);
}

static void test_blobs16(void **state)
{
    (void)state;
    volume_case vc = {"blobs16", "--demo blobs16 --azimuth 30 --elevation 20 --size 128x128", "--tf vtk-ramp",
                      blobs16_cases, sizeof blobs16_cases / sizeof blobs16_cases[0]};
    run_volume(&vc);
}

static void test_brainsmall(void **state)
{
    (void)state;
    const char *path = getenv("QVR_BRAINSMALL");
    if (!path || !*path) path = "build/data/brainsmall.den";
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("%s missing: run tests/data/fetch-brainsmall.sh (make test-render does)", path);
    fclose(f);
    char opts[512];
    snprintf(opts, sizeof opts,
             "--volume %s --dims 128,128,84 --type u8 --offset 62 --azimuth 110 "
             "--elevation 10 --size 64x64", path);
    volume_case vc = {"brainsmall", opts, "--tf mri", brain_cases, sizeof brain_cases / sizeof brain_cases[0]};
    run_volume(&vc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ml41),
        cmocka_unit_test(test_blobs),
        cmocka_unit_test(test_blobs16),
        cmocka_unit_test(test_brainsmall),
    };
    return cmocka_run_group_tests_name("test_render", tests, NULL, NULL);
}
