/* rtao_screen: the screen-space truth's geometry. A depth buffer of the
 * view (its pixel centres, widened by the guard band, one or two layers)
 * made into triangles (flat runs of one plane merged into quads), so that
 * the same AO rays from the same primary hits meet only what that depth
 * buffer holds: H and T differ in the geometry alone (reference/README.md,
 * "The screen-space truth").
 *
 * Per layer k of L held layers, at the samples' hit points (view depth z):
 * - a height field (thickness inf, the deepest held layer): every quad of
 *   neighbouring samples, across depth jumps too (the jump's triangles are
 *   the boundary of what the nearer surface hides), and samples without a
 *   surface at a depth no AO ray reaches: what lies behind the held surface
 *   and inside the frame (or guard band) is solid;
 * - a shell (a finite thickness t): the quads of one surface (neighbours
 *   joined where the surface between them is continuous), the same
 *   triangles t further along each sample's camera ray, and walls where a
 *   shell ends; with two layers, an object whose back is the second layer
 *   is a shell exactly its depth, and that back has none (shell_depth);
 * - a sheet (thickness inf, a layer in front of the deepest): one
 *   surface's quads alone. A second layer behind it shows that the space
 *   between is free (a ray meeting a surface's front behind another went
 *   through nothing solid), so only the surface itself is opaque. */
#define _GNU_SOURCE
#include "rtao_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct grid {
    const rtao_scene *rs;
    const camera *cam;
    int w, h;          /* samples across and down */
    int gx, gy;        /* guard pixels on each side */
    int layers;
    double *p;         /* [(j * w + i) * layers + k][3] hit points */
    double *z;         /* view depth of each; 0 = no surface */
    unsigned char *back; /* 1: the camera ray meets that surface's back (by its winding) */
    uint64_t rays;
} grid;

typedef struct mesh {
    float *pos;
    uint32_t *idx;
    uint32_t tri_count, tri_cap;
} mesh;

/* The first `layers` surfaces along the camera ray through screen point
 * (px, py) of the frame (outside [0, w) x [0, h) in the guard band): their
 * points, view depths and (back, may be NULL) whether the ray meets each
 * from behind; returns how many there are. The next layer is looked for a
 * little beyond the last (2^-14 of its distance), so that a triangle's
 * neighbour at the same edge is not a layer of its own. */
static int layer_hits(grid *g, double px, double py, int layers, double p[][3], double z[],
                      unsigned char *back)
{
    double org[3], dir[3];
    camera_ray(g->cam, px, py, org, dir);
    double tnear = g->cam->znear;
    int m = 0;
    for (; m < layers; m++) {
        struct RTCRayHit rh;
        rtao_first_hit(g->rs, org, dir, (float)tnear, &rh);
        g->rays++;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
            break;
        rtao_hit_point(g->rs, &rh, p[m]);
        z[m] = camera_view_depth(g->cam, p[m]);
        if (back) {
            double n[3];
            rtao_triangle_normal(g->rs->src, g->rs->tri_map[rh.hit.primID], n);
            back[m] = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0;
        }
        tnear = rh.ray.tfar * (1.0 + 0x1p-14);
    }
    return m;
}

static size_t sample(const grid *g, int i, int j, int k)
{
    return ((size_t)j * g->w + i) * g->layers + k;
}

/* Is the surface of layer k continuous between samples a and b? The
 * camera rays at a quarter, half and three quarters of the way between
 * them trace a path over that layer: over one surface (a plane, a curve, a
 * crease) each of its four steps is a share of the whole; across a depth
 * jump one step is nearly all of it. Joined when no step is more than 0.6
 * of the path. */
