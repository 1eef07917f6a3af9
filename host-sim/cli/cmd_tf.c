/*
 * cmd_tf.c - `qvr tf`: the transfer-function preset database, preset import and 2D TF files.
 *
 *   qvr tf list                         every preset: name, modality, data range, description
 *   qvr tf show NAME [--type u8|u16]    a preset as a TF file (io/tf.h) on stdout
 *   qvr tf import FILE [--name NAME] [--range LO,HI] [--type u8|u16] -o OUT.tf
 *                                       a ParaView JSON or 3D Slicer XML preset (tf/import.h)
 *   qvr tf show2d FILE [--type u8|u16]  checks a 2D TF file (tf/tf2d.h) and prints its table
 *                                       summary
 *   qvr tf auto ...                     the Kindlmann-Durkin semi-automatic TF: handed whole to
 *                                       tf_auto_main (cli/cmd_tf_auto.c)
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "io/png_out.h"
#include "io/tf.h"
#include "io/volume_write.h"
#include "tf/import.h"
#include "tf/presets.h"
#include "tf/tf2d.h"
#include "tf/tf_auto.h"

const char tf_usage[] =
    "qvr tf list\n"
    "  the preset database: name, modality, the data range each is defined for, description\n"
    "qvr tf show NAME [--type u8|u16]\n"
    "  prints the preset as a TF file (`value r g b alpha` lines, values as the core sees them:\n"
    "  0..255 for u8, default, or 0..65535 for u16), with its source and how to window a volume\n"
    "  for it in comments; `--tf FILE` reads it back to the same points\n"
    "qvr tf import FILE [--name NAME] [--range LO,HI] [--type u8|u16] -o OUT.tf\n"
    "  a ParaView colour-map/opacity preset (JSON: \"Name\", \"RGBPoints\", \"Points\") or a 3D\n"
    "  Slicer volume property (presets.xml: <VolumeProperty name scalarOpacity colorTransfer>)\n"
    "  as a TF file. --name picks the preset (default the first); the preset's values LO..HI\n"
    "  (default its own range: Slicer's effectiveRange, else the extent of its points) map onto\n"
    "  the core's 0..255 (or 0..65535), so render with --window LO,HI. What is ignored (gradient\n"
    "  opacity, shading, colour spaces, VTK's sharpness) is said on stderr.\n"
    "qvr tf show2d FILE [--type u8|u16]\n"
    "  reads a 2D TF file (`qvr-tf2d 1`, `gmag-max G`, `rect` and `iso` lines; README) and prints\n"
    "  its table's size, gmag-max and opacity range\n"
    "qvr tf auto (--volume FILE [volume options] | --demo NAME) [...] -o OUT.tf [--json]\n"
    "  a TF from the volume's boundaries after Kindlmann and Durkin (qvr tf auto --help)\n";

#define TF_ERR(...)                                                                              \
    do {                                                                                         \
        fprintf(stderr, "qvr tf: " __VA_ARGS__);                                                 \
        fputc('\n', stderr);                                                                     \
        return 2;                                                                                \
    } while (0)

static int parse_type(const char *s, qvr_voxel_type *t)
{
    if (!strcmp(s, "u8"))
        *t = QVR_VOXEL_U8;
    else if (!strcmp(s, "u16"))
        *t = QVR_VOXEL_U16;
    else
        return -1;
    return 0;
}

static void range_text(char *buf, size_t len, const tf_preset_def *p)
{
    snprintf(buf, len, "%g..%g %s", p->phys_lo, p->phys_hi, p->phys_unit);
}

static int tf_list(void)
{
    printf("%-11s %-8s %-22s %s\n", "name", "modality", "data range", "description");
    for (size_t i = 0; i < tf_preset_count(); i++) {
        const tf_preset_def *p = tf_preset_at(i);
        char r[64];
        range_text(r, sizeof r, p);
        printf("%-11s %-8s %-22s %s\n", p->name, p->modality, r, p->description);
    }
    if (fflush(stdout) != 0)
        TF_ERR("list: cannot write the output: %s", strerror(errno));
    return 0;
}

static int tf_show(const char *name, qvr_voxel_type type)
{
    const tf_preset_def *p = tf_preset_find(name);
    if (!p)
        TF_ERR("show %s: not a preset (%s)", name, TF_PRESET_NAMES);
    qvr_tf_point pts[QVR_MAX_TF_POINTS];
    size_t n;
    char err[512];
    if (tf_curves_to_points(&p->curves, p->def_lo, p->def_hi, type, pts, QVR_MAX_TF_POINTS, &n,
                            err, sizeof err) != 0)
        TF_ERR("show %s: %s", name, err);
    const unsigned vmax = type == QVR_VOXEL_U16 ? 65535u : 255u;
    printf("# qvr TF preset %s (%s): %s\n", p->name, p->modality, p->description);
    printf("# source: %s (qvr's own values)\n", p->source);
    printf("# defined for %g..%g %s onto the core's 0..%u (%s): %s\n", p->phys_lo, p->phys_hi,
           p->phys_unit, vmax, type == QVR_VOXEL_U16 ? "u16" : "u8", p->usage);
    printf("# value    r        g        b        alpha\n");
    tf_write_points(stdout, pts, n, type, p->phys_lo, p->phys_hi, p->phys_unit);
    if (fflush(stdout) != 0)
        TF_ERR("show %s: cannot write the output: %s", name, strerror(errno));
    return 0;
}

static int parse_range(const char *s, double r[2])
{
    char *end;
    errno = 0;
    r[0] = strtod(s, &end);
    if (end == s || *end != ',' || errno)
        return -1;
    const char *s2 = end + 1;
    r[1] = strtod(s2, &end);
    /* the importers' own bound (1e300): the conversion's differences stay finite */
    if (end == s2 || *end || errno || !(fabs(r[0]) <= 1e300) || !(fabs(r[1]) <= 1e300) || !(r[0] < r[1]))
        return -1;
    return 0;
}

