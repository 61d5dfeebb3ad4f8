/* external_check: the convention check of a command renderer: it draws the
 * bundled room, which is compared with the reference under each likely
 * mistake (flipped, mirrored, a pixel off, the other field-of-view axis);
 * the verdict is cached by the renderer's source hash. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "external.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric_conventions.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include <sys/resource.h>

/* ---- conventions (metrics/metric_conventions.h) ------------------------ */

/* The reference's AO and mask of a radius. */
static void ref_channels(const image *ref, double radius, const float **ao, const float **mask)
{
    char an[64], sn[64];
    rtao_channels_of(ref, radius, an, sn);
    *ao = image_channel(ref, an), *mask = image_channel(ref, "mask");
}

/* The check: the bundled room (its boxes put creases and contact lines
 * all over the image, off the centre: the corner's one crease through the
 * middle cannot tell a field-of-view axis or a pixel apart), at a size that
 * is not square (so that the field-of-view axis shows), its radius and
 * reference. */
#define CHECK_W 120
#define CHECK_H 80
/* The checksum a verdict carries over what it says: the renderer, its
 * sources and every score (16 hex digits). */
static void verdict_checksum(const sweep_renderer *r, const double score[MISTAKE_COUNT],
                             double agreement, char out[17])
{
    char text[1024];
    int n = snprintf(text, sizeof text, "%s|%s|%.17g", r->name, r->source_hash, agreement);
    for (int m = 0; m < MISTAKE_COUNT && n > 0 && (size_t)n < sizeof text; m++)
        n += snprintf(text + n, sizeof text - (size_t)n, "|%.17g", score[m]);
    snprintf(out, 17, "%016llx", (unsigned long long)scene_hash_bytes(SCENE_HASH_SEED, text, strlen(text)));
}

/* A cached verdict proves itself, as a cached reference does: the
 * renderer and sources it records must be these (a file copied over
 * another's name is checked again), its scores must pass as they would
 * today, and its checksum must be theirs (a hand-written verdict is
 * checked again). */
static int verdict_is(const char *path, const sweep_renderer *r)
{
    if (!fs_exists(path))
        return 0;
    ao_error e = {0};
    cJSON *o = jsonout_read(path, FS_MAX_JSON, &e);
    const char *name = o ? jsonout_str(o, "renderer") : NULL;
    const char *hash = o ? jsonout_str(o, "source_hash") : NULL;
    const char *sum = o ? jsonout_str(o, "checksum") : NULL;
    int same = name && hash && sum && strcmp(name, r->name) == 0 && strcmp(hash, r->source_hash) == 0;
    const cJSON *fit = o ? cJSON_GetObjectItemCaseSensitive(o, "gradient_fit") : NULL;
    double score[MISTAKE_COUNT];
    for (int m = 0; same && m < MISTAKE_COUNT; m++)
        same = !isnan(score[m] = jsonout_num(fit, METRIC_MISTAKE_KEYS[m]));
    double agreement = o ? jsonout_num(o, "value_agreement") : NAN;
    same = same && metric_mistake_judge(score, agreement) < 0;
    char want[17];
    if (same)
        verdict_checksum(r, score, agreement, want), same = strcmp(want, sum) == 0;
    cJSON_Delete(o);
    return same;
}

