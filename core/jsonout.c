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

cJSON *jsonout_read(const char *path, size_t max, ao_error *err)
{
    size_t size = 0;
    char *text = fs_read_all(path, max, &size, err);
    if (!text)
        return NULL;
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, size, &end, 0);
    if (!root) {
        long at = end ? (long)(end - text) : 0;
        ao_error_set(err, AO_ERR_INPUT, "%s: not valid JSON (near byte %ld)", path, at);
    } else {
        /* One document and nothing after it: a second one glued on (two
         * writers, a concatenation) is not silently dropped. */
        while (end < text + size && strchr(" \t\r\n", *end))
            end++;
        if (end < text + size) {
            ao_error_set(err, AO_ERR_INPUT, "%s: text after the JSON document (byte %ld)", path,
                         (long)(end - text));
            cJSON_Delete(root);
            root = NULL;
        }
    }
    free(text);
    return root;
}

int jsonout_check_keys(const cJSON *obj, const char *const *allowed, const char *file,
                       const char *where, ao_error *err)
{
    if (!cJSON_IsObject(obj)) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected an object", file, where);
        return 0;
    }
    int ok = 1;
    for (const cJSON *c = obj->child; c; c = c->next) {
        int known = 0;
        for (int i = 0; allowed[i] && !known; i++)
            known = strcmp(c->string, allowed[i]) == 0;
        if (!known) {
            ao_error_add(err, AO_ERR_INPUT, "%s: %s%s%s: unknown key", file, where,
                         where[0] ? "." : "", c->string);
            ok = 0;
        }
    }
    return ok;
}

int jsonout_get_number(const cJSON *v, double lo, double hi, int integer, const char *file,
                       const char *where, double *out, ao_error *err)
{
    if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected a number", file, where);
        return 0;
    }
    double x = v->valuedouble;
    if (x < lo || x > hi || (integer && x != floor(x))) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s: %g is not %s in [%g, %g]", file, where, x,
                     integer ? "an integer" : "a number", lo, hi);
        return 0;
    }
    *out = x;
    return 1;
}

double jsonout_num(const cJSON *obj, const char *name)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, name);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

const char *jsonout_str(const cJSON *obj, const char *name)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, name);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}
