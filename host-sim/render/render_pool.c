/*
 * render_pool.c - whole frames of one context rendered by N threads (see render_pool.h).
 */
#include "render/render_pool.h"
#include "render/strip_sink.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct {
    _Alignas(64) struct pool *pool;  /* own cache line: no false sharing of the stats */
    void *mem;                       /* this worker's qvr_render_rows() memory */
    qvr_stats stats;                 /* this frame's sum over the worker's chunks */
    qvr_status status;
    uint32_t fail_chunk;             /* the chunk that failed (status != QVR_OK) */
} pool_worker;

struct pool {
    uint32_t n;                      /* workers, the calling thread included */
    pool_worker *w;                  /* n of them */
    pthread_t *tid;                  /* n - 1 threads (workers 1..n-1) */
    uint32_t started;                /* threads created */
    size_t mem_size;                 /* bytes of each worker's memory */
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    uint64_t gen;                    /* frame generation: a new value starts the workers */
    uint32_t active;                 /* threads still working on this generation */
    bool quit;
    /* the frame being rendered (written before gen is raised under mu, then read only) */
    const qvr_context *ctx;
    const qvr_camera *cam;
    strip_image out;                 /* the whole frame, filled by strip_sink_copy */
    uint32_t chunk, nchunks;
    atomic_uint next;                /* the next chunk to hand out */
    atomic_bool abort;               /* a chunk failed: take no more */
};

uint32_t pool_default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        return 1;
    return n > POOL_MAX_THREADS ? POOL_MAX_THREADS : (uint32_t)n;
}

uint32_t pool_threads(const pool *p) { return p->n; }

static void stats_add(qvr_stats *a, const qvr_stats *b)
{
    a->rays_cast += b->rays_cast;
    a->pixels_skipped += b->pixels_skipped;
    a->samples += b->samples;
    a->cells_visited += b->cells_visited;
    a->blocks_leapt += b->blocks_leapt;
    a->rays_terminated_early += b->rays_terminated_early;
    a->pixels_interpolated += b->pixels_interpolated;
    a->splats += b->splats;
    a->splat_pixels += b->splat_pixels;
    a->nodes_visited += b->nodes_visited;
    a->voxels_skipped += b->voxels_skipped;
    a->sheets += b->sheets;
    a->bands += b->bands;
    a->gradients += b->gradients;
    a->shadow_samples += b->shadow_samples;
    a->pixel_tests += b->pixel_tests;
    a->fallback_rays += b->fallback_rays;
}

/* Takes chunks until none is left (or one failed). */
static void pool_run_chunks(pool *p, pool_worker *w)
{
    memset(&w->stats, 0, sizeof w->stats);
    w->status = QVR_OK;
    while (!atomic_load(&p->abort)) {
        unsigned c = atomic_fetch_add(&p->next, 1u);
        if (c >= p->nchunks)
            break;
        uint32_t row0 = c * p->chunk;
        uint32_t row1 = p->out.height - row0 > p->chunk ? row0 + p->chunk : p->out.height;
        /* zeroed: a core built without QVR_ENABLE_SHADE does not write its counters */
        qvr_stats cs = {0};
        qvr_status st = qvr_render_rows(p->ctx, p->cam, row0, row1, w->mem, p->mem_size,
                                        strip_sink_copy, &p->out, &cs);
        if (st != QVR_OK) {
            w->status = st;
            w->fail_chunk = c;
            atomic_store(&p->abort, true);
            break;
        }
        stats_add(&w->stats, &cs);
    }
}

static void *pool_thread(void *arg)
{
    pool_worker *w = arg;
    pool *p = w->pool;
    uint64_t seen = 0; /* the generation at pool_create; pool_render raises it */
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->quit && p->gen == seen)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit)
            break;
        seen = p->gen;
        pthread_mutex_unlock(&p->mu);
        pool_run_chunks(p, w);
        pthread_mutex_lock(&p->mu);
        if (--p->active == 0)
            pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

/* (Re)sizes every worker's memory; only while the threads wait. */
static int pool_size_mem(pool *p, size_t need)
{
    for (uint32_t i = 0; i < p->n; i++) {
        void *m = realloc(p->w[i].mem, need);
        if (!m)
            return -1;
        p->w[i].mem = m;
    }
    p->mem_size = need;
    return 0;
}

void pool_destroy(pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->mu);
    p->quit = true;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    for (uint32_t i = 0; i < p->started; i++)
        pthread_join(p->tid[i], NULL);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    pthread_mutex_destroy(&p->mu);
    if (p->w)
        for (uint32_t i = 0; i < p->n; i++)
            free(p->w[i].mem);
    free(p->w);
    free(p->tid);
    free(p);
}

