/*
 * qvr_shade.c - gradients, Blinn-Phong shading and single scattering with volumetric shadows
 * (QVR_ENABLE_SHADE), after Levoy (1988) and the lecture's third optical term. The models are
 * qvr.h's conventions; this file computes them in fixed point.
 *
 * Formats: voxel-gradient differences D (integers: value differences, times 16 for Sobel's
 * weights), interpolated D in Q.11 (int64), world gradients g in UQ24.8-scaled signed value units
 * per smallest spacing (int32, |g_a| < 2^25), unit vectors Q2.30, shading coefficients UQ2.30,
 * light factors T_l UQ1.31 (UQ1.15 in the grid), colours UQ1.15.
 *
 * Cost per gradient at a sample (on the fly): 64 voxel reads (the 4x4x4 voxels around the
 * sample's cell: the 8 the trilinear fetch reads and their neighbours) and, per corner, 3
 * differences (central) or 3 x 18 weighted differences folded into 3 x 9 (Sobel), then 24 (3 x
 * 8) trilinear blends. Precomputed: 8 reads of a 4-byte normal, 24 blends and 3 products. Then
 * one normalisation (qvr_normalize3_q30) and per light two dot products and one power.
 */
#include "qvr_internal.h"

#if QVR_ENABLE_SHADE

/* Q shifts used below, named once. */
#define QVR__Q30 30
#define QVR__Q30_ONE ((uint32_t)1 << QVR__Q30)
/* Precomputed normals: each component round(127 n), the magnitude round(255 |g| / g_max). */
#define QVR__NORMAL_UNIT 127
#define QVR__MAG_LEVELS 255
/* The 2^20 of the precomputed gradient's scale factor (qvr__shade_init). */
#define QVR__NSCALE_LOG2 20

static bool qvr__needs_gradient(const qvr_render_config *c) { return c->shade || c->tf2d; }

size_t qvr__normals_bytes(const qvr_volume *vol, const qvr_render_config *cfg)
{
    if (!qvr__needs_gradient(cfg) || cfg->normals != QVR_NORMALS_PRECOMPUTED) return 0;
    return (size_t)vol->nx * vol->ny * vol->nz * QVR_NORMAL_BYTES;
}

/* Grid points per axis: every 2^L voxels from 0, the last one at or beyond the far face. */
static uint32_t qvr__grid_points(uint32_t n, uint32_t L)
{
    const uint32_t cells = n > 1 ? n - 1 : 1;
    return ((cells + (1u << L) - 1u) >> L) + 1u;
}

size_t qvr__light_grid_bytes(const qvr_volume *vol, const qvr_render_config *cfg)
{
    if (!cfg->scatter) return 0;
    const uint32_t L = cfg->light_grid_log2;
    return (size_t)qvr__grid_points(vol->nx, L) * qvr__grid_points(vol->ny, L) * qvr__grid_points(vol->nz, L) *
           cfg->light_count * sizeof(uint16_t);
}

static inline int32_t qvr__clampi(int32_t x, int32_t lo, int32_t hi) { return x < lo ? lo : x > hi ? hi : x; }

/* The voxel-gradient differences D at the voxel L points at, in a local array of voxel values
 * with strides 1, sy, sz whose neighbours (clamped to the grid when it was gathered) are
 * around it: qvr.h's central differences or Sobel's (without their divisors 2 and 32). */
static void qvr__voxel_diff(const int32_t *L, int sy, int sz, qvr_gradient op, int32_t D[3])
{
    const int st[3] = {1, sy, sz};
    for (int a = 0; a < 3; a++) {
        const int s = st[a];
        if (op == QVR_GRADIENT_CENTRAL) {
            D[a] = L[s] - L[-s];
            continue;
        }
        /* Sobel: the difference along a, smoothed (1,2,1) along the two other axes */
        const int u = st[(a + 1) % 3], w = st[(a + 2) % 3];
        int32_t sum = 0;
        for (int j = -1; j <= 1; j++) {
            const int32_t wj = j == 0 ? 2 : 1;
            for (int k = -1; k <= 1; k++) {
                const int32_t wk = k == 0 ? 2 : 1;
                const int o = j * u + k * w;
                sum += wj * wk * (L[o + s] - L[o - s]);
            }
        }
        D[a] = sum;
    }
}

