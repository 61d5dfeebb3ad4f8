/* report_split: the report's answer to why a setting is wrong, per view
 * (metrics/README.md, "Why a setting is wrong"): one sentence a researcher
 * can act on, the split of the design default, each method's converged
 * setting and the front as bars of each term's mean square beside the
 * error's own, and maps of the three terms for the design default. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "report_internal.h"
#include "result_keys.h"
#include "sweep.h"

static double split_num(const report_row *r, const char *key)
{
    return jsonout_num(cJSON_GetObjectItemCaseSensitive(r->j, ROW_ERROR_SPLIT), key);
}

/* Is row r a method's converged setting: the twin of its default at the
 * scene's radius? */
static int method_converged(const sweep_plan *p, const report_row *r)
{
    const sweep_point *q = r->pt;
    if (!q->converged || q->radius_scale != 1.0 || q->renderer)
        return 0;
    sweep_point d = sweep_method_point(q->method, p->seeds[0]);
    d.scene = q->scene;
    sweep_point t = sweep_point_twin(p, &d);
    return sweep_same_settings(q, &t, 0);
}

/* The rows the bars show: the design default, each method's converged
 * setting, then the front (at most REPORT_SPLIT_ROWS in all). */
#define REPORT_SPLIT_ROWS 12
static int split_rows(const sweep_plan *p, const report_scene *s, const report_row *out[])
{
    int n = 0;
    if (s->def >= 0)
        out[n++] = &s->rows[s->def];
    for (int i = 0; i < s->n && n < REPORT_SPLIT_ROWS; i++)
        if (method_converged(p, &s->rows[i]))
            out[n++] = &s->rows[i];
    for (int i = 0; i < s->n && n < REPORT_SPLIT_ROWS; i++)
        if (s->rows[i].pareto == 1 && i != s->def)
            out[n++] = &s->rows[i];
    return n;
}

/* The twin's row of r (NULL when absent). */
static const report_row *twin_row(const sweep_plan *p, const report_scene *s, const report_row *r)
{
    int t = sweep_point_twin_index(p, r->pt);
    for (int i = 0; t >= 0 && i < s->n; i++)
        if (s->rows[i].pt == &p->points[t])
            return &s->rows[i];
    return NULL;
}

/* The guard band the split's guarded term was rendered with. */
static double split_guard(const sweep_plan *p)
{
    rtao_desc d = {.ss = p->ref_ss};
    d = rtao_desc_resolve(d);
    rtao_ss_variant vs[RTAO_SS_MAX_VARIANTS];
    int pick[3], n = rtao_ss_variants(&d, vs);
    rtao_ss_split_picks(vs, n, pick);
    return pick[1] >= 0 ? vs[pick[1]].guard_band : 0;
}

/* The view's sentence. */
static void split_sentence(FILE *f, const sweep_plan *p, const report_scene *s)
{
    const report_row *d = s->def >= 0 ? &s->rows[s->def] : NULL;
    if (!d)
        return;
    double scr = split_num(d, "screen_rmse"), scb = split_num(d, "screen_bias");
    const report_row *c = twin_row(p, s, d);
    fputs("<p class=\"split\">", f);
    if (!isfinite(scr)) {
        fprintf(f, "The design default is rmse %.3f here: sampling %.3f, method %.3f (its "
                   "converged twin against the truth). The reference holds no screen-space "
                   "truth: <code>\"reference\": {\"screen_space\": {}}</code> in the sweep file "
                   "splits the method's error into what screen space cannot see and what the "
                   "estimator adds.</p>\n", d->rmse, split_num(d, "sampling_rmse"),
                split_num(d, "method_rmse"));
        return;
    }
    fprintf(f, "The screen-space truth is itself rmse %.3f (bias %+.3f) from the truth here: "
               "what no method that converges to it can remove. The design default is rmse "
               "%.3f", scr, scb, d->rmse);
    if (c)
        fprintf(f, ", its converged setting %.3f", c->rmse);
    fprintf(f, " (sampling %.3f, estimator %.3f).", split_num(d, "sampling_rmse"),
            split_num(d, "estimator_rmse"));
    double g = split_num(d, "screen_guarded_rmse"), l = split_num(d, "screen_layered_rmse");
    if (isfinite(g))
        fprintf(f, " A %g%% guard band takes the screen-space term to %.3f", split_guard(p), g);
    if (isfinite(l))
        fprintf(f, "%s %.3f", isfinite(g) ? ", the guard band and a second layer to"
                                          : " A second layer takes it to", l);
    if (isfinite(g) || isfinite(l))
        fputs(".", f);
    fputs("</p>\n", f);
}

