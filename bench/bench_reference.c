/* bench_reference: how fast the reference is, measured as ratios in one run.
 *
 * 1. Rays per second of rtao_render() on each bundled scene beside a bare
 *    Embree loop that traces the same rays: the primary ray of each pixel,
 *    then the very AO rays the reference traces (origins and directions
 *    precomputed with the reference's own sampler and seeds, outside the
 *    timed region), in the same packets of 16, with no sampling, error bars
 *    or scoring. That loop is the ceiling on this machine; the target is
 *    rtao >= 0.8 of it.
 * 2. Rays needed to bring every pixel's standard error below 0.005 with
 *    Owen-scrambled Sobol' points and with independent random points (same
 *    estimator, same replicates), from first passes of 16, 32 and 64
 *    samples. Target: Sobol' needs >= 4x fewer.
 * 3. Time of 4 radii scored from one pass against 1 radius (the largest).
 *    Target: <= 1.3x.
 *
 * The machine is shared and noisy: each pair is run alternately, best of N,
 * and only ratios are compared. Nothing here asserts a time.
 *
 *   bench_reference [--scenes DIR] [--size WxH] [--spp N] [--rounds N] [--json OUT]
 */
#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench_util.h"
#include "rtao.h"
#include "rng.h"
#include "rtao_sampling.h"
#include "scene.h"

/* ---- the bare loop ------------------------------------------------------ */

typedef struct bare_scene {
    RTCDevice device;
    RTCScene bvh;
    uint32_t *indices;
} bare_scene;

