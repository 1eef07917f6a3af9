/*
 * import.h - ParaView and 3D Slicer transfer-function presets read into the curves of
 * tf/presets.h, for `qvr tf import FILE [--name NAME] [--range LO,HI] [--type u8|u16] -o OUT.tf`.
 *
 * The format is told by the file's first non-blank byte: `[` or `{` is ParaView JSON, `<` is
 * Slicer XML.
 *
 * ParaView (Save/Export of colour-map presets, read with json-c): a JSON list of preset objects
 * (or one object). Mapped:
 *   "Name"       the preset to take (--name NAME; default the first of the list, and a note
 *                when the list holds more than one);
 *   "RGBPoints"  [x r g b ...] (4 numbers per point, x not decreasing, r g b in [0,1]): the
 *                colour curve, interpolated in RGB;
 *   "Points"     [x alpha midpoint sharpness ...] (4 per point, alpha, midpoint and sharpness
 *                in [0,1]): the opacity curve. VTK's midpoint m between two points puts the
 *                half-way opacity at the fraction m of the interval: with sharpness below 0.01
 *                (linear) that is one added point, exact; above 0.99 the segment is a step at
 *                that place, exact (two points at one value); between, VTK's Hermite curve is
 *                approximated by the linear one and a note says so. No "Points": ParaView's
 *                default opacity, 0 at the range's low end to 1 at its high end (a note says
 *                so).
 * Ignored, with a note on stderr: "ColorSpace" other than RGB (Diverging, Lab, HSV, ...: qvr
 * interpolates RGB), "IndexedColors"/"Annotations" (categorical maps), "UseLogScale". Ignored
 * silently (they do not change a volume rendering): "NanColor", "Creator", "DefaultMap", ...
 *
 * 3D Slicer (presets.xml of the Volume Rendering module, or a saved scene's volume property,
 * read with expat): <VolumeProperty .../> elements anywhere in the file. Mapped:
 *   name            the preset to take (--name NAME; default the first, note when several);
 *   colorTransfer   "N x r g b x r g b ..." (N: the count of numbers that follow, a multiple
 *                   of 4): the colour curve;
 *   scalarOpacity   "N x a x a ..." (N a multiple of 2): the opacity curve;
 *   effectiveRange  "LO HI": the default range (without it, the extent of both curves).
 * Ignored, with a note: gradientOpacity unless it is 1 everywhere (qvr's 1D TF has no gradient
 * term; a 2D TF, tf/tf2d.h, can express one), shade="1" (the note names the --shade options with
 * the preset's ambient, diffuse, specular and specularPower), interpolation="0" (nearest). Ignored
 * silently: selected, hideFromEditors, userTags, id, ...
 *
 * Opacity is taken as opacity per unit distance, as both programs define it with their own unit
 * distance (ParaView's Scalar Opacity Unit Distance, Slicer's the volume's spacing): qvr's
 * --unit-distance plays that part. Values map linearly from the preset's range (--range LO,HI
 * overrides it) onto the core's 0..M (tf/presets.h); curves are clipped to the range.
 */
#ifndef QVR_HOST_TF_IMPORT_H
#define QVR_HOST_TF_IMPORT_H

#include <stddef.h>

#include "tf/presets.h"

#define TF_IMPORT_MAX_NOTES 16
#define TF_IMPORT_NOTE_LEN 300

typedef struct {
    char format[16];           /* "ParaView" or "3D Slicer" */
    char name[256];            /* the preset's name */
    tf_colour_point *colour;   /* malloc'd */
    size_t ncolour;
    tf_alpha_point *alpha;     /* malloc'd */
    size_t nalpha;
    double lo, hi;             /* the preset's own range (lo < hi) */
    size_t nnotes;             /* what was ignored or approximated, one line each */
    char notes[TF_IMPORT_MAX_NOTES][TF_IMPORT_NOTE_LEN];
} tf_import;

/** Reads the preset name (NULL: the first) of a ParaView JSON or Slicer XML file into *out
 *  (zeroed first). 0, or -1 with one line naming the file and the problem in err (*out freed). */
int tf_import_file(const char *path, const char *name, tf_import *out, char *err, size_t errlen);
int tf_import_paraview(const char *path, const char *buf, size_t len, const char *name,
                       tf_import *out, char *err, size_t errlen);
int tf_import_slicer(const char *path, const char *buf, size_t len, const char *name,
                     tf_import *out, char *err, size_t errlen);

/** Adds a note (printf; silently dropped past TF_IMPORT_MAX_NOTES). */
void tf_import_note(tf_import *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/** Frees the curves; safe on a zeroed struct. */
void tf_import_free(tf_import *t);

#endif
