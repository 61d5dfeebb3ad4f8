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
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include <sys/resource.h>

/* ---- conventions -------------------------------------------------------- */

/* A likely mistake: how the renderer's image would relate to the truth. */
typedef enum mistake {
    AS_IS, FLIPPED, MIRRORED, LEFT, RIGHT, UP, DOWN, OTHER_FOV, MISTAKE_COUNT
} mistake;

static const char *const MISTAKE_TEXT[MISTAKE_COUNT] = {
    [AS_IS] = "as it is",
    [FLIPPED] = "upside down: its row 0 is the bottom (the suite's row 0 is the top of the image)",
    [MIRRORED] = "mirrored left to right (a handedness or an x axis the other way)",
    [LEFT] = "one pixel to the left (pixel centres at x, not x + 0.5?)",
    [RIGHT] = "one pixel to the right (pixel centres at x, not x + 0.5?)",
    [UP] = "one pixel up (pixel centres at y, not y + 0.5?)",
    [DOWN] = "one pixel down (pixel centres at y, not y + 0.5?)",
    [OTHER_FOV] = "drawn with yfov as the horizontal field of view (the suite's yfov is vertical)"};

/* The value the renderer's image would hold at (x, y) if it made mistake m
 * and were otherwise right: the reference there. -1 when out of the image. */
static int source_pixel(mistake m, int x, int y, int w, int h)
{
    switch (m) {
    case FLIPPED: y = h - 1 - y; break;
    case MIRRORED: x = w - 1 - x; break;
    case LEFT: x = x + 1; break;
    case RIGHT: x = x - 1; break;
    case UP: y = y + 1; break;
    case DOWN: y = y - 1; break;
    default: break;
    }
    return x < 0 || y < 0 || x >= w || y >= h ? -1 : y * w + x;
}

/* How well the image's structure fits each mistake's expectation: the
 * cosine between the image's gradient field and the expected image's,
 * over interior pixels that are surface (and away from its edge) under
 * every reading. Gradients, not values: a renderer's own error (a bias,
 * a smooth over- or under-darkening) is smooth and adds little gradient,
 * while a crease or contact line moved by a pixel, or drawn upside down,
 * moves the largest gradients of the image. */
static void score_mistakes(const float *img, const image *ref, const image *ref_fov, double radius,
                           double score[])
{
    int w = ref->width, h = ref->height;
    char an[64], sn[64];
    rtao_channels_of(ref, radius, an, sn);
    const float *ra = image_channel(ref, an), *rm = image_channel(ref, "mask");
    const float *fa = image_channel(ref_fov, an), *fm = image_channel(ref_fov, "mask");
    double dot[MISTAKE_COUNT] = {0}, ee[MISTAKE_COUNT] = {0}, ii = 0;
    for (int y = 2; y < h - 2; y++)
        for (int x = 2; x < w - 2; x++) {
            /* The pixel and its four neighbours: surface under every reading. */
            int ok = 1;
            for (int dy = -1; dy <= 1 && ok; dy++)
                for (int dx = -1; dx <= 1 && ok; dx++) {
                    if (dx && dy)
                        continue;
                    int i = (y + dy) * w + x + dx;
                    ok = fm[i] > 0.5f && rm[i] > 0.5f;
                    for (int m = 0; ok && m < MISTAKE_COUNT; m++) {
                        int k = m == OTHER_FOV ? i : source_pixel((mistake)m, x + dx, y + dy, w, h);
                        ok = k >= 0 && rm[k] > 0.5f;
                    }
                }
            if (!ok)
                continue;
            int i = y * w + x;
            double gx = img[i + 1] - img[i - 1], gy = img[i + w] - img[i - w];
            ii += gx * gx + gy * gy;
            for (int m = 0; m < MISTAKE_COUNT; m++) {
                double ex, ey;
                if (m == OTHER_FOV) {
                    ex = fa[i + 1] - fa[i - 1], ey = fa[i + w] - fa[i - w];
                } else {
                    /* The expectation at (x, y) is the reference at the
                     * mistake's source pixel; its gradient by differences
                     * of the expectation itself. */
                    double xp = ra[source_pixel((mistake)m, x + 1, y, w, h)];
                    double xm = ra[source_pixel((mistake)m, x - 1, y, w, h)];
                    double yp = ra[source_pixel((mistake)m, x, y + 1, w, h)];
                    double ym = ra[source_pixel((mistake)m, x, y - 1, w, h)];
                    ex = xp - xm, ey = yp - ym;
                }
                dot[m] += gx * ex + gy * ey;
                ee[m] += ex * ex + ey * ey;
            }
        }
    for (int m = 0; m < MISTAKE_COUNT; m++)
        score[m] = ii > 0 && ee[m] > 0 ? dot[m] / sqrt(ii * ee[m]) : NAN;
}

/* The image's agreement with the view in absolute terms: the correlation
 * of its values with the reference's over the surface, both smoothed by a
 * 5x5 box (a renderer's own noise averages out, its picture does not).
 * The gradient fit compares readings of one image with each other; an
 * image of something else (another field of view, another direction,
 * another scene, a constant) fits none of them, and only this says so.
 * NaN when the image is constant over the surface. */
