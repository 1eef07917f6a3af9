/*
 * cortex-m.ld - the one linker script of the three ARM boards: flash (or code RAM) at 0, RAM at
 * 0x20000000. The board's sizes come from board_memory.ld, found on the -L path:
 *   port/cortex-m/mps2/board_memory.ld      mps2-an385 (M3), mps2-an386 (M4F): 4 MiB + 4 MiB
 *   port/cortex-m/microbit/board_memory.ld  microbit (nRF51822, M0): 256 KiB flash, 16 KiB RAM
 * Between .bss and the stack lies the work area handed out by port_work_memory().
 */
INCLUDE board_memory.ld

ENTRY(Reset_Handler)

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        . = ALIGN(4);
    } > FLASH

    .rodata : {
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx .ARM.exidx.*) } > FLASH

    .data : {
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : {
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        _ebss = .;
    } > RAM

    _estack = ORIGIN(RAM) + LENGTH(RAM);
    __work_start = _ebss;
    __work_end = _estack - __stack_size;
    ASSERT(__work_end >= __work_start, "RAM overflow: .data + .bss + stack do not fit")

    /DISCARD/ : { *(.comment) *(.ARM.attributes) }
}
