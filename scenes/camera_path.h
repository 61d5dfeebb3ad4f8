/* camera_path: a camera that moves: keyframes of a pose (look_from,
 * look_at, up, yfov) at times, sampled at frames of a rate (scenes/README.md,
 * "Camera paths"). The same path gives the same frames' cameras, bit for
 * bit. */
#ifndef CAMERA_PATH_H
#define CAMERA_PATH_H

#include "ao_error.h"
#include <cjson/cJSON.h>
#include "scene.h"

enum { CAMERA_PATH_MAX_KEYS = 64, CAMERA_PATH_MAX_FRAMES = 1000 };

typedef enum camera_path_interp {
    CAMERA_PATH_LINEAR = 0,     /* positions and yfov piecewise linear */
    CAMERA_PATH_CATMULL_ROM     /* positions by uniform Catmull-Rom, yfov linear */
} camera_path_interp;

typedef struct camera_key {
    double t;                          /* seconds, increasing */
    double look_from[3], look_at[3];
    double up[3];                      /* 0,0,0 -> 0,1,0 */
    double yfov_deg;                   /* 0 -> 60 */
} camera_key;

typedef struct camera_path {
    camera_key keys[CAMERA_PATH_MAX_KEYS];
    int key_count;               /* 0 for a glTF camera's animation: */
    /* {"camera": INDEX|"NAME", "animation": A}: the scene's camera (its
     * index among the scene's cameras, or its name) as animation A moves
     * it, sampled at each frame's time (scene_load_desc.anim_*). */
    int gltf;
    int gltf_camera;             /* -1: by name */
    char gltf_camera_name[64];
    int gltf_animation;
    int frames;                        /* frame k is at time keys[0].t + k / fps */
    double fps;
    camera_path_interp interp;
} camera_path;

/* Reads {"keyframes": [{"t", "look_from", "look_at", "up", "yfov"}, ...],
 * "frames": N, "fps": F, "interpolation": "linear"|"catmull-rom"}, or
 * {"camera": INDEX|"NAME", "animation": A, "frames": N, "fps": F}: every
 * problem at once (ao_error_add), "FILE: WHERE.KEY: ...". Returns 0 when it
 * is a path. */
int camera_path_read(const cJSON *o, const char *file, const char *where, camera_path *out, ao_error *err);

/* Frame k's time, seconds: keys[0].t (0 for a glTF animation) + k / fps. */
double camera_path_time(const camera_path *p, int k);

/* Frame k's pose (k in [0, frames)) of a keyframed path: a camera desc of
 * size w x h for scene_make_camera. Past the last keyframe the path holds
 * still. */
void camera_path_frame(const camera_path *p, int k, int w, int h, scene_camera_desc *out);

/* Every frame's camera desc (out: path->frames of them), w x h: a
 * keyframed path's poses, or the scene's camera as the path's animation
 * moves it (the scene loaded again with scene_load_desc.anim_*). */
int camera_path_descs(const camera_path *p, const char *scene_path, int w, int h, scene_camera_desc *out,
                      ao_error *err);

#endif
