/* The SSAO renderer: kernel and noise, an unoccluded plane, a room's
 * corners, depth against the reference on every bundled scene, culling,
 * determinism, and bad .pipe files. Runs headless (OSMesa, no display). */
#include <math.h>
#include <string.h>

#include "check.h"
#include "fsutil.h"
#include "closed_forms.h"
#include "masked_scene.h"
#include "rtao.h"
#include "scene_writer.h"
#include "ssao.h"
#include "ssao_pipe.h"

static scene *load(const char *path, int normals)
{
    ao_error err = {0};
    scene *s = scene_load(path, &(scene_load_desc){.normals = normals, .materials = normals}, &err);
    CHECK(s != NULL, "load %s: %s", path, err.msg);
    return s;
}

/* The bundled scenes every renderer test walks (the stiff ones included). */
static const char *const BUNDLED[] = {"corner", "sphere_plane", "plates", "room", "room_1e-3",
                                      "room_1e3", "room_far", "trees", "open_plane",
                                      "thin_walls", "degenerate"};
#define NBUNDLED (sizeof BUNDLED / sizeof *BUNDLED)

/* A bundled scene by name, with its own camera at w x h. */
static scene *load_bundled(const char *name, int normals, int w, int h, camera *cam)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.gltf", SSAOVAL_SCENES_DIR, name);
    scene *s = load(path, normals);
    if (s)
        scene_make_camera(s, &(scene_camera_desc){.width = w, .height = h}, cam, NULL, NULL);
    return s;
}

/* Writes a scene of one mesh (freed here) and one camera, and loads it. */
static scene *one_mesh_scene(const char *name, scene_mesh *m, const double eye[3],
                             const double at[3], double fov, double znear, double zfar)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.gltf", check_tmpdir(), name);
    scene_writer *w = scene_writer_create();
    scene_writer_node(w, name, scene_writer_mesh(w, name, m, NULL), NULL, 1, 1);
    scene_mesh_free(m);
    scene_writer_camera(w, "main", eye, at, fov, znear, zfar);
    scene_writer_write(w, path, 1, NULL);
    scene_writer_destroy(w);
    return load(path, 0);
}

static image *render(const scene *s, const camera *cam, ssao_desc d)
{
    ao_error err = {0};
    ssao_renderer *r = ssao_renderer_create(s, cam, &d, &err);
    image *img = r ? ssao_renderer_render(r, &err) : NULL;
    CHECK(img != NULL, "render: %s", err.msg);
    ssao_renderer_destroy(r);
    return img;
}

static void test_kernel_noise(void)
{
    for (int n = 1; n <= 4096; n *= 8) {
        float *k = malloc((size_t)n * 16);
        ssao_make_kernel(n, 42, k);
        int bad = 0;
        double inner = 0, outer = 0;
        for (int i = 0; i < n; i++) {
            float len = sqrtf(k[i * 4] * k[i * 4] + k[i * 4 + 1] * k[i * 4 + 1] + k[i * 4 + 2] * k[i * 4 + 2]);
            float t = (float)i / n, scale = 0.1f + 0.9f * t * t;
            bad += !(k[i * 4 + 2] >= 0) || len > scale * (1 + 1e-6f) || len > 1;
            if (i < n / 4)
                inner += len;
            else if (i >= 3 * n / 4)
                outer += len;
        }
        CHECK(bad == 0, "kernel %d: %d samples outside the hemisphere or the centre bias", n, bad);
        if (n >= 64)
            CHECK(outer > 4 * inner, "kernel %d: denser towards the centre (%g vs %g)", n, inner, outer);
        free(k);
    }
    float noise[16 * 2];
    ssao_make_noise(4, 1, noise);
    int bad = 0;
    for (int i = 0; i < 16; i++)
        bad += fabsf(noise[i * 2] * noise[i * 2] + noise[i * 2 + 1] * noise[i * 2 + 1] - 1) > 1e-6f;
    CHECK(bad == 0, "noise vectors have unit length in the tangent plane");
}

static void test_plane(void)
{
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){10, 0, 0}, (double[]){0, 10, 0});
    scene *s = one_mesh_scene("plane", &m, (double[]){0, 0, 3}, (double[]){0, 0, 0}, 60, 0.1, 20);
    if (!s)
        return;
    camera cam;
    scene_make_camera(s, &(scene_camera_desc){.width = 160, .height = 90}, &cam, NULL, NULL);
    for (int method = 0; method < SSAO_METHOD_COUNT; method++) {
        image *img = render(s, &cam, (ssao_desc){.method = (ssao_method)method});
        if (!img)
            continue;
        /* Facing the camera, every kernel sample lies in front of the plane:
         * no sample is occluded, except through depth error, which the bias
         * (0.025) exceeds by orders of magnitude (float depth: ~1e-6 here).
         * HBAO's samples lie in the tangent plane, below its angle bias
         * (sin 0.1); GTAO's horizons are the tangent plane, whose arc is its
         * own normaliser (ssao/shaders/gtao.frag): exactly 1 for each. */
        const float *ao = image_channel(img, "ao"), *raw = image_channel(img, "ao_raw");
        int bad = 0;
        for (int i = 0; i < 160 * 90; i++)
            bad += raw[i] != 1.0f || ao[i] != 1.0f;
        CHECK(bad == 0, "%s: unoccluded plane: %d pixels below 1",
              ssao_method_name((ssao_method)method), bad);
        image_destroy(img);
    }
    scene_destroy(s);
}

/* The depth pre-pass cuts alpha-masked triangles where the reference does:
 * looking down on the checker-masked plate, the floor shows through the cut
 * cells and only there; the same file with alphaMode OPAQUE shows the plate
 * everywhere. The Phong composite's pass cuts them too. */
