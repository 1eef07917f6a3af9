/*
 * reference.h - the double-precision reference renderer: the accuracy yardstick.
 *
 * It renders the same scene description as the core (qvr.h conventions; integer scene fields are
 * converted to double exactly) but shares none of the core's integration code: it integrates the
 * continuous trilinear field along each ray with fine adaptive quadrature, in double precision.
 */
#ifndef QVR_HOST_REFERENCE_H
#define QVR_HOST_REFERENCE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

typedef struct {
    double tolerance;      /* target absolute error of each output channel; default 1e-5 */
    unsigned long long evaluations; /* out: field evaluations made (shadow rays' included) */
    unsigned long long rays_over_budget; /* out: rays whose refinement hit the per-ray work limit,
                                            so the tolerance is not guaranteed for them */
    /* The 2D TF (cfg->tf2d; the core's qvr_set_tf2d table), or NULL: the 1D TF (tf, tf_n).
     * With a 2D TF ref_render's tf may be NULL and is not read. cfg->tf2d without a table, or
     * a table without cfg->tf2d, is QVR_ERR_STATE (as qvr_render without qvr_set_tf2d, and
     * qvr_set_tf2d with cfg.tf2d off); a NULL rgba or gmag_max outside (0, 65536 * 256] is
     * QVR_ERR_TF. */
    const qvr_tf2d *tf2d;
} ref_options;

/*
 * Renders into rgba: width*height*4 doubles, rows top-down, premultiplied volume colour and
 * alpha in [0,1] (no background; the caller composites C + bg*(1-A)). Honours cfg->method
 * (emission-absorption, Sabella with cfg->sabella_exposure, MIP) and, for emission-absorption,
 * cfg->shade, cfg->scatter and the 2D TF (opts->tf2d) with qvr.h's models evaluated at every
 * quadrature point: exact gradients of cfg->gradient's operator (also when cfg->normals is
 * QVR_NORMALS_PRECOMPUTED: the core's quantisation is its error), T_l by integrating sigma
 * along the shadow ray to the domain's edge. Ignores the core's quality knobs (step,
 * integration, order, ert, leap, light_grid_log2, normals), since it computes the exact
 * integral. opts may be NULL. Returns QVR_OK or the status the core would return for the same
 * invalid arguments.
 */
qvr_status ref_render(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                          const qvr_camera *cam, const qvr_render_config *cfg, double *rgba,
                          ref_options *opts);

/*
 * T_l of qvr.h's scattering at n index-space points u[3 i .. 3 i + 2] (clamped into the domain)
 * for cfg's lights (camera lights with cam): exp(-int sigma) along each shadow ray to the
 * domain's edge, each within opts->tolerance (absolute), into T[i * cfg->light_count + l]. The
 * same arguments and checks as ref_render (cfg->scatter need not be on; method must be
 * emission-absorption and light_count 1..QVR_MAX_LIGHTS, else QVR_ERR_PARAM). For checking the
 * core's light-attenuation grid at its grid points.
 */
qvr_status ref_light_transmittance(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                                   const qvr_camera *cam, const qvr_render_config *cfg,
                                   const double *u, size_t n, double *T, ref_options *opts);

/* Clips the world ray o + t d, t >= 0, to the box of the voxel centres of a grid of n voxels per
 * axis with spacings sp: 0 on a miss; else 1 with the ray re-based at its entry in voxel-index
 * space, u(t) = u0 + t du, t in [0, *t_len] (t in units of |d|). */
int ref_clip_ray(const int n[3], const double sp[3], const double o[3], const double d[3], double u0[3],
                 double du[3], double *t_len);

/* The reference's exact cell walk: the ray u(t) = u0 + t du in voxel-index space over
 * [0, t_len] through a grid of n voxels per axis, cut at every plane crossing; segment(user, t0,
 * t1) is called for each piece of positive length in order and returns false to stop. Shared by
 * every integrand of the reference (emission-absorption, Sabella, MIP, its quantities). */
void ref_walk_cells(const double u0[3], const double du[3], double t_len, const int n[3],
                    bool (*segment)(void *user, double t0, double t1), void *user);

/* sin and cos of a Q16.16 angle in degrees, in double, with the angle reduced exactly (modulo
 * 360 and to [-45, 45] degrees), so multiples of 90 give exact 0 and +-1: the reference's camera,
 * shared with the tests that rebuild it. */
