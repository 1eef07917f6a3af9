/*
 * qvr_camera.c - the orbit camera and per-pixel ray generation, in fixed point.
 *
 * The world is scaled by 1/R (R: bounding-sphere radius) so that any volume, spacing and eye
 * distance fits: unit vectors are Q2.30, the eye Q16.46. Index space is reached through
 * G_a = R / s_a (index units per R, Q.20). Ray origins are kept in IX = Q40.24 and directions
 * in Q.32 until the ray is re-centred on its closest approach to the domain's centre; only then
 * is it clipped to the domain and narrowed to the DDA's Q16.16 / Q2.30. All of this is set-up
 * arithmetic (per frame or per ray); it uses exact 64- and 128-bit products and divisions and
 * never runs per sample.
 */
#include "qvr_internal.h"


/* n / d rounded toward zero (as C's division), by the divisor of |d|: exact, no division. */
static inline int64_t qvr__div_trunc(int64_t n, int32_t d, const qvr__divisor *ad)
{
    const uint64_t q = qvr__divisor_div(ad, (uint64_t)qvr__abs64(n));
    return (n < 0) != (d < 0) ? -(int64_t)q : (int64_t)q;
}


static int qvr__min_int(int a, int b) { return a < b ? a : b; }

/* floor(a*b*2^e / c) for unsigned a, b, c, any sign of e, saturating at UINT64_MAX: the power
 * of two goes first into a's and b's free high bits (or c's), and only what is left shortens an
 * operand. */
static uint64_t qvr__scaled_ratio(uint64_t a, uint64_t b, int e, uint64_t c)
{
    int s;
    if (e > 0) { s = qvr__min_int(63 - qvr__bitlen64(a), e); a <<= s; e -= s; }
    if (e > 0) { s = qvr__min_int(63 - qvr__bitlen64(b), e); b <<= s; e -= s; }
    if (e < 0) { s = qvr__min_int(63 - qvr__bitlen64(c), -e); c <<= s; e += s; }
    if (e > 0) {
        if (qvr__bitlen64(c) <= e) return UINT64_MAX;
        c >>= e;
    }
    if (e < 0) {
        int need = -e;
        s = a > 1 ? qvr__min_int(qvr__bitlen64(a) - 1, need) : 0;
        a >>= s;
        need -= s;
        s = b > 1 ? qvr__min_int(qvr__bitlen64(b) - 1, need) : 0;
        b >>= s;
        need -= s;
        if (need > 0) return 0;
    }
    return qvr_muldiv_u64(a, b, c);
}

/*
 * From an index-space direction e (Q.32, per unit of the ray parameter) whose world length is
 * |d| (Q16.16, in R units), the DDA's unit direction, the unit distances per index length and
 * the uniform step in index length. False for a zero direction.
 */
static bool qvr__direction(const qvr_frame *fr, const int64_t e[3], uint32_t d_q16, int32_t dir[3],
                           qvr__len *k, int64_t *h_q32)
{
    uint64_t m = 0;
    for (int a = 0; a < 3; a++) if ((uint64_t)qvr__abs64(e[a]) > m) m = (uint64_t)qvr__abs64(e[a]);
    if (m == 0) return false;
    int sh = qvr__bitlen64(m) - 30;
    int32_t es[3];
    uint64_t sum = 0;
    for (int a = 0; a < 3; a++) {
        int64_t ae = qvr__abs64(e[a]);
        int64_t v = sh >= 0 ? ae >> sh : ae << -sh;
        es[a] = (int32_t)(e[a] < 0 ? -v : v);
        sum += (uint64_t)qvr__smul64(es[a], es[a]);
    }
    uint32_t ls = qvr_isqrt64(sum);
    if (ls == 0) return false;
    for (int a = 0; a < 3; a++) dir[a] = (int32_t)(qvr__smul64(es[a], 1 << 30) / (int64_t)ls);
    /* k = |d| G_min / (L ud), L = ls * 2^(sh-32): k_q32 = D16 * G20 * 2^(44-sh) / (ls * U16) */
    uint64_t kq = qvr__scaled_ratio(d_q16, (uint64_t)fr->g_min_q20, 44 - sh,
                                    qvr__umul64(ls, fr->unit_q16));
    *k = qvr__len_from_u64(kq, 32);
    /* h = step L / (|d| G_min): h_q32 = S16 * ls * 2^(sh+20) / (D16 * G20) */
    uint64_t den = (uint64_t)d_q16;
    uint64_t g = (uint64_t)fr->g_min_q20;
    int e2 = sh + 20;
    int excess = qvr__bitlen64(den) + qvr__bitlen64(g) - 63;
    if (excess > 0) { g >>= excess; e2 -= excess; }
    uint64_t h = qvr__scaled_ratio((uint64_t)fr->step_q16, ls, e2, qvr_muldiv_u64(den, g, 1));
    if (h < 1) h = 1;
    if (h > ((uint64_t)1 << 50)) h = (uint64_t)1 << 50;
    *h_q32 = (int64_t)h;
    return true;
}

