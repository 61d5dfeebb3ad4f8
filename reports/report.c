/* report: DIR/index.html and DIR/report/ from a sweep folder. */
#include "report.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "escape.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "result_keys.h"
#include "metric.h"
#include "report_model.h"
#include "report_svg.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "version.h"
#include "report_internal.h"

/* The viewer: each .viewer shows one point's SSAO, reference or signed
 * error in one canvas, flipped in place (buttons, or keys 1 2 3 / s r e),
 * zoomed with nearest-neighbour pixels (+ and -), with the values of the
 * pixel under the cursor. Plain JavaScript, offline. Opened as
 * index.html#selftest the page exercises its first viewer and records what
 * it showed in body attributes (tests/report_browser.sh reads them). */
#define VIEWER_JS                                                                               \
    "<script>\n"                                                                                \
    "(function () {\n"                                                                          \
    "  function floats(b64) { var s = atob(b64), u = new Uint8Array(s.length);\n"               \
    "    for (var i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);\n"                           \
    "    return new Float32Array(u.buffer); }\n"                                                 \
    "  function setup(el) {\n"                                                                  \
    "    var d = (window.ssaovalData || {})[el.getAttribute('data-key')]; if (!d) return null;\n" \
    "    var L = {ssao: floats(d.ssao), ref: floats(d.ref), err: floats(d.err)}, range = 1e-6;\n" \
    "    for (var i = 0; i < L.err.length; i++) if (L.err[i] === L.err[i]) range = Math.max(range, Math.abs(L.err[i]));\n" \
    "    var c = el.querySelector('canvas'), g = c.getContext('2d', {willReadFrequently: true}); c.width = d.w; c.height = d.h;\n" \
    "    var v = {layer: 'ssao', zoom: 3, canvas: c, el: el};\n"                                \
    "    function draw() { var im = g.createImageData(d.w, d.h), a = L[v.layer];\n"             \
    "      for (var i = 0; i < a.length; i++) { var x = a[i], r, gg, b;\n"                        \
    "        if (!(x === x)) { r = gg = b = 128; }\n"                                              \
    "        else if (v.layer === 'err') { var t = Math.max(-1, Math.min(1, x / range));\n"     \
    "          r = t > 0 ? 255 : 255 * (1 + t); b = t < 0 ? 255 : 255 * (1 - t); gg = 255 * (1 - Math.abs(t)); }\n" \
    "        else { r = gg = b = 255 * Math.max(0, Math.min(1, x)); }\n"                        \
    "        im.data[4 * i] = r; im.data[4 * i + 1] = gg; im.data[4 * i + 2] = b; im.data[4 * i + 3] = 255; }\n" \
    "      g.putImageData(im, 0, 0); c.style.width = (d.w * v.zoom) + 'px';\n"                   \
    "      el.querySelectorAll('button[data-layer]').forEach(function (bt) {\n"                   \
    "        bt.className = bt.getAttribute('data-layer') === v.layer ? 'on' : ''; }); }\n"    \
    "    v.show = function (layer) { v.layer = layer; draw(); };\n"                               \
    "    v.zoomBy = function (k) { v.zoom = Math.max(1, Math.min(16, v.zoom + k)); draw(); };\n"   \
    "    el.querySelectorAll('button[data-layer]').forEach(function (bt) { bt.onclick = function () { v.show(bt.getAttribute('data-layer')); }; });\n" \
    "    el.querySelectorAll('button[data-zoom]').forEach(function (bt) { bt.onclick = function () { v.zoomBy(+bt.getAttribute('data-zoom')); }; });\n" \
    "    el.addEventListener('keydown', function (e) { var m = {'1': 'ssao', s: 'ssao', '2': 'ref', r: 'ref', '3': 'err', e: 'err'};\n" \
    "      if (m[e.key]) v.show(m[e.key]); else if (e.key === '+' || e.key === '=') v.zoomBy(1); else if (e.key === '-') v.zoomBy(-1); });\n" \
    "    function fmt(x) { return x === x ? x.toFixed(4) : 'n/a'; }\n"                         \
    "    c.addEventListener('mousemove', function (e) { var b = c.getBoundingClientRect();\n"   \
    "      var x = Math.floor((e.clientX - b.left) / b.width * d.w), y = Math.floor((e.clientY - b.top) / b.height * d.h);\n" \
    "      if (x < 0 || y < 0 || x >= d.w || y >= d.h) return; var i = y * d.w + x;\n"          \
    "      el.querySelector('.readout').textContent = 'pixel ' + x + ',' + y + ': ssao ' + fmt(L.ssao[i]) +\n" \
    "        '  ref ' + fmt(L.ref[i]) + '  error ' + fmt(L.err[i]); });\n"                        \
    "    draw(); return v; }\n"                                                                 \
    "  window.addEventListener('load', function () {\n"                                       \
    "    var vs = [], els = document.querySelectorAll('.viewer');\n"                           \
    "    for (var i = 0; i < els.length; i++) { var v = setup(els[i]); if (v) vs.push(v); }\n"  \
    "    document.body.setAttribute('data-viewers', String(vs.length));\n"                     \
    "    if (location.hash !== '#selftest' || !vs.length) return;\n"                           \
    "    var v = vs[0], c = v.canvas, g = c.getContext('2d', {willReadFrequently: true});\n"                                \
    "    function sum() { var p = g.getImageData(0, 0, c.width, c.height).data, s = 0;\n"       \
    "      for (var i = 0; i < p.length; i += 4) s += p[i] * 3 + p[i + 1] * 5 + p[i + 2] * 7; return s; }\n" \
    "    var a = sum(); v.el.dispatchEvent(new KeyboardEvent('keydown', {key: '3'})); var b = sum();\n" \
    "    var w0 = c.style.width; v.el.dispatchEvent(new KeyboardEvent('keydown', {key: '+'}));\n" \
    "    var r = c.getBoundingClientRect();\n"                                                 \
    "    c.dispatchEvent(new MouseEvent('mousemove', {clientX: r.left + r.width / 2, clientY: r.top + r.height / 2}));\n" \
    "    document.body.setAttribute('data-flip-changed', String(a !== b && v.layer === 'err'));\n" \
    "    document.body.setAttribute('data-zoom-changed', String(c.style.width !== w0));\n"     \
    "    document.body.setAttribute('data-readout', v.el.querySelector('.readout').textContent);\n" \
    "  });\n"                                                                                   \
    "})();\n"                                                                                   \
    "</script>\n"

