/*
 * qvr_context.c - configuration defaults, argument checks, working-memory layout, qvr_init.
 */
#include "qvr_internal.h"

qvr_render_config qvr_config_default(uint32_t width, uint32_t height)
{
    qvr_render_config c;
    c.width = width;
    c.height = height;
    c.strip_rows = height < 16 ? (height ? height : 1) : 16;
    c.format = QVR_PIXEL_RGB888;
    c.dither = false;
    c.background[0] = c.background[1] = c.background[2] = 0;
    c.method = QVR_METHOD_EMISSION_ABSORPTION;
    c.integration = QVR_INTEGRATE_UNIFORM;
    c.order = QVR_ORDER_FRONT_TO_BACK;
    c.step = QVR_Q16_ONE;
    c.unit_distance = 0;
    c.ert = QVR_ERT_DEFAULT;
    c.leap = true;
    c.sabella_gamma = QVR_Q16_ONE;
    c.sabella_tau = QVR_Q16_ONE;
    c.refine_tol = 0;
    c.refine_levels = 3;
#if QVR_ENABLE_SPLAT
    c.splat_kernel = QVR_KERNEL_GAUSS;
    c.splat_radius = 0;
    c.splat_rows = 0;
    c.lod_error = 0;
    c.lod_pixels = 0;
#endif
#if QVR_ENABLE_SABELLA
    c.sabella_exposure = 0;
#endif
#if QVR_ENABLE_VBUFFER
    c.vbuffer_rows = 0;
#endif
    c.shade = false;
    c.scatter = false;
    c.tf2d = false;
#if QVR_ENABLE_SABELLA
    c.sabella_map = QVR_SABELLA_MAP_NONE;
    c.sabella_mapping = NULL;
    c.sabella_stop_all = false;
#endif
#if QVR_ENABLE_SHADE
    c.gradient = QVR_GRADIENT_CENTRAL;
    c.normals = QVR_NORMALS_ON_THE_FLY;
    c.light_count = 1;
    for (uint32_t l = 0; l < QVR_MAX_LIGHTS; l++) {
        c.lights[l].azimuth_deg = 0;
        c.lights[l].elevation_deg = 0;
        c.lights[l].world = false;
    }
    c.ambient = 6554;              /* 0.1 */
    c.diffuse = 58982;             /* 0.9 */
    c.specular = 13107;            /* 0.2 */
    c.shininess = 10 * QVR_Q16_ONE;
    c.albedo = 58982;              /* 0.9 */
    c.light_grid_log2 = 0;
#endif
    return c;
}

qvr_camera qvr_camera_default(void)
{
    qvr_camera c;
    c.projection = QVR_ORTHOGRAPHIC;
    c.azimuth_deg = 0;
    c.elevation_deg = 0;
    c.distance_r = 0;
    c.fov_deg = 0;
    c.view_height_r = 0;
    return c;
}

uint32_t qvr_pixel_bytes(qvr_pixel_format f)
{
    switch (f) {
    case QVR_PIXEL_GRAY8: return 1;
    case QVR_PIXEL_RGB565: return 2;
    case QVR_PIXEL_RGB888: return 3;
    case QVR_PIXEL_RGBA16: return 8;
#if QVR_ENABLE_SABELLA
    case QVR_PIXEL_SABELLA_Q: return (uint32_t)sizeof(qvr_sabella_q);
#endif
    default: return 0;
    }
}

const char *qvr_status_str(qvr_status s)
{
    switch (s) {
    case QVR_OK: return "ok";
    case QVR_ERR_NULL: return "a required pointer is NULL";
    case QVR_ERR_DIMS: return "volume dimensions out of range";
    case QVR_ERR_SPACING: return "voxel spacing out of range";
    case QVR_ERR_VOXEL_TYPE: return "unknown voxel type";
    case QVR_ERR_IMAGE_SIZE: return "image size out of range";
    case QVR_ERR_STRIP: return "strip height out of range";
    case QVR_ERR_FORMAT: return "unknown pixel format";
    case QVR_ERR_CAMERA: return "degenerate camera";
    case QVR_ERR_TF: return "invalid transfer function";
    case QVR_ERR_PARAM: return "parameter out of range or feature not built";
    case QVR_ERR_MEM: return "working memory too small";
    case QVR_ERR_STATE: return "call order (init and transfer function first)";
    case QVR_ERR_SINK_ABORT: return "the sink aborted the frame";
    default: return "unknown status";
    }
}

