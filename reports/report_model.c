/* report_model: the report's numbers, from plan.json and results.json. */
#include "report_model.h"
#include "result_keys.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "jsonout.h"
#include "strlist.h"

const double REPORT_BUDGETS[REPORT_NBUDGETS] = {0.5, 1.0, 2.0, 8.0};

const char *report_seeds_note(int unmeasured)
{
    static char text[512];
    if (!unmeasured)
        return "every setting whose image the seed decides was measured over its seeds: ties "
               "hold their spread (the mean's standard error) and the reference's noise";
    int n = snprintf(text, sizeof text, "the seed's spread is unmeasured (one seed): ties hold "
                     "each method's typical spread in its place (");
    for (int m = 0; m < SSAO_METHOD_COUNT && n > 0 && (size_t)n < sizeof text; m++)
        n += snprintf(text + n, sizeof text - (size_t)n, "%s%s %.1f%%", m ? ", " : "",
                      SSAO_METHODS[m].name, 100 * SSAO_METHODS[m].seed_spread);
    if (n > 0 && (size_t)n < sizeof text)
        snprintf(text + n, sizeof text - (size_t)n,
                 " of its error; reports/README.md, \"Seeds\"), so that no pick rests on a "
                 "difference another seed would undo; list seeds in ssao.seed (or leave it out: "
                 "%d) to measure it", SWEEP_DEFAULT_SEEDS);
    return text;
}

int report_candidate(const sweep_point *q)
{
    return !q->converged && q->radius_scale == 1.0;
}

void report_row_spread(report_row *r)
{
    double lo = r->t_lo > 0 ? r->t_lo : r->seconds, hi = r->t_hi > 0 ? r->t_hi : r->seconds;
    r->t_lo = fmin(lo, r->seconds * (1 - REPORT_TIME_TIE));
    r->t_hi = fmax(hi, r->seconds * (1 + REPORT_TIME_TIE));
}

int report_time_cmp(const report_row *a, const report_row *b)
{
    return a->t_hi < b->t_lo ? -1 : b->t_hi < a->t_lo ? 1 : 0;
}

int report_err_cmp(const report_row *a, const report_row *b)
{
    double u = 2 * sqrt(a->err_u * a->err_u + b->err_u * b->err_u);
    return a->err + u < b->err ? -1 : b->err + u < a->err ? 1 : 0;
}

static int comparable(const report_row *r)
{
    return isfinite(r->err) && isfinite(r->seconds);
}

/* Two settings that read as many textures in the same passes cost the same
 * by construction (kernel variants of bias, radius, range check): their
 * times are equal, whatever the noise says. */
static int same_cost(const report_row *a, const report_row *b)
{
    return a->fetches > 0 && a->fetches == b->fetches && a->pt->method == b->pt->method &&
           a->pt->renderer == 0 && b->pt->renderer == 0 && (a->pt->blur < 0) == (b->pt->blur < 0);
}

/* Whether two rows' times are of one clock (a row of unknown clock is of
 * the built-in renderer's, as results before clocks were recorded). */
int report_same_clock(const report_row *a, const report_row *b)
{
    const char *x = a->clock ? a->clock : "", *y = b->clock ? b->clock : "";
    return strcmp(x, y) == 0 || !x[0] || !y[0];
}

/* k beats i with confidence: no slower for sure (faster beyond the spread,
 * or the same cost) and no worse in error, better in one of them. Times
 * of two clocks are not compared: each clock has its own front. */
static int beats(const report_row *k, const report_row *i)
{
    if (!report_same_clock(k, i))
        return 0;
    int t = report_time_cmp(k, i), e = report_err_cmp(k, i);
    if (same_cost(k, i))
        return e < 0;
    return t < 0 && e <= 0;
}

void report_mark_pareto(report_row *r, int n)
{
    for (int i = 0; i < n; i++) {
        r[i].pareto = comparable(&r[i]);
        for (int k = 0; k < n && r[i].pareto; k++) {
            if (k == i || !comparable(&r[k]))
                continue;
            if (beats(&r[k], &r[i]))
                r[i].pareto = 0;
            else if (report_same_clock(&r[k], &r[i]) && report_time_cmp(&r[k], &r[i]) <= 0 && report_err_cmp(&r[k], &r[i]) <= 0 &&
                     (r[k].seconds < r[i].seconds || r[k].err < r[i].err))
                r[i].pareto = 2; /* no worse within the spread, better by a point value: a tie */
        }
    }
}

