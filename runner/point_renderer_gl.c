/* point_renderer_gl: a point drawn by the built-in renderer, with a method
 * of ssao/ssao_method.h or with a user's AO shader (ssao.custom). */
#include <stdio.h>
#include <string.h>

#include "fsutil.h"
#include "meta_keys.h"
#include "point_renderer.h"
#include "version.h"

/* The converged twin is a yardstick, deterministic like the reference:
 * cached by the scene, camera, settings and shaders. */
static void conv_cache_path(const sweep_plan *p, const sweep_point *q, const scene_ctx *c,
                            char *out, size_t size, char key[POINT_CONV_KEY_SIZE])
{
    /* The backend too: a GPU's converged image is the yardstick of that
     * GPU's points (rasterisers may differ in their last bits). A
     * command's is its own: its sources (below), not the suite's shaders. */
    const sweep_renderer *own = sweep_point_renderer(p, q);
    int n = own && own->kind == SWEEP_RENDERER_COMMAND
                ? snprintf(key, POINT_CONV_KEY_SIZE, "command|r%.17g|s%u|v%s", q->radius, q->seed,
                           SSAOVAL_VERSION)
                : snprintf(key, POINT_CONV_KEY_SIZE, "m%d|k%d|r%.17g|s%u|sh%016llx|v%s|gl%d.%d",
                           (int)q->method, q->kernel, q->radius, q->seed,
                           (unsigned long long)ssao_source_hash(), SSAOVAL_VERSION, (int)p->gl,
                           p->gpu);
    /* The method's settings, every one (its table's). */
    for (int k = 0; q->renderer == 0 && k < SSAO_METHODS[q->method].param_count && n > 0 &&
                    (size_t)n < POINT_CONV_KEY_SIZE; k++)
        n += snprintf(key + n, POINT_CONV_KEY_SIZE - (size_t)n, "|%.17g", q->params[k]);
    /* A user shader or command: its sources and parameters (an edited one
     * is never taken from the cache). */
    if (own && n > 0 && (size_t)n < POINT_CONV_KEY_SIZE)
        n += snprintf(key + n, POINT_CONV_KEY_SIZE - (size_t)n, "|%s|%s", own->name, own->source_hash);
    for (int k = 0; own && k < own->param_count && n > 0 && (size_t)n < POINT_CONV_KEY_SIZE; k++)
        n += snprintf(key + n, POINT_CONV_KEY_SIZE - (size_t)n, "|%.9g", q->params[k]);
    snprintf(out, size, "%s/conv-%s-%016llx.exr", c->cache, p->scenes[q->scene].name,
             (unsigned long long)scene_hash_bytes(c->scene_hash, key, strlen(key)));
}

image *point_converged_cached(const sweep_plan *p, const sweep_point *q, const scene_ctx *c,
                              char *path, size_t size, char key[POINT_CONV_KEY_SIZE], int *refused)
{
    conv_cache_path(p, q, c, path, size, key);
    return sweep_cache_read(path, key, c->s, refused);
}

/* Frame k of a path view's converged twin in the cache: an entry of its
 * own, keyed by the twin's and the frame's camera (hashed: a key is
 * bounded, and a truncated camera would be another frame's). */
static void conv_frame_key(const sweep_plan *p, const sweep_point *q, const scene_ctx *c, int k,
                           char *path, size_t size, char key[POINT_CONV_KEY_SIZE])
{
    conv_cache_path(p, q, c, path, size, key);
    char cam[512];
    camera_describe(&c->cams[k], cam, sizeof cam);
    size_t n = strlen(key);
    snprintf(key + n, POINT_CONV_KEY_SIZE - n, "|frame%d|cam%016llx", k,
             (unsigned long long)scene_hash_bytes(SCENE_HASH_SEED, cam, strlen(cam)));
    snprintf(path, size, "%s/conv-%s-%016llx.exr", c->cache, p->scenes[q->scene].name,
             (unsigned long long)scene_hash_bytes(c->scene_hash, key, strlen(key)));
}

static image *conv_frame_cached(const sweep_plan *p, const sweep_point *q, const scene_ctx *c, int k)
{
    char path[1400], key[POINT_CONV_KEY_SIZE];
    conv_frame_key(p, q, c, k, path, sizeof path, key);
    return sweep_cache_read(path, key, c->s, NULL);
}

/* The renderer slot of a point: one per method and pipeline shape. */
static ssao_renderer **slot_of(point_renderers *rs, const sweep_point *q)
{
    int m = q->renderer ? SSAO_METHOD_COUNT + q->renderer - 1 : (int)q->method;
    return &rs->slot[8 * m + (q->accumulate > 0 ? 4 : 0) + (q->is_default ? 2 : 0) + (q->blur < 0)];
}

