/* scene: triangles in world space, per entity, with cameras and the defaults
 * a bundled scene declares.
 *
 * What it does: loads .gltf (external or embedded base64 buffers) and .glb
 * through tinygltf (scene_gltf.cpp is the only file that includes it),
 * applies the node hierarchy, turns TRIANGLES / TRIANGLE_STRIP /
 * TRIANGLE_FAN primitives (indexed or not, any index type) into one indexed
 * triangle list, and validates every accessor it reads.
 * Alpha masks: materials with alphaMode MASK (or BLEND, treated as MASK at
 * 0.5) cut their triangles where baseColorFactor's alpha times the alpha of
 * baseColorTexture (through TEXCOORD_n) is below alphaCutoff. Both renderers
 * must cut the same geometry, so the mask is sampled one way for both
 * (scene_mask_keeps): the nearest texel, no mipmaps, the sampler's wrap
 * modes; the sampler's filters and vertex colours' alpha are ignored.
 * What it does not: colour textures, skins, morph targets, animation, sparse
 * accessors, KHR_texture_transform (those are errors, not silent skips).
 *
 * Precision: positions are stored as float relative to scene.origin (the
 * centre of the bounds, kept in double), so a room 1e6 from the world origin
 * keeps its full float precision. Everything downstream works in these
 * scene-relative coordinates.
 *
 * Ownership: scene_load() returns a scene the caller frees with
 * scene_destroy(); every array in it belongs to the scene.
 */
#ifndef SCENE_H
#define SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "ao_error.h"
#include "camera.h"

typedef struct scene_entity {
    char name[64];
    int node;                 /* glTF node index */
    int mesh;                 /* glTF mesh index */
    int ssao;                 /* 1 = SSAO enabled (node extras "ssao", inherited, default 1) */
    uint32_t first_triangle;  /* triangles [first, first + count) belong to it */
    uint32_t triangle_count;
    float base_color[3];      /* pbrMetallicRoughness.baseColorFactor (materials only) */
} scene_entity;

/* An alpha mask: the alpha of one material's baseColorTexture (or 1x1 of
 * 255 where it has none), times `factor`, kept where >= cutoff. */
typedef enum { SCENE_WRAP_REPEAT, SCENE_WRAP_CLAMP, SCENE_WRAP_MIRROR } scene_wrap;
typedef struct scene_mask {
    int material;             /* glTF material index */
    int width, height;        /* texels */
    uint8_t *alpha;           /* width * height; row 0 is the image's top (v = 0) */
    float factor;             /* baseColorFactor[3] */
    float cutoff;             /* alphaCutoff (0.5 by default and for BLEND) */
    scene_wrap wrap_s, wrap_t;
} scene_mask;

typedef struct scene_camera {
    char name[64];
    double yfov;              /* radians */
    double aspect;            /* 0 = not declared */
    double znear;
    double zfar;              /* 0 = infinite (not declared) */
    double eye[3];            /* relative to scene.origin */
    double forward[3], up[3]; /* from the node's world transform */
} scene_camera;

/* Declared in the glTF scene's extras: {"ssaoval": {...}}. */
typedef struct scene_defaults {
    int has_ao_radius;
    double ao_radius;         /* world units */
    char params[256];         /* meaningful sweep parameters, comma-separated; "" = all */
    char metrics[256];        /* meaningful metrics, comma-separated; "" = all */
    char measures[64];        /* e.g. "false_occlusion": what the scene is for */
    char description[256];
} scene_defaults;

typedef struct scene {
    double origin[3];         /* world position that positions are relative to */
    float *positions;         /* 3 per vertex, relative to origin (+1 float of padding) */
    float *normals;           /* 3 per vertex, world; NULL unless asked for */
    uint32_t *indices;        /* 3 per triangle */
    uint32_t vertex_count;
    uint32_t triangle_count;
    scene_entity *entities;
    uint32_t entity_count;
    scene_camera *cameras;
    uint32_t camera_count;
    double bounds_min[3], bounds_max[3]; /* world */
    uint32_t degenerate_count;   /* zero-area triangles, kept as the file has them */
    uint32_t skipped_primitives; /* points and lines */
    uint32_t skipped_cameras;    /* orthographic */
    scene_defaults defaults;
    /* Alpha-masked triangles (all NULL / 0 when the scene has none). */
    float *uvs;                  /* 2 per vertex: the mask's TEXCOORD_n */
    int32_t *triangle_mask;      /* per triangle: index into masks, -1 = opaque */
    scene_mask *masks;
    uint32_t mask_count;
    uint32_t masked_triangles;
    double draco_position_step;  /* Draco-compressed meshes: the largest quantisation step of
                                  * their positions (local units; 0 = none): each coordinate
                                  * is within half a step of what was encoded */
    uint64_t content_hash;       /* FNV-1a 64 of the file and every external buffer and
                                  * image it names: what outputs record and caches key on */
    /* With scene_load_desc.anim_count: per time, the asked camera's world
     * eye, forward and up (9 doubles; world coordinates, not relative to
     * origin); NULL when the scene has no such camera (or none was asked). */
    double *camera_poses;
    int camera_pose_count;       /* the times */
    int camera_pose_index;       /* which of cameras they are */
} scene;