static void test_alpha_mask(void)
{
    for (int opaque = 0; opaque < 2; opaque++) {
        scene *s = load(masked_scene_write(opaque ? "ssao_opaque_plate" : "ssao_masked_plate",
                                           opaque ? "OPAQUE" : "MASK", 0), 1);
        if (!s)
            continue;
        camera cam;
        scene_camera_desc cd = {.has_look = 3, .look_from = {0.37, 6, 0.23},
                                .look_at = {0.37, 0, 0.23}, .has_up = 1, .up = {0, 0, -1},
                                .yfov_deg = 70, .width = 96, .height = 96};
        ao_error err = {0};
        CHECK(scene_make_camera(s, &cd, &cam, NULL, &err) == 0, "camera: %s", err.msg);
        image *img = render(s, &cam, (ssao_desc){.radius = 2.0, .want_phong = 1});
        if (img) {
            int inside = 0, wrong = masked_scene_wrong(img, s, &cam, 0, opaque, &inside);
            CHECK(inside > 4000 && wrong == 0, "SSAO depth, %s: %d of %d plate pixels see the "
                  "wrong surface", opaque ? "opaque" : "masked", wrong, inside);
            /* The Phong pass cuts them as well: without AO, the dark floor
             * (0.2) and the light plate (0.8) are told apart by colour,
             * and each pixel's colour must be its depth's surface. */
            const float *r = image_channel(img, "phong_noao.R"), *depth = image_channel(img, "depth");
            int np = 0, nf = 0, mixed = 0;
            for (int i = 0; r && i < 96 * 96; i++) {
                int plate = depth[i] < 5.5f;
                np += plate, nf += !plate;
                mixed += plate != (r[i] > 0.3f);
            }
            CHECK(r && mixed == 0 && np > 1000 && (opaque ? nf < 200 : nf > 1000),
                  "Phong, %s: %d of %d plate and %d floor pixels in the other's colour",
                  opaque ? "opaque" : "masked", mixed, np, nf);
        }
        image_destroy(img);
        scene_destroy(s);
    }
}

static void test_room_corners(void)
{
    scene_mesh m = {0};
    scene_mesh_box(&m, (double[]){-2.5, 0, -2.5}, (double[]){2.5, 3, 2.5}, 1);
    scene *s = one_mesh_scene("box", &m, (double[]){0, 1.5, 2.4}, (double[]){0, 1.5, -2.5}, 75, 0.05, 20);
    if (!s)
        return;
    camera cam;
    scene_make_camera(s, &(scene_camera_desc){.width = 320, .height = 180}, &cam, NULL, NULL);
    for (int method = 0; method < SSAO_METHOD_COUNT; method++) {
        ssao_desc d = {.radius = 0.5, .method = (ssao_method)method};
        if (method == SSAO_METHOD_SSAO)
            ssao_desc_set(&d, "kernel", 64);
        image *img = render(s, &cam, d);
        if (!img)
            continue;
        const float *ao = image_channel(img, "ao");
        /* Points on the back wall, 0.1 from its corners, and its middle. */
        double probe[3][3] = {{-2.4, 0.1, -2.5}, {2.4, 2.9, -2.5}, {0, 1.5, -2.5}};
        float v[3];
        for (int k = 0; k < 3; k++) {
            double p[3] = {probe[k][0] - s->origin[0], probe[k][1] - s->origin[1], probe[k][2] - s->origin[2]};
            double px, py;
            camera_project(&cam, p, &px, &py, NULL);
            v[k] = ao[(size_t)py * 320 + (size_t)px];
        }
        const char *name = ssao_method_name((ssao_method)method);
        CHECK(v[0] < v[2] - 0.05 && v[1] < v[2] - 0.05, "%s: corners %g %g vs middle %g", name,
              v[0], v[1], v[2]);
        CHECK(v[2] > 0.95, "%s: middle of the wall %g is not unoccluded", name, v[2]);
        image_destroy(img);
    }
    scene_destroy(s);
}

/* Every estimator on every bundled scene, the stiff ones included (1e-3 and
 * 1e3 scales, far from the origin, thin walls, degenerate triangles, a
 * grazing plane): finite visibility in [0, 1] at every pixel. */
static void test_methods_finite(void)
{
    for (size_t k = 0; k < NBUNDLED; k++) {
        camera cam;
        scene *s = load_bundled(BUNDLED[k], 0, 96, 54, &cam);
        if (!s)
            continue;
        for (int method = SSAO_METHOD_HBAO; method < SSAO_METHOD_COUNT; method++) {
            for (int fmt = 0; fmt < 2; fmt++) {
                ssao_desc d = {.method = (ssao_method)method, .radius = s->defaults.ao_radius,
                               .depth_format = fmt ? SSAO_DEPTH_U24 : SSAO_DEPTH_F32};
                image *img = render(s, &cam, d);
                if (!img)
                    continue;
                int bad = 0;
                for (int c = 0; c < 2; c++) {
                    const float *a = image_channel(img, c ? "ao_raw" : "ao");
                    for (int i = 0; i < 96 * 54; i++)
                        bad += !(a[i] >= 0.0f && a[i] <= 1.0f);
                }
                CHECK(bad == 0, "%s on %s (%s depth): %d values NaN or outside [0, 1]",
                      ssao_method_name((ssao_method)method), BUNDLED[k], fmt ? "u24" : "f32", bad);
                image_destroy(img);
            }
        }
        scene_destroy(s);
    }
}

/* The method error on the closed-form corner (a floor meeting a wall: AO
 * at distance x from the wall, cosine-weighted, is 1 - (acos c - c
 * sqrt(1 - c^2)) / pi with c = x / R): each estimator at its converged
 * setting (SSAO kernel 512; HBAO 32 directions x 32 steps; GTAO 16 slices x
 * 32 steps; no noise, no blur) against it, away from the crease and the
 * silhouettes. GTAO targets this very quantity; its gap is reported (and
 * in ssao/README.md), and bounded by what was measured there plus 0.005, so
 * that a change to the shader that widens it fails here. */