static int joined(grid *g, int ia, int ja, int ib, int jb, int k)
{
    size_t sa = sample(g, ia, ja, k), sb = sample(g, ib, jb, k);
    if (!(g->z[sa] > 0) || !(g->z[sb] > 0))
        return 0;
    double path[5][3], len = 0, most = 0;
    memcpy(path[0], &g->p[sa * 3], sizeof path[0]);
    memcpy(path[4], &g->p[sb * 3], sizeof path[4]);
    for (int q = 1; q < 4; q++) {
        double p[2][3], z[2], f = q / 4.0;
        double px = ia + f * (ib - ia) - g->gx + 0.5, py = ja + f * (jb - ja) - g->gy + 0.5;
        if (layer_hits(g, px, py, k + 1, p, z, NULL) <= k)
            return 0;
        memcpy(path[q], p[k], sizeof path[q]);
    }
    for (int q = 0; q < 4; q++) {
        double d = 0;
        for (int c = 0; c < 3; c++)
            d += (path[q + 1][c] - path[q][c]) * (path[q + 1][c] - path[q][c]);
        d = sqrt(d);
        len += d, most = fmax(most, d);
    }
    return most <= 0.6 * len + 1e-12 * (fabs(path[0][0]) + fabs(path[0][1]) + fabs(path[0][2]));
}

static int push_tri(mesh *m, uint32_t a, uint32_t b, uint32_t c)
{
    if (a == b || b == c || a == c)
        return 0;
    if (m->tri_count == m->tri_cap) {
        uint32_t nc = m->tri_cap ? m->tri_cap * 2 : 4096;
        uint32_t *ni = realloc(m->idx, (size_t)nc * 3 * sizeof *ni);
        if (!ni)
            return -1;
        m->idx = ni, m->tri_cap = nc;
    }
    uint32_t *t = &m->idx[(size_t)m->tri_count++ * 3];
    t[0] = a, t[1] = b, t[2] = c;
    return 0;
}

static int push_quad(mesh *m, uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    return push_tri(m, a, b, c) | push_tri(m, a, c, d);
}

/* Vertex numbers: a sample's layer-k point, the same pushed back by the
 * shell's thickness, and the sample's far point. */
typedef struct vert_ids {
    const grid *g;
    uint32_t back_base, far_base;
} vert_ids;
static uint32_t v_front(const vert_ids *v, int i, int j, int k) { return (uint32_t)sample(v->g, i, j, k); }
static uint32_t v_back(const vert_ids *v, int i, int j, int k) { return v->back_base + (uint32_t)sample(v->g, i, j, k); }
static uint32_t v_far(const vert_ids *v, int i, int j) { return v->far_base + (uint32_t)((size_t)j * v->g->w + i); }

/* The triangles of quad (i, j): A = (i,j) (i+1,j) (i+1,j+1) with edges
 * h(i,j), v(i+1,j), d(i,j); B = (i,j) (i+1,j+1) (i,j+1) with edges d(i,j),
 * v(i,j), h(i,j+1). */
typedef struct edges {
    unsigned char *h, *v, *d; /* 1 where the edge is joined (the same surface both ends) */
} edges;

/* One sheet of triangles over the grid: which vertex a sample gives
 * (its layer-k point, that point pushed back, or for a height field its
 * point or its far point) and which triangles of each cell are kept. */
enum { SHEET_FRONT, SHEET_BACK, SHEET_FIELD };
typedef struct sheet {
    const grid *g;
    const vert_ids *vi;
    const float *pos;            /* the vertices, to find flat blocks */
    const unsigned char *kept;   /* [cell * 2 + t], t = 0 for A, 1 for B */
    int k, kind;
} sheet;

static uint32_t vid(const sheet *s, int i, int j)
{
    if (s->kind == SHEET_BACK)
        return v_back(s->vi, i, j, s->k);
    if (s->kind == SHEET_FIELD && !(s->g->z[sample(s->g, i, j, s->k)] > 0))
        return v_far(s->vi, i, j);
    return v_front(s->vi, i, j, s->k);
}

/* The plane of cell (i, j)'s first three corners: unit normal n and
 * offset d (n . x = d), and the tolerance its other points are held to:
 * 2^-19 of the corners' magnitude. 0 when the cell is degenerate. */
