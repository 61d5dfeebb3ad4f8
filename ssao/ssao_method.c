/* ssao_method: the estimators' table (ssao_method.h), and reading and
 * writing their parameters' values. */
#include "ssao_method.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ssao_desc.h"

/* Its first setting: the design's kernel, Alchemy's samples. */
static double first_count(const double *v) { return v[0]; }
/* Every step of every direction. */
static double hbao_samples(const double *v) { return v[0] * v[1]; }
/* Every step of every slice, on both sides. */
static double gtao_samples(const double *v) { return v[0] * v[1] * 2; }

/* Ranges are what the shaders hold: counts past them are minutes a frame on
 * llvmpipe, an angle bias of pi/2 leaves no horizon. */
const ssao_method_info SSAO_METHODS[SSAO_METHOD_COUNT] = {
    [SSAO_METHOD_SSAO] = {
        .name = "ssao", .id_prefix = "",
        .title = "the design's SSAO: a hemisphere kernel with a range check (ssao/README.md)",
        .fragment = "ao.frag", .kernel = 1, .samples = first_count, .param_count = 3,
        .random_kernel = 1, .seed_spread = 0.045,
        .param = {
            {.key = "kernel", .tag = "k", .uniform = "u_kernel_size", .type = SSAO_PARAM_INT,
             .min = 1, .max = 65536, .def = 20, .converged = 1024,
             .help = "hemisphere kernel samples"},
            {.key = "range_check", .tag = "", .late = 1, .uniform = "u_range_mode",
             .type = SSAO_PARAM_RANGE, .min = 0, .max = 2, .def = SSAO_RANGE_SMOOTH,
             .help = "smooth, hard or off: how near an occluder must be"},
            {.key = "bias", .tag = "d", .late = 1, .uniform = "u_bias", .min = 0, .max = 1e6,
             .def = 0.025, .help = "depth bias, view-space units"},
        }},
    [SSAO_METHOD_HBAO] = {
        .name = "hbao", .id_prefix = "hbao-",
        .title = "HBAO: horizons per screen direction (Bavoil, Sainz and Dimitrov 2008)",
        .fragment = "hbao.frag", .prelude = "horizon_common.glsl", .samples = hbao_samples,
        .param_count = 3, .seed_spread = 0.003,
        .param = {
            {.key = "directions", .tag = "d", .uniform = "u_directions", .type = SSAO_PARAM_INT,
             .min = 1, .max = 64, .def = 8, .converged = 32, .scene_alias = "kernel",
             .help = "screen directions"},
            {.key = "steps", .tag = "st", .uniform = "u_steps", .type = SSAO_PARAM_INT, .min = 1,
             .max = 256, .def = 4, .converged = 32, .scene_alias = "kernel",
             .help = "samples per direction"},
            {.key = "angle_bias", .tag = "ab", .late = 1, .uniform = "u_angle_bias", .min = 0,
             .max = 1.5, .def = 0.1, .scene_alias = "bias",
             .help = "the horizon's starting angle, radians"},
        }},
    [SSAO_METHOD_GTAO] = {
        .name = "gtao", .id_prefix = "gtao-",
        .title = "GTAO: the cosine-weighted horizon integral per slice (Jimenez et al. 2016)",
        .fragment = "gtao.frag", .prelude = "horizon_common.glsl", .samples = gtao_samples,
        .param_count = 3, .seed_spread = 0.003,
        .param = {
            {.key = "slices", .tag = "sl", .uniform = "u_directions", .type = SSAO_PARAM_INT,
             .min = 1, .max = 64, .def = 4, .converged = 16, .scene_alias = "kernel",
             .help = "slices through the view direction"},
            {.key = "steps", .tag = "st", .uniform = "u_steps", .type = SSAO_PARAM_INT, .min = 1,
             .max = 256, .def = 4, .converged = 32, .scene_alias = "kernel",
             .help = "samples per side of a slice"},
            {.key = "falloff", .tag = "f", .late = 1, .uniform = "u_falloff", .min = 1e-6,
             .max = 1, .def = 0.615, .scene_alias = "range_check",
             .help = "the part of the radius samples fade over"},
        }},
    [SSAO_METHOD_ALCHEMY] = {
        .name = "alchemy", .id_prefix = "alchemy-",
        .title = "Alchemy AO: obscurance from a disk of depth samples (McGuire et al. 2011)",
        .fragment = "alchemy.frag", .prelude = "horizon_common.glsl", .samples = first_count,
        .param_count = 4, .seed_spread = 0.014,
        .param = {
            {.key = "samples", .tag = "sa", .uniform = "u_samples", .type = SSAO_PARAM_INT,
             .min = 1, .max = 1024, .def = 12, .converged = 512, .scene_alias = "kernel",
             .help = "depth samples in the disk of the radius"},
            {.key = "sigma", .tag = "sg", .late = 1, .uniform = "u_sigma", .min = 1e-3,
             .max = 100, .def = 1, .help = "the obscurance's scale (the paper's sigma)"},
            {.key = "beta", .tag = "be", .late = 1, .uniform = "u_beta", .min = 0, .max = 1,
             .def = 1e-4, .scene_alias = "bias",
             .help = "bias distance per unit of view depth (the paper's beta)"},
            {.key = "kappa", .tag = "ka", .late = 1, .uniform = "u_kappa", .min = 0.1, .max = 10,
             .def = 1, .help = "contrast: the power the visibility is raised to (kappa)"},
        }},
};

