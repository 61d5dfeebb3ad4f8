/* Loader and camera tests: valid files (external and embedded buffers,
 * strips, fans, index types, instancing, node transforms, ssao flags), each
 * bad-input case with the element it must name, and the shared camera. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "fsutil.h"
#include "scene.h"
#include "masked_scene.h"
#include "scene_writer.h"

static char path_buf[8][512];

static const char *tmp(int slot, const char *name)
{
    snprintf(path_buf[slot], sizeof path_buf[slot], "%s/%s", check_tmpdir(), name);
    return path_buf[slot];
}

/* Writes a quad scene instanced twice (one instance SSAO-off, one scaled). */
static void write_basic(const char *path, int embed)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){1, 0, 0}, (double[]){0, 0, -1});
    int id = scene_writer_mesh(w, "quad", &m, NULL);
    scene_mesh_free(&m);
    scene_writer_node(w, "a", id, NULL, 1, 1);
    scene_writer_node(w, "b", id, (double[]){10, 0, 0}, 2, 0);
    scene_writer_camera(w, "cam", (double[]){0, 5, 5}, (double[]){0, 0, 0}, 45, 0.1, 100);
    scene_writer_extras(w, "{\"ao_radius\": 0.25, \"params\": [\"kernel\", \"radius\"]}");
    ao_error err = {0};
    CHECK(scene_writer_write(w, path, embed, &err) == 0, "%s", err.msg);
    scene_writer_destroy(w);
}

/* Replaces the first occurrence of `from` in a file by `to`. */
static void patch(const char *src, const char *dst, const char *from, const char *to)
{
    size_t n;
    char *text = fs_read_all(src, FS_MAX_JSON, &n, NULL);
    char *at = text ? strstr(text, from) : NULL;
    CHECK(at != NULL, "'%s' not found in %s", from, src);
    if (!at) {
        free(text);
        return;
    }
    size_t out_cap = n + strlen(to) + 1;
    char *out = malloc(out_cap);
    size_t pre = (size_t)(at - text);
    memcpy(out, text, pre);
    strcpy(out + pre, to);
    strcat(out, at + strlen(from));
    fs_write_atomic(dst, out, strlen(out), NULL);
    free(out);
    free(text);
}

static void expect_error(const char *path, const char *needle, const char *what)
{
    ao_error err = {0};
    scene *s = scene_load(path, NULL, &err);
    CHECK(s == NULL && err.code == AO_ERR_INPUT, "%s: expected an input error", what);
    CHECK(strstr(err.msg, needle) != NULL, "%s: message '%s' lacks '%s'", what, err.msg, needle);
    CHECK(strstr(err.msg, path) != NULL, "%s: message '%s' does not name the file", what, err.msg);
    CHECK(strchr(err.msg, '\n') == NULL, "%s: message is not one line", what);
    scene_destroy(s);
}

static void test_valid(void)
{
    for (int embed = 0; embed <= 1; embed++) {
        const char *p = tmp(0, embed ? "basic_embedded.gltf" : "basic.gltf");
        write_basic(p, embed);
        ao_error err = {0};
        scene *s = scene_load(p, &(scene_load_desc){.normals = 1}, &err);
        CHECK(s != NULL, "load: %s", err.msg);
        if (!s)
            continue;
        CHECK(s->triangle_count == 4, "instanced quad: %u triangles", s->triangle_count);
        CHECK(s->entity_count == 2, "entities %u", s->entity_count);
        CHECK(s->entities[0].ssao == 1 && s->entities[1].ssao == 0, "ssao flags");
        CHECK(scene_ssao_triangle_count(s) == 2, "ssao triangles");
        CHECK(s->camera_count == 1 && strcmp(s->cameras[0].name, "cam") == 0, "camera");
        CHECK(s->defaults.has_ao_radius && s->defaults.ao_radius == 0.25, "ao_radius");
        CHECK(strcmp(s->defaults.params, "kernel,radius") == 0, "params '%s'", s->defaults.params);
        /* Instance b: translated by 10 and scaled by 2 -> x in [8, 12]. */
        CHECK(fabs(s->bounds_max[0] - 12) < 1e-9 && fabs(s->bounds_min[0] + 1) < 1e-9,
              "bounds x %g..%g", s->bounds_min[0], s->bounds_max[0]);
        CHECK(fabs(s->bounds_max[2] - 2) < 1e-9, "bounds z max %g", s->bounds_max[2]);
        CHECK(s->normals && fabsf(s->normals[1] - 1.0f) < 1e-6f, "normal +y");
        scene_destroy(s);
    }
}

