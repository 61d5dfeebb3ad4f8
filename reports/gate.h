/* gate: sweep results against thresholds and a baseline, for CI.
 *
 * A gate file (JSON, reports/README.md) lists gates: which scenes and
 * points (a selector on the settings), limits on any metric ("max", "min")
 * and regression limits against a baseline results folder: a metric may grow
 * by at most max(relative * |baseline|, sigmas * the statistical noise of
 * the two measurements). gate_run() returns every check (value, limit,
 * margin, pass or fail) for the caller to print; failures name the heatmap
 * of the failing image, written to RESULTS_DIR/gate/.
 *
 * Outcome: 0 every check passed, 1 a check failed, 2 bad input (missing
 * results, a malformed gate file, a selector that matches nothing).
 */
#ifndef GATE_H
#define GATE_H

#include "ao_error.h"
#include "sweep.h"

typedef struct gate_desc {
    const char *baseline;        /* NULL: regression limits are an error, unless skip_regression */
    int skip_regression;         /* no baseline: each regression/stable check is skipped
                                  * (a JUnit <skipped>), not an error */
    int allow_missing;           /* planned points without a result: each a failed check,
                                  * not an error */
    const char *junit;           /* NULL: no JUnit XML */
    const char *summary_md;      /* NULL: no Markdown summary (a CI job page's) */
    int update_baseline;         /* write the results as the baseline when every max and min
                                  * limit passes (regression and stability checks compare
                                  * with the baseline being replaced, so they do not count) */
} gate_desc;

typedef enum gate_kind {
    GATE_MAX,        /* value <= limit */
    GATE_MIN,        /* value >= limit */
    GATE_REGRESSION, /* no worse than baseline by more than the allowance, in the
                      * metric's direction (gate_metric_direction): an error
                      * <= baseline + allowance, psnr and ssim >= baseline -
                      * allowance, |bias| <= |baseline| + allowance */
    GATE_STABLE      /* |value - baseline| <= allowance */
} gate_kind;

typedef struct gate_check {
    char gate[96], scene[64], id[96];
    char what[96];       /* "rmse <= 0.2", "rmse <= baseline 0.1 + 0.003" */
    char metric[32];     /* "rmse": with gate, scene, id and kind, the check's stable name */
    gate_kind kind;
    double value;        /* GATE_STABLE: |value - baseline| */
    double limit, margin; /* margin >= 0 passes; NaN when a value is missing */
    int pass;
    int skipped;         /* a regression/stable check with nothing to compare with */
    char note[300];      /* why it failed, or its heatmap */
    /* REGRESSION and STABLE: the smallest change of the value it fails on
     * at its seeds and sigmas, were the change to decorrelate the seeds (a
     * new kernel: the paired spread then the two sides' own), and that
     * noise; NaN for a max or min. */
    double detect, noise;
    double base;         /* REGRESSION and STABLE: the baseline's value; NaN otherwise */
    double seconds;      /* the point's timed frames, wall clock (JUnit's time); 0 unknown */
} gate_check;

typedef struct gate_result {
    gate_check *checks;      /* owned: gate_result_free() */
    int count, failed;
    int failed_absolute;     /* of which max/min limits */
    int regression_skipped;  /* regression or stable limits given, no baseline read */
    int baseline_other_plan; /* --update-baseline over a baseline of another plan */
    int baseline_updated;    /* 1 updated, -1 held back by a failed max/min, 0 not asked */
} gate_result;

/* Returns 0 (all pass), 1 (a check failed), or -1 with err set (bad input
 * or a failure to write). out is filled whenever the result is 0 or 1. */
int gate_run(const char *gate_path, const char *results_dir, const gate_desc *d,
             gate_result *out, ao_error *err);
void gate_result_free(gate_result *r);

/* How much one point's frame time moves between two identical runs on
 * one machine, relative (a standard deviation), beyond what its rounds'
 * spread shows: part of every frame_seconds noise, so that a time gate
 * passes reruns of the same build. Measured by bench/gate_timing.sh on
 * this project's 2-core machines (reports/README.md, "Timing"). */
#define GATE_TIME_RUN_TO_RUN 0.15

/* One check's arithmetic. MAX/MIN: limit_value is the limit. REGRESSION and
 * STABLE: the allowance is max(relative * |base|, sigmas * noise), noise the
 * combined standard error of the two measurements. A value exactly at the
 * limit passes; a missing (NaN) value never does; an infinite one passes
 * only on its right side (PSNR +inf against a minimum). Sets kind, value,
 * limit, margin, pass and what. */
void gate_evaluate(gate_check *c, gate_kind kind, const char *metric, double limit_value,
                   double relative, double sigmas, double value, double base, double noise);

/* Which way a metric a gate may name is better (metric.h's table, and
 * sweep.h's for the split and the cost): what a "regression" of it is. */
#include "metric.h"
metric_direction gate_metric_direction(const char *name);

/* Which of a plan's points the gates of gate_path select (selected[i]),
 * each judged on the row it will have (its scene, id, converged,
 * is_default and settings(p, q), the renderer's settings object): what
 * `sweep --gate` gives every seed of a race. 0, or -1 with err set. */
struct cJSON;
int gate_select_points(const char *gate_path, const sweep_plan *p,
                       struct cJSON *(*settings)(const sweep_plan *, const sweep_point *),
                       unsigned char *selected, ao_error *err);

/* Reads and checks a gate file alone (every problem at once): 0 or -1. */
int gate_check_file(const char *gate_path, ao_error *err);

#endif
