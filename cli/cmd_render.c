/* ssaoval render: the SSAO renderer under test. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "jsonout.h"
#include "ssao.h"
#include "version.h"

static const char help_head[] =
    "usage: ssaoval render SCENE [camera flags] [--pipe FILE.pipe] [--method NAME] [its settings]\n"
    "                      [--radius R] [--noise N|off] [--blur N|off] [--seed S] [--repeat K]\n"
    "                      -o OUT.exr [--png OUT.png]\n"
    "       ssaoval render SCENE --path PATH.json [--size WxH] [settings] [--noise-per-frame] -o DIR\n"
    "The SSAO of ssao/README.md in OpenGL on OSMesa (llvmpipe). Writes OUT.exr (ao, ao_raw,\n"
    "depth, mask, ...) and OUT.json (settings, per-pass median times, texture fetches).\n"
    "  --method NAME (ssao: the design's), and each method's settings (default):\n";
static const char help_tail[] =
    "  --radius R (the scene's ao_radius; required without one)\n"
    "  SSAO remedies for false occlusion: --bias-depth K (bias + K * view depth; 0)\n"
    "                      --normal-offset F (kernel origin + F * radius along the normal; 0)\n"
    "  --noise N|off (4: 4x4 rotation texture)  --blur N|off (4: 4x4 box)\n"
    "  --seed S (0..4294967295; 1)\n"
    "  --depth-format f32|u24 (f32)  --reversed-z  --normals derivatives|nearest\n"
    "  --diffuse-k K (0.5)  --threads T (llvmpipe)  --with-normals (N.x, N.y, N.z)\n"
    "  --phong (composite with and without AO)  --phong-png OUT.png (the two side by side)\n"
    "  --verbose (passes and resources built)  --reproducible (no timings: identical bytes)\n"
    "  --clamp-ao (AO outside [0, 1] or NaN, from a user shader say, clamped and counted in\n"
    "                      ssaoval.ao_clamped; without it such AO is an error)\n"
    "  --gl osmesa|egl (osmesa: llvmpipe on the CPU; egl: a headless EGL device, a GPU)\n"
    "  --gpu N|surfaceless (0: the first EGL device; ssaoval gl-info lists them)\n"
    "  --timer auto|cpu|finish|query (auto: GPU timer queries on hardware; on llvmpipe, whose\n"
    "                      timer queries do not measure its work, the process's CPU time (cpu);\n"
    "                      finish: wall time between glFinish calls)\n"
    "  --path PATH.json (a camera path: keyframes, frames, fps; scenes/README.md): every frame,\n"
    "                      DIR/frame-NNNN.exr and .json, then DIR/frames.json; ssaoval motion\n"
    "                      judges them against reference --path frames\n"
    "  --noise-per-frame (the rotation tile drawn anew each frame; the design's is fixed)\n"
    "  --frame N (the frame of a path: a shader's u_frame, the tile --noise-per-frame draws; 0)\n"
    "  --accumulate A (with --path: each frame's AO blended with the last frame's, reprojected and\n"
    "                      clamped to this frame's 3x3 range, this frame weighted A in (0, 1]; off)\n" CLI_CAMERA_HELP;

/* The help's method lines, from the method table. */
static void print_help(void)
{
    fputs(help_head, stdout);
    for (int m = 0; m < SSAO_METHOD_COUNT; m++) {
        const ssao_method_info *mi = &SSAO_METHODS[m];
        printf("    %s: %s\n", mi->name, mi->title);
        for (int k = 0; k < mi->param_count; k++) {
            const ssao_param *sp = &mi->param[k];
            char flag[48], v[40];
            ssao_param_flag(sp->key, flag, (int)sizeof flag);
            ssao_param_format(sp, sp->def, 0, v, sizeof v);
            printf("      %-16s %-7s %s (%s)\n", flag,
                   sp->type == SSAO_PARAM_RANGE ? "NAME" : sp->type == SSAO_PARAM_INT ? "N" : "X",
                   sp->help, v);
        }
    }
    fputs(help_tail, stdout);
}