static int tf_import_cmd(const char *in, const char *name, const char *range_s,
                         qvr_voxel_type type, const char *out)
{
    double range[2] = {0, 0};
    if (range_s && parse_range(range_s, range) != 0)
        TF_ERR("import: --range %s: expected LO,HI, two numbers in [-1e300, 1e300] with LO < HI", range_s);
    char err[1024];
    if (vio_check_output(out, in, err, sizeof err) != 0)
        TF_ERR("import: %s", err);
    tf_import t;
    if (tf_import_file(in, name, &t, err, sizeof err) != 0)
        TF_ERR("import: %s", err);
    if (!range_s) {
        range[0] = t.lo;
        range[1] = t.hi;
    }
    qvr_tf_point pts[QVR_MAX_TF_POINTS];
    size_t n;
    tf_curves c = {t.colour, t.ncolour, t.alpha, t.nalpha};
    if (tf_curves_to_points(&c, range[0], range[1], type, pts, QVR_MAX_TF_POINTS, &n, err,
                            sizeof err) != 0) {
        tf_import_free(&t);
        TF_ERR("import: %s: %s preset \"%s\": %s", in, t.format, t.name, err);
    }
    const unsigned vmax = type == QVR_VOXEL_U16 ? 65535u : 255u;
    char *data = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&data, &len);
    if (!m) {
        tf_import_free(&t);
        TF_ERR("import: out of memory");
    }
    fprintf(m, "# qvr TF imported from %s preset \"%s\" (%s)\n", t.format, t.name, in);
    fprintf(m, "# the preset's values %.10g..%.10g map onto the core's 0..%u (%s): render with "
            "--window %.10g,%.10g\n", range[0], range[1], vmax, type == QVR_VOXEL_U16 ? "u16" : "u8",
            range[0], range[1]);
    for (size_t i = 0; i < t.nnotes; i++)
        fprintf(m, "# note: %s\n", t.notes[i]);
    fprintf(m, "# value    r        g        b        alpha\n");
    tf_write_points(m, pts, n, type, range[0], range[1], "in the preset");
    if (fclose(m) != 0) {
        free(data);
        tf_import_free(&t);
        TF_ERR("import: out of memory");
    }
    out_pending pend;
    int rc = out_bytes_prepare(&pend, out, data, len, err, sizeof err);
    free(data);
    if (rc == 0 && out_commit(&pend, err, sizeof err) != 0) {
        out_abort(&pend);
        rc = -1;
    }
    if (rc != 0) {
        tf_import_free(&t);
        TF_ERR("import: %s", err);
    }
    for (size_t i = 0; i < t.nnotes; i++)
        fprintf(stderr, "qvr tf import: note: %s\n", t.notes[i]);
    printf("wrote %s: %zu control points from %s preset \"%s\"; render with --window "
           "%.10g,%.10g --tf %s%s\n", out, n, t.format, t.name, range[0], range[1],
           strchr(out, '/') ? "" : "./", out);
    tf_import_free(&t);
    return 0;
}

