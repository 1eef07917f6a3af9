/*
 * framecmp - compares one target's frame file with the x86-64 host's, pixel by pixel.
 * Usage: framecmp --ref HOST.raw --got TARGET.raw --width W --height H --bpp B
 *                 [--swap16] [--hash HEX16]
 *   --bpp     1, 3 (8-bit channels), 2, 8 (RGB565, RGBA16: 16-bit channels) or 16 (a Sabella
 *             record, qvr_sabella_q: four 16-bit fields, then two 32-bit ones)
 *   --swap16  the target's byte order differs from the host's, so its multi-byte fields (16-bit
 *             channels, native endian by the API; a record's 16- and 32-bit fields) are compared
 *             with their bytes reversed.
 *   --hash    the hash the target image printed: FNV-1a 64 of its pixels with every multi-byte
 *             field taken little-endian; checked against the file, so the frame's way home is
 *             verified too.
 * Prints one line: "identical" or what differs first (the first differing pixel as (x,y), the
 * target's value and the host's); exit status 0 identical, 1 different, 2 usage/input errors.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = malloc(cap);
    for (;;) {
        if (!buf)
            break;
        size_t r = fread(buf + n, 1, cap - n, f);
        n += r;
        if (n < cap)
            break;
        unsigned char *nb = realloc(buf, cap *= 2);
        if (!nb) {
            free(buf);
            buf = NULL;
        } else
            buf = nb;
    }
    fclose(f);
    *len = n;
    return buf;
}

/* Where byte i of a pixel of the target's frame is in the host's (little-endian) order: with
 * swap, bytes reverse within each 16-bit channel, and within a record's fields (bytes 0-7: four
 * 16-bit fields; 8-15: two 32-bit ones). */
static size_t host_index(size_t i, unsigned bpp, int swap)
{
    if (!swap)
        return i;
    if (bpp == 16) {
        size_t b = i % 16u;
        return i - b + (b < 8u ? b ^ 1u : b ^ 3u);
    }
    return i ^ 1u;
}

static void pixel_str(const unsigned char *p, unsigned bpp, int swap, char *out, size_t outlen)
{
    size_t k = 0;
    out[0] = '\0';
    if (bpp == 16) { /* m, d, c, flags; s, a */
        for (unsigned f = 0; f < 6; f++) {
            unsigned off = f < 4 ? 2u * f : 8u + 4u * (f - 4u), n = f < 4 ? 2u : 4u;
            unsigned long v = 0;
            for (unsigned j = 0; j < n; j++)
                v |= (unsigned long)p[host_index(off + j, bpp, swap)] << (8u * j);
            k += (size_t)snprintf(out + k, outlen - k, "%s%s=0x%0*lx", f ? "," : "",
                                  (const char *const[]){"m", "d", "c", "flags", "s", "a"}[f], (int)(2 * n), v);
        }
    } else if (bpp == 2 || bpp == 8) {
        for (unsigned i = 0; i < bpp; i += 2) {
            unsigned w = swap ? (unsigned)p[i] << 8 | p[i + 1] : (unsigned)p[i + 1] << 8 | p[i];
            k += (size_t)snprintf(out + k, outlen - k, "%s0x%04x", i ? "," : "", w);
        }
    } else {
        for (unsigned i = 0; i < bpp; i++)
            k += (size_t)snprintf(out + k, outlen - k, "%s%u", i ? "," : "", p[i]);
    }
}

int main(int argc, char **argv)
{
    const char *ref = NULL, *got = NULL, *hash = NULL;
    unsigned long w = 0, h = 0, bpp = 0;
    int swap = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--swap16")) {
            swap = 1;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "framecmp: %s needs a value\n", argv[i]);
            return 2;
        }
        const char *v = argv[++i];
        if (!strcmp(argv[i - 1], "--ref"))
            ref = v;
        else if (!strcmp(argv[i - 1], "--got"))
            got = v;
        else if (!strcmp(argv[i - 1], "--hash"))
            hash = v;
        else if (!strcmp(argv[i - 1], "--width"))
            w = strtoul(v, NULL, 10);
        else if (!strcmp(argv[i - 1], "--height"))
            h = strtoul(v, NULL, 10);
        else if (!strcmp(argv[i - 1], "--bpp"))
            bpp = strtoul(v, NULL, 10);
        else {
            fprintf(stderr, "framecmp: unknown option %s\n", argv[i - 1]);
            return 2;
        }
    }
    if (!ref || !got || !w || !h || !(bpp == 1 || bpp == 2 || bpp == 3 || bpp == 8 || bpp == 16)) {
        fprintf(stderr, "framecmp: usage: --ref F --got F --width W --height H --bpp 1|2|3|8|16 [--swap16] [--hash H]\n");
        return 2;
    }
    if (swap && bpp != 2 && bpp != 8 && bpp != 16)
        swap = 0; /* 8-bit channels have no byte order */
    size_t want = (size_t)w * h * bpp, nref, ngot;
    unsigned char *a = read_all(ref, &nref), *b = read_all(got, &ngot);
    if (!a) {
        printf("host frame %s unreadable: %s\n", ref, strerror(errno));
        return 1;
    }
    if (!b) {
        printf("frame file %s missing\n", got);
        return 1;
    }
    if (nref != want) {
        printf("host frame has %zu bytes, %lux%lux%lu = %zu expected\n", nref, w, h, bpp, want);
        return 1;
    }
    if (ngot != want) {
        printf("frame has %zu bytes, %lux%lux%lu = %zu expected\n", ngot, w, h, bpp, want);
        return 1;
    }
    if (hash) {
        uint64_t hv = 0xcbf29ce484222325ull;
        for (size_t i = 0; i < ngot; i++) /* little-endian field order: the low byte first (the
                                                host, the reference, is little-endian x86-64) */
            hv = (hv ^ b[host_index(i, (unsigned)bpp, swap)]) * 0x100000001b3ull;
        char hex[17];
        snprintf(hex, sizeof hex, "%016" PRIx64, hv);
        if (strcmp(hex, hash) != 0) {
            printf("frame file hash %s differs from the hash %s the image printed (transfer damaged)\n", hex, hash);
            return 1;
        }
    }
    for (size_t px = 0; px < (size_t)w * h; px++) {
        const unsigned char *pa = a + px * bpp, *pb = b + px * bpp;
        int differ = 0;
        for (unsigned long i = 0; i < bpp; i++)
            if (pa[i] != pb[host_index(i, (unsigned)bpp, swap)])
                differ = 1;
        if (differ) {
            char sa[128], sb[128];
            pixel_str(pa, (unsigned)bpp, 0, sa, sizeof sa);
            pixel_str(pb, (unsigned)bpp, swap, sb, sizeof sb);
            size_t ndiff = 0;
            for (size_t q = px; q < (size_t)w * h; q++)
                for (unsigned long i = 0; i < bpp; i++)
                    if (a[q * bpp + i] != b[q * bpp + host_index(i, (unsigned)bpp, swap)]) {
                        ndiff++;
                        break;
                    }
            printf("first differing pixel (%zu,%zu): target %s, host %s (%zu of %lu pixels differ)\n", px % w, px / w,
                   sb, sa, ndiff, w * h);
            return 1;
        }
    }
    printf("identical\n");
    free(a);
    free(b);
    return 0;
}
