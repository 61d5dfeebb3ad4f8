/* EXR reading and writing through the OpenEXR C API (OpenEXRCore). */
#include <errno.h>
#include <openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "image.h"

/* The library reports details through a callback; keep the last message per
 * thread so the error names what OpenEXR said. */
static _Thread_local char exr_last_msg[256];

static void exr_on_error(exr_const_context_t ctx, exr_result_t code, const char *msg)
{
    (void)ctx;
    snprintf(exr_last_msg, sizeof exr_last_msg, "%s (%s)", msg ? msg : "",
             exr_get_default_error_message(code));
}

static int exr_fail(ao_error *err, int code, const char *path, const char *what, exr_result_t rv)
{
    ao_error_set(err, code, "%s: %s: %s", path, what,
                 exr_last_msg[0] ? exr_last_msg : exr_get_default_error_message(rv));
    return -1;
}

/* The EXR is written through the descriptor fs_create_temp made (never by
 * name, which a link could redirect). */
static int64_t exr_write_fd(exr_const_context_t ctx, void *user, const void *buf, uint64_t sz,
                            uint64_t offset, exr_stream_error_func_ptr_t error_cb)
{
    int fd = *(const int *)user;
    const char *p = buf;
    uint64_t done = 0;
    while (done < sz) {
        ssize_t w = pwrite(fd, p + done, (size_t)(sz - done), (off_t)(offset + done));
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            error_cb(ctx, EXR_ERR_WRITE_IO, "%s", w < 0 ? strerror(errno) : "no space left");
            return -1;
        }
        done += (uint64_t)w;
    }
    return (int64_t)done;
}

