/*
 * stream.c - `qvr stream` (see stream.h).
 */
#include "video/stream.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

#include "video/animate.h"
#include "cli/cli.h"
#include "render/render_pool.h"
#include "render/scene.h"
#include "video/v4l2_out.h"
#include "video/yuv.h"

static volatile sig_atomic_t stop_signal;

static void on_stop(int sig) { stop_signal = sig; }

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* Sleeps until the monotonic time t (ns); returns early on a stop signal. */
static void sleep_until(int64_t t)
{
    struct timespec ts = {(time_t)(t / 1000000000), (long)(t % 1000000000)};
    while (!stop_signal && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

/* ---- rendering with one core context kept across frames, by the render pool ---- */

typedef struct {
    qvr_context *ctx;
    void *mem;
    size_t mem_size;
    pool *pool;         /* --threads workers on the one context (render_pool.h) */
    uint8_t *image;     /* whole frame in the core format, tightly packed */
    size_t row_bytes;
    uint32_t height;
    bool ready;         /* ctx initialised with the current voxels and TF */
    /* a mapping animation (ANIM_CHANGES_MAPPING): the context and the pool are for qcfg, the
     * scene's configuration with the QVR_PIXEL_SABELLA_Q format; the rays are cast once into
     * quantities, which every frame re-maps with its own mapping */
    qvr_render_config qcfg;
    qvr_sabella_q *quantities;
    bool cast;          /* quantities hold the scene's rays */
} renderer;

/* Renders frame f; changes (anim_changes) says what differs from the previous frame, so the
 * context is re-initialised only for new voxels, the TF rebuilt only for a new TF, and the
 * light grid of --scatter made again only for a new TF or, with a light fixed to the camera,
 * a new camera. */
static qvr_status render_frame(renderer *r, const scene_desc *f, int changes, qvr_stats *stats)
{
    qvr_status st = QVR_OK;
    const bool new_tf = !r->ready || changes >= 2;
    /* the configuration shaped for the pool's workers (a V-buffer's bands: pool_config) */
    const qvr_render_config cfg = pool_config(&f->cfg, pool_threads(r->pool));
    if (!r->ready || changes == 3) {
        st = qvr_init(r->ctx, r->mem, r->mem_size, &f->vol, &cfg);
        if (st == QVR_OK)
            st = scene_set_tf(r->ctx, f);
    } else if (changes == 2) {
        st = scene_set_tf(r->ctx, f);
    }
    if (st == QVR_OK && (new_tf || (changes == 1 && scene_light_follows_camera(f))))
        st = scene_light(r->ctx, f, &f->cam, NULL);
    if (st != QVR_OK)
        return st;
    r->ready = true;
    return pool_render(r->pool, r->ctx, &cfg, &f->cam, r->image, stats);
}

/* A frame of a mapping animation: casts the rays into quantities the first time (*cast_ms: the
 * cast's time, else untouched; the context was initialised with qcfg by stream_open, and a
 * mapping animation changes neither the volume, the TF nor the camera), then colours them with
 * the frame's mapping (*map_ms). */
static qvr_status map_frame(renderer *r, const scene_desc *f, double *cast_ms, double *map_ms)
{
    qvr_status st = QVR_OK;
    if (!r->cast) {
        const int64_t t0 = now_ns();
        st = pool_render(r->pool, r->ctx, &r->qcfg, &f->cam, r->quantities, NULL);
        if (st != QVR_OK)
            return st;
        *cast_ms = (double)(now_ns() - t0) / 1e6;
        r->cast = true;
    }
    const int64_t t1 = now_ns();
    st = qvr_sabella_remap(&f->cfg, r->quantities, (size_t)f->cfg.width * sizeof *r->quantities,
                           0, f->cfg.height, r->image, r->row_bytes);
    *map_ms = (double)(now_ns() - t1) / 1e6;
    return st;
}

/* Writes one frame file atomically (temporary name, then rename); written = frames so far,
 * for the message. */
static int write_frame_file(const char *dir, uint64_t k, const char *ext, const uint8_t *data,
                            size_t len, uint64_t written)
{
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/frame-%04llu.%s", dir, (unsigned long long)k, ext);
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        fprintf(stderr, "qvr stream: cannot create %s: %s (%llu frames written)\n", tmp,
                strerror(errno), (unsigned long long)written);
        return -1;
    }
    bool ok = fwrite(data, 1, len, f) == len;
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, path) != 0) {
        fprintf(stderr, "qvr stream: cannot write %s: %s (%llu frames written)\n", path,
                strerror(errno), (unsigned long long)written);
        remove(tmp);
        return -1;
    }
    return 0;
}

