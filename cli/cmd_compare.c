/* ssaoval compare: error, banding and noise of an AO image against a reference. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cli.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "metric.h"
#include "metric_conventions.h"
#include "rtao_desc.h"
#include "version.h"

static const char help[] =
    "usage: ssaoval compare TEST.exr|.png REF.exr|.png [--channel NAME] [--ref-channel NAME]\n"
    "                       [--edges exclude|include] [--allow-nonfinite] [--json OUT.json]\n"
    "                       [--heatmap OUT.png] [--banding-map OUT.png] [--force]\n"
    "                       [--twin TWIN.exr]\n"
    "Compares any AO image (visibility, 1 = unoccluded) with a reference of the same size.\n"
    "Channels default to 'ao' (EXR) or 'Y' (PNG); masks, depth and stderr are used when present.\n"
    "PNG/JPEG values are decoded from sRGB unless the file says linear (--decode auto|srgb|\n"
    "linear). When both images record what produced them (ssaoval's EXR headers), the scene's files,\n"
    "the camera and the radius must agree: a difference is an error (exit 2) unless --force.\n"
    "No valid pixel to compare is an error too. JSON keys: metrics/README.md.\n"
    "Where REF has a mask, TEST is read against it as drawn and as the likely camera mistakes\n"
    "would draw it: upside down, mirrored or of the other field-of-view axis is an error (exit\n"
    "2) unless --force; a pixel's shift, no fitting reading, or a TEST with no ssaoval record\n"
    "of its view is a warning.\n"
    "--banding-map: where the banding index found band edges in TEST (red: false ones, counted;\n"
    "blue: ones REF rises with too, the scene's own, not counted).\n"
    "--twin: the error split by its causes (metrics/README.md): TWIN is TEST's converged\n"
    "twin (its sample counts converged, no rotation, no blur, the rest held: a sweep's\n"
    "points/SCENE/*converged*.exr); with a reference holding the screen-space truth\n"
    "(reference --screen-space) sampling, estimator and screen space apart, else sampling\n"
    "and method.\n";

/* A number for the screen, "n/a" when there is none (up to 16 per line). */
static const char *fmt_value(double v, const char *fmt)
{
    static char ring[16][32];
    static int slot;
    return cli_number(ring[slot++ % 16], sizeof ring[0], fmt, v);
}
#define V(v, fmt) fmt_value((v), (fmt))
#define REGION(g, f) ((g).pixels ? (g).f : NAN)

/* Images from other engines: 8-bit PNG and JPEG hold sRGB-encoded values
 * by convention. decode: 0 auto (sRGB unless the file says linear, as
 * ssaoval's own PNGs do), 1 sRGB, 2 as stored. Decodes the channel in
 * place and says what it did. */
static void decode_channel(image *img, const char *ch, const char *file, int decode)
{
    const char *fmt = image_get_meta(img, "file.format");
    if (!fmt || strcmp(fmt, "openexr") == 0)
        return; /* EXR is linear float by definition */
    const char *cs = image_get_meta(img, "file.colorspace");
    const char *sw = image_get_meta(img, "file.software");
    int says_linear = (cs && strcasecmp(cs, "linear") == 0) || (sw && strncmp(sw, "ssaoval", 7) == 0);
    int srgb = decode == 1 || (decode == 0 && !says_linear);
    if (!srgb) {
        printf("decode   %s: values as stored (%s)\n", file,
               decode == 2 ? "--decode linear" : "the file says linear");
        return;
    }
    float *v = image_channel(img, ch);
    for (size_t i = 0; v && i < (size_t)img->width * img->height; i++)
        v[i] = image_srgb_to_linear(v[i]);
    printf("decode   %s: sRGB to linear (the %s convention; --decode linear keeps the stored "
           "values)\n", file, fmt);
}

/* A channel that holds something other than AO (depth, a mask, a
 * reference's standard error, normals, a colour composite) compared as AO
 * gives a number that means nothing. */
