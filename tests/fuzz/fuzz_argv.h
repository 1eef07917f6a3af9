/*
 * fuzz_argv.h - an argv from a fuzz input: "qvr", "render", then the input split at NUL bytes
 * (at most FUZZ_MAX_ARGS arguments), each a NUL-terminated copy in one malloc'd block so that
 * ASan sees reads past an argument's end.
 */
#ifndef QVR_FUZZ_ARGV_H
#define QVR_FUZZ_ARGV_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_MAX_ARGS 64

/** Fills argv (room for FUZZ_MAX_ARGS + 3 entries, NULL-terminated) and returns argc; *block
 *  is to be freed. */
static int fuzz_argv(const uint8_t *data, size_t size, char **argv, char **block)
{
    char *copy = malloc(size + 1);
    if (!copy)
        abort();
    memcpy(copy, data, size);
    copy[size] = '\0';
    int argc = 0;
    argv[argc++] = (char *)"qvr";
    argv[argc++] = (char *)"render";
    char *p = copy, *end = copy + size;
    while (p <= end && argc < FUZZ_MAX_ARGS + 2) {
        argv[argc++] = p;
        p += strlen(p) + 1;
    }
    argv[argc] = NULL;
    *block = copy;
    return argc;
}

#endif