qvr_status qvr_volume_check(const qvr_volume *v)
{
    if (!v || !v->voxels) return QVR_ERR_NULL;
    if (v->type != QVR_VOXEL_U8 && v->type != QVR_VOXEL_U16) return QVR_ERR_VOXEL_TYPE;
#if !QVR_ENABLE_U16
    if (v->type == QVR_VOXEL_U16) return QVR_ERR_VOXEL_TYPE;
#endif
    if (v->nx < 1 || v->ny < 1 || v->nz < 1 || v->nx > QVR_MAX_DIM || v->ny > QVR_MAX_DIM ||
        v->nz > QVR_MAX_DIM)
        return QVR_ERR_DIMS;
    int32_t lo = INT32_MAX, hi = 0;
    for (int a = 0; a < 3; a++) {
        if (v->spacing[a] <= 0 || (int64_t)v->spacing[a] > (int64_t)QVR_MAX_SPACING * 65536)
            return QVR_ERR_SPACING;
        if (v->spacing[a] < lo) lo = v->spacing[a];
        if (v->spacing[a] > hi) hi = v->spacing[a];
    }
    if ((int64_t)hi > (int64_t)lo * QVR_MAX_ANISOTROPY) return QVR_ERR_SPACING;
#if !QVR_ENABLE_BLOCK_BUILD
    if (!v->block_minmax) return QVR_ERR_PARAM; /* the builder is not compiled in */
#endif
    return QVR_OK;
}

