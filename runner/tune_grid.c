/* tune_grid: the grid's best setting, for tune to measure beside its own
 * (tune_internal.h). */
#include "tune_internal.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"
#include "jsonout.h"
#include "ssao_desc.h"
#include "sweep.h"

#define GRID_MAX_SETTINGS 4096

typedef struct grid_setting {
    double v[SSAO_METHOD_MAX_PARAMS]; /* its method's parameters */
    double sum[SWEEP_MAX_SEEDS];
    int n[SWEEP_MAX_SEEDS];
} grid_setting;

/* The row's method parameters, each within the table's range; 0, or -1. */
static int params_of(const ssao_method_info *mi, const cJSON *set, double *v)
{
    for (int k = 0; k < mi->param_count; k++) {
        const cJSON *x = cJSON_GetObjectItemCaseSensitive(set, mi->param[k].key);
        char why[128];
        if (mi->param[k].type == SSAO_PARAM_RANGE) {
            ssao_range r;
            if (!cJSON_IsString(x) || ssao_range_from_name(x->valuestring, &r) != 0)
                return -1;
            v[k] = (double)r;
        } else if (!cJSON_IsNumber(x) || ssao_param_check(&mi->param[k], x->valuedouble, why,
                                                           (int)sizeof why) != 0) {
            return -1;
        } else {
            v[k] = x->valuedouble;
        }
    }
    return 0;
}

/* 1 when the row's settings hold every fixed setting of the design
 * default's row on the same view (a view's radius is its own). */
static int fixed_match(const ssao_method_info *mi, const cJSON *rows, const char *scene, const cJSON *set)
{
    const cJSON *def = NULL;
    for (const cJSON *r = rows ? rows->child : NULL; r && !def; r = r->next) {
        const cJSON *s = cJSON_GetObjectItemCaseSensitive(r, "scene");
        if (cJSON_IsString(s) && strcmp(s->valuestring, scene) == 0)
            def = cJSON_GetObjectItemCaseSensitive(r, "settings");
    }
    if (!def)
        return 0;
    for (const cJSON *x = def->child; x; x = x->next) {
        if (strcmp(x->string, "seed") == 0 || ssao_method_param((ssao_method)(mi - SSAO_METHODS), x->string) >= 0)
            continue;
        if (!cJSON_Compare(x, cJSON_GetObjectItemCaseSensitive(set, x->string), 1))
            return 0;
    }
    return 1;
}

static int within(const tune_grid_query *q, const cJSON *row)
{
    if (q->kind == BUDGET_FETCHES)
        return jsonout_num(row, "fetches_per_pixel") <= q->budget * (1 + 1e-9);
    if (q->kind == BUDGET_FRAME) {
        const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, "timing");
        const cJSON *ck = cJSON_GetObjectItemCaseSensitive(t, "clock");
        return cJSON_IsString(ck) && strcmp(ck->valuestring, q->clock) == 0 &&
               jsonout_num(t, "frame_seconds") <= q->budget;
    }
    return 1;
}

static int view_count(const cJSON *rows)
{
    int n = 0;
    for (const cJSON *r = rows ? rows->child : NULL; r; r = r->next) {
        const cJSON *s = cJSON_GetObjectItemCaseSensitive(r, "scene");
        int seen = 0;
        for (const cJSON *o = rows->child; o != r && cJSON_IsString(s); o = o->next) {
            const cJSON *t = cJSON_GetObjectItemCaseSensitive(o, "scene");
            seen |= cJSON_IsString(t) && strcmp(t->valuestring, s->valuestring) == 0;
        }
        n += cJSON_IsString(s) && !seen;
    }
    return n;
}

/* Adds the row to its setting's sums (a new setting when none has its
 * method's parameters: the fixed settings were matched view by view);
 * -1 when the table is full. */
