/* pnl_prng.h - the pnl runtime's pseudo-random generator, in C99.
 *
 * xoshiro256** (Blackman & Vigna, 2018) seeded by four SplitMix64 outputs,
 * bit for bit the generator of the Python runtime (pnl/runtime/prng.py and
 * docs/runtime.md), so that generated C and the interpreter draw the same
 * durations for the same seed.  Every draw consumes exactly one next_u64.
 *
 * A fixed support file copied beside the generated code.  Everything is
 * `static`, so several generated nets can include it in one program; it
 * uses no heap and no global state: the caller owns the four state words
 * (`uint64_t s[4]`).
 */
#ifndef PNL_PRNG_H
#define PNL_PRNG_H

#include <math.h>
#include <stdint.h>

static inline uint64_t pnl_prng_rotl(uint64_t x, unsigned k)
{
    return (x << k) | (x >> (64U - k));
}

/* Seed: s[0..3] are the first four outputs of SplitMix64 started at x = seed. */
static inline void pnl_prng_seed(uint64_t *s, uint64_t seed)
{
    uint64_t x = seed;
    unsigned i;
    for (i = 0U; i < 4U; i++) {
        uint64_t z;
        x += UINT64_C(0x9E3779B97F4A7C15);
        z = x;
        z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
        s[i] = z ^ (z >> 31);
    }
}

/* One xoshiro256** output. */
static inline uint64_t pnl_prng_next_u64(uint64_t *s)
{
    const uint64_t result = pnl_prng_rotl(s[1] * 5U, 7U) * 9U;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = pnl_prng_rotl(s[3], 45U);
    return result;
}

/* A double in [0, 1): the top 53 bits of one output times 2^-53. */
static inline double pnl_prng_next_double(uint64_t *s)
{
    return (double)(pnl_prng_next_u64(s) >> 11) * (1.0 / 9007199254740992.0);
}

/* An integer in [low, high]: low + next_u64() % (high - low + 1). */
static inline uint64_t pnl_prng_uniform(uint64_t *s, uint64_t low, uint64_t high)
{
    return low + pnl_prng_next_u64(s) % (high - low + 1U);
}

/* floor(-mean * log(1.0 - u)) for one u = next_double(), clamped to [0, limit]. */
static inline uint64_t pnl_prng_exponential_ticks(uint64_t *s, double mean, uint64_t limit)
{
    const double u = pnl_prng_next_double(s);
    const double v = floor(-mean * log(1.0 - u));
    if (!(v > 0.0)) {
        return 0U;
    }
    if (v >= (double)limit) {
        return limit;
    }
    return (uint64_t)v;
}

#endif /* PNL_PRNG_H */
