#define _GNU_SOURCE
#include "rtao_internal.h"
#include "meta_keys.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "progress.h"
#include "rng.h"
#include "rtao_sampling.h"
#include "build_id.h"
#include "version.h"

#define TILE 16
#define PACKET 16

static void on_embree_error(void *user, enum RTCError code, const char *msg)
{
    rtao_scene *rs = user;
    snprintf(rs->embree_error, sizeof rs->embree_error, "Embree error %d: %s", (int)code,
             msg ? msg : "");
}

void rtao_offset(const float p[3], const float n[3], float mag, float out[3])
{
    float d = mag * 0x1p-17f;
    if (!(d > 0.0f))
        d = 0x1p-100f;
    for (int k = 0; k < 3; k++)
        out[k] = p[k] + d * n[k];
}

/* Alpha masks: a hit on a masked triangle where its mask cuts it is no hit,
 * for camera and AO rays alike (the depth pre-pass discards the same
 * fragments). The clearance query ignores masks: it may then prove fewer
 * pixels exact, never a wrong one. */
static void mask_filter(const struct RTCFilterFunctionNArguments *args)
{
    const rtao_scene *rs = args->geometryUserPtr;
    /* RTCHitN is structure-of-arrays; its accessors are C++ only
     * (rtcore_ray.h): u at [3N + i], v at [4N + i], primID at [5N + i]. */
    const unsigned N = args->N;
    const float *hf = (const float *)args->hit;
    const unsigned *hu = (const unsigned *)args->hit;
    for (unsigned i = 0; i < N; i++) {
        if (args->valid[i] != -1)
            continue;
        uint32_t tri = rs->tri_map[hu[5 * N + i]];
        if (!scene_mask_keeps(rs->src, tri, hf[3 * N + i], hf[4 * N + i]))
            args->valid[i] = 0;
    }
}

rtao_scene *rtao_scene_create(const scene *s, int threads, ao_error *err)
{
    rtao_scene *rs = calloc(1, sizeof *rs);
    if (!rs) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    rs->src = s;
    uint32_t n = scene_ssao_triangle_count(s);
    rs->indices = malloc(((size_t)n * 3 + 1) * sizeof(uint32_t));
    rs->tri_map = malloc(((size_t)n + 1) * sizeof(uint32_t));
    if (!rs->indices || !rs->tri_map) {
        rtao_scene_destroy(rs);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    scene_ssao_triangles(s, rs->tri_map, NULL);
    rs->triangle_count = n;
    for (uint32_t i = 0; i < n; i++)
        memcpy(&rs->indices[(size_t)i * 3], &s->indices[(size_t)rs->tri_map[i] * 3],
               3 * sizeof(uint32_t));
    char cfg[64];
    snprintf(cfg, sizeof cfg, "threads=%d", threads > 0 ? threads : 0);
    rs->device = rtcNewDevice(cfg);
    if (!rs->device) {
        ao_error_set(err, AO_ERR_INTERNAL, "cannot create the Embree device (error %d)",
                     (int)rtcGetDeviceError(NULL));
        rtao_scene_destroy(rs);
        return NULL;
    }
    rtcSetDeviceErrorFunction(rs->device, on_embree_error, rs);
    rs->bvh = rtcNewScene(rs->device);
    rtcSetSceneBuildQuality(rs->bvh, RTC_BUILD_QUALITY_HIGH);
    if (rs->triangle_count > 0) {
        RTCGeometry geom = rtcNewGeometry(rs->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        /* Shared buffers: the scene keeps one float of padding after its
         * positions for Embree's 16-byte loads. */
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   s->positions, 0, 3 * sizeof(float), s->vertex_count);
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, rs->indices,
                                   0, 3 * sizeof(uint32_t), rs->triangle_count);
        if (s->masked_triangles > 0) {
            rtcSetGeometryUserData(geom, rs);
            rtcSetGeometryIntersectFilterFunction(geom, mask_filter);
            rtcSetGeometryOccludedFilterFunction(geom, mask_filter);
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometry(rs->bvh, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(rs->bvh);
    if (rs->embree_error[0]) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s", rs->embree_error);
        rtao_scene_destroy(rs);
        return NULL;
    }
    return rs;
}

void rtao_scene_destroy(rtao_scene *rs)
{
    if (!rs)
        return;
    if (rs->bvh)
        rtcReleaseScene(rs->bvh);
    if (rs->device)
        rtcReleaseDevice(rs->device);
    free(rs->indices);
    free(rs->tri_map);
    free(rs);
}

/* ---- rendering -------------------------------------------------------- */

/* What the AO rays are cast against: the scene (target 0, the truth T) or
 * a variant's height field (the screen-space truth H), and the channels
 * they fill. pos, idx and map give its triangles to the proof of no
 * occlusion. */
typedef struct ao_target {
    RTCScene bvh;
    const float *pos;
    const uint32_t *idx, *map; /* map NULL: triangle i is idx[3 i ...] */
    float *ao[RTAO_MAX_RADII], *se[RTAO_MAX_RADII];
} ao_target;

typedef struct render_job {
    rtao_scene *rs;
    const camera *cam;
    rtao_desc d;
    double rmax;
    int tiles_x, tile_count;
    atomic_int next_tile;
    ao_target tg[1 + RTAO_SS_MAX_VARIANTS];
    int target_count;
    rtao_heightfield hf[RTAO_SS_MAX_VARIANTS];
    float *mask, *depth, *nx, *ny, *nz;
    uint32_t *spp; /* per pixel */
    progress *prog;
} render_job;

typedef struct worker_stats {
    uint64_t rays;
    uint64_t capped;     /* at max_spp, still above the target */
    uint64_t over;       /* below max_spp and above the target (the pilot guessed low) */
    uint64_t exact;      /* pixel-radii proven unoccluded: no ray traced */
    uint64_t floored;    /* pixel-radii whose spread was below the granularity floor */
    double stderr_max;
    uint64_t ss_rays;    /* of those rays, the screen-space truth's */
} worker_stats;

void rtao_first_hit(const rtao_scene *rs, const double org[3], const double dir[3], float tnear,
                    struct RTCRayHit *rh)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rh->ray.org_x = (float)org[0], rh->ray.org_y = (float)org[1], rh->ray.org_z = (float)org[2];
    rh->ray.dir_x = (float)dir[0], rh->ray.dir_y = (float)dir[1], rh->ray.dir_z = (float)dir[2];
    rh->ray.tnear = tnear;
    rh->ray.tfar = INFINITY;
    rh->ray.time = 0.0f;
    rh->ray.mask = 0xffffffffu;
    rh->ray.id = 0;
    rh->ray.flags = 0;
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rs->bvh, &ctx, rh);
}

