#include "ssao.h"
#include "meta_keys.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fsutil.h"
#include "progress.h"
#include "ssao_embedded.h"
#include "ssao_gl.h"
#include "ssao_pipe.h"

_Static_assert(SSAO_TIMED_PASSES == PIPE_MAX_PASSES, "a timed frame holds every pass");
#include "build_id.h"
#include "version.h"


struct ssao_renderer {
    ssao_context *ctx;
    const ssao_gl *gl;
    ssao_desc d;
    camera cam;
    const scene *s;
    ssao_pipe pipe;
    int keep[PIPE_MAX_PASSES];
    int width, height;
    GLuint fbo[PIPE_MAX_PASSES], tex[PIPE_MAX_PASSES], program[PIPE_MAX_PASSES];
    GLuint normal_tex;                /* AO pass attachment 1, when asked */
    GLuint phong_depth, noao_fbo, noao_tex;
    GLuint vao_empty, vao_mesh, vbo[4], ibo, kernel_ssbo, noise_tex;
    /* The mesh's draws: opaque triangles first, then one draw per alpha
     * mask (its texture on unit MASK_UNIT, its fragments discarded where
     * the scene's mask cuts them). */
    struct mesh_draw { GLsizei first, count; int mask; } *draws;
    int draw_count;
    GLuint *mask_tex;
    GLsizei mask_tex_count;
    float view_proj[16], proj[16], inv_proj[16], inv_view_proj[16];
    /* Temporal accumulation (desc.accumulate): the blend of this frame's AO
     * map and the last frame's result, ping-ponged; the last frame's view
     * and projection; whether there is a last frame. */
    GLuint hist_prog, hist_tex[2], hist_fbo[2];
    int hist_cur, hist_valid, ao_map_pass, depth_pass;
    float prev_view_proj[16];
    /* The last render's world-to-clip, for a user shader's u_prev_view_proj. */
    float last_view_proj[16];
    int has_prev;
    ssao_frame_time *frames;          /* the last render's timed frames (repeat) */
    GLuint queries[PIPE_MAX_PASSES];  /* GL_TIME_ELAPSED, with timer queries */
    int use_queries;                  /* GPU timer queries are the measure */
    int use_cpu;                      /* the process's CPU time is the measure */
    int warm;                         /* has rendered a frame: shaders are compiled */
    char resources[512];
};

/* An embedded file by its name ("" when none: a table entry naming a file
 * that ssao/shaders lacks fails to compile, with the name in the error). */
static const char *embedded(const char *name)
{
    for (size_t i = 0; name && i < sizeof ssao_embedded / sizeof *ssao_embedded; i++)
        if (strcmp(ssao_embedded[i].name, name) == 0)
            return ssao_embedded[i].text;
    return "";
}

/* The built-in sources of a pass stage: up to two strings, compiled as one
 * (a method's shader behind its prelude: horizon_common.glsl). */
static int pass_sources(pipe_shader s, int fragment, ssao_method method, const char *src[2])
{
    src[1] = NULL;
    switch (s) {
    case PIPE_DEPTH: src[0] = fragment ? ssao_src_depth_frag : ssao_src_depth_vert; return 1;
    case PIPE_AO:
        if (!fragment) {
            src[0] = ssao_src_fullscreen_vert;
            return 1;
        }
        const ssao_method_info *mi = ssao_method_get(method);
        if (!mi->prelude) {
            src[0] = embedded(mi->fragment);
            return 1;
        }
        src[0] = embedded(mi->prelude);
        src[1] = embedded(mi->fragment);
        return 2;
    case PIPE_BLUR: src[0] = fragment ? ssao_src_blur_frag : ssao_src_fullscreen_vert; return 1;
    case PIPE_PHONG: src[0] = fragment ? ssao_src_phong_frag : ssao_src_phong_vert; return 1;
    case PIPE_HISTORY: src[0] = fragment ? ssao_src_history_frag : ssao_src_fullscreen_vert; return 1;
    }
    src[0] = "";
    return 1;
}

/* A driver's compile log ("0:12(3): error: ...") with the user's file
 * and line in front, on one line. */
static void user_shader_error(const char *file, const char *log, ao_error *err)
{
    int line = 0, col = 0;
    const char *msg = log;
    if (sscanf(log, "0:%d(%d):", &line, &col) == 2) {
        msg = strchr(log, ':');
        msg = msg ? strchr(msg + 1, ':') : NULL;
        msg = msg ? msg + 1 : log;
    }
    while (*msg == ' ')
        msg++;
    char one[400];
    snprintf(one, sizeof one, "%s", msg);
    one[strcspn(one, "\n")] = '\0';
    if (line > 0)
        ao_error_set(err, AO_ERR_INPUT, "%s:%d: %s", file, line, one);
    else
        ao_error_set(err, AO_ERR_INPUT, "%s: %s", file, one);
}

/* The uniforms the renderer sets in every ao pass (draw_pass): a user
 * shader may use any of them, and needs none from the pipe. */
static const char *const AO_UNIFORMS[] = {
    "u_proj",    "u_inv_proj",    "u_noise_scale", "u_texel",       "u_radius",
    "u_noise_on", "u_reversed",   "u_normal_mode", "u_bias_depth",  "u_normal_offset",
    "u_frame",   "u_view_proj",   "u_prev_view_proj"};

static int is_sampler(GLenum type)
{
    return type == GL_SAMPLER_2D || type == GL_SAMPLER_2D_SHADOW || type == GL_SAMPLER_CUBE ||
           type == GL_SAMPLER_3D || type == GL_INT_SAMPLER_2D || type == GL_UNSIGNED_INT_SAMPLER_2D;
}

/* A program's active uniform k: its name into name[PIPE_NAME_MAX + 16],
 * its type returned. */
static GLenum active_uniform(const ssao_gl *gl, GLuint prog, GLint k, char *name)
{
    GLint size = 0;
    GLenum type = 0;
    name[0] = '\0';
    gl->GetActiveUniform(prog, (GLuint)k, PIPE_NAME_MAX + 16, NULL, &size, &type, name);
    return type;
}

/* The type a program declares a uniform of (0 when it has none). */
static GLenum uniform_type(const ssao_gl *gl, GLuint prog, const char *want)
{
    GLint count = 0;
    gl->GetProgramiv(prog, GL_ACTIVE_UNIFORMS, &count);
    char name[PIPE_NAME_MAX + 16];
    for (GLint k = 0; k < count; k++) {
        GLenum type = active_uniform(gl, prog, k, name);
        if (strcmp(name, want) == 0)
            return type;
    }
    return 0;
}

/* A pass's uniform.NAME by the type its shader declares: a float, or an
 * int, uint or bool (a sample count need not be cast in the shader);
 * check_user_uniforms has checked that the value is one. */
static void set_pass_uniform(const ssao_gl *gl, GLuint prog, const char *name, float v)
{
    GLint at = gl->GetUniformLocation(prog, name);
    switch (uniform_type(gl, prog, name)) {
    case GL_INT: case GL_BOOL: gl->Uniform1i(at, (GLint)v); break;
    case GL_UNSIGNED_INT: gl->Uniform1ui(at, (GLuint)v); break;
    default: gl->Uniform1f(at, v); break;
    }
}

/* A value a uniform of this type holds exactly: NULL, or what it is not. */
static const char *uniform_value_error(GLenum type, float v)
{
    if (type == GL_BOOL && v != 0 && v != 1)
        return "a bool: 0 or 1";
    if ((type == GL_INT || type == GL_UNSIGNED_INT) && (v != floorf(v) || fabsf(v) > 16777216.0f))
        return type == GL_INT ? "an int: a whole number" : "a uint: a whole number";
    if (type == GL_UNSIGNED_INT && v < 0)
        return "a uint: not negative";
    return NULL;
}

/* A user shader's uniforms against the pipe's: every uniform.NAME the pipe
 * sets must be an active uniform of the linked program (a typo would set
 * nothing: AO 1 everywhere, silently), and every active uniform of the
 * program that neither the renderer nor the pipe sets is an error too (it
 * would read 0). Samplers are bound by unit, not set. */
