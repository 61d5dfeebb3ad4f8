/* AO in motion: the change metric's known answers on frames made here (a
 * camera over a ground plane, the truth a field fixed to the world), and
 * camera paths (metrics/README.md, "In motion"; scenes/README.md, "Camera
 * paths"). */
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "camera_path.h"
#include "check.h"
#include "metric_motion.h"
#include "rng.h"

enum { W = 128, H = 96, N = W * H };

static double gauss(rng_pcg32 *r)
{
    double u = (rng_pcg32_next(r) + 0.5) / 4294967296.0, v = (rng_pcg32_next(r) + 0.5) / 4294967296.0;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

/* The truth fixed to the world: smooth over the ground. */
static double field(const double p[3])
{
    return 0.6 + 0.3 * sin(1.3 * p[0]) * cos(0.9 * p[2]);
}

/* A frame of the ground plane y = 0 seen from eye: its camera, the
 * reference's depth and mask, and each pixel's ground point. */
typedef struct frame {
    camera cam;
    float depth[N], mask[N], test[N], ref[N], se[N];
    double p[N][3];
    metric_frame f;
} frame;

static void make_frame(frame *fr, double ex, double ez)
{
    double eye[3] = {ex, 3.0, ez}, at[3] = {ex, 0.0, ez - 4.0}, up[3] = {0, 1, 0};
    memset(fr, 0, sizeof *fr);
    camera_look_at(&fr->cam, eye, at, up);
    fr->cam.width = W, fr->cam.height = H, fr->cam.yfov = 50 * M_PI / 180, fr->cam.znear = 0.1, fr->cam.zfar = 100;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int i = y * W + x;
            double o[3], d[3];
            camera_ray(&fr->cam, x + 0.5, y + 0.5, o, d);
            double t = d[1] < -1e-6 ? -o[1] / d[1] : -1;
            if (t <= 0 || t > 60) {
                fr->depth[i] = 0, fr->mask[i] = 0;
                continue;
            }
            for (int k = 0; k < 3; k++)
                fr->p[i][k] = o[k] + t * d[k];
            fr->depth[i] = (float)(t * (d[0] * fr->cam.forward[0] + d[1] * fr->cam.forward[1] +
                                        d[2] * fr->cam.forward[2]));
            fr->mask[i] = 1;
            fr->ref[i] = fr->test[i] = (float)field(fr->p[i]);
        }
    fr->f = (metric_frame){.cam = &fr->cam, .test = fr->test, .ref = fr->ref, .depth = fr->depth,
                           .mask = fr->mask};
}

static metric_change change(const frame *a, const frame *b)
{
    metric_change c;
    ao_error err = {0};
    CHECK(metric_change_between(&a->f, &b->f, &c, &err) == 0, "change: %s", err.msg);
    return c;
}

