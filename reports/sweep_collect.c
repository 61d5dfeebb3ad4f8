/* sweep_collect: a sweep folder's finished points into results.json and
 * results.csv, and shard folders merged into one. Plain C: it reads images
 * and JSON, and renders nothing. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <limits.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "escape.h"
#include "result_keys.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "version.h"

/* ---- results ------------------------------------------------------------ */

/* The columns of results.csv: settings (what all methods share, then
 * every method's by its table), then metrics, then cost. */
static const char *const CSV_COMMON[] = {"method", "radius_scale", "radius", "noise", "blur",
                                         "accumulate", "noise_per_frame", "seed"};
/* A setting's column where a metric has its name (noise, bias). */
static const char *csv_column(const char *key)
{
    static const char *const renamed[][2] = {
        {"noise", "noise_size"}, {"blur", "blur_size"}, {"bias", "depth_bias"}};
    for (size_t i = 0; i < sizeof renamed / sizeof *renamed; i++)
        if (strcmp(key, renamed[i][0]) == 0)
            return renamed[i][1];
    return key;
}

/* Every setting's key, in column order; returns the count. */
static int csv_settings(const char *keys[])
{
    int n = 0;
    for (size_t i = 0; i < sizeof CSV_COMMON / sizeof *CSV_COMMON; i++)
        keys[n++] = CSV_COMMON[i];
    const char *own[SSAO_SETTING_KEYS_MAX];
    int no = ssao_method_setting_keys(own);
    for (int i = 0; i < no; i++)
        keys[n++] = own[i];
    return n;
}
#define CSV_METRIC(name, csv, dir, domain, noise, value) csv ? #name : NULL,
static const char *const CSV_METRICS[] = {METRIC_FIELDS(CSV_METRIC)};
#undef CSV_METRIC
#define NAME_OF(name, dir, domain, value) #name,
static const char *const CSV_SPLIT[] = {SWEEP_SPLIT_FIELDS(NAME_OF)};
#undef NAME_OF
#define NAME_OF(name, dir) #name,
static const char *const CSV_MOTION[] = {SWEEP_MOTION_FIELDS(NAME_OF)};
#undef NAME_OF

/* ",VALUE": a number as itself, a string as an RFC 4180 field (esc_csv). */
static void csv_value(FILE *f, const cJSON *v)
{
    fputc(',', f);
    if (cJSON_IsNumber(v))
        fprintf(f, "%.9g", v->valuedouble);
    else if (cJSON_IsString(v))
        esc_csv(f, v->valuestring);
    else if (cJSON_IsBool(v))
        fputs(cJSON_IsTrue(v) ? "1" : "0", f);
}

/* A point's JSON if it is there and was made for this point of the plan
 * (sweep_point_record_check); NULL otherwise: a file another build, size
 * or camera made is no result of this plan, so it counts as missing. The
 * first such file is named in `first`, and counted in *foreign. */
static cJSON *point_json(const sweep_plan *p, const sweep_point *q, const char *path, int *foreign,
                         char *first, size_t first_size)
{
    ao_error e = {0};
    cJSON *o = fs_exists(path) ? jsonout_read(path, FS_MAX_JSON, &e) : NULL;
    char what[800];
    if (o && sweep_point_record_check(p, q, cJSON_GetObjectItemCaseSensitive(o, "made_for"), what,
                                      sizeof what) != 0) {
        if (foreign && (*foreign)++ == 0 && first_size)
            snprintf(first, first_size, "%s: %s", path, what);
        cJSON_Delete(o);
        o = NULL;
    }
    return o;
}

/* A twin's image, read once (NULL when it is not there or not this
 * plan's: its JSON must be, as any point's). */
static const image *twin_image(const char *dir, const sweep_plan *p, int t, image **twins)
{
    if (!twins[t]) {
        char path[1400];
        sweep_point_path(dir, p, &p->points[t], ".json", path, sizeof path);
        cJSON *j = point_json(p, &p->points[t], path, NULL, NULL, 0);
        sweep_point_path(dir, p, &p->points[t], ".exr", path, sizeof path);
        ao_error e = {0};
        twins[t] = j && fs_exists(path) ? sweep_point_image(dir, p, &p->points[t], ".exr", &e) : NULL;
        cJSON_Delete(j);
    }
    return twins[t];
}

