/* sweep_run: references (cached by content hash), points, shards, jobs,
 * resume; and sweep_collect / sweep_merge. */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include "sweep.h"
#include "version.h"

/* ---- the reference cache ------------------------------------------------ */

static uint64_t fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *b = data;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

/* The scene's bytes: the glTF file and every external buffer it names. */
static uint64_t hash_scene_files(uint64_t h, const char *path, ao_error *err)
{
    size_t size = 0;
    char *text = fs_read_all(path, &size, err);
    if (!text)
        return 0;
    h = fnv1a(h, text, size);
    cJSON *root = size > 4 && memcmp(text, "glTF", 4) != 0 ? cJSON_ParseWithLength(text, size)
                                                           : NULL;
    free(text);
    const cJSON *bufs = cJSON_GetObjectItemCaseSensitive(root, "buffers");
    char dir[1024];
    snprintf(dir, sizeof dir, "%.*s", (int)(strrchr(path, '/') - path), path);
    for (const cJSON *b = bufs ? bufs->child : NULL; b; b = b->next) {
        const cJSON *uri = cJSON_GetObjectItemCaseSensitive(b, "uri");
        if (!cJSON_IsString(uri) || strncmp(uri->valuestring, "data:", 5) == 0)
            continue;
        char bp[2100];
        snprintf(bp, sizeof bp, "%s/%s", dir, uri->valuestring);
        char *bin = fs_read_all(bp, &size, NULL);
        if (bin)
            h = fnv1a(h, bin, size);
        free(bin);
    }
    cJSON_Delete(root);
    return h;
}

typedef struct scene_ctx {
    scene *s;
    camera cam;
    image *ref;
    rtao_desc rd;
    char ref_path[1400];
    char cache[1200];
    uint64_t scene_hash; /* scene bytes and camera */
} scene_ctx;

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

/* Loads the scene and its camera, and finds or renders its reference. */
static int scene_open(const sweep_plan *p, int si, const char *cache, scene_ctx *c,
                      ao_error *err)
{
    const sweep_scene *sc = &p->scenes[si];
    memset(c, 0, sizeof *c);
    scene_load_desc ld = {.normals = 1, .materials = 1};
    c->s = scene_load(sc->path, &ld, err);
    if (!c->s)
        return -1;
    scene_camera_desc cd = {.camera = sc->camera[0] ? sc->camera : NULL, .width = sc->width,
                            .height = sc->height};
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
    uint64_t h = hash_scene_files(0xcbf29ce484222325ull, sc->path, err);
    if (err && err->code)
        return -1;
    char key[2048];
    char camdesc[512];
    camera_describe(&c->cam, camdesc, sizeof camdesc);
    c->scene_hash = fnv1a(fnv1a(h, camdesc, strlen(camdesc)), &sc->width, sizeof sc->width);
    c->scene_hash = fnv1a(c->scene_hash, &sc->height, sizeof sc->height);
    snprintf(c->cache, sizeof c->cache, "%s", cache);
    int len = snprintf(key, sizeof key, "%s|%dx%d|stderr=%.9g|max=%d|seed=%u|v=%s|", camdesc,
                       sc->width, sc->height, p->ref_stderr, p->ref_max_spp, p->ref_seed,
                       SSAOVAL_VERSION);
    for (int k = 0; k < c->rd.radius_count && len < (int)sizeof key - 32; k++)
        len += snprintf(key + len, sizeof key - (size_t)len, "%.17g,", c->rd.radii[k]);
    h = fnv1a(h, key, strlen(key));
    snprintf(c->ref_path, sizeof c->ref_path, "%s/ref-%s-%016llx.exr", cache, sc->name,
             (unsigned long long)h);
    if (fs_exists(c->ref_path)) {
        ao_error rerr = {0};
        c->ref = image_read(c->ref_path, &rerr);
        if (c->ref)
            return 0; /* an unreadable cache entry is rendered again */
    }
    rtao_scene *rs = rtao_scene_create(c->s, 0, err);
    if (!rs)
        return -1;
    rtao_stats st;
    c->rd.progress = 0;
    c->ref = rtao_render(rs, &c->cam, &c->rd, &st, err);
    rtao_scene_destroy(rs);
    if (!c->ref)
        return -1;
    image_set_meta(c->ref, "ssaoval.cache_key", key);
    fprintf(stderr, "ssaoval: sweep: %s: reference %.1f s, %llu rays, spp %d..%d\n", sc->name,
            st.seconds, (unsigned long long)st.rays, st.spp_min, st.spp_max);
    return image_write_exr(c->ref, c->ref_path, err);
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
    return metric_compare(&in, &md, m, err);
}