qvr_status qvr__config_check(const qvr_render_config *c)
{
    if (c->width < 1 || c->height < 1 || c->width > QVR_MAX_IMAGE_DIM ||
        c->height > QVR_MAX_IMAGE_DIM)
        return QVR_ERR_IMAGE_SIZE;
    if (c->strip_rows < 1 || c->strip_rows > c->height) return QVR_ERR_STRIP;
    if (qvr_pixel_bytes(c->format) == 0) return QVR_ERR_FORMAT;
#if QVR_ENABLE_VBUFFER
    const bool vbuffer = c->method == QVR_METHOD_VBUFFER;
#else
    const bool vbuffer = false;
#endif
    if ((c->method > (QVR_ENABLE_SPLAT ? QVR_METHOD_HSPLAT : QVR_METHOD_MIP) && !vbuffer) ||
        c->integration > QVR_INTEGRATE_PREINT || c->order > QVR_ORDER_BACK_TO_FRONT)
        return QVR_ERR_PARAM;
#if QVR_ENABLE_VBUFFER
    /* the V-buffer integrates the cell scheme's segments: no uniform step, no refinement (it has
     * no rays to choose); its band height means nothing to the other methods */
    if (vbuffer) {
        if (c->integration != QVR_INTEGRATE_CELL || c->step != QVR_Q16_ONE || c->refine_tol != 0 ||
            c->vbuffer_rows > c->height)
            return QVR_ERR_PARAM;
    } else if (c->vbuffer_rows != 0) {
        return QVR_ERR_PARAM;
    }
#endif
#if !QVR_ENABLE_CELL
    if (c->integration == QVR_INTEGRATE_CELL) return QVR_ERR_PARAM;
#endif
#if !QVR_ENABLE_PREINT || !QVR_ENABLE_CELL
    if (c->integration == QVR_INTEGRATE_PREINT) return QVR_ERR_PARAM;
#endif
    if (c->integration == QVR_INTEGRATE_PREINT && c->method == QVR_METHOD_MIP) return QVR_ERR_PARAM;
    if (c->refine_tol < 0 || c->refine_tol > 255 * 65536) return QVR_ERR_PARAM;
    if (c->refine_tol > 0 &&
        (c->refine_levels < 1 || c->refine_levels > QVR_MAX_REFINE_LEVELS))
        return QVR_ERR_PARAM;
#if !QVR_ENABLE_REFINE
    if (c->refine_tol > 0) return QVR_ERR_PARAM;
#endif
#if !QVR_ENABLE_MIP
    if (c->method == QVR_METHOD_MIP) return QVR_ERR_PARAM;
#endif
#if !QVR_ENABLE_SABELLA
    if (c->method == QVR_METHOD_SABELLA) return QVR_ERR_PARAM;
#endif
#if !QVR_ENABLE_B2F
    if (c->order == QVR_ORDER_BACK_TO_FRONT) return QVR_ERR_PARAM;
#endif
#if !QVR_ENABLE_DITHER
    if (c->dither) return QVR_ERR_PARAM;
#endif
#if QVR_ENABLE_SPLAT
    {
        /* splatting has no rays: no step, no integration scheme, no refinement; its own options
         * mean nothing to the ray-casting methods (without QVR_ENABLE_SPLAT they are not read) */
        const bool splat = c->method == QVR_METHOD_SPLAT || c->method == QVR_METHOD_HSPLAT;
        if (splat) {
#if !QVR_ENABLE_HSPLAT
            if (c->method == QVR_METHOD_HSPLAT) return QVR_ERR_PARAM;
#endif
            if (c->integration != QVR_INTEGRATE_UNIFORM || c->step != QVR_Q16_ONE || c->refine_tol != 0)
                return QVR_ERR_PARAM;
            if (c->splat_kernel != QVR_KERNEL_GAUSS && c->splat_kernel != QVR_KERNEL_CONE) return QVR_ERR_PARAM;
            if (c->splat_radius != 0 &&
                (c->splat_radius < QVR_SPLAT_RADIUS_MIN || c->splat_radius > QVR_SPLAT_RADIUS_MAX))
                return QVR_ERR_PARAM;
            if (c->splat_rows > c->height) return QVR_ERR_PARAM;
            if (c->lod_error < 0 || c->lod_error > 255 * 65536 || c->lod_pixels < 0 || c->lod_pixels > 64 * 65536)
                return QVR_ERR_PARAM;
            if (c->method == QVR_METHOD_SPLAT && (c->lod_error != 0 || c->lod_pixels != 0)) return QVR_ERR_PARAM;
        } else if (c->splat_kernel != QVR_KERNEL_GAUSS || c->splat_radius != 0 || c->splat_rows != 0 ||
                   c->lod_error != 0 || c->lod_pixels != 0) {
            return QVR_ERR_PARAM;
        }
    }
#endif
    if (c->step < 64 || c->step > 4 * 65536) return QVR_ERR_PARAM;
    if (c->unit_distance != 0 && (c->unit_distance < 4096 || c->unit_distance > 1024 * 65536))
        return QVR_ERR_PARAM;
    if (c->ert == 0 || c->ert > 65536) return QVR_ERR_PARAM;
    if (c->method == QVR_METHOD_SABELLA &&
        (c->sabella_gamma < 6554 || c->sabella_gamma > 8 * 65536 || c->sabella_tau < 66 ||
         c->sabella_tau > 1000 * 65536))
        return QVR_ERR_PARAM;
#if QVR_ENABLE_SABELLA
    if (c->sabella_exposure != 0 &&
        (c->method != QVR_METHOD_SABELLA || c->sabella_exposure < 64 || c->sabella_exposure > (1 << 26)))
        return QVR_ERR_PARAM;
#endif
#if QVR_ENABLE_SABELLA_MAP
    {
        const qvr_status q = qvr__sabella_config_check(c);
        if (q != QVR_OK) return q;
    }
#elif QVR_ENABLE_SABELLA
    /* Sabella without its quantities: refuse what asks for them (a core without Sabella at all
     * refuses the method, and does not read these fields) */
    if (c->sabella_map != QVR_SABELLA_MAP_NONE || c->sabella_mapping || c->sabella_stop_all ||
        c->format == QVR_PIXEL_SABELLA_Q)
        return QVR_ERR_PARAM;
#endif
#if QVR_ENABLE_SHADE
    if (c->shade || c->scatter || c->tf2d) {
        /* emission-absorption by ray casting only */
        if (c->method != QVR_METHOD_EMISSION_ABSORPTION) return QVR_ERR_PARAM;
        if (c->gradient > QVR_GRADIENT_SOBEL || c->normals > QVR_NORMALS_PRECOMPUTED) return QVR_ERR_PARAM;
        if (c->light_count < 1 || c->light_count > QVR_MAX_LIGHTS) return QVR_ERR_PARAM;
        for (uint32_t l = 0; l < c->light_count; l++)
            if (c->lights[l].elevation_deg < -90 * 65536 || c->lights[l].elevation_deg > 90 * 65536)
                return QVR_ERR_PARAM;
        if (c->ambient < 0 || c->ambient > 65536 || c->diffuse < 0 || c->diffuse > 65536 ||
            c->specular < 0 || c->specular > 65536 || c->shininess < 65536 || c->shininess > QVR_SHININESS_MAX)
            return QVR_ERR_PARAM;
        if (c->albedo < 0 || c->albedo > 65536 || c->light_grid_log2 > QVR_LIGHT_GRID_LOG2_MAX) return QVR_ERR_PARAM;
#if !QVR_ENABLE_TF2D
        if (c->tf2d) return QVR_ERR_PARAM;
#endif
        if (c->tf2d && c->integration == QVR_INTEGRATE_PREINT) return QVR_ERR_PARAM;
    }
#else
    if (c->shade | c->scatter | c->tf2d) return QVR_ERR_PARAM;
#endif
    return QVR_OK;
}

