/*
 * animate.h - frame k of an animation of a scene, for `qvr stream`.
 *
 * An animation has a period of P frames (P >= 1); frame k shows phase p = k mod P, so a stream of
 * any length loops seamlessly or restarts at p = 0. Every quantity is computed in integers from
 * (p, P), so frame k is the same on every machine and in every run (the V4L2 test relies on this:
 * the guest's frame k must equal the host's frame k byte for byte).
 *
 *  orbit     the camera azimuth advances 360/P degrees per frame:
 *              azimuth(p) = azimuth0 + floor(360 * 65536 * p / P) / 65536 (Q16.16 degrees),
 *            elevation, distance and the rest as given. One full turn per period.
 *  tf-sweep  the transfer function slides along the value axis, from half the value range down
 *            to half the range up, one sweep per period (a sawtooth):
 *              shift(p) = -M/2 + floor(M * p / P), M = 255 (u8) or 65535 (u16), in UQ24.8 units
 *              (so M*256 and shift are computed at 1/256 resolution),
 *            and TF'(v) = TF(v - shift), the TF's own meaning (piecewise linear, constant beyond
 *            its end points) kept exactly: points moved outside [0, M] are replaced by the exact
 *            value of TF' at 0 and at M, interpolated (rounded to nearest) between its points.
 *            Needs at most QVR_MAX_TF_POINTS - 2 points.
 *  slice     a slab of the volume, T = max(1, nz/4) voxel layers thick (perpendicular to z, the
 *            camera's up axis), moves from the bottom to the top once per period (a sawtooth):
 *              first layer z0(p) = floor((nz - T + 1) * p / P),
 *            voxels outside layers [z0, z0 + T) are set to 0, which every preset TF maps to
 *            opacity 0 (a user TF that makes 0 opaque shows the cut-away part as value 0).
 *            When P > nz - T + 1, consecutive frames can show the same slab.
 *  none      every frame is the scene as given.
 *
 * The mapping animations (--method sabella --map mdi|mci) change only the colour mapping, so
 * qvr stream casts the rays once into a quantity buffer and re-maps it per frame
 * (qvr_sabella_remap). Each is a triangle wave of period P that starts (p = 0) and ends at the
 * mapping as given, with t(p) = min(2p, 2P - 2p) in [0, P]:
 *  hue       the hue pair (H0, H1) of --hue turns around the colour wheel as far as it stays in
 *            [0, 360]: with lo = min(H0, H1), U = 360 - max(H0, H1) (Q16.16 degrees) and
 *            L = 2 (U + lo), the shift at s = floor(L p / P) is s up to U, then back down to
 *            -lo, then up to 0 again; both hues move by it. A pair spanning all of 0..360 has
 *            no room (refused).
 *  sat       the top X1 of --sat-range moves towards X0 and back: X1'(p) = X1 -
 *            floor(15 (X1 - X0) t(p) / (16 P)) (Q16.16), so at p = P/2 the fog is 16 times
 *            nearer;
 *  val       the top I1 of --val-range likewise, so the image brightens up to 16 times.
 * X1' - X0 stays at least (X1 - X0)/16 > 0: every frame's mapping is valid.
 */
#ifndef QVR_HOST_ANIMATE_H
#define QVR_HOST_ANIMATE_H

#include <stddef.h>
#include <stdint.h>

#include "render/scene.h"

typedef enum {
    ANIM_NONE = 0,
    ANIM_ORBIT,
    ANIM_TF_SWEEP,
    ANIM_SLICE,
    ANIM_MAP_HUE,
    ANIM_MAP_SAT,
    ANIM_MAP_VAL
} anim_kind;

#define ANIM_NAMES "orbit, tf-sweep, slice, none, hue, sat, val"

/** What anim_frame changes (anim_changes): the camera, the TF, the voxels, the mapping. */
enum { ANIM_CHANGES_CAMERA = 1, ANIM_CHANGES_TF = 2, ANIM_CHANGES_VOXELS = 3,
       ANIM_CHANGES_MAPPING = 4 };

/** Parses an --animate name; 0, or -1 for an unknown one. */
int anim_parse(const char *name, anim_kind *out);

/** The name of a kind. */
const char *anim_name(anim_kind k);

typedef struct {
    anim_kind kind;
    uint32_t period;
    void *slab_voxels;   /* slice: per-frame voxel copy, owned */
    size_t voxel_bytes;
} anim_state;

/** Prepares an animation of base with the given period (>= 1); 0, or -1 with one line in err
 *  (a mapping animation needs base->cfg.sabella_map). */
int anim_init(anim_state *a, const scene_desc *base, anim_kind kind, uint32_t period, char *err,
              size_t errlen);

/**
 * Writes frame k of the animation into *frame: a copy of *base with the animated fields changed.
 * frame->voxel_storage is NULL (the frame owns nothing; do not scene_free it); for slice,
 * frame->vol.voxels points into the state's slab copy, valid until the next call; for a mapping
 * animation, frame->cfg.sabella_mapping points at frame->sabella_mapping (so the frame must
 * not be copied before use without re-pointing it).
 */
void anim_frame(anim_state *a, const scene_desc *base, uint64_t k, scene_desc *frame);

/** What anim_frame changes for this kind: 0 nothing, else an ANIM_CHANGES_*. */
int anim_changes(anim_kind kind);

/** Frees the state. */
void anim_free(anim_state *a);

/** TF'(v) = TF(v - shift) restricted to [0, vmax] exactly as above (exposed for the tests);
 *  out holds n + 2 points; returns the number written. */
size_t anim_shift_tf(const qvr_tf_point *tf, size_t n, int64_t shift, uint32_t vmax,
                     qvr_tf_point *out);

#endif
