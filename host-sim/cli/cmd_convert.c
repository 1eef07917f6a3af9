/* PLACEHOLDER (replaced by its owner before the session ends). */
#include <stdio.h>

#include "cli/commands.h"

const char convert_usage[] = "qvr convert: not written yet\n";

int convert_main(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "qvr: this command is not written yet\n");
    return 2;
}
