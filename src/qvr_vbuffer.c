/*
 * qvr_vbuffer.c - the V-buffer (Upson and Keeler 1988): the cells of the volume visited once
 * each, in visibility order, each cell's projection scan-converted, and for every pixel it covers
 * the segment of that pixel's ray inside the cell integrated into the pixel's accumulator
 * (QVR_METHOD_VBUFFER, QVR_ENABLE_VBUFFER).
 *
 * The same integral as the ray caster's cell scheme, in a different order. A pixel keeps what
 * its ray's DDA (qvr_dda_init) starts from: the start cell, the step per axis, the Q16.32
 * parameter of the first plane crossing F and the spacing D of the crossings. When a cell C
 * comes, the pixel's segment in it follows from these alone, with the DDA's own arithmetic:
 * the n-th crossing on an axis is exactly F + (n - 1) D (the DDA adds D n - 1 times, exactly),
 * C is entered at the last of its entering crossings and left at the first of its leaving
 * ones (ties in the DDA's order: by parameter, then axis), the leaving of the grid or the end
 * of the ray extends the segment to the ray's end, and the ends truncate to Q16.16 as the DDA
 * truncates them. The segment is then evaluated and composited by the cell walk's own code
 * (qvr__vbuffer_segment in qvr_raycast.c). So every pixel sees the same segments, with the same
 * values, in the same order, as its ray would: the image is the cell-scheme ray caster's, byte
 * for byte, in either compositing order, with early termination and block leaping.
 *
 * The visibility order. Per axis the cells are ordered outwards from a split cell m: m, m+1, ...,
 * last, then m-1, ..., 0 (back to front: the reverse). Orthographic views put m at the end the
 * rays enter from (every ray moves one way), perspective views at the eye's cell. A ray whose
 * cells on every axis move away from m (its start cell lies on the side it moves to) meets its
 * cells in this order whatever the nesting of the three axes, since each DDA step moves one
 * axis one cell: the lexicographic order of the cells' per-axis ranks increases along it. The
 * cells are visited block by block (the min-max blocks, in the same per-axis order), so that a
 * transparent block is skipped whole and a block outside the band is skipped by its projection.
 * A perspective ray that grazes the plane through the eye (rounding puts its start on the other
 * side of m) does not follow the order: it is found when the band is set up and cast as a ray
 * instead (qvr__cast, the same result; counted in fallback_rays).
 *
 * Projection. A cell's pixels are those whose centre lies in the rectangle bounding the
 * projection of the cell's box widened by 2^-8 index units on every side (the rays' set-up
 * rounds their start and direction far below that), and by 1/16 of a pixel offset unit for the
 * projection's own arithmetic. Orthographic: the offsets a = 2px+1-W and b = H-2py-1 are linear
 * in the index position (Q.32 per index unit); perspective: they are x/(depth tan/H) of the
 * camera coordinates x, y, depth (Q.40 R units, linear in the index position), bounded over the
 * box by its extreme values, or corner by corner for a box near the eye (its depth varying by
 * more than 2x). A box wholly behind the eye covers nothing (every ray's depth grows from 0 at
 * the eye); one reaching within 2^-10 R of the eye plane covers the frame unless it lies
 * wholly outside a side of the view's frustum. A pixel the rectangle holds but whose ray
 * misses the cell finds no segment.
 *
 * What is skipped (each exactly, since it could change no pixel): a transparent block (with
 * cfg.leap), a block none of whose rectangle's pixels still accumulates (all empty or
 * saturated: the V-buffer's early termination, which spares the cells behind an opaque
 * surface), a transparent cell of a block that is not (with cfg.leap: its eight voxels' range
 * has no extinction), a saturated pixel.
 *
 * Bands (cfg.vbuffer_rows): only a band of rows need be in memory; each band visits the blocks
 * and cells whose projection reaches it, so a cell is scan-converted once per band it touches.
 *
 * Cost: per projected cell a few products (orthographic) or two 64-bit divisions and eight
 * 128-bit products (perspective); per (cell, pixel) pair one closed-form DDA position (three
 * 64-bit products at most); per pixel-segment the cell walk's own evaluation, from the cell's
 * voxels read once for all its pixels. Working memory: QVR_VBUFFER_PIXEL_BYTES per band pixel.
 */
#include "qvr_internal.h"

#if QVR_ENABLE_VBUFFER

/* A pixel's state in the band. */
#define QVR__VB_NONE 0u        /* no ray (outside the projected box, or no length): empty */
#define QVR__VB_ACTIVE 1u      /* accumulating */
#define QVR__VB_DONE 2u        /* opacity reached ert: no more work */
#define QVR__VB_FALLBACK 3u    /* does not follow the cell order: cast as a ray */

