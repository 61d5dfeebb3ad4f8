/* ssao_desc: resolving and checking the SSAO settings (no GL). */
#include "ssao_desc.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"

const char *ssao_range_name(ssao_range r)
{
    static const char *const names[] = {"smooth", "hard", "off"};
    return (unsigned)r < 3 ? names[r] : "?";
}

ssao_desc ssao_desc_resolve(ssao_desc d)
{
    const ssao_method_info *mi = ssao_method_get(d.method);
    for (int i = 0; mi && i < mi->param_count; i++)
        if (!(d.param_given & 1u << i))
            d.param[i] = mi->param[i].def, d.param_given |= 1u << i;
    if (d.radius == 0)
        d.radius = 0.5;
    if (d.noise_size == 0)
        d.noise_size = 4;
    if (d.blur_size == 0)
        d.blur_size = 4;
    if (!d.has_diffuse_k)
        d.diffuse_k = 0.5, d.has_diffuse_k = 1;
    if (d.repeat == 0)
        d.repeat = 1;
    return d;
}

int ssao_desc_set(ssao_desc *d, const char *key, double v)
{
    int i = ssao_method_param(d->method, key);
    if (i < 0)
        return -1;
    d->param[i] = v, d->param_given |= 1u << i;
    return 0;
}

/* Setting i of the desc's method (mi): as given, else its default. */
static double param_value(const ssao_desc *d, const ssao_method_info *mi, int i)
{
    return d->param_given & 1u << i ? d->param[i] : mi->param[i].def;
}

double ssao_desc_get(const ssao_desc *d, const char *key, double otherwise)
{
    int i = ssao_method_param(d->method, key);
    return i < 0 ? otherwise : param_value(d, &SSAO_METHODS[d->method], i);
}

int ssao_desc_kernel(const ssao_desc *d)
{
    const ssao_method_info *mi = ssao_method_get(d->method);
    if (!mi || !mi->kernel)
        return 1;
    return (int)param_value(d, mi, 0);
}

double ssao_desc_samples(const ssao_desc *d)
{
    const ssao_method_info *mi = ssao_method_get(d->method);
    if (!mi)
        return 0;
    double v[SSAO_METHOD_MAX_PARAMS];
    for (int i = 0; i < mi->param_count; i++)
        v[i] = param_value(d, mi, i);
    return mi->samples(v);
}

