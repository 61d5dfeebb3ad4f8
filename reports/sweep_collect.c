/* sweep_collect: a sweep folder's finished points into results.json and
 * results.csv, and shard folders merged into one. Plain C: it reads images
 * and JSON, and renders nothing. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "version.h"

/* ---- results ------------------------------------------------------------ */

/* The columns of results.csv: settings, then metrics, then cost. */
static const char *const CSV_SETTINGS[] = {"method", "kernel", "radius_scale", "radius", "noise",
                                           "blur", "range_check", "bias", "seed", "directions",
                                           "slices", "steps", "angle_bias", "falloff"};
/* Named apart from the metrics of the same name (noise, bias). */
static const char *const CSV_SETTING_COLUMNS[] = {"method", "kernel", "radius_scale", "radius",
                                                  "noise_size", "blur_size", "range_check",
                                                  "depth_bias", "seed", "directions", "slices",
                                                  "steps", "angle_bias", "falloff"};
#define CSV_METRIC(name, csv, value) csv ? #name : NULL,
static const char *const CSV_METRICS[] = {METRIC_FIELDS(CSV_METRIC)};
#undef CSV_METRIC
#define NAME_OF(name) #name,
static const char *const CSV_SPLIT[] = {SWEEP_SPLIT_FIELDS(NAME_OF)};
#undef NAME_OF

/* ",VALUE": a number as itself, a string as an RFC 4180 field (esc_csv). */
static void csv_value(FILE *f, const cJSON *v)
{
    fputc(',', f);
    if (cJSON_IsNumber(v))
        fprintf(f, "%.9g", v->valuedouble);
    else if (cJSON_IsString(v))
        esc_csv(f, v->valuestring);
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
        /* The converged image of each method and radius: the yardstick of
         * sampling error, and the method's own error. */
        enum { MAX_CONV = RTAO_MAX_RADII * SSAO_METHOD_COUNT };
        image *conv[MAX_CONV] = {0};
        double conv_r[MAX_CONV];
        ssao_method conv_method[MAX_CONV];
        cJSON *conv_m[MAX_CONV] = {0};
        int nconv = 0;
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si || !q->converged || nconv == MAX_CONV)
                continue;
            conv_method[nconv] = q->method;
            sweep_point_path(dir, p, q, ".exr", path, sizeof path);
            ao_error e = {0};
            conv[nconv] = fs_exists(path) ? image_read(path, &e) : NULL;
            sweep_point_path(dir, p, q, ".json", path, sizeof path);
            conv_m[nconv] = fs_exists(path) ? jsonout_read(path, FS_MAX_JSON, &e) : NULL;
            conv_r[nconv++] = q->radius;
        }
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si)
                continue;
            sweep_point_path(dir, p, q, ".json", path, sizeof path);
            ao_error e = {0};
            cJSON *row = fs_exists(path) ? jsonout_read(path, FS_MAX_JSON, &e) : NULL;
            if (!row) {
                missing++;
                continue;
            }
            /* Bias and sampling error apart. */
            int k = 0;
            while (k < nconv && (conv_r[k] != q->radius || conv_method[k] != q->method))
                k++;
            cJSON *split = cJSON_AddObjectToObject(row, "error_split");
            if (k < nconv && conv[k] && conv_m[k]) {
                const cJSON *cm = cJSON_GetObjectItemCaseSensitive(conv_m[k], "metrics");
                jsonout_number(split, "method_rmse", jsonout_num(cm, "rmse"));
                jsonout_number(split, "method_bias", jsonout_num(cm, "bias"));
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
            if (CSV_METRICS[i])
                fprintf(f, ",%s", CSV_METRICS[i]);
        for (size_t i = 0; i < sizeof CSV_SPLIT / sizeof *CSV_SPLIT; i++)
            fprintf(f, ",%s", CSV_SPLIT[i]);
        fputs(",frame_seconds,depth_seconds,ao_seconds,blur_seconds,fetches_per_pixel\n", f);
        for (const cJSON *row = rows->child; row; row = row->next) {
            const cJSON *s = cJSON_GetObjectItemCaseSensitive(row, "settings");
            const cJSON *m = cJSON_GetObjectItemCaseSensitive(row, "metrics");
            const cJSON *cv = cJSON_GetObjectItemCaseSensitive(row, "error_split");
            const cJSON *t = cJSON_GetObjectItemCaseSensitive(row, "timing");
            const cJSON *ps = cJSON_GetObjectItemCaseSensitive(t, "pass_seconds");
            esc_csv(f, jsonout_str(row, "scene") ? jsonout_str(row, "scene") : "");
            csv_value(f, cJSON_GetObjectItemCaseSensitive(row, "id"));
            fprintf(f, ",%d,%d", cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, "converged")),
                    cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(row, "is_default")));
            for (size_t i = 0; i < sizeof CSV_SETTINGS / sizeof *CSV_SETTINGS; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(s, CSV_SETTINGS[i]));
            for (size_t i = 0; i < sizeof CSV_METRICS / sizeof *CSV_METRICS; i++)
                if (CSV_METRICS[i])
                    csv_value(f, cJSON_GetObjectItemCaseSensitive(m, CSV_METRICS[i]));
            for (size_t i = 0; i < sizeof CSV_SPLIT / sizeof *CSV_SPLIT; i++)
                csv_value(f, cJSON_GetObjectItemCaseSensitive(cv, CSV_SPLIT[i]));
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
    return rc == 0 ? sweep_collect(out, err) : -1;
}
