/*
 * stress.h - the randomized numerical-stability campaign (issue 6): shared declarations.
 *
 * A scene is a pure function of its 64-bit seed (gen.c). Every scene is rendered by the core in
 * several configurations and by the double-precision reference (host-sim/ref/reference.c), and the
 * invariants of checks.c are asserted; a violation prints the seed and the scene.
 */
#ifndef QVR_STRESS_H
#define QVR_STRESS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "qvr.h"

/* What the generator chose, kept for printing and for the bounds. */
typedef enum {
    TF_RANDOM = 0, TF_ZERO, TF_ONE, TF_SPIKE, TF_NEAR_ONE, TF_STEEP, TF_EXTREME_COLOUR,
    TF_FINE_U16, TF_CONSTANT, TF_KIND_COUNT
} stress_tf_kind;

typedef enum {
    VOX_RANDOM = 0, VOX_CONSTANT, VOX_SMOOTH, VOX_RAMP, VOX_CHECKER, VOX_SPARSE, VOX_BLOCK,
    VOX_EXTREMES, VOX_KIND_COUNT
} stress_vox_kind;

typedef enum {
    CAM_RANDOM = 0, CAM_AXIS, CAM_GRAZING, CAM_INSIDE, CAM_FAR, CAM_CORNER, CAM_POLE,
    CAM_KIND_COUNT
} stress_cam_kind;

typedef struct {
    uint64_t seed;
    qvr_volume vol;
    void *voxels;                          /* malloc'd; vol.voxels */
    qvr_tf_point tf[QVR_MAX_TF_POINTS];
    size_t tf_n;
    qvr_camera cam;
    qvr_render_config cfg;
    stress_tf_kind tf_kind;
    stress_vox_kind vox_kind;
    stress_cam_kind cam_kind;
    bool constant_box;                     /* constant field, constant TF: closed form known */
    qvr_status expect_status;              /* QVR_OK, or the refusal the scene is made to test */
    int family;                            /* 0 campaign, 1 constant box, 2 leap (for replay) */
} stress_scene;

/* gen.c */
void stress_generate(stress_scene *s, uint64_t seed);
void stress_scene_free(stress_scene *s);
void stress_scene_print(const stress_scene *s, FILE *f);
const char *stress_tf_kind_name(stress_tf_kind k);
const char *stress_vox_kind_name(stress_vox_kind k);
const char *stress_cam_kind_name(stress_cam_kind k);
uint32_t stress_voxel(const qvr_volume *v, uint32_t i, uint32_t j, uint32_t k);

/* render.c: the core through its public API, into a tightly packed image. The sink asserts the
 * strip protocol (order, coverage, stride) and counts violations into *protocol_errors. */
typedef struct {
    qvr_status status;
    qvr_stats stats;
    int protocol_errors;
    char protocol_msg[160];
} stress_core_result;

extern unsigned char stress_poison;   /* fill byte of the core's working memory */
stress_core_result stress_render_core(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                                      const qvr_camera *cam, const qvr_render_config *cfg,
                                      void *out);

/* geom.c: the camera model of qvr.h in double precision, per pixel. */
typedef struct {
    double o[3], d[3];      /* index-space origin and unit direction */
    double t0, t1;          /* clipped chord in index-space length (t1 < t0: miss) */
    double len_ud;          /* chord length in unit distances (0 on a miss) */
    double cells;           /* cells crossed, approx. sum |delta index| over the chord */
    double dlen_ud;         /* chord-length sensitivity to the core's position error, unit dist. */
    double ud_per_index;    /* unit distances per index unit along this ray */
} stress_ray;

void stress_pixel_ray(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                      uint32_t px, uint32_t py, stress_ray *ray);
double stress_radius(const qvr_volume *vol);
double stress_unit_world(const qvr_volume *vol, const qvr_render_config *cfg);

