/*
 * resample.c - crop, resample and widen a loaded volume (formulas in resample.h).
 */
#include "io/resample.h"

#include "common/err_line.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/tf.h"

#define BAD(...) do { err_set(err, errlen, __VA_ARGS__); return -1; } while (0)

/* Parses exactly n unsigned integers separated by commas, each in [lo, hi]. */
static int parse_uints(const char *s, int n, uint32_t lo, uint32_t hi, uint32_t *out)
{
    const char *p = s;
    for (int k = 0; k < n; k++) {
        if (*p < '0' || *p > '9')
            return -1;
        char *end;
        errno = 0;
        unsigned long long v = strtoull(p, &end, 10);
        if (errno || v < lo || v > hi)
            return -1;
        if (k + 1 < n ? *end != ',' : *end != '\0')
            return -1;
        out[k] = (uint32_t)v;
        p = end + 1;
    }
    return 0;
}

int vio_shape_parse_option(vio_shape_opts *o, int argc, char **argv, int *i, char *err,
                           size_t errlen)
{
    static const char *const with_value[] = {"--resample", "--filter", "--crop", "--threshold",
                                             "--tf"};
    const char *arg = argv[*i];
    if (!strcmp(arg, "--to-u16")) {
        o->to_u16 = true;
        (*i)++;
        return 1;
    }
    const char *eq = strncmp(arg, "--", 2) == 0 ? strchr(arg, '=') : NULL;
    size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
    const char *name = NULL;
    for (size_t k = 0; k < sizeof with_value / sizeof *with_value; k++)
        if (strlen(with_value[k]) == nlen && !strncmp(arg, with_value[k], nlen))
            name = with_value[k];
    if (!name)
        return 0;
    const char *val;
    if (eq)
        val = eq + 1;
    else if (*i + 1 < argc)
        val = argv[++*i];
    else
        BAD("%s needs a value", name);
    (*i)++;
    if (!strcmp(name, "--resample")) {
        if (parse_uints(val, 3, 1, QVR_MAX_DIM, o->resample) != 0)
            BAD("--resample %s: expected X,Y,Z voxel counts, each 1..%d", val, QVR_MAX_DIM);
        o->have_resample = true;
    } else if (!strcmp(name, "--filter")) {
        if (!strcmp(val, "box"))
            o->filter = VIO_FILTER_BOX;
        else if (!strcmp(val, "tent"))
            o->filter = VIO_FILTER_TENT;
        else
            BAD("--filter %s: expected box or tent", val);
        o->have_filter = true;
    } else if (!strcmp(name, "--crop")) {
        if (!strcmp(val, "auto")) {
            o->crop = VIO_CROP_AUTO;
        } else {
            if (parse_uints(val, 6, 0, QVR_MAX_DIM, o->crop_box) != 0)
                BAD("--crop %s: expected auto or x0,y0,z0,x1,y1,z1 (integers 0..%d, "
                    "inclusive-exclusive)", val, QVR_MAX_DIM);
            for (int a = 0; a < 3; a++)
                if (o->crop_box[a] >= o->crop_box[a + 3])
                    BAD("--crop %s: need %c0 < %c1 (the box keeps %c0 <= %c < %c1)", val,
                        "xyz"[a], "xyz"[a], "xyz"[a], "xyz"[a], "xyz"[a]);
            o->crop = VIO_CROP_BOX;
        }
    } else if (!strcmp(name, "--threshold")) {
        if (parse_uints(val, 1, 0, 65535, &o->threshold) != 0)
            BAD("--threshold %s: expected an integer voxel value 0..65535 (as the core sees it)",
                val);
        o->have_threshold = true;
    } else {
        o->tf_spec = val;
    }
    return 1;
}

int vio_shape_check(const vio_shape_opts *o, char *err, size_t errlen)
{
    if (o->have_filter && !o->have_resample)
        BAD("--filter applies to --resample, which is not given");
    if (o->have_threshold && o->tf_spec)
        BAD("--threshold and --tf: give one of them (what empty means for --crop auto)");
    if ((o->have_threshold || o->tf_spec) && o->crop != VIO_CROP_AUTO)
        BAD("%s applies to --crop auto, which is not given", o->have_threshold ? "--threshold" : "--tf");
    if (o->crop == VIO_CROP_AUTO && !o->have_threshold && !o->tf_spec)
        BAD("--crop auto needs --threshold V or --tf FILE|PRESET (what an empty voxel is)");
    return 0;
}

static size_t voxel_bytes(const vio_volume *v) { return v->type == QVR_VOXEL_U8 ? 1 : 2; }