/* The differences D (times 2^11, corner q = x + 2y + 4z) at the 8 corners of the cell whose
 * first voxel is base, read from the volume itself: the cell and its neighbours lie inside
 * it. The same sums as qvr__voxel_diff on a gathered copy, without the copy. */
QVR__INLINE void qvr__corner_diffs(const void *vox, size_t base, size_t sy, size_t sz, qvr_gradient op,
                                   bool u8, int64_t C[8][3])
{
    const size_t st[3] = {1, sy, sz};
    for (int q = 0; q < 8; q++) {
        const size_t p = base + (size_t)(q & 1) + ((q & 2) ? sy : 0) + ((q & 4) ? sz : 0);
        for (int a = 0; a < 3; a++) {
            const size_t s = st[a];
            int32_t d;
            if (op == QVR_GRADIENT_CENTRAL) {
                d = qvr__voxel_at(vox, p + s, u8) - qvr__voxel_at(vox, p - s, u8);
            } else {
                const size_t u = st[(a + 1) % 3], w = st[(a + 2) % 3];
                d = 0;
                for (int j = -1; j <= 1; j++)
                    for (int k = -1; k <= 1; k++) {
                        const int32_t wt = (j == 0 ? 2 : 1) * (k == 0 ? 2 : 1);
                        const size_t o = p + (size_t)((ptrdiff_t)j * (ptrdiff_t)u + (ptrdiff_t)k * (ptrdiff_t)w);
                        d += wt * (qvr__voxel_at(vox, o + s, u8) - qvr__voxel_at(vox, o - s, u8));
                    }
            }
            C[q][a] = (int64_t)d * QVR__FRAC_ONE;
        }
    }
}

/* log2 of the divisor that turns D into a gradient per index step: 2 (central), 32 (Sobel). */
static int qvr__diff_log2(qvr_gradient op) { return op == QVR_GRADIENT_CENTRAL ? 1 : 5; }

/* World gradient (UQ24.8-scaled) from index-space differences Dq (Q.11): g_a = D_a w_a / div,
 * rounded to nearest. |Dq| < 2^33 and w <= 2^30: the product fits int64. */
static void qvr__world_from_diff(const qvr_context *ctx, const int64_t Dq[3], int32_t g_q8[3])
{
    const int sh = QVR__FRAC_BITS + QVR__Q30 - 8 + qvr__diff_log2(ctx->cfg.gradient);
    for (int a = 0; a < 3; a++) {
        const int64_t p = qvr_mul_shr_i64(Dq[a], ctx->grad_weight_q30[a], 0);
        const int64_t r = (p + ((int64_t)1 << (sh - 1))) >> sh;   /* floor(x + 1/2) */
        g_q8[a] = (int32_t)r;
    }
}

/* Gathers the voxels (x0..x0+w-1, ...) with indices clamped to the grid into out (x fastest). */
static void qvr__gather(const qvr_context *ctx, int32_t x0, int32_t y0, int32_t z0, int w, int32_t *out)
{
    const qvr_volume *v = &ctx->vol;
    const int32_t nx = (int32_t)v->nx, ny = (int32_t)v->ny, nz = (int32_t)v->nz;
    const size_t sy = v->nx, sz = (size_t)v->nx * v->ny;
    const bool u8 = !QVR_ENABLE_U16 || v->type == QVR_VOXEL_U8;
    int32_t xs[4];
    for (int i = 0; i < w; i++) xs[i] = qvr__clampi(x0 + i, 0, nx - 1);
    for (int k = 0; k < w; k++) {
        const size_t zo = sz * (size_t)qvr__clampi(z0 + k, 0, nz - 1);
        for (int j = 0; j < w; j++) {
            const size_t yo = zo + sy * (size_t)qvr__clampi(y0 + j, 0, ny - 1);
            for (int i = 0; i < w; i++) *out++ = qvr__voxel_at(v->voxels, yo + (size_t)xs[i], u8);
        }
    }
}

