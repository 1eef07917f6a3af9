/*
 * cli.c - render options -> scene_desc (see cli.h).
 */
#include "cli/cli.h"
#include "cli/commands.h"

#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/demo_volumes.h"
#include "render/render_pool.h"
#include "io/tf.h"

const char cli_usage_options[] =
    "Volume (default --demo ml41):\n"
    "  --volume FILE          a NRRD file (detected by its \"NRRD\" magic; read with Teem), or a\n"
    "                         raw file described by --dims (then --type, --offset)\n"
    "  --demo NAME            built-in volume: " DEMO_NAMES "\n"
    "  --dims X,Y,Z           raw voxel counts (x fastest); the file length minus --offset must\n"
    "                         equal X*Y*Z*bytes exactly\n"
    "  --type T               raw voxel type: u8 (default), u16le, u16be, i16le, i16be, f32le\n"
    "  --offset BYTES         raw header bytes to skip (default 0)\n"
    "  --spacing SX,SY,SZ     voxel spacing in world units (default: NRRD header, else 1,1,1)\n"
    "  --window LO,HI         map file values LO..HI to the full voxel range (see below)\n"
    "Data types: u8 stays u8 (with --window: mapped to 0..255); u16 stays u16 (with --window:\n"
    "  mapped to 0..65535); i16, f32 (and NRRD's other types) are windowed to u16 0..65535, the\n"
    "  default window being the data's min..max. Mapping floor((v-LO)*M/(HI-LO) + 0.5) clamped\n"
    "  to 0..M (round half up). A constant volume maps to 0. NaN or infinite voxels are an error.\n"
    "Transfer function:\n"
    "  --tf FILE|PRESET       a preset (default vtk-ramp) or a TF file. Presets:\n"
    "                         " TF_PRESET_NAMES ";\n"
    "                         defined on 0..255, values scaled by 257 for u16 volumes\n"
    "                         FILE: lines `value r g b alpha`, # comments; value as the core\n"
    "                         sees the voxel (0..255 u8, 0..65535 u16, after --window)\n"
    "Rendering:\n"
    "  --method M             raycast (emission-absorption, default), sabella, mip\n"
    "  --integrate I          uniform (default), cell (per-cell pre-integrated) or preint\n"
    "                         (uniform steps, each segment pre-integrated)\n"
    "  --step S               uniform sample spacing in smallest-voxel-spacing units (default 1,\n"
    "                         range 1/1024..4)\n"
    "  --order O              f2b (default) or b2f\n"
    "  --ert T                stop a ray once its opacity reaches T, in (0,1]; 1 = never early;\n"
    "                         default 1-2^-9 (neglected light < 1/510, half an 8-bit LSB)\n"
    "  --no-leap              do not leap transparent blocks\n"
    "  --unit-distance U      opacity unit distance in smallest spacings (default 1)\n"
    "  --gamma G, --tau T     Sabella exponent (0.1..8) and extinction (0.001..1000)\n"
    "  --strip-rows N         rows per strip handed to the sink (default: the core's)\n"
    "  --dither               ordered dithering (rgb565 only; qvr render only)\n"
    "  --refine TOL           adaptive image-space refinement: squares whose corner rays differ\n"
    "                         by at most TOL (8-bit LSB, 0..255) are interpolated; 0 (default)\n"
    "                         casts every ray (qvr render, qvr stream)\n"
    "  --refine-levels L      log2 of the coarsest refinement square, 1..6 (default 3; needs\n"
    "                         --refine TOL > 0)\n"
    "  --threads N            render threads on one shared context, 1..256 (default: the online\n"
    "                         CPUs); the image is the same for any N (qvr render, qvr stream)\n"
    "  --repeat N             qvr render: render the frame N times (1..100000, default 1) and\n"
    "                         report the median time with --stats\n"
    "Camera (orbit around the origin, up = +Z):\n"
    "  --ortho (default) | --perspective [--fov DEG (1..170, default 30)]\n"
    "  --azimuth A, --elevation E   degrees (default 0, 0: looking along +Y)\n"
    "  --distance D           eye distance in world units (default: fits the bounding sphere)\n"
    "  --view-height H        orthographic view height in world units (default: the bounding\n"
    "                         sphere's diameter)\n"
    "Output:\n"
    "  --size WxH             image size (default 256x256)\n"
    "  --format F             rgb888 (default), rgb565 (PNG expanded to 8-bit by bit\n"
    "                         replication), gray8 (8-bit grey PNG)\n"
    "  --background R,G,B     background colour in [0,1] (default 0,0,0)\n"
    "  -o OUT.png             the image\n"
    "  --raw16 OUT.rgba       premultiplied RGBA (no background), 16-bit little-endian per\n"
    "                         channel, rows top-down\n"
    "  --stats | --stats-json render statistics as `name value` lines, or one JSON object, with\n"
    "                         the median frame time and the setup time (qvr_init + qvr_set_tf)\n"
    "                         in ms (qvr reference: its field evaluations)\n"
    "  --tolerance E          qvr reference only: target absolute error per channel (default 1e-5)\n";