static uint32_t voxel_at(const vio_volume *v, size_t idx)
{
    return v->type == QVR_VOXEL_U8 ? ((const uint8_t *)v->voxels)[idx]
                                   : ((const uint16_t *)v->voxels)[idx];
}

static void voxel_set(void *dst, qvr_voxel_type t, size_t idx, uint32_t val)
{
    if (t == QVR_VOXEL_U8)
        ((uint8_t *)dst)[idx] = (uint8_t)val;
    else
        ((uint16_t *)dst)[idx] = (uint16_t)val;
}

int vio_crop(vio_volume *v, const uint32_t box[6], char *err, size_t errlen)
{
    for (int a = 0; a < 3; a++)
        if (box[a] >= box[a + 3] || box[a + 3] > v->dims[a])
            BAD("--crop %u,%u,%u,%u,%u,%u: out of range for a %ux%ux%u volume (need "
                "0 <= %c0 < %c1 <= %u)", box[0], box[1], box[2], box[3], box[4], box[5],
                v->dims[0], v->dims[1], v->dims[2], "xyz"[a], "xyz"[a], v->dims[a]);
    const uint32_t n[3] = {box[3] - box[0], box[4] - box[1], box[5] - box[2]};
    const size_t bpv = voxel_bytes(v);
    uint8_t *dst = malloc((size_t)n[0] * n[1] * n[2] * bpv);
    if (!dst)
        BAD("out of memory cropping to %ux%ux%u", n[0], n[1], n[2]);
    const uint8_t *src = v->voxels;
    for (uint32_t z = 0; z < n[2]; z++)
        for (uint32_t y = 0; y < n[1]; y++) {
            size_t from = (((size_t)(z + box[2]) * v->dims[1] + (y + box[1])) * v->dims[0] + box[0]);
            size_t to = ((size_t)z * n[1] + y) * n[0];
            memcpy(dst + to * bpv, src + from * bpv, n[0] * bpv);
        }
    free(v->voxels);
    v->voxels = dst;
    memcpy(v->dims, n, sizeof n);
    return 0;
}

/* empty[value] for every value of v's type under the TF: the core's extinction table from
 * qvr_init + qvr_set_tf on a 2x2x2 volume of the same type (see resample.h). */
static int tf_empty_table(const vio_volume *v, const char *spec, bool *empty, char *err,
                          size_t errlen)
{
    qvr_tf_point pts[QVR_MAX_TF_POINTS];
    size_t npts = 0;
    if (tf_load(spec, v->type, pts, &npts, err, errlen) != 0)
        return -1;
    static const uint16_t tiny[8];
    qvr_volume tv = {tiny, v->type, 2, 2, 2, {QVR_Q16_ONE, QVR_Q16_ONE, QVR_Q16_ONE}, NULL};
    qvr_render_config cfg = qvr_config_default(1, 1);
    size_t need = qvr_mem_required(&tv, &cfg);
    void *mem = need ? malloc(need) : NULL;
    if (!mem)
        BAD("out of memory for the TF tables");
    qvr_context ctx;
    qvr_status st = qvr_init(&ctx, mem, need, &tv, &cfg);
    if (st == QVR_OK)
        st = qvr_set_tf(&ctx, pts, npts);
    if (st != QVR_OK) {
        free(mem);
        BAD("--tf %s: the core refuses it: %s", spec, qvr_status_str(st));
    }
    const uint32_t maxv = v->type == QVR_VOXEL_U8 ? 255u : 65535u;
    const uint32_t sh = ctx.value_shift, entries = (1u << ctx.tf_log2) + 1u;
    for (uint32_t val = 0; val <= maxv; val++) {
        uint32_t lo = val >> sh, hi = (val + (1u << sh) - 1u) >> sh;
        if (hi > entries - 1)
            hi = entries - 1;
        empty[val] = ctx.tf_sigma[lo] == 0 && ctx.tf_sigma[hi] == 0;
    }
    free(mem);
    return 0;
}

