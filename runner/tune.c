/* tune: NLopt proposes, a one-setting sweep evaluates (tune.h). */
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

#define TUNE_MAX_PARAMS SSAO_METHOD_MAX_PARAMS
#define TUNE_DEFAULT_EVALS 30
#define TUNE_MAX_EVALS 500
#define TUNE_MAX_TRACE TUNE_MAX_EVALS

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
    const cJSON *held_scenes;    /* NULL: none */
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

/* The sweep of one setting: the file's scenes (or the held-out ones), its
 * seeds, the method with every parameter at one value. */
static char *setting_sweep(const tune_ctx *c, const double *v, const uint32_t *seeds, int nseeds,
                           int held)
{
    cJSON *root = cJSON_Parse(c->base_json);
    if (!root)
        return NULL;
    if (held) {
        cJSON_DeleteItemFromObjectCaseSensitive(root, "scenes");
        cJSON_AddItemToObject(root, "scenes", cJSON_Duplicate(c->held_scenes, 1));
    }
    cJSON_DeleteItemFromObjectCaseSensitive(root, "ssao");
    cJSON *ss = cJSON_AddObjectToObject(root, "ssao");
    const ssao_method_info *mi = &SSAO_METHODS[c->m];
    /* Every scene sweeps the method's settings, whatever its extras call
     * meaningful (a scene's params would hold the others at the design's). */
    const cJSON *scenes = cJSON_GetObjectItemCaseSensitive(root, "scenes");
    for (cJSON *sc = cJSON_IsArray(scenes) ? scenes->child : NULL; sc; sc = sc->next) {
        cJSON_DeleteItemFromObjectCaseSensitive(sc, "params");
        cJSON *pa = cJSON_AddArrayToObject(sc, "params");
        for (int k = 0; k < mi->param_count; k++)
            cJSON_AddItemToArray(pa, cJSON_CreateString(mi->param[k].key));
    }
    cJSON *meth = cJSON_AddArrayToObject(ss, "method");
    cJSON_AddItemToArray(meth, cJSON_CreateString(mi->name));
    cJSON *block = c->m == SSAO_METHOD_SSAO ? ss : cJSON_AddObjectToObject(ss, mi->name);
    for (int k = 0; k < mi->param_count; k++) {
        cJSON *a = cJSON_AddArrayToObject(block, mi->param[k].key);
        if (mi->param[k].type == SSAO_PARAM_RANGE) {
            static const char *const modes[] = {"smooth", "hard", "off"};
            int r = (int)v[k];
            cJSON_AddItemToArray(a, cJSON_CreateString(modes[r >= 0 && r < 3 ? r : 0]));
        } else {
            cJSON_AddItemToArray(a, cJSON_CreateNumber(v[k]));
        }
    }
    /* Every setting crossed (one value each: the one setting), not varied
     * one at a time from the design's defaults. */
    cJSON *grid = cJSON_AddArrayToObject(block, "grid");
    for (int k = 0; k < mi->param_count; k++)
        cJSON_AddItemToArray(grid, cJSON_CreateString(mi->param[k].key));
    cJSON *sd = cJSON_AddArrayToObject(ss, "seed");
    for (int k = 0; k < nseeds; k++)
        cJSON_AddItemToArray(sd, cJSON_CreateNumber(seeds[k]));
    cJSON_AddNumberToObject(ss, "repeat", 1);
    char *text = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    return text;
}

/* The plan of one setting's sweep file: its points of the setting alone
 * (the design default's left out), with the converged twins only where
 * the error split is wanted (its estimator term is the twin's); NULL with
 * c->err set. */
static sweep_plan *setting_plan(tune_ctx *c, const char *path, const double *v, int twins)
{
    sweep_plan *p = sweep_load(path, c->err);
    if (!p)
        return NULL;
    int w = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        int same = !q->converged && q->renderer == 0 && q->method == c->m;
        for (int k = 0; same && k < SSAO_METHODS[c->m].param_count; k++)
            same = fabs(q->params[k] - v[k]) <= 1e-6 * fmax(1e-12, fabs(v[k])); /* a float default */
        if (same || (twins && q->converged))
            p->points[w++] = *q;
    }
    p->point_count = w;
    if (w == 0) {
        ao_error_set(c->err, AO_ERR_INTERNAL, "%s: the setting planned no point", path);
        sweep_plan_destroy(p);
        return NULL;
    }
    return p;
}

