/* image: a float image with named channels and string metadata.
 *
 * This is the interface between the renderers and the metrics: an AO image
 * is an image with (at least) a channel "ao" holding visibility, 1 =
 * unoccluded, 0 = fully occluded, and "mask" (1 = surface, 0 = background;
 * background pixels hold a defined value, never NaN).
 *
 * Storage is planar: image_channel() returns width*height floats, row 0 at
 * the top. One owner: image_create() / image_read() return an image that the
 * caller frees with image_destroy(); channel pointers live as long as it.
 *
 * I/O: EXR through the OpenEXR C API (32-bit float, ZIP, metadata as string
 * attributes); PNG through OpenImageIO (8-bit, value = round(255 * v) after
 * clamping to [0, 1], no transfer curve: the encoding is "linear").
 * Every write is atomic (temporary file, then rename).
 */
#ifndef IMAGE_H
#define IMAGE_H

#include <stdint.h>

#include "ao_error.h"

#define IMAGE_MAX_CHANNELS 48
/* The largest side of an image read or made, as --size allows: a file that
 * declares more is refused from its header, before it is decoded. */
#define IMAGE_MAX_SIDE 16384
#define IMAGE_MAX_META 96
#define IMAGE_NAME_MAX 64

typedef struct image_meta {
    char key[IMAGE_NAME_MAX];
    char *value; /* owned */
} image_meta;

typedef struct image {
    int width, height;
    int channel_count;
    char names[IMAGE_MAX_CHANNELS][IMAGE_NAME_MAX];
    float *channels[IMAGE_MAX_CHANNELS]; /* owned, width*height each */
    int meta_count;
    image_meta meta[IMAGE_MAX_META];
} image;

image *image_create(int width, int height, ao_error *err);
/* 0 when width x height is 1..IMAGE_MAX_SIDE on each side; else -1 with
 * err naming path (what a reader checks in a file's header). */
int image_check_size(const char *path, int64_t width, int64_t height, ao_error *err);
void image_destroy(image *img);

/* Adds a channel filled with `fill`; returns it, or the existing channel of
 * that name. NULL when the table is full or memory runs out. */
float *image_add_channel(image *img, const char *name, float fill);
float *image_channel(const image *img, const char *name);
/* Removes and frees a channel; returns 0, or -1 when there is none. */
int image_remove_channel(image *img, const char *name);

/* Metadata: set replaces an existing key. get returns NULL when absent. */
void image_set_meta(image *img, const char *key, const char *value);
void image_set_metaf(image *img, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
const char *image_get_meta(const image *img, const char *key);
/* Records ssaoval.reproduce: "ssaoval CMD SCENE CAMERA-FLAGS SETTINGS-FLAGS",
 * the command that makes img again (from its ssaoval.camera_flags and
 * ssaoval.settings_flags), the scene as an absolute path and every word
 * shell-quoted, so that it runs from any folder and runs nothing else
 * (ssaoval reproduce FILE.exr re-runs and checks it). A frame accumulated
 * from the frames before it (ssaoval.accumulated) records that it has no
 * command alone. */
void image_record_reproduce(image *img, const char *cmd, const char *scene_path);

/* EXR: every channel as 32-bit float, ZIP, metadata as string attributes. */
int image_write_exr(const image *img, const char *path, ao_error *err);

/* PNG of one channel (grey), three (RGB) or four (RGBA), 8 bits, linear. */
int image_write_png(const image *img, const char *const *channel_names, int count,
                    const char *path, ao_error *err);
/* PNG from interleaved 8-bit RGB (e.g. a heatmap). */
int image_write_png_rgb8(const unsigned char *rgb, int width, int height,
                         const char *path, ao_error *err);
/* PNG from interleaved 8-bit pixels of 1 to 4 channels (grey, grey+alpha,
 * RGB, RGBA). */
/* An animated GIF (atomically) of count frames of 8-bit RGB, looping, at
 * fps frames a second. */
int image_write_gif(const unsigned char *const *frames, int count, int width, int height, int fps,
                    const char *path, ao_error *err);
int image_write_png8(const unsigned char *px, int width, int height, int channels,
                     const char *path, ao_error *err);

/* An sRGB-encoded value in [0, 1] as linear light (the sRGB transfer
 * function's inverse): what a PNG's values mean unless it says linear. */
float image_srgb_to_linear(float v);

/* Reads an EXR (every channel, every string attribute) or a PNG (channels
 * R, G, B, A as the file has them, in [0, 1], plus Y = mean of R, G, B for
 * RGB files). Chosen by the file's magic number, not its name. */
image *image_read(const char *path, ao_error *err);
/* A checksum of every channel's pixels (FNV-1a 64 over the channels in
 * name order: their names and their floats' bytes), as 16 hex digits:
 * what a cache entry records beside its key, so that an entry whose pixels
 * were edited or corrupted, headers kept, is rendered again. */
void image_pixels_hash(const image *img, char out[17]);

/* The most memory an image read may decode into (README, "Bounded reads"):
 * width x height x channels x 4 bytes, checked in the header before any
 * pixel memory is taken. A file's sides alone are not a bound: 1 KB of
 * EXR may claim 48 channels of 16384 x 16384. */
#define IMAGE_MAX_BYTES ((uint64_t)2 << 30)
/* 0 when w x h x channels floats fit IMAGE_MAX_BYTES; else -1 with err
 * naming path and what it would take. */
int image_check_budget(const char *path, int64_t width, int64_t height, int channels,
                       ao_error *err);
/* A file's size and channel count from its header alone (nothing decoded):
 * what a reader of two images checks of both before decoding either. */
int image_read_info(const char *path, int *width, int *height, int *channels, ao_error *err);
/* image_read of a file that must be width x height: its header is checked
 * first, so a file that declares another size (a 16384x16384 header where
 * a 48x27 frame belongs) is refused before a pixel is decoded. */
image *image_read_sized(const char *path, int width, int height, ao_error *err);

#endif
