/*
 * port_template.c - a commented starting point for porting qvr to a new board.
 *
 * Copy this file to port/<your-board>/port_<your-board>.c, fill in every TODO, and link it with
 * the core (the src/ sources, or the libqvr.a the Makefile builds for your CPU) and your application.
 * The interface is declared in port/port.h; the ports in this tree show complete examples:
 *   port/host/port_host.c          stdio (Linux, qemu-user)
 *   port/cortex-m/                 vector table, reset code, SysTick, semihosting (QEMU boards)
 *   port/riscv-virt/               crt0, 16550 UART, sifive_test exit, semihosting files
 *
 * What the core needs from you is only working memory and a sink for finished strips; everything
 * else here (clock, console, exit) is for the application and the tests. The core itself never
 * calls the port: the application does, e.g.
 *
 *     size_t size;
 *     unsigned char *mem = port_work_memory(&size);
 *     qvr_context *ctx = (qvr_context *)mem;                  // or a static qvr_context
 *     size_t need = qvr_mem_required(&vol, &cfg);            // check need <= size - context
 *     qvr_init(ctx, mem + sizeof *ctx, size - sizeof *ctx, &vol, &cfg);
 *     qvr_set_tf(ctx, points, n);
 *     port_frame_begin("frame", cfg.width, cfg.height, qvr_pixel_bytes(cfg.format));
 *     qvr_render(ctx, &cam, my_sink, NULL, NULL);            // my_sink calls port_frame_strip()
 *     port_frame_end();
 *
 * Rules of thumb:
 *   - Keep the core's build flags (-std=c99 -ffreestanding -fno-builtin); the core needs only
 *     gcc's own headers and libgcc (and memcpy/memset, see port/common/mini_libc.c).
 *   - The working memory must be 4-byte aligned (8 is better) and stay untouched while a context
 *     uses it; the strip buffer lives in it, so a display driver may DMA from the pixels it is
 *     handed until port_frame_strip() returns, not longer.
 *   - RGB565 and RGBA16 pixels are uint16_t in the CPU's byte order: swap them in
 *     port_frame_strip() if your display wants the other order.
 */
#include "port.h"

/* TODO: your board's registers, e.g. the UART and the display controller. */

void port_init(void)
{
    /* TODO: clocks, pins, UART, the display, and a free-running cycle counter (DWT CYCCNT on a
     * Cortex-M3/M4/M7: set DEMCR.TRCENA, then DWT_CTRL.CYCCNTENA; SysTick everywhere else). */
}

uint32_t port_cycles(void)
{
    /* TODO: read the cycle counter; return 0 if the board has none (benchmarks then say so). */
    return 0;
}

uint32_t port_cycles_hz(void)
{
    /* TODO: the counter's rate, e.g. SystemCoreClock. */
    return 0;
}

void *port_work_memory(size_t *size)
{
    /* TODO: hand out free RAM. A static array is the simplest; the linker-script ports in this tree
     * use everything between the end of .bss and the bottom of the stack instead. */
    static unsigned char work[16 * 1024] __attribute__((aligned(8)));
    *size = sizeof work;
    return work;
}

size_t port_stack_peak(size_t *limit)
{
    /* TODO: paint the stack at reset and measure it (port/common/stack_paint.h, as
     * port/cortex-m/startup.c does), or report that it is not measured: */
    *limit = 0;
    return 0;
}

void port_console_write(const char *s)
{
    /* TODO: send the characters to a UART (poll its "transmit empty" flag), an RTT buffer or
     * semihosting (port/common/semihost.h: semihost_write0). */
    (void)s;
}

bool port_frame_begin(const char *name, uint32_t width, uint32_t height, uint32_t bytes_per_pixel)
{
    /* TODO: a display: set the drawing window to width x height. A file system: open NAME.raw.
     * Return false if that fails. */
    (void)name;
    (void)width;
    (void)height;
    (void)bytes_per_pixel;
    return true;
}

bool port_frame_strip(uint32_t y0, uint32_t rows, const void *pixels, size_t stride_bytes)
{
    /* TODO: copy rows [y0, y0+rows) out; rows are stride_bytes apart, each width*bytes_per_pixel
     * bytes long. Return false on an error (the application then stops the frame). */
    (void)y0;
    (void)rows;
    (void)pixels;
    (void)stride_bytes;
    return true;
}

bool port_frame_end(void)
{
    /* TODO: wait for the last transfer, or close the file. */
    return true;
}

int port_args(char *buf, size_t size)
{
    /* Boards without a command line return -1 and an empty string. */
    if (size)
        buf[0] = '\0';
    return -1;
}

void port_exit(int status)
{
    /* TODO: report status (a LED, a debugger breakpoint, semihosting SYS_EXIT_EXTENDED), then stop. */
    (void)status;
    for (;;) {
    }
}

/* TODO: your reset code calls this sequence (the tree's ports do it in Reset_Handler/port_start):
 *     port_init();
 *     port_exit(app_main());
 */
