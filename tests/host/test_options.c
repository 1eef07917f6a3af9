/*
 * test_options.c - the option table's generated texts (make test-host).
 *
 *   test_options            checks that cli_volume_usage (a string constant, because
 *                           cli/commands.h declares it as one) is exactly what the table's
 *                           volume rows generate, so the help of info/convert/export-c cannot
 *                           drift from the ranges the parser enforces; exit 0 or 1
 *   test_options --print    prints the generated text (to update cli_volume_usage)
 */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "cli/options.h"

int main(int argc, char **argv)
{
    char buf[8192];
    size_t n = cli_volume_usage_generated(buf, sizeof buf);
    if (argc > 1 && !strcmp(argv[1], "--print")) {
        fputs(buf, stdout);
        return 0;
    }
    if (n + 1 >= sizeof buf) {
        printf("test_options: FAIL: the generated volume usage does not fit %zu bytes\n", sizeof buf);
        return 1;
    }
    if (strcmp(buf, cli_volume_usage) != 0) {
        printf("test_options: FAIL: cli_volume_usage differs from the option table's volume rows;"
               " generated:\n%s", buf);
        return 1;
    }
    printf("test_options: cli_volume_usage matches the option table (%zu bytes)\n", n);
    return 0;
}
