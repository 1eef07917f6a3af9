/*
 * qvr_splat.c - splatting (Westover 1990, "Footprint evaluation for volume rendering") and
 * hierarchical splatting (Laur and Hanrahan 1991, "Hierarchical splatting"), the object-order
 * renderer beside the ray caster. Same volume, TF tables, min-max blocks, strips, formats and
 * statistics; the same emission-absorption model as QVR_METHOD_EMISSION_ABSORPTION.
 *
 * The model. Each voxel v is classified by its own value (pre-classification): extinction
 * sigma_v (UQ4.28 per unit distance) and colour c_v (UQ1.15) from the TF tables. The extinction
 * field is reconstructed as sigma(x) = sum_v sigma_v h(x - x_v), emission likewise with
 * sigma_v c_v, for a kernel h isotropic in index space (voxel steps) with radius R and unit
 * integral (qvr_splat_kernel). A ray's optical depth through voxel v is sigma_v times the
 * kernel's line integral along the ray, its footprint F(d) = F1(d^2/R^2) / R^2 (index arc length,
 * d the index-space distance from x_v to the ray), times k, the unit distances per index length
 * along the view: the footprint table holds F1's shape (src/qvr_tables.c). Kernels that sum to
 * one over the lattice make a slab of slices give sigma * its thickness, so the slice spacing
 * is accounted for by the footprints themselves (the unit-distance convention of the ray caster).
 *
 * Sheets (Westover 1990). Voxels are visited slice by slice along the principal axis p (the
 * volume axis most parallel to the view), front to back (or back to front). Each slice's
 * footprints add optical depth tau and emission E (UQ6.26) into a sheet buffer; the sheet is
 * then composited into the image as one slab: alpha = 1 - exp(-tau), premultiplied colour
 * E (1 - exp(-tau)) / tau (qvr_slab_gain_uq31), front to back C += T c, T -= T alpha (as the ray
 * caster composites, so C <= 1 - T), back to front C = c + C e^-tau, A = alpha + A e^-tau.
 * Object-aligned sheets pop when the principal axis switches (tests/test_splat.c measures it).
 *
 * Footprint rasterisation. A voxel projects to the screen point (X, Y) (Q.32 pixels); the
 * footprint is an ellipse, q(dx, dy) = kxx dx^2 + 2 kxy dx dy + kyy dy^2 = d^2/R^2, the same for
 * every voxel of an orthographic frame (anisotropic spacing makes it an ellipse). Under
 * perspective each voxel gets the footprint of the ray through its centre: the orthographic
 * footprint of that ray's direction (d^2 = |u|^2 - (u . g)^2 / |g|^2 for the index offset u of a
 * screen offset at the voxel's depth, g the ray's index-space direction; its k likewise), scaled
 * by the voxel's magnification (one division per voxel). What remains approximate is that the
 * rays through the footprint's other pixels are taken parallel to that one: tests/test_splat.c
 * measures it against each pixel's own ray (0.6 LSB on the default views, 7.6 on a view from
 * 1.2 R with a 60 degree field; the magnification alone, with the forward footprint, gave 4.7
 * and 39). q is evaluated at pixel centres by forward differences, exact 64-bit additions from
 * values computed once per footprint: no per-pixel multiplication for q and no division
 * anywhere per pixel.
 *
 * Skipping. Slices and blocks outside the box of non-transparent min-max blocks are never
 * visited, nor transparent blocks, nor blocks whose projection cannot reach the band; a voxel of
 * zero extinction throws nothing. Front to back, a pixel that is already opaque (T below the ERT
 * threshold, as for rays) takes no more footprint work, and a band all of whose pixels inside
 * band are opaque ends early.
 *
 * Bands (small framebuffers). Object order needs an accumulator per pixel: a band of
 * cfg.splat_rows rows (or the whole row range) at QVR_SPLAT_PIXEL_BYTES per pixel. A board with
 * RAM for one strip renders band after band; each band traverses again the voxels whose
 * footprints can reach it (blocks are culled by their projected extent). Pixels do not depend on
 * the banding: the same footprints reach them in the same sheets and the sums are exact integer
 * sums (saturating sums of non-negative terms, which do not depend on their order either).
 *
 * The hierarchy (QVR_METHOD_HSPLAT). A pyramid in working memory: the node of level L covers
 * 2^L voxels per axis and holds the mean extinction of its nominal cube (voxels outside the
 * volume count as empty), the extinction-weighted mean colour, the mean TF RGBA (premultiplied)
 * and the variance of its voxels' RGBA about that mean (summed over the four channels), built
 * bottom up by the law of total variance in qvr_set_tf. For every sheet the pyramid is walked
 * from the root through the nodes that contain the slice; a node whose RMS error times 2^L (a
 * ray through it accumulates the error over its depth; the plain RMS would let a large node that
 * is mostly empty hide a small dense feature) is below cfg.lod_error, or whose projected
 * footprint is smaller than cfg.lod_pixels, is drawn whole as
 * one footprint of radius 2^L R and 2^L times the optical depth (its voxels' superposition along
 * the view: 2^L slices of the mean), into the sheet of its centre slice; other nodes descend to
 * their children, and the voxels of level 0 are drawn exactly as the flat splatter draws them.
 * With both bounds 0 no node is drawn whole and the image is the flat splatter's, byte for byte.
 */
#include "qvr_internal.h"
#include "qvr_tables.h"

#if QVR_ENABLE_SPLAT

#define QVR__ONE32 ((int64_t)1 << 32)          /* 1.0 in Q.32 */
#define QVR__HALF32 ((int64_t)1 << 31)         /* 0.5 in Q.32 */
/* A voxel step may project to at most 2^QVR__SPLAT_PX_LOG2 pixels (a closer zoom is refused
 * with QVR_ERR_CAMERA): keeps every footprint product inside 64 bits. */
#define QVR__SPLAT_PX_LOG2 10
/* Perspective: voxels nearer than 2^-QVR__SPLAT_NEAR_LOG2 of the eye distance are not drawn. */
#define QVR__SPLAT_NEAR_LOG2 8
/* Footprints with a half-extent above this many pixels (Q.16) are not drawn (perspective, next
 * to the eye). */
#define QVR__SPLAT_RADIUS_MAX_Q16 ((int64_t)8192 << 16)

/* The image accumulator of a band pixel: premultiplied colour and T (front to back) or A (back
 * to front), UQ1.31. */
typedef struct {
    uint32_t c[3];
    uint32_t t;
} qvr__image_px;

/* A sheet pixel: optical depth and emission of the current slice, UQ6.26 (saturating). */
typedef struct {
    uint32_t tau;
    uint32_t e[3];
} qvr__sheet_px;

