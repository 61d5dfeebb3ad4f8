/* report_plots: a scene's plot data (.dat) and its gnuplot script. */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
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
#include "metric.h"
#include "report_model.h"
#include "report_svg.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "version.h"
#include "report_internal.h"

int report_by_time(const void *a, const void *b)
{
    const report_row *x = *(const report_row *const *)a, *y = *(const report_row *const *)b;
    return (x->seconds > y->seconds) - (x->seconds < y->seconds);
}

/* A point's sample count: a built-in method's first setting (the design's
 * kernel), a user shader's kernel. */
static int sample_count(const sweep_point *q)
{
    return q->renderer ? q->kernel : (int)q->params[0];
}

/* The design's SSAO at the design's settings but (maybe) its kernel. */
static int design_but_kernel(const sweep_point *q, const sweep_point *D)
{
    if (q->converged || q->renderer || q->method != SSAO_METHOD_SSAO)
        return 0;
    for (int k = 1; k < SWEEP_MAX_PARAMS; k++)
        if (q->params[k] != D->params[k])
            return 0;
    return 1;
}

/* A line's band: the error's spread over seeds (the typical one from one
 * seed), 0 where the seed draws nothing of the image. */
static double band_of(const report_row *r)
{
    return isfinite(r->err_sd) ? r->err_sd : 0;
}

static int by_kernel(const void *a, const void *b)
{
    const report_row *x = *(const report_row *const *)a, *y = *(const report_row *const *)b;
    return (sample_count(x->pt) > sample_count(y->pt)) - (sample_count(x->pt) < sample_count(y->pt));
}

static int by_radius(const void *a, const void *b)
{
    const report_row *x = *(const report_row *const *)a, *y = *(const report_row *const *)b;
    return (x->pt->radius_scale > y->pt->radius_scale) - (x->pt->radius_scale < y->pt->radius_scale);
}

/* ---- plots -------------------------------------------------------------- */

/* One data file per scene: a block per plot (gnuplot's index). */
int report_write_scene_data(const char *dir, const report_scene *s, int *blocks, ao_error *err)
{
    char path[1400], tmp[1500];
    snprintf(path, sizeof path, "%s/report/%s.dat", dir, s->stem);
    FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
    if (!f)
        return -1;
    /* index 0: every setting; columns: ms err rmse banding noise kernel
     * radius_scale method sampling pareto label ms_lo ms_hi fetches default */
    fprintf(f, "# ms %s rmse banding noise kernel radius_scale method_rmse sampling_rmse pareto label "
               "ms_lo ms_hi fetches_per_pixel is_default\n", s->metric);
    for (int i = 0; i < s->n; i++) {
        const report_row *r = &s->rows[i];
        if (!report_candidate(r->pt))
            continue;
        char lab[64];
        report_short_label(r->plan, r->pt, lab, sizeof lab);
        blocks[BLOCK_SETTINGS]++;
        fprintf(f, "%.6g %.6g %.6g %.6g %.6g %d %g %.6g %.6g %d \"%s\" %.6g %.6g %.6g %d\n", r->seconds * 1e3,
                r->err, r->rmse, r->banding, r->noise, sample_count(r->pt), r->pt->radius_scale,
                r->method, r->sampling, r->pareto, lab, r->t_lo * 1e3, r->t_hi * 1e3, r->fetches,
                r->pt->is_default);
    }
    /* index 1: the Pareto front, by time. */
    fprintf(f, "\n\n");
    const report_row **front = malloc((size_t)(s->n ? s->n : 1) * sizeof *front);
    int nf = 0;
    for (int i = 0; front && i < s->n; i++)
        if (s->rows[i].pareto && report_candidate(s->rows[i].pt))
            front[nf++] = &s->rows[i];
    if (front)
        qsort(front, (size_t)nf, sizeof *front, report_by_time);
    for (int i = 0; i < nf; i++) {
        char lab[64];
        report_short_label(front[i]->plan, front[i]->pt, lab, sizeof lab);
        fprintf(f, "%.6g %.6g \"%s\"\n", front[i]->seconds * 1e3, front[i]->err, lab);
    }
    blocks[BLOCK_FRONT] = nf;
    free(front);
    /* index 2..5: against kernel size, one block per noise/blur pair at the
     * design's radius, range check and bias. */
    const sweep_point D = sweep_design_point(0);
    const int pairs[4][2] = {{D.noise, D.blur}, {-1, D.blur}, {D.noise, -1}, {-1, -1}};
    const report_row **line = malloc((size_t)(s->n ? s->n : 1) * sizeof *line);
    for (int pi = 0; pi < 4 && line; pi++) {
        fprintf(f, "\n\n");
        int nl = 0;
        for (int i = 0; i < s->n; i++) {
            const sweep_point *q = s->rows[i].pt;
            if (design_but_kernel(q, &D) && q->radius_scale == 1.0 &&
                q->noise == pairs[pi][0] && q->blur == pairs[pi][1])
                line[nl++] = &s->rows[i];
        }
        qsort(line, (size_t)nl, sizeof *line, by_kernel);
        /* The fifth column: the error's spread over seeds (the band). */
        for (int i = 0; i < nl; i++)
            fprintf(f, "%d %.6g %.6g %.6g %.6g\n", sample_count(line[i]->pt), line[i]->err,
                    line[i]->banding, line[i]->noise, band_of(line[i]));
        blocks[BLOCK_KERNEL_FIRST + pi] = nl;
        if (nl == 0) /* keeps an empty block a block: gnuplot's index counts them */
            fprintf(f, "NaN NaN NaN NaN NaN\n");
    }
    /* index 6: against radius, the design's other settings. */
    fprintf(f, "\n\n");
    int nl = 0;
    for (int i = 0; line && i < s->n; i++) {
        const sweep_point *q = s->rows[i].pt;
        if (design_but_kernel(q, &D) && q->params[0] == D.params[0] && q->noise == D.noise &&
            q->blur == D.blur)
            line[nl++] = &s->rows[i];
    }
    if (line)
        qsort(line, (size_t)nl, sizeof *line, by_radius);
    for (int i = 0; i < nl; i++)
        fprintf(f, "%g %.6g %.6g %.6g %.6g\n", line[i]->pt->radius_scale, line[i]->err,
                line[i]->banding, line[i]->noise, band_of(line[i]));
    blocks[BLOCK_RADIUS] = nl;
    if (nl == 0)
        fprintf(f, "NaN NaN NaN NaN NaN\n");
    free(line);
    return fs_close_commit(f, tmp, path, err);
}

