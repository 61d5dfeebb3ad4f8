#define _GNU_SOURCE
#include "rtao.h"

#include <embree3/rtcore.h>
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

#define TILE 16
#define PACKET 16

struct rtao_scene {
    RTCDevice device;
    RTCScene bvh;
    const scene *src;
    uint32_t *indices;  /* SSAO-enabled triangles, compacted */
    uint32_t *tri_map;  /* compacted triangle -> scene triangle */
    uint32_t triangle_count;
    char embree_error[256];
};

static void on_embree_error(void *user, enum RTCError code, const char *msg)
{
    rtao_scene *rs = user;
    snprintf(rs->embree_error, sizeof rs->embree_error, "Embree error %d: %s", (int)code,
             msg ? msg : "");
}

rtao_desc rtao_desc_resolve(rtao_desc d)
{
    if (d.replicates <= 0)
        d.replicates = 16;
    if (d.replicates < 2)
        d.replicates = 2;
    if (d.spp <= 0)
        d.spp = 256;
    if (d.max_spp <= 0)
        d.max_spp = 16384;
    /* Per-replicate counts are powers of two: each is then a whole Sobol' net. */
    int per = 1;
    while (per * d.replicates < d.spp)
        per *= 2;
    d.spp = per * d.replicates;
    if (d.max_spp < d.spp)
        d.max_spp = d.spp;
    if (d.threads <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        d.threads = n > 0 ? (int)n : 1;
    }
    return d;
}

void rtao_channel_names(const rtao_desc *d, int i, char ao[64], char se[64])
{
    if (d->radius_count <= 1) {
        snprintf(ao, 64, "ao");
        snprintf(se, 64, "stderr");
    } else {
        snprintf(ao, 64, "ao_r%g", d->radii[i]);
        snprintf(se, 64, "stderr_r%g", d->radii[i]);
    }
}

void rtao_channels_of(const image *ref, double r, char ao[64], char se[64])
{
    rtao_desc rd = {0};
    const char *s = image_get_meta(ref, "ssaoval.radii");
    while (s && *s && rd.radius_count < RTAO_MAX_RADII) {
        char *end;
        rd.radii[rd.radius_count++] = strtod(s, &end);
        if (*end != ',')
            break;
        s = end + 1;
    }
    snprintf(ao, 64, "ao");
    snprintf(se, 64, "stderr");
    for (int k = 0; k < rd.radius_count; k++)
        if (fabs(rd.radii[k] - r) <= 1e-9 * fabs(r))
            rtao_channel_names(&rd, k, ao, se);
}

