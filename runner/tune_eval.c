/* tune_eval: one evaluation of the tuner, a sweep of one setting cached by
 * its text's hash (tune_internal.h). */
#include "tune_internal.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"
#include "jsonout.h"
#include "scene.h"
#include "sweep_run.h"
#include "version.h"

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

/* What an evaluation's rows measured (its twins' rows left out): per seed
 * the mean over views of the objective, then its mean and standard error
 * over seeds; the fetches, the mean frame time and its clock; the split's
 * terms. views[k]: the rows of seed k (0: not measured). */
static void summarise(const tune_ctx *c, const cJSON *r, const uint32_t *seeds, int nseeds,
                      measured *out, int *views)
{
    /* Per seed, the mean over views; then over seeds. */
    double sum[SWEEP_MAX_SEEDS] = {0}, split[4] = {0};
    int rows_n = 0, split_n = 0;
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
    double s = 0, s2 = 0;
    for (int k = 0; k < nseeds; k++) {
        out->per_seed[k] = views[k] ? sum[k] / views[k] : NAN;
        s += out->per_seed[k], s2 += out->per_seed[k] * out->per_seed[k];
    }
    out->seeds = nseeds;
    out->mean = s / nseeds;
    out->stderr = nseeds > 1 ? sqrt(fmax(0, (s2 - s * out->mean) / (nseeds - 1)) / nseeds) : NAN;
}

/* Evaluates the setting v: its sweep, in OUT/evals/METHOD-HASH (its
 * content's hash: a rerun finds it done), the design default's and the
 * converged twins' points left out unless twins (the split's). With
 * rows_out, its results' rows are handed over (the caller's to delete). */
int tune_evaluate(tune_ctx *c, const double *v, const uint32_t *seeds, int nseeds, int held,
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
    int views[SWEEP_MAX_SEEDS] = {0};
    summarise(c, r, seeds, nseeds, out, views);
    if (rows_out)
        *rows_out = cJSON_DetachItemFromObjectCaseSensitive(r, "rows");
    cJSON_Delete(r);
    for (int k = 0; k < nseeds; k++)
        if (views[k] == 0) {
            ao_error_set(c->err, AO_ERR_INPUT, "%s: no %s measured for seed %u", dir, c->metric, seeds[k]);
            if (rows_out) {
                cJSON_Delete(*rows_out);
                *rows_out = NULL;
            }
            return -1;
        }
    return 0;
}