static int32_t qvr__clamp_i32(int64_t x, int32_t lo, int32_t hi)
{
    return x < lo ? lo : x > hi ? hi : (int32_t)x;
}

/* Pixel range [lo, hi] whose offset c = 2p+1-n satisfies |c| <= lim (both inclusive). */
static void qvr__pixel_range(int64_t cmin, int64_t cmax, uint32_t n, int32_t *lo, int32_t *hi)
{
    /* c = 2p + 1 - n  =>  p = (c + n - 1) / 2 */
    int64_t a = cmin + (int64_t)n - 1, b = cmax + (int64_t)n - 1;
    int64_t plo = a >= 0 ? a / 2 : -((-a + 1) / 2);
    int64_t phi = b >= 0 ? (b + 1) / 2 : -((-b) / 2);
    *lo = qvr__clamp_i32(plo, 0, (int32_t)n - 1);
    *hi = qvr__clamp_i32(phi, -1, (int32_t)n - 1);
    if (plo > (int64_t)n - 1 || phi < 0) { *lo = 0; *hi = -1; }
}

qvr_status qvr__frame_setup(const qvr_context *ctx, const qvr_camera *cam, qvr_frame *fr)
{
    const qvr_volume *v = &ctx->vol;
    const qvr_render_config *cfg = &ctx->cfg;
    if (cam->projection != QVR_ORTHOGRAPHIC && cam->projection != QVR_PERSPECTIVE)
        return QVR_ERR_CAMERA;
#if !QVR_ENABLE_PERSPECTIVE
    if (cam->projection == QVR_PERSPECTIVE) return QVR_ERR_PARAM;
#endif
    fr->perspective = cam->projection == QVR_PERSPECTIVE;
    int32_t fov = cam->fov_deg ? cam->fov_deg : 30 * 65536;
    if (fr->perspective && (fov < 65536 || fov > 170 * 65536)) return QVR_ERR_CAMERA;
    if (cam->distance_r < 0) return QVR_ERR_CAMERA;
    int32_t hv = cam->view_height_r ? cam->view_height_r : 2 * 65536;
    if (hv <= 0 || hv > 1024 * 65536) return QVR_ERR_CAMERA;

    /* Camera basis, Q2.30. */
    int32_t sa, ca, se, ce;
    qvr_sincos_deg_q16(cam->azimuth_deg, &sa, &ca);
    qvr_sincos_deg_q16(cam->elevation_deg, &se, &ce);
    const int32_t eye_dir[3] = {qvr__mul_q30(ce, sa), -qvr__mul_q30(ce, ca), se};
    const int32_t fwd[3] = {-eye_dir[0], -eye_dir[1], -eye_dir[2]};
    int32_t right[3] = {ca, sa, 0};
    if (ce < 0) { right[0] = -ca; right[1] = -sa; }
    const int32_t up[3] = {qvr__mul_q30(right[1], fwd[2]) - qvr__mul_q30(right[2], fwd[1]),
                           qvr__mul_q30(right[2], fwd[0]) - qvr__mul_q30(right[0], fwd[2]),
                           qvr__mul_q30(right[0], fwd[1]) - qvr__mul_q30(right[1], fwd[0])};
#if QVR_ENABLE_SPLAT || QVR_ENABLE_SHADE || QVR_ENABLE_VBUFFER
    for (int a = 0; a < 3; a++) {
        fr->right[a] = right[a];
        fr->up[a] = up[a];
        fr->fwd[a] = fwd[a];
    }
#endif
#if QVR_ENABLE_SPLAT || QVR_ENABLE_VBUFFER
    fr->view_height_q16 = hv;
#endif

    /* Tangent of half the field of view, Q16.16, and the default distances. */
    int32_t sf = 0, cf = 1 << 30;
    if (fr->perspective) qvr_sincos_deg_q16(fov / 2, &sf, &cf);
    int64_t dist = cam->distance_r;
    if (dist == 0)
        dist = fr->perspective ? (int64_t)(((uint64_t)1 << 46) / (uint32_t)sf) : 2 * 65536;
    if (dist <= 0) return QVR_ERR_CAMERA;
#if QVR_ENABLE_SPLAT
    fr->dist_q16 = dist;
    fr->tan_sin_q30 = sf;
    fr->tan_cos_q30 = cf;
#endif

    /* R and G_a. */
    const uint32_t n[3] = {v->nx, v->ny, v->nz};
    int32_t smax = 0, smin = INT32_MAX;
    for (int a = 0; a < 3; a++) {
        if (v->spacing[a] > smax) smax = v->spacing[a];
        if (v->spacing[a] < smin) smin = v->spacing[a];
    }
    uint64_t srel[3], sq = 0;
    for (int a = 0; a < 3; a++) {
        srel[a] = ((uint64_t)v->spacing[a] << 30) / (uint64_t)smax;      /* Q2.30, <= 1 */
        uint64_t ext = ((uint64_t)(n[a] - 1) * srel[a]) >> 10;            /* Q11.20 */
        sq += ext * ext;                                                  /* Q22.40 */
    }
    uint64_t r = qvr_isqrt64(sq) / 2;                                    /* Q11.20, R / s_max */
    if (r == 0) r = (uint64_t)1 << 19;
    int64_t G[3];
    fr->g_min_q20 = 0;
    for (int a = 0; a < 3; a++) {
        G[a] = (int64_t)((r << 30) / srel[a]);                            /* Q.20 */
#if QVR_ENABLE_SPLAT || QVR_ENABLE_SHADE || QVR_ENABLE_VBUFFER
        fr->G_q20[a] = G[a];
#endif
        if (G[a] > fr->g_min_q20) fr->g_min_q20 = G[a];
        fr->center[a] = (int64_t)(n[a] - 1) << 23;                        /* IX */
        fr->nmax[a] = (int64_t)(n[a] - 1) << 24;
    }
    fr->step_q16 = (uint32_t)cfg->step;
    fr->unit_q16 = (uint32_t)cfg->unit_distance;

    const uint32_t W = cfg->width, H = cfg->height;
    for (int a = 0; a < 3; a++) {
        int64_t eye_q46 = qvr__smul64((int32_t)dist, eye_dir[a]);
        fr->origin0[a] = fr->center[a] + qvr_mul_shr_i64(eye_q46, G[a], 42);
        fr->dir0[a] = qvr_mul_shr_i64(fwd[a], G[a], 18);                  /* Q.32 */
        fr->origin_a[a] = fr->origin_b[a] = fr->dir_a[a] = fr->dir_b[a] = 0;
    }
    fr->tan_per_row_q32 = 0;
    fr->dir_cached = false;
#if QVR_ENABLE_SHADE
    fr->shading = cfg->shade || cfg->scatter;
    if (fr->shading) qvr__shade_frame_setup(ctx, fr);
#endif
#if QVR_ENABLE_SPLAT
    {
        /* the forward vector's unit distances per index length (splatting's footprint scale) */
        int32_t fdir[3];
        int64_t fh;
        if (!qvr__direction(fr, fr->dir0, 65536u, fdir, &fr->fwd_k, &fh)) return QVR_ERR_CAMERA;
    }
#endif
    if (!fr->perspective) {
        for (int a = 0; a < 3; a++) {
            fr->origin_a[a] = qvr_mul_shr_i64(qvr__smul64(hv, right[a]), G[a], 34) / (2 * (int64_t)H);
            fr->origin_b[a] = qvr_mul_shr_i64(qvr__smul64(hv, up[a]), G[a], 34) / (2 * (int64_t)H);
        }
        fr->dir_cached = qvr__direction(fr, fr->dir0, 65536u, fr->cached_dir, &fr->cached_k,
                                        &fr->cached_h_q32);
        if (!fr->dir_cached) return QVR_ERR_CAMERA;
        /* every ray has this direction: the uniform walk's step and its divisors, once */
        int64_t inc[3];
        for (int a = 0; a < 3; a++) {
            inc[a] = qvr_mul_shr_i64(fr->cached_h_q32, fr->cached_dir[a], 30);
            fr->steps.half[a] = qvr_mul_shr_i64(fr->cached_h_q32 / 2, fr->cached_dir[a], 30);
        }
        qvr__samples_set_step(&fr->steps.S, inc);
        for (int a = 0; a < 3; a++)
            fr->dir_div[a] = qvr__divisor_make((uint64_t)qvr__abs64(fr->cached_dir[a]));
        fr->steps.h = qvr__divisor_make((uint64_t)fr->cached_h_q32);
    } else {
        fr->tan_per_row_q32 = (int64_t)(((uint64_t)sf << 32) / ((uint64_t)(uint32_t)cf * H));
        for (int a = 0; a < 3; a++) {
            int64_t r_idx = qvr_mul_shr_i64(right[a], G[a], 18), u_idx = qvr_mul_shr_i64(up[a], G[a], 18);
            fr->dir_a[a] = qvr_mul_shr_i64(r_idx, fr->tan_per_row_q32, 32);
            fr->dir_b[a] = qvr_mul_shr_i64(u_idx, fr->tan_per_row_q32, 32);
        }
    }

    /* Projected bounding box, conservatively widened by two pixels. */
    int32_t half[3];                                                      /* Q2.30, R units */
    for (int a = 0; a < 3; a++)
        half[a] = (int32_t)qvr_muldiv_u64((uint64_t)(n[a] - 1), (uint64_t)1 << 49, (uint64_t)G[a]);
    fr->px0 = 0; fr->px1 = (int32_t)W - 1; fr->py0 = 0; fr->py1 = (int32_t)H - 1;
    if (!fr->perspective) {
        int64_t um = 0, vm = 0;
        for (int a = 0; a < 3; a++) {
            um += qvr__abs64(qvr__mul_q30(half[a], right[a]));
            vm += qvr__abs64(qvr__mul_q30(half[a], up[a]));
        }
        /* |c| * hv / (2H) <= um  <=>  |c| <= um * 2H / hv (um Q2.30, hv Q16.16) */
        int64_t cu = (int64_t)qvr__scaled_ratio((uint64_t)um, 2u * H, -14, (uint64_t)hv) + 4;
        int64_t cv = (int64_t)qvr__scaled_ratio((uint64_t)vm, 2u * H, -14, (uint64_t)hv) + 4;
        qvr__pixel_range(-cu, cu, W, &fr->px0, &fr->px1);
        qvr__pixel_range(-cv, cv, H, &fr->py0, &fr->py1);

    } else {
        int64_t amin = INT64_MAX, amax = INT64_MIN, bmin = INT64_MAX, bmax = INT64_MIN;
        bool full = false;
        int64_t tan_q16 = ((int64_t)sf << 16) / cf;
        for (int c = 0; c < 8 && !full; c++) {
            int64_t rel[3];                                               /* Q.30, R units */
            for (int a = 0; a < 3; a++) {
                int64_t corner = (c >> a) & 1 ? half[a] : -half[a];
                rel[a] = corner - (qvr__smul64((int32_t)dist, eye_dir[a]) >> 16);
            }
            int64_t depth = 0, x = 0, y = 0;                               /* Q.30 */
            for (int a = 0; a < 3; a++) {
                depth += qvr_mul_shr_i64(rel[a], fwd[a], 30);
                x += qvr_mul_shr_i64(rel[a], right[a], 30);
                y += qvr_mul_shr_i64(rel[a], up[a], 30);
            }
            int64_t dt = qvr_mul_shr_i64(depth, tan_q16, 16);             /* depth * tan */
            if (depth <= (1 << 20) || dt <= 0) { full = true; break; }
            /* c = x / (depth tan) * H */
            int64_t ca2 = (int64_t)qvr_muldiv_u64((uint64_t)qvr__abs64(x), H, (uint64_t)dt);
            int64_t cb2 = (int64_t)qvr_muldiv_u64((uint64_t)qvr__abs64(y), H, (uint64_t)dt);
            if (ca2 > ((int64_t)1 << 40) || cb2 > ((int64_t)1 << 40)) { full = true; break; }
            if (x < 0) ca2 = -ca2;
            if (y < 0) cb2 = -cb2;
            if (ca2 < amin) amin = ca2;
            if (ca2 > amax) amax = ca2;
            if (cb2 < bmin) bmin = cb2;
            if (cb2 > bmax) bmax = cb2;
        }
        if (!full) {
            qvr__pixel_range(amin - 4, amax + 4, W, &fr->px0, &fr->px1);
            /* rows count downwards: b = H-2py-1 = -(2py+1-H) */
            qvr__pixel_range(-bmax - 4, -bmin + 4, H, &fr->py0, &fr->py1);
        }
    }
    return QVR_OK;
}

