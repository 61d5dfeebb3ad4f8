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
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    fprintf(f, "<testsuites name=\"ssaoval gate\" tests=\"%d\" failures=\"%d\" errors=\"0\" "
               "time=\"0\">\n<testsuite name=\"ssaoval gate\" tests=\"%d\" failures=\"%d\" "
               "errors=\"0\" skipped=\"%d\" time=\"0\">\n", n, failed, n, failed, skipped);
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
        fprintf(f, " %s\" time=\"0\">", check_kind(c));
        if (c->skipped) {
            fputs("<skipped message=\"", f);
            esc_html(f, c->note);
            fputs("\"/>", f);
        } else if (!c->pass) {
            char v[32], l[32], m[32];
            check_numbers(c, v, l, m);
            fprintf(f, "<failure type=\"%s\" message=\"", check_kind(c));
            esc_html(f, c->metric);
            fprintf(f, " %s: value %s, limit %s, margin %s\">", check_kind(c), v, l, m);
            char point[sizeof c->scene + sizeof c->id + 1];
            snprintf(point, sizeof point, "%s/%s", c->scene, c->id);
            const char *const lines[][2] = {{"gate: ", c->gate}, {"point: ", point},
                                            {"check: ", c->what}, {"value: ", v},
                                            {"limit: ", l},       {"margin: ", m},
                                            {"", c->note}};
            for (size_t k = 0; k < sizeof lines / sizeof *lines; k++)
                if (lines[k][1][0]) {
                    fputs(lines[k][0], f);
                    esc_html(f, lines[k][1]);
                    fputs("\n", f);
                }
            fputs("</failure>", f);
        }
        fputs("</testcase>\n", f);
    }
    fputs("</testsuite>\n</testsuites>\n", f);
    return fs_close_commit(f, tmp, path, err);
}

/* A Markdown summary for a CI job's page (GitHub's $GITHUB_STEP_SUMMARY):
 * the totals, then every failed check with its numbers. */
int gate_write_summary_md(const char *path, const check *cs, int n, int failed, ao_error *err)
{
    char tmp[1500];
    FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
    if (!f)
        return -1;
    int skipped = gate_skipped_of(cs, n);
    fprintf(f, "### ssaoval gate: %s\n\n%d checks: %d passed, %d failed, %d skipped.\n",
            failed ? "FAIL" : "pass", n, n - failed - skipped, failed, skipped);
    if (failed) {
        fputs("\n| gate | point | check | value | limit | margin | note |\n"
              "|---|---|---|---|---|---|---|\n", f);
        for (int i = 0; i < n; i++) {
            const check *c = &cs[i];
            if (c->pass)
                continue;
            char v[32], l[32], m[32];
            check_numbers(c, v, l, m);
            const char *cells[] = {c->gate, c->scene, c->id, c->what, c->note};
            fputs("| ", f);
            for (int k = 0; k < 5; k++) {
                if (k == 2)
                    fputs("/", f);
                else if (k)
                    fputs(" | ", f);
                esc_markdown_cell(f, cells[k]);
                if (k == 3)
                    fprintf(f, " | %s | %s | %s", v, l, m);
            }
            fputs(" |\n", f);
        }
    }
    return fs_close_commit(f, tmp, path, err);
}
