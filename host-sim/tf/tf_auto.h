/*
 * tf_auto.h - semi-automatic transfer functions after Kindlmann and Durkin, "Semi-Automatic
 * Generation of Transfer Functions for Direct Volume Rendering" (IEEE VolVis 1998), and the
 * moment statistics of a volume. `qvr tf auto` (cli/cmd_tf_auto.c) is built on it.
 *
 * Everything is computed in double on the values the core sees (u8 0..255 or u16 0..65535,
 * after any window), derivatives in value units per world unit (the voxel spacing applied):
 *
 *  - f' = |grad f| and f'' = the second directional derivative along the gradient,
 *    f'' = (g^T H g) / |g|^2, from central differences at every interior voxel (1..n-2 on each
 *    axis): g_a = (f(+a) - f(-a)) / (2 s_a), H_aa = (f(+a) - 2 f + f(-a)) / s_a^2,
 *    H_ab = (f(+a+b) - f(+a-b) - f(-a+b) + f(-a-b)) / (4 s_a s_b); f'' = 0 where g = 0.
 *  - The histogram volume: counts over TF_AUTO_VALUE_BINS x TF_AUTO_G_BINS x TF_AUTO_H_BINS.
 *    Value bins: u8 one per value; u16 256 values per bin (centre 256 k + 127.5). f' bins:
 *    centres j * G / (NG - 1), j = 0..NG-1 (G the largest f'; nearest centre, so f' = 0 is a
 *    centre). f'' bins: centres (k - NH/2) * H / (NH/2), k = 0..NH-1 (H the largest |f''|; NH
 *    odd, so f'' = 0 is a centre and flat regions add no bias).
 *  - g(v), h(v): the mean f' and f'' of the voxels of value bin v and of its neighbours
 *    u = v-3S..v+3S weighted by exp(-(u-v)^2 / (2 S^2)), S = TF_AUTO_SMOOTH bins, from the
 *    histogram volume (bin centres: each mean is within half a bin, G / (2 (NG-1)) and
 *    H / (NH-1), of the exact mean; in practice the rounding errors of many voxels cancel).
 *    The pooling keeps the few voxels of one value (a u8 lattice shell: tens of voxels that
 *    share their rounding error by symmetry) from making crossings of their own; on a linear
 *    h it moves no zero.
 *  - The boundary model: across a boundary between materials v1 < v2 of thickness sigma (a
 *    step blurred by a Gaussian), f(x) = v1 + (v2 - v1) (1 + erf(x / (sigma sqrt 2))) / 2, so
 *    f'(x) = (v2 - v1) / (sigma sqrt(2 pi)) exp(-x^2 / (2 sigma^2)) and f''(x) = -x f'(x) /
 *    sigma^2. Hence x = -sigma^2 f'' / f', and the position function p(v) = -sigma^2 h(v) / g(v)
 *    estimates the distance (world units) of the voxels of value v from the boundary centre.
 *    f'' peaks at x = -sigma with f'(-sigma) / sigma = f'(0) exp(-1/2) / sigma, so
 *    h_max = g_max / (sqrt(e) sigma) and sigma = g_max / (sqrt(e) h_max) (Kindlmann's estimate;
 *    g_max, h_max the largest g(v) and |h(v)| over the bins of a pooled count of at least
 *    TF_AUTO_MIN_COUNT voxels). --sigma replaces the estimate.
 *  - p(v) is defined where g(v) >= TF_AUTO_G_FRAC g_max and the pooled (weighted) count of
 *    bin v is at least TF_AUTO_MIN_COUNT (elsewhere there is no boundary, only noise or no
 *    voxel: alpha 0).
 *  - A boundary: a value where h(v) changes sign from + to - with increasing v between two
 *    adjacent defined bins (p(v) crosses 0 upwards), its iso-value interpolated linearly, with a
 *    positive lobe of h below and a negative lobe above each reaching TF_AUTO_LOBE_FRAC h_max
 *    (a sign change of noise on a plateau has no lobes). Its own thickness sigma_b =
 *    g0 / (sqrt(e) (h+ + |h-|) / 2) (h+, h- the lobes' nearest peaks, where |h| stops growing
 *    away from the crossing as f'' does at x = -/+sigma; g0 = g at the iso-value) and the
 *    materials either side v0 -/+ g0 sigma_b sqrt(2 pi) / 2 (the model's f'(0) = (v2 - v1) /
 *    (sigma sqrt(2 pi)) solved for v2 - v1).
 *  - Opacity, boundary emphasis: alpha(v) = TF_AUTO_ALPHA max(0, 1 - |p(v)| / sigma) (a tent of
 *    half-width sigma: the middle 68 % of each boundary's value span), for the value bins whose
 *    nearest boundary (in value) is one of the kept ones (the --boundaries N strongest by g0;
 *    all by default), 0 elsewhere. Colour: one colour per kept boundary (tf_auto_palette, in
 *    ascending value), each bin the colour of its nearest kept boundary.
 *  - Moments of all voxels (core values): mean, variance, skewness m3 / m2^1.5, kurtosis
 *    m4 / m2^2 (3 for a normal distribution; m_k the central moments), min, max, and the
 *    percentiles tf_auto_pcts by nearest rank (as vio_percentiles).
 */
