/* ssao_desc: the settings of the SSAO renderer, plain C (no GL), so that
 * the sweep, the report and the gate derive the design's defaults from the
 * renderer's own resolve instead of typing them again.
 *
 * The design's defaults are ssao_desc_resolve((ssao_desc){0}): kernel 20,
 * radius 0.5, bias 0.025, 4x4 noise, 4x4 blur, smooth range check
 * (ssao/README.md).
 */
#ifndef SSAO_DESC_H
#define SSAO_DESC_H

#include <stdint.h>

#include "ao_error.h"
#include "ssao_method.h"

#define SSAO_MAX_REPEAT 1000
/* A user AO shader's own float uniforms, at most (a pipe's or a desc's). */
#define SSAO_MAX_UNIFORMS 8
#define SSAO_UNIFORM_NAME_MAX 32

typedef enum ssao_range { SSAO_RANGE_SMOOTH = 0, SSAO_RANGE_HARD = 1, SSAO_RANGE_OFF = 2 } ssao_range;
/* "smooth", "hard", "off": the names every file and flag uses. */
const char *ssao_range_name(ssao_range r);
typedef enum ssao_depth_format { SSAO_DEPTH_F32 = 0, SSAO_DEPTH_U24 = 1 } ssao_depth_format;
typedef enum ssao_gl_backend { SSAO_GL_OSMESA = 0, SSAO_GL_EGL = 1 } ssao_gl_backend;
/* How passes are timed: auto is GPU timer queries on hardware and the
 * process's CPU time on llvmpipe (whose timer queries do not measure its
 * work, and whose work is CPU time: reports/README.md, "Timing"); finish is
 * the wall clock between glFinish calls. */
typedef enum ssao_timer {
    SSAO_TIMER_AUTO = 0,
    SSAO_TIMER_FINISH = 1,
    SSAO_TIMER_QUERY = 2,
    SSAO_TIMER_CPU = 3
} ssao_timer;
typedef enum ssao_normal_method { SSAO_NORMAL_DERIVATIVES = 0, SSAO_NORMAL_NEAREST = 1 } ssao_normal_method;
/* The seed render and a sweep use when none is given: one default, so that
 * a render without --seed is the sweep's point without "seed". */
#define SSAO_DEFAULT_SEED 1

/* Zero means default for every field (see ssao_desc_resolve). */
typedef struct ssao_desc {
    ssao_method method;     /* 0 -> the design's SSAO (ssao_method.h) */
    /* The method's parameters in its table's order (SSAO_METHODS[method]):
     * param[i] counts when bit i of param_given is set, else the method's
     * default. ssao_desc_set sets one by its key. */
    double param[SSAO_METHOD_MAX_PARAMS];
    unsigned param_given;
    double radius;          /* 0 -> 0.5 world units; negative is an error */
    int noise_size;         /* 0 -> 4 (4x4 texture); -1 = off (no rotation) */
    int blur_size;          /* 0 -> 4 (4x4 box); -1 = off */
    int has_diffuse_k;
    double diffuse_k;       /* has ? k : 0.5: diffuse * mix(1, AO, k) */
    ssao_depth_format depth_format; /* 0 -> 32-bit float */
    int reversed_z;         /* needs the float depth format */
    ssao_normal_method normal_method;
    /* Remedies for false occlusion of the design's SSAO (0 = off, as the design): */
    double bias_depth;      /* the bias grows by bias_depth * view depth; 0..1 */
    double normal_offset;   /* kernel origin moved along the normal by this * radius; 0..1 */
    uint32_t seed;          /* kernel and noise (any value, 0 included; render and a
                             * sweep default to SSAO_DEFAULT_SEED) */
    /* A frame of a camera path (metrics/README.md, "In motion"): with
     * noise_per_frame the 4x4 rotation tile is drawn anew for each frame
     * (from the seed and the frame; the kernel stays the seed's), which a
     * temporal filter averages; off in the design, whose tile is fixed to
     * the screen. */
    int noise_per_frame;
    uint32_t frame;
    /* Temporal accumulation (0: off, the design): each render blends its AO
     * with the last render's, reprojected to this camera and clamped to
     * this frame's 3x3 range (TAA's resolve), this frame weighted
     * accumulate (0..1]; the first render has no last one. */
    double accumulate;
    int repeat;             /* 0 -> 1 timed frame after one warm-up frame */
    int threads;            /* 0 -> llvmpipe's default */
    int want_normals;       /* output N.x, N.y, N.z */
    int want_phong;         /* output the Phong composite with and without AO */
    int progress;           /* 1 = a progress line per pass drawn (only on a terminal) */
    const char *pipe_path;  /* NULL -> the built-in ssao/default.pipe */
    /* A user AO shader given beside (or instead of) a pipe file, as a
     * sweep's own method gives it: ao_fragment replaces the ao pass's
     * fragment shader (NULL: the pipe's); each uniform here is set over the
     * pipe's value of that name, or added to the pipe's. */
    const char *ao_fragment;
    int uniform_count;
    char uniform_names[SSAO_MAX_UNIFORMS][SSAO_UNIFORM_NAME_MAX];
    float uniform_values[SSAO_MAX_UNIFORMS];
    ssao_gl_backend gl;     /* 0 -> OSMesa */
    int gpu;                /* EGL: the device index (0 the first); -1 = surfaceless */
    ssao_timer timer;       /* 0 -> auto */
    /* AO outside [0, 1] or not finite on a surface pixel (a user shader's
     * NaN, a 7.5) is an error naming the shader; clamp_ao instead clamps
     * it into [0, 1] (NaN to 0) and records how many (ssaoval.ao_clamped). */
    int clamp_ao;
} ssao_desc;

ssao_desc ssao_desc_resolve(ssao_desc d);
/* Sets the parameter `key` of the desc's method: 0, or -1 when the method
 * has none of that key. */
int ssao_desc_set(ssao_desc *d, const char *key, double v);
/* A parameter of the desc's method by its key (resolved: given or the
 * default), or `otherwise` when the method has none of that key. */
double ssao_desc_get(const ssao_desc *d, const char *key, double otherwise);
/* The hemisphere kernel's size: the first parameter of a method that has
 * one (the design's SSAO), else 1 (a user shader may read it). */
int ssao_desc_kernel(const ssao_desc *d);
/* The AO pass's texture fetches per pixel of the method's samples. */
double ssao_desc_samples(const ssao_desc *d);
/* Validates a resolved desc; every problem at once, "; "-separated. */
int ssao_desc_check(const ssao_desc *d, ao_error *err);

/* The render flags that give a resolved desc again ("--kernel 20 --radius
 * 0.5 ..."), for the header's record of how to reproduce an image. */
void ssao_desc_flags(const ssao_desc *d, char *buf, int size);

/* The backend and device of their names: gl "osmesa" or "egl", gpu a
 * device index or "surfaceless" (either may be NULL: unchanged). */
int ssao_gl_from_name(const char *gl, const char *gpu, ssao_desc *d, ao_error *err);

/* The range check of a name ("smooth", "hard", "off"): 0, or -1 when the
 * name is none of them. */
int ssao_range_from_name(const char *name, ssao_range *out);

#endif
