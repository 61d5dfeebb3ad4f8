#define _POSIX_C_SOURCE 200809L
#include "ssao_gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- EGL, opened at run time ------------------------------------------- */

/* X(return type, name, parameter list): the EGL 1.4/1.5 entry points used,
 * from libEGL; the extension ones come through eglGetProcAddress. */
#define SSAO_EGL_FUNCTIONS(X)                                                            \
    X(__eglMustCastToProperFunctionPointerType, eglGetProcAddress, (const char *))      \
    X(EGLBoolean, eglInitialize, (EGLDisplay, EGLint *, EGLint *))                      \
    X(EGLBoolean, eglTerminate, (EGLDisplay))                                            \
    X(EGLBoolean, eglBindAPI, (EGLenum))                                                 \
    X(EGLContext, eglCreateContext, (EGLDisplay, EGLConfig, EGLContext, const EGLint *)) \
    X(EGLBoolean, eglDestroyContext, (EGLDisplay, EGLContext))                          \
    X(EGLBoolean, eglMakeCurrent, (EGLDisplay, EGLSurface, EGLSurface, EGLContext))     \
    X(EGLint, eglGetError, (void))                                                       \
    X(const char *, eglQueryString, (EGLDisplay, EGLint))

typedef struct egl_api {
    void *lib;
#define EGL_MEMBER(ret, name, args) ret(*name) args;
    SSAO_EGL_FUNCTIONS(EGL_MEMBER)
#undef EGL_MEMBER
    PFNEGLQUERYDEVICESEXTPROC eglQueryDevicesEXT;
    PFNEGLQUERYDEVICESTRINGEXTPROC eglQueryDeviceStringEXT;
    PFNEGLGETPLATFORMDISPLAYEXTPROC eglGetPlatformDisplayEXT;
} egl_api;

/* The process's libEGL, loaded once; NULL with err set when there is none. */
static const egl_api *egl_load(ao_error *err)
{
    static egl_api api;
    static int tried;
    static char why[256];
    if (!tried) {
        tried = 1;
        api.lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
        if (!api.lib) {
            snprintf(why, sizeof why, "no EGL library (libEGL.so.1: %s)", dlerror());
        } else {
#define EGL_LOAD(ret, name, args) api.name = (ret(*) args)dlsym(api.lib, #name);
            SSAO_EGL_FUNCTIONS(EGL_LOAD)
#undef EGL_LOAD
            if (api.eglGetProcAddress) {
                api.eglQueryDevicesEXT =
                    (PFNEGLQUERYDEVICESEXTPROC)api.eglGetProcAddress("eglQueryDevicesEXT");
                api.eglQueryDeviceStringEXT = (PFNEGLQUERYDEVICESTRINGEXTPROC)api.eglGetProcAddress(
                    "eglQueryDeviceStringEXT");
                api.eglGetPlatformDisplayEXT =
                    (PFNEGLGETPLATFORMDISPLAYEXTPROC)api.eglGetProcAddress("eglGetPlatformDisplayEXT");
            }
            if (!api.eglGetProcAddress || !api.eglInitialize || !api.eglCreateContext ||
                !api.eglMakeCurrent || !api.eglGetPlatformDisplayEXT)
                snprintf(why, sizeof why, "libEGL.so.1 lacks eglGetPlatformDisplayEXT or a core "
                                          "entry point");
        }
    }
    if (why[0]) {
        ao_error_set(err, AO_ERR_INPUT, "--gl egl: %s; use --gl osmesa", why);
        return NULL;
    }
    return &api;
}

/* The display of device `gpu` (or the surfaceless platform, gpu < 0). */
static EGLDisplay egl_display(const egl_api *e, int gpu, int *count, ao_error *err)
{
    if (gpu < 0)
        return e->eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                                           NULL);
    EGLDeviceEXT devs[32];
    EGLint n = 0;
    if (!e->eglQueryDevicesEXT || !e->eglQueryDevicesEXT(32, devs, &n) || n <= 0) {
        ao_error_set(err, AO_ERR_INPUT, "--gl egl: no EGL device (EGL_EXT_device_enumeration "
                     "lists none: no GPU driver's EGL vendor library?); use --gl osmesa");
        return EGL_NO_DISPLAY;
    }
    if (count)
        *count = n;
    if (gpu >= n) {
        ao_error_set(err, AO_ERR_INPUT, "--gpu %d: there are %d EGL devices (0..%d; ssaoval "
                     "gl-info lists them)", gpu, n, n - 1);
        return EGL_NO_DISPLAY;
    }
    return e->eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devs[gpu], NULL);
}

