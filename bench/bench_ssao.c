/* bench_ssao: what the estimators and the alpha masks cost, as ratios
 * measured side by side in one run (rounds alternate; best of N).
 *
 * 1. The AO pass of HBAO and GTAO against the design's SSAO, on room and
 *    corner (320x180): at their defaults (SSAO kernel 20: 20 samples;
 *    HBAO 8 directions x 4 steps: 32; GTAO 4 slices x 4 steps per side:
 *    32) and at equal samples (HBAO 5 x 4, GTAO 5 x 2 x 2: 20), with the
 *    texture fetches per pixel beside them.
 * 2. Alpha masks: the depth pre-pass and the reference's rays per second
 *    on the checkerboard-masked plate over a floor, against the same file
 *    with alphaMode OPAQUE (the discard, and Embree's filter function).
 *
 *   bench_ssao [--size WxH] [--rounds N] [--json OUT]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "image.h"
#include "masked_scene.h"
#include "rtao.h"
#include "ssao.h"

/* The median seconds of pass `name` in an image's record. */
static double pass_seconds(const image *img, const char *name)
{
    const char *t = image_get_meta(img, "ssaoval.timing.pass_seconds");
    const char *at = t ? strstr(t, name) : NULL;
    return at ? atof(at + strlen(name) + 1) : NAN;
}

/* Best-of-rounds AO-pass (or depth-pass) time of each desc, the rounds
 * alternating between them. */
static void time_descs(const scene *s, const camera *cam, const ssao_desc *descs, int n,
                       const char *pass, int rounds, double *best, double *fetches)
{
    for (int k = 0; k < n; k++)
        best[k] = INFINITY, fetches[k] = NAN;
    for (int r = 0; r < rounds; r++)
        for (int k = 0; k < n; k++) {
            ao_error err = {0};
            ssao_desc d = descs[k];
            d.repeat = 5;
            ssao_renderer *rr = ssao_renderer_create(s, cam, &d, &err);
            image *img = rr ? ssao_renderer_render(rr, &err) : NULL;
            if (!img) {
                fprintf(stderr, "bench_ssao: %s\n", err.msg);
                exit(1);
            }
            best[k] = fmin(best[k], pass_seconds(img, pass));
            const char *f = image_get_meta(img, "ssaoval.fetches.by_pass");
            const char *at = f ? strstr(f, pass) : NULL;
            fetches[k] = at ? atof(at + strlen(pass) + 1) : NAN;
            image_destroy(img);
            ssao_renderer_destroy(rr);
        }
}

static void part_estimators(bench_report *rep, int w, int h, int rounds)
{
    printf("1. AO pass against the design's SSAO (%dx%d, best of %d rounds of 5 frames)\n", w, h,
           rounds);
    static const char *const scenes[] = {"room", "corner"};
    /* Every method at its defaults (the table's), then HBAO and GTAO at
     * the design's 20 samples. */
    enum { N = SSAO_METHOD_COUNT + 2 };
    struct { char name[64]; ssao_desc d; } descs[N];
    for (int m = 0; m < SSAO_METHOD_COUNT; m++) {
        descs[m].d = ssao_desc_resolve((ssao_desc){.method = (ssao_method)m});
        snprintf(descs[m].name, sizeof descs[m].name, "%s %g", ssao_method_name((ssao_method)m),
                 ssao_desc_samples(&descs[m].d));
        descs[m].d.radius = 0, descs[m].d.noise_size = 0, descs[m].d.blur_size = 0;
    }
    descs[N - 2].d = (ssao_desc){.method = SSAO_METHOD_HBAO, .param = {5, 4}, .param_given = 3};
    snprintf(descs[N - 2].name, sizeof descs[N - 2].name, "hbao 5x4 (20 samples)");
    descs[N - 1].d = (ssao_desc){.method = SSAO_METHOD_GTAO, .param = {5, 2}, .param_given = 3};
    snprintf(descs[N - 1].name, sizeof descs[N - 1].name, "gtao 5x2x2 (20 samples)");
    for (size_t si = 0; si < sizeof scenes / sizeof *scenes; si++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s.gltf", SSAOVAL_SCENES_DIR, scenes[si]);
        ao_error err = {0};
        scene *s = scene_load(path, NULL, &err);
        camera cam;
        if (!s || scene_make_camera(s, &(scene_camera_desc){.width = w, .height = h}, &cam, NULL,
                                    &err) != 0) {
            fprintf(stderr, "bench_ssao: %s\n", err.msg);
            exit(1);
        }
        ssao_desc d[N];
        for (int k = 0; k < N; k++)
            d[k] = descs[k].d, d[k].radius = s->defaults.ao_radius;
        double best[N], fetches[N];
        time_descs(s, &cam, d, N, "AOPass", rounds, best, fetches);
        for (int k = 0; k < N; k++) {
            printf("  %-8s %-24s %8.2f ms  %4.0f fetches/px  x%.2f of ssao k20\n", scenes[si],
                   descs[k].name, best[k] * 1e3, fetches[k], best[k] / best[0]);
            char what[96];
            snprintf(what, sizeof what, "ao pass: %s", descs[k].name);
            bench_report_row(rep, what, scenes[si], best[k], best[0], best[k] / best[0]);
        }
        scene_destroy(s);
    }
}

