/* gate: thresholds and regression limits on sweep results. */
#include "gate.h"
#include "result_keys.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "escape.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "metric.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "gate_internal.h"

/* The metrics a gate may name: the point's metrics, its bias/sampling
 * split, its frame time and texture fetches, a path view's motion (one
 * table each, metric.h and sweep.h). */
int gate_known_metric(const char *name)
{
#define IS(n, dir, domain, value) if (strcmp(name, #n) == 0) return 1;
    SWEEP_SPLIT_FIELDS(IS)
#undef IS
#define IS(n, dir) if (strcmp(name, #n) == 0) return 1;
    SWEEP_COST_FIELDS(IS)
    SWEEP_MOTION_FIELDS(IS)
#undef IS
    return metric_is_field(name);
}

metric_direction gate_metric_direction(const char *name)
{
#define DIR(n, dir, domain, value) if (strcmp(name, #n) == 0) return dir;
    SWEEP_SPLIT_FIELDS(DIR)
#undef DIR
#define DIR(n, dir) if (strcmp(name, #n) == 0) return dir;
    SWEEP_COST_FIELDS(DIR)
    SWEEP_MOTION_FIELDS(DIR)
#undef DIR
    return metric_direction_of(name);
}

static double value_of(const cJSON *row, const char *name)
{
    const char *groups[] = {"metrics", "error_split", "timing"};
    for (int g = 0; g < 3; g++) {
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(row, groups[g]);
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, name);
        if (v) {
            /* PSNR is null for identical images: +inf, not missing. */
            if (cJSON_IsNull(v) && strcmp(name, "psnr") == 0)
                return INFINITY;
            return cJSON_IsNumber(v) ? v->valuedouble : NAN;
        }
    }
    return jsonout_num(row, name);
}

/* A setting's numbers over its seeds (its rows' "seeds", sweep_seeds.c):
 * the mean of a metric, and the mean's standard error. NAN / 0 where the
 * row has none (a cost, a term of the split, results of an older sweep). */
static double seeds_num(const cJSON *row, const char *group, const char *name)
{
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(row, ROW_SEEDS);
    double v = jsonout_num(cJSON_GetObjectItemCaseSensitive(sd, group), name);
    return isfinite(v) && (strcmp(group, "mean") == 0 || v >= 0) ? v : NAN;
}

static double seed_noise(const cJSON *row, const char *name)
{
    double se = seeds_num(row, "stderr", name);
    return isfinite(se) ? se : 0;
}

/* A further seed of a setting measured over several: its regression is
 * its setting's, checked once on the row of the first seed. */
static int further_seed(const cJSON *row)
{
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(row, ROW_SEEDS);
    const char *of = jsonout_str(sd, "of"), *id = jsonout_str(row, ROW_ID);
    return of && id && strcmp(of, id) != 0;
}

/* A setting against its baseline over the seeds both measured: *v and
 * *base become their means over those seeds; returns the standard error
 * of the mean paired difference, or -1 when fewer than two seeds pair
 * (*v and *base then stay the row's). */
static double seed_pairs(const cJSON *rows, const cJSON *base_rows, const cJSON *row,
                         const char *metric, double *v, double *base, int *pairs)
{
    const char *scene = jsonout_str(row, ROW_SCENE);
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(row, ROW_SEEDS);
    const char *id = jsonout_str(sd, "of"); /* the setting: its first seed's id */
    if (!id || !(jsonout_num(sd, "count") >= 2))
        return -1;
    double sa = 0, sb = 0, sd1 = 0, sd2 = 0;
    int n = 0;
    for (const cJSON *r = rows->child; r; r = r->next) {
        const char *of = jsonout_str(cJSON_GetObjectItemCaseSensitive(r, ROW_SEEDS), "of");
        const char *rs = jsonout_str(r, ROW_SCENE), *rid = jsonout_str(r, ROW_ID);
        if (!of || !rs || !rid || strcmp(of, id) != 0 || strcmp(rs, scene) != 0)
            continue;
        const cJSON *b = gate_find_row(base_rows, scene, rid);
        double a = value_of(r, metric), c = b ? value_of(b, metric) : NAN;
        if (!isfinite(a) || !isfinite(c))
            continue;
        sa += a, sb += c, sd1 += a - c, sd2 += (a - c) * (a - c), n++;
    }
    if (n < 2)
        return -1;
    *pairs = n;
    *v = sa / n, *base = sb / n;
    double mean = sd1 / n, var = fmax(0.0, (sd2 - sd1 * mean) / (n - 1));
    return sqrt(var / n);
}