/* The box widening in index units, 2^-QVR__VB_EPS_LOG2, and the rectangle's margin for the
 * projection arithmetic, 1/16 offset unit (Q.16). */
#define QVR__VB_EPS_LOG2 8
#define QVR__VB_MARGIN_Q16 4096
/* Perspective: a box whose depth reaches below 2^-10 R (Q.40) covers the frame. */
#define QVR__VB_NEAR_Q40 ((int64_t)1 << 30)
/* b2f consistency: the backward walk ends within this of the ray's entry point (Q16.16,
 * 2^-8 index units; its rounding is a few 2^-16). */
#define QVR__VB_END_SLACK_Q16 256

/* One pixel of a band (QVR_VBUFFER_PIXEL_BYTES). The accumulator comes first: a finished row
 * goes to the row function as 4 words per pixel. */
typedef struct {
    qvr__pixel_acc acc;        /* c[3], T (back to front: A until the band ends), UQ1.31 */
    int64_t F[3];              /* the walk's first plane crossing per axis, Q16.32 (qvr_dda's
                                  t_next at the start: QVR_DDA_T_NEVER for a parallel axis) */
    int64_t D[3];              /* crossing spacing per axis, Q16.32 (t_delta) */
    int32_t p[3];              /* the walk's start, Q16.16 (f2b the entry, b2f the exit) */
    int32_t dir[3];            /* the walk's direction, Q2.30 */
    int32_t t_len;             /* the ray's length, Q16.16 */
    qvr__len k;                /* unit distances per index length */
    int16_t c0[3];             /* the walk's start cell */
    int8_t step[3];            /* +1, -1, 0 */
    uint8_t state;             /* QVR__VB_* */
} qvr__vb_pixel;
typedef char qvr__vb_pixel_size_check[sizeof(qvr__vb_pixel) == QVR_VBUFFER_PIXEL_BYTES ? 1 : -1];

/* One axis's visibility order. */
typedef struct {
    int32_t m;                 /* the split cell: the order starts there */
    int32_t last;              /* the last cell, n - 2 */
    int32_t nb;                /* blocks */
    bool f2b;
} qvr__vb_axis;

/* The projection of index-space boxes to pixel offsets. Quantity 0 is a (x), 1 is b (y), 2
 * the depth: orthographic a and b in Q.32 offset units, perspective x, y, depth in Q.40 R
 * units, each o[q] + sum_a k[q][a] i_a at the index point i. */
typedef struct {
    bool persp;
    int64_t o[3];
    int64_t k[3][3];
    int64_t eps[3];            /* the widening's share: sum_a |k[q][a]| 2^-8 */
    int64_t cell_lo[3], cell_hi[3]; /* a cell's range from its first corner's value: the sums of
                                  the negative and of the positive k[q][a], widened */
    uint64_t S;                /* perspective: Q.16 offset units per unit of x/depth, 2^48/tan_per_row */
    uint64_t tpr_q32;          /* perspective: tan(fov/2)/H, Q.32 (the frame's tan_per_row) */
    uint32_t W, H;
} qvr__vb_proj;

/* An inclusive pixel rectangle. */
typedef struct {
    int32_t x0, x1, y0, y1;
} qvr__vb_rect;

/* Everything a band's pass shares. */
typedef struct {
    const qvr_context *ctx;
    const qvr_frame *fr;
    qvr_stats *st;
    qvr__vb_axis ax[3];
    qvr__vb_proj P;
    int32_t last[3];
    size_t sy, sz;
    bool f2b, u8, leap;
    uint32_t t_stop;           /* UQ1.31; 0 = never (back to front) */
    uint32_t W;
    int32_t y0, y1;            /* the band's rows [y0, y1) */
    qvr__vb_pixel *px;         /* the band's pixels, row y at (y - y0) W */
    uint32_t active;           /* pixels still accumulating */
    uint64_t tests, segments, cells;
} qvr__vbuf;

/* ---- the visibility order ---- */

/* The block at rank r (0..nb-1) of the axis's order. */
static int32_t qvr__vb_block_at(const qvr__vb_axis *A, int32_t r)
{
    if (!A->f2b) r = A->nb - 1 - r;
    const int32_t bm = A->m >> QVR_BLOCK_LOG2, up = A->nb - bm;
    return r < up ? bm + r : bm - 1 - (r - up);
}

