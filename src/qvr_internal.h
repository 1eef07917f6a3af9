/*
 * qvr_internal.h - what the core's source files share and nothing outside needs.
 */
#ifndef QVR_INTERNAL_H
#define QVR_INTERNAL_H

#include "qvr.h"
#include "qvr_dda.h"
#include "qvr_fixed.h"

/* Keeps rarely-run set-up code (per leap, per ray) out of the sample loops it is called from. */
#if defined(__GNUC__)
#define QVR__NOINLINE __attribute__((noinline))
#else
#define QVR__NOINLINE
#endif

/* Forces the per-sample helpers into the loops, so that each loop is specialised (voxel type,
 * model) by constant arguments. */
#if defined(__GNUC__)
#define QVR__INLINE static inline __attribute__((always_inline))
#else
#define QVR__INLINE static inline
#endif

/* Voxel k of a u8 or u16 volume (u8 a constant at every call in the sample loops: one copy per
 * type). */
QVR__INLINE int32_t qvr__voxel_at(const void *voxels, size_t k, bool u8)
{
    return u8 ? ((const uint8_t *)voxels)[k] : ((const uint16_t *)voxels)[k];
}

#define QVR__MAGIC 0x51565231u  /* "QVR1" */
#define QVR__FRAC_BITS 11       /* trilinear fractions and interpolated values: Q.11 */
#define QVR__FRAC_ONE (1 << QVR__FRAC_BITS)            /* 1.0 in Q.11 */
#define QVR__FRAC_MASK (QVR__FRAC_ONE - 1)             /* fraction bits of a Q.11 value */

/* The eight voxels of the cell whose first voxel is at index i (strides dy, dz), in the order
 * v000, v100, v010, v110, v001, v101, v011, v111 (x fastest): two rows of two planes. */
QVR__INLINE void qvr__cell_voxels(const void *voxels, size_t i, size_t dy, size_t dz, bool u8, int32_t v[8])
{
    const size_t q = i + dz;
    v[0] = qvr__voxel_at(voxels, i, u8);
    v[1] = qvr__voxel_at(voxels, i + 1, u8);
    v[2] = qvr__voxel_at(voxels, i + dy, u8);
    v[3] = qvr__voxel_at(voxels, i + dy + 1, u8);
    v[4] = qvr__voxel_at(voxels, q, u8);
    v[5] = qvr__voxel_at(voxels, q + 1, u8);
    v[6] = qvr__voxel_at(voxels, q + dy, u8);
    v[7] = qvr__voxel_at(voxels, q + dy + 1, u8);
}

/* a + (b - a) f / 2048 (floor), f UQ0.11, for Q.11 values of u8 data (the product fits int32)
 * or of u16 data (an exact 64-bit product). */
QVR__INLINE int32_t qvr__lerp11(int32_t a, int32_t b, int32_t f, bool u8)
{
    return a + (u8 ? ((b - a) * f) >> QVR__FRAC_BITS : (int32_t)(qvr__smul64(b - a, f) >> QVR__FRAC_BITS));
}

/* Trilinear value (Q.11) of a cell's eight voxels v (qvr__cell_voxels' order) at fractions
 * fx, fy, fz (UQ0.11, 0..2048): along x, then y, then z, each lerp floored. u8 is a constant at
 * every call, so each caller gets one specialised copy. Exact for u8; for u16 the x products fit
 * int32 (at most 65535 * 2048) and the others are 64-bit. Worst error against the exact
 * trilinear value: 3 floors, under 3 LSB of Q.11. */
QVR__INLINE int32_t qvr__trilinear8(const int32_t v[8], int32_t fx, int32_t fy, int32_t fz, bool u8)
{
    const int32_t a00 = (v[0] << QVR__FRAC_BITS) + (v[1] - v[0]) * fx;
    const int32_t a10 = (v[2] << QVR__FRAC_BITS) + (v[3] - v[2]) * fx;
    const int32_t a01 = (v[4] << QVR__FRAC_BITS) + (v[5] - v[4]) * fx;
    const int32_t a11 = (v[6] << QVR__FRAC_BITS) + (v[7] - v[6]) * fx;
    const int32_t b0 = qvr__lerp11(a00, a10, fy, u8), b1 = qvr__lerp11(a01, a11, fy, u8);
    return qvr__lerp11(b0, b1, fz, u8);
}
#define QVR__BLOCK (1u << QVR_BLOCK_LOG2)
#define QVR__DIST_MAX 255u      /* block distance map: "no light within 254 blocks" */