static void test_method_error_corner(void)
{
    camera cam;
    scene *s = load_bundled("corner", 0, 160, 90, &cam);
    if (!s)
        return;
    const double R = s->defaults.ao_radius;
    wall_ctx wc = {R, 0};
    /* The converged settings, and GTAO without its falloff (a hard cut at
     * the radius, as the reference): the gap the falloff makes, apart. The
     * bounds are the measured mean gaps (ssao/README.md, "Method error on the
     * corner") plus 0.005. */
    static const struct { ssao_method m; double falloff; double gap; } runs[] = {
        {SSAO_METHOD_SSAO, 0, 0.0195}, {SSAO_METHOD_HBAO, 0, 0.0144}, {SSAO_METHOD_GTAO, 0, 0.0186},
        {SSAO_METHOD_GTAO, 0.01, 0.0017}, {SSAO_METHOD_ALCHEMY, 0, 0.0117}};
    /* Every method of the table has its case here: a new method's corner
     * gap is learnt by adding it (ssao/README.md, "Adding a method"). */
    for (int m = 0; m < SSAO_METHOD_COUNT; m++) {
        int found = 0;
        for (size_t k = 0; k < sizeof runs / sizeof *runs; k++)
            found |= runs[k].m == (ssao_method)m;
        CHECK(found, "method %s has no case in test_method_error_corner's runs[]",
              ssao_method_name((ssao_method)m));
    }
    for (size_t k = 0; k < sizeof runs / sizeof *runs; k++) {
        ssao_desc d = {.method = runs[k].m, .radius = R, .noise_size = -1, .blur_size = -1};
        /* The converged setting: every sample count at the table's value
         * (the design's kernel at 512). */
        const ssao_method_info *mi = ssao_method_get(runs[k].m);
        for (int i = 0; i < mi->param_count; i++)
            if (mi->param[i].converged > 0)
                ssao_desc_set(&d, mi->param[i].key, mi->kernel ? 512 : mi->param[i].converged);
        if (runs[k].falloff > 0)
            ssao_desc_set(&d, "falloff", runs[k].falloff);
        char what[64];
        snprintf(what, sizeof what, "%s%s", ssao_method_name(runs[k].m),
                 runs[k].falloff > 0 ? " (falloff 0.01)" : "");
        image *img = render(s, &cam, d);
        if (!img)
            continue;
        const float *ao = image_channel(img, "ao"), *depth = image_channel(img, "depth"),
                    *mask = image_channel(img, "mask");
        double sum = 0, sum2 = 0;
        int n = 0;
        for (int y = 1; y < 89; y++)
            for (int x = 1; x < 159; x++) {
                size_t i = (size_t)y * 160 + x;
                if (mask[i] == 0)
                    continue;
                int edge = 0; /* a neighbour off the surface or at another depth */
                for (int k = 0; k < 4; k++) {
                    size_t j = k == 0 ? i - 1 : k == 1 ? i + 1 : k == 2 ? i - 160 : i + 160;
                    edge |= mask[j] == 0 || fabsf(depth[j] - depth[i]) > 0.05f * depth[i];
                }
                if (edge)
                    continue;
                double o[3], dir[3], p[3];
                camera_ray(&cam, x + 0.5, y + 0.5, o, dir);
                double along = dir[0] * cam.forward[0] + dir[1] * cam.forward[1] + dir[2] * cam.forward[2];
                for (int k = 0; k < 3; k++)
                    p[k] = o[k] + dir[k] * depth[i] / along + s->origin[k];
                double nrm[3] = {0, p[1] < 1e-3 ? 1.0 : 0.0, 0};
                if (!(p[1] < 1e-3) && !(p[0] < 1e-3))
                    continue; /* neither plane (depth precision) */
                double want = wall_ao(p, nrm, &wc);
                if (want < 0 || (p[1] < 1e-3 ? p[0] : p[1]) < 0.02 * R)
                    continue; /* the crease */
                double e = ao[i] - want;
                sum += e, sum2 += e * e, n++;
            }
        double mean = n ? sum / n : 0, rmse = n ? sqrt(sum2 / n) : 0;
        printf("  method error on the corner, %-20s converged: mean %+.4f  rmse %.4f  (%d px)\n",
               what, mean, rmse, n);
        CHECK(n > 5000, "%s: only %d corner pixels", what, n);
        CHECK(fabs(mean) <= runs[k].gap + 0.005, "%s: mean gap %+.4f beyond the documented %.4f",
              what, mean, runs[k].gap);
        image_destroy(img);
    }
    scene_destroy(s);
}