void rtao_hit_point(const rtao_scene *rs, const struct RTCRayHit *rh, double p[3])
{
    const scene *s = rs->src;
    const uint32_t *ti = &s->indices[(size_t)rs->tri_map[rh->hit.primID] * 3];
    double bu = rh->hit.u, bv = rh->hit.v, bw = 1.0 - bu - bv;
    for (int k = 0; k < 3; k++)
        p[k] = bw * s->positions[(size_t)ti[0] * 3 + k] + bu * s->positions[(size_t)ti[1] * 3 + k] +
               bv * s->positions[(size_t)ti[2] * 3 + k];
}

/* Face normal of a scene triangle, in double for accuracy, normalised. */
void rtao_triangle_normal(const scene *s, uint32_t tri, double n[3])
{
    const uint32_t *t = &s->indices[(size_t)tri * 3];
    const float *a = &s->positions[(size_t)t[0] * 3], *b = &s->positions[(size_t)t[1] * 3],
                *c = &s->positions[(size_t)t[2] * 3];
    double e1[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
    double e2[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0)
        n[0] /= len, n[1] /= len, n[2] /= len;
}

/* What the primary ray found at a surface pixel: the AO rays' origin and
 * frame. */
typedef struct pixel_hit {
    float o[3];      /* origin of the AO rays, off the surface */
    float offset;    /* how far o is off the surface, along the face normal */
    float lift;      /* hits of rays leaving the surface count from this high above o */
    float ng[3];     /* face normal, towards the camera */
    float hn[3];     /* hemisphere axis: face or shading normal */
    float tb[3], bb[3];
} pixel_hit;

/* The primary ray of pixel (x, y): writes mask, depth and normal, and fills
 * *h. Returns 0 for background (ao 1, stderr 0 and the rest 0: never NaN). */
static int primary_hit(render_job *job, int x, int y, pixel_hit *h, worker_stats *ws)
{
    const rtao_scene *rs = job->rs;
    const scene *s = rs->src;
    const camera *cam = job->cam;
    size_t pix = (size_t)y * cam->width + x;
    double org[3], dir[3];
    camera_ray(cam, x + 0.5, y + 0.5, org, dir);

    struct RTCRayHit rh;
    rtao_first_hit(rs, org, dir, (float)cam->znear, &rh);
    ws->rays++;

    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        job->mask[pix] = 0.0f;
        for (int t = 0; t < job->target_count; t++)
            for (int k = 0; k < job->d.radius_count; k++)
                job->tg[t].ao[k][pix] = 1.0f, job->tg[t].se[k][pix] = 0.0f;
        job->depth[pix] = 0.0f;
        job->nx[pix] = job->ny[pix] = job->nz[pix] = 0.0f;
        return 0;
    }
    uint32_t tri = rs->tri_map[rh.hit.primID];
    double n[3];
    rtao_triangle_normal(s, tri, n);
    if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0)
        n[0] = -n[0], n[1] = -n[1], n[2] = -n[2];
    /* The hit point from barycentrics: more accurate than org + t * dir. */
    const uint32_t *ti = &s->indices[(size_t)tri * 3];
    const float *v[3] = {&s->positions[(size_t)ti[0] * 3], &s->positions[(size_t)ti[1] * 3],
                         &s->positions[(size_t)ti[2] * 3]};
    double bu = rh.hit.u, bv = rh.hit.v, bw = 1.0 - bu - bv;
    double pd[3];
    rtao_hit_point(rs, &rh, pd);
    job->mask[pix] = 1.0f;
    job->depth[pix] = (float)camera_view_depth(cam, pd);
    job->nx[pix] = (float)(n[0] * cam->right[0] + n[1] * cam->right[1] + n[2] * cam->right[2]);
    job->ny[pix] = (float)(n[0] * cam->up[0] + n[1] * cam->up[1] + n[2] * cam->up[2]);
    job->nz[pix] = (float)-(n[0] * cam->forward[0] + n[1] * cam->forward[1] + n[2] * cam->forward[2]);

    float p[3] = {(float)pd[0], (float)pd[1], (float)pd[2]};
    float ng[3] = {(float)n[0], (float)n[1], (float)n[2]};
    /* Two errors separate a ray from its own surface: p's rounding (half an
     * ULP of |p|), which the offset along the face normal covers with room
     * to spare, and Embree's, which finds the plane of a triangle from its
     * vertices relative to the ray origin: a few ULPs of their reach from p.
     * The offset cannot cover the second without biasing AO near large
     * triangles (a 500-unit quad would lift every origin by 3e-4), so rays
     * leaving the surface instead ignore hits lower than `lift` above it:
     * that is where its plane and its coplanar neighbours are met by
     * mistake. Near the scene's centre on a large triangle the offset alone
     * would let rays hit their own plane. */
    float mag = 0.0f, reach = 0.0f;
    for (int k = 0; k < 3; k++) {
        mag = fmaxf(mag, fabsf(p[k]));
        for (int c = 0; c < 3; c++)
            reach = fmaxf(reach, fabsf(v[c][k] - p[k]));
    }
    rtao_offset(p, ng, mag, h->o);
    h->offset = fmaxf(mag * 0x1p-17f, 0x1p-100f);
    h->lift = fmaxf(reach * 0x1p-21f - h->offset, 0.0f);
    memcpy(h->ng, ng, sizeof ng);
    memcpy(h->hn, ng, sizeof ng);
    if (job->d.normal == RTAO_NORMAL_SHADING && s->normals) {
        const float *na = &s->normals[(size_t)ti[0] * 3], *nb = &s->normals[(size_t)ti[1] * 3],
                    *nc = &s->normals[(size_t)ti[2] * 3];
        float sn[3], len = 0;
        for (int k = 0; k < 3; k++) {
            sn[k] = (float)(bw * na[k] + bu * nb[k] + bv * nc[k]);
            len += sn[k] * sn[k];
        }
        len = sqrtf(len);
        if (len > 0) {
            /* Shading normals face the same side as the face normal. */
            float sd = sn[0] * ng[0] + sn[1] * ng[1] + sn[2] * ng[2];
            for (int k = 0; k < 3; k++)
                h->hn[k] = (sd < 0 ? -sn[k] : sn[k]) / len;
        }
    }
    rtao_basis(h->hn, h->tb, h->bb);
    return 1;
}

