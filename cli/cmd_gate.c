/* ssaoval gate: sweep results against thresholds and a baseline, for CI. */
#include <stdio.h>

#include "cli.h"
#include "gate.h"

static const char help[] =
    "usage: ssaoval gate GATES.json RESULTS_DIR [--baseline BASE_DIR] [--junit OUT.xml]\n"
    "                    [--update-baseline]\n"
    "Checks a sweep's results (RESULTS_DIR/results.json) against the limits of a gate file\n"
    "and, with --baseline, against the results of an earlier sweep. Prints every check: value,\n"
    "limit, margin, pass or fail (a failure names its heatmap). --junit writes JUnit XML, one\n"
    "testcase per check. --update-baseline copies the results into BASE_DIR when every max\n"
    "and min limit passes. Exit: 0 pass, 1 a check failed, 2 bad input. Format:\n"
    "reports/README.md.\n";

int cmd_gate(int argc, char **argv)
{
    static const struct option opts[] = {{"baseline", required_argument, 0, 'b'},
                                         {"junit", required_argument, 0, 'j'},
                                         {"update-baseline", no_argument, 0, 'u'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    gate_desc d = {0};
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (opt) {
        case 'b': d.baseline = optarg; break;
        case 'j': d.junit = optarg; break;
        case 'u': d.update_baseline = 1; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_usage_error("gate", "unknown flag");
        }
    }
    if (optind != argc - 2)
        return cli_usage_error("gate", "expected GATES.json and RESULTS_DIR");
    ao_error err = {0};
    int rc = gate_run(argv[optind], argv[optind + 1], &d, NULL, &err);
    if (rc < 0) {
        fflush(stdout);
        return cli_fail(&err);
    }
    return rc == 0 ? CLI_OK : CLI_FAIL;
}