enum {
    OPT_PIPE = CLI_OPT_FIRST_FREE, OPT_RADIUS, OPT_NOISE, OPT_BLUR, OPT_SEED, OPT_REPEAT, OPT_DEPTH, OPT_REVERSED, OPT_NORMALS, OPT_DIFFK,
    OPT_THREADS, OPT_WITH_NORMALS, OPT_PHONG, OPT_PHONG_PNG, OPT_PNG, OPT_VERBOSE, OPT_REPRO, OPT_CLAMP_AO,
    OPT_GL, OPT_GPU, OPT_TIMER, OPT_METHOD, OPT_BIAS_DEPTH, OPT_NORMAL_OFFSET, OPT_PATH, OPT_NOISE_PER_FRAME,
    OPT_FRAME, OPT_ACCUMULATE,
    OPT_SETTING /* then each method setting's flag (method_flags) */
};

/* The flags of every method's settings, each key once ("steps" is HBAO's
 * and GTAO's): the static options, then these, then the terminator. */
#define MAX_SETTING_FLAGS (SSAO_METHOD_COUNT * SSAO_METHOD_MAX_PARAMS)
typedef struct setting_flags {
    int count;
    const char *key[MAX_SETTING_FLAGS];
    char name[MAX_SETTING_FLAGS][48];  /* "range-check" */
    const char *arg[MAX_SETTING_FLAGS]; /* as given, or NULL */
} setting_flags;

static void method_flags(const struct option *fixed, struct option *all, setting_flags *sf)
{
    int n = 0;
    for (; fixed[n].name; n++)
        all[n] = fixed[n];
    for (int m = 0; m < SSAO_METHOD_COUNT; m++)
        for (int k = 0; k < SSAO_METHODS[m].param_count; k++) {
            const char *key = SSAO_METHODS[m].param[k].key;
            int seen = 0;
            for (int i = 0; i < sf->count; i++)
                seen |= strcmp(sf->key[i], key) == 0;
            if (seen || sf->count == MAX_SETTING_FLAGS)
                continue;
            ssao_param_flag(key, sf->name[sf->count], (int)sizeof sf->name[0]);
            sf->key[sf->count] = key;
            all[n++] = (struct option){sf->name[sf->count] + 2, required_argument, 0,
                                       OPT_SETTING + sf->count};
            sf->count++;
        }
    all[n] = (struct option){0, 0, 0, 0};
}

/* The methods that have a setting: "hbao or gtao". */
static void methods_with(const char *key, char *out, size_t size)
{
    const char *names[SSAO_METHOD_COUNT];
    int n = 0;
    for (int m = 0; m < SSAO_METHOD_COUNT; m++)
        if (ssao_method_param((ssao_method)m, key) >= 0)
            names[n++] = SSAO_METHODS[m].name;
    out[0] = '\0';
    for (int i = 0; i < n; i++) {
        size_t l = strlen(out);
        snprintf(out + l, size - l, "%s%s", i == 0 ? "" : i == n - 1 ? " or " : ", ", names[i]);
    }
}

/* The given settings onto the desc's method: each must be one of its own
 * and in its range. */
static int apply_settings(const setting_flags *sf, int method_given, ssao_desc *d, ao_error *err)
{
    const ssao_method_info *mi = ssao_method_get(d->method);
    for (int i = 0; i < sf->count; i++) {
        if (!sf->arg[i])
            continue;
        int k = ssao_method_param(d->method, sf->key[i]);
        char why[160];
        if (k < 0) {
            if (method_given) {
                char own[160] = "";
                for (int j = 0; j < mi->param_count; j++) {
                    char f[48];
                    ssao_param_flag(mi->param[j].key, f, (int)sizeof f);
                    snprintf(own + strlen(own), sizeof own - strlen(own), "%s%s", j ? ", " : "", f);
                }
                ao_error_set(err, AO_ERR_INPUT, "%s: not a setting of --method %s (it has %s)",
                             sf->name[i], mi->name, own);
            } else {
                methods_with(sf->key[i], why, sizeof why);
                ao_error_set(err, AO_ERR_INPUT, "%s: only for --method %s", sf->name[i], why);
            }
            return -1;
        }
        double v;
        if (ssao_param_parse(&mi->param[k], sf->arg[i], &v, why, sizeof why) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %s", sf->name[i], why);
            return -1;
        }
        ssao_desc_set(d, sf->key[i], v);
    }
    return 0;
}

