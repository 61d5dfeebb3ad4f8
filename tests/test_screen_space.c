/* The screen-space truth H against its known answers (reference/README.md,
 * "The screen-space truth"): where a depth buffer holds every occluder, H
 * equals the truth T; where it cannot (an occluder outside the frame, the
 * space under a floating plate), H differs the way the geometry says, and
 * a guard band, a thin shell or a second layer gives it back.
 *
 * H and T at a pixel use the same rays from the same origin, so where their
 * geometry agrees they agree ray for ray: "H = T within their error bars"
 * is checked as for a closed form (a pixel beyond 2 or 4 combined standard
 * errors is counted, against the t tail plus a 5-sigma binomial allowance),
 * and the difference that a scene must show is asked to be far beyond its
 * error bars. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "closed_forms.h"
#include "ref_check.h"
#include "rtao.h"
#include "scene_writer.h"

/* Which surface pixels a check counts (p, n in world coordinates). */
typedef int (*select_fn)(const double p[3], const double n[3], void *ctx);

typedef struct agreement {
    int pixels, beyond2, beyond4; /* |a - b| beyond k combined standard errors */
    int darker4;                  /* a below b by more than 4 of them */
    double mean_diff;             /* mean of a - b */
    double mean_se;               /* its standard error, as if the pixels were independent */
} agreement;

/* Channels a and b (with their standard errors) over the selected pixels. */
static agreement agree(const image *img, const scene *s, const camera *cam, const char *a,
                       const char *sa, const char *b, const char *sb, select_fn sel, void *ctx)
{
    agreement r = {0};
    const float *va = image_channel(img, a), *ea = image_channel(img, sa),
                *vb = image_channel(img, b), *eb = image_channel(img, sb),
                *mask = image_channel(img, "mask");
    CHECK(va && ea && vb && eb, "channels %s and %s are in the image", a, b);
    if (!va || !ea || !vb || !eb)
        return r;
    double sum = 0, var = 0;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            size_t i = (size_t)y * img->width + x;
            double p[3], n[3];
            if (mask[i] == 0)
                continue;
            pixel_world(img, s, cam, x, y, p, n);
            if (sel && !sel(p, n, ctx))
                continue;
            double d = (double)va[i] - vb[i];
            double se = sqrt((double)ea[i] * ea[i] + (double)eb[i] * eb[i]);
            r.pixels++;
            r.beyond2 += fabs(d) > 2 * se + 1e-6;
            r.beyond4 += fabs(d) > 4 * se + 1e-6;
            r.darker4 += d < -4 * se - 1e-6;
            sum += d;
            var += se * se;
        }
    r.mean_diff = r.pixels ? sum / r.pixels : 0;
    r.mean_se = r.pixels ? sqrt(var) / r.pixels : 0;
    return r;
}

/* a = b within their error bars on the selected pixels. */
static void check_agree(const char *what, agreement r, int replicates, int min_pixels)
{
    double p2 = rtao_t_tail(2, replicates - 1), p4 = rtao_t_tail(4, replicates - 1);
    CHECK(r.pixels >= min_pixels, "%s: only %d pixels compared", what, r.pixels);
    CHECK(r.beyond2 <= allowance(r.pixels, p2), "%s: %d of %d pixels beyond 2 stderr (allowed %.1f)",
          what, r.beyond2, r.pixels, allowance(r.pixels, p2));
    CHECK(r.beyond4 <= allowance(r.pixels, p4), "%s: %d of %d pixels beyond 4 stderr (allowed %.1f)",
          what, r.beyond4, r.pixels, allowance(r.pixels, p4));
    printf("  %-52s %5d px  beyond 2se %.4f  beyond 4se %.4f  mean diff %+.2e\n", what, r.pixels,
           r.pixels ? (double)r.beyond2 / r.pixels : 0, r.pixels ? (double)r.beyond4 / r.pixels : 0,
           r.mean_diff);
}

static double one_ao(const double p[3], const double n[3], void *ctx)
{
    (void)p, (void)n, (void)ctx;
    return 1.0;
}

/* A closed box from lo to hi, its faces wound outwards (add_quad takes a
 * centre and half extents; the normal is u x v). */
