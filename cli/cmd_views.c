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
#include "view_finder.h"

static const char help[] =
    "usage: ssaoval views SCENE [-n N] [--radius R] [--size WxH] [--yfov DEG] [--seed S]\n"
    "                     [--json] [--sheet OUT.png] [--path OUT.json]\n"
    "Proposes N views (4) worth measuring AO in: eyes in free space inside the scene at a\n"
    "person's height (or around it, when it has no inside), looking where the ray-traced AO\n"
    "has structure, spread apart. Each is printed with its valid-pixel fraction and why it\n"
    "was chosen; --json prints the \"views\" array of a sweep file, ready to paste; --sheet\n"
    "writes one small reference image per view, side by side. The same seed gives the same\n"
    "views. The rule: scenes/README.md, \"Views\".\n"
    "  --radius R   the AO radius the views are judged with (the scene's, else 1% of its size)\n"
    "  --size WxH   the size the valid fraction is measured at (224x126)\n"
    "  --yfov DEG   the views' vertical field of view (60)\n"
    "  --path OUT.json  a camera path walking through the views (render --path, reference --path):\n"
    "               from the first, each time to the nearest one in sight, a second between views\n"
    "               at 24 fps, linear\n";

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

/* A view's pose as a sweep view and a path's keyframe write it. */
static void add_pose(cJSON *o, const found_view *v)
{
    cJSON_AddItemToObject(o, "look_from", cJSON_CreateDoubleArray(v->from, 3));
    cJSON_AddItemToObject(o, "look_at", cJSON_CreateDoubleArray(v->at, 3));
    cJSON_AddNumberToObject(o, "yfov", v->yfov_deg);
}

/* The views as a camera path (scenes/README.md, "Camera paths"): the walk
 * view_walk finds, a second between views at 24 fps. */
static int write_walk(const scene *s, const view_finder_result *vr, const char *out, int quiet)
{
    ao_error err = {0};
    int order[64];
    int n = view_walk(s, vr, order, &err);
    if (n < 0)
        return cli_fail(&err);
    cJSON *o = cJSON_CreateObject(), *keys = cJSON_AddArrayToObject(o, "keyframes");
    for (int k = 0; k < n; k++) {
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "t", k);
        add_pose(e, &vr->views[order[k]]);
        cJSON_AddItemToArray(keys, e);
    }
    cJSON_AddNumberToObject(o, "frames", 24 * (n - 1) + 1);
    cJSON_AddNumberToObject(o, "fps", 24);
    cJSON_AddStringToObject(o, "interpolation", "linear");
    int rc = jsonout_write(o, out, &err) == 0 ? CLI_OK : cli_fail(&err);
    cJSON_Delete(o);
    if (rc == CLI_OK && !quiet) {
        printf("path     %s: a walk through %d of the %d views, a second apart (%d frames at 24 fps)", out, n,
               vr->count, 24 * (n - 1) + 1);
        if (n < vr->count)
            printf("; the others are out of its sight (a surface between: a walk through doorways needs waypoints of your own)");
        printf("\n");
    }
    return rc;
}

