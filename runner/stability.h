/* stability: where each renderer holds and where it breaks.
 *
 * Runs the stiff and extreme cases on the bundled scenes (transformed in
 * memory where a case needs another scale): the open plane at grazing
 * angles (all darkening is false occlusion), near/far ratios 1e2..1e6, the
 * room at 1e-4 and 1e4 scale and 1e6 from the origin, thin walls with the
 * range check on and off (halo width), sub-pixel and larger-than-screen
 * radii, kernel sizes 1 and 4096 with blur and noise off, and degenerate
 * triangles. Each case renders its reference and the SSAO in eight variants
 * (f32 depth, u24 depth, reversed-Z, nearest-neighbour normals; the design's
 * SSAO with a depth-proportional bias, and with a normal offset; HBAO;
 * GTAO), counts
 * non-finite values in every channel of every output, and writes
 * DIR/stability.json, DIR/stability.html and the images in DIR/stability/.
 */
#ifndef STABILITY_H
#define STABILITY_H

#include "ao_error.h"
#include "ssao_desc.h"

typedef struct stab_desc {
    int width, height;      /* 0 -> 160x90 */
    const char *scenes_dir; /* the bundled scenes */
    int ref_spp;            /* 0 -> 256 */
    int progress;
    ssao_gl_backend gl;     /* 0 -> OSMesa */
    int gpu;                /* EGL device; -1 = surfaceless */
} stab_desc;

typedef struct stab_summary {
    int cases, renders;
    long nonfinite;          /* over every channel of every output */
    int invariance_failures; /* reference changes beyond its noise */
} stab_summary;

int stab_run(const char *dir, const stab_desc *d, stab_summary *out, ao_error *err);

#endif