static void test_change(void)
{
    static frame a, b;
    /* 1. A still camera and a tile fixed to the screen (the design's): the
     * test does not change, nor does the truth (one reference): exactly 0. */
    make_frame(&a, 0, 0);
    make_frame(&b, 0, 0);
    for (int i = 0; i < N; i++) {
        float tile = 0.02f * (float)(((i % W) & 3) + 4 * ((i / W) & 3)) / 15;
        a.test[i] += tile, b.test[i] += tile;
        a.se[i] = b.se[i] = 0.01f;
    }
    a.f.ref_stderr = a.se, b.f.ref_stderr = b.se;
    a.f.truth_samples = b.f.truth_samples = 7; /* one reference twice */
    metric_change c = change(&a, &b);
    CHECK(c.change == 0 && c.raw == 0 && c.pixels > N / 2, "still camera, fixed tile: change %g (raw %g) over %ld px",
          c.change, c.raw, c.pixels);

    /* 2. A camera sliding over an open plane (AO 1 everywhere): 0. */
    make_frame(&a, 0, 0);
    make_frame(&b, 0.137, -0.05);
    for (int i = 0; i < N; i++)
        a.test[i] = a.ref[i] = b.test[i] = b.ref[i] = 1.0f;
    c = change(&a, &b);
    CHECK(c.change == 0 && c.pixels > N / 2, "open plane, sliding camera: change %g over %ld px", c.change, c.pixels);

    /* 3. Temporal noise of sigma on a still camera, the truth exact: sigma
     * sqrt 2, within 5% (the rms of 12,000 pixels is within 1% of it). */
    rng_pcg32 r = rng_pcg32_seed(3, 1);
    make_frame(&a, 0, 0);
    make_frame(&b, 0, 0);
    const double sigma = 0.02;
    for (int i = 0; i < N; i++)
        a.test[i] += (float)(sigma * gauss(&r)), b.test[i] += (float)(sigma * gauss(&r));
    c = change(&a, &b);
    CHECK(fabs(c.change - sigma * sqrt(2)) <= 0.05 * sigma * sqrt(2), "temporal noise %g: change %g, want %g",
          sigma, c.change, sigma * sqrt(2));

    /* 4. The truth's own noise is not flicker: an exact test against two
     * references of independent noise s (their standard error s) reads 0
     * within the sampling error of the correction (the mean square of
     * e = -(n_b - n_a) has sd sqrt(2) var / sqrt(pixels); 4 of those). */
    make_frame(&a, 0, 0);
    make_frame(&b, 0.21, -0.1);
    const double s = 0.01;
    for (int i = 0; i < N; i++) {
        a.ref[i] += (float)(s * gauss(&r)), b.ref[i] += (float)(s * gauss(&r));
        a.se[i] = b.se[i] = (float)s;
    }
    a.f.ref_stderr = a.se, b.f.ref_stderr = b.se;
    a.f.truth_samples = 1, b.f.truth_samples = 2;
    c = change(&a, &b);
    double var = c.truth_noise * c.truth_noise, bound = 4 * sqrt(2) * var / sqrt((double)c.pixels);
    CHECK(c.change * c.change <= bound && c.raw > 0.9 * c.truth_noise,
          "reference noise %g: change %g (raw %g, the truth's noise %g), squared above %g", s, c.change, c.raw,
          c.truth_noise, bound);
    CHECK(c.truth_rejected < 0.01 * c.pixels, "reference noise %g: %ld of %ld points ruled out by the truth", s,
          c.truth_rejected, c.pixels);

    /* 5. The reprojection finds the point: the truth fixed to the world
     * changes between views only by the bilinear interpolation's error
     * (under 2e-3 here; a pixel off would read about 1e-2), and a test
     * wrong by 10% but wrong the same way from every view (0.9 of the
     * truth) reads a tenth of it, between frames near and far apart. */
    static frame f;
    make_frame(&a, 0, 0);
    for (int step = 0; step < 2; step++) {
        make_frame(&f, step ? 0.8 : 0.113, step ? -0.6 : -0.071);
        for (int i = 0; i < N; i++)
            a.test[i] = 0.9f * a.ref[i], f.test[i] = 0.9f * f.ref[i];
        c = change(&a, &f);
        CHECK(c.truth_change < 2e-3 && fabs(c.change - 0.1 * c.truth_change) < 1e-3 * c.truth_change + 1e-7 &&
                  c.pixels > N / 3,
              "a view-independent error, %s apart: change %g (the truth's %g) over %ld px", step ? "far" : "near",
              c.change, c.truth_change, c.pixels);
    }
    /* ... and a camera recorded a pixel's width off (5 cm at 5 m) is seen:
     * the truth then changes by more than its noise and the floor at most
     * points, which it rules out, where the right camera loses 1% (far
     * away, where a pixel spans most of the field's curvature). */
    make_frame(&f, 0.113, -0.071);
    metric_change right = change(&a, &f);
    f.cam.eye[0] += 0.05;
    c = change(&a, &f);
    CHECK(right.truth_rejected < 0.02 * right.pixels && c.truth_rejected > c.pixels,
          "a camera a pixel off: %ld points ruled out by the truth (%ld kept), %ld when right", c.truth_rejected,
          c.pixels, right.truth_rejected);


    /* 6. A tile fixed to the screen swims over a moving surface: a change of
     * about its amplitude. */
    make_frame(&a, 0, 0);
    make_frame(&b, 0.113, -0.071);
    for (int i = 0; i < N; i++) {
        float tile = 0.04f * (float)((((i % W) & 3) + 4 * ((i / W) & 3)) % 2 ? 1 : -1);
        a.test[i] += tile, b.test[i] += tile;
    }
    c = change(&a, &b);
    CHECK(c.change > 0.3 * 0.04, "a fixed tile on a moving camera: change %g, want most of 0.04", c.change);

    /* 7. What frame a does not show is left out: where a holds something
     * nearer (an occluder, depth 30% less), b's points are disoccluded. */
    make_frame(&a, 0, 0);
    make_frame(&b, 0.113, -0.071);
    long all = change(&a, &b).pixels;
    for (int y = 30; y < 60; y++)
        for (int x = 40; x < 80; x++)
            a.depth[y * W + x] *= 0.7f, a.test[y * W + x] = 0;
    c = change(&a, &b);
    CHECK(c.change < 1e-6 && c.pixels < all - 30 * 40 + 200 && c.pixels > all - 30 * 40 - 400,
          "disocclusion: change %g, %ld px of %ld (a's occluder covers 1200)", c.change, c.pixels, all);

    /* Bad input: another size. */
    frame *small = &f;
    make_frame(small, 0, 0);
    small->cam.width = W / 2;
    metric_change bad;
    ao_error err = {0};
    CHECK(metric_change_between(&a.f, &small->f, &bad, &err) != 0 && strstr(err.msg, "one size"),
          "frames of two sizes: %s", err.msg);
}