/* The world gradient at voxel (x, y, z) (qvr_init's precomputation). */
static void qvr__voxel_gradient(const qvr_context *ctx, int32_t x, int32_t y, int32_t z, int32_t g_q8[3])
{
    int32_t L[27], D[3];
    qvr__gather(ctx, x - 1, y - 1, z - 1, 3, L);
    qvr__voxel_diff(L + 13, 3, 9, ctx->cfg.gradient, D);
    const int64_t Dq[3] = {(int64_t)D[0] * QVR__FRAC_ONE, (int64_t)D[1] * QVR__FRAC_ONE,
                           (int64_t)D[2] * QVR__FRAC_ONE};
    qvr__world_from_diff(ctx, Dq, g_q8);
}

/* Trilinear blend of eight corner vectors (corner c = x + 2y + 4z) with UQ0.11 fractions. */
static void qvr__blend8(const int64_t C[8][3], int32_t fx, int32_t fy, int32_t fz, int64_t out[3])
{
    for (int a = 0; a < 3; a++) {
        int64_t e[4];
        for (int q = 0; q < 4; q++) e[q] = C[2 * q][a] + (((C[2 * q + 1][a] - C[2 * q][a]) * fx) >> QVR__FRAC_BITS);
        const int64_t b0 = e[0] + (((e[1] - e[0]) * fy) >> QVR__FRAC_BITS);
        const int64_t b1 = e[2] + (((e[3] - e[2]) * fy) >> QVR__FRAC_BITS);
        out[a] = b0 + (((b1 - b0) * fz) >> QVR__FRAC_BITS);
    }
}

void qvr__gradient_at(const qvr_context *ctx, const int64_t pos[3], int32_t g_q8[3])
{
    const qvr_volume *v = &ctx->vol;
    const int32_t n[3] = {(int32_t)v->nx, (int32_t)v->ny, (int32_t)v->nz};
    int32_t c[3], f[3];
    for (int a = 0; a < 3; a++) {
        /* the value's cell and fraction (qvr_raycast.c's clamping) */
        const int32_t last = n[a] - 2 < 0 ? 0 : n[a] - 2;
        int32_t cell = (int32_t)(pos[a] >> 32);
        cell = qvr__clampi(cell, 0, last);
        int64_t fr = (pos[a] - ((int64_t)cell << 32)) >> (32 - QVR__FRAC_BITS);
        f[a] = fr < 0 ? 0 : fr > QVR__FRAC_ONE ? QVR__FRAC_ONE : (int32_t)fr;
        c[a] = cell;
    }
    int64_t C[8][3];
    if (ctx->normals) {
        /* precomputed: the stored n * m per corner (index clamped like the voxels) */
        const size_t sy = v->nx, sz = (size_t)v->nx * v->ny;
        for (int q = 0; q < 8; q++) {
            const int32_t x = qvr__clampi(c[0] + (q & 1), 0, n[0] - 1);
            const int32_t y = qvr__clampi(c[1] + ((q >> 1) & 1), 0, n[1] - 1);
            const int32_t z = qvr__clampi(c[2] + ((q >> 2) & 1), 0, n[2] - 1);
            const uint32_t w = ctx->normals[(size_t)x + sy * (size_t)y + sz * (size_t)z];
            const int32_t m = (int32_t)(w >> 24);
            for (int a = 0; a < 3; a++)
                C[q][a] = (int64_t)((int32_t)(int8_t)(uint8_t)(w >> (8 * a)) * m) * QVR__FRAC_ONE;
        }
        int64_t B[3];
        qvr__blend8((const int64_t(*)[3])C, f[0], f[1], f[2], B);
        /* g = B / 2^11 * g_max / (127 * 255) = B * nscale >> (11 + NSCALE), rounded, with
         * nscale = round(g_max 2^NSCALE / 32385) (qvr__normals_build); |B| < 2^26 and
         * nscale < 2^33 (g_max < 2^28), so the product fits int64 */
        const int sh = QVR__FRAC_BITS + QVR__NSCALE_LOG2;
        for (int a = 0; a < 3; a++) {
            const int64_t p = B[a] * (int64_t)ctx->grad_nscale;
            g_q8[a] = (int32_t)((p + ((int64_t)1 << (sh - 1))) >> sh);
        }
        return;
    }
    /* on the fly: the differences at the cell's 8 corners, read straight from the volume when
     * the 4x4x4 voxels around the cell lie inside it (no clamping), else from a clamped copy */
    const bool inside = c[0] >= 1 && c[1] >= 1 && c[2] >= 1 && c[0] + 2 < n[0] && c[1] + 2 < n[1] &&
                        c[2] + 2 < n[2];
    if (inside) {
        const size_t sy = v->nx, sz = (size_t)v->nx * v->ny;
        const size_t base = (size_t)c[0] + sy * (size_t)c[1] + sz * (size_t)c[2];
#if QVR_ENABLE_U16
        if (v->type != QVR_VOXEL_U8)
            qvr__corner_diffs(v->voxels, base, sy, sz, ctx->cfg.gradient, false, C);
        else
#endif
            qvr__corner_diffs(v->voxels, base, sy, sz, ctx->cfg.gradient, true, C);
    } else {
        int32_t L[64];
        qvr__gather(ctx, c[0] - 1, c[1] - 1, c[2] - 1, 4, L);
        for (int q = 0; q < 8; q++) {
            int32_t D[3];
            const int i = 1 + (q & 1), j = 1 + ((q >> 1) & 1), k = 1 + ((q >> 2) & 1);
            qvr__voxel_diff(L + i + 4 * j + 16 * k, 4, 16, ctx->cfg.gradient, D);
            for (int a = 0; a < 3; a++) C[q][a] = (int64_t)D[a] * QVR__FRAC_ONE;
        }
    }
    int64_t B[3];
    qvr__blend8((const int64_t(*)[3])C, f[0], f[1], f[2], B);
    /* B: the blended D in Q.11 */
    qvr__world_from_diff(ctx, B, g_q8);
}