/* The cells of block b in the axis's order into seq; their count. */
static int32_t qvr__vb_cells_of(const qvr__vb_axis *A, int32_t b, int32_t seq[QVR__BLOCK])
{
    const int32_t lo = b << QVR_BLOCK_LOG2, bm = A->m >> QVR_BLOCK_LOG2;
    const int32_t hi = lo + (int32_t)QVR__BLOCK - 1 < A->last ? lo + (int32_t)QVR__BLOCK - 1 : A->last;
    int32_t n = 0;
    if (b > bm) {
        for (int32_t c = lo; c <= hi; c++) seq[n++] = c;
    } else if (b < bm) {
        for (int32_t c = hi; c >= lo; c--) seq[n++] = c;
    } else {
        for (int32_t c = A->m; c <= hi; c++) seq[n++] = c;
        for (int32_t c = A->m - 1; c >= lo; c--) seq[n++] = c;
    }
    if (!A->f2b)
        for (int32_t i = 0, j = n - 1; i < j; i++, j--) {
            const int32_t t = seq[i];
            seq[i] = seq[j];
            seq[j] = t;
        }
    return n;
}

/* Whether a walk with start cell c and step s on an axis moves away from the split m (front to
 * back: its cells follow the order). */
static bool qvr__vb_follows(int32_t c, int32_t s, int32_t m)
{
    return s == 0 || (s > 0 ? c >= m : c <= m);
}

/* ---- projection ---- */

static void qvr__vb_proj_setup(qvr__vb_proj *P, const qvr_frame *fr, uint32_t W, uint32_t H)
{
    P->persp = fr->perspective;
    P->W = W;
    P->H = H;
    const int32_t *basis[3] = {fr->right, fr->up, fr->fwd};
    for (int q = 0; q < 3; q++) {
        /* x, y, depth per index unit along a: basis_a / G_a (Q.40 R units) */
        int64_t kx[3], x0 = 0;
        for (int a = 0; a < 3; a++) {
            kx[a] = ((int64_t)basis[q][a] * ((int64_t)1 << 30)) / fr->G_q20[a];
            x0 -= qvr_mul_shr_i64(kx[a], fr->origin0[a], 24);   /* relative to the eye (IX origin) */
        }
        for (int a = 0; a < 3; a++) {
            /* orthographic: a = x 2H / hv in Q.32 offset units (kx Q.40 * 2H * 2^8 / hv_q16) */
            P->k[q][a] = P->persp ? kx[a] : qvr_signed_muldiv_i64(kx[a], (uint64_t)H << 9, (uint64_t)fr->view_height_q16);
        }
        P->o[q] = P->persp ? x0 : qvr_signed_muldiv_i64(x0, (uint64_t)H << 9, (uint64_t)fr->view_height_q16);
        int64_t e = 0;
        for (int a = 0; a < 3; a++) e += qvr__abs64(P->k[q][a]);
        P->eps[q] = (e >> QVR__VB_EPS_LOG2) + 1;
        P->cell_lo[q] = -P->eps[q];
        P->cell_hi[q] = P->eps[q];
        for (int a = 0; a < 3; a++) {
            if (P->k[q][a] < 0) P->cell_lo[q] += P->k[q][a];
            else P->cell_hi[q] += P->k[q][a];
        }
    }
    P->S = P->persp ? qvr_udiv64((uint64_t)1 << 48, (uint64_t)fr->tan_per_row_q32) : 0;
    P->tpr_q32 = (uint64_t)fr->tan_per_row_q32;
}

/* The range of quantity q over the index box [lo, hi] (corner coordinates), widened. */
static void qvr__vb_range(const qvr__vb_proj *P, int q, const int32_t lo[3], const int32_t hi[3], int64_t *vlo,
                          int64_t *vhi)
{
    int64_t a = P->o[q] - P->eps[q], b = P->o[q] + P->eps[q];
    for (int ax = 0; ax < 3; ax++) {
        const int64_t k = P->k[q][ax];
        const int64_t u = qvr__mul_count_i64(lo[ax], k), v = qvr__mul_count_i64(hi[ax], k);
        a += u < v ? u : v;
        b += u < v ? v : u;
    }
    *vlo = a;
    *vhi = b;
}

/* 2^62 / d for a depth d >= QVR__VB_NEAR_Q40 (Q.40), floor: below 2^32. The compiler's 64-bit
 * division (one instruction on 64-bit hosts; the run-time library's on 32-bit targets, a few
 * times faster there than qvr_udiv64's bit loop): two per projected box. */
static inline uint64_t qvr__vb_recip(int64_t d)
{
    return ((uint64_t)1 << 62) / (uint64_t)d;
}

/* x/d as a Q.16 offset (perspective) from r = 2^62/d (rounded either way: the rectangle's
 * margin holds the few 2^-16 this and the truncating products leave), clamped far outside any
 * image. x Q.40 below 2^51 and r below 2^32 (d >= 2^30): x r fits the 128-bit product, x/d
 * in Q.32 fits 64 bits. */