static int not_ao(const char *ch)
{
    static const char *const prefixes[] = {"depth", "mask", "stderr", "spp", "N.", "phong",
                                           "preview"};
    for (size_t i = 0; i < sizeof prefixes / sizeof *prefixes; i++)
        if (strncmp(ch, prefixes[i], strlen(prefixes[i])) == 0)
            return 1;
    return 0;
}

/* The channels' own radii must agree: "ao_rR" of a reference is the AO of
 * radius R, the test's radius is in its header. */
static int check_channels(const image *t, const char *tc, const char *tp, const char *rc,
                          const char *rp, ao_error *err)
{
    const char *bad = not_ao(tc) ? tc : not_ao(rc) ? rc : NULL;
    if (bad) {
        ao_error_set(err, AO_ERR_INPUT, "%s: channel '%s' is not AO (compare ao, ao_raw, "
                     "ao_rR or an engine's Y/R/G/B); --force compares it anyway",
                     bad == tc ? tp : rp, bad);
        return -1;
    }
    const char *tr = image_get_meta(t, META_RADIUS);
    if (tr && strncmp(rc, "ao_r", 4) == 0) {
        double want = atof(tr), have = atof(rc + 4);
        /* Channel names carry %g: six significant digits. */
        if (!(fabs(have - want) <= 1e-5 * fabs(want))) {
            ao_error_set(err, AO_ERR_INPUT, "%s vs %s: the test's radius is %s, channel '%s' is "
                         "the reference's AO of radius %g; --force compares them anyway", tp, rp,
                         tr, rc, have);
            return -1;
        }
    }
    return 0;
}

/* The channel to compare: the one asked for, else "ao" (EXR) or "Y" (PNG). */
static const char *pick(const image *img, const char *want, const char *file, ao_error *err)
{
    const char *names[3] = {want, want ? NULL : "ao", want ? NULL : "Y"};
    for (int i = 0; i < 3; i++)
        if (names[i] && image_channel(img, names[i]))
            return names[i];
    char has[400] = "";
    for (int c = 0; c < img->channel_count; c++)
        snprintf(has + strlen(has), sizeof has - strlen(has), "%s%s", c ? ", " : "", img->names[c]);
    ao_error_set(err, AO_ERR_INPUT, "%s: no channel '%s' (it has %s)", file, want ? want : "ao",
                 has[0] ? has : "none");
    return NULL;
}

/* The numbers, one table on stdout; a warning where the test image looks
 * like occlusion stored instead of visibility. */
static void print_table(const metric_result *mr, const char *tp)
{
    const metric_result m = *mr;
    printf("pixels   %ld valid, %ld excluded (%ld background, %ld edges, %ld non-finite)\n", m.valid_pixels,
           m.excluded_pixels, m.excluded_background, m.excluded_edges, m.excluded_nonfinite);
    printf("error    mae %s  rmse %s  bias %s  max %s  p95 %s  p99 %s\n", V(m.all.mae, "%.5f"),
           V(m.all.rmse, "%.5f"), V(m.all.bias, "%+.5f"), V(m.all.max_abs, "%.4f"),
           V(m.all.p95_abs, "%.4f"), V(m.all.p99_abs, "%.4f"));
    printf("creases  rmse %s  bias %s (%ld px)   open  rmse %s  bias %s (%ld px)\n",
           V(REGION(m.crease, rmse), "%.5f"), V(REGION(m.crease, bias), "%+.5f"), m.crease.pixels,
           V(REGION(m.open, rmse), "%.5f"), V(REGION(m.open, bias), "%+.5f"), m.open.pixels);
    printf("quality  psnr %s dB  ssim %s  banding %s  noise %s  periodic %s\n",
           isinf(m.psnr) && m.psnr > 0 ? "inf (identical)" : V(m.psnr, "%.2f"), V(m.ssim, "%.4f"),
           V(m.banding, "%.4f"), V(m.noise, "%.5f"), V(m.periodic_noise, "%.5f"));
    if (!isnan(m.ref_noise))
        printf("ref      noise %s  rmse_corrected %s\n", V(m.ref_noise, "%.5f"),
               V(m.rmse_corrected, "%.5f"));
    /* Where the reference is open (AO ~ 1), visibility should be near 1 too;
     * an error near -1 there is occlusion stored instead of visibility. */
    if (m.open.pixels > 0 && m.open.bias < -0.5)
        fprintf(stderr, "ssaoval: compare: warning: %s looks inverted: mean error %.3f where the "
                        "reference is unoccluded (occlusion stored instead of visibility? AO here "
                        "is 1 = unoccluded)\n", tp, m.open.bias);
}