typedef struct {
    const qvr_context *ctx;
    qvr_stats *st;
    bool persp, f2b, u8;
    int p, au, av;               /* principal axis; the slice's axes (au the inner loop) */
    uint32_t n[3];
    uint32_t W;
    int64_t A[2][3];             /* screen x, y per index step, Q.32 pixels (perspective: at the
                                    eye distance, relative to the image centre) */
    int64_t base[2];             /* the same at index (0, 0, 0) */
    int64_t centre[2];           /* perspective: the image centre, Q.32 */
    int64_t Fd[3], fd_base;      /* perspective: depth / eye distance per index step and at
                                    index (0, 0, 0), Q.32 */
    int64_t kxx, kxy, kyy;       /* footprint quadratic form q = d^2/R^2 per pixel^2, Q.32 */
    int64_t rx, ry;              /* footprint half-extents, Q.16 pixels */
    qvr__len amp;                /* peak optical depth of a footprint per unit extinction */
    const uint16_t *shape;       /* the kernel's footprint table */
    uint32_t t_stop;             /* front to back: a pixel is opaque once T < t_stop (0: never) */
    int64_t eye_p;               /* the eye's index coordinate along p, Q.16 (clamped) */
    /* perspective: each voxel's footprint is that of the ray through its centre */
    int64_t eye[3];              /* the eye in index space, Q40.24 */
    int32_t gr[3], gu[3];        /* G (x) right and G (x) up (index steps per R), scaled by 2^-se
                                    to below 2^28 */
    int64_t RR, UU, RU;          /* their Gram entries */
    qvr__len C;                  /* q per pixel^2 per unit of those entries, at depth ratio 1 */
    bool aniso;                  /* the spacing is not isotropic: k varies with the direction */
    uint32_t w[3];               /* (Gmin / G_a)^2, Q.30 */
    qvr__len amp_dir;            /* amp / rho(forward), rho(e) = |e|_world / |e|_index scaled */
    int64_t hf;                  /* the kernel's support along forward, Q.16 px at the eye distance */
    int64_t inv_f;               /* 1 / F (F: the focal length in pixels), Q.32 */
    /* the band */
    uint32_t y0, y1;
    qvr__image_px *img;
    qvr__sheet_px *sheet;
    uint16_t *span;              /* per band row: touched pixels [span[2r], span[2r+1]) */
    uint32_t open;               /* band pixels that are not opaque */
    bool band_all;               /* the band holds every row of the image (no culling needed) */
    uint64_t visited;            /* voxels looked at in the current slice */
    /* the hierarchy */
    uint64_t lod_err2;           /* lod_error^2, Q.32 (8-bit LSB); 0 = never */
    int64_t lod_px;              /* lod_pixels, Q.16; 0 = never */
} qvr__splatter;

/* ---- per-voxel classification (the voxel's own value, no interpolation between voxels) ---- */

/* The TF table position of voxel value v: entry i and fraction r (UQ0.11). u8 values are table
 * entries; u16 values lie between the entries around them (as the ray caster reads). */
QVR__INLINE uint32_t qvr__tf_pos(const qvr_context *ctx, uint32_t v, bool u8, uint32_t *r)
{
    if (u8) {
        *r = 0;
        return v;
    }
    const uint32_t u = (v << QVR__FRAC_BITS) >> ctx->value_shift;
    *r = u & QVR__FRAC_MASK;
    return u >> QVR__FRAC_BITS;
}

/* Extinction (UQ4.28) and colour (UQ1.15) of the TF at voxel value v, linear between table
 * entries; the colour is left as it was when the extinction is 0. */
QVR__INLINE uint32_t qvr__classify(const qvr_context *ctx, uint32_t v, bool u8, uint32_t c[3])
{
    uint32_t r;
    const uint32_t i = qvr__tf_pos(ctx, v, u8, &r);
    const uint32_t *s = ctx->tf_sigma + i;
    const uint32_t sigma = u8 ? s[0] : qvr__lerp_u32(s[0], s[1], r);
    if (sigma == 0) return 0;
    const uint16_t *t = ctx->tf_color + 3 * i;
    for (int ch = 0; ch < 3; ch++)
        c[ch] = u8 ? t[ch]
                   : (uint32_t)((int32_t)t[ch] + ((((int32_t)t[ch + 3] - (int32_t)t[ch]) * (int32_t)r) >>
                                                 QVR__FRAC_BITS));
    return sigma;
}

QVR__INLINE uint32_t qvr__voxel_value(const qvr_context *ctx, size_t idx, bool u8)
{
    return u8 ? ((const uint8_t *)ctx->vol.voxels)[idx] : ((const uint16_t *)ctx->vol.voxels)[idx];
}

/* ---- frame geometry ---- */

/* Scales the index-space vector v (any size) to below 2^28 in magnitude: v * 2^-sh. */
static int qvr__norm28(const int64_t v[3], int32_t out[3])
{
    uint64_t m = 0;
    for (int a = 0; a < 3; a++) if ((uint64_t)qvr__abs64(v[a]) > m) m = (uint64_t)qvr__abs64(v[a]);
    const int sh = qvr__bitlen64(m) - 28;
    for (int a = 0; a < 3; a++) out[a] = (int32_t)qvr_shift_sat_i64(v[a], -sh);
    return sh;
}

/* rho(e) = sqrt(sum e_a^2 w_a / sum e_a^2), Q.30: the world length of an index-space vector
 * relative to its index length, up to the frame's constant Gmin. */
static uint32_t qvr__rho(const qvr__splatter *S, const int32_t e[3])
{
    uint64_t n2 = 0, num = 0;
    for (int a = 0; a < 3; a++) {
        const uint64_t e2 = (uint64_t)qvr__smul64(e[a], e[a]);
        n2 += e2;
        num += qvr_muldiv_u64(e2, S->w[a], (uint64_t)1 << 30);
    }
    if (n2 == 0) return 1u << 30;
    return qvr_isqrt64(qvr_muldiv_u64(num, (uint64_t)1 << 60, n2));
}

/* Perspective set-up: the Gram form of the screen axes in index space and its scale. */
static qvr_status qvr__persp_setup(qvr__splatter *S, const qvr_frame *fr, uint64_t P_q16, uint32_t R_q16,
                                   int64_t gmax)
{
    int64_t ar[3], au[3], both[6];
    for (int a = 0; a < 3; a++) {
        S->eye[a] = fr->origin0[a];
        ar[a] = qvr_mul_shr_i64(fr->G_q20[a], fr->right[a], 30);     /* Q.20 index steps per R */
        au[a] = qvr_mul_shr_i64(fr->G_q20[a], fr->up[a], 30);
        both[a] = ar[a];
        both[a + 3] = au[a];
    }
    uint64_t m = 0;
    for (int t = 0; t < 6; t++) if ((uint64_t)qvr__abs64(both[t]) > m) m = (uint64_t)qvr__abs64(both[t]);
    const int se = qvr__bitlen64(m) - 28;
    S->RR = S->UU = S->RU = 0;
    for (int a = 0; a < 3; a++) {
        S->gr[a] = (int32_t)qvr_shift_sat_i64(ar[a], -se);
        S->gu[a] = (int32_t)qvr_shift_sat_i64(au[a], -se);
        S->RR += qvr__smul64(S->gr[a], S->gr[a]);
        S->UU += qvr__smul64(S->gu[a], S->gu[a]);
        S->RU += qvr__smul64(S->gr[a], S->gu[a]);
    }
    /* q per px^2 = r^2 M 2^(2 se - 40) / (P R)^2 (P px per R, R the kernel radius in steps):
     * C = 2^(2 se + 56) / D^2 for D = P_q16 R_q16 = Dm 2^De, Dm in [2^31, 2^32) */
    const uint64_t D = (uint64_t)qvr_mul_shr_i64((int64_t)P_q16, R_q16, 0);
    const int De = qvr__bitlen64(D) - 32;
    const uint64_t Dm = De >= 0 ? D >> De : D << -De;
    const uint64_t q126 = qvr_muldiv_u64((uint64_t)1 << 63, (uint64_t)1 << 63, qvr__umul64((uint32_t)Dm, (uint32_t)Dm));
    S->C = qvr__len_from_u64(q126, 70 + 2 * De - 2 * se);
    /* k along a ray: the forward amplitude times rho(ray) / rho(forward) */
    int64_t gmin = gmax;
    for (int a = 0; a < 3; a++) if (fr->G_q20[a] < gmin) gmin = fr->G_q20[a];
    S->aniso = false;
    for (int a = 0; a < 3; a++) {
        const uint64_t g = qvr_muldiv_u64((uint64_t)gmin, (uint64_t)1 << 30, (uint64_t)fr->G_q20[a]);
        S->w[a] = (uint32_t)(qvr__umul64((uint32_t)g, (uint32_t)g) >> 30);
        if (fr->G_q20[a] != gmin) S->aniso = true;
    }
    S->amp_dir = S->amp;
    if (S->aniso) {
        int32_t f[3];
        (void)qvr__norm28(fr->dir0, f);
        const uint32_t rf = qvr__rho(S, f);
        if (rf == 0) return QVR_ERR_CAMERA;
        S->amp_dir = qvr__len_from_u64(qvr_muldiv_u64(S->amp.m, (uint64_t)1 << 30, rf), S->amp.e);
    }
    /* 1 / F, F = H cos / (2 sin) pixels */
    const uint64_t F_q16 = qvr_muldiv_u64(qvr__umul64(S->ctx->cfg.height, (uint32_t)fr->tan_cos_q30), (uint64_t)1 << 16,
                                          2u * (uint64_t)(uint32_t)fr->tan_sin_q30);
    if (F_q16 == 0) return QVR_ERR_CAMERA;
    S->inv_f = (int64_t)qvr_muldiv_u64((uint64_t)1 << 48, 1u, F_q16);
    return QVR_OK;
}

