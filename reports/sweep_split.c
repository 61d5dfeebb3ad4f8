/* sweep_split: why a point is wrong, from its image, its converged twin's
 * and its view's reference (the truth T and the screen-space truth H):
 * metric.h's error split, on exactly the pixels the point was scored on.
 * Plain C: it reads images, renders nothing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"
#include "image.h"
#include "meta_keys.h"
#include "metric.h"
#include "rtao_desc.h"
#include "sweep.h"

int sweep_reference_desc(const sweep_plan *p, int si, rtao_desc *rd, ao_error *err)
{
    memset(rd, 0, sizeof *rd);
    rd->target_stderr = p->ref_stderr, rd->max_spp = p->ref_max_spp, rd->seed = p->ref_seed;
    rd->ss = p->ref_ss;
    /* A thickness given per radius, in this view's scene units. */
    for (int k = 0; k < rd->ss.thickness_count; k++)
        if (rd->ss.thickness_per_radius & (1u << k))
            rd->ss.thickness[k] *= p->scenes[si].ao_radius;
    rd->ss.thickness_per_radius = 0;
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        if (q->scene != si)
            continue;
        int seen = 0;
        for (int k = 0; k < rd->radius_count; k++)
            seen |= rd->radii[k] == q->radius;
        if (seen)
            continue;
        if (rd->radius_count == RTAO_MAX_RADII) {
            ao_error_set(err, AO_ERR_INPUT, "%s: ssao.radius_scale: more than %d radii",
                         p->source, RTAO_MAX_RADII);
            return -1;
        }
        rd->radii[rd->radius_count++] = q->radius;
    }
    *rd = rtao_desc_resolve(*rd);
    return 0;
}

int sweep_reference_is(const sweep_plan *p, int si, const image *ref, char *why, size_t size)
{
    const sweep_scene *sc = &p->scenes[si];
    rtao_desc rd;
    ao_error e = {0};
    char want[1024];
    const char *hash = image_get_meta(ref, META_SCENE_HASH), *cam = image_get_meta(ref, META_CAMERA),
               *flags = image_get_meta(ref, META_SETTINGS_FLAGS);
    if (sweep_reference_desc(p, si, &rd, &e) != 0) {
        snprintf(why, size, "%s", e.msg);
        return -1;
    }
    rtao_desc_flags(&rd, want, sizeof want);
    if (ref->width != sc->width || ref->height != sc->height)
        snprintf(why, size, "size %dx%d, not the view's %dx%d", ref->width, ref->height,
                 sc->width, sc->height);
    else if (!hash || strcmp(hash, sc->scene_hash) != 0)
        snprintf(why, size, "the scene's content hash %s, not %s", hash ? hash : "(none)",
                 sc->scene_hash);
    else if (!cam || strcmp(cam, sc->camera_world) != 0)
        snprintf(why, size, "the camera %s, not the view's %s", cam ? cam : "(none)",
                 sc->camera_world);
    else if (!flags || strcmp(flags, want) != 0)
        snprintf(why, size, "its settings '%s', not the plan's '%s'", flags ? flags : "(none)",
                 want);
    else {
        /* Its pixels as the cache wrote them: a copy edited with its
         * headers kept splits nothing. */
        const char *ph = image_get_meta(ref, META_PIXELS_HASH);
        char pixels[17];
        image_pixels_hash(ref, pixels);
        if (!ph || strcmp(ph, pixels) != 0)
            snprintf(why, size, "its pixels are not those it was written with (pixels hash %s, "
                     "recorded %s)", pixels, ph ? ph : "none");
        else
            return 0;
    }
    return -1;
}

/* A file of the results folder, at the size it must be. */
static image *folder_image(const char *dir, const char *path, int w, int h, ao_error *err)
{
    if (!fs_is_regular_inside(path, dir)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not a regular file inside %s (a link leaving it?): "
                     "not read", path, dir);
        return NULL;
    }
    return image_read_sized(path, w, h, err);
}

