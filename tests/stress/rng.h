/*
 * rng.h - the stress campaign's pseudo-random numbers: splitmix64, seeded per scene, so a scene is
 * a pure function of its 64-bit seed (replay with `make stress SEED=...`). Integer-only state
 * updates; the double helpers use exact conversions, so every build (-O0..-O3, sanitizers)
 * draws the same numbers.
 */
#ifndef QVR_STRESS_RNG_H
#define QVR_STRESS_RNG_H

#include <math.h>
#include <stdint.h>

typedef struct { uint64_t s; } stress_rng;

static inline uint64_t rng_u64(stress_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform integer in [lo, hi] (inclusive); the modulo bias is irrelevant here. */
static inline int64_t rng_range(stress_rng *r, int64_t lo, int64_t hi)
{
    uint64_t span = (uint64_t)(hi - lo) + 1u;
    return span == 0 ? (int64_t)rng_u64(r) : lo + (int64_t)(rng_u64(r) % span);
}

/* Uniform double in [0, 1): 53 random bits, exact. */
static inline double rng_unit(stress_rng *r)
{
    return (double)(rng_u64(r) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double rng_uniform(stress_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * rng_unit(r);
}

/* Log-uniform in [lo, hi], lo > 0. */
static inline double rng_logu(stress_rng *r, double lo, double hi)
{
    return exp(log(lo) + (log(hi) - log(lo)) * rng_unit(r));
}

/* true with probability p. */
static inline int rng_chance(stress_rng *r, double p)
{
    return rng_unit(r) < p;
}

#endif
