/* tune: NLopt proposes, a one-setting sweep evaluates (tune.h): the
 * search, its budget and its checks; an evaluation is tune_eval.c's, what
 * tune.json says of a method tune_output.c's. */
#include "tune.h"
#include "tune_internal.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "scene.h"
#include "ssao_method.h"
#include "sweep.h"
#include "sweep_run.h"
#include "tune_page.h"
#include "version.h"

#define TUNE_DEFAULT_EVALS 30

static double to_value(const tuned_param *t, double x)
{
    double v = t->log ? t->lo * pow(t->hi / t->lo, x) : t->lo + x * (t->hi - t->lo);
    v = fmin(t->hi, fmax(t->lo, v));
    return t->integer ? round(v) : v;
}

static double to_unit(const tuned_param *t, double v)
{
    double x = t->log ? log(v / t->lo) / log(t->hi / t->lo) : (v - t->lo) / (t->hi - t->lo);
    return fmin(1, fmax(0, x));
}

static int measure3(tune_ctx *c, const double *v, measured3 *m)
{
    memset(m, 0, sizeof *m);
    return tune_evaluate(c, v, c->seeds, c->nseeds, 0, 1, &m->train, NULL) != 0 ||
                   tune_evaluate(c, v, c->held, c->nheld, 0, 0, &m->held, NULL) != 0 ||
                   (c->held_scenes && tune_evaluate(c, v, c->held, c->nheld, 1, 0, &m->scenes, NULL) != 0)
               ? -1 : 0;
}

/* The fetches per pixel of v: the design default's, measured, and the
 * difference of the method's samples (its other passes do not change). */
static double fetches_of(const tune_ctx *c, const double *v)
{
    return c->def_fetches + SSAO_METHODS[c->m].samples(v) - c->def_samples;
}

/* The training evaluation of the point x, once for the objective and the
 * constraint NLopt asks of it. */
static const measured *evaluate_at(tune_ctx *c, const double *x, double *v)
{
    memcpy(v, c->v, sizeof c->v);
    for (int i = 0; i < c->ntp; i++)
        v[c->tp[i].k] = to_value(&c->tp[i], x[i]);
    if (c->have_last && memcmp(v, c->last_v, sizeof c->last_v) == 0)
        return &c->last;
    if (tune_evaluate(c, v, c->seeds, c->nseeds, 0, 0, &c->last, NULL) != 0) {
        c->failed = 1;
        return NULL;
    }
    memcpy(c->last_v, v, sizeof c->last_v);
    c->have_last = 1;
    return &c->last;
}

/* A setting within the budget, and by how much (<= 0) or not (> 0): the
 * budget's share exceeded. */
static double over_budget(const tune_ctx *c, const double *v, const measured *m)
{
    switch (c->budget_kind) {
    case BUDGET_FETCHES: return (fetches_of(c, v) - c->budget) / c->budget;
    case BUDGET_FRAME: return m ? (m->frame - c->budget) / c->budget : 0;
    default: return -1;
    }
}

/* NLopt's constraint: <= 0 within the budget. A fetch budget is known
 * before anything renders; a frame time is the evaluation's. */
static double constraint(unsigned n, const double *x, double *grad, void *data)
{
    (void)n, (void)grad;
    tune_ctx *c = data;
    double v[SSAO_METHOD_MAX_PARAMS];
    if (c->failed)
        return 0;
    if (c->budget_kind == BUDGET_FETCHES) {
        memcpy(v, c->v, sizeof v);
        for (int i = 0; i < c->ntp; i++)
            v[c->tp[i].k] = to_value(&c->tp[i], x[i]);
        return over_budget(c, v, NULL);
    }
    const measured *m = evaluate_at(c, x, v);
    return m ? over_budget(c, v, m) : 0;
}

/* NLopt's objective: the training mean, signed so that less is better. A
 * setting over a fetch budget is not rendered: its value is the best so
 * far and its excess (the constraint keeps the optimiser away; the best
 * is only ever a setting within the budget). */