/* The footprint of the perspective ray through the index point idx2 / 2 at screen (X, Y) with
 * depth ratio r and magnification inv (Q.32): the orthographic footprint of that ray's direction
 * (d^2 = |u|^2 - (u . g)^2 / |g|^2 for the index offset u of a screen offset, g the direction),
 * scaled to the voxel's depth; its half-extents bound the tilted kernel's shadow (support along
 * right plus support along forward times the ray's tangent); and its amplitude. */
static void qvr__persp_footprint(const qvr__splatter *S, const uint32_t idx2[3], int64_t X, int64_t Y,
                                 int64_t r, int64_t inv, int64_t k[3], int64_t *rx, int64_t *ry,
                                 qvr__len *amp)
{
    int64_t gv[3];
    for (int a = 0; a < 3; a++) gv[a] = ((int64_t)idx2[a] << 23) - S->eye[a];  /* Q.24 */
    int32_t g[3];
    (void)qvr__norm28(gv, g);
    int64_t pr = 0, pu = 0, n2 = 0;
    for (int a = 0; a < 3; a++) {
        pr += qvr__smul64(S->gr[a], g[a]);
        pu += qvr__smul64(S->gu[a], g[a]);
        n2 += qvr__smul64(g[a], g[a]);
    }
    int64_t mxx = S->RR, myy = S->UU, mxy = S->RU;
    if (n2 > 0) {
        mxx -= (int64_t)qvr_muldiv_u64((uint64_t)qvr__abs64(pr), (uint64_t)qvr__abs64(pr), (uint64_t)n2);
        myy -= (int64_t)qvr_muldiv_u64((uint64_t)qvr__abs64(pu), (uint64_t)qvr__abs64(pu), (uint64_t)n2);
        const int64_t c = (int64_t)qvr_muldiv_u64((uint64_t)qvr__abs64(pr), (uint64_t)qvr__abs64(pu), (uint64_t)n2);
        mxy -= (pr < 0) != (pu < 0) ? -c : c;
    }
    if (mxx < 0) mxx = 0;
    if (myy < 0) myy = 0;
    /* k = r^2 C M; the screen's y runs down, so the cross term changes sign */
    const int64_t r2 = qvr_mul_shr_i64(r, r, 32);
    const int64_t m3[3] = {mxx, -mxy, myy};
    for (int t = 0; t < 3; t++) {
        const int64_t v = qvr_mul_shr_i64(qvr_mul_shr_i64(m3[t], (int64_t)S->C.m, 32), r2, 32);
        k[t] = qvr_shift_sat_i64(v, 32 - S->C.e);
    }
    const int64_t tx = qvr_mul_shr_i64(qvr__abs64(X - S->centre[0]), S->inv_f, 32);   /* Q.32 */
    const int64_t ty = qvr_mul_shr_i64(qvr__abs64(Y - S->centre[1]), S->inv_f, 32);
    *rx = qvr_mul_shr_i64(S->rx + qvr_mul_shr_i64(S->hf, tx, 32), inv, 32) + 1;
    *ry = qvr_mul_shr_i64(S->ry + qvr_mul_shr_i64(S->hf, ty, 32), inv, 32) + 1;
    *amp = S->amp_dir;
    if (S->aniso) *amp = qvr__len_from_u64(qvr__umul64(S->amp_dir.m, qvr__rho(S, g)), S->amp_dir.e + 30);
}