/* ---- open, loop, close ---- */

/* Everything one stream holds between stream_open and stream_close. */
struct stream_session {
    cli_options o;
    const cli_stream_opts *so;  /* &o.stream */
    scene_desc scene;
    bool have_scene;
    anim_state anim;
    bool have_anim;
    renderer rr;
    uint8_t *frame;             /* one frame in the device's pixel format */
    size_t frame_bytes;
    uint32_t bpl;
    int changes;
    v4l2o_device dev;
    /* what the loop measured, for the summary */
    int64_t t0, t_end;
    uint64_t written, dropped, late, rendered_n, over_slot;
    double render_sum_ms, render_max_ms;
    /* a mapping animation: the one cast and the re-maps */
    double cast_ms, map_sum_ms, map_max_ms;
};

/* Fails stream_open with one line (exit status 2). */
static int open_error(const char *msg)
{
    fputs("qvr stream: ", stderr);
    for (const char *c = msg; *c; c++) /* one line, whatever a quoted value holds */
        fputc((unsigned char)*c < 0x20 || *c == 0x7f ? '?' : *c, stderr);
    fputc('\n', stderr);
    return STREAM_EXIT_INPUT;
}

int stream_open(stream_session **out, int argc, char **argv)
{
    *out = NULL;
    stream_session *ss = calloc(1, sizeof *ss);
    if (!ss)
        return open_error("out of memory");
    ss->dev.fd = -1;
    *out = ss;
    cli_options *o = &ss->o;
    cli_stream_opts *so = &o->stream;
    ss->so = so;
    char err[512];
    cli_defaults(o);
    o->command = CLI_CMD_STREAM;
    for (int i = 2; i < argc;) {
        const char *arg = argv[i];
        int r = cli_parse_option(o, argc, argv, &i, err, sizeof err);
        if (r < 0)
            return open_error(err);
        if (r == 0) {
            snprintf(err, sizeof err, "unknown option %s (see qvr help stream)", arg);
            return open_error(err);
        }
    }
    if (!so->device && !so->dump_dir)
        return open_error("give --device /dev/videoN (or --dump-dir DIR to write the frames to "
                          "files)");
    o->format = yuv_pix_core_format(so->pix);
    if (cli_check(o, err, sizeof err) != 0)
        return open_error(err);
    if (yuv_check_size(so->pix, o->width, o->height, err, sizeof err) != 0)
        return open_error(err);
    /* Where the frames go is checked before anything is rendered. */
    struct stat st;
    if (so->dump_dir) {
        if (stat(so->dump_dir, &st) != 0) {
            snprintf(err, sizeof err, "--dump-dir %s: %s (the folder must exist)", so->dump_dir,
                     strerror(errno));
            return open_error(err);
        }
        if (!S_ISDIR(st.st_mode)) {
            snprintf(err, sizeof err, "--dump-dir %s: not a folder", so->dump_dir);
            return open_error(err);
        }
        if (access(so->dump_dir, W_OK | X_OK) != 0) {
            snprintf(err, sizeof err, "--dump-dir %s: cannot write there: %s", so->dump_dir,
                     strerror(errno));
            return open_error(err);
        }
    } else if (stat(so->device, &st) != 0) {
        snprintf(err, sizeof err, "--device %s: %s", so->device, strerror(errno));
        return open_error(err);
    } else if (!S_ISCHR(st.st_mode)) {
        snprintf(err, sizeof err, "--device %s: not a character device (a V4L2 device node is "
                 "one, e.g. /dev/video0)", so->device);
        return open_error(err);
    }
    if (!so->have_period)
        so->period = so->frames > 0 && so->frames <= 1000000 ? (uint32_t)so->frames : 120;
    if (so->dump_dir && so->frames == 0)
        so->frames = so->period;

    if (cli_make_scene(o, &ss->scene, err, sizeof err) != 0)
        return open_error(err);
    ss->have_scene = true;
    if (anim_init(&ss->anim, &ss->scene, so->anim, so->period, err, sizeof err) != 0)
        return open_error(err);
    ss->have_anim = true;
    const uint32_t w = o->width, h = o->height;
    ss->bpl = w * yuv_pix_bytes(so->pix);
    ss->frame_bytes = (size_t)ss->bpl * h;
    ss->changes = anim_changes(so->anim);

    renderer *rr = &ss->rr;
    rr->row_bytes = (size_t)w * qvr_pixel_bytes(ss->scene.cfg.format);
    rr->height = h;
    const bool mapping = ss->changes == ANIM_CHANGES_MAPPING;
    /* the configuration the context and the pool render with */
    rr->qcfg = ss->scene.cfg;
    if (mapping) {
        rr->qcfg.format = QVR_PIXEL_SABELLA_Q;
        rr->qcfg.sabella_map = QVR_SABELLA_MAP_NONE;
        rr->qcfg.sabella_mapping = NULL;
        rr->qcfg.dither = false;
        rr->quantities = calloc((size_t)w * h, sizeof *rr->quantities);
        if (!rr->quantities)
            return open_error("out of memory for the quantity buffer");
    }
    rr->qcfg = pool_config(&rr->qcfg, o->threads);
    rr->mem_size = qvr_mem_required(&ss->scene.vol, &rr->qcfg);
    if (rr->mem_size == 0)
        return open_error("the core refused the scene (qvr_mem_required: an invalid volume or "
                          "configuration)");
    rr->ctx = malloc(qvr_context_size());
    rr->mem = malloc(rr->mem_size);
    rr->image = malloc(rr->row_bytes * h);
    ss->frame = malloc(ss->frame_bytes);
    if (!rr->ctx || !rr->mem || !rr->image || !ss->frame)
        return open_error("out of memory for the frame and the core's working memory");
    /* The first frame's scene must be one the core accepts: a refusal is bad input. */
    qvr_status qs = qvr_init(rr->ctx, rr->mem, rr->mem_size, &ss->scene.vol, &rr->qcfg);
    if (qs == QVR_OK)
        qs = scene_set_tf(rr->ctx, &ss->scene); /* a 2D TF the core refuses is bad input too */
    if (qs != QVR_OK) {
        snprintf(err, sizeof err, "the core refused the scene: %s", qvr_status_str(qs));
        return open_error(err);
    }
    if (qs == QVR_OK && mapping) {
        /* every frame's mapping is valid (animate.h) if the given one is: a re-map of one row
         * of (zero) records refuses a configuration the core would, before anything is cast */
        qs = qvr_sabella_remap(&ss->scene.cfg, rr->quantities, (size_t)w * sizeof *rr->quantities,
                               0, 1, rr->image, rr->row_bytes);
    }
    if (qs != QVR_OK) {
        snprintf(err, sizeof err, "the core refused the scene: %s", qvr_status_str(qs));
        return open_error(err);
    }
    rr->pool = pool_create(&rr->qcfg, o->threads, err, sizeof err);
    if (!rr->pool)
        return open_error(err);
    if (so->device) {
        v4l2o_error e = v4l2o_open(&ss->dev, so->device, so->io, yuv_pix_fourcc(so->pix), w, h,
                                   ss->bpl, so->fps, (int)so->timeout_ms, err, sizeof err);
        if (e != V4L2O_OK)
            return open_error(err);
    }
    return STREAM_EXIT_OK;
}

