/* The .pipe parser and the culling on arbitrary text. */
#include <stdlib.h>
#include <string.h>

#include "fuzz_util.h"
#include "ssao_pipe.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    if (!text)
        return 0;
    ssao_pipe p;
    ao_error err = {0};
    if (ssao_pipe_parse(text, "fuzz.pipe", &p, &err) == 0) {
        int keep[PIPE_MAX_PASSES];
        for (int i = 0; i < p.pass_count; i++) {
            const char *wanted[1] = {p.passes[i].output};
            ao_error e2 = {0};
            ssao_pipe_cull(&p, wanted, 1, keep, &e2);
            ssao_pipe_producer(&p, p.passes[i].output);
        }
        if (p.pass_count > 0)
            ssao_pipe_bypass(&p, p.pass_count - 1);
    } else if (!err.code || !err.msg[0] || strchr(err.msg, '\n')) {
        __builtin_trap();
    }
    free(text);
    return 0;
}
