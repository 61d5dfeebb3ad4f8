/* ssaoval reference: ray-traced ground-truth AO. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "jsonout.h"
#include "rng.h"
#include "rtao.h"
#include "version.h"

static const char help[] =
    "usage: ssaoval reference SCENE [camera flags] --radius R[,R2,...] [--spp N | --stderr E]\n"
    "                         [--seed S] [--threads T] -o OUT.exr [--png OUT.png]\n"
    "       ssaoval reference SCENE --path PATH.json [--size WxH] [its flags] -o DIR\n"
    "AO(p) = 1/pi * int V_R(p,w) cos(theta) dw, 1 = unoccluded, by Embree rays on the\n"
    "same camera and pixels as the SSAO renderer, with a per-pixel standard error:\n"
    "stderr 0 only where no geometry within R can occlude (proven, no ray traced);\n"
    "elsewhere error/stderr is no wider than Student's t with M-1 degrees of freedom\n"
    "(reference/README.md).\n"
    "  --radius R,...      AO radii, world units (default: the scene's ao_radius)\n"
    "  --spp N             samples per pixel (256), rounded to replicates * 2^k\n"
    "  --stderr E          adaptive: a pilot pass decides each pixel's count for a\n"
    "                      standard error below E, fresh samples give the estimate\n"
    "  --max-spp N         cap with --stderr (16384)\n"
    "  --replicates M      blocks of the sequence behind the error bar (8)\n"
    "  --estimator cosine|uniform|obscurance   (cosine)\n"
    "  --sampler sobol|random                  (sobol: Owen-scrambled Sobol')\n"
    "  --normal face|shading                   (face)\n"
    "  --screen-space      also the screen-space truth H: the same AO rays against only\n"
    "                      what a depth buffer of the view holds (reference/README.md);\n"
    "                      its variants are the product of the three lists below, each\n"
    "                      channels H0.ao, H0.stderr, H1.ao ... in that order, the header's\n"
    "                      ssaoval.screen_space saying which is which\n"
    "  --thickness T,...   inf (a height field: all behind a visible surface solid) or a\n"
    "                      shell's view depth, scene units (inf)\n"
    "  --guard-band G,...  the depth buffer G%% wider on each side of the frame (0)\n"
    "  --layers L,...      1, or 2: the second-nearest surface as well (1)\n"
    "  --seed S (1, as a sweep's reference)  --threads T (all cores; output identical for any T)\n"
    "  --reproducible      leave timings out of the header: identical bytes\n"
    "  --path PATH.json    a camera path (scenes/README.md): every frame, DIR/frame-NNNN.exr,\n"
    "                      then DIR/frames.json; each camera its own samples (the seed and\n"
    "                      the camera hashed: one camera twice, one image)\n" CLI_CAMERA_HELP;

enum {
    OPT_RADIUS = CLI_OPT_FIRST_FREE,
    OPT_SPP,
    OPT_STDERR,
    OPT_MAX_SPP,
    OPT_REPLICATES,
    OPT_ESTIMATOR,
    OPT_SAMPLER,
    OPT_NORMAL,
    OPT_SEED,
    OPT_THREADS,
    OPT_REPRO,
    OPT_PNG,
    OPT_SCREEN_SPACE,
    OPT_THICKNESS,
    OPT_GUARD_BAND,
    OPT_LAYERS,
    OPT_PATH
};

/* "inf,0.05": the thickness list (inf, or positive scene units). */
static int parse_thickness(const char *arg, rtao_ss_desc *ss, ao_error *err)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", arg);
    ss->thickness_count = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char *end;
        double v = strcmp(tok, "inf") == 0 ? INFINITY : strtod(tok, &end);
        if (!isinf(v) && (end == tok || *end != '\0' || !(v > 0) || !isfinite(v))) {
            ao_error_set(err, AO_ERR_INPUT, "--thickness: '%s' is not inf or a positive number", tok);
            return -1;
        }
        if (ss->thickness_count == RTAO_SS_MAX_LIST) {
            ao_error_set(err, AO_ERR_INPUT, "--thickness: at most %d values", RTAO_SS_MAX_LIST);
            return -1;
        }
        ss->thickness[ss->thickness_count++] = v;
    }
    if (ss->thickness_count == 0) {
        ao_error_set(err, AO_ERR_INPUT, "--thickness: expected inf or numbers");
        return -1;
    }
    return 0;
}