/* The standard error the reference's own noise puts on a mean-type error
 * metric: ref_noise / sqrt(pixels) (the mean of N errors, each carrying the
 * reference's per-pixel noise); for a frame time, its rounds' spread. 0
 * where no such estimate exists: banding, percentiles are then held to the
 * relative limit alone. */
static double noise_of(const cJSON *row, const char *name)
{
    if (strcmp(name, "frame_seconds") == 0) {
        /* A median over R rounds: its standard error from the rounds'
         * spread, sigma ~ IQR / 1.349 for a normal spread, and the median's
         * 1.2533 sigma / sqrt(R) (0 for rows without quartiles); and what
         * no run's own rounds show, the movement of a point's time from
         * one identical run to the next (GATE_TIME_RUN_TO_RUN). */
        const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, ROW_TIMING);
        double q1 = jsonout_num(t, "frame_q1"), q3 = jsonout_num(t, "frame_q3"), r = jsonout_num(t, "rounds");
        double v = jsonout_num(t, "frame_seconds");
        double within = q3 >= q1 && r >= 1 ? 1.2533 * (q3 - q1) / 1.349 / sqrt(r) : 0;
        double between = v > 0 ? GATE_TIME_RUN_TO_RUN * v : 0;
        return sqrt(within * within + between * between);
    }
    /* A metric's: the reference's noise over its region's pixels (its
     * noise rule in metric.h's METRIC_FIELDS). */
    static const char *const REGION_PIXELS[] = {[METRIC_NOISE_ALL] = "valid_pixels",
                                                [METRIC_NOISE_CREASE] = "crease_pixels",
                                                [METRIC_NOISE_OPEN] = "open_pixels"};
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(row, ROW_METRICS);
    double rn = jsonout_num(m, "ref_noise");
    int rule = metric_noise_of(name);
    if (!(rn >= 0) || rule <= METRIC_NOISE_NONE)
        return 0;
    double n = jsonout_num(m, REGION_PIXELS[rule]);
    return n > 0 ? rn / sqrt(n) : 0;
}

/* ---- checks -------------------------------------------------------------- */


void gate_evaluate(gate_check *c, gate_kind kind, const char *metric, double limit_value,
                   double relative, double sigmas, double value, double base, double noise)
{
    c->kind = kind;
    c->value = value;
    c->detect = c->noise = c->base = NAN;
    if (kind == GATE_REGRESSION || kind == GATE_STABLE)
        c->base = base;
    snprintf(c->metric, sizeof c->metric, "%s", metric);
    if (kind == GATE_MAX) {
        c->limit = limit_value;
        c->margin = c->limit - value;
        snprintf(c->what, sizeof c->what, "%s <= %g", metric, limit_value);
    } else if (kind == GATE_MIN) {
        c->limit = limit_value;
        c->margin = value - c->limit;
        snprintf(c->what, sizeof c->what, "%s >= %g", metric, limit_value);
    } else {
        /* Allowed change: the larger of the relative limit and sigmas times
         * the noise of the two measurements. */
        double allowed = fmax(relative * fabs(base), sigmas * noise);
        c->detect = allowed, c->noise = noise;
        metric_direction dir = gate_metric_direction(metric);
        if (kind == GATE_REGRESSION && dir == METRIC_HIGHER) {
            /* psnr, ssim: a regression is a fall. A baseline of +inf
             * (identical images) is held only by +inf. */
            c->limit = base - allowed;
            c->margin = isinf(base) && base > 0 ? (value == base ? 0 : -INFINITY) : value - c->limit;
            snprintf(c->what, sizeof c->what, "%s >= baseline %.4g - %.3g", metric, base,
                     allowed);
        } else if (kind == GATE_REGRESSION && dir == METRIC_ZERO) {
            /* A signed error (bias): a regression moves it away from 0,
             * either way. */
            c->value = fabs(value);
            c->limit = fabs(base) + allowed;
            c->margin = c->limit - c->value;
            snprintf(c->what, sizeof c->what, "|%s| <= |baseline %.4g| + %.3g", metric, base,
                     allowed);
        } else if (kind == GATE_REGRESSION) {
            c->limit = base + allowed;
            c->margin = c->limit - value;
            snprintf(c->what, sizeof c->what, "%s <= baseline %.4g + %.3g", metric, base,
                     allowed);
        } else {
            c->limit = allowed;
            c->value = fabs(value - base);
            c->margin = allowed - c->value;
            snprintf(c->what, sizeof c->what, "|%s - baseline %.4g| <= %.3g", metric, base,
                     allowed);
        }
    }
    /* At the limit passes; a missing value never does. */
    c->pass = c->margin >= 0 /* +inf too: psnr rising to +inf, a max against -inf */
              || (isinf(c->value) && ((kind == GATE_MIN && c->value > 0) ||
                                      (kind == GATE_MAX && c->value < 0)));
}

