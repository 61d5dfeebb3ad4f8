#include "metric.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The k-th smallest of a[0..n) (0-based), reordering a: Hoare's selection
 * with a median-of-three pivot, O(n) expected. Percentiles of a 2-megapixel
 * image need two of these, not a sort. */
static double select_kth(double *a, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        double x = a[lo], y = a[mid], z = a[hi];
        double pivot = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y));
        size_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pivot)
                i++;
            while (a[j] > pivot)
                j--;
            if (i <= j) {
                double t = a[i];
                a[i] = a[j], a[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return a[k];
    }
    return a[k];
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
    /* Nearest-rank percentiles. Selecting the 99th leaves every smaller
     * value below it, so the 95th is selected from that part alone. */
    size_t r99 = (size_t)ceil(0.99 * k) - 1, r95 = (size_t)ceil(0.95 * k) - 1;
    g.p99_abs = select_kth(scratch, (size_t)k, r99);
    g.p95_abs = r95 < r99 ? select_kth(scratch, r99, r95) : g.p99_abs;
    return g;
}

/* SSIM (Wang et al. 2004): 11x11 Gaussian window, sigma 1.5, K1 0.01,
 * K2 0.03, dynamic range 1. Windows are normalised over valid pixels (a
 * masked convolution), and the map is averaged over valid pixels.
 *
 * The window is separable and the mask is applied to the samples, so each
 * of the six moments (weight, x, y, xx, yy, xy) is a horizontal pass then a
 * vertical one: 22 taps a moment instead of 121. Every loop runs along a
 * row with nothing but arithmetic in it, so that it vectorises; horizontal
 * rows live in a ring of 11, so memory is 66 rows, not six images. */
#define SSIM_R 5
#define SSIM_TAPS (2 * SSIM_R + 1)

/* The six horizontally filtered moments of one row into out (6 x w). */
static void ssim_row(const float *x, const float *y, const unsigned char *valid, int w, int row,
                     const double g[SSIM_TAPS], double *pad /* 6 x (w + 2R) */, double *out)
{
    const size_t pw = (size_t)w + 2 * SSIM_R;
    const float *xr = x + (size_t)row * w, *yr = y + (size_t)row * w;
    const unsigned char *vr = valid + (size_t)row * w;
    /* Masked samples, zero-padded by R on both sides (outside = invalid). */
    for (size_t q = 0; q < 6; q++)
        memset(pad + q * pw, 0, pw * sizeof *pad);
    for (int j = 0; j < w; j++) {
        int on = vr[j] != 0; /* invalid pixels may hold NaN: zero them, not scale them */
        double a = on ? xr[j] : 0.0, b = on ? yr[j] : 0.0;
        size_t k = (size_t)j + SSIM_R;
        pad[k] = on, pad[pw + k] = a, pad[2 * pw + k] = b;
        pad[3 * pw + k] = a * a, pad[4 * pw + k] = b * b, pad[5 * pw + k] = a * b;
    }
    for (size_t q = 0; q < 6; q++) {
        double *o = out + q * (size_t)w;
        const double *in = pad + q * pw;
        for (int px = 0; px < w; px++)
            o[px] = 0.0;
        for (int t = 0; t < SSIM_TAPS; t++) {
            const double gt = g[t];
            const double *src = in + t;
            for (int px = 0; px < w; px++)
                o[px] += gt * src[px];
        }
    }
}

