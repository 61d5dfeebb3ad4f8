/* metric_conventions: a view read as drawn or another way
 * (metric_conventions.h). */
#include "metric_conventions.h"

#include <math.h>

const char *const METRIC_MISTAKE_TEXT[MISTAKE_COUNT] = {
    [MISTAKE_AS_IS] = "as it is",
    [MISTAKE_FLIPPED] = "upside down: its row 0 is the bottom (the suite's row 0 is the top of the image)",
    [MISTAKE_MIRRORED] = "mirrored left to right (a handedness or an x axis the other way)",
    [MISTAKE_LEFT] = "one pixel to the left (pixel centres at x, not x + 0.5?)",
    [MISTAKE_RIGHT] = "one pixel to the right (pixel centres at x, not x + 0.5?)",
    [MISTAKE_UP] = "one pixel up (pixel centres at y, not y + 0.5?)",
    [MISTAKE_DOWN] = "one pixel down (pixel centres at y, not y + 0.5?)",
    [MISTAKE_OTHER_FOV] = "drawn with yfov as the horizontal field of view (the suite's yfov is vertical)"};

const char *const METRIC_MISTAKE_KEYS[MISTAKE_COUNT] = {"as_is", "flipped", "mirrored", "left",
                                                        "right", "up", "down", "other_fov"};

/* The pixel the image would hold at (x, y) if it made mistake m and were
 * otherwise right: the reference's there. -1 when out of the image. */
static int source_pixel(metric_mistake m, int x, int y, int w, int h)
{
    switch (m) {
    case MISTAKE_FLIPPED: y = h - 1 - y; break;
    case MISTAKE_MIRRORED: x = w - 1 - x; break;
    case MISTAKE_LEFT: x = x + 1; break;
    case MISTAKE_RIGHT: x = x - 1; break;
    case MISTAKE_UP: y = y + 1; break;
    case MISTAKE_DOWN: y = y - 1; break;
    default: break;
    }
    return x < 0 || y < 0 || x >= w || y >= h ? -1 : y * w + x;
}

static float bilinear(const float *v, int w, int h, double x, double y)
{
    x = fmin(fmax(x, 0), w - 1), y = fmin(fmax(y, 0), h - 1);
    int x0 = (int)x, y0 = (int)y, x1 = x0 + 1 < w ? x0 + 1 : x0, y1 = y0 + 1 < h ? y0 + 1 : y0;
    double fx = x - x0, fy = y - y0;
    return (float)((1 - fy) * ((1 - fx) * v[y0 * w + x0] + fx * v[y0 * w + x1]) +
                   fy * ((1 - fx) * v[y1 * w + x0] + fx * v[y1 * w + x1]));
}

void metric_other_fov(const float *ao, const float *mask, int w, int h, float *ao_out,
                      float *mask_out)
{
    /* Pixel centres at (x + 0.5, y + 0.5): the frame's centre at (w/2, h/2). */
    double s = (double)h / w, cx = 0.5 * w, cy = 0.5 * h;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double sx = cx + (x + 0.5 - cx) * s - 0.5, sy = cy + (y + 0.5 - cy) * s - 0.5;
            ao_out[y * w + x] = bilinear(ao, w, h, sx, sy);
            /* Surface only where every neighbour read is: no blend of an edge. */
            mask_out[y * w + x] = bilinear(mask, w, h, sx, sy) > 0.999f ? 1.0f : 0.0f;
        }
}

/* Gradients, not values: a renderer's own error (a bias, a smooth over-
 * or under-darkening) is smooth and adds little gradient, while a crease
 * or contact line moved by a pixel, or drawn upside down, moves the
 * largest gradients of the image. */
