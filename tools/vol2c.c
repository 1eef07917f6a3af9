/*
 * vol2c - converts a raw volume file into a C source file that compiles the volume into firmware:
 *   static const uint8_t (or uint16_t) voxels[] = {...};
 *   const qvr_volume SYMBOL = {voxels, type, nx, ny, nz, {sx, sy, sz}};
 *   const char SYMBOL_name[] = "NAME";
 * The array holds voxel values, not bytes, so a u16 volume is in each target's native byte order
 * once compiled, as qvr_volume requires; every target gets the same values.
 *
 * Usage: vol2c --input FILE --dims X,Y,Z [--type u8|u16le|u16be] [--offset BYTES]
 *              [--spacing SX,SY,SZ] [--downsample F] [--to-u16] --name NAME --symbol SYMBOL -o OUT.c
 *   --downsample F  averages F x F x F boxes (rounded half up; a partial box at the far edge is
 *                   dropped), e.g. brainsmall.den 128x128x84 -> 64x64x42 with F = 2; the spacing
 *                   is multiplied by F.
 *   --to-u16        widens u8 input to u16 (v * 257, so 255 -> 65535), for u16 test scenes.
 * Spacing is given in decimal and written in Q16.16 (rounded). Exit status 2 on bad input, with
 * one line naming the problem; the output is written to a temporary name and renamed.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *prog = "vol2c";

static void die_usage(const char *msg, const char *arg)
{
    fprintf(stderr, "%s: %s%s%s\n", prog, msg, arg ? ": " : "", arg ? arg : "");
    exit(2);
}

static void parse_triple_u(const char *s, unsigned long out[3], const char *what)
{
    char *end;
    const char *p = s;
    for (int i = 0; i < 3; i++) {
        errno = 0;
        unsigned long v = strtoul(p, &end, 10);
        if (end == p || errno || v == 0 || v > 16384 || (i < 2 && *end != ',') || (i == 2 && *end))
            die_usage(what, s);
        out[i] = v;
        p = end + 1;
    }
}

static void parse_triple_d(const char *s, double out[3], const char *what)
{
    char *end;
    const char *p = s;
    for (int i = 0; i < 3; i++) {
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno || !(v > 0) || v > 10000 || (i < 2 && *end != ',') || (i == 2 && *end))
            die_usage(what, s);
        out[i] = v;
        p = end + 1;
    }
}

int main(int argc, char **argv)
{
    const char *input = NULL, *output = NULL, *name = NULL, *symbol = NULL, *type = "u8";
    unsigned long dims[3] = {0, 0, 0}, offset = 0, factor = 1;
    double spacing[3] = {1, 1, 1};
    int to_u16 = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--to-u16")) {
            to_u16 = 1;
            continue;
        }
        if (!v)
            die_usage("option needs a value", a);
        i++;
        char *end;
        if (!strcmp(a, "--input"))
            input = v;
        else if (!strcmp(a, "-o"))
            output = v;
        else if (!strcmp(a, "--name"))
            name = v;
        else if (!strcmp(a, "--symbol"))
            symbol = v;
        else if (!strcmp(a, "--type"))
            type = v;
        else if (!strcmp(a, "--dims"))
            parse_triple_u(v, dims, "--dims wants X,Y,Z, each 1..16384");
        else if (!strcmp(a, "--spacing"))
            parse_triple_d(v, spacing, "--spacing wants SX,SY,SZ, each in (0, 10000]");
        else if (!strcmp(a, "--offset")) {
            errno = 0;
            offset = strtoul(v, &end, 10);
            if (*end || end == v || errno)
                die_usage("--offset wants a byte count", v);
        } else if (!strcmp(a, "--downsample")) {
            errno = 0;
            factor = strtoul(v, &end, 10);
            if (*end || end == v || errno || factor < 1 || factor > 16)
                die_usage("--downsample wants an integer in [1, 16]", v);
        } else
            die_usage("unknown option", a);
    }
    if (!input || !output || !name || !symbol || !dims[0])
        die_usage("--input, --dims, --name, --symbol and -o are required", NULL);
    int in_bytes;
    int big = 0;
    if (!strcmp(type, "u8"))
        in_bytes = 1;
    else if (!strcmp(type, "u16le"))
        in_bytes = 2;
    else if (!strcmp(type, "u16be"))
        in_bytes = 2, big = 1;
    else
        die_usage("--type must be u8, u16le or u16be", type);
    for (const char *c = symbol; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || *c == '_' || (c > symbol && *c >= '0' && *c <= '9')))
            die_usage("--symbol must be a C identifier", symbol);
    for (const char *c = name; *c; c++)
        if (*c == '"' || *c == '\\' || *c < 32)
            die_usage("--name must not contain quotes, backslashes or control characters", name);

    size_t count = (size_t)dims[0] * dims[1] * dims[2];
    size_t need = count * (size_t)in_bytes;
    FILE *f = fopen(input, "rb");
    if (!f) {
        fprintf(stderr, "%s: cannot open %s: %s\n", prog, input, strerror(errno));
        return 2;
    }
    if (fseek(f, 0, SEEK_END) != 0) {
        fprintf(stderr, "%s: cannot seek %s\n", prog, input);
        return 2;
    }
    long fsize = ftell(f);
    if (fsize < 0 || (unsigned long)fsize < offset || (size_t)fsize - offset != need) {
        fprintf(stderr, "%s: %s has %ld bytes; offset %lu + %lux%lux%lu x %d bytes = %zu expected\n", prog, input,
                fsize, offset, dims[0], dims[1], dims[2], in_bytes, offset + need);
        return 2;
    }
    unsigned char *raw = malloc(need);
    uint32_t *vals = malloc(count * sizeof *vals);
    if (!raw || !vals) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 1;
    }
    if (fseek(f, (long)offset, SEEK_SET) != 0 || fread(raw, 1, need, f) != need) {
        fprintf(stderr, "%s: cannot read %s\n", prog, input);
        return 2;
    }
    fclose(f);
    for (size_t i = 0; i < count; i++) {
        if (in_bytes == 1)
            vals[i] = raw[i];
        else
            vals[i] = big ? (uint32_t)raw[2 * i] << 8 | raw[2 * i + 1] : (uint32_t)raw[2 * i + 1] << 8 | raw[2 * i];
    }
    unsigned long od[3];
    for (int a = 0; a < 3; a++) {
        od[a] = dims[a] / factor;
        if (od[a] == 0)
            die_usage("--downsample factor is larger than a dimension", NULL);
    }
    size_t ocount = (size_t)od[0] * od[1] * od[2];
    uint32_t *out = malloc(ocount * sizeof *out);
    if (!out) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 1;
    }
    uint64_t box = (uint64_t)factor * factor * factor;
    for (unsigned long k = 0; k < od[2]; k++)
        for (unsigned long j = 0; j < od[1]; j++)
            for (unsigned long i = 0; i < od[0]; i++) {
                uint64_t sum = 0;
                for (unsigned long c = 0; c < factor; c++)
                    for (unsigned long b = 0; b < factor; b++)
                        for (unsigned long a = 0; a < factor; a++)
                            sum += vals[(i * factor + a) + dims[0] * ((j * factor + b) + dims[1] * (k * factor + c))];
                out[i + od[0] * (j + od[1] * k)] = (uint32_t)((sum + box / 2) / box); /* round half up */
            }
    int out_u16 = in_bytes == 2 || to_u16;
    if (to_u16 && in_bytes == 1)
        for (size_t i = 0; i < ocount; i++)
            out[i] *= 257u;

    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", output) >= (int)sizeof tmp)
        die_usage("output path too long", output);
    FILE *o = fopen(tmp, "w");
    if (!o) {
        fprintf(stderr, "%s: cannot create %s: %s\n", prog, tmp, strerror(errno));
        return 1;
    }
    fprintf(o, "/* Generated by tools/vol2c from %s: do not edit. */\n", input);
    fprintf(o, "#include <stdint.h>\n#include \"qvr.h\"\n\n");
    fprintf(o, "/* %s: %lux%lux%lu %s voxels, x fastest. */\n", name, od[0], od[1], od[2], out_u16 ? "u16" : "u8");
    fprintf(o, "static const %s voxels[%zu] = {\n", out_u16 ? "uint16_t" : "uint8_t", ocount);
    for (size_t i = 0; i < ocount; i++)
        fprintf(o, "%" PRIu32 "%s", out[i], i + 1 == ocount ? "\n" : (i % 24 == 23 ? ",\n" : ","));
    fprintf(o, "};\n\n");
    int32_t q[3];
    for (int a = 0; a < 3; a++)
        q[a] = (int32_t)floor(spacing[a] * (double)factor * 65536.0 + 0.5);
    fprintf(o, "const qvr_volume %s = {voxels, %s, %luu, %luu, %luu, {%" PRId32 ", %" PRId32 ", %" PRId32 "}};\n",
            symbol, out_u16 ? "QVR_VOXEL_U16" : "QVR_VOXEL_U8", od[0], od[1], od[2], q[0], q[1], q[2]);
    fprintf(o, "const char %s_name[] = \"%s\";\n", symbol, name);
    if (fclose(o) != 0 || rename(tmp, output) != 0) {
        fprintf(stderr, "%s: cannot write %s: %s\n", prog, output, strerror(errno));
        remove(tmp);
        return 1;
    }
    free(raw);
    free(vals);
    free(out);
    return 0;
}