/* Deterministic among ties: fewer fetches, then the id. */
static int tie_order(const report_row *a, const report_row *b)
{
    if (a->fetches != b->fetches)
        return a->fetches < b->fetches ? -1 : 1;
    return strcmp(a->pt->id, b->pt->id);
}

/* Whether a row's time fits budget x the default's: 1 with confidence, 0
 * for sure not, -1 within the spread of it. */
static int fits_budget(const report_row *r, const report_row *def, double budget)
{
    if (def && !report_same_clock(r, def))
        return 0; /* another clock's time is no multiple of the default's */
    if (!def)
        return r->t_hi <= budget ? 1 : r->t_lo > budget ? 0 : -1;
    if (r == def) /* the default against itself is exactly 1x */
        return budget >= 1;
    return r->t_hi <= budget * def->t_lo ? 1 : r->t_lo > budget * def->t_hi ? 0 : -1;
}

report_pick report_budget_pick(const report_row *rows, int n, const report_row *def, double budget)
{
    report_pick pk = {0};
    const report_row *least = NULL;
    int *fits = calloc((size_t)(n > 0 ? n : 1), sizeof *fits);
    if (!fits)
        return pk;
    for (int i = 0; i < n; i++) {
        const report_row *r = &rows[i];
        fits[i] = report_candidate(r->pt) && isfinite(r->err) && isfinite(r->seconds)
                      ? fits_budget(r, def, budget) : 0;
        if (fits[i] == 1 && (!least || r->err < least->err))
            least = r;
    }
    /* The pick: among the settings that fit with confidence, those whose
     * error cannot be told from the least, by tie_order. */
    for (int i = 0; least && i < n; i++)
        if (fits[i] == 1 && report_err_cmp(&rows[i], least) == 0 && (!pk.best || tie_order(&rows[i], pk.best) < 0))
            pk.best = &rows[i];
    /* Its ties: the others among those, and the settings that might fit
     * (the budget within their spread) and are as good or better (all of
     * them when none fits for sure); the best errors first, so that the
     * ones listed are those a quieter run would pick (a setting far better
     * whose time only might fit is never left among the unlisted). */
    for (int i = 0; i < n; i++) {
        int tie = &rows[i] != pk.best &&
                  ((fits[i] == 1 && least && report_err_cmp(&rows[i], least) == 0) ||
                   (fits[i] == -1 && (!least || report_err_cmp(&rows[i], least) <= 0)));
        if (!tie)
            continue;
        const report_row *r = &rows[i];
        if (pk.nties == REPORT_MAX_TIES) {
            pk.more_ties++;
            const report_row *worst = pk.ties[REPORT_MAX_TIES - 1];
            if (!(r->err < worst->err || (r->err == worst->err && tie_order(r, worst) < 0)))
                continue;
            pk.nties--; /* the worst listed gives way */
        }
        int k = pk.nties++;
        while (k > 0 && (pk.ties[k - 1]->err > r->err ||
                         (pk.ties[k - 1]->err == r->err && tie_order(pk.ties[k - 1], r) > 0))) {
            pk.ties[k] = pk.ties[k - 1];
            k--;
        }
        pk.ties[k] = r;
    }
    free(fits);
    return pk;
}

void report_scene_add(report_scene *s, const report_row *v)
{
    report_row *r = NULL;
    for (int k = 0; !v->pt->first_seed && k < s->n && !r; k++)
        if (sweep_same_settings(s->rows[k].pt, v->pt, 0))
            r = &s->rows[k];
    if (!r) {
        s->rows[s->n] = *v;
        s->rows[s->n].n = 1;
        s->rows[s->n].err2 = v->err * v->err;
        s->n++;
        return;
    }
    r->n++, r->err += v->err, r->err2 += v->err * v->err, r->rmse += v->rmse;
    r->banding += v->banding, r->noise += v->noise, r->sampling += v->sampling;
    r->seconds += v->seconds, r->t_lo += v->t_lo, r->t_hi += v->t_hi;
    r->err_u = fmax(r->err_u, v->err_u);
}