/* The image's record, its outputs (the PNG and the EXR: both or neither)
 * and the summary of what its error bars rest on. Returns the exit status. */
static int write_outputs(image *img, const rtao_desc *dp, const rtao_stats *sp, const char *path,
                         const char *out, const char *png, int repro)
{
    const rtao_desc d = *dp;
    const rtao_stats st = *sp;
    ao_error err = {0};
    int rc = CLI_OK;
    image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
    image_set_meta(img, META_SCENE, path);
    cli_record_reproduce(img, "reference", path);
    if (!repro)
        image_set_metaf(img, META_SECONDS, "%.3f", st.seconds);
    char ao0[64], se0[64];
    rtao_channel_names(&d, 0, ao0, se0);
    const char *first[1] = {ao0};
    fs_stage_begin(); /* the PNG and the EXR: both or neither */
    if (png && image_write_png(img, first, 1, png, &err) != 0)
        rc = cli_fail(&err);
    if (rc == CLI_OK && image_write_exr(img, out, &err) != 0)
        rc = cli_fail(&err);
    if (fs_stage_end(rc == CLI_OK, &err) != 0)
        rc = cli_fail(&err);
    if (rc == CLI_OK) {
        fprintf(stderr,
                "ssaoval: reference: %s: %llu rays in %.2f s (%.1f Mrays/s), spp %d..%d, "
                "max stderr %.4g\n",
                out, (unsigned long long)st.rays, st.seconds,
                (double)st.rays / 1e6 / (st.seconds + 1e-12), st.spp_min, st.spp_max,
                st.stderr_max);
        /* What the error bars rest on (reference/README.md). */
        fprintf(stderr,
                "ssaoval: reference: error bars: %llu pixel-radii exact (proven "
                "unoccluded), %llu at the granularity floor",
                (unsigned long long)st.exact, (unsigned long long)st.floored);
        if (d.target_stderr > 0)
            fprintf(stderr, ", %llu capped at --max-spp above the target, %llu above it "
                            "below the cap", (unsigned long long)st.capped_pixels,
                    (unsigned long long)st.over_target_pixels);
        fputc('\n', stderr);
        if (d.ss.on)
            fprintf(stderr, "ssaoval: reference: screen-space truth: %llu of the rays, its depth "
                    "buffers and height fields made in %.2f s\n",
                    (unsigned long long)st.ss_rays, st.ss_build_seconds);
    }
    return rc;
}

/* Frames of a camera path: one traced scene, each frame's camera. */
typedef struct ref_path_ctx {
    rtao_scene *rs;
    const rtao_desc *d;
    const char *scene_path;
    int repro;
} ref_path_ctx;

static int draw_frame(void *vctx, int k, const camera *cam, const char *out, ao_error *err)
{
    ref_path_ctx *c = vctx;
    (void)k;
    /* Each camera its own samples: frames from different cameras have
     * independent noise (what the flicker's correction assumes), frames
     * from the same camera the same image (a still camera's truth does not
     * change at all). The seed is recorded, so a frame reproduces alone. */
    rtao_desc d = *c->d;
    d.seed = rtao_camera_seed(c->d->seed, cam);
    rtao_stats st;
    image *img = rtao_render(c->rs, cam, &d, &st, err);
    if (!img)
        return -1;
    int rc = write_outputs(img, &d, &st, c->scene_path, out, NULL, c->repro);
    image_destroy(img);
    if (rc != CLI_OK) /* said already: the code alone goes back */
        err->code = rc == CLI_USAGE ? AO_ERR_INPUT : AO_ERR_INTERNAL, err->msg[0] = '\0';
    return rc == CLI_OK ? 0 : -1;
}

