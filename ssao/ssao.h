/* ssao: the SSAO renderer under test, OpenGL 4.5 core on OSMesa (llvmpipe).
 *
 * Implements the design in ssao/README.md: a .pipe file of passes (depth
 * pre-pass, AO pass, box blur, Phong composite), culled back from the
 * requested outputs; kernel and noise from a seeded generator; AO written as
 * 32-bit float visibility (1 = unoccluded). The settings (ssao_desc) live
 * in ssao_desc.h, which needs no GL.
 *
 * Lifecycle: ssao_renderer_create() compiles the pipe for one scene, camera
 * and settings; ssao_renderer_render() draws (1 + repeat frames) and returns
 * a new image the caller owns; ssao_renderer_destroy() releases GL objects
 * and the context.
 * Borrowed: the renderer keeps pointers to the scene `s` (its triangles,
 * uploaded at create, and its normals and colours) and to the desc's
 * pipe_path string; both must outlive the renderer. The camera and the
 * rest of the desc are copied.
 */
#ifndef SSAO_H
#define SSAO_H

#include <stdint.h>

#include "ao_error.h"
#include "camera.h"
#include "image.h"
#include "scene.h"
#include "ssao_desc.h"

/* The kernel (xyz + padding, 4 floats each) and the noise vectors (xy). */
void ssao_make_kernel(int n, uint32_t seed, float *out4);
void ssao_make_noise(int size, uint32_t seed, float *out2);
/* The seed the rotation tile is drawn from: the desc's, or with
 * noise_per_frame one of its own for each frame. */
uint32_t ssao_noise_seed(const ssao_desc *d);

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
/* Moves the renderer's camera (a frame of a path): the same size, the
 * shaders and the scene kept; the next render draws from cam. */
int ssao_renderer_set_camera(ssao_renderer *r, const camera *cam, ao_error *err);
/* Forgets the accumulation's history: the next render is a path's first
 * frame (blended with nothing). */
void ssao_renderer_reset_history(ssao_renderer *r);
void ssao_renderer_destroy(ssao_renderer *r);

/* Timing that survives a shared machine (reports/README.md, "Timing"): a
 * sweep renders each setting's image, then times rounds of one frame per
 * setting in turn (A B C A B C), so drift and other processes hit all
 * settings alike, and records the rounds in each image. */
#define SSAO_TIMED_PASSES 16
typedef struct ssao_frame_time {
    /* The AO's own passes (depth pre-pass, AO, blur), by the renderer's
     * clock (ssao_renderer_clock), and by the wall and CPU clocks. */
    double seconds, wall, cpu;
    double composite_seconds;        /* the Phong composite, timed apart */
    double pass[SSAO_TIMED_PASSES];  /* by the renderer's clock; kept passes only */
} ssao_frame_time;

/* One timed frame with the renderer's current settings (after a retune,
 * say); a renderer that has drawn nothing yet draws an untimed frame first. */
int ssao_renderer_time_frame(ssao_renderer *r, ssao_frame_time *t, ao_error *err);
/* The clock a renderer timed frames with: its name ("process-cpu",
 * "wall", ...), what it measures, and the passes it timed apart. */
typedef struct ssao_clock {
    const char *clock, *method;
    int composite;                   /* frames[].composite_seconds is measured */
    int pass_count;
    const char *pass_names[SSAO_TIMED_PASSES]; /* frames[].pass[i]'s */
} ssao_clock;
/* The one writer of a point's timing (ssaoval.timing.*: the median frame
 * time and its quartiles over n frames, by the clock, the wall and the CPU;
 * the composite and the passes when the clock has them): the built-in
 * renderer's rounds and a command's runs alike. */
void ssao_timing_write(image *img, const ssao_frame_time *frames, int n, const ssao_clock *clk,
                       const char *order);
/* Records n frames' timing in img (ssao_timing_write with its clock): ssaoval.timing.frame_seconds (median),
 * its quartiles (frame_q1, frame_q3), the same by wall and CPU clock, the
 * composite apart (composite), per-pass medians, the clock, the rounds and their order. */
void ssao_renderer_record_timing(const ssao_renderer *r, const ssao_frame_time *frames, int n,
                                 const char *order, image *img);
/* The median and quartiles of n values (sorted in place); with fewer than
 * 5 the least and the greatest stand for the quartiles. q: Q1, median, Q3. */
void ssao_quartiles(double *v, int n, double q[3]);
/* The last render's timed frames (its repeat of them), or NULL. */
const ssao_frame_time *ssao_renderer_frames(const ssao_renderer *r);
/* "gpu-timer-query", "process-cpu" or "glfinish-wall". */
const char *ssao_renderer_clock(const ssao_renderer *r);

#endif
