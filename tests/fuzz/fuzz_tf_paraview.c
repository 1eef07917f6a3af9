/*
 * fuzz_tf_paraview.c - libFuzzer harness: ParaView colour-map presets (tf/import_paraview.c,
 * json-c) through tf_import_file as `qvr tf import FILE.json`, then the conversion to control
 * points and the TF file written from them (fuzz_tf_import.h: the input's layout and the checks).
 * Byte 0: bit 0 u8/u16, bit 1 a --name line; then the JSON file.
 */
#include "fuzz_tf_import.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_tf_import_one("ParaView", data, size);
    return 0;
}
