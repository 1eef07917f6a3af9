/*
 * tf.h - transfer functions for the host program: text files and named presets.
 *
 * TF file: plain text, one control point per line `value r g b alpha`; `#` starts a comment
 * (to the end of the line); blank lines are skipped. value is the voxel value as the core sees it
 * (0..255 for u8 volumes, 0..65535 for u16 volumes, after any --window mapping); r g b alpha in
 * [0,1]; alpha is opacity per unit distance. Values must not decrease from one point to the next;
 * at most QVR_MAX_TF_POINTS points. The TF is piecewise linear between points and constant
 * beyond the end points. Quantisation: value -> UQ24.8 floor(256 v + 0.5); r g b a -> UQ16.16
 * floor(65536 x + 0.5).
 *
 * Presets (`qvr tf list` names them with their modality, data range and source; the database is
 * host-sim/tf/presets.c, the conversion tf/presets.h): each is a colour curve and an opacity
 * curve, piecewise linear, merged exactly into control points at the union of their breakpoints,
 * and written on a scale that maps linearly onto the core's 0..255 (u8) or 0..65535 (u16) as
 * --window does: the CT presets in HU for --window -1000,2000, the MRI ones (mri-*) in percent of
 * --window-pct 1,99, the generic ones and mri on the core's values. The first six on 0..255 (for
 * u16 multiplied by 257; golden images depend on these values):
 *   vtk-ramp   colour blue (0,0,1) at 0, green (0,1,0) at 128, red (1,0,0) at 255;
 *              alpha 0 up to 80, 0.3 at 160, 0.8 at 255.
 *   vtk-tent   the same colours; alpha 0 up to 100, 0.5 at 128, 0 from 156.
 *   gray-ramp  colour grey v/255 (black at 0, white at 255); alpha 0 at 0 to 0.5 at 255.
 *   ct-bone    colour (0.5,0.35,0.25) at 0, (0.85,0.75,0.6) at 110, (1,1,0.95) at 255;
 *              alpha 0 up to 110, 0.6 at 160, 0.9 at 255 (bone is above 110 when a CT volume is
 *              windowed from -1000 to 2000 HU).
 *   ct-skin    colour (0.6,0.3,0.2) at 0, (0.95,0.7,0.6) at 80, (0.95,0.8,0.7) at 110,
 *              (1,1,0.95) at 255; alpha 0 up to 60, 0.15 at 80, 0.05 at 110, 0.6 at 160,
 *              0.9 at 255 (a soft skin layer plus bone).
 *   mri        colour black at 0, (0.55,0.25,0.15) at 60, (0.9,0.65,0.5) at 120, white at 255;
 *              alpha 0 up to 30, 0.05 at 80, 0.3 at 150, 0.6 at 255.
 * `qvr tf show NAME [--type u8|u16]` prints any preset as a TF file that tf_parse_file reads back
 * to the same points; `qvr tf import` turns ParaView and 3D Slicer presets into TF files
 * (tf/import.h documents the subset).
 */
#ifndef QVR_HOST_TF_H
#define QVR_HOST_TF_H

#include <stddef.h>

#include "qvr.h"

/** Preset names, comma separated, for messages (tests/host/test_tf.c checks it against the
 *  database). */
#define TF_PRESET_NAMES                                                                         \
    "vtk-ramp, vtk-tent, gray-ramp, blackbody, ct-bone, ct-skin, ct-muscle, ct-vessels, ct-lung, " \
    "mri, mri-brain, mri-t1, mri-t2; qvr tf list"

/**
 * Loads the TF named by spec: a preset name (checked first; use ./NAME for a file called like a
 * preset) or a TF file. type selects the value range (and the 257 scaling of presets).
 * Fills pts[0..*n); returns 0, or -1 with one line in err.
 */
int tf_load(const char *spec, qvr_voxel_type type, qvr_tf_point *pts, size_t *n, char *err,
            size_t errlen);

/** Fills pts with a preset; 0, or -1 if name is not a preset. */
int tf_preset(const char *name, qvr_voxel_type type, qvr_tf_point *pts, size_t *n);

/** Parses a TF file; 0, or -1 with one line (naming the file and line) in err. */
int tf_parse_file(const char *path, qvr_voxel_type type, qvr_tf_point *pts, size_t *n,
                  char *err, size_t errlen);

#endif
