/* ao_error: one error type for the whole suite.
 *
 * Every function that can fail takes an `ao_error *` (which may be NULL) and
 * fills it with a code and a one-line message that names the file and the
 * element at fault, e.g. "scene.gltf: meshes[2].primitives[0].indices: index
 * 7 out of range (4 vertices)". The CLI prints it as "ssaoval: MSG" and exits
 * with the code.
 */
#ifndef AO_ERROR_H
#define AO_ERROR_H

enum {
    AO_OK = 0,
    AO_ERR_INTERNAL = 1, /* a bug or a library failure: exit 1 */
    AO_ERR_INPUT = 2     /* bad usage or bad input: exit 2 */
};

typedef struct ao_error {
    int code;       /* AO_OK when nothing went wrong */
    char msg[512];  /* one line, no trailing newline */
} ao_error;

/* Sets err (when not NULL) unless it already holds an error: the first,
 * innermost message is the one that names the real cause. */
void ao_error_set(ao_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Collects problems: the first sets err, later ones are appended after
 * "; ", so one line reports every problem of a file at once (as Falcor's
 * graph validation does). */
void ao_error_add(ao_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefixes an existing message with context ("FILE: ..."). */
void ao_error_prefix(ao_error *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

#endif
