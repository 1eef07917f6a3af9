/*
 * demo2raw - writes one of the host program's built-in demo volumes (host-sim/io/demo_volumes.c, the
 * very generator `qvr --demo NAME` uses) as a raw file, voxels x fastest, u16 little-endian.
 * Run once on the build host: tools/vol2c turns the file into the C array compiled into firmware,
 * so every target gets exactly the host program's voxels, whatever its floating point does.
 * Usage: demo2raw NAME OUT.raw   (prints "NX NY NZ u8|u16le" on stdout)
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/demo_volumes.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: demo2raw NAME OUT.raw (NAME: %s)\n", DEMO_NAMES);
        return 2;
    }
    vio_volume v;
    char err[256];
    if (demo_make(argv[1], &v, err, sizeof err) != 0) {
        fprintf(stderr, "demo2raw: %s\n", err);
        return 2;
    }
    size_t count = (size_t)v.dims[0] * v.dims[1] * v.dims[2];
    size_t bytes = count * (v.type == QVR_VOXEL_U16 ? 2 : 1);
    unsigned char *out = malloc(bytes);
    if (!out) {
        fprintf(stderr, "demo2raw: out of memory\n");
        return 1;
    }
    if (v.type == QVR_VOXEL_U16) {
        const uint16_t *p = v.voxels;
        for (size_t i = 0; i < count; i++) {
            out[2 * i] = (unsigned char)(p[i] & 0xFF);
            out[2 * i + 1] = (unsigned char)(p[i] >> 8);
        }
    } else {
        memcpy(out, v.voxels, bytes);
    }
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", argv[2]) >= (int)sizeof tmp) {
        fprintf(stderr, "demo2raw: output path too long\n");
        return 2;
    }
    FILE *f = fopen(tmp, "wb");
    if (!f || fwrite(out, 1, bytes, f) != bytes || fclose(f) != 0 || rename(tmp, argv[2]) != 0) {
        fprintf(stderr, "demo2raw: cannot write %s: %s\n", argv[2], strerror(errno));
        remove(tmp);
        return 1;
    }
    printf("%u %u %u %s\n", (unsigned)v.dims[0], (unsigned)v.dims[1], (unsigned)v.dims[2],
           v.type == QVR_VOXEL_U16 ? "u16le" : "u8");
    free(out);
    free(v.voxels);
    return 0;
}
