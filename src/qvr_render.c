/*
 * qvr_render.c - the frame loop: rays for the pixels inside the projected bounding box (or, with
 * adaptive refinement, for the pixels a picture needs), pixel conversion to the output format,
 * and strips handed to the sink. qvr_render_rows renders a row range with the caller's worker
 * memory, so several workers can share one (read-only) context.
 *
 * Adaptive image-space refinement (Levoy 1990, "Volume rendering by adaptive refinement"):
 * rays are cast on a grid of squares of S = 2^L pixels (grid points at multiples of S, the last
 * squares reaching past the image edge so that every square is a power of two); a square whose
 * four corner results differ by at most the tolerance in every premultiplied channel and agree
 * on the silhouette flags (the ray hit the content box; the ray stopped early) is filled by
 * bilinear interpolation of its corners, any other square is split into four and each quarter
 * treated alike, down to single pixels. Every image pixel belongs to exactly one leaf square
 * (squares own the half-open range [x0, x0+s) x [y0, y0+s)), and a leaf's pixels depend only on
 * its own corners, so the image does not depend on the order of the squares nor on how the rows
 * are split among workers. A square that could hold content although all its corners miss it
 * (it overlaps the projected bounding box) is split too.
 *
 * Formats: ray results UQ1.31 (colour premultiplied, transmittance T); bilinear weights are
 * exact integers (dx, dy in 0..s), the weighted sums exact in 64 bits and rounded to nearest
 * once, so interpolation adds at most 1/2 LSB of 2^-31 to the exact bilinear value.
 */
#include "qvr_internal.h"

#if QVR_ENABLE_DITHER
/* 4x4 ordered-dither thresholds (Bayer), in 16ths. */
static const uint8_t qvr__bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
#endif

/* round(x * scale) for x in UQ1.31 (0..1), with threshold thr (UQ1.31; 2^30 = rounding). */
static inline uint32_t qvr__quantise(uint32_t x, uint32_t scale, uint32_t thr)
{
    uint32_t q = (uint32_t)((qvr__umul64(x, scale) + thr) >> 31);
    return q > scale ? scale : q;
}

/* What every pixel of a frame shares. */
typedef struct {
    const qvr_context *ctx;
    const qvr_frame *fr;
    qvr_stats *st;
    uint32_t bg31[3];           /* background, UQ1.31 */
    uint32_t bpp;
    uint32_t row0, row1;        /* the rows this call emits */
    uint8_t *pix;               /* pixel buffer; pixel row y is at row (y - pix_y0) */
    uint32_t pix_y0;
    size_t stride;
    qvr_sink_fn sink;           /* object-order methods: where finished strips go */
    void *user;
#if QVR_ENABLE_SABELLA_MAP
    bool quant;                 /* Sabella's quantities: rays give records */
    qvr__sabella_prep *map;     /* the frame's prepared mapping (in worker memory, after the
                                   strip: 560 bytes that small boards' stacks need not hold) */
#endif
} qvr__frame_job;

/* A pixel of premultiplied colour c and transmittance T (UQ1.31) in cfg's format at dst (not
 * QVR_PIXEL_SABELLA_Q), bg31 the background (UQ1.31): x = min(1, c + bg T) per channel, or the
 * colour and alpha 1 - T for RGBA16; rounded to nearest (RGB565 dithered by (px, py)). Sabella's
 * plain output first becomes grey B. The one pixel conversion of the renderer, also of
 * qvr_sabella_remap (a mapped configuration takes c and T as they come). */