static void test_depth_matches_reference(void)
{
    for (size_t k = 0; k < NBUNDLED; k++) {
        camera cam;
        scene *s = load_bundled(BUNDLED[k], 0, 160, 90, &cam);
        if (!s)
            continue;
        for (int fmt = 0; fmt < 3; fmt++) {
            ssao_desc d = {.depth_format = fmt == 1 ? SSAO_DEPTH_U24 : SSAO_DEPTH_F32, .reversed_z = fmt == 2};
            image *a = render(s, &cam, d);
            ao_error err = {0};
            rtao_scene *rs = rtao_scene_create(s, 0, &err);
            image *b = rs ? rtao_render(rs, &cam, &(rtao_desc){0}, NULL, &err) : NULL;
            rtao_scene_destroy(rs);
            if (!a || !b) {
                CHECK(0, "%s: %s", BUNDLED[k], err.msg);
                image_destroy(a);
                image_destroy(b);
                continue;
            }
            const float *da = image_channel(a, "depth"), *db = image_channel(b, "depth");
            const float *ma = image_channel(a, "mask"), *mb = image_channel(b, "mask");
            /* Depth-buffer precision: window depth w = A - B / z with
             * B = f n / (f - n) (reversed-Z: w = B / z - C, the same slope), so
             * dz = z^2 / B * dw. The rasteriser interpolates w in float across
             * each triangle: dw = 2^-20 (16 ULPs at 1.0) bounds that for every
             * format; 24-bit adds its quantisation (4 steps of 2^-24). */
            double n = cam.znear, f = cam.zfar, B = f * n / (f - n);
            double dw = 0x1p-20 + (fmt == 1 ? 4.0 / 16777215.0 : 0.0);
            int tested = 0, bad = 0;
            double worst = 0;
            for (int y = 1; y < 89; y++)
                for (int x = 1; x < 159; x++) {
                    size_t i = (size_t)y * 160 + x;
                    int away = 1;
                    for (int dy = -1; dy <= 1; dy++)
                        for (int dx = -1; dx <= 1; dx++) {
                            size_t j = i + (size_t)(dy * 160 + dx);
                            away &= ma[j] == 1 && mb[j] == 1 && fabs(db[j] - db[i]) < 0.05 * db[i];
                        }
                    if (!away)
                        continue;
                    double z = db[i], tol = z * z / B * dw + 4e-7 * z;
                    tested++;
                    worst = fmax(worst, fabs(da[i] - db[i]) / tol);
                    bad += fabs(da[i] - db[i]) > tol;
                }
            static const char *fmts[] = {"f32", "u24", "reversed f32"};
            CHECK(tested > 100 && bad == 0, "%s depth %s: %d of %d pixels beyond precision (worst %.2f x tol)",
                  BUNDLED[k], fmts[fmt], bad, tested, worst);
            image_destroy(a);
            image_destroy(b);
        }
        scene_destroy(s);
    }
}

static void test_culling_and_determinism(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/room.gltf", SSAOVAL_SCENES_DIR);
    scene *s = load(path, 1);
    if (!s)
        return;
    camera cam;
    scene_make_camera(s, &(scene_camera_desc){.width = 96, .height = 54}, &cam, NULL, NULL);
    image *raw_only = render(s, &cam, (ssao_desc){.blur_size = -1});
    if (raw_only) {
        const char *res = image_get_meta(raw_only, "ssaoval.resources"), *passes = image_get_meta(raw_only, "ssaoval.passes");
        CHECK(strstr(res, "AOBlur") == NULL && strstr(res, "Colour") == NULL, "AORaw only built '%s'", res);
        CHECK(strcmp(passes, "DepthPrePass,AOPass") == 0, "passes '%s'", passes);
        CHECK(memcmp(image_channel(raw_only, "ao"), image_channel(raw_only, "ao_raw"), 96 * 54 * 4) == 0,
              "blur off: ao is ao_raw");
    }
    image *full = render(s, &cam, (ssao_desc){.want_phong = 1, .want_normals = 1});
    if (full) {
        const char *res = image_get_meta(full, "ssaoval.resources");
        CHECK(strstr(res, "AOBlur") && strstr(res, "Colour"), "full pipe built '%s'", res);
        CHECK(image_channel(full, "phong.R") && image_channel(full, "N.z"), "phong and normals written");
        const float *nx = image_channel(full, "N.x"), *ny = image_channel(full, "N.y"),
                    *nz = image_channel(full, "N.z"), *mask = image_channel(full, "mask");
        int bad = 0;
        for (int y = 0; y < 54; y++)
            for (int x = 0; x < 96; x++) {
                size_t i = (size_t)y * 96 + x;
                double o[3], d[3];
                camera_ray(&cam, x + 0.5, y + 0.5, o, d);
                double vx = d[0] * cam.right[0] + d[1] * cam.right[1] + d[2] * cam.right[2];
                double vy = d[0] * cam.up[0] + d[1] * cam.up[1] + d[2] * cam.up[2];
                double vz = -(d[0] * cam.forward[0] + d[1] * cam.forward[1] + d[2] * cam.forward[2]);
                bad += mask[i] > 0 && !(nx[i] * vx + ny[i] * vy + nz[i] * vz <= 1e-6);
            }
        CHECK(bad == 0, "reconstructed normals face the camera (%d not)", bad);
    }
    image *again = render(s, &cam, (ssao_desc){.want_phong = 1, .want_normals = 1});
    image *other = render(s, &cam, (ssao_desc){.want_phong = 1, .want_normals = 1, .seed = 9});
    if (full && again && other) {
        int same = 1;
        for (int k = 0; k < full->channel_count; k++)
            same &= memcmp(full->channels[k], image_channel(again, full->names[k]), 96 * 54 * 4) == 0;
        CHECK(same, "same seed, same bytes");
        CHECK(memcmp(image_channel(full, "ao_raw"), image_channel(other, "ao_raw"), 96 * 54 * 4) != 0,
              "another seed changes the image");
    }
    /* Kernel sizes past the uniform-array limit, and no rotation, no NaN. */
    image *big = render(s, &cam, (ssao_desc){.param = {4096}, .param_given = 1, .noise_size = -1, .blur_size = -1});
    if (big) {
        int nan = 0;
        for (int k = 0; k < big->channel_count; k++)
            for (int i = 0; i < 96 * 54; i++)
                nan += !isfinite(big->channels[k][i]);
        CHECK(nan == 0, "kernel 4096: %d non-finite values", nan);
    }
    image_destroy(big);
    image_destroy(raw_only);
    image_destroy(full);
    image_destroy(again);
    image_destroy(other);
    scene_destroy(s);
}

