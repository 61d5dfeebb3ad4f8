/* ssaoval views: proposes views of a scene that are worth measuring AO in
 * (scenes/README.md, "Views"), for a scene that has no cameras of its own. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "rng.h"
#include "rtao.h"

static const char help[] =
    "usage: ssaoval views SCENE [-n N] [--radius R] [--size WxH] [--yfov DEG] [--seed S]\n"
    "                     [--json] [--sheet OUT.png]\n"
    "Proposes N views (4) worth measuring AO in: eyes in free space inside the scene at a\n"
    "person's height (or around it, when it has no inside), looking where the ray-traced AO\n"
    "has structure, spread apart. Each is printed with its valid-pixel fraction and why it\n"
    "was chosen; --json prints the \"views\" array of a sweep file, ready to paste; --sheet\n"
    "writes one small reference image per view, side by side. The same seed gives the same\n"
    "views. The rule: scenes/README.md, \"Views\".\n"
    "  --radius R   the AO radius the views are judged with (the scene's, else 1% of its size)\n"
    "  --size WxH   the size the valid fraction is measured at (224x126)\n"
    "  --yfov DEG   the views' vertical field of view (60)\n";

/* What a proposed view must see: surface on at least this fraction of its
 * pixels (as a sweep demands at least 1%, and 64 pixels). */
#define VIEWS_MIN_VALID 0.5
/* An eye inside stands in a space whose probe rays meet surfaces this far
 * away on average, at least (a fraction of the scene's diagonal). */
#define INSIDE_MIN_EXTENT 0.1
enum { PROBE_W = 64, PROBE_H = 36, MAX_EYES = 48, YAWS = 8 };

typedef struct view {
    double eye[3], dir[3];   /* scene-relative */
    double valid, structure; /* fractions of the probe's pixels */
    double score;
    double floor_gap, clearance;
    int inside;
} view;

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* A view's camera, made as a sweep will make it from the printed flags
 * (world coordinates, near and far from the bounds), so that what is judged
 * here is what the sweep renders. */
static int make_cam(const scene *s, const view *v, double yfov_deg, int w, int h, camera *cam, ao_error *err)
{
    scene_camera_desc cd = {.has_look = 1, .yfov_deg = yfov_deg, .width = w, .height = h};
    for (int a = 0; a < 3; a++)
        cd.look_from[a] = v->eye[a] + s->origin[a], cd.look_at[a] = cd.look_from[a] + v->dir[a];
    int used_auto = 0;
    return scene_make_camera(s, &cd, cam, &used_auto, err);
}

/* The reference AO of a view at w x h: its valid (surface) fraction and the
 * fraction of pixels whose AO is neither open nor black (0.02 < 1 - AO <
 * 0.9: creases, contact shadows, corners). The image when keep. */
static image *judge(rtao_scene *rs, const scene *s, const view *v, double yfov, int w, int h, double radius,
                    uint32_t seed, int spp, double *valid, double *structure, ao_error *err)
{
    camera cam;
    ao_error cerr = {0};
    if (make_cam(s, v, yfov, w, h, &cam, &cerr) != 0) { /* no camera: judged as seeing nothing */
        *valid = *structure = 0;
        return NULL;
    }
    rtao_desc d = {.radii = {radius}, .radius_count = 1, .spp = spp, .seed = seed};
    image *img = rtao_render(rs, &cam, &d, NULL, err);
    if (!img)
        return NULL;
    const float *ao = image_channel(img, "ao"), *mask = image_channel(img, "mask");
    long surf = 0, st = 0;
    for (int i = 0; i < w * h; i++)
        if (mask && mask[i] > 0.5f) {
            surf++;
            st += 1 - ao[i] > 0.02f && 1 - ao[i] < 0.9f;
        }
    *valid = (double)surf / (w * h);
    *structure = (double)st / (w * h);
    return img;
}

/* Candidate eyes inside the scene: points in free space (clearance from
 * every surface) that most directions see a surface from (enclosed), lifted
 * to a person's eye height above the floor below them. */
