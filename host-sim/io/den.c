/*
 * den.c - VolPack's .den density files (Levoy's format, read by read_den() in VolPack's
 * examples/denfile.c), into a vio_source (vio_source.h).
 *
 * The 62-byte header, in the byte order of the machine that wrote it:
 *   short map_version (1; read as 0x0100 when the file's byte order is the other one)
 *   short orig_min[3], orig_max[3], orig_len[3]   the original data set
 *   short extr_min[3], extr_max[3], extr_len[3]   the part extracted from it
 *   short map_min[3], map_max[3], map_len[3]      this map: map_len are the dims, x fastest
 *   short map_warps
 *   int   map_length                              = map_len[0] * map_len[1] * map_len[2]
 * then map_length u8 densities. No spacing, no orientation. read_den() ignores bytes after
 * the densities; qvr refuses them, as for raw files, since they mean a wrong header.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "common/err_line.h"
#include "io/vio_source.h"
#include "qvr.h"

#define DEN_HEADER_BYTES 62

int vio_read_den(const char *path, vio_source *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    unsigned long long fsize = 0;
    FILE *f = vio_open_regular(path, &fsize, err, errlen);
    if (!f)
        return -1;
    uint8_t h[DEN_HEADER_BYTES];
    if (fread(h, 1, sizeof h, f) != sizeof h) {
        err_set(err, errlen, "%s: VolPack den: the file has %lld bytes, less than the %d-byte "
                "header", path, (long long)fsize, DEN_HEADER_BYTES);
        fclose(f);
        return -1;
    }
    bool big;
    if (h[0] == 1 && h[1] == 0)
        big = false;
    else if (h[0] == 0 && h[1] == 1)
        big = true;
    else {
        err_set(err, errlen, "%s: VolPack den: map_version is 0x%02x%02x, not 1 (not a density "
                "file)", path, h[0], h[1]);
        fclose(f);
        return -1;
    }
#define SHORT_AT(o) ((int16_t)(big ? (h[o] << 8 | h[(o) + 1]) : (h[(o) + 1] << 8 | h[o])))
    const int map_len[3] = {SHORT_AT(50), SHORT_AT(52), SHORT_AT(54)};
#undef SHORT_AT
    const uint32_t ul = big ? ((uint32_t)h[58] << 24 | (uint32_t)h[59] << 16 | (uint32_t)h[60] << 8 | h[61])
                            : ((uint32_t)h[61] << 24 | (uint32_t)h[60] << 16 | (uint32_t)h[59] << 8 | h[58]);
    const int32_t map_length = (int32_t)ul;
    for (int a = 0; a < 3; a++) {
        if (map_len[a] <= 0) {
            err_set(err, errlen, "%s: VolPack den: map_len %d,%d,%d: each must be 1..%d", path,
                    map_len[0], map_len[1], map_len[2], QVR_MAX_DIM);
            fclose(f);
            return -1;
        }
    }
    const uint64_t d[3] = {(uint64_t)map_len[0], (uint64_t)map_len[1], (uint64_t)map_len[2]};
    size_t n;
    if (vio_check_dims(path, d, VIO_S_U8, &n, err, errlen) != 0) {
        fclose(f);
        return -1;
    }
    if (map_length < 0 || (uint64_t)map_length != (uint64_t)n) {
        err_set(err, errlen, "%s: VolPack den: map_length %ld is not map_len %d x %d x %d = %zu "
                "(an inconsistent header)", path, (long)map_length, map_len[0], map_len[1],
                map_len[2], n);
        fclose(f);
        return -1;
    }
    const unsigned long long have = fsize - DEN_HEADER_BYTES;
    if (have != n) {
        err_set(err, errlen, "%s: VolPack den: %s: %zu densities after the %d-byte header "
                "expected, the file has %llu bytes after it", path,
                have < n ? "truncated" : "too long", n, DEN_HEADER_BYTES, have);
        fclose(f);
        return -1;
    }
    out->data = malloc(n);
    if (!out->data) {
        err_set(err, errlen, "%s: out of memory for %zu bytes of voxels", path, n);
        fclose(f);
        return -1;
    }
    if (fread(out->data, 1, n, f) != n) {
        err_set(err, errlen, "%s: read error (short read)", path);
        fclose(f);
        vio_source_free(out);
        return -1;
    }
    fclose(f);
    out->type = VIO_S_U8;
    memcpy(out->dims, d, sizeof d);
    for (int a = 0; a < 3; a++) {
        out->spacing[a] = 1.0;
        out->direction[a][a] = 1.0;
    }
    out->slope = 1.0;
    out->format = VIO_FMT_DEN;
    snprintf(out->note, sizeof out->note, "%s-endian header, map_version 1", big ? "big" : "little");
    return 0;
}
