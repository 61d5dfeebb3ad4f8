/* ssaoval motion: AO along a camera path against the truth along it: each
 * frame's error, the flicker between consecutive frames, and the view
 * consistency between frames half the path apart (metrics/README.md, "In
 * motion"). */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "meta_keys.h"
#include "metric.h"
#include "metric_motion.h"
#include "rtao.h"
#include "ssao.h"

static const char help[] =
    "usage: ssaoval motion TEST_DIR REF_DIR [--json OUT.json] [--gif OUT.gif]\n"
    "Judges AO along a camera path: TEST_DIR from `render --path` (or any renderer's frames\n"
    "named frame-NNNN.exr beside a frames.json of the same path), REF_DIR from `reference\n"
    "--path` with the same path file and size. Per frame: the error against the reference.\n"
    "Between consecutive frames: the flicker, the rms of the test's change minus the truth's\n"
    "at the same surface points (each pixel taken back to its point by the reference's\n"
    "depth, into the frame before; disocclusions and silhouettes left out), corrected for\n"
    "the reference's noise. Between frames half the path apart: the view consistency, the\n"
    "same. The truth's own change beyond its noise is printed too: it should be near 0.\n"
    "JSON keys: metrics/README.md (\"In motion\").\n"
    "  --gif OUT.gif   the frames, playing: the test's AO, the reference's and the error (test -\n"
    "                  ref: blue too dark, red too bright, full at 0.25), side by side\n";

/* A folder of frames: its index (frames.json, which its command writes
 * last) and the frame count. */
typedef struct frames_dir {
    const char *dir;
    cJSON *index;
    int frames;
    int width, height; /* its "size": every frame's */
} frames_dir;

static int read_index(frames_dir *f, ao_error *err)
{
    char p[4200];
    snprintf(p, sizeof p, "%s/frames.json", f->dir);
    if (!fs_exists(p)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: no frames.json: not a complete folder of frames (render --path "
                     "and reference --path write it last)", f->dir);
        return -1;
    }
    if (!(f->index = jsonout_read(p, FS_MAX_JSON, err)))
        return -1;
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(f->index, "frames");
    if (!cJSON_IsNumber(n) || n->valuedouble < 1 || n->valuedouble > 100000 ||
        n->valuedouble != floor(n->valuedouble) || !cJSON_GetObjectItemCaseSensitive(f->index, "path")) {
        ao_error_set(err, AO_ERR_INPUT, "%s: frames: expected a frame count and the path", p);
        return -1;
    }
    f->frames = (int)n->valuedouble;
    /* Every frame's size, each side an integer in 1..IMAGE_MAX_SIDE (as
     * --size takes it), checked before it is cast. */
    const cJSON *sz = cJSON_GetObjectItemCaseSensitive(f->index, "size");
    double w, h;
    ao_error se = {0};
    if (!cJSON_IsArray(sz) || cJSON_GetArraySize(sz) != 2 ||
        !jsonout_get_number(cJSON_GetArrayItem(sz, 0), 1, IMAGE_MAX_SIDE, 1, p, "size[0]", &w, &se) ||
        !jsonout_get_number(cJSON_GetArrayItem(sz, 1), 1, IMAGE_MAX_SIDE, 1, p, "size[1]", &h, &se)) {
        if (se.code)
            *err = se;
        else
            ao_error_set(err, AO_ERR_INPUT, "%s: size: expected [WIDTH, HEIGHT]", p);
        return -1;
    }
    f->width = (int)w, f->height = (int)h;
    return 0;
}

/* Every frame of both folders at the size their index says, from the
 * headers alone: a frame that declares another size is refused before any
 * frame is decoded (and before any GIF frame is made). */
static int check_frame_headers(const frames_dir *d, ao_error *err)
{
    for (int k = 0; k < d->frames; k++) {
        char p[4200];
        int w = 0, h = 0, c = 0;
        cli_frame_file(d->dir, k, p, sizeof p);
        if (image_read_info(p, &w, &h, &c, err) != 0)
            return -1;
        if (w != d->width || h != d->height) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %dx%d in its header, where frames.json says %dx%d", p, w, h,
                         d->width, d->height);
            return -1;
        }
    }
    return 0;
}

/* The two folders measure the same path: frame counts, the path and the
 * size, and the scene when both record it. */
