#include "jsonout.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"

cJSON *jsonout_number(cJSON *obj, const char *name, double v)
{
    if (!isfinite(v))
        return cJSON_AddNullToObject(obj, name);
    return cJSON_AddNumberToObject(obj, name, v);
}

int jsonout_write(const cJSON *root, const char *path, ao_error *err)
{
    char *text = cJSON_Print(root);
    if (!text) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
        return -1;
    }
    size_t n = strlen(text);
    text[n] = '\n'; /* cJSON's buffer ends in NUL; reuse it for the newline */
    int rc = fs_write_atomic(path, text, n + 1, err);
    free(text);
    return rc;
}

cJSON *jsonout_read(const char *path, ao_error *err)
{
    size_t size = 0;
    char *text = fs_read_all(path, &size, err);
    if (!text)
        return NULL;
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, size, &end, 0);
    if (!root) {
        long at = end ? (long)(end - text) : 0;
        ao_error_set(err, AO_ERR_INPUT, "%s: not valid JSON (near byte %ld)", path, at);
    }
    free(text);
    return root;
}
