/* gate_file: a gate file read and checked: its gates, their selections and
 * limits (reports/README.md, "The gate file"). */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "escape.h"
#include "result_keys.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "metric.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "gate_internal.h"

/* The gate file's key of each kind. */
const char *const GATE_LIMIT_KINDS[] = {[GATE_MAX] = "max", [GATE_MIN] = "min",
                                          [GATE_REGRESSION] = "regression",
                                          [GATE_STABLE] = "stable"};

int gate_is_absolute(gate_kind k)
{
    return k == GATE_MAX || k == GATE_MIN;
}

/* What a gate may select on: a row's settings (every method's, by its
 * table), the point's flags and a renderer's parameters. */
static const char *const SELECT_FIXED[] = {"id", "is_default", "converged", "method",
                                           "radius_scale", "noise", "blur", "seed", "renderer",
                                           "params", "accumulate", "noise_per_frame"};
static const char *const *select_keys(void)
{
    static const char *keys[16 + SSAO_SETTING_KEYS_MAX + 1];
    if (!keys[0]) {
        int n = 0;
        for (size_t i = 0; i < sizeof SELECT_FIXED / sizeof *SELECT_FIXED; i++)
            keys[n++] = SELECT_FIXED[i];
        n += ssao_method_setting_keys(keys + n);
        keys[n] = NULL;
    }
    return keys;
}

static void read_limits(const cJSON *obj, gate_kind kind, const char *file, const char *where,
                        gate *g, ao_error *e)
{
    if (!obj)
        return;
    if (!cJSON_IsObject(obj)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected an object of metric limits", file, where);
        return;
    }
    for (const cJSON *c = obj->child; c; c = c->next) {
        char w[160];
        snprintf(w, sizeof w, "%s.%s", where, c->string);
        if (!gate_known_metric(c->string)) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: unknown metric", file, w);
            continue;
        }
        limit l = {.kind = kind};
        snprintf(l.metric, sizeof l.metric, "%s", c->string);
        if (kind == GATE_REGRESSION && gate_metric_direction(c->string) == METRIC_NONE) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: a count, better neither way: no regression "
                         "of it exists (limit it with max, min or stable)", file, w);
            continue;
        }
        if (gate_is_absolute(kind)) {
            if (!jsonout_get_number(c, -1e300, 1e300, 0, file, w, &l.value, e))
                continue;
        } else {
            static const char *const reg_keys[] = {"relative", "sigmas", "detect", NULL};
            if (!jsonout_check_keys(c, reg_keys, file, w, e))
                continue;
            const cJSON *r = cJSON_GetObjectItemCaseSensitive(c, "relative");
            const cJSON *s = cJSON_GetObjectItemCaseSensitive(c, "sigmas");
            char wr[200], ws[200];
            snprintf(wr, sizeof wr, "%s.relative", w);
            snprintf(ws, sizeof ws, "%s.sigmas", w);
            if (!r && !s) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: give relative, sigmas or both", file, w);
                continue;
            }
            const cJSON *dt = cJSON_GetObjectItemCaseSensitive(c, "detect");
            char wd[200];
            snprintf(wd, sizeof wd, "%s.detect", w);
            if ((r && !jsonout_get_number(r, 0, 1e6, 0, file, wr, &l.value, e)) ||
                (s && !jsonout_get_number(s, 0, 1e6, 0, file, ws, &l.sigmas, e)) ||
                (dt && !jsonout_get_number(dt, 1e-9, 10, 0, file, wd, &l.detect, e)))
                continue;
        }
        limit *nl = realloc(g->limits, (size_t)(g->nlimits + 1) * sizeof *nl);
        if (!nl)
            return;
        g->limits = nl;
        g->limits[g->nlimits++] = l;
    }
}