static int64_t qvr__vb_persp(const qvr__vb_proj *P, int64_t x, uint64_t r)
{
    const int64_t q = qvr_mul_shr_i64(x, (int64_t)r, 30);          /* x/d, Q.32 */
    const int64_t c = qvr_mul_shr_i64(q, (int64_t)P->S, 32);        /* offset, Q.16 */
    const int64_t lim = (int64_t)1 << 46;
    return c < -lim ? -lim : c > lim ? lim : c;
}

/* Pixels p with offset 2p+1-n in [clo, chi] (Q.16), as [*p0, *p1]. */
static void qvr__vb_pixels(int64_t clo, int64_t chi, uint32_t n, int32_t *p0, int32_t *p1)
{
    const int64_t base = (int64_t)(n - 1) << 16;
    const int64_t a = clo + base, b = chi + base;
    int64_t lo = -((-a) >> 17), hi = b >> 17;          /* ceil(a / 2^17), floor(b / 2^17) */
    if (lo < 0) lo = 0;
    if (hi > (int64_t)n - 1) hi = (int64_t)n - 1;
    if (hi < lo) { lo = 0; hi = -1; }
    *p0 = (int32_t)lo;
    *p1 = (int32_t)hi;
}

/* The offsets [alo, ahi] x [blo, bhi] (Q.16) of the perspective box whose lo corner has the
 * values c0[q] and whose edges along axis a change them by e[q][a], widened by eps: the hull of
 * its eight projected corners, each corner's x/d bounded over its widened x and d (two
 * divisions each). For boxes near the eye, where the bound over the whole box's x and d ranges
 * is far too wide. All corners lie in front (d - eps >= the near limit). */
static void qvr__vb_corners(const qvr__vb_proj *P, const int64_t c0[3], const int64_t e[3][3], int64_t off[4])
{
    off[0] = off[2] = INT64_MAX;
    off[1] = off[3] = INT64_MIN;
    for (int c = 0; c < 8; c++) {
        int64_t v[3];
        for (int q = 0; q < 3; q++)
            v[q] = c0[q] + ((c & 1) ? e[q][0] : 0) + ((c & 2) ? e[q][1] : 0) + ((c & 4) ? e[q][2] : 0);
        const uint64_t rn = qvr__vb_recip(v[2] - P->eps[2]), rf = qvr__vb_recip(v[2] + P->eps[2]);
        for (int q = 0; q < 2; q++) {
            const int64_t lo = v[q] - P->eps[q], hi = v[q] + P->eps[q];
            const int64_t a = qvr__vb_persp(P, lo, lo >= 0 ? rf : rn), b = qvr__vb_persp(P, hi, hi >= 0 ? rn : rf);
            if (a < off[2 * q]) off[2 * q] = a;
            if (b > off[2 * q + 1]) off[2 * q + 1] = b;
        }
    }
}

/* Whether the perspective box (lo corner values c0[q], edge changes e[q][a]) lies wholly outside
 * one side plane of the view's frustum: x > K d everywhere in it (or -x, y, -y), K = W tan/H for
 * x and H tan/H for y (the offsets |a| <= W, |b| <= H of the frame's rays), widened by eps. Such
 * a box is invisible (a point with d <= 0 is behind the eye). Linear in the position: the
 * minimum over the box is at a corner. */
static bool qvr__vb_outside_frustum(const qvr__vb_proj *P, const int64_t c0[3], const int64_t e[3][3])
{
    for (int side = 0; side < 4; side++) {
        const int q = side >> 1;                   /* x, x, y, y */
        const int64_t sg = (side & 1) ? -1 : 1;
        const int64_t K = (int64_t)(q == 0 ? P->W : P->H) * (int64_t)P->tpr_q32;   /* Q.32 */
        int64_t f = sg * c0[q] - qvr_mul_shr_i64(c0[2], K, 32);
        for (int a = 0; a < 3; a++) {
            const int64_t ea = sg * e[q][a] - qvr_mul_shr_i64(e[2][a], K, 32);
            if (ea < 0) f += ea;
        }
        if (f - P->eps[q] - qvr_mul_shr_i64(P->eps[2], K, 32) > 0) return true;
    }
    return false;
}

/* The pixel rectangle, within the frame's box and the band, of the box whose quantities range
 * over v[q] = [lo, hi] (widened), its lo corner's values c0[q] and its edges' changes e[q][a]
 * (unwidened); false when empty. */
