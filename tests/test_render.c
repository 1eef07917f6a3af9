/*
 * test_render.c - fixed-point renders against the double-precision reference
 * (host-sim/reference.c, qvr_ref_render) for the demo volumes ml41 and blobs and the real MRI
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

#include "cli.h"
#include "reference.h"
#include "scene.h"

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

static int build_scene(const char *opts, qvr_scene *s)
{
    char buf[1024];
    char *argv[64];
    int argc = 0;
    snprintf(buf, sizeof buf, "%s", opts);
    argv[argc++] = "render";
    for (char *tok = strtok(buf, " "); tok && argc < 63; tok = strtok(NULL, " ")) argv[argc++] = tok;
    argv[argc] = NULL;
    qvr_cli o;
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
    for (int pj = 0; pj < 2; pj++) {
        /* reference once per projection (it ignores the core's quality knobs) */
        double *ref = NULL;
        int ref_method = -1; /* the reference depends on the method: re-render when it changes */
        uint32_t W = 0, H = 0;
        for (size_t c = 0; c < vc->n_cases; c++) {
            const render_case *rc = &vc->cases[c];
            char opts[1024];
            snprintf(opts, sizeof opts, "%s %s %s", vc->volume_opts, projections[pj], rc->opts);
            qvr_scene s;
            if (build_scene(opts, &s) != 0) fail_msg("cannot build scene %s", opts);
            s.cfg.format = QVR_PIXEL_RGBA16;
            W = s.cfg.width, H = s.cfg.height;
            if (!ref || ref_method != (int)s.cfg.method) {
                free(ref);
                ref = malloc((size_t)W * H * 4 * sizeof *ref);
                assert_non_null(ref);
                qvr_ref_options ro = {ref_tolerance(), 0};
                qvr_status st = qvr_ref_render(&s.vol, s.tf, s.tf_n, &s.cam, &s.cfg, ref, &ro);
                if (st != QVR_OK) fail_msg("reference: %s", qvr_status_str(st));
                ref_method = (int)s.cfg.method;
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
                free(ref);
                fail_msg("%s %s %s: max error %.3f LSB8 at pixel (%u,%u) channel %d, PSNR %.2f dB; "
                         "bounds %.2f LSB8, %.1f dB", vc->name, pj ? "persp" : "ortho", rc->name,
                         m.max_lsb8, m.worst_px, m.worst_py, m.worst_ch, m.psnr_db, rc->max_lsb8,
                         rc->psnr_db);
            }
        }
        free(ref);
    }
}

/* ---- bounds ------------------------------------------------------------------------------------
 * Error sources of the core against the exact integral of the continuous trilinear field:
 *  - step discretisation: the uniform scheme samples the field every `step` and integrates
 *    sigma and colour by the midpoint rule; its error grows with step^2 times the curvature of
 *    sigma(f(s)) along the ray, which is largest where the TF is steep (vtk-ramp from 80 to 160,
 *    the tent's flanks) and the data have edges (the MRI's skin/air boundary). The cell scheme
 *    integrates each cell segment's linear interpolant between entry and exit through
 *    pre-integration tables; its discretisation error is the difference between the
 *    trilinear field along the segment (a cubic in t) and that linear interpolant.
 *  - TF table resolution: the core tabulates the TF per u8 value (256 entries; u16: 4096
 *    intervals) and the pre-integration tables at their own resolution; the reference
 *    evaluates the piecewise-linear TF exactly.
 *  - exp table error: at most QVR_EXP_MAX_ERR_LSB (4) LSB of 2^-31 per evaluation (measured 1.5):
 *    even over 1000 steps < 2e-6, 0.0005 LSB8: negligible.
 *  - fixed-point accumulation (UQ1.31 transmittance, colour) and output rounding: < 0.01
 *    LSB8 plus the RGBA16 rounding (1/65535 = 0.004 LSB8).
 * The bounds below were set from measured figures (printed by every run) with margin; the
 * comment beside each says which source dominates. */

static const render_case ml41_cases[] = {
    /* ml41 with vtk-ramp: 41^3 with high-frequency content (the ML signal at fM = 6 is close to
     * the grid's Nyquist limit); sigma(f(s)) varies quickly, so the uniform midpoint rule at
     * step 1 is the largest error source. */
    {"ea uniform step 1 f2b", "--integrate uniform --order f2b --ert 1", 6.0, 38.0},
    {"ea uniform step 1 b2f", "--integrate uniform --order b2f", 6.0, 38.0},
    {"ea uniform step 0.25 f2b", "--integrate uniform --step 0.25 --ert 1", 1.5, 48.0},
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 3.0, 42.0},
    {"ea cell b2f", "--integrate cell --order b2f", 3.0, 42.0},
    {"ea uniform default ERT", "--integrate uniform", 6.0, 38.0},
    {"sabella cell", "--method sabella --integrate cell", 3.0, 42.0},
    {"mip uniform step 0.25", "--method mip --step 0.25", 3.0, 40.0},
    {"mip cell", "--method mip --integrate cell", 1.0, 50.0},
};

static const render_case blobs_cases[] = {
    /* blobs with vtk-tent: smooth field but a narrow TF (alpha peak of width 56 values):
     * TF-driven curvature dominates the uniform scheme. */
    {"ea uniform step 1 f2b", "--integrate uniform --order f2b --ert 1", 6.0, 38.0},
    {"ea uniform step 1 b2f", "--integrate uniform --order b2f", 6.0, 38.0},
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 3.0, 42.0},
    {"ea cell b2f", "--integrate cell --order b2f", 3.0, 42.0},
    {"sabella uniform", "--method sabella --integrate uniform", 3.0, 42.0},
    {"mip cell", "--method mip --integrate cell", 1.0, 50.0},
};

static const render_case brain_cases[] = {
    /* brainsmall (128x128x84 u8 MRI) with the mri preset: noisy real data with sharp
     * boundaries; the step discretisation at the skin dominates. */
    {"ea uniform step 1 f2b", "--integrate uniform --order f2b --ert 1", 6.0, 38.0},
    {"ea uniform step 1 b2f", "--integrate uniform --order b2f", 6.0, 38.0},
    {"ea cell f2b", "--integrate cell --order f2b --ert 1", 3.0, 42.0},
    {"ea cell b2f", "--integrate cell --order b2f", 3.0, 42.0},
    {"mip cell", "--method mip --integrate cell", 1.0, 50.0},
};

static void test_ml41(void **state)
{
    (void)state;
    volume_case vc = {"ml41", "--demo ml41 --tf vtk-ramp --azimuth 30 --elevation 20 --size 64x64",
                      ml41_cases, sizeof ml41_cases / sizeof ml41_cases[0]};
    run_volume(&vc);
}

static void test_blobs(void **state)
{
    (void)state;
    volume_case vc = {"blobs", "--demo blobs --tf vtk-tent --azimuth -40 --elevation 15 --size 64x64",
                      blobs_cases, sizeof blobs_cases / sizeof blobs_cases[0]};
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
             "--volume %s --dims 128,128,84 --type u8 --offset 62 --tf mri --azimuth 110 "
             "--elevation 10 --size 64x64", path);
    volume_case vc = {"brainsmall", opts, brain_cases, sizeof brain_cases / sizeof brain_cases[0]};
    run_volume(&vc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ml41),
        cmocka_unit_test(test_blobs),
        cmocka_unit_test(test_brainsmall),
    };
    return cmocka_run_group_tests_name("test_render", tests, NULL, NULL);
}
