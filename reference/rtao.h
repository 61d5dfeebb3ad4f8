/* rtao: ground-truth ambient occlusion, ray-cast with Embree 3.
 *
 * Computes, for the pixels of a camera, the quantity SSAO approximates:
 *   AO(p) = 1/pi * integral over the hemisphere of V_R(p, w) cos(theta) dw,
 * V_R = 1 when no geometry (front or back face) lies within distance R along
 * w. 1 = unoccluded. Variants (rtao_estimator): the same integral with
 * uniform weighting, 1/(2 pi) * int V_R dw; and obscurance with the linear
 * falloff rho(d) = min(d / R, 1) of Zhukov et al. 1998 in place of V_R.
 *
 * Only SSAO-enabled entities take part, as occluders and as receivers, as in
 * the SSAO depth pre-pass. Every radius is scored from one set of closest-hit
 * rays traced to the largest radius.
 *
 * Error bars (the rule is recorded in every image's ssaoval.stderr_rule):
 * - Exact pixels. An Embree point query around the AO origin finds the
 *   closest triangle that could block any direction of the hemisphere (one
 *   not wholly below its base plane). A radius below that distance is
 *   unoccluded with certainty: AO 1, stderr 0, and no AO ray is traced.
 *   stderr 0 means exactly this and nothing else.
 * - Every other pixel: its N samples are one Owen-scrambled Sobol'
 *   sequence, cut into `replicates` consecutive blocks of n = N / replicates
 *   points (each block is itself a scrambled net, each point uniform). The
 *   value is the mean of all N (the whole sequence's low-discrepancy
 *   error), `stderr` the blocks' standard deviation / sqrt(replicates).
 *   Blocks of one scrambled net are negatively correlated, so this spread
 *   overstates the error of the whole: error / stderr is no wider than
 *   Student's t with replicates - 1 degrees of freedom, and P(|t| > k)
 *   bounds the rate of pixels beyond k standard errors (tests/ and bench/
 *   measure it). Splitting the same rays into independent scrambles instead
 *   (the old scheme, independent_replicates) costs 1.8-2.2x the noise at 16
 *   replicates (bench_reference, part 5).
 * - Granularity floor: stderr is never below 1 / (2 n sqrt(replicates)),
 *   n samples per replicate. A binary visibility's replicate mean moves in
 *   steps of 1/n, and where the integrand is one-dimensional in the net's
 *   stratification (parallel plates, uniform weighting) each replicate is
 *   within one step of the truth: its spread is then a Bernoulli's, whose
 *   sample estimate is 0 or far too small when the step's odds are near 0
 *   or 1 (the Wald interval's failure). The floor is the largest standard
 *   error such a mean can have. It also covers pixels where every sample
 *   agreed: a region of measure q is missed by all N = n * replicates
 *   samples with probability about exp(-q N), so 4 floors (q = 8 / N with
 *   16 replicates) are missed with probability exp(-8).
 * - With a target standard error (adaptive): a pilot pass of pilot_spp
 *   samples of its own decides the sample count (the count at which
 *   independent samples would reach the target, at least the one whose
 *   floor does, a power of two per replicate, at most max_spp); the
 *   estimate then comes from fresh samples, so its error bar is that of a
 *   fixed count. Pixels that end above the target are counted (capped at
 *   max_spp, or over: the pilot guessed low) and keep their honest stderr.
 * Lifecycle (as Embree's tutorials): rtao_scene_create() makes the device
 * and the BVH of one scene; rtao_render() may be called many times on it;
 * rtao_scene_destroy() releases both. Images returned belong to the caller.
 * Borrowed: an rtao_scene keeps pointers into the scene it was made from
 * (Embree shares its positions buffer; the renderer reads its indices and
 * normals), so the scene must outlive the rtao_scene and stay unchanged.
 * The settings (rtao_desc) and channel names live in rtao_desc.h (no Embree).
 */
#ifndef RTAO_H
#define RTAO_H

#include <stdint.h>

#include "ao_error.h"
#include "camera.h"
#include "image.h"
#include "rtao_desc.h"
#include "scene.h"

typedef struct rtao_stats {
    uint64_t rays;          /* primary and AO rays */
    double seconds;         /* wall time of the render */
    int spp_min, spp_max;   /* samples reached over surface pixels */
    double stderr_max;      /* largest reported standard error */
    uint64_t capped_pixels; /* pixels that hit max_spp above the target */
    uint64_t over_target_pixels; /* below max_spp yet above the target (the pilot guessed low) */
    uint64_t exact;         /* pixel-radii proven unoccluded (stderr 0, no AO ray) */
    uint64_t floored;       /* pixel-radii whose stderr is the granularity floor */
    uint64_t ss_rays;       /* of the rays, the screen-space truth's (its depth buffer's too) */
    double ss_build_seconds; /* making its height fields (in seconds) */
} rtao_stats;

typedef struct rtao_scene rtao_scene;

rtao_scene *rtao_scene_create(const scene *s, int threads, ao_error *err);
void rtao_scene_destroy(rtao_scene *rs);

/* Renders channels ao, stderr (one per radius when several: "ao_r0.5"),
 * mask, depth, N.x, N.y, N.z, with the resolved settings in the metadata.
 * `stats` may be NULL. */
/* The seed of one camera's samples along a camera path: the run's seed
 * and the camera, hashed. One camera twice draws the same samples; two
 * cameras draw independent ones, which the flicker's correction for the
 * truth's noise assumes (metrics/README.md, "In motion"). */
uint32_t rtao_camera_seed(uint32_t seed, const camera *cam);
/* Which samples a reference drew, for metric_frame.truth_samples: its seed
 * and camera as text (its header's), hashed; one id for one camera and
 * seed. */
unsigned long long rtao_samples_id(const char *seed, const char *camera);

image *rtao_render(rtao_scene *rs, const camera *cam, const rtao_desc *desc, rtao_stats *stats,
                   ao_error *err);

/* Moves p off the surface along n by an amount proportional to the
 * magnitude of the coordinates it was computed from (mag), so that the
 * offset scales with the scene: 2^-17 * mag, i.e. 64 float ULPs at mag. */
/* The first surface along a ray from org (scene-relative) in the unit
 * direction dir: its distance, INFINITY when none; *back (may be NULL) is 1
 * when the ray meets the surface's back (it started inside a closed solid,
 * or behind a one-sided wall). Probes for ssaoval views and the sweep's
 * check of a view's eye; thread-safe. */
double rtao_cast(const rtao_scene *rs, const double org[3], const double dir[3], int *back);

/* A point's surroundings, by RTAO_PROBE_RAYS rays (the 6 axes and the 8
 * diagonals of a cube): how many meet a surface, how many of those meet its
 * back, the nearest surface and (mean_hit, may be NULL) the mean distance of
 * those met (INFINITY when none): the size of the space it stands in. Most
 * rays meeting backs: the point is inside a closed solid. */
#define RTAO_PROBE_RAYS 14
void rtao_probe(const rtao_scene *rs, const double p[3], int *hits, int *backs, double *nearest,
                double *mean_hit);

void rtao_offset(const float p[3], const float n[3], float mag, float out[3]);

#endif
