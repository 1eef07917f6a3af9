/*
 * main.c - the host program `qvr`: render (fixed-point core), reference (double precision),
 * compare, stream, info, convert, export-c, remap (cli/cmd_remap.c), tf (cli/cmd_tf.c), and help (`qvr help [CMD]`,
 * `qvr CMD --help|-h`; the option lists come from the option table, cli/options.c).
 *
 * Exit status: 0 success; 2 a bad option, unreadable or inconsistent input, or a failed render
 * or write (one line on stderr naming the problem, and no output file written); qvr stream
 * also 3 (a failure after streaming started, video/stream.h).
 */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "ref/compare.h"
#include "io/pixels.h"
#include "io/png_out.h"
#include "io/qvrq.h"
#include "ref/reference.h"
#include "ref/sabella_ref.h"
#include "render/scene.h"
#include "video/stream.h"

static const char commands_text[] =
    "qvr - fixed-point direct volume rendering, host simulator\n"
    "\n"
    "  qvr render    [options] -o OUT.png [--raw16 OUT.rgba] [--stats | --stats-json]\n"
    "                the fixed-point core\n"
    "  qvr reference [options] -o OUT.png [--raw16 OUT.rgba] [--stats | --stats-json]\n"
    "                the same scene in double precision (the accuracy yardstick; it takes the\n"
    "                scene options of qvr render so that one command line describes one scene;\n"
    "                --method splat|hsplat|vbuffer: the emission-absorption integral they\n"
    "                approximate)\n"
    "  qvr compare A.rgba B.rgba --size WxH [--json]\n"
    "                max abs error (8-bit LSB), RMSE (8-bit LSB), PSNR (dB, peak 1.0),\n"
    "                per channel R G B A and overall, of two --raw16 images\n"
    "  qvr stream    (--device /dev/videoN | --dump-dir DIR) [options]\n"
    "                an animation to a V4L2 output device at a steady rate, or to files\n"
    "  qvr info FILE [volume options] [--json]\n"
    "  qvr convert IN OUT [volume options] [...]\n"
    "  qvr export-c IN --name NAME [...]\n"
    "  qvr remap Q.qvrq [--map mdi|mci] [mapping options] -o OUT.png [--raw16 OUT.rgba]\n"
    "                colours a quantity file of --method sabella --save-quantities again,\n"
    "                without the volume and without casting a ray (qvr help remap)\n"
    "  qvr tf list | show NAME | import FILE -o TF | show2d FILE | auto [options] -o TF\n"
    "                the TF preset database, ParaView and 3D Slicer presets, 2D TF files, and\n"
    "                TFs suggested from the volume's boundaries (qvr help tf)\n"
    "  qvr help [CMD]   (also qvr CMD --help, qvr CMD -h): the options of CMD\n";

static const char status_text[] =
    "\nEvery option is given at most once; an option the command, method, integration,\n"
    "projection or format ignores is refused.\n"
    "Exit status: 0 success; 2 a bad option or input (one line on stderr, no output file\n"
    "written or destroyed); qvr stream: 3 a failure after streaming started (device gone, a\n"
    "frame file that cannot be written).\n";

