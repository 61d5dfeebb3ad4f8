/* stability: the stiff and extreme cases, side by side. */
#include "stability.h"
#include "meta_keys.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "metric.h"
#include "progress.h"
#include "rtao.h"
#include "scene.h"
#include "ssao.h"

typedef struct stab_case {
    const char *name, *scene, *what;
    double scale;        /* 0 -> 1: the scene scaled in memory (radius alike) */
    double far_over_near;/* 0 -> the scene's own planes */
    double radius_scale; /* 0 -> 1: times the scene's radius */
    int kernel, noise, blur;
    ssao_range range;
    const char *same_as; /* the case whose reference this one must equal; NULL none */
    int halo;            /* measure the halo at depth discontinuities */
    int open;            /* the truth is AO = 1: false occlusion by distance */
    int scale_bias;      /* scale the depth bias with the scene, too */
} stab_case;

/* Zero means "as the scene declares it". */
#define CASE(n, sc, w, ...) {.name = n, .scene = sc, .what = w, __VA_ARGS__}
static const stab_case CASES[] = {
    CASE("open_plane_grazing", "open_plane", "the open plane out to the far plane", .open = 1),
    CASE("open_plane_nf_1e2", "open_plane", "far/near = 1e2", .far_over_near = 1e2, .open = 1),
    CASE("open_plane_nf_1e3", "open_plane", "far/near = 1e3", .far_over_near = 1e3, .open = 1),
    CASE("open_plane_nf_1e4", "open_plane", "far/near = 1e4", .far_over_near = 1e4, .open = 1),
    CASE("open_plane_nf_1e5", "open_plane", "far/near = 1e5", .far_over_near = 1e5, .open = 1),
    CASE("open_plane_nf_1e6", "open_plane", "far/near = 1e6", .far_over_near = 1e6, .open = 1),
    CASE("room", "room", "the box room as bundled"),
    CASE("room_nf_1e2", "room", "far/near = 1e2", .far_over_near = 1e2),
    CASE("room_nf_1e4", "room", "far/near = 1e4", .far_over_near = 1e4),
    CASE("room_nf_1e6", "room", "far/near = 1e6", .far_over_near = 1e6),
    CASE("room_scale_1e-4", "room", "scene and radius scaled by 1e-4", .scale = 1e-4, .same_as = "room"),
    CASE("room_scale_1e4", "room", "scene and radius scaled by 1e4", .scale = 1e4, .same_as = "room"),
    CASE("room_scale_1e-4_bias", "room", "scaled by 1e-4, the depth bias too", .scale = 1e-4,
         .same_as = "room", .scale_bias = 1),
    CASE("room_scale_1e4_bias", "room", "scaled by 1e4, the depth bias too", .scale = 1e4,
         .same_as = "room", .scale_bias = 1),
    CASE("room_far", "room_far", "the room 1e6 from the origin", .same_as = "room"),
    CASE("thin_walls_smooth", "thin_walls", "range check smooth", .range = SSAO_RANGE_SMOOTH, .halo = 1),
    CASE("thin_walls_hard", "thin_walls", "range check hard", .range = SSAO_RANGE_HARD, .halo = 1),
    CASE("thin_walls_off", "thin_walls", "range check off", .range = SSAO_RANGE_OFF, .halo = 1),
    CASE("room_radius_subpixel", "room", "radius 1e-3 x: under a pixel", .radius_scale = 1e-3),
    CASE("room_radius_screen", "room", "radius 100 x: past the screen", .radius_scale = 100),
    CASE("room_kernel_1", "room", "kernel 1, noise and blur off", .kernel = 1, .noise = -1, .blur = -1),
    CASE("room_kernel_4096", "room", "kernel 4096, noise and blur off", .kernel = 4096, .noise = -1,
         .blur = -1),
    CASE("degenerate", "degenerate", "needle, zero-area, coplanar overlapping triangles"),
};
#undef CASE
#define NCASES (int)(sizeof CASES / sizeof *CASES)

/* The index of the case named name (an earlier one: it is rendered first),
 * or -1. */
static int case_index(const char *name)
{
    for (int i = 0; name && i < NCASES; i++)
        if (strcmp(CASES[i].name, name) == 0)
            return i;
    return -1;
}

