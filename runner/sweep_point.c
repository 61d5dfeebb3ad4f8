/* sweep_point: a drawn point scored against its reference and written: its
 * PNGs, EXR and JSON (settings, metrics, timing, machine, provenance). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <sched.h>
#include <unistd.h>

#include "external.h"
#include "meta_keys.h"
#include "point_renderer.h"
#include "result_keys.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "metric_motion.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include "sweep.h"
#include "sweep_run.h"
#include "sweep_scene.h"
#include "build_id.h"
#include "version.h"

/* ---- one point ---------------------------------------------------------- */

static double meta_num(const image *img, const char *key)
{
    const char *v = image_get_meta(img, key);
    return v ? atof(v) : NAN;
}

/* Compares channel ao of test with the reference channels of radius r. */
static int compare_to_ref(const image *test, const image *ref, double r, metric_result *m,
                          metric_images *scored, ao_error *err)
{
    char an[64], sn[64];
    rtao_channels_of(ref, r, an, sn);
    metric_images in = metric_images_of(test, NULL, ref, an);
    if (scored)
        *scored = in;
    if (!in.test || !in.ref) {
        ao_error_set(err, AO_ERR_INTERNAL, "reference channel %s missing or size differs", an);
        return -1;
    }
    metric_desc md = {0};
    if (metric_compare(&in, &md, m, err) != 0)
        return -1;
    if (m->mask_disagree_fraction > METRIC_MAX_MASK_DISAGREE) {
        ao_error_set(err, AO_ERR_INPUT, "SSAO and the reference disagree on what is surface at "
                     "%ld pixels, %.1f%% of it (over %.0f%%): this view is outside what one of "
                     "them renders", m->mask_disagree, 100 * m->mask_disagree_fraction,
                     100 * METRIC_MAX_MASK_DISAGREE);
        return -1;
    }
    return 0;
}

/* "A=1,B=2" -> {"A": 1, "B": 2} */
static cJSON *pairs_json(const char *text)
{
    cJSON *o = cJSON_CreateObject();
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", text ? text : "");
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '=');
        if (eq) {
            *eq = '\0';
            cJSON_AddNumberToObject(o, tok, atof(eq + 1));
        }
    }
    return o;
}

/* What a time was measured on (reports/README.md, "Timing"): the CPU's
 * model, the cores this process may run on (its affinity: a `taskset -c
 * 0` run has 1), llvmpipe's thread count (LP_NUM_THREADS, "" when unset),
 * the GL renderer and version. Times compare only between rows that agree
 * on all of them. */
static cJSON *machine_json(const image *img)
{
    cJSON *m = cJSON_CreateObject();
    char model[256] = "";
    FILE *f = fopen("/proc/cpuinfo", "r");
    for (char line[512]; f && !model[0] && fgets(line, sizeof line, f);)
        if (strncmp(line, "model name", 10) == 0 && strchr(line, ':')) {
            const char *v = strchr(line, ':') + 1;
            v += strspn(v, " \t");
            snprintf(model, sizeof model, "%.*s", (int)strcspn(v, "\n"), v);
        }
    if (f)
        fclose(f);
    cJSON_AddStringToObject(m, "cpu", model);
    cpu_set_t set;
    CPU_ZERO(&set);
    cJSON_AddNumberToObject(m, "cores", sched_getaffinity(0, sizeof set, &set) == 0
                                            ? CPU_COUNT(&set) : sysconf(_SC_NPROCESSORS_ONLN));
    const char *lp = getenv("LP_NUM_THREADS");
    cJSON_AddStringToObject(m, "lp_num_threads", lp ? lp : "");
    static const char *const gl[][2] = {{"gl_renderer", META_GL_RENDERER},
                                        {"gl_version", META_GL_VERSION}};
    for (int k = 0; k < 2; k++) {
        const char *v = image_get_meta(img, gl[k][1]);
        cJSON_AddStringToObject(m, gl[k][0], v ? v : "");
    }
    return m;
}

/* A point's timing (reports/README.md, "Timing"): the median frame time of
 * the AO's passes by the renderer's clock and its quartiles over the
 * rounds, the same by wall and CPU clock, the composite apart, per pass. */
