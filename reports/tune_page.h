/* tune_page: the page of a tune (OUT/index.html): for each method its
 * objective per evaluation, the tuned setting beside the design default
 * and the grid's best on the training and held-out seeds and scenes, the
 * two splits and what the setting trades, and the two images. Read from
 * tune.json's object, as tune writes it (runner/tune.h). */
#ifndef TUNE_PAGE_H
#define TUNE_PAGE_H

#include "ao_error.h"

struct cJSON;

/* Writes OUT/index.html (whole or not at all): 0, or -1 with err set. */
int tune_page_write(const char *out, const struct cJSON *tune, ao_error *err);

#endif
