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

/* Sobol's second dimension of point i, bit-reversed: the generator columns
 * v_k = v_{k-1} ^ (v_{k-1} >> 1) from v_0 = 2^31, reversed, are
 * r_k = r_{k-1} ^ (r_{k-1} << 1) from r_0 = 1. */
static uint32_t sobol_y_reversed(uint32_t i)
{
    uint32_t y = 0, r = 1;
    for (; i; i >>= 1, r ^= r << 1)
        if (i & 1)
            y ^= r;
    return y;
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

/* sin and cos of t in [-pi/4, pi/4] by their Taylor series to degree 9 and
 * 10: the truncation error is below 2e-9, under float precision, at a
 * fraction of the cost of sinf/cosf (which dominated the reference). */
static inline void sincos_octant(float t, float *s, float *c)
{
    float t2 = t * t;
    *s = t * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
    *c = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320 + t2 * (-1.0f / 3628800)))));
}

/* Concentric map of [0,1)^2 to the unit disk (Shirley and Chiu 1997), then
 * lifted to the hemisphere. phi = t or pi/2 - t with |t| <= pi/4, so cos
 * and sin of phi are those of t, swapped in the second case. Written with
 * selects rather than branches: which case applies is a coin toss per
 * sample, and mispredicted branches cost more than the map. */
static inline void concentric_cosine(float u, float v, float d[3])
{
    float a = 2.0f * u - 1.0f, b = 2.0f * v - 1.0f;
    int sw = fabsf(b) >= fabsf(a);
    float num = sw ? a : b, den = sw ? b : a;
    float s, c;
    sincos_octant((float)M_PI_4 * (num / (den != 0.0f ? den : 1.0f)), &s, &c);
    d[0] = den * (sw ? s : c);
    d[1] = den * (sw ? c : s);
    float z2 = 1.0f - d[0] * d[0] - d[1] * d[1];
    d[2] = sqrtf(z2 > 0.0f ? z2 : 0.0f);
}

void rtao_cosine_hemisphere(float u, float v, float d[3])
{
    concentric_cosine(u, v, d);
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

/* The Sobol' points' scrambled coordinates, 24 bits each as floats in
 * [0, 1), of the points first + l (x: the index itself, reversed, is the
 * van der Corput point) and of the reversed second dimensions yr[l]. */
static inline void sobol_uv_lanes(uint32_t first, const uint32_t yr[RTAO_BLOCK], uint32_t sx, uint32_t sy,
                                  float u[RTAO_BLOCK], float v[RTAO_BLOCK])
{
    /* Branch-free over the lanes, so that the compiler can vectorise. */
    for (uint32_t l = 0; l < RTAO_BLOCK; l++) {
        /* 24 bits, through int32 (exact, and SIMD-convertible). */
        u[l] = (float)(int32_t)(reverse_bits(lk_permute(first + l, sx)) >> 8) * 0x1p-24f;
        v[l] = (float)(int32_t)(reverse_bits(lk_permute(yr[l], sy)) >> 8) * 0x1p-24f;
    }
}

#if defined(__GNUC__) && defined(__x86_64__)
#define SAMPLING_AVX2 1
#include <immintrin.h>

/* reverse_bits of 8 lanes: the bytes of each lane swapped, then each
 * byte's bits by a nibble table (two byte shuffles), which the compiler
 * does not find itself: a third of the sampler's time. The same bits. */
__attribute__((target("avx2"))) static inline __m256i reverse_bits8(__m256i x)
{
    const __m256i bswap = _mm256_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6,
                                           5, 4, 11, 10, 9, 8, 15, 14, 13, 12);
    /* A nibble n reversed, in the low and in the high half of a byte. */
    const __m256i low = _mm256_setr_epi8(0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15, 0, 8, 4, 12, 2, 10,
                                         6, 14, 1, 9, 5, 13, 3, 11, 7, 15);
    const __m256i high = _mm256_slli_epi16(low, 4);
    const __m256i m = _mm256_set1_epi8(0x0f);
    x = _mm256_shuffle_epi8(x, bswap);
    __m256i lo = _mm256_and_si256(x, m), hi = _mm256_and_si256(_mm256_srli_epi16(x, 4), m);
    return _mm256_or_si256(_mm256_shuffle_epi8(high, lo), _mm256_shuffle_epi8(low, hi));
}

/* lk_permute of 8 lanes. */
__attribute__((target("avx2"))) static inline __m256i lk_permute8(__m256i x, uint32_t seed)
{
    x = _mm256_add_epi32(x, _mm256_set1_epi32((int)seed));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0x6c50b47cu)));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0xb82f1e52u)));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0xc7afe638u)));
    x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, _mm256_set1_epi32((int)0x8d22f6e6u)));
    return x;
}

