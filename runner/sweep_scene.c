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
    uint64_t h = c->s->content_hash;
    char key[2048];
    char camdesc[512];
    camera_describe(&c->cam, camdesc, sizeof camdesc);
    c->scene_hash = scene_hash_bytes(scene_hash_bytes(h, camdesc, strlen(camdesc)), &sc->width, sizeof sc->width);
    c->scene_hash = scene_hash_bytes(c->scene_hash, &sc->height, sizeof sc->height);
    snprintf(c->cache, sizeof c->cache, "%s", cache);
    int len = snprintf(key, sizeof key, "%s|%dx%d|stderr=%.9g|max=%d|seed=%u|v=%s|", camdesc,
                       sc->width, sc->height, p->ref_stderr, p->ref_max_spp, p->ref_seed,
                       SSAOVAL_VERSION);
    for (int k = 0; k < c->rd.radius_count && len < (int)sizeof key - 32; k++)
        len += snprintf(key + len, sizeof key - (size_t)len, "%.17g,", c->rd.radii[k]);
    /* The screen-space truth's variants: a reference without them (or with
     * others) is another entry. */
    if (len < (int)sizeof key - 1)
        rtao_ss_flags(&c->rd.ss, key + len, (int)sizeof key - len);
    h = scene_hash_bytes(h, key, strlen(key));
    snprintf(c->ref_path, sizeof c->ref_path, "%s/ref-%s-%016llx.exr", cache, sc->name,
             (unsigned long long)h);
    if (fs_exists(c->ref_path)) {
        ao_error rerr = {0};
        c->ref = image_read(c->ref_path, &rerr);
        if (c->ref && sweep_cache_entry_is(c->ref, key, c->s))
            return check_view_surface(sc, c->ref, d, err) != 0 ? -1 : (stats->references_cached++, 0);
        if (c->ref)
            stats->references_refused++;
        image_destroy(c->ref); /* unreadable or not this key: rendered again */
        c->ref = NULL;
    }
    if (d->dry_run)
        return 0; /* c->ref NULL: it would be rendered */
    rtao_scene *rs = rtao_scene_create(c->s, 0, err);
    if (!rs)
        return -1;
    rtao_stats st;
    c->rd.progress = 0;
    c->ref = rtao_render(rs, &c->cam, &c->rd, &st, err);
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
    if (check_view_surface(sc, c->ref, d, err) != 0)
        return -1;
    return sweep_cache_write(c->ref, key, c->ref_path, err);
}

void sweep_scene_close(scene_ctx *c)
{
    image_destroy(c->ref);
    scene_destroy(c->s);
}
