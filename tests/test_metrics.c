/* Metrics on images with a known answer. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "metric.h"
#include "rng.h"

#define W 128
#define H 96

static float smooth(int x, int y)
{
    return 0.5f + 0.3f * sinf(x * 0.03f) * cosf(y * 0.025f);
}

static double gauss(rng_pcg32 *r)
{
    double u = (rng_pcg32_next(r) + 0.5) / 4294967296.0, v = (rng_pcg32_next(r) + 0.5) / 4294967296.0;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

static metric_result run(const float *t, const float *r, int w, int h, int allow)
{
    metric_images in = {.width = w, .height = h, .test = t, .ref = r};
    metric_result m;
    ao_error err = {0};
    CHECK(metric_compare(&in, &(metric_desc){.allow_nonfinite = allow}, &m, &err) == 0, "%s", err.msg);
    return m;
}

/* The edge band: a depth step is a discontinuity; a plane seen at a grazing
 * angle (1/depth linear across the screen, depth growing ~30x over the
 * image) and a crease (two planes meeting) are not. */
static void test_edges(void)
{
    static float ao[W * H], grazing[W * H], step[W * H], crease[W * H];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int i = y * W + x;
            ao[i] = 0.8f;
            grazing[i] = (float)(1.0 / (1.0 - 0.0101 * y));
            step[i] = x < W / 2 ? 2.0f : 3.0f;
            crease[i] = (float)(x < W / 2 ? 4.0 + 0.05 * x : 4.0 + 0.05 * (W - x));
        }
    const float *depths[3] = {grazing, step, crease};
    long want_min[3] = {0, 2 * H, 0}, want_max[3] = {0, 4 * H, 0};
    const char *names[3] = {"grazing plane", "depth step", "crease"};
    for (int k = 0; k < 3; k++) {
        metric_images in = {.width = W, .height = H, .test = ao, .ref = ao,
                            .test_depth = depths[k], .ref_depth = depths[k]};
        metric_result m;
        ao_error err = {0};
        CHECK(metric_compare(&in, &(metric_desc){0}, &m, &err) == 0, "%s", err.msg);
        CHECK(m.excluded_edges >= want_min[k] && m.excluded_edges <= want_max[k],
              "%s: %ld edge pixels, want %ld..%ld", names[k], m.excluded_edges, want_min[k],
              want_max[k]);
    }
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_edges();
    static float a[W * H], b[W * H];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            a[y * W + x] = smooth(x, y);

    metric_result m = run(a, a, W, H, 0);
    CHECK(m.all.rmse == 0 && m.all.mae == 0 && m.all.max_abs == 0, "identical: zero error");
    CHECK(m.ssim == 1.0, "identical: ssim %.17g", m.ssim);
    CHECK(isinf(m.psnr), "identical: psnr is +inf (null in JSON)");
    CHECK(m.banding == 0 && m.noise == 0, "identical: banding %g noise %g", m.banding, m.noise);

    for (int i = 0; i < W * H; i++)
        b[i] = a[i] + 0.03f;
    m = run(b, a, W, H, 0);
    CHECK(fabs(m.all.bias - 0.03) < 1e-6 && fabs(m.all.rmse - 0.03) < 1e-6, "shift: bias %g rmse %g", m.all.bias,
          m.all.rmse);
    CHECK(m.noise < 1e-4, "shift: no noise (%g)", m.noise);

    /* Gaussian noise of known sigma: Immerkaer within 10%. */
    double sigmas[] = {0.005, 0.01, 0.03, 0.1};
    for (int k = 0; k < 4; k++) {
        rng_pcg32 r = rng_pcg32_seed(17 + k, 3);
        for (int i = 0; i < W * H; i++)
            b[i] = a[i] + (float)(sigmas[k] * gauss(&r));
        m = run(b, a, W, H, 0);
        CHECK(fabs(m.noise - sigmas[k]) < 0.1 * sigmas[k], "noise %g measured %g", sigmas[k], m.noise);
        /* Below half the banding of a 64-level gradient (0.021, below). */
        CHECK(m.banding < 0.01, "noise %g raised banding to %g", sigmas[k], m.banding);
    }

    /* A smooth gradient quantised to L levels: banding falls as L rises. */
    int levels[] = {8, 16, 32, 64, 256};
    double prev = INFINITY;
    static float g[256 * 64], q[256 * 64];
    unsigned char valid[256 * 64];
    memset(valid, 1, sizeof valid);
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 256; x++)
            g[y * 256 + x] = (x + 0.5f) / 256.0f;
    for (int k = 0; k < 5; k++) {
        for (int i = 0; i < 256 * 64; i++)
            q[i] = floorf(g[i] * levels[k]) / (levels[k] - 1);
        double band = metric_banding(q, valid, 256, 64);
        metric_result mq = run(q, g, 256, 64, 0);
        CHECK(band < prev, "banding %g at %d levels does not fall (previous %g)", band, levels[k], prev);
        CHECK(mq.noise < 0.002, "quantised to %d: noise %g should stay near 0", levels[k], mq.noise);
        printf("  levels %3d  banding %.4f  full-reference %.4f  noise %.5f\n", levels[k], band, mq.banding, mq.noise);
        prev = band;
    }
    CHECK(metric_banding(g, valid, 256, 64) == 0, "the smooth gradient has no banding");

    /* Edge cases: constant images, all background, 1x1 and 7x7, non-finite. */
    float c1[49], c2[49], mask0[49] = {0};
    for (int i = 0; i < 49; i++)
        c1[i] = 0.7f, c2[i] = 0.7f;
    m = run(c1, c2, 7, 7, 0);
    CHECK(m.valid_pixels == 49 && m.ssim == 1.0 && m.all.rmse == 0, "7x7 constant");
    m = run(c1, c2, 1, 1, 0);
    CHECK(m.valid_pixels == 1 && m.all.rmse == 0 && m.noise == 0, "1x1");
    metric_images bg = {.width = 7, .height = 7, .test = c1, .ref = c2, .test_mask = mask0};
    ao_error err = {0};
    CHECK(metric_compare(&bg, NULL, &m, &err) == 0 && m.valid_pixels == 0 && m.excluded_background == 49,
          "all background: no valid pixels, counted");
    c1[10] = NAN;
    c1[11] = INFINITY;
    ao_error e2 = {0};
    metric_images nf = {.width = 7, .height = 7, .test = c1, .ref = c2};
    CHECK(metric_compare(&nf, NULL, &m, &e2) != 0 && e2.code == AO_ERR_INPUT && strstr(e2.msg, "not finite"),
          "non-finite: an input error (%s)", e2.msg);
    m = run(c1, c2, 7, 7, 1);
    CHECK(m.excluded_nonfinite == 2 && m.valid_pixels == 47, "--allow-nonfinite masks and counts them");
    return check_finish();
}
