/*
 * cli.c - render options -> scene_desc (see cli.h).
 */
#include "cli/cli.h"

#include "common/err_line.h"
#include "cli/commands.h"

#include <errno.h>
#include <unistd.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/demo_volumes.h"
#include "io/pixels.h"
#include "render/render_pool.h"
#include "io/tf.h"
#include "tf/tf2d.h"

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
    /* shading: the values of the core's defaults (qvr_config_default); cli_make_scene hands
     * the core only the options given, so the core's own defaults stand for the others */
    o->ambient = 0.1;
    o->diffuse = 0.9;
    o->specular = 0.2;
    o->shininess = 10;
    o->albedo = 0.9;
    o->light_grid = 0;
    o->gradient = QVR_GRADIENT_CENTRAL;
    o->normals = QVR_NORMALS_ON_THE_FLY;
    o->iso_width = 1.0;
    o->splat_kernel = QVR_KERNEL_GAUSS;
    o->threads = pool_default_threads();
    o->repeat = 1;
    o->command = CLI_CMD_RENDER;
    o->stream.fps = 30;
    o->stream.anim = ANIM_ORBIT;
    o->stream.pix = YUV_PIX_YUYV;
    o->stream.timeout_ms = 2000;
    o->stream.io = V4L2O_IO_AUTO;
}

#define BAD(...) do { err_set(err, errlen, __VA_ARGS__); return -1; } while (0)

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

/* q16_opt for an option whose 0 means "never": a non-zero value must not quantise to 0. */
static int q16_opt_nonzero(const char *opt, double x, qvr_q16 *out, char *err, size_t errlen)
{
    if (q16_opt(opt, x, out, err, errlen) != 0)
        return -1;
    if (x > 0.0 && *out < 1)
        BAD("%s %g: quantises to 0 (Q16.16); use 0 or at least 1/65536", opt, x);
    return 0;
}

/* The volume of --volume (vio_load: every format the readers know, oriented, windowed) or of
 * --demo (generated, then windowed). */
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
    vio_load_opts lo;
    memset(&lo, 0, sizeof lo);
    lo.format = VIO_FMT_AUTO;
    lo.have_raw = o->have_dims;
    lo.raw = o->raw;
    lo.window = o->window;
    return vio_load(o->volume_path, &lo, v, err, errlen);
}