static double objective(unsigned n, const double *x, double *grad, void *data)
{
    (void)n, (void)grad;
    tune_ctx *c = data;
    if (c->failed)
        return HUGE_VAL;
    double v[SSAO_METHOD_MAX_PARAMS];
    memcpy(v, c->v, sizeof v);
    for (int i = 0; i < c->ntp; i++)
        v[c->tp[i].k] = to_value(&c->tp[i], x[i]);
    /* The cap, whatever the algorithm's own count (DIRECT checks its own
     * only between its rounds). */
    if (c->evals >= c->evals_cap) {
        nlopt_force_stop(c->opt);
        return isfinite(c->best) ? c->best : HUGE_VAL;
    }
    if (c->budget_kind == BUDGET_FETCHES && over_budget(c, v, NULL) > 0) {
        c->skipped++;
        return (isfinite(c->best) ? c->best : 1) + over_budget(c, v, NULL);
    }
    const measured *m = evaluate_at(c, x, v);
    if (!m)
        return HUGE_VAL;
    double f = c->dir == METRIC_HIGHER ? -m->mean : m->mean;
    if (c->evals < TUNE_MAX_TRACE)
        c->trace[c->evals] = m->mean;
    c->evals++;
    int within = over_budget(c, v, m) <= 0;
    if (f < c->best && within) {
        c->best = f;
        memcpy(c->best_v, v, sizeof v);
    }
    if (c->progress)
        fprintf(stderr, "ssaoval: tune: %s evaluation %d: %s %.6g%s\n", SSAO_METHODS[c->m].name,
                c->evals, c->metric, m->mean, within ? "" : " (over the budget)");
    return f;
}

static int seeds_of(const cJSON *t, const char *key, const uint32_t *def, int ndef, uint32_t *out,
                    const char *file, ao_error *e)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(t, key);
    if (!a) {
        memcpy(out, def, (size_t)ndef * sizeof *out);
        return ndef;
    }
    int n = 0;
    for (const cJSON *s = cJSON_IsArray(a) ? a->child : NULL; s; s = s->next) {
        double x;
        char w[64];
        snprintf(w, sizeof w, "tune.%s[%d]", key, n);
        if (n == SWEEP_MAX_SEEDS || !jsonout_get_number(s, 0, 4294967295.0, 1, file, w, &x, e))
            return -1;
        out[n++] = (uint32_t)x;
    }
    if (n == 0)
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.%s: expected a list of 1 to %d seeds", file, key,
                     SWEEP_MAX_SEEDS);
    return n ? n : -1;
}

/* The parameters tune.params names for method m (each [lo, hi] within the
 * table's range), or, when it names none, every real parameter of m over
 * the table's range, at most 10 times its default. */
static int read_params(tune_ctx *c, const cJSON *t, const char *file, ao_error *e)
{
    const ssao_method_info *mi = &SSAO_METHODS[c->m];
    const cJSON *all = cJSON_GetObjectItemCaseSensitive(t, "params");
    const cJSON *mine = all ? cJSON_GetObjectItemCaseSensitive(all, mi->name) : NULL;
    c->ntp = 0;
    for (int k = 0; k < mi->param_count; k++) {
        const ssao_param *pa = &mi->param[k];
        c->v[k] = pa->def;
        const cJSON *r = mine ? cJSON_GetObjectItemCaseSensitive(mine, pa->key) : NULL;
        if (mine && !r)
            continue;
        if (!mine && pa->type != SSAO_PARAM_REAL)
            continue;
        tuned_param tp = {.k = k, .lo = pa->min, .hi = pa->max, .integer = pa->type == SSAO_PARAM_INT};
        if (pa->type == SSAO_PARAM_RANGE) {
            ao_error_add(e, AO_ERR_INPUT, "%s: tune.params.%s.%s: a range check is a choice, not a "
                         "number to tune (sweep it)", file, mi->name, pa->key);
            return -1;
        }
        if (!r && pa->def > 0 && tp.hi > 10 * pa->def)
            tp.hi = 10 * pa->def;
        if (r) {
            char w[96];
            snprintf(w, sizeof w, "tune.params.%s.%s", mi->name, pa->key);
            double lo, hi;
            if (!cJSON_IsArray(r) || cJSON_GetArraySize(r) != 2 ||
                !jsonout_get_number(cJSON_GetArrayItem(r, 0), pa->min, pa->max, 0, file, w, &lo, e) ||
                !jsonout_get_number(cJSON_GetArrayItem(r, 1), pa->min, pa->max, 0, file, w, &hi, e) ||
                !(lo < hi)) {
                if (!e->code)
                    ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected [LOW, HIGH], LOW < HIGH, within "
                                 "%g..%g", file, w, pa->min, pa->max);
                return -1;
            }
            tp.lo = lo, tp.hi = hi;
        }
        tp.log = tp.lo > 0 && tp.hi / tp.lo >= 100;
        c->tp[c->ntp++] = tp;
    }
    if (mine)
        for (const cJSON *x = mine->child; x; x = x->next) {
            int found = 0;
            for (int k = 0; k < mi->param_count; k++)
                found |= strcmp(x->string, mi->param[k].key) == 0;
            if (!found) {
                ao_error_add(e, AO_ERR_INPUT, "%s: tune.params.%s.%s: not a setting of %s", file,
                             mi->name, x->string, mi->name);
                return -1;
            }
        }
    if (c->ntp == 0) {
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.params.%s: nothing to tune", file, mi->name);
        return -1;
    }
    return 0;
}