static int inside_eyes(const rtao_scene *rs, const scene *s, uint32_t seed, double clearance, double diag,
                       view *out, int cap)
{
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++)
        lo[a] = s->bounds_min[a] - s->origin[a], hi[a] = s->bounds_max[a] - s->origin[a];
    rng_pcg32 r = rng_pcg32_seed(seed, 11);
    int n = 0;
    int tries = 0;
    double extent = 0;
    for (; tries < 2000 && n < cap; tries++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = lo[a] + (hi[a] - lo[a]) * (rng_pcg32_next(&r) + 0.5) / 4294967296.0;
        int hits, backs;
        double nearest;
        rtao_probe(rs, p, &hits, &backs, &nearest, &extent);
        if (hits < 12 || backs * 2 > hits || nearest < clearance)
            continue; /* outside, inside a solid, or too close to a wall */
        const double down[3] = {0, -1, 0}, upv[3] = {0, 1, 0};
        double f = rtao_cast(rs, p, down, NULL), c = rtao_cast(rs, p, upv, NULL);
        if (!isfinite(f) || !isfinite(c))
            continue;
        /* A person's eyes: 1.6 above the floor in a room of a person's
         * size (2 to 20 tall: glTF is in metres), else halfway up (a model
         * in other units). */
        double gap = f + c, lift = gap >= 2.0 && gap <= 20.0 ? fmin(1.6, gap - clearance) : 0.5 * gap;
        view v = {.eye = {p[0], p[1] - f + lift, p[2]}, .inside = 1, .floor_gap = lift};
        rtao_probe(rs, v.eye, &hits, &backs, &nearest, &extent);
        /* A place to stand: an enclosure a good part of the scene across (a
         * room of a level or a house), not a pocket of a machine (a
         * cylinder's bore, seen from outside instead). */
        if (hits < 12 || backs * 2 > hits || nearest < 0.5 * clearance || extent < INSIDE_MIN_EXTENT * diag)
            continue;
        v.clearance = nearest;
        out[n++] = v;
    }
    return n;
}

/* Candidate eyes around an object (no inside): on spheres about the bounds'
 * centre, from one that frames them to closer ones (a small object seen
 * whole leaves most pixels background), 8 azimuths at two elevations,
 * looking at the centre, each clear of every surface. */
static int around_eyes(const rtao_scene *rs, const scene *s, double yfov_deg, double clearance, view *out, int cap)
{
    double c[3], r = 0;
    for (int a = 0; a < 3; a++) {
        c[a] = 0.5 * (s->bounds_min[a] + s->bounds_max[a]) - s->origin[a];
        r += pow(0.5 * (s->bounds_max[a] - s->bounds_min[a]), 2);
    }
    r = sqrt(r);
    static const double scale[3] = {1.0, 0.7, 0.5};
    int n = 0;
    for (int z = 0; z < 3; z++)
        for (int e = 0; e < 2; e++)
            for (int k = 0; k < 8 && n < cap; k++) {
                double dist = r / sin(0.5 * yfov_deg * M_PI / 180.0) * 0.8 * scale[z];
                double el = (e ? 40.0 : 15.0) * M_PI / 180, az = (k + 0.5 * e) * M_PI / 4;
                view v = {0};
                double d[3] = {cos(el) * cos(az), sin(el), cos(el) * sin(az)};
                for (int a = 0; a < 3; a++)
                    v.eye[a] = c[a] + dist * d[a], v.dir[a] = -d[a];
                int hits, backs;
                double nearest;
                rtao_probe(rs, v.eye, &hits, &backs, &nearest, NULL);
                if (nearest < clearance)
                    continue;
                v.clearance = isfinite(nearest) ? nearest : dist;
                out[n++] = v;
            }
    return n;
}

/* Greedy: the best score first, then the best of those far enough from
 * every chosen one (in position, or in direction from the same place);
 * the bar lowers until n are found or none is left. */
static int choose(view *c, int nc, int n, double diag, int *pick)
{
    int np = 0;
    unsigned char *used = calloc((size_t)(nc > 0 ? nc : 1), 1);
    for (double apart = 0.25 * diag; np < n && used; apart *= 0.5) {
        for (;;) {
            int best = -1;
            for (int i = 0; i < nc; i++) {
                if (used[i] || c[i].valid < VIEWS_MIN_VALID || c[i].score <= 0)
                    continue;
                int far = 1;
                for (int k = 0; k < np && far; k++) {
                    const view *q = &c[pick[k]];
                    double dx = c[i].eye[0] - q->eye[0], dy = c[i].eye[1] - q->eye[1], dz = c[i].eye[2] - q->eye[2];
                    double dist = sqrt(dx * dx + dy * dy + dz * dz);
                    far = dist >= apart || (dist >= 0.1 * apart && dot3(c[i].dir, q->dir) < 0.5);
                }
                if (far && (best < 0 || c[i].score > c[best].score))
                    best = i;
            }
            if (best < 0 || np == n)
                break;
            used[best] = 1;
            pick[np++] = best;
        }
        if (apart < 1e-6 * diag)
            break;
    }
    free(used);
    return np;
}