static cJSON *timing_json(const image *img, const sweep_plan *p)
{
    static const char *const nums[][2] = {
        {"frame_seconds", "frame_seconds"}, {"frame_q1", "frame_q1"},       {"frame_q3", "frame_q3"},
        {"wall_frame_seconds", "wall_frame"}, {"wall_q1", "wall_q1"},       {"wall_q3", "wall_q3"},
        {"cpu_frame_seconds", "cpu_frame"}, {"cpu_q1", "cpu_q1"},           {"cpu_q3", "cpu_q3"},
        {"composite_seconds", "composite"}, {"rounds", "rounds"}};
    cJSON *t = cJSON_CreateObject();
    char key[64];
    for (size_t i = 0; i < sizeof nums / sizeof *nums; i++) {
        snprintf(key, sizeof key, "ssaoval.timing.%s", nums[i][1]);
        jsonout_number(t, nums[i][0], meta_num(img, key));
    }
    cJSON_AddItemToObject(t, "pass_seconds", pairs_json(image_get_meta(img, META_TIMING_PASS_SECONDS)));
    cJSON_AddNumberToObject(t, "repeat", p->repeat);
    static const char *const strs[] = {"method", "clock", "order"};
    for (size_t i = 0; i < 3; i++) {
        snprintf(key, sizeof key, "ssaoval.timing.%s", strs[i]);
        const char *v = image_get_meta(img, key);
        cJSON_AddStringToObject(t, strs[i], v ? v : "");
    }
    return t;
}

/* What produced a point: the tool, the scene's files, the camera in world
 * coordinates, the SSAO's shaders and GL renderer, and the reference it is
 * measured against, as the images record them. */
static cJSON *provenance_json(const image *img, const image *ref, const char *ref_path)
{
    static const char *const ssao_keys[] = {"scene_hash", "camera", "shader_hash", "pipe",
                                            "pipe_hash", "pipe_uniforms", "ao_fragment",
                                            "ao_fragment_hash", "renderer", "renderer_hash",
                                            "command", "gl_renderer", "gl_version",
                                            "depth_format", "reversed_z", "normals", "diffuse_k"};
    static const char *const ref_keys[] = {"radii", "spp", "replicates", "target_stderr",
                                           "max_spp", "pilot_spp", "seed", "estimator",
                                           "sampler", "normal", "stderr_rule", "camera"};
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "version", SSAOVAL_VERSION);
    cJSON_AddStringToObject(o, "build", ssaoval_build_id);
    cJSON_AddNumberToObject(o, "metrics", METRIC_DEFINITIONS);
    char key[64];
    for (size_t i = 0; i < sizeof ssao_keys / sizeof *ssao_keys; i++) {
        snprintf(key, sizeof key, "ssaoval.%s", ssao_keys[i]);
        const char *v = image_get_meta(img, key);
        if (v)
            cJSON_AddStringToObject(o, ssao_keys[i], v);
    }
    cJSON *r = cJSON_AddObjectToObject(o, "reference");
    cJSON_AddStringToObject(r, "path", ref_path);
    for (size_t i = 0; i < sizeof ref_keys / sizeof *ref_keys; i++) {
        snprintf(key, sizeof key, "ssaoval.%s", ref_keys[i]);
        const char *v = image_get_meta(ref, key);
        if (v)
            cJSON_AddStringToObject(r, ref_keys[i], v);
    }
    return o;
}

/* A path view's point in motion (metrics/README.md, "In motion"): each
 * frame's error against its own reference, the flicker (consecutive
 * frames) and the view consistency (frames half the path apart), into the
 * row's metrics (sweep.h's SWEEP_MOTION_FIELDS) and, in full, "motion";
 * with strip, every frame's AO, its reference's and the mask, one frame
 * below the other (SWEEP_FRAMES_SUFFIX: what the report plays). */
