/*
 * fuzz_nrrd_teem.c - libFuzzer harness: vio_load_nrrd (io/volume_io.c, Teem's nrrdLoad plus windowing to the
 * core's types), the NRRD path --volume took before the vio_source readers. Inputs as
 * fuzz_nrrd.c; the first byte picks no window / a window / a percentile window.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    vio_window w;
    memset(&w, 0, sizeof w);
    switch (data[0] % 3) {
    case 1: w.enabled = true; w.lo = (int8_t)data[0] * 8.0; w.hi = w.lo + 100.0; break;
    case 2: w.percentile = true; w.pct_lo = 1; w.pct_hi = 99; break;
    default: break;
    }
    data++, size--;
    const uint8_t *head, *tail;
    size_t head_size, tail_size;
    fuzz_reset();
    const char *path;
    if (fuzz_split(data, size, &head, &head_size, &tail, &tail_size)) {
        fuzz_write("data.raw", tail, tail_size);
        path = fuzz_write("in.nhdr", head, head_size);
    } else {
        path = fuzz_write("in.nrrd", data, size);
    }
    char file[4096 + 256];
    snprintf(file, sizeof file, "%s", path);
    (void)vio_is_nrrd(file);
    vio_volume v;
    memset(&v, 0, sizeof v);
    char err[512];
    memset(err, 0x7f, sizeof err);
    int rc = vio_load_nrrd(file, &w, &v, err, sizeof err);
    fuzz_check_volume("vio_load_nrrd", rc, &v, err, sizeof err);
    return 0;
}
