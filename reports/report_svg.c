/* report_svg: a scene's error against frame time as an SVG in the page, for
 * hovering and clicking (the gnuplot PNGs beside it are for print):
 * hovering a point names its setting, error, time and fetches; clicking
 * opens its images (SSAO, reference) in place, or its JSON without
 * JavaScript. Plain SVG and a few lines of script, so the page still opens
 * offline from disk. */
#include "report_svg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "fsutil.h"
#include "sweep.h"

enum { SVG_W = 720, SVG_H = 380, ML = 64, MR = 16, MT = 16, MB = 44 };

static int by_seconds(const void *a, const void *b)
{
    const report_row *x = *(const report_row *const *)a, *y = *(const report_row *const *)b;
    return (x->seconds > y->seconds) - (x->seconds < y->seconds);
}

/* A "nice" step for about n ticks over span. */
static double tick_step(double span, int n)
{
    double raw = span / n, p = pow(10, floor(log10(raw))), f = raw / p;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

void report_svg_plot(FILE *f, const char *dir, const sweep_plan *p, const report_scene *s)
{
    const report_row **rows = malloc((size_t)(s->n ? s->n : 1) * sizeof *rows);
    int n = 0;
    double t0 = INFINITY, t1 = -INFINITY, e0 = INFINITY, e1 = -INFINITY;
    for (int i = 0; rows && i < s->n; i++) {
        const report_row *r = &s->rows[i];
        if (!report_candidate(r->pt) || !(r->seconds > 0) || !isfinite(r->err))
            continue;
        rows[n++] = r;
        t0 = fmin(t0, r->seconds), t1 = fmax(t1, r->seconds), e0 = fmin(e0, r->err), e1 = fmax(e1, r->err);
    }
    if (n < 2) {
        free(rows);
        return;
    }
    qsort(rows, (size_t)n, sizeof *rows, by_seconds);
    int multi_clock = 0;
    for (int i = 1; i < n; i++)
        multi_clock |= !report_same_clock(rows[0], rows[i]);
    double lx0 = log10(t0 * 1e3) - 0.05, lx1 = log10(t1 * 1e3) + 0.05, pad = 0.05 * (e1 - e0 + 1e-9);
    e0 -= pad, e1 += pad;
    double pw = SVG_W - ML - MR, ph = SVG_H - MT - MB;
#define X(sec) (ML + (log10((sec) * 1e3) - lx0) / (lx1 - lx0) * pw)
#define Y(err) (MT + (e1 - (err)) / (e1 - e0) * ph)
    fprintf(f, "<div class=\"svgplot\"><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
               "viewBox=\"0 0 %d %d\" role=\"img\" aria-label=\"", SVG_W, SVG_H, SVG_W, SVG_H);
    esc_html(f, s->metric);
    fputs(" against frame time\">\n<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n", f);
    /* Axes and ticks: decades (and 2, 5) of ms; a nice step of error. */
    fprintf(f, "<g stroke=\"#ccc\" font-size=\"10\" fill=\"#444\">\n");
    for (int d = (int)floor(lx0); d <= (int)ceil(lx1); d++)
        for (int m = 1; m <= 5; m += m == 1 ? 1 : 3) {
            double l = d + log10(m);
            if (l < lx0 || l > lx1)
                continue;
            double x = ML + (l - lx0) / (lx1 - lx0) * pw;
            fprintf(f, "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\"/><text x=\"%.1f\" y=\"%d\" "
                       "stroke=\"none\" text-anchor=\"middle\">%g</text>\n", x, MT, x, SVG_H - MB, x,
                    SVG_H - MB + 14, pow(10, l));
        }
    double step = tick_step(e1 - e0, 5);
    for (double e = ceil(e0 / step) * step; e <= e1; e += step)
        fprintf(f, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\"/><text x=\"%d\" y=\"%.1f\" "
                   "stroke=\"none\" text-anchor=\"end\">%.3g</text>\n", ML, Y(e), SVG_W - MR, Y(e), ML - 4,
                Y(e) + 3, e);
    fprintf(f, "<text x=\"%d\" y=\"%d\" stroke=\"none\" text-anchor=\"middle\">frame time (ms, log)%s</text>"
               "<text x=\"12\" y=\"%d\" stroke=\"none\" transform=\"rotate(-90 12 %d)\" text-anchor=\"middle\">",
            ML + (int)pw / 2, SVG_H - 8, multi_clock ? "; a front per clock (dashed: not the first clock)" : "",
            MT + (int)ph / 2, MT + (int)ph / 2);
    esc_html(f, s->metric);
    fputs("</text></g>\n", f);
    /* The front as a line, under the points: its confident members, which
     * fall in error as time grows (the ties are hollow marks beside it);
     * a line per clock, for times of two clocks are never compared. */
    const report_row *clocks[4];
    int nclocks = 0;
    for (int i = 0; i < n; i++) {
        int k = 0;
        while (k < nclocks && !report_same_clock(clocks[k], rows[i]))
            k++;
        if (k == nclocks && nclocks < 4)
            clocks[nclocks++] = rows[i];
    }
    for (int c = 0; c < nclocks; c++) {
        fprintf(f, "<polyline fill=\"none\" stroke=\"#cc2222\" stroke-width=\"1.5\"%s points=\"",
                c ? " stroke-dasharray=\"4 3\"" : "");
        for (int i = 0; i < n; i++)
            if (rows[i]->pareto == 1 && report_same_clock(rows[i], clocks[c]))
                fprintf(f, "%.1f,%.1f ", X(rows[i]->seconds), Y(rows[i]->err));
        fputs("\"/>\n", f);
    }
    /* Each point's bars: its error's standard uncertainty (the reference's
     * noise and the seeds' spread) and its time's interval. */
    fputs("<g stroke=\"#bbb\" stroke-width=\"1\">\n", f);
    for (int i = 0; i < n; i++) {
        const report_row *r = rows[i];
        double x = X(r->seconds), y = Y(r->err);
        if (r->err_u > 0)
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>", x,
                    Y(r->err - r->err_u), x, Y(r->err + r->err_u));
        if (r->t_hi > r->t_lo && r->t_lo > 0)
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>", X(r->t_lo), y,
                    X(r->t_hi), y);
    }
    fputs("</g>\n", f);
    /* Methods by colour, named in a legend: engines and methods of one's
     * own are told apart from the built-in ones without hovering. */
    static const char *const palette[] = {"#888", "#2a7", "#c70", "#77c", "#c4c", "#0aa", "#a52", "#555"};
    int seen[SSAO_METHOD_COUNT + SWEEP_MAX_RENDERERS] = {0};
    for (int i = 0; i < n; i++)
        seen[rows[i]->pt->renderer ? SSAO_METHOD_COUNT + rows[i]->pt->renderer - 1
                                   : (int)rows[i]->pt->method] = 1;
    int ly = MT + 10;
    for (int m = 0; m < SSAO_METHOD_COUNT + p->renderer_count; m++) {
        if (!seen[m])
            continue;
        fprintf(f, "<circle cx=\"%d\" cy=\"%d\" r=\"4\" fill=\"%s\"/><text x=\"%d\" y=\"%d\" "
                   "font-size=\"10\" fill=\"#333\">", SVG_W - MR - 110, ly,
                palette[m % (int)(sizeof palette / sizeof *palette)], SVG_W - MR - 102, ly + 3);
        esc_html(f, m < SSAO_METHOD_COUNT ? SSAO_METHODS[m].name : p->renderers[m - SSAO_METHOD_COUNT].name);
        fputs("</text>\n", f);
        ly += 13;
    }
    for (int i = 0; i < n; i++) {
        const report_row *r = rows[i];
        int mi = r->pt->renderer ? SSAO_METHOD_COUNT + r->pt->renderer - 1 : (int)r->pt->method;
        const char *colour = palette[mi % (int)(sizeof palette / sizeof *palette)];
        char lab[64], json[700], img[700], ref[700];
        report_short_label(r->plan, r->pt, lab, sizeof lab);
        report_point_url(json, sizeof json, s->sc->name, r->pt->id, ".json");
        /* The sweep's PNG of the point, else the one the report made. */
        char at[1400];
        sweep_point_path(dir, p, r->pt, ".ao.png", at, sizeof at);
        report_point_url(img, sizeof img, s->sc->name, r->pt->id, ".ao.png");
        if (!fs_exists(at))
            report_file_url(img, sizeof img, s->stem, r->pt->id, "-ssao.png");
        snprintf(ref, sizeof ref, "report/%s-ref.png", s->stem); /* every candidate's radius */
        double x = X(r->seconds), y = Y(r->err);
        fprintf(f, "<a class=\"pt\" href=\"%s\" data-img=\"%s\" data-ref=\"%s\" data-label=\"", json, img, ref);
        esc_html(f, lab);
        fprintf(f, "\" data-text=\"");
        esc_html(f, lab);
        char fetches[48] = "fetches unknown"; /* a user shader's, a command's */
        if (isfinite(r->fetches))
            snprintf(fetches, sizeof fetches, "%g fetches/px", r->fetches);
        fprintf(f, ": %s %.4g, %.2f ms (%.2f to %.2f), %s%s%s\">", s->metric, r->err,
                r->seconds * 1e3, r->t_lo * 1e3, r->t_hi * 1e3, fetches,
                r->pareto == 1 ? ", on the front" : r->pareto == 2 ? ", on the front (tie)" : "",
                r->pt->is_default ? ", the design default" : "");
        if (r->pt->is_default)
            fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"10\" height=\"10\" transform=\"rotate(45 %.1f %.1f)\" "
                       "fill=\"none\" stroke=\"#2255cc\" stroke-width=\"2\"/>", x - 5, y - 5, x, y);
        /* A tie of the front: its method's colour, faint (hollow-looking). */
        fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%d\" fill=\"%s\"%s stroke=\"%s\" "
                   "stroke-width=\"1.5\"><title>", x, y, r->pareto ? 5 : 3, colour,
                r->pareto == 2 ? " fill-opacity=\"0.3\"" : "", r->pareto ? "#cc2222" : colour);
        esc_html(f, r->pt->id);
        fputs("</title></circle></a>\n", f);
    }
    /* Labels of the front where they fit: above its point, else below it,
     * never over a label drawn already (the table carries the rest). */
    double (*box)[3] = malloc((size_t)n * sizeof *box); /* x, y, width of each drawn label */
    int nbox = 0;
    for (int i = 0; box && i < n; i++) {
        const report_row *r = rows[i];
        /* The front's points, and every point of a renderer of the
         * sweep's own (an engine is what one looks for). */
        if (!r->pareto && !r->pt->renderer)
            continue;
        char lab[64];
        report_short_label(r->plan, r->pt, lab, sizeof lab);
        double wlab = 6.0 * (double)strlen(lab), x = X(r->seconds) + 7, y = 0;
        if (x + wlab > SVG_W)
            x -= wlab + 14;
        int placed = 0;
        for (int below = 0; below < 2 && !placed; below++) {
            y = Y(r->err) + (below ? 14 : -6);
            placed = 1;
            for (int k = 0; k < nbox && placed; k++)
                placed = !(x < box[k][0] + box[k][2] && x + wlab > box[k][0] && fabs(y - box[k][1]) < 12);
        }
        if (!placed)
            continue;
        box[nbox][0] = x, box[nbox][1] = y, box[nbox][2] = wlab, nbox++;
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"10\" fill=\"#a11\" class=\"frontlabel\">", x, y);
        esc_html(f, lab);
        fputs("</text>\n", f);
    }
    free(box);
