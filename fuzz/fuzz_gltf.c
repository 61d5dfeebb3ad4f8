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
    scene_load_desc ld = {.normals = 1, .materials = 1};
    scene *s = scene_load(path, &ld, &err);
    if (s) {
        camera cam;
        scene_camera_desc cd = {.width = 16, .height = 9};
        scene_make_camera(s, &cd, &cam, NULL, &err);
        scene_destroy(s);
    } else if (!err.code || !err.msg[0] || strchr(err.msg, '\n')) {
        __builtin_trap(); /* a failure must say why, in one line */
    }
    return 0;
}