static void test_bad_pipes(void)
{
    ssao_pipe p;
    ao_error err = {0};
    const char *text = "pass A clear=yes shader=depth inputs=entities:ssao output=D:depth colour=red\n"
                       "pass B shader=sparkle inputs=D output=X:r32f\n"
                       "pass C shader=blur inputs=Nope output=Y:r32f\n"
                       "frobnicate\n";
    CHECK(ssao_pipe_parse(text, "bad.pipe", &p, &err) != 0 && err.code == AO_ERR_INPUT, "bad pipe rejected");
    CHECK(strstr(err.msg, "bad.pipe:1: key 'colour' is unknown") != NULL, "unknown key: %s", err.msg);
    CHECK(strstr(err.msg, "bad.pipe:2: shader: 'sparkle'") != NULL, "bad shader: %s", err.msg);
    CHECK(strstr(err.msg, "bad.pipe:3: inputs: 'Nope'") != NULL, "bad input: %s", err.msg);
    CHECK(strstr(err.msg, "bad.pipe:4:") != NULL, "bad line: %s", err.msg);
    CHECK(strchr(err.msg, '\n') == NULL, "one line");
    ao_error e2 = {0};
    CHECK(ssao_pipe_parse("pass A shader=ao inputs=entities:ssao output=X:depth\n", "w.pipe", &p, &e2) != 0 &&
              strstr(e2.msg, "w.pipe:1: inputs") && strstr(e2.msg, "w.pipe:1: output"),
          "wrong inputs and format: %s", e2.msg);
    ao_error e3 = {0};
    ssao_desc d = ssao_desc_resolve((ssao_desc){.radius = -1, .param = {70000}, .param_given = 1});
    CHECK(ssao_desc_check(&d, &e3) != 0 && strstr(e3.msg, "--radius") && strstr(e3.msg, "--kernel"),
          "settings: every problem at once: %s", e3.msg);
}

/* Retuning a live renderer gives the bytes a new renderer gives, with a
 * second renderer alive in between (each makes its own context current);
 * a change of pipeline shape is refused. */
static void test_retune(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/corner.gltf", SSAOVAL_SCENES_DIR);
    scene *s = load(path, 0);
    if (!s)
        return;
    camera cam;
    scene_make_camera(s, &(scene_camera_desc){.width = 80, .height = 45}, &cam, NULL, NULL);
    ao_error err = {0};
    /* The design's kernel, range check and bias: its table's order. */
    ssao_desc a = {.param = {8}, .param_given = 1, .seed = 3},
              b = {.param = {48, SSAO_RANGE_HARD, 0.01}, .param_given = 7, .radius = 0.8,
                   .noise_size = 2, .blur_size = 2, .seed = 9};
    ssao_renderer *r = ssao_renderer_create(s, &cam, &a, &err);
    ssao_renderer *other = ssao_renderer_create(s, &cam, &(ssao_desc){.blur_size = -1}, &err);
    CHECK(r && other, "renderers: %s", err.msg);
    if (r && other) {
        image *first = ssao_renderer_render(r, &err), *mid = ssao_renderer_render(other, &err);
        CHECK(ssao_renderer_retune(r, &b, &err) == 0, "retune: %s", err.msg);
        image *tuned = ssao_renderer_render(r, &err), *fresh = render(s, &cam, b);
        CHECK(first && mid && tuned && fresh, "renders: %s", err.msg);
        if (tuned && fresh) {
            const char *ch[2] = {"ao", "ao_raw"};
            for (int c = 0; c < 2; c++)
                CHECK(memcmp(image_channel(tuned, ch[c]), image_channel(fresh, ch[c]),
                             80 * 45 * sizeof(float)) == 0,
                      "retuned %s equals a new renderer's", ch[c]);
            CHECK(strcmp(image_get_meta(tuned, "ssaoval.kernel"), "48") == 0,
                  "retuned metadata says kernel %s", image_get_meta(tuned, "ssaoval.kernel"));
        }
        ao_error e2 = {0};
        CHECK(ssao_renderer_retune(r, &(ssao_desc){.blur_size = -1}, &e2) != 0 &&
                  strstr(e2.msg, "new renderer"),
              "blur on to off needs a new renderer (%s)", e2.msg);
        image_destroy(first), image_destroy(mid), image_destroy(tuned), image_destroy(fresh);
    }
    ssao_renderer_destroy(other);
    ssao_renderer_destroy(r);
    scene_destroy(s);
}

/* Motion: a camera moved between renders draws what a new renderer at that
 * camera draws; a tile drawn per frame is another tile, the kernel the
 * seed's; and the accumulation is TAA's resolve, exactly: on a still
 * camera each frame is the last result clamped to this frame's 3x3 range
 * and blended with this frame (weight alpha), computed here from the same
 * frames without accumulation; with alpha 1 it is this frame alone. */
