/* sweep_run: a plan's points in batches (drawn, timed in interleaved
 * rounds, scored), over jobs and shards, resumed; then the results. */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <sched.h>
#include <unistd.h>

#include "external.h"
#include "point_renderer.h"
#include "fsutil.h"
#include "jsonout.h"
#include "metric.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include "sweep.h"
#include "sweep_run.h"
#include "sweep_scene.h"
#include "build_id.h"
#include "version.h"

/* Times the points of a batch in rounds of one frame each, in turn, every
 * other round in reverse (A B C C B A A B C): drift within a round and
 * other processes hit every setting alike, and no setting is always first
 * after another's (reports/README.md, "Timing"). frames[k * rounds + r]. */
int sweep_round_slot(int round, int j, int n)
{
    return round % 2 ? n - 1 - j : j;
}

static int time_rounds(const sweep_plan *p, const sweep_point *const *pts, const int *timed, int n,
                       point_renderers *rs, int rounds, ssao_frame_time *frames, ao_error *err)
{
    for (int r = 1; r < rounds; r++) /* round 0: the renders */
        for (int j = 0; j < n; j++) {
            int k = sweep_round_slot(r, j, n);
            const point_renderer *pr = point_renderer_of(p, pts[k]);
            if (!timed[k] || r >= pr->rounds(p, pts[k], rounds))
                continue;
            if (pr->time_round(rs, pts[k], &frames[(size_t)k * rounds + r], err) != 0) {
                ao_error_prefix(err, "%s: ", pts[k]->id);
                return -1;
            }
        }
    return 0;
}

/* The images a batch keeps while its rounds are timed: at most this many
 * bytes (an estimate: twelve float channels a pixel), at least one point. */
#define BATCH_BYTES ((size_t)512 << 20)

/* Runs points in batches: each batch's images are rendered, then timed in
 * interleaved rounds, then scored and written. A point's JSON is written
 * only once its time is known, so an interrupted batch is run again whole. */
static int run_batches(const sweep_plan *p, const int *todo, int n, int stride, int first,
                       const scene_ctx *c, const char *dir, progress *prog, ao_error *err)
{
    const sweep_scene *sc = &p->scenes[p->points[todo[0]].scene]; /* one scene's points */
    /* A path view's point holds every frame until it is scored. */
    int nf = c->frames > 0 ? c->frames : 1;
    size_t per = (size_t)sc->width * sc->height * 12 * sizeof(float) * (size_t)nf;
    int batch = (int)(BATCH_BYTES / (per ? per : 1));
    batch = batch < 1 ? 1 : batch > 256 ? 256 : batch;
    int rounds = p->repeat > 0 ? p->repeat : 1;
    const sweep_point **pts = malloc((size_t)batch * sizeof *pts);
    image **imgs = calloc((size_t)batch, sizeof *imgs);
    /* frames[k * nf + f]: point k's frame f (the last is imgs[k]). */
    image **frames = c->frames ? calloc((size_t)batch * nf, sizeof *frames) : NULL;
    int *timed = calloc((size_t)batch, sizeof *timed);
    ssao_frame_time *times = calloc((size_t)batch * rounds, sizeof *times);
    point_renderers *rs = point_renderers_open(p, c, dir);
    int rc = pts && imgs && timed && times && rs && (frames || !c->frames) ? 0 : -1;
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    for (int i0 = first; rc == 0 && i0 < n; i0 += batch * stride) {
        int m = 0;
        for (int i = i0; i < n && m < batch; i += stride)
            pts[m++] = &p->points[todo[i]];
        for (int k = 0; k < m && rc == 0; k++) {
            const point_renderer *pr = point_renderer_of(p, pts[k]);
            if (c->frames) {
                rc = pr->render_path(rs, pts[k], &frames[(size_t)k * nf], &timed[k],
                                     &times[(size_t)k * rounds], err);
                imgs[k] = rc == 0 ? frames[(size_t)k * nf + nf - 1] : NULL;
            } else {
                imgs[k] = pr->render(rs, pts[k], &timed[k], &times[(size_t)k * rounds], err);
                rc = imgs[k] ? 0 : -1;
            }
            if (rc)
                ao_error_prefix(err, "%s: ", pts[k]->id);
        }
        rc = rc ? rc : time_rounds(p, pts, timed, m, rs, rounds, times, err);
        int nt = 0;
        for (int k = 0; k < m; k++)
            nt += timed[k];
        char order[96];
        snprintf(order, sizeof order, "interleaved over %d settings", nt);
        for (int k = 0; k < m && rc == 0; k++) {
            const point_renderer *pr = point_renderer_of(p, pts[k]);
            if (timed[k])
                pr->record_timing(rs, pts[k], &times[(size_t)k * rounds],
                                  pr->rounds(p, pts[k], rounds), order, imgs[k]);
            if ((rc = sweep_point_finish(p, pts[k], c, imgs[k],
                                         frames ? &frames[(size_t)k * nf] : NULL, dir, err)) != 0)
                ao_error_prefix(err, "%s: ", pts[k]->id);
            progress_add(prog, 1, 0);
        }
        for (int k = 0; k < m; k++) {
            for (int f = 0; frames && f < nf; f++) {
                image *fi = frames[(size_t)k * nf + f];
                if (fi != imgs[k])
                    image_destroy(fi);
                frames[(size_t)k * nf + f] = NULL;
            }
            image_destroy(imgs[k]), imgs[k] = NULL;
        }
    }
    point_renderers_close(rs);
    free(pts), free(imgs), free(timed), free(times), free(frames);
    return rc;
}

