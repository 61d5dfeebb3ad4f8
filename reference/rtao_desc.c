/* rtao_desc: resolving the reference's settings, its channel names and the
 * t tail its error bars are judged by (no Embree). */
#include "rtao_desc.h"
#include "meta_keys.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The least replicates * 2^k that is at least n: whole Sobol' nets. */
static int whole_nets(int n, int replicates)
{
    int per = 1;
    while (per * replicates < n)
        per *= 2;
    return per * replicates;
}

rtao_desc rtao_desc_resolve(rtao_desc d)
{
    if (d.replicates <= 0)
        d.replicates = 8;
    if (d.replicates < 2)
        d.replicates = 2;
    if (d.spp <= 0)
        d.spp = 256;
    if (d.max_spp <= 0)
        d.max_spp = 16384;
    /* Per-replicate counts are powers of two: each is then a whole Sobol' net. */
    d.spp = whole_nets(d.spp, d.replicates);
    /* The cap, likewise, rounded down: a cap is never exceeded. */
    int per = 1;
    while (2 * per * d.replicates <= d.max_spp)
        per *= 2;
    d.max_spp = per * d.replicates;
    if (d.pilot_spp <= 0)
        d.pilot_spp = 64;
    d.pilot_spp = whole_nets(d.pilot_spp, d.replicates);
    if (d.pilot_spp > d.max_spp)
        d.pilot_spp = d.max_spp;
    if (d.threads <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        d.threads = n > 0 ? (int)n : 1;
    }
    return d;
}

void rtao_channel_names(const rtao_desc *d, int i, char ao[64], char se[64])
{
    if (d->radius_count <= 1) {
        snprintf(ao, 64, "ao");
        snprintf(se, 64, "stderr");
    } else {
        snprintf(ao, 64, "ao_r%g", d->radii[i]);
        snprintf(se, 64, "stderr_r%g", d->radii[i]);
    }
}

void rtao_channels_of(const image *ref, double r, char ao[64], char se[64])
{
    rtao_desc rd = {0};
    const char *s = image_get_meta(ref, META_RADII);
    while (s && *s && rd.radius_count < RTAO_MAX_RADII) {
        char *end;
        rd.radii[rd.radius_count++] = strtod(s, &end);
        if (*end != ',')
            break;
        s = end + 1;
    }
    snprintf(ao, 64, "ao");
    snprintf(se, 64, "stderr");
    for (int k = 0; k < rd.radius_count; k++)
        if (fabs(rd.radii[k] - r) <= 1e-9 * fabs(r))
            rtao_channel_names(&rd, k, ao, se);
}

double rtao_t_tail(double x, int nu)
{
    /* Simpson's rule on the density over [0, x]. */
    if (nu < 1 || !(x > 0))
        return 1.0;
    double c = exp(lgamma((nu + 1) / 2.0) - lgamma(nu / 2.0)) / sqrt(nu * M_PI);
    int n = 20000;
    double h = x / n, s = 0;
    for (int i = 0; i <= n; i++) {
        double t = i * h, f = c * pow(1 + t * t / nu, -(nu + 1) / 2.0);
        s += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    return fmax(0.0, 1.0 - 2.0 * s * h / 3.0);
}


void rtao_desc_flags(const rtao_desc *d, char *buf, int size)
{
    int n = snprintf(buf, (size_t)size, "--radius ");
    for (int k = 0; k < d->radius_count && n > 0 && n < size; k++)
        n += snprintf(buf + n, (size_t)(size - n), "%s%.17g", k ? "," : "", d->radii[k]);
    if (n <= 0 || n >= size)
        return;
    if (d->target_stderr > 0)
        n += snprintf(buf + n, (size_t)(size - n), " --stderr %.17g --max-spp %d",
                      d->target_stderr, d->max_spp);
    else
        n += snprintf(buf + n, (size_t)(size - n), " --spp %d", d->spp);
    if (n > 0 && n < size)
        snprintf(buf + n, (size_t)(size - n),
                 " --replicates %d --estimator %s --sampler %s --normal %s --seed %u",
                 d->replicates,
                 d->estimator == RTAO_UNIFORM      ? "uniform"
                 : d->estimator == RTAO_OBSCURANCE ? "obscurance"
                                                   : "cosine",
                 d->sampler == RTAO_RANDOM ? "random" : "sobol",
                 d->normal == RTAO_NORMAL_SHADING ? "shading" : "face", d->seed);
}
