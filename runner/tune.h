/* tune: a method's continuous settings searched, not gridded
 * (reports/README.md, "Tuning"). A tune file is a sweep file (scenes,
 * views, size, reference) with a "tune" block; for each method it names,
 * NLopt's derivative-free optimisers propose settings, each evaluation is
 * a sweep of that one setting over the training views and seeds (common
 * random numbers: every candidate sees the same seeds and the same cached
 * references), cached by its content in OUT/evals/ so that a rerun
 * resumes, and the setting found is checked on what it was not tuned on:
 * held-out seeds and held-out scenes, beside the design default.
 *
 * Ownership: tune_run reads the file, writes OUT/tune.json and the
 * evaluations' folders, and returns; nothing is kept. */
#ifndef TUNE_H
#define TUNE_H

#include "ao_error.h"

typedef struct tune_desc {
    int jobs;        /* each evaluation's sweep --jobs; 0 -> 1 */
    int progress;    /* a line per evaluation on stderr */
    const char *grid; /* a sweep's output folder: its best setting measured beside the tuned one */
} tune_desc;

/* Tunes what FILE asks into OUT (tune.json, evals/, cache/). 0, or -1 with
 * err set (AO_ERR_INPUT: the file, naming its field). */
int tune_run(const char *file, const char *out, const tune_desc *d, ao_error *err);

#endif
