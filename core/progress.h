/* progress: the one progress bar of the suite, on stderr.
 *
 * Silent unless stderr is a terminal (and SSAOVAL_PROGRESS is not "0"), so
 * logs and CI stay clean. Thread-safe: workers call progress_add() from any
 * thread; redraws are rate-limited to about 10 per second.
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

/* Monotonic wall clock, seconds. */
double progress_now(void);

#endif