/* Prints a one-line warning on stderr ("qvr CMD: warning: ..."). */
static void warn(const cli_options *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void warn(const cli_options *o, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    for (char *c = msg; *c; c++)
        if ((unsigned char)*c < 0x20 || *c == 0x7f)
            *c = '?';
    fprintf(stderr, "qvr %s: %s\n", cli_command_name(o->command ? o->command : CLI_CMD_RENDER),
            msg);
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* The 99th percentile of the volume's axis-aligned column integrals of rho^gamma (rho = v /
 * v_max, qvr.h's Sabella density), over the columns along x, y and z whose integral is not 0,
 * in unit distances (each voxel counts its spacing along the column over unit_world), into
 * *p99 (0 for an empty volume). One pass over the voxels; the columns are summed in float
 * (at most 2048 terms in [0, 1] each: a relative error below 2^-13, far below what matters for
 * a default). 0, or -1 out of memory. */
static int sabella_column_p99(const qvr_volume *vol, double gamma, double unit_world,
                              double *p99)
{
    const size_t nx = vol->nx, ny = vol->ny, nz = vol->nz;
    const bool u16 = vol->type == QVR_VOXEL_U16;
    const size_t levels = u16 ? 65536 : 256;
    double *g = malloc(levels * sizeof *g);
    float *col = calloc(nx * ny + nx * nz + ny * nz, sizeof *col);
    const int rc = g && col ? 0 : -1;
    *p99 = 0.0;
    if (rc == 0) {
        for (size_t v = 0; v < levels; v++)
            g[v] = pow((double)v / (double)(levels - 1), gamma);
        float *along_z = col, *along_y = col + nx * ny, *along_x = along_y + nx * nz;
        const uint8_t *v8 = vol->voxels;
        const uint16_t *v16 = vol->voxels;
        for (size_t z = 0; z < nz; z++)
            for (size_t y = 0; y < ny; y++) {
                double row = 0.0;
                for (size_t x = 0; x < nx; x++) {
                    const size_t i = (z * ny + y) * nx + x;
                    const double d = g[u16 ? v16[i] : v8[i]];
                    along_z[y * nx + x] += (float)d;
                    along_y[z * nx + x] += (float)d;
                    row += d;
                }
                along_x[z * ny + y] = (float)row;
            }
        const double w[3] = {vol->spacing[0] / 65536.0 / unit_world,
                             vol->spacing[1] / 65536.0 / unit_world,
                             vol->spacing[2] / 65536.0 / unit_world};
        const size_t count[3] = {ny * nz, nx * nz, nx * ny};
        float *axis[3] = {along_x, along_y, along_z};
        size_t n = 0;
        for (int a = 0; a < 3; a++)
            for (size_t k = 0; k < count[a]; k++)
                if (axis[a][k] > 0.0f)
                    col[n++] = (float)(axis[a][k] * w[a]); /* n <= k: in place is safe */
        if (n > 0) {
            qsort(col, n, sizeof *col, cmp_float);
            *p99 = col[(size_t)floor(0.99 * (double)(n - 1))];
        }
    }
    free(g);
    free(col);
    return rc;
}

/* Sabella's defaults (qvr help render): tau = ln 10 / G99, G99 the 99th percentile of the
 * volume's axis-aligned column integrals of rho^gamma (in unit distances), so the densest 1 % of
 * rays through the volume reach opacity 0.9 whatever its size and sparsity (a fixed tau makes
 * the big dense volumes white and the small sparse ones black); exposure = tau, which maps B's
 * largest value, (1 - T)/tau -> 1/tau, to 1: the grey is the ray's opacity 1 - T and never
 * clamps. Measured on every demo and bench volume in README. */
static int sabella_defaults(const cli_options *o, scene_desc *s, char *err, size_t errlen)
{
    qvr_render_config *c = &s->cfg;
    if (!o->have_tau) {
        double smin = s->vol.spacing[0];
        for (int a = 1; a < 3; a++)
            smin = s->vol.spacing[a] < smin ? s->vol.spacing[a] : smin;
        /* unit_distance 0 is the core's default, 1 smallest spacing */
        const double unit = (c->unit_distance ? (double)c->unit_distance / 65536.0 : 1.0) *
                            (smin / 65536.0);
        const double gamma = (double)c->sabella_gamma / 65536.0;
        double g99;
        if (sabella_column_p99(&s->vol, gamma, unit, &g99) != 0)
            BAD("out of memory for Sabella's default --tau (the volume's column integrals)");
        double tau = g99 > 0.0 ? log(10.0) / g99 : 1.0; /* an empty volume: the core's 1 */
        tau = tau < 0.001 ? 0.001 : tau > 1000.0 ? 1000.0 : tau;
        c->sabella_tau = (qvr_q16)floor(tau * 65536.0 + 0.5);
        /* 0.001 rounds to 66, the core's smallest tau (qvr_context.c) */
        if (c->sabella_tau < 66)
            c->sabella_tau = 66;
    }
    if (o->sabella_map != QVR_SABELLA_MAP_NONE) {
        c->sabella_exposure = 0; /* the map's value range replaces the grey's exposure (qvr.h) */
    } else if (!o->have_exposure) {
        c->sabella_exposure = c->sabella_tau;
    } else {
        if (q16_opt("--exposure", o->exposure, &c->sabella_exposure, err, errlen) != 0)
            return -1;
        /* [1/1024, 1024] rounds half up into the core's [64, 2^26] exactly: both ends are
         * multiples of 2^-16 */
        if (c->sabella_exposure < 64 || c->sabella_exposure > (qvr_q16)1 << 26)
            BAD("--exposure %g: quantises outside [1/1024, 1024]", o->exposure);
    }
    return 0;
}

int cli_make_mapping(const cli_options *o, qvr_q16 tau_q16, qvr_sabella_mapping *m, char *err,
                     size_t errlen)
{
    static const char *const range_opt[3] = {"--hue-range", "--sat-range", "--val-range"};
    static const char *const out_opt[3] = {"--hue", "--sat", "--val"};
    static const char *const curve_opt[3] = {"--hue-curve", "--sat-curve", "--val-curve"};
    *m = qvr_sabella_mapping_default();
    qvr_sabella_channel *ch[3] = {&m->hue, &m->sat, &m->val};
    const double tau = (double)tau_q16 / 65536.0;
    for (int c = 0; c < 3; c++) {
        qvr_sabella_channel *k = ch[c];
        if (o->have_map_range[c]) {
            /* the value channel's input is the core's tau I (qvr.h), I in unit distances */
            const double scale = c == CLI_MAP_VAL ? tau : 1.0;
            const double lo = o->map_range[c][0] * scale, hi = o->map_range[c][1] * scale;
            if (c == CLI_MAP_VAL && hi > 64.0)
                BAD("--val-range %g,%g: tau I1 = %g with tau = %g; the core's value input tau I "
                    "is at most 64 (I1 at most %g)", o->map_range[c][0], o->map_range[c][1], hi,
                    tau, 64.0 / tau);
            if (q16_opt(range_opt[c], lo, &k->in_lo, err, errlen) != 0 ||
                q16_opt(range_opt[c], hi, &k->in_hi, err, errlen) != 0)
                return -1;
            if (k->in_lo >= k->in_hi)
                BAD("%s %g,%g: quantises to an empty range (Q16.16 %d, %d%s); widen it",
                    range_opt[c], o->map_range[c][0], o->map_range[c][1], k->in_lo, k->in_hi,
                    c == CLI_MAP_VAL ? ", of tau I" : "");
        }
        if (o->have_map_out[c] && (q16_opt(out_opt[c], o->map_out[c][0], &k->out_lo, err,
                                           errlen) != 0 ||
                                   q16_opt(out_opt[c], o->map_out[c][1], &k->out_hi, err,
                                           errlen) != 0))
            return -1;
        if (o->map_curve_n[c] > 0) {
            k->curve_points = (uint32_t)o->map_curve_n[c];
            for (uint32_t j = 0; j < k->curve_points; j++) {
                if (q16_opt(curve_opt[c], o->map_curve[c][2 * j], &k->curve_x[j], err, errlen) ||
                    q16_opt(curve_opt[c], o->map_curve[c][2 * j + 1], &k->curve_y[j], err,
                            errlen))
                    return -1;
                if (j > 0 && k->curve_x[j] <= k->curve_x[j - 1])
                    BAD("%s: x %g and %g quantise to the same Q16.16 value %d; the x must rise",
                        curve_opt[c], o->map_curve[c][2 * j - 2], o->map_curve[c][2 * j],
                        k->curve_x[j]);
            }
        }
    }
    const qvr_status st = qvr_sabella_mapping_check(m);
    if (st != QVR_OK)
        BAD("the core refused the colour mapping: %s", qvr_status_str(st));
    return 0;
}

/* One --light / --light2 as the core's light. */
static int light_config(const char *opt, const cli_light *in, qvr_light *out, char *err,
                        size_t errlen)
{
    if (q16_opt(opt, in->azimuth, &out->azimuth_deg, err, errlen) != 0 ||
        q16_opt(opt, in->elevation, &out->elevation_deg, err, errlen) != 0)
        return -1;
    out->world = in->world;
    return 0;
}

/* Shading and scattering into cfg: every option given (cli_check let each through only with
 * the model that uses it); the core's defaults stand for the others. */
static int shading_config(const cli_options *o, qvr_render_config *c, char *err, size_t errlen)
{
    c->shade = o->shade;
    c->scatter = o->scatter;
    c->tf2d = o->tf2d_path != NULL || o->iso_n > 0;
    c->gradient = o->gradient;
    c->normals = o->normals;
    if (o->have_light && light_config("--light", &o->light[0], &c->lights[0], err, errlen) != 0)
        return -1;
    if (o->have_light2) {
        if (light_config("--light2", &o->light[1], &c->lights[1], err, errlen) != 0)
            return -1;
        c->light_count = 2;
    }
    const struct { bool have; const char *opt; double v; qvr_q16 *q; } terms[] = {
        {o->have_ambient, "--ambient", o->ambient, &c->ambient},
        {o->have_diffuse, "--diffuse", o->diffuse, &c->diffuse},
        {o->have_specular, "--specular", o->specular, &c->specular},
        {o->have_shininess, "--shininess", o->shininess, &c->shininess},
        {o->have_albedo, "--albedo", o->albedo, &c->albedo},
    };
    for (size_t k = 0; k < sizeof terms / sizeof *terms; k++)
        if (terms[k].have && q16_opt(terms[k].opt, terms[k].v, terms[k].q, err, errlen) != 0)
            return -1;
    if (o->have_light_grid)
        c->light_grid_log2 = o->light_grid;
    return 0;
}

/* The 2D TF of --tf2d FILE, or Levoy's iso-surfaces of --iso from the 1D TF, into the scene's
 * own table. */
static int make_tf2d(const cli_options *o, scene_desc *s, char *err, size_t errlen)
{
    s->tf2d_storage = malloc(TF2D_TABLE_VALUES * sizeof *s->tf2d_storage);
    if (!s->tf2d_storage)
        BAD("out of memory for the 2D TF table (%u values)", (unsigned)TF2D_TABLE_VALUES);
    s->tf2d.rgba = s->tf2d_storage;
    if (o->tf2d_path)
        return tf2d_load(o->tf2d_path, s->vol.type, s->tf2d_storage, &s->tf2d.gmag_max, err,
                         errlen);
    const double vmax = s->vol.type == QVR_VOXEL_U16 ? 65535.0 : 255.0;
    for (size_t k = 0; k < o->iso_n; k++)
        if (o->iso[k] > vmax)
            BAD("--iso %g: above the %s volume's range 0..%.0f (iso-values are in the core's "
                "voxel units)", o->iso[k], s->vol.type == QVR_VOXEL_U16 ? "u16" : "u8", vmax);
    uint32_t gmag_q8;
    if (o->have_gmag_max) {
        const double q = floor(o->gmag_max * 256.0 + 0.5);
        if (q < 1.0)
            BAD("--gmag-max %g: quantises to 0 (UQ24.8); use at least 1/256", o->gmag_max);
        gmag_q8 = (uint32_t)q; /* at most 65536 * 256: the core's bound */
    } else {
        gmag_q8 = tf2d_volume_gmag_max(&s->vol, s->cfg.gradient);
    }
    s->tf2d.gmag_max = gmag_q8;
    return tf2d_from_iso(o->iso, o->iso_n, o->iso_width, s->tf, s->tf_n, s->vol.type, gmag_q8,
                         s->tf2d_storage, err, errlen);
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
    for (int a = 0; a < 3; a++)
        if (v.dims[a] > QVR_MAX_DIM) {
            err_set(err, errlen, "volume: %u voxels along %c; the core renders at most %d per "
                    "axis (QVR_MAX_DIM)", v.dims[a], axis[a], QVR_MAX_DIM);
            goto fail;
        }
    double sp_lo = 0, sp_hi = 0;
    for (int a = 0; a < 3; a++) {
        double sp = o->have_spacing ? o->spacing[a] : v.spacing[a];
        qvr_q16 q = 0;
        if (scene_to_q16(sp, &q) != 0 || q < 1 || q > (qvr_q16)QVR_MAX_SPACING * 65536) {
            err_set(err, errlen, "%s spacing %g along %c is outside [1/65536, %d]%s",
                    o->have_spacing ? "--spacing:" : "volume:", sp, axis[a], QVR_MAX_SPACING,
                    o->have_spacing ? "" : " (override it with --spacing)");
            goto fail;
        }
        s->vol.spacing[a] = q;
        sp_lo = a == 0 || sp < sp_lo ? sp : sp_lo;
        sp_hi = a == 0 || sp > sp_hi ? sp : sp_hi;
    }
    if (!o->have_spacing && sp_hi > sp_lo * QVR_MAX_ANISOTROPY) {
        err_set(err, errlen, "volume: largest/smallest spacing is %g, above the core's anisotropy "
                "limit %d (QVR_MAX_ANISOTROPY); override it with --spacing", sp_hi / sp_lo,
                QVR_MAX_ANISOTROPY);
        goto fail;
    }
    if (tf_load(o->tf_spec, s->vol.type, s->tf, &s->tf_n, err, errlen) != 0)
        goto fail;

    qvr_render_config *c = &s->cfg;
    *c = qvr_config_default(o->width, o->height);
    c->format = o->format;
    c->method = o->method;
    c->integration = cli_integration(o);
    c->order = o->order;
    c->leap = !o->no_leap;
    c->dither = o->dither;
    if (q16_opt("--step", o->step, &c->step, err, errlen) != 0)
        goto fail;
    if (c->step < 64 || c->step > 262144) {
        err_set(err, errlen, "--step %g: quantises outside [1/1024, 4]", o->step);
        goto fail;
    }
    c->ert = QVR_ERT_DEFAULT;
    if (o->have_ert) {
        qvr_q16 q;
        if (q16_opt("--ert", o->ert, &q, err, errlen) != 0)
            goto fail;
        if (q < 1) {
            err_set(err, errlen, "--ert %g: quantises to 0 (UQ16.16); use at least 1/65536", o->ert);
            goto fail;
        }
        c->ert = (uint32_t)q;
    }
    if (o->have_unit_distance) {
        if (q16_opt("--unit-distance", o->unit_distance, &c->unit_distance, err, errlen) != 0)
            goto fail;
        if (c->unit_distance < 1) {
            err_set(err, errlen, "--unit-distance %g: quantises to 0", o->unit_distance);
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
            err_set(err, errlen, "--refine %g: quantises to 0 (Q16.16); use 0 or at least 1/65536",
                    o->refine);
            goto fail;
        }
        c->refine_levels = o->refine_levels;
    }
    /* Splatting: cli_check let these through only for --method splat / hsplat (the lod bounds
     * for hsplat only); the core's defaults (0) stand for every option not given. */
    c->splat_kernel = o->splat_kernel;
    if (o->have_kernel_radius) {
        if (q16_opt("--kernel-radius", o->kernel_radius, &c->splat_radius, err, errlen) != 0)
            goto fail;
        /* [0.5, 4] rounds half up into [QVR_SPLAT_RADIUS_MIN, _MAX] exactly (both are
         * multiples of 2^-16); checked anyway, the core's range being the contract */
        if (c->splat_radius < QVR_SPLAT_RADIUS_MIN || c->splat_radius > QVR_SPLAT_RADIUS_MAX) {
            err_set(err, errlen, "--kernel-radius %g: quantises outside [0.5, 4]",
                    o->kernel_radius);
            goto fail;
        }
    }
    if (o->have_splat_rows)
        c->splat_rows = o->splat_rows;
    /* cli_check let it through only for --method vbuffer (0, the default, for the others) */
    if (o->have_vbuffer_rows)
        c->vbuffer_rows = o->vbuffer_rows;
    if (o->have_lod_error &&
        q16_opt_nonzero("--lod-error", o->lod_error, &c->lod_error, err, errlen) != 0)
        goto fail;
    if (o->have_lod_pixels &&
        q16_opt_nonzero("--lod-pixels", o->lod_pixels, &c->lod_pixels, err, errlen) != 0)
        goto fail;
    if (o->have_background)
        for (int k = 0; k < 3; k++)
            c->background[k] = (uint16_t)floor(o->background[k] * 65535.0 + 0.5);
    if (c->method == QVR_METHOD_SABELLA && sabella_defaults(o, s, err, errlen) != 0)
        goto fail;
    /* cli_check let the mapping options through only for --method sabella */
    c->sabella_map = o->sabella_map;
    c->sabella_stop_all = o->stop_early;
    if (c->sabella_map != QVR_SABELLA_MAP_NONE) {
        if (cli_make_mapping(o, c->sabella_tau, &s->sabella_mapping, err, errlen) != 0)
            goto fail;
        c->sabella_mapping = &s->sabella_mapping;
    }
    if (shading_config(o, c, err, errlen) != 0)
        goto fail;
    if (c->tf2d && make_tf2d(o, s, err, errlen) != 0)
        goto fail;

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
            err_set(err, errlen, "--distance %g: below 1/65536 of the bounding radius %g",
                    o->distance, r);
            goto fail;
        }
    }
    if (o->have_view_height) {
        if (q16_opt("--view-height (in multiples of the bounding radius)", o->view_height / r,
                    &cam->view_height_r, err, errlen) != 0)
            goto fail;
        if (cam->view_height_r > 1024 * 65536) {
            err_set(err, errlen, "--view-height %g: %g bounding radii (R = %g); the core allows at "
                    "most 1024 R", o->view_height, o->view_height / r, r);
            goto fail;
        }
        if (cam->view_height_r < 1) {
            err_set(err, errlen, "--view-height %g: below 1/65536 of the bounding radius %g",
                    o->view_height, r);
            goto fail;
        }
    }
    /* Printed only for a scene that is built: an error stays the one line on stderr. */
    qvr_tf_point scratch[QVR_MAX_TF_POINTS];
    size_t scratch_n;
    if (cli_given(o, "--tf") && !strchr(o->tf_spec, '/') && access(o->tf_spec, F_OK) == 0 &&
        tf_preset(o->tf_spec, s->vol.type, scratch, &scratch_n) == 0)
        warn(o, "note: --tf %s is the preset %s, not the file ./%s (write --tf ./%s for the file)",
             o->tf_spec, o->tf_spec, o->tf_spec, o->tf_spec);

    /* qvr.h: a single voxel along an axis leaves no cells, so every method renders nothing. */
    for (int a = 0; a < 3; a++)
        if (v.dims[a] == 1) {
            warn(o, "warning: the volume is flat (%ux%ux%u: 1 voxel along %c), so it has no "
                 "cells and every view of it renders empty", v.dims[0], v.dims[1], v.dims[2],
                 axis[a]);
            break;
        }

    return 0;
fail:
    scene_free(s);
    return -1;
}