static int parse_size_or_off(const char *flag, const char *arg, int *out, ao_error *err)
{
    if (strcmp(arg, "off") == 0) {
        *out = -1;
        return 0;
    }
    return cli_parse_int(flag, arg, 1, 64, out, err);
}

/* OUT.exr -> OUT.json */
static void sidecar_path(const char *exr, char *out, size_t size)
{
    const char *dot = strrchr(exr, '.'), *slash = strrchr(exr, '/');
    int stem = (dot && (!slash || dot > slash)) ? (int)(dot - exr) : (int)strlen(exr);
    snprintf(out, size, "%.*s.json", stem, exr);
}

static int write_sidecar(const image *img, const char *path, ao_error *err)
{
    cJSON *o = cJSON_CreateObject();
    for (int i = 0; i < img->meta_count; i++)
        cJSON_AddStringToObject(o, img->meta[i].key, img->meta[i].value);
    int rc = jsonout_write(o, path, err);
    cJSON_Delete(o);
    return rc;
}

/* The image's record, then its outputs: the PNGs, the EXR and its JSON,
 * all or none (fs_stage). Returns the exit status. */
static int write_outputs(image *img, const char *path, const char *out, const char *png,
                         const char *phong_png, int repro, int verbose)
{
    ao_error err = {0};
    int rc = CLI_OK;
    image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
    image_set_meta(img, META_SCENE, path);
    cli_record_reproduce(img, "render", path); /* an accumulated frame: "none alone" */
    if (repro)
        for (int i = img->meta_count - 1; i >= 0; i--)
            if (strncmp(img->meta[i].key, "ssaoval.timing.", 15) == 0)
                image_set_meta(img, img->meta[i].key, "omitted (--reproducible)");
    if (verbose)
        fprintf(stderr, "ssaoval: render: passes %s; resources %s; frame %s s\n",
                image_get_meta(img, META_PASSES), image_get_meta(img, META_RESOURCES),
                image_get_meta(img, META_TIMING_FRAME_SECONDS));
    const char *ao[1] = {"ao"};
    fs_stage_begin(); /* the PNGs, the EXR and its JSON: all or none */
    if (png && image_write_png(img, ao, 1, png, &err) != 0)
        rc = cli_fail(&err);
    if (rc == CLI_OK && phong_png) {
        /* SSAO off (left) and on (right), as the design's comparison. */
        int w = img->width, h = img->height;
        unsigned char *rgb = malloc((size_t)w * 2 * h * 3);
        static const char *names[2][3] = {{"phong_noao.R", "phong_noao.G", "phong_noao.B"},
                                          {"phong.R", "phong.G", "phong.B"}};
        for (int y = 0; rgb && y < h; y++)
            for (int x = 0; x < 2 * w; x++)
                for (int c = 0; c < 3; c++) {
                    float v = image_channel(img, names[x / w][c])[(size_t)y * w + x % w];
                    v = v < 0 ? 0 : v > 1 ? 1 : v;
                    rgb[((size_t)y * 2 * w + x) * 3 + c] = (unsigned char)(v * 255.0f + 0.5f);
                }
        if (!rgb || image_write_png_rgb8(rgb, 2 * w, h, phong_png, &err) != 0)
            rc = cli_fail(&err);
        free(rgb);
    }
    char side[4096];
    sidecar_path(out, side, sizeof side);
    if (rc == CLI_OK && image_write_exr(img, out, &err) != 0)
        rc = cli_fail(&err);
    if (rc == CLI_OK && write_sidecar(img, side, &err) != 0)
        rc = cli_fail(&err);
    if (fs_stage_end(rc == CLI_OK, &err) != 0)
        rc = cli_fail(&err);
    return rc;
}

