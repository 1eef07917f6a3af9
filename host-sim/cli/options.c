/*
 * options.c - the option table of `qvr` and everything generated from it (see options.h):
 * parsing into cli_options, the refusal of repeated, conflicting and inapplicable options, the
 * volume options of info/convert/export-c (cli/commands.h), and the per-command help.
 */
#include "cli/options.h"

#include "common/err_line.h"
#include "cli/cli.h"
#include "cli/commands.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/demo_volumes.h"
#include "io/tf.h"
#include "render/render_pool.h"

/* Enumerations are stored through an int pointer. */
_Static_assert(sizeof(qvr_method) == sizeof(int) && sizeof(qvr_integration) == sizeof(int) &&
                   sizeof(qvr_order) == sizeof(int) && sizeof(qvr_pixel_format) == sizeof(int) &&
                   sizeof(qvr_projection) == sizeof(int) && sizeof(vio_raw_type) == sizeof(int) &&
                   sizeof(anim_kind) == sizeof(int) && sizeof(yuv_pix) == sizeof(int) &&
                   sizeof(v4l2o_io) == sizeof(int) && sizeof(qvr_splat_kernel) == sizeof(int) &&
                   sizeof(qvr_gradient) == sizeof(int) && sizeof(qvr_normals) == sizeof(int) &&
                   sizeof(qvr_sabella_map) == sizeof(int),
               "the option table stores enumerations as int");

typedef enum {
    K_FLAG,  /* no value: sets a bool */
    K_SET,   /* no value: sets an int field to the row's n (e.g. --ortho, --perspective) */
    K_UINT,  /* an integer in [lo, hi] into a uint32_t */
    K_U64,   /* an integer in [lo, hi] into a uint64_t */
    K_DEC,   /* a decimal in the range into a double */
    K_LIST,  /* n comma-separated decimals, each in the range, into double[n] */
    K_ENUM,  /* one of names[] -> values[] into an int */
    K_STR,   /* a path or name, kept as given */
    K_SIZE,  /* WxH, each in [lo, hi], into two consecutive uint32_t */
    K_DIMS,  /* X,Y,Z, each in [lo, hi], into uint64_t[3] */
    K_LIGHT, /* AZ,EL[,world] into a cli_light (AZ in [lo, hi], EL in [-90, 90]) */
    K_VALUES, /* 1..n comma-separated decimals, each in [lo, hi], strictly increasing, into
                 double[n]; the count into the size_t at .have */
    K_CURVE, /* x,y,x,y,...: 2..n/2 points, x strictly increasing from exactly 0 to exactly 1,
                y in [0, 1], into double[n]; the point count into the size_t at .have */
} opt_kind;

/* What else an option needs to have an effect (checked after parsing). */
typedef enum {
    NEED_NOTHING,
    NEED_PERSPECTIVE, /* --fov */
    NEED_ORTHO,       /* --view-height */
    NEED_RGB565,      /* --dither */
    NEED_REFINE,      /* --refine-levels */
    NEED_F2B,         /* --ert: back-to-front compositing never terminates early */
    NEED_FILE,        /* raw description and percentiles: a --volume FILE, not a demo */
    NEED_DIMS,        /* --type, --offset: a raw file's --dims */
    NEED_DEVICE,      /* pacing and device options of qvr stream: --device, not --dump-dir */
    NEED_IMAGE,       /* --format, --background: an -o image (the raw16 file is RGBA16 without
                         background; --stats alone writes no image) */
    NEED_SHADE,       /* the Blinn-Phong terms: --shade (unshaded scattering has none, qvr.h) */
    NEED_LIGHTS,      /* --light, --light2: --shade or --scatter */
    NEED_GRADIENTS,   /* --gradient, --normals: --shade, --tf2d or --iso */
    NEED_SCATTER,     /* --albedo, --light-grid */
    NEED_ISO,         /* --iso-width, --gmag-max */
    NEED_TF1D,        /* --tf: not with --tf2d, whose table gives colour and opacity */
    NEED_MAP,         /* the mapping options: --map (qvr remap maps MDI by default) */
    NEED_NO_MAP,      /* --exposure: the value range of --map replaces it */
    NEED_PER_RAY,     /* --refine: not with --map or --save-quantities (every pixel's
                         quantities come from its own ray) */
    NEED_QUANTITIES,  /* --quantities-stop-early: --map or --save-quantities, front to back */
} opt_need;

enum { M_EA = 1u << QVR_METHOD_EMISSION_ABSORPTION, M_SAB = 1u << QVR_METHOD_SABELLA,
       M_MIP = 1u << QVR_METHOD_MIP, M_SPL = 1u << QVR_METHOD_SPLAT,
       M_HSP = 1u << QVR_METHOD_HSPLAT, M_VB = 1u << QVR_METHOD_VBUFFER };
/* The ray casters (per-ray options: step, integration, refinement) and the object-order
 * splatters (kernel, bands, level of detail). The V-buffer is neither: it visits the cells in
 * object order but integrates the ray caster's cell scheme, so it takes the options of the
 * emission-absorption model's compositing (order, ert, leaping, the 1D TF) and --integrate
 * cell, and none of the per-ray or splatting ones. */
#define M_RAYS (M_EA | M_SAB | M_MIP)
#define M_SPLATS (M_SPL | M_HSP)
enum { I_UNI = 1u << QVR_INTEGRATE_UNIFORM, I_CELL = 1u << QVR_INTEGRATE_CELL,
       I_PRE = 1u << QVR_INTEGRATE_PREINT };
/* The integrations (--integrate) each method computes with, by method value (cli_check
 * refuses --integrate with another; cli_integration: a method with one, the V-buffer's cell
 * scheme, computes with it whether --integrate names it or not). */
static const unsigned method_integrations[] = {
    [QVR_METHOD_EMISSION_ABSORPTION] = I_UNI | I_CELL | I_PRE,
    [QVR_METHOD_SABELLA] = I_UNI | I_CELL | I_PRE,
    [QVR_METHOD_MIP] = I_UNI | I_CELL,
    [QVR_METHOD_SPLAT] = 0,  /* no integration: --integrate is refused by its methods */
    [QVR_METHOD_HSPLAT] = 0,
    [QVR_METHOD_VBUFFER] = I_CELL,
};
enum { G_NONE, G_VOLUME, G_PROJECTION, G_STATS, G_WINDOW, G_SINK, G_TF2D };
enum { S_VOLUME, S_TF, S_RENDER, S_SHADE, S_MAP, S_CAMERA, S_OUTPUT, S_STREAM, S_COUNT };

static const char *const section_title[S_COUNT] = {
    "Volume", "Transfer function", "Rendering",
    "Shading and scattering (--method raycast; the model: src/qvr.h)",
    "Sabella's quantities and colour mapping (--method sabella; the model: src/qvr.h)",
    "Camera (orbit around the origin, up = +Z)", "Output", "Streaming (qvr stream)"};

#define R_ CLI_CMD_RENDER
#define F_ CLI_CMD_REFERENCE
#define S_ CLI_CMD_STREAM
#define Q_ CLI_CMD_REMAP
#define VOLCMDS (CLI_CMD_INFO | CLI_CMD_CONVERT | CLI_CMD_EXPORT_C)
#define NOHAVE SIZE_MAX
#define OFF(f) offsetof(cli_options, f)
#define STR_(x) #x
#define STR(x) STR_(x)

typedef struct {
    const char *name, *metavar;
    opt_kind kind;
    int section;
    unsigned cmds;          /* CLI_CMD_* bits */
    size_t off;             /* the field it sets */
    size_t have;            /* a bool set when given, or NOHAVE */
    double lo, hi;          /* numeric range (each element of lists, sizes, dims) */
    bool lo_open, hi_open;  /* (lo, ...] instead of [lo, ...] */
    const char *range_text; /* the range as help and messages say it, if not generated */
    int n;                  /* K_LIST: count; K_SET: the value */
    bool ascending;         /* K_LIST: strictly ascending (LO < HI) */
    double max_ratio;       /* K_LIST: largest / smallest at most this (0: no limit) */
    const char *const *names; /* K_ENUM */
    const int *values;
    int group;              /* exclusive group: at most one of its options */
    unsigned methods;       /* M_* the option has an effect in (0: every method) */
    unsigned integrations;  /* I_* likewise */
    opt_need need;
    const char *defval;     /* the default, for the help */
    const char *help;
    const char *elsewhere;  /* why it does not apply to the other commands (optional) */
} opt_row;

/* Index k of method_names is the method value k (mask_names and the messages rely on it). */
static const char *const method_names[] = {"raycast", "sabella", "mip", "splat", "hsplat",
                                           "vbuffer", NULL};
static const int method_values[] = {QVR_METHOD_EMISSION_ABSORPTION, QVR_METHOD_SABELLA,
                                    QVR_METHOD_MIP, QVR_METHOD_SPLAT, QVR_METHOD_HSPLAT,
                                    QVR_METHOD_VBUFFER};
_Static_assert(sizeof method_values / sizeof *method_values == QVR_METHOD_VBUFFER + 1 &&
                   sizeof method_names / sizeof *method_names == QVR_METHOD_VBUFFER + 2 &&
                   sizeof method_integrations / sizeof *method_integrations ==
                       QVR_METHOD_VBUFFER + 1,
               "method_names, method_values and method_integrations are indexed by method value");
static const char *const kernel_names[] = {"gauss", "cone", NULL};
static const int kernel_values[] = {QVR_KERNEL_GAUSS, QVR_KERNEL_CONE};
static const char *const integrate_names[] = {"uniform", "cell", "preint", NULL};
static const int integrate_values[] = {QVR_INTEGRATE_UNIFORM, QVR_INTEGRATE_CELL,
                                       QVR_INTEGRATE_PREINT};
static const char *const order_names[] = {"f2b", "b2f", NULL};
static const int order_values[] = {QVR_ORDER_FRONT_TO_BACK, QVR_ORDER_BACK_TO_FRONT};
static const char *const format_names[] = {"rgb888", "rgb565", "gray8", NULL};
static const int format_values[] = {QVR_PIXEL_RGB888, QVR_PIXEL_RGB565, QVR_PIXEL_GRAY8};
static const char *const type_names[] = {"u8", "u16le", "u16be", "i16le", "i16be", "f32le", NULL};
static const int type_values[] = {VIO_U8, VIO_U16LE, VIO_U16BE, VIO_I16LE, VIO_I16BE, VIO_F32LE};
static const char *const anim_names[] = {"orbit", "tf-sweep", "slice", "none", "hue", "sat",
                                         "val", NULL};