/* The heatmap of a failing point, in RESULTS_DIR/gate/. */
void gate_result_free(gate_result *r)
{
    if (r)
        free(r->checks), r->checks = NULL, r->count = 0;
}

int gate_check_file(const char *gate_path, ao_error *err)
{
    cJSON *root = jsonout_read(gate_path, FS_MAX_CONFIG, err);
    if (!root)
        return -1;
    int n = 0;
    gate *gates = gate_read_file(root, gate_path, &n, err);
    for (int i = 0; gates && i < n; i++)
        free(gates[i].limits);
    int rc = gates ? 0 : -1;
    free(gates);
    cJSON_Delete(root);
    return rc;
}

int gate_select_points(const char *gate_path, const sweep_plan *p,
                       cJSON *(*settings)(const sweep_plan *, const sweep_point *),
                       unsigned char *selected, ao_error *err)
{
    cJSON *root = jsonout_read(gate_path, FS_MAX_CONFIG, err);
    if (!root)
        return -1;
    int n = 0;
    gate *gates = gate_read_file(root, gate_path, &n, err);
    int rc = gates ? 0 : -1;
    for (int i = 0; rc == 0 && i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        /* The row the point will have, as far as a selector reads it. */
        cJSON *row = cJSON_CreateObject();
        cJSON_AddStringToObject(row, ROW_SCENE, p->scenes[q->scene].name);
        cJSON_AddStringToObject(row, ROW_ID, q->id);
        cJSON_AddBoolToObject(row, ROW_CONVERGED, q->converged);
        cJSON_AddBoolToObject(row, ROW_IS_DEFAULT, q->is_default);
        cJSON_AddItemToObject(row, ROW_SETTINGS, settings(p, q));
        selected[i] = 0;
        for (int g = 0; g < n && !selected[i]; g++)
            selected[i] = (unsigned char)gate_matches(&gates[g], row);
        cJSON_Delete(row);
    }
    for (int i = 0; gates && i < n; i++)
        free(gates[i].limits);
    free(gates);
    cJSON_Delete(root);
    return rc;
}

/* The baseline must come from a plan whose results can be compared with
 * these: the same scenes (files), views, sizes, seeds and reference. */
static int has_regression_limits(const gate *gates, int ngates)
{
    for (int gi = 0; gi < ngates; gi++)
        for (int li = 0; li < gates[gi].nlimits; li++)
            if (!gate_is_absolute(gates[gi].limits[li].kind))
                return 1;
    return 0;
}

/* A new, zeroed check of gate/scene/id at the end of *cs; NULL when memory
 * runs out. */
static check *add_check(check **cs, int *n, int *cap, const char *gate, const char *scene,
                        const char *id, ao_error *err)
{
    if (*n == *cap) {
        int nc = *cap ? *cap * 2 : 64;
        check *grown = realloc(*cs, (size_t)nc * sizeof *grown);
        if (!grown) {
            ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
            return NULL;
        }
        *cs = grown, *cap = nc;
    }
    check *c = &(*cs)[(*n)++];
    memset(c, 0, sizeof *c);
    c->detect = c->noise = c->base = NAN;
    snprintf(c->gate, sizeof c->gate, "%s", gate);
    snprintf(c->scene, sizeof c->scene, "%s", scene);
    snprintf(c->id, sizeof c->id, "%s", id);
    return c;
}

static int check_baseline_plan(const char *dir, const char *baseline, ao_error *err)
{
    ao_error e = {0};
    sweep_plan *a = sweep_load_plan(dir, &e);
    if (!a) {
        ao_error_set(err, AO_ERR_INPUT, "%s", e.msg);
        return -1;
    }
    sweep_plan *b = sweep_load_plan(baseline, &e);
    char what[700] = "";
    int rc = b ? sweep_plan_joinable(a, b, SWEEP_JOIN_BASELINE, what, sizeof what) : -1;
    if (!b)
        ao_error_set(err, AO_ERR_INPUT, "--baseline: %s", e.msg);
    else if (rc != 0)
        ao_error_set(err, AO_ERR_INPUT, "%s/plan.json: the baseline comes from another plan "
                     "than %s/plan.json (%s): refresh it with --update-baseline", baseline, dir,
                     what);
    sweep_plan_destroy(a);
    sweep_plan_destroy(b);
    return rc;
}

/* The metric definitions rows were measured under (provenance.metrics;
 * rows before it was recorded: 1). One per result set (sweep_check_results). */
