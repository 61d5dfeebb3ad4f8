// PNG (and any other non-EXR format) through OpenImageIO, behind image.h.
// The only file of the suite that includes OpenImageIO.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

extern "C" {
#include "fsutil.h"
#include "image.h"
image *image_read_exr(const char *path, ao_error *err);
int image_read_info_exr(const char *path, int *width, int *height, int *channels, ao_error *err);
}

using namespace OIIO;

extern "C" int image_write_png_rgb8(const unsigned char *rgb, int width, int height,
                                    const char *path, ao_error *err)
{
    return image_write_png8(rgb, width, height, 3, path, err);
}

extern "C" int image_write_png8(const unsigned char *rgb, int width, int height, int channels,
                                const char *path, ao_error *err)
{
    if (fs_check_ending(path, ".png", "PNG", err) != 0 || fs_check_writable(path, err) != 0)
        return -1;
    // Encoded in memory, then written as any other file is (fs_write_atomic:
    // a temporary file created exclusively, never through a link, renamed).
    auto out = ImageOutput::create("png");
    if (!out) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: OpenImageIO has no PNG writer", path);
        return -1;
    }
    Filesystem::IOVecOutput mem;
    ImageSpec spec(width, height, channels, TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "linear");
    spec.attribute("Software", "ssaoval (8-bit, value = round(255 * v), no transfer curve)");
    // zlib's fastest level: the page's and the points' PNGs were most of a
    // report's time at OpenImageIO's default (6), for files a few % smaller.
    spec.attribute("png:compressionLevel", 1);
    bool ok = out->set_ioproxy(&mem) && out->open("image.png", spec) &&
              out->write_image(TypeDesc::UINT8, rgb) && out->close();
    if (!ok) {
        std::string msg = out->geterror();
        ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot encode PNG: %s", path, msg.c_str());
        return -1;
    }
    return fs_write_atomic(path, mem.buffer().data(), mem.buffer().size(), err);
}

extern "C" int image_write_gif(const unsigned char *const *frames, int count, int width, int height, int fps,
                               const char *path, ao_error *err)
{
    if (fs_check_ending(path, ".gif", "GIF", err) != 0 || fs_check_writable(path, err) != 0)
        return -1;
    auto out = ImageOutput::create("gif");
    if (!out || !out->supports("multiimage") || !out->supports("ioproxy")) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: OpenImageIO has no animated GIF writer", path);
        return -1;
    }
    // Encoded in memory, then written atomically, as the PNGs are.
    Filesystem::IOVecOutput mem;
    ImageSpec spec(width, height, 3, TypeDesc::UINT8);
    spec.attribute("FramesPerSecond", TypeRational, std::vector<int>{fps, 1}.data());
    spec.attribute("oiio:Movie", 1);
    spec.attribute("oiio:LoopCount", 0);
    std::vector<ImageSpec> specs(count > 0 ? count : 1, spec);
    bool ok = count > 0 && out->set_ioproxy(&mem) && out->open("frames.gif", count, specs.data());
    for (int k = 0; ok && k < count; k++)
        ok = (k == 0 || out->open("frames.gif", spec, ImageOutput::AppendSubimage)) &&
             out->write_image(TypeDesc::UINT8, frames[k]);
    ok = ok && out->close();
    if (!ok) {
        std::string msg = out->geterror();
        ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot encode GIF: %s", path, msg.c_str());
        return -1;
    }
    return fs_write_atomic(path, mem.buffer().data(), mem.buffer().size(), err);
}

static int is_exr(const char *path)
{
    unsigned char magic[4] = {0, 0, 0, 0};
    FILE *f = std::fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = std::fread(magic, 1, 4, f);
    std::fclose(f);
    return n == 4 && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

extern "C" int image_read_info(const char *path, int *width, int *height, int *channels,
                               ao_error *err)
{
    if (fs_check_regular(path, FS_MAX_SCENE_FILE, err) != 0)
        return -1;
    if (is_exr(path))
        return image_read_info_exr(path, width, height, channels, err) != 0 ||
                       image_check_size(path, *width, *height, err) != 0
                   ? -1 : 0;
    try {
        auto in = ImageInput::open(path);
        if (!in) {
            std::string msg = OIIO::geterror();
            ao_error_set(err, AO_ERR_INPUT, "%s: not a readable image: %s", path, msg.c_str());
            return -1;
        }
        *width = in->spec().width, *height = in->spec().height, *channels = in->spec().nchannels;
        in->close();
        return image_check_size(path, *width, *height, err);
    } catch (const std::bad_alloc &) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory reading its header", path);
        return -1;
    }
}