/* Sets up the projection, the footprint and the slice order of a frame. */
static qvr_status qvr__splat_setup(qvr__splatter *S, const qvr_context *ctx, const qvr_frame *fr)
{
    const qvr_render_config *cfg = &ctx->cfg;
    S->ctx = ctx;
    S->persp = fr->perspective;
    S->f2b = !QVR_ENABLE_B2F || cfg->order == QVR_ORDER_FRONT_TO_BACK;
    S->u8 = !QVR_ENABLE_U16 || ctx->vol.type == QVR_VOXEL_U8;
    S->n[0] = ctx->vol.nx;
    S->n[1] = ctx->vol.ny;
    S->n[2] = ctx->vol.nz;
    S->W = cfg->width;
    const uint64_t H = cfg->height;
    /* pixels per R: orthographic H / view height; perspective H / (2 tan(fov/2) dist), the scale
     * at the eye distance */
    uint64_t P_q16;
    if (!S->persp)
        P_q16 = qvr_muldiv_u64(H, (uint64_t)1 << 32, (uint64_t)(uint32_t)fr->view_height_q16);
    else
        P_q16 = qvr_muldiv_u64(qvr__umul64((uint32_t)H, (uint32_t)fr->tan_cos_q30), (uint64_t)1 << 32,
                               qvr__umul64((uint32_t)fr->tan_sin_q30, (uint32_t)fr->dist_q16) << 1);
    if (P_q16 == 0 || P_q16 > ((uint64_t)1 << 44)) return QVR_ERR_CAMERA;
    int64_t gmax = 0;
    for (int a = 0; a < 3; a++) if (fr->G_q20[a] > gmax) gmax = fr->G_q20[a];
    for (int a = 0; a < 3; a++) {
        const uint64_t G = (uint64_t)fr->G_q20[a];
        /* right_q30 * P_q16 / G_q20 * 2^(32 - 30 - 16 + 20) */
        S->A[0][a] = qvr_signed_muldiv_i64(fr->right[a], P_q16 << 6, G);
        S->A[1][a] = -qvr_signed_muldiv_i64(fr->up[a], P_q16 << 6, G);
        for (int r = 0; r < 2; r++)
            if (qvr__abs64(S->A[r][a]) > ((int64_t)1 << (32 + QVR__SPLAT_PX_LOG2))) return QVR_ERR_CAMERA;
    }
    for (int r = 0; r < 2; r++) {
        int64_t b = 0;
        for (int a = 0; a < 3; a++) b -= qvr__mul_count_i64(S->n[a] - 1, S->A[r][a]) / 2;
        S->centre[r] = (int64_t)(r == 0 ? cfg->width : cfg->height) << 31;
        S->base[r] = S->persp ? b : b + S->centre[r];
    }
    S->fd_base = QVR__ONE32;
    for (int a = 0; a < 3; a++) {
        S->Fd[a] = 0;
        if (!S->persp) continue;
        /* fwd / G (R per index step, Q.32), then / dist */
        const int64_t fr_q32 = qvr_signed_muldiv_i64(fr->fwd[a], (uint64_t)1 << 22, (uint64_t)fr->G_q20[a]);
        S->Fd[a] = qvr_signed_muldiv_i64(fr_q32, (uint64_t)1 << 16, (uint64_t)fr->dist_q16);
        S->fd_base -= qvr__mul_count_i64(S->n[a] - 1, S->Fd[a]) / 2;
    }

    /* The footprint (see the header): with Gn_a = G_a / Gmax and pa_a = Gn_b Gn_c (b, c the
     * other axes), kxx = Z^2 sum up_a^2 pa_a^2 / den, kyy = Z^2 sum right_a^2 pa_a^2 / den,
     * kxy = Z^2 sum right_a up_a pa_a^2 / den, den = sum fwd_a^2 Gn_a^2, Z = Gmax / (P R): the
     * inverse of the projection's Gram matrix in closed form (Cauchy-Binet), all terms <= 1. */
    const uint32_t R_q16 = (uint32_t)(cfg->splat_radius ? cfg->splat_radius
                                      : cfg->splat_kernel == QVR_KERNEL_CONE ? QVR_SPLAT_RADIUS_CONE
                                                                              : QVR_SPLAT_RADIUS_GAUSS);
    uint64_t gn[3], pa2[3];
    for (int a = 0; a < 3; a++) gn[a] = qvr_muldiv_u64((uint64_t)fr->G_q20[a], (uint64_t)1 << 30, (uint64_t)gmax);
    static const uint8_t other1[3] = {1, 2, 0}, other2[3] = {2, 0, 1};
    for (int a = 0; a < 3; a++) {
        const uint64_t pa = qvr__umul64((uint32_t)gn[other1[a]], (uint32_t)gn[other2[a]]) >> 30; /* Q.30 */
        pa2[a] = qvr__umul64((uint32_t)pa, (uint32_t)pa);                 /* Q.60 */
    }
    uint64_t den = 0, nx = 0, ny = 0, nxy_pos = 0, nxy_neg = 0, sx = 0, sy = 0;
    for (int a = 0; a < 3; a++) {
        const uint64_t f2 = (uint64_t)qvr__smul64(fr->fwd[a], fr->fwd[a]);   /* Q.60 */
        const uint64_t r2 = (uint64_t)qvr__smul64(fr->right[a], fr->right[a]);
        const uint64_t u2 = (uint64_t)qvr__smul64(fr->up[a], fr->up[a]);
        const int64_t ru = qvr__smul64(fr->right[a], fr->up[a]);
        den += qvr_muldiv_u64(f2, qvr__umul64((uint32_t)gn[a], (uint32_t)gn[a]), (uint64_t)1 << 60);
        nx += qvr_muldiv_u64(u2, pa2[a], (uint64_t)1 << 60);
        ny += qvr_muldiv_u64(r2, pa2[a], (uint64_t)1 << 60);
        if (ru >= 0) nxy_pos += qvr_muldiv_u64((uint64_t)ru, pa2[a], (uint64_t)1 << 60);
        else nxy_neg += qvr_muldiv_u64((uint64_t)-ru, pa2[a], (uint64_t)1 << 60);
        /* half-extents: rx = sqrt(sum right_a^2 / Gn_a^2) / Z, Q.32 sums */
        const uint64_t g2 = qvr__umul64((uint32_t)gn[a], (uint32_t)gn[a]);
        sx += qvr_muldiv_u64(r2, (uint64_t)1 << 32, g2);
        sy += qvr_muldiv_u64(u2, (uint64_t)1 << 32, g2);
    }
    if (den == 0) return QVR_ERR_CAMERA;
    const uint64_t Z = qvr_muldiv_u64((uint64_t)gmax, (uint64_t)1 << 44, (uint64_t)qvr_mul_shr_i64((int64_t)P_q16, R_q16, 0)); /* Q.32 */
    if (Z == 0) return QVR_ERR_CAMERA;
    const uint64_t Z2 = qvr_muldiv_u64(Z, Z, (uint64_t)1 << 32);
    const uint64_t kmax = (uint64_t)1 << 62;
    uint64_t k;
    k = qvr_muldiv_u64(Z2, nx, den); S->kxx = (int64_t)(k > kmax ? kmax : k);
    k = qvr_muldiv_u64(Z2, ny, den); S->kyy = (int64_t)(k > kmax ? kmax : k);
    const bool neg = nxy_neg > nxy_pos;
    k = qvr_muldiv_u64(Z2, neg ? nxy_neg - nxy_pos : nxy_pos - nxy_neg, den);
    S->kxy = (int64_t)(k > kmax ? kmax : k);
    if (neg) S->kxy = -S->kxy;
    /* +2 LSB: the half-extents bound the ellipse from outside despite the rounding */
    S->rx = (int64_t)qvr_muldiv_u64(qvr_isqrt64(sx), (uint64_t)1 << 32, Z) + 2;
    S->ry = (int64_t)qvr_muldiv_u64(qvr_isqrt64(sy), (uint64_t)1 << 32, Z) + 2;
    if (!S->persp && (S->rx > QVR__SPLAT_RADIUS_MAX_Q16 || S->ry > QVR__SPLAT_RADIUS_MAX_Q16))
        return QVR_ERR_CAMERA;
    {
        uint64_t sf = 0;
        for (int a = 0; a < 3; a++)
            sf += qvr_muldiv_u64((uint64_t)qvr__smul64(fr->fwd[a], fr->fwd[a]), (uint64_t)1 << 32,
                                 qvr__umul64((uint32_t)gn[a], (uint32_t)gn[a]));
        S->hf = (int64_t)qvr_muldiv_u64(qvr_isqrt64(sf), (uint64_t)1 << 32, Z) + 2;
    }

    /* Peak optical depth per unit extinction: k * F1(0) / R^2 (F1: the kernel of radius 1). */
    const int kernel = cfg->splat_kernel == QVR_KERNEL_CONE ? 1 : 0;
    S->shape = kernel ? qvr_splat_cone_table : qvr_splat_gauss_table;
    const uint64_t peak_q24 = qvr_muldiv_u64(qvr_splat_peak_q24[kernel], (uint64_t)1 << 32,
                                             qvr__umul64(R_q16, R_q16));
    S->amp = qvr__len_from_u64(qvr__umul64(fr->fwd_k.m, (uint32_t)(peak_q24 > 0xFFFFFFFFu ? 0xFFFFFFFFu : peak_q24)),
                               fr->fwd_k.e + 24);

    if (S->persp) {
        qvr_status ps = qvr__persp_setup(S, fr, P_q16, R_q16, gmax);
        if (ps != QVR_OK) return ps;
    }
    /* principal axis: the largest |forward| component (ties: the lower axis) */
    S->p = 0;
    for (int a = 1; a < 3; a++)
        if (qvr__abs64(fr->fwd[a]) > qvr__abs64(fr->fwd[S->p])) S->p = a;
    S->au = S->p == 0 ? 1 : 0;
    S->av = S->p == 2 ? 1 : 2;
    /* the eye along p: orthographic eyes are at infinity on the side the view comes from */
    const int64_t far = (int64_t)1 << 40;
    if (!S->persp) {
        S->eye_p = fr->fwd[S->p] > 0 ? -far : far;
    } else {
        const int64_t e = fr->origin0[S->p] >> 8; /* IX (Q.24) -> Q.16 */
        S->eye_p = e < -far ? -far : e > far ? far : e;
    }
    S->t_stop = cfg->ert >= 65536u || !S->f2b ? 0u : QVR_UQ31_ONE - (cfg->ert << 15) + 1u;
    S->lod_err2 = qvr__umul64((uint32_t)cfg->lod_error, (uint32_t)cfg->lod_error);
    S->lod_px = cfg->lod_pixels;
    return QVR_OK;
}

/* Slice order: front to back by increasing distance from the eye along p (both sides of it
 * when the eye lies within the volume's extent), back to front the reverse. */
typedef struct {
    int32_t lo, hi;              /* the next candidates below and above */
    int32_t last;
} qvr__slice_order;

static void qvr__order_init(const qvr__splatter *S, qvr__slice_order *o)
{
    o->last = (int32_t)S->n[S->p] - 1;
    if (S->f2b) {
        int64_t f = S->eye_p >> 16;              /* floor */
        if (f < -1) f = -1;
        if (f > o->last) f = o->last;
        o->lo = (int32_t)f;
        o->hi = (int32_t)f + 1;
    } else {
        o->lo = 0;
        o->hi = o->last;
    }
}