static int motion_json(const sweep_plan *p, const sweep_point *q, const scene_ctx *c,
                       image *const *frames, cJSON *metrics, cJSON *row, const char *strip,
                       ao_error *err)
{
    int n = c->frames, w = p->scenes[q->scene].width, h = p->scenes[q->scene].height;
    metric_frame *f = calloc((size_t)n, sizeof *f);
    image *st = strip ? image_create(w, h * n, err) : NULL;
    float *sch[3] = {0};
    static const char *const STRIP[3] = {"ao", "ref", "mask"};
    for (int k = 0; st && k < 3; k++)
        sch[k] = image_add_channel(st, STRIP[k], 1);
    cJSON *mo = cJSON_CreateObject();
    cJSON *curve = cJSON_AddArrayToObject(mo, "per_frame_rmse");
    int rc = f && (st || !strip) && (!st || (sch[0] && sch[1] && sch[2])) ? 0 : -1;
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    double sum = 0, worst = -1;
    int worst_at = 0;
    for (int k = 0; rc == 0 && k < n; k++) {
        const image *ref = c->frame_refs[k];
        /* Scored as the still frame is: a frame whose surface is not the
         * reference's is refused, not measured. */
        metric_result m;
        metric_images in;
        if ((rc = compare_to_ref(frames[k], ref, q->radius, &m, &in, err)) != 0) {
            ao_error_prefix(err, "frame %d: ", k);
            break;
        }
        const float *depth = image_channel(ref, "depth");
        if (!depth) {
            ao_error_set(err, AO_ERR_INTERNAL, "frame %d: the reference has no depth", k);
            rc = -1;
            break;
        }
        jsonout_add_number(curve, m.all.rmse);
        sum += m.all.rmse;
        if (m.all.rmse > worst)
            worst = m.all.rmse, worst_at = k;
        f[k] = (metric_frame){.cam = &c->cams[k], .test = in.test, .ref = in.ref,
                              .ref_stderr = in.ref_stderr, .depth = depth, .mask = in.ref_mask,
                              .test_mask = in.test_mask, .truth_samples = c->frame_samples[k]};
        for (size_t i = 0, o = (size_t)k * w * h; st && i < (size_t)w * h; i++) {
            sch[0][o + i] = in.test[i], sch[1][o + i] = in.ref[i];
            sch[2][o + i] = in.ref_mask ? in.ref_mask[i] : 1;
        }
    }
    metric_path_change ch[2] = {{NAN, NAN, -1, NAN, NAN, NAN, 0}, {NAN, NAN, -1, NAN, NAN, NAN, 0}};
    static const char *const names[2] = {"flicker", "consistency"};
    for (int s = 0; rc == 0 && s < 2; s++) {
        int step = s == 0 ? 1 : n / 2;
        if (s == 1 && step < 2)
            break; /* too short a path for frames far apart */
        metric_change_sum cs = {0};
        cJSON *pairs = s == 0 ? cJSON_AddArrayToObject(mo, "per_pair_flicker") : NULL;
        for (int a = 0; rc == 0 && a + step < n; a++) {
            metric_change mc;
            if ((rc = metric_change_between(&f[a], &f[a + step], &mc, err)) != 0)
                break;
            metric_change_add(&cs, &mc, a);
            if (pairs)
                jsonout_add_number(pairs, mc.pixels > 0 && mc.resolved ? mc.change : NAN);
        }
        ch[s] = metric_change_total(&cs);
        cJSON *o = cJSON_AddObjectToObject(mo, names[s]);
        jsonout_number(o, "value", ch[s].value);
        jsonout_number(o, "worst", ch[s].worst);
        cJSON_AddNumberToObject(o, "step", step);
        jsonout_number(o, "truth_noise", ch[s].truth_noise);
        jsonout_number(o, "truth_excess", ch[s].truth_excess);
        jsonout_number(o, "truth_rejected", ch[s].truth_rejected);
        if (!ch[s].resolved && isfinite(ch[s].truth_noise))
            cJSON_AddStringToObject(o, SWEEP_NOT_MEASURED_KEY, SWEEP_NOT_MEASURED_WHY);
    }
    if (rc == 0) {
        cJSON_AddNumberToObject(mo, "frames", n);
        cJSON_AddNumberToObject(mo, "worst_frame", worst_at);
        jsonout_number(metrics, "flicker", ch[0].value);
        jsonout_number(metrics, "consistency", ch[1].value);
        jsonout_number(metrics, "path_rmse", sum / n);
        jsonout_number(metrics, "path_rmse_worst", worst);
        cJSON_AddItemToObject(row, ROW_MOTION, mo);
        mo = NULL;
        if (st) {
            image_set_metaf(st, META_FRAMES, "%d", n);
            rc = image_write_exr(st, strip, err);
        }
    }
    cJSON_Delete(mo);
    image_destroy(st);
    free(f);
    return rc;
}

/* Scores a point's image against the reference and writes it: its PNGs,
 * EXR and JSON, all or none. */
