/*
 * animate.c - animations for `qvr stream` (see animate.h for the definitions).
 */
#include "video/animate.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int anim_parse(const char *name, anim_kind *out)
{
    if (!strcmp(name, "orbit"))
        *out = ANIM_ORBIT;
    else if (!strcmp(name, "tf-sweep"))
        *out = ANIM_TF_SWEEP;
    else if (!strcmp(name, "slice"))
        *out = ANIM_SLICE;
    else if (!strcmp(name, "none"))
        *out = ANIM_NONE;
    else if (!strcmp(name, "hue"))
        *out = ANIM_MAP_HUE;
    else if (!strcmp(name, "sat"))
        *out = ANIM_MAP_SAT;
    else if (!strcmp(name, "val"))
        *out = ANIM_MAP_VAL;
    else
        return -1;
    return 0;
}

const char *anim_name(anim_kind k)
{
    switch (k) {
    case ANIM_ORBIT: return "orbit";
    case ANIM_TF_SWEEP: return "tf-sweep";
    case ANIM_SLICE: return "slice";
    case ANIM_MAP_HUE: return "hue";
    case ANIM_MAP_SAT: return "sat";
    case ANIM_MAP_VAL: return "val";
    case ANIM_NONE: break;
    }
    return "none";
}

int anim_changes(anim_kind kind)
{
    switch (kind) {
    case ANIM_ORBIT: return ANIM_CHANGES_CAMERA;
    case ANIM_TF_SWEEP: return ANIM_CHANGES_TF;
    case ANIM_SLICE: return ANIM_CHANGES_VOXELS;
    case ANIM_MAP_HUE:
    case ANIM_MAP_SAT:
    case ANIM_MAP_VAL: return ANIM_CHANGES_MAPPING;
    case ANIM_NONE: break;
    }
    return 0;
}

/* floor(a / b) for b > 0 and any sign of a. */
static int64_t floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/* ca + (cb - ca) * num / den rounded half up (0 <= num <= den, den > 0): stays in [ca, cb]. */
static uint32_t lerp_channel(uint32_t ca, uint32_t cb, int64_t num, int64_t den)
{
    int64_t d = (int64_t)cb - ca;
    return (uint32_t)(ca + floor_div(2 * d * num + den, 2 * den));
}

/* The TF (UQ24.8 values, UQ16.16 channels) at value x, UQ24.8, as a point at x. */
static qvr_tf_point tf_at(const qvr_tf_point *tf, size_t n, int64_t x)
{
    qvr_tf_point p;
    if (x <= (int64_t)tf[0].value) {
        p = tf[0];
    } else if (x >= (int64_t)tf[n - 1].value) {
        p = tf[n - 1];
    } else {
        size_t i = 0;
        while (i + 1 < n && (int64_t)tf[i + 1].value < x)
            i++;
        /* tf[i].value < x <= tf[i+1].value, so the segment has positive length. */
        const qvr_tf_point *a = &tf[i], *b = &tf[i + 1];
        const int64_t num = x - a->value, den = (int64_t)b->value - a->value;
        p.r = lerp_channel(a->r, b->r, num, den);
        p.g = lerp_channel(a->g, b->g, num, den);
        p.b = lerp_channel(a->b, b->b, num, den);
        p.a = lerp_channel(a->a, b->a, num, den);
    }
    p.value = (uint32_t)(x < 0 ? 0 : x);
    return p;
}

size_t anim_shift_tf(const qvr_tf_point *tf, size_t n, int64_t shift, uint32_t vmax,
                     qvr_tf_point *out)
{
    const int64_t top = (int64_t)vmax * 256; /* UQ24.8 */
    size_t m = 0;
    out[m++] = tf_at(tf, n, 0 - shift);
    out[0].value = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t v = (int64_t)tf[i].value + shift;
        if (v > 0 && v < top) {
            out[m] = tf[i];
            out[m].value = (uint32_t)v;
            m++;
        }
    }
    out[m] = tf_at(tf, n, top - shift);
    out[m].value = (uint32_t)top;
    m++;
    return m;
}