static int metrics_version(const cJSON *rows)
{
    const cJSON *first = rows ? rows->child : NULL;
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(first, "provenance"),
                                                      "metrics");
    return cJSON_IsNumber(v) ? (int)v->valuedouble : 1;
}

/* One timing-limited metric needs times measured alike. */
static int is_time(const char *metric)
{
    return strcmp(metric, "frame_seconds") == 0;
}

/* What one gate run reads and makes, passed between its steps. */
typedef struct gate_run_ctx {
    const char *gate_path, *dir;
    const gate_desc *d;
    gate *gates;
    int ngates;
    cJSON *res, *base;              /* results.json and the baseline's (owned) */
    const cJSON *rows, *base_rows;
    int have_base, base_replaced_other_plan;
    sweep_plan *plan;               /* the results' (owned) */
    int missing;                    /* planned points without a result */
    check *cs;                      /* the checks (owned until handed to the result) */
    int n, cap, failed, failed_absolute;
} gate_run_ctx;

/* A string or a number as text; NULL when absent. */
static const char *json_text(const cJSON *v, char *buf, size_t size)
{
    if (cJSON_IsNumber(v))
        return snprintf(buf, size, "%g", v->valuedouble), buf;
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

/* Times compare only when measured alike: the same GL renderer, backend
 * and clock (a GPU's time against llvmpipe's, or wall against CPU time, says
 * nothing about the SSAO). Checked when a gate limits a time against the
 * baseline; err names what differs. */
static void timing_comparable(gate_run_ctx *g, ao_error *err)
{
    int needed = 0;
    for (int gi = 0; gi < g->ngates; gi++)
        for (int li = 0; li < g->gates[gi].nlimits; li++)
            needed |= !gate_is_absolute(g->gates[gi].limits[li].kind) && is_time(g->gates[gi].limits[li].metric);
    /* Every point against its baseline point: a merge of shards timed on
     * two machines has rows of both. */
    static const char *const keys[][2] = {
        {"", "gl_renderer"},     {"", "gl_backend"},         {"timing", "clock"},
        {"machine", "cpu"},      {"machine", "cores"},       {"machine", "lp_num_threads"},
        {"machine", "gl_version"}};
    enum { NKEYS = sizeof keys / sizeof *keys };
    for (const cJSON *a = needed && g->rows ? g->rows->child : NULL; a; a = a->next) {
        if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(a, "converged")))
            continue;
        const char *scene = jsonout_str(a, "scene"), *id = jsonout_str(a, "id");
        const cJSON *b = gate_find_row(g->base_rows, scene, id);
        for (int k = 0; b && k < NKEYS; k++) {
            const cJSON *oa = keys[k][0][0] ? cJSON_GetObjectItemCaseSensitive(a, keys[k][0]) : a;
            const cJSON *ob = keys[k][0][0] ? cJSON_GetObjectItemCaseSensitive(b, keys[k][0]) : b;
            char na[32], nb[32];
            const char *va = json_text(cJSON_GetObjectItemCaseSensitive(oa, keys[k][1]), na, sizeof na);
            const char *vb = json_text(cJSON_GetObjectItemCaseSensitive(ob, keys[k][1]), nb, sizeof nb);
            /* Rows from before the clock was recorded were timed by wall clock. */
            if (k == 2) {
                va = va && va[0] ? va : "glfinish-wall";
                vb = vb && vb[0] ? vb : "glfinish-wall";
            }
            if (!va || !vb || strcmp(va, vb) != 0) {
                ao_error_set(err, AO_ERR_INPUT, "%s/results.json: %s/%s: times measured with %s%s%s "
                             "'%s', the baseline's with '%s': frame times compare only on one machine "
                             "(CPU, cores, threads), renderer, backend and clock (drop the time limits, "
                             "or make the baseline on this machine)", g->dir, scene ? scene : "?",
                             id ? id : "?", keys[k][0], keys[k][0][0] ? "." : "", keys[k][1],
                             va ? va : "none", vb ? vb : "none");
                return;
            }
        }
    }
}

/* Reads the results and the baseline, and checks them before any verdict:
 * green means every planned point was measured, by one build, with values
 * in their domains (a hand-edited, truncated or partial file is bad input,
 * never a crash, a silent skip or a pass). */