static int same_run(const frames_dir *t, const frames_dir *r, ao_error *err)
{
    if (t->frames != r->frames) {
        ao_error_set(err, AO_ERR_INPUT, "%s has %d frames, %s %d: not the same path", t->dir, t->frames, r->dir,
                     r->frames);
        return -1;
    }
    static const char *const keys[] = {"path", "size", "scene_hash"};
    for (int k = 0; k < 3; k++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(t->index, keys[k]),
                    *b = cJSON_GetObjectItemCaseSensitive(r->index, keys[k]);
        if ((k < 2 || (a && b)) && !cJSON_Compare(a, b, 1)) {
            ao_error_set(err, AO_ERR_INPUT, "%s/frames.json and %s/frames.json: the %s differs", t->dir, r->dir,
                         keys[k]);
            return -1;
        }
    }
    return 0;
}

/* Frame k of both folders, checked as compare checks two images; the
 * camera from the reference's header. */
typedef struct frame_pair {
    image *t, *r;
    camera cam;
    metric_frame f;
} frame_pair;

static void pair_free(frame_pair *p)
{
    image_destroy(p->t), image_destroy(p->r);
    memset(p, 0, sizeof *p);
}

static int load_pair(const frames_dir *td, const frames_dir *rd, int k, frame_pair *p, ao_error *err)
{
    char tp[4200], rp[4200];
    cli_frame_file(td->dir, k, tp, sizeof tp);
    cli_frame_file(rd->dir, k, rp, sizeof rp);
    memset(p, 0, sizeof *p);
    if (!(p->t = image_read_sized(tp, td->width, td->height, err)) ||
        !(p->r = image_read_sized(rp, rd->width, rd->height, err)) ||
        cli_same_provenance(p->t, tp, p->r, rp, err) != 0) {
        pair_free(p);
        return -1;
    }
    if (p->t->width != p->r->width || p->t->height != p->r->height) {
        ao_error_set(err, AO_ERR_INPUT, "%s: size %dx%d differs from %s (%dx%d)", tp, p->t->width, p->t->height,
                     rp, p->r->width, p->r->height);
        pair_free(p);
        return -1;
    }
    if (camera_parse(image_get_meta(p->r, META_CAMERA), &p->cam) != 0 || p->cam.width != p->r->width ||
        p->cam.height != p->r->height) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %s: no camera of this size recorded (a reference --path frame "
                     "records it)", rp, META_CAMERA);
        pair_free(p);
        return -1;
    }
    metric_images in = metric_images_of(p->t, NULL, p->r, NULL);
    /* The reference's samples: its seed and camera (reference --path draws
     * one camera's samples once). */
    const char *seed = image_get_meta(p->r, META_SEED), *cam = image_get_meta(p->r, META_CAMERA);
    unsigned long long id = seed ? rtao_samples_id(seed, cam) : 0;
    p->f = (metric_frame){.cam = &p->cam, .test = in.test, .ref = in.ref, .ref_stderr = in.ref_stderr,
                          .depth = image_channel(p->r, "depth"), .mask = in.ref_mask, .test_mask = in.test_mask,
                          .truth_samples = seed ? id : 0};
    if (!p->f.test || !p->f.ref || !p->f.depth) {
        ao_error_set(err, AO_ERR_INPUT, "%s vs %s: each needs its ao channel, and the reference its depth", tp,
                     rp);
        pair_free(p);
        return -1;
    }
    return 0;
}

/* The change over pairs (a, a + step): each pair's, their rms and the
 * worst. Adds them to o under name. */
