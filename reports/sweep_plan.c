/* sweep_plan: the plan.json a run leaves behind (written, read back,
 * checked) and what two plans must share to be joined. */
#include <ctype.h>
#include <dirent.h>
#include <float.h>
#include <limits.h>
#include <sys/stat.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "jsonout.h"
#include "ssao_pipe.h"
#include "metric.h"
#include "rng.h"
#include "rtao_desc.h"
#include "ssao_desc.h"
#include "strlist.h"
#include "sweep.h"
#include "build_id.h"
#include "camera_path.h"
#include "image.h"
#include "version.h"

#include "sweep_internal.h"

/* ---- plan.json: the expanded plan, what resume, merge and report read --- */

/* Its fields, each written and read back through one table. */
#define PLAN_NUMBERS(X) \
    X(repeat) X(seed) X(converged_kernel) X(ref_stderr) X(ref_max_spp) X(ref_seed) X(gl) X(gpu) \
    X(ref_path_stderr) X(ref_path_max_spp)
#define SCENE_NUMBERS(X) X(width) X(height) X(ao_radius) X(frames)
#define SCENE_STRINGS(X) \
    X(name) X(path) X(view) X(camera) X(pose) X(measures) X(metrics) X(params) X(methods) X(description) \
    X(scene_hash) X(camera_world) X(path_json)
#define POINT_NUMBERS(X) X(scene) SWEEP_POINT_NUMBERS(X)
#define PUT_NUMBER(f) cJSON_AddNumberToObject(j, #f, (double)q->f);
#define PUT_STRING(f) cJSON_AddStringToObject(j, #f, q->f);

/* A renderer of the sweep's own, as plan.json keeps it: what joins compare
 * and reports name. Its command is kept to be read, never run from here
 * (a plan is read from a folder anyone may have edited). */
#define RENDERER_NUMBERS(X) X(kind) X(param_count) X(has_converged) X(converged_kernel) \
    X(converged_given) \
    X(argc) X(decode_srgb) X(timeout) X(repeat)
#define RENDERER_STRINGS(X) X(name) X(pipe) X(fragment) X(output) X(channel) X(depth) X(timing) \
    X(source_hash)

static cJSON *renderer_to_json(const sweep_renderer *q)
{
    cJSON *j = cJSON_CreateObject();
    RENDERER_STRINGS(PUT_STRING)
    RENDERER_NUMBERS(PUT_NUMBER)
    cJSON *a = cJSON_AddArrayToObject(j, "params");
    cJSON *d = cJSON_AddArrayToObject(j, "defaults");
    cJSON *c = cJSON_AddArrayToObject(j, "converged");
    for (int k = 0; k < q->param_count; k++) {
        cJSON_AddItemToArray(a, cJSON_CreateString(q->params[k]));
        cJSON_AddItemToArray(d, cJSON_CreateNumber(q->defaults[k]));
        cJSON_AddItemToArray(c, cJSON_CreateNumber(q->converged[k]));
    }
    cJSON *v = cJSON_AddArrayToObject(j, "command");
    for (int k = 0; k < q->argc; k++)
        cJSON_AddItemToArray(v, cJSON_CreateString(q->argv[k]));
    return j;
}

