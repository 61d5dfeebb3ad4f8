/* ssao_gl: the one GL function loader, and the offscreen context, on one
 * of two backends with the same GL 4.5 core code and shaders:
 * - OSMesa (the default, and all the tests need): Mesa's llvmpipe on the CPU.
 * - EGL, headless: a device of EGL_EXT_platform_device (a GPU through its
 *   driver's EGL vendor library, or Mesa's software device), or Mesa's
 *   surfaceless platform. libEGL is opened at run time (dlopen), so that a
 *   build and every OSMesa run work without it.
 *
 * libOSMesa exports GL entry points only up to 3.2 and its GetProcAddress
 * returns non-NULL even for names that do not exist, so every function is
 * loaded through the context's GetProcAddress here and the context's GL
 * version is checked instead of the pointers. Never link libGL as well: the
 * missing functions would then bind to glvnd stubs that silently do nothing.
 */
#ifndef SSAO_GL_H
#define SSAO_GL_H

#include <GL/gl.h>
#include <GL/glext.h>

#include "ao_error.h"
#include "ssao_desc.h"

/* X(return type, name without the gl prefix, parameter list) */
#define SSAO_GL_FUNCTIONS(X)                                                                 \
    X(void, Clear, (GLbitfield))                                                             \
    X(void, ClearColor, (GLfloat, GLfloat, GLfloat, GLfloat))                                \
    X(void, ClearDepth, (GLdouble))                                                          \
    X(void, Viewport, (GLint, GLint, GLsizei, GLsizei))                                      \
    X(void, Enable, (GLenum))                                                                \
    X(void, Disable, (GLenum))                                                               \
    X(void, DepthFunc, (GLenum))                                                             \
    X(void, DepthMask, (GLboolean))                                                          \
    X(void, Finish, (void))                                                                  \
    X(GLenum, GetError, (void))                                                              \
    X(const GLubyte *, GetString, (GLenum))                                                  \
    X(void, GetIntegerv, (GLenum, GLint *))                                                  \
    X(void, ReadPixels, (GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void *))            \
    X(void, PixelStorei, (GLenum, GLint))                                                    \
    X(void, GenTextures, (GLsizei, GLuint *))                                                \
    X(void, DeleteTextures, (GLsizei, const GLuint *))                                       \
    X(void, BindTexture, (GLenum, GLuint))                                                   \
    X(void, ActiveTexture, (GLenum))                                                         \
    X(void, TexImage2D, (GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum,      \
                         const void *))                                                      \
    X(void, TexParameteri, (GLenum, GLenum, GLint))                                          \
    X(void, GenFramebuffers, (GLsizei, GLuint *))                                            \
    X(void, DeleteFramebuffers, (GLsizei, const GLuint *))                                   \
    X(void, BindFramebuffer, (GLenum, GLuint))                                               \
    X(void, FramebufferTexture2D, (GLenum, GLenum, GLenum, GLuint, GLint))                   \
    X(GLenum, CheckFramebufferStatus, (GLenum))                                              \
    X(void, DrawBuffers, (GLsizei, const GLenum *))                                          \
    X(void, ReadBuffer, (GLenum))                                                            \
    X(void, GenVertexArrays, (GLsizei, GLuint *))                                            \
    X(void, DeleteVertexArrays, (GLsizei, const GLuint *))                                   \
    X(void, BindVertexArray, (GLuint))                                                       \
    X(void, GenBuffers, (GLsizei, GLuint *))                                                 \
    X(void, DeleteBuffers, (GLsizei, const GLuint *))                                        \
    X(void, BindBuffer, (GLenum, GLuint))                                                    \
    X(void, BindBufferBase, (GLenum, GLuint, GLuint))                                        \
    X(void, BufferData, (GLenum, GLsizeiptr, const void *, GLenum))                          \
    X(void, EnableVertexAttribArray, (GLuint))                                               \
    X(void, VertexAttribPointer, (GLuint, GLint, GLenum, GLboolean, GLsizei, const void *))  \
    X(void, DrawArrays, (GLenum, GLint, GLsizei))                                            \
    X(void, DrawElements, (GLenum, GLsizei, GLenum, const void *))                           \
    X(GLuint, CreateShader, (GLenum))                                                        \
    X(void, ShaderSource, (GLuint, GLsizei, const GLchar *const *, const GLint *))           \
    X(void, CompileShader, (GLuint))                                                         \
    X(void, GetShaderiv, (GLuint, GLenum, GLint *))                                          \
    X(void, GetShaderInfoLog, (GLuint, GLsizei, GLsizei *, GLchar *))                        \
    X(void, DeleteShader, (GLuint))                                                          \
    X(GLuint, CreateProgram, (void))                                                         \
    X(void, AttachShader, (GLuint, GLuint))                                                  \
    X(void, LinkProgram, (GLuint))                                                           \
    X(void, GetProgramiv, (GLuint, GLenum, GLint *))                                         \
    X(void, GetProgramInfoLog, (GLuint, GLsizei, GLsizei *, GLchar *))                       \
    X(void, DeleteProgram, (GLuint))                                                         \
    X(void, UseProgram, (GLuint))                                                            \
    X(GLint, GetUniformLocation, (GLuint, const GLchar *))                                   \
    X(void, GetActiveUniform, (GLuint, GLuint, GLsizei, GLsizei *, GLint *, GLenum *, GLchar *)) \
    X(void, Uniform1i, (GLint, GLint))                                                       \
    X(void, Uniform1ui, (GLint, GLuint))                                                     \
    X(void, Uniform1f, (GLint, GLfloat))                                                     \
    X(void, Uniform2f, (GLint, GLfloat, GLfloat))                                            \
    X(void, Uniform3f, (GLint, GLfloat, GLfloat, GLfloat))                                   \
    X(void, UniformMatrix4fv, (GLint, GLsizei, GLboolean, const GLfloat *))                  \
    X(void, ClipControl, (GLenum, GLenum))                                                   \
    X(void, GenQueries, (GLsizei, GLuint *))                                                 \
    X(void, DeleteQueries, (GLsizei, const GLuint *))                                        \
    X(void, BeginQuery, (GLenum, GLuint))                                                    \
    X(void, EndQuery, (GLenum))                                                              \
    X(void, GetQueryObjectui64v, (GLuint, GLenum, GLuint64 *))

