/*
 * fuzz_den.c - libFuzzer harness: vio_read_den (io/den.c) on the input as in.den.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_reset();
    fuzz_run_reader("vio_read_den", vio_read_den, fuzz_write("in.den", data, size));
    return 0;
}
