/*
 * tf2d.h - 2D transfer functions on (value, gradient magnitude) for the host program: the text
 * file format, and Levoy's iso-surface opacity built into the core's 2D table (qvr_tf2d).
 *
 * The table is the core's: QVR_TF2D_VALUE_NODES x QVR_TF2D_GRAD_NODES nodes, value fastest, r g b a
 * per node in UQ0.16 (65535 = 1.0), value node i at voxel value i (u8) or 256 i (u16), gradient node
 * j at |g| = j * gmag_max / 32 (qvr.h). The file format is documented in tf2d.c's header comment and
 * in README.md: `qvr-tf2d 1`, `gmag-max G`, then `rect V0 V1 G0 G1 r g b a` and
 * `iso V W r g b a` lines, combined per node as 1 - prod(1 - a_k) with opacity-weighted colours;
 * `qvr tf show2d FILE` checks one.
 */
#ifndef QVR_HOST_TF2D_H
#define QVR_HOST_TF2D_H

#include <stddef.h>
#include <stdint.h>

#include "qvr.h"

/** uint16_t values in one table: 4 * QVR_TF2D_VALUE_NODES * QVR_TF2D_GRAD_NODES. */
#define TF2D_TABLE_VALUES (4u * QVR_TF2D_VALUE_NODES * QVR_TF2D_GRAD_NODES)

/** At most this many rect and iso lines in a file, and iso-values in tf2d_from_iso. */
#define TF2D_MAX_SHAPES 256

/**
 * Parses a 2D TF file for a volume of the given type into rgba (TF2D_TABLE_VALUES values, caller
 * memory) and *gmag_max_q8 (UQ24.8). Returns 0, or -1 with one line naming the file, the line and
 * the allowed range in err.
 */
int tf2d_load(const char *path, qvr_voxel_type type, uint16_t *rgba, uint32_t *gmag_max_q8,
              char *err, size_t errlen);

/**
 * Levoy's iso-surface opacity (1988) for the iso-values iso[0..n): for each, alpha_v and colour are
 * the 1D TF's (tf) at that value; alpha_n(v, g) = alpha_v (1 - |f_v - v| / (r g)) where
 * |f_v - v| <= r g (g > 0), alpha_v where g = 0 and v = f_v, else 0; several iso-values combine as
 * 1 - prod(1 - alpha_n), colour weighted by alpha_n. r = width (in voxel-value units per unit of
 * gradient magnitude, i.e. Levoy's transition thickness in smallest spacings). gmag_max: the |g| of
 * the last gradient node (UQ24.8); 0 = choose it from the volume's gradients (the caller passes
 * the volume's largest |g| then, see tf2d_volume_gmag_max). Fills rgba; 0, or -1 with one line.
 */
int tf2d_from_iso(const double *iso, size_t n, double width, const qvr_tf_point *tf, size_t tf_n,
                  qvr_voxel_type type, uint32_t gmag_max_q8, uint16_t *rgba, char *err,
                  size_t errlen);

/**
 * The largest world gradient magnitude of the volume (qvr.h's gradient of the chosen operator),
 * UQ24.8 rounded up, at least 1: a default for gmag_max.
 */
uint32_t tf2d_volume_gmag_max(const qvr_volume *vol, qvr_gradient op);

#endif