typedef struct ssao_gl {
#define SSAO_GL_MEMBER(ret, name, args) ret(APIENTRY *name) args;
    SSAO_GL_FUNCTIONS(SSAO_GL_MEMBER)
#undef SSAO_GL_MEMBER
} ssao_gl;

typedef struct ssao_context ssao_context;

/* A 4.5 core-profile offscreen context on backend gl (ssao_desc.h); gpu
 * picks the EGL device (-1: the surfaceless platform). threads > 0 sets
 * LP_NUM_THREADS, which llvmpipe reads once, at the first context. */
ssao_context *ssao_context_create(int width, int height, int threads, ssao_gl_backend gl,
                                  int gpu, ao_error *err);
void ssao_context_destroy(ssao_context *ctx);
/* Several renderers may live at once (a sweep keeps one per pipeline
 * shape): each makes its own context current before it touches GL. */
int ssao_context_make_current(ssao_context *ctx);
const ssao_gl *ssao_context_gl(const ssao_context *ctx);
/* What gl-info lists: each backend and device, what its context reports,
 * or why it gave none. */
typedef struct ssao_gl_device {
    ssao_gl_backend backend;
    int gpu;                 /* EGL: the device index, -1 the surfaceless platform */
    char device[128];        /* EGL: its DRM device file, when it has one */
    char extensions[512];    /* EGL: the device's extensions */
    char vendor[128], renderer[256], version[128];
    char error[512];         /* why no context could be made ("" when one was) */
} ssao_gl_device;
/* OSMesa, the EGL surfaceless platform, then every EGL device; returns the
 * count filled (at most max). */
int ssao_gl_devices(ssao_gl_device *out, int max, ao_error *err);

/* "osmesa", "egl device N" or "egl surfaceless". */
const char *ssao_context_backend(const ssao_context *ctx);

#endif