/* A row's "error_split": its error split against its twin and the view's
 * reference (metric.h), with the twin's banding and noise gap; nothing
 * when the twin or the reference is missing. */
static void split_row(const char *dir, const sweep_plan *p, const sweep_point *q, const image *ref,
                      image **twins, cJSON *row)
{
    cJSON *split = cJSON_AddObjectToObject(row, ROW_ERROR_SPLIT);
    int t = sweep_point_twin_index(p, q);
    const image *twin = t >= 0 ? twin_image(dir, p, t, twins) : NULL;
    if (!twin || !ref)
        return;
    ao_error e = {0};
    image *img = sweep_point_image(dir, p, q, ".exr", &e);
    metric_split sp;
    if (img && sweep_point_split(p, q, img, twin, ref, &sp, NULL, &e) == 0)
        metric_split_to_json(&sp, split);
    /* What sampling does to banding and noise: this setting against its
     * twin. */
    metric_result m;
    metric_images in = img ? metric_images_of(img, NULL, twin, NULL) : (metric_images){0};
    metric_desc md = {0};
    if (in.test && in.ref && metric_compare(&in, &md, &m, &e) == 0) {
        jsonout_number(split, "sampling_banding", m.banding);
        jsonout_number(split, "sampling_noise", m.noise);
    }
    image_destroy(img);
}

/* The race of a raced plan's rows (sweep_race; NULL when not raced, or
 * with *failed set when out of memory): run once, read by the rows' seeds
 * blocks and by the count of missing points. */
static sweep_race_out *race_of(const sweep_plan *p, const int *point_of, const cJSON *const *rows,
                               int n, int *failed)
{
    sweep_race_out *race = p->race ? malloc(((size_t)p->point_count + 1) * sizeof *race) : NULL;
    if (race && sweep_race(p, point_of, rows, n, race) != 0) {
        free(race);
        race = NULL;
    }
    *failed = p->race && !race;
    return race;
}

/* A raced plan's missing points: those its race needs and has no row of;
 * *left_out the planned points it does not need. */
static int race_missing(const sweep_plan *p, const sweep_race_out *race, const int *point_of, int n,
                        int *missing, int *left_out)
{
    char *have = calloc((size_t)p->point_count + 1, 1);
    if (!have)
        return -1;
    for (int i = 0; i < n; i++)
        have[point_of[i]] = 1;
    *missing = *left_out = 0;
    for (int i = 0; i < p->point_count; i++)
        if (!have[i]) {
            *missing += race[i].needed;
            *left_out += !race[i].needed;
        }
    free(have);
    return 0;
}

