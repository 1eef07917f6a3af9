/*
 * cli.h - the render options of `qvr render` / `qvr reference` (and of commands built on them,
 * such as `qvr stream`): parsing into cli_options, then building the one integer scene_desc.
 *
 * Decimal options are kept as typed until cli_make_scene() quantises each of them exactly once
 * (scene_to_q16, or UQ0.16 for the background); --distance and --view-height are world units on
 * the command line and become multiples of the volume's bounding radius R (scene_radius()).
 *
 * The options themselves (names, ranges, which command, method, integration... each applies to)
 * are the rows of one table, cli/options.c; cli_parse_option and cli_check are generated from it.
 * cli_make_scene prints at most a one-line note (--tf NAME: the preset, though a file NAME
 * exists) and a one-line warning (a flat volume: 1 voxel along an axis has no cells, so every
 * view renders empty) on stderr; everything else goes into err.
 *
 * Functions return 0 on success, -1 with ONE line (no newline) in err.
 */
#ifndef QVR_HOST_CLI_H
#define QVR_HOST_CLI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "render/scene.h"
#include "io/png_out.h"
#include "io/volume_io.h"
#include "cli/options.h"
#include "video/animate.h"
#include "video/v4l2_out.h"
#include "video/yuv.h"

/** The options of `qvr stream` only (stream.h documents them). */
typedef struct {
    const char *device;           /* --device /dev/videoN */
    const char *dump_dir;         /* --dump-dir DIR (instead of a device) */
    double fps;                   /* default 30 */
    uint64_t frames;              /* default 0: until a signal (--dump-dir: one period) */
    uint32_t period;
    bool have_period;
    anim_kind anim;               /* default orbit */
    yuv_pix pix;                  /* default yuyv */
    int late_stretch;             /* --late: 0 drop (default), 1 stretch */
    uint32_t timeout_ms;          /* default 2000 */
    v4l2o_io io;                  /* default auto */
    bool quiet;
} cli_stream_opts;

/** A directional light of --light / --light2 (qvr_light before quantisation). */
typedef struct {
    double azimuth, elevation;    /* degrees; elevation in [-90, 90] */
    bool world;                   /* ",world": fixed to the world, else to the camera */
} cli_light;

/** Iso-values --iso takes at most. */
#define CLI_MAX_ISO 16

typedef struct {
    unsigned command;             /* CLI_CMD_* of the command parsed for (default render) */
    unsigned char given[CLI_MAX_OPTIONS]; /* row k of the option table was given */
    /* volume */
    const char *volume_path;      /* NULL: a demo */
    const char *demo_name;        /* default "ml41" */
    bool have_demo;               /* --demo given (an error with --volume) */
    bool have_dims, have_type, have_offset, have_spacing;
    vio_raw_params raw;           /* --dims, --type (default u8), --offset (default 0) */
    double spacing[3];
    vio_window window;
    const char *tf_spec;          /* default "vtk-ramp" */
    /* rendering */
    qvr_method method;
    qvr_integration integration;
    qvr_order order;
    double step;                  /* default 1 */
    bool have_ert;
    double ert;                   /* default QVR_ERT_DEFAULT */
    bool no_leap;
    bool have_unit_distance, have_gamma, have_tau, have_strip_rows;
    double unit_distance, gamma, tau;
    uint32_t strip_rows;
    bool dither;
    double exposure;              /* --exposure E: Sabella, [1/1024, 1024]; default tau */
    bool have_exposure;
    /* shading, scattering and 2D TFs (--method raycast; cli_make_scene quantises them) */
    bool shade;                   /* --shade: Blinn-Phong */
    bool scatter;                 /* --scatter: single scattering with volumetric shadows */
    cli_light light[2];           /* --light, --light2: default the headlight 0,0 (camera) */
    bool have_light, have_light2;
    double ambient, diffuse, specular, shininess; /* --ambient .. --shininess */
    bool have_ambient, have_diffuse, have_specular, have_shininess;
    qvr_gradient gradient;        /* --gradient: default central */
    qvr_normals normals;          /* --normals: default on-the-fly */
    double albedo;                /* --albedo A: [0, 1], default 0.9 */
    bool have_albedo;
    uint32_t light_grid;          /* --light-grid L: log2 of the grid spacing, 0..3, default 1 */
    bool have_light_grid;
    const char *tf2d_path;        /* --tf2d FILE */
    double iso[CLI_MAX_ISO];      /* --iso V[,V...]: iso-values in the core's voxel units */
    size_t iso_n;                 /* 0: no --iso */
    double iso_width;             /* --iso-width R: smallest spacings, default 1 */
    bool have_iso_width;
    double gmag_max;              /* --gmag-max G: value units per smallest spacing */
    bool have_gmag_max;
    bool have_refine, have_refine_levels;
    double refine;                /* --refine TOL: 8-bit LSB, 0..255; default 0 = off */
    uint32_t refine_levels;       /* --refine-levels L: 1..QVR_MAX_REFINE_LEVELS, default 3 */
    /* Sabella's quantities and colour mapping (--method sabella; cli_make_mapping quantises
     * them; qvr remap takes the mapping options too) */
    qvr_sabella_map sabella_map;  /* --map mdi|mci: default none (qvr remap: mdi) */
    double map_range[3][2];       /* --hue-range, --sat-range, --val-range (val: unit distances) */
    double map_out[3][2];         /* --hue (degrees), --sat, --val */
    bool have_map_range[3], have_map_out[3];
    double map_curve[3][2 * QVR_SABELLA_CURVE_POINTS]; /* --hue-curve ...: x,y pairs */
    size_t map_curve_n[3];        /* points given (0: linear) */
    bool stop_early;              /* --quantities-stop-early: cfg.sabella_stop_all */
    const char *save_quantities;  /* --save-quantities Q.qvrq (qvr render, reference) */
    const char *quantities_in;    /* qvr remap's Q.qvrq */
    uint32_t remap_time;          /* qvr remap --time N: re-map N times, print the mean */
    bool have_remap_time;
    bool remap_info;              /* qvr remap --info: the header as JSON */
    /* splatting (--method splat, hsplat) */
    qvr_splat_kernel splat_kernel; /* --kernel: default gauss */
    bool have_kernel_radius, have_splat_rows, have_lod_error, have_lod_pixels;
    double kernel_radius;         /* --kernel-radius R: voxel steps, [0.5, 4]; default the kernel's */
    uint32_t splat_rows;          /* --splat-rows N: 1..height; default the whole image */
    double lod_error;             /* --lod-error E: 8-bit LSB, [0, 255]; hsplat only, default 0 */
    double lod_pixels;            /* --lod-pixels P: pixels, [0, 64]; hsplat only, default 0 */
    /* the V-buffer (--method vbuffer) */
    bool have_vbuffer_rows;
    uint32_t vbuffer_rows;        /* --vbuffer-rows N: 1..height; default 0, a worker's rows */
    /* how the core renders (qvr render, qvr stream; not a property of the scene) */
    bool have_threads, have_repeat;
    uint32_t threads;             /* --threads N: default the online CPUs (pool_default_threads) */
    uint32_t repeat;              /* --repeat N: qvr render only, default 1 */
    /* camera */
    qvr_projection projection;
    bool have_fov, have_distance, have_view_height;
    double fov, azimuth, elevation, distance, view_height;
    /* output */
    uint32_t width, height;       /* default 256x256 */
    qvr_pixel_format format;      /* default rgb888 */
    bool have_background;
    double background[3];
    const char *out_png;
    const char *out_raw16;
    bool stats, stats_json;
    bool have_tolerance;          /* --tolerance: qvr reference only */
    double tolerance;
    cli_stream_opts stream;       /* qvr stream only */
} cli_options;

