/* bench_util: the benchmarks' shared clock and JSON report.
 *
 * A report is a list of rows (what, case, measured, baseline, ratio) and of
 * summaries (a figure against its target). Printing is the benchmark's own;
 * this only collects what goes into --json. Targets are reported, never
 * enforced: a benchmark's exit status says only whether it ran.
 */
#ifndef BENCH_UTIL_H
#define BENCH_UTIL_H

#include <cjson/cJSON.h>

typedef struct bench_report {
    cJSON *root, *rows, *summary;
} bench_report;

double bench_now(void);
/* The flags every benchmark takes: --size WxH, --rounds N, --json OUT (each
 * left as given when absent). 0, or 2 after printing the usage line. */
int bench_args(int argc, char **argv, int *w, int *h, int *rounds, const char **json);
void bench_report_begin(bench_report *r, const char *name);
void bench_report_row(bench_report *r, const char *what, const char *name, double measured,
                      double baseline, double ratio);
void bench_report_summary(bench_report *r, const char *what, double value, double target,
                          int met);
/* Writes the report to path (when not NULL) and frees it. */
int bench_report_end(bench_report *r, const char *path);

#endif