static void box(scene_writer *w, const double lo[3], const double hi[3])
{
    double m[3], e[3];
    for (int k = 0; k < 3; k++)
        m[k] = 0.5 * (lo[k] + hi[k]), e[k] = 0.5 * (hi[k] - lo[k]);
    add_quad(w, "bottom", (double[]){m[0], lo[1], m[2]}, (double[]){e[0], 0, 0}, (double[]){0, 0, e[2]});
    add_quad(w, "top", (double[]){m[0], hi[1], m[2]}, (double[]){0, 0, e[2]}, (double[]){e[0], 0, 0});
    add_quad(w, "west", (double[]){lo[0], m[1], m[2]}, (double[]){0, 0, e[2]}, (double[]){0, e[1], 0});
    add_quad(w, "east", (double[]){hi[0], m[1], m[2]}, (double[]){0, e[1], 0}, (double[]){0, 0, e[2]});
    add_quad(w, "north", (double[]){m[0], m[1], lo[2]}, (double[]){0, e[1], 0}, (double[]){e[0], 0, 0});
    add_quad(w, "south", (double[]){m[0], m[1], hi[2]}, (double[]){e[0], 0, 0}, (double[]){0, e[1], 0});
}

/* Pixels whose whole ball of radius R projects inside the frame. */
typedef struct in_frame_ctx {
    const camera *cam;
    const scene *s;
    double R;
} in_frame_ctx;

static int ball_in_frame(const double p[3], const double n[3], void *vctx)
{
    (void)n;
    in_frame_ctx *c = vctx;
    for (int corner = 0; corner < 8; corner++) {
        double q[3], px, py, z;
        for (int k = 0; k < 3; k++)
            q[k] = p[k] - c->s->origin[k] + ((corner >> k) & 1 ? c->R : -c->R);
        if (!camera_project(c->cam, q, &px, &py, &z) || px < 0 || py < 0 ||
            px > c->cam->width || py > c->cam->height)
            return 0;
    }
    return 1;
}

/* Inside a closed box every occluder within R of a visible point is
 * visible too, and nothing lies behind a visible surface but the outside:
 * H = T wherever the radius's ball is in the frame. */
static void test_box_inside(void)
{
    scene_writer *w = scene_writer_create();
    box(w, (double[]){0, 0, 0}, (double[]){4, 4, 4});
    scene *s = load(write("ss_box", w));
    if (!s)
        return;
    camera cam = look(s, 3, 3, 3.2, 0.3, 0.2, 0.5, 0, 96, 64, 70);
    rtao_desc d = {.radii = {0.6}, .radius_count = 1, .spp = 256, .ss = {.on = 1}};
    image *img = render(s, &cam, d);
    in_frame_ctx c = {&cam, s, 0.6};
    if (img) {
        agreement r = agree(img, s, &cam, "H0.ao", "H0.stderr", "ao", "stderr", ball_in_frame, &c);
        check_agree("box, from inside: H = T", r, 8, 1500);
    }
    image_destroy(img);
    scene_destroy(s);
}

/* The floor beside a wall that stands just outside the frame, within the
 * radius: T follows the wall's closed form; H holds no wall (1 exactly,
 * proven); a guard band that takes the wall in makes H = T. */
static int floor_near_wall(const double p[3], const double n[3], void *ctx)
{
    (void)ctx;
    return n[1] > 0.99 && fabs(p[1]) < 1e-4 && p[0] > 1.5;
}

typedef struct wall_at_ctx {
    wall_ctx w;
    double x0;
} wall_at_ctx;

static double wall_at_ao(const double p[3], const double n[3], void *vctx)
{
    wall_at_ctx *c = vctx;
    if (!floor_near_wall(p, n, NULL))
        return -1;
    double q[3] = {c->x0 - p[0], p[1], p[2]};
    return wall_ao(q, n, &c->w);
}