void report_scene_finish(report_scene *s)
{
    s->def = s->best = -1;
    for (int i = 0; i < s->n; i++) {
        report_row *r = &s->rows[i];
        double c = r->n;
        r->err /= c, r->rmse /= c, r->banding /= c, r->noise /= c, r->sampling /= c;
        r->seconds /= c, r->t_lo /= c, r->t_hi /= c;
        r->err_sd = r->n > 1 ? sqrt(fmax(0.0, (r->err2 / c - r->err * r->err) * c / (c - 1)))
                             : NAN;
        /* The mean over seeds carries their spread / sqrt(seeds); the
         * reference's noise is each seed's (err_u while adding). One seed
         * of a setting the seed decides: the method's typical spread,
         * unmeasured, so that no pick rests on a difference it covers. */
        double typical;
        r->spread = sweep_setting_spread(r->plan, r->pt, r->n, &typical, NULL);
        if (r->spread == SWEEP_SPREAD_TYPICAL)
            r->err_sd = typical * fabs(r->err), s->unmeasured += report_candidate(r->pt);
        else if (r->spread == SWEEP_SPREAD_NONE)
            r->err_sd = 0;
        if (r->spread != SWEEP_SPREAD_NONE && isfinite(r->err_sd))
            r->err_u = sqrt(r->err_u * r->err_u + r->err_sd * r->err_sd / c);
        report_row_spread(r);
        if (r->n > s->seeds)
            s->seeds = r->n;
    }
    /* The settings the panels plot: candidates (not the converged yardstick). */
    s->banding_zero = s->has_banding;
    for (int i = 0; i < s->n; i++)
        if (report_candidate(s->rows[i].pt))
            s->banding_zero &= !(s->rows[i].banding != 0); /* NaN (unscored): none found either */
    /* The Pareto front among the settings: the converged point is a
     * yardstick, not a candidate, so it sits out (err NaN) meanwhile. */
    double *keep = malloc((size_t)(s->n > 0 ? s->n : 1) * sizeof *keep);
    for (int i = 0; keep && i < s->n; i++) {
        keep[i] = s->rows[i].err;
        if (!report_candidate(s->rows[i].pt))
            s->rows[i].err = NAN;
    }
    report_mark_pareto(s->rows, s->n);
    for (int i = 0; keep && i < s->n; i++) {
        s->rows[i].err = keep[i];
        if (s->rows[i].pt->is_default)
            s->def = i;
    }
    /* "Least error" among the settings timed as the default is: another
     * clock (a path tracer's whole-frame render) is not a real-time
     * method's rival, and has its own front. */
    const report_row *def = s->def >= 0 ? &s->rows[s->def] : NULL;
    for (int i = 0; keep && i < s->n; i++) {
        const report_row *r = &s->rows[i];
        if (!report_candidate(r->pt))
            continue;
        if (def && !report_same_clock(r, def)) {
            s->other_clocks++;
            continue;
        }
        if (isfinite(r->err) && (s->best < 0 || r->err < s->rows[s->best].err))
            s->best = i;
    }
    free(keep);
}

