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

#define QVR__MAGIC 0x51565231u  /* "QVR1" */
#define QVR__BLOCK (1u << QVR_BLOCK_LOG2)
#define QVR__FRAC_BITS 11       /* trilinear fractions and interpolated values: Q.11 */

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
    uint32_t cached_k_q16;
    int64_t cached_h_q32;
    int64_t g_min_q20;      /* index units per R along the finest axis (R / smallest spacing) */
    uint32_t step_q16;      /* uniform step in smallest spacings */
    uint32_t unit_q16;      /* unit distance in smallest spacings */
    int32_t px0, px1, py0, py1; /* pixels inside the projected bounding box (inclusive) */
} qvr_frame;

/* One ray, clipped to the domain, ready for the DDA. */
typedef struct {
    int32_t p_in[3];        /* Q16.16 entry point (index space) */
    int32_t dir[3];         /* Q2.30 unit direction (index space) */
    int32_t t_len;          /* Q16.16 index-space length inside the domain */
    uint32_t k_q16;         /* UQ16.16 unit distances per index-space length (saturating) */
    int64_t h_q32;          /* Q16.32 uniform step in index-space length */
} qvr_ray;

/* What a ray gives: premultiplied colour and transmittance, UQ1.31. */
typedef struct {
    uint32_t c[3];
    uint32_t T;
} qvr_ray_result;

/* qvr_blocks.c */
void qvr__blocks_build(qvr_context *ctx);
void qvr__blocks_classify(qvr_context *ctx);

/* qvr_camera.c */
qvr_status qvr__frame_setup(const qvr_context *ctx, const qvr_camera *cam, qvr_frame *fr);
bool qvr__ray_setup(const qvr_frame *fr, uint32_t px, uint32_t py, uint32_t w, uint32_t h,
                    qvr_ray *ray);

/* qvr_raycast.c */
void qvr__cast(const qvr_context *ctx, const qvr_ray *ray, qvr_ray_result *out, qvr_stats *st);
/* Unit distances per full uniform step (cfg.step / cfg.unit_distance), UQ16.16. */
uint32_t qvr__uniform_ds(const qvr_render_config *cfg);

/* qvr_tf.c */
uint32_t qvr__tf_entries(const qvr_volume *vol);

#endif
