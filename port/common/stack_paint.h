/*
 * stack_paint.h - stack depth measurement of the bare-metal ports (port_stack_peak, port.h): the
 * stack [bottom, top) is painted with a pattern at reset, below the frames already in use, and the
 * lowest word that no longer holds it marks the deepest point the stack reached.
 */
#ifndef QVR_PORT_STACK_PAINT_H
#define QVR_PORT_STACK_PAINT_H

#include <stddef.h>
#include <stdint.h>

#define PORT_STACK_PATTERN 0x5AC3A55Au
/* Words left unpainted below the painter's own frame. */
#define PORT_STACK_MARGIN 64u

/* Paints [bottom, the caller's frame - PORT_STACK_MARGIN). Call it once, first thing at reset. */
static inline void port_stack_paint(unsigned char *bottom)
{
    volatile uint32_t here = 0;
    uint32_t *end = (uint32_t *)(void *)((uintptr_t)&here - PORT_STACK_MARGIN * 4u);
    for (uint32_t *w = (uint32_t *)(void *)bottom; w < end; w++)
        *w = PORT_STACK_PATTERN;
    (void)here;
}

/* The stack's deepest use in bytes: from top down to the lowest overwritten word (the whole size
 * when the bottom word itself is overwritten). */
static inline size_t port_stack_depth(const unsigned char *bottom, const unsigned char *top, size_t *limit)
{
    *limit = (size_t)(top - bottom);
    const uint32_t *w = (const uint32_t *)(const void *)bottom;
    while ((const unsigned char *)w < top && *w == PORT_STACK_PATTERN)
        w++;
    return (size_t)(top - (const unsigned char *)w);
}

#endif
