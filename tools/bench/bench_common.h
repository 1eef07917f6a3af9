/*
 * bench_common.h - what the bench's programs (qvr-bench, the VolPack harness, the volume
 * converter) share: the scene files the peers read, qvr's camera conventions in double
 * precision, the float image files that carry every renderer's picture, and the error metrics.
 *
 * Scene file (text, one "key values" line each; written by qvr-bench prep or by hand):
 *   raw PATH            u8 voxels, x fastest, no header (relative paths: to the scene file)
 *   dims NX NY NZ
 *   spacing SX SY SZ    world units per voxel step
 *   tf PATH             qvr TF file (value r g b alpha per line, '#' comments)
 * Image file (.f32): width*height*4 float32 little-endian, premultiplied RGBA in [0,1] without
 * background, rows top-down: the same layout as qvr's --raw16, but in floats so that no peer's
 * precision (VTK's 15 bits, qvr's 16) is lost on the way.
 */
#ifndef QVR_BENCH_COMMON_H
#define QVR_BENCH_COMMON_H

#include <stddef.h>
#include <stdint.h>

#define BENCH_MAX_TF 256

/* Timing: a measurement is the median of at least --reps frames after one warm-up frame, and
 * of as many more as fit in BENCH_MIN_SECONDS (so that sub-millisecond frames are not judged on
 * five samples of a noisy machine), at most BENCH_MAX_REPS. */
#define BENCH_MIN_SECONDS 0.2
#define BENCH_MAX_REPS 1000

typedef struct {
    double value, r, g, b, a;
} bench_tf_point;

typedef struct {
    char raw_path[1024];
    uint32_t dims[3];
    double spacing[3];
    char tf_path[1024];
    bench_tf_point tf[BENCH_MAX_TF];
    size_t tf_n;
} bench_scene;

/* Orbit camera per qvr.h, orthographic or perspective, in double. */
typedef struct {
    int perspective;
    double azimuth_deg, elevation_deg;
    double distance_r;     /* 0 = qvr default */
    double fov_deg;        /* 0 = 30 */
    double view_height_r;  /* 0 = 2 */
} bench_camera;

typedef struct {
    double eye[3], forward[3], right[3], up[3];
    double radius;         /* R, world units */
    double view_height;    /* orthographic view height, world units */
    double fov_deg;
    double distance;       /* world units */
} bench_view;

/* Reads a scene file and its TF. Returns 0, or -1 after printing one line naming the problem. */
int bench_scene_read(const char *path, bench_scene *s);
/* Reads a qvr TF file into points (at most max). Returns count, or -1 after printing the problem. */
int bench_tf_read(const char *path, bench_tf_point *pts, size_t max);
/* Loads the scene's voxels (malloc'd, nx*ny*nz bytes). NULL after printing the problem. */
uint8_t *bench_scene_voxels(const bench_scene *s);

/* R of qvr.h for these dims and spacing. */
double bench_radius(const uint32_t dims[3], const double spacing[3]);
/* The camera frame of qvr.h. */
void bench_view_compute(const bench_camera *cam, const uint32_t dims[3], const double spacing[3],
                        bench_view *v);

/* Writes an image file atomically (temp name, rename). 0 or -1 (message printed). */
int bench_image_write(const char *path, const float *rgba, uint32_t w, uint32_t h);
/* Reads an image file of exactly w*h pixels; malloc'd, NULL on a problem (message printed). */
float *bench_image_read(const char *path, uint32_t w, uint32_t h);

typedef struct {
    double max_lsb;   /* max |a-b| over all pixels and the 4 channels, in 8-bit LSB (x 255) */
    double rmse;      /* root mean square of (a-b) over all channels, in 8-bit LSB */
    double psnr_db;   /* 20 log10(255 / rmse); 999 when identical */
} bench_error;

/* Compares two premultiplied RGBA float images of n pixels. */
bench_error bench_compare(const float *a, const float *b, size_t n);

/* Median of n values (sorts in place). */
double bench_median(double *v, size_t n);
/* Monotonic wall time in seconds. */
double bench_now(void);

#endif