pool *pool_create(const qvr_render_config *cfg, uint32_t threads, char *err, size_t errlen)
{
    if (threads < 1 || threads > POOL_MAX_THREADS) {
        snprintf(err, errlen, "threads %u: expected 1..%d", threads, POOL_MAX_THREADS);
        return NULL;
    }
    size_t need = qvr_worker_mem_required(cfg);
    if (need == 0) {
        snprintf(err, errlen, "the core refused the render configuration");
        return NULL;
    }
    pool *p = calloc(1, sizeof *p);
    if (!p) {
        snprintf(err, errlen, "out of memory for the render pool");
        return NULL;
    }
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    atomic_init(&p->next, 0u);
    atomic_init(&p->abort, false);
    p->n = threads;
    size_t wbytes = ((sizeof(pool_worker) * threads + 63) / 64) * 64;
    p->w = aligned_alloc(64, wbytes);
    p->tid = calloc(threads, sizeof *p->tid);
    if (!p->w || !p->tid) {
        free(p->w);
        p->w = NULL;
        pool_destroy(p);
        snprintf(err, errlen, "out of memory for the render pool");
        return NULL;
    }
    memset(p->w, 0, wbytes);
    for (uint32_t i = 0; i < threads; i++)
        p->w[i].pool = p;
    if (pool_size_mem(p, need) != 0) {
        pool_destroy(p);
        snprintf(err, errlen, "out of memory for the workers' strip buffers");
        return NULL;
    }
    for (uint32_t i = 1; i < threads; i++) {
        int e = pthread_create(&p->tid[i - 1], NULL, pool_thread, &p->w[i]);
        if (e != 0) {
            pool_destroy(p);
            snprintf(err, errlen, "cannot start render thread %u of %u: %s", i + 1, threads,
                     strerror(e));
            return NULL;
        }
        p->started++;
    }
    return p;
}

/* Chunk height: a multiple of the row granule, of the strip height when that stays small, and
 * about four chunks per worker for load balance. The object-order methods (the splatters, the
 * V-buffer) traverse the volume once per row range, so they get one chunk per worker; the
 * V-buffer's a multiple of its band height, so that the bands, and with them its counters, are
 * those of one worker whatever the number of workers. */
uint32_t pool_chunk_rows(const qvr_render_config *cfg, uint32_t n)
{
    n = n < 1 ? 1 : n;
    if (cfg->method == QVR_METHOD_SPLAT || cfg->method == QVR_METHOD_HSPLAT)
        return (uint32_t)((cfg->height + n - 1) / n);
    if (cfg->method == QVR_METHOD_VBUFFER) {
        const uint32_t rows = (uint32_t)((cfg->height + n - 1) / n), band = cfg->vbuffer_rows;
        return band ? (rows + band - 1) / band * band : rows;
    }
    uint32_t g = qvr_row_granule(cfg);
    uint32_t base = g;
    uint32_t s = cfg->strip_rows;
    if (s > 0 && s <= 256) {
        uint32_t a = g, b = s; /* lcm(g, s) = g * s / gcd(g, s) */
        while (b) {
            uint32_t t = a % b;
            a = b;
            b = t;
        }
        uint64_t l = (uint64_t)g / a * s;
        if (l <= 256)
            base = (uint32_t)l;
    }
    uint64_t k = cfg->height / ((uint64_t)base * n * 4);
    return base * (k > 1 ? (uint32_t)k : 1u);
}

qvr_render_config pool_config(const qvr_render_config *cfg, uint32_t threads)
{
    qvr_render_config c = *cfg;
    /* a V-buffer band of 0 rows is a chunk's whole row range, but the core sizes the worker
     * memory for the whole frame: with several workers, each would hold the frame's pixels */
    if (c.method == QVR_METHOD_VBUFFER && c.vbuffer_rows == 0 && threads > 1)
        c.vbuffer_rows = pool_chunk_rows(&c, threads);
    return c;
}

qvr_status pool_render(pool *p, const qvr_context *ctx, const qvr_render_config *cfg,
                       const qvr_camera *cam, void *image, qvr_stats *stats)
{
    if (!p || !ctx || !cfg || !cam || !image)
        return QVR_ERR_NULL;
    size_t need = qvr_worker_mem_required(cfg);
    if (need == 0)
        return QVR_ERR_PARAM;
    if (need > p->mem_size && pool_size_mem(p, need) != 0)
        return QVR_ERR_MEM;
    p->ctx = ctx;
    p->cam = cam;
    p->out.image = image;
    p->out.row_bytes = (size_t)cfg->width * qvr_pixel_bytes(cfg->format);
    p->out.height = cfg->height;
    p->chunk = pool_chunk_rows(cfg, p->n);
    p->nchunks = (cfg->height + p->chunk - 1) / p->chunk;
    atomic_store(&p->next, 0u);
    atomic_store(&p->abort, false);
    if (p->n > 1) {
        pthread_mutex_lock(&p->mu);
        p->active = p->n - 1;
        p->gen++;
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->mu);
    }
    pool_run_chunks(p, &p->w[0]);
    if (p->n > 1) {
        pthread_mutex_lock(&p->mu);
        while (p->active > 0)
            pthread_cond_wait(&p->done, &p->mu);
        pthread_mutex_unlock(&p->mu);
    }
    qvr_stats sum;
    memset(&sum, 0, sizeof sum);
    qvr_status st = QVR_OK;
    uint32_t first_fail = UINT32_MAX;
    for (uint32_t i = 0; i < p->n; i++) {
        stats_add(&sum, &p->w[i].stats);
        if (p->w[i].status != QVR_OK && p->w[i].fail_chunk < first_fail) {
            first_fail = p->w[i].fail_chunk;
            st = p->w[i].status;
        }
    }
    if (stats)
        *stats = sum;
    return st;
}
