/*
 * fuzz_meta.c - libFuzzer harness: vio_read_meta (io/meta.c). An input holding FUZZ_SEPARATOR is a detached header
 * in.mhd plus data.raw (the seeds' "ElementDataFile = data.raw"); otherwise in.mha.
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
        fuzz_run_reader("vio_read_meta", vio_read_meta, fuzz_write("in.mhd", head, head_size));
    } else {
        fuzz_run_reader("vio_read_meta", vio_read_meta, fuzz_write("in.mha", data, size));
    }
    return 0;
}