static int check_user_uniforms(const ssao_gl *gl, const pipe_pass *ps, const char *pipe_file, GLuint prog,
                               ao_error *err)
{
    for (int u = 0; u < ps->uniform_count; u++) {
        if (gl->GetUniformLocation(prog, ps->uniform_names[u]) < 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: pass %s: uniform.%s: %s has no active uniform of that "
                         "name (a typo? or declared and never used, which the compiler removes)",
                         pipe_file ? pipe_file : "the pipe", ps->name, ps->uniform_names[u], ps->fragment);
            return -1;
        }
        GLenum type = uniform_type(gl, prog, ps->uniform_names[u]);
        const char *bad = uniform_value_error(type, ps->uniform_values[u]);
        if (bad) {
            ao_error_set(err, AO_ERR_INPUT, "%s: pass %s: uniform.%s: %g: %s declares it %s",
                         pipe_file ? pipe_file : "the pipe", ps->name, ps->uniform_names[u],
                         (double)ps->uniform_values[u], ps->fragment, bad);
            return -1;
        }
        if (type != GL_FLOAT && type != GL_INT && type != GL_UNSIGNED_INT && type != GL_BOOL) {
            ao_error_set(err, AO_ERR_INPUT, "%s: pass %s: uniform.%s: %s declares it of a type a "
                         "single number cannot set (float, int, uint or bool)",
                         pipe_file ? pipe_file : "the pipe", ps->name, ps->uniform_names[u], ps->fragment);
            return -1;
        }
    }
    GLint count = 0;
    gl->GetProgramiv(prog, GL_ACTIVE_UNIFORMS, &count);
    for (GLint k = 0; k < count; k++) {
        char name[PIPE_NAME_MAX + 16];
        GLenum type = active_uniform(gl, prog, k, name);
        if (is_sampler(type) || strncmp(name, "gl_", 3) == 0)
            continue;
        int set = 0;
        for (size_t i = 0; i < sizeof AO_UNIFORMS / sizeof *AO_UNIFORMS && !set; i++)
            set = strcmp(name, AO_UNIFORMS[i]) == 0;
        /* A user shader runs as the design's SSAO: its settings' uniforms. */
        const ssao_method_info *mi = &SSAO_METHODS[SSAO_METHOD_SSAO];
        for (int k = 0; k < mi->param_count && !set; k++)
            set = strcmp(name, mi->param[k].uniform) == 0;
        for (int u = 0; u < ps->uniform_count && !set; u++)
            set = strcmp(name, ps->uniform_names[u]) == 0;
        if (!set) {
            ao_error_set(err, AO_ERR_INPUT, "%s: uniform %s is used but nothing sets it: give it a value "
                         "in %s's pass %s (uniform.%s=VALUE)", ps->fragment, name,
                         pipe_file ? pipe_file : "the pipe", ps->name, name);
            return -1;
        }
    }
    return 0;
}

/* The program of a pass: the built-in shaders, or for an ao pass with
 * fragment=FILE the user's fragment shader behind the full-screen vertex
 * shader. A user shader that does not compile or link is bad input. */
static GLuint compile(const ssao_gl *gl, const pipe_pass *ps, ssao_method method, ao_error *err)
{
    char *user = NULL;
    if (ps->fragment[0] && !(user = fs_read_all(ps->fragment, FS_MAX_CONFIG, NULL, err)))
        return 0;
    GLuint prog = gl->CreateProgram();
    for (int stage = 0; stage < 2; stage++) {
        GLuint sh = gl->CreateShader(stage ? GL_FRAGMENT_SHADER : GL_VERTEX_SHADER);
        const char *src[2] = {user, NULL};
        int count = stage && user ? 1 : pass_sources(ps->shader, stage, method, src);
        gl->ShaderSource(sh, count, src, NULL);
        gl->CompileShader(sh);
        GLint ok = 0;
        gl->GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[1024] = "";
            gl->GetShaderInfoLog(sh, sizeof log, NULL, log);
            if (stage && user)
                user_shader_error(ps->fragment, log, err);
            else
                ao_error_set(err, AO_ERR_INTERNAL, "shader compile failed: %s", log);
            gl->DeleteShader(sh);
            gl->DeleteProgram(prog);
            free(user);
            return 0;
        }
        gl->AttachShader(prog, sh);
        gl->DeleteShader(sh);
    }
    gl->LinkProgram(prog);
    GLint ok = 0;
    gl->GetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[1024] = "";
        gl->GetProgramInfoLog(prog, sizeof log, NULL, log);
        if (user)
            user_shader_error(ps->fragment, log, err);
        else
            ao_error_set(err, AO_ERR_INTERNAL, "shader link failed: %s", log);
        gl->DeleteProgram(prog);
        free(user);
        return 0;
    }
    free(user);
    return prog;
}

static GLuint make_texture(const ssao_gl *gl, GLint internal, GLenum format, GLenum type, int w,
                           int h, GLint filter, GLint wrap, const void *data)
{
    GLuint t;
    gl->GenTextures(1, &t);
    gl->BindTexture(GL_TEXTURE_2D, t);
    gl->TexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, data);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
    return t;
}

static GLuint make_fbo(const ssao_gl *gl, GLuint colour0, GLuint colour1, GLuint depth)
{
    GLuint f;
    gl->GenFramebuffers(1, &f);
    gl->BindFramebuffer(GL_FRAMEBUFFER, f);
    GLenum bufs[2] = {GL_NONE, GL_NONE};
    int n = 0;
    if (colour0) {
        gl->FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour0, 0);
        bufs[n++] = GL_COLOR_ATTACHMENT0;
    }
    if (colour1) {
        gl->FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, colour1, 0);
        bufs[n++] = GL_COLOR_ATTACHMENT1;
    }
    if (depth)
        gl->FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
    gl->DrawBuffers(n ? n : 1, bufs);
    return f;
}

static void to_float16(const double *m, float *out)
{
    for (int i = 0; i < 16; i++)
        out[i] = (float)m[i];
}

/* The view and projection of cam into the renderer (its size unchanged). */
static void set_matrices(ssao_renderer *r, const camera *cam)
{
    double v[16], p[16], vp[16], ip[16];
    camera_view_matrix(cam, v);
    camera_proj_matrix(cam, r->d.reversed_z, p);
    mat4_mul(p, v, vp);
    mat4_invert(p, ip);
    to_float16(vp, r->view_proj);
    to_float16(p, r->proj);
    to_float16(ip, r->inv_proj);
    double ivp[16];
    mat4_invert(vp, ivp);
    to_float16(ivp, r->inv_view_proj);
    r->cam = *cam;
}

/* Texture unit of the alpha masks: above every framebuffer input. */
#define MASK_UNIT 7

static int upload_masks(ssao_renderer *r)
{
    const ssao_gl *gl = r->gl;
    const scene *s = r->s;
    if (s->mask_count == 0)
        return 0;
    r->mask_tex = calloc(s->mask_count, sizeof *r->mask_tex);
    if (!r->mask_tex)
        return -1;
    r->mask_tex_count = (GLsizei)s->mask_count;
    static const GLint wraps[] = {GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT};
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (uint32_t m = 0; m < s->mask_count; m++) {
        const scene_mask *mk = &s->masks[m];
        /* Row 0 of the image is v = 0 and GL's first row is t = 0: uploaded
         * as it is, the texture samples as glTF says (and as
         * scene_mask_texel does). GL_NEAREST, no mipmaps: the same texel
         * for both renderers. */
        r->mask_tex[m] = make_texture(gl, GL_R8, GL_RED, GL_UNSIGNED_BYTE, mk->width, mk->height,
                                      GL_NEAREST, wraps[mk->wrap_s], mk->alpha);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wraps[mk->wrap_t]);
    }
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    return 0;
}

static int upload_mesh(ssao_renderer *r, ao_error *err)
{
    const ssao_gl *gl = r->gl;
    const scene *s = r->s;
    uint32_t n = scene_ssao_triangle_count(s);
    uint32_t *idx = malloc(((size_t)n * 3 + 1) * sizeof *idx);
    uint32_t *tri = malloc(((size_t)n + 1) * sizeof *tri), *ent = malloc(((size_t)n + 1) * sizeof *ent);
    size_t *at = calloc((size_t)s->mask_count + 2, sizeof *at);
    float *colour = NULL;
    int phong = r->d.want_phong;
    if (phong)
        colour = calloc((size_t)s->vertex_count * 3 + 1, sizeof *colour);
    r->draws = calloc((size_t)s->mask_count + 1, sizeof *r->draws);
    if (!idx || !tri || !ent || !at || (phong && !colour) || !r->draws || upload_masks(r) != 0) {
        free(idx), free(tri), free(ent), free(at), free(colour);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    /* One draw per mask, the opaque triangles (mask -1) first, each in
     * entity order: counted, then placed (slot m + 1 is mask m's). */
    scene_ssao_triangles(s, tri, ent);
    for (uint32_t i = 0; i < n; i++)
        at[(s->triangle_mask ? s->triangle_mask[tri[i]] : -1) + 2]++;
    for (uint32_t m = 0; m <= s->mask_count; m++) {
        if (at[m + 1] > 0)
            r->draws[r->draw_count++] = (struct mesh_draw){(GLsizei)(at[m] * 3),
                                                           (GLsizei)(at[m + 1] * 3), (int)m - 1};
        at[m + 1] += at[m]; /* at[m]: where slot m's triangles start */
    }
    for (uint32_t i = 0; i < n; i++) {
        size_t k = 3 * at[(s->triangle_mask ? s->triangle_mask[tri[i]] : -1) + 1]++;
        for (int c = 0; c < 3; c++) {
            uint32_t v = s->indices[(size_t)tri[i] * 3 + c];
            idx[k + c] = v;
            if (colour)
                memcpy(&colour[(size_t)v * 3], s->entities[ent[i]].base_color, 3 * sizeof(float));
        }
    }
    size_t k = (size_t)n * 3;
    free(tri), free(ent), free(at);
    gl->GenVertexArrays(1, &r->vao_mesh);
    gl->BindVertexArray(r->vao_mesh);
    gl->GenBuffers(4, r->vbo);
    const float *arrays[4] = {s->positions, phong ? s->normals : NULL, colour, s->uvs};
    for (int a = 0; a < 4; a++) {
        if (!arrays[a])
            continue;
        int comps = a == 3 ? 2 : 3;
        gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[a]);
        gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)s->vertex_count * comps * 4, arrays[a],
                       GL_STATIC_DRAW);
        gl->EnableVertexAttribArray((GLuint)a);
        gl->VertexAttribPointer((GLuint)a, comps, GL_FLOAT, GL_FALSE, comps * 4, NULL);
    }
    gl->GenBuffers(1, &r->ibo);
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    gl->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(k * sizeof *idx), idx, GL_STATIC_DRAW);
    gl->BindVertexArray(0);
    free(idx);
    free(colour);
    return 0;
}

