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

/* A box blur of b x b pixels (b = 1: a copy), clamped at the borders, as
 * the SSAO's blur pass. */
static void box_blur(const float *in, float *out, int w, int h, int b)
{
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double sum = 0;
            for (int dy = -b / 2; dy < b - b / 2; dy++)
                for (int dx = -b / 2; dx < b - b / 2; dx++) {
                    int sx = x + dx < 0 ? 0 : x + dx >= w ? w - 1 : x + dx;
                    int sy = y + dy < 0 ? 0 : y + dy >= h ? h - 1 : y + dy;
                    sum += in[sy * w + sx];
                }
            out[y * w + x] = (float)(sum / (b * b));
        }
}

/* Staircases of known step and width, as SSAO without rotation draws them:
 * bands 16 pixels wide, steps of 1/20 (one sample of a 20-sample kernel),
 * contours slanted (one pixel in four rows). */
enum { SW = 256, SH = 128 };
static void staircase(float *img, double step, int width)
{
    for (int y = 0; y < SH; y++)
        for (int x = 0; x < SW; x++)
            img[y * SW + x] = (float)(0.3 + step * floor((x + y / 4) / (double)width));
}

static void test_staircases(void)
{
    static float st[SW * SH], bl[SW * SH], ramp[SW * SH], noisy[SW * SH];
    static unsigned char valid[SW * SH];
    memset(valid, 1, sizeof valid);
    double steps[] = {0.01, 0.05}, prev_step = 0;
    for (int k = 0; k < 2; k++) {
        /* The smooth truth the staircase quantises. */
        for (int y = 0; y < SH; y++)
            for (int x = 0; x < SW; x++)
                ramp[y * SW + x] = (float)(0.3 + steps[k] * ((x + y / 4.0) / 16.0 - 0.5));
        CHECK(metric_banding(ramp, valid, SW, SH) == 0, "a smooth ramp reads as banding %g",
              metric_banding(ramp, valid, SW, SH));
        staircase(st, steps[k], 16);
        double prev = INFINITY, sharp = 0;
        int blurs[] = {1, 2, 4, 8};
        for (int b = 0; b < 4; b++) {
            box_blur(st, bl, SW, SH, blurs[b]);
            double band = metric_banding(bl, valid, SW, SH);
            metric_result m = run(bl, ramp, SW, SH, 0);
            printf("  staircase step %.2f width 16, box %d: banding %.4f (full-reference %.4f)\n", steps[k],
                   blurs[b], band, m.banding);
            if (b == 0)
                sharp = band;
            CHECK(band < prev, "step %g: banding %g under box %d does not fall (previous %g)", steps[k], band,
                  blurs[b], prev);
            /* Not to 0 at the first blur: a band blurred over 8 pixels is
             * still plain to see. */
            CHECK(band > 0.2 * sharp, "step %g: banding %g under box %d, below a fifth of the sharp %g",
                  steps[k], band, blurs[b], sharp);
            /* Against the ramp it quantises: a gentle slope, whose own
             * banding is 0: the edges count as they do alone. */
            CHECK(m.banding <= band && m.banding >= 0.9 * band, "step %g, box %d: %g against the ramp, %g alone",
                  steps[k], blurs[b], m.banding, band);
            prev = band;
        }
        CHECK(sharp > prev_step, "a larger step (%g) reads as more banding", steps[k]);
        prev_step = sharp;
    }
    /* A step the scene has (a shadow's rim: the reference rises as much over
     * the same pixels) is not a false contour, however sharp. */
    staircase(st, 0.05, 16);
    metric_result same = run(st, st, SW, SH, 0);
    CHECK(metric_banding(st, valid, SW, SH) > 0.1 && same.banding == 0,
          "steps the reference has: banding %g against itself", same.banding);

    /* What a real scene does (a house's walls): false bands where the truth
     * is a gentle slope, beside the scene's own sharp contours, which the
     * test draws as the reference does. The scene's contours must not
     * cancel the false ones (definitions 2 subtracted the reference's own
     * banding, and read 0 on the house): the index is the false bands'
     * alone. Here the contours are upright, 16 pixels apart on the blocks'
     * grid, so every block but the first column holds one whole edge (the
     * last column's over fewer smooth pixels: the worst), and with the false
     * bands on the right half the worst fifth of the blocks is the same
     * blocks as with them everywhere. */
    static float mixed_ref[SW * SH];
    for (int y = 0; y < SH; y++)
        for (int x = 0; x < SW; x++)
            st[y * SW + x] = (float)(0.3 + 0.05 * floor(x / 16.0)),
            ramp[y * SW + x] = (float)(0.3 + 0.05 * (x / 16.0 - 0.5)),
            mixed_ref[y * SW + x] = x >= SW / 2 ? ramp[y * SW + x] : st[y * SW + x];
    double alone = run(st, ramp, SW, SH, 0).banding, mixed = run(st, mixed_ref, SW, SH, 0).banding;
    printf("  false bands beside the scene's contours: banding %.4f (%.4f with false bands everywhere)\n", mixed,
           alone);
    CHECK(fabs(mixed - alone) <= 1e-9 * alone && alone > 0.1 && metric_banding(mixed_ref, valid, SW, SH) > 0.05,
          "the scene's own contours cancel false bands: %g beside them, %g alone", mixed, alone);

    /* The reference's noise hides an edge only where it makes the reference
     * rise by 3/4 of the step by chance: at sigma 0.01 (a 256-sample
     * reference's rms standard error on the house) against a sharp step of
     * 0.05, P(|N(0, sigma sqrt 2)| >= 0.0375) = 0.8% of the edges, and an
     * edge also needs a coherent neighbour: at most about twice that. It
     * never makes one. */
    rng_pcg32 rn = rng_pcg32_seed(77, 3);
    for (int i = 0; i < SW * SH; i++)
        mixed_ref[i] = ramp[i] + (float)(0.01 * gauss(&rn));
    double noisy_ref = run(st, mixed_ref, SW, SH, 0).banding;
    printf("  against the ramp with noise sigma 0.01: banding %.4f (%.4f against the ramp)\n", noisy_ref, alone);
    CHECK(noisy_ref <= alone && noisy_ref >= (1 - 2 * 0.008) * alone,
          "a noisy reference moves the banding from %g to %g", alone, noisy_ref);

    /* Noise over the staircase hides it, the more the stronger; pure noise
     * is none. Noise of sigma adds 2 sigma^2 to an edge's contrast D^2 on
     * average, and lets a few edges that just missed the steepness or flank
     * tests qualify: measured +1.7% +- 0.3% (8 seeds) at sigma 0.002, beyond
     * the 0.3% of 2 sigma^2. The 2% allowed for that is this measurement,
     * not a bound derived from the definition (metrics/README.md). */
    staircase(st, 0.05, 16);
    double sigmas[] = {0, 0.002, 0.005, 0.01, 0.02, 0.05}, sharp = 0;
    for (int k = 0; k < 6; k++) {
        rng_pcg32 r = rng_pcg32_seed(41 + k, 5);
        for (int i = 0; i < SW * SH; i++)
            noisy[i] = st[i] + (float)(sigmas[k] * gauss(&r));
        double band = metric_banding(noisy, valid, SW, SH);
        for (int i = 0; i < SW * SH; i++)
            noisy[i] = ramp[i] + (float)(sigmas[k] * gauss(&r));
        double pure = metric_banding(noisy, valid, SW, SH);
        printf("  staircase step 0.05 + noise sigma %.3f: banding %.4f; the ramp + that noise %.4f\n",
               sigmas[k], band, pure);
        if (k == 0)
            sharp = band;
        double rise = 1 + 2 * sigmas[k] * sigmas[k] / (0.05 * 0.05);
        CHECK(band <= sharp * rise * 1.02, "noise %g raised the staircase's banding to %g (sharp %g)", sigmas[k],
              band, sharp);
        if (sigmas[k] >= 0.01)
            CHECK(band < sharp, "noise %g does not hide the staircase at all (%g, sharp %g)", sigmas[k], band, sharp);
        if (sigmas[k] >= 0.05)
            CHECK(band < 0.1 * sharp, "noise as strong as the step hides it (%g, sharp %g)", band, sharp);
        CHECK(pure < 0.01 * sharp, "noise %g alone reads as banding %g", sigmas[k], pure);
    }
}

