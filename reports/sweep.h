/* sweep: error against run time for every SSAO setting, on many scenes.
 *
 * The plain-C half of a sweep (no GL, no Embree): a sweep file (JSON,
 * reports/README.md) names scenes and lists of settings; sweep_load()
 * expands it into a plan of points, deterministic in order, and plan.json
 * keeps it beside the results. runner/sweep_run.h renders the points;
 * sweep_collect() turns the finished points into DIR/results.json and .csv,
 * with each setting's distance from the converged SSAO (a very large kernel,
 * no rotation, no blur) beside the converged SSAO's own error: sampling
 * error and the method's bias, apart. sweep_merge() joins shard folders.
 *
 * Ownership: a plan belongs to whoever loaded it (sweep_plan_destroy).
 */
#ifndef SWEEP_H
#define SWEEP_H

#include <stddef.h>
#include <stdint.h>

#include "ao_error.h"
#include "image.h"
#include "metric.h"
#include "metric_motion.h"
#include "rtao_desc.h"
#include "scene.h"
#include "ssao_desc.h"

/* A sweep file that has no "ssao" block takes the default sweep's:
 * reports/sweeps/default.json's, compiled in (sweep_load.c). */

/* A sweep's own renderers (reports/README.md, "Your own AO"): a user AO
 * shader run by the built-in renderer ("ssao.custom"), or a command that
 * draws the AO image itself ("renderers"). Each has its parameters (a
 * shader's uniforms, a command's placeholders), swept as axes. */
#define SWEEP_MAX_RENDERERS 8
#define SWEEP_MAX_PARAMS 8
#define SWEEP_MAX_ARGS 48
#define SWEEP_NAME_MAX 32
/* A command's time per point unless its "timeout" says another (seconds):
 * past it, its process group is killed and the sweep stops (exit 1). */
#define SWEEP_COMMAND_TIMEOUT 600
/* The placeholders a command's words and output may use besides its own
 * parameters ({NAME}); reports/README.md says what each is. */
#define SWEEP_PLACEHOLDERS                                                                 \
    "scene", "out", "camera", "width", "height", "look_from", "look_at", "up", "yfov",     \
        "yfov_deg", "near", "far", "view_matrix", "proj_matrix", "radius", "seed", "point",    \
        "frame", "time"

/* A sweep without "ssao.seed" renders every setting whose image depends
 * on the seed this many times (seeds 1 to 4): the seed's spread is 100 to
 * 1000 times the reference's noise on a mean error (reports/README.md,
 * "Seeds"), and four resolve it (the mean's standard error half of one
 * seed's) within the main job's time. */
#define SWEEP_DEFAULT_SEEDS 4
/* A sweep without an explicit ssao.seed races its seeds (reports/README.md,
 * "Racing"): each setting the seed decides gets up to SWEEP_RACE_CAP, the
 * first one first, and a further one only while a verdict can still change
 * with it (sweep_race). */
#define SWEEP_RACE_CAP 8
#define SWEEP_RACE_SIGMAS 3.0
#define SWEEP_RACE_TIE 0.03  /* two errors within 3% of each other, told to that: a tie */
#define SWEEP_RACE_PRIOR 2.0 /* the typical spread counts as two seeds' worth */
#define SWEEP_MAX_SEEDS 16

typedef enum sweep_renderer_kind {
    SWEEP_RENDERER_SHADER = 1,  /* the built-in renderer with the user's AO pass */
    SWEEP_RENDERER_COMMAND = 2  /* an external program, run per point */
} sweep_renderer_kind;