static void test_motion(void)
{
    enum { MW = 80, MH = 45 };
    char path[512];
    snprintf(path, sizeof path, "%s/room.gltf", SSAOVAL_SCENES_DIR);
    scene *s = load(path, 0);
    if (!s)
        return;
    camera a, b;
    scene_make_camera(s, &(scene_camera_desc){.width = MW, .height = MH}, &a, NULL, NULL);
    scene_make_camera(s, &(scene_camera_desc){.has_look = 1, .look_from = {0.4, 1.5, 2.0}, .look_at = {0, 1, 0},
                                              .width = MW, .height = MH},
                      &b, NULL, NULL);
    ao_error err = {0};
    ssao_desc d = {.blur_size = -1, .noise_per_frame = 1};
    ssao_renderer *r = ssao_renderer_create(s, &a, &d, &err);
    CHECK(r != NULL, "renderer: %s", err.msg);
    if (!r) {
        scene_destroy(s);
        return;
    }
    image *moved = NULL, *fresh = NULL;
    d.frame = 0;
    if (ssao_renderer_set_camera(r, &b, &err) == 0)
        moved = ssao_renderer_render(r, &err);
    fresh = render(s, &b, d);
    CHECK(moved && fresh && memcmp(image_channel(moved, "ao"), image_channel(fresh, "ao"), MW * MH * sizeof(float)) == 0,
          "a moved camera draws what a new renderer there draws (%s)", err.msg);
    d.frame = 1;
    image *other = render(s, &b, d);
    CHECK(other && memcmp(image_channel(other, "ao"), image_channel(fresh, "ao"), MW * MH * sizeof(float)) != 0,
          "another frame's tile draws another image");
    image_destroy(moved), image_destroy(fresh), image_destroy(other);
    camera wrong = a;
    wrong.width = MW / 2;
    ao_error e2 = {0};
    CHECK(ssao_renderer_set_camera(r, &wrong, &e2) != 0 && strstr(e2.msg, "set_camera"), "another size: %s", e2.msg);
    ssao_renderer_destroy(r);

    /* The resolve, four frames of a tile per frame on a still camera. */
    for (int pass = 0; pass < 2; pass++) {
        const double alpha = pass ? 1.0 : 0.25;
        ssao_desc acc = {.blur_size = -1, .noise_per_frame = 1, .accumulate = alpha};
        ssao_renderer *ra = ssao_renderer_create(s, &a, &acc, &err);
        CHECK(ra != NULL, "accumulating renderer: %s", err.msg);
        static float want[MW * MH];
        double worst = 0;
        for (int k = 0; ra && k < 4; k++) {
            acc.frame = (uint32_t)k;
            CHECK(ssao_renderer_retune(ra, &acc, &err) == 0, "retune frame %d: %s", k, err.msg);
            image *got = ssao_renderer_render(ra, &err);
            image *cur = render(s, &a, (ssao_desc){.blur_size = -1, .noise_per_frame = 1, .frame = (uint32_t)k});
            if (!got || !cur) {
                image_destroy(got), image_destroy(cur);
                break;
            }
            const float *c = image_channel(cur, "ao"), *m = image_channel(cur, "mask"), *g = image_channel(got, "ao");
            for (int y = 0; y < MH; y++)
                for (int x = 0; x < MW; x++) {
                    int i = y * MW + x;
                    if (k == 0 || m[i] < 0.5f) {
                        want[i] = c[i];
                    } else {
                        float lo = c[i], hi = c[i];
                        for (int dy = -1; dy <= 1; dy++)
                            for (int dx = -1; dx <= 1; dx++) {
                                int xx = x + dx < 0 ? 0 : x + dx >= MW ? MW - 1 : x + dx;
                                int yy = y + dy < 0 ? 0 : y + dy >= MH ? MH - 1 : y + dy;
                                lo = fminf(lo, c[yy * MW + xx]), hi = fmaxf(hi, c[yy * MW + xx]);
                            }
                        float h = fminf(fmaxf(want[i], lo), hi);
                        want[i] = (float)(h * (1 - alpha) + c[i] * alpha);
                    }
                    worst = fmax(worst, fabs((double)g[i] - want[i]));
                }
            image_destroy(got), image_destroy(cur);
        }
        /* The resolve samples the history bilinearly where the pixel's own
         * centre reprojects, through the matrices in float: a few
         * ten-thousandths of a texel off, which mixes in that much of a
         * neighbour (noise up to 0.3 apart): 8.6e-5 measured on this room,
         * 2.5e-4 allowed (a sixteenth of an 8-bit level). Alpha 1 keeps
         * nothing of the history: this frame exactly. */
        CHECK(worst < (alpha == 1 ? 1e-7 : 2.5e-4), "accumulation alpha %g: %g from TAA's resolve computed here",
              alpha, worst);
        ssao_renderer_destroy(ra);
    }
    scene_destroy(s);
}

/* The Phong composite lights a plane placed by a rotating, non-uniformly
 * scaling node exactly as its twin written in world space: both have the
 * same world positions, and normals transform by the inverse transpose (a
 * node's plain matrix or its inverse would tilt or mirror them). */
static void test_phong_rotated_node(void)
{
    const double ax = 0.9, ay = -0.6, az = 0.5, S[3] = {1.5, 0.7, 2.0}, h = 1.0;
    double cx = cos(ax), sx = sin(ax), cy = cos(ay), sy = sin(ay), cz = cos(az), sz = sin(az);
    /* R = Rz * Ry * Rx */
    double R[3][3] = {{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx},
                      {sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx},
                      {-sy, cy * sx, cy * cx}};
    double u[3], v[3], nw[3];
    for (int r = 0; r < 3; r++) {
        u[r] = R[r][0] * S[0] * h;
        v[r] = R[r][1] * S[1] * h;
        nw[r] = R[r][2];
    }
    char path[2][512];
    for (int twin = 0; twin < 2; twin++) {
        snprintf(path[twin], sizeof path[twin], "%s/phong_%s.gltf", check_tmpdir(),
                 twin ? "node" : "world");
        scene_writer *w = scene_writer_create();
        scene_mesh m = {0};
        if (twin == 0) {
            scene_mesh_quad(&m, (double[]){0, 0, 0}, u, v);
            scene_writer_node(w, "plane", scene_writer_mesh(w, "plane", &m, NULL), NULL, 1, 1);
        } else {
            scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){h, 0, 0}, (double[]){0, h, 0});
            double mat[16] = {0};
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++)
                    mat[c * 4 + r] = R[r][c] * S[c];
            mat[15] = 1;
            scene_writer_node_matrix(w, "plane", scene_writer_mesh(w, "plane", &m, NULL), mat);
        }
        scene_mesh_free(&m);
        /* Seen from the side the light is on, so that the diffuse term lights it. */
        const double L[3] = {0.4242641, 0.8485281, 0.3162278};
        double side = nw[0] * L[0] + nw[1] * L[1] + nw[2] * L[2] >= 0 ? 1 : -1;
        double eye[3] = {3 * side * nw[0] + 0.3, 3 * side * nw[1] + 0.2, 3 * side * nw[2]};
        scene_writer_camera(w, "main", eye, (double[]){0, 0, 0}, 40, 0.1, 20);
        scene_writer_write(w, path[twin], 1, NULL);
        scene_writer_destroy(w);
    }
    scene *a = load(path[0], 1), *b = load(path[1], 1);
    if (!a || !b)
        return;
    camera ca, cb;
    ao_error err = {0};
    CHECK(scene_make_camera(a, &(scene_camera_desc){.width = 64, .height = 48}, &ca, NULL, &err) == 0 &&
          scene_make_camera(b, &(scene_camera_desc){.width = 64, .height = 48}, &cb, NULL, &err) == 0,
          "camera: %s", err.msg);
    ssao_desc d = {.want_phong = 1};
    image *ia = render(a, &ca, d), *ib = render(b, &cb, d);
    if (ia && ib) {
        const float *ra = image_channel(ia, "phong_noao.R"), *rb = image_channel(ib, "phong_noao.R");
        const float *ma = image_channel(ia, "mask");
        double worst = 0, lit = 0;
        int n = 0;
        for (int i = 0; i < 64 * 48; i++) {
            if (ma[i] == 0)
                continue;
            worst = fmax(worst, fabs((double)ra[i] - rb[i]));
            lit += ra[i];
            n++;
        }
        CHECK(n > 500, "the plane covers %d pixels", n);
        CHECK(n > 0 && lit / n > 0.3, "the twin in world space is lit (mean %.3f)", n ? lit / n : 0);
        /* 8-bit-like rounding at most: the two differ only by float rounding
         * of positions and normals. */
        CHECK(worst < 2e-3, "Phong of the node-placed plane differs from its world twin by %.4f",
              worst);
    }
    image_destroy(ia);
    image_destroy(ib);
    scene_destroy(a);
    scene_destroy(b);
}

