/* ssao_pipe: the .pipe file of passes, parsed, validated and culled.
 *
 * Format: one pass per line, in the order they run; '#' starts a comment.
 *   pass NAME clear=yes|no shader=depth|ao|blur|phong [ao=yes|no]
 *        inputs=A[,B] output=NAME:depth|r32f|rgba32f
 *        [fragment=FILE.frag] [uniform.NAME=VALUE ...]   (ao passes: your own shader)
 * An input is `entities:ssao` (the SSAO-enabled entities) or the output of
 * an earlier pass, bound as a texture. Every problem in a file is reported
 * at once, each with its file, line and key; unknown keys are errors.
 * Culling walks back from the requested outputs (Falcor's render graph):
 * what no requested output needs is never built.
 */
#ifndef SSAO_PIPE_H
#define SSAO_PIPE_H

#include "ao_error.h"
#include "ssao_desc.h"

#define PIPE_MAX_PASSES 16
#define PIPE_MAX_INPUTS 4
#define PIPE_NAME_MAX 32
#define PIPE_MAX_UNIFORMS SSAO_MAX_UNIFORMS

/* PIPE_HISTORY is the renderer's own (the temporal accumulation, after the
 * pipe's passes), never a .pipe file's. */
typedef enum pipe_shader { PIPE_DEPTH, PIPE_AO, PIPE_BLUR, PIPE_PHONG, PIPE_HISTORY } pipe_shader;
typedef enum pipe_format { PIPE_FMT_DEPTH, PIPE_FMT_R32F, PIPE_FMT_RGBA32F } pipe_format;

typedef struct pipe_pass {
    char name[PIPE_NAME_MAX];
    int clear;
    pipe_shader shader;
    int ao;                 /* receives the AO uniforms */
    int input_count;
    char inputs[PIPE_MAX_INPUTS][PIPE_NAME_MAX];
    char output[PIPE_NAME_MAX];
    pipe_format format;
    int line;
    char fragment[1024];    /* an ao pass's own fragment shader, relative to the pipe
                             * file's folder as given; "" = the built-in */
    int uniform_count;      /* its own float uniforms, set from the pipe */
    char uniform_names[PIPE_MAX_UNIFORMS][PIPE_NAME_MAX];
    float uniform_values[PIPE_MAX_UNIFORMS];
} pipe_pass;

typedef struct ssao_pipe {
    int pass_count;
    pipe_pass passes[PIPE_MAX_PASSES];
} ssao_pipe;

int ssao_pipe_parse(const char *text, const char *file, ssao_pipe *out, ao_error *err);

/* Replaces every use of pass `index`'s output by its first input and drops
 * the pass (a blur that is switched off passes its input through). */
void ssao_pipe_bypass(ssao_pipe *p, int index);

/* keep[i] = 1 for the passes the wanted outputs need. Returns -1 when a
 * wanted output is produced by no pass. */
int ssao_pipe_cull(const ssao_pipe *p, const char *const *wanted, int count,
                   int keep[PIPE_MAX_PASSES], ao_error *err);

/* The pass that produces `output`, or -1. */
int ssao_pipe_producer(const ssao_pipe *p, const char *output);

#endif