typedef struct plane {
    double n[3], d, tol;
} plane;

static void corner(const sheet *s, int i, int j, double p[3])
{
    const float *v = &s->pos[(size_t)vid(s, i, j) * 3];
    p[0] = v[0], p[1] = v[1], p[2] = v[2];
}

static int cell_plane(const sheet *s, int i, int j, plane *pl)
{
    double a[3], b[3], c[3], mag = 0;
    corner(s, i, j, a), corner(s, i + 1, j, b), corner(s, i + 1, j + 1, c);
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = b[k] - a[k], e2[k] = c[k] - a[k];
        mag = fmax(mag, fmax(fabs(a[k]), fmax(fabs(b[k]), fabs(c[k]))));
    }
    pl->n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    pl->n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    pl->n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(pl->n[0] * pl->n[0] + pl->n[1] * pl->n[1] + pl->n[2] * pl->n[2]);
    if (!(len > 0))
        return 0;
    for (int k = 0; k < 3; k++)
        pl->n[k] /= len;
    pl->d = pl->n[0] * a[0] + pl->n[1] * a[1] + pl->n[2] * a[2];
    pl->tol = 0x1p-19 * mag;
    return 1;
}

static int on_plane(const sheet *s, const plane *pl, int i, int j)
{
    double p[3];
    corner(s, i, j, p);
    return fabs(pl->n[0] * p[0] + pl->n[1] * p[1] + pl->n[2] * p[2] - pl->d) <= pl->tol;
}

/* Cell (i, j) whole (both triangles kept), not yet emitted, and on pl. */
static int cell_fits(const sheet *s, const unsigned char *done, const plane *pl, int i, int j)
{
    const int w = s->g->w - 1;
    size_t c = (size_t)j * w + i;
    return !done[c] && s->kept[c * 2] && s->kept[c * 2 + 1] && on_plane(s, pl, i, j) &&
           on_plane(s, pl, i + 1, j) && on_plane(s, pl, i, j + 1) && on_plane(s, pl, i + 1, j + 1);
}

/* Emits the sheet: each flat run of whole cells on one plane as one quad
 * (greedily, as wide as it goes, then as deep as the whole width goes), the
 * other cells as their kept triangles. A plane seen by many pixels becomes
 * a few quads, so that a wall costs its rays and its proof of no occlusion
 * about what the scene's own wall costs. */
static int emit_sheet(const sheet *s, mesh *m)
{
    const int w = s->g->w - 1, h = s->g->h - 1;
    unsigned char *done = calloc((size_t)w * h + 1, 1);
    if (!done)
        return -1;
    int rc = 0;
    for (int j = 0; j < h && rc == 0; j++)
        for (int i = 0; i < w && rc == 0; i++) {
            size_t c = (size_t)j * w + i;
            if (done[c])
                continue;
            plane pl;
            if (!cell_plane(s, i, j, &pl) || !cell_fits(s, done, &pl, i, j)) {
                done[c] = 1;
                if (s->kept[c * 2])
                    rc |= push_tri(m, vid(s, i, j), vid(s, i + 1, j), vid(s, i + 1, j + 1));
                if (s->kept[c * 2 + 1])
                    rc |= push_tri(m, vid(s, i, j), vid(s, i + 1, j + 1), vid(s, i, j + 1));
                continue;
            }
            int rw = 1, rh = 1;
            while (i + rw < w && cell_fits(s, done, &pl, i + rw, j))
                rw++;
            for (int ok = 1; ok && j + rh < h; rh += ok)
                for (int x = i; x < i + rw && ok; x++)
                    ok = cell_fits(s, done, &pl, x, j + rh);
            for (int y = j; y < j + rh; y++)
                memset(&done[(size_t)y * w + i], 1, (size_t)rw);
            rc |= push_quad(m, vid(s, i, j), vid(s, i + rw, j), vid(s, i + rw, j + rh),
                            vid(s, i, j + rh));
        }
    free(done);
    return rc;
}

