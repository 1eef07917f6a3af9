/*
 * qvr_dda.c - 3D DDA cell traversal (see qvr_dda.h for the formats and guarantees).
 */
#include "qvr_dda.h"
#include "qvr_fixed.h"

/* (D * rem) >> 16 for D in Q16.32 (< 2^62) and rem in Q16.16 (0..2^16): the parameter at which
 * the ray has run rem index units along an axis whose planes are D apart. Capped at NEVER. */
static int64_t qvr__plane_t(int64_t D, uint32_t rem)
{
    uint64_t hi = (uint64_t)D >> 32, lo = (uint64_t)D & 0xFFFFFFFFu;
    uint64_t t = (qvr__umul64((uint32_t)hi, rem) << 16) + (qvr__umul64((uint32_t)lo, rem) >> 16);
    return t > (uint64_t)QVR_DDA_T_NEVER ? QVR_DDA_T_NEVER : (int64_t)t;
}

void qvr_dda_init(qvr_dda *d, const int32_t p_in[3], const int32_t dir[3], int32_t t_len,
                  const uint32_t n[3])
{
    d->done = t_len <= 0;
    d->t_cur = 0;
    d->t_end = (int64_t)(t_len > 0 ? t_len : 0) << 16;
    for (int a = 0; a < 3; a++) {
        int32_t last = (int32_t)n[a] - 2;               /* cells 0..n-2 */
        d->last[a] = last;
        if (last < 0) { d->done = true; d->cell[a] = 0; d->step[a] = 0; continue; }
        int32_t p = p_in[a];
        if (p < 0) p = 0;
        if (p > (last + 1) << 16) p = (last + 1) << 16;
        int32_t c = p >> 16;
        int32_t frac = p & 0xFFFF;
        if (dir[a] > 0) {
            if (c > last) c = last;                     /* on the far face: last cell */
            d->step[a] = 1;
            /* D = 2^30 / dir in Q16.32: (2^62 / dir) has 32 fraction bits. */
            d->t_delta[a] = (int64_t)(((uint64_t)1 << 62) / (uint32_t)dir[a]);
            if (d->t_delta[a] > QVR_DDA_T_NEVER) d->t_delta[a] = QVR_DDA_T_NEVER;
            d->t_next[a] = qvr__plane_t(d->t_delta[a], (uint32_t)(((c + 1) << 16) - p));
        } else if (dir[a] < 0) {
            if (frac == 0 && c > 0) c--;                /* on a plane, moving down: cell below */
            if (c > last) c = last;
            d->step[a] = -1;
            d->t_delta[a] = (int64_t)(((uint64_t)1 << 62) / (uint32_t)(-dir[a]));
            if (d->t_delta[a] > QVR_DDA_T_NEVER) d->t_delta[a] = QVR_DDA_T_NEVER;
            d->t_next[a] = qvr__plane_t(d->t_delta[a], (uint32_t)(p - (c << 16)));
        } else {
            if (c > last) c = last;
            d->step[a] = 0;
            d->t_delta[a] = QVR_DDA_T_NEVER;
            d->t_next[a] = QVR_DDA_T_NEVER;
        }
        if (d->t_delta[a] > QVR_DDA_T_NEVER) d->t_delta[a] = QVR_DDA_T_NEVER;
        if (d->t_next[a] > QVR_DDA_T_NEVER) d->t_next[a] = QVR_DDA_T_NEVER;
        d->cell[a] = c;
    }
}

bool qvr_dda_next(qvr_dda *d, qvr_dda_segment *seg)
{
    while (!d->done) {
        int a = 0;
        if (d->t_next[1] < d->t_next[a]) a = 1;
        if (d->t_next[2] < d->t_next[a]) a = 2;
        int64_t t_exit = d->t_next[a];
        int32_t next_cell = d->cell[a] + d->step[a];
        /* Leaving the grid ends the ray exactly at t_len, even when rounding put the plane
         * crossing a hair before it. */
        if (t_exit >= d->t_end || next_cell < 0 || next_cell > d->last[a]) {
            t_exit = d->t_end;
            d->done = true;
        }
        int32_t t0 = (int32_t)(d->t_cur >> 16), t1 = (int32_t)(t_exit >> 16);
        seg->cell[0] = d->cell[0];
        seg->cell[1] = d->cell[1];
        seg->cell[2] = d->cell[2];
        seg->t0 = t0;
        seg->t1 = t1;
        if (!d->done) {
            d->t_cur = t_exit;
            d->cell[a] = next_cell;
            d->t_next[a] += d->t_delta[a];
        }
        if (t1 > t0) return true;
    }
    return false;
}

void qvr_dda_leap(qvr_dda *d, unsigned block_log2, uint32_t radius)
{
    const int32_t bsize = (int32_t)1 << block_log2;
    int64_t t_exit = QVR_DDA_T_NEVER;
    for (int a = 0; a < 3; a++) {
        if (!d->step[a]) continue;
        /* crossings until the cube's far face: the rest of this block, then radius - 1 blocks */
        const int32_t in = d->cell[a] & (bsize - 1);
        const int64_t more = (int64_t)(d->step[a] > 0 ? bsize - 1 - in : in) +
                             (int64_t)(radius - 1) * bsize;
        /* t_next + more * t_delta, exactly, capped at NEVER */
        int64_t t = d->t_next[a];
        if (more > 0 && t < QVR_DDA_T_NEVER) {
            if (d->t_delta[a] >= (QVR_DDA_T_NEVER - t) / more) t = QVR_DDA_T_NEVER;
            else t += qvr__mul_count_i64(more, d->t_delta[a]);
        }
        if (t < t_exit) t_exit = t;
    }
    if (t_exit >= d->t_end) { d->done = true; return; }
    for (int a = 0; a < 3; a++) {
        if (d->step[a] && d->t_next[a] <= t_exit) {
            /* the crossings at or before t_exit: 1 + (t_exit - t_next) / t_delta of them */
            const int64_t c = 1 + (t_exit - d->t_next[a]) / d->t_delta[a];
            d->cell[a] += (int32_t)c * d->step[a];
            d->t_next[a] += qvr__mul_count_i64(c, d->t_delta[a]);
        }
        if (d->cell[a] < 0 || d->cell[a] > d->last[a]) d->done = true;
    }
    d->t_cur = t_exit;
}