static bool qvr__vb_rect_from(const qvr__vbuf *V, const int64_t v[3][2], const int64_t c0[3], const int64_t e[3][3],
                              qvr__vb_rect *r)
{
    const qvr__vb_proj *P = &V->P;
    int64_t alo, ahi, blo, bhi;
    bool full = false;
    if (!P->persp) {
        alo = v[0][0] >> 16;
        ahi = (v[0][1] >> 16) + 1;
        blo = v[1][0] >> 16;
        bhi = (v[1][1] >> 16) + 1;
    } else if (v[2][1] <= 0) {
        return false;                              /* behind the eye: no ray goes there */
    } else if (v[2][0] < QVR__VB_NEAR_Q40) {
        /* reaches the eye plane: the whole frame, unless the box lies wholly outside one side
         * of the view's frustum */
        if (qvr__vb_outside_frustum(P, c0, e)) return false;
        full = true;
        alo = ahi = blo = bhi = 0;
    } else if (v[2][1] > 2 * v[2][0]) {
        int64_t off[4];                            /* near the eye: corner by corner */
        qvr__vb_corners(P, c0, e, off);
        alo = off[0];
        ahi = off[1];
        blo = off[2];
        bhi = off[3];
    } else {
        /* x/d over x in [xlo, xhi], d in [dlo, dhi] (d > 0): two divisions per box */
        const uint64_t rn = qvr__vb_recip(v[2][0]), rf = qvr__vb_recip(v[2][1]);
        alo = qvr__vb_persp(P, v[0][0], v[0][0] >= 0 ? rf : rn);
        ahi = qvr__vb_persp(P, v[0][1], v[0][1] >= 0 ? rn : rf);
        blo = qvr__vb_persp(P, v[1][0], v[1][0] >= 0 ? rf : rn);
        bhi = qvr__vb_persp(P, v[1][1], v[1][1] >= 0 ? rn : rf);
    }
    const qvr_frame *fr = V->fr;
    int32_t x0 = fr->px0, x1 = fr->px1, y0 = fr->py0, y1 = fr->py1;
    if (!full) {
        int32_t p0, p1;
        qvr__vb_pixels(alo - QVR__VB_MARGIN_Q16, ahi + QVR__VB_MARGIN_Q16, P->W, &p0, &p1);
        if (p0 > x0) x0 = p0;
        if (p1 < x1) x1 = p1;
        /* rows count downwards: b = H-2py-1, so py's offset 2py+1-H is -b */
        qvr__vb_pixels(-bhi - QVR__VB_MARGIN_Q16, -blo + QVR__VB_MARGIN_Q16, P->H, &p0, &p1);
        if (p0 > y0) y0 = p0;
        if (p1 < y1) y1 = p1;
    }
    if (y0 < V->y0) y0 = V->y0;
    if (y1 > V->y1 - 1) y1 = V->y1 - 1;
    r->x0 = x0;
    r->x1 = x1;
    r->y0 = y0;
    r->y1 = y1;
    return x0 <= x1 && y0 <= y1;
}

/* The pixel rectangle of the index box [lo, hi] (a block); false when empty. */
static bool qvr__vb_box_rect(const qvr__vbuf *V, const int32_t lo[3], const int32_t hi[3], qvr__vb_rect *r)
{
    const qvr__vb_proj *P = &V->P;
    int64_t v[3][2], c0[3], e[3][3];
    for (int q = 0; q < (P->persp ? 3 : 2); q++) {
        qvr__vb_range(P, q, lo, hi, &v[q][0], &v[q][1]);
        c0[q] = P->o[q];
        for (int a = 0; a < 3; a++) {
            c0[q] += qvr__mul_count_i64(lo[a], P->k[q][a]);
            e[q][a] = qvr__mul_count_i64(hi[a] - lo[a], P->k[q][a]);
        }
    }
    return qvr__vb_rect_from(V, v, c0, e, r);
}

/* ---- a pixel's segment in a cell ---- */

/* The segment [t0, t1] (Q16.16) of pixel q's walk inside cell C, as its DDA would give it;
 * false when the walk does not pass C or passes it in less than one Q16.16 step. Crossing
 * parameters are Q16.32; the n-th crossing F + (n - 1) D is formed only below the ray's end
 * (D < t_end there, n < 2^11: the product fits int64). */
static inline bool qvr__vb_span(const qvr__vb_pixel *q, const int32_t C[3], const int32_t last[3], int32_t *t0,
                                int32_t *t1)
{
    const int64_t t_end = (int64_t)q->t_len << 16;
    int64_t enter = 0, X[3];
    int b_last = -1;
    for (int a = 0; a < 3; a++) {
        const int32_t s = q->step[a];
        if (s == 0) {
            if (C[a] != q->c0[a]) return false;
            X[a] = q->F[a];
            continue;
        }
        const int32_t n = (C[a] - q->c0[a]) * s;     /* crossings on this axis before C */
        if (n < 0) return false;
        const int64_t F = q->F[a];
        if (n == 0) {
            X[a] = F;
            continue;
        }
        if (F >= t_end) return false;
        const int64_t D = q->D[a];
        int64_t e = F;
        if (n > 1) {
            if (D >= t_end - F) return false;
            e = F + qvr__mul_count_i64(n - 1, D);
            if (e >= t_end) return false;
        }
        X[a] = e + D;
        if (e >= enter) {                            /* the last entering crossing (ties: axis) */
            enter = e;
            b_last = a;
        }
    }
    int a_min = 0;                                   /* the first leaving crossing (ties: axis) */
    if (X[1] < X[a_min]) a_min = 1;
    if (X[2] < X[a_min]) a_min = 2;
    const int64_t x = X[a_min];
    /* the DDA reaches C only if C's entering crossings all come before its first leaving one */
    if (enter > x || (enter == x && b_last >= a_min)) return false;
    const int32_t next = C[a_min] + q->step[a_min];
    const int64_t exit = (x >= t_end || next < 0 || next > last[a_min]) ? t_end : x;
    *t0 = (int32_t)(enter >> 16);
    *t1 = (int32_t)(exit >> 16);
    return *t1 > *t0;
}

