/*
 * fuzz_common.h - what the libFuzzer harnesses of tests/fuzz/ share: a temporary folder per
 * process for the files the readers open (they take a path, not a buffer), splitting an input
 * into a header and a data file, and the checks of the loader contract (vio_source.h) that turn
 * a broken promise into a crash the fuzzer reports and saves.
 *
 * A contract check that fails prints "qvr-fuzz: CONTRACT: ..." on stderr and aborts, so
 * libFuzzer keeps the input like any crash. The checks are those a caller relies on: a failing
 * call leaves one non-empty line (no \n or \r) in err and nothing to free; a succeeding reader
 * leaves dims in 1..QVR_MAX_DIM, positive finite spacings, finite slope/intercept/orientation
 * and readable samples (the checksum reads every byte, so a short buffer is an ASan report).
 */
#ifndef QVR_FUZZ_COMMON_H
#define QVR_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "io/vio_source.h"
#include "io/volume_io.h"

/* The separator between a header file and its data file in an input (detached NRRD .nhdr,
 * MetaImage .mhd, NIfTI .hdr/.img; main.plist and matrix.dat for InVesalius). Seeds contain
 * it; the dictionaries name it so that mutations can insert it. */
#define FUZZ_SEPARATOR "\n--qvr-fuzz-data--\n"

/** The per-process temporary folder (created under $TMPDIR, default /tmp, on first use and
 *  removed at exit); files of the previous input are removed by fuzz_reset(). */
const char *fuzz_dir(void);

/** Removes every file and folder inside fuzz_dir() (each input starts from an empty folder). */
void fuzz_reset(void);

/** The path fuzz_dir()/name in a static buffer (valid until the next call). */
const char *fuzz_path(const char *name);

/** Writes size bytes to fuzz_dir()/name (creating the folders named by name's slashes);
 *  returns the full path (static buffer, as fuzz_path), aborts if the disk refuses. */
const char *fuzz_write(const char *name, const uint8_t *data, size_t size);

/** Splits data at the first FUZZ_SEPARATOR: 1 with head/tail set (separator excluded), or 0
 *  when there is none (head = data, tail empty). */
int fuzz_split(const uint8_t *data, size_t size, const uint8_t **head, size_t *head_size,
               const uint8_t **tail, size_t *tail_size);

/** gzip-compresses in into a malloc'd buffer (*out, *out_size); aborts on failure. */
void fuzz_gzip(const uint8_t *in, size_t size, uint8_t **out, size_t *out_size);

/** Checks the error contract: rc is 0 or -1, and after -1 err is one non-empty line. */
void fuzz_check_err(const char *what, int rc, const char *err, size_t errlen);

/** Checks a reader's result (rc, the source, err) against vio_source.h, then, on success,
 *  puts the source through vio_orient and vio_to_core (as --volume does) and frees it. */
void fuzz_check_source(const char *what, int rc, vio_source *s, const char *err, size_t errlen);

/** Checks a loaded core volume (dims, voxels readable) and frees it. */
void fuzz_check_volume(const char *what, int rc, vio_volume *v, const char *err, size_t errlen);

/** Aborts with "qvr-fuzz: CONTRACT: what: message". */
void fuzz_fail(const char *what, const char *fmt, ...) __attribute__((noreturn, format(printf, 2, 3)));

/* ---- running a reader on the current input ---------------------------------------------- */
typedef int (*fuzz_reader_fn)(const char *path, vio_source *out, char *err, size_t errlen);

/** Runs reader on path with a zeroed source and a poisoned err buffer, then
 *  fuzz_check_source(what, ...). */
void fuzz_run_reader(const char *what, fuzz_reader_fn reader, const char *path);

#endif
