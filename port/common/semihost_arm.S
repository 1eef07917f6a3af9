/* semihost_arm.S - the semihosting trap for Thumb (ARMv6-M and ARMv7-M): BKPT 0xAB. */
    .syntax unified
    .thumb
    .text
    .global semihost_call
    .type semihost_call, %function
    .thumb_func
semihost_call:
    bkpt 0xab          /* r0 = operation, r1 = argument block; result in r0 */
    bx lr
    .size semihost_call, . - semihost_call