/* Done: its JSON is there and was made for this point of this plan (the
 * same build, scene files, size, camera, reference, settings and, for a
 * renderer of the sweep's own, the same sources). Anything else is
 * rendered again, counted in *stale, the first reason in stale_why. */
static int point_done(const sweep_plan *p, const sweep_point *q, const char *dir, int *stale,
                      char *stale_why, size_t why_size)
{
    char path[1400];
    sweep_point_path(dir, p, q, ".json", path, sizeof path);
    if (!fs_exists(path))
        return 0;
    ao_error e = {0};
    cJSON *o = jsonout_read(path, FS_MAX_JSON, &e);
    char what[800] = "";
    int same = o && sweep_point_record_check(p, q, cJSON_GetObjectItemCaseSensitive(o, "made_for"),
                                             what, sizeof what) == 0;
    cJSON_Delete(o);
    if (!same && (*stale)++ == 0)
        snprintf(stale_why, why_size, "%s/%s: %s", p->scenes[q->scene].name, q->id,
                 o ? what : e.msg);
    return same;
}

/* Runs the listed points, in this process or spread over `jobs` children
 * (each takes every jobs-th point; GL lives only in the children). */
static int run_points(const sweep_plan *p, const int *todo, int n, const scene_ctx *c,
                      const char *dir, int jobs, progress *prog, ao_error *err)
{
    /* With jobs, GL is never made in this process, not even for one point:
     * llvmpipe's threads do not survive a fork, and a later sweep_run of
     * this process (a tune's next evaluation) would fork a worker that
     * waits for ever on a lock they held. */
    if (jobs <= 1) {
        int rc = run_batches(p, todo, n, 1, 0, c, dir, prog, err);
        if (rc)
            ao_error_prefix(err, "%s: ", p->scenes[p->points[todo[0]].scene].name);
        return rc;
    }
    fflush(NULL);
    pid_t kids[64], parent = getpid();
    int started = 0;
    /* A worker's error comes back through its pipe: the runner prints
     * nothing, the caller says the first. */
    int pipes[64];
    for (int w = 0; w < jobs && w < 64; w++) {
        int fd[2];
        if (pipe(fd) != 0)
            break;
        pid_t pid = fork();
        if (pid == 0) {
            close(fd[0]);
            /* A worker dies with its sweep (a kill -9 of it included): none
             * writes on, holding the folder's lock, for a parent that is gone. */
            prctl(PR_SET_PDEATHSIG, SIGKILL);
            if (getppid() != parent)
                _exit(1);
            ao_error e = {0};
            if (run_batches(p, todo, n, jobs, w, c, dir, NULL, &e) != 0) {
                ssize_t put = write(fd[1], e.msg, strlen(e.msg));
                (void)put; /* a parent that cannot read it still sees the exit status */
                _exit(e.code ? e.code : 1);
            }
            _exit(0);
        }
        close(fd[1]);
        if (pid > 0)
            pipes[started] = fd[0], kids[started++] = pid;
        else
            close(fd[0]);
    }
    int failed = 0, code = 0;
    char first[sizeof err->msg] = "";
    for (int i = 0; i < started; i++) {
        char msg[sizeof err->msg];
        size_t got = 0;
        ssize_t r;
        while (got < sizeof msg - 1 &&
               ((r = read(pipes[i], msg + got, sizeof msg - 1 - got)) > 0 || (r < 0 && errno == EINTR)))
            got += r > 0 ? (size_t)r : 0;
        msg[got] = '\0';
        close(pipes[i]);
        int status = 0;
        while (waitpid(kids[i], &status, 0) < 0 && errno == EINTR)
            ;
        int bad = !WIFEXITED(status) || WEXITSTATUS(status) != 0;
        if (bad && !failed) {
            snprintf(first, sizeof first, "%s", got ? msg : "a job died without a message");
            code = WIFEXITED(status) && WEXITSTATUS(status) ? WEXITSTATUS(status) : AO_ERR_INTERNAL;
        }
        failed |= bad;
    }
    progress_add(prog, (uint64_t)n, 0);
    if (failed || started == 0) {
        ao_error_set(err, failed ? code : AO_ERR_INTERNAL, "%s: %s",
                     p->scenes[p->points[todo[0]].scene].name,
                     failed ? first : "sweep: no job could be started");
        return -1;
    }
    return 0;
}

