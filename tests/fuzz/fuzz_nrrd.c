/*
 * fuzz_nrrd.c - libFuzzer harness: vio_read_nrrd (io/nrrd.c). An input holding FUZZ_SEPARATOR is a detached header
 * in.nhdr plus its data file data.raw (the seeds' "data file: data.raw"); otherwise in.nrrd.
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
    if (fuzz_split(data, size, &head, &head_size, &tail, &tail_size)) {
        fuzz_write("data.raw", tail, tail_size);
        fuzz_run_reader("vio_read_nrrd", vio_read_nrrd, fuzz_write("in.nhdr", head, head_size));
    } else {
        fuzz_run_reader("vio_read_nrrd", vio_read_nrrd, fuzz_write("in.nrrd", data, size));
    }
    return 0;
}