static const int anim_values[] = {ANIM_ORBIT, ANIM_TF_SWEEP, ANIM_SLICE, ANIM_NONE,
                                  ANIM_MAP_HUE, ANIM_MAP_SAT, ANIM_MAP_VAL};
static const char *const map_names[] = {"mdi", "mci", NULL};
static const int map_values[] = {QVR_SABELLA_MAP_MDI, QVR_SABELLA_MAP_MCI};
static const char *const pix_names[] = {"yuyv", "rgb24", "grey", "rgb565", NULL};
static const int pix_values[] = {YUV_PIX_YUYV, YUV_PIX_RGB24, YUV_PIX_GREY, YUV_PIX_RGB565};
static const char *const late_names[] = {"drop", "stretch", NULL};
static const int late_values[] = {0, 1};
static const char *const io_names[] = {"auto", "write", "mmap", NULL};
static const int io_values[] = {V4L2O_IO_AUTO, V4L2O_IO_WRITE, V4L2O_IO_MMAP};
static const char *const gradient_names[] = {"central", "sobel", NULL};
static const int gradient_values[] = {QVR_GRADIENT_CENTRAL, QVR_GRADIENT_SOBEL};
static const char *const normals_names[] = {"on-the-fly", "precomputed", NULL};
static const int normals_values[] = {QVR_NORMALS_ON_THE_FLY, QVR_NORMALS_PRECOMPUTED};

#define ENUM(n) .names = n##_names, .values = n##_values

