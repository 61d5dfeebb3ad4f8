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
/* What a scene's verdicts say of the seeds (verdicts.json, the page): that
 * their spread was measured, or that, from one seed, ties hold each
 * method's typical spread (its table's seed_spread) in its place. */
const char *report_seeds_note(int unmeasured);

#define REPORT_NBUDGETS 4
extern const double REPORT_BUDGETS[REPORT_NBUDGETS];

/* Times closer than this fraction are ties whatever their rounds' spread
 * says: the least run-to-run change of a time ratio on a shared machine
 * (measured: reports/README.md, "Timing"). */
#define REPORT_TIME_TIE 0.10

typedef struct report_row {
    const cJSON *j;          /* the result row (its first seed's) */
    const sweep_point *pt;
    const sweep_plan *plan;  /* pt's (its renderer's name and parameters) */
    double err;              /* the scene's error metric */
    double rmse, banding, noise, method, sampling, seconds;
    double t_lo, t_hi;       /* the time's interval: its rounds' quartiles, at least
                              * REPORT_TIME_TIE either side (report_row_spread) */
    double err_u;            /* the error's standard uncertainty: the reference's noise
                              * and the seeds' spread (0 when unknown) */
    double fetches;          /* texture fetches per pixel: the cost no machine changes */
    int pareto;              /* 1: on the front; 2: on it only within the spread (a tie) */
    int n;                   /* seeds averaged into this row (scenes, in the all-scenes table) */
    double err2, err_sd;     /* sum of err^2 while adding; the spread over seeds (the
                              * method's typical one when one seed, 0 when none) */
    sweep_seed_spread spread; /* how err_sd was had */
    const char *clock;       /* what its time is (timing.clock): times of two clocks
                              * are never compared (fronts and budgets per clock) */
} report_row;

/* A budget's pick: the least error among the settings whose time is within
 * the budget with confidence (the pick among those whose errors cannot be
 * told apart: the fewest fetches, then the id, so that noise in the times
 * never decides it), and its ties: the others among those, and the settings
 * as good or better that might fit (their time within the spread of the
 * budget). */
#define REPORT_MAX_TIES 64
/* Ties the page lists (the best errors first; verdicts.json lists all). */
#define REPORT_PAGE_TIES 8
typedef struct report_pick {
    const report_row *best;  /* NULL: none fits */
    const report_row *ties[REPORT_MAX_TIES];
    int nties, more_ties;    /* listed, and beyond those listed */
} report_pick;

typedef struct report_scene {
    const sweep_scene *sc;
    char stem[64];           /* its files' names in report/ (esc_file_stem): never the raw name */
    char metric[32];         /* "rmse", or the scene's first meaningful metric */
    int has_banding;         /* banding is meaningful here */
    int banding_zero;        /* ... and every candidate's banding is 0 (nothing to plot) */
    report_row *rows;
    int n;
    int def, best;           /* indices into rows, -1 when absent */
    int seeds;               /* the most seeds behind one row */
    int other_clocks;        /* candidate rows timed by another clock than the
                              * default's: their own front, no budget pick, not "least error" */
    int unmeasured;          /* rows of one seed whose image the seed decides: their
                              * spread is the method's typical one, not measured */
} report_scene;

typedef struct report_model {
    sweep_plan *plan;
    cJSON *results;
    report_scene *scenes;    /* one per plan scene */
    report_row *all;         /* over the scenes that measure rmse */
    int nall;
    const report_row *all_def; /* the design default among them; NULL when absent */
    char gl_renderer[256];
    char timed_on[512];      /* "GL renderer, timing method" of every row */
    char timed_own[512];     /* "NAME: its timing" of each command renderer's rows */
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
/* Widens a row's time interval to at least REPORT_TIME_TIE either side of
 * its time (t_lo, t_hi 0: its time alone). */
void report_row_spread(report_row *r);
/* -1, 0 or 1: a's time is below b's with confidence (the intervals do not
 * overlap), a tie, or above. */
int report_time_cmp(const report_row *a, const report_row *b);
/* The same for errors: apart by more than 2 standard uncertainties of the
 * difference. */
int report_err_cmp(const report_row *a, const report_row *b);
/* Marks the front: a row is off it when another beats it with confidence:
 * faster beyond the spread and no worse in error (within its uncertainty),
 * or of the same cost (the same fetches in the same passes) and better in
 * error; on it (1), or on it only because the spread cannot tell (2: no row
 * beats it with confidence, but one is no worse within the spread and better
 * by a point value). NaN never is. */
void report_mark_pareto(report_row *r, int n);
/* Whether two rows' times are of one clock (unknown: the built-in's). */
int report_same_clock(const report_row *a, const report_row *b);
/* The pick of a budget: budget times the default's time (def), with
 * confidence: a setting's upper time over the default's lower is at most
 * the budget. def NULL: budget is in seconds. */
report_pick report_budget_pick(const report_row *rows, int n, const report_row *def, double budget);

/* One name per setting: "k20 n4 b4", "hbao d8x4 n4 b4", "mine u_strength=1"
 * (what differs across a scene, short); plots and tables use it, the full
 * id on hover. */
void report_short_label(const sweep_plan *p, const sweep_point *q, char *out, size_t size);
/* Its motion settings where set: " npf acc0.2" (a path view's points). */
void report_motion_label(const sweep_point *q, char *out, size_t size);
/* "points/SCENE/IDSUFFIX", each component percent-encoded. */
void report_point_url(char *out, size_t size, const char *scene, const char *id, const char *suffix);
/* "report/STEM-IDSUFFIX": the stem is plain already, the id is encoded. */
void report_file_url(char *out, size_t size, const char *stem, const char *id, const char *suffix);

#endif