/* The remedies' settings (ssao_desc bias_depth, normal_offset). */
#define STAB_BIAS_DEPTH 5e-3
#define STAB_NORMAL_OFFSET 0.25

typedef struct variant {
    const char *name;
    ssao_depth_format depth;
    int reversed;
    ssao_normal_method normals;
    ssao_method method;     /* HBAO and GTAO at their defaults, beside the design's SSAO */
    double bias_depth;      /* the design's SSAO with a remedy for false occlusion */
    double normal_offset;
} variant;

/* The depth formats and normals of the design's SSAO; its two remedies for
 * false occlusion at a distance (a bias proportional to view depth, the
 * kernel's origin moved off the surface); and the other estimators. */
static const variant DESIGN_VARIANTS[] = {
    {"f32", SSAO_DEPTH_F32, 0, SSAO_NORMAL_DERIVATIVES, SSAO_METHOD_SSAO, 0, 0},
    {"u24", SSAO_DEPTH_U24, 0, SSAO_NORMAL_DERIVATIVES, SSAO_METHOD_SSAO, 0, 0},
    {"reversed_z", SSAO_DEPTH_F32, 1, SSAO_NORMAL_DERIVATIVES, SSAO_METHOD_SSAO, 0, 0},
    {"nearest_normals", SSAO_DEPTH_F32, 0, SSAO_NORMAL_NEAREST, SSAO_METHOD_SSAO, 0, 0},
    {"bias_depth", SSAO_DEPTH_F32, 0, SSAO_NORMAL_DERIVATIVES, SSAO_METHOD_SSAO, STAB_BIAS_DEPTH, 0},
    {"normal_offset", SSAO_DEPTH_F32, 0, SSAO_NORMAL_DERIVATIVES, SSAO_METHOD_SSAO, 0,
     STAB_NORMAL_OFFSET},
};
#define NDESIGN (int)(sizeof DESIGN_VARIANTS / sizeof *DESIGN_VARIANTS)
/* Then every other method of ssao_method.h at its defaults, by its name. */
#define NVARIANTS (NDESIGN + SSAO_METHOD_COUNT - 1)

static variant variant_at(int vi)
{
    if (vi < NDESIGN)
        return DESIGN_VARIANTS[vi];
    ssao_method m = (ssao_method)(vi - NDESIGN + 1);
    return (variant){ssao_method_name(m), SSAO_DEPTH_F32, 0, SSAO_NORMAL_DERIVATIVES, m, 0, 0};
}
#define DIST_BINS 6

/* Scales a loaded scene about the world origin: every position, the bounds,
 * the cameras and the declared radius. Positions stay relative to the
 * (scaled) origin, so float precision is that of the scaled file. */
static void scale_scene(scene *s, double k)
{
    for (uint32_t i = 0; i < s->vertex_count * 3; i++)
        s->positions[i] = (float)(s->positions[i] * k);
    for (int a = 0; a < 3; a++) {
        s->origin[a] *= k;
        s->bounds_min[a] *= k;
        s->bounds_max[a] *= k;
    }
    for (uint32_t c = 0; c < s->camera_count; c++) {
        for (int a = 0; a < 3; a++)
            s->cameras[c].eye[a] *= k;
        s->cameras[c].znear *= k;
        s->cameras[c].zfar *= k;
    }
    if (s->defaults.has_ao_radius)
        s->defaults.ao_radius *= k;
}

static long count_nonfinite(const image *img)
{
    long n = 0;
    size_t np = (size_t)img->width * img->height;
    for (int c = 0; c < img->channel_count; c++)
        for (size_t i = 0; i < np; i++)
            n += !isfinite(img->channels[c][i]);
    return n;
}

/* Mean width, in pixels, of the false darkening (SSAO below the reference
 * by more than 0.05) in the 2..16 pixels around depth discontinuities of
 * the reference: dark pixels there / edge pixels. */
