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
 *   bench_reference [--scenes DIR] [--size WxH] [--spp N] [--rounds N] [--json OUT] [--part K]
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
#include "ssao_desc.h"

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

/* The AO rays' origin and face normal (towards the camera) of pixel (x, y),
 * as the reference makes them; 0 for background. */
static int bare_surface(const bare_scene *b, const camera *cam, int x, int y, float o[3],
                        float n[3])
{
    struct RTCRayHit rh;
    if (!bare_primary(b, cam, x, y, &rh))
        return 0;
    n[0] = rh.hit.Ng_x, n[1] = rh.hit.Ng_y, n[2] = rh.hit.Ng_z;
    float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    float side = n[0] * rh.ray.dir_x + n[1] * rh.ray.dir_y + n[2] * rh.ray.dir_z;
    for (int k = 0; k < 3; k++)
        n[k] = (side > 0 ? -n[k] : n[k]) / len;
    float p[3] = {rh.ray.org_x + rh.ray.tfar * rh.ray.dir_x,
                  rh.ray.org_y + rh.ray.tfar * rh.ray.dir_y,
                  rh.ray.org_z + rh.ray.tfar * rh.ray.dir_z};
    rtao_offset(p, n, fmaxf(fabsf(p[0]), fmaxf(fabsf(p[1]), fabsf(p[2]))), o);
    return 1;
}

/* `ref` is rtao's own image of these rays: pixels it proved unoccluded
 * (stderr 0) trace no AO ray there, and none here. */