int sweep_write_plan(const sweep_plan *p, const char *dir, ao_error *err)
{
    cJSON *o = cJSON_CreateObject();
    {
        cJSON *j = o;
        const sweep_plan *q = p;
        cJSON_AddNumberToObject(j, "format", SWEEP_PLAN_FORMAT);
        if (p->ref_ss.on)
            cJSON_AddItemToObject(j, "ref_screen_space", sweep_screen_space_json(&p->ref_ss));
        PUT_STRING(source)
        PUT_STRING(description)
        PUT_STRING(version)
        PUT_STRING(build)
        PLAN_NUMBERS(PUT_NUMBER)
        if (q->race) /* only when raced: a plan of listed seeds is as it was */
            cJSON_AddNumberToObject(j, "race", q->race);
        cJSON *seeds = cJSON_AddArrayToObject(j, "seeds");
        for (int k = 0; k < q->seed_count; k++)
            cJSON_AddItemToArray(seeds, cJSON_CreateNumber(q->seeds[k]));
        cJSON *methods = cJSON_AddArrayToObject(j, "methods");
        for (int k = 0; k < q->method_count; k++)
            cJSON_AddItemToArray(methods, cJSON_CreateString(ssao_method_name(q->methods[k])));
        cJSON *rs = cJSON_AddArrayToObject(j, "renderers");
        for (int k = 0; k < q->renderer_count; k++)
            cJSON_AddItemToArray(rs, renderer_to_json(&q->renderers[k]));
    }
    cJSON *sc = cJSON_AddArrayToObject(o, "scenes");
    for (int i = 0; i < p->scene_count; i++) {
        const sweep_scene *q = &p->scenes[i];
        cJSON *j = cJSON_CreateObject();
        SCENE_STRINGS(PUT_STRING)
        SCENE_NUMBERS(PUT_NUMBER)
        cJSON_AddItemToArray(sc, j);
    }
    cJSON *pts = cJSON_AddArrayToObject(o, "points");
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        cJSON *j = cJSON_CreateObject();
        PUT_STRING(id)
        POINT_NUMBERS(PUT_NUMBER)
#define PUT_SET(f) if (q->f) PUT_NUMBER(f)
        SWEEP_POINT_MOTION(PUT_SET)
        PUT_SET(race_every)
#undef PUT_SET
        const sweep_renderer *r = sweep_point_renderer(p, q);
        int n = r ? r->param_count : SSAO_METHODS[q->method].param_count;
        cJSON *pa = cJSON_AddArrayToObject(j, "params");
        for (int k = 0; k < n; k++)
            cJSON_AddItemToArray(pa, cJSON_CreateNumber(q->params[k]));
        cJSON_AddItemToArray(pts, j);
    }
    char path[1200];
    snprintf(path, sizeof path, "%s/plan.json", dir);
    int rc = jsonout_write(o, path, err);
    cJSON_Delete(o);
    return rc;
}

/* A number of plan.json; 0 when absent or not a finite number (never NaN:
 * many of these land in ints). */
static double num(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsNumber(v) && isfinite(v->valuedouble) && fabs(v->valuedouble) < 4.3e9
               ? v->valuedouble : 0.0;
}

static void str(const cJSON *o, const char *k, char *out, size_t size)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    snprintf(out, size, "%s", cJSON_IsString(v) ? v->valuestring : "");
}

/* A name that is safe as one folder or file name (points/NAME/ID.exr). */
static int file_name_safe(const char *s)
{
    return s[0] && !strchr(s, '/') && strcmp(s, ".") != 0 && strcmp(s, "..") != 0;
}

/* A plan is read from a folder anyone may have edited: its values must be
 * in the domains the planner gives them (every point's settings through
 * ssao_desc_check, the check every render flag goes through), and its
 * names safe as folder names (a merge writes points/NAME/ID.*). */
