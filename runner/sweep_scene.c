/* sweep_scene: a view's scene, camera and reference while its points are
 * drawn; the reference cache, whose entries prove themselves. */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <sched.h>
#include <unistd.h>

#include "external.h"
#include "meta_keys.h"
#include "point_renderer.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include "sweep.h"
#include "sweep_run.h"
#include "sweep_scene.h"
#include "build_id.h"
#include "version.h"

/* ---- the reference cache ------------------------------------------------ */

/* A view that sees almost no surface measures nothing: refused before any
 * SSAO point is rendered (SWEEP_MIN_SURFACE). */
static int check_view_surface(const sweep_scene *sc, const image *ref, const sweep_run_desc *d,
                              ao_error *err)
{
    /* An eye whose probe rays mostly meet the backs of surfaces stands
     * inside a closed solid (or behind one-sided walls): warned, named;
     * refused below when it sees too little. */
    const char *eb = image_get_meta(ref, META_EYE_BACKS);
    int backs = 0, rays = 0;
    if (eb && sscanf(eb, "%d/%d", &backs, &rays) == 2 && rays > 0 && 2 * backs > rays && d->warn) {
        char line[1400];
        snprintf(line, sizeof line, "%s: view '%s' starts inside geometry (%d of %d probe rays "
                 "meet the back of a surface)", sc->path, sc->view[0] ? sc->view : sc->name, backs,
                 rays);
        d->warn(d->warn_ctx, line);
    }
    const float *mask = image_channel(ref, "mask");
    size_t n = (size_t)ref->width * ref->height;
    long surface = 0;
    for (size_t i = 0; mask && i < n; i++)
        surface += mask[i] > 0.5f;
    long need = (long)fmax(SWEEP_MIN_SURFACE_PIXELS, SWEEP_MIN_SURFACE_FRACTION * (double)n);
    if (mask && surface < need) {
        ao_error_set(err, AO_ERR_INPUT, "%s: view '%s' sees surface at %ld of %zu pixels, under "
                     "the minimum of %ld: it looks past the scene or starts inside it",
                     sc->path, sc->view[0] ? sc->view : sc->name, surface, n, need);
        return -1;
    }
    return 0;
}

/* A cache entry proves itself: the key it records, and the scene's
 * content hash, must be the ones its name promises (a file copied over
 * another's name, a stale entry, a hash collision is rendered again). */
int sweep_cache_entry_is(const image *entry, const char *key, const scene *s)
{
    const char *rk = image_get_meta(entry, META_CACHE_KEY);
    const char *rh = image_get_meta(entry, META_SCENE_HASH);
    const char *rp = image_get_meta(entry, META_PIXELS_HASH);
    char want[20], pixels[17];
    snprintf(want, sizeof want, "%016llx", (unsigned long long)s->content_hash);
    if (!rk || strcmp(rk, key) != 0 || !rh || strcmp(rh, want) != 0 || !rp)
        return 0;
    /* Its pixels as they were written: an entry edited or corrupted with
     * its headers kept is no yardstick. */
    image_pixels_hash(entry, pixels);
    return strcmp(rp, pixels) == 0;
}

/* Writes a cache entry: its key, and the checksum of its pixels that
 * cache_entry_is checks. */
int sweep_cache_write(image *entry, const char *key, const char *path, ao_error *err)
{
    char pixels[17];
    image_set_meta(entry, META_CACHE_KEY, key);
    image_pixels_hash(entry, pixels);
    image_set_meta(entry, META_PIXELS_HASH, pixels);
    return image_write_exr(entry, path, err);
}

image *sweep_cache_read(const char *path, const char *key, const scene *s, int *refused)
{
    if (!fs_exists(path))
        return NULL;
    ao_error rerr = {0};
    image *img = image_read(path, &rerr);
    if (img && !sweep_cache_entry_is(img, key, s)) {
        image_destroy(img); /* not this key: rendered again */
        img = NULL;
        if (refused)
            (*refused)++;
    }
    return img;
}

/* A reference's progress: lines in a log (a CI's, at least every 10 s
 * once it has run 10 s: a minute's reference says where it is), never a
 * bar on a terminal, where the sweep's own bar is drawn. */
static void reference_progress(rtao_desc *rd, const sweep_run_desc *d, const char *label)
{
    rd->progress = d->progress && !isatty(2);
    rd->progress_label = label;
}

