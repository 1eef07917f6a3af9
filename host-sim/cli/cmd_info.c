/* PLACEHOLDER (replaced by its owner before the session ends). */
#include <stdio.h>

#include "cli/commands.h"

const char info_usage[] = "qvr info: not written yet\n";

int info_main(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "qvr: this command is not written yet\n");
    return 2;
}