static double halo_width(const float *ssao, const float *ref, const float *depth,
                         const float *mask, int w, int h)
{
    size_t n = (size_t)w * h;
    unsigned char *edge = malloc(n);
    int *dist = malloc(n * sizeof *dist);
    if (!edge || !dist) {
        free(edge), free(dist);
        return NAN;
    }
    metric_edge_map(depth, mask, w, h, 0, edge);
    long edges = 0, dark = 0;
    /* Chessboard distance to the nearest edge pixel: two passes. */
    for (size_t i = 0; i < n; i++)
        dist[i] = edge[i] ? 0 : 1 << 20, edges += edge[i];
    for (int pass = 0; pass < 2; pass++)
        for (int k = 0; k < h * w; k++) {
            int i = pass ? (int)n - 1 - k : k, x = i % w, y = i / w, best = dist[i];
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < w && yy < h && dist[yy * w + xx] + 1 < best)
                        best = dist[yy * w + xx] + 1;
                }
            dist[i] = best;
        }
    for (size_t i = 0; i < n; i++)
        if (mask[i] > 0.5f && dist[i] >= 2 && dist[i] <= 16 && ssao[i] < ref[i] - 0.05f)
            dark++;
    free(edge), free(dist);
    return edges ? (double)dark / (double)edges : 0.0;
}

/* Mean of 1 - AO per view-depth bin (log-spaced over the surface). */
static void by_distance(const float *ao, const float *depth, const float *mask, size_t n,
                        double lo, double hi, double out[DIST_BINS])
{
    double sum[DIST_BINS] = {0}, cnt[DIST_BINS] = {0};
    for (size_t i = 0; i < n; i++) {
        if (mask[i] <= 0.5f || !(depth[i] > 0))
            continue;
        int b = hi > lo ? (int)(DIST_BINS * log(depth[i] / lo) / log(hi / lo)) : 0;
        b = b < 0 ? 0 : b >= DIST_BINS ? DIST_BINS - 1 : b;
        sum[b] += 1.0 - ao[i], cnt[b] += 1;
    }
    for (int b = 0; b < DIST_BINS; b++)
        out[b] = cnt[b] > 0 ? sum[b] / cnt[b] : NAN;
}

typedef struct case_result {
    image *ref, *unit_ssao;
    double ref_seconds;
} case_result;

static int write_png(const image *img, const char *ch, const char *path, ao_error *err)
{
    const char *names[1] = {ch};
    return image_write_png(img, names, 1, path, err);
}

/* The reference must not change with scale or translation beyond its own
 * noise: pixels that differ by more than 4 combined standard errors are
 * allowed at the rate P(|t| > 4) of the reference's replicates
 * (conservative for a difference of two), plus 5 binomial sigmas. The masks
 * are geometry, not noise: a silhouette pixel may flip under the float
 * rounding of scaled vertices, so 0.1% of the pixels may differ. Adds
 * "reference_invariance" to cj; returns whether it holds. */
static int check_invariance(const image *u, const image *ref, const char *against, cJSON *cj)
{
    size_t np = (size_t)ref->width * ref->height;
    const float *uao = image_channel(u, "ao"), *use = image_channel(u, "stderr");
    const float *umask = image_channel(u, "mask");
    const float *rao = image_channel(ref, "ao"), *rse = image_channel(ref, "stderr");
    const float *rmask = image_channel(ref, "mask");
    long beyond = 0, both = 0, mask_diff = 0;
    double sdiff = 0;
    for (size_t i = 0; i < np; i++) {
        mask_diff += (umask[i] > 0.5f) != (rmask[i] > 0.5f);
        if (umask[i] <= 0.5f || rmask[i] <= 0.5f)
            continue;
        double e = fabs((double)uao[i] - rao[i]);
        double se = sqrt((double)use[i] * use[i] + (double)rse[i] * rse[i]);
        beyond += e > 4 * se && e > 1e-6;
        sdiff += e, both++;
    }
    double frac = both ? (double)beyond / both : 0;
    const char *reps = image_get_meta(u, META_REPLICATES);
    const double p_tail = rtao_t_tail(4, (reps ? atoi(reps) : 2) - 1);
    double allowed = both * p_tail + 5.0 * sqrt(both * p_tail * (1.0 - p_tail));
    int holds = beyond <= allowed && mask_diff <= (long)(np / 1000);
    cJSON *inv = cJSON_AddObjectToObject(cj, "reference_invariance");
    cJSON_AddStringToObject(inv, "against", against);
    jsonout_number(inv, "mean_abs_diff", both ? sdiff / both : 0);
    jsonout_number(inv, "fraction_beyond_4se", frac);
    jsonout_number(inv, "pixels_beyond_4se", (double)beyond);
    jsonout_number(inv, "pixels_allowed", allowed);
    cJSON_AddNumberToObject(inv, "mask_pixels_differ", (double)mask_diff);
    cJSON_AddBoolToObject(inv, "holds", holds);
    return holds;
}

