/* report_model: what the report shows, computed from a sweep folder before
 * anything is written: per scene, each setting's row (averaged over seeds,
 * with their spread), the Pareto front of error against frame time, the
 * design default and the least-error setting; over all scenes, each
 * setting's mean. report.c writes every output from it.
 *
 * Ownership: report_model_load() returns a model the caller frees with
 * report_model_destroy(); rows point into the model's plan and results.
 */
#ifndef REPORT_MODEL_H
#define REPORT_MODEL_H

#include <cjson/cJSON.h>

#include "ao_error.h"
#include "sweep.h"

/* Run-time budgets of the recommendation table, in multiples of the design
 * default's frame time on the same scene and machine. */
#define REPORT_NBUDGETS 4
extern const double REPORT_BUDGETS[REPORT_NBUDGETS];

typedef struct report_row {
    const cJSON *j;          /* the result row (its first seed's) */
    const sweep_point *pt;
    double err;              /* the scene's error metric */
    double rmse, banding, noise, method, sampling, seconds;
    int pareto;
    int n;                   /* seeds averaged into this row (scenes, in the all-scenes table) */
    double err2, err_sd;     /* sum of err^2 while adding; the spread over seeds */
} report_row;

typedef struct report_scene {
    const sweep_scene *sc;
    char stem[64];           /* its files' names in report/ (esc_file_stem): never the raw name */
    char metric[32];         /* "rmse", or the scene's first meaningful metric */
    int has_banding;         /* banding is meaningful here */
    report_row *rows;
    int n;
    int def, best;           /* indices into rows, -1 when absent */
    int seeds;               /* the most seeds behind one row */
} report_scene;

typedef struct report_model {
    sweep_plan *plan;
    cJSON *results;
    report_scene *scenes;    /* one per plan scene */
    report_row *all;         /* over the scenes that measure rmse */
    int nall;
    double all_base;         /* the design default's mean frame time */
    char gl_renderer[256];
    char timed_on[512];      /* "GL renderer, timing method" of every row */
} report_model;

report_model *report_model_load(const char *dir, ao_error *err);
void report_model_destroy(report_model *m);

/* A setting that competes: not the converged yardstick, and at the scene's
 * declared radius (another radius is another quantity). */
int report_candidate(const sweep_point *q);

/* Adds one result row to a scene: a further seed of settings seen already
 * joins their row. s->rows must hold room for one more. */
void report_scene_add(report_scene *s, const report_row *v);
/* Averages the seeds, their spread, the Pareto front among candidates, the
 * default and the least-error row. */
void report_scene_finish(report_scene *s);
/* Marks rows no other row beats in both error and time (NaN never is). */
void report_mark_pareto(report_row *r, int n);
/* The least-error candidate whose time fits the budget, or NULL. */
const report_row *report_budget_best(const report_row *rows, int n, double budget_seconds);

#endif
