/* jsonout: small helpers around cJSON for the suite's JSON outputs.
 * JSON has no infinity or NaN: non-finite numbers are written as null. */
#ifndef JSONOUT_H
#define JSONOUT_H

#include <cjson/cJSON.h>

#include "ao_error.h"

cJSON *jsonout_number(cJSON *obj, const char *name, double v);
/* Pretty-prints and writes atomically. */
int jsonout_write(const cJSON *root, const char *path, ao_error *err);
/* Parses a whole file; the error names the file and the byte offset. */
cJSON *jsonout_read(const char *path, ao_error *err);

#endif
