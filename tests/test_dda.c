/*
 * test_dda.c - the 3D DDA (src/qvr_dda.c) against a brute-force enumeration in long double.
 *
 * Each ray is generated and clipped to the domain in double, then converted to the DDA's inputs
 * exactly as a renderer does (p_in Q16.16, unit dir Q2.30, t_len Q16.16). The reference works
 * from the same quantised inputs, converted back to long double without error, so both walk
 * exactly the same mathematical ray p(t) = p_in + t*dir, t in [0, t_len] (t counts along the
 * quantised dir, whatever its norm, as the DDA does).
 *
 * Reference ("brute force"): every crossing of every integer plane x = i, y = j, z = k in
 * (0, t_len) is listed, sorted, and each interval between successive crossings is assigned the
 * cell containing its midpoint; intervals of positive length are the cells the ray really
 * crosses. Independently, for any cell the exact parameter interval in which the ray lies in it
 * (slab intersection) is computed to check what the DDA reports for that cell.
 *
 * Tolerance DDA_EPS_T = 2 LSB of Q16.16 (2^-15 index units), justified by the DDA's arithmetic
 * (qvr_dda.h): crossing parameters are Q16.32 with D = floor(2^62/dir) (error < 2^-32 per
 * crossing, so < 2^-20 after 2^12 crossings) and the first crossing truncated (< 2^-32); each
 * reported t is then truncated to Q16.16 (< 1 LSB). So a segment boundary is within 1 LSB +
 * 2^-20 of the exact crossing; 2 LSB leaves margin. Cells that the exact ray crosses for less
 * than 2 * DDA_EPS_T (only near exact ties: passing through an edge or a corner) may be
 * skipped, and a DDA segment may belong to a cell that the exact ray only touches, provided it
 * lies within DDA_EPS_T of that cell ("the documented tolerance at exact ties").
 */
#include "test_common.h"

#include <math.h>
#include <string.h>

#include "qvr_dda.h"

#define DDA_EPS_T (2.0L / 65536.0L)
#define MAX_SEGS 4096

typedef struct {
    uint32_t n[3];
    int32_t p_in[3], dir[3], t_len;
    /* The same ray in long double (exact conversions of the quantised inputs). */
    long double p[3], d[3], len;
} ray_case;

typedef struct {
    int32_t cell[3];
    long double t0, t1;
} ref_seg;

static unsigned long n_rays, n_segments, n_ties_skipped, n_exact_len;

static int32_t q16_round(double x) { return (int32_t)llround(x * 65536.0); }

/* Slab clip of p + t*d against the domain [0, n-1]^3 in double: false if it misses. */
static bool clip_domain(const double p[3], const double d[3], const uint32_t n[3], double *t_in,
                        double *t_out)
{
    double lo = -INFINITY, hi = INFINITY;
    for (int a = 0; a < 3; a++) {
        double mx = (double)n[a] - 1.0;
        if (d[a] == 0.0) {
            if (p[a] < 0.0 || p[a] > mx) return false;
            continue;
        }
        double t0 = (0.0 - p[a]) / d[a], t1 = (mx - p[a]) / d[a];
        if (t0 > t1) {
            double s = t0;
            t0 = t1;
            t1 = s;
        }
        lo = fmax(lo, t0);
        hi = fmin(hi, t1);
    }
    *t_in = lo;
    *t_out = hi;
    return lo < hi;
}

/* Exact parameter interval [*e0, *e1] in which the quantised ray lies in the closed cell c
 * (possibly empty: *e0 > *e1). */
static void cell_interval(const ray_case *rc, const int32_t c[3], long double *e0, long double *e1)
{
    long double lo = 0, hi = rc->len;
    for (int a = 0; a < 3; a++) {
        if (rc->d[a] == 0) {
            if (rc->p[a] < c[a] || rc->p[a] > c[a] + 1) lo = 1, hi = 0;
            continue;
        }
        long double t0 = (c[a] - rc->p[a]) / rc->d[a], t1 = (c[a] + 1 - rc->p[a]) / rc->d[a];
        if (t0 > t1) {
            long double s = t0;
            t0 = t1;
            t1 = s;
        }
        if (t0 > lo) lo = t0;
        if (t1 < hi) hi = t1;
    }
    *e0 = lo;
    *e1 = hi;
}

