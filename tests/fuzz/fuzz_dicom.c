/*
 * fuzz_dicom.c - libFuzzer harness: vio_read_dicom (io/dicom_gdcm.cc) on a folder series/ of slices: the input
 * split at each FUZZ_SEPARATOR (at most 4 slices), slice1.dcm, slice2.dcm, ...
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *head, *tail;
    size_t head_size, tail_size;
    fuzz_reset();
    int slice = 1;
    for (;;) {
        int more = fuzz_split(data, size, &head, &head_size, &tail, &tail_size);
        char name[32];
        if (slice == 4)
            more = 0, head_size = size; /* the rest is the last slice */
        snprintf(name, sizeof name, "series/slice%d.dcm", slice++);
        fuzz_write(name, head, head_size);
        if (!more)
            break;
        data = tail, size = tail_size;
    }
    fuzz_run_reader("vio_read_dicom", vio_read_dicom, fuzz_path("series"));
    return 0;
}