/* ---- proof of no occlusion ---------------------------------------------- */

/* The closest point of triangle abc to p (Ericson, Real-Time Collision
 * Detection, 5.1.5), as a squared distance. */
static double point_triangle_dist2(const double p[3], const double a[3], const double b[3],
                                   const double c[3])
{
    double ab[3], ac[3], ap[3], q[3];
    for (int k = 0; k < 3; k++)
        ab[k] = b[k] - a[k], ac[k] = c[k] - a[k], ap[k] = p[k] - a[k];
#define DOT(u, w) ((u)[0] * (w)[0] + (u)[1] * (w)[1] + (u)[2] * (w)[2])
    double d1 = DOT(ab, ap), d2 = DOT(ac, ap);
    double bp[3], cp[3];
    for (int k = 0; k < 3; k++)
        bp[k] = p[k] - b[k], cp[k] = p[k] - c[k];
    double d3 = DOT(ab, bp), d4 = DOT(ac, bp), d5 = DOT(ab, cp), d6 = DOT(ac, cp);
#undef DOT
    double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d1 <= 0 && d2 <= 0) {
        memcpy(q, a, sizeof q);
    } else if (d3 >= 0 && d4 <= d3) {
        memcpy(q, b, sizeof q);
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double t = d1 / (d1 - d3);
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + t * ab[k];
    } else if (d6 >= 0 && d5 <= d6) {
        memcpy(q, c, sizeof q);
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double t = d2 / (d2 - d6);
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + t * ac[k];
    } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int k = 0; k < 3; k++)
            q[k] = b[k] + t * (c[k] - b[k]);
    } else {
        double den = va + vb + vc;
        double v = den != 0 ? vb / den : 0, w = den != 0 ? vc / den : 0;
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + ab[k] * v + ac[k] * w;
    }
    double e = 0;
    for (int k = 0; k < 3; k++)
        e += (p[k] - q[k]) * (p[k] - q[k]);
    return e;
}

typedef struct clearance_query {
    const ao_target *tg;
    double o[3], n[3];
    double below;  /* a triangle whose vertices all lie lower than this under o cannot be hit */
    double best2;  /* squared distance of the closest triangle that could block */
    double stop2;  /* closer than this, no radius is exact: the search may stop */
} clearance_query;

/* Embree calls this for every triangle whose bounds meet the query sphere.
 * A triangle that lies wholly below the hemisphere's base plane (the
 * surface's own triangle, coplanar neighbours, a convex surface's next
 * facets) cannot meet a ray leaving o into the hemisphere; any other one
 * within the radius could. */
static bool clearance_fn(struct RTCPointQueryFunctionArguments *a)
{
    clearance_query *q = a->userPtr;
    const ao_target *tg = q->tg;
    const uint32_t *t = &tg->idx[(size_t)(tg->map ? tg->map[a->primID] : a->primID) * 3];
    double v[3][3], top = -INFINITY;
    for (int c = 0; c < 3; c++) {
        double hgt = 0;
        for (int k = 0; k < 3; k++) {
            v[c][k] = tg->pos[(size_t)t[c] * 3 + k];
            hgt += (v[c][k] - q->o[k]) * q->n[k];
        }
        top = fmax(top, hgt);
    }
    if (top < q->below)
        return false;
    double d2 = point_triangle_dist2(q->o, v[0], v[1], v[2]);
    if (d2 >= q->best2)
        return false;
    q->best2 = d2;
    /* Below the smallest radius the answer is known: shrink the search to
     * nothing. */
    a->query->radius = d2 < q->stop2 ? 0.0f : (float)(sqrt(d2) * (1 + 1e-6));
    return true;
}