/* Scene entries' files and path views made absolute (the evaluations'
 * sweep files live elsewhere). */
static void absolute_paths(cJSON *scenes, const char *base)
{
    for (cJSON *s = cJSON_IsArray(scenes) ? scenes->child : NULL; s; s = s->next) {
        cJSON *f = cJSON_GetObjectItemCaseSensitive(s, "file");
        char abs[PATH_MAX], rel[PATH_MAX + 2048];
        if (cJSON_IsString(f) && f->valuestring[0] != '/') {
            snprintf(rel, sizeof rel, "%s/%s", base, f->valuestring);
            if (realpath(rel, abs))
                cJSON_SetValuestring(f, abs);
        }
        cJSON_DeleteItemFromObjectCaseSensitive(s, "methods");
        cJSON *views = cJSON_GetObjectItemCaseSensitive(s, "views");
        for (cJSON *v = cJSON_IsArray(views) ? views->child : NULL; v; v = v->next) {
            cJSON *pth = cJSON_GetObjectItemCaseSensitive(v, "path");
            if (cJSON_IsString(pth) && pth->valuestring[0] != '/') {
                snprintf(rel, sizeof rel, "%s/%s", base, pth->valuestring);
                if (realpath(rel, abs))
                    cJSON_SetValuestring(pth, abs);
            }
        }
    }
}

/* The optimiser for what c searches, and why (tune.json says it). */
static nlopt_algorithm choose(const tune_ctx *c, const char **why)
{
    if (c->global) {
        *why = "DIRECT-L (Gablonsky's locally biased DIRECT, NLopt's original, which takes the budget "
               "as an inequality constraint): global and deterministic, it divides the box of the "
               "searched settings, for an objective with several minima";
        return NLOPT_GN_ORIG_DIRECT_L;
    }
    if (c->budget_kind != BUDGET_NONE) {
        *why = "COBYLA (Powell): a linear model of the objective and of the budget, an inequality "
               "constraint, from the design default";
        return NLOPT_LN_COBYLA;
    }
    if (c->ntp >= 2) {
        *why = "BOBYQA (Powell): a quadratic model of a smooth objective inside the bounds, from the "
               "design default";
        return NLOPT_LN_BOBYQA;
    }
    *why = "COBYLA (Powell): BOBYQA takes no single parameter; a linear model from the design default";
    return NLOPT_LN_COBYLA;
}

/* The budget for method m, from its design default's training evaluation
 * d: 0, or -1 with err set. */
static int resolve_budget(tune_ctx *c, const measured *d, const double *def)
{
    c->def_fetches = d->fetches, c->def_samples = SSAO_METHODS[c->m].samples(def);
    c->budget = c->budget_default ? d->fetches : c->budget_asked;
    if (c->budget_kind == BUDGET_FETCHES && !(c->budget > 0)) {
        ao_error_set(c->err, AO_ERR_INPUT, "tune.budget.fetches_per_pixel: the design default of %s "
                     "has no measured fetches per pixel", SSAO_METHODS[c->m].name);
        return -1;
    }
    if (c->budget_kind == BUDGET_FRAME && strcmp(d->clock, c->clock) != 0) {
        ao_error_set(c->err, AO_ERR_INPUT, "tune.budget.clock: \"%s\", but the evaluations measure "
                     "\"%s\" (the sweep's timing)", c->clock, d->clock);
        return -1;
    }
    return 0;
}

