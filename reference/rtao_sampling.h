/* rtao_sampling: the sample points of the reference renderer (plain C).
 *
 * Low discrepancy: the first two dimensions of Sobol' (a (0,2)-sequence),
 * Owen-scrambled with the hash-based nested uniform scramble of Burley
 * ("Practical Hash-based Owen Scrambling", JCGT 2020). Each scramble seed
 * gives an independent randomisation whose points are each uniform on the
 * square, so every randomisation's mean is an unbiased estimate and the
 * spread between randomisations is an honest standard error.
 * Independent: plain uniform random points (for the benchmark's comparison).
 *
 * Mappings to the hemisphere around +z: cosine-weighted through the
 * concentric (Shirley-Chiu) disk map, which keeps the stratification, and
 * uniform in solid angle.
 */
#ifndef RTAO_SAMPLING_H
#define RTAO_SAMPLING_H

#include <stdint.h>

#include "rtao.h"

/* Point i of the Owen-scrambled Sobol' (0,2)-sequence, in [0, 1)^2. */
void rtao_sobol2(uint32_t i, uint32_t seed, float *u, float *v);

/* Point i of an independent uniform stream keyed by seed. */
void rtao_random2(uint32_t i, uint32_t seed, float *u, float *v);

/* Directions of points [first, first + 16) of one randomisation (seed), in
 * the local frame (z = normal), as the reference traces them: w[axis][lane],
 * so that callers' loops over lanes vectorise. count (<= 16) is how many
 * lanes the caller will use; when first is a multiple of the power of two
 * at or above it, the block takes its fast path. */
#define RTAO_BLOCK 16
void rtao_sample_block(rtao_sampler sampler, rtao_estimator estimator, uint32_t first,
                       uint32_t count, uint32_t seed, float w[3][RTAO_BLOCK]);

/* Cosine-weighted direction (pdf cos(theta)/pi), z up. */
void rtao_cosine_hemisphere(float u, float v, float d[3]);
/* Uniform direction (pdf 1/(2 pi)), z up. */
void rtao_uniform_hemisphere(float u, float v, float d[3]);

/* An orthonormal basis with n as the third axis (Duff et al. 2017). */
void rtao_basis(const float n[3], float t[3], float b[3]);

#endif
