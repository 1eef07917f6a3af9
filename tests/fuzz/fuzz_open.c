/*
 * fuzz_open.c - libFuzzer harness: vio_open's detection (magic bytes, then extension) and the whole --volume
 * path (vio_open, vio_orient, vio_to_core). Byte 0 picks the file name (its extension: the
 * detection's fallback), the rest is the file.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

static const char *const names[] = {
    "in.nrrd", "in.nhdr", "in.nii", "in.nii.gz", "in.hdr", "in.mha", "in.mhd", "in.vtk",
    "in.den", "in.inv3", "in.dcm", "in.raw", "in", "in.txt", "IN.NII", "in.nii.gz.bak",
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    const char *name = names[data[0] % (sizeof names / sizeof names[0])];
    fuzz_reset();
    char file[4096 + 256];
    snprintf(file, sizeof file, "%s", fuzz_write(name, data + 1, size - 1));
    vio_load_opts o;
    memset(&o, 0, sizeof o);
    o.format = VIO_FMT_AUTO;
    vio_source s;
    memset(&s, 0, sizeof s);
    char err[512];
    memset(err, 0x7f, sizeof err);
    int rc = vio_open(file, &o, &s, err, sizeof err);
    /* vio_orient, vio_to_core and the checks, as after any reader. */
    fuzz_check_source("vio_open", rc, &s, err, sizeof err);
    return 0;
}