/* The cache a run of dir uses: --cache, else DIR/cache. */
static void cache_dir(const sweep_run_desc *d, const char *dir, char *out, size_t size)
{
    if (d->cache)
        snprintf(out, size, "%s", d->cache);
    else
        snprintf(out, size, "%s/cache", dir);
}

/* --resume into dir: its plan.json, if any, must be this plan's. */
static int resume_joinable(const sweep_plan *p, const char *dir, ao_error *err)
{
    char path[1400];
    snprintf(path, sizeof path, "%s/plan.json", dir);
    if (!fs_exists(path))
        return 0;
    ao_error perr = {0};
    sweep_plan *old = sweep_load_plan(dir, &perr);
    char what[700] = "";
    if (!old)
        snprintf(what, sizeof what, "%s", perr.msg);
    int joinable = old && sweep_plan_joinable(p, old, SWEEP_JOIN_RESUME, what, sizeof what) == 0;
    sweep_plan_destroy(old);
    if (!joinable) {
        ao_error_set(err, AO_ERR_INPUT, "%s: --resume: the folder holds another plan (%s); "
                     "use a new folder", path, what);
        return -1;
    }
    return 0;
}

static int run_locked(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
                      sweep_run_stats *stats_out, ao_error *err);

/* What a raced plan's race needs of the points not done (needed[i]),
 * given the rows of those done; *more their count. */
