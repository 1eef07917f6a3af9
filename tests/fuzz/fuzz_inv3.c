/*
 * fuzz_inv3.c - libFuzzer harness: vio_read_inv3 (io/inv3.c), an InVesalius project (a gzipped tar of
 * main.plist and matrix.dat). An input starting with the gzip magic is written as in.inv3
 * unchanged; any other input is split at FUZZ_SEPARATOR into main.plist and matrix.dat, which
 * the harness packs into a tar (with correct header checksums, so that mutations reach the plist
 * and the data instead of dying in the tar checksum) under the folder proj/ as InVesalius does,
 * then gzips.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

/* Appends one ustar member (name, size bytes) to buf at *len; buf has room. */
static void tar_member(uint8_t *buf, size_t *len, const char *name, const uint8_t *data,
                       size_t size)
{
    uint8_t *h = buf + *len;
    memset(h, 0, 512);
    snprintf((char *)h, 100, "%s", name);
    memcpy(h + 100, "0000644", 8);            /* mode */
    memcpy(h + 108, "0000000", 8);            /* uid */
    memcpy(h + 116, "0000000", 8);            /* gid */
    snprintf((char *)h + 124, 12, "%011llo", (unsigned long long)size);
    memcpy(h + 136, "00000000000", 12);       /* mtime */
    h[156] = '0';                             /* a regular file */
    memcpy(h + 257, "ustar", 6);
    memcpy(h + 263, "00", 2);
    memset(h + 148, ' ', 8);                  /* the checksum counts its own field as spaces */
    unsigned sum = 0;
    for (int i = 0; i < 512; i++)
        sum += h[i];
    snprintf((char *)h + 148, 8, "%06o", sum);
    h[155] = ' ';
    *len += 512;
    memcpy(buf + *len, data, size);
    memset(buf + *len + size, 0, (512 - size % 512) % 512);
    *len += (size + 511) / 512 * 512;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_reset();
    if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) {
        fuzz_run_reader("vio_read_inv3", vio_read_inv3, fuzz_write("in.inv3", data, size));
        return 0;
    }
    const uint8_t *plist, *matrix;
    size_t plist_size, matrix_size;
    fuzz_split(data, size, &plist, &plist_size, &matrix, &matrix_size);
    /* Two members of at most size bytes each, their headers, padding and the two zero blocks. */
    uint8_t *tar = malloc(size + 4 * 512 + 2 * 512);
    if (!tar)
        abort();
    size_t len = 0;
    tar_member(tar, &len, "proj/main.plist", plist, plist_size);
    tar_member(tar, &len, "proj/matrix.dat", matrix, matrix_size);
    memset(tar + len, 0, 1024);
    len += 1024;
    uint8_t *gz;
    size_t gz_size;
    fuzz_gzip(tar, len, &gz, &gz_size);
    free(tar);
    const char *path = fuzz_write("in.inv3", gz, gz_size);
    free(gz);
    fuzz_run_reader("vio_read_inv3", vio_read_inv3, path);
    return 0;
}
