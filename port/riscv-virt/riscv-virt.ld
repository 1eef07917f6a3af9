/* riscv-virt.ld - rv32imc on QEMU virt: everything in RAM at 0x80000000 (QEMU loads the ELF there).
 * 16 MiB of the board's 128 MiB are used; the work area lies between .bss and the stack. */
MEMORY
{
    RAM (rwx) : ORIGIN = 0x80000000, LENGTH = 16M
}
__stack_size = 64K;

ENTRY(_start)

SECTIONS
{
    .text : {
        KEEP(*(.text.start))
        *(.text .text.*)
        . = ALIGN(4);
    } > RAM
    .rodata : {
        *(.rodata .rodata.* .srodata .srodata.*)
        . = ALIGN(4);
    } > RAM
    .data : {
        __global_pointer$ = . + 0x800;
        *(.data .data.* .sdata .sdata.*)
        . = ALIGN(4);
    } > RAM
    .bss (NOLOAD) : {
        _sbss = .;
        *(.sbss .sbss.* .bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        _ebss = .;
    } > RAM
    _estack = ORIGIN(RAM) + LENGTH(RAM);
    __work_start = _ebss;
    __work_end = _estack - __stack_size;
    ASSERT(__work_end >= __work_start, "RAM overflow")
    /DISCARD/ : { *(.comment) *(.riscv.attributes) }
}
