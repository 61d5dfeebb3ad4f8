/* The reference renderer against closed forms, invariants and its own error
 * bars. Tolerances come from the reported standard errors: with M
 * replicates the ratio error / stderr follows Student's t with M - 1 degrees
 * of freedom (the granularity floor only widens it), so the fraction of
 * pixels beyond k standard errors may not exceed P(|t| > k) by more than a
 * binomial allowance of 5 sigma; a pixel with stderr 0 claims to be exact
 * and must be. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "ref_check.h"
#include "rtao.h"
#include "rtao_sampling.h"
#include "closed_forms.h"
#include "masked_scene.h"
#include "scene_writer.h"



/* ---- closed forms ------------------------------------------------------ */

static double one(const double p[3], const double n[3], void *ctx)
{
    (void)p, (void)n, (void)ctx;
    return 1.0;
}

/* Between two parallel planes h apart: a direction at polar angle theta
 * reaches the other plane at h / cos(theta), within R when cos(theta) >
 * h / R. Cosine weighting: cos(theta) has density 2 cos, P(cos < c) = c^2,
 * AO = (h/R)^2. Uniform: cos(theta) is uniform, AO = h / R. */
typedef struct plates_ctx {
    double h, R;
    int uniform;
} plates_ctx;

static double plates_ao(const double p[3], const double n[3], void *vctx)
{
    (void)p, (void)n;
    plates_ctx *c = vctx;
    double q = c->h / c->R;
    return q >= 1 ? 1.0 : c->uniform ? q : q * q;
}

/* A sphere of radius r wholly above the tangent plane of p, its centre at
 * distance d and at angle alpha from the normal: the cosine-weighted solid
 * angle (Nusselt: the projected area on the unit disk) is (r/d)^2 cos(alpha),
 * so AO = 1 - (r/d)^2 cos(alpha); under the centre (alpha = 0, d = D) this is
 * 1 - (r/D)^2. Holds when R reaches every visible point of the sphere, i.e.
 * R >= sqrt(d^2 - r^2). */
typedef struct sphere_ctx {
    double c[3], r;
    int uniform;
} sphere_ctx;

static double sphere_ao(const double p[3], const double n[3], void *vctx)
{
    sphere_ctx *s = vctx;
    if (n[1] < 0.99 || fabs(p[1]) > 1e-4)
        return -1; /* only the floor */
    double v[3] = {s->c[0] - p[0], s->c[1] - p[1], s->c[2] - p[2]};
    double d = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    /* Uniform weighting: the cone of half-angle asin(r/d) subtends
     * 2 pi (1 - cos), so AO = cos = sqrt(1 - (r/d)^2). */
    if (s->uniform)
        return sqrt(1 - (s->r / d) * (s->r / d));
    return 1 - (s->r / d) * (s->r / d) * (v[1] / d);
}

static void test_unoccluded(void)
{
    scene_writer *w = scene_writer_create();
    add_quad(w, "floor", (double[]){0, 0, 0}, (double[]){0, 0, 500}, (double[]){500, 0, 0});
    scene *s = load(write("plane", w));
    if (!s)
        return;
    camera cam = look(s, 0, 2, 0, 0, 0, 0, -1, 48, 32, 60);
    rtao_desc d = {.radii = {0.5, 50}, .radius_count = 2, .spp = 256};
    image *img = render(s, &cam, d);
    for (int k = 0; img && k < 2; k++) {
        char an[64], sn[64];
        rtao_channel_names(&d, k, an, sn);
        result r = compare(img, s, &cam, an, sn, one, NULL);
        CHECK(r.exact_pixels == 48 * 32 && r.exact_bad == 0, "plane R=%g: AO 1 exactly (%d exact, %d bad)",
              d.radii[k], r.exact_pixels, r.exact_bad);
    }
    image_destroy(img);
    scene_destroy(s);
}

/* Calibration: every closed form, both weightings, fixed and adaptive
 * sample counts. Fixed counts are chosen to be small, where a floor or a
 * poor spread estimate would show. */