static int cmp_ld(const void *a, const void *b)
{
    long double x = *(const long double *)a, y = *(const long double *)b;
    return (x > y) - (x < y);
}

/* The brute-force list of cells (with their intervals) the exact ray crosses with positive
 * length, in order; also the parameter where it leaves the grid (or len). */
static size_t reference_cells(const ray_case *rc, ref_seg *out, size_t cap, long double *t_stop)
{
    static long double ev[3 * 2100 + 2];
    size_t ne = 0;
    ev[ne++] = 0;
    for (int a = 0; a < 3; a++) {
        if (rc->d[a] == 0) continue;
        for (uint32_t i = 0; i < rc->n[a]; i++) {
            long double t = ((long double)i - rc->p[a]) / rc->d[a];
            if (t > 0 && t < rc->len) ev[ne++] = t;
        }
    }
    ev[ne++] = rc->len;
    qsort(ev, ne, sizeof ev[0], cmp_ld);
    size_t ns = 0;
    *t_stop = 0;
    for (size_t k = 0; k + 1 < ne; k++) {
        long double t0 = ev[k], t1 = ev[k + 1];
        if (!(t1 > t0)) continue;
        long double tm = 0.5L * (t0 + t1);
        int32_t c[3];
        bool inside = true;
        for (int a = 0; a < 3; a++) {
            long double x = rc->p[a] + tm * rc->d[a];
            int32_t last = (int32_t)rc->n[a] - 2;
            if (x < 0 || x > last + 1) inside = false;
            int32_t ci = (int32_t)floorl(x);
            if (ci > last) ci = last; /* a ray lying in the far face (d = 0) */
            c[a] = ci;
        }
        if (!inside) break; /* left the grid: the rest is outside the volume */
        if (ns > 0 && !memcmp(out[ns - 1].cell, c, sizeof c)) {
            out[ns - 1].t1 = t1; /* same cell across a tie of two planes */
        } else {
            if (ns == cap) fail_msg("reference: too many cells");
            memcpy(out[ns].cell, c, sizeof c);
            out[ns].t0 = t0;
            out[ns].t1 = t1;
            ns++;
        }
        *t_stop = t1;
    }
    return ns;
}

static void describe(const ray_case *rc)
{
    print_message("ray: n = %u,%u,%u p_in = {%d, %d, %d} dir = {%d, %d, %d} t_len = %d\n",
                  rc->n[0], rc->n[1], rc->n[2], rc->p_in[0], rc->p_in[1], rc->p_in[2],
                  rc->dir[0], rc->dir[1], rc->dir[2], rc->t_len);
}

#define RAY_FAIL(rc, ...)                                                                      \
    do {                                                                                       \
        describe(rc);                                                                          \
        fail_msg(__VA_ARGS__);                                                                 \
    } while (0)