gate *gate_read_file(const cJSON *root, const char *file, int *count, ao_error *err)
{
    ao_error e = {0};
    static const char *const top_keys[] = {"description", "gates", NULL};
    static const char *const gate_keys[] = {"name", "scene", "select", "max", "min",
                                            "regression", "stable", NULL};
    jsonout_check_keys(root, top_keys, file, "", &e);
    const cJSON *arr = cJSON_GetObjectItemCaseSensitive(root, "gates");
    int n = cJSON_IsArray(arr) ? cJSON_GetArraySize(arr) : 0;
    if (n == 0)
        ao_error_add(&e, AO_ERR_INPUT, "%s: gates: expected a list of at least one gate", file);
    gate *gs = calloc((size_t)(n ? n : 1), sizeof *gs);
    int i = 0;
    for (const cJSON *g = n ? arr->child : NULL; g && gs; g = g->next, i++) {
        char where[32];
        snprintf(where, sizeof where, "gates[%d]", i);
        gate *dst = &gs[i];
        snprintf(dst->name, sizeof dst->name, "%s", where);
        snprintf(dst->scene, sizeof dst->scene, "*");
        if (!jsonout_check_keys(g, gate_keys, file, where, &e) && !cJSON_IsObject(g))
            continue; /* an object with unknown keys is still checked for more problems */
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(g, "name");
        if (v && cJSON_IsString(v) && strlen(v->valuestring) < sizeof dst->name)
            snprintf(dst->name, sizeof dst->name, "%s", v->valuestring);
        else if (v)
            ao_error_add(&e, AO_ERR_INPUT, "%s: %s.name: expected a string of at most %zu "
                         "characters", file, where, sizeof dst->name - 1);
        /* A check's name in CI is its gate's: two gates of one name would
         * be one test history. */
        for (int k = 0; k < i; k++)
            if (strcmp(gs[k].name, dst->name) == 0)
                ao_error_add(&e, AO_ERR_INPUT, "%s: %s.name: '%s' is the name of gates[%d] too: "
                             "give each gate its own", file, where, dst->name, k);
        v = cJSON_GetObjectItemCaseSensitive(g, "scene");
        if (v && cJSON_IsString(v))
            snprintf(dst->scene, sizeof dst->scene, "%s", v->valuestring);
        else if (v)
            ao_error_add(&e, AO_ERR_INPUT, "%s: %s.scene: expected a scene name or \"*\"", file,
                         where);
        dst->select = cJSON_GetObjectItemCaseSensitive(g, "select");
        if (dst->select) {
            char w[48];
            snprintf(w, sizeof w, "%s.select", where);
            jsonout_check_keys(dst->select, select_keys(), file, w, &e);
        }
        for (gate_kind kind = GATE_MAX; kind <= GATE_STABLE; kind++) {
            char w[48];
            snprintf(w, sizeof w, "%s.%s", where, GATE_LIMIT_KINDS[kind]);
            read_limits(cJSON_GetObjectItemCaseSensitive(g, GATE_LIMIT_KINDS[kind]), kind, file, w,
                        dst, &e);
        }
        if (dst->nlimits == 0 && !e.code)
            ao_error_add(&e, AO_ERR_INPUT, "%s: %s: no max, min, regression or stable limit",
                         file, where);
    }
    if (e.code) {
        ao_error_set(err, e.code, "%s", e.msg);
        for (int k = 0; gs && k < n; k++)
            free(gs[k].limits);
        free(gs);
        return NULL;
    }
    *count = n;
    return gs;
}

static int matches_object(const cJSON *sel, const cJSON *row, const cJSON *set);

/* Does a result row match the gate's scene and selector? */
int gate_matches(const gate *g, const cJSON *row)
{
    const cJSON *sc = cJSON_GetObjectItemCaseSensitive(row, ROW_SCENE);
    if (strcmp(g->scene, "*") != 0 && (!cJSON_IsString(sc) || strcmp(sc->valuestring, g->scene)))
        return 0;
    int conv = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, ROW_CONVERGED));
    if (!g->select)
        return !conv;
    const cJSON *set = cJSON_GetObjectItemCaseSensitive(row, ROW_SETTINGS);
    if (!cJSON_GetObjectItemCaseSensitive(g->select, "converged") && conv)
        return 0;
    return matches_object(g->select, row, set);
}

/* Every key of sel has its value in the row or its settings; "params" (a
 * renderer of the sweep's own) an object of its parameters' values. */
static int matches_object(const cJSON *sel, const cJSON *row, const cJSON *set)
{
    for (const cJSON *c = sel->child; c; c = c->next) {
        const cJSON *have = row ? cJSON_GetObjectItemCaseSensitive(row, c->string) : NULL;
        if (!have)
            have = cJSON_GetObjectItemCaseSensitive(set, c->string);
        if (!have)
            return 0;
        if (cJSON_IsObject(c)) {
            if (!cJSON_IsObject(have) || !matches_object(c, NULL, have))
                return 0;
            continue;
        }
        if (cJSON_IsBool(c)) {
            if (cJSON_IsTrue(c) != cJSON_IsTrue(have))
                return 0;
        } else if (cJSON_IsNumber(c)) {
            if (!cJSON_IsNumber(have) || have->valuedouble != c->valuedouble)
                return 0;
        } else if (cJSON_IsString(c)) {
            if (!cJSON_IsString(have) || strcmp(have->valuestring, c->valuestring) != 0)
                return 0;
        } else {
            return 0;
        }
    }
    return 1;
}

const cJSON *gate_find_row(const cJSON *rows, const char *scene, const char *id)
{
    for (const cJSON *r = rows ? rows->child : NULL; r; r = r->next) {
        const cJSON *s = cJSON_GetObjectItemCaseSensitive(r, "scene");
        const cJSON *i = cJSON_GetObjectItemCaseSensitive(r, "id");
        if (cJSON_IsString(s) && cJSON_IsString(i) && strcmp(s->valuestring, scene) == 0 &&
            strcmp(i->valuestring, id) == 0)
            return r;
    }
    return NULL;
}
