/*
 * qvrq.h - the quantity file (.qvrq, prefix qvrq_): Sabella's per-ray quantities of one image
 * (qvr_sabella_q records, src/qvr.h) with the method parameters needed to colour them again
 * without the volume (`qvr remap`).
 *
 * Format version 1, every field little-endian:
 *
 *   offset  size  field
 *        0     4  magic "QVRQ"
 *        4     4  u32 format version (1)
 *        8     4  u32 width  (1..QVR_MAX_IMAGE_DIM)
 *       12     4  u32 height (1..QVR_MAX_IMAGE_DIM)
 *       16     4  u32 record bytes (16)
 *       20     4  u32 voxel type of the volume (qvr_voxel_type: 0 u8, 1 u16; information)
 *       24     4  i32 sabella_gamma, Q16.16 (the core's range 0.1..8)
 *       28     4  i32 sabella_tau, Q16.16 (the core's range 66/65536..1000)
 *       32     4  i32 unit distance, Q16.16 smallest voxel spacings (cfg.unit_distance, its
 *                 default 0 written as 65536 = 1; 1/16..1024)
 *       36     4  u32 integration (qvr_integration)
 *       40     4  u32 order (qvr_order)
 *       44     4  u32 stop_all (0 or 1: cfg.sabella_stop_all)
 *       48     8  f64 2R, the longest chord, in unit distances (IEEE-754 binary64 bits as a
 *                 u64; information: D and C are fractions of it)
 *       56     4  u32 origin (0: qvr render, the core; 1: qvr reference, exact quantities
 *                 rounded to the record)
 *       60     4  u32 reserved, 0
 *       64  16 N  N = width * height records, rows top-down: u16 m, d, c, flags, u32 s, a
 *                 (qvr_sabella_q's fields in its order)
 *   64+16N     4  u32 CRC-32 (zlib's crc32, the IEEE polynomial) of bytes 0 .. 64+16N
 *
 * The file is exactly 68 + 16 N bytes. qvrq_load refuses anything else with one line naming
 * the problem and the allowed range (magic, version, record size, dims, size, CRC, every field's
 * range, and the flags: only QVR_SABELLA_Q_DENSITY and QVR_SABELLA_Q_STOPPED, STOPPED only
 * with DENSITY). Functions return 0, or -1 with ONE line (no newline) in err.
 */
#ifndef QVR_HOST_QVRQ_H
#define QVR_HOST_QVRQ_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "qvr.h"
#include "io/png_out.h"

#define QVRQ_VERSION 1u
#define QVRQ_HEADER_BYTES 64u
#define QVRQ_RECORD_BYTES 16u

enum { QVRQ_ORIGIN_CORE = 0, QVRQ_ORIGIN_REFERENCE = 1 };

typedef struct {
    uint32_t width, height;
    qvr_voxel_type voxel_type;
    qvr_q16 sabella_gamma, sabella_tau;
    qvr_q16 unit_distance;       /* never 0: the core's default 0 is stored as 65536 */
    qvr_integration integration;
    qvr_order order;
    bool stop_all;
    double two_r;                /* 2R in unit distances */
    uint32_t origin;             /* QVRQ_ORIGIN_* */
} qvrq_header;

/** The header of a rendering with cfg of volume vol (2R from the volume's extent, as the
 *  core's convention defines R), for origin. */
qvrq_header qvrq_header_of(const qvr_volume *vol, const qvr_render_config *cfg, uint32_t origin);

/** The file's bytes (68 + 16 width*height), malloc'd into *data, *len. -1 out of memory. */
int qvrq_encode(const qvrq_header *h, const qvr_sabella_q *records, uint8_t **data, size_t *len,
                char *err, size_t errlen);

/** qvrq_encode, then out_bytes_prepare (png_out.h): written to a temporary file, renamed into
 *  place by out_commit / out_commit_all, so a failed command destroys nothing. */
int qvrq_prepare(out_pending *p, const char *path, const qvrq_header *h,
                 const qvr_sabella_q *records, char *err, size_t errlen);

/** Checks and decodes a whole file image (len bytes at data; messages name the file as
 *  name). *records: malloc'd width*height native records (NULL when only the header is
 *  wanted: records may be NULL). */
int qvrq_decode(const uint8_t *data, size_t len, const char *name, qvrq_header *h,
                qvr_sabella_q **records, char *err, size_t errlen);

/** Reads path (a regular file) and qvrq_decode's it. */
int qvrq_load(const char *path, qvrq_header *h, qvr_sabella_q **records, char *err,
              size_t errlen);

#endif