int anim_init(anim_state *a, const scene_desc *base, anim_kind kind, uint32_t period, char *err,
              size_t errlen)
{
    memset(a, 0, sizeof *a);
    a->kind = kind;
    a->period = period;
    if (period == 0) {
        snprintf(err, errlen, "the animation period must be at least 1 frame");
        return -1;
    }
    if (kind == ANIM_TF_SWEEP && base->cfg.tf2d) {
        snprintf(err, errlen, "--animate tf-sweep slides the 1D TF, which a 2D TF (--tf2d, "
                 "--iso) replaces: use orbit, slice or none");
        return -1;
    }
    if (kind == ANIM_TF_SWEEP && base->tf_n + 2 > QVR_MAX_TF_POINTS) {
        snprintf(err, errlen, "--animate tf-sweep needs at most %d TF points (the TF has %zu)",
                 QVR_MAX_TF_POINTS - 2, base->tf_n);
        return -1;
    }
    if (anim_changes(kind) == ANIM_CHANGES_MAPPING && base->cfg.sabella_map == QVR_SABELLA_MAP_NONE) {
        snprintf(err, errlen, "--animate %s animates the colour mapping: give --method sabella "
                 "--map mdi|mci", anim_name(kind));
        return -1;
    }
    if (kind == ANIM_MAP_HUE) {
        const qvr_sabella_channel *h = &base->sabella_mapping.hue;
        const qvr_q16 lo = h->out_lo < h->out_hi ? h->out_lo : h->out_hi;
        const qvr_q16 hi = h->out_lo < h->out_hi ? h->out_hi : h->out_lo;
        if (lo == 0 && hi == QVR_SABELLA_HUE_MAX) {
            snprintf(err, errlen, "--animate hue turns the --hue pair around the colour wheel, "
                     "but it spans all of 0..360 degrees: give a narrower --hue");
            return -1;
        }
    }
    if (kind == ANIM_SLICE) {
        size_t bytes = (size_t)base->vol.nx * base->vol.ny * base->vol.nz *
                       (base->vol.type == QVR_VOXEL_U16 ? 2u : 1u);
        a->slab_voxels = malloc(bytes ? bytes : 1);
        if (!a->slab_voxels) {
            snprintf(err, errlen, "out of memory for the slice animation's volume copy");
            return -1;
        }
        a->voxel_bytes = bytes;
    }
    return 0;
}

/* The top of a channel's input range moved towards its bottom by 15/16 of the range times
 * t / P (0 <= t <= P): stays above in_lo (animate.h). */
static void sweep_top(qvr_sabella_channel *c, int64_t t, int64_t P)
{
    const int64_t span = (int64_t)c->in_hi - c->in_lo;
    c->in_hi = (qvr_q16)(c->in_hi - floor_div(15 * span * t, 16 * P));
}

/* The hue pair turned by the triangle wave of animate.h at phase p of P. */
static void turn_hue(qvr_sabella_channel *c, int64_t p, int64_t P)
{
    const int64_t lo = c->out_lo < c->out_hi ? c->out_lo : c->out_hi;
    const int64_t hi = c->out_lo < c->out_hi ? c->out_hi : c->out_lo;
    const int64_t up = (int64_t)QVR_SABELLA_HUE_MAX - hi, length = 2 * (up + lo);
    const int64_t s = floor_div(length * p, P);
    const int64_t shift = s <= up ? s : s <= 2 * up + lo ? 2 * up - s : s - length;
    c->out_lo = (qvr_q16)(c->out_lo + shift);
    c->out_hi = (qvr_q16)(c->out_hi + shift);
}

void anim_frame(anim_state *a, const scene_desc *base, uint64_t k, scene_desc *frame)
{
    *frame = *base;
    frame->voxel_storage = NULL;
    frame->tf2d_storage = NULL; /* frame->tf2d.rgba still points at the base scene's table */
    const int64_t p = (int64_t)(k % a->period), P = a->period;
    switch (a->kind) {
    case ANIM_ORBIT: {
        int64_t add = floor_div(360 * 65536 * p, P);
        int64_t az = (int64_t)base->cam.azimuth_deg + add;
        /* Keep it in Q16.16 range; the core reduces modulo 360 anyway. */
        az = az % (360 * 65536);
        frame->cam.azimuth_deg = (qvr_q16)az;
        break;
    }
    case ANIM_TF_SWEEP: {
        const uint32_t vmax = base->vol.type == QVR_VOXEL_U16 ? 65535u : 255u;
        const int64_t m256 = (int64_t)vmax * 256;
        int64_t shift = -(m256 / 2) + floor_div(m256 * p, P);
        frame->tf_n = anim_shift_tf(base->tf, base->tf_n, shift, vmax, frame->tf);
        break;
    }
    case ANIM_SLICE: {
        const size_t nx = base->vol.nx, ny = base->vol.ny, nz = base->vol.nz;
        const size_t bpv = base->vol.type == QVR_VOXEL_U16 ? 2 : 1;
        const size_t layer = nx * ny * bpv;
        const size_t t = nz / 4 > 0 ? nz / 4 : 1;
        const size_t z0 = (size_t)floor_div((int64_t)(nz - t + 1) * p, P);
        uint8_t *dst = a->slab_voxels;
        const uint8_t *src = base->vol.voxels;
        memset(dst, 0, a->voxel_bytes);
        memcpy(dst + z0 * layer, src + z0 * layer, t * layer);
        frame->vol.voxels = dst;
        break;
    }
    case ANIM_MAP_HUE:
    case ANIM_MAP_SAT:
    case ANIM_MAP_VAL: {
        const int64_t t = 2 * p <= P ? 2 * p : 2 * P - 2 * p;
        qvr_sabella_mapping *m = &frame->sabella_mapping;
        if (a->kind == ANIM_MAP_HUE)
            turn_hue(&m->hue, p, P);
        else
            sweep_top(a->kind == ANIM_MAP_SAT ? &m->sat : &m->val, t, P);
        frame->cfg.sabella_mapping = m;
        break;
    }
    case ANIM_NONE:
        break;
    }
}

void anim_free(anim_state *a)
{
    free(a->slab_voxels);
    a->slab_voxels = NULL;
}
