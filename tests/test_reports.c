/* The plain-C half of reports/, with no sweep run and no renderer linked
 * (this program links ssaoval_reports alone: were reports/ to call GL or
 * Embree, it would not link). Gate arithmetic, the Pareto front, the budget
 * table, seed averaging and plan expansion, each against hand-worked
 * answers. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "gate.h"
#include "jsonout.h"
#include "report_model.h"
#include "ssao_desc.h"
#include "scene_writer.h"
#include "sweep.h"

static gate_check eval(gate_kind k, double limit, double rel, double sig, double v, double base,
                       double noise)
{
    gate_check c = {0};
    gate_evaluate(&c, k, "rmse", limit, rel, sig, v, base, noise);
    return c;
}

static void test_gate_arithmetic(void)
{
    /* max / min: at the limit passes, beyond it fails. */
    CHECK(eval(GATE_MAX, 0.2, 0, 0, 0.2, NAN, 0).pass, "value == max passes");
    CHECK(!eval(GATE_MAX, 0.2, 0, 0, nextafter(0.2, 1), NAN, 0).pass, "value just above max fails");
    gate_check c = eval(GATE_MAX, 0.2, 0, 0, 0.15, NAN, 0);
    CHECK(c.pass && fabs(c.margin - 0.05) < 1e-15, "max margin = limit - value (%g)", c.margin);
    CHECK(eval(GATE_MIN, 0.9, 0, 0, 0.9, NAN, 0).pass, "value == min passes");
    CHECK(!eval(GATE_MIN, 0.9, 0, 0, 0.89, NAN, 0).pass, "value below min fails");
    /* Missing values never pass; +inf passes a minimum only (PSNR of
     * identical images), -inf a maximum only. */
    CHECK(!eval(GATE_MAX, 0.2, 0, 0, NAN, NAN, 0).pass, "NaN against max fails");
    CHECK(!eval(GATE_MIN, 0.2, 0, 0, NAN, NAN, 0).pass, "NaN against min fails");
    CHECK(eval(GATE_MIN, 30, 0, 0, INFINITY, NAN, 0).pass, "+inf passes a minimum");
    CHECK(!eval(GATE_MAX, 30, 0, 0, INFINITY, NAN, 0).pass, "+inf fails a maximum");

    /* Regression: allowance max(relative |base|, sigmas noise). */
    c = eval(GATE_REGRESSION, 0, 0.1, 3, 0.11, 0.1, 0.001);
    CHECK(fabs(c.limit - 0.11) < 1e-15 && c.pass, "relative allowance 10%% of 0.1: limit %g", c.limit);
    c = eval(GATE_REGRESSION, 0, 0.01, 3, 0.1045, 0.1, 0.002);
    CHECK(fabs(c.limit - 0.106) < 1e-15 && c.pass, "noise allowance 3 x 0.002 wins: limit %g", c.limit);
    CHECK(!eval(GATE_REGRESSION, 0, 0.01, 3, 0.1061, 0.1, 0.002).pass, "beyond the noise allowance fails");
    CHECK(eval(GATE_REGRESSION, 0, 0.1, 0, 0.05, 0.1, 0).pass, "an improvement passes a regression check");
    /* Binary-exact numbers, so that "at the limit" is exactly at it. */
    c = eval(GATE_REGRESSION, 0, 0.5, 0, 0.375, 0.25, 0);
    CHECK(c.pass && c.margin == 0, "exactly at the regression limit passes (margin %g)", c.margin);
    CHECK(!eval(GATE_REGRESSION, 0, 0.5, 0, nextafter(0.375, 1), 0.25, 0).pass,
          "just above the regression limit fails");
    /* Stable: the same allowance both ways. */
    c = eval(GATE_STABLE, 0, 0.25, 0, 0.375, 0.5, 0);
    CHECK(c.pass && c.value == 0.125 && c.margin == 0, "stable: a drop exactly at the allowance passes (value %g)", c.value);
    CHECK(eval(GATE_STABLE, 0, 0.25, 0, 0.625, 0.5, 0).pass, "stable: a rise exactly at the allowance passes");
    CHECK(!eval(GATE_STABLE, 0, 0.25, 0, 0.37, 0.5, 0).pass, "stable: a drop beyond the allowance fails");
    CHECK(!eval(GATE_STABLE, 0, 0.25, 0, 0.63, 0.5, 0).pass, "stable: a rise beyond the allowance fails");
    CHECK(!eval(GATE_REGRESSION, 0, 0.1, 0, 0.1, NAN, 0).pass, "no baseline value: fails, never passes");

    /* Each metric's direction: higher-is-better metrics regress by falling,
     * a signed error by moving away from 0; a count has no regression. */
    gate_check h = {0};
    gate_evaluate(&h, GATE_REGRESSION, "psnr", 0, 0.001, 0, 29.9, 30, 0);
    CHECK(!h.pass, "psnr falling 0.33%% fails a 0.1%% regression (limit %g)", h.limit);
    gate_evaluate(&h, GATE_REGRESSION, "psnr", 0, 0.001, 0, 31, 30, 0);
    CHECK(h.pass, "psnr rising passes a regression check");
    gate_evaluate(&h, GATE_REGRESSION, "psnr", 0, 0.001, 0, INFINITY, 30, 0);
    CHECK(h.pass, "psnr rising to +inf (identical images) passes");
    gate_evaluate(&h, GATE_REGRESSION, "psnr", 0, 0.001, 0, 40, INFINITY, 0);
    CHECK(!h.pass, "a baseline of +inf psnr is held only by +inf");
    gate_evaluate(&h, GATE_REGRESSION, "ssim", 0, 0.01, 0, 0.9, 0.95, 0);
    CHECK(!h.pass, "ssim falling fails");
    gate_evaluate(&h, GATE_REGRESSION, "ssim", 0, 0.01, 0, 0.99, 0.95, 0);
    CHECK(h.pass, "ssim rising passes");
    gate_evaluate(&h, GATE_REGRESSION, "bias", 0, 0.1, 0, -0.05, 0.02, 0);
    CHECK(!h.pass, "a bias moving from +0.02 to -0.05 fails");
    gate_evaluate(&h, GATE_REGRESSION, "bias", 0, 0.1, 0, -0.01, -0.02, 0);
    CHECK(h.pass, "a bias moving towards 0 passes");
    gate_evaluate(&h, GATE_STABLE, "ssim", 0, 0.01, 0, 0.99, 0.95, 0);
    CHECK(!h.pass, "stable is two-sided whatever the direction");
    CHECK(gate_metric_direction("psnr") == METRIC_HIGHER && gate_metric_direction("rmse") == METRIC_LOWER &&
              gate_metric_direction("method_bias") == METRIC_ZERO &&
              gate_metric_direction("frame_seconds") == METRIC_LOWER &&
              gate_metric_direction("valid_pixels") == METRIC_NONE,
          "the directions come from the metric tables");
}

