/*
 * semihost.h - ARM semihosting calls (also used by RISC-V, which adopted the same interface).
 * QEMU implements them with -semihosting-config enable=on,target=native: files are opened in
 * QEMU's current directory, console output (SYS_WRITE0) arrives on QEMU's stderr.
 */
#ifndef QVR_SEMIHOST_H
#define QVR_SEMIHOST_H

#include <stddef.h>
#include <stdint.h>

/* Operation numbers of the semihosting specification (ARM IHI 0057). */
enum {
    SH_SYS_OPEN = 0x01,
    SH_SYS_CLOSE = 0x02,
    SH_SYS_WRITE0 = 0x04,
    SH_SYS_WRITE = 0x05,
    SH_SYS_GET_CMDLINE = 0x15,
    SH_SYS_EXIT = 0x18,
    SH_SYS_EXIT_EXTENDED = 0x20
};

/* The one architecture-specific piece: the trap (bkpt 0xab on ARM, the slli/ebreak/srai sequence on
 * RISC-V), in semihost_<arch>.S. Returns the host's r0 / a0. */
intptr_t semihost_call(uintptr_t op, const void *arg);

void semihost_write0(const char *s);
/* mode: the semihosting fopen mode index (4 = "w", 5 = "wb"). Returns a handle or -1. */
int semihost_open(const char *path, int mode);
/* Returns the number of bytes NOT written (0 on success). */
size_t semihost_write(int handle, const void *buf, size_t len);
int semihost_close(int handle);
/* Fills buf with the command line (QEMU: the arg=... words of -semihosting-config). -1 on error. */
int semihost_cmdline(char *buf, size_t size);
/* SYS_EXIT_EXTENDED: on 32-bit ARM and RISC-V plain SYS_EXIT can report only 0 or 1. */
__attribute__((noreturn)) void semihost_exit(int status);

#endif