/* Frames of a camera path: one renderer, its camera moved each frame (and
 * with noise_per_frame its tile drawn anew). */
typedef struct path_ctx {
    const scene *s;
    const char *scene_path;
    ssao_desc d;
    ssao_renderer *r;
    int repro, verbose;
} path_ctx;

static int draw_frame(void *vctx, int k, const camera *cam, const char *out, ao_error *err)
{
    path_ctx *c = vctx;
    c->d.frame = (uint32_t)k; /* u_frame; with noise_per_frame, the tile's too */
    if (!c->r) {
        if (!(c->r = ssao_renderer_create(c->s, cam, &c->d, err)))
            return -1;
    } else if (ssao_renderer_set_camera(c->r, cam, err) != 0 || ssao_renderer_retune(c->r, &c->d, err) != 0) {
        return -1;
    }
    image *img = ssao_renderer_render(c->r, err);
    if (!img)
        return -1;
    int rc = write_outputs(img, c->scene_path, out, NULL, NULL, c->repro, c->verbose);
    image_destroy(img);
    if (rc != CLI_OK) /* said already: the code alone goes back */
        err->code = rc == CLI_USAGE ? AO_ERR_INPUT : AO_ERR_INTERNAL, err->msg[0] = '\0';
    return rc == CLI_OK ? 0 : -1;
}

static int render_path(const char *path, const char *path_file, const scene_camera_desc *cd, const ssao_desc *d,
                       int has_radius, const char *dir, int repro, int verbose)
{
    ao_error err = {0};
    scene_load_desc ld = {0};
    scene *s = scene_load(path, &ld, &err);
    if (!s)
        return cli_fail(&err);
    path_ctx c = {.s = s, .scene_path = path, .d = *d, .repro = repro, .verbose = verbose};
    if (!has_radius && s->defaults.has_ao_radius) {
        c.d.radius = s->defaults.ao_radius;
    } else if (!has_radius) {
        scene_destroy(s);
        return cli_usage_error("render", "%s declares no ao_radius: give --radius (world units)", path);
    }
    int rc = cli_path_frames("render", path_file, s, path, cd, dir, draw_frame, &c);
    ssao_renderer_destroy(c.r);
    scene_destroy(s);
    return rc;
}

