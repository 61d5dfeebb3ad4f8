/* The sweep-file reader and expander on arbitrary bytes (scenes named
 * corner.gltf, room.gltf and open_plane.gltf resolve to the bundled ones). */
#include <string.h>

#include "fuzz_util.h"
#include "sweep.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_input(data, size, "sweep.json");
    ao_error err = {0};
    sweep_plan *p = sweep_load(path, &err);
    if (p)
        sweep_plan_destroy(p);
    else if (!err.code || !err.msg[0] || strchr(err.msg, '\n'))
        __builtin_trap();
    return 0;
}