static double ssim(const float *x, const float *y, const unsigned char *valid, int w, int h)
{
    double g[SSIM_TAPS], C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
    for (int i = 0; i < SSIM_TAPS; i++)
        g[i] = exp(-((i - SSIM_R) * (i - SSIM_R)) / (2 * 1.5 * 1.5));
    size_t row6 = 6 * (size_t)w;
    double *ring = malloc((size_t)SSIM_TAPS * row6 * sizeof *ring);
    double *pad = malloc(6 * ((size_t)w + 2 * SSIM_R) * sizeof *pad);
    double *m = malloc(row6 * sizeof *m);
    if (!ring || !pad || !m) {
        free(ring), free(pad), free(m);
        return NAN;
    }
    double sum = 0;
    long count = 0;
    int next_row = 0; /* the next horizontal row to compute */
    for (int py = 0; py < h; py++) {
        int y0 = py - SSIM_R < 0 ? 0 : py - SSIM_R, y1 = py + SSIM_R >= h ? h - 1 : py + SSIM_R;
        for (; next_row <= y1; next_row++)
            ssim_row(x, y, valid, w, next_row, g, pad, ring + (size_t)(next_row % SSIM_TAPS) * row6);
        for (size_t i = 0; i < row6; i++)
            m[i] = 0.0;
        for (int r = y0; r <= y1; r++) {
            const double *hr = ring + (size_t)(r % SSIM_TAPS) * row6;
            const double wt = g[r - py + SSIM_R];
            for (size_t i = 0; i < row6; i++)
                m[i] += wt * hr[i];
        }
        const unsigned char *vr = valid + (size_t)py * w;
        for (int px = 0; px < w; px++) {
            if (!vr[px])
                continue;
            double W = m[px], mx = m[w + px] / W, my = m[2 * (size_t)w + px] / W;
            /* Unclamped: for identical windows num and den are then equal bit for bit. */
            double vx = m[3 * (size_t)w + px] / W - mx * mx, vy = m[4 * (size_t)w + px] / W - my * my;
            double cxy = m[5 * (size_t)w + px] / W - mx * my;
            double num = (2 * mx * my + C1) * (2 * cxy + C2);
            double den = (mx * mx + my * my + C1) * (vx + vy + C2);
            sum += num == den ? 1.0 : num / den;
            count++;
        }
    }
    free(ring), free(pad), free(m);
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

/* Is there a depth discontinuity between pixel i and i + step (the next
 * along x or y; pos is i's coordinate on that axis, len the axis length)?
 * A mask change is one. Otherwise the step in 1/depth, which is linear
 * across a plane in screen space, must be large (edge_jump relative to
 * 1/depth) and not explained by the local slope: at least 4 times the
 * steps on either side. So a plane seen at a grazing angle, whose depth
 * grows fast but smoothly, is not an edge, and neither is a crease. */
static int depth_jump(const float *dep, const float *m, size_t i, size_t step, int pos, int len,
                      double edge_jump)
{
    size_t j = i + step;
    if (m && (m[i] > 0.5f) != (m[j] > 0.5f))
        return 1;
    if (m && m[i] <= 0.5f)
        return 0;
    if (!(dep[i] > 0) || !(dep[j] > 0))
        return dep[i] != dep[j];
    /* |1/a - 1/b| > k max(1/a, 1/b) is |a - b| > k max(a, b): tested
     * first, without a division, since most neighbours pass it. */
    double a = dep[i], b = dep[j];
    if (fabs(a - b) <= edge_jump * fmax(a, b))
        return 0;
    double wi = 1.0 / a, wj = 1.0 / b, dw = fabs(wj - wi);
    double before = 0, after = 0;
    if (pos > 0 && (!m || m[i - step] > 0.5f) && dep[i - step] > 0)
        before = fabs(wi - 1.0 / dep[i - step]);
    if (pos + 2 < len && (!m || m[j + step] > 0.5f) && dep[j + step] > 0)
        after = fabs(1.0 / dep[j + step] - wj);
    return dw > 4.0 * fmax(before, after);
}

void metric_edge_map(const float *depth, const float *mask, int w, int h, double edge_jump,
                     unsigned char *edge)
{
    if (!(edge_jump > 0))
        edge_jump = 0.05;
    memset(edge, 0, (size_t)w * h);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            if (x + 1 < w && depth_jump(depth, mask, i, 1, x, w, edge_jump))
                edge[i] = edge[i + 1] = 1;
            if (y + 1 < h && depth_jump(depth, mask, i, (size_t)w, y, h, edge_jump))
                edge[i] = edge[i + w] = 1;
        }
}

