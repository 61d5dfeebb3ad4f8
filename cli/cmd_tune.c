/* ssaoval tune: a method's continuous settings searched with NLopt and
 * checked on held-out seeds and scenes (runner/tune.h). */
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "tune.h"

static const char help[] =
    "usage: ssaoval tune TUNE.json -o OUT [--jobs N]\n"
    "For each method of TUNE.json's \"tune\" block, finds the setting of its continuous\n"
    "parameters (each within its range; by default every real parameter of the method) with\n"
    "the least mean objective (rmse unless \"objective\" names another metric) over the file's\n"
    "views and training seeds, its sample counts held at the design default's (the budget in\n"
    "fetches per pixel). NLopt's BOBYQA proposes (COBYLA for one parameter), from the design\n"
    "default, at most \"evaluations\" times; each evaluation is a sweep of one setting, cached\n"
    "in OUT/evals/ (a rerun resumes). The setting found and the design default are then\n"
    "measured on held-out seeds and held-out scenes. Writes OUT/tune.json: per method the\n"
    "setting, as render flags and as a sweep block, its training and held-out objective with\n"
    "standard errors beside the default's, the evaluations, renders, time and the trace.\n"
    "reports/README.md, \"Tuning\".\n";

int cmd_tune(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                         {"jobs", required_argument, 0, 'j'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    const char *out = NULL;
    tune_desc d = {.jobs = 1, .progress = 1};
    ao_error err = {0};
    int opt;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "o:j:h", opts)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 'j':
            if (cli_parse_int("--jobs", optarg, 1, 64, &d.jobs, &err) != 0)
                return cli_fail(&err);
            break;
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