/* An evaluation done before: its results, when its folder holds this
 * plan (as --resume joins) and every row is one of its points, checked as
 * report and gate check them, none missing; else NULL (rendered again). */
static cJSON *done_results(const sweep_plan *p, const char *dir, const char *res)
{
    ao_error e = {0};
    char what[800];
    int missing = 1;
    sweep_plan *old = sweep_load_plan(dir, &e);
    cJSON *r = old && sweep_plan_joinable(p, old, SWEEP_JOIN_SAME, what, sizeof what) == 0
                   ? jsonout_read(res, FS_MAX_JSON, &e) : NULL;
    if (r && (sweep_check_results(old, r, res, &missing, NULL, 0, &e) != 0 || missing != 0)) {
        cJSON_Delete(r);
        r = NULL;
    }
    sweep_plan_destroy(old);
    return r;
}

/* Evaluates the setting v: its sweep, in OUT/evals/METHOD-HASH (its
 * content's hash: a rerun finds it done), the design default's and the
 * converged twins' points left out unless twins (the split's). With
 * rows_out, its results' rows are handed over (the caller's to delete). */
static int evaluate(tune_ctx *c, const double *v, const uint32_t *seeds, int nseeds, int held,
                    int twins, measured *out, cJSON **rows_out)
{
    memset(out, 0, sizeof *out);
    char *text = setting_sweep(c, v, seeds, nseeds, held);
    if (!text) {
        ao_error_set(c->err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    char key[64], dir[1400], path[1500];
    uint64_t h = scene_hash_bytes(SCENE_HASH_SEED, text, strlen(text));
    h = scene_hash_bytes(h, SSAOVAL_VERSION, strlen(SSAOVAL_VERSION));
    if (twins) /* another plan of the same file: another folder */
        h = scene_hash_bytes(h, "twins", 5);
    snprintf(key, sizeof key, "%s-%016llx", SSAO_METHODS[c->m].name, (unsigned long long)h);
    snprintf(dir, sizeof dir, "%s/evals/%s", c->out, key);
    snprintf(path, sizeof path, "%s/sweep.json", dir);
    /* Written every time: the folder's name is the hash of this text, and a
     * sweep.json left there (edited, planted) is not what it names. */
    int rc = fs_mkdirs_real(c->out, dir, c->err);
    if (rc == 0)
        rc = fs_write_atomic(path, text, strlen(text), c->err);
    free(text);
    sweep_plan *p = rc == 0 ? setting_plan(c, path, v, twins) : NULL;
    if (!p)
        return -1;
    char res[1500];
    snprintf(res, sizeof res, "%s/results.json", dir);
    cJSON *r = fs_exists(res) ? done_results(p, dir, res) : NULL;
    if (!r) { /* not done before (or not this setting's): its sweep */
        sweep_run_desc rd = {.jobs = c->jobs};
        char cache[1400];
        snprintf(cache, sizeof cache, "%s/cache", c->out);
        rd.cache = cache;
        sweep_run_stats st = {0};
        rc = sweep_run(p, dir, &rd, &st, c->err);
        c->renders += st.points_run;
        r = rc == 0 ? jsonout_read(res, FS_MAX_JSON, c->err) : NULL;
        if (rc == 0 && !r)
            rc = -1;
    }
    int first = 0;
    while (first < p->point_count - 1 && p->points[first].converged)
        first++;
    if (rc == 0) { /* the first point's image, for the page */
        char img[1500];
        sweep_point_path(dir, p, &p->points[first], ".ao.png", img, sizeof img);
        if (fs_exists(img))
            snprintf(out->image, sizeof out->image, "evals/%s/%s", key, img + strlen(dir) + 1);
    }
    sweep_plan_destroy(p);
    if (rc != 0)
        return -1;
    /* Per seed, the mean over views; then over seeds. */
    double sum[SWEEP_MAX_SEEDS] = {0}, split[4] = {0};
    int views[SWEEP_MAX_SEEDS] = {0}, rows_n = 0, split_n = 0;
    static const char *const split_keys[4] = {"screen_bias", "estimator_bias", "screen_rmse",
                                              "estimator_rmse"};
    const cJSON *rows = cJSON_GetObjectItemCaseSensitive(r, "rows");
    for (const cJSON *row = rows ? rows->child : NULL; row; row = row->next) {
        if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, "converged")))
            continue; /* a twin: its split's, not the setting's */
        double seed = jsonout_num(cJSON_GetObjectItemCaseSensitive(row, "settings"), "seed");
        double x = jsonout_num(cJSON_GetObjectItemCaseSensitive(row, "metrics"), c->metric);
        for (int k = 0; k < nseeds; k++)
            if (seed == seeds[k] && isfinite(x))
                sum[k] += c->dir == METRIC_ZERO ? fabs(x) : x, views[k]++;
        if (!(out->fetches > 0))
            out->fetches = jsonout_num(row, "fetches_per_pixel");
        const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, "timing");
        const cJSON *ck = cJSON_GetObjectItemCaseSensitive(t, "clock");
        double fs = jsonout_num(t, "frame_seconds");
        if (isfinite(fs)) {
            out->frame += fs, rows_n++;
            if (cJSON_IsString(ck))
                snprintf(out->clock, sizeof out->clock, "%s", ck->valuestring);
        }
        const cJSON *es = cJSON_GetObjectItemCaseSensitive(row, "error_split");
        double y[4];
        int all = es != NULL;
        for (int k = 0; k < 4 && all; k++)
            all = isfinite(y[k] = jsonout_num(es, split_keys[k]));
        for (int k = 0; k < 4 && all; k++)
            split[k] += y[k];
        split_n += all;
    }
    out->frame = rows_n ? out->frame / rows_n : NAN;
    out->screen_bias = split_n ? split[0] / split_n : NAN;
    out->estimator_bias = split_n ? split[1] / split_n : NAN;
    out->screen_rmse = split_n ? split[2] / split_n : NAN;
    out->estimator_rmse = split_n ? split[3] / split_n : NAN;
    if (rows_out)
        *rows_out = cJSON_DetachItemFromObjectCaseSensitive(r, "rows");
    cJSON_Delete(r);
    double s = 0, s2 = 0;
    for (int k = 0; k < nseeds; k++) {
        if (views[k] == 0) {
            ao_error_set(c->err, AO_ERR_INPUT, "%s: no %s measured for seed %u", dir, c->metric, seeds[k]);
            if (rows_out) {
                cJSON_Delete(*rows_out);
                *rows_out = NULL;
            }
            return -1;
        }
        out->per_seed[k] = sum[k] / views[k];
        s += out->per_seed[k], s2 += out->per_seed[k] * out->per_seed[k];
    }
    out->seeds = nseeds;
    out->mean = s / nseeds;
    out->stderr = nseeds > 1 ? sqrt(fmax(0, (s2 - s * out->mean) / (nseeds - 1)) / nseeds) : NAN;
    return 0;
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
    if (evaluate(c, v, c->seeds, c->nseeds, 0, 0, &c->last, NULL) != 0) {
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

static cJSON *measured_json(const measured *m)
{
    cJSON *o = cJSON_CreateObject();
    jsonout_number(o, "mean", m->mean);
    jsonout_number(o, "stderr", m->stderr);
    cJSON_AddNumberToObject(o, "seeds", m->seeds);
    return o;
}

static cJSON *split_json(const measured *m)
{
    cJSON *o = cJSON_CreateObject();
    jsonout_number(o, "screen_bias", m->screen_bias);
    jsonout_number(o, "estimator_bias", m->estimator_bias);
    jsonout_number(o, "screen_rmse", m->screen_rmse);
    jsonout_number(o, "estimator_rmse", m->estimator_rmse);
    jsonout_number(o, "fetches_per_pixel", m->fetches);
    jsonout_number(o, "frame_ms", 1e3 * m->frame);
    cJSON_AddStringToObject(o, "clock", m->clock);
    return o;
}

/* What the tuned setting trades, from the two splits: whether its
 * estimator's bias moved against screen space's (it buys back what screen
 * space misses: a setting that fits this scene's holes, not a better
 * estimate) or its estimator term shrank. */
static void trade_of(const measured *t, const measured *d, char *out, size_t size)
{
    double s = t->screen_bias, et = t->estimator_bias, ed = d->estimator_bias;
    if (!isfinite(s) || !isfinite(et) || !isfinite(ed))
        snprintf(out, size, "no error split measured (the reference has no screen-space truth)");
    else if (s * et < 0 && fabs(et) > fabs(ed) + 0.005)
        snprintf(out, size, "it buys back what screen space misses rather than estimating better: its "
                 "estimator's bias %+.3f (the default's %+.3f) offsets screen space's %+.3f", et, ed, s);
    else
        snprintf(out, size, "its estimator term's rmse %.3f against the default's %.3f (bias %+.3f "
                 "against %+.3f); screen space's bias %+.3f is common to both", t->estimator_rmse,
                 d->estimator_rmse, et, ed, s);
}

/* tuned - default over the same seeds: its mean and standard error. */
static cJSON *paired_json(const measured *t, const measured *d)
{
    double s = 0, s2 = 0;
    int n = t->seeds;
    for (int k = 0; k < n; k++) {
        double x = t->per_seed[k] - d->per_seed[k];
        s += x, s2 += x * x;
    }
    cJSON *o = cJSON_CreateObject();
    jsonout_number(o, "mean", s / n);
    jsonout_number(o, "stderr", n > 1 ? sqrt(fmax(0, (s2 - s * s / n) / (n - 1)) / n) : NAN);
    return o;
}

/* The setting as render flags and as a sweep block to sweep around. */
static void setting_outputs(const tune_ctx *c, const double *v, cJSON *o)
{
    const ssao_method_info *mi = &SSAO_METHODS[c->m];
    char flags[512];
    int n = snprintf(flags, sizeof flags, "--method %s", mi->name);
    cJSON *set = cJSON_AddObjectToObject(o, "settings");
    cJSON *block = cJSON_CreateObject();
    for (int k = 0; k < mi->param_count && n < (int)sizeof flags; k++) {
        char flag[48];
        ssao_param_flag(mi->param[k].key, flag, (int)sizeof flag);
        if (mi->param[k].type == SSAO_PARAM_RANGE) {
            static const char *const modes[] = {"smooth", "hard", "off"};
            const char *mode = modes[(int)v[k] >= 0 && (int)v[k] < 3 ? (int)v[k] : 0];
            n += snprintf(flags + n, sizeof flags - (size_t)n, " %s %s", flag, mode);
            cJSON_AddStringToObject(set, mi->param[k].key, mode);
            cJSON *a = cJSON_AddArrayToObject(block, mi->param[k].key);
            cJSON_AddItemToArray(a, cJSON_CreateString(mode));
            continue;
        }
        n += snprintf(flags + n, sizeof flags - (size_t)n, " %s %.9g", flag, v[k]);
        cJSON_AddNumberToObject(set, mi->param[k].key, v[k]);
        cJSON *a = cJSON_AddArrayToObject(block, mi->param[k].key);
        cJSON_AddItemToArray(a, cJSON_CreateNumber(v[k]));
    }
    cJSON_AddStringToObject(o, "render_flags", flags);
    cJSON *sb = cJSON_AddObjectToObject(o, "sweep_block");
    cJSON *meth = cJSON_AddArrayToObject(sb, "method");
    cJSON_AddItemToArray(meth, cJSON_CreateString(mi->name));
    if (c->m == SSAO_METHOD_SSAO) {
        for (cJSON *x = block->child; x; x = x->next)
            cJSON_AddItemToObject(sb, x->string, cJSON_Duplicate(x, 1));
        cJSON_Delete(block);
    } else {
        cJSON_AddItemToObject(sb, mi->name, block);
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

/* A setting measured on the training seeds, the held-out seeds and the
 * held-out scenes. */
typedef struct measured3 {
    measured train, held, scenes;
} measured3;

static int measure3(tune_ctx *c, const double *v, measured3 *m)
{
    memset(m, 0, sizeof *m);
    return evaluate(c, v, c->seeds, c->nseeds, 0, 1, &m->train, NULL) != 0 ||
                   evaluate(c, v, c->held, c->nheld, 0, 0, &m->held, NULL) != 0 ||
                   (c->held_scenes && evaluate(c, v, c->held, c->nheld, 1, 0, &m->scenes, NULL) != 0)
               ? -1 : 0;
}

/* training, held_out_seeds and held_out_scenes: each setting's, and the
 * paired differences with the default's. */
static void measured3_json(const tune_ctx *c, cJSON *o, const char *name, const measured3 *m,
                           const measured3 *d)
{
    static const char *const blocks[] = {"training", "held_out_seeds", "held_out_scenes"};
    for (int b = 0; b < 3; b++) {
        if (b == 2 && !c->held_scenes)
            continue;
        const measured *x = b == 0 ? &m->train : b == 1 ? &m->held : &m->scenes;
        const measured *y = b == 0 ? &d->train : b == 1 ? &d->held : &d->scenes;
        cJSON *blk = cJSON_GetObjectItemCaseSensitive(o, blocks[b]);
        if (!blk)
            blk = cJSON_AddObjectToObject(o, blocks[b]);
        cJSON_AddItemToObject(blk, name, measured_json(x));
        if (m != d && b > 0) {
            char key[64];
            snprintf(key, sizeof key, "%s_minus_default", name);
            cJSON_AddItemToObject(blk, key, paired_json(x, y));
        }
    }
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
    if (evaluate(c, def, c->seeds, c->nseeds, 0, 0, &d3.train, &def_rows) != 0)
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
    cJSON *o_m = cJSON_AddObjectToObject(methods_out, mi->name);
    cJSON_AddStringToObject(o_m, "optimiser", alg == NLOPT_LN_BOBYQA   ? "NLopt LN_BOBYQA"
                                              : alg == NLOPT_LN_COBYLA ? "NLopt LN_COBYLA"
                                                                       : "NLopt GN_ORIG_DIRECT_L");
    cJSON_AddStringToObject(o_m, "optimiser_why", why);
    setting_outputs(c, c->best_v, o_m);
    cJSON *dflt = cJSON_AddObjectToObject(o_m, "default");
    setting_outputs(c, def, dflt);
    cJSON *searched = cJSON_AddArrayToObject(o_m, "searched");
    for (int i = 0; i < c->ntp; i++) {
        const tuned_param *t = &c->tp[i];
        double v = c->best_v[t->k];
        cJSON *s = cJSON_CreateObject();
        cJSON_AddStringToObject(s, "key", mi->param[t->k].key);
        cJSON_AddNumberToObject(s, "low", t->lo);
        cJSON_AddNumberToObject(s, "high", t->hi);
        cJSON_AddStringToObject(s, "scale", t->log ? "log" : "linear");
        cJSON_AddBoolToObject(s, "integer", t->integer);
        /* A setting at its range's end buys back what the estimate misses
         * (a bias of 0, a falloff at its floor) more often than it
         * estimates better: "trades" says which. */
        if (v <= t->lo || v >= t->hi)
            cJSON_AddStringToObject(s, "note", v <= t->lo ? "at the low end of its range"
                                                          : "at the high end of its range");
        cJSON_AddItemToArray(searched, s);
    }
    cJSON_AddStringToObject(o_m, "objective", c->metric);
    cJSON *bud = cJSON_AddObjectToObject(o_m, "budget");
    static const char *const kinds[] = {"none", "fetches_per_pixel", "frame_ms"};
    cJSON_AddStringToObject(bud, "kind", kinds[c->budget_kind]);
    if (c->budget_kind != BUDGET_NONE)
        jsonout_number(bud, "value", c->budget_kind == BUDGET_FRAME ? 1e3 * c->budget : c->budget);
    if (c->budget_kind == BUDGET_FRAME)
        cJSON_AddStringToObject(bud, "clock", c->clock);
    if (c->budget_default)
        cJSON_AddStringToObject(bud, "of", "the design default's");
    jsonout_number(o_m, "fetches_per_pixel", t3.train.fetches);
    jsonout_number(o_m, "default_fetches_per_pixel", d3.train.fetches);
    measured3_json(c, o_m, "tuned", &t3, &d3);
    measured3_json(c, o_m, "default", &d3, &d3);
    cJSON *sp = cJSON_AddObjectToObject(o_m, "split");
    cJSON_AddItemToObject(sp, "tuned", split_json(&t3.train));
    cJSON_AddItemToObject(sp, "default", split_json(&d3.train));
    char trade[400];
    trade_of(&t3.train, &d3.train, trade, sizeof trade);
    cJSON_AddStringToObject(o_m, "trades", trade);
    cJSON *img = cJSON_AddObjectToObject(o_m, "images");
    cJSON_AddStringToObject(img, "tuned", t3.train.image);
    cJSON_AddStringToObject(img, "default", d3.train.image);
    if (c->grid) {
        measured3_json(c, o_m, "grid", &g3, &d3);
        cJSON *gj = cJSON_AddObjectToObject(o_m, "grid");
        setting_outputs(c, gb.v, gj);
        cJSON_AddStringToObject(gj, "folder", c->grid);
        jsonout_number(gj, "grid_mean", gb.value);
        cJSON_AddNumberToObject(gj, "settings_compared", gb.settings);
        cJSON_AddNumberToObject(gj, "renders", gb.renders);
        jsonout_number(gj, "search_share", gb.renders ? (double)renders / gb.renders : NAN);
        cJSON_AddItemToObject(sp, "grid", split_json(&g3.train));
        cJSON *ho = cJSON_GetObjectItemCaseSensitive(o_m, "held_out_seeds");
        cJSON_AddItemToObject(ho, "tuned_minus_grid", paired_json(&t3.held, &g3.held));
        cJSON *hs = cJSON_GetObjectItemCaseSensitive(o_m, "held_out_scenes");
        if (hs)
            cJSON_AddItemToObject(hs, "tuned_minus_grid", paired_json(&t3.scenes, &g3.scenes));
    }
    cJSON_AddNumberToObject(o_m, "evaluations", evals);
    cJSON_AddNumberToObject(o_m, "over_budget_skipped", c->skipped);
    cJSON_AddNumberToObject(o_m, "renders", c->renders);
    cJSON_AddNumberToObject(o_m, "search_renders", renders);
    cJSON_AddNumberToObject(o_m, "seconds", (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    cJSON *trace = cJSON_AddArrayToObject(o_m, "trace");
    for (int i = 0; i < evals && i < TUNE_MAX_TRACE; i++)
        jsonout_add_number(trace, c->trace[i]);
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
    if (rc == 0) {
        static const uint32_t train[] = {1, 2}, held[] = {3, 4};
        c->nseeds = seeds_of(t, "seeds", train, 2, c->seeds, file, &e);
        c->nheld = seeds_of(t, "held_out_seeds", held, 2, c->held, file, &e);
        const cJSON *ev = cJSON_GetObjectItemCaseSensitive(t, "evaluations");
        double x = TUNE_DEFAULT_EVALS;
        if (ev)
            jsonout_get_number(ev, 3, TUNE_MAX_EVALS, 1, file, "tune.evaluations", &x, &e);
        c->evals_cap = (int)x;
        const cJSON *ob = cJSON_GetObjectItemCaseSensitive(t, "objective");
        snprintf(c->metric, sizeof c->metric, "%s", cJSON_IsString(ob) ? ob->valuestring : "rmse");
        c->dir = metric_direction_of(c->metric);
        if (ob && (!cJSON_IsString(ob) || c->dir == METRIC_NONE))
            ao_error_add(&e, AO_ERR_INPUT, "%s: tune.objective: expected a metric with a better "
                         "direction (rmse, mae, ssim, flicker, ...)", file);
        const cJSON *op = cJSON_GetObjectItemCaseSensitive(t, "optimiser");
        c->global = cJSON_IsString(op) && strcmp(op->valuestring, "global") == 0;
        if (op && !c->global && !(cJSON_IsString(op) && strcmp(op->valuestring, "local") == 0))
            ao_error_add(&e, AO_ERR_INPUT, "%s: tune.optimiser: expected \"local\" (BOBYQA, COBYLA) "
                         "or \"global\" (DIRECT-L)", file);
        read_budget(c, cJSON_GetObjectItemCaseSensitive(t, "budget"), file, &e);
        const cJSON *hs = cJSON_GetObjectItemCaseSensitive(t, "held_out_scenes");
        if (hs && (!cJSON_IsArray(hs) || cJSON_GetArraySize(hs) < 1))
            ao_error_add(&e, AO_ERR_INPUT, "%s: tune.held_out_scenes: expected a list of scene entries",
                         file);
        if (e.code || c->nseeds < 0 || c->nheld < 0)
            rc = -1;
    }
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
