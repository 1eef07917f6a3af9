/*
 * dump_export.c - links one generated volume source (qvr export-c, or the old tools/vol2c
 * output) and prints what a port sees: `dims NX NY NZ type u8|u16 spacing QX QY QZ name LABEL`,
 * then writes the voxel values to argv[1] as u16 little-endian (u8 values widened), so two
 * generators' outputs compare with cmp whatever their text layout. Built by
 * tests/io/test-convert.sh with -DEXPORT_NAME=<symbol>.
 */
#include <stdint.h>
#include <stdio.h>

#include "qvr.h"

#ifndef EXPORT_NAME
#define EXPORT_NAME test_volume
#endif
#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)

extern const qvr_volume EXPORT_NAME;
extern const char CAT(EXPORT_NAME, _name)[];

int main(int argc, char **argv)
{
    const qvr_volume *v = &EXPORT_NAME;
    if (argc != 2) {
        fprintf(stderr, "usage: dump_export VALUES.u16\n");
        return 2;
    }
    printf("dims %u %u %u type %s spacing %ld %ld %ld name %s\n", (unsigned)v->nx, (unsigned)v->ny,
           (unsigned)v->nz, v->type == QVR_VOXEL_U8 ? "u8" : "u16", (long)v->spacing[0],
           (long)v->spacing[1], (long)v->spacing[2], CAT(EXPORT_NAME, _name));
    FILE *f = fopen(argv[1], "wb");
    if (!f)
        return 1;
    size_t n = (size_t)v->nx * v->ny * v->nz;
    for (size_t i = 0; i < n; i++) {
        unsigned val = v->type == QVR_VOXEL_U8 ? ((const uint8_t *)v->voxels)[i]
                                                : ((const uint16_t *)v->voxels)[i];
        fputc((int)(val & 0xFF), f);
        fputc((int)(val >> 8), f);
    }
    return fclose(f) == 0 ? 0 : 1;
}
