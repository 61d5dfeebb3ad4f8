#include "image.h"
#include "meta_keys.h"

#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "fsutil.h"

int image_check_size(const char *path, int64_t width, int64_t height, ao_error *err)
{
    if (width >= 1 && height >= 1 && width <= IMAGE_MAX_SIDE && height <= IMAGE_MAX_SIDE)
        return 0;
    ao_error_set(err, AO_ERR_INPUT, "%s: image size %lldx%lld is outside 1..%d on a side", path,
                 (long long)width, (long long)height, IMAGE_MAX_SIDE);
    return -1;
}

int image_check_budget(const char *path, int64_t width, int64_t height, int channels,
                       ao_error *err)
{
    uint64_t bytes = (uint64_t)width * (uint64_t)height * (uint64_t)(channels > 0 ? channels : 1) * 4;
    if (bytes <= IMAGE_MAX_BYTES)
        return 0;
    ao_error_set(err, AO_ERR_INPUT, "%s: %lldx%lld with %d channels would take %llu MiB to "
                 "decode, over the limit of %llu MiB", path, (long long)width, (long long)height,
                 channels, (unsigned long long)(bytes >> 20),
                 (unsigned long long)(IMAGE_MAX_BYTES >> 20));
    return -1;
}

void image_pixels_hash(const image *img, char out[17])
{
    /* The channels in name order (a file's order is its writer's): an
     * insertion sort of at most IMAGE_MAX_CHANNELS. */
    int order[IMAGE_MAX_CHANNELS];
    for (int c = 0; c < img->channel_count; c++) {
        int k = c;
        for (; k > 0 && strcmp(img->names[order[k - 1]], img->names[c]) > 0; k--)
            order[k] = order[k - 1];
        order[k] = c;
    }
    uint64_t h = 1469598103934665603ull;
    size_t n = (size_t)img->width * img->height * sizeof(float);
    for (int k = 0; k < img->channel_count; k++) {
        const unsigned char *name = (const unsigned char *)img->names[order[k]];
        for (size_t i = 0; i <= strlen((const char *)name); i++)
            h = (h ^ name[i]) * 1099511628211ull;
        const unsigned char *px = (const unsigned char *)img->channels[order[k]];
        for (size_t i = 0; i < n; i++)
            h = (h ^ px[i]) * 1099511628211ull;
    }
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

image *image_create(int width, int height, ao_error *err)
{
    if (image_check_size("image", width, height, err) != 0)
        return NULL;
    image *img = calloc(1, sizeof *img);
    if (!img) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    img->width = width;
    img->height = height;
    return img;
}

void image_destroy(image *img)
{
    if (!img)
        return;
    for (int i = 0; i < img->channel_count; i++)
        free(img->channels[i]);
    for (int i = 0; i < img->meta_count; i++)
        free(img->meta[i].value);
    free(img);
}

float *image_channel(const image *img, const char *name)
{
    for (int i = 0; i < img->channel_count; i++)
        if (strcmp(img->names[i], name) == 0)
            return img->channels[i];
    return NULL;
}

int image_remove_channel(image *img, const char *name)
{
    for (int i = 0; i < img->channel_count; i++)
        if (strcmp(img->names[i], name) == 0) {
            free(img->channels[i]);
            for (int j = i + 1; j < img->channel_count; j++) {
                img->channels[j - 1] = img->channels[j];
                memcpy(img->names[j - 1], img->names[j], IMAGE_NAME_MAX);
            }
            img->channel_count--;
            return 0;
        }
    return -1;
}

float *image_add_channel(image *img, const char *name, float fill)
{
    float *have = image_channel(img, name);
    if (have)
        return have;
    if (img->channel_count == IMAGE_MAX_CHANNELS || strlen(name) >= IMAGE_NAME_MAX)
        return NULL;
    size_t n = (size_t)img->width * img->height;
    float *data = malloc(n * sizeof *data);
    if (!data)
        return NULL;
    for (size_t i = 0; i < n; i++)
        data[i] = fill;
    snprintf(img->names[img->channel_count], IMAGE_NAME_MAX, "%s", name);
    img->channels[img->channel_count++] = data;
    return data;
}

void image_set_meta(image *img, const char *key, const char *value)
{
    for (int i = 0; i < img->meta_count; i++)
        if (strcmp(img->meta[i].key, key) == 0) {
            char *copy = strdup(value);
            if (copy) {
                free(img->meta[i].value);
                img->meta[i].value = copy;
            }
            return;
        }
    if (img->meta_count == IMAGE_MAX_META || strlen(key) >= IMAGE_NAME_MAX)
        return;
    char *copy = strdup(value);
    if (!copy)
        return;
    image_meta *m = &img->meta[img->meta_count++];
    snprintf(m->key, sizeof m->key, "%s", key);
    m->value = copy;
}

void image_set_metaf(image *img, const char *key, const char *fmt, ...)
{
    char buf[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    image_set_meta(img, key, buf);
}

float image_srgb_to_linear(float v)
{
    return v <= 0.04045f ? v / 12.92f : powf((v + 0.055f) / 1.055f, 2.4f);
}

const char *image_get_meta(const image *img, const char *key)
{
    for (int i = 0; i < img->meta_count; i++)
        if (strcmp(img->meta[i].key, key) == 0)
            return img->meta[i].value;
    return NULL;
}

static unsigned char to_u8(float v)
{
    if (!(v > 0.0f)) /* NaN -> 0 */
        return 0;
    if (v >= 1.0f)
        return 255;
    return (unsigned char)(v * 255.0f + 0.5f);
}

int image_write_png(const image *img, const char *const *names, int count,
                    const char *path, ao_error *err)
{
    if (count != 1 && count != 3 && count != 4) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: PNG takes 1, 3 or 4 channels", path);
        return -1;
    }
    const float *src[4];
    for (int c = 0; c < count; c++) {
        src[c] = image_channel(img, names[c]);
        if (!src[c]) {
            ao_error_set(err, AO_ERR_INPUT, "%s: no channel '%s' to write", path, names[c]);
            return -1;
        }
    }
    size_t n = (size_t)img->width * img->height;
    /* Grey is written as RGB, as it always was; RGBA as it is. */
    int out = count == 4 ? 4 : 3;
    unsigned char *rgb = malloc(n * out);
    if (!rgb) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < out; c++)
            rgb[i * out + c] = to_u8(src[count == 1 ? 0 : c][i]);
    int rc = image_write_png8(rgb, img->width, img->height, out, path, err);
    free(rgb);
    return rc;
}

void image_record_reproduce(image *img, const char *cmd, const char *scene_path)
{
    char abs[PATH_MAX], quoted[4200];
    esc_shell(quoted, sizeof quoted, realpath(scene_path, abs) ? abs : scene_path);
    const char *cam = image_get_meta(img, META_CAMERA_FLAGS);
    const char *set = image_get_meta(img, META_SETTINGS_FLAGS);
    /* A frame blended with the frames before it has no command of its own. */
    const char *acc = image_get_meta(img, "ssaoval.accumulated");
    if (acc && strcmp(acc, "first frame") != 0)
        image_set_meta(img, META_REPRODUCE, "none alone: an accumulated frame, made from the frames before it "
                                            "(render --path again)");
    else
        image_set_metaf(img, META_REPRODUCE, "ssaoval %s %s %s %s", cmd, quoted, cam ? cam : "",
                        set ? set : "");
}
