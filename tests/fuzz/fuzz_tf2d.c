/*
 * fuzz_tf2d.c - libFuzzer harness: the 2D transfer-function file parser (tf/tf2d.c) through
 * tf2d_load, as --tf2d FILE. Byte 0 picks the voxel type (even: u8, odd: u16: the value range);
 * the rest is the file.
 *
 * Checks: the error contract; on success gmag-max within (0, 65536] in UQ24.8 (1..2^24), and
 * every node of the table written: the table is loaded twice, into a buffer of zeroes and one of
 * 0xffff, and the two must agree (tf2d.h: tf2d_load fills rgba). The table is malloc'd at its
 * exact size, so a write past it is an ASan report.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

#include "tf/tf2d.h"

static int load(const char *path, qvr_voxel_type type, uint16_t *rgba, uint16_t poison,
                uint32_t *gmax)
{
    for (size_t i = 0; i < TF2D_TABLE_VALUES; i++)
        rgba[i] = poison;
    char err[512];
    memset(err, 0x7f, sizeof err);
    *gmax = 0;
    int rc = tf2d_load(path, type, rgba, gmax, err, sizeof err);
    fuzz_check_err("tf2d_load", rc, err, sizeof err);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    qvr_voxel_type type = (data[0] & 1) ? QVR_VOXEL_U16 : QVR_VOXEL_U8;
    fuzz_reset();
    char file[4096 + 256];
    snprintf(file, sizeof file, "%s", fuzz_write("in.tf2d", data + 1, size - 1));
    uint16_t *a = malloc(TF2D_TABLE_VALUES * sizeof *a);
    uint16_t *b = malloc(TF2D_TABLE_VALUES * sizeof *b);
    if (!a || !b)
        abort();
    uint32_t ga, gb;
    int rc = load(file, type, a, 0x0000, &ga);
    if (rc == 0) {
        if (ga < 1 || ga > 65536u * 256u)
            fuzz_fail("tf2d_load", "gmag-max %u (UQ24.8) outside 1..%u", ga, 65536u * 256u);
        if (load(file, type, b, 0xffff, &gb) != 0 || gb != ga)
            fuzz_fail("tf2d_load", "a second load of the same file differs");
        for (size_t i = 0; i < TF2D_TABLE_VALUES; i++)
            if (a[i] != b[i])
                fuzz_fail("tf2d_load", "table value %zu (node %zu, channel %zu) not written", i,
                          i / 4, i % 4);
    }
    free(a);
    free(b);
    return 0;
}