static void test_modes(void)
{
    const char *base = tmp(0, "modes.gltf");
    /* A 4-vertex quad mesh written as 6 indices; re-declared as strip and
     * fan over the first 4 indices (0 1 2 0 -> strip gives 2 triangles). */
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){1, 0, 0}, (double[]){0, 1, 0});
    scene_writer_node(w, "n", scene_writer_mesh(w, "q", &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
    scene_writer_write(w, base, 1, NULL);
    scene_writer_destroy(w);
    const char *strip = tmp(1, "strip.gltf"), *fan = tmp(2, "fan.gltf"), *pts = tmp(3, "points.gltf");
    patch(base, strip, "\"material\":", "\"mode\": 5, \"material\":");
    patch(base, fan, "\"material\":", "\"mode\": 6, \"material\":");
    patch(base, pts, "\"material\":", "\"mode\": 0, \"material\":");
    ao_error err = {0};
    scene *s = scene_load(strip, NULL, &err);
    CHECK(s && s->triangle_count == 4, "strip of 6 indices -> 4 triangles (%s)", err.msg);
    scene_destroy(s);
    s = scene_load(fan, NULL, &err);
    CHECK(s && s->triangle_count == 4, "fan of 6 indices -> 4 triangles");
    scene_destroy(s);
    expect_error(pts, "no triangles", "points only");
    /* Non-indexed: drop the indices key. */
    const char *noidx = tmp(4, "noindex.gltf");
    patch(base, noidx, "\"indices\":", "\"_unused\":");
    s = scene_load(noidx, NULL, &err);
    CHECK(s && s->triangle_count == 1, "non-indexed 4 vertices -> 1 triangle");
    scene_destroy(s);
}

static void test_bad_input(void)
{
    const char *good = tmp(0, "good.gltf");
    write_basic(good, 1);
    expect_error(tmp(1, "missing.gltf"), "cannot open", "missing file");

    const char *p = tmp(1, "badjson.gltf");
    fs_write_atomic(p, "{\"asset\": {\"version\": \"2.0\"", 27, NULL);
    expect_error(p, "JSON", "bad JSON");

    p = tmp(1, "range.gltf");
    patch(good, p, "\"count\":\t6", "\"count\":\t600");
    expect_error(p, "accessors[2]", "accessor out of range");

    p = tmp(1, "badview.gltf");
    patch(good, p, "\"bufferView\":\t2", "\"bufferView\":\t9");
    expect_error(p, "accessors[2].bufferView", "buffer view out of range");

    p = tmp(1, "badindex.gltf");
    patch(good, p, "\"indices\":\t2", "\"indices\":\t7");
    expect_error(p, "meshes[0].primitives[0].indices", "indices accessor missing");

    p = tmp(1, "wrongtype.gltf");
    patch(good, p, "\"name\":\t\"quad\"", "\"name\":\t5");
    expect_error(p, "meshes[0].name", "wrong type");

    p = tmp(1, "meshopt.gltf");
    patch(good, p, "\"asset\":", "\"extensionsRequired\": [\"EXT_meshopt_compression\"], \"asset\":");
    expect_error(p, "unsupported extension EXT_meshopt_compression", "meshopt");

    /* A Draco primitive whose buffer view is no Draco stream. */
    p = tmp(1, "draco_bad.gltf");
    patch(good, p, "\"indices\":\t2", "\"indices\": 2, \"extensions\": {\"KHR_draco_mesh_compression\": "
          "{\"bufferView\": 0, \"attributes\": {\"POSITION\": 0}}}");
    expect_error(p, "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression: Draco:",
                 "a bad Draco stream");

    p = tmp(1, "cycle.gltf");
    patch(good, p, "\"mesh\":\t0", "\"mesh\":\t0, \"children\": [1]");
    const char *q = tmp(2, "cycle2.gltf");
    patch(p, q, "\"mesh\":\t0,\n", "\"children\": [0], \"mesh\":\t0,\n");
    expect_error(q, "cycle", "node cycle");

    /* NaN positions: a mesh whose first vertex is NaN. */
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_triangle(&m, (double[]){NAN, 0, 0}, (double[]){1, 0, 0}, (double[]){0, 1, 0});
    scene_writer_node(w, "n", scene_writer_mesh(w, "nan", &m, NULL), NULL, 1, 1);
    scene_mesh_free(&m);
    p = tmp(1, "nan.gltf");
    scene_writer_write(w, p, 1, NULL);
    scene_writer_destroy(w);
    expect_error(p, "meshes[0].primitives[0].attributes.POSITION", "NaN position");

    /* A truncated .glb: header, a JSON chunk, then cut short. */
    size_t n;
    char *json = fs_read_all(good, FS_MAX_JSON, &n, NULL);
    size_t padded = (n + 3) & ~(size_t)3, total = 12 + 8 + padded;
    unsigned char *glb = calloc(1, total);
    uint32_t hdr[5] = {0x46546C67u, 2, (uint32_t)total, (uint32_t)padded, 0x4E4F534Au};
    memcpy(glb, hdr, sizeof hdr);
    memcpy(glb + 20, json, n);
    memset(glb + 20 + n, ' ', padded - n);
    p = tmp(1, "whole.glb");
    fs_write_atomic(p, glb, total, NULL);
    ao_error err = {0};
    scene *s = scene_load(p, NULL, &err);
    CHECK(s && s->triangle_count == 4, ".glb with embedded buffer loads: %s", err.msg);
    scene_destroy(s);
    p = tmp(1, "truncated.glb");
    fs_write_atomic(p, glb, total / 2, NULL);
    expect_error(p, "truncated", "truncated glb");
    free(glb);
    free(json);

    /* A camera that does not exist. */
    s = scene_load(good, NULL, &err);
    camera cam;
    ao_error cerr = {0};
    CHECK(s && scene_make_camera(s, &(scene_camera_desc){.camera = "7"}, &cam, NULL, &cerr) != 0 &&
              strstr(cerr.msg, "camera: ") == cerr.msg,
          "missing camera index: '%s'", cerr.msg);
    scene_destroy(s);
}

/* Alpha masks: what the loader reads from a masked material (the texture's
 * alpha, texture coordinates, wrap modes, BLEND as MASK at 0.5), the texel
 * rule both renderers share (OpenGL's GL_NEAREST), and the masked files it
 * refuses, each with the element named. */
static void test_masks(void)
{
    const char *path = masked_scene_write("loader_mask", "MASK", 0);
    ao_error err = {0};
    scene *s = scene_load(path, NULL, &err);
    CHECK(s != NULL, "masked scene: %s", err.msg);
    if (s) {
        CHECK(s->mask_count == 1 && s->masked_triangles == 2 && s->uvs && s->triangle_mask,
              "one mask on the plate's two triangles (%u, %u)", s->mask_count,
              s->masked_triangles);
        const scene_mask *m = &s->masks[0];
        int pattern = m->width == MASKED_CELLS && m->height == MASKED_CELLS;
        for (int j = 0; pattern && j < MASKED_CELLS; j++)
            for (int i = 0; i < MASKED_CELLS; i++)
                pattern &= m->alpha[j * MASKED_CELLS + i] == (masked_cell_opaque(i, j, 0) ? 255 : 0);
        CHECK(pattern && m->cutoff == 0.5f && m->factor == 1.0f && m->wrap_s == SCENE_WRAP_REPEAT,
              "the mask is the texture's alpha, cutoff 0.5 by default");
        /* The plate's first triangle has corners (u, v) = (0,0), (1,0), (1,1):
         * barycentrics (b1, b2) give (u, v) = (b1 + b2, b2). */
        int keeps = 1;
        for (int j = 0; j < MASKED_CELLS; j++)
            for (int i = j; i < MASKED_CELLS; i++) { /* below the diagonal u >= v */
                float u = (i + 0.5f) / MASKED_CELLS, v = (j + 0.5f) / MASKED_CELLS;
                if (i == j)
                    u += 0.2f / MASKED_CELLS; /* off the diagonal */
                uint32_t tri = s->triangle_count - 2;
                keeps &= scene_mask_keeps(s, tri, u - v, v) == masked_cell_opaque(i, j, 0);
            }
        CHECK(keeps, "scene_mask_keeps follows the checker at every cell of the first triangle");
        CHECK(scene_mask_keeps(s, 0, 0.3f, 0.3f) == 1, "opaque triangles are always kept");
    }
    scene_destroy(s);

    /* GL_NEAREST's wrap rules (OpenGL 4.5, 8.14.2) on 4 texels. */
    scene_mask w = {.width = 4, .height = 1};
    static const struct { float u; int repeat, clamp, mirror; } cases[] = {
        {0.1f, 0, 0, 0},   {0.99f, 3, 3, 3},  {1.1f, 0, 3, 3},   {-0.1f, 3, 0, 0},
        {-1.1f, 3, 0, 3},  {2.3f, 1, 3, 1},   {1.6f, 2, 3, 1},   {-0.6f, 1, 0, 2}};
    int wrap_ok = 1;
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        w.wrap_s = SCENE_WRAP_REPEAT;
        wrap_ok &= scene_mask_texel(&w, cases[k].u, 0) == cases[k].repeat;
        w.wrap_s = SCENE_WRAP_CLAMP;
        wrap_ok &= scene_mask_texel(&w, cases[k].u, 0) == cases[k].clamp;
        w.wrap_s = SCENE_WRAP_MIRROR;
        int got = scene_mask_texel(&w, cases[k].u, 0);
        if (got != cases[k].mirror)
            printf("  mirror u=%g: texel %d, expected %d\n", cases[k].u, got, cases[k].mirror);
        wrap_ok &= got == cases[k].mirror;
    }
    CHECK(wrap_ok, "REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT pick GL's texels");

    /* BLEND: cut at 0.5 whatever alphaCutoff says. */
    const char *p = tmp(1, "mask_blend.gltf");
    patch(path, p, "\"alphaMode\":\t\"MASK\"", "\"alphaMode\": \"BLEND\", \"alphaCutoff\": 0.9");
    s = scene_load(p, NULL, &err);
    CHECK(s && s->mask_count == 1 && s->masks[0].cutoff == 0.5f, "BLEND is a mask at 0.5: %s",
          err.msg);
    scene_destroy(s);

    p = tmp(1, "mask_no_uv.gltf");
    patch(path, p, "\"TEXCOORD_0\"", "\"TEXCOORD_1\"");
    expect_error(p, "meshes[1].primitives[0].attributes: no TEXCOORD_0", "masked without UVs");

    p = tmp(1, "mask_transform.gltf");
    patch(path, p, "\"index\":\t0", "\"index\": 0, \"extensions\": {\"KHR_texture_transform\": {}}");
    expect_error(p, "baseColorTexture: unsupported extension KHR_texture_transform",
                 "masked with a texture transform");

    p = tmp(1, "mask_bad_image.gltf");
    patch(path, p, "_mask.png\"", "_mask.png.missing\"");
    expect_error(p, "mask.png.missing", "masked with a missing image");
}

