/* point_renderer_command: a point drawn by a command of the sweep's
 * "renderers" (runner/external.h), run once per round. */
#include <stdio.h>

#include "external.h"
#include "meta_keys.h"
#include "point_renderer.h"
#include "scene.h"

/* One run of q's command; img NULL: only its time is wanted (a round). */
/* One run of q's command at frame k of a path (-1: the view's still
 * camera); img NULL: only its time is wanted (a round). */
static int run_frame(point_renderers *rs, const sweep_point *q, int k, ssao_frame_time *t,
                     image **img, ao_error *err)
{
    const sweep_plan *p = rs->p;
    const scene_ctx *c = rs->c;
    char work[1400];
    sweep_point_path(rs->dir, p, q, ".work", work, sizeof work);
    int last = c->frames ? c->frames - 1 : 0;
    ext_job j = {.r = sweep_point_renderer(p, q), .scene_path = p->scenes[q->scene].path,
                 .s = c->s, .cam = k >= 0 ? &c->cams[k] : &c->cam, .radius = q->radius,
                 .seed = q->seed, .params = q->params, .point = q->id, .work = work,
                 .ref = k >= 0 ? c->frame_refs[k] : c->ref, .time = t,
                 .frame = k >= 0 ? k : last,
                 .frame_time = c->frames ? c->t0 + (k >= 0 ? k : last) / c->fps : 0};
    image *out = NULL;
    if (ext_render(&j, &out, err) != 0)
        return -1;
    if (img)
        *img = out;
    else
        image_destroy(out);
    return 0;
}

static int run_once(point_renderers *rs, const sweep_point *q, ssao_frame_time *t, image **img,
                    ao_error *err)
{
    return run_frame(rs, q, -1, t, img, err);
}

/* The recorded scene and camera a point's image carries: what compare
 * joins it and its reference on. */
static void record_camera(point_renderers *rs, const sweep_point *q, const camera *cam, image *img)
{
    image_set_meta(img, META_SCENE_HASH, rs->p->scenes[q->scene].scene_hash);
    /* In world coordinates at full precision, as the reference's and the
     * built-in renderer's. */
    scene_camera_meta(rs->c->s, cam, img);
}

/* Every frame of a path, the command run once per frame with its camera,
 * {frame} and {time}; the last run's time is the first round's. */
static int command_render_path(point_renderers *rs, const sweep_point *q, image **frames,
                               int *timed, ssao_frame_time *first, ao_error *err)
{
    *timed = 0;
    for (int k = 0; k < rs->c->frames; k++) {
        if (run_frame(rs, q, k, first, &frames[k], err) != 0)
            return -1;
        record_camera(rs, q, &rs->c->cams[k], frames[k]);
    }
    *timed = !q->converged;
    return 0;
}

/* Its first run, timed by the command's own report (its "timing"): the
 * first of its rounds (a converged twin's one run is its time). */
static image *command_render(point_renderers *rs, const sweep_point *q, int *timed,
                             ssao_frame_time *first, ao_error *err)
{
    image *img = NULL;
    *timed = 0;
    /* A converged twin is a yardstick (Cycles at 1024 samples: minutes):
     * cached by the command's sources, parameters, scene and camera, as
     * the built-in renderer's are. */
    char conv_path[1400] = "", conv_key[POINT_CONV_KEY_SIZE] = "";
    if (q->converged && (img = point_converged_cached(rs->p, q, rs->c, conv_path, sizeof conv_path,
                                                      conv_key, NULL)))
        return img;
    if (run_once(rs, q, first, &img, err) != 0)
        return NULL;
    *timed = !q->converged;
    record_camera(rs, q, &rs->c->cam, img);
    if (conv_path[0] && sweep_cache_write(img, conv_key, conv_path, err) != 0) {
        image_destroy(img);
        return NULL;
    }
    return img;
}

static int command_time_round(point_renderers *rs, const sweep_point *q, ssao_frame_time *t,
                              ao_error *err)
{
    return run_once(rs, q, t, NULL, err);
}

/* A command's own "repeat", at most the plan's. */
static int command_rounds(const sweep_plan *p, const sweep_point *q, int rounds)
{
    const sweep_renderer *own = sweep_point_renderer(p, q);
    return own->repeat > 0 && own->repeat < rounds ? own->repeat : rounds;
}

static void command_record_timing(point_renderers *rs, const sweep_point *q,
                                  const ssao_frame_time *frames, int n, const char *order,
                                  image *img)
{
    ext_record_times(sweep_point_renderer(rs->p, q), frames, n, order, img);
}

static void command_provenance(const sweep_plan *p, const sweep_point *q, image *img)
{
    image_set_metaf(img, META_MADE_BY, "the command of renderers %s of the sweep %s "
                    "(ssaoval sweep --resume makes it again)",
                    sweep_point_renderer(p, q)->name, p->source);
}

static cJSON *command_settings(const sweep_plan *p, const sweep_point *q)
{
    return point_renderer_own_settings(p, q, 0);
}

const point_renderer POINT_RENDERER_COMMAND = {
    .kind = "command", .runs_program = 1, .render = command_render,
    .render_path = command_render_path,
    .time_round = command_time_round, .rounds = command_rounds,
    .record_timing = command_record_timing, .record_provenance = command_provenance,
    .settings = command_settings, .own_mask = 0};
