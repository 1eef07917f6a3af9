/*
 * target_test.c - the firmware test image: renders the golden scene set (scenes.c) for the volume
 * linked into this image (symbol test_volume, from qvr export-c) and hands every frame to the port's
 * frame sink (a file NAME.raw on every port here). The same source is built natively for the
 * x86-64 host, for the qemu-user targets and for the bare-metal boards; tests/targets/run.sh
 * compares every target's frames with the host's.
 *
 * Console protocol (one line each, parsed by run.sh and bench.sh):
 *   image volume=NAME target=T endian=little|big bits=32|64 work=BYTES ctx=BYTES
 *   scene NAME W H BPP ok hash=HEX16 samples=N rays=N mem=BYTES strip=ROWS [band=ROWS splats=N]
 *                                  [gradients=N]
 *   scene NAME W H BPP disabled FEATURE STATUS   (a feature compiled out; the expected refusal)
 *   scene NAME W H BPP nomem NEED HAVE            (the board's RAM is too small for the scene)
 *   scene NAME W H BPP error WHAT                 (any failure: this scene fails on this target)
 *   mem METHOD WxH FORMAT band=ROWS strip=ROWS bytes=BYTES   (qvr_mem_required of the splatting
 *                                   methods and of shading for typical displays, after the
 *                                   scenes; make size)
 *   done ok=N disabled=N nomem=N errors=N
 * band= is the splatting band height (rows per object-order pass; the frame's height for
 * splat_rows 0), given only for the splatting methods; gradients= (qvr_stats.gradients) only for
 * the shaded scenes. mem= is qvr_mem_required(); a 2D-TF scene's NEED in a nomem line adds its
 * table (target_scene_tf2d_bytes), which lives at the end of the same working memory.
 * The hash is FNV-1a 64 of the pixels with 16-bit channels taken little-endian, so it is the same
 * on big- and little-endian targets; the frame files hold the native bytes, as the core wrote them.
 *
 * With the argument string "bench SCENE REPEAT" it instead renders SCENE REPEAT times into a sink
 * that drops the strips and prints "bench SCENE repeat=R samples=N rays=N cells=N" (or
 * "bench SCENE nomem NEED HAVE" when the board's RAM is too small for it); the
 * instruction count of REPEAT=2 minus that of REPEAT=1 is the cost of one frame (bench.sh).
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "port.h"
#include "qvr.h"
#include "scenes.h"

#ifndef QVR_TARGET_NAME
#define QVR_TARGET_NAME "unknown"
#endif

extern const qvr_volume test_volume;
extern const char test_volume_name[];

/* ---- console formatting without a C library ---- */

static void put(const char *s) { port_console_write(s); }

static void put_u64(uint64_t v)
{
    char buf[21];
    int i = 20;
    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    put(buf + i);
}

static void put_hex64(uint64_t v)
{
    char buf[17];
    for (int i = 0; i < 16; i++)
        buf[i] = "0123456789abcdef"[(v >> (60 - 4 * i)) & 15u];
    buf[16] = '\0';
    put(buf);
}

static bool str_eq(const char *a, const char *b)
{
    while (*a && *a == *b)
        a++, b++;
    return *a == *b;
}

/* ---- the frame sink: hash and forward to the port ---- */

typedef struct {
    uint64_t hash;
    uint32_t row_bytes;
    bool wide;       /* 16-bit channels (RGB565, RGBA16): hash them little-endian */
    bool forward;    /* hand strips to the port (false in bench mode) */
    bool port_error;
    uint32_t next_row;
    bool order_error;
} frame_state;

#define FNV_OFFSET 0xcbf29ce484222325ull
#define FNV_PRIME 0x100000001b3ull