static void qvr__write_pixel(const qvr_render_config *cfg, const uint32_t bg31[3], const qvr_ray_result *r,
                             uint32_t px, uint32_t py, uint8_t *dst)
{
    /* (the local copy of the background lets GCC keep it in registers: 48 bytes less on Cortex-M4) */
    const uint32_t bg[3] = {bg31[0], bg31[1], bg31[2]};
    uint32_t c[3] = {r->c[0], r->c[1], r->c[2]};
    const uint32_t T = r->T, A = QVR_UQ31_ONE - T;
    if (QVR_ENABLE_SABELLA && cfg->method == QVR_METHOD_SABELLA && !QVR__SABELLA_MAPPED(cfg)) {
        /* B = (1 - T) / tau, grey, times the exposure E (Q16.16, 0 = 1), capped at 1 */
        const uint32_t E = cfg->sabella_exposure ? (uint32_t)cfg->sabella_exposure : 65536u;
        uint64_t b = qvr_muldiv_u64(A, E, (uint32_t)cfg->sabella_tau);
        uint32_t g = b > QVR_UQ31_ONE ? QVR_UQ31_ONE : (uint32_t)b;
        c[0] = c[1] = c[2] = g;
    }
    if (cfg->format == QVR_PIXEL_RGBA16) {
        uint16_t *o = (uint16_t *)(void *)dst;
        for (int ch = 0; ch < 3; ch++) o[ch] = (uint16_t)qvr__quantise(c[ch], 65535u, 1u << 30);
        o[3] = (uint16_t)qvr__quantise(A, 65535u, 1u << 30);
        return;
    }
    uint32_t x[3];
    for (int ch = 0; ch < 3; ch++) {
        uint32_t v = c[ch] + qvr__mul_uq31(bg[ch], T);
        x[ch] = v > QVR_UQ31_ONE ? QVR_UQ31_ONE : v;
    }
    switch (cfg->format) {
    case QVR_PIXEL_GRAY8: {
        uint64_t y = (qvr__umul64(x[0], 19595u) + qvr__umul64(x[1], 38470u) + qvr__umul64(x[2], 7471u)) >> 16;
        dst[0] = (uint8_t)qvr__quantise((uint32_t)y, 255u, 1u << 30);
        break;
    }
    case QVR_PIXEL_RGB565: {
        uint32_t thr = 1u << 30;
#if QVR_ENABLE_DITHER
        if (cfg->dither) thr = (2u * qvr__bayer4[py & 3][px & 3] + 1u) << 26;
#endif
        uint32_t v = (qvr__quantise(x[0], 31u, thr) << 11) | (qvr__quantise(x[1], 63u, thr) << 5) |
                     qvr__quantise(x[2], 31u, thr);
        *(uint16_t *)(void *)dst = (uint16_t)v;
        break;
    }
    default:
        dst[0] = (uint8_t)qvr__quantise(x[0], 255u, 1u << 30);
        dst[1] = (uint8_t)qvr__quantise(x[1], 255u, 1u << 30);
        dst[2] = (uint8_t)qvr__quantise(x[2], 255u, 1u << 30);
        break;
    }
    (void)px;
    (void)py;
}

#if QVR_ENABLE_SABELLA_MAP
void qvr__pixel_out(const qvr_render_config *cfg, const uint32_t bg31[3], const uint32_t c[3], uint32_t T,
                    uint32_t px, uint32_t py, uint8_t *dst)
{
    const qvr_ray_result r = {{c[0], c[1], c[2]}, T, 0};
    qvr__write_pixel(cfg, bg31, &r, px, py, dst);
}

void qvr__background31(const qvr_render_config *cfg, uint32_t bg31[3])
{
    for (int ch = 0; ch < 3; ch++) bg31[ch] = (uint32_t)(((uint64_t)cfg->background[ch] << 31) / 65535u);
}
#endif

/* The record argument of the pixel writers exists only where records do (so that a core without
 * them is the same code as before they came). */
#if QVR_ENABLE_SABELLA_MAP
#define QVR__Q_PARAM , const qvr_sabella_q *q
#define QVR__Q_ARG(q) , q
#else
#define QVR__Q_PARAM
#define QVR__Q_ARG(q)
#endif