/* One row's bar: the mean squares of sampling, estimator and screen space
 * laid end to end, a tick at the error's own (they overshoot it by the
 * cross terms, often far: the terms are correlated, no budget). */
static void split_bar(FILE *f, const report_row *r, double scale, int y)
{
    const double w = 360;
    double parts[3] = {split_num(r, "sampling_rmse"), split_num(r, "estimator_rmse"),
                       split_num(r, "screen_rmse")};
    static const char *const colour[3] = {"#ee8866", "#4477aa", "#44aa99"};
    if (!isfinite(parts[1])) /* no screen-space truth: sampling and method */
        parts[1] = split_num(r, "method_rmse"), parts[2] = 0;
    double x = 0;
    for (int k = 0; k < 3; k++) {
        double len = isfinite(parts[k]) ? parts[k] * parts[k] * scale * w : 0;
        fprintf(f, "<rect x=\"%.1f\" y=\"%d\" width=\"%.1f\" height=\"12\" fill=\"%s\"/>", 305 + x,
                y, len, colour[k]);
        x += len;
    }
    fprintf(f, "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%d\" y2=\"%d\" stroke=\"black\" "
               "stroke-width=\"2\"/>", 305 + r->rmse * r->rmse * scale * w,
            305 + r->rmse * r->rmse * scale * w, y - 2, y + 14);
}