static bool sink(void *user, uint32_t y0, uint32_t rows, const void *pixels, size_t stride_bytes)
{
    frame_state *fs = user;
    if (y0 != fs->next_row)
        fs->order_error = true; /* strips must arrive top first, without gaps */
    fs->next_row = y0 + rows;
    if (!fs->forward)
        return true;
    const unsigned char *p = pixels;
    for (uint32_t r = 0; r < rows; r++) {
        const unsigned char *row = p + (size_t)r * stride_bytes;
        if (fs->wide) {
            const uint16_t *w = (const uint16_t *)(const void *)row;
            for (uint32_t i = 0; i < fs->row_bytes / 2; i++) {
                fs->hash = (fs->hash ^ (w[i] & 0xFFu)) * FNV_PRIME;
                fs->hash = (fs->hash ^ (uint32_t)(w[i] >> 8)) * FNV_PRIME;
            }
        } else {
            for (uint32_t i = 0; i < fs->row_bytes; i++)
                fs->hash = (fs->hash ^ row[i]) * FNV_PRIME;
        }
    }
    if (!port_frame_strip(y0, rows, pixels, stride_bytes))
        fs->port_error = true;
    return true;
}

/* ---- scenes ---- */

/* The optional feature a scene needs that this build left out, or NULL. */
static const char *disabled_feature(const target_scene *s, const qvr_volume *vol)
{
    if (!QVR_ENABLE_U16 && vol->type == QVR_VOXEL_U16)
        return "u16";
    if (!QVR_ENABLE_CELL && s->integration == QVR_INTEGRATE_CELL && s->method != QVR_METHOD_MIP)
        return "cell";
    if (!QVR_ENABLE_MIP && s->method == QVR_METHOD_MIP)
        return "mip";
    if (!QVR_ENABLE_SABELLA && s->method == QVR_METHOD_SABELLA)
        return "sabella";
    if (!QVR_ENABLE_B2F && s->order == QVR_ORDER_BACK_TO_FRONT)
        return "b2f";
    if (!QVR_ENABLE_PERSPECTIVE && s->projection == QVR_PERSPECTIVE)
        return "perspective";
    if (!QVR_ENABLE_DITHER && s->dither)
        return "dither";
    if (!QVR_ENABLE_SPLAT && (s->method == QVR_METHOD_SPLAT || s->method == QVR_METHOD_HSPLAT))
        return "splat";
    if (!QVR_ENABLE_HSPLAT && s->method == QVR_METHOD_HSPLAT)
        return "hsplat";
    if (!QVR_ENABLE_SHADE && s->shading != SHADING_NONE)
        return "shade";
    if (!QVR_ENABLE_TF2D && s->shading == SHADING_TF2D)
        return "tf2d";
    return NULL;
}

static bool scene_is_splat(const target_scene *s)
{
    return s->method == QVR_METHOD_SPLAT || s->method == QVR_METHOD_HSPLAT;
}

static void scene_setup(const target_scene *s, qvr_render_config *cfg, qvr_camera *cam)
{
    *cfg = qvr_config_default(s->width, s->height);
    cfg->format = (qvr_pixel_format)s->format;
    cfg->method = (qvr_method)s->method;
    cfg->integration = (qvr_integration)s->integration;
    cfg->order = (qvr_order)s->order;
    cfg->dither = s->dither;
    cfg->strip_rows = s->strip_rows ? s->strip_rows : 8;
    if (cfg->strip_rows > s->height)
        cfg->strip_rows = s->height;
    if (s->step)
        cfg->step = s->step;
    if (scene_is_splat(s)) { /* the ray-casting scenes keep the splatting defaults */
        cfg->splat_kernel = (qvr_splat_kernel)s->kernel;
        cfg->splat_radius = s->splat_radius;
        cfg->splat_rows = s->splat_rows;
        cfg->lod_error = s->lod_error;
    }
    switch ((target_shading)s->shading) { /* scenes.h names each configuration */
    case SHADING_NONE:
        break;
    case SHADING_CENTRAL_FLY:
        cfg->shade = true;
        break;
    case SHADING_SOBEL_PRE:
        cfg->shade = true;
        cfg->gradient = QVR_GRADIENT_SOBEL;
        cfg->normals = QVR_NORMALS_PRECOMPUTED;
        cfg->light_count = 2;
        cfg->lights[1].azimuth_deg = 45 * 65536;
        cfg->lights[1].elevation_deg = 30 * 65536;
        cfg->lights[1].world = false;
        break;
    case SHADING_SCATTER:
        cfg->scatter = true;
        cfg->albedo = 49152; /* 0.75 */
        cfg->light_grid_log2 = 2;
        cfg->lights[0].azimuth_deg = 60 * 65536;
        cfg->lights[0].elevation_deg = 40 * 65536;
        cfg->lights[0].world = true;
        break;
    case SHADING_TF2D:
        cfg->tf2d = true;
        cfg->shade = true;
        cfg->ambient = 13107;  /* 0.2 */
        cfg->diffuse = 45875;  /* 0.7 */
        cfg->specular = 32768; /* 0.5 */
        cfg->shininess = 24 * 65536;
        break;
    }
    cfg->background[0] = 4096; /* a dark blue-grey, so background handling is covered too */
    cfg->background[1] = 8192;
    cfg->background[2] = 16384;
    *cam = qvr_camera_default();
    cam->projection = (qvr_projection)s->projection;
    cam->azimuth_deg = (qvr_q16)(s->azimuth_deg * 65536);
    cam->elevation_deg = (qvr_q16)(s->elevation_deg * 65536);
}

