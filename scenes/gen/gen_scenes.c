/* ssaoval-gen-scenes: writes the bundled scenes (deterministic, committed).
 *
 *   ssaoval-gen-scenes OUT_DIR
 *
 * Each scene declares in its extras the AO radius it is meant for, which
 * sweep parameters and metrics are meaningful for it, and what it measures.
 * Units are metres; +y is up (glTF).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_writer.h"

static const char *out_dir;

static int finish(scene_writer *w, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.gltf", out_dir, name);
    ao_error err = {0};
    int rc = scene_writer_write(w, path, 0, &err);
    if (rc != 0)
        fprintf(stderr, "ssaoval-gen-scenes: %s\n", err.msg);
    else
        printf("wrote %s\n", path);
    scene_writer_destroy(w);
    return rc;
}

static void add_mesh(scene_writer *w, const char *name, scene_mesh *m, const float *colour,
                     const double t[3], double scale, int ssao)
{
    int id = scene_writer_mesh(w, name, m, colour);
    scene_writer_node(w, name, id, t, scale, ssao);
    scene_mesh_free(m);
}

static const float grey[3] = {0.8f, 0.8f, 0.8f}, red[3] = {0.75f, 0.2f, 0.2f},
                   green[3] = {0.2f, 0.6f, 0.25f}, brown[3] = {0.45f, 0.3f, 0.15f};

/* A floor beside a wall: the closed form of a point at distance x. */
static int corner(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){10, 0, 0}, (double[]){0, 0, 10}, (double[]){10, 0, 0});
    add_mesh(w, "floor", &m, grey, NULL, 1, 1);
    scene_mesh_quad(&m, (double[]){0, 10, 0}, (double[]){0, 10, 0}, (double[]){0, 0, 10});
    add_mesh(w, "wall", &m, grey, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){3.2, 1.6, 2.2}, (double[]){0.0, 0.0, -0.4}, 60,
                        0.05, 50);
    scene_writer_extras(w, "{\"ao_radius\": 0.5, \"description\": \"a floor beside a wall\","
                           " \"params\": [\"kernel\",\"radius\",\"noise\",\"blur\",\"range_check\",\"bias\"],"
                           " \"measures\": \"crease\"}");
    return finish(w, "corner");
}

static int sphere_plane(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){0, 0, 8}, (double[]){8, 0, 0});
    add_mesh(w, "plane", &m, grey, NULL, 1, 1);
    scene_mesh_sphere(&m, (double[]){0, 0.5, 0}, 0.5, 96, 48);
    add_mesh(w, "sphere", &m, red, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){1.6, 1.1, 2.0}, (double[]){0, 0.3, 0}, 55, 0.05, 30);
    scene_writer_extras(w, "{\"ao_radius\": 0.5, \"description\": \"a sphere resting on a plane\"}");
    return finish(w, "sphere_plane");
}

static int plates(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){0, 0, 6}, (double[]){6, 0, 0});
    add_mesh(w, "lower", &m, grey, NULL, 1, 1);
    scene_mesh_quad(&m, (double[]){0, 0.6, 0}, (double[]){6, 0, 0}, (double[]){0, 0, 6});
    add_mesh(w, "upper", &m, grey, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){0, 0.3, 4.5}, (double[]){0, 0.05, 0}, 60, 0.05, 30);
    scene_writer_extras(w, "{\"ao_radius\": 1.0, \"description\": \"two parallel plates 0.6 apart\"}");
    return finish(w, "plates");
}

/* A closed box room with blocks; `scale` and `offset` give the stiff copies. */
static int room(const char *name, double scale, double offset)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    double t[3] = {offset, 0, 0};
    scene_mesh_box(&m, (double[]){-2.5, 0, -2.5}, (double[]){2.5, 3, 2.5}, 1);
    add_mesh(w, "room", &m, grey, t, scale, 1);
    scene_mesh_box(&m, (double[]){-1.6, 0, -1.4}, (double[]){-0.4, 1.8, -0.2}, 0);
    add_mesh(w, "tall_block", &m, red, t, scale, 1);
    scene_mesh_box(&m, (double[]){0.3, 0, 0.2}, (double[]){1.4, 0.9, 1.3}, 0);
    add_mesh(w, "short_block", &m, green, t, scale, 1);
    double eye[3] = {offset + 0.0 * scale, 1.6 * scale, 2.3 * scale};
    double at[3] = {offset, 0.8 * scale, -1.0 * scale};
    scene_writer_camera(w, "main", eye, at, 65, 0.02 * scale, 12 * scale);
    char extras[512];
    snprintf(extras, sizeof extras,
             "{\"ao_radius\": %.9g, \"description\": \"closed box room with blocks, scale %g,"
             " offset %g\", \"measures\": \"%s\"}",
             0.5 * scale, scale, offset,
             (scale != 1 || offset != 0) ? "invariance" : "room");
    scene_writer_extras(w, extras);
    return finish(w, name);
}

