/*
 * fuzz_nifti.c - libFuzzer harness: vio_read_nifti (io/nifti.c). An input starting with the gzip magic is
 * in.nii.gz; one holding FUZZ_SEPARATOR is the pair in.hdr + in.img; otherwise in.nii.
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
    if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) {
        fuzz_run_reader("vio_read_nifti", vio_read_nifti, fuzz_write("in.nii.gz", data, size));
    } else if (fuzz_split(data, size, &head, &head_size, &tail, &tail_size)) {
        fuzz_write("in.img", tail, tail_size);
        fuzz_run_reader("vio_read_nifti", vio_read_nifti, fuzz_write("in.hdr", head, head_size));
    } else {
        fuzz_run_reader("vio_read_nifti", vio_read_nifti, fuzz_write("in.nii", data, size));
    }
    return 0;
}
