/* report_internal: what the report's files share (report.c: the page;
 * report_images.c: its images; report_plots.c: its plots). Not for use
 * outside reports/. */
#ifndef REPORT_INTERNAL_H
#define REPORT_INTERNAL_H

#include <cjson/cJSON.h>
#include <stdio.h>

#include "ao_error.h"
#include "image.h"
#include "report_model.h"
#include "sweep.h"

/* The blocks of a scene's .dat file, one per plot line (gnuplot's index). */
typedef enum dat_block {
    BLOCK_SETTINGS,     /* every candidate setting */
    BLOCK_FRONT,        /* the Pareto front, by time */
    BLOCK_KERNEL_FIRST, /* against kernel size: one block per noise/blur pair */
    BLOCK_KERNEL_LAST = BLOCK_KERNEL_FIRST + 3,
    BLOCK_RADIUS,       /* against radius, the design's other settings */
    BLOCK_COUNT
} dat_block;


/* ---- report_plots.c ---- */
/* DIR/report/SCENE.dat: its blocks, their lengths in blocks[]. */
int report_write_scene_data(const char *dir, const report_scene *s, int *blocks, ao_error *err);
/* The scene's plots into the gnuplot script g. */
void report_plot_scene(FILE *g, const report_scene *s, const int *blocks);
int report_run_gnuplot(const char *gnuplot, const char *folder, const char *script,
                       const char *log, ao_error *err);
/* Rows by their time (qsort over report_row pointers). */
int report_by_time(const void *a, const void *b);

/* ---- report_images.c ---- */
int report_point_images(const char *dir, const sweep_plan *p, const report_scene *s,
                        const report_row *r, ao_error *err);
int report_candidate_images(const char *dir, const sweep_plan *p, const report_scene *s,
                            ao_error *err);

/* ---- report_split.c ---- */
/* A view's error split: its sentence, the bars and their table. */
void report_split_section(FILE *f, const sweep_plan *p, const report_scene *s);
/* The three terms' maps of row r as PNGs in report/ (STEM-ID-split-TERM.png);
 * nothing when the view has no reference copy or r no twin. */
int report_split_maps(const char *dir, const sweep_plan *p, const report_scene *s,
                      const report_row *r, ao_error *err);

/* ---- report_motion.c ---- */
/* A path view's section: flicker, consistency and error along the path,
 * the least-flicker pick and its ties, the frames playing, the curves. */
void report_motion_section(FILE *f, const char *dir, const sweep_plan *p, const report_scene *s);
/* The GIFs that section plays (report/STEM-ID-motion.gif, the design
 * default's and the least flicker's), from their points' frames. */
int report_motion_images(const char *dir, const sweep_plan *p, const report_scene *s, ao_error *err);
/* A path view's columns of the all-settings table (flicker, consistency,
 * path rmse); nothing for a still view. */
void report_motion_columns(FILE *f, const report_scene *s, const report_row *r);

/* ---- report.c ---- */
/* A file path as a URL the page can link (percent-encoded). */
void report_path_url(char *out, size_t size, const char *path);

#endif