static void check_ray(ray_case *rc)
{
    for (int a = 0; a < 3; a++) {
        rc->p[a] = rc->p_in[a] / 65536.0L;
        rc->d[a] = rc->dir[a] / 1073741824.0L;
    }
    rc->len = rc->t_len / 65536.0L;
    n_rays++;

    static qvr_dda_segment seg[MAX_SEGS];
    size_t ns = 0;
    qvr_dda dda;
    qvr_dda_init(&dda, rc->p_in, rc->dir, rc->t_len, rc->n);
    while (ns < MAX_SEGS && qvr_dda_next(&dda, &seg[ns])) ns++;
    if (ns == MAX_SEGS) RAY_FAIL(rc, "DDA does not terminate (more than %d segments)", MAX_SEGS);
    qvr_dda_segment extra;
    if (qvr_dda_next(&dda, &extra)) RAY_FAIL(rc, "DDA yields a segment after returning false");
    n_segments += ns;

    bool degenerate = rc->n[0] < 2 || rc->n[1] < 2 || rc->n[2] < 2 || rc->t_len <= 0;
    if (degenerate) {
        if (ns != 0) RAY_FAIL(rc, "a ray with no cells gave %zu segments", ns);
        return;
    }

    static ref_seg ref[MAX_SEGS];
    long double t_stop;
    size_t nr = reference_cells(rc, ref, MAX_SEGS, &t_stop);
    /* Where the exact ray leaves the grid before t_len (the caller clipped in another
     * precision), the DDA ends its last segment at t_len anyway (qvr_dda.c: "leaving the grid
     * ends the ray exactly at t_len"): the last segment may run past its cell by that slack. */
    bool leaves_early = t_stop < rc->len;

    /* Segments: positive length, contiguous from 0, distinct cells in the grid, each step to a
     * cell adjacent in every axis by at most 1 (so nothing is jumped over). */
    int64_t sum = 0;
    for (size_t k = 0; k < ns; k++) {
        const qvr_dda_segment *s = &seg[k];
        if (s->t1 <= s->t0) RAY_FAIL(rc, "segment %zu has length %d <= 0", k, s->t1 - s->t0);
        if (s->t0 != (k == 0 ? 0 : seg[k - 1].t1))
            RAY_FAIL(rc, "segment %zu starts at %d, previous ended at %d", k, s->t0,
                     k ? seg[k - 1].t1 : 0);
        for (int a = 0; a < 3; a++)
            if (s->cell[a] < 0 || s->cell[a] > (int32_t)rc->n[a] - 2)
                RAY_FAIL(rc, "segment %zu cell %d,%d,%d is outside the grid", k, s->cell[0],
                         s->cell[1], s->cell[2]);
        if (k > 0)
            for (int a = 0; a < 3; a++)
                if (abs(s->cell[a] - seg[k - 1].cell[a]) > 1)
                    RAY_FAIL(rc, "segment %zu jumps from cell %d to %d on axis %d", k,
                             seg[k - 1].cell[a], s->cell[a], a);
        for (size_t j = 0; j < k; j++)
            if (!memcmp(seg[j].cell, s->cell, sizeof s->cell))
                RAY_FAIL(rc, "cell %d,%d,%d visited twice (segments %zu and %zu)", s->cell[0],
                         s->cell[1], s->cell[2], j, k);
        /* The ray really is in (or within DDA_EPS_T of) the reported cell over [t0, t1]. */
        long double e0, e1;
        cell_interval(rc, s->cell, &e0, &e1);
        bool last_seg = k + 1 == ns;
        if (last_seg && leaves_early && s->t1 == rc->t_len && e1 >= t_stop - DDA_EPS_T)
            e1 = rc->len; /* the exit cell, extended to t_len (see above) */
        if (s->t0 / 65536.0L < e0 - DDA_EPS_T || s->t1 / 65536.0L > e1 + DDA_EPS_T)
            RAY_FAIL(rc, "segment %zu: cell %d,%d,%d for t in [%.8Lf, %.8Lf], but the ray is in "
                         "it for [%.8Lf, %.8Lf]", k, s->cell[0], s->cell[1], s->cell[2],
                     s->t0 / 65536.0L, s->t1 / 65536.0L, e0, e1);
        sum += s->t1 - s->t0;
    }

    /* Every cell the exact ray crosses for more than 2 * DDA_EPS_T is visited, with matching
     * entry and exit parameters, in the reference's order. Axes along which the ray does not
     * move (d = 0) with the ray lying exactly in a cell face are ambiguous (both cells contain
     * the ray); only the moving axes are compared there (the segment check above already
     * verified that the DDA's cell contains the ray). */
    size_t next_k = 0;
    for (size_t r = 0; r < nr; r++) {
        if (ref[r].t1 - ref[r].t0 <= 2 * DDA_EPS_T) {
            n_ties_skipped++;
            continue;
        }
        size_t k;
        for (k = next_k; k < ns; k++) {
            bool same = true;
            for (int a = 0; a < 3; a++) {
                bool face_tie = rc->d[a] == 0 && rc->p[a] == floorl(rc->p[a]);
                if (!face_tie && seg[k].cell[a] != ref[r].cell[a]) same = false;
            }
            if (same) break;
        }
        if (k == ns)
            RAY_FAIL(rc, "cell %d,%d,%d (t in [%.8Lf, %.8Lf]) not visited in order", ref[r].cell[0],
                     ref[r].cell[1], ref[r].cell[2], ref[r].t0, ref[r].t1);
        long double want_t1 = ref[r].t1;
        if (r + 1 == nr && k + 1 == ns && leaves_early) want_t1 = rc->len; /* extended exit */
        if (fabsl(seg[k].t0 / 65536.0L - ref[r].t0) > DDA_EPS_T ||
            fabsl(seg[k].t1 / 65536.0L - want_t1) > DDA_EPS_T)
            RAY_FAIL(rc, "cell %d,%d,%d: DDA t [%.8Lf, %.8Lf], exact [%.8Lf, %.8Lf]",
                     ref[r].cell[0], ref[r].cell[1], ref[r].cell[2], seg[k].t0 / 65536.0L,
                     seg[k].t1 / 65536.0L, ref[r].t0, ref[r].t1);
        next_k = k + 1;
    }
    /* Total length: exactly t_len, the segments being contiguous from 0 (qvr_dda.h: "their
     * lengths add up exactly"; the last one ends at t_len). */
    if (nr > 0 || ns > 0) {
        n_exact_len++;
        if (sum != rc->t_len)
            RAY_FAIL(rc, "segment lengths add up to %lld, t_len is %d (exact ray leaves the grid "
                         "at %.8Lf)", (long long)sum, rc->t_len, t_stop);
    }
}

