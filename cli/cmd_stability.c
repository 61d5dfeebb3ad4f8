/* ssaoval stability: the stiff and extreme cases, and where each renderer breaks. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "ssao_desc.h"
#include "stability.h"

static const char help[] =
    "usage: ssaoval stability -o DIR [--size WxH] [--spp N] [--scenes DIR] [--gl osmesa|egl]\n"
    "                         [--gpu N|surfaceless]\n"
    "Runs the stiff and extreme cases (grazing open plane, near/far 1e2..1e6, the room at\n"
    "1e-4 and 1e4 scale and 1e6 from the origin, thin walls with the range check on and off,\n"
    "sub-pixel and screen-sized radii, kernels 1 and 4096, degenerate triangles) with the\n"
    "reference and the SSAO in four variants (f32, u24, reversed-Z, nearest normals).\n"
    "Writes DIR/stability.json, DIR/stability.html and DIR/stability/ (every output as EXR).\n"
    "Exit 1 when an output holds a NaN or infinity, or the reference is not invariant.\n"
    "  --size WxH (160x90)  --spp N (256: reference samples)  --scenes DIR (bundled)\n";

int cmd_stability(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                         {"size", required_argument, 0, 's'},
                                         {"spp", required_argument, 0, 'p'},
                                         {"scenes", required_argument, 0, 'd'},
                                         {"gl", required_argument, 0, 'g'},
                                         {"gpu", required_argument, 0, 'G'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    stab_desc d = {.scenes_dir = SSAOVAL_SCENES_DIR, .progress = 1};
    const char *out = NULL;
    int opt;
    ao_error err = {0};
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "o:h", opts)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 's': {
            char extra;
            if (sscanf(optarg, "%dx%d%c", &d.width, &d.height, &extra) != 2 || d.width < 8 ||
                d.height < 8 || d.width > 8192 || d.height > 8192)
                return cli_usage_error("stability", "--size: '%s' is not WxH (8..8192)", optarg);
            break;
        }
        case 'p':
            if (cli_parse_int("--spp", optarg, 16, 1 << 20, &d.ref_spp, &err) != 0)
                return cli_fail(&err);
            break;
        case 'd': d.scenes_dir = optarg; break;
        case 'g':
        case 'G': {
            ssao_desc sd = {.gl = d.gl, .gpu = d.gpu};
            if (ssao_gl_from_name(opt == 'g' ? optarg : NULL, opt == 'G' ? optarg : NULL, &sd,
                                  &err) != 0)
                return cli_usage_error("stability", "--%s: %s", opt == 'g' ? "gl" : "gpu", err.msg);
            d.gl = sd.gl, d.gpu = sd.gpu;
            break;
        }
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("stability");
        }
    }
    if (!out || optind != argc)
        return cli_usage_error("stability", "-o DIR is required, and nothing else");
    stab_summary s;
    if (stab_run(out, &d, &s, &err) != 0)
        return cli_fail(&err);
    printf("%d cases, %d SSAO renders: %ld non-finite values, %d reference invariance failures; "
           "wrote %s/stability.html\n", s.cases, s.renders, s.nonfinite, s.invariance_failures, out);
    return s.nonfinite || s.invariance_failures ? CLI_FAIL : CLI_OK;
}