static ssao_desc point_desc(const sweep_plan *p, const sweep_point *q)
{
    ssao_desc d = sweep_point_desc(q);
    const sweep_renderer *own = sweep_point_renderer(p, q);
    if (own) { /* a user shader: its pipe or fragment, its uniforms */
        d.pipe_path = own->pipe[0] ? own->pipe : NULL;
        d.ao_fragment = own->fragment[0] ? own->fragment : NULL;
        d.uniform_count = own->param_count;
        for (int k = 0; k < own->param_count; k++) {
            snprintf(d.uniform_names[k], sizeof d.uniform_names[k], "%s", own->params[k]);
            d.uniform_values[k] = (float)q->params[k];
        }
    }
    /* The image is drawn once; its time comes from the interleaved rounds
     * (the sweep's time_rounds). The converged image is a yardstick, not a
     * setting anyone would ship: its one frame is its time. */
    d.repeat = 1;
    d.want_phong = q->is_default;
    d.gl = p->gl, d.gpu = p->gpu;
    return d;
}

/* The image of q: rendered, or the converged twin from the cache; the
 * render's own timed frame is its first round. */
static image *gl_render(point_renderers *rs, const sweep_point *q, int *timed,
                        ssao_frame_time *first, ao_error *err)
{
    const sweep_plan *p = rs->p;
    *timed = 0;
    ssao_desc d = point_desc(p, q);
    char conv_path[1400] = "", conv_key[POINT_CONV_KEY_SIZE] = "";
    image *img = q->converged ? point_converged_cached(p, q, rs->c, conv_path, sizeof conv_path,
                                                       conv_key, NULL)
                              : NULL;
    if (img)
        return img;
    ssao_renderer **r = slot_of(rs, q);
    if (*r && ssao_renderer_retune(*r, &d, err) != 0)
        return NULL;
    const sweep_renderer *own = sweep_point_renderer(p, q);
    if (!*r && !(*r = ssao_renderer_create(rs->c->s, &rs->c->cam, &d, err))) {
        if (own) /* a typo'd uniform, a shader that does not compile: say whose */
            ao_error_prefix(err, "%s: ssao.custom.%s: ", p->source, own->name);
        return NULL;
    }
    if (!(img = ssao_renderer_render(*r, err)))
        return NULL;
    if (conv_path[0] && sweep_cache_write(img, conv_key, conv_path, err) != 0) {
        image_destroy(img);
        return NULL;
    }
    *timed = !q->converged;
    if (*timed)
        *first = ssao_renderer_frames(*r)[0];
    return img;
}

/* The frames of a path: one renderer, its camera moved each frame, its
 * history begun anew at the first (accumulation blends this point's
 * frames only). A converged twin is drawn along the path too (its flicker
 * is what screen space alone does in motion), each of its frames cached
 * as the still twin is: all from the cache, or all drawn. */
static int gl_render_path(point_renderers *rs, const sweep_point *q, image **frames, int *timed,
                          ssao_frame_time *first, ao_error *err)
{
    const sweep_plan *p = rs->p;
    const scene_ctx *c = rs->c;
    ssao_desc d = point_desc(p, q);
    ssao_renderer **r = slot_of(rs, q);
    *timed = 0;
    int hits = 0;
    for (int k = 0; q->converged && k < c->frames; k++)
        hits += (frames[k] = conv_frame_cached(p, q, c, k)) != NULL;
    if (q->converged && hits == c->frames)
        return 0;
    for (int k = 0; k < c->frames; k++)
        image_destroy(frames[k]), frames[k] = NULL;
    for (int k = 0; k < c->frames; k++) {
        d.frame = (uint32_t)k; /* u_frame; with noise_per_frame, the tile's too */
        if (*r && (ssao_renderer_set_camera(*r, &c->cams[k], err) != 0 ||
                   ssao_renderer_retune(*r, &d, err) != 0))
            return -1;
        if (!*r && !(*r = ssao_renderer_create(c->s, &c->cams[k], &d, err))) {
            const sweep_renderer *own = sweep_point_renderer(p, q);
            if (own)
                ao_error_prefix(err, "%s: ssao.custom.%s: ", p->source, own->name);
            return -1;
        }
        if (k == 0)
            ssao_renderer_reset_history(*r);
        if (!(frames[k] = ssao_renderer_render(*r, err)))
            return -1;
        if (q->converged) {
            char path[1400], key[POINT_CONV_KEY_SIZE];
            conv_frame_key(p, q, c, k, path, sizeof path, key);
            if (sweep_cache_write(frames[k], key, path, err) != 0)
                return -1;
        }
    }
    *timed = !q->converged;
    if (*timed)
        *first = ssao_renderer_frames(*r)[0];
    return 0;
}