static int tune_method(tune_ctx *c, cJSON *methods_out)
{
    const ssao_method_info *mi = &SSAO_METHODS[c->m];
    double x[TUNE_MAX_PARAMS], lo[TUNE_MAX_PARAMS], hi[TUNE_MAX_PARAMS], def[SSAO_METHOD_MAX_PARAMS];
    for (int k = 0; k < mi->param_count; k++)
        def[k] = mi->param[k].def;
    for (int i = 0; i < c->ntp; i++) {
        x[i] = to_unit(&c->tp[i], mi->param[c->tp[i].k].def);
        lo[i] = 0, hi[i] = 1;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    c->best = HUGE_VAL, c->evals = 0, c->renders = 0, c->failed = 0, c->skipped = 0, c->have_last = 0;
    memcpy(c->best_v, c->v, sizeof c->v);
    /* The design default first: what a fetch budget is measured from, and
     * the search's start (its first evaluation, then, the cache's). */
    measured3 d3, t3, g3;
    cJSON *def_rows = NULL;
    if (tune_evaluate(c, def, c->seeds, c->nseeds, 0, 0, &d3.train, &def_rows) != 0)
        return -1;
    if (resolve_budget(c, &d3.train, def) != 0) {
        cJSON_Delete(def_rows);
        return -1;
    }
    const char *why;
    nlopt_algorithm alg = choose(c, &why);
    nlopt_opt o = nlopt_create(alg, (unsigned)c->ntp);
    c->opt = o;
    nlopt_set_lower_bounds(o, lo);
    nlopt_set_upper_bounds(o, hi);
    nlopt_set_min_objective(o, objective, c);
    if (c->budget_kind != BUDGET_NONE)
        nlopt_add_inequality_constraint(o, constraint, c, 0);
    nlopt_set_maxeval(o, c->evals_cap);
    nlopt_set_xtol_abs1(o, 1e-3);
    /* A step that changes the objective by under 0.1% changes no verdict
     * (a seed's spread is a few %): the search has converged. */
    nlopt_set_ftol_rel(o, 1e-3);
    double step[TUNE_MAX_PARAMS];
    for (int i = 0; i < c->ntp; i++)
        step[i] = 0.25;
    if (!c->global)
        nlopt_set_initial_step(o, step);
    double f = 0;
    nlopt_optimize(o, x, &f); /* its result code: the evaluations' cap, a tolerance; c->failed says more */
    nlopt_destroy(o);
    c->opt = NULL;
    if (!c->failed && !isfinite(c->best))
        ao_error_set(c->err, AO_ERR_INPUT, "tune.budget: no setting of %s within it was evaluated "
                     "(the design default's fetches per pixel %g, frame %.3g ms)", mi->name,
                     d3.train.fetches, 1e3 * d3.train.frame);
    int evals = c->evals, renders = c->renders, rc = c->failed || !isfinite(c->best) ? -1 : 0;
    /* The found setting, the design default and the grid's best, on what
     * they were tuned on and on what they were not. */
    tune_grid_best gb = {0};
    if (rc == 0)
        rc = measure3(c, c->best_v, &t3) != 0 || measure3(c, def, &d3) != 0 ? -1 : 0;
    if (rc == 0 && c->grid) {
        tune_grid_query q = {.dir = c->grid, .m = c->m, .rows = def_rows, .seeds = c->seeds,
                             .nseeds = c->nseeds, .metric = c->metric, .better = c->dir,
                             .kind = c->budget_kind, .budget = c->budget, .clock = c->clock};
        rc = tune_grid_find(&q, &gb, c->err) != 0 || measure3(c, gb.v, &g3) != 0 ? -1 : 0;
    }
    cJSON_Delete(def_rows);
    if (rc != 0)
        return -1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    tune_outcome oc = {.optimiser = alg == NLOPT_LN_BOBYQA   ? "NLopt LN_BOBYQA"
                                    : alg == NLOPT_LN_COBYLA ? "NLopt LN_COBYLA"
                                                             : "NLopt GN_ORIG_DIRECT_L",
                       .why = why, .tuned = &t3, .dflt = &d3, .grid = &g3, .gb = &gb, .evals = evals,
                       .search_renders = renders,
                       .seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec)};
    memcpy(oc.def, def, sizeof oc.def);
    tune_method_json(c, &oc, methods_out);
    return 0;
}

/* tune.budget: {"fetches_per_pixel": N or "default"} or {"frame_ms": X,
 * "clock": NAME}; absent: none. */