/* sobol_uv_lanes in AVX2: the same floats. */
__attribute__((target("avx2"))) static inline void sobol_uv_avx2(uint32_t first, const uint32_t yr[RTAO_BLOCK],
                                                                 uint32_t sx, uint32_t sy, float u[RTAO_BLOCK],
                                                                 float v[RTAO_BLOCK])
{
    const __m256 scale = _mm256_set1_ps(0x1p-24f);
    for (int h = 0; h < RTAO_BLOCK; h += 8) {
        __m256i i = _mm256_add_epi32(_mm256_set1_epi32((int)(first + (uint32_t)h)),
                                     _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
        __m256i x = reverse_bits8(lk_permute8(i, sx));
        __m256i y = reverse_bits8(lk_permute8(_mm256_loadu_si256((const __m256i *)(yr + h)), sy));
        _mm256_storeu_ps(u + h, _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(x, 8)), scale));
        _mm256_storeu_ps(v + h, _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(y, 8)), scale));
    }
}

#endif

/* The block, for each instruction set: avx2 is a constant in each copy. */
static inline __attribute__((always_inline)) void sample_block(rtao_sampler sampler, rtao_estimator estimator,
                                                               uint32_t first, uint32_t count, uint32_t seed,
                                                               float w[3][RTAO_BLOCK], int avx2)
{
    uint32_t sx = (uint32_t)rng_hash64(seed), sy = (uint32_t)rng_hash64((uint64_t)seed + 0x51ed27u);
    float u[RTAO_BLOCK], v[RTAO_BLOCK];
    if (sampler == RTAO_RANDOM) {
        for (uint32_t l = 0; l < RTAO_BLOCK; l++)
            rtao_random2(first + l, seed, &u[l], &v[l]);
    } else {
        /* Sobol' is linear over GF(2): when first has no bit in common with
         * any lane offset, point first + l has y = y(first) ^ y(l), so the
         * 32-step loop runs once per block. x reversed is the index itself,
         * so the Owen scramble of x needs one bit reversal instead of two.
         * The points are identical to rtao_sobol2's. */
        uint32_t yr[RTAO_BLOCK], span = 1;
        while (span < count)
            span <<= 1;
        if ((first & (span - 1)) == 0) {
            /* sobol_y_reversed(l) for l < 16. */
            static const uint32_t low[RTAO_BLOCK] = {0, 1, 3, 2, 5, 4, 6, 7,
                                                     15, 14, 12, 13, 10, 11, 9, 8};
            uint32_t ybase = sobol_y_reversed(first);
            for (uint32_t l = 0; l < RTAO_BLOCK; l++)
                yr[l] = ybase ^ low[l];
        } else {
            for (uint32_t l = 0; l < RTAO_BLOCK; l++)
                yr[l] = sobol_y_reversed(first + l);
        }
#ifdef SAMPLING_AVX2
        if (avx2)
            sobol_uv_avx2(first, yr, sx, sy, u, v);
        else
#endif
            sobol_uv_lanes(first, yr, sx, sy, u, v);
    }
    (void)avx2;
    float o[3];
    if (estimator == RTAO_UNIFORM) {
        for (uint32_t l = 0; l < RTAO_BLOCK; l++) {
            rtao_uniform_hemisphere(u[l], v[l], o);
            w[0][l] = o[0], w[1][l] = o[1], w[2][l] = o[2];
        }
    } else { /* the default: its own branch-free loop, which vectorises */
        for (uint32_t l = 0; l < RTAO_BLOCK; l++) {
            concentric_cosine(u[l], v[l], o);
            w[0][l] = o[0], w[1][l] = o[1], w[2][l] = o[2];
        }
    }
}

/* Built twice, for AVX2 and for the baseline, and picked at run time: the
 * lanes' 32-bit multiplies and byte shuffles vectorise only from AVX2 on. */
#ifdef SAMPLING_AVX2
__attribute__((target("avx2"))) static void sample_block_avx2(rtao_sampler sampler, rtao_estimator estimator,
                                                              uint32_t first, uint32_t count, uint32_t seed,
                                                              float w[3][RTAO_BLOCK])
{
    sample_block(sampler, estimator, first, count, seed, w, 1);
}
#endif

void rtao_sample_block(rtao_sampler sampler, rtao_estimator estimator, uint32_t first,
                       uint32_t count, uint32_t seed, float w[3][RTAO_BLOCK])
{
#ifdef SAMPLING_AVX2
    static int avx2 = -1; /* benign race: every thread writes the same */
    if (avx2 < 0)
        avx2 = __builtin_cpu_supports("avx2") ? 1 : 0;
    if (avx2) {
        sample_block_avx2(sampler, estimator, first, count, seed, w);
        return;
    }
#endif
    sample_block(sampler, estimator, first, count, seed, w, 0);
}
