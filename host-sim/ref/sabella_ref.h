/*
 * sabella_ref.h - the double-precision yardstick of Sabella's per-ray quantities and of the HSV
 * colour mapping (qvr.h's conventions): the continuous trilinear field integrated along each ray,
 * sharing none of the core's integration or mapping code.
 */
#ifndef QVR_HOST_SABELLA_REF_H
#define QVR_HOST_SABELLA_REF_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

/* One pixel's quantities in double: m = peak rho (0..1), d = t of the peak and c = the centroid
 * as fractions of 2R, s = mass int rho ds and i = B, both in unit distances; density: the ray
 * met rho > 0. All zero for a ray that misses the volume or meets no density. */
typedef struct {
    double m, d, c, s, i;
    bool density;
} ref_sabella_q;

/*
 * The quantities of every pixel (width*height, rows top-down) for cfg's Sabella model (gamma,
 * tau, unit distance) and camera, of the exact continuous field (the peak of the trilinear field
 * along the ray, not of samples; integrals within tolerance, absolute, of each quantity; 0 =
 * 1e-6). Ignores the core's quality knobs (step, integration, order, ert, leap,
 * sabella_stop_all). QVR_OK, or the status the core would give for the same invalid arguments
 * (method must be QVR_METHOD_SABELLA).
 */
qvr_status ref_sabella_quantities(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                                  double tolerance, ref_sabella_q *out);

/* The trilinear field rho (0..1) at distance d (a fraction of 2R) from the entry of pixel
 * (px, py)'s ray (the rays of ref_sabella_quantities): 1 with *rho set, 0 (and *rho = 0) when
 * the ray misses the domain or d lies outside its chord (by more than 2/65536 of 2R: a
 * rounded D just past an end is clamped onto it). For checking a D, which is
 * ill-conditioned where the peak is flat, by the field's value there. Arguments as
 * ref_sabella_quantities', assumed valid. */
int ref_sabella_rho_at(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                       uint32_t px, uint32_t py, double d, double *rho);

/* The field along pixel (px, py)'s ray: rho[i] at t = i dt (world units from the entry), for
 * i = 0 .. n-1 with i dt <= the chord, at most max_n; returns n (0: a miss) and the chord length
 * (world units) in *chord. For the tests' error bounds (the variation of rho' along the ray, the
 * field near the peak). */
size_t ref_sabella_profile(const qvr_volume *vol, const qvr_camera *cam, const qvr_render_config *cfg,
                           uint32_t px, uint32_t py, double dt, size_t max_n, double *rho, double *chord);

/* The record the core would store for exact quantities q (rounded to nearest, saturated at each
 * field's largest value): m x 65535, d and c x 65536 (UQ0.16), s x 65536 (UQ16.16),
 * a = tau i x 2^32 (UQ0.32), flags QVR_SABELLA_Q_DENSITY when q->density. */
void ref_sabella_to_record(const ref_sabella_q *q, double tau, qvr_sabella_q *rec);

/* The mapping of one record in double (qvr.h's conventions): map MDI or MCI, mapping m (NULL =
 * the defaults); rgb in [0, 1] and V (the pixel is rgb + bg (1 - V)). */
void ref_sabella_map(const qvr_sabella_mapping *m, qvr_sabella_map map, const qvr_sabella_q *rec, double rgb[3],
                     double *v);

/* HSV -> RGB in double: h in degrees (any value, reduced modulo 360), s and v in [0, 1]. */
void ref_hsv_to_rgb(double h, double s, double v, double rgb[3]);

#endif