typedef struct sweep_renderer {
    char name[SWEEP_NAME_MAX];   /* what ssao.method lists; ids start with it */
    sweep_renderer_kind kind;
    int param_count;
    char params[SWEEP_MAX_PARAMS][SWEEP_NAME_MAX];
    double defaults[SWEEP_MAX_PARAMS];  /* each parameter's first value */
    int has_converged;           /* "converged": the method's own error apart */
    double converged[SWEEP_MAX_PARAMS]; /* the converged setting's values */
    unsigned converged_given;    /* bit k: "converged" names params[k] (a sample count the
                                  * twin sets); the others a twin holds at its point's value */
    int converged_kernel;        /* a shader's: u_kernel_size there (0: its default) */
    /* Shader: */
    char pipe[1024];             /* its pipe file (absolute); "" = the built-in pipe */
    char fragment[1024];         /* the ao pass's fragment (absolute); "" = the pipe's */
    /* Command (runner/external.h): */
    int argc;
    char argv[SWEEP_MAX_ARGS][512]; /* with {placeholders}; argv[0] found on PATH or
                                     * relative to the sweep file */
    char output[512];            /* the image it writes: "{out}.exr" */
    char channel[32];            /* the AO channel of that image */
    char depth[32];              /* its channel of each pixel's first surface's view depth
                                  * ("Z"; "" = none: scored on the reference's mask) */
    int decode_srgb;             /* "decode": "srgb" (else linear) */
    char timing[64];             /* "wall", "cpu" (its CPU time), "header:KEY" or "json:KEY" */
    double timeout;              /* seconds per run */
    int repeat;                  /* runs per point, interleaved (0: ssao.repeat) */
    /* What draws its pixels, hashed (hex): the shader and pipe files, or
     * the command's words and every file they name. An edited shader or
     * script is another renderer: never taken from a cache or a resume. */
    char source_hash[20];
} sweep_renderer;

typedef struct sweep_point {
    int scene;           /* index into plan->scenes */
    char id[160];        /* file-name-safe, unique within its scene */
    int renderer;        /* 0: the built-in renderer's `method`; k: plan->renderers[k - 1] */
    ssao_method method;  /* the built-in renderer's estimator (a user shader runs as ssao) */
    /* Renderer 0: the method's settings in its table's order (ssao_method.h:
     * SSAO_METHODS[method].param); a renderer of the sweep's own: its
     * parameters, in its order. */
    double params[SWEEP_MAX_PARAMS];
    int converged;       /* the method's converged twin of this radius */
    int is_default;      /* the design's defaults */
    int kernel;          /* a user shader's hemisphere kernel (u_kernel_size); else 0 */
    double radius_scale; /* times the scene's ao_radius */
    double radius;       /* world units */
    int noise, blur;     /* -1 = off */
    uint32_t seed;       /* kernel and noise; one of plan->seeds */
    int first_seed;      /* seed == plan->seeds[0]: the point that speaks for its settings */
    /* In motion (a path view's points only; 0 elsewhere, and off in the
     * design): the TAA resolve's weight of this frame (ssao_desc.accumulate;
     * 0: off), and the rotation tile drawn anew each frame. */
    double accumulate;
    int noise_per_frame;
    /* A raced plan: a gate selects this setting (sweep --gate), so it gets
     * every seed, as the design default does; in plan.json only when set. */
    int race_every;
} sweep_point;

/* A point's numbers as plan.json keeps them (its scene index, id and
 * params aside), in this order: plan.json and the point's record
 * (sweep_point_record) both follow it. */
#define SWEEP_POINT_NUMBERS(X)                                                             \
    X(converged) X(is_default) X(kernel) X(radius_scale) X(radius) X(noise) X(blur)        \
    X(seed) X(first_seed) X(method) X(renderer)
/* plan.json's "format": a plan of another is refused by name (format 1,
 * before the method table, kept each method's settings by field; format 2
 * gave every setting of a method one converged twin, at the defaults). */
#define SWEEP_PLAN_FORMAT 3
/* A path view's point's motion settings: in plan.json and its record only
 * when set (a plan or a record without them has them off, as every plan
 * before paths did). */
#define SWEEP_POINT_MOTION(X) X(accumulate) X(noise_per_frame)

