/* tune_page: tune.json as a page (tune_page.h). */
#define _GNU_SOURCE /* open_memstream */
#include "tune_page.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "fsutil.h"
#include "jsonout.h"

#define SVG_W 520
#define SVG_H 170
#define SVG_PAD 36

static const cJSON *at(const cJSON *o, const char *a, const char *b)
{
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(o, a);
    return b ? cJSON_GetObjectItemCaseSensitive(x, b) : x;
}

/* "0.0812 ± 0.0021", or "–" where nothing was measured. */
static void mean_cell(FILE *f, const cJSON *m)
{
    double mean = jsonout_num(m, "mean"), se = jsonout_num(m, "stderr");
    if (!isfinite(mean))
        fputs("<td>–</td>", f);
    else if (isfinite(se))
        fprintf(f, se >= 1e-4 ? "<td>%.4f ± %.4f</td>" : "<td>%.4f ± %.1e</td>", mean, se);
    else
        fprintf(f, "<td>%.4f</td>", mean);
}

static void num_cell(FILE *f, double v, const char *fmt)
{
    if (!isfinite(v)) {
        fputs("<td>–</td>", f);
        return;
    }
    fputs("<td>", f);
    fprintf(f, fmt, v);
    fputs("</td>", f);
}

/* The objective per evaluation, the design default's and the grid's best
 * as lines across. */
static void trace_svg(FILE *f, const cJSON *m)
{
    const cJSON *tr = cJSON_GetObjectItemCaseSensitive(m, "trace");
    int n = cJSON_GetArraySize(tr);
    double def = jsonout_num(at(m, "training", "default"), "mean");
    double grid = jsonout_num(at(m, "training", "grid"), "mean");
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const cJSON *x = tr ? tr->child : NULL; x; x = x->next)
        if (cJSON_IsNumber(x))
            lo = fmin(lo, x->valuedouble), hi = fmax(hi, x->valuedouble);
    if (isfinite(def))
        lo = fmin(lo, def), hi = fmax(hi, def);
    if (isfinite(grid))
        lo = fmin(lo, grid), hi = fmax(hi, grid);
    if (n < 1 || !(hi >= lo))
        return;
    if (hi - lo < 1e-12)
        hi = lo + 1e-3, lo -= 1e-3;
    double w = SVG_W - 2 * SVG_PAD, h = SVG_H - 2 * SVG_PAD;
#define X(i) (SVG_PAD + (n > 1 ? w * (i) / (n - 1) : w / 2))
#define Y(v) (SVG_PAD + h * (hi - (v)) / (hi - lo))
    fprintf(f, "<svg width=\"%d\" height=\"%d\" role=\"img\"><title>objective per evaluation</title>\n",
            SVG_W, SVG_H);
    fprintf(f, "<text x=\"4\" y=\"%d\" font-size=\"11\">%.4g</text><text x=\"4\" y=\"%d\" "
               "font-size=\"11\">%.4g</text>\n", SVG_PAD + 4, hi, SVG_H - SVG_PAD + 4, lo);
    fprintf(f, "<text x=\"%d\" y=\"%d\" font-size=\"11\">evaluation 1 to %d</text>\n", SVG_PAD,
            SVG_H - 8, n);
    if (isfinite(def))
        fprintf(f, "<line x1=\"%d\" x2=\"%d\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#888\" "
                   "stroke-dasharray=\"4 3\"><title>design default</title></line>\n",
                SVG_PAD, SVG_W - SVG_PAD, Y(def), Y(def));
    if (isfinite(grid))
        fprintf(f, "<line x1=\"%d\" x2=\"%d\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#c60\" "
                   "stroke-dasharray=\"1 2\"><title>the grid's best</title></line>\n",
                SVG_PAD, SVG_W - SVG_PAD, Y(grid), Y(grid));
    fputs("<polyline fill=\"none\" stroke=\"#036\" points=\"", f);
    int i = 0;
    for (const cJSON *x = tr->child; x; x = x->next, i++)
        if (cJSON_IsNumber(x))
            fprintf(f, "%.1f,%.1f ", X(i), Y(x->valuedouble));
    fputs("\"/>\n", f);
    i = 0;
    for (const cJSON *x = tr->child; x; x = x->next, i++)
        if (cJSON_IsNumber(x))
            fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2.5\" fill=\"#036\"><title>%d: %.5g</title>"
                       "</circle>\n", X(i), Y(x->valuedouble), i + 1, x->valuedouble);
    fputs("</svg>\n", f);
#undef X
#undef Y
}