static void test_wall_off_frame(void)
{
    const double x0 = 2.5, R = 1.0;
    scene_writer *w = scene_writer_create();
    /* The floor from x = -10 to the wall, the wall 3 high (centres, half extents). */
    add_quad(w, "floor", (double[]){0.5 * (x0 - 10), 0, 0}, (double[]){0, 0, 10},
             (double[]){0.5 * (x0 + 10), 0, 0});
    add_quad(w, "wall", (double[]){x0, 1.5, 0}, (double[]){0, 1.5, 0}, (double[]){0, 0, 10});
    scene *s = load(write("ss_wall", w));
    if (!s)
        return;
    /* Straight down from 4 above x = 0: the frame reaches x = 2.31 on the
     * floor, the wall stands at 2.5, and a guard band of 50% sees it up to
     * the radius's height. */
    camera cam = look(s, 0, 4, 0, 0, 0, 0, -1, 64, 64, 60);
    rtao_desc d = {.radii = {R}, .radius_count = 1, .spp = 256,
                   .ss = {.on = 1, .guard_band = {0, 50}, .guard_band_count = 2}};
    image *img = render(s, &cam, d);
    if (img) {
        wall_at_ctx c = {{R, 0}, x0};
        result t = compare(img, s, &cam, "ao", "stderr", wall_at_ao, &c);
        check_result("wall off frame: T follows the closed form", t, 200);
        /* H0: no guard band; H1: 50%. */
        result h = compare(img, s, &cam, "H0.ao", "H0.stderr", one_ao, NULL);
        CHECK(h.exact_pixels == 64 * 64 && h.exact_bad == 0,
              "wall off frame: H = 1, proven, at every pixel (%d exact, %d wrong)", h.exact_pixels,
              h.exact_bad);
        agreement r = agree(img, s, &cam, "H1.ao", "H1.stderr", "ao", "stderr", floor_near_wall,
                            NULL);
        check_agree("wall off frame, guard band 50%: H = T", r, 8, 200);
        agreement r0 = agree(img, s, &cam, "H0.ao", "H0.stderr", "ao", "stderr", floor_near_wall,
                             NULL);
        CHECK(r0.mean_diff > 0.05, "wall off frame: H without a guard band is brighter than T by "
              "%.3f on the floor near the edge", r0.mean_diff);
    }
    image_destroy(img);
    scene_destroy(s);
}

/* A plate floating above a floor, seen from above. Thickness inf makes the
 * space under the plate solid: the floor beside it darkens where rays pass
 * under (H < T). A shell thinner than the gap, or a second layer (the
 * floor under the plate, which shows the space between is empty), gives
 * H = T. */
static int floor_only(const double p[3], const double n[3], void *ctx)
{
    (void)ctx;
    return n[1] > 0.99 && fabs(p[1]) < 1e-4;
}

/* Floor pixels within the radius of the plate's edge, beside it. */
static int floor_beside_plate(const double p[3], const double n[3], void *ctx)
{
    double half = *(const double *)ctx, dx = fmax(fabs(p[0]) - half, 0), dz = fmax(fabs(p[2]) - half, 0);
    return floor_only(p, n, NULL) && (dx > 0 || dz > 0) && dx * dx + dz * dz < 1.0;
}

static void test_floating_plate(void)
{
    const double gap = 0.3, R = 1.0;
    scene_writer *w = scene_writer_create();
    add_quad(w, "floor", (double[]){0, 0, 0}, (double[]){0, 0, 10}, (double[]){10, 0, 0});
    add_quad(w, "plate", (double[]){0, gap, 0}, (double[]){0, 0, 0.6}, (double[]){0.6, 0, 0});
    scene *s = load(write("ss_plate", w));
    if (!s)
        return;
    camera cam = look(s, 0, 5, 0, 0, 0, 0, -1, 80, 80, 60);
    rtao_desc d = {.radii = {R}, .radius_count = 1, .spp = 256,
                   .ss = {.on = 1, .thickness = {INFINITY, 0.01 * gap}, .thickness_count = 2,
                          .layers = {1, 2}, .layers_count = 2}};
    image *img = render(s, &cam, d);
    if (img) {
        double half = 0.6;
        /* H0: inf, 1 layer; H1: inf, 2 layers; H2: the thin shell. */
        agreement inf1 = agree(img, s, &cam, "H0.ao", "H0.stderr", "ao", "stderr",
                               floor_beside_plate, &half);
        /* H is never brighter: what it holds is the scene's, and more. */
        double p4 = rtao_t_tail(4, 7);
        CHECK(inf1.beyond4 - inf1.darker4 <= allowance(inf1.pixels, p4),
              "plate, thickness inf: %d floor pixels brighter than T beyond 4 stderr",
              inf1.beyond4 - inf1.darker4);
        CHECK(inf1.pixels > 500 && inf1.mean_diff < -10 * inf1.mean_se,
              "plate, thickness inf: the floor beside it is %+.4f darker than T on average "
              "(standard error %.4f, %d pixels)", inf1.mean_diff, inf1.mean_se, inf1.pixels);
        printf("  plate, thickness inf, 1 layer: the floor beside it H - T %+.4f +- %.4f (%d px, "
               "%d darker beyond 4 stderr)\n", inf1.mean_diff, inf1.mean_se, inf1.pixels,
               inf1.darker4);
        char an[96], sn[96];
        rtao_ss_variant thin = {.thickness = 0.01 * gap, .guard_band = 0, .layers = 1};
        rtao_ss_channel_names(&d, &thin, 0, an, sn);
        check_agree("plate, a shell thinner than the gap: H = T",
                    agree(img, s, &cam, an, sn, "ao", "stderr", NULL, NULL), 8, 3000);
        check_agree("plate, thickness inf, 2 layers: H = T",
                    agree(img, s, &cam, "H1.ao", "H1.stderr", "ao", "stderr", NULL, NULL), 8,
                    3000);
    }
    image_destroy(img);
    scene_destroy(s);
}

