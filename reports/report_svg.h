/* report_svg: a scene's error against frame time as an interactive SVG in
 * the report page (hover: the setting and its numbers; click: its images).
 * Needs REPORT_SVG_JS once in the page, and the images report_write draws:
 * points/SCENE/ID.ao.png (or report/STEM-ID-ssao.png) for every candidate
 * and report/STEM-ref.png, the reference at the scene's radius. */
#ifndef REPORT_SVG_H
#define REPORT_SVG_H

#include <stdio.h>

#include "report_model.h"

/* Nothing for a scene of fewer than two candidates; dir and p: the sweep
 * folder and its plan (where each point's image is). */
void report_svg_plot(FILE *f, const char *dir, const sweep_plan *p, const report_scene *s);
/* The script (and its image box) every plot needs, once per page; its
 * #selftest mode drives the first plot's first point (tests/report_browser.sh). */
extern const char REPORT_SVG_JS[];

#endif