typedef enum form { FORM_WALL, FORM_PLATES, FORM_SPHERE } form;

static void test_calibration(form f, int uniform, int adaptive)
{
    scene_writer *w = scene_writer_create();
    camera cam;
    wall_ctx wc = {1.0, uniform};
    plates_ctx pc = {0.4, 1.0, uniform};
    sphere_ctx sc = {{0, 1.0, 0}, 0.5, uniform};
    expected_fn fn = NULL;
    void *ctx = NULL;
    double radius = 1.0;
    const char *name = f == FORM_WALL ? "wall" : f == FORM_PLATES ? "plates" : "sphere";
    if (f == FORM_WALL) {
        add_quad(w, "floor", (double[]){500, 0, 0}, (double[]){0, 0, 500}, (double[]){500, 0, 0});
        add_quad(w, "wall", (double[]){0, 500, 0}, (double[]){0, 500, 0}, (double[]){0, 0, 500});
        fn = wall_ao, ctx = &wc;
    } else if (f == FORM_PLATES) {
        add_quad(w, "lower", (double[]){0, 0, 0}, (double[]){0, 0, 500}, (double[]){500, 0, 0});
        add_quad(w, "upper", (double[]){0, 0.4, 0}, (double[]){500, 0, 0}, (double[]){0, 0, 500});
        fn = plates_ao, ctx = &pc;
    } else {
        add_quad(w, "floor", (double[]){0, 0, 0}, (double[]){0, 0, 200}, (double[]){200, 0, 0});
        scene_mesh m = {0};
        scene_mesh_sphere(&m, (double[]){0, 1.0, 0}, 0.5, 256, 128);
        scene_writer_node(w, "sphere", scene_writer_mesh(w, "sphere", &m, NULL), NULL, 1, 1);
        scene_mesh_free(&m);
        fn = sphere_ao, ctx = &sc, radius = 50.0;
    }
    scene *s = load(write(name, w));
    if (!s)
        return;
    if (f == FORM_WALL)
        cam = look(s, 0.6, 2, 0, 0.6, 0, 0, -1, 96, 64, 30);
    else if (f == FORM_PLATES)
        cam = look(s, 0, 0.3, 0, 0, 0, 0, -1, 64, 48, 60);
    else
        cam = look(s, 0, 3.5, 2.5, 0, 0, 0, 0, 96, 64, 50);
    rtao_desc d = {.radii = {radius}, .radius_count = 1, .spp = 256,
                   .estimator = uniform ? RTAO_UNIFORM : RTAO_COSINE, .seed = 3 + (unsigned)f};
    if (adaptive)
        d.target_stderr = 0.01, d.max_spp = 4096;
    image *img = render(s, &cam, d);
    char what[96];
    snprintf(what, sizeof what, "%s, %s, %s", name, uniform ? "uniform" : "cosine",
             adaptive ? "adaptive 0.01" : "256 spp");
    if (img)
        check_result(what, compare(img, s, &cam, "ao", "stderr", fn, ctx), 3000);
    if (img && adaptive) {
        /* The pilot decides the count: what ends above the target is said. */
        const float *se = image_channel(img, "stderr");
        int over = 0;
        for (int i = 0; i < img->width * img->height; i++)
            over += se[i] > 0.01f;
        const char *c = image_get_meta(img, "ssaoval.capped_pixels"),
                   *o = image_get_meta(img, "ssaoval.over_target_pixels");
        CHECK(c && o && atoi(c) + atoi(o) == over, "%s: %d pixels above target, header %s + %s",
              what, over, c ? c : "-", o ? o : "-");
    }
    image_destroy(img);
    scene_destroy(s);
}

/* ---- closed forms under node transforms -------------------------------- */

/* The same closed forms with the geometry placed by a node that rotates
 * about three axes, scales non-uniformly and translates: the file holds
 * local positions and NORMAL attributes, the loader must apply the node's
 * matrix to positions and its inverse transpose to normals. The closed
 * forms are evaluated in the node's rotated frame, where the geometry is
 * axis-aligned and its distances are the scaled ones. */
