/*
 * test_render_util.h - helpers for the tests that render through the public API
 * (tests/test_composite.c, tests/test_render.c): rendering into a buffer through the strip sink
 * (checking the sink protocol on the way), and the camera of qvr.h recomputed in double.
 */
#ifndef QVR_TEST_RENDER_UTIL_H
#define QVR_TEST_RENDER_UTIL_H

#include "test_common.h"

#include <math.h>
#include <string.h>

#include "qvr.h"

typedef struct {
    uint8_t *pixels;      /* width*height*bpp, rows top-down, tightly packed */
    uint32_t width, height, bpp, strip_rows;
    uint32_t next_row;    /* the sink protocol: strips in order, top first */
    uint32_t strips;
    int abort_after;      /* > 0: return false on that strip (tests QVR_ERR_SINK_ABORT) */
    bool protocol_error;
    char msg[160];
} test_sink;

static inline bool test_sink_fn(void *user, uint32_t y0, uint32_t rows, const void *pixels,
                         size_t stride_bytes)
{
    test_sink *s = user;
    s->strips++;
    bool last = y0 + rows == s->height;
    if (y0 != s->next_row || rows == 0 || y0 + rows > s->height ||
        (!last && rows != s->strip_rows) || rows > s->strip_rows ||
        stride_bytes < (size_t)s->width * s->bpp || pixels == NULL) {
        if (!s->protocol_error)
            snprintf(s->msg, sizeof s->msg, "sink got y0 %u rows %u stride %zu (expected y0 %u, "
                     "strip %u, height %u)", y0, rows, stride_bytes, s->next_row, s->strip_rows,
                     s->height);
        s->protocol_error = true;
        return false;
    }
    for (uint32_t r = 0; r < rows; r++)
        memcpy(s->pixels + ((size_t)(y0 + r) * s->width) * s->bpp,
               (const uint8_t *)pixels + r * stride_bytes, (size_t)s->width * s->bpp);
    s->next_row = y0 + rows;
    if (s->abort_after > 0 && (int)s->strips == s->abort_after) return false;
    return true;
}

/* Renders one frame; returns the status; on QVR_OK *out is a malloc'd image (caller frees). The
 * sink protocol (strip order, sizes, stride) is asserted. */
static inline qvr_status test_render(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                              const qvr_camera *cam, const qvr_render_config *cfg, void **out,
                              qvr_stats *stats)
{
    *out = NULL;
    size_t need = qvr_mem_required(vol, cfg);
    if (need == 0) return QVR_ERR_PARAM;
    void *mem = malloc(need);
    qvr_context *ctx = malloc(qvr_context_size());
    assert_non_null(mem);
    assert_non_null(ctx);
    qvr_status st = qvr_init(ctx, mem, need, vol, cfg);
    if (st == QVR_OK) st = qvr_set_tf(ctx, tf, tf_n);
    test_sink s;
    memset(&s, 0, sizeof s);
    s.width = cfg->width;
    s.height = cfg->height;
    s.bpp = qvr_pixel_bytes(cfg->format);
    s.strip_rows = cfg->strip_rows;
    s.pixels = calloc((size_t)cfg->width * cfg->height, s.bpp ? s.bpp : 1);
    assert_non_null(s.pixels);
    if (st == QVR_OK) st = qvr_render(ctx, cam, test_sink_fn, &s, stats);
    free(mem);
    free(ctx);
    if (s.protocol_error) fail_msg("%s", s.msg);
    if (st == QVR_OK && s.next_row != cfg->height)
        fail_msg("qvr_render returned OK after %u of %u rows", s.next_row, cfg->height);
    if (st != QVR_OK) {
        free(s.pixels);
        return st;
    }
    *out = s.pixels;
    return st;
}

/* ---- the camera of qvr.h in double ---------------------------------------------------------- */

typedef struct {
    double eye[3], fwd[3], right[3], up[3];
    double half_w, half_h; /* ortho: half extents in world units; persp: tan(fov/2)*aspect, tan */
    bool persp;
    uint32_t W, H;
} test_cam;

static inline double vol_radius(const qvr_volume *v)
{
    double e[3] = {(v->nx - 1.0) * v->spacing[0] / 65536.0, (v->ny - 1.0) * v->spacing[1] / 65536.0,
                   (v->nz - 1.0) * v->spacing[2] / 65536.0};
    double r = 0.5 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (r == 0) {
        double m = fmax(v->spacing[0], fmax(v->spacing[1], v->spacing[2])) / 65536.0;
        r = 0.5 * m;
    }
    return r;
}