/* ---- ray generators ------------------------------------------------------------------------ */

static void random_dims(test_rng *r, uint32_t n[3])
{
    for (int a = 0; a < 3; a++) n[a] = 2u + (uint32_t)(rng_u64(r) % 11u); /* 2..12 */
    if (rng_u64(r) % 8 == 0) n[rng_u64(r) % 3] = 2u + (uint32_t)(rng_u64(r) % 700u);
}

static void random_unit(test_rng *r, double d[3])
{
    double s;
    do {
        for (int a = 0; a < 3; a++) d[a] = rng_range(r, -1, 1);
        s = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    } while (s < 1e-4 || s > 1);
    s = sqrt(s);
    for (int a = 0; a < 3; a++) d[a] /= s;
}

/* A coordinate in [0, m]: uniform, or snapped onto a plane (integer), a cell centre, or a face. */
static double random_coord(test_rng *r, double m)
{
    double x = rng_range(r, 0, m);
    switch (rng_u64(r) % 6) {
    case 0: return floor(x);
    case 1: return floor(x) + 0.5 > m ? m : floor(x) + 0.5;
    case 2: return rng_u64(r) & 1 ? 0.0 : m;
    default: return x;
    }
}

/* Quantises a double ray (origin inside or outside) the way a renderer does and checks it.
 * frac_len < 1 shortens the chord (rays that end inside the volume). */
static void quantise_and_check(const double o[3], const double d[3], const uint32_t n[3],
                               double frac_len, bool dir_exact_axes)
{
    double t_in, t_out;
    if (!clip_domain(o, d, n, &t_in, &t_out)) return;
    if (t_in < 0) t_in = 0; /* origin inside: the ray starts there */
    if (t_out <= t_in) return;
    ray_case rc;
    memset(&rc, 0, sizeof rc);
    memcpy(rc.n, n, sizeof rc.n);
    for (int a = 0; a < 3; a++) {
        int32_t p = q16_round(o[a] + t_in * d[a]);
        int32_t hi = ((int32_t)n[a] - 1) << 16;
        rc.p_in[a] = p < 0 ? 0 : p > hi ? hi : p;
        rc.dir[a] = (int32_t)llround(d[a] * 1073741824.0);
        if (dir_exact_axes && d[a] == 0) rc.dir[a] = 0;
    }
    rc.t_len = q16_round((t_out - t_in) * frac_len);
    check_ray(&rc);
}

static void test_dda_random_rays(void **state)
{
    (void)state;
    test_rng r = {test_seed(101)};
    for (int i = 0; i < 160000; i++) {
        uint32_t n[3];
        random_dims(&r, n);
        double d[3], o[3], target[3];
        random_unit(&r, d);
        for (int a = 0; a < 3; a++) target[a] = rng_range(&r, 0, n[a] - 1.0);
        bool inside = rng_u64(&r) & 1;
        double back = inside ? rng_range(&r, 0, 1) * (n[0] + n[1] + n[2]) : 3.0 * (n[0] + n[1] + n[2]);
        for (int a = 0; a < 3; a++) o[a] = target[a] - back * d[a];
        quantise_and_check(o, d, n, rng_u64(&r) % 4 == 0 ? rng_unit(&r) : 1.0, false);
    }
}