static void qvr__normals_build(qvr_context *ctx)
{
    const qvr_volume *v = &ctx->vol;
    /* pass 1: the largest magnitude, the quantisation's scale */
    uint64_t gmax = 0;
    for (uint32_t z = 0; z < v->nz; z++)
        for (uint32_t y = 0; y < v->ny; y++)
            for (uint32_t x = 0; x < v->nx; x++) {
                int32_t g[3], nn[3];
                qvr__voxel_gradient(ctx, (int32_t)x, (int32_t)y, (int32_t)z, g);
                const int64_t gv[3] = {g[0], g[1], g[2]};
                const uint64_t m = qvr_normalize3_q30(gv, nn);
                if (m > gmax) gmax = m;
            }
    ctx->grad_gmax_q8 = gmax > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)gmax;
    ctx->grad_nscale = qvr_udiv64(((uint64_t)ctx->grad_gmax_q8 << QVR__NSCALE_LOG2) +
                                                (QVR__NORMAL_UNIT * QVR__MAG_LEVELS) / 2,
                                            QVR__NORMAL_UNIT * QVR__MAG_LEVELS);
    /* pass 2: per voxel round(127 n) and round(255 |g| / g_max) */
    size_t k = 0;
    for (uint32_t z = 0; z < v->nz; z++)
        for (uint32_t y = 0; y < v->ny; y++)
            for (uint32_t x = 0; x < v->nx; x++, k++) {
                int32_t g[3], nn[3];
                qvr__voxel_gradient(ctx, (int32_t)x, (int32_t)y, (int32_t)z, g);
                const int64_t gv[3] = {g[0], g[1], g[2]};
                const uint64_t m = qvr_normalize3_q30(gv, nn);
                uint32_t mq = 0, word = 0;
                if (gmax > 0) mq = (uint32_t)qvr_udiv64(m * QVR__MAG_LEVELS + gmax / 2, gmax);
                if (mq > 0) {
                    for (int a = 0; a < 3; a++) {
                        /* round(127 n), n Q2.30 */
                        const int64_t q = (qvr__smul64(nn[a], QVR__NORMAL_UNIT) + ((int64_t)1 << 29)) >> 30;
                        word |= (uint32_t)(uint8_t)(int8_t)q << (8 * a);
                    }
                    word |= mq << 24;
                }
                ctx->normals[k] = word;
            }
}

