/* What tune.c and tune_grid.c share: the budget a setting keeps and the
 * grid's best setting at it (tune.h is the interface). */
#ifndef TUNE_INTERNAL_H
#define TUNE_INTERNAL_H

#include <stdint.h>

#include "ao_error.h"
#include "metric.h"
#include "ssao_method.h"

struct cJSON;

typedef enum tune_budget { BUDGET_NONE, BUDGET_FETCHES, BUDGET_FRAME } tune_budget;

/* The best setting of a method in a sweep's results folder, chosen as the
 * tuner chooses: on the tuner's training views and seeds, at the settings
 * the tuner holds fixed (every setting but the method's own and the
 * seed), within the same budget. */
typedef struct tune_grid_query {
    const char *dir;           /* the sweep's output folder (results.json, plan.json) */
    ssao_method m;
    const struct cJSON *rows;  /* the design default's training rows: views and fixed settings */
    const uint32_t *seeds;
    int nseeds;
    const char *metric;
    metric_direction better;
    tune_budget kind;
    double budget;             /* fetches per pixel, or seconds on clock */
    const char *clock;
} tune_grid_query;

typedef struct tune_grid_best {
    double v[SSAO_METHOD_MAX_PARAMS]; /* its method's parameters */
    double value;                     /* the grid's own mean, over those views and seeds */
    int settings;                     /* settings of the method compared */
    int renders;                      /* the grid's renders of the method: every row of it */
} tune_grid_best;

/* 0 with out filled; -1 with err set (AO_ERR_INPUT: the folder, or no
 * setting of the method there that the comparison can take). The folder
 * is read as report reads one (its plan and results checked). */
int tune_grid_find(const tune_grid_query *q, tune_grid_best *out, ao_error *err);

#endif
