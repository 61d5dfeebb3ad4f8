/* sweep_run: references (cached by content hash), points, shards, jobs,
 * resume. */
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
#include "point_renderer.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include "sweep.h"
#include "sweep_run.h"
#include "sweep_scene.h"
#include "build_id.h"
#include "version.h"

/* ---- the reference cache ------------------------------------------------ */

static int scene_radii(const sweep_plan *p, int si, rtao_desc *rd, ao_error *err)
{
    rd->radius_count = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        if (q->scene != si)
            continue;
        int seen = 0;
        for (int k = 0; k < rd->radius_count; k++)
            seen |= rd->radii[k] == q->radius;
        if (seen)
            continue;
        if (rd->radius_count == RTAO_MAX_RADII) {
            ao_error_set(err, AO_ERR_INPUT, "%s: ssao.radius_scale: more than %d radii",
                         p->source, RTAO_MAX_RADII);
            return -1;
        }
        rd->radii[rd->radius_count++] = q->radius;
    }
    return 0;
}

/* A view that sees almost no surface measures nothing: refused before any
 * SSAO point is rendered (SWEEP_MIN_SURFACE). */
static int check_view_surface(const sweep_scene *sc, const image *ref, const sweep_run_desc *d,
                              ao_error *err)
{
    /* An eye whose probe rays mostly meet the backs of surfaces stands
     * inside a closed solid (or behind one-sided walls): warned, named;
     * refused below when it sees too little. */
    const char *eb = image_get_meta(ref, "ssaoval.eye_backs");
    int backs = 0, rays = 0;
    if (eb && sscanf(eb, "%d/%d", &backs, &rays) == 2 && rays > 0 && 2 * backs > rays && d->warn) {
        char line[1400];
        snprintf(line, sizeof line, "%s: view '%s' starts inside geometry (%d of %d probe rays "
                 "meet the back of a surface)", sc->path, sc->view[0] ? sc->view : sc->name, backs,
                 rays);
        d->warn(d->warn_ctx, line);
    }
    const float *mask = image_channel(ref, "mask");
    size_t n = (size_t)ref->width * ref->height;
    long surface = 0;
    for (size_t i = 0; mask && i < n; i++)
        surface += mask[i] > 0.5f;
    long need = (long)fmax(SWEEP_MIN_SURFACE_PIXELS, SWEEP_MIN_SURFACE_FRACTION * (double)n);
    if (mask && surface < need) {
        ao_error_set(err, AO_ERR_INPUT, "%s: view '%s' sees surface at %ld of %zu pixels, under "
                     "the minimum of %ld: it looks past the scene or starts inside it",
                     sc->path, sc->view[0] ? sc->view : sc->name, surface, n, need);
        return -1;
    }
    return 0;
}

/* A cache entry proves itself: the key it records, and the scene's
 * content hash, must be the ones its name promises (a file copied over
 * another's name, a stale entry, a hash collision is rendered again). */
int sweep_cache_entry_is(const image *entry, const char *key, const scene *s)
{
    const char *rk = image_get_meta(entry, "ssaoval.cache_key");
    const char *rh = image_get_meta(entry, "ssaoval.scene_hash");
    const char *rp = image_get_meta(entry, "ssaoval.pixels_hash");
    char want[20], pixels[17];
    snprintf(want, sizeof want, "%016llx", (unsigned long long)s->content_hash);
    if (!rk || strcmp(rk, key) != 0 || !rh || strcmp(rh, want) != 0 || !rp)
        return 0;
    /* Its pixels as they were written: an entry edited or corrupted with
     * its headers kept is no yardstick. */
    image_pixels_hash(entry, pixels);
    return strcmp(rp, pixels) == 0;
}

/* Writes a cache entry: its key, and the checksum of its pixels that
 * cache_entry_is checks. */