/* One SSAO variant's figures against the case's reference, into vj;
 * returns its rmse (NaN when it has no valid pixel or no metrics). */
static double measure_variant(const stab_case *c, const image *img, const image *ref,
                              const image *unit_ssao, double dlo, double dhi, cJSON *vj)
{
    int w = ref->width, h = ref->height;
    size_t np = (size_t)w * h;
    const float *rao = image_channel(ref, "ao");
    const float *rmask = image_channel(ref, "mask"), *rdepth = image_channel(ref, "depth");
    double rmse = NAN;
    metric_images in = metric_images_of(img, NULL, ref, NULL);
    metric_result m;
    metric_desc md = {.allow_nonfinite = 1};
    ao_error merr = {0};
    if (metric_compare(&in, &md, &m, &merr) == 0) {
        /* No valid pixel (a near plane that clips all but an edge):
         * the errors are undefined, null in JSON, not 0. */
        double none = m.valid_pixels ? 0.0 : NAN;
        jsonout_number(vj, "rmse", m.all.rmse + none);
        jsonout_number(vj, "bias", m.all.bias + none);
        jsonout_number(vj, "p99_abs", m.all.p99_abs + none);
        /* Corner accuracy: where the reference is occluded (ref < 0.9). */
        jsonout_number(vj, "crease_rmse", m.crease.pixels ? m.crease.rmse : NAN);
        cJSON_AddNumberToObject(vj, "valid_pixels", (double)m.valid_pixels);
        /* False occlusion: darkening where the reference is open. */
        double fo = 0;
        long no = 0;
        for (size_t i = 0; i < np; i++)
            if (in.test_mask[i] > 0.5f && rmask[i] > 0.5f && rao[i] > 0.98f &&
                isfinite(in.test[i]))
                fo += fmax(0.0, (double)rao[i] - in.test[i]), no++;
        jsonout_number(vj, "false_occlusion", no ? fo / no : NAN);
        if (m.valid_pixels)
            rmse = m.all.rmse;
    } else {
        cJSON_AddStringToObject(vj, "metrics_error", merr.msg);
    }
    if (c->open) {
        double bins[DIST_BINS];
        by_distance(in.test, rdepth, rmask, np, dlo, dhi, bins);
        cJSON *b = cJSON_AddArrayToObject(vj, "false_occlusion_by_distance");
        for (int k = 0; k < DIST_BINS; k++)
            cJSON_AddItemToArray(b, isfinite(bins[k]) ? cJSON_CreateNumber(bins[k]) : cJSON_CreateNull());
    }
    if (c->halo)
        jsonout_number(vj, "halo_width_px",
                       halo_width(in.test, rao, rdepth, rmask, w, h));
    /* How much the SSAO changes with scale or translation. */
    if (unit_ssao) {
        const float *u = image_channel(unit_ssao, "ao");
        double s2 = 0;
        for (size_t i = 0; i < np; i++)
            s2 += ((double)u[i] - in.test[i]) * ((double)u[i] - in.test[i]);
        jsonout_number(vj, "ssao_rmse_vs_unit", sqrt(s2 / (double)np));
    }
    return rmse;
}

/* A table cell of a JSON number; "n/a" where there is none (JSON null:
 * nothing was measured, e.g. no valid pixel). */
static void number_cell(FILE *f, const cJSON *v, const char *fmt)
{
    fputs("<td>", f);
    if (cJSON_IsNumber(v) && isfinite(v->valuedouble))
        fprintf(f, fmt, v->valuedouble);
    else
        fputs("n/a", f);
    fputs("</td>", f);
}