void qvr__shade_init(qvr_context *ctx, void *normals_mem, void *light_mem)
{
    const qvr_volume *v = &ctx->vol;
    int32_t smin = v->spacing[0];
    for (int a = 1; a < 3; a++) if (v->spacing[a] < smin) smin = v->spacing[a];
    for (int a = 0; a < 3; a++)
        ctx->grad_weight_q30[a] = (int32_t)(((uint64_t)(uint32_t)smin << QVR__Q30) / (uint32_t)v->spacing[a]);
    ctx->normals = (uint32_t *)normals_mem;
    ctx->grad_gmax_q8 = 0;
    ctx->light_grid = (uint16_t *)light_mem;
    ctx->light_ready = false;
    const uint32_t L = ctx->cfg.light_grid_log2;
    ctx->light_dims[0] = qvr__grid_points(v->nx, L);
    ctx->light_dims[1] = qvr__grid_points(v->ny, L);
    ctx->light_dims[2] = qvr__grid_points(v->nz, L);
    if (ctx->normals) qvr__normals_build(ctx);
}

/* a.b of two Q2.30 vectors, Q2.30 (floor). */
static inline int32_t qvr__dot_q30(const int32_t a[3], const int32_t b[3])
{
    const int64_t s = qvr__smul64(a[0], b[0]) + qvr__smul64(a[1], b[1]) + qvr__smul64(a[2], b[2]);
    return (int32_t)(s >> QVR__Q30);
}

/* The unit half vector of two unit vectors (Q2.30); V itself where they cancel. */
static void qvr__half_vector(const int32_t L[3], const int32_t V[3], int32_t H[3])
{
    const int64_t s[3] = {(int64_t)L[0] + V[0], (int64_t)L[1] + V[1], (int64_t)L[2] + V[2]};
    if (qvr_normalize3_q30(s, H) == 0)
        for (int a = 0; a < 3; a++) H[a] = V[a];
}

/* Q16.16 in [0, 1] -> UQ2.30. */
static inline uint32_t qvr__coef_q30(qvr_q16 x) { return (uint32_t)x << (QVR__Q30 - 16); }

void qvr__shade_frame_setup(const qvr_context *ctx, qvr_frame *fr)
{
    const qvr_render_config *c = &ctx->cfg;
    qvr__shade_frame *f = &fr->shade;
    f->shade = c->shade;
    f->scatter = c->scatter;
    f->lights = c->light_count;
    for (uint32_t l = 0; l < c->light_count; l++) {
        int32_t sa, ca, se, ce;
        qvr_sincos_deg_q16(c->lights[l].azimuth_deg, &sa, &ca);
        qvr_sincos_deg_q16(c->lights[l].elevation_deg, &se, &ce);
        const int32_t cs = qvr__mul_q30(ce, sa), cc = qvr__mul_q30(ce, ca);
        int64_t d[3];
        for (int a = 0; a < 3; a++) {
            if (c->lights[l].world) {
                const int32_t w[3] = {cs, -cc, se};
                d[a] = w[a];
            } else {
                /* cos e sin a right + sin e up - cos e cos a forward */
                d[a] = (qvr__smul64(cs, fr->right[a]) + qvr__smul64(se, fr->up[a]) - qvr__smul64(cc, fr->fwd[a])) >> QVR__Q30;
            }
        }
        if (qvr_normalize3_q30(d, f->L[l]) == 0) { f->L[l][0] = f->L[l][1] = 0; f->L[l][2] = 1 << QVR__Q30; }
    }
    f->ka_q30 = qvr__coef_q30(c->ambient);
    f->kd_q30 = qvr__coef_q30(c->diffuse);
    f->ks_q30 = qvr__coef_q30(c->specular);
    f->shininess_q16 = c->shininess;
    f->albedo_q30 = c->scatter ? qvr__coef_q30(c->albedo) : 0;
    f->unscattered_q30 = QVR__Q30_ONE - f->albedo_q30;
    const qvr_volume *v = &ctx->vol;
    int32_t smin = v->spacing[0];
    for (int a = 1; a < 3; a++) if (v->spacing[a] < smin) smin = v->spacing[a];
    for (int a = 0; a < 3; a++)
        f->ratio_q16[a] = (int32_t)(((uint64_t)(uint32_t)v->spacing[a] << 16) / (uint32_t)smin);
    f->view_fixed = !fr->perspective;
    for (int a = 0; a < 3; a++) f->V[a] = -fr->fwd[a];
    for (uint32_t l = 0; l < f->lights; l++) qvr__half_vector(f->L[l], f->V, f->H[l]);
}

