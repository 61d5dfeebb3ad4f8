#include "ssao_pipe.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int parse_bool(const char *v, int *out)
{
    if (strcmp(v, "yes") == 0 || strcmp(v, "true") == 0)
        return *out = 1, 0;
    if (strcmp(v, "no") == 0 || strcmp(v, "false") == 0)
        return *out = 0, 0;
    return -1;
}

static const char *shader_names[] = {"depth", "ao", "blur", "phong"};
static const char *format_names[] = {"depth", "r32f", "rgba32f"};
/* What each shader writes, and what it reads (entities, textures). */
static const pipe_format shader_output[] = {PIPE_FMT_DEPTH, PIPE_FMT_R32F, PIPE_FMT_R32F,
                                            PIPE_FMT_RGBA32F};
static const int shader_entities[] = {1, 0, 0, 1};
static const int shader_textures[] = {0, 1, 1, 1};

static void parse_pass(char *line, int lineno, const char *file, pipe_pass *p, ao_error *pr)
{
    memset(p, 0, sizeof *p);
    p->line = lineno;
    p->clear = 1;
    int have_shader = 0, have_output = 0, have_inputs = 0;
    char *save = NULL, *tok = strtok_r(line, " \t\r", &save); /* "pass" */
    tok = strtok_r(NULL, " \t\r", &save);
    if (!tok || strchr(tok, '=')) {
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: pass: a name must follow 'pass'", file, lineno);
        return;
    }
    snprintf(p->name, sizeof p->name, "%s", tok);
    while ((tok = strtok_r(NULL, " \t\r", &save))) {
        char *eq = strchr(tok, '=');
        if (!eq) {
            ao_error_add(pr, AO_ERR_INPUT, "%s:%d: '%s': expected key=value", file, lineno, tok);
            continue;
        }
        *eq = '\0';
        const char *key = tok, *val = eq + 1;
        if (strcmp(key, "clear") == 0) {
            if (parse_bool(val, &p->clear) != 0)
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: clear: '%s' is not yes or no", file, lineno, val);
        } else if (strcmp(key, "ao") == 0) {
            if (parse_bool(val, &p->ao) != 0)
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: ao: '%s' is not yes or no", file, lineno, val);
        } else if (strcmp(key, "shader") == 0) {
            int found = -1;
            for (int i = 0; i < 4; i++)
                if (strcmp(val, shader_names[i]) == 0)
                    found = i;
            if (found < 0)
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: shader: '%s' is not depth, ao, blur or phong", file, lineno, val);
            else
                p->shader = (pipe_shader)found, have_shader = 1;
        } else if (strcmp(key, "inputs") == 0) {
            have_inputs = 1;
            char buf[256], *s2 = NULL;
            snprintf(buf, sizeof buf, "%s", val);
            for (char *in = strtok_r(buf, ",", &s2); in; in = strtok_r(NULL, ",", &s2)) {
                if (p->input_count == PIPE_MAX_INPUTS) {
                    ao_error_add(pr, AO_ERR_INPUT, "%s:%d: inputs: at most %d", file, lineno, PIPE_MAX_INPUTS);
                    break;
                }
                snprintf(p->inputs[p->input_count++], PIPE_NAME_MAX, "%s", in);
            }
        } else if (strcmp(key, "output") == 0) {
            char *colon = strchr(val, ':');
            int fmt = -1;
            for (int i = 0; colon && i < 3; i++)
                if (strcmp(colon + 1, format_names[i]) == 0)
                    fmt = i;
            if (!colon || fmt < 0) {
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: output: '%s' is not NAME:depth|r32f|rgba32f", file, lineno, val);
            } else {
                snprintf(p->output, sizeof p->output, "%.*s", (int)(colon - val), val);
                p->format = (pipe_format)fmt;
                have_output = 1;
            }
        } else if (strcmp(key, "fragment") == 0) {
            /* Relative to the pipe file's folder. */
            const char *slash = strrchr(file, '/');
            if (val[0] == '/' || !slash)
                snprintf(p->fragment, sizeof p->fragment, "%s", val);
            else
                snprintf(p->fragment, sizeof p->fragment, "%.*s/%s", (int)(slash - file), file, val);
        } else if (strncmp(key, "uniform.", 8) == 0) {
            char *end;
            double v = strtod(val, &end);
            if (!key[8] || strlen(key + 8) >= PIPE_NAME_MAX || end == val || *end)
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: %s: expected uniform.NAME=NUMBER", file,
                             lineno, key);
            /* As a flag's value: a float a shader can hold (no nan, inf, 1e999). */
            else if (!isfinite(v) || fabs(v) > FLT_MAX)
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: %s: '%s' is not a finite float", file,
                             lineno, key, val);
            else if (p->uniform_count == PIPE_MAX_UNIFORMS)
                ao_error_add(pr, AO_ERR_INPUT, "%s:%d: %s: at most %d uniforms", file, lineno,
                             key, PIPE_MAX_UNIFORMS);
            else {
                snprintf(p->uniform_names[p->uniform_count], PIPE_NAME_MAX, "%s", key + 8);
                p->uniform_values[p->uniform_count++] = (float)v;
            }
        } else {
            ao_error_add(pr, AO_ERR_INPUT, "%s:%d: key '%s' is unknown", file, lineno, key);
        }
    }
    if ((p->fragment[0] || p->uniform_count) && have_shader && p->shader != PIPE_AO)
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: fragment, uniform.*: only an ao pass takes its "
                     "own shader", file, lineno);
    if (!have_shader)
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: pass %s: shader is missing", file, lineno, p->name);
    if (!have_output)
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: pass %s: output is missing", file, lineno, p->name);
    if (!have_inputs)
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: pass %s: inputs is missing", file, lineno, p->name);
    if (have_shader && have_output && p->format != shader_output[p->shader])
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: output: shader %s writes %s, not %s", file, lineno, shader_names[p->shader],
                format_names[shader_output[p->shader]], format_names[p->format]);
    if (have_shader && p->ao && p->shader != PIPE_AO)
        ao_error_add(pr, AO_ERR_INPUT, "%s:%d: ao: only an ao shader pass takes the AO uniforms", file, lineno);
}

