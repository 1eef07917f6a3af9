/*
 * tf_auto_driver.c - runs `qvr tf auto` (tf_auto_main) with the words after the program as its
 * options, so that tests/host/test-tf-auto.sh tests the command through the same entry point
 * that `qvr tf` dispatches to: `tf_auto_driver ARGS...` is `qvr tf auto ARGS...`.
 */
#include <stdlib.h>

#include "tf/tf_auto.h"

int main(int argc, char **argv)
{
    char **args = malloc(((size_t)argc + 3) * sizeof *args);
    if (!args)
        return 2;
    args[0] = argv[0];
    args[1] = "tf";
    args[2] = "auto";
    for (int i = 1; i < argc; i++)
        args[i + 2] = argv[i];
    args[argc + 2] = NULL;
    const int rc = tf_auto_main(argc + 2, args);
    free(args);
    return rc;
}