/* The rows of scene si from the results. */
static int load_scene(report_model *m, int si, const cJSON *rows_j)
{
    const sweep_plan *p = m->plan;
    report_scene *s = &m->scenes[si];
    s->sc = &p->scenes[si];
    esc_file_stem(s->stem, sizeof s->stem, s->sc->name, si);
    snprintf(s->metric, sizeof s->metric, "rmse");
    if (!strlist_has(s->sc->metrics, "rmse"))
        snprintf(s->metric, sizeof s->metric, "%.*s", (int)strcspn(s->sc->metrics, ","),
                 s->sc->metrics);
    s->has_banding = strlist_has(s->sc->metrics, "banding");
    s->rows = calloc((size_t)(p->point_count ? p->point_count : 1), sizeof *s->rows);
    if (!s->rows)
        return -1;
    for (const cJSON *j = rows_j->child; j; j = j->next) {
        const char *sn = jsonout_str(j, "scene"), *id = jsonout_str(j, "id");
        if (!sn || !id || strcmp(sn, s->sc->name) != 0)
            continue;
        const sweep_point *pt = NULL;
        for (int k = 0; k < p->point_count && !pt; k++)
            if (p->points[k].scene == si && strcmp(p->points[k].id, id) == 0)
                pt = &p->points[k];
        if (!pt)
            continue;
        const cJSON *mj = cJSON_GetObjectItemCaseSensitive(j, "metrics");
        const cJSON *sp = cJSON_GetObjectItemCaseSensitive(j, "error_split");
        report_row v = {.j = j, .pt = pt, .plan = m->plan};
        v.err = jsonout_num(mj, s->metric), v.rmse = jsonout_num(mj, "rmse");
        v.banding = jsonout_num(mj, "banding"), v.noise = jsonout_num(mj, "noise");
        v.method = jsonout_num(sp, "method_rmse"), v.sampling = jsonout_num(sp, "sampling_rmse");
        const cJSON *tj = cJSON_GetObjectItemCaseSensitive(j, "timing");
        v.seconds = jsonout_num(tj, "frame_seconds");
        v.t_lo = jsonout_num(tj, "frame_q1"), v.t_hi = jsonout_num(tj, "frame_q3");
        if (!(v.t_lo <= v.seconds && v.t_hi >= v.seconds)) /* results before the rounds' spread */
            v.t_lo = v.t_hi = v.seconds;
        v.fetches = jsonout_num(j, "fetches_per_pixel");
        v.clock = jsonout_str(tj, "clock");
        /* A mean error over N pixels carries the reference's noise /
         * sqrt(N) (gate.c's allowance); a percentile or SSIM: unknown, 0. */
        double rn = jsonout_num(mj, "ref_noise"), px = jsonout_num(mj, "valid_pixels");
        v.err_u = (strcmp(s->metric, "rmse") == 0 || strcmp(s->metric, "mae") == 0) && rn >= 0 && px > 0
                      ? rn / sqrt(px) : 0;
        report_scene_add(s, &v);
        const char *gl = jsonout_str(j, "gl_renderer");
        if (!m->gl_renderer[0] && gl)
            snprintf(m->gl_renderer, sizeof m->gl_renderer, "%s", gl);
    }
    report_scene_finish(s);
    return 0;
}

/* Over all scenes: each setting's mean error over the scenes that measure
 * rmse and have it, and its mean frame time. */
static int load_all_scenes(report_model *m)
{
    const sweep_plan *p = m->plan;
    m->all = calloc((size_t)(p->point_count ? p->point_count : 1), sizeof *m->all);
    if (!m->all)
        return -1;
    report_row *all = m->all;
    int nall = 0, scenes_rmse = 0;
    for (int si = 0; si < p->scene_count; si++) {
        const report_scene *s = &m->scenes[si];
        if (strcmp(s->metric, "rmse") != 0)
            continue;
        scenes_rmse += s->n > 0;
        for (int i = 0; i < s->n; i++) {
            const report_row *r = &s->rows[i];
            if (!report_candidate(r->pt))
                continue;
            int k = 0;
            while (k < nall && strcmp(all[k].pt->id, r->pt->id) != 0)
                k++;
            /* n counts the scenes here; err_sd NaN: no spread is shown. */
            if (k == nall)
                all[nall++] = (report_row){.pt = r->pt, .plan = r->plan, .err_sd = NAN,
                                           .clock = r->clock};
            all[k].err += r->err, all[k].seconds += r->seconds;
            all[k].t_lo += r->t_lo, all[k].t_hi += r->t_hi, all[k].fetches += r->fetches;
            all[k].err_u += r->err_u * r->err_u;
            all[k].banding += r->banding, all[k].noise += r->noise;
            all[k].n++;
        }
    }
    for (int k = 0; k < nall; k++) {
        double c = all[k].n;
        all[k].err /= c, all[k].seconds /= c, all[k].banding /= c, all[k].noise /= c;
        all[k].t_lo /= c, all[k].t_hi /= c, all[k].fetches /= c;
        all[k].err_u = sqrt(all[k].err_u) / c; /* of a mean of c independent errors */
        if (c < scenes_rmse) /* not on every scene: not comparable */
            all[k].err = NAN;
        if (all[k].pt->is_default)
            m->all_def = &all[k];
    }
    report_mark_pareto(all, nall);
    m->nall = nall;
    return 0;
}