/* ---- HTML ---------------------------------------------------------------- */

/* Every name and path in the page is data: text and attributes through
 * esc_html, each component of a link through esc_url. */



/* A path as a relative URL: each component encoded, the slashes kept (a
 * path from a results file cannot become "javascript:" or leave the
 * attribute). */
void report_path_url(char *out, size_t size, const char *path)
{
    size_t n = 0;
    out[0] = '\0';
    while (*path && n + 1 < size) {
        size_t len = strcspn(path, "/");
        char part[1024];
        snprintf(part, sizeof part, "%.*s", (int)len, path);
        if (esc_url_to(out + n, size - n, part) != 0)
            return;
        n += strlen(out + n);
        path += len;
        if (*path == '/' && n + 1 < size)
            out[n++] = '/', out[n] = '\0', path++;
    }
}

static void settings_cell(FILE *f, const report_row *r, const char *scene)
{
    char lab[64], url[700];
    report_short_label(r->plan, r->pt, lab, sizeof lab);
    report_point_url(url, sizeof url, scene, r->pt->id, ".json");
    fprintf(f, "<a href=\"%s\" title=\"", url);
    esc_html(f, r->pt->id);
    fputs("\">", f);
    esc_html(f, lab);
    fputs("</a>", f);
}

/* img and link are URLs already (point_url, report_url, report_path_url). */
static void figure(FILE *f, const char *img, const char *link, const char *caption)
{
    fputs("<figure><a href=\"", f), esc_html(f, link);
    fputs("\"><img src=\"", f), esc_html(f, img);
    fputs("\" alt=\"", f), esc_html(f, caption);
    fputs("\"></a><figcaption>", f), esc_html(f, caption);
    fputs("</figcaption></figure>\n", f);
}

/* A number in the page; "n/a" where none was measured (never "nan"). */
static void put_num(FILE *f, const char *fmt, double v)
{
    if (isfinite(v))
        fprintf(f, fmt, v);
    else
        fputs("n/a", f);
}

/* "0.1234", or "0.1234 ± 0.0056" for a row averaged over seeds. */
static void err_cell(FILE *f, const report_row *r)
{
    if (r->n > 1 && isfinite(r->err_sd))
        put_num(f, "%.4f", r->err), fputs(" &plusmn; ", f), put_num(f, "%.4f", r->err_sd);
    else if (r->spread == SWEEP_SPREAD_TYPICAL && isfinite(r->err_sd))
        put_num(f, "%.4f", r->err), fputs(" <span title=\"one seed: the method's typical spread over "
                                          "seeds, not measured\">&plusmn;~", f),
            put_num(f, "%.4f", r->err_sd), fputs("</span>", f);
    else
        put_num(f, "%.4f", r->err);
}

/* A time with its interval: "2.31 (2.20-2.45)" ms. */
static void time_cell(FILE *f, const report_row *r)
{
    put_num(f, "%.2f", r->seconds * 1e3);
    if (r->t_hi > r->t_lo)
        fprintf(f, " <small>(%.2f&ndash;%.2f)</small>", r->t_lo * 1e3, r->t_hi * 1e3);
}

/* One name per setting: its short label, the full id on hover (and the
 * link to its JSON within a scene). */
static void setting_name(FILE *f, const report_row *r, const char *scene)
{
    if (scene) {
        settings_cell(f, r, scene);
        return;
    }
    char lab[64];
    report_short_label(r->plan, r->pt, lab, sizeof lab);
    fputs("<span title=\"", f);
    esc_html(f, r->pt->id);
    fputs("\">", f);
    esc_html(f, lab);
    fputs("</span>", f);
}

