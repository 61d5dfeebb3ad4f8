/* The gate-file reader on arbitrary bytes. */
#include <string.h>

#include "fuzz_util.h"
#include "gate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_input(data, size, "gate.json");
    ao_error err = {0};
    if (gate_check_file(path, &err) != 0 && (!err.code || !err.msg[0] || strchr(err.msg, '\n')))
        __builtin_trap();
    return 0;
}
