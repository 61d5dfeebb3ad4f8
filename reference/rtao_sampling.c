#include "rtao_sampling.h"

#include <math.h>

#include "rng.h"

static uint32_t reverse_bits(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

/* Laine-Karras style hash: each bit only depends on the bits below it, so on
 * bit-reversed input it is a nested uniform (Owen) scramble. */
static uint32_t lk_permute(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

static uint32_t owen_scramble(uint32_t x, uint32_t seed)
{
    return reverse_bits(lk_permute(reverse_bits(x), seed));
}

void rtao_sobol2(uint32_t i, uint32_t seed, float *u, float *v)
{
    /* Dimension 0: van der Corput (bit reversal). Dimension 1: Sobol's
     * second dimension, generator matrix = Pascal matrix mod 2, columns
     * v_k = v_{k-1} ^ (v_{k-1} >> 1). */
    uint32_t x = reverse_bits(i), y = 0, dir = 0x80000000u;
    for (uint32_t bits = i; bits; bits >>= 1, dir ^= dir >> 1)
        if (bits & 1)
            y ^= dir;
    uint32_t sx = (uint32_t)rng_hash64(seed), sy = (uint32_t)rng_hash64((uint64_t)seed + 0x51ed27u);
    x = owen_scramble(x, sx);
    y = owen_scramble(y, sy);
    /* 24 bits so that the float is exact and strictly below 1. */
    *u = (float)(x >> 8) * 0x1p-24f;
    *v = (float)(y >> 8) * 0x1p-24f;
}

void rtao_random2(uint32_t i, uint32_t seed, float *u, float *v)
{
    uint64_t h = rng_hash64(((uint64_t)seed << 32) | i);
    *u = (float)(uint32_t)(h >> 40) * 0x1p-24f;
    *v = (float)(uint32_t)((h >> 8) & 0xffffffu) * 0x1p-24f;
}

void rtao_cosine_hemisphere(float u, float v, float d[3])
{
    /* Concentric map of [0,1)^2 to the unit disk, then lift to the sphere. */
    float a = 2.0f * u - 1.0f, b = 2.0f * v - 1.0f, r, phi;
    if (a == 0.0f && b == 0.0f) {
        d[0] = d[1] = 0.0f;
        d[2] = 1.0f;
        return;
    }
    if (fabsf(a) > fabsf(b)) {
        r = a;
        phi = (float)M_PI_4 * (b / a);
    } else {
        r = b;
        phi = (float)M_PI_2 - (float)M_PI_4 * (a / b);
    }
    d[0] = r * cosf(phi);
    d[1] = r * sinf(phi);
    d[2] = sqrtf(fmaxf(0.0f, 1.0f - d[0] * d[0] - d[1] * d[1]));
}

void rtao_uniform_hemisphere(float u, float v, float d[3])
{
    float z = u, s = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * (float)M_PI * v;
    d[0] = s * cosf(phi);
    d[1] = s * sinf(phi);
    d[2] = z;
}

void rtao_basis(const float n[3], float t[3], float b[3])
{
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float c = n[0] * n[1] * a;
    t[0] = 1.0f + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}