/* What to load beyond positions and indices (zero = the minimum). */
typedef struct scene_load_desc {
    int normals;   /* vertex normals (the Phong composite) */
    int materials; /* base colours (the Phong composite) */
    /* Files named by a uri (buffers, images) may lie outside the scene's
     * folder. Off by default: a scene from someone else, rendered in CI,
     * must not read /etc/passwd or a user's keys into a buffer (and a
     * recorded scene hash must not depend on files no one sent). Also
     * on when SSAOVAL_ALLOW_OUTSIDE_FILES=1 (ssaoval --allow-outside-files). */
    int allow_outside;
    /* A camera animation to sample (anim_count > 0): animation `animation`
     * of the file at anim_count times (seconds, at most
     * SCENE_MAX_ANIM_TIMES), the world pose of one camera at each into
     * scene.camera_poses (the node hierarchy included; LINEAR, STEP and
     * CUBICSPLINE as glTF 2.0 defines them, rotations by slerp): camera
     * anim_camera of the scene's cameras, or with anim_camera -1 the first
     * named anim_camera_name. */
    int animation;
    const double *anim_times;
    int anim_count;
    int anim_camera;
    const char *anim_camera_name;
} scene_load_desc;
#define SCENE_MAX_ANIM_TIMES 100000

/* An alpha mask's texture is decoded whole, as RGBA: at most this many
 * texels a side (256 MiB), checked in the file's header before decoding. */
#define SCENE_MAX_MASK_SIDE 8192

scene *scene_load(const char *path, const scene_load_desc *desc, ao_error *err);
void scene_destroy(scene *s);

/* FNV-1a 64 of a file's bytes, continuing from h (SCENE_HASH_SEED to
 * start); a file that cannot be read leaves h as it was, but for a marker. */
#define SCENE_HASH_SEED 0xcbf29ce484222325ull
uint64_t scene_hash_file(uint64_t h, const char *path);
/* FNV-1a 64 of bytes, continuing from h. */
uint64_t scene_hash_bytes(uint64_t h, const void *data, size_t n);

/* What both renderers represent: every coordinate relative to the scene's
 * centre within SCENE_MAX_COORD (float: seven digits, squares far inside
 * its range, and Embree's asserts far away), and the deepest surface (the
 * bounds' farthest corner, up to far) within SCENE_MAX_DEPTH_RATIO times
 * near (SSAO's depth buffer; the largest ratio the stability cases show
 * resolving). scene_make_camera checks them; beyond
 * them a command is refused (exit 2), never scored. */
#define SCENE_MAX_COORD 1e9
#define SCENE_MAX_DEPTH_RATIO 1e6
/* The one table of camera and radius limits, for a flag and a sweep key
 * alike (cli/cli_common.c, reports/sweep_plan.c, scene_make_camera,
 * ssao_desc_check): yfov in (0, SCENE_MAX_YFOV_DEG) degrees, near and far
 * positive and finite, a radius in (0, SCENE_MAX_RADIUS]; sizes 1 to
 * IMAGE_MAX_SIDE (image.h). */
#define SCENE_MAX_YFOV_DEG 180.0
#define SCENE_MAX_RADIUS SCENE_MAX_COORD
int scene_check_range(const scene *s, const camera *cam, ao_error *err);

/* The camera in world coordinates (the scene's origin added back), as every
 * output records it: "size=WxH eye=X,Y,Z forward=... up=... yfov_deg=...
 * near=... far=...". */
void scene_describe_camera(const scene *s, const camera *cam, char *buf, int size);
/* The camera flags that make the same camera again on this scene:
 * "--look-from X,Y,Z --look-at X,Y,Z --up X,Y,Z --yfov D --near N --far F
 * --size WxH". */
void scene_camera_flags(const scene *s, const camera *cam, char *buf, int size);
/* Both into an image's metadata (ssaoval.camera, ssaoval.camera_flags), as
 * every renderer's image records them: compare and reproduce join on them. */
struct image;
void scene_camera_meta(const scene *s, const camera *cam, struct image *img);

/* Whether triangle `tri` is there at barycentrics (b1, b2) (the weights of
 * its second and third vertices, Embree's u and v): 1 for opaque triangles,
 * else the mask's test at the interpolated texture coordinate. */
int scene_mask_keeps(const scene *s, uint32_t tri, float b1, float b2);
/* The texel of a mask at (u, v), as OpenGL's GL_NEAREST picks it. */
int scene_mask_texel(const scene_mask *m, float u, float v);

/* Triangles of SSAO-enabled entities. */
uint32_t scene_ssao_triangle_count(const scene *s);
/* Those triangles, in entity order, into tri (scene_ssao_triangle_count of
 * them), and the entity of each into entity when it is not NULL. */
void scene_ssao_triangles(const scene *s, uint32_t *tri, uint32_t *entity);

/* Camera selection, identical for every subcommand (see cli flags). */
typedef struct scene_camera_desc {
    const char *camera;        /* --camera NAME|INDEX; NULL = the scene's first */
    int has_look;              /* --look-from/--look-at given */
    double look_from[3], look_at[3];
    int has_up;
    double up[3];              /* 0 -> 0,1,0 */
    double yfov_deg;           /* 0 -> 60 (look-from, auto) */
    int auto_camera;           /* --auto-camera */
    int width, height;         /* 0 -> 640x360 */
    double znear, zfar;        /* 0 -> the camera's, else from the bounds */
} scene_camera_desc;

/* Resolves the desc against the scene into a camera. Sets *used_auto when the
 * scene had no camera and the auto camera was used instead. */
int scene_make_camera(const scene *s, const scene_camera_desc *desc, camera *cam,
                      int *used_auto, ao_error *err);

#endif