static cJSON *settings_json(const sweep_point *q)
{
    cJSON *s = cJSON_CreateObject();
    cJSON_AddNumberToObject(s, "kernel", q->kernel);
    cJSON_AddNumberToObject(s, "radius_scale", q->radius_scale);
    cJSON_AddNumberToObject(s, "radius", q->radius);
    if (q->noise < 0)
        cJSON_AddStringToObject(s, "noise", "off");
    else
        cJSON_AddNumberToObject(s, "noise", q->noise);
    if (q->blur < 0)
        cJSON_AddStringToObject(s, "blur", "off");
    else
        cJSON_AddNumberToObject(s, "blur", q->blur);
    cJSON_AddStringToObject(s, "range_check", ssao_range_name((ssao_range)q->range_check));
    cJSON_AddNumberToObject(s, "bias", q->bias);
    cJSON_AddNumberToObject(s, "seed", q->seed);
    return s;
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

/* Renderers kept across the points of a scene, one per pipeline shape
 * (blur on or off, Phong composite or not): the others are retuned, so the
 * shaders compile once per scene, not once per point. */
typedef struct renderer_cache {
    ssao_renderer *slot[4];
} renderer_cache;

static void renderer_cache_clear(renderer_cache *rc)
{
    for (int i = 0; i < 4; i++)
        ssao_renderer_destroy(rc->slot[i]), rc->slot[i] = NULL;
}

static int run_point(const sweep_plan *p, const sweep_point *q, const scene_ctx *c,
                     renderer_cache *cache, const char *dir, ao_error *err)
{
    ssao_desc d = {.kernel_size = q->kernel, .radius = q->radius, .has_bias = 1,
                   .bias = q->bias, .noise_size = q->noise, .blur_size = q->blur,
                   .range_check = (ssao_range)q->range_check, .seed = q->seed,
                   .repeat = q->converged ? 1 : p->repeat, .want_phong = q->is_default};
    /* The converged image is a yardstick, not a setting anyone would ship:
     * one timed frame is enough. */
    char path[1400], conv_path[1400] = "";
    image *img = NULL;
    if (q->converged) {
        /* The converged SSAO is a yardstick, deterministic like the
         * reference: cached by the scene, camera, settings and shaders. */
        char key[256];
        snprintf(key, sizeof key, "k%d|r%.17g|b%.17g|rc%d|s%u|sh%016llx|v%s", q->kernel, q->radius,
                 q->bias, q->range_check, q->seed, (unsigned long long)ssao_source_hash(),
                 SSAOVAL_VERSION);
        snprintf(conv_path, sizeof conv_path, "%s/conv-%s-%016llx.exr", c->cache,
                 p->scenes[q->scene].name, (unsigned long long)fnv1a(c->scene_hash, key, strlen(key)));
        ao_error cerr = {0};
        img = fs_exists(conv_path) ? image_read(conv_path, &cerr) : NULL;
    }
    if (!img) {
        ssao_renderer **r = &cache->slot[(q->is_default ? 2 : 0) + (q->blur < 0)];
        if (*r && ssao_renderer_retune(*r, &d, err) != 0)
            return -1;
        if (!*r && !(*r = ssao_renderer_create(c->s, &c->cam, &d, err)))
            return -1;
        img = ssao_renderer_render(*r, err);
        if (!img)
            return -1;
        if (conv_path[0] && image_write_exr(img, conv_path, err) != 0) {
            image_destroy(img);
            return -1;
        }
    }
    int rc = 0;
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
    metric_result m;
    rc = rc ? rc : compare_to_ref(img, c->ref, q->radius, &m, err);
    if (rc == 0) {
        sweep_point_path(dir, p, q, ".exr", path, sizeof path);
        rc = image_write_exr(img, path, err);
    }
    if (rc == 0) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "scene", p->scenes[q->scene].name);
        cJSON_AddStringToObject(o, "id", q->id);
        cJSON_AddBoolToObject(o, "converged", q->converged);
        cJSON_AddBoolToObject(o, "is_default", q->is_default);
        cJSON_AddItemToObject(o, "settings", settings_json(q));
        cJSON *mj = cJSON_AddObjectToObject(o, "metrics");
        metric_result_to_json(&m, mj);
        cJSON *t = cJSON_AddObjectToObject(o, "timing");
        jsonout_number(t, "frame_seconds", meta_num(img, "ssaoval.timing.frame_seconds"));
        cJSON_AddItemToObject(t, "pass_seconds",
                              pairs_json(image_get_meta(img, "ssaoval.timing.pass_seconds")));
        cJSON_AddNumberToObject(t, "repeat", p->repeat);
        jsonout_number(o, "fetches_per_pixel", meta_num(img, "ssaoval.fetches.per_pixel"));
        const char *gl = image_get_meta(img, "ssaoval.gl_renderer");
        cJSON_AddStringToObject(o, "gl_renderer", gl ? gl : "");
        cJSON_AddStringToObject(o, "reference", c->ref_path);
        cJSON_AddStringToObject(o, "version", SSAOVAL_VERSION);
        sweep_point_path(dir, p, q, ".json", path, sizeof path);
        rc = jsonout_write(o, path, err); /* last: its presence marks the point done */
        cJSON_Delete(o);
    }
    image_destroy(img);
    return rc;
}