/* ---- the band ---- */

/* Sets up the band's pixels: their rays' DDA starts, or empty, or marked for a ray. */
static void qvr__vb_band_setup(qvr__vbuf *V)
{
    const qvr_context *ctx = V->ctx;
    const qvr_frame *fr = V->fr;
    const uint32_t W = V->W, H = ctx->cfg.height;
    const uint32_t n[3] = {ctx->vol.nx, ctx->vol.ny, ctx->vol.nz};
    V->active = 0;
    for (int32_t py = V->y0; py < V->y1; py++) {
        for (uint32_t px = 0; px < W; px++) {
            qvr__vb_pixel *q = V->px + (size_t)(py - V->y0) * W + px;
            q->acc.c[0] = q->acc.c[1] = q->acc.c[2] = 0;
            q->acc.T = V->f2b ? QVR_UQ31_ONE : 0u;
            q->state = QVR__VB_NONE;
            if (py < fr->py0 || py > fr->py1 || (int32_t)px < fr->px0 || (int32_t)px > fr->px1) {
                V->st->pixels_skipped++;
                continue;
            }
            qvr_ray ray;
            if (!qvr__ray_setup(fr, px, (uint32_t)py, W, H, &ray)) continue;
            int32_t p[3], dir[3];
            for (int a = 0; a < 3; a++) {
                if (V->f2b) {
                    p[a] = ray.p_in[a];
                    dir[a] = ray.dir[a];
                } else {
                    /* the ray caster's backward walk: from the rounded exit point */
                    const int64_t e = (int64_t)ray.p_in[a] + (qvr__smul64(ray.t_len, ray.dir[a]) >> 30);
                    const int64_t top = ((int64_t)n[a] - 1) << 16;
                    p[a] = (int32_t)(e < 0 ? 0 : e > top ? top : e);
                    dir[a] = -ray.dir[a];
                }
            }
            qvr_dda d;
            qvr_dda_init(&d, p, dir, ray.t_len, n);
            bool follows = true;
            for (int a = 0; a < 3; a++) {
                q->F[a] = d.t_next[a];
                q->D[a] = d.t_delta[a];
                q->p[a] = p[a];
                q->dir[a] = dir[a];
                q->c0[a] = (int16_t)d.cell[a];
                q->step[a] = (int8_t)d.step[a];
                if (!fr->perspective || d.step[a] == 0) continue;
                const int32_t m = V->ax[a].m;
                if (V->f2b) {
                    follows = follows && qvr__vb_follows(d.cell[a], d.step[a], m);
                } else {
                    /* backwards the walk's cells reversed must follow the order from its end
                     * cell, near the entry point: bound that cell by the rounding slack */
                    const int32_t e = d.step[a] < 0 ? ray.p_in[a] - QVR__VB_END_SLACK_Q16
                                                    : ray.p_in[a] + QVR__VB_END_SLACK_Q16;
                    int32_t c = e < 0 ? 0 : e >> 16;
                    if (c > V->last[a]) c = V->last[a];
                    follows = follows && qvr__vb_follows(c, -d.step[a], m);
                }
            }
            q->t_len = ray.t_len;
            q->k = ray.k;
            if (!follows) {
                q->state = QVR__VB_FALLBACK;
                V->st->fallback_rays++;
                continue;
            }
            V->st->rays_cast++;
            if (d.done) continue;                    /* no segment: empty, as the ray's */
            q->state = QVR__VB_ACTIVE;
            V->active++;
        }
    }
}