int sweep_collect(const char *dir, ao_error *err)
{
    sweep_plan *p = sweep_load_plan(dir, err);
    if (!p)
        return -1;
    cJSON *rows = cJSON_CreateArray();
    int missing = 0, foreign = 0;
    char foreign_first[1200] = "";
    char path[1400];
    /* Each point's twin, read once per view. */
    image **twins = calloc((size_t)p->point_count + 1, sizeof *twins);
    if (!twins) {
        sweep_plan_destroy(p);
        cJSON_Delete(rows);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    /* Each row's point, for the settings' numbers over their seeds. */
    int *point_of = malloc((size_t)(p->point_count + 1) * sizeof *point_of);
    cJSON **row_of = malloc((size_t)(p->point_count + 1) * sizeof *row_of);
    int nrows = 0;
    if (!point_of || !row_of) {
        free(point_of), free(row_of), free(twins);
        sweep_plan_destroy(p);
        cJSON_Delete(rows);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    int ref_refused = 0;
    char ref_first[1400] = "";
    for (int si = 0; si < p->scene_count; si++) {
        /* The view's reference beside its points, if it is this plan's
         * (a stale or foreign copy splits nothing: its rows say so by
         * lacking the terms). */
        snprintf(path, sizeof path, "%s/points/%s/%s", dir, p->scenes[si].name,
                 SWEEP_REFERENCE_FILE);
        ao_error re = {0};
        image *ref = fs_exists(path) ? sweep_view_reference(dir, p, si, &re) : NULL;
        if (fs_exists(path) && !ref && ref_refused++ == 0)
            snprintf(ref_first, sizeof ref_first, "%s", re.msg);
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si)
                continue;
            sweep_point_path(dir, p, q, ".json", path, sizeof path);
            cJSON *row = point_json(p, q, path, &foreign, foreign_first, sizeof foreign_first);
            if (!row) {
                missing++;
                continue;
            }
            cJSON_AddItemToArray(rows, row);
            split_row(dir, p, q, ref, twins, row);
            point_of[nrows] = i, row_of[nrows++] = row;
        }
        for (int i = 0; i < p->point_count; i++)
            if (p->points[i].scene == si)
                image_destroy(twins[i]), twins[i] = NULL;
        image_destroy(ref);
    }
    free(twins);
    int rc = 0;
    sweep_race_out *race = race_of(p, point_of, (const cJSON *const *)row_of, nrows, &rc);
    rc = rc ? -1 : sweep_seed_rows(p, point_of, row_of, nrows, race);
    /* A raced sweep misses only the points its race still needs; the
     * others it left out by design, and says how many. */
    int left_out = 0;
    if (rc == 0 && race)
        rc = race_missing(p, race, point_of, nrows, &missing, &left_out);
    free(race);
    free(point_of), free(row_of);
    if (rc != 0) {
        sweep_plan_destroy(p);
        cJSON_Delete(rows);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, RESULTS_VERSION, SSAOVAL_VERSION);
    cJSON_AddNumberToObject(root, RESULTS_POINTS_PLANNED, p->point_count);
    cJSON_AddNumberToObject(root, RESULTS_POINTS_MISSING, missing);
    if (p->race) {
        cJSON *r = cJSON_AddObjectToObject(root, RESULTS_RACE);
        cJSON_AddNumberToObject(r, "cap", p->seed_count);
        cJSON_AddNumberToObject(r, "sigmas", SWEEP_RACE_SIGMAS);
        cJSON_AddNumberToObject(r, "rendered", nrows);
        cJSON_AddNumberToObject(r, "left_out", left_out);
    }
    if (ref_refused) { /* views whose reference copy is not this plan's: no split */
        cJSON_AddNumberToObject(root, RESULTS_REFERENCES_REFUSED, ref_refused);
        cJSON_AddStringToObject(root, RESULTS_FIRST_REFERENCE_REFUSED, ref_first);
    }
    if (foreign) { /* missing because their files are another plan's: say which */
        cJSON_AddNumberToObject(root, RESULTS_POINTS_FOREIGN, foreign);
        cJSON_AddStringToObject(root, RESULTS_FIRST_FOREIGN, foreign_first);
    }
    cJSON_AddItemToObject(root, RESULTS_ROWS, rows);
    snprintf(path, sizeof path, "%s/results.json", dir);
    rc = jsonout_write(root, path, err);

    /* The same rows, flat, for spreadsheets. */
    char tmp[1500];
    snprintf(path, sizeof path, "%s/results.csv", dir);
    FILE *f = rc == 0 ? fs_open_temp(path, tmp, sizeof tmp, err) : NULL;
    if (rc == 0 && !f)
        rc = -1;
    if (f) {
        const char *settings[16 + SSAO_SETTING_KEYS_MAX];
        int nset = csv_settings(settings);
        fputs("scene,id,converged,is_default", f);
        for (int i = 0; i < nset; i++)
            fprintf(f, ",%s", csv_column(settings[i]));
        for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
            if (CSV_METRICS[i])
                fprintf(f, ",%s", CSV_METRICS[i]);
        for (size_t i = 0; i < sizeof CSV_SPLIT / sizeof *CSV_SPLIT; i++)
            fprintf(f, ",%s", CSV_SPLIT[i]);
        for (size_t i = 0; i < sizeof CSV_MOTION / sizeof *CSV_MOTION; i++)
            fprintf(f, ",%s", CSV_MOTION[i]);
        fputs(",frame_seconds,depth_seconds,ao_seconds,blur_seconds,fetches_per_pixel,params", f);
        /* The setting over its seeds (the same on each of its rows). */
        fputs(",seeds,seed_spread", f);
        for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
            if (CSV_METRICS[i])
                fprintf(f, ",%s_seed_mean,%s_seed_stderr", CSV_METRICS[i], CSV_METRICS[i]);
        fputc('\n', f);
        for (const cJSON *row = rows->child; row; row = row->next) {
            const cJSON *s = cJSON_GetObjectItemCaseSensitive(row, ROW_SETTINGS);
            const cJSON *m = cJSON_GetObjectItemCaseSensitive(row, ROW_METRICS);
            const cJSON *cv = cJSON_GetObjectItemCaseSensitive(row, ROW_ERROR_SPLIT);
            const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, ROW_TIMING);
            const cJSON *ps = cJSON_GetObjectItemCaseSensitive(t, "pass_seconds");
            esc_csv(f, jsonout_str(row, ROW_SCENE) ? jsonout_str(row, ROW_SCENE) : "");
            csv_value(f, cJSON_GetObjectItemCaseSensitive(row, ROW_ID));
            fprintf(f, ",%d,%d", cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, ROW_CONVERGED)),
                    cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, ROW_IS_DEFAULT)));
            for (int i = 0; i < nset; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(s, settings[i]));
            for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
                if (CSV_METRICS[i])
                    csv_value(f, cJSON_GetObjectItemCaseSensitive(m, CSV_METRICS[i]));
            for (size_t i = 0; i < sizeof CSV_SPLIT / sizeof *CSV_SPLIT; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(cv, CSV_SPLIT[i]));
            for (size_t i = 0; i < sizeof CSV_MOTION / sizeof *CSV_MOTION; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(m, CSV_MOTION[i]));
            csv_value(f, cJSON_GetObjectItemCaseSensitive(t, "frame_seconds"));
            static const char *const passes[] = {"DepthPrePass", "AOPass", "AOBlur"};
            for (int i = 0; i < 3; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(ps, passes[i]));
            csv_value(f, cJSON_GetObjectItemCaseSensitive(row, ROW_FETCHES_PER_PIXEL));
            /* A renderer of the sweep's own: its parameters, "NAME=VALUE ...". */
            char params[512] = "";
            const cJSON *pj = cJSON_GetObjectItemCaseSensitive(s, "params");
            for (const cJSON *v = cJSON_IsObject(pj) ? pj->child : NULL; v; v = v->next)
                if (cJSON_IsNumber(v))
                    snprintf(params + strlen(params), sizeof params - strlen(params), "%s%s=%.9g",
                             params[0] ? " " : "", v->string, v->valuedouble);
            fputc(',', f);
            esc_csv(f, params);
            const cJSON *sd = cJSON_GetObjectItemCaseSensitive(row, ROW_SEEDS);
            csv_value(f, cJSON_GetObjectItemCaseSensitive(sd, "count"));
            csv_value(f, cJSON_GetObjectItemCaseSensitive(sd, "spread"));
            const cJSON *mean = cJSON_GetObjectItemCaseSensitive(sd, "mean");
            const cJSON *se = cJSON_GetObjectItemCaseSensitive(sd, "stderr");
            for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
                if (CSV_METRICS[i]) {
                    csv_value(f, cJSON_GetObjectItemCaseSensitive(mean, CSV_METRICS[i]));
                    csv_value(f, cJSON_GetObjectItemCaseSensitive(se, CSV_METRICS[i]));
                }
            fputc('\n', f);
        }
        rc = fs_close_commit(f, tmp, path, err);
    }
    cJSON_Delete(root);
    sweep_plan_destroy(p);
    return rc == 0 ? missing : -1;
}