/* Draws the mesh for the depth and Phong passes: each draw with its mask. */
static void draw_mesh(ssao_renderer *r, GLuint prog)
{
    const ssao_gl *gl = r->gl;
    gl->BindVertexArray(r->vao_mesh);
    GLint masked = gl->GetUniformLocation(prog, "u_masked");
    for (int i = 0; i < r->draw_count; i++) {
        const struct mesh_draw *dw = &r->draws[i];
        gl->Uniform1i(masked, dw->mask >= 0);
        if (dw->mask >= 0) {
            const scene_mask *mk = &r->s->masks[dw->mask];
            gl->ActiveTexture(GL_TEXTURE0 + MASK_UNIT);
            gl->BindTexture(GL_TEXTURE_2D, r->mask_tex[dw->mask]);
            gl->Uniform1f(gl->GetUniformLocation(prog, "u_mask_factor"), mk->factor);
            gl->Uniform1f(gl->GetUniformLocation(prog, "u_mask_cutoff"), mk->cutoff);
        }
        gl->DrawElements(GL_TRIANGLES, dw->count, GL_UNSIGNED_INT,
                         (const void *)((size_t)dw->first * sizeof(uint32_t)));
    }
}

/* The kernel (in a storage buffer: any size, past the uniform limit) and
 * the rotation texture, from the desc's sizes and seed; replaces old ones. */
static int upload_samples(ssao_renderer *r, ao_error *err)
{
    const ssao_gl *gl = r->gl;
    const ssao_desc *d = &r->d;
    int kernel_size = ssao_desc_kernel(d);
    float *kernel = malloc((size_t)kernel_size * 4 * sizeof(float));
    if (!kernel) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    ssao_make_kernel(kernel_size, d->seed, kernel);
    if (r->kernel_ssbo)
        gl->DeleteBuffers(1, &r->kernel_ssbo);
    gl->GenBuffers(1, &r->kernel_ssbo);
    gl->BindBuffer(GL_SHADER_STORAGE_BUFFER, r->kernel_ssbo);
    gl->BufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)kernel_size * 16, kernel,
                   GL_STATIC_DRAW);
    free(kernel);
    int ns = d->noise_size > 0 ? d->noise_size : 1;
    float noise[64 * 64 * 2] = {1, 0};
    if (d->noise_size > 0)
        ssao_make_noise(ns, ssao_noise_seed(d), noise);
    if (r->noise_tex)
        gl->DeleteTextures(1, &r->noise_tex);
    r->noise_tex = make_texture(gl, GL_RG32F, GL_RG, GL_FLOAT, ns, ns, GL_NEAREST, GL_REPEAT, noise);
    return 0;
}

/* The desc's own AO shader and uniforms over the pipe's ao pass (a
 * sweep's user method): its fragment instead of the pass's, its values
 * over the pass's of the same name, the others added. */
static int apply_desc_shader(pipe_pass *ps, const ssao_desc *d, const char *file, ao_error *err)
{
    if (d->ao_fragment) {
        if (strlen(d->ao_fragment) >= sizeof ps->fragment) {
            ao_error_set(err, AO_ERR_INPUT, "%s: the fragment shader's path is too long", d->ao_fragment);
            return -1;
        }
        snprintf(ps->fragment, sizeof ps->fragment, "%s", d->ao_fragment);
    }
    for (int u = 0; u < d->uniform_count; u++) {
        int k = 0;
        while (k < ps->uniform_count && strcmp(ps->uniform_names[k], d->uniform_names[u]) != 0)
            k++;
        if (k == PIPE_MAX_UNIFORMS) {
            ao_error_set(err, AO_ERR_INPUT, "%s: pass %s: more than %d uniforms with the sweep's",
                         file, ps->name, PIPE_MAX_UNIFORMS);
            return -1;
        }
        if (k == ps->uniform_count)
            snprintf(ps->uniform_names[ps->uniform_count++], PIPE_NAME_MAX, "%s", d->uniform_names[u]);
        ps->uniform_values[k] = d->uniform_values[u];
    }
    if ((d->ao_fragment || d->uniform_count) && !ps->fragment[0]) {
        ao_error_set(err, AO_ERR_INPUT, "%s: pass %s: uniforms of a user shader, but the pass runs "
                     "the built-in one (give a fragment shader)", file, ps->name);
        return -1;
    }
    return 0;
}

/* Pass i's textures and framebuffer, by its output's format (the AO pass
 * with the normals' attachment when asked); returns the format's name. */
static const char *make_targets(ssao_renderer *r, int i, int ao_pass)
{
    const ssao_gl *gl = r->gl;
    const ssao_desc d = r->d;
    const pipe_pass *ps = &r->pipe.passes[i];
    const char *fmt = "";
    if (ps->format == PIPE_FMT_DEPTH) {
        int f32 = d.depth_format == SSAO_DEPTH_F32;
        r->tex[i] = make_texture(gl, f32 ? GL_DEPTH_COMPONENT32F : GL_DEPTH_COMPONENT24,
                                 GL_DEPTH_COMPONENT, f32 ? GL_FLOAT : GL_UNSIGNED_INT, r->width,
                                 r->height, GL_NEAREST, GL_CLAMP_TO_EDGE, NULL);
        r->fbo[i] = make_fbo(gl, 0, 0, r->tex[i]);
        fmt = f32 ? "depth32f" : "depth24";
    } else if (ps->format == PIPE_FMT_R32F) {
        r->tex[i] = make_texture(gl, GL_R32F, GL_RED, GL_FLOAT, r->width, r->height, GL_NEAREST,
                                 GL_CLAMP_TO_EDGE, NULL);
        if (i == ao_pass && d.want_normals)
            r->normal_tex = make_texture(gl, GL_RGBA32F, GL_RGBA, GL_FLOAT, r->width, r->height,
                                         GL_NEAREST, GL_CLAMP_TO_EDGE, NULL);
        r->fbo[i] = make_fbo(gl, r->tex[i], i == ao_pass ? r->normal_tex : 0, 0);
        fmt = r->normal_tex && i == ao_pass ? "r32f+normals rgba32f" : "r32f";
    } else {
        r->tex[i] = make_texture(gl, GL_RGBA32F, GL_RGBA, GL_FLOAT, r->width, r->height,
                                 GL_NEAREST, GL_CLAMP_TO_EDGE, NULL);
        r->phong_depth = make_texture(gl, GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT,
                                      r->width, r->height, GL_NEAREST, GL_CLAMP_TO_EDGE, NULL);
        r->fbo[i] = make_fbo(gl, r->tex[i], 0, r->phong_depth);
        r->noao_tex = make_texture(gl, GL_RGBA32F, GL_RGBA, GL_FLOAT, r->width, r->height,
                                   GL_NEAREST, GL_CLAMP_TO_EDGE, NULL);
        r->noao_fbo = make_fbo(gl, r->noao_tex, 0, r->phong_depth);
        fmt = "rgba32f";
    }
    return fmt;
}

/* The accumulation's program and its two targets, over the pipe's AO map
 * (the last kept AO or blur pass, as the render reads it) and depth. */