static void read_budget(tune_ctx *c, const cJSON *b, const char *file, ao_error *e)
{
    static const char *const keys[] = {"fetches_per_pixel", "frame_ms", "clock", NULL};
    c->budget_kind = BUDGET_NONE;
    if (!b)
        return;
    if (!cJSON_IsObject(b) || !jsonout_check_keys(b, keys, file, "tune.budget", e)) {
        if (!e->code)
            ao_error_add(e, AO_ERR_INPUT, "%s: tune.budget: expected {\"fetches_per_pixel\": N} or "
                         "{\"frame_ms\": X, \"clock\": NAME}", file);
        return;
    }
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(b, "fetches_per_pixel");
    const cJSON *ms = cJSON_GetObjectItemCaseSensitive(b, "frame_ms");
    const cJSON *ck = cJSON_GetObjectItemCaseSensitive(b, "clock");
    if (!f == !ms) {
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.budget: expected one of fetches_per_pixel and frame_ms",
                     file);
        return;
    }
    if (f) {
        c->budget_kind = BUDGET_FETCHES;
        if (cJSON_IsString(f) && strcmp(f->valuestring, "default") == 0)
            c->budget_default = 1;
        else
            jsonout_get_number(f, 1, 1e9, 0, file, "tune.budget.fetches_per_pixel", &c->budget_asked, e);
        if (ck)
            ao_error_add(e, AO_ERR_INPUT, "%s: tune.budget.clock: only with frame_ms", file);
        return;
    }
    c->budget_kind = BUDGET_FRAME;
    if (jsonout_get_number(ms, 1e-6, 1e6, 0, file, "tune.budget.frame_ms", &c->budget_asked, e))
        c->budget_asked *= 1e-3;
    if (!cJSON_IsString(ck) || !ck->valuestring[0] || strlen(ck->valuestring) >= sizeof c->clock)
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.budget.clock: expected the clock the frame time is "
                     "on (a row's timing.clock: \"process-cpu\", \"wall\", \"gpu\")", file);
    else
        snprintf(c->clock, sizeof c->clock, "%s", ck->valuestring);
}

/* The tune block's settings but its methods and params (read per method):
 * seeds, held-out seeds and scenes, the cap, the objective, the optimiser
 * and the budget. Every problem into e; 0, or -1. */
static int read_tune_block(tune_ctx *c, const cJSON *t, const char *file, ao_error *e)
{
    static const uint32_t train[] = {1, 2}, held[] = {3, 4};
    c->nseeds = seeds_of(t, "seeds", train, 2, c->seeds, file, e);
    c->nheld = seeds_of(t, "held_out_seeds", held, 2, c->held, file, e);
    const cJSON *ev = cJSON_GetObjectItemCaseSensitive(t, "evaluations");
    double x = TUNE_DEFAULT_EVALS;
    if (ev)
        jsonout_get_number(ev, 3, TUNE_MAX_EVALS, 1, file, "tune.evaluations", &x, e);
    c->evals_cap = (int)x;
    const cJSON *ob = cJSON_GetObjectItemCaseSensitive(t, "objective");
    snprintf(c->metric, sizeof c->metric, "%s", cJSON_IsString(ob) ? ob->valuestring : "rmse");
    c->dir = metric_direction_of(c->metric);
    if (ob && (!cJSON_IsString(ob) || c->dir == METRIC_NONE))
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.objective: expected a metric with a better "
                     "direction (rmse, mae, ssim, flicker, ...)", file);
    const cJSON *op = cJSON_GetObjectItemCaseSensitive(t, "optimiser");
    c->global = cJSON_IsString(op) && strcmp(op->valuestring, "global") == 0;
    if (op && !c->global && !(cJSON_IsString(op) && strcmp(op->valuestring, "local") == 0))
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.optimiser: expected \"local\" (BOBYQA, COBYLA) "
                     "or \"global\" (DIRECT-L)", file);
    read_budget(c, cJSON_GetObjectItemCaseSensitive(t, "budget"), file, e);
    const cJSON *hs = cJSON_GetObjectItemCaseSensitive(t, "held_out_scenes");
    if (hs && (!cJSON_IsArray(hs) || cJSON_GetArraySize(hs) < 1))
        ao_error_add(e, AO_ERR_INPUT, "%s: tune.held_out_scenes: expected a list of scene entries",
                     file);
    return e->code || c->nseeds < 0 || c->nheld < 0 ? -1 : 0;
}