typedef struct {
    qvr_context *ctx;
    void *mem;
    size_t mem_size;
} work_area;

static bool work_layout(work_area *w)
{
    size_t size;
    unsigned char *base = port_work_memory(&size);
    size_t ctx_size = (qvr_context_size() + 15u) & ~(size_t)15u;
    if (!base || size < ctx_size)
        return false;
    w->ctx = (qvr_context *)(void *)base;
    w->mem = base + ctx_size;
    w->mem_size = size - ctx_size;
    return true;
}

/* A board whose whole RAM (PORT_RAM_BYTES, mk/ports.mk) is smaller than a 2D TF's table never
 * renders a 2D-TF scene: the nomem check skips it before any call. Leaving the calls out there
 * lets --gc-sections drop qvr_set_tf2d and the table builder (about 1.1 KB on the micro:bit,
 * whose 256 KiB of flash also hold the brain64 volume); the frames are the same. */
#if defined(PORT_RAM_BYTES) && PORT_RAM_BYTES < TARGET_TF2D_TABLE_BYTES
#define TARGET_TF2D_NEVER_FITS 1
#else
#define TARGET_TF2D_NEVER_FITS 0
#endif

/* Working memory a scene needs beyond qvr_mem_required(): a 2D-TF scene's table, kept at the
 * end of the work area (16-byte multiple, so the core's part stays aligned). */
static size_t scene_extra_bytes(const target_scene *s)
{
    return s->shading == SHADING_TF2D ? (target_scene_tf2d_bytes() + 15u) & ~(size_t)15u : 0;
}

/* qvr_init and the scene's TF (the 1D family, or the 2D TF built at the end of the work area),
 * then for scattering the light grid (qvr_light_volume, for this camera). *stage names the call
 * that failed. The caller checked that need + scene_extra_bytes() fits. */
