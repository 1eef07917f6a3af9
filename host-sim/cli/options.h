/*
 * options.h - the one option table of `qvr`: every option of render, reference, stream and the
 * volume options of info, convert and export-c is one row (name, kind, range, the cli_options
 * field it sets, the commands it applies to, the methods / integrations / other settings it
 * needs, its help text). Parsing, validation, the refusal of options that do not apply, and
 * `qvr help [CMD]` are all generated from the rows, so a message and the help can never
 * disagree on a range. qvr remap's options (the colour mapping and the image outputs) are rows
 * too.
 *
 * Rules the table enforces for every command:
 *  - an option is given at most once (a repeat is refused with one line);
 *  - options of one exclusive group (--volume/--demo, --ortho/--perspective, --stats/--stats-json,
 *    --window/--window-pct, --device/--dump-dir, --tf2d/--iso) exclude each other;
 *  - an option of another command, or one the chosen method, integration, projection, format or
 *    order ignores, is refused with one line naming the option and why; so is a lighting option
 *    without the model that uses it (--ambient, --diffuse, --specular, --shininess need --shade;
 *    --light, --light2 need --shade or --scatter; --gradient, --normals need --shade, --tf2d or
 *    --iso; --albedo, --light-grid need --scatter; --iso-width, --gmag-max need --iso; --tf is
 *    refused with --tf2d, whose table replaces it; the mapping options --hue-range ...
 *    --val-curve need --map (qvr remap: mdi by default), --exposure is refused with --map,
 *    --refine with --map or --save-quantities, --quantities-stop-early needs one of them);
 *  - --integrate names an integration its method computes with (mip: not preint; vbuffer: cell
 *    only, which is also its integration when --integrate is not given, cli_integration).
 */
#ifndef QVR_HOST_OPTIONS_H
#define QVR_HOST_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

/* The commands, as bits of a row's command set. */
enum {
    CLI_CMD_RENDER = 1u << 0,
    CLI_CMD_REFERENCE = 1u << 1,
    CLI_CMD_STREAM = 1u << 2,
    CLI_CMD_INFO = 1u << 3,
    CLI_CMD_CONVERT = 1u << 4,
    CLI_CMD_EXPORT_C = 1u << 5,
    CLI_CMD_REMAP = 1u << 6,
};

/** Rows in the table (an upper bound, for the per-option "given" flags of cli_options). */
#define CLI_MAX_OPTIONS 96

/** The command bit of a command name ("render", ...), or 0 if it is none of the seven. */
unsigned cli_command_bit(const char *name);

/** The name of a command bit ("render", ...). */
const char *cli_command_name(unsigned bit);

/** Prints the help of every option of command cmd (a CLI_CMD_* bit), grouped, with the ranges
 *  and defaults taken from the rows. */
void cli_print_options_help(FILE *f, unsigned cmd);

/** Writes into buf the help lines of the volume options shared by info, convert and export-c
 *  (exactly what cli_volume_usage must say; tests/host/test_options.c checks that it does).
 *  Returns the length written (truncated at buflen - 1). */
size_t cli_volume_usage_generated(char *buf, size_t buflen);

#endif