/* Error, banding (when meaningful) and noise against one parameter, from
 * the blocks [first, first + count) of the scene's data, one line each. */
static void plot_panels(FILE *g, const report_scene *s, const int *blocks, int first, int count,
                        const char *const *titles)
{
    static const char *const cols[3] = {"2", "3", "4"};
    const char *names[3] = {s->metric, "banding", "noise"};
    for (int c = 0; c < 3; c++) {
        if (c == 1 && !s->has_banding)
            continue;
        fputs("set title ", g), esc_gnuplot(g, names[c]);
        fputs("; set ylabel ", g), esc_gnuplot(g, names[c]);
        /* Every value 0: a fixed range and words, not an empty y range. */
        int zero = c == 1 && s->banding_zero;
        if (zero)
            fputs("\nset yrange [-1:1]; set label 1 \"banding 0 at every setting:\\nno false contours found\" "
                  "at graph 0.5, 0.75 center", g);
        fputs("\nplot ", g);
        for (int k = 0, lead = 1; k < count; k++)
            if (blocks[first + k] > 0) {
                /* The error's line in its band: mean ± sd over the seeds. */
                if (c == 0)
                    fprintf(g, "%sdat index %d using 1:($2-$5):($2+$5) with filledcurves "
                               "fs transparent solid 0.2 noborder lc %d notitle",
                            lead ? "" : ", ", first + k, k + 1), lead = 0;
                fprintf(g, "%sdat index %d using 1:%s with linespoints pt 7 lc %d title ",
                        lead ? "" : ", ", first + k, cols[c], k + 1);
                esc_gnuplot(g, titles[k]);
                lead = 0;
            }
        fputc('\n', g);
        if (zero)
            fputs("unset label 1; set autoscale y\n", g);
    }
}

/* "set title 'SCENE: WHAT'" (or multiplot's "title ..."), the scene's
 * name as data: gnuplot runs in report/ and names its files by stems. */
static void plot_title(FILE *g, const char *cmd, const char *scene, const char *what,
                       const char *font)
{
    char t[1024];
    snprintf(t, sizeof t, "%s: %s", scene, what);
    fprintf(g, "%s ", cmd);
    esc_gnuplot(g, t);
    fprintf(g, "%s\n", font);
}