/* The lead over "as drawn" a mistaken reading needs before compare refuses
 * an image (a warning below it): honest renders led by their best wrong
 * reading by at most 0.078 (a command's kernel-8 SSAO on the corner, the
 * other field-of-view axis), real mistakes on the room by 0.32 to 0.50
 * (reports/README.md, "Conventions"). */
#define COMPARE_REFUSE_MARGIN 0.2

/* Is TEST the reference's view as drawn (metrics/metric_conventions.h), as
 * a command renderer's image of the bundled room is checked? Where the
 * reference has a mask: an image that fits the reference upside down,
 * mirrored or of the other field-of-view axis better than as drawn is an
 * error unless --force (a number against the wrong pixels means nothing);
 * a pixel's shift, or an image that fits no reading, is a warning (a
 * comparison of anything with anything is compare's to make). And a test
 * image with no record of what drew it is said to be one. What it says
 * waits in vr until the comparison has a number (an error stays one
 * line). 0, or -1 with err set. */
typedef struct view_report {
    char warn[2][600]; /* stderr lines, without the "ssaoval: compare: warning: " */
    int nwarn;
    char out[300];     /* the stdout line; "" none */
} view_report;

static int check_view(const image *t, const char *tc, const char *tp, const image *r,
                      const char *rc, const char *rp, int force, view_report *vr, ao_error *err)
{
    int bare = !image_get_meta(t, META_VERSION);
    const float *ra = image_channel(r, rc), *rm = image_channel(r, "mask"), *img = image_channel(t, tc);
    int w = r->width, h = r->height;
    if (!ra || !rm || !img || w < 8 || h < 8) {
        if (bare) /* no mask: no surface to read the view by */
            snprintf(vr->warn[vr->nwarn++], sizeof vr->warn[0], "%s has no ssaoval record of the "
                     "scene, camera and radius it shows, and %s no mask to read its view by", tp, rp);
        return 0;
    }
    /* The other axis: in a wide frame the narrower field of view, the
     * reference zoomed in by the aspect. In a tall one the mistake widens
     * the view past what the reference holds: no such reading, so it is
     * read as drawn (its fit then equals as drawn's and never leads). */
    float *fa = NULL, *fm = NULL;
    if (w >= h) {
        fa = malloc((size_t)w * h * sizeof *fa), fm = malloc((size_t)w * h * sizeof *fm);
        if (!fa || !fm) {
            free(fa), free(fm);
            ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
            return -1;
        }
        metric_other_fov(ra, rm, w, h, fa, fm);
    }
    double score[MISTAKE_COUNT];
    metric_mistake_scores(img, ra, rm, fa ? fa : ra, fm ? fm : rm, w, h, score);
    free(fa), free(fm);
    double agreement = metric_value_agreement(img, ra, rm, w, h);
    int best = metric_mistake_judge(score, agreement);
    /* Refused only where the reading leads by COMPARE_REFUSE_MARGIN: a
     * view with its structure about the centre (the corner's one crease)
     * fits the other field-of-view axis nearly as well as drawn, and an
     * honest image's blur or noise can tip it (measured: by up to 0.078). */
    int refused = (best == MISTAKE_FLIPPED || best == MISTAKE_MIRRORED || best == MISTAKE_OTHER_FOV) &&
                  score[best] - score[MISTAKE_AS_IS] >= COMPARE_REFUSE_MARGIN;
    if (refused && !force) {
        ao_error_set(err, AO_ERR_INPUT, "%s vs %s: %s is %s: its structure fits the reference "
                     "read that way (gradient fit %.3f) better than as drawn (%.3f); --force "
                     "compares it anyway", tp, rp, tp, METRIC_MISTAKE_TEXT[best], score[best],
                     score[MISTAKE_AS_IS]);
        return -1;
    }
    size_t ws = sizeof vr->warn[0];
    if (bare)
        snprintf(vr->warn[vr->nwarn++], ws, "%s has no ssaoval record of the scene, camera and "
                 "radius it shows: only its pixels say it is %s's view", tp, rp);
    if (best >= 0 && best < MISTAKE_COUNT)
        snprintf(vr->warn[vr->nwarn++], ws, "%s looks %s: gradient fit %.3f that way, %.3f as "
                 "drawn", tp, METRIC_MISTAKE_TEXT[best], score[best], score[MISTAKE_AS_IS]);
    else if (best == MISTAKE_COUNT && !isnan(score[MISTAKE_AS_IS])) /* NaN: nothing to read by */
        snprintf(vr->warn[vr->nwarn++], ws, "%s fits no reading of %s's view (gradient fit %.3f, "
                 "floor %.2f; value agreement %.3f, floor %.2f): another view?", tp, rp,
                 score[MISTAKE_AS_IS], METRIC_MISTAKE_FLOOR_FIT, agreement, METRIC_MISTAKE_FLOOR_VALUES);
    else if (best < 0)
        snprintf(vr->out, sizeof vr->out, "view     as drawn (gradient fit %.3f; flipped %.3f, "
                 "mirrored %.3f, other field of view %.3f; value agreement %.3f)",
                 score[MISTAKE_AS_IS], score[MISTAKE_FLIPPED], score[MISTAKE_MIRRORED],
                 score[MISTAKE_OTHER_FOV], agreement);
    return 0;
}