/* Sub-buffer sizes, each rounded up to 8 bytes. */
typedef struct {
    size_t minmax, dist, sigma, color, alpha, alpha_step, sigma_int, color_int, color_sigma, prefix, lod,
        normals, light, tf2d, worker, total;
} qvr__layout;

static size_t qvr__round8(size_t x) { return (x + 7u) & ~(size_t)7u; }

static void qvr__blocks_per_axis(const qvr_volume *v, uint32_t nb[3])
{
    uint32_t n[3] = {v->nx, v->ny, v->nz};
    for (int a = 0; a < 3; a++) {
        uint32_t cells = n[a] > 1 ? n[a] - 1 : 1;
        nb[a] = (cells + QVR__BLOCK - 1) >> QVR_BLOCK_LOG2;
    }
}

static void qvr__layout_of(const qvr_volume *v, const qvr_render_config *c, qvr__layout *l)
{
    uint32_t nb[3];
    qvr__blocks_per_axis(v, nb);
    size_t blocks = (size_t)nb[0] * nb[1] * nb[2];
    size_t entries = (size_t)qvr__tf_entries(v) + 1;
    /* the pre-integration tables serve the cell scheme and pre-integrated uniform steps */
    bool integrals = c->integration == QVR_INTEGRATE_CELL || c->integration == QVR_INTEGRATE_PREINT;
    const bool splat = QVR_ENABLE_SPLAT && (c->method == QVR_METHOD_SPLAT || c->method == QVR_METHOD_HSPLAT);
    bool uniform = !splat && (c->integration == QVR_INTEGRATE_UNIFORM || c->integration == QVR_INTEGRATE_PREINT);
    l->minmax = v->block_minmax ? 0 : qvr__round8(blocks * 2 * sizeof(uint16_t));
    l->dist = qvr__round8(blocks);
    l->sigma = qvr__round8(entries * sizeof(uint32_t));
    l->color = qvr__round8(entries * 3 * sizeof(uint16_t));
    l->alpha = qvr__round8(entries * sizeof(uint16_t));
    l->alpha_step = uniform ? qvr__round8(entries * sizeof(uint32_t)) : 0;
    l->sigma_int = integrals ? qvr__round8(entries * sizeof(uint64_t)) : 0;
    l->color_int = integrals ? qvr__round8(entries * 3 * sizeof(uint64_t)) : 0;
    l->color_sigma = integrals ? qvr__round8(entries * 3 * sizeof(uint32_t)) : 0;
    l->prefix = qvr__round8((entries + 1) * sizeof(uint32_t));
    l->lod = 0;
#if QVR_ENABLE_HSPLAT
    if (c->method == QVR_METHOD_HSPLAT) l->lod = qvr__round8(qvr__lod_bytes(v));
#endif
    l->worker = qvr__round8(qvr__worker_bytes(c));
    l->total = l->minmax + l->dist + l->sigma + l->color + l->alpha + l->alpha_step + l->sigma_int +
               l->color_int + l->color_sigma + l->prefix + l->lod + l->worker + 8; /* + 8: alignment of mem itself */
#if QVR_ENABLE_SHADE
    l->normals = qvr__round8(qvr__normals_bytes(v, c));
    l->light = qvr__round8(qvr__light_grid_bytes(v, c));
    l->tf2d = 0;
#if QVR_ENABLE_TF2D
    l->tf2d = qvr__round8(qvr__tf2d_bytes(c));
#endif
    l->total += l->normals + l->light + l->tf2d;
#endif
}

size_t qvr_mem_required(const qvr_volume *vol, const qvr_render_config *cfg)
{
    if (!vol || !cfg || qvr_volume_check(vol) != QVR_OK || qvr__config_check(cfg) != QVR_OK)
        return 0;
    qvr__layout l;
    qvr__layout_of(vol, cfg, &l);
    return l.total;
}

size_t qvr_context_size(void) { return sizeof(qvr_context); }

size_t qvr_worker_mem_required(const qvr_render_config *cfg)
{
    if (!cfg || qvr__config_check(cfg) != QVR_OK) return 0;
    return qvr__worker_bytes(cfg) + 8; /* + 8: alignment */
}