static int bare_prepare(const bare_scene *b, const camera *cam, const rtao_desc *d,
                        const image *ref, bare_rays *out)
{
    const float *se = image_channel(ref, "stderr");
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
            float n[3], t[3], bt[3];
            if ((se && se[pix] == 0.0f) || !bare_surface(b, cam, x, y, &out->org[pix * 3], n)) {
                out->org[pix * 3] = NAN;
                continue;
            }
            rtao_basis(n, t, bt);
            float *dst = &out->dirs[pix * (size_t)d->spp * 3];
            /* The replicates: consecutive blocks of one scrambled sequence
             * (or, with independent_replicates, one scramble each). */
            for (int r = 0; r < d->replicates; r++) {
                int ind = d->independent_replicates;
                uint32_t seed = (uint32_t)rng_hash3(d->seed, pix, ind ? (uint64_t)r : 0);
                uint32_t first = ind ? 0 : (uint32_t)(r * per);
                for (int i0 = 0; i0 < per; i0 += RTAO_BLOCK) {
                    float w[3][RTAO_BLOCK];
                    int lanes = per - i0 < RTAO_BLOCK ? per - i0 : RTAO_BLOCK;
                    rtao_sample_block(d->sampler, d->estimator, first + (uint32_t)i0,
                                      (uint32_t)lanes, seed, w);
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

/* ---- one long sequence, and image noise ---------------------------------- */

/* AO of radius R from one Owen-scrambled Sobol' sequence of n points per
 * pixel (no replicates, hence no error bar): the noise floor that splitting
 * the same rays into replicates pays against. Not timed. */
static void single_sequence(const bare_scene *b, const camera *cam, int n, float R,
                            uint32_t seed, float *ao)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int y = 0; y < cam->height; y++)
        for (int x = 0; x < cam->width; x++) {
            size_t pix = (size_t)y * cam->width + x;
            float nn[3], o[3], t[3], bt[3];
            ao[pix] = 1.0f;
            if (!bare_surface(b, cam, x, y, o, nn))
                continue;
            rtao_basis(nn, t, bt);
            uint32_t s = (uint32_t)rng_hash3(seed, pix, 999);
            int vis = 0;
            for (int i0 = 0; i0 < n; i0 += RTAO_BLOCK) {
                float w[3][RTAO_BLOCK];
                rtao_sample_block(RTAO_SOBOL_OWEN, RTAO_COSINE, (uint32_t)i0, RTAO_BLOCK, s, w);
                struct RTCRayHit16 pk;
                int valid[16] __attribute__((aligned(64)));
                for (int l = 0; l < 16; l++) {
                    valid[l] = -1;
                    pk.ray.org_x[l] = o[0], pk.ray.org_y[l] = o[1], pk.ray.org_z[l] = o[2];
                    pk.ray.dir_x[l] = w[0][l] * t[0] + w[1][l] * bt[0] + w[2][l] * nn[0];
                    pk.ray.dir_y[l] = w[0][l] * t[1] + w[1][l] * bt[1] + w[2][l] * nn[1];
                    pk.ray.dir_z[l] = w[0][l] * t[2] + w[1][l] * bt[2] + w[2][l] * nn[2];
                    pk.ray.tnear[l] = 0.0f, pk.ray.tfar[l] = R;
                    pk.ray.time[l] = 0.0f, pk.ray.mask[l] = 0xffffffffu;
                    pk.ray.id[l] = (unsigned)l, pk.ray.flags[l] = 0;
                    pk.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
                }
                rtcIntersect16(valid, b->bvh, &ctx, &pk);
                for (int l = 0; l < 16; l++)
                    vis += pk.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID;
            }
            ao[pix] = (float)vis / (float)n;
        }
}


/* The rmse of ao against truth over the surface pixels the truth does not
 * prove exact, and (se given) the fractions beyond 2 and 4 stderr. */
typedef struct noise_figures {
    double rmse, beyond2, beyond4;
    int pixels;
} noise_figures;

static noise_figures image_noise(const float *ao, const float *se, const image *truth)
{
    const float *t = image_channel(truth, "ao"), *ts = image_channel(truth, "stderr"),
                *m = image_channel(truth, "mask");
    noise_figures f = {0};
    double s2 = 0;
    int b2 = 0, b4 = 0;
    for (int i = 0; i < truth->width * truth->height; i++) {
        if (m[i] == 0 || ts[i] == 0)
            continue;
        double e = (double)ao[i] - t[i];
        s2 += e * e;
        f.pixels++;
        if (se) {
            /* The truth's own error adds in quadrature. */
            double s = sqrt((double)se[i] * se[i] + (double)ts[i] * ts[i]);
            b2 += fabs(e) > 2 * s;
            b4 += fabs(e) > 4 * s;
        }
    }
    if (f.pixels) {
        f.rmse = sqrt(s2 / f.pixels);
        f.beyond2 = (double)b2 / f.pixels, f.beyond4 = (double)b4 / f.pixels;
    }
    return f;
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

/* A bundled scene, its camera and its BVH (NULL when any fails). */
static rtao_scene *load_traced(const char *dir, const char *name, int w, int h, int threads,
                               scene **s, camera *cam)
{
    if (!load(dir, name, w, h, s, cam))
        return NULL;
    ao_error err = {0};
    rtao_scene *rs = rtao_scene_create(*s, threads, &err);
    if (!rs)
        fprintf(stderr, "%s: %s\n", name, err.msg);
    return rs;
}

static double scene_radius(const scene *s)
{
    return s->defaults.has_ao_radius ? s->defaults.ao_radius
                                     : ssao_desc_resolve((ssao_desc){0}).radius;
}

static image *render_image(rtao_scene *rs, const camera *cam, const rtao_desc *d, rtao_stats *st)
{
    ao_error err = {0};
    image *img = rtao_render(rs, cam, d, st, &err);
    if (!img)
        fprintf(stderr, "bench_reference: %s\n", err.msg);
    return img;
}

static int render(rtao_scene *rs, const camera *cam, const rtao_desc *d, rtao_stats *st)
{
    image *img = render_image(rs, cam, d, st);
    image_destroy(img);
    return img != NULL;
}

static const char *const SCENES[] = {"corner",     "sphere_plane", "plates", "room",
                                     "room_1e-3",  "room_1e3",     "room_far", "trees",
                                     "open_plane", "thin_walls",   "degenerate"};

/* Part 1: rtao against the bare loop. Returns 1 when a scene cannot be set up. */
static int part1(const char *dir, int w, int h, int spp, int rounds, int threads,
                 bench_report *rep_)
{
    bench_report *const rep = rep_;
    (void)dir, (void)w, (void)h, (void)spp, (void)rounds, (void)threads;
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
        /* Every surface pixel traced (no proof of no occlusion): the same
         * rays as the bare loop; part 4 measures what the proof saves. */
        rtao_desc d = {.radii = {scene_radius(s)}, .radius_count = 1, .spp = spp,
                       .threads = threads, .no_exact = 1};
        rtao_desc resolved = rtao_desc_resolve(d);
        bare_rays rays;
        image *own = render_image(rs, &cam, &d, NULL);
        if (!own || !bare_prepare(&b, &cam, &resolved, own, &rays)) {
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
        bench_report_row(rep, "rays_per_second", SCENES[si], best_rtao, best_bare, ratio);
        free(rays.org);
        free(rays.dirs);
        image_destroy(own);
        bare_destroy(&b);
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    printf("worst ratio %.2f (target >= 0.90)\n\n", worst);
    bench_report_summary(rep, "rays_per_second_worst_ratio", worst, 0.9, worst >= 0.9);
    return 0;
}

/* Part 2: rays to a standard error of 0.005, by sampler. Returns 1 when a scene cannot be set up. */
static int part2(const char *dir, int w, int h, int spp, int rounds, int threads,
                 bench_report *rep_)
{
    bench_report *const rep = rep_;
    (void)dir, (void)w, (void)h, (void)spp, (void)rounds, (void)threads;
    /* 2. Rays to a standard error of 0.005: Sobol'-Owen against random,
     * from three first passes. The first pass is paid by every pixel,
     * unoccluded ones included, and equally by both samplers, so a large one
     * dilutes the ratio; 16 (one point per replicate) is the least the error
     * bars allow, and the headline. */
    const char *se_scenes[] = {"room", "corner", "trees"};
    const int starts[] = {16, 32, 64};
    printf("%-12s %6s %14s %14s %7s %s\n", "scene", "pilot", "sobol rays", "random rays", "ratio",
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
            rtao_desc d = {.radii = {scene_radius(s)}, .radius_count = 1, .pilot_spp = starts[k],
                           .target_stderr = 0.005, .max_spp = 1 << 17, .threads = threads};
            rtao_stats so, ra;
            if (!render(rs, &cam, &d, &so))
                return 1;
            d.sampler = RTAO_RANDOM;
            if (!render(rs, &cam, &d, &ra))
                return 1;
            double ratio = (double)ra.rays / (double)so.rays;
            if (starts[k] == 64) /* the default pilot */
                worst_se = fmin(worst_se, ratio);
            printf("%-12s %6d %14llu %14llu %7.2f %llu/%llu\n", se_scenes[si], starts[k],
                   (unsigned long long)so.rays, (unsigned long long)ra.rays, ratio,
                   (unsigned long long)so.capped_pixels, (unsigned long long)ra.capped_pixels);
            char name[64];
            snprintf(name, sizeof name, "%s-first%d", se_scenes[si], starts[k]);
            bench_report_row(rep, "rays_to_stderr_0.005", name, (double)so.rays,
                             (double)ra.rays, ratio);
        }
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    printf("worst ratio from the default pilot of 64: %.2f (target >= 4)\n\n", worst_se);
    bench_report_summary(rep, "sobol_vs_random_worst_ratio", worst_se, 4.0, worst_se >= 4.0);
    return 0;
}

/* Part 3: four radii from one pass. Returns 1 when a scene cannot be set up. */
static int part3(const char *dir, int w, int h, int spp, int rounds, int threads,
                 bench_report *rep_)
{
    bench_report *const rep = rep_;
    (void)dir, (void)w, (void)h, (void)spp, (void)rounds, (void)threads;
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
        bench_report_row(rep, "four_radii_vs_one_seconds", "room", t4, t1, ratio);
        bench_report_summary(rep, "four_radii_vs_one_ratio", ratio, 1.3, ratio <= 1.3);
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    return 0;
}

/* Part 4: the proof of no occlusion. Returns 1 when a scene cannot be set up. */
static int part4(const char *dir, int w, int h, int spp, int rounds, int threads,
                 bench_report *rep_)
{
    bench_report *const rep = rep_;
    (void)dir, (void)w, (void)h, (void)spp, (void)rounds, (void)threads;
    /* 4. The proof of no occlusion: time with it against without it (every
     * surface pixel traced). */
    printf("%-12s %10s %10s %7s %s\n", "scene", "proof s", "no proof s", "speedup",
           "(pixel-radii proven exact)");
    for (size_t si = 0; si < sizeof SCENES / sizeof *SCENES; si++) {
        scene *s;
        camera cam;
        rtao_scene *rs = load_traced(dir, SCENES[si], w, h, threads, &s, &cam);
        if (!rs)
            return 1;
        rtao_desc with = {.radii = {scene_radius(s)}, .radius_count = 1, .spp = spp,
                          .threads = threads};
        rtao_desc without = with;
        without.no_exact = 1;
        double ta = INFINITY, tb = INFINITY;
        rtao_stats st = {0};
        for (int r = 0; r < rounds; r++) {
            if (!render(rs, &cam, &with, &st))
                return 1;
            ta = fmin(ta, st.seconds);
            rtao_stats st2;
            if (!render(rs, &cam, &without, &st2))
                return 1;
            tb = fmin(tb, st2.seconds);
        }
        printf("%-12s %10.3f %10.3f %7.2f %llu\n", SCENES[si], ta, tb, tb / ta,
               (unsigned long long)st.exact);
        bench_report_row(rep, "exact_proof_speedup", SCENES[si], tb, ta, tb / ta);
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    printf("\n");
    return 0;
}

/* Part 5: replicates at equal rays. Returns 1 when a scene cannot be set up. */
static int part5(const char *dir, int w, int h, int spp, int rounds, int threads,
                 bench_report *rep_)
{
    bench_report *const rep = rep_;
    (void)dir, (void)w, (void)h, (void)spp, (void)rounds, (void)threads;
    /* 5. Replicates at equal rays: per-image noise against a converged
     * truth (16 x 1024 samples) for 2, 4, 8 and 16 replicates and for one
     * long sequence, and the calibration of each error bar (fraction beyond
     * 2 and 4 stderr against Student's t). */
    {
        const char *rs_scenes[] = {"corner", "room", "trees"};
        const int reps_list[] = {2, 4, 8, 16};
        const int rays_list[] = {256, 1024};
        printf("%-8s %5s %7s %9s %7s %9s %9s %9s %9s\n", "scene", "rays", "reps", "rmse",
               "ratio", "beyond2", "t", "beyond4", "t");
        for (size_t si = 0; si < sizeof rs_scenes / sizeof *rs_scenes; si++) {
            scene *s;
            camera cam;
            if (!load(dir, rs_scenes[si], w / 2, h / 2, &s, &cam))
                return 1;
            ao_error err = {0};
            rtao_scene *rs = rtao_scene_create(s, threads, &err);
            bare_scene b;
            if (!rs || !bare_create(&b, s))
                return 1;
            double R = scene_radius(s);
            rtao_desc td = {.radii = {R}, .radius_count = 1, .spp = 16 * 1024, .replicates = 16,
                            .seed = 12345, .threads = threads};
            image *truth = render_image(rs, &cam, &td, NULL);
            float *single = malloc((size_t)cam.width * cam.height * sizeof *single);
            if (!truth || !single)
                return 1;
            for (size_t ni = 0; ni < sizeof rays_list / sizeof *rays_list; ni++) {
                int n = rays_list[ni];
                single_sequence(&b, &cam, n, (float)R, 77, single);
                noise_figures one = image_noise(single, NULL, truth);
                printf("%-8s %5d %7s %9.5f %7.2f\n", rs_scenes[si], n, "1 seq", one.rmse, 1.0);
                for (size_t ri = 0; ri < 2 * sizeof reps_list / sizeof *reps_list; ri++) {
                    int reps = reps_list[ri / 2], blocks = ri % 2;
                    rtao_desc d = {.radii = {R}, .radius_count = 1, .spp = n, .replicates = reps,
                                   .seed = 77, .threads = threads, .independent_replicates = !blocks};
                    image *img = render_image(rs, &cam, &d, NULL);
                    if (!img)
                        return 1;
                    noise_figures f = image_noise(image_channel(img, "ao"),
                                                  image_channel(img, "stderr"), truth);
                    double ratio = f.rmse / one.rmse;
                    printf("%-8s %5d %3d %s %9.5f %7.2f %9.4f %9.4f %9.4f %9.4f\n", rs_scenes[si], n,
                           reps, blocks ? "blk" : "ind", f.rmse, ratio, f.beyond2,
                           rtao_t_tail(2, reps - 1), f.beyond4, rtao_t_tail(4, reps - 1));
                    char name[80];
                    snprintf(name, sizeof name, "%s-%d-rays-%d-%s", rs_scenes[si], n, reps,
                             blocks ? "blocks" : "independent");
                    bench_report_row(rep, "noise_vs_one_sequence", name, f.rmse, one.rmse, ratio);
                    image_destroy(img);
                }
            }
            free(single);
            image_destroy(truth);
            bare_destroy(&b);
            rtao_scene_destroy(rs);
            scene_destroy(s);
        }
        printf("\n");
    }
    return 0;
}

/* Part 6: the screen-space truth H (thickness inf, one layer) beside T at
 * the same samples: T alone against T with H, side by side, with the proof
 * of no occlusion (as the sweep renders) and without it (every surface
 * pixel traced in both, the same rays exactly). H's time is the
 * difference. */
static int part6(const char *dir, int w, int h, int spp, int rounds, int threads,
                 bench_report *rep)
{
    printf("%-12s %9s %9s %7s %9s %9s %7s\n", "scene", "T s", "H s", "H/T", "T s (all)",
           "H s (all)", "H/T");
    for (size_t si = 0; si < sizeof SCENES / sizeof *SCENES; si++) {
        scene *s;
        camera cam;
        rtao_scene *rs = load_traced(dir, SCENES[si], w, h, threads, &s, &cam);
        if (!rs)
            return 1;
        double best[2][2] = {{INFINITY, INFINITY}, {INFINITY, INFINITY}}; /* [proof off][with H] */
        for (int r = 0; r < rounds; r++)
            for (int all = 0; all < 2; all++)
                for (int with = 0; with < 2; with++) {
                    rtao_desc d = {.radii = {scene_radius(s)}, .radius_count = 1, .spp = spp,
                                   .threads = threads, .no_exact = all, .ss = {.on = with}};
                    rtao_stats st;
                    if (!render(rs, &cam, &d, &st))
                        return 1;
                    best[all][with] = fmin(best[all][with], st.seconds);
                }
        double h0 = fmax(best[0][1] - best[0][0], 0), h1 = fmax(best[1][1] - best[1][0], 0);
        printf("%-12s %9.3f %9.3f %7.2f %9.3f %9.3f %7.2f\n", SCENES[si], best[0][0], h0,
               h0 / best[0][0], best[1][0], h1, h1 / best[1][0]);
        bench_report_row(rep, "screen_space_cost", SCENES[si], h0, best[0][0], h0 / best[0][0]);
        bench_report_row(rep, "screen_space_cost_all_pixels", SCENES[si], h1, best[1][0],
                         h1 / best[1][0]);
        rtao_scene_destroy(rs);
        scene_destroy(s);
    }
    printf("\n");
    return 0;
}

int main(int argc, char **argv)
{
    const char *dir = SSAOVAL_SCENES_DIR, *json_path = NULL;
    int w = 160, h = 90, spp = 256, rounds = 3, only = 0;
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
        else if (!strcmp(argv[i], "--part") && i + 1 < argc)
            only = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: %s [--scenes DIR] [--size WxH] [--spp N] [--rounds N] "
                            "[--json OUT] [--part K]\n", argv[0]);
            return 2;
        }
    }
    int threads = (int)sysconf(_SC_NPROCESSORS_ONLN);
    bench_report rep;
    bench_report_begin(&rep, "bench_reference");
    printf("reference benchmark: %dx%d, %d spp, %d threads, best of %d\n\n", w, h, spp, threads,
           rounds);

    int (*const parts[])(const char *, int, int, int, int, int, bench_report *) = {
        part1, part2, part3, part4, part5, part6};
    for (size_t k = 0; k < sizeof parts / sizeof *parts; k++)
        if ((only <= 0 || (size_t)only == k + 1) && parts[k](dir, w, h, spp, rounds, threads, &rep) != 0)
            return 1;
    return bench_report_end(&rep, json_path) ? 0 : 1;
}