int stream_loop(stream_session *ss)
{
    const cli_stream_opts *so = ss->so;
    renderer *rr = &ss->rr;
    char err[512];
    const uint32_t w = ss->o.width, h = ss->o.height;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop; /* no SA_RESTART: a signal interrupts the sleep at once */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN); /* a vanished consumer shows up as EPIPE, reported */

    const bool progress = so->device && !so->quiet && isatty(STDERR_FILENO);
    const double period_ns = 1e9 / so->fps;
    int64_t t0 = now_ns(), shift_ns = 0, last_progress = t0;
    ss->t0 = t0;
    uint64_t k = 0;
    int rc = STREAM_EXIT_OK;
    while (!stop_signal && (so->frames == 0 || ss->written < so->frames)) {
        /* frame k is due at t0 + k/F (+ the accumulated stretch in --late stretch) */
        int64_t due = t0 + shift_ns + (int64_t)llround((double)k * period_ns);
        int64_t start = now_ns();
        if (so->device && !so->late_stretch && start > due + (int64_t)period_ns) {
            /* More than a whole slot behind: skip the frames whose slots have passed. */
            uint64_t skip = (uint64_t)((double)(start - due) / period_ns);
            k += skip;
            ss->dropped += skip;
            due = t0 + (int64_t)llround((double)k * period_ns);
        }
        scene_desc f;
        anim_frame(&ss->anim, &ss->scene, k, &f);
        qvr_status st;
        if (ss->changes == ANIM_CHANGES_MAPPING) {
            double map_ms = 0.0;
            st = map_frame(rr, &f, &ss->cast_ms, &map_ms);
            ss->map_sum_ms += map_ms;
            if (map_ms > ss->map_max_ms)
                ss->map_max_ms = map_ms;
        } else {
            st = render_frame(rr, &f, ss->written == 0 ? 3 : ss->changes, NULL);
        }
        int64_t rendered = now_ns();
        double ms = (double)(rendered - start) / 1e6;
        ss->render_sum_ms += ms;
        ss->rendered_n++;
        if (ms * 1e6 > period_ns)
            ss->over_slot++;
        if (ms > ss->render_max_ms)
            ss->render_max_ms = ms;
        if (st != QVR_OK) {
            if (progress)
                fputc('\n', stderr);
            fprintf(stderr, "qvr stream: frame %llu: the core refused the animated scene: %s "
                    "(%llu frames written)\n", (unsigned long long)k, qvr_status_str(st),
                    (unsigned long long)ss->written);
            rc = STREAM_EXIT_RUNTIME;
            break;
        }
        yuv_convert(so->pix, rr->image, w, h, ss->frame);
        if (so->dump_dir) {
            if (write_frame_file(so->dump_dir, k, yuv_pix_name(so->pix), ss->frame,
                                 ss->frame_bytes, ss->written) != 0) {
                rc = STREAM_EXIT_RUNTIME;
                break;
            }
        } else {
            if (rendered > due) {
                ss->late++;
                if (so->late_stretch)
                    shift_ns += rendered - due; /* later frames keep their spacing */
            } else {
                sleep_until(due);
                if (stop_signal)
                    break;
            }
            if (v4l2o_write_frame(&ss->dev, ss->frame, ss->bpl, err, sizeof err) != V4L2O_OK) {
                if (progress)
                    fputc('\n', stderr);
                fprintf(stderr, "qvr stream: frame %llu: %s (%llu frames written)\n",
                        (unsigned long long)k, err, (unsigned long long)ss->written);
                rc = STREAM_EXIT_RUNTIME;
                break;
            }
        }
        ss->written++;
        k++;
        if (progress && now_ns() - last_progress > 500000000) {
            last_progress = now_ns();
            double el = (double)(last_progress - t0) / 1e9;
            fprintf(stderr, "\rqvr stream: %llu frames  %.1f fps  render %.1f ms  dropped %llu   ",
                    (unsigned long long)ss->written, el > 0 ? (double)ss->written / el : 0.0, ms,
                    (unsigned long long)ss->dropped);
        }
    }
    if (progress && rc == STREAM_EXIT_OK)
        fputc('\n', stderr);
    ss->t_end = now_ns();
    return rc;
}