static void setting_row(FILE *f, const cJSON *m, const char *label, const char *name)
{
    const cJSON *sp = at(m, "split", name);
    fprintf(f, "<tr><th>%s</th>", label);
    mean_cell(f, at(m, "training", name));
    mean_cell(f, at(m, "held_out_seeds", name));
    if (at(m, "held_out_scenes", NULL))
        mean_cell(f, at(m, "held_out_scenes", name));
    num_cell(f, jsonout_num(sp, "fetches_per_pixel"), "%.0f");
    num_cell(f, jsonout_num(sp, "frame_ms"), "%.2f");
    num_cell(f, jsonout_num(sp, "screen_bias"), "%+.4f");
    num_cell(f, jsonout_num(sp, "estimator_bias"), "%+.4f");
    num_cell(f, jsonout_num(sp, "estimator_rmse"), "%.4f");
    const cJSON *flags = cJSON_GetObjectItemCaseSensitive(
        strcmp(name, "tuned") == 0 ? m : cJSON_GetObjectItemCaseSensitive(m, name), "render_flags");
    fputs("<td><code>", f);
    esc_html(f, cJSON_IsString(flags) ? flags->valuestring : "");
    fputs("</code></td></tr>\n", f);
}

static void difference(FILE *f, const cJSON *m, const char *block, const char *key, const char *what)
{
    const cJSON *d = at(m, block, key);
    double mean = jsonout_num(d, "mean"), se = jsonout_num(d, "stderr");
    if (!isfinite(mean))
        return;
    fprintf(f, "<li>%s: %+.4f", what, mean);
    if (isfinite(se) && se > 0)
        fprintf(f, se >= 1e-4 ? " ± %.4f (%.1f standard errors)" : " ± %.1e (%.1f standard errors)", se,
                fabs(mean) / se);
    fputs("</li>\n", f);
}

static void method_section(FILE *f, const cJSON *m)
{
    const char *name = m->string;
    const cJSON *obj = cJSON_GetObjectItemCaseSensitive(m, "objective");
    const char *metric = cJSON_IsString(obj) ? obj->valuestring : "objective";
    fputs("<section><h2>", f);
    esc_html(f, name);
    fputs("</h2>\n<p>", f);
    const cJSON *op = cJSON_GetObjectItemCaseSensitive(m, "optimiser");
    const cJSON *why = cJSON_GetObjectItemCaseSensitive(m, "optimiser_why");
    esc_html(f, cJSON_IsString(op) ? op->valuestring : "");
    fputs(": ", f);
    esc_html(f, cJSON_IsString(why) ? why->valuestring : "");
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(m, "budget");
    const cJSON *kind = cJSON_GetObjectItemCaseSensitive(b, "kind");
    if (cJSON_IsString(kind) && strcmp(kind->valuestring, "none") != 0) {
        fprintf(f, ". Budget: %s at most %g", strcmp(kind->valuestring, "frame_ms") == 0
                                                  ? "frame time (ms)" : "fetches per pixel",
                jsonout_num(b, "value"));
        const cJSON *ck = cJSON_GetObjectItemCaseSensitive(b, "clock");
        if (cJSON_IsString(ck)) {
            fputs(" on the ", f);
            esc_html(f, ck->valuestring);
            fputs(" clock", f);
        }
    }
    fprintf(f, ". %d evaluations, %d of them rendered for the search (%d renders in all with the "
               "held-out checks), %.0f s.</p>\n",
            (int)jsonout_num(m, "evaluations"), (int)jsonout_num(m, "search_renders"),
            (int)jsonout_num(m, "renders"), jsonout_num(m, "seconds"));
    trace_svg(f, m);
    fputs("<table><tr><th></th><th>training ", f);
    esc_html(f, metric);
    fputs("</th><th>held-out seeds</th>", f);
    if (at(m, "held_out_scenes", NULL))
        fputs("<th>held-out scenes</th>", f);
    fputs("<th>fetches/px</th><th>frame ms</th><th>screen-space bias</th><th>estimator bias</th>"
          "<th>estimator rmse</th><th>render flags</th></tr>\n", f);
    setting_row(f, m, "tuned", "tuned");
    setting_row(f, m, "design default", "default");
    if (at(m, "grid", NULL))
        setting_row(f, m, "the grid's best", "grid");
    fputs("</table>\n<ul>\n", f);
    difference(f, m, "held_out_seeds", "tuned_minus_default", "tuned − default, held-out seeds");
    difference(f, m, "held_out_scenes", "tuned_minus_default", "tuned − default, held-out scenes");
    difference(f, m, "held_out_seeds", "tuned_minus_grid", "tuned − the grid's best, held-out seeds");
    difference(f, m, "held_out_scenes", "tuned_minus_grid", "tuned − the grid's best, held-out scenes");
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(m, "grid");
    if (g)
        fprintf(f, "<li>the grid spent %d renders on %s (%d settings compared); the search %.0f%% of "
                   "that</li>\n", (int)jsonout_num(g, "renders"), name,
                (int)jsonout_num(g, "settings_compared"), 100 * jsonout_num(g, "search_share"));
    const cJSON *tr = cJSON_GetObjectItemCaseSensitive(m, "trades");
    if (cJSON_IsString(tr)) {
        fputs("<li>what it trades: ", f);
        esc_html(f, tr->valuestring);
        fputs("</li>\n", f);
    }
    const cJSON *se = cJSON_GetObjectItemCaseSensitive(m, "searched");
    for (const cJSON *s = se ? se->child : NULL; s; s = s->next) {
        const cJSON *k = cJSON_GetObjectItemCaseSensitive(s, "key");
        const cJSON *note = cJSON_GetObjectItemCaseSensitive(s, "note");
        const cJSON *scale = cJSON_GetObjectItemCaseSensitive(s, "scale");
        if (!cJSON_IsString(k))
            continue;
        fputs("<li>", f);
        esc_html(f, k->valuestring);
        fprintf(f, " searched over %g to %g (", jsonout_num(s, "low"), jsonout_num(s, "high"));
        esc_html(f, cJSON_IsString(scale) ? scale->valuestring : "");
        fputs(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "integer")) ? ", rounded" : "", f);
        fputs(")", f);
        if (cJSON_IsString(note)) {
            fputs(": ", f);
            esc_html(f, note->valuestring);
        }
        fputs("</li>\n", f);
    }
    fputs("</ul>\n", f);
    const cJSON *img = cJSON_GetObjectItemCaseSensitive(m, "images");
    static const char *const which[] = {"default", "tuned"};
    fputs("<p>", f);
    for (int i = 0; i < 2; i++) {
        const cJSON *p = cJSON_GetObjectItemCaseSensitive(img, which[i]);
        if (!cJSON_IsString(p) || !p->valuestring[0])
            continue;
        fprintf(f, "<figure style=\"display:inline-block\"><img src=\"");
        esc_url_path(f, p->valuestring);
        fprintf(f, "\" alt=\"%s\"><figcaption>%s: the first training view at the first training "
                   "seed</figcaption></figure>\n", which[i], which[i]);
    }
    fputs("</p></section>\n", f);
}