bool qvr__ray_setup(const qvr_frame *fr, uint32_t px, uint32_t py, uint32_t w, uint32_t h,
                    qvr_ray *ray)
{
    const int64_t ca = 2 * (int64_t)px + 1 - (int64_t)w, cb = (int64_t)h - 2 * (int64_t)py - 1;
    int64_t O[3];
    if (!fr->perspective) {
        for (int a = 0; a < 3; a++)
            O[a] = fr->origin0[a] + qvr_mul_shr_i64(ca, fr->origin_a[a], 8) +
                   qvr_mul_shr_i64(cb, fr->origin_b[a], 8);
        for (int a = 0; a < 3; a++) ray->dir[a] = fr->cached_dir[a];
        ray->k = fr->cached_k;
        ray->h_q32 = fr->cached_h_q32;
        ray->shared = &fr->steps;
    } else {
        ray->shared = NULL;
        int64_t e[3];
        for (int a = 0; a < 3; a++) {
            O[a] = fr->origin0[a];
            e[a] = fr->dir0[a] + qvr_mul_shr_i64(ca, fr->dir_a[a], 0) + qvr_mul_shr_i64(cb, fr->dir_b[a], 0);
        }
        /* |d| = sqrt(1 + (ca tan/H)^2 + (cb tan/H)^2), Q16.16 */
        int64_t ua = qvr__abs64(qvr_mul_shr_i64(ca, fr->tan_per_row_q32, 16));
        int64_t vb = qvr__abs64(qvr_mul_shr_i64(cb, fr->tan_per_row_q32, 16));
        if (ua > INT32_MAX) ua = INT32_MAX;
        if (vb > INT32_MAX) vb = INT32_MAX;
        uint64_t d2 = ((uint64_t)1 << 32) + qvr__umul64((uint32_t)ua, (uint32_t)ua) +
                      qvr__umul64((uint32_t)vb, (uint32_t)vb);
        if (!qvr__direction(fr, e, qvr_isqrt64(d2), ray->dir, &ray->k, &ray->h_q32))
            return false;
    }
#if QVR_ENABLE_SHADE
    ray->shade = fr->shading ? &fr->shade : NULL;
#endif
#if QVR_ENABLE_SABELLA_MAP
    ray->two_r_q20 = 2 * fr->g_min_q20;
#endif
    /* Re-centre on the closest approach to the centre, then clip to the domain. */
    int64_t tc = 0;
    for (int a = 0; a < 3; a++) tc += qvr_mul_shr_i64(fr->center[a] - O[a], ray->dir[a], 30);
    int64_t P[3];
    for (int a = 0; a < 3; a++) {
        P[a] = O[a] + qvr_mul_shr_i64(tc, ray->dir[a], 30);
        if (qvr__abs64(P[a] - fr->center[a]) > ((int64_t)1 << 38)) return false;
    }
    int64_t lo = -(tc >> 8), hi = INT64_MAX;                              /* Q16.16 */
    for (int a = 0; a < 3; a++) {
        if (ray->dir[a] == 0) {
            if (P[a] < 0 || P[a] > fr->nmax[a]) return false;
            continue;
        }
        int64_t t0, t1;
        if (!fr->perspective) {
            /* the frame's direction: its divisor is made once per frame */
            t0 = qvr__div_trunc(-P[a] * ((int64_t)1 << 22), ray->dir[a], &fr->dir_div[a]);
            t1 = qvr__div_trunc((fr->nmax[a] - P[a]) * ((int64_t)1 << 22), ray->dir[a], &fr->dir_div[a]);
        } else {
            t0 = ((0 - P[a]) * ((int64_t)1 << 22)) / ray->dir[a];
            t1 = ((fr->nmax[a] - P[a]) * ((int64_t)1 << 22)) / ray->dir[a];
        }
        if (t0 > t1) { int64_t t = t0; t0 = t1; t1 = t; }
        if (t0 > lo) lo = t0;
        if (t1 < hi) hi = t1;
    }
    if (hi <= lo || hi - lo > INT32_MAX) return false;
    ray->t_len = (int32_t)(hi - lo);
    for (int a = 0; a < 3; a++) {
        int64_t p = P[a] + (qvr__smul64((int32_t)qvr__clamp_i32(lo, INT32_MIN, INT32_MAX), ray->dir[a]) >> 22);
        p = (p + 128) >> 8;
        ray->p_in[a] = qvr__clamp_i32(p, 0, (int32_t)(fr->nmax[a] >> 8));
    }
    return true;
}

