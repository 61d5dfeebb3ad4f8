/* bench_metrics: the full metric set (errors, percentiles, SSIM, banding,
 * noise, edge band) on a 1920x1080 pair, on one core. Target: at most 150
 * times a bare RMSE loop over the same pixels, timed beside it (a ratio, so
 * that a busy machine does not decide it).
 *
 * The pair is synthetic but shaped like the real thing: a smooth AO field
 * with creases, a background region, depth with discontinuities, a test
 * image that is the reference quantised to 64 levels plus a 4-pixel-periodic
 * pattern and noise, and a reference standard error. Beside it, in the same
 * run, a bare RMSE loop over the same pixels gives a ratio that does not
 * depend on how busy the machine is.
 *
 *   bench_metrics [--size WxH] [--rounds N] [--json OUT]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "metric.h"
#include "rng.h"

int main(int argc, char **argv)
{
    int w = 1920, h = 1080, rounds = 5;
    const char *json_path = NULL;
    if (bench_args(argc, argv, &w, &h, &rounds, &json_path) != 0)
        return 2;
    size_t n = (size_t)w * h;
    float *ref = malloc(n * sizeof(float)), *test = malloc(n * sizeof(float));
    float *mask = malloc(n * sizeof(float)), *depth = malloc(n * sizeof(float));
    float *se = malloc(n * sizeof(float));
    if (!ref || !test || !mask || !depth || !se)
        return 1;
    rng_pcg32 rng = rng_pcg32_seed(7, 1);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            double u = (double)x / w, v = (double)y / h;
            double a = 1.0 - 0.5 * exp(-40.0 * ((u - 0.3) * (u - 0.3) + (v - 0.6) * (v - 0.6)))
                       - 0.3 * exp(-8.0 * fabs(u - 0.7));
            ref[i] = (float)fmax(0.0, a);
            double q = floor(ref[i] * 64.0) / 64.0;
            double pattern = 0.01 * ((x & 3) - 1.5) * ((y & 3) - 1.5);
            double g = (rng_pcg32_float(&rng) - 0.5) * 0.02;
            test[i] = (float)fmin(1.0, fmax(0.0, q + pattern + g));
            mask[i] = v > 0.9 ? 0.0f : 1.0f;
            depth[i] = (float)(u < 0.5 ? 5.0 + v : 9.0 + v);
            se[i] = 0.002f;
        }
    metric_images in = {.width = w, .height = h, .test = test, .ref = ref, .test_mask = mask,
                        .ref_mask = mask, .test_depth = depth, .ref_depth = depth,
                        .ref_stderr = se};
    metric_desc desc = {0};
    double best = INFINITY, best_bare = INFINITY, sink = 0;
    metric_result res;
    for (int r = 0; r < rounds; r++) {
        ao_error err = {0};
        double t0 = bench_now();
        if (metric_compare(&in, &desc, &res, &err) != 0) {
            fprintf(stderr, "bench_metrics: %s\n", err.msg);
            return 1;
        }
        best = fmin(best, bench_now() - t0);
        t0 = bench_now();
        double s2 = 0;
        for (size_t i = 0; i < n; i++)
            if (mask[i] != 0.0f) {
                double e = (double)test[i] - ref[i];
                s2 += e * e;
            }
        sink += sqrt(s2 / (double)n);
        best_bare = fmin(best_bare, bench_now() - t0);
    }
    printf("metrics benchmark: %dx%d, one core, best of %d\n", w, h, rounds);
    printf("full metric set %.3f s; bare RMSE loop %.4f s; ratio %.0f (target <= 150)\n", best, best_bare,
           best / best_bare);
    printf("(rmse %.4f, ssim %.4f, banding %.3f, noise %.4f, periodic %.4f; check %.3g)\n",
           res.all.rmse, res.ssim, res.banding, res.noise, res.periodic_noise, sink);
    bench_report rep;
    bench_report_begin(&rep, "bench_metrics");
    bench_report_row(&rep, "seconds_full_set", "1920x1080", best, best_bare, best / best_bare);
    bench_report_summary(&rep, "ratio_to_bare_loop", best / best_bare, 150, best / best_bare <= 150);
    free(ref), free(test), free(mask), free(depth), free(se);
    return bench_report_end(&rep, json_path) ? 0 : 1;
}
