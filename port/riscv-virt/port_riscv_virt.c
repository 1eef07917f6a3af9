/*
 * port_riscv_virt.c - rv32imc on qemu-system-riscv32 -M virt.
 * Console: the 16550 UART at 0x10000000 (QEMU: -serial stdio). Exit: the sifive_test device at
 * 0x100000 (0x5555 = pass, (code << 16) | 0x3333 = exit with code). Cycle counter: the cycle CSR
 * (under QEMU TCG it counts like instret unless -icount is given). Frames: semihosting files.
 */
#include "port.h"
#include "semihost.h"
#include "stack_paint.h"

#define UART_BASE 0x10000000u
#define UART_THR (*(volatile uint8_t *)(UART_BASE + 0))
#define UART_LSR (*(volatile uint8_t *)(UART_BASE + 5))
#define UART_LSR_THRE 0x20u
#define SIFIVE_TEST (*(volatile uint32_t *)0x00100000u)

extern unsigned char __work_start[], __work_end[], _estack[];
void port_start(void);
void port_trap(uint32_t mcause, uint32_t mepc);

void port_init(void) {}

uint32_t port_cycles(void)
{
    uint32_t c;
    __asm__ volatile("csrr %0, cycle" : "=r"(c));
    return c;
}

uint32_t port_cycles_hz(void) { return 0; /* QEMU virt has no fixed CPU clock */ }

static void uart_putc(char c)
{
    while (!(UART_LSR & UART_LSR_THRE)) {
    }
    UART_THR = (uint8_t)c;
}

void port_console_write(const char *s)
{
    for (; *s; s++)
        uart_putc(*s); /* "\n" only: the host-side runner reads lines, a terminal copes */
}

void *port_work_memory(size_t *size)
{
    *size = (size_t)(__work_end - __work_start);
    return __work_start;
}

void port_exit(int status)
{
    int code = status & 0xFFFF;
    SIFIVE_TEST = code == 0 ? 0x5555u : ((uint32_t)code << 16) | 0x3333u;
    for (;;) {
    }
}

static void put_hex(uint32_t v)
{
    char buf[11] = "0x";
    for (int i = 0; i < 8; i++)
        buf[2 + i] = "0123456789abcdef"[(v >> (28 - 4 * i)) & 15];
    buf[10] = '\0';
    port_console_write(buf);
}

void port_trap(uint32_t mcause, uint32_t mepc)
{
    port_console_write("FATAL: trap mcause=");
    put_hex(mcause);
    port_console_write(" mepc=");
    put_hex(mepc);
    port_console_write("\n");
    port_exit(70);
}

void port_start(void)
{
    port_stack_paint(__work_end);
    port_init();
    port_exit(app_main());
}

size_t port_stack_peak(size_t *limit)
{
    return port_stack_depth(__work_end, _estack, limit);
}
