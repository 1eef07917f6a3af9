/*
 * fuzz_raw.c - libFuzzer harness: a raw volume through vio_load (--volume FILE --dims --type --offset
 * [--window]) and vio_load_raw. The first 6 bytes are the options, the rest is the file:
 *   bytes 0-2  dims x, y, z: the low 6 bits (0..63; 0 is a bad dimension), or, with both top
 *              bits set, 2^(low 6 bits) (up to 2^63: the overflow checks);
 *   byte 3     --type: u8, u16le, u16be, i16le, i16be, f32le (byte % 6);
 *   byte 4     --offset 0..255;
 *   byte 5     window: bits 0-1 none / --window LO,HI / --window-pct P1,P2 / a reversed
 *              window; the other bits scale LO and HI.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 6)
        return 0;
    vio_load_opts o;
    memset(&o, 0, sizeof o);
    o.format = VIO_FMT_RAW;
    o.have_raw = true;
    for (int a = 0; a < 3; a++)
        o.raw.dims[a] = (data[a] & 0xC0) == 0xC0 ? 1ull << (data[a] & 0x3F) : data[a] & 0x3F;
    o.raw.type = (vio_raw_type)(data[3] % 6);
    o.raw.offset = data[4];
    double scale = (double)(data[5] >> 2);
    switch (data[5] & 3) {
    case 1: o.window.enabled = true; o.window.lo = -10 * scale; o.window.hi = 100 * scale + 1; break;
    case 2: o.window.percentile = true; o.window.pct_lo = scale / 2; o.window.pct_hi = 50 + scale / 2; break;
    case 3: o.window.enabled = true; o.window.lo = scale + 1; o.window.hi = scale; break;
    default: break;
    }
    fuzz_reset();
    char file[4096 + 256];
    snprintf(file, sizeof file, "%s", fuzz_write("in.raw", data + 6, size - 6));

    vio_volume v;
    memset(&v, 0, sizeof v);
    char err[512];
    memset(err, 0x7f, sizeof err);
    int rc = vio_load(file, &o, &v, err, sizeof err);
    fuzz_check_volume("vio_load(raw)", rc, &v, err, sizeof err);

    memset(&v, 0, sizeof v);
    memset(err, 0x7f, sizeof err);
    rc = vio_load_raw(file, &o.raw, &o.window, &v, err, sizeof err);
    fuzz_check_volume("vio_load_raw", rc, &v, err, sizeof err);
    return 0;
}
