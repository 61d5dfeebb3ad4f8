/* ssaoval tune: a method's continuous settings searched with NLopt and
 * checked on held-out seeds and scenes (runner/tune.h). */
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "tune.h"

static const char help[] =
    "usage: ssaoval tune TUNE.json -o OUT [--jobs N] [--grid SWEEP_OUT]\n"
    "For each method of TUNE.json's \"tune\" block, finds the setting of its parameters\n"
    "(each within its range; by default every real parameter of the method) with the least\n"
    "mean objective (rmse unless \"objective\" names another metric) over the file's views\n"
    "and training seeds, within a budget (\"budget\": fetches per pixel, \"default\" for the\n"
    "design default's, or a frame time on a named clock). NLopt proposes: BOBYQA from the\n"
    "design default (COBYLA for one parameter or with a budget), or with \"optimiser\":\n"
    "\"global\" DIRECT-L; at most \"evaluations\" times. Each evaluation is a sweep of one\n"
    "setting, cached in OUT/evals/ (a rerun resumes; --jobs N renders its points N at once).\n"
    "The setting found, the design default and, with --grid, the best setting of a sweep's\n"
    "output folder at the same budget are then measured on held-out seeds and scenes.\n"
    "Writes OUT/tune.json (per method the setting as render flags and as a sweep block, its\n"
    "training and held-out objective with standard errors beside the others', the error\n"
    "split and what the setting trades, evaluations, renders, time and the trace) and\n"
    "OUT/index.html. reports/README.md, \"Tuning\".\n";

int cmd_tune(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                         {"jobs", required_argument, 0, 'j'},
                                         {"grid", required_argument, 0, 'g'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    const char *out = NULL;
    tune_desc d = {.jobs = 1, .progress = 1};
    ao_error err = {0};
    int opt;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "o:j:g:h", opts)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 'j':
            if (cli_parse_int("--jobs", optarg, 1, 64, &d.jobs, &err) != 0)
                return cli_fail(&err);
            break;
        case 'g': d.grid = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("tune");
        }
    }
    if (optind != argc - 1 || !out)
        return cli_usage_error("tune", "expected TUNE.json and -o OUT");
    const char *pv = getenv("SSAOVAL_PROGRESS");
    d.progress = !(pv && pv[0] == '0');
    if (tune_run(argv[optind], out, &d, &err) != 0)
        return cli_fail(&err);
    printf("tuned into %s/tune.json\n", out);
    return CLI_OK;
}