#if QVR_ENABLE_SHADE
bool qvr__shadow_setup(const qvr_frame *fr, const int32_t L_q30[3], qvr_ray *proto, qvr__ray_steps *steps)
{
    /* the index-space image of L, as the frame's forward vector's (G_a index units per R) */
    int64_t e[3];
    for (int a = 0; a < 3; a++) e[a] = qvr_mul_shr_i64(L_q30[a], fr->G_q20[a], 18); /* Q.32 */
    if (!qvr__direction(fr, e, 65536u, proto->dir, &proto->k, &proto->h_q32)) return false;
    int64_t inc[3];
    for (int a = 0; a < 3; a++) {
        inc[a] = qvr_mul_shr_i64(proto->h_q32, proto->dir[a], 30);
        steps->half[a] = qvr_mul_shr_i64(proto->h_q32 / 2, proto->dir[a], 30);
    }
    qvr__samples_set_step(&steps->S, inc);
    steps->h = qvr__divisor_make((uint64_t)proto->h_q32);
    proto->shared = steps;
    proto->shade = NULL;
    return true;
}

bool qvr__shadow_ray(const qvr_frame *fr, const qvr_ray *proto, const int32_t p_q16[3], qvr_ray *ray)
{
    *ray = *proto;
    /* t_len = min over axes of the distance to the far face along dir (index length, Q16.16) */
    int64_t t = INT64_MAX;
    for (int a = 0; a < 3; a++) {
        const int32_t d = proto->dir[a];
        if (d == 0) continue;
        const int64_t room = d > 0 ? (fr->nmax[a] >> 8) - p_q16[a] : p_q16[a]; /* Q16.16 */
        const int64_t ta = (room << 30) / (d > 0 ? d : -d);
        if (ta < t) t = ta;
    }
    if (t <= 0 || t > INT32_MAX) return false;
    for (int a = 0; a < 3; a++) ray->p_in[a] = p_q16[a];
    ray->t_len = (int32_t)t;
    return true;
}
#endif