/* ---- the context -------------------------------------------------------- */

struct ssao_context {
    ssao_gl_backend backend;
    OSMesaContext osmesa;
    unsigned char *buffer; /* the default framebuffer OSMesa needs; unused */
    EGLDisplay egl_display;
    EGLContext egl_context;
    int gpu;
    char name[64];
    int width, height;
    ssao_gl gl;
};

/* The context this thread made current last, whatever its backend: OSMesa
 * and Mesa's EGL share one dispatch, so a context is made current again
 * whenever another one was since, not only when its own API says so. */
static _Thread_local const ssao_context *current;

static int make_current(ssao_context *ctx)
{
    int ok;
    if (ctx->backend == SSAO_GL_EGL) {
        const egl_api *e = egl_load(NULL);
        ok = e && e->eglMakeCurrent(ctx->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE,
                                    ctx->egl_context);
    } else {
        ok = OSMesaMakeCurrent(ctx->osmesa, ctx->buffer, GL_UNSIGNED_BYTE, ctx->width,
                               ctx->height);
    }
    current = ok ? ctx : NULL;
    return ok ? 0 : -1;
}

static int create_osmesa(ssao_context *ctx, ao_error *err)
{
    static const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                                  OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                                  OSMESA_CONTEXT_MAJOR_VERSION, 4,
                                  OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ctx->osmesa = OSMesaCreateContextAttribs(attribs, NULL);
    ctx->buffer = malloc((size_t)ctx->width * ctx->height * 4);
    if (!ctx->osmesa || !ctx->buffer || make_current(ctx) != 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "cannot create a 4.5 core OSMesa context");
        return -1;
    }
    /* Through void (*)(void), the generic function pointer type. */
#define SSAO_GL_LOAD(ret, name, args) \
    ctx->gl.name = (ret(APIENTRY *) args)(void (*)(void))OSMesaGetProcAddress("gl" #name);
    SSAO_GL_FUNCTIONS(SSAO_GL_LOAD)
#undef SSAO_GL_LOAD
    snprintf(ctx->name, sizeof ctx->name, "osmesa");
    return 0;
}

static int create_egl(ssao_context *ctx, ao_error *err)
{
    const egl_api *e = egl_load(err);
    if (!e)
        return -1;
    ctx->egl_display = egl_display(e, ctx->gpu, NULL, err);
    if (ctx->egl_display == EGL_NO_DISPLAY) {
        ao_error_set(err, AO_ERR_INPUT, "--gl egl: no display for %s (EGL error 0x%x); use "
                     "--gl osmesa", ctx->gpu < 0 ? "the surfaceless platform" : "the device",
                     (unsigned)e->eglGetError());
        return -1;
    }
    EGLint major = 0, minor = 0;
    if (!e->eglInitialize(ctx->egl_display, &major, &minor) || !e->eglBindAPI(EGL_OPENGL_API)) {
        ao_error_set(err, AO_ERR_INPUT, "--gl egl: cannot initialise EGL on %s (EGL error "
                     "0x%x); use --gl osmesa", ctx->gpu < 0 ? "surfaceless" : "the device",
                     (unsigned)e->eglGetError());
        ctx->egl_display = EGL_NO_DISPLAY;
        return -1;
    }
    static const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    ctx->egl_context = e->eglCreateContext(ctx->egl_display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT,
                                           attribs);
    if (ctx->egl_context == EGL_NO_CONTEXT || make_current(ctx) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "--gl egl: no 4.5 core context without a surface "
                     "(EGL error 0x%x; EGL_KHR_no_config_context and "
                     "EGL_KHR_surfaceless_context are needed); use --gl osmesa",
                     (unsigned)e->eglGetError());
        return -1;
    }
#define SSAO_GL_LOAD(ret, name, args) \
    ctx->gl.name = (ret(APIENTRY *) args)(void (*)(void))e->eglGetProcAddress("gl" #name);
    SSAO_GL_FUNCTIONS(SSAO_GL_LOAD)
#undef SSAO_GL_LOAD
    if (ctx->gpu < 0)
        snprintf(ctx->name, sizeof ctx->name, "egl surfaceless");
    else
        snprintf(ctx->name, sizeof ctx->name, "egl device %d", ctx->gpu);
    return 0;
}

