/* crt0.S - reset code for rv32imc on qemu-system-riscv32 -M virt -bios none: QEMU loads the ELF into
 * RAM and jumps to _start in machine mode on hart 0 (the only hart with -smp 1). */
    .section .text.start, "ax"
    .global _start
_start:
    .option push
    .option norelax
    la gp, __global_pointer$
    .option pop
    la sp, _estack
    la t0, trap_entry
    csrw mtvec, t0
    /* clear .bss */
    la t0, _sbss
    la t1, _ebss
1:  bgeu t0, t1, 2f
    sw zero, 0(t0)
    addi t0, t0, 4
    j 1b
2:  call port_start
3:  j 3b

    /* Any trap (illegal instruction, misaligned access, access fault) is a fatal error here. */
    .balign 4
trap_entry:
    la sp, _estack
    csrr a0, mcause
    csrr a1, mepc
    call port_trap
4:  j 4b