typedef struct placed_ctx {
    double R[3][3], T[3]; /* world = T + R * frame */
    expected_fn inner;
    void *inner_ctx;
} placed_ctx;

static void placed_rotation(double ax, double ay, double az, double R[3][3])
{
    double cx = cos(ax), sx = sin(ax), cy = cos(ay), sy = sin(ay), cz = cos(az), sz = sin(az);
    double Rx[3][3] = {{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}};
    double Ry[3][3] = {{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}};
    double Rz[3][3] = {{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}};
    double t[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            t[r][c] = 0;
            for (int k = 0; k < 3; k++)
                t[r][c] += Ry[r][k] * Rx[k][c];
        }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            R[r][c] = 0;
            for (int k = 0; k < 3; k++)
                R[r][c] += Rz[r][k] * t[k][c];
        }
}

static void placed_to_world(const placed_ctx *pc, const double f[3], int point, double w[3])
{
    for (int r = 0; r < 3; r++)
        w[r] = (point ? pc->T[r] : 0) + pc->R[r][0] * f[0] + pc->R[r][1] * f[1] + pc->R[r][2] * f[2];
}

static double placed_ao(const double p[3], const double n[3], void *vctx)
{
    placed_ctx *pc = vctx;
    double q[3], m[3];
    for (int c = 0; c < 3; c++) {
        q[c] = m[c] = 0;
        for (int r = 0; r < 3; r++) {
            q[c] += pc->R[r][c] * (p[r] - pc->T[r]);
            m[c] += pc->R[r][c] * n[r];
        }
    }
    return pc->inner(q, m, pc->inner_ctx);
}

/* The node matrix (column-major) T * R * diag(S). */
static void placed_matrix(const placed_ctx *pc, const double S[3], double m[16])
{
    memset(m, 0, 16 * sizeof *m);
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++)
            m[c * 4 + r] = pc->R[r][c] * S[c];
        m[12 + r] = pc->T[r];
    }
    m[15] = 1;
}

static void add_placed_quad(scene_writer *w, const char *name, const placed_ctx *pc,
                            const double S[3], const double c[3], const double u[3],
                            const double v[3])
{
    scene_mesh q = {0};
    scene_mesh_quad(&q, c, u, v);
    double m[16];
    placed_matrix(pc, S, m);
    scene_writer_node_matrix(w, name, scene_writer_mesh(w, name, &q, NULL), m);
    scene_mesh_free(&q);
}

