/* bench_common.c - see bench_common.h. */
#include "bench_common.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static void dir_join(char *out, size_t n, const char *base_file, const char *rel)
{
    if (rel[0] == '/') {
        snprintf(out, n, "%s", rel);
        return;
    }
    const char *slash = strrchr(base_file, '/');
    if (!slash) {
        snprintf(out, n, "%s", rel);
        return;
    }
    snprintf(out, n, "%.*s/%s", (int)(slash - base_file), base_file, rel);
}

int bench_tf_read(const char *path, bench_tf_point *pts, size_t max)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "bench: cannot open TF file %s: %s\n", path, strerror(errno));
        return -1;
    }
    char line[512];
    int n = 0, lineno = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        bench_tf_point p;
        char extra;
        int got = sscanf(line, "%lf %lf %lf %lf %lf %c", &p.value, &p.r, &p.g, &p.b, &p.a, &extra);
        if (got <= 0)
            continue; /* blank or comment */
        if (got != 5 || p.r < 0 || p.r > 1 || p.g < 0 || p.g > 1 || p.b < 0 || p.b > 1 || p.a < 0 ||
            p.a > 1 || (n > 0 && p.value < pts[n - 1].value) || (size_t)n >= max) {
            fprintf(stderr, "bench: %s:%d: expected 'value r g b alpha' (ascending values, channels in [0,1])\n",
                    path, lineno);
            fclose(f);
            return -1;
        }
        pts[n++] = p;
    }
    fclose(f);
    if (n == 0) {
        fprintf(stderr, "bench: %s: no control points\n", path);
        return -1;
    }
    return n;
}

int bench_scene_read(const char *path, bench_scene *s)
{
    memset(s, 0, sizeof *s);
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "bench: cannot open scene file %s: %s\n", path, strerror(errno));
        return -1;
    }
    char line[1200], word[1100];
    int have = 0;
    while (fgets(line, sizeof line, f)) {
        if (sscanf(line, "raw %1023s", word) == 1) {
            dir_join(s->raw_path, sizeof s->raw_path, path, word);
            have |= 1;
        } else if (sscanf(line, "dims %u %u %u", &s->dims[0], &s->dims[1], &s->dims[2]) == 3) {
            have |= 2;
        } else if (sscanf(line, "spacing %lf %lf %lf", &s->spacing[0], &s->spacing[1], &s->spacing[2]) == 3) {
            have |= 4;
        } else if (sscanf(line, "tf %1023s", word) == 1) {
            dir_join(s->tf_path, sizeof s->tf_path, path, word);
            have |= 8;
        }
    }
    fclose(f);
    if (have != 15) {
        fprintf(stderr, "bench: %s: needs raw, dims, spacing and tf lines\n", path);
        return -1;
    }
    for (int a = 0; a < 3; a++) {
        if (s->dims[a] < 1 || s->dims[a] > 2048 || !(s->spacing[a] > 0)) {
            fprintf(stderr, "bench: %s: dims must be 1..2048 and spacing > 0\n", path);
            return -1;
        }
    }
    int n = bench_tf_read(s->tf_path, s->tf, BENCH_MAX_TF);
    if (n < 0)
        return -1;
    s->tf_n = (size_t)n;
    return 0;
}

uint8_t *bench_scene_voxels(const bench_scene *s)
{
    size_t n = (size_t)s->dims[0] * s->dims[1] * s->dims[2];
    FILE *f = fopen(s->raw_path, "rb");
    if (!f) {
        fprintf(stderr, "bench: cannot open %s: %s\n", s->raw_path, strerror(errno));
        return NULL;
    }
    uint8_t *v = malloc(n);
    if (!v || fread(v, 1, n, f) != n || fgetc(f) != EOF) {
        fprintf(stderr, "bench: %s: expected exactly %zu bytes (dims %ux%ux%u u8)\n", s->raw_path, n,
                s->dims[0], s->dims[1], s->dims[2]);
        free(v);
        fclose(f);
        return NULL;
    }
    fclose(f);
    return v;
}

double bench_radius(const uint32_t dims[3], const double spacing[3])
{
    double sum = 0, smax = 0;
    for (int a = 0; a < 3; a++) {
        double e = (dims[a] - 1.0) * spacing[a];
        sum += e * e;
        if (spacing[a] > smax)
            smax = spacing[a];
    }
    return sum > 0 ? 0.5 * sqrt(sum) : 0.5 * smax;
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= l, v[1] /= l, v[2] /= l;
}

void bench_view_compute(const bench_camera *cam, const uint32_t dims[3], const double spacing[3],
                        bench_view *v)
{
    const double d2r = M_PI / 180.0;
    double a = cam->azimuth_deg * d2r, e = cam->elevation_deg * d2r;
    v->radius = bench_radius(dims, spacing);
    v->fov_deg = cam->fov_deg > 0 ? cam->fov_deg : 30.0;
    double dr = cam->distance_r;
    if (dr <= 0)
        dr = cam->perspective ? 1.0 / sin(v->fov_deg * d2r / 2) : 2.0;
    v->distance = dr * v->radius;
    v->view_height = (cam->view_height_r > 0 ? cam->view_height_r : 2.0) * v->radius;
    v->eye[0] = v->distance * cos(e) * sin(a);
    v->eye[1] = -v->distance * cos(e) * cos(a);
    v->eye[2] = v->distance * sin(e);
    for (int i = 0; i < 3; i++)
        v->forward[i] = -v->eye[i];
    normalize3(v->forward);
    /* right = forward x Z = (fy, -fx, 0) */
    if (fabs(cos(e)) < 1e-12) {
        v->right[0] = cos(a), v->right[1] = sin(a), v->right[2] = 0;
    } else {
        v->right[0] = v->forward[1], v->right[1] = -v->forward[0], v->right[2] = 0;
        normalize3(v->right);
    }
    const double *r = v->right, *f = v->forward;
    v->up[0] = r[1] * f[2] - r[2] * f[1];
    v->up[1] = r[2] * f[0] - r[0] * f[2];
    v->up[2] = r[0] * f[1] - r[1] * f[0];
}

int bench_image_write(const char *path, const float *rgba, uint32_t w, uint32_t h)
{
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    size_t n = (size_t)w * h * 4;
    if (!f || fwrite(rgba, sizeof(float), n, f) != n || fclose(f) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "bench: cannot write %s: %s\n", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

float *bench_image_read(const char *path, uint32_t w, uint32_t h)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "bench: cannot open %s: %s\n", path, strerror(errno));
        return NULL;
    }
    size_t n = (size_t)w * h * 4;
    float *p = malloc(n * sizeof(float));
    if (!p || fread(p, sizeof(float), n, f) != n || fgetc(f) != EOF) {
        fprintf(stderr, "bench: %s: expected %ux%u RGBA float32 pixels\n", path, w, h);
        free(p);
        fclose(f);
        return NULL;
    }
    fclose(f);
    return p;
}

bench_error bench_compare(const float *a, const float *b, size_t n)
{
    double maxd = 0, sum2 = 0;
    for (size_t i = 0; i < 4 * n; i++) {
        double d = fabs((double)a[i] - (double)b[i]) * 255.0;
        if (d > maxd)
            maxd = d;
        sum2 += d * d;
    }
    bench_error e;
    e.max_lsb = maxd;
    e.rmse = n ? sqrt(sum2 / (4.0 * (double)n)) : 0;
    e.psnr_db = e.rmse > 0 ? 20.0 * log10(255.0 / e.rmse) : 999.0;
    return e;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

double bench_median(double *v, size_t n)
{
    if (n == 0)
        return 0;
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