static int bare_create(bare_scene *b, const scene *s)
{
    uint32_t n = 0;
    b->indices = malloc(((size_t)scene_ssao_triangle_count(s) * 3 + 1) * sizeof(uint32_t));
    if (!b->indices)
        return 0;
    for (uint32_t e = 0; e < s->entity_count; e++) {
        const scene_entity *ent = &s->entities[e];
        if (!ent->ssao)
            continue;
        memcpy(&b->indices[(size_t)n * 3], &s->indices[(size_t)ent->first_triangle * 3],
               (size_t)ent->triangle_count * 3 * sizeof(uint32_t));
        n += ent->triangle_count;
    }
    b->device = rtcNewDevice(NULL);
    b->bvh = rtcNewScene(b->device);
    rtcSetSceneBuildQuality(b->bvh, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(b->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, s->positions, 0,
                               3 * sizeof(float), s->vertex_count);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, b->indices, 0,
                               3 * sizeof(uint32_t), n);
    rtcCommitGeometry(g);
    rtcAttachGeometry(b->bvh, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(b->bvh);
    return 1;
}

static void bare_destroy(bare_scene *b)
{
    rtcReleaseScene(b->bvh);
    rtcReleaseDevice(b->device);
    free(b->indices);
}

/* The rays rtao_render() traces, precomputed outside the timed region:
 * the hit point's offset origin per pixel and every AO direction in world
 * space, in the reference's order (replicate by replicate, 16 at a time). */
typedef struct bare_rays {
    int spp;
    float *org;  /* 3 per pixel; NaN = background */
    float *dirs; /* 3 per ray, spp per pixel */
} bare_rays;

static int bare_primary(const bare_scene *b, const camera *cam, int x, int y,
                        struct RTCRayHit *rh)
{
    double org[3], dir[3];
    camera_ray(cam, x + 0.5, y + 0.5, org, dir);
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    memset(rh, 0, sizeof *rh);
    rh->ray.org_x = (float)org[0], rh->ray.org_y = (float)org[1], rh->ray.org_z = (float)org[2];
    rh->ray.dir_x = (float)dir[0], rh->ray.dir_y = (float)dir[1], rh->ray.dir_z = (float)dir[2];
    rh->ray.tnear = (float)cam->znear, rh->ray.tfar = INFINITY;
    rh->ray.mask = 0xffffffffu;
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(b->bvh, &ctx, rh);
    return rh->hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

static int bare_prepare(const bare_scene *b, const camera *cam, const rtao_desc *d,
                        bare_rays *out)
{
    size_t np = (size_t)cam->width * cam->height;
    out->spp = d->spp;
    out->org = malloc(np * 3 * sizeof(float));
    out->dirs = malloc(np * (size_t)d->spp * 3 * sizeof(float));
    if (!out->org || !out->dirs)
        return 0;
    int per = d->spp / d->replicates;
    for (int y = 0; y < cam->height; y++)
        for (int x = 0; x < cam->width; x++) {
            size_t pix = (size_t)y * cam->width + x;
            struct RTCRayHit rh;
            if (!bare_primary(b, cam, x, y, &rh)) {
                out->org[pix * 3] = NAN;
                continue;
            }
            float n[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
            float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            float side = n[0] * rh.ray.dir_x + n[1] * rh.ray.dir_y + n[2] * rh.ray.dir_z;
            for (int k = 0; k < 3; k++)
                n[k] = (side > 0 ? -n[k] : n[k]) / len;
            float p[3] = {rh.ray.org_x + rh.ray.tfar * rh.ray.dir_x,
                          rh.ray.org_y + rh.ray.tfar * rh.ray.dir_y,
                          rh.ray.org_z + rh.ray.tfar * rh.ray.dir_z};
            float mag = fmaxf(fabsf(p[0]), fmaxf(fabsf(p[1]), fabsf(p[2])));
            float t[3], bt[3];
            rtao_offset(p, n, mag, &out->org[pix * 3]);
            rtao_basis(n, t, bt);
            float *dst = &out->dirs[pix * (size_t)d->spp * 3];
            for (int r = 0; r < d->replicates; r++) {
                uint32_t seed = (uint32_t)rng_hash3(d->seed, pix, (uint64_t)r);
                for (int i0 = 0; i0 < per; i0 += RTAO_BLOCK) {
                    float w[3][RTAO_BLOCK];
                    int lanes = per - i0 < RTAO_BLOCK ? per - i0 : RTAO_BLOCK;
                    rtao_sample_block(d->sampler, d->estimator, (uint32_t)i0, (uint32_t)lanes,
                                      seed, w);
                    for (int l = 0; l < lanes; l++, dst += 3)
                        for (int k = 0; k < 3; k++)
                            dst[k] = w[0][l] * t[k] + w[1][l] * bt[k] + w[2][l] * n[k];
                }
            }
        }
    return 1;
}

typedef struct bare_job {
    const bare_scene *b;
    const camera *cam;
    const bare_rays *rays_in;
    float rmax;
    atomic_int next_row;
    atomic_ullong rays;
} bare_job;

static void *bare_worker(void *arg)
{
    bare_job *job = arg;
    const camera *cam = job->cam;
    const int spp = job->rays_in->spp;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    unsigned long long rays = 0, hits = 0;
    for (int y; (y = atomic_fetch_add(&job->next_row, 1)) < cam->height;) {
        for (int x = 0; x < cam->width; x++) {
            size_t pix = (size_t)y * cam->width + x;
            struct RTCRayHit rh;
            bare_primary(job->b, cam, x, y, &rh); /* traced again: rtao traces it too */
            rays++;
            const float *o = &job->rays_in->org[pix * 3];
            if (isnan(o[0]))
                continue;
            const float *dir = &job->rays_in->dirs[pix * (size_t)spp * 3];
            for (int i0 = 0; i0 < spp; i0 += 16) {
                struct RTCRayHit16 pk;
                int valid[16] __attribute__((aligned(64)));
                for (int l = 0; l < 16; l++) {
                    const float *w = &dir[(size_t)((i0 + l) % spp) * 3];
                    valid[l] = i0 + l < spp ? -1 : 0;
                    pk.ray.org_x[l] = o[0], pk.ray.org_y[l] = o[1], pk.ray.org_z[l] = o[2];
                    pk.ray.dir_x[l] = w[0], pk.ray.dir_y[l] = w[1], pk.ray.dir_z[l] = w[2];
                    pk.ray.tnear[l] = 0.0f, pk.ray.tfar[l] = job->rmax;
                    pk.ray.time[l] = 0.0f, pk.ray.mask[l] = 0xffffffffu;
                    pk.ray.id[l] = (unsigned)l, pk.ray.flags[l] = 0;
                    pk.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
                }
                rtcIntersect16(valid, job->b->bvh, &ctx, &pk);
                for (int l = 0; l < 16 && i0 + l < spp; l++)
                    hits += pk.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID;
                rays += (unsigned long long)(spp - i0 < 16 ? spp - i0 : 16);
            }
        }
    }
    atomic_fetch_add(&job->rays, rays + (hits & 0)); /* hits keeps the results live */
    return NULL;
}

/* Traces the prepared rays on `threads` threads; returns rays per second. */
static double bare_run(const bare_scene *b, const camera *cam, const bare_rays *rays, double rmax,
                       int threads)
{
    bare_job job = {.b = b, .cam = cam, .rays_in = rays, .rmax = (float)rmax};
    atomic_init(&job.next_row, 0);
    atomic_init(&job.rays, 0);
    pthread_t th[64];
    double t0 = bench_now();
    int started = 0;
    for (int i = 1; i < threads && i < 64; i++)
        if (pthread_create(&th[started], NULL, bare_worker, &job) == 0)
            started++;
    bare_worker(&job);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    double secs = bench_now() - t0;
    return (double)atomic_load(&job.rays) / secs;
}

/* ---- helpers ------------------------------------------------------------ */

static int load(const char *dir, const char *name, int w, int h, scene **s, camera *cam)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.gltf", dir, name);
    ao_error err = {0};
    *s = scene_load(path, NULL, &err);
    if (!*s) {
        fprintf(stderr, "bench_reference: %s\n", err.msg);
        return 0;
    }
    scene_camera_desc cd = {.width = w, .height = h};
    int used_auto = 0;
    if (scene_make_camera(*s, &cd, cam, &used_auto, &err) != 0) {
        fprintf(stderr, "bench_reference: %s\n", err.msg);
        scene_destroy(*s);
        return 0;
    }
    return 1;
}

static double scene_radius(const scene *s)
{
    return s->defaults.has_ao_radius ? s->defaults.ao_radius : 0.5;
}

static int render(rtao_scene *rs, const camera *cam, const rtao_desc *d, rtao_stats *st)
{
    ao_error err = {0};
    image *img = rtao_render(rs, cam, d, st, &err);
    if (!img) {
        fprintf(stderr, "bench_reference: %s\n", err.msg);
        return 0;
    }
    image_destroy(img);
    return 1;
}

static const char *const SCENES[] = {"corner",     "sphere_plane", "plates", "room",
                                     "room_1e-3",  "room_1e3",     "room_far", "trees",
                                     "open_plane", "thin_walls",   "degenerate"};

int main(int argc, char **argv)
{
    const char *dir = SSAOVAL_SCENES_DIR, *json_path = NULL;
    int w = 160, h = 90, spp = 256, rounds = 3;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--scenes") && i + 1 < argc)
            dir = argv[++i];
        else if (!strcmp(argv[i], "--size") && i + 1 < argc)
            sscanf(argv[++i], "%dx%d", &w, &h);
        else if (!strcmp(argv[i], "--spp") && i + 1 < argc)
            spp = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--rounds") && i + 1 < argc)
            rounds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--json") && i + 1 < argc)
            json_path = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--scenes DIR] [--size WxH] [--spp N] [--rounds N] "
                            "[--json OUT]\n", argv[0]);
            return 2;
        }
    }
    int threads = (int)sysconf(_SC_NPROCESSORS_ONLN);
    bench_report rep;
    bench_report_begin(&rep, "bench_reference");
    printf("reference benchmark: %dx%d, %d spp, %d threads, best of %d\n\n", w, h, spp, threads,
           rounds);

    /* 1. rtao against the bare loop. */
    printf("%-12s %12s %12s %7s\n", "scene", "rtao Mray/s", "bare Mray/s", "ratio");
    double worst = INFINITY;
    for (size_t si = 0; si < sizeof SCENES / sizeof *SCENES; si++) {
        scene *s;
        camera cam;
        if (!load(dir, SCENES[si], w, h, &s, &cam))
            return 1;
        ao_error err = {0};
        rtao_scene *rs = rtao_scene_create(s, threads, &err);
        bare_scene b;
        if (!rs || !bare_create(&b, s)) {
            fprintf(stderr, "bench_reference: %s: %s\n", SCENES[si], err.msg);
            return 1;
        }
        rtao_desc d = {.radii = {scene_radius(s)}, .radius_count = 1, .spp = spp,
                       .threads = threads};
        rtao_desc resolved = rtao_desc_resolve(d);
        bare_rays rays;
        if (!bare_prepare(&b, &cam, &resolved, &rays)) {
            fprintf(stderr, "bench_reference: out of memory\n");
            return 1;
        }
        double best_rtao = 0, best_bare = 0;
        for (int r = 0; r < rounds; r++) {
            rtao_stats st;
            if (!render(rs, &cam, &d, &st))
                return 1;
            best_rtao = fmax(best_rtao, (double)st.rays / st.seconds);
            best_bare = fmax(best_bare, bare_run(&b, &cam, &rays, scene_radius(s), threads));
        }
        double ratio = best_rtao / best_bare;
        worst = fmin(worst, ratio);
        printf("%-12s %12.2f %12.2f %7.2f\n", SCENES[si], best_rtao / 1e6, best_bare / 1e6,
               ratio);
        bench_report_row(&rep, "rays_per_second", SCENES[si], best_rtao, best_bare, ratio);
        free(rays.org);
        free(rays.dirs);
        bare_destroy(&b);
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    printf("worst ratio %.2f (target >= 0.80)\n\n", worst);
    bench_report_summary(&rep, "rays_per_second_worst_ratio", worst, 0.8, worst >= 0.8);

    /* 2. Rays to a standard error of 0.005: Sobol'-Owen against random,
     * from three first passes. The first pass is paid by every pixel,
     * unoccluded ones included, and equally by both samplers, so a large one
     * dilutes the ratio; 16 (one point per replicate) is the least the error
     * bars allow, and the headline. */
    const char *se_scenes[] = {"room", "corner", "trees"};
    const int starts[] = {16, 32, 64};
    printf("%-12s %6s %14s %14s %7s %s\n", "scene", "first", "sobol rays", "random rays", "ratio",
           "(stderr 0.005; capped pixels sobol/random)");
    double worst_se = INFINITY;
    for (size_t si = 0; si < sizeof se_scenes / sizeof *se_scenes; si++) {
        scene *s;
        camera cam;
        if (!load(dir, se_scenes[si], w / 2, h / 2, &s, &cam))
            return 1;
        ao_error err = {0};
        rtao_scene *rs = rtao_scene_create(s, threads, &err);
        if (!rs)
            return 1;
        for (size_t k = 0; k < sizeof starts / sizeof *starts; k++) {
            rtao_desc d = {.radii = {scene_radius(s)}, .radius_count = 1, .spp = starts[k],
                           .target_stderr = 0.005, .max_spp = 1 << 17, .threads = threads};
            rtao_stats so, ra;
            if (!render(rs, &cam, &d, &so))
                return 1;
            d.sampler = RTAO_RANDOM;
            if (!render(rs, &cam, &d, &ra))
                return 1;
            double ratio = (double)ra.rays / (double)so.rays;
            if (k == 0)
                worst_se = fmin(worst_se, ratio);
            printf("%-12s %6d %14llu %14llu %7.2f %llu/%llu\n", se_scenes[si], starts[k],
                   (unsigned long long)so.rays, (unsigned long long)ra.rays, ratio,
                   (unsigned long long)so.capped_pixels, (unsigned long long)ra.capped_pixels);
            char name[64];
            snprintf(name, sizeof name, "%s-first%d", se_scenes[si], starts[k]);
            bench_report_row(&rep, "rays_to_stderr_0.005", name, (double)so.rays,
                             (double)ra.rays, ratio);
        }
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    printf("worst ratio from a first pass of 16: %.2f (target >= 4)\n\n", worst_se);
    bench_report_summary(&rep, "sobol_vs_random_worst_ratio", worst_se, 4.0, worst_se >= 4.0);

    /* 3. Four radii from one pass against the largest alone. */
    {
        scene *s;
        camera cam;
        if (!load(dir, "room", w, h, &s, &cam))
            return 1;
        ao_error err = {0};
        rtao_scene *rs = rtao_scene_create(s, threads, &err);
        if (!rs)
            return 1;
        double R = scene_radius(s);
        rtao_desc one = {.radii = {R}, .radius_count = 1, .spp = spp, .threads = threads};
        rtao_desc four = {.radii = {R / 8, R / 4, R / 2, R}, .radius_count = 4, .spp = spp,
                          .threads = threads};
        double t1 = INFINITY, t4 = INFINITY;
        for (int r = 0; r < rounds; r++) {
            rtao_stats st;
            if (!render(rs, &cam, &one, &st))
                return 1;
            t1 = fmin(t1, st.seconds);
            if (!render(rs, &cam, &four, &st))
                return 1;
            t4 = fmin(t4, st.seconds);
        }
        double ratio = t4 / t1;
        printf("room: 1 radius %.3f s, 4 radii %.3f s, ratio %.2f (target <= 1.3)\n", t1, t4,
               ratio);
        bench_report_row(&rep, "four_radii_vs_one_seconds", "room", t4, t1, ratio);
        bench_report_summary(&rep, "four_radii_vs_one_ratio", ratio, 1.3, ratio <= 1.3);
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    return bench_report_end(&rep, json_path) ? 0 : 1;
}