int sweep_check_plan(const sweep_plan *p, const char *path, ao_error *err)
{
    for (int i = 0; i < p->scene_count; i++) {
        const sweep_scene *s = &p->scenes[i];
        const char *why = !file_name_safe(s->name) ? "name: not a file name"
                          : s->width < 1 || s->height < 1 || s->width > IMAGE_MAX_SIDE ||
                                  s->height > IMAGE_MAX_SIDE
                              ? "width, height: outside 1..16384"
                          : !(s->ao_radius > 0 && s->ao_radius <= 1e9) ? "ao_radius: not in (0, 1e9]"
                          : s->frames < 0 || s->frames > CAMERA_PATH_MAX_FRAMES ||
                                  (s->frames > 0) != (s->path_json[0] != '\0')
                              ? "frames: not the path's"
                                                                        : NULL;
        if (why) {
            ao_error_set(err, AO_ERR_INPUT, "%s: scenes[%d].%s", path, i, why);
            return -1;
        }
    }
    for (int i = 0; i < p->renderer_count; i++) {
        const sweep_renderer *r = &p->renderers[i];
        int ok = sweep_is_identifier(r->name) && r->param_count >= 0 &&
                 (r->kind == SWEEP_RENDERER_SHADER || r->kind == SWEEP_RENDERER_COMMAND);
        for (int k = 0; ok && k < r->param_count; k++)
            ok = sweep_is_identifier(r->params[k]);
        if (!ok) {
            ao_error_set(err, AO_ERR_INPUT, "%s: renderers[%d]: a name, kind or parameter that "
                         "ssaoval never writes", path, i);
            return -1;
        }
    }
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        if (!file_name_safe(q->id)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d].id: not a file name", path, i);
            return -1;
        }
        /* Motion settings belong to a path view's points, in their range. */
        if (!(q->accumulate >= 0 && q->accumulate <= 1) ||
            (q->noise_per_frame != 0 && q->noise_per_frame != 1) ||
            ((q->accumulate > 0 || q->noise_per_frame) && !p->scenes[q->scene].frames)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s): accumulate, noise_per_frame: "
                         "outside [0, 1] and {0, 1}, or set on a still view", path, i, q->id);
            return -1;
        }
        if (q->renderer < 0 || q->renderer > p->renderer_count) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s).renderer: not one of the plan's",
                         path, i, q->id);
            return -1;
        }
        const sweep_renderer *r = sweep_point_renderer(p, q);
        if (r && r->kind == SWEEP_RENDERER_COMMAND) {
            /* Its settings are its parameters: the built-in ones are not its. */
            if (!(q->radius > 0 && q->radius <= 1e9)) {
                ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s): radius: not in (0, 1e9]",
                             path, i, q->id);
                return -1;
            }
            continue;
        }
        ao_error e = {0};
        /* A user shader's kernel: 0 would mean "the default", which a plan,
         * all of whose settings are explicit, never writes. */
        if (r && q->kernel < 1)
            ao_error_set(&e, AO_ERR_INPUT, "kernel: a count below 1");
        ssao_desc d = ssao_desc_resolve(sweep_point_desc(q));
        if (e.code || !(q->radius > 0 && q->radius <= 1e9) || ssao_desc_check(&d, &e) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s): %s", path, i, q->id,
                         e.code ? e.msg : "radius: not in (0, 1e9]");
            return -1;
        }
    }
    return 0;
}

#define GET_NUMBER(f) q->f = num(j, #f);
#define GET_STRING(f) str(j, #f, q->f, sizeof q->f);

static void renderer_from_json(const cJSON *j, sweep_renderer *q)
{
    memset(q, 0, sizeof *q);
    RENDERER_STRINGS(GET_STRING)
    RENDERER_NUMBERS(GET_NUMBER)
    if (q->param_count < 0 || q->param_count > SWEEP_MAX_PARAMS)
        q->param_count = -1; /* sweep_check_plan refuses it */
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(j, "params");
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(j, "defaults");
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(j, "converged");
    for (int k = 0; k < q->param_count; k++) {
        const cJSON *ak = cJSON_GetArrayItem(a, k), *dk = cJSON_GetArrayItem(d, k),
                    *ck = cJSON_GetArrayItem(c, k);
        snprintf(q->params[k], sizeof q->params[k], "%s", cJSON_IsString(ak) ? ak->valuestring : "");
        q->defaults[k] = cJSON_IsNumber(dk) && isfinite(dk->valuedouble) ? dk->valuedouble : 0;
        q->converged[k] = cJSON_IsNumber(ck) && isfinite(ck->valuedouble) ? ck->valuedouble : 0;
    }
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, "command");
    if (q->argc < 0 || q->argc > SWEEP_MAX_ARGS)
        q->argc = 0;
    for (int k = 0; k < q->argc; k++) {
        const cJSON *w = cJSON_GetArrayItem(v, k);
        snprintf(q->argv[k], sizeof q->argv[k], "%s", cJSON_IsString(w) ? w->valuestring : "");
    }
}