int sweep_cache_write(image *entry, const char *key, const char *path, ao_error *err)
{
    char pixels[17];
    image_set_meta(entry, "ssaoval.cache_key", key);
    image_pixels_hash(entry, pixels);
    image_set_meta(entry, "ssaoval.pixels_hash", pixels);
    return image_write_exr(entry, path, err);
}

/* Loads the scene and its camera, and finds or renders its reference. */
static int scene_open(const sweep_plan *p, int si, const char *cache, scene_ctx *c,
                      const sweep_run_desc *d, sweep_run_stats *stats, ao_error *err)
{
    const sweep_scene *sc = &p->scenes[si];
    memset(c, 0, sizeof *c);
    scene_load_desc ld = {.normals = 1, .materials = 1};
    c->s = scene_load(sc->path, &ld, err);
    if (!c->s)
        return -1;
    scene_camera_desc cd;
    sweep_scene_camera_desc(sc, &cd);
    int used_auto = 0;
    if (scene_make_camera(c->s, &cd, &c->cam, &used_auto, err) != 0) {
        ao_error_prefix(err, "%s: ", sc->path);
        return -1;
    }
    c->rd = (rtao_desc){.target_stderr = p->ref_stderr, .max_spp = p->ref_max_spp,
                        .seed = p->ref_seed};
    if (scene_radii(p, si, &c->rd, err) != 0)
        return -1;
    /* Content hash of everything the reference depends on. */
    uint64_t h = c->s->content_hash;
    char key[2048];
    char camdesc[512];
    camera_describe(&c->cam, camdesc, sizeof camdesc);
    c->scene_hash = scene_hash_bytes(scene_hash_bytes(h, camdesc, strlen(camdesc)), &sc->width, sizeof sc->width);
    c->scene_hash = scene_hash_bytes(c->scene_hash, &sc->height, sizeof sc->height);
    snprintf(c->cache, sizeof c->cache, "%s", cache);
    int len = snprintf(key, sizeof key, "%s|%dx%d|stderr=%.9g|max=%d|seed=%u|v=%s|", camdesc,
                       sc->width, sc->height, p->ref_stderr, p->ref_max_spp, p->ref_seed,
                       SSAOVAL_VERSION);
    for (int k = 0; k < c->rd.radius_count && len < (int)sizeof key - 32; k++)
        len += snprintf(key + len, sizeof key - (size_t)len, "%.17g,", c->rd.radii[k]);
    h = scene_hash_bytes(h, key, strlen(key));
    snprintf(c->ref_path, sizeof c->ref_path, "%s/ref-%s-%016llx.exr", cache, sc->name,
             (unsigned long long)h);
    if (fs_exists(c->ref_path)) {
        ao_error rerr = {0};
        c->ref = image_read(c->ref_path, &rerr);
        if (c->ref && sweep_cache_entry_is(c->ref, key, c->s))
            return check_view_surface(sc, c->ref, d, err) != 0 ? -1 : (stats->references_cached++, 0);
        if (c->ref)
            stats->references_refused++;
        image_destroy(c->ref); /* unreadable or not this key: rendered again */
        c->ref = NULL;
    }
    rtao_scene *rs = rtao_scene_create(c->s, 0, err);
    if (!rs)
        return -1;
    rtao_stats st;
    c->rd.progress = 0;
    c->ref = rtao_render(rs, &c->cam, &c->rd, &st, err);
    int hits = 0, backs = 0;
    double nearest;
    rtao_probe(rs, c->cam.eye, &hits, &backs, &nearest, NULL);
    rtao_scene_destroy(rs);
    if (!c->ref)
        return -1;
    /* Where the eye stands, kept with the reference (a cached one says it
     * again without a BVH): check_view_surface warns of an eye inside. */
    image_set_metaf(c->ref, "ssaoval.eye_backs", "%d/%d", backs, RTAO_PROBE_RAYS);
    stats->references_rendered++;
    stats->reference_seconds += st.seconds;
    image_set_meta(c->ref, "ssaoval.version", SSAOVAL_VERSION);
    image_set_meta(c->ref, "ssaoval.scene", sc->path);
    if (check_view_surface(sc, c->ref, d, err) != 0)
        return -1;
    return sweep_cache_write(c->ref, key, c->ref_path, err);
}