void ref_sincos_deg_q16(qvr_q16 deg, double *s, double *co);

/* Shared with the double splatter (splat_ref.c): the TF and the camera as ref_render evaluates
 * them. */

/* alpha (clamped to 1 - 2^-16) and colour (clamped to [0,1]) of the piecewise-linear TF at value
 * f (voxel value units: 0..255 for u8, 0..65535 for u16), right-continuous at a step. Not
 * thread-safe (a static scratch context). */
void ref_tf_eval(const qvr_tf_point *tf, size_t tf_n, double f, double *alpha, double rgb[3]);

/* The qvr.h orbit camera in double, as ref_render builds it (the same operations in the same
 * order, so every ray is ref_render's ray). */
typedef struct {
    double eye[3], fwd[3], right[3], up[3];
    double tanh_fov;   /* tan(fov/2) (perspective) */
    double aspect;     /* W / H */
    double hview;      /* orthographic view height, world units */
    double dist;       /* eye to target, world units */
    double W, H;
    int persp;
} ref_camera;

void ref_camera_setup(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                      ref_camera *k);

/* Pixel (px,py)'s ray: origin o and direction d (not normalised: perspective d = forward +
 * u tan(fov/2) aspect right + v tan(fov/2) up; orthographic d = forward). */
void ref_camera_ray(const ref_camera *k, uint32_t px, uint32_t py, double o[3], double d[3]);

/* ---- qvr.h's shading, scattering and 2D-TF models in double (ref_render's, shared with
 * tests/test_shade.c, which checks the core's pieces against them) ---- */

/* The lights and coefficients of a frame. */
typedef struct {
    int shade, scatter;      /* cfg.shade, cfg.scatter */
    double ka, kd, ks;       /* Blinn-Phong coefficients */
    double shininess;        /* specular exponent n */
    double albedo;           /* a (scattering) */
    unsigned lights;         /* 1..QVR_MAX_LIGHTS */
    double L[QVR_MAX_LIGHTS][3]; /* unit world vectors towards each light */
} ref_shade_model;

/* The model of cfg with the camera k's basis: world lights (cos e sin a, -cos e cos a, sin e),
 * camera lights cos e sin a right + sin e up - cos e cos a forward (angles reduced exactly, as
 * ref_sincos_deg_q16). */
void ref_shade_setup(const qvr_render_config *cfg, const ref_camera *k, ref_shade_model *m);

/* The shaded colour out[3] (each in [0,1]) of the TF colour c at a point with world gradient g
 * (ignored without shading), V the unit vector towards the eye, T[l] the lights' attenuation
 * (ignored without scattering; may be NULL then):
 *   shaded:    c' = min(1, ka c + sum_l w_l (kd D_l c + ks S_l)),  w_l = 1, or (1-a) + a T_l
 *              with scattering;
 *   unshaded, scattering: c' = min(1, c ((1-a) + a sum_l T_l));  neither: c' = c.
 * N = g/|g| turned to face V, D_l = max(0, N.L_l), S_l = max(0, N.H_l)^n where N.L_l > 0 (else
 * 0), H_l = (L_l+V)/|L_l+V|; |g| = 0 gives D = S = 0. */
void ref_shade_color(const ref_shade_model *m, const double c[3], const double g[3],
                     const double V[3], const double *T, double out[3]);

/* The voxel gradient of qvr.h at voxel (i,j,k), per index step, indices clamped to the grid:
 * central differences D/2, Sobel D/32. */
void ref_voxel_gradient(const qvr_volume *vol, qvr_gradient op, int i, int j, int k, double g[3]);

/* The world gradients of every voxel (g_a = grad_a * s_min / s_a, value units per smallest
 * spacing), 3 doubles per voxel in voxel order, malloc'd (NULL when out of memory). */
double *ref_gradient_volume(const qvr_volume *vol, qvr_gradient op);

/* The 2D TF at voxel value f and gradient magnitude gmag (value units per smallest spacing):
 * bilinear between the nodes, constant beyond the last node of each axis, node opacities
 * clamped to 1 - 2^-16 before interpolating (as the 1D TF's control points); colour in [0,1]. */
void ref_tf2d_eval(const qvr_tf2d *tf, qvr_voxel_type type, double f, double gmag, double *alpha,
                   double rgb[3]);

#endif
