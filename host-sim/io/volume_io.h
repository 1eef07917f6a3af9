/*
 * volume_io.h - loading volumes for the host program: raw files (described on the command line)
 * and NRRD files (through Teem, the reference NRRD implementation), and windowing.
 *
 * Data-type mapping (what the core sees):
 *  - u8 stays u8. With a window LO,HI it is mapped to 0..255.
 *  - u16 stays u16. With a window LO,HI it is mapped to 0..65535.
 *  - every other type (raw i16le/i16be/f32le; NRRD signed char, short, int, uint, long long,
 *    unsigned long long, float, double) is windowed to u16 0..65535; the default window is the
 *    data's min..max.
 *  Window mapping: out = floor((v - LO) * M / (HI - LO) + 0.5) (round half up), clamped to
 *  [0, M] (M = 255 or 65535). A volume whose default window is empty (all voxels equal) maps to 0.
 *  Floating-point data with NaN or infinite voxels is rejected.
 *
 * All functions return 0 on success, -1 on failure with ONE line (no newline) in err.
 */
#ifndef QVR_HOST_VOLUME_IO_H
#define QVR_HOST_VOLUME_IO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "io/vio_source.h"
#include "qvr.h"

/** Raw voxel types accepted by --type. */
typedef enum {
    VIO_U8 = 0,
    VIO_U16LE,
    VIO_U16BE,
    VIO_I16LE,
    VIO_I16BE,
    VIO_F32LE
} vio_raw_type;

/** Raw file description (--dims, --type, --offset). */
typedef struct {
    uint64_t dims[3];
    vio_raw_type type;
    uint64_t offset;   /* bytes skipped at the start of the file (a header) */
} vio_raw_params;

/** Optional window, in physical values (slope and intercept applied): --window LO,HI, or
 *  --window-pct P1,P2 (0 <= P1 < P2 <= 100: the P1-th and P2-th percentiles of the values);
 *  neither: the full range of the data (u8/u16 data without slope/intercept stay as stored). */
typedef struct {
    bool enabled;
    double lo, hi;
    bool percentile;
    double pct_lo, pct_hi;
} vio_window;

/** A loaded volume in the core's voxel types, x fastest. */
typedef struct {
    void *voxels;            /* malloc'd, nx*ny*nz voxels of type */
    qvr_voxel_type type;
    uint32_t dims[3];
    double spacing[3];       /* world units per voxel step, from the file header or 1 */
    bool spacing_from_file;  /* NRRD header gave spacings */
    bool windowed;           /* a window was applied */
    double window_lo, window_hi;
    vio_format format;       /* what it was read from (VIO_FMT_RAW for demos too) */
    char axes[48];           /* the axis statement of vio_orient */
} vio_volume;

/** How to open a volume file: a format (VIO_FMT_AUTO detects it), raw parameters when
 *  --dims/--type/--offset were given (then the file is raw), and the window. */
typedef struct {
    vio_format format;
    bool have_raw;
    vio_raw_params raw;
    vio_window window;
} vio_load_opts;

/** Detects the format of path (a folder: a DICOM series; else magic bytes, then extension)
 *  and reads it with its reader into out; o->have_raw forces raw. */
int vio_open(const char *path, const vio_load_opts *o, vio_source *out, char *err, size_t errlen);

/** Permutes and flips the index axes of an oriented source (has_orientation) so that they are
 *  the closest to patient LPS+ (x toward Left, y Posterior, z Superior), keeping the spacing
 *  with its axis; writes the resulting axis statement (e.g. "x=L y=P z=S (from R,A,S)") into
 *  axes. A source without orientation is left as stored ("x,y,z as stored"). */
int vio_orient(vio_source *s, char *axes, size_t axeslen, char *err, size_t errlen);

/** Windows a source into the core's types (the mapping at the top of this file). */
int vio_to_core(const vio_source *s, const vio_window *w, vio_volume *out, char *err,
                size_t errlen);

/** vio_open + vio_orient + vio_to_core: what --volume does. */
int vio_load(const char *path, const vio_load_opts *o, vio_volume *out, char *err, size_t errlen);

/** Parses a --type name; 0 on success. */
int vio_parse_type(const char *name, vio_raw_type *out);

/** Bytes per voxel of a raw type. */
size_t vio_type_bytes(vio_raw_type t);

/** True if the file starts with the NRRD magic "NRRD" (attached or detached header). */
bool vio_is_nrrd(const char *path);

/** Loads a raw file: its length minus offset must be exactly dims product x type size. */
int vio_load_raw(const char *path, const vio_raw_params *p, const vio_window *w, vio_volume *out,
                 char *err, size_t errlen);

/** Loads a NRRD file with Teem's nrrdLoad (every encoding, type and endianness Teem reads);
 *  1 to 3 axes (missing axes have size 1); spacing from the header (axis spacings or the
 *  lengths of the space directions), 1 where the header gives none. */
int vio_load_nrrd(const char *path, const vio_window *w, vio_volume *out, char *err,
                  size_t errlen);

/** Applies a window to a u8 or u16 volume in place (keeping its type). */
int vio_window_inplace(vio_volume *v, const vio_window *w, char *err, size_t errlen);

/** Frees the voxels; safe on a zeroed volume. */
void vio_free(vio_volume *v);

#endif