static void recommendations(FILE *f, const report_row *rows, int n, const char *metric, const char *scene,
                            const report_row *def, int seeds)
{
    char head[128];
    if (seeds > 1)
        snprintf(head, sizeof head, "%s (mean &plusmn; sd over %d seeds)", metric, seeds);
    else
        snprintf(head, sizeof head, "%s (one seed: &plusmn;~ the typical seed spread)", metric);
    fprintf(f, "<table><tr><th>Pareto-optimal setting</th><th>%s</th><th>frame ms (interval)</th>"
               "<th>fetches/px</th><th>banding</th><th>noise</th></tr>\n", head);
    const report_row **front = malloc((size_t)(n ? n : 1) * sizeof *front);
    int nf = 0, ties = 0;
    for (int i = 0; front && i < n; i++)
        if (rows[i].pareto && report_candidate(rows[i].pt))
            front[nf++] = &rows[i], ties += rows[i].pareto == 2;
    if (front)
        qsort(front, (size_t)nf, sizeof *front, report_by_time);
    for (int i = 0; i < nf; i++) {
        fputs("<tr><td>", f);
        setting_name(f, front[i], scene);
        if (front[i]->pareto == 2)
            fputs(" <em>(tie)</em>", f);
        fputs("</td><td>", f);
        err_cell(f, front[i]);
        fputs("</td><td>", f);
        time_cell(f, front[i]);
        fputs("</td><td>", f);
        put_num(f, "%g", front[i]->fetches);
        fputs("</td><td>", f);
        put_num(f, "%.3g", front[i]->banding);
        fputs("</td><td>", f);
        put_num(f, "%.4f", front[i]->noise);
        fputs("</td></tr>\n", f);
    }
    free(front);
    fputs("</table>\n", f);
    if (ties)
        fprintf(f, "<p>A <em>tie</em> is on the front only because the spread cannot tell: another "
                   "setting is no worse within the spread (the times' intervals: the rounds' "
                   "quartiles, at least %g%% either side; the error's 2 standard errors) and "
                   "better by a point value, but not faster beyond the spread while no worse, nor "
                   "of the same cost and better.</p>\n",
                REPORT_TIME_TIE * 100);
    if (!def || !(def->seconds > 0))
        return;
    fprintf(f, "<table><tr><th>budget (x the default's %.2f ms)</th><th>best setting</th>"
               "<th>%s</th><th>frame ms (interval)</th><th>ties: as good within the error's "
               "uncertainty, or might fit and as good</th></tr>\n", def->seconds * 1e3, head);
    for (int b = 0; b < REPORT_NBUDGETS; b++) {
        report_pick pk = report_budget_pick(rows, n, def, REPORT_BUDGETS[b]);
        fprintf(f, "<tr><td>&le; %gx</td><td>", REPORT_BUDGETS[b]);
        if (pk.best) {
            setting_name(f, pk.best, scene);
            fputs("</td><td>", f);
            err_cell(f, pk.best);
            fputs("</td><td>", f);
            time_cell(f, pk.best);
        } else {
            fputs("none fits with confidence</td><td></td><td>", f);
        }
        fputs("</td><td>", f);
        for (int t = 0; t < pk.nties && t < REPORT_PAGE_TIES; t++) {
            fputs(t ? ", " : "", f);
            setting_name(f, pk.ties[t], scene);
        }
        int more = pk.more_ties + (pk.nties > REPORT_PAGE_TIES ? pk.nties - REPORT_PAGE_TIES : 0);
        if (more)
            fprintf(f, " and %d more", more);
        fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
    fputs("<p>A budget's pick fits with confidence (its upper time over the default's lower is "
          "within the budget); among the fitting settings whose error cannot be told from the "
          "least, the pick has the fewest texture fetches. Its ties are the others among those, "
          "and the settings at least as good whose time might fit (the budget within their "
          "spread): a run on a quieter machine may pick one of them.</p>\n", f);
}

static void machine_line(FILE *f)
{
    struct utsname u;
    char model[256] = "unknown CPU";
    FILE *c = fopen("/proc/cpuinfo", "r");
    char line[512];
    while (c && fgets(line, sizeof line, c))
        if (strncmp(line, "model name", 10) == 0 && strchr(line, ':')) {
            snprintf(model, sizeof model, "%s", strchr(line, ':') + 2);
            model[strcspn(model, "\n")] = '\0';
            break;
        }
    if (c)
        fclose(c);
    if (uname(&u) == 0) {
        esc_html(f, u.sysname), fputc(' ', f), esc_html(f, u.release), fputc(' ', f);
        esc_html(f, u.machine);
    }
    fprintf(f, ", %ld cores, ", sysconf(_SC_NPROCESSORS_ONLN));
    esc_html(f, model);
}

/* One shown point (the design default, k = 0, or the least error): its
 * images, the viewer and, for the default, the Phong composites. */
static void point_section(FILE *f, const char *dir, const report_scene *s, const report_row *r, int k)
{
    const char *n = s->sc->name;
    char img[800], link[1400], cap[512], lab[64];
    report_short_label(r->plan, r->pt, lab, sizeof lab);
    fprintf(f, "<h3>%s: %s (%s ", k == 0 ? "Design default" : "Least error", lab, s->metric);
    err_cell(f, r);
    fputs(", ", f);
    put_num(f, "%.2f", r->seconds * 1e3);
    fputs(" ms)</h3>\n", f);
    if (r->n > 1)
        fprintf(f, "<p>Images: seed %u of the %d averaged.</p>\n", r->pt->seed, r->n);
    report_point_url(link, sizeof link, n, r->pt->id, ".exr");
    report_file_url(img, sizeof img, s->stem, r->pt->id, "-ssao.png");
    snprintf(cap, sizeof cap, "%s %s",
             r->pt->method == SSAO_METHOD_SSAO && !r->pt->renderer
                 ? "SSAO" : sweep_point_method(r->plan, r->pt),
             r->pt->id);
    figure(f, img, link, cap);
    report_file_url(img, sizeof img, s->stem, r->pt->id, "-ref.png");
    const cJSON *refp = cJSON_GetObjectItemCaseSensitive(r->j, "reference");
    if (cJSON_IsString(refp))
        report_path_url(link, sizeof link, refp->valuestring);
    snprintf(cap, sizeof cap, "reference (ray traced), radius %g", r->pt->radius);
    figure(f, img, link, cap);
    report_file_url(img, sizeof img, s->stem, r->pt->id, "-heat.png");
    report_point_url(link, sizeof link, n, r->pt->id, ".json");
    const cJSON *mj = cJSON_GetObjectItemCaseSensitive(r->j, "metrics");
    snprintf(cap, sizeof cap, "signed error SSAO - reference, |max| %.3f", jsonout_num(mj, "max_abs"));
    figure(f, img, link, cap);
    if (s->has_banding) {
        report_file_url(img, sizeof img, s->stem, r->pt->id, "-band.png");
        snprintf(cap, sizeof cap, "band edges found: red false ones (counted), blue the scene's own (the reference has them) (banding %.3g)",
                 jsonout_num(mj, "banding"));
        figure(f, img, img, cap);
    }
    /* The pixel-peeping viewer of the same three images. */
    char key[300];
    snprintf(key, sizeof key, "%s-%s", s->stem, r->pt->id);
    fputs("<div class=\"viewer\" tabindex=\"0\" data-key=\"", f);
    esc_html(f, key);
    fputs("\"><div class=\"vbar\"><button data-layer=\"ssao\">SSAO (1)</button>"
          "<button data-layer=\"ref\">reference (2)</button>"
          "<button data-layer=\"err\">signed error (3)</button> zoom "
          "<button data-zoom=\"-1\">&minus;</button><button data-zoom=\"1\">+</button> "
          "<span class=\"readout\">point at a pixel</span></div>"
          "<canvas></canvas></div>\n", f);
    report_file_url(img, sizeof img, s->stem, r->pt->id, "-data.js");
    fprintf(f, "<script src=\"%s\"></script>\n", img);
    /* Why it is wrong: the three terms of its error, pixel by pixel. */
    static const char *const terms[3][2] = {
        {"sampling", "sampling: this setting - its converged twin"},
        {"estimator", "estimator: the converged twin - the screen-space truth"},
        {"screen", "screen space: the screen-space truth - the truth"}};
    for (int t = 0; t < 3; t++) {
        char file[1600], stem[200];
        snprintf(stem, sizeof stem, "-split-%s.png", terms[t][0]);
        report_file_url(img, sizeof img, s->stem, r->pt->id, stem);
        snprintf(file, sizeof file, "%s/report/%s-%s%s", dir, s->stem, r->pt->id, stem);
        if (fs_exists(file))
            figure(f, img, img, terms[t][1]);
    }
    if (k == 0) {
        report_point_url(link, sizeof link, n, r->pt->id, ".phong_noao.png");
        figure(f, link, link, "Phong composite, SSAO off");
        report_point_url(link, sizeof link, n, r->pt->id, ".phong.png");
        figure(f, link, link, "Phong composite, SSAO on");
    }
}

/* A cell with its number for sorting (data-v; blank sorts last). */
static void num_cell(FILE *f, const char *fmt, double v)
{
    if (isfinite(v))
        fprintf(f, "<td data-v=\"%.9g\">", v);
    else
        fputs("<td data-v=\"\">", f);
    put_num(f, fmt, v);
    fputs("</td>", f);
}

/* A metric of a row's setting: its mean over the seeds where it has one. */
static double setting_metric(const report_row *r, const char *key)
{
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(r->j, "seeds");
    double v = jsonout_num(cJSON_GetObjectItemCaseSensitive(sd, "mean"), key);
    return isfinite(v) ? v : jsonout_num(cJSON_GetObjectItemCaseSensitive(r->j, "metrics"), key);
}

/* Every setting of a scene (its converged twins aside) in one table,
 * sortable by any column (a click on its head): the error over its seeds, where it goes wrong (creases,
 * open surface), its time and clock, its cost; the front marked. */
static void all_settings_table(FILE *f, const report_scene *s)
{
    fputs("<details><summary>All settings (a table to sort: click a column's head)</summary>\n"
          "<table class=\"sortable\"><thead><tr><th>setting</th><th>method</th>", f);
    fprintf(f, "<th>%s</th><th>&plusmn; sd over seeds</th><th>seeds</th><th>crease rmse</th>"
               "<th>open rmse</th><th>frame ms</th><th>clock</th><th>fetches/px</th><th>banding</th>"
               "<th>noise</th>%s<th>front</th></tr></thead><tbody>\n", s->metric,
            s->sc->frames ? "<th>flicker</th><th>consistency</th><th>path rmse</th>" : "");
    for (int i = 0; i < s->n; i++) {
        const report_row *r = &s->rows[i];
        if (r->pt->converged)
            continue; /* a yardstick (the split names it), not a setting to pick */
        fputs("<tr><td>", f);
        settings_cell(f, r, s->sc->name);
        fputs("</td><td>", f);
        esc_html(f, sweep_point_method(r->plan, r->pt));
        fputs("</td>", f);
        num_cell(f, "%.4f", r->err);
        num_cell(f, "%.4f", r->err_sd);
        fprintf(f, "<td data-v=\"%d\">%d%s</td>", r->n, r->n,
                r->spread == SWEEP_SPREAD_TYPICAL ? " (typical spread)"
                : r->spread == SWEEP_SPREAD_NONE  ? " (the seed draws nothing)"
                                                  : "");
        num_cell(f, "%.4f", setting_metric(r, "crease_rmse"));
        num_cell(f, "%.4f", setting_metric(r, "open_rmse"));
        num_cell(f, "%.3f", r->seconds * 1e3);
        fputs("<td>", f);
        esc_html(f, r->clock ? r->clock : "");
        fputs("</td>", f);
        num_cell(f, "%g", r->fetches);
        num_cell(f, "%.4f", r->banding);
        num_cell(f, "%.4f", r->noise);
        report_motion_columns(f, s, r);
        fprintf(f, "<td data-v=\"%d\">%s</td></tr>\n", r->pareto ? 3 - r->pareto : 0,
                !report_candidate(r->pt) ? "" : r->pareto == 1 ? "front" : r->pareto == 2 ? "tie" : "");
    }
    fputs("</tbody></table></details>\n", f);
}

/* Sorts a table.sortable by the column whose head is clicked: by data-v as
 * numbers where every cell has one, else as text; again, the other way. */
static const char SORT_JS[] =
    "<script>\n"
    "document.querySelectorAll('table.sortable').forEach(function (t) {\n"
    "  t.querySelectorAll('th').forEach(function (th, c) {\n"
    "    th.style.cursor = 'pointer';\n"
    "    th.addEventListener('click', function () {\n"
    "      var body = t.tBodies[0], rows = Array.prototype.slice.call(body.rows);\n"
    "      var up = th.getAttribute('data-up') !== '1'; th.setAttribute('data-up', up ? '1' : '0');\n"
    "      function key(r) { var d = r.cells[c].getAttribute('data-v');\n"
    "        return d === null ? r.cells[c].textContent : d === '' ? (up ? Infinity : -Infinity) : parseFloat(d); }\n"
    "      rows.sort(function (a, b) { var x = key(a), y = key(b);\n"
    "        var o = typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y));\n"
    "        return up ? o : -o; });\n"
    "      rows.forEach(function (r) { body.appendChild(r); });\n"
    "    });\n"
    "  });\n"
    "});\n"
    "</script>\n";

/* A scene's section: what it is, its shown points, its plots and tables. */
static void scene_section(FILE *f, const char *dir, const sweep_plan *p, const report_scene *s)
{
    const char *n = s->sc->name;
    fputs("<h2 id=\"", f), esc_html(f, n);
    fputs("\">", f), esc_html(f, n);
    fputs("</h2>\n", f);
    /* The view at a glance: its reference, small. */
    char thumb[1600];
    snprintf(thumb, sizeof thumb, "%s/report/%s-ref.png", dir, s->stem);
    if (fs_exists(thumb))
        fprintf(f, "<img class=\"thumb\" src=\"report/%s-ref.png\" alt=\"the view\" "
                   "style=\"float:right;width:192px;image-rendering:auto;border:1px solid #ccc\">", s->stem);
    fputs("<p>", f), esc_html(f, s->sc->path);
    if (s->sc->view[0])
        fputs(", view <b>", f), esc_html(f, s->sc->view), fputs("</b>", f);
    fprintf(f, ", %dx%d, radius %g", s->sc->width, s->sc->height, s->sc->ao_radius);
    if (s->sc->measures[0])
        fputs("; measures <b>", f), esc_html(f, s->sc->measures), fputs("</b>", f);
    fputs(".", f);
    if (s->sc->description[0]) {
        fputs(" ", f);
        esc_html(f, s->sc->description);
        fputs(".", f);
    }
    fputs("</p>\n", f);
    if (strcmp(s->sc->measures, "false_occlusion") == 0)
        fprintf(f, "<p class=\"note\">The truth here is AO = 1 everywhere: every "
                   "darkening is false occlusion. The error shown is %s; banding does "
                   "not apply.</p>\n", s->metric);
    if (s->n == 0) {
        fputs("<p>No results yet.</p>\n", f);
        return;
    }
    if (s->def >= 0)
        point_section(f, dir, s, &s->rows[s->def], 0);
    if (s->best >= 0 && s->best != s->def)
        point_section(f, dir, s, &s->rows[s->best], 1);
    fputs("<div>", f);
    static const char *const kinds[5] = {"time", "fetches", "kernel", "radius", "split"};
    for (int k = 0; k < 5; k++) {
        char file[1600];
        snprintf(file, sizeof file, "%s/report/%s-%s.png", dir, s->stem, kinds[k]);
        if (!fs_exists(file))
            continue;
        fprintf(f, "<figure class=\"plot\"><a href=\"report/%s.dat\"><img src=\"report/%s-%s.png\" "
                   "alt=\"%s\"></a></figure>", s->stem, s->stem, kinds[k], kinds[k]);
    }
    fputs("</div>\n", f);
    if (s->banding_zero)
        fputs("<p>Banding: 0 at every setting of this scene (no false contours found), so its "
              "panels are empty.</p>\n", f);
    if (s->unmeasured)
        fprintf(f, "<p class=\"warn\">Seeds: %s.</p>\n", report_seeds_note(1));
    if (s->other_clocks && s->def >= 0) {
        fprintf(f, "<p class=\"warn\">Clocks: %d settings are timed by another clock than the "
                   "design default's (", s->other_clocks);
        esc_html(f, s->rows[s->def].clock ? s->rows[s->def].clock : "?");
        fputs("): each clock has its own front, they have no budget pick (a time of another "
              "clock is no multiple of the default's), and \"least error\" is among the "
              "settings timed as the default is. Their times:", f);
        for (int i = 0, shown = 0; i < s->n && shown < 6; i++) {
            const report_row *r = &s->rows[i];
            if (!report_candidate(r->pt) || report_same_clock(r, &s->rows[s->def]))
                continue;
            char lab[64];
            report_short_label(r->plan, r->pt, lab, sizeof lab);
            fputs(shown++ ? ", " : " ", f);
            esc_html(f, lab);
            fputs(" (", f);
            esc_html(f, r->clock ? r->clock : "?");
            fputs(")", f);
        }
        fputs(".</p>\n", f);
    }
    report_split_section(f, p, s);
    report_motion_section(f, dir, p, s);
    report_svg_plot(f, dir, p, s);
    recommendations(f, s->rows, s->n, s->metric, n, s->def >= 0 ? &s->rows[s->def] : NULL, s->seeds);
    all_settings_table(f, s);
}

/* One table's verdicts as data: the front (ties marked) and each budget's
 * pick with its ties. */
static cJSON *verdicts_json(const report_row *rows, int n, const report_row *def, int seeds,
                            int unmeasured)
{
    cJSON *o = cJSON_CreateObject();
    /* What the ties below hold: the seeds' spread measured, or, from one
     * seed, the methods' typical spread in its place. */
    cJSON *sd = cJSON_AddObjectToObject(o, "seeds");
    cJSON_AddNumberToObject(sd, "count", seeds);
    cJSON_AddStringToObject(sd, "spread", unmeasured ? "unmeasured" : "measured");
    cJSON_AddStringToObject(sd, "note", report_seeds_note(unmeasured));
    cJSON *front = cJSON_AddArrayToObject(o, "front");
    for (int i = 0; i < n; i++)
        if (rows[i].pareto && report_candidate(rows[i].pt)) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "id", rows[i].pt->id);
            cJSON_AddBoolToObject(e, "tie", rows[i].pareto == 2);
            /* Each clock has its own front: a time of one is no rival of another's. */
            cJSON_AddStringToObject(e, "clock", rows[i].clock ? rows[i].clock : "");
            cJSON_AddItemToArray(front, e);
        }
    cJSON *budgets = cJSON_AddArrayToObject(o, "budgets");
    for (int b = 0; def && b < REPORT_NBUDGETS; b++) {
        report_pick pk = report_budget_pick(rows, n, def, REPORT_BUDGETS[b]);
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "budget", REPORT_BUDGETS[b]);
        if (pk.best)
            cJSON_AddStringToObject(e, "pick", pk.best->pt->id);
        else
            cJSON_AddNullToObject(e, "pick");
        cJSON *t = cJSON_AddArrayToObject(e, "ties");
        for (int k = 0; k < pk.nties; k++)
            cJSON_AddItemToArray(t, cJSON_CreateString(pk.ties[k]->pt->id));
        cJSON_AddNumberToObject(e, "more_ties", pk.more_ties);
        cJSON_AddItemToArray(budgets, e);
    }
    return o;
}