int tune_page_write(const char *out, const cJSON *tune, ao_error *err)
{
    char *buf = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&buf, &size);
    if (!f) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s/index.html: out of memory", out);
        return -1;
    }
    const cJSON *file = cJSON_GetObjectItemCaseSensitive(tune, "file");
    const cJSON *obj = cJSON_GetObjectItemCaseSensitive(tune, "objective");
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>ssaoval tune</title>\n"
          "<style>body{font-family:sans-serif;max-width:72em;margin:1em auto}table{border-collapse:"
          "collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}code{font-size:"
          "90%}</style></head><body>\n<h1>ssaoval tune</h1>\n<p>", f);
    esc_html(f, cJSON_IsString(file) ? file->valuestring : "");
    fputs(": each method's searched settings with the least mean ", f);
    esc_html(f, cJSON_IsString(obj) ? obj->valuestring : "objective");
    fputs(" over the training views and seeds (every candidate rendered with the same seeds and "
          "the same references), then measured on seeds and scenes it was not tuned on. Means are "
          "over seeds of the mean over views, ± their standard error over seeds; a difference is "
          "paired, seed by seed. The split's terms are means over the training rows: screen-space "
          "bias is what a depth buffer holds against the ray-traced truth, estimator bias what the "
          "method adds.</p>\n", f);
    const cJSON *ms = cJSON_GetObjectItemCaseSensitive(tune, "methods");
    for (const cJSON *m = ms ? ms->child : NULL; m; m = m->next)
        method_section(f, m);
    fputs("</body></html>\n", f);
    if (fclose(f) != 0) {
        free(buf);
        ao_error_set(err, AO_ERR_INTERNAL, "%s/index.html: cannot write", out);
        return -1;
    }
    char path[1400];
    snprintf(path, sizeof path, "%s/index.html", out);
    int rc = fs_write_atomic(path, buf, size, err);
    free(buf);
    return rc;
}
