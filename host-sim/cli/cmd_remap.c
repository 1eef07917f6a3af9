/*
 * cmd_remap.c - `qvr remap Q.qvrq [--map mdi|mci] [mapping options] -o OUT.png [--raw16 OUT.rgba]
 * [--format F] [--background R,G,B] [--dither] [--time N]` and `qvr remap --info Q.qvrq`:
 * colours the quantity records of `qvr render|reference --method sabella --save-quantities`
 * again, with no volume and no ray: the file's header gives the size and tau (which turns
 * --val-range's I into the core's tau I), qvr_sabella_remap colours every row, and the image
 * outputs are written as qvr render writes them. With the same mapping the bytes equal those of
 * `qvr render --method sabella --map ...` of the scene the file was made from.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "io/qvrq.h"

const char remap_usage[] =
    "qvr remap Q.qvrq [--map mdi|mci] [mapping options] -o OUT.png [--raw16 OUT.rgba]\n"
    "          [--format F] [--background R,G,B] [--dither] [--time N]\n"
    "qvr remap --info Q.qvrq\n\n"
    "  Colours the per-ray quantities of a quantity file again, without the volume and\n"
    "  without casting a ray. The file is written by qvr render or qvr reference with\n"
    "  --method sabella --save-quantities Q.qvrq; with the same mapping, the bytes are those\n"
    "  of qvr render --method sabella --map ... of the scene. The file's header gives the\n"
    "  image size and tau (--val-range's I in unit distances becomes the core's tau I).\n"
    "  --raw16 is the RGBA16 re-map (rgb, alpha V), as qvr render --raw16 with --map.\n"
    "  --time N re-maps N times and prints the mean time of one re-map (compare with qvr\n"
    "  render --repeat N --stats). --info prints the header as one JSON object. The file is\n"
    "  checked on load (magic, version, record size, dims, size, CRC, ranges): a damaged or\n"
    "  foreign file is refused with one line.\n\n";

static int remap_fail(const char *msg)
{
    fputs("qvr remap: ", stderr);
    for (const char *c = msg; *c; c++)
        fputc((unsigned char)*c < 0x20 || *c == 0x7f ? '?' : *c, stderr);
    fputc('\n', stderr);
    return 2;
}

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

static void print_info(const qvrq_header *h)
{
    static const char *const integ[] = {"uniform", "cell", "preint"};
    printf("{\"format\":\"qvrq\",\"version\":%u,\"width\":%u,\"height\":%u,\"record_bytes\":%u,"
           "\"voxel_type\":\"%s\",\"gamma\":%.9g,\"tau\":%.9g,\"unit_distance\":%.9g,"
           "\"integration\":\"%s\",\"order\":\"%s\",\"stop_all\":%s,\"two_r\":%.17g,"
           "\"origin\":\"%s\"}\n",
           QVRQ_VERSION, h->width, h->height, QVRQ_RECORD_BYTES,
           h->voxel_type == QVR_VOXEL_U16 ? "u16" : "u8", h->sabella_gamma / 65536.0,
           h->sabella_tau / 65536.0, h->unit_distance / 65536.0, integ[h->integration],
           h->order == QVR_ORDER_BACK_TO_FRONT ? "b2f" : "f2b", h->stop_all ? "true" : "false",
           h->two_r, h->origin == QVRQ_ORIGIN_REFERENCE ? "reference" : "render");
}

/* Colours every row of q with cfg in format (dither off for RGBA16) into out. */
static qvr_status remap_all(const qvr_render_config *cfg, qvr_pixel_format format,
                            const qvr_sabella_q *q, void *out)
{
    qvr_render_config c = *cfg;
    c.format = format;
    if (format == QVR_PIXEL_RGBA16)
        c.dither = false;
    return qvr_sabella_remap(&c, q, (size_t)c.width * sizeof *q, 0, c.height, out,
                             (size_t)c.width * qvr_pixel_bytes(format));
}

