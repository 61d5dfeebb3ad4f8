#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "jsonout.h"
#include "progress.h"
#include "version.h"

double bench_now(void)
{
    return progress_now();
}

void bench_report_begin(bench_report *r, const char *name)
{
    r->root = cJSON_CreateObject();
    cJSON_AddStringToObject(r->root, "benchmark", name);
    cJSON_AddStringToObject(r->root, "version", SSAOVAL_VERSION);
    struct utsname u;
    if (uname(&u) == 0)
        cJSON_AddStringToObject(r->root, "machine", u.machine);
    jsonout_number(r->root, "cores", (double)sysconf(_SC_NPROCESSORS_ONLN));
    r->rows = cJSON_AddArrayToObject(r->root, "rows");
    r->summary = cJSON_AddArrayToObject(r->root, "summary");
}

void bench_report_row(bench_report *r, const char *what, const char *name, double measured,
                      double baseline, double ratio)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "what", what);
    cJSON_AddStringToObject(o, "case", name);
    jsonout_number(o, "measured", measured);
    jsonout_number(o, "baseline", baseline);
    jsonout_number(o, "ratio", ratio);
    cJSON_AddItemToArray(r->rows, o);
}

void bench_report_summary(bench_report *r, const char *what, double value, double target,
                          int met)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "what", what);
    jsonout_number(o, "value", value);
    jsonout_number(o, "target", target);
    cJSON_AddBoolToObject(o, "met", met);
    cJSON_AddItemToArray(r->summary, o);
}

int bench_args(int argc, char **argv, int *w, int *h, int *rounds, const char **json)
{
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc && sscanf(argv[i + 1], "%dx%d", w, h) == 2)
            i++;
        else if (!strcmp(argv[i], "--rounds") && i + 1 < argc && (*rounds = atoi(argv[++i])) > 0)
            continue;
        else if (!strcmp(argv[i], "--json") && i + 1 < argc)
            *json = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--size WxH] [--rounds N] [--json OUT]\n", argv[0]);
            return 2;
        }
    }
    return 0;
}

int bench_report_end(bench_report *r, const char *path)
{
    int ok = 1;
    if (path) {
        ao_error err = {0};
        ok = jsonout_write(r->root, path, &err) == 0;
        if (!ok)
            fprintf(stderr, "%s\n", err.msg);
    }
    cJSON_Delete(r->root);
    return ok;
}