/** Fills the documented defaults, for `qvr render` (set command before parsing for another). */
void cli_defaults(cli_options *o);

/** True if the option called name (e.g. "--tf") was given. */
bool cli_given(const cli_options *o, const char *name);

/** The integration the chosen method computes with: --integrate's (default uniform), or the
 *  method's own where it has only one (--method vbuffer: the cell scheme, given or not). */
qvr_integration cli_integration(const cli_options *o);

/**
 * Parses the option at argv[*i] (also the --opt=value form). Returns 1 if it was a render option
 * (*i is advanced past its value), 0 if it is not one (so a caller can handle its own options),
 * -1 on a bad value or a missing value.
 */
int cli_parse_option(cli_options *o, int argc, char **argv, int *i, char *err, size_t errlen);

/** Parses argv[first..argc) entirely as render options; unknown options are errors. Also checks
 *  combinations (cli_check). */
int cli_parse(cli_options *o, int argc, char **argv, int first, char *err, size_t errlen);

/** Checks option combinations (e.g. --fov needs --perspective), every option the chosen
 *  command, method, integration, projection or format ignores, and that no file is named twice
 *  (outputs, and an output that is an input). */
int cli_check(const cli_options *o, char *err, size_t errlen);

/** The mapping channels, as the rows of cli_options' map_* arrays. */
enum { CLI_MAP_HUE = 0, CLI_MAP_SAT = 1, CLI_MAP_VAL = 2 };

/**
 * The qvr_sabella_mapping of the mapping options: qvr_sabella_mapping_default's ranges for the
 * options not given; every decimal rounded half up to Q16.16 once; --val-range's I (unit
 * distances) becomes the core's tau I with tau_q16 (the scene's, or a quantity file's, tau).
 * Refuses (one line naming the option) a range that quantises empty, a value range above
 * tau I = 64, a curve whose x do not rise strictly after quantisation; then
 * qvr_sabella_mapping_check must accept it.
 */
int cli_make_mapping(const cli_options *o, qvr_q16 tau_q16, qvr_sabella_mapping *m, char *err,
                     size_t errlen);

/** Loads the volume and TF and builds the scene. On failure the scene holds nothing. */
int cli_make_scene(const cli_options *o, scene_desc *s, char *err, size_t errlen);

/**
 * Writes the image outputs atomically (png_out.h): -o from pixels in o->format (gray8, rgb565,
 * rgb888) and --raw16 from native RGBA16 pixels, each only if named, o->width x o->height;
 * extra (may be NULL): one more output already prepared (the quantity file), committed with
 * them as one (out_commit_all) and aborted on any failure.
 */
int cli_write_outputs(const cli_options *o, const void *pixels, const uint16_t *rgba16,
                      out_pending *extra, char *err, size_t errlen);

/** The name of the first option given other than except (NULL: none). */
const char *cli_first_given_except(const cli_options *o, const char *except);

#endif