/* `qvr help [CMD]`: 0, or 2 for an unknown command. */
static int help(FILE *f, const char *cmd)
{
    if (!cmd) {
        fputs(commands_text, f);
        fputs("\nOptions of render, reference and stream (qvr help CMD lists one command's):\n", f);
        cli_print_options_help(f, CLI_CMD_RENDER | CLI_CMD_REFERENCE | CLI_CMD_STREAM);
        fputs(status_text, f);
        return 0;
    }
    unsigned bit = cli_command_bit(cmd);
    if (bit == CLI_CMD_INFO || bit == CLI_CMD_CONVERT || bit == CLI_CMD_EXPORT_C) {
        fputs(bit == CLI_CMD_INFO ? info_usage : bit == CLI_CMD_CONVERT ? convert_usage
                                                                         : export_c_usage, f);
        return 0;
    }
    if (!strcmp(cmd, "tf")) {
        fputs(tf_usage, f);
        return 0;
    }
    if (bit == CLI_CMD_REMAP) {
        fputs(remap_usage, f);
        cli_print_options_help(f, bit);
        fputs(status_text, f);
        return 0;
    }
    if (!strcmp(cmd, "compare")) {
        fputs("qvr compare A.rgba B.rgba --size WxH [--json]\n"
              "  max abs error (8-bit LSB), RMSE (8-bit LSB), PSNR (dB, peak 1.0), per channel\n"
              "  R G B A and overall, of two --raw16 images of the same size\n", f);
        return 0;
    }
    if (!bit) {
        fprintf(stderr, "qvr help: unknown command %s (commands: render, reference, compare, "
                "stream, info, convert, export-c, remap, tf)\n", cmd);
        return 2;
    }
    if (bit == CLI_CMD_STREAM)
        fputs("qvr stream (--device /dev/videoN | --dump-dir DIR) [options]\n"
              "  renders an animation and writes it to a V4L2 output device at a steady rate\n"
              "  (frame k due at t0 + k/F), or with --dump-dir the same frames to files\n\n", f);
    else
        fprintf(f, "qvr %s [options] -o OUT.png [--raw16 OUT.rgba] [--stats | --stats-json]\n\n",
                cmd);
    if (bit == CLI_CMD_REFERENCE)
        fputs("  the scene of qvr render with the same options, in double precision. Options that\n"
              "  shape only the core's approximation (--step, --order, --ert, --no-leap,\n"
              "  --strip-rows, --integrate uniform|cell, the splatting options --kernel,\n"
              "  --kernel-radius, --splat-rows, --lod-error, --lod-pixels, the V-buffer's\n"
              "  --vbuffer-rows, and --normals and --light-grid, the core's precomputed normals\n"
              "  and light grid) are accepted with the methods qvr render takes them with, and\n"
              "  do not change it.\n"
              "  --shade, --scatter, --tf2d and --iso are the same models in double. --method\n"
              "  splat and hsplat give the reference of a splatting scene: the emission-absorption\n"
              "  integral, exactly as --method raycast; --method vbuffer that of a V-buffer\n"
              "  scene, the same integral, which it computes cell by cell.\n\n", f);
    cli_print_options_help(f, bit);
    fputs(status_text, f);
    return 0;
}

/* True if argv[2..] asks for help (--help or -h anywhere). */
static bool wants_help(int argc, char **argv)
{
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h"))
            return true;
    return false;
}

/* Prints "qvr CMD: msg" as one line (control characters of quoted values shown as '?'). */
static int fail(const char *cmd, const char *msg)
{
    fprintf(stderr, "qvr %s: ", cmd);
    for (const char *c = msg; *c; c++)
        fputc((unsigned char)*c < 0x20 || *c == 0x7f ? '?' : *c, stderr);
    fputc('\n', stderr);
    return 2;
}

/* The working memory the pyramid of an hsplat scene takes: qvr_mem_required of the scene minus
 * that of the same scene flat (--method splat); 0 if either query fails. */
static size_t pyramid_bytes(const scene_desc *s)
{
    qvr_render_config flat = s->cfg;
    flat.method = QVR_METHOD_SPLAT;
    flat.lod_error = 0;
    flat.lod_pixels = 0;
    size_t all = qvr_mem_required(&s->vol, &s->cfg), without = qvr_mem_required(&s->vol, &flat);
    return all && without && without <= all ? all - without : 0;
}

/* --stats / --stats-json of qvr render: the ray caster's counters always; for splat and hsplat
 * also the splatting counters; for hsplat the cost of the pyramid too (qvr_set_tf's time, which
 * rebuilds it, and the working memory with the pyramid's share); for vbuffer its own counters
 * (pixel_tests, fallback_rays, bands), and in the text form what each ray-caster counter
 * counts for it; with shading, scattering or a 2D TF the gradients evaluated and the light
 * grid's shadow samples. */
