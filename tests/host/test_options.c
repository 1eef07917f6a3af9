/*
 * test_options.c - the option table's generated texts and its splatting rows (make test-host).
 *
 *   test_options            1. checks that cli_volume_usage (a string constant, because
 *                           cli/commands.h declares it as one) is exactly what the table's
 *                           volume rows generate, so the help of info/convert/export-c cannot
 *                           drift from the ranges the parser enforces;
 *                           2. the splatting options (--method splat|hsplat, --kernel,
 *                           --kernel-radius, --splat-rows, --lod-error, --lod-pixels): what the
 *                           parser stores, what cli_make_scene hands the core (Q16.16, rounded
 *                           half up), every refusal (one line naming the option and the range or
 *                           the methods it applies to), and that the per-command help lists them
 *                           with the same ranges;
 *                           3. shading, scattering, 2D TFs and Sabella (issue 12): what
 *                           cli_make_scene hands the core (Q16.16 rounded half up, the lights,
 *                           the 2D table the scene owns, Sabella's volume-dependent defaults), a
 *                           lighting option without its model refused, the help's ranges and
 *                           defaults;
 *                           4. Sabella's colour mapping (issue 13): what cli_make_scene hands
 *                           the core for --map and the mapping options (the core's defaults,
 *                           Q16.16 rounded half up once, --val-range times the quantised tau,
 *                           curves, cfg.sabella_mapping pointing at the scene's mapping, no
 *                           exposure with a map, --quantities-stop-early), and that every frame
 *                           of --animate hue|sat|val is a mapping the core accepts, frame 0 and
 *                           frame P the one given;
 *                           5. the V-buffer (issue 14): --method vbuffer takes the cell scheme
 *                           (cli_integration, given or not), --vbuffer-rows, the options that
 *                           apply to it; every refusal (--integrate uniform|preint, --step, the
 *                           shading, Sabella, splatting and refinement options, bad band heights)
 *                           is one line naming the option; what cli_make_scene hands the core
 *                           (which the core accepts); the help lists it; exit 0 or 1
 *   test_options --print    prints the generated text (to update cli_volume_usage)
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "tf/tf2d.h"
#include "video/animate.h"

static int failures, checks;

static void fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("test_options: FAIL: ");
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    failures++;
}

/* Parses "qvr CMD words..." (words split at blanks) into *o; returns cli_parse's result and
 * leaves its message in err. */
static int parse(const char *cmd, const char *words, cli_options *o, char *err, size_t errlen)
{
    static char buf[1024];
    char *argv[64];
    int argc = 0;
    argv[argc++] = "qvr";
    argv[argc++] = (char *)cmd;
    snprintf(buf, sizeof buf, "%s", words);
    for (char *t = strtok(buf, " "); t && argc < 63; t = strtok(NULL, " "))
        argv[argc++] = t;
    argv[argc] = NULL;
    cli_defaults(o);
    o->command = cli_command_bit(cmd);
    err[0] = '\0';
    return cli_parse(o, argc, argv, 2, err, errlen);
}

/* qvr CMD words must parse. */
static void accepted(const char *cmd, const char *words, cli_options *o)
{
    char err[512];
    checks++;
    if (parse(cmd, words, o, err, sizeof err) != 0)
        fail("qvr %s %s: refused: %s", cmd, words, err);
}

/* qvr CMD words must be refused with one line that contains every '|'-separated part of want
 * (the option, and the range or the methods it applies to). */
static void refused(const char *cmd, const char *words, const char *want)
{
    cli_options o;
    char err[512];
    checks++;
    if (parse(cmd, words, &o, err, sizeof err) == 0) {
        fail("qvr %s %s: accepted, expected a refusal containing '%s'", cmd, words, want);
        return;
    }
    if (strchr(err, '\n'))
        fail("qvr %s %s: the message is not one line: %s", cmd, words, err);
    char parts[256];
    snprintf(parts, sizeof parts, "%s", want);
    for (char *p = strtok(parts, "|"); p; p = strtok(NULL, "|"))
        if (!strstr(err, p))
            fail("qvr %s %s: the message lacks '%s': %s", cmd, words, p, err);
}

/* The help of one command, into a malloc'd string. */
static char *help_of(unsigned cmd)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        return NULL;
    cli_print_options_help(f, cmd);
    fclose(f);
    return text;
}

/* The help of one command with its wrapped lines joined (the help wraps at 96 columns with a
 * 25-column indent), so that a phrase can be matched across a wrap; malloc'd, NULL on failure. */
static char *help_flat(unsigned cmd)
{
    char *text = help_of(cmd);
    char *flat = text ? malloc(strlen(text) + 1) : NULL;
    if (!flat) {
        free(text);
        return NULL;
    }
    size_t n = 0;
    for (const char *p = text; *p; p++) {
        if (*p == '\n' && !strncmp(p + 1, "                         ", 25)) {
            flat[n++] = ' ';
            p += 25;
            continue;
        }
        flat[n++] = *p;
    }
    flat[n] = '\0';
    free(text);
    return flat;
}

static void test_volume_usage(void)
{
    char buf[8192];
    size_t n = cli_volume_usage_generated(buf, sizeof buf);
    checks++;
    if (n + 1 >= sizeof buf) {
        fail("the generated volume usage does not fit %zu bytes", sizeof buf);
        return;
    }
    if (strcmp(buf, cli_volume_usage) != 0)
        fail("cli_volume_usage differs from the option table's volume rows; generated:\n%s", buf);
}