static const opt_row rows[] = {
    /* ---- volume ---- */
    {"--volume", "FILE", K_STR, S_VOLUME, R_ | F_ | S_, OFF(volume_path), NOHAVE,
     .group = G_VOLUME,
     .help = "a volume file (format detected from its content, then its name; a raw file needs "
             "--dims); at most " STR(QVR_MAX_DIM) " voxels per axis (the core's QVR_MAX_DIM)"},
    {"--demo", "NAME", K_STR, S_VOLUME, R_ | F_ | S_, OFF(demo_name), OFF(have_demo),
     .group = G_VOLUME, .defval = "ml41",
     .help = "a built-in volume: " DEMO_NAMES},
    {"--dims", "X,Y,Z", K_DIMS, S_VOLUME, R_ | F_ | S_ | VOLCMDS, OFF(raw.dims), OFF(have_dims),
     .lo = 1, .hi = 4294967295.0, .need = NEED_FILE,
     .help = "a raw file's voxel counts (x fastest); the file length minus --offset must be "
             "X*Y*Z*bytes exactly"},
    {"--type", "T", K_ENUM, S_VOLUME, R_ | F_ | S_ | VOLCMDS, OFF(raw.type), OFF(have_type),
     ENUM(type), .need = NEED_DIMS, .defval = "u8", .help = "raw voxel type"},
    {"--offset", "BYTES", K_U64, S_VOLUME, R_ | F_ | S_ | VOLCMDS, OFF(raw.offset),
     OFF(have_offset), .lo = 0, .hi = 9007199254740992.0, .range_text = "0..2^53",
     .need = NEED_DIMS, .defval = "0", .help = "raw header bytes to skip"},
    {"--spacing", "SX,SY,SZ", K_LIST, S_VOLUME, R_ | F_ | S_ | VOLCMDS, OFF(spacing),
     OFF(have_spacing), .lo = 0, .lo_open = true, .hi = QVR_MAX_SPACING, .n = 3,
     .max_ratio = QVR_MAX_ANISOTROPY,
     .help = "voxel spacing in world units, overriding the file's (default: the file's, else "
             "1,1,1)"},
    {"--window", "LO,HI|auto", K_LIST, S_VOLUME, R_ | F_ | S_ | VOLCMDS, OFF(window.lo),
     OFF(window.enabled), .lo = -1e300, .hi = 1e300, .range_text = "", .n = 2,
     .ascending = true, .group = G_WINDOW,
     .help = "auto: the window from the 0.5th and 99.5th percentiles of the values (the full "
             "range where they are equal); or map physical values LO..HI onto the core's full "
             "voxel range (u8 0..255, u16 0..65535; round half up, clamped)"},
    {"--window-pct", "P1,P2", K_LIST, S_VOLUME, R_ | F_ | S_ | VOLCMDS, OFF(window.pct_lo),
     OFF(window.percentile), .lo = 0, .hi = 100, .n = 2, .ascending = true, .group = G_WINDOW,
     .need = NEED_FILE,
     .help = "the same window from the P1-th and P2-th percentiles of the file's values"},
    /* ---- transfer function ---- */
    {"--tf", "FILE|PRESET", K_STR, S_TF, R_ | F_ | S_, OFF(tf_spec), NOHAVE,
     .methods = M_EA | M_MIP | M_SPLATS | M_VB, .need = NEED_TF1D, .defval = "vtk-ramp",
     .help = "a preset (" TF_PRESET_NAMES ") or a TF file of lines `value r g b alpha` (value "
             "as the core sees the voxel: 0..255 u8, 0..65535 u16; r g b alpha in [0,1]); a bare "
             "preset name is the preset even if a file of that name exists (a note says so): "
             "write ./NAME for the file; with --iso, the colour and opacity of each iso-value"},
    {"--tf2d", "FILE", K_STR, S_TF, R_ | F_ | S_, OFF(tf2d_path), NOHAVE, .group = G_TF2D,
     .methods = M_EA, .integrations = I_UNI | I_CELL,
     .help = "a 2D TF on (value, gradient magnitude) from a text file (format: README.md, "
             "host-sim/tf/tf2d.c) instead of --tf"},
    {"--iso", "V[,V...]", K_VALUES, S_TF, R_ | F_ | S_, OFF(iso), OFF(iso_n), .lo = 0,
     .hi = 65535, .n = CLI_MAX_ISO, .group = G_TF2D, .methods = M_EA,
     .integrations = I_UNI | I_CELL,
     .range_text = "1.." STR(CLI_MAX_ISO) " values, each in the voxel range (0..255 u8, "
                   "0..65535 u16), increasing",
     .help = "Levoy's iso-surface opacity, a 2D TF: alpha = alpha_v (1 - |V - f| / (R |grad "
             "f|)) within R |grad f| of each iso-value V, 0 outside; alpha_v and the colour are "
             "--tf's at V"},
    {"--iso-width", "R", K_DEC, S_TF, R_ | F_ | S_, OFF(iso_width), OFF(have_iso_width),
     .lo = 1.0 / 16, .hi = 64, .range_text = "[1/16, 64]", .methods = M_EA, .need = NEED_ISO,
     .defval = "1: a surface 2 samples thick at the default step, so no ray steps over it",
     .help = "Levoy's r: the iso-surface's half thickness in smallest voxel spacings (with "
             "--iso)"},
    {"--gmag-max", "G", K_DEC, S_TF, R_ | F_ | S_, OFF(gmag_max), OFF(have_gmag_max), .lo = 0,
     .lo_open = true, .hi = 65536, .methods = M_EA, .need = NEED_ISO,
     .defval = "the volume's largest gradient magnitude",
     .help = "the gradient magnitude of the 2D table's last node (value units per smallest "
             "spacing; with --iso); larger magnitudes take the last node's opacity"},
    /* ---- rendering ---- */
    {"--method", "M", K_ENUM, S_RENDER, R_ | F_ | S_, OFF(method), NOHAVE, ENUM(method),
     .defval = "raycast",
     .help = "raycast (emission-absorption), sabella (grey, from the voxel value: no TF), mip, "
             "splat (the emission-absorption model in object order: one footprint per voxel, "
             "Westover), hsplat (hierarchical splatting over a pyramid, Laur and Hanrahan), "
             "vbuffer (the V-buffer, Upson and Keeler: the cells visited once each in "
             "visibility order, every pixel ray's segment in a cell integrated there into the "
             "pixel's accumulator; the emission-absorption model with --integrate cell, whose "
             "ray-cast image it gives byte for byte); qvr reference renders splat, hsplat and "
             "vbuffer scenes as raycast, the exact emission-absorption integral they "
             "approximate"},
    {"--integrate", "I", K_ENUM, S_RENDER, R_ | F_ | S_, OFF(integration), NOHAVE,
     ENUM(integrate), .methods = M_RAYS | M_VB, .defval = "uniform; vbuffer: cell, its only one",
     .help = "uniform steps, cell (per-cell pre-integrated) or preint (uniform steps, each "
             "segment pre-integrated; not with mip, not in qvr reference)"},
    {"--step", "S", K_DEC, S_RENDER, R_ | F_ | S_, OFF(step), NOHAVE, .lo = 1.0 / 1024, .hi = 4,
     .range_text = "[1/1024, 4]", .methods = M_RAYS, .integrations = I_UNI | I_PRE,
     .defval = "1",
     .help = "uniform sample spacing in smallest-voxel-spacing units"},
    {"--order", "O", K_ENUM, S_RENDER, R_ | F_ | S_, OFF(order), NOHAVE, ENUM(order),
     .methods = M_EA | M_SAB | M_SPLATS | M_VB, .defval = "f2b",
     .help = "compositing order (the splatters: the order sheets are composited in; vbuffer: "
             "the order the cells are visited in)"},
    {"--ert", "T", K_DEC, S_RENDER, R_ | F_ | S_, OFF(ert), OFF(have_ert), .lo = 0,
     .lo_open = true, .hi = 1, .methods = M_EA | M_SAB | M_SPLATS | M_VB, .need = NEED_F2B,
     .defval = "1-2^-9, light neglected < half an 8-bit LSB",
     .help = "stop a ray once its opacity reaches T (the splatters: a pixel takes no more "
             "splats; vbuffer: a pixel takes no more cell segments); 1 = never early"},
    {"--no-leap", NULL, K_FLAG, S_RENDER, R_ | F_ | S_, OFF(no_leap), NOHAVE,
     .methods = M_RAYS | M_VB,
     .help = "do not leap transparent blocks (vbuffer: do not skip a transparent block's "
             "cells; the splatters always skip them)"},
    {"--unit-distance", "U", K_DEC, S_RENDER, R_ | F_ | S_, OFF(unit_distance),
     OFF(have_unit_distance), .lo = 1.0 / 16, .hi = 1024, .range_text = "[1/16, 1024]",
     .methods = M_EA | M_SAB | M_SPLATS | M_VB, .defval = "1",
     .help = "opacity unit distance in smallest voxel spacings"},
    {"--gamma", "G", K_DEC, S_RENDER, R_ | F_ | S_, OFF(gamma), OFF(have_gamma), .lo = 0.1,
     .hi = 8, .methods = M_SAB, .defval = "1", .help = "Sabella exponent"},
    {"--tau", "T", K_DEC, S_RENDER, R_ | F_ | S_, OFF(tau), OFF(have_tau), .lo = 0.001,
     .hi = 1000, .methods = M_SAB,
     .defval = "ln 10 / G, G the 99th percentile of the volume's axis-aligned column "
               "integrals of rho^gamma in unit distances: the densest 1 % of rays reach "
               "opacity 0.9",
     .help = "Sabella extinction per unit distance"},
    {"--exposure", "E", K_DEC, S_RENDER, R_ | F_ | S_, OFF(exposure), OFF(have_exposure),
     .lo = 1.0 / 1024, .hi = 1024, .range_text = "[1/1024, 1024]", .methods = M_SAB,
     .need = NEED_NO_MAP,
     .defval = "tau, which maps B's largest value 1/tau to white: the grey is then the ray's "
               "opacity 1 - T, never clamped",
     .help = "Sabella's scale of B before the clamp: the grey is min(E B, 1)"},
    {"--strip-rows", "N", K_UINT, S_RENDER, R_ | F_ | S_, OFF(strip_rows), OFF(have_strip_rows),
     .lo = 1, .hi = QVR_MAX_IMAGE_DIM, .defval = "the core's",
     .help = "rows per strip handed to the sink, at most the image height"},
    {"--dither", NULL, K_FLAG, S_RENDER, R_ | S_ | Q_, OFF(dither), NOHAVE, .need = NEED_RGB565,
     .help = "ordered 4x4 dithering of rgb565 output",
     .elsewhere = "the reference renders without dithering"},
    {"--refine", "TOL", K_DEC, S_RENDER, R_ | S_, OFF(refine), OFF(have_refine), .lo = 0,
     .hi = 255, .methods = M_RAYS, .need = NEED_PER_RAY, .defval = "0 = every ray cast",
     .help = "adaptive image-space refinement: squares whose corner rays differ by at most TOL "
             "(8-bit LSB) are interpolated",
     .elsewhere = "the reference casts every ray"},
    {"--refine-levels", "L", K_UINT, S_RENDER, R_ | S_, OFF(refine_levels),
     OFF(have_refine_levels), .lo = 1, .hi = QVR_MAX_REFINE_LEVELS, .methods = M_RAYS,
     .need = NEED_REFINE,
     .defval = "3", .help = "log2 of the coarsest refinement square",
     .elsewhere = "the reference casts every ray"},
    /* splatting (the radius, error and pixel bounds become Q16.16 in cli_make_scene) */
    {"--kernel", "K", K_ENUM, S_RENDER, R_ | F_ | S_, OFF(splat_kernel), NOHAVE, ENUM(kernel),
     .methods = M_SPLATS, .defval = "gauss",
     .help = "the splatting reconstruction kernel, isotropic in voxel steps (gauss: standard "
             "deviation R/3, truncated at R; cone: 1 - r/R)"},
    {"--kernel-radius", "R", K_DEC, S_RENDER, R_ | F_ | S_, OFF(kernel_radius),
     OFF(have_kernel_radius), .lo = 0.5, .hi = 4, .methods = M_SPLATS,
     .defval = "gauss 1.8 (sigma 0.6), cone 1.5",
     .help = "the kernel's radius R in voxel steps"},
    {"--splat-rows", "N", K_UINT, S_RENDER, R_ | F_ | S_, OFF(splat_rows), OFF(have_splat_rows),
     .lo = 1, .hi = QVR_MAX_IMAGE_DIM, .range_text = "1..height (at most " STR(QVR_MAX_IMAGE_DIM) ")",
     .methods = M_SPLATS, .defval = "the whole image",
     .help = "image rows per object-order pass (a band; each band visits the voxels whose "
             "footprints reach it, and the working memory holds one band)"},
    {"--vbuffer-rows", "N", K_UINT, S_RENDER, R_ | F_ | S_, OFF(vbuffer_rows),
     OFF(have_vbuffer_rows), .lo = 1, .hi = QVR_MAX_IMAGE_DIM,
     .range_text = "1..height (at most " STR(QVR_MAX_IMAGE_DIM) ")", .methods = M_VB,
     .defval = "the whole row range of a worker",
     .help = "image rows per pass over the cells (a band: each band visits the cells whose "
             "projection reaches it, and the working memory holds one band: "
             "QVR_VBUFFER_PIXEL_BYTES per pixel)"},
    {"--lod-error", "E", K_DEC, S_RENDER, R_ | F_ | S_, OFF(lod_error), OFF(have_lod_error),
     .lo = 0, .hi = 255, .methods = M_HSP, .defval = "0 = never: the flat splatter's image",
     .help = "draw a pyramid node of 2^L voxels whole when the RMS error of its voxels' "
             "classified RGBA against its mean (8-bit LSB) times 2^L is below E"},
    {"--lod-pixels", "P", K_DEC, S_RENDER, R_ | F_ | S_, OFF(lod_pixels), OFF(have_lod_pixels),
     .lo = 0, .hi = 64, .methods = M_HSP, .defval = "0 = never",
     .help = "draw a pyramid node whole when its projected footprint is less than P pixels "
             "across"},
    {"--threads", "N", K_UINT, S_RENDER, R_ | S_, OFF(threads), OFF(have_threads), .lo = 1,
     .hi = POOL_MAX_THREADS, .defval = "the online CPUs",
     .help = "render threads on one shared context; the image is the same for any N",
     .elsewhere = "the reference has no threads"},
    {"--repeat", "N", K_UINT, S_RENDER, R_, OFF(repeat), OFF(have_repeat), .lo = 1, .hi = 100000,
     .defval = "1", .help = "render the frame N times; --stats reports the median time",
     .elsewhere = "qvr stream renders --frames N"},
    /* ---- shading and scattering ---- */
    {"--shade", NULL, K_FLAG, S_SHADE, R_ | F_ | S_, OFF(shade), NOHAVE, .methods = M_EA,
     .help = "Blinn-Phong shading of every sample with its gradient: c' = min(1, ka c + sum "
             "(kd (N.L) c + ks (N.H)^n))"},
    {"--scatter", NULL, K_FLAG, S_SHADE, R_ | F_ | S_, OFF(scatter), NOHAVE, .methods = M_EA,
     .help = "single scattering of the lights with volumetric shadows (a light-attenuation "
             "grid); with --shade the shaded light is attenuated, without it the TF colour"},
    {"--light", "AZ,EL[,world]", K_LIGHT, S_SHADE, R_ | F_ | S_, OFF(light[0]),
     OFF(have_light), .lo = -32767, .hi = 32767, .methods = M_EA, .need = NEED_LIGHTS,
     .range_text = "AZ in [-32767, 32767], EL in [-90, 90] degrees",
     .defval = "0,0: the headlight",
     .help = "the directional light, fixed to the camera (0,0 shines from the eye; AZ to the "
             "right, EL up) or with ,world fixed to the world (where a camera at AZ, EL would "
             "stand); with --shade or --scatter"},
    {"--light2", "AZ,EL[,world]", K_LIGHT, S_SHADE, R_ | F_ | S_, OFF(light[1]),
     OFF(have_light2), .lo = -32767, .hi = 32767, .methods = M_EA, .need = NEED_LIGHTS,
     .range_text = "AZ in [-32767, 32767], EL in [-90, 90] degrees", .defval = "none",
     .help = "a second light, as --light (without --light the first is the headlight)"},
    {"--ambient", "A", K_DEC, S_SHADE, R_ | F_ | S_, OFF(ambient), OFF(have_ambient), .lo = 0,
     .hi = 1, .methods = M_EA, .need = NEED_SHADE, .defval = "0.1",
     .help = "ka, the unlit share of the TF colour (with --shade)"},
    {"--diffuse", "D", K_DEC, S_SHADE, R_ | F_ | S_, OFF(diffuse), OFF(have_diffuse), .lo = 0,
     .hi = 1, .methods = M_EA, .need = NEED_SHADE, .defval = "0.9",
     .help = "kd, the weight of the diffuse term N.L (with --shade)"},
    {"--specular", "S", K_DEC, S_SHADE, R_ | F_ | S_, OFF(specular), OFF(have_specular),
     .lo = 0, .hi = 1, .methods = M_EA, .need = NEED_SHADE, .defval = "0.2",
     .help = "ks, the weight of the white specular term (N.H)^n (with --shade)"},
    {"--shininess", "N", K_DEC, S_SHADE, R_ | F_ | S_, OFF(shininess), OFF(have_shininess),
     .lo = 1, .hi = 128, .methods = M_EA, .need = NEED_SHADE, .defval = "10",
     .help = "the specular exponent n (with --shade)"},
    {"--gradient", "G", K_ENUM, S_SHADE, R_ | F_ | S_, OFF(gradient), NOHAVE, ENUM(gradient),
     .methods = M_EA, .need = NEED_GRADIENTS, .defval = "central",
     .help = "the gradient operator: central differences or the smoother 3x3x3 Sobel (with "
             "--shade, --tf2d or --iso)"},
    {"--normals", "N", K_ENUM, S_SHADE, R_ | F_ | S_, OFF(normals), NOHAVE, ENUM(normals),
     .methods = M_EA, .need = NEED_GRADIENTS, .defval = "on-the-fly",
     .help = "gradients at each sample, or precomputed per voxel (4 bytes of working memory "
             "each, QVR_NORMAL_BYTES: quantised normal and magnitude; with --shade, --tf2d or "
             "--iso)"},
    {"--albedo", "A", K_DEC, S_SHADE, R_ | F_ | S_, OFF(albedo), OFF(have_albedo), .lo = 0,
     .hi = 1, .methods = M_EA, .need = NEED_SCATTER, .defval = "0.9",
     .help = "the scattered share of the extinction, sigma_s / sigma_t (with --scatter)"},
    {"--light-grid", "L", K_UINT, S_SHADE, R_ | F_ | S_, OFF(light_grid), OFF(have_light_grid),
     .lo = 0, .hi = QVR_LIGHT_GRID_LOG2_MAX, .methods = M_EA, .need = NEED_SCATTER,
     .defval = "0",
     .help = "the light-attenuation grid has a point every 2^L voxels (with --scatter; 0 casts a "
             "shadow ray from every voxel, 1..3 trade shadow detail for 8^L times fewer rays)"},
    /* ---- Sabella's quantities and colour mapping ---- */
    {"--map", "M", K_ENUM, S_MAP, R_ | F_ | S_ | Q_, OFF(sabella_map), NOHAVE, ENUM(map),
     .methods = M_SAB, .defval = "none: the grey min(E B, 1); qvr remap: mdi",
     .help = "colour each ray by Sabella's quantities: mdi maps (M, D, I) -> (H, S, V), mci "
             "(M, C, I) -> (H, S, V): hue from the peak density M, saturation from the peak's "
             "distance D or the density's centroid C (as fractions of 2R, the longest chord; "
             "near is saturated, far is white fog), value from the intensity I"},
    {"--hue-range", "M0,M1", K_LIST, S_MAP, R_ | F_ | S_ | Q_, OFF(map_range[CLI_MAP_HUE]),
     OFF(have_map_range[CLI_MAP_HUE]), .lo = 0, .hi = 1, .n = 2, .ascending = true,
     .methods = M_SAB, .need = NEED_MAP, .defval = "0,1",
     .help = "the peak densities M (rho, 0..1) mapped onto --hue; clamped outside"},
    {"--hue", "H0,H1", K_LIST, S_MAP, R_ | F_ | S_ | Q_, OFF(map_out[CLI_MAP_HUE]),
     OFF(have_map_out[CLI_MAP_HUE]), .lo = 0, .hi = 360, .n = 2, .methods = M_SAB,
     .need = NEED_MAP, .defval = "240,0: blue at M0 to red at M1",
     .help = "the hues in degrees at M0 and M1 (in between linear, through --hue-curve)"},
    {"--sat-range", "X0,X1", K_LIST, S_MAP, R_ | F_ | S_ | Q_, OFF(map_range[CLI_MAP_SAT]),
     OFF(have_map_range[CLI_MAP_SAT]), .lo = 0, .hi = 1, .n = 2, .ascending = true,
     .methods = M_SAB, .need = NEED_MAP, .defval = "0,1",
     .help = "the distances D (mdi) or C (mci), as fractions of 2R, mapped onto --sat"},
    {"--sat", "S0,S1", K_LIST, S_MAP, R_ | F_ | S_ | Q_, OFF(map_out[CLI_MAP_SAT]),
     OFF(have_map_out[CLI_MAP_SAT]), .lo = 0, .hi = 1, .n = 2, .methods = M_SAB,
     .need = NEED_MAP, .defval = "1,0: saturated near, white fog far",
     .help = "the saturations at X0 and X1"},
    {"--val-range", "I0,I1", K_LIST, S_MAP, R_ | F_ | S_ | Q_, OFF(map_range[CLI_MAP_VAL]),
     OFF(have_map_range[CLI_MAP_VAL]), .lo = 0, .hi = 65536, .n = 2, .ascending = true,
     .range_text = "[0, 65536], tau I1 at most 64", .methods = M_SAB, .need = NEED_MAP,
     .defval = "0,1/tau: I from 0 to its largest value (1 - T)/tau",
     .help = "the intensities I (Sabella's B, in unit distances) mapped onto --val"},
    {"--val", "V0,V1", K_LIST, S_MAP, R_ | F_ | S_ | Q_, OFF(map_out[CLI_MAP_VAL]),
     OFF(have_map_out[CLI_MAP_VAL]), .lo = 0, .hi = 1, .n = 2, .methods = M_SAB,
     .need = NEED_MAP, .defval = "0,1",
     .help = "the values (brightness) at I0 and I1; the pixel is the HSV colour plus "
             "--background times 1 - V"},
    {"--hue-curve", "x,y,...", K_CURVE, S_MAP, R_ | F_ | S_ | Q_, OFF(map_curve[CLI_MAP_HUE]),
     OFF(map_curve_n[CLI_MAP_HUE]), .lo = 0, .hi = 1, .n = 2 * QVR_SABELLA_CURVE_POINTS,
     .methods = M_SAB, .need = NEED_MAP, .defval = "linear",
     .help = "the hue channel's curve y(u) of the position u in --hue-range, piecewise "
             "linear through the points"},
    {"--sat-curve", "x,y,...", K_CURVE, S_MAP, R_ | F_ | S_ | Q_, OFF(map_curve[CLI_MAP_SAT]),
     OFF(map_curve_n[CLI_MAP_SAT]), .lo = 0, .hi = 1, .n = 2 * QVR_SABELLA_CURVE_POINTS,
     .methods = M_SAB, .need = NEED_MAP, .defval = "linear",
     .help = "the saturation channel's curve, as --hue-curve"},
    {"--val-curve", "x,y,...", K_CURVE, S_MAP, R_ | F_ | S_ | Q_, OFF(map_curve[CLI_MAP_VAL]),
     OFF(map_curve_n[CLI_MAP_VAL]), .lo = 0, .hi = 1, .n = 2 * QVR_SABELLA_CURVE_POINTS,
     .methods = M_SAB, .need = NEED_MAP, .defval = "linear",
     .help = "the value channel's curve, as --hue-curve"},
    {"--quantities-stop-early", NULL, K_FLAG, S_MAP, R_ | S_, OFF(stop_early), NOHAVE,
     .methods = M_SAB, .need = NEED_QUANTITIES,
     .help = "early termination (--ert) ends M, D, S and C too, not only I: faster, but they "
             "then describe only the ray's part before the stop (with --map or "
             "--save-quantities)",
     .elsewhere = "the reference integrates every ray whole"},
    {"--save-quantities", "Q.qvrq", K_STR, S_MAP, R_ | F_, OFF(save_quantities), NOHAVE,
     .methods = M_SAB,
     .help = "write every pixel's quantities (M, D, C, S, I: 16 bytes, format in "
             "host-sim/io/qvrq.h) for qvr remap; qvr render casts the rays once and colours "
             "-o and --raw16 from the same quantities (qvr reference: its exact quantities, "
             "integrated to --tolerance, default 1e-6 there, and rounded to the record; with "
             "--map its image is their mapping in double)",
     .elsewhere = "it takes a file to colour, not a volume"},
    {"--time", "N", K_UINT, S_MAP, Q_, OFF(remap_time), OFF(have_remap_time), .lo = 1,
     .hi = 100000, .defval = "no timing",
     .help = "re-map the file N times and print the mean time of one re-map in ms",
     .elsewhere = "qvr render --repeat N --stats times a render"},
    {"--info", NULL, K_FLAG, S_MAP, Q_, OFF(remap_info), NOHAVE,
     .help = "print the file's header as one JSON object instead of colouring it",
     .elsewhere = "qvr info describes volumes"},
    /* ---- camera ---- */
    {"--ortho", NULL, K_SET, S_CAMERA, R_ | F_ | S_, OFF(projection), NOHAVE,
     .n = QVR_ORTHOGRAPHIC, .group = G_PROJECTION, .help = "orthographic camera (the default)"},
    {"--perspective", NULL, K_SET, S_CAMERA, R_ | F_ | S_, OFF(projection), NOHAVE,
     .n = QVR_PERSPECTIVE, .group = G_PROJECTION, .help = "perspective camera"},
    {"--fov", "DEG", K_DEC, S_CAMERA, R_ | F_ | S_, OFF(fov), OFF(have_fov), .lo = 1, .hi = 170,
     .need = NEED_PERSPECTIVE, .defval = "30", .help = "vertical field of view"},
    {"--azimuth", "A", K_DEC, S_CAMERA, R_ | F_ | S_, OFF(azimuth), NOHAVE, .lo = -32767,
     .hi = 32767, .defval = "0", .help = "degrees about +Z (0: looking along +Y)"},
    {"--elevation", "E", K_DEC, S_CAMERA, R_ | F_ | S_, OFF(elevation), NOHAVE, .lo = -32767,
     .hi = 32767, .defval = "0", .help = "degrees above the XY plane"},
    {"--distance", "D", K_DEC, S_CAMERA, R_ | F_ | S_, OFF(distance), OFF(have_distance),
     .lo = 0, .lo_open = true, .hi = 1e300, .range_text = "> 0, at most 32767 bounding radii",
     .defval = "fits the bounding sphere", .help = "eye distance in world units"},
    {"--view-height", "H", K_DEC, S_CAMERA, R_ | F_ | S_, OFF(view_height),
     OFF(have_view_height), .lo = 0, .lo_open = true, .hi = 1e300,
     .range_text = "> 0, at most 1024 bounding radii", .need = NEED_ORTHO,
     .defval = "the bounding sphere's diameter", .help = "orthographic view height in world units"},
    /* ---- output ---- */
    {"--size", "WxH", K_SIZE, S_OUTPUT, R_ | F_ | S_, OFF(width), NOHAVE, .lo = 1,
     .hi = QVR_MAX_IMAGE_DIM, .defval = "256x256", .help = "image size"},
    {"--format", "F", K_ENUM, S_OUTPUT, R_ | F_ | Q_, OFF(format), NOHAVE, ENUM(format),
     .need = NEED_IMAGE, .defval = "rgb888",
     .help = "the PNG's pixels: rgb565 is expanded to 8 bits by bit replication, gray8 is an "
             "8-bit grey PNG", .elsewhere = "--pix chooses the pixel format"},
    {"--background", "R,G,B", K_LIST, S_OUTPUT, R_ | F_ | S_ | Q_, OFF(background),
     OFF(have_background), .lo = 0, .hi = 1, .n = 3, .need = NEED_IMAGE, .defval = "0,0,0",
     .help = "background colour"},
    {"-o", "OUT.png", K_STR, S_OUTPUT, R_ | F_ | Q_, OFF(out_png), NOHAVE,
     .help = "the image (- for standard output)", .elsewhere = "it writes --device or --dump-dir"},
    {"--raw16", "OUT.rgba", K_STR, S_OUTPUT, R_ | F_ | Q_, OFF(out_raw16), NOHAVE,
     .help = "premultiplied RGBA without background, 16-bit little-endian per channel, rows "
             "top-down", .elsewhere = "it writes --device or --dump-dir"},
    {"--stats", NULL, K_FLAG, S_OUTPUT, R_ | F_, OFF(stats), NOHAVE, .group = G_STATS,
     .help = "render statistics as `name value` lines, with the median frame time and the setup "
             "time; splat and hsplat add splats, splat_pixels, nodes_visited, voxels_skipped, "
             "sheets and bands; hsplat adds the pyramid's cost: set_tf ms (qvr_set_tf rebuilds "
             "it), mem_required and pyramid_bytes; vbuffer counts cells projected in "
             "cells_visited and pixel-segments integrated in samples, and adds pixel_tests "
             "((cell, pixel) pairs examined), fallback_rays (perspective pixels ray cast "
             "instead) and bands; --shade, --scatter, --tf2d and --iso add "
             "gradients and shadow_samples (qvr reference: its field evaluations)",
     .elsewhere = "it prints its own summary"},
    {"--stats-json", NULL, K_FLAG, S_OUTPUT, R_ | F_, OFF(stats_json), NOHAVE, .group = G_STATS,
     .help = "the same as one JSON object", .elsewhere = "it prints its own summary"},
    {"--tolerance", "E", K_DEC, S_OUTPUT, F_, OFF(tolerance), OFF(have_tolerance), .lo = 0,
     .lo_open = true, .hi = 1, .hi_open = true, .defval = "1e-5",
     .help = "target absolute error per channel of the reference",
     .elsewhere = "only the reference integrates to a tolerance"},
    /* ---- stream ---- */
    {"--device", "/dev/videoN", K_STR, S_STREAM, S_, OFF(stream.device), NOHAVE, .group = G_SINK,
     .help = "the V4L2 output device (e.g. v4l2loopback); this or --dump-dir"},
    {"--dump-dir", "DIR", K_STR, S_STREAM, S_, OFF(stream.dump_dir), NOHAVE, .group = G_SINK,
     .help = "no device: write frames 0..N-1 as DIR/frame-%04u.<pix> (the bytes --device would "
             "get; no pacing); DIR must exist"},
    {"--fps", "F", K_DEC, S_STREAM, S_, OFF(stream.fps), NOHAVE, .lo = 0.1, .hi = 1000,
     .defval = "30", .help = "target rate; frame k is due at t0 + k/F (with --dump-dir only the "
                             "slot the summary compares render times to)"},
    {"--frames", "N", K_U64, S_STREAM, S_, OFF(stream.frames), NOHAVE, .lo = 0,
     .hi = 1000000000000.0, .range_text = "0..10^12",
     .defval = "0 = until SIGINT/SIGTERM; --dump-dir: one period",
     .help = "stop after N frames written"},
    {"--period", "P", K_UINT, S_STREAM, S_, OFF(stream.period), OFF(stream.have_period), .lo = 1,
     .hi = 1000000, .defval = "N if N > 0, else 120",
     .help = "frames per animation cycle"},
    {"--animate", "A", K_ENUM, S_STREAM, S_, OFF(stream.anim), NOHAVE, ENUM(anim),
     .defval = "orbit", .help = "the animation (video/animate.h)"},
    {"--pix", "P", K_ENUM, S_STREAM, S_, OFF(stream.pix), NOHAVE, ENUM(pix), .defval = "yuyv",
     .help = "the device's pixel format (sets the core's format)"},
    {"--late", "L", K_ENUM, S_STREAM, S_, OFF(stream.late_stretch), NOHAVE, ENUM(late),
     .need = NEED_DEVICE, .defval = "drop",
     .help = "rendering slower than the rate: drop skips the frames whose slot has passed, "
             "stretch shifts the schedule"},
    {"--io", "M", K_ENUM, S_STREAM, S_, OFF(stream.io), NOHAVE, ENUM(io), .need = NEED_DEVICE,
     .defval = "auto = write() when the driver offers it", .help = "how frames reach the device"},
    {"--timeout", "MS", K_UINT, S_STREAM, S_, OFF(stream.timeout_ms), NOHAVE, .lo = 1,
     .hi = 600000, .need = NEED_DEVICE, .defval = "2000",
     .help = "longest wait for the device to accept one frame"},
    {"--quiet", NULL, K_FLAG, S_STREAM, S_, OFF(stream.quiet), NOHAVE, .need = NEED_DEVICE,
     .help = "no progress line (it is shown only on a terminal)"},
};
#define NROWS (sizeof rows / sizeof rows[0])
_Static_assert(NROWS <= CLI_MAX_OPTIONS, "CLI_MAX_OPTIONS is too small for the option table");

