/*
 * cmd_info.c - `qvr info FILE [volume options] [--json]`: what a volume file holds and what the
 * core will receive from it: format (and the reader's note), dims, stored type, spacing (and
 * whether the file gave it), orientation (vio_orient's axis statement: the axis order qvr
 * renders in), physical value range, slope/intercept, percentiles (0.5, 1, 50, 99, 99.5, by
 * nearest rank: vio_percentiles), a 16-bin histogram, the data range with the window that
 * --window auto would choose (vio_auto_window), and the core's voxel type, window and the range
 * of the values it receives. Text by default; --json prints one object with the same facts.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/json_out.h"
#include "cli/commands.h"
#include "io/vio_source.h"
#include "io/volume_io.h"

#define INFO_BINS 16
#define INFO_BAR 40

const char info_usage[] =
    "usage: qvr info FILE [volume options] [--json]\n"
    "  Prints what FILE holds (format, dims, stored type, spacing, orientation, physical value\n"
    "  range, slope/intercept, percentiles 0.5/1/50/99/99.5 by nearest rank, a 16-bin\n"
    "  histogram, the data range and the window --window auto would choose) and what the core\n"
    "  will receive (u8 or u16, the window applied, the range of its values).\n"
    "  FILE: NRRD, NIfTI, MetaImage, VTK legacy, VolPack .den, InVesalius .inv3, a DICOM\n"
    "  folder, or a raw file described with --dims.\n"
    "  --json                 one JSON object instead of text\n"
    "  --dims X,Y,Z --type T --offset B   describe a raw file (T: u8 u16le u16be i16le i16be f32le)\n"
    "  --spacing SX,SY,SZ     override the file's spacing (in qvr's x,y,z after orientation)\n"
    "  --window LO,HI|auto    the core's window, in physical values; auto: the 0.5th and 99.5th\n"
    "                         percentiles (the full range where they are equal)\n"
    "  --window-pct P1,P2     the window from the P1-th and P2-th percentiles (nearest rank)\n";

static const double info_pcts[] = {0.5, 1, 50, 99, 99.5};
#define INFO_NPCT (sizeof info_pcts / sizeof info_pcts[0])


static int info_fail(const char *msg)
{
    fprintf(stderr, "qvr info: %s\n", msg);
    return 2;
}

int info_main(int argc, char **argv)
{
    cli_volume_args va;
    cli_volume_defaults(&va);
    const char *path = NULL;
    bool json = false;
    char err[1024];
    for (int i = 2; i < argc;) {
        const int r = cli_parse_volume_option(&va, argc, argv, &i, err, sizeof err);
        if (r < 0)
            return info_fail(err);
        if (r > 0)
            continue;
        const char *a = argv[i];
        if (!strcmp(a, "--json")) {
            json = true;
        } else if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(info_usage, stdout);
            return 0;
        } else if (a[0] == '-' && a[1] != '\0') {
            snprintf(err, sizeof err, "unknown option %.100s (see qvr help info)", a);
            return info_fail(err);
        } else if (path) {
            snprintf(err, sizeof err, "one FILE only (%.100s and %.100s given)", path, a);
            return info_fail(err);
        } else {
            path = a;
        }
        i++;
    }
    if (!path)
        return info_fail("needs a FILE (see qvr help info)");
    if (cli_volume_check(&va, err, sizeof err) != 0)
        return info_fail(err);

    vio_source s;
    char axes[64];
    if (vio_open(path, &va.load, &s, err, sizeof err) != 0)
        return info_fail(err);
    const vio_sample_type stored_type = s.type;
    if (vio_orient(&s, axes, sizeof axes, err, sizeof err) != 0) {
        vio_source_free(&s);
        return info_fail(err);
    }
    if (va.have_spacing)
        memcpy(s.spacing, va.spacing, sizeof s.spacing); /* in qvr's (oriented) axis order */
    const char *spacing_from = va.have_spacing ? "--spacing"
                               : s.spacing_from_file ? "from the file" : "none in the file: 1";

    double lo, hi, pv[INFO_NPCT];
    vio_source_range(&s, &lo, &hi);
    if (vio_percentiles(&s, info_pcts, INFO_NPCT, pv, err, sizeof err) != 0) {
        vio_source_free(&s);
        return info_fail(err);
    }
    uint64_t bins[INFO_BINS] = {0}, most = 0;
    const size_t n = (size_t)(s.dims[0] * s.dims[1] * s.dims[2]);
    for (size_t i = 0; i < n; i++) {
        const double v = vio_source_value(&s, i);
        int b = hi > lo ? (int)((v - lo) / (hi - lo) * INFO_BINS) : 0;
        b = b < 0 ? 0 : (b >= INFO_BINS ? INFO_BINS - 1 : b);
        bins[b]++;
    }
    for (int b = 0; b < INFO_BINS; b++)
        most = bins[b] > most ? bins[b] : most;

    double auto_lo, auto_hi;
    bool auto_full;
    if (vio_auto_window(&s, &auto_lo, &auto_hi, &auto_full, err, sizeof err) != 0) {
        vio_source_free(&s);
        return info_fail(err);
    }
    char auto_why[96];
    if (auto_full)
        snprintf(auto_why, sizeof auto_why, "the full range: the %gth and %gth percentiles are "
                 "equal", VIO_AUTO_PCT_LO, VIO_AUTO_PCT_HI);
    else
        snprintf(auto_why, sizeof auto_why, "the %gth and %gth percentiles", VIO_AUTO_PCT_LO,
                 VIO_AUTO_PCT_HI);

    vio_volume core;
    if (vio_to_core(&s, &va.load.window, &core, err, sizeof err) != 0) {
        vio_source_free(&s);
        return info_fail(err);
    }
    /* The values the core receives (after the window): what a TF's value axis must cover. */
    unsigned core_min = 65535, core_max = 0;
    for (size_t i = 0; i < n; i++) {
        const unsigned q = core.type == QVR_VOXEL_U8 ? ((const uint8_t *)core.voxels)[i]
                                                     : ((const uint16_t *)core.voxels)[i];
        core_min = q < core_min ? q : core_min;
        core_max = q > core_max ? q : core_max;
    }
    const unsigned core_full = core.type == QVR_VOXEL_U8 ? 255u : 65535u;
    const char *core_type = core.type == QVR_VOXEL_U8 ? "u8" : "u16";
    char window_why[64];
    if (va.load.window.automatic)
        snprintf(window_why, sizeof window_why, "--window auto");
    else if (va.load.window.enabled)
        snprintf(window_why, sizeof window_why, "--window");
    else if (va.load.window.percentile)
        snprintf(window_why, sizeof window_why, "--window-pct %g,%g", va.load.window.pct_lo,
                 va.load.window.pct_hi);
    else
        snprintf(window_why, sizeof window_why, "the full range");

    FILE *o = stdout;
    if (json) {
        fputs("{\"file\":", o);
        json_string(o, path);
        fputs(",\"format\":", o);
        json_string(o, vio_format_name(s.format));
        fputs(",\"note\":", o);
        json_string(o, s.note);
        fprintf(o, ",\"dims\":[%llu,%llu,%llu],\"type\":\"%s\"",
                (unsigned long long)s.dims[0], (unsigned long long)s.dims[1],
                (unsigned long long)s.dims[2], vio_sample_name(stored_type));
        fprintf(o, ",\"spacing\":[%.9g,%.9g,%.9g],\"spacing_from\":\"%s\"", s.spacing[0],
                s.spacing[1], s.spacing[2], spacing_from);
        fputs(",\"orientation\":", o);
        json_string(o, axes);
        fprintf(o, ",\"has_orientation\":%s", s.has_orientation ? "true" : "false");
        if (s.has_orientation)
            fprintf(o, ",\"origin_lps\":[%.9g,%.9g,%.9g]", s.origin[0], s.origin[1], s.origin[2]);
        fprintf(o, ",\"min\":%.9g,\"max\":%.9g,\"slope\":%.9g,\"intercept\":%.9g", lo, hi,
                s.slope, s.intercept);
        fputs(",\"percentiles\":{", o);
        for (size_t i = 0; i < INFO_NPCT; i++)
            fprintf(o, "%s\"%g\":%.9g", i ? "," : "", info_pcts[i], pv[i]);
        fputs("},\"histogram\":[", o);
        for (int b = 0; b < INFO_BINS; b++)
            fprintf(o, "%s%llu", b ? "," : "", (unsigned long long)bins[b]);
        fprintf(o, "],\"data_range\":{\"min\":%.9g,\"max\":%.9g,\"auto_window\":[%.9g,%.9g],"
                "\"auto_window_pct\":[%g,%g],\"auto_window_from\":\"%s\"}", lo, hi, auto_lo, auto_hi,
                VIO_AUTO_PCT_LO, VIO_AUTO_PCT_HI, auto_why);
        fprintf(o, ",\"core\":{\"type\":\"%s\",\"min\":%u,\"max\":%u,\"full_scale\":%u,"
                "\"windowed\":%s", core_type, core_min, core_max, core_full,
                core.windowed ? "true" : "false");
        if (core.windowed)
            fprintf(o, ",\"window\":[%.9g,%.9g],\"window_from\":\"%s\"", core.window_lo,
                    core.window_hi, window_why);
        fputs("}}\n", o);
    } else {
        fprintf(o, "file:         %s\n", path);
        fprintf(o, "format:       %s%s%s%s\n", vio_format_name(s.format), s.note[0] ? " (" : "",
                s.note, s.note[0] ? ")" : "");
        fprintf(o, "dims:         %llu x %llu x %llu\n", (unsigned long long)s.dims[0],
                (unsigned long long)s.dims[1], (unsigned long long)s.dims[2]);
        fprintf(o, "stored type:  %s\n", vio_sample_name(stored_type));
        fprintf(o, "spacing:      %.9g x %.9g x %.9g (%s)\n", s.spacing[0], s.spacing[1],
                s.spacing[2], spacing_from);
        fprintf(o, "orientation:  %s\n", axes);
        if (s.has_orientation)
            fprintf(o, "origin (LPS): %.9g, %.9g, %.9g\n", s.origin[0], s.origin[1], s.origin[2]);
        fprintf(o, "values:       %.9g .. %.9g (physical)\n", lo, hi);
        fprintf(o, "rescale:      slope %.9g, intercept %.9g\n", s.slope, s.intercept);
        fprintf(o, "percentiles: ");
        for (size_t i = 0; i < INFO_NPCT; i++)
            fprintf(o, " %g%%: %.9g", info_pcts[i], pv[i]);
        fprintf(o, "\nhistogram:    %d bins over %.9g .. %.9g\n", INFO_BINS, lo, hi);
        for (int b = 0; b < INFO_BINS; b++) {
            const double b0 = lo + (hi - lo) * b / INFO_BINS, b1 = lo + (hi - lo) * (b + 1) / INFO_BINS;
            const int bar = most ? (int)((bins[b] * INFO_BAR + most - 1) / most) : 0;
            fprintf(o, "  %12.6g .. %-12.6g %12llu  %.*s\n", b0, b1, (unsigned long long)bins[b],
                    bar, "########################################");
        }
        fprintf(o, "data range:   %.9g .. %.9g; --window auto would be %.9g .. %.9g (%s)\n", lo,
                hi, auto_lo, auto_hi, auto_why);
        if (core.windowed)
            fprintf(o, "core:         %s, window %.9g .. %.9g (%s)\n", core_type, core.window_lo,
                    core.window_hi, window_why);
        else
            fprintf(o, "core:         %s, as stored\n", core_type);
        fprintf(o, "core values:  %u .. %u (of 0 .. %u)\n", core_min, core_max, core_full);
    }
    vio_free(&core);
    vio_source_free(&s);
    if (fflush(o) != 0 || ferror(o))
        return info_fail("cannot write the output");
    return 0;
}
