/* camera_path: keyframed poses sampled at frames (camera_path.h). */
#include "camera_path.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jsonout.h"

static int read_vec(const cJSON *o, const char *key, int required, const char *file, const char *where,
                    double out[3], ao_error *err)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!a && !required)
        return 1;
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != 3) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s.%s: expected [X, Y, Z]", file, where, key);
        return 0;
    }
    int ok = 1;
    for (int c = 0; c < 3; c++) {
        char w[200];
        snprintf(w, sizeof w, "%s.%s[%d]", where, key, c);
        ok &= jsonout_get_number(cJSON_GetArrayItem(a, c), -SCENE_MAX_COORD, SCENE_MAX_COORD, 0, file, w,
                                 &out[c], err);
    }
    return ok;
}

/* o's number `key` in [lo, hi] into *out: 1 when good. Missing, it is the
 * problem `need` says, or with need NULL optional (1, *out as it was). */
static int read_number(const cJSON *o, const char *key, const char *need, double lo, double hi, int integer,
                       const char *file, const char *where, double *out, ao_error *err)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!v) {
        if (need)
            ao_error_add(err, AO_ERR_INPUT, "%s: %s: %s", file, where, need);
        return !need;
    }
    char w[200];
    snprintf(w, sizeof w, "%s.%s", where, key);
    return jsonout_get_number(v, lo, hi, integer, file, w, out, err);
}

int camera_path_read(const cJSON *o, const char *file, const char *where, camera_path *out, ao_error *err)
{
    memset(out, 0, sizeof *out);
    static const char *const keys[] = {"keyframes", "frames", "fps", "interpolation", "camera", "animation", NULL};
    static const char *const key_keys[] = {"t", "look_from", "look_at", "up", "yfov", NULL};
    if (!cJSON_IsObject(o)) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected a path {\"keyframes\", \"frames\", \"fps\"}", file,
                     where);
        return -1;
    }
    if (!jsonout_check_keys(o, keys, file, where, err))
        return -1;
    double v = 0;
    int ok = read_number(o, "frames", "a path needs \"frames\"", 1, CAMERA_PATH_MAX_FRAMES, 1, file, where, &v, err);
    out->frames = (int)v;
    out->fps = 24;
    ok &= read_number(o, "fps", NULL, 1e-3, 1e4, 0, file, where, &out->fps, err);
    const cJSON *in = cJSON_GetObjectItemCaseSensitive(o, "interpolation");
    if (in) {
        if (cJSON_IsString(in) && !strcmp(in->valuestring, "linear"))
            out->interp = CAMERA_PATH_LINEAR;
        else if (cJSON_IsString(in) && !strcmp(in->valuestring, "catmull-rom"))
            out->interp = CAMERA_PATH_CATMULL_ROM;
        else
            ao_error_add(err, AO_ERR_INPUT, "%s: %s.interpolation: expected \"linear\" or \"catmull-rom\"", file,
                         where), ok = 0;
    }
    const cJSON *cam = cJSON_GetObjectItemCaseSensitive(o, "camera"),
                *anim = cJSON_GetObjectItemCaseSensitive(o, "animation");
    const cJSON *ks = cJSON_GetObjectItemCaseSensitive(o, "keyframes");
    if (cam || anim) {
        /* A glTF camera's animation: the scene says where it goes. */
        if (ks || in) {
            ao_error_add(err, AO_ERR_INPUT, "%s: %s: give keyframes, or a glTF camera and its animation, "
                         "not both", file, where);
            return -1;
        }
        out->gltf = 1, out->gltf_camera = -1;
        if (cJSON_IsString(cam) && cam->valuestring[0] && strlen(cam->valuestring) < sizeof out->gltf_camera_name) {
            snprintf(out->gltf_camera_name, sizeof out->gltf_camera_name, "%s", cam->valuestring);
        } else {
            v = -1;
            ok &= read_number(o, "camera", "an animation needs \"camera\" (an index or a name)", 0, 1e6, 1, file,
                              where, &v, err);
            out->gltf_camera = (int)v;
        }
        v = 0;
        ok &= read_number(o, "animation", "a camera path from the file needs \"animation\"", 0, 1e6, 1, file,
                          where, &v, err);
        out->gltf_animation = (int)v;
        return ok ? 0 : -1;
    }
    int n = cJSON_IsArray(ks) ? cJSON_GetArraySize(ks) : 0;
    if (n < 1 || n > CAMERA_PATH_MAX_KEYS) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s.keyframes: expected a list of 1 to %d keyframes", file, where,
                     CAMERA_PATH_MAX_KEYS);
        return -1;
    }
    for (int k = 0; k < n; k++) {
        const cJSON *e = cJSON_GetArrayItem(ks, k);
        camera_key *key = &out->keys[k];
        char kw[160];
        snprintf(kw, sizeof kw, "%s.keyframes[%d]", where, k);
        if (!cJSON_IsObject(e) || !jsonout_check_keys(e, key_keys, file, kw, err)) {
            if (!cJSON_IsObject(e))
                ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected {\"t\", \"look_from\", \"look_at\"}", file, kw);
            ok = 0;
            continue;
        }
        ok &= read_number(e, "t", "a keyframe needs \"t\" (seconds)", -1e9, 1e9, 0, file, kw, &key->t, err);
        ok &= read_vec(e, "look_from", 1, file, kw, key->look_from, err);
        ok &= read_vec(e, "look_at", 1, file, kw, key->look_at, err);
        ok &= read_vec(e, "up", 0, file, kw, key->up, err);
        ok &= read_number(e, "yfov", NULL, 1e-6, nextafter(SCENE_MAX_YFOV_DEG, 0), 0, file, kw, &key->yfov_deg, err);
        if (ok && k > 0 && !(key->t > out->keys[k - 1].t))
            ao_error_add(err, AO_ERR_INPUT, "%s: %s.t: %g, not after the keyframe before (%g)", file, kw, key->t,
                         out->keys[k - 1].t), ok = 0;
    }
    out->key_count = n;
    return ok ? 0 : -1;
}

