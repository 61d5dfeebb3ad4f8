/* The camera path reader (render --path, reference --path) on arbitrary
 * text, and every frame of what it accepts. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "camera_path.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    if (!text)
        return 0;
    cJSON *o = cJSON_Parse(text);
    camera_path p;
    ao_error err = {0};
    if (o && camera_path_read(o, "fuzz.json", "path", &p, &err) == 0) {
        /* Every frame's pose is finite, its size the one asked for. */
        for (int k = 0; !p.gltf && k < p.frames; k++) {
            scene_camera_desc d;
            camera_path_frame(&p, k, 64, 36, &d);
            for (int a = 0; a < 3; a++)
                if (!isfinite(d.look_from[a]) || !isfinite(d.look_at[a]) || !isfinite(d.up[a]))
                    __builtin_trap();
            if (!(d.yfov_deg > 0) || d.width != 64 || d.height != 36)
                __builtin_trap();
        }
    } else if (o && (!err.code || !err.msg[0] || strchr(err.msg, '\n'))) {
        __builtin_trap();
    }
    cJSON_Delete(o);
    free(text);
    return 0;
}