/* The scene's plots; one with no data is left out (and so is its figure). */
void report_plot_scene(FILE *g, const report_scene *s, const int *blocks)
{
    const char *n = s->sc->name, *st = s->stem, *m = s->metric;
    char what[256];
    int panels = s->has_banding ? 3 : 2;
    fprintf(g, "dat = '%s.dat'\n", st);
    /* A plot of one point says nothing: every plot needs two. */
    if (blocks[BLOCK_SETTINGS] > 1 && blocks[BLOCK_FRONT] > 0) {
        /* Error against time, Pareto front labelled. */
        fprintf(g, "set output '%s-time.png'\n", st);
        snprintf(what, sizeof what, "%s against frame time (Pareto front in red)", m);
        plot_title(g, "set title", n, what, "");
        fprintf(g, "set xlabel 'frame time (ms: the AO passes, median of the interleaved rounds; "
                   "bars: the interval ties are judged by)'; set ylabel '%s'\n", m);
        fprintf(g, "set logscale x; set key outside right top\n");
        /* Labels of the front alternately above and below its points, so
         * that neighbours do not overlap (an empty series is never
         * plotted: gnuplot 5.4 can crash on one). */
        fprintf(g, "plot dat index 0 using 1:2:12:13 with xerrorbars pt 7 ps 0.8 lc rgb '#888888' title 'settings', \\\n"
                   "     dat index 1 using 1:2 with linespoints pt 7 lw 2 lc rgb '#cc2222' title 'Pareto front', \\\n"
                   "     dat index 0 using ($15 > 0 ? $1 : 1/0):2 with points pt 12 ps 2.5 lw 2 lc rgb '#2255cc' "
                   "title 'design default', \\\n"
                   "     dat index 1 every 2 using 1:2:3 with labels offset 0.8,0.7 left font ',8' notitle");
        if (blocks[BLOCK_FRONT] > 1)
            fprintf(g, ", \\\n     dat index 1 every 2::1 using 1:2:3 with labels offset 0.8,-0.9 left "
                       "font ',8' notitle");
        fputc('\n', g);
        fprintf(g, "unset logscale x\n");
    }
    if (blocks[BLOCK_SETTINGS] > 1) {
        /* The cost no machine changes: error against texture fetches. */
        fprintf(g, "set output '%s-fetches.png'\n", st);
        snprintf(what, sizeof what, "%s against texture fetches per pixel (the machine-independent "
                 "cost; Pareto front by time in red)", m);
        plot_title(g, "set title", n, what, "");
        fprintf(g, "set xlabel 'texture fetches per pixel (AO passes)'; set ylabel '%s'\n", m);
        fprintf(g, "set logscale x; set key outside right top\n");
        fprintf(g, "plot dat index 0 using 14:2 with points pt 7 ps 0.8 lc rgb '#888888' title 'settings', \\\n"
                   "     dat index 0 using ($10 > 0 ? $14 : 1/0):2 with points pt 7 ps 1.2 lc rgb '#cc2222' "
                   "title 'on the time front', \\\n"
                   "     dat index 0 using ($15 > 0 ? $14 : 1/0):2 with points pt 12 ps 2.5 lw 2 lc rgb '#2255cc' "
                   "title 'design default'\n");
        fprintf(g, "unset logscale x\n");
    }
    int kernel_line = 0; /* a line of two kernels at least */
    for (int b = BLOCK_KERNEL_FIRST; b <= BLOCK_KERNEL_LAST; b++)
        kernel_line |= blocks[b] > 1;
    if (kernel_line) {
        const sweep_point D = sweep_design_point(0);
        char t[4][48];
        snprintf(t[0], sizeof t[0], "noise %d, blur %d", D.noise, D.blur);
        snprintf(t[1], sizeof t[1], "no noise, blur %d", D.blur);
        snprintf(t[2], sizeof t[2], "noise %d, no blur", D.noise);
        snprintf(t[3], sizeof t[3], "no noise, no blur");
        const char *const pairs[4] = {t[0], t[1], t[2], t[3]};
        fprintf(g, "set output '%s-kernel.png'\n", st);
        fprintf(g, "set multiplot layout 1,%d", panels);
        plot_title(g, " title", n, "against kernel size (radius, range check, bias at the "
                   "design values)", "");
        fprintf(g, "set logscale x 2; set xlabel 'kernel size'; set key inside top right font ',8'\n");
        plot_panels(g, s, blocks, BLOCK_KERNEL_FIRST, 4, pairs);
        fprintf(g, "unset multiplot; unset logscale x\n");
    }
    if (blocks[BLOCK_RADIUS] > 1) { /* a line needs two radii */
        const sweep_point D = sweep_design_point(0);
        char t[64];
        snprintf(t, sizeof t, "kernel %d, noise %d, blur %d", sample_count(&D), D.noise, D.blur);
        const char *const one[1] = {t};
        fprintf(g, "set output '%s-radius.png'\n", st);
        fprintf(g, "set multiplot layout 1,%d", panels);
        snprintf(what, sizeof what, "against the radius (times the scene radius %g), each "
                 "against its own reference", s->sc->ao_radius);
        plot_title(g, " title", n, what, "");
        fprintf(g, "set xlabel 'radius / scene radius'; set key inside top right font ',8'\n");
        plot_panels(g, s, blocks, BLOCK_RADIUS, 1, one);
        fprintf(g, "unset multiplot\n");
    }
    if (blocks[BLOCK_SETTINGS] > 1) {
        /* The method's bias beside the sampling error, per setting. */
        fprintf(g, "set output '%s-split.png'\n", st);
        plot_title(g, "set title", n, "error of each method's converged setting against ray "
                   "tracing (the method) beside each setting's distance from it (sampling)",
                   " font ',9'");
        fprintf(g, "set style data histograms; set style histogram clustered gap 1; "
                   "set style fill solid 0.8 border -1; set boxwidth 0.9\n");
        fprintf(g, "set xtics rotate by -60 font ',7'; set xlabel ''; set ylabel 'rmse'; "
                   "set key outside top center horizontal\n");
        fprintf(g, "plot dat index 0 using 8:xtic(11) title 'method (converged vs ray traced)' "
                   "lc rgb '#4477aa', '' index 0 using 9 title 'sampling (setting vs converged)' "
                   "lc rgb '#ee8866'\n");
        fprintf(g, "set style data points; set xtics norotate font ''; set key inside top right\n");
    }
}

