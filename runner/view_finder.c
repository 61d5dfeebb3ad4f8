/* view_finder: the views a scene is worth measuring in (view_finder.h). */
#include "view_finder.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "rtao.h"

/* An eye inside stands in a space whose probe rays meet surfaces this far
 * away on average, at least (a fraction of the scene's diagonal). */
#define INSIDE_MIN_EXTENT 0.1
enum { PROBE_W = 64, PROBE_H = 36, MAX_EYES = 48, YAWS = 8 };

typedef struct view {
    double eye[3], dir[3];   /* scene-relative */
    double valid, structure; /* fractions of the probe's pixels */
    double score;
    double floor_gap, clearance;
    int inside;
} view;

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* A view's camera, made as a sweep will make it from the printed flags
 * (world coordinates, near and far from the bounds), so that what is judged
 * here is what the sweep renders. */
static int make_cam(const scene *s, const view *v, double yfov_deg, int w, int h, camera *cam, ao_error *err)
{
    scene_camera_desc cd = {.has_look = 1, .yfov_deg = yfov_deg, .width = w, .height = h};
    for (int a = 0; a < 3; a++)
        cd.look_from[a] = v->eye[a] + s->origin[a], cd.look_at[a] = cd.look_from[a] + v->dir[a];
    int used_auto = 0;
    return scene_make_camera(s, &cd, cam, &used_auto, err);
}

/* The reference AO of a view at w x h: its valid (surface) fraction and the
 * fraction of pixels whose AO is neither open nor black (0.02 < 1 - AO <
 * 0.9: creases, contact shadows, corners). The image when keep. */
static image *judge(rtao_scene *rs, const scene *s, const view *v, double yfov, int w, int h, double radius,
                    uint32_t seed, int spp, double *valid, double *structure, ao_error *err)
{
    camera cam;
    ao_error cerr = {0};
    if (make_cam(s, v, yfov, w, h, &cam, &cerr) != 0) { /* no camera: judged as seeing nothing */
        *valid = *structure = 0;
        return NULL;
    }
    rtao_desc d = {.radii = {radius}, .radius_count = 1, .spp = spp, .seed = seed};
    image *img = rtao_render(rs, &cam, &d, NULL, err);
    if (!img)
        return NULL;
    const float *ao = image_channel(img, "ao"), *mask = image_channel(img, "mask");
    long surf = 0, st = 0;
    for (int i = 0; i < w * h; i++)
        if (mask && mask[i] > 0.5f) {
            surf++;
            st += 1 - ao[i] > 0.02f && 1 - ao[i] < 0.9f;
        }
    *valid = (double)surf / (w * h);
    *structure = (double)st / (w * h);
    return img;
}

/* Candidate eyes inside the scene: points in free space (clearance from
 * every surface) that most directions see a surface from (enclosed), lifted
 * to a person's eye height above the floor below them. */
static int inside_eyes(const rtao_scene *rs, const scene *s, uint32_t seed, double clearance, double diag,
                       view *out, int cap)
{
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++)
        lo[a] = s->bounds_min[a] - s->origin[a], hi[a] = s->bounds_max[a] - s->origin[a];
    rng_pcg32 r = rng_pcg32_seed(seed, 11);
    int n = 0;
    int tries = 0;
    double extent = 0;
    for (; tries < 2000 && n < cap; tries++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = lo[a] + (hi[a] - lo[a]) * (rng_pcg32_next(&r) + 0.5) / 4294967296.0;
        int hits, backs;
        double nearest;
        rtao_probe(rs, p, &hits, &backs, &nearest, &extent);
        if (hits < 12 || backs * 2 > hits || nearest < clearance)
            continue; /* outside, inside a solid, or too close to a wall */
        const double down[3] = {0, -1, 0}, upv[3] = {0, 1, 0};
        double f = rtao_cast(rs, p, down, NULL), c = rtao_cast(rs, p, upv, NULL);
        if (!isfinite(f) || !isfinite(c))
            continue;
        /* A person's eyes: 1.6 above the floor in a room of a person's
         * size (2 to 20 tall: glTF is in metres), else halfway up (a model
         * in other units). */
        double gap = f + c, lift = gap >= 2.0 && gap <= 20.0 ? fmin(1.6, gap - clearance) : 0.5 * gap;
        view v = {.eye = {p[0], p[1] - f + lift, p[2]}, .inside = 1, .floor_gap = lift};
        rtao_probe(rs, v.eye, &hits, &backs, &nearest, &extent);
        /* A place to stand: an enclosure a good part of the scene across (a
         * room of a level or a house), not a pocket of a machine (a
         * cylinder's bore, seen from outside instead). */
        if (hits < 12 || backs * 2 > hits || nearest < 0.5 * clearance || extent < INSIDE_MIN_EXTENT * diag)
            continue;
        v.clearance = nearest;
        out[n++] = v;
    }
    return n;
}

