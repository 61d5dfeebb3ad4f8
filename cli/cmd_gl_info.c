/* ssaoval gl-info: the GL backends and devices the SSAO renderer can use. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "jsonout.h"
#include "ssao_gl.h"

static const char help[] =
    "usage: ssaoval gl-info [--json]\n"
    "Lists what the SSAO renderer can run on: OSMesa (--gl osmesa, the default: llvmpipe\n"
    "on the CPU), EGL's surfaceless platform (--gl egl --gpu surfaceless) and every device\n"
    "EGL_EXT_platform_device enumerates (--gl egl --gpu N), each with the vendor, renderer\n"
    "and version its 4.5 core context reports, or why none could be made.\n";

int cmd_gl_info(int argc, char **argv)
{
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(help, stdout);
            return CLI_OK;
        } else {
            return cli_usage_error("gl-info", "unknown argument '%s'", argv[i]);
        }
    }
    ssao_gl_device devs[34];
    ao_error err = {0};
    int n = ssao_gl_devices(devs, 34, &err);
    cJSON *root = json ? cJSON_CreateArray() : NULL;
    for (int i = 0; i < n; i++) {
        const ssao_gl_device *d = &devs[i];
        char flags[64];
        if (d->backend == SSAO_GL_OSMESA)
            snprintf(flags, sizeof flags, "--gl osmesa");
        else if (d->gpu < 0)
            snprintf(flags, sizeof flags, "--gl egl --gpu surfaceless");
        else
            snprintf(flags, sizeof flags, "--gl egl --gpu %d", d->gpu);
        if (json) {
            cJSON *o = cJSON_CreateObject();
            cJSON_AddStringToObject(o, "flags", flags);
            cJSON_AddStringToObject(o, "vendor", d->vendor);
            cJSON_AddStringToObject(o, "renderer", d->renderer);
            cJSON_AddStringToObject(o, "version", d->version);
            cJSON_AddStringToObject(o, "device", d->device);
            cJSON_AddStringToObject(o, "error", d->error);
            cJSON_AddItemToArray(root, o);
            continue;
        }
        printf("%-28s ", flags);
        if (d->error[0])
            printf("unavailable: %s\n", d->error);
        else
            printf("%s | %s | %s%s%s\n", d->vendor, d->renderer, d->version,
                   d->device[0] ? " | " : "", d->device);
    }
    if (json) {
        char *text = cJSON_Print(root);
        printf("%s\n", text ? text : "[]");
        cJSON_free(text);
        cJSON_Delete(root);
    }
    return CLI_OK;
}