static int read_inputs(gate_run_ctx *g, ao_error *err)
{
    const gate_desc *d = g->d;
    char path[1400];
    snprintf(path, sizeof path, "%s/results.json", g->dir);
    g->res = fs_exists(path) ? jsonout_read(path, FS_MAX_JSON, err) : NULL;
    if (!g->res) {
        ao_error_set(err, AO_ERR_INPUT, "%s: no results (run ssaoval sweep first)", path);
        return -1;
    }
    g->rows = cJSON_GetObjectItemCaseSensitive(g->res, RESULTS_ROWS);
    ao_error perr = {0};
    g->plan = sweep_load_plan(g->dir, &perr);
    char first_missing[300] = "";
    if (!g->plan) {
        ao_error_set(err, AO_ERR_INPUT, "%s", perr.msg);
        return -1;
    }
    if (sweep_check_results(g->plan, g->res, path, &g->missing, first_missing,
                            sizeof first_missing, err) != 0)
        return -1;
    if (g->missing && !d->allow_missing) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %d of %d planned points have no result (%s%s): "
                     "run or merge the missing ones, or gate what is there with "
                     "--allow-missing (each missing point then fails)", path, g->missing,
                     g->plan->point_count, first_missing, g->missing > 3 ? ", ..." : "");
        return -1;
    }
    if (!d->baseline && !d->skip_regression && has_regression_limits(g->gates, g->ngates)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: has regression or stable limits and no --baseline "
                     "was given: give one, or --skip-regression (each such check then a JUnit "
                     "<skipped>)", g->gate_path);
        return -1;
    }
    if (!d->baseline)
        return 0;
    snprintf(path, sizeof path, "%s/results.json", d->baseline);
    if (!fs_exists(path)) {
        if (d->update_baseline)
            return 0; /* the first baseline */
        ao_error_set(err, AO_ERR_INPUT, "%s: no baseline results (--update-baseline writes one)",
                     path);
        return -1;
    }
    if (!(g->base = jsonout_read(path, FS_MAX_JSON, err)))
        return -1;
    g->base_rows = cJSON_GetObjectItemCaseSensitive(g->base, RESULTS_ROWS);
    g->have_base = 1;
    /* The baseline's values are checked as the results' are (its missing
     * points are named where a check needs them). */
    ao_error berr = {0};
    sweep_plan *bp = sweep_load_plan(d->baseline, &berr);
    int bmissing = 0, rc = 0;
    if (!bp || sweep_check_results(bp, g->base, path, &bmissing, NULL, 0, &berr) != 0) {
        /* --update-baseline replaces it like one of another plan (its
         * checks skipped, and said so); anything else refuses it. */
        if (d->update_baseline)
            ao_error_set(&perr, AO_ERR_INPUT, "--baseline: %s", berr.msg);
        else
            ao_error_set(err, AO_ERR_INPUT, "--baseline: %s", berr.msg), rc = -1;
    }
    sweep_plan_destroy(bp);
    /* A baseline from another plan (size, scenes, views, reference), or
     * measured under other metric definitions, would pass or fail for the
     * wrong reasons. */
    if (rc == 0 && !perr.code && check_baseline_plan(g->dir, d->baseline, &perr) == 0 &&
        metrics_version(g->base_rows) != metrics_version(g->rows))
        ao_error_set(&perr, AO_ERR_INPUT, "%s/results.json: the baseline's metrics follow definitions "
                     "version %d, %s/results.json's version %d (metrics/README.md): refresh it with "
                     "--update-baseline", d->baseline, metrics_version(g->base_rows), g->dir,
                     metrics_version(g->rows));
    if (rc == 0 && !perr.code)
        timing_comparable(g, &perr);
    if (rc == 0 && perr.code) {
        if (!d->update_baseline) {
            ao_error_set(err, perr.code, "%s", perr.msg);
            rc = -1;
        } else {
            /* Replacing a baseline of another plan: nothing to compare
             * with, so its regression checks are skipped (and said so). */
            g->have_base = 0;
            g->base_replaced_other_plan = 1;
        }
    }
    return rc;
}

/* A limit that asks to see a change of l->detect (relative to the
 * baseline) and cannot at the seeds it has: bad input (exit 2), naming
 * the seeds it would need, or what no number of seeds removes (the
 * relative allowance, the reference's noise). fixed: the noise seeds do
 * not shrink; spread: the seeds' part at `pairs` seeds (< 0: one seed).
 * 1 with err set, else 0. */