/* The screen-space truth's variants in a reference, by their channel
 * prefixes in its header ("H0: thickness inf, guard band 0%, layers 1;
 * H1: ..."):
 * the primary (the first), the widest guard band with the primary's
 * thickness and layers, and that with two layers. */
static void screen_channels(const image *r, const char *ch, const float *out[3])
{
    out[0] = out[1] = out[2] = NULL;
    const char *list = image_get_meta(r, META_SCREEN_SPACE);
    int idx[RTAO_SS_MAX_VARIANTS], n = 0;
    rtao_ss_variant vs[RTAO_SS_MAX_VARIANTS];
    for (const char *q = list; q && *q && n < RTAO_SS_MAX_VARIANTS;) {
        int used = 0;
        char thick[32];
        rtao_ss_variant *v = &vs[n];
        if (sscanf(q, " H%d: thickness %31[^,], guard band %lf%%, layers %d%n", &idx[n], thick,
                   &v->guard_band, &v->layers, &used) != 4)
            break;
        v->thickness = strcmp(thick, "inf") == 0 ? INFINITY : atof(thick);
        n++;
        const char *semi = strchr(q + used, ';');
        q = semi ? semi + 1 : NULL;
    }
    int pick[3];
    rtao_ss_split_picks(vs, n, pick);
    for (int k = 0; k < 3; k++) {
        if (pick[k] < 0)
            continue;
        char name[16], full[96];
        rtao_ss_name(idx[pick[k]], name);
        snprintf(full, sizeof full, "%s.%s", name, ch);
        out[k] = image_channel(r, full);
    }
}

/* Is c (by its header) a converged twin of t: the same method, no
 * rotation, no blur? Images without ssaoval's headers pass; 0 with err
 * naming the key otherwise. */
static int twin_of(const image *t, const image *c, const char *cp, ao_error *err)
{
    const char *tm = image_get_meta(t, META_METHOD), *cm = image_get_meta(c, META_METHOD);
    if (tm && cm && strcmp(tm, cm) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %s is %s, the test's %s: not its twin; --force "
                     "splits anyway", cp, META_METHOD, cm, tm);
        return 0;
    }
    static const char *const off[] = {META_NOISE, META_BLUR};
    for (int k = 0; k < 2; k++) {
        const char *v = image_get_meta(c, off[k]);
        if (v && strcmp(v, "off") != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %s is %s: a converged twin has none; --force "
                         "splits anyway", cp, off[k], v);
            return 0;
        }
    }
    return 1;
}

/* The error split of TEST against its twin and the reference, on the
 * pixels the comparison scored; printed, and kept for the JSON. */
