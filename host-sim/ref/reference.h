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

#endif