/* The samples of a ray in walk order: sample j at base + j*inc (Q16.32). What parallel rays
 * share (the step and its divisors) is made once per frame. */
typedef struct {
    int64_t base[3];           /* Q16.32 position of walk sample 0 */
    int64_t inc[3];            /* Q16.32 per sample, negative when walking backwards */
    qvr__divisor D[3];         /* |inc| with its reciprocal; m = 0 when inc = 0 */
    uint64_t q8[3], r8[3];     /* one block's length 2^(32+QVR_BLOCK_LOG2) = q8*|inc| + r8 */
} qvr__samples;

/* Sets inc, D, q8 and r8 of S for the step inc (three 64-bit divisions). */
void qvr__samples_set_step(qvr__samples *S, const int64_t inc[3]);

/* What every orthographic ray of a frame shares for the uniform walk. */
typedef struct {
    qvr__samples S;            /* step, divisors (base unused) */
    qvr__divisor h;            /* the step h in index-space length, Q16.32 */
    int64_t half[3];           /* (h/2) * dir: from the entry point to the first midpoint, Q16.32 */
} qvr__ray_steps;

#if QVR_ENABLE_SHADE
/* What shading and scattering share over a frame (qvr__shade_frame_setup). Unit vectors Q2.30,
 * world space; coefficients UQ2.30 (1.0 = 2^30). */
typedef struct {
    bool shade;                /* Blinn-Phong (cfg.shade): the gradient is needed */
    bool scatter;              /* light-attenuation grid (cfg.scatter) */
    uint32_t lights;           /* 1..QVR_MAX_LIGHTS */
    int32_t L[QVR_MAX_LIGHTS][3]; /* towards each light */
    bool view_fixed;           /* orthographic: V and H are the frame's */
    int32_t V[3];              /* towards the eye (orthographic) */
    int32_t H[QVR_MAX_LIGHTS][3]; /* half vectors (orthographic) */
    uint32_t ka_q30, kd_q30, ks_q30;
    int32_t shininess_q16;
    uint32_t unscattered_q30;  /* 1 - albedo (scattering), UQ2.30 */
    uint32_t albedo_q30;       /* albedo (scattering), UQ2.30 */
    int32_t ratio_q16[3];      /* s_a / s_min, Q16.16: index-space direction to world */
} qvr__shade_frame;

/* One ray's view and half vectors (perspective: per ray; orthographic: the frame's). */
typedef struct {
    const qvr__shade_frame *f;
    int32_t V[3];
    int32_t H[QVR_MAX_LIGHTS][3];
} qvr__shade_ray;
#endif

/* Per-frame camera geometry in index space. IX = Q40.24 (int64) index units; "Q.32" likewise. */
typedef struct {
    bool perspective;
    int64_t center[3];      /* IX: (n-1)/2, the domain's centre */
    int64_t nmax[3];        /* IX: n-1, the domain's far faces */
    int64_t origin0[3];     /* IX: orthographic origin of a = b = 0 / perspective eye */
    int64_t origin_a[3];    /* Q.32 per unit of a = 2px+1-W (orthographic) */
    int64_t origin_b[3];    /* Q.32 per unit of b = H-2py-1 (orthographic) */
    int64_t dir0[3];        /* Q.32: index-space image of the forward vector */
    int64_t dir_a[3];       /* Q.32 per unit of a (perspective) */
    int64_t dir_b[3];       /* Q.32 per unit of b (perspective) */
    int64_t tan_per_row_q32; /* perspective: tan(fov/2)/H, Q31.32 */
    bool dir_cached;        /* orthographic: every ray has the direction below */
    int32_t cached_dir[3];
    qvr__len cached_k;
    int64_t cached_h_q32;
    qvr__ray_steps steps;   /* orthographic: the uniform walk's shared stepping */
    qvr__divisor dir_div[3]; /* orthographic: |cached_dir| per axis, for the clipping */
    int64_t g_min_q20;      /* index units per R along the finest axis (R / smallest spacing) */
    uint32_t step_q16;      /* uniform step in smallest spacings */
    uint32_t unit_q16;      /* unit distance in smallest spacings */
    int32_t px0, px1, py0, py1; /* pixels inside the projected bounding box (inclusive) */
    /* what object-order methods (splatting) project with */
    int32_t right[3], up[3], fwd[3]; /* world camera basis, Q2.30 */
    int64_t G_q20[3];       /* index units per R along each axis, Q.20 */
    int32_t view_height_q16; /* orthographic view height in R, Q16.16 */
    int64_t dist_q16;       /* eye distance from the target in R, Q16.16 */
    int32_t tan_sin_q30, tan_cos_q30; /* sin and cos of half the field of view (perspective) */
    qvr__len fwd_k;         /* unit distances per index-space length along the forward vector */
#if QVR_ENABLE_SHADE
    bool shading;           /* shade or scatter: rays carry &shade */
    qvr__shade_frame shade;
#endif
} qvr_frame;

