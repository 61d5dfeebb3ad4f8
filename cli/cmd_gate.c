/* ssaoval gate: sweep results against thresholds and a baseline, for CI. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "escape.h"
#include "gate.h"

static const char help[] =
    "usage: ssaoval gate GATES.json RESULTS_DIR [--baseline BASE_DIR] [--junit OUT.xml]\n"
    "                    [--update-baseline] [--allow-missing] [--skip-regression]\n"
    "                    [--summary-md OUT.md]\n"
    "Checks a sweep's results (RESULTS_DIR/results.json) against the limits of a gate file\n"
    "and, with --baseline, against the results of an earlier sweep. Prints every check: value,\n"
    "limit, margin, pass or fail (a failure names its heatmap). --junit writes JUnit XML, one\n"
    "testcase per check; --summary-md a Markdown summary of the failures (for a CI job's\n"
    "page: GitHub's $GITHUB_STEP_SUMMARY). --update-baseline copies the results into BASE_DIR when every max\n"
    "and min limit passes (exit 0 when it updated). Every planned point (plan.json) must have\n"
    "a result, or the gate is refused; --allow-missing gates what is there and fails each\n"
    "missing point. Regression and stable limits need --baseline; --skip-regression skips\n"
    "them instead (JUnit <skipped>). Exit: 0 pass, 1 a check failed, 2 bad input. Format:\n"
    "reports/README.md.\n";

/* One row per check; a failure's note (its heatmap, or why) under it. */
static void print_result(const gate_result *r, const gate_desc *d)
{
    printf("%-14s %-34s %-38s %10s %10s %10s %10s  %s\n", "scene", "point", "check", "value",
           "limit", "margin", "detects", "result");
    for (int i = 0; i < r->count; i++) {
        const gate_check *c = &r->checks[i];
        char v[32], l[32], m[32], det[32];
        if (i == 0 || strcmp(c->gate, r->checks[i - 1].gate) != 0) {
            fputs("gate: ", stdout);
            esc_terminal(stdout, c->gate);
            fputs("\n", stdout);
        }
        /* detects: the smallest change a regression or stable check fails
         * on, at its seeds and sigmas (gate.h); "-" for a max or min. */
        printf("%-14s %-34s %-38s %10s %10s %10s %10s  %s\n", c->scene, c->id, c->what,
               cli_number(v, sizeof v, "%.5g", c->value), cli_number(l, sizeof l, "%.5g", c->limit),
               cli_number(m, sizeof m, "%+.4g", c->margin),
               isfinite(c->detect) ? cli_number(det, sizeof det, "%.3g", c->detect) : "-",
               c->skipped ? "skipped" : c->pass ? "pass" : "FAIL");
        if (!c->pass && c->note[0])
            printf("%-14s   %s\n", "", c->note);
    }
    if (r->regression_skipped)
        printf("regression and stability limits skipped: %s\n",
               r->baseline_other_plan ? "the baseline comes from another plan or metric definitions"
               : d->baseline          ? "no baseline yet"
                                      : "no --baseline given");
    int skipped = 0;
    for (int i = 0; i < r->count; i++)
        skipped += r->checks[i].skipped;
    printf("%d checks, %d passed, %d failed, %d skipped: %s\n", r->count,
           r->count - r->failed - skipped, r->failed, skipped, r->failed ? "FAIL" : "pass");
    if (r->baseline_updated < 0)
        printf("baseline not updated: %d absolute limit(s) failed\n", r->failed_absolute);
    else if (r->baseline_updated > 0)
        printf("baseline updated: %s\n", d->baseline);
}

int cmd_gate(int argc, char **argv)
{
    static const struct option opts[] = {{"baseline", required_argument, 0, 'b'},
                                         {"junit", required_argument, 0, 'j'},
                                         {"update-baseline", no_argument, 0, 'u'},
                                         {"allow-missing", no_argument, 0, 'a'},
                                         {"skip-regression", no_argument, 0, 's'},
                                         {"summary-md", required_argument, 0, 'S'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    gate_desc d = {0};
    int opt;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "h", opts)) != -1) {
        switch (opt) {
        case 'b': d.baseline = optarg; break;
        case 'j': d.junit = optarg; break;
        case 'u': d.update_baseline = 1; break;
        case 'a': d.allow_missing = 1; break;
        case 's': d.skip_regression = 1; break;
        case 'S': d.summary_md = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("gate");
        }
    }
    if (optind != argc - 2)
        return cli_usage_error("gate", "expected GATES.json and RESULTS_DIR");
    ao_error err = {0};
    gate_result r = {0};
    int rc = gate_run(argv[optind], argv[optind + 1], &d, &r, &err);
    if (rc < 0)
        return cli_fail(&err);
    print_result(&r, &d);
    /* An update asked for and made is success: the regression checks
     * compared with the baseline it replaced. */
    if (r.baseline_updated > 0)
        rc = 0;
    gate_result_free(&r);
    return rc == 0 ? CLI_OK : CLI_FAIL;
}
