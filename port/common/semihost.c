/* semihost.c - the portable part of the semihosting calls (see semihost.h). */
#include "semihost.h"

/* ADP_Stopped_ApplicationExit: the reason code of a normal exit. */
#define SH_ADP_STOPPED_APPLICATION_EXIT 0x20026u

static size_t c_strlen(const char *s)
{
    size_t n = 0;
    while (s[n])
        n++;
    return n;
}

void semihost_write0(const char *s) { semihost_call(SH_SYS_WRITE0, s); }

int semihost_open(const char *path, int mode)
{
    uintptr_t block[3] = {(uintptr_t)path, (uintptr_t)mode, (uintptr_t)c_strlen(path)};
    return (int)semihost_call(SH_SYS_OPEN, block);
}

size_t semihost_write(int handle, const void *buf, size_t len)
{
    uintptr_t block[3] = {(uintptr_t)handle, (uintptr_t)buf, (uintptr_t)len};
    return (size_t)semihost_call(SH_SYS_WRITE, block);
}

int semihost_close(int handle)
{
    uintptr_t block[1] = {(uintptr_t)handle};
    return (int)semihost_call(SH_SYS_CLOSE, block);
}

int semihost_cmdline(char *buf, size_t size)
{
    uintptr_t block[2] = {(uintptr_t)buf, (uintptr_t)size};
    if (size == 0)
        return -1;
    buf[0] = '\0';
    if (semihost_call(SH_SYS_GET_CMDLINE, block) != 0)
        return -1;
    return (int)block[1];
}

void semihost_exit(int status)
{
    uintptr_t block[2] = {SH_ADP_STOPPED_APPLICATION_EXIT, (uintptr_t)(intptr_t)status};
    semihost_call(SH_SYS_EXIT_EXTENDED, block);
    /* A host without SYS_EXIT_EXTENDED: plain SYS_EXIT (32-bit: the reason code itself, 0/1 only). */
    semihost_call(SH_SYS_EXIT, (const void *)(uintptr_t)(status == 0 ? SH_ADP_STOPPED_APPLICATION_EXIT : 0x20023u));
    for (;;) {
    }
}