/* One ray, clipped to the domain, ready for the DDA. */
typedef struct {
    int32_t p_in[3];        /* Q16.16 entry point (index space) */
    int32_t dir[3];         /* Q2.30 unit direction (index space) */
    int32_t t_len;          /* Q16.16 index-space length inside the domain */
    qvr__len k;             /* unit distances per index-space length */
    int64_t h_q32;          /* Q16.32 uniform step in index-space length */
    const qvr__ray_steps *shared; /* the frame's shared stepping (orthographic), or NULL */
#if QVR_ENABLE_SHADE
    const qvr__shade_frame *shade; /* shading and scattering of this ray, or NULL (shadow rays) */
#endif
#if QVR_ENABLE_SABELLA_MAP
    int64_t two_r_q20;      /* 2R in smallest spacings, Q.20 (D and C as fractions of 2R) */
#endif
} qvr_ray;

#if QVR_ENABLE_CELL
/* The four integrals (sigma and c*sigma, UQ36.28) at one table position u (Q.11), remembered
 * so that a segment starting where the previous one ended does not evaluate them again (a
 * memo: the values are the same either way). */
typedef struct {
    uint32_t u;
    bool valid;
    uint64_t v[4];
} qvr__integrals;
#endif

/* What a ray gives: premultiplied colour and transmittance, UQ1.31, and two flags for the
 * refinement's silhouette test. */
#define QVR__RAY_HIT 1u         /* the ray sampled the content box (or, MIP, found a value) */
#define QVR__RAY_EARLY 2u       /* the ray stopped early (opacity reached ert) */
typedef struct {
    uint32_t c[3];
    uint32_t T;
    uint32_t flags;
} qvr_ray_result;

#if QVR_ENABLE_SABELLA_MAP
/* Sabella's quantities of one ray as its walk accumulates them (qvr_raycast.c); finished into a
 * qvr_sabella_q by qvr__sabella_record (qvr_sabella.c). Densities are rho16 = rho F (F =
 * QVR__RHO16_U8 or QVR__RHO16_U16, see qvr__rho16); weights W count the length a sample or
 * segment stands for, in h/256 (uniform scheme and pre-integration: a full step is 256) or in
 * 2^-16 index-space lengths (cell scheme). Every sum is an integer sum, so it does not depend on
 * the order the walk visits the samples in. */
typedef struct {
    int32_t peak_f;            /* M: the largest value, Q.11 (-1 = none yet) */
    int32_t peak_t;            /* D: its t from the ray's entry, Q16.14 index-space length */
    uint64_t mass2;            /* 2 sum rho16 W: <= 2^17 * (sum W <= 2^31) = 2^48 */
    uint64_t mom6_lo, mom6_hi; /* 6 sum t rho16 W (t Q16.14), 128 bits: each term < 2^63 */
} qvr__quant;
#define QVR__RHO16_U8 65280u   /* rho16 of rho = 1, u8: the value in UQ8.8 */
#define QVR__RHO16_U16 65535u  /* rho16 of rho = 1, u16: the value itself */
#define QVR__Q_STEP_W 256u     /* weight of one full uniform step */
#endif