static void scene_close(scene_ctx *c)
{
    image_destroy(c->ref);
    scene_destroy(c->s);
}

/* ---- one point ---------------------------------------------------------- */

static double meta_num(const image *img, const char *key)
{
    const char *v = image_get_meta(img, key);
    return v ? atof(v) : NAN;
}

/* Compares channel ao of test with the reference channels of radius r. */
static int compare_to_ref(const image *test, const image *ref, double r, metric_result *m,
                          ao_error *err)
{
    char an[64], sn[64];
    rtao_channels_of(ref, r, an, sn);
    metric_images in = metric_images_of(test, NULL, ref, an);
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
    static const char *const gl[][2] = {{"gl_renderer", "ssaoval.gl_renderer"},
                                        {"gl_version", "ssaoval.gl_version"}};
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
    cJSON_AddItemToObject(t, "pass_seconds", pairs_json(image_get_meta(img, "ssaoval.timing.pass_seconds")));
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

/* Times the points of a batch in rounds of one frame each, in turn, every
 * other round in reverse (A B C C B A A B C): drift within a round and
 * other processes hit every setting alike, and no setting is always first
 * after another's (reports/README.md, "Timing"). frames[k * rounds + r]. */
int sweep_round_slot(int round, int j, int n)
{
    return round % 2 ? n - 1 - j : j;
}

static int time_rounds(const sweep_plan *p, const sweep_point *const *pts, const int *timed, int n,
                       point_renderers *rs, int rounds, ssao_frame_time *frames, ao_error *err)
{
    for (int r = 1; r < rounds; r++) /* round 0: the renders */
        for (int j = 0; j < n; j++) {
            int k = sweep_round_slot(r, j, n);
            const point_renderer *pr = point_renderer_of(p, pts[k]);
            if (!timed[k] || r >= pr->rounds(p, pts[k], rounds))
                continue;
            if (pr->time_round(rs, pts[k], &frames[(size_t)k * rounds + r], err) != 0) {
                ao_error_prefix(err, "%s: ", pts[k]->id);
                return -1;
            }
        }
    return 0;
}

/* Scores a point's image against the reference and writes it: its PNGs,
 * EXR and JSON, all or none. */
static int finish_point(const sweep_plan *p, const sweep_point *q, const scene_ctx *c, image *img,
                        const char *dir, ao_error *err)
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
    rc = rc ? rc : compare_to_ref(img, c->ref, q->radius, &m, err);
    if (rc == 0) {
        image_set_meta(img, "ssaoval.version", SSAOVAL_VERSION);
        image_set_meta(img, "ssaoval.scene", p->scenes[q->scene].path);
        point_renderer_of(p, q)->record_provenance(p, q, img);
        sweep_point_path(dir, p, q, ".exr", path, sizeof path);
        rc = image_write_exr(img, path, err);
    }
    if (rc == 0) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "scene", p->scenes[q->scene].name);
        cJSON_AddStringToObject(o, "id", q->id);
        cJSON_AddBoolToObject(o, "converged", q->converged);
        cJSON_AddBoolToObject(o, "is_default", q->is_default);
        cJSON_AddItemToObject(o, "settings", point_renderer_of(p, q)->settings(p, q));
        cJSON *mj = cJSON_AddObjectToObject(o, "metrics");
        metric_result_to_json(&m, mj);
        cJSON_AddItemToObject(o, "timing", timing_json(img, p));
        cJSON_AddItemToObject(o, "machine", machine_json(img));
        jsonout_number(o, "fetches_per_pixel", meta_num(img, "ssaoval.fetches.per_pixel"));
        const char *gl = image_get_meta(img, "ssaoval.gl_renderer");
        cJSON_AddStringToObject(o, "gl_renderer", gl ? gl : "");
        const char *backend = image_get_meta(img, "ssaoval.gl_backend");
        cJSON_AddStringToObject(o, "gl_backend", backend ? backend : "");
        cJSON_AddStringToObject(o, "reference", c->ref_path);
        cJSON_AddStringToObject(o, "version", SSAOVAL_VERSION);
        const sweep_renderer *own = sweep_point_renderer(p, q);
        if (own) /* an edited shader or script is rendered again (made_for says it too) */
            cJSON_AddStringToObject(o, "renderer_hash", own->source_hash);
        /* What resume, collect, merge, gate and report check it against. */
        cJSON_AddItemToObject(o, "made_for", sweep_point_record(p, q));
        cJSON_AddItemToObject(o, "provenance", provenance_json(img, c->ref, c->ref_path));
        sweep_point_path(dir, p, q, ".json", path, sizeof path);
        rc = jsonout_write(o, path, err); /* last: its presence marks the point done */
        cJSON_Delete(o);
    }
    if (fs_stage_end(rc == 0, err) != 0)
        rc = -1;
    return rc;
}

