/* metric: error, banding and noise of an AO image against a reference.
 *
 * Plain C, no GL, no Embree: takes any two float images of the same size
 * (AO as visibility, 1 = unoccluded), their masks, optionally depth (to
 * exclude a band around depth discontinuities) and the reference's per-pixel
 * standard error. Definitions and sources: metrics/README.md.
 */
#ifndef METRIC_H
#define METRIC_H

#include <cjson/cJSON.h>
#include <math.h>

#include "ao_error.h"
#include "image.h"

/* Zero means default. */
typedef struct metric_desc {
    int include_edges;       /* 0 -> exclude pixels near depth discontinuities */
    double edge_jump;        /* 0 -> 0.05: relative depth jump that is an edge */
    int edge_band;           /* 0 -> 1 pixel around each edge */
    int allow_nonfinite;     /* 0 -> non-finite pixels are an error; 1 -> masked, counted */
    int noise_period;        /* 0 -> 4: the rotation tile's period, pixels */
} metric_desc;

typedef struct metric_region {
    long pixels;
    double mae, rmse, bias, max_abs, p95_abs, p99_abs;
} metric_region;

typedef struct metric_result {
    long valid_pixels;
    long excluded_pixels, excluded_background, excluded_edges, excluded_nonfinite;
    /* Pixels that one image calls surface and the other background (both
     * masks given), and the fraction of all surface pixels they are. */
    long mask_disagree;
    double mask_disagree_fraction;
    metric_region all, crease, open; /* crease: ref < 0.9; open: ref > 0.98 */
    double psnr;            /* dB, peak 1; +inf when identical */
    double ssim;
    double banding;         /* the test's false contours, against the reference */
    double noise;           /* Immerkaer sigma of the error image */
    double periodic_noise;  /* RMS of the error's mean per tile phase */
    double ref_noise;       /* RMS of ref stderr over valid pixels; NaN without one */
    double rmse_corrected;  /* sqrt(max(0, rmse^2 - ref_noise^2)) */
} metric_result;

typedef struct metric_images {
    int width, height;
    const float *test, *ref;             /* required */
    const float *test_mask, *ref_mask;   /* NULL = all surface */
    const float *test_depth, *ref_depth; /* NULL = no edge band */
    const float *ref_stderr;             /* NULL = no reference noise */
} metric_images;

int metric_compare(const metric_images *in, const metric_desc *desc, metric_result *out,
                   ao_error *err);

/* The banding index of one image over a mask (no reference): exported for
 * the tests. */
double metric_banding(const float *img, const unsigned char *valid, int w, int h);

/* The same against a reference (NULL: none): an edge where the reference
 * rises by 3/4 as much over the same span is the scene's, not counted; and
 * where map (w x h) is given, where it found band edges: each counted edge's
 * contrast (times 1000, as the index) added over the pixels it stands for at
 * its scale; where shared is given, the same for the edges the reference
 * rises with (the scene's, not counted). */
double metric_banding_map(const float *img, const float *ref, const unsigned char *valid, int w, int h,
                          float *map, float *shared);

/* The diverging colour of t in [-1, 1] (clamped): blue (too dark, false
 * occlusion) through white (0) to red (too bright), 8-bit RGB. */
void metric_diverging_rgb(double t, unsigned char rgb[3]);

/* A diverging heatmap of test - ref (blue negative, red positive, white 0,
 * background grey) with a colour bar along the bottom; rgb is w x (h + 12). */
void metric_heatmap(const metric_images *in, const unsigned char *valid, double range,
                    unsigned char *rgb);

/* The comparison of two images as the suite writes them: test_channel
 * (NULL: "ao") of test against ref_channel (NULL: "ao") of ref, with each
 * one's "mask" and "depth" and the reference's standard error that goes
 * with its channel ("stderr" for "ao", "stderr_r0.5" for "ao_r0.5").
 * Pointers into the images; test and ref are NULL when a channel is missing
 * or the sizes differ. */
metric_images metric_images_of(const image *test, const char *test_channel, const image *ref,
                               const char *ref_channel);

