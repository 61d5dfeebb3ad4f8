/* Kernel and noise of the AO pass, on the CPU, from a seeded generator. */
#include <math.h>

#include "rng.h"
#include "ssao.h"

void ssao_make_kernel(int n, uint32_t seed, float *out4)
{
    rng_pcg32 r = rng_pcg32_seed(seed, 0x6b65726eu);
    for (int i = 0; i < n; i++) {
        /* A direction in the upper hemisphere (z up), a length in [0, 1), */
        float v[3], len;
        do {
            v[0] = rng_pcg32_float(&r) * 2.0f - 1.0f;
            v[1] = rng_pcg32_float(&r) * 2.0f - 1.0f;
            v[2] = rng_pcg32_float(&r);
            len = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        } while (!(len > 1e-6f));
        float t = (float)i / (float)n;
        /* then the design's centre bias: scale = lerp(0.1, 1, (i/N)^2). */
        float scale = 0.1f + 0.9f * t * t;
        float s = rng_pcg32_float(&r) * scale / len;
        for (int k = 0; k < 3; k++)
            out4[i * 4 + k] = v[k] * s;
        out4[i * 4 + 3] = 0.0f;
    }
}

void ssao_make_noise(int size, uint32_t seed, float *out2)
{
    /* Unit vectors in the tangent plane (z = 0): rotations about the normal. */
    rng_pcg32 r = rng_pcg32_seed(seed, 0x6e6f6973u);
    for (int i = 0; i < size * size; i++) {
        float a = rng_pcg32_float(&r) * 2.0f * (float)M_PI;
        out2[i * 2] = cosf(a);
        out2[i * 2 + 1] = sinf(a);
    }
}

uint32_t ssao_noise_seed(const ssao_desc *d)
{
    /* A tile per frame: the seed and the frame hashed together, so that
     * neighbouring frames' tiles are unrelated. */
    return d->noise_per_frame ? (uint32_t)rng_hash64(((uint64_t)d->seed << 32) | d->frame) : d->seed;
}
