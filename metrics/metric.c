#include "metric.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Error statistics over the pixels where sel[i] is set. */
static metric_region region_stats(const float *t, const float *r, const unsigned char *sel, size_t n,
                                  double *scratch)
{
    metric_region g = {0};
    double sa = 0, s2 = 0, sb = 0;
    long k = 0;
    for (size_t i = 0; i < n; i++) {
        if (!sel[i])
            continue;
        double e = (double)t[i] - r[i];
        sa += fabs(e);
        s2 += e * e;
        sb += e;
        if (fabs(e) > g.max_abs)
            g.max_abs = fabs(e);
        scratch[k++] = fabs(e);
    }
    g.pixels = k;
    if (k == 0)
        return g;
    g.mae = sa / k;
    g.rmse = sqrt(s2 / k);
    g.bias = sb / k;
    qsort(scratch, (size_t)k, sizeof *scratch, cmp_double);
    /* Nearest-rank percentiles. */
    g.p95_abs = scratch[(size_t)ceil(0.95 * k) - 1];
    g.p99_abs = scratch[(size_t)ceil(0.99 * k) - 1];
    return g;
}

/* SSIM (Wang et al. 2004): 11x11 Gaussian window, sigma 1.5, K1 0.01,
 * K2 0.03, dynamic range 1. Windows are normalised over valid pixels (a
 * masked convolution), and the map is averaged over valid pixels. */
static double ssim(const float *x, const float *y, const unsigned char *valid, int w, int h)
{
    double g[11], C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
    for (int i = 0; i < 11; i++)
        g[i] = exp(-((i - 5) * (i - 5)) / (2 * 1.5 * 1.5));
    double sum = 0;
    long count = 0;
    for (int py = 0; py < h; py++)
        for (int px = 0; px < w; px++) {
            if (!valid[(size_t)py * w + px])
                continue;
            double W = 0, mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
            for (int dy = -5; dy <= 5; dy++) {
                int yy_ = py + dy;
                if (yy_ < 0 || yy_ >= h)
                    continue;
                for (int dx = -5; dx <= 5; dx++) {
                    int xx_ = px + dx;
                    size_t j = (size_t)yy_ * w + xx_;
                    if (xx_ < 0 || xx_ >= w || !valid[j])
                        continue;
                    double wt = g[dy + 5] * g[dx + 5], a = x[j], b = y[j];
                    W += wt, mx += wt * a, my += wt * b;
                    xx += wt * a * a, yy += wt * b * b, xy += wt * a * b;
                }
            }
            mx /= W, my /= W;
            /* Unclamped: for identical windows num and den are then equal bit for bit. */
            double vx = xx / W - mx * mx, vy = yy / W - my * my;
            double cxy = xy / W - mx * my;
            double num = (2 * mx * my + C1) * (2 * cxy + C2);
            double den = (mx * mx + my * my + C1) * (vx + vy + C2);
            sum += num == den ? 1.0 : num / den;
            count++;
        }
    return count ? sum / count : 1.0;
}

/* Immerkaer 1996: sigma = sqrt(pi/2) * sum |I * N| / (6 * count), N = [1 -2 1;
 * -2 4 -2; 1 -2 1], over the pixels whose whole 3x3 neighbourhood is valid
 * (count replaces (W-2)(H-2)). */
static double immerkaer(const float *e, const unsigned char *valid, int w, int h)
{
    static const int N[3][3] = {{1, -2, 1}, {-2, 4, -2}, {1, -2, 1}};
    double sum = 0;
    long count = 0;
    for (int y = 1; y < h - 1; y++)
        for (int x = 1; x < w - 1; x++) {
            double c = 0;
            int ok = 1;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    size_t j = (size_t)(y + dy) * w + x + dx;
                    ok &= valid[j];
                    c += N[dy + 1][dx + 1] * (double)e[j];
                }
            if (ok)
                sum += fabs(c), count++;
        }
    return count ? sqrt(M_PI / 2) * sum / (6.0 * count) : 0.0;
}

