/* report_motion: a path view's section of the page (metrics/README.md, "In
 * motion"): each setting's flicker, view consistency and error along the
 * path over its seeds, the least-flicker pick with its ties, the frames
 * playing (the design default's and the pick's, beside the reference's
 * and the error), and the curves per frame. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "escape.h"
#include "fsutil.h"
#include "jsonout.h"
#include "meta_keys.h"
#include "metric_motion.h"
#include "result_keys.h"
#include "report_internal.h"

/* A metric of a row's setting over its seeds: the mean, and the mean's
 * standard error (0 when one seed measured it). */
static double seeds_of(const report_row *r, const char *key, double *se)
{
    const cJSON *sd = cJSON_GetObjectItemCaseSensitive(r->j, "seeds");
    double v = jsonout_num(cJSON_GetObjectItemCaseSensitive(sd, "mean"), key);
    double e = jsonout_num(cJSON_GetObjectItemCaseSensitive(sd, "stderr"), key);
    if (se)
        *se = isfinite(e) ? e : 0;
    return isfinite(v) ? v : jsonout_num(cJSON_GetObjectItemCaseSensitive(r->j, "metrics"), key);
}

/* The row's motion block's sub-object value (flicker.truth_noise, ...). */
static double motion_num(const report_row *r, const char *group, const char *key)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(r->j, "motion");
    return jsonout_num(cJSON_GetObjectItemCaseSensitive(m, group), key);
}

/* Two settings' flicker told apart: more than 2 standard errors of the
 * difference of their means over seeds. */
static int flicker_apart(const report_row *a, const report_row *b)
{
    double sa, sb, va = seeds_of(a, "flicker", &sa), vb = seeds_of(b, "flicker", &sb);
    return fabs(va - vb) > 2 * sqrt(sa * sa + sb * sb);
}

/* Up to four curves of one per-frame (or per-pair) array of the rows'
 * motion block, as an inline SVG: x the frame, y the value. */
static void curves(FILE *f, const report_scene *s, const report_row *const *rows, const char *const *names,
                   int n, const char *key, const char *title, int from_zero)
{
    static const char *const colours[4] = {"#1f77b4", "#d62728", "#2ca02c", "#7f7f7f"};
    const int W = 420, H = 180, L = 48, B = 24, T = 18;
    double lo = INFINITY, hi = -INFINITY;
    int len = 0;
    for (int c = 0; c < n; c++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(rows[c]->j, "motion"), key);
        len = cJSON_GetArraySize(a) > len ? cJSON_GetArraySize(a) : len;
        for (const cJSON *v = a ? a->child : NULL; v; v = v->next)
            if (cJSON_IsNumber(v))
                lo = fmin(lo, v->valuedouble), hi = fmax(hi, v->valuedouble);
    }
    if (len < 2 || !(hi >= lo))
        return;
    if (from_zero)
        lo = fmin(lo, 0);
    else /* an error's change along the path, not its size: a tenth of the range either side */
        lo -= 0.1 * (hi - lo), hi += 0.1 * (hi - lo) / 1.1;
    if (hi - lo < 1e-9)
        hi = lo + 1e-3;
    fprintf(f, "<figure class=\"plot\"><svg width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
               "role=\"img\"><title>", W, H, W, H);
    esc_html(f, title);
    fprintf(f, " (%s)</title>", s->sc->name);
    fprintf(f, "<text x=\"%d\" y=\"12\" font-size=\"11\">", L);
    esc_html(f, title);
    fprintf(f, "</text><line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"#000\"/>"
               "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"#000\"/>",
            L, H - B, W - 8, H - B, L, T, L, H - B);
    fprintf(f, "<text x=\"2\" y=\"%d\" font-size=\"10\">%.3g</text><text x=\"2\" y=\"%d\" "
               "font-size=\"10\">%.3g</text><text x=\"%d\" y=\"%d\" font-size=\"10\">frame %d</text>",
            T + 8, hi, H - B, lo, W - 70, H - 6, len - 1);
    for (int c = 0; c < n; c++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(rows[c]->j, "motion"), key);
        fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" points=\"", colours[c % 4]);
        int k = 0;
        for (const cJSON *v = a ? a->child : NULL; v; v = v->next, k++)
            if (cJSON_IsNumber(v))
                fprintf(f, "%.1f,%.1f ", L + (double)k * (W - 8 - L) / (len - 1),
                        H - B - (v->valuedouble - lo) / (hi - lo) * (H - B - T));
        fprintf(f, "\"/><text x=\"%d\" y=\"%d\" font-size=\"10\" fill=\"%s\">", L + 8 + 100 * c, H - 6 - 0,
                colours[c % 4]);
        esc_html(f, names[c]);
        fputs("</text>", f);
    }
    fputs("</svg></figure>\n", f);
}