/* The images a batch keeps while its rounds are timed: at most this many
 * bytes (an estimate: twelve float channels a pixel), at least one point. */
#define BATCH_BYTES ((size_t)512 << 20)

/* Runs points in batches: each batch's images are rendered, then timed in
 * interleaved rounds, then scored and written. A point's JSON is written
 * only once its time is known, so an interrupted batch is run again whole. */
static int run_batches(const sweep_plan *p, const int *todo, int n, int stride, int first,
                       const scene_ctx *c, const char *dir, progress *prog, ao_error *err)
{
    const sweep_scene *sc = &p->scenes[p->points[todo[0]].scene]; /* one scene's points */
    size_t per = (size_t)sc->width * sc->height * 12 * sizeof(float);
    int batch = (int)(BATCH_BYTES / (per ? per : 1));
    batch = batch < 1 ? 1 : batch > 256 ? 256 : batch;
    int rounds = p->repeat > 0 ? p->repeat : 1;
    const sweep_point **pts = malloc((size_t)batch * sizeof *pts);
    image **imgs = calloc((size_t)batch, sizeof *imgs);
    int *timed = calloc((size_t)batch, sizeof *timed);
    ssao_frame_time *frames = calloc((size_t)batch * rounds, sizeof *frames);
    point_renderers *rs = point_renderers_open(p, c, dir);
    int rc = pts && imgs && timed && frames && rs ? 0 : -1;
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    for (int i0 = first; rc == 0 && i0 < n; i0 += batch * stride) {
        int m = 0;
        for (int i = i0; i < n && m < batch; i += stride)
            pts[m++] = &p->points[todo[i]];
        for (int k = 0; k < m && rc == 0; k++)
            if (!(imgs[k] = point_renderer_of(p, pts[k])->render(rs, pts[k], &timed[k],
                                                                 &frames[(size_t)k * rounds], err)))
                rc = -1, ao_error_prefix(err, "%s: ", pts[k]->id);
        rc = rc ? rc : time_rounds(p, pts, timed, m, rs, rounds, frames, err);
        int nt = 0;
        for (int k = 0; k < m; k++)
            nt += timed[k];
        char order[96];
        snprintf(order, sizeof order, "interleaved over %d settings", nt);
        for (int k = 0; k < m && rc == 0; k++) {
            const point_renderer *pr = point_renderer_of(p, pts[k]);
            if (timed[k])
                pr->record_timing(rs, pts[k], &frames[(size_t)k * rounds],
                                  pr->rounds(p, pts[k], rounds), order, imgs[k]);
            if ((rc = finish_point(p, pts[k], c, imgs[k], dir, err)) != 0)
                ao_error_prefix(err, "%s: ", pts[k]->id);
            progress_add(prog, 1, 0);
        }
        for (int k = 0; k < m; k++)
            image_destroy(imgs[k]), imgs[k] = NULL;
    }
    point_renderers_close(rs);
    free(pts), free(imgs), free(timed), free(frames);
    return rc;
}