/* A path view's frames' references unless the sweep file says: a
 * standard error of 0.0025 puts the truth's noise on a frame-to-frame
 * difference at 0.0035, under the design's flicker on the room (0.006 to
 * 0.009) and half the fixed tile's without blur. */
#define SWEEP_PATH_STDERR 0.0025
#define SWEEP_PATH_MAX_SPP 4096
#define SWEEP_PATH_STDERR_MAX 0.05 /* the most reference.path_stderr may be */

/* A path view's path, as plan.json keeps it (canonical JSON). */
#define SWEEP_PATH_JSON_MAX 16384

/* One view of one scene: every view of a sweep file's scene is its own
 * sweep_scene (its own reference, rows and images), named SCENE-VIEW. */
typedef struct sweep_scene {
    char name[64];
    char path[1024];     /* absolute */
    char view[64];       /* the view's name; "" when the scene has one default view */
    char where[96];      /* the sweep file's element of this view ("scenes[2].views[1]");
                          * not kept in plan.json */
    char camera[64];     /* a glTF camera name or index; "" = the first (or the pose) */
    char pose[512];      /* "from=X,Y,Z at=X,Y,Z up=X,Y,Z yfov=D near=N far=F" (0: default),
                          * world coordinates, as the CLI's --look-from...; "" = none */
    double radius_given;    /* the sweep file's "radius" (world units); 0 = none */
    double radius_fraction; /* its "radius_fraction" (of the bounding-box diagonal); 0 = none */
    int declared;        /* bits: which of params, metrics, measures, description the
                          * sweep file declared (over the scene's extras) */
    int width, height;
    double ao_radius;    /* the scene's declared radius, else 0.5 */
    char measures[64];   /* what the scene is for (from its extras) */
    char description[256]; /* its extras' description */
    char metrics[256];   /* its meaningful metrics; "" = all */
    char params[256];    /* its meaningful parameters; "" = all */
    char methods[256];   /* the methods swept here (of ssao.method and renderers); "" = all */
    char scene_hash[20]; /* content hash of the scene's files (scene.content_hash, hex) */
    char camera_world[512]; /* the resolved camera, world coordinates (scene_describe_camera) */
    /* A path view ({"name", "path": FILE or {...}}, scenes/README.md,
     * "Camera paths"): the path, as canonical JSON; "" for a still view.
     * Its points draw every frame; their image, reference and still
     * metrics are its last frame's (whose pose `pose` holds), and their
     * row's "motion" the path's (metrics/README.md, "In motion"). */
    char path_json[SWEEP_PATH_JSON_MAX];
    int frames;          /* the path's frames; 0 for a still view */
} sweep_scene;

typedef struct sweep_plan {
    char source[1024];   /* the sweep file */
    char description[1024]; /* its "description" (free text, shown by the report) */
    char version[32];    /* of the ssaoval that expanded it */
    char build[24];      /* its build id (build_id.h): resume and merge need the same */
    sweep_scene *scenes;
    int scene_count;
    sweep_point *points; /* grouped by scene, the converged points first */
    int point_count;
    int repeat;          /* timed frames per point (median) */
    ssao_gl_backend gl;  /* "gl": "osmesa" (default) or "egl" */
    int gpu;             /* "gpu": the EGL device, -1 = "surfaceless" */
    uint32_t seed;       /* SSAO kernel and noise: seeds[0] */
    int race;            /* 0: every setting rendered with each seed (an explicit ssao.seed);
                          * 1: the seeds raced (sweep_race), seeds the race's cap */
    uint32_t seeds[SWEEP_MAX_SEEDS]; /* every setting is rendered with each: a setting's spread */
    int seed_count;      /*   over seeds is how much one random kernel decides */
    int converged_kernel;
    ssao_method methods[SSAO_METHOD_COUNT]; /* "ssao.method": the estimators swept */
    int method_count;
    sweep_renderer renderers[SWEEP_MAX_RENDERERS]; /* the sweep's own, all swept */
    int renderer_count;
    double ref_stderr;   /* reference target standard error */
    int ref_max_spp;
    uint32_t ref_seed;
    /* A path view's frames' references ("reference.path_stderr",
     * "path_max_spp"): the flicker is a difference of two frames, so the
     * truth's noise must sit well below it (metrics/README.md, "In motion"). */
    double ref_path_stderr;
    int ref_path_max_spp;
    rtao_ss_desc ref_ss; /* "reference.screen_space": the screen-space truth's variants (off
                          * when absent); every view's reference holds them */
} sweep_plan;