image *sweep_point_image(const char *dir, const sweep_plan *p, const sweep_point *q,
                         const char *suffix, ao_error *err)
{
    char path[1400];
    const sweep_scene *sc = &p->scenes[q->scene];
    int frames = strcmp(suffix, SWEEP_FRAMES_SUFFIX) == 0 && sc->frames > 0 ? sc->frames : 1;
    sweep_point_path(dir, p, q, suffix, path, sizeof path);
    return folder_image(dir, path, sc->width, sc->height * frames, err);
}

image *sweep_view_reference(const char *dir, const sweep_plan *p, int si, ao_error *err)
{
    char path[1400], why[1200];
    snprintf(path, sizeof path, "%s/points/%s/%s", dir, p->scenes[si].name, SWEEP_REFERENCE_FILE);
    image *ref = folder_image(dir, path, p->scenes[si].width, p->scenes[si].height, err);
    if (ref && sweep_reference_is(p, si, ref, why, sizeof why) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not this plan's reference: %s", path, why);
        image_destroy(ref);
        ref = NULL;
    }
    return ref;
}

int sweep_reference_named(const char *path, const char *scene)
{
    const char *base = path ? strrchr(path, '/') : NULL;
    base = base ? base + 1 : path;
    if (!base)
        return 0;
    size_t n = strlen(scene), bl = strlen(base);
    return bl == 4 + n + 1 + 16 + 4 && strncmp(base, "ref-", 4) == 0 &&
           strncmp(base + 4, scene, n) == 0 && base[4 + n] == '-' &&
           strspn(base + 5 + n, "0123456789abcdef") == 16 && strcmp(base + 5 + n + 16, ".exr") == 0;
}

int sweep_point_split(const sweep_plan *p, const sweep_point *q, const image *s_img,
                      const image *c_img, const image *ref, metric_split *out,
                      float *maps[METRIC_SPLIT_MAPS], ao_error *err)
{
    rtao_desc rd;
    if (sweep_reference_desc(p, q->scene, &rd, err) != 0)
        return -1;
    int ri = 0;
    while (ri < rd.radius_count && rd.radii[ri] != q->radius)
        ri++;
    if (ri == rd.radius_count) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: radius %g is not the reference's", q->id, q->radius);
        return -1;
    }
    char an[96], sn[96];
    rtao_channel_names(&rd, ri, an, sn);
    /* The pixels the point was scored on (sweep_point.c's metric_compare). */
    metric_images in = metric_images_of(s_img, NULL, ref, an);
    const float *twin = image_channel(c_img, "ao");
    if (!in.test || !in.ref || !twin || c_img->width != s_img->width ||
        c_img->height != s_img->height) {
        ao_error_set(err, AO_ERR_INPUT, "%s: the point, its twin and the reference (%s) are not "
                     "images of one size with their channels", q->id, an);
        return -1;
    }
    size_t n = (size_t)in.width * in.height;
    unsigned char *valid = malloc(n);
    metric_desc md = {0};
    if (!valid || metric_valid_map(&in, &md, valid) != 0) {
        free(valid);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    metric_split_images si = {.width = in.width, .height = in.height, .setting = in.test,
                              .twin = twin, .truth = in.ref, .valid = valid};
    /* H, and where rendered H with the guard band and with two layers. */
    rtao_ss_variant vs[RTAO_SS_MAX_VARIANTS];
    int pick[3], nv = rtao_ss_variants(&rd, vs);
    rtao_ss_split_picks(vs, nv, pick);
    const float **hs[3] = {&si.screen, &si.screen_guard, &si.screen_layers};
    int rc = 0;
    for (int k = 0; k < 3 && rc == 0; k++) {
        if (pick[k] < 0)
            continue;
        rtao_ss_channel_names_at(&rd, pick[k], ri, an, sn);
        if (!(*hs[k] = image_channel(ref, an))) {
            ao_error_set(err, AO_ERR_INPUT, "the reference has no channel %s (its "
                         "screen_space is the plan's?)", an);
            rc = -1;
        }
    }
    if (rc == 0)
        rc = metric_split_compute(&si, out, maps, err);
    free(valid);
    return rc;
}
