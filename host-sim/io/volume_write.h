/*
 * volume_write.h - writing a core-ready volume (vio_volume, u8 or u16) for `qvr convert` and
 * `qvr export-c`.
 *
 *  .raw          the voxels exactly as the core takes them: x fastest, u8, or u16 little-endian;
 *                no header.
 *  .nrrd/.nhdr   through Teem's nrrdSave: type uchar/ushort, 3 sizes, the spacings, raw
 *                encoding; key/values qvr_source (the input path), qvr_axes (the loader's
 *                axis statement: how the index axes were turned toward patient LPS+) and, when
 *                a window was applied, qvr_window (LO,HI in physical values), and comments.
 *                .nhdr is a detached header with its data in STEM.raw next to it.
 *  C source      OUT.c and OUT.h (see vio_write_c).
 *
 * Every file is written to a temporary name in the destination's folder and renamed over it, so
 * a failure leaves nothing behind and never a half-written file. A destination that exists and
 * is not a regular file (a device such as /dev/null, a folder, a FIFO) is refused.
 *
 * All functions return 0, or -1 with one line (no newline) in err.
 */
#ifndef QVR_HOST_VOLUME_WRITE_H
#define QVR_HOST_VOLUME_WRITE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "io/volume_io.h"

/** Refuses an output path: "-", one that exists and is not a regular file, or the same file as
 *  in (same device and inode, or the same path). */
int vio_check_output(const char *out, const char *in, char *err, size_t errlen);

/** Writes v as the raw voxels (u16 little-endian). */
int vio_write_raw(const char *path, const vio_volume *v, char *err, size_t errlen);

/** Writes v with Teem (.nrrd attached, .nhdr detached with STEM.raw); source names the input. */
int vio_write_nrrd(const char *path, const vio_volume *v, const char *source, char *err,
                   size_t errlen);

/** What export-c puts into the C files. */
typedef struct {
    const char *name;       /* a C identifier: NAME, NAME_voxels, NAME_name, NAME_block_minmax */
    const char *label;      /* the string of NAME_name (printable ASCII) */
    const char *source;     /* the input path, for the comment */
    bool blocks;            /* also NAME_block_minmax in the core's layout */
} vio_c_opts;

/** True if s is a C identifier (letter or _, then letters, digits, _; not a keyword of C99,
 *  C11 or C23), at most 200 chars. */
bool vio_is_c_identifier(const char *s);

/**
 * Writes c_path (ending in .c) and the header next to it (same stem, .h):
 *   const uint8_t|uint16_t NAME_voxels[nx*ny*nz]   the values, x fastest
 *   const qvr_volume NAME                          dims, type, Q16.16 spacing
 *                                                  floor(65536 s + 0.5) (rounded half up),
 *                                                  block_minmax = NAME_block_minmax or NULL
 *   const char NAME_name[]                         the label
 *   macros NAME_NX/NY/NZ, NAME_BYTES and, when windowed, NAME_WINDOW_LO/HI
 *   with blocks: const uint16_t NAME_block_minmax[2 * NAME_NBLK]: per min-max block, in the
 *   core's order (x fastest over the block grid), its min then max voxel value, exactly what
 *   qvr_init builds into qvr_context.block_minmax for QVR_BLOCK_LOG2 (the generated file
 *   #errors if compiled with another block size); NAME.block_minmax points at it, so qvr_init
 *   uses it in place (in flash) instead of building the blocks in working memory.
 * The volume must pass qvr_volume_check (checked here, refused otherwise).
 */
int vio_write_c(const char *c_path, const vio_volume *v, const vio_c_opts *o, char *err,
                size_t errlen);

/** The min-max blocks of v exactly as the core lays them out: nblk per axis and
 *  2 * nblk[0]*nblk[1]*nblk[2] values (malloc'd into *out). */
int vio_block_minmax(const vio_volume *v, uint32_t nblk[3], uint16_t **out, char *err,
                     size_t errlen);

#endif
