/* Banding: false contours where the image should be smooth, in the spirit
 * of Netflix's CAMBI (Tandon et al. 2021: contrast-aware multiscale banding
 * index), adapted to float AO in [0, 1]. CAMBI counts neighbouring
 * quantised levels in a window, so a band edge counts whether it is sharp or
 * spread over a few pixels; AO is float, where a smooth ramp must not read as
 * a staircase of levels, so here a band edge is found as CAMBI's "two levels
 * side by side" in one dimension:
 * - a band edge is a rise (or fall) D over a span of 1 to 12 pixels whose
 *   every step rises with D by more than flat = |D| / (4 span), flanked by
 *   flat runs of three pixels on both sides (each step at most flat), with
 *   |D| >= 1/512 (half an 8-bit display level): a box blur of b pixels makes
 *   a step a ramp of span b, found the same; a span never bridges a plateau,
 *   so each edge is found once, at its tightest span;
 * - it is false: against a reference, the reference rises by less than
 *   3/4 |D| over the same span (a gentle slope that the bands quantise, not
 *   a rim the scene has);
 * - it is coherent: a contour is a line, so the row (or column) beside it
 *   has an edge of the same sign, within a factor of 2 of D, within 2 pixels
 *   along the scan; isolated steps (noise) do not count;
 * - its contrast is D^2 * 4 / (3 + span): a sharp edge counts fully, one
 *   blurred over 4 pixels 4/7 at that scale (a soft edge is less visible,
 *   not invisible);
 * - scanned horizontally and vertically at scales 1, 2 and 4 (box
 *   downsampling, where a blurred edge becomes sharp again; a scale under 32
 *   pixels a side is skipped: a small object's rim is all it would see);
 *   pooled per block of 16 x 16 full-size pixels as the sum of contrasts
 *   over the block's smooth pixels (5 x 5 valid), divided by their number and
 *   by the scale (an edge counts per length of contour at every scale); the
 *   worst 20% of blocks at each scale are averaged, then the scales; times
 *   1000.
 * A smooth ramp has no flat flanks and noise no coherent flat-flanked steps,
 * so neither reads as banding (metrics/README.md gives the figures). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "metric.h"

enum { MAX_SPAN = 12, FLANK = 2, REACH = 2, SCALES = 3, BLOCK = 16, MIN_SIDE = 32 };
#define MIN_STEP (1.0 / 512)
#define REF_FOLLOW 0.75f

static int cmp_desc(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x < y) - (x > y);
}

/* The band edge whose span starts at v[0] along stride s, at most max_span
 * long (the caller has checked v[-2 s] .. v[0] valid and keeps
 * v[(max_span + 2) s] inside the line): its signed rise, 0 for none, and its
 * span. Every step of a span rises with D, steeply (above the flat
 * threshold |D| / (4 span)), so the span is the edge's tightest and never
 * bridges a plateau; the span ends at the first step that does not rise. */
static inline float edge_at(const float *v, const unsigned char *ok, ptrdiff_t s, int max_span, int *span)
{
    double first = (double)v[s] - v[0];
    if (fabs(first) <= MIN_STEP / 8)
        return 0;
    /* Each flank step is at most flat, which is below every step. */
    double before = 0;
    for (int k = 1; k <= FLANK; k++) {
        double a = fabs((double)v[(1 - k) * s] - v[-k * s]);
        if (a >= fabs(first))
            return 0;
        before = a > before ? a : before;
    }
    double sign = first > 0 ? 1 : -1;
    double D = 0, steepest_low = INFINITY; /* the span's least rise */
    for (int L = 1; L <= max_span; L++) {
        double step = sign * ((double)v[L * s] - v[(L - 1) * s]);
        if (step <= 0 || !ok[L * s])
            return 0;
        D += step;
        steepest_low = step < steepest_low ? step : steepest_low;
        double flat = D / (4 * L);
        if (D < MIN_STEP || before > flat || steepest_low <= flat)
            continue;
        int after = 1;
        for (int k = 1; k <= FLANK && after; k++) {
            if (!ok[(L + k) * s])
                return 0;
            after = fabs((double)v[(L + k) * s] - v[(L + k - 1) * s]) <= flat;
        }
        if (after) {
            *span = L;
            return (float)(sign * D);
        }
    }
    return 0;
}