static qvr_status scene_prepare(const target_scene *s, const qvr_render_config *cfg, const qvr_camera *cam,
                                const work_area *w, const char **stage)
{
    const qvr_volume *vol = &test_volume;
    const size_t extra = scene_extra_bytes(s);
    qvr_status st;
    *stage = "qvr_init";
    if ((st = qvr_init(w->ctx, w->mem, w->mem_size - extra, vol, cfg)) != QVR_OK)
        return st;
    if (s->shading == SHADING_TF2D) {
        /* A build without 2D TFs refused the configuration in qvr_init (the expected refusal of
         * a disabled feature); it has no qvr_set_tf2d to call, so that the sizes of the feature
         * sets (make size) hold no 2D-TF code. */
#if QVR_ENABLE_TF2D
        if (TARGET_TF2D_NEVER_FITS)
            return QVR_ERR_MEM; /* unreachable: the board's RAM cannot hold the table */
        uint16_t *table = (uint16_t *)(void *)((unsigned char *)w->mem + (w->mem_size - extra));
        qvr_tf2d tf2d;
        target_scene_tf2d((target_tf)s->tf, vol->type, table, &tf2d);
        *stage = "qvr_set_tf2d";
        st = qvr_set_tf2d(w->ctx, &tf2d);
#else
        (void)extra;
        return QVR_ERR_PARAM;
#endif
    } else {
        qvr_tf_point tf[8];
        size_t tf_n = target_scene_tf((target_tf)s->tf, vol->type, tf);
        *stage = "qvr_set_tf";
        st = qvr_set_tf(w->ctx, tf, tf_n);
    }
#if QVR_ENABLE_SHADE /* without it qvr_init refused a scattering configuration */
    if (st == QVR_OK && cfg->scatter) {
        *stage = "qvr_light_volume";
        st = qvr_light_volume(w->ctx, cam, NULL);
    }
#else
    (void)cam;
#endif
    return st;
}

/* Renders one scene; returns 0 = ok, 1 = disabled as expected, 2 = error, 3 = too little RAM. */
static int run_scene(const target_scene *s, const work_area *w)
{
    const qvr_volume *vol = &test_volume;
    qvr_render_config cfg;
    qvr_camera cam;
    scene_setup(s, &cfg, &cam);
    uint32_t bpp = qvr_pixel_bytes((qvr_pixel_format)s->format);
    put("scene ");
    put(s->name);
    put(" ");
    put_u64(s->width);
    put(" ");
    put_u64(s->height);
    put(" ");
    put_u64(bpp);
    const char *feature = disabled_feature(s, vol);

    size_t need = qvr_mem_required(vol, &cfg);
    qvr_status st = QVR_OK;
    const char *stage = "";
    if (need == 0) {
        st = QVR_ERR_PARAM;
        stage = "qvr_mem_required returned 0";
    } else if (need + scene_extra_bytes(s) > w->mem_size) {
        /* Not an error of the core: the board is too small for this scene (run.sh reports it
         * as skipped, naming both sizes). */
        put(" nomem ");
        put_u64(need + scene_extra_bytes(s));
        put(" ");
        put_u64(w->mem_size);
        put("\n");
        return 3;
    } else {
        st = scene_prepare(s, &cfg, &cam, w, &stage);
    }
    frame_state fs = {FNV_OFFSET, s->width * bpp, bpp == 2 || bpp == 8, true, false, 0, false};
    qvr_stats stats = {0};
    bool opened = false;
    if (st == QVR_OK && !feature) {
        opened = port_frame_begin(s->name, s->width, s->height, bpp);
        if (!opened) {
            put(" error cannot open the frame output\n");
            return 2;
        }
    }
    if (st == QVR_OK) {
        fs.forward = opened;
        st = qvr_render(w->ctx, &cam, sink, &fs, &stats);
        stage = "qvr_render";
    }
    bool closed = opened ? port_frame_end() : true;
    if (feature) {
        put(" disabled ");
        put(feature);
        put(" ");
        put(qvr_status_str(st));
        bool expected = st == QVR_ERR_PARAM || (st == QVR_ERR_VOXEL_TYPE && vol->type == QVR_VOXEL_U16);
        put(expected ? "\n" : " (expected QVR_ERR_PARAM)\n");
        return expected ? 1 : 2;
    }
    if (st != QVR_OK) {
        put(" error ");
        put(stage);
        put(": ");
        put(qvr_status_str(st));
        put("\n");
        return 2;
    }
    if (fs.order_error || fs.next_row != s->height) {
        put(" error strips out of order or incomplete\n");
        return 2;
    }
    if (fs.port_error || !closed) {
        put(" error frame output failed\n");
        return 2;
    }
    put(" ok hash=");
    put_hex64(fs.hash);
    put(" samples=");
    put_u64(stats.samples);
    put(" rays=");
    put_u64(stats.rays_cast);
    put(" mem=");
    put_u64(need);
    put(" strip=");
    put_u64(cfg.strip_rows);
    if (scene_is_splat(s)) {
        put(" band=");
        put_u64(cfg.splat_rows && cfg.splat_rows < s->height ? cfg.splat_rows : s->height);
        put(" splats=");
        put_u64(stats.splats);
    }
    if (s->shading != SHADING_NONE) {
        put(" gradients=");
        put_u64(stats.gradients);
    }
    put("\n");
    return 0;
}