/* The rows a path view's section speaks of: the design default, the
 * least flicker (a candidate's, over its seeds) and the converged SSAO;
 * 0 when no candidate has a flicker. */
static int motion_rows(const report_scene *s, const report_row **def, const report_row **best,
                       const report_row **conv)
{
    *def = s->def >= 0 ? &s->rows[s->def] : NULL, *best = NULL, *conv = NULL;
    if (!s->sc->frames)
        return 0;
    for (int i = 0; i < s->n; i++) {
        const report_row *r = &s->rows[i];
        double v = seeds_of(r, "flicker", NULL);
        if (r->pt->converged && r->pt->radius_scale == 1.0 && r->pt->renderer == 0 &&
            r->pt->method == SSAO_METHOD_SSAO && !*conv)
            *conv = r;
        if (!report_candidate(r->pt) || !isfinite(v))
            continue;
        if (!*best || v < seeds_of(*best, "flicker", NULL))
            *best = r;
    }
    return *best != NULL;
}

/* report/STEM-ID-motion.gif from the point's frames (SWEEP_FRAMES_SUFFIX):
 * its AO, the reference's and the error, each frame of the path. */
static int write_gif(const char *dir, const sweep_plan *p, const report_scene *s, const report_row *r,
                     ao_error *err)
{
    char in[1400], out[1600];
    sweep_point_path(dir, p, r->pt, SWEEP_FRAMES_SUFFIX, in, sizeof in);
    snprintf(out, sizeof out, "%s/report/%s-%s-motion.gif", dir, s->stem, r->pt->id);
    int w = s->sc->width, h = s->sc->height, n = s->sc->frames;
    if (!fs_exists(in)) {
        unlink(out); /* an older report's GIF is not of these frames */
        return 0;    /* no frames kept (results from elsewhere): the section says so */
    }
    image *st = sweep_point_image(dir, p, r->pt, SWEEP_FRAMES_SUFFIX, err);
    if (!st)
        return -1;
    const char *nf = image_get_meta(st, META_FRAMES);
    const float *ao = image_channel(st, "ao"), *ref = image_channel(st, "ref"), *mask = image_channel(st, "mask");
    if (!nf || atoi(nf) != n || st->width != w || st->height != h * n || !ao || !ref || !mask) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not this view's %d frames of %dx%d (ao, ref, mask)", in, n, w, h);
        image_destroy(st);
        return -1;
    }
    unsigned char **g = calloc((size_t)n, sizeof *g);
    int rc = g ? 0 : -1;
    for (int k = 0; rc == 0 && k < n; k++) {
        size_t o = (size_t)k * w * h;
        metric_frame f = {.test = ao + o, .ref = ref + o, .mask = mask + o};
        if (!(g[k] = metric_motion_gif_frame(&f, w, h)))
            rc = -1;
    }
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    /* The path's own rate, at most the GIF's 50 a second. */
    if (rc == 0)
        rc = image_write_gif((const unsigned char *const *)g, n, 3 * w, h, 12, out, err);
    for (int k = 0; g && k < n; k++)
        free(g[k]);
    free(g);
    image_destroy(st);
    return rc;
}

int report_motion_images(const char *dir, const sweep_plan *p, const report_scene *s, ao_error *err)
{
    const report_row *def, *best, *conv;
    if (!motion_rows(s, &def, &best, &conv))
        return 0;
    int rc = def ? write_gif(dir, p, s, def, err) : 0;
    if (rc == 0 && best != def)
        rc = write_gif(dir, p, s, best, err);
    return rc;
}

/* The frames playing: SSAO, the reference and the error, side by side. */
static void playing(FILE *f, const char *dir, const report_scene *s, const report_row *r, const char *what)
{
    char url[1200], lab[96], file[1600];
    report_file_url(url, sizeof url, s->stem, r->pt->id, "-motion.gif");
    report_short_label(r->plan, r->pt, lab, sizeof lab);
    snprintf(file, sizeof file, "%s/report/%s-%s-motion.gif", dir, s->stem, r->pt->id);
    if (!fs_exists(file)) {
        fputs("<p class=\"note\">", f);
        esc_html(f, what);
        fputs(" (", f);
        esc_html(f, lab);
        fputs("): its frames are not in this folder (", f);
        esc_html(f, r->pt->id);
        fputs(SWEEP_FRAMES_SUFFIX "), so they do not play here.</p>\n", f);
        return;
    }
    fprintf(f, "<figure><img src=\"%s\" alt=\"the frames playing\" style=\"max-width:100%%\">"
               "<figcaption>", url);
    esc_html(f, what);
    fputs(" (", f);
    esc_html(f, lab);
    fputs("): its AO, the reference's and the error (blue too dark, red too bright, full at "
          "0.25), each frame of the path</figcaption></figure>\n", f);
}

