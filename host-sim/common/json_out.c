/*
 * json_out.c - shared JSON output helpers (json_out.h).
 */
#include "common/json_out.h"

void json_string(FILE *o, const char *s)
{
    fputc('"', o);
    for (; *s; s++) {
        const unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(o, "\\%c", c);
        else if (c < 0x20)
            fprintf(o, "\\u%04x", c);
        else
            fputc(c, o);
    }
    fputc('"', o);
}