/* Reads and expands a sweep file; every problem at once, naming the file
 * and the key. */
sweep_plan *sweep_load(const char *path, ao_error *err);
/* The most points a plan may have unless the user allows more (sweep
 * --max-points N): a sweep file's grid multiplies quickly, and a plan of
 * millions of points is almost always a mistake, found before any work. */
#define SWEEP_MAX_POINTS 20000
/* sweep_load with another limit (0: SWEEP_MAX_POINTS). */
sweep_plan *sweep_load_max(const char *path, int max_points, ao_error *err);
/* Writes DIR/plan.json (sweep_run and sweep_merge do). */
int sweep_write_plan(const sweep_plan *p, const char *dir, ao_error *err);
/* What two plans must share for their results to be joined. */
typedef enum sweep_join {
    SWEEP_JOIN_SAME,     /* merge: the same plan, point for point, same version, the same
                          * sources of the sweep's own renderers */
    SWEEP_JOIN_RESUME,   /* resume: the same, but a renderer's sources may have changed
                          * (its points are rendered again: sweep_point_stale) */
    SWEEP_JOIN_BASELINE  /* gate --baseline: the same scenes, views, sizes, seeds and
                          * reference; the points and the version may differ */
} sweep_join;

/* 0 when a and b may be joined; else -1, with the first difference that
 * changes results in `what` ("size: 224x126 here, 96x54 there"). */
int sweep_plan_joinable(const sweep_plan *a, const sweep_plan *b, sweep_join how, char *what,
                        size_t size);

/* Reads DIR/plan.json, which sweep_run writes (for resume, merge, report). */
sweep_plan *sweep_load_plan(const char *dir, ao_error *err);
void sweep_plan_destroy(sweep_plan *p);

/* What a result row carries besides its metrics (metric.h's METRIC_FIELDS):
 * the error split, under "error_split" (metric.h's METRIC_SPLIT_FIELDS,
 * and what sampling does to banding and noise: the setting against its
 * twin), each X(name, metric_direction, metric_domain, value), the value
 * metric_split's (0 for the sweep's own), and the cost, X(name,
 * metric_direction); each a name a gate may limit and a column of
 * results.csv, in this order. */
#define SWEEP_SPLIT_FIELDS(X)                                                                  \
    METRIC_SPLIT_FIELDS(X)                                                                     \
    X(sampling_banding, METRIC_LOWER, METRIC_MAGNITUDE, 0)                                     \
    X(sampling_noise, METRIC_LOWER, METRIC_MAGNITUDE, 0)
#define SWEEP_COST_FIELDS(X) X(frame_seconds, METRIC_LOWER) X(fetches_per_pixel, METRIC_LOWER)
/* A path view's row carries, under "motion" (metrics/README.md, "In
 * motion"), X(name, metric_direction): the flicker (consecutive frames),
 * the view consistency (frames half the path apart), the mean and worst
 * frame's rmse over the path; each a name a gate may limit, a column of
 * results.csv, null on a still view's row. */
#define SWEEP_MOTION_FIELDS(X)                                                                 \
    X(flicker, METRIC_LOWER) X(consistency, METRIC_LOWER) X(path_rmse, METRIC_LOWER)          \
    X(path_rmse_worst, METRIC_LOWER)

