/* view_finder: views worth measuring AO in, proposed for a scene
 * (scenes/README.md, "Views"): eyes in free space inside it at a person's
 * height (or around it, when it has no inside), looking where the
 * ray-traced AO has structure, spread apart. `ssaoval views` prints them.
 * The same seed gives the same views. */
#ifndef VIEW_FINDER_H
#define VIEW_FINDER_H

#include <stdint.h>

#include "ao_error.h"
#include "image.h"
#include "scene.h"

/* What a proposed view must see: surface on at least this fraction of its
 * pixels (as a sweep demands at least 1%, and 64 pixels). */
#define VIEWS_MIN_VALID 0.5

/* Zero means default for every field. */
typedef struct view_finder_desc {
    int n;               /* 0 -> 4 views */
    double radius;       /* the AO radius views are judged with; 0 -> the scene's, else 1% of
                          * its bounding box's diagonal */
    int width, height;   /* where the valid fraction is measured: 0 -> 224x126 */
    double yfov_deg;     /* 0 -> 60 */
    uint32_t seed;       /* the eyes' and the probes' samples */
    int sheet;           /* also a 160x90 reference image per view (found_view.sheet) */
} view_finder_desc;

typedef struct found_view {
    double from[3], at[3];     /* world coordinates: --look-from, --look-at */
    double yfov_deg;           /* --yfov: the finder's, or narrower to fill the frame with a thin object */
    double valid;              /* surface fraction at width x height */
    double structure;          /* fraction of pixels in crease or contact shadow */
    int inside;                /* an eye inside the scene (else around it) */
    double floor_gap, clearance;
    image *sheet;              /* with desc.sheet: its reference AO, 160x90 */
} found_view;

typedef struct view_finder_result {
    found_view views[64];
    int count;                 /* at most desc.n; fewer when fewer pass */
    int tried;                 /* candidate views judged */
    int passing;               /* of them, those seeing surface on VIEWS_MIN_VALID, with structure */
    int inside_eyes;           /* eyes found inside (0: the views are around the scene) */
    double radius, yfov_deg;   /* as resolved */
    int width, height;
} view_finder_result;

/* The views of s; -1 with err set (AO_ERR_INPUT when no view passes). */
int view_find(const scene *s, const view_finder_desc *d, view_finder_result *out, ao_error *err);
void view_finder_result_free(view_finder_result *r);

/* A walk through the views: from the first, each time to the nearest view
 * not yet walked to whose eye is in sight (the straight line between the
 * eyes meets no surface, so the camera walks through no wall). Sets order
 * (room for vr->count) and returns how many it reaches; -1 with err set. */
int view_walk(const scene *s, const view_finder_result *vr, int *order, ao_error *err);

#endif
