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

/* Creates a new temporary file beside path ("DIR/.NAME.tmp.PID.N") and
 * returns its descriptor, open for writing, with its name in tmp; -1 with
 * err set. The file is created exclusively and never through a link
 * (O_CREAT|O_EXCL|O_NOFOLLOW): a name planted in the folder, a symbolic
 * link to a victim file say, is skipped for the next name, never written
 * through. Every writer of the suite writes through such a descriptor. */
int fs_create_temp(const char *path, char *tmp, size_t tmp_size, ao_error *err);

/* Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the
 * temporary files of writes in flight, then let the signal kill the
 * process as it would have. (SIGKILL cannot be caught: its leftovers are
 * hidden files that nothing reads or renames.) */
void fs_remove_temps_on_signals(void);
/* The process group the same signals kill first (a command being waited
 * for); 0: none. */
void fs_kill_group_on_signals(long pgid);
/* 0 when path's folder exists and may be written to; else -1 with err
 * naming path (not a temporary name) and the reason. Every writer checks
 * this first, so that a bad output path fails before any work is lost and
 * with a message about the user's own path. */
int fs_check_writable(const char *path, ao_error *err);

/* 0 when path ends in ext (".exr"; any case); else -1 with err: an output
 * written under another ending would be misread by every other tool. */
int fs_check_ending(const char *path, const char *ext, const char *what, ao_error *err);

/* Renames tmp over path; on failure removes tmp and sets err. Between
 * fs_stage_begin() and fs_stage_end() it only records the pair. */
int fs_commit(const char *tmp, const char *path, ao_error *err);

/* Several outputs as one (an EXR and its JSON, an EXR and its PNGs):
 * after fs_stage_begin(), every write is complete in its temporary file
 * but renamed into place only by fs_stage_end(1, err); fs_stage_end(0,
 * NULL), or a failure, removes every temporary file instead. So either all
 * of a command's outputs appear, or none does and the user's old files are
 * as they were. Per thread; at most FS_STAGE_MAX files. */
#define FS_STAGE_MAX 16
void fs_stage_begin(void);
int fs_stage_end(int commit, ao_error *err);

/* Writes size bytes atomically. */
int fs_write_atomic(const char *path, const void *data, size_t size, ao_error *err);

/* Size caps of what the suite reads (README, "Limits"): a file over its
 * cap is bad input, refused before it is read. */
#define FS_MAX_CONFIG ((size_t)16 << 20)     /* sweep, gate, .pipe, shader source */
#define FS_MAX_JSON ((size_t)1 << 30)        /* plan, results, baseline, a point's record */
#define FS_MAX_SCENE_FILE ((size_t)2 << 30)  /* a .gltf/.glb, or a buffer or image it names */

/* The machine's physical memory in bytes (what the JSON reader's and a
 * sweep's memory budgets are held to); 0 when unknown. */
unsigned long long fs_physical_memory(void);

/* Opens path for reading when it is a regular file of at most max bytes:
 * a folder, FIFO, socket or device is bad input (exit 2, naming it), and
 * is never waited on (the open does not block). Returns the descriptor
 * and the size, or -1 with err set. */
int fs_open_regular(const char *path, size_t max, size_t *size, ao_error *err);
/* 0 when path is a regular file of at most max bytes (as fs_open_regular). */
int fs_check_regular(const char *path, size_t max, ao_error *err);

/* Reads a whole regular file of at most max bytes, NUL-terminated; *size
 * excludes the NUL. Caller frees. */
char *fs_read_all(const char *path, size_t max, size_t *size, ao_error *err);

/* path relative to the folder from_dir ("../scenes/room.gltf"), both
 * resolved first; 0, or -1 (out then holds path as given) when either
 * cannot be resolved or it does not fit. */
int fs_relative(const char *from_dir, const char *path, char *out, size_t size);

/* mkdir -p. */
int fs_mkdirs(const char *path, ao_error *err);

int fs_exists(const char *path);
/* A stream to write path through a temporary file: fs_open_temp() opens
 * it (NULL with err set), fs_close_commit() closes it and renames it over
 * path, or removes it and sets err when any write failed. */
FILE *fs_open_temp(const char *path, char *tmp, size_t tmp_size, ao_error *err);
int fs_close_commit(FILE *f, const char *tmp, const char *path, ao_error *err);
/* fs_mkdirs, then every folder of path below root (a folder ssaoval makes
 * inside its output: points/SCENE, report/, a work folder) must be a real
 * folder: a symbolic link planted there is refused (exit 2), never
 * followed out of the output. */
int fs_mkdirs_real(const char *root, const char *path, ao_error *err);
/* A new file at path for writing (a command's stdout and stderr): whatever
 * had the name (a link, hard link, FIFO) is unlinked first, never opened;
 * the descriptor, or -1 with err set. */
int fs_create_fresh(const char *path, ao_error *err);
/* 1 when path is a regular file, not a symbolic link, whose real path lies
 * inside the folder dir (what a merge copies, what a report reads). */
int fs_is_regular_inside(const char *path, const char *dir);
/* One writer per folder: an exclusive flock on DIR/.ssaoval.lock, which
 * holds the writer's pid and `what` ("sweep", "merge"). The kernel drops
 * the lock when the process dies, SIGKILL included, so no lock is stale.
 * Returns the descriptor (close it to unlock), or -1 with err naming the
 * pid that holds it. */
int fs_lock_folder(const char *dir, const char *what, ao_error *err);
/* Copies a file atomically. */
int fs_copy(const char *from, const char *to, ao_error *err);

#endif