/* ---- results, checked on read -------------------------------------------- */

/* A metric's domain (metric.h's METRIC_FIELDS): counts are non-negative
 * integers; signed errors and psnr any finite number; ssim in [-1, 1];
 * every other metric an error magnitude or spread, non-negative. */
static const char *metric_domain_error(const char *key, double v)
{
    int domain = metric_domain_of(key);
    if (!isfinite(v))
        return "not finite";
    if (domain == METRIC_COUNT && (v < 0 || v != floor(v)))
        return "not a non-negative integer";
    if (domain == METRIC_UNIT && !(v >= -1 && v <= 1))
        return "outside [-1, 1]";
    if ((domain == METRIC_MAGNITUDE || domain < 0) && v < 0)
        return "negative";
    return NULL;
}

static int check_row(const cJSON *row, int i, const char *file, ao_error *err)
{
    if (!cJSON_IsObject(row) || !jsonout_str(row, ROW_SCENE) || !jsonout_str(row, ROW_ID)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d]: expected an object with a scene and an id",
                     file, i);
        return -1;
    }
    /* The blocks every row has (a point's JSON, as the runner writes it):
     * a row without one is incomplete, refused by name, never read as if
     * its numbers were absent by design. */
    static const char *const blocks[] = {ROW_METRICS, ROW_SETTINGS, ROW_TIMING, ROW_MADE_FOR,
                                         ROW_PROVENANCE};
    for (size_t k = 0; k < sizeof blocks / sizeof *blocks; k++)
        if (!cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(row, blocks[k]))) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].%s: %s", file, i, blocks[k],
                         cJSON_GetObjectItemCaseSensitive(row, blocks[k]) ? "expected an object"
                                                                           : "missing: the row is incomplete");
            return -1;
        }
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(row, ROW_METRICS);
    for (const cJSON *v = m->child; v; v = v->next) {
        /* excluded_pixels: {total, background, edges, nonfinite}, counts. */
        if (strcmp(v->string, "excluded_pixels") == 0 && cJSON_IsObject(v)) {
            for (const cJSON *c = v->child; c; c = c->next)
                if (!cJSON_IsNumber(c) || metric_domain_error("pixels", c->valuedouble)) {
                    ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].metrics.excluded_pixels.%s: "
                                 "expected a non-negative integer", file, i, c->string);
                    return -1;
                }
            continue;
        }
        const char *why = cJSON_IsNull(v) ? NULL
                          : !cJSON_IsNumber(v) ? "expected a number or null"
                                               : metric_domain_error(v->string, v->valuedouble);
        if (why) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].metrics.%s: %s", file, i, v->string, why);
            return -1;
        }
    }
    /* The split's numbers, each in its domain (sweep.h's SWEEP_SPLIT_FIELDS). */
    const cJSON *sp = cJSON_GetObjectItemCaseSensitive(row, ROW_ERROR_SPLIT);