/* Depth discontinuities in either image, dilated by edge_band, marked in
 * edge (zeroed by the caller); jump is scratch of the same size. */
static void edge_band(const metric_images *in, const metric_desc *d, unsigned char *jump, unsigned char *edge)
{
    int w = in->width, h = in->height;
    for (int pass = 0; pass < 2; pass++) {
        const float *dep = pass ? in->ref_depth : in->test_depth;
        if (!dep)
            continue;
        metric_edge_map(dep, pass ? in->ref_mask : in->test_mask, w, h, d->edge_jump, jump);
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                if (!jump[(size_t)y * w + x])
                    continue;
                for (int dy = -d->edge_band; dy <= d->edge_band; dy++)
                    for (int dx = -d->edge_band; dx <= d->edge_band; dx++) {
                        int yy = y + dy, xx = x + dx;
                        if (xx >= 0 && yy >= 0 && xx < w && yy < h)
                            edge[(size_t)yy * w + xx] = 1;
                    }
            }
    }
}

static metric_desc resolve(const metric_desc *desc)
{
    metric_desc d = desc ? *desc : (metric_desc){0};
    if (d.edge_jump <= 0)
        d.edge_jump = 0.05;
    if (d.edge_band <= 0)
        d.edge_band = 1;
    if (d.noise_period <= 0)
        d.noise_period = 4;
    return d;
}

int metric_valid_map(const metric_images *in, const metric_desc *desc, unsigned char *valid)
{
    metric_desc d = resolve(desc);
    size_t n = (size_t)in->width * in->height;
    unsigned char *jump = calloc(n, 1);
    if (!jump)
        return -1;
    memset(valid, 0, n);
    if (!d.include_edges)
        edge_band(in, &d, jump, valid);
    for (size_t i = 0; i < n; i++)
        valid[i] = !valid[i] && (!in->test_mask || in->test_mask[i] > 0.5f) &&
                   (!in->ref_mask || in->ref_mask[i] > 0.5f) && isfinite(in->test[i]) && isfinite(in->ref[i]);
    free(jump);
    return 0;
}

int metric_compare(const metric_images *in, const metric_desc *desc_in, metric_result *out,
                   ao_error *err)
{
    metric_desc d = resolve(desc_in);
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
    if (!d.include_edges)
        edge_band(in, &d, sel, edge);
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
    if (in->test_mask && in->ref_mask) {
        long any = 0;
        for (size_t i = 0; i < n; i++) {
            int a = in->test_mask[i] > 0.5f, b = in->ref_mask[i] > 0.5f;
            any += a || b;
            out->mask_disagree += a != b;
        }
        out->mask_disagree_fraction = any ? (double)out->mask_disagree / (double)any : 0.0;
    }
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
    /* Against the reference, and nothing subtracted: the reference's own
     * contours are the scene's (its creases, a shadow's rim), which the
     * follow test already keeps out, and its noise can only hide an edge,
     * never make one (metrics/README.md: 0.4% on the house's kitchen
     * between 256 and 4096 samples a pixel). */
    out->banding = metric_banding_map(in->test, in->ref, valid, w, h, NULL, NULL);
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
    if (out->valid_pixels == 0) {
        /* Nothing measured, nothing scored: an empty image is not a
         * perfect one (ssim 1, banding 0, noise 0 would pass any gate). */
        out->psnr = out->ssim = out->noise = out->periodic_noise = NAN;
        out->banding = NAN;
        out->ref_noise = out->rmse_corrected = NAN;
    }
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
            metric_diverging_rgb(t, o);
        }
}

void metric_diverging_rgb(double t, unsigned char o[3])
{
    t = fmax(-1, fmin(1, t));
    double r = t > 0 ? 1 : 1 + t, g = 1 - fabs(t), b = t < 0 ? 1 : 1 - t;
    o[0] = (unsigned char)(255 * r + 0.5);
    o[1] = (unsigned char)(255 * g + 0.5);
    o[2] = (unsigned char)(255 * b + 0.5);
}
