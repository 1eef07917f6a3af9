/*
 * fuzz_cli.c - libFuzzer harness: the render options' parser (cli/cli.c): cli_parse on argv = qvr render + the
 * input split at NUL bytes (then, like a command with options of its own, cli_parse_option one
 * option at a time, skipping what is not a render option). The values are checked by the
 * parser's own contract: 0 or -1, one line in err.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

#include "cli/cli.h"
#include "fuzz_argv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *argv[FUZZ_MAX_ARGS + 3], *block;
    int argc = fuzz_argv(data, size, argv, &block);
    char err[512];

    cli_options o;
    cli_defaults(&o);
    memset(err, 0x7f, sizeof err);
    int rc = cli_parse(&o, argc, argv, 2, err, sizeof err);
    fuzz_check_err("cli_parse", rc, err, sizeof err);
    if (rc == 0) {
        memset(err, 0x7f, sizeof err);
        fuzz_check_err("cli_check", cli_check(&o, err, sizeof err), err, sizeof err);
    }

    cli_defaults(&o);
    for (int i = 2; i < argc;) {
        int before = i;
        memset(err, 0x7f, sizeof err);
        rc = cli_parse_option(&o, argc, argv, &i, err, sizeof err);
        if (rc == 1) {
            if (i <= before || i > argc)
                fuzz_fail("cli_parse_option", "consumed an option but moved from %d to %d (argc %d)",
                          before, i, argc);
            continue;
        }
        if (rc == 0) {
            if (i != before)
                fuzz_fail("cli_parse_option", "returned 0 but moved from %d to %d", before, i);
            i++; /* not a render option: a command's own, skipped */
            continue;
        }
        fuzz_check_err("cli_parse_option", rc, err, sizeof err);
        break;
    }
    free(block);
    return 0;
}
