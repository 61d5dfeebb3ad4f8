#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "image.h"
#include "meta_keys.h"

void scene_destroy(scene *s)
{
    if (!s)
        return;
    free(s->positions);
    free(s->normals);
    free(s->indices);
    free(s->entities);
    free(s->cameras);
    free(s->camera_poses);
    free(s->uvs);
    free(s->triangle_mask);
    for (uint32_t i = 0; i < s->mask_count; i++)
        free(s->masks[i].alpha);
    free(s->masks);
    free(s);
}

/* One axis of GL_NEAREST's texel choice (the OpenGL 4.5 spec, 8.14.2):
 * floor(coord * size), then wrapped. */
static int wrap_texel(float coord, int size, scene_wrap wrap)
{
    float f = floorf(coord * (float)size);
    /* Far outside any sane range: pin it rather than overflow the int. */
    if (!(f > -1e8f && f < 1e8f))
        f = 0.0f;
    int i = (int)f;
    switch (wrap) {
    case SCENE_WRAP_CLAMP:
        return i < 0 ? 0 : i >= size ? size - 1 : i;
    case SCENE_WRAP_MIRROR: {
        int m = i % (2 * size);
        if (m < 0)
            m += 2 * size;
        m -= size;
        return (size - 1) - (m >= 0 ? m : -(1 + m));
    }
    case SCENE_WRAP_REPEAT:
    default: {
        int m = i % size;
        return m < 0 ? m + size : m;
    }
    }
}

int scene_mask_texel(const scene_mask *m, float u, float v)
{
    return wrap_texel(v, m->height, m->wrap_t) * m->width + wrap_texel(u, m->width, m->wrap_s);
}

int scene_mask_keeps(const scene *s, uint32_t tri, float b1, float b2)
{
    if (!s->triangle_mask || s->triangle_mask[tri] < 0)
        return 1;
    const scene_mask *m = &s->masks[s->triangle_mask[tri]];
    const uint32_t *t = &s->indices[(size_t)tri * 3];
    const float *a = &s->uvs[(size_t)t[0] * 2], *b = &s->uvs[(size_t)t[1] * 2],
                *c = &s->uvs[(size_t)t[2] * 2];
    const float b0 = 1.0f - b1 - b2;
    float u = b0 * a[0] + b1 * b[0] + b2 * c[0];
    float v = b0 * a[1] + b1 * b[1] + b2 * c[1];
    /* The same arithmetic as the depth pre-pass's fragment shader. */
    float alpha = m->factor * ((float)m->alpha[scene_mask_texel(m, u, v)] / 255.0f);
    return alpha >= m->cutoff;
}

uint32_t scene_ssao_triangle_count(const scene *s)
{
    uint32_t n = 0;
    for (uint32_t i = 0; i < s->entity_count; i++)
        if (s->entities[i].ssao)
            n += s->entities[i].triangle_count;
    return n;
}

void scene_ssao_triangles(const scene *s, uint32_t *tri, uint32_t *entity)
{
    size_t k = 0;
    for (uint32_t e = 0; e < s->entity_count; e++) {
        const scene_entity *ent = &s->entities[e];
        if (!ent->ssao)
            continue;
        for (uint32_t t = ent->first_triangle; t < ent->first_triangle + ent->triangle_count;
             t++, k++) {
            tri[k] = t;
            if (entity)
                entity[k] = e;
        }
    }
}

/* Near and far planes that enclose the bounds as seen from the camera. */
static void planes_from_bounds(const scene *s, camera *cam, double *znear, double *zfar)
{
    double far = 0.0;
    for (int c = 0; c < 8; c++) {
        double p[3];
        for (int r = 0; r < 3; r++)
            p[r] = ((c >> r) & 1 ? s->bounds_max[r] : s->bounds_min[r]) - s->origin[r];
        double z = camera_view_depth(cam, p);
        if (z > far)
            far = z;
    }
    double extent = 0.0;
    for (int r = 0; r < 3; r++)
        extent = fmax(extent, s->bounds_max[r] - s->bounds_min[r]);
    if (!(far > 0.0))
        far = extent > 0 ? extent : 1.0;
    far *= 1.01;
    *zfar = far;
    *znear = far * 1e-3;
}

static int find_camera(const scene *s, const char *want)
{
    for (uint32_t i = 0; i < s->camera_count; i++)
        if (strcmp(s->cameras[i].name, want) == 0)
            return (int)i;
    char *end;
    long idx = strtol(want, &end, 10);
    if (*want && *end == '\0' && idx >= 0 && idx < (long)s->camera_count)
        return (int)idx;
    return -1;
}

