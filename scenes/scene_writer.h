/* scene_writer: builds a small glTF 2.0 file from meshes, nodes and cameras.
 *
 * Used by the scene generator (the bundled scenes) and by the tests, which
 * write their own small valid and broken files. Plain C: JSON through cJSON,
 * geometry in one binary buffer, written as an external .bin beside the
 * .gltf or embedded as a base64 data URI. Output is deterministic: the same
 * calls give the same bytes.
 *
 * Ownership: scene_writer_create() / scene_writer_destroy(); the writer copies
 * every array it is given.
 */
#ifndef SCENE_WRITER_H
#define SCENE_WRITER_H

#include <stdint.h>

#include "ao_error.h"

typedef struct scene_writer scene_writer;

/* A growable triangle mesh to fill with the shape helpers below. */
typedef struct scene_mesh {
    float *positions; /* 3 per vertex */
    float *normals;   /* 3 per vertex */
    uint32_t *indices;
    uint32_t vertex_count, index_count;
    uint32_t vertex_cap, index_cap;
} scene_mesh;

void scene_mesh_free(scene_mesh *m);
/* A quad centred at c spanned by half-axes u and v; its normal is u x v. */
void scene_mesh_quad(scene_mesh *m, const double c[3], const double u[3], const double v[3]);
/* An axis-aligned box; inward = 1 puts the normals inside (a room). */
void scene_mesh_box(scene_mesh *m, const double lo[3], const double hi[3], int inward);
/* A UV sphere with `slices` around and `stacks` from pole to pole. */
void scene_mesh_sphere(scene_mesh *m, const double c[3], double r, int slices, int stacks);
/* A cone (base centre, radius, height along +y), closed at its base. */
void scene_mesh_cone(scene_mesh *m, const double base[3], double r, double h, int slices);
/* A raw triangle, normal from its winding (zero-area allowed). */
void scene_mesh_triangle(scene_mesh *m, const double a[3], const double b[3], const double c[3]);

scene_writer *scene_writer_create(void);
void scene_writer_destroy(scene_writer *w);

/* Adds a mesh with one primitive; returns its index. colour may be NULL. */
int scene_writer_mesh(scene_writer *w, const char *name, const scene_mesh *m,
                      const float colour[3]);
/* An alpha-masked material for scene_writer_mesh_masked (zero = default). */
typedef struct scene_writer_mask {
    const char *alpha_mode; /* NULL = "MASK"; "BLEND"; "OPAQUE" (the same file, uncut) */
    double cutoff;          /* 0 = 0.5 (not written) */
    double factor;          /* baseColorFactor's alpha; 0 = 1 */
    const char *image_uri;  /* the texture, relative to the .gltf; NULL = none */
    int wrap;               /* sampler wrapS and wrapT (GL enum); 0 = REPEAT */
    const float *uvs;       /* TEXCOORD_0, 2 per vertex of the mesh (with image_uri) */
} scene_writer_mask;
/* As scene_writer_mesh, with an alpha-masked material. */
int scene_writer_mesh_masked(scene_writer *w, const char *name, const scene_mesh *m,
                             const float colour[3], const scene_writer_mask *mask);
/* Adds a root node instancing `mesh` at a translation and uniform scale.
 * ssao = 0 writes extras {"ssao": false}. */
int scene_writer_node(scene_writer *w, const char *name, int mesh, const double translation[3],
                      double scale, int ssao);
/* Adds a root node instancing `mesh` with a full 4x4 transform, column-major
 * as glTF's "matrix" (m[12..14] is the translation). */
int scene_writer_node_matrix(scene_writer *w, const char *name, int mesh, const double m[16]);
/* Adds a perspective camera node looking from eye to target (up +y). */
int scene_writer_camera(scene_writer *w, const char *name, const double eye[3],
                        const double target[3], double yfov_deg, double znear, double zfar);
/* Scene extras "ssaoval": a JSON object text, e.g. {"ao_radius": 0.5}. */
int scene_writer_extras(scene_writer *w, const char *json_object);

/* embed = 0: PATH.gltf + PATH's stem .bin beside it; 1: one file, base64. */
int scene_writer_write(scene_writer *w, const char *path, int embed, ao_error *err);

#endif
