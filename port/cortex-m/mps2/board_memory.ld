/* MPS2 AN385/AN386 under QEMU: 4 MiB SSRAM1 at 0 (code), 4 MiB SSRAM2/3 at 0x20000000 (data). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
__stack_size = 16K;