/* DIR/stability.html from the stability.json model. */
static int write_html(const char *dir, const cJSON *root, const stab_summary *s, int w, int h,
                      ao_error *err)
{
    char path[1400], tmp[1500];
    snprintf(path, sizeof path, "%s/stability.html", dir);
    const cJSON *cases = cJSON_GetObjectItemCaseSensitive(root, "cases");
    FILE *f = fs_open_temp(path, tmp, sizeof tmp, err);
    if (!f)
        return -1;
    {
        fprintf(f, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                   "<title>ssaoval stability</title><style>body{font-family:sans-serif;"
                   "max-width:1400px;margin:1em auto;padding:0 1em}table{border-collapse:"
                   "collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;"
                   "font-size:90%%}img{image-rendering:pixelated;width:320px;border:1px solid "
                   "#ccc}.bad{background:#fbb}</style></head><body>\n");
        fprintf(f, "<h1>Stiff and extreme cases</h1>\n<p>%dx%d; every case's reference and "
                   "SSAO in %d variants (depth formats and normals; the remedies bias_depth: "
                   "bias + %g x view depth, normal_offset: the kernel's origin %g x radius "
                   "along the normal; HBAO and GTAO at their defaults). Non-finite values over every channel of every "
                   "output: <b>%ld</b>. Reference invariance failures: <b>%d</b>. Data: "
                   "<a href=\"stability.json\">stability.json</a>, images and EXRs in "
                   "stability/.</p>\n", w, h, NVARIANTS, STAB_BIAS_DEPTH, STAB_NORMAL_OFFSET,
                s->nonfinite, s->invariance_failures);
        fprintf(f, "<table><tr><th>case</th><th>what</th>");
        for (int vi = 0; vi < NVARIANTS; vi++)
            fprintf(f, "<th>%s rmse</th><th>%s false occl.</th>", variant_at(vi).name,
                    variant_at(vi).name);
        fprintf(f, "<th>halo px (f32)</th><th>reference invariance</th><th>NaN/inf</th></tr>\n");
        for (const cJSON *cj = cases->child; cj; cj = cj->next) {
            const cJSON *vars = cJSON_GetObjectItemCaseSensitive(cj, "variants");
            fprintf(f, "<tr><td><a href=\"#%s\">%s</a></td><td>%s</td>",
                    cJSON_GetObjectItemCaseSensitive(cj, "case")->valuestring,
                    cJSON_GetObjectItemCaseSensitive(cj, "case")->valuestring,
                    cJSON_GetObjectItemCaseSensitive(cj, "what")->valuestring);
            long bad = (long)cJSON_GetObjectItemCaseSensitive(cj, "reference_nonfinite")->valuedouble;
            double halo = NAN;
            for (const cJSON *vj = vars ? vars->child : NULL; vj; vj = vj->next) {
                const cJSON *r = cJSON_GetObjectItemCaseSensitive(vj, "rmse");
                const cJSON *fo = cJSON_GetObjectItemCaseSensitive(vj, "false_occlusion");
                number_cell(f, r, "%.4f");
                number_cell(f, fo, "%.4f");
                bad += (long)cJSON_GetObjectItemCaseSensitive(vj, "nonfinite")->valuedouble;
                const cJSON *hw = cJSON_GetObjectItemCaseSensitive(vj, "halo_width_px");
                if (vj == vars->child && cJSON_IsNumber(hw))
                    halo = hw->valuedouble;
            }
            const cJSON *inv = cJSON_GetObjectItemCaseSensitive(cj, "reference_invariance");
            fprintf(f, isfinite(halo) ? "<td>%.2f</td>" : "<td></td>", halo);
            if (inv)
                fprintf(f, "<td class=\"%s\">%s: %.2f%% beyond 4 se</td>",
                        cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(inv, "holds")) ? "" : "bad",
                        cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(inv, "holds")) ? "holds" : "BREAKS",
                        100 * cJSON_GetObjectItemCaseSensitive(inv, "fraction_beyond_4se")->valuedouble);
            else
                fputs("<td></td>", f);
            fprintf(f, "<td class=\"%s\">%ld</td></tr>\n", bad ? "bad" : "", bad);
        }
        fputs("</table>\n", f);
        for (const cJSON *cj = cases->child; cj; cj = cj->next) {
            const char *name = cJSON_GetObjectItemCaseSensitive(cj, "case")->valuestring;
            const cJSON *wv = cJSON_GetObjectItemCaseSensitive(cj, "worst_variant");
            fprintf(f, "<h2 id=\"%s\">%s</h2><p>%s; worst variant: %s</p>\n", name, name,
                    cJSON_GetObjectItemCaseSensitive(cj, "what")->valuestring,
                    cJSON_IsString(wv) ? wv->valuestring : "-");
            fprintf(f, "<a href=\"stability/%s-ref.exr\"><img src=\"stability/%s-ref.png\" "
                       "alt=\"reference\"></a>", name, name);
            if (cJSON_IsString(wv))
                fprintf(f, "<a href=\"stability/%s-%s.exr\"><img src=\"stability/%s-worst-ssao.png\" "
                           "alt=\"worst SSAO\"></a><img src=\"stability/%s-worst-heat.png\" "
                           "alt=\"signed error\">", name, wv->valuestring, name, name);
            const cJSON *edges = cJSON_GetObjectItemCaseSensitive(cj, "distance_bin_edges");
            if (edges) {
                fputs("<table><tr><th>mean 1 - AO by view depth</th>", f);
                for (int k = 0; k + 1 < cJSON_GetArraySize(edges); k++)
                    fprintf(f, "<th>%.3g..%.3g</th>", cJSON_GetArrayItem(edges, k)->valuedouble,
                            cJSON_GetArrayItem(edges, k + 1)->valuedouble);
                fputs("</tr><tr><td>reference</td>", f);
                const cJSON *rb = cJSON_GetObjectItemCaseSensitive(cj, "reference_false_occlusion_by_distance");
                for (const cJSON *b = rb ? rb->child : NULL; b; b = b->next)
                    number_cell(f, b, "%.4f");
                fputs("</tr>", f);
                for (const cJSON *vj = cJSON_GetObjectItemCaseSensitive(cj, "variants")->child; vj; vj = vj->next) {
                    fprintf(f, "<tr><td>%s</td>", cJSON_GetObjectItemCaseSensitive(vj, "variant")->valuestring);
                    const cJSON *vb = cJSON_GetObjectItemCaseSensitive(vj, "false_occlusion_by_distance");
                    for (const cJSON *b = vb ? vb->child : NULL; b; b = b->next)
                        number_cell(f, b, "%.4f");
                    fputs("</tr>", f);
                }
                fputs("</table>\n", f);
            }
        }
        fputs("</body></html>\n", f);
    }
    return fs_close_commit(f, tmp, path, err);
}