#ifndef QVR_HOST_TF_AUTO_H
#define QVR_HOST_TF_AUTO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "io/volume_io.h"

#define TF_AUTO_VALUE_BINS 256
#define TF_AUTO_G_BINS 129
#define TF_AUTO_H_BINS 129
/** g(v) and h(v) pool the voxels of neighbouring value bins with Gaussian weights of this
 *  standard deviation (in bins, to 3 of them): see tf_auto.h's top. */
#define TF_AUTO_SMOOTH 2
/** Bins with fewer voxels have too noisy a mean to define p(v) (at 16 voxels the standard error
 *  of the mean f' is a quarter of its spread). */
#define TF_AUTO_MIN_COUNT 16
/** p(v) is defined where g(v) >= this fraction of g_max: below it the gradient is noise or the
 *  tail of a boundary. */
#define TF_AUTO_G_FRAC 0.05
/** Each lobe of h around a boundary must reach this fraction of h_max. */
#define TF_AUTO_LOBE_FRAC 0.05
/** The opacity (per unit distance) at the centre of an emphasised boundary. */
#define TF_AUTO_ALPHA 0.5
#define TF_AUTO_MAX_BOUNDARIES 16
#define TF_AUTO_NPCT 9

extern const double tf_auto_pcts[TF_AUTO_NPCT]; /* 0.5 1 5 25 50 75 95 99 99.5 */

typedef struct {
    double sigma;            /* > 0: --sigma (world units) instead of the estimate */
    unsigned max_boundaries; /* --boundaries N: keep the N strongest; 0: all found */
} tf_auto_params;

typedef struct {
    double value;     /* iso-value, as the core sees it */
    double g;         /* g(value), value units per world unit */
    double sigma;     /* this boundary's thickness estimate sigma_b (world units) */
    double lo, hi;    /* the materials either side (core values, clamped to the full scale) */
    double from, to;  /* the values it gives opacity to (alpha > 0), if kept */
    bool kept;        /* among the --boundaries N strongest */
} tf_auto_boundary;

typedef struct {
    qvr_voxel_type type;
    double full_scale;       /* 255 or 65535 */
    double bin_width;        /* core values per value bin (1 or 256) */
    uint64_t voxels, interior;
    double min, max, mean, variance, skewness, kurtosis;
    double pct[TF_AUTO_NPCT];
    double g_axis, h_axis;   /* the histogram volume's f' and |f''| ranges */
    uint32_t *hist;          /* [v][j][k], v slowest: value x f' x f'' counts (malloc'd) */
    double count[TF_AUTO_VALUE_BINS];  /* interior voxels per value bin */
    double pooled[TF_AUTO_VALUE_BINS]; /* the Gaussian-weighted count g and h are means over */
    double g[TF_AUTO_VALUE_BINS], h[TF_AUTO_VALUE_BINS];
    double p[TF_AUTO_VALUE_BINS];     /* NAN where undefined */
    double alpha[TF_AUTO_VALUE_BINS];
    int owner[TF_AUTO_VALUE_BINS];    /* nearest kept boundary (index into b), -1: none */
    double g_max, h_max, sigma_estimate, sigma;
    bool sigma_given;
    size_t nb, nkept;
    tf_auto_boundary b[TF_AUTO_MAX_BOUNDARIES]; /* ascending value */
} tf_auto_result;

/** The centre of value bin k, as the core sees it. */
double tf_auto_bin_centre(const tf_auto_result *r, int k);

/** The colour of the i-th kept boundary (ascending value), r g b in [0, 1]. */
void tf_auto_palette(size_t i, double rgb[3]);

/** Analyses v (spacing v->spacing). 0, or -1 with one line in err (fewer than 3 voxels along
 *  an axis, out of memory, more than TF_AUTO_MAX_BOUNDARIES boundaries are kept as the
 *  strongest ones silently). Free with tf_auto_free. */
int tf_auto_analyse(const vio_volume *v, const tf_auto_params *p, tf_auto_result *r, char *err,
                    size_t errlen);

void tf_auto_free(tf_auto_result *r);

/** One TF point (the text format of io/tf.h). */
typedef struct {
    double value, r, g, b, a;
} tf_auto_point;

/** The TF: one point per value bin, runs of equal points shortened to their ends; at most
 *  TF_AUTO_VALUE_BINS (<= QVR_MAX_TF_POINTS) points. Returns the count. */
size_t tf_auto_points(const tf_auto_result *r, tf_auto_point *pts);

/** Writes the TF file (io/tf.h's format; comments state the source, sigma and the boundaries;
 *  phys maps a core value to the physical one for the comments) to a temporary file beside path
 *  and renames it over path: a failure leaves nothing. 0, or -1 with one line. */
int tf_auto_write(const char *path, const tf_auto_result *r, const char *source,
                  double (*phys)(const void *ctx, double core), const void *ctx, char *err,
                  size_t errlen);

/** `qvr tf auto ...`: argv[0] the program, argv[1] "tf", argv[2] "auto". Exit status 0, or 2
 *  (one line on stderr, nothing written). cli/cmd_tf_auto.c. */
int tf_auto_main(int argc, char **argv);
extern const char tf_auto_usage[];

#endif
