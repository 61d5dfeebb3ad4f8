/* metric_motion: how an AO image changes between two frames of a camera
 * path, against how the truth changes (metrics/README.md, "In motion").
 *
 * The truth gives a surface point the same AO from every view; what a
 * screen-space method gives it moves with the camera (what the depth buffer
 * holds, a noise tile fixed to the screen). Each pixel of frame b is taken
 * back to the surface point it shows (the reference's depth through b's
 * camera), then into frame a (a's camera), where both images are sampled
 * bilinearly; a pixel counts where that point is the one a shows there (its
 * four neighbours hold surface at the point's depth: no disocclusion, no
 * silhouette) and away from b's depth discontinuities. Then
 *
 *     change = rms over those pixels of (test_b - test_a) - (ref_b - ref_a)
 *
 * corrected for the truth's own noise as rmse_corrected is: the mean
 * variance of ref_b - ref_a from the reference's standard errors (the
 * bilinear weights' squares for a) is taken off the mean square, for two
 * references of independent samples (another camera); two of the same
 * samples (one camera twice) have no noise in their difference.
 * Between consecutive frames it is the flicker; between frames far apart,
 * the view consistency. */
#ifndef METRIC_MOTION_H
#define METRIC_MOTION_H

#include "ao_error.h"
#include "camera.h"

/* One frame: borrowed pointers, w x h of the camera. */
typedef struct metric_frame {
    const camera *cam;
    const float *test;       /* the AO under test */
    const float *ref;        /* the truth's AO */
    const float *ref_stderr; /* its standard error; NULL: exact */
    const float *depth;      /* the reference's view depth (the camera's, along its axis) */
    const float *mask;       /* the reference's surface mask; NULL: all surface */
    const float *test_mask;  /* the test's; NULL: all surface */
    /* Which samples the reference drew (its seed and camera, hashed): two
     * frames of one id hold the same truth, whose noise then cancels in
     * their difference and is not taken off; 0: unknown, independent. */
    unsigned long long truth_samples;
} metric_frame;

typedef struct metric_change {
    double change;        /* corrected rms of the test's change minus the truth's */
    double raw;           /* the same, uncorrected */
    double truth_noise;   /* rms standard error of the truth's change */
    double truth_change;  /* rms of the truth's change (its noise and the reprojection's) */
    double test_change;   /* rms of the test's change */
    long pixels;          /* pixels of b that count */
    long truth_rejected;  /* pixels the reprojection found but the truth's change ruled out */
    int resolved;         /* 0: the truth's noise is too large to tell (change is NaN) */
} metric_change;

/* A pixel counts only where the truth's own change is within this many of
 * its standard errors plus METRIC_MOTION_FLOOR (half an 8-bit level):
 * elsewhere the truth itself says the reprojected sample is not the same
 * AO (metric_motion.c). */
#define METRIC_MOTION_TRUTH_SIGMAS 3.0
#define METRIC_MOTION_FLOOR (1.0 / 512)

/* A point is the one frame a shows when a's depth at its four neighbours
 * is within this fraction of its own depth in a. */
#define METRIC_MOTION_DEPTH_TOL 0.02

/* What the truth's noise can resolve: a change is measured only where the
 * variance taken off (the truth's noise on the difference) is at most this
 * share of the raw mean square. Past it, the corrected change is smaller
 * than the noise it subtracted, and its value is the error of that noise's
 * estimate (the reference's block spread, conservative by up to 2x:
 * reference/README.md): a too-noisy truth would read every setting's
 * flicker as 0. Such a change is not measured (NaN, resolved 0), never 0.
 * Two frames of one truth (no noise in their difference) always resolve. */
#define METRIC_MOTION_MAX_NOISE_SHARE 0.5
/* Where such a change is written (motion's JSON, a row's motion block),
 * the key that says so and why. */
#define METRIC_MOTION_NOT_MEASURED "not_measured"
#define METRIC_MOTION_NOT_MEASURED_WHY \
    "the reference's noise on a frame difference is over half the raw change's mean square"

/* The change from frame a to frame b (same size). -1 with err set on bad
 * input (sizes, missing channels, out of memory); no pixel that counts is
 * no error: pixels 0 and NaN values. */
int metric_change_between(const metric_frame *a, const metric_frame *b, metric_change *out, ao_error *err);

/* The changes of a path's pairs (consecutive frames: the flicker; frames
 * half the path apart: the view consistency), summed as they come. */
typedef struct metric_change_sum {
    double s2, tn2, tc2, r2, worst;
    int used, worst_from;
    long counted, rejected;
} metric_change_sum;
typedef struct metric_path_change {
    double value;          /* rms over the pairs with pixels that count of their change */
    double worst;          /*   the worst pair's, from frame worst_from */
    int worst_from;        /*   (-1: none) */
    double truth_noise;    /* rms of the pairs' truth_noise */
    double truth_excess;   /* the truth's change beyond its noise: 0 for a view-independent
                            * truth and an exact reprojection */
    double truth_rejected; /* the share of the reprojected points the truth ruled out */
    int resolved;          /* 0: the truth's noise over the pairs was too large to tell a
                            * change (METRIC_MOTION_MAX_NOISE_SHARE): value and worst NaN */
} metric_path_change;
/* Adds the change of the pair (from, from + step); a pair without pixels
 * that count adds nothing to the rms. */
void metric_change_add(metric_change_sum *s, const metric_change *c, int from);
/* NaN where no pair counted. */
metric_path_change metric_change_total(const metric_change_sum *s);

/* One frame of a path's animated image: the test's AO, the reference's
 * (grey) and the error (blue too dark through white to red too bright,
 * full at 0.25, as compare's heatmap), side by side, background dark
 * grey: 3w x h RGB bytes (free them), or NULL when out of memory. */
unsigned char *metric_motion_gif_frame(const metric_frame *f, int w, int h);

#endif
