/*
 * qvr_bench.c - the bench's qvr side: build/bench/qvr-bench (links the core and the host's
 * scene, TF, demo-volume and reference code). Driven by tools/bench/run_bench.sh.
 *
 *   qvr-bench prep DIR
 *       Writes the demo volumes (ml41, ml128, blobs; host-sim/io/demo_volumes.c) as DIR/NAME.raw with
 *       DIR/NAME.scene, and the TF presets as DIR/tf/PRESET.tf (exact decimal of the quantised
 *       points), so that VTK and VolPack read the very voxels and TF that qvr renders.
 *   qvr-bench ref SCENE VIEW [--method raycast|mip] [--shade central|sobel] -o REF.f32
 *       The double-precision reference image (ref_render); --shade: the shaded one (cfg.shade with
 *       that gradient operator and qvr_config_default's lighting: ka 0.1, kd 0.9, ks 0.2,
 *       shininess 10, one camera light at 0,0, the headlight), for the shaded rows.
 *   qvr-bench run SCENE VIEW --name NAME --ref REF.f32|none --reps N --csv OUT.csv
 *                 [--stats STATS.csv] [--skipped SKIPPED.csv] [--settings LIST] [--save-dir DIR]
 *       For each setting (default: the full list below): qvr_init + qvr_set_tf once (reported
 *       as prep_ms in the stats file), one warm-up frame, N timed frames (qvr_render with a sink
 *       that copies the strips into an RGBA16 image), median; error against REF; one CSV row
 *       scene,width,height,renderer,setting,time_ms_median,max_lsb,rmse,psnr_db per setting.
 *   qvr-bench score --ref REF.f32 --img IMG.f32 --size WxH [--shift DX,DY]
 *       Prints "max_lsb=... rmse=... psnr_db=..." (a peer's image against the reference;
 *       --shift first moves the image by whole pixels, for the alignment test's control).
 * VIEW is --size WxH [--azimuth A] [--elevation E] [--view-height-r H] (orthographic; view
 * height in multiples of the bounding radius R, default 2 = qvr's default).
 *
 * Settings are "method/scheme/step/ert/leap[/key=value...]", e.g. "raycast/uniform/0.5/0.998/1";
 * --settings takes a comma-separated list of them. method: raycast | mip | splat | hsplat; scheme:
 * uniform | cell | preint (QVR_INTEGRATE_PREINT: uniform steps, each segment pre-integrated), or
 * for the splatting methods the kernel: gauss | cone (QVR_KERNEL_GAUSS, _CONE); ert 1 means no
 * early termination. Splatting has no step: the step field must be 1 (cfg.step keeps its default).
 * Optional fields after the fifth, each "/key=value", in any order:
 *   refine=T    cfg.refine_tol = T (8-bit LSB, decimal, > 0): adaptive image-space refinement
 *   levels=L    cfg.refine_levels = L (1..6; default 3; only with refine)
 *   threads=N   N pthreads (1..64) on one context, each with its own qvr_worker_mem_required()
 *               memory, taking row chunks (a multiple of qvr_row_granule() rows) from a shared
 *               counter until the frame is done; the frame's wall-clock time is measured
 *   radius=R    splatting: cfg.splat_radius = R voxel steps (0.5..4; default the kernel's,
 *               QVR_SPLAT_RADIUS_GAUSS 1.8, _CONE 1.5)
 *   rows=N      splatting: cfg.splat_rows = N rows per band (1..4096; default the whole frame);
 *               the V-buffer: cfg.vbuffer_rows likewise
 *   lod=E       hsplat: cfg.lod_error = E (8-bit LSB RMS, 0..255; default 0 = the flat image)
 *   pixels=P    hsplat: cfg.lod_pixels = P (projected footprint diameter in pixels, 0..64)
 *   shade=G     raycast: cfg.shade with cfg.gradient G = central | sobel (the other lighting
 *               parameters are qvr_config_default's, as in the shaded reference)
 *   normals=N   with shade: cfg.normals N = fly (QVR_NORMALS_ON_THE_FLY, the default) | pre
 *               (QVR_NORMALS_PRECOMPUTED: qvr_init quantises them into working memory, in prep_ms)
 * e.g. "raycast/uniform/2/0.998/1/refine=4/levels=3", "raycast/uniform/1/0.998/1/threads=2",
 * "splat/gauss/1/0.998/1/radius=2.4", "hsplat/gauss/1/0.998/1/lod=8", "splat/gauss/1/0.998/1/rows=1",
 * "raycast/uniform/1/0.998/1/shade=sobel/normals=pre", "vbuffer/cell/1/0.998/1/rows=16".
 * method vbuffer (QVR_METHOD_VBUFFER) needs scheme cell and step 1, takes rows=N (cfg.vbuffer_rows)
 * and names its rows qvr-vbuffer and qvr-vbuffer-bandN; each of its frames is checked to equal the
 * cell ray caster's with the same settings byte for byte (a difference fails the run).
 * The CSV setting column is "step=S;ert=T;leap=L" (cell: "ert=T;leap=L") followed by
 * ";refine=T;levels=L" with refinement and ";threads=N" with N > 1; splatting's is
 * "kernel=K;radius=R;ert=T;leap=L" followed by ";lod=E" (hsplat), ";pixels=P" and ";rows=N" when
 * given, and its renderer names the row: qvr-splat-gauss, qvr-splat-cone, qvr-splat-bandN (with
 * rows=N), qvr-hsplat-eE (E the lod_error). A setting the core refuses
 * (e.g. QVR_ERR_PARAM from qvr_init for a scheme not landed yet) is reported on stderr and in the
 * --skipped file (scene,width,height,renderer,setting,status) and skipped; the run goes on.
 * Errors use bench_compare(): all four premultiplied RGBA channels, in 8-bit LSB (x 255),
 * against the reference (no background).
 */