/* The EGL backend runs the same GL code and shaders: on Mesa's software
 * device and on the surfaceless platform (both llvmpipe) it gives the same
 * bytes as OSMesa, in every channel. Where there is no EGL at all (no
 * libEGL, no device) the check is skipped, saying so: OSMesa is the only
 * backend the suite requires. */
static void test_gl_backends(void)
{
    scene *s = load(SSAOVAL_SCENES_DIR "/room.gltf", 1);
    if (!s)
        return;
    camera cam;
    ao_error err = {0};
    CHECK(scene_make_camera(s, &(scene_camera_desc){.width = 96, .height = 54}, &cam, NULL, &err) == 0,
          "camera: %s", err.msg);
    ssao_desc d = {.want_phong = 1, .want_normals = 1, .seed = 3};
    image *base = render(s, &cam, d);
    const int gpus[2] = {0, -1};
    for (int k = 0; k < 2 && base; k++) {
        ssao_desc e = d;
        e.gl = SSAO_GL_EGL, e.gpu = gpus[k];
        ao_error eerr = {0};
        ssao_renderer *r = ssao_renderer_create(s, &cam, &e, &eerr);
        if (!r && (strstr(eerr.msg, "no EGL library") || strstr(eerr.msg, "no EGL device"))) {
            CHECK_SKIP("EGL %s: %s", gpus[k] < 0 ? "surfaceless" : "device 0", eerr.msg);
            continue;
        }
        image *img = r ? ssao_renderer_render(r, &eerr) : NULL;
        CHECK(img != NULL, "EGL %s: %s", gpus[k] < 0 ? "surfaceless" : "device 0", eerr.msg);
        int same = img && img->channel_count == base->channel_count;
        for (int c = 0; same && c < base->channel_count; c++) {
            const float *o = image_channel(img, base->names[c]);
            same = o && memcmp(o, base->channels[c], (size_t)96 * 54 * sizeof(float)) == 0;
        }
        CHECK(same, "EGL %s gives the bytes of OSMesa in every channel",
              gpus[k] < 0 ? "surfaceless" : "device 0");
        const char *method = img ? image_get_meta(img, "ssaoval.timing.method") : NULL;
        CHECK(method && strncmp(method, "process-cpu", 11) == 0,
              "llvmpipe through EGL is timed by CPU time (%s)", method ? method : "nothing");
        image_destroy(img);
        ssao_renderer_destroy(r);
    }
    /* Timer queries, asked for: every pass gets a time, and the wall time
     * is kept beside it. */
    ssao_desc q = d;
    q.timer = SSAO_TIMER_QUERY;
    image *img = render(s, &cam, q);
    if (img) {
        const char *m = image_get_meta(img, "ssaoval.timing.method");
        const char *w = image_get_meta(img, "ssaoval.timing.wall_frame");
        CHECK(m && strncmp(m, "gpu-timer-query", 15) == 0 && w && atof(w) > 0,
              "--timer query: method %s, wall %s", m ? m : "-", w ? w : "-");
        CHECK(memcmp(image_channel(img, "ao"), image_channel(base, "ao"), (size_t)96 * 54 * 4) == 0,
              "timing does not change the image");
    }
    image_destroy(img);
    /* Like for like: the frame time is the AO's own passes; the Phong
     * composite is timed apart (one frame: the frame is the sum of its
     * passes). */
    ssao_desc ph = d;
    ph.want_phong = 1, ph.repeat = 1;
    img = render(s, &cam, ph);
    if (img) {
        const char *ps = image_get_meta(img, "ssaoval.timing.pass_seconds");
        double sum = 0, phong = -1;
        for (const char *c = ps; c && *c;) {
            const char *eq = strchr(c, '=');
            if (!eq)
                break;
            double v = atof(eq + 1);
            if (strncmp(c, "Phong=", 6) == 0)
                phong = v;
            else
                sum += v;
            c = strchr(eq, ',');
            c = c ? c + 1 : NULL;
        }
        double frame = atof(image_get_meta(img, "ssaoval.timing.frame_seconds"));
        double comp = atof(image_get_meta(img, "ssaoval.timing.composite"));
        CHECK(phong > 0 && fabs(comp - phong) < 2e-6 && fabs(frame - sum) < 5e-6,
              "composite %g apart from the frame %g (passes: %s)", comp, frame, ps ? ps : "-");
    }
    image_destroy(img);
    image_destroy(base);
    scene_destroy(s);
}