sweep_plan *sweep_load_plan(const char *dir, ao_error *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/plan.json", dir);
    cJSON *o = jsonout_read(path, FS_MAX_JSON, err);
    if (!o)
        return NULL;
    /* A plan of another format stores settings another way: refused by
     * name, never half-read. */
    const cJSON *fv = cJSON_GetObjectItemCaseSensitive(o, "format");
    if (!cJSON_IsNumber(fv) || fv->valuedouble != SWEEP_PLAN_FORMAT) {
        char was[32];
        snprintf(was, sizeof was, cJSON_IsNumber(fv) ? "%g" : "none",
                 cJSON_IsNumber(fv) ? fv->valuedouble : 0);
        ao_error_set(err, AO_ERR_INPUT, "%s: format: %s, not %d (plan.json of %s; this ssaoval "
                     "reads only its own: run the sweep again into a new folder)", path,
                     was, SWEEP_PLAN_FORMAT,
                     cJSON_IsNumber(fv) ? "another ssaoval"
                                        : "an ssaoval before the method table");
        cJSON_Delete(o);
        return NULL;
    }
    sweep_plan *p = calloc(1, sizeof *p);
    if (!p) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        cJSON_Delete(o);
        return NULL;
    }
    const cJSON *sc = cJSON_GetObjectItemCaseSensitive(o, "scenes");
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(o, "points");
    int ns = cJSON_GetArraySize(sc), np = cJSON_GetArraySize(pts);
    p->scenes = calloc((size_t)(ns ? ns : 1), sizeof *p->scenes);
    p->points = calloc((size_t)(np ? np : 1), sizeof *p->points);
    if (!cJSON_IsArray(sc) || !cJSON_IsArray(pts) || ns < 1 || !p->scenes || !p->points) {
        ao_error_set(err, AO_ERR_INPUT, "%s: scenes, points: not a plan written by ssaoval sweep",
                     path);
        cJSON_Delete(o);
        sweep_plan_destroy(p);
        return NULL;
    }
    {
        const cJSON *j = o;
        sweep_plan *q = p;
        GET_STRING(source)
        GET_STRING(description)
        GET_STRING(version)
        GET_STRING(build)
        PLAN_NUMBERS(GET_NUMBER)
        const cJSON *ss = cJSON_GetObjectItemCaseSensitive(j, "ref_screen_space");
        if (ss) { /* checked as a sweep file's: a bad one refuses the plan */
            ao_error se = {0};
            sweep_read_screen_space(ss, &q->ref_ss, path, "ref_screen_space", &se);
            if (se.code) {
                ao_error_set(err, AO_ERR_INPUT, "%s", se.msg);
                cJSON_Delete(o);
                sweep_plan_destroy(p);
                return NULL;
            }
        }
        const cJSON *race = cJSON_GetObjectItemCaseSensitive(j, "race");
        q->race = cJSON_IsNumber(race) && race->valuedouble == 1;
        const cJSON *seeds = cJSON_GetObjectItemCaseSensitive(j, "seeds");
        for (const cJSON *k = cJSON_IsArray(seeds) ? seeds->child : NULL; k && q->seed_count < 16;
             k = k->next)
            q->seeds[q->seed_count++] = cJSON_IsNumber(k) ? (uint32_t)k->valuedouble : 0;
        const cJSON *methods = cJSON_GetObjectItemCaseSensitive(j, "methods");
        for (const cJSON *k = cJSON_IsArray(methods) ? methods->child : NULL;
             k && q->method_count < SSAO_METHOD_COUNT; k = k->next)
            if (cJSON_IsString(k) && ssao_method_from_name(k->valuestring,
                                                          &q->methods[q->method_count]) == 0)
                q->method_count++;
        const cJSON *rs = cJSON_GetObjectItemCaseSensitive(j, "renderers");
        for (const cJSON *k = cJSON_IsArray(rs) ? rs->child : NULL;
             k && q->renderer_count < SWEEP_MAX_RENDERERS; k = k->next)
            renderer_from_json(k, &q->renderers[q->renderer_count++]);
        if (q->method_count == 0 && q->renderer_count == 0) /* a plan from before methods */
            q->methods[0] = SSAO_METHOD_SSAO, q->method_count = 1;
    }
    for (const cJSON *j = sc->child; j; j = j->next) {
        sweep_scene *q = &p->scenes[p->scene_count++];
        SCENE_STRINGS(GET_STRING)
        SCENE_NUMBERS(GET_NUMBER)
    }
    for (const cJSON *j = pts->child; j; j = j->next) {
        sweep_point *q = &p->points[p->point_count++];
        GET_STRING(id)
        POINT_NUMBERS(GET_NUMBER)
        SWEEP_POINT_MOTION(GET_NUMBER)
        GET_NUMBER(race_every)
        const cJSON *pa = cJSON_GetObjectItemCaseSensitive(j, "params");
        int k = 0;
        for (const cJSON *v = cJSON_IsArray(pa) ? pa->child : NULL; v && k < SWEEP_MAX_PARAMS;
             v = v->next)
            q->params[k++] = cJSON_IsNumber(v) && isfinite(v->valuedouble) ? v->valuedouble : 0;
        if (q->scene < 0 || q->scene >= p->scene_count || !q->id[0]) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d]: bad scene or id", path,
                         p->point_count - 1);
            cJSON_Delete(o);
            sweep_plan_destroy(p);
            return NULL;
        }
    }
    cJSON_Delete(o);
    if (sweep_check_plan(p, path, err) != 0) {
        sweep_plan_destroy(p);
        return NULL;
    }
    return p;
}

