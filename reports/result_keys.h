/* result_keys: the keys of a sweep's results, in one list each: a row of
 * results.json (a point's JSON, as the runner writes it) and the file
 * itself. Code names them ROW_* and RESULTS_* (result_keys.c), so that a
 * typo is a compile error, and this list is where a reader finds them
 * (reports/README.md, "What a sweep writes"). */
#ifndef RESULT_KEYS_H
#define RESULT_KEYS_H

#define ROW_KEYS(X)                                                                           \
    X(SCENE, "scene", "the view's name")                                                      \
    X(ID, "id", "the point's id, unique in its view")                                         \
    X(CONVERGED, "converged", "a converged twin: its method's own error")                     \
    X(IS_DEFAULT, "is_default", "the design's defaults")                                      \
    X(SETTINGS, "settings", "the method's or the renderer's settings, by name")               \
    X(METRICS, "metrics", "every metric (metric.h's METRIC_FIELDS)")                          \
    X(ERROR_SPLIT, "error_split", "the error by its causes (sweep.h's SWEEP_SPLIT_FIELDS)") \
    X(MOTION, "motion", "a path view's: per-frame error, flicker, consistency, the truth's own") \
    X(TIMING, "timing", "the frame's median and quartiles, rounds, clock, passes")            \
    X(MACHINE, "machine", "cpu, cores, llvmpipe threads, GL renderer and version")            \
    X(FETCHES_PER_PIXEL, "fetches_per_pixel", "the AO's texture fetches per pixel")           \
    X(GL_RENDERER, "gl_renderer", "GL_RENDERER of the points' renderer")                      \
    X(GL_BACKEND, "gl_backend", "osmesa, or the EGL device")                                  \
    X(REFERENCE, "reference", "the reference image it was scored against")                    \
    X(SEEDS, "seeds", "its setting over its seeds: count, mean, sd, stderr (sweep_seeds.c)") \
    X(MASK, "mask", "own or reference: whose mask and depth it was scored on")                \
    X(VERSION, "version", "the ssaoval that made it")                                         \
    X(RENDERER_HASH, "renderer_hash", "a sweep's own renderer's sources, hashed")             \
    X(MADE_FOR, "made_for", "what it was made for (sweep_record.c): every join checks it")   \
    X(PROVENANCE, "provenance", "what produced it: tool, scene files, camera, shaders")

#define RESULTS_KEYS(X)                                                                       \
    X(VERSION, "version", "the ssaoval that collected them")                                  \
    X(ROWS, "rows", "one per point present")                                                  \
    X(POINTS_PLANNED, "points_planned", "the plan's points")                                  \
    X(POINTS_MISSING, "points_missing", "planned points without a row")                       \
    X(POINTS_FOREIGN, "points_foreign", "point files made for another plan, counted missing") \
    X(FIRST_FOREIGN, "first_foreign", "the first of them, and what differs")                  \
    X(REFERENCES_REFUSED, "references_refused", "views whose reference copy is not the plan's: no split") \
    X(FIRST_REFERENCE_REFUSED, "first_reference_refused", "the first of them, and what differs") \
    X(RACE, "race", "a raced sweep: its cap, rule and the renders it spent (sweep_race)")

#define RESULT_KEY_DECLARE(id, key, what) extern const char id[];
#define ROW_DECLARE(id, key, what) RESULT_KEY_DECLARE(ROW_##id, key, what)
#define RESULTS_DECLARE(id, key, what) RESULT_KEY_DECLARE(RESULTS_##id, key, what)
ROW_KEYS(ROW_DECLARE)
RESULTS_KEYS(RESULTS_DECLARE)
#undef ROW_DECLARE
#undef RESULTS_DECLARE
#undef RESULT_KEY_DECLARE

#endif