/* The next slice, or -1 when all are done. */
static int32_t qvr__order_next(const qvr__splatter *S, qvr__slice_order *o)
{
    if (S->f2b) {
        const bool lo_ok = o->lo >= 0, hi_ok = o->hi <= o->last;
        if (!lo_ok && !hi_ok) return -1;
        bool take_lo = lo_ok;
        if (lo_ok && hi_ok) take_lo = S->eye_p - (int64_t)o->lo * 65536 <= (int64_t)o->hi * 65536 - S->eye_p;
        return take_lo ? o->lo-- : o->hi++;
    }
    if (o->lo > o->hi) return -1;
    /* back to front: the farther end first */
    const bool take_lo = S->eye_p - (int64_t)o->lo * 65536 >= (int64_t)o->hi * 65536 - S->eye_p;
    return take_lo ? o->lo++ : o->hi--;
}

/* Screen position (Q.32 pixels) of the index point idx2 / 2 (half steps, so that node centres
 * are exact), with its depth ratio r and magnification inv (Q.32; both 1 orthographic). False
 * when it lies too near the eye or behind it. */
static bool qvr__project(const qvr__splatter *S, const uint32_t idx2[3], int64_t *X, int64_t *Y,
                         int64_t *r, int64_t *inv)
{
    int64_t x = 0, y = 0;
    for (int a = 0; a < 3; a++) {
        x += qvr__mul_count_i64(idx2[a], S->A[0][a]);
        y += qvr__mul_count_i64(idx2[a], S->A[1][a]);
    }
    x = S->base[0] + x / 2;
    y = S->base[1] + y / 2;
    if (!S->persp) {
        *X = x;
        *Y = y;
        *r = *inv = QVR__ONE32;
        return true;
    }
    int64_t d = 0;
    for (int a = 0; a < 3; a++) d += qvr__mul_count_i64(idx2[a], S->Fd[a]);
    d = S->fd_base + d / 2;
    if (d < (QVR__ONE32 >> QVR__SPLAT_NEAR_LOG2)) return false;
    const int64_t m = (int64_t)qvr_udiv64(UINT64_MAX, (uint64_t)d);     /* 2^64 / d, Q.32 */
    *X = S->centre[0] + qvr_mul_shr_i64(x, m, 32);
    *Y = S->centre[1] + qvr_mul_shr_i64(y, m, 32);
    *r = d;
    *inv = m;
    return true;
}

/* ---- one footprint ---- */

/* Ceiling and floor of a Q.32 value as integers. */
static inline int64_t qvr__ceil32(int64_t v) { return -((-v) >> 32); }
static inline int64_t qvr__floor32(int64_t v) { return v >> 32; }

/* Throws a footprint centred at (X, Y) (Q.32 pixels) with quadratic form k = {kxx, kxy, kyy}
 * (Q.32 per pixel^2), half-extents rx, ry (Q.16 pixels), peak optical depth st and emission se
 * (UQ6.26), into the sheet. */
static void qvr__splat_draw(qvr__splatter *S, int64_t X, int64_t Y, const int64_t k[3], int64_t rx,
                            int64_t ry, uint32_t st, const uint32_t se[3])
{
    const int64_t kxx = k[0], kxy = k[1], kyy = k[2];
    /* pixels whose centres (p + 1/2) lie within the half-extents */
    int64_t xl = qvr__ceil32(X - (rx << 16) - QVR__HALF32), xh = qvr__floor32(X + (rx << 16) - QVR__HALF32);
    int64_t yl = qvr__ceil32(Y - (ry << 16) - QVR__HALF32), yh = qvr__floor32(Y + (ry << 16) - QVR__HALF32);
    /* The differences start at the footprint's own top row, whatever the band: a pixel's q
     * then does not depend on where the bands are cut (the left edge is clipped to the image,
     * the same for every band). */
    const int64_t ytop = yl;
    if (xl < 0) xl = 0;
    if (xh > (int64_t)S->W - 1) xh = (int64_t)S->W - 1;
    if (yl < (int64_t)S->y0) yl = S->y0;
    if (yh > (int64_t)S->y1 - 1) yh = (int64_t)S->y1 - 1;
    if (xl > xh || yl > yh) return;
    S->st->splats++;
    S->st->splat_pixels += qvr__umul64((uint32_t)(xh - xl + 1), (uint32_t)(yh - yl + 1));
    /* offsets of the first pixel centre, Q.16 (|d| < 2^29), and the forward differences:
     * Q(i, j) = q at pixel (xl + i, ytop + j), Q.32 */
    const int64_t dx0 = ((xl << 32) + QVR__HALF32 - X) >> 16, dy0 = ((int64_t)((uint64_t)ytop << 32) + QVR__HALF32 - Y) >> 16;
    const int32_t fx = (int32_t)dx0, fy = (int32_t)dy0;   /* |d| < 2^29 */
    int64_t q_row = qvr_mul_shr_i64(kxx, qvr__smul64(fx, fx), 32) + qvr_mul_shr_i64(kxy, qvr__smul64(fx, fy) + qvr__smul64(fx, fy), 32) +
                    qvr_mul_shr_i64(kyy, qvr__smul64(fy, fy), 32);
    int64_t dx_row = qvr_mul_shr_i64(kxx, dx0 + dx0, 16) + qvr_mul_shr_i64(kxy, dy0 + dy0, 16) + kxx;
    int64_t dy = qvr_mul_shr_i64(kyy, dy0 + dy0, 16) + qvr_mul_shr_i64(kxy, dx0 + dx0, 16) + kyy;
    const int64_t kxx2 = kxx + kxx, kxy2 = kxy + kxy, kyy2 = kyy + kyy;
    if (yl > ytop) {
        /* the rows above the band, n steps of the row recurrence at once (the same integers):
         * q += n dy + n(n-1) kyy, dy += 2n kyy, dx += 2n kxy */
        const int64_t n = yl - ytop;
        q_row += qvr__mul_count_i64(n, dy) + qvr__mul_count_i64((int64_t)qvr__umul64((uint32_t)n, (uint32_t)(n - 1)), kyy);
        dy += qvr__mul_count_i64(n, kyy2);
        dx_row += qvr__mul_count_i64(n, kxy2);
    }
    const uint32_t t_stop = S->t_stop, W = S->W;
    const uint16_t *shape = S->shape;
    for (int64_t py = yl; py <= yh; py++) {
        const size_t row = (size_t)(py - S->y0);
        qvr__sheet_px *sh = S->sheet + row * W;
        const qvr__image_px *im = S->img + row * W;
        int64_t q = q_row, d = dx_row;
        bool any = false;
        for (int64_t px = xl; px <= xh; px++) {
            if (q < QVR__ONE32 && im[px].t >= t_stop) {
                const uint32_t w = qvr__footprint_shape(shape, q <= 0 ? 0u : (uint32_t)(q >> 8));
                if (w) {
                    qvr__sheet_px *o = &sh[px];
                    o->tau = qvr__sat_add_u32(o->tau, (uint32_t)(qvr__umul64(st, w) >> 15));
                    o->e[0] = qvr__sat_add_u32(o->e[0], (uint32_t)(qvr__umul64(se[0], w) >> 15));
                    o->e[1] = qvr__sat_add_u32(o->e[1], (uint32_t)(qvr__umul64(se[1], w) >> 15));
                    o->e[2] = qvr__sat_add_u32(o->e[2], (uint32_t)(qvr__umul64(se[2], w) >> 15));
                    any = true;
                }
            }
            q += d;
            d += kxx2;
        }
        if (any) {
            uint16_t *s = S->span + 2 * row;
            if ((uint32_t)xl < s[0]) s[0] = (uint16_t)xl;
            if ((uint32_t)xh + 1u > s[1]) s[1] = (uint16_t)(xh + 1);
        }
        q_row += dy;
        dy += kyy2;
        dx_row += kxy2;
    }
}