static inline void test_cam_setup(test_cam *c, const qvr_volume *v, const qvr_camera *q, uint32_t W,
                           uint32_t H)
{
    const double deg = M_PI / 180.0;
    double R = vol_radius(v);
    double a = q->azimuth_deg / 65536.0 * deg, e = q->elevation_deg / 65536.0 * deg;
    double fov = (q->fov_deg ? q->fov_deg / 65536.0 : 30.0) * deg;
    c->persp = q->projection == QVR_PERSPECTIVE;
    double d = q->distance_r ? q->distance_r / 65536.0 : c->persp ? 1.0 / sin(fov / 2) : 2.0;
    d *= R;
    double eye[3] = {d * cos(e) * sin(a), -d * cos(e) * cos(a), d * sin(e)};
    double len = sqrt(eye[0] * eye[0] + eye[1] * eye[1] + eye[2] * eye[2]);
    for (int k = 0; k < 3; k++) c->eye[k] = eye[k], c->fwd[k] = -eye[k] / len;
    /* right = normalize(forward x Z) = normalize(fy, -fx, 0) */
    double rx = c->fwd[1], ry = -c->fwd[0];
    double rl = sqrt(rx * rx + ry * ry);
    if (rl < 1e-12) rx = cos(a), ry = sin(a), rl = 1;
    c->right[0] = rx / rl, c->right[1] = ry / rl, c->right[2] = 0;
    /* up = right x forward */
    c->up[0] = c->right[1] * c->fwd[2] - c->right[2] * c->fwd[1];
    c->up[1] = c->right[2] * c->fwd[0] - c->right[0] * c->fwd[2];
    c->up[2] = c->right[0] * c->fwd[1] - c->right[1] * c->fwd[0];
    c->W = W, c->H = H;
    if (c->persp) {
        c->half_h = tan(fov / 2);
        c->half_w = c->half_h * W / H;
    } else {
        double hv = (q->view_height_r ? q->view_height_r / 65536.0 : 2.0) * R;
        c->half_h = hv / 2;
        c->half_w = hv / 2 * W / H;
    }
}

/* The ray of pixel (px + dx, py + dy) (dx, dy: sub-pixel offsets, 0 = the pixel centre). */
static inline void test_cam_ray(const test_cam *c, double px, double py, double o[3], double d[3])
{
    double u = 2 * (px + 0.5) / c->W - 1, v = 1 - 2 * (py + 0.5) / c->H;
    for (int k = 0; k < 3; k++) {
        if (c->persp) {
            o[k] = c->eye[k];
            d[k] = c->fwd[k] + u * c->half_w * c->right[k] + v * c->half_h * c->up[k];
        } else {
            o[k] = c->eye[k] + u * c->half_w * c->right[k] + v * c->half_h * c->up[k];
            d[k] = c->fwd[k];
        }
    }
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int k = 0; k < 3; k++) d[k] /= l;
}

/* Chord of the ray o + t d (|d| = 1) through the box |x_k| <= h_k: its length (0 if it misses)
 * and entry parameter. */
static inline double box_chord(const double o[3], const double d[3], const double h[3], double *t_in)
{
    double lo = -INFINITY, hi = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (fabs(d[k]) < 1e-15) {
            if (fabs(o[k]) > h[k]) return 0;
            continue;
        }
        double t0 = (-h[k] - o[k]) / d[k], t1 = (h[k] - o[k]) / d[k];
        if (t0 > t1) {
            double s = t0;
            t0 = t1;
            t1 = s;
        }
        lo = fmax(lo, t0);
        hi = fmin(hi, t1);
    }
    if (t_in) *t_in = lo;
    return hi > lo ? hi - lo : 0;
}

static inline void vol_half_extent(const qvr_volume *v, double h[3])
{
    h[0] = (v->nx - 1.0) * v->spacing[0] / 65536.0 / 2;
    h[1] = (v->ny - 1.0) * v->spacing[1] / 65536.0 / 2;
    h[2] = (v->nz - 1.0) * v->spacing[2] / 65536.0 / 2;
}

static inline double min_spacing(const qvr_volume *v)
{
    return fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2])) / 65536.0;
}

static inline qvr_tf_point tf_point(double value, double r, double g, double b, double a)
{
    qvr_tf_point p;
    p.value = (uint32_t)llround(value * 256.0);
    p.r = (uint32_t)llround(r * 65536.0);
    p.g = (uint32_t)llround(g * 65536.0);
    p.b = (uint32_t)llround(b * 65536.0);
    p.a = (uint32_t)llround(a * 65536.0);
    return p;
}

/* A sink for qvr_render_rows that copies each strip into a whole-frame image (rows in any
 * order, any number of calls): img holds width x height pixels of bpp bytes. */
typedef struct {
    uint8_t *img;
    uint32_t width, bpp;
} test_rows_sink;

static inline bool test_rows_sink_fn(void *user, uint32_t y0, uint32_t rows, const void *pixels, size_t stride)
{
    test_rows_sink *s = user;
    for (uint32_t r = 0; r < rows; r++)
        memcpy(s->img + (size_t)(y0 + r) * s->width * s->bpp, (const uint8_t *)pixels + r * stride,
               (size_t)s->width * s->bpp);
    return true;
}

#endif