/* DIR/results.json and DIR/results.csv from the points present. Returns the
 * number of points missing, or -1 with err set. */
int sweep_collect(const char *dir, ao_error *err);

/* Combines shard folders (the same plan, sweep_plan_joinable) into out,
 * then collects. Returns the number of planned points still missing, or -1
 * with err set. */
int sweep_merge(const char *const *dirs, int count, const char *out, ao_error *err);

/* What results.json must be before anything gates or reports on it: its
 * rows a list, each row a planned point (scene, id) and none twice, every
 * value in its domain (errors non-negative, ssim at most 1, counts
 * non-negative integers, numbers finite or null), points_planned and
 * points_missing non-negative integers. *missing gets the planned points
 * without a row, first_missing the first few of them ("scene/id, ...").
 * Returns 0, or -1 with err naming the file and rows[i].KEY. */
struct cJSON;
int sweep_check_results(const sweep_plan *p, const struct cJSON *results, const char *file,
                        int *missing, char *first_missing, size_t first_size, ao_error *err);

/* A path view's frames' camera descs, at its size: *out (free it) gets
 * them, *t0 and *fps (may be NULL) the first frame's time and the rate;
 * returns their count, or -1 with err set. */
int sweep_path_descs(const sweep_scene *sc, scene_camera_desc **out, double *t0, double *fps,
                     ao_error *err);

/* The camera desc of a view (its glTF camera or its pose), at its size. */
void sweep_scene_camera_desc(const sweep_scene *sc, scene_camera_desc *cd);

/* A point's converged twin: its sample counts at their converged values,
 * no rotation, no blur, every other setting held, the plan's first seed
 * (sweep_points.c). Every point of a plan has its twin in the plan (a
 * renderer of the sweep's own: when its "converged" is given). */
sweep_point sweep_point_twin(const sweep_plan *p, const sweep_point *q);
/* The index of q's twin in p, or -1. */
int sweep_point_twin_index(const sweep_plan *p, const sweep_point *q);

/* The design's settings (ssao_desc_resolve of a zero desc) as a point of
 * the given seed, radius scale 1, not converged. */
sweep_point sweep_design_point(uint32_t seed);
/* A method's default settings (ssao_desc_resolve with only the method set). */
sweep_point sweep_method_point(ssao_method method, uint32_t seed);
/* The SSAO settings of a point, at its radius (for the runner and the
 * report's labels). */
ssao_desc sweep_point_desc(const sweep_point *q);

/* What the seed decides of a point's image: 1 when another seed draws
 * another image (a random kernel, the rotation noise on, a shader of the
 * sweep's own, a command that reads {seed} or {camera}), 0 when every seed
 * draws the same one; *why says which, in words. *typical (may be NULL):
 * the typical spread of its error over seeds, a fraction of the error
 * (the method table's seed_spread; the design's SSAO's for a renderer of
 * the sweep's own, whose spread is not known beforehand), 0 when 0. */
int sweep_point_seeded(const sweep_plan *p, const sweep_point *q, double *typical,
                       const char **why);

/* A setting's spread over seeds, in its rows' "seeds": measured over its
 * seeds, the method's typical one (one seed of a seeded setting), or none
 * (the seed draws nothing of its image). */
typedef enum sweep_seed_spread {
    SWEEP_SPREAD_MEASURED, SWEEP_SPREAD_TYPICAL, SWEEP_SPREAD_NONE, SWEEP_SPREAD_COUNT
} sweep_seed_spread;
extern const char *const SWEEP_SEED_SPREADS[SWEEP_SPREAD_COUNT];
/* How the spread of q's setting over its n seeds' rows is had: measured
 * (n > 1), the method's typical one (one seed of a setting the seed
 * decides) or none; *typical and *why (may be NULL) as sweep_point_seeded
 * gives them. The one rule the rows' "seeds" and the report follow. */
sweep_seed_spread sweep_setting_spread(const sweep_plan *p, const sweep_point *q, int n,
                                       double *typical, const char **why);