static int make_history(ssao_renderer *r, const char *file, ao_error *err)
{
    const ssao_gl *gl = r->gl;
    r->ao_map_pass = r->depth_pass = -1;
    for (int i = 0; i < r->pipe.pass_count; i++) {
        pipe_shader sh = r->pipe.passes[i].shader;
        if (r->keep[i] && (sh == PIPE_AO || sh == PIPE_BLUR))
            r->ao_map_pass = i;
        if (r->keep[i] && sh == PIPE_DEPTH && r->depth_pass < 0)
            r->depth_pass = i;
    }
    if (r->ao_map_pass < 0 || r->depth_pass < 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: --accumulate needs a depth pass and an AO pass", file);
        return -1;
    }
    pipe_pass hp = {.shader = PIPE_HISTORY};
    if (!(r->hist_prog = compile(gl, &hp, r->d.method, err)))
        return -1;
    for (int k = 0; k < 2; k++) {
        r->hist_tex[k] = make_texture(gl, GL_R32F, GL_RED, GL_FLOAT, r->width, r->height, GL_LINEAR,
                                      GL_CLAMP_TO_EDGE, NULL);
        r->hist_fbo[k] = make_fbo(gl, r->hist_tex[k], 0, 0);
        if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            ao_error_set(err, AO_ERR_INTERNAL, "the accumulation's framebuffer is incomplete");
            return -1;
        }
    }
    return 0;
}

ssao_renderer *ssao_renderer_create(const scene *s, const camera *cam, const ssao_desc *desc_in,
                                    ao_error *err)
{
    ssao_desc d = ssao_desc_resolve(*desc_in);
    if (ssao_desc_check(&d, err) != 0)
        return NULL;
    if (d.want_phong && !s->normals) {
        ao_error_set(err, AO_ERR_INTERNAL, "the Phong composite needs the scene's normals");
        return NULL;
    }
    ssao_renderer *r = calloc(1, sizeof *r);
    if (!r) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    r->d = d;
    r->cam = *cam;
    r->s = s;
    r->width = cam->width;
    r->height = cam->height;

    /* The pipe: parse, pass a switched-off blur through, cull. */
    const char *file = d.pipe_path ? d.pipe_path : "ssao/default.pipe";
    char *text = d.pipe_path ? fs_read_all(d.pipe_path, FS_MAX_CONFIG, NULL, err) : NULL;
    int bad = d.pipe_path && !text;
    bad = bad || ssao_pipe_parse(text ? text : ssao_src_default_pipe, file, &r->pipe, err) != 0;
    free(text);
    if (bad) {
        free(r);
        return NULL;
    }
    int ao_pass = -1, blur_pass = -1, phong_pass = -1;
    for (int i = 0; i < r->pipe.pass_count; i++)
        if (r->pipe.passes[i].ao && ao_pass < 0)
            ao_pass = i;
    if (ao_pass < 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: no pass has ao=yes", file);
        free(r);
        return NULL;
    }
    if (apply_desc_shader(&r->pipe.passes[ao_pass], &d, file, err) != 0) {
        free(r);
        return NULL;
    }
    if (d.blur_size < 0)
        for (int i = r->pipe.pass_count - 1; i >= 0; i--)
            if (r->pipe.passes[i].shader == PIPE_BLUR) {
                ssao_pipe_bypass(&r->pipe, i);
                ao_pass -= i < ao_pass;
            }
    /* The AO map is the last r32f output derived from the AO pass. */
    int ao_map = ao_pass;
    for (int i = ao_pass + 1; i < r->pipe.pass_count; i++)
        if (r->pipe.passes[i].shader == PIPE_BLUR)
            ao_map = blur_pass = i;
        else if (r->pipe.passes[i].shader == PIPE_PHONG && phong_pass < 0)
            phong_pass = i;
    const char *wanted[3];
    int nw = 0;
    wanted[nw++] = r->pipe.passes[ao_map].output;
    wanted[nw++] = r->pipe.passes[ao_pass].output;
    if (d.want_phong) {
        if (phong_pass < 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: --phong needs a phong pass", file);
            free(r);
            return NULL;
        }
        wanted[nw++] = r->pipe.passes[phong_pass].output;
    }
    if (ssao_pipe_cull(&r->pipe, wanted, nw, r->keep, err) != 0) {
        ao_error_prefix(err, "%s: ", file);
        free(r);
        return NULL;
    }

    r->ctx = ssao_context_create(r->width, r->height, d.threads, d.gl, d.gpu, err);
    if (!r->ctx) {
        free(r);
        return NULL;
    }
    const ssao_gl *gl = r->gl = ssao_context_gl(r->ctx);
    {
        const char *rn = (const char *)gl->GetString(GL_RENDERER);
        int software = rn && (strstr(rn, "llvmpipe") || strstr(rn, "softpipe"));
        r->use_queries = d.timer == SSAO_TIMER_QUERY || (d.timer == SSAO_TIMER_AUTO && !software);
        r->use_cpu = d.timer == SSAO_TIMER_CPU || (d.timer == SSAO_TIMER_AUTO && software);
    }
    if (d.reversed_z)
        gl->ClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    set_matrices(r, cam);
    gl->GenVertexArrays(1, &r->vao_empty); /* a core profile needs a VAO even without attributes */
    if (upload_mesh(r, err) != 0) {
        ssao_renderer_destroy(r);
        return NULL;
    }

    size_t rl = 0;
    for (int i = 0; i < r->pipe.pass_count; i++) {
        if (!r->keep[i])
            continue;
        pipe_pass *ps = &r->pipe.passes[i];
        if (!(r->program[i] = compile(gl, ps, r->d.method, err)) ||
            (ps->fragment[0] && check_user_uniforms(gl, ps, d.pipe_path, r->program[i], err) != 0)) {
            ssao_renderer_destroy(r);
            return NULL;
        }
        const char *fmt = make_targets(r, i, ao_pass);
        if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            ao_error_set(err, AO_ERR_INTERNAL, "framebuffer %s is incomplete", ps->output);
            ssao_renderer_destroy(r);
            return NULL;
        }
        rl += (size_t)snprintf(r->resources + rl, rl < sizeof r->resources ? sizeof r->resources - rl : 0,
                               "%s%s(%s %dx%d)", rl ? "," : "", ps->output, fmt, r->width, r->height);
        if (ps->ao && upload_samples(r, err) != 0) {
            ssao_renderer_destroy(r);
            return NULL;
        }
    }
    if (d.accumulate > 0 && make_history(r, file, err) != 0) {
        ssao_renderer_destroy(r);
        return NULL;
    }
    if (gl->GetError() != GL_NO_ERROR) {
        ao_error_set(err, AO_ERR_INTERNAL, "OpenGL error while building the pipeline");
        ssao_renderer_destroy(r);
        return NULL;
    }
    return r;
}

static GLint loc(const ssao_gl *gl, GLuint prog, const char *name)
{
    return gl->GetUniformLocation(prog, name);
}

