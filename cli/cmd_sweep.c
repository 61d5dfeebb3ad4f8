/* ssaoval sweep: every setting of a sweep file on every scene, with
 * metrics and timings; shards, jobs, resume and merge. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "gate.h"
#include "point_renderer.h"
#include "escape.h"
#include "sweep_run.h"

static const char help[] =
    "usage: ssaoval sweep SWEEP.json -o DIR [--jobs N] [--shard I/N] [--resume] [--cache DIR]\n"
    "                     [--max-points N] [--allow-commands] [--dry-run] [--gate GATES.json]\n"
    "       ssaoval sweep --merge DIR... -o OUT\n"
    "Renders each scene's reference once (cached by content hash in DIR/cache, or --cache),\n"
    "then every point of the sweep: DIR/points/SCENE/ID.exr and .json, and DIR/results.json\n"
    "and DIR/results.csv. --resume skips points already done; --shard I/N runs the points\n"
    "with index % N == I - 1; --merge combines shard folders. --jobs N renders N points at\n"
    "once in separate processes (their timings then share the cores). A plan of more than\n"
    "20000 points is refused unless --max-points allows it. The sweep file format:\n"
    "reports/README.md. Methods of your own (reports/README.md, \"Your own AO\"): a shader\n"
    "(ssao.custom) or a command (renderers: run once per point, --jobs N at once, killed\n"
    "past its timeout; it first draws the bundled room, and a flipped, mirrored, shifted\n"
    "or wrong-fov image is refused). --resume renders the points of an edited one again.\n"
    "A sweep file with renderers runs their programs as you: it is refused unless\n"
    "--allow-commands (or SSAOVAL_ALLOW_COMMANDS=1) says you trust it. Never allow it for\n"
    "a sweep file from a pull request: it would run whatever the request wrote.\n"
    "--dry-run prints the plan (points by view and method, seeds, what the cache holds, a\n"
    "time estimate) and writes, renders and runs nothing. Without a terminal, progress is a\n"
    "line every 10 s and every 5% once the sweep has run 10 s (SSAOVAL_PROGRESS=0: none;\n"
    "=log: lines from the start). Without ssao.seed the seeds are raced: each setting gets\n"
    "as many as its verdict needs, up to 8 (reports/README.md, \"Racing\"); --gate GATES.json\n"
    "gives every setting those gates select the exhaustive 4, as the design default gets.\n";

/* The runner's warnings, one line each. */
static void print_warning(void *ctx, const char *line)
{
    (void)ctx;
    fputs("ssaoval: warning: ", stderr);
    esc_terminal(stderr, line);
    fputc('\n', stderr);
}

/* --gate GATES.json: every setting the gates select gets every seed of a
 * race (what a gate checks is measured as an exhaustive sweep would). */
static cJSON *point_settings(const sweep_plan *p, const sweep_point *q)
{
    return point_renderer_of(p, q)->settings(p, q);
}

static int race_gate_points(sweep_plan *p, const char *gate_file, ao_error *err)
{
    unsigned char *sel = calloc((size_t)p->point_count + 1, 1);
    if (!sel) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    int rc = gate_select_points(gate_file, p, point_settings, sel, err);
    for (int i = 0; rc == 0 && p->race && i < p->point_count; i++)
        for (int j = 0; sel[i] && j < p->point_count; j++)
            if (p->points[j].scene == p->points[i].scene && sweep_same_settings(&p->points[j], &p->points[i], 0))
                p->points[j].race_every = 1; /* the setting, every seed of it */
    free(sel);
    return rc;
}

/* Its news (a race's rounds), as progress lines are: not with SSAOVAL_PROGRESS=0. */
static void print_note(void *ctx, const char *line)
{
    (void)ctx;
    const char *pv = getenv("SSAOVAL_PROGRESS");
    if (pv && strcmp(pv, "0") == 0)
        return;
    fputs("ssaoval: sweep: ", stderr);
    esc_terminal(stderr, line);
    fputc('\n', stderr);
}

