/*
 * json_out.h - the small pieces of JSON output the host commands share (`--json` of qvr info,
 * qvr tf auto, ...).
 */
#ifndef QVR_HOST_JSON_OUT_H
#define QVR_HOST_JSON_OUT_H

#include <stdio.h>

/** Writes s as a JSON string: quoted, with quotes, backslashes and control characters escaped. */
void json_string(FILE *o, const char *s);

#endif
