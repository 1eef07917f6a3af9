/*
 * cmd_tf_auto.c - `qvr tf auto (--volume FILE [volume options] | --demo NAME) [--boundaries N]
 * [--sigma S] -o OUT.tf [--json]`: the Kindlmann-Durkin boundary analysis of tf/tf_auto.h, a TF
 * file that emphasises the boundaries found, and a report of them and of the data's moments
 * (text, or one JSON object with --json). The volume is loaded as `qvr render` loads it
 * (vio_load with the same volume options; a demo generated, then windowed), so the TF's values
 * are those the core will see with the same options.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/json_out.h"
#include "cli/commands.h"
#include "io/demo_volumes.h"
#include "io/volume_io.h"
#include "io/volume_write.h"
#include "tf/tf_auto.h"

const char tf_auto_usage[] =
    "usage: qvr tf auto (--volume FILE [volume options] | --demo NAME) [--boundaries N]\n"
    "                   [--sigma S] -o OUT.tf [--json]\n"
    "  A transfer function after Kindlmann and Durkin (1998): from the histogram volume of the\n"
    "  value against its first and second directional derivatives, the boundaries between\n"
    "  materials (their iso-values: where the second derivative along the gradient changes sign\n"
    "  where the gradient is large) and an opacity that emphasises them (a tent of the position\n"
    "  function p(v) = -sigma^2 h(v)/g(v), one colour per boundary); also the data's moments\n"
    "  and percentiles. Values are those the core sees (after any window).\n"
    "  --volume FILE          a volume file (as qvr render; raw files need --dims)\n"
    "  --demo NAME            a built-in volume: " DEMO_NAMES "\n"
    "  --boundaries N         emphasise only the N strongest boundaries (by gradient); 1..16\n"
    "                         (default all found)\n"
    "  --sigma S              the boundary thickness in world units instead of the estimate\n"
    "                         g_max / (sqrt(e) h_max); (0, 1e6]\n"
    "  -o OUT.tf              the TF file to write (lines `value r g b alpha`, comments naming\n"
    "                         the boundaries)\n"
    "  --json                 print one JSON object instead of text\n"
    "  --dims X,Y,Z --type T --offset B   describe a raw file (--volume only)\n"
    "  --spacing SX,SY,SZ     override the spacing (derivatives are per world unit)\n"
    "  --window LO,HI|auto    the core's window (as qvr render)\n"
    "  --window-pct P1,P2     the window from percentiles (--volume only)\n";

static int fail(const char *msg)
{
    fprintf(stderr, "qvr tf auto: %s\n", msg);
    return 2;
}

/* A whole string as a finite double in (lo, hi]. */
static int parse_dec(const char *s, double lo, double hi, double *out)
{
    char *end;
    const double v = strtod(s, &end);
    if (end == s || *end != '\0' || !isfinite(v) || !(v > lo) || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* The window of the loaded volume, to state core values as physical ones. */
typedef struct {
    bool windowed;
    double lo, hi, full;
} phys_map;

static double to_physical(const void *ctx, double core)
{
    const phys_map *m = ctx;
    return m->windowed ? m->lo + core * (m->hi - m->lo) / m->full : core;
}


/* Takes the value of option argv[*i] (the next word, or after '='); NULL if missing. */
static const char *take_value(int argc, char **argv, int *i, const char *name)
{
    const char *a = argv[*i];
    const size_t n = strlen(name);
    if (a[n] == '=')
        return a + n + 1;
    if (*i + 1 >= argc)
        return NULL;
    return argv[++*i];
}

static bool is_option(const char *a, const char *name)
{
    const size_t n = strlen(name);
    return !strncmp(a, name, n) && (a[n] == '\0' || a[n] == '=');
}

int tf_auto_main(int argc, char **argv)
{
    cli_volume_args va;
    cli_volume_defaults(&va);
    const char *volume = NULL, *demo = NULL, *out = NULL;
    bool json = false, have_boundaries = false, have_sigma = false;
    tf_auto_params params = {0.0, 0};
    char err[1024];
    for (int i = 3; i < argc;) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(tf_auto_usage, stdout);
            return 0;
        }
        const int r = cli_parse_volume_option(&va, argc, argv, &i, err, sizeof err);
        if (r < 0)
            return fail(err);
        if (r > 0)
            continue;
        static const char *const valued[] = {"--volume", "--demo", "--boundaries", "--sigma", "-o"};
        const char *name = NULL;
        for (size_t k = 0; k < sizeof valued / sizeof valued[0]; k++)
            if (is_option(a, valued[k]))
                name = valued[k];
        if (!name && !strcmp(a, "--json")) {
            if (json)
                return fail("--json is given twice; give it once");
            json = true;
            i++;
            continue;
        }
        if (!name) {
            snprintf(err, sizeof err, "%s %.100s (see qvr tf auto --help)",
                     a[0] == '-' ? "unknown option" : "unexpected argument", a);
            return fail(err);
        }
        const char *val = take_value(argc, argv, &i, name);
        if (!val || !val[0]) {
            snprintf(err, sizeof err, "%s needs a value", name);
            return fail(err);
        }
        i++;
        bool twice = false;
        if (!strcmp(name, "--volume")) {
            twice = volume != NULL;
            volume = val;
        } else if (!strcmp(name, "--demo")) {
            twice = demo != NULL;
            demo = val;
        } else if (!strcmp(name, "-o")) {
            twice = out != NULL;
            out = val;
        } else if (!strcmp(name, "--boundaries")) {
            twice = have_boundaries;
            have_boundaries = true;
            double n;
            if (parse_dec(val, 0.0, TF_AUTO_MAX_BOUNDARIES, &n) != 0 || n != floor(n)) {
                snprintf(err, sizeof err, "--boundaries %.100s: expected an integer in 1..%d", val,
                         TF_AUTO_MAX_BOUNDARIES);
                return fail(err);
            }
            params.max_boundaries = (unsigned)n;
        } else {
            twice = have_sigma;
            have_sigma = true;
            if (parse_dec(val, 0.0, 1e6, &params.sigma) != 0) {
                snprintf(err, sizeof err, "--sigma %.100s: expected a number in (0, 1e6] (world "
                         "units)", val);
                return fail(err);
            }
        }
        if (twice) {
            snprintf(err, sizeof err, "%s is given twice; give it once", name);
            return fail(err);
        }
    }
    if (volume && demo)
        return fail("give either --volume or --demo, not both");
    if (!volume && !demo)
        return fail("needs --volume FILE or --demo NAME (see qvr tf auto --help)");
    if (!out)
        return fail("needs -o OUT.tf (the TF file to write)");
    if (demo) {
        const char *file_only = va.have_dims ? "--dims" : va.have_type ? "--type"
                                : va.have_offset ? "--offset"
                                : va.load.window.percentile ? "--window-pct" : NULL;
        if (file_only) {
            snprintf(err, sizeof err, "%s describes a --volume FILE; the demos are generated in "
                     "the core's range", file_only);
            return fail(err);
        }
    }
    if (cli_volume_check(&va, err, sizeof err) != 0 ||
        vio_check_output(out, volume, err, sizeof err) != 0)
        return fail(err);

    vio_volume v;
    if (volume) {
        if (vio_load(volume, &va.load, &v, err, sizeof err) != 0)
            return fail(err);
    } else {
        if (demo_make(demo, &v, err, sizeof err) != 0)
            return fail(err);
        if (vio_window_inplace(&v, &va.load.window, err, sizeof err) != 0) {
            vio_free(&v);
            return fail(err);
        }
    }
    if (va.have_spacing)
        memcpy(v.spacing, va.spacing, sizeof v.spacing);

    tf_auto_result res;
    if (tf_auto_analyse(&v, &params, &res, err, sizeof err) != 0) {
        tf_auto_free(&res);
        vio_free(&v);
        return fail(err);
    }
    const phys_map pm = {v.windowed, v.window_lo, v.window_hi, res.full_scale};
    const char *source = volume ? volume : demo;
    char label[320];
    snprintf(label, sizeof label, "%s%.200s (%s %ux%ux%u%s)", volume ? "" : "--demo ", source,
             v.type == QVR_VOXEL_U8 ? "u8" : "u16", v.dims[0], v.dims[1], v.dims[2],
             v.windowed ? ", windowed" : "");
    if (res.nb == 0) {
        snprintf(err, sizeof err, "%s: no boundary found (no value where the second derivative "
                 "along the gradient changes sign with the gradient above %g of its largest "
                 "mean %.4g); nothing written", label, TF_AUTO_G_FRAC, res.g_max);
        tf_auto_free(&res);
        vio_free(&v);
        return fail(err);
    }
    if (tf_auto_write(out, &res, label, to_physical, &pm, err, sizeof err) != 0) {
        tf_auto_free(&res);
        vio_free(&v);
        return fail(err);
    }
    tf_auto_point pts[TF_AUTO_VALUE_BINS];
    const size_t npts = tf_auto_points(&res, pts);

    FILE *o = stdout;
    if (json) {
        fputs("{\"source\":", o);
        json_string(o, source);
        fprintf(o, ",\"type\":\"%s\",\"dims\":[%u,%u,%u],\"spacing\":[%.9g,%.9g,%.9g]",
                v.type == QVR_VOXEL_U8 ? "u8" : "u16", v.dims[0], v.dims[1], v.dims[2],
                v.spacing[0], v.spacing[1], v.spacing[2]);
        if (v.windowed)
            fprintf(o, ",\"window\":[%.9g,%.9g]", v.window_lo, v.window_hi);
        fprintf(o, ",\"stats\":{\"voxels\":%llu,\"min\":%.9g,\"max\":%.9g,\"mean\":%.9g,"
                "\"variance\":%.9g,\"skewness\":%.9g,\"kurtosis\":%.9g,\"percentiles\":{",
                (unsigned long long)res.voxels, res.min, res.max, res.mean, res.variance,
                res.skewness, res.kurtosis);
        for (int k = 0; k < TF_AUTO_NPCT; k++)
            fprintf(o, "%s\"%g\":%.9g", k ? "," : "", tf_auto_pcts[k], res.pct[k]);
        fprintf(o, "}},\"g_max\":%.9g,\"h_max\":%.9g,\"sigma\":%.9g,\"sigma_estimate\":%.9g,"
                "\"sigma_from\":\"%s\",\"boundaries\":[", res.g_max, res.h_max, res.sigma,
                res.sigma_estimate, res.sigma_given ? "--sigma" : "estimate");
        for (size_t k = 0; k < res.nb; k++) {
            const tf_auto_boundary *x = &res.b[k];
            fprintf(o, "%s{\"value\":%.9g,\"physical\":%.9g,\"lo\":%.9g,\"hi\":%.9g,"
                    "\"lo_physical\":%.9g,\"hi_physical\":%.9g,\"g\":%.9g,\"sigma\":%.9g,"
                    "\"kept\":%s,\"alpha_from\":%.9g,\"alpha_to\":%.9g}", k ? "," : "", x->value,
                    to_physical(&pm, x->value), x->lo, x->hi, to_physical(&pm, x->lo),
                    to_physical(&pm, x->hi), x->g, x->sigma, x->kept ? "true" : "false", x->from,
                    x->to);
        }
        fputs("],\"tf\":", o);
        json_string(o, out);
        fprintf(o, ",\"tf_points\":%zu}\n", npts);
    } else {
        fprintf(o, "volume:      %s, spacing %.9g x %.9g x %.9g", label, v.spacing[0],
                v.spacing[1], v.spacing[2]);
        if (v.windowed)
            fprintf(o, ", window %.9g .. %.9g", v.window_lo, v.window_hi);
        fprintf(o, "\nvalues:      %.9g .. %.9g (as the core sees them), mean %.6g, variance "
                "%.6g, skewness %.4g, kurtosis %.4g\npercentiles:", res.min, res.max, res.mean,
                res.variance, res.skewness, res.kurtosis);
        for (int k = 0; k < TF_AUTO_NPCT; k++)
            fprintf(o, " %g%%: %.9g", tf_auto_pcts[k], res.pct[k]);
        fprintf(o, "\nderivatives: g_max %.6g, h_max %.6g (per world unit); sigma %.4g world "
                "units (%s)\n", res.g_max, res.h_max, res.sigma,
                res.sigma_given ? "--sigma" : "estimated: g_max / (sqrt(e) h_max)");
        fprintf(o, "boundaries:  %zu found, %zu kept (iso-value as the core sees it; physical)\n",
                res.nb, res.nkept);
        for (size_t k = 0; k < res.nb; k++) {
            const tf_auto_boundary *x = &res.b[k];
            fprintf(o, "  %zu: iso %.6g (physical %.6g) between %.6g and %.6g (physical %.6g .. "
                    "%.6g), g %.4g, sigma_b %.4g%s\n", k + 1, x->value, to_physical(&pm, x->value),
                    x->lo, x->hi, to_physical(&pm, x->lo), to_physical(&pm, x->hi), x->g, x->sigma,
                    x->kept ? "" : " (not kept: --boundaries)");
        }
        fprintf(o, "wrote %s (%zu points)\n", out, npts);
    }
    tf_auto_free(&res);
    vio_free(&v);
    if (fflush(o) != 0 || ferror(o))
        return fail("cannot write the report");
    return 0;
}
