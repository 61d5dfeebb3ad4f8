/* sweep_race: which seeds a raced sweep renders (sweep.h, "Racing"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "jsonout.h"
#include "result_keys.h"
#include "strlist.h"
#include "sweep.h"

const char *const SWEEP_RACE_STATUS[SWEEP_RACE_STATUS_COUNT] = {
    [SWEEP_RACE_RUNNING] = "running",
    [SWEEP_RACE_OFF_FRONT] = "off the front",
    [SWEEP_RACE_ON_FRONT] = "decided",
    [SWEEP_RACE_AT_CAP] = "at the cap",
    [SWEEP_RACE_EVERY_SEED] = "every seed",
    [SWEEP_RACE_NOT_RACED] = "not raced",
};

/* One setting of a view: its seeds' points in plan order, the numbers it
 * has so far, over its rendered seeds (a prefix of plan->seeds). */
typedef struct setting {
    int first;             /* its first seed's point */
    int members[SWEEP_MAX_SEEDS];
    int count;             /* planned seeds */
    int seeds;             /* rendered, from the first on */
    double err[2], u[2];   /* the mean of each raced number and its uncertainty */
    double fetches;
    int every;             /* the design default: every seed */
    int contender;         /* on the page's front as it stands (no setting of no more
                            * fetches better by 2 combined uncertainties: report_err_cmp) */
} setting;

/* The numbers the race reads of a row: the view's error (as the report
 * ranks it: rmse, or the view's first meaningful metric), the reference's
 * share of its uncertainty, a path view's flicker, and the cost. */
static void row_numbers(const sweep_plan *p, const sweep_point *q, const cJSON *row, double v[2],
                        double *ref_u, double *fetches)
{
    const sweep_scene *sc = &p->scenes[q->scene];
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(row, ROW_METRICS);
    char metric[64] = "rmse";
    if (!strlist_has(sc->metrics, "rmse"))
        snprintf(metric, sizeof metric, "%.*s", (int)strcspn(sc->metrics, ","), sc->metrics);
    v[0] = jsonout_num(m, metric);
    v[1] = sc->frames > 0 ? jsonout_num(m, "flicker") : NAN;
    double rn = jsonout_num(m, "ref_noise"), px = jsonout_num(m, "valid_pixels");
    *ref_u = (strcmp(metric, "rmse") == 0 || strcmp(metric, "mae") == 0) && rn >= 0 && px > 0
                 ? rn / sqrt(px) : 0;
    *fetches = jsonout_num(row, ROW_FETCHES_PER_PIXEL);
}

/* How a setting a compares with one of no more fetches b in number k:
 * b clearly better (its mean below a's by more than SWEEP_RACE_SIGMAS of
 * their combined uncertainty), a clearly better, a tie resolved (that
 * interval within SWEEP_RACE_TIE of the error: no seed would make either a
 * better choice), or not yet told. */
typedef enum versus { B_BETTER, A_BETTER, TIED, UNTOLD } versus;
static versus compare(const setting *a, const setting *b, int k)
{
    double w = SWEEP_RACE_SIGMAS * sqrt(a->u[k] * a->u[k] + b->u[k] * b->u[k]);
    double d = a->err[k] - b->err[k];
    if (d > w)
        return B_BETTER;
    if (d < -w)
        return A_BETTER;
    if (w <= SWEEP_RACE_TIE * fmax(fabs(a->err[k]), fabs(b->err[k])))
        return TIED;
    /* Both at the exhaustive count and still untold: more seeds, up to the
     * cap, only where the cap would tell them apart (their interval, each
     * at the cap, narrower than the difference); else a tie no seed within
     * reach resolves. */
    if (a->seeds >= SWEEP_DEFAULT_SEEDS && b->seeds >= SWEEP_DEFAULT_SEEDS) {
        if (!a->contender || !b->contender)
            return TIED; /* past the exhaustive count, seeds go to the front's ties alone */
        double wc = SWEEP_RACE_SIGMAS * sqrt((a->u[k] * a->u[k] * a->seeds + b->u[k] * b->u[k] * b->seeds) /
                                             SWEEP_RACE_CAP);
        if (!(fabs(d) > wc))
            return TIED;
    }
    return UNTOLD;
}

/* Where setting g stands in number k among the view's settings: off the
 * front (one of no more fetches is clearly better: *by names it), decided
 * (clearly better than, or tied beyond telling with, every setting of no
 * more fetches: no seed within reach changes that), or undecided. */