int cmd_render(int argc, char **argv)
{
    static const struct option fixed[] = {
        CLI_CAMERA_OPTIONS,
        {"pipe", required_argument, 0, OPT_PIPE},
        {"radius", required_argument, 0, OPT_RADIUS},
        {"noise", required_argument, 0, OPT_NOISE}, {"blur", required_argument, 0, OPT_BLUR},
        {"seed", required_argument, 0, OPT_SEED},
        {"repeat", required_argument, 0, OPT_REPEAT}, {"depth-format", required_argument, 0, OPT_DEPTH},
        {"reversed-z", no_argument, 0, OPT_REVERSED}, {"normals", required_argument, 0, OPT_NORMALS},
        {"diffuse-k", required_argument, 0, OPT_DIFFK}, {"threads", required_argument, 0, OPT_THREADS},
        {"with-normals", no_argument, 0, OPT_WITH_NORMALS}, {"phong", no_argument, 0, OPT_PHONG},
        {"phong-png", required_argument, 0, OPT_PHONG_PNG}, {"png", required_argument, 0, OPT_PNG},
        {"verbose", no_argument, 0, OPT_VERBOSE}, {"reproducible", no_argument, 0, OPT_REPRO},
        {"clamp-ao", no_argument, 0, OPT_CLAMP_AO},
        {"gl", required_argument, 0, OPT_GL}, {"gpu", required_argument, 0, OPT_GPU},
        {"timer", required_argument, 0, OPT_TIMER}, {"method", required_argument, 0, OPT_METHOD},
        {"bias-depth", required_argument, 0, OPT_BIAS_DEPTH},
        {"normal-offset", required_argument, 0, OPT_NORMAL_OFFSET},
        {"path", required_argument, 0, OPT_PATH}, {"noise-per-frame", no_argument, 0, OPT_NOISE_PER_FRAME},
        {"frame", required_argument, 0, OPT_FRAME}, {"accumulate", required_argument, 0, OPT_ACCUMULATE},
        {"output", required_argument, 0, 'o'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    struct option opts[sizeof fixed / sizeof *fixed + MAX_SETTING_FLAGS];
    setting_flags sf = {0};
    method_flags(fixed, opts, &sf);
    scene_camera_desc cd = {0};
    ssao_desc d = {0};
    const char *out = NULL, *png = NULL, *phong_png = NULL, *path_file = NULL;
    int verbose = 0, repro = 0, has_radius = 0, method_given = 0, opt;
    d.seed = SSAO_DEFAULT_SEED;
    ao_error err = {0};
    optind = 1;
    while ((opt = cli_getopt(argc, argv, opts, &cd, &err)) != -1) {
        if (opt == CLI_OPT_BAD)
            return cli_fail(&err);
        int bad = 0;
        switch (opt) {
        case OPT_PIPE: d.pipe_path = optarg; break;
        case OPT_RADIUS:
            bad = cli_parse_double("--radius", optarg, &d.radius, &err);
            if (!bad && !(d.radius > 0)) {
                ao_error_set(&err, AO_ERR_INPUT, "--radius: %s must be positive", optarg);
                bad = 1;
            }
            has_radius = 1;
            break;
        case OPT_NOISE: bad = parse_size_or_off("--noise", optarg, &d.noise_size, &err); break;
        case OPT_BLUR: bad = parse_size_or_off("--blur", optarg, &d.blur_size, &err); break;
        case OPT_SEED: bad = cli_parse_seed("--seed", optarg, &d.seed, &err); break;
        case OPT_REPEAT: bad = cli_parse_int("--repeat", optarg, 1, 1000, &d.repeat, &err); break;
        case OPT_DEPTH:
            if (strcmp(optarg, "f32") == 0) d.depth_format = SSAO_DEPTH_F32;
            else if (strcmp(optarg, "u24") == 0) d.depth_format = SSAO_DEPTH_U24;
            else return cli_usage_error("render", "--depth-format: '%s' is not f32 or u24", optarg);
            break;
        case OPT_REVERSED: d.reversed_z = 1; break;
        case OPT_NORMALS:
            if (strcmp(optarg, "derivatives") == 0) d.normal_method = SSAO_NORMAL_DERIVATIVES;
            else if (strcmp(optarg, "nearest") == 0) d.normal_method = SSAO_NORMAL_NEAREST;
            else return cli_usage_error("render", "--normals: '%s' is not derivatives or nearest", optarg);
            break;
        case OPT_DIFFK: bad = cli_parse_double("--diffuse-k", optarg, &d.diffuse_k, &err); d.has_diffuse_k = 1; break;
        case OPT_THREADS: bad = cli_parse_int("--threads", optarg, 1, 64, &d.threads, &err); break;
        case OPT_WITH_NORMALS: d.want_normals = 1; break;
        case OPT_PHONG: d.want_phong = 1; break;
        case OPT_PHONG_PNG: phong_png = optarg; d.want_phong = 1; break;
        case OPT_PNG: png = optarg; break;
        case OPT_VERBOSE: verbose = 1; break;
        case OPT_GL:
            if (ssao_gl_from_name(optarg, NULL, &d, &err) != 0)
                return cli_usage_error("render", "--gl: '%s' is not osmesa or egl", optarg);
            break;
        case OPT_GPU:
            if (ssao_gl_from_name(NULL, optarg, &d, &err) != 0)
                return cli_usage_error("render", "--gpu: '%s' is not a device index or surfaceless", optarg);
            break;
        case OPT_TIMER:
            if (strcmp(optarg, "auto") == 0) d.timer = SSAO_TIMER_AUTO;
            else if (strcmp(optarg, "finish") == 0) d.timer = SSAO_TIMER_FINISH;
            else if (strcmp(optarg, "query") == 0) d.timer = SSAO_TIMER_QUERY;
            else if (strcmp(optarg, "cpu") == 0) d.timer = SSAO_TIMER_CPU;
            else return cli_usage_error("render", "--timer: '%s' is not auto, cpu, finish or query", optarg);
            break;
        case OPT_METHOD:
            if (ssao_method_from_name(optarg, &d.method) != 0)
                return cli_usage_error("render", "--method: '%s' is not %s", optarg,
                                       ssao_method_names());
            method_given = 1;
            break;
        case OPT_BIAS_DEPTH: bad = cli_parse_double("--bias-depth", optarg, &d.bias_depth, &err); break;
        case OPT_NORMAL_OFFSET: bad = cli_parse_double("--normal-offset", optarg, &d.normal_offset, &err); break;
        case OPT_REPRO: repro = 1; break;
        case OPT_CLAMP_AO: d.clamp_ao = 1; break;
        case OPT_PATH: path_file = optarg; break;
        case OPT_ACCUMULATE:
            bad = cli_parse_double("--accumulate", optarg, &d.accumulate, &err);
            if (!bad && !(d.accumulate > 0 && d.accumulate <= 1)) {
                ao_error_set(&err, AO_ERR_INPUT, "--accumulate: %s is not in (0, 1] (this frame's weight)", optarg);
                bad = 1;
            }
            break;
        case OPT_NOISE_PER_FRAME: d.noise_per_frame = 1; break;
        case OPT_FRAME: {
            int f = 0;
            bad = cli_parse_int("--frame", optarg, 0, 1 << 30, &f, &err);
            d.frame = (uint32_t)f;
            break;
        }
        case 'o': out = optarg; break;
        case 'h': print_help(); return CLI_OK;
        default:
            if (opt >= OPT_SETTING && opt < OPT_SETTING + sf.count) {
                sf.arg[opt - OPT_SETTING] = optarg;
                break;
            }
            return cli_unknown_flag("render");
        }
        if (bad)
            return cli_fail(&err);
    }
    if (optind != argc - 1 || !out)
        return cli_usage_error("render", path_file ? "expected SCENE and -o DIR" : "expected SCENE and -o OUT.exr");
    if (apply_settings(&sf, method_given, &d, &err) != 0)
        return cli_usage_error("render", "%s", err.msg);
    if (path_file) {
        if (png || phong_png)
            return cli_usage_error("render", "--path writes EXR frames only: no --png or --phong-png");
        return render_path(argv[optind], path_file, &cd, &d, has_radius, out, repro, verbose);
    }
    if (cli_check_outputs(out, png, phong_png, &err) != 0)
        return cli_fail(&err);
    const char *path = argv[optind];
    camera cam;
    scene_load_desc ld = {.normals = d.want_phong, .materials = d.want_phong};
    scene *s = cli_load_scene_camera(path, &ld, &cd, &cam, &err);
    if (!s)
        return cli_fail(&err);
    if (!has_radius && s->defaults.has_ao_radius) {
        d.radius = s->defaults.ao_radius;
    } else if (!has_radius) {
        /* A default radius would be noise on a scene of another scale. */
        scene_destroy(s);
        return cli_usage_error("render", "%s declares no ao_radius: give --radius (world units)",
                               path);
    }
    d.progress = 1;
    ssao_renderer *r = ssao_renderer_create(s, &cam, &d, &err);
    image *img = r ? ssao_renderer_render(r, &err) : NULL;
    int rc = CLI_OK;
    if (!img) {
        rc = cli_fail(&err);
    } else {
        rc = write_outputs(img, path, out, png, phong_png, repro, verbose);
    }
    image_destroy(img);
    ssao_renderer_destroy(r);
    scene_destroy(s);
    return rc;
}
