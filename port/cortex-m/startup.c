/*
 * startup.c - vector table and reset code for the Cortex-M ports (M0, M3, M4F), no vendor HAL.
 * Memory layout comes from cortex-m.ld: .data is copied from flash, .bss cleared, the stack sits at
 * the top of RAM and the free RAM between them is the renderer's working memory.
 */
#include <stdint.h>

#include "port.h"
#include "semihost.h"
#include "stack_paint.h"

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];
extern unsigned char __work_start[], __work_end[];

void Reset_Handler(void);
static void Fault_Handler(void);
void SysTick_Handler(void);

/* Writes the fault name and exits with status 70 instead of QEMU's "Lockup" (status 134). */
static void Fault_Handler(void)
{
    semihost_write0("FATAL: CPU fault (HardFault/NMI/MemManage/BusFault/UsageFault)\n");
    semihost_exit(70);
}

static void Default_Handler(void)
{
    semihost_write0("FATAL: unexpected interrupt\n");
    semihost_exit(71);
}

/* The first 16 entries (ARMv7-M; ARMv6-M uses the same slots and reserves the rest). */
__attribute__((section(".vectors"), used)) static void (*const vector_table[16])(void) = {
    (void (*)(void))(uintptr_t)_estack, /* initial stack pointer */
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage (v7-M) */
    Fault_Handler, /* BusFault (v7-M) */
    Fault_Handler, /* UsageFault (v7-M) */
    0, 0, 0, 0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMonitor (v7-M) */
    0,
    Default_Handler, /* PendSV */
    SysTick_Handler,
};

void Reset_Handler(void)
{
    for (uint32_t *s = _sidata, *d = _sdata; d < _edata;)
        *d++ = *s++;
    for (uint32_t *d = _sbss; d < _ebss;)
        *d++ = 0;
    port_stack_paint(__work_end);
#if defined(__ARM_FP)
    /* Cortex-M4F: grant CP10/CP11 (the FPU) full access, so code built for the hard-float ABI may
     * use it. The core itself is integer-only; this only keeps the ABI honest. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
#endif
    port_init();
    port_exit(app_main());
}

void *port_work_memory(size_t *size)
{
    *size = (size_t)(__work_end - __work_start);
    return __work_start;
}

size_t port_stack_peak(size_t *limit)
{
    return port_stack_depth(__work_end, (const unsigned char *)_estack, limit);
}