static void set_err(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void set_err(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

void cli_defaults(cli_options *o)
{
    memset(o, 0, sizeof *o);
    o->demo_name = "ml41";
    o->raw.type = VIO_U8;
    o->spacing[0] = o->spacing[1] = o->spacing[2] = 1.0;
    o->tf_spec = "vtk-ramp";
    o->method = QVR_METHOD_EMISSION_ABSORPTION;
    o->integration = QVR_INTEGRATE_UNIFORM;
    o->order = QVR_ORDER_FRONT_TO_BACK;
    o->step = 1.0;
    o->projection = QVR_ORTHOGRAPHIC;
    o->width = o->height = 256;
    o->format = QVR_PIXEL_RGB888;
    o->refine_levels = 3;
    o->threads = pool_default_threads();
    o->repeat = 1;
}

/* A whole string as a finite double. */
static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

/* Exactly n comma-separated doubles. */
static int parse_list(const char *s, int n, double *out)
{
    char buf[256];
    if (strlen(s) >= sizeof buf)
        return -1;
    strcpy(buf, s);
    char *p = buf;
    for (int k = 0; k < n; k++) {
        char *comma = strchr(p, ',');
        if ((k < n - 1) != (comma != NULL))
            return -1;
        if (comma)
            *comma = '\0';
        if (parse_double(p, &out[k]) != 0)
            return -1;
        p = comma ? comma + 1 : p;
    }
    return 0;
}

/* A whole string as an unsigned decimal integer (no sign). */
static int parse_u64(const char *s, uint64_t *out)
{
    if (*s < '0' || *s > '9')
        return -1;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (*end != '\0' || errno == ERANGE)
        return -1;
    *out = v;
    return 0;
}

/* An integer option in [lo, hi]: 0, or -1 for anything else. */
static int parse_u32_in(const char *s, uint32_t lo, uint32_t hi, uint32_t *out)
{
    uint64_t v;
    if (parse_u64(s, &v) != 0 || v < lo || v > hi)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

static int parse_dims(const char *s, uint64_t d[3])
{
    char buf[128];
    if (strlen(s) >= sizeof buf)
        return -1;
    strcpy(buf, s);
    char *p = buf;
    for (int k = 0; k < 3; k++) {
        char *comma = strchr(p, ',');
        if ((k < 2) != (comma != NULL))
            return -1;
        if (comma)
            *comma = '\0';
        if (parse_u64(p, &d[k]) != 0)
            return -1;
        p = comma ? comma + 1 : p;
    }
    return 0;
}

static int parse_size(const char *s, uint32_t *w, uint32_t *h)
{
    char buf[64];
    if (strlen(s) >= sizeof buf)
        return -1;
    strcpy(buf, s);
    char *x = strchr(buf, 'x');
    if (!x)
        return -1;
    *x = '\0';
    uint64_t a, b;
    if (parse_u64(buf, &a) != 0 || parse_u64(x + 1, &b) != 0)
        return -1;
    if (a < 1 || b < 1 || a > QVR_MAX_IMAGE_DIM || b > QVR_MAX_IMAGE_DIM)
        return -1;
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return 0;
}

/* Options that take no value. */
static const char *const flag_options[] = {"--no-leap", "--ortho", "--perspective", "--stats",
                                           "--stats-json", "--dither"};
/* Options that take one value. */
static const char *const value_options[] = {
    "--volume", "--demo", "--dims", "--type", "--offset", "--spacing", "--window", "--tf",
    "--method", "--integrate", "--step", "--order", "--ert", "--unit-distance", "--gamma",
    "--tau", "--strip-rows", "--fov", "--azimuth", "--elevation", "--distance",
    "--view-height", "--size", "--format", "--background", "-o", "--raw16", "--tolerance",
    "--refine", "--refine-levels", "--threads", "--repeat"};

static bool in_list(const char *name, const char *const *list, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (strcmp(name, list[k]) == 0)
            return true;
    return false;
}

#define BAD(...) do { set_err(err, errlen, __VA_ARGS__); return -1; } while (0)

int cli_parse_option(cli_options *o, int argc, char **argv, int *i, char *err, size_t errlen)
{
    const char *arg = argv[*i];
    char name[32];
    const char *val = NULL;
    const char *eq = strncmp(arg, "--", 2) == 0 ? strchr(arg, '=') : NULL;
    size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
    if (nlen >= sizeof name)
        return 0;
    memcpy(name, arg, nlen);
    name[nlen] = '\0';

    bool is_flag = in_list(name, flag_options, sizeof flag_options / sizeof *flag_options);
    bool is_value = in_list(name, value_options, sizeof value_options / sizeof *value_options);
    if (!is_flag && !is_value)
        return 0;
    if (is_flag && eq)
        BAD("%s takes no value", name);
    if (is_value) {
        if (eq)
            val = eq + 1;
        else if (*i + 1 < argc)
            val = argv[++*i];
        else
            BAD("%s needs a value", name);
    }
    (*i)++;

    if (!strcmp(name, "--no-leap")) o->no_leap = true;
    else if (!strcmp(name, "--ortho")) o->projection = QVR_ORTHOGRAPHIC;
    else if (!strcmp(name, "--perspective")) o->projection = QVR_PERSPECTIVE;
    else if (!strcmp(name, "--stats")) o->stats = true;
    else if (!strcmp(name, "--stats-json")) o->stats_json = true;
    else if (!strcmp(name, "--dither")) o->dither = true;
    else if (!strcmp(name, "--volume")) o->volume_path = val;
    else if (!strcmp(name, "--demo")) {
        o->demo_name = val;
        o->have_demo = true;
    }
    else if (!strcmp(name, "--dims")) {
        if (parse_dims(val, o->raw.dims) != 0)
            BAD("--dims %s: expected three non-negative integers X,Y,Z", val);
        o->have_dims = true;
    } else if (!strcmp(name, "--type")) {
        if (vio_parse_type(val, &o->raw.type) != 0)
            BAD("--type %s: expected u8, u16le, u16be, i16le, i16be or f32le", val);
        o->have_type = true;
    } else if (!strcmp(name, "--offset")) {
        if (parse_u64(val, &o->raw.offset) != 0)
            BAD("--offset %s: expected a non-negative byte count", val);
        o->have_offset = true;
    } else if (!strcmp(name, "--spacing")) {
        if (parse_list(val, 3, o->spacing) != 0)
            BAD("--spacing %s: expected three numbers SX,SY,SZ", val);
        for (int a = 0; a < 3; a++)
            if (!(o->spacing[a] > 0 && o->spacing[a] <= QVR_MAX_SPACING))
                BAD("--spacing %s: each spacing must be in (0, %d]", val, QVR_MAX_SPACING);
        o->have_spacing = true;
    } else if (!strcmp(name, "--window")) {
        double w[2];
        if (parse_list(val, 2, w) != 0 || !(w[0] < w[1]))
            BAD("--window %s: expected LO,HI with LO < HI", val);
        o->window.enabled = true;
        o->window.lo = w[0];
        o->window.hi = w[1];
    } else if (!strcmp(name, "--tf")) o->tf_spec = val;
    else if (!strcmp(name, "--method")) {
        if (!strcmp(val, "raycast")) o->method = QVR_METHOD_EMISSION_ABSORPTION;
        else if (!strcmp(val, "sabella")) o->method = QVR_METHOD_SABELLA;
        else if (!strcmp(val, "mip")) o->method = QVR_METHOD_MIP;
        else BAD("--method %s: expected raycast, sabella or mip", val);
    } else if (!strcmp(name, "--integrate")) {
        if (!strcmp(val, "uniform")) o->integration = QVR_INTEGRATE_UNIFORM;
        else if (!strcmp(val, "cell")) o->integration = QVR_INTEGRATE_CELL;
        else if (!strcmp(val, "preint")) o->integration = QVR_INTEGRATE_PREINT;
        else BAD("--integrate %s: expected uniform, cell or preint", val);
    } else if (!strcmp(name, "--order")) {
        if (!strcmp(val, "f2b")) o->order = QVR_ORDER_FRONT_TO_BACK;
        else if (!strcmp(val, "b2f")) o->order = QVR_ORDER_BACK_TO_FRONT;
        else BAD("--order %s: expected f2b or b2f", val);
    } else if (!strcmp(name, "--step")) {
        /* The core's range, [64, 262144] in Q16.16; checked again after quantisation. */
        if (parse_double(val, &o->step) != 0 || !(o->step >= 1.0 / 1024 && o->step <= 4.0))
            BAD("--step %s: expected a number in [1/1024, 4] (smallest-spacing units)", val);
    } else if (!strcmp(name, "--ert")) {
        if (parse_double(val, &o->ert) != 0 || !(o->ert > 0.0 && o->ert <= 1.0))
            BAD("--ert %s: expected an opacity threshold in (0, 1]", val);
        o->have_ert = true;
    } else if (!strcmp(name, "--unit-distance")) {
        if (parse_double(val, &o->unit_distance) != 0 || !(o->unit_distance > 0.0))
            BAD("--unit-distance %s: expected a positive number", val);
        o->have_unit_distance = true;
    } else if (!strcmp(name, "--gamma")) {
        if (parse_double(val, &o->gamma) != 0 || !(o->gamma >= 0.1 && o->gamma <= 8.0))
            BAD("--gamma %s: expected a Sabella exponent in [0.1, 8]", val);
        o->have_gamma = true;
    } else if (!strcmp(name, "--tau")) {
        if (parse_double(val, &o->tau) != 0 || !(o->tau >= 1e-3 && o->tau <= 1e3))
            BAD("--tau %s: expected a Sabella extinction in [0.001, 1000]", val);
        o->have_tau = true;
    } else if (!strcmp(name, "--strip-rows")) {
        if (parse_u32_in(val, 1, QVR_MAX_IMAGE_DIM, &o->strip_rows) != 0)
            BAD("--strip-rows %s: expected an integer in 1..%d", val, QVR_MAX_IMAGE_DIM);
        o->have_strip_rows = true;
    } else if (!strcmp(name, "--fov")) {
        if (parse_double(val, &o->fov) != 0 || !(o->fov >= 1.0 && o->fov <= 170.0))
            BAD("--fov %s: expected degrees in [1, 170]", val);
        o->have_fov = true;
    } else if (!strcmp(name, "--azimuth")) {
        if (parse_double(val, &o->azimuth) != 0)
            BAD("--azimuth %s: expected a number of degrees", val);
    } else if (!strcmp(name, "--elevation")) {
        if (parse_double(val, &o->elevation) != 0)
            BAD("--elevation %s: expected a number of degrees", val);
    } else if (!strcmp(name, "--distance")) {
        if (parse_double(val, &o->distance) != 0 || !(o->distance > 0.0))
            BAD("--distance %s: expected a positive distance in world units", val);
        o->have_distance = true;
    } else if (!strcmp(name, "--view-height")) {
        if (parse_double(val, &o->view_height) != 0 || !(o->view_height > 0.0))
            BAD("--view-height %s: expected a positive height in world units", val);
        o->have_view_height = true;
    } else if (!strcmp(name, "--size")) {
        if (parse_size(val, &o->width, &o->height) != 0)
            BAD("--size %s: expected WxH with 1 <= W, H <= %d", val, QVR_MAX_IMAGE_DIM);
    } else if (!strcmp(name, "--format")) {
        if (!strcmp(val, "rgb888")) o->format = QVR_PIXEL_RGB888;
        else if (!strcmp(val, "rgb565")) o->format = QVR_PIXEL_RGB565;
        else if (!strcmp(val, "gray8")) o->format = QVR_PIXEL_GRAY8;
        else BAD("--format %s: expected rgb888, rgb565 or gray8", val);
    } else if (!strcmp(name, "--background")) {
        if (parse_list(val, 3, o->background) != 0)
            BAD("--background %s: expected three numbers R,G,B in [0,1]", val);
        for (int c = 0; c < 3; c++)
            if (!(o->background[c] >= 0.0 && o->background[c] <= 1.0))
                BAD("--background %s: each component must be in [0,1]", val);
        o->have_background = true;
    } else if (!strcmp(name, "-o")) o->out_png = val;
    else if (!strcmp(name, "--raw16")) o->out_raw16 = val;
    else if (!strcmp(name, "--refine")) {
        if (parse_double(val, &o->refine) != 0 || !(o->refine >= 0.0 && o->refine <= 255.0))
            BAD("--refine %s: expected a tolerance in [0, 255] (8-bit LSB; 0 = off)", val);
        o->have_refine = true;
    } else if (!strcmp(name, "--refine-levels")) {
        if (parse_u32_in(val, 1, QVR_MAX_REFINE_LEVELS, &o->refine_levels) != 0)
            BAD("--refine-levels %s: expected an integer in 1..%d", val, QVR_MAX_REFINE_LEVELS);
        o->have_refine_levels = true;
    } else if (!strcmp(name, "--threads")) {
        if (parse_u32_in(val, 1, POOL_MAX_THREADS, &o->threads) != 0)
            BAD("--threads %s: expected an integer in 1..%d", val, POOL_MAX_THREADS);
        o->have_threads = true;
    } else if (!strcmp(name, "--repeat")) {
        if (parse_u32_in(val, 1, 100000, &o->repeat) != 0)
            BAD("--repeat %s: expected an integer in 1..100000", val);
        o->have_repeat = true;
    } else if (!strcmp(name, "--tolerance")) {
        if (parse_double(val, &o->tolerance) != 0 || !(o->tolerance > 0.0 && o->tolerance < 1.0))
            BAD("--tolerance %s: expected a number in (0, 1)", val);
        o->have_tolerance = true;
    } else {
        BAD("%s: internal error: option not handled", name);
    }
    return 1;
}

int cli_check(const cli_options *o, char *err, size_t errlen)
{
    if (o->volume_path && o->have_demo)
        BAD("give either --volume or --demo, not both");
    if (o->have_fov && o->projection != QVR_PERSPECTIVE)
        BAD("--fov applies to --perspective only");
    if (o->have_view_height && o->projection == QVR_PERSPECTIVE)
        BAD("--view-height applies to the orthographic camera only (use --fov)");
    if (o->stats && o->stats_json)
        BAD("give either --stats or --stats-json, not both");
    if ((o->have_dims || o->have_type || o->have_offset) && !o->volume_path)
        BAD("--dims, --type and --offset describe a raw --volume FILE");
    if ((o->have_type || o->have_offset) && !o->have_dims)
        BAD("--type and --offset describe a raw file: give its --dims X,Y,Z too");
    if (o->dither && o->format != QVR_PIXEL_RGB565)
        BAD("--dither applies to --format rgb565 only");
    if (o->have_refine_levels && !(o->refine > 0.0))
        BAD("--refine-levels applies only with --refine TOL > 0");
    if (o->have_strip_rows && o->strip_rows > o->height)
        BAD("--strip-rows %u is taller than the image (%u rows)", o->strip_rows, o->height);
    return 0;
}

int cli_parse(cli_options *o, int argc, char **argv, int first, char *err, size_t errlen)
{
    for (int i = first; i < argc;) {
        const char *arg = argv[i];
        int r = cli_parse_option(o, argc, argv, &i, err, errlen);
        if (r < 0)
            return -1;
        if (r == 0)
            BAD("unknown option %s (see qvr help)", arg);
    }
    return cli_check(o, err, errlen);
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Quantises a decimal option to Q16.16, naming it on failure. */
static int q16_opt(const char *opt, double x, qvr_q16 *out, char *err, size_t errlen)
{
    if (scene_to_q16(x, out) != 0)
        BAD("%s %g: out of the Q16.16 range (about +-32767)", opt, x);
    return 0;
}

static int load_volume(const cli_options *o, vio_volume *v, char *err, size_t errlen)
{
    if (!o->volume_path) {
        if (demo_make(o->demo_name, v, err, errlen) != 0)
            return -1;
        if (vio_window_inplace(v, &o->window, err, errlen) != 0) {
            vio_free(v);
            return -1;
        }
        return 0;
    }
    const char *path = o->volume_path;
    if (o->have_dims)
        return vio_load_raw(path, &o->raw, &o->window, v, err, errlen);
    if (vio_is_nrrd(path))
        return vio_load_nrrd(path, &o->window, v, err, errlen);
    FILE *f = fopen(path, "rb");
    if (!f)
        BAD("%s: cannot open: %s", path, strerror(errno));
    fclose(f);
    BAD("%s: not a NRRD file; a raw volume needs --dims X,Y,Z (and --type, --offset)", path);
}

int cli_make_scene(const cli_options *o, scene_desc *s, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    vio_volume v;
    if (load_volume(o, &v, err, errlen) != 0)
        return -1;
    s->voxel_storage = v.voxels;
    s->vol.voxels = v.voxels;
    s->vol.type = v.type;
    s->vol.nx = v.dims[0];
    s->vol.ny = v.dims[1];
    s->vol.nz = v.dims[2];
    snprintf(s->name, sizeof s->name, "%s", o->volume_path ? base_name(o->volume_path) : o->demo_name);

    static const char axis[] = "xyz";
    for (int a = 0; a < 3; a++) {
        double sp = o->have_spacing ? o->spacing[a] : v.spacing[a];
        qvr_q16 q = 0;
        if (scene_to_q16(sp, &q) != 0 || q < 1 || q > (qvr_q16)QVR_MAX_SPACING * 65536) {
            set_err(err, errlen, "%s spacing %g along %c is outside [1/65536, %d]%s",
                    o->have_spacing ? "--spacing:" : "volume:", sp, axis[a], QVR_MAX_SPACING,
                    o->have_spacing ? "" : " (override it with --spacing)");
            goto fail;
        }
        s->vol.spacing[a] = q;
    }

    if (tf_load(o->tf_spec, s->vol.type, s->tf, &s->tf_n, err, errlen) != 0)
        goto fail;

    qvr_render_config *c = &s->cfg;
    *c = qvr_config_default(o->width, o->height);
    c->format = o->format;
    c->method = o->method;
    c->integration = o->integration;
    c->order = o->order;
    c->leap = !o->no_leap;
    c->dither = o->dither;
    if (q16_opt("--step", o->step, &c->step, err, errlen) != 0)
        goto fail;
    if (c->step < 64 || c->step > 262144) {
        set_err(err, errlen, "--step %g: quantises outside [1/1024, 4]", o->step);
        goto fail;
    }
    c->ert = QVR_ERT_DEFAULT;
    if (o->have_ert) {
        qvr_q16 q;
        if (q16_opt("--ert", o->ert, &q, err, errlen) != 0)
            goto fail;
        if (q < 1) {
            set_err(err, errlen, "--ert %g: quantises to 0 (UQ16.16); use at least 1/65536", o->ert);
            goto fail;
        }
        c->ert = (uint32_t)q;
    }
    if (o->have_unit_distance) {
        if (q16_opt("--unit-distance", o->unit_distance, &c->unit_distance, err, errlen) != 0)
            goto fail;
        if (c->unit_distance < 1) {
            set_err(err, errlen, "--unit-distance %g: quantises to 0", o->unit_distance);
            goto fail;
        }
    }
    if (o->have_gamma && q16_opt("--gamma", o->gamma, &c->sabella_gamma, err, errlen) != 0)
        goto fail;
    if (o->have_tau && q16_opt("--tau", o->tau, &c->sabella_tau, err, errlen) != 0)
        goto fail;
    if (o->have_strip_rows)
        c->strip_rows = o->strip_rows;
    if (o->refine > 0.0) {
        if (q16_opt("--refine", o->refine, &c->refine_tol, err, errlen) != 0)
            goto fail;
        if (c->refine_tol < 1) {
            set_err(err, errlen, "--refine %g: quantises to 0 (Q16.16); use 0 or at least 1/65536",
                    o->refine);
            goto fail;
        }
        c->refine_levels = o->refine_levels;
    }
    if (o->have_background)
        for (int k = 0; k < 3; k++)
            c->background[k] = (uint16_t)floor(o->background[k] * 65535.0 + 0.5);

    qvr_camera *cam = &s->cam;
    *cam = qvr_camera_default();
    cam->projection = o->projection;
    if (q16_opt("--azimuth", o->azimuth, &cam->azimuth_deg, err, errlen) != 0 ||
        q16_opt("--elevation", o->elevation, &cam->elevation_deg, err, errlen) != 0)
        goto fail;
    if (o->have_fov && q16_opt("--fov", o->fov, &cam->fov_deg, err, errlen) != 0)
        goto fail;
    const double r = scene_radius(&s->vol);
    if (o->have_distance) {
        if (q16_opt("--distance (in multiples of the bounding radius)", o->distance / r,
                    &cam->distance_r, err, errlen) != 0)
            goto fail;
        if (cam->distance_r < 1) {
            set_err(err, errlen, "--distance %g: below 1/65536 of the bounding radius %g",
                    o->distance, r);
            goto fail;
        }
    }
    if (o->have_view_height) {
        if (q16_opt("--view-height (in multiples of the bounding radius)", o->view_height / r,
                    &cam->view_height_r, err, errlen) != 0)
            goto fail;
        if (cam->view_height_r < 1) {
            set_err(err, errlen, "--view-height %g: below 1/65536 of the bounding radius %g",
                    o->view_height, r);
            goto fail;
        }
    }
    return 0;
fail:
    scene_free(s);
    return -1;
}

/* ---- the volume options of info, convert and export-c (cli/commands.h) ------------------- */
const char cli_volume_usage[] =
    "Volume options:\n"
    "  --dims X,Y,Z           a raw file's voxel counts (x fastest); then --type, --offset\n"
    "  --type T               raw voxel type: u8 (default), u16le, u16be, i16le, i16be, f32le\n"
    "  --offset BYTES         raw header bytes to skip (default 0)\n"
    "  --spacing SX,SY,SZ     override the file's voxel spacing, each in (0, 1024]\n"
    "  --window LO,HI         map physical values LO..HI to the core's full range\n"
    "  --window-pct P1,P2     the same with the P1-th and P2-th percentiles, 0 <= P1 < P2 <= 100\n";

void cli_volume_defaults(cli_volume_args *v)
{
    memset(v, 0, sizeof *v);
    v->load.format = VIO_FMT_AUTO;
    v->load.raw.type = VIO_U8;
    v->spacing[0] = v->spacing[1] = v->spacing[2] = 1.0;
}

int cli_parse_volume_option(cli_volume_args *v, int argc, char **argv, int *i, char *err,
                            size_t errlen)
{
    static const char *const names[] = {"--dims", "--type", "--offset", "--spacing", "--window",
                                        "--window-pct"};
    const char *arg = argv[*i];
    const char *eq = strncmp(arg, "--", 2) == 0 ? strchr(arg, '=') : NULL;
    size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
    char name[32];
    if (nlen >= sizeof name)
        return 0;
    memcpy(name, arg, nlen);
    name[nlen] = '\0';
    if (!in_list(name, names, sizeof names / sizeof *names))
        return 0;
    const char *val;
    if (eq)
        val = eq + 1;
    else if (*i + 1 < argc)
        val = argv[++*i];
    else
        BAD("%s needs a value", name);
    (*i)++;
    if (!strcmp(name, "--dims")) {
        if (parse_dims(val, v->load.raw.dims) != 0)
            BAD("--dims %s: expected three non-negative integers X,Y,Z", val);
        v->have_dims = true;
    } else if (!strcmp(name, "--type")) {
        if (vio_parse_type(val, &v->load.raw.type) != 0)
            BAD("--type %s: expected u8, u16le, u16be, i16le, i16be or f32le", val);
        v->have_type = true;
    } else if (!strcmp(name, "--offset")) {
        if (parse_u64(val, &v->load.raw.offset) != 0)
            BAD("--offset %s: expected a non-negative byte count", val);
        v->have_offset = true;
    } else if (!strcmp(name, "--spacing")) {
        if (parse_list(val, 3, v->spacing) != 0)
            BAD("--spacing %s: expected three numbers SX,SY,SZ", val);
        for (int a = 0; a < 3; a++)
            if (!(v->spacing[a] > 0 && v->spacing[a] <= QVR_MAX_SPACING))
                BAD("--spacing %s: each spacing must be in (0, %d]", val, QVR_MAX_SPACING);
        v->have_spacing = true;
    } else if (!strcmp(name, "--window")) {
        double w[2];
        if (parse_list(val, 2, w) != 0 || !(w[0] < w[1]))
            BAD("--window %s: expected LO,HI with LO < HI", val);
        v->load.window.enabled = true;
        v->load.window.lo = w[0];
        v->load.window.hi = w[1];
    } else {
        double p[2];
        if (parse_list(val, 2, p) != 0 || !(p[0] >= 0 && p[0] < p[1] && p[1] <= 100))
            BAD("--window-pct %s: expected P1,P2 with 0 <= P1 < P2 <= 100", val);
        v->load.window.percentile = true;
        v->load.window.pct_lo = p[0];
        v->load.window.pct_hi = p[1];
    }
    if (v->load.window.enabled && v->load.window.percentile)
        BAD("--window and --window-pct: give one of them");
    return 1;
}

int cli_volume_check(cli_volume_args *v, char *err, size_t errlen)
{
    if ((v->have_type || v->have_offset) && !v->have_dims)
        BAD("%s describes a raw file and needs --dims X,Y,Z", v->have_type ? "--type" : "--offset");
    v->load.have_raw = v->have_dims;
    return 0;
}
