/* metric_motion: the test's change between two frames against the truth's
 * (metric_motion.h). */
#include "metric_motion.h"

#include <math.h>
#include <stdlib.h>

#include "metric.h"

/* A bilinear weight this close to 0 or 1 is snapped: the same camera twice
 * projects a pixel's centre back onto itself up to rounding, and a still
 * camera must read a change of exactly 0. */
#define SNAP 1e-6

static int surface(const metric_frame *f, size_t i)
{
    return (!f->mask || f->mask[i] > 0.5f) && (!f->test_mask || f->test_mask[i] > 0.5f) && isfinite(f->depth[i]) &&
           f->depth[i] > 0 && isfinite(f->test[i]) && isfinite(f->ref[i]);
}

int metric_change_between(const metric_frame *a, const metric_frame *b, metric_change *out, ao_error *err)
{
    *out = (metric_change){.change = NAN, .raw = NAN, .truth_noise = NAN, .truth_change = NAN, .test_change = NAN};
    int w = b->cam->width, h = b->cam->height;
    if (a->cam->width != w || a->cam->height != h) {
        ao_error_set(err, AO_ERR_INPUT, "frames of %dx%d and %dx%d: a change needs one size", a->cam->width,
                     a->cam->height, w, h);
        return -1;
    }
    if (!a->test || !a->ref || !a->depth || !b->test || !b->ref || !b->depth) {
        ao_error_set(err, AO_ERR_INPUT, "a frame lacks its AO, its reference or the reference's depth");
        return -1;
    }
    size_t n = (size_t)w * h;
    unsigned char *edge = malloc(n);
    if (!edge) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    /* Where b's own pixels straddle two surfaces, the point is neither. */
    metric_edge_map(b->depth, b->mask, w, h, 0, edge);
    /* One truth twice: its noise is in both terms and cancels. */
    int same_truth = a->truth_samples && a->truth_samples == b->truth_samples;
    double e2 = 0, t2 = 0, a2 = 0, var = 0;
    long count = 0, rejected = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            if (edge[i] || !surface(b, i))
                continue;
            /* The surface point pixel (x, y) of b shows, into a. */
            double org[3], dir[3], p[3], px, py, za;
            camera_ray(b->cam, x + 0.5, y + 0.5, org, dir);
            double along = dir[0] * b->cam->forward[0] + dir[1] * b->cam->forward[1] + dir[2] * b->cam->forward[2];
            for (int k = 0; k < 3; k++)
                p[k] = org[k] + dir[k] * (b->depth[i] / along);
            if (!camera_project(a->cam, p, &px, &py, &za))
                continue;
            double fx = px - 0.5, fy = py - 0.5;
            double x0 = floor(fx), y0 = floor(fy), tx = fx - x0, ty = fy - y0;
            if (tx > 1 - SNAP)
                x0 += 1, tx = 0;
            if (ty > 1 - SNAP)
                y0 += 1, ty = 0;
            tx = tx < SNAP ? 0 : tx, ty = ty < SNAP ? 0 : ty;
            double wts[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
            double ta = 0, ra = 0, va = 0;
            int ok = 1;
            for (int c = 0; c < 4 && ok; c++) {
                if (wts[c] == 0)
                    continue;
                double cx = x0 + (c & 1), cy = y0 + (c >> 1);
                if (cx < 0 || cy < 0 || cx >= w || cy >= h) {
                    ok = 0;
                    break;
                }
                size_t j = (size_t)cy * w + (size_t)cx;
                /* The point is what a shows there: surface at its depth. */
                ok = surface(a, j) && fabs(a->depth[j] - za) <= METRIC_MOTION_DEPTH_TOL * za;
                ta += wts[c] * a->test[j], ra += wts[c] * a->ref[j];
                if (a->ref_stderr)
                    va += wts[c] * wts[c] * (double)a->ref_stderr[j] * a->ref_stderr[j];
            }
            if (!ok)
                continue;
            double dt = (double)b->test[i] - ta, dr = (double)b->ref[i] - ra, e = dt - dr;
            double v = same_truth ? 0 : va + (b->ref_stderr ? (double)b->ref_stderr[i] * b->ref_stderr[i] : 0);
            /* The truth says whether this point can be compared: where it
             * changes by more than its noise allows (3 standard errors)
             * plus what no one sees (half an 8-bit level), the bilinear
             * sample straddles AO that varies within a pixel (a crease, a
             * contact line, a rim at this resolution), and the test's
             * change there would be the interpolation's, not its own. */
            if (fabs(dr) > METRIC_MOTION_TRUTH_SIGMAS * sqrt(v) + METRIC_MOTION_FLOOR) {
                rejected++;
                continue;
            }
            e2 += e * e, t2 += dr * dr, a2 += dt * dt, var += v;
            count++;
        }
    free(edge);
    out->pixels = count;
    out->truth_rejected = rejected;
    if (count > 0) {
        out->raw = sqrt(e2 / count);
        out->truth_noise = sqrt(var / count);
        out->change = sqrt(fmax(0, e2 / count - var / count));
        out->resolved = !(var > METRIC_MOTION_MAX_NOISE_SHARE * e2);
        out->truth_change = sqrt(t2 / count);
        out->test_change = sqrt(a2 / count);
    }
    return 0;
}

void metric_change_add(metric_change_sum *s, const metric_change *c, int from)
{
    if (s->used == 0 && s->counted == 0 && s->rejected == 0)
        s->worst = -1, s->worst_from = -1;
    s->counted += c->pixels, s->rejected += c->truth_rejected;
    if (c->pixels <= 0)
        return;
    s->s2 += c->change * c->change, s->tn2 += c->truth_noise * c->truth_noise;
    s->r2 += c->raw * c->raw;
    s->tc2 += c->truth_change * c->truth_change;
    s->used++;
    if (c->change > s->worst)
        s->worst = c->change, s->worst_from = from;
}

metric_path_change metric_change_total(const metric_change_sum *s)
{
    metric_path_change t = {NAN, NAN, -1, NAN, NAN, NAN, 0};
    if (s->counted + s->rejected > 0)
        t.truth_rejected = (double)s->rejected / (double)(s->counted + s->rejected);
    if (s->used == 0)
        return t;
    t.truth_noise = sqrt(s->tn2 / s->used);
    t.truth_excess = sqrt(fmax(0, s->tc2 - s->tn2) / s->used);
    t.resolved = !(s->tn2 > METRIC_MOTION_MAX_NOISE_SHARE * s->r2);
    if (!t.resolved)
        return t; /* not measured at this truth's noise: never a 0 */
    t.value = sqrt(s->s2 / s->used);
    t.worst = s->worst, t.worst_from = s->worst_from;
    return t;
}

unsigned char *metric_motion_gif_frame(const metric_frame *f, int w, int h)
{
    unsigned char *rgb = malloc((size_t)w * 3 * h * 3);
    if (!rgb)
        return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            int surf = !f->mask || f->mask[i] > 0.5f;
            float t = f->test[i], r = f->ref[i];
            unsigned char px[3][3];
            for (int c = 0; c < 3; c++) {
                px[0][c] = (unsigned char)(255 * fminf(1, fmaxf(0, t)) + 0.5f);
                px[1][c] = (unsigned char)(255 * fminf(1, fmaxf(0, r)) + 0.5f);
            }
            metric_diverging_rgb(((double)t - r) / 0.25, px[2]);
            for (int k = 0; k < 3; k++)
                for (int c = 0; c < 3; c++)
                    rgb[((size_t)y * 3 * w + (size_t)k * w + x) * 3 + c] = surf ? px[k][c] : 48;
        }
    return rgb;
}
