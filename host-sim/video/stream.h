/*
 * stream.h - `qvr stream`: renders an animation and writes it to a V4L2 output device (e.g. a
 * v4l2loopback camera) at a steady rate, or, with --dump-dir, writes the same frames to files.
 *
 *   qvr stream (--device /dev/videoN | --dump-dir DIR) [render options as for qvr render]
 *              [--fps F] [--frames N] [--period P]
 *              [--animate orbit|tf-sweep|slice|none|hue|sat|val]
 *              [--pix yuyv|rgb24|grey|rgb565] [--late drop|stretch] [--timeout MS]
 *              [--io auto|write|mmap] [--quiet] [--threads N] [--refine TOL [--refine-levels L]]
 *
 *  --fps F       target rate (default 30). Frame k is due at t0 + k/F on CLOCK_MONOTONIC: the
 *                schedule is computed from k, never accumulated, so it does not drift.
 *  --frames N    stop after N frames written (default 0: until SIGINT or SIGTERM; with
 *                --dump-dir the default is one period).
 *  --period P    frames per animation cycle (default N if N > 0, else 120); frame k shows
 *                animation phase k mod P (animate.h defines each animation).
 *  --animate     default orbit. hue, sat and val (--method sabella --map mdi|mci) animate the
 *                colour mapping only: the rays are cast once into a quantity buffer
 *                (QVR_PIXEL_SABELLA_Q) and every frame re-maps it (qvr_sabella_remap); the
 *                summary gives the one cast's time and the re-map's mean and worst per frame.
 *  --pix         default yuyv (what browsers and most applications accept); see yuv.h for how
 *                each is made from the core's output. --format is set by --pix.
 *  --late        what to do when rendering is slower than the rate: drop (default) skips the
 *                frames whose time slot has passed, so the animation keeps to real time;
 *                stretch renders every frame and shifts the schedule, so the animation slows
 *                down. The summary says how many frames were dropped or late.
 *  --timeout MS  longest wait for the device to accept one frame (default 2000).
 *  --io          write() (one call per frame) or mmap streaming; auto (default) = write() when
 *                the driver offers it (v4l2_out.h).
 *  --dump-dir D  no device: writes frames 0..N-1 as D/frame-%04u.<pix> (exactly the bytes
 *                --device would write for those frame indices; no pacing). Each file is written to
 *                a temporary name and renamed.
 *  --threads N   render workers on the one context (render_pool.h; default the online CPUs);
 *                the frames are the same bytes for any N. --repeat is refused (qvr render only).
 * The options are rows of the one option table (cli/options.c): each at most once; --late, --io,
 * --timeout and --quiet apply to --device only and are refused with --dump-dir; -o, --raw16,
 * --stats, --format, --repeat and --tolerance are refused (qvr render's / reference's).
 * A progress line (frames, fps achieved, render ms) is shown on a terminal (stderr), not
 * otherwise; the summary goes to stdout (frames written, dropped, mean and worst render time).
 * Exit status (STREAM_EXIT_*): 0 after N frames or a SIGINT/SIGTERM (then the summary on
 * stdout); 2 for bad options or input, checked before the first frame with one line on stderr:
 * every option, the --dump-dir folder (must exist and be writable), the device (no such node, not
 * a character device, not a video output, busy, format or size refused), the scene; 3 for a
 * failure after streaming started (the device gone or timing out mid-stream, a frame file that
 * cannot be written): one line naming the frame and how many were written, and no summary.
 */
#ifndef QVR_HOST_STREAM_H
#define QVR_HOST_STREAM_H

enum { STREAM_EXIT_OK = 0, STREAM_EXIT_INPUT = 2, STREAM_EXIT_RUNTIME = 3 };

/** One stream: the options, the scene, the animation, the renderer and the device. */
typedef struct stream_session stream_session;

/** Parses argv[2..] and checks every option and input, then prepares the scene, the renderer and
 *  the device (or the --dump-dir folder). Returns STREAM_EXIT_OK, or STREAM_EXIT_INPUT after one
 *  line on stderr. *ss is set either way (stream_close it). */
int stream_open(stream_session **ss, int argc, char **argv);

/** Renders and writes the frames until --frames N or SIGINT/SIGTERM. Returns STREAM_EXIT_OK, or
 *  STREAM_EXIT_RUNTIME after one line on stderr. */
int stream_loop(stream_session *ss);

/** The summary line (stdout) of a successful loop. */
void stream_print_summary(const stream_session *ss);

/** Frees everything; safe on NULL and on a session whose open failed. */
void stream_close(stream_session *ss);

/** `qvr stream` = open, loop, summary, close; argv[0] is the program, argv[1] "stream". Returns
 *  the exit status. */
int stream_main(int argc, char **argv);

#endif