#include "bench_common.h"
#include "io/demo_volumes.h"
#include "qvr.h"
#include "ref/reference.h"
#include "render/scene.h"
#include "render/strip_sink.h"
#include "io/tf.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const default_settings[] = {
    "raycast/uniform/0.25/0.998/1", "raycast/uniform/0.5/0.998/1", "raycast/uniform/1/0.998/1",
    "raycast/uniform/2/0.998/1",    "raycast/uniform/1/1/1",       "raycast/uniform/1/0.998/0",
    "raycast/cell/1/0.998/1",       "raycast/cell/1/1/1",          "raycast/cell/1/0.998/0",
    /* pre-integrated uniform segments */
    "raycast/preint/0.5/0.998/1", "raycast/preint/1/0.998/1", "raycast/preint/2/0.998/1",
    /* adaptive image-space refinement (levels 3 = squares of 8x8 pixels) */
    "raycast/uniform/1/0.998/1/refine=1", "raycast/uniform/1/0.998/1/refine=2",
    "raycast/uniform/1/0.998/1/refine=4", "raycast/uniform/1/0.998/1/refine=8",
    "raycast/uniform/2/0.998/1/refine=1", "raycast/uniform/2/0.998/1/refine=2",
    "raycast/uniform/2/0.998/1/refine=4", "raycast/uniform/2/0.998/1/refine=8",
    /* coarse and cheap: for VolPack's error level */
    "raycast/uniform/4/0.998/1", "raycast/uniform/4/0.998/1/refine=8",
    "raycast/uniform/4/0.998/1/refine=16", "raycast/uniform/4/0.998/1/refine=8/levels=4",
    "raycast/uniform/4/0.998/1/refine=16/levels=4", "raycast/uniform/2/0.998/1/refine=16/levels=4",
    "raycast/preint/4/0.998/1/refine=8",
    /* the default setting on two threads (not part of the one-thread comparison) */
    "raycast/uniform/1/0.998/1/threads=2",
    /* splatting (issue 11): no step, one point per kernel radius; the hierarchy at two error
     * bounds; the flat splatter in bands of one row (a board with one strip of RAM) */
    "splat/gauss/1/0.998/1/radius=1.5", "splat/gauss/1/0.998/1/radius=1.8", "splat/gauss/1/0.998/1/radius=2.4",
    "splat/cone/1/0.998/1", "hsplat/gauss/1/0.998/1/lod=2", "hsplat/gauss/1/0.998/1/lod=8",
    "splat/gauss/1/0.998/1/rows=1",
    /* the V-buffer (issue 14): the cell scheme's image in cell order (each row checked equal to the
     * cell ray caster's); whole frame, without early termination, without leaping, in bands of
     * 1 and 16 rows (a board with a strip of RAM) */
    "vbuffer/cell/1/0.998/1", "vbuffer/cell/1/1/1", "vbuffer/cell/1/0.998/0", "vbuffer/cell/1/0.998/1/rows=1",
    "vbuffer/cell/1/0.998/1/rows=16",
};

static int usage(const char *msg)
{
    fprintf(stderr, "qvr-bench: %s\n", msg);
    fprintf(stderr, "usage: qvr-bench prep DIR | ref SCENE VIEW [--method raycast|mip] [--shade central|sobel] -o REF.f32 |\n"
                    "       run SCENE VIEW --name NAME --ref REF.f32|none --reps N --csv OUT.csv [--stats F] [--skipped F]\n"
                    "           [--settings A,B] (a setting: method/scheme/step/ert/leap[/refine=T][/levels=L][/threads=N]\n"
                    "            [/radius=R][/rows=N][/lod=E][/pixels=P][/shade=central|sobel][/normals=fly|pre];\n"
                    "            splat|hsplat: scheme gauss|cone, step 1) |\n"
                    "       score --ref REF.f32 --img IMG.f32 --size WxH [--shift DX,DY]\n"
                    "VIEW: --size WxH [--azimuth A] [--elevation E] [--view-height-r H]\n");
    return 2;
}

/* ---- prep ---------------------------------------------------------------------------------- */