/* Zeroes every counter of a qvr_stats (field by field: no memset in a freestanding core). */
static inline void qvr__stats_zero(qvr_stats *st)
{
    st->rays_cast = st->pixels_skipped = st->rays_terminated_early = st->pixels_interpolated = 0;
    st->samples = st->cells_visited = st->blocks_leapt = 0;
#if QVR_ENABLE_SPLAT
    st->splats = st->splat_pixels = st->nodes_visited = st->voxels_skipped = 0;
    st->sheets = st->bands = 0;
#endif
#if QVR_ENABLE_SHADE
    st->gradients = st->shadow_samples = 0;
#endif
#if QVR_ENABLE_VBUFFER
    st->pixel_tests = 0;
    st->fallback_rays = 0;
#endif
}

/* qvr_context.c */
qvr_status qvr__config_check(const qvr_render_config *c);
/* Bytes of one worker's memory (without alignment slack). */
size_t qvr__worker_bytes(const qvr_render_config *c);

/* qvr_blocks.c */
void qvr__blocks_build(const qvr_context *ctx, uint16_t *minmax);
void qvr__blocks_classify(qvr_context *ctx);
/* Whether the TF's extinction (for Sabella's quantities: also its density) is zero over the
 * voxel values [vmin, vmax] (after qvr_set_tf): the table is linear between entries, so it is
 * iff the entries from floor(vmin) to ceil(vmax) (table positions) are all zero, one look-up
 * in the prefix counts of nonzero entries each. Every trilinear value inside a cell or block
 * lies within its voxels' [min, max], so such a cell or block adds exactly nothing. The
 * positions are clamped to the table (a volume's own min-max table that does not match its
 * voxels can give a wrong image but never index outside it). */
static inline bool qvr__range_transparent(const qvr_context *ctx, uint32_t vmin, uint32_t vmax)
{
    const uint32_t entries = (1u << ctx->tf_log2) + 1u, sh = ctx->value_shift;
    uint32_t lo = vmin >> sh, hi = (vmax + (1u << sh) - 1u) >> sh;
    if (hi > entries - 1) hi = entries - 1;
    if (lo > hi) lo = hi;
    return ctx->nonzero_prefix[hi + 1] == ctx->nonzero_prefix[lo];
}

/* qvr_camera.c */
qvr_status qvr__frame_setup(const qvr_context *ctx, const qvr_camera *cam, qvr_frame *fr);
bool qvr__ray_setup(const qvr_frame *fr, uint32_t px, uint32_t py, uint32_t w, uint32_t h,
                    qvr_ray *ray);

#if !QVR_ENABLE_SABELLA_MAP
#define QVR__SABELLA_MAPPED(cfg) false
#endif

/* qvr_raycast.c */
#if QVR_ENABLE_VBUFFER
/* A V-buffer pixel's accumulator: premultiplied colour and, front to back, the transmittance T
 * (back to front: the opacity A until the band is finished), UQ1.31. */
typedef struct {
    uint32_t c[3];
    uint32_t T;
} qvr__pixel_acc;
/* The cell scheme's segment [t0, t1] (Q16.16, t1 > t0) of the ray from p (Q16.16) along dir
 * (Q2.30), k its unit distances per index length, inside cell (its eight voxels v, in
 * qvr__cell_voxels' order), composited into px exactly as the ray caster's cell walk composites
 * it; front to back, true once T < t_stop (UQ1.31; 0 = never). integrals: a memo of the integral
 * tables (any state). */
bool qvr__vbuffer_segment(const qvr_context *ctx, const int32_t v[8], const int32_t cell[3], const int32_t p[3],
                          const int32_t dir[3], int32_t t0, int32_t t1, qvr__len k, qvr__integrals *integrals,
                          qvr__pixel_acc *px, uint32_t t_stop, bool f2b);
/* qvr_vbuffer.c: bytes of a worker's band memory (without alignment slack). */
size_t qvr__vbuffer_worker_bytes(const qvr_render_config *c);
#endif
void qvr__cast(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, qvr_stats *st);
#if QVR_ENABLE_SABELLA_MAP
/* qvr__cast that also gives the ray's Sabella record (quantity mode: qvr__sabella_quantities). */
void qvr__cast_quantities(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, qvr_sabella_q *q,
                          qvr_stats *st);