static int read_path(const char *text, camera_path *p, ao_error *err)
{
    cJSON *o = cJSON_Parse(text);
    int rc = camera_path_read(o, "walk.json", "path", p, err);
    cJSON_Delete(o);
    return rc;
}

static void test_paths(void)
{
    camera_path p;
    ao_error err = {0};
    CHECK(read_path("{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1, 0], \"look_at\": [0, 1, -1]},"
                    "{\"t\": 2, \"look_from\": [4, 1, 0], \"look_at\": [4, 1, -1], \"yfov\": 40}],"
                    "\"frames\": 5, \"fps\": 2}",
                    &p, &err) == 0,
          "a linear path: %s", err.msg);
    scene_camera_desc d;
    camera_path_frame(&p, 1, 64, 36, &d);
    CHECK(d.look_from[0] == 1 && d.look_at[2] == -1 && d.yfov_deg == 55 && d.width == 64,
          "frame 1 of 5 at 2 fps: a quarter of the way (from x %g, yfov %g)", d.look_from[0], d.yfov_deg);
    camera_path_frame(&p, 4, 64, 36, &d);
    CHECK(d.look_from[0] == 4, "the last frame at the last keyframe (x %g)", d.look_from[0]);
    p.frames = 9;
    camera_path_frame(&p, 8, 64, 36, &d);
    CHECK(d.look_from[0] == 4, "past the last keyframe the path holds still (x %g)", d.look_from[0]);

    /* Catmull-Rom passes through its keys and is smooth between them. */
    CHECK(read_path("{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1, 0], \"look_at\": [0, 0, -5]},"
                    "{\"t\": 1, \"look_from\": [1, 1, 1], \"look_at\": [0, 0, -5]},"
                    "{\"t\": 2, \"look_from\": [2, 1, 0], \"look_at\": [0, 0, -5]}],"
                    "\"frames\": 9, \"fps\": 4, \"interpolation\": \"catmull-rom\"}",
                    &p, &err) == 0,
          "a Catmull-Rom path: %s", err.msg);
    camera_path_frame(&p, 4, 64, 36, &d);
    double mid[3] = {d.look_from[0], d.look_from[1], d.look_from[2]};
    camera_path_frame(&p, 2, 64, 36, &d);
    CHECK(mid[0] == 1 && mid[2] == 1 && d.look_from[2] > 0.5 && d.look_from[2] < 1,
          "through the middle key (%g, %g, %g); a quarter in, z %g", mid[0], mid[1], mid[2], d.look_from[2]);

    /* Bad paths: the file and the field named, every problem at once. */
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"{\"keyframes\": [], \"frames\": 3}", "walk.json: path.keyframes: expected a list of 1 to 64"},
        {"{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1, 0], \"look_at\": [0, 1, -1]}]}", "path: a path needs \"frames\""},
        {"{\"keyframes\": [{\"t\": 1, \"look_from\": [0, 1, 0], \"look_at\": [0, 1, -1]},"
         "{\"t\": 1, \"look_from\": [1, 1, 0], \"look_at\": [1, 1, -1]}], \"frames\": 3}",
         "path.keyframes[1].t: 1, not after"},
        {"{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1], \"look_at\": [0, 1, -1]}], \"frames\": 3}",
         "path.keyframes[0].look_from: expected [X, Y, Z]"},
        {"{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1, 0], \"look_at\": [0, 1, -1]}], \"frames\": 0}",
         "path.frames"},
        {"{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1, 0], \"look_at\": [0, 1, -1]}], \"frames\": 3, "
         "\"interpolation\": \"cubic\"}",
         "path.interpolation: expected \"linear\" or \"catmull-rom\""},
        {"{\"keyframes\": [{\"t\": 0, \"look_from\": [0, 1, 0], \"look_at\": [0, 1, -1], \"roll\": 3}], \"frames\": 3}",
         "roll"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        ao_error e = {0};
        CHECK(read_path(bad[k].text, &p, &e) != 0 && e.code == AO_ERR_INPUT && strstr(e.msg, bad[k].want),
              "bad path %zu: '%s' lacks '%s'", k, e.msg, bad[k].want);
    }
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_change();
    test_paths();
    return check_finish();
}
