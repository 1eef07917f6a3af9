/*
 * resample.h - reshaping a loaded volume for `qvr convert` and `qvr export-c`: cropping (a box
 * or the automatic trim of empty borders), resampling to new voxel counts, widening u8 to u16.
 *
 * The order is fixed: load and window (volume_io.h), --spacing override, crop, resample, widen.
 *
 * Crop box x0,y0,z0,x1,y1,z1: inclusive-exclusive, voxel x is kept when x0 <= x < x1 (the same
 * for y and z); 0 <= x0 < x1 <= nx. The spacing is kept.
 *
 * Crop auto: the smallest box holding every voxel that is not empty; a border slab is trimmed
 * only when all its voxels are empty. Values are those after loading and windowing, before
 * resampling and --to-u16 (so a u8 volume widened later is judged on the u8 scale, with the TF
 * loaded for u8). Empty is
 *   --threshold V: the voxel value as the core sees it (after the window) is <= V;
 *   --tf FILE|PRESET: the core's own extinction table is zero at the voxel's value, i.e. the
 *     table entries floor(v / 2^s) and ceil(v / 2^s) both hold sigma = 0 (s = the core's value
 *     shift: 0 for u8, 16 - QVR_TF16_LOG2 for u16): exactly the rule qvr_set_tf uses to call a
 *     min-max block transparent, applied to a block holding the value v alone. The table is
 *     taken from the core itself (qvr_init + qvr_set_tf on a 2x2x2 volume of the same type).
 * No margin is kept: cells between the last empty and the first kept voxel are dropped with
 * the empty voxels (with a TF whose opacity rises right above the empty values they held a
 * little light). A volume where every voxel is empty is refused.
 *
 * Resample to X,Y,Z voxels (1..QVR_MAX_DIM each). Positions are cell-centred: input voxel a
 * covers [a, a+1) on its axis, output voxel i covers [i f, (i+1) f) with f = n_in / n_out. The
 * spacing becomes s * n_in / n_out, so the extent n * s of the voxels' cells is kept.
 *   box:  the area (volume) average of the input voxels over the output voxel's cell, each input
 *         voxel weighted by the length of its overlap on every axis; with integer weights
 *         w_a = |[i n_in, (i+1) n_in) n [a n_out, (a+1) n_out)| the result is
 *         floor((2 S + W) / (2 W)), S = sum of w v, W = n_in_x n_in_y n_in_z: the exact average
 *         rounded half up. For an integer factor F = n_in / n_out on every axis this is the mean
 *         of the F x F x F box rounded half up, (sum + F^3/2) / F^3 in integers (the removed
 *         tools/vol2c --downsample F, byte for byte).
 *   tent: trilinear interpolation at the output voxel's centre, which lies at the input
 *         coordinate x = ((2i + 1) n_in - n_out) / (2 n_out) (voxel centres at integers),
 *         clamped to [0, n_in - 1]; with x = x0 + p / d (d = 2 n_out, 0 <= p < d) the weights
 *         are d - p and p per axis, and the result is floor((2 S + W) / (2 W)) with W = d^3
 *         (per-axis d), i.e. the exact trilinear value rounded half up.
 * All sums are exact in 64-bit integers (S < 65536 * 2^36).
 *
 * Widen (--to-u16): u8 v becomes u16 257 v (255 -> 65535), after resampling.
 *
 * All functions return 0, or -1 with one line (no newline) in err; on failure the volume is
 * unchanged.
 */
#ifndef QVR_HOST_RESAMPLE_H
#define QVR_HOST_RESAMPLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "io/volume_io.h"

typedef enum { VIO_FILTER_BOX = 0, VIO_FILTER_TENT } vio_filter;
typedef enum { VIO_CROP_NONE = 0, VIO_CROP_BOX, VIO_CROP_AUTO } vio_crop_mode;

/** The reshaping options shared by convert and export-c. */
typedef struct {
    bool have_resample;
    uint32_t resample[3];
    bool have_filter;
    vio_filter filter;
    vio_crop_mode crop;
    uint32_t crop_box[6];        /* x0,y0,z0,x1,y1,z1 (inclusive-exclusive) */
    bool have_threshold;
    uint32_t threshold;          /* 0..65535, the value as the core sees it */
    const char *tf_spec;         /* --tf FILE|PRESET, NULL if not given */
    bool to_u16;
} vio_shape_opts;

/** Help lines for the options below, for the commands' usage texts. */
#define VIO_SHAPE_USAGE \
    "Reshaping (in this order, after loading and windowing):\n" \
    "  --crop x0,y0,z0,x1,y1,z1   keep voxels x0 <= x < x1 (and y, z): inclusive-exclusive\n" \
    "  --crop auto            trim the border slabs whose voxels are all empty, which needs one of\n" \
    "    --threshold V        empty = value <= V (0..65535, the value as the core sees it\n" \
    "                         after the window, before --to-u16)\n" \
    "    --tf FILE|PRESET     empty = zero extinction in the core's table for that TF\n" \
    "  --resample X,Y,Z       new voxel counts, 1..2048 each; the extent n*spacing is kept\n" \
    "  --filter box|tent      box: exact area average (default); tent: trilinear at the new\n" \
    "                         cell centres; both rounded half up\n" \
    "  --to-u16               widen u8 to u16 (v * 257), after resampling\n"
/** The volume options (cli/commands.h), one line each, for the commands' usage texts. */
#define VIO_VOLUME_OPTIONS_USAGE \
    "Volume options: --dims X,Y,Z, --type u8|u16le|u16be|i16le|i16be|f32le, --offset BYTES\n" \
    "  (a raw file), --spacing SX,SY,SZ (overrides the file's), --window LO,HI or\n" \
    "  --window-pct P1,P2 (physical values mapped onto the full u8/u16 range)\n"

/** Parses the option at argv[*i] (also --opt=value): 1 if it was one of --resample, --filter,
 *  --crop, --threshold, --tf, --to-u16 (*i advanced past it), 0 if not, -1 on a bad or missing
 *  value (one line in err). */
int vio_shape_parse_option(vio_shape_opts *o, int argc, char **argv, int *i, char *err,
                           size_t errlen);

/** After parsing: refuses the options that do not apply (--filter without --resample,
 *  --threshold/--tf without --crop auto, both --threshold and --tf, --crop auto without one). */
int vio_shape_check(const vio_shape_opts *o, char *err, size_t errlen);

/** Crops v to the box [b0, b1) per axis. */
int vio_crop(vio_volume *v, const uint32_t box[6], char *err, size_t errlen);

/** The auto-crop box of v (see the top of this file) under o's --threshold or --tf. */
int vio_content_box(const vio_volume *v, const vio_shape_opts *o, uint32_t box[6], char *err,
                    size_t errlen);

/** Resamples v to dims with the filter. */
int vio_resample(vio_volume *v, const uint32_t dims[3], vio_filter filter, char *err,
                 size_t errlen);

/** Widens a u8 volume to u16 (v * 257); a u16 volume is refused. */
int vio_widen_u16(vio_volume *v, char *err, size_t errlen);

/** Applies o to v in the documented order: crop, resample, widen. */
int vio_shape_apply(vio_volume *v, const vio_shape_opts *o, char *err, size_t errlen);

/** The largest voxel counts keeping the aspect ratio of dims whose bytes (bpv per voxel) are at
 *  most max_bytes: for m = max(dims) down to 1, d_a = max(1, round(dims_a m / max(dims))), the
 *  first that fits. -1 if not even 1,1,1 fits. */
int vio_fit_bytes(const uint32_t dims[3], size_t bpv, uint64_t max_bytes, uint32_t out[3]);

#endif
