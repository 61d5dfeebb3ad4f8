/* point_renderer: the table of what draws a point (point_renderer.h). */
#include "point_renderer.h"

#include <stdlib.h>

/* By the kind of a sweep's own renderer; 0: the built-in methods. */
static const point_renderer *const BY_KIND[] = {
    [0] = &POINT_RENDERER_METHOD,
    [SWEEP_RENDERER_SHADER] = &POINT_RENDERER_SHADER,
    [SWEEP_RENDERER_COMMAND] = &POINT_RENDERER_COMMAND,
};

const point_renderer *point_renderer_of(const sweep_plan *p, const sweep_point *q)
{
    const sweep_renderer *own = sweep_point_renderer(p, q);
    return BY_KIND[own ? own->kind : 0];
}

point_renderers *point_renderers_open(const sweep_plan *p, const scene_ctx *c, const char *dir)
{
    point_renderers *rs = calloc(1, sizeof *rs);
    if (rs)
        rs->p = p, rs->c = c, rs->dir = dir;
    return rs;
}

void point_renderers_close(point_renderers *rs)
{
    if (!rs)
        return;
    for (int i = 0; i < POINT_RENDERER_SLOTS; i++)
        ssao_renderer_destroy(rs->slot[i]);
    free(rs);
}