int vio_content_box(const vio_volume *v, const vio_shape_opts *o, uint32_t box[6], char *err,
                    size_t errlen)
{
    static bool empty[65536];
    const uint32_t maxv = v->type == QVR_VOXEL_U8 ? 255u : 65535u;
    char what[160];
    if (o->tf_spec) {
        if (tf_empty_table(v, o->tf_spec, empty, err, errlen) != 0)
            return -1;
        snprintf(what, sizeof what, "zero extinction under --tf %s", o->tf_spec);
    } else if (o->have_threshold) {
        for (uint32_t val = 0; val <= maxv; val++)
            empty[val] = val <= o->threshold;
        snprintf(what, sizeof what, "value <= --threshold %u", o->threshold);
    } else {
        BAD("--crop auto needs --threshold V or --tf FILE|PRESET");
    }
    uint32_t lo[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX}, hi[3] = {0, 0, 0};
    size_t idx = 0;
    for (uint32_t z = 0; z < v->dims[2]; z++)
        for (uint32_t y = 0; y < v->dims[1]; y++)
            for (uint32_t x = 0; x < v->dims[0]; x++, idx++) {
                if (empty[voxel_at(v, idx)])
                    continue;
                const uint32_t p[3] = {x, y, z};
                for (int a = 0; a < 3; a++) {
                    if (p[a] < lo[a]) lo[a] = p[a];
                    if (p[a] > hi[a]) hi[a] = p[a];
                }
            }
    if (lo[0] == UINT32_MAX)
        BAD("--crop auto: every voxel of the %ux%ux%u volume is empty (%s): nothing to keep",
            v->dims[0], v->dims[1], v->dims[2], what);
    for (int a = 0; a < 3; a++) {
        box[a] = lo[a];
        box[a + 3] = hi[a] + 1;
    }
    return 0;
}

/* One axis of a resampling: for output index i, the input voxels first[i] .. first[i]+count[i]-1
 * with integer weights w[off[i] ..]; their sum over i's taps is the axis' weight total. */
typedef struct {
    uint32_t *first, *count, *off;
    uint64_t *w;
    uint64_t total;  /* the weights of one output voxel sum to this */
} axis_taps;

static void taps_free(axis_taps *t)
{
    free(t->first);
    free(t->count);
    free(t->off);
    free(t->w);
}

static int taps_build(axis_taps *t, uint32_t n_in, uint32_t n_out, vio_filter filter)
{
    memset(t, 0, sizeof *t);
    /* box: at most ceil(n_in / n_out) + 1 taps per output; tent: 2 */
    size_t per = filter == VIO_FILTER_BOX ? n_in / n_out + 2 : 2;
    t->first = calloc(n_out, sizeof *t->first);
    t->count = calloc(n_out, sizeof *t->count);
    t->off = calloc(n_out, sizeof *t->off);
    t->w = calloc((size_t)n_out * per, sizeof *t->w);
    if (!t->first || !t->count || !t->off || !t->w) {
        taps_free(t);
        return -1;
    }
    size_t used = 0;
    for (uint32_t i = 0; i < n_out; i++) {
        t->off[i] = (uint32_t)used;
        if (filter == VIO_FILTER_BOX) {
            /* in units of 1/n_out of an input voxel: output i covers [i n_in, (i+1) n_in),
             * input voxel a covers [a n_out, (a+1) n_out) */
            const uint64_t lo = (uint64_t)i * n_in, hi = lo + n_in;
            const uint32_t a0 = (uint32_t)(lo / n_out), a1 = (uint32_t)((hi + n_out - 1) / n_out);
            t->first[i] = a0;
            for (uint32_t a = a0; a < a1; a++) {
                uint64_t s = (uint64_t)a * n_out, e = s + n_out;
                t->w[used++] = (hi < e ? hi : e) - (lo > s ? lo : s);
            }
            t->count[i] = a1 - a0;
            t->total = n_in;
        } else {
            /* the centre x = ((2i+1) n_in - n_out) / (2 n_out), clamped to [0, n_in - 1] */
            const int64_t d = 2 * (int64_t)n_out;
            int64_t p = (2 * (int64_t)i + 1) * n_in - n_out;
            if (p < 0) p = 0;
            if (p > ((int64_t)n_in - 1) * d) p = ((int64_t)n_in - 1) * d;
            const uint32_t x0 = (uint32_t)(p / d);
            const uint64_t frac = (uint64_t)(p % d);
            t->first[i] = x0;
            t->w[used++] = (uint64_t)d - frac;
            t->count[i] = 1;
            if (frac) {
                t->w[used++] = frac;
                t->count[i] = 2;
            }
            t->total = (uint64_t)d;
        }
    }
    return 0;
}