static void part_masks(bench_report *rep, int w, int h, int rounds)
{
    printf("2. Alpha masks: the masked plate against the same plate opaque (%dx%d)\n", w, h);
    /* The tests' checkerboard plate (tests/masked_scene.h), in its temporary folder. */
    const char *paths[2] = {masked_scene_write("bench_masked", "MASK", 0),
                            masked_scene_write("bench_opaque", "OPAQUE", 0)};
    scene *s[2];
    camera cam;
    for (int k = 0; k < 2; k++) {
        ao_error err = {0};
        s[k] = scene_load(paths[k], NULL, &err);
        scene_camera_desc cd = {.has_look = 3, .look_from = {0.37, 6, 0.23},
                                .look_at = {0.37, 0, 0.23}, .has_up = 1, .up = {0, 0, -1},
                                .yfov_deg = 70, .width = w, .height = h};
        if (!s[k] || scene_make_camera(s[k], &cd, &cam, NULL, &err) != 0) {
            fprintf(stderr, "bench_ssao: %s\n", err.msg);
            exit(1);
        }
    }
    /* The depth pre-pass: discard on the masked plate. */
    double depth[2] = {INFINITY, INFINITY}, rays[2] = {0, 0};
    for (int r = 0; r < rounds; r++)
        for (int k = 0; k < 2; k++) {
            double best, fetches;
            ssao_desc d = {.radius = 2.0};
            time_descs(s[k], &cam, &d, 1, "DepthPrePass", 1, &best, &fetches);
            depth[k] = fmin(depth[k], best);
            /* The reference: camera and AO rays through the filter. */
            ao_error err = {0};
            rtao_scene *rs = rtao_scene_create(s[k], 0, &err);
            rtao_desc rd = {.radii = {2.0}, .radius_count = 1, .spp = 64, .seed = 3};
            rtao_stats st;
            double t0 = bench_now();
            image *img = rs ? rtao_render(rs, &cam, &rd, &st, &err) : NULL;
            double t = bench_now() - t0;
            if (!img) {
                fprintf(stderr, "bench_ssao: %s\n", err.msg);
                exit(1);
            }
            rays[k] = fmax(rays[k], (double)st.rays / t);
            image_destroy(img);
            rtao_scene_destroy(rs);
        }
    printf("  depth pre-pass   masked %.3f ms, opaque %.3f ms: x%.2f\n", depth[0] * 1e3,
           depth[1] * 1e3, depth[0] / depth[1]);
    printf("  reference        masked %.1f Mrays/s, opaque %.1f Mrays/s: x%.2f of the rate\n",
           rays[0] / 1e6, rays[1] / 1e6, rays[0] / rays[1]);
    bench_report_row(rep, "depth pre-pass, masked vs opaque", "plate", depth[0], depth[1],
                     depth[0] / depth[1]);
    bench_report_row(rep, "reference rays/s, masked vs opaque", "plate", rays[0], rays[1],
                     rays[0] / rays[1]);
    bench_report_summary(rep, "reference rate with alpha masks (x of opaque)", rays[0] / rays[1],
                         0.5, rays[0] / rays[1] >= 0.5);
    for (int k = 0; k < 2; k++)
        scene_destroy(s[k]);
}

int main(int argc, char **argv)
{
    int w = 320, h = 180, rounds = 3;
    const char *json_path = NULL;
    if (bench_args(argc, argv, &w, &h, &rounds, &json_path) != 0)
        return 2;
    bench_report rep;
    bench_report_begin(&rep, "bench_ssao");
    part_estimators(&rep, w, h, rounds);
    part_masks(&rep, w, h, rounds);
    int rc = bench_report_end(&rep, json_path) ? 0 : 1;
    /* masked_scene.h's files: its folder, left to the system's /tmp cleaning
     * like the tests'; a failed write there is its CHECK's. */
    return rc || check_failed;
}