static sweep_point pt(int kernel, int converged, double radius_scale)
{
    sweep_point p = sweep_design_point(1);
    p.kernel = kernel, p.converged = converged, p.radius_scale = radius_scale;
    return p;
}

static void test_pareto_and_budgets(void)
{
    sweep_point p[6] = {pt(8, 0, 1), pt(20, 0, 1), pt(64, 0, 1), pt(512, 0, 1), pt(1024, 1, 1),
                        pt(20, 0, 2)};
    /* (time, error): 8 (1, 0.30), 20 (2, 0.20), 64 (4, 0.25: beaten by 20),
     * 512 (8, 0.10), a NaN row, and one as fast and as good as 20 (a tie on
     * both: neither beats the other). */
    report_row r[6] = {{.pt = &p[0], .seconds = 1, .err = 0.30}, {.pt = &p[1], .seconds = 2, .err = 0.20},
                       {.pt = &p[2], .seconds = 4, .err = 0.25}, {.pt = &p[3], .seconds = 8, .err = 0.10},
                       {.pt = &p[4], .seconds = 3, .err = NAN}, {.pt = &p[5], .seconds = 2, .err = 0.20}};
    for (int i = 0; i < 6; i++)
        report_row_spread(&r[i]);
    report_mark_pareto(r, 6);
    int want[6] = {1, 1, 0, 1, 0, 1}, bad = 0;
    for (int i = 0; i < 6; i++)
        bad += r[i].pareto != want[i];
    CHECK(bad == 0, "Pareto front: %d rows marked wrong", bad);
    /* Budgets: the least error within the time; the converged point and
     * another radius never compete. */
    r[4].err = 0.0; /* a converged yardstick with the least error of all */
    report_pick b = report_budget_pick(r, 6, NULL, 2.2);
    CHECK(b.best == &r[1] && b.nties == 0, "budget 2.2 s: kernel 20 (got %d)", b.best ? b.best->pt->kernel : -1);
    b = report_budget_pick(r, 6, NULL, 100.0);
    CHECK(b.best == &r[3], "budget 100: kernel 512, not the converged point (got %d)", b.best ? b.best->pt->kernel : -1);
    CHECK(report_budget_pick(r, 6, NULL, 0.5).best == NULL, "budget 0.5: nothing fits");
    /* Within budget with confidence: 2 s with a 5% floor is not within 2 s. */
    b = report_budget_pick(r, 6, NULL, 2.0);
    CHECK(b.best == &r[0], "budget 2 s: kernel 20's 2 s is not within it with confidence (got %d)",
          b.best ? b.best->pt->kernel : -1);
    CHECK(!report_candidate(&p[4]) && !report_candidate(&p[5]) && report_candidate(&p[0]),
          "candidates: not converged, the scene's radius");
}

