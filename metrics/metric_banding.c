/* Banding: false contours where the image should be smooth, in the spirit
 * of Netflix's CAMBI (Tandon et al. 2021: contrast-aware multiscale banding
 * index), adapted to float AO in [0, 1]:
 * - smooth region: valid pixels (the caller's mask) whose whole 5x5
 *   neighbourhood is valid;
 * - a band edge is a step d between two neighbours (horizontal or vertical)
 *   with d >= 1/1024, flanked on both sides by plateaus: the two steps before
 *   and the two after are each below d / 8 (CAMBI's "a value next to a small
 *   step" becomes "a step between flat runs");
 * - its contrast is d^2; the map is pooled per 16 x 16 block as the sum of
 *   contrasts over the block's smooth pixels, divided by their number;
 * - scales 1, 2 and 4 (box downsampling), as CAMBI's multiscale;
 * - pooling over the worst 20% of blocks at each scale, then the mean over
 *   scales, times 1000.
 * Noise does not read as banding: random steps rarely have flat runs on both
 * sides. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "metric.h"

static int cmp_desc(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x < y) - (x > y);
}

static double one_scale(const float *img, const unsigned char *smooth, int w, int h)
{
    int bw = (w + 15) / 16, bh = (h + 15) / 16;
    double *sum = calloc((size_t)bw * bh, sizeof *sum), *count = calloc((size_t)bw * bh, sizeof *count);
    if (!sum || !count) {
        free(sum);
        free(count);
        return 0;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            if (!smooth[i])
                continue;
            size_t b = (size_t)(y / 16) * bw + x / 16;
            count[b] += 1;
            for (int dir = 0; dir < 2; dir++) {
                int sx = dir == 0, sy = dir == 1;
                int x0 = x - 2 * sx, y0 = y - 2 * sy, x3 = x + 3 * sx, y3 = y + 3 * sy;
                if (x0 < 0 || y0 < 0 || x3 >= w || y3 >= h)
                    continue;
                size_t step = sy ? (size_t)w : 1, j0 = (size_t)y0 * w + x0;
                /* The step itself first: most pixels have none, and need
                 * no more loads. */
                double d = fabs((double)img[j0 + 3 * step] - img[j0 + 2 * step]);
                if (d < 1.0 / 1024)
                    continue;
                float v[6];
                int ok = 1;
                for (int k = 0; k < 6; k++) {
                    ok &= smooth[j0 + k * step];
                    v[k] = img[j0 + k * step];
                }
                if (!ok)
                    continue;
                double flat = d / 16;
                if (fabs((double)v[1] - v[0]) < flat && fabs((double)v[2] - v[1]) < flat &&
                    fabs((double)v[4] - v[3]) < flat && fabs((double)v[5] - v[4]) < flat)
                    sum[b] += d * d;
            }
        }
    int n = 0;
    for (int b = 0; b < bw * bh; b++)
        if (count[b] > 0)
            sum[n++] = sum[b] / count[b];
    double pooled = 0;
    if (n > 0) {
        qsort(sum, (size_t)n, sizeof *sum, cmp_desc);
        int top = n / 5 > 0 ? n / 5 : 1;
        for (int b = 0; b < top; b++)
            pooled += sum[b];
        pooled /= top;
    }
    free(sum);
    free(count);
    return pooled;
}

double metric_banding(const float *img, const unsigned char *valid, int w, int h)
{
    float *cur = malloc((size_t)w * h * sizeof *cur);
    unsigned char *ok = malloc((size_t)w * h);
    if (!cur || !ok) {
        free(cur);
        free(ok);
        return 0;
    }
    memcpy(cur, img, (size_t)w * h * sizeof *cur);
    memcpy(ok, valid, (size_t)w * h);
    double total = 0;
    int scales = 0;
    for (int s = 0; s < 3 && w >= 8 && h >= 8; s++) {
        /* Smooth: the whole 5x5 neighbourhood valid, as a horizontal then a
         * vertical run of five. */
        unsigned char *smooth = calloc((size_t)w * h, 1), *run = calloc((size_t)w * h, 1);
        for (int y = 0; smooth && run && y < h; y++)
            for (int x = 2; x < w - 2; x++) {
                const unsigned char *o = ok + (size_t)y * w + x;
                run[(size_t)y * w + x] = o[-2] & o[-1] & o[0] & o[1] & o[2];
            }
        for (int y = 2; smooth && run && y < h - 2; y++)
            for (int x = 2; x < w - 2; x++) {
                const unsigned char *r = run + (size_t)y * w + x;
                size_t W = (size_t)w;
                smooth[(size_t)y * w + x] = r[-2 * W] & r[-W] & r[0] & r[W] & r[2 * W];
            }
        free(run);
        if (smooth)
            total += one_scale(cur, smooth, w, h);
        free(smooth);
        scales++;
        /* Box-downsample by 2; a coarse pixel is valid when all four are. */
        int nw = w / 2, nh = h / 2;
        for (int y = 0; y < nh; y++)
            for (int x = 0; x < nw; x++) {
                size_t a = (size_t)(2 * y) * w + 2 * x, b = a + (size_t)w;
                float v = 0.25f * (cur[a] + cur[a + 1] + cur[b] + cur[b + 1]);
                unsigned char o = ok[a] & ok[a + 1] & ok[b] & ok[b + 1];
                cur[(size_t)y * nw + x] = v;
                ok[(size_t)y * nw + x] = o;
            }
        w = nw, h = nh;
    }
    free(cur);
    free(ok);
    return scales ? 1000.0 * total / scales : 0.0;
}
