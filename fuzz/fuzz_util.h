/* fuzz_util: what the fuzz targets share.
 *
 * Each target defines LLVMFuzzerTestOneInput. Built with clang and
 * -DSSAOVAL_FUZZ=ON it links libFuzzer; otherwise fuzz_main.c supplies a
 * main() that replays files (the seeds and every crash ever found, under
 * tests/fuzz/), so the normal test suite keeps them fixed.
 */
#ifndef FUZZ_UTIL_H
#define FUZZ_UTIL_H

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Writes the input to DIR/NAME in a private folder made once per process
 * (with links to the bundled scenes beside it, for sweep files) and
 * returns the path. */
const char *fuzz_write_input(const uint8_t *data, size_t size, const char *name);

/* The input as a NUL-terminated string (the caller frees it); NULL when
 * out of memory. */
char *fuzz_text(const uint8_t *data, size_t size);

#endif
