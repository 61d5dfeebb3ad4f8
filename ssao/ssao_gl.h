/* ssao_gl: the one GL function loader, and the offscreen context.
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
    X(void, Uniform1i, (GLint, GLint))                                                       \
    X(void, Uniform1f, (GLint, GLfloat))                                                     \
    X(void, Uniform2f, (GLint, GLfloat, GLfloat))                                            \
    X(void, Uniform3f, (GLint, GLfloat, GLfloat, GLfloat))                                   \
    X(void, UniformMatrix4fv, (GLint, GLsizei, GLboolean, const GLfloat *))                  \
    X(void, ClipControl, (GLenum, GLenum))

typedef struct ssao_gl {
#define SSAO_GL_MEMBER(ret, name, args) ret(APIENTRY *name) args;
    SSAO_GL_FUNCTIONS(SSAO_GL_MEMBER)
#undef SSAO_GL_MEMBER
} ssao_gl;

typedef struct ssao_context ssao_context;

/* A 4.5 core-profile offscreen context (OSMesa, llvmpipe). threads > 0 sets
 * LP_NUM_THREADS, which llvmpipe reads once, at the first context. */
ssao_context *ssao_context_create(int width, int height, int threads, ao_error *err);
void ssao_context_destroy(ssao_context *ctx);
/* Several renderers may live at once (a sweep keeps one per pipeline
 * shape): each makes its own context current before it touches GL. */
int ssao_context_make_current(ssao_context *ctx);
const ssao_gl *ssao_context_gl(const ssao_context *ctx);

#endif
