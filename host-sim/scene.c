/*
 * scene.c - the scene description shared by the core and the reference (see scene.h).
 */
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int scene_to_q16(double x, qvr_q16 *out)
{
    if (!isfinite(x))
        return -1;
    double q = floor(x * 65536.0 + 0.5); /* round half up, once */
    if (q < (double)INT32_MIN || q > (double)INT32_MAX)
        return -1;
    *out = (qvr_q16)q;
    return 0;
}

double scene_radius(const qvr_volume *vol)
{
    const uint32_t n[3] = {vol->nx, vol->ny, vol->nz};
    double sum = 0.0, smax = 0.0;
    for (int a = 0; a < 3; a++) {
        double s = vol->spacing[a] / 65536.0;
        double len = (n[a] > 0 ? (double)(n[a] - 1) : 0.0) * s;
        sum += len * len;
        if (s > smax)
            smax = s;
    }
    double r = 0.5 * sqrt(sum);
    return r > 0.0 ? r : 0.5 * smax; /* a single voxel: half the largest spacing (qvr.h) */
}

void scene_free(qvr_scene *s)
{
    if (!s)
        return;
    free(s->voxel_storage);
    s->voxel_storage = NULL;
    s->vol.voxels = NULL;
}

typedef struct {
    uint8_t *out;
    size_t row_bytes;
    uint32_t height;
} strip_copy;

/* Copies each strip into the whole-image buffer (tightly packed rows). */
static bool copy_strip(void *user, uint32_t y0, uint32_t rows, const void *pixels,
                       size_t stride_bytes)
{
    strip_copy *sc = user;
    if (y0 > sc->height || rows > sc->height - y0 || stride_bytes < sc->row_bytes)
        return false;
    for (uint32_t r = 0; r < rows; r++)
        memcpy(sc->out + (size_t)(y0 + r) * sc->row_bytes,
               (const uint8_t *)pixels + (size_t)r * stride_bytes, sc->row_bytes);
    return true;
}

qvr_status scene_render_core(const qvr_scene *s, void *out, qvr_stats *stats)
{
    size_t mem_size = qvr_mem_required(&s->vol, &s->cfg);
    if (mem_size == 0) {
        /* Invalid arguments: let qvr_init name the problem. */
        qvr_status st = qvr_volume_check(&s->vol);
        if (st != QVR_OK)
            return st;
    }
    qvr_context *ctx = malloc(qvr_context_size());
    void *mem = malloc(mem_size ? mem_size : 1);
    qvr_status st = QVR_ERR_MEM;
    if (ctx && mem) {
        st = qvr_init(ctx, mem, mem_size, &s->vol, &s->cfg);
        if (st == QVR_OK)
            st = qvr_set_tf(ctx, s->tf, s->tf_n);
        if (st == QVR_OK) {
            strip_copy sc = {out, (size_t)s->cfg.width * qvr_pixel_bytes(s->cfg.format),
                             s->cfg.height};
            st = qvr_render(ctx, &s->cam, copy_strip, &sc, stats);
        }
    }
    free(mem);
    free(ctx);
    return st;
}
