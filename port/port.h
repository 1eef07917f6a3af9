/*
 * port.h - the board-agnostic port interface of qvr.
 *
 * The core (src/) is freestanding and does no I/O: it renders into a strip buffer and hands each
 * finished strip to a sink. A port supplies everything around it that depends on the board:
 *   - a clock or cycle counter            port_cycles(), port_cycles_hz()
 *   - the frame sink (strips of rows)     port_frame_begin(), port_frame_strip(), port_frame_end()
 *   - a console for logs                  port_console_write()
 *   - start-up arguments (optional)       port_args()
 *   - exit with a status                  port_exit()
 * plus port_init(), called once before anything else.
 *
 * Ports in this tree:
 *   port/host/        hosted C (stdio): x86-64 and the qemu-user targets aarch64, armhf, s390x, powerpc
 *   port/cortex-m/    Cortex-M4F (mps2-an386), Cortex-M3 (mps2-an385), Cortex-M0 (microbit);
 *                     our own vector table, reset code and linker script; semihosting I/O
 *   port/riscv-virt/  rv32imc on qemu-system-riscv32 -M virt: 16550 UART console, sifive_test exit,
 *                     semihosting file I/O for frames
 *   port/port_template.c  a commented, copyable starting point for a new board
 *
 * Nothing here allocates; every function may be called from a single thread only.
 */
#ifndef QVR_PORT_H
#define QVR_PORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** One-time board set-up (clocks, UART, cycle counter). Call first. */
void port_init(void);

/** Free-running cycle (or tick) counter; wraps modulo 2^32. 0 forever if the board has none. */
uint32_t port_cycles(void);

/** Rate of port_cycles() in Hz, 0 if unknown. */
uint32_t port_cycles_hz(void);

/**
 * The board's free RAM for the renderer's working memory (qvr_mem_required() bytes are carved out
 * of it by the application): on bare-metal ports, everything between the end of .bss and the
 * bottom of the stack. Sets *size to its length in bytes; the block is 8-byte aligned.
 */
void *port_work_memory(size_t *size);

/**
 * How deep the stack has gone so far, in bytes, with the stack's size in *limit; both 0 where the
 * port does not measure it. Bare-metal ports paint their stack at reset and find the deepest word
 * written: a peak equal to *limit means the stack reached its end, so it may have run on into the
 * working memory below it (port_work_memory's block ends where the stack begins).
 */
size_t port_stack_peak(size_t *limit);

/** Writes a NUL-terminated string to the console (no newline added). */
void port_console_write(const char *s);

/**
 * Starts a frame called name (letters, digits, '-', '_', '.'): the port opens its output for it
 * (a file NAME.raw on semihosting or hosted ports, a display on a real board).
 * Returns false if the output cannot be opened.
 */
bool port_frame_begin(const char *name, uint32_t width, uint32_t height, uint32_t bytes_per_pixel);

/**
 * Hands over rows [y0, y0+rows) of the frame started last: rows*width*bytes_per_pixel bytes of
 * pixels, stride_bytes from one row to the next. Same signature as the core's qvr_sink_fn minus the
 * user pointer, so a port can pass strips straight to a display. Returns false on an output error.
 */
bool port_frame_strip(uint32_t y0, uint32_t rows, const void *pixels, size_t stride_bytes);

/** Finishes the frame (closes the file, flushes the display). Returns false on an output error. */
bool port_frame_end(void);

/**
 * Copies the start-up argument string (space-separated words; hosted: argv[1..] joined by spaces;
 * semihosting: SYS_GET_CMDLINE) into buf, NUL-terminated. Returns its length, or -1 when the board
 * has no arguments (then buf holds "").
 */
int port_args(char *buf, size_t size);

/** Ends the program with status (0 = success). Never returns. */
__attribute__((noreturn)) void port_exit(int status);

/**
 * The application's entry point, defined by the application (not by the port). The port's start-up
 * code (reset handler, or main() on hosted ports) calls port_init(), then app_main(), then
 * port_exit() with its return value.
 */
int app_main(void);

#ifdef __cplusplus
}
#endif

#endif /* QVR_PORT_H */
