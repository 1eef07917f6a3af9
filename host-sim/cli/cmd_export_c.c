/*
 * cmd_export_c.c - `qvr export-c IN --name NAME -o OUT.c`: a volume as C source for firmware
 * (OUT.c and OUT.h; the layout is in io/volume_write.h), after the same loading and reshaping
 * as `qvr convert`.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "io/resample.h"
#include "io/volume_write.h"

const char export_c_usage[] =
    "qvr export-c IN --name NAME -o OUT.c [--label TEXT] [--max-bytes B] [--blocks]\n"
    "             [volume options] [reshaping options]\n"
    "  Writes OUT.c and OUT.h (same stem) compiling the volume into a program:\n"
    "    const uint8_t|uint16_t NAME_voxels[]   the voxel values (so any byte order is right)\n"
    "    const qvr_volume NAME                  dims, type, spacing in Q16.16 (rounded half up)\n"
    "    const char NAME_name[]                 TEXT (--label; default NAME)\n"
    "    macros NAME_NX, NAME_NY, NAME_NZ, NAME_BYTES, NAME_WINDOW_LO/HI when windowed\n"
    "  --name NAME      a C identifier\n"
    "  --blocks         also NAME_block_minmax[]: the core's min-max blocks, as qvr_init builds\n"
    "                   them; NAME.block_minmax points at it, so qvr_init uses it in place (flash)\n"
    "  --max-bytes B    refuse a volume whose voxels take more than B bytes, naming the largest\n"
    "                   --resample with the same aspect ratio that fits\n"
    VIO_VOLUME_OPTIONS_USAGE VIO_SHAPE_USAGE;

int export_c_main(int argc, char **argv)
{
    cli_volume_args va;
    vio_shape_opts so;
    cli_volume_defaults(&va);
    memset(&so, 0, sizeof so);
    const char *in = NULL, *name = NULL, *label = NULL, *out = NULL;
    bool blocks = false, have_max = false;
    unsigned long long max_bytes = 0;
    char err[1024];
    for (int i = 2; i < argc;) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(export_c_usage, stdout);
            return 0;
        }
        int r = cli_parse_volume_option(&va, argc, argv, &i, err, sizeof err);
        if (r == 0)
            r = vio_shape_parse_option(&so, argc, argv, &i, err, sizeof err);
        if (r < 0) {
            fprintf(stderr, "qvr export-c: %s\n", err);
            return 2;
        }
        if (r > 0)
            continue;
        if (!strcmp(a, "--blocks")) {
            blocks = true;
            i++;
            continue;
        }
        if (!strcmp(a, "--name") || !strcmp(a, "--label") || !strcmp(a, "-o") ||
            !strcmp(a, "--max-bytes")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "qvr export-c: %s needs a value\n", a);
                return 2;
            }
            const char *val = argv[i + 1];
            i += 2;
            if (!strcmp(a, "--name"))
                name = val;
            else if (!strcmp(a, "--label"))
                label = val;
            else if (!strcmp(a, "-o"))
                out = val;
            else {
                char *end;
                errno = 0;
                max_bytes = strtoull(val, &end, 10);
                if (val[0] < '0' || val[0] > '9' || *end || errno || max_bytes == 0) {
                    fprintf(stderr, "qvr export-c: --max-bytes %s: expected a byte count "
                            "1..%llu\n", val, (unsigned long long)UINT64_MAX);
                    return 2;
                }
                have_max = true;
            }
            continue;
        }
        if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "qvr export-c: unknown option %s (see qvr help export-c)\n", a);
            return 2;
        }
        if (in) {
            fprintf(stderr, "qvr export-c: unexpected argument %s: expected one input file\n", a);
            return 2;
        }
        in = a;
        i++;
    }
    if (!in || !name || !out) {
        fprintf(stderr, "qvr export-c: expected IN --name NAME -o OUT.c (missing %s)\n",
                !in ? "IN" : !name ? "--name" : "-o");
        return 2;
    }
    if (cli_volume_check(&va, err, sizeof err) != 0 || vio_shape_check(&so, err, sizeof err) != 0) {
        fprintf(stderr, "qvr export-c: %s\n", err);
        return 2;
    }
    if (!vio_is_c_identifier(name)) {
        fprintf(stderr, "qvr export-c: --name %s: not a C identifier (a letter or _, then "
                "letters, digits or _, not a keyword; at most 200 characters)\n", name);
        return 2;
    }
    size_t olen = strlen(out);
    if (olen < 3 || strcmp(out + olen - 2, ".c") != 0 || out[olen - 3] == '/') {
        fprintf(stderr, "qvr export-c: -o %s: the output must be a file name ending in .c "
                "(the header goes next to it)\n", out);
        return 2;
    }
    for (const char *ch = strrchr(out, '/') ? strrchr(out, '/') + 1 : out; *ch; ch++)
        if (!((*ch >= 'a' && *ch <= 'z') || (*ch >= 'A' && *ch <= 'Z') ||
              (*ch >= '0' && *ch <= '9') || *ch == '_' || *ch == '-' || *ch == '.' || *ch == '+')) {
            fprintf(stderr, "qvr export-c: -o %s: the file name may hold only letters, digits "
                    "and _ - . + (the .c includes the header by that name)\n", out);
            return 2;
        }
    char hdr[4200];
    if (olen + 1 > sizeof hdr) {
        fprintf(stderr, "qvr export-c: -o %s: path too long\n", out);
        return 2;
    }
    snprintf(hdr, sizeof hdr, "%.*s.h", (int)(olen - 2), out);
    if (vio_check_output(out, in, err, sizeof err) != 0 ||
        vio_check_output(hdr, in, err, sizeof err) != 0) {
        fprintf(stderr, "qvr export-c: %s\n", err);
        return 2;
    }
    vio_volume v;
    memset(&v, 0, sizeof v);
    if (vio_load(in, &va.load, &v, err, sizeof err) != 0) {
        fprintf(stderr, "qvr export-c: %s\n", err);
        return 2;
    }
    if (va.have_spacing)
        memcpy(v.spacing, va.spacing, sizeof v.spacing);
    /* crop first, so that --max-bytes suggests a resample of what would be resampled */
    vio_shape_opts crop_only = so, rest = so;
    crop_only.have_resample = false;
    crop_only.to_u16 = false;
    rest.crop = VIO_CROP_NONE;
    int rc = vio_shape_apply(&v, &crop_only, err, sizeof err);
    uint32_t cropped[3];
    memcpy(cropped, v.dims, sizeof cropped);
    if (rc == 0)
        rc = vio_shape_apply(&v, &rest, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "qvr export-c: %s\n", err);
        vio_free(&v);
        return 2;
    }
    const size_t bpv = v.type == QVR_VOXEL_U8 ? 1 : 2;
    const unsigned long long bytes = (unsigned long long)v.dims[0] * v.dims[1] * v.dims[2] * bpv;
    if (have_max && bytes > max_bytes) {
        uint32_t fit[3];
        fprintf(stderr, "qvr export-c: volume %ux%ux%u %s is %llu bytes, over --max-bytes %llu",
                v.dims[0], v.dims[1], v.dims[2], bpv == 1 ? "u8" : "u16", bytes, max_bytes);
        if (vio_fit_bytes(cropped, bpv, max_bytes, fit) == 0)
            fprintf(stderr, ": --resample %u,%u,%u fits (%llu bytes)\n", fit[0], fit[1], fit[2],
                    (unsigned long long)fit[0] * fit[1] * fit[2] * bpv);
        else
            fprintf(stderr, ": not even one voxel (%zu bytes) fits\n", bpv);
        vio_free(&v);
        return 2;
    }
    vio_c_opts co = {name, label ? label : name, in, blocks};
    if (vio_write_c(out, &v, &co, err, sizeof err) != 0) {
        fprintf(stderr, "qvr export-c: %s\n", err);
        vio_free(&v);
        return 2;
    }
    printf("%s, %s: %s %ux%ux%u %s (%llu bytes)%s\n", out, hdr, name, v.dims[0], v.dims[1],
           v.dims[2], bpv == 1 ? "u8" : "u16", bytes, blocks ? " with min-max blocks" : "");
    vio_free(&v);
    return 0;
}