report_model *report_model_load(const char *dir, ao_error *err)
{
    report_model *m = calloc(1, sizeof *m);
    if (!m) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    m->plan = sweep_load_plan(dir, err);
    if (!m->plan) {
        report_model_destroy(m);
        return NULL;
    }
    char path[1400];
    snprintf(path, sizeof path, "%s/results.json", dir);
    m->results = jsonout_read(path, FS_MAX_JSON, err);
    const cJSON *rows_j = cJSON_GetObjectItemCaseSensitive(m->results, RESULTS_ROWS);
    /* Every value in its domain, every row a planned point, once: a report
     * of part of a plan would rank what happens to be there. */
    int missing = 0;
    char first_missing[300] = "";
    if (!m->results || sweep_check_results(m->plan, m->results, path, &missing, first_missing,
                                           sizeof first_missing, err) != 0) {
        report_model_destroy(m);
        return NULL;
    }
    if (missing) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %d of %d planned points are missing (%s%s: an "
                     "unfinished sweep, or one shard): finish it with ssaoval sweep --resume, or "
                     "merge the shards first (ssaoval sweep --merge)", path, missing,
                     m->plan->point_count, first_missing, missing > 3 ? ", ..." : "");
        report_model_destroy(m);
        return NULL;
    }
    /* One renderer and one timing method: times from llvmpipe and from a GPU,
     * or from glFinish and from timer queries, are not one axis. */
    int ri = 0, first = -1;
    for (const cJSON *j = rows_j->child; j; j = j->next, ri++) {
        if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(j, "converged")))
            continue; /* a yardstick: its time is on no front */
        const char *gl = jsonout_str(j, "gl_renderer");
        const char *method = jsonout_str(cJSON_GetObjectItemCaseSensitive(j, "timing"), "method");
        const cJSON *set = cJSON_GetObjectItemCaseSensitive(j, "settings");
        const char *kind = jsonout_str(set, "renderer");
        if (kind && strcmp(kind, "command") == 0) {
            /* A command reports its own time (its "timing"): said beside the
             * GL renderer's, once per renderer, not refused. */
            const char *name = jsonout_str(set, "method");
            char own[200];
            snprintf(own, sizeof own, "%s: %s", name ? name : "?", method ? method : "unknown");
            if (!strstr(m->timed_own, own))
                snprintf(m->timed_own + strlen(m->timed_own),
                         sizeof m->timed_own - strlen(m->timed_own), "%s%s",
                         m->timed_own[0] ? "; " : "", own);
            continue;
        }
        char here[512];
        snprintf(here, sizeof here, "%s, %s", gl ? gl : "unknown renderer",
                 method && method[0] ? method : "glfinish-wall");
        if (first < 0) {
            first = ri;
            snprintf(m->timed_on, sizeof m->timed_on, "%s", here);
        } else if (strcmp(here, m->timed_on) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d]: timed on %s, rows[%d] on %s: one "
                         "Pareto front of times needs one renderer and one timing method "
                         "(report each apart)", path, ri, here, first, m->timed_on);
            report_model_destroy(m);
            return NULL;
        }
    }
    m->scenes = calloc((size_t)m->plan->scene_count, sizeof *m->scenes);
    int rc = m->scenes ? 0 : -1;
    for (int si = 0; rc == 0 && si < m->plan->scene_count; si++)
        rc = load_scene(m, si, rows_j);
    if (rc == 0)
        rc = load_all_scenes(m);
    if (rc != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        report_model_destroy(m);
        return NULL;
    }
    return m;
}

void report_model_destroy(report_model *m)
{
    if (!m)
        return;
    for (int si = 0; m->scenes && si < m->plan->scene_count; si++)
        free(m->scenes[si].rows);
    free(m->scenes);
    free(m->all);
    cJSON_Delete(m->results);
    sweep_plan_destroy(m->plan);
    free(m);
}

/* "k20 n4 b4", "hbao d8x4 n4 b4", "gtao sl4x4 n4 b4": the settings that
 * differ across a scene, short; every method but the design's says its
 * name first. */