/* Moves every regular file of the private folder into folder (rename:
 * whatever had the name there, a planted link or FIFO, loses it, and its
 * target is never opened), then removes the private folder. */
static int move_out(const char *priv, const char *folder, int keep, ao_error *err)
{
    DIR *d = opendir(priv);
    int rc = 0;
    for (struct dirent *e; d && (e = readdir(d)) != NULL;) {
        char from[2400], to[2400];
        struct stat st;
        snprintf(from, sizeof from, "%s/%s", priv, e->d_name);
        snprintf(to, sizeof to, "%s/%s", folder, e->d_name);
        if (lstat(from, &st) != 0 || S_ISDIR(st.st_mode))
            continue;
        if (keep && S_ISREG(st.st_mode) && rename(from, to) == 0)
            continue;
        if (keep && S_ISREG(st.st_mode) && rc == 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: cannot replace: %s", to, strerror(errno));
            rc = -1;
        }
        unlink(from);
    }
    if (d)
        closedir(d);
    rmdir(priv);
    return rc;
}

/* Runs gnuplot on the script with its output in log (warnings are for the
 * log, not the terminal); a failure is an error naming gnuplot's last line.
 * gnuplot runs in a fresh private folder inside the script's (mkdtemp:
 * nothing planted can be there), reads the script and its data from the
 * script's folder by its load path, and writes only into the private
 * folder; its PNGs and its log are then renamed into place. So a link or
 * FIFO planted at a plot's or the log's name is replaced, never written
 * through or waited on, and the script names no path from outside. */
int report_run_gnuplot(const char *gnuplot, const char *folder, const char *script,
                       const char *log, ao_error *err)
{
    char priv[1400], plog[1500];
    const char *logname = strrchr(log, '/') ? strrchr(log, '/') + 1 : log;
    snprintf(priv, sizeof priv, "%s/.gnuplot.XXXXXX", folder);
    if (!mkdtemp(priv)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot make a folder for gnuplot: %s", folder,
                     strerror(errno));
        return -1;
    }
    snprintf(plog, sizeof plog, "%s/%s", priv, logname); /* renamed to log with the PNGs */
    int lfd = open(plog, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    fflush(NULL);
    pid_t pid = lfd < 0 ? -1 : fork();
    if (pid == 0) {
        dup2(lfd, STDERR_FILENO);
        dup2(lfd, STDOUT_FILENO);
        if (chdir(priv) != 0) {
            fprintf(stderr, "cannot enter %s: %s\n", priv, strerror(errno));
            _exit(127);
        }
        execlp(gnuplot, gnuplot, "-e", "set loadpath '..'", "../plots.gp", (char *)NULL);
        fprintf(stderr, "cannot run %s: %s\n", gnuplot, strerror(errno));
        _exit(127);
    }
    if (lfd >= 0)
        close(lfd);
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) ||
        WEXITSTATUS(status) != 0) {
        char last[300] = "";
        FILE *l = fopen(plog, "r");
        char line[300];
        while (l && fgets(line, sizeof line, l))
            if (line[0] != '\n')
                snprintf(last, sizeof last, "%s", line);
        if (l)
            fclose(l);
        last[strcspn(last, "\n")] = '\0';
        /* The log alone is kept, for the reader of the message. */
        if (rename(plog, log) != 0)
            unlink(plog);
        move_out(priv, folder, 0, NULL);
        ao_error_set(err, AO_ERR_INTERNAL, "%s: gnuplot failed (exit %d): %s (the whole log: %s)",
                     script, WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                     last[0] ? last : "no output; is gnuplot installed?", log);
        return -1;
    }
    return move_out(priv, folder, 1, err);
}