/* qvr_sabella.c */
/* Whether cfg asks for Sabella's quantities (a map, or the SABELLA_Q format). */
static inline bool qvr__sabella_quantities(const qvr_render_config *cfg)
{
    return cfg->method == QVR_METHOD_SABELLA &&
           (cfg->sabella_map != QVR_SABELLA_MAP_NONE || cfg->format == QVR_PIXEL_SABELLA_Q);
}
/* A configuration whose Sabella output is the mapping (not the plain grey). */
#define QVR__SABELLA_MAPPED(cfg) ((cfg)->sabella_map != QVR_SABELLA_MAP_NONE)
/* Checks the quantity and mapping fields of a configuration (qvr__config_check). */
qvr_status qvr__sabella_config_check(const qvr_render_config *cfg);
/* Finishes a ray's accumulated quantities q into its record: k the ray's unit distances per
 * index-space length, ds_step the unit distances of a full uniform step (uniform weights) or
 * NULL (cell weights), two_r_q20 = 2R in smallest spacings (Q.20), T the ray's transmittance
 * (UQ1.31), stopped: early termination ended I. */
void qvr__sabella_record(const qvr_context *ctx, const qvr__quant *q, qvr__len k, const qvr__len *ds_step,
                         int64_t two_r_q20, uint32_t T, bool stopped, qvr_sabella_q *out);
/* One channel of a mapping, prepared once per frame (qvr__sabella_prepare): the input range and
 * the curve's segments with their reciprocals, so that a pixel costs multiplications only.
 * Positions and curve values UQ1.31 (2^31 = 1). */
typedef struct {
    uint64_t lo32, span32;     /* input range in the input's UQ.32 units: [lo, lo + span) */
    uint64_t recip;            /* floor(2^62 / span32) */
    int64_t out_lo, out_span;  /* Q16.16 */
    uint32_t points;           /* curve points (0: identity) */
    uint32_t x[QVR_SABELLA_CURVE_POINTS], y[QVR_SABELLA_CURVE_POINTS]; /* UQ1.31 */
    uint64_t rdx[QVR_SABELLA_CURVE_POINTS]; /* floor(2^62 / (x[i+1] - x[i])) */
} qvr__sabella_channel_prep;
typedef struct {
    qvr_sabella_map map;       /* MDI or MCI */
    qvr__sabella_channel_prep ch[3]; /* hue, saturation, value */
    qvr__divisor sixty;        /* degrees per hue sector */
} qvr__sabella_prep;
/* Prepares a checked mapping m (NULL = the defaults) for map. */
void qvr__sabella_prepare(const qvr_sabella_mapping *m, qvr_sabella_map map, qvr__sabella_prep *p);
/* One pixel of a mapped record (qvr.h's mapping): colour c = HSV -> RGB (UQ1.31) and value V
 * (UQ1.31), for the pixel x = c + bg (1 - V). */
void qvr__sabella_pixel(const qvr__sabella_prep *p, const qvr_sabella_q *q, uint32_t c[3], uint32_t *V);
#endif
#if QVR_ENABLE_SABELLA_MAP
/* qvr_render.c: one pixel of premultiplied colour c and transmittance T (UQ1.31) in cfg's format
 * (not QVR_PIXEL_SABELLA_Q) at dst, with the background bg31 (UQ1.31, qvr__background31) and
 * the dither phase of pixel (px, py). */
void qvr__pixel_out(const qvr_render_config *cfg, const uint32_t bg31[3], const uint32_t c[3], uint32_t T,
                    uint32_t px, uint32_t py, uint8_t *dst);
void qvr__background31(const qvr_render_config *cfg, uint32_t bg31[3]);
#endif
/* Unit distances per full uniform step, cfg.step / cfg.unit_distance, in UQ32.32. */
uint64_t qvr__uniform_ds_q32(const qvr_render_config *cfg);

#if QVR_ENABLE_SPLAT || QVR_ENABLE_VBUFFER
/* One finished image row of an object-order band (splatting, the V-buffer): per pixel
 * premultiplied colour c[3] and transmittance T, UQ1.31, in the first 4 words of each pixel,
 * pixels stride words apart. Returns QVR_OK or the sink's abort. */
typedef qvr_status (*qvr__row_fn)(void *job, uint32_t py, const uint32_t *rgbt, uint32_t stride);
#endif
#if QVR_ENABLE_VBUFFER
/* qvr_vbuffer.c: renders rows [row0, row1) in bands of cfg.vbuffer_rows, handing each finished
 * row to row_fn. */