/* The footprint of extinction sigma (UQ4.28) and colour c (UQ1.15) at the index point idx2 / 2,
 * level `level` (0: a voxel; a node of level L is 2^L times as wide and as deep). */
static void qvr__splat_at(qvr__splatter *S, const uint32_t idx2[3], uint32_t level, uint32_t sigma,
                          const uint32_t c[3])
{
    int64_t X, Y, r, inv;
    if (!qvr__project(S, idx2, &X, &Y, &r, &inv)) return;
    int64_t k[3] = {S->kxx, S->kxy, S->kyy}, rx = S->rx, ry = S->ry;
    qvr__len amp = S->amp;
    if (S->persp) qvr__persp_footprint(S, idx2, X, Y, r, inv, k, &rx, &ry, &amp);
    for (int t = 0; t < 3; t++) k[t] = qvr_shift_sat_i64(k[t], -2 * (int)level);
    rx <<= level;
    ry <<= level;
    if (rx > QVR__SPLAT_RADIUS_MAX_Q16 || ry > QVR__SPLAT_RADIUS_MAX_Q16) return;
    amp.e -= (int32_t)level;                       /* 2^L slices of the node's mean */
    const uint32_t st = qvr__tau(sigma, amp);
    if (st == 0) return;
    const uint32_t se[3] = {(uint32_t)(qvr__umul64(st, c[0]) >> 15), (uint32_t)(qvr__umul64(st, c[1]) >> 15),
                            (uint32_t)(qvr__umul64(st, c[2]) >> 15)};
    qvr__splat_draw(S, X, Y, k, rx, ry, st, se);
}

/* Voxel (i, j, k) in volume axes. */
static void qvr__splat_voxel(qvr__splatter *S, const uint32_t v[3])
{
    const qvr_context *ctx = S->ctx;
    const size_t idx = (size_t)v[0] + (size_t)S->n[0] * ((size_t)v[1] + (size_t)S->n[1] * v[2]);
    uint32_t c[3];
    const uint32_t sigma = qvr__classify(ctx, qvr__voxel_value(ctx, idx, S->u8), S->u8, c);
    if (sigma == 0) return;
    const uint32_t idx2[3] = {2 * v[0], 2 * v[1], 2 * v[2]};
    qvr__splat_at(S, idx2, 0, sigma, c);
}

/* Whether footprints of level `level` centred in the index box [lo, hi] can reach the band:
 * the box's projected rows (its corners; perspective magnifies by at most the nearest
 * corner's) widened by the largest footprint's half-extent. */
static bool qvr__box_reaches_band(const qvr__splatter *S, const uint32_t lo[3], const uint32_t hi[3],
                                  uint32_t level)
{
    if (S->band_all) return true;
    int64_t ymin = INT64_MAX, ymax = INT64_MIN, mag = 0, tan_y = 0;
    for (int c = 0; c < 8; c++) {
        const uint32_t idx2[3] = {2 * ((c & 1) ? hi[0] : lo[0]), 2 * ((c & 2) ? hi[1] : lo[1]),
                                  2 * ((c & 4) ? hi[2] : lo[2])};
        int64_t X, Y, r, inv;
        if (!qvr__project(S, idx2, &X, &Y, &r, &inv)) return true; /* near the eye: assume yes */
        if (Y < ymin) ymin = Y;
        if (Y > ymax) ymax = Y;
        if (inv > mag) mag = inv;
        if (S->persp) {
            const int64_t t = qvr_mul_shr_i64(qvr__abs64(Y - S->centre[1]), S->inv_f, 32);
            if (t > tan_y) tan_y = t;
        }
    }
    /* the largest footprint inside: depth and the ray's tangent are extreme at corners */
    int64_t ry = S->ry;
    if (S->persp) ry = qvr_mul_shr_i64(ry + qvr_mul_shr_i64(S->hf, tan_y, 32), mag, 32) + 1;
    ry <<= level;
    const int64_t reach = ry << 16;
    return ymax + reach >= ((int64_t)S->y0 << 32) + QVR__HALF32 - 1 &&
           ymin - reach <= ((int64_t)(S->y1 - 1) << 32) + QVR__HALF32 + 1;
}

/* ---- the flat splatter: one slice through the min-max blocks ---- */

static void qvr__slice_flat(qvr__splatter *S, uint32_t k)
{
    const qvr_context *ctx = S->ctx;
    const int p = S->p, au = S->au, av = S->av;
    const uint32_t *nb = ctx->nblk;
    const uint32_t bp = (k >> QVR_BLOCK_LOG2) < nb[p] ? k >> QVR_BLOCK_LOG2 : nb[p] - 1;
    for (uint32_t bv = ctx->content_blk_lo[av]; bv <= ctx->content_blk_hi[av]; bv++)
        for (uint32_t bu = ctx->content_blk_lo[au]; bu <= ctx->content_blk_hi[au]; bu++) {
            uint32_t b3[3];
            b3[p] = bp;
            b3[au] = bu;
            b3[av] = bv;
            const size_t b = (size_t)b3[0] + (size_t)nb[0] * ((size_t)b3[1] + (size_t)nb[1] * b3[2]);
            if (ctx->block_dist[b] != 0) continue;                 /* transparent */
            uint32_t lo[3], hi[3];
            lo[p] = hi[p] = k;
            const uint32_t bb[2] = {bu, bv};
            const int ax[2] = {au, av};
            for (int t = 0; t < 2; t++) {
                const int a = ax[t];
                lo[a] = bb[t] << QVR_BLOCK_LOG2;
                hi[a] = bb[t] == nb[a] - 1 ? S->n[a] - 1 : lo[a] + QVR__BLOCK - 1;
            }
            if (!qvr__box_reaches_band(S, lo, hi, 0)) continue;
            uint32_t v[3];
            v[p] = k;
            for (v[av] = lo[av]; v[av] <= hi[av]; v[av]++)
                for (v[au] = lo[au]; v[au] <= hi[au]; v[au]++) qvr__splat_voxel(S, v);
            S->visited += qvr__umul64(hi[au] - lo[au] + 1, hi[av] - lo[av] + 1);
        }
}

#if QVR_ENABLE_HSPLAT
/* ---- the pyramid ---- */

/* One node of level L >= 1 (its nominal cube of 2^L voxels per axis; voxels outside the volume
 * count as empty). */
typedef struct {
    uint32_t sigma;              /* mean extinction over the cube, UQ4.28, rounded up (so that a
                                    node with any extinction is not 0) */
    uint16_t c[3];               /* extinction-weighted mean colour, UQ1.15 */
    uint16_t rgba[4];            /* mean premultiplied TF RGBA, UQ0.16 */
    uint16_t pad;
    uint32_t var;                /* mean squared deviation of the voxels' RGBA from rgba, summed
                                    over the channels, UQ0.32 (saturating) */
} qvr__lod_node;

static uint32_t qvr__lod_dim(uint32_t n, uint32_t level) { return (n + (1u << level) - 1u) >> level; }

static uint32_t qvr__lod_levels_of(const qvr_volume *v)
{
    const uint32_t m = v->nx > v->ny ? (v->nx > v->nz ? v->nx : v->nz) : (v->ny > v->nz ? v->ny : v->nz);
    uint32_t L = 0;
    while ((1u << L) < m) L++;
    return L;
}

size_t qvr__lod_bytes(const qvr_volume *v)
{
    size_t nodes = 0;
    const uint32_t L = qvr__lod_levels_of(v);
    for (uint32_t l = 1; l <= L; l++)
        nodes += (size_t)qvr__lod_dim(v->nx, l) * qvr__lod_dim(v->ny, l) * qvr__lod_dim(v->nz, l);
    return nodes * sizeof(qvr__lod_node);
}