/* DIR/report/verdicts.json: what the page recommends, for a script (or a
 * test of stability) to compare between runs. */
static int write_verdicts(const char *dir, const report_model *m, ao_error *err)
{
    cJSON *o = cJSON_CreateObject(), *scenes = cJSON_AddObjectToObject(o, "scenes");
    for (int si = 0; si < m->plan->scene_count; si++) {
        const report_scene *s = &m->scenes[si];
        if (s->n > 0)
            cJSON_AddItemToObject(scenes, s->sc->name,
                                  verdicts_json(s->rows, s->n, s->def >= 0 ? &s->rows[s->def] : NULL,
                                                s->seeds, s->unmeasured));
    }
    int seeds = 0, unmeasured = 0;
    for (int si = 0; si < m->plan->scene_count; si++)
        seeds = m->scenes[si].seeds > seeds ? m->scenes[si].seeds : seeds,
        unmeasured += m->scenes[si].unmeasured;
    cJSON_AddItemToObject(o, "all_scenes", verdicts_json(m->all, m->nall, m->all_def, seeds, unmeasured));
    /* A raced sweep says so: its verdicts rest on the seeds each setting got. */
    const cJSON *race = cJSON_GetObjectItemCaseSensitive(m->results, RESULTS_RACE);
    if (race)
        cJSON_AddItemToObject(o, "raced", cJSON_Duplicate(race, 1));
    char path[1400];
    snprintf(path, sizeof path, "%s/report/verdicts.json", dir);
    int rc = jsonout_write(o, path, err);
    cJSON_Delete(o);
    return rc;
}

