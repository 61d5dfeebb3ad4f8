/* cli_path: a command's frames along a camera path (scenes/README.md,
 * "Camera paths"): DIR/frame-NNNN.exr, one per frame, then DIR/frames.json,
 * written last, which says the folder is complete and what made it. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "camera_path.h"
#include "cli.h"
#include "fsutil.h"
#include "jsonout.h"

void cli_frame_file(const char *dir, int k, char *out, size_t size)
{
    snprintf(out, size, "%s/frame-%04d.exr", dir, k);
}

/* The exit status of a failure: err said once (a draw that printed its own
 * error leaves the message empty, the code alone). */
static int path_fail(const ao_error *err)
{
    return err->msg[0] ? cli_fail(err) : err->code == AO_ERR_INPUT ? CLI_USAGE : CLI_FAIL;
}

static int frames(const char *cmd, const char *path_file, const scene *s, const char *scene_path,
                  const scene_camera_desc *cd, const char *dir, cli_frame_fn draw, void *ctx, ao_error *err);

int cli_path_frames(const char *cmd, const char *path_file, const scene *s, const char *scene_path,
                    const scene_camera_desc *cd, const char *dir, cli_frame_fn draw, void *ctx)
{
    ao_error err = {0};
    return frames(cmd, path_file, s, scene_path, cd, dir, draw, ctx, &err) == 0 ? CLI_OK : path_fail(&err);
}

static int frames(const char *cmd, const char *path_file, const scene *s, const char *scene_path,
                  const scene_camera_desc *cd, const char *dir, cli_frame_fn draw, void *ctx, ao_error *err)
{
    if (cd->has_look || cd->camera || cd->auto_camera) {
        ao_error_set(err, AO_ERR_INPUT, "--path %s: the path gives every frame's camera: no --camera, "
                     "--look-from, --look-at or --auto-camera beside it", path_file);
        return -1;
    }
    cJSON *pj = jsonout_read(path_file, FS_MAX_CONFIG, err);
    if (!pj)
        return -1;
    camera_path path;
    ao_error perr = {0};
    if (camera_path_read(pj, path_file, "path", &path, &perr) != 0) {
        *err = perr;
        cJSON_Delete(pj);
        return -1;
    }
    char idx[4096];
    snprintf(idx, sizeof idx, "%s/frames.json", dir);
    if (fs_mkdirs(dir, err) != 0 || fs_check_writable(idx, err) != 0) {
        cJSON_Delete(pj);
        return -1;
    }
    /* An older run's index goes first: a run cut short must not leave a
     * folder that reads as complete with frames of two runs. */
    unlink(idx);
    int w = cd->width > 0 ? cd->width : 640, h = cd->height > 0 ? cd->height : 360;
    scene_camera_desc *fds = calloc((size_t)path.frames, sizeof *fds);
    if (!fds || camera_path_descs(&path, scene_path, w, h, fds, err) != 0) {
        if (!fds)
            ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        ao_error_prefix(err, "--path %s: ", path_file);
        free(fds);
        cJSON_Delete(pj);
        return -1;
    }
    for (int k = 0; k < path.frames; k++) {
        scene_camera_desc fd = fds[k];
        fd.znear = cd->znear, fd.zfar = cd->zfar;
        camera cam;
        int used_auto = 0;
        char out[4200];
        cli_frame_file(dir, k, out, sizeof out);
        if (scene_make_camera(s, &fd, &cam, &used_auto, err) != 0) {
            ao_error_prefix(err, "%s: frame %d: ", path_file, k);
            free(fds);
            cJSON_Delete(pj);
            return -1;
        }
        if (draw(ctx, k, &cam, out, err) != 0) {
            free(fds);
            cJSON_Delete(pj);
            return -1;
        }
    }
    free(fds);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "command", cmd);
    cJSON_AddStringToObject(o, "scene", scene_path);
    char hash[32];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)s->content_hash);
    cJSON_AddStringToObject(o, "scene_hash", hash);
    cJSON_AddNumberToObject(o, "frames", path.frames);
    cJSON *size = cJSON_AddArrayToObject(o, "size");
    cJSON_AddItemToArray(size, cJSON_CreateNumber(w));
    cJSON_AddItemToArray(size, cJSON_CreateNumber(h));
    cJSON_AddItemToObject(o, "path", pj);
    int rc = jsonout_write(o, idx, err);
    cJSON_Delete(o);
    if (rc == 0)
        fprintf(stderr, "ssaoval: %s: %d frames in %s (frames.json last)\n", cmd, path.frames, dir);
    return rc;
}