void qvr__lod_layout(qvr_context *ctx, void *mem)
{
    ctx->lod_nodes = mem;
    ctx->lod_levels = qvr__lod_levels_of(&ctx->vol);
    uint32_t first = 0;
    for (uint32_t l = 1; l <= ctx->lod_levels; l++) {
        ctx->lod_first[l] = first;
        first += qvr__lod_dim(ctx->vol.nx, l) * qvr__lod_dim(ctx->vol.ny, l) * qvr__lod_dim(ctx->vol.nz, l);
    }
}

static qvr__lod_node *qvr__lod_at(const qvr_context *ctx, uint32_t level, const uint32_t c[3])
{
    const uint32_t dx = qvr__lod_dim(ctx->vol.nx, level), dy = qvr__lod_dim(ctx->vol.ny, level);
    return (qvr__lod_node *)ctx->lod_nodes + ctx->lod_first[level] +
           ((size_t)c[0] + (size_t)dx * ((size_t)c[1] + (size_t)dy * c[2]));
}

/* What a node sums over its eight parts (voxels or child nodes). */
typedef struct {
    uint64_t sigma, sc[3];       /* sum of sigma (UQ4.28) and sigma*c */
    uint64_t m[4], m2[4];        /* sums of the parts' RGBA (UQ0.16) and of their squares (Q.32) */
    uint64_t var;                /* sum of the parts' own variances (Q.32) */
} qvr__lod_sum;

static void qvr__lod_finish(const qvr__lod_sum *s, qvr__lod_node *o)
{
    o->sigma = (uint32_t)((s->sigma + 7u) >> 3);
    for (int ch = 0; ch < 3; ch++) {
        uint64_t c = s->sigma ? qvr_muldiv_u64(s->sc[ch], 32768u, s->sigma) : 0;
        o->c[ch] = (uint16_t)(c > 32768u ? 32768u : c);
    }
    /* law of total variance over 8 equal parts: mean of the parts' variances plus the variance
     * of their means, (8 sum m^2 - (sum m)^2) / 64 */
    uint64_t var = s->var >> 3;
    for (int ch = 0; ch < 4; ch++) {
        o->rgba[ch] = (uint16_t)((s->m[ch] + 4u) >> 3);
        const uint64_t sq = qvr__umul64((uint32_t)s->m[ch], (uint32_t)s->m[ch]), e2 = s->m2[ch] << 3;
        var += (e2 > sq ? e2 - sq : 0) >> 6;
    }
    o->var = var > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)var;
    o->pad = 0;
}

void qvr__lod_build(qvr_context *ctx)
{
    const bool u8 = !QVR_ENABLE_U16 || ctx->vol.type == QVR_VOXEL_U8;
    const uint32_t n[3] = {ctx->vol.nx, ctx->vol.ny, ctx->vol.nz};
    for (uint32_t L = 1; L <= ctx->lod_levels; L++) {
        uint32_t d[3], c[3];
        for (int a = 0; a < 3; a++) d[a] = qvr__lod_dim(n[a], L);
        for (c[2] = 0; c[2] < d[2]; c[2]++)
            for (c[1] = 0; c[1] < d[1]; c[1]++)
                for (c[0] = 0; c[0] < d[0]; c[0]++) {
                    qvr__lod_sum s = {0, {0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, 0};
                    for (int q = 0; q < 8; q++) {
                        const uint32_t e[3] = {2 * c[0] + (q & 1u), 2 * c[1] + ((q >> 1) & 1u),
                                               2 * c[2] + ((q >> 2) & 1u)};
                        uint32_t sigma, col[3], rgba[4];
                        uint64_t var = 0;
                        if (L == 1) {
                            if (e[0] >= n[0] || e[1] >= n[1] || e[2] >= n[2]) continue;
                            const size_t idx = (size_t)e[0] + (size_t)n[0] * ((size_t)e[1] + (size_t)n[1] * e[2]);
                            const uint32_t v = qvr__voxel_value(ctx, idx, u8);
                            col[0] = col[1] = col[2] = 0;
                            sigma = qvr__classify(ctx, v, u8, col);
                            /* the TF's opacity there, UQ0.16, as the colour is read */
                            uint32_t r;
                            const uint16_t *at = ctx->tf_alpha + qvr__tf_pos(ctx, v, u8, &r);
                            const uint32_t a16 = (uint32_t)((int32_t)at[0] + ((((int32_t)at[u8 ? 0 : 1] - at[0]) * (int32_t)r) >> QVR__FRAC_BITS));
                            for (int ch = 0; ch < 3; ch++) rgba[ch] = (uint32_t)((qvr__umul64(col[ch], a16) + 16384u) >> 15);
                            rgba[3] = a16;
                        } else {
                            if (e[0] >= qvr__lod_dim(n[0], L - 1) || e[1] >= qvr__lod_dim(n[1], L - 1) ||
                                e[2] >= qvr__lod_dim(n[2], L - 1))
                                continue;
                            const qvr__lod_node *ch = qvr__lod_at(ctx, L - 1, e);
                            sigma = ch->sigma;
                            for (int t = 0; t < 3; t++) col[t] = ch->c[t];
                            for (int t = 0; t < 4; t++) rgba[t] = ch->rgba[t];
                            var = ch->var;
                        }
                        s.sigma += sigma;
                        for (int t = 0; t < 3; t++) s.sc[t] += qvr__umul64(sigma, col[t]) >> 15;
                        for (int t = 0; t < 4; t++) {
                            s.m[t] += rgba[t];
                            s.m2[t] += qvr__umul64(rgba[t], rgba[t]);
                        }
                        s.var += var;
                    }
                    qvr__lod_finish(&s, qvr__lod_at(ctx, L, c));
                }
    }
}

/* The walk of one slice k through the pyramid: node (level L >= 1, coordinates c). */
static void qvr__lod_visit(qvr__splatter *S, uint32_t L, const uint32_t c[3], uint32_t k)
{
    const qvr_context *ctx = S->ctx;
    const qvr__lod_node *node = qvr__lod_at(ctx, L, c);
    S->st->nodes_visited++;
    if (node->sigma == 0) return;
    const int p = S->p;
    /* drawn whole? (decided before the band test: at the slices other than its centre a whole
     * node costs only this) */
    /* the RMS error (8-bit LSB) times the node's depth 2^L, along which a ray accumulates it */
    bool whole = S->lod_err2 && qvr__umul64(node->var, 65025u) < S->lod_err2 >> (2 * L);
    const uint32_t idx2[3] = {(c[0] << (L + 1)) + (1u << L) - 1u, (c[1] << (L + 1)) + (1u << L) - 1u,
                              (c[2] << (L + 1)) + (1u << L) - 1u};
    if (!whole && S->lod_px) {
        int64_t X, Y, r, inv;
        if (qvr__project(S, idx2, &X, &Y, &r, &inv)) {
            int64_t ext = (S->rx > S->ry ? S->rx : S->ry) << (L + 1);  /* diameter, Q.16 */
            if (S->persp) ext = qvr_mul_shr_i64(ext, inv, 32);
            whole = ext < S->lod_px;
        }
    }
    if (whole) {
        uint32_t ck = (c[p] << L) + (1u << (L - 1)) - 1u;   /* the centre slice */
        if (ck > S->n[p] - 1) ck = S->n[p] - 1;
        if (ck == k) {
            const uint32_t col[3] = {node->c[0], node->c[1], node->c[2]};
            qvr__splat_at(S, idx2, L, node->sigma, col);
        }
        return;
    }
    uint32_t lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = c[a] << L;
        hi[a] = lo[a] + (1u << L) - 1u;
        if (hi[a] > S->n[a] - 1) hi[a] = S->n[a] - 1;
    }
    lo[p] = hi[p] = k;
    if (!qvr__box_reaches_band(S, lo, hi, L)) return;
    uint32_t e[3];
    e[p] = k >> (L - 1);
    const int au = S->au, av = S->av;
    for (uint32_t j = 0; j < 2; j++)
        for (uint32_t i = 0; i < 2; i++) {
            e[au] = 2 * c[au] + i;
            e[av] = 2 * c[av] + j;
            if (L == 1) {
                if (e[au] >= S->n[au] || e[av] >= S->n[av]) continue;
                S->visited++;
                qvr__splat_voxel(S, e);
            } else {
                if (e[au] >= qvr__lod_dim(S->n[au], L - 1) || e[av] >= qvr__lod_dim(S->n[av], L - 1)) continue;
                qvr__lod_visit(S, L - 1, e, k);
            }
        }
}
#endif