/* Pixel (px, py) of the frame into the pixel buffer, if it is an image pixel of this call. */
static inline void qvr__put(const qvr__frame_job *J, const qvr_ray_result *r QVR__Q_PARAM, uint32_t px,
                            uint32_t py)
{
    if (px >= J->ctx->cfg.width || py < J->row0 || py >= J->row1) return;
    uint8_t *dst = J->pix + (size_t)(py - J->pix_y0) * J->stride + (size_t)px * J->bpp;
#if QVR_ENABLE_SABELLA_MAP
    if (J->quant) {
        /* a record, or its mapped colour with T = 1 - V */
        if (J->ctx->cfg.format == QVR_PIXEL_SABELLA_Q) {
            *(qvr_sabella_q *)(void *)dst = *q;
            return;
        }
        qvr_ray_result m;
        uint32_t V;
        qvr__sabella_pixel(J->map, q, m.c, &V);
        m.T = QVR_UQ31_ONE - V;
        m.flags = 0;
        qvr__write_pixel(&J->ctx->cfg, J->bg31, &m, px, py, dst);
        return;
    }
#endif
    qvr__write_pixel(&J->ctx->cfg, J->bg31, r, px, py, dst);
}

static inline bool qvr__in_box(const qvr_frame *fr, int64_t px, int64_t py)
{
    return py >= fr->py0 && py <= fr->py1 && px >= fr->px0 && px <= fr->px1;
}

/* The ray of pixel (px, py), which may lie past the image's right or bottom edge (refinement
 * grid points); pixels outside the projected bounding box get the empty result. */
static void qvr__trace(const qvr__frame_job *J, uint32_t px, uint32_t py, qvr_ray_result *r)
{
    r->c[0] = r->c[1] = r->c[2] = 0;
    r->T = QVR_UQ31_ONE;
    r->flags = 0;
    if (!qvr__in_box(J->fr, px, py)) {
        if (px < J->ctx->cfg.width && py < J->ctx->cfg.height) J->st->pixels_skipped++;
        return;
    }
    qvr_ray ray;
    if (qvr__ray_setup(J->fr, px, py, J->ctx->cfg.width, J->ctx->cfg.height, &ray))
        qvr__cast(J->ctx, &ray, r, J->st);
}

#if QVR_ENABLE_SABELLA_MAP
/* qvr__trace in quantity mode: also the ray's record (all zero where no ray is cast). */
static void qvr__trace_quantities(const qvr__frame_job *J, uint32_t px, uint32_t py, qvr_ray_result *r,
                                  qvr_sabella_q *q)
{
    r->c[0] = r->c[1] = r->c[2] = 0;
    r->T = QVR_UQ31_ONE;
    r->flags = 0;
    q->m = q->d = q->c = q->flags = 0;
    q->s = q->a = 0;
    if (!qvr__in_box(J->fr, px, py)) {
        if (px < J->ctx->cfg.width && py < J->ctx->cfg.height) J->st->pixels_skipped++;
        return;
    }
    qvr_ray ray;
    if (qvr__ray_setup(J->fr, px, py, J->ctx->cfg.width, J->ctx->cfg.height, &ray))
        qvr__cast_quantities(J->ctx, &ray, r, q, J->st);
}
#endif

#if QVR_ENABLE_REFINE
/* A ray result of the refinement grid; flags also carries QVR__GRID_CAST once it is known. */
#define QVR__GRID_CAST 0x80u

typedef struct {
    qvr__frame_job *J;
    uint32_t S, L;              /* square size 2^L */
    uint32_t tol31;             /* tolerance, UQ1.31 */
    qvr_ray_result *grid;       /* (S+1)^2 results of the current square, row-major */
    qvr_ray_result *top, *next; /* grid rows at the band's top and bottom, Wg + 1 results each */
    bool top_valid;             /* top holds the previous band's bottom row */
    uint32_t gx0, gy0;          /* the square's top-left pixel */
} qvr__refiner;

static qvr_ray_result *qvr__grid_at(const qvr__refiner *R, uint32_t i, uint32_t j)
{
    return &R->grid[(size_t)j * (R->S + 1) + i];
}

static const qvr_ray_result *qvr__grid_cast(const qvr__refiner *R, uint32_t i, uint32_t j)
{
    qvr_ray_result *g = qvr__grid_at(R, i, j);
    if (!(g->flags & QVR__GRID_CAST)) {
        qvr__trace(R->J, R->gx0 + i, R->gy0 + j, g);
        g->flags |= QVR__GRID_CAST;
    }
    return g;
}

