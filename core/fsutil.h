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
#include <stdio.h>
#include "ao_error.h"

/* Fills tmp with a unique temporary name beside path ("DIR/.NAME.tmp.PID.N").
 * Returns 0, or -1 when the name does not fit. */
int fs_temp_path(const char *path, char *tmp, size_t tmp_size);

/* Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the
 * temporary files of writes in flight, then let the signal kill the
 * process as it would have. (SIGKILL cannot be caught: its leftovers are
 * hidden files that nothing reads or renames.) */
void fs_remove_temps_on_signals(void);
/* 0 when path's folder exists and may be written to; else -1 with err
 * naming path (not a temporary name) and the reason. Every writer checks
 * this first, so that a bad output path fails before any work is lost and
 * with a message about the user's own path. */
int fs_check_writable(const char *path, ao_error *err);

/* 0 when path ends in ext (".exr"; any case); else -1 with err: an output
 * written under another ending would be misread by every other tool. */
int fs_check_ending(const char *path, const char *ext, const char *what, ao_error *err);

/* Renames tmp over path; on failure removes tmp and sets err. */
int fs_commit(const char *tmp, const char *path, ao_error *err);

/* Writes size bytes atomically. */
int fs_write_atomic(const char *path, const void *data, size_t size, ao_error *err);

/* Reads a whole file, NUL-terminated; *size excludes the NUL. Caller frees. */
char *fs_read_all(const char *path, size_t *size, ao_error *err);

/* mkdir -p. */
int fs_mkdirs(const char *path, ao_error *err);

int fs_exists(const char *path);
/* A stream to write path through a temporary file: fs_open_temp() opens
 * it (NULL with err set), fs_close_commit() closes it and renames it over
 * path, or removes it and sets err when any write failed. */
FILE *fs_open_temp(const char *path, char *tmp, size_t tmp_size, ao_error *err);
int fs_close_commit(FILE *f, const char *tmp, const char *path, ao_error *err);
/* Copies a file atomically. */
int fs_copy(const char *from, const char *to, ao_error *err);
/* Writes s with &, <, > and " escaped: for HTML and XML text and attributes. */
void fs_puts_escaped(FILE *f, const char *s);

#endif
