/* rng: small deterministic generators shared by the renderers.
 *
 * PCG32 (O'Neill 2014) for sequential streams (the SSAO kernel and noise),
 * and a 64-bit mixing hash (SplitMix64 finaliser) for per-pixel seeds that
 * do not depend on the order pixels are visited, so results are identical
 * whatever the thread count.
 */
#ifndef RNG_H
#define RNG_H

#include <stdint.h>

/* Every seed a user gives (the kernel's, the reference's) is any 32-bit
 * value: the render flags, a sweep file and a record take the same range. */
#define RNG_SEED_MAX 4294967295.0

typedef struct rng_pcg32 {
    uint64_t state, inc;
} rng_pcg32;

static inline uint32_t rng_pcg32_next(rng_pcg32 *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
}

static inline rng_pcg32 rng_pcg32_seed(uint64_t seed, uint64_t stream)
{
    rng_pcg32 r = {0u, (stream << 1u) | 1u};
    rng_pcg32_next(&r);
    r.state += seed;
    rng_pcg32_next(&r);
    return r;
}

/* Uniform in [0, 1), 24 bits: exactly representable as float. */
static inline float rng_pcg32_float(rng_pcg32 *r)
{
    return (float)(rng_pcg32_next(r) >> 8) * 0x1p-24f;
}

static inline uint64_t rng_hash64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

static inline uint64_t rng_hash3(uint64_t a, uint64_t b, uint64_t c)
{
    return rng_hash64(a ^ rng_hash64(b ^ rng_hash64(c)));
}

#endif