/* bounds.c: scene-level quantities the per-pixel tolerance is built from (see README.md). */
typedef struct {
    double sigma_max;       /* largest extinction per unit distance the TF gives on the data */
    double grad_ud;         /* bound of |df/ds|, value units per unit distance */
    double lin_dev;         /* cell scheme: bound of |f - linear interpolant| within a cell */
    double cell_range;      /* largest value range (max - min of the 8 corners) of a cell */
    double om_col_cell;     /* omega_c(cell_range): the cell scheme's mean colour per segment */
    double vmin, vmax;      /* range of the data */
    /* the value grid for the moduli of continuity: omega(d) = max |q(f1) - q(f2)|, |f1-f2| <= d */
    int n_grid;
    double *grid_f;
    double *sig;            /* exact extinction (EA: -ln(1-alpha); Sabella: tau rho^gamma) */
    double *col[3];         /* exact TF colour (EA), colour*alpha (MIP) */
    double *alp;            /* exact TF alpha (MIP) */
    double table_sigma_err; /* the core's TF table (knots + linear) vs the exact TF, on the data */
    double table_col_err;
    double table_alp_err;
    double df_disc;         /* value error of the scheme's samples (README: disc) */
    double om_sig_disc, om_col_disc, om_alp_disc; /* the moduli at df_disc */
    double ds_rel_err;      /* uniform: relative error of the per-sample length ds (qvr__len) */
    double knot_sigma_step; /* largest sigma difference between neighbouring table knots */
    double alpha_lerp_err;  /* uniform: per unit length, the per-step opacity table's lerp error */
} stress_bounds;

void stress_bounds_init(stress_bounds *b, const stress_scene *s);
void stress_bounds_free(stress_bounds *b);
double stress_omega(const stress_bounds *b, const double *q, double d);
double stress_tf_channel(const stress_scene *s, double f, int ch);
double stress_sigma_at(const stress_scene *s, double f);

/* Tolerance of one pixel against the reference, in [0,1] output units; parts >= 1 mean the
 * bound says nothing for this pixel. arith_a / arith_c: the core's rounding alone (alpha,
 * colour), used also for the self-consistency checks (orders, leaping, ert). */
typedef struct {
    double arith_a, arith_c, disc, table, geom, total_a, total_c;
} stress_tol;
stress_tol stress_pixel_tolerance(const stress_scene *s, const stress_bounds *b,
                                  const stress_ray *ray);

/* checks.c */
typedef struct {
    long scenes, pixels, ref_checked_pixels, ref_vacuous_pixels, violations, known, leap_scenes;
    long vbuffer_scenes;           /* scenes also rendered by the V-buffer and compared */
    long by_invariant[32];
    double max_err_over_tol;   /* largest error/tolerance ratio seen (<= 1 passes) */
    long checked_by_tf[TF_KIND_COUNT], vacuous_by_tf[TF_KIND_COUNT]; /* reference coverage */
    long tight_by_tf[TF_KIND_COUNT];   /* compared with an alpha tolerance below 1 LSB8 */
    uint64_t image_hash;       /* FNV-1a over all core images, for the determinism check */
    double ref_seconds, core_seconds;
} stress_totals;

typedef struct {
    bool with_reference;       /* compare with ref_render */
    bool verbose;              /* print the scene and every check */
    bool hash_only;            /* determinism mode: render and hash, no checks */
    double ref_tolerance;      /* ref_options.tolerance */
    int max_reports;           /* violations printed per scene */
} stress_options;

int stress_check_scene(const stress_scene *s, const stress_options *o, stress_totals *t);
const char *stress_invariant_name(int id);
int stress_set_known(const char *comma_separated_keys);
bool stress_invariant_known(int id);

/* special.c: the fixed tests (not random scenes). Each returns the number of violations. */
int stress_test_api(bool verbose);
int stress_test_dda_long(bool verbose);
int stress_test_dda_random(uint64_t seed, int count, bool verbose);
int stress_test_exp(bool full, bool verbose);
int stress_test_boxes(uint64_t seed, int count, bool verbose);
int stress_test_leap(uint64_t seed, int count, bool verbose);
void stress_box_scene(stress_scene *s, uint64_t seed);
void stress_leap_scene(stress_scene *s, uint64_t seed);

/* growth.c */
int stress_growth(const char *out_dir, bool quick);

/* FNV-1a 64 */
static inline uint64_t stress_fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = (const unsigned char *)p;
    for (size_t i = 0; i < n; i++) { h ^= c[i]; h *= 0x100000001B3ull; }
    return h;
}
#define STRESS_FNV_INIT 0xCBF29CE484222325ull

#endif