static int tf_show2d(const char *path, qvr_voxel_type type)
{
    uint16_t *rgba = malloc(TF2D_TABLE_VALUES * sizeof *rgba);
    if (!rgba)
        TF_ERR("show2d: out of memory");
    uint32_t gmax;
    char err[1024];
    if (tf2d_load(path, type, rgba, &gmax, err, sizeof err) != 0) {
        free(rgba);
        TF_ERR("show2d: %s", err);
    }
    uint16_t amax = 0;
    size_t nonzero = 0;
    for (size_t i = 0; i < TF2D_TABLE_VALUES / 4; i++) {
        uint16_t a = rgba[4 * i + 3];
        amax = a > amax ? a : amax;
        nonzero += a != 0;
    }
    free(rgba);
    printf("%s: 2D TF for %s, %u x %u nodes (value x |g|), gmag-max %.8g (UQ24.8 %u), "
           "%zu nodes with opacity > 0, largest opacity %.6g\n", path,
           type == QVR_VOXEL_U16 ? "u16" : "u8", QVR_TF2D_VALUE_NODES, QVR_TF2D_GRAD_NODES,
           gmax / 256.0, gmax, nonzero, amax / 65535.0);
    return 0;
}

int tf_main(int argc, char **argv)
{
    if (argc < 3 || !strcmp(argv[2], "--help") || !strcmp(argv[2], "-h")) {
        if (argc < 3) {
            fprintf(stderr, "qvr tf: expected a subcommand: list, show NAME, import FILE -o OUT.tf,"
                    " show2d FILE, auto ... (see qvr help tf)\n");
            return 2;
        }
        fputs(tf_usage, stdout);
        return 0;
    }
    const char *sub = argv[2];
    if (!strcmp(sub, "auto"))
        return tf_auto_main(argc, argv);
    if (strcmp(sub, "list") && strcmp(sub, "show") && strcmp(sub, "import") &&
        strcmp(sub, "show2d"))
        TF_ERR("unknown subcommand %s (list, show, import, show2d, auto; see qvr help tf)", sub);
    const char *arg = NULL, *name = NULL, *range = NULL, *out = NULL, *type_s = NULL;
    for (int i = 3; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(tf_usage, stdout);
            return 0;
        }
        const char **slot = NULL;
        bool allowed = false;
        if (!strcmp(a, "--type")) {
            slot = &type_s;
            allowed = strcmp(sub, "list") != 0;
        } else if (!strcmp(a, "--name")) {
            slot = &name;
            allowed = !strcmp(sub, "import");
        } else if (!strcmp(a, "--range")) {
            slot = &range;
            allowed = !strcmp(sub, "import");
        } else if (!strcmp(a, "-o")) {
            slot = &out;
            allowed = !strcmp(sub, "import");
        }
        if (slot) {
            if (!allowed)
                TF_ERR("%s: %s does not apply to qvr tf %s (see qvr help tf)", sub, a, sub);
            if (*slot)
                TF_ERR("%s: %s given twice", sub, a);
            if (i + 1 >= argc)
                TF_ERR("%s: %s needs a value", sub, a);
            *slot = argv[++i];
            continue;
        }
        if (a[0] == '-' && a[1] != '\0')
            TF_ERR("%s: unknown option %s (see qvr help tf)", sub, a);
        if (arg || !strcmp(sub, "list"))
            TF_ERR("%s: unexpected argument %s", sub, a);
        arg = a;
    }
    qvr_voxel_type type = QVR_VOXEL_U8;
    if (type_s && parse_type(type_s, &type) != 0)
        TF_ERR("%s: --type %s: expected u8 or u16 (the core's voxel type the values are for)",
               sub, type_s);
    if (!strcmp(sub, "list"))
        return tf_list();
    if (!arg)
        TF_ERR("%s: expected %s", sub, !strcmp(sub, "show") ? "a preset NAME (qvr tf list)"
                                                             : "a FILE");
    if (!strcmp(sub, "show"))
        return tf_show(arg, type);
    if (!strcmp(sub, "show2d"))
        return tf_show2d(arg, type);
    if (!out)
        TF_ERR("import: expected -o OUT.tf");
    return tf_import_cmd(arg, name, range, type, out);
}