/* Whether the square of corners q[0..3] may be interpolated. */
static bool qvr__similar(const qvr__refiner *R, const qvr_ray_result *const q[4], uint32_t i0,
                         uint32_t j0, uint32_t s)
{
    const uint32_t f = q[0]->flags & (QVR__RAY_HIT | QVR__RAY_EARLY);
    for (int k = 1; k < 4; k++)
        if ((q[k]->flags & (QVR__RAY_HIT | QVR__RAY_EARLY)) != f) return false;
    if (!(f & QVR__RAY_HIT)) {
        /* all four miss the content: interpolate (all empty) unless the square reaches into
         * the projected bounding box, where something smaller than it may hide */
        const qvr_frame *fr = R->J->fr;
        const int64_t x0 = (int64_t)R->gx0 + i0, y0 = (int64_t)R->gy0 + j0;
        return x0 + s < fr->px0 || x0 > fr->px1 || y0 + s < fr->py0 || y0 > fr->py1;
    }
    for (int ch = 0; ch < 4; ch++) {
        uint32_t lo = UINT32_MAX, hi = 0;
        for (int k = 0; k < 4; k++) {
            uint32_t v = ch < 3 ? q[k]->c[ch] : q[k]->T;
            if (v < lo) lo = v;
            if (v > hi) hi = v;
        }
        if (hi - lo > R->tol31) return false;
    }
    return true;
}

/* Bilinear fill of the pixels the square [i0, i0+s) x [j0, j0+s) owns, corner (i0, j0) from its
 * own ray. s = 2^l. */
static void qvr__fill(const qvr__refiner *R, const qvr_ray_result *const q[4], uint32_t i0,
                      uint32_t j0, uint32_t l)
{
    const uint32_t s = 1u << l;
    const uint64_t half = (uint64_t)1 << (2 * l - 1);
    for (uint32_t dy = 0; dy < s; dy++) {
        const uint32_t py = R->gy0 + j0 + dy;
        if (py < R->J->row0 || py >= R->J->row1) continue;
        for (uint32_t dx = 0; dx < s; dx++) {
            const uint32_t px = R->gx0 + i0 + dx;
            if (px >= R->J->ctx->cfg.width) break;
            if (dx == 0 && dy == 0) {
                qvr__put(R->J, q[0] QVR__Q_ARG(NULL), px, py);
                continue;
            }
            /* weights below 2^12 and channels below 2^32: exact 32x32->64 products */
            const uint32_t w00 = (s - dx) * (s - dy), w10 = dx * (s - dy);
            const uint32_t w01 = (s - dx) * dy, w11 = dx * dy;
            qvr_ray_result r;
            for (int ch = 0; ch < 4; ch++) {
                uint64_t v;
                if (ch < 3)
                    v = qvr__umul64(w00, q[0]->c[ch]) + qvr__umul64(w10, q[1]->c[ch]) +
                        qvr__umul64(w01, q[2]->c[ch]) + qvr__umul64(w11, q[3]->c[ch]);
                else
                    v = qvr__umul64(w00, q[0]->T) + qvr__umul64(w10, q[1]->T) +
                        qvr__umul64(w01, q[2]->T) + qvr__umul64(w11, q[3]->T);
                v = (v + half) >> (2 * l);
                if (ch < 3) r.c[ch] = (uint32_t)v;
                else r.T = (uint32_t)v;
            }
            r.flags = 0;
            R->J->st->pixels_interpolated++;
            qvr__put(R->J, &r QVR__Q_ARG(NULL), px, py);
        }
    }
}