uint32_t qvr_row_granule(const qvr_render_config *cfg)
{
    if (!cfg || qvr__config_check(cfg) != QVR_OK || cfg->refine_tol == 0) return 1;
    return 1u << cfg->refine_levels;
}

qvr_status qvr_init(qvr_context *ctx, void *mem, size_t mem_size, const qvr_volume *vol,
                    const qvr_render_config *cfg)
{
    if (!ctx || !mem || !vol || !cfg) return QVR_ERR_NULL;
    ctx->magic = 0;
    ctx->tf_ready = false;
    qvr_status s = qvr_volume_check(vol);
    if (s != QVR_OK) return s;
    s = qvr__config_check(cfg);
    if (s != QVR_OK) return s;
    qvr__layout l;
    qvr__layout_of(vol, cfg, &l);
    uint8_t *p = (uint8_t *)mem;
    size_t skip = (size_t)((8u - ((uintptr_t)p & 7u)) & 7u);
    if (mem_size < l.total || mem_size - skip < l.total - 8) return QVR_ERR_MEM;
    p += skip;
    ctx->vol = *vol;
    ctx->cfg = *cfg;
    if (ctx->cfg.unit_distance == 0) ctx->cfg.unit_distance = QVR_Q16_ONE;
    ctx->uniform_ds_q32 = qvr__uniform_ds_q32(&ctx->cfg);
    {
        const qvr__len ds = qvr__len_from_u64(ctx->uniform_ds_q32, 32);
        ctx->uniform_ds_m = ds.m;
        ctx->uniform_ds_e = ds.e;
    }
    qvr__blocks_per_axis(vol, ctx->nblk);
    uint16_t *minmax_mem = (uint16_t *)(void *)p; p += l.minmax;
    ctx->block_minmax = vol->block_minmax ? vol->block_minmax : minmax_mem;
    ctx->block_dist = p; p += l.dist;
    ctx->tf_sigma = (uint32_t *)(void *)p; p += l.sigma;
    ctx->tf_color = (uint16_t *)(void *)p; p += l.color;
    ctx->tf_alpha = (uint16_t *)(void *)p; p += l.alpha;
    ctx->tf_alpha_step = l.alpha_step ? (uint32_t *)(void *)p : NULL; p += l.alpha_step;
    ctx->tf_sigma_int = l.sigma_int ? (uint64_t *)(void *)p : NULL; p += l.sigma_int;
    ctx->tf_color_int = l.color_int ? (uint64_t *)(void *)p : NULL; p += l.color_int;
    ctx->tf_color_sigma = l.color_sigma ? (uint32_t *)(void *)p : NULL; p += l.color_sigma;
    ctx->nonzero_prefix = (uint32_t *)(void *)p; p += l.prefix;
#if QVR_ENABLE_HSPLAT
    ctx->lod_nodes = NULL;
    ctx->lod_levels = 0;
    if (l.lod) qvr__lod_layout(ctx, p);
    p += l.lod;
#endif
#if QVR_ENABLE_SHADE
    void *normals_mem = l.normals ? p : NULL;
    p += l.normals;
    void *light_mem = l.light ? p : NULL;
    p += l.light;
#endif
#if QVR_ENABLE_TF2D
    ctx->tf2d_alpha_step = ctx->tf2d_sigma = NULL;
    ctx->tf2d_color = NULL;
    if (l.tf2d) {
        const size_t nodes = (size_t)QVR_TF2D_VALUE_NODES * QVR_TF2D_GRAD_NODES;
        ctx->tf2d_alpha_step = (uint32_t *)(void *)p;
        ctx->tf2d_sigma = ctx->tf2d_alpha_step + nodes;
        ctx->tf2d_color = (uint16_t *)(void *)(ctx->tf2d_sigma + nodes);
    }
    p += l.tf2d;
#endif
    ctx->worker_mem = p;
    ctx->worker_mem_size = l.worker;
    ctx->tf_log2 = vol->type == QVR_VOXEL_U8 ? 8u : (uint32_t)QVR_TF16_LOG2;
    ctx->value_shift = vol->type == QVR_VOXEL_U8 ? 0u : 16u - (uint32_t)QVR_TF16_LOG2;
#if QVR_ENABLE_BLOCK_BUILD
    if (!vol->block_minmax) qvr__blocks_build(ctx, minmax_mem);
#else
    (void)minmax_mem; /* l.minmax is 0: qvr_volume_check required the volume's own table */
#endif
#if QVR_ENABLE_SHADE
    qvr__shade_init(ctx, normals_mem, light_mem);
#endif
    ctx->magic = QVR__MAGIC;
    return QVR_OK;
}