/* Ties: times within their intervals, errors within their uncertainty. */
static void test_ties(void)
{
    sweep_point p[8];
    for (int i = 0; i < 8; i++) {
        p[i] = pt(8 + i, 0, 1);
        snprintf(p[i].id, sizeof p[i].id, "s%d", i);
    }
    report_row r[8] = {
        /* 0, 1: the same cost (fetches, passes), 1 better in error with
         * confidence: 1 beats 0, whatever their noisy times say. */
        {.pt = &p[0], .seconds = 1.00, .err = 0.20, .fetches = 38}, {.pt = &p[1], .seconds = 1.02, .err = 0.10, .fetches = 38},
        /* 2, 3: errors tied (0.0001 apart, uncertainty 0.001), 2 twice as
         * fast: 2 beats 3. */
        {.pt = &p[2], .seconds = 3.0, .err = 0.0900, .err_u = 0.001, .fetches = 40},
        {.pt = &p[3], .seconds = 6.0, .err = 0.0901, .err_u = 0.001, .fetches = 80},
        /* 4, 5: times tied (another cost), 5 better in error and faster by
         * the point values: 5 might still be the slower, so 4 stays, as a
         * tie; interval from the rounds wider than the floor. */
        {.pt = &p[4], .seconds = 10.0, .err = 0.050, .t_lo = 9.0, .t_hi = 11.0, .fetches = 60},
        {.pt = &p[5], .seconds = 9.8, .err = 0.040, .t_lo = 9.0, .t_hi = 11.0, .fetches = 70},
        /* 6, 7: for the budget: the default (2 s) and one at 1.8 s whose
         * interval reaches 2.1 s. */
        {.pt = &p[6], .seconds = 2.0, .err = 0.15, .t_lo = 1.9, .t_hi = 2.1, .fetches = 90},
        {.pt = &p[7], .seconds = 1.8, .err = 0.12, .t_lo = 1.7, .t_hi = 2.1, .fetches = 95}};
    for (int i = 0; i < 8; i++)
        report_row_spread(&r[i]);
    CHECK(report_time_cmp(&r[0], &r[1]) == 0 && report_err_cmp(&r[1], &r[0]) < 0, "0, 1: time tie, error apart");
    CHECK(report_err_cmp(&r[2], &r[3]) == 0 && report_time_cmp(&r[2], &r[3]) < 0, "2, 3: error tie, time apart");
    report_mark_pareto(r, 8);
    CHECK(r[0].pareto == 0 && r[1].pareto == 1, "the same cost and a better error beats (%d %d)", r[0].pareto,
          r[1].pareto);
    CHECK(r[3].pareto == 0, "a tie in error and a faster time beats (%d)", r[3].pareto);
    CHECK(r[4].pareto == 2 && r[5].pareto == 1, "a tie in time is no confident win: on the front as a tie (%d %d)",
          r[4].pareto, r[5].pareto);
    /* The default fits 1x exactly; 7 (1.8 s, up to 2.1 s) does not fit 1x
     * of the default (down to 1.9 s) with confidence, and fits 2x. */
    report_pick b = report_budget_pick(r + 6, 2, &r[6], 1.0);
    CHECK(b.best == &r[6] && b.nties == 1 && b.ties[0] == &r[7],
          "1x: the default itself, the better one that might fit its tie (got %s, %d ties)",
          b.best ? b.best->pt->id : "none", b.nties);
    b = report_budget_pick(r + 7, 1, &r[6], 1.0);
    CHECK(!b.best && b.nties == 1, "none fits for sure: no pick, the one that might fit listed");
    b = report_budget_pick(r + 6, 2, &r[6], 2.0);
    CHECK(b.best == &r[7], "2x: the better one (got %s)", b.best ? b.best->pt->id : "none");
    /* Ties in a budget: errors within the uncertainty; the pick is the one
     * with fewer fetches whatever the times or the order. */
    report_row t[3] = {{.pt = &p[0], .seconds = 1.0, .err = 0.100, .err_u = 0.01, .fetches = 30},
                       {.pt = &p[1], .seconds = 1.1, .err = 0.101, .err_u = 0.01, .fetches = 20},
                       {.pt = &p[2], .seconds = 0.5, .err = 0.300, .fetches = 5}};
    for (int i = 0; i < 3; i++)
        report_row_spread(&t[i]);
    b = report_budget_pick(t, 3, NULL, 10);
    CHECK(b.best == &t[1] && b.nties == 1 && b.ties[0] == &t[0],
          "tied errors: the fewest fetches picked, the other listed (got %s, %d ties)",
          b.best ? b.best->pt->id : "none", b.nties);
    report_row u[3] = {t[1], t[0], t[2]};
    report_pick b2 = report_budget_pick(u, 3, NULL, 10);
    CHECK(b2.best && strcmp(b2.best->pt->id, b.best->pt->id) == 0, "the pick does not depend on the order");
}

/* Ties beyond the listed ones: the best errors are listed first, so that
 * a far better setting whose time only might fit is never unlisted. */
static void test_ties_best_first(void)
{
    enum { N = REPORT_MAX_TIES + 4 };
    sweep_point p[N];
    report_row r[N];
    for (int i = 0; i < N; i++) {
        p[i] = pt(8 + i, 0, 1);
        snprintf(p[i].id, sizeof p[i].id, "s%02d", i);
        r[i] = (report_row){.pt = &p[i], .err = 0.30 - 0.002 * i, .seconds = 1.0, .t_lo = 0.5,
                            .t_hi = 2.0, .fetches = 10};
    }
    report_pick b = report_budget_pick(r, N, NULL, 1.0); /* every time within the spread of it */
    int sorted = 1;
    for (int k = 1; k < b.nties; k++)
        sorted &= b.ties[k - 1]->err <= b.ties[k]->err;
    CHECK(!b.best && b.nties == REPORT_MAX_TIES && b.more_ties == N - REPORT_MAX_TIES &&
              b.ties[0] == &r[N - 1] && sorted,
          "ties: the best errors listed, in order (%d listed, %d more, first %s)", b.nties,
          b.more_ties, b.nties ? b.ties[0]->pt->id : "-");
}

