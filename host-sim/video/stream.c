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
#include <unistd.h>

#include "video/animate.h"
#include "cli/cli.h"
#include "render/render_pool.h"
#include "render/scene.h"
#include "video/v4l2_out.h"
#include "video/yuv.h"

static volatile sig_atomic_t stop_signal;

static void on_stop(int sig) { stop_signal = sig; }

static int usage_error(const char *msg)
{
    fprintf(stderr, "qvr stream: %s\n", msg);
    return 2;
}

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
} renderer;

/* Renders frame f; changes (anim_changes) says what differs from the previous frame, so the
 * context is re-initialised only for new voxels and the TF rebuilt only for a new TF. */
static qvr_status render_frame(renderer *r, const scene_desc *f, int changes, qvr_stats *stats)
{
    qvr_status st = QVR_OK;
    if (!r->ready || changes == 3) {
        st = qvr_init(r->ctx, r->mem, r->mem_size, &f->vol, &f->cfg);
        if (st == QVR_OK)
            st = qvr_set_tf(r->ctx, f->tf, f->tf_n);
    } else if (changes == 2) {
        st = qvr_set_tf(r->ctx, f->tf, f->tf_n);
    }
    if (st != QVR_OK)
        return st;
    r->ready = true;
    return pool_render(r->pool, r->ctx, &f->cfg, &f->cam, r->image, stats);
}

/* ---- options ---- */

typedef struct {
    const char *device, *dump_dir;
    double fps;
    uint64_t frames;
    uint32_t period;
    bool have_period;
    anim_kind anim;
    yuv_pix pix;
    bool stretch;
    int timeout_ms;
    bool quiet;
    v4l2o_io io;
} stream_opts;

static int parse_u64(const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    if (!s || *s < '0' || *s > '9')
        return -1;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end)
        return -1;
    *out = v;
    return 0;
}

/* Parses one of stream's own options at argv[*i]: 1 = taken, 0 = not ours, -1 = bad (message
 * printed). Accepts --opt VALUE and --opt=VALUE. */
static int parse_stream_option(stream_opts *so, int argc, char **argv, int *i)
{
    static const char *const names[] = {"--device", "--dump-dir", "--fps",   "--frames",
                                        "--period", "--animate",  "--pix",   "--late",
                                        "--timeout", "--io"};
    const char *arg = argv[*i];
    if (!strcmp(arg, "--quiet")) {
        so->quiet = true;
        (*i)++;
        return 1;
    }
    const char *name = NULL, *val = NULL;
    for (size_t n = 0; n < sizeof names / sizeof names[0]; n++) {
        size_t len = strlen(names[n]);
        if (!strncmp(arg, names[n], len) && (arg[len] == '\0' || arg[len] == '=')) {
            name = names[n];
            if (arg[len] == '=') {
                val = arg + len + 1;
                (*i)++;
            } else {
                if (*i + 1 >= argc) {
                    fprintf(stderr, "qvr stream: %s needs a value\n", name);
                    return -1;
                }
                val = argv[*i + 1];
                *i += 2;
            }
            break;
        }
    }
    if (!name)
        return 0;
    uint64_t u;
    if (!strcmp(name, "--device")) {
        so->device = val;
    } else if (!strcmp(name, "--dump-dir")) {
        so->dump_dir = val;
    } else if (!strcmp(name, "--fps")) {
        char *end;
        so->fps = strtod(val, &end);
        if (*end || !(so->fps >= 0.1 && so->fps <= 1000)) {
            fprintf(stderr, "qvr stream: --fps '%s': give a rate from 0.1 to 1000\n", val);
            return -1;
        }
    } else if (!strcmp(name, "--frames")) {
        if (parse_u64(val, &so->frames) != 0) {
            fprintf(stderr, "qvr stream: --frames '%s': give a whole number (0 = no limit)\n", val);
            return -1;
        }
    } else if (!strcmp(name, "--period")) {
        if (parse_u64(val, &u) != 0 || u < 1 || u > 1000000) {
            fprintf(stderr, "qvr stream: --period '%s': give 1 to 1000000 frames\n", val);
            return -1;
        }
        so->period = (uint32_t)u;
        so->have_period = true;
    } else if (!strcmp(name, "--animate")) {
        if (anim_parse(val, &so->anim) != 0) {
            fprintf(stderr, "qvr stream: --animate '%s': choose one of %s\n", val, ANIM_NAMES);
            return -1;
        }
    } else if (!strcmp(name, "--pix")) {
        if (yuv_pix_parse(val, &so->pix) != 0) {
            fprintf(stderr, "qvr stream: --pix '%s': choose one of %s\n", val, YUV_PIX_NAMES);
            return -1;
        }
    } else if (!strcmp(name, "--late")) {
        if (!strcmp(val, "drop"))
            so->stretch = false;
        else if (!strcmp(val, "stretch"))
            so->stretch = true;
        else {
            fprintf(stderr, "qvr stream: --late '%s': choose drop or stretch\n", val);
            return -1;
        }
    } else if (!strcmp(name, "--io")) {
        if (v4l2o_io_parse(val, &so->io) != 0) {
            fprintf(stderr, "qvr stream: --io '%s': choose auto, write or mmap\n", val);
            return -1;
        }
    } else if (!strcmp(name, "--timeout")) {
        if (parse_u64(val, &u) != 0 || u < 1 || u > 600000) {
            fprintf(stderr, "qvr stream: --timeout '%s': give 1 to 600000 ms\n", val);
            return -1;
        }
        so->timeout_ms = (int)u;
    }
    return 1;
}

