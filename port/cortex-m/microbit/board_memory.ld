/* BBC micro:bit (nRF51822) under QEMU: 256 KiB flash at 0, 16 KiB SRAM at 0x20000000. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
/* 4 KiB: the deepest test scene's stack reaches 3,752 bytes at -Os (the shaded and splatting
 * paths; measured by port_stack_peak, which every test run prints and checks). The 2 KiB it had
 * before were too few: its frames ran up to 1.7 KB on into the top of the working memory, which
 * only scenes with little working memory left untouched. */
__stack_size = 4K;
