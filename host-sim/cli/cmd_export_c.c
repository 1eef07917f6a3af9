/* PLACEHOLDER (replaced by its owner before the session ends). */
#include <stdio.h>

#include "cli/commands.h"

const char export_c_usage[] = "qvr export_c: not written yet\n";

int export_c_main(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "qvr: this command is not written yet\n");
    return 2;
}
