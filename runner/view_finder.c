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
/* Points drawn in the bounds for inside eyes: enough that rooms filling 1%
 * of a level's bounds (a house on open terrain) give a dozen eyes. */
#define INSIDE_TRIES 20000
enum { PROBE_W = 64, MAX_EYES = 48, YAWS = 8 };

typedef struct view {
    double eye[3], dir[3];   /* scene-relative */
    double valid, structure; /* fractions of the probe's pixels */
    double score;
    double floor_gap, clearance;
    double yfov;             /* 0: the finder's */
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
    scene_camera_desc cd = {.has_look = 1, .yfov_deg = v->yfov > 0 ? v->yfov : yfov_deg, .width = w, .height = h};
    for (int a = 0; a < 3; a++)
        cd.look_from[a] = v->eye[a] + s->origin[a], cd.look_at[a] = cd.look_from[a] + v->dir[a];
    int used_auto = 0;
    return scene_make_camera(s, &cd, cam, &used_auto, err);
}

/* The reference AO of a view at w x h: its valid (surface) fraction and the
 * fraction of pixels whose AO is neither open nor black (0.02 < 1 - AO <
 * 0.9: creases, contact shadows, corners). The image when keep. */
static image *judge(rtao_scene *rs, const scene *s, const view *v, double yfov, int w, int h, double radius,
                    uint32_t seed, int spp, double *valid, double *structure, camera *cam_out, ao_error *err)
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
    if (cam_out)
        *cam_out = cam;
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
    for (; tries < INSIDE_TRIES && n < cap; tries++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = lo[a] + (hi[a] - lo[a]) * (rng_pcg32_next(&r) + 0.5) / 4294967296.0;
        int hits, backs;
        double nearest;
        rtao_probe(rs, p, &hits, &backs, &nearest, &extent);
        if (hits < 12 || backs * 2 > hits)
            continue; /* outside, or inside a solid */
        const double down[3] = {0, -1, 0}, upv[3] = {0, 1, 0};
        double f = rtao_cast(rs, p, down, NULL), c = rtao_cast(rs, p, upv, NULL);
        if (!isfinite(f) || !isfinite(c))
            continue;
        /* A storey: floor and ceiling 2 to 20 apart (a room of a person's
         * size: glTF is in metres). It is a place to stand however large
         * the level (a house on a wide terrain), so its clearance is the
         * room's: a quarter of its height at most, not 2% of the level's
         * diagonal, which may be more than the room has. */
        double gap = f + c;
        int storey = gap >= 2.0 && gap <= 20.0;
        double need = storey ? fmin(clearance, 0.25 * gap) : clearance;
        if (nearest < need)
            continue; /* too close to a wall */
        /* A person's eyes: 1.6 above the floor of a storey, else halfway up
         * (a model in other units). */
        double lift = storey ? fmin(1.6, gap - need) : 0.5 * gap;
        view v = {.eye = {p[0], p[1] - f + lift, p[2]}, .inside = 1, .floor_gap = lift};
        rtao_probe(rs, v.eye, &hits, &backs, &nearest, &extent);
        /* Any other space must be an enclosure a good part of the scene
         * across, not a pocket of a machine (a cylinder's bore, seen from
         * outside instead). */
        if (hits < 12 || backs * 2 > hits || nearest < 0.5 * need ||
            (!storey && extent < INSIDE_MIN_EXTENT * diag))
            continue;
        v.clearance = nearest;
        out[n++] = v;
    }
    return n;
}

/* Up to FRAME_POINTS of the scene's vertices (scene-relative), evenly
 * strided: what framing an object from a side measures. */
enum { FRAME_POINTS = 20000, ELEVATIONS = 3, ZOOM_MAX = 50 };

static void cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1], o[1] = a[2] * b[0] - a[0] * b[2], o[2] = a[0] * b[1] - a[1] * b[0];
}

