/*
 * port_cortex_m.c - the Cortex-M boards' clock, console and exit.
 * Console and exit use semihosting (QEMU: -semihosting-config enable=on,target=native; the console
 * text arrives on QEMU's stderr). The cycle counter is SysTick (24 bits, extended to 32 by its
 * wrap interrupt): every Cortex-M has it, unlike the DWT cycle counter, which QEMU does not model.
 * Under QEMU SysTick follows virtual time, not executed instructions: instruction counts come from
 * the TCG plugin (tests/targets/insn_count.c).
 */
#include "port.h"
#include "semihost.h"

#ifndef PORT_CPU_HZ
#define PORT_CPU_HZ 25000000u /* MPS2 FPGA images run their CPU at 25 MHz */
#endif

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_RELOAD 0x00FFFFFFu

static volatile uint32_t systick_wraps;

void SysTick_Handler(void) { systick_wraps++; }

void port_init(void)
{
    SYST_RVR = SYST_RELOAD;
    SYST_CVR = 0;
    SYST_CSR = 7u; /* enable, interrupt on wrap, processor clock */
}

uint32_t port_cycles(void)
{
    uint32_t hi, lo;
    do {
        hi = systick_wraps;
        lo = SYST_RELOAD - (SYST_CVR & SYST_RELOAD);
    } while (hi != systick_wraps);
    return (hi << 24) + lo;
}

uint32_t port_cycles_hz(void) { return PORT_CPU_HZ; }

void port_console_write(const char *s) { semihost_write0(s); }

void port_exit(int status) { semihost_exit(status); }