void report_split_section(FILE *f, const sweep_plan *p, const report_scene *s)
{
    const report_row *rows[REPORT_SPLIT_ROWS];
    int n = split_rows(p, s, rows);
    if (n == 0)
        return;
    split_sentence(f, p, s);
    double most = 0;
    for (int i = 0; i < n; i++) {
        double sum = 0;
        static const char *const keys[3] = {"sampling_rmse", "estimator_rmse", "screen_rmse"};
        for (int k = 0; k < 3; k++) {
            double v = split_num(rows[i], keys[k]);
            if (!isfinite(v) && k == 1)
                v = split_num(rows[i], "method_rmse");
            sum += isfinite(v) && (k < 2 || isfinite(split_num(rows[i], "estimator_rmse"))) ? v * v : 0;
        }
        most = fmax(most, fmax(sum, rows[i]->rmse * rows[i]->rmse));
    }
    if (!(most > 0))
        return;
    int h = 18 * n + 30;
    fprintf(f, "<svg class=\"splitbars\" width=\"920\" height=\"%d\" role=\"img\" "
               "aria-label=\"error split\">", h);
    for (int i = 0; i < n; i++) {
        int y = 8 + 18 * i;
        fprintf(f, "<text x=\"300\" y=\"%d\" text-anchor=\"end\" font-size=\"11\">", y + 10);
        esc_html(f, rows[i]->pt->id);
        fputs("</text>", f);
        split_bar(f, rows[i], 1 / most, y);
        fprintf(f, "<text x=\"672\" y=\"%d\" font-size=\"10\">rmse %.3f, cross %+.0f%%</text>",
                y + 10, rows[i]->rmse, 100 * split_num(rows[i], "cross_share"));
    }
    fprintf(f, "<text x=\"305\" y=\"%d\" font-size=\"10\">mean squares: <tspan "
               "fill=\"#ee8866\">&#9632; sampling</tspan> <tspan fill=\"#4477aa\">&#9632; "
               "estimator (or method)</tspan> <tspan fill=\"#44aa99\">&#9632; screen space</tspan>"
               "; | the error's own (the cross terms are the gap)</text></svg>\n", h - 6);
    /* The numbers behind the bars. */
    fputs("<table class=\"split\"><tr><th>setting</th><th>rmse</th><th>sampling rmse, bias</th>"
          "<th>estimator</th><th>screen space</th><th>off screen</th><th>hidden</th>"
          "<th>shares (sampling, estimator, screen, cross)</th></tr>\n", f);
    for (int i = 0; i < n; i++) {
        const report_row *r = rows[i];
        fputs("<tr><td>", f);
        esc_html(f, r->pt->id);
        fprintf(f, "</td><td>%.4f</td>", r->rmse);
        static const char *const terms[5] = {"sampling", "estimator", "screen", "off_screen",
                                             "hidden"};
        for (int k = 0; k < 5; k++) {
            char a[64], b[64];
            snprintf(a, sizeof a, "%s_rmse", terms[k]);
            snprintf(b, sizeof b, "%s_bias", terms[k]);
            double v = split_num(r, a), bias = split_num(r, b);
            if (isfinite(v))
                fprintf(f, "<td>%.4f, %+.4f</td>", v, bias);
            else
                fputs("<td>&ndash;</td>", f);
        }
        double sh[4] = {split_num(r, "sampling_share"), split_num(r, "estimator_share"),
                        split_num(r, "screen_share"), split_num(r, "cross_share")};
        fputs("<td>", f);
        for (int k = 0; k < 4; k++)
            fprintf(f, isfinite(sh[k]) ? "%s%.0f%%" : "%s&ndash;", k ? ", " : "", 100 * sh[k]);
        fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
}

int report_split_maps(const char *dir, const sweep_plan *p, const report_scene *s,
                      const report_row *r, ao_error *err)
{
    const report_row *c = twin_row(p, s, r);
    char path[1500];
    snprintf(path, sizeof path, "%s/points/%s/%s", dir, s->sc->name, SWEEP_REFERENCE_FILE);
    if (!c || !fs_exists(path))
        return 0; /* nothing to split: the section says so */
    ao_error e = {0};
    image *ref = sweep_view_reference(dir, p, r->pt->scene, &e), *img = NULL, *twin = NULL;
    if (!ref)
        return 0; /* not this plan's: the rows lack the split, and the section says so */
    img = sweep_point_image(dir, p, r->pt, ".exr", err);
    twin = img ? sweep_point_image(dir, p, c->pt, ".exr", err) : NULL;
    size_t n = (size_t)ref->width * ref->height;
    float *maps[METRIC_SPLIT_MAPS] = {0}, *zero = n ? calloc(n, sizeof *zero) : NULL;
    int rc = twin && zero ? 0 : -1;
    for (int k = 0; rc == 0 && k < METRIC_SPLIT_MAPS; k++)
        rc = (maps[k] = malloc(n * sizeof *maps[k])) ? 0 : -1;
    metric_split sp;
    if (rc == 0)
        rc = sweep_point_split(p, r->pt, img, twin, ref, &sp, maps, err);
    static const char *const names[METRIC_SPLIT_MAPS] = {"sampling", "estimator", "screen"};
    double range = 0;
    for (size_t i = 0; rc == 0 && i < n; i++)
        for (int k = 0; k < METRIC_SPLIT_MAPS; k++)
            if (isfinite(maps[k][i]))
                range = fmax(range, fabs(maps[k][i]));
    for (int k = 0; rc == 0 && k < METRIC_SPLIT_MAPS; k++) {
        metric_images in = {.width = ref->width, .height = ref->height, .test = maps[k], .ref = zero};
        snprintf(path, sizeof path, "%s/report/%s-%s-split-%s.png", dir, s->stem, r->pt->id, names[k]);
        rc = metric_write_heatmap(&in, range > 0 ? range : 1, path, err);
    }
    if (rc != 0 && !err->code)
        ao_error_set(err, AO_ERR_INTERNAL, "the split maps of %s: out of memory", r->pt->id);
    for (int k = 0; k < METRIC_SPLIT_MAPS; k++)
        free(maps[k]);
    free(zero);
    image_destroy(ref), image_destroy(img), image_destroy(twin);
    return rc;
}