/* The pixels metric_compare scores (metrics/README.md, "Pixels"), non-finite
 * ones left out: valid is w x h. -1 when out of memory. */
int metric_valid_map(const metric_images *in, const metric_desc *desc, unsigned char *valid);

/* Where the banding index found band edges, as a PNG (atomically): the
 * test image in grey, its false band edges (counted) in red, its edges that
 * the reference rises with too (the scene's, not counted) in blue, the
 * stronger the more opaque; over the pixels desc scores. */
int metric_write_banding_map(const metric_images *in, const metric_desc *desc, const char *path,
                             ao_error *err);

/* Marks both pixels of every depth discontinuity (the criterion of the
 * edge band: metrics/README.md); mask may be NULL; edge_jump 0 -> 0.05. */
void metric_edge_map(const float *depth, const float *mask, int w, int h, double edge_jump,
                     unsigned char *edge);

/* Which way a metric is better: what a regression is (a gate's
 * "regression" limit: a rise of an error, a fall of psnr or ssim, a bias
 * moving away from 0). A count (pixels) is no quality: it has none, and a
 * gate may only hold it "stable". */
typedef enum metric_direction {
    METRIC_NONE,   /* a count: no better direction */
    METRIC_LOWER,  /* an error, a spread, a cost */
    METRIC_HIGHER, /* psnr, ssim */
    METRIC_ZERO    /* a signed error: |value| lower */
} metric_direction;

/* The values a metric may take: what a results file is checked against. */
typedef enum metric_domain {
    METRIC_MAGNITUDE, /* an error magnitude or a spread: non-negative */
    METRIC_SIGNED,    /* a signed error, psnr: any finite number */
    METRIC_COUNT,     /* pixels: a non-negative integer */
    METRIC_UNIT       /* ssim: in [-1, 1] */
} metric_domain;

/* The reference's noise a metric carries, which a gate's regression
 * allows (its "sigmas"): ref_noise / sqrt(pixels) of the metric's region,
 * or none (a metric whose noise has no such rule). */
typedef enum metric_noise {
    METRIC_NOISE_NONE,
    METRIC_NOISE_ALL,    /* over the valid pixels */
    METRIC_NOISE_CREASE, /* over the crease pixels */
    METRIC_NOISE_OPEN    /* over the open pixels */
} metric_noise;

/* Every number of a result by name, one table for all who name them: the
 * JSON keys (metric_result_to_json), the metrics a gate may limit, which
 * way each is better, its domain and its noise allowance, and results.csv's
 * columns (those with csv 1, in this order). A new metric is one line here
 * and its function. X(name, csv, direction, domain, noise, value of
 * `const metric_result *m`); a region with no pixels has no values (NaN,
 * written as null). */
