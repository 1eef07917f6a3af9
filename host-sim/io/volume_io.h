/*
 * volume_io.h - loading volumes for the host program: format detection (vio_open), orientation
 * (vio_orient), windowing into the core's voxel types (vio_to_core), and the raw reader (files
 * described on the command line). The format readers are io/<format>.c (vio_source.h).
 *
 * Data-type mapping (what the core sees), on physical values v = slope * stored + intercept:
 *  - u8 without slope/intercept (1, 0) and without a window stays u8, byte for byte as stored.
 *  - u16 likewise stays u16 as stored.
 *  - u8 with a window, or with a slope/intercept, is mapped to u8 0..255; u16 likewise to u16
 *    0..65535 (the default window is then the physical min..max).
 *  - every other type (i8, i16, u32, i32, u64, i64, f32, f64) is windowed to u16 0..65535; the
 *    default window is the data's physical min..max.
 *  Window mapping: out = floor((v - LO) * M / (HI - LO) + 0.5) (round half up), clamped to
 *  [0, M] (M = 255 or 65535). A volume whose default window is empty (all voxels equal) maps to 0.
 *  --window-pct P1,P2: LO and HI are the P1-th and P2-th percentiles of the physical values by
 *  nearest rank (vio_percentiles); an empty percentile window (LO == HI) is refused.
 *  --window auto: LO and HI from vio_auto_window (the 0.5th and 99.5th percentiles, or the full
 *  range where those are equal); never refused for being empty (a constant volume maps to 0).
 *  Floating-point data with NaN or infinite voxels is rejected by every reader.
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

/** The largest spacing a reader accepts (world units per voxel step); the core's own limit
 *  (QVR_MAX_SPACING) is checked when a scene is made. */
#define VIO_MAX_SPACING 1e6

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
 *  --window-pct P1,P2 (0 <= P1 < P2 <= 100: the P1-th and P2-th percentiles of the values), or
 *  --window auto (enabled and automatic: vio_auto_window); none: the full range of the data
 *  (u8/u16 data without slope/intercept stay as stored). */
typedef struct {
    bool enabled;
    double lo, hi;
    bool automatic;   /* --window auto (with enabled): lo, hi are taken from vio_auto_window */
    bool percentile;
    double pct_lo, pct_hi;
} vio_window;

/** --window auto: the VIO_AUTO_PCT_LO-th and VIO_AUTO_PCT_HI-th percentiles (nearest rank) of
 *  the physical values. 0.5 and 99.5 cut the sparse tails (noise, a few hot voxels: brainsmall,
 *  the u8 MRI head of values 0..202, has only 14 voxels above 164 and its 99.99th percentile is
 *  150) so that the bulk of the tissue fills the range: on brainsmall they give 0..117, so its
 *  maximum 202 maps to 255 (clamped with the brightest 0.5 % of the voxels) and its bright
 *  tissue 80..117 to 174..255; a gray-ramp MIP that peaked at about 0.2 grey peaks at 0.5 (the
 *  preset's opacity at 255). Windows nearer the maximum (99.9 %: 137; 99.99 %: 150) leave the
 *  MIP visibly darker. */
#define VIO_AUTO_PCT_LO 0.5
#define VIO_AUTO_PCT_HI 99.5