static void print_core_stats(const qvr_stats *st, const scene_run *run, const scene_desc *s,
                             bool json)
{
    const bool splat = s->cfg.method == QVR_METHOD_SPLAT || s->cfg.method == QVR_METHOD_HSPLAT;
    const bool hier = s->cfg.method == QVR_METHOD_HSPLAT;
    const bool vbuffer = s->cfg.method == QVR_METHOD_VBUFFER;
    /* the gradient and shadow counters with a model that takes them, or whenever counted */
    const bool shaded = s->cfg.shade || s->cfg.scatter || s->cfg.tf2d || st->gradients ||
                        st->shadow_samples;
    if (json) {
        printf("{\"rays_cast\":%u,\"pixels_skipped\":%u,\"samples\":%llu,\"cells_visited\":%llu,"
               "\"blocks_leapt\":%llu,\"rays_terminated_early\":%u,\"pixels_interpolated\":%u,",
               st->rays_cast, st->pixels_skipped, (unsigned long long)st->samples,
               (unsigned long long)st->cells_visited, (unsigned long long)st->blocks_leapt,
               st->rays_terminated_early, st->pixels_interpolated);
        if (splat)
            printf("\"splats\":%llu,\"splat_pixels\":%llu,\"nodes_visited\":%llu,"
                   "\"voxels_skipped\":%llu,\"sheets\":%u,\"bands\":%u,",
                   (unsigned long long)st->splats, (unsigned long long)st->splat_pixels,
                   (unsigned long long)st->nodes_visited, (unsigned long long)st->voxels_skipped,
                   st->sheets, st->bands);
        if (hier)
            printf("\"set_tf_ms\":%.3f,\"mem_required\":%zu,\"pyramid_bytes\":%zu,",
                   run->set_tf_ms, run->mem_bytes, pyramid_bytes(s));
        if (vbuffer)
            printf("\"pixel_tests\":%llu,\"fallback_rays\":%u,\"bands\":%u,",
                   (unsigned long long)st->pixel_tests, st->fallback_rays, st->bands);
        if (shaded)
            printf("\"gradients\":%llu,\"shadow_samples\":%llu,",
                   (unsigned long long)st->gradients, (unsigned long long)st->shadow_samples);
        printf("\"threads\":%u,\"render_ms_median\":%.3f,\"setup_ms\":%.3f}\n", run->threads,
               run->render_ms_median, run->setup_ms);
        return;
    }
    /* the V-buffer counts in the ray caster's counters: each line says what it means there */
    printf("rays_cast %u%s\n", st->rays_cast, vbuffer ? " (pixel rays set up)" : "");
    printf("pixels_skipped %u%s\n", st->pixels_skipped,
           vbuffer ? " (pixels outside the volume's projected box)" : "");
    printf("samples %llu%s\n", (unsigned long long)st->samples,
           vbuffer ? " (pixel-segments integrated)" : "");
    printf("cells_visited %llu%s\n", (unsigned long long)st->cells_visited,
           vbuffer ? " (cells projected)" : "");
    printf("blocks_leapt %llu%s\n", (unsigned long long)st->blocks_leapt,
           vbuffer ? " (transparent blocks skipped, per band)" : "");
    printf("rays_terminated_early %u%s\n", st->rays_terminated_early,
           vbuffer ? " (pixels whose opacity reached --ert)" : "");
    printf("pixels_interpolated %u\n", st->pixels_interpolated);
    if (vbuffer) {
        printf("pixel_tests %llu ((cell, pixel) pairs examined)\n",
               (unsigned long long)st->pixel_tests);
        printf("fallback_rays %u (perspective pixels whose ray does not follow the cell order, "
               "ray cast instead)\n", st->fallback_rays);
        printf("bands %u (passes over the cells)\n", st->bands);
    }
    if (splat) {
        printf("splats %llu\n", (unsigned long long)st->splats);
        printf("splat_pixels %llu\n", (unsigned long long)st->splat_pixels);
        printf("nodes_visited %llu\n", (unsigned long long)st->nodes_visited);
        printf("voxels_skipped %llu\n", (unsigned long long)st->voxels_skipped);
        printf("sheets %u\n", st->sheets);
        printf("bands %u\n", st->bands);
    }
    if (hier) {
        printf("set_tf ms %.3f\n", run->set_tf_ms);
        printf("mem_required %zu\n", run->mem_bytes);
        printf("pyramid_bytes %zu\n", pyramid_bytes(s));
    }
    if (shaded) {
        printf("gradients %llu\n", (unsigned long long)st->gradients);
        printf("shadow_samples %llu\n", (unsigned long long)st->shadow_samples);
    }
    printf("threads %u\n", run->threads);
    printf("render ms median %.3f\n", run->render_ms_median);
    printf("setup ms %.3f\n", run->setup_ms);
}

/* Writes the outputs atomically (cli_write_outputs); extra: the quantity file, or NULL. */
static int write_outputs(const char *cmd, const cli_options *o, const void *pixels,
                         const uint16_t *rgba16, out_pending *extra)
{
    char err[512];
    if (cli_write_outputs(o, pixels, rgba16, extra, err, sizeof err) != 0)
        return fail(cmd, err);
    return 0;
}