/* The distance from the AO origin to the closest geometry that could
 * occlude any direction of the hemisphere, searched up to rmax (INFINITY
 * when there is none within it). Every radius below it is exactly
 * unoccluded: AO 1, with no error at all. */
static double clearance(const render_job *job, const ao_target *tg, const pixel_hit *h)
{
    /* Rays ignore what lies below `lift` (above o) when the hemisphere is
     * the face normal's; a shading normal's lets some rays run into the
     * surface, so there only the base plane itself counts. */
    int face = h->hn[0] == h->ng[0] && h->hn[1] == h->ng[1] && h->hn[2] == h->ng[2];
    double below = face && h->lift > 0 ? 0.5 * h->lift : -0.5 * h->offset;
    clearance_query q = {.tg = tg, .below = below};
    for (int k = 0; k < 3; k++)
        q.o[k] = h->o[k], q.n[k] = h->hn[k];
    double reach = job->rmax * (1 + 1e-5) + h->offset, rmin = job->rmax;
    for (int k = 0; k < job->d.radius_count; k++)
        rmin = fmin(rmin, job->d.radii[k]);
    q.best2 = reach * reach;
    q.stop2 = rmin * rmin;
    struct RTCPointQuery pq = {.x = h->o[0], .y = h->o[1], .z = h->o[2], .time = 0,
                               .radius = (float)reach};
    struct RTCPointQueryContext qc;
    rtcInitPointQueryContext(&qc);
    rtcPointQuery(tg->bvh, &pq, &qc, clearance_fn, &q);
    return q.best2 < reach * reach ? sqrt(q.best2) : INFINITY;
}

/* ---- the AO estimate -------------------------------------------------- */

/* Traces the points of each replicate r, [r * stride, r * stride + per) of
 * the randomisation seeds[r], and sets, per radius, the replicate's sum of
 * visibilities in sums. */
static void trace_replicates(const render_job *job, const ao_target *tg, const pixel_hit *h,
                             const uint32_t *seeds,
                             uint32_t stride, uint32_t per, double sums[][RTAO_MAX_RADII],
                             worker_stats *ws)
{
    const rtao_desc *d = &job->d;
    const int reps = d->replicates, nr = d->radius_count;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    /* Embree writes only tfar and the hit of a packet: the rest is set once. */
    struct RTCRayHit16 pk;
    for (int l = 0; l < PACKET; l++) {
        pk.ray.org_x[l] = h->o[0], pk.ray.org_y[l] = h->o[1], pk.ray.org_z[l] = h->o[2];
        pk.ray.tnear[l] = 0.0f;
        pk.ray.time[l] = 0.0f;
        pk.ray.mask[l] = 0xffffffffu;
        pk.ray.id[l] = (unsigned)l;
        pk.ray.flags[l] = 0;
    }
    const float rmax = (float)job->rmax;
    float radii[RTAO_MAX_RADII];
    for (int k = 0; k < nr; k++)
        radii[k] = (float)d->radii[k];
    const float *tb = h->tb, *bb = h->bb, *hn = h->hn, *ng = h->ng, lift = h->lift;
    for (int r = 0; r < reps; r++) {
        for (int k = 0; k < nr; k++)
            sums[r][k] = 0.0;
        /* PACKET rays at a time; the lane loops have no branches, so that
         * they vectorise. */
        for (uint32_t i0 = 0; i0 < per; i0 += PACKET) {
            int valid[PACKET] __attribute__((aligned(64)));
            uint32_t lanes = per - i0 < PACKET ? per - i0 : PACKET;
            float w[3][RTAO_BLOCK];
            rtao_sample_block(d->sampler, d->estimator, (uint32_t)r * stride + i0, lanes,
                              seeds[r], w);
            for (uint32_t l = 0; l < PACKET; l++) {
                valid[l] = l < lanes ? -1 : 0;
                pk.ray.dir_x[l] = w[0][l] * tb[0] + w[1][l] * bb[0] + w[2][l] * hn[0];
                pk.ray.dir_y[l] = w[0][l] * tb[1] + w[1][l] * bb[1] + w[2][l] * hn[1];
                pk.ray.dir_z[l] = w[0][l] * tb[2] + w[1][l] * bb[2] + w[2][l] * hn[2];
                pk.ray.tfar[l] = rmax;
                pk.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
                pk.hit.primID[l] = RTC_INVALID_GEOMETRY_ID;
                pk.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
            }
            if (lift > 0)
                for (uint32_t l = 0; l < PACKET; l++) {
                    float up = pk.ray.dir_x[l] * ng[0] + pk.ray.dir_y[l] * ng[1] +
                               pk.ray.dir_z[l] * ng[2];
                    pk.ray.tnear[l] = up > 0 ? fminf(lift / up, rmax) : 0.0f;
                }
            rtcIntersect16(valid, tg->bvh, &ctx, &pk);
            ws->rays += lanes;
            /* Hit distance per lane; a miss (or an unused lane) is
             * unoccluded at every radius. */
            float t[PACKET];
            for (uint32_t l = 0; l < PACKET; l++)
                t[l] = (pk.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID && l < lanes) ? pk.ray.tfar[l]
                                                                                  : INFINITY;
            for (int k = 0; k < nr; k++) {
                const float R = radii[k];
                float acc = 0.0f; /* at most 16 terms: exact for 0/1 */
                if (d->estimator == RTAO_OBSCURANCE)
                    for (uint32_t l = 0; l < PACKET; l++)
                        acc += t[l] >= R ? 1.0f : t[l] / R;
                else
                    for (uint32_t l = 0; l < PACKET; l++)
                        acc += t[l] > R ? 1.0f : 0.0f;
                /* Unused lanes counted 1 above; take them back off. */
                sums[r][k] += (double)acc - (double)(PACKET - lanes);
            }
        }
    }
}