/* The design write-up's scene: trees (cones on trunks) on a ground plane. */
static int trees(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){0, 0, 15}, (double[]){15, 0, 0});
    add_mesh(w, "ground", &m, green, NULL, 1, 1);
    scene_mesh trunk = {0}, crown = {0};
    scene_mesh_box(&trunk, (double[]){-0.12, 0, -0.12}, (double[]){0.12, 1.0, 0.12}, 0);
    int trunk_id = scene_writer_mesh(w, "trunk", &trunk, brown);
    scene_mesh_cone(&crown, (double[]){0, 0.8, 0}, 0.8, 2.2, 24);
    int crown_id = scene_writer_mesh(w, "crown", &crown, green);
    scene_mesh_free(&trunk);
    scene_mesh_free(&crown);
    /* A fixed layout: the mesh is instanced by every tree's nodes. */
    static const double pos[][2] = {{-2.0, -1.5}, {0.2, -2.4}, {2.1, -1.0}, {-0.6, 0.4},
                                     {1.2, 1.1},   {-2.6, 1.6}, {3.0, 2.2}};
    for (size_t i = 0; i < sizeof pos / sizeof *pos; i++) {
        char n[32];
        double t[3] = {pos[i][0], 0, pos[i][1]};
        snprintf(n, sizeof n, "trunk_%zu", i);
        scene_writer_node(w, n, trunk_id, t, 1, 1);
        snprintf(n, sizeof n, "crown_%zu", i);
        scene_writer_node(w, n, crown_id, t, 1, 1);
    }
    scene_writer_camera(w, "main", (double[]){0.5, 3.0, 7.5}, (double[]){0, 0.8, 0}, 55, 0.1, 40);
    scene_writer_extras(w, "{\"ao_radius\": 0.6, \"description\": \"trees on a ground, the"
                           " design write-up's scene\"}");
    return finish(w, "trees");
}

/* A vast open plane seen at grazing angles: the truth is AO = 1 everywhere. */
static int open_plane(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    /* A grid of tiles rather than two vast triangles: a rasteriser clips
     * and interpolates huge triangles with visible depth error (0.1% here),
     * which would be a property of the mesh, not of the SSAO. Finer near the
     * camera, where the view is. */
    for (int i = -40; i < 40; i++)
        for (int j = -40; j < 40; j++) {
            double a = 125.0 * (i + 0.5), b = 125.0 * (j + 0.5);
            scene_mesh_quad(&m, (double[]){a, 0, b}, (double[]){0, 0, 62.5}, (double[]){62.5, 0, 0});
        }
    add_mesh(w, "plane", &m, grey, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){0, 1.0, 0}, (double[]){0, 0.6, -20}, 60, 0.05,
                        5000);
    scene_writer_extras(w, "{\"ao_radius\": 0.5, \"description\": \"vast open plane at grazing"
                           " angles; every darkening is false occlusion\","
                           " \"params\": [\"kernel\",\"radius\",\"bias\",\"range_check\"],"
                           " \"metrics\": [\"mae\",\"bias\",\"max_abs\",\"p95_abs\",\"p99_abs\"],"
                           " \"measures\": \"false_occlusion\"}");
    return finish(w, "open_plane");
}

/* Thin walls, and a thin plate floating in front of a far wall: halos. */
static int thin_walls(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){0, 0, 6}, (double[]){6, 0, 0});
    add_mesh(w, "floor", &m, grey, NULL, 1, 1);
    scene_mesh_quad(&m, (double[]){0, 2, -4}, (double[]){4, 0, 0}, (double[]){0, 2, 0});
    add_mesh(w, "far_wall", &m, grey, NULL, 1, 1);
    scene_mesh_box(&m, (double[]){-2.0, 0, -1.0}, (double[]){-1.98, 1.5, 1.0}, 0);
    add_mesh(w, "thin_wall", &m, red, NULL, 1, 1);
    scene_mesh_box(&m, (double[]){0.2, 0.6, -1.5}, (double[]){1.6, 1.8, -1.49}, 0);
    add_mesh(w, "thin_plate", &m, green, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){0.2, 1.2, 3.5}, (double[]){0, 0.9, -2}, 60, 0.05, 30);
    scene_writer_extras(w, "{\"ao_radius\": 0.5, \"description\": \"thin walls and a thin plate"
                           " in front of a far wall\", \"measures\": \"halo\"}");
    return finish(w, "thin_walls");
}

