/* ref_check: what the reference's tests share: a render checked against
 * a closed form by its own error bars, and small scenes written for a test.
 * With M replicates error / stderr follows Student's t with M - 1 degrees
 * of freedom (the granularity floor only widens it), so the fraction of
 * pixels beyond k standard errors may not exceed P(|t| > k) by more than a
 * binomial allowance of 5 sigma; a pixel with stderr 0 claims to be exact
 * and must be. */
#ifndef REF_CHECK_H
#define REF_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "check.h"
#include "rtao.h"
#include "scene_writer.h"

typedef double (*expected_fn)(const double p[3], const double n[3], void *ctx);

typedef struct result {
    int pixels, exact_pixels, beyond2, beyond4, exact_bad;
    int replicates;
    double mean_err, mean_bound;
} result;

/* Pixel (x, y)'s surface point and normal in world coordinates, from the
 * image's depth and normal channels. */
static inline void pixel_world(const image *img, const scene *s, const camera *cam, int x, int y,
                               double p[3], double nw[3])
{
    size_t i = (size_t)y * img->width + x;
    const float *depth = image_channel(img, "depth");
    const float *n[3] = {image_channel(img, "N.x"), image_channel(img, "N.y"),
                         image_channel(img, "N.z")};
    double o[3], d[3];
    camera_ray(cam, x + 0.5, y + 0.5, o, d);
    double along = d[0] * cam->forward[0] + d[1] * cam->forward[1] + d[2] * cam->forward[2];
    for (int k = 0; k < 3; k++) {
        p[k] = o[k] + d[k] * depth[i] / along + s->origin[k];
        nw[k] = n[0][i] * cam->right[k] + n[1][i] * cam->up[k] - n[2][i] * cam->forward[k];
    }
}

/* Compares channel `ao` of img with expected(p) at every surface pixel
 * where expected() is defined (returns a value >= 0). */
static inline result compare(const image *img, const scene *s, const camera *cam, const char *ao,
                      const char *se_name, expected_fn fn, void *ctx)
{
    result r = {0};
    const char *reps = image_get_meta(img, "ssaoval.replicates");
    r.replicates = reps ? atoi(reps) : 0;
    const float *a = image_channel(img, ao), *se = image_channel(img, se_name),
                *mask = image_channel(img, "mask");
    double sum_e = 0, sum_v = 0;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            size_t i = (size_t)y * img->width + x;
            if (mask[i] == 0)
                continue;
            double p[3], nw[3];
            pixel_world(img, s, cam, x, y, p, nw);
            double want = fn(p, nw, ctx);
            if (want < 0)
                continue;
            double e = a[i] - want;
            if (se[i] == 0) {
                /* Claimed exact (proven unoccluded): float rounding only. */
                r.exact_pixels++;
                r.exact_bad += fabs(e) > 1e-6;
                continue;
            }
            r.pixels++;
            r.beyond2 += fabs(e) > 2 * se[i];
            r.beyond4 += fabs(e) > 4 * se[i];
            sum_e += e;
            sum_v += (double)se[i] * se[i];
        }
    if (r.pixels) {
        r.mean_err = sum_e / r.pixels;
        r.mean_bound = 4 * sqrt(sum_v) / r.pixels;
    }
    return r;
}

/* At most n * p plus 5 binomial sigma (and one pixel). */
static inline double allowance(int n, double p)
{
    return n * p + 5 * sqrt(n * p * (1 - p)) + 1;
}

static inline void check_result(const char *what, result r, int min_pixels)
{
    int n = r.pixels;
    CHECK(r.replicates >= 2, "%s: the image records %d replicates", what, r.replicates);
    if (r.replicates < 2)
        return;
    double p2 = rtao_t_tail(2, r.replicates - 1), p4 = rtao_t_tail(4, r.replicates - 1);
    CHECK(n + r.exact_pixels >= min_pixels, "%s: only %d pixels tested", what, n + r.exact_pixels);
    CHECK(r.exact_bad == 0, "%s: %d pixels with stderr 0 are wrong", what, r.exact_bad);
    CHECK(r.beyond2 <= allowance(n, p2), "%s: %d of %d pixels beyond 2 stderr (allowed %.1f)",
          what, r.beyond2, n, allowance(n, p2));
    CHECK(r.beyond4 <= allowance(n, p4), "%s: %d of %d pixels beyond 4 stderr (allowed %.1f)",
          what, r.beyond4, n, allowance(n, p4));
    CHECK(fabs(r.mean_err) <= r.mean_bound || n == 0, "%s: mean error %.3g beyond %.3g", what,
          r.mean_err, r.mean_bound);
    printf("  %-46s %5d px (+%4d exact)  beyond 2se %.4f (t %.4f)  beyond 4se %.4f (t %.4f)  "
           "mean err %+.1e\n", what, n, r.exact_pixels, n ? (double)r.beyond2 / n : 0, p2,
           n ? (double)r.beyond4 / n : 0, p4, r.mean_err);
}

static inline scene *load(const char *path)
{
    ao_error err = {0};
    scene *s = scene_load(path, NULL, &err);
    CHECK(s != NULL, "load %s: %s", path, err.msg);
    return s;
}

static inline image *render(const scene *s, const camera *cam, rtao_desc d)
{
    ao_error err = {0};
    rtao_scene *rs = rtao_scene_create(s, 0, &err);
    image *img = rs ? rtao_render(rs, cam, &d, NULL, &err) : NULL;
    CHECK(img != NULL, "render: %s", err.msg);
    rtao_scene_destroy(rs);
    return img;
}

static inline camera look(const scene *s, double ex, double ey, double ez, double ax, double ay, double az,
                   double upz, int w, int h, double fov)
{
    scene_camera_desc cd = {.has_look = 3, .look_from = {ex, ey, ez}, .look_at = {ax, ay, az},
                            .has_up = upz != 0, .up = {0, upz != 0 ? 0 : 1, upz},
                            .yfov_deg = fov, .width = w, .height = h};
    camera cam;
    ao_error err = {0};
    CHECK(scene_make_camera(s, &cd, &cam, NULL, &err) == 0, "camera: %s", err.msg);
    return cam;
}

static inline const char *write(const char *name, scene_writer *w)
{
    static char path[8][512];
    static int slot;
    char *p = path[slot++ % 8];
    snprintf(p, 512, "%s/%s.gltf", check_tmpdir(), name);
    ao_error err = {0};
    CHECK(scene_writer_write(w, p, 0, &err) == 0, "%s", err.msg);
    scene_writer_destroy(w);
    return p;
}

static inline void add_quad(scene_writer *w, const char *name, const double c[3], const double u[3],
                     const double v[3])
{
    scene_mesh m = {0};
    scene_mesh_quad(&m, c, u, v);
    scene_writer_node(w, name, scene_writer_mesh(w, name, &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
}

#endif