static void test_placed(int plates)
{
    placed_ctx pc = {.T = {3.0, -1.5, 2.0}};
    placed_rotation(0.7, -0.4, 1.1, pc.R);
    /* Non-uniform: the distances that matter scale by S[0] (to the wall) and
     * S[1] (between the plates). */
    const double S[3] = {1.3, 0.6, 0.9};
    scene_writer *w = scene_writer_create();
    wall_ctx wc = {1.0, 0};
    plates_ctx ptc = {0.5 * S[1], 1.0, 0};
    double eye_f[3], at_f[3], up_f[3] = {0, 0, -1};
    if (!plates) {
        /* Floor y = 0 for x > 0 and wall x = 0, in the local frame. */
        add_placed_quad(w, "floor", &pc, S, (double[]){400, 0, 0}, (double[]){0, 0, 400},
                        (double[]){400, 0, 0});
        add_placed_quad(w, "wall", &pc, S, (double[]){0, 400, 0}, (double[]){0, 400, 0},
                        (double[]){0, 0, 400});
        pc.inner = wall_ao, pc.inner_ctx = &wc;
        memcpy(eye_f, (double[]){0.6, 2, 0}, sizeof eye_f);
        memcpy(at_f, (double[]){0.6, 0, 0}, sizeof at_f);
    } else {
        add_placed_quad(w, "lower", &pc, S, (double[]){0, 0, 0}, (double[]){0, 0, 400},
                        (double[]){400, 0, 0});
        add_placed_quad(w, "upper", &pc, S, (double[]){0, 0.5, 0}, (double[]){400, 0, 0},
                        (double[]){0, 0, 400});
        pc.inner = plates_ao, pc.inner_ctx = &ptc;
        memcpy(eye_f, (double[]){0, 0.2, 0}, sizeof eye_f);
        memcpy(at_f, (double[]){0, 0, 0}, sizeof at_f);
    }
    ao_error err = {0};
    scene *s = scene_load(write(plates ? "placed_plates" : "placed_corner", w),
                          &(scene_load_desc){.normals = 1}, &err);
    CHECK(s != NULL, "load: %s", err.msg);
    if (!s)
        return;
    double eye[3], at[3], up[3];
    placed_to_world(&pc, eye_f, 1, eye);
    placed_to_world(&pc, at_f, 1, at);
    placed_to_world(&pc, up_f, 0, up);
    scene_camera_desc cd = {.has_look = 1, .look_from = {eye[0], eye[1], eye[2]},
                            .look_at = {at[0], at[1], at[2]}, .has_up = 1,
                            .up = {up[0], up[1], up[2]}, .yfov_deg = plates ? 60 : 30,
                            .width = 96, .height = 64, .znear = 0.01};
    camera cam;
    CHECK(scene_make_camera(s, &cd, &cam, NULL, &err) == 0, "camera: %s", err.msg);
    for (int shading = 0; shading < 2; shading++) {
        rtao_desc d = {.radii = {1.0}, .radius_count = 1, .spp = 512, .seed = 21,
                       .normal = shading ? RTAO_NORMAL_SHADING : RTAO_NORMAL_FACE};
        image *img = render(s, &cam, d);
        char what[96];
        snprintf(what, sizeof what, "%s, rotated+scaled node, %s normals",
                 plates ? "plates" : "corner", shading ? "shading" : "face");
        if (img)
            check_result(what, compare(img, s, &cam, "ao", "stderr", placed_ao, &pc), 3000);
        image_destroy(img);
    }
    scene_destroy(s);
}

/* ---- invariants -------------------------------------------------------- */

static const char *bundled(const char *name)
{
    static char path[4][512];
    static int slot;
    char *p = path[slot++ % 4];
    snprintf(p, 512, "%s/%s.gltf", SSAOVAL_SCENES_DIR, name);
    return p;
}

static image *render_bundled(const char *name, rtao_desc d, scene **out_scene, camera *cam)
{
    scene *s = load(bundled(name));
    if (!s)
        return NULL;
    ao_error err = {0};
    CHECK(scene_make_camera(s, &(scene_camera_desc){.width = 160, .height = 90}, cam, NULL, &err) == 0,
          "%s", err.msg);
    image *img = render(s, cam, d);
    if (out_scene)
        *out_scene = s;
    else
        scene_destroy(s);
    return img;
}

static void test_scale_translation(void)
{
    camera c0, c1;
    rtao_desc d = {.radii = {0.5}, .radius_count = 1, .spp = 256, .seed = 11};
    image *base = render_bundled("room", d, NULL, &c0);
    image *far = render_bundled("room_far", d, NULL, &c1);
    size_t n = 160 * 90;
    if (base && far)
        CHECK(memcmp(image_channel(base, "ao"), image_channel(far, "ao"), n * 4) == 0,
              "room 1e6 from the origin: identical AO (scene-relative coordinates)");
    image_destroy(far);
    static const struct { const char *name; double scale; } scaled[] = {{"room_1e-3", 1e-3},
                                                                        {"room_1e3", 1e3}};
    for (int k = 0; k < 2; k++) {
        rtao_desc ds = d;
        ds.radii[0] = 0.5 * scaled[k].scale;
        image *img = render_bundled(scaled[k].name, ds, NULL, &c1);
        if (!img || !base)
            continue;
        const float *a = image_channel(base, "ao"), *b = image_channel(img, "ao");
        const float *sa = image_channel(base, "stderr"), *sb = image_channel(img, "stderr");
        const float *ma = image_channel(base, "mask"), *mb = image_channel(img, "mask");
        int beyond = 0, count = 0, mask_diff = 0;
        double sum = 0;
        for (size_t i = 0; i < n; i++) {
            mask_diff += ma[i] != mb[i];
            if (ma[i] == 0 || mb[i] == 0)
                continue;
            double e = fabs((double)a[i] - b[i]), bound = 4 * sqrt((double)sa[i] * sa[i] + (double)sb[i] * sb[i]);
            beyond += e > bound + 1e-6;
            sum += e;
            count++;
        }
        /* Same seeds, same directions: only rounding differs; a pixel may
         * still flip at a crease, which the t tail allows. */
        const char *reps = image_get_meta(base, "ssaoval.replicates");
        double allow = allowance(count, rtao_t_tail(4, (reps ? atoi(reps) : 2) - 1));
        CHECK(beyond <= allow, "%s: %d of %d pixels differ beyond 4 stderr", scaled[k].name, beyond, count);
        CHECK(mask_diff <= 2, "%s: %d mask pixels differ", scaled[k].name, mask_diff);
        printf("  %-34s mean |diff| %.2e over %d px, %d beyond 4se\n", scaled[k].name, sum / count, count,
               beyond);
        image_destroy(img);
    }
    image_destroy(base);
}