/* Done: its JSON is there and was made for this point of this plan (the
 * same build, scene files, size, camera, reference, settings and, for a
 * renderer of the sweep's own, the same sources). Anything else is
 * rendered again, counted in *stale, the first reason in stale_why. */
static int point_done(const sweep_plan *p, const sweep_point *q, const char *dir, int *stale,
                      char *stale_why, size_t why_size)
{
    char path[1400];
    sweep_point_path(dir, p, q, ".json", path, sizeof path);
    if (!fs_exists(path))
        return 0;
    ao_error e = {0};
    cJSON *o = jsonout_read(path, FS_MAX_JSON, &e);
    char what[800] = "";
    int same = o && sweep_point_record_check(p, q, cJSON_GetObjectItemCaseSensitive(o, "made_for"),
                                             what, sizeof what) == 0;
    cJSON_Delete(o);
    if (!same && (*stale)++ == 0)
        snprintf(stale_why, why_size, "%s/%s: %s", p->scenes[q->scene].name, q->id,
                 o ? what : e.msg);
    return same;
}

/* Runs the listed points, in this process or spread over `jobs` children
 * (each takes every jobs-th point; GL lives only in the children). */
static int run_points(const sweep_plan *p, const int *todo, int n, const scene_ctx *c,
                      const char *dir, int jobs, progress *prog, ao_error *err)
{
    if (jobs <= 1 || n <= 1) {
        int rc = run_batches(p, todo, n, 1, 0, c, dir, prog, err);
        if (rc)
            ao_error_prefix(err, "%s: ", p->scenes[p->points[todo[0]].scene].name);
        return rc;
    }
    fflush(NULL);
    pid_t kids[64], parent = getpid();
    int started = 0;
    /* A worker's error comes back through its pipe: the runner prints
     * nothing, the caller says the first. */
    int pipes[64];
    for (int w = 0; w < jobs && w < 64; w++) {
        int fd[2];
        if (pipe(fd) != 0)
            break;
        pid_t pid = fork();
        if (pid == 0) {
            close(fd[0]);
            /* A worker dies with its sweep (a kill -9 of it included): none
             * writes on, holding the folder's lock, for a parent that is gone. */
            prctl(PR_SET_PDEATHSIG, SIGKILL);
            if (getppid() != parent)
                _exit(1);
            ao_error e = {0};
            if (run_batches(p, todo, n, jobs, w, c, dir, NULL, &e) != 0) {
                ssize_t put = write(fd[1], e.msg, strlen(e.msg));
                (void)put; /* a parent that cannot read it still sees the exit status */
                _exit(e.code ? e.code : 1);
            }
            _exit(0);
        }
        close(fd[1]);
        if (pid > 0)
            pipes[started] = fd[0], kids[started++] = pid;
        else
            close(fd[0]);
    }
    int failed = 0, code = 0;
    char first[sizeof err->msg] = "";
    for (int i = 0; i < started; i++) {
        char msg[sizeof err->msg];
        size_t got = 0;
        ssize_t r;
        while (got < sizeof msg - 1 &&
               ((r = read(pipes[i], msg + got, sizeof msg - 1 - got)) > 0 || (r < 0 && errno == EINTR)))
            got += r > 0 ? (size_t)r : 0;
        msg[got] = '\0';
        close(pipes[i]);
        int status = 0;
        while (waitpid(kids[i], &status, 0) < 0 && errno == EINTR)
            ;
        int bad = !WIFEXITED(status) || WEXITSTATUS(status) != 0;
        if (bad && !failed) {
            snprintf(first, sizeof first, "%s", got ? msg : "a job died without a message");
            code = WIFEXITED(status) && WEXITSTATUS(status) ? WEXITSTATUS(status) : AO_ERR_INTERNAL;
        }
        failed |= bad;
    }
    progress_add(prog, (uint64_t)n, 0);
    if (failed || started == 0) {
        ao_error_set(err, failed ? code : AO_ERR_INTERNAL, "%s: %s",
                     p->scenes[p->points[todo[0]].scene].name,
                     failed ? first : "sweep: no job could be started");
        return -1;
    }
    return 0;
}