/* Adds "seeds" to every row (rows[i] the row of point point_of[i], in plan
 * order): its setting's count, and each metric's mean, sd and stderr over
 * the seeds (sweep_seeds.c); a raced plan's, where each setting stands in
 * its race (race: sweep_race of these rows, NULL when not raced). -1: out
 * of memory. */
struct cJSON;
struct sweep_race_out;
int sweep_seed_rows(const sweep_plan *p, const int *point_of, struct cJSON *const *rows, int n,
                    const struct sweep_race_out *race);
/* Whether every row's "seeds" is what sweep_seed_rows makes of the rows
 * (rows without one pass): 0, or -1 with err naming file and rows[i]. */
int sweep_seed_rows_check(const sweep_plan *p, const int *point_of, const struct cJSON *const *rows,
                          int n, const struct sweep_race_out *race, const char *file, ao_error *err);

/* Racing (reports/README.md, "Racing"): given the rows a raced sweep has
 * (rows[i] the row of point point_of[i]), which points it renders, and
 * where each setting stands. Per view, every setting the seed decides has
 * its rendered seeds (a prefix of plan->seeds), their mean error (and a
 * path view's flicker) and its uncertainty: the spread over them, never
 * below the method's typical spread, over sqrt(seeds), with the
 * reference's noise. A setting is off the front when one of no more
 * texture fetches (the cost no machine changes, so that the race is the
 * same on every machine) is better by more than SWEEP_RACE_SIGMAS combined
 * uncertainties; on it when it is better so than every setting of no more
 * fetches; either way decided, and it stops. Undecided, it gets its next
 * seed, up to the cap. The design default gets every seed; a setting of
 * unknown cost (a command), SWEEP_DEFAULT_SEEDS; a point the seed does not
 * decide, its one. Not raced (p->race 0): every point. out[] per plan
 * point; -1 when out of memory. The runner renders what is needed and
 * asks again until nothing more is; a results folder is complete when
 * every needed point has its row. */
typedef enum sweep_race_status {
    SWEEP_RACE_RUNNING, SWEEP_RACE_OFF_FRONT, SWEEP_RACE_ON_FRONT, SWEEP_RACE_AT_CAP,
    SWEEP_RACE_EVERY_SEED, SWEEP_RACE_NOT_RACED, SWEEP_RACE_STATUS_COUNT
} sweep_race_status;
extern const char *const SWEEP_RACE_STATUS[SWEEP_RACE_STATUS_COUNT];
typedef struct sweep_race_out {
    int needed;               /* the race renders this point */
    sweep_race_status status; /* its setting's standing */
    int by;                   /* off the front: the point of the setting that is better */
    int seeds;                /* its setting's seeds rendered */
} sweep_race_out;
struct cJSON;
int sweep_race(const sweep_plan *p, const int *point_of, const struct cJSON *const *rows, int nrows,
               sweep_race_out *out);
/* A setting's standing in words ("off the front after 1 seed: ID, of no
 * more fetches, is better by more than 3 combined standard errors"). */
void sweep_race_why(const sweep_plan *p, const sweep_race_out *o, char *buf, size_t size);

/* Same settings: method, kernel (or directions and steps), radius scale,
 * noise, blur, range check, bias (or angle bias, falloff) and whether
 * converged; the seed too when with_seed. */
int sweep_same_settings(const sweep_point *a, const sweep_point *b, int with_seed);

/* The renderer of a point (NULL: the built-in one), and the name of its
 * method: "ssao", "hbao", "gtao" or the sweep's own. */
const sweep_renderer *sweep_point_renderer(const sweep_plan *p, const sweep_point *q);
const char *sweep_point_method(const sweep_plan *p, const sweep_point *q);

