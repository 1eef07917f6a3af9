/* BBC micro:bit (nRF51822) under QEMU: 256 KiB flash at 0, 16 KiB SRAM at 0x20000000. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
__stack_size = 2K;