/* Prepares --save-quantities' file of records q (header from the scene, for origin). */
static int prepare_quantities(const char *cmd, const cli_options *o, const scene_desc *s,
                              const qvr_sabella_q *q, uint32_t origin, out_pending *p)
{
    char err[512];
    const qvrq_header h = qvrq_header_of(&s->vol, &s->cfg, origin);
    if (qvrq_prepare(p, o->save_quantities, &h, q, err, sizeof err) != 0)
        return fail(cmd, err);
    return 0;
}

static int parse_render_options(const char *cmd, cli_options *o, int argc, char **argv)
{
    char err[512];
    cli_defaults(o);
    o->command = cli_command_bit(cmd);
    if (cli_parse(o, argc, argv, 2, err, sizeof err) != 0)
        return fail(cmd, err);
    if (!o->out_png && !o->out_raw16 && !o->stats && !o->stats_json && !o->save_quantities)
        return fail(cmd, "nothing to do: give -o OUT.png, --raw16 OUT.rgba, --stats or "
                    "--save-quantities");
    return 0;
}

/* Renders the scene's quantities or its image in format (dither off for RGBA16) into out. */
static qvr_status render_as(const scene_desc *s, qvr_pixel_format format, void *out,
                            qvr_stats *stats, scene_run *run)
{
    scene_desc f = *s;
    f.cfg.format = format;
    if (format == QVR_PIXEL_SABELLA_Q) {
        /* the records hold no colour: the mapping, background and dither are the re-map's */
        f.cfg.sabella_map = QVR_SABELLA_MAP_NONE;
        f.cfg.sabella_mapping = NULL;
        f.cfg.dither = false;
    }
    if (format == QVR_PIXEL_RGBA16)
        f.cfg.dither = false;
    return scene_render_run(&f, out, stats, run);
}

/* Colours rows [0, height) of the records q with s's mapping into pixels of format (dither off
 * for RGBA16). */
static qvr_status remap_as(const scene_desc *s, qvr_pixel_format format, const qvr_sabella_q *q,
                           void *out)
{
    qvr_render_config c = s->cfg;
    c.format = format;
    if (format == QVR_PIXEL_RGBA16)
        c.dither = false;
    return qvr_sabella_remap(&c, q, (size_t)c.width * sizeof *q, 0, c.height, out,
                             (size_t)c.width * qvr_pixel_bytes(format));
}

/*
 * qvr render --save-quantities Q.qvrq: the rays are cast once (--repeat times, timed) into
 * the quantity records through the render pool; with --map, -o and --raw16 are those records
 * coloured by qvr_sabella_remap (the bytes a render with the map writes); without it they are
 * the plain grey image, rendered again (the grey is not a mapping of the records).
 */
static int render_quantities(const char *cmd, const cli_options *o, const scene_desc *s)
{
    char err[512];
    const size_t npix = (size_t)o->width * o->height;
    const bool map = s->cfg.sabella_map != QVR_SABELLA_MAP_NONE;
    qvr_sabella_q *q = malloc(npix * sizeof *q);
    void *pixels = o->out_png ? malloc(npix * qvr_pixel_bytes(s->cfg.format)) : NULL;
    uint16_t *rgba16 = o->out_raw16 ? malloc(npix * 8) : NULL;
    qvr_stats stats = {0};
    scene_run run = {o->threads, o->repeat, 0.0, 0.0, 0.0, 0};
    out_pending qf = {0};
    int rc = 0;
    if (!q || (o->out_png && !pixels) || (o->out_raw16 && !rgba16)) {
        rc = fail(cmd, "out of memory for the quantities and the image");
        goto done;
    }
    qvr_status st = render_as(s, QVR_PIXEL_SABELLA_Q, q, &stats, &run);
    if (st == QVR_OK && pixels)
        st = map ? remap_as(s, s->cfg.format, q, pixels)
                 : render_as(s, s->cfg.format, pixels, NULL, NULL);
    if (st == QVR_OK && rgba16)
        st = map ? remap_as(s, QVR_PIXEL_RGBA16, q, rgba16)
                 : render_as(s, QVR_PIXEL_RGBA16, rgba16, NULL, NULL);
    if (st != QVR_OK) {
        snprintf(err, sizeof err, "the core refused the scene: %s", qvr_status_str(st));
        rc = fail(cmd, err);
        goto done;
    }
    if (prepare_quantities(cmd, o, s, q, QVRQ_ORIGIN_CORE, &qf) != 0) {
        rc = 2;
        goto done;
    }
    rc = write_outputs(cmd, o, pixels, rgba16, &qf);
    if (rc == 0 && (o->stats || o->stats_json))
        print_core_stats(&stats, &run, s, o->stats_json);
done:
    free(q);
    free(pixels);
    free(rgba16);
    return rc;
}

