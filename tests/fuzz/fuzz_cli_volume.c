/*
 * fuzz_cli_volume.c - libFuzzer harness: the volume options of qvr info/convert/export-c (cli/cli.c):
 * cli_parse_volume_option over argv = qvr render + the input split at NUL bytes, skipping what
 * is not a volume option, then cli_volume_check; checks the parsed values against the ranges
 * the options promise.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

#include "cli/commands.h"
#include "fuzz_argv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *argv[FUZZ_MAX_ARGS + 3], *block;
    int argc = fuzz_argv(data, size, argv, &block);
    char err[512];
    cli_volume_args v;
    cli_volume_defaults(&v);
    int rc = 0;
    for (int i = 2; i < argc;) {
        int before = i;
        memset(err, 0x7f, sizeof err);
        rc = cli_parse_volume_option(&v, argc, argv, &i, err, sizeof err);
        if (rc == 1) {
            if (i <= before || i > argc)
                fuzz_fail("cli_parse_volume_option", "moved from %d to %d (argc %d)", before, i, argc);
            continue;
        }
        if (rc == 0) {
            if (i != before)
                fuzz_fail("cli_parse_volume_option", "returned 0 but moved from %d to %d", before, i);
            i++;
            continue;
        }
        fuzz_check_err("cli_parse_volume_option", rc, err, sizeof err);
        break;
    }
    if (rc != -1) {
        memset(err, 0x7f, sizeof err);
        rc = cli_volume_check(&v, err, sizeof err);
        fuzz_check_err("cli_volume_check", rc, err, sizeof err);
        if (rc == 0) {
            const vio_window *w = &v.load.window;
            if (w->enabled && w->percentile)
                fuzz_fail("cli_volume", "both --window and --window-pct accepted");
            if (w->enabled && !(w->lo < w->hi))
                fuzz_fail("cli_volume", "--window %g,%g accepted", w->lo, w->hi);
            if (w->percentile && !(w->pct_lo >= 0 && w->pct_lo < w->pct_hi && w->pct_hi <= 100))
                fuzz_fail("cli_volume", "--window-pct %g,%g accepted", w->pct_lo, w->pct_hi);
            if (v.have_spacing)
                for (int a = 0; a < 3; a++)
                    if (!(v.spacing[a] > 0) || !(v.spacing[a] <= QVR_MAX_SPACING))
                        fuzz_fail("cli_volume", "--spacing %g accepted", v.spacing[a]);
            if ((v.have_type || v.have_offset) && !v.have_dims)
                fuzz_fail("cli_volume", "--type/--offset accepted without --dims");
            if ((unsigned)v.load.raw.type > VIO_F32LE)
                fuzz_fail("cli_volume", "raw type %d", (int)v.load.raw.type);
        }
    }
    free(block);
    return 0;
}