static void draw_pass(ssao_renderer *r, int i, GLuint fbo, int ao_on)
{
    const ssao_gl *gl = r->gl;
    const ssao_desc *d = &r->d;
    pipe_pass *ps = &r->pipe.passes[i];
    GLuint prog = r->program[i];
    gl->BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl->Viewport(0, 0, r->width, r->height);
    gl->UseProgram(prog);
    int uses_depth = ps->shader == PIPE_DEPTH || ps->shader == PIPE_PHONG;
    if (uses_depth) {
        gl->Enable(GL_DEPTH_TEST);
        gl->DepthMask(GL_TRUE);
        gl->DepthFunc(d->reversed_z ? GL_GREATER : GL_LESS);
        gl->ClearDepth(d->reversed_z ? 0.0 : 1.0);
    } else {
        gl->Disable(GL_DEPTH_TEST);
    }
    if (ps->clear) {
        gl->ClearColor(ps->shader == PIPE_PHONG ? 0.0f : 1.0f, 0, 0, 0);
        gl->Clear(GL_COLOR_BUFFER_BIT | (uses_depth ? GL_DEPTH_BUFFER_BIT : 0));
    }
    /* Framebuffer inputs are bound as textures 0, 1, ... in order. */
    int unit = 0;
    for (int k = 0; k < ps->input_count; k++) {
        int src = ssao_pipe_producer(&r->pipe, ps->inputs[k]);
        if (src < 0)
            continue;
        gl->ActiveTexture(GL_TEXTURE0 + unit++);
        gl->BindTexture(GL_TEXTURE_2D, r->tex[src]);
    }
    switch (ps->shader) {
    case PIPE_DEPTH:
    case PIPE_PHONG:
        gl->UniformMatrix4fv(loc(gl, prog, "u_view_proj"), 1, GL_FALSE, r->view_proj);
        if (ps->shader == PIPE_PHONG) {
            gl->Uniform1i(loc(gl, prog, "u_ao_on"), ao_on);
            gl->Uniform1f(loc(gl, prog, "u_diffuse_k"), (float)d->diffuse_k);
            gl->Uniform3f(loc(gl, prog, "u_light_dir"), 0.4242641f, 0.8485281f, 0.3162278f);
            gl->Uniform3f(loc(gl, prog, "u_eye"), (float)r->cam.eye[0], (float)r->cam.eye[1],
                          (float)r->cam.eye[2]);
            gl->Uniform2f(loc(gl, prog, "u_viewport"), (float)r->width, (float)r->height);
        }
        draw_mesh(r, prog);
        break;
    case PIPE_AO:
        gl->ActiveTexture(GL_TEXTURE1);
        gl->BindTexture(GL_TEXTURE_2D, r->noise_tex);
        gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r->kernel_ssbo);
        gl->UniformMatrix4fv(loc(gl, prog, "u_proj"), 1, GL_FALSE, r->proj);
        gl->UniformMatrix4fv(loc(gl, prog, "u_inv_proj"), 1, GL_FALSE, r->inv_proj);
        {
            float ns = (float)(d->noise_size > 0 ? d->noise_size : 1);
            gl->Uniform2f(loc(gl, prog, "u_noise_scale"), r->width / ns, r->height / ns);
        }
        gl->Uniform2f(loc(gl, prog, "u_texel"), 1.0f / r->width, 1.0f / r->height);
        /* The method's parameters (ssao_method.h); a user shader, run
         * as the design's SSAO, has the kernel's (u_kernel_size). */
        const ssao_method_info *mi = ssao_method_get(d->method);
        for (int k = 0; k < mi->param_count; k++) {
            if (mi->param[k].type == SSAO_PARAM_REAL)
                gl->Uniform1f(loc(gl, prog, mi->param[k].uniform), (float)d->param[k]);
            else
                gl->Uniform1i(loc(gl, prog, mi->param[k].uniform), (int)d->param[k]);
        }
        gl->Uniform1f(loc(gl, prog, "u_radius"), (float)d->radius);
        gl->Uniform1i(loc(gl, prog, "u_noise_on"), d->noise_size > 0);
        gl->Uniform1i(loc(gl, prog, "u_reversed"), d->reversed_z);
        gl->Uniform1i(loc(gl, prog, "u_normal_mode"), (int)d->normal_method);
        gl->Uniform1f(loc(gl, prog, "u_bias_depth"), (float)d->bias_depth);
        gl->Uniform1f(loc(gl, prog, "u_normal_offset"), (float)d->normal_offset);
        /* Motion, for a shader of its own that filters over time: the
         * frame, this frame's and the last render's world-to-clip (this
         * frame's again on the first). */
        gl->Uniform1i(loc(gl, prog, "u_frame"), (int)d->frame);
        gl->UniformMatrix4fv(loc(gl, prog, "u_view_proj"), 1, GL_FALSE, r->view_proj);
        gl->UniformMatrix4fv(loc(gl, prog, "u_prev_view_proj"), 1, GL_FALSE,
                             r->has_prev ? r->last_view_proj : r->view_proj);
        for (int u = 0; u < r->pipe.passes[i].uniform_count; u++)
            set_pass_uniform(gl, prog, r->pipe.passes[i].uniform_names[u],
                             r->pipe.passes[i].uniform_values[u]);
        gl->BindVertexArray(r->vao_empty);
        gl->DrawArrays(GL_TRIANGLES, 0, 3);
        break;
    case PIPE_BLUR:
        gl->Uniform1i(loc(gl, prog, "u_size"), d->blur_size);
        gl->BindVertexArray(r->vao_empty);
        gl->DrawArrays(GL_TRIANGLES, 0, 3);
        break;
    case PIPE_HISTORY: /* the renderer's own step: draw_history */
        break;
    }
}

/* The temporal accumulation: this frame's AO map and depth, the last
 * frame's result (hist_tex of the other index), into hist_fbo[hist_cur].
 * Every draw of one render reads the same history, so the warm-up and the
 * timed repeats draw the same image; the render then makes it the last
 * frame's. */
static void draw_history(ssao_renderer *r)
{
    const ssao_gl *gl = r->gl;
    GLuint prog = r->hist_prog;
    gl->BindFramebuffer(GL_FRAMEBUFFER, r->hist_fbo[r->hist_cur]);
    gl->Viewport(0, 0, r->width, r->height);
    gl->UseProgram(prog);
    gl->Disable(GL_DEPTH_TEST);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->BindTexture(GL_TEXTURE_2D, r->tex[r->ao_map_pass]);
    gl->ActiveTexture(GL_TEXTURE1);
    gl->BindTexture(GL_TEXTURE_2D, r->tex[r->depth_pass]);
    gl->ActiveTexture(GL_TEXTURE2);
    gl->BindTexture(GL_TEXTURE_2D, r->hist_tex[r->hist_cur ^ 1]);
    gl->UniformMatrix4fv(loc(gl, prog, "u_inv_view_proj"), 1, GL_FALSE, r->inv_view_proj);
    gl->UniformMatrix4fv(loc(gl, prog, "u_prev_view_proj"), 1, GL_FALSE, r->prev_view_proj);
    gl->Uniform1f(loc(gl, prog, "u_alpha"), (float)r->d.accumulate);
    gl->Uniform1i(loc(gl, prog, "u_has_history"), r->hist_valid);
    gl->Uniform1i(loc(gl, prog, "u_reversed"), r->d.reversed_z);
    gl->BindVertexArray(r->vao_empty);
    gl->DrawArrays(GL_TRIANGLES, 0, 3);
}

/* Reads a framebuffer attachment as float rows, flipped so row 0 is the top. */
static void read_back(ssao_renderer *r, GLuint fbo, GLenum attachment, GLenum format, int comps,
                      float *out)
{
    const ssao_gl *gl = r->gl;
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    if (format != GL_DEPTH_COMPONENT)
        gl->ReadBuffer(attachment);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    size_t row = (size_t)r->width * comps;
    float *tmp = malloc(row * r->height * sizeof *tmp);
    if (!tmp)
        return;
    gl->ReadPixels(0, 0, r->width, r->height, format, GL_FLOAT, tmp);
    for (int y = 0; y < r->height; y++)
        memcpy(out + (size_t)y * row, tmp + (size_t)(r->height - 1 - y) * row, row * sizeof *out);
    free(tmp);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Texture fetches per pixel of one pass: machine-independent cost. */
static double fetches_per_pixel(const ssao_renderer *r, const pipe_pass *ps)
{
    const ssao_desc *d = &r->d;
    switch (ps->shader) {
    case PIPE_AO: {
        double base = 1 + (d->normal_method == SSAO_NORMAL_NEAREST ? 4 : 0) + (d->noise_size > 0);
        if (ps->fragment[0])
            return NAN; /* a user's shader reads what it reads: unknown, never guessed */
        return base + ssao_desc_samples(d);
    }
    case PIPE_BLUR: return (double)d->blur_size * d->blur_size;
    case PIPE_PHONG: return 1;
    default: return 0;
    }
}

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* One frame of the kept passes, each between glFinish calls: its wall
 * time, the process's CPU time (llvmpipe's threads are the process's: on a
 * CPU rasteriser the work is CPU time, which waiting for another process
 * does not inflate) and, with timer queries, the GPU's time. With t NULL,
 * an untimed frame. */
static void draw_frame(ssao_renderer *r, ssao_frame_time *t)
{
    const ssao_gl *gl = r->gl;
    if (t && r->use_queries && !r->queries[0]) /* made once, at the first timed frame */
        gl->GenQueries(PIPE_MAX_PASSES, r->queries);
    if (t)
        memset(t, 0, sizeof *t);
    for (int i = 0; i < r->pipe.pass_count; i++) {
        if (!r->keep[i])
            continue;
        gl->Finish();
        double w0 = progress_now(), c0 = cpu_now();
        if (t && r->use_queries)
            gl->BeginQuery(GL_TIME_ELAPSED, r->queries[i]);
        draw_pass(r, i, r->fbo[i], 1);
        if (t && r->use_queries)
            gl->EndQuery(GL_TIME_ELAPSED);
        gl->Finish();
        if (!t)
            continue;
        double wall = progress_now() - w0, cpu = cpu_now() - c0, gpu = 0;
        if (r->use_queries) {
            GLuint64 ns = 0;
            gl->GetQueryObjectui64v(r->queries[i], GL_QUERY_RESULT, &ns);
            gpu = (double)ns * 1e-9;
        }
        double by = r->use_queries ? gpu : r->use_cpu ? cpu : wall;
        t->pass[i] = by;
        /* Like for like: the frame is the AO's own passes; the composite is
         * what a renderer does with AO, timed apart. */
        if (r->pipe.passes[i].shader == PIPE_PHONG) {
            t->composite_seconds += by;
        } else {
            t->seconds += by, t->wall += wall, t->cpu += cpu;
        }
    }
    if (r->hist_prog) { /* part of the AO's frame, by the same clock (no query: no pass slot) */
        gl->Finish();
        double w0 = progress_now(), c0 = cpu_now();
        draw_history(r);
        gl->Finish();
        if (t) {
            double wall = progress_now() - w0, cpu = cpu_now() - c0;
            t->seconds += r->use_cpu ? cpu : wall, t->wall += wall, t->cpu += cpu;
        }
    }
}

