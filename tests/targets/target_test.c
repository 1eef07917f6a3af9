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
 *                                  [gradients=N] [direct=HEX16]
 *                                  [vbuffer_band=ROWS cells=N pixel_tests=N fallback=N raycast=HEX16]
 *   scene NAME W H BPP disabled FEATURE STATUS   (a feature compiled out; the expected refusal)
 *   scene NAME W H BPP nomem NEED HAVE            (the board's RAM is too small for the scene)
 *   scene NAME W H BPP error WHAT                 (any failure: this scene fails on this target)
 *   mem METHOD WxH FORMAT band=ROWS strip=ROWS bytes=BYTES   (qvr_mem_required of the splatting
 *                                   methods, of shading, of Sabella's quantities and of the
 *                                   V-buffer for typical displays, after the scenes; make size)
 *   stack peak=BYTES limit=BYTES   (the deepest stack use of the run, where the port measures it:
 *                                   port_stack_peak; a peak at the limit is an error)
 *   done ok=N disabled=N nomem=N errors=N
 * band= is the splatting band height (rows per object-order pass; the frame's height for
 * splat_rows 0), given only for the splatting methods; gradients= (qvr_stats.gradients) only for
 * the shaded scenes. mem= is qvr_mem_required(); a 2D-TF scene's NEED in a nomem line adds its
 * table (target_scene_tf2d_bytes), and a re-mapped Sabella scene's its buffers (a strip of pixels,
 * and for SABELLA_MDI_REMAP_FRAME the frame's records), which live at the end of the same working
 * memory; a re-mapped scene's mem= is that of the records' render, and direct= the hash of the
 * same frame rendered with the mapping (it must equal hash=, or the line says error). A V-buffer
 * scene's frame is rendered a second time by the cell-scheme ray caster (its twin, twin_config:
 * method QVR_METHOD_EMISSION_ABSORPTION, the same other settings): raycast= is that frame's hash,
 * which must equal hash= (the V-buffer's defining property), or the line says error; its mem= is
 * the V-buffer's, a nomem NEED the larger of the two; vbuffer_band= is cfg.vbuffer_rows (the
 * frame's height for 0), cells=, pixel_tests= and fallback= the V-buffer's qvr_stats
 * (cells_visited, pixel_tests, fallback_rays).
 * The hash is FNV-1a 64 of the pixels with 16-bit channels taken little-endian (and a Sabella
 * record's fields, qvr_sabella_q: four 16-bit, two 32-bit, each little-endian), so it is the same
 * on big- and little-endian targets; the frame files hold the native bytes, as the core wrote them.
 *
 * With the argument string "bench SCENE REPEAT" it instead renders SCENE REPEAT times into a sink
 * that drops the strips and prints "bench SCENE repeat=R samples=N rays=N cells=N" (or
 * "bench SCENE nomem NEED HAVE" when the board's RAM is too small for it); the
 * instruction count of REPEAT=2 minus that of REPEAT=1 is the cost of one frame (bench.sh). A
 * SABELLA_MDI_REMAP_FRAME scene renders its records once and re-maps them REPEAT times, so there
 * the difference is one qvr_sabella_remap of the whole frame, which takes no sample: its line says
 * samples=0 rays=0 cells=0 pixels=W*H (bench.sh then reports instructions per frame and per pixel).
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

/* Keeps a helper's locals (a configuration of its own) out of the frame of its caller, which is on
 * the stack under every render: the micro:bit's deepest scene leaves about 200 of its 4 KiB. */
#if defined(__GNUC__)
#define TARGET_NOINLINE __attribute__((noinline))
#else
#define TARGET_NOINLINE
#endif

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

/* How the sink hashes a pixel's bytes: one by one, as 16-bit channels, or as Sabella records. */
typedef enum { HASH_BYTES = 0, HASH_WORDS16 = 1, HASH_SABELLA_Q = 2 } hash_layout;

typedef struct {
    uint64_t hash;
    uint32_t row_bytes;
    uint8_t layout;  /* hash_layout: 16-bit channels and record fields are hashed little-endian */
    bool forward;    /* hand strips to the port (false in bench mode) */
    bool port_error;
    uint32_t next_row;
    bool order_error;
} frame_state;

#define FNV_OFFSET 0xcbf29ce484222325ull
#define FNV_PRIME 0x100000001b3ull

/* FNV-1a over the low `bytes` bytes of v, least significant first (little-endian order). */
static uint64_t hash_le(uint64_t hash, uint32_t v, unsigned bytes)
{
    for (unsigned i = 0; i < bytes; i++, v >>= 8)
        hash = (hash ^ (v & 0xFFu)) * FNV_PRIME;
    return hash;
}

static hash_layout layout_of(uint32_t format)
{
    if (format == QVR_PIXEL_SABELLA_Q)
        return HASH_SABELLA_Q;
    return format == QVR_PIXEL_RGB565 || format == QVR_PIXEL_RGBA16 ? HASH_WORDS16 : HASH_BYTES;
}

static bool sink(void *user, uint32_t y0, uint32_t rows, const void *pixels, size_t stride_bytes)
{
    frame_state *fs = user;
    if (y0 != fs->next_row)
        fs->order_error = true; /* strips must arrive top first, without gaps */
    fs->next_row = y0 + rows;
    const unsigned char *p = pixels; /* row_bytes is 0 in bench mode: nothing hashed */
    for (uint32_t r = 0; r < rows; r++) {
        const unsigned char *row = p + (size_t)r * stride_bytes;
        if (fs->layout == HASH_SABELLA_Q) { /* the core's rows of records are aligned for them */
            const qvr_sabella_q *q = (const qvr_sabella_q *)(const void *)row;
            for (uint32_t i = 0; i < fs->row_bytes / (uint32_t)sizeof *q; i++) {
                fs->hash = hash_le(fs->hash, q[i].m, 2);
                fs->hash = hash_le(fs->hash, q[i].d, 2);
                fs->hash = hash_le(fs->hash, q[i].c, 2);
                fs->hash = hash_le(fs->hash, q[i].flags, 2);
                fs->hash = hash_le(fs->hash, q[i].s, 4);
                fs->hash = hash_le(fs->hash, q[i].a, 4);
            }
        } else if (fs->layout == HASH_WORDS16) {
            const uint16_t *w = (const uint16_t *)(const void *)row;
            for (uint32_t i = 0; i < fs->row_bytes / 2; i++)
                fs->hash = hash_le(fs->hash, w[i], 2);
        } else {
            for (uint32_t i = 0; i < fs->row_bytes; i++)
                fs->hash = (fs->hash ^ row[i]) * FNV_PRIME;
        }
    }
    if (!fs->forward)
        return true;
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
    if (!QVR_ENABLE_VBUFFER && s->method == QVR_METHOD_VBUFFER)
        return "vbuffer";
    if (!QVR_ENABLE_MIP && s->method == QVR_METHOD_MIP)
        return "mip";
    if (!QVR_ENABLE_SABELLA && s->method == QVR_METHOD_SABELLA)
        return "sabella";
    if (!QVR_ENABLE_SABELLA_MAP && s->sabella != SABELLA_NONE)
        return "sabella-map";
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

static bool scene_is_vbuffer(const target_scene *s)
{
    return s->method == QVR_METHOD_VBUFFER;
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
        cfg->splat_rows = s->band_rows;
        cfg->lod_error = s->lod_error;
    }
    if (scene_is_vbuffer(s)) /* the other methods must keep 0 */
        cfg->vbuffer_rows = s->band_rows;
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
    switch ((target_sabella)s->sabella) { /* scenes.h names each configuration */
    case SABELLA_NONE:
    case SABELLA_RECORDS: /* the format alone asks for the records */
        break;
    case SABELLA_MDI:
    case SABELLA_MDI_REMAP_FRAME:
        cfg->sabella_map = QVR_SABELLA_MAP_MDI;
        break;
    case SABELLA_MCI_CURVES:
    case SABELLA_MCI_REMAP_STRIP:
        cfg->sabella_map = QVR_SABELLA_MAP_MCI;
        cfg->sabella_mapping = &target_sabella_curves;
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
    size_t core_size; /* the part qvr_init gets, from mem on; a scene's own buffers lie behind it */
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
    w->core_size = w->mem_size;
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

static size_t round16(size_t n)
{
    return (n + 15u) & ~(size_t)15u;
}

static bool scene_is_remap(const target_scene *s)
{
    return s->sabella == SABELLA_MCI_REMAP_STRIP || s->sabella == SABELLA_MDI_REMAP_FRAME;
}

/* A scene whose frame must equal another render's byte for byte, checked on the board itself (its
 * twin, twin_config): a re-mapped Sabella scene (the direct mapped render) and a V-buffer scene
 * (the cell-scheme ray caster). */
static bool scene_has_twin(const target_scene *s)
{
    return scene_is_remap(s) || scene_is_vbuffer(s);
}

/* The twin's configuration: a re-mapped scene's own (mapped while rendering), a V-buffer scene's
 * as the cell-scheme ray caster (same integration, order, format, camera, early termination and
 * leaping; no bands, which only the V-buffer has). */
static qvr_render_config twin_config(const target_scene *s, const qvr_render_config *cfg)
{
    qvr_render_config t = *cfg;
    if (scene_is_vbuffer(s)) {
        t.method = QVR_METHOD_EMISSION_ABSORPTION;
        t.vbuffer_rows = 0;
    }
    return t;
}

/* A re-mapped Sabella scene renders its records: the scene's configuration in the
 * QVR_PIXEL_SABELLA_Q format, without a map (qvr_sabella_remap applies it afterwards). */
static qvr_render_config records_config(const qvr_render_config *cfg)
{
    qvr_render_config r = *cfg;
    r.format = QVR_PIXEL_SABELLA_Q;
    r.sabella_map = QVR_SABELLA_MAP_NONE;
    r.sabella_mapping = NULL;
    r.dither = false;
    return r;
}

/* The configuration qvr_init gets for the scene (the records' one for a re-mapped scene). */
static qvr_render_config render_config(const target_scene *s, const qvr_render_config *cfg)
{
    return scene_is_remap(s) ? records_config(cfg) : *cfg;
}

/* Working memory a scene needs beyond qvr_mem_required(), kept behind the core's part (scene_work;
 * each part a 16-byte multiple, so everything stays aligned): a 2D-TF scene's table; a re-mapped
 * scene's strip of output pixels and behind it, for SABELLA_MCI_REMAP_STRIP, the worker memory of
 * qvr_render_rows (a strip of records, qvr_worker_mem_required), for SABELLA_MDI_REMAP_FRAME the
 * frame's records (16 bytes per pixel). */
static size_t remap_pixel_bytes(const target_scene *s, const qvr_render_config *cfg)
{
    return round16((size_t)s->width * qvr_pixel_bytes((qvr_pixel_format)s->format) * cfg->strip_rows);
}
static size_t remap_records_bytes(const target_scene *s, const qvr_render_config *cfg)
{
    if (s->sabella == SABELLA_MDI_REMAP_FRAME)
        return round16((size_t)s->width * s->height * sizeof(qvr_sabella_q));
#if QVR_ENABLE_SABELLA_MAP
    const qvr_render_config r = records_config(cfg);
    return s->sabella == SABELLA_MCI_REMAP_STRIP ? round16(qvr_worker_mem_required(&r)) : 0;
#else
    /* The core refuses every re-mapped scene; not calling qvr_worker_mem_required keeps it out of
     * the images of the feature sets that do not otherwise use it (make size measures them). */
    (void)cfg;
    return 0;
#endif
}
static size_t scene_extra_bytes(const target_scene *s, const qvr_render_config *cfg)
{
    if (s->shading == SHADING_TF2D)
        return round16(target_scene_tf2d_bytes());
    if (scene_is_remap(s))
        return remap_pixel_bytes(s, cfg) + remap_records_bytes(s, cfg);
    return 0;
}

/* qvr_mem_required() of the configuration qvr_init gets; with_twin, for a scene with a twin the
 * larger of its render and the twin's (target_test.c renders both to compare them): a re-mapped
 * scene's records' render and direct mapped render, a V-buffer scene's and the ray caster's. */
static size_t scene_mem_required(const target_scene *s, const qvr_render_config *cfg, bool with_twin)
{
    const qvr_render_config r = render_config(s, cfg);
    size_t need = qvr_mem_required(&test_volume, &r);
    if (with_twin && scene_has_twin(s)) {
        const qvr_render_config t = twin_config(s, cfg);
        size_t twin = qvr_mem_required(&test_volume, &t);
        need = twin == 0 ? 0 : twin > need ? twin : need;
    }
    return need;
}

/* The work area for a scene whose qvr_mem_required() (the larger of its renders) is need: the
 * core gets the front, the scene's own buffers (scene_extra_bytes) lie behind. A 2D TF's table sits
 * at the very end; a re-mapped scene's buffers right behind the core's part, so that the RAM next
 * to the stack is the part left unused: the micro:bit's work area ends where its 2 KiB stack
 * begins, and the deepest renders run up to 2.2 KB past it (measured by painting the top of the
 * work area), which overwrote buffers kept at the end. Returns the bytes the scene needs in all
 * (the core's part rounded up to 16 bytes for a re-mapped scene). */
static size_t scene_work(const target_scene *s, const qvr_render_config *cfg, size_t need, const work_area *w,
                         work_area *out)
{
    const size_t extra = scene_extra_bytes(s, cfg);
    *out = *w;
    if (scene_is_remap(s)) {
        out->core_size = round16(need);
        return out->core_size + extra;
    }
    out->core_size = w->mem_size >= extra ? w->mem_size - extra : 0;
    return need + extra;
}

/* qvr_init and the scene's TF (the 1D family, or the 2D TF built at the end of the work area),
 * then for scattering the light grid (qvr_light_volume, for this camera). *stage names the call
 * that failed. The caller checked that need + scene_extra_bytes() fits and set w->core_size
 * (scene_work). cfg is the one qvr_init gets (render_config() for a re-mapped scene's records). */
static qvr_status scene_prepare(const target_scene *s, const qvr_render_config *cfg, const qvr_camera *cam,
                                const work_area *w, const char **stage)
{
    const qvr_volume *vol = &test_volume;
    qvr_status st;
    *stage = "qvr_init";
    if ((st = qvr_init(w->ctx, w->mem, w->core_size, vol, cfg)) != QVR_OK)
        return st;
    if (s->shading == SHADING_TF2D) {
        /* A build without 2D TFs refused the configuration in qvr_init (the expected refusal of
         * a disabled feature); it has no qvr_set_tf2d to call, so that the sizes of the feature
         * sets (make size) hold no 2D-TF code. */
#if QVR_ENABLE_TF2D
        if (TARGET_TF2D_NEVER_FITS)
            return QVR_ERR_MEM; /* unreachable: the board's RAM cannot hold the table */
        uint16_t *table = (uint16_t *)(void *)((unsigned char *)w->mem + w->core_size);
        qvr_tf2d tf2d;
        target_scene_tf2d((target_tf)s->tf, vol->type, table, &tf2d);
        *stage = "qvr_set_tf2d";
        st = qvr_set_tf2d(w->ctx, &tf2d);
#else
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

#if QVR_ENABLE_SABELLA_MAP
/* A re-mapped Sabella scene's buffers behind the core's part (scene_work, scene_extra_bytes): a strip of
 * the scene's pixels, then the records (qvr_render_rows' worker memory, or the whole frame). */
typedef struct {
    const qvr_render_config *map_cfg; /* the scene's configuration: format, map, mapping */
    unsigned char *pixels;
    size_t pixel_stride;
    unsigned char *records;
    size_t records_size;
} remap_buffers;

static remap_buffers remap_layout(const target_scene *s, const qvr_render_config *cfg, const work_area *w)
{
    const size_t pixel_bytes = remap_pixel_bytes(s, cfg);
    unsigned char *tail = (unsigned char *)w->mem + w->core_size;
    remap_buffers b = {cfg, tail, (size_t)s->width * qvr_pixel_bytes(cfg->format), tail + pixel_bytes,
                       remap_records_bytes(s, cfg)};
    return b;
}

/* The sink of a records' render: SABELLA_MCI_REMAP_STRIP notes where qvr_render_rows left the
 * strip (in the worker memory, which stays the caller's after the call); SABELLA_MDI_REMAP_FRAME
 * copies the rows into the frame of records. The re-map itself runs after the render call
 * returns, so that qvr_sabella_remap's frame (656 bytes on the M0 at -Os) is not stacked on the
 * ray caster's: a board's deepest stack stays that of a plain render. */
typedef struct {
    qvr_sabella_q *frame; /* the whole frame's records, or NULL */
    uint32_t width;
    const void *strip;    /* the last strip's records and row stride */
    size_t strip_stride;
} records_keeper;

static bool records_sink(void *user, uint32_t y0, uint32_t rows, const void *records, size_t stride)
{
    records_keeper *k = user;
    k->strip = records;
    k->strip_stride = stride;
    if (k->frame) {
        const unsigned char *src = records;
        for (uint32_t r = 0; r < rows; r++) {
            const qvr_sabella_q *q = (const qvr_sabella_q *)(const void *)(src + (size_t)r * stride);
            qvr_sabella_q *d = k->frame + (size_t)(y0 + r) * k->width;
            for (uint32_t x = 0; x < k->width; x++)
                d[x] = q[x];
        }
    }
    return true;
}

static void stats_add(qvr_stats *sum, const qvr_stats *part)
{
    sum->samples += part->samples;
    sum->rays_cast += part->rays_cast;
    sum->cells_visited += part->cells_visited;
}

/* Re-maps rows [y0, y0 + rows) of records into the pixel strip and hands it to the frame sink. */
static qvr_status remap_strip(const remap_buffers *b, const void *records, size_t stride, uint32_t y0, uint32_t rows,
                              frame_state *fs)
{
    qvr_status st = qvr_sabella_remap(b->map_cfg, records, stride, y0, rows, b->pixels, b->pixel_stride);
    if (st == QVR_OK)
        (void)sink(fs, y0, rows, b->pixels, b->pixel_stride);
    return st;
}

/* Re-maps the kept frame of records strip by strip (the scene's strip height): a re-colouring
 * that casts no ray. */
static qvr_status remap_frame(const remap_buffers *b, frame_state *fs)
{
    const qvr_render_config *c = b->map_cfg;
    const qvr_sabella_q *frame = (const qvr_sabella_q *)(const void *)b->records;
    qvr_status st = QVR_OK;
    for (uint32_t y = 0; y < c->height && st == QVR_OK; y += c->strip_rows) {
        const uint32_t rows = c->height - y < c->strip_rows ? c->height - y : c->strip_rows;
        st = remap_strip(b, frame + (size_t)y * c->width, c->width * sizeof(qvr_sabella_q), y, rows, fs);
    }
    return st;
}

/* SABELLA_MDI_REMAP_FRAME: the records of the whole frame into the buffer behind the pixels. */
static qvr_status render_records_frame(const target_scene *s, const remap_buffers *b, const qvr_camera *cam,
                                       const work_area *w, qvr_stats *stats)
{
    records_keeper k = {(qvr_sabella_q *)(void *)b->records, s->width, NULL, 0};
    return qvr_render(w->ctx, cam, records_sink, &k, stats);
}
#endif

/* Renders the scene's frame into fs on a context prepared with render_config(): directly, or for
 * a re-mapped scene as records re-mapped strip by strip (one qvr_render_rows call per strip into
 * the worker memory, then qvr_sabella_remap) or kept as a frame and then re-mapped. *stage names
 * the call that failed. A build without QVR_ENABLE_SABELLA_MAP never gets here with a re-mapped
 * scene (qvr_init refused its records' format) and has no qvr_sabella_remap to call. */
static qvr_status render_frame(const target_scene *s, const qvr_render_config *cfg, const qvr_camera *cam,
                               const work_area *w, frame_state *fs, qvr_stats *stats, const char **stage)
{
    *stage = "qvr_render";
    if (!scene_is_remap(s))
        return qvr_render(w->ctx, cam, sink, fs, stats);
#if QVR_ENABLE_SABELLA_MAP
    const remap_buffers b = remap_layout(s, cfg, w);
    qvr_status st = QVR_OK;
    if (s->sabella == SABELLA_MDI_REMAP_FRAME) {
        st = render_records_frame(s, &b, cam, w, stats);
        if (st == QVR_OK) {
            *stage = "qvr_sabella_remap";
            st = remap_frame(&b, fs);
        }
        return st;
    }
    for (uint32_t y = 0; y < s->height && st == QVR_OK; y += cfg->strip_rows) {
        const uint32_t rows = s->height - y < cfg->strip_rows ? s->height - y : cfg->strip_rows;
        records_keeper k = {NULL, s->width, NULL, 0};
        qvr_stats part = {0};
        *stage = "qvr_render_rows";
        st = qvr_render_rows(w->ctx, cam, y, y + rows, b.records, b.records_size, records_sink, &k, &part);
        stats_add(stats, &part);
        if (st == QVR_OK) {
            *stage = "qvr_sabella_remap";
            st = remap_strip(&b, k.strip, k.strip_stride, y, rows, fs);
        }
    }
    return st;
#else
    (void)cfg;
    (void)cam;
    (void)w;
    (void)fs;
    (void)stats;
    return QVR_ERR_PARAM;
#endif
}

/* A scene with a twin must give the twin's frame byte for byte (a re-mapped scene the direct
 * mapped render's, a V-buffer scene the cell-scheme ray caster's): the twin's hash (its frame is
 * not handed to the port), on a context prepared with twin_config(). */
TARGET_NOINLINE static qvr_status twin_hash(const target_scene *s, const qvr_render_config *cfg,
                                            const qvr_camera *cam, const work_area *w, uint64_t *hash,
                                            const char **stage)
{
    const qvr_render_config t = twin_config(s, cfg);
    qvr_status st = scene_prepare(s, &t, cam, w, stage);
    if (st != QVR_OK)
        return st;
    frame_state fs = {FNV_OFFSET, s->width * qvr_pixel_bytes(t.format), (uint8_t)layout_of(t.format), false,
                      false, 0, false};
    qvr_stats stats = {0};
    *stage = scene_is_vbuffer(s) ? "qvr_render (the cell-scheme ray caster)" : "qvr_render (direct)";
    st = qvr_render(w->ctx, cam, sink, &fs, &stats);
    *hash = fs.hash;
    return st;
}

/* Renders one scene; returns 0 = ok, 1 = disabled as expected, 2 = error, 3 = too little RAM. */
static int run_scene(const target_scene *s, const work_area *w)
{
    const qvr_volume *vol = &test_volume;
    qvr_render_config cfg;
    qvr_camera cam;
    scene_setup(s, &cfg, &cam);
    /* A core without QVR_ENABLE_SABELLA_MAP may not know the records' format: its size is the
     * record's, so that the line and the refusal below read the same in every build. */
    uint32_t bpp = s->format == QVR_PIXEL_SABELLA_Q ? (uint32_t)sizeof(qvr_sabella_q)
                                                    : qvr_pixel_bytes((qvr_pixel_format)s->format);
    const qvr_render_config rcfg = render_config(s, &cfg);
    put("scene ");
    put(s->name);
    put(" ");
    put_u64(s->width);
    put(" ");
    put_u64(s->height);
    put(" ");
    put_u64(bpp);
    const char *feature = disabled_feature(s, vol);

    const size_t need = scene_mem_required(s, &cfg, false);
    const size_t need_all = scene_mem_required(s, &cfg, true); /* with the twin's render */
    qvr_status st = QVR_OK;
    const char *stage = "";
    uint64_t twin = 0;
    work_area ws = *w;
    size_t total = 0;
    if (need == 0 || need_all == 0) {
        st = QVR_ERR_PARAM;
        stage = "qvr_mem_required returned 0";
    } else if ((total = scene_work(s, &cfg, need_all, w, &ws)) > w->mem_size) {
        /* Not an error of the core: the board is too small for this scene (run.sh reports it
         * as skipped, naming both sizes). */
        put(" nomem ");
        put_u64(total);
        put(" ");
        put_u64(w->mem_size);
        put("\n");
        return 3;
    } else {
        /* A V-buffer scene of a left-out feature renders no twin (the ray caster may well be
         * built): the core refuses the scene itself below. A re-mapped scene's twin is refused
         * first, with the status the matrix expects (its records' format is unknown there). */
        if (scene_is_remap(s) || (scene_is_vbuffer(s) && !feature))
            st = twin_hash(s, &cfg, &cam, &ws, &twin, &stage);
        if (st == QVR_OK)
            st = scene_prepare(s, &rcfg, &cam, &ws, &stage);
    }
    frame_state fs = {FNV_OFFSET, s->width * bpp, (uint8_t)layout_of(s->format), true, false, 0, false};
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
        st = render_frame(s, &cfg, &cam, &ws, &fs, &stats, &stage);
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
    if (scene_has_twin(s) && fs.hash != twin) {
        put(scene_is_vbuffer(s) ? " error the V-buffer frame (hash " : " error the re-mapped frame (hash ");
        put_hex64(fs.hash);
        put(scene_is_vbuffer(s) ? ") differs from the cell-scheme ray caster's (hash "
                                : ") differs from the direct mapped render (hash ");
        put_hex64(twin);
        put(")\n");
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
    if (scene_is_remap(s)) {
        put(" direct=");
        put_hex64(twin);
    }
    if (scene_is_vbuffer(s)) {
        put(" vbuffer_band=");
        put_u64(cfg.vbuffer_rows ? cfg.vbuffer_rows : s->height);
        put(" cells=");
        put_u64(stats.cells_visited);
        put(" pixel_tests=");
        put_u64(stats.pixel_tests);
        put(" fallback=");
        put_u64(stats.fallback_rays);
        put(" raycast=");
        put_hex64(twin);
    }
    put("\n");
    return 0;
}

/* One "mem WHAT WxH FORMAT band=ROWS strip=ROWS bytes=BYTES" line: qvr_mem_required() of cfg
 * (make size). */
static void put_mem_line(const char *what, const qvr_render_config *cfg, const char *format, uint32_t band)
{
    put("mem ");
    put(what);
    put(" ");
    put_u64(cfg->width);
    put("x");
    put_u64(cfg->height);
    put(" ");
    put(format);
    put(" band=");
    put_u64(band);
    put(" strip=");
    put_u64(cfg->strip_rows);
    put(" bytes=");
    put_u64(qvr_mem_required(&test_volume, cfg));
    put("\n");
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
                put_mem_line(what, &cfg, "rgb565", m == 0 ? 0 : cfg.splat_rows ? cfg.splat_rows : sizes[z][1]);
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
            put_mem_line(what[m], &cfg, "rgb565", 0);
        }
    }
}

/* qvr_mem_required() of Sabella's quantities for the same displays (RGB565 160x120 and 320x240,
 * strips of 8 rows): the method's grey image, a mapped render (MDI: the core maps every strip as
 * it is cast) and a render of the records (QVR_PIXEL_SABELLA_Q: its strip buffer holds 16 bytes
 * per pixel); "mem sabella-* ..." lines for make size, band=0, which adds the whole frame of
 * records a re-map without re-casting needs (width x height x 16 bytes, the caller's). 0 means
 * the feature is compiled out. */
static void print_sabella_mem(void)
{
    static const uint32_t sizes[2][2] = {{160, 120}, {320, 240}};
    static const char *const what[3] = {"sabella-grey", "sabella-mdi", "sabella-q"};
    for (int z = 0; z < 2; z++) {
        for (int m = 0; m < 3; m++) {
            qvr_render_config cfg = qvr_config_default(sizes[z][0], sizes[z][1]);
            cfg.format = m == 2 ? QVR_PIXEL_SABELLA_Q : QVR_PIXEL_RGB565;
            cfg.method = QVR_METHOD_SABELLA;
            cfg.strip_rows = 8;
            cfg.sabella_map = m == 1 ? QVR_SABELLA_MAP_MDI : QVR_SABELLA_MAP_NONE;
            put_mem_line(what[m], &cfg, m == 2 ? "sabella_q" : "rgb565", 0);
        }
    }
}

/* qvr_mem_required() of the V-buffer for the same displays (RGB565 160x120 and 320x240, strips of
 * 8 rows): the cell-scheme ray caster (its tables and one strip), and the V-buffer with the whole
 * frame in one band, in bands of 8 rows and of one row (QVR_VBUFFER_PIXEL_BYTES per band pixel on
 * top); "mem cell ..." and "mem vbuffer ..." lines for make size, band= the rows per band. 0 means
 * the method is compiled out. */
static void print_vbuffer_mem(void)
{
    static const uint32_t sizes[2][2] = {{160, 120}, {320, 240}};
    static const uint32_t bands[3] = {0, 8, 1};
    for (int z = 0; z < 2; z++) {
        for (int b = -1; b < 3; b++) { /* -1: the ray caster */
            qvr_render_config cfg = qvr_config_default(sizes[z][0], sizes[z][1]);
            cfg.format = QVR_PIXEL_RGB565;
            cfg.strip_rows = 8;
            cfg.integration = QVR_INTEGRATE_CELL;
            if (b >= 0) {
                cfg.method = QVR_METHOD_VBUFFER;
                cfg.vbuffer_rows = bands[b];
            }
            put_mem_line(b < 0 ? "cell" : "vbuffer", &cfg, "rgb565",
                         b < 0 ? 0 : cfg.vbuffer_rows ? cfg.vbuffer_rows : sizes[z][1]);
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
    const char *feature = disabled_feature(s, &test_volume);
    if (feature) { /* left out of this build: nothing to count */
        put("bench ");
        put(name);
        put(" disabled ");
        put(feature);
        put("\n");
        return 0;
    }
    qvr_render_config cfg;
    qvr_camera cam;
    scene_setup(s, &cfg, &cam);
    const qvr_render_config rcfg = render_config(s, &cfg);
    work_area ws;
    size_t need = scene_work(s, &cfg, scene_mem_required(s, &cfg, false), w, &ws);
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
    qvr_status st = scene_prepare(s, &rcfg, &cam, &ws, &stage);
    qvr_stats stats = {0};
    if (s->sabella == SABELLA_MDI_REMAP_FRAME) {
        /* The records once, then REPEAT re-maps of them: two runs differ by one re-map. */
#if QVR_ENABLE_SABELLA_MAP
        const remap_buffers b = remap_layout(s, &cfg, &ws);
        if (st == QVR_OK)
            st = render_records_frame(s, &b, &cam, &ws, &stats);
        for (uint32_t r = 0; r < repeat && st == QVR_OK; r++) {
            frame_state fs = {FNV_OFFSET, 0, HASH_BYTES, false, false, 0, false};
            st = remap_frame(&b, &fs);
        }
        const qvr_stats none = {0}; /* what one re-map adds: no ray, no sample */
        stats = none;
#else
        st = QVR_ERR_PARAM; /* qvr_init refused the records' format already */
#endif
    } else {
        for (uint32_t r = 0; r < repeat && st == QVR_OK; r++) {
            frame_state fs = {FNV_OFFSET, 0, HASH_BYTES, false, false, 0, false};
            qvr_stats frame_stats = {0}; /* the statistics of the last frame are printed */
            st = render_frame(s, &cfg, &cam, &ws, &fs, &frame_stats, &stage);
            stats = frame_stats;
        }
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
    if (scene_is_vbuffer(s)) {
        put(" pixel_tests=");
        put_u64(stats.pixel_tests);
    }
    if (s->sabella == SABELLA_MDI_REMAP_FRAME) {
        put(" pixels=");
        put_u64((uint64_t)s->width * s->height);
    }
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
    print_sabella_mem();
    print_vbuffer_mem();
    /* A stack that reached its end may have run on into the working memory below it: every
     * frame after that is suspect, so the run fails (the board's __stack_size must grow). */
    size_t stack_limit = 0;
    const size_t stack_peak = port_stack_peak(&stack_limit);
    if (stack_limit) {
        put("stack peak=");
        put_u64(stack_peak);
        put(" limit=");
        put_u64(stack_limit);
        put("\n");
        if (stack_peak >= stack_limit) {
            put("error: the stack reached its end (a frame may have overwritten the working memory)\n");
            errors++;
        }
    }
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