int cmd_views(int argc, char **argv)
{
    enum { OPT_N = CLI_OPT_FIRST_FREE, OPT_RADIUS, OPT_SEED, OPT_JSON, OPT_SHEET, OPT_PATH, OPT_HELP };
    static const struct option opts[] = {{"n", required_argument, 0, OPT_N},
                                         {"radius", required_argument, 0, OPT_RADIUS},
                                         {"seed", required_argument, 0, OPT_SEED},
                                         {"json", no_argument, 0, OPT_JSON},
                                         {"sheet", required_argument, 0, OPT_SHEET},
                                         {"path", required_argument, 0, OPT_PATH},
                                         {"help", no_argument, 0, OPT_HELP},
                                         CLI_CAMERA_OPTIONS,
                                         {0, 0, 0, 0}};
    scene_camera_desc cd = {0};
    view_finder_desc vd = {.seed = 1};
    int json = 0, opt;
    const char *sheet = NULL, *walk = NULL;
    ao_error err = {0};
    optind = 1;
    /* -n N as well as --n N */
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "-n") == 0)
            argv[i] = "--n";
    while ((opt = cli_getopt(argc, argv, opts, &cd, &err)) != -1) {
        double x;
        switch (opt) {
        case OPT_N:
            if (cli_parse_int("-n", optarg, 1, 64, &vd.n, &err) != 0)
                return cli_fail(&err);
            break;
        case OPT_RADIUS:
            if (cli_parse_double("--radius", optarg, &x, &err) != 0)
                return cli_fail(&err);
            if (!(x > 0 && x <= SCENE_MAX_RADIUS))
                return cli_usage_error("views", "--radius: %s is not in (0, %g]", optarg, SCENE_MAX_RADIUS);
            vd.radius = x;
            break;
        case OPT_SEED:
            if (cli_parse_seed("--seed", optarg, &vd.seed, &err) != 0)
                return cli_fail(&err);
            break;
        case OPT_JSON: json = 1; break;
        case OPT_SHEET: sheet = optarg; break;
        case OPT_PATH: walk = optarg; break;
        case OPT_HELP: fputs(help, stdout); return CLI_OK;
        case CLI_OPT_BAD: return cli_fail(&err);
        default:
            if (opt >= CLI_OPT_CAMERA && opt < CLI_OPT_FIRST_FREE && opt != CLI_OPT_SIZE && opt != CLI_OPT_YFOV)
                return cli_usage_error("views", "only --size and --yfov of the camera flags apply");
            if (opt < CLI_OPT_CAMERA || opt >= CLI_OPT_FIRST_FREE)
                return cli_unknown_flag("views");
        }
    }
    if (optind != argc - 1)
        return cli_usage_error("views", "expected one SCENE");
    if ((sheet && cli_check_outputs(NULL, sheet, NULL, &err) != 0) ||
        (walk && (fs_check_ending(walk, ".json", "a path", &err) != 0 || fs_check_writable(walk, &err) != 0)))
        return cli_fail(&err);
    const char *path = argv[optind];
    vd.width = cd.width, vd.height = cd.height, vd.yfov_deg = cd.yfov_deg, vd.sheet = sheet != NULL;
    int n = vd.n > 0 ? vd.n : 4;
    scene *s = scene_load(path, &(scene_load_desc){0}, &err);
    view_finder_result vr;
    if (!s || view_find(s, &vd, &vr, &err) != 0) {
        if (s)
            ao_error_prefix(&err, "%s: ", path);
        scene_destroy(s);
        return cli_fail(&err);
    }
    int rc = CLI_OK;
    /* Fewer than asked: why, in numbers, and what to change. */
    if (vr.count < n)
        fprintf(stderr, "ssaoval: views: %s: %d of the %d views asked for: of %d candidates (%s) %d see "
                        "surface on %.0f%% of their pixels with AO structure, and the others of those stand "
                        "where a chosen one does; ask for -n %d, or try a wider --yfov or another --seed\n",
                path, vr.count, n, vr.tried,
                vr.inside_eyes ? "8 directions from each eye found inside" : "around the scene: no inside found",
                vr.passing, 100 * VIEWS_MIN_VALID, vr.count);
    cJSON *views = cJSON_CreateArray();
    image *sheet_imgs[64];
    for (int k = 0; k < vr.count; k++) {
        const found_view *v = &vr.views[k];
        sheet_imgs[k] = v->sheet;
        char name[32];
        snprintf(name, sizeof name, "view%d", k + 1);
        if (!json) {
            printf("%s  --look-from %.4g,%.4g,%.4g --look-at %.4g,%.4g,%.4g --yfov %g\n", name, v->from[0],
                   v->from[1], v->from[2], v->at[0], v->at[1], v->at[2], v->yfov_deg);
            if (v->inside)
                printf("        valid %.0f%% at %dx%d; inside, %.3g above the floor, %.3g from the nearest "
                       "surface; %.0f%% of the pixels in crease or contact shadow\n",
                       100 * v->valid, vr.width, vr.height, v->floor_gap, v->clearance, 100 * v->structure);
            else
                printf("        valid %.0f%% at %dx%d; around the object (no inside to stand in); %.0f%% of the "
                       "pixels in crease or contact shadow\n", 100 * v->valid, vr.width, vr.height,
                       100 * v->structure);
        }
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", name);
        add_pose(o, v);
        cJSON_AddItemToArray(views, o);
    }
    if (json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddItemToObject(root, "views", views);
        views = NULL;
        char *text = cJSON_Print(root);
        puts(text ? text : "{}");
        free(text);
        cJSON_Delete(root);
    }
    if (sheet) {
        if (write_sheet(sheet_imgs, vr.count, 160, 90, sheet, &err) != 0)
            rc = cli_fail(&err);
        else if (!json)
            printf("sheet    %s: the %d views' reference AO, left to right, top to bottom\n", sheet,
                   vr.count);
    }
    if (walk && rc == CLI_OK)
        rc = write_walk(s, &vr, walk, json);
    cJSON_Delete(views);
    view_finder_result_free(&vr);
    scene_destroy(s);
    return rc;
}