/* Layer k as a sheet or (thickness finite) a shell. */
static int surface_layer(grid *g, const vert_ids *vi, const float *pos, int k, int shell, mesh *m)
{
    const int w = g->w, h = g->h, cw = w - 1;
    edges e = {calloc((size_t)w * h, 1), calloc((size_t)w * h, 1), calloc((size_t)w * h, 1)};
    unsigned char *kept = calloc((size_t)w * h * 2, 1);
    int rc = -1;
    if (!e.h || !e.v || !e.d || !kept)
        goto done;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            if (i + 1 < w)
                e.h[j * w + i] = (unsigned char)joined(g, i, j, i + 1, j, k);
            if (j + 1 < h)
                e.v[j * w + i] = (unsigned char)joined(g, i, j, i, j + 1, k);
            if (i + 1 < w && j + 1 < h)
                e.d[j * w + i] = (unsigned char)joined(g, i, j, i + 1, j + 1, k);
        }
    for (int j = 0; j + 1 < h; j++)
        for (int i = 0; i + 1 < w; i++) {
            kept[(j * cw + i) * 2] = e.h[j * w + i] && e.v[j * w + i + 1] && e.d[j * w + i];
            kept[(j * cw + i) * 2 + 1] = e.d[j * w + i] && e.v[j * w + i] && e.h[(j + 1) * w + i];
        }
    sheet front = {.g = g, .vi = vi, .pos = pos, .kept = kept, .k = k, .kind = SHEET_FRONT};
    rc = emit_sheet(&front, m);
    if (!shell || rc != 0)
        goto done;
    sheet back = front;
    back.kind = SHEET_BACK;
    rc = emit_sheet(&back, m);
    /* Walls where a shell ends: edges that one kept triangle alone has. */
#define KEPT(i, j, t) ((i) >= 0 && (j) >= 0 && (i) + 1 < w && (j) + 1 < h && kept[((j) * cw + (i)) * 2 + (t)])
#define WALL(ia, ja, ib, jb)                                                                   \
    rc |= push_quad(m, v_front(vi, ia, ja, k), v_front(vi, ib, jb, k), v_back(vi, ib, jb, k),  \
                    v_back(vi, ia, ja, k))
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            if (i + 1 < w && KEPT(i, j, 0) + KEPT(i, j - 1, 1) == 1)
                WALL(i, j, i + 1, j);
            if (j + 1 < h && KEPT(i, j, 1) + KEPT(i - 1, j, 0) == 1)
                WALL(i, j, i, j + 1);
            if (KEPT(i, j, 0) + KEPT(i, j, 1) == 1)
                WALL(i, j, i + 1, j + 1);
        }
#undef WALL
#undef KEPT
done:
    free(e.h), free(e.v), free(e.d), free(kept);
    return rc;
}

/* Layer k as a height field: every cell, a missing surface at the far
 * depth. The frame's edges need no walls: a ray from a pixel of the frame
 * crosses a side of the frustum once, outwards, and cannot be behind the
 * held surface there without having met it first. */
static int field_layer(const grid *g, const vert_ids *vi, const float *pos, int k, mesh *m)
{
    size_t cells = (size_t)(g->w - 1) * (g->h - 1);
    unsigned char *kept = malloc(cells * 2 + 1);
    if (!kept)
        return -1;
    memset(kept, 1, cells * 2 + 1);
    sheet s = {.g = g, .vi = vi, .pos = pos, .kept = kept, .k = k, .kind = SHEET_FIELD};
    int rc = emit_sheet(&s, m);
    free(kept);
    return rc;
}

/* How deep a height field's far points must be, per sample: no AO ray
 * goes deeper than its origin plus its length. An origin more than
 * FAR_WINDOW samples away in the screen reaches this sample's column only
 * if it is near the eye (its radius's ball spans that many samples: within
 * `near` of it); every other origin is a surface sample in the window. So
 * the far depth is the deepest surface in the window, or `near`, plus twice
 * the radius, and never beyond zfar. Long triangles down to one far depth
 * for all made every ray near a silhouette slow (their boxes overlap). */
