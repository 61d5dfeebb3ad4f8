/* rtao_internal: what the reference's files share (the Embree scene, the
 * one-ray cast, a hit's point) and the screen-space truth's height field.
 * Private to reference/. */
#ifndef RTAO_INTERNAL_H
#define RTAO_INTERNAL_H

#include <embree3/rtcore.h>
#include <stdint.h>

#include "rtao.h"

struct rtao_scene {
    RTCDevice device;
    RTCScene bvh;
    const scene *src;
    uint32_t *indices;  /* SSAO-enabled triangles, compacted */
    uint32_t *tri_map;  /* compacted triangle -> scene triangle */
    uint32_t triangle_count;
    char embree_error[256];
};

/* The first surface along one ray, from tnear on (primary rays, probes,
 * the depth buffer's layers). */
void rtao_first_hit(const rtao_scene *rs, const double org[3], const double dir[3], float tnear,
                    struct RTCRayHit *rh);
/* The point a hit found, from its barycentrics in double (more accurate
 * than org + t * dir). */
void rtao_hit_point(const rtao_scene *rs, const struct RTCRayHit *rh, double p[3]);
/* A scene triangle's unit normal by its winding, (b - a) x (c - a). */
void rtao_triangle_normal(const scene *s, uint32_t tri, double n[3]);

/* What a depth buffer of a view holds, as triangles Embree casts the AO rays
 * against (rtao_screen.c; reference/README.md, "The screen-space truth"). */
typedef struct rtao_heightfield {
    RTCScene bvh;
    float *pos;          /* 3 floats a vertex, one of padding at the end */
    uint32_t *idx;       /* 3 a triangle */
    uint32_t vert_count, tri_count;
    uint64_t rays;       /* camera rays its depth buffer cost */
} rtao_heightfield;

/* Builds variant v's height field for the view cam; rmax (the largest AO
 * radius) says how far behind the deepest surface a height field's solid
 * must reach. Returns 0, or -1 with err set (hf released). */
int rtao_heightfield_build(const rtao_scene *rs, const camera *cam, const rtao_ss_variant *v,
                           double rmax, rtao_heightfield *hf, ao_error *err);
void rtao_heightfield_release(rtao_heightfield *hf);

#endif