/* Radius k's mean of the replicate means, and their standard error as
 * measured (the spread / sqrt(reps), before any floor). */
static double replicate_spread(const double sums[][RTAO_MAX_RADII], int reps, uint32_t per,
                               int k, double *mean)
{
    double m = 0, m2 = 0;
    for (int r = 0; r < reps; r++)
        m += sums[r][k] / per;
    m /= reps;
    for (int r = 0; r < reps; r++) {
        double e = sums[r][k] / per - m;
        m2 += e * e;
    }
    *mean = m;
    return sqrt(m2 / (reps - 1) / reps);
}

/* The estimate of radius k from the replicate sums: the mean of the
 * replicate means, and its standard error, never below the granularity
 * floor 1 / (2 per sqrt(reps)) (rtao.h). Returns 1 when the floor applied. */
static int estimate(const double sums[][RTAO_MAX_RADII], int reps, uint32_t per, int k,
                    double *mean, double *se)
{
    *se = replicate_spread(sums, reps, per, k, mean);
    double floor = 0.5 / (per * sqrt((double)reps));
    if (*se < floor) {
        *se = floor;
        return 1;
    }
    return 0;
}

/* The replicates of one pass over a pixel. By default they are consecutive
 * blocks of `per` points of one scrambled sequence (one seed, stride per):
 * their mean is that sequence's mean, with its low-discrepancy noise, and
 * their spread is wider than independent replicates' (blocks of one
 * scrambled net are negatively correlated), so the error bar stays on the
 * safe side. Independent replicates (each its own scramble of points
 * [0, per)) are kept for the benchmark that compares the two. */
static uint32_t replicate_seeds(const rtao_desc *d, size_t pix, uint64_t pass, uint32_t per,
                                uint32_t *seeds)
{
    for (int r = 0; r < d->replicates; r++)
        seeds[r] = (uint32_t)rng_hash3(d->seed, pix,
                                       (d->independent_replicates ? (uint64_t)r : 0) + pass * 64);
    return d->independent_replicates ? 0 : per;
}

/* Samples per replicate of the estimating pass. With a target standard
 * error a pilot pass of its own samples decides it; the estimate then uses
 * fresh samples, so its error bar is that of a fixed sample count (the
 * decision depends on the pilot alone, never on the estimate's own spread:
 * stopping when a noisy spread happens to be small would make it
 * overconfident). The count is the one at which independent samples would
 * reach the target from the pilot's spread (low discrepancy does better,
 * so most pixels end below it), and at least the one whose granularity
 * floor is below the target. */
static uint32_t samples_per_replicate(const render_job *job, const ao_target *tg,
                                      const pixel_hit *h, size_t pix, const int *exact,
                                      worker_stats *ws)
{
    const rtao_desc *d = &job->d;
    const int reps = d->replicates;
    uint32_t per = (uint32_t)(d->spp / reps), cap = (uint32_t)(d->max_spp / reps);
    if (!(d->target_stderr > 0))
        return per;
    uint32_t pilot = (uint32_t)(d->pilot_spp / reps);
    uint32_t seeds[64];
    double sums[64][RTAO_MAX_RADII];
    uint32_t stride = replicate_seeds(d, pix, 1, pilot, seeds);
    trace_replicates(job, tg, h, seeds, stride, pilot, sums, ws);
    double need = 0; /* samples per replicate */
    for (int k = 0; k < d->radius_count; k++) {
        if (exact[k])
            continue;
        double mean, se = replicate_spread(sums, reps, pilot, k, &mean);
        double var1 = se * se * reps * pilot; /* one sample's variance, as if independent */
        need = fmax(need, var1 / (reps * d->target_stderr * d->target_stderr));
        need = fmax(need, 0.5 / (sqrt((double)reps) * d->target_stderr));
    }
    per = pilot;
    while (per < need && per < cap)
        per *= 2;
    return per < cap ? per : cap;
}

/* One target's AO at a pixel, by the same samples for every target (the
 * same seeds, the same origin and frame): H and T differ in what the rays
 * meet alone. Only T's (target 0's) sample count is the pixel's. */