/* A case's scene (scaled as the case says) and camera (its far plane moved
 * for a near/far ratio), and its AO radius. */
static scene *case_scene(const stab_case *c, const stab_desc *d, int w, int h, camera *cam,
                         double *radius, ao_error *err)
{
    char path[1400];
    snprintf(path, sizeof path, "%s/%s.gltf", d->scenes_dir, c->scene);
    scene *sc = scene_load(path, NULL, err);
    if (!sc)
        return NULL;
    if (c->scale > 0)
        scale_scene(sc, c->scale);
    scene_camera_desc cd = {.width = w, .height = h};
    /* A near/far ratio keeps the camera's near plane and moves the far
     * one: moving the near plane out instead clipped the grazing plane
     * down to nothing at 1e2 (no valid pixel: a case that measured
     * nothing). */
    int rc = scene_make_camera(sc, &cd, cam, NULL, err);
    if (rc == 0 && c->far_over_near > 0) {
        cd.znear = cam->znear, cd.zfar = cam->znear * c->far_over_near;
        rc = scene_make_camera(sc, &cd, cam, NULL, err);
    }
    if (rc != 0) {
        scene_destroy(sc);
        return NULL;
    }
    *radius = (sc->defaults.has_ao_radius ? sc->defaults.ao_radius
                                          : ssao_desc_resolve((ssao_desc){0}).radius) *
              (c->radius_scale > 0 ? c->radius_scale : 1.0);
    return sc;
}

/* The reference's own figures into cj: non-finite values, and for the open
 * cases its darkening by view depth over [*dlo, *dhi] (the surface's range,
 * set here for the variants' bins too). */
