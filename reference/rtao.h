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
 * Error bars: each pixel's samples form `replicates` independent Owen
 * scrambles of Sobol' points; the pixel value is the mean of the replicate
 * means and `stderr` their standard deviation / sqrt(replicates). With a
 * target standard error, pixels double their samples until they reach it or
 * the cap.
 *
 * Lifecycle (as Embree's tutorials): rtao_scene_create() makes the device
 * and the BVH of one scene; rtao_render() may be called many times on it;
 * rtao_scene_destroy() releases both. Images returned belong to the caller.
 */
#ifndef RTAO_H
#define RTAO_H

#include <stdint.h>

#include "ao_error.h"
#include "camera.h"
#include "image.h"
#include "scene.h"

#define RTAO_MAX_RADII 16

typedef enum rtao_estimator {
    RTAO_COSINE = 0,    /* the AO integral (pbrt-v4, OSPRay, Cycles) */
    RTAO_UNIFORM = 1,   /* uniform hemisphere weighting */
    RTAO_OBSCURANCE = 2 /* cosine weighting, rho(d) = min(d / R, 1) */
} rtao_estimator;

typedef enum rtao_sampler {
    RTAO_SOBOL_OWEN = 0, /* low discrepancy (default) */
    RTAO_RANDOM = 1      /* independent uniform samples */
} rtao_sampler;

typedef enum rtao_normal {
    RTAO_NORMAL_FACE = 0,   /* geometric normal: what SSAO reconstructs */
    RTAO_NORMAL_SHADING = 1 /* interpolated vertex normal (needs normals) */
} rtao_normal;

/* Zero means default for every field. */
typedef struct rtao_desc {
    double radii[RTAO_MAX_RADII]; /* world units, > 0 */
    int radius_count;             /* 0 -> primary rays only (depth, normals) */
    int spp;                      /* 0 -> 256 samples per pixel (rounded to replicates * 2^k) */
    double target_stderr;         /* 0 -> fixed spp; else double samples until below */
    int max_spp;                  /* 0 -> 16384: the cap with target_stderr */
    int replicates;               /* 0 -> 16 independent randomisations (>= 2) */
    uint32_t seed;                /* any value, 0 included */
    int threads;                  /* 0 -> all cores; the output does not depend on it */
    rtao_estimator estimator;
    rtao_sampler sampler;
    rtao_normal normal;
    int progress;                 /* 1 = progress bar (only on a terminal) */
} rtao_desc;

rtao_desc rtao_desc_resolve(rtao_desc d);

typedef struct rtao_stats {
    uint64_t rays;          /* primary and AO rays */
    double seconds;         /* wall time of the render */
    int spp_min, spp_max;   /* samples reached over surface pixels */
    double stderr_max;      /* largest reported standard error */
    uint64_t capped_pixels; /* pixels that hit max_spp above the target */
} rtao_stats;

typedef struct rtao_scene rtao_scene;

rtao_scene *rtao_scene_create(const scene *s, int threads, ao_error *err);
void rtao_scene_destroy(rtao_scene *rs);

/* Renders channels ao, stderr (one per radius when several: "ao_r0.5"),
 * mask, depth, N.x, N.y, N.z, with the resolved settings in the metadata.
 * `stats` may be NULL. */
image *rtao_render(rtao_scene *rs, const camera *cam, const rtao_desc *desc, rtao_stats *stats,
                   ao_error *err);

/* The channel names of radius i: "ao"/"stderr" for one radius. */
void rtao_channel_names(const rtao_desc *d, int i, char ao[64], char se[64]);

/* The channel names of radius r in a reference image read back from disk
 * (from its "ssaoval.radii" header); "ao"/"stderr" when it has one radius
 * or none matches within 1e-9 relative. */
void rtao_channels_of(const image *ref, double r, char ao[64], char se[64]);

/* Moves p off the surface along n by an amount proportional to the
 * magnitude of the coordinates it was computed from (mag), so that the
 * offset scales with the scene: 2^-17 * mag, i.e. 64 float ULPs at mag. */
void rtao_offset(const float p[3], const float n[3], float mag, float out[3]);

#endif
