/* fsutil: atomic file writes and small file helpers.
 *
 * Every output of the suite is written to a temporary file in the same
 * folder and renamed over the target only once it is complete, so an
 * interrupted run never leaves a partial file and never destroys the file a
 * user already had.
 */
#ifndef FSUTIL_H
#define FSUTIL_H

#include <stddef.h>
#include "ao_error.h"

/* Fills tmp with a unique temporary name beside path ("DIR/.NAME.tmp.PID.N").
 * Returns 0, or -1 when the name does not fit. */
int fs_temp_path(const char *path, char *tmp, size_t tmp_size);

/* Renames tmp over path; on failure removes tmp and sets err. */
int fs_commit(const char *tmp, const char *path, ao_error *err);

/* Writes size bytes atomically. */
int fs_write_atomic(const char *path, const void *data, size_t size, ao_error *err);

/* Reads a whole file, NUL-terminated; *size excludes the NUL. Caller frees. */
char *fs_read_all(const char *path, size_t *size, ao_error *err);

/* mkdir -p. */
int fs_mkdirs(const char *path, ao_error *err);

int fs_exists(const char *path);

#endif