void rtao_offset(const float p[3], const float n[3], float mag, float out[3])
{
    float d = mag * 0x1p-17f;
    if (!(d > 0.0f))
        d = 0x1p-100f;
    for (int k = 0; k < 3; k++)
        out[k] = p[k] + d * n[k];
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
    for (uint32_t e = 0; e < s->entity_count; e++) {
        const scene_entity *ent = &s->entities[e];
        if (!ent->ssao)
            continue;
        for (uint32_t t = ent->first_triangle; t < ent->first_triangle + ent->triangle_count;
             t++) {
            memcpy(&rs->indices[rs->triangle_count * 3], &s->indices[(size_t)t * 3],
                   3 * sizeof(uint32_t));
            rs->tri_map[rs->triangle_count++] = t;
        }
    }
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

typedef struct render_job {
    rtao_scene *rs;
    const camera *cam;
    rtao_desc d;
    double rmax;
    int tiles_x, tile_count;
    atomic_int next_tile;
    float *ao[RTAO_MAX_RADII], *se[RTAO_MAX_RADII];
    float *mask, *depth, *nx, *ny, *nz;
    uint32_t *spp; /* per pixel */
    progress *prog;
} render_job;

typedef struct worker_stats {
    uint64_t rays;
    uint64_t capped;
    double stderr_max;
} worker_stats;

/* Face normal of a scene triangle, in double for accuracy, normalised. */
static void triangle_normal(const scene *s, uint32_t tri, double n[3])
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

static void shade_pixel(render_job *job, int x, int y, worker_stats *ws)
{
    const rtao_scene *rs = job->rs;
    const scene *s = rs->src;
    const rtao_desc *d = &job->d;
    size_t pix = (size_t)y * job->cam->width + x;
    double org[3], dir[3];
    camera_ray(job->cam, x + 0.5, y + 0.5, org, dir);

    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    rh.ray.org_x = (float)org[0], rh.ray.org_y = (float)org[1], rh.ray.org_z = (float)org[2];
    rh.ray.dir_x = (float)dir[0], rh.ray.dir_y = (float)dir[1], rh.ray.dir_z = (float)dir[2];
    rh.ray.tnear = (float)job->cam->znear;
    rh.ray.tfar = INFINITY;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rs->bvh, &ctx, &rh);
    ws->rays++;

    /* Background: mask 0, ao 1, everything else 0: defined, never NaN. */
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        job->mask[pix] = 0.0f;
        for (int k = 0; k < d->radius_count; k++)
            job->ao[k][pix] = 1.0f, job->se[k][pix] = 0.0f;
        job->depth[pix] = 0.0f;
        job->nx[pix] = job->ny[pix] = job->nz[pix] = 0.0f;
        job->spp[pix] = 0;
        return;
    }
    uint32_t tri = rs->tri_map[rh.hit.primID];
    double n[3];
    triangle_normal(s, tri, n);
    if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0)
        n[0] = -n[0], n[1] = -n[1], n[2] = -n[2];
    /* The hit point from barycentrics: more accurate than org + t * dir. */
    const uint32_t *ti = &s->indices[(size_t)tri * 3];
    const float *va = &s->positions[(size_t)ti[0] * 3], *vb = &s->positions[(size_t)ti[1] * 3],
                *vc = &s->positions[(size_t)ti[2] * 3];
    double bu = rh.hit.u, bv = rh.hit.v, bw = 1.0 - bu - bv;
    double pd[3];
    for (int k = 0; k < 3; k++)
        pd[k] = bw * va[k] + bu * vb[k] + bv * vc[k];
    job->mask[pix] = 1.0f;
    job->depth[pix] = (float)camera_view_depth(job->cam, pd);
    const camera *cam = job->cam;
    job->nx[pix] = (float)(n[0] * cam->right[0] + n[1] * cam->right[1] + n[2] * cam->right[2]);
    job->ny[pix] = (float)(n[0] * cam->up[0] + n[1] * cam->up[1] + n[2] * cam->up[2]);
    job->nz[pix] =
        (float)-(n[0] * cam->forward[0] + n[1] * cam->forward[1] + n[2] * cam->forward[2]);
    if (d->radius_count == 0) {
        job->spp[pix] = 0;
        return;
    }

    float p[3] = {(float)pd[0], (float)pd[1], (float)pd[2]};
    float ng[3] = {(float)n[0], (float)n[1], (float)n[2]};
    /* p comes from exact float vertices through double arithmetic, so its
     * error is half an ULP of |p|: the offset scales with |p| alone. (The
     * triangle's own extent would bias AO near large quads.) */
    float mag = 0.0f;
    for (int k = 0; k < 3; k++)
        mag = fmaxf(mag, fabsf(p[k]));
    float o[3];
    rtao_offset(p, ng, mag, o);
    float hn[3] = {ng[0], ng[1], ng[2]};
    if (d->normal == RTAO_NORMAL_SHADING && s->normals) {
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
                hn[k] = (sd < 0 ? -sn[k] : sn[k]) / len;
        }
    }
    float tb[3], bb[3];
    rtao_basis(hn, tb, bb);

    const int reps = d->replicates, nr = d->radius_count;
    double sums[64][RTAO_MAX_RADII];
    uint32_t seeds[64];
    for (int r = 0; r < reps; r++) {
        seeds[r] = (uint32_t)rng_hash3(d->seed, pix, (uint64_t)r);
        for (int k = 0; k < nr; k++)
            sums[r][k] = 0.0;
    }
    uint32_t start = 0, per = (uint32_t)(d->spp / reps), cap = (uint32_t)(d->max_spp / reps);
    double mean[RTAO_MAX_RADII], se[RTAO_MAX_RADII];
    /* Embree writes only tfar and the hit of a packet: the rest is set once. */
    struct RTCRayHit16 pk;
    for (int l = 0; l < PACKET; l++) {
        pk.ray.org_x[l] = o[0], pk.ray.org_y[l] = o[1], pk.ray.org_z[l] = o[2];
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
    for (;;) {
        /* Trace points [start, per) of every replicate, PACKET rays at a
         * time. The lane loops have no branches, so that they vectorise. */
        for (int r = 0; r < reps; r++) {
            for (uint32_t i0 = start; i0 < per; i0 += PACKET) {
                int valid[PACKET] __attribute__((aligned(64)));
                uint32_t lanes = per - i0 < PACKET ? per - i0 : PACKET;
                float w[3][RTAO_BLOCK];
                rtao_sample_block(d->sampler, d->estimator, i0, lanes, seeds[r], w);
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
                rtcIntersect16(valid, rs->bvh, &ctx, &pk);
                ws->rays += lanes;
                /* Hit distance per lane; a miss (or an unused lane) is
                 * unoccluded at every radius. */
                float t[PACKET];
                for (uint32_t l = 0; l < PACKET; l++)
                    t[l] = (pk.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID && l < lanes)
                               ? pk.ray.tfar[l] : INFINITY;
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
        double worst = 0;
        for (int k = 0; k < nr; k++) {
            double m = 0, m2 = 0;
            for (int r = 0; r < reps; r++) {
                double e = sums[r][k] / per;
                m += e;
            }
            m /= reps;
            for (int r = 0; r < reps; r++) {
                double e = sums[r][k] / per - m;
                m2 += e * e;
            }
            mean[k] = m;
            se[k] = sqrt(m2 / (reps - 1) / reps);
            if (se[k] > worst)
                worst = se[k];
        }
        if (d->target_stderr > 0 && worst > d->target_stderr && per < cap) {
            start = per;
            per = per * 2 > cap ? cap : per * 2;
            continue;
        }
        if (d->target_stderr > 0 && worst > d->target_stderr)
            ws->capped++;
        if (worst > ws->stderr_max)
            ws->stderr_max = worst;
        break;
    }
    for (int k = 0; k < nr; k++) {
        job->ao[k][pix] = (float)mean[k];
        job->se[k][pix] = (float)se[k];
    }
    job->spp[pix] = per * (uint32_t)reps;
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
    if (d->replicates > 64) {
        ao_error_set(err, AO_ERR_INPUT, "replicates: %d is above the limit of 64", d->replicates);
        free(job);
        return NULL;
    }
    if (d->radius_count < 0 || d->radius_count > RTAO_MAX_RADII) {
        ao_error_set(err, AO_ERR_INPUT, "--radius: between 1 and %d radii", RTAO_MAX_RADII);
        free(job);
        return NULL;
    }
    for (int k = 0; k < d->radius_count; k++) {
        if (!(d->radii[k] > 0) || !isfinite(d->radii[k])) {
            ao_error_set(err, AO_ERR_INPUT, "--radius: %g is not a positive finite radius",
                         d->radii[k]);
            free(job);
            return NULL;
        }
        if (d->radii[k] > job->rmax)
            job->rmax = d->radii[k];
    }
    if (d->normal == RTAO_NORMAL_SHADING && !rs->src->normals) {
        ao_error_set(err, AO_ERR_INPUT, "--normal shading: the scene was loaded without normals");
        free(job);
        return NULL;
    }
    image *img = image_create(cam->width, cam->height, err);
    if (!img) {
        free(job);
        return NULL;
    }
    int ok = 1;
    for (int k = 0; k < d->radius_count; k++) {
        char an[64], sn[64];
        rtao_channel_names(d, k, an, sn);
        ok &= (job->ao[k] = image_add_channel(img, an, 1.0f)) != NULL;
        ok &= (job->se[k] = image_add_channel(img, sn, 0.0f)) != NULL;
    }
    ok &= (job->mask = image_add_channel(img, "mask", 0.0f)) != NULL;
    ok &= (job->depth = image_add_channel(img, "depth", 0.0f)) != NULL;
    ok &= (job->nx = image_add_channel(img, "N.x", 0.0f)) != NULL;
    ok &= (job->ny = image_add_channel(img, "N.y", 0.0f)) != NULL;
    ok &= (job->nz = image_add_channel(img, "N.z", 0.0f)) != NULL;
    job->spp = calloc((size_t)cam->width * cam->height, sizeof *job->spp);
    if (!ok || !job->spp) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        image_destroy(img);
        free(job->spp);
        free(job);
        return NULL;
    }
    job->rs = rs;
    job->cam = cam;
    job->tiles_x = (cam->width + TILE - 1) / TILE;
    job->tile_count = job->tiles_x * ((cam->height + TILE - 1) / TILE);
    atomic_init(&job->next_tile, 0);
    job->prog = d->progress ? progress_begin("reference", (uint64_t)job->tile_count) : NULL;

    double t0 = progress_now();
    int nthreads = d->threads > 64 ? 64 : d->threads;
    pthread_t th[64];
    rtao_stats st = {0};
    st.spp_min = -1;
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
        st.capped_pixels += all[i]->capped;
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
    image_set_meta(img, "ssaoval.renderer", "reference (Embree ray-cast AO)");
    image_set_meta(img, "ssaoval.estimator", estimator_name(d->estimator));
    image_set_meta(img, "ssaoval.sampler",
                   d->sampler == RTAO_RANDOM ? "independent-random" : "sobol-owen");
    image_set_meta(img, "ssaoval.normal", d->normal == RTAO_NORMAL_SHADING ? "shading" : "face");
    buf[0] = '\0';
    for (int k = 0; k < d->radius_count; k++) {
        size_t len = strlen(buf);
        snprintf(buf + len, sizeof buf - len, "%s%.9g", k ? "," : "", d->radii[k]);
    }
    image_set_meta(img, "ssaoval.radii", buf);
    image_set_metaf(img, "ssaoval.spp", "%d", d->spp);
    image_set_metaf(img, "ssaoval.replicates", "%d", d->replicates);
    image_set_metaf(img, "ssaoval.target_stderr", "%.9g", d->target_stderr);
    image_set_metaf(img, "ssaoval.max_spp", "%d", d->max_spp);
    image_set_metaf(img, "ssaoval.seed", "%u", d->seed);
    camera_describe(cam, buf, sizeof buf);
    image_set_meta(img, "ssaoval.camera", buf);
    image_set_metaf(img, "ssaoval.spp_reached", "%d..%d", st.spp_min, st.spp_max);
    image_set_metaf(img, "ssaoval.stderr_max", "%.6g", st.stderr_max);
    image_set_metaf(img, "ssaoval.capped_pixels", "%llu", (unsigned long long)st.capped_pixels);
    image_set_metaf(img, "ssaoval.rays", "%llu", (unsigned long long)st.rays);
    image_set_meta(img, "ssaoval.background", "mask=0 ao=1 stderr=0 depth=0 N=0");
    if (stats)
        *stats = st;
    free(job->spp);
    free(job);
    return img;
}