/* The square with top-left grid point (i0, j0) and side 2^l, corners cast. */
static void qvr__refine_square(const qvr__refiner *R, uint32_t i0, uint32_t j0, uint32_t l)
{
    const uint32_t s = 1u << l;
    if (R->gx0 + i0 >= R->J->ctx->cfg.width || R->gy0 + j0 >= R->J->row1 ||
        R->gy0 + j0 + s <= R->J->row0)
        return; /* owns no pixel of this call */
    const qvr_ray_result *q[4] = {qvr__grid_cast(R, i0, j0), qvr__grid_cast(R, i0 + s, j0),
                                  qvr__grid_cast(R, i0, j0 + s), qvr__grid_cast(R, i0 + s, j0 + s)};
    if (l == 0) {
        qvr__put(R->J, q[0] QVR__Q_ARG(NULL), R->gx0 + i0, R->gy0 + j0);
        return;
    }
    if (qvr__similar(R, q, i0, j0, s)) {
        qvr__fill(R, q, i0, j0, l);
        return;
    }
    const uint32_t h = s >> 1;
    qvr__refine_square(R, i0, j0, l - 1);
    qvr__refine_square(R, i0 + h, j0, l - 1);
    qvr__refine_square(R, i0, j0 + h, l - 1);
    qvr__refine_square(R, i0 + h, j0 + h, l - 1);
}

/* One band of squares: pixel rows [y0, y0 + S). */
static void qvr__refine_band(qvr__refiner *R, uint32_t y0)
{
    const uint32_t S = R->S, W = R->J->ctx->cfg.width;
    const size_t cells = (size_t)(S + 1) * (S + 1);
    R->gy0 = y0;
    for (uint32_t x0 = 0; x0 < W; x0 += S) {
        /* The square's grid starts unknown; its left column is the previous square's right
         * column (the same rays), kept instead of cast again. */
        if (x0 == 0) {
            for (size_t k = 0; k < cells; k++) R->grid[k].flags = 0;
        } else {
            for (uint32_t j = 0; j <= S; j++) {
                *qvr__grid_at(R, 0, j) = *qvr__grid_at(R, S, j);
                for (uint32_t i = 1; i <= S; i++) qvr__grid_at(R, i, j)->flags = 0;
            }
        }
        /* the top row: the rays the band above cast on its bottom row */
        if (R->top_valid)
            for (uint32_t i = 0; i <= S; i++) *qvr__grid_at(R, i, 0) = R->top[x0 + i];
        R->gx0 = x0;
        qvr__refine_square(R, 0, 0, R->L);
        for (uint32_t i = 0; i <= S; i++) R->next[x0 + i] = *qvr__grid_at(R, i, S);
    }
    qvr_ray_result *t = R->top;
    R->top = R->next;
    R->next = t;
    R->top_valid = true;
}
#endif

/* Hands the first `rows` rows of the pixel buffer to the sink as one strip. */
static qvr_status qvr__emit(qvr__frame_job *J, qvr_sink_fn sink, void *user, uint32_t rows)
{
    if (!sink(user, J->pix_y0, rows, J->pix, J->stride)) return QVR_ERR_SINK_ABORT;
    return QVR_OK;
}

#if QVR_ENABLE_SPLAT || QVR_ENABLE_VBUFFER
/* A finished row of an object-order band (4 words per pixel: c[3], T, pixels stride words
 * apart) into the strip buffer; a full strip, or the range's last row, goes to the sink. */
static qvr_status qvr__band_row(void *job, uint32_t py, const uint32_t *rgbt, uint32_t stride)
{
    qvr__frame_job *J = (qvr__frame_job *)job;
    for (uint32_t px = 0; px < J->ctx->cfg.width; px++) {
        const uint32_t *q = rgbt + (size_t)stride * px;
        const qvr_ray_result r = {{q[0], q[1], q[2]}, q[3], 0};
        qvr__put(J, &r QVR__Q_ARG(NULL), px, py);
    }
    if (py + 1 - J->pix_y0 == J->ctx->cfg.strip_rows || py + 1 == J->row1) {
        qvr_status s = qvr__emit(J, J->sink, J->user, py + 1 - J->pix_y0);
        if (s != QVR_OK) return s;
        J->pix_y0 = py + 1;
    }
    return QVR_OK;
}
#endif