/* Uniform Catmull-Rom through p1 and p2 (p0, p3 their neighbours) at s. */
static double catmull_rom(double p0, double p1, double p2, double p3, double s)
{
    double s2 = s * s, s3 = s2 * s;
    return 0.5 * (2 * p1 + (p2 - p0) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s2 + (3 * p1 - p0 - 3 * p2 + p3) * s3);
}

double camera_path_time(const camera_path *p, int k)
{
    return (p->gltf ? 0 : p->keys[0].t) + k / p->fps;
}

void camera_path_frame(const camera_path *p, int k, int w, int h, scene_camera_desc *out)
{
    memset(out, 0, sizeof *out);
    out->width = w, out->height = h;
    if (p->gltf) /* the scene's animation gives the pose (scene_load_desc.anim_*) */
        return;
    out->has_look = 1;
    double t = camera_path_time(p, k);
    int n = p->key_count, i = 0;
    while (i + 1 < n && p->keys[i + 1].t <= t)
        i++;
    const camera_key *a = &p->keys[i], *b = &p->keys[i + 1 < n ? i + 1 : i];
    double s = b != a ? (t - a->t) / (b->t - a->t) : 0;
    s = s < 0 ? 0 : s > 1 ? 1 : s;
    const camera_key *a0 = &p->keys[i > 0 ? i - 1 : i], *b1 = &p->keys[i + 2 < n ? i + 2 : (i + 1 < n ? i + 1 : i)];
    for (int c = 0; c < 3; c++) {
        if (p->interp == CAMERA_PATH_CATMULL_ROM) {
            out->look_from[c] = catmull_rom(a0->look_from[c], a->look_from[c], b->look_from[c], b1->look_from[c], s);
            out->look_at[c] = catmull_rom(a0->look_at[c], a->look_at[c], b->look_at[c], b1->look_at[c], s);
        } else {
            out->look_from[c] = a->look_from[c] + s * (b->look_from[c] - a->look_from[c]);
            out->look_at[c] = a->look_at[c] + s * (b->look_at[c] - a->look_at[c]);
        }
    }
    /* up: the keys' (0,1,0 when unset), blended; yfov likewise. */
    double ua[3], ub[3];
    for (int c = 0; c < 3; c++) {
        int za = !a->up[0] && !a->up[1] && !a->up[2], zb = !b->up[0] && !b->up[1] && !b->up[2];
        ua[c] = za ? (c == 1) : a->up[c], ub[c] = zb ? (c == 1) : b->up[c];
        out->up[c] = ua[c] + s * (ub[c] - ua[c]);
    }
    out->has_up = 1;
    double ya = a->yfov_deg > 0 ? a->yfov_deg : 60, yb = b->yfov_deg > 0 ? b->yfov_deg : 60;
    out->yfov_deg = ya + s * (yb - ya);
}

int camera_path_descs(const camera_path *p, const char *scene_path, int w, int h, scene_camera_desc *out,
                      ao_error *err)
{
    if (!p->gltf) {
        for (int k = 0; k < p->frames; k++)
            camera_path_frame(p, k, w, h, &out[k]);
        return 0;
    }
    /* The scene again, its cameras' poses at every frame's time under the
     * path's animation. */
    double *times = malloc((size_t)p->frames * sizeof *times);
    if (!times) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    for (int k = 0; k < p->frames; k++)
        times[k] = camera_path_time(p, k);
    scene_load_desc ld = {.animation = p->gltf_animation, .anim_times = times, .anim_count = p->frames,
                          .anim_camera = p->gltf_camera, .anim_camera_name = p->gltf_camera_name};
    scene *s = scene_load(scene_path, &ld, err);
    free(times);
    if (!s)
        return -1;
    int index = s->camera_poses ? s->camera_pose_index : -1;
    if (index < 0) {
        if (p->gltf_camera >= 0)
            ao_error_set(err, AO_ERR_INPUT, "path.camera: %s has no camera %d (it has %u)", scene_path,
                         p->gltf_camera, s->camera_count);
        else
            ao_error_set(err, AO_ERR_INPUT, "path.camera: %s has no camera named '%s'", scene_path,
                         p->gltf_camera_name);
        scene_destroy(s);
        return -1;
    }
    for (int k = 0; k < p->frames; k++) {
        /* The file's camera where its animation has it at this time. */
        const double *pose = &s->camera_poses[(size_t)k * 9];
        out[k] = (scene_camera_desc){.has_look = 1, .has_up = 1, .width = w, .height = h,
                                     .yfov_deg = s->cameras[index].yfov * 180 / M_PI};
        for (int a = 0; a < 3; a++)
            out[k].look_from[a] = pose[a], out[k].look_at[a] = pose[a] + pose[3 + a], out[k].up[a] = pose[6 + a];
    }
    scene_destroy(s);
    return 0;
}