/* A cache entry of a reference: the key (everything it depends on) and
 * its file. */
static void ref_key(const sweep_scene *sc, const scene *s, const camera *cam, const rtao_desc *rd,
                    const char *cache, const char *tag, char *key, size_t ksize, char *path,
                    size_t psize)
{
    char camdesc[512];
    camera_describe(cam, camdesc, sizeof camdesc);
    int len = snprintf(key, ksize, "%s|%dx%d|stderr=%.9g|max=%d|seed=%u|v=%s|", camdesc, sc->width,
                       sc->height, rd->target_stderr, rd->max_spp, rd->seed, SSAOVAL_VERSION);
    for (int k = 0; k < rd->radius_count && len < (int)ksize - 32; k++)
        len += snprintf(key + len, ksize - (size_t)len, "%.17g,", rd->radii[k]);
    /* The screen-space truth's variants: a reference without them (or with
     * others) is another entry. */
    if (len < (int)ksize - 1)
        rtao_ss_flags(&rd->ss, key + len, (int)ksize - len);
    uint64_t h = scene_hash_bytes(s->content_hash, key, strlen(key));
    snprintf(path, psize, "%s/%s-%s-%016llx.exr", cache, tag, sc->name, (unsigned long long)h);
}

/* Which samples a reference drew: its seed and camera (rtao_samples_id). */
static unsigned long long samples_id(uint32_t seed, const camera *cam)
{
    char sd[16], desc[512];
    snprintf(sd, sizeof sd, "%u", seed);
    camera_describe(cam, desc, sizeof desc);
    return rtao_samples_id(sd, desc);
}

/* A path view's frames: their cameras, and each frame's reference from
 * the cache or rendered: the view's radii, the path's standard error
 * (reference.path_stderr: the flicker is a difference of two frames), no
 * screen-space truth (the motion metrics read the truth alone), each
 * camera's own samples (rtao_camera_seed). */