/* The error split's known answers: terms that add up to S - T at every
 * pixel to float precision, shares and the cross term to 1, each term's
 * rmse and bias the hand-computed ones, scored pixels only, and the terms
 * a reference without a screen-space truth cannot have left out. */
static void test_split(void)
{
    enum { N = 4096 };
    static float S[N], C[N], T[N], Hs[N], Hg[N], Hl[N], m0[N], m1[N], m2[N];
    static unsigned char valid[N];
    rng_pcg32 r = rng_pcg32_seed(5, 9);
    double sum = 0, sum2 = 0, est2 = 0;
    long n = 0;
    for (int i = 0; i < N; i++) {
        T[i] = (float)(0.5 + 0.5 * rng_pcg32_float(&r));
        Hl[i] = T[i] + (float)(0.01 * gauss(&r));
        Hg[i] = Hl[i] - 0.02f * (i % 3 == 0);
        Hs[i] = Hg[i] + 0.05f * (i % 7 == 0);
        C[i] = Hs[i] + 0.04f + (float)(0.02 * gauss(&r));
        S[i] = C[i] + (float)(0.03 * gauss(&r));
        valid[i] = i % 11 != 0;
        if (valid[i]) {
            double e = (double)S[i] - T[i], est = (double)C[i] - Hs[i];
            sum += e, sum2 += e * e, est2 += est * est, n++;
        }
    }
    float *maps[METRIC_SPLIT_MAPS] = {m0, m1, m2};
    metric_split_images in = {.width = 64, .height = 64, .setting = S, .twin = C, .truth = T,
                              .screen = Hs, .screen_guard = Hg, .screen_layers = Hl,
                              .valid = valid};
    metric_split sp;
    ao_error err = {0};
    CHECK(metric_split_compute(&in, &sp, maps, &err) == 0, "split: %s", err.msg);
    CHECK(sp.pixels == n, "split: %ld pixels scored, %ld valid", sp.pixels, n);
    int worst_ulps = 0, nan_off = 1;
    for (int i = 0; i < N; i++) {
        if (!valid[i]) {
            nan_off &= isnan(m0[i]) && isnan(m1[i]) && isnan(m2[i]);
            continue;
        }
        float e = S[i] - T[i], parts = m0[i] + m1[i] + m2[i];
        int ulps = (int)(fabsf(parts - e) / (nextafterf(fabsf(e), INFINITY) - fabsf(e)));
        worst_ulps = ulps > worst_ulps ? ulps : worst_ulps;
    }
    CHECK(worst_ulps <= 4, "split: the three terms add up to S - T within %d float ULPs (4 allowed)",
          worst_ulps);
    CHECK(nan_off, "split: the maps are NaN off the scored pixels");
    CHECK(fabs(sp.total_rmse - sqrt(sum2 / n)) < 1e-12 && fabs(sp.total_bias - sum / n) < 1e-12,
          "split: the error's rmse and bias");
    CHECK(fabs(sp.estimator.rmse - sqrt(est2 / n)) < 1e-12, "split: estimator rmse %g, want %g",
          sp.estimator.rmse, sqrt(est2 / n));
    CHECK(fabs(sp.sampling.bias + sp.estimator.bias + sp.screen.bias - sp.total_bias) < 1e-12,
          "split: the biases add up to the error's");
    CHECK(fabs(sp.sampling.share + sp.estimator.share + sp.screen.share + sp.cross_share - 1) < 1e-12,
          "split: the shares and the cross term add up to 1");
    CHECK(fabs(sp.off_screen.bias - 0.05 * ceil(N / 7.0) * 10 / 11 / n) < 2e-3 &&
              fabs(sp.hidden.bias + 0.02 / 3) < 2e-3,
          "split: off screen %+.4f (~+0.0071), hidden %+.4f (~-0.0067)", sp.off_screen.bias,
          sp.hidden.bias);
    CHECK(fabs(sp.screen_layered.rmse - 0.01) < 1e-3, "split: what neither recovers: rmse %.4f "
          "(the added noise, 0.01)", sp.screen_layered.rmse);
    /* Without the screen-space truth: sampling and method only. */
    in.screen = in.screen_guard = in.screen_layers = NULL;
    CHECK(metric_split_compute(&in, &sp, NULL, &err) == 0, "split without H: %s", err.msg);
    CHECK(isnan(sp.estimator.rmse) && isnan(sp.screen.rmse) && isnan(sp.off_screen.rmse) &&
              isfinite(sp.method.rmse) &&
              fabs(sp.sampling.share + sp.method.share + sp.cross_share - 1) < 1e-12,
          "split without H: sampling and method, no estimator or screen-space term");
    cJSON *o = cJSON_CreateObject();
    metric_split_to_json(&sp, o);
    CHECK(!cJSON_GetObjectItem(o, "estimator_rmse") && cJSON_GetObjectItem(o, "method_rmse"),
          "split without H: its JSON leaves the terms out rather than writing null");
    cJSON_Delete(o);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_split();
    test_edges();
    test_staircases();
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
