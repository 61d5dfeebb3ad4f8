/* gate: sweep results against thresholds and a baseline, for CI.
 *
 * A gate file (JSON, reports/README.md) lists gates: which scenes and
 * points (a selector on the settings), limits on any metric ("max", "min")
 * and regression limits against a baseline results folder: a metric may grow
 * by at most max(relative * |baseline|, sigmas * the statistical noise of
 * the two measurements). Every check is printed as a row (value, limit,
 * margin, pass or fail); failures name the heatmap of the failing image.
 *
 * Outcome: 0 every check passed, 1 a check failed, 2 bad input (missing
 * results, a malformed gate file, a selector that matches nothing).
 */
#ifndef GATE_H
#define GATE_H

#include "ao_error.h"

typedef struct gate_desc {
    const char *baseline;        /* NULL: regression limits are skipped (and said so) */
    const char *junit;           /* NULL: no JUnit XML */
    int update_baseline;         /* write the results as the baseline when every max and min
                                  * limit passes (regression and stability checks compare
                                  * with the baseline being replaced, so they do not count) */
} gate_desc;

typedef struct gate_summary {
    int checks, failed;
} gate_summary;

/* Returns 0 (all pass), 1 (a check failed), or -1 with err set (bad input
 * or a failure to write). */
int gate_run(const char *gate_path, const char *results_dir, const gate_desc *d,
             gate_summary *out, ao_error *err);

/* Reads and checks a gate file alone (every problem at once): 0 or -1. */
int gate_check_file(const char *gate_path, ao_error *err);

#endif