#define METRIC_REGION_VALUE(g, f) ((g).pixels ? (g).f : NAN)
#define METRIC_FIELDS(X)                                                                           \
    X(valid_pixels, 1, METRIC_NONE, METRIC_COUNT, METRIC_NOISE_NONE, (double)m->valid_pixels)      \
    X(mae, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_ALL, METRIC_REGION_VALUE(m->all, mae))  \
    X(rmse, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_ALL, METRIC_REGION_VALUE(m->all, rmse)) \
    X(bias, 1, METRIC_ZERO, METRIC_SIGNED, METRIC_NOISE_ALL, METRIC_REGION_VALUE(m->all, bias))    \
    X(max_abs, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->all, max_abs)) \
    X(p95_abs, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->all, p95_abs)) \
    X(p99_abs, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->all, p99_abs)) \
    X(pixels, 0, METRIC_NONE, METRIC_COUNT, METRIC_NOISE_NONE, (double)m->all.pixels)              \
    X(psnr, 1, METRIC_HIGHER, METRIC_SIGNED, METRIC_NOISE_NONE, m->psnr) /* null when the images are identical */ \
    X(ssim, 1, METRIC_HIGHER, METRIC_UNIT, METRIC_NOISE_NONE, m->ssim)                             \
    X(banding, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, m->banding)                   \
    X(noise, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, m->noise)                       \
    X(periodic_noise, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, m->periodic_noise)     \
    X(ref_noise, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, m->ref_noise)               \
    X(rmse_corrected, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_ALL, m->rmse_corrected)      \
    X(crease_mae, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_CREASE, METRIC_REGION_VALUE(m->crease, mae)) \
    X(crease_rmse, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_CREASE, METRIC_REGION_VALUE(m->crease, rmse)) \
    X(crease_bias, 1, METRIC_ZERO, METRIC_SIGNED, METRIC_NOISE_CREASE, METRIC_REGION_VALUE(m->crease, bias)) \
    X(crease_max_abs, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->crease, max_abs)) \
    X(crease_p95_abs, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->crease, p95_abs)) \
    X(crease_p99_abs, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->crease, p99_abs)) \
    X(crease_pixels, 0, METRIC_NONE, METRIC_COUNT, METRIC_NOISE_NONE, (double)m->crease.pixels)    \
    X(open_rmse, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_OPEN, METRIC_REGION_VALUE(m->open, rmse)) \
    X(open_bias, 1, METRIC_ZERO, METRIC_SIGNED, METRIC_NOISE_OPEN, METRIC_REGION_VALUE(m->open, bias)) \
    X(open_mae, 1, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_OPEN, METRIC_REGION_VALUE(m->open, mae)) \
    X(open_max_abs, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->open, max_abs)) \
    X(open_p95_abs, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->open, p95_abs)) \
    X(open_p99_abs, 0, METRIC_LOWER, METRIC_MAGNITUDE, METRIC_NOISE_NONE, METRIC_REGION_VALUE(m->open, p99_abs)) \
    X(open_pixels, 0, METRIC_NONE, METRIC_COUNT, METRIC_NOISE_NONE, (double)m->open.pixels)        \
    X(mask_disagree, 0, METRIC_LOWER, METRIC_COUNT, METRIC_NOISE_NONE, (double)m->mask_disagree)

/* The most of the surface (the union of both masks) that two images may
 * disagree on before a comparison is no comparison: beyond it they do not
 * see the same geometry (a camera or scale one renderer cannot represent,
 * another scene, a flipped image), and compare and sweep refuse to score
 * them (metrics/README.md). Silhouettes alone disagree on far fewer. */
#define METRIC_MAX_MASK_DISAGREE 0.01

/* A metric's domain and noise rule by name; -1 when it is none. */
int metric_domain_of(const char *name);
int metric_noise_of(const char *name);

/* The version of these definitions, in every result's provenance: a
 * baseline measured under another is not compared with (the gate refuses
 * it). 1: the first; 2: banding sees band edges blurred over up to 12
 * pixels, against the reference's slope; 3: banding is the test's false
 * edges alone, the reference's own banding no longer subtracted (its real
 * contours cancelled the test's false ones on real scenes; metrics/README.md). */
#define METRIC_DEFINITIONS 3

/* 1 when name is a METRIC_FIELDS name. */
int metric_is_field(const char *name);
/* A METRIC_FIELDS name's direction (METRIC_NONE for other names). */
metric_direction metric_direction_of(const char *name);

/* Adds the result's keys (metrics/README.md) to a JSON object. */
void metric_result_to_json(const metric_result *m, cJSON *obj);

/* ---- the error split (metrics/README.md, "Why a setting is wrong") ----
 *
 * With S a setting's image, C its converged twin (the same setting, its
 * sample counts converged, no rotation, no blur), H the screen-space truth
 * (the reference's rays against only what a depth buffer holds) and T the
 * truth, on the same pixels:
 *   S - T = (S - C) + (C - H) + (H - T): sampling, estimator, screen space,
 * and without H, S - T = (S - C) + (C - T): sampling and method. Where H
 * was rendered with a guard band (Hg) and with a second layer too (Hgl),
 * the screen-space term splits again: (H - Hg) off screen (what the guard
 * band recovers), (Hg - Hgl) hidden (what the second layer recovers), and
 * what neither recovers. A term's share is its mean square over the
 * error's; the shares of sampling, estimator and screen space (or sampling
 * and method) and cross_share (twice the cross terms' mean over the
 * error's) add up to 1. The terms are correlated, so shares are no budget:
 * each term's rmse and bias come first. */