static int gl_time_round(point_renderers *rs, const sweep_point *q, ssao_frame_time *t,
                         ao_error *err)
{
    ssao_desc d = point_desc(rs->p, q);
    ssao_renderer *r = *slot_of(rs, q);
    return ssao_renderer_retune(r, &d, err) != 0 || ssao_renderer_time_frame(r, t, err) != 0 ? -1 : 0;
}

static int gl_rounds(const sweep_plan *p, const sweep_point *q, int rounds)
{
    (void)p, (void)q;
    return rounds;
}

static void gl_record_timing(point_renderers *rs, const sweep_point *q,
                             const ssao_frame_time *frames, int n, const char *order, image *img)
{
    ssao_renderer_record_timing(*slot_of(rs, q), frames, n, order, img);
}

/* render's flags make a method's point again. */
static void method_provenance(const sweep_plan *p, const sweep_point *q, image *img)
{
    image_record_reproduce(img, "render", p->scenes[q->scene].path);
}

static void shader_provenance(const sweep_plan *p, const sweep_point *q, image *img)
{
    image_set_metaf(img, META_MADE_BY, "the shader of ssao.custom %s of the sweep %s "
                    "(ssaoval sweep --resume makes it again)",
                    sweep_point_renderer(p, q)->name, p->source);
}

/* A noise or blur size, or "off" (-1). */
static void add_size(cJSON *s, const char *key, int v)
{
    if (v < 0)
        cJSON_AddStringToObject(s, key, "off");
    else
        cJSON_AddNumberToObject(s, key, v);
}

void point_motion_settings(const sweep_plan *p, const sweep_point *q, cJSON *s)
{
    if (!p->scenes[q->scene].frames)
        return;
    if (q->accumulate > 0)
        cJSON_AddNumberToObject(s, "accumulate", q->accumulate);
    else
        cJSON_AddStringToObject(s, "accumulate", "off");
    cJSON_AddBoolToObject(s, "noise_per_frame", q->noise_per_frame);
}

/* The method's settings by their keys (its table), then what all share. */
static cJSON *method_settings(const sweep_plan *p, const sweep_point *q)
{
    (void)p;
    const ssao_method_info *mi = ssao_method_get(q->method);
    cJSON *s = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "method", mi->name);
    for (int k = 0; k < mi->param_count; k++)
        if (mi->param[k].type == SSAO_PARAM_RANGE)
            cJSON_AddStringToObject(s, mi->param[k].key, ssao_range_name((ssao_range)q->params[k]));
        else
            cJSON_AddNumberToObject(s, mi->param[k].key, q->params[k]);
    cJSON_AddNumberToObject(s, "radius_scale", q->radius_scale);
    cJSON_AddNumberToObject(s, "radius", q->radius);
    add_size(s, "noise", q->noise);
    add_size(s, "blur", q->blur);
    point_motion_settings(p, q, s);
    cJSON_AddNumberToObject(s, "seed", q->seed);
    return s;
}

/* A sweep's own renderer's settings: its name as the method, its radius,
 * a shader's built-in settings, and each parameter by its name (a gate
 * selects on them as on any setting). */
cJSON *point_renderer_own_settings(const sweep_plan *p, const sweep_point *q, int shader)
{
    const sweep_renderer *r = sweep_point_renderer(p, q);
    cJSON *s = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "method", r->name);
    cJSON_AddStringToObject(s, "renderer", shader ? "shader" : "command");
    cJSON_AddNumberToObject(s, "radius_scale", q->radius_scale);
    cJSON_AddNumberToObject(s, "radius", q->radius);
    if (shader) {
        cJSON_AddNumberToObject(s, "kernel", q->kernel);
        add_size(s, "noise", q->noise);
        add_size(s, "blur", q->blur);
        point_motion_settings(p, q, s);
    }
    cJSON *pj = cJSON_AddObjectToObject(s, "params");
    for (int k = 0; k < r->param_count; k++)
        cJSON_AddNumberToObject(pj, r->params[k], q->params[k]);
    cJSON_AddNumberToObject(s, "seed", q->seed);
    return s;
}

static cJSON *shader_settings(const sweep_plan *p, const sweep_point *q)
{
    return point_renderer_own_settings(p, q, 1);
}

const point_renderer POINT_RENDERER_METHOD = {
    .kind = "method", .render = gl_render, .render_path = gl_render_path,
    .time_round = gl_time_round, .rounds = gl_rounds,
    .record_timing = gl_record_timing, .record_provenance = method_provenance,
    .settings = method_settings, .own_mask = 1};

const point_renderer POINT_RENDERER_SHADER = {
    .kind = "shader", .render = gl_render, .render_path = gl_render_path,
    .time_round = gl_time_round, .rounds = gl_rounds,
    .record_timing = gl_record_timing, .record_provenance = shader_provenance,
    .settings = shader_settings, .own_mask = 1};