static void test_seed_averaging(void)
{
    sweep_point a = pt(20, 0, 1), b = pt(20, 0, 1), c = pt(8, 0, 1);
    a.is_default = 1;
    b.seed = 5, b.first_seed = 0;
    report_row rows[3];
    report_scene s = {.rows = rows};
    report_scene_add(&s, &(report_row){.pt = &a, .err = 0.10, .seconds = 1.0, .rmse = 0.10});
    report_scene_add(&s, &(report_row){.pt = &c, .err = 0.30, .seconds = 0.5, .rmse = 0.30});
    report_scene_add(&s, &(report_row){.pt = &b, .err = 0.14, .seconds = 3.0, .rmse = 0.14});
    report_scene_finish(&s);
    CHECK(s.n == 2 && s.seeds == 2, "two settings, one of two seeds (n %d, seeds %d)", s.n, s.seeds);
    CHECK(fabs(rows[0].err - 0.12) < 1e-12 && fabs(rows[0].seconds - 2.0) < 1e-12,
          "the mean over seeds: err %g, seconds %g", rows[0].err, rows[0].seconds);
    /* sd of {0.10, 0.14} = 0.02 * sqrt(2) */
    CHECK(fabs(rows[0].err_sd - 0.02 * sqrt(2.0)) < 1e-12, "the spread over seeds: %g", rows[0].err_sd);
    /* One seed of a random kernel: the method's typical spread stands in,
     * unmeasured, and the uncertainty holds it. */
    double typ = SSAO_METHODS[SSAO_METHOD_SSAO].seed_spread;
    CHECK(rows[1].spread == SWEEP_SPREAD_TYPICAL && fabs(rows[1].err_sd - typ * 0.30) < 1e-12 &&
              fabs(rows[1].err_u - typ * 0.30) < 1e-12 && s.unmeasured == 1,
          "one seed: the typical spread, unmeasured (sd %g, u %g, unmeasured %d)", rows[1].err_sd,
          rows[1].err_u, s.unmeasured);
    CHECK(rows[0].spread == SWEEP_SPREAD_MEASURED &&
              fabs(rows[0].err_u - rows[0].err_sd / sqrt(2.0)) < 1e-12,
          "two seeds: measured, the mean's standard error (u %g)", rows[0].err_u);
    CHECK(s.best == 0 && s.def == 0, "best and default: the kernel 20 row (best %d, def %d)", s.best, s.def);
    /* HBAO with the noise off: every seed draws the same image, spread 0. */
    sweep_point h = sweep_method_point(SSAO_METHOD_HBAO, 1);
    h.noise = -1;
    report_row hr[1];
    report_scene hs = {.rows = hr};
    report_scene_add(&hs, &(report_row){.pt = &h, .err = 0.2, .seconds = 1.0, .rmse = 0.2});
    report_scene_finish(&hs);
    CHECK(hr[0].spread == SWEEP_SPREAD_NONE && hr[0].err_sd == 0 && hr[0].err_u == 0 &&
              hs.unmeasured == 0, "no random kernel, no noise: spread 0 (%g)", hr[0].err_sd);
}

static sweep_plan *plan_of(const char *json);

/* Without ssao.seed, seeds 1 to SWEEP_DEFAULT_SEEDS: every setting the
 * seed decides once per seed, the others (HBAO without noise) once. */
static void test_default_seeds(void)
{
    char json[1024];
    snprintf(json, sizeof json,
             "{\"size\": [32, 18], \"scenes\": [{\"file\": \"%s/corner.gltf\"}], \"ssao\": "
             "{\"method\": [\"ssao\", \"hbao\"], \"kernel\": [8], \"noise\": [\"off\"], "
             "\"blur\": [\"off\"], \"hbao\": {\"noise\": [4, \"off\"]}}}", SSAOVAL_SCENES_DIR);
    sweep_plan *p = plan_of(json);
    if (!p)
        return;
    /* Absent, the seeds are raced: the race's cap of them planned. */
    CHECK(p->race && p->seed_count == SWEEP_RACE_CAP && p->seeds[0] == 1 && p->seeds[7] == 8,
          "raced, seeds 1 to %d planned (got %d, race %d)", SWEEP_RACE_CAP, p->seed_count, p->race);
    int ssao = 0, hbao_noise = 0, hbao_flat = 0, why_ok = 1;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        if (q->converged)
            continue;
        const char *why = NULL;
        int seeded = sweep_point_seeded(p, q, NULL, &why);
        if (q->method == SSAO_METHOD_SSAO)
            ssao++, why_ok &= seeded && strstr(why, "kernel") != NULL;
        else if (q->noise > 0)
            hbao_noise++, why_ok &= seeded && strstr(why, "rotation noise") != NULL;
        else
            hbao_flat++, why_ok &= !seeded && strstr(why, "same image") != NULL;
    }
    /* ssao: kernel 8 and the design default, each per seed. */
    CHECK(ssao == 16 && hbao_noise == 8 && hbao_flat == 1 && why_ok,
          "per seed where the seed decides: ssao %d (want 16), hbao with noise %d (8), without %d (1)",
          ssao, hbao_noise, hbao_flat);
    sweep_plan_destroy(p);
}

static sweep_plan *plan_of(const char *json)
{
    char path[512];
    snprintf(path, sizeof path, "%s/sweep.json", check_tmpdir());
    FILE *f = fopen(path, "w");
    fputs(json, f);
    fclose(f);
    ao_error err = {0};
    sweep_plan *p = sweep_load(path, &err);
    CHECK(p != NULL, "sweep_load: %s", err.msg);
    return p;
}

static sweep_plan *plan_of_file(const char *path)
{
    ao_error err = {0};
    sweep_plan *p = sweep_load(path, &err);
    CHECK(p != NULL, "sweep_load %s: %s", path, err.msg);
    return p;
}

static int count(const sweep_plan *p, int scene, int converged)
{
    int n = 0;
    for (int i = 0; i < p->point_count; i++)
        n += p->points[i].scene == scene && p->points[i].converged == converged;
    return n;
}