/* qvr_mem_required() of the splatting methods for typical displays (RGB565 160x120 and 320x240):
 * the whole frame in one band, bands of 8 rows and of one row, flat and hierarchical, next to the
 * ray caster's one strip of 8 rows; "mem ..." lines for make size (tests/targets/size.sh). 0 means
 * the method is compiled out. */
static void print_splat_mem(void)
{
    static const uint32_t sizes[2][2] = {{160, 120}, {320, 240}};
    static const uint32_t bands[3] = {0, 8, 1};
    for (int z = 0; z < 2; z++) {
        for (int m = 0; m < 3; m++) {
            for (int b = 0; b < (m == 0 ? 1 : 3); b++) {
                qvr_render_config cfg = qvr_config_default(sizes[z][0], sizes[z][1]);
                cfg.format = QVR_PIXEL_RGB565;
                cfg.strip_rows = 8;
                const char *what = "raycast";
                if (m > 0) {
                    cfg.method = m == 1 ? QVR_METHOD_SPLAT : QVR_METHOD_HSPLAT;
                    what = m == 1 ? "splat" : "hsplat";
                    cfg.splat_rows = bands[b];
                    if (cfg.splat_rows && cfg.splat_rows < cfg.strip_rows)
                        cfg.strip_rows = cfg.splat_rows;
                }
                put("mem ");
                put(what);
                put(" ");
                put_u64(sizes[z][0]);
                put("x");
                put_u64(sizes[z][1]);
                put(" rgb565 band=");
                put_u64(m == 0 ? 0 : cfg.splat_rows ? cfg.splat_rows : sizes[z][1]);
                put(" strip=");
                put_u64(cfg.strip_rows);
                put(" bytes=");
                put_u64(qvr_mem_required(&test_volume, &cfg));
                put("\n");
            }
        }
    }
}

/* qvr_mem_required() of shading for the same displays (RGB565 160x120 and 320x240, strips of 8
 * rows): shading with normals on the fly (central, one light), precomputed normals
 * (QVR_NORMAL_BYTES per voxel), a 2D TF (the core's tables per node; the caller's table, which
 * may be const flash, is not counted) and single scattering with one and two lights (the light
 * grid, every 2 voxels by default and every 4); "mem shade-fly ..." lines for make size, band=0.
 * 0 means the feature is compiled out. */
static void print_shade_mem(void)
{
    static const uint32_t sizes[2][2] = {{160, 120}, {320, 240}};
    static const char *const what[6] = {"shade-fly", "shade-pre", "tf2d", "scatter", "scatter-2lights", "scatter-grid4"};
    for (int z = 0; z < 2; z++) {
        for (int m = 0; m < 6; m++) {
            qvr_render_config cfg = qvr_config_default(sizes[z][0], sizes[z][1]);
            cfg.format = QVR_PIXEL_RGB565;
            cfg.strip_rows = 8;
            cfg.shade = m <= 1;
            cfg.normals = m == 1 ? QVR_NORMALS_PRECOMPUTED : QVR_NORMALS_ON_THE_FLY;
            cfg.tf2d = m == 2;
            cfg.scatter = m >= 3;
            cfg.light_count = m == 4 ? 2u : 1u;
            if (m == 5)
                cfg.light_grid_log2 = 2;
            put("mem ");
            put(what[m]);
            put(" ");
            put_u64(sizes[z][0]);
            put("x");
            put_u64(sizes[z][1]);
            put(" rgb565 band=0 strip=8 bytes=");
            put_u64(qvr_mem_required(&test_volume, &cfg));
            put("\n");
        }
    }
}

