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

const char *ssao_method_name(ssao_method m)
{
    static const char *const names[] = {"ssao", "hbao", "gtao"};
    return (unsigned)m < SSAO_METHOD_COUNT ? names[m] : "?";
}

int ssao_method_from_name(const char *name, ssao_method *out)
{
    for (int m = 0; m < SSAO_METHOD_COUNT; m++)
        if (name && strcmp(name, ssao_method_name((ssao_method)m)) == 0) {
            *out = (ssao_method)m;
            return 0;
        }
    return -1;
}

ssao_desc ssao_desc_resolve(ssao_desc d)
{
    if (d.method == SSAO_METHOD_HBAO || d.method == SSAO_METHOD_GTAO) {
        if (d.directions == 0)
            d.directions = d.method == SSAO_METHOD_HBAO ? 8 : 4;
        if (d.steps == 0)
            d.steps = 4;
    }
    if (d.method == SSAO_METHOD_HBAO && !d.has_angle_bias)
        d.angle_bias = 0.1, d.has_angle_bias = 1;
    if (d.method == SSAO_METHOD_GTAO && !d.has_falloff)
        d.falloff = 0.615, d.has_falloff = 1;
    if (d.kernel_size == 0)
        d.kernel_size = 20;
    if (d.radius == 0)
        d.radius = 0.5;
    if (!d.has_bias)
        d.bias = 0.025, d.has_bias = 1;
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

int ssao_desc_check(const ssao_desc *d, ao_error *err)
{
    ao_error all = {0}; /* every problem at once */
    if (d->kernel_size < 1 || d->kernel_size > 65536)
        ao_error_add(&all, AO_ERR_INPUT, "--kernel: %d is outside 1..65536", d->kernel_size);
    if (!(d->radius > 0) || !isfinite(d->radius))
        ao_error_add(&all, AO_ERR_INPUT, "--radius: %g must be positive (a radius of 0 samples nothing)",
                     d->radius);
    else if (d->radius > 1e9) /* SCENE_MAX_RADIUS (scene.h): what both renderers hold */
        ao_error_add(&all, AO_ERR_INPUT, "--radius: %g is over the limit of 1e9", d->radius);
    if (!isfinite(d->bias))
        ao_error_add(&all, AO_ERR_INPUT, "--bias: must be finite");
    if (d->noise_size < -1 || d->noise_size > 64)
        ao_error_add(&all, AO_ERR_INPUT, "--noise: %d is outside 1..64 (or off)", d->noise_size);
    if (d->blur_size < -1 || d->blur_size > 32)
        ao_error_add(&all, AO_ERR_INPUT, "--blur: %d is outside 1..32 (or off)", d->blur_size);
    if (!(d->diffuse_k >= 0 && d->diffuse_k <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--diffuse-k: %g is outside 0..1", d->diffuse_k);
    if (d->reversed_z && d->depth_format != SSAO_DEPTH_F32)
        ao_error_add(&all, AO_ERR_INPUT, "--reversed-z: needs --depth-format f32");
    if ((unsigned)d->method >= SSAO_METHOD_COUNT)
        ao_error_add(&all, AO_ERR_INPUT, "--method: unknown (ssao, hbao, gtao)");
    const char *dirs = d->method == SSAO_METHOD_GTAO ? "--slices" : "--directions";
    if (d->method == SSAO_METHOD_SSAO) {
        if (d->directions || d->steps)
            ao_error_add(&all, AO_ERR_INPUT, "--directions, --slices, --steps: only for --method "
                         "hbao or gtao");
    } else {
        if (d->directions < 1 || d->directions > 64)
            ao_error_add(&all, AO_ERR_INPUT, "%s: %d is outside 1..64", dirs, d->directions);
        if (d->steps < 1 || d->steps > 256)
            ao_error_add(&all, AO_ERR_INPUT, "--steps: %d is outside 1..256", d->steps);
        if (d->bias_depth != 0 || d->normal_offset != 0)
            ao_error_add(&all, AO_ERR_INPUT, "--bias-depth, --normal-offset: only for --method ssao");
    }
    if (d->has_angle_bias && d->method != SSAO_METHOD_HBAO)
        ao_error_add(&all, AO_ERR_INPUT, "--angle-bias: only for --method hbao");
    else if (d->has_angle_bias && !(d->angle_bias >= 0 && d->angle_bias < M_PI / 2))
        ao_error_add(&all, AO_ERR_INPUT, "--angle-bias: %g is outside [0, pi/2) radians",
                     d->angle_bias);
    if (d->has_falloff && d->method != SSAO_METHOD_GTAO)
        ao_error_add(&all, AO_ERR_INPUT, "--falloff: only for --method gtao");
    else if (d->has_falloff && !(d->falloff > 0 && d->falloff <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--falloff: %g is outside (0, 1]", d->falloff);
    if (!(d->bias_depth >= 0 && d->bias_depth <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--bias-depth: %g is outside 0..1", d->bias_depth);
    if (!(d->normal_offset >= 0 && d->normal_offset <= 1))
        ao_error_add(&all, AO_ERR_INPUT, "--normal-offset: %g is outside 0..1", d->normal_offset);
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
    int n = snprintf(buf, (size_t)size,
                     "--kernel %d --radius %.17g --bias %.17g --noise %s --blur %s "
                     "--range-check %s --diffuse-k %.17g --depth-format %s --normals %s "
                     "--seed %u --repeat %d",
                     d->kernel_size, d->radius, d->bias, noise, blur,
                     ssao_range_name(d->range_check), d->diffuse_k,
                     d->depth_format == SSAO_DEPTH_U24 ? "u24" : "f32",
                     d->normal_method == SSAO_NORMAL_NEAREST ? "nearest" : "derivatives", d->seed,
                     d->repeat);
    if (d->reversed_z && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --reversed-z");
    /* The design's SSAO as it always was; the others, and the remedies,
     * only when chosen (so the design's records stay as they were). */
    if (d->method == SSAO_METHOD_HBAO && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --method hbao --directions %d --steps %d "
                      "--angle-bias %.17g", d->directions, d->steps, d->angle_bias);
    if (d->method == SSAO_METHOD_GTAO && n > 0 && n < size)
        n += snprintf(buf + n, (size_t)(size - n), " --method gtao --slices %d --steps %d "
                      "--falloff %.17g", d->directions, d->steps, d->falloff);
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
