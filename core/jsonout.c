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

cJSON *jsonout_add_number(cJSON *array, double v)
{
    cJSON *n = isfinite(v) ? cJSON_CreateNumber(v) : cJSON_CreateNull();
    cJSON_AddItemToArray(array, n);
    return n;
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

/* The most memory cJSON takes per byte of input (jsonout_read). */
#define JSON_PARSE_FACTOR 48

static int by_name(const void *a, const void *b)
{
    return strcmp((*(const cJSON *const *)a)->string, (*(const cJSON *const *)b)->string);
}

/* The first key that appears twice in one object, anywhere under node:
 * 1 with its place ("gates[0].max") in where, 0 when none, -1 when out
 * of memory. Parsers disagree on which of two keys wins (cJSON the first,
 * Python's json the last), so a file that has two is ambiguous: refused. */
static int find_duplicate(const cJSON *node, char *where, size_t size, size_t at)
{
    int n = 0, i = 0;
    for (const cJSON *c = node->child; c; c = c->next)
        n++;
    if (cJSON_IsObject(node) && n > 1) {
        const cJSON **kids = malloc((size_t)n * sizeof *kids);
        if (!kids)
            return -1;
        for (const cJSON *c = node->child; c; c = c->next)
            kids[i++] = c;
        qsort(kids, (size_t)n, sizeof *kids, by_name);
        const cJSON *dup = NULL;
        for (i = 1; i < n && !dup; i++)
            if (strcmp(kids[i - 1]->string, kids[i]->string) == 0)
                dup = kids[i];
        free(kids);
        if (dup) {
            snprintf(where + at, size - at, "%s%s", at ? "." : "", dup->string);
            return 1;
        }
    }
    i = 0;
    for (const cJSON *c = node->child; c; c = c->next, i++) {
        if (!cJSON_IsObject(c) && !cJSON_IsArray(c))
            continue;
        size_t len = at;
        if (cJSON_IsObject(node))
            len += (size_t)snprintf(where + at, size - at, "%s%s", at ? "." : "", c->string);
        else
            len += (size_t)snprintf(where + at, size - at, "[%d]", i);
        int r = find_duplicate(c, where, size, len < size ? len : size - 1);
        if (r)
            return r;
        where[at] = '\0';
    }
    return 0;
}

/* cJSON says NULL both for bad JSON and for memory it could not have: its
 * allocations are watched, so that the one is not reported as the other. */
static _Thread_local int json_out_of_memory;
static void *json_malloc(size_t n)
{
    void *p = malloc(n);
    json_out_of_memory |= !p;
    return p;
}

cJSON *jsonout_read(const char *path, size_t max, ao_error *err)
{
    static cJSON_Hooks hooks = {json_malloc, free};
    cJSON_InitHooks(&hooks);
    json_out_of_memory = 0;
    size_t size = 0;
    char *text = fs_read_all(path, max, &size, err);
    if (!text)
        return NULL;
    /* The parser's memory, not the file's size, is what runs out: cJSON
     * takes about 4 times a results.json's size, and up to 40 times for
     * a file of short numbers ([1,1,...]: a 64-byte item per 2 bytes),
     * measured. A large file whose worst case exceeds the machine is
     * refused before parsing, not half-parsed into a swap storm. */
    unsigned long long mem = fs_physical_memory();
    if (size > FS_MAX_CONFIG && mem && (unsigned long long)size * JSON_PARSE_FACTOR > mem) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %zu MiB of JSON may take up to %d times that to "
                     "parse, more than this machine's %llu MiB", path, size >> 20,
                     JSON_PARSE_FACTOR, mem >> 20);
        free(text);
        return NULL;
    }
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, size, &end, 0);
    if (!root && json_out_of_memory) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory parsing its %zu bytes of JSON", path,
                     size);
        free(text);
        return NULL;
    }
    char where[512] = "";
    int dup = root ? find_duplicate(root, where, sizeof where, 0) : 0;
    if (dup) {
        if (dup < 0)
            ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
        else
            ao_error_set(err, AO_ERR_INPUT, "%s: %s: a key given twice (which one counts is "
                         "ambiguous: give it once)", path, where);
        cJSON_Delete(root);
        free(text);
        return NULL;
    }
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