/* Integrates one cell (its eight voxels read once) into the pixels of rectangle r. */
static void qvr__vb_cell(qvr__vbuf *V, const int32_t C[3], const qvr__vb_rect *r, qvr__integrals *I)
{
    int32_t v[8];
    const size_t i = (size_t)C[0] + V->sy * (size_t)C[1] + V->sz * (size_t)C[2];
    if (V->u8) qvr__cell_voxels(V->ctx->vol.voxels, i, V->sy, V->sz, true, v);
    else qvr__cell_voxels(V->ctx->vol.voxels, i, V->sy, V->sz, false, v);
    if (V->leap) {
        /* a transparent cell of a block that is not adds exactly nothing to any pixel (its
         * segments' values lie within its voxels' range): skipped as its block would be */
        int32_t lo = v[0], hi = v[0];
        for (int k = 1; k < 8; k++) {
            if (v[k] < lo) lo = v[k];
            if (v[k] > hi) hi = v[k];
        }
        if (qvr__range_transparent(V->ctx, (uint32_t)lo, (uint32_t)hi)) return;
    }
    V->tests += (uint64_t)(r->x1 - r->x0 + 1) * (uint64_t)(r->y1 - r->y0 + 1);
    for (int32_t py = r->y0; py <= r->y1; py++) {
        qvr__vb_pixel *row = V->px + (size_t)(py - V->y0) * V->W;
        for (int32_t px = r->x0; px <= r->x1; px++) {
            qvr__vb_pixel *q = row + px;
            if (q->state != QVR__VB_ACTIVE) continue;
            int32_t t0, t1;
            if (!qvr__vb_span(q, C, V->last, &t0, &t1)) continue;
            V->segments++;
            if (qvr__vbuffer_segment(V->ctx, v, C, q->p, q->dir, t0, t1, q->k, I, &q->acc, V->t_stop, V->f2b)) {
                q->state = QVR__VB_DONE;
                V->st->rays_terminated_early++;
                V->active--;
            }
        }
    }
}

/* Whether some pixel of rectangle r still accumulates: a block none of whose pixels does
 * (empty, or saturated: early termination) is skipped with its cells, which could change no
 * pixel. One look per pixel of the block's rectangle, against the block's cells' projections
 * and tests. */
static bool qvr__vb_any_active(const qvr__vbuf *V, const qvr__vb_rect *r)
{
    for (int32_t py = r->y0; py <= r->y1; py++) {
        const qvr__vb_pixel *row = V->px + (size_t)(py - V->y0) * V->W;
        for (int32_t px = r->x0; px <= r->x1; px++)
            if (row[px].state == QVR__VB_ACTIVE) return true;
    }
    return false;
}

/* The band's pass over the blocks and their cells in visibility order. */
static void qvr__vb_pass(qvr__vbuf *V)
{
    const qvr_context *ctx = V->ctx;
    qvr__integrals I;
    I.valid = false;
    int32_t sx[QVR__BLOCK], sy[QVR__BLOCK], sz[QVR__BLOCK];
    for (int32_t rz = 0; rz < V->ax[2].nb && V->active; rz++) {
        const int32_t bz = qvr__vb_block_at(&V->ax[2], rz);
        for (int32_t ry = 0; ry < V->ax[1].nb && V->active; ry++) {
            const int32_t by = qvr__vb_block_at(&V->ax[1], ry);
            for (int32_t rx = 0; rx < V->ax[0].nb && V->active; rx++) {
                const int32_t bx = qvr__vb_block_at(&V->ax[0], rx);
                const size_t b = (size_t)bx + ctx->nblk[0] * ((size_t)by + ctx->nblk[1] * (size_t)bz);
                if (V->leap && ctx->block_dist[b]) {
                    V->st->blocks_leapt++;
                    continue;
                }
                const int32_t B[3] = {bx, by, bz};
                int32_t lo[3], hi[3];
                for (int a = 0; a < 3; a++) {
                    lo[a] = B[a] << QVR_BLOCK_LOG2;
                    hi[a] = lo[a] + (int32_t)QVR__BLOCK;
                    if (hi[a] > V->last[a] + 1) hi[a] = V->last[a] + 1;
                }
                qvr__vb_rect r;
                if (!qvr__vb_box_rect(V, lo, hi, &r) || !qvr__vb_any_active(V, &r)) continue;
                const int32_t nx = qvr__vb_cells_of(&V->ax[0], bx, sx), ny = qvr__vb_cells_of(&V->ax[1], by, sy),
                              nz = qvr__vb_cells_of(&V->ax[2], bz, sz);
                const qvr__vb_proj *P = &V->P;
                const int nq = P->persp ? 3 : 2;
                for (int32_t kz = 0; kz < nz; kz++)
                    for (int32_t ky = 0; ky < ny; ky++) {
                        /* each quantity at the row's corner (x = 0), then one product per cell */
                        int64_t row[3];
                        for (int q = 0; q < nq; q++)
                            row[q] = P->o[q] + qvr__mul_count_i64(sy[ky], P->k[q][1]) +
                                     qvr__mul_count_i64(sz[kz], P->k[q][2]);
                        for (int32_t kx = 0; kx < nx; kx++) {
                            const int32_t C[3] = {sx[kx], sy[ky], sz[kz]};
                            int64_t v[3][2], c0[3];
                            for (int q = 0; q < nq; q++) {
                                c0[q] = row[q] + qvr__mul_count_i64(C[0], P->k[q][0]);
                                v[q][0] = c0[q] + P->cell_lo[q];
                                v[q][1] = c0[q] + P->cell_hi[q];
                            }
                            qvr__vb_rect cr;
                            V->cells++;
                            if (qvr__vb_rect_from(V, v, c0, P->k, &cr)) qvr__vb_cell(V, C, &cr, &I);
                        }
                    }
            }
        }
    }
}

