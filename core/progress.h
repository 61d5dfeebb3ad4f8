/* progress: the one progress bar of the suite, on stderr.
 *
 * On a terminal, a bar redrawn about 10 times a second; elsewhere (a CI
 * log, a file), once a task has run 10 s, a line at least every 10 s and
 * at every 5%, and a last line with the time taken, so that a log shows
 * where a long run is (shorter tasks say nothing). SSAOVAL_PROGRESS=0
 * silences both (the tests do); SSAOVAL_PROGRESS=log writes the lines
 * from a task's start, terminal or not. Thread-safe: workers
 * call progress_add() from any thread.
 */
#ifndef PROGRESS_H
#define PROGRESS_H

#include <stdint.h>

typedef struct progress progress;

/* label: "reference", "sweep", ...; total: units of work (tiles, points). */
progress *progress_begin(const char *label, uint64_t total);
/* Adds done units and `rays` to the counters (rays may be 0). */
void progress_add(progress *p, uint64_t done, uint64_t rays);
void progress_end(progress *p);
/* Work beside the counted units (a sweep's references, rendered as it
 * reaches each view): `seconds` more of it done, kept out of the rate the
 * time left is estimated from, and `more` seconds of it still expected,
 * added to that estimate. */
void progress_aside(progress *p, double seconds, double more);

/* Monotonic wall clock, seconds. */
double progress_now(void);

#endif