/* One contact sheet: the views' reference AO side by side, grey. */
static int write_sheet(image **imgs, int n, int w, int h, const char *path, ao_error *err)
{
    int cols = n < 4 ? n : 4, rows = (n + cols - 1) / cols, gap = 4;
    int W = cols * w + (cols + 1) * gap, H = rows * h + (rows + 1) * gap;
    unsigned char *rgb = malloc((size_t)W * H * 3);
    if (!rgb) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    memset(rgb, 40, (size_t)W * H * 3);
    for (int k = 0; k < n; k++) {
        const float *ao = image_channel(imgs[k], "ao"), *mask = image_channel(imgs[k], "mask");
        int ox = gap + (k % cols) * (w + gap), oy = gap + (k / cols) * (h + gap);
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                int i = y * w + x;
                unsigned char v = mask[i] > 0.5f ? (unsigned char)(255 * fmin(1, fmax(0, ao[i])) + 0.5) : 70;
                unsigned char *o = &rgb[((size_t)(oy + y) * W + ox + x) * 3];
                o[0] = o[1] = v, o[2] = mask[i] > 0.5f ? v : 110;
            }
    }
    int rc = image_write_png_rgb8(rgb, W, H, path, err);
    free(rgb);
    return rc;
}

int cmd_views(int argc, char **argv)
{
    enum { OPT_N = CLI_OPT_FIRST_FREE, OPT_RADIUS, OPT_SEED, OPT_JSON, OPT_SHEET, OPT_HELP };
    static const struct option opts[] = {{"n", required_argument, 0, OPT_N},
                                         {"radius", required_argument, 0, OPT_RADIUS},
                                         {"seed", required_argument, 0, OPT_SEED},
                                         {"json", no_argument, 0, OPT_JSON},
                                         {"sheet", required_argument, 0, OPT_SHEET},
                                         {"help", no_argument, 0, OPT_HELP},
                                         CLI_CAMERA_OPTIONS,
                                         {0, 0, 0, 0}};
    scene_camera_desc cd = {0};
    int n = 4, json = 0, opt;
    double radius = 0;
    uint32_t seed = 1;
    const char *sheet = NULL;
    ao_error err = {0};
    optind = 1;
    /* -n N as well as --n N */
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "-n") == 0)
            argv[i] = "--n";
    while ((opt = cli_getopt(argc, argv, opts, &cd, &err)) != -1) {
        int v;
        double x;
        switch (opt) {
        case OPT_N:
            if (cli_parse_int("-n", optarg, 1, 64, &v, &err) != 0)
                return cli_fail(&err);
            n = v;
            break;
        case OPT_RADIUS:
            if (cli_parse_double("--radius", optarg, &x, &err) != 0)
                return cli_fail(&err);
            if (!(x > 0 && x <= SCENE_MAX_RADIUS))
                return cli_usage_error("views", "--radius: %s is not in (0, %g]", optarg, SCENE_MAX_RADIUS);
            radius = x;
            break;
        case OPT_SEED:
            if (cli_parse_seed("--seed", optarg, &seed, &err) != 0)
                return cli_fail(&err);
            break;
        case OPT_JSON: json = 1; break;
        case OPT_SHEET: sheet = optarg; break;
        case OPT_HELP: fputs(help, stdout); return CLI_OK;
        case CLI_OPT_BAD: return cli_fail(&err);
        default:
            if (opt >= CLI_OPT_CAMERA && opt < CLI_OPT_FIRST_FREE && opt != CLI_OPT_SIZE && opt != CLI_OPT_YFOV)
                return cli_usage_error("views", "only --size and --yfov of the camera flags apply");
            if (opt < CLI_OPT_CAMERA || opt >= CLI_OPT_FIRST_FREE)
                return cli_usage_error("views", "unknown flag");
        }
    }
    if (optind != argc - 1)
        return cli_usage_error("views", "expected one SCENE");
    if (sheet && cli_check_outputs(NULL, sheet, NULL, &err) != 0)
        return cli_fail(&err);
    const char *path = argv[optind];
    int w = cd.width > 0 ? cd.width : 224, h = cd.height > 0 ? cd.height : 126;
    double yfov = cd.yfov_deg > 0 ? cd.yfov_deg : 60;
    scene *s = scene_load(path, &(scene_load_desc){0}, &err);
    rtao_scene *rs = s ? rtao_scene_create(s, 0, &err) : NULL;
    if (!rs) {
        scene_destroy(s);
        return cli_fail(&err);
    }
    double diag = 0;
    for (int a = 0; a < 3; a++)
        diag += pow(s->bounds_max[a] - s->bounds_min[a], 2);
    diag = sqrt(diag);
    if (radius <= 0)
        radius = s->defaults.has_ao_radius ? s->defaults.ao_radius : 0.01 * diag;
    double clearance = fmax(2 * radius, 0.02 * diag);
    view *cand = calloc((size_t)MAX_EYES * YAWS, sizeof *cand), *eyes = calloc(MAX_EYES, sizeof *eyes);
    int ne = cand && eyes ? inside_eyes(rs, s, seed, clearance, diag, eyes, MAX_EYES) : 0, nc = 0;
    int inside = ne >= 1;
    if (!inside)
        ne = eyes ? around_eyes(rs, s, yfov, clearance, eyes, MAX_EYES) : 0;
    /* Each inside eye looks 8 ways, 15 degrees down; an outside one at the
     * centre. Judged on a small probe. */
    for (int e = 0; e < ne; e++)
        for (int k = 0; k < (inside ? YAWS : 1); k++) {
            view v = eyes[e];
            if (inside) {
                double yaw = 2 * M_PI * k / YAWS, pitch = -15 * M_PI / 180;
                v.dir[0] = cos(pitch) * cos(yaw), v.dir[1] = sin(pitch), v.dir[2] = cos(pitch) * sin(yaw);
            }
            image *img = judge(rs, s, &v, yfov, PROBE_W, PROBE_H, radius, seed, 16, &v.valid, &v.structure, &err);
            if (!img && err.code)
                break;
            image_destroy(img);
            v.score = v.valid >= VIEWS_MIN_VALID ? v.structure : 0;
            cand[nc++] = v;
        }
    int rc = err.code ? cli_fail(&err) : CLI_OK;
    int *pick = calloc((size_t)n, sizeof *pick), np = rc == CLI_OK && pick ? choose(cand, nc, n, diag, pick) : 0;
    if (rc == CLI_OK && np == 0) {
        ao_error_set(&err, AO_ERR_INPUT, "%s: no view sees surface on %.0f%% of its pixels with AO structure "
                     "(tried %d)", path, 100 * VIEWS_MIN_VALID, nc);
        rc = cli_fail(&err);
    }
    if (rc == CLI_OK && np < n)
        fprintf(stderr, "ssaoval: views: %s: %d of the %d views asked for pass (the others see surface on "
                        "under %.0f%% of their pixels, or stand too close to one chosen)\n", path, np, n,
                100 * VIEWS_MIN_VALID);
    image **sheet_imgs = calloc((size_t)n, sizeof *sheet_imgs);
    cJSON *views = cJSON_CreateArray();
    for (int k = 0; rc == CLI_OK && k < np; k++) {
        view *v = &cand[pick[k]];
        /* The valid fraction at the size asked for, as a sweep measures it. */
        double valid, structure;
        image *img = judge(rs, s, v, yfov, w, h, radius, seed, 32, &valid, &structure, &err);
        if (!img) {
            rc = cli_fail(&err);
            break;
        }
        if (sheet)
            sheet_imgs[k] = judge(rs, s, v, yfov, 160, 90, radius, seed, 32, &(double){0}, &(double){0}, &err);
        image_destroy(img);
        double from[3], at[3];
        for (int a = 0; a < 3; a++)
            from[a] = v->eye[a] + s->origin[a], at[a] = from[a] + v->dir[a] * v->clearance;
        char name[32];
        snprintf(name, sizeof name, "view%d", k + 1);
        if (!json) {
            printf("%s  --look-from %.4g,%.4g,%.4g --look-at %.4g,%.4g,%.4g --yfov %g\n", name, from[0], from[1],
                   from[2], at[0], at[1], at[2], yfov);
            if (v->inside)
                printf("        valid %.0f%% at %dx%d; inside, %.3g above the floor, %.3g from the nearest "
                       "surface; %.0f%% of the pixels in crease or contact shadow\n",
                       100 * valid, w, h, v->floor_gap, v->clearance, 100 * structure);
            else
                printf("        valid %.0f%% at %dx%d; around the object (no inside to stand in); %.0f%% of the "
                       "pixels in crease or contact shadow\n", 100 * valid, w, h, 100 * structure);
        }
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", name);
        cJSON_AddItemToObject(o, "look_from", cJSON_CreateDoubleArray(from, 3));
        cJSON_AddItemToObject(o, "look_at", cJSON_CreateDoubleArray(at, 3));
        cJSON_AddNumberToObject(o, "yfov", yfov);
        cJSON_AddItemToArray(views, o);
    }
    if (rc == CLI_OK && json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddItemToObject(root, "views", views);
        views = NULL;
        char *text = cJSON_Print(root);
        puts(text ? text : "{}");
        free(text);
        cJSON_Delete(root);
    }
    if (rc == CLI_OK && sheet) {
        int ok = 1;
        for (int k = 0; k < np; k++)
            ok &= sheet_imgs[k] != NULL;
        if (!ok || write_sheet(sheet_imgs, np, 160, 90, sheet, &err) != 0)
            rc = cli_fail(&err);
        else if (!json)
            printf("sheet    %s: the %d views' reference AO, left to right, top to bottom\n", sheet, np);
    }
    for (int k = 0; sheet_imgs && k < n; k++)
        image_destroy(sheet_imgs[k]);
    free(sheet_imgs);
    cJSON_Delete(views);
    free(pick), free(cand), free(eyes);
    rtao_scene_destroy(rs);
    scene_destroy(s);
    return rc;
}