size_t qvr__worker_bytes(const qvr_render_config *c)
{
    const size_t row = (size_t)c->width * qvr_pixel_bytes(c->format);
    size_t rows = c->strip_rows;
#if QVR_ENABLE_REFINE
    if (c->refine_tol > 0) {
        const size_t S = (size_t)1 << c->refine_levels;
        rows += S - 1;
        /* after the pixels: the square's grid of results and two grid rows of the band */
        const size_t wg = ((size_t)c->width + S - 1) / S * S + 1;
        return ((row * rows + 7u) & ~(size_t)7u) + ((S + 1) * (S + 1) + 2 * wg) * sizeof(qvr_ray_result);
    }
#endif
#if QVR_ENABLE_SPLAT
    if (c->method == QVR_METHOD_SPLAT || c->method == QVR_METHOD_HSPLAT)
        return ((row * rows + 7u) & ~(size_t)7u) + qvr__splat_worker_bytes(c);
#endif
#if QVR_ENABLE_VBUFFER
    if (c->method == QVR_METHOD_VBUFFER) return ((row * rows + 7u) & ~(size_t)7u) + qvr__vbuffer_worker_bytes(c);
#endif
#if QVR_ENABLE_SABELLA_MAP
    if (qvr__sabella_quantities(c) && c->format != QVR_PIXEL_SABELLA_Q)
        return ((row * rows + 7u) & ~(size_t)7u) + sizeof(qvr__sabella_prep);
#endif
    return row * rows;
}

