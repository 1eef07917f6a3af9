/*
 * fuzz_tf_slicer.c - libFuzzer harness: 3D Slicer volume-property presets (tf/import_slicer.c,
 * expat) through tf_import_file as `qvr tf import presets.xml`, then the conversion to control
 * points and the TF file written from them (fuzz_tf_import.h: the input's layout and the checks).
 * Byte 0: bit 0 u8/u16, bit 1 a --name line; then the XML file.
 */
#include "fuzz_tf_import.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_tf_import_one("3D Slicer", data, size);
    return 0;
}