/* DIR/index.html from the model: the header, the all-scenes section and a
 * section per scene, with the figures report_write drew. */
/* "SSAO: kernel 1024; HBAO: 32 directions x 32 steps; ...": each
 * method's converged sample counts, from its table (the design's kernel:
 * the sweep's converged.kernel). */
static void converged_settings(FILE *f, const sweep_plan *p)
{
    for (int m = 0; m < SSAO_METHOD_COUNT; m++) {
        const ssao_method_info *mi = &SSAO_METHODS[m];
        fprintf(f, "%s", m ? "; " : "");
        esc_html(f, mi->name);
        fputs(":", f);
        for (int k = 0, first = 1; k < mi->param_count; k++)
            if (mi->param[k].converged > 0) {
                double v = mi->kernel && k == 0 && p ? p->converged_kernel : mi->param[k].converged;
                fprintf(f, "%s %g ", first ? "" : " x", v);
                esc_html(f, mi->param[k].key);
                first = 0;
            }
    }
}

static int write_page(const char *dir, const report_model *m, int all_points, ao_error *err)
{
    const sweep_plan *p = m->plan;
    const report_scene *sr = m->scenes;
    const report_row *all = m->all;
    int nall = m->nall, rc = 0;
    char path[1400], tmp[1500];
    snprintf(path, sizeof path, "%s/index.html", dir);
    FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
    if (!f)
        return -1;
    {
        time_t now = time(NULL);
        char date[64];
        strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", gmtime(&now));
        fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
              "<title>ssaoval report</title>\n<style>\n"
              "body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em;color:#222}\n"
              "figure{display:inline-block;margin:0.3em;vertical-align:top}\n"
              "figure img{image-rendering:pixelated;width:384px;border:1px solid #ccc}\n"
              "figure.plot img,div.plot img{width:720px;image-rendering:auto}\n"
              "figcaption{font-size:85%;color:#555;max-width:384px}\n"
              "table{border-collapse:collapse;margin:0.5em 1em 0.5em 0;display:inline-table;vertical-align:top}\n"
              "td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%;text-align:left}\n"
              ".note{background:#f4f4e8;padding:0.5em;border-left:4px solid #aa8}\n"
              ".warn{background:#fbefe6;padding:0.5em;border-left:4px solid #c73}\n"
              ".viewer{margin:0.3em 0 0.8em;outline:none}.viewer canvas{image-rendering:pixelated;"
              "border:1px solid #ccc;display:block;cursor:crosshair}"
              ".vbar button.on{background:#335;color:#fff}.readout{font-family:monospace;margin-left:1em}\n"
              "</style></head>\n<body>\n", f);
        fputs("<h1>ssaoval: SSAO against ray-traced ground truth</h1>\n", f);
        if (p->description[0]) {
            fputs("<p class=\"note\">", f);
            esc_html(f, p->description);
            fputs("</p>\n", f);
        }
        /* Views of scenes: a view is its own row set; scenes are files. */
        int files = 0;
        for (int i = 0; i < p->scene_count; i++) {
            int seen = 0;
            for (int k = 0; k < i && !seen; k++)
                seen = strcmp(p->scenes[k].path, p->scenes[i].path) == 0;
            files += !seen;
        }
        fprintf(f, "<p>%d settings on %d view%s of %d scene%s. ", p->point_count, p->scene_count,
                p->scene_count == 1 ? "" : "s", files, files == 1 ? "" : "s");
        fprintf(f, "ssaoval %s, generated %s. Machine: ", SSAOVAL_VERSION, date);
        machine_line(f);
        fputs(". GL renderer: ", f);
        esc_html(f, m->gl_renderer[0] ? m->gl_renderer : "unknown");
        fputs(". Sweep: ", f);
        esc_html(f, p->source);
        fprintf(f, " (<a href=\"plan.json\">plan</a>, <a href=\"results.csv\">results.csv</a>, "
                   "<a href=\"results.json\">results.json</a>). Reference: standard error "
                   "target %g per pixel, at most %d samples. Timings: the AO passes, median of %d "
                   "round%s interleaved over each view's settings (reports/README.md, \"Timing\"), "
                   "timed on ", p->ref_stderr, p->ref_max_spp, p->repeat, p->repeat == 1 ? "" : "s");
        esc_html(f, m->timed_on[0] ? m->timed_on : "no GL renderer");
        if (m->timed_own[0]) {
            fputs(". Renderers of the sweep's own that are commands report their own time, "
                  "in the same interleaved rounds, on the same plot; a clock other than the "
                  "default's has its own front and no budget pick (reports/README.md, "
                  "\"Clocks\"): ", f);
            esc_html(f, m->timed_own);
        }
        const cJSON *race = cJSON_GetObjectItemCaseSensitive(m->results, RESULTS_RACE);
        if (race) {
            /* Raced: each setting got the seeds its verdict needed. */
            fprintf(f, ". Seeds: <b>raced</b>, 1 to %d a setting, as many as its verdict needed "
                       "(%.0f rendered of the %.0f planned; a setting whose first seeds put it off the "
                       "front by %g combined standard errors got no more, ties of the front got up "
                       "to %d; the design default %d; reports/README.md, \"Racing\"); a row is the "
                       "mean over its seeds, its count beside it", p->seed_count,
                    jsonout_num(race, "rendered"), (double)p->point_count, SWEEP_RACE_SIGMAS,
                    p->seed_count, SWEEP_DEFAULT_SEEDS);
        } else {
            fputs(". Seeds:", f);
            for (int k = 0; k < p->seed_count; k++)
                fprintf(f, "%s%u", k ? ", " : " ", p->seeds[k]);
            fputs(p->seed_count > 1 ? " (every setting whose image the seed decides, once per seed; "
                                      "a row is the mean over its seeds)"
                                    : " alone: the seed's spread is unmeasured, each method's typical "
                                      "one stands in (reports/README.md, \"Seeds\")", f);
        }
        fputs(".</p>\n", f);
        fputs("<p>AO is visibility (1 = unoccluded); the signed error is SSAO minus reference "
              "(red: SSAO too bright, blue: too dark; the bar gives the range). "
              "<em>Method</em> error is a method's converged setting (", f);
        converged_settings(f, m->plan);
        fputs("; no rotation, no blur) against ray tracing: what no sample count removes. "
              "<em>Sampling</em> error is a setting's distance from its method's converged "
              "setting. Settings of the methods beside the design's are labelled with their "
              "method (ssao/README.md); those of the sweep's own methods (a shader of "
              "ssao.custom, a command of renderers) with their name and parameters, their "
              "converged setting the sweep file's.</p>\n", f);
        char stab[1400];
        snprintf(stab, sizeof stab, "%s/stability.html", dir);
        if (fs_exists(stab))
            fputs("<p>Stiff and extreme cases (ssaoval stability): "
                  "<a href=\"stability.html\">stability.html</a>.</p>\n", f);
        fputs("<h2>All scenes</h2>\n", f);
        if (all_points > 1) {
            fputs("<div class=\"plot\">", f);
            figure(f, "report/all-time.png", "report/all.dat",
                   "mean rmse against mean frame time over the scenes that measure rmse");
            fputs("</div>\n", f);
        }
        recommendations(f, all, nall, "mean rmse", NULL, m->all_def, 1);
        for (int si = 0; si < p->scene_count; si++)
            scene_section(f, dir, p, &sr[si]);
        fputs(VIEWER_JS, f);
        fputs(REPORT_SVG_JS, f);
        fputs(SORT_JS, f);
        fputs("<script>\n// For tests and for readers: count images that failed to load.\n"
              "window.addEventListener('load', function () {\n"
              "  var imgs = document.images, broken = 0;\n"
              "  for (var i = 0; i < imgs.length; i++)\n"
              "    if (imgs[i].getAttribute('src') && (!imgs[i].complete || imgs[i].naturalWidth === 0)) broken++;\n"
              "  document.body.setAttribute('data-images', String(imgs.length));\n"
              "  document.body.setAttribute('data-broken-images', String(broken));\n"
              "});\n</script>\n</body></html>\n", f);
        rc = fs_close_commit(f, tmp, path, err);
    }
    return rc;
}