static int race_needed(const sweep_plan *p, const char *dir, const char *done, char *needed, int *more,
                       ao_error *err)
{
    int np = p->point_count, n = 0, rc = 0;
    cJSON **rows = calloc((size_t)np + 1, sizeof *rows);
    int *point_of = malloc(((size_t)np + 1) * sizeof *point_of);
    sweep_race_out *race = malloc(((size_t)np + 1) * sizeof *race);
    if (!rows || !point_of || !race)
        rc = -1;
    for (int i = 0; rc == 0 && i < np; i++) {
        if (!done[i])
            continue;
        char path[1400];
        sweep_point_path(dir, p, &p->points[i], ".json", path, sizeof path);
        if (!(rows[n] = jsonout_read(path, FS_MAX_JSON, err)))
            rc = -2;
        else
            point_of[n++] = i;
    }
    if (rc == 0 && sweep_race(p, point_of, (const cJSON *const *)rows, n, race) != 0)
        rc = -1;
    *more = 0;
    for (int i = 0; rc == 0 && i < np; i++) {
        needed[i] = (char)(race[i].needed && !done[i]);
        *more += needed[i];
    }
    if (rc == -1)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    for (int i = 0; rows && i < n; i++)
        cJSON_Delete(rows[i]);
    free(rows), free(point_of), free(race);
    return rc ? -1 : 0;
}

/* A view's reference work, in seconds at the dry run's rates (sweep_run.h):
 * its truth, each screen-space variant over its guard band's wider frame,
 * and a path's frames at the path's stderr. */
static double reference_estimate(const sweep_plan *p, int si)
{
    rtao_desc rd = {0};
    rd.ss = p->ref_ss;
    rtao_ss_variant vs[RTAO_SS_MAX_VARIANTS];
    int variants = p->ref_ss.on ? rtao_ss_variants(&rd, vs) : 0;
    double w = 0;
    for (int i = 0; i < variants; i++)
        w += (1 + 2 * vs[i].guard_band / 100) * (1 + 2 * vs[i].guard_band / 100);
    const sweep_scene *sc = &p->scenes[si];
    double px = (double)sc->width * sc->height;
    return px / 1e6 * (SWEEP_DRY_REF_SECONDS_PER_MPIXEL + SWEEP_DRY_VARIANT_SECONDS_PER_MPIXEL * w +
                       SWEEP_DRY_FRAME_SECONDS_PER_MPIXEL * (sc->frames > 1 ? sc->frames : 0));
}

int sweep_run(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
              sweep_run_stats *stats_out, ao_error *err)
{
    if (fs_mkdirs(dir, err) != 0)
        return -1;
    int lock = fs_lock_folder(dir, "sweep", err);
    if (lock < 0)
        return -1;
    int rc = run_locked(p, dir, d, stats_out, err);
    close(lock); /* and with it the lock */
    return rc;
}

/* Point i is this shard's (--shard I/N: i % N == I - 1). */
static int in_shard(int i, int shards, int shard)
{
    return shards <= 1 || i % shards == shard - 1;
}

/* What --jobs workers hold at once, before any work: each keeps a batch
 * of images (at least one point's, twelve float channels a pixel: the
 * estimate run_batches uses), so 64 jobs at 16384x16384 is refused here,
 * not by the kernel's OOM killer an hour in. */
static int check_jobs_memory(const sweep_plan *p, int jobs_asked, ao_error *err)
{
    int jobs = jobs_asked > 1 ? jobs_asked : 1;
    unsigned long long mem = fs_physical_memory(), worst = 0;
    for (int i = 0; i < p->scene_count; i++) {
        unsigned long long per = (unsigned long long)p->scenes[i].width * p->scenes[i].height * 12 *
                                 sizeof(float) * (unsigned long long)(p->scenes[i].frames > 0 ? p->scenes[i].frames : 1);
        unsigned long long batch = per ? BATCH_BYTES / per : 1, points = 0;
        for (int k = 0; k < p->point_count; k++)
            points += p->points[k].scene == i;
        batch = batch < 1 ? 1 : batch > 256 ? 256 : batch; /* as run_batches */
        batch = batch < points ? batch : points;
        worst = per * batch > worst ? per * batch : worst;
    }
    if (mem && jobs > 1 && worst * (unsigned long long)jobs > mem) {
        ao_error_set(err, AO_ERR_INPUT, "--jobs %d: each job holds up to %llu MiB of images at "
                     "these sizes, %llu MiB in all, more than this machine's %llu MiB: use fewer "
                     "jobs or smaller sizes", jobs, worst >> 20, (worst * (unsigned long long)jobs) >> 20,
                     mem >> 20);
        return -1;
    }
    return 0;
}

