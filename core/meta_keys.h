/* meta_keys: every key an image's header (and a render's OUT.json) may
 * carry, in one list: X(ID, "key after ssaoval.", what it holds). Code
 * names a key META_ID (meta_keys.c defines each as "ssaoval.KEY"), so a
 * typo is a compile error, and this list is where a reader finds them.
 * Two families are written by pattern, not listed one by one: each method
 * setting's value, "ssaoval." + its key (ssao/ssao_method.h), and the
 * timing's medians and quartiles, "ssaoval.timing.*" (ssao_timing_write). */
#ifndef META_KEYS_H
#define META_KEYS_H

#define META_KEYS(X)                                                                          \
    /* What made the file, and where. */                                                     \
    X(VERSION, "version", "the ssaoval that wrote it")                                        \
    X(BUILD, "build", "its build id: resume and merge need the same")                        \
    X(RENDERER, "renderer", "what drew it: the built-in renderer, the reference, a command") \
    X(RENDERER_HASH, "renderer_hash", "a command's or user shader's sources, hashed")         \
    X(COMMAND, "command", "a command renderer's words, placeholders filled")                 \
    X(MADE_BY, "made_by", "a sweep's own renderer: which, and the sweep that makes it again") \
    X(REPRODUCE, "reproduce", "the ssaoval command that makes the file again")               \
    X(SCENE, "scene", "the scene file")                                                       \
    X(SCENE_HASH, "scene_hash", "the content hash of the scene's files")                     \
    X(CAMERA, "camera", "the camera, world coordinates")                                      \
    X(CAMERA_FLAGS, "camera_flags", "the camera as render and reference flags")              \
    X(SETTINGS_FLAGS, "settings_flags", "the settings as flags (what reproduce re-runs)")    \
    X(CACHE_KEY, "cache_key", "a cache entry's key: what it must be the image of")           \
    X(PIXELS_HASH, "pixels_hash", "a cache entry's pixels, hashed when written")             \
    /* The built-in renderer's settings and what it built. */                                \
    X(METHOD, "method", "the AO estimator (ssao/ssao_method.h)")                              \
    X(RADIUS, "radius", "the AO radius, world units")                                         \
    X(NOISE, "noise", "the rotation texture's size, or off")                                  \
    X(BLUR, "blur", "the box blur's size and offsets, or off")                                \
    X(DIFFUSE_K, "diffuse_k", "how much AO darkens the Phong composite")                      \
    X(DEPTH_FORMAT, "depth_format", "f32 or u24")                                             \
    X(REVERSED_Z, "reversed_z", "yes or no")                                                  \
    X(NORMALS, "normals", "how normals are reconstructed: derivatives or nearest")            \
    X(BIAS_DEPTH, "bias_depth", "the remedy: the bias's growth with view depth")              \
    X(NORMAL_OFFSET, "normal_offset", "the remedy: the kernel's origin along the normal")     \
    X(SEED, "seed", "the kernel's and noise's seed (the reference's: its sampler's)")         \
    X(REPEAT, "repeat", "timed frames")                                                       \
    X(FRAMES, "frames", "a path's frames stacked in one image (a sweep point's .frames.exr)") \
    X(PIPE, "pipe", "the pipe file, or built-in")                                             \
    X(PIPE_HASH, "pipe_hash", "the pipe file's bytes, hashed")                                \
    X(PIPE_UNIFORMS, "pipe_uniforms", "the pipe's own uniforms, PASS.NAME=VALUE")             \
    X(AO_FRAGMENT, "ao_fragment", "a user's AO shader")                                       \
    X(AO_FRAGMENT_HASH, "ao_fragment_hash", "its bytes, hashed")                              \
    X(AO_CLAMPED, "ao_clamped", "surface pixels --clamp-ao clamped into [0, 1]")              \
    X(SHADER_HASH, "shader_hash", "every built-in shader and the pipe, hashed")               \
    X(PASSES, "passes", "the passes drawn")                                                   \
    X(RESOURCES, "resources", "the textures and buffers made")                                \
    X(GL_RENDERER, "gl_renderer", "GL_RENDERER")                                              \
    X(GL_VERSION, "gl_version", "GL_VERSION")                                                 \
    X(GL_BACKEND, "gl_backend", "osmesa, or the EGL device")                                  \
    X(FETCHES_PER_PIXEL, "fetches.per_pixel", "texture fetches per pixel of the AO's passes") \
    X(FETCHES_PER_FRAME, "fetches.per_frame", "the same for the whole frame")                 \
    X(FETCHES_BY_PASS, "fetches.by_pass", "per pass, NAME=N")                                 \
    /* Timing (the medians and quartiles: ssaoval.timing.*). */                               \
    X(TIMING_METHOD, "timing.method", "what the clock measures")                              \
    X(TIMING_CLOCK, "timing.clock", "the clock: process-cpu, gpu-timer-query, wall, ...")     \
    X(TIMING_ORDER, "timing.order", "how the rounds were ordered")                            \
    X(TIMING_ROUNDS, "timing.rounds", "the rounds timed")                                     \
    X(TIMING_FRAME_SECONDS, "timing.frame_seconds", "the median frame, seconds")             \
    X(TIMING_PASS_SECONDS, "timing.pass_seconds", "per pass, NAME=median seconds")            \
    X(TIMING_REPORTED, "timing.reported", "a command's own report of its time")               \
    /* The reference's (reference/README.md). */                                            \
    X(RADII, "radii", "the radii of its channels")                                            \
    X(ESTIMATOR, "estimator", "its estimator")                                                \
    X(SAMPLER, "sampler", "its sampler")                                                      \
    X(NORMAL, "normal", "face or shading normals")                                            \
    X(SPP, "spp", "samples per pixel asked for")                                              \
    X(MAX_SPP, "max_spp", "the most samples per pixel")                                       \
    X(PILOT_SPP, "pilot_spp", "the pilot pass's samples per pixel")                           \
    X(SPP_REACHED, "spp_reached", "the least and most samples a pixel took")                  \
    X(TARGET_STDERR, "target_stderr", "the standard error it stops at")                       \
    X(STDERR_RULE, "stderr_rule", "how the standard error is estimated")                      \
    X(STDERR_MAX, "stderr_max", "the largest standard error of a pixel")                      \
    X(OVER_TARGET_PIXELS, "over_target_pixels", "pixels below max_spp yet above the target (the pilot guessed low)")          \
    X(CAPPED_PIXELS, "capped_pixels", "pixels at max_spp and still above the target")                       \
    X(EXACT_PIXEL_RADII, "exact_pixel_radii", "pixel-radii proven unoccluded: no ray traced")             \
    X(FLOORED_PIXEL_RADII, "floored_pixel_radii", "pixel-radii whose spread was below the granularity floor")     \
    X(REPLICATES, "replicates", "replicates per pixel pass (their spread is the error bar)")                           \
    X(RAYS, "rays", "rays cast")                                                              \
    X(SCREEN_SPACE, "screen_space", "the screen-space truth's variants: channel prefix, settings") \
    X(SCREEN_SPACE_RULE, "screen_space_rule", "what the screen-space truth assumes")           \
    X(SCREEN_SPACE_RAYS, "screen_space_rays", "of the rays, the screen-space truth's")        \
    X(SECONDS, "seconds", "its time")                                                         \
    X(BACKGROUND, "background", "what a background pixel holds")                              \
    X(EYE_BACKS, "eye_backs", "the eye's probe rays that met the back of a surface")

#ifdef __cplusplus
extern "C" {
#endif
#define META_DECLARE(id, key, what) extern const char META_##id[];
META_KEYS(META_DECLARE)
#undef META_DECLARE
#ifdef __cplusplus
}
#endif

#endif