/* Draco: the compressed and the plain copy of Khronos' 2CylinderEngine (in
 * assimp-testmodels) hold the same triangles. The encoder dropped the
 * plain copy's zero-area triangles and quantised positions; every other
 * triangle must be there, vertex for vertex in its winding order, within a
 * quantisation step per coordinate (see below), plus float rounding. */
typedef struct tri9 { float v[9]; float cx; } tri9;

static int cmp_tri9(const void *a, const void *b)
{
    float x = ((const tri9 *)a)->cx, y = ((const tri9 *)b)->cx;
    return (x > y) - (x < y);
}

static void entity_tris(const scene *s, const scene_entity *e, int skip_degenerate, tri9 **out,
                        size_t *n)
{
    *out = malloc(((size_t)e->triangle_count + 1) * sizeof **out);
    *n = 0;
    for (uint32_t t = e->first_triangle; t < e->first_triangle + e->triangle_count; t++) {
        tri9 tr;
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++)
                tr.v[k * 3 + c] = (float)(s->positions[(size_t)s->indices[t * 3 + k] * 3 + c] +
                                          s->origin[c]);
        double e1[3], e2[3];
        for (int c = 0; c < 3; c++)
            e1[c] = tr.v[3 + c] - tr.v[c], e2[c] = tr.v[6 + c] - tr.v[c];
        double cr = fabs(e1[1] * e2[2] - e1[2] * e2[1]) + fabs(e1[2] * e2[0] - e1[0] * e2[2]) +
                    fabs(e1[0] * e2[1] - e1[1] * e2[0]);
        if (skip_degenerate && cr == 0)
            continue;
        tr.cx = (tr.v[0] + tr.v[3] + tr.v[6]) / 3;
        (*out)[(*n)++] = tr;
    }
    qsort(*out, *n, sizeof **out, cmp_tri9);
}