/* One warm-up frame on a renderer's first render (llvmpipe compiles
 * shaders at first use; a retuned renderer changes only uniforms and
 * buffers, so it is warm already), then `repeat` timed frames. */
static int run_frames(ssao_renderer *r)
{
    const ssao_desc *d = &r->d;
    free(r->frames);
    if (!(r->frames = calloc((size_t)d->repeat, sizeof *r->frames)))
        return -1;
    progress *prog = d->progress ? progress_begin("render", (uint64_t)(d->repeat + !r->warm)) : NULL;
    for (int frame = r->warm ? 0 : -1; frame < d->repeat; frame++) {
        draw_frame(r, frame < 0 ? NULL : &r->frames[frame]);
        progress_add(prog, 1, 0);
    }
    progress_end(prog);
    return 0;
}

int ssao_renderer_time_frame(ssao_renderer *r, ssao_frame_time *t, ao_error *err)
{
    if (ssao_context_make_current(r->ctx) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "cannot make the GL context current");
        return -1;
    }
    if (!r->warm)
        draw_frame(r, NULL);
    r->warm = 1;
    draw_frame(r, t);
    if (r->gl->GetError() != GL_NO_ERROR) {
        ao_error_set(err, AO_ERR_INTERNAL, "OpenGL error while timing a frame");
        return -1;
    }
    return 0;
}

/* The AO pass's shader, as errors name it. */
static const char *ao_shader_name(const ssao_renderer *r)
{
    for (int i = 0; i < r->pipe.pass_count; i++)
        if (r->keep[i] && r->pipe.passes[i].fragment[0])
            return r->pipe.passes[i].fragment;
    static char name[64];
    snprintf(name, sizeof name, "the built-in %s", ssao_method_get(r->d.method)->fragment);
    return name;
}

/* Every surface pixel's AO, blurred and raw, is a visibility in [0, 1]:
 * whatever shader made it, a NaN or a 7.5 never reaches a metric. With
 * clamp_ao they are clamped (NaN to 0) and counted in the header. */
static int check_ao(const ssao_renderer *r, image *img, float *ao, float *raw, const float *mask,
                    size_t n, ao_error *err)
{
    long bad = 0, nonfinite = 0;
    size_t first = 0;
    for (size_t i = 0; i < n; i++) {
        if (mask[i] == 0.0f)
            continue;
        float *v[2] = {&ao[i], &raw[i]};
        for (int k = 0; k < 2; k++) {
            if (*v[k] >= 0.0f && *v[k] <= 1.0f)
                continue;
            if (!bad++)
                first = i;
            nonfinite += !isfinite(*v[k]);
            if (r->d.clamp_ao)
                *v[k] = isnan(*v[k]) ? 0.0f : *v[k] < 0.0f ? 0.0f : 1.0f;
        }
    }
    if (r->d.clamp_ao) {
        image_set_metaf(img, META_AO_CLAMPED, "%ld", bad);
        return 0;
    }
    if (!bad)
        return 0;
    int user = strstr(ao_shader_name(r), "the built-in") != ao_shader_name(r);
    ao_error_set(err, user ? AO_ERR_INPUT : AO_ERR_INTERNAL,
                 "%s: %ld AO values outside [0, 1] (%ld not finite), the first at pixel (%zu, "
                 "%zu): AO is visibility in [0, 1] (--clamp-ao clamps and records them)",
                 ao_shader_name(r), bad, nonfinite, first % (size_t)r->width,
                 first / (size_t)r->width);
    return -1;
}

/* The image of the passes' outputs: AO (blurred and raw), view depth and
 * mask, the normals and the Phong composites when asked. */
static image *read_outputs(ssao_renderer *r, int ao_map, int ao_pass, int depth_pass, int phong,
                           ao_error *err)
{
    const ssao_desc *d = &r->d;
    image *img = image_create(r->width, r->height, err);
    if (!img)
        return NULL;
    size_t n = (size_t)r->width * r->height;
    float *ao = image_add_channel(img, "ao", 1.0f), *raw = image_add_channel(img, "ao_raw", 1.0f);
    float *depth = image_add_channel(img, "depth", 0.0f), *mask = image_add_channel(img, "mask", 0.0f);
    read_back(r, r->fbo[ao_map], GL_COLOR_ATTACHMENT0, GL_RED, 1, ao);
    read_back(r, r->fbo[ao_pass], GL_COLOR_ATTACHMENT0, GL_RED, 1, raw);
    if (depth_pass >= 0)
        read_back(r, r->fbo[depth_pass], 0, GL_DEPTH_COMPONENT, 1, depth);
    /* Window depth to view depth along the axis, in double. */
    double nr = r->cam.znear, fr = r->cam.zfar;
    for (size_t i = 0; i < n; i++) {
        double w = depth[i];
        int surface = d->reversed_z ? w > 0.0 : w < 1.0;
        mask[i] = surface ? 1.0f : 0.0f;
        if (!surface) {
            depth[i] = 0.0f;
            continue;
        }
        double z = d->reversed_z ? fr * nr / (w * (fr - nr) + nr)
                                 : 2.0 * fr * nr / ((fr + nr) - (2.0 * w - 1.0) * (fr - nr));
        depth[i] = (float)z;
    }
    if (d->want_normals && r->normal_tex) {
        float *rgba = malloc(n * 4 * sizeof *rgba);
        float *nx = image_add_channel(img, "N.x", 0), *ny = image_add_channel(img, "N.y", 0),
              *nz = image_add_channel(img, "N.z", 0);
        if (rgba) {
            read_back(r, r->fbo[ao_pass], GL_COLOR_ATTACHMENT1, GL_RGBA, 4, rgba);
            for (size_t i = 0; i < n; i++)
                nx[i] = rgba[i * 4], ny[i] = rgba[i * 4 + 1], nz[i] = rgba[i * 4 + 2];
        }
        free(rgba);
    }
    if (d->want_phong && phong >= 0) {
        float *rgba = malloc(n * 4 * sizeof *rgba);
        static const char *names[2][3] = {{"phong.R", "phong.G", "phong.B"},
                                          {"phong_noao.R", "phong_noao.G", "phong_noao.B"}};
        for (int v = 0; rgba && v < 2; v++) {
            read_back(r, v ? r->noao_fbo : r->fbo[phong], GL_COLOR_ATTACHMENT0, GL_RGBA, 4, rgba);
            for (int c = 0; c < 3; c++) {
                float *ch = image_add_channel(img, names[v][c], 0);
                for (size_t i = 0; i < n; i++)
                    ch[i] = rgba[i * 4 + c];
            }
        }
        free(rgba);
    }
    /* Never a NaN: the AO of background pixels is 1, depth 0. */
    for (size_t i = 0; i < n; i++)
        if (mask[i] == 0.0f)
            ao[i] = raw[i] = 1.0f;
    if (check_ao(r, img, ao, raw, mask, n, err) != 0) {
        image_destroy(img);
        return NULL;
    }
    return img;
}

/* What produced the image: the settings, the camera, the scene, the
 * shaders and the pipe. */