#undef X
#undef Y
    fputs("</svg><div class=\"svgread\">hover a point for its setting; click it for its images</div></div>\n", f);
    free(rows);
}

const char REPORT_SVG_JS[] =
    "<div id=\"ptbox\" style=\"display:none;position:fixed;top:8%;left:8%;right:8%;background:#fff;"
    "border:2px solid #335;padding:0.6em;z-index:9;box-shadow:0 4px 20px #0006\"><div id=\"pttext\"></div>"
    "<img id=\"ptimg\" alt=\"SSAO\" style=\"width:45%;image-rendering:pixelated\"> "
    "<img id=\"ptref\" alt=\"reference\" style=\"width:45%;image-rendering:pixelated\">"
    "<p><a id=\"ptjson\" href=\"#\">its JSON</a> &middot; click anywhere to close</p></div>\n"
    "<script>\n"
    "(function () {\n"
    "  var box = document.getElementById('ptbox');\n"
    "  box.addEventListener('click', function () { box.style.display = 'none'; });\n"
    "  document.querySelectorAll('.svgplot').forEach(function (p) {\n"
    "    var read = p.querySelector('.svgread');\n"
    "    p.querySelectorAll('a.pt').forEach(function (a) {\n"
    "      a.addEventListener('mouseover', function () { read.textContent = a.getAttribute('data-text'); });\n"
    "      a.addEventListener('click', function (e) { e.preventDefault();\n"
    "        document.getElementById('pttext').textContent = a.getAttribute('data-text');\n"
    "        document.getElementById('ptimg').src = a.getAttribute('data-img');\n"
    "        document.getElementById('ptref').src = a.getAttribute('data-ref');\n"
    "        document.getElementById('ptjson').href = a.getAttribute('href');\n"
    "        box.style.display = 'block'; });\n"
    "    });\n"
    "  });\n"
    "  window.addEventListener('load', function () {\n"
    "    if (location.hash !== '#selftest') return;\n"
    "    var a = document.querySelector('.svgplot a.pt'); if (!a) return;\n"
    "    a.dispatchEvent(new MouseEvent('mouseover', {bubbles: true}));\n"
    "    var said = a.closest('.svgplot').querySelector('.svgread').textContent;\n"
    "    document.body.setAttribute('data-plot-hover', String(said === a.getAttribute('data-text')));\n"
    "    a.dispatchEvent(new MouseEvent('click', {bubbles: true, cancelable: true}));\n"
    "    var img = document.getElementById('ptimg');\n"
    "    img.addEventListener('load', function () { document.body.setAttribute('data-plot-click-image', String(img.naturalWidth > 0)); });\n"
    "    document.body.setAttribute('data-plot-click', String(box.style.display === 'block' &&\n"
    "      img.getAttribute('src') === a.getAttribute('data-img')));\n"
    "  });\n"
    "})();\n"
    "</script>\n";