qvr_status qvr_render_rows(const qvr_context *ctx, const qvr_camera *cam, uint32_t row0,
                           uint32_t row1, void *worker_mem, size_t worker_mem_size,
                           qvr_sink_fn sink, void *user, qvr_stats *stats)
{
    if (!ctx || !cam || !sink || !worker_mem) return QVR_ERR_NULL;
    if (ctx->magic != QVR__MAGIC || !ctx->tf_ready) return QVR_ERR_STATE;
    const qvr_render_config *cfg = &ctx->cfg;
    if (row0 >= row1 || row1 > cfg->height) return QVR_ERR_PARAM;
#if QVR_ENABLE_SHADE
    if (cfg->scatter) {
        /* the light grid must be this TF's and, for a camera light, this camera's */
        if (!ctx->light_ready) return QVR_ERR_STATE;
        bool camera_light = false;
        for (uint32_t l = 0; l < cfg->light_count; l++) camera_light |= !cfg->lights[l].world;
        const qvr_camera *g = &ctx->light_cam;
        if (camera_light &&
            (g->projection != cam->projection || g->azimuth_deg != cam->azimuth_deg ||
             g->elevation_deg != cam->elevation_deg || g->distance_r != cam->distance_r ||
             g->fov_deg != cam->fov_deg || g->view_height_r != cam->view_height_r))
            return QVR_ERR_STATE;
    }
#endif
    uint8_t *mem = (uint8_t *)worker_mem;
    const size_t skip = (size_t)((8u - ((uintptr_t)mem & 7u)) & 7u);
    if (worker_mem_size < skip || worker_mem_size - skip < qvr__worker_bytes(cfg)) return QVR_ERR_MEM;
    mem += skip;
    qvr_stats local;
    qvr_stats *st = stats ? stats : &local;
    qvr__stats_zero(st);
    qvr_frame fr;
    qvr_status s = qvr__frame_setup(ctx, cam, &fr);
    if (s != QVR_OK) return s;
    qvr__frame_job J;
    J.ctx = ctx;
    J.fr = &fr;
    J.st = st;
    for (int ch = 0; ch < 3; ch++)
        J.bg31[ch] = (uint32_t)(((uint64_t)cfg->background[ch] << 31) / 65535u);
    J.bpp = qvr_pixel_bytes(cfg->format);
    J.stride = (size_t)cfg->width * J.bpp;
#if QVR_ENABLE_SABELLA_MAP
    J.quant = qvr__sabella_quantities(cfg);
    J.map = NULL;
    if (J.quant && cfg->format != QVR_PIXEL_SABELLA_Q) {
        J.map = (qvr__sabella_prep *)(void *)(mem + ((J.stride * cfg->strip_rows + 7u) & ~(size_t)7u));
        qvr__sabella_prepare(cfg->sabella_mapping, cfg->sabella_map, J.map);
    }
#endif
    J.row0 = row0;
    J.row1 = row1;
    J.pix = mem;
    J.pix_y0 = row0;
    const uint32_t strip = cfg->strip_rows;
#if QVR_ENABLE_REFINE
    if (cfg->refine_tol > 0) {
        qvr__refiner R;
        R.J = &J;
        R.L = cfg->refine_levels;
        R.S = 1u << R.L;
        R.tol31 = (uint32_t)(((uint64_t)(uint32_t)cfg->refine_tol << 31) / (255u << 16));
        R.grid = (qvr_ray_result *)(void *)(mem + ((J.stride * (strip + R.S - 1) + 7u) & ~(size_t)7u));
        const size_t wg = ((size_t)cfg->width + R.S - 1) / R.S * R.S + 1;
        R.top = R.grid + (size_t)(R.S + 1) * (R.S + 1);
        R.next = R.top + wg;
        R.top_valid = false;
        /* Bands of S rows on the frame's grid; rows [pix_y0, next) are rendered and waiting. */
        uint32_t next = row0;
        for (uint32_t y0 = row0 - row0 % R.S; y0 < row1; y0 += R.S) {
            qvr__refine_band(&R, y0);
            next = y0 + R.S < row1 ? y0 + R.S : row1;
            while (next - J.pix_y0 >= strip || (next == row1 && next > J.pix_y0)) {
                uint32_t rows = next - J.pix_y0 < strip ? next - J.pix_y0 : strip;
                s = qvr__emit(&J, sink, user, rows);
                if (s != QVR_OK) return s;
                /* keep the rows not yet handed out at the top of the buffer */
                const uint32_t left = next - J.pix_y0 - rows;
                for (size_t k = 0; k < J.stride * left; k++) J.pix[k] = J.pix[J.stride * rows + k];
                J.pix_y0 += rows;
            }
        }
        return QVR_OK;
    }
#endif
#if QVR_ENABLE_SPLAT
    if (cfg->method == QVR_METHOD_SPLAT || cfg->method == QVR_METHOD_HSPLAT) {
        J.sink = sink;
        J.user = user;
        return qvr__splat_rows(ctx, &fr, row0, row1,
                               mem + ((J.stride * strip + 7u) & ~(size_t)7u), st, qvr__band_row, &J);
    }
#endif
#if QVR_ENABLE_VBUFFER
    if (cfg->method == QVR_METHOD_VBUFFER) {
        J.sink = sink;
        J.user = user;
        return qvr__vbuffer_rows(ctx, &fr, row0, row1,
                                 mem + ((J.stride * strip + 7u) & ~(size_t)7u), st, qvr__band_row, &J);
    }
#endif
    for (uint32_t py = row0; py < row1; py++) {
        for (uint32_t px = 0; px < cfg->width; px++) {
            qvr_ray_result r;
#if QVR_ENABLE_SABELLA_MAP
            if (J.quant) {
                qvr_sabella_q q;
                qvr__trace_quantities(&J, px, py, &r, &q);
                qvr__put(&J, &r QVR__Q_ARG(&q), px, py);
                continue;
            }
#endif
            qvr__trace(&J, px, py, &r);
            qvr__put(&J, &r QVR__Q_ARG(NULL), px, py);
        }
        if (py + 1 - J.pix_y0 == strip || py + 1 == row1) {
            s = qvr__emit(&J, sink, user, py + 1 - J.pix_y0);
            if (s != QVR_OK) return s;
            J.pix_y0 = py + 1;
        }
    }
    return QVR_OK;
}

qvr_status qvr_render(const qvr_context *ctx, const qvr_camera *cam, qvr_sink_fn sink, void *user,
                      qvr_stats *stats)
{
    if (!ctx || !cam || !sink) return QVR_ERR_NULL;
    if (ctx->magic != QVR__MAGIC || !ctx->tf_ready) return QVR_ERR_STATE;
    return qvr_render_rows(ctx, cam, 0, ctx->cfg.height, ctx->worker_mem, ctx->worker_mem_size,
                           sink, user, stats);
}