static void ao_estimate(render_job *job, const ao_target *tg, const pixel_hit *h, size_t pix,
                        worker_stats *ws)
{
    const int main_target = tg == &job->tg[0];
    const rtao_desc *d = &job->d;
    const int reps = d->replicates, nr = d->radius_count;
    int exact[RTAO_MAX_RADII], all_exact = 1;
    double clear = d->no_exact ? 0.0 : clearance(job, tg, h);
    for (int k = 0; k < nr; k++) {
        exact[k] = d->radii[k] < clear;
        all_exact &= exact[k];
        ws->exact += (uint64_t)exact[k];
    }
    if (all_exact) {
        for (int k = 0; k < nr; k++)
            tg->ao[k][pix] = 1.0f, tg->se[k][pix] = 0.0f;
        if (main_target)
            job->spp[pix] = 0;
        return;
    }
    uint32_t per = samples_per_replicate(job, tg, h, pix, exact, ws);
    uint32_t seeds[64];
    double sums[64][RTAO_MAX_RADII];
    uint32_t stride = replicate_seeds(d, pix, 0, per, seeds);
    trace_replicates(job, tg, h, seeds, stride, per, sums, ws);
    double worst = 0;
    for (int k = 0; k < nr; k++) {
        if (exact[k]) {
            tg->ao[k][pix] = 1.0f, tg->se[k][pix] = 0.0f;
            continue;
        }
        double mean, se;
        ws->floored += (uint64_t)estimate(sums, reps, per, k, &mean, &se);
        tg->ao[k][pix] = (float)mean;
        tg->se[k][pix] = (float)se;
        worst = fmax(worst, se);
    }
    if (d->target_stderr > 0 && worst > d->target_stderr) {
        if (per * (uint32_t)reps >= (uint32_t)d->max_spp)
            ws->capped++;
        else
            ws->over++;
    }
    ws->stderr_max = fmax(ws->stderr_max, worst);
    if (main_target)
        job->spp[pix] = per * (uint32_t)reps;
}

static void shade_pixel(render_job *job, int x, int y, worker_stats *ws)
{
    size_t pix = (size_t)y * job->cam->width + x;
    pixel_hit h;
    job->spp[pix] = 0;
    if (!primary_hit(job, x, y, &h, ws) || job->d.radius_count == 0)
        return;
    ao_estimate(job, &job->tg[0], &h, pix, ws);
    /* H's counts are its own: the header's figures speak of T. */
    for (int t = 1; t < job->target_count; t++) {
        worker_stats hs = {0};
        ao_estimate(job, &job->tg[t], &h, pix, &hs);
        ws->rays += hs.rays;
        ws->ss_rays += hs.rays;
    }
}

static void *worker(void *arg)
{
    render_job *job = arg;
    worker_stats *ws = calloc(1, sizeof *ws);
    if (!ws)
        return NULL;
    for (;;) {
        int t = atomic_fetch_add(&job->next_tile, 1);
        if (t >= job->tile_count)
            break;
        int tx = t % job->tiles_x, ty = t / job->tiles_x;
        uint64_t before = ws->rays;
        for (int y = ty * TILE; y < (ty + 1) * TILE && y < job->cam->height; y++)
            for (int x = tx * TILE; x < (tx + 1) * TILE && x < job->cam->width; x++)
                shade_pixel(job, x, y, ws);
        progress_add(job->prog, 1, ws->rays - before);
    }
    return ws;
}

static const char *estimator_name(rtao_estimator e)
{
    return e == RTAO_UNIFORM ? "uniform" : e == RTAO_OBSCURANCE ? "obscurance-linear" : "cosine";
}

double rtao_cast(const rtao_scene *rs, const double org[3], const double dir[3], int *back)
{
    struct RTCRayHit rh;
    rtao_first_hit(rs, org, dir, 0.0f, &rh);
    if (back)
        *back = 0;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return INFINITY;
    double n[3];
    rtao_triangle_normal(rs->src, rs->tri_map[rh.hit.primID], n);
    if (back)
        *back = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0;
    return rh.ray.tfar;
}

void rtao_probe(const rtao_scene *rs, const double p[3], int *hits, int *backs, double *nearest,
                double *mean_hit)
{
    double d[RTAO_PROBE_RAYS][3];
    int k = 0;
    for (int a = 0; a < 3; a++)
        for (int sg = -1; sg <= 1; sg += 2, k++)
            d[k][0] = d[k][1] = d[k][2] = 0, d[k][a] = sg;
    for (int x = -1; x <= 1; x += 2)
        for (int y = -1; y <= 1; y += 2)
            for (int z = -1; z <= 1; z += 2, k++)
                d[k][0] = x / sqrt(3.0), d[k][1] = y / sqrt(3.0), d[k][2] = z / sqrt(3.0);
    *hits = *backs = 0;
    *nearest = INFINITY;
    double sum = 0;
    for (k = 0; k < RTAO_PROBE_RAYS; k++) {
        int back = 0;
        double t = rtao_cast(rs, p, d[k], &back);
        if (isfinite(t)) {
            (*hits)++;
            *backs += back;
            *nearest = fmin(*nearest, t);
            sum += t;
        }
    }
    if (mean_hit)
        *mean_hit = *hits ? sum / *hits : INFINITY;
}

/* A resolved desc the tracer can run: its replicates, radii and normals;
 * *rmax gets the largest radius. */
