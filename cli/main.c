/* ssaoval: how far an SSAO renderer is from ray-traced ground truth.
 * This file only dispatches to the subcommands (cmd_*.c). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fsutil.h"
#include "version.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"scene-info", cmd_scene_info, "describe a glTF scene: triangles, bounds, cameras, entities"},
    {"preview", cmd_preview, "depth and face normals of a scene by Embree primary rays"},
    {"reference", cmd_reference, "ray-traced ground-truth AO with error bars (Embree)"},
    {"render", cmd_render, "the SSAO renderer under test (OpenGL on OSMesa, or EGL)"},
    {"compare", cmd_compare, "error, banding and noise of an AO image against a reference"},
    {"motion", cmd_motion, "AO along a camera path: per-frame error, flicker, view consistency"},
    {"tune", cmd_tune, "a method's continuous settings searched (NLopt), checked on held-out seeds and scenes"},
    {"sweep", cmd_sweep, "every SSAO setting of a sweep file: metrics and timings"},
    {"report", cmd_report, "the static HTML report of a sweep folder"},
    {"gate", cmd_gate, "pass or fail a sweep's results against thresholds and a baseline"},
    {"stability", cmd_stability, "the stiff and extreme cases: where each renderer breaks"},
    {"views", cmd_views, "propose views worth measuring AO in, for a scene without cameras"},
    {"reproduce", cmd_reproduce, "make an image again from its own record, and check the pixels"},
    {"gl-info", cmd_gl_info, "the GL backends and devices the SSAO renderer can use (OSMesa, EGL)"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: ssaoval COMMAND [ARGS]   (ssaoval COMMAND --help for its flags)\n\n");
    for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
        fprintf(f, "  %-11s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n  --allow-outside-files  (with any command) let a glTF's uris name files outside\n"
               "                         its folder (refused by default; also "
               "SSAOVAL_ALLOW_OUTSIDE_FILES=1)\n");
    fprintf(f, "\nexit status: 0 success, 1 internal failure, 2 bad usage or bad input\n");
}

/* --allow-outside-files, anywhere before "--", is taken out of argv and
 * passed on as the environment variable the loader reads: so that it
 * reaches every scene load, the sweep's shards and jobs included. */
static int take_allow_outside(int argc, char **argv)
{
    int out = 0;
    for (int i = 0, stop = 0; i < argc; i++) {
        stop |= strcmp(argv[i], "--") == 0;
        if (!stop && strcmp(argv[i], "--allow-outside-files") == 0)
            setenv("SSAOVAL_ALLOW_OUTSIDE_FILES", "1", 1);
        else
            argv[out++] = argv[i];
    }
    argv[out] = NULL;
    return out;
}

int main(int argc, char **argv)
{
    fs_remove_temps_on_signals(); /* Ctrl-C leaves no half-written file behind */
    argc = take_allow_outside(argc, argv);
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        if (argc > 2)
            for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
                if (strcmp(argv[2], commands[i].name) == 0) {
                    char help[] = "--help";
                    char *args[] = {argv[2], help, NULL};
                    return commands[i].run(2, args);
                }
        usage(stdout);
        return CLI_OK;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("ssaoval %s\n", SSAOVAL_VERSION);
        return CLI_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
        if (strcmp(cmd, commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "ssaoval: '%s' is not a command (see 'ssaoval help')\n", cmd);
    return CLI_USAGE;
}
