/* metric_split: a setting's error split by its causes (metric.h,
 * metrics/README.md "Why a setting is wrong"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "metric.h"

/* Sums of one term over the scored pixels. */
typedef struct term_sums {
    double sum, sum2;
} term_sums;

static metric_term term_of(const term_sums *t, long n, double mse)
{
    if (n <= 0)
        return (metric_term){NAN, NAN, NAN};
    double ms = t->sum2 / n;
    return (metric_term){sqrt(ms), t->sum / n, mse > 0 ? ms / mse : NAN};
}

static const metric_term NONE = {NAN, NAN, NAN};

int metric_split_compute(const metric_split_images *in, metric_split *out,
                         float *maps[METRIC_SPLIT_MAPS], ao_error *err)
{
    memset(out, 0, sizeof *out);
    if (!in->setting || !in->twin || !in->truth || in->width <= 0 || in->height <= 0) {
        ao_error_set(err, AO_ERR_INPUT, "error split: the setting, its twin and the truth are all "
                     "needed");
        return -1;
    }
    /* 0 S-T, 1 S-C, 2 C-T, 3 C-H, 4 H-T, 5 H-Hg, 6 Hg-Hgl, 7 Hg-T, 8 Hgl-T */
    term_sums t[9] = {{0}};
    long n = 0;
    const size_t np = (size_t)in->width * in->height;
    const float *hg = in->screen_guard ? in->screen_guard : in->screen;
    for (size_t i = 0; i < np; i++) {
        float s = in->setting[i], c = in->twin[i], r = in->truth[i];
        float h = in->screen ? in->screen[i] : r;
        float g = hg ? hg[i] : r, l = in->screen_layers ? in->screen_layers[i] : g;
        int ok = (!in->valid || in->valid[i]) && isfinite(s) && isfinite(c) && isfinite(r) &&
                 isfinite(h) && isfinite(g) && isfinite(l);
        for (int k = 0; maps && k < METRIC_SPLIT_MAPS; k++)
            if (maps[k])
                maps[k][i] = NAN;
        if (!ok)
            continue;
        /* Each term in double from the same floats: they add up to S - T
         * to double precision. */
        double d[9] = {(double)s - r, (double)s - c, (double)c - r, (double)c - h, (double)h - r,
                       (double)h - g, (double)g - l, (double)g - r, (double)l - r};
        for (int k = 0; k < 9; k++)
            t[k].sum += d[k], t[k].sum2 += d[k] * d[k];
        if (maps && maps[0])
            maps[0][i] = (float)d[1];
        if (maps && maps[1])
            maps[1][i] = (float)(in->screen ? d[3] : d[2]);
        if (maps && maps[2])
            maps[2][i] = in->screen ? (float)d[4] : NAN;
        n++;
    }
    out->pixels = n;
    const double mse = n ? t[0].sum2 / n : 0;
    out->total_rmse = n ? sqrt(mse) : NAN;
    out->total_bias = n ? t[0].sum / n : NAN;
    out->sampling = term_of(&t[1], n, mse);
    out->method = term_of(&t[2], n, mse);
    out->estimator = in->screen ? term_of(&t[3], n, mse) : NONE;
    out->screen = in->screen ? term_of(&t[4], n, mse) : NONE;
    out->off_screen = in->screen && in->screen_guard ? term_of(&t[5], n, mse) : NONE;
    out->hidden = in->screen && in->screen_layers ? term_of(&t[6], n, mse) : NONE;
    out->screen_guarded = in->screen && in->screen_guard ? term_of(&t[7], n, mse) : NONE;
    out->screen_layered = in->screen && in->screen_layers ? term_of(&t[8], n, mse) : NONE;
    out->cross_share = !(mse > 0) ? NAN
                       : in->screen ? 1 - out->sampling.share - out->estimator.share - out->screen.share
                                    : 1 - out->sampling.share - out->method.share;
    return 0;
}

void metric_split_to_json(const metric_split *s, cJSON *obj)
{
#define PUT(name, dir, domain, value)                                                          \
    if (isfinite(value))                                                                       \
        cJSON_AddNumberToObject(obj, #name, value);
    METRIC_SPLIT_FIELDS(PUT)
#undef PUT
}
