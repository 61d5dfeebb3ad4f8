/* closed_forms: AO of simple geometry in closed form, for the tests of both
 * renderers (the reference's calibration, the estimators' method error). */
#ifndef CLOSED_FORMS_H
#define CLOSED_FORMS_H

#include <math.h>

/* A point at distance x from an unbounded plane perpendicular to its own
 * surface (floor beside a wall), cosine weighting: projecting the cosine
 * lobe onto the unit disk makes directions uniform on the disk; those that
 * hit the wall within R are the disk segment beyond c = x / R, of area
 * acos(c) - c sqrt(1 - c^2). AO = 1 - that / pi. Uniform weighting: the
 * horizontal component towards the wall is uniform on [-1, 1] over the
 * hemisphere (as over the sphere, Archimedes), so the blocked fraction is
 * (1 - c) / 2 and AO = (1 + c) / 2. For c >= 1 nothing is in reach: AO = 1. */
typedef struct wall_ctx {
    double R;
    int uniform;
} wall_ctx;

static inline double wall_ao(const double p[3], const double n[3], void *vctx)
{
    wall_ctx *w = vctx;
    /* Floor points see the wall at distance x, wall points the floor at y. */
    double dist = n[1] > 0.5 ? p[0] : p[1];
    if (dist < 1e-3)
        return -1; /* the crease itself */
    double c = dist / w->R;
    if (c >= 1)
        return 1.0;
    return w->uniform ? (1 + c) / 2 : 1 - (acos(c) - c * sqrt(1 - c * c)) / M_PI;
}

#endif
