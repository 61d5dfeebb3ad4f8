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

/* The screen-space lists with their defaults: one inf thickness, a guard
 * band of 0, one layer; a thickness of 0 is inf. */
static rtao_ss_desc ss_defaults(rtao_ss_desc ss)
{
    if (ss.thickness_count <= 0)
        ss.thickness[0] = INFINITY, ss.thickness_count = 1;
    for (int k = 0; k < ss.thickness_count; k++)
        if (ss.thickness[k] == 0)
            ss.thickness[k] = INFINITY;
    if (ss.guard_band_count <= 0)
        ss.guard_band[0] = 0, ss.guard_band_count = 1;
    if (ss.layers_count <= 0)
        ss.layers[0] = 1, ss.layers_count = 1;
    return ss;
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
    if (d.ss.on)
        d.ss = ss_defaults(d.ss);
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

int rtao_ss_variants(const rtao_desc *d, rtao_ss_variant out[RTAO_SS_MAX_VARIANTS])
{
    int n = 0;
    if (!d->ss.on)
        return 0;
    for (int t = 0; t < d->ss.thickness_count; t++)
        for (int g = 0; g < d->ss.guard_band_count; g++)
            for (int l = 0; l < d->ss.layers_count && n < RTAO_SS_MAX_VARIANTS; l++)
                out[n++] = (rtao_ss_variant){.thickness = d->ss.thickness[t],
                                             .guard_band = d->ss.guard_band[g],
                                             .layers = d->ss.layers[l]};
    return n;
}

void rtao_ss_name(int i, char name[16])
{
    snprintf(name, 16, "H%d", i);
}

void rtao_ss_channel_names_at(const rtao_desc *d, int v, int i, char ao[96], char se[96])
{
    char name[16], a[64], s[64];
    rtao_ss_name(v, name);
    rtao_channel_names(d, i, a, s);
    snprintf(ao, 96, "%s.%s", name, a);
    snprintf(se, 96, "%s.%s", name, s);
}

void rtao_ss_channel_names(const rtao_desc *d, const rtao_ss_variant *v, int i, char ao[96],
                           char se[96])
{
    rtao_desc r = rtao_desc_resolve(*d);
    rtao_ss_variant all[RTAO_SS_MAX_VARIANTS];
    int n = rtao_ss_variants(&r, all), k = 0;
    while (k < n && !(all[k].thickness == v->thickness && all[k].guard_band == v->guard_band &&
                      all[k].layers == v->layers))
        k++;
    ao[0] = se[0] = '\0';
    if (k < n)
        rtao_ss_channel_names_at(d, k, i, ao, se);
}

void rtao_ss_split_picks(const rtao_ss_variant *vs, int n, int pick[3])
{
    pick[0] = n > 0 ? 0 : -1, pick[1] = pick[2] = -1;
    if (n <= 0)
        return;
    int g = 0;
    for (int k = 1; k < n; k++)
        if (vs[k].thickness == vs[0].thickness && vs[k].layers == vs[0].layers &&
            vs[k].guard_band > vs[g].guard_band)
            g = k;
    if (g > 0)
        pick[1] = g;
    for (int k = 1; k < n && vs[0].layers == 1; k++)
        if (vs[k].thickness == vs[0].thickness && vs[k].layers == 2 &&
            vs[k].guard_band == vs[g].guard_band)
            pick[2] = k;
}

int rtao_ss_check(const rtao_ss_desc *ss, char *err, int size)
{
    int n = (ss->thickness_count > 0 ? ss->thickness_count : 1) *
            (ss->guard_band_count > 0 ? ss->guard_band_count : 1) *
            (ss->layers_count > 0 ? ss->layers_count : 1);
    if (n > RTAO_SS_MAX_VARIANTS) {
        snprintf(err, (size_t)size, "screen space: %d variants (thickness x guard band x "
                 "layers), above the limit of %d", n, RTAO_SS_MAX_VARIANTS);
        return -1;
    }
    for (int k = 0; k < ss->thickness_count; k++)
        if (!(ss->thickness[k] > 0)) {
            snprintf(err, (size_t)size, "thickness: %g is not positive (inf, or scene units)",
                     ss->thickness[k]);
            return -1;
        }
    for (int k = 0; k < ss->guard_band_count; k++)
        if (!(ss->guard_band[k] >= 0 && ss->guard_band[k] <= RTAO_SS_MAX_GUARD)) {
            snprintf(err, (size_t)size, "guard_band: %g is not a percentage in [0, %d]",
                     ss->guard_band[k], RTAO_SS_MAX_GUARD);
            return -1;
        }
    if (ss->thickness_per_radius) {
        snprintf(err, (size_t)size, "thickness: a multiple of the radius (\"0.5r\") is a "
                 "sweep's, resolved per view");
        return -1;
    }
    for (int k = 0; k < ss->layers_count; k++)
        if (ss->layers[k] != 1 && ss->layers[k] != 2) {
            snprintf(err, (size_t)size, "layers: %d is not 1 or 2", ss->layers[k]);
            return -1;
        }
    return 0;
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


int rtao_ss_flags(const rtao_ss_desc *ss, char *buf, int size)
{
    int n = 0;
    buf[0] = '\0';
    if (!ss->on)
        return 0;
    const rtao_ss_desc r = ss_defaults(*ss);
    const char *names[3] = {" --thickness ", " --guard-band ", " --layers "};
    for (int list = 0; list < 3 && n >= 0 && n < size; list++) {
        n += snprintf(buf + n, (size_t)(size - n), "%s", names[list]);
        int count = list == 0 ? r.thickness_count : list == 1 ? r.guard_band_count : r.layers_count;
        for (int k = 0; k < count && n >= 0 && n < size; k++) {
            const char *sep = k ? "," : "";
            if (list == 0 && isinf(r.thickness[k]))
                n += snprintf(buf + n, (size_t)(size - n), "%sinf", sep);
            else if (list == 0 && (r.thickness_per_radius & (1u << k)))
                n += snprintf(buf + n, (size_t)(size - n), "%s%.17gr", sep, r.thickness[k]);
            else if (list == 0)
                n += snprintf(buf + n, (size_t)(size - n), "%s%.17g", sep, r.thickness[k]);
            else if (list == 1)
                n += snprintf(buf + n, (size_t)(size - n), "%s%.17g", sep, r.guard_band[k]);
            else
                n += snprintf(buf + n, (size_t)(size - n), "%s%d", sep, r.layers[k]);
        }
    }
    return n < 0 ? 0 : n < size ? n : size - 1;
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
        n += rtao_ss_flags(&d->ss, buf + n, size - n);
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