typedef struct metric_term {
    double rmse, bias, share; /* NaN when the term was not measured */
} metric_term;

typedef struct metric_split {
    long pixels;                  /* scored: valid and finite in every image */
    double total_rmse, total_bias; /* S - T */
    metric_term sampling, method, estimator, screen, off_screen, hidden;
    metric_term screen_guarded, screen_layered; /* Hg - T, Hgl - T: the screen-space term
                                                 * left with the guard band, and with both */
    double cross_share;
} metric_split;

typedef struct metric_split_images {
    int width, height;
    const float *setting, *twin, *truth; /* S, C, T: required */
    const float *screen;                 /* H; NULL: no screen-space truth */
    const float *screen_guard;           /* H with a guard band; NULL: none */
    const float *screen_layers;          /* H (with the guard band if given) and 2 layers; NULL */
    const unsigned char *valid;          /* the pixels to score, w x h; NULL: all */
} metric_split_images;

/* Each term per pixel where maps[k] is given (w x h, NaN off the scored
 * pixels): k = 0 sampling, 1 estimator (method without H), 2 screen space. */
#define METRIC_SPLIT_MAPS 3
int metric_split_compute(const metric_split_images *in, metric_split *out,
                         float *maps[METRIC_SPLIT_MAPS], ao_error *err);

/* A split's numbers by name, X(name, direction, domain, value of `const
 * metric_split *s`): the keys of a row's "error_split" besides the
 * sweep's own, the names a gate may limit, results.csv's columns. */
#define METRIC_SPLIT_FIELDS(X)                                                                  \
    X(sampling_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->sampling.rmse)                          \
    X(sampling_bias, METRIC_ZERO, METRIC_SIGNED, s->sampling.bias)                              \
    X(sampling_share, METRIC_NONE, METRIC_MAGNITUDE, s->sampling.share)                         \
    X(method_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->method.rmse)                              \
    X(method_bias, METRIC_ZERO, METRIC_SIGNED, s->method.bias)                                  \
    X(method_share, METRIC_NONE, METRIC_MAGNITUDE, s->method.share)                             \
    X(estimator_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->estimator.rmse)                        \
    X(estimator_bias, METRIC_ZERO, METRIC_SIGNED, s->estimator.bias)                            \
    X(estimator_share, METRIC_NONE, METRIC_MAGNITUDE, s->estimator.share)                       \
    X(screen_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->screen.rmse)                              \
    X(screen_bias, METRIC_ZERO, METRIC_SIGNED, s->screen.bias)                                  \
    X(screen_share, METRIC_NONE, METRIC_MAGNITUDE, s->screen.share)                             \
    X(cross_share, METRIC_NONE, METRIC_SIGNED, s->cross_share)                                  \
    X(off_screen_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->off_screen.rmse)                      \
    X(off_screen_bias, METRIC_ZERO, METRIC_SIGNED, s->off_screen.bias)                          \
    X(off_screen_share, METRIC_NONE, METRIC_MAGNITUDE, s->off_screen.share)                     \
    X(hidden_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->hidden.rmse)                              \
    X(hidden_bias, METRIC_ZERO, METRIC_SIGNED, s->hidden.bias)                                  \
    X(hidden_share, METRIC_NONE, METRIC_MAGNITUDE, s->hidden.share)                             \
    X(screen_guarded_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->screen_guarded.rmse)              \
    X(screen_guarded_bias, METRIC_ZERO, METRIC_SIGNED, s->screen_guarded.bias)                  \
    X(screen_layered_rmse, METRIC_LOWER, METRIC_MAGNITUDE, s->screen_layered.rmse)              \
    X(screen_layered_bias, METRIC_ZERO, METRIC_SIGNED, s->screen_layered.bias)

/* Adds the measured terms' keys to obj (a term not measured is left out). */
void metric_split_to_json(const metric_split *s, cJSON *obj);

/* metric_heatmap() written as a PNG (atomically); range is the colour bar's
 * half-width, usually the result's max_abs. */
int metric_write_heatmap(const metric_images *in, double range, const char *path, ao_error *err);

#endif
