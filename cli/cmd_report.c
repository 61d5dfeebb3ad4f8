/* ssaoval report: the static HTML report of a sweep folder. */
#include <stdio.h>

#include "cli.h"
#include "report.h"

static const char help[] =
    "usage: ssaoval report DIR\n"
    "Writes DIR/index.html and its figures in DIR/report/ from a sweep folder (DIR/plan.json,\n"
    "DIR/results.json): images of the default and the best setting per scene, plots drawn by\n"
    "gnuplot, recommendation tables. Static: open it from disk, offline, no server.\n";

int cmd_report(int argc, char **argv)
{
    static const struct option opts[] = {{"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    int opt;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "h", opts)) != -1) {
        if (opt == 'h') {
            fputs(help, stdout);
            return CLI_OK;
        }
        return cli_unknown_flag("report");
    }
    if (optind != argc - 1)
        return cli_usage_error("report", "expected one sweep folder");
    ao_error err = {0};
    report_desc d = {0};
    if (report_write(argv[optind], &d, &err) != 0)
        return cli_fail(&err);
    printf("wrote %s/index.html\n", argv[optind]);
    return CLI_OK;
}