#define SPLIT_CHECK(name, dir, domain, value)                                                  \
    {                                                                                          \
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(sp, #name);                          \
        if (v && !cJSON_IsNull(v) &&                                                           \
            !(cJSON_IsNumber(v) && isfinite(v->valuedouble) &&                                 \
              (domain != METRIC_MAGNITUDE || v->valuedouble >= 0))) {                          \
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].error_split.%s: expected a %s or "    \
                         "null", file, i, #name, domain == METRIC_MAGNITUDE                     \
                         ? "non-negative number" : "finite number");                            \
            return -1;                                                                         \
        }                                                                                      \
    }
    if (sp && !cJSON_IsObject(sp)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].error_split: expected an object", file, i);
        return -1;
    }
    SWEEP_SPLIT_FIELDS(SPLIT_CHECK)
#undef SPLIT_CHECK
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, ROW_TIMING);
    const struct { const cJSON *obj; const char *key, *where; } nums[] = {
        {row, "fetches_per_pixel", ""}, {t, "frame_seconds", "timing."},
        {t, "wall_frame_seconds", "timing."}};
    for (size_t k = 0; k < sizeof nums / sizeof *nums; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(nums[k].obj, nums[k].key);
        if (v && !cJSON_IsNull(v) && !(cJSON_IsNumber(v) && isfinite(v->valuedouble) &&
                                       v->valuedouble >= 0)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].%s%s: expected a non-negative number "
                         "or null", file, i, nums[k].where, nums[k].key);
            return -1;
        }
    }
    return 0;
}