static void test_splat_parse(void)
{
    cli_options o;
    accepted("render", "--method splat", &o);
    if (o.method != QVR_METHOD_SPLAT || o.splat_kernel != QVR_KERNEL_GAUSS || o.have_kernel_radius ||
        o.have_splat_rows || o.have_lod_error || o.have_lod_pixels)
        fail("--method splat: method %d kernel %d, or a splatting option set without being given",
             (int)o.method, (int)o.splat_kernel);
    accepted("render", "--method splat --kernel cone --kernel-radius 0.5 --splat-rows 7 --size 9x7",
             &o);
    if (o.splat_kernel != QVR_KERNEL_CONE || !o.have_kernel_radius || o.kernel_radius != 0.5 ||
        !o.have_splat_rows || o.splat_rows != 7)
        fail("--kernel cone --kernel-radius 0.5 --splat-rows 7: kernel %d radius %g rows %u",
             (int)o.splat_kernel, o.kernel_radius, o.splat_rows);
    accepted("render", "--method hsplat --lod-error 255 --lod-pixels 64 --kernel-radius 4", &o);
    if (o.method != QVR_METHOD_HSPLAT || o.lod_error != 255 || o.lod_pixels != 64 ||
        o.kernel_radius != 4)
        fail("--method hsplat --lod-error 255 --lod-pixels 64: %g %g", o.lod_error, o.lod_pixels);
    /* the options that apply to splatting too: opacity unit, order, leaping, strips, camera */
    accepted("render", "--method splat --unit-distance 2 --order b2f --strip-rows 3 "
             "--perspective --fov 40 --tf mri --threads 2 --repeat 2", &o);
    accepted("render", "--method hsplat --ert 0.9 --format rgb565 --dither -o x.png", &o);
    /* stream and reference take the same scene options */
    accepted("stream", "--method hsplat --kernel cone --lod-error 4 --dump-dir .", &o);
    accepted("reference", "--method hsplat --kernel cone --kernel-radius 2 --splat-rows 4 "
             "--lod-error 4 --lod-pixels 2", &o);
    accepted("reference", "--method splat", &o);
}

static void test_splat_refusals(void)
{
    static const char *const cmds[] = {"render", "reference", "stream"};
    for (int c = 0; c < 3; c++) {
        const char *cmd = cmds[c];
        /* a splatting option with a ray-casting method */
        refused(cmd, "--kernel gauss", "--kernel does not apply to --method raycast|splat and hsplat");
        refused(cmd, "--method sabella --kernel-radius 2",
                "--kernel-radius does not apply to --method sabella|splat and hsplat");
        refused(cmd, "--method mip --splat-rows 4",
                "--splat-rows does not apply to --method mip|splat and hsplat");
        refused(cmd, "--lod-error 4", "--lod-error does not apply to --method raycast|hsplat");
        refused(cmd, "--method mip --lod-pixels 1", "--lod-pixels does not apply to --method mip|hsplat");
        /* the level of detail is the hierarchy's */
        refused(cmd, "--method splat --lod-error 4",
                "--lod-error does not apply to --method splat|(it applies to --method hsplat)");
        refused(cmd, "--method splat --lod-pixels 2", "--lod-pixels does not apply to --method splat");
        /* per-ray options with a splatting method */
        refused(cmd, "--method splat --step 0.5",
                "--step does not apply to --method splat|casts no rays|raycast, sabella and mip");
        refused(cmd, "--method hsplat --integrate cell",
                "--integrate does not apply to --method hsplat|casts no rays");
        refused(cmd, "--method splat --integrate uniform", "--integrate does not apply to --method splat");
        refused(cmd, "--method hsplat --no-leap",
                "--no-leap does not apply to --method hsplat|casts no rays|raycast, sabella, mip and "
                "vbuffer");
        refused(cmd, "--method splat --gamma 2", "--gamma does not apply to --method splat|sabella");
        refused(cmd, "--method hsplat --tau 2", "--tau does not apply to --method hsplat|sabella");
        /* ranges */
        refused(cmd, "--method splat --kernel-radius 0.49", "--kernel-radius 0.49: expected a number in [0.5, 4]");
        refused(cmd, "--method splat --kernel-radius 4.01", "--kernel-radius 4.01|[0.5, 4]");
        refused(cmd, "--method splat --kernel-radius abc", "--kernel-radius abc|[0.5, 4]");
        refused(cmd, "--method splat --kernel box", "--kernel box: expected one of gauss, cone");
        refused(cmd, "--method splat --splat-rows 0", "--splat-rows 0: expected an integer in 1..height");
        refused(cmd, "--method splat --splat-rows 2.5", "--splat-rows 2.5|1..height");
        refused(cmd, "--method splat --size 16x16 --splat-rows 17",
                "--splat-rows 17 is taller than the image (16 rows; --splat-rows 1..height)");
        refused(cmd, "--method hsplat --lod-error 256", "--lod-error 256: expected a number in [0, 255]");
        refused(cmd, "--method hsplat --lod-error -1", "--lod-error -1|[0, 255]");
        refused(cmd, "--method hsplat --lod-pixels 65", "--lod-pixels 65: expected a number in [0, 64]");
        refused(cmd, "--method hsplat --kernel cone --kernel gauss", "--kernel is given twice");
        refused(cmd, "--method splatter",
                "--method splatter: expected one of raycast, sabella, mip, splat, hsplat, vbuffer");
    }
    /* refinement is a ray caster's (and not the reference's at all) */
    refused("render", "--method splat --refine 2", "--refine does not apply to --method splat|casts no rays");
    refused("stream", "--method hsplat --refine 1 --refine-levels 2 --dump-dir .",
            "--refine does not apply to --method hsplat");
    refused("render", "--method splat --refine-levels 2", "--refine-levels does not apply to --method splat");
    refused("reference", "--method splat --refine 2", "--refine does not apply to qvr reference");
}