static const char *const command_names[] = {"render",  "reference", "stream", "info",
                                            "convert", "export-c",  "remap"};

unsigned cli_command_bit(const char *name)
{
    for (unsigned k = 0; k < sizeof command_names / sizeof *command_names; k++)
        if (!strcmp(name, command_names[k]))
            return 1u << k;
    return 0;
}

const char *cli_command_name(unsigned bit)
{
    for (unsigned k = 0; k < sizeof command_names / sizeof *command_names; k++)
        if (bit == 1u << k)
            return command_names[k];
    return "?";
}

#define BAD(...) do { err_set(err, errlen, __VA_ARGS__); return -1; } while (0)

static const opt_row *find_row(const char *name)
{
    for (size_t k = 0; k < NROWS; k++)
        if (!strcmp(rows[k].name, name))
            return &rows[k];
    return NULL;
}

/* A number as help and messages print it: integers without exponent, fractions with %g. */
static void fmt_num(char *buf, size_t len, double x)
{
    if (x == floor(x) && fabs(x) < 1e15)
        snprintf(buf, len, "%.0f", x);
    else
        snprintf(buf, len, "%g", x);
}

/* The allowed values of a row, as one phrase ("1..256", "[0.1, 8]", "one of a, b"). */
static void range_phrase(const opt_row *r, char *buf, size_t len)
{
    char lo[32], hi[32];
    fmt_num(lo, sizeof lo, r->lo);
    fmt_num(hi, sizeof hi, r->hi);
    buf[0] = '\0';
    switch (r->kind) {
    case K_FLAG:
    case K_SET:
    case K_STR:
        return;
    case K_ENUM: {
        size_t used = (size_t)snprintf(buf, len, "one of ");
        for (int k = 0; r->names[k] && used < len; k++)
            used += (size_t)snprintf(buf + used, len - used, "%s%s", k ? ", " : "", r->names[k]);
        return;
    }
    case K_UINT:
    case K_U64:
        if (r->range_text)
            snprintf(buf, len, "%s", r->range_text);
        else
            snprintf(buf, len, "%s..%s", lo, hi);
        return;
    case K_SIZE:
    case K_DIMS:
        snprintf(buf, len, "each %s..%s", lo, hi);
        return;
    case K_LIGHT:
    case K_VALUES:
        snprintf(buf, len, "%s", r->range_text);
        return;
    case K_CURVE:
        snprintf(buf, len, "2..%d points x,y: x increasing from 0 to 1, y in [0, 1]", r->n / 2);
        return;
    case K_DEC:
    case K_LIST: {
        char one[96];
        if (r->range_text)
            snprintf(one, sizeof one, "%s", r->range_text);
        else
            snprintf(one, sizeof one, "%c%s, %s%c", r->lo_open ? '(' : '[', lo, hi,
                     r->hi_open ? ')' : ']');
        if (r->kind == K_DEC) {
            snprintf(buf, len, "%s", one);
            return;
        }
        size_t used = (size_t)snprintf(buf, len, "%s%s", one[0] ? "each in " : "", one);
        if (r->ascending && used < len)
            used += (size_t)snprintf(buf + used, len - used, "%sincreasing", one[0] ? ", " : "");
        if (r->max_ratio > 0 && used < len) {
            char q[32];
            fmt_num(q, sizeof q, r->max_ratio);
            snprintf(buf + used, len - used, ", largest/smallest at most %s (the core's "
                     "anisotropy limit)", q);
        }
        return;
    }
    }
}