/* How many triangles of a (sorted by centroid x) have no triangle in b
 * with every vertex within tol, in the same winding (any rotation). */
static size_t unmatched_tris(const tri9 *a, size_t na, const tri9 *b, size_t nb, double tol)
{
    size_t missing = 0;
    for (size_t i = 0; i < na; i++) {
        size_t lo = 0, hi = nb; /* the first centroid >= a's - tol */
        while (lo < hi) {
            size_t mid = (lo + hi) / 2;
            if (b[mid].cx < a[i].cx - tol)
                lo = mid + 1;
            else
                hi = mid;
        }
        int found = 0;
        for (size_t j = lo; j < nb && b[j].cx <= a[i].cx + tol && !found; j++)
            for (int rot = 0; rot < 3 && !found; rot++) {
                int ok = 1;
                for (int k = 0; k < 9 && ok; k++)
                    ok = fabsf(a[i].v[k] - b[j].v[((k / 3 + rot) % 3) * 3 + k % 3]) <= tol;
                found = ok;
            }
        missing += !found;
    }
    return missing;
}

static void test_draco(void)
{
    const char *plain_path =
        "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    const char *draco_path = "/usr/share/assimp/models/glTF2/draco/2CylinderEngine.gltf";
    ao_error err = {0};
    scene *plain = scene_load(plain_path, NULL, &err);
    CHECK(plain != NULL, "plain engine: %s", err.msg);
    scene *dr = scene_load(draco_path, NULL, &err);
    CHECK(dr != NULL, "Draco engine: %s", err.msg);
    if (!plain || !dr) {
        scene_destroy(plain);
        scene_destroy(dr);
        return;
    }
    CHECK(dr->draco_position_step > 0 && plain->draco_position_step == 0,
          "the Draco copy reports its quantisation step (%g)", dr->draco_position_step);
    CHECK(plain->entity_count == dr->entity_count, "entities: %u plain, %u Draco",
          plain->entity_count, dr->entity_count);
    double mag = 0;
    for (int c = 0; c < 3; c++)
        mag = fmax(mag, fmax(fabs(plain->bounds_min[c]), fabs(plain->bounds_max[c])));
    /* Every node of this file has unit scale: local steps are world steps.
     * The Draco copy was not encoded from the plain copy's floats (its
     * accessors' bounds lie 0.124 outside the plain ones on every axis) and
     * sits up to 0.62 of a step from them, so one step is allowed here; the
     * decoder's own half-step precision is test_draco's (a known mesh,
     * encoded in the test). */
    const double tol = dr->draco_position_step + 8 * 0x1p-23 * mag;
    size_t kept = 0, matched = 0, draco_total = 0, unmatched_back = 0;
    for (uint32_t e = 0; e < plain->entity_count && e < dr->entity_count; e++) {
        tri9 *a, *b;
        size_t na, nb;
        entity_tris(plain, &plain->entities[e], 1, &a, &na);
        entity_tris(dr, &dr->entities[e], 0, &b, &nb);
        kept += na, draco_total += nb;
        matched += na - unmatched_tris(a, na, b, nb, tol);
        unmatched_back += unmatched_tris(b, nb, a, na, tol);
        free(a);
        free(b);
    }
    printf("  Draco engine: %zu of %zu non-degenerate triangles matched (%zu in the Draco copy), "
           "tolerance %.4g\n", matched, kept, draco_total, tol);
    CHECK(kept > 100000 && matched == kept && draco_total == kept && unmatched_back == 0,
          "Draco and plain copies: %zu of %zu triangles matched, %zu decoded, %zu of them "
          "unmatched", matched, kept, draco_total, unmatched_back);
    scene_destroy(plain);
    scene_destroy(dr);
}