static int undetectable(const gate_run_ctx *g, const gate *gt, const limit *l, const check *c,
                        double base, double fixed, double spread, int pairs, ao_error *err)
{
    double want = l->detect * fabs(base);
    if (!(c->detect > want))
        return 0;
    char where[400];
    snprintf(where, sizeof where, "%s: gate \"%s\": %s.%s.detect %g: on %s/%s it detects %.3g "
             "(%.1f%% of the baseline %.4g)", g->gate_path, gt->name, GATE_LIMIT_KINDS[l->kind],
             l->metric, l->detect, c->scene, c->id, c->detect, 100 * c->detect / fabs(base), base);
    if (l->value * fabs(base) > want)
        ao_error_set(err, AO_ERR_INPUT, "%s: its relative allowance %g alone is more: lower it",
                     where, l->value);
    else if (!(spread > 0) || l->sigmas * fixed >= want)
        ao_error_set(err, AO_ERR_INPUT, "%s: %s", where, spread > 0
                     ? "the reference's noise alone is more (lower reference.stderr)"
                     : "its seeds' spread is unmeasured (give the setting two seeds or more)");
    else {
        /* The seeds' part shrinks as 1/sqrt(n): the count whose part fits. */
        double room = want / l->sigmas;
        int need = (int)ceil(pairs * spread * spread / (room * room - fixed * fixed));
        ao_error_set(err, AO_ERR_INPUT, "%s at %d seeds: about %d seeds needed (the sweep's "
                     "ssao.seed)", where, pairs, need);
    }
    return 1;
}

/* One limit of a gate on one row: a check, evaluated (or skipped). */
static int check_limit(gate_run_ctx *g, const gate *gt, const limit *l, const cJSON *row,
                       const cJSON *brow, ao_error *err)
{
    const char *scene = jsonout_str(row, ROW_SCENE), *id = jsonout_str(row, ROW_ID);
    if (!gate_is_absolute(l->kind) && further_seed(row)) {
        /* Its setting's mean is checked on its first seed's row, when the
         * gate selects that one too (else here: never unchecked). */
        const char *of = jsonout_str(cJSON_GetObjectItemCaseSensitive(row, ROW_SEEDS), "of");
        const cJSON *first = gate_find_row(g->rows, jsonout_str(row, ROW_SCENE), of);
        if (first && gate_matches(gt, first))
            return 0;
    }
    check *c = add_check(&g->cs, &g->n, &g->cap, gt->name, scene, id, err);
    if (!c)
        return -1;
    snprintf(c->metric, sizeof c->metric, "%s", l->metric);
    const cJSON *tj = cJSON_GetObjectItemCaseSensitive(row, ROW_TIMING);
    double wall = jsonout_num(tj, "wall_frame_seconds"), rounds = jsonout_num(tj, "repeat");
    c->seconds = isfinite(wall) && wall > 0 ? wall * (isfinite(rounds) && rounds >= 1 ? rounds : 1) : 0;
    double v = value_of(row, l->metric);
    if (!gate_is_absolute(l->kind) && !g->have_base) {
        /* Asked for (--skip-regression) or nothing to compare with yet: a
         * skipped testcase, never a silent one. */
        c->kind = l->kind, c->skipped = 1, c->pass = 1;
        c->value = v, c->limit = c->margin = NAN;
        snprintf(c->what, sizeof c->what, "%s %s", l->metric, GATE_LIMIT_KINDS[l->kind]);
        snprintf(c->note, sizeof c->note, "skipped: %s",
                 g->base_replaced_other_plan ? "the baseline comes from another plan or metric definitions"
                 : g->d->baseline            ? "no baseline yet"
                                             : "no --baseline (--skip-regression)");
        return 0;
    }
    if (!gate_is_absolute(l->kind) && !brow) {
        c->kind = l->kind;
        c->value = v;
        c->limit = c->margin = NAN;
        snprintf(c->what, sizeof c->what, "%s %s", l->metric, GATE_LIMIT_KINDS[l->kind]);
        snprintf(c->note, sizeof c->note, "the baseline has no such point");
    } else {
        double base = brow ? value_of(brow, l->metric) : NAN, seeds = 0;
        int pairs = 1;
        if (brow && !gate_is_absolute(l->kind))
            seeds = seed_pairs(g->rows, g->base_rows, row, l->metric, &v, &base, &pairs);
        /* The allowance: the reference's noise on each, and the seeds':
         * measured, the spread of the paired differences (the same seed in
         * both: an unchanged kernel cancels, a changed one shows); from
         * one seed, the methods' typical spread on each side. */
        double noise = brow ? sqrt(pow(noise_of(row, l->metric), 2) +
                                   pow(noise_of(brow, l->metric), 2) +
                                   (seeds >= 0 ? seeds * seeds
                                               : pow(seed_noise(row, l->metric), 2) +
                                                     pow(seed_noise(brow, l->metric), 2))) : 0;
        gate_evaluate(c, l->kind, l->metric, l->value, l->value, l->sigmas, v, base, noise);
        if (brow && !gate_is_absolute(l->kind)) {
            /* What it can see: its allowance were the change to decorrelate
             * the seeds (a new kernel: the paired spread becomes the two
             * sides' own), not only this comparison's (an unchanged
             * renderer's pairs do not spread at all). */
            double unpaired = sqrt(pow(seed_noise(row, l->metric), 2) + pow(seed_noise(brow, l->metric), 2));
            double fixed2 = fmax(0, noise * noise - (seeds > 0 ? seeds * seeds : 0));
            double spread = seeds >= 0 ? fmax(seeds, unpaired) : seeds;
            c->noise = sqrt(fixed2 + (spread > 0 ? spread * spread : 0));
            c->detect = fmax(l->value * fabs(base), l->sigmas * c->noise);
            if (l->detect > 0 && undetectable(g, gt, l, c, base, sqrt(fixed2), spread, pairs, err))
                return -1;
        }
    }
    if (!c->pass && !c->note[0] && isnan(c->value)) {
        /* A path's change the truth's noise cannot resolve says why. */
        const cJSON *mo = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(row, ROW_MOTION), l->metric);
        snprintf(c->note, sizeof c->note, "%s was not measured%s", l->metric,
                 jsonout_str(mo, SWEEP_NOT_MEASURED_KEY) ? " at this reference's noise" : "");
    }
    if (!c->pass) {
        g->failed++;
        g->failed_absolute += gate_is_absolute(l->kind);
        /* A slow frame has no picture: no heatmap for a time. */
        if (!c->note[0] && is_time(l->metric))
            snprintf(c->note, sizeof c->note, "frame time (%s clock)",
                     jsonout_str(cJSON_GetObjectItemCaseSensitive(row, ROW_TIMING), "clock")
                         ? jsonout_str(cJSON_GetObjectItemCaseSensitive(row, ROW_TIMING), "clock") : "unknown");
        else if (!c->note[0])
            gate_failure_heatmap(g->dir, g->plan, row, c);
    }
    return 0;
}