static void abort_extra(out_pending *extra)
{
    if (extra)
        out_abort(extra);
}

int cli_write_outputs(const cli_options *o, const void *pixels, const uint16_t *rgba16,
                      out_pending *extra, char *err, size_t errlen)
{
    const size_t npix = (size_t)o->width * o->height;
    out_pending png = {0}, raw = {0};
    if (o->out_png) {
        uint8_t *rows = malloc(npix * 3);
        if (!rows) {
            abort_extra(extra);
            BAD("out of memory for the PNG rows");
        }
        int channels = pixels_to_png8(pixels, npix, o->format, rows);
        int rc = out_png_prepare(&png, o->out_png, rows, o->width, o->height, channels, err,
                                 errlen);
        free(rows);
        if (rc != 0) {
            abort_extra(extra);
            return -1;
        }
    }
    if (o->out_raw16) {
        uint8_t *le = malloc(npix * 8);
        if (!le) {
            out_abort(&png);
            abort_extra(extra);
            BAD("out of memory for the raw16 image");
        }
        pixels_rgba16_to_le(rgba16, npix, le);
        int rc = out_bytes_prepare(&raw, o->out_raw16, le, npix * 8, err, errlen);
        free(le);
        if (rc != 0) {
            out_abort(&png);
            abort_extra(extra);
            return -1;
        }
    }
    out_pending *all[3] = {&png, &raw, extra};
    return out_commit_all(all, extra ? 3 : 2, err, errlen);
}