/* Adds c over the full-size pixels that pixel (x, y) of a scale stands for. */
static void mark(float *map, int x, int y, int scale, int fw, int fh, double c)
{
    for (int yy = y * scale; yy < (y + 1) * scale && yy < fh; yy++)
        for (int xx = x * scale; xx < (x + 1) * scale && xx < fw; xx++)
            map[(size_t)yy * fw + xx] += (float)(1000.0 * c);
}

/* One scale: the pooled index; where map is given, each counted edge's
 * contrast added to map (full size fw x fh) over the pixels it stands for,
 * and where shared is given, each edge the reference rises with too (the
 * scene's, not counted) to shared. */
static double one_scale(const float *img, const float *ref, const unsigned char *ok, const unsigned char *smooth, int w, int h,
                        int scale, float *map, float *shared, int fw, int fh)
{
    size_t n = (size_t)w * h;
    int block = BLOCK / scale, bw = (w + block - 1) / block, bh = (h + block - 1) / block;
    double *sum = calloc((size_t)bw * bh, sizeof *sum), *count = calloc((size_t)bw * bh, sizeof *count);
    float *edge = calloc(2 * n, sizeof *edge); /* [dir][pixel]: signed rise at the span's centre */
    unsigned char *span = calloc(2 * n, 1);
    double pooled = 0;
    if (!sum || !count || !edge || !span)
        goto done;
    for (int dir = 0; dir < 2; dir++) {
        ptrdiff_t s = dir ? w : 1;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                int along = dir ? y : x, len = dir ? h : w;
                if (along < FLANK || along + 1 + FLANK >= len)
                    continue;
                size_t i = (size_t)y * w + x;
                int valid = 1;
                for (int k = 0; k <= FLANK; k++)
                    valid &= ok[i - k * s];
                if (!valid)
                    continue;
                int L = 0, room = len - 1 - FLANK - along;
                float D = edge_at(img + i, ok + i, s, room < MAX_SPAN ? room : MAX_SPAN, &L);
                /* A false contour is a step where the reference is a gentle
                 * slope; where the reference rises nearly as much over the
                 * same span (a contact shadow's rim, a crease), the step is
                 * the scene's: error if drawn wrong, not banding. */
                if (!D)
                    continue;
                size_t c = i + (size_t)((L + 1) / 2) * s;
                if (ref && fabsf(ref[i + (size_t)L * s] - ref[i]) >= REF_FOLLOW * fabsf(D)) {
                    if (shared && smooth[c])
                        mark(shared, (int)(c % w), (int)(c / w), scale, fw, fh,
                             (double)D * D * 4.0 / (3 + L) / scale);
                    continue;
                }
                edge[dir * n + c] = D;
                span[dir * n + c] = (unsigned char)L;
            }
    }
    for (size_t i = 0; i < n; i++)
        if (smooth[i])
            count[(i / w / block) * bw + (i % w) / block] += 1;
    for (int dir = 0; dir < 2; dir++) {
        const float *e = edge + dir * n;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                size_t i = (size_t)y * w + x;
                float D = e[i];
                if (!D || !smooth[i])
                    continue;
                /* Coherence: the neighbouring line across the scan. */
                int coherent = 0;
                for (int side = -1; side <= 1 && !coherent; side += 2) {
                    int px = dir ? x + side : x, py = dir ? y : y + side;
                    if (px < 0 || py < 0 || px >= w || py >= h)
                        continue;
                    for (int k = -REACH; k <= REACH && !coherent; k++) {
                        int qx = dir ? px : px + k, qy = dir ? py + k : py;
                        if (qx < 0 || qy < 0 || qx >= w || qy >= h)
                            continue;
                        float o = e[(size_t)qy * w + qx];
                        coherent = o * D > 0 && fabsf(o) <= 2 * fabsf(D) && 2 * fabsf(o) >= fabsf(D);
                    }
                }
                if (!coherent)
                    continue;
                double c = (double)D * D * 4.0 / (3 + span[dir * n + i]) / scale;
                sum[(size_t)(y / block) * bw + x / block] += c;
                if (map)
                    mark(map, x, y, scale, fw, fh, c);
            }
    }
    int blocks = 0;
    for (int b = 0; b < bw * bh; b++)
        if (count[b] > 0)
            sum[blocks++] = sum[b] / count[b];
    if (blocks > 0) {
        qsort(sum, (size_t)blocks, sizeof *sum, cmp_desc);
        int top = blocks / 5 > 0 ? blocks / 5 : 1;
        for (int b = 0; b < top; b++)
            pooled += sum[b];
        pooled /= top;
    }