static double value_agreement(const float *img, const image *ref, double radius)
{
    int w = ref->width, h = ref->height;
    char an[64], sn[64];
    rtao_channels_of(ref, radius, an, sn);
    const float *ra = image_channel(ref, an), *rm = image_channel(ref, "mask");
    double n = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (int y = 2; y < h - 2; y++)
        for (int x = 2; x < w - 2; x++) {
            if (!(rm[y * w + x] > 0.5f))
                continue;
            double a = 0, b = 0, c = 0;
            for (int dy = -2; dy <= 2; dy++)
                for (int dx = -2; dx <= 2; dx++) {
                    int i = (y + dy) * w + x + dx;
                    if (rm[i] > 0.5f && isfinite(img[i]))
                        a += img[i], b += ra[i], c++;
                }
            a /= c, b /= c;
            n++, sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b;
        }
    double va = saa - sa * sa / n, vb = sbb - sb * sb / n, cab = sab - sa * sb / n;
    return n > 1 && va > 1e-12 * n && vb > 0 ? cab / sqrt(va * vb) : NAN;
}

/* The check: the bundled room (its boxes put creases and contact lines
 * all over the image, off the centre: the corner's one crease through the
 * middle cannot tell a field-of-view axis or a pixel apart), at a size that
 * is not square (so that the field-of-view axis shows), its radius and
 * reference. */
#define CHECK_W 120
#define CHECK_H 80
#define CHECK_MARGIN 0.05
/* The floors an image of the view clears, whatever its renderer's own
 * error: its best reading's gradient fit and its value agreement
 * (measured: reports/README.md, "Conventions"). */
#define CHECK_FLOOR_FIT 0.1
#define CHECK_FLOOR_VALUES 0.2

static const char *const VERDICT_KEYS[MISTAKE_COUNT] = {"as_is", "flipped", "mirrored", "left",
                                                         "right", "up", "down", "other_fov"};

/* The verdict on the scores: -1 when the image is the view as drawn, else
 * the mistake that explains it better (by the margin), or MISTAKE_COUNT
 * when it is no reading of the view at all (under the floors, constant). */
static int judge(const double score[MISTAKE_COUNT], double agreement)
{
    int best = AS_IS;
    for (int m = 1; m < MISTAKE_COUNT; m++)
        if (score[m] > score[best] + (best == AS_IS ? CHECK_MARGIN : 0))
            best = m;
    if (!(score[best] >= CHECK_FLOOR_FIT))
        return MISTAKE_COUNT; /* nothing fits: a view of something else, or NaN */
    if (best != AS_IS)
        return best;
    return agreement >= CHECK_FLOOR_VALUES ? -1 : MISTAKE_COUNT;
}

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
        same = !isnan(score[m] = jsonout_num(fit, VERDICT_KEYS[m]));
    double agreement = o ? jsonout_num(o, "value_agreement") : NAN;
    same = same && judge(score, agreement) < 0;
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
        const float *ao = image_channel(img, "ao");
        score_mistakes(ao, ref, ref_fov, radius, score);
        double agreement = value_agreement(ao, ref, radius);
        /* A mistake fits when it explains the image's structure better
         * than the image as drawn, beyond the margin an honest renderer's
         * noise and bias leave; and whatever fits best must clear the
         * floors, or the image is not of this view at all (measured:
         * reports/README.md, "Conventions"). */
        int best = judge(score, agreement);
        if (best == MISTAKE_COUNT) {
            ao_error_set(err, AO_ERR_INPUT, "renderers.%s: its image of the bundled room is not "
                         "the view it was given: %s (gradient fit %.3f, floor %.2f; value "
                         "agreement %.3f, floor %.2f); a field of view in other units or "
                         "scaled (radians read as degrees?), a camera looking elsewhere or "
                         "another scene? (reports/README.md, \"Conventions\")", r->name,
                         isnan(agreement) ? "constant over the surface"
                                          : "it fits no reading of the reference",
                         score[AS_IS], CHECK_FLOOR_FIT, agreement, CHECK_FLOOR_VALUES);
            rc = -1;
        } else if (best >= 0) {
            ao_error_set(err, AO_ERR_INPUT, "renderers.%s: its image of the bundled room is %s: "
                         "its structure fits the reference read that way (%.3f) better than as "
                         "drawn (%.3f); fix the renderer's camera (reports/README.md, "
                         "\"Conventions\")", r->name, MISTAKE_TEXT[best], score[best], score[AS_IS]);
            rc = -1;
        } else {
            cJSON *o = cJSON_CreateObject();
            cJSON_AddStringToObject(o, "renderer", r->name);
            cJSON_AddStringToObject(o, "source_hash", r->source_hash);
            cJSON *ms = cJSON_AddObjectToObject(o, "gradient_fit");
            for (int m = 0; m < MISTAKE_COUNT; m++)
                cJSON_AddNumberToObject(ms, VERDICT_KEYS[m], score[m]);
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
