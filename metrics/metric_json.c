/* The JSON form of a metric_result (keys documented in metrics/README.md)
 * and the heatmap as a PNG: shared by compare, sweep and report. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image.h"
#include "jsonout.h"
#include "metric.h"

void metric_result_to_json(const metric_result *m, cJSON *o)
{
#define PUT(name, csv, dir, domain, noise, value) jsonout_number(o, #name, (value));
    METRIC_FIELDS(PUT)
#undef PUT
    cJSON *ex = cJSON_AddObjectToObject(o, "excluded_pixels");
    cJSON_AddNumberToObject(ex, "total", (double)m->excluded_pixels);
    cJSON_AddNumberToObject(ex, "background", (double)m->excluded_background);
    cJSON_AddNumberToObject(ex, "edges", (double)m->excluded_edges);
    cJSON_AddNumberToObject(ex, "nonfinite", (double)m->excluded_nonfinite);
}

int metric_is_field(const char *name)
{
#define IS(n, csv, dir, domain, noise, value) if (strcmp(name, #n) == 0) return 1;
    METRIC_FIELDS(IS)
#undef IS
    return 0;
}

metric_direction metric_direction_of(const char *name)
{
#define DIR(n, csv, dir, domain, noise, value) if (strcmp(name, #n) == 0) return dir;
    METRIC_FIELDS(DIR)
#undef DIR
    return METRIC_NONE;
}

int metric_domain_of(const char *name)
{
#define DOMAIN(n, csv, dir, domain, noise, value) if (strcmp(name, #n) == 0) return domain;
    METRIC_FIELDS(DOMAIN)
#undef DOMAIN
    return -1;
}

int metric_noise_of(const char *name)
{
#define NOISE(n, csv, dir, domain, noise, value) if (strcmp(name, #n) == 0) return noise;
    METRIC_FIELDS(NOISE)
#undef NOISE
    return -1;
}

metric_images metric_images_of(const image *test, const char *test_channel, const image *ref,
                               const char *ref_channel)
{
    const char *rc = ref_channel ? ref_channel : "ao";
    char se[IMAGE_NAME_MAX + 8] = "";
    if (strncmp(rc, "ao", 2) == 0)
        snprintf(se, sizeof se, "stderr%s", rc + 2);
    metric_images in = {.width = test->width, .height = test->height,
                        .test = image_channel(test, test_channel ? test_channel : "ao"),
                        .ref = image_channel(ref, rc),
                        .test_mask = image_channel(test, "mask"),
                        .ref_mask = image_channel(ref, "mask"),
                        .test_depth = image_channel(test, "depth"),
                        .ref_depth = image_channel(ref, "depth"),
                        .ref_stderr = se[0] ? image_channel(ref, se) : NULL};
    if (test->width != ref->width || test->height != ref->height)
        in.test = in.ref = NULL;
    return in;
}

int metric_write_heatmap(const metric_images *in, double range, const char *path, ao_error *err)
{
    size_t n = (size_t)in->width * in->height;
    unsigned char *valid = malloc(n), *rgb = malloc(n * 3 + (size_t)in->width * 12 * 3);
    int rc = -1;
    if (!valid || !rgb) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
    } else {
        for (size_t i = 0; i < n; i++)
            valid[i] = (!in->test_mask || in->test_mask[i] > 0.5f) &&
                       (!in->ref_mask || in->ref_mask[i] > 0.5f) && isfinite(in->test[i]) &&
                       isfinite(in->ref[i]);
        metric_heatmap(in, valid, range, rgb);
        rc = image_write_png_rgb8(rgb, in->width, in->height + 12, path, err);
    }
    free(valid);
    free(rgb);
    return rc;
}

int metric_write_banding_map(const metric_images *in, const metric_desc *desc, const char *path,
                             ao_error *err)
{
    int w = in->width, h = in->height;
    size_t n = (size_t)w * h;
    unsigned char *valid = malloc(n), *rgb = malloc(n * 3);
    float *mt = malloc(n * sizeof *mt), *mr = malloc(n * sizeof *mr);
    int rc = -1;
    if (!valid || !rgb || !mt || !mr || metric_valid_map(in, desc, valid) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
    } else {
        metric_banding_map(in->test, in->ref, valid, w, h, mt, mr);
        for (size_t i = 0; i < n; i++) {
            unsigned char *o = &rgb[i * 3];
            if (!valid[i]) {
                o[0] = o[1] = o[2] = 96;
                continue;
            }
            /* An edge of a 1/20 step (one sample of the default kernel)
             * at full contrast is 2.5: opaque from there. */
            double g = 80 + 150 * fmin(1, fmax(0, in->test[i]));
            double at = mt[i] > 0 ? fmin(1, 0.35 + sqrt(mt[i] / 2.5)) : 0;
            double ar = mr[i] > 0 ? fmin(1, 0.35 + sqrt(mr[i] / 2.5)) : 0;
            double r = g, gg = g, b = g;
            r = r * (1 - at) + 230 * at, gg = gg * (1 - at) + 30 * at, b = b * (1 - at) + 30 * at;
            r = r * (1 - ar) + 30 * ar, gg = gg * (1 - ar) + 80 * ar, b = b * (1 - ar) + 230 * ar;
            o[0] = (unsigned char)(r + 0.5), o[1] = (unsigned char)(gg + 0.5), o[2] = (unsigned char)(b + 0.5);
        }
        rc = image_write_png_rgb8(rgb, w, h, path, err);
    }
    free(valid), free(rgb), free(mt), free(mr);
    return rc;
}