static int check_desc(const rtao_scene *rs, const rtao_desc *d, double *rmax, ao_error *err)
{
    if (d->replicates > 64) {
        ao_error_set(err, AO_ERR_INPUT, "replicates: %d is above the limit of 64", d->replicates);
        return -1;
    }
    if (d->radius_count < 0 || d->radius_count > RTAO_MAX_RADII) {
        ao_error_set(err, AO_ERR_INPUT, "--radius: between 1 and %d radii", RTAO_MAX_RADII);
        return -1;
    }
    for (int k = 0; k < d->radius_count; k++) {
        if (!(d->radii[k] > 0) || !isfinite(d->radii[k])) {
            ao_error_set(err, AO_ERR_INPUT, "--radius: %g is not a positive finite radius",
                         d->radii[k]);
            return -1;
        }
        if (d->radii[k] > *rmax)
            *rmax = d->radii[k];
    }
    if (d->normal == RTAO_NORMAL_SHADING && !rs->src->normals) {
        ao_error_set(err, AO_ERR_INPUT, "--normal shading: the scene was loaded without normals");
        return -1;
    }
    char why[256];
    if (d->ss.on && rtao_ss_check(&d->ss, why, sizeof why) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s", why);
        return -1;
    }
    return 0;
}

/* The job's channels: T's, each variant's, then mask, depth and normals. */
static int add_channels(render_job *job, image *img)
{
    const rtao_desc *d = &job->d;
    int ok = 1;
    for (int t = 0; t < job->target_count; t++)
        for (int k = 0; k < d->radius_count; k++) {
            char an[96], sn[96];
            if (t == 0)
                rtao_channel_names(d, k, an, sn);
            else
                rtao_ss_channel_names_at(d, t - 1, k, an, sn);
            ok &= (job->tg[t].ao[k] = image_add_channel(img, an, 1.0f)) != NULL;
            ok &= (job->tg[t].se[k] = image_add_channel(img, sn, 0.0f)) != NULL;
        }
    ok &= (job->mask = image_add_channel(img, "mask", 0.0f)) != NULL;
    ok &= (job->depth = image_add_channel(img, "depth", 0.0f)) != NULL;
    ok &= (job->nx = image_add_channel(img, "N.x", 0.0f)) != NULL;
    ok &= (job->ny = image_add_channel(img, "N.y", 0.0f)) != NULL;
    ok &= (job->nz = image_add_channel(img, "N.z", 0.0f)) != NULL;
    return ok;
}

/* Target 0 is the scene; each variant's height field is one more. */
static int make_targets(render_job *job, const rtao_ss_variant *vs, int nv, rtao_stats *st,
                        ao_error *err)
{
    const rtao_scene *rs = job->rs;
    job->tg[0] = (ao_target){.bvh = rs->bvh, .pos = rs->src->positions, .idx = rs->src->indices,
                             .map = rs->tri_map};
    job->target_count = 1;
    double t0 = progress_now();
    for (int v = 0; v < nv; v++) {
        rtao_heightfield *hf = &job->hf[v];
        if (rtao_heightfield_build(rs, job->cam, &vs[v], job->rmax, hf, err) != 0)
            return -1;
        job->tg[job->target_count++] = (ao_target){.bvh = hf->bvh, .pos = hf->pos, .idx = hf->idx};
        st->rays += hf->rays;
        st->ss_rays += hf->rays;
    }
    st->ss_build_seconds = progress_now() - t0;
    return 0;
}

static void release_job(render_job *job)
{
    for (int v = 0; v < job->target_count - 1; v++)
        rtao_heightfield_release(&job->hf[v]);
    free(job->spp);
    free(job);
}

/* The screen-space truth's record: each variant's channel prefix and what
 * it assumes. */
static void describe_ss(image *img, const rtao_ss_variant *vs, int nv, const rtao_stats *st)
{
    char buf[2048];
    int n = 0;
    buf[0] = '\0';
    for (int v = 0; v < nv && n >= 0 && n < (int)sizeof buf; v++) {
        char name[16], thick[32];
        rtao_ss_name(v, name);
        if (isinf(vs[v].thickness))
            snprintf(thick, sizeof thick, "inf");
        else
            snprintf(thick, sizeof thick, "%.9g", vs[v].thickness);
        n += snprintf(buf + n, sizeof buf - (size_t)n, "%s%s: thickness %s, guard band %.9g%%, "
                      "layers %d", v ? "; " : "", name, thick, vs[v].guard_band, vs[v].layers);
    }
    image_set_meta(img, META_SCREEN_SPACE, buf);
    image_set_meta(img, META_SCREEN_SPACE_RULE, RTAO_SS_RULE);
    image_set_metaf(img, META_SCREEN_SPACE_RAYS, "%llu", (unsigned long long)st->ss_rays);
}