static int compare_split(const metric_images *in, const metric_desc *md, const image *t,
                         const char *tp, const char *twin_path, const image *r, const char *rch,
                         int force, metric_split *sp, ao_error *err)
{
    image *c = image_read(twin_path, err);
    if (!c)
        return -1;
    int rc = -1;
    ao_error perr = {0};
    const float *twin = image_channel(c, "ao");
    unsigned char *valid = NULL;
    if (c->width != t->width || c->height != t->height || !twin) {
        ao_error_set(err, AO_ERR_INPUT, "--twin %s: not an AO image (channel ao) of %s's size",
                     twin_path, tp);
    } else if (cli_same_provenance(t, tp, c, twin_path, &perr) != 0 && !force) {
        ao_error_set(err, perr.code, "--twin: %s", perr.msg);
    } else if (!twin_of(t, c, twin_path, &perr) && !force) {
        ao_error_set(err, perr.code, "--twin: %s", perr.msg);
    } else if (!(valid = malloc((size_t)in->width * in->height)) ||
               metric_valid_map(in, md, valid) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    } else {
        metric_split_images si = {.width = in->width, .height = in->height, .setting = in->test,
                                  .twin = twin, .truth = in->ref, .valid = valid};
        const float *h[3];
        screen_channels(r, rch, h);
        si.screen = h[0], si.screen_guard = h[0] ? h[1] : NULL, si.screen_layers = h[0] ? h[2] : NULL;
        rc = metric_split_compute(&si, sp, NULL, err);
        if (rc == 0) {
            if (si.screen) {
                printf("split    sampling rmse %s bias %s   estimator rmse %s bias %s   screen "
                       "space rmse %s bias %s\n", V(sp->sampling.rmse, "%.5f"),
                       V(sp->sampling.bias, "%+.5f"), V(sp->estimator.rmse, "%.5f"),
                       V(sp->estimator.bias, "%+.5f"), V(sp->screen.rmse, "%.5f"),
                       V(sp->screen.bias, "%+.5f"));
                printf("shares   sampling %s  estimator %s  screen space %s  cross terms %s (of the "
                       "squared error; correlated terms: no budget)\n",
                       V(100 * sp->sampling.share, "%.0f%%"), V(100 * sp->estimator.share, "%.0f%%"),
                       V(100 * sp->screen.share, "%.0f%%"), V(100 * sp->cross_share, "%.0f%%"));
                if (si.screen_guard || si.screen_layers)
                    printf("screen   off screen (the guard band recovers) rmse %s bias %s   hidden "
                           "(the second layer recovers) rmse %s bias %s\n",
                           V(sp->off_screen.rmse, "%.5f"), V(sp->off_screen.bias, "%+.5f"),
                           V(sp->hidden.rmse, "%.5f"), V(sp->hidden.bias, "%+.5f"));
            } else {
                printf("split    sampling rmse %s bias %s   method rmse %s bias %s   (the reference "
                       "holds no screen-space truth: reference --screen-space splits the method)\n",
                       V(sp->sampling.rmse, "%.5f"), V(sp->sampling.bias, "%+.5f"),
                       V(sp->method.rmse, "%.5f"), V(sp->method.bias, "%+.5f"));
                printf("shares   sampling %s  method %s  cross terms %s\n",
                       V(100 * sp->sampling.share, "%.0f%%"), V(100 * sp->method.share, "%.0f%%"),
                       V(100 * sp->cross_share, "%.0f%%"));
            }
        }
    }
    free(valid);
    image_destroy(c);
    return rc;
}

/* The heatmap, the banding map and the JSON: all or none. Returns the
 * exit status. */