#define FAR_WINDOW 8
static double *far_depths(const grid *g, double rmax, double zfar)
{
    const int w = g->w, h = g->h;
    double *a = malloc((size_t)w * h * sizeof *a), *b = malloc((size_t)w * h * sizeof *b);
    if (!a || !b) {
        free(a), free(b);
        return NULL;
    }
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            double z = 0;
            for (int k = 0; k < g->layers; k++)
                z = fmax(z, g->z[sample(g, i, j, k)]);
            a[(size_t)j * w + i] = z;
        }
    /* The window's maximum, row then column. */
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            double m = 0;
            for (int d = -FAR_WINDOW; d <= FAR_WINDOW; d++)
                if (i + d >= 0 && i + d < w)
                    m = fmax(m, a[(size_t)j * w + i + d]);
            b[(size_t)j * w + i] = m;
        }
    /* The smallest angle a sample spans (at the grid's corner) and the
     * distance within which a ball of the radius spans the window (with a
     * factor of 2 to spare). */
    const camera *cam = g->cam;
    double t = tan(cam->yfov * 0.5), aspect = (double)cam->width / cam->height;
    double ux = t * aspect * (double)w / cam->width, uy = t * (double)h / cam->height;
    double pix = (2 * t / cam->height) / (1 + ux * ux + uy * uy);
    double near = rmax / sin(fmin(0.5 * FAR_WINDOW * pix, M_PI / 2));
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            double m = 0;
            for (int d = -FAR_WINDOW; d <= FAR_WINDOW; d++)
                if (j + d >= 0 && j + d < h)
                    m = fmax(m, b[(size_t)(j + d) * w + i]);
            a[(size_t)j * w + i] = fmin(zfar, fmax(m, near) * (1 + 1e-3) + 2 * rmax + 1e-6);
        }
    free(b);
    return a;
}

/* The view depth of sample s's shell at layer k (thickness t). With a
 * second layer held, a surface whose next layer the camera ray meets from
 * behind is an object whose back that is: its shell is exactly as deep as
 * the object; a layer met from behind closes the object in front of it and
 * has no shell of its own (behind a back lies the outside). One layer, or
 * a front behind a front, keeps t. */
static double shell_depth(const grid *g, size_t s, int k, double t)
{
    if (k + 1 < g->layers && g->z[s + 1] > 0 && g->back[s + 1])
        return g->z[s + 1] - g->z[s];
    if (k > 0 && g->back[s])
        return 0;
    return t;
}

void rtao_heightfield_release(rtao_heightfield *hf)
{
    if (hf->bvh)
        rtcReleaseScene(hf->bvh);
    free(hf->pos);
    free(hf->idx);
    memset(hf, 0, sizeof *hf);
}

