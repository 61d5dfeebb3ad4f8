/* What the tuner's files share (tune.h is the interface): tune.c the
 * search, tune_eval.c an evaluation (a one-setting sweep, cached),
 * tune_output.c what tune.json says of a method, tune_grid.c the grid's
 * best setting at the same budget. */
#ifndef TUNE_INTERNAL_H
#define TUNE_INTERNAL_H

#include <nlopt.h>
#include <stdint.h>

#include "ao_error.h"
#include "metric.h"
#include "ssao_method.h"
#include "sweep.h"

struct cJSON;

#define TUNE_MAX_PARAMS SSAO_METHOD_MAX_PARAMS
#define TUNE_MAX_EVALS 500
#define TUNE_MAX_TRACE TUNE_MAX_EVALS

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

/* A parameter searched: its index in the method's table and its range,
 * searched on a log scale where it spans two decades or more of positive
 * values (a falloff of 0.001 to 1), else linearly; an integer is rounded to
 * the nearest count before it is rendered (an evaluation of a count
 * already rendered is the cache's). */
typedef struct tuned_param {
    int k;
    double lo, hi;
    int log, integer;
} tuned_param;

/* What one evaluation measured over views and seeds. */
typedef struct measured {
    double mean;      /* over seeds of the mean over views: the objective's value */
    double stderr;    /* of that mean, over seeds */
    double per_seed[SWEEP_MAX_SEEDS];
    int seeds;
    double fetches;   /* texture fetches per pixel (the budget) */
    double frame;     /* the mean over rows of the frame time, seconds, on `clock` */
    char clock[32];
    /* The error split's terms, means over rows (metrics/README.md, "Why a
     * setting is wrong"): what screen space misses and what the estimator adds. */
    double screen_bias, estimator_bias, screen_rmse, estimator_rmse;
    char image[1600]; /* the first point's AO image, relative to OUT; "" none */
} measured;

typedef struct tune_ctx {
    const char *out, *base_json; /* the sweep file's keys, scenes absolute (JSON text) */
    const struct cJSON *held_scenes;    /* NULL: none */
    const char *grid;            /* a sweep's folder whose best setting is compared; NULL none */
    ssao_method m;
    double v[SSAO_METHOD_MAX_PARAMS]; /* every parameter's value: the fixed ones, the searched ones */
    tuned_param tp[TUNE_MAX_PARAMS];
    int ntp;
    uint32_t seeds[SWEEP_MAX_SEEDS], held[SWEEP_MAX_SEEDS];
    int nseeds, nheld;
    char metric[32];
    metric_direction dir;
    int global; /* "optimiser": "global" */
    /* The budget a setting must keep: fetches per pixel (known before it
     * renders: the design default's, measured, plus the difference of the
     * method's samples; "default": the design default's own), or a frame
     * time on a named clock (known once rendered). */
    tune_budget budget_kind;
    double budget_asked; /* fetches, seconds; 0 with budget_default */
    int budget_default;
    char clock[32];
    double budget, def_fetches, def_samples; /* per method */
    int evals, evals_cap, renders, jobs, progress, skipped;
    double trace[TUNE_MAX_TRACE];
    double best, best_v[SSAO_METHOD_MAX_PARAMS];
    /* The last evaluation, for the constraint NLopt asks of the same x. */
    double last_v[SSAO_METHOD_MAX_PARAMS];
    measured last;
    int have_last;
    ao_error *err;
    int failed;
    nlopt_opt opt; /* the search under way: stopped at the cap */
} tune_ctx;

/* A setting measured on the training seeds, the held-out seeds and the
 * held-out scenes. */
typedef struct measured3 {
    measured train, held, scenes;
} measured3;

/* A method's search done: what tune.json says of it. */
typedef struct tune_outcome {
    const char *optimiser, *why;
    double def[SSAO_METHOD_MAX_PARAMS];       /* the design default */
    const measured3 *tuned, *dflt, *grid;     /* grid: with tune_ctx.grid */
    const tune_grid_best *gb;
    int evals, search_renders;
    double seconds;
} tune_outcome;

/* ---- tune_eval.c ---- */
/* Evaluates the setting v on seeds (held: on the held-out scenes; twins:
 * with the converged twins, for the error split): its sweep in
 * OUT/evals/METHOD-HASH, done before or rendered now. With rows_out, its
 * results' rows are handed over (the caller's to delete). 0, or -1 with
 * c->err set. */
int tune_evaluate(tune_ctx *c, const double *v, const uint32_t *seeds, int nseeds, int held,
                  int twins, measured *out, struct cJSON **rows_out);

/* ---- tune_output.c ---- */
/* The setting as render flags and as a sweep block, into o. */
void tune_setting_outputs(const tune_ctx *c, const double *v, struct cJSON *o);
/* training, held_out_seeds and held_out_scenes: m's under name, and (m
 * not d) the paired differences with d, the default's. */
void tune_measured3_json(const tune_ctx *c, struct cJSON *o, const char *name, const measured3 *m,
                         const measured3 *d);
/* The method's block of tune.json, into methods_out. */
void tune_method_json(const tune_ctx *c, const tune_outcome *oc, struct cJSON *methods_out);

#endif