void qvr__shade_ray_setup(const qvr__shade_frame *f, const int32_t dir_q30[3], qvr__shade_ray *r)
{
    r->f = f;
    if (f->view_fixed || !f->shade) {
        for (int a = 0; a < 3; a++) r->V[a] = f->V[a];
        for (uint32_t l = 0; l < f->lights; l++)
            for (int a = 0; a < 3; a++) r->H[l][a] = f->H[l][a];
        return;
    }
    /* world direction of the index-space direction: d_a s_a / s_min */
    int64_t w[3];
    for (int a = 0; a < 3; a++) w[a] = -qvr_mul_shr_i64(dir_q30[a], f->ratio_q16[a], 16);
    if (qvr_normalize3_q30(w, r->V) == 0)
        for (int a = 0; a < 3; a++) r->V[a] = f->V[a];
    for (uint32_t l = 0; l < f->lights; l++) qvr__half_vector(f->L[l], r->V, r->H[l]);
}

void qvr__light_at(const qvr_context *ctx, const int64_t pos[3], uint32_t T_l[QVR_MAX_LIGHTS])
{
    const uint32_t L = ctx->cfg.light_grid_log2;
    const uint32_t *m = ctx->light_dims;
    int32_t g[3], f[3];
    for (int a = 0; a < 3; a++) {
        const int sh = 32 + (int)L;
        int32_t cell = qvr__clampi((int32_t)(pos[a] >> sh), 0, (int32_t)m[a] - 2);
        const int64_t fr = (pos[a] - ((int64_t)cell << sh)) >> (sh - QVR__FRAC_BITS);
        f[a] = fr < 0 ? 0 : fr > QVR__FRAC_ONE ? QVR__FRAC_ONE : (int32_t)fr;
        g[a] = cell;
    }
    const size_t sy = m[0], sz = (size_t)m[0] * m[1], per_light = sz * m[2];
    const size_t base = (size_t)g[0] + sy * (size_t)g[1] + sz * (size_t)g[2];
    for (uint32_t l = 0; l < ctx->cfg.light_count; l++) {
        const uint16_t *t = ctx->light_grid + per_light * l + base;
        int32_t e[4];
        for (int q = 0; q < 4; q++) {
            const size_t o = ((q & 1) ? sy : 0) + ((q & 2) ? sz : 0);
            e[q] = t[o] + (((t[o + 1] - t[o]) * f[0]) >> QVR__FRAC_BITS);
        }
        const int32_t b0 = e[0] + (((e[1] - e[0]) * f[1]) >> QVR__FRAC_BITS);
        const int32_t b1 = e[2] + (((e[3] - e[2]) * f[1]) >> QVR__FRAC_BITS);
        const int32_t v = b0 + (((b1 - b0) * f[2]) >> QVR__FRAC_BITS);  /* UQ1.15 */
        T_l[l] = (uint32_t)v << 16;
    }
}

/* a * b of UQ2.30 values, UQ2.30 (floor). */
static inline uint32_t qvr__mul_q30u(uint32_t a, uint32_t b) { return (uint32_t)(qvr__umul64(a, b) >> QVR__Q30); }

