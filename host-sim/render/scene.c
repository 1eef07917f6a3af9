/*
 * scene.c - the scene description shared by the core and the reference (see scene.h).
 */
#include "render/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "render/render_pool.h"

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

void scene_free(scene_desc *s)
{
    if (!s)
        return;
    free(s->voxel_storage);
    s->voxel_storage = NULL;
    s->vol.voxels = NULL;
    free(s->tf2d_storage);
    s->tf2d_storage = NULL;
    s->tf2d.rgba = NULL;
}

qvr_status scene_set_tf(qvr_context *ctx, const scene_desc *s)
{
    return s->cfg.tf2d ? qvr_set_tf2d(ctx, &s->tf2d) : qvr_set_tf(ctx, s->tf, s->tf_n);
}

qvr_status scene_light(qvr_context *ctx, const scene_desc *s, const qvr_camera *cam,
                       qvr_stats *stats)
{
    return s->cfg.scatter ? qvr_light_volume(ctx, cam, stats) : QVR_OK;
}

bool scene_light_follows_camera(const scene_desc *s)
{
    if (!s->cfg.scatter)
        return false;
    for (uint32_t k = 0; k < s->cfg.light_count && k < QVR_MAX_LIGHTS; k++)
        if (!s->cfg.lights[k].world)
            return true;
    return false;
}

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

qvr_status scene_render_core(const scene_desc *s, void *out, qvr_stats *stats)
{
    return scene_render_run(s, out, stats, NULL);
}

qvr_status scene_render_run(const scene_desc *s, void *out, qvr_stats *stats, scene_run *run)
{
    const uint32_t threads = run && run->threads ? run->threads : 1;
    const uint32_t repeat = run && run->repeat ? run->repeat : 1;
    /* the scene's configuration, its working memory shaped for the workers (pool_config) */
    const qvr_render_config cfg = pool_config(&s->cfg, threads);
    size_t mem_size = qvr_mem_required(&s->vol, &cfg);
    if (mem_size == 0) {
        /* Invalid arguments: let qvr_init name the problem. */
        qvr_status st = qvr_volume_check(&s->vol);
        if (st != QVR_OK)
            return st;
    }
    qvr_context *ctx = malloc(qvr_context_size());
    void *mem = malloc(mem_size ? mem_size : 1);
    double *ms = malloc(repeat * sizeof *ms);
    pool *p = NULL;
    qvr_status st = QVR_ERR_MEM;
    if (ctx && mem && ms) {
        double t0 = now_ms();
        st = qvr_init(ctx, mem, mem_size, &s->vol, &cfg);
        double tinit = now_ms();
        if (st == QVR_OK)
            st = scene_set_tf(ctx, s);
        double t1 = now_ms();
        /* The camera is the same for every repeat: one grid serves them all. */
        qvr_stats light = {0};
        if (st == QVR_OK)
            st = scene_light(ctx, s, &s->cam, &light);
        double t2 = now_ms();
        if (run) {
            run->setup_ms = t2 - t0;
            run->set_tf_ms = t1 - tinit;
            run->mem_bytes = mem_size;
        }
        if (st == QVR_OK) {
            char err[256];
            p = pool_create(&cfg, threads, err, sizeof err);
            if (!p)
                st = QVR_ERR_MEM;
        }
        for (uint32_t k = 0; st == QVR_OK && k < repeat; k++) {
            double a = now_ms();
            st = pool_render(p, ctx, &cfg, &s->cam, out, stats);
            ms[k] = now_ms() - a;
        }
        if (st == QVR_OK && stats)
            stats->shadow_samples = light.shadow_samples;
        if (st == QVR_OK && run) {
            qsort(ms, repeat, sizeof *ms, cmp_double);
            run->render_ms_median =
                repeat % 2 ? ms[repeat / 2] : 0.5 * (ms[repeat / 2 - 1] + ms[repeat / 2]);
        }
    }
    pool_destroy(p);
    free(ms);
    free(mem);
    free(ctx);
    return st;
}