/* ---- sheets and bands ---- */

/* Composites the sheet into the band's image and clears it. */
static void qvr__sheet_composite(qvr__splatter *S)
{
    const uint32_t W = S->W, rows = S->y1 - S->y0;
    bool any = false;
    for (uint32_t row = 0; row < rows; row++) {
        uint16_t *s = S->span + 2 * row;
        if (s[0] >= s[1]) continue;
        any = true;
        qvr__sheet_px *sh = S->sheet + (size_t)row * W;
        qvr__image_px *im = S->img + (size_t)row * W;
        for (uint32_t x = s[0]; x < s[1]; x++) {
            qvr__sheet_px *o = &sh[x];
            const uint32_t tau = o->tau;
            if (tau == 0) continue;
            const uint32_t keep = qvr_exp_neg_uq26(tau), alpha = QVR_UQ31_ONE - keep;
            const uint32_t g = qvr_slab_gain_uq31(tau);
            uint32_t cp[3];
            for (int ch = 0; ch < 3; ch++) {
                const uint64_t v = (qvr__umul64(o->e[ch], g) >> 26);     /* UQ6.26 x UQ1.31 -> UQ1.31 */
                cp[ch] = v > alpha ? alpha : (uint32_t)v;
                o->e[ch] = 0;
            }
            o->tau = 0;
            qvr__image_px *p = &im[x];
            if (S->f2b) {
                const uint32_t T = p->t;
                for (int ch = 0; ch < 3; ch++) p->c[ch] += qvr__mul_uq31(T, cp[ch]);
                p->t = T - qvr__mul_uq31(T, alpha);
                if (T >= S->t_stop && p->t < S->t_stop) S->open--;
            } else {
                for (int ch = 0; ch < 3; ch++) p->c[ch] = cp[ch] + qvr__mul_uq31(p->c[ch], keep);
                p->t = alpha + qvr__mul_uq31(p->t, keep);
            }
        }
        s[0] = (uint16_t)W;
        s[1] = 0;
    }
    if (any) S->st->sheets++;
}

size_t qvr__splat_worker_bytes(const qvr_render_config *c)
{
    const size_t rows = c->splat_rows ? c->splat_rows : c->height;
    return rows * (size_t)c->width * QVR_SPLAT_PIXEL_BYTES + ((rows * 2u * sizeof(uint16_t) + 7u) & ~(size_t)7u);
}

/* One band: every slice in order, its footprints into the sheet, the sheet into the image. */
static void qvr__splat_band(qvr__splatter *S)
{
    const qvr_context *ctx = S->ctx;
    const uint32_t W = S->W, rows = S->y1 - S->y0;
    for (size_t i = 0; i < (size_t)rows * W; i++) {
        S->img[i].c[0] = S->img[i].c[1] = S->img[i].c[2] = 0;
        S->img[i].t = S->f2b ? QVR_UQ31_ONE : 0u;
        S->sheet[i].tau = S->sheet[i].e[0] = S->sheet[i].e[1] = S->sheet[i].e[2] = 0;
    }
    for (uint32_t r = 0; r < rows; r++) {
        S->span[2 * r] = (uint16_t)W;
        S->span[2 * r + 1] = 0;
    }
    S->st->bands++;
    /* the band's pixels that are not opaque yet (footprints reach past the ray caster's
     * projected box by their radius, so every pixel counts) */
    S->open = rows * W;
    const uint64_t slice_voxels = qvr__umul64(S->n[S->au], S->n[S->av]);
    uint64_t skipped = 0;
    bool stop = !ctx->content_any || S->n[0] < 2 || S->n[1] < 2 || S->n[2] < 2;
    const int p = S->p;
    const uint32_t k_lo = ctx->content_blk_lo[p] << QVR_BLOCK_LOG2;
    const uint32_t k_hi = ctx->content_blk_hi[p] == ctx->nblk[p] - 1 ? S->n[p] - 1
                          : (ctx->content_blk_hi[p] << QVR_BLOCK_LOG2) + QVR__BLOCK - 1;
    qvr__slice_order o;
    qvr__order_init(S, &o);
    for (int32_t k; (k = qvr__order_next(S, &o)) >= 0;) {
        if (stop || (uint32_t)k < k_lo || (uint32_t)k > k_hi) {
            skipped += slice_voxels;
            continue;
        }
        S->visited = 0;
#if QVR_ENABLE_HSPLAT
        if (ctx->cfg.method == QVR_METHOD_HSPLAT && ctx->lod_levels > 0) {
            const uint32_t root[3] = {0, 0, 0};
            qvr__lod_visit(S, ctx->lod_levels, root, (uint32_t)k);
        } else
#endif
            qvr__slice_flat(S, (uint32_t)k);
        skipped += slice_voxels - S->visited;
        qvr__sheet_composite(S);
        if (S->f2b && S->t_stop && S->open == 0) stop = true;   /* every pixel is opaque */
    }
    S->st->voxels_skipped += skipped;
}

qvr_status qvr__splat_rows(const qvr_context *ctx, const qvr_frame *fr, uint32_t row0, uint32_t row1,
                           void *mem, qvr_stats *st, qvr__row_fn row_fn, void *job)
{
    qvr__splatter S;
    qvr_status s = qvr__splat_setup(&S, ctx, fr);
    if (s != QVR_OK) return s;
    S.st = st;
    const uint32_t band = ctx->cfg.splat_rows ? ctx->cfg.splat_rows : row1 - row0;
    uint8_t *m = (uint8_t *)mem;
    S.img = (qvr__image_px *)(void *)m;
    S.sheet = (qvr__sheet_px *)(void *)(m + (size_t)band * S.W * sizeof(qvr__image_px));
    S.span = (uint16_t *)(void *)(m + (size_t)band * S.W * QVR_SPLAT_PIXEL_BYTES);
    for (uint32_t y0 = row0; y0 < row1; y0 += band) {
        S.y0 = y0;
        S.y1 = y0 + band < row1 ? y0 + band : row1;
        S.band_all = S.y0 == 0 && S.y1 == ctx->cfg.height;
        qvr__splat_band(&S);
        for (uint32_t py = S.y0; py < S.y1; py++) {
            const qvr__image_px *im = S.img + (size_t)(py - S.y0) * S.W;
            if (S.f2b) {
                for (uint32_t x = 0; x < S.W; x++)
                    if (im[x].t < S.t_stop) st->rays_terminated_early++;
            } else {
                /* back to front the accumulator holds A: hand out T = 1 - A */
                qvr__image_px *w = S.img + (size_t)(py - S.y0) * S.W;
                for (uint32_t x = 0; x < S.W; x++) w[x].t = QVR_UQ31_ONE - w[x].t;
            }
            s = row_fn(job, py, (const uint32_t *)(const void *)im, 4u);
            if (s != QVR_OK) return s;
        }
    }
    return QVR_OK;
}
#endif /* QVR_ENABLE_SPLAT */