int ssao_desc_check(const ssao_desc *d, ao_error *err)
{
    ao_error all = {0}; /* every problem at once */
    const ssao_method_info *mi = ssao_method_get(d->method);
    if (!mi)
        ao_error_add(&all, AO_ERR_INPUT, "--method: unknown (%s)", ssao_method_names());
    for (int i = 0; mi && i < mi->param_count; i++) {
        char flag[48], why[96], v[32];
        ssao_param_flag(mi->param[i].key, flag, sizeof flag);
        /* The value as given: a range check by its name, a number as %g
         * (20.5 is not "20"). */
        if (mi->param[i].type == SSAO_PARAM_RANGE && d->param[i] >= 0 && d->param[i] <= 2 &&
            d->param[i] == (int)d->param[i])
            ssao_param_format(&mi->param[i], d->param[i], 0, v, sizeof v);
        else
            snprintf(v, sizeof v, "%g", d->param[i]);
        if (ssao_param_check(&mi->param[i], d->param[i], why, sizeof why) != 0)
            ao_error_add(&all, AO_ERR_INPUT, "%s: %s is not %s", flag, v, why);
    }
    if (mi && (d->param_given >> mi->param_count) != 0)
        ao_error_add(&all, AO_ERR_INPUT, "--method %s: has %d settings, more were given", mi->name,
                     mi->param_count);
    if (!(d->radius > 0) || !isfinite(d->radius))
        ao_error_add(&all, AO_ERR_INPUT, "--radius: %g must be positive (a radius of 0 samples nothing)",
                     d->radius);
    else if (d->radius > 1e9) /* SCENE_MAX_RADIUS (scene.h): what both renderers hold */
        ao_error_add(&all, AO_ERR_INPUT, "--radius: %g is over the limit of 1e9", d->radius);
    if (d->noise_size < -1 || d->noise_size > 64)
        ao_error_add(&all, AO_ERR_INPUT, "--noise: %d is outside 1..64 (or off)", d->noise_size);
    if (d->blur_size < -1 || d->blur_size > 32)
        ao_error_add(&all, AO_ERR_INPUT, "--blur: %d is outside 1..32 (or off)", d->blur_size);
    if (!(d->diffuse_k >= 0 && d->diffuse_k <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--diffuse-k: %g is outside 0..1", d->diffuse_k);
    if (d->reversed_z && d->depth_format != SSAO_DEPTH_F32)
        ao_error_add(&all, AO_ERR_INPUT, "--reversed-z: needs --depth-format f32");
    /* The remedies move the hemisphere kernel: a method of its own has none. */
    if (mi && !mi->kernel && (d->bias_depth != 0 || d->normal_offset != 0))
        ao_error_add(&all, AO_ERR_INPUT, "--bias-depth, --normal-offset: only for --method %s",
                     SSAO_METHODS[SSAO_METHOD_SSAO].name);
    if (!(d->bias_depth >= 0 && d->bias_depth <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--bias-depth: %g is outside 0..1", d->bias_depth);
    if (!(d->normal_offset >= 0 && d->normal_offset <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--normal-offset: %g is outside 0..1", d->normal_offset);
    if (!(d->accumulate >= 0 && d->accumulate <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--accumulate: %g is outside (0, 1] (this frame's weight)", d->accumulate);
    if (d->repeat < 1 || d->repeat > SSAO_MAX_REPEAT)
        ao_error_add(&all, AO_ERR_INPUT, "--repeat: %d is outside 1..%d", d->repeat, SSAO_MAX_REPEAT);
    if (all.code) {
        ao_error_set(err, all.code, "%s", all.msg);
        return -1;
    }
    return 0;
}

int ssao_range_from_name(const char *name, ssao_range *out)
{
    for (int r = SSAO_RANGE_SMOOTH; r <= SSAO_RANGE_OFF; r++)
        if (name && strcmp(name, ssao_range_name((ssao_range)r)) == 0) {
            *out = (ssao_range)r;
            return 0;
        }
    return -1;
}

void ssao_desc_flags(const ssao_desc *d, char *buf, int size)
{
    char noise[16], blur[16];
    snprintf(noise, sizeof noise, d->noise_size < 0 ? "off" : "%d", d->noise_size);
    snprintf(blur, sizeof blur, d->blur_size < 0 ? "off" : "%d", d->blur_size);
    /* The method and its settings first (the design's SSAO says no
     * --method: it is the default), then what every method shares. */
    const ssao_method_info *mi = ssao_method_get(d->method);
    int n = 0;
    if (mi && d->method != SSAO_METHOD_SSAO)
        n = snprintf(buf, (size_t)size, "--method %s ", mi->name);
    for (int i = 0; mi && i < mi->param_count && n >= 0 && n < size; i++) {
        char flag[48], v[40];
        ssao_param_flag(mi->param[i].key, flag, sizeof flag);
        ssao_param_format(&mi->param[i], d->param[i], 1, v, sizeof v);
        n += snprintf(buf + n, (size_t)(size - n), "%s %s ", flag, v);
    }
    if (n >= 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n),
                      "--radius %.17g --noise %s --blur %s --diffuse-k %.17g --depth-format %s "
                      "--normals %s --seed %u --repeat %d",
                      d->radius, noise, blur, d->diffuse_k,
                      d->depth_format == SSAO_DEPTH_U24 ? "u24" : "f32",
                      d->normal_method == SSAO_NORMAL_NEAREST ? "nearest" : "derivatives", d->seed,
                      d->repeat);
    if (d->reversed_z && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --reversed-z");
    if (d->noise_per_frame && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --noise-per-frame");
    if (d->frame && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --frame %u", d->frame);
    if (d->accumulate > 0 && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --accumulate %.17g", d->accumulate);
    if (d->bias_depth != 0 && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --bias-depth %.17g", d->bias_depth);
    if (d->normal_offset != 0 && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --normal-offset %.17g", d->normal_offset);
    if (d->gl == SSAO_GL_EGL && n > 0 && n < size) {
        if (d->gpu < 0)
            n += snprintf(buf + n, (size_t)(size - n), " --gl egl --gpu surfaceless");
        else
            n += snprintf(buf + n, (size_t)(size - n), " --gl egl --gpu %d", d->gpu);
    }
    if (d->timer != SSAO_TIMER_AUTO && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --timer %s",
                      d->timer == SSAO_TIMER_QUERY ? "query" : d->timer == SSAO_TIMER_CPU ? "cpu" : "finish");
    if (d->clamp_ao && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --clamp-ao");
    /* The outputs asked for are part of what made the file's channels. */
    if (d->want_phong && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --phong");
    if (d->want_normals && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --with-normals");
    if (d->pipe_path && n > 0 && n < size) {
        /* A path is one shell word, whatever it holds (';', '$', spaces). */
        char q[2100], abs[PATH_MAX];
        esc_shell(q, sizeof q, realpath(d->pipe_path, abs) ? abs : d->pipe_path);
        snprintf(buf + n, (size_t)(size - n), " --pipe %s", q);
    }
}

int ssao_gl_from_name(const char *gl, const char *gpu, ssao_desc *d, ao_error *err)
{
    if (gl && strcmp(gl, "osmesa") == 0) {
        d->gl = SSAO_GL_OSMESA;
    } else if (gl && strcmp(gl, "egl") == 0) {
        d->gl = SSAO_GL_EGL;
    } else if (gl) {
        ao_error_set(err, AO_ERR_INPUT, "gl: '%s' is not osmesa or egl", gl);
        return -1;
    }
    if (!gpu)
        return 0;
    if (strcmp(gpu, "surfaceless") == 0) {
        d->gpu = -1;
        return 0;
    }
    char *end;
    long v = strtol(gpu, &end, 10);
    if (end == gpu || *end || v < 0 || v > 31) {
        ao_error_set(err, AO_ERR_INPUT, "gpu: '%s' is not a device index 0..31 or surfaceless",
                     gpu);
        return -1;
    }
    d->gpu = (int)v;
    return 0;
}