int metric_compare(const metric_images *in, const metric_desc *desc_in, metric_result *out,
                   ao_error *err)
{
    metric_desc d = desc_in ? *desc_in : (metric_desc){0};
    if (d.edge_jump <= 0)
        d.edge_jump = 0.05;
    if (d.edge_band <= 0)
        d.edge_band = 1;
    if (d.noise_period <= 0)
        d.noise_period = 4;
    memset(out, 0, sizeof *out);
    int w = in->width, h = in->height;
    size_t n = (size_t)w * h;
    unsigned char *valid = calloc(n, 1), *edge = calloc(n, 1), *sel = calloc(n, 1);
    double *scratch = malloc(n * sizeof *scratch);
    float *e = malloc(n * sizeof *e);
    if (!valid || !edge || !sel || !scratch || !e) {
        free(valid), free(edge), free(sel), free(scratch), free(e);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    /* Depth discontinuities in either image, dilated by edge_band. */
    if (!d.include_edges)
        for (int pass = 0; pass < 2; pass++) {
            const float *dep = pass ? in->ref_depth : in->test_depth;
            const float *m = pass ? in->ref_mask : in->test_mask;
            if (!dep)
                continue;
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++) {
                    size_t i = (size_t)y * w + x;
                    int jump = 0;
                    if (x + 1 < w)
                        jump |= (m && m[i] != m[i + 1]) ||
                                fabs(dep[i] - dep[i + 1]) > d.edge_jump * fmin(dep[i], dep[i + 1]);
                    if (y + 1 < h)
                        jump |= (m && m[i] != m[i + w]) ||
                                fabs(dep[i] - dep[i + w]) > d.edge_jump * fmin(dep[i], dep[i + w]);
                    if (!jump)
                        continue;
                    for (int dy = -d.edge_band; dy <= d.edge_band + 1; dy++)
                        for (int dx = -d.edge_band; dx <= d.edge_band + 1; dx++) {
                            int yy = y + dy, xx = x + dx;
                            if (xx >= 0 && yy >= 0 && xx < w && yy < h)
                                edge[(size_t)yy * w + xx] = 1;
                        }
                }
        }
    for (size_t i = 0; i < n; i++) {
        int surface = (!in->test_mask || in->test_mask[i] > 0.5f) && (!in->ref_mask || in->ref_mask[i] > 0.5f);
        int finite = isfinite(in->test[i]) && isfinite(in->ref[i]);
        if (!surface) {
            out->excluded_background++;
        } else if (!finite) {
            if (!d.allow_nonfinite) {
                ao_error_set(err, AO_ERR_INPUT, "pixel (%zu, %zu) is not finite (use --allow-nonfinite to mask such pixels)",
                             i % (size_t)w, i / (size_t)w);
                free(valid), free(edge), free(sel), free(scratch), free(e);
                return -1;
            }
            out->excluded_nonfinite++;
        } else if (edge[i]) {
            out->excluded_edges++;
        } else {
            valid[i] = 1;
            out->valid_pixels++;
        }
        e[i] = valid[i] ? in->test[i] - in->ref[i] : 0.0f;
    }
    out->excluded_pixels = out->excluded_background + out->excluded_nonfinite + out->excluded_edges;
    out->all = region_stats(in->test, in->ref, valid, n, scratch);
    for (size_t i = 0; i < n; i++)
        sel[i] = valid[i] && in->ref[i] < 0.9f;
    out->crease = region_stats(in->test, in->ref, sel, n, scratch);
    for (size_t i = 0; i < n; i++)
        sel[i] = valid[i] && in->ref[i] > 0.98f;
    out->open = region_stats(in->test, in->ref, sel, n, scratch);
    out->psnr = out->all.rmse > 0 ? 20 * log10(1.0 / out->all.rmse) : INFINITY;
    out->ssim = ssim(in->test, in->ref, valid, w, h);
    out->noise = immerkaer(e, valid, w, h);
    /* The rotation tile leaves a pattern of its period: the mean error of
     * each of the P x P phases, RMS about the overall mean. */
    int P = d.noise_period;
    double *ph = calloc((size_t)P * P * 2, sizeof *ph);
    if (ph && out->valid_pixels) {
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++)
                if (valid[(size_t)y * w + x]) {
                    int k = (y % P) * P + x % P;
                    ph[k * 2] += e[(size_t)y * w + x];
                    ph[k * 2 + 1] += 1;
                }
        double s2 = 0;
        int used = 0;
        for (int k = 0; k < P * P; k++)
            if (ph[k * 2 + 1] > 0) {
                double m = ph[k * 2] / ph[k * 2 + 1] - out->all.bias;
                s2 += m * m;
                used++;
            }
        out->periodic_noise = used ? sqrt(s2 / used) : 0;
    }
    free(ph);
    out->banding_test = metric_banding(in->test, valid, w, h);
    out->banding_ref = metric_banding(in->ref, valid, w, h);
    out->banding = fmax(0, out->banding_test - out->banding_ref);
    out->ref_noise = NAN;
    if (in->ref_stderr && out->valid_pixels) {
        double s2 = 0;
        for (size_t i = 0; i < n; i++)
            if (valid[i])
                s2 += (double)in->ref_stderr[i] * in->ref_stderr[i];
        out->ref_noise = sqrt(s2 / out->valid_pixels);
    }
    double rn = isnan(out->ref_noise) ? 0 : out->ref_noise;
    out->rmse_corrected = sqrt(fmax(0, out->all.rmse * out->all.rmse - rn * rn));
    free(valid), free(edge), free(sel), free(scratch), free(e);
    return 0;
}

void metric_heatmap(const metric_images *in, const unsigned char *valid, double range,
                    unsigned char *rgb)
{
    int w = in->width, h = in->height;
    if (!(range > 0))
        range = 1e-6;
    for (int y = 0; y < h + 12; y++)
        for (int x = 0; x < w; x++) {
            double t; /* -1 .. 1 */
            int bg = 0;
            if (y < h) {
                size_t i = (size_t)y * w + x;
                bg = !valid[i];
                t = bg ? 0 : fmax(-1, fmin(1, ((double)in->test[i] - in->ref[i]) / range));
            } else {
                t = 2.0 * (x + 0.5) / w - 1.0; /* the colour bar: -range .. +range */
                bg = y < h + 2;
            }
            unsigned char *o = &rgb[((size_t)y * w + x) * 3];
            if (bg) {
                o[0] = o[1] = o[2] = 96;
                continue;
            }
            /* Blue (too dark: false occlusion) - white - red (too bright). */
            double r = t > 0 ? 1 : 1 + t, g = 1 - fabs(t), b = t < 0 ? 1 : 1 - t;
            o[0] = (unsigned char)(255 * r + 0.5);
            o[1] = (unsigned char)(255 * g + 0.5);
            o[2] = (unsigned char)(255 * b + 0.5);
        }
}
