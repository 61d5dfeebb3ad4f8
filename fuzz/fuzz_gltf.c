/* The glTF loader (schema check, then tinygltf) on arbitrary bytes, as
 * .gltf text or .glb binary: it must return a scene or an error, nothing
 * else. */
#include <string.h>

#include "fuzz_util.h"
#include "scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_input(data, size, "input.gltf");
    ao_error err = {0};
    /* The input's folder links to the bundled scenes' buffers (outside it):
     * allowed here, so that the seeds load; the refusal has its own test. */
    scene_load_desc ld = {.normals = 1, .materials = 1, .allow_outside = 1};
    scene *s = scene_load(path, &ld, &err);
    if (s) {
        camera cam;
        scene_camera_desc cd = {.width = 16, .height = 9};
        scene_make_camera(s, &cd, &cam, NULL, &err);
        /* Masks: every masked triangle sampled inside and at its corners
         * (texture coordinates may be anything the file says). */
        for (uint32_t t = 0; t < s->triangle_count && t < 4096; t++) {
            static const float b[4][2] = {{0.25f, 0.25f}, {0, 0}, {1, 0}, {0, 1}};
            for (int k = 0; k < 4; k++)
                (void)scene_mask_keeps(s, t, b[k][0], b[k][1]);
        }
        scene_destroy(s);
    } else if (!err.code || !err.msg[0] || strchr(err.msg, '\n')) {
        __builtin_trap(); /* a failure must say why, in one line */
    }
    return 0;
}
