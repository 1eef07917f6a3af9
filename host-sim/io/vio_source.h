/*
 * vio_source.h - the one loader interface of the host program: a volume as a file holds it
 * (vio_source), before orientation and windowing turn it into what the core takes (vio_volume,
 * volume_io.h). Every format reader fills a vio_source; nothing else about a format leaks out.
 *
 *   reader (io/<format>.c)  ->  vio_source  ->  vio_orient()  ->  vio_to_core(window)  ->  vio_volume
 *
 * Conventions every reader keeps:
 *  - samples are stored x fastest (index i), then y (j), then z (k), in the host's byte order,
 *    in the narrowest vio_sample_type that holds the file's type exactly;
 *  - value = slope * stored + intercept is the physical value (DICOM rescale, NIfTI scl_*,
 *    1 and 0 where the format has none); windows are given in physical values;
 *  - spacing[a] > 0 is the length of index axis a in world units (mm for medical formats);
 *  - when the file states an orientation, direction[a] is the unit world vector of index axis a
 *    in patient LPS+ coordinates (DICOM's frame: +x toward the patient's Left, +y Posterior,
 *    +z Superior; NIfTI's RAS+ is converted by negating x and y), origin the world position of
 *    voxel (0,0,0), and has_orientation is true; otherwise direction is the identity;
 *  - a reader refuses, before allocating, any header whose sample count or byte count overflows
 *    64 bits, exceeds VIO_MAX_BYTES, has a zero or negative dimension, or exceeds QVR_MAX_DIM
 *    per axis, naming the dims and the limit; data shorter than the header says is refused with
 *    the byte counts; float data holding NaN or infinities is refused with the first index.
 *
 * All functions return 0 on success, -1 on failure with ONE line (no newline) in err, and leave
 * the vio_source zeroed (nothing to free) on failure.
 */
#ifndef QVR_HOST_VIO_SOURCE_H
#define QVR_HOST_VIO_SOURCE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/** The largest volume a reader accepts: 8 GiB of samples (a 2048^3 u8 volume is 8 GiB). */
#define VIO_MAX_BYTES (8ull << 30)

/** Sample types a file may hold (after byte-swapping to host order). */
typedef enum {
    VIO_S_U8 = 0,
    VIO_S_I8,
    VIO_S_U16,
    VIO_S_I16,
    VIO_S_U32,
    VIO_S_I32,
    VIO_S_U64,
    VIO_S_I64,
    VIO_S_F32,
    VIO_S_F64
} vio_sample_type;

/** The formats `--volume`, `qvr info` and `qvr convert` recognise. */
typedef enum {
    VIO_FMT_AUTO = 0, /* detect from content, then extension; a folder is a DICOM series */
    VIO_FMT_RAW,      /* needs vio_raw_params (--dims, --type, --offset) */
    VIO_FMT_NRRD,
    VIO_FMT_NIFTI,    /* NIfTI-1 and NIfTI-2, .nii, .nii.gz, .hdr/.img */
    VIO_FMT_META,     /* MetaImage .mhd (detached) / .mha (attached), raw or zlib data */
    VIO_FMT_VTK,      /* VTK legacy STRUCTURED_POINTS, BINARY or ASCII */
    VIO_FMT_DICOM,    /* a folder of slices (or one multi-frame file) through GDCM */
    VIO_FMT_DEN,      /* VolPack .den */
    VIO_FMT_INV3,     /* InVesalius project: gzipped tar of main.plist and matrix.dat */
    VIO_FMT_COUNT
} vio_format;

typedef struct {
    void *data;                /* malloc'd, dims[0]*dims[1]*dims[2] samples of type */
    vio_sample_type type;
    uint64_t dims[3];          /* missing axes have size 1 */
    double spacing[3];         /* > 0, 1 where the file gives none */
    bool spacing_from_file;
    double slope, intercept;   /* value = slope * stored + intercept */
    bool has_orientation;
    double direction[3][3];    /* direction[a] = LPS+ unit vector of index axis a */
    double origin[3];          /* LPS+ position of voxel (0,0,0) */
    vio_format format;
    char note[96];             /* one line on what the reader found, e.g. "NIfTI-1, sform code 1" */
} vio_source;

/** Bytes per sample. */
size_t vio_sample_bytes(vio_sample_type t);

/** The name of a sample type ("u8", "i16", "f32", ...) and of a format ("NIfTI", ...). */
const char *vio_sample_name(vio_sample_type t);
const char *vio_format_name(vio_format f);

/** Sample i of s as a physical value (slope and intercept applied). */
double vio_source_value(const vio_source *s, size_t i);

/** Checks dims before allocation (zero, QVR_MAX_DIM per axis, 64-bit and VIO_MAX_BYTES
 *  overflow); what names the file. On success *count is the sample count. */
int vio_check_dims(const char *what, const uint64_t dims[3], vio_sample_type t, size_t *count,
                   char *err, size_t errlen);

/** FNV-1a 64 of the stored samples (not slope/intercept), each little-endian in its stored
 *  type, x fastest, in file index order: the checksum the real-file tests compare with values
 *  computed once by an independent reader (tools/io/). */
uint64_t vio_source_fnv1a(const vio_source *s);

/** Opens path for reading if it is a regular file, with its size in *size (bytes); NULL with
 *  "PATH: cannot open: REASON" or "PATH: not a regular file" in err. */
FILE *vio_open_regular(const char *path, unsigned long long *size, char *err, size_t errlen);

/** Reverses the byte order of n samples of w bytes each, in place (big-endian files). */
void vio_swap_bytes(uint8_t *p, size_t n, size_t w);

/** Reads one line of a text header (MetaImage, VTK legacy) into buf (cap bytes): the newline
 *  and trailing blanks and CR stripped, other control characters but tab made '?' so that a
 *  message quoting the line stays one line. Returns 1, 0 at the end of the file, -1 for a line
 *  of cap - 1 bytes or more or one holding a NUL byte. */
int vio_read_header_line(FILE *f, char *buf, size_t cap);

/** Frees the samples; safe on a zeroed source. */
void vio_source_free(vio_source *s);

/* ---- the readers: one per format, each in io/<format>.c (dicom through io/dicom_gdcm.cc) ---- */
int vio_read_nrrd(const char *path, vio_source *out, char *err, size_t errlen);
int vio_read_nifti(const char *path, vio_source *out, char *err, size_t errlen);
int vio_read_meta(const char *path, vio_source *out, char *err, size_t errlen);
int vio_read_vtk(const char *path, vio_source *out, char *err, size_t errlen);
int vio_read_dicom(const char *path, vio_source *out, char *err, size_t errlen);
int vio_read_den(const char *path, vio_source *out, char *err, size_t errlen);
int vio_read_inv3(const char *path, vio_source *out, char *err, size_t errlen);

#endif
