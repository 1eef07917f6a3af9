/*
 * presets.h - the transfer-function preset database and the curve-to-control-point conversion
 * that the presets and the importers (ParaView JSON, 3D Slicer XML) share.
 *
 * A preset (or an imported TF) is a colour curve (x, r, g, b) and an opacity curve (x, a), each
 * piecewise linear in x and constant beyond its end points, written on a definition scale x whose
 * interval [def_lo, def_hi] maps linearly onto the core's values 0..M (M = 255 for u8, 65535 for
 * u16): core value v = (x - def_lo) * M / (def_hi - def_lo). This is exactly the mapping of the
 * host's --window LO,HI (io/volume_io.h), so a preset written in Hounsfield units with
 * def_lo..def_hi = -1000..2000 is right for a volume rendered with --window -1000,2000, u8 or u16.
 * The six first presets (vtk-ramp ... mri) are written on 0..255 directly (def 0..255; for u16
 * that is the factor 257 of io/tf.h).
 *
 * Conversion (tf_curves_to_points): the breakpoints are def_lo, def_hi and every x of either
 * curve strictly inside (def_lo, def_hi); at each, both curves are evaluated (a curve is clipped,
 * not rescaled, to the interval). A curve with two points at the same x has a step there: the
 * control points get a step too (two points at one value, left limit then right limit; the core
 * takes the later one at that value). Quantisation as io/tf.h: value UQ24.8 floor(256 v + 0.5),
 * channels UQ16.16 floor(65536 c + 0.5), clamped to [0, 1].
 */
#ifndef QVR_HOST_TF_PRESETS_H
#define QVR_HOST_TF_PRESETS_H

#include <stddef.h>
#include <stdio.h>

#include "qvr.h"

typedef struct {
    double x, rgb[3];
} tf_colour_point;

typedef struct {
    double x, a;
} tf_alpha_point;

/** A colour and an opacity curve; each has at least one point, x not decreasing. */
typedef struct {
    const tf_colour_point *colour;
    size_t ncolour;
    const tf_alpha_point *alpha;
    size_t nalpha;
} tf_curves;

typedef struct {
    const char *name;
    const char *modality;     /* CT, MRI or any */
    const char *description;  /* one line */
    const char *source;       /* where its shape comes from (our own values) */
    /* The data range it is defined for: phys_lo..phys_hi in phys_unit is what maps onto the
     * core's 0..M, and usage says how a volume gets there (a --window option, or nothing). */
    double phys_lo, phys_hi;
    const char *phys_unit;    /* "HU", "% of window", "core value" */
    const char *usage;
    /* The scale the curves are written on (def_lo..def_hi -> 0..M). */
    double def_lo, def_hi;
    tf_curves curves;
} tf_preset_def;

/** Number of presets, and the i-th (0..count-1) in listing order. */
size_t tf_preset_count(void);
const tf_preset_def *tf_preset_at(size_t i);

/** The preset called name, or NULL. */
const tf_preset_def *tf_preset_find(const char *name);

/**
 * Converts curves on the definition scale [def_lo, def_hi] (def_lo < def_hi) into at most
 * max_pts control points for a volume of the given type (see the top of this file). Returns 0,
 * or -1 with one line in err (bad range, a curve not ascending, a channel outside [0,1], more
 * points than max_pts).
 */
int tf_curves_to_points(const tf_curves *c, double def_lo, double def_hi, qvr_voxel_type type,
                        qvr_tf_point *pts, size_t max_pts, size_t *n, char *err, size_t errlen);

/**
 * Writes pts as a TF file (io/tf.h's format) to f: each number printed with the fewest decimals
 * (at most 17) that tf_parse_file reads back to the same UQ24.8 value and UQ16.16 channels, so
 * the file parses to exactly pts. When phys_unit is not NULL each line ends with a comment
 * giving the point's value on the physical scale phys_lo..phys_hi (which maps onto 0..M).
 */
void tf_write_points(FILE *f, const qvr_tf_point *pts, size_t n, qvr_voxel_type type,
                     double phys_lo, double phys_hi, const char *phys_unit);

#endif