static int cmd_render(int argc, char **argv)
{
    const char *cmd = "render";
    cli_options o;
    char err[512];
    if (parse_render_options(cmd, &o, argc, argv) != 0)
        return 2;
    scene_desc s;
    if (cli_make_scene(&o, &s, err, sizeof err) != 0)
        return fail(cmd, err);
    if (o.save_quantities) {
        int qrc = render_quantities(cmd, &o, &s);
        scene_free(&s);
        return qrc;
    }
    const size_t npix = (size_t)o.width * o.height;
    void *pixels = NULL;
    uint16_t *rgba16 = NULL;
    qvr_stats stats = {0};
    /* The first frame (the PNG's, else the raw16 one) is rendered --repeat times and timed. */
    scene_run run = {o.threads, o.repeat, 0.0, 0.0, 0.0, 0};
    scene_run run16 = {o.threads, 1, 0.0, 0.0, 0.0, 0};
    int rc = 0;
    /* The PNG is the core's own output in --format; the raw16 file is a second frame in RGBA16
     * (so both are exactly what the core produces in that format). */
    if (o.out_png || !o.out_raw16) {
        pixels = malloc(npix * qvr_pixel_bytes(s.cfg.format));
        if (!pixels) {
            rc = fail(cmd, "out of memory for the image");
            goto done;
        }
        qvr_status st = scene_render_run(&s, pixels, &stats, &run);
        if (st != QVR_OK) {
            snprintf(err, sizeof err, "the core refused the scene: %s", qvr_status_str(st));
            rc = fail(cmd, err);
            goto done;
        }
    }
    if (o.out_raw16) {
        scene_desc s16 = s;
        s16.cfg.format = QVR_PIXEL_RGBA16;
        s16.cfg.dither = false;
        rgba16 = malloc(npix * 8);
        if (!rgba16) {
            rc = fail(cmd, "out of memory for the raw16 image");
            goto done;
        }
        qvr_stats stats16 = {0};
        if (!pixels)
            run16.repeat = o.repeat;
        qvr_status st = scene_render_run(&s16, rgba16, &stats16, &run16);
        if (st != QVR_OK) {
            snprintf(err, sizeof err, "the core refused the scene: %s", qvr_status_str(st));
            rc = fail(cmd, err);
            goto done;
        }
        if (!pixels) {
            stats = stats16;
            run = run16;
        }
    }
    rc = write_outputs(cmd, &o, pixels, rgba16, NULL);
    if (rc == 0 && (o.stats || o.stats_json))
        print_core_stats(&stats, &run, &s, o.stats_json);
done:
    free(pixels);
    free(rgba16);
    scene_free(&s);
    return rc;
}

