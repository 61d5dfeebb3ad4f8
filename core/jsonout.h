/* jsonout: small helpers around cJSON for the suite's JSON outputs.
 * JSON has no infinity or NaN: non-finite numbers are written as null. */
#ifndef JSONOUT_H
#define JSONOUT_H

#include <cjson/cJSON.h>
#include <stddef.h>

#include "ao_error.h"
#include "fsutil.h" /* the size caps of jsonout_read */

/* A number, or null when not finite (JSON has no NaN); into an object by
 * name, or onto the end of an array. */
cJSON *jsonout_number(cJSON *obj, const char *name, double v);
cJSON *jsonout_add_number(cJSON *array, double v);
/* obj's number `name`; NaN when obj or the key is missing or not a number
 * (null included). */
double jsonout_num(const cJSON *obj, const char *name);
/* obj's string `name`, or NULL. */
const char *jsonout_str(const cJSON *obj, const char *name);
/* Pretty-prints and writes atomically. */
int jsonout_write(const cJSON *root, const char *path, ao_error *err);
/* Parses a whole file of at most max bytes (FS_MAX_CONFIG, FS_MAX_JSON):
 * one JSON document and nothing after it; the error names the file and
 * the byte offset. */
cJSON *jsonout_read(const char *path, size_t max, ao_error *err);

/* Settings-file checks that report every problem at once (ao_error_add),
 * as "FILE: WHERE.KEY: what is wrong". Each returns 1 when the value is good.
 * Unknown keys of obj are problems: allowed is NULL-terminated. */
int jsonout_check_keys(const cJSON *obj, const char *const *allowed, const char *file,
                       const char *where, ao_error *err);
/* A number in [lo, hi] (an integer when integer is set). */
int jsonout_get_number(const cJSON *v, double lo, double hi, int integer, const char *file,
                       const char *where, double *out, ao_error *err);

#endif