static void record_settings(const ssao_renderer *r, image *img)
{
    const ssao_gl *gl = r->gl;
    const ssao_desc *d = &r->d;
    image_set_meta(img, META_RENDERER, "ssao (OpenGL, design ssao/README.md)");
    image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
    image_set_meta(img, META_BUILD, ssaoval_build_id);
    image_set_meta(img, META_METHOD, ssao_method_name(d->method));
    const ssao_method_info *mi = ssao_method_get(d->method);
    for (int k = 0; k < mi->param_count; k++) {
        char key[64], v[40];
        snprintf(key, sizeof key, "ssaoval.%s", mi->param[k].key);
        if (mi->param[k].type == SSAO_PARAM_REAL)
            snprintf(v, sizeof v, "%.9g", d->param[k]);
        else
            ssao_param_format(&mi->param[k], d->param[k], 0, v, sizeof v);
        image_set_meta(img, key, v);
    }
    if (d->bias_depth != 0)
        image_set_metaf(img, META_BIAS_DEPTH, "%.9g", d->bias_depth);
    if (d->normal_offset != 0)
        image_set_metaf(img, META_NORMAL_OFFSET, "%.9g", d->normal_offset);
    image_set_metaf(img, META_RADIUS, "%.9g", d->radius);
    if (d->noise_size > 0)
        image_set_metaf(img, META_NOISE, "%d", d->noise_size);
    else
        image_set_meta(img, META_NOISE, "off");
    if (d->blur_size > 0)
        image_set_metaf(img, META_BLUR, "%d (offsets %d..%d)", d->blur_size, -(d->blur_size / 2),
                        d->blur_size - 1 - d->blur_size / 2);
    else
        image_set_meta(img, META_BLUR, "off");
    image_set_metaf(img, META_DIFFUSE_K, "%.9g", d->diffuse_k);
    image_set_meta(img, META_DEPTH_FORMAT, d->depth_format == SSAO_DEPTH_F32 ? "f32" : "u24");
    image_set_meta(img, META_REVERSED_Z, d->reversed_z ? "yes" : "no");
    image_set_meta(img, META_NORMALS, d->normal_method == SSAO_NORMAL_NEAREST ? "nearest" : "derivatives");
    image_set_metaf(img, META_SEED, "%u", d->seed);
    if (d->noise_per_frame)
        image_set_metaf(img, "ssaoval.noise_frame", "%u (the tile drawn for this frame)", d->frame);
    if (d->accumulate > 0)
        image_set_metaf(img, "ssaoval.accumulate", "%.9g (this frame's weight in the blend with the last's)",
                        d->accumulate);
    image_set_metaf(img, META_REPEAT, "%d", d->repeat);
    scene_camera_meta(r->s, &r->cam, img);
    image_set_metaf(img, META_SCENE_HASH, "%016llx", (unsigned long long)r->s->content_hash);
    image_set_metaf(img, META_SHADER_HASH, "%016llx", (unsigned long long)ssao_source_hash());
    image_set_meta(img, META_PIPE, r->d.pipe_path ? r->d.pipe_path : "built-in");
    for (int i = 0; i < r->pipe.pass_count; i++)
        if (r->keep[i] && r->pipe.passes[i].fragment[0]) {
            /* The user's shader is part of what produced the image. */
            image_set_meta(img, META_AO_FRAGMENT, r->pipe.passes[i].fragment);
            image_set_metaf(img, META_AO_FRAGMENT_HASH, "%016llx",
                            (unsigned long long)scene_hash_file(SCENE_HASH_SEED,
                                                                r->pipe.passes[i].fragment));
        }
    /* The pipe's own uniforms and the pipe file's bytes: an edited value is
     * another image, and says so. */
    char uni[1024] = "";
    size_t ul = 0;
    for (int i = 0; i < r->pipe.pass_count; i++)
        for (int u = 0; r->keep[i] && u < r->pipe.passes[i].uniform_count && ul < sizeof uni; u++)
            ul += (size_t)snprintf(uni + ul, sizeof uni - ul, "%s%s.%s=%.9g", ul ? "," : "",
                                   r->pipe.passes[i].name, r->pipe.passes[i].uniform_names[u],
                                   r->pipe.passes[i].uniform_values[u]);
    if (uni[0])
        image_set_meta(img, META_PIPE_UNIFORMS, uni);
    if (r->d.pipe_path)
        image_set_metaf(img, META_PIPE_HASH, "%016llx",
                        (unsigned long long)scene_hash_file(SCENE_HASH_SEED, r->d.pipe_path));
    char flags[1024];
    ssao_desc_flags(&r->d, flags, sizeof flags);
    image_set_meta(img, META_SETTINGS_FLAGS, flags);
    image_set_meta(img, META_RESOURCES, r->resources);
    image_set_meta(img, META_GL_RENDERER, (const char *)gl->GetString(GL_RENDERER));
    image_set_meta(img, META_GL_VERSION, (const char *)gl->GetString(GL_VERSION));
    image_set_meta(img, META_GL_BACKEND, ssao_context_backend(r->ctx));
}

/* Texture fetches per pixel, per pass and in all: the cost that does not
 * depend on the machine. Like the frame time, the AO's passes; the
 * composite's are listed by pass only. */
static void record_fetches(ssao_renderer *r, image *img)
{
    size_t n = (size_t)r->width * r->height;
    char passes[512] = "", fetches[512] = "";
    size_t pl = 0, fl = 0;
    double total = 0;
    for (int i = 0; i < r->pipe.pass_count; i++) {
        if (!r->keep[i])
            continue;
        pipe_pass *ps = &r->pipe.passes[i];
        double f = fetches_per_pixel(r, ps);
        if (ps->shader != PIPE_PHONG)
            total += f;
        pl += (size_t)snprintf(passes + pl, sizeof passes - pl, "%s%s", pl ? "," : "", ps->name);
        fl += (size_t)snprintf(fetches + fl, sizeof fetches - fl, "%s%s=%g", fl ? "," : "", ps->name, f);
    }
    if (r->hist_prog) { /* the accumulation: the 3x3 range, the depth and the history */
        total += 11;
        pl += (size_t)snprintf(passes + pl, sizeof passes - pl, "%sAccumulate", pl ? "," : "");
        fl += (size_t)snprintf(fetches + fl, sizeof fetches - fl, "%sAccumulate=11", fl ? "," : "");
    }
    image_set_meta(img, META_PASSES, passes);
    image_set_meta(img, META_FETCHES_BY_PASS, fetches);
    image_set_metaf(img, META_FETCHES_PER_PIXEL, "%g", total);
    image_set_metaf(img, META_FETCHES_PER_FRAME, "%.0f", total * (double)n);
}

/* The median and the quartiles of n values (sorted in place; linear
 * interpolation between order statistics); with fewer than 5 values the
 * least and the greatest stand for the quartiles: a quartile of 3 values
 * is barely an estimate, and narrower than the spread between runs. */
void ssao_quartiles(double *v, int n, double q[3])
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    for (int k = 0; k < 3; k++) {
        double at = (n - 1) * 0.25 * (k + 1);
        int lo = (int)floor(at), hi = lo + 1 < n ? lo + 1 : lo;
        q[k] = n ? v[lo] + (at - lo) * (v[hi] - v[lo]) : NAN;
    }
    if (n > 0 && n < 5)
        q[0] = v[0], q[2] = v[n - 1];
}

const ssao_frame_time *ssao_renderer_frames(const ssao_renderer *r)
{
    return r->frames;
}

const char *ssao_renderer_clock(const ssao_renderer *r)
{
    return r->use_queries ? "gpu-timer-query" : r->use_cpu ? "process-cpu" : "glfinish-wall";
}

void ssao_timing_write(image *img, const ssao_frame_time *frames, int n, const ssao_clock *clk,
                       const char *order)
{
    double *v = malloc((size_t)(n > 0 ? n : 1) * sizeof *v), q[3];
    if (!v)
        return;
    image_set_meta(img, META_TIMING_METHOD, clk->method);
    image_set_meta(img, META_TIMING_CLOCK, clk->clock);
    image_set_meta(img, META_TIMING_ORDER, order);
    image_set_metaf(img, META_TIMING_ROUNDS, "%d", n);
    /* Per frame, then the median and quartiles over frames: the spread is
     * the frames', not a sum of the passes'. */
    static const struct { const char *median, *quartile; size_t field; } keys[] = {
        {"frame_seconds", "frame", offsetof(ssao_frame_time, seconds)},
        {"wall_frame", "wall", offsetof(ssao_frame_time, wall)},
        {"cpu_frame", "cpu", offsetof(ssao_frame_time, cpu)},
        {"composite", "composite", offsetof(ssao_frame_time, composite_seconds)}};
    for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
        if (k == 3 && !clk->composite)
            continue;
        for (int f = 0; f < n; f++)
            memcpy(&v[f], (const char *)&frames[f] + keys[k].field, sizeof v[f]);
        ssao_quartiles(v, n, q);
        char key[96];
        snprintf(key, sizeof key, "ssaoval.timing.%s", keys[k].median);
        image_set_metaf(img, key, "%.6f", q[1]);
        snprintf(key, sizeof key, "ssaoval.timing.%s_q1", keys[k].quartile);
        image_set_metaf(img, key, "%.6f", q[0]);
        snprintf(key, sizeof key, "ssaoval.timing.%s_q3", keys[k].quartile);
        image_set_metaf(img, key, "%.6f", q[2]);
    }
    char timings[1024] = "";
    size_t tl = 0;
    for (int i = 0; i < clk->pass_count && tl < sizeof timings; i++) {
        for (int f = 0; f < n; f++)
            v[f] = frames[f].pass[i];
        ssao_quartiles(v, n, q);
        tl += (size_t)snprintf(timings + tl, sizeof timings - tl, "%s%s=%.6f", tl ? "," : "",
                               clk->pass_names[i], q[1]);
    }
    if (clk->pass_count > 0)
        image_set_meta(img, META_TIMING_PASS_SECONDS, timings);
    free(v);
}