static int write_outputs(const metric_images *inp, const metric_desc *mdp, const metric_result *mr,
                         const metric_split *split, const char *tp, const char *rp, int force,
                         const char *heat, const char *band, const char *json)
{
    const metric_images in = *inp;
    const metric_desc md = *mdp;
    const metric_result m = *mr;
    ao_error err = {0};
    int rc = CLI_OK;
    /* The heatmap, the banding map and the JSON: all or none (fs_stage),
     * and what a user already has is kept when one of them fails. */
    fs_stage_begin();
    if (heat) {
        if (metric_write_heatmap(&in, m.all.max_abs, heat, &err) != 0)
            rc = cli_fail(&err);
        else
            printf("heatmap  %s: test - ref, blue -%.4f .. white 0 .. red +%.4f (bar along the bottom)\n",
                   heat, m.all.max_abs, m.all.max_abs);
    }
    if (rc == CLI_OK && band) {
        if (metric_write_banding_map(&in, &md, band, &err) != 0)
            rc = cli_fail(&err);
        else
            printf("banding  %s: TEST's band edges, red false (counted), blue the scene's (REF has them)\n", band);
    }
    if (rc == CLI_OK && json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "test", tp);
        cJSON_AddStringToObject(o, "ref", rp);
        cJSON_AddStringToObject(o, "version", SSAOVAL_VERSION);
        cJSON_AddBoolToObject(o, "forced", force);
        metric_result_to_json(&m, o);
        if (split)
            metric_split_to_json(split, cJSON_AddObjectToObject(o, "error_split"));
        if (jsonout_write(o, json, &err) != 0)
            rc = cli_fail(&err);
        cJSON_Delete(o);
    }
    if (fs_stage_end(rc == CLI_OK, &err) != 0)
        rc = cli_fail(&err);
    return rc;
}