/* Every gate's limits on every row it selects; then, with --allow-missing,
 * each planned point without a result as a failed check. */
static int evaluate(gate_run_ctx *g, ao_error *err)
{
    for (int gi = 0; gi < g->ngates; gi++) {
        const gate *gt = &g->gates[gi];
        int matched = 0, needs_base = 0;
        for (int li = 0; li < gt->nlimits; li++)
            needs_base |= !gate_is_absolute(gt->limits[li].kind);
        for (const cJSON *row = g->rows->child; row; row = row->next) {
            if (!gate_matches(gt, row))
                continue;
            matched++;
            const char *scene = jsonout_str(row, ROW_SCENE), *id = jsonout_str(row, ROW_ID);
            const cJSON *brow = g->have_base ? gate_find_row(g->base_rows, scene, id) : NULL;
            if (g->have_base && needs_base && !brow) {
                ao_error_set(err, AO_ERR_INPUT, "%s/results.json: no point %s/%s, which %s: %s "
                             "checks against it (refresh the baseline with --update-baseline)",
                             g->d->baseline, scene, id, g->gate_path, gt->name);
                return -1;
            }
            for (int li = 0; li < gt->nlimits; li++)
                if (check_limit(g, gt, &gt->limits[li], row, brow, err) != 0)
                    return -1;
        }
        if (matched == 0 && !g->missing) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %s: no result matches scene '%s' and its "
                         "selector (missing results?)", g->gate_path, gt->name, gt->scene);
            return -1;
        }
    }
    for (int i = 0; g->missing && i < g->plan->point_count; i++) {
        const sweep_point *q = &g->plan->points[i];
        const char *sn = g->plan->scenes[q->scene].name;
        if (gate_find_row(g->rows, sn, q->id))
            continue;
        check *c = add_check(&g->cs, &g->n, &g->cap, "planned points", sn, q->id, err);
        if (!c)
            return -1;
        c->kind = GATE_MAX, c->value = c->limit = c->margin = NAN;
        snprintf(c->what, sizeof c->what, "measured");
        snprintf(c->metric, sizeof c->metric, "a result");
        snprintf(c->note, sizeof c->note, "planned in plan.json, no result (--allow-missing)");
        g->failed++, g->failed_absolute++;
    }
    return 0;
}

/* --update-baseline: the results become the baseline when every absolute
 * limit passed (*updated 1; -1 when one failed). */