static long reference_figures(const stab_case *c, const image *ref, cJSON *cj, double *dlo,
                              double *dhi)
{
    long bad = count_nonfinite(ref);
    cJSON_AddNumberToObject(cj, "reference_nonfinite", (double)bad);
    const float *rao = image_channel(ref, "ao");
    const float *rmask = image_channel(ref, "mask"), *rdepth = image_channel(ref, "depth");
    size_t np = (size_t)ref->width * ref->height;
    *dlo = INFINITY, *dhi = 0;
    for (size_t i = 0; i < np; i++)
        if (rmask[i] > 0.5f && rdepth[i] > 0)
            *dlo = fmin(*dlo, rdepth[i]), *dhi = fmax(*dhi, rdepth[i]);
    if (c->open) {
        double bins[DIST_BINS];
        by_distance(rao, rdepth, rmask, np, *dlo, *dhi, bins);
        cJSON *b = cJSON_AddArrayToObject(cj, "reference_false_occlusion_by_distance");
        for (int k = 0; k < DIST_BINS; k++)
            cJSON_AddItemToArray(b, isfinite(bins[k]) ? cJSON_CreateNumber(bins[k]) : cJSON_CreateNull());
        cJSON *edges = cJSON_AddArrayToObject(cj, "distance_bin_edges");
        for (int k = 0; k <= DIST_BINS && *dhi > *dlo; k++)
            cJSON_AddItemToArray(edges, cJSON_CreateNumber(*dlo * pow(*dhi / *dlo, (double)k / DIST_BINS)));
    }
    return bad;
}

/* The SSAO desc of a case in a variant. */
static ssao_desc variant_desc(const stab_case *c, const variant *v, const stab_desc *d,
                              double radius)
{
    /* The design's depth bias is in world units, unscaled unless the case
     * scales it with the scene. */
    double bias = ssao_desc_get(&(ssao_desc){0}, "bias", 0) *
                  (c->scale_bias && c->scale > 0 ? c->scale : 1.0);
    ssao_desc sd = {.radius = radius, .noise_size = c->noise, .blur_size = c->blur,
                    .depth_format = v->depth, .reversed_z = v->reversed,
                    .normal_method = v->normals, .seed = 1, .repeat = 1, .gl = d->gl,
                    .gpu = d->gpu, .method = v->method, .bias_depth = v->bias_depth,
                    .normal_offset = v->normal_offset};
    if (v->method == SSAO_METHOD_SSAO) { /* the others keep their own defaults */
        if (c->kernel)
            ssao_desc_set(&sd, "kernel", c->kernel);
        ssao_desc_set(&sd, "bias", bias);
        ssao_desc_set(&sd, "range_check", c->range);
    }
    return sd;
}

/* The worst variant's images beside the reference's: its AO and the signed
 * error, for the page. */
static int worst_images(const char *sub, const stab_case *c, const image *ref, int worst_v,
                        double worst, ao_error *err)
{
    char path[1400];
    snprintf(path, sizeof path, "%s/%s-%s.exr", sub, c->name, variant_at(worst_v).name);
    image *img = image_read(path, err);
    int rc = img ? 0 : -1;
    snprintf(path, sizeof path, "%s/%s-worst-ssao.png", sub, c->name);
    rc = rc ? rc : write_png(img, "ao", path, err);
    snprintf(path, sizeof path, "%s/%s-ref.png", sub, c->name);
    rc = rc ? rc : write_png(ref, "ao", path, err);
    if (rc == 0) {
        metric_images in = metric_images_of(img, NULL, ref, NULL);
        snprintf(path, sizeof path, "%s/%s-worst-heat.png", sub, c->name);
        rc = metric_write_heatmap(&in, fmax(worst * 3, 0.05), path, err);
    }
    image_destroy(img);
    return rc;
}

