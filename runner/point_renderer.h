/* point_renderer: what draws a sweep's point, behind one interface.
 *
 * A point is drawn by the built-in renderer with a method of
 * ssao/ssao_method.h, by the built-in renderer with a user's AO shader
 * ("ssao.custom"), or by a command ("renderers"). Each is an entry of
 * operations (point_renderer_gl.c, point_renderer_command.c), found by
 * point_renderer_of(); the sweep loop (sweep_run.c) calls them and asks
 * nothing of what is behind them.
 *
 * Words: a *method* is an AO estimator (ssao_method.h); a *renderer* is
 * what draws a point's image (one of these entries); the GL object that
 * draws is an ssao_renderer, of which a point_renderers keeps one per
 * pipeline shape while a scene's points are drawn.
 */
#ifndef POINT_RENDERER_H
#define POINT_RENDERER_H

#include <cjson/cJSON.h>

#include "ao_error.h"
#include "image.h"
#include "ssao.h"
#include "sweep.h"
#include "sweep_scene.h"

/* The renderers of one scene's points while a batch is drawn: the GL
 * renderers kept across points (their shaders compile once per scene),
 * the scene, its reference, and the sweep's folder. */
#define POINT_RENDERER_SLOTS (8 * (SSAO_METHOD_COUNT + SWEEP_MAX_RENDERERS))
typedef struct point_renderers {
    const sweep_plan *p;
    const scene_ctx *c;
    const char *dir;
    /* By method (or user shader), Phong composite or not, blur or not,
     * accumulation or not: the others are retuned (ssao_renderer_retune). */
    ssao_renderer *slot[POINT_RENDERER_SLOTS];
} point_renderers;
point_renderers *point_renderers_open(const sweep_plan *p, const scene_ctx *c, const char *dir);
void point_renderers_close(point_renderers *rs);

typedef struct point_renderer {
    const char *kind; /* "method", "shader", "command" (a sweep's own is named so in a
                       * result's settings.renderer) */
    int runs_program; /* it runs a program of the user's (the sweep needs consent) */
    /* Draws q once: its image, *timed when its time counts (not a converged
     * twin), that run's time in *first (the first of its rounds). */
    image *(*render)(point_renderers *rs, const sweep_point *q, int *timed, ssao_frame_time *first,
                     ao_error *err);
    /* A path view's point: every frame in order, frames[k] drawn from the
     * view's c->cams[k] (the last is its image); *timed and *first as
     * render's, of the last frame. */
    int (*render_path)(point_renderers *rs, const sweep_point *q, image **frames, int *timed,
                       ssao_frame_time *first, ao_error *err);
    /* One more timed round of q (after render or render_path). */
    int (*time_round)(point_renderers *rs, const sweep_point *q, ssao_frame_time *t, ao_error *err);
    /* How many of the plan's `rounds` q is timed in. */
    int (*rounds)(const sweep_plan *p, const sweep_point *q, int rounds);
    /* q's n rounds into its image's header (ssao_timing_write). */
    void (*record_timing)(point_renderers *rs, const sweep_point *q, const ssao_frame_time *frames,
                          int n, const char *order, image *img);
    /* How the image says it is made again: render's flags, or the sweep. */
    void (*record_provenance)(const sweep_plan *p, const sweep_point *q, image *img);
    /* A result's "settings": the method's or the renderer's, by name. */
    cJSON *(*settings)(const sweep_plan *p, const sweep_point *q);
    /* Whether its image has its own mask and depth (a command's takes the
     * reference's: what it hit is not known; reports/README.md). */
    int own_mask;
} point_renderer;

/* The renderer of a point (never NULL for a point of the plan). */
const point_renderer *point_renderer_of(const sweep_plan *p, const sweep_point *q);

/* The entries (point_renderer_gl.c, point_renderer_command.c). */
extern const point_renderer POINT_RENDERER_METHOD, POINT_RENDERER_SHADER, POINT_RENDERER_COMMAND;

/* A sweep's own renderer's settings (its name, radius, parameters; a
 * shader's kernel, noise and blur too). */
cJSON *point_renderer_own_settings(const sweep_plan *p, const sweep_point *q, int shader);

/* A path view's point's motion settings into a result's "settings"
 * (accumulate, "off" or its weight; noise_per_frame); nothing elsewhere. */
void point_motion_settings(const sweep_plan *p, const sweep_point *q, cJSON *s);

/* The converged twin of q from the cache, or NULL (path and key get the
 * entry's; *refused counts an entry that did not prove itself). */
#define POINT_CONV_KEY_SIZE 512
image *point_converged_cached(const sweep_plan *p, const sweep_point *q, const scene_ctx *c,
                              char *path, size_t size, char key[POINT_CONV_KEY_SIZE], int *refused);

#endif