int image_write_exr(const image *img, const char *path, ao_error *err)
{
    if (fs_check_ending(path, ".exr", "EXR", err) != 0 || fs_check_writable(path, err) != 0)
        return -1;
    char tmp[4096];
    int fd = fs_create_temp(path, tmp, sizeof tmp, err);
    if (fd < 0)
        return -1;
    exr_last_msg[0] = '\0';
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_on_error;
    init.user_data = &fd;
    init.write_fn = exr_write_fd;
    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_write(&ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        close(fd);
        unlink(tmp);
        return exr_fail(err, AO_ERR_INTERNAL, path, "cannot write", rv);
    }

    int part = 0, ok = 1;
    ok &= exr_add_part(ctx, "ssaoval", EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS;
    ok &= exr_initialize_required_attr_simple(ctx, part, img->width, img->height,
                                              EXR_COMPRESSION_ZIP) == EXR_ERR_SUCCESS;
    /* zlib's fastest level: a sweep writes hundreds of these, and level 6
     * took a tenth of a warm main job for files a few percent smaller. */
    ok &= exr_set_zip_compression_level(ctx, part, 1) == EXR_ERR_SUCCESS;
    for (int c = 0; ok && c < img->channel_count; c++)
        ok &= exr_add_channel(ctx, part, img->names[c], EXR_PIXEL_FLOAT,
                              EXR_PERCEPTUALLY_LINEAR, 1, 1) == EXR_ERR_SUCCESS;
    for (int m = 0; ok && m < img->meta_count; m++)
        ok &= exr_attr_set_string(ctx, part, img->meta[m].key, img->meta[m].value) ==
              EXR_ERR_SUCCESS;
    ok &= exr_write_header(ctx) == EXR_ERR_SUCCESS;

    int32_t lines = 1;
    ok &= exr_get_scanlines_per_chunk(ctx, part, &lines) == EXR_ERR_SUCCESS;
    exr_encode_pipeline_t enc;
    memset(&enc, 0, sizeof enc);
    int started = 0;
    for (int y = 0; ok && y < img->height; y += lines) {
        exr_chunk_info_t cinfo;
        ok &= exr_write_scanline_chunk_info(ctx, part, y, &cinfo) == EXR_ERR_SUCCESS;
        if (!ok)
            break;
        if (!started)
            ok &= exr_encoding_initialize(ctx, part, &cinfo, &enc) == EXR_ERR_SUCCESS;
        else
            ok &= exr_encoding_update(ctx, part, &cinfo, &enc) == EXR_ERR_SUCCESS;
        /* The file's channels are sorted by name: match them by name. */
        for (int c = 0; ok && c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            const float *src = image_channel(img, ch->channel_name);
            ch->encode_from_ptr = (const uint8_t *)(src + (size_t)y * img->width);
            ch->user_pixel_stride = sizeof(float);
            ch->user_line_stride = (int32_t)(sizeof(float) * img->width);
            ch->user_bytes_per_element = sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (ok && !started)
            ok &= exr_encoding_choose_default_routines(ctx, part, &enc) == EXR_ERR_SUCCESS;
        started = 1;
        ok &= exr_encoding_run(ctx, part, &enc) == EXR_ERR_SUCCESS;
    }
    if (started)
        exr_encoding_destroy(ctx, &enc);
    rv = exr_finish(&ctx);
    int closed = close(fd) == 0;
    if (!ok || rv != EXR_ERR_SUCCESS || !closed) {
        unlink(tmp);
        return exr_fail(err, AO_ERR_INTERNAL, path, "EXR write failed", rv);
    }
    return fs_commit(tmp, path, err);
}

image *image_read_exr(const char *path, ao_error *err);
int image_read_info_exr(const char *path, int *width, int *height, int *channels, ao_error *err);

/* Opens path for reading, its sides refused in the header past
 * IMAGE_MAX_SIDE, before any pixel memory is taken; NULL with err set. */
static exr_context_t exr_open(const char *path, ao_error *err)
{
    exr_last_msg[0] = '\0';
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_on_error;
    init.max_image_width = init.max_image_height = IMAGE_MAX_SIDE;
    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_read(&ctx, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        exr_fail(err, AO_ERR_INPUT, path, "not a readable EXR", rv);
        return NULL;
    }
    return ctx;
}

int image_read_info_exr(const char *path, int *width, int *height, int *channels, ao_error *err)
{
    exr_context_t ctx = exr_open(path, err);
    if (!ctx)
        return -1;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chlist = NULL;
    int rc = 0;
    if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS ||
        exr_get_channels(ctx, 0, &chlist) != EXR_ERR_SUCCESS) {
        exr_fail(err, AO_ERR_INPUT, path, "bad EXR header", EXR_ERR_FILE_BAD_HEADER);
        rc = -1;
    } else {
        *width = dw.max.x - dw.min.x + 1, *height = dw.max.y - dw.min.y + 1;
        *channels = chlist->num_channels;
    }
    exr_finish(&ctx);
    return rc;
}

image *image_read_exr(const char *path, ao_error *err)
{
    if (fs_check_regular(path, FS_MAX_SCENE_FILE, err) != 0)
        return NULL;
    exr_context_t ctx = exr_open(path, err);
    if (!ctx)
        return NULL;
    image *img = NULL;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chlist = NULL;
    exr_storage_t storage;
    if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS ||
        exr_get_channels(ctx, 0, &chlist) != EXR_ERR_SUCCESS ||
        exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS) {
        exr_fail(err, AO_ERR_INPUT, path, "bad EXR header", EXR_ERR_FILE_BAD_HEADER);
        goto done;
    }
    if (storage != EXR_STORAGE_SCANLINE) {
        ao_error_set(err, AO_ERR_INPUT, "%s: only scanline EXR files are read", path);
        goto done;
    }
    if (image_check_size(path, (int64_t)dw.max.x - dw.min.x + 1,
                         (int64_t)dw.max.y - dw.min.y + 1, err) != 0 ||
        image_check_budget(path, (int64_t)dw.max.x - dw.min.x + 1, (int64_t)dw.max.y - dw.min.y + 1,
                           chlist->num_channels, err) != 0)
        goto done;
    img = image_create(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1, err);
    if (!img)
        goto done;
    for (int c = 0; c < chlist->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &chlist->entries[c];
        if (e->x_sampling != 1 || e->y_sampling != 1) {
            ao_error_set(err, AO_ERR_INPUT, "%s: channel '%s' is subsampled", path, e->name.str);
            goto fail;
        }
        if (!image_add_channel(img, e->name.str, 0.0f)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: too many channels", path);
            goto fail;
        }
    }
    int32_t count = 0;
    exr_get_attribute_count(ctx, 0, &count);
    for (int32_t i = 0; i < count; i++) {
        const exr_attribute_t *attr = NULL;
        if (exr_get_attribute_by_index(ctx, 0, EXR_ATTR_LIST_FILE_ORDER, i, &attr) ==
                EXR_ERR_SUCCESS &&
            attr->type == EXR_ATTR_STRING && attr->string && attr->string->str &&
            /* "type" and "name" describe the file's parts, not the image:
             * writing them back as metadata is an error in OpenEXR. */
            strcmp(attr->name, "type") != 0 && strcmp(attr->name, "name") != 0) {
            char *v = malloc((size_t)attr->string->length + 1);
            if (!v)
                continue;
            memcpy(v, attr->string->str, (size_t)attr->string->length);
            v[attr->string->length] = '\0';
            image_set_meta(img, attr->name, v);
            free(v);
        }
    }
    int32_t lines = 1;
    exr_get_scanlines_per_chunk(ctx, 0, &lines);
    exr_decode_pipeline_t dec;
    memset(&dec, 0, sizeof dec);
    int started = 0, ok = 1;
    for (int y = dw.min.y; ok && y <= dw.max.y; y += lines) {
        exr_chunk_info_t cinfo;
        ok &= exr_read_scanline_chunk_info(ctx, 0, y, &cinfo) == EXR_ERR_SUCCESS;
        if (!ok)
            break;
        if (!started)
            ok &= exr_decoding_initialize(ctx, 0, &cinfo, &dec) == EXR_ERR_SUCCESS;
        else
            ok &= exr_decoding_update(ctx, 0, &cinfo, &dec) == EXR_ERR_SUCCESS;
        for (int c = 0; ok && c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            float *dst = image_channel(img, ch->channel_name);
            ch->decode_to_ptr = (uint8_t *)(dst + (size_t)(cinfo.start_y - dw.min.y) * img->width);
            ch->user_pixel_stride = sizeof(float);
            ch->user_line_stride = (int32_t)(sizeof(float) * img->width);
            ch->user_bytes_per_element = sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (ok && !started)
            ok &= exr_decoding_choose_default_routines(ctx, 0, &dec) == EXR_ERR_SUCCESS;
        started = 1;
        ok &= exr_decoding_run(ctx, 0, &dec) == EXR_ERR_SUCCESS;
    }
    if (started)
        exr_decoding_destroy(ctx, &dec);
    if (!ok) {
        exr_fail(err, AO_ERR_INPUT, path, "corrupt EXR data", EXR_ERR_CORRUPT_CHUNK);
        goto fail;
    }
    goto done;
fail:
    image_destroy(img);
    img = NULL;
done:
    exr_finish(&ctx);
    return img;
}