static int add_row(grid_setting *g, int *ng, const ssao_method_info *mi, const cJSON *set,
                   int seed_k, double x)
{
    double v[SSAO_METHOD_MAX_PARAMS] = {0};
    if (params_of(mi, set, v) != 0)
        return 0; /* not a setting the tuner could render */
    int i = 0;
    while (i < *ng && memcmp(g[i].v, v, sizeof v) != 0)
        i++;
    if (i == *ng) {
        if (*ng == GRID_MAX_SETTINGS)
            return -1;
        memset(&g[i], 0, sizeof g[i]);
        memcpy(g[i].v, v, sizeof v);
        (*ng)++;
    }
    g[i].sum[seed_k] += x, g[i].n[seed_k]++;
    return 0;
}

int tune_grid_find(const tune_grid_query *q, tune_grid_best *out, ao_error *err)
{
    memset(out, 0, sizeof *out);
    const ssao_method_info *mi = &SSAO_METHODS[q->m];
    char res[1400];
    snprintf(res, sizeof res, "%s/results.json", q->dir);
    sweep_plan *p = sweep_load_plan(q->dir, err);
    cJSON *r = p ? jsonout_read(res, FS_MAX_JSON, err) : NULL;
    int missing = 0;
    if (r && sweep_check_results(p, r, res, &missing, NULL, 0, err) != 0) {
        cJSON_Delete(r);
        r = NULL;
    }
    sweep_plan_destroy(p);
    if (!r)
        return -1;
    grid_setting *g = calloc(GRID_MAX_SETTINGS, sizeof *g);
    int ng = 0, rc = g ? 0 : -1;
    const cJSON *rows = cJSON_GetObjectItemCaseSensitive(r, "rows");
    for (const cJSON *row = rows ? rows->child : NULL; rc == 0 && row; row = row->next) {
        const cJSON *set = cJSON_GetObjectItemCaseSensitive(row, "settings");
        const cJSON *meth = cJSON_GetObjectItemCaseSensitive(set, "method");
        const cJSON *sc = cJSON_GetObjectItemCaseSensitive(row, "scene");
        if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, "converged")) || !cJSON_IsString(meth) ||
            strcmp(meth->valuestring, mi->name) != 0 || !cJSON_IsString(sc))
            continue;
        out->renders++;
        if (!fixed_match(mi, q->rows, sc->valuestring, set) || !within(q, row))
            continue;
        double seed = jsonout_num(set, "seed");
        double x = jsonout_num(cJSON_GetObjectItemCaseSensitive(row, "metrics"), q->metric);
        for (int k = 0; k < q->nseeds; k++)
            if (seed == q->seeds[k] && isfinite(x) &&
                add_row(g, &ng, mi, set, k, q->better == METRIC_ZERO ? fabs(x) : x) != 0) {
                ao_error_set(err, AO_ERR_INPUT, "%s: more than %d settings of %s", res,
                             GRID_MAX_SETTINGS, mi->name);
                rc = -1;
            }
    }
    /* A setting is compared only where it was measured on every training
     * view at every training seed: a mean over fewer is not the same mean. */
    int views = view_count(q->rows), best = -1;
    double best_f = HUGE_VAL;
    for (int i = 0; rc == 0 && i < ng; i++) {
        double s = 0;
        int whole = 1;
        for (int k = 0; k < q->nseeds; k++) {
            whole &= g[i].n[k] == views;
            s += g[i].n[k] ? g[i].sum[k] / g[i].n[k] : 0;
        }
        if (!whole)
            continue;
        out->settings++;
        double mean = s / q->nseeds, f = q->better == METRIC_HIGHER ? -mean : mean;
        if (f < best_f)
            best_f = f, best = i, out->value = mean;
    }
    if (rc == 0 && best < 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: no setting of %s measured on every training view at "
                     "every training seed, at the fixed settings and within the budget", res, mi->name);
        rc = -1;
    }
    if (rc == 0)
        memcpy(out->v, g[best].v, sizeof out->v);
    free(g);
    cJSON_Delete(r);
    return rc;
}
