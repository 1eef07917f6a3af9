/*
 * splat_ref.h - the double-precision splatter: the yardstick of the core's splatting
 * (QVR_METHOD_SPLAT), implementing exactly the core's method so that core minus ref_splat is the
 * fixed-point error alone, and ref_splat minus ref_render (reference.h) is the method's own
 * approximation error (the kernel reconstructs another field than trilinear interpolation, voxels
 * are pre-classified, sheets composite slab by slab).
 *
 * The method (host-sim/ref/splat_ref.c gives the formulas):
 *  - the emission-absorption model of qvr.h: sigma = -ln(1 - alpha_TF) per unit distance (alpha
 *    clamped to 1 - 2^-16), premultiplied colour, no background in the output;
 *  - pre-classification: voxel v has sigma_v = sigma_TF(f_v), c_v = c_TF(f_v) (its own value);
 *  - an isotropic kernel in index space (voxel steps) of radius R, Gaussian (s = R/3, truncated at
 *    R, renormalised to 3D integral 1) or cone C (1 - r/R), C = 3 / (pi R^3); the footprint of v
 *    on a ray is the kernel's line integral along it in index arc length, in closed form;
 *  - sheets (Westover 1990): slices perpendicular to the principal axis (the volume axis with the
 *    largest |world forward component|, ties to the lowest axis), each slice's optical depth and
 *    emission summed per pixel, then composited front to back;
 *  - the camera of qvr.h, one ray per pixel centre (the rays of ref_render). Perspective: either
 *    the core's approximation (each voxel's footprint = the orthographic footprint of the forward
 *    direction, scaled on screen by the voxel's magnification) or each pixel's own ray.
 */
#ifndef QVR_HOST_SPLAT_REF_H
#define QVR_HOST_SPLAT_REF_H

#include <stdbool.h>
#include <stddef.h>

#include "qvr.h"

typedef struct {
    /* in: perspective only; orthographic projections ignore both. exact_perspective = true:
     * each pixel's own ray (d and k from that ray). Otherwise the footprint is a quadratic form
     * of the screen offset at the voxel's depth: local_perspective = true, the core's method,
     * the orthographic footprint of the ray through the voxel's centre (its direction for d and
     * k); false, the orthographic footprint of the forward direction scaled by the voxel's
     * magnification (the simplest per-voxel scale, kept to show what the direction buys). */
    bool exact_perspective;
    bool local_perspective;
    /* out: statistics */
    unsigned long long splats;       /* voxels with sigma_v > 0 thrown (in front of the eye) */
    unsigned long long splat_pixels; /* footprint evaluations with d < R */
    unsigned sheets;                 /* slices that held at least one splat */
    int principal_axis;              /* 0, 1, 2 */
} ref_splat_options;

/*
 * Renders into rgba: width*height*4 doubles, rows top-down, premultiplied colour and alpha (no
 * background; the caller composites C + bg*(1-A)), the layout of ref_render. Reads from cfg: the
 * image size, unit_distance, splat_kernel and splat_radius (0 = the kernel's default); ignores
 * method, order, ert, strip_rows, splat_rows and the lod fields (the reference is the full sum of
 * the flat splatter). opts may be NULL (approximate perspective).
 * Returns QVR_OK; QVR_ERR_NULL for NULL arguments; QVR_ERR_PARAM for an unknown kernel or a
 * radius outside [QVR_SPLAT_RADIUS_MIN, QVR_SPLAT_RADIUS_MAX], an unknown projection or a
 * transfer function with no points; QVR_ERR_MEM when out of memory.
 */
qvr_status ref_splat_render(const qvr_volume *vol, const qvr_tf_point *tf, size_t tf_n,
                            const qvr_camera *cam, const qvr_render_config *cfg, double *rgba,
                            ref_splat_options *opts);

/* The kernel radius R (voxel steps) the configuration selects (0 = the kernel's default). */
double ref_splat_radius(const qvr_render_config *cfg);

/* The kernel's value at distance r (index space) and its footprint at distance d from the line
 * (line integral in index arc length), in closed form; kernel QVR_KERNEL_GAUSS or _CONE, radius
 * R. Both are 0 for r, d >= R. The 3D integral of the kernel is 1. */
double ref_splat_kernel(qvr_splat_kernel kernel, double R, double r);
double ref_splat_footprint(qvr_splat_kernel kernel, double R, double d);

/* alpha (clamped to 1 - 2^-16) and colour of the piecewise-linear TF at value f (the core's
 * value units: 0..255 for u8, 0..65535 for u16), right-continuous at a step: the same
 * evaluation as ref_render's. */
void ref_splat_tf_eval(const qvr_tf_point *tf, size_t tf_n, double f, double *alpha,
                       double rgb[3]);

#endif