static int by_key(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* A row's provenance value as text (numbers too), NULL when absent. */
static const char *prov_text(const cJSON *row, const char *key, char *buf, size_t size)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(row, ROW_PROVENANCE), key);
    if (cJSON_IsNumber(v)) {
        snprintf(buf, size, "%g", v->valuedouble);
        return buf;
    }
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

int sweep_check_results(const sweep_plan *p, const cJSON *results, const char *file,
                        int *missing, char *first_missing, size_t first_size, ao_error *err)
{
    const cJSON *rows = cJSON_GetObjectItemCaseSensitive(results, RESULTS_ROWS);
    if (!cJSON_IsArray(rows)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: rows: expected a list (not written by ssaoval "
                     "sweep?)", file);
        return -1;
    }
    static const char *const counts[] = {"points_planned", "points_missing"};
    for (int k = 0; k < 2; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(results, counts[k]);
        if (v && !(cJSON_IsNumber(v) && v->valuedouble >= 0 &&
                   v->valuedouble == floor(v->valuedouble))) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %s: expected a non-negative integer", file,
                         counts[k]);
            return -1;
        }
    }
    /* The plan's points as sorted "scene\nid" keys; each row finds its own
     * and marks it (a second row of the same point is a duplicate). */
    size_t np = (size_t)p->point_count, klen = sizeof p->scenes[0].name + sizeof p->points[0].id;
    char *keys = malloc(np * klen + 1), **sorted = malloc((np + 1) * sizeof *sorted);
    unsigned char *seen = calloc(np + 1, 1);
    int rc = keys && sorted && seen ? 0 : -1;
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    for (size_t i = 0; rc == 0 && i < np; i++) {
        sorted[i] = keys + i * klen;
        snprintf(sorted[i], klen, "%s\n%s", p->scenes[p->points[i].scene].name, p->points[i].id);
    }
    if (rc == 0)
        qsort(sorted, np, sizeof *sorted, by_key);
    int ri = 0, nrows = cJSON_GetArraySize(rows);
    int *point_of = malloc((size_t)(nrows + 1) * sizeof *point_of);
    const cJSON **row_of = malloc((size_t)(nrows + 1) * sizeof *row_of);
    if (rc == 0 && (!point_of || !row_of)) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        rc = -1;
    }
    const cJSON *first_row = rows->child, *first_gl = NULL;
    for (const cJSON *row = rc == 0 ? rows->child : NULL; row; row = row->next, ri++) {
        if ((rc = check_row(row, ri, file, err)) != 0)
            break;
        /* One result set, one build and one set of shaders: rows of two
         * (a resume or merge by hand) are two experiments. A command's
         * rows have no shaders of ours (their renderer_hash says theirs). */
        const char *kind = jsonout_str(cJSON_GetObjectItemCaseSensitive(row, ROW_SETTINGS), "renderer");
        int command = kind && strcmp(kind, "command") == 0;
        if (!command && !first_gl)
            first_gl = row;
        static const char *const same[] = {"build", "shader_hash", "metrics"};
        for (int k = 0; k < 3 && rc == 0; k++) {
            if (k == 1 && command)
                continue;
            char an[32], bn[32];
            const char *a = prov_text(k == 1 ? first_gl : first_row, same[k], an, sizeof an);
            const char *b = prov_text(row, same[k], bn, sizeof bn);
            if ((a || b) && (!a || !b || strcmp(a, b) != 0)) {
                ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d].provenance.%s: %s, rows[0] has %s: "
                             "results of two builds are mixed", file, ri, same[k],
                             b ? b : "none", a ? a : "none");
                rc = -1;
            }
        }
        if (rc)
            break;
        char want[sizeof p->scenes[0].name + sizeof p->points[0].id + 2];
        snprintf(want, sizeof want, "%s\n%s", jsonout_str(row, ROW_SCENE), jsonout_str(row, ROW_ID));
        const char *w = want;
        char **hit = np ? bsearch(&w, sorted, np, sizeof *sorted, by_key) : NULL;
        if (!hit) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d]: point %s/%s is not in plan.json", file,
                         ri, jsonout_str(row, ROW_SCENE), jsonout_str(row, ROW_ID));
            rc = -1;
            break;
        }
        if (seen[hit - sorted]++) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d]: point %s/%s appears twice", file, ri,
                         jsonout_str(row, ROW_SCENE), jsonout_str(row, ROW_ID));
            rc = -1;
            break;
        }
        /* The row is the plan's point, made by the plan's build at its
         * size, camera and settings: not a row of another experiment that
         * happens to share its name. */
        const sweep_point *q = &p->points[(*hit - keys) / klen];
        point_of[ri] = (int)(q - p->points), row_of[ri] = row;
        char what[800];
        if (sweep_point_record_check(p, q, cJSON_GetObjectItemCaseSensitive(row, ROW_MADE_FOR), what,
                                     sizeof what) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d] (%s/%s): not made for plan.json's point: "
                         "%s (run the sweep again, or --resume, to render it for this plan)", file,
                         ri, jsonout_str(row, ROW_SCENE), jsonout_str(row, ROW_ID), what);
            rc = -1;
            break;
        }
        const char *ref = jsonout_str(row, ROW_REFERENCE);
        if (!sweep_reference_named(ref, p->scenes[q->scene].name)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: rows[%d] (%s/%s).reference: %s", file, ri,
                         jsonout_str(row, ROW_SCENE), jsonout_str(row, ROW_ID),
                         ref ? "not a reference of a sweep's cache (ref-VIEW-HASH.exr)" : "none recorded");
            rc = -1;
            break;
        }
    }
    /* The race, run again on these rows: what their seeds blocks say of
     * it, and which planned points it left out (no missing points). */
    int no_memory = 0;
    sweep_race_out *race = rc == 0 ? race_of(p, point_of, row_of, ri, &no_memory) : NULL;
    if (no_memory) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        rc = -1;
    }
    /* Each setting's numbers over its seeds are its rows'. */
    if (rc == 0)
        rc = sweep_seed_rows_check(p, point_of, row_of, ri, race, file, err);
    free(point_of);
    free(row_of);
    if (rc == 0) {
        *missing = 0;
        if (first_size)
            first_missing[0] = '\0';
        for (size_t i = 0; i < np; i++)
            if (!seen[i] && (!race || race[(sorted[i] - keys) / klen].needed) && (*missing)++ < 3 &&
                first_size) {
                size_t at = strlen(first_missing);
                snprintf(first_missing + at, first_size - at, "%s%.*s/%s", at ? ", " : "",
                         (int)strcspn(sorted[i], "\n"), sorted[i],
                         sorted[i] + strcspn(sorted[i], "\n") + 1);
            }
        /* The rows are the truth: a stale points_missing (rows deleted
         * by hand) does not hide a missing point. */
    }
    free(race);
    free(keys), free(sorted), free(seen);
    return rc;
}