static int run_locked(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
                      sweep_run_stats *stats_out, ao_error *err);

int sweep_run(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
              sweep_run_stats *stats_out, ao_error *err)
{
    if (fs_mkdirs(dir, err) != 0)
        return -1;
    int lock = fs_lock_folder(dir, "sweep", err);
    if (lock < 0)
        return -1;
    int rc = run_locked(p, dir, d, stats_out, err);
    close(lock); /* and with it the lock */
    return rc;
}

/* Point i is this shard's (--shard I/N: i % N == I - 1). */
static int in_shard(int i, int shards, int shard)
{
    return shards <= 1 || i % shards == shard - 1;
}

static int run_locked(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
                      sweep_run_stats *stats_out, ao_error *err)
{
    sweep_run_stats st = {0}, *stats = &st;
    int shards = d->shard_count > 0 ? d->shard_count : 1, shard = d->shard_index;
    if (shards > 1 && (shard < 1 || shard > shards)) {
        ao_error_set(err, AO_ERR_INPUT, "--shard: %d/%d is not in 1..%d", shard, shards, shards);
        return -1;
    }
    /* What --jobs workers hold at once, before any work: each keeps a
     * batch of images (at least one point's, twelve float channels a
     * pixel: the estimate run_batches uses), so 64 jobs at 16384x16384 is
     * refused here, not by the kernel's OOM killer an hour in. */
    int jobs = d->jobs > 1 ? d->jobs : 1;
    unsigned long long mem = fs_physical_memory(), worst = 0;
    for (int i = 0; i < p->scene_count; i++) {
        unsigned long long per = (unsigned long long)p->scenes[i].width * p->scenes[i].height * 12 *
                                 sizeof(float);
        unsigned long long batch = per ? BATCH_BYTES / per : 1, points = 0;
        for (int k = 0; k < p->point_count; k++)
            points += p->points[k].scene == i;
        batch = batch < 1 ? 1 : batch > 256 ? 256 : batch; /* as run_batches */
        batch = batch < points ? batch : points;
        worst = per * batch > worst ? per * batch : worst;
    }
    if (mem && jobs > 1 && worst * (unsigned long long)jobs > mem) {
        ao_error_set(err, AO_ERR_INPUT, "--jobs %d: each job holds up to %llu MiB of images at "
                     "these sizes, %llu MiB in all, more than this machine's %llu MiB: use fewer "
                     "jobs or smaller sizes", jobs, worst >> 20, (worst * (unsigned long long)jobs) >> 20,
                     mem >> 20);
        return -1;
    }
    char cache[1200], path[1400];
    if (d->cache)
        snprintf(cache, sizeof cache, "%s", d->cache);
    else
        snprintf(cache, sizeof cache, "%s/cache", dir);
    /* A folder holds one plan: resuming with another plan would mix
     * results. Anything that changes a number counts (size, seeds,
     * reference, scenes' files, cameras, radii, points, version). */
    snprintf(path, sizeof path, "%s/plan.json", dir);
    if (d->resume && fs_exists(path)) {
        ao_error perr = {0};
        sweep_plan *old = sweep_load_plan(dir, &perr);
        char what[700] = "";
        if (!old)
            snprintf(what, sizeof what, "%s", perr.msg);
        int joinable = old && sweep_plan_joinable(p, old, SWEEP_JOIN_RESUME, what, sizeof what) == 0;
        sweep_plan_destroy(old);
        if (!joinable) {
            ao_error_set(err, AO_ERR_INPUT, "%s: --resume: the folder holds another plan (%s); "
                         "use a new folder", path, what);
            return -1;
        }
    }
    if (fs_mkdirs(dir, err) != 0 || fs_mkdirs(cache, err) != 0)
        return -1;
    /* Points record their reference's path: absolute, so that a report
     * or a gate run from another folder finds it. */
    char abs_cache[PATH_MAX];
    if (realpath(cache, abs_cache))
        snprintf(cache, sizeof cache, "%s", abs_cache);
    if (sweep_write_plan(p, dir, err) != 0)
        return -1;
    int *todo = malloc((size_t)(p->point_count ? p->point_count : 1) * sizeof *todo);
    if (!todo) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    int total = 0;
    /* Done or not, once: reading a renderer's points' JSON is not free. */
    char *done = calloc((size_t)(p->point_count ? p->point_count : 1), 1);
    if (!done) {
        free(todo);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    for (int i = 0; i < p->point_count; i++)
        if (in_shard(i, shards, shard)) {
            if (d->resume && (done[i] = (char)point_done(p, &p->points[i], dir, &stats->points_stale,
                                                         stats->stale_first, sizeof stats->stale_first)))
                stats->points_skipped++;
            else
                total++;
        }
    if (stats->points_stale && d->warn) {
        char line[1200];
        snprintf(line, sizeof line, "--resume: %d point files were not made for this plan (the "
                 "first, %s): rendered again", stats->points_stale, stats->stale_first);
        d->warn(d->warn_ctx, line);
    }
    /* Every command renderer draws the bundled room first: one whose
     * image is upside down or a pixel off is refused before it costs a
     * sweep. */
    for (int k = 0; k < p->renderer_count; k++) {
        int needed = 0;
        for (int i = 0; i < p->point_count && !needed; i++)
            needed = p->points[i].renderer == k + 1 && !done[i] &&
                     in_shard(i, shards, shard);
        const sweep_point own = {.renderer = k + 1};
        if (needed && point_renderer_of(p, &own)->runs_program &&
            ext_check_conventions(&p->renderers[k], d->scenes_dir ? d->scenes_dir : SWEEP_SCENES_DIR,
                                  cache, err) != 0) {
            free(todo), free(done);
            return -1;
        }
    }
    progress *prog = d->progress ? progress_begin("sweep", (uint64_t)(total ? total : 1)) : NULL;
    int rc = 0;
    for (int si = 0; si < p->scene_count && rc == 0; si++) {
        int n = 0;
        for (int i = 0; i < p->point_count; i++)
            if (p->points[i].scene == si && in_shard(i, shards, shard) && !done[i])
                todo[n++] = i;
        if (n == 0)
            continue;
        snprintf(path, sizeof path, "%s/points/%s", dir, p->scenes[si].name);
        if (fs_mkdirs_real(dir, path, err) != 0) {
            rc = -1;
            break;
        }
        scene_ctx c;
        rc = scene_open(p, si, cache, &c, d, stats, err);
        /* Converged points found in the cache (counted here: with jobs they
         * are read in the children). */
        for (int i = 0; rc == 0 && i < n; i++)
            if (p->points[todo[i]].converged) {
                char cp[1400], key[POINT_CONV_KEY_SIZE];
                image *hit = point_converged_cached(p, &p->points[todo[i]], &c, cp, sizeof cp, key,
                                                    &stats->references_refused);
                stats->converged_cached += hit != NULL;
                stats->converged_rendered += hit == NULL;
                image_destroy(hit);
            }
        stats->points_run += n;
        if (rc == 0)
            rc = run_points(p, todo, n, &c, dir, d->jobs, prog, err);
        scene_close(&c);
    }
    progress_end(prog);
    free(todo);
    free(done);
    if (rc != 0)
        return -1;
    int missing = sweep_collect(dir, err);
    if (missing < 0)
        return -1;
    stats->points_missing = missing;
    if (stats_out)
        *stats_out = st;
    return 0;
}
