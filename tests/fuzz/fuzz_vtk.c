/*
 * fuzz_vtk.c - libFuzzer harness: vio_read_vtk (io/vtk.c) on the input as in.vtk.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_reset();
    fuzz_run_reader("vio_read_vtk", vio_read_vtk, fuzz_write("in.vtk", data, size));
    return 0;
}
