/* metric_conventions: is an AO image the view it claims, or the view read
 * another way? The likely mistakes of a renderer's camera (upside down,
 * mirrored, a pixel off, the other field-of-view axis) each predict an
 * image from the reference; the image's gradient field is scored against
 * each prediction, and its smoothed values against the reference's.
 * Used by the convention check of command renderers (runner/
 * external_check.c, on the bundled room) and by compare (on whatever two
 * images it is given). Thresholds: reports/README.md, "Conventions". */
#ifndef METRIC_CONVENTIONS_H
#define METRIC_CONVENTIONS_H

typedef enum metric_mistake {
    MISTAKE_AS_IS, MISTAKE_FLIPPED, MISTAKE_MIRRORED, MISTAKE_LEFT, MISTAKE_RIGHT, MISTAKE_UP,
    MISTAKE_DOWN, MISTAKE_OTHER_FOV, MISTAKE_COUNT
} metric_mistake;

/* What each reading means, for a message; and its key in a verdict file. */
extern const char *const METRIC_MISTAKE_TEXT[MISTAKE_COUNT];
extern const char *const METRIC_MISTAKE_KEYS[MISTAKE_COUNT];

/* The margin a mistake's fit must beat the image as drawn by, and the
 * floors an image of the view clears whatever its renderer's own error:
 * its best reading's gradient fit and its value agreement. */
#define METRIC_MISTAKE_MARGIN 0.05
#define METRIC_MISTAKE_FLOOR_FIT 0.1
#define METRIC_MISTAKE_FLOOR_VALUES 0.2

/* The reference a renderer taking yfov for the horizontal field of view
 * would have drawn (w > h: its vertical one narrower by the aspect): the
 * reference's AO and mask zoomed about the frame's centre by w / h
 * (bilinear; a pinhole's field of view scales its image). Out: w * h
 * floats each. */
void metric_other_fov(const float *ao, const float *mask, int w, int h, float *ao_out,
                      float *mask_out);

/* The cosine between img's gradient field and each reading's expected
 * one, over interior pixels that are surface (and away from its edge)
 * under every reading; NaN where there is no gradient. fov_*: the
 * reference of the other field-of-view axis (metric_other_fov, or one
 * rendered that way). */
void metric_mistake_scores(const float *img, const float *ref_ao, const float *ref_mask,
                           const float *fov_ao, const float *fov_mask, int w, int h,
                           double score[MISTAKE_COUNT]);

/* The correlation of img's values with the reference's over the surface,
 * both smoothed by a 5x5 box; NaN when img is constant there. */
double metric_value_agreement(const float *img, const float *ref_ao, const float *ref_mask, int w,
                              int h);

/* The verdict: -1 when the image is the view as drawn, the mistake that
 * explains it better (by the margin), or MISTAKE_COUNT when it is no
 * reading of the view at all (under the floors, or constant). */
int metric_mistake_judge(const double score[MISTAKE_COUNT], double agreement);

#endif