static void test_camera(void)
{
    camera cam = {.width = 640, .height = 360, .yfov = M_PI / 3, .znear = 0.1, .zfar = 100};
    CHECK(camera_look_at(&cam, (double[]){1, 2, 3}, (double[]){1, 2, -7}, (double[]){0, 1, 0}) == 0,
          "look_at");
    /* The point straight ahead projects to the image centre. */
    double px, py, depth;
    CHECK(camera_project(&cam, (double[]){1, 2, -7}, &px, &py, &depth), "in front");
    CHECK(fabs(px - 320) < 1e-9 && fabs(py - 180) < 1e-9 && fabs(depth - 10) < 1e-12,
          "centre -> (%g, %g) depth %g", px, py, depth);
    /* A point at the top edge of the view: y = z * tan(yfov/2) -> row 0. */
    double top = 10 * tan(M_PI / 6);
    camera_project(&cam, (double[]){1, 2 + top, -7}, &px, &py, NULL);
    CHECK(fabs(py) < 1e-9 && fabs(px - 320) < 1e-9, "top edge -> row %g", py);
    /* Pixel (x, y) centre ray passes through the point that projects there. */
    double p[3] = {2.5, 0.7, -4.0};
    camera_project(&cam, p, &px, &py, &depth);
    double o[3], d[3];
    camera_ray(&cam, px, py, o, d);
    double t = (p[0] - o[0]) * d[0] + (p[1] - o[1]) * d[1] + (p[2] - o[2]) * d[2];
    double miss = 0;
    for (int k = 0; k < 3; k++)
        miss += (o[k] + t * d[k] - p[k]) * (o[k] + t * d[k] - p[k]);
    CHECK(sqrt(miss) < 1e-9, "ray misses the point by %g", sqrt(miss));
    /* The GL matrices agree: clip -> NDC -> pixel gives the same position. */
    double v[16], pr[16], vp[16];
    camera_view_matrix(&cam, v);
    camera_proj_matrix(&cam, 0, pr);
    mat4_mul(pr, v, vp);
    double c[4] = {0, 0, 0, 0}, h[4] = {p[0], p[1], p[2], 1};
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++)
            c[r] += vp[k * 4 + r] * h[k];
    double gx = (c[0] / c[3] * 0.5 + 0.5) * 640, gy = (0.5 - c[1] / c[3] * 0.5) * 360;
    CHECK(fabs(gx - px) < 1e-6 && fabs(gy - py) < 1e-6, "GL projection (%g, %g) vs (%g, %g)", gx, gy,
          px, py);
    CHECK(fabs(c[3] - depth) < 1e-9, "clip w is the view depth");
    double inv[16], id[16];
    CHECK(mat4_invert(vp, inv) == 0, "invertible");
    mat4_mul(vp, inv, id);
    double worst = 0;
    for (int i = 0; i < 16; i++)
        worst = fmax(worst, fabs(id[i] - (i % 5 == 0)));
    CHECK(worst < 1e-9, "inverse error %g", worst);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_valid();
    test_modes();
    test_bad_input();
    test_masks();
    test_draco();
    test_camera();
    return check_finish();
}
