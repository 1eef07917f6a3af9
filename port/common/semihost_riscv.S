/* semihost_riscv.S - the RISC-V semihosting trap: slli x0,x0,0x1f; ebreak; srai x0,x0,7.
 * The three instructions must be uncompressed and on one page, hence norvc and the alignment. */
    .option push
    .option norvc
    .text
    .balign 16
    .global semihost_call
    .type semihost_call, @function
semihost_call:
    slli x0, x0, 0x1f   /* a0 = operation, a1 = argument block; result in a0 */
    ebreak
    srai x0, x0, 7
    ret
    .size semihost_call, . - semihost_call
    .option pop