static int changes(const frames_dir *td, const frames_dir *rd, int step, const char *name, cJSON *o,
                   double *rms_out, double *excess_out, double *rejected_out, ao_error *err)
{
    cJSON *arr = cJSON_CreateArray();
    metric_change_sum sum = {0};
    /* Consecutive frames (step 1) read each frame once: the later of a
     * pair is the earlier of the next. */
    frame_pair p = {0}, q = {0};
    for (int a = 0; a + step < td->frames; a++) {
        if (step == 1 && a > 0) {
            p = q;
            p.f.cam = &p.cam; /* the frame's camera moved with it */
        } else if (load_pair(td, rd, a, &p, err) != 0) {
            cJSON_Delete(arr);
            return -1;
        }
        if (load_pair(td, rd, a + step, &q, err) != 0) {
            pair_free(&p);
            cJSON_Delete(arr);
            return -1;
        }
        metric_change c;
        int rc = metric_change_between(&p.f, &q.f, &c, err);
        pair_free(&p);
        if (step != 1 || rc != 0 || a + step + 1 >= td->frames)
            pair_free(&q);
        if (rc != 0) {
            cJSON_Delete(arr);
            return -1;
        }
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "from", a);
        cJSON_AddNumberToObject(e, "to", a + step);
        jsonout_number(e, "change", c.resolved ? c.change : NAN);
        jsonout_number(e, "raw", c.raw);
        jsonout_number(e, "truth_noise", c.truth_noise);
        jsonout_number(e, "truth_change", c.truth_change);
        jsonout_number(e, "test_change", c.test_change);
        cJSON_AddNumberToObject(e, "pixels", (double)c.pixels);
        cJSON_AddNumberToObject(e, "truth_rejected", (double)c.truth_rejected);
        cJSON_AddItemToArray(arr, e);
        metric_change_add(&sum, &c, a);
    }
    metric_path_change t = metric_change_total(&sum);
    cJSON *g = cJSON_AddObjectToObject(o, name);
    jsonout_number(g, "value", t.value);
    jsonout_number(g, "worst", t.worst);
    if (t.worst_from >= 0)
        cJSON_AddNumberToObject(g, "worst_from", t.worst_from);
    cJSON_AddNumberToObject(g, "step", step);
    jsonout_number(g, "truth_noise", t.truth_noise);
    /* The truth's change beyond its own noise: a view-independent truth
     * and an exact reprojection make it 0. */
    jsonout_number(g, "truth_excess", t.truth_excess);
    /* Where the truth ruled the reprojected sample out (creases, rims at
     * this resolution): the share of the pixels the reprojection found. */
    jsonout_number(g, "truth_rejected", t.truth_rejected);
    if (!t.resolved && isfinite(t.truth_noise)) {
        cJSON_AddStringToObject(g, METRIC_MOTION_NOT_MEASURED, METRIC_MOTION_NOT_MEASURED_WHY);
        fprintf(stderr, "ssaoval: motion: warning: %s not measured: the reference's noise on a frame "
                "difference (%.5f) is over half the raw change's mean square (raw %.5f); render the "
                "reference with more samples (reference --path --spp)\n", name, t.truth_noise,
                sqrt(sum.r2 / sum.used));
    }
    cJSON_AddItemToObject(g, "pairs", arr);
    *rms_out = t.value, *excess_out = t.truth_excess, *rejected_out = t.truth_rejected;
    return 0;
}

/* What the GIF's frames may hold in memory. */
#define GIF_MAX_BYTES (1024.0 * 1024 * 1024)