qvr_status qvr__vbuffer_rows(const qvr_context *ctx, const qvr_frame *fr, uint32_t row0, uint32_t row1,
                             void *mem, qvr_stats *st, qvr__row_fn row_fn, void *job);
#endif

/* qvr_splat.c */
#if QVR_ENABLE_SPLAT
/* Bytes of a worker's band memory (without alignment slack). */
size_t qvr__splat_worker_bytes(const qvr_render_config *c);
/* Renders rows [row0, row1) in bands, handing each finished row to row_fn. */
qvr_status qvr__splat_rows(const qvr_context *ctx, const qvr_frame *fr, uint32_t row0, uint32_t row1,
                           void *mem, qvr_stats *st, qvr__row_fn row_fn, void *job);
#endif
#if QVR_ENABLE_HSPLAT
/* Bytes of the pyramid for a volume (0 when it has no level above the voxels). */
size_t qvr__lod_bytes(const qvr_volume *vol);
/* Lays out the pyramid's levels at mem (qvr_init). */
void qvr__lod_layout(qvr_context *ctx, void *mem);
/* Builds the pyramid from the TF tables (qvr_set_tf). */
void qvr__lod_build(qvr_context *ctx);
#endif

/* qvr_tf.c */
uint32_t qvr__tf_entries(const qvr_volume *vol);

#if QVR_ENABLE_SHADE
/* qvr_shade.c */
/* Bytes of the precomputed normals (QVR_NORMAL_BYTES per voxel) and of the light grid. */
size_t qvr__normals_bytes(const qvr_volume *vol, const qvr_render_config *cfg);
size_t qvr__light_grid_bytes(const qvr_volume *vol, const qvr_render_config *cfg);
/* qvr_init: the per-axis gradient weights, the light grid's layout and, with precomputed
 * normals, the normals themselves (into ctx->normals). */
void qvr__shade_init(qvr_context *ctx, void *normals_mem, void *light_mem);
/* The world gradient at an index-space position (Q16.32, clamped to the grid like the value),
 * in UQ24.8-scaled signed value units per smallest spacing (qvr.h's conventions). */
void qvr__gradient_at(const qvr_context *ctx, const int64_t pos_q32[3], int32_t g_q8[3]);
/* The frame's lights and coefficients (fr->right, up, fwd must be set). */
void qvr__shade_frame_setup(const qvr_context *ctx, qvr_frame *fr);
/* A ray's view and half vectors: V = -(world direction of the index-space ray direction). */
void qvr__shade_ray_setup(const qvr__shade_frame *f, const int32_t dir_q30[3], qvr__shade_ray *r);
/* The light-attenuation factors T_l (UQ1.31) at an index-space position (Q16.32), from the grid. */
void qvr__light_at(const qvr_context *ctx, const int64_t pos_q32[3], uint32_t T_l[QVR_MAX_LIGHTS]);
/* Shades the TF colour c_in (UQ1.15 per channel) into c_out (UQ1.15, clamped to 1) with the
 * world gradient g (UQ24.8-scaled; ignored without shading) and the light factors T_l (UQ1.31;
 * ignored without scattering): qvr.h's colour formulas. */
void qvr__shade_color(const qvr__shade_ray *r, const int32_t g_q8[3], const uint32_t T_l[QVR_MAX_LIGHTS],
                      const uint32_t c_in[3], uint32_t c_out[3]);
#endif
#if QVR_ENABLE_TF2D
/* qvr_tf.c: bytes of the 2D TF tables (opacity per step, extinction, colour per node). */
size_t qvr__tf2d_bytes(const qvr_render_config *cfg);
#endif
#if QVR_ENABLE_SHADE
/* qvr_camera.c: the shadow rays towards a world direction L (Q2.30): their shared direction,
 * scale and stepping in proto and steps; false for a degenerate direction. */
bool qvr__shadow_setup(const qvr_frame *fr, const int32_t L_q30[3], qvr_ray *proto, qvr__ray_steps *steps);
/* The shadow ray from the index-space point p (Q16.16, inside the domain) along proto's
 * direction to where it leaves the domain; false when it has no length. */
bool qvr__shadow_ray(const qvr_frame *fr, const qvr_ray *proto, const int32_t p_q16[3], qvr_ray *ray);
#endif

#endif