static int open_path(const sweep_plan *p, int si, const char *cache, scene_ctx *c,
                     const sweep_run_desc *d, sweep_run_stats *stats, ao_error *err)
{
    const sweep_scene *sc = &p->scenes[si];
    scene_camera_desc *cds = NULL;
    int n = sweep_path_descs(sc, &cds, &c->t0, &c->fps, err);
    if (n < 1)
        return -1;
    c->cams = calloc((size_t)n, sizeof *c->cams);
    c->frame_refs = calloc((size_t)n, sizeof *c->frame_refs);
    c->frame_samples = calloc((size_t)n, sizeof *c->frame_samples);
    if (!c->cams || !c->frame_refs || !c->frame_samples) {
        free(cds);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    c->frames = n;
    int rc = 0;
    for (int k = 0; k < n && rc == 0; k++) {
        int used_auto = 0;
        if ((rc = scene_make_camera(c->s, &cds[k], &c->cams[k], &used_auto, err)) != 0)
            ao_error_prefix(err, "%s: frame %d: ", sc->name, k);
    }
    free(cds);
    if (rc != 0)
        return -1;
    rtao_scene *rs = NULL;
    /* One progress for the frames (each is short: a log would hear nothing
     * of them for the whole walk). */
    char label[96];
    snprintf(label, sizeof label, "reference %.40s frames", sc->name);
    progress *fp = d->progress && !d->dry_run ? progress_begin(label, (uint64_t)n) : NULL;
    for (int k = 0; k < n; k++) {
        progress_add(fp, k > 0, 0);
        rtao_desc rd = c->rd;
        rd.ss.on = 0;
        rd.target_stderr = p->ref_path_stderr, rd.max_spp = p->ref_path_max_spp;
        rd.seed = rtao_camera_seed(c->rd.seed, &c->cams[k]);
        c->frame_samples[k] = samples_id(rd.seed, &c->cams[k]);
        char key[2048], path[1400];
        ref_key(sc, c->s, &c->cams[k], &rd, cache, "frame", key, sizeof key, path, sizeof path);
        image *img = sweep_cache_read(path, key, c->s, &stats->references_refused);
        if (img) {
            c->frame_refs[k] = img;
            continue;
        }
        if (d->dry_run)
            continue;
        if (!rs && !(rs = rtao_scene_create(c->s, 0, err)))
            return -1;
        rtao_stats st;
        rd.progress = 0;
        if (!(img = rtao_render(rs, &c->cams[k], &rd, &st, err))) {
            rtao_scene_destroy(rs);
            progress_end(fp);
            return -1;
        }
        stats->reference_seconds += st.seconds;
        image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
        image_set_meta(img, META_SCENE, sc->path);
        c->frame_refs[k] = img;
        if (sweep_cache_write(img, key, path, err) != 0) {
            rtao_scene_destroy(rs);
            progress_end(fp);
            return -1;
        }
    }
    progress_add(fp, n > 0, 0);
    progress_end(fp);
    rtao_scene_destroy(rs);
    return 0;
}

/* Loads the scene and its camera, and finds or renders its reference. */
int sweep_scene_open(const sweep_plan *p, int si, const char *cache, scene_ctx *c,
                      const sweep_run_desc *d, sweep_run_stats *stats, ao_error *err)
{
    const sweep_scene *sc = &p->scenes[si];
    memset(c, 0, sizeof *c);
    scene_load_desc ld = {.normals = 1, .materials = 1};
    c->s = scene_load(sc->path, &ld, err);
    if (!c->s)
        return -1;
    scene_camera_desc cd;
    sweep_scene_camera_desc(sc, &cd);
    int used_auto = 0;
    if (scene_make_camera(c->s, &cd, &c->cam, &used_auto, err) != 0) {
        ao_error_prefix(err, "%s: ", sc->path);
        return -1;
    }
    if (sweep_reference_desc(p, si, &c->rd, err) != 0)
        return -1;
    /* Content hash of everything the reference depends on. */
    char key[2048];
    char camdesc[512];
    camera_describe(&c->cam, camdesc, sizeof camdesc);
    c->scene_hash = scene_hash_bytes(scene_hash_bytes(c->s->content_hash, camdesc, strlen(camdesc)),
                                     &sc->width, sizeof sc->width);
    c->scene_hash = scene_hash_bytes(c->scene_hash, &sc->height, sizeof sc->height);
    snprintf(c->cache, sizeof c->cache, "%s", cache);
    ref_key(sc, c->s, &c->cam, &c->rd, cache, "ref", key, sizeof key, c->ref_path,
            sizeof c->ref_path);
    if ((c->ref = sweep_cache_read(c->ref_path, key, c->s, &stats->references_refused))) {
        if (check_view_surface(sc, c->ref, d, err) != 0)
            return -1;
        stats->references_cached++;
        return sc->frames ? open_path(p, si, cache, c, d, stats, err) : 0;
    }
    if (d->dry_run)
        return 0; /* c->ref NULL: it would be rendered */
    rtao_scene *rs = rtao_scene_create(c->s, 0, err);
    if (!rs)
        return -1;
    rtao_stats st;
    char label[96];
    snprintf(label, sizeof label, "reference %.60s", sc->name);
    reference_progress(&c->rd, d, label);
    c->ref = rtao_render(rs, &c->cam, &c->rd, &st, err);
    c->rd.progress = 0, c->rd.progress_label = NULL; /* the label was this frame's */
    int hits = 0, backs = 0;
    double nearest;
    rtao_probe(rs, c->cam.eye, &hits, &backs, &nearest, NULL);
    rtao_scene_destroy(rs);
    if (!c->ref)
        return -1;
    /* Where the eye stands, kept with the reference (a cached one says it
     * again without a BVH): check_view_surface warns of an eye inside. */
    image_set_metaf(c->ref, META_EYE_BACKS, "%d/%d", backs, RTAO_PROBE_RAYS);
    stats->references_rendered++;
    stats->reference_seconds += st.seconds;
    image_set_meta(c->ref, META_VERSION, SSAOVAL_VERSION);
    image_set_meta(c->ref, META_SCENE, sc->path);
    if (check_view_surface(sc, c->ref, d, err) != 0 ||
        sweep_cache_write(c->ref, key, c->ref_path, err) != 0)
        return -1;
    return sc->frames ? open_path(p, si, cache, c, d, stats, err) : 0;
}

void sweep_scene_close(scene_ctx *c)
{
    for (int k = 0; k < c->frames; k++)
        image_destroy(c->frame_refs[k]);
    free(c->frame_refs), free(c->cams), free(c->frame_samples);
    image_destroy(c->ref);
    scene_destroy(c->s);
}