static void test_plan_expansion(void)
{
    char json[2048];
    /* Grid kernel x noise x blur (3 x 2 x 2 = 12, the design point among
     * them), then bias and range check varied alone from the design (2 new
     * each), radius 0.5 and 1 (1 new point); the open plane declares no
     * noise or blur, so its grid is the kernels alone. Every setting's
     * converged twin keeps what is not a sample count: one twin per radius,
     * bias and range check (the design's at radius 0.5 and 1, bias 0 and
     * 0.1, range check hard and off: 6). */
    snprintf(json, sizeof json,
             "{\"size\": [32, 18], \"scenes\": [{\"file\": \"%s/corner.gltf\"}, "
             "{\"file\": \"%s/open_plane.gltf\"}], \"ssao\": {\"seed\": 1, \"kernel\": [8, 20, 64], "
             "\"noise\": [4, \"off\"], \"blur\": [4, \"off\"], \"bias\": [0, 0.025, 0.1], "
             "\"range_check\": [\"smooth\", \"hard\", \"off\"], \"radius_scale\": [0.5, 1]}}",
             SSAOVAL_SCENES_DIR, SSAOVAL_SCENES_DIR);
    sweep_plan *p = plan_of(json);
    if (!p)
        return;
    CHECK(count(p, 0, 1) == 6 && count(p, 1, 1) == 6, "a converged twin per radius, bias and "
          "range check (%d, %d)", count(p, 0, 1), count(p, 1, 1));
    /* Each setting's twin is in the plan, with its bias and range check. */
    int twins_ok = 1;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        int t = sweep_point_twin_index(p, q);
        const ssao_method_info *mi = ssao_method_get(q->method);
        twins_ok &= t >= 0 && p->points[t].converged && p->points[t].radius_scale == q->radius_scale;
        for (int k = 0; t >= 0 && k < mi->param_count; k++)
            if (mi->param[k].converged == 0)
                twins_ok &= p->points[t].params[k] == q->params[k];
    }
    CHECK(twins_ok, "every point's twin is planned and holds its non-sample settings");
    CHECK(count(p, 0, 0) == 12 + 2 + 2 + 1, "corner: %d settings, want 17", count(p, 0, 0));
    CHECK(count(p, 1, 0) == 3 + 2 + 2 + 1, "open plane: %d settings, want 8", count(p, 1, 0));
    CHECK(p->points[0].converged && p->points[1].converged, "converged points first");
    const sweep_point D = sweep_design_point(1);
    int defaults = 0, off_grid_bad = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        defaults += q->is_default;
        /* A point off the grid moves one axis alone from the design. */
        /* The design's settings by its table: kernel, range check, bias. */
        int moved = (q->params[2] != D.params[2]) + (q->params[1] != D.params[1]) +
                    (q->radius_scale != D.radius_scale);
        int on_grid = q->params[0] != D.params[0] || q->noise != D.noise || q->blur != D.blur;
        off_grid_bad += !q->converged && (moved > 1 || (moved && on_grid));
    }
    CHECK(defaults == 2, "one design default per scene (%d)", defaults);
    CHECK(off_grid_bad == 0, "%d points move more than one axis off the grid", off_grid_bad);
    ssao_desc r = ssao_desc_resolve((ssao_desc){0});
    CHECK(D.params[0] == ssao_desc_kernel(&r) && D.noise == r.noise_size && D.blur == r.blur_size &&
          D.params[2] == ssao_desc_get(&r, "bias", -1) &&
          D.params[1] == ssao_desc_get(&r, "range_check", -1) && D.params[2] == 0.025,
          "the design point is the renderer's resolved zero desc");
    sweep_plan_destroy(p);

    /* Seeds: every setting once per seed, the converged points once. */
    snprintf(json, sizeof json,
             "{\"scenes\": [{\"file\": \"%s/corner.gltf\"}], \"ssao\": {\"kernel\": [8, 20], "
             "\"noise\": [4], \"blur\": [4], \"seed\": [1, 2, 3]}}", SSAOVAL_SCENES_DIR);
    p = plan_of(json);
    if (!p)
        return;
    CHECK(count(p, 0, 1) == 1 && count(p, 0, 0) == 2 * 3, "seeds: %d converged, %d settings",
          count(p, 0, 1), count(p, 0, 0));
    sweep_plan_destroy(p);
}

/* The method table is the sweep's: a method's block takes its settings'
 * keys, the id carries each setting's tag, the converged twin its table's
 * sample counts (Alchemy AO, added as one entry, included). */
static void test_method_table(void)
{
    char json[1024];
    snprintf(json, sizeof json,
             "{\"size\": [32, 18], \"scenes\": [{\"file\": \"%s/corner.gltf\", "
             "\"params\": [\"samples\", \"sigma\"]}], "
             "\"ssao\": {\"seed\": 1, \"kernel\": [20], \"noise\": [4], \"blur\": [4], "
             "\"method\": [\"alchemy\"], \"alchemy\": {\"samples\": [8, 16], \"sigma\": [1, 2]}}}",
             SSAOVAL_SCENES_DIR);
    sweep_plan *p = plan_of(json);
    if (!p)
        return;
    const ssao_method_info *mi = ssao_method_get(SSAO_METHOD_ALCHEMY);
    int ids = 0, conv = 0, sigma2 = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        CHECK(q->method == SSAO_METHOD_ALCHEMY, "%s: method %d", q->id, (int)q->method);
        if (q->converged) {
            conv++;
            /* sigma is held: a twin per sigma, named by it where it is not
             * the default. */
            int def = q->params[1] == mi->param[1].def;
            CHECK(q->params[0] == mi->param[0].converged && q->noise < 0 && q->blur < 0 &&
                      (def || q->params[1] == 2),
                  "converged twin: %g samples, sigma %g", q->params[0], q->params[1]);
            CHECK(strcmp(q->id, def ? "alchemy-converged-rs1" : "alchemy-converged-rs1-sg2") == 0,
                  "converged id %s", q->id);
        } else {
            ids += strncmp(q->id, "alchemy-sa", 10) == 0 && strstr(q->id, "-sg") &&
                   strstr(q->id, "-be") && strstr(q->id, "-ka");
            sigma2 += q->params[1] == 2;
        }
        ao_error e = {0};
        ssao_desc d = ssao_desc_resolve(sweep_point_desc(q));
        CHECK(ssao_desc_check(&d, &e) == 0, "%s: %s", q->id, e.msg);
    }
    /* Samples 8, 12 (the default) and 16 in the grid; sigma 2 alone. */
    CHECK(conv == 2 && ids == p->point_count - 2 && sigma2 == 1,
          "%d points: %d converged, %d ids with every tag, %d at sigma 2", p->point_count, conv,
          ids, sigma2);
    CHECK(p->point_count == 2 + 3 + 1, "points: %d, want 6", p->point_count);
    sweep_plan_destroy(p);
}

