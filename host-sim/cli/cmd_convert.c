/*
 * cmd_convert.c - `qvr convert IN OUT`: any volume the loaders read, windowed into the core's
 * types, optionally cropped and resampled (io/resample.h), written as .raw or .nrrd/.nhdr
 * (io/volume_write.h).
 */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "io/resample.h"
#include "io/volume_write.h"

const char convert_usage[] =
    "qvr convert IN OUT [volume options] [reshaping options]\n"
    "  Reads IN (any format qvr reads; raw with --dims), maps it into the core's voxel types\n"
    "  (u8 stays u8, u16 stays u16, everything else is windowed to u16), reshapes it and writes\n"
    "  OUT, chosen by its ending:\n"
    "    .raw    the voxels as the core takes them: x fastest, u8 or u16 little-endian, no header\n"
    "    .nrrd   NRRD (Teem) with type, sizes, spacings, and key/values qvr_source, qvr_window\n"
    "    .nhdr   the same as a detached header, with the data in STEM.raw beside it\n"
    "  Order: load and window, --spacing, crop, resample, --to-u16. OUT is written under a\n"
    "  temporary name and renamed; an OUT that exists and is not a regular file is refused.\n"
    VIO_VOLUME_OPTIONS_USAGE VIO_SHAPE_USAGE;

/* The options both convert and export-c take: the volume and reshaping options. */
static int parse_common(cli_volume_args *va, vio_shape_opts *so, int argc, char **argv, int *i,
                        char *err, size_t errlen)
{
    int r = cli_parse_volume_option(va, argc, argv, i, err, errlen);
    if (r != 0)
        return r;
    return vio_shape_parse_option(so, argc, argv, i, err, errlen);
}

static bool ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcmp(s + n - m, suffix);
}

int convert_main(int argc, char **argv)
{
    cli_volume_args va;
    vio_shape_opts so;
    cli_volume_defaults(&va);
    memset(&so, 0, sizeof so);
    const char *pos[2] = {NULL, NULL};
    int npos = 0;
    char err[1024];
    for (int i = 2; i < argc;) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(convert_usage, stdout);
            return 0;
        }
        int r = parse_common(&va, &so, argc, argv, &i, err, sizeof err);
        if (r < 0) {
            fprintf(stderr, "qvr convert: %s\n", err);
            return 2;
        }
        if (r > 0)
            continue;
        if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "qvr convert: unknown option %s (see qvr help convert)\n", a);
            return 2;
        }
        if (npos == 2) {
            fprintf(stderr, "qvr convert: unexpected argument %s: expected IN OUT\n", a);
            return 2;
        }
        pos[npos++] = a;
        i++;
    }
    if (npos < 2) {
        fprintf(stderr, "qvr convert: expected IN OUT (see qvr help convert)\n");
        return 2;
    }
    const char *in = pos[0], *out = pos[1];
    if (cli_volume_check(&va, err, sizeof err) != 0 || vio_shape_check(&so, err, sizeof err) != 0) {
        fprintf(stderr, "qvr convert: %s\n", err);
        return 2;
    }
    const bool raw = ends_with(out, ".raw"), nrrd = ends_with(out, ".nrrd") || ends_with(out, ".nhdr");
    if (!raw && !nrrd) {
        fprintf(stderr, "qvr convert: %s: the output must end in .raw, .nrrd or .nhdr\n", out);
        return 2;
    }
    if (vio_check_output(out, in, err, sizeof err) != 0) {
        fprintf(stderr, "qvr convert: %s\n", err);
        return 2;
    }
    vio_volume v;
    memset(&v, 0, sizeof v);
    if (vio_load(in, &va.load, &v, err, sizeof err) != 0) {
        fprintf(stderr, "qvr convert: %s\n", err);
        return 2;
    }
    if (va.have_spacing)
        memcpy(v.spacing, va.spacing, sizeof v.spacing);
    int rc = vio_shape_apply(&v, &so, err, sizeof err);
    if (rc == 0)
        rc = raw ? vio_write_raw(out, &v, err, sizeof err)
                 : vio_write_nrrd(out, &v, in, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "qvr convert: %s\n", err);
        vio_free(&v);
        return 2;
    }
    printf("%s: %ux%ux%u %s, spacing %.9g,%.9g,%.9g", out, v.dims[0], v.dims[1], v.dims[2],
           v.type == QVR_VOXEL_U8 ? "u8" : "u16", v.spacing[0], v.spacing[1], v.spacing[2]);
    if (v.windowed)
        printf(", window %.9g,%.9g", v.window_lo, v.window_hi);
    printf("\n");
    vio_free(&v);
    return 0;
}