static int update_baseline(const gate_run_ctx *g, int *updated, ao_error *err)
{
    const gate_desc *d = g->d;
    if (!d->baseline) {
        ao_error_set(err, AO_ERR_INPUT, "--update-baseline: needs --baseline DIR");
        return -1;
    }
    if (g->failed_absolute) {
        /* Regression and stability checks compare with the baseline being
         * replaced: only the absolute limits hold an update back. */
        *updated = -1;
        return 0;
    }
    if (fs_mkdirs(d->baseline, err) != 0)
        return -1;
    /* Each file is renamed into place whole: a reader sees the old baseline
     * or the new one. plan.json first, results.json last. A baseline is
     * committed and read on other machines: no absolute path of this one
     * goes into it (scene paths relative to the baseline, references by
     * their file name: the cache does not travel with it). */
    char from[1400], to[1400];
    snprintf(from, sizeof from, "%s/plan.json", g->dir);
    snprintf(to, sizeof to, "%s/plan.json", d->baseline);
    cJSON *plan = jsonout_read(from, FS_MAX_JSON, err);
    int rc = plan ? 0 : -1;
    /* The sweep file too: a path of this machine's means nothing on another. */
    const char *src = jsonout_str(plan, "source");
    char rel_src[1400];
    if (src && fs_relative(d->baseline, src, rel_src, sizeof rel_src) == 0)
        cJSON_ReplaceItemInObjectCaseSensitive(plan, "source", cJSON_CreateString(rel_src));
    const cJSON *sc;
    cJSON_ArrayForEach(sc, cJSON_GetObjectItemCaseSensitive(plan, "scenes"))
    {
        const char *p = jsonout_str(sc, "path");
        char rel[1400];
        if (p && fs_relative(d->baseline, p, rel, sizeof rel) == 0)
            cJSON_ReplaceItemInObjectCaseSensitive((cJSON *)sc, "path", cJSON_CreateString(rel));
    }
    rc = rc ? rc : jsonout_write(plan, to, err);
    cJSON_Delete(plan);
    cJSON *res = rc ? NULL : cJSON_Duplicate(g->res, 1);
    const cJSON *row;
    cJSON_ArrayForEach(row, cJSON_GetObjectItemCaseSensitive(res, RESULTS_ROWS))
    {
        cJSON *owners[2] = {(cJSON *)row, cJSON_GetObjectItemCaseSensitive(
                                              cJSON_GetObjectItemCaseSensitive(row, ROW_PROVENANCE),
                                              "reference")};
        static const char *const keys[2] = {"reference", "path"};
        for (int k = 0; k < 2; k++) {
            const char *p = jsonout_str(owners[k], keys[k]);
            if (p && strchr(p, '/'))
                cJSON_ReplaceItemInObjectCaseSensitive(owners[k], keys[k],
                                                       cJSON_CreateString(strrchr(p, '/') + 1));
        }
    }
    snprintf(to, sizeof to, "%s/results.json", d->baseline);
    if (rc == 0 && !res) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        rc = -1;
    }
    rc = rc ? rc : jsonout_write(res, to, err);
    cJSON_Delete(res);
    *updated = rc == 0;
    return rc;
}

int gate_run(const char *gate_path, const char *dir, const gate_desc *d, gate_result *out,
             ao_error *err)
{
    gate_run_ctx g = {.gate_path = gate_path, .dir = dir, .d = d};
    /* Where the JUnit goes, checked before any work (a FIFO or device there
     * is someone's, and is not replaced). */
    if ((d->junit && fs_check_writable(d->junit, err) != 0) ||
        (d->summary_md && fs_check_writable(d->summary_md, err) != 0))
        return -1;
    cJSON *groot = jsonout_read(gate_path, FS_MAX_CONFIG, err);
    if (!groot)
        return -1;
    g.gates = gate_read_file(groot, gate_path, &g.ngates, err);
    int rc = g.gates ? 0 : -1, updated = 0;
    rc = rc ? rc : read_inputs(&g, err);
    rc = rc ? rc : evaluate(&g, err);
    if (rc == 0 && d->junit)
        rc = gate_write_junit(d->junit, g.cs, g.n, g.failed, err);
    if (rc == 0 && d->summary_md)
        rc = gate_write_summary_md(d->summary_md, g.cs, g.n, g.failed, err);
    if (rc == 0 && d->update_baseline)
        rc = update_baseline(&g, &updated, err);
    if (out && rc == 0) {
        *out = (gate_result){.checks = g.cs, .count = g.n, .failed = g.failed,
                             .failed_absolute = g.failed_absolute,
                             .regression_skipped =
                                 has_regression_limits(g.gates, g.ngates) && !g.have_base,
                             .baseline_other_plan = g.base_replaced_other_plan,
                             .baseline_updated = updated};
        g.cs = NULL;
    }
    for (int gi = 0; g.gates && gi < g.ngates; gi++)
        free(g.gates[gi].limits);
    free(g.gates);
    free(g.cs);
    sweep_plan_destroy(g.plan);
    cJSON_Delete(groot);
    cJSON_Delete(g.res);
    cJSON_Delete(g.base);
    return rc != 0 ? -1 : g.failed ? 1 : 0;
}