/* "method": each estimator's points from its own lists, its own converged
 * point per radius, one radius list for all; the design's SSAO points keep
 * their ids. Bad method settings are refused with the key named. */
static void test_methods_axis(void)
{
    char json[2048];
    snprintf(json, sizeof json,
             "{\"size\": [32, 18], \"scenes\": [{\"file\": \"%s/corner.gltf\"}], "
             "\"ssao\": {\"seed\": 1, \"kernel\": [8, 20], \"noise\": [4], \"blur\": [4], "
             "\"radius_scale\": [0.5, 1], \"method\": [\"ssao\", \"hbao\", \"gtao\"], "
             "\"hbao\": {\"directions\": [4, 8], \"steps\": [2, 4], \"angle_bias\": [0.1, 0.3]}, "
             "\"gtao\": {\"slices\": [2, 4], \"steps\": [4], \"falloff\": [0.615, 1]}}}",
             SSAOVAL_SCENES_DIR);
    sweep_plan *p = plan_of(json);
    if (!p)
        return;
    int conv[SSAO_METHOD_COUNT] = {0}, set[SSAO_METHOD_COUNT] = {0}, bad = 0, ssao_ids = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        (q->converged ? conv : set)[q->method]++;
        /* Each point is a valid desc of its method. */
        ao_error e = {0};
        ssao_desc d = ssao_desc_resolve(sweep_point_desc(q));
        bad += ssao_desc_check(&d, &e) != 0;
        const char *mn = ssao_method_name(q->method);
        if (q->method == SSAO_METHOD_SSAO)
            ssao_ids += q->id[0] == 'k' || strncmp(q->id, "converged-", 10) == 0;
        else
            bad += strncmp(q->id, mn, strlen(mn)) != 0;
    }
    CHECK(bad == 0, "%d points are not valid descs of their method, or lack its name", bad);
    /* A twin per radius, and per angle bias (HBAO) and falloff (GTAO): those
     * are held, not sample counts. */
    CHECK(conv[0] == 2 && conv[1] == 3 && conv[2] == 3, "a converged twin per method, radius "
          "and held setting (%d %d %d)", conv[0], conv[1], conv[2]);
    /* SSAO: kernels 8, 20 and radius 0.5 alone. HBAO: directions x steps
     * (4), angle bias 0.3 and radius 0.5 alone. GTAO: slices (2), falloff 1
     * and radius 0.5 alone. */
    CHECK(set[0] == 3 && set[1] == 6 && set[2] == 4, "settings per method: %d %d %d, want 3 6 4",
          set[0], set[1], set[2]);
    CHECK(ssao_ids == conv[0] + set[0], "the design's SSAO keeps its ids");
    int defaults = 0;
    for (int i = 0; i < p->point_count; i++)
        defaults += p->points[i].is_default && p->points[i].method == SSAO_METHOD_SSAO;
    CHECK(defaults == 1, "one design default (the design's SSAO): %d", defaults);
    sweep_plan_destroy(p);

    /* Without "method", the design's SSAO alone, as before. */
    snprintf(json, sizeof json,
             "{\"scenes\": [{\"file\": \"%s/corner.gltf\"}], \"ssao\": {\"kernel\": [8, 20]}}",
             SSAOVAL_SCENES_DIR);
    p = plan_of(json);
    int others = 0;
    for (int i = 0; p && i < p->point_count; i++)
        others += p->points[i].method != SSAO_METHOD_SSAO;
    CHECK(p && others == 0 && p->method_count == 1, "no method list: SSAO alone (%d others)",
          others);
    sweep_plan_destroy(p);

    /* Refused, each with the file and the key. */
    static const struct { const char *ssao; const char *needle; } bad_files[] = {
        {"\"method\": [\"ssao\", \"vxao\"]", "ssao.method[1]: expected"},
        {"\"method\": [\"hbao\", \"hbao\"]", "ssao.method[1]: hbao is listed twice"},
        {"\"hbao\": {\"directions\": [4]}", "ssao.hbao: settings of a method that ssao.method"},
        {"\"method\": [\"gtao\"], \"gtao\": {\"directions\": [4]}", "ssao.gtao.directions: unknown"},
        {"\"method\": [\"gtao\"], \"gtao\": {\"slices\": [0]}", "ssao.gtao.slices[0]"},
        {"\"method\": [\"hbao\"], \"hbao\": {\"angle_bias\": [2]}", "ssao.hbao.angle_bias[0]"},
        {"\"method\": [\"hbao\"], \"hbao\": {\"grid\": [\"kernel\"]}", "ssao.hbao.grid[0]: not one of"},
        {"\"method\": [\"alchemy\"], \"alchemy\": {\"samples\": [2000]}", "ssao.alchemy.samples[0]"},
        {"\"method\": [\"alchemy\"], \"alchemy\": {\"slices\": [4]}", "ssao.alchemy.slices: unknown"}};
    for (size_t k = 0; k < sizeof bad_files / sizeof *bad_files; k++) {
        char path[512];
        snprintf(path, sizeof path, "%s/bad-method.json", check_tmpdir());
        FILE *f = fopen(path, "w");
        fprintf(f, "{\"scenes\": [{\"file\": \"%s/corner.gltf\"}], \"ssao\": {%s}}",
                SSAOVAL_SCENES_DIR, bad_files[k].ssao);
        fclose(f);
        ao_error err = {0};
        sweep_plan *bp = sweep_load(path, &err);
        CHECK(!bp && err.code == AO_ERR_INPUT && strstr(err.msg, bad_files[k].needle) &&
                  strstr(err.msg, path),
              "'%s': want '%s', got '%s'", bad_files[k].ssao, bad_files[k].needle, err.msg);
        sweep_plan_destroy(bp);
    }
}