int cmd_sweep(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                         {"jobs", required_argument, 0, 'j'},
                                         {"shard", required_argument, 0, 's'},
                                         {"resume", no_argument, 0, 'r'},
                                         {"cache", required_argument, 0, 'c'},
                                         {"merge", no_argument, 0, 'm'},
                                         {"max-points", required_argument, 0, 'M'},
                                         {"allow-commands", no_argument, 0, 'A'},
                                         {"dry-run", no_argument, 0, 'D'},
                                         {"gate", required_argument, 0, 'g'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    sweep_run_desc d = {.progress = 1, .warn = print_warning, .note = print_note};
    const char *out = NULL, *gate_file = NULL;
    const char *env = getenv("SSAOVAL_ALLOW_COMMANDS");
    int merge = 0, dry_run = 0, max_points = SWEEP_MAX_POINTS, opt, allow_commands = env && strcmp(env, "1") == 0;
    ao_error err = {0};
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "o:h", opts)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 'j':
            if (cli_parse_int("--jobs", optarg, 1, 64, &d.jobs, &err) != 0)
                return cli_fail(&err);
            break;
        case 's': {
            char extra;
            if (sscanf(optarg, "%d/%d%c", &d.shard_index, &d.shard_count, &extra) != 2 ||
                d.shard_count < 1 || d.shard_index < 1 || d.shard_index > d.shard_count)
                return cli_usage_error("sweep", "--shard: '%s' is not I/N with 1 <= I <= N",
                                       optarg);
            break;
        }
        case 'r': d.resume = 1; break;
        case 'c': d.cache = optarg; break;
        case 'm': merge = 1; break;
        case 'M':
            if (cli_parse_int("--max-points", optarg, 1, 100000000, &max_points, &err) != 0)
                return cli_fail(&err);
            break;
        case 'A': allow_commands = 1; break;
        case 'D': dry_run = 1; break;
        case 'g': gate_file = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("sweep");
        }
    }
    if (!out)
        return cli_usage_error("sweep", "-o DIR is required");
    if (merge) {
        if (optind >= argc)
            return cli_usage_error("sweep", "--merge: expected shard folders");
        int missing = sweep_merge((const char *const *)&argv[optind], argc - optind, out, &err);
        if (missing < 0)
            return cli_fail(&err);
        printf("merged %d folders into %s (results.json, results.csv)\n", argc - optind, out);
        if (missing > 0)
            fprintf(stderr, "ssaoval: sweep --merge: %s: %d planned points are missing: the "
                            "shards given do not cover the plan (merge the rest in too)\n",
                    out, missing);
        return CLI_OK;
    }
    if (optind != argc - 1)
        return cli_usage_error("sweep", "expected one SWEEP.json");
    sweep_plan *p = sweep_load_max(argv[optind], max_points, &err);
    if (!p)
        return cli_fail(&err);
    if (gate_file && race_gate_points(p, gate_file, &err) != 0) {
        sweep_plan_destroy(p);
        return cli_fail(&err);
    }
    if (dry_run) { /* runs no program: no consent needed */
        int rc = sweep_dry_run(p, out, &d, stdout, &err);
        sweep_plan_destroy(p);
        return rc == 0 ? CLI_OK : cli_fail(&err);
    }
    /* A sweep file is input from someone else (a pull request's): the
     * programs it names run only with the user's consent. */
    char commands[600] = "";
    for (int k = 0; k < p->renderer_count; k++)
        if (p->renderers[k].kind == SWEEP_RENDERER_COMMAND)
            snprintf(commands + strlen(commands), sizeof commands - strlen(commands), "%s%s (%s)",
                     commands[0] ? ", " : "", p->renderers[k].name, p->renderers[k].argv[0]);
    if (commands[0] && !allow_commands) {
        ao_error_set(&err, AO_ERR_INPUT, "%s: renderers: runs programs as you: %s; run it only if "
                     "you trust the file, with --allow-commands (or SSAOVAL_ALLOW_COMMANDS=1)",
                     argv[optind], commands);
        sweep_plan_destroy(p);
        return cli_fail(&err);
    }
    sweep_run_stats st;
    int rc = sweep_run(p, out, &d, &st, &err);
    int points = p->point_count, scenes = p->scene_count;
    sweep_plan_destroy(p);
    if (rc != 0)
        return cli_fail(&err);
    printf("swept %d points on %d scenes into %s (results.json, results.csv)\n", points, scenes,
           out);
    printf("points: %d rendered, %d already done (--resume), %d left to other shards\n",
           st.points_run, st.points_skipped, st.points_missing);
    printf("references: %d rendered (%.1f s), %d from the cache; converged points: %d rendered, "
           "%d from the cache\n", st.references_rendered, st.reference_seconds,
           st.references_cached, st.converged_rendered, st.converged_cached);
    if (st.references_refused)
        fprintf(stderr, "ssaoval: sweep: warning: %d cache entries recorded another key, scene "
                        "hash or pixel checksum than their name's (copied over, edited, corrupted "
                        "or stale) and were rendered again\n", st.references_refused);
    return CLI_OK;
}
