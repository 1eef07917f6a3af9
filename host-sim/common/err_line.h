/*
 * err_line.h - the one-line error messages of the host program. Every host function that can
 * fail writes ONE line (no newline) into a caller's buffer (err, errlen); the command prints it
 * after "qvr CMD: " and exits 2. err_set guarantees the "one line": control characters that a
 * quoted value or a file's header may carry (newline, CR, NUL-free binary) become '?'.
 */
#ifndef QVR_HOST_ERR_LINE_H
#define QVR_HOST_ERR_LINE_H

#include <stddef.h>

/** printf into err (truncated to errlen - 1 characters), control characters made '?'; does
 *  nothing when err is NULL or errlen 0. */
void err_set(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
