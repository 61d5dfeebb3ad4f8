/* gate_internal: what the gate's files share (gate.c: the run;
 * gate_file.c: the gate file; gate_output.c: JUnit, Markdown, heatmaps).
 * Not for use outside reports/. */
#ifndef GATE_INTERNAL_H
#define GATE_INTERNAL_H

#include <cjson/cJSON.h>

#include "ao_error.h"
#include "gate.h"

typedef struct limit {
    char metric[32];
    gate_kind kind;
    double value;        /* max/min: the limit; regression, stable: relative change */
    double sigmas;       /* regression, stable: allowed multiples of the noise */
    double detect;       /* regression, stable: the change it must be able to see
                          * (its allowance at most this, relative to the baseline);
                          * 0 none */
} limit;

typedef struct gate {
    char name[96];
    char scene[64];      /* "*" = every scene */
    const cJSON *select; /* NULL = every setting (not the converged points) */
    limit *limits;
    int nlimits;
} gate;

typedef gate_check check;

/* The gate file's key of each kind ("max", "min", "regression", "stable"). */
extern const char *const GATE_LIMIT_KINDS[];
int gate_is_absolute(gate_kind k);
/* A metric a gate may name (metric.h's and sweep.h's tables). */
int gate_known_metric(const char *name);

/* ---- gate_file.c ---- */
/* The gates of a gate file's root; NULL with err naming the file and key. */
gate *gate_read_file(const cJSON *root, const char *file, int *count, ao_error *err);
/* Whether a result row is one of the gate's (its scene and select). */
int gate_matches(const gate *g, const cJSON *row);
/* The row of rows with this scene and id, or NULL. */
const cJSON *gate_find_row(const cJSON *rows, const char *scene, const char *id);

/* ---- gate_output.c ---- */
void gate_failure_heatmap(const char *dir, const sweep_plan *p, const cJSON *row, check *c);
int gate_skipped_of(const check *cs, int n);
int gate_write_junit(const char *path, const check *cs, int n, int failed, ao_error *err);
int gate_write_summary_md(const char *path, const check *cs, int n, int failed, ao_error *err);

#endif
