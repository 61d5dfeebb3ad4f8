/* sweep_scene: what the runner holds of one view while its points are
 * drawn (its scene, camera and reference), and the proof a cache entry
 * carries. Private to runner/. */
#ifndef SWEEP_SCENE_H
#define SWEEP_SCENE_H

#include <stdint.h>

#include "camera.h"
#include "image.h"
#include "rtao.h"
#include "scene.h"
#include "sweep.h"

typedef struct scene_ctx {
    scene *s;
    camera cam;
    image *ref;
    rtao_desc rd;
    char ref_path[1400];
    char cache[1200];
    uint64_t scene_hash; /* scene bytes and camera */
    /* A path view: every frame's camera and reference (the last frame's
     * is cam and ref), and which samples each reference drew. */
    int frames;          /* 0: a still view */
    double t0, fps;      /* frame k is at time t0 + k / fps (a command's {time}) */
    camera *cams;
    image **frame_refs;
    unsigned long long *frame_samples;
} scene_ctx;

/* A cache entry proves itself: the key it records, the scene's content
 * hash and the checksum of its pixels must be the ones its name promises
 * (a file copied over another's name, a stale entry, a hash collision is
 * rendered again). */
int sweep_cache_entry_is(const image *entry, const char *key, const scene *s);
/* The entry at path if it is there and proves itself (sweep_cache_entry_is);
 * else NULL, counting in *refused (may be NULL) one that is there but not
 * this key's. */
image *sweep_cache_read(const char *path, const char *key, const scene *s, int *refused);
/* Writes a cache entry with its key and the checksum of its pixels. */
int sweep_cache_write(image *entry, const char *key, const char *path, ao_error *err);

struct sweep_run_desc;
struct sweep_run_stats;
/* Loads view si's scene and camera, and finds its reference in the cache
 * or renders it (checking the view sees enough surface). */
int sweep_scene_open(const sweep_plan *p, int si, const char *cache, scene_ctx *c,
                     const struct sweep_run_desc *d, struct sweep_run_stats *stats, ao_error *err);
void sweep_scene_close(scene_ctx *c);

/* Scores a point's image against the view's reference and writes it: its
 * PNGs, EXR and JSON, all or none (sweep_point.c). A path view's point
 * brings its frames (frames[c->frames - 1] is img): its row's "motion",
 * and for the first seed of a setting its frames and their references'
 * (ID.frames.exr, SWEEP_FRAMES_SUFFIX: what the report plays). */
int sweep_point_finish(const sweep_plan *p, const sweep_point *q, const scene_ctx *c, image *img,
                       image *const *frames, const char *dir, ao_error *err);

#endif
