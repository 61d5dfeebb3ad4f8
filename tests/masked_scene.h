/* masked_scene: the alpha-mask test scene both renderers' tests use.
 *
 * A floor (y = 0, half-size 20) under a plate (y = 1, x and z in [-4, 4])
 * whose material masks it with an 8x8 checkerboard texture: cell (i, j)
 * covers x in [-4 + i, -3 + i], z in [-4 + j, -3 + j] and is opaque when
 * i + j is even (odd with `invert`). The plate's TEXCOORD_0 runs 0..1 along
 * x and z; its sampler is NEAREST, as both renderers sample masks. The
 * floor's base colour is dark (0.2) and the plate's light (0.8), so that a
 * colour image tells them apart too. */
#ifndef MASKED_SCENE_H
#define MASKED_SCENE_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "image.h"
#include "camera.h"
#include "scene.h"
#include "scene_writer.h"

#define MASKED_CELLS 8
#define MASKED_HALF 4.0
#define MASKED_HEIGHT 1.0

static inline int masked_cell_opaque(int i, int j, int invert)
{
    return ((i + j) % 2 == 0) != (invert != 0);
}

/* Writes DIR/NAME.gltf (and its checker image) and returns its path.
 * alpha_mode: "MASK", "BLEND" or "OPAQUE" (the same file, uncut). */
static inline const char *masked_scene_write(const char *name, const char *alpha_mode, int invert)
{
    static char path[4][512];
    static int slot;
    char *p = path[slot++ % 4];
    const char *dir = check_tmpdir();
    char png[512], uri[128];
    snprintf(uri, sizeof uri, "%s_mask.png", name);
    snprintf(png, sizeof png, "%s/%s", dir, uri);
    unsigned char px[MASKED_CELLS * MASKED_CELLS * 4];
    for (int j = 0; j < MASKED_CELLS; j++)
        for (int i = 0; i < MASKED_CELLS; i++) {
            unsigned char *q = &px[(j * MASKED_CELLS + i) * 4];
            q[0] = q[1] = q[2] = 200;
            q[3] = masked_cell_opaque(i, j, invert) ? 255 : 0;
        }
    ao_error err = {0};
    CHECK(image_write_png8(px, MASKED_CELLS, MASKED_CELLS, 4, png, &err) == 0, "%s", err.msg);

    scene_writer *w = scene_writer_create();
    scene_mesh floor = {0}, plate = {0};
    scene_mesh_quad(&floor, (double[]){0, 0, 0}, (double[]){0, 0, 20}, (double[]){20, 0, 0});
    scene_writer_node(w, "floor", scene_writer_mesh(w, "floor", &floor, (float[]){0.2f, 0.2f, 0.2f}), NULL, 1, 1);
    /* Corners (-1,-1), (1,-1), (1,1), (-1,1) in (u, v): u along x, v along z. */
    scene_mesh_quad(&plate, (double[]){0, MASKED_HEIGHT, 0}, (double[]){MASKED_HALF, 0, 0},
                    (double[]){0, 0, MASKED_HALF});
    static const float uvs[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    scene_writer_mask mk = {.alpha_mode = alpha_mode, .image_uri = uri, .uvs = uvs};
    scene_writer_node(w, "plate", scene_writer_mesh_masked(w, "plate", &plate, NULL, &mk), NULL, 1,
                      1);
    scene_mesh_free(&floor);
    scene_mesh_free(&plate);
    snprintf(p, 512, "%s/%s.gltf", dir, name);
    CHECK(scene_writer_write(w, p, 0, &err) == 0, "%s", err.msg);
    scene_writer_destroy(w);
    return p;
}

/* Over the pixels whose camera ray meets the plate's plane inside the
 * plate, away from cell edges (a ray on an edge may go either way): how
 * many there are (*inside) and how many show the wrong surface in the image's
 * depth channel, the plate where its cell is cut or the floor where it is
 * not (all_opaque: the plate everywhere). The camera looks down from y = 6. */
static inline int masked_scene_wrong(const image *img, const scene *s, const camera *cam, int invert,
                              int all_opaque, int *inside)
{
    const float *depth = image_channel(img, "depth");
    int wrong = 0;
    *inside = 0;
    for (int y = 0; y < cam->height; y++)
        for (int x = 0; x < cam->width; x++) {
            double o[3], dir[3];
            camera_ray(cam, x + 0.5, y + 0.5, o, dir);
            double t = (MASKED_HEIGHT - (o[1] + s->origin[1])) / dir[1];
            double px = o[0] + s->origin[0] + t * dir[0] + MASKED_HALF,
                   pz = o[2] + s->origin[2] + t * dir[2] + MASKED_HALF;
            if (px <= 0 || pz <= 0 || px >= MASKED_CELLS || pz >= MASKED_CELLS)
                continue;
            double fx = px - floor(px), fz = pz - floor(pz);
            if (fmin(fmin(fx, 1 - fx), fmin(fz, 1 - fz)) < 1e-3)
                continue;
            (*inside)++;
            /* The plate lies 5 below the camera, the floor 6. */
            int on_plate = depth[(size_t)y * cam->width + x] < 5.5f;
            wrong += on_plate != (all_opaque || masked_cell_opaque((int)px, (int)pz, invert));
        }
    return wrong;
}

#endif