static int point_done(const sweep_plan *p, const sweep_point *q, const char *dir)
{
    char path[1400];
    sweep_point_path(dir, p, q, ".json", path, sizeof path);
    return fs_exists(path);
}

/* Runs the listed points, in this process or spread over `jobs` children
 * (each takes every jobs-th point; GL lives only in the children). */
static int run_points(const sweep_plan *p, const int *todo, int n, const scene_ctx *c,
                      const char *dir, int jobs, progress *prog, ao_error *err)
{
    if (jobs <= 1 || n <= 1) {
        renderer_cache cache = {0};
        int rc = 0;
        for (int i = 0; i < n && rc == 0; i++) {
            if ((rc = run_point(p, &p->points[todo[i]], c, &cache, dir, err)) != 0)
                ao_error_prefix(err, "%s: %s: ", p->scenes[p->points[todo[i]].scene].name,
                                p->points[todo[i]].id);
            progress_add(prog, 1, 0);
        }
        renderer_cache_clear(&cache);
        return rc;
    }
    fflush(NULL);
    pid_t kids[64];
    int started = 0;
    for (int w = 0; w < jobs && w < 64; w++) {
        pid_t pid = fork();
        if (pid == 0) {
            ao_error e = {0};
            renderer_cache cache = {0};
            for (int i = w; i < n; i += jobs)
                if (run_point(p, &p->points[todo[i]], c, &cache, dir, &e) != 0) {
                    fprintf(stderr, "ssaoval: %s: %s: %s\n", p->scenes[p->points[todo[i]].scene].name,
                            p->points[todo[i]].id, e.msg);
                    _exit(e.code ? e.code : 1);
                }
            renderer_cache_clear(&cache);
            _exit(0);
        }
        if (pid > 0)
            kids[started++] = pid;
    }
    int failed = 0;
    for (int i = 0; i < started; i++) {
        int status = 0;
        while (waitpid(kids[i], &status, 0) < 0 && errno == EINTR)
            ;
        failed |= !WIFEXITED(status) || WEXITSTATUS(status) != 0;
    }
    progress_add(prog, (uint64_t)n, 0);
    if (failed || started == 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "sweep: a job failed (its message is above)");
        return -1;
    }
    return 0;
}