static sweep_race_status standing(const setting *s, int n, int g, int k, int *by)
{
    const setting *a = &s[g];
    int on = 1;
    for (int h = 0; h < n; h++) {
        const setting *b = &s[h];
        if (h == g || b->seeds == 0 || !isfinite(b->err[k]) || !(b->fetches <= a->fetches))
            continue;
        versus v = compare(a, b, k);
        /* A tie never puts a setting off the front: ties chain (each of
         * kernels 8, 16, 32 and 64 tied with the next, 64 clearly better
         * than 8), and the page keeps tied settings on its front. */
        if (v == B_BETTER) {
            *by = b->first;
            return SWEEP_RACE_OFF_FRONT;
        }
        if (v == UNTOLD)
            on = 0;
    }
    return on ? SWEEP_RACE_ON_FRONT : SWEEP_RACE_RUNNING;
}

/* g's standing in every number it is judged by (the error; a path
 * view's flicker too): decided only when decided in each. */
static sweep_race_status judged(const setting *s, int n, int g, int *by)
{
    int b0 = -1, b1 = -1;
    sweep_race_status a = standing(s, n, g, 0, &b0);
    sweep_race_status b = isfinite(s[g].err[1]) ? standing(s, n, g, 1, &b1) : a;
    if (a == SWEEP_RACE_OFF_FRONT && b == SWEEP_RACE_OFF_FRONT) {
        *by = b0 >= 0 ? b0 : b1;
        return SWEEP_RACE_OFF_FRONT;
    }
    if (a == SWEEP_RACE_RUNNING || b == SWEEP_RACE_RUNNING)
        return SWEEP_RACE_RUNNING;
    /* On the front in one number, or clear of it: is any dearer setting
     * still in the race untold against this one? Then this one's seeds
     * are what tells it (the cheapest setting, on the front by default,
     * would otherwise stop at one seed and leave every other untold). */
    for (int h = 0; h < n; h++) {
        const setting *d = &s[h];
        if (h == g || d->seeds == 0 || !(d->fetches >= s[g].fetches) || !(d->fetches > 0))
            continue;
        for (int k = 0; k < 2; k++) {
            int x = -1;
            if (isfinite(d->err[k]) && isfinite(s[g].err[k]) && compare(d, &s[g], k) == UNTOLD &&
                standing(s, n, h, k, &x) != SWEEP_RACE_OFF_FRONT)
                return SWEEP_RACE_RUNNING;
        }
    }
    return SWEEP_RACE_ON_FRONT;
}

static void race_view(const sweep_plan *p, int si, const cJSON *const *row_of_point,
                      sweep_race_out *out, setting *s, int *view)
{
    /* The view's points: a setting's seeds are found among them alone. */
    int nv = 0, n = 0;
    for (int i = 0; i < p->point_count; i++)
        if (p->points[i].scene == si)
            view[nv++] = i;
    for (int vi = 0; vi < nv; vi++) {
        int i = view[vi];
        const sweep_point *q = &p->points[i];
        double typical = 0;
        int seeded = !q->converged && sweep_point_seeded(p, q, &typical, NULL);
        if (!seeded) { /* one image whatever the seed: rendered once */
            out[i] = (sweep_race_out){.needed = 1, .status = SWEEP_RACE_NOT_RACED, .by = -1,
                                      .seeds = row_of_point[i] != NULL};
            continue;
        }
        if (!q->first_seed)
            continue;
        setting *g = &s[n++];
        memset(g, 0, sizeof *g);
        g->first = i, g->every = q->is_default || q->race_every;
        /* Its seeds, in the plan's order. */
        for (int k = 0; k < p->seed_count; k++)
            for (int vj = 0; vj < nv; vj++) {
                const sweep_point *o = &p->points[view[vj]];
                if (o->seed == p->seeds[k] && sweep_same_settings(o, q, 0)) {
                    g->members[g->count++] = view[vj];
                    break;
                }
            }
        while (g->seeds < g->count && row_of_point[g->members[g->seeds]])
            g->seeds++;
        double sum[2] = {0}, sum2[2] = {0}, ref_u = 0, fetches = NAN;
        for (int k = 0; k < g->seeds; k++) {
            double v[2], ru, f;
            row_numbers(p, &p->points[g->members[k]], row_of_point[g->members[k]], v, &ru, &f);
            for (int c = 0; c < 2; c++)
                sum[c] += v[c], sum2[c] += v[c] * v[c];
            ref_u += ru;
            if (k == 0)
                fetches = f;
        }
        g->fetches = fetches;
        for (int c = 0; c < 2; c++) {
            if (g->seeds == 0) {
                g->err[c] = g->u[c] = NAN;
                continue;
            }
            double mu = sum[c] / g->seeds, var = 0;
            if (g->seeds > 1)
                var = fmax(0, (sum2[c] - sum[c] * mu) / (g->seeds - 1));
            /* A few seeds' spread is itself noisy: it is pooled with the
             * method's typical spread (its table's seed_spread, a fraction
             * of the error) as SWEEP_RACE_PRIOR seeds' worth, which alone
             * stands for it at one seed. */
            double typ = typical * fabs(mu), dof = g->seeds - 1;
            double sd = sqrt((dof * var + SWEEP_RACE_PRIOR * typ * typ) / (dof + SWEEP_RACE_PRIOR));
            double ru = c == 0 ? ref_u / g->seeds : 0;
            g->err[c] = mu, g->u[c] = sqrt(sd * sd / g->seeds + ru * ru);
        }
    }
    for (int gi = 0; gi < n; gi++) {
        setting *g = &s[gi];
        g->contender = g->seeds > 0;
        for (int h = 0; h < n && g->contender; h++)
            for (int k = 0; k < 2; k++)
                if (h != gi && s[h].seeds > 0 && s[h].fetches <= g->fetches && isfinite(s[h].err[k]) &&
                    s[h].err[k] + 2 * sqrt(s[h].u[k] * s[h].u[k] + g->u[k] * g->u[k]) < g->err[k])
                    g->contender = 0;
    }
    for (int gi = 0; gi < n; gi++) {
        setting *g = &s[gi];
        sweep_race_status st;
        int by = -1;
        if (g->seeds == 0)
            st = SWEEP_RACE_RUNNING;
        else if (g->every)
            st = SWEEP_RACE_EVERY_SEED;
        else if (!(g->fetches > 0))
            st = SWEEP_RACE_NOT_RACED; /* no cost to race on (a command): every seed */
        else
            st = judged(s, n, gi, &by);
        int want = st == SWEEP_RACE_RUNNING ? g->seeds + 1
                   : st == SWEEP_RACE_EVERY_SEED || st == SWEEP_RACE_NOT_RACED ? SWEEP_DEFAULT_SEEDS
                                                                               : g->seeds;
        if (want > g->count)
            want = g->count;
        if (st == SWEEP_RACE_RUNNING && g->seeds >= g->count)
            st = SWEEP_RACE_AT_CAP;
        for (int k = 0; k < g->count; k++)
            out[g->members[k]] = (sweep_race_out){.needed = k < want, .status = st, .by = by,
                                                  .seeds = g->seeds};
    }
}