/* The eye on direction d (unit, from the object towards the eye) that
 * frames the points: every point inside the frame and at least `near` in
 * front of the eye, the target moved across the view until the points'
 * extent is centred. Returns the eye's distance from the target, which it
 * sets. */
static double frame(const float *pts, int np, const double d[3], double tx, double ty, double near,
                    double target[3])
{
    double f[3] = {-d[0], -d[1], -d[2]}, up[3] = {0, 1, 0}, r[3], u[3];
    cross3(f, up, r);
    double rl = sqrt(dot3(r, r));
    for (int a = 0; a < 3; a++)
        r[a] /= rl;
    cross3(r, f, u);
    double D = 0;
    for (int pass = 0; pass < 4; pass++) {
        D = 0;
        for (int i = 0; i < np; i++) {
            double q[3] = {pts[3 * i] - target[0], pts[3 * i + 1] - target[1], pts[3 * i + 2] - target[2]};
            double x = fabs(dot3(q, r)), y = fabs(dot3(q, u)), sd = dot3(q, d);
            D = fmax(D, sd + fmax(near, fmax(x / tx, y / ty)));
        }
        if (pass == 3)
            break;
        /* Centre the points' extent: the mean of its two edges' angles. */
        double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
        for (int i = 0; i < np; i++) {
            double q[3] = {pts[3 * i] - target[0], pts[3 * i + 1] - target[1], pts[3 * i + 2] - target[2]};
            double z = D - dot3(q, d), x = dot3(q, r) / z, y = dot3(q, u) / z;
            xlo = fmin(xlo, x), xhi = fmax(xhi, x), ylo = fmin(ylo, y), yhi = fmax(yhi, y);
        }
        double mx = 0.5 * (xlo + xhi) * D, my = 0.5 * (ylo + yhi) * D;
        for (int a = 0; a < 3; a++)
            target[a] += mx * r[a] + my * u[a];
    }
    return D;
}

/* Moves target (scene-relative) to the surface under the middle of the
 * surface pixels of img, a view from eye (scene-relative) through cam;
 * returns 0, target unchanged, when that ray meets nothing. */
static int aim_at_surface(const rtao_scene *rs, const image *img, const camera *cam, const double eye[3],
                          double target[3])
{
    const float *mask = image_channel(img, "mask");
    double sx = 0, sy = 0, n = 0;
    for (int y = 0; mask && y < img->height; y++)
        for (int x = 0; x < img->width; x++)
            if (mask[(size_t)y * img->width + x] > 0.5f)
                sx += x + 0.5, sy += y + 0.5, n++;
    if (n == 0)
        return 0;
    double org[3], dir[3];
    camera_ray(cam, sx / n, sy / n, org, dir);
    double t = rtao_cast(rs, eye, dir, NULL);
    if (!isfinite(t))
        return 0;
    for (int a = 0; a < 3; a++)
        target[a] = eye[a] + t * dir[a];
    return 1;
}

/* The eye's least distance from target along d: every point at least
 * clearance in front of it. */
static double nearest_eye(const float *pts, int np, const double d[3], const double target[3], double clearance)
{
    double dmin = -INFINITY;
    for (int i = 0; i < np; i++) {
        double q[3] = {pts[3 * i] - target[0], pts[3 * i + 1] - target[1], pts[3 * i + 2] - target[2]};
        dmin = fmax(dmin, dot3(q, d) + clearance);
    }
    return dmin;
}

/* Candidate views around an object (no inside): from 8 azimuths at 3
 * elevations, each framed on the object's own vertices (so that an object
 * of any size and shape fills the frame), then brought closer, cropping,
 * until surface covers VIEWS_MIN_VALID of the probe with a margin (a thin
 * or hollow object's silhouette covers less than its extent). Judged as
 * the inside views are; each is clear of every surface by construction
 * (every vertex at least the clearance in front of it). */
