/* tune_output: what tune.json says of a tuned method (tune_internal.h). */
#include "tune_internal.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "jsonout.h"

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
void tune_setting_outputs(const tune_ctx *c, const double *v, cJSON *o)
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

/* training, held_out_seeds and held_out_scenes: each setting's, and the
 * paired differences with the default's. */
void tune_measured3_json(const tune_ctx *c, cJSON *o, const char *name, const measured3 *m,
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

void tune_method_json(const tune_ctx *c, const tune_outcome *oc, cJSON *methods_out)
{
    const ssao_method_info *mi = &SSAO_METHODS[c->m];
    cJSON *o_m = cJSON_AddObjectToObject(methods_out, mi->name);
    cJSON_AddStringToObject(o_m, "optimiser", oc->optimiser);
    cJSON_AddStringToObject(o_m, "optimiser_why", oc->why);
    tune_setting_outputs(c, c->best_v, o_m);
    cJSON *dflt = cJSON_AddObjectToObject(o_m, "default");
    tune_setting_outputs(c, oc->def, dflt);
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
    jsonout_number(o_m, "fetches_per_pixel", oc->tuned->train.fetches);
    jsonout_number(o_m, "default_fetches_per_pixel", oc->dflt->train.fetches);
    tune_measured3_json(c, o_m, "tuned", oc->tuned, oc->dflt);
    tune_measured3_json(c, o_m, "default", oc->dflt, oc->dflt);
    cJSON *sp = cJSON_AddObjectToObject(o_m, "split");
    cJSON_AddItemToObject(sp, "tuned", split_json(&oc->tuned->train));
    cJSON_AddItemToObject(sp, "default", split_json(&oc->dflt->train));
    char trade[400];
    trade_of(&oc->tuned->train, &oc->dflt->train, trade, sizeof trade);
    cJSON_AddStringToObject(o_m, "trades", trade);
    cJSON *img = cJSON_AddObjectToObject(o_m, "images");
    cJSON_AddStringToObject(img, "tuned", oc->tuned->train.image);
    cJSON_AddStringToObject(img, "default", oc->dflt->train.image);
    if (c->grid) {
        tune_measured3_json(c, o_m, "grid", oc->grid, oc->dflt);
        cJSON *gj = cJSON_AddObjectToObject(o_m, "grid");
        tune_setting_outputs(c, oc->gb->v, gj);
        cJSON_AddStringToObject(gj, "folder", c->grid);
        jsonout_number(gj, "grid_mean", oc->gb->value);
        cJSON_AddNumberToObject(gj, "settings_compared", oc->gb->settings);
        cJSON_AddNumberToObject(gj, "renders", oc->gb->renders);
        jsonout_number(gj, "search_share", oc->gb->renders ? (double)oc->search_renders / oc->gb->renders : NAN);
        cJSON_AddItemToObject(sp, "grid", split_json(&oc->grid->train));
        cJSON *ho = cJSON_GetObjectItemCaseSensitive(o_m, "held_out_seeds");
        cJSON_AddItemToObject(ho, "tuned_minus_grid", paired_json(&oc->tuned->held, &oc->grid->held));
        cJSON *hs = cJSON_GetObjectItemCaseSensitive(o_m, "held_out_scenes");
        if (hs)
            cJSON_AddItemToObject(hs, "tuned_minus_grid", paired_json(&oc->tuned->scenes, &oc->grid->scenes));
    }
    cJSON_AddNumberToObject(o_m, "evaluations", oc->evals);
    cJSON_AddNumberToObject(o_m, "over_budget_skipped", c->skipped);
    cJSON_AddNumberToObject(o_m, "renders", c->renders);
    cJSON_AddNumberToObject(o_m, "search_renders", oc->search_renders);
    cJSON_AddNumberToObject(o_m, "seconds", oc->seconds);
    cJSON *trace = cJSON_AddArrayToObject(o_m, "trace");
    for (int i = 0; i < oc->evals && i < TUNE_MAX_TRACE; i++)
        jsonout_add_number(trace, c->trace[i]);
}
