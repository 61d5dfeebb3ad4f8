/* ssao: the SSAO renderer under test, OpenGL 4.5 core on OSMesa (llvmpipe).
 *
 * Implements ../shared/design/ssao-pipeline.md: a .pipe file of passes (depth
 * pre-pass, AO pass, box blur, Phong composite), culled back from the
 * requested outputs; kernel and noise from a seeded generator; AO written as
 * 32-bit float visibility (1 = unoccluded).
 *
 * Lifecycle: ssao_renderer_create() compiles the pipe for one scene, camera
 * and settings; ssao_renderer_render() draws (1 + repeat frames) and returns
 * a new image the caller owns; ssao_renderer_destroy() releases GL objects
 * and the context.
 */
#ifndef SSAO_H
#define SSAO_H

#include <stdint.h>

#include "ao_error.h"
#include "camera.h"
#include "image.h"
#include "scene.h"

typedef enum ssao_range { SSAO_RANGE_SMOOTH = 0, SSAO_RANGE_HARD = 1, SSAO_RANGE_OFF = 2 } ssao_range;
/* "smooth", "hard", "off": the names every file and flag uses. */
const char *ssao_range_name(ssao_range r);
typedef enum ssao_depth_format { SSAO_DEPTH_F32 = 0, SSAO_DEPTH_U24 = 1 } ssao_depth_format;
typedef enum ssao_normal_method { SSAO_NORMAL_DERIVATIVES = 0, SSAO_NORMAL_NEAREST = 1 } ssao_normal_method;

/* Zero means default for every field (see ssao_desc_resolve). */
typedef struct ssao_desc {
    int kernel_size;        /* 0 -> 20; 1..65536 */
    double radius;          /* 0 -> 0.5 world units; negative is an error */
    int has_bias;
    double bias;            /* has_bias ? bias : 0.025 (view-space depth units) */
    int noise_size;         /* 0 -> 4 (4x4 texture); -1 = off (no rotation) */
    int blur_size;          /* 0 -> 4 (4x4 box); -1 = off */
    ssao_range range_check; /* 0 -> smooth: smoothstep(0, 1, radius / |dz|) */
    int has_diffuse_k;
    double diffuse_k;       /* has ? k : 0.5: diffuse * mix(1, AO, k) */
    ssao_depth_format depth_format; /* 0 -> 32-bit float */
    int reversed_z;         /* needs the float depth format */
    ssao_normal_method normal_method;
    uint32_t seed;          /* kernel and noise */
    int repeat;             /* 0 -> 1 timed frame after one warm-up frame */
    int threads;            /* 0 -> llvmpipe's default */
    int want_normals;       /* output N.x, N.y, N.z */
    int want_phong;         /* output the Phong composite with and without AO */
    const char *pipe_path;  /* NULL -> the built-in ssao/default.pipe */
} ssao_desc;

ssao_desc ssao_desc_resolve(ssao_desc d);
/* Validates a resolved desc; every problem at once, "; "-separated. */
int ssao_desc_check(const ssao_desc *d, ao_error *err);

/* The kernel (xyz + padding, 4 floats each) and the noise vectors (xy). */
void ssao_make_kernel(int n, uint32_t seed, float *out4);
void ssao_make_noise(int size, uint32_t seed, float *out2);

typedef struct ssao_renderer ssao_renderer;

ssao_renderer *ssao_renderer_create(const scene *s, const camera *cam, const ssao_desc *desc,
                                    ao_error *err);
/* Channels: ao (after blur, or raw when blur is off), ao_raw, depth (view
 * depth along the view axis), mask, and on request N.x/N.y/N.z and
 * phong.R/G/B, phong_noao.R/G/B. Metadata: resolved settings, passes and
 * resources built, GL_RENDERER, GL_VERSION, per-pass median times, texture
 * fetches. */
image *ssao_renderer_render(ssao_renderer *r, ao_error *err);
/* A hash of the built-in shaders and pipe: what a cache of SSAO images keys
 * on besides the settings, so that a shader change invalidates it. */
uint64_t ssao_source_hash(void);

/* Changes the settings that need no new pipeline: kernel size, radius,
 * bias, noise size, range check, seed, repeat and the blur size (not blur
 * on or off). The shaders stay compiled, which is what makes a sweep fast
 * on llvmpipe; the image is the same as a new renderer's (a test checks).
 * Returns -1 (err: "needs a new renderer") for any other change. */
int ssao_renderer_retune(ssao_renderer *r, const ssao_desc *desc, ao_error *err);
void ssao_renderer_destroy(ssao_renderer *r);

#endif