static int around_views(rtao_scene *rs, const scene *s, double yfov_deg, int pw, int ph, double radius,
                        uint32_t seed, double clearance, view *out, int cap, ao_error *err)
{
    int stride = (int)(s->vertex_count / FRAME_POINTS) + 1, np = 0;
    float *pts = malloc(((size_t)s->vertex_count / stride + 1) * 3 * sizeof *pts);
    if (!pts) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    for (uint32_t i = 0; i < s->vertex_count; i += (uint32_t)stride, np++)
        memcpy(&pts[3 * np], &s->positions[3 * (size_t)i], 3 * sizeof *pts);
    double c[3];
    for (int a = 0; a < 3; a++)
        c[a] = 0.5 * (s->bounds_min[a] + s->bounds_max[a]) - s->origin[a];
    double ty = tan(0.5 * yfov_deg * M_PI / 180.0), tx = ty * pw / ph;
    static const double elev[ELEVATIONS] = {10, 35, 60};
    int n = 0;
    for (int e = 0; e < ELEVATIONS; e++)
        for (int k = 0; k < 8 && n < cap; k++) {
            double el = elev[e] * M_PI / 180, az = (k + 0.5 * (e & 1)) * M_PI / 4;
            double d[3] = {cos(el) * cos(az), sin(el), cos(el) * sin(az)};
            double target[3] = {c[0], c[1], c[2]};
            double D1 = frame(pts, np, d, tx, ty, clearance, target);
            /* The nearest the eye may come: every vertex the clearance in
             * front of it. */
            double dmin = nearest_eye(pts, np, d, target, clearance);
            view best = {0};
            /* Closer each time, the frame a fifth narrower on the object,
             * to a fiftieth of it: towards the middle of the surface seen
             * first (a silhouette's middle, not its extent's, which may be
             * a hole); where the eye may come no closer, by a narrower
             * field of view (a thin object across a wide frame). */
            for (double zoom = 1; zoom <= ZOOM_MAX; zoom *= 1.25) {
                view v = {.clearance = fmax(D1 / zoom, dmin)};
                if (D1 / zoom < dmin)
                    v.yfov = 2 * atan(ty * D1 / (zoom * dmin)) * 180 / M_PI;
                for (int a = 0; a < 3; a++)
                    v.eye[a] = target[a] + v.clearance * d[a], v.dir[a] = -d[a];
                camera cam;
                image *img = judge(rs, s, &v, yfov_deg, pw, ph, radius, seed, 16, &v.valid, &v.structure, &cam,
                                   err);
                if (!img && err->code) {
                    free(pts);
                    return -1;
                }
                if (v.valid > best.valid)
                    best = v;
                if (zoom == 1 && img && v.valid < VIEWS_MIN_VALID + 0.1 &&
                    aim_at_surface(rs, img, &cam, v.eye, target)) {
                    double e[3] = {v.eye[0] - target[0], v.eye[1] - target[1], v.eye[2] - target[2]};
                    D1 = dot3(e, d), dmin = nearest_eye(pts, np, d, target, clearance);
                }
                image_destroy(img);
                if (v.valid >= VIEWS_MIN_VALID + 0.1)
                    break;
            }
            out[n++] = best;
        }
    free(pts);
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
    /* The probe has the aspect of the size asked for. */
    int pw = PROBE_W, ph = (int)lround(PROBE_W * (double)h / w);
    ph = ph < 8 ? 8 : ph > 4 * PROBE_W ? 4 * PROBE_W : ph;
    int ne = inside_eyes(rs, s, d->seed, clearance, diag, eyes, MAX_EYES), nc = 0;
    out->inside_eyes = ne;
    int rc = 0;
    /* Each inside eye looks 8 ways, 15 degrees down; judged on a small
     * probe. */
    for (int e = 0; e < ne && rc == 0; e++)
        for (int k = 0; k < YAWS; k++) {
            view v = eyes[e];
            double yaw = 2 * M_PI * k / YAWS, pitch = -15 * M_PI / 180;
            v.dir[0] = cos(pitch) * cos(yaw), v.dir[1] = sin(pitch), v.dir[2] = cos(pitch) * sin(yaw);
            image *img = judge(rs, s, &v, yfov, pw, ph, radius, d->seed, 16, &v.valid, &v.structure, NULL, err);
            if (!img && err->code) {
                rc = -1;
                break;
            }
            image_destroy(img);
            cand[nc++] = v;
        }
    if (rc == 0 && ne == 0 && (nc = around_views(rs, s, yfov, pw, ph, radius, d->seed, clearance, cand,
                                                 MAX_EYES * YAWS, err)) < 0)
        rc = -1, nc = 0;
    for (int i = 0; i < nc; i++) {
        cand[i].score = cand[i].valid >= VIEWS_MIN_VALID ? cand[i].structure : 0;
        out->passing += cand[i].score > 0;
    }
    int np = rc == 0 ? choose(cand, nc, n, diag, pick) : 0;
    out->tried = nc;
    if (rc == 0 && np == 0) {
        ao_error_set(err, AO_ERR_INPUT, "no view sees surface on %.0f%% of its pixels with AO "
                     "structure (tried %d, %s): try a wider --yfov, or another --radius (AO structure is "
                     "occlusion between 0.02 and 0.9 at it)", 100 * VIEWS_MIN_VALID, nc,
                     ne ? "from inside" : "around the scene: no inside found");
        rc = -1;
    }
    for (int k = 0; rc == 0 && k < np; k++) {
        view *v = &cand[pick[k]];
        found_view *f = &out->views[out->count++];
        /* The valid fraction at the size asked for, as a sweep measures it. */
        image *img = judge(rs, s, v, yfov, w, h, radius, d->seed, 32, &f->valid, &f->structure, NULL, err);
        if (!img) {
            rc = -1;
            break;
        }
        image_destroy(img);
        if (d->sheet && !(f->sheet = judge(rs, s, v, yfov, 160, 90, radius, d->seed, 32,
                                           &(double){0}, &(double){0}, NULL, err))) {
            rc = -1;
            break;
        }
        for (int a = 0; a < 3; a++)
            f->from[a] = v->eye[a] + s->origin[a], f->at[a] = f->from[a] + v->dir[a] * v->clearance;
        f->inside = v->inside, f->floor_gap = v->floor_gap, f->clearance = v->clearance;
        f->yfov_deg = v->yfov > 0 ? v->yfov : yfov;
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

int view_walk(const scene *s, const view_finder_result *vr, int *order, ao_error *err)
{
    if (vr->count == 0)
        return 0;
    rtao_scene *rs = rtao_scene_create(s, 0, err);
    if (!rs)
        return -1;
    unsigned char used[64] = {0};
    int n = 0, at = 0;
    order[n++] = 0, used[0] = 1;
    for (;;) {
        /* The nearest view not yet walked to whose eye this one sees: the
         * straight line between the eyes meets no surface. */
        int best = -1;
        double best_d = INFINITY;
        for (int k = 0; k < vr->count; k++) {
            if (used[k])
                continue;
            double o[3], d[3], len = 0;
            for (int a = 0; a < 3; a++) {
                o[a] = vr->views[at].from[a] - s->origin[a];
                d[a] = vr->views[k].from[a] - vr->views[at].from[a];
                len += d[a] * d[a];
            }
            len = sqrt(len);
            if (!(len > 0) || len >= best_d)
                continue;
            for (int a = 0; a < 3; a++)
                d[a] /= len;
            if (rtao_cast(rs, o, d, NULL) > len)
                best = k, best_d = len;
        }
        if (best < 0)
            break;
        order[n++] = best, used[best] = 1, at = best;
    }
    rtao_scene_destroy(rs);
    return n;
}