int stab_run(const char *dir, const stab_desc *d, stab_summary *sum, ao_error *err)
{
    int w = d->width > 0 ? d->width : 160, h = d->height > 0 ? d->height : 90;
    char path[1400], sub[1400];
    /* Every case's scene must be there before anything is created. */
    for (int ci = 0; ci < NCASES; ci++) {
        snprintf(path, sizeof path, "%s/%s.gltf", d->scenes_dir, CASES[ci].scene);
        if (!fs_exists(path)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: no such scene (case %s; --scenes names the "
                         "folder of the bundled scenes)", path, CASES[ci].name);
            return -1;
        }
    }
    snprintf(sub, sizeof sub, "%s/stability", dir);
    if (fs_mkdirs(sub, err) != 0)
        return -1;
    stab_summary s = {0};
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "width", w);
    cJSON_AddNumberToObject(root, "height", h);
    cJSON *cases = cJSON_AddArrayToObject(root, "cases");
    image *refs[NCASES] = {0};
    image *f32_ssao[NCASES] = {0};
    progress *prog = d->progress ? progress_begin("stability", (uint64_t)NCASES) : NULL;
    int rc = 0;
    for (int ci = 0; ci < NCASES && rc == 0; ci++) {
        const stab_case *c = &CASES[ci];
        camera cam;
        double radius = 0;
        scene *sc = case_scene(c, d, w, h, &cam, &radius, err);
        rtao_scene *rs = sc ? rtao_scene_create(sc, 0, err) : NULL;
        rtao_desc rd = {.radii = {radius}, .radius_count = 1,
                        .spp = d->ref_spp > 0 ? d->ref_spp : 256, .seed = 7};
        rtao_stats st;
        image *ref = rs ? rtao_render(rs, &cam, &rd, &st, err) : NULL;
        rtao_scene_destroy(rs);
        if (!ref) {
            scene_destroy(sc);
            rc = -1;
            break;
        }
        refs[ci] = ref;
        s.cases++;
        cJSON *cj = cJSON_CreateObject();
        cJSON_AddItemToArray(cases, cj);
        cJSON_AddStringToObject(cj, "case", c->name);
        cJSON_AddStringToObject(cj, "scene", c->scene);
        cJSON_AddStringToObject(cj, "what", c->what);
        jsonout_number(cj, "radius", radius);
        jsonout_number(cj, "near", cam.znear);
        jsonout_number(cj, "far", cam.zfar);
        double dlo, dhi;
        s.nonfinite += reference_figures(c, ref, cj, &dlo, &dhi);
        snprintf(path, sizeof path, "%s/%s-ref.exr", sub, c->name);
        rc = image_write_exr(ref, path, err);
        int same = case_index(c->same_as);
        if (same >= 0 && same < ci && refs[same])
            s.invariance_failures += !check_invariance(refs[same], ref, CASES[same].name, cj);
        cJSON *vars = cJSON_AddArrayToObject(cj, "variants");
        double worst = -1;
        int worst_v = 0;
        for (int vi = 0; vi < NVARIANTS && rc == 0; vi++) {
            const variant vv = variant_at(vi), *v = &vv;
            ssao_desc sd = variant_desc(c, v, d, radius);
            ssao_renderer *r = ssao_renderer_create(sc, &cam, &sd, err);
            image *img = r ? ssao_renderer_render(r, err) : NULL;
            ssao_renderer_destroy(r);
            if (!img) {
                rc = -1;
                break;
            }
            s.renders++;
            cJSON *vj = cJSON_CreateObject();
            cJSON_AddItemToArray(vars, vj);
            cJSON_AddStringToObject(vj, "variant", v->name);
            long bad = count_nonfinite(img);
            s.nonfinite += bad;
            cJSON_AddNumberToObject(vj, "nonfinite", (double)bad);
            double rmse = measure_variant(c, img, ref, same >= 0 && same < ci && vi == 0 ? f32_ssao[same] : NULL,
                                          dlo, dhi, vj);
            if (isfinite(rmse) && rmse > worst)
                worst = rmse, worst_v = vi;
            snprintf(path, sizeof path, "%s/%s-%s.exr", sub, c->name, v->name);
            rc = image_write_exr(img, path, err);
            if (vi == 0)
                f32_ssao[ci] = img;
            else
                image_destroy(img);
        }
        if (rc == 0 && worst >= 0) {
            cJSON_AddStringToObject(cj, "worst_variant", variant_at(worst_v).name);
            rc = worst_images(sub, c, ref, worst_v, worst, err);
        }
        scene_destroy(sc);
        progress_add(prog, 1, 0);
    }
    progress_end(prog);
    for (int ci = 0; ci < NCASES; ci++)
        image_destroy(refs[ci]), image_destroy(f32_ssao[ci]);
    cJSON_AddNumberToObject(root, "renders", s.renders);
    cJSON_AddNumberToObject(root, "nonfinite", (double)s.nonfinite);
    cJSON_AddNumberToObject(root, "invariance_failures", s.invariance_failures);
    snprintf(path, sizeof path, "%s/stability.json", dir);
    if (rc == 0)
        rc = jsonout_write(root, path, err);

    if (rc == 0)
        rc = write_html(dir, root, &s, w, h, err);
    cJSON_Delete(root);
    if (sum)
        *sum = s;
    return rc;
}