done:
    free(sum);
    free(count);
    free(edge);
    free(span);
    return pooled;
}

double metric_banding_map(const float *img, const float *ref, const unsigned char *valid, int w, int h, float *map,
                          float *shared)
{
    int fw = w, fh = h;
    size_t n0 = (size_t)w * h;
    float *cur = malloc(n0 * sizeof *cur), *cref = ref ? malloc(n0 * sizeof *cref) : NULL;
    unsigned char *ok = malloc(n0), *smooth = malloc(n0), *run = malloc(n0);
    double total = 0;
    int scales = 0;
    if (map)
        memset(map, 0, n0 * sizeof *map);
    if (shared)
        memset(shared, 0, n0 * sizeof *shared);
    if (!cur || !ok || !smooth || !run || (ref && !cref))
        goto done;
    memcpy(cur, img, n0 * sizeof *cur);
    if (ref)
        memcpy(cref, ref, n0 * sizeof *cref);
    memcpy(ok, valid, n0);
    /* A scale needs room for a band: flat runs, a span and the 5x5 smooth
     * test; below MIN_SIDE pixels a small object's rim is all it sees. */
    for (int s = 0, scale = 1; s < SCALES && (s == 0 || (w >= MIN_SIDE && h >= MIN_SIDE)) && w >= 8 && h >= 8;
         s++, scale *= 2) {
        /* Smooth: the whole 5x5 neighbourhood valid, as a horizontal then a
         * vertical run of five. */
        memset(smooth, 0, (size_t)w * h);
        memset(run, 0, (size_t)w * h);
        for (int y = 0; y < h; y++)
            for (int x = 2; x < w - 2; x++) {
                const unsigned char *o = ok + (size_t)y * w + x;
                run[(size_t)y * w + x] = o[-2] & o[-1] & o[0] & o[1] & o[2];
            }
        for (int y = 2; y < h - 2; y++)
            for (int x = 2; x < w - 2; x++) {
                const unsigned char *r = run + (size_t)y * w + x;
                size_t W = (size_t)w;
                smooth[(size_t)y * w + x] = r[-2 * W] & r[-W] & r[0] & r[W] & r[2 * W];
            }
        total += one_scale(cur, cref, ok, smooth, w, h, scale, map, shared, fw, fh);
        scales++;
        /* Box-downsample by 2; a coarse pixel is valid when all four are. */
        int nw = w / 2, nh = h / 2;
        for (int y = 0; y < nh; y++)
            for (int x = 0; x < nw; x++) {
                size_t a = (size_t)(2 * y) * w + 2 * x, b = a + (size_t)w;
                cur[(size_t)y * nw + x] = 0.25f * (cur[a] + cur[a + 1] + cur[b] + cur[b + 1]);
                if (cref)
                    cref[(size_t)y * nw + x] = 0.25f * (cref[a] + cref[a + 1] + cref[b] + cref[b + 1]);
                ok[(size_t)y * nw + x] = ok[a] & ok[a + 1] & ok[b] & ok[b + 1];
            }
        w = nw, h = nh;
    }
done:
    free(cur);
    free(cref);
    free(ok);
    free(smooth);
    free(run);
    return scales ? 1000.0 * total / scales : 0.0;
}

double metric_banding(const float *img, const unsigned char *valid, int w, int h)
{
    return metric_banding_map(img, NULL, valid, w, h, NULL, NULL);
}