int tune_run(const char *file, const char *out, const tune_desc *d, ao_error *err)
{
    cJSON *root = jsonout_read(file, FS_MAX_CONFIG, err);
    if (!root)
        return -1;
    ao_error e = {0};
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(root, "tune");
    static const char *const keys[] = {"methods", "params", "seeds", "held_out_seeds", "held_out_scenes",
                                       "evaluations", "objective", "budget", "optimiser", NULL};
    tune_ctx *c = calloc(1, sizeof *c);
    char base[PATH_MAX], absfile[PATH_MAX];
    int rc = c ? 0 : -1;
    if (!c)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    if (rc == 0 && !cJSON_IsObject(t)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: tune: expected the tune block (reports/README.md, \"Tuning\")", file);
        rc = -1;
    }
    if (rc == 0 && !jsonout_check_keys(t, keys, file, "tune", &e))
        rc = -1;
    if (rc == 0 && read_tune_block(c, t, file, &e) != 0)
        rc = -1;
    if (rc == 0 && (!realpath(file, absfile) || snprintf(base, sizeof base, "%s", absfile) < 0)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot resolve", file);
        rc = -1;
    }
    cJSON *sweep_part = NULL, *held_scenes = NULL, *result = NULL;
    char *base_json = NULL;
    if (rc == 0) {
        char *slash = strrchr(base, '/');
        if (slash)
            *slash = '\0';
        sweep_part = cJSON_Duplicate(root, 1);
        cJSON_DeleteItemFromObjectCaseSensitive(sweep_part, "tune");
        absolute_paths(cJSON_GetObjectItemCaseSensitive(sweep_part, "scenes"), base);
        base_json = cJSON_PrintUnformatted(sweep_part);
        const cJSON *hs = cJSON_GetObjectItemCaseSensitive(t, "held_out_scenes");
        if (hs) {
            held_scenes = cJSON_Duplicate(hs, 1);
            absolute_paths(held_scenes, base);
        }
        c->out = out, c->base_json = base_json, c->held_scenes = held_scenes, c->err = err;
        c->jobs = d && d->jobs > 0 ? d->jobs : 1, c->progress = d && d->progress;
        c->grid = d ? d->grid : NULL;
        rc = base_json && fs_mkdirs(out, err) == 0 ? 0 : -1;
    }
    if (rc == 0) {
        result = cJSON_CreateObject();
        cJSON_AddStringToObject(result, "version", SSAOVAL_VERSION);
        cJSON_AddStringToObject(result, "file", absfile);
        cJSON_AddStringToObject(result, "objective", c->metric);
        cJSON *seeds = cJSON_AddArrayToObject(result, "seeds"), *held = cJSON_AddArrayToObject(result, "held_out_seeds");
        for (int k = 0; k < c->nseeds; k++)
            cJSON_AddItemToArray(seeds, cJSON_CreateNumber(c->seeds[k]));
        for (int k = 0; k < c->nheld; k++)
            cJSON_AddItemToArray(held, cJSON_CreateNumber(c->held[k]));
        cJSON *methods_out = cJSON_AddObjectToObject(result, "methods");
        const cJSON *ms = cJSON_GetObjectItemCaseSensitive(t, "methods");
        cJSON *def_methods = NULL;
        if (!ms) {
            def_methods = cJSON_CreateArray();
            cJSON_AddItemToArray(def_methods, cJSON_CreateString("ssao"));
            ms = def_methods;
        }
        int i = 0;
        for (const cJSON *m = cJSON_IsArray(ms) ? ms->child : NULL; rc == 0 && m; m = m->next, i++) {
            if (!cJSON_IsString(m) || ssao_method_from_name(m->valuestring, &c->m) != 0) {
                ao_error_set(err, AO_ERR_INPUT, "%s: tune.methods[%d]: expected a built-in method's name",
                             file, i);
                rc = -1;
                break;
            }
            ao_error pe = {0};
            if (read_params(c, t, file, &pe) != 0) {
                *err = pe;
                rc = -1;
                break;
            }
            rc = tune_method(c, methods_out);
        }
        if (rc == 0 && !cJSON_IsArray(ms)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: tune.methods: expected a list of method names", file);
            rc = -1;
        }
        cJSON_Delete(def_methods);
    }
    if (rc == 0) {
        char path[1400];
        snprintf(path, sizeof path, "%s/tune.json", out);
        rc = jsonout_write(result, path, err);
        if (rc == 0)
            rc = tune_page_write(out, result, err);
    }
    if (rc != 0 && e.code && !err->code)
        *err = e;
    cJSON_Delete(result);
    cJSON_Delete(sweep_part);
    cJSON_Delete(held_scenes);
    free(base_json);
    cJSON_Delete(root);
    free(c);
    return rc;
}