void metric_mistake_scores(const float *img, const float *ra, const float *rm, const float *fa,
                           const float *fm, int w, int h, double score[MISTAKE_COUNT])
{
    double dot[MISTAKE_COUNT] = {0}, ee[MISTAKE_COUNT] = {0}, ii = 0;
    for (int y = 2; y < h - 2; y++)
        for (int x = 2; x < w - 2; x++) {
            /* The pixel and its four neighbours: surface under every reading. */
            int ok = 1;
            for (int dy = -1; dy <= 1 && ok; dy++)
                for (int dx = -1; dx <= 1 && ok; dx++) {
                    if (dx && dy)
                        continue;
                    int i = (y + dy) * w + x + dx;
                    ok = fm[i] > 0.5f && rm[i] > 0.5f && isfinite(img[i]);
                    for (int m = 0; ok && m < MISTAKE_COUNT; m++) {
                        int k = m == MISTAKE_OTHER_FOV ? i
                                                       : source_pixel((metric_mistake)m, x + dx, y + dy, w, h);
                        ok = k >= 0 && rm[k] > 0.5f;
                    }
                }
            if (!ok)
                continue;
            int i = y * w + x;
            double gx = img[i + 1] - img[i - 1], gy = img[i + w] - img[i - w];
            ii += gx * gx + gy * gy;
            for (int m = 0; m < MISTAKE_COUNT; m++) {
                double ex, ey;
                if (m == MISTAKE_OTHER_FOV) {
                    ex = fa[i + 1] - fa[i - 1], ey = fa[i + w] - fa[i - w];
                } else {
                    /* The expectation at (x, y) is the reference at the
                     * mistake's source pixel; its gradient by differences
                     * of the expectation itself. */
                    double xp = ra[source_pixel((metric_mistake)m, x + 1, y, w, h)];
                    double xm = ra[source_pixel((metric_mistake)m, x - 1, y, w, h)];
                    double yp = ra[source_pixel((metric_mistake)m, x, y + 1, w, h)];
                    double ym = ra[source_pixel((metric_mistake)m, x, y - 1, w, h)];
                    ex = xp - xm, ey = yp - ym;
                }
                dot[m] += gx * ex + gy * ey;
                ee[m] += ex * ex + ey * ey;
            }
        }
    for (int m = 0; m < MISTAKE_COUNT; m++)
        score[m] = ii > 0 && ee[m] > 0 ? dot[m] / sqrt(ii * ee[m]) : NAN;
}

/* The gradient fit compares readings of one image with each other; an
 * image of something else (another field of view, another direction,
 * another scene, a constant) fits none of them, and only this says so:
 * a renderer's own noise averages out under the box, its picture does
 * not. */
double metric_value_agreement(const float *img, const float *ra, const float *rm, int w, int h)
{
    double n = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (int y = 2; y < h - 2; y++)
        for (int x = 2; x < w - 2; x++) {
            if (!(rm[y * w + x] > 0.5f))
                continue;
            double a = 0, b = 0, c = 0;
            for (int dy = -2; dy <= 2; dy++)
                for (int dx = -2; dx <= 2; dx++) {
                    int i = (y + dy) * w + x + dx;
                    if (rm[i] > 0.5f && isfinite(img[i]))
                        a += img[i], b += ra[i], c++;
                }
            a /= c, b /= c;
            n++, sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b;
        }
    double va = saa - sa * sa / n, vb = sbb - sb * sb / n, cab = sab - sa * sb / n;
    return n > 1 && va > 1e-12 * n && vb > 0 ? cab / sqrt(va * vb) : NAN;
}

int metric_mistake_judge(const double score[MISTAKE_COUNT], double agreement)
{
    int best = MISTAKE_AS_IS;
    for (int m = 1; m < MISTAKE_COUNT; m++)
        if (score[m] > score[best] + (best == MISTAKE_AS_IS ? METRIC_MISTAKE_MARGIN : 0))
            best = m;
    if (!(score[best] >= METRIC_MISTAKE_FLOOR_FIT))
        return MISTAKE_COUNT; /* nothing fits: a view of something else, or NaN */
    if (best != MISTAKE_AS_IS)
        return best;
    return agreement >= METRIC_MISTAKE_FLOOR_VALUES ? -1 : MISTAKE_COUNT;
}