int vio_resample(vio_volume *v, const uint32_t dims[3], vio_filter filter, char *err,
                 size_t errlen)
{
    for (int a = 0; a < 3; a++)
        if (dims[a] < 1 || dims[a] > QVR_MAX_DIM)
            BAD("--resample %u,%u,%u: each count must be 1..%d", dims[0], dims[1], dims[2],
                QVR_MAX_DIM);
    const uint64_t out_bytes = (uint64_t)dims[0] * dims[1] * dims[2] * voxel_bytes(v);
    if (out_bytes > VIO_MAX_BYTES)
        BAD("--resample %u,%u,%u: %llu bytes of %s voxels, over the %llu-byte limit of a volume",
            dims[0], dims[1], dims[2], (unsigned long long)out_bytes,
            v->type == QVR_VOXEL_U8 ? "u8" : "u16", (unsigned long long)VIO_MAX_BYTES);
    axis_taps t[3];
    int built = 0;
    for (; built < 3; built++)
        if (taps_build(&t[built], v->dims[built], dims[built], filter) != 0)
            break;
    const size_t count = (size_t)dims[0] * dims[1] * dims[2];
    void *dst = built == 3 ? malloc(count * voxel_bytes(v)) : NULL;
    if (!dst) {
        for (int a = 0; a < built; a++)
            taps_free(&t[a]);
        BAD("out of memory resampling to %ux%ux%u", dims[0], dims[1], dims[2]);
    }
    /* W = the product of the axis totals; S < 65536 W <= 2^52 (resample.h), so 2 S + W fits */
    const uint64_t W = t[0].total * t[1].total * t[2].total;
    const size_t nx = v->dims[0], nxy = (size_t)v->dims[0] * v->dims[1];
    size_t o = 0;
    for (uint32_t k = 0; k < dims[2]; k++)
        for (uint32_t j = 0; j < dims[1]; j++)
            for (uint32_t i = 0; i < dims[0]; i++, o++) {
                uint64_t S = 0;
                for (uint32_t c = 0; c < t[2].count[k]; c++) {
                    const uint64_t wz = t[2].w[t[2].off[k] + c];
                    const size_t zrow = (size_t)(t[2].first[k] + c) * nxy;
                    for (uint32_t b = 0; b < t[1].count[j]; b++) {
                        const uint64_t wzy = wz * t[1].w[t[1].off[j] + b];
                        const size_t row = zrow + (size_t)(t[1].first[j] + b) * nx;
                        uint64_t sx = 0;
                        for (uint32_t a = 0; a < t[0].count[i]; a++)
                            sx += t[0].w[t[0].off[i] + a] * voxel_at(v, row + t[0].first[i] + a);
                        S += wzy * sx;
                    }
                }
                voxel_set(dst, v->type, o, (uint32_t)((2 * S + W) / (2 * W)));
            }
    for (int a = 0; a < 3; a++) {
        v->spacing[a] = v->spacing[a] * v->dims[a] / dims[a];
        v->dims[a] = dims[a];
        taps_free(&t[a]);
    }
    free(v->voxels);
    v->voxels = dst;
    return 0;
}

int vio_widen_u16(vio_volume *v, char *err, size_t errlen)
{
    if (v->type != QVR_VOXEL_U8)
        BAD("--to-u16 widens u8 volumes; this one is already u16");
    const size_t count = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    uint16_t *dst = malloc(count * sizeof *dst);
    if (!dst)
        BAD("out of memory widening %zu voxels to u16", count);
    for (size_t i = 0; i < count; i++)
        dst[i] = (uint16_t)(((const uint8_t *)v->voxels)[i] * 257u);
    free(v->voxels);
    v->voxels = dst;
    v->type = QVR_VOXEL_U16;
    return 0;
}

int vio_shape_apply(vio_volume *v, const vio_shape_opts *o, char *err, size_t errlen)
{
    if (o->crop == VIO_CROP_BOX && vio_crop(v, o->crop_box, err, errlen) != 0)
        return -1;
    if (o->crop == VIO_CROP_AUTO) {
        uint32_t box[6];
        if (vio_content_box(v, o, box, err, errlen) != 0 || vio_crop(v, box, err, errlen) != 0)
            return -1;
    }
    if (o->have_resample && vio_resample(v, o->resample, o->filter, err, errlen) != 0)
        return -1;
    if (o->to_u16 && vio_widen_u16(v, err, errlen) != 0)
        return -1;
    return 0;
}

int vio_fit_bytes(const uint32_t dims[3], size_t bpv, uint64_t max_bytes, uint32_t out[3])
{
    uint32_t nmax = dims[0];
    for (int a = 1; a < 3; a++)
        if (dims[a] > nmax) nmax = dims[a];
    for (uint32_t m = nmax; m >= 1; m--) {
        uint64_t bytes = bpv;
        for (int a = 0; a < 3; a++) {
            /* round half up of dims_a m / nmax */
            uint64_t d = ((uint64_t)dims[a] * m * 2 + nmax) / (2 * (uint64_t)nmax);
            out[a] = d < 1 ? 1 : (uint32_t)d;
            bytes *= out[a];
        }
        if (bytes <= max_bytes)
            return 0;
    }
    return -1;
}
