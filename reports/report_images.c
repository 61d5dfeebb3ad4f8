/* report_images: the images a report shows: each point's AO, reference and
 * error as PNGs, and the viewer's data scripts. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "escape.h"
#include "result_keys.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "image.h"
#include "jsonout.h"
#include "metric.h"
#include "report_model.h"
#include "report_svg.h"
#include "rtao_desc.h"
#include "sweep.h"
#include "version.h"
#include "report_internal.h"

/* ---- images ------------------------------------------------------------- */

/* Floats as base64 of their little-endian bytes (what the viewer decodes
 * with atob into a Float32Array). */
static void put_base64_floats(FILE *f, const float *v, size_t n)
{
    static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const unsigned char *b = (const unsigned char *)v;
    size_t len = n * sizeof(float);
    for (size_t i = 0; i < len; i += 3) {
        unsigned x = (unsigned)b[i] << 16 | (i + 1 < len ? (unsigned)b[i + 1] << 8 : 0) |
                     (i + 2 < len ? b[i + 2] : 0);
        fputc(b64[x >> 18 & 63], f);
        fputc(b64[x >> 12 & 63], f);
        fputc(i + 1 < len ? b64[x >> 6 & 63] : '=', f);
        fputc(i + 2 < len ? b64[x & 63] : '=', f);
    }
}

/* report/NAME-ID-data.js: the point's SSAO, reference, signed error and
 * mask as floats, for the viewer (a script, so that the page works from
 * disk, where a browser fetches nothing). Masked-out pixels carry NaN. */
int report_write_viewer_data(const char *dir, const char *key, const metric_images *in,
                             ao_error *err)
{
    char path[1400], tmp[1500];
    snprintf(path, sizeof path, "%s/report/%s-data.js", dir, key);
    size_t n = (size_t)in->width * in->height;
    float *e = malloc((n ? n : 1) * sizeof *e);
    /* The key as a JSON string, through the JSON library: whatever it
     * holds stays a string. */
    cJSON *k = cJSON_CreateString(key);
    char *kj = k ? cJSON_PrintUnformatted(k) : NULL;
    cJSON_Delete(k);
    FILE *f = e && kj ? fs_open_temp(path, tmp, sizeof tmp, err) : NULL;
    if (!f) {
        if (!e || !kj)
            ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
        free(e), free(kj);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        int valid = (!in->test_mask || in->test_mask[i] > 0.5f) &&
                    (!in->ref_mask || in->ref_mask[i] > 0.5f);
        e[i] = valid ? in->test[i] - in->ref[i] : NAN;
    }
    fprintf(f, "(window.ssaovalData = window.ssaovalData || {})[%s] = {w: %d, h: %d,\n", kj,
            in->width, in->height);
    const struct { const char *name; const float *v; } layers[3] = {
        {"ssao", in->test}, {"ref", in->ref}, {"err", e}};
    for (int c = 0; c < 3; c++) {
        fprintf(f, " %s: \"", layers[c].name);
        put_base64_floats(f, layers[c].v, n);
        fputs(c < 2 ? "\",\n" : "\"};\n", f);
    }
    free(e), free(kj);
    return fs_close_commit(f, tmp, path, err);
}

/* SSAO, reference and signed error of one point, as PNGs in report/. */
int report_point_images(const char *dir, const sweep_plan *p, const report_scene *s,
                        const report_row *r, ao_error *err)
{
    char out[1400];
    image *img = sweep_point_image(dir, p, r->pt, ".exr", err);
    if (!img)
        return -1;
    image *ref = sweep_view_reference(dir, p, r->pt->scene, err);
    if (!ref) {
        image_destroy(img);
        return -1;
    }
    const char *name = s->stem;
    static const char *const ao[1] = {"ao"};
    snprintf(out, sizeof out, "%s/report/%s-%s-ssao.png", dir, name, r->pt->id);
    int rc = image_write_png(img, ao, 1, out, err);
    /* The reference channel of this point's radius. */
    char an[64], sn[64];
    rtao_channels_of(ref, r->pt->radius, an, sn);
    const char *const refch[1] = {an};
    snprintf(out, sizeof out, "%s/report/%s-%s-ref.png", dir, name, r->pt->id);
    rc = rc ? rc : image_write_png(ref, refch, 1, out, err);
    metric_images in = metric_images_of(img, NULL, ref, an);
    snprintf(out, sizeof out, "%s/report/%s-%s-heat.png", dir, name, r->pt->id);
    if (rc == 0 && (!in.test || !in.ref)) {
        ao_error_set(err, AO_ERR_INPUT, "%s/points/%s/%s: channel %s missing", dir,
                     p->scenes[r->pt->scene].name, SWEEP_REFERENCE_FILE, an);
        rc = -1;
    }
    rc = rc ? rc : metric_write_heatmap(&in, jsonout_num(cJSON_GetObjectItemCaseSensitive(r->j, "metrics"), "max_abs"), out, err);
    snprintf(out, sizeof out, "%s/report/%s-%s-band.png", dir, name, r->pt->id);
    rc = rc ? rc : metric_write_banding_map(&in, NULL, out, err);
    char key[200];
    snprintf(key, sizeof key, "%s-%s", name, r->pt->id);
    rc = rc ? rc : report_write_viewer_data(dir, key, &in, err);
    image_destroy(img);
    image_destroy(ref);
    return rc;
}

/* What the interactive plot opens: every candidate's SSAO as a PNG (the
 * sweep writes points/SCENE/ID.ao.png; for a folder swept before it did, one
 * is made in report/) and the reference at the scene's radius (report_svg.h). */
int report_candidate_images(const char *dir, const sweep_plan *p, const report_scene *s, ao_error *err)
{
    char out[1400];
    int rc = 0, have_ref = 0;
    static const char *const ao[1] = {"ao"};
    for (int i = 0; rc == 0 && i < s->n; i++) {
        const report_row *r = &s->rows[i];
        if (!report_candidate(r->pt))
            continue;
        sweep_point_path(dir, p, r->pt, ".ao.png", out, sizeof out);
        int need_png = !fs_exists(out);
        snprintf(out, sizeof out, "%s/report/%s-%s-ssao.png", dir, s->stem, r->pt->id);
        need_png &= !fs_exists(out);
        if (need_png) {
            image *img = sweep_point_image(dir, p, r->pt, ".exr", err);
            if (!img)
                return -1;
            rc = image_write_png(img, ao, 1, out, err);
            image_destroy(img);
        }
        if (rc == 0 && !have_ref) { /* the view's own copy (every row names one: checked) */
            image *ref = sweep_view_reference(dir, p, r->pt->scene, err);
            if (!ref)
                return -1;
            char an[64], sn[64];
            rtao_channels_of(ref, r->pt->radius, an, sn);
            const char *const refch[1] = {an};
            snprintf(out, sizeof out, "%s/report/%s-ref.png", dir, s->stem);
            rc = image_write_png(ref, refch, 1, out, err);
            image_destroy(ref);
            have_ref = 1;
        }
    }
    return rc;
}