int ext_check_conventions(const sweep_renderer *r, const char *scenes_dir, const char *cache_dir,
                          ao_error *err)
{
    char scene_path[1200], verdict[1400], work[1400];
    snprintf(scene_path, sizeof scene_path, "%s/room.gltf", scenes_dir);
    snprintf(verdict, sizeof verdict, "%s/conventions-%s-%s.json", cache_dir, r->name, r->source_hash);
    /* Shards may share a cache: each its own work folder. */
    if (verdict_is(verdict, r))
        return 0; /* this renderer, these sources: passed before */
    snprintf(work, sizeof work, "%s/conventions-%s-XXXXXX", cache_dir, r->name);
    if (!mkdtemp(work)) { /* a name no one could plant a link at beforehand */
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot make a work folder: %s", cache_dir,
                     strerror(errno));
        return -1;
    }
    scene_load_desc ld = {.normals = 1};
    scene *s = scene_load(scene_path, &ld, err);
    if (!s)
        return -1;
    scene_camera_desc cd = {.width = CHECK_W, .height = CHECK_H};
    camera cam, cam_fov;
    int used_auto = 0, rc = scene_make_camera(s, &cd, &cam, &used_auto, err);
    double radius = s->defaults.has_ao_radius ? s->defaults.ao_radius : 0.5;
    image *ref = NULL, *ref_fov = NULL, *img = NULL;
    rtao_scene *rs = rc == 0 ? rtao_scene_create(s, 0, err) : NULL;
    if (rs) {
        rtao_desc rd = {.radii = {radius}, .radius_count = 1, .spp = 512, .seed = 1};
        rtao_stats st;
        cam_fov = cam;
        /* The image a renderer draws when it takes yfov for the horizontal
         * field of view: its vertical one is narrower by the aspect. */
        cam_fov.yfov = 2 * atan(tan(cam.yfov / 2) * CHECK_H / CHECK_W);
        ref = rtao_render(rs, &cam, &rd, &st, err);
        ref_fov = ref ? rtao_render(rs, &cam_fov, &rd, &st, err) : NULL;
        rtao_scene_destroy(rs);
    }
    rc = ref && ref_fov ? 0 : -1;
    if (rc == 0) {
        ext_job j = {.r = r, .scene_path = scene_path, .s = s, .cam = &cam, .radius = radius,
                     .seed = 1, .params = r->defaults, .point = "conventions", .work = work,
                     .ref = ref};
        rc = ext_render(&j, &img, err);
        if (rc)
            ao_error_prefix(err, "the convention check (the bundled room): ");
    }
    if (rc == 0) {
        double score[MISTAKE_COUNT];
        const float *ao = image_channel(img, "ao"), *ra, *rm, *fa, *fm;
        ref_channels(ref, radius, &ra, &rm);
        ref_channels(ref_fov, radius, &fa, &fm);
        metric_mistake_scores(ao, ra, rm, fa, fm, ref->width, ref->height, score);
        double agreement = metric_value_agreement(ao, ra, rm, ref->width, ref->height);
        /* A mistake fits when it explains the image's structure better
         * than the image as drawn, beyond the margin an honest renderer's
         * noise and bias leave; and whatever fits best must clear the
         * floors, or the image is not of this view at all (measured:
         * reports/README.md, "Conventions"). */
        int best = metric_mistake_judge(score, agreement);
        if (best == MISTAKE_COUNT) {
            ao_error_set(err, AO_ERR_INPUT, "renderers.%s: its image of the bundled room is not "
                         "the view it was given: %s (gradient fit %.3f, floor %.2f; value "
                         "agreement %.3f, floor %.2f); a field of view in other units or "
                         "scaled (radians read as degrees?), a camera looking elsewhere or "
                         "another scene? (reports/README.md, \"Conventions\")", r->name,
                         isnan(agreement) ? "constant over the surface"
                                          : "it fits no reading of the reference",
                         score[MISTAKE_AS_IS], METRIC_MISTAKE_FLOOR_FIT, agreement, METRIC_MISTAKE_FLOOR_VALUES);
            rc = -1;
        } else if (best >= 0) {
            ao_error_set(err, AO_ERR_INPUT, "renderers.%s: its image of the bundled room is %s: "
                         "its structure fits the reference read that way (%.3f) better than as "
                         "drawn (%.3f); fix the renderer's camera (reports/README.md, "
                         "\"Conventions\")", r->name, METRIC_MISTAKE_TEXT[best], score[best], score[MISTAKE_AS_IS]);
            rc = -1;
        } else {
            cJSON *o = cJSON_CreateObject();
            cJSON_AddStringToObject(o, "renderer", r->name);
            cJSON_AddStringToObject(o, "source_hash", r->source_hash);
            cJSON *ms = cJSON_AddObjectToObject(o, "gradient_fit");
            for (int m = 0; m < MISTAKE_COUNT; m++)
                cJSON_AddNumberToObject(ms, METRIC_MISTAKE_KEYS[m], score[m]);
            cJSON_AddNumberToObject(o, "value_agreement", agreement);
            char sum[17];
            verdict_checksum(r, score, agreement, sum);
            cJSON_AddStringToObject(o, "checksum", sum);
            rc = jsonout_write(o, verdict, err);
            cJSON_Delete(o);
        }
    }
    image_destroy(img);
    image_destroy(ref);
    image_destroy(ref_fov);
    scene_destroy(s);
    return rc;
}