static void test_monotone_radius(void)
{
    camera cam;
    rtao_desc d = {.radii = {0.25, 0.5, 1.0, 2.0}, .radius_count = 4, .spp = 128, .seed = 2};
    image *img = render_bundled("room", d, NULL, &cam);
    if (!img)
        return;
    int bad = 0;
    for (int k = 0; k + 1 < 4; k++) {
        char a0[64], s0[64], a1[64], s1[64];
        rtao_channel_names(&d, k, a0, s0);
        rtao_channel_names(&d, k + 1, a1, s1);
        const float *a = image_channel(img, a0), *b = image_channel(img, a1);
        for (int i = 0; i < 160 * 90; i++)
            bad += b[i] > a[i];
    }
    CHECK(bad == 0, "a larger radius gave a larger AO at %d pixels", bad);
    image_destroy(img);
}

static void test_added_occluder(void)
{
    /* The room with and without an extra block: same rays, so no pixel that
     * shows the same surface may get brighter. */
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_box(&m, (double[]){-2.5, 0, -2.5}, (double[]){2.5, 3, 2.5}, 1);
    scene_writer_node(w, "room", scene_writer_mesh(w, "room", &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
    scene_writer_camera(w, "main", (double[]){0, 1.6, 2.3}, (double[]){0, 0.8, -1}, 65, 0.02, 12);
    const char *p0 = write("room_empty", w);
    w = scene_writer_create();
    scene_mesh_box(&m, (double[]){-2.5, 0, -2.5}, (double[]){2.5, 3, 2.5}, 1);
    scene_writer_node(w, "room", scene_writer_mesh(w, "room", &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
    scene_mesh_box(&m, (double[]){-0.5, 0, -1.5}, (double[]){0.5, 0.6, -0.5}, 0);
    scene_writer_node(w, "block", scene_writer_mesh(w, "block", &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
    scene_writer_camera(w, "main", (double[]){0, 1.6, 2.3}, (double[]){0, 0.8, -1}, 65, 0.02, 12);
    const char *p1 = write("room_block", w);
    scene *s0 = load(p0), *s1 = load(p1);
    if (!s0 || !s1)
        return;
    /* Both scenes have the same bounds, hence the same origin. */
    camera cam;
    scene_make_camera(s0, &(scene_camera_desc){.width = 160, .height = 90}, &cam, NULL, NULL);
    rtao_desc d = {.radii = {1.0}, .radius_count = 1, .spp = 128, .seed = 4};
    image *a = render(s0, &cam, d), *b = render(s1, &cam, d);
    int bad = 0, same = 0, darker = 0;
    for (int i = 0; a && b && i < 160 * 90; i++) {
        const float *da = image_channel(a, "depth"), *db = image_channel(b, "depth");
        if (da[i] != db[i])
            continue;
        same++;
        bad += image_channel(b, "ao")[i] > image_channel(a, "ao")[i];
        darker += image_channel(b, "ao")[i] < image_channel(a, "ao")[i];
    }
    CHECK(same > 10000 && bad == 0, "adding an occluder brightened %d of %d pixels", bad, same);
    CHECK(darker > 100, "the occluder darkened only %d pixels", darker);
    image_destroy(a);
    image_destroy(b);
    scene_destroy(s0);
    scene_destroy(s1);
}

static void test_threads(void)
{
    scene *s = load(bundled("trees"));
    if (!s)
        return;
    camera cam;
    scene_make_camera(s, &(scene_camera_desc){.width = 120, .height = 68}, &cam, NULL, NULL);
    rtao_desc d = {.radii = {0.3, 0.6}, .radius_count = 2, .spp = 64, .seed = 77, .threads = 1};
    image *a = render(s, &cam, d);
    d.threads = 2;
    image *b = render(s, &cam, d);
    d.target_stderr = 0.01;
    d.max_spp = 1024;
    d.threads = 1;
    image *c = render(s, &cam, d);
    d.threads = 2;
    image *e = render(s, &cam, d);
    int same = a && b && c && e && a->channel_count == b->channel_count;
    for (int k = 0; same && k < a->channel_count; k++) {
        same &= memcmp(a->channels[k], image_channel(b, a->names[k]), 120 * 68 * 4) == 0;
        same &= memcmp(c->channels[k], image_channel(e, c->names[k]), 120 * 68 * 4) == 0;
    }
    CHECK(same, "1 and 2 threads give identical channels (fixed and adaptive)");
    if (c) {
        const char *capped = image_get_meta(c, "ssaoval.capped_pixels");
        const char *over_h = image_get_meta(c, "ssaoval.over_target_pixels");
        const float *s3 = image_channel(c, "stderr_r0.3"), *s6 = image_channel(c, "stderr_r0.6");
        int over = 0;
        for (int i = 0; i < 120 * 68; i++)
            over += s3[i] > 0.01f || s6[i] > 0.01f;
        CHECK(capped && over_h && atoi(capped) + atoi(over_h) == over,
              "adaptive: %d pixels above target, header says %s + %s", over,
              capped ? capped : "nothing", over_h ? over_h : "nothing");
    }
    image_destroy(a);
    image_destroy(b);
    image_destroy(c);
    image_destroy(e);
    scene_destroy(s);
}

static void test_offset_scales(void)
{
    float p[3] = {1.5f, -2.0f, 3.0f}, n[3] = {0, 1, 0}, o1[3], o2[3];
    rtao_offset(p, n, 3.0f, o1);
    float q[3] = {1.5e3f, -2.0e3f, 3.0e3f};
    rtao_offset(q, n, 3.0e3f, o2);
    double r1 = (o1[1] - p[1]) * 1e3, r2 = o2[1] - q[1];
    CHECK(r1 > 0 && fabs(r1 - r2) / r1 < 0.02, "offset scales with the scene: %g vs %g", r1, r2);
}

/* The sampler: the vectorised block gives exactly the scalar points, every
 * scramble keeps Sobol's (0,2)-net property (each 2^-a x 2^-(m-a) box of
 * the unit square holds one of the first 2^m points), and the trig-free
 * concentric map agrees with the one written with sinf/cosf. */
static void test_sampler(void)
{
    int mismatched = 0, strata_bad = 0;
    for (uint32_t seed = 0; seed < 8; seed++) {
        const int m = 8, n = 1 << m;
        float u[256], v[256];
        for (uint32_t first = 0; first < (uint32_t)n; first += RTAO_BLOCK) {
            float w[3][RTAO_BLOCK];
            rtao_sample_block(RTAO_SOBOL_OWEN, RTAO_COSINE, first, RTAO_BLOCK, seed, w);
            for (uint32_t l = 0; l < RTAO_BLOCK; l++) {
                float d[3];
                rtao_sobol2(first + l, seed, &u[first + l], &v[first + l]);
                rtao_cosine_hemisphere(u[first + l], v[first + l], d);
                mismatched += d[0] != w[0][l] || d[1] != w[1][l] || d[2] != w[2][l];
            }
        }
        /* The slow path (first not aligned to the block) gives the same. */
        float w[3][RTAO_BLOCK];
        rtao_sample_block(RTAO_SOBOL_OWEN, RTAO_COSINE, 3, 5, seed, w);
        for (uint32_t l = 0; l < 5; l++) {
            float d[3];
            rtao_cosine_hemisphere(u[3 + l], v[3 + l], d);
            mismatched += d[0] != w[0][l] || d[1] != w[1][l] || d[2] != w[2][l];
        }
        for (int a = 0; a <= m; a++) {
            int cells[256] = {0};
            for (int i = 0; i < n; i++)
                cells[(int)(u[i] * (1 << a)) * (1 << (m - a)) + (int)(v[i] * (1 << (m - a)))]++;
            for (int c = 0; c < n; c++)
                strata_bad += cells[c] != 1;
        }
    }
    CHECK(mismatched == 0, "sample block equals the scalar sampler (%d differ)", mismatched);
    CHECK(strata_bad == 0, "Owen-scrambled Sobol' keeps the (0,2)-net property (%d bad cells)",
          strata_bad);
    double worst = 0, worst_len = 0;
    for (int i = 0; i < 4096; i++) {
        float uu = (i % 64 + 0.37f) / 64.0f, vv = (i / 64 + 0.61f) / 64.0f, d[3];
        rtao_cosine_hemisphere(uu, vv, d);
        double a = 2.0 * uu - 1, b = 2.0 * vv - 1, r, phi;
        if (fabs(a) > fabs(b))
            r = a, phi = M_PI_4 * b / a;
        else
            r = b, phi = M_PI_2 - M_PI_4 * a / b;
        worst = fmax(worst, fmax(fabs(d[0] - r * cos(phi)), fabs(d[1] - r * sin(phi))));
        worst_len = fmax(worst_len, fabs(sqrt((double)d[0] * d[0] + (double)d[1] * d[1] +
                                              (double)d[2] * d[2]) - 1.0));
    }
    CHECK(worst < 1e-6, "concentric map matches sin/cos within 1e-6 (worst %.3g)", worst);
    CHECK(worst_len < 1e-6, "directions have unit length within 1e-6 (worst %.3g)", worst_len);
}

/* The t tail against values in closed form: t_1 is Cauchy (P(|t| > 1) =
 * 1/2), t_2 has P(|t| > x) = 1 - x / sqrt(2 + x^2). */
static void test_t_tail(void)
{
    CHECK(fabs(rtao_t_tail(1, 1) - 0.5) < 1e-6, "P(|t_1| > 1) = %.7f", rtao_t_tail(1, 1));
    for (double x = 0.5; x < 5; x += 1.5)
        CHECK(fabs(rtao_t_tail(x, 2) - (1 - x / sqrt(2 + x * x))) < 1e-6, "P(|t_2| > %g) = %.7f", x,
              rtao_t_tail(x, 2));
    CHECK(fabs(rtao_t_tail(2, 1000) - 0.0455) < 5e-4, "t_1000 is nearly normal: %.4f",
          rtao_t_tail(2, 1000));
}

/* ---- alpha masks ---------------------------------------------------------- */

/* The cosine-weighted view factor, from a point on the floor, of the part
 * of the plate's plane over [0, a] x [0, b] relative to the point, at height
 * h (the classic differential-area-to-parallel-rectangle form factor; odd in
 * a and in b, so any rectangle is four corner terms). */
static double corner_factor(double a, double b, double h)
{
    double A = a / h, B = b / h, sa = sqrt(1 + A * A), sb = sqrt(1 + B * B);
    return (A / sa * atan(B / sa) + B / sb * atan(A / sb)) / (2 * M_PI);
}

/* AO on the floor under the checker plate, every cell within the radius:
 * 1 minus the view factors of the opaque cells. The plate's own top sees
 * nothing: 1. */
static double masked_plate_ao(const double p[3], const double n[3], void *ctx)
{
    (void)n;
    int invert = *(const int *)ctx;
    if (p[1] > 0.5 * MASKED_HEIGHT)
        return 1.0;
    double occ = 0;
    for (int j = 0; j < MASKED_CELLS; j++)
        for (int i = 0; i < MASKED_CELLS; i++) {
            if (!masked_cell_opaque(i, j, invert))
                continue;
            double x0 = -MASKED_HALF + i - p[0], x1 = x0 + 1, z0 = -MASKED_HALF + j - p[2],
                   z1 = z0 + 1, h = MASKED_HEIGHT;
            occ += corner_factor(x1, z1, h) - corner_factor(x0, z1, h) -
                   corner_factor(x1, z0, h) + corner_factor(x0, z0, h);
        }
    return 1.0 - occ;
}

/* A checkerboard-masked plate over a floor: the reference ignores the
 * masked half of the plate (camera rays see the floor through it, AO rays
 * pass it) and its AO is the closed form of the opaque cells alone. The
 * same file with alphaMode OPAQUE shows the whole plate; BLEND is MASK at
 * 0.5, so the same image. */
static void test_alpha_mask(void)
{
    int invert = 0;
    scene *s = load(masked_scene_write("masked_plate", "MASK", invert));
    scene *opaque = load(masked_scene_write("opaque_plate", "OPAQUE", invert));
    scene *blend = load(masked_scene_write("blend_plate", "BLEND", invert));
    if (!s || !opaque || !blend)
        goto out;
    CHECK(s->mask_count == 1 && s->masked_triangles == 2 && opaque->mask_count == 0,
          "masks: %u (%u triangles), opaque file %u", s->mask_count, s->masked_triangles,
          opaque->mask_count);
    camera cam = look(s, 0.37, 6, 0.23, 0.37, 0, 0.23, -1, 96, 96, 70);
    rtao_desc d = {.radii = {50}, .radius_count = 1, .spp = 256, .seed = 5};
    image *img = render(s, &cam, d), *op = render(opaque, &cam, d), *bl = render(blend, &cam, d);
    if (img)
        check_result("checker-masked plate over a floor, cosine",
                     compare(img, s, &cam, "ao", "stderr", masked_plate_ao, &invert), 3000);
    if (img && op && bl) {
        int inside = 0, inside_op = 0;
        int wrong = masked_scene_wrong(img, s, &cam, invert, 0, &inside);
        int opaque_wrong = masked_scene_wrong(op, opaque, &cam, invert, 1, &inside_op);
        CHECK(inside > 4000 && wrong == 0, "mask: %d of %d plate pixels see the wrong surface",
              wrong, inside);
        CHECK(inside_op == inside && opaque_wrong == 0,
              "alphaMode OPAQUE: %d of %d plate pixels see through", opaque_wrong, inside_op);
        const float *dm = image_channel(img, "depth");
        size_t n = (size_t)96 * 96;
        CHECK(memcmp(image_channel(img, "ao"), image_channel(bl, "ao"), n * 4) == 0 &&
                  memcmp(dm, image_channel(bl, "depth"), n * 4) == 0,
              "alphaMode BLEND is MASK at 0.5: the same image");
    }
    image_destroy(img);
    image_destroy(op);
    image_destroy(bl);
out:
    scene_destroy(s);
    scene_destroy(opaque);
    scene_destroy(blend);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_t_tail();
    test_unoccluded();
    for (int f = FORM_WALL; f <= FORM_SPHERE; f++)
        for (int uniform = 0; uniform < 2; uniform++)
            for (int adaptive = 0; adaptive < 2; adaptive++)
                test_calibration((form)f, uniform, adaptive);
    test_placed(0);
    test_placed(1);
    test_alpha_mask();
    test_scale_translation();
    test_monotone_radius();
    test_added_occluder();
    test_threads();
    test_offset_scales();
    test_sampler();
    return check_finish();
}
