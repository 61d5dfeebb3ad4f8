#define _POSIX_C_SOURCE 200809L
#include "ssao_gl.h"

#include <GL/osmesa.h>
#include <stdio.h>
#include <stdlib.h>

struct ssao_context {
    OSMesaContext osmesa;
    unsigned char *buffer; /* the default framebuffer OSMesa needs; unused */
    int width, height;
    ssao_gl gl;
};

ssao_context *ssao_context_create(int width, int height, int threads, ao_error *err)
{
    if (threads > 0) {
        char n[16];
        snprintf(n, sizeof n, "%d", threads);
        setenv("LP_NUM_THREADS", n, 1);
    }
    static const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                                  OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                                  OSMESA_CONTEXT_MAJOR_VERSION, 4,
                                  OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ssao_context *ctx = calloc(1, sizeof *ctx);
    if (!ctx) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    ctx->width = width, ctx->height = height;
    ctx->osmesa = OSMesaCreateContextAttribs(attribs, NULL);
    ctx->buffer = malloc((size_t)width * height * 4);
    if (!ctx->osmesa || !ctx->buffer ||
        !OSMesaMakeCurrent(ctx->osmesa, ctx->buffer, GL_UNSIGNED_BYTE, width, height)) {
        ao_error_set(err, AO_ERR_INTERNAL, "cannot create a 4.5 core OSMesa context");
        ssao_context_destroy(ctx);
        return NULL;
    }
    /* Through void (*)(void), the generic function pointer type. */
#define SSAO_GL_LOAD(ret, name, args) \
    ctx->gl.name = (ret(APIENTRY *) args)(void (*)(void))OSMesaGetProcAddress("gl" #name);
    SSAO_GL_FUNCTIONS(SSAO_GL_LOAD)
#undef SSAO_GL_LOAD
    const char *version = (const char *)ctx->gl.GetString(GL_VERSION);
    int major = 0, minor = 0;
    if (!version || sscanf(version, "%d.%d", &major, &minor) != 2 ||
        major * 10 + minor < 45) {
        ao_error_set(err, AO_ERR_INTERNAL, "OpenGL 4.5 is needed, the context gives '%s'",
                     version ? version : "nothing");
        ssao_context_destroy(ctx);
        return NULL;
    }
    return ctx;
}

int ssao_context_make_current(ssao_context *ctx)
{
    if (OSMesaGetCurrentContext() == ctx->osmesa)
        return 0;
    return OSMesaMakeCurrent(ctx->osmesa, ctx->buffer, GL_UNSIGNED_BYTE, ctx->width,
                             ctx->height) ? 0 : -1;
}

void ssao_context_destroy(ssao_context *ctx)
{
    if (!ctx)
        return;
    if (ctx->osmesa)
        OSMesaDestroyContext(ctx->osmesa);
    free(ctx->buffer);
    free(ctx);
}

const ssao_gl *ssao_context_gl(const ssao_context *ctx)
{
    return &ctx->gl;
}