/* A shard's point into out: its JSON only when made for this point of the
 * plan, each of its files only a regular file inside the shard (a link to
 * a key file is not copied into a folder others read), its reference
 * copied into out/cache so that the merged folder stands alone. */
static int merge_point(const sweep_plan *p, const sweep_point *q, const char *shard,
                       const char *out, ao_error *err)
{
    char from[1400], path[1400], what[800];
    sweep_point_path(shard, p, q, ".json", from, sizeof from);
    cJSON *o = jsonout_read(from, FS_MAX_JSON, err);
    if (!o)
        return -1;
    int rc = 0;
    if (sweep_point_record_check(p, q, cJSON_GetObjectItemCaseSensitive(o, "made_for"), what,
                                 sizeof what) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not made for the plan's point: %s", from, what);
        rc = -1;
    }
    snprintf(path, sizeof path, "%s/points/%s", out, p->scenes[q->scene].name);
    rc = rc ? rc : fs_mkdirs_real(out, path, err);
    static const char *const suffixes[] = {".exr", ".ao.png", ".phong.png", ".phong_noao.png",
                                           SWEEP_FRAMES_SUFFIX};
    for (int s = 0; rc == 0 && s < (int)(sizeof suffixes / sizeof *suffixes); s++) {
        sweep_point_path(shard, p, q, suffixes[s], from, sizeof from);
        sweep_point_path(out, p, q, suffixes[s], path, sizeof path);
        struct stat st;
        if (lstat(from, &st) != 0)
            continue;
        if (!fs_is_regular_inside(from, shard)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: not a regular file inside %s (a link?): not "
                         "merged", from, shard);
            rc = -1;
        } else {
            rc = fs_copy(from, path, err);
        }
    }
    /* The reference: the shard's own copy of its view's, when it is the
     * plan's (sweep_view_reference), copied under the name the cache gives
     * it. The path the point's JSON names is never opened: a shard is input
     * from someone else, and it could name any file of this machine. */
    const char *ref = jsonout_str(o, "reference");
    const char *base = ref ? strrchr(ref, '/') : NULL;
    base = base ? base + 1 : ref;
    if (rc == 0 && ref) {
        char cache[1400], to[1400], abs_to[PATH_MAX], copy[1400];
        const char *scene = p->scenes[q->scene].name;
        if (!sweep_reference_named(ref, scene)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: reference: '%s' is not a name the cache gives a "
                         "reference of %s (ref-%s-HASH.exr)", from, ref, scene, scene);
            rc = -1;
        }
        image *vr = rc == 0 ? sweep_view_reference(shard, p, q->scene, err) : NULL;
        if (rc == 0 && !vr)
            rc = -1;
        image_destroy(vr);
        snprintf(cache, sizeof cache, "%s/cache", out);
        snprintf(to, sizeof to, "%s/%s", cache, base);
        snprintf(copy, sizeof copy, "%s/points/%s/%s", shard, scene, SWEEP_REFERENCE_FILE);
        rc = rc ? rc : fs_mkdirs_real(out, cache, err);
        if (rc == 0 && !fs_exists(to))
            rc = fs_copy(copy, to, err);
        if (rc == 0 && realpath(to, abs_to))
            cJSON_ReplaceItemInObjectCaseSensitive(o, "reference", cJSON_CreateString(abs_to));
    }
    sweep_point_path(out, p, q, ".json", path, sizeof path);
    rc = rc ? rc : jsonout_write(o, path, err); /* last: its presence marks the point */
    cJSON_Delete(o);
    return rc;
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
        char what[700];
        if (first && sweep_plan_joinable(first, p, SWEEP_JOIN_SAME, what, sizeof what) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s/plan.json: not the plan of %s/plan.json (%s): "
                         "shards must come from one sweep file and one ssaoval", dirs[i], dirs[0],
                         what);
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
    char from[1400];
    int rc = fs_mkdirs(out, err), lock = -1;
    /* One writer: a sweep writing into out, or a second merge, is refused. */
    if (rc == 0 && (lock = fs_lock_folder(out, "merge", err)) < 0)
        rc = -1;
    if (rc == 0)
        rc = sweep_write_plan(first, out, err);
    for (int i = 0; rc == 0 && i < count; i++)
        for (int k = 0; rc == 0 && k < first->point_count; k++) {
            const sweep_point *q = &first->points[k];
            sweep_point_path(dirs[i], first, q, ".json", from, sizeof from);
            if (!fs_exists(from) || strcmp(dirs[i], out) == 0)
                continue;
            rc = merge_point(first, q, dirs[i], out, err);
        }
    /* Each view's reference copy, from the first folder that has one (the
     * split checks it is the plan's). */
    for (int si = 0; rc == 0 && si < first->scene_count; si++) {
        char to[1400];
        snprintf(to, sizeof to, "%s/points/%s/%s", out, first->scenes[si].name, SWEEP_REFERENCE_FILE);
        for (int i = 0; rc == 0 && i < count && !fs_exists(to); i++) {
            snprintf(from, sizeof from, "%s/points/%s/%s", dirs[i], first->scenes[si].name,
                     SWEEP_REFERENCE_FILE);
            if (fs_exists(from) && strcmp(dirs[i], out) != 0 && fs_is_regular_inside(from, dirs[i]))
                rc = fs_copy(from, to, err);
        }
    }
    int missing = rc == 0 ? sweep_collect(out, err) : -1;
    if (lock >= 0)
        close(lock); /* and with it the lock */
    sweep_plan_destroy(first);
    return missing;
}
