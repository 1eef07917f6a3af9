/*
 * test_common.h - small helpers shared by the cmocka tests: a seeded deterministic PRNG (so a
 * failure reproduces exactly) and cmocka's required includes in the order it wants them.
 */
#ifndef QVR_TEST_COMMON_H
#define QVR_TEST_COMMON_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

/* splitmix64: tiny, good enough for test inputs, identical on every host. */
typedef struct {
    uint64_t s;
} test_rng;

static inline uint64_t rng_u64(test_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline uint32_t rng_u32(test_rng *r) { return (uint32_t)(rng_u64(r) >> 32); }

/* Uniform double in [0, 1). */
static inline double rng_unit(test_rng *r) { return (double)(rng_u64(r) >> 11) * 0x1.0p-53; }

/* Uniform double in [lo, hi). */
static inline double rng_range(test_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * rng_unit(r);
}

/* A 32-bit value with a random number of significant bits (0..32), so small and large
 * magnitudes are both well represented (uniform u32 almost never has a zero top half). */
static inline uint32_t rng_u32_spread(test_rng *r)
{
    unsigned bits = (unsigned)(rng_u64(r) % 33u);
    uint32_t v = rng_u32(r);
    return bits == 0 ? 0u : bits == 32 ? v : v & ((1u << bits) - 1u);
}

/* Seed: fixed by default (reproducible CI), overridable with QVR_TEST_SEED=N to explore. */
static inline uint64_t test_seed(uint64_t fallback)
{
    const char *e = getenv("QVR_TEST_SEED");
    return e && *e ? strtoull(e, NULL, 0) : fallback;
}

#endif
