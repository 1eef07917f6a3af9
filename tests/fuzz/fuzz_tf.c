/*
 * fuzz_tf.c - libFuzzer harness: the transfer-function file parser (io/tf.c) through tf_load, as --tf FILE.
 * Byte 0 picks the voxel type (even: u8, odd: u16: the value range); the rest is the file.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

#include "io/tf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    qvr_voxel_type type = (data[0] & 1) ? QVR_VOXEL_U16 : QVR_VOXEL_U8;
    fuzz_reset();
    char file[4096 + 256];
    snprintf(file, sizeof file, "%s", fuzz_write("tf.txt", data + 1, size - 1));
    qvr_tf_point pts[QVR_MAX_TF_POINTS + 1];
    size_t n = 0;
    char err[512];
    memset(err, 0x7f, sizeof err);
    int rc = tf_load(file, type, pts, &n, err, sizeof err);
    fuzz_check_err("tf_load", rc, err, sizeof err);
    if (rc == 0) {
        /* tf.h: 1..QVR_MAX_TF_POINTS points, values not decreasing, within the type's range
         * (UQ24.8), colours and alpha within [0,1] (UQ16.16). */
        if (n < 1 || n > QVR_MAX_TF_POINTS)
            fuzz_fail("tf_load", "%zu points, not 1..%d", n, QVR_MAX_TF_POINTS);
        for (size_t i = 0; i < n; i++) {
            if (i > 0 && pts[i].value < pts[i - 1].value)
                fuzz_fail("tf_load", "point %zu decreases", i);
            uint32_t vmax = (type == QVR_VOXEL_U16 ? 65535u : 255u) << 8;
            if (pts[i].value > vmax)
                fuzz_fail("tf_load", "point %zu value %u above %u", i, pts[i].value, vmax);
            if (pts[i].r > 65536 || pts[i].g > 65536 || pts[i].b > 65536 || pts[i].a > 65536)
                fuzz_fail("tf_load", "point %zu has a component above 1", i);
        }
    }
    return 0;
}