int rtao_heightfield_build(const rtao_scene *rs, const camera *cam, const rtao_ss_variant *v,
                           double rmax, rtao_heightfield *hf, ao_error *err)
{
    memset(hf, 0, sizeof *hf);
    grid g = {.rs = rs, .cam = cam, .layers = v->layers};
    g.gx = (int)ceil(v->guard_band / 100.0 * cam->width);
    g.gy = (int)ceil(v->guard_band / 100.0 * cam->height);
    g.w = cam->width + 2 * g.gx, g.h = cam->height + 2 * g.gy;
    size_t ns = (size_t)g.w * g.h * g.layers, cells = (size_t)g.w * g.h;
    g.p = calloc(ns, sizeof(double[3]));
    g.z = calloc(ns, sizeof(double));
    g.back = calloc(ns, 1);
    mesh m = {0};
    double *reach = NULL;
    /* Vertices: front points, back points, far points. */
    vert_ids vi = {.g = &g, .back_base = (uint32_t)ns, .far_base = (uint32_t)(2 * ns)};
    size_t nv = 2 * ns + cells;
    hf->pos = calloc(nv * 3 + 1, sizeof(float));
    if (!g.p || !g.z || !g.back || !hf->pos || nv >= UINT32_MAX)
        goto oom;
    double zmax = 0;
    for (int j = 0; j < g.h; j++)
        for (int i = 0; i < g.w; i++) {
            size_t s0 = sample(&g, i, j, 0);
            layer_hits(&g, i - g.gx + 0.5, j - g.gy + 0.5, g.layers, (double(*)[3])&g.p[s0 * 3],
                       &g.z[s0], &g.back[s0]);
            for (int k = 0; k < g.layers; k++)
                zmax = fmax(zmax, g.z[s0 + k]);
        }
    /* Deeper than any AO ray reaches: from the deepest surface, twice the
     * largest radius on. */
    const double zfar = zmax * (1 + 1e-3) + 2 * rmax + 1e-6;
    reach = far_depths(&g, rmax, zfar);
    if (!reach)
        goto oom;
    const int shell = isfinite(v->thickness);
    for (int j = 0; j < g.h; j++)
        for (int i = 0; i < g.w; i++) {
            double org[3], dir[3];
            camera_ray(cam, i - g.gx + 0.5, j - g.gy + 0.5, org, dir);
            double along = 1.0 / fmax(dir[0] * cam->forward[0] + dir[1] * cam->forward[1] +
                                          dir[2] * cam->forward[2], 1e-9);
            for (int k = 0; k < g.layers; k++) {
                size_t s = sample(&g, i, j, k);
                double t = shell_depth(&g, s, k, v->thickness);
                for (int c = 0; c < 3; c++) {
                    hf->pos[s * 3 + c] = (float)g.p[s * 3 + c];
                    if (shell)
                        hf->pos[(vi.back_base + s) * 3 + c] =
                            (float)(g.p[s * 3 + c] + t * along * dir[c]);
                }
            }
            size_t f = vi.far_base + (size_t)j * g.w + i;
            for (int c = 0; c < 3; c++)
                hf->pos[f * 3 + c] = (float)(org[c] + reach[(size_t)j * g.w + i] * along * dir[c]);
        }
    int rc = 0;
    for (int k = 0; k < g.layers; k++) {
        if (shell)
            rc |= surface_layer(&g, &vi, hf->pos, k, 1, &m);
        else if (k + 1 < g.layers)
            rc |= surface_layer(&g, &vi, hf->pos, k, 0, &m);
        else
            rc |= field_layer(&g, &vi, hf->pos, k, &m);
    }
    if (rc != 0)
        goto oom;
    hf->idx = m.idx, hf->tri_count = m.tri_count, hf->vert_count = (uint32_t)nv;
    m.idx = NULL;
    hf->rays = g.rays;
    free(g.p), free(g.z), free(g.back), free(reach);
    hf->bvh = rtcNewScene(rs->device);
    rtcSetSceneBuildQuality(hf->bvh, RTC_BUILD_QUALITY_HIGH);
    if (hf->tri_count > 0) {
        RTCGeometry geom = rtcNewGeometry(rs->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, hf->pos, 0,
                                   3 * sizeof(float), hf->vert_count);
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, hf->idx, 0,
                                   3 * sizeof(uint32_t), hf->tri_count);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(hf->bvh, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(hf->bvh);
    if (rtcGetDeviceError(rs->device) != RTC_ERROR_NONE) {
        ao_error_set(err, AO_ERR_INTERNAL, "screen space: Embree could not build the height field");
        rtao_heightfield_release(hf);
        return -1;
    }
    return 0;
oom:
    free(g.p), free(g.z), free(g.back), free(m.idx), free(reach);
    rtao_heightfield_release(hf);
    ao_error_set(err, AO_ERR_INTERNAL, "screen space: out of memory for the depth buffer");
    return -1;
}
