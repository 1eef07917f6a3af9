/*
 * reference.h - the double-precision reference renderer: the accuracy yardstick.
 *
 * It renders the same scene description as the core (qvr.h conventions; integer scene fields are
 * converted to double exactly) but shares none of the core's integration code: it integrates the
 * continuous trilinear field along each ray with fine adaptive quadrature, in double precision.
 */
#ifndef QVR_HOST_REFERENCE_H
#define QVR_HOST_REFERENCE_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

typedef struct {
    double tolerance;      /* target absolute error of each output channel; default 1e-5 */
    unsigned long long evaluations; /* out: field evaluations made */
    unsigned long long rays_over_budget; /* out: rays whose refinement hit the per-ray work limit,
                                            so the tolerance is not guaranteed for them */
} ref_options;

/*
 * Renders into rgba: width*height*4 doubles, rows top-down, premultiplied volume colour and
 * alpha in [0,1] (no background; the caller composites C + bg*(1-A)). Honours cfg->method
 * (emission-absorption, Sabella, MIP); ignores the core's quality knobs (step, integration, order,
 * ert, leap), since it computes the exact integral. opts may be NULL.
 * Returns QVR_OK or the status the core would return for the same invalid arguments.
 */
qvr_status ref_render(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                          const qvr_camera *cam, const qvr_render_config *cfg, double *rgba,
                          ref_options *opts);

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

#endif
