/*
 * render_pool.h - renders whole frames of one core context with N threads (prefix pool_).
 *
 * The frame's rows are cut into chunks whose height is a multiple of qvr_row_granule(cfg) and of
 * cfg.strip_rows (when that stays small), and N workers take chunks in order from an atomic
 * counter; each renders its chunk with qvr_render_rows() into its own worker memory
 * (qvr_worker_mem_required() bytes) and its own qvr_stats, and its sink copies the strips into
 * the caller's whole-image buffer (chunks are disjoint rows: no lock). The context is shared and
 * only read. The core gives the same bytes for any split, so the image does not depend on N.
 *
 * With N = 1 no thread is created: pool_render() renders in the calling thread. With N > 1 the
 * calling thread is worker 0 and N - 1 threads wait between frames (created once).
 */
#ifndef QVR_HOST_RENDER_POOL_H
#define QVR_HOST_RENDER_POOL_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

#define POOL_MAX_THREADS 256

typedef struct pool pool;

/** The default worker count: the online CPUs (sysconf), clamped to 1..POOL_MAX_THREADS. */
uint32_t pool_default_threads(void);

/**
 * A pool of `threads` workers (1..POOL_MAX_THREADS) for frames of configuration cfg (its worker
 * memory is sized from cfg). NULL with one line in err on failure.
 */
pool *pool_create(const qvr_render_config *cfg, uint32_t threads, char *err, size_t errlen);

/** The number of workers. */
uint32_t pool_threads(const pool *p);

/**
 * Renders one whole frame: ctx must be initialised (qvr_init, qvr_set_tf or qvr_set_tf2d, and
 * qvr_light_volume for this camera with cfg.scatter) with cfg, the configuration the pool was
 * created for (same size, format, strip rows and refinement). image:
 * width * height * qvr_pixel_bytes(format) bytes, rows top-down, tightly packed. stats (may be
 * NULL): the sum over the workers. Returns QVR_OK or the first failing chunk's status.
 */
qvr_status pool_render(pool *p, const qvr_context *ctx, const qvr_render_config *cfg,
                       const qvr_camera *cam, void *image, qvr_stats *stats);

/**
 * The configuration to initialise the context and the pool with for `threads` workers: cfg,
 * except that a V-buffer band of 0 rows (a worker's whole chunk) becomes the chunk's height,
 * so that each worker's memory (qvr_worker_mem_required: QVR_VBUFFER_PIXEL_BYTES per band pixel)
 * holds its chunk's rows rather than the whole frame's. The image is the same.
 */
qvr_render_config pool_config(const qvr_render_config *cfg, uint32_t threads);

/** The rows of the chunks pool_render hands out to n workers for frames of cfg. */
uint32_t pool_chunk_rows(const qvr_render_config *cfg, uint32_t n);

/** Stops and joins the threads and frees the pool; NULL is fine. */
void pool_destroy(pool *p);

#endif