/* Writes one frame file atomically (temporary name, then rename). */
static int write_frame_file(const char *dir, uint64_t k, const char *ext, const uint8_t *data,
                            size_t len)
{
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/frame-%04llu.%s", dir, (unsigned long long)k, ext);
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        fprintf(stderr, "qvr stream: cannot create %s: %s\n", tmp, strerror(errno));
        return -1;
    }
    bool ok = fwrite(data, 1, len, f) == len;
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, path) != 0) {
        fprintf(stderr, "qvr stream: cannot write %s: %s\n", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

int stream_main(int argc, char **argv)
{
    stream_opts so = {.fps = 30, .anim = ANIM_ORBIT, .pix = YUV_PIX_YUYV, .timeout_ms = 2000};
    cli_options o;
    char err[512];
    cli_defaults(&o);
    bool saw_volume = false, saw_demo = false, saw_format = false;
    for (int i = 2; i < argc;) {
        const char *arg = argv[i];
        int r = parse_stream_option(&so, argc, argv, &i);
        if (r < 0)
            return 2;
        if (r > 0)
            continue;
        saw_volume |= strncmp(arg, "--volume", 8) == 0;
        saw_demo |= strncmp(arg, "--demo", 6) == 0;
        saw_format |= strncmp(arg, "--format", 8) == 0;
        r = cli_parse_option(&o, argc, argv, &i, err, sizeof err);
        if (r < 0)
            return usage_error(err);
        if (r == 0) {
            snprintf(err, sizeof err, "unknown option %s (see qvr help)", arg);
            return usage_error(err);
        }
    }
    if (saw_volume && saw_demo)
        return usage_error("give either --volume or --demo, not both");
    if (saw_format)
        return usage_error("--format does not apply to qvr stream: --pix chooses the pixel format");
    if (o.out_png || o.out_raw16 || o.stats || o.stats_json)
        return usage_error("-o, --raw16, --stats and --stats-json apply to qvr render, not stream");
    if (o.have_tolerance)
        return usage_error("--tolerance applies to qvr reference only");
    if (o.have_repeat)
        return usage_error("--repeat applies to qvr render only (qvr stream renders --frames N)");
    if (!so.device == !so.dump_dir)
        return usage_error("give --device /dev/videoN (or --dump-dir DIR to write the frames "
                           "to files), exactly one of them");
    o.format = yuv_pix_core_format(so.pix);
    if (cli_check(&o, err, sizeof err) != 0)
        return usage_error(err);
    if (yuv_check_size(so.pix, o.width, o.height, err, sizeof err) != 0)
        return usage_error(err);
    if (!so.have_period)
        so.period = so.frames > 0 && so.frames <= 1000000 ? (uint32_t)so.frames : 120;
    if (so.dump_dir && so.frames == 0)
        so.frames = so.period;

    scene_desc scene;
    if (cli_make_scene(&o, &scene, err, sizeof err) != 0)
        return usage_error(err);
    anim_state anim;
    if (anim_init(&anim, &scene, so.anim, so.period, err, sizeof err) != 0) {
        scene_free(&scene);
        return usage_error(err);
    }
    const uint32_t w = o.width, h = o.height;
    const uint32_t bpl = w * yuv_pix_bytes(so.pix);
    const size_t frame_bytes = (size_t)bpl * h;
    const int changes = anim_changes(so.anim);

    renderer rr = {0};
    rr.row_bytes = (size_t)w * qvr_pixel_bytes(scene.cfg.format);
    rr.height = h;
    rr.mem_size = qvr_mem_required(&scene.vol, &scene.cfg);
    rr.ctx = malloc(qvr_context_size());
    rr.mem = malloc(rr.mem_size ? rr.mem_size : 1);
    rr.image = malloc(rr.row_bytes * h);
    uint8_t *frame = malloc(frame_bytes);
    int rc = 0;
    v4l2o_device dev = {.fd = -1};
    if (!rr.ctx || !rr.mem || !rr.image || !frame || rr.mem_size == 0) {
        fprintf(stderr, "qvr stream: %s\n", rr.mem_size == 0 ? "the core refused the scene"
                                                             : "out of memory");
        rc = rr.mem_size == 0 ? 2 : 1;
        goto done;
    }
    rr.pool = pool_create(&scene.cfg, o.threads, err, sizeof err);
    if (!rr.pool) {
        fprintf(stderr, "qvr stream: %s\n", err);
        rc = 1;
        goto done;
    }

    if (so.device) {
        v4l2o_error e = v4l2o_open(&dev, so.device, so.io, yuv_pix_fourcc(so.pix), w, h, bpl, so.fps,
                                   so.timeout_ms, err, sizeof err);
        if (e != V4L2O_OK) {
            fprintf(stderr, "qvr stream: %s\n", err);
            rc = 1;
            goto done;
        }
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop; /* no SA_RESTART: a signal interrupts the sleep at once */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN); /* a vanished consumer shows up as EPIPE, reported */

    const bool progress = so.device && !so.quiet && isatty(STDERR_FILENO);
    const double period_ns = 1e9 / so.fps;
    int64_t t0 = now_ns(), shift_ns = 0, last_progress = t0;
    uint64_t k = 0, written = 0, dropped = 0, late = 0, rendered_n = 0, over_slot = 0;
    double render_sum_ms = 0, render_max_ms = 0;
    while (!stop_signal && (so.frames == 0 || written < so.frames)) {
        /* frame k is due at t0 + k/F (+ the accumulated stretch in --late stretch) */
        int64_t due = t0 + shift_ns + (int64_t)llround((double)k * period_ns);
        int64_t start = now_ns();
        if (so.device && !so.stretch && start > due + (int64_t)period_ns) {
            /* More than a whole slot behind: skip the frames whose slots have passed. */
            uint64_t skip = (uint64_t)((double)(start - due) / period_ns);
            k += skip;
            dropped += skip;
            due = t0 + (int64_t)llround((double)k * period_ns);
        }
        scene_desc f;
        anim_frame(&anim, &scene, k, &f);
        qvr_status st = render_frame(&rr, &f, written == 0 ? 3 : changes, NULL);
        int64_t rendered = now_ns();
        double ms = (double)(rendered - start) / 1e6;
        render_sum_ms += ms;
        rendered_n++;
        if (ms * 1e6 > period_ns)
            over_slot++;
        if (ms > render_max_ms)
            render_max_ms = ms;
        if (st != QVR_OK) {
            fprintf(stderr, "qvr stream: frame %llu: the core refused the scene: %s\n",
                    (unsigned long long)k, qvr_status_str(st));
            rc = 2;
            break;
        }
        yuv_convert(so.pix, rr.image, w, h, frame);
        if (so.dump_dir) {
            if (write_frame_file(so.dump_dir, k, yuv_pix_name(so.pix), frame, frame_bytes) != 0) {
                rc = 1;
                break;
            }
        } else {
            if (rendered > due) {
                late++;
                if (so.stretch)
                    shift_ns += rendered - due; /* later frames keep their spacing */
            } else {
                sleep_until(due);
                if (stop_signal)
                    break;
            }
            if (v4l2o_write_frame(&dev, frame, bpl, err, sizeof err) != V4L2O_OK) {
                if (progress)
                    fputc('\n', stderr);
                fprintf(stderr, "qvr stream: frame %llu: %s\n", (unsigned long long)k, err);
                rc = 1;
                break;
            }
        }
        written++;
        k++;
        if (progress && now_ns() - last_progress > 500000000) {
            last_progress = now_ns();
            double el = (double)(last_progress - t0) / 1e9;
            fprintf(stderr, "\rqvr stream: %llu frames  %.1f fps  render %.1f ms  dropped %llu   ",
                    (unsigned long long)written, el > 0 ? (double)written / el : 0.0, ms,
                    (unsigned long long)dropped);
        }
    }
    if (progress)
        fputc('\n', stderr);
    {
        double el = (double)(now_ns() - t0) / 1e9;
        const char *why = stop_signal == SIGINT    ? ", stopped by SIGINT"
                          : stop_signal == SIGTERM ? ", stopped by SIGTERM"
                                                   : "";
        if (so.dump_dir) {
            printf("qvr stream: %llu frames (%s %ux%u, --animate %s, period %u) written to %s%s; "
                   "render mean %.2f ms, worst %.2f ms, %llu slower than the %.2f ms slot of "
                   "--fps %g; threads %u\n",
                   (unsigned long long)written, yuv_pix_name(so.pix), w, h, anim_name(so.anim),
                   so.period, so.dump_dir, why,
                   rendered_n ? render_sum_ms / (double)rendered_n : 0.0, render_max_ms,
                   (unsigned long long)over_slot, period_ns / 1e6, so.fps, pool_threads(rr.pool));
        } else {
            printf("qvr stream: %llu frames written to %s (%s %ux%u, %llu bytes each) in %.2f s "
                   "(%.2f fps, target %.2f)%s; %llu dropped, %llu late%s; render mean %.2f ms, "
                   "worst %.2f ms; threads %u\n",
                   (unsigned long long)written, so.device, yuv_pix_name(so.pix), w, h,
                   (unsigned long long)dev.frame_bytes, el, el > 0 ? (double)written / el : 0.0,
                   so.fps, why, (unsigned long long)dropped, (unsigned long long)late,
                   so.stretch ? " (--late stretch: schedule shifted)" : " (--late drop)",
                   rendered_n ? render_sum_ms / (double)rendered_n : 0.0, render_max_ms,
                   pool_threads(rr.pool));
        }
        fflush(stdout);
    }

done:
    v4l2o_close(&dev);
    pool_destroy(rr.pool);
    free(frame);
    free(rr.image);
    free(rr.mem);
    free(rr.ctx);
    anim_free(&anim);
    scene_free(&scene);
    return rc;
}