/* "bench SCENE REPEAT" */
static int run_bench(const char *args, const work_area *w)
{
    char name[64];
    const char *p = args + 6;
    size_t n = 0;
    while (*p && *p != ' ' && n + 1 < sizeof name)
        name[n++] = *p++;
    name[n] = '\0';
    uint32_t repeat = 0;
    while (*p == ' ')
        p++;
    while (*p >= '0' && *p <= '9')
        repeat = repeat * 10u + (uint32_t)(*p++ - '0');
    const target_scene *s = NULL;
    for (size_t i = 0; i < target_scene_count; i++)
        if (str_eq(target_scenes[i].name, name))
            s = &target_scenes[i];
    if (!s || !str_eq(s->volume, test_volume_name) || repeat == 0 || repeat > 100) {
        put("bench: usage: bench SCENE REPEAT (SCENE of this image's volume, REPEAT 1..100)\n");
        return 2;
    }
    qvr_render_config cfg;
    qvr_camera cam;
    scene_setup(s, &cfg, &cam);
    size_t need = qvr_mem_required(&test_volume, &cfg) + scene_extra_bytes(s);
    if (need > w->mem_size) {
        put("bench ");
        put(name);
        put(" nomem ");
        put_u64(need);
        put(" ");
        put_u64(w->mem_size);
        put("\n");
        return 0;
    }
    const char *stage = "";
    qvr_status st = scene_prepare(s, &cfg, &cam, w, &stage);
    qvr_stats stats = {0};
    for (uint32_t r = 0; r < repeat && st == QVR_OK; r++) {
        frame_state fs = {FNV_OFFSET, 0, false, false, false, 0, false};
        qvr_stats frame_stats = {0}; /* the statistics of the last frame are printed */
        st = qvr_render(w->ctx, &cam, sink, &fs, &frame_stats);
        stats = frame_stats;
    }
    if (st != QVR_OK) {
        put("bench: ");
        put(qvr_status_str(st));
        put("\n");
        return 1;
    }
    put("bench ");
    put(name);
    put(" repeat=");
    put_u64(repeat);
    put(" samples=");
    put_u64(stats.samples);
    put(" rays=");
    put_u64(stats.rays_cast);
    put(" cells=");
    put_u64(stats.cells_visited);
    put("\n");
    return 0;
}

int app_main(void)
{
    static const uint16_t probe = 1;
    work_area w;
    if (!work_layout(&w)) {
        put("image error: no working memory\n");
        return 3;
    }
    char args[128];
    if (port_args(args, sizeof args) >= 6 && args[0] == 'b' && args[1] == 'e' && args[2] == 'n' &&
        args[3] == 'c' && args[4] == 'h' && args[5] == ' ')
        return run_bench(args, &w);

    put("image volume=");
    put(test_volume_name);
    put(" target=" QVR_TARGET_NAME " endian=");
    put(*(const unsigned char *)&probe ? "little" : "big");
    put(" bits=");
    put_u64(sizeof(void *) * 8u);
    put(" work=");
    put_u64(w.mem_size);
    put(" ctx=");
    put_u64(qvr_context_size());
    put("\n");
    uint32_t ok = 0, disabled = 0, errors = 0, nomem = 0;
    for (size_t i = 0; i < target_scene_count; i++) {
        if (!str_eq(target_scenes[i].volume, test_volume_name))
            continue;
        int r = run_scene(&target_scenes[i], &w);
        if (r == 0)
            ok++;
        else if (r == 1)
            disabled++;
        else if (r == 3)
            nomem++;
        else
            errors++;
    }
    print_splat_mem();
    print_shade_mem();
    put("done ok=");
    put_u64(ok);
    put(" disabled=");
    put_u64(disabled);
    put(" nomem=");
    put_u64(nomem);
    put(" errors=");
    put_u64(errors);
    put("\n");
    return errors ? 1 : 0;
}