/** A loaded volume in the core's voxel types, x fastest. */
typedef struct {
    void *voxels;            /* malloc'd, nx*ny*nz voxels of type */
    qvr_voxel_type type;
    uint32_t dims[3];
    double spacing[3];       /* world units per voxel step, from the file header or 1 */
    bool spacing_from_file;  /* the file gave spacings */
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
 *  with its axis; writes the resulting axis statement (e.g. "x=L y=P z=S (stored R,A,S)") into
 *  axes. A source without orientation is left as stored ("x,y,z as stored"). The statement
 *  names the stored axes' directions, "(as stored)" when nothing moved, and ends in ", oblique"
 *  inside the parentheses when an axis is more than 0.8 degrees off its anatomical axis. */
int vio_orient(vio_source *s, char *axes, size_t axeslen, char *err, size_t errlen);

/** Windows a source into the core's types (the mapping at the top of this file). */
int vio_to_core(const vio_source *s, const vio_window *w, vio_volume *out, char *err,
                size_t errlen);

/** vio_open + vio_orient + vio_to_core: what --volume does. */
int vio_load(const char *path, const vio_load_opts *o, vio_volume *out, char *err, size_t errlen);

/** The P-th percentiles (0 <= P <= 100) of the physical values of s by nearest rank: the value
 *  of rank r = max(1, ceil(P / 100 * N)) (1-based) among the N values sorted ascending; P = 0 is
 *  the minimum, P = 100 the maximum. Exact for every type: a radix selection on order-keeping
 *  integer keys of the stored samples (16 bits per pass: one pass for 8/16-bit types, two for
 *  32-bit, four for 64-bit), so a 512^3 volume takes a few passes and 512 KiB of counters.
 *  out[i] for pct[i]; returns 0, or -1 (out of memory; one line in err). */
int vio_percentiles(const vio_source *s, const double *pct, size_t npct, double *out, char *err,
                    size_t errlen);

/** The window of --window auto: the VIO_AUTO_PCT_LO-th and VIO_AUTO_PCT_HI-th percentiles of
 *  the physical values of s (vio_percentiles); when they are equal (more than 99 % of the voxels
 *  share one value) the full range min..max instead (*from_range set), so that a sparse volume
 *  (a few vessels in empty space) keeps its structures. Both equal (a constant volume): lo == hi,
 *  which vio_to_core maps to 0 like the default window. 0, or -1 (out of memory; one line). */
int vio_auto_window(const vio_source *s, double *lo, double *hi, bool *from_range, char *err,
                    size_t errlen);

/** The physical min and max of s (NaN-free by the readers' contract). */
void vio_source_range(const vio_source *s, double *lo, double *hi);

/** For readers: refuses float samples that are NaN or infinite, naming the first index. */
int vio_check_finite(const char *what, const vio_source *s, char *err, size_t errlen);

/** For readers: refuses spacings that are not finite or not in (0, VIO_MAX_SPACING]. */
int vio_check_spacing(const char *what, const double spacing[3], char *err, size_t errlen);

/** Reads a raw file into a source (the --dims/--type/--offset description, exact byte count). */
int vio_read_raw(const char *path, const vio_raw_params *p, vio_source *out, char *err,
                 size_t errlen);

/** Parses a --type name; 0 on success. */
int vio_parse_type(const char *name, vio_raw_type *out);

/** Bytes per voxel of a raw type. */
size_t vio_type_bytes(vio_raw_type t);

/** True if the file starts with the NRRD magic "NRRD" (attached or detached header). */
bool vio_is_nrrd(const char *path);

/** Loads a raw file: its length minus offset must be exactly dims product x type size. */
int vio_load_raw(const char *path, const vio_raw_params *p, const vio_window *w, vio_volume *out,
                 char *err, size_t errlen);

/** Loads a NRRD file (vio_read_nrrd, then vio_orient and vio_to_core; kept until the CLI uses
 *  vio_load) with Teem's nrrdLoad (every encoding, type and endianness Teem reads);
 *  1 to 3 axes (missing axes have size 1); spacing from the header (axis spacings or the
 *  lengths of the space directions), 1 where the header gives none. */
int vio_load_nrrd(const char *path, const vio_window *w, vio_volume *out, char *err,
                  size_t errlen);

/** Applies a window to a u8 or u16 volume in place (keeping its type). */
int vio_window_inplace(vio_volume *v, const vio_window *w, char *err, size_t errlen);

/** Frees the voxels; safe on a zeroed volume. */
void vio_free(vio_volume *v);

#endif