/* A closed box floating above a floor, seen from above. A shell deeper
 * than box and gap together makes the gap solid: the floor beside darkens
 * where rays pass under the box (H < T). With a second layer the box's
 * back (its bottom, met from behind) gives the box its exact depth and the
 * gap is free again: H = T. */
static void test_floating_box(void)
{
    const double gap = 0.3, R = 1.0, half = 0.6;
    scene_writer *w = scene_writer_create();
    add_quad(w, "floor", (double[]){0, 0, 0}, (double[]){0, 0, 10}, (double[]){10, 0, 0});
    box(w, (double[]){-half, gap, -half}, (double[]){half, gap + 0.4, half});
    scene *s = load(write("ss_box_floating", w));
    if (!s)
        return;
    camera cam = look(s, 0.5, 5, 0.3, 0, 0, 0, -1, 80, 80, 60);
    rtao_desc d = {.radii = {R}, .radius_count = 1, .spp = 256,
                   .ss = {.on = 1, .thickness = {2.0}, .thickness_count = 1, .layers = {1, 2},
                          .layers_count = 2}};
    image *img = render(s, &cam, d);
    if (img) {
        /* H0: one layer; H1: two. */
        agreement one = agree(img, s, &cam, "H0.ao", "H0.stderr", "ao", "stderr",
                              floor_beside_plate, (void *)&half);
        CHECK(one.pixels > 500 && one.mean_diff < -10 * one.mean_se,
              "floating box, one layer, a deep shell: the floor beside it is %+.4f darker than "
              "T on average (standard error %.4f, %d pixels)", one.mean_diff, one.mean_se,
              one.pixels);
        printf("  floating box, one layer, shell 2: the floor beside it H - T %+.4f +- %.4f\n",
               one.mean_diff, one.mean_se);
        check_agree("floating box, two layers: its exact depth, H = T",
                    agree(img, s, &cam, "H1.ao", "H1.stderr", "ao", "stderr", NULL, NULL), 8, 3000);
    }
    image_destroy(img);
    scene_destroy(s);
}

/* Asking for H changes nothing of T, and H's bytes do not depend on the
 * thread count. */
static void test_invariants(void)
{
    scene_writer *w = scene_writer_create();
    box(w, (double[]){0, 0, 0}, (double[]){4, 4, 4});
    add_quad(w, "plate", (double[]){1.5, 1, 1.5}, (double[]){0, 0, 0.5}, (double[]){0.5, 0, 0});
    scene *s = load(write("ss_inv", w));
    if (!s)
        return;
    camera cam = look(s, 3, 3, 3.2, 0.3, 0.2, 0.5, 0, 64, 40, 70);
    rtao_desc plain = {.radii = {0.6}, .radius_count = 1, .spp = 64, .threads = 2};
    rtao_desc with = plain;
    with.ss = (rtao_ss_desc){.on = 1, .thickness = {INFINITY, 0.1}, .thickness_count = 2,
                             .layers = {1, 2}, .layers_count = 2};
    rtao_desc one_thread = with;
    one_thread.threads = 1;
    image *a = render(s, &cam, plain), *b = render(s, &cam, with), *c = render(s, &cam, one_thread);
    if (a && b && c) {
        size_t n = (size_t)a->width * a->height * sizeof(float);
        const char *t_ch[] = {"ao", "stderr", "mask", "depth"};
        for (int k = 0; k < 4; k++)
            CHECK(memcmp(image_channel(a, t_ch[k]), image_channel(b, t_ch[k]), n) == 0,
                  "T's %s is the same bytes with the screen-space truth asked for", t_ch[k]);
        int same = 1;
        for (int k = 0; k < b->channel_count; k++) {
            const float *other = image_channel(c, b->names[k]);
            same &= other && memcmp(b->channels[k], other, n) == 0;
        }
        CHECK(same, "1 and 2 threads give the same bytes in every channel of H");
    }
    image_destroy(a), image_destroy(b), image_destroy(c);
    scene_destroy(s);
}

int main(void)
{
    test_box_inside();
    test_wall_off_frame();
    test_floating_plate();
    test_floating_box();
    test_invariants();
    return check_finish();
}