/* What cli_make_scene hands the core. */
static void test_splat_scene(void)
{
    static const struct {
        const char *words;
        qvr_method method;
        qvr_splat_kernel kernel;
        qvr_q16 radius, lod_error, lod_pixels;
        uint32_t rows;
    } cases[] = {
        /* not given: the core's defaults (0: the kernel's own radius, one pass, no LOD) */
        {"--method splat", QVR_METHOD_SPLAT, QVR_KERNEL_GAUSS, 0, 0, 0, 0},
        {"--method splat --kernel cone", QVR_METHOD_SPLAT, QVR_KERNEL_CONE, 0, 0, 0, 0},
        /* 1.8 * 65536 = 117964.8 rounds half up to 117965 = QVR_SPLAT_RADIUS_GAUSS */
        {"--method splat --kernel-radius 1.8", QVR_METHOD_SPLAT, QVR_KERNEL_GAUSS,
         QVR_SPLAT_RADIUS_GAUSS, 0, 0, 0},
        {"--method splat --kernel-radius 0.5 --splat-rows 5", QVR_METHOD_SPLAT, QVR_KERNEL_GAUSS,
         QVR_SPLAT_RADIUS_MIN, 0, 0, 5},
        {"--method hsplat --kernel cone --kernel-radius 4 --lod-error 4 --lod-pixels 1.5",
         QVR_METHOD_HSPLAT, QVR_KERNEL_CONE, QVR_SPLAT_RADIUS_MAX, 4 * 65536, 98304, 0},
        /* 0.1 * 65536 = 6553.6 -> 6554 */
        {"--method hsplat --lod-error 0.1 --lod-pixels 0", QVR_METHOD_HSPLAT, QVR_KERNEL_GAUSS, 0,
         6554, 0, 0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char words[256], err[512];
        cli_options o;
        scene_desc s;
        snprintf(words, sizeof words, "--demo blobs --size 16x12 %s", cases[k].words);
        checks++;
        if (parse("render", words, &o, err, sizeof err) != 0) {
            fail("%s: refused: %s", words, err);
            continue;
        }
        if (cli_make_scene(&o, &s, err, sizeof err) != 0) {
            fail("%s: cli_make_scene: %s", words, err);
            continue;
        }
        const qvr_render_config *c = &s.cfg;
        if (c->method != cases[k].method || c->splat_kernel != cases[k].kernel ||
            c->splat_radius != cases[k].radius || c->lod_error != cases[k].lod_error ||
            c->lod_pixels != cases[k].lod_pixels || c->splat_rows != cases[k].rows)
            fail("%s: the core gets method %d kernel %d radius %d lod_error %d lod_pixels %d "
                 "rows %u", words, (int)c->method, (int)c->splat_kernel, (int)c->splat_radius,
                 (int)c->lod_error, (int)c->lod_pixels, c->splat_rows);
        /* the core's rules for splatting (qvr.h): uniform, step 1, no refinement */
        if (c->integration != QVR_INTEGRATE_UNIFORM || c->step != 65536 || c->refine_tol != 0)
            fail("%s: integration %d step %d refine_tol %d, the core needs uniform, 65536, 0",
                 words, (int)c->integration, (int)c->step, (int)c->refine_tol);
        scene_free(&s);
    }
    /* a ray caster keeps the splatting fields at their defaults (the core refuses others) */
    {
        char err[512];
        cli_options o;
        scene_desc s;
        checks++;
        if (parse("render", "--demo blobs --size 8x8 --method mip", &o, err, sizeof err) != 0 ||
            cli_make_scene(&o, &s, err, sizeof err) != 0) {
            fail("--method mip: %s", err);
        } else {
            if (s.cfg.splat_kernel != QVR_KERNEL_GAUSS || s.cfg.splat_radius || s.cfg.splat_rows ||
                s.cfg.lod_error || s.cfg.lod_pixels)
                fail("--method mip: splatting fields not at their defaults");
            scene_free(&s);
        }
    }
    /* a bound that quantises to 0 would silently mean "never": refused */
    static const char *const tiny[] = {"--method hsplat --lod-error 1e-6",
                                       "--method hsplat --lod-pixels 1e-6"};
    for (int k = 0; k < 2; k++) {
        char words[128], err[512];
        cli_options o;
        scene_desc s;
        snprintf(words, sizeof words, "--demo blobs --size 8x8 %s", tiny[k]);
        checks++;
        if (parse("render", words, &o, err, sizeof err) != 0) {
            fail("%s: refused by the parser: %s", words, err);
            continue;
        }
        if (cli_make_scene(&o, &s, err, sizeof err) == 0) {
            fail("%s: accepted (it quantises to 0, the default 'never')", words);
            scene_free(&s);
        } else if (!strstr(err, "quantises to 0")) {
            fail("%s: message %s", words, err);
        }
    }
}

static void test_splat_help(void)
{
    static const unsigned cmds[] = {CLI_CMD_RENDER, CLI_CMD_REFERENCE, CLI_CMD_STREAM};
    /* each option's line and the range its message names */
    static const char *const want[] = {
        "splat (the emission-absorption model in object order",
        "hsplat (hierarchical splatting",
        "qvr reference renders splat, hsplat and vbuffer scenes as raycast",
        "\n  --kernel K ", "gauss, cone (default gauss)",
        "\n  --kernel-radius R ", "[0.5, 4]", "gauss 1.8 (sigma 0.6), cone 1.5",
        "\n  --splat-rows N ", "1..height (at most 4096)",
        "\n  --lod-error E ", "[0, 255]", "[--method hsplat]",
        "\n  --lod-pixels P ", "[0, 64]",
        "[--method splat, hsplat]",
        "[--method raycast, sabella, mip]",
    };
    for (int c = 0; c < 3; c++) {
        char *flat = help_flat(cmds[c]);
        checks++;
        if (!flat) {
            fail("open_memstream failed");
            return;
        }
        for (size_t k = 0; k < sizeof want / sizeof *want; k++)
            if (!strstr(flat, want[k]))
                fail("qvr help %s lacks '%s'", cli_command_name(cmds[c]), want[k]);
        free(flat);
    }
}

/* Parses and builds the scene of qvr render words; 0, or -1 after a failure was counted. */
static int scene_of(const char *words, cli_options *o, scene_desc *s)
{
    char err[512];
    checks++;
    if (parse("render", words, o, err, sizeof err) != 0) {
        fail("%s: refused: %s", words, err);
        return -1;
    }
    if (cli_make_scene(o, s, err, sizeof err) != 0) {
        fail("%s: cli_make_scene: %s", words, err);
        return -1;
    }
    return 0;
}

/* Field by field: qvr_light has padding after its bool. */
static bool same_light(const qvr_light *a, const qvr_light *b)
{
    return a->azimuth_deg == b->azimuth_deg && a->elevation_deg == b->elevation_deg &&
           a->world == b->world;
}

static void test_shade_scene(void)
{
    const qvr_render_config def = qvr_config_default(16, 12);
    cli_options o;
    scene_desc s;
    /* --shade alone: the core's defaults for every term and light */
    if (scene_of("--demo blobs --size 16x12 --shade", &o, &s) == 0) {
        const qvr_render_config *c = &s.cfg;
        if (!c->shade || c->scatter || c->tf2d || c->light_count != def.light_count ||
            !same_light(&c->lights[0], &def.lights[0]) ||
            !same_light(&c->lights[1], &def.lights[1]) || c->ambient != def.ambient ||
            c->diffuse != def.diffuse || c->specular != def.specular ||
            c->shininess != def.shininess || c->gradient != def.gradient ||
            c->normals != def.normals || c->albedo != def.albedo ||
            c->light_grid_log2 != def.light_grid_log2)
            fail("--shade: the core's defaults were changed");
        scene_free(&s);
    }
    /* every term given: Q16.16 rounded half up (30.5 deg = 1998848, 12.5 = 819200) */
    if (scene_of("--demo blobs --size 16x12 --shade --light 30.5,-20,world --ambient 0.25 "
                 "--diffuse 0.5 --specular 1 --shininess 12.5 --gradient sobel "
                 "--normals precomputed", &o, &s) == 0) {
        const qvr_render_config *c = &s.cfg;
        if (c->light_count != 1 || c->lights[0].azimuth_deg != 1998848 ||
            c->lights[0].elevation_deg != -20 * 65536 || !c->lights[0].world ||
            c->ambient != 16384 || c->diffuse != 32768 || c->specular != 65536 ||
            c->shininess != 819200 || c->gradient != QVR_GRADIENT_SOBEL ||
            c->normals != QVR_NORMALS_PRECOMPUTED)
            fail("--shade with every term: light %d,%d,%d ka %d kd %d ks %d n %d gradient %d "
                 "normals %d", (int)c->lights[0].azimuth_deg, (int)c->lights[0].elevation_deg,
                 (int)c->lights[0].world, (int)c->ambient, (int)c->diffuse, (int)c->specular,
                 (int)c->shininess, (int)c->gradient, (int)c->normals);
        scene_free(&s);
    }
    /* --light2 alone: two lights, the first the default headlight; albedo 0.3 -> 19661 */
    if (scene_of("--demo blobs --size 16x12 --scatter --light2 10,20 --albedo 0.3 "
                 "--light-grid 3", &o, &s) == 0) {
        const qvr_render_config *c = &s.cfg;
        if (!c->scatter || c->shade || c->light_count != 2 ||
            !same_light(&c->lights[0], &def.lights[0]) ||
            c->lights[1].azimuth_deg != 10 * 65536 || c->lights[1].elevation_deg != 20 * 65536 ||
            c->lights[1].world || c->albedo != 19661 || c->light_grid_log2 != 3)
            fail("--scatter --light2: count %u light2 %d,%d,%d albedo %d grid %u",
                 c->light_count, (int)c->lights[1].azimuth_deg, (int)c->lights[1].elevation_deg,
                 (int)c->lights[1].world, (int)c->albedo, c->light_grid_log2);
        if (!scene_light_follows_camera(&s))
            fail("--scatter with camera lights: the grid does not follow the camera");
        scene_free(&s);
    }
    if (scene_of("--demo blobs --size 16x12 --scatter --light 0,30,world", &o, &s) == 0) {
        if (scene_light_follows_camera(&s))
            fail("--scatter with one world light: the grid follows the camera");
        scene_free(&s);
    }
    /* --iso: a 2D table the scene owns, gmag_max 10.5 -> UQ24.8 2688, some node opaque */
    if (scene_of("--demo blobs --size 16x12 --iso 100,150 --iso-width 2 --gmag-max 10.5", &o,
                 &s) == 0) {
        const qvr_render_config *c = &s.cfg;
        size_t opaque = 0;
        for (size_t k = 3; s.tf2d_storage && k < TF2D_TABLE_VALUES; k += 4)
            opaque += s.tf2d_storage[k] > 0;
        if (!c->tf2d || c->shade || !s.tf2d_storage || s.tf2d.rgba != s.tf2d_storage ||
            s.tf2d.gmag_max != 2688 || opaque == 0)
            fail("--iso: tf2d %d table %p/%p gmag_max %u, %zu nodes with opacity", (int)c->tf2d,
                 (const void *)s.tf2d.rgba, (void *)s.tf2d_storage, s.tf2d.gmag_max, opaque);
        scene_free(&s);
        if (s.tf2d_storage || s.tf2d.rgba)
            fail("scene_free left the 2D table");
    }
    /* without --gmag-max: the volume's largest gradient magnitude of the chosen operator */
    if (scene_of("--demo blobs --size 16x12 --iso 100 --gradient sobel", &o, &s) == 0) {
        const uint32_t want = tf2d_volume_gmag_max(&s.vol, QVR_GRADIENT_SOBEL);
        if (s.tf2d.gmag_max != want || s.cfg.gradient != QVR_GRADIENT_SOBEL)
            fail("--iso without --gmag-max: gmag_max %u, the volume's is %u", s.tf2d.gmag_max,
                 want);
        scene_free(&s);
    }
    /* an unshaded scene leaves every new field at the core's default */
    if (scene_of("--demo blobs --size 16x12", &o, &s) == 0) {
        const qvr_render_config *c = &s.cfg;
        if (c->shade || c->scatter || c->tf2d || s.tf2d_storage ||
            c->sabella_exposure != def.sabella_exposure || c->sabella_tau != def.sabella_tau)
            fail("an unshaded raycast scene changed the shading or Sabella fields");
        scene_free(&s);
    }
    /* Sabella: tau = ln 10 / G99, G99 the 99th percentile of the axis-aligned column integrals
     * of rho^gamma in unit distances, and exposure = tau; given values stand. On a uniform
     * 8x8x8 raw volume every column holds 8 voxels: value 255 (rho 1) gives G99 = 8, so
     * ln 10 / 8 * 65536 = 18862.8 -> 18863; at --unit-distance 2, G99 = 4 -> 37726; value 128 at
     * --gamma 2, G99 = 8 (128/255)^2 = 2.01572 -> 74863 */
    static const struct {
        uint8_t value;
        const char *words;
        qvr_q16 tau, exposure;
    } sab[] = {
        {255, "--method sabella", 18863, 18863},
        {255, "--method sabella --unit-distance 2 --exposure 0.5", 37726, 32768},
        {128, "--method sabella --gamma 2", 74863, 74863},
        {255, "--method sabella --tau 2", 131072, 131072},
        {0, "--method sabella --exposure 1024", 65536, 1 << 26}, /* empty: the core's tau 1 */
        {255, "--method sabella --tau 0.5 --exposure 1024", 32768, 1 << 26},
    };
    char raw[] = "/tmp/qvr-test-options-XXXXXX";
    const int fd = mkstemp(raw);
    checks++;
    if (fd < 0) {
        fail("mkstemp: cannot make the Sabella test volume");
        return;
    }
    close(fd);
    for (size_t k = 0; k < sizeof sab / sizeof *sab; k++) {
        uint8_t voxels[512];
        memset(voxels, sab[k].value, sizeof voxels);
        FILE *f = fopen(raw, "wb");
        if (!f || fwrite(voxels, 1, sizeof voxels, f) != sizeof voxels || fclose(f) != 0) {
            fail("cannot write %s", raw);
            break;
        }
        char words[512];
        snprintf(words, sizeof words, "--volume %s --dims 8,8,8 --size 16x12 %s", raw,
                 sab[k].words);
        if (scene_of(words, &o, &s) != 0)
            continue;
        if (s.cfg.sabella_tau != sab[k].tau || s.cfg.sabella_exposure != sab[k].exposure)
            fail("value %u, %s: tau %d exposure %d, expected %d and %d", sab[k].value, sab[k].words,
                 (int)s.cfg.sabella_tau, (int)s.cfg.sabella_exposure, (int)sab[k].tau,
                 (int)sab[k].exposure);
        scene_free(&s);
    }
    remove(raw);
}

static void test_shade_refusals(void)
{
    static const char *const cmds[] = {"render", "reference", "stream"};
    for (int c = 0; c < 3; c++) {
        const char *cmd = cmds[c];
        refused(cmd, "--ambient 0.2", "--ambient applies only with --shade");
        refused(cmd, "--scatter --shininess 3", "--shininess applies only with --shade|--scatter");
        refused(cmd, "--light 1,2", "--light applies only with --shade or --scatter");
        refused(cmd, "--normals precomputed", "--normals applies only with --shade, --tf2d or --iso");
        refused(cmd, "--shade --light-grid 1", "--light-grid applies only with --scatter");
        refused(cmd, "--gmag-max 3", "--gmag-max applies only with --iso");
        refused(cmd, "--method sabella --shade", "--shade does not apply to --method sabella|raycast");
        refused(cmd, "--method hsplat --iso 3", "--iso does not apply to --method hsplat|raycast");
        refused(cmd, "--integrate preint --iso 3", "--iso does not apply to --integrate preint|uniform and cell");
        refused(cmd, "--iso 3 --tf2d x", "give either --iso or --tf2d, not both");
        refused(cmd, "--tf2d x --tf mri", "--tf does not apply with --tf2d");
        refused(cmd, "--exposure 1", "--exposure does not apply to --method raycast|sabella");
        refused(cmd, "--method sabella --exposure 0", "--exposure 0: expected a number in [1/1024, 1024]");
        refused(cmd, "--shade --light 0,-91", "--light 0,-91: expected AZ,EL or AZ,EL,world|EL in [-90, 90]");
        refused(cmd, "--iso 5,5", "--iso 5,5|increasing; 5 follows 5");
    }
    /* accepted: --light2 alone, every model together */
    cli_options o;
    accepted("render", "--shade --scatter --light2 1,2 --ambient 0 --albedo 0 --iso 1,2 --normals precomputed", &o);
    accepted("reference", "--shade --tf2d x --integrate cell --gradient sobel --light-grid 0 --scatter", &o);
    accepted("stream", "--scatter --light 1,2,world --light2 3,4 --albedo 1", &o);
    if (o.light[0].azimuth != 1 || !o.light[0].world || o.light[1].elevation != 4 ||
        o.light[1].world || !o.have_light || !o.have_light2 || o.albedo != 1)
        fail("--light 1,2,world --light2 3,4 --albedo 1: stored %g,%g,%d %g,%g,%d albedo %g",
             o.light[0].azimuth, o.light[0].elevation, (int)o.light[0].world, o.light[1].azimuth,
             o.light[1].elevation, (int)o.light[1].world, o.albedo);
    accepted("render", "--iso 0,65535 --iso-width 0.0625", &o);
    if (o.iso_n != 2 || o.iso[0] != 0 || o.iso[1] != 65535 || o.iso_width != 0.0625)
        fail("--iso 0,65535 --iso-width 0.0625: stored %zu values %g %g width %g", o.iso_n,
             o.iso[0], o.iso[1], o.iso_width);
}

static qvr_q16 q16(double x) { return (qvr_q16)floor(x * 65536.0 + 0.5); }

static bool same_channel(const qvr_sabella_channel *a, const qvr_sabella_channel *b)
{
    if (a->in_lo != b->in_lo || a->in_hi != b->in_hi || a->out_lo != b->out_lo ||
        a->out_hi != b->out_hi || a->curve_points != b->curve_points)
        return false;
    for (uint32_t k = 0; k < a->curve_points && k < QVR_SABELLA_CURVE_POINTS; k++)
        if (a->curve_x[k] != b->curve_x[k] || a->curve_y[k] != b->curve_y[k])
            return false;
    return true;
}

static bool same_mapping(const qvr_sabella_mapping *a, const qvr_sabella_mapping *b)
{
    return same_channel(&a->hue, &b->hue) && same_channel(&a->sat, &b->sat) &&
           same_channel(&a->val, &b->val);
}

static void test_sabella_mapping_scene(void)
{
    const qvr_sabella_mapping def = qvr_sabella_mapping_default();
    cli_options o;
    scene_desc s;
    if (scene_of("--demo blobs --size 16x12 --method sabella --map mdi", &o, &s) == 0) {
        checks += 4;
        if (s.cfg.sabella_map != QVR_SABELLA_MAP_MDI || s.cfg.sabella_mapping != &s.sabella_mapping)
            fail("--map mdi: map %d, mapping %p (the scene's is %p)", (int)s.cfg.sabella_map,
                 (const void *)s.cfg.sabella_mapping, (void *)&s.sabella_mapping);
        if (!same_mapping(&s.sabella_mapping, &def))
            fail("--map mdi alone: not qvr_sabella_mapping_default()");
        if (s.cfg.sabella_exposure != 0)
            fail("--map mdi: exposure %d, expected 0 (the value range replaces it)",
                 s.cfg.sabella_exposure);
        if (s.cfg.sabella_stop_all)
            fail("--map mdi: sabella_stop_all without --quantities-stop-early");
        scene_free(&s);
    }
    /* every decimal rounded half up to Q16.16 once; the value range is tau I with the tau the
     * core gets (0.3 quantises to 19661/65536, so I1 = 10 becomes 196610, not 196608) */
    if (scene_of("--demo blobs --size 16x12 --method sabella --tau 0.3 --map mci "
                 "--hue-range 0.1,0.8 --hue 300,60.5 --sat-range 0.2,0.7 --sat 0.9,0.1 "
                 "--val-range 0.5,10 --val 0.25,0.75 --val-curve 0,0,0.3,0.7,1,1 "
                 "--quantities-stop-early", &o, &s) == 0) {
        const qvr_sabella_mapping *m = &s.sabella_mapping;
        const double tau = 19661.0 / 65536.0;
        checks += 5;
        if (s.cfg.sabella_tau != 19661 || s.cfg.sabella_map != QVR_SABELLA_MAP_MCI ||
            !s.cfg.sabella_stop_all)
            fail("--tau 0.3 --map mci --quantities-stop-early: tau %d map %d stop_all %d",
                 s.cfg.sabella_tau, (int)s.cfg.sabella_map, (int)s.cfg.sabella_stop_all);
        if (m->hue.in_lo != 6554 || m->hue.in_hi != 52429 || m->hue.out_lo != 300 * 65536 ||
            m->hue.out_hi != q16(60.5) || m->hue.curve_points != 0)
            fail("hue channel: %d %d %d %d (%u points)", m->hue.in_lo, m->hue.in_hi,
                 m->hue.out_lo, m->hue.out_hi, m->hue.curve_points);
        if (m->sat.in_lo != q16(0.2) || m->sat.in_hi != q16(0.7) || m->sat.out_lo != q16(0.9) ||
            m->sat.out_hi != q16(0.1))
            fail("sat channel: %d %d %d %d", m->sat.in_lo, m->sat.in_hi, m->sat.out_lo,
                 m->sat.out_hi);
        if (m->val.in_lo != q16(0.5 * tau) || m->val.in_hi != 196610 ||
            m->val.out_lo != q16(0.25) || m->val.out_hi != q16(0.75))
            fail("val channel: %d %d %d %d (expected in %d 196610)", m->val.in_lo,
                 m->val.in_hi, m->val.out_lo, m->val.out_hi, q16(0.5 * tau));
        if (m->val.curve_points != 3 || m->val.curve_x[0] != 0 || m->val.curve_x[1] != 19661 ||
            m->val.curve_x[2] != 65536 || m->val.curve_y[1] != 45875 || m->val.curve_y[2] != 65536)
            fail("--val-curve 0,0,0.3,0.7,1,1: %u points, x1 %d y1 %d", m->val.curve_points,
                 m->val.curve_x[1], m->val.curve_y[1]);
        scene_free(&s);
    }
    /* no map: nothing of the mapping reaches the core */
    if (scene_of("--demo blobs --size 16x12 --method sabella --save-quantities /dev/null/x", &o,
                 &s) == 0) {
        checks++;
        if (s.cfg.sabella_map != QVR_SABELLA_MAP_NONE || s.cfg.sabella_mapping ||
            s.cfg.sabella_stop_all || s.cfg.sabella_exposure != s.cfg.sabella_tau)
            fail("--save-quantities without --map: map %d mapping %p stop_all %d exposure %d",
                 (int)s.cfg.sabella_map, (const void *)s.cfg.sabella_mapping,
                 (int)s.cfg.sabella_stop_all, s.cfg.sabella_exposure);
        scene_free(&s);
    }
    checks++;
    if (cli_command_bit("remap") != CLI_CMD_REMAP || strcmp(cli_command_name(CLI_CMD_REMAP), "remap"))
        fail("the remap command bit");
}

/* Every frame of a mapping animation is a mapping the core accepts, frames 0 and P are the
 * one given, and the frame points cfg.sabella_mapping at its own copy. */
static void test_sabella_animations(void)
{
    static const char *const scenes[] = {
        "--map mdi",
        "--map mci --hue 10,350 --sat-range 0.5,0.500016 --val-range 0,0.0001",
        "--map mdi --hue 200,200 --hue-range 0.3,0.300016 --sat 0,1",
        "--map mci --hue 0,359.99 --val-range 3,40 --tau 1.5",
    };
    static const anim_kind kinds[] = {ANIM_MAP_HUE, ANIM_MAP_SAT, ANIM_MAP_VAL};
    static const uint32_t periods[] = {1, 2, 3, 4, 7, 120, 1000000};
    for (size_t sc = 0; sc < sizeof scenes / sizeof *scenes; sc++) {
        char words[300];
        cli_options o;
        scene_desc s;
        snprintf(words, sizeof words, "--demo blobs --size 8x8 --method sabella %s", scenes[sc]);
        if (scene_of(words, &o, &s) != 0)
            continue;
        for (size_t ki = 0; ki < 3; ki++)
            for (size_t pi = 0; pi < sizeof periods / sizeof *periods; pi++) {
                const uint32_t P = periods[pi];
                anim_state a;
                char err[256];
                checks++;
                if (anim_init(&a, &s, kinds[ki], P, err, sizeof err) != 0) {
                    fail("%s --animate %s --period %u: %s", scenes[sc], anim_name(kinds[ki]), P,
                         err);
                    continue;
                }
                /* every phase for short periods, a spread of them for the long ones */
                const uint64_t step = P > 1000 ? P / 997 : 1;
                int bad = 0;
                for (uint64_t k = 0; k <= P && bad < 3; k += (k + step > P && k < P) ? P - k : step) {
                    scene_desc f;
                    anim_frame(&a, &s, k, &f);
                    if (f.cfg.sabella_mapping != &f.sabella_mapping ||
                        qvr_sabella_mapping_check(f.cfg.sabella_mapping) != QVR_OK ||
                        ((k == 0 || k == P) && !same_mapping(&f.sabella_mapping, &s.sabella_mapping))) {
                        fail("%s --animate %s --period %u: frame %llu's mapping is invalid or "
                             "not the given one", scenes[sc], anim_name(kinds[ki]), P,
                             (unsigned long long)k);
                        bad++;
                    }
                }
                anim_free(&a);
            }
        scene_free(&s);
    }
}

/* ---- the V-buffer (issue 14) ---------------------------------------------------------------- */

static void test_vbuffer_parse(void)
{
    cli_options o;
    accepted("render", "--method vbuffer", &o);
    /* its integration is the cell scheme whether --integrate cell is given or not */
    if (o.method != QVR_METHOD_VBUFFER || o.have_vbuffer_rows ||
        cli_integration(&o) != QVR_INTEGRATE_CELL)
        fail("--method vbuffer: method %d, have_vbuffer_rows %d, integration %d (want %d, 0, cell)",
             (int)o.method, (int)o.have_vbuffer_rows, (int)cli_integration(&o),
             (int)QVR_METHOD_VBUFFER);
    accepted("render", "--method vbuffer --integrate cell --vbuffer-rows 7 --size 9x7", &o);
    if (!o.have_vbuffer_rows || o.vbuffer_rows != 7 || cli_integration(&o) != QVR_INTEGRATE_CELL)
        fail("--vbuffer-rows 7 --integrate cell: rows %u integration %d", o.vbuffer_rows,
             (int)cli_integration(&o));
    /* the ray casters keep the integration given (default uniform) */
    accepted("render", "--method raycast", &o);
    if (cli_integration(&o) != QVR_INTEGRATE_UNIFORM)
        fail("--method raycast: integration %d, not uniform", (int)cli_integration(&o));
    accepted("render", "--method sabella --integrate preint", &o);
    if (cli_integration(&o) != QVR_INTEGRATE_PREINT)
        fail("--method sabella --integrate preint: integration %d", (int)cli_integration(&o));
    /* what applies to the V-buffer: the emission-absorption compositing, strips, threads,
     * camera, outputs */
    accepted("render", "--method vbuffer --order b2f --no-leap --strip-rows 3 --threads 2 "
             "--perspective --fov 40 --tf mri --unit-distance 2 --repeat 2 --stats", &o);
    accepted("render", "--method vbuffer --ert 1 --format rgb565 --dither --background 1,0,0.5 "
             "-o x.png --raw16 x.rgba", &o);
    accepted("render", "--method vbuffer --ert 0.5 --format gray8 --azimuth 30 --elevation -20 "
             "--distance 3 --ortho --view-height 2 --size 4096x1 --vbuffer-rows 1 -o x.png", &o);
    accepted("render", "--method vbuffer --window 10,200 --stats-json", &o);
    /* stream and reference take the same scene options */
    accepted("stream", "--method vbuffer --vbuffer-rows 4 --integrate cell --no-leap --dump-dir .",
             &o);
    accepted("reference", "--method vbuffer --vbuffer-rows 4 --order b2f --no-leap", &o);
    accepted("reference", "--method vbuffer --integrate cell --ert 0.9", &o);
}

static void test_vbuffer_refusals(void)
{
    static const char *const cmds[] = {"render", "reference", "stream"};
    for (int c = 0; c < 3; c++) {
        const char *cmd = cmds[c];
        /* only the cell scheme: no uniform step, no pre-integrated steps */
        refused(cmd, "--method vbuffer --integrate uniform",
                "--integrate uniform does not apply to --method vbuffer|cell scheme|use cell");
        refused(cmd, "--method vbuffer --integrate preint",
                "--integrate preint does not apply to --method vbuffer|use cell");
        refused(cmd, "--integrate uniform --method vbuffer",
                "--integrate uniform does not apply to --method vbuffer");
        /* --step is refused even at its default value: the method has no step */
        refused(cmd, "--method vbuffer --step 1",
                "--step does not apply to --method vbuffer|cell by cell|raycast, sabella and mip");
        refused(cmd, "--method vbuffer --integrate cell --step 0.5",
                "--step does not apply to --method vbuffer");
        /* shading, scattering, 2D TFs: the ray caster's */
        refused(cmd, "--method vbuffer --shade", "--shade does not apply to --method vbuffer|"
                "(it applies to --method raycast)");
        refused(cmd, "--method vbuffer --scatter", "--scatter does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --light 10,20", "--light does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --ambient 0.2", "--ambient does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --gradient sobel",
                "--gradient does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --iso 100", "--iso does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --tf2d x.tf2d", "--tf2d does not apply to --method vbuffer");
        /* Sabella */
        refused(cmd, "--method vbuffer --map mdi", "--map does not apply to --method vbuffer|sabella");
        refused(cmd, "--method vbuffer --gamma 2", "--gamma does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --tau 2", "--tau does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --exposure 2", "--exposure does not apply to --method vbuffer");
        /* splatting */
        refused(cmd, "--method vbuffer --kernel cone",
                "--kernel does not apply to --method vbuffer|splat and hsplat");
        refused(cmd, "--method vbuffer --kernel-radius 2",
                "--kernel-radius does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --splat-rows 4", "--splat-rows does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --lod-error 4", "--lod-error does not apply to --method vbuffer");
        refused(cmd, "--method vbuffer --lod-pixels 2", "--lod-pixels does not apply to --method vbuffer");
        /* back-to-front compositing never stops early, here as in the ray caster */
        refused(cmd, "--method vbuffer --order b2f --ert 0.5",
                "--ert does not apply to --order b2f");
        /* --vbuffer-rows: the V-buffer's, 1..height */
        refused(cmd, "--vbuffer-rows 4",
                "--vbuffer-rows does not apply to --method raycast|(it applies to --method vbuffer)");
        refused(cmd, "--method mip --vbuffer-rows 4", "--vbuffer-rows does not apply to --method mip");
        refused(cmd, "--method splat --vbuffer-rows 4",
                "--vbuffer-rows does not apply to --method splat|casts no rays");
        refused(cmd, "--method hsplat --vbuffer-rows 4", "--vbuffer-rows does not apply to --method hsplat");
        refused(cmd, "--method sabella --vbuffer-rows 4", "--vbuffer-rows does not apply to --method sabella");
        refused(cmd, "--method vbuffer --vbuffer-rows 0",
                "--vbuffer-rows 0: expected an integer in 1..height (at most 4096)");
        refused(cmd, "--method vbuffer --vbuffer-rows 4097", "--vbuffer-rows 4097|1..height");
        refused(cmd, "--method vbuffer --vbuffer-rows 2.5", "--vbuffer-rows 2.5|1..height");
        refused(cmd, "--method vbuffer --vbuffer-rows -1", "--vbuffer-rows -1|1..height");
        refused(cmd, "--method vbuffer --size 16x16 --vbuffer-rows 17",
                "--vbuffer-rows 17 is taller than the image (16 rows; --vbuffer-rows 1..height)");
        refused(cmd, "--method vbuffer --vbuffer-rows 3 --vbuffer-rows 3", "--vbuffer-rows is given twice");
        refused(cmd, "--method vbuffer --method raycast", "--method is given twice");
        /* the mip message of the same check is unchanged */
        refused(cmd, "--method mip --integrate preint",
                "--integrate preint does not apply to --method mip (a maximum is not an integral: "
                "use uniform or cell)");
    }
    /* refinement and the quantity file: qvr render's, not the V-buffer's */
    refused("render", "--method vbuffer --refine 2",
            "--refine does not apply to --method vbuffer|raycast, sabella and mip");
    refused("stream", "--method vbuffer --refine 2 --dump-dir .",
            "--refine does not apply to --method vbuffer");
    refused("render", "--method vbuffer --refine-levels 2",
            "--refine-levels does not apply to --method vbuffer");
    refused("render", "--method vbuffer --save-quantities q.qvrq",
            "--save-quantities does not apply to --method vbuffer");
    refused("render", "--method vbuffer --quantities-stop-early",
            "--quantities-stop-early does not apply to --method vbuffer");
    refused("reference", "--method vbuffer --threads 2", "--threads does not apply to qvr reference");
}

/* What cli_make_scene hands the core: the cell scheme, step 1, no refinement (the core's rules
 * for the method, qvr.h), the band height given or 0; and 0 bands for every other method. */
static void test_vbuffer_scene(void)
{
    static const struct {
        const char *words;
        qvr_method method;
        qvr_integration integration;
        uint32_t rows;
    } cases[] = {
        {"--method vbuffer", QVR_METHOD_VBUFFER, QVR_INTEGRATE_CELL, 0},
        {"--method vbuffer --integrate cell", QVR_METHOD_VBUFFER, QVR_INTEGRATE_CELL, 0},
        {"--method vbuffer --vbuffer-rows 1", QVR_METHOD_VBUFFER, QVR_INTEGRATE_CELL, 1},
        {"--method vbuffer --vbuffer-rows 12 --order b2f --perspective", QVR_METHOD_VBUFFER,
         QVR_INTEGRATE_CELL, 12},
        {"--method raycast --integrate cell", QVR_METHOD_EMISSION_ABSORPTION, QVR_INTEGRATE_CELL, 0},
        {"--method raycast", QVR_METHOD_EMISSION_ABSORPTION, QVR_INTEGRATE_UNIFORM, 0},
        {"--method splat --splat-rows 3", QVR_METHOD_SPLAT, QVR_INTEGRATE_UNIFORM, 0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char words[256];
        cli_options o;
        scene_desc s;
        snprintf(words, sizeof words, "--demo blobs --size 16x12 %s", cases[k].words);
        if (scene_of(words, &o, &s) != 0)
            continue;
        const qvr_render_config *c = &s.cfg;
        if (c->method != cases[k].method || c->integration != cases[k].integration ||
            c->vbuffer_rows != cases[k].rows || c->step != 65536 || c->refine_tol != 0)
            fail("%s: the core gets method %d integration %d vbuffer_rows %u step %d refine_tol %d",
                 words, (int)c->method, (int)c->integration, c->vbuffer_rows, (int)c->step,
                 (int)c->refine_tol);
        /* the core accepts it (qvr_mem_required is 0 for a configuration it refuses) */
        checks++;
        if (qvr_mem_required(&s.vol, c) == 0)
            fail("%s: the core refuses the configuration cli_make_scene built", words);
        scene_free(&s);
    }
}

static void test_vbuffer_help(void)
{
    static const unsigned cmds[] = {CLI_CMD_RENDER, CLI_CMD_REFERENCE, CLI_CMD_STREAM};
    static const char *const want[] = {
        "vbuffer (the V-buffer, Upson and Keeler",
        "raycast, sabella, mip, splat, hsplat, vbuffer (default raycast)",
        "\n  --vbuffer-rows N ", "1..height (at most 4096)", "[--method vbuffer]",
        "QVR_VBUFFER_PIXEL_BYTES per pixel",
        /* --integrate, --no-leap */
        "[--method raycast, sabella, mip, vbuffer]",
        /* --order, --ert, --unit-distance */
        "[--method raycast, sabella, splat, hsplat, vbuffer]",
        /* --tf */
        "[--method raycast, mip, splat, hsplat, vbuffer]",
    };
    for (int c = 0; c < 3; c++) {
        char *flat = help_flat(cmds[c]);
        checks++;
        if (!flat) {
            fail("open_memstream failed");
            return;
        }
        for (size_t k = 0; k < sizeof want / sizeof *want; k++)
            if (!strstr(flat, want[k]))
                fail("qvr help %s lacks '%s'", cli_command_name(cmds[c]), want[k]);
        /* the stats line names the V-buffer's counters (qvr render only: reference prints
         * its evaluations, stream its own summary) */
        if (cmds[c] == CLI_CMD_RENDER && !strstr(flat, "pixel_tests") )
            fail("qvr help render: --stats does not name pixel_tests");
        free(flat);
    }
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--print")) {
        char buf[8192];
        cli_volume_usage_generated(buf, sizeof buf);
        fputs(buf, stdout);
        return 0;
    }
    test_volume_usage();
    test_splat_parse();
    test_splat_refusals();
    test_splat_scene();
    test_splat_help();
    test_shade_scene();
    test_shade_refusals();
    test_sabella_mapping_scene();
    test_sabella_animations();
    test_vbuffer_parse();
    test_vbuffer_refusals();
    test_vbuffer_scene();
    test_vbuffer_help();
    if (failures) {
        printf("test_options: FAIL (%d of %d checks)\n", failures, checks);
        return 1;
    }
    printf("test_options: passed (%d checks: cli_volume_usage matches the option table; the "
           "splatting options' parsing, quantisation, refusals and help; the shading, "
           "scattering, 2D TF and Sabella options' scenes and refusals; Sabella's colour mapping "
           "and its animations; the V-buffer's options, refusals, scene and help)\n", checks);
    return 0;
}