/* What a point's files were made for: the build, the scene's content
 * hash, size and camera, the reference's and the timing's settings, the
 * point's own settings and its renderer's sources, as strings. The runner
 * writes it into each point's JSON ("made_for"), so into every row of
 * results.json; whatever takes a point file for a point of a plan (resume,
 * collect, merge, gate, report) first asks sweep_point_record_check. */
struct cJSON *sweep_point_record(const sweep_plan *p, const sweep_point *q);
/* 0 when `record` (a row's "made_for") is the record of point q of plan p;
 * else -1 with the first difference in `what` ("size: 96x54 in the point's
 * file, 160x90 in plan.json"). */
int sweep_point_record_check(const sweep_plan *p, const sweep_point *q,
                             const struct cJSON *record, char *what, size_t size);

/* The reference settings of view si: the plan's stopping rule, seed and
 * screen-space variants, and its points' radii in plan order, resolved
 * (sweep_split.c). The runner renders it; collect checks a view's copy. */
int sweep_reference_desc(const sweep_plan *p, int si, rtao_desc *rd, ao_error *err);
/* 0 when ref (a view's DIR/points/SCENE/reference.exr) is the reference of
 * view si of p: its size, scene, camera and settings; else -1 with why. */
int sweep_reference_is(const sweep_plan *p, int si, const image *ref, char *why, size_t size);
/* The file a view's reference is kept in beside its points:
 * DIR/points/SCENE/reference.exr (what the split and compare read). */
#define SWEEP_REFERENCE_FILE "reference.exr"
/* Point q's error split (metric.h) from its image, its twin's and the
 * view's reference, on the pixels the point was scored on; maps as
 * metric_split_compute's. */
struct metric_split;
int sweep_point_split(const sweep_plan *p, const sweep_point *q, const image *s_img,
                      const image *c_img, const image *ref, struct metric_split *out,
                      float *maps[3], ao_error *err);

/* A path view's point's frames beside its files (the first seed's, what
 * the report plays): every frame's AO ("ao"), its reference's at the
 * point's radius ("ref") and the reference's mask ("mask"), frame k in rows
 * k*h to (k+1)*h - 1; its header ssaoval.frames says how many. */
#define SWEEP_FRAMES_SUFFIX ".frames.exr"

/* A path view's flicker or consistency that the truth's noise cannot
 * resolve (metric_motion.h, METRIC_MOTION_MAX_NOISE_SHARE): its value is
 * null, and its block in the row's "motion" says why under this key. */
#define SWEEP_NOT_MEASURED_KEY METRIC_MOTION_NOT_MEASURED
#define SWEEP_NOT_MEASURED_WHY \
    METRIC_MOTION_NOT_MEASURED_WHY ": not measured at this reference's noise (lower reference.path_stderr)"

/* "DIR/points/SCENE/ID" + suffix. */
void sweep_point_path(const char *dir, const sweep_plan *p, const sweep_point *pt,
                      const char *suffix, char *out, size_t size);

/* The readers of a results folder's images (README, "Input from someone
 * else"): a file is read only when it is a regular file inside dir (a link
 * leaving the folder is refused), and only when its header declares the
 * size it must have (the view's, or its frames stacked for
 * SWEEP_FRAMES_SUFFIX); NULL with err naming the file otherwise.
 * sweep_point_image reads a point's file; sweep_view_reference the view's
 * reference copy (SWEEP_REFERENCE_FILE), which must also be the plan's
 * (sweep_reference_is): every reference the page, a gate or a merge uses is
 * that one, never a path a row names. */
image *sweep_point_image(const char *dir, const sweep_plan *p, const sweep_point *q,
                         const char *suffix, ao_error *err);
image *sweep_view_reference(const char *dir, const sweep_plan *p, int si, ao_error *err);
/* 1 when path's file name is one the cache gives a reference of the view
 * named scene ("ref-SCENE-" 16 hex digits ".exr"): what a row's "reference"
 * must name, checked wherever results are read, though no reader opens it. */
int sweep_reference_named(const char *path, const char *scene);

#endif
