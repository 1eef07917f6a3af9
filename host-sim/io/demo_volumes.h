/*
 * demo_volumes.h - built-in volumes generated in code (so `make demo` and tests need no files).
 *
 * All demos have spacing 1 (world units = voxel steps; override with --spacing) and the world
 * convention of qvr.h (voxel (i,j,k) at ((i-(nx-1)/2), (j-(ny-1)/2), (k-(nz-1)/2))).
 *
 *  ml41    Marschner-Lobb test signal, fM = 6, alpha = 0.25, sampled on a 41^3 grid spanning
 *          [-1,1]^3 (voxel i at x = -1 + 2i/40), u8 = floor(255 rho + 0.5).
 *  ml128   the same signal on a 128^3 grid spanning [-1,1]^3 (voxel i at x = -1 + 2i/127).
 *          (With --spacing 0.05,0.05,0.05 for ml41 the world coordinates are those of the
 *          signal, up to the Q16.16 quantisation of the spacing.)
 *  blobs   65^3 u8, spacing 1 (the origin and every integer point is a voxel centre),
 *          f(p) = min(1, sum_k A_k exp(-|p - c_k|^2 / (2 w_k^2))), p in world units,
 *          u8 = floor(255 f + 0.5). The blobs (demo_blobs[] below):
 *            c = (  0,   0,   0)  w = 6  A = 0.75
 *            c = ( 18, -14,   8)  w = 3  A = 1.0
 *            c = (-15,  12, -10)  w = 4  A = 0.5
 *          They are far enough apart that each blob's tail at another blob's centre, and every
 *          blob's value on the domain boundary, stays below half an 8-bit LSB (1/510). So a line
 *          through one blob that passes no closer than 4 widths to the others sees, to that
 *          accuracy, the closed form tau = A w sqrt(2 pi) exp(-d^2 / (2 w^2)) of that blob alone
 *          (d: the line's distance from its centre; the line integral of the field f).
 *  blobs16 the same field as u16: floor(65535 f + 0.5).
 */
#ifndef QVR_HOST_DEMO_VOLUMES_H
#define QVR_HOST_DEMO_VOLUMES_H

#include <stddef.h>

#include "io/volume_io.h"

/** Names of the demos, comma separated, for messages. */
#define DEMO_NAMES "ml41, ml128, blobs, blobs16"

/** Edge of the blobs grid. */
#define DEMO_BLOBS_DIM 65

typedef struct {
    double centre[3]; /* world units (spacing 1) */
    double width;     /* standard deviation w */
    double amplitude; /* A */
} demo_blob;

extern const demo_blob demo_blobs[];
extern const size_t demo_blobs_count;

/** The Marschner-Lobb signal rho(x,y,z) in [0,1], fM = 6, alpha = 0.25. */
double demo_ml_rho(double x, double y, double z);

/** The blobs field f(p) in [0,1] at world point p (before quantisation). */
double demo_blobs_field(double x, double y, double z);

/** Generates a demo volume by name; 0, or -1 with one line in err. */
int demo_make(const char *name, vio_volume *out, char *err, size_t errlen);

#endif