static int same_points(const sweep_plan *a, const sweep_plan *b)
{
    if (a->point_count != b->point_count)
        return 0;
    for (int i = 0; i < a->point_count; i++)
        if (strcmp(a->points[i].id, b->points[i].id) != 0 ||
            !sweep_same_settings(&a->points[i], &b->points[i], 1))
            return 0;
    return 1;
}

/* A researcher's own scene: no extras, no camera. */
static const char *plain_scene(void)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/plain.gltf", check_tmpdir());
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_box(&m, (double[]){-20, 0, -20}, (double[]){20, 6, 20}, 1);
    scene_writer_node(w, "hall", scene_writer_mesh(w, "hall", &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
    ao_error err = {0};
    CHECK(scene_writer_write(w, path, 0, &err) == 0, "write: %s", err.msg);
    scene_writer_destroy(w);
    return path;
}

static void test_real_scene_declarations(void)
{
    char json[4096];
    /* No ssao block: the default sweep's grid, the same as default.json's
     * ssao block, point for point. */
    char def[512];
    snprintf(def, sizeof def, "%s/../../reports/sweeps/default.json", SSAOVAL_SCENES_DIR);
    ao_error err = {0};
    cJSON *dj = jsonout_read(def, FS_MAX_CONFIG, &err);
    CHECK(dj != NULL, "default.json: %s", err.msg);
    char *block = dj ? cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(dj, "ssao")) : NULL;
    snprintf(json, sizeof json, "{\"scenes\": [{\"file\": \"%s/corner.gltf\"}], \"ssao\": %s}",
             SSAOVAL_SCENES_DIR, block ? block : "{}");
    sweep_plan *full = plan_of(json);
    snprintf(json, sizeof json, "{\"scenes\": [{\"file\": \"%s/corner.gltf\"}]}", SSAOVAL_SCENES_DIR);
    sweep_plan *bare = plan_of(json);
    CHECK(bare && full && same_points(bare, full) && bare->point_count > 20,
          "no ssao block: the default grid's %d points (got %d)", full ? full->point_count : -1,
          bare ? bare->point_count : -1);
    /* The default sweep itself loads, real scenes and their views included. */
    sweep_plan *main_job = plan_of_file(def);
    int views = 0, paths = 0;
    for (int i = 0; main_job && i < main_job->scene_count; i++)
        views += main_job->scenes[i].view[0] != 0 && !main_job->scenes[i].frames,
        paths += main_job->scenes[i].frames == 24;
    CHECK(main_job && views == 4, "default.json: %d real views (want haus and engine, two each)", views);
    CHECK(main_job && paths == 1, "default.json: %d paths of 24 frames (want the room's walk)", paths);
    sweep_plan_destroy(main_job);
    cJSON_free(block);
    cJSON_Delete(dj);
    sweep_plan_destroy(bare);
    sweep_plan_destroy(full);

    const char *plain = plain_scene();
    /* Without a radius anywhere: refused, naming the keys to add. */
    snprintf(json, sizeof json, "{\"scenes\": [{\"file\": \"%s\"}], \"ssao\": {\"kernel\": [8]}}", plain);
    char path[512];
    snprintf(path, sizeof path, "%s/sweep.json", check_tmpdir());
    FILE *f = fopen(path, "w");
    fputs(json, f);
    fclose(f);
    ao_error e2 = {0};
    sweep_plan *p = sweep_load(path, &e2);
    CHECK(!p && strstr(e2.msg, "scenes[0]") && strstr(e2.msg, "radius_fraction"),
          "no radius: refused, naming the keys (%s)", e2.msg);
    sweep_plan_destroy(p);

    /* Views (a pose, a camera-less scene), a radius fraction of the
     * diagonal, and declarations that narrow what is swept and measured. */
    snprintf(json, sizeof json,
             "{\"size\": [32, 18], \"scenes\": [{\"file\": \"%s\", \"name\": \"hall\", "
             "\"radius_fraction\": 0.01, \"params\": [\"kernel\"], \"metrics\": [\"rmse\", \"bias\"], "
             "\"measures\": \"crease\", \"description\": \"a hall\", \"views\": ["
             "{\"name\": \"corner\", \"look_from\": [15, 2, 15], \"look_at\": [19, 0.5, 19]}, "
             "{\"name\": \"floor\", \"look_from\": [0, 3, 0], \"look_at\": [5, 0, 5], \"yfov\": 50}]}], "
             "\"ssao\": {\"seed\": 1, \"kernel\": [8, 20], \"noise\": [4, \"off\"], \"blur\": [4]}}", plain);
    p = plan_of(json);
    if (p) {
        CHECK(p->scene_count == 2 && strcmp(p->scenes[0].name, "hall-corner") == 0 &&
              strcmp(p->scenes[1].name, "hall-floor") == 0, "a row set per view (%d: %s)",
              p->scene_count, p->scene_count ? p->scenes[0].name : "-");
        CHECK(p->scene_count == 2 && strcmp(p->scenes[0].camera_world, p->scenes[1].camera_world) != 0,
              "each view its own camera");
        double diag = sqrt(40.0 * 40 + 6.0 * 6 + 40.0 * 40);
        CHECK(fabs(p->scenes[0].ao_radius - 0.01 * diag) < 1e-9, "radius_fraction: %g of %g",
              p->scenes[0].ao_radius, diag);
        CHECK(strcmp(p->scenes[0].metrics, "rmse,bias") == 0 && strcmp(p->scenes[0].measures, "crease") == 0 &&
              strcmp(p->scenes[0].description, "a hall") == 0, "declarations kept: %s / %s",
              p->scenes[0].metrics, p->scenes[0].measures);
        /* params ["kernel"]: noise stays at the design's, so 2 kernels. */
        CHECK(count(p, 0, 0) == 2, "params [kernel]: %d settings, want 2", count(p, 0, 0));
        sweep_plan_destroy(p);
    }
    /* A glTF camera as a number, and a bad metric name. */
    snprintf(json, sizeof json, "{\"scenes\": [{\"file\": \"%s/room.gltf\", \"camera\": 0}], "
             "\"ssao\": {\"seed\": 1, \"kernel\": [8]}}", SSAOVAL_SCENES_DIR);
    p = plan_of(json);
    CHECK(p && strcmp(p->scenes[0].camera, "0") == 0, "camera 0 as a number");
    sweep_plan_destroy(p);
    snprintf(json, sizeof json, "{\"scenes\": [{\"file\": \"%s/room.gltf\", \"metrics\": [\"rmse\", \"rsme\"]}]}",
             SSAOVAL_SCENES_DIR);
    f = fopen(path, "w");
    fputs(json, f);
    fclose(f);
    ao_error e3 = {0};
    p = sweep_load(path, &e3);
    CHECK(!p && strstr(e3.msg, "scenes[0].metrics[1]"), "a misspelt metric is named: %s", e3.msg);
    sweep_plan_destroy(p);
}