ssao_context *ssao_context_create(int width, int height, int threads, ssao_gl_backend gl,
                                  int gpu, ao_error *err)
{
    if (threads > 0) {
        char n[16];
        snprintf(n, sizeof n, "%d", threads);
        setenv("LP_NUM_THREADS", n, 1);
    }
    ssao_context *ctx = calloc(1, sizeof *ctx);
    if (!ctx) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    ctx->width = width, ctx->height = height, ctx->backend = gl, ctx->gpu = gpu;
    ctx->egl_display = EGL_NO_DISPLAY, ctx->egl_context = EGL_NO_CONTEXT;
    if ((gl == SSAO_GL_EGL ? create_egl(ctx, err) : create_osmesa(ctx, err)) != 0) {
        ssao_context_destroy(ctx);
        return NULL;
    }
    const char *version = (const char *)ctx->gl.GetString(GL_VERSION);
    int major = 0, minor = 0;
    if (!version || sscanf(version, "%d.%d", &major, &minor) != 2 ||
        major * 10 + minor < 45) {
        ao_error_set(err, AO_ERR_INTERNAL, "OpenGL 4.5 is needed, the %s context gives '%s'",
                     ctx->name, version ? version : "nothing");
        ssao_context_destroy(ctx);
        return NULL;
    }
    return ctx;
}

int ssao_context_make_current(ssao_context *ctx)
{
    return current == ctx ? 0 : make_current(ctx);
}

void ssao_context_destroy(ssao_context *ctx)
{
    if (!ctx)
        return;
    if (ctx->osmesa)
        OSMesaDestroyContext(ctx->osmesa);
    const egl_api *e = ctx->backend == SSAO_GL_EGL ? egl_load(NULL) : NULL;
    if (e && ctx->egl_context != EGL_NO_CONTEXT) {
        if (current == ctx)
            e->eglMakeCurrent(ctx->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        e->eglDestroyContext(ctx->egl_display, ctx->egl_context);
    }
    /* The display is left initialised: EGL displays are shared per device,
     * and terminating one would take other renderers' contexts with it. */
    if (current == ctx)
        current = NULL;
    free(ctx->buffer);
    free(ctx);
}

const ssao_gl *ssao_context_gl(const ssao_context *ctx)
{
    return &ctx->gl;
}

const char *ssao_context_backend(const ssao_context *ctx)
{
    return ctx->name;
}

/* ---- what is there ------------------------------------------------------ */

int ssao_gl_devices(ssao_gl_device *out, int max, ao_error *err)
{
    int n = 0;
    /* OSMesa, then the surfaceless platform, then every EGL device. */
    for (int k = -2; n < max; k++) {
        int egl_count = 0;
        if (k >= 0) {
            const egl_api *e = egl_load(NULL);
            if (!e || egl_display(e, 0, &egl_count, NULL) == EGL_NO_DISPLAY || k >= egl_count)
                break;
        }
        ssao_gl_device *d = &out[n++];
        memset(d, 0, sizeof *d);
        d->backend = k == -2 ? SSAO_GL_OSMESA : SSAO_GL_EGL;
        d->gpu = k < 0 ? -1 : k;
        if (k >= 0) {
            const egl_api *e = egl_load(NULL);
            EGLDeviceEXT devs[32];
            EGLint cnt = 0;
            if (e->eglQueryDevicesEXT(32, devs, &cnt) && k < cnt && e->eglQueryDeviceStringEXT) {
                const char *ext = e->eglQueryDeviceStringEXT(devs[k], EGL_EXTENSIONS);
                const char *file = ext && strstr(ext, "EGL_EXT_device_drm")
                                       ? e->eglQueryDeviceStringEXT(devs[k], EGL_DRM_DEVICE_FILE_EXT)
                                       : NULL;
                snprintf(d->device, sizeof d->device, "%s", file ? file : "(no DRM file: software)");
                snprintf(d->extensions, sizeof d->extensions, "%s", ext ? ext : "");
            }
        }
        ao_error e2 = {0};
        ssao_context *ctx = ssao_context_create(1, 1, 0, d->backend, d->gpu, &e2);
        if (!ctx) {
            snprintf(d->error, sizeof d->error, "%s", e2.msg);
            continue;
        }
        const ssao_gl *gl = ssao_context_gl(ctx);
        snprintf(d->vendor, sizeof d->vendor, "%s", (const char *)gl->GetString(GL_VENDOR));
        snprintf(d->renderer, sizeof d->renderer, "%s", (const char *)gl->GetString(GL_RENDERER));
        snprintf(d->version, sizeof d->version, "%s", (const char *)gl->GetString(GL_VERSION));
        ssao_context_destroy(ctx);
    }
    (void)err;
    return n;
}
