/* The sweep runner's own account of what it did: references and converged
 * images rendered or taken from the cache, points run or skipped on
 * resume, on a toy sweep of the corner. */
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "sweep_run.h"

static sweep_run_stats run(const sweep_plan *p, const char *dir, sweep_run_desc d)
{
    sweep_run_stats st = {0};
    ao_error err = {0};
    CHECK(sweep_run(p, dir, &d, &st, &err) == 0, "sweep_run %s: %s", dir, err.msg);
    return st;
}

/* Interleaved rounds: every setting once per round, A B C then C B A, so
 * that no setting is always timed right after the same one. */
static void test_rounds(void)
{
    char seq[64] = "";
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 3; j++)
            seq[strlen(seq)] = (char)('A' + sweep_round_slot(r, j, 3));
    CHECK(strcmp(seq, "ABCCBAABC") == 0, "rounds of 3 settings: %s", seq);
    for (int n = 1; n <= 7; n++)
        for (int r = 0; r < 4; r++) {
            int seen = 0;
            for (int j = 0; j < n; j++)
                seen |= 1 << sweep_round_slot(r, j, n);
            CHECK(seen == (1 << n) - 1, "round %d of %d settings: each once", r, n);
        }
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_rounds();
    char path[512], a[512], b[512], cache[600];
    snprintf(path, sizeof path, "%s/toy.json", check_tmpdir());
    snprintf(a, sizeof a, "%s/a", check_tmpdir());
    snprintf(b, sizeof b, "%s/b", check_tmpdir());
    snprintf(cache, sizeof cache, "%s/cache", a);
    FILE *f = fopen(path, "w");
    fprintf(f, "{\"size\": [32, 18], \"scenes\": [{\"file\": \"%s/corner.gltf\"}],"
               " \"ssao\": {\"kernel\": [8, 20], \"noise\": [4], \"blur\": [4], \"repeat\": 1,"
               " \"seed\": [1, 2, 3, 4]},"
               " \"reference\": {\"stderr\": 0.05, \"max_spp\": 64}, \"converged\": {\"kernel\": 64}}",
            SSAOVAL_SCENES_DIR);
    fclose(f);
    ao_error err = {0};
    sweep_plan *p = sweep_load(path, &err);
    CHECK(p != NULL, "load: %s", err.msg);
    if (!p)
        return check_finish();
    int n = p->point_count;
    sweep_run_stats s = run(p, a, (sweep_run_desc){0});
    CHECK(s.references_rendered == 1 && s.references_cached == 0, "first run: reference %d rendered, %d cached",
          s.references_rendered, s.references_cached);
    CHECK(s.converged_rendered == 1 && s.converged_cached == 0, "first run: converged %d rendered, %d cached",
          s.converged_rendered, s.converged_cached);
    CHECK(s.points_run == n && s.points_skipped == 0 && s.points_missing == 0,
          "first run: %d of %d points run, %d missing", s.points_run, n, s.points_missing);
    s = run(p, b, (sweep_run_desc){.cache = cache});
    CHECK(s.references_rendered == 0 && s.references_cached == 1, "shared cache: reference %d rendered, %d cached",
          s.references_rendered, s.references_cached);
    CHECK(s.converged_rendered == 0 && s.converged_cached == 1, "shared cache: converged %d rendered, %d cached",
          s.converged_rendered, s.converged_cached);
    s = run(p, a, (sweep_run_desc){.resume = 1});
    CHECK(s.points_run == 0 && s.points_skipped == n && s.references_rendered == 0,
          "resume of a finished sweep: %d run, %d skipped, %d references rendered", s.points_run,
          s.points_skipped, s.references_rendered);
    s = run(p, b, (sweep_run_desc){.shard_index = 1, .shard_count = 2, .cache = cache});
    CHECK(s.points_run == (n + 1) / 2, "shard 1/2 runs %d of %d points", s.points_run, n);
    sweep_plan_destroy(p);
    return check_finish();
}