static void test_dda_axis_parallel(void **state)
{
    (void)state;
    test_rng r = {test_seed(102)};
    for (int i = 0; i < 24000; i++) {
        uint32_t n[3];
        random_dims(&r, n);
        int axis = (int)(rng_u64(&r) % 3);
        double d[3] = {0, 0, 0}, o[3];
        d[axis] = rng_u64(&r) & 1 ? 1.0 : -1.0;
        for (int a = 0; a < 3; a++) o[a] = random_coord(&r, n[a] - 1.0);
        if (rng_u64(&r) & 1) o[axis] = d[axis] > 0 ? -2.5 : n[axis] + 1.5; /* from outside */
        quantise_and_check(o, d, n, rng_u64(&r) % 3 == 0 ? rng_unit(&r) : 1.0, true);
    }
}

static void test_dda_in_plane(void **state)
{
    (void)state;
    test_rng r = {test_seed(103)};
    for (int i = 0; i < 32000; i++) {
        uint32_t n[3];
        random_dims(&r, n);
        int flat = (int)(rng_u64(&r) % 3);
        double d[3], o[3];
        random_unit(&r, d);
        d[flat] = 0;
        double s = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (s < 1e-3) continue;
        for (int a = 0; a < 3; a++) d[a] /= s;
        double target[3];
        for (int a = 0; a < 3; a++) target[a] = random_coord(&r, n[a] - 1.0);
        double back = rng_u64(&r) & 1 ? 0.0 : 2.0 * (n[0] + n[1] + n[2]);
        for (int a = 0; a < 3; a++) o[a] = target[a] - back * d[a];
        quantise_and_check(o, d, n, 1.0, true);
    }
}

/* Grazing: nearly parallel to a face (a tiny Q2.30 component), lying in a boundary face, or
 * skimming along a face at distance 1 LSB. */
static void test_dda_grazing(void **state)
{
    (void)state;
    test_rng r = {test_seed(104)};
    for (int i = 0; i < 32000; i++) {
        uint32_t n[3];
        random_dims(&r, n);
        ray_case rc;
        memset(&rc, 0, sizeof rc);
        memcpy(rc.n, n, sizeof rc.n);
        int flat = (int)(rng_u64(&r) % 3);
        double d[3];
        random_unit(&r, d);
        d[flat] = 0;
        double s = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (s < 1e-3) continue;
        for (int a = 0; a < 3; a++) rc.dir[a] = (int32_t)llround(d[a] / s * 1073741824.0);
        /* tiny component along the flat axis, either sign, or exactly none */
        int32_t tiny = (int32_t)(rng_u64(&r) % 2000u);
        rc.dir[flat] = rng_u64(&r) % 4 == 0 ? 0 : (rng_u64(&r) & 1 ? tiny : -tiny);
        /* start on a face or a plane of the flat axis, or 1 LSB off it */
        int32_t hi = ((int32_t)n[flat] - 1) << 16;
        int32_t face = rng_u64(&r) & 1 ? 0 : hi;
        if (rng_u64(&r) % 3 == 0) face = (int32_t)(rng_u64(&r) % n[flat]) << 16;
        int32_t off = (int32_t)(rng_u64(&r) % 3) - 1;
        int32_t pf = face + off;
        rc.p_in[flat] = pf < 0 ? 0 : pf > hi ? hi : pf;
        for (int a = 0; a < 3; a++)
            if (a != flat)
                rc.p_in[a] = q16_round(random_coord(&r, n[a] - 1.0));
        /* length: up to the exit along the moving axes (in long double, quantised inputs), so
         * the exact ray ends inside or on the boundary */
        long double len = 1e30L;
        for (int a = 0; a < 3; a++) {
            if (rc.dir[a] == 0) continue;
            long double dd = rc.dir[a] / 1073741824.0L, p = rc.p_in[a] / 65536.0L;
            long double t = dd > 0 ? ((long double)n[a] - 1 - p) / dd : -p / dd;
            if (t < len) len = t;
        }
        if (len <= 0 || len > 30000) continue;
        rc.t_len = (int32_t)floorl(len * 65536.0L * (rng_u64(&r) & 1 ? 1.0L : rng_unit(&r)));
        check_ray(&rc);
    }
}

/* Through lattice points (corners of cells) and edges, with exact ties in the quantised
 * inputs: starts exactly at a lattice point, directions whose components have equal magnitude
 * (simultaneous crossings on two or three axes), and rays aimed through an edge from outside. */
