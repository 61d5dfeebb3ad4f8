/* report: the static HTML page of a sweep folder, for a browser, offline.
 *
 * Reads DIR/plan.json and DIR/results.json (sweep_run writes both) and
 * writes DIR/index.html with its figures in DIR/report/: per scene the SSAO,
 * the reference and the signed error for the design's default and for the
 * best setting, the Phong composite with SSAO off and on, plots drawn by
 * gnuplot (error against run time with the Pareto front labelled; error,
 * banding and noise against kernel size, radius and blur; the method's bias
 * beside the sampling error), and recommendation tables (Pareto-optimal
 * settings, the best setting under run-time budgets), per scene and over
 * all scenes. Every figure links to the files and settings behind it.
 */
#ifndef REPORT_H
#define REPORT_H

#include "ao_error.h"

typedef struct report_desc {
    const char *gnuplot; /* NULL -> "gnuplot" on PATH */
} report_desc;

int report_write(const char *dir, const report_desc *d, ao_error *err);

#endif
