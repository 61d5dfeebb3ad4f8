#include "fuzz_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[256];

static void make_dir(void)
{
    snprintf(dir, sizeof dir, "/tmp/ssaoval-fuzz-XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        abort();
    }
    /* Sweep files name scenes beside themselves: link the bundled ones. */
    static const char *const files[] = {"corner.gltf", "corner.bin", "room.gltf", "room.bin",
                                        "open_plane.gltf", "open_plane.bin"};
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        char from[1024], to[512];
        snprintf(from, sizeof from, "%s/%s", SSAOVAL_SCENES_DIR, files[i]);
        snprintf(to, sizeof to, "%s/%s", dir, files[i]);
        if (symlink(from, to) != 0)
            perror(to);
    }
}

const char *fuzz_write_input(const uint8_t *data, size_t size, const char *name)
{
    static char path[512];
    if (!dir[0])
        make_dir();
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, size, f) != size || fclose(f) != 0) {
        perror(path);
        abort();
    }
    return path;
}

char *fuzz_text(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (text) {
        memcpy(text, data, size);
        text[size] = '\0';
    }
    return text;
}
