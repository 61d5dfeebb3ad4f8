/* sweep_run: renders a sweep plan (reports/sweep.h) into a folder.
 *
 * Renders each scene's reference once for all the plan's radii (cached by
 * content hash), then every point of its shard: the SSAO image, its metrics
 * against the reference, its pass timings. Each point writes
 * DIR/points/SCENE/ID.exr and then ID.json, both atomically, so a killed
 * sweep loses at most the points in flight and --resume finishes it; then
 * sweep_collect() writes the results.
 */
#ifndef SWEEP_RUN_H
#define SWEEP_RUN_H

#include "ao_error.h"
#include "sweep.h"

typedef struct sweep_run_desc {
    int jobs;            /* 0 -> 1: points in parallel processes (timings then contend) */
    int shard_index;     /* 1-based; with shard_count */
    int shard_count;     /* 0 -> 1: this run takes points i with i % N == I - 1 */
    int resume;          /* skip points whose JSON exists */
    const char *cache;   /* NULL -> DIR/cache: references by content hash */
    const char *scenes_dir; /* the bundled scenes (the convention check's room);
                             * NULL -> SWEEP_SCENES_DIR */
    int progress;
    int dry_run;         /* sweep_dry_run: a reference not in the cache is not rendered */
    /* Where a warning goes (a view that starts inside geometry, point files
     * a resume renders again), one line each: the caller prints; NULL: none.
     * The runner itself prints nothing. */
    void (*warn)(void *ctx, const char *line);
    void *warn_ctx;
    /* Where the run's news goes (a raced sweep's rounds), one line each, to
     * warn_ctx; NULL: none. */
    void (*note)(void *ctx, const char *line);
} sweep_run_desc;

/* What a run did, for the caller to report and the tests to check. */
typedef struct sweep_run_stats {
    int points_run;           /* rendered by this run */
    int points_skipped;       /* --resume: already done */
    int points_stale;         /* --resume: files made for another plan, build or renderer
                               * source (sweep_point_record_check): rendered again */
    char stale_first[900];    /*   the first of them and what differs */
    int references_rendered, references_cached;
    int references_refused;   /* cache entries (references, converged images) whose recorded
                               * key, scene hash or pixel checksum was not theirs: rendered again */
    int converged_rendered, converged_cached;
    double reference_seconds; /* spent rendering references */
    int points_missing;       /* after collecting: planned, not done (other shards) */
} sweep_run_stats;

/* A view must see surface on at least this many pixels and this fraction
 * of them, or the sweep refuses it (exit 2) before rendering its points. */
#define SWEEP_MIN_SURFACE_PIXELS 64
#define SWEEP_MIN_SURFACE_FRACTION 0.01

/* The interleaved rounds (reports/README.md, "Timing"): the j-th setting
 * timed in round r of a batch of n, every other round reversed
 * (A B C, C B A, A B C). */
int sweep_round_slot(int round, int j, int n);

/* One sweep at a time writes DIR: a second is refused (exit 2, naming the
 * first's pid); the lock dies with its process. stats may be NULL. */
int sweep_run(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
              sweep_run_stats *stats, ao_error *err);

/* sweep --dry-run: what a run would do, printed to out, nothing written
 * and nothing rendered: the points by view and method (rendered once per
 * seed or once), the references and converged images the cache holds or
 * must render (each cache entry proved, as a run would), with --resume the
 * points done, and an estimate of the time (SWEEP_DRY_RATES). */
#include <stdio.h>
int sweep_dry_run(const sweep_plan *p, const char *dir, const sweep_run_desc *d, FILE *out,
                  ao_error *err);

/* The time estimate of a dry run, measured on the raced default sweep on
 * a 2-core machine (2026-12-25: references 66 s cold, 12 s of them the
 * walk's 24 frames; the sweep 134 s cold and 50 s warm). A view's
 * reference costs its ray-traced truth and each screen-space variant over
 * its guard band's wider frame (a variant at about twice the truth's
 * time: bench_reference --part 6 measured 1.5 to 16 times with the proof
 * of no occlusion), and a path view's every frame its own truth at the
 * path's stderr; a point, per AO sample of each timed frame. An order of
 * magnitude, not a promise: the machine and the scenes decide (per view
 * the reference's rate spans 50 times). */
#define SWEEP_DRY_REF_SECONDS_PER_MPIXEL 9.9
#define SWEEP_DRY_VARIANT_SECONDS_PER_MPIXEL 19.8
#define SWEEP_DRY_FRAME_SECONDS_PER_MPIXEL 17.7
#define SWEEP_DRY_POINT_SECONDS_PER_GSAMPLE 5.0
#define SWEEP_DRY_POINT_OVERHEAD_SECONDS 0.03
/* A raced plan's renders per setting of its first round: the default sweep
 * (2026-12-25) rendered 607 seeded points for 301 such settings. */
#define SWEEP_DRY_RACE_FACTOR 2.0

#endif