/* A path view whose flicker the truth could not resolve for any setting
 * (its rows say not_measured): no number, and no pick, but a sentence. */
static void not_measured_note(FILE *f, const report_scene *s)
{
    for (int i = 0; i < s->n; i++) {
        const cJSON *fl = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(s->rows[i].j, ROW_MOTION), "flicker");
        if (!jsonout_str(fl, SWEEP_NOT_MEASURED_KEY))
            continue;
        fprintf(f, "<h3>In motion</h3>\n<p class=\"note\">A camera path of %d frames, whose flicker "
                   "and consistency are <b>not measured</b> for any setting: the reference's noise on a "
                   "frame-to-frame difference (%.4f) is over half of the raw change it must be taken "
                   "off. Lower <code>reference.path_stderr</code> (reports/README.md, \"The sweep "
                   "file\").</p>\n", s->sc->frames, jsonout_num(fl, "truth_noise"));
        return;
    }
}

void report_motion_section(FILE *f, const char *dir, const sweep_plan *p, const report_scene *s)
{
    (void)p;
    const report_row *def, *best, *conv;
    if (s->n == 0 || !motion_rows(s, &def, &best, &conv)) {
        if (s->n > 0 && s->sc->frames)
            not_measured_note(f, s);
        return;
    }
    fprintf(f, "<h3>In motion</h3>\n<p>A camera path of %d frames; each setting drew every frame "
               "(its image above is the last). <b>Flicker</b>: between consecutive frames, the rms of "
               "the setting's change minus the truth's at the same surface points (each pixel taken "
               "back to its point by the reference's depth; disocclusions left out), corrected for "
               "the reference's noise. <b>Consistency</b>: the same between frames half the path "
               "apart. Means over the seeds.",
            s->sc->frames);
    double tn = motion_num(best, "flicker", "truth_noise");
    double bv = seeds_of(best, "flicker", NULL);
    if (isfinite(tn))
        fprintf(f, " The truth's noise on a frame-to-frame difference is %.4f, %s the least flicker "
                   "(%.4f).", tn, tn < bv ? "under" : "<b>not under</b>", bv);
    fputs("</p>\n<p>", f);
    char lab[96];
    report_short_label(best->plan, best->pt, lab, sizeof lab);
    fputs("Least flicker: <b>", f), esc_html(f, lab);
    fprintf(f, "</b> (%.4f)", bv);
    int ties = 0;
    for (int i = 0; i < s->n; i++) {
        const report_row *r = &s->rows[i];
        if (r == best || !report_candidate(r->pt) || !isfinite(seeds_of(r, "flicker", NULL)) ||
            flicker_apart(r, best))
            continue;
        report_short_label(r->plan, r->pt, lab, sizeof lab);
        fputs(ties++ ? ", " : "; a tie (within 2 standard errors over the seeds) with ", f);
        esc_html(f, lab);
    }
    if (s->seeds < 2)
        fputs(" (<b>one seed</b>: the flicker's spread over seeds is not measured, so no tie can be "
              "told and another seed may pick another setting; ssao.seed lists seeds to measure it)", f);
    if (def && def != best) {
        double dv = seeds_of(def, "flicker", NULL);
        fprintf(f, "; the design default's is %.4f", dv);
        if (isfinite(dv) && isfinite(bv) && dv > 0)
            fprintf(f, " (%.0f%% of it remains)", 100 * bv / dv);
    }
    if (conv)
        fprintf(f, "; the converged SSAO's, screen space alone with no sampling to flicker, is %.4f",
                seeds_of(conv, "flicker", NULL));
    fputs(".</p>\n", f);
    if (def)
        playing(f, dir, s, def, "The design default");
    if (best != def)
        playing(f, dir, s, best, "Least flicker");
    const report_row *cr[3];
    const char *names[3];
    int nc = 0;
    if (def)
        cr[nc] = def, names[nc++] = "design default";
    if (best != def)
        cr[nc] = best, names[nc++] = "least flicker";
    if (conv)
        cr[nc] = conv, names[nc++] = "converged";
    fputs("<div>", f);
    curves(f, s, cr, names, nc, "per_frame_rmse", "rmse per frame", 0);
    curves(f, s, cr, names, nc, "per_pair_flicker", "flicker per pair of frames", 1);
    fputs("</div>\n", f);
}

void report_motion_columns(FILE *f, const report_scene *s, const report_row *r)
{
    if (!s->sc->frames)
        return;
    static const char *const keys[3] = {"flicker", "consistency", "path_rmse"};
    for (int k = 0; k < 3; k++) {
        double v = seeds_of(r, keys[k], NULL);
        if (isfinite(v))
            fprintf(f, "<td data-v=\"%.9g\">%.4f</td>", v, v);
        else
            fputs("<td data-v=\"\">-</td>", f);
    }
}