int cmd_reference(int argc, char **argv)
{
    static const struct option opts[] = {CLI_CAMERA_OPTIONS,
                                         {"radius", required_argument, 0, OPT_RADIUS},
                                         {"spp", required_argument, 0, OPT_SPP},
                                         {"stderr", required_argument, 0, OPT_STDERR},
                                         {"max-spp", required_argument, 0, OPT_MAX_SPP},
                                         {"replicates", required_argument, 0, OPT_REPLICATES},
                                         {"estimator", required_argument, 0, OPT_ESTIMATOR},
                                         {"sampler", required_argument, 0, OPT_SAMPLER},
                                         {"normal", required_argument, 0, OPT_NORMAL},
                                         {"seed", required_argument, 0, OPT_SEED},
                                         {"threads", required_argument, 0, OPT_THREADS},
                                         {"reproducible", no_argument, 0, OPT_REPRO},
                                         {"png", required_argument, 0, OPT_PNG},
                                         {"screen-space", no_argument, 0, OPT_SCREEN_SPACE},
                                         {"thickness", required_argument, 0, OPT_THICKNESS},
                                         {"guard-band", required_argument, 0, OPT_GUARD_BAND},
                                         {"layers", required_argument, 0, OPT_LAYERS},
                                         {"path", required_argument, 0, OPT_PATH},
                                         {"output", required_argument, 0, 'o'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    scene_camera_desc cd = {0};
    rtao_desc d = {0};
    const char *out = NULL, *png = NULL, *path_file = NULL;
    int repro = 0, opt;
    d.seed = RTAO_DEFAULT_SEED;
    ao_error err = {0};
    optind = 1;
    while ((opt = cli_getopt(argc, argv, opts, &cd, &err)) != -1) {
        if (opt == CLI_OPT_BAD)
            return cli_fail(&err);
        int bad = 0;
        switch (opt) {
        case OPT_RADIUS:
            d.radius_count = cli_parse_list("--radius", optarg, d.radii, RTAO_MAX_RADII, &err);
            bad = d.radius_count < 0;
            for (int k = 0; !bad && k < d.radius_count; k++)
                if (!(d.radii[k] > 0)) {
                    ao_error_set(&err, AO_ERR_INPUT, "--radius: %g is not positive", d.radii[k]);
                    bad = 1;
                }
            break;
        case OPT_SPP:
            bad = cli_parse_int("--spp", optarg, 2, 1 << 20, &d.spp, &err);
            break;
        case OPT_STDERR:
            bad = cli_parse_double("--stderr", optarg, &d.target_stderr, &err);
            if (!bad && !(d.target_stderr > 0)) {
                ao_error_set(&err, AO_ERR_INPUT, "--stderr: must be positive");
                bad = 1;
            }
            break;
        case OPT_MAX_SPP:
            bad = cli_parse_int("--max-spp", optarg, 2, 1 << 22, &d.max_spp, &err);
            break;
        case OPT_REPLICATES:
            bad = cli_parse_int("--replicates", optarg, 2, 64, &d.replicates, &err);
            break;
        case OPT_ESTIMATOR:
            if (strcmp(optarg, "cosine") == 0)
                d.estimator = RTAO_COSINE;
            else if (strcmp(optarg, "uniform") == 0)
                d.estimator = RTAO_UNIFORM;
            else if (strcmp(optarg, "obscurance") == 0)
                d.estimator = RTAO_OBSCURANCE;
            else
                return cli_usage_error("reference", "--estimator: '%s' is not cosine, uniform or obscurance", optarg);
            break;
        case OPT_SAMPLER:
            if (strcmp(optarg, "sobol") == 0)
                d.sampler = RTAO_SOBOL_OWEN;
            else if (strcmp(optarg, "random") == 0)
                d.sampler = RTAO_RANDOM;
            else
                return cli_usage_error("reference", "--sampler: '%s' is not sobol or random", optarg);
            break;
        case OPT_NORMAL:
            if (strcmp(optarg, "face") == 0)
                d.normal = RTAO_NORMAL_FACE;
            else if (strcmp(optarg, "shading") == 0)
                d.normal = RTAO_NORMAL_SHADING;
            else
                return cli_usage_error("reference", "--normal: '%s' is not face or shading", optarg);
            break;
        case OPT_SEED:
            bad = cli_parse_seed("--seed", optarg, &d.seed, &err);
            break;
        case OPT_THREADS:
            bad = cli_parse_int("--threads", optarg, 1, 64, &d.threads, &err);
            break;
        case OPT_REPRO:
            repro = 1;
            break;
        case OPT_PNG:
            png = optarg;
            break;
        case OPT_SCREEN_SPACE:
            d.ss.on = 1;
            break;
        case OPT_THICKNESS:
            d.ss.on = 1;
            bad = parse_thickness(optarg, &d.ss, &err);
            break;
        case OPT_GUARD_BAND:
            d.ss.on = 1;
            d.ss.guard_band_count = cli_parse_list("--guard-band", optarg, d.ss.guard_band,
                                                   RTAO_SS_MAX_LIST, &err);
            bad = d.ss.guard_band_count < 0;
            for (int k = 0; !bad && k < d.ss.guard_band_count; k++)
                if (!(d.ss.guard_band[k] >= 0 && d.ss.guard_band[k] <= RTAO_SS_MAX_GUARD)) {
                    ao_error_set(&err, AO_ERR_INPUT, "--guard-band: %g is not a percentage in "
                                 "[0, %d]", d.ss.guard_band[k], RTAO_SS_MAX_GUARD);
                    bad = 1;
                }
            break;
        case OPT_LAYERS: {
            double l[RTAO_SS_MAX_LIST];
            d.ss.on = 1;
            d.ss.layers_count = cli_parse_list("--layers", optarg, l, RTAO_SS_MAX_LIST, &err);
            bad = d.ss.layers_count < 0;
            for (int k = 0; !bad && k < d.ss.layers_count; k++) {
                if (l[k] != 1 && l[k] != 2) {
                    ao_error_set(&err, AO_ERR_INPUT, "--layers: %g is not 1 or 2", l[k]);
                    bad = 1;
                }
                d.ss.layers[k] = (int)l[k];
            }
            break;
        }
        case 'o':
            out = optarg;
            break;
        case OPT_PATH:
            path_file = optarg;
            break;
        case 'h':
            fputs(help, stdout);
            return CLI_OK;
        default:
            return cli_unknown_flag("reference");
        }
        if (bad)
            return cli_fail(&err);
    }
    char why[256];
    if (d.ss.on && rtao_ss_check(&d.ss, why, sizeof why) != 0)
        return cli_usage_error("reference", "%s", why);
    if (optind != argc - 1 || !out)
        return cli_usage_error("reference", path_file ? "expected SCENE and -o DIR" : "expected SCENE and -o OUT.exr");
    if (path_file && png)
        return cli_usage_error("reference", "--path writes EXR frames only: no --png");
    if (!path_file && cli_check_outputs(out, png, NULL, &err) != 0)
        return cli_fail(&err);
    const char *path = argv[optind];
    camera cam;
    scene_load_desc ld = {.normals = d.normal == RTAO_NORMAL_SHADING};
    scene *s = path_file ? scene_load(path, &ld, &err) : cli_load_scene_camera(path, &ld, &cd, &cam, &err);
    if (!s)
        return cli_fail(&err);
    if (d.radius_count == 0) {
        if (!s->defaults.has_ao_radius) {
            scene_destroy(s);
            return cli_usage_error("reference", "%s declares no ao_radius: give --radius", path);
        }
        d.radii[0] = s->defaults.ao_radius;
        d.radius_count = 1;
    }
    d.progress = 1;
    /* Sample counts are whole nets per block: say what a given count
     * became, never change it silently. */
    rtao_desc rd = rtao_desc_resolve(d);
    if (d.spp > 0 && rd.spp != d.spp)
        fprintf(stderr, "ssaoval: reference: notice: --spp %d is used as %d (%d blocks x 2^k)\n",
                d.spp, rd.spp, rd.replicates);
    if (d.max_spp > 0 && rd.max_spp != d.max_spp)
        fprintf(stderr, "ssaoval: reference: notice: --max-spp %d is used as %d (%d blocks x "
                        "2^k, rounded down)\n", d.max_spp, rd.max_spp, rd.replicates);
    rtao_scene *rs = rtao_scene_create(s, d.threads, &err);
    if (rs && path_file) {
        ref_path_ctx c = {.rs = rs, .d = &d, .scene_path = path, .repro = repro};
        int rc = cli_path_frames("reference", path_file, s, path, &cd, out, draw_frame, &c);
        rtao_scene_destroy(rs);
        scene_destroy(s);
        return rc;
    }
    rtao_stats st;
    image *img = rs ? rtao_render(rs, &cam, &d, &st, &err) : NULL;
    int rc = CLI_OK;
    if (!img) {
        rc = cli_fail(&err);
    } else {
        rc = write_outputs(img, &d, &st, path, out, png, repro);
    }
    image_destroy(img);
    rtao_scene_destroy(rs);
    scene_destroy(s);
    return rc;
}