static int write_text_atomic(const char *path, const char *text)
{
    char tmp[1200];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f || fputs(text, f) < 0 || fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "qvr-bench: cannot write %s: %s\n", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

static int write_tf_file(const char *path, const qvr_tf_point *p, size_t n, const char *what)
{
    char buf[32768];
    size_t len = (size_t)snprintf(buf, sizeof buf, "# %s (qvr's quantised points: value UQ24.8, r g b a UQ16.16)\n", what);
    for (size_t i = 0; i < n && len < sizeof buf - 128; i++)
        len += (size_t)snprintf(buf + len, sizeof buf - len, "%.8f %.10f %.10f %.10f %.10f\n", p[i].value / 256.0,
                                p[i].r / 65536.0, p[i].g / 65536.0, p[i].b / 65536.0, p[i].a / 65536.0);
    return write_text_atomic(path, buf);
}

static int cmd_prep(const char *dir)
{
    char path[2300], tfdir[1100], text[2048], err[256];
    snprintf(tfdir, sizeof tfdir, "%s/tf", dir);
    mkdir(dir, 0777);
    mkdir(tfdir, 0777);
    const char *presets[] = {"vtk-ramp", "vtk-tent", "gray-ramp", "ct-bone", "ct-skin", "mri"};
    for (size_t i = 0; i < sizeof presets / sizeof *presets; i++) {
        qvr_tf_point pts[QVR_MAX_TF_POINTS];
        size_t n = 0;
        if (tf_preset(presets[i], QVR_VOXEL_U8, pts, &n) != 0) {
            fprintf(stderr, "qvr-bench: the host has no TF preset %s\n", presets[i]);
            return 1;
        }
        snprintf(path, sizeof path, "%s/%s.tf", tfdir, presets[i]);
        if (write_tf_file(path, pts, n, presets[i]) != 0)
            return 1;
    }
    const char *demos[] = {"ml41", "ml128", "blobs"};
    for (size_t i = 0; i < sizeof demos / sizeof *demos; i++) {
        vio_volume v;
        memset(&v, 0, sizeof v);
        if (demo_make(demos[i], &v, err, sizeof err) != 0) {
            fprintf(stderr, "qvr-bench: %s\n", err);
            return 1;
        }
        if (v.type != QVR_VOXEL_U8) {
            fprintf(stderr, "qvr-bench: demo %s is not u8\n", demos[i]);
            vio_free(&v);
            return 1;
        }
        size_t nbytes = (size_t)v.dims[0] * v.dims[1] * v.dims[2];
        snprintf(path, sizeof path, "%s/%s.raw", dir, demos[i]);
        char tmp[2400];
        snprintf(tmp, sizeof tmp, "%s.tmp", path);
        FILE *f = fopen(tmp, "wb");
        if (!f || fwrite(v.voxels, 1, nbytes, f) != nbytes || fclose(f) != 0 || rename(tmp, path) != 0) {
            fprintf(stderr, "qvr-bench: cannot write %s\n", path);
            vio_free(&v);
            return 1;
        }
        snprintf(text, sizeof text, "raw %s.raw\ndims %u %u %u\nspacing %.9g %.9g %.9g\ntf tf/vtk-ramp.tf\n", demos[i],
                 v.dims[0], v.dims[1], v.dims[2], v.spacing[0], v.spacing[1], v.spacing[2]);
        snprintf(path, sizeof path, "%s/%s.scene", dir, demos[i]);
        vio_free(&v);
        if (write_text_atomic(path, text) != 0)
            return 1;
    }
    return 0;
}

/* ---- scenes ---------------------------------------------------------------------------------- */

typedef struct {
    unsigned w, h;
    double azimuth, elevation, view_height_r;
} view_opts;

/* Parses a VIEW option at argv[*i]; 1 if consumed, 0 if not a view option, -1 on a bad value. */
static int parse_view(view_opts *v, int argc, char **argv, int *i)
{
    const char *a = argv[*i];
    if (strcmp(a, "--size") && strcmp(a, "--azimuth") && strcmp(a, "--elevation") && strcmp(a, "--view-height-r"))
        return 0;
    if (*i + 1 >= argc)
        return -1;
    const char *val = argv[++*i];
    char *end = NULL;
    if (!strcmp(a, "--size")) {
        if (sscanf(val, "%ux%u", &v->w, &v->h) != 2 || v->w < 1 || v->h < 1 || v->w > 4096 || v->h > 4096)
            return -1;
        return 1;
    }
    double x = strtod(val, &end);
    if (!end || *end || !isfinite(x))
        return -1;
    if (!strcmp(a, "--azimuth"))
        v->azimuth = x;
    else if (!strcmp(a, "--elevation"))
        v->elevation = x;
    else if (x < 0)
        return -1;
    else
        v->view_height_r = x;
    return 1;
}

/* The integer scene the core and the reference render: the bench scene file's voxels, qvr's own
 * TF-file parser (so the quantisation is the CLI's), an orthographic orbit camera. */
static int load_scene(const char *path, const view_opts *vo, scene_desc *s)
{
    memset(s, 0, sizeof *s);
    bench_scene bs;
    if (bench_scene_read(path, &bs) != 0)
        return -1;
    s->voxel_storage = bench_scene_voxels(&bs);
    if (!s->voxel_storage)
        return -1;
    s->vol.voxels = s->voxel_storage;
    s->vol.type = QVR_VOXEL_U8;
    s->vol.nx = bs.dims[0], s->vol.ny = bs.dims[1], s->vol.nz = bs.dims[2];
    char err[256];
    for (int a = 0; a < 3; a++)
        if (scene_to_q16(bs.spacing[a], &s->vol.spacing[a]) != 0) {
            fprintf(stderr, "qvr-bench: %s: spacing out of range\n", path);
            return -1;
        }
    if (tf_parse_file(bs.tf_path, QVR_VOXEL_U8, s->tf, &s->tf_n, err, sizeof err) != 0) {
        fprintf(stderr, "qvr-bench: %s\n", err);
        return -1;
    }
    s->cam = qvr_camera_default();
    s->cam.projection = QVR_ORTHOGRAPHIC;
    if (scene_to_q16(vo->azimuth, &s->cam.azimuth_deg) || scene_to_q16(vo->elevation, &s->cam.elevation_deg) ||
        scene_to_q16(vo->view_height_r, &s->cam.view_height_r)) {
        fprintf(stderr, "qvr-bench: camera angle or view height out of range\n");
        return -1;
    }
    s->cfg = qvr_config_default(vo->w, vo->h);
    s->cfg.format = QVR_PIXEL_RGBA16;
    const char *slash = strrchr(path, '/');
    snprintf(s->name, sizeof s->name, "%s", slash ? slash + 1 : path);
    return 0;
}

/* ---- ref --------------------------------------------------------------------------------------- */

/* shade: NULL (unshaded) or the gradient operator, "central" or "sobel": the shaded reference
 * (cfg.shade with qvr_config_default's lighting: ka 0.1, kd 0.9, ks 0.2, n 10, the headlight),
 * the yardstick of the qvr-shade-* rows and of the peers' shaded rows. */
static int cmd_ref(const char *scene_path, const view_opts *vo, const char *method, const char *shade,
                   const char *out)
{
    scene_desc s;
    if (load_scene(scene_path, vo, &s) != 0) {
        scene_free(&s);
        return 2;
    }
    s.cfg.method = !strcmp(method, "mip") ? QVR_METHOD_MIP : QVR_METHOD_EMISSION_ABSORPTION;
    if (shade) {
        s.cfg.shade = true;
        s.cfg.gradient = !strcmp(shade, "sobel") ? QVR_GRADIENT_SOBEL : QVR_GRADIENT_CENTRAL;
    }
    size_t n = (size_t)vo->w * vo->h;
    double *rgba = malloc(n * 4 * sizeof *rgba);
    float *img = malloc(n * 4 * sizeof *img);
    int rc = 1;
    if (rgba && img) {
        ref_options opts = {0};
        opts.tolerance = 1e-5;
        double t0 = bench_now();
        qvr_status st = ref_render(&s.vol, s.tf, s.tf_n, &s.cam, &s.cfg, rgba, &opts);
        if (st != QVR_OK) {
            fprintf(stderr, "qvr-bench: reference: %s\n", qvr_status_str(st));
        } else {
            for (size_t i = 0; i < 4 * n; i++)
                img[i] = (float)rgba[i];
            rc = bench_image_write(out, img, vo->w, vo->h) == 0 ? 0 : 1;
            fprintf(stderr, "qvr-bench: reference %s %ux%u%s%s: %.1f s, %llu field evaluations\n", s.name, vo->w,
                    vo->h, shade ? " shaded " : "", shade ? shade : "", bench_now() - t0, opts.evaluations);
        }
    }
    free(rgba);
    free(img);
    scene_free(&s);
    return rc;
}

/* ---- run --------------------------------------------------------------------------------------- */

typedef struct {
    qvr_method method;
    qvr_integration scheme;
    double step, ert, refine;
    int leap, levels, threads;
    /* splatting (method SPLAT or HSPLAT): kernel, radius (0 = the kernel's default), lod_error,
     * lod_pixels, rows per band (0 = the whole frame) */
    int splat;
    qvr_splat_kernel kernel;
    double radius, lod, pixels;
    int rows;
    /* shading (raycast only): cfg.shade with the gradient operator and the normals' source;
     * every other shading parameter is qvr_config_default's (ka 0.1, kd 0.9, ks 0.2, n 10, one
     * camera light at 0,0: the headlight), the ones the shaded reference and the peers use */
    int shade;
    qvr_gradient gradient;
    qvr_normals normals;
    int vbuffer;   /* the V-buffer (QVR_METHOD_VBUFFER): scheme cell, step 1; rows=N its bands */
    char renderer[48], tag[160];
} setting;

/* One optional "key=value" field; 0 or -1. */
static int parse_field(const char *f, setting *st)
{
    char *end = NULL;
    if (!strncmp(f, "refine=", 7)) {
        st->refine = strtod(f + 7, &end);
        return end && !*end && end != f + 7 && st->refine > 0 && st->refine <= 255 ? 0 : -1;
    }
    if (!strncmp(f, "levels=", 7)) {
        long v = strtol(f + 7, &end, 10);
        st->levels = (int)v;
        return end && !*end && end != f + 7 && v >= 1 && v <= 6 ? 0 : -1;
    }
    if (!strncmp(f, "threads=", 8)) {
        long v = strtol(f + 8, &end, 10);
        st->threads = (int)v;
        return end && !*end && end != f + 8 && v >= 1 && v <= 64 ? 0 : -1;
    }
    /* splatting's fields (refused for the ray-casting methods by parse_setting) */
    if (!strncmp(f, "radius=", 7)) {
        st->radius = strtod(f + 7, &end);
        return end && !*end && end != f + 7 && st->radius >= 0.5 && st->radius <= 4 ? 0 : -1;
    }
    if (!strncmp(f, "lod=", 4)) {
        st->lod = strtod(f + 4, &end);
        return end && !*end && end != f + 4 && st->lod >= 0 && st->lod <= 255 ? 0 : -1;
    }
    if (!strncmp(f, "pixels=", 7)) {
        st->pixels = strtod(f + 7, &end);
        return end && !*end && end != f + 7 && st->pixels >= 0 && st->pixels <= 64 ? 0 : -1;
    }
    if (!strncmp(f, "rows=", 5)) {
        long v = strtol(f + 5, &end, 10);
        st->rows = (int)v;
        return end && !*end && end != f + 5 && v >= 1 && v <= 4096 ? 0 : -1;
    }
    /* shading's fields (refused for the other methods by parse_setting) */
    if (!strncmp(f, "shade=", 6)) {
        st->shade = 1;
        if (!strcmp(f + 6, "central"))
            st->gradient = QVR_GRADIENT_CENTRAL;
        else if (!strcmp(f + 6, "sobel"))
            st->gradient = QVR_GRADIENT_SOBEL;
        else
            return -1;
        return 0;
    }
    if (!strncmp(f, "normals=", 8)) {
        if (!strcmp(f + 8, "fly"))
            st->normals = QVR_NORMALS_ON_THE_FLY;
        else if (!strcmp(f + 8, "pre"))
            st->normals = QVR_NORMALS_PRECOMPUTED;
        else
            return -1;
        return 0;
    }
    return -1;
}

static int parse_setting(const char *text, setting *st)
{
    char m[16], sc[16];
    double step, ert;
    int leap, used = 0;
    memset(st, 0, sizeof *st);
    st->levels = 3, st->threads = 1;
    if (sscanf(text, "%15[a-z]/%15[a-z]/%lf/%lf/%d%n", m, sc, &step, &ert, &leap, &used) != 5)
        return -1;
    if (!strcmp(m, "raycast"))
        st->method = QVR_METHOD_EMISSION_ABSORPTION;
    else if (!strcmp(m, "mip"))
        st->method = QVR_METHOD_MIP;
    else if (!strcmp(m, "splat"))
        st->method = QVR_METHOD_SPLAT, st->splat = 1;
    else if (!strcmp(m, "hsplat"))
        st->method = QVR_METHOD_HSPLAT, st->splat = 1;
    else if (!strcmp(m, "vbuffer"))
        st->method = QVR_METHOD_VBUFFER, st->vbuffer = 1;
    else
        return -1;
    if (st->vbuffer && (strcmp(sc, "cell") != 0 || step != 1))
        return -1; /* the V-buffer integrates the cell scheme's segments: no step */
    if (st->splat) { /* the scheme field names the kernel; the scheme stays uniform */
        st->scheme = QVR_INTEGRATE_UNIFORM;
        if (!strcmp(sc, "gauss"))
            st->kernel = QVR_KERNEL_GAUSS;
        else if (!strcmp(sc, "cone"))
            st->kernel = QVR_KERNEL_CONE;
        else
            return -1;
        if (step != 1)
            return -1; /* splatting has no step */
    } else if (!strcmp(sc, "uniform"))
        st->scheme = QVR_INTEGRATE_UNIFORM;
    else if (!strcmp(sc, "cell"))
        st->scheme = QVR_INTEGRATE_CELL;
    else if (!strcmp(sc, "preint"))
        st->scheme = QVR_INTEGRATE_PREINT;
    else
        return -1;
    if (!(step >= 1.0 / 1024 && step <= 4) || !(ert > 0 && ert <= 1) || (leap != 0 && leap != 1))
        return -1;
    st->step = step, st->ert = ert, st->leap = leap;
    int have_levels = 0, have_splat_field = 0, have_lod_field = 0, have_normals = 0;
    for (const char *p = text + used; *p;) { /* "/key=value" fields */
        if (*p != '/')
            return -1;
        p++;
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        char f[48];
        if (n == 0 || n >= sizeof f)
            return -1;
        memcpy(f, p, n);
        f[n] = 0;
        if (parse_field(f, st) != 0)
            return -1;
        have_levels |= !strncmp(f, "levels=", 7);
        have_splat_field |= !strncmp(f, "radius=", 7) || !strncmp(f, "rows=", 5);
        have_lod_field |= !strncmp(f, "lod=", 4) || !strncmp(f, "pixels=", 7);
        have_normals |= !strncmp(f, "normals=", 8);
        p += n;
    }
    if (have_levels && st->refine == 0)
        return -1; /* levels without refine means nothing */
    if (have_lod_field && !st->splat)
        return -1; /* splatting's options on a ray-casting method */
    if (have_splat_field && !st->splat && !(st->vbuffer && st->radius == 0))
        return -1; /* the kernel radius is splatting's; rows= splatting's and the V-buffer's bands */
    if (st->vbuffer && (st->refine > 0 || st->shade || st->threads > 1))
        return -1; /* no rays to refine, no shading; one thread (its rows are compared) */
    if (have_lod_field && st->method != QVR_METHOD_HSPLAT)
        return -1; /* the error bounds belong to the hierarchy */
    if (st->splat && st->refine > 0)
        return -1; /* splatting has no rays to refine */
    if (st->shade && st->method != QVR_METHOD_EMISSION_ABSORPTION)
        return -1; /* shading is emission-absorption by ray casting only (qvr.h) */
    if (have_normals && !st->shade)
        return -1; /* normals without shading means nothing */
    size_t len;
    if (st->splat) {
        /* one row per configuration: the kernel (flat), the band (rows=N), the error bound (hsplat) */
        if (st->method == QVR_METHOD_HSPLAT)
            snprintf(st->renderer, sizeof st->renderer, "qvr-hsplat-e%g", st->lod);
        else if (st->rows > 0)
            snprintf(st->renderer, sizeof st->renderer, "qvr-splat-band%d", st->rows);
        else
            snprintf(st->renderer, sizeof st->renderer, "qvr-splat-%s", sc);
        double r = st->radius > 0 ? st->radius
                                  : (st->kernel == QVR_KERNEL_CONE ? QVR_SPLAT_RADIUS_CONE : QVR_SPLAT_RADIUS_GAUSS) / 65536.0;
        len = (size_t)snprintf(st->tag, sizeof st->tag, "kernel=%s;radius=%.3g;ert=%g;leap=%d", sc, r, ert, leap);
        if (st->method == QVR_METHOD_HSPLAT)
            len += (size_t)snprintf(st->tag + len, sizeof st->tag - len, ";lod=%g", st->lod);
        if (st->pixels > 0)
            len += (size_t)snprintf(st->tag + len, sizeof st->tag - len, ";pixels=%g", st->pixels);
        if (st->rows > 0)
            len += (size_t)snprintf(st->tag + len, sizeof st->tag - len, ";rows=%d", st->rows);
        if (st->threads > 1)
            snprintf(st->tag + len, sizeof st->tag - len, ";threads=%d", st->threads);
        return 0;
    }
    if (st->vbuffer) {
        if (st->rows > 0)
            snprintf(st->renderer, sizeof st->renderer, "qvr-vbuffer-band%d", st->rows);
        else
            snprintf(st->renderer, sizeof st->renderer, "qvr-vbuffer");
        len = (size_t)snprintf(st->tag, sizeof st->tag, "ert=%g;leap=%d", ert, leap);
        if (st->rows > 0)
            snprintf(st->tag + len, sizeof st->tag - len, ";rows=%d", st->rows);
        return 0;
    }
    if (st->shade) /* qvr-shade-fly, qvr-shade-pre (uniform); other schemes name theirs */
        snprintf(st->renderer, sizeof st->renderer, "qvr-shade-%s%s%s",
                 st->scheme == QVR_INTEGRATE_UNIFORM ? "" : sc, st->scheme == QVR_INTEGRATE_UNIFORM ? "" : "-",
                 st->normals == QVR_NORMALS_PRECOMPUTED ? "pre" : "fly");
    else
        snprintf(st->renderer, sizeof st->renderer, "qvr-%s-%s", m, sc);
    if (st->scheme != QVR_INTEGRATE_CELL)
        len = (size_t)snprintf(st->tag, sizeof st->tag, "step=%g;ert=%g;leap=%d", step, ert, leap);
    else
        len = (size_t)snprintf(st->tag, sizeof st->tag, "ert=%g;leap=%d", ert, leap);
    if (st->shade)
        len += (size_t)snprintf(st->tag + len, sizeof st->tag - len, ";gradient=%s",
                                st->gradient == QVR_GRADIENT_SOBEL ? "sobel" : "central");
    if (st->refine > 0)
        len += (size_t)snprintf(st->tag + len, sizeof st->tag - len, ";refine=%g;levels=%d", st->refine, st->levels);
    if (st->threads > 1)
        snprintf(st->tag + len, sizeof st->tag - len, ";threads=%d", st->threads);
    return 0;
}

/* Several threads on one frame: each takes the next chunk of rows (a multiple of
 * qvr_row_granule(), so refinement squares are not cast twice) from a shared counter and renders
 * it with qvr_render_rows() into its own worker memory; the sink writes disjoint image rows. */
typedef struct {
    const qvr_context *ctx;
    const qvr_camera *cam;
    strip_image *ss;
    uint32_t height, chunk;
    atomic_uint next_row;
    atomic_int status; /* first failure, QVR_OK if none */
} frame_job;

typedef struct {
    frame_job *job;
    void *mem;
    size_t mem_size;
    qvr_stats stats;
    pthread_t tid;
} worker;

static void *worker_main(void *arg)
{
    worker *w = arg;
    frame_job *j = w->job;
    memset(&w->stats, 0, sizeof w->stats);
    for (;;) {
        uint32_t r0 = atomic_fetch_add(&j->next_row, j->chunk);
        if (r0 >= j->height || atomic_load(&j->status) != QVR_OK)
            break;
        uint32_t r1 = r0 + j->chunk < j->height ? r0 + j->chunk : j->height;
        qvr_stats part;
        qvr_status q = qvr_render_rows(j->ctx, j->cam, r0, r1, w->mem, w->mem_size, strip_sink_copy, j->ss, &part);
        if (q != QVR_OK) {
            int ok = QVR_OK;
            atomic_compare_exchange_strong(&j->status, &ok, (int)q);
            break;
        }
        w->stats.rays_cast += part.rays_cast;
        w->stats.pixels_skipped += part.pixels_skipped;
        w->stats.samples += part.samples;
        w->stats.cells_visited += part.cells_visited;
        w->stats.blocks_leapt += part.blocks_leapt;
        w->stats.rays_terminated_early += part.rays_terminated_early;
        w->stats.pixels_interpolated += part.pixels_interpolated;
        w->stats.splats += part.splats;
        w->stats.splat_pixels += part.splat_pixels;
        w->stats.nodes_visited += part.nodes_visited;
        w->stats.voxels_skipped += part.voxels_skipped;
        w->stats.sheets += part.sheets;
        w->stats.bands += part.bands;
        w->stats.gradients += part.gradients;
    }
    return NULL;
}

/* One frame on n workers: workers 1..n-1 are new threads, worker 0 is the calling thread. */
static qvr_status render_threaded(const qvr_context *ctx, const qvr_camera *cam, strip_image *ss, worker *ws, int n,
                                  uint32_t chunk, qvr_stats *stats)
{
    frame_job job;
    job.ctx = ctx, job.cam = cam, job.ss = ss, job.height = ss->height, job.chunk = chunk;
    atomic_init(&job.next_row, 0);
    atomic_init(&job.status, QVR_OK);
    int started = 1;
    for (int i = 0; i < n; i++)
        ws[i].job = &job;
    for (int i = 1; i < n; i++, started++)
        if (pthread_create(&ws[i].tid, NULL, worker_main, &ws[i]) != 0)
            break; /* the threads that started (and worker 0) still finish the frame */
    worker_main(&ws[0]);
    for (int i = 1; i < started; i++)
        pthread_join(ws[i].tid, NULL);
    memset(stats, 0, sizeof *stats);
    for (int i = 0; i < started; i++) {
        stats->rays_cast += ws[i].stats.rays_cast;
        stats->pixels_skipped += ws[i].stats.pixels_skipped;
        stats->samples += ws[i].stats.samples;
        stats->cells_visited += ws[i].stats.cells_visited;
        stats->blocks_leapt += ws[i].stats.blocks_leapt;
        stats->rays_terminated_early += ws[i].stats.rays_terminated_early;
        stats->pixels_interpolated += ws[i].stats.pixels_interpolated;
        stats->splats += ws[i].stats.splats;
        stats->splat_pixels += ws[i].stats.splat_pixels;
        stats->nodes_visited += ws[i].stats.nodes_visited;
        stats->voxels_skipped += ws[i].stats.voxels_skipped;
        stats->sheets += ws[i].stats.sheets;
        stats->bands += ws[i].stats.bands;
        stats->gradients += ws[i].stats.gradients;
    }
    if (started < n && atomic_load(&job.status) == QVR_OK)
        fprintf(stderr, "qvr-bench: only %d of %d threads started\n", started, n);
    return (qvr_status)atomic_load(&job.status);
}

/* The V-buffer's defining property, checked on every bench row: its frame (img, RGBA16) is the
 * cell-scheme ray caster's with the same settings, byte for byte. 0 when equal; -1 (with a
 * line) otherwise or on failure. */
static int vbuffer_check(const scene_desc *s, const uint16_t *img, const char *name)
{
    qvr_render_config c = s->cfg;
    c.method = QVR_METHOD_EMISSION_ABSORPTION;
    c.vbuffer_rows = 0;
    const size_t need = qvr_mem_required(&s->vol, &c), n = (size_t)c.width * c.height * 4;
    qvr_context *ctx = malloc(qvr_context_size());
    void *mem = malloc(need ? need : 1);
    uint16_t *twin = malloc(n * sizeof *twin);
    int rc = -1;
    strip_image ss = {(uint8_t *)twin, (size_t)c.width * 8, c.height};
    if (ctx && mem && twin && need && qvr_init(ctx, mem, need, &s->vol, &c) == QVR_OK &&
        qvr_set_tf(ctx, s->tf, s->tf_n) == QVR_OK && qvr_render(ctx, &s->cam, strip_sink_copy, &ss, NULL) == QVR_OK) {
        rc = memcmp(twin, img, n * sizeof *twin) == 0 ? 0 : -1;
        if (rc)
            fprintf(stderr, "qvr-bench: %s: the V-buffer's frame differs from the cell ray caster's\n", name);
    } else {
        fprintf(stderr, "qvr-bench: %s: the cell ray caster's twin frame failed\n", name);
    }
    free(twin);
    free(mem);
    free(ctx);
    return rc;
}

/* Returns 0 (measured), 1 (the core refused the setting: reported and skipped) or -1 (failure). */
static int run_setting(const scene_desc *base, const setting *st, int reps, const float *ref, const char *name,
                       FILE *csv, FILE *stats, FILE *skipped, const char *save_dir)
{
    scene_desc s = *base; /* shares the voxels; only cfg changes */
    s.cfg.method = st->method;
    s.cfg.integration = st->scheme;
    if (scene_to_q16(st->step, &s.cfg.step) != 0)
        return -1;
    s.cfg.ert = st->ert >= 1 ? 65536u : (uint32_t)floor(st->ert * 65536.0 + 0.5);
    s.cfg.leap = st->leap != 0;
    s.cfg.refine_tol = st->refine > 0 ? (qvr_q16)floor(st->refine * 65536.0 + 0.5) : 0;
    s.cfg.refine_levels = (uint32_t)st->levels;
    s.cfg.shade = st->shade != 0;
    if (st->shade) {
        s.cfg.gradient = st->gradient;
        s.cfg.normals = st->normals;
    }
    if (st->splat) { /* no step: cfg.step keeps its default (parse_setting required step 1) */
        s.cfg.splat_kernel = st->kernel;
        s.cfg.splat_radius = st->radius > 0 ? (qvr_q16)floor(st->radius * 65536.0 + 0.5) : 0;
        s.cfg.splat_rows = (uint32_t)st->rows;
        s.cfg.lod_error = (qvr_q16)floor(st->lod * 65536.0 + 0.5);
        s.cfg.lod_pixels = (qvr_q16)floor(st->pixels * 65536.0 + 0.5);
    }
    if (st->vbuffer)
        s.cfg.vbuffer_rows = (uint32_t)st->rows;
    const unsigned w = s.cfg.width, h = s.cfg.height;
    const int nthreads = st->threads;
    size_t mem_size = qvr_mem_required(&s.vol, &s.cfg);
    size_t wmem_size = nthreads > 1 ? qvr_worker_mem_required(&s.cfg) : 1;
    qvr_context *ctx = malloc(qvr_context_size());
    void *mem = malloc(mem_size ? mem_size : 1);
    uint16_t *img = malloc((size_t)w * h * 4 * sizeof *img);
    float *f = malloc((size_t)w * h * 4 * sizeof *f);
    double *times = malloc((size_t)BENCH_MAX_REPS * sizeof *times);
    worker *ws = calloc((size_t)nthreads, sizeof *ws);
    int rc = -1;
    qvr_status q = QVR_OK;
    if (!mem_size || !wmem_size) {
        q = QVR_ERR_PARAM; /* the core's sizing refuses this configuration */
        goto refused;
    }
    if (!ctx || !mem || !img || !f || !times || !ws) {
        fprintf(stderr, "qvr-bench: %s %s: cannot allocate working memory\n", name, st->tag);
        goto done;
    }
    for (int i = 0; nthreads > 1 && i < nthreads; i++) {
        ws[i].mem_size = wmem_size;
        if (!(ws[i].mem = malloc(wmem_size))) {
            fprintf(stderr, "qvr-bench: %s %s: cannot allocate worker memory\n", name, st->tag);
            goto done;
        }
    }
    double t0 = bench_now();
    q = qvr_init(ctx, mem, mem_size, &s.vol, &s.cfg);
    if (q == QVR_OK)
        q = qvr_set_tf(ctx, s.tf, s.tf_n);
    double prep_ms = (bench_now() - t0) * 1e3;
    /* Row chunks for the threads: a multiple of the granule, about 8 chunks per thread. */
    uint32_t g = qvr_row_granule(&s.cfg), chunk = g ? g : 1;
    while (chunk * 8u * (uint32_t)nthreads < h && chunk < 64)
        chunk += g ? g : 1;
    strip_image ss = {(uint8_t *)img, (size_t)w * 8, h};
    qvr_stats qs;
    memset(&qs, 0, sizeof qs);
    int done = 0;
    double spent = 0;
    for (int r = -1; q == QVR_OK && r < BENCH_MAX_REPS && (r < reps || spent < BENCH_MIN_SECONDS); r++) {
        double t1 = bench_now(); /* r = -1: the warm-up frame */
        if (nthreads > 1)
            q = render_threaded(ctx, &s.cam, &ss, ws, nthreads, chunk, &qs);
        else
            q = qvr_render(ctx, &s.cam, strip_sink_copy, &ss, &qs);
        double dt = bench_now() - t1;
        if (r >= 0)
            times[done++] = dt * 1e3, spent += dt;
    }
refused:
    if (q != QVR_OK) {
        /* The core refuses this setting (not supported, or not landed yet): say so, skip it. */
        fprintf(stderr, "qvr-bench: %s %ux%u %s %s: refused by the core (%s): skipped\n", name, w, h, st->renderer,
                st->tag, qvr_status_str(q));
        if (skipped) {
            char why[96];
            snprintf(why, sizeof why, "%s", qvr_status_str(q));
            for (char *c = why; *c; c++)
                if (*c == ',')
                    *c = ';'; /* one CSV field */
            fprintf(skipped, "%s,%u,%u,%s,%s,%s\n", name, w, h, st->renderer, st->tag, why);
        }
        rc = 1;
        goto done;
    }
    if (st->vbuffer && vbuffer_check(&s, img, name) != 0)
        goto done;
    for (size_t i = 0; i < (size_t)w * h * 4; i++)
        f[i] = (float)(img[i] / 65535.0);
    double med = bench_median(times, (size_t)done);
    if (ref) {
        bench_error e = bench_compare(f, ref, (size_t)w * h);
        fprintf(csv, "%s,%u,%u,%s,%s,%.4f,%.3f,%.4f,%.2f\n", name, w, h, st->renderer, st->tag, med, e.max_lsb, e.rmse,
                e.psnr_db);
    } else {
        fprintf(csv, "%s,%u,%u,%s,%s,%.4f,,,\n", name, w, h, st->renderer, st->tag, med);
    }
    if (stats)
        fprintf(stats, "%s,%u,%u,%s,%s,%.3f,%u,%u,%llu,%llu,%llu,%u,%u,%llu,%llu,%llu,%llu,%u,%u,%zu,%llu,%llu,%u\n", name, w, h,
                st->renderer, st->tag, prep_ms, qs.rays_cast, qs.pixels_skipped, (unsigned long long)qs.samples,
                (unsigned long long)qs.cells_visited, (unsigned long long)qs.blocks_leapt, qs.rays_terminated_early,
                qs.pixels_interpolated, (unsigned long long)qs.splats, (unsigned long long)qs.splat_pixels,
                (unsigned long long)qs.nodes_visited, (unsigned long long)qs.voxels_skipped, qs.sheets, qs.bands,
                mem_size, (unsigned long long)qs.gradients, (unsigned long long)qs.pixel_tests, qs.fallback_rays);
    if (save_dir) {
        char path[1200], tag[128];
        snprintf(tag, sizeof tag, "%s", st->tag);
        for (char *c = tag; *c; c++)
            if (*c == ';' || *c == '=')
                *c = '_';
        snprintf(path, sizeof path, "%s/%s-%ux%u-%s-%s.f32", save_dir, name, w, h, st->renderer, tag);
        if (bench_image_write(path, f, w, h) != 0)
            goto done;
    }
    rc = 0;
done:
    for (int i = 0; ws && i < nthreads; i++)
        free(ws[i].mem);
    free(ws);
    free(times);
    free(f);
    free(img);
    free(mem);
    free(ctx);
    return rc;
}

static int cmd_run(const char *scene_path, const view_opts *vo, const char *name, const char *ref_path, int reps,
                   const char *csv_path, const char *stats_path, const char *skipped_path, const char *settings,
                   const char *save_dir)
{
    setting list[64];
    size_t n = 0;
    if (settings) {
        char buf[4096];
        snprintf(buf, sizeof buf, "%s", settings);
        for (char *tok = strtok(buf, ","); tok && n < 64; tok = strtok(NULL, ","))
            if (parse_setting(tok, &list[n++]) != 0) {
                fprintf(stderr,
                        "qvr-bench: bad setting %s (method/scheme/step/ert/leap[/refine=T][/levels=L][/threads=N]"
                        "[/radius=R][/rows=N][/lod=E][/pixels=P][/shade=G][/normals=N])\n",
                        tok);
                return 2;
            }
    } else {
        for (size_t i = 0; i < sizeof default_settings / sizeof *default_settings && n < 64; i++)
            if (parse_setting(default_settings[i], &list[n++]) != 0) {
                fprintf(stderr, "qvr-bench: bad default setting %s\n", default_settings[i]);
                return 2;
            }
    }
    scene_desc s;
    if (load_scene(scene_path, vo, &s) != 0) {
        scene_free(&s);
        return 2;
    }
    float *ref = NULL;
    if (strcmp(ref_path, "none") && !(ref = bench_image_read(ref_path, vo->w, vo->h))) {
        scene_free(&s);
        return 2;
    }
    FILE *csv = fopen(csv_path, "a");
    FILE *stats = stats_path ? fopen(stats_path, "a") : NULL;
    FILE *skipped = skipped_path ? fopen(skipped_path, "a") : NULL;
    int rc = 0;
    if (!csv || (stats_path && !stats) || (skipped_path && !skipped)) {
        fprintf(stderr, "qvr-bench: cannot append to %s\n", !csv ? csv_path : !stats ? stats_path : skipped_path);
        rc = 1;
    }
    for (size_t i = 0; i < n && rc == 0; i++)
        if (run_setting(&s, &list[i], reps, ref, name, csv, stats, skipped, save_dir) < 0)
            rc = 1; /* a refused setting (1) is reported and skipped, not a failure */
    if (csv && fclose(csv) != 0)
        rc = 1;
    if (stats && fclose(stats) != 0)
        rc = 1;
    if (skipped && fclose(skipped) != 0)
        rc = 1;
    free(ref);
    scene_free(&s);
    return rc;
}

/* ---- score ------------------------------------------------------------------------------------- */

/* shift_x, shift_y: the image is moved by this many pixels (zero fill) before the comparison:
 * the negative control of the peer-alignment test (a one-pixel camera error must be caught). */
static int cmd_score(const char *ref_path, const char *img_path, unsigned w, unsigned h, int shift_x, int shift_y)
{
    float *a = bench_image_read(ref_path, w, h);
    float *b = a ? bench_image_read(img_path, w, h) : NULL;
    if (!a || !b) {
        free(a);
        return 2;
    }
    if (shift_x || shift_y) {
        float *moved = calloc((size_t)w * h * 4, sizeof *moved);
        if (!moved) {
            free(a);
            free(b);
            return 1;
        }
        for (long y = 0; y < (long)h; y++)
            for (long x = 0; x < (long)w; x++) {
                long sx = x - shift_x, sy = y - shift_y;
                if (sx >= 0 && sy >= 0 && sx < (long)w && sy < (long)h)
                    memcpy(moved + 4 * ((size_t)y * w + (size_t)x), b + 4 * ((size_t)sy * w + (size_t)sx),
                           4 * sizeof *moved);
            }
        free(b);
        b = moved;
    }
    bench_error e = bench_compare(b, a, (size_t)w * h);
    printf("max_lsb=%.3f rmse=%.4f psnr_db=%.2f\n", e.max_lsb, e.rmse, e.psnr_db);
    free(a);
    free(b);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return usage("needs a command");
    const char *cmd = argv[1];
    if (!strcmp(cmd, "prep"))
        return argc == 3 ? (cmd_prep(argv[2]) ? 1 : 0) : usage("prep needs DIR");
    view_opts vo = {0};
    const char *scene = NULL, *out = NULL, *name = NULL, *ref = NULL, *csv = NULL, *stats = NULL, *settings = NULL, *skipped = NULL,
               *img = NULL, *method = "raycast", *save_dir = NULL, *shift = NULL, *shade = NULL;
    int reps = 5;
    for (int i = 2; i < argc; i++) {
        int v = parse_view(&vo, argc, argv, &i);
        if (v < 0)
            return usage("bad --size, --azimuth, --elevation or --view-height-r");
        if (v)
            continue;
        const char *a = argv[i];
        if (a[0] != '-') {
            scene = a;
            continue;
        }
        if (i + 1 >= argc)
            return usage("option needs a value");
        const char *val = argv[++i];
        if (!strcmp(a, "-o"))
            out = val;
        else if (!strcmp(a, "--name"))
            name = val;
        else if (!strcmp(a, "--ref"))
            ref = val;
        else if (!strcmp(a, "--csv"))
            csv = val;
        else if (!strcmp(a, "--stats"))
            stats = val;
        else if (!strcmp(a, "--skipped"))
            skipped = val;
        else if (!strcmp(a, "--settings"))
            settings = val;
        else if (!strcmp(a, "--img"))
            img = val;
        else if (!strcmp(a, "--shift"))
            shift = val;
        else if (!strcmp(a, "--save-dir"))
            save_dir = val;
        else if (!strcmp(a, "--shade")) {
            shade = val;
            if (strcmp(shade, "central") && strcmp(shade, "sobel"))
                return usage("--shade must be central or sobel");
        } else if (!strcmp(a, "--method")) {
            method = val;
            if (strcmp(method, "raycast") && strcmp(method, "mip"))
                return usage("--method must be raycast or mip");
        } else if (!strcmp(a, "--reps")) {
            reps = atoi(val);
            if (reps < 1 || reps > BENCH_MAX_REPS)
                return usage("--reps must be 1..1000");
        } else
            return usage("unknown option");
    }
    if (!strcmp(cmd, "score")) {
        if (!ref || !img || !vo.w)
            return usage("score needs --ref, --img and --size");
        int dx = 0, dy = 0;
        if (shift && sscanf(shift, "%d,%d", &dx, &dy) != 2)
            return usage("--shift must be DX,DY");
        return cmd_score(ref, img, vo.w, vo.h, dx, dy);
    }
    if (!scene || !vo.w)
        return usage("needs a scene file and --size");
    if (!strcmp(cmd, "ref")) {
        if (!out)
            return usage("ref needs -o");
        if (shade && strcmp(method, "raycast"))
            return usage("--shade needs --method raycast");
        return cmd_ref(scene, &vo, method, shade, out);
    }
    if (!strcmp(cmd, "run")) {
        if (!name || !ref || !csv)
            return usage("run needs --name, --ref and --csv");
        return cmd_run(scene, &vo, name, ref, reps, csv, stats, skipped, settings, save_dir);
    }
    return usage("unknown command");
}