/* Needle, zero-area and coplanar overlapping triangles on a floor. */
static int degenerate(void)
{
    scene_writer *w = scene_writer_create();
    scene_mesh m = {0};
    scene_mesh_quad(&m, (double[]){0, 0, 0}, (double[]){0, 0, 3}, (double[]){3, 0, 0});
    add_mesh(w, "floor", &m, grey, NULL, 1, 1);
    scene_mesh_quad(&m, (double[]){0.2, 0, 0.2}, (double[]){0, 0, 1}, (double[]){1, 0, 0});
    add_mesh(w, "coplanar_overlap", &m, red, NULL, 1, 1);
    for (int i = 0; i < 16; i++) {
        double x = -1.5 + 0.2 * i;
        /* Needles: 1 m long, 1e-5 m wide, standing up. */
        scene_mesh_triangle(&m, (double[]){x, 0, -1}, (double[]){x + 1e-5, 0, -1},
                            (double[]){x, 1, -1});
        /* Zero area: three collinear points and a repeated vertex. */
        scene_mesh_triangle(&m, (double[]){x, 0.5, 0}, (double[]){x + 0.1, 0.5, 0},
                            (double[]){x + 0.2, 0.5, 0});
        scene_mesh_triangle(&m, (double[]){x, 0.3, 0.5}, (double[]){x, 0.3, 0.5},
                            (double[]){x + 0.1, 0.6, 0.5});
    }
    add_mesh(w, "needles", &m, green, NULL, 1, 1);
    scene_mesh_box(&m, (double[]){0.8, 0, -0.6}, (double[]){1.3, 0.5, -0.1}, 0);
    add_mesh(w, "block", &m, grey, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){0, 1.4, 2.6}, (double[]){0, 0.2, -0.3}, 60, 0.05, 20);
    scene_writer_extras(w, "{\"ao_radius\": 0.3, \"description\": \"needle, zero-area and"
                           " coplanar overlapping triangles\", \"measures\": \"degenerate\"}");
    return finish(w, "degenerate");
}

/* A large terrain for memory and load-time measurements (not bundled): an
 * N x N grid of shared vertices over a gentle height field, 2 (N-1)^2
 * triangles; N = 2237 gives 10 million. */
static int big_grid(long n, const char *name)
{
    if (n < 2 || n > 65535) {
        fprintf(stderr, "ssaoval-gen-scenes: --grid: N must be in 2..65535\n");
        return 1;
    }
    scene_mesh m = {0};
    m.vertex_count = m.vertex_cap = (uint32_t)(n * n);
    m.index_count = m.index_cap = (uint32_t)((n - 1) * (n - 1) * 6);
    m.positions = malloc((size_t)m.vertex_cap * 3 * sizeof(float));
    m.normals = malloc((size_t)m.vertex_cap * 3 * sizeof(float));
    m.indices = malloc((size_t)m.index_cap * sizeof(uint32_t));
    if (!m.positions || !m.normals || !m.indices) {
        fprintf(stderr, "ssaoval-gen-scenes: out of memory\n");
        scene_mesh_free(&m);
        return 1;
    }
    double step = 100.0 / (double)(n - 1);
    for (long j = 0; j < n; j++)
        for (long i = 0; i < n; i++) {
            float *p = &m.positions[(size_t)(j * n + i) * 3], *q = &m.normals[(size_t)(j * n + i) * 3];
            double x = i * step - 50, z = j * step - 50;
            p[0] = (float)x, p[1] = (float)(0.5 * sin(0.3 * x) * cos(0.2 * z)), p[2] = (float)z;
            q[0] = 0, q[1] = 1, q[2] = 0;
        }
    size_t k = 0;
    for (long j = 0; j + 1 < n; j++)
        for (long i = 0; i + 1 < n; i++) {
            uint32_t a = (uint32_t)(j * n + i), b = a + 1, c = a + (uint32_t)n, d = c + 1;
            uint32_t tri[6] = {a, c, b, b, c, d};
            memcpy(&m.indices[k], tri, sizeof tri);
            k += 6;
        }
    scene_writer *w = scene_writer_create();
    add_mesh(w, "terrain", &m, grey, NULL, 1, 1);
    scene_writer_camera(w, "main", (double[]){0, 20, 60}, (double[]){0, 0, 0}, 60, 0.1, 500);
    scene_writer_extras(w, "{\"ao_radius\": 1.0, \"description\": \"a large terrain grid for "
                           "memory measurements\"}");
    return finish(w, name);
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "--grid") == 0) {
        out_dir = argv[3];
        return big_grid(atol(argv[2]), "big_grid") ? 1 : 0;
    }
    if (argc != 2) {
        fprintf(stderr, "usage: ssaoval-gen-scenes OUT_DIR | --grid N OUT_DIR\n");
        return 2;
    }
    out_dir = argv[1];
    int rc = 0;
    rc |= corner();
    rc |= sphere_plane();
    rc |= plates();
    rc |= room("room", 1.0, 0.0);
    rc |= room("room_1e-3", 1e-3, 0.0);
    rc |= room("room_1e3", 1e3, 0.0);
    rc |= room("room_far", 1.0, 1e6);
    rc |= trees();
    rc |= open_plane();
    rc |= thin_walls();
    rc |= degenerate();
    return rc ? 1 : 0;
}
