/* ssaoval render: the SSAO renderer under test. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fsutil.h"
#include "jsonout.h"
#include "ssao.h"
#include "version.h"

static const char help[] =
    "usage: ssaoval render SCENE [camera flags] [--pipe FILE.pipe] [--kernel N] [--radius R]\n"
    "                      [--bias B] [--noise N|off] [--blur N|off] [--range-check smooth|hard|off]\n"
    "                      [--seed S] [--repeat K] [--method ssao|hbao|gtao] -o OUT.exr [--png OUT.png]\n"
    "The SSAO of ssao/README.md in OpenGL on OSMesa (llvmpipe). Writes OUT.exr (ao, ao_raw,\n"
    "depth, mask, ...) and OUT.json (settings, per-pass median times, texture fetches).\n"
    "  --method ssao|hbao|gtao (ssao: the design's; HBAO and GTAO from their papers, ssao/README.md)\n"
    "  --kernel N (20)  --radius R (the scene's ao_radius; required without one)  --bias B (0.025)\n"
    "  HBAO: --directions N (8)  --steps N (4 per direction)  --angle-bias RAD (0.1)\n"
    "  GTAO: --slices N (4)  --steps N (4 per side)  --falloff F (0.615 of the radius)\n"
    "  SSAO remedies for false occlusion: --bias-depth K (bias + K * view depth; 0)\n"
    "                      --normal-offset F (kernel origin + F * radius along the normal; 0)\n"
    "  --noise N|off (4: 4x4 rotation texture)  --blur N|off (4: 4x4 box)\n"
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
    "                      finish: wall time between glFinish calls)\n" CLI_CAMERA_HELP;

enum {
    OPT_PIPE = CLI_OPT_FIRST_FREE, OPT_KERNEL, OPT_RADIUS, OPT_BIAS, OPT_NOISE, OPT_BLUR,
    OPT_RANGE, OPT_SEED, OPT_REPEAT, OPT_DEPTH, OPT_REVERSED, OPT_NORMALS, OPT_DIFFK,
    OPT_THREADS, OPT_WITH_NORMALS, OPT_PHONG, OPT_PHONG_PNG, OPT_PNG, OPT_VERBOSE, OPT_REPRO, OPT_CLAMP_AO,
    OPT_GL, OPT_GPU, OPT_TIMER, OPT_METHOD, OPT_DIRECTIONS, OPT_SLICES, OPT_STEPS, OPT_ANGLE_BIAS,
    OPT_FALLOFF, OPT_BIAS_DEPTH, OPT_NORMAL_OFFSET
};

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
    image_set_meta(img, "ssaoval.version", SSAOVAL_VERSION);
    image_set_meta(img, "ssaoval.scene", path);
    cli_record_reproduce(img, "render", path);
    if (repro)
        for (int i = img->meta_count - 1; i >= 0; i--)
            if (strncmp(img->meta[i].key, "ssaoval.timing.", 15) == 0)
                image_set_meta(img, img->meta[i].key, "omitted (--reproducible)");
    if (verbose)
        fprintf(stderr, "ssaoval: render: passes %s; resources %s; frame %s s\n",
                image_get_meta(img, "ssaoval.passes"), image_get_meta(img, "ssaoval.resources"),
                image_get_meta(img, "ssaoval.timing.frame_seconds"));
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

int cmd_render(int argc, char **argv)
{
    static const struct option opts[] = {
        CLI_CAMERA_OPTIONS,
        {"pipe", required_argument, 0, OPT_PIPE}, {"kernel", required_argument, 0, OPT_KERNEL},
        {"radius", required_argument, 0, OPT_RADIUS}, {"bias", required_argument, 0, OPT_BIAS},
        {"noise", required_argument, 0, OPT_NOISE}, {"blur", required_argument, 0, OPT_BLUR},
        {"range-check", required_argument, 0, OPT_RANGE}, {"seed", required_argument, 0, OPT_SEED},
        {"repeat", required_argument, 0, OPT_REPEAT}, {"depth-format", required_argument, 0, OPT_DEPTH},
        {"reversed-z", no_argument, 0, OPT_REVERSED}, {"normals", required_argument, 0, OPT_NORMALS},
        {"diffuse-k", required_argument, 0, OPT_DIFFK}, {"threads", required_argument, 0, OPT_THREADS},
        {"with-normals", no_argument, 0, OPT_WITH_NORMALS}, {"phong", no_argument, 0, OPT_PHONG},
        {"phong-png", required_argument, 0, OPT_PHONG_PNG}, {"png", required_argument, 0, OPT_PNG},
        {"verbose", no_argument, 0, OPT_VERBOSE}, {"reproducible", no_argument, 0, OPT_REPRO},
        {"clamp-ao", no_argument, 0, OPT_CLAMP_AO},
        {"gl", required_argument, 0, OPT_GL}, {"gpu", required_argument, 0, OPT_GPU},
        {"timer", required_argument, 0, OPT_TIMER}, {"method", required_argument, 0, OPT_METHOD},
        {"directions", required_argument, 0, OPT_DIRECTIONS},
        {"slices", required_argument, 0, OPT_SLICES}, {"steps", required_argument, 0, OPT_STEPS},
        {"angle-bias", required_argument, 0, OPT_ANGLE_BIAS},
        {"falloff", required_argument, 0, OPT_FALLOFF},
        {"bias-depth", required_argument, 0, OPT_BIAS_DEPTH},
        {"normal-offset", required_argument, 0, OPT_NORMAL_OFFSET},
        {"output", required_argument, 0, 'o'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    scene_camera_desc cd = {0};
    ssao_desc d = {0};
    const char *out = NULL, *png = NULL, *phong_png = NULL;
    int verbose = 0, repro = 0, seed = 0, has_radius = 0, opt;
    d.seed = SSAO_DEFAULT_SEED;
    const char *dir_flag = NULL; /* --directions or --slices, as given */
    ao_error err = {0};
    optind = 1;
    while ((opt = cli_getopt(argc, argv, opts, &cd, &err)) != -1) {
        if (opt == CLI_OPT_BAD)
            return cli_fail(&err);
        int bad = 0;
        switch (opt) {
        case OPT_PIPE: d.pipe_path = optarg; break;
        case OPT_KERNEL: bad = cli_parse_int("--kernel", optarg, 1, 65536, &d.kernel_size, &err); break;
        case OPT_RADIUS:
            bad = cli_parse_double("--radius", optarg, &d.radius, &err);
            if (!bad && !(d.radius > 0)) {
                ao_error_set(&err, AO_ERR_INPUT, "--radius: %s must be positive", optarg);
                bad = 1;
            }
            has_radius = 1;
            break;
        case OPT_BIAS: bad = cli_parse_double("--bias", optarg, &d.bias, &err); d.has_bias = 1; break;
        case OPT_NOISE: bad = parse_size_or_off("--noise", optarg, &d.noise_size, &err); break;
        case OPT_BLUR: bad = parse_size_or_off("--blur", optarg, &d.blur_size, &err); break;
        case OPT_RANGE:
            if (strcmp(optarg, "smooth") == 0) d.range_check = SSAO_RANGE_SMOOTH;
            else if (strcmp(optarg, "hard") == 0) d.range_check = SSAO_RANGE_HARD;
            else if (strcmp(optarg, "off") == 0) d.range_check = SSAO_RANGE_OFF;
            else return cli_usage_error("render", "--range-check: '%s' is not smooth, hard or off", optarg);
            break;
        case OPT_SEED: bad = cli_parse_int("--seed", optarg, 0, 2147483647, &seed, &err); d.seed = (uint32_t)seed; break;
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
                return cli_usage_error("render", "--method: '%s' is not ssao, hbao or gtao", optarg);
            break;
        case OPT_DIRECTIONS:
        case OPT_SLICES:
            dir_flag = opt == OPT_SLICES ? "--slices" : "--directions";
            bad = cli_parse_int(dir_flag, optarg, 1, 64, &d.directions, &err);
            break;
        case OPT_STEPS: bad = cli_parse_int("--steps", optarg, 1, 256, &d.steps, &err); break;
        case OPT_ANGLE_BIAS: bad = cli_parse_double("--angle-bias", optarg, &d.angle_bias, &err); d.has_angle_bias = 1; break;
        case OPT_FALLOFF: bad = cli_parse_double("--falloff", optarg, &d.falloff, &err); d.has_falloff = 1; break;
        case OPT_BIAS_DEPTH: bad = cli_parse_double("--bias-depth", optarg, &d.bias_depth, &err); break;
        case OPT_NORMAL_OFFSET: bad = cli_parse_double("--normal-offset", optarg, &d.normal_offset, &err); break;
        case OPT_REPRO: repro = 1; break;
        case OPT_CLAMP_AO: d.clamp_ao = 1; break;
        case 'o': out = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_usage_error("render", "unknown flag");
        }
        if (bad)
            return cli_fail(&err);
    }
    if (optind != argc - 1 || !out)
        return cli_usage_error("render", "expected SCENE and -o OUT.exr");
    /* HBAO has directions, GTAO slices: the same count, not the same flag. */
    if (dir_flag && d.method != SSAO_METHOD_SSAO &&
        strcmp(dir_flag, d.method == SSAO_METHOD_GTAO ? "--slices" : "--directions") != 0)
        return cli_usage_error("render", "%s: not a setting of --method %s (it has %s)", dir_flag,
                               ssao_method_name(d.method),
                               d.method == SSAO_METHOD_GTAO ? "--slices" : "--directions");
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