/* Every command renderer draws the bundled room first: one whose image is
 * upside down or a pixel off is refused before it costs a sweep. */
static int check_conventions(const sweep_plan *p, const sweep_run_desc *d, const char *done,
                             int shards, int shard, const char *cache, ao_error *err)
{
    for (int k = 0; k < p->renderer_count; k++) {
        int needed = 0;
        for (int i = 0; i < p->point_count && !needed; i++)
            needed = p->points[i].renderer == k + 1 && !done[i] &&
                     in_shard(i, shards, shard);
        const sweep_point own = {.renderer = k + 1};
        if (needed && point_renderer_of(p, &own)->runs_program &&
            ext_check_conventions(&p->renderers[k], d->scenes_dir ? d->scenes_dir : SWEEP_SCENES_DIR,
                                  cache, err) != 0)
            return -1;
    }
    return 0;
}

static int run_locked(const sweep_plan *p, const char *dir, const sweep_run_desc *d,
                      sweep_run_stats *stats_out, ao_error *err)
{
    sweep_run_stats st = {0}, *stats = &st;
    int shards = d->shard_count > 0 ? d->shard_count : 1, shard = d->shard_index;
    if (shards > 1 && (shard < 1 || shard > shards)) {
        ao_error_set(err, AO_ERR_INPUT, "--shard: %d/%d is not in 1..%d", shard, shards, shards);
        return -1;
    }
    if (shards > 1 && p->race) {
        ao_error_set(err, AO_ERR_INPUT, "--shard: this sweep's seeds are raced (its ssao.seed is "
                     "absent), and a race decides from every setting's rows: list the seeds to shard "
                     "it (\"seed\": [1, 2, 3, 4] is the exhaustive default)");
        return -1;
    }
    if (check_jobs_memory(p, d->jobs, err) != 0)
        return -1;
    char cache[1200], path[1400];
    cache_dir(d, dir, cache, sizeof cache);
    /* A folder holds one plan: resuming with another plan would mix
     * results. Anything that changes a number counts (size, seeds,
     * reference, scenes' files, cameras, radii, points, version). */
    if (d->resume && resume_joinable(p, dir, err) != 0)
        return -1;
    /* The default cache, OUT/cache, is a folder of ours: a link planted
     * there would receive every reference. */
    if (fs_mkdirs(dir, err) != 0 || fs_mkdirs_real(dir, cache, err) != 0)
        return -1;
    /* Points record their reference's path: absolute, so that a report
     * or a gate run from another folder finds it. */
    char abs_cache[PATH_MAX];
    if (realpath(cache, abs_cache))
        snprintf(cache, sizeof cache, "%s", abs_cache);
    if (sweep_write_plan(p, dir, err) != 0)
        return -1;
    int *todo = malloc((size_t)(p->point_count ? p->point_count : 1) * sizeof *todo);
    if (!todo) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    int total = 0;
    /* Done or not, once: reading a renderer's points' JSON is not free. */
    char *done = calloc((size_t)(p->point_count ? p->point_count : 1), 1);
    if (!done) {
        free(todo);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    for (int i = 0; i < p->point_count; i++)
        if (in_shard(i, shards, shard)) {
            if (d->resume && (done[i] = (char)point_done(p, &p->points[i], dir, &stats->points_stale,
                                                         stats->stale_first, sizeof stats->stale_first)))
                stats->points_skipped++;
            else
                total++;
        }
    if (stats->points_stale && d->warn) {
        char line[1200];
        snprintf(line, sizeof line, "--resume: %d point files were not made for this plan (the "
                 "first, %s): rendered again", stats->points_stale, stats->stale_first);
        d->warn(d->warn_ctx, line);
    }
    if (check_conventions(p, d, done, shards, shard, cache, err) != 0) {
        free(todo), free(done);
        return -1;
    }
    /* A raced plan renders in rounds: what its race needs of the points
     * done so far, until it needs nothing more (sweep_race). */
    char *needed = p->race ? calloc((size_t)p->point_count + 1, 1) : NULL;
    int rc = p->race && !needed ? -1 : 0, round = 0, refs_cached = -1;
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    if (rc == 0 && p->race && (rc = race_needed(p, dir, done, needed, &total, err)) == 0 && d->note) {
        char line[200];
        snprintf(line, sizeof line, "the seeds are raced (ssao.seed absent): round 1, %d points", total);
        d->note(d->warn_ctx, line);
    }
    progress *prog = rc == 0 && d->progress ? progress_begin("sweep", (uint64_t)(total ? total : 1)) : NULL;
next_round:;
    /* The time left is the points' measured rate over the points left, and
     * the views' opening (their references, as each view is reached) at
     * its own measured rate over the views left: the first view's
     * reference is no point's. */
    double open_seconds = 0, opened_work = 0, work_left = 0;
    for (int si = 0; si < p->scene_count; si++)
        work_left += reference_estimate(p, si);
    for (int si = 0; si < p->scene_count && rc == 0; si++) {
        int n = 0;
        double work = reference_estimate(p, si);
        work_left -= work;
        for (int i = 0; i < p->point_count; i++)
            if (p->points[i].scene == si && in_shard(i, shards, shard) && !done[i] &&
                (!needed || needed[i]))
                todo[n++] = i;
        /* The view's reference beside its points (the error split and
         * compare read it): opened again for it alone when it is missing. */
        char refcopy[1500];
        snprintf(path, sizeof path, "%s/points/%s", dir, p->scenes[si].name);
        snprintf(refcopy, sizeof refcopy, "%s/%s", path, SWEEP_REFERENCE_FILE);
        if (n == 0 && (shards > 1 || fs_exists(refcopy)))
            continue;
        if (fs_mkdirs_real(dir, path, err) != 0) {
            rc = -1;
            break;
        }
        scene_ctx c;
        double t0 = progress_now();
        rc = sweep_scene_open(p, si, cache, &c, d, stats, err);
        open_seconds += progress_now() - t0, opened_work += work;
        progress_aside(prog, progress_now() - t0, open_seconds / opened_work * work_left);
        if (rc == 0)
            rc = image_write_exr(c.ref, refcopy, err);
        /* Converged points found in the cache (counted here: with jobs they
         * are read in the children; a path view's are drawn along it). */
        for (int i = 0; rc == 0 && !c.frames && i < n; i++)
            if (p->points[todo[i]].converged) {
                char cp[1400], key[POINT_CONV_KEY_SIZE];
                image *hit = point_converged_cached(p, &p->points[todo[i]], &c, cp, sizeof cp, key,
                                                    &stats->references_refused);
                stats->converged_cached += hit != NULL;
                stats->converged_rendered += hit == NULL;
                image_destroy(hit);
            }
        stats->points_run += n;
        if (rc == 0)
            rc = run_points(p, todo, n, &c, dir, d->jobs, prog, err);
        for (int i = 0; rc == 0 && i < n; i++)
            done[todo[i]] = 1;
        sweep_scene_close(&c);
    }
    if (rc == 0 && needed) {
        int more = 0;
        rc = race_needed(p, dir, done, needed, &more, err);
        if (rc == 0 && more > 0) {
            progress_end(prog);
            if (round == 0) /* later rounds open the views again: their references were counted */
                refs_cached = stats->references_cached;
            round++;
            if (d->note) {
                char line[200];
                snprintf(line, sizeof line, "the race's round %d: %d more points", round + 1, more);
                d->note(d->warn_ctx, line);
            }
            prog = d->progress ? progress_begin("sweep", (uint64_t)more) : NULL;
            goto next_round;
        }
    }
    progress_end(prog);
    if (refs_cached >= 0)
        stats->references_cached = refs_cached;
    free(needed);
    free(todo);
    free(done);
    if (rc != 0)
        return -1;
    int missing = sweep_collect(dir, err);
    if (missing < 0)
        return -1;
    stats->points_missing = missing;
    if (stats_out)
        *stats_out = st;
    return 0;
}

/* ---- the dry run ---------------------------------------------------------- */

/* A point's AO samples per pixel, for the estimate: its method's count
 * (a shader of the sweep's own: its kernel), 16 when unknown. */
static double point_samples(const sweep_plan *p, const sweep_point *q)
{
    const sweep_renderer *own = sweep_point_renderer(p, q);
    if (own)
        return q->kernel > 0 ? q->kernel : 16;
    double n = SSAO_METHODS[q->method].samples(q->params);
    return n > 0 ? n : 16;
}

int sweep_dry_run(const sweep_plan *p, const char *dir, const sweep_run_desc *d, FILE *out,
                  ao_error *err)
{
    char cache[1200];
    cache_dir(d, dir, cache, sizeof cache);
    /* What a run would refuse, a dry run refuses alike. */
    if (d->resume && resume_joinable(p, dir, err) != 0)
        return -1;
    sweep_run_desc dd = *d;
    dd.dry_run = 1, dd.warn = NULL;
    int shards = d->shard_count > 0 ? d->shard_count : 1, shard = d->shard_index;
    int total = 0, done_total = 0, refs_cached = 0, refs_to = 0, conv_cached = 0, conv_to = 0;
    int commands = 0;
    double est_refs = 0, est_points = 0;
    int variants = 0;
    if (p->ref_ss.on) {
        rtao_desc rd = {0};
        rd.ss = p->ref_ss;
        rtao_ss_variant vs[RTAO_SS_MAX_VARIANTS];
        variants = rtao_ss_variants(&rd, vs);
    }
    /* --resume: each point's file read once (done or to render); those
     * made for another plan or build are counted, as a run warns of them. */
    char *done_at = calloc((size_t)p->point_count + 1, 1), stale_first[900] = "";
    int stale = 0;
    if (!done_at) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    fprintf(out, "plan of %s: %d points on %d views, seeds", p->source, p->point_count,
            p->scene_count);
    for (int k = 0; k < p->seed_count; k++)
        fprintf(out, "%s%u", k ? "," : " ", p->seeds[k]);
    fprintf(out, "%s\n", p->seed_count == 1 ? " (one: the seed's spread unmeasured)" : "");
    /* A raced plan: what its first round renders; the rest only as
     * verdicts need, estimated at SWEEP_DRY_RACE_FACTOR times the first
     * round's settings. */
    sweep_race_out *race = p->race ? malloc(((size_t)p->point_count + 1) * sizeof *race) : NULL;
    if (race && sweep_race(p, NULL, NULL, 0, race) != 0) {
        free(race);
        race = NULL;
    }
    if (race) {
        int first = 0;
        for (int i = 0; i < p->point_count; i++)
            first += race[i].needed;
        fprintf(out, "  the seeds are raced (ssao.seed absent; reports/README.md, \"Racing\"): the "
                     "first round renders %d of the %d points (every setting's first seed, the design "
                     "default's %d), the later ones only what a verdict still needs, up to %d seeds a "
                     "setting; the estimate below takes %.1f times the first round's settings\n",
                first, p->point_count, SWEEP_DEFAULT_SEEDS, SWEEP_RACE_CAP, SWEEP_DRY_RACE_FACTOR);
    }
    for (int si = 0; si < p->scene_count; si++) {
        const sweep_scene *sc = &p->scenes[si];
        /* Its points by method: settings, further seeds, converged twins. */
        int count[SSAO_METHOD_COUNT + SWEEP_MAX_RENDERERS][3] = {{0}};
        int mine = 0, done = 0;
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si || !in_shard(i, shards, shard))
                continue;
            int m = q->renderer ? SSAO_METHOD_COUNT + q->renderer - 1 : (int)q->method;
            count[m][q->converged ? 2 : q->first_seed ? 0 : 1]++;
            mine++;
            done_at[i] = (char)(d->resume && point_done(p, q, dir, &stale, stale_first,
                                                        sizeof stale_first));
            done += done_at[i];
        }
        if (mine == 0)
            continue;
        fprintf(out, "  %s (%dx%d): %d points", sc->name, sc->width, sc->height, mine);
        if (d->resume)
            fprintf(out, ", %d done (--resume)", done);
        fputc('\n', out);
        for (int m = 0; m < SSAO_METHOD_COUNT + p->renderer_count; m++)
            if (count[m][0] + count[m][1] + count[m][2])
                fprintf(out, "    %-10s %d settings, %d further seeds, %d converged\n",
                        m < SSAO_METHOD_COUNT ? SSAO_METHODS[m].name
                                              : p->renderers[m - SSAO_METHOD_COUNT].name,
                        count[m][0], count[m][1], count[m][2]);
        total += mine, done_total += done;
        /* Its reference and converged images: in the cache (proved) or not. */
        scene_ctx c;
        sweep_run_stats st = {0};
        if (sweep_scene_open(p, si, cache, &c, &dd, &st, err) != 0) {
            sweep_scene_close(&c);
            free(done_at);
            free(race);
            return -1;
        }
        double px = (double)sc->width * sc->height;
        int have_ref = c.ref != NULL;
        refs_cached += have_ref, refs_to += !have_ref;
        if (!have_ref) /* a path view's frames have references of their own */
            est_refs += reference_estimate(p, si);
        int cc = 0, ct = 0;
        for (int i = 0; i < p->point_count; i++) {
            const sweep_point *q = &p->points[i];
            if (q->scene != si || !in_shard(i, shards, shard) || done_at[i])
                continue;
            const point_renderer *pr = point_renderer_of(p, q);
            commands += pr->runs_program;
            image *hit = NULL;
            if (q->converged) {
                char cp[1400], key[POINT_CONV_KEY_SIZE];
                hit = point_converged_cached(p, q, &c, cp, sizeof cp, key, NULL);
                cc += hit != NULL, ct += hit == NULL;
            }
            if (!hit && !pr->runs_program && (!race || race[i].needed)) {
                /* A path view's point draws every frame, then its rounds. */
                int frames = (q->converged ? 1 : p->repeat + 1) + (sc->frames > 1 ? sc->frames - 1 : 0);
                double raced = race && !q->converged && race[i].status != SWEEP_RACE_NOT_RACED &&
                                       race[i].status != SWEEP_RACE_EVERY_SEED
                                   ? SWEEP_DRY_RACE_FACTOR : 1;
                est_points += raced * (SWEEP_DRY_POINT_OVERHEAD_SECONDS +
                                       px * point_samples(p, q) * frames / 1e9 *
                                           SWEEP_DRY_POINT_SECONDS_PER_GSAMPLE);
            }
            image_destroy(hit);
        }
        conv_cached += cc, conv_to += ct;
        fprintf(out, "    reference: %s; converged images: %d in the cache, %d to render\n",
                have_ref ? "in the cache" : "to render", cc, ct);
        sweep_scene_close(&c);
    }
    fprintf(out, "in all: %d points to render (%d done), references %d in the cache and %d to "
                 "render, converged images %d in the cache and %d to render\n",
            total - done_total, done_total, refs_cached, refs_to, conv_cached, conv_to);
    if (stale)
        fprintf(out, "--resume: %d point files were not made for this plan (the first, %s): "
                     "they would be rendered again\n", stale, stale_first);
    fprintf(out, "estimate: about %.0f s (references %.3g s: the truth and %d screen-space "
                 "variants a view, and a path's frames; points %.3g s; on a 2-core machine like the "
                 "one the rates were measured on: sweep_run.h)%s\n",
            est_refs + est_points, est_refs, variants, est_points,
            commands ? "; the commands' points are not in it (their time is theirs)" : "");
    fprintf(out, "nothing was written or rendered (--dry-run)\n");
    free(done_at);
    free(race);
    return 0;
}