const ssao_method_info *ssao_method_get(ssao_method m)
{
    return (unsigned)m < SSAO_METHOD_COUNT ? &SSAO_METHODS[m] : NULL;
}

const char *ssao_method_name(ssao_method m)
{
    return (unsigned)m < SSAO_METHOD_COUNT ? SSAO_METHODS[m].name : "?";
}

int ssao_method_from_name(const char *name, ssao_method *out)
{
    for (int m = 0; m < SSAO_METHOD_COUNT; m++)
        if (name && strcmp(name, SSAO_METHODS[m].name) == 0) {
            *out = (ssao_method)m;
            return 0;
        }
    return -1;
}

const char *ssao_method_names(void)
{
    static char names[128];
    if (!names[0])
        for (int m = 0; m < SSAO_METHOD_COUNT; m++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", m ? ", " : "",
                     SSAO_METHODS[m].name);
    return names;
}

int ssao_method_setting_keys(const char *out[SSAO_SETTING_KEYS_MAX])
{
    int n = 0;
    for (int m = 0; m < SSAO_METHOD_COUNT; m++)
        for (int k = 0; k < SSAO_METHODS[m].param_count; k++) {
            int seen = 0;
            for (int i = 0; i < n; i++)
                seen |= strcmp(out[i], SSAO_METHODS[m].param[k].key) == 0;
            if (!seen)
                out[n++] = SSAO_METHODS[m].param[k].key;
        }
    return n;
}

int ssao_method_param(ssao_method m, const char *key)
{
    const ssao_method_info *mi = ssao_method_get(m);
    for (int i = 0; mi && key && i < mi->param_count; i++)
        if (strcmp(mi->param[i].key, key) == 0)
            return i;
    return -1;
}

void ssao_param_flag(const char *key, char *out, int size)
{
    snprintf(out, (size_t)size, "--%s", key);
    for (char *c = out; *c; c++)
        if (*c == '_')
            *c = '-';
}

void ssao_param_format(const ssao_param *p, double v, int exact, char *out, int size)
{
    if (p->type == SSAO_PARAM_RANGE)
        snprintf(out, (size_t)size, "%s", ssao_range_name((ssao_range)(int)v));
    else if (p->type == SSAO_PARAM_INT)
        snprintf(out, (size_t)size, "%d", (int)v);
    else
        snprintf(out, (size_t)size, exact ? "%.17g" : "%g", v);
}

int ssao_param_check(const ssao_param *p, double v, char *why, int size)
{
    int ok = isfinite(v) && v >= p->min && v <= p->max &&
             (p->type == SSAO_PARAM_REAL || v == floor(v));
    if (ok)
        return 0;
    if (p->type == SSAO_PARAM_RANGE)
        snprintf(why, (size_t)size, "expected smooth, hard or off");
    else
        snprintf(why, (size_t)size, "%s in %g..%g",
                 p->type == SSAO_PARAM_INT ? "an integer" : "a number", p->min, p->max);
    return -1;
}

int ssao_param_parse(const ssao_param *p, const char *text, double *v, char *why, int size)
{
    if (p->type == SSAO_PARAM_RANGE) {
        ssao_range r;
        if (ssao_range_from_name(text, &r) != 0) {
            snprintf(why, (size_t)size, "'%s' is not smooth, hard or off", text ? text : "");
            return -1;
        }
        *v = r;
        return 0;
    }
    char *end = NULL;
    double x = text ? strtod(text, &end) : NAN;
    char must[96];
    if (!text || end == text || *end || ssao_param_check(p, x, must, sizeof must) != 0) {
        if (!text || end == text || *end)
            ssao_param_check(p, NAN, must, sizeof must);
        snprintf(why, (size_t)size, "'%s' is not %s", text ? text : "", must);
        return -1;
    }
    *v = x;
    return 0;
}