void qvr__shade_color(const qvr__shade_ray *r, const int32_t g_q8[3], const uint32_t T_l[QVR_MAX_LIGHTS],
                      const uint32_t c_in[3], uint32_t c_out[3])
{
    const qvr__shade_frame *f = r->f;
    uint32_t factor, spec = 0;  /* UQ2.30: colour factor (< 4) and the white specular term */
    if (!f->shade) {
        /* c ((1 - a) + a sum T_l) */
        uint64_t lit = 0;
        for (uint32_t l = 0; l < f->lights; l++) lit += T_l[l] >> 1; /* UQ1.31 -> UQ2.30 */
        const uint64_t x = f->unscattered_q30 + ((qvr__umul64(f->albedo_q30, (uint32_t)(lit > 0xFFFFFFFFu ? 0xFFFFFFFFu : lit))) >> QVR__Q30);
        factor = x > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)x;
    } else {
        factor = f->ka_q30;
        int32_t N[3];
        const int64_t gv[3] = {g_q8[0], g_q8[1], g_q8[2]};
        if (qvr_normalize3_q30(gv, N) != 0) {
            if (qvr__dot_q30(N, r->V) < 0)
                for (int a = 0; a < 3; a++) N[a] = -N[a];
            for (uint32_t l = 0; l < f->lights; l++) {
                const int32_t nl = qvr__dot_q30(N, f->L[l]);
                if (nl <= 0) continue;
                /* the light's weight: 1, or (1 - a) + a T_l with scattering */
                uint32_t w = QVR__Q30_ONE;
                if (f->scatter) w = f->unscattered_q30 + qvr__mul_q30u(f->albedo_q30, T_l[l] >> 1);
                factor += qvr__mul_q30u(qvr__mul_q30u(w, f->kd_q30), (uint32_t)nl);
                const int32_t nh = qvr__dot_q30(N, r->H[l]);
                if (nh > 0 && f->ks_q30) {
                    const uint32_t s31 = qvr_pow_uq31((uint32_t)nh << 1, f->shininess_q16); /* UQ1.31 */
                    spec += qvr__mul_q30u(qvr__mul_q30u(w, f->ks_q30), s31 >> 1);
                }
            }
        }
    }
    for (int ch = 0; ch < 3; ch++) {
        const uint64_t x = (qvr__umul64(c_in[ch], factor) >> QVR__Q30) + (spec >> 15);
        c_out[ch] = x > 32768u ? 32768u : (uint32_t)x;
    }
}

qvr_status qvr_light_volume(qvr_context *ctx, const qvr_camera *cam, qvr_stats *stats)
{
    if (!ctx || !cam) return QVR_ERR_NULL;
    if (ctx->magic != QVR__MAGIC || !ctx->tf_ready || !ctx->cfg.scatter) return QVR_ERR_STATE;
    ctx->light_ready = false;
    qvr_frame fr;
    qvr_status s = qvr__frame_setup(ctx, cam, &fr);
    if (s != QVR_OK) return s;
    qvr_stats st;
    qvr__stats_zero(&st);
    const qvr_volume *v = &ctx->vol;
    const int32_t n[3] = {(int32_t)v->nx, (int32_t)v->ny, (int32_t)v->nz};
    const uint32_t Lg = ctx->cfg.light_grid_log2, *m = ctx->light_dims;
    uint16_t *out = ctx->light_grid;
    for (uint32_t l = 0; l < ctx->cfg.light_count; l++) {
        qvr_ray proto;
        qvr__ray_steps steps;
        const bool ok = qvr__shadow_setup(&fr, fr.shade.L[l], &proto, &steps);
        for (uint32_t z = 0; z < m[2]; z++)
            for (uint32_t y = 0; y < m[1]; y++)
                for (uint32_t x = 0; x < m[0]; x++) {
                    const uint32_t g[3] = {x, y, z};
                    int32_t p[3];
                    for (int a = 0; a < 3; a++) {
                        const int32_t at = (int32_t)(g[a] << Lg);
                        p[a] = (at < n[a] - 1 ? at : n[a] - 1) << 16; /* beyond the far face: at it */
                    }
                    uint32_t T = QVR_UQ31_ONE;
                    qvr_ray ray;
                    if (ok && qvr__shadow_ray(&fr, &proto, p, &ray)) {
                        qvr_ray_result res;
                        qvr__cast(ctx, &ray, &res, &st);
                        T = res.T;
                    }
                    *out++ = (uint16_t)((T + (1u << 15)) >> 16); /* UQ1.31 -> UQ1.15, rounded */
                }
    }
    ctx->light_ready = true;
    ctx->light_cam = *cam;
    if (stats) {
        /* the shadow rays' own counts, and their samples as shadow_samples */
        *stats = st;
        stats->shadow_samples = st.samples;
    }
    return QVR_OK;
}

#else
/* Not built: the call exists and refuses (qvr_config.h). */
qvr_status qvr_light_volume(qvr_context *ctx, const qvr_camera *cam, qvr_stats *stats)
{
    (void)ctx;
    (void)cam;
    (void)stats;
    return QVR_ERR_PARAM;
}
#endif