int sweep_run(const sweep_plan *p, const char *dir, const sweep_run_desc *d, ao_error *err)
{
    int shards = d->shard_count > 0 ? d->shard_count : 1, shard = d->shard_index;
    if (shards > 1 && (shard < 1 || shard > shards)) {
        ao_error_set(err, AO_ERR_INPUT, "--shard: %d/%d is not in 1..%d", shard, shards, shards);
        return -1;
    }
    char cache[1200], path[1400];
    if (d->cache)
        snprintf(cache, sizeof cache, "%s", d->cache);
    else
        snprintf(cache, sizeof cache, "%s/cache", dir);
    if (fs_mkdirs(dir, err) != 0 || fs_mkdirs(cache, err) != 0)
        return -1;
    /* Points record their reference's path: absolute, so that a report
     * or a gate run from another folder finds it. */
    char abs_cache[PATH_MAX];
    if (realpath(cache, abs_cache))
        snprintf(cache, sizeof cache, "%s", abs_cache);
    /* A folder holds one plan: resuming with another sweep file would mix
     * results. */
    snprintf(path, sizeof path, "%s/plan.json", dir);
    if (fs_exists(path)) {
        ao_error perr = {0};
        sweep_plan *old = sweep_load_plan(dir, &perr);
        int same = old && old->point_count == p->point_count;
        for (int i = 0; same && i < p->point_count; i++)
            same = strcmp(old->points[i].id, p->points[i].id) == 0 &&
                   old->points[i].scene == p->points[i].scene;
        sweep_plan_destroy(old);
        if (!same && d->resume) {
            ao_error_set(err, AO_ERR_INPUT, "%s: --resume: the folder holds another sweep's "
                         "plan; use a new folder", path);
            return -1;
        }
    }
    if (sweep_write_plan(p, dir, err) != 0)
        return -1;
    int *todo = malloc((size_t)(p->point_count ? p->point_count : 1) * sizeof *todo);
    if (!todo) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    int total = 0;
    for (int i = 0; i < p->point_count; i++)
        if ((shards <= 1 || i % shards == shard - 1) && !(d->resume && point_done(p, &p->points[i], dir)))
            total++;
    progress *prog = d->progress ? progress_begin("sweep", (uint64_t)(total ? total : 1)) : NULL;
    int rc = 0;
    for (int si = 0; si < p->scene_count && rc == 0; si++) {
        int n = 0;
        for (int i = 0; i < p->point_count; i++)
            if (p->points[i].scene == si && (shards <= 1 || i % shards == shard - 1) &&
                !(d->resume && point_done(p, &p->points[i], dir)))
                todo[n++] = i;
        if (n == 0)
            continue;
        snprintf(path, sizeof path, "%s/points/%s", dir, p->scenes[si].name);
        if (fs_mkdirs(path, err) != 0) {
            rc = -1;
            break;
        }
        scene_ctx c;
        rc = scene_open(p, si, cache, &c, err);
        if (rc == 0)
            rc = run_points(p, todo, n, &c, dir, d->jobs, prog, err);
        scene_close(&c);
    }
    progress_end(prog);
    free(todo);
    if (rc != 0)
        return -1;
    return sweep_collect(dir, err) < 0 ? -1 : 0;
}

/* ---- results ------------------------------------------------------------ */