/* A researcher's own AO shader, named by an ao pass of a .pipe file: a copy
 * of the design's shader gives the built-in's bytes, a constant shader its
 * constant, a pipe uniform reaches the shader, and one that does not
 * compile is bad input naming its file and line. */
static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CHECK(f != NULL, "cannot write %s", path);
    if (f)
        fputs(text, f), fclose(f);
}

static void test_user_shader(void)
{
    scene *s = load(SSAOVAL_SCENES_DIR "/room.gltf", 0);
    if (!s)
        return;
    camera cam;
    scene_make_camera(s, &(scene_camera_desc){.width = 64, .height = 36}, &cam, NULL, NULL);
    char pipe[512], frag[512];
    ao_error err = {0};
    char *design = fs_read_all(SSAOVAL_SCENES_DIR "/../../ssao/shaders/ao.frag", FS_MAX_CONFIG, NULL, &err);
    CHECK(design != NULL, "ao.frag: %s", err.msg);
    static const char *const cases[3] = {"copy", "constant", "broken"};
    image *base = render(s, &cam, (ssao_desc){.seed = 5});
    for (int k = 0; k < 3 && design && base; k++) {
        snprintf(frag, sizeof frag, "%s/%s.frag", check_tmpdir(), cases[k]);
        snprintf(pipe, sizeof pipe, "%s/%s.pipe", check_tmpdir(), cases[k]);
        write_text(frag, k == 0 ? design
                         : k == 1 ? "#version 450 core\nuniform float u_level;\n"
                                    "layout(location = 0) out float o_ao;\n"
                                    "void main() { o_ao = u_level; }\n"
                                  : "#version 450 core\nlayout(location = 0) out float o_ao;\n"
                                    "void main() { o_ao = 0.25 }\n");
        char text[1024];
        snprintf(text, sizeof text,
                 "pass DepthPrePass clear=yes shader=depth inputs=entities:ssao output=DepthBuffer:depth\n"
                 "pass AOPass clear=yes shader=ao ao=yes inputs=DepthBuffer output=AORaw:r32f "
                 "fragment=%s.frag%s\n"
                 "pass AOBlur clear=yes shader=blur inputs=AORaw output=AOBlur:r32f\n", cases[k],
                 k == 1 ? " uniform.u_level=0.375" : "");
        write_text(pipe, text);
        ssao_desc d = {.seed = 5, .pipe_path = pipe};
        ao_error e2 = {0};
        ssao_renderer *r = ssao_renderer_create(s, &cam, &d, &e2);
        image *img = r ? ssao_renderer_render(r, &e2) : NULL;
        if (k == 0) {
            int same = img != NULL;
            static const char *const ch[2] = {"ao", "ao_raw"};
            for (int c = 0; same && c < 2; c++)
                same = memcmp(image_channel(img, ch[c]), image_channel(base, ch[c]), 64 * 36 * 4) == 0;
            CHECK(same, "the design's shader as a user file gives the built-in's bytes (%s)", e2.msg);
            CHECK(img && image_get_meta(img, "ssaoval.ao_fragment_hash"),
                  "the user's shader is recorded with its hash");
        } else if (k == 1) {
            int bad = !img;
            const float *raw = img ? image_channel(img, "ao_raw") : NULL;
            for (int i = 0; raw && i < 64 * 36; i++)
                bad += raw[i] != 0.375f;
            CHECK(bad == 0, "a constant shader gives its constant from the pipe's uniform (%d off; %s)",
                  bad, e2.msg);
        } else {
            char want[600];
            snprintf(want, sizeof want, "%s:3: ", frag);
            CHECK(!img && e2.code == AO_ERR_INPUT && strstr(e2.msg, want) == e2.msg && !strchr(e2.msg, '\n'),
                  "a shader that does not compile: exit 2 naming file and line ('%s')", e2.msg);
        }
        image_destroy(img);
        ssao_renderer_destroy(r);
    }
    /* The documented example runs, and gives visibility. */
    snprintf(pipe, sizeof pipe, "%s/example.pipe", check_tmpdir());
    write_text(pipe, "pass DepthPrePass clear=yes shader=depth inputs=entities:ssao output=DepthBuffer:depth\n"
                     "pass AOPass clear=yes shader=ao ao=yes inputs=DepthBuffer output=AORaw:r32f "
                     "fragment=" SSAOVAL_SCENES_DIR "/../../ssao/examples/ao_minimal.frag uniform.u_strength=1\n");
    ao_error e3 = {0};
    ssao_renderer *r = ssao_renderer_create(s, &cam, &(ssao_desc){.pipe_path = pipe}, &e3);
    image *ex = r ? ssao_renderer_render(r, &e3) : NULL;
    int out = !ex;
    double lo = 1;
    for (int i = 0; ex && i < 64 * 36; i++) {
        float v = image_channel(ex, "ao")[i];
        out += !(v >= 0 && v <= 1);
        lo = fmin(lo, v);
    }
    CHECK(out == 0 && lo < 0.9, "ssao/examples/ao_minimal.frag runs and darkens (min %.3f; %s)", lo, e3.msg);
    image_destroy(ex);
    ssao_renderer_destroy(r);
    free(design);
    image_destroy(base);
    scene_destroy(s);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    unsetenv("DISPLAY");
    test_kernel_noise();
    test_bad_pipes();
    test_plane();
    test_alpha_mask();
    test_methods_finite();
    test_method_error_corner();
    test_room_corners();
    test_culling_and_determinism();
    test_retune();
    test_motion();
    test_phong_rotated_node();
    test_gl_backends();
    test_user_shader();
    test_depth_matches_reference();
    return check_finish();
}