int report_write(const char *dir, const report_desc *d, ao_error *err)
{
    report_model *m = report_model_load(dir, err);
    if (!m)
        return -1;
    const sweep_plan *p = m->plan;
    report_scene *sr = m->scenes;
    const report_row *all = m->all;
    int nall = m->nall;
    char path[1400], tmp[1500];
    /* Rows in each block of each scene's .dat: a plot with no data is left out. */
    int (*blocks)[BLOCK_COUNT] = calloc((size_t)p->scene_count, sizeof *blocks);
    int all_points = 0; /* settings with a mean over every scene that measures rmse */
    int rc = blocks ? 0 : -1;
    if (!blocks)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    snprintf(path, sizeof path, "%s/report", dir);
    if (rc == 0)
        rc = fs_mkdirs_real(dir, path, err); /* report/ a real folder: a planted link is not written through */
    for (int si = 0; rc == 0 && si < p->scene_count; si++) {
        report_scene *s = &sr[si];
        if (s->n == 0)
            continue;
        rc = report_write_scene_data(dir, s, blocks[si], err);
        if (rc == 0 && s->def >= 0)
            rc = report_point_images(dir, p, s, &s->rows[s->def], err);
        if (rc == 0 && s->def >= 0)
            rc = report_split_maps(dir, p, s, &s->rows[s->def], err);
        if (rc == 0 && s->best >= 0 && s->best != s->def)
            rc = report_split_maps(dir, p, s, &s->rows[s->best], err);
        if (rc == 0 && s->best >= 0 && s->best != s->def)
            rc = report_point_images(dir, p, s, &s->rows[s->best], err);
        if (rc == 0)
            rc = report_candidate_images(dir, p, s, err);
        if (rc == 0)
            rc = report_motion_images(dir, p, s, err);
    }
    if (rc == 0) {
        snprintf(path, sizeof path, "%s/report/all.dat", dir);
        FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
        rc = f ? 0 : -1;
        for (int k = 0; f && k < nall; k++)
            if (isfinite(all[k].err)) {
                all_points++;
                char lab[64];
                report_short_label(all[k].plan, all[k].pt, lab, sizeof lab);
                fprintf(f, "%.6g %.6g %d \"%s\" %d\n", all[k].seconds * 1e3, all[k].err,
                        all[k].pareto, lab, all[k].pt->is_default);
            }
        if (f)
            rc = fs_close_commit(f, tmp, path, err);
    }

    /* The plots, in one gnuplot run. */
    snprintf(path, sizeof path, "%s/report/plots.gp", dir);
    FILE *g = rc == 0 ? fs_open_temp(path, tmp, sizeof tmp, err) : NULL;
    if (rc == 0 && !g)
        rc = -1;
    if (g) {
        /* Names are data: no enhanced-text markup in titles. */
        fputs("# Drawn by ssaoval report; rerun inside this folder with: gnuplot plots.gp\n"
              "set terminal pngcairo noenhanced size 960,540 font 'DejaVu Sans,10'\nset grid\n", g);
        for (int si = 0; si < p->scene_count; si++)
            if (sr[si].n > 0)
                report_plot_scene(g, &sr[si], blocks[si]);
        if (all_points > 1) {
            fputs("set output 'all-time.png'\n", g);
            fprintf(g, "set title 'All scenes that measure rmse: mean rmse against mean frame time "
                       "(Pareto front labelled)'\nset logscale x; set xlabel 'frame time (ms)'; set ylabel 'mean rmse'\n");
            fputs("set key outside right top\n"
                  "plot 'all.dat' using 1:2 with points pt 7 lc rgb '#888888' title 'settings', "
                  "'' using ($3 > 0 ? $1 : 1/0):2 with points pt 7 ps 1.4 lc rgb '#cc2222' title 'Pareto front', "
                  "'' using ($5 > 0 ? $1 : 1/0):2 with points pt 12 ps 2.5 lw 2 lc rgb '#2255cc' title 'design default', "
                  "'' using ($3 == 1 ? $1 : 1/0):2:4 with labels offset 0.8,0.7 left font ',8' notitle\n", g);
        }
        rc = fs_close_commit(g, tmp, path, err);
        {
            char log[1400], folder[1400];
            snprintf(log, sizeof log, "%s/report/gnuplot.log", dir);
            snprintf(folder, sizeof folder, "%s/report", dir);
            if (rc == 0)
                rc = report_run_gnuplot(d && d->gnuplot ? d->gnuplot : "gnuplot", folder, path, log, err);
        }
    }

    if (rc == 0)
        rc = write_verdicts(dir, m, err);
    if (rc == 0)
        rc = write_page(dir, m, all_points, err);
    free(blocks);
    report_model_destroy(m);
    return rc;
}