static image *read_oiio(const char *path, ao_error *err);

extern "C" image *image_read(const char *path, ao_error *err)
{
    if (fs_check_regular(path, FS_MAX_SCENE_FILE, err) != 0)
        return nullptr;
    if (is_exr(path))
        return image_read_exr(path, err);
    // Out of memory is said as such (exit 1), never an abort.
    try {
        return read_oiio(path, err);
    } catch (const std::bad_alloc &) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory decoding it", path);
        return nullptr;
    }
}

static image *read_oiio(const char *path, ao_error *err)
{

    auto in = ImageInput::open(path);
    if (!in) {
        std::string msg = OIIO::geterror();
        ao_error_set(err, AO_ERR_INPUT, "%s: not a readable image: %s", path, msg.c_str());
        return nullptr;
    }
    const ImageSpec &spec = in->spec();
    int w = spec.width, h = spec.height, nc = spec.nchannels;
    // The header's size, checked before the pixels are decoded.
    if (image_check_size(path, w, h, err) != 0)
        return nullptr;
    if (nc < 1 || nc > 16) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %d channels (1 to 16 are read)", path, nc);
        return nullptr;
    }
    // The decode buffer and the channels made from it (up to 5: R G B A Y).
    if (image_check_budget(path, w, h, nc + (nc < 4 ? nc : 4) + (nc >= 3), err) != 0)
        return nullptr;
    image *img = image_create(w, h, err);
    if (!img)
        return nullptr;
    std::vector<float> px((size_t)w * h * nc);
    if (!in->read_image(0, 0, 0, nc, TypeDesc::FLOAT, px.data())) {
        std::string msg = in->geterror();
        image_destroy(img);
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot read pixels: %s", path, msg.c_str());
        return nullptr;
    }
    // Grey files are named Y; RGB(A) files also get Y = mean of R, G, B.
    static const char *rgba[] = {"R", "G", "B", "A"};
    static const char *ya[] = {"Y", "A"};
    for (int c = 0; c < nc && c < 4; c++) {
        const char *name = nc <= 2 ? ya[c] : rgba[c];
        float *dst = image_add_channel(img, name, 0.0f);
        for (size_t i = 0; dst && i < (size_t)w * h; i++)
            dst[i] = px[i * nc + c];
    }
    if (nc >= 3) {
        float *y = image_add_channel(img, "Y", 0.0f);
        for (size_t i = 0; y && i < (size_t)w * h; i++)
            y[i] = (px[i * nc] + px[i * nc + 1] + px[i * nc + 2]) / 3.0f;
    }
    // What the file says its values are: 8-bit PNG and JPEG are sRGB-encoded
    // by convention unless they say otherwise (ssaoval's own PNGs say linear).
    std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    std::string sw = spec.get_string_attribute("Software");
    image_set_meta(img, "file.format", in->format_name());
    image_set_meta(img, "file.colorspace", cs.c_str());
    image_set_meta(img, "file.bits", spec.format.size() == 1 ? "8" : spec.format.size() == 2 ? "16" : "32");
    image_set_meta(img, "file.software", sw.c_str());
    in->close();
    return img;
}

extern "C" image *image_read_sized(const char *path, int width, int height, ao_error *err)
{
    int w = 0, h = 0, c = 0;
    if (image_read_info(path, &w, &h, &c, err) != 0)
        return nullptr;
    if (w != width || h != height) {
        ao_error_set(err, AO_ERR_INPUT, "%s: its size in its header is %dx%d, where a %dx%d image belongs", path,
                     w, h, width, height);
        return nullptr;
    }
    return image_read(path, err);
}