int cmd_compare(int argc, char **argv)
{
    static const struct option opts[] = {{"channel", required_argument, 0, 'c'},
                                         {"ref-channel", required_argument, 0, 'r'},
                                         {"edges", required_argument, 0, 'e'},
                                         {"allow-nonfinite", no_argument, 0, 'n'},
                                         {"json", required_argument, 0, 'j'},
                                         {"heatmap", required_argument, 0, 'm'},
                                         {"banding-map", required_argument, 0, 'b'},
                                         {"force", no_argument, 0, 'f'},
                                         {"decode", required_argument, 0, 'd'},
                                         {"twin", required_argument, 0, 't'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    const char *tch = NULL, *rch = NULL, *json = NULL, *heat = NULL, *band = NULL, *twin = NULL;
    const char *ref_ch = NULL;
    metric_desc md = {0};
    int opt, force = 0, decode = 0;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "h", opts)) != -1) {
        switch (opt) {
        case 'c': tch = optarg; break;
        case 'r': rch = optarg; break;
        case 'e':
            if (strcmp(optarg, "include") == 0) md.include_edges = 1;
            else if (strcmp(optarg, "exclude") != 0)
                return cli_usage_error("compare", "--edges: '%s' is not exclude or include", optarg);
            break;
        case 'n': md.allow_nonfinite = 1; break;
        case 'j': json = optarg; break;
        case 'm': heat = optarg; break;
        case 'b': band = optarg; break;
        case 'f': force = 1; break;
        case 't': twin = optarg; break;
        case 'd':
            if (strcmp(optarg, "auto") == 0) decode = 0;
            else if (strcmp(optarg, "srgb") == 0) decode = 1;
            else if (strcmp(optarg, "linear") == 0) decode = 2;
            else return cli_usage_error("compare", "--decode: '%s' is not auto, srgb or linear", optarg);
            break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("compare");
        }
    }
    if (optind != argc - 2)
        return cli_usage_error("compare", "expected TEST and REF images");
    const char *tp = argv[optind], *rp = argv[optind + 1];
    ao_error err = {0};
    /* Outputs are checked before anything is read, and written only once
     * every number is known: a failure leaves no file behind. */
    if (cli_check_outputs(NULL, heat, band, &err) != 0 ||
        (json && fs_check_writable(json, &err) != 0))
        return cli_fail(&err);
    /* Both headers before either image is decoded: a small file claiming
     * 16384x16384 against a 640x360 reference is refused at once. */
    int tw, th, tc, rw, rh, rcn;
    if (image_read_info(tp, &tw, &th, &tc, &err) != 0 || image_read_info(rp, &rw, &rh, &rcn, &err) != 0)
        return cli_fail(&err);
    if (tw != rw || th != rh) {
        ao_error_set(&err, AO_ERR_INPUT, "%s: size %dx%d differs from %s (%dx%d)", tp, tw, th, rp,
                     rw, rh);
        return cli_fail(&err);
    }
    image *t = image_read(tp, &err);
    image *r = t ? image_read(rp, &err) : NULL;
    int rc = CLI_OK;
    metric_images in = {0};
    view_report vr = {0};
    if (t && r && (t->width != r->width || t->height != r->height)) {
        ao_error_set(&err, AO_ERR_INPUT, "%s: size %dx%d differs from %s (%dx%d)", tp, t->width, t->height,
                     rp, r->width, r->height);
    } else if (t && r) {
        ao_error perr = {0};
        if (cli_same_provenance(t, tp, r, rp, &perr) != 0) {
            if (!force)
                ao_error_set(&err, perr.code, "%s", perr.msg);
            else
                fprintf(stderr, "ssaoval: compare: warning: %s\n", perr.msg);
        }
        const char *tc = err.code ? NULL : pick(t, tch, tp, &err);
        const char *rc2 = err.code ? NULL : pick(r, rch, rp, &err);
        ao_error cerr = {0};
        if (tc && rc2 && check_channels(t, tc, tp, rc2, rp, &cerr) != 0) {
            if (!force)
                ao_error_set(&err, cerr.code, "%s", cerr.msg), tc = NULL;
            else
                fprintf(stderr, "ssaoval: compare: warning: %s\n", cerr.msg);
        }
        if (tc && rc2) {
            decode_channel(t, tc, tp, decode);
            decode_channel(r, rc2, rp, decode);
            if (check_view(t, tc, tp, r, rc2, rp, force, &vr, &err) != 0)
                tc = NULL;
        }
        if (tc && rc2) {
            in = metric_images_of(t, tc, r, rc2);
            ref_ch = rc2;
        }
    }
    metric_result m;
    if (err.code || metric_compare(&in, &md, &m, &err) != 0) {
        if (err.code == AO_OK)
            ao_error_set(&err, AO_ERR_INTERNAL, "compare failed");
        if (strstr(err.msg, "pixel (") == err.msg)
            ao_error_prefix(&err, "%s vs %s: ", tp, rp);
        rc = cli_fail(&err);
        image_destroy(t);
        image_destroy(r);
        return rc;
    }
    if (m.mask_disagree_fraction > METRIC_MAX_MASK_DISAGREE) {
        /* The two do not see the same surface: a number would compare
         * different things. */
        fprintf(stderr, "ssaoval: compare: %s%s vs %s: the masks disagree on %ld pixels, %.1f%% "
                        "of the surface (over %.0f%%): the images do not show the same geometry\n",
                force ? "warning: " : "", tp, rp, m.mask_disagree,
                100 * m.mask_disagree_fraction, 100 * METRIC_MAX_MASK_DISAGREE);
        if (!force) {
            image_destroy(t);
            image_destroy(r);
            return CLI_USAGE;
        }
    }
    if (m.valid_pixels == 0) {
        /* Nothing was measured: no number is the honest answer. */
        ao_error_set(&err, AO_ERR_INPUT, "%s vs %s: no valid pixel to compare (%ld background, "
                     "%ld edges, %ld non-finite): no output written", tp, rp,
                     m.excluded_background, m.excluded_edges, m.excluded_nonfinite);
        image_destroy(t);
        image_destroy(r);
        return cli_fail(&err);
    }
    for (int i = 0; i < vr.nwarn; i++)
        fprintf(stderr, "ssaoval: compare: warning: %s\n", vr.warn[i]);
    if (vr.out[0])
        printf("%s\n", vr.out);
    print_table(&m, tp);
    metric_split split;
    if (twin && compare_split(&in, &md, t, tp, twin, r, ref_ch, force, &split, &err) != 0) {
        image_destroy(t);
        image_destroy(r);
        return cli_fail(&err);
    }
    rc = write_outputs(&in, &md, &m, twin ? &split : NULL, tp, rp, force, heat, band, json);
    image_destroy(t);
    image_destroy(r);
    return rc;
}