int sweep_point_finish(const sweep_plan *p, const sweep_point *q, const scene_ctx *c, image *img,
                       image *const *frames, const char *dir, ao_error *err)
{
    char path[1400];
    int rc = 0;
    fs_stage_begin(); /* the PNGs, the EXR and the JSON of the point: all or none */
    if (q->is_default) {
        static const char *const on[3] = {"phong.R", "phong.G", "phong.B"};
        static const char *const off[3] = {"phong_noao.R", "phong_noao.G", "phong_noao.B"};
        sweep_point_path(dir, p, q, ".phong.png", path, sizeof path);
        rc |= image_write_png(img, on, 3, path, err);
        sweep_point_path(dir, p, q, ".phong_noao.png", path, sizeof path);
        rc |= image_write_png(img, off, 3, path, err);
        for (int k = 0; k < 3; k++)
            image_remove_channel(img, on[k]), image_remove_channel(img, off[k]);
    }
    if (!q->converged) { /* what the report's plot opens (report_svg.h) */
        static const char *const ao[1] = {"ao"};
        sweep_point_path(dir, p, q, ".ao.png", path, sizeof path);
        rc |= image_write_png(img, ao, 1, path, err);
    }
    metric_result m;
    rc = rc ? rc : compare_to_ref(img, c->ref, q->radius, &m, NULL, err);
    if (rc == 0) {
        image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
        image_set_meta(img, META_SCENE, p->scenes[q->scene].path);
        point_renderer_of(p, q)->record_provenance(p, q, img);
        sweep_point_path(dir, p, q, ".exr", path, sizeof path);
        rc = image_write_exr(img, path, err);
    }
    if (rc == 0) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, ROW_SCENE, p->scenes[q->scene].name);
        cJSON_AddStringToObject(o, ROW_ID, q->id);
        cJSON_AddBoolToObject(o, ROW_CONVERGED, q->converged);
        cJSON_AddBoolToObject(o, ROW_IS_DEFAULT, q->is_default);
        cJSON_AddItemToObject(o, ROW_SETTINGS, point_renderer_of(p, q)->settings(p, q));
        cJSON *mj = cJSON_AddObjectToObject(o, ROW_METRICS);
        metric_result_to_json(&m, mj);
        if (frames) {
            /* The first seed's frames are what the report plays. */
            char strip[1400];
            sweep_point_path(dir, p, q, SWEEP_FRAMES_SUFFIX, strip, sizeof strip);
            rc = motion_json(p, q, c, frames, mj, o, q->first_seed ? strip : NULL, err);
        }
        cJSON_AddItemToObject(o, ROW_TIMING, timing_json(img, p));
        cJSON_AddItemToObject(o, ROW_MACHINE, machine_json(img));
        jsonout_number(o, ROW_FETCHES_PER_PIXEL, meta_num(img, META_FETCHES_PER_PIXEL));
        const char *gl = image_get_meta(img, META_GL_RENDERER);
        cJSON_AddStringToObject(o, ROW_GL_RENDERER, gl ? gl : "");
        const char *backend = image_get_meta(img, META_GL_BACKEND);
        cJSON_AddStringToObject(o, ROW_GL_BACKEND, backend ? backend : "");
        cJSON_AddStringToObject(o, ROW_REFERENCE, c->ref_path);
        /* Whose mask and depth the image was scored on: its own (its
         * mask_disagree is measured; a command's with its "depth"), or the
         * reference's (a command's without: its primary hits are not
         * known, its mask_disagree is 0 by construction, not a
         * measurement). */
        const sweep_renderer *mr = sweep_point_renderer(p, q);
        cJSON_AddStringToObject(o, ROW_MASK, point_renderer_of(p, q)->own_mask || (mr && mr->depth[0])
                                                 ? "own" : "reference");
        cJSON_AddStringToObject(o, ROW_VERSION, SSAOVAL_VERSION);
        const sweep_renderer *own = sweep_point_renderer(p, q);
        if (own) /* an edited shader or script is rendered again (made_for says it too) */
            cJSON_AddStringToObject(o, ROW_RENDERER_HASH, own->source_hash);
        /* What resume, collect, merge, gate and report check it against. */
        cJSON_AddItemToObject(o, ROW_MADE_FOR, sweep_point_record(p, q));
        cJSON_AddItemToObject(o, ROW_PROVENANCE, provenance_json(img, c->ref, c->ref_path));
        sweep_point_path(dir, p, q, ".json", path, sizeof path);
        if (rc == 0)
            rc = jsonout_write(o, path, err); /* last: its presence marks the point done */
        cJSON_Delete(o);
    }
    if (fs_stage_end(rc == 0, err) != 0)
        rc = -1;
    return rc;
}