size_t qvr__vbuffer_worker_bytes(const qvr_render_config *c)
{
    const size_t rows = c->vbuffer_rows ? c->vbuffer_rows : c->height;
    return rows * (size_t)c->width * sizeof(qvr__vb_pixel);
}

qvr_status qvr__vbuffer_rows(const qvr_context *ctx, const qvr_frame *fr, uint32_t row0, uint32_t row1,
                             void *mem, qvr_stats *st, qvr__row_fn row_fn, void *job)
{
    qvr__vbuf V;
    V.ctx = ctx;
    V.fr = fr;
    V.st = st;
    V.W = ctx->cfg.width;
    V.f2b = ctx->cfg.order == QVR_ORDER_FRONT_TO_BACK;
    V.u8 = ctx->vol.type == QVR_VOXEL_U8;
    V.leap = ctx->cfg.leap;
    /* stop once T <= 1 - ert (the ray caster's rule); back to front never stops */
    V.t_stop = ctx->cfg.ert >= 65536u || !V.f2b ? 0u : QVR_UQ31_ONE - (ctx->cfg.ert << 15) + 1u;
    V.sy = ctx->vol.nx;
    V.sz = (size_t)ctx->vol.nx * ctx->vol.ny;
    V.px = (qvr__vb_pixel *)mem;
    const uint32_t n[3] = {ctx->vol.nx, ctx->vol.ny, ctx->vol.nz};
    bool cells = true;
    for (int a = 0; a < 3; a++) {
        V.last[a] = (int32_t)n[a] - 2;
        if (V.last[a] < 0) cells = false;
        qvr__vb_axis *A = &V.ax[a];
        A->last = V.last[a] < 0 ? 0 : V.last[a];
        A->nb = (int32_t)ctx->nblk[a];
        A->f2b = V.f2b;
        if (!fr->perspective) {
            A->m = fr->cached_dir[a] < 0 ? A->last : 0;
        } else {
            const int64_t e = fr->origin0[a] >> 24;  /* the eye's cell (floor), clamped */
            A->m = e < 0 ? 0 : e > A->last ? A->last : (int32_t)e;
        }
    }
    qvr__vb_proj_setup(&V.P, fr, V.W, ctx->cfg.height);
    const uint32_t band = ctx->cfg.vbuffer_rows ? ctx->cfg.vbuffer_rows : row1 - row0;
    V.tests = V.segments = V.cells = 0;
    for (uint32_t y0 = row0; y0 < row1; y0 += band) {
        V.y0 = (int32_t)y0;
        V.y1 = (int32_t)(y0 + band < row1 ? y0 + band : row1);
#if QVR_ENABLE_SPLAT
        st->bands++;
#endif
        qvr__vb_band_setup(&V);
        if (cells) qvr__vb_pass(&V);
        for (int32_t py = V.y0; py < V.y1; py++) {
            qvr__vb_pixel *row = V.px + (size_t)(py - V.y0) * V.W;
            for (uint32_t px = 0; px < V.W; px++) {
                qvr__vb_pixel *q = row + px;
                if (q->state == QVR__VB_FALLBACK) {
                    qvr_ray ray;
                    qvr_ray_result r;
                    (void)qvr__ray_setup(fr, px, (uint32_t)py, V.W, ctx->cfg.height, &ray);
                    qvr__cast(ctx, &ray, &r, st);
                    q->acc.c[0] = r.c[0];
                    q->acc.c[1] = r.c[1];
                    q->acc.c[2] = r.c[2];
                    q->acc.T = r.T;
                } else if (!V.f2b) {
                    q->acc.T = QVR_UQ31_ONE - q->acc.T;  /* back to front: hand out T = 1 - A */
                }
            }
            const qvr_status s = row_fn(job, (uint32_t)py, (const uint32_t *)(const void *)row,
                                        (uint32_t)(sizeof(qvr__vb_pixel) / sizeof(uint32_t)));
            if (s != QVR_OK) return s;
        }
    }
    st->samples += V.segments;
    st->cells_visited += V.cells;
    st->pixel_tests += V.tests;
    return QVR_OK;
}

#endif
