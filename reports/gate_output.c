/* gate_output: what a gate run leaves for people and CI: the failures'
 * heatmaps, JUnit XML and the Markdown summary. */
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

void gate_failure_heatmap(const char *dir, const sweep_plan *p, const cJSON *row, check *c)
{
    char out[1400];
    ao_error e = {0};
    /* The point and its view's reference, from the results folder alone
     * (never a path the row names): sweep_point_image, sweep_view_reference. */
    const sweep_point *q = NULL;
    for (int i = 0; !q && i < p->point_count; i++)
        if (strcmp(p->points[i].id, c->id) == 0 && strcmp(p->scenes[p->points[i].scene].name, c->scene) == 0)
            q = &p->points[i];
    image *img = q ? sweep_point_image(dir, p, q, ".exr", &e) : NULL;
    image *ref = img ? sweep_view_reference(dir, p, q->scene, &e) : NULL;
    if (!q)
        snprintf(e.msg, sizeof e.msg, "%s/%s is not in plan.json", c->scene, c->id);
    if (img && ref) {
        char an[64], sn[64];
        rtao_channels_of(ref, jsonout_num(cJSON_GetObjectItemCaseSensitive(row, ROW_SETTINGS), "radius"),
                         an, sn);
        metric_images in = metric_images_of(img, NULL, ref, an);
        snprintf(out, sizeof out, "%s/gate", dir);
        snprintf(c->note, sizeof c->note, "heatmap unavailable");
        if (in.test && in.ref && fs_mkdirs_real(dir, out, &e) == 0) {
            snprintf(out, sizeof out, "%s/gate/%s-%s-heat.png", dir, c->scene, c->id);
            double range = jsonout_num(cJSON_GetObjectItemCaseSensitive(row, ROW_METRICS), "max_abs");
            if (metric_write_heatmap(&in, range, out, &e) == 0)
                snprintf(c->note, sizeof c->note, "heatmap: %s", out);
        }
    } else {
        snprintf(c->note, sizeof c->note, "heatmap unavailable: %s", e.msg);
    }
    image_destroy(img);
    image_destroy(ref);
}

/* A check's value, limit and margin as text ("n/a" when missing). */
static void check_numbers(const check *c, char v[32], char l[32], char m[32])
{
    snprintf(v, 32, "n/a"), snprintf(l, 32, "n/a"), snprintf(m, 32, "n/a");
    if (!isnan(c->value))
        snprintf(v, 32, "%.6g", c->value);
    if (!isnan(c->limit))
        snprintf(l, 32, "%.6g", c->limit);
    if (!isnan(c->margin))
        snprintf(m, 32, "%+.6g", c->margin);
}

/* The smallest change a regression or stable check fails on, as text
 * ("0.0031 (4.2%)"); "" for a max or min. */
static void detect_text(const check *c, double base, char out[48])
{
    out[0] = '\0';
    if (!isfinite(c->detect))
        return;
    if (isfinite(base) && fabs(base) > 0)
        snprintf(out, 48, "%.3g (%.1f%%)", c->detect, 100 * c->detect / fabs(base));
    else
        snprintf(out, 48, "%.3g", c->detect);
}

/* Seconds as JUnit's schema takes them: digits and a point. */
static void seconds_text(double s, char out[32])
{
    snprintf(out, 32, "%.6f", isfinite(s) && s > 0 ? s : 0.0);
}

/* The time of the run the checks judge: each point's once. */
static double points_seconds(const check *cs, int n)
{
    double t = 0;
    for (int i = 0; i < n; i++) {
        int seen = 0;
        for (int k = 0; k < i && !seen; k++)
            seen = strcmp(cs[k].scene, cs[i].scene) == 0 && strcmp(cs[k].id, cs[i].id) == 0;
        if (!seen)
            t += cs[i].seconds;
    }
    return t;
}

/* A failure's heatmap, from its note ("heatmap: PATH"); NULL when none. */
static const char *heatmap_of(const check *c)
{
    return strncmp(c->note, "heatmap: ", 9) == 0 ? c->note + 9 : NULL;
}

static const char *const CHECK_KINDS[] = {[GATE_MAX] = "max", [GATE_MIN] = "min",
                                          [GATE_REGRESSION] = "regression",
                                          [GATE_STABLE] = "stable"};

static const char *check_kind(const check *c)
{
    return strcmp(c->what, "measured") == 0 ? "measured" : CHECK_KINDS[c->kind];
}

int gate_skipped_of(const check *cs, int n)
{
    int skipped = 0;
    for (int i = 0; i < n; i++)
        skipped += cs[i].skipped;
    return skipped;
}

/* JUnit as Jenkins (the xunit plugin's junit-10 schema), GitLab and GitHub
 * read it: every attribute the schema requires (errors included), and a
 * failure's text that says it all, since some viewers show only the body
 * (GitLab drops the message attribute). */