int sweep_race(const sweep_plan *p, const int *point_of, const cJSON *const *rows, int nrows,
               sweep_race_out *out)
{
    const cJSON **row_of_point = calloc((size_t)p->point_count + 1, sizeof *row_of_point);
    setting *s = malloc(((size_t)p->point_count + 1) * sizeof *s);
    int *view = malloc(((size_t)p->point_count + 1) * sizeof *view);
    if (!row_of_point || !s || !view) {
        free(row_of_point), free(s), free(view);
        return -1;
    }
    for (int i = 0; i < nrows; i++)
        row_of_point[point_of[i]] = rows[i];
    if (!p->race) {
        /* Not raced: every planned point, as an explicit seed list asks. */
        for (int i = 0; i < p->point_count; i++)
            out[i] = (sweep_race_out){.needed = 1, .status = SWEEP_RACE_NOT_RACED, .by = -1,
                                      .seeds = row_of_point[i] != NULL};
    } else {
        for (int si = 0; si < p->scene_count; si++)
            race_view(p, si, row_of_point, out, s, view);
    }
    free(row_of_point), free(s), free(view);
    return 0;
}

void sweep_race_why(const sweep_plan *p, const sweep_race_out *o, char *buf, size_t size)
{
    switch (o->status) {
    case SWEEP_RACE_OFF_FRONT:
        snprintf(buf, size, "off the front after %d seed%s: %s, of no more fetches, is better by more "
                 "than %g combined standard errors", o->seeds,
                 o->seeds == 1 ? "" : "s", o->by >= 0 ? p->points[o->by].id : "another setting",
                 SWEEP_RACE_SIGMAS);
        break;
    case SWEEP_RACE_ON_FRONT:
        snprintf(buf, size, "decided after %d seed%s: better by more than %g combined standard errors "
                 "than every setting of no more fetches, or tied with them beyond what the cap of %d "
                 "seeds would tell", o->seeds, o->seeds == 1 ? "" : "s", SWEEP_RACE_SIGMAS,
                 SWEEP_RACE_CAP);
        break;
    case SWEEP_RACE_AT_CAP:
        snprintf(buf, size, "undecided at the cap of %d seeds", o->seeds);
        break;
    case SWEEP_RACE_EVERY_SEED:
        snprintf(buf, size, "the design default or a gate's: the exhaustive count (%d seeds)", o->seeds);
        break;
    case SWEEP_RACE_NOT_RACED:
        snprintf(buf, size, "not raced (%d seed%s)", o->seeds, o->seeds == 1 ? "" : "s");
        break;
    default:
        snprintf(buf, size, "still running at %d seed%s", o->seeds, o->seeds == 1 ? "" : "s");
    }
}