void report_short_label(const sweep_plan *p, const sweep_point *q, char *out, size_t size)
{
    char n[8], b[8];
    snprintf(n, sizeof n, q->noise < 0 ? "-" : "%d", q->noise);
    snprintf(b, sizeof b, q->blur < 0 ? "-" : "%d", q->blur);
    const sweep_renderer *own = p ? sweep_point_renderer(p, q) : NULL;
    if (own) {
        /* Its name, then what it was given: a shader's kernel, noise and
         * blur where they are not the design's, every parameter. */
        const sweep_point D = sweep_design_point(0);
        size_t k = (size_t)snprintf(out, size, "%s", own->name);
        if (own->kind == SWEEP_RENDERER_SHADER && (q->kernel != (int)D.params[0] || q->noise != D.noise ||
                                                   q->blur != D.blur))
            k += (size_t)snprintf(out + k, k < size ? size - k : 0, " k%d n%s b%s", q->kernel, n, b);
        if (q->radius_scale != 1.0)
            k += (size_t)snprintf(out + k, k < size ? size - k : 0, " r%gx", q->radius_scale);
        for (int i = 0; i < own->param_count; i++)
            k += (size_t)snprintf(out + k, k < size ? size - k : 0, " %s=%g", own->params[i],
                                  q->params[i]);
        report_motion_label(q, out + (k < size ? k : size), k < size ? size - k : 0);
        return;
    }
    /* A built-in method: its name (not the design's), its early settings
     * as "d8x4", noise and blur, then the radius and each late setting
     * that is not the method's default. */
    const ssao_method_info *mi = ssao_method_get(q->method);
    const sweep_point M = sweep_method_point(q->method, 0);
    size_t k = (size_t)snprintf(out, size, "%s%s", q->method == SSAO_METHOD_SSAO ? "" : mi->name,
                                q->method == SSAO_METHOD_SSAO ? "" : " ");
    for (int i = 0, first = 1; i < mi->param_count; i++)
        if (!mi->param[i].late) {
            char v[40];
            ssao_param_format(&mi->param[i], q->params[i], 0, v, sizeof v);
            k += (size_t)snprintf(out + k, k < size ? size - k : 0, "%s%s", first ? mi->param[i].tag : "x", v);
            first = 0;
        }
    k += (size_t)snprintf(out + k, k < size ? size - k : 0, " n%s b%s", n, b);
    if (q->radius_scale != 1.0)
        k += (size_t)snprintf(out + k, k < size ? size - k : 0, " r%gx", q->radius_scale);
    for (int i = 0; i < mi->param_count; i++)
        if (mi->param[i].late && q->params[i] != M.params[i]) {
            char v[40];
            ssao_param_format(&mi->param[i], q->params[i], 0, v, sizeof v);
            k += (size_t)snprintf(out + k, k < size ? size - k : 0, " %s%s", mi->param[i].tag, v);
        }
    report_motion_label(q, out + (k < size ? k : size), k < size ? size - k : 0);
}

void report_motion_label(const sweep_point *q, char *out, size_t size)
{
    size_t k = 0;
    if (size)
        out[0] = '\0';
    if (q->noise_per_frame)
        k += (size_t)snprintf(out + k, k < size ? size - k : 0, " npf");
    if (q->accumulate > 0)
        snprintf(out + k, k < size ? size - k : 0, " acc%g", q->accumulate);
}

/* "points/SCENE/IDSUFFIX", the scene's name and the id percent-encoded. */
void report_point_url(char *out, size_t size, const char *scene, const char *id,
                      const char *suffix)
{
    char sn[200], in[300];
    esc_url_to(sn, sizeof sn, scene);
    esc_url_to(in, sizeof in, id);
    snprintf(out, size, "points/%s/%s%s", sn, in, suffix);
}

/* "report/STEM-IDSUFFIX": the stem is plain already, the id is encoded. */
void report_file_url(char *out, size_t size, const char *stem, const char *id,
                       const char *suffix)
{
    char in[300];
    esc_url_to(in, sizeof in, id);
    snprintf(out, size, "report/%s-%s%s", stem, in, suffix);
}
