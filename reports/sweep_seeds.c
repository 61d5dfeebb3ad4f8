/* sweep_seeds: each setting's numbers over its seeds, in every row of
 * results.json ("seeds"): how many seeds, each metric's mean, spread and
 * the mean's standard error, and whether that spread was measured, is the
 * method's typical one (a one-seed sweep) or is 0 (the seed draws nothing
 * of the image). Reports, gates and scripts read the setting from any of
 * its rows. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "result_keys.h"
#include "sweep.h"

const char *const SWEEP_SEED_SPREADS[] = {
    [SWEEP_SPREAD_MEASURED] = "measured", [SWEEP_SPREAD_TYPICAL] = "typical",
    [SWEEP_SPREAD_NONE] = "none"};

sweep_seed_spread sweep_setting_spread(const sweep_plan *p, const sweep_point *q, int n,
                                       double *typical, const char **why)
{
    if (!sweep_point_seeded(p, q, typical, why))
        return SWEEP_SPREAD_NONE;
    return n > 1 ? SWEEP_SPREAD_MEASURED : SWEEP_SPREAD_TYPICAL;
}

/* One metric over the rows of a setting: adds KEY to mean, sd and stderr. */
static void one_metric(const char *key, cJSON *const *rows, int n, sweep_seed_spread kind,
                       double typical, cJSON *mean, cJSON *sd, cJSON *se)
{
    double s = 0, s2 = 0;
    int c = 0;
    for (int k = 0; k < n; k++) {
        const cJSON *m = cJSON_GetObjectItemCaseSensitive(rows[k], ROW_METRICS);
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(m, key);
        if (cJSON_IsNumber(v) && isfinite(v->valuedouble))
            s += v->valuedouble, s2 += v->valuedouble * v->valuedouble, c++;
    }
    if (c == 0)
        return;
    double mu = s / c, spread = 0;
    if (kind == SWEEP_SPREAD_MEASURED && c > 1)
        spread = sqrt(fmax(0.0, (s2 - s * mu) / (c - 1)));
    else if (kind == SWEEP_SPREAD_TYPICAL)
        spread = typical * fabs(mu);
    cJSON_AddNumberToObject(mean, key, mu);
    cJSON_AddNumberToObject(sd, key, spread);
    cJSON_AddNumberToObject(se, key, spread / sqrt(c));
}

/* The "seeds" of one setting: q its first seed's point, rows[0..n) its
 * rows (the first seed's first). */
static cJSON *setting_json(const sweep_plan *p, const sweep_point *q, cJSON *const *rows, int n,
                           const sweep_race_out *race)
{
    double typical;
    const char *why;
    sweep_seed_spread kind = sweep_setting_spread(p, q, n, &typical, &why);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "of", q->id);
    cJSON_AddNumberToObject(o, "count", n);
    cJSON_AddStringToObject(o, "spread", SWEEP_SEED_SPREADS[kind]);
    cJSON_AddStringToObject(o, "why", kind == SWEEP_SPREAD_TYPICAL
                                          ? "one seed: the spread is the method's typical one, "
                                            "not measured (ssao.seed lists seeds to measure it)"
                                          : why);
    cJSON_AddNumberToObject(o, "typical", typical);
    if (race) { /* a raced sweep: how many seeds the race gave it, and why no more */
        char why[400];
        sweep_race_why(p, race, why, sizeof why);
        cJSON *r = cJSON_AddObjectToObject(o, "race");
        cJSON_AddStringToObject(r, "status", SWEEP_RACE_STATUS[race->status]);
        cJSON_AddStringToObject(r, "why", why);
        if (race->by >= 0)
            cJSON_AddStringToObject(r, "by", p->points[race->by].id);
    }
    cJSON *mean = cJSON_AddObjectToObject(o, "mean"), *sd = cJSON_AddObjectToObject(o, "sd");
    cJSON *se = cJSON_AddObjectToObject(o, "stderr");
    const cJSON *m0 = cJSON_GetObjectItemCaseSensitive(rows[0], ROW_METRICS);
    for (const cJSON *v = m0 ? m0->child : NULL; v; v = v->next)
        if (cJSON_IsNumber(v))
            one_metric(v->string, rows, n, kind, typical, mean, sd, se);
    return o;
}

int sweep_seed_rows(const sweep_plan *p, const int *point_of, cJSON *const *rows, int n,
                    const sweep_race_out *race)
{
    cJSON **group = malloc((size_t)(n > 0 ? n : 1) * sizeof *group);
    if (!group)
        return -1;
    /* Rows come a view at a time: a setting's seeds are in its view's run. */
    for (int i = 0, from = 0; i < n; i++) {
        const sweep_point *q = &p->points[point_of[i]];
        if (i > 0 && p->points[point_of[i - 1]].scene != q->scene)
            from = i;
        if (!q->first_seed)
            continue;
        int g = 0;
        group[g++] = rows[i];
        for (int k = from; k < n && p->points[point_of[k]].scene == q->scene; k++) {
            const sweep_point *o = &p->points[point_of[k]];
            if (k != i && !o->first_seed && sweep_same_settings(o, q, 0))
                group[g++] = rows[k];
        }
        cJSON *s = setting_json(p, q, group, g, race ? &race[point_of[i]] : NULL);
        for (int k = 0; k < g; k++)
            cJSON_AddItemToObject(group[k], ROW_SEEDS, k + 1 < g ? cJSON_Duplicate(s, 1) : s);
    }
    free(group);
    return 0;
}

int sweep_seed_rows_check(const sweep_plan *p, const int *point_of, const cJSON *const *rows,
                          int n, const sweep_race_out *race, const char *file, ao_error *err)
{
    cJSON **copy = calloc((size_t)(n > 0 ? n : 1), sizeof *copy);
    int rc = copy ? 0 : -1;
    for (int i = 0; rc == 0 && i < n; i++)
        if (!(copy[i] = cJSON_Duplicate(rows[i], 1)))
            rc = -1;
        else
            cJSON_DeleteItemFromObjectCaseSensitive(copy[i], ROW_SEEDS);
    if (rc == 0)
        rc = sweep_seed_rows(p, point_of, copy, n, race);
    if (rc != 0)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    /* A row's "seeds" is what its setting's rows say: an edited spread
     * would widen a gate, and a deleted one would send a regression check
     * to its first seed's far wider allowance. */
    for (int i = 0; rc == 0 && i < n; i++) {
        const cJSON *have = cJSON_GetObjectItemCaseSensitive(rows[i], ROW_SEEDS);
        const cJSON *want = cJSON_GetObjectItemCaseSensitive(copy[i], ROW_SEEDS);
        if (!have && want) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d] (%s): no \"seeds\" block: the rows are "
                         "incomplete (collect them again with this ssaoval)", file, i,
                         p->points[point_of[i]].id);
            rc = -1;
        } else if (have && !cJSON_Compare(have, want, 1)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].seeds (%s): not its setting's numbers "
                         "over its seeds' rows (edited?)", file, i, p->points[point_of[i]].id);
            rc = -1;
        }
    }
    for (int i = 0; copy && i < n; i++)
        cJSON_Delete(copy[i]);
    free(copy);
    return rc;
}