static double jnum(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* The columns of results.csv: settings, then metrics, then cost. */
static const char *const CSV_SETTINGS[] = {"kernel", "radius_scale", "radius", "noise", "blur",
                                           "range_check", "bias", "seed"};
/* Named apart from the metrics of the same name (noise, bias). */
static const char *const CSV_SETTING_COLUMNS[] = {"kernel", "radius_scale", "radius", "noise_size",
                                                  "blur_size", "range_check", "depth_bias", "seed"};
static const char *const CSV_METRICS[] = {
    "valid_pixels", "mae", "rmse", "bias", "max_abs", "p95_abs", "p99_abs", "psnr", "ssim",
    "banding", "noise", "periodic_noise", "ref_noise", "rmse_corrected", "crease_rmse",
    "crease_bias", "open_rmse", "open_bias", "open_mae"};

static void csv_value(FILE *f, const cJSON *v)
{
    if (cJSON_IsNumber(v))
        fprintf(f, ",%.9g", v->valuedouble);
    else if (cJSON_IsString(v))
        fprintf(f, ",%s", v->valuestring);
    else
        fputc(',', f);
}

int sweep_collect(const char *dir, ao_error *err)
{
    sweep_plan *p = sweep_load_plan(dir, err);
    if (!p)
        return -1;
    cJSON *rows = cJSON_CreateArray();
    int missing = 0;
    char path[1400];
    for (int si = 0; si < p->scene_count; si++) {
        /* The converged image of each radius: the yardstick of sampling error. */
        image *conv[RTAO_MAX_RADII] = {0};
        double conv_r[RTAO_MAX_RADII];
        cJSON *conv_m[RTAO_MAX_RADII] = {0};
        int nconv = 0;
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si || !q->converged || nconv == RTAO_MAX_RADII)
                continue;
            sweep_point_path(dir, p, q, ".exr", path, sizeof path);
            ao_error e = {0};
            conv[nconv] = fs_exists(path) ? image_read(path, &e) : NULL;
            sweep_point_path(dir, p, q, ".json", path, sizeof path);
            conv_m[nconv] = fs_exists(path) ? jsonout_read(path, &e) : NULL;
            conv_r[nconv++] = q->radius;
        }
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si)
                continue;
            sweep_point_path(dir, p, q, ".json", path, sizeof path);
            ao_error e = {0};
            cJSON *row = fs_exists(path) ? jsonout_read(path, &e) : NULL;
            if (!row) {
                missing++;
                continue;
            }
            /* Bias and sampling error apart. */
            int k = 0;
            while (k < nconv && conv_r[k] != q->radius)
                k++;
            cJSON *split = cJSON_AddObjectToObject(row, "error_split");
            if (k < nconv && conv[k] && conv_m[k]) {
                const cJSON *cm = cJSON_GetObjectItemCaseSensitive(conv_m[k], "metrics");
                jsonout_number(split, "method_rmse", jnum(cm, "rmse"));
                jsonout_number(split, "method_bias", jnum(cm, "bias"));
                sweep_point_path(dir, p, q, ".exr", path, sizeof path);
                image *img = image_read(path, &e);
                metric_result m;
                metric_images in = img ? metric_images_of(img, NULL, conv[k], NULL)
                                       : (metric_images){0};
                metric_desc md = {0};
                if (in.test && in.ref && metric_compare(&in, &md, &m, &e) == 0) {
                    jsonout_number(split, "sampling_rmse", m.all.rmse);
                    jsonout_number(split, "sampling_banding", m.banding);
                    jsonout_number(split, "sampling_noise", m.noise);
                }
                image_destroy(img);
            }
            cJSON_AddItemToArray(rows, row);
        }
        for (int k = 0; k < nconv; k++)
            image_destroy(conv[k]), cJSON_Delete(conv_m[k]);
    }
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "version", SSAOVAL_VERSION);
    cJSON_AddNumberToObject(root, "points_planned", p->point_count);
    cJSON_AddNumberToObject(root, "points_missing", missing);
    cJSON_AddItemToObject(root, "rows", rows);
    snprintf(path, sizeof path, "%s/results.json", dir);
    int rc = jsonout_write(root, path, err);

    /* The same rows, flat, for spreadsheets. */
    char tmp[1500];
    snprintf(path, sizeof path, "%s/results.csv", dir);
    FILE *f = rc == 0 ? fs_open_temp(path, tmp, sizeof tmp, err) : NULL;
    if (rc == 0 && !f)
        rc = -1;
    if (f) {
        fputs("scene,id,converged,is_default", f);
        for (size_t i = 0; i < sizeof CSV_SETTINGS / sizeof *CSV_SETTINGS; i++)
            fprintf(f, ",%s", CSV_SETTING_COLUMNS[i]);
        for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
            fprintf(f, ",%s", CSV_METRICS[i]);
        fputs(",method_rmse,method_bias,sampling_rmse,sampling_banding,sampling_noise", f);
        fputs(",frame_seconds,depth_seconds,ao_seconds,blur_seconds,fetches_per_pixel\n", f);
        for (const cJSON *row = rows->child; row; row = row->next) {
            const cJSON *s = cJSON_GetObjectItemCaseSensitive(row, "settings");
            const cJSON *m = cJSON_GetObjectItemCaseSensitive(row, "metrics");
            const cJSON *cv = cJSON_GetObjectItemCaseSensitive(row, "error_split");
            const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, "timing");
            const cJSON *ps = cJSON_GetObjectItemCaseSensitive(t, "pass_seconds");
            fprintf(f, "%s,%s,%d,%d", cJSON_GetObjectItemCaseSensitive(row, "scene")->valuestring,
                    cJSON_GetObjectItemCaseSensitive(row, "id")->valuestring,
                    cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, "converged")),
                    cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, "is_default")));
            for (size_t i = 0; i < sizeof CSV_SETTINGS / sizeof *CSV_SETTINGS; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(s, CSV_SETTINGS[i]));
            for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(m, CSV_METRICS[i]));
            static const char *const split[] = {"method_rmse", "method_bias", "sampling_rmse",
                                                "sampling_banding", "sampling_noise"};
            for (int i = 0; i < 5; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(cv, split[i]));
            csv_value(f, cJSON_GetObjectItemCaseSensitive(t, "frame_seconds"));
            static const char *const passes[] = {"DepthPrePass", "AOPass", "AOBlur"};
            for (int i = 0; i < 3; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(ps, passes[i]));
            csv_value(f, cJSON_GetObjectItemCaseSensitive(row, "fetches_per_pixel"));
            fputc('\n', f);
        }
        rc = fs_close_commit(f, tmp, path, err);
    }
    cJSON_Delete(root);
    sweep_plan_destroy(p);
    return rc == 0 ? missing : -1;
}