/* Candidate eyes around an object (no inside): on spheres about the bounds'
 * centre, from one that frames them to closer ones (a small object seen
 * whole leaves most pixels background), 8 azimuths at two elevations,
 * looking at the centre, each clear of every surface. */
static int around_eyes(const rtao_scene *rs, const scene *s, double yfov_deg, double clearance, view *out, int cap)
{
    double c[3], r = 0;
    for (int a = 0; a < 3; a++) {
        c[a] = 0.5 * (s->bounds_min[a] + s->bounds_max[a]) - s->origin[a];
        r += pow(0.5 * (s->bounds_max[a] - s->bounds_min[a]), 2);
    }
    r = sqrt(r);
    static const double scale[3] = {1.0, 0.7, 0.5};
    int n = 0;
    for (int z = 0; z < 3; z++)
        for (int e = 0; e < 2; e++)
            for (int k = 0; k < 8 && n < cap; k++) {
                double dist = r / sin(0.5 * yfov_deg * M_PI / 180.0) * 0.8 * scale[z];
                double el = (e ? 40.0 : 15.0) * M_PI / 180, az = (k + 0.5 * e) * M_PI / 4;
                view v = {0};
                double d[3] = {cos(el) * cos(az), sin(el), cos(el) * sin(az)};
                for (int a = 0; a < 3; a++)
                    v.eye[a] = c[a] + dist * d[a], v.dir[a] = -d[a];
                int hits, backs;
                double nearest;
                rtao_probe(rs, v.eye, &hits, &backs, &nearest, NULL);
                if (nearest < clearance)
                    continue;
                v.clearance = isfinite(nearest) ? nearest : dist;
                out[n++] = v;
            }
    return n;
}

/* Greedy: the best score first, then the best of those far enough from
 * every chosen one (in position, or in direction from the same place);
 * the bar lowers until n are found or none is left. */
static int choose(view *c, int nc, int n, double diag, int *pick)
{
    int np = 0;
    unsigned char *used = calloc((size_t)(nc > 0 ? nc : 1), 1);
    for (double apart = 0.25 * diag; np < n && used; apart *= 0.5) {
        for (;;) {
            int best = -1;
            for (int i = 0; i < nc; i++) {
                if (used[i] || c[i].valid < VIEWS_MIN_VALID || c[i].score <= 0)
                    continue;
                int far = 1;
                for (int k = 0; k < np && far; k++) {
                    const view *q = &c[pick[k]];
                    double dx = c[i].eye[0] - q->eye[0], dy = c[i].eye[1] - q->eye[1], dz = c[i].eye[2] - q->eye[2];
                    double dist = sqrt(dx * dx + dy * dy + dz * dz);
                    far = dist >= apart || (dist >= 0.1 * apart && dot3(c[i].dir, q->dir) < 0.5);
                }
                if (far && (best < 0 || c[i].score > c[best].score))
                    best = i;
            }
            if (best < 0 || np == n)
                break;
            used[best] = 1;
            pick[np++] = best;
        }
        if (apart < 1e-6 * diag)
            break;
    }
    free(used);
    return np;
}