image *rtao_render(rtao_scene *rs, const camera *cam, const rtao_desc *desc_in,
                   rtao_stats *stats, ao_error *err)
{
    render_job *job = calloc(1, sizeof *job);
    if (!job) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    job->d = rtao_desc_resolve(*desc_in);
    rtao_desc *d = &job->d;
    if (check_desc(rs, d, &job->rmax, err) != 0) {
        free(job);
        return NULL;
    }
    image *img = image_create(cam->width, cam->height, err);
    if (!img) {
        free(job);
        return NULL;
    }
    rtao_ss_variant vs[RTAO_SS_MAX_VARIANTS];
    int nv = rtao_ss_variants(d, vs);
    job->rs = rs;
    job->cam = cam;
    rtao_stats st = {0};
    st.spp_min = -1;
    double t0 = progress_now();
    if (make_targets(job, vs, nv, &st, err) != 0) {
        image_destroy(img);
        release_job(job);
        return NULL;
    }
    job->spp = calloc((size_t)cam->width * cam->height, sizeof *job->spp);
    if (!add_channels(job, img) || !job->spp) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        image_destroy(img);
        release_job(job);
        return NULL;
    }
    job->tiles_x = (cam->width + TILE - 1) / TILE;
    job->tile_count = job->tiles_x * ((cam->height + TILE - 1) / TILE);
    atomic_init(&job->next_tile, 0);
    job->prog = d->progress ? progress_begin(d->progress_label ? d->progress_label : "reference",
                                             (uint64_t)job->tile_count)
                            : NULL;

    int nthreads = d->threads > 64 ? 64 : d->threads;
    pthread_t th[64];
    int started = 0;
    for (int i = 1; i < nthreads; i++)
        if (pthread_create(&th[started], NULL, worker, job) == 0)
            started++;
    worker_stats *mine = worker(job);
    worker_stats *all[65];
    int count = 0;
    all[count++] = mine;
    for (int i = 0; i < started; i++) {
        void *ret = NULL;
        pthread_join(th[i], &ret);
        all[count++] = ret;
    }
    for (int i = 0; i < count; i++) {
        if (!all[i])
            continue;
        st.rays += all[i]->rays;
        st.ss_rays += all[i]->ss_rays;
        st.capped_pixels += all[i]->capped;
        st.over_target_pixels += all[i]->over;
        st.exact += all[i]->exact;
        st.floored += all[i]->floored;
        if (all[i]->stderr_max > st.stderr_max)
            st.stderr_max = all[i]->stderr_max;
        free(all[i]);
    }
    st.seconds = progress_now() - t0;
    progress_end(job->prog);
    st.spp_max = 0;
    for (size_t i = 0; i < (size_t)cam->width * cam->height; i++) {
        if (job->mask[i] == 0.0f)
            continue;
        int n = (int)job->spp[i];
        if (st.spp_min < 0 || n < st.spp_min)
            st.spp_min = n;
        if (n > st.spp_max)
            st.spp_max = n;
    }
    if (st.spp_min < 0)
        st.spp_min = 0;

    char buf[1024];
    image_set_meta(img, META_RENDERER, "reference (Embree ray-cast AO)");
    image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
    image_set_meta(img, META_BUILD, ssaoval_build_id);
    image_set_meta(img, META_ESTIMATOR, estimator_name(d->estimator));
    image_set_meta(img, META_SAMPLER,
                   d->sampler == RTAO_RANDOM ? "independent-random" : "sobol-owen");
    image_set_meta(img, META_NORMAL, d->normal == RTAO_NORMAL_SHADING ? "shading" : "face");
    buf[0] = '\0';
    for (int k = 0; k < d->radius_count; k++) {
        size_t len = strlen(buf);
        snprintf(buf + len, sizeof buf - len, "%s%.9g", k ? "," : "", d->radii[k]);
    }
    image_set_meta(img, META_RADII, buf);
    image_set_metaf(img, META_SPP, "%d", d->spp);
    image_set_metaf(img, META_REPLICATES, "%d", d->replicates);
    image_set_metaf(img, META_TARGET_STDERR, "%.9g", d->target_stderr);
    image_set_metaf(img, META_MAX_SPP, "%d", d->max_spp);
    image_set_metaf(img, META_SEED, "%u", d->seed);
    scene_camera_meta(rs->src, cam, img);
    image_set_metaf(img, META_SCENE_HASH, "%016llx", (unsigned long long)rs->src->content_hash);
    image_set_metaf(img, META_SPP_REACHED, "%d..%d", st.spp_min, st.spp_max);
    image_set_metaf(img, META_STDERR_MAX, "%.6g", st.stderr_max);
    image_set_metaf(img, META_CAPPED_PIXELS, "%llu", (unsigned long long)st.capped_pixels);
    image_set_metaf(img, META_OVER_TARGET_PIXELS, "%llu",
                    (unsigned long long)st.over_target_pixels);
    image_set_metaf(img, META_EXACT_PIXEL_RADII, "%llu", (unsigned long long)st.exact);
    image_set_metaf(img, META_FLOORED_PIXEL_RADII, "%llu", (unsigned long long)st.floored);
    image_set_metaf(img, META_PILOT_SPP, "%d", d->target_stderr > 0 ? d->pilot_spp : 0);
    image_set_meta(img, META_STDERR_RULE, RTAO_STDERR_RULE);
    rtao_desc_flags(d, buf, sizeof buf);
    image_set_meta(img, META_SETTINGS_FLAGS, buf);
    image_set_metaf(img, META_RAYS, "%llu", (unsigned long long)st.rays);
    if (nv > 0)
        describe_ss(img, vs, nv, &st);
    image_set_meta(img, META_BACKGROUND, "mask=0 ao=1 stderr=0 depth=0 N=0");
    if (stats)
        *stats = st;
    release_job(job);
    return img;
}

uint32_t rtao_camera_seed(uint32_t seed, const camera *cam)
{
    char desc[512];
    camera_describe(cam, desc, sizeof desc);
    return (uint32_t)rng_hash64(((uint64_t)seed << 32) ^ scene_hash_bytes(SCENE_HASH_SEED, desc, strlen(desc)));
}

unsigned long long rtao_samples_id(const char *seed, const char *camera)
{
    uint64_t id = scene_hash_bytes(SCENE_HASH_SEED, seed, strlen(seed));
    id = scene_hash_bytes(id, "|", 1);
    return scene_hash_bytes(id, camera, strlen(camera));
}