int scene_make_camera(const scene *s, const scene_camera_desc *desc, camera *cam,
                      int *used_auto, ao_error *err)
{
    memset(cam, 0, sizeof *cam);
    cam->width = desc->width ? desc->width : 640;
    cam->height = desc->height ? desc->height : 360;
    if (cam->width <= 0 || cam->height <= 0 || cam->width > 16384 || cam->height > 16384) {
        ao_error_set(err, AO_ERR_INPUT, "size: %dx%d is out of range (1..16384)", cam->width,
                     cam->height);
        return -1;
    }
    double up[3] = {0, 1, 0};
    if (desc->has_up)
        memcpy(up, desc->up, sizeof up);
    double yfov_deg = desc->yfov_deg > 0 ? desc->yfov_deg : 60.0;
    if (!(yfov_deg > 0 && yfov_deg < SCENE_MAX_YFOV_DEG)) {
        ao_error_set(err, AO_ERR_INPUT, "yfov: %g degrees is out of range (0..%g)", yfov_deg,
                     SCENE_MAX_YFOV_DEG);
        return -1;
    }
    double znear = 0, zfar = 0;
    int auto_cam = desc->auto_camera;
    if (used_auto)
        *used_auto = 0;
    if (desc->has_look) {
        double eye[3], at[3];
        for (int r = 0; r < 3; r++) {
            eye[r] = desc->look_from[r] - s->origin[r];
            at[r] = desc->look_at[r] - s->origin[r];
        }
        /* Before any arithmetic on them: a square of 1e300 is infinite. */
        for (int r = 0; r < 3; r++)
            if (!(fabs(eye[r]) <= SCENE_MAX_COORD && fabs(at[r]) <= SCENE_MAX_COORD)) {
                ao_error_set(err, AO_ERR_INPUT, "look_from/look_at/up: %g is %g from the "
                             "scene's centre, over the %g both renderers hold in float",
                             fabs(eye[r]) > SCENE_MAX_COORD ? desc->look_from[r] : desc->look_at[r],
                             fmax(fabs(eye[r]), fabs(at[r])), SCENE_MAX_COORD);
                return -1;
            }
        if (camera_look_at(cam, eye, at, up) != 0) {
            ao_error_set(err, AO_ERR_INPUT,
                         "look_from/look_at/up: the view direction is zero or parallel to up");
            return -1;
        }
        cam->yfov = yfov_deg * M_PI / 180.0;
    } else if (!auto_cam && (desc->camera || s->camera_count > 0)) {
        int idx = desc->camera ? find_camera(s, desc->camera) : 0;
        if (idx < 0) {
            ao_error_set(err, AO_ERR_INPUT, "camera: no camera '%s' in the scene (%u cameras)",
                         desc->camera, s->camera_count);
            return -1;
        }
        const scene_camera *sc = &s->cameras[idx];
        /* The glTF camera's own up is its orientation: another up would be
         * another camera. Its field of view may be widened or narrowed. */
        if (desc->has_up) {
            ao_error_set(err, AO_ERR_INPUT, "look_from/look_at/up: up does not apply to the "
                         "glTF camera '%s' (give look_from and look_at for a camera of your own)",
                         sc->name);
            return -1;
        }
        double at[3] = {sc->eye[0] + sc->forward[0], sc->eye[1] + sc->forward[1],
                        sc->eye[2] + sc->forward[2]};
        if (camera_look_at(cam, sc->eye, at, sc->up) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "cameras: '%s' has a degenerate transform", sc->name);
            return -1;
        }
        cam->yfov = desc->yfov_deg > 0 ? yfov_deg * M_PI / 180.0 : sc->yfov;
        znear = sc->znear;
        zfar = sc->zfar;
    } else {
        if (!auto_cam && used_auto)
            *used_auto = 1;
        /* Frame the bounding sphere from above and to one side. */
        double radius = 0;
        for (int r = 0; r < 3; r++)
            radius += 0.25 * (s->bounds_max[r] - s->bounds_min[r]) *
                      (s->bounds_max[r] - s->bounds_min[r]);
        radius = sqrt(radius);
        if (!(radius > 0))
            radius = 1.0;
        double fov = yfov_deg * M_PI / 180.0;
        double aspect = (double)cam->width / cam->height;
        double half = fmin(fov, 2 * atan(tan(fov / 2) * aspect)) / 2;
        double dist = radius / sin(half);
        double dir[3] = {0.55, 0.45, 0.70};
        double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        double eye[3], at[3] = {0, 0, 0};
        for (int r = 0; r < 3; r++)
            eye[r] = dir[r] / len * dist;
        camera_look_at(cam, eye, at, up);
        cam->yfov = fov;
    }
    double bnear, bfar;
    planes_from_bounds(s, cam, &bnear, &bfar);
    cam->znear = desc->znear > 0 ? desc->znear : znear > 0 ? znear : bnear;
    cam->zfar = desc->zfar > 0 ? desc->zfar : zfar > 0 ? zfar : bfar;
    if (!(cam->zfar > cam->znear)) {
        ao_error_set(err, AO_ERR_INPUT, "near/far: far (%g) must exceed near (%g)", cam->zfar,
                     cam->znear);
        return -1;
    }
    return scene_check_range(s, cam, err);
}