static void test_dda_corners_and_edges(void **state)
{
    (void)state;
    test_rng r = {test_seed(105)};
    for (int i = 0; i < 48000; i++) {
        uint32_t n[3];
        random_dims(&r, n);
        ray_case rc;
        memset(&rc, 0, sizeof rc);
        memcpy(rc.n, n, sizeof rc.n);
        int kind = (int)(rng_u64(&r) % 3);
        if (kind == 0) {
            /* lattice start, diagonal direction: components 0 or +-m with the same m */
            int32_t m = (int32_t)(rng_u64(&r) % 3 == 0 ? 619925131 /* 2^30/sqrt(3) */
                                                       : 759250125 /* 2^30/sqrt(2) */);
            int nz = 0;
            for (int a = 0; a < 3; a++) {
                int32_t sgn = (int32_t)(rng_u64(&r) % 3) - 1;
                rc.dir[a] = sgn * m;
                nz += sgn != 0;
                rc.p_in[a] = (int32_t)(rng_u64(&r) % n[a]) << 16;
            }
            if (nz == 0) continue;
        } else if (kind == 1) {
            /* lattice start, random direction */
            double d[3];
            random_unit(&r, d);
            for (int a = 0; a < 3; a++) {
                rc.dir[a] = (int32_t)llround(d[a] * 1073741824.0);
                rc.p_in[a] = (int32_t)(rng_u64(&r) % n[a]) << 16;
            }
        } else {
            /* from outside through a lattice point or an edge (two integer coordinates) */
            double d[3], o[3], target[3];
            random_unit(&r, d);
            for (int a = 0; a < 3; a++) target[a] = (double)(rng_u64(&r) % n[a]);
            if (rng_u64(&r) & 1) {
                int a = (int)(rng_u64(&r) % 3);
                target[a] = rng_range(&r, 0, n[a] - 1.0);
            }
            for (int a = 0; a < 3; a++) o[a] = target[a] - 2.0 * (n[0] + n[1] + n[2]) * d[a];
            quantise_and_check(o, d, n, 1.0, false);
            continue;
        }
        long double len = 1e30L;
        for (int a = 0; a < 3; a++) {
            if (rc.dir[a] == 0) continue;
            long double dd = rc.dir[a] / 1073741824.0L, p = rc.p_in[a] / 65536.0L;
            long double t = dd > 0 ? ((long double)n[a] - 1 - p) / dd : -p / dd;
            if (t < len) len = t;
        }
        if (len <= 0 || len > 30000) continue;
        rc.t_len = (int32_t)floorl(len * 65536.0L);
        check_ray(&rc);
    }
}

/* Degenerate inputs: zero length, an axis with one voxel (no cells), t_len of 1 LSB. */
static void test_dda_degenerate(void **state)
{
    (void)state;
    ray_case rc;
    memset(&rc, 0, sizeof rc);
    rc.n[0] = rc.n[1] = rc.n[2] = 4;
    rc.dir[0] = 1 << 30;
    rc.t_len = 0;
    check_ray(&rc); /* zero length: no segment */
    rc.t_len = 1;
    check_ray(&rc); /* one LSB: one segment of length 1 */
    rc.t_len = 3 << 16;
    rc.n[2] = 1;
    check_ray(&rc); /* a flat volume has no cells */
    rc.n[2] = 2;
    rc.p_in[0] = 3 << 16;
    rc.dir[0] = -(1 << 30);
    check_ray(&rc); /* from the far face backwards along x */
    rc.p_in[0] = 0;
    rc.dir[0] = 0;
    rc.dir[1] = 1 << 30;
    check_ray(&rc);
}

static int report(void **state)
{
    (void)state;
    printf("    test_dda: %lu rays, %lu segments; %lu rays checked for exact total length; %lu "
           "reference cells shorter than 2*eps (ties) allowed to be skipped\n",
           n_rays, n_segments, n_exact_len, n_ties_skipped);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dda_degenerate),
        cmocka_unit_test(test_dda_axis_parallel),
        cmocka_unit_test(test_dda_in_plane),
        cmocka_unit_test(test_dda_grazing),
        cmocka_unit_test(test_dda_corners_and_edges),
        cmocka_unit_test(test_dda_random_rays),
    };
    return cmocka_run_group_tests_name("test_dda", tests, NULL, report);
}