int gate_write_junit(const char *path, const check *cs, int n, int failed, ao_error *err)
{
    char tmp[1500];
    FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
    if (!f)
        return -1;
    int skipped = gate_skipped_of(cs, n);
    char total[32];
    seconds_text(points_seconds(cs, n), total);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    fprintf(f, "<testsuites name=\"ssaoval gate\" tests=\"%d\" failures=\"%d\" errors=\"0\" "
               "time=\"%s\">\n<testsuite name=\"ssaoval gate\" tests=\"%d\" failures=\"%d\" "
               "errors=\"0\" skipped=\"%d\" time=\"%s\">\n", n, failed, total, n, failed, skipped,
            total);
    /* Names that stay the same from run to run and baseline to baseline
     * (gate, scene, point, metric and kind: no value), so that a CI's test
     * history follows each check; the values go in the messages. */
    for (int i = 0; i < n; i++) {
        const check *c = &cs[i];
        fputs("  <testcase classname=\"", f);
        esc_html(f, c->gate);
        fputs(".", f);
        esc_html(f, c->scene);
        fputs("\" name=\"", f);
        esc_html(f, c->id);
        fputs(": ", f);
        esc_html(f, c->metric);
        char secs[32], det[48];
        seconds_text(c->seconds, secs);
        detect_text(c, c->base, det);
        /* The point's own render time: a CI's slowest-tests view shows
         * where the gated run's time went. */
        fprintf(f, " %s\" time=\"%s\">", check_kind(c), secs);
        if (c->skipped) {
            fputs("<skipped message=\"", f);
            esc_html(f, c->note);
            fputs("\"/>", f);
        } else if (!c->pass) {
            char v[32], l[32], m[32];
            check_numbers(c, v, l, m);
            char point[sizeof c->scene + sizeof c->id + 1];
            snprintf(point, sizeof point, "%s/%s", c->scene, c->id);
            fprintf(f, "<failure type=\"%s\" message=\"", check_kind(c));
            esc_html(f, point);
            fputs(": ", f);
            esc_html(f, c->metric);
            fprintf(f, " %s: value %s, limit %s, margin %s\">", check_kind(c), v, l, m);
            const char *const lines[][2] = {{"gate: ", c->gate}, {"point: ", point},
                                            {"check: ", c->what}, {"value: ", v},
                                            {"limit: ", l},       {"margin: ", m},
                                            {"detects: ", det},   {"", c->note}};
            for (size_t k = 0; k < sizeof lines / sizeof *lines; k++)
                if (lines[k][1][0]) {
                    fputs(lines[k][0], f);
                    esc_html(f, lines[k][1]);
                    fputs("\n", f);
                }
            fputs("</failure>", f);
            /* GitLab shows a test's attachment from its output in this form. */
            if (heatmap_of(c)) {
                fputs("<system-out>[[ATTACHMENT|", f);
                esc_html(f, heatmap_of(c));
                fputs("]]</system-out>", f);
            }
        } else if (det[0]) {
            /* A passing regression check says what it could have caught. */
            fputs("<system-out>detects: ", f);
            esc_html(f, det);
            fputs("</system-out>", f);
        }
        fputs("</testcase>\n", f);
    }
    fputs("</testsuite>\n</testsuites>\n", f);
    return fs_close_commit(f, tmp, path, err);
}

/* A relative path from the summary's folder to a file (a heatmap in the
 * results folder), for an image a CI page or a pull-request comment
 * resolves within the artifact; the path as given where none can be made. */
static void relative_to(const char *summary, const char *file, char *out, size_t size)
{
    char dir[1400];
    snprintf(dir, sizeof dir, "%s", summary);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    if (fs_relative(dir, file, out, size) != 0)
        snprintf(out, size, "%s", file);
}

/* One row of the summary's table. */
static void summary_row(FILE *f, const check *c, const char *summary)
{
    char v[32], l[32], m[32], det[48];
    check_numbers(c, v, l, m);
    detect_text(c, c->base, det);
    const char *cells[] = {c->gate, c->scene, c->id, c->what};
    fputs("| ", f);
    for (int k = 0; k < 4; k++) {
        if (k == 2)
            fputs("/", f);
        else if (k)
            fputs(" | ", f);
        esc_markdown_cell(f, cells[k]);
    }
    fprintf(f, " | %s | %s | %s | %s | ", v, l, m, det[0] ? det : "-");
    const char *heat = heatmap_of(c);
    if (heat) {
        char rel[1400];
        relative_to(summary, heat, rel, sizeof rel);
        fputs("![heatmap](", f);
        esc_url_path(f, rel);
        fputs(")", f);
    } else {
        esc_markdown_cell(f, c->note);
    }
    fputs(" |\n", f);
}

/* A Markdown summary for a CI job's page (GitHub's $GITHUB_STEP_SUMMARY)
 * or a pull-request comment: the totals; then every failed check with its
 * numbers, what it detects and its heatmap as an image (relative to the
 * summary, as the artifact holds both); on a pass, each gate's tightest
 * check: how much headroom the change left. */
int gate_write_summary_md(const char *path, const check *cs, int n, int failed, ao_error *err)
{
    char tmp[1500];
    FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
    if (!f)
        return -1;
    int skipped = gate_skipped_of(cs, n);
    fprintf(f, "### ssaoval gate: %s\n\n%d checks: %d passed, %d failed, %d skipped.\n",
            failed ? "FAIL" : "pass", n, n - failed - skipped, failed, skipped);
    static const char head[] = "\n| gate | point | check | value | limit | margin | detects | note |\n"
                               "|---|---|---|---|---|---|---|---|\n";
    if (failed) {
        fputs(head, f);
        for (int i = 0; i < n; i++)
            if (!cs[i].pass)
                summary_row(f, &cs[i], path);
    } else if (n > skipped) {
        /* Headroom: per gate, the check with the least margin relative to
         * its limit. */
        fputs("\nThe tightest check of each gate (its headroom: the margin):\n", f);
        fputs(head, f);
        for (int i = 0; i < n; i++) {
            if (cs[i].skipped || (i > 0 && strcmp(cs[i].gate, cs[i - 1].gate) == 0))
                continue;
            int best = -1;
            double best_r = HUGE_VAL;
            for (int k = i; k < n && strcmp(cs[k].gate, cs[i].gate) == 0; k++) {
                double r = cs[k].margin / fmax(fabs(cs[k].limit), 1e-12);
                if (!cs[k].skipped && isfinite(r) && r < best_r)
                    best_r = r, best = k;
            }
            if (best >= 0)
                summary_row(f, &cs[best], path);
        }
    }
    return fs_close_commit(f, tmp, path, err);
}
