/* sweep_record: what a point's files say they were made for, and the check
 * that a file is the plan's point. A folder's points may come from another
 * build, another size or another camera (a fresh sweep killed after it
 * wrote plan.json over an old folder, a shard copied by hand): their
 * numbers are another experiment's, and a resume, merge, gate or report
 * that took them would give a wrong verdict with exit 0. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>

#include "sweep.h"

/* The point's settings as one canonical string: every number plan.json
 * keeps (round-trip exact), then its method's settings or its renderer's
 * parameters, by name. */
static void point_text(const sweep_plan *p, const sweep_point *q, char *out, size_t size)
{
    size_t at = 0;
#define ADD(f)                                                                              \
    if (at < size)                                                                          \
        at += (size_t)snprintf(out + at, size - at, "%s" #f "=%.17g", at ? " " : "", (double)q->f);
    SWEEP_POINT_NUMBERS(ADD)
#define ADD_SET(f) if (q->f) ADD(f)
    SWEEP_POINT_MOTION(ADD_SET)
#undef ADD_SET
#undef ADD
    const sweep_renderer *r = sweep_point_renderer(p, q);
    const ssao_method_info *mi = r ? NULL : ssao_method_get(q->method);
    int n = r ? r->param_count : mi ? mi->param_count : 0;
    for (int k = 0; k < n && at < size; k++)
        at += (size_t)snprintf(out + at, size - at, " %s=%.17g", r ? r->params[k] : mi->param[k].key,
                               q->params[k]);
}

/* The record's keys, in the order a difference is named. */
enum { REC_BUILD, REC_VERSION, REC_SCENE, REC_SCENE_HASH, REC_SIZE, REC_CAMERA, REC_REFERENCE,
       REC_TIMING, REC_POINT, REC_RENDERER, REC_COUNT };
static const char *const REC_KEYS[REC_COUNT] = {
    [REC_BUILD] = "build",         [REC_VERSION] = "version",  [REC_SCENE] = "scene",
    [REC_SCENE_HASH] = "scene_hash", [REC_SIZE] = "size",      [REC_CAMERA] = "camera",
    [REC_REFERENCE] = "reference", [REC_TIMING] = "timing",    [REC_POINT] = "settings",
    [REC_RENDERER] = "renderer_hash"};

static void record_value(const sweep_plan *p, const sweep_point *q, int k, char *out, size_t size)
{
    const sweep_scene *sc = &p->scenes[q->scene];
    const sweep_renderer *r = sweep_point_renderer(p, q);
    switch (k) {
    case REC_BUILD: snprintf(out, size, "%s", p->build); break;
    case REC_VERSION: snprintf(out, size, "%s", p->version); break;
    case REC_SCENE: snprintf(out, size, "%s/%s", sc->name, q->id); break;
    case REC_SCENE_HASH: snprintf(out, size, "%s", sc->scene_hash); break;
    case REC_SIZE: snprintf(out, size, "%dx%d", sc->width, sc->height); break;
    case REC_CAMERA:
        /* A path view's: the last frame's, and the path (hashed) that
         * leads there. */
        if (sc->path_json[0])
            snprintf(out, size, "%s path=%016llx", sc->camera_world,
                     (unsigned long long)scene_hash_bytes(SCENE_HASH_SEED, sc->path_json,
                                                          strlen(sc->path_json)));
        else
            snprintf(out, size, "%s", sc->camera_world);
        break;
    case REC_REFERENCE:
    {
        char ss[512];
        rtao_ss_flags(&p->ref_ss, ss, sizeof ss);
        int n = snprintf(out, size, "stderr=%.17g max_spp=%d seed=%u%s%s", p->ref_stderr,
                         p->ref_max_spp, p->ref_seed, ss[0] ? " screen_space=" : "", ss[0] ? ss + 1 : "");
        /* A path view's frames' references too. */
        if (sc->frames && n > 0 && (size_t)n < size)
            snprintf(out + n, size - (size_t)n, " path_stderr=%.17g path_max_spp=%d",
                     p->ref_path_stderr, p->ref_path_max_spp);
    }
        break;
    case REC_TIMING:
        snprintf(out, size, "repeat=%d gl=%d gpu=%d converged_kernel=%d", p->repeat, (int)p->gl,
                 p->gpu, p->converged_kernel);
        break;
    case REC_POINT: point_text(p, q, out, size); break;
    default: snprintf(out, size, "%s", r ? r->source_hash : ""); break;
    }
}

cJSON *sweep_point_record(const sweep_plan *p, const sweep_point *q)
{
    cJSON *o = cJSON_CreateObject();
    char v[1024];
    for (int k = 0; o && k < REC_COUNT; k++) {
        record_value(p, q, k, v, sizeof v);
        cJSON_AddStringToObject(o, REC_KEYS[k], v);
    }
    return o;
}

int sweep_point_record_check(const sweep_plan *p, const sweep_point *q, const cJSON *record,
                             char *what, size_t size)
{
    if (!cJSON_IsObject(record)) {
        snprintf(what, size, "made_for: none (written by another ssaoval, or not by a sweep)");
        return -1;
    }
    char want[1024];
    for (int k = 0; k < REC_COUNT; k++) {
        const cJSON *have = cJSON_GetObjectItemCaseSensitive(record, REC_KEYS[k]);
        record_value(p, q, k, want, sizeof want);
        if (!cJSON_IsString(have) || strcmp(have->valuestring, want) != 0) {
            snprintf(what, size, "made_for.%s: '%.300s' in the point's file, '%.300s' in plan.json",
                     REC_KEYS[k], cJSON_IsString(have) ? have->valuestring : "none", want);
            return -1;
        }
    }
    return 0;
}