/* A path view: the motion axes are swept there alone, a tile drawn anew
 * with the rotation off is one point, the twins have neither, and
 * plan.json keeps the path and the motion settings (a plan without them,
 * every plan before paths, reads them off). */
static void test_path_views(void)
{
    char json[4096], path[512];
    snprintf(path, sizeof path, "%s/walk.json", check_tmpdir());
    FILE *f = fopen(path, "w");
    fputs("{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1.6, 2.3], \"look_at\": [0, 1, 0]},"
          " {\"t\": 1, \"look_from\": [0.5, 1.6, 2.3], \"look_at\": [0, 1, 0]}], \"frames\": 4, \"fps\": 3}", f);
    fclose(f);
    snprintf(json, sizeof json,
             "{\"scenes\": [{\"file\": \"%s/room.gltf\", \"params\": [\"noise\", \"noise_per_frame\", \"accumulate\"],"
             " \"views\": [{\"name\": \"walk\", \"path\": \"%s\"}, {\"name\": \"still\", \"look_from\": [0, 1.6, 2.3],"
             " \"look_at\": [0, 1, 0]}]}], \"ssao\": {\"kernel\": [20], \"noise\": [4, \"off\"], \"blur\": [4],"
             " \"noise_per_frame\": [false, true], \"accumulate\": [\"off\", 0.25], \"grid\": [\"noise\","
             " \"noise_per_frame\", \"accumulate\"], \"seed\": 1}}", SSAOVAL_SCENES_DIR, path);
    sweep_plan *p = plan_of(json);
    if (!p)
        return;
    /* walk: noise 4 x npf x acc (4) + noise off x acc (2, npf folded) + a
     * twin; still: noise 4 and off, and a twin. */
    int walk[2] = {0}, still[2] = {0}, motion_on_still = 0, npf_off = 0, twin_motion = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        int *n = p->scenes[q->scene].frames ? walk : still;
        n[q->converged]++;
        motion_on_still += !p->scenes[q->scene].frames && (q->accumulate > 0 || q->noise_per_frame);
        npf_off += q->noise < 0 && q->noise_per_frame;
        twin_motion += q->converged && (q->accumulate > 0 || q->noise_per_frame);
    }
    CHECK(p->scenes[0].frames == 4 && p->scenes[1].frames == 0 && strstr(p->scenes[0].pose, "from=0.5,"),
          "the path view: 4 frames, the last frame's pose (%s)", p->scenes[0].pose);
    CHECK(walk[0] == 6 && walk[1] == 1 && still[0] == 2 && still[1] == 1,
          "points: walk %d + %d twins, still %d + %d (want 6 + 1, 2 + 1)", walk[0], walk[1], still[0], still[1]);
    CHECK(!motion_on_still && !npf_off && !twin_motion, "motion settings where they mean nothing: %d %d %d",
          motion_on_still, npf_off, twin_motion);
    int acc_id = 0;
    for (int i = 0; i < p->point_count; i++)
        acc_id += strcmp(p->points[i].id, "k20-rs1-n4-b4-npf-acc0.25-smooth-d0.025") == 0;
    CHECK(acc_id == 1, "the ids say the motion settings");
    ao_error err = {0};
    CHECK(sweep_write_plan(p, check_tmpdir(), &err) == 0, "plan.json: %s", err.msg);
    sweep_plan *back = sweep_load_plan(check_tmpdir(), &err);
    char what[512] = "";
    CHECK(back && sweep_plan_joinable(p, back, SWEEP_JOIN_SAME, what, sizeof what) == 0 &&
              strcmp(back->scenes[0].path_json, p->scenes[0].path_json) == 0 && back->scenes[0].frames == 4,
          "plan.json round trip: %s %s", err.msg, what);
    for (int i = 0; back && i < p->point_count; i++)
        if (back->points[i].accumulate != p->points[i].accumulate ||
            back->points[i].noise_per_frame != p->points[i].noise_per_frame) {
            CHECK(0, "plan.json lost %s's motion settings", p->points[i].id);
            break;
        }
    /* Another path is another plan. */
    if (back) {
        back->scenes[0].path_json[2] ^= 1;
        CHECK(sweep_plan_joinable(p, back, SWEEP_JOIN_BASELINE, what, sizeof what) != 0 &&
                  strstr(what, "camera path"), "a changed path joins: %s", what);
    }
    sweep_plan_destroy(back);
    sweep_plan_destroy(p);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_path_views();
    test_gate_arithmetic();
    test_pareto_and_budgets();
    test_ties();
    test_seed_averaging();
    test_default_seeds();
    test_ties_best_first();
    test_plan_expansion();
    test_methods_axis();
    test_method_table();
    test_real_scene_declarations();
    return check_finish();
}