int ssao_pipe_producer(const ssao_pipe *p, const char *output)
{
    for (int i = 0; i < p->pass_count; i++)
        if (strcmp(p->passes[i].output, output) == 0)
            return i;
    return -1;
}

int ssao_pipe_parse(const char *text, const char *file, ssao_pipe *out, ao_error *err)
{
    ao_error pr = {0}; /* every problem of the file, one line */
    memset(out, 0, sizeof *out);
    int lineno = 0;
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, '\n');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char line[1024];
        lineno++;
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), p);
        p += len + (end ? 1 : 0);
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char first[32] = "";
        if (sscanf(line, "%31s", first) != 1)
            continue;
        if (strcmp(first, "pass") != 0) {
            ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: '%s': lines start with 'pass'", file, lineno, first);
            continue;
        }
        if (out->pass_count == PIPE_MAX_PASSES) {
            ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: at most %d passes", file, lineno, PIPE_MAX_PASSES);
            break;
        }
        parse_pass(line, lineno, file, &out->passes[out->pass_count++], &pr);
    }
    if (out->pass_count == 0 && pr.code == AO_OK)
        ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: no passes", file, lineno);
    /* References: entities, or outputs of earlier passes, of the right kind. */
    for (int i = 0; i < out->pass_count; i++) {
        pipe_pass *ps = &out->passes[i];
        int entities = 0, textures = 0;
        for (int k = 0; k < ps->input_count; k++) {
            const char *in = ps->inputs[k];
            if (strncmp(in, "entities:", 9) == 0) {
                if (strcmp(in + 9, "ssao") != 0)
                    ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: inputs: '%s' is not entities:ssao", file, ps->line, in);
                entities++;
                continue;
            }
            int src = ssao_pipe_producer(out, in);
            if (src < 0 || src >= i)
                ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: inputs: '%s' is not the output of an earlier pass", file, ps->line, in);
            textures++;
        }
        if (shader_entities[ps->shader] != entities || shader_textures[ps->shader] != textures)
            ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: inputs: shader %s takes %s%s", file, ps->line, shader_names[ps->shader],
                    shader_entities[ps->shader] ? "entities:ssao" : "",
                    shader_textures[ps->shader] ? (shader_entities[ps->shader] ? " and one framebuffer" : "one framebuffer") : "");
        for (int j = 0; j < i; j++)
            if (strcmp(out->passes[j].output, ps->output) == 0)
                ao_error_add(&pr, AO_ERR_INPUT, "%s:%d: output: '%s' is already written by pass %s", file, ps->line, ps->output,
                        out->passes[j].name);
    }
    if (pr.code) {
        ao_error_set(err, pr.code, "%s", pr.msg);
        return -1;
    }
    return 0;
}

void ssao_pipe_bypass(ssao_pipe *p, int index)
{
    pipe_pass gone = p->passes[index];
    for (int i = 0; i < p->pass_count; i++)
        for (int k = 0; k < p->passes[i].input_count; k++)
            if (strcmp(p->passes[i].inputs[k], gone.output) == 0)
                snprintf(p->passes[i].inputs[k], PIPE_NAME_MAX, "%s", gone.inputs[0]);
    memmove(&p->passes[index], &p->passes[index + 1],
            (size_t)(p->pass_count - index - 1) * sizeof *p->passes);
    p->pass_count--;
}

int ssao_pipe_cull(const ssao_pipe *p, const char *const *wanted, int count,
                   int keep[PIPE_MAX_PASSES], ao_error *err)
{
    memset(keep, 0, PIPE_MAX_PASSES * sizeof *keep);
    int stack[PIPE_MAX_PASSES * PIPE_MAX_INPUTS + 8], top = 0;
    for (int i = 0; i < count; i++) {
        int src = ssao_pipe_producer(p, wanted[i]);
        if (src < 0) {
            ao_error_set(err, AO_ERR_INPUT, "pipe: no pass writes '%s'", wanted[i]);
            return -1;
        }
        stack[top++] = src;
    }
    while (top > 0) {
        int i = stack[--top];
        if (keep[i])
            continue;
        keep[i] = 1;
        for (int k = 0; k < p->passes[i].input_count; k++) {
            int src = ssao_pipe_producer(p, p->passes[i].inputs[k]);
            if (src >= 0 && !keep[src])
                stack[top++] = src;
        }
    }
    return 0;
}