void stream_print_summary(const stream_session *ss)
{
    const cli_stream_opts *so = ss->so;
    const uint32_t w = ss->o.width, h = ss->o.height;
    const double period_ns = 1e9 / so->fps;
    double el = (double)(ss->t_end - ss->t0) / 1e9;
    const char *why = stop_signal == SIGINT    ? ", stopped by SIGINT"
                      : stop_signal == SIGTERM ? ", stopped by SIGTERM"
                                               : "";
    double mean = ss->rendered_n ? ss->render_sum_ms / (double)ss->rendered_n : 0.0;
    /* a mapping animation: what a frame costs is its re-map; the rays were cast once */
    char cost[256] = "";
    if (ss->changes == ANIM_CHANGES_MAPPING) {
        const double map_mean = ss->rendered_n ? ss->map_sum_ms / (double)ss->rendered_n : 0.0;
        snprintf(cost, sizeof cost, "; rays cast once in %.2f ms, re-map mean %.3f ms, worst "
                 "%.3f ms (%.2f %% of the cast)", ss->cast_ms, map_mean, ss->map_max_ms,
                 ss->cast_ms > 0 ? 100.0 * map_mean / ss->cast_ms : 0.0);
    }
    if (so->dump_dir) {
        printf("qvr stream: %llu frames (%s %ux%u, --animate %s, period %u) written to %s%s; "
               "render mean %.2f ms, worst %.2f ms, %llu slower than the %.2f ms slot of "
               "--fps %g%s; threads %u\n",
               (unsigned long long)ss->written, yuv_pix_name(so->pix), w, h, anim_name(so->anim),
               so->period, so->dump_dir, why, mean, ss->render_max_ms,
               (unsigned long long)ss->over_slot, period_ns / 1e6, so->fps, cost,
               pool_threads(ss->rr.pool));
    } else {
        printf("qvr stream: %llu frames written to %s (%s %ux%u, %llu bytes each) in %.2f s "
               "(%.2f fps, target %.2f)%s; %llu dropped, %llu late%s; render mean %.2f ms, "
               "worst %.2f ms%s; threads %u\n",
               (unsigned long long)ss->written, so->device, yuv_pix_name(so->pix), w, h,
               (unsigned long long)ss->dev.frame_bytes, el,
               el > 0 ? (double)ss->written / el : 0.0, so->fps, why,
               (unsigned long long)ss->dropped, (unsigned long long)ss->late,
               so->late_stretch ? " (--late stretch: schedule shifted)" : " (--late drop)", mean,
               ss->render_max_ms, cost, pool_threads(ss->rr.pool));
    }
    fflush(stdout);
}

void stream_close(stream_session *ss)
{
    if (!ss)
        return;
    v4l2o_close(&ss->dev);
    pool_destroy(ss->rr.pool);
    free(ss->frame);
    free(ss->rr.image);
    free(ss->rr.quantities);
    free(ss->rr.mem);
    free(ss->rr.ctx);
    if (ss->have_anim)
        anim_free(&ss->anim);
    if (ss->have_scene)
        scene_free(&ss->scene);
    free(ss);
}

int stream_main(int argc, char **argv)
{
    stream_session *ss;
    int rc = stream_open(&ss, argc, argv);
    if (rc == STREAM_EXIT_OK) {
        rc = stream_loop(ss);
        if (rc == STREAM_EXIT_OK)
            stream_print_summary(ss); /* only after a success: an error has its own line */
    }
    stream_close(ss);
    return rc;
}