static int cmd_reference(int argc, char **argv)
{
    const char *cmd = "reference";
    cli_options o;
    char err[512];
    if (parse_render_options(cmd, &o, argc, argv) != 0)
        return 2;
    scene_desc s;
    if (cli_make_scene(&o, &s, err, sizeof err) != 0)
        return fail(cmd, err);
    /* The yardstick of a splatting scene is the integral it approximates (qvr help reference):
     * the emission-absorption model of --method raycast, with the same volume, TF, unit distance
     * and camera; the kernel, bands and level of detail only shape the approximation. So for
     * the V-buffer: the emission-absorption integral of --method raycast --integrate cell (its
     * cli_integration), which it computes in cell order; its bands shape only the memory. */
    if (s.cfg.method == QVR_METHOD_SPLAT || s.cfg.method == QVR_METHOD_HSPLAT ||
        s.cfg.method == QVR_METHOD_VBUFFER) {
        s.cfg.method = QVR_METHOD_EMISSION_ABSORPTION;
        s.cfg.splat_kernel = QVR_KERNEL_GAUSS;
        s.cfg.splat_radius = 0;
        s.cfg.splat_rows = 0;
        s.cfg.lod_error = 0;
        s.cfg.lod_pixels = 0;
        s.cfg.vbuffer_rows = 0;
    }
    const size_t npix = (size_t)o.width * o.height;
    double *rgba = malloc(npix * 4 * sizeof *rgba);
    void *pixels = malloc(npix * 3);
    uint16_t *rgba16 = malloc(npix * 8);
    int rc = 0;
    if (!rgba || !pixels || !rgba16) {
        rc = fail(cmd, "out of memory for the image");
        goto done;
    }
    ref_options ropt = {.tolerance = o.have_tolerance ? o.tolerance : 1e-5,
                        .tf2d = s.cfg.tf2d ? &s.tf2d : NULL};
    const bool map = s.cfg.sabella_map != QVR_SABELLA_MAP_NONE;
    out_pending qf = {0};
    qvr_status st = QVR_OK;
    if (map || o.save_quantities) {
        /* Sabella's quantities in double, rounded to the record (--tolerance bounds their
         * integrals, default the quantity reference's own 1e-6); with --map the image is the
         * double mapping of those records */
        ref_sabella_q *rq = malloc(npix * sizeof *rq);
        qvr_sabella_q *rec = malloc(npix * sizeof *rec);
        if (rq && rec)
            st = ref_sabella_quantities(&s.vol, &s.cam, &s.cfg,
                                        o.have_tolerance ? o.tolerance : 0.0, rq);
        const double tau = (double)s.cfg.sabella_tau / 65536.0;
        for (size_t k = 0; rq && rec && st == QVR_OK && k < npix; k++) {
            ref_sabella_to_record(&rq[k], tau, &rec[k]);
            if (map) {
                double v;
                ref_sabella_map(s.cfg.sabella_mapping, s.cfg.sabella_map, &rec[k], &rgba[4 * k],
                                &v);
                rgba[4 * k + 3] = v; /* the pixel is rgb + bg (1 - V): V is the alpha */
            }
        }
        int qrc = 0;
        if (!rq || !rec) {
            qrc = fail(cmd, "out of memory for the quantities");
        } else if (st != QVR_OK) {
            snprintf(err, sizeof err, "the scene is invalid: %s", qvr_status_str(st));
            qrc = fail(cmd, err);
        } else if (o.save_quantities) {
            qrc = prepare_quantities(cmd, &o, &s, rec, QVRQ_ORIGIN_REFERENCE, &qf);
        }
        free(rq);
        free(rec);
        if (qrc != 0) {
            rc = qrc;
            goto done;
        }
    }
    if (!map && (o.out_png || o.out_raw16 || o.stats || o.stats_json))
        st = ref_render(&s.vol, s.tf, s.tf_n, &s.cam, &s.cfg, rgba, &ropt);
    if (st != QVR_OK) {
        out_abort(&qf);
        snprintf(err, sizeof err, "the scene is invalid: %s", qvr_status_str(st));
        rc = fail(cmd, err);
        goto done;
    }
    if (o.out_png || o.out_raw16) { /* else rgba holds nothing: --save-quantities alone */
        pixels_from_double(rgba, npix, s.cfg.background, o.format, pixels);
        pixels_from_double(rgba, npix, s.cfg.background, QVR_PIXEL_RGBA16, rgba16);
    }
    rc = write_outputs(cmd, &o, pixels, rgba16, o.save_quantities ? &qf : NULL);
    if (rc == 0 && o.stats_json)
        printf("{\"evaluations\":%llu}\n", ropt.evaluations);
    else if (rc == 0 && o.stats)
        printf("evaluations %llu\n", ropt.evaluations);
done:
    free(rgba);
    free(pixels);
    free(rgba16);
    scene_free(&s);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        help(stderr, NULL);
        return 2;
    }
    const char *c = argv[1];
    if (!strcmp(c, "help") || !strcmp(c, "--help") || !strcmp(c, "-h")) {
        if (argc > 3) {
            fprintf(stderr, "qvr help: give at most one command\n");
            return 2;
        }
        return help(stdout, argc == 3 ? argv[2] : NULL);
    }
    static const struct {
        const char *name;
        int (*run)(int, char **);
    } commands[] = {
        {"render", cmd_render},   {"reference", cmd_reference}, {"compare", compare_main},
        {"stream", stream_main},  {"info", info_main},          {"convert", convert_main},
        {"export-c", export_c_main},  {"remap", remap_main},      {"tf", tf_main},
    };
    for (size_t k = 0; k < sizeof commands / sizeof *commands; k++)
        if (!strcmp(c, commands[k].name)) {
            /* qvr tf has subcommands with their own help (qvr tf auto --help) */
            if (strcmp(c, "tf") != 0 && wants_help(argc, argv))
                return help(stdout, c);
            return commands[k].run(argc, argv);
        }
    fprintf(stderr, "qvr: unknown command %s (commands: render, reference, compare, stream, "
            "info, convert, export-c, remap, tf, help)\n", c);
    return 2;
}