int remap_main(int argc, char **argv)
{
    cli_options o;
    char err[512];
    cli_defaults(&o);
    o.command = CLI_CMD_REMAP;
    o.method = QVR_METHOD_SABELLA; /* the file's: the table's Sabella rows apply */
    o.sabella_map = QVR_SABELLA_MAP_MDI;
    for (int i = 2; i < argc;) {
        const char *arg = argv[i];
        const int r = cli_parse_option(&o, argc, argv, &i, err, sizeof err);
        if (r < 0)
            return remap_fail(err);
        if (r > 0)
            continue;
        if (arg[0] == '-' && arg[1] != '\0') {
            snprintf(err, sizeof err, "unknown option %.100s (see qvr help remap)", arg);
            return remap_fail(err);
        }
        if (o.quantities_in) {
            snprintf(err, sizeof err, "one quantity file only (%.100s and %.100s given)",
                     o.quantities_in, arg);
            return remap_fail(err);
        }
        o.quantities_in = arg;
        i++;
    }
    if (!o.quantities_in)
        return remap_fail("needs a quantity file Q.qvrq (see qvr help remap)");
    if (cli_check(&o, err, sizeof err) != 0)
        return remap_fail(err);
    const char *other = cli_first_given_except(&o, "--info");
    if (o.remap_info && other) {
        snprintf(err, sizeof err, "--info prints the file's header only: %s does not apply "
                 "with it", other);
        return remap_fail(err);
    }
    if (!o.remap_info && !o.out_png && !o.out_raw16 && !o.have_remap_time)
        return remap_fail("nothing to do: give -o OUT.png, --raw16 OUT.rgba, --time N or --info");

    qvrq_header h;
    qvr_sabella_q *q = NULL;
    if (qvrq_load(o.quantities_in, &h, o.remap_info ? NULL : &q, err, sizeof err) != 0)
        return remap_fail(err);
    if (o.remap_info) {
        print_info(&h);
        return 0;
    }
    o.width = h.width;
    o.height = h.height;
    /* The configuration of the render the file came from, as far as a re-map reads it: the
     * size, the Sabella model (tau for --val-range; qvr_sabella_remap refuses what qvr_init
     * would), and the user's map, mapping, format, background and dither. */
    qvr_render_config cfg = qvr_config_default(h.width, h.height);
    cfg.method = QVR_METHOD_SABELLA;
    cfg.sabella_gamma = h.sabella_gamma;
    cfg.sabella_tau = h.sabella_tau;
    cfg.unit_distance = h.unit_distance;
    cfg.integration = h.integration;
    cfg.order = h.order;
    cfg.sabella_stop_all = h.stop_all;
    cfg.format = o.format;
    cfg.dither = o.dither;
    if (o.have_background)
        for (int k = 0; k < 3; k++)
            cfg.background[k] = (uint16_t)floor(o.background[k] * 65535.0 + 0.5);
    qvr_sabella_mapping mapping;
    if (cli_make_mapping(&o, h.sabella_tau, &mapping, err, sizeof err) != 0) {
        free(q);
        return remap_fail(err);
    }
    cfg.sabella_map = o.sabella_map;
    cfg.sabella_mapping = &mapping;

    const size_t npix = (size_t)h.width * h.height;
    /* --time alone times the re-map into --format's pixels */
    void *pixels = o.out_png || !o.out_raw16 ? malloc(npix * qvr_pixel_bytes(cfg.format)) : NULL;
    uint16_t *rgba16 = o.out_raw16 ? malloc(npix * 8) : NULL;
    int rc = 0;
    if ((!pixels && (o.out_png || !o.out_raw16)) || (o.out_raw16 && !rgba16)) {
        rc = remap_fail("out of memory for the image");
        goto done;
    }
    qvr_status st = QVR_OK;
    double mean_ms = 0.0;
    if (o.have_remap_time) {
        const qvr_pixel_format tf = pixels ? cfg.format : QVR_PIXEL_RGBA16;
        void *dst = pixels ? pixels : (void *)rgba16;
        const double t0 = now_ms();
        for (uint32_t k = 0; st == QVR_OK && k < o.remap_time; k++)
            st = remap_all(&cfg, tf, q, dst);
        mean_ms = (now_ms() - t0) / o.remap_time;
    }
    if (st == QVR_OK && pixels)
        st = remap_all(&cfg, cfg.format, q, pixels);
    if (st == QVR_OK && rgba16)
        st = remap_all(&cfg, QVR_PIXEL_RGBA16, q, rgba16);
    if (st != QVR_OK) {
        snprintf(err, sizeof err, "the core refused the re-map: %s", qvr_status_str(st));
        rc = remap_fail(err);
        goto done;
    }
    if ((o.out_png || o.out_raw16) && cli_write_outputs(&o, pixels, rgba16, NULL, err,
                                                         sizeof err) != 0) {
        rc = remap_fail(err);
        goto done;
    }
    if (o.have_remap_time)
        printf("remap ms mean %.4f (%u re-maps of %ux%u)\n", mean_ms, o.remap_time, h.width,
               h.height);
done:
    free(q);
    free(pixels);
    free(rgba16);
    return rc;
}