int sweep_merge(const char *const *dirs, int count, const char *out, ao_error *err)
{
    sweep_plan *first = NULL;
    for (int i = 0; i < count; i++) {
        sweep_plan *p = sweep_load_plan(dirs[i], err);
        if (!p) {
            sweep_plan_destroy(first);
            return -1;
        }
        int same = !first || first->point_count == p->point_count;
        for (int k = 0; first && same && k < p->point_count; k++)
            same = strcmp(first->points[k].id, p->points[k].id) == 0;
        if (!same) {
            ao_error_set(err, AO_ERR_INPUT, "%s/plan.json: not the plan of %s/plan.json "
                         "(shards must come from one sweep file)", dirs[i], dirs[0]);
            sweep_plan_destroy(p);
            sweep_plan_destroy(first);
            return -1;
        }
        if (!first)
            first = p;
        else
            sweep_plan_destroy(p);
    }
    if (!first) {
        ao_error_set(err, AO_ERR_INPUT, "--merge: no folders given");
        return -1;
    }
    char path[1400], from[1400];
    int rc = fs_mkdirs(out, err);
    if (rc == 0)
        rc = sweep_write_plan(first, out, err);
    for (int i = 0; rc == 0 && i < count; i++)
        for (int k = 0; rc == 0 && k < first->point_count; k++) {
            const sweep_point *q = &first->points[k];
            sweep_point_path(dirs[i], first, q, ".json", from, sizeof from);
            if (!fs_exists(from) || strcmp(dirs[i], out) == 0)
                continue;
            snprintf(path, sizeof path, "%s/points/%s", out, first->scenes[q->scene].name);
            rc = fs_mkdirs(path, err);
            static const char *const suffixes[] = {".exr", ".phong.png", ".phong_noao.png",
                                                   ".json"}; /* JSON last */
            for (int s = 0; rc == 0 && s < 4; s++) {
                sweep_point_path(dirs[i], first, q, suffixes[s], from, sizeof from);
                sweep_point_path(out, first, q, suffixes[s], path, sizeof path);
                if (fs_exists(from))
                    rc = fs_copy(from, path, err);
            }
        }
    sweep_plan_destroy(first);
    return rc == 0 ? (sweep_collect(out, err) < 0 ? -1 : 0) : -1;
}