void ssao_renderer_record_timing(const ssao_renderer *r, const ssao_frame_time *frames, int n,
                                 const char *order, image *img)
{
    /* frames[].pass[] holds every pass's slot; the kept ones are written. */
    ssao_clock clk = {.clock = ssao_renderer_clock(r), .composite = 1,
                      .method = r->use_queries ? "gpu-timer-query (GL_TIME_ELAPSED per pass)"
                                : r->use_cpu   ? "process-cpu (the process's CPU time, glFinish "
                                                 "around each pass)"
                                               : "glfinish-wall (glFinish around each pass)"};
    ssao_frame_time *kept = malloc((size_t)(n > 0 ? n : 1) * sizeof *kept);
    if (!kept)
        return;
    for (int f = 0; f < n; f++) {
        kept[f] = frames[f];
        int c = 0;
        for (int i = 0; i < r->pipe.pass_count; i++)
            if (r->keep[i])
                kept[f].pass[c++] = frames[f].pass[i];
    }
    for (int i = 0; i < r->pipe.pass_count && clk.pass_count < SSAO_TIMED_PASSES; i++)
        if (r->keep[i])
            clk.pass_names[clk.pass_count++] = r->pipe.passes[i].name;
    ssao_timing_write(img, kept, n, &clk, order);
    free(kept);
}

image *ssao_renderer_render(ssao_renderer *r, ao_error *err)
{
    const ssao_gl *gl = r->gl;
    const ssao_desc *d = &r->d;
    if (ssao_context_make_current(r->ctx) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "cannot make the GL context current");
        return NULL;
    }
    if (run_frames(r) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    int phong = -1, ao_pass = -1, ao_map = -1, depth_pass = -1;
    for (int i = 0; i < r->pipe.pass_count; i++) {
        if (!r->keep[i])
            continue;
        pipe_shader sh = r->pipe.passes[i].shader;
        if (sh == PIPE_PHONG)
            phong = i;
        if (sh == PIPE_DEPTH)
            depth_pass = i;
        if (r->pipe.passes[i].ao)
            ao_pass = i;
        if (sh == PIPE_AO || sh == PIPE_BLUR)
            ao_map = i;
    }
    if (phong >= 0 && d->want_phong)
        draw_pass(r, phong, r->noao_fbo, 0);
    gl->Finish();
    r->warm = 1;
    if (gl->GetError() != GL_NO_ERROR) {
        ao_error_set(err, AO_ERR_INTERNAL, "OpenGL error while rendering");
        return NULL;
    }

    image *img = read_outputs(r, ao_map, ao_pass, depth_pass, phong, err);
    if (!img)
        return NULL;
    memcpy(r->last_view_proj, r->view_proj, sizeof r->last_view_proj);
    r->has_prev = 1;
    if (r->hist_prog) {
        /* ao is the accumulated AO; this frame becomes the last one. */
        read_back(r, r->hist_fbo[r->hist_cur], GL_COLOR_ATTACHMENT0, GL_RED, 1, image_channel(img, "ao"));
        image_set_metaf(img, "ssaoval.accumulated", "%s", r->hist_valid ? "with the last frame's" : "first frame");
        memcpy(r->prev_view_proj, r->view_proj, sizeof r->prev_view_proj);
        r->hist_valid = 1;
        r->hist_cur ^= 1;
    }
    record_settings(r, img);
    record_fetches(r, img);
    ssao_renderer_record_timing(r, r->frames, d->repeat, "consecutive", img);
    return img;
}

uint64_t ssao_source_hash(void)
{
    /* Every embedded file, names too: a new shader is in the hash by
     * being in ssao/shaders, never by a list that may forget it. */
    uint64_t h = SCENE_HASH_SEED;
    for (size_t i = 0; i < sizeof ssao_embedded / sizeof *ssao_embedded; i++) {
        h = scene_hash_bytes(h, ssao_embedded[i].name, strlen(ssao_embedded[i].name));
        h = scene_hash_bytes(h, ssao_embedded[i].text, strlen(ssao_embedded[i].text));
    }
    return h;
}

int ssao_renderer_retune(ssao_renderer *r, const ssao_desc *desc_in, ao_error *err)
{
    ssao_desc d = ssao_desc_resolve(*desc_in);
    if (ssao_desc_check(&d, err) != 0)
        return -1;
    const ssao_desc *o = &r->d;
    int same_pipe = (!o->pipe_path && !d.pipe_path) ||
                    (o->pipe_path && d.pipe_path && strcmp(o->pipe_path, d.pipe_path) == 0);
    same_pipe = same_pipe && ((!o->ao_fragment && !d.ao_fragment) ||
                              (o->ao_fragment && d.ao_fragment &&
                               strcmp(o->ao_fragment, d.ao_fragment) == 0));
    /* The same uniforms, other values: set at the next draw. */
    same_pipe = same_pipe && o->uniform_count == d.uniform_count;
    for (int u = 0; same_pipe && u < d.uniform_count; u++)
        same_pipe = strcmp(o->uniform_names[u], d.uniform_names[u]) == 0;
    if (!same_pipe || (o->blur_size < 0) != (d.blur_size < 0) || o->diffuse_k != d.diffuse_k ||
        o->depth_format != d.depth_format || o->reversed_z != d.reversed_z ||
        o->normal_method != d.normal_method || o->threads != d.threads ||
        o->want_normals != d.want_normals || o->want_phong != d.want_phong || o->gl != d.gl ||
        o->gpu != d.gpu || o->timer != d.timer || o->method != d.method ||
        (o->accumulate > 0) != (d.accumulate > 0)) {
        ao_error_set(err, AO_ERR_INPUT, "retune: the change needs a new renderer");
        return -1;
    }
    if (ssao_context_make_current(r->ctx) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "cannot make the GL context current");
        return -1;
    }
    r->d = d;
    for (int i = 0; i < r->pipe.pass_count; i++)
        if (r->pipe.passes[i].ao) { /* the first ao pass, as at create */
            if (apply_desc_shader(&r->pipe.passes[i], &d, "the pipe", err) != 0)
                return -1;
            break;
        }
    if (upload_samples(r, err) != 0)
        return -1;
    if (r->gl->GetError() != GL_NO_ERROR) {
        ao_error_set(err, AO_ERR_INTERNAL, "OpenGL error while retuning");
        return -1;
    }
    return 0;
}

void ssao_renderer_reset_history(ssao_renderer *r)
{
    r->hist_valid = 0;
}

int ssao_renderer_set_camera(ssao_renderer *r, const camera *cam, ao_error *err)
{
    if (cam->width != r->width || cam->height != r->height) {
        ao_error_set(err, AO_ERR_INPUT, "set_camera: a camera of %dx%d for a renderer of %dx%d", cam->width,
                     cam->height, r->width, r->height);
        return -1;
    }
    set_matrices(r, cam);
    return 0;
}

void ssao_renderer_destroy(ssao_renderer *r)
{
    if (!r)
        return;
    if (r->ctx && ssao_context_make_current(r->ctx) != 0) {
        ssao_context_destroy(r->ctx); /* its objects go with it */
    } else if (r->ctx) {
        const ssao_gl *gl = r->gl;
        for (int i = 0; i < PIPE_MAX_PASSES; i++) {
            if (r->fbo[i])
                gl->DeleteFramebuffers(1, &r->fbo[i]);
            if (r->tex[i])
                gl->DeleteTextures(1, &r->tex[i]);
            if (r->program[i])
                gl->DeleteProgram(r->program[i]);
        }
        GLuint t[6] = {r->normal_tex, r->phong_depth, r->noao_tex, r->noise_tex, r->hist_tex[0], r->hist_tex[1]};
        gl->DeleteTextures(6, t);
        if (r->hist_fbo[0])
            gl->DeleteFramebuffers(2, r->hist_fbo);
        if (r->hist_prog)
            gl->DeleteProgram(r->hist_prog);
        if (r->noao_fbo)
            gl->DeleteFramebuffers(1, &r->noao_fbo);
        gl->DeleteBuffers(4, r->vbo);
        if (r->mask_tex)
            gl->DeleteTextures(r->mask_tex_count, r->mask_tex);
        gl->DeleteBuffers(1, &r->ibo);
        gl->DeleteBuffers(1, &r->kernel_ssbo);
        if (r->queries[0])
            gl->DeleteQueries(PIPE_MAX_PASSES, r->queries);
        gl->DeleteVertexArrays(1, &r->vao_mesh);
        gl->DeleteVertexArrays(1, &r->vao_empty);
        ssao_context_destroy(r->ctx);
    }
    free(r->draws);
    free(r->mask_tex);
    free(r->frames);
    free(r);
}