int cmd_motion(int argc, char **argv)
{
    static const struct option opts[] = {{"json", required_argument, 0, 'j'}, {"gif", required_argument, 0, 'g'},
                                         {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    const char *json = NULL, *gif = NULL;
    int opt;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "h", opts)) != -1) {
        switch (opt) {
        case 'j': json = optarg; break;
        case 'g': gif = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("motion");
        }
    }
    if (optind != argc - 2)
        return cli_usage_error("motion", "expected TEST_DIR and REF_DIR");
    ao_error err = {0};
    if ((json && fs_check_writable(json, &err) != 0) ||
        (gif && (fs_check_ending(gif, ".gif", "GIF", &err) != 0 || fs_check_writable(gif, &err) != 0)))
        return cli_fail(&err);
    frames_dir td = {.dir = argv[optind]}, rd = {.dir = argv[optind + 1]};
    int rc = CLI_OK;
    cJSON *o = NULL;
    double *times = NULL;
    unsigned char **gframes = NULL;
    if (read_index(&td, &err) != 0 || read_index(&rd, &err) != 0 || same_run(&td, &rd, &err) != 0)
        goto fail;
    /* The GIF's frames are held until all are made: bounded, by the size
     * the index gives every frame (checked next, before any is decoded). */
    if (gif && (double)td.frames * 9 * td.width * td.height > GIF_MAX_BYTES) {
        ao_error_set(&err, AO_ERR_INPUT, "--gif: %d frames of %dx%d would hold %.0f MiB; at most %.0f MiB (a "
                     "shorter path or a smaller size)", td.frames, td.width, td.height,
                     (double)td.frames * 9 * td.width * td.height / (1 << 20), GIF_MAX_BYTES / (1 << 20));
        goto fail;
    }
    if (check_frame_headers(&td, &err) != 0 || check_frame_headers(&rd, &err) != 0)
        goto fail;
    o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "test", td.dir);
    cJSON_AddStringToObject(o, "ref", rd.dir);
    cJSON_AddNumberToObject(o, "version", METRIC_DEFINITIONS);
    cJSON_AddNumberToObject(o, "frames", td.frames);
    /* Each frame's error, as compare measures it. */
    cJSON *per = cJSON_AddArrayToObject(o, "per_frame");
    double sum = 0, worst = -1;
    int gw = 0, gh = 0;
    times = calloc((size_t)td.frames, sizeof *times);
    gframes = gif ? calloc((size_t)td.frames, sizeof *gframes) : NULL;
    int timed = 0;
    if (!times) {
        ao_error_set(&err, AO_ERR_INTERNAL, "out of memory");
        goto fail;
    }
    int worst_at = 0;
    for (int k = 0; k < td.frames; k++) {
        frame_pair p;
        if (load_pair(&td, &rd, k, &p, &err) != 0)
            goto fail;
        metric_images in = metric_images_of(p.t, NULL, p.r, NULL);
        metric_result m;
        int bad = metric_compare(&in, NULL, &m, &err);
        const char *fs = image_get_meta(p.t, META_TIMING_FRAME_SECONDS);
        double secs = fs ? atof(fs) : NAN;
        if (gframes && !(gframes[k] = metric_motion_gif_frame(&p.f, p.t->width, p.t->height))) {
            pair_free(&p);
            ao_error_set(&err, AO_ERR_INTERNAL, "out of memory");
            goto fail;
        }
        gw = p.t->width, gh = p.t->height;
        pair_free(&p);
        if (bad)
            goto fail;
        if (m.valid_pixels == 0) {
            ao_error_set(&err, AO_ERR_INPUT, "frame %d: no valid pixel to compare", k);
            goto fail;
        }
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "frame", k);
        jsonout_number(e, "rmse", m.all.rmse);
        jsonout_number(e, "bias", m.all.bias);
        jsonout_number(e, "rmse_corrected", m.rmse_corrected);
        cJSON_AddNumberToObject(e, "valid_pixels", (double)m.valid_pixels);
        if (secs > 0) /* the renderer's own record of its frame time */
            cJSON_AddNumberToObject(e, "frame_seconds", secs), times[timed++] = secs;
        cJSON_AddItemToArray(per, e);
        sum += m.all.rmse;
        if (m.all.rmse > worst)
            worst = m.all.rmse, worst_at = k;
    }
    /* The median frame time over the frames, as the renderer timed them. */
    double median = NAN;
    if (timed > 0) {
        double q[3];
        ssao_quartiles(times, timed, q);
        median = q[1];
        jsonout_number(o, "frame_seconds", median);
    }
    cJSON *er = cJSON_AddObjectToObject(o, "error");
    jsonout_number(er, "mean_rmse", sum / td.frames);
    jsonout_number(er, "worst_rmse", worst);
    cJSON_AddNumberToObject(er, "worst_frame", worst_at);
    double flicker = NAN, fex = NAN, frej = NAN, consistency = NAN, cex = NAN, crej = NAN;
    int half = td.frames / 2;
    if (td.frames > 1 && changes(&td, &rd, 1, "flicker", o, &flicker, &fex, &frej, &err) != 0)
        goto fail;
    if (half > 1 && changes(&td, &rd, half, "consistency", o, &consistency, &cex, &crej, &err) != 0)
        goto fail;
    char b[4][32];
    printf("frames   %d%s%s\n", td.frames, timed ? ", median frame " : "",
           timed ? cli_number(b[0], 32, "%.2f ms", 1e3 * median) : "");
    printf("error    rmse mean %s  worst %s (frame %d)\n", cli_number(b[0], 32, "%.5f", sum / td.frames),
           cli_number(b[1], 32, "%.5f", worst), worst_at);
    printf("flicker  %s (consecutive frames; the truth's own change beyond its noise %s; %s of the points "
           "ruled out by the truth)\n",
           cli_number(b[2], 32, "%.5f", flicker), cli_number(b[3], 32, "%.5f", fex),
           cli_number(b[0], 32, "%.1f%%", 100 * frej));
    printf("consistency %s (frames %d apart; the truth's excess %s; %s ruled out)\n",
           cli_number(b[0], 32, "%.5f", consistency), half, cli_number(b[1], 32, "%.5f", cex),
           cli_number(b[2], 32, "%.1f%%", 100 * crej));
    /* Both outputs, or neither: the GIF's frames are made before either is
     * written, and the JSON last. */
    if (gframes && image_write_gif((const unsigned char *const *)gframes, td.frames, 3 * gw, gh, 12, gif, &err) != 0)
        goto fail;
    if (json && jsonout_write(o, json, &err) != 0)
        goto fail;
    goto done;
fail:
    rc = cli_fail(&err);
done:
    for (int k = 0; gframes && k < td.frames; k++)
        free(gframes[k]);
    free(gframes);
    free(times);
    cJSON_Delete(o);
    cJSON_Delete(td.index);
    cJSON_Delete(rd.index);
    return rc;
}