/* What a value of the row is called in a message ("an integer in 1..256"). */
static void expected_phrase(const opt_row *r, char *buf, size_t len)
{
    char range[256];
    range_phrase(r, range, sizeof range);
    switch (r->kind) {
    case K_UINT:
    case K_U64: snprintf(buf, len, "an integer in %s", range); break;
    case K_DEC: snprintf(buf, len, "a number in %s", range); break;
    case K_LIST: snprintf(buf, len, "%d comma-separated numbers %s (%s)", r->n, r->metavar, range);
        break;
    case K_SIZE: snprintf(buf, len, "WxH, %s", range); break;
    case K_DIMS: snprintf(buf, len, "three integers X,Y,Z, %s", range); break;
    case K_ENUM: snprintf(buf, len, "%s", range); break;
    case K_LIGHT: snprintf(buf, len, "AZ,EL or AZ,EL,world (%s)", range); break;
    case K_VALUES:
    case K_CURVE: snprintf(buf, len, "%s", range); break;
    default: snprintf(buf, len, "a value"); break;
    }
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

/* A whole string as an unsigned decimal integer (no sign, no blanks). */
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

static bool in_range(const opt_row *r, double v)
{
    if (r->lo_open ? !(v > r->lo) : !(v >= r->lo))
        return false;
    return r->hi_open ? v < r->hi : v <= r->hi;
}

/* Splits s at sep into exactly n non-empty parts (in buf); 0 or -1. */
static int split(const char *s, char sep, int n, char *buf, size_t buflen, char **parts)
{
    if (strlen(s) >= buflen)
        return -1;
    strcpy(buf, s);
    char *p = buf;
    for (int k = 0; k < n; k++) {
        char *c = strchr(p, sep);
        if ((k < n - 1) != (c != NULL))
            return -1;
        if (c)
            *c = '\0';
        parts[k] = p;
        p = c ? c + 1 : p;
    }
    return 0;
}

/* Stores val into the row's field of o: 0, or -1 with the message. */
static int store_value(const opt_row *r, cli_options *o, const char *val, char *err,
                       size_t errlen)
{
    char *base = (char *)o;
    char expect[400];
    expected_phrase(r, expect, sizeof expect);
    switch (r->kind) {
    case K_FLAG:
        *(bool *)(base + r->off) = true;
        break;
    case K_SET:
        *(int *)(base + r->off) = r->n;
        break;
    case K_STR:
        if (!val[0])
            BAD("%s: empty value; expected %s", r->name, r->metavar);
        *(const char **)(base + r->off) = val;
        break;
    case K_ENUM: {
        for (int k = 0; r->names[k]; k++)
            if (!strcmp(val, r->names[k])) {
                *(int *)(base + r->off) = r->values[k];
                return 0;
            }
        BAD("%s %s: expected %s", r->name, val, expect);
    }
    case K_UINT:
    case K_U64: {
        uint64_t v;
        if (parse_u64(val, &v) != 0 || (double)v < r->lo || (double)v > r->hi)
            BAD("%s %s: expected %s", r->name, val, expect);
        if (r->kind == K_UINT)
            *(uint32_t *)(base + r->off) = (uint32_t)v;
        else
            *(uint64_t *)(base + r->off) = v;
        break;
    }
    case K_DEC: {
        double v;
        if (parse_double(val, &v) != 0 || !in_range(r, v))
            BAD("%s %s: expected %s", r->name, val, expect);
        *(double *)(base + r->off) = v;
        break;
    }
    case K_LIST: {
        /* --window auto: the window of vio_auto_window (io/volume_io.h), found at load time */
        if (r->off == OFF(window.lo)) {
            if (!strcmp(val, "auto")) {
                o->window.automatic = true;
                break;
            }
            snprintf(expect, sizeof expect, "LO,HI (2 comma-separated increasing numbers) or auto");
        }
        char buf[256], *parts[3];
        double v[3] = {0, 0, 0};
        if (split(val, ',', r->n, buf, sizeof buf, parts) != 0)
            BAD("%s %s: expected %s", r->name, val, expect);
        for (int k = 0; k < r->n; k++)
            if (parse_double(parts[k], &v[k]) != 0 || !in_range(r, v[k]))
                BAD("%s %s: expected %s", r->name, val, expect);
        if (r->ascending && !(v[0] < v[1]))
            BAD("%s %s: expected %s; %s is not below %s", r->name, val, expect, parts[0],
                parts[1]);
        if (r->max_ratio > 0) {
            double lo = v[0], hi = v[0];
            for (int k = 1; k < r->n; k++) {
                lo = v[k] < lo ? v[k] : lo;
                hi = v[k] > hi ? v[k] : hi;
            }
            if (hi > lo * r->max_ratio)
                BAD("%s %s: largest/smallest spacing is %g, above the core's anisotropy limit "
                    "%g (QVR_MAX_ANISOTROPY; each spacing in (0, %d])", r->name, val, hi / lo,
                    r->max_ratio, QVR_MAX_SPACING);
        }
        memcpy(base + r->off, v, (size_t)r->n * sizeof(double));
        break;
    }
    case K_SIZE: {
        char buf[64], *parts[2];
        uint64_t w, h;
        if (split(val, 'x', 2, buf, sizeof buf, parts) != 0 || parse_u64(parts[0], &w) != 0 ||
            parse_u64(parts[1], &h) != 0 || (double)w < r->lo || (double)w > r->hi ||
            (double)h < r->lo || (double)h > r->hi)
            BAD("%s %s: expected %s", r->name, val, expect);
        uint32_t *wh = (uint32_t *)(base + r->off);
        wh[0] = (uint32_t)w;
        wh[1] = (uint32_t)h;
        break;
    }
    case K_DIMS: {
        char buf[128], *parts[3];
        uint64_t d[3];
        if (split(val, ',', 3, buf, sizeof buf, parts) != 0)
            BAD("%s %s: expected %s", r->name, val, expect);
        for (int k = 0; k < 3; k++)
            if (parse_u64(parts[k], &d[k]) != 0 || (double)d[k] < r->lo || (double)d[k] > r->hi)
                BAD("%s %s: expected %s", r->name, val, expect);
        memcpy(base + r->off, d, sizeof d);
        break;
    }
    case K_LIGHT: {
        char buf[128], *parts[3];
        double az, el;
        const bool three = strchr(val, ',') != strrchr(val, ',');
        if (split(val, ',', three ? 3 : 2, buf, sizeof buf, parts) != 0 ||
            parse_double(parts[0], &az) != 0 || parse_double(parts[1], &el) != 0 ||
            az < r->lo || az > r->hi || el < -90.0 || el > 90.0 ||
            (three && strcmp(parts[2], "world") != 0))
            BAD("%s %s: expected %s", r->name, val, expect);
        cli_light *l = (cli_light *)(base + r->off);
        l->azimuth = az;
        l->elevation = el;
        l->world = three;
        break;
    }
    case K_VALUES: {
        char buf[512];
        double v[CLI_MAX_ISO];
        int n = 0;
        if (strlen(val) >= sizeof buf)
            BAD("%s: %zu characters; expected %s", r->name, strlen(val), expect);
        strcpy(buf, val);
        for (char *p = buf, *c;; p = c + 1) {
            c = strchr(p, ',');
            if (c)
                *c = '\0';
            if (n == r->n)
                BAD("%s %s: more than %d values; expected %s", r->name, val, r->n, expect);
            if (parse_double(p, &v[n]) != 0 || !in_range(r, v[n]))
                BAD("%s %s: expected %s", r->name, val, expect);
            if (n > 0 && !(v[n] > v[n - 1]))
                BAD("%s %s: expected %s; %g follows %g", r->name, val, expect, v[n], v[n - 1]);
            n++;
            if (!c)
                break;
        }
        memcpy(base + r->off, v, (size_t)n * sizeof(double));
        *(size_t *)(base + r->have) = (size_t)n;
        break;
    }
    case K_CURVE: {
        char buf[512];
        double v[2 * QVR_SABELLA_CURVE_POINTS];
        int n = 0;
        if (strlen(val) >= sizeof buf)
            BAD("%s: %zu characters; expected %s", r->name, strlen(val), expect);
        strcpy(buf, val);
        for (char *p = buf, *c;; p = c + 1) {
            c = strchr(p, ',');
            if (c)
                *c = '\0';
            if (n == r->n)
                BAD("%s %s: more than %d points; expected %s", r->name, val, r->n / 2, expect);
            if (parse_double(p, &v[n]) != 0 || !in_range(r, v[n]))
                BAD("%s %s: expected %s; %s is not in [0, 1]", r->name, val, expect, p);
            n++;
            if (!c)
                break;
        }
        if (n % 2 || n < 4)
            BAD("%s %s: %d number%s; expected %s", r->name, val, n, n == 1 ? "" : "s", expect);
        if (v[0] != 0.0 || v[n - 2] != 1.0)
            BAD("%s %s: the first x must be 0 and the last 1; expected %s", r->name, val,
                expect);
        for (int k = 2; k < n; k += 2)
            if (!(v[k] > v[k - 2]))
                BAD("%s %s: x %g follows %g; expected %s", r->name, val, v[k], v[k - 2], expect);
        memcpy(base + r->off, v, (size_t)n * sizeof(double));
        *(size_t *)(base + r->have) = (size_t)(n / 2);
        break;
    }
    }
    return 0;
}

/* Splits argv[*i] into the option name and its value (the next word, or after '='); advances
 * *i. Returns the row, or NULL if the word is not in the table (nothing advanced). *val is NULL
 * for a missing value (-1 in *bad with the message). */
static const opt_row *take_option(int argc, char **argv, int *i, const char **val, int *bad,
                                  char *err, size_t errlen)
{
    const char *arg = argv[*i];
    const char *eq = strncmp(arg, "--", 2) == 0 ? strchr(arg, '=') : NULL;
    size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
    char name[40];
    *bad = 0;
    *val = NULL;
    if (nlen >= sizeof name)
        return NULL;
    memcpy(name, arg, nlen);
    name[nlen] = '\0';
    const opt_row *r = find_row(name);
    if (!r)
        return NULL;
    const bool takes_value = r->kind != K_FLAG && r->kind != K_SET;
    if (!takes_value) {
        if (eq) {
            err_set(err, errlen, "%s takes no value", r->name);
            *bad = 1;
        }
        (*i)++;
        return r;
    }
    if (eq)
        *val = eq + 1;
    else if (*i + 1 < argc)
        *val = argv[++*i];
    else {
        char expect[400];
        expected_phrase(r, expect, sizeof expect);
        err_set(err, errlen, "%s needs a value: %s %s", r->name, r->name,
                r->kind == K_STR ? r->metavar : expect);
        *bad = 1;
    }
    (*i)++;
    return r;
}

int cli_parse_option(cli_options *o, int argc, char **argv, int *i, char *err, size_t errlen)
{
    const char *val;
    int bad;
    const opt_row *r = take_option(argc, argv, i, &val, &bad, err, errlen);
    if (!r)
        return 0;
    if (bad)
        return -1;
    const size_t k = (size_t)(r - rows);
    if (o->given[k])
        BAD("%s is given twice; give it once", r->name);
    if (r->group != G_NONE)
        for (size_t j = 0; j < NROWS; j++)
            if (o->given[j] && rows[j].group == r->group)
                BAD("give either %s or %s, not both", rows[j].name, r->name);
    if (store_value(r, o, val, err, errlen) != 0)
        return -1;
    o->given[k] = 1;
    if (r->have != NOHAVE && r->kind != K_VALUES && r->kind != K_CURVE) /* their .have: a count */
        *(bool *)((char *)o + r->have) = true;
    return 1;
}

bool cli_given(const cli_options *o, const char *name)
{
    const opt_row *r = find_row(name);
    return r && o->given[r - rows];
}

qvr_integration cli_integration(const cli_options *o)
{
    const unsigned own = (unsigned)o->method < sizeof method_integrations / sizeof *method_integrations
                             ? method_integrations[o->method]
                             : 0;
    if (!own || (own & (own - 1))) /* none (the splatters) or a choice: --integrate's */
        return o->integration;
    unsigned k = 0; /* the method's one integration (the V-buffer's cell scheme) */
    while (!(own & (1u << k)))
        k++;
    return (qvr_integration)k;
}

const char *cli_first_given_except(const cli_options *o, const char *except)
{
    for (size_t k = 0; k < NROWS; k++)
        if (o->given[k] && strcmp(rows[k].name, except) != 0)
            return rows[k].name;
    return NULL;
}

/* "raycast, sabella" for the bits of mask in names[]. */
static void mask_names(unsigned mask, const char *const *names, const char *joiner, char *buf,
                       size_t len)
{
    size_t used = 0;
    int count = 0;
    buf[0] = '\0';
    for (int k = 0; names[k] && used < len; k++)
        if (mask & (1u << k))
            used += (size_t)snprintf(buf + used, len - used, "%s%s", count++ ? joiner : "",
                                     names[k]);
}

/* "raycast, sabella and mip" (last = " and "): the bits of mask in names[], as a sentence
 * lists them. */
static void word_list(unsigned mask, const char *const *names, const char *last, char *buf,
                      size_t len)
{
    int total = 0, count = 0;
    for (int k = 0; names[k]; k++)
        total += (mask >> k) & 1u;
    size_t used = 0;
    buf[0] = '\0';
    for (int k = 0; names[k] && used < len; k++)
        if (mask & (1u << k)) {
            count++;
            used += (size_t)snprintf(buf + used, len - used, "%s%s",
                                     count == 1 ? "" : count == total ? last : ", ", names[k]);
        }
}

static void and_list(unsigned mask, const char *const *names, char *buf, size_t len)
{
    word_list(mask, names, " and ", buf, len);
}

static void command_list(unsigned cmds, char *buf, size_t len)
{
    size_t used = 0;
    int count = 0;
    buf[0] = '\0';
    for (unsigned k = 0; k < sizeof command_names / sizeof *command_names && used < len; k++)
        if (cmds & (1u << k))
            used += (size_t)snprintf(buf + used, len - used, "%sqvr %s", count++ ? ", " : "",
                                     command_names[k]);
}

/* Canonical form of a path for comparing: its st_dev/st_ino when it exists; else the
 * realpath of its folder plus its name. */
typedef struct {
    bool exists;
    dev_t dev;
    ino_t ino;
    char canon[PATH_MAX + 256];
} path_id;

static void identify(const char *path, path_id *id)
{
    struct stat st;
    memset(id, 0, sizeof *id);
    if (stat(path, &st) == 0) {
        id->exists = true;
        id->dev = st.st_dev;
        id->ino = st.st_ino;
    }
    char dir[PATH_MAX], real[PATH_MAX];
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    if (slash) {
        size_t n = (size_t)(slash - path);
        if (n >= sizeof dir)
            n = sizeof dir - 1;
        memcpy(dir, path, n);
        dir[n] = '\0';
        if (n == 0)
            strcpy(dir, "/");
    } else {
        strcpy(dir, ".");
    }
    if (realpath(dir, real))
        snprintf(id->canon, sizeof id->canon, "%s/%s", real, base);
    else
        snprintf(id->canon, sizeof id->canon, "%s", path);
}

/* True if a and b name the same file (or would, once created). */
static bool same_file(const char *a, const char *b)
{
    if (!strcmp(a, b))
        return true;
    if (!strcmp(a, "-") || !strcmp(b, "-"))
        return false;
    path_id x, y;
    identify(a, &x);
    identify(b, &y);
    if (x.exists && y.exists)
        return x.dev == y.dev && x.ino == y.ino;
    return !strcmp(x.canon, y.canon);
}

/* The file behind --tf, if it names one (a bare preset name is the preset). */
static const char *tf_file(const cli_options *o)
{
    if (!cli_given(o, "--tf"))
        return NULL;
    qvr_tf_point pts[QVR_MAX_TF_POINTS];
    size_t n;
    return tf_preset(o->tf_spec, QVR_VOXEL_U8, pts, &n) == 0 ? NULL : o->tf_spec;
}

static int check_paths(const cli_options *o, char *err, size_t errlen)
{
    struct { const char *opt, *path; bool output; } f[] = {
        {"-o", o->out_png, true},
        {"--raw16", o->out_raw16, true},
        {"--save-quantities", o->save_quantities, true},
        {"--volume", o->volume_path, false},
        {"--tf", tf_file(o), false},
        {"--dump-dir", o->stream.dump_dir, false},
        {"--tf2d", o->tf2d_path, false},
        {"the quantity file", o->quantities_in, false},
    };
    const int nf = (int)(sizeof f / sizeof *f);
    for (int a = 0; a < nf; a++)
        for (int b = a + 1; b < nf; b++)
            if (f[a].path && f[b].path && (f[a].output || f[b].output) &&
                same_file(f[a].path, f[b].path))
                BAD("%s %s and %s %s name the same file: an output must not overwrite another "
                    "output or an input", f[a].opt, f[a].path, f[b].opt, f[b].path);
    if (o->save_quantities && !strcmp(o->save_quantities, "-") && (o->stats || o->stats_json))
        BAD("--save-quantities - writes the file to standard output, where %s prints too: give "
            "a file", o->stats ? "--stats" : "--stats-json");

    if (((o->out_png && !strcmp(o->out_png, "-")) || (o->out_raw16 && !strcmp(o->out_raw16, "-")))
        && (o->stats || o->stats_json || o->have_remap_time))
        BAD("%s - writes the image to standard output, where %s prints too: give a file",
            o->out_png && !strcmp(o->out_png, "-") ? "-o" : "--raw16",
            o->stats ? "--stats" : o->stats_json ? "--stats-json" : "--time");
    return 0;
}

int cli_check(const cli_options *o, char *err, size_t errlen)
{
    const unsigned cmd = o->command ? o->command : CLI_CMD_RENDER;
    const char *cname = cli_command_name(cmd);
    char list[200];
    /* the integration the method computes with (the V-buffer: the cell scheme, given or not) */
    const qvr_integration integration = cli_integration(o);
    for (size_t k = 0; k < NROWS; k++) {
        if (!o->given[k])
            continue;
        const opt_row *r = &rows[k];
        if (!(r->cmds & cmd)) {
            command_list(r->cmds & (R_ | F_ | S_ | Q_), list, sizeof list);
            BAD("%s does not apply to qvr %s (%s; it applies to %s)", r->name, cname,
                r->elsewhere ? r->elsewhere : "not one of its options", list);
        }
        if (r->methods && !(r->methods & (1u << o->method))) {
            const unsigned m = 1u << o->method;
            and_list(r->methods, method_names, list, sizeof list);
            BAD("%s does not apply to --method %s, which %s (it applies to --method %s)",
                r->name, method_names[o->method],
                (m & M_SPLATS) && !(r->methods & M_SPLATS)
                    ? "splats voxels in object order and casts no rays"
                : (m & M_RAYS) && r->methods == M_VB ? "casts one ray per pixel, in image order"
                : (m & M_RAYS) && !(r->methods & M_RAYS) ? "casts rays and splats nothing"
                : m == M_VB ? "composites the unshaded emission-absorption model of the 1D TF "
                              "cell by cell in object order, with the cell scheme's integral"
                            : "ignores it",
                list);
        }
        /* --integrate itself: one of the integrations its method computes with */
        if (r->off == OFF(integration) &&
            !(method_integrations[o->method] & (1u << o->integration))) {
            word_list(method_integrations[o->method], integrate_names, " or ", list,
                      sizeof list);
            BAD("--integrate %s does not apply to --method %s (%s: use %s)",
                integrate_names[o->integration], method_names[o->method],
                o->method == QVR_METHOD_MIP ? "a maximum is not an integral"
                                            : "it integrates each cell's pixel segments with the "
                                              "ray caster's cell scheme",
                list);
        }
        if (r->integrations && !(r->integrations & (1u << integration))) {
            and_list(r->integrations, integrate_names, list, sizeof list);
            BAD("%s does not apply to --integrate %s, which %s (it applies to --integrate %s)",
                r->name, integrate_names[integration],
                integration == QVR_INTEGRATE_CELL
                    ? "walks whole cells"
                    : "pre-integrates the 1D TF between samples", list);
        }
        switch (r->need) {
        case NEED_NOTHING:
            break;
        case NEED_PERSPECTIVE:
            if (o->projection != QVR_PERSPECTIVE)
                BAD("%s applies to --perspective only (the orthographic camera has no field of "
                    "view)", r->name);
            break;
        case NEED_ORTHO:
            if (o->projection == QVR_PERSPECTIVE)
                BAD("%s applies to the orthographic camera only (use --fov with --perspective)",
                    r->name);
            break;
        case NEED_RGB565:
            if (o->format != QVR_PIXEL_RGB565)
                BAD("%s applies to rgb565 output only (%s)", r->name,
                    cmd == CLI_CMD_STREAM ? "--pix rgb565" : "--format rgb565");
            break;
        case NEED_REFINE:
            if (!(o->refine > 0.0))
                BAD("%s applies only with --refine TOL > 0", r->name);
            break;
        case NEED_F2B:
            if (o->order == QVR_ORDER_BACK_TO_FRONT)
                BAD("%s does not apply to --order b2f (back-to-front compositing cannot stop "
                    "early)", r->name);
            break;
        case NEED_FILE:
            if (!o->volume_path)
                BAD("%s describes a --volume FILE; the demos are generated in the core's range",
                    r->name);
            break;
        case NEED_DIMS:
            if (!o->have_dims)
                BAD("%s describes a raw file: give its --dims X,Y,Z too", r->name);
            break;
        case NEED_DEVICE:
            if (!o->stream.device)
                BAD("%s applies to --device only (--dump-dir writes every frame, unpaced)",
                    r->name);
            break;
        case NEED_IMAGE:
            /* qvr remap --time re-maps into --format's pixels */
            if (cmd != CLI_CMD_STREAM && !o->out_png && !(cmd == Q_ && o->have_remap_time))
                BAD("%s applies to the -o image only (the --raw16 file is premultiplied RGBA16 "
                    "without background)", r->name);
            break;
        case NEED_SHADE:
            if (!o->shade)
                BAD("%s applies only with --shade (a Blinn-Phong term; %s)", r->name,
                    o->scatter ? "unshaded --scatter scales the TF colour by the light and has "
                                 "none"
                               : "nothing is lit without it");
            break;
        case NEED_LIGHTS:
            if (!o->shade && !o->scatter)
                BAD("%s applies only with --shade or --scatter (nothing is lit without them)",
                    r->name);
            break;
        case NEED_GRADIENTS:
            if (!o->shade && !o->tf2d_path && !o->iso_n)
                BAD("%s applies only with --shade, --tf2d or --iso (nothing else takes a "
                    "gradient)", r->name);
            break;
        case NEED_SCATTER:
            if (!o->scatter)
                BAD("%s applies only with --scatter", r->name);
            break;
        case NEED_ISO:
            if (!o->iso_n)
                BAD("%s applies only with --iso (a --tf2d file gives its own table)", r->name);
            break;
        case NEED_TF1D:
            if (o->tf2d_path)
                BAD("%s does not apply with --tf2d, whose table gives the colour and opacity "
                    "(--iso builds a 2D TF from --tf)", r->name);
            break;
        case NEED_MAP:
            if (cmd != Q_ && o->sabella_map == QVR_SABELLA_MAP_NONE)
                BAD("%s applies only with --map mdi|mci (the colour mapping it shapes)", r->name);
            break;
        case NEED_NO_MAP:
            if (o->sabella_map != QVR_SABELLA_MAP_NONE)
                BAD("%s does not apply with --map, whose value range (--val-range) replaces it",
                    r->name);
            break;
        case NEED_PER_RAY:
            if (o->sabella_map != QVR_SABELLA_MAP_NONE || o->save_quantities)
                BAD("%s does not apply with %s (every pixel's quantities come from its own ray)",
                    r->name, o->sabella_map != QVR_SABELLA_MAP_NONE ? "--map" : "--save-quantities");
            break;
        case NEED_QUANTITIES:
            if (o->sabella_map == QVR_SABELLA_MAP_NONE && !o->save_quantities)
                BAD("%s applies only with --map or --save-quantities (the grey image has no M, D "
                    "or C to stop)", r->name);
            if (o->order == QVR_ORDER_BACK_TO_FRONT)
                BAD("%s does not apply to --order b2f (back-to-front compositing cannot stop "
                    "early)", r->name);
            break;
        }
    }
    if (o->integration == QVR_INTEGRATE_PREINT && cmd == CLI_CMD_REFERENCE)
        BAD("--integrate preint: the reference integrates exactly and accepts uniform or cell "
            "only");
    if (o->have_strip_rows && o->strip_rows > o->height)
        BAD("--strip-rows %u is taller than the image (%u rows; --strip-rows 1..height)",
            o->strip_rows, o->height);
    if (cmd == S_ && anim_changes(o->stream.anim) == ANIM_CHANGES_MAPPING &&
        o->sabella_map == QVR_SABELLA_MAP_NONE)
        BAD("--animate %s animates the colour mapping: give --method sabella --map mdi|mci",
            anim_name(o->stream.anim));
    if (cmd == F_ && (o->stats || o->stats_json) && o->sabella_map != QVR_SABELLA_MAP_NONE)
        BAD("%s does not apply to qvr reference with --map (it counts the field evaluations of "
            "the image reference; the quantities' reference maps their records instead)",
            o->stats ? "--stats" : "--stats-json");
    if (o->have_splat_rows && o->splat_rows > o->height)
        BAD("--splat-rows %u is taller than the image (%u rows; --splat-rows 1..height)",
            o->splat_rows, o->height);
    if (o->have_vbuffer_rows && o->vbuffer_rows > o->height)
        BAD("--vbuffer-rows %u is taller than the image (%u rows; --vbuffer-rows 1..height)",
            o->vbuffer_rows, o->height);
    return check_paths(o, err, errlen);
}

int cli_parse(cli_options *o, int argc, char **argv, int first, char *err, size_t errlen)
{
    for (int i = first; i < argc;) {
        const char *arg = argv[i];
        int r = cli_parse_option(o, argc, argv, &i, err, errlen);
        if (r < 0)
            return -1;
        if (r == 0)
            BAD("unknown option %s (see qvr help %s)", arg,
                cli_command_name(o->command ? o->command : CLI_CMD_RENDER));
    }
    return cli_check(o, err, errlen);
}

/* ---- help ------------------------------------------------------------------------------- */

/* Appends text to the help line being built, wrapping at 96 columns with a 25-column indent. */
typedef struct {
    char *buf;
    size_t len, used;
    size_t col;
} help_out;

static void put(help_out *h, const char *s, size_t n)
{
    if (h->used + n + 1 > h->len)
        n = h->used + 1 < h->len ? h->len - h->used - 1 : 0;
    memcpy(h->buf + h->used, s, n);
    h->used += n;
    h->buf[h->used] = '\0';
}

static void put_words(help_out *h, const char *text)
{
    const char *p = text;
    while (*p) {
        while (*p == ' ')
            p++;
        const char *e = p;
        while (*e && *e != ' ')
            e++;
        size_t n = (size_t)(e - p);
        if (!n)
            break;
        /* a separating blank after a word, or after a head as wide as the indent */
        const bool after_text = h->used > 0 && h->buf[h->used - 1] != ' ';
        if (h->col + 1 + n > 96 && h->col > 25) {
            put(h, "\n                         ", 26);
            h->col = 25;
        } else if (h->col >= 25 && after_text) {
            put(h, " ", 1);
            h->col++;
        }
        put(h, p, n);
        h->col += n;
        p = e;
    }
}

/* One row's help; shown_for is the set of commands the help is for: when it is several, a row
 * that applies to only some of them says which. */
static void row_help(const opt_row *r, help_out *h, unsigned shown_for)
{
    char head[64], range[300], text[1200];
    snprintf(head, sizeof head, "  %s%s%s", r->name, r->metavar ? " " : "",
             r->metavar ? r->metavar : "");
    put(h, head, strlen(head));
    h->col = strlen(head);
    if (h->col < 25) {
        put(h, "                         ", 25 - h->col);
        h->col = 25;
    }
    range_phrase(r, range, sizeof range);
    size_t used = (size_t)snprintf(text, sizeof text, "%s", r->help);
    if (range[0] && r->kind != K_ENUM)
        used += (size_t)snprintf(text + used, sizeof text - used, "; %s", range);
    else if (range[0])
        used += (size_t)snprintf(text + used, sizeof text - used, ": %s", range + 7);
    if (r->defval && used < sizeof text)
        used += (size_t)snprintf(text + used, sizeof text - used, " (default %s)", r->defval);
    if (r->methods && shown_for != Q_ && used < sizeof text) { /* remap has no method */
        char m[64];
        mask_names(r->methods, method_names, ", ", m, sizeof m);
        used += (size_t)snprintf(text + used, sizeof text - used, " [--method %s]", m);
    }
    if (r->integrations && used < sizeof text) {
        char m[64];
        mask_names(r->integrations, integrate_names, ", ", m, sizeof m);
        used += (size_t)snprintf(text + used, sizeof text - used, " [--integrate %s]", m);
    }
    if ((shown_for & (shown_for - 1)) && (r->cmds & shown_for) != shown_for && used < sizeof text) {
        char m[200];
        command_list(r->cmds & shown_for, m, sizeof m);
        snprintf(text + used, sizeof text - used, " [%s only]", m);
    }
    put_words(h, text);
    put(h, "\n", 1);
}

void cli_print_options_help(FILE *f, unsigned cmd)
{
    for (int s = 0; s < S_COUNT; s++) {
        bool title = false;
        for (size_t k = 0; k < NROWS; k++) {
            if (rows[k].section != s || !(rows[k].cmds & cmd))
                continue;
            if (!title)
                fprintf(f, "%s:\n", section_title[s]);
            title = true;
            char buf[2048];
            help_out h = {buf, sizeof buf, 0, 0};
            buf[0] = '\0';
            row_help(&rows[k], &h, cmd);
            fputs(buf, f);
        }
    }
}

size_t cli_volume_usage_generated(char *buf, size_t buflen)
{
    help_out h = {buf, buflen, 0, 0};
    buf[0] = '\0';
    put(&h, "Volume options:\n", 16);
    for (size_t k = 0; k < NROWS; k++)
        if (rows[k].cmds & CLI_CMD_INFO)
            row_help(&rows[k], &h, CLI_CMD_INFO);
    return h.used;
}

/* ---- the volume options of info, convert and export-c (cli/commands.h) ------------------- */

/* The same rows as --dims ... --window-pct of qvr render; tests/host/test_options.c checks that
 * this text is what cli_volume_usage_generated() makes of them. */
const char cli_volume_usage[] =
    "Volume options:\n"
    "  --dims X,Y,Z           a raw file's voxel counts (x fastest); the file length minus --offset\n"
    "                         must be X*Y*Z*bytes exactly; each 1..4294967295\n"
    "  --type T               raw voxel type: u8, u16le, u16be, i16le, i16be, f32le (default u8)\n"
    "  --offset BYTES         raw header bytes to skip; 0..2^53 (default 0)\n"
    "  --spacing SX,SY,SZ     voxel spacing in world units, overriding the file's (default: the\n"
    "                         file's, else 1,1,1); each in (0, 10000], largest/smallest at most 4096\n"
    "                         (the core's anisotropy limit)\n"
    "  --window LO,HI|auto    auto: the window from the 0.5th and 99.5th percentiles of the values\n"
    "                         (the full range where they are equal); or map physical values LO..HI\n"
    "                         onto the core's full voxel range (u8 0..255, u16 0..65535; round half\n"
    "                         up, clamped); increasing\n"
    "  --window-pct P1,P2     the same window from the P1-th and P2-th percentiles of the file's\n"
    "                         values; each in [0, 100], increasing\n";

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
    int start = *i, bad;
    const char *val;
    const opt_row *r = take_option(argc, argv, i, &val, &bad, err, errlen);
    if (!r || !(r->cmds & CLI_CMD_INFO)) {
        *i = start;
        return 0;
    }
    if (bad)
        return -1;
    /* Parsed by the same row into a scratch cli_options, then copied. */
    cli_options o;
    memset(&o, 0, sizeof o);
    if (store_value(r, &o, val, err, errlen) != 0)
        return -1;
    bool *have;
    if (!strcmp(r->name, "--dims")) {
        have = &v->have_dims;
        memcpy(v->load.raw.dims, o.raw.dims, sizeof o.raw.dims);
    } else if (!strcmp(r->name, "--type")) {
        have = &v->have_type;
        v->load.raw.type = o.raw.type;
    } else if (!strcmp(r->name, "--offset")) {
        have = &v->have_offset;
        v->load.raw.offset = o.raw.offset;
    } else if (!strcmp(r->name, "--spacing")) {
        have = &v->have_spacing;
        memcpy(v->spacing, o.spacing, sizeof o.spacing);
    } else if (!strcmp(r->name, "--window")) {
        if (v->load.window.percentile)
            BAD("give either --window-pct or --window, not both");
        have = &v->load.window.enabled;
        v->load.window.lo = o.window.lo;
        v->load.window.hi = o.window.hi;
        v->load.window.automatic = o.window.automatic;
    } else {
        if (v->load.window.enabled)
            BAD("give either --window or --window-pct, not both");
        have = &v->load.window.percentile;
        v->load.window.pct_lo = o.window.pct_lo;
        v->load.window.pct_hi = o.window.pct_hi;
    }
    if (*have)
        BAD("%s is given twice; give it once", r->name);
    *have = true;
    return 1;
}

int cli_volume_check(cli_volume_args *v, char *err, size_t errlen)
{
    if ((v->have_type || v->have_offset) && !v->have_dims)
        BAD("%s describes a raw file: give its --dims X,Y,Z too",
            v->have_type ? "--type" : "--offset");
    v->load.have_raw = v->have_dims;
    return 0;
}
