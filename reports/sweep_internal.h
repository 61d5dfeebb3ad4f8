/* sweep_internal: what the files of a sweep's plan share (sweep_points.c,
 * sweep_scenes.c, sweep_own.c, sweep_load.c, sweep_plan.c); not for use
 * outside reports/. */
#ifndef SWEEP_INTERNAL_H
#define SWEEP_INTERNAL_H

#include <cjson/cJSON.h>
#include <stdint.h>

#include "ao_error.h"
#include "sweep.h"

#define MAX_VALUES 32

typedef struct axis {
    const char *key;
    double v[MAX_VALUES];
    int n;
    int in_grid;
} axis;

/* A method's axes: what every method has, a user shader's kernel, then
 * the point's params[] (a built-in method's settings, by its table; a
 * renderer's own parameters). */
enum { AX_RADIUS, AX_NOISE, AX_BLUR, AX_KERNEL, AX_ACCUM, AX_NPF, AX_PARAM,
       AX_ALL = AX_PARAM + SWEEP_MAX_PARAMS };
/* The axes only a path view's points vary (accumulate, noise_per_frame):
 * a still frame has no last frame to blend, no next tile to draw. */
#define AX_MOTION(a) ((a) == AX_ACCUM || (a) == AX_NPF)
/* What a plan's methods are while it is read: the built-in estimators
 * (0 .. SSAO_METHOD_COUNT - 1), then the sweep's own renderers. */
#define KM_COUNT (SSAO_METHOD_COUNT + SWEEP_MAX_RENDERERS)
_Static_assert(SSAO_METHOD_MAX_PARAMS <= SWEEP_MAX_PARAMS, "a method's settings fit params[]");

/* The plan's points while they are made: their array's room, and a hash
 * set of (scene, settings, seed) so that each new point is checked against
 * the others in constant time (a sweep of a million points plans in
 * seconds, not hours), and the most points the plan may hold. */
typedef struct point_set {
    int cap;
    int *slots;    /* index + 1 into plan->points; 0 = empty */
    size_t nslots; /* a power of two, at least twice the points */
    int max_points;
    int over;      /* a point past max_points was refused */
} point_set;

/* ---- sweep_points.c ---- */
/* One list of values of axis a of method km (`block` names where it is). */
void sweep_read_axis(const sweep_plan *p, const cJSON *v, int km, int a, const char *block,
                     const char *file, axis *ax, ao_error *err);
int sweep_has_axis(const sweep_plan *p, int km, int a);
/* The table setting of axis a of built-in method km, or NULL. */
const ssao_param *sweep_method_param(int km, int a);
const char *sweep_axis_key(const sweep_plan *p, int km, int a);
double sweep_design_value(const sweep_plan *p, int km, int a);
/* Every method's points of scene si; 0 when memory runs out or past the
 * plan's limit (cap->over). */
int sweep_expand_scene(sweep_plan *p, point_set *cap, int si, axis axes[][AX_ALL],
                       const sweep_scene *sd);

/* ---- sweep_scenes.c ---- */
void sweep_dir_of(const char *path, char *out, size_t size);
/* "screen_space": {"thickness": ["inf", 0.05], "guard_band": [0, 10],
 * "layers": [1, 2]} (each a list or one value; true: the defaults) into
 * ss; problems added to e, naming file and where. */
void sweep_read_screen_space(const cJSON *v, rtao_ss_desc *ss, const char *file,
                             const char *where, ao_error *e);
/* The same object for plan.json. */
cJSON *sweep_screen_space_json(const rtao_ss_desc *ss);
int sweep_read_size(const cJSON *v, const char *file, const char *where, int *w, int *h,
                    ao_error *err);
void sweep_read_scene(sweep_plan *p, const cJSON *s, int i, const char *file, const char *base,
                      int width, int height, ao_error *e);
int sweep_describe_scene(sweep_plan *p, int si, ao_error *all);

/* ---- sweep_own.c ---- */
int sweep_is_identifier(const char *s);
const cJSON *sweep_renderer_params(const cJSON *block);
void sweep_read_own_renderers(sweep_plan *p, const cJSON *custom, const cJSON *cmds,
                              const char *base, const char *file, const cJSON **blocks,
                              ao_error *e);
void sweep_read_renderer_converged(sweep_renderer *r, const cJSON *b, const axis *ax,
                                   const char *file, const char *where, ao_error *e);

/* ---- sweep_plan.c ---- */
/* A plan's values in the domains the planner gives them, its names safe
 * as folder names. */
int sweep_check_plan(const sweep_plan *p, const char *path, ao_error *err);

#endif