int view_find(const scene *s, const view_finder_desc *d, view_finder_result *out, ao_error *err)
{
    memset(out, 0, sizeof *out);
    int n = d->n > 0 ? d->n : 4;
    n = n > 64 ? 64 : n;
    int w = d->width > 0 ? d->width : 224, h = d->height > 0 ? d->height : 126;
    double yfov = d->yfov_deg > 0 ? d->yfov_deg : 60;
    rtao_scene *rs = rtao_scene_create(s, 0, err);
    if (!rs)
        return -1;
    double diag = 0;
    for (int a = 0; a < 3; a++)
        diag += pow(s->bounds_max[a] - s->bounds_min[a], 2);
    diag = sqrt(diag);
    double radius = d->radius > 0 ? d->radius
                    : s->defaults.has_ao_radius ? s->defaults.ao_radius : 0.01 * diag;
    double clearance = fmax(2 * radius, 0.02 * diag);
    out->radius = radius, out->yfov_deg = yfov, out->width = w, out->height = h;
    view *cand = calloc((size_t)MAX_EYES * YAWS, sizeof *cand), *eyes = calloc(MAX_EYES, sizeof *eyes);
    int *pick = calloc((size_t)n, sizeof *pick);
    if (!cand || !eyes || !pick) {
        free(cand), free(eyes), free(pick);
        rtao_scene_destroy(rs);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    int ne = inside_eyes(rs, s, d->seed, clearance, diag, eyes, MAX_EYES), nc = 0;
    int inside = ne >= 1;
    if (!inside)
        ne = around_eyes(rs, s, yfov, clearance, eyes, MAX_EYES);
    /* Each inside eye looks 8 ways, 15 degrees down; an outside one at the
     * centre. Judged on a small probe. */
    int rc = 0;
    for (int e = 0; e < ne && rc == 0; e++)
        for (int k = 0; k < (inside ? YAWS : 1); k++) {
            view v = eyes[e];
            if (inside) {
                double yaw = 2 * M_PI * k / YAWS, pitch = -15 * M_PI / 180;
                v.dir[0] = cos(pitch) * cos(yaw), v.dir[1] = sin(pitch), v.dir[2] = cos(pitch) * sin(yaw);
            }
            image *img = judge(rs, s, &v, yfov, PROBE_W, PROBE_H, radius, d->seed, 16, &v.valid,
                               &v.structure, err);
            if (!img && err->code) {
                rc = -1;
                break;
            }
            image_destroy(img);
            v.score = v.valid >= VIEWS_MIN_VALID ? v.structure : 0;
            cand[nc++] = v;
        }
    int np = rc == 0 ? choose(cand, nc, n, diag, pick) : 0;
    out->tried = nc;
    if (rc == 0 && np == 0) {
        ao_error_set(err, AO_ERR_INPUT, "no view sees surface on %.0f%% of its pixels with AO "
                     "structure (tried %d)", 100 * VIEWS_MIN_VALID, nc);
        rc = -1;
    }
    for (int k = 0; rc == 0 && k < np; k++) {
        view *v = &cand[pick[k]];
        found_view *f = &out->views[out->count++];
        /* The valid fraction at the size asked for, as a sweep measures it. */
        image *img = judge(rs, s, v, yfov, w, h, radius, d->seed, 32, &f->valid, &f->structure, err);
        if (!img) {
            rc = -1;
            break;
        }
        image_destroy(img);
        if (d->sheet && !(f->sheet = judge(rs, s, v, yfov, 160, 90, radius, d->seed, 32,
                                           &(double){0}, &(double){0}, err))) {
            rc = -1;
            break;
        }
        for (int a = 0; a < 3; a++)
            f->from[a] = v->eye[a] + s->origin[a], f->at[a] = f->from[a] + v->dir[a] * v->clearance;
        f->inside = v->inside, f->floor_gap = v->floor_gap, f->clearance = v->clearance;
    }
    free(pick), free(cand), free(eyes);
    rtao_scene_destroy(rs);
    if (rc != 0)
        view_finder_result_free(out);
    return rc;
}

void view_finder_result_free(view_finder_result *r)
{
    for (int k = 0; k < r->count; k++)
        image_destroy(r->views[k].sheet), r->views[k].sheet = NULL;
    r->count = 0;
}
