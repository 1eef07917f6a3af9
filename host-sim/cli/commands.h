/*
 * commands.h - the commands of `qvr` besides render/reference/compare/stream, each in its own
 * file under cli/, and the volume options they share with --volume.
 *
 *   qvr info FILE [volume options] [--json]           cli/cmd_info.c
 *   qvr convert IN OUT [volume options] [...]          cli/cmd_convert.c
 *   qvr export-c IN --name NAME [...]                  cli/cmd_export_c.c
 *   qvr tf list|show|import|show2d ...                 cli/cmd_tf.c
 *   qvr remap Q.qvrq [mapping options] -o OUT.png      cli/cmd_remap.c (its options are rows
 *                                                      of the option table, cli/options.c)
 *
 * Each *_main gets argv[0] = the program, argv[1] = the command and returns the exit status
 * (0; 2 for bad options or input, with one line on stderr and no output written). Each
 * *_usage is its `qvr help CMD` text (ending in a newline).
 */
#ifndef QVR_HOST_COMMANDS_H
#define QVR_HOST_COMMANDS_H

#include <stdbool.h>
#include <stddef.h>

#include "io/volume_io.h"

/** The volume options of every command that reads a file. */
typedef struct {
    vio_load_opts load;      /* --dims X,Y,Z --type T --offset B (raw), --window LO,HI,
                                --window-pct P1,P2 */
    bool have_dims, have_type, have_offset;
    bool have_spacing;       /* --spacing SX,SY,SZ: overrides the file's spacing */
    double spacing[3];
} cli_volume_args;

/** Sets the defaults (format auto, raw type u8, offset 0, no window). */
void cli_volume_defaults(cli_volume_args *v);

/** Parses the volume option at argv[*i] (also --opt=value): 1 if it was one (*i advanced past
 *  it), 0 if not, -1 on a bad or missing value (one line in err). cli/cli.c. */
int cli_parse_volume_option(cli_volume_args *v, int argc, char **argv, int *i, char *err,
                            size_t errlen);

/** After parsing: --type/--offset without --dims are refused; fills load.have_raw. */
int cli_volume_check(cli_volume_args *v, char *err, size_t errlen);

/** The volume options' help lines (shared by every command's usage). */
extern const char cli_volume_usage[];

int info_main(int argc, char **argv);
int convert_main(int argc, char **argv);
int export_c_main(int argc, char **argv);
int tf_main(int argc, char **argv);
int remap_main(int argc, char **argv);
extern const char info_usage[];
extern const char convert_usage[];
extern const char export_c_usage[];
extern const char tf_usage[];
extern const char remap_usage[]; /* the text before the table's option list */

#endif