/* ---- joining results ---------------------------------------------------- */

int sweep_plan_joinable(const sweep_plan *a, const sweep_plan *b, sweep_join how, char *what,
                        size_t size)
{
#define DIFF(...) return snprintf(what, size, __VA_ARGS__), -1
    if (how != SWEEP_JOIN_BASELINE && strcmp(a->version, b->version) != 0)
        DIFF("version: %s here, %s there", a->version, b->version);
    /* Another build may render other numbers under the same version: its
     * points are not this one's (resume and merge refuse; a baseline may
     * come from another build, which is what it is for). */
    if (how != SWEEP_JOIN_BASELINE && strcmp(a->build, b->build) != 0)
        DIFF("build: %s here, %s there (another ssaoval build: its shaders or code differ)",
             a->build[0] ? a->build : "none recorded", b->build[0] ? b->build : "none recorded");
    if (a->scene_count != b->scene_count)
        DIFF("scenes: %d here, %d there", a->scene_count, b->scene_count);
    for (int i = 0; i < a->scene_count; i++) {
        const sweep_scene *x = &a->scenes[i], *y = &b->scenes[i];
        if (strcmp(x->name, y->name) != 0)
            DIFF("scenes[%d].name: %s here, %s there", i, x->name, y->name);
        if (strcmp(x->scene_hash, y->scene_hash) != 0)
            DIFF("scenes[%d] (%s): the scene's files differ (content hash %s here, %s there)", i,
                 x->name, x->scene_hash, y->scene_hash);
        if (x->width != y->width || x->height != y->height)
            DIFF("scenes[%d] (%s).size: %dx%d here, %dx%d there", i, x->name, x->width,
                 x->height, y->width, y->height);
        if (strcmp(x->camera_world, y->camera_world) != 0)
            DIFF("scenes[%d] (%s): the camera differs (%s here, %s there)", i, x->name,
                 x->camera_world, y->camera_world);
        if (strcmp(x->path_json, y->path_json) != 0)
            DIFF("scenes[%d] (%s): the camera path differs", i, x->name);
        if (x->ao_radius != y->ao_radius)
            DIFF("scenes[%d] (%s): radius %.9g here, %.9g there", i, x->name, x->ao_radius,
                 y->ao_radius);
    }
    if (a->ref_stderr != b->ref_stderr || a->ref_max_spp != b->ref_max_spp ||
        a->ref_seed != b->ref_seed)
        DIFF("reference: stderr %g, max_spp %d, seed %u here; %g, %d, %u there", a->ref_stderr,
             a->ref_max_spp, a->ref_seed, b->ref_stderr, b->ref_max_spp, b->ref_seed);
    int paths = 0;
    for (int i = 0; i < a->scene_count; i++)
        paths |= a->scenes[i].frames > 0;
    if (paths && (a->ref_path_stderr != b->ref_path_stderr || a->ref_path_max_spp != b->ref_path_max_spp))
        DIFF("reference.path_stderr, path_max_spp: %g, %d here; %g, %d there", a->ref_path_stderr,
             a->ref_path_max_spp, b->ref_path_stderr, b->ref_path_max_spp);
    char ssa[512], ssb[512];
    rtao_ss_flags(&a->ref_ss, ssa, sizeof ssa);
    rtao_ss_flags(&b->ref_ss, ssb, sizeof ssb);
    if (strcmp(ssa, ssb) != 0)
        DIFF("reference.screen_space: '%s' here, '%s' there", ssa[0] ? ssa + 1 : "off",
             ssb[0] ? ssb + 1 : "off");
    if (a->seed_count != b->seed_count || memcmp(a->seeds, b->seeds, (size_t)a->seed_count * sizeof *a->seeds))
        DIFF("ssao.seed: %d seeds from %u here, %d from %u there", a->seed_count, a->seeds[0],
             b->seed_count, b->seeds[0]);
    if (a->race != b->race)
        DIFF("ssao.seed: %s here, %s there", a->race ? "raced" : "listed", b->race ? "raced" : "listed");
    if (a->converged_kernel != b->converged_kernel)
        DIFF("converged.kernel: %d here, %d there", a->converged_kernel, b->converged_kernel);
    if (how == SWEEP_JOIN_BASELINE)
        return 0;
    if (a->repeat != b->repeat)
        DIFF("ssao.repeat: %d here, %d there", a->repeat, b->repeat);
    if (a->gl != b->gl || a->gpu != b->gpu)
        DIFF("gl, gpu: timed on another backend or device (%s %d here, %s %d there)",
             a->gl == SSAO_GL_EGL ? "egl" : "osmesa", a->gpu, b->gl == SSAO_GL_EGL ? "egl" : "osmesa",
             b->gpu);
    if (a->renderer_count != b->renderer_count)
        DIFF("methods of the sweep's own: %d here, %d there", a->renderer_count, b->renderer_count);
    for (int i = 0; i < a->renderer_count; i++) {
        const sweep_renderer *x = &a->renderers[i], *y = &b->renderers[i];
        if (strcmp(x->name, y->name) != 0 || x->kind != y->kind || x->param_count != y->param_count)
            DIFF("renderers[%d]: %s here, %s there", i, x->name, y->name);
        /* Shards of one sweep come from one shader and one command; a
         * resume renders the points of an edited one again instead. */
        if (how == SWEEP_JOIN_SAME && strcmp(x->source_hash, y->source_hash) != 0)
            DIFF("%s: its sources differ (hash %s here, %s there: the shader, pipe or script "
                 "was edited)", x->name, x->source_hash, y->source_hash);
    }
    if (a->point_count != b->point_count)
        DIFF("points: %d here, %d there", a->point_count, b->point_count);
    for (int i = 0; i < a->point_count; i++) {
        const sweep_point *x = &a->points[i], *y = &b->points[i];
        if (x->scene != y->scene || strcmp(x->id, y->id) != 0 || x->radius != y->radius ||
            !sweep_same_settings(x, y, 1))
            DIFF("points[%d]: %s/%s here, %s/%s there", i, a->scenes[x->scene].name, x->id,
                 b->scenes[y->scene].name, y->id);
    }
    return 0;
#undef DIFF
}