int scene_check_range(const scene *s, const camera *cam, ao_error *err)
{
    double extent = 0, dist = 0;
    for (int r = 0; r < 3; r++) {
        extent = fmax(extent, fmax(fabs(s->bounds_max[r] - s->origin[r]),
                                   fabs(s->bounds_min[r] - s->origin[r])));
        dist += cam->eye[r] * cam->eye[r];
    }
    dist = sqrt(dist);
    if (!(extent <= SCENE_MAX_COORD)) {
        ao_error_set(err, AO_ERR_INPUT, "bounds: the scene reaches %g from its centre, over the "
                     "%g both renderers hold in float", extent, SCENE_MAX_COORD);
        return -1;
    }
    if (!(dist <= SCENE_MAX_COORD)) {
        ao_error_set(err, AO_ERR_INPUT, "look_from/look_at/up: the eye is %g from the scene's "
                     "centre, over the %g both renderers hold in float", dist, SCENE_MAX_COORD);
        return -1;
    }
    /* Window depth is about 1 - near/z: past z/near = 1e7 a float holds
     * 1.0 exactly and SSAO sees background where there is surface. What
     * counts is the deepest surface there can be (the bounds, up to far),
     * not far itself: a far plane set far away costs nothing. A ratio made
     * as near * 1e6 may round a hair above 1e6. */
    camera c = *cam;
    double bnear, bfar;
    planes_from_bounds(s, &c, &bnear, &bfar);
    double deepest = fmin(cam->zfar, bfar);
    if (!(deepest / cam->znear <= SCENE_MAX_DEPTH_RATIO * (1 + 1e-9))) {
        ao_error_set(err, AO_ERR_INPUT, "near/far: the scene lies to depth %g with near %g, a "
                     "ratio of %g, over the %g SSAO's depth buffer resolves (raise near)",
                     deepest, cam->znear, deepest / cam->znear, SCENE_MAX_DEPTH_RATIO);
        return -1;
    }
    return 0;
}

uint64_t scene_hash_bytes(uint64_t h, const void *data, size_t n)
{
    const unsigned char *b = data;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

uint64_t scene_hash_file(uint64_t h, const char *path)
{
    /* Only regular files, never waited on: the loader has refused any other
     * before the hash is taken, but the hash must not hang either. */
    size_t size = 0, left;
    int fd = fs_open_regular(path, FS_MAX_SCENE_FILE, &size, NULL);
    if (fd < 0)
        return scene_hash_bytes(h, "missing:", 8); /* a missing buffer changes the hash too */
    static const size_t CHUNK = 1 << 20;
    unsigned char *buf = malloc(CHUNK);
    ssize_t n;
    /* The size the file had when opened, and no byte past it: a file that
     * grows while read is hashed as what it was, and never read for ever. */
    for (left = size; buf && left > 0 && (n = read(fd, buf, left < CHUNK ? left : CHUNK)) > 0;
         left -= (size_t)n)
        h = scene_hash_bytes(h, buf, (size_t)n);
    free(buf);
    close(fd);
    return h;
}

void scene_describe_camera(const scene *s, const camera *cam, char *buf, int size)
{
    snprintf(buf, (size_t)size,
             "size=%dx%d eye=%.17g,%.17g,%.17g forward=%.17g,%.17g,%.17g up=%.17g,%.17g,%.17g "
             "yfov_deg=%.17g near=%.17g far=%.17g",
             cam->width, cam->height, cam->eye[0] + s->origin[0], cam->eye[1] + s->origin[1],
             cam->eye[2] + s->origin[2], cam->forward[0], cam->forward[1], cam->forward[2],
             cam->up[0], cam->up[1], cam->up[2], cam->yfov * 180.0 / M_PI, cam->znear, cam->zfar);
}

void scene_camera_flags(const scene *s, const camera *cam, char *buf, int size)
{
    double e[3], a[3];
    for (int k = 0; k < 3; k++) {
        e[k] = cam->eye[k] + s->origin[k];
        a[k] = e[k] + cam->forward[k];
    }
    snprintf(buf, (size_t)size,
             "--look-from %.17g,%.17g,%.17g --look-at %.17g,%.17g,%.17g --up %.17g,%.17g,%.17g "
             "--yfov %.17g --near %.17g --far %.17g --size %dx%d",
             e[0], e[1], e[2], a[0], a[1], a[2], cam->up[0], cam->up[1], cam->up[2],
             cam->yfov * 180.0 / M_PI, cam->znear, cam->zfar, cam->width, cam->height);
}

void scene_camera_meta(const scene *s, const camera *cam, image *img)
{
    char buf[1024];
    scene_describe_camera(s, cam, buf, sizeof buf);
    image_set_meta(img, META_CAMERA, buf);
    scene_camera_flags(s, cam, buf, sizeof buf);
    image_set_meta(img, META_CAMERA_FLAGS, buf);
}
