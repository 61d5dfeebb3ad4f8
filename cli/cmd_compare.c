/* ssaoval compare: error, banding and noise of an AO image against a reference. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "image.h"
#include "jsonout.h"
#include "metric.h"
#include "version.h"

static const char help[] =
    "usage: ssaoval compare TEST.exr|.png REF.exr|.png [--channel NAME] [--ref-channel NAME]\n"
    "                       [--edges exclude|include] [--allow-nonfinite] [--json OUT.json]\n"
    "                       [--heatmap OUT.png]\n"
    "Compares any AO image (visibility, 1 = unoccluded) with a reference of the same size.\n"
    "Channels default to 'ao' (EXR) or 'Y' (PNG); masks, depth and stderr are used when present.\n"
    "JSON keys and their definitions: metrics/README.md.\n";

/* The channel to compare: the one asked for, else "ao" (EXR) or "Y" (PNG). */
static const char *pick(const image *img, const char *want, const char *file, ao_error *err)
{
    const char *names[3] = {want, want ? NULL : "ao", want ? NULL : "Y"};
    for (int i = 0; i < 3; i++)
        if (names[i] && image_channel(img, names[i]))
            return names[i];
    ao_error_set(err, AO_ERR_INPUT, "%s: no channel '%s'", file, want ? want : "ao");
    return NULL;
}

int cmd_compare(int argc, char **argv)
{
    static const struct option opts[] = {{"channel", required_argument, 0, 'c'},
                                         {"ref-channel", required_argument, 0, 'r'},
                                         {"edges", required_argument, 0, 'e'},
                                         {"allow-nonfinite", no_argument, 0, 'n'},
                                         {"json", required_argument, 0, 'j'},
                                         {"heatmap", required_argument, 0, 'm'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    const char *tch = NULL, *rch = NULL, *json = NULL, *heat = NULL;
    metric_desc md = {0};
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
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
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_usage_error("compare", "unknown flag");
        }
    }
    if (optind != argc - 2)
        return cli_usage_error("compare", "expected TEST and REF images");
    const char *tp = argv[optind], *rp = argv[optind + 1];
    ao_error err = {0};
    image *t = image_read(tp, &err);
    image *r = t ? image_read(rp, &err) : NULL;
    int rc = CLI_OK;
    metric_images in = {0};
    if (t && r && (t->width != r->width || t->height != r->height)) {
        ao_error_set(&err, AO_ERR_INPUT, "%s: size %dx%d differs from %s (%dx%d)", tp, t->width, t->height,
                     rp, r->width, r->height);
    } else if (t && r) {
        const char *tc = pick(t, tch, tp, &err), *rc2 = pick(r, rch, rp, &err);
        if (tc && rc2)
            in = metric_images_of(t, tc, r, rc2);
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
    printf("pixels   %ld valid, %ld excluded (%ld background, %ld edges, %ld non-finite)\n", m.valid_pixels,
           m.excluded_pixels, m.excluded_background, m.excluded_edges, m.excluded_nonfinite);
    if (m.valid_pixels == 0)
        printf("error    none: no valid pixels to compare (the JSON has null)\n");
    else
        printf("error    mae %.5f  rmse %.5f  bias %+.5f  max %.4f  p95 %.4f  p99 %.4f\n", m.all.mae,
               m.all.rmse, m.all.bias, m.all.max_abs, m.all.p95_abs, m.all.p99_abs);
    printf("creases  rmse %.5f  bias %+.5f (%ld px)   open  rmse %.5f  bias %+.5f (%ld px)\n", m.crease.rmse,
           m.crease.bias, m.crease.pixels, m.open.rmse, m.open.bias, m.open.pixels);
    printf("quality  psnr %.2f dB  ssim %.4f  banding %.4f  noise %.5f  periodic %.5f\n", m.psnr, m.ssim,
           m.banding, m.noise, m.periodic_noise);
    if (!isnan(m.ref_noise))
        printf("ref      noise %.5f  rmse_corrected %.5f\n", m.ref_noise, m.rmse_corrected);
    if (json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "test", tp);
        cJSON_AddStringToObject(o, "ref", rp);
        cJSON_AddStringToObject(o, "version", SSAOVAL_VERSION);
        metric_result_to_json(&m, o);
        if (jsonout_write(o, json, &err) != 0)
            rc = cli_fail(&err);
        cJSON_Delete(o);
    }
    if (rc == CLI_OK && heat) {
        if (metric_write_heatmap(&in, m.all.max_abs, heat, &err) != 0)
            rc = cli_fail(&err);
        else
            printf("heatmap  %s: test - ref, blue -%.4f .. white 0 .. red +%.4f (bar along the bottom)\n",
                   heat, m.all.max_abs, m.all.max_abs);
    }
    image_destroy(t);
    image_destroy(r);
    return rc;
}
