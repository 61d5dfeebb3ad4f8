/* sweep_plan: the sweep file, checked and expanded into points; and the
 * plan.json a run leaves behind. */
#include <ctype.h>
#include <dirent.h>
#include <float.h>
#include <limits.h>
#include <sys/stat.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "jsonout.h"
#include "ssao_pipe.h"
#include "metric.h"
#include "rng.h"
#include "rtao_desc.h"
#include "ssao_desc.h"
#include "strlist.h"
#include "sweep.h"
#include "build_id.h"
#include "image.h"
#include "version.h"

#define MAX_VALUES 32

sweep_point sweep_method_point(ssao_method method, uint32_t seed)
{
    /* The renderer's own defaults (ssao/README.md, ssao_method.c). */
    ssao_desc d = ssao_desc_resolve((ssao_desc){.method = method});
    sweep_point pt = {.radius_scale = 1.0, .noise = d.noise_size, .blur = d.blur_size,
                      .seed = seed, .first_seed = 1, .method = method};
    for (int k = 0; k < SSAO_METHODS[method].param_count; k++)
        pt.params[k] = d.param[k];
    return pt;
}

/* The first point of a sweep's own renderer: its parameters at their
 * first values; a shader runs as the design's SSAO (its kernel, noise and
 * blur), a command draws what it draws. */
static sweep_point renderer_point(const sweep_plan *p, int ri, uint32_t seed)
{
    const sweep_renderer *r = &p->renderers[ri];
    sweep_point pt = {.radius_scale = 1.0, .noise = -1, .blur = -1, .seed = seed,
                      .first_seed = 1};
    if (r->kind == SWEEP_RENDERER_SHADER) {
        ssao_desc d = ssao_desc_resolve((ssao_desc){0});
        pt.kernel = ssao_desc_kernel(&d), pt.noise = d.noise_size, pt.blur = d.blur_size;
    }
    pt.renderer = ri + 1;
    memcpy(pt.params, r->defaults, sizeof pt.params);
    return pt;
}

const sweep_renderer *sweep_point_renderer(const sweep_plan *p, const sweep_point *q)
{
    return q->renderer > 0 && q->renderer <= p->renderer_count ? &p->renderers[q->renderer - 1]
                                                              : NULL;
}

const char *sweep_point_method(const sweep_plan *p, const sweep_point *q)
{
    const sweep_renderer *r = sweep_point_renderer(p, q);
    return r ? r->name : ssao_method_name(q->method);
}

sweep_point sweep_design_point(uint32_t seed)
{
    /* The design's SSAO: the point every sweep keeps. */
    return sweep_method_point(SSAO_METHOD_SSAO, seed);
}

ssao_desc sweep_point_desc(const sweep_point *q)
{
    ssao_desc d = {.method = q->method, .radius = q->radius, .noise_size = q->noise,
                   .blur_size = q->blur, .seed = q->seed};
    const ssao_method_info *mi = ssao_method_get(q->method);
    if (q->renderer == 0 && mi) {
        for (int k = 0; k < mi->param_count; k++)
            d.param[k] = q->params[k];
        d.param_given = (1u << mi->param_count) - 1;
    } else if (q->kernel > 0) {
        ssao_desc_set(&d, "kernel", q->kernel); /* a user shader's kernel */
    }
    return d;
}

int sweep_same_settings(const sweep_point *a, const sweep_point *b, int with_seed)
{
    return a->converged == b->converged && a->method == b->method && a->kernel == b->kernel &&
           a->radius_scale == b->radius_scale && a->noise == b->noise && a->blur == b->blur &&
           a->renderer == b->renderer && memcmp(a->params, b->params, sizeof a->params) == 0 &&
           (!with_seed || a->seed == b->seed);
}

typedef struct axis {
    const char *key;
    double v[MAX_VALUES];
    int n;
    int in_grid;
} axis;

/* A method's axes: what every method has, a user shader's kernel, then
 * the point's params[] (a built-in method's settings, by its table; a
 * renderer's own parameters). */
enum { AX_RADIUS, AX_NOISE, AX_BLUR, AX_KERNEL, AX_PARAM, AX_ALL = AX_PARAM + SWEEP_MAX_PARAMS };
/* What a plan's methods are while it is read: the built-in estimators
 * (0 .. SSAO_METHOD_COUNT - 1), then the sweep's own renderers. */
#define KM_COUNT (SSAO_METHOD_COUNT + SWEEP_MAX_RENDERERS)
_Static_assert(SSAO_METHOD_MAX_PARAMS <= SWEEP_MAX_PARAMS, "a method's settings fit params[]");

static const char *const AXIS_KEYS[AX_PARAM] = {"radius_scale", "noise", "blur", "kernel"};

/* The built-in method's table parameter of axis a, or NULL. */
static const ssao_param *method_param(int km, int a)
{
    if (km >= SSAO_METHOD_COUNT || a < AX_PARAM)
        return NULL;
    const ssao_method_info *mi = &SSAO_METHODS[km];
    return a - AX_PARAM < mi->param_count ? &mi->param[a - AX_PARAM] : NULL;
}

/* The axes of each method, in its block of the sweep file ("ssao", or
 * "hbao" and the others inside it); radius_scale is the ssao block's for all. */
static int method_has_axis(const sweep_plan *p, int km, int a)
{
    if (km >= SSAO_METHOD_COUNT) {
        const sweep_renderer *r = &p->renderers[km - SSAO_METHOD_COUNT];
        if (a >= AX_PARAM)
            return a - AX_PARAM < r->param_count;
        /* A shader may read the design's kernel and noise and be blurred;
         * a command draws what it draws. */
        return a == AX_RADIUS || r->kind == SWEEP_RENDERER_SHADER;
    }
    return a == AX_RADIUS || a == AX_NOISE || a == AX_BLUR || method_param(km, a) != NULL;
}

static const char *axis_key(const sweep_plan *p, int km, int a)
{
    if (a < AX_PARAM)
        return AXIS_KEYS[a];
    if (km >= SSAO_METHOD_COUNT)
        return p->renderers[km - SSAO_METHOD_COUNT].params[a - AX_PARAM];
    const ssao_param *mp = method_param(km, a);
    return mp ? mp->key : "";
}

static double point_value(const sweep_point *d, int a)
{
    switch (a) {
    case AX_RADIUS: return d->radius_scale;
    case AX_NOISE: return d->noise;
    case AX_BLUR: return d->blur;
    case AX_KERNEL: return d->kernel;
    default: return d->params[a - AX_PARAM];
    }
}

static sweep_point kind_point(const sweep_plan *p, int km, uint32_t seed)
{
    return km >= SSAO_METHOD_COUNT ? renderer_point(p, km - SSAO_METHOD_COUNT, seed)
                                   : sweep_method_point((ssao_method)km, seed);
}

static double design_value(const sweep_plan *p, int km, int a)
{
    sweep_point d = kind_point(p, km, 0);
    return point_value(&d, a);
}

/* One list of values: numbers, "off" for noise and blur, names for the
 * range check. `block` names where it is ("ssao", "ssao.hbao", ...). */
static void read_axis(const sweep_plan *p, const cJSON *v, int km, int a, const char *block,
                      const char *file, axis *ax, ao_error *err)
{
    char where[128];
    snprintf(where, sizeof where, "%s.%s", block, axis_key(p, km, a));
    ax->key = axis_key(p, km, a);
    if (!v) {
        ax->v[0] = design_value(p, km, a), ax->n = 1;
        return;
    }
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) < 1 || cJSON_GetArraySize(v) > MAX_VALUES) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected a list of 1 to %d values", file, where,
                     MAX_VALUES);
        return;
    }
    int i = 0;
    for (const cJSON *e = v->child; e; e = e->next, i++) {
        char w[160];
        snprintf(w, sizeof w, "%s[%d]", where, i);
        double x = 0;
        const ssao_param *mp = method_param(km, a);
        if (mp && mp->type == SSAO_PARAM_RANGE) {
            ssao_range k;
            if (!cJSON_IsString(e) || ssao_range_from_name(e->valuestring, &k) != 0) {
                ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected \"smooth\", \"hard\" or \"off\"",
                             file, w);
                continue;
            }
            x = k;
        } else if ((a == AX_NOISE || a == AX_BLUR) && cJSON_IsString(e)) {
            if (strcmp(e->valuestring, "off") != 0) {
                ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected a size or \"off\"", file, w);
                continue;
            }
            x = -1;
        } else if (mp) {
            /* The range the render flag takes (one table: ssao_method.c). */
            if (!jsonout_get_number(e, mp->min, mp->max, mp->type == SSAO_PARAM_INT, file, w, &x,
                                    err))
                continue;
        } else if (a >= AX_PARAM) {
            /* A shader's float uniform, a command's number. */
            if (!jsonout_get_number(e, -1e30, 1e30, 0, file, w, &x, err))
                continue;
        } else if (a == AX_KERNEL) {
            const ssao_param *kp = &SSAO_METHODS[SSAO_METHOD_SSAO].param[0];
            if (!jsonout_get_number(e, kp->min, kp->max, 1, file, w, &x, err))
                continue;
        } else if (a == AX_NOISE || a == AX_BLUR) {
            if (!jsonout_get_number(e, 1, 64, 1, file, w, &x, err))
                continue;
        } else if (!jsonout_get_number(e, 1e-6, 1e6, 0, file, w, &x, err)) { /* radius_scale */
            continue;
        }
        /* Ids write values as %g: two values that print alike would be one
         * id, and the second point's files would overwrite the first's. */
        int clash = -1;
        for (int k = 0; k < ax->n && clash < 0; k++) {
            char a[32], b[32];
            snprintf(a, sizeof a, "%g", ax->v[k]);
            snprintf(b, sizeof b, "%g", x);
            if (ax->v[k] != x && strcmp(a, b) == 0)
                clash = k;
        }
        if (clash >= 0) {
            ao_error_add(err, AO_ERR_INPUT, "%s: %s: %.15g and %.15g (%s[%d]) agree to 6 digits, "
                         "which is all a point's id says: give values that differ sooner", file, w,
                         x, ax->v[clash], where, clash);
            continue;
        }
        ax->v[ax->n++] = x;
    }
}

/* Does a scene declare this parameter meaningful? "" = all are. A scene's
 * "kernel" (the sample count), "bias" and "range_check" (how near samples
 * must be) stand for the other methods' counterparts too (each setting's
 * scene_alias in ssao_method.c), which it may also name itself. */
static int scene_sweeps(const sweep_scene *d, int km, int a, const char *key)
{
    if (strlist_has(d->params, key))
        return 1;
    if (a == AX_RADIUS)
        return strlist_has(d->params, "radius");
    const ssao_param *mp = method_param(km, a);
    return mp && mp->scene_alias && strlist_has(d->params, mp->scene_alias);
}

/* "NAME-rs1-u_strength0.5": a sweep's own renderer's points say its name
 * and every parameter (a shader's kernel, noise and blur too). */
static void renderer_point_id(const sweep_plan *p, sweep_point *pt)
{
    const sweep_renderer *r = &p->renderers[pt->renderer - 1];
    size_t n = 0, size = sizeof pt->id;
#define ADD(...) n += (size_t)snprintf(pt->id + n, n < size ? size - n : 0, __VA_ARGS__)
    if (pt->converged) {
        ADD("%s-converged-rs%g", r->name, pt->radius_scale);
    } else {
        ADD("%s-rs%g", r->name, pt->radius_scale);
        if (r->kind == SWEEP_RENDERER_SHADER) {
            ADD("-k%d", pt->kernel);
            ADD(pt->noise < 0 ? "-noff" : "-n%d", pt->noise);
            ADD(pt->blur < 0 ? "-boff" : "-b%d", pt->blur);
        }
        for (int k = 0; k < r->param_count; k++)
            ADD("-%s%g", r->params[k], pt->params[k]);
    }
    if (!pt->first_seed)
        ADD("-s%u", pt->seed);
#undef ADD
}

/* A built-in method's point: its prefix, its early settings, radius,
 * noise and blur, its late settings ("hbao-d8-st4-rs1-n4-b4-ab0.1"; the
 * design's SSAO "k20-rs1-n4-b4-smooth-d0.025", as its ids always were). */
static void point_id(const sweep_plan *p, sweep_point *pt)
{
    if (pt->renderer) {
        renderer_point_id(p, pt);
        return;
    }
    const ssao_method_info *mi = &SSAO_METHODS[pt->method];
    size_t n = 0, size = sizeof pt->id;
#define ADD(...) n += (size_t)snprintf(pt->id + n, n < size ? size - n : 0, __VA_ARGS__)
    ADD("%s", mi->id_prefix);
    if (pt->converged) {
        ADD("converged-rs%g", pt->radius_scale);
    } else {
        for (int late = 0; late < 2; late++) {
            if (late) {
                ADD("-rs%g", pt->radius_scale);
                ADD(pt->noise < 0 ? "-noff" : "-n%d", pt->noise);
                ADD(pt->blur < 0 ? "-boff" : "-b%d", pt->blur);
            }
            for (int k = 0, first = 1; k < mi->param_count; k++) {
                if (mi->param[k].late != late)
                    continue;
                char v[40];
                ssao_param_format(&mi->param[k], pt->params[k], 0, v, sizeof v);
                ADD("%s%s%s", late || !first ? "-" : "", mi->param[k].tag, v);
                first = 0;
            }
        }
    }
    /* The first seed's ids carry no seed: a one-seed sweep's ids stay short. */
    if (!pt->first_seed)
        ADD("-s%u", pt->seed);
#undef ADD
}

/* The plan's points while they are made: their array's room, and a hash
 * set of (scene, settings, seed) so that each new point is checked against
 * the others in constant time (a sweep of a million points plans in
 * seconds, not hours), and the most points the plan may hold. */
typedef struct point_set {
    int cap;
    int *slots;    /* index + 1 into plan->points; 0 = empty */
    size_t nslots; /* a power of two, at least twice the points */
    int max_points;
    int over;      /* a point past max_points was refused */
} point_set;

static uint64_t mix(uint64_t h, uint64_t v)
{
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    return h;
}

static uint64_t dbits(double x)
{
    uint64_t u;
    x = x == 0 ? 0 : x; /* -0 as +0: they compare equal */
    memcpy(&u, &x, sizeof u);
    return u;
}

/* Over exactly the fields sweep_same_settings compares (with the seed). */
static uint64_t point_hash(const sweep_point *q)
{
    uint64_t h = (uint64_t)q->scene;
    h = mix(h, (uint64_t)q->converged), h = mix(h, (uint64_t)q->method);
    h = mix(h, (uint64_t)q->kernel), h = mix(h, dbits(q->radius_scale));
    h = mix(h, (uint64_t)(int64_t)q->noise), h = mix(h, (uint64_t)(int64_t)q->blur);
    h = mix(h, (uint64_t)q->renderer);
    for (int k = 0; k < SWEEP_MAX_PARAMS; k++)
        h = mix(h, dbits(q->params[k]));
    /* mix() moves a double's high bits (where 0.5, 1, 1.5 differ) little
     * into the low ones the table indexes by: without this finaliser, a
     * grid of such values fell into a few long probe runs (100,000 points
     * planned in 156 s instead of a second). */
    return rng_hash64(mix(h, q->seed));
}

/* The slot of pt's settings: the point already there, or an empty one. */
static size_t find_slot(const sweep_plan *p, const point_set *ps, const sweep_point *pt)
{
    size_t i = (size_t)point_hash(pt) & (ps->nslots - 1);
    for (;; i = (i + 1) & (ps->nslots - 1)) {
        int k = ps->slots[i] - 1;
        if (k < 0 || (p->points[k].scene == pt->scene && sweep_same_settings(&p->points[k], pt, 1)))
            return i;
    }
}

static int grow_set(const sweep_plan *p, point_set *ps)
{
    size_t n = ps->nslots ? ps->nslots * 2 : 256;
    int *old = ps->slots;
    size_t old_n = ps->nslots;
    ps->slots = calloc(n, sizeof *ps->slots);
    if (!ps->slots) {
        ps->slots = old;
        return 0;
    }
    ps->nslots = n;
    for (size_t i = 0; i < old_n; i++)
        if (old[i])
            ps->slots[find_slot(p, ps, &p->points[old[i] - 1])] = old[i];
    free(old);
    return 1;
}

/* Adds pt unless a point of the same scene and settings is there; 0 when
 * memory runs out or the plan would pass ps->max_points (ps->over set). */
static int add_point(sweep_plan *p, point_set *ps, const sweep_point *pt)
{
    if ((size_t)p->point_count * 2 >= ps->nslots && !grow_set(p, ps))
        return 0;
    size_t slot = find_slot(p, ps, pt);
    if (ps->slots[slot])
        return 1;
    if (p->point_count >= ps->max_points) {
        ps->over = 1;
        return 0;
    }
    if (p->point_count == ps->cap) {
        int nc = ps->cap ? ps->cap * 2 : 64;
        sweep_point *np = realloc(p->points, (size_t)nc * sizeof *np);
        if (!np)
            return 0;
        p->points = np, ps->cap = nc;
    }
    sweep_point *dst = &p->points[p->point_count];
    *dst = *pt;
    point_id(p, dst);
    ps->slots[slot] = ++p->point_count;
    return 1;
}

static void set_axis(sweep_point *pt, int a, double x)
{
    switch (a) {
    case AX_RADIUS: pt->radius_scale = x; break;
    case AX_NOISE: pt->noise = (int)x; break;
    case AX_BLUR: pt->blur = (int)x; break;
    case AX_KERNEL: pt->kernel = (int)x; break;
    default: pt->params[a - AX_PARAM] = x; break;
    }
}

/* The converged setting of a method: its sample counts far beyond any
 * setting's (the table's converged values; the sweep's converged.kernel
 * for the design's kernel), no rotation, no blur (the method's own error
 * alone). */
static void make_converged(const sweep_plan *p, sweep_point *c)
{
    c->converged = 1, c->noise = -1, c->blur = -1;
    if (c->renderer) {
        /* The sweep file's converged setting: its parameters, a shader's
         * kernel, no rotation, no blur. */
        const sweep_renderer *r = &p->renderers[c->renderer - 1];
        memcpy(c->params, r->converged, sizeof c->params);
        if (r->kind == SWEEP_RENDERER_SHADER && r->converged_kernel > 0)
            c->kernel = r->converged_kernel;
        return;
    }
    const ssao_method_info *mi = &SSAO_METHODS[c->method];
    for (int k = 0; k < mi->param_count; k++)
        if (mi->param[k].converged > 0)
            c->params[k] = mi->kernel && k == 0 ? p->converged_kernel : mi->param[k].converged;
}

/* The points of one scene and method: the full product over the grid axes
 * (the others at the method's defaults), then each other axis varied alone
 * from those defaults; the converged point of every radius first. */
static int expand_method(sweep_plan *p, point_set *cap, int si, int km, const axis *axes_in,
                         const sweep_scene *sd)
{
    axis ax[AX_ALL];
    for (int a = 0; a < AX_ALL; a++) {
        ax[a] = axes_in[a];
        if (!method_has_axis(p, km, a) && a != AX_RADIUS)
            ax[a].v[0] = design_value(p, km, a), ax[a].n = 1, ax[a].in_grid = 0;
        /* A scene's "params" speak of the built-in settings; a renderer's
         * own are swept wherever it is. */
        if (method_has_axis(p, km, a) &&
            a < AX_PARAM + (km < SSAO_METHOD_COUNT ? SWEEP_MAX_PARAMS : 0) &&
            !scene_sweeps(sd, km, a, ax[a].key))
            ax[a].v[0] = design_value(p, km, a), ax[a].n = 1;
    }
    const sweep_point design = kind_point(p, km, p->seeds[0]);
    int converged = km < SSAO_METHOD_COUNT || p->renderers[km - SSAO_METHOD_COUNT].has_converged;
    for (int i = 0; converged && i < ax[AX_RADIUS].n; i++) {
        sweep_point c = design;
        c.scene = si, c.radius_scale = ax[AX_RADIUS].v[i];
        make_converged(p, &c);
        if (!add_point(p, cap, &c))
            return 0;
    }
    sweep_point d = design;
    d.scene = si;
    if (!add_point(p, cap, &d))
        return 0;
    int idx[AX_ALL] = {0};
    for (;;) {
        sweep_point pt = design;
        pt.scene = si;
        for (int a = 0; a < AX_ALL; a++)
            if (ax[a].in_grid)
                set_axis(&pt, a, ax[a].v[idx[a]]);
        if (!add_point(p, cap, &pt))
            return 0;
        int a = 0;
        for (; a < AX_ALL; a++) {
            if (!ax[a].in_grid)
                continue;
            if (++idx[a] < ax[a].n)
                break;
            idx[a] = 0;
        }
        if (a == AX_ALL)
            break;
    }
    for (int a = 0; a < AX_ALL; a++) {
        if (ax[a].in_grid)
            continue;
        for (int i = 0; i < ax[a].n; i++) {
            sweep_point pt = design;
            pt.scene = si;
            set_axis(&pt, a, ax[a].v[i]);
            if (!add_point(p, cap, &pt))
                return 0;
        }
    }
    return 1;
}

/* Every method's points of one scene, then every setting again with each
 * further seed (not the converged points: a yardstick needs one). */
static int expand_scene(sweep_plan *p, point_set *cap, int si, axis axes[][AX_ALL],
                        const sweep_scene *sd)
{
    int first = p->point_count;
    for (int k = 0; k < p->method_count; k++)
        if (!expand_method(p, cap, si, (int)p->methods[k], axes[p->methods[k]], sd))
            return 0;
    for (int k = 0; k < p->renderer_count; k++)
        if (!expand_method(p, cap, si, SSAO_METHOD_COUNT + k, axes[SSAO_METHOD_COUNT + k], sd))
            return 0;
    int last = p->point_count;
    for (int k = 1; k < p->seed_count; k++)
        for (int i = first; i < last; i++) {
            if (p->points[i].converged)
                continue;
            sweep_point pt = p->points[i];
            pt.seed = p->seeds[k], pt.first_seed = 0;
            if (!add_point(p, cap, &pt))
                return 0;
        }
    const sweep_point design = sweep_design_point(p->seeds[0]);
    for (int i = first; i < p->point_count; i++) {
        sweep_point *pt = &p->points[i];
        pt->radius = pt->radius_scale * p->scenes[si].ao_radius;
        pt->is_default = !pt->converged && pt->first_seed && sweep_same_settings(pt, &design, 1);
    }
    return 1;
}

static void dir_of(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(out, size, ".");
    else
        snprintf(out, size, "%.*s", (int)(slash - path), path);
}

static int read_size(const cJSON *v, const char *file, const char *where, int *w, int *h,
                     ao_error *err)
{
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 2) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected [WIDTH, HEIGHT]", file, where);
        return 0;
    }
    double a, b;
    char wa[80], wb[80];
    snprintf(wa, sizeof wa, "%s[0]", where);
    snprintf(wb, sizeof wb, "%s[1]", where);
    /* The limit --size has (one table: image.h). */
    int ok = jsonout_get_number(cJSON_GetArrayItem(v, 0), 1, IMAGE_MAX_SIDE, 1, file, wa, &a, err);
    ok &= jsonout_get_number(cJSON_GetArrayItem(v, 1), 1, IMAGE_MAX_SIDE, 1, file, wb, &b, err);
    if (ok)
        *w = (int)a, *h = (int)b;
    return ok;
}

enum { DECL_PARAMS = 1, DECL_METRICS = 2, DECL_MEASURES = 4, DECL_DESCRIPTION = 8 };

void sweep_scene_camera_desc(const sweep_scene *sc, scene_camera_desc *cd)
{
    memset(cd, 0, sizeof *cd);
    cd->camera = sc->camera[0] ? sc->camera : NULL;
    cd->width = sc->width, cd->height = sc->height;
    if (sc->pose[0]) {
        double *f = cd->look_from, *a = cd->look_at, *u = cd->up;
        double yfov = 0, znear = 0, zfar = 0;
        sscanf(sc->pose, "from=%lf,%lf,%lf at=%lf,%lf,%lf up=%lf,%lf,%lf yfov=%lf near=%lf far=%lf",
               &f[0], &f[1], &f[2], &a[0], &a[1], &a[2], &u[0], &u[1], &u[2], &yfov, &znear,
               &zfar);
        cd->camera = NULL;
        cd->has_look = 3;
        cd->has_up = u[0] != 0 || u[1] != 0 || u[2] != 0;
        cd->yfov_deg = yfov, cd->znear = znear, cd->zfar = zfar;
    }
}

/* Loads scene si: its content hash, its camera in world coordinates, its
 * declared radius, parameters, metrics and purpose. A problem is added to
 * all, named by the sweep file and key. */
static int describe_scene(sweep_plan *p, int si, ao_error *all)
{
    sweep_scene *sc = &p->scenes[si];
    ao_error e = {0};
    scene *s = scene_load(sc->path, NULL, &e);
    if (!s) {
        ao_error_add(all, e.code, "%s: %.*s.file: %s", p->source, (int)strcspn(sc->where, "."),
                     sc->where, e.msg);
        return -1;
    }
    scene_camera_desc cd;
    sweep_scene_camera_desc(sc, &cd);
    camera cam;
    int rc = scene_make_camera(s, &cd, &cam, NULL, &e);
    if (rc != 0) {
        ao_error_add(all, e.code, "%s: %s: %s", p->source, sc->where[0] ? sc->where : "scenes",
                     e.msg);
    } else {
        scene_describe_camera(s, &cam, sc->camera_world, sizeof sc->camera_world);
        snprintf(sc->scene_hash, sizeof sc->scene_hash, "%016llx",
                 (unsigned long long)s->content_hash);
    }
    /* The radius: the sweep file's, else the scene's extras; a scene with
     * neither is refused (a default radius is noise on a 740-unit model). */
    double diag = 0;
    for (int k = 0; k < 3; k++)
        diag += (s->bounds_max[k] - s->bounds_min[k]) * (s->bounds_max[k] - s->bounds_min[k]);
    diag = sqrt(diag);
    if (sc->radius_given > 0) {
        sc->ao_radius = sc->radius_given;
    } else if (sc->radius_fraction > 0) {
        sc->ao_radius = sc->radius_fraction * diag;
        if (!(sc->ao_radius > 0)) {
            ao_error_add(all, AO_ERR_INPUT, "%s: scenes[%d].radius_fraction: the scene has no "
                         "extent; give radius in world units", p->source, si);
            rc = -1;
        }
    } else if (s->defaults.has_ao_radius) {
        sc->ao_radius = s->defaults.ao_radius;
    } else {
        ao_error_add(all, AO_ERR_INPUT, "%s: scenes[%d]: %s declares no ao_radius: add "
                     "\"radius\" (world units) or \"radius_fraction\" (of the bounding-box "
                     "diagonal, %.4g here)", p->source, si, sc->path, diag);
        rc = -1;
    }
    /* Declarations: the sweep file's, over the extras. */
    if (!(sc->declared & DECL_PARAMS))
        snprintf(sc->params, sizeof sc->params, "%s", s->defaults.params);
    if (!(sc->declared & DECL_MEASURES))
        snprintf(sc->measures, sizeof sc->measures, "%s", s->defaults.measures);
    if (!(sc->declared & DECL_DESCRIPTION))
        snprintf(sc->description, sizeof sc->description, "%s", s->defaults.description);
    if (!(sc->declared & DECL_METRICS))
        snprintf(sc->metrics, sizeof sc->metrics, "%s", s->defaults.metrics);
    scene_destroy(s);
    return rc;
}

/* A view of a sweep file's scene: a glTF camera (a name, or an index as a
 * number or a string) or a pose. Fills sc->camera or sc->pose. */
static int read_view(const cJSON *v, const char *file, const char *where, sweep_scene *sc,
                     char *name, size_t name_size, ao_error *e)
{
    if (cJSON_IsString(v) || cJSON_IsNumber(v)) {
        if (cJSON_IsNumber(v) && (v->valuedouble < 0 || v->valuedouble != (int)v->valuedouble)) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a camera index 0, 1, ...", file, where);
            return -1;
        }
        if (cJSON_IsString(v))
            snprintf(sc->camera, sizeof sc->camera, "%s", v->valuestring);
        else
            snprintf(sc->camera, sizeof sc->camera, "%d", (int)v->valuedouble);
        snprintf(name, name_size, "%s", sc->camera);
        return 0;
    }
    static const char *const keys[] = {"name", "camera", "look_from", "look_at", "up", "yfov",
                                       "near", "far", NULL};
    if (!cJSON_IsObject(v)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a camera name or index, or a pose "
                     "{\"name\", \"look_from\", \"look_at\", \"up\", \"yfov\", \"near\", \"far\"}",
                     file, where);
        return -1;
    }
    if (!jsonout_check_keys(v, keys, file, where, e))
        return -1;
    const cJSON *nm = cJSON_GetObjectItemCaseSensitive(v, "name");
    if (nm && (!cJSON_IsString(nm) || !nm->valuestring[0] ||
               strcspn(nm->valuestring, "/ .") != strlen(nm->valuestring))) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.name: expected a name without '/', ' ' or '.'",
                     file, where);
        return -1;
    }
    if (nm)
        snprintf(name, name_size, "%s", nm->valuestring);
    const cJSON *cam = cJSON_GetObjectItemCaseSensitive(v, "camera");
    if (cam) {
        char w[160];
        snprintf(w, sizeof w, "%s.camera", where);
        char dummy[64];
        return read_view(cam, file, w, sc, nm ? dummy : name, nm ? sizeof dummy : name_size, e);
    }
    double vec[3][3] = {{0}}, yfov = 0, znear = 0, zfar = 0;
    static const char *const vk[3] = {"look_from", "look_at", "up"};
    int ok = 1;
    for (int k = 0; k < 3; k++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(v, vk[k]);
        if (!a && k == 2)
            continue;
        if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != 3) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: expected [X, Y, Z]%s", file, where, vk[k],
                         k < 2 ? " (a pose needs look_from and look_at)" : "");
            ok = 0;
            continue;
        }
        for (int c = 0; c < 3; c++) {
            char w[160];
            snprintf(w, sizeof w, "%s.%s[%d]", where, vk[k], c);
            ok &= jsonout_get_number(cJSON_GetArrayItem(a, c), -1e300, 1e300, 0, file, w,
                                     &vec[k][c], e);
        }
    }
    const struct { const char *key; double lo, hi; double *out; } nums[] = {
        /* The limits of the flags (scene.h's table): scene_make_camera then
         * holds a pose to them as it holds --yfov, --near and --far. */
        {"yfov", DBL_MIN, nextafter(SCENE_MAX_YFOV_DEG, 0), &yfov},
        {"near", DBL_MIN, DBL_MAX, &znear}, {"far", DBL_MIN, DBL_MAX, &zfar}};
    for (size_t k = 0; k < sizeof nums / sizeof *nums; k++) {
        const cJSON *n = cJSON_GetObjectItemCaseSensitive(v, nums[k].key);
        char w[160];
        snprintf(w, sizeof w, "%s.%s", where, nums[k].key);
        if (n)
            ok &= jsonout_get_number(n, nums[k].lo, nums[k].hi, 0, file, w, nums[k].out, e);
    }
    /* --up 0,0,0 is refused: so is its sweep form (a zero up would
     * otherwise mean "no up given"). */
    if (ok && cJSON_GetObjectItemCaseSensitive(v, "up") && vec[2][0] == 0 && vec[2][1] == 0 &&
        vec[2][2] == 0) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.up: [0, 0, 0] is not a direction", file, where);
        ok = 0;
    }
    if (!ok)
        return -1;
    snprintf(sc->pose, sizeof sc->pose,
             "from=%.17g,%.17g,%.17g at=%.17g,%.17g,%.17g up=%.17g,%.17g,%.17g yfov=%.17g "
             "near=%.17g far=%.17g", vec[0][0], vec[0][1], vec[0][2], vec[1][0], vec[1][1],
             vec[1][2], vec[2][0], vec[2][1], vec[2][2], yfov, znear, zfar);
    return 0;
}

/* A list of names, each one of `known` (NULL: any); into out, comma-joined. */
static int read_names(const cJSON *v, const char *const *known, const char *file,
                      const char *where, char *out, size_t size, ao_error *e)
{
    out[0] = '\0';
    if (!cJSON_IsArray(v)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a list of names", file, where);
        return -1;
    }
    int i = 0, ok = 1;
    for (const cJSON *c = v->child; c; c = c->next, i++) {
        int found = !known && cJSON_IsString(c);
        for (int k = 0; known && cJSON_IsString(c) && known[k]; k++)
            found |= strcmp(c->valuestring, known[k]) == 0;
        if (!found) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s[%d]: not a known name", file, where, i);
            ok = 0;
            continue;
        }
        size_t n = strlen(out);
        snprintf(out + n, size - n, "%s%s", n ? "," : "", c->valuestring);
    }
    return ok ? 0 : -1;
}

/* One entry of the sweep file's scenes: one sweep_scene per view. */
static void read_scene(sweep_plan *p, const cJSON *s, int i, const char *file, const char *base,
                       int width, int height, ao_error *e)
{
    static const char *const scene_keys[] = {"file", "name", "camera", "views", "size", "radius",
                                             "radius_fraction", "params", "metrics", "measures",
                                             "description", NULL};
    static const char *const PARAMS[] = {"kernel",     "radius", "noise",  "blur",
                                         "range_check", "bias",  "directions", "slices",
                                         "steps",      "angle_bias", "falloff", NULL};
#define METRIC_NAME(name, csv, dir, value) #name,
    static const char *const METRICS[] = {METRIC_FIELDS(METRIC_NAME) NULL};
#undef METRIC_NAME
    char where[32];
    snprintf(where, sizeof where, "scenes[%d]", i);
    if (!jsonout_check_keys(s, scene_keys, file, where, e))
        return;
    sweep_scene sc = {0};
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(s, "file");
    if (!cJSON_IsString(f)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.file: expected a path", file, where);
        return;
    }
    char rel[2048];
    if (f->valuestring[0] == '/')
        snprintf(rel, sizeof rel, "%s", f->valuestring);
    else
        snprintf(rel, sizeof rel, "%s/%s", base, f->valuestring);
    if (!realpath(rel, sc.path)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.file: cannot open '%s'", file, where, f->valuestring);
        return;
    }
    const cJSON *nm = cJSON_GetObjectItemCaseSensitive(s, "name");
    if (nm && (!cJSON_IsString(nm) || !nm->valuestring[0] ||
               strcspn(nm->valuestring, "/ .") != strlen(nm->valuestring))) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.name: expected a name without '/', ' ' or '.'",
                     file, where);
        return;
    }
    if (nm) {
        snprintf(sc.name, sizeof sc.name, "%s", nm->valuestring);
    } else {
        const char *b = strrchr(sc.path, '/') + 1;
        snprintf(sc.name, sizeof sc.name, "%.*s", (int)strcspn(b, "."), b);
    }
    sc.width = width, sc.height = height;
    const cJSON *v;
    char w[96];
    if ((v = cJSON_GetObjectItemCaseSensitive(s, "size"))) {
        snprintf(w, sizeof w, "%s.size", where);
        read_size(v, file, w, &sc.width, &sc.height, e);
    }
    if ((v = cJSON_GetObjectItemCaseSensitive(s, "radius"))) {
        snprintf(w, sizeof w, "%s.radius", where);
        jsonout_get_number(v, DBL_MIN, SCENE_MAX_RADIUS, 0, file, w, &sc.radius_given, e);
    }
    if ((v = cJSON_GetObjectItemCaseSensitive(s, "radius_fraction"))) {
        snprintf(w, sizeof w, "%s.radius_fraction", where);
        jsonout_get_number(v, 1e-9, 10, 0, file, w, &sc.radius_fraction, e);
        if (sc.radius_given > 0)
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: radius and radius_fraction: give one", file,
                         where);
    }
    if ((v = cJSON_GetObjectItemCaseSensitive(s, "params"))) {
        snprintf(w, sizeof w, "%s.params", where);
        read_names(v, PARAMS, file, w, sc.params, sizeof sc.params, e);
        sc.declared |= DECL_PARAMS;
    }
    if ((v = cJSON_GetObjectItemCaseSensitive(s, "metrics"))) {
        snprintf(w, sizeof w, "%s.metrics", where);
        read_names(v, METRICS, file, w, sc.metrics, sizeof sc.metrics, e);
        sc.declared |= DECL_METRICS;
    }
    static const struct { const char *key; size_t off, size; int bit; } strs[] = {
        {"measures", offsetof(sweep_scene, measures), sizeof sc.measures, DECL_MEASURES},
        {"description", offsetof(sweep_scene, description), sizeof sc.description,
         DECL_DESCRIPTION}};
    for (size_t k = 0; k < sizeof strs / sizeof *strs; k++) {
        if (!(v = cJSON_GetObjectItemCaseSensitive(s, strs[k].key)))
            continue;
        if (!cJSON_IsString(v)) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: expected a string", file, where, strs[k].key);
            continue;
        }
        snprintf((char *)&sc + strs[k].off, strs[k].size, "%s", v->valuestring);
        sc.declared |= strs[k].bit;
    }
    const cJSON *cam = cJSON_GetObjectItemCaseSensitive(s, "camera");
    const cJSON *views = cJSON_GetObjectItemCaseSensitive(s, "views");
    if (cam && views)
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: camera and views: give one", file, where);
    int nviews = views ? (cJSON_IsArray(views) ? cJSON_GetArraySize(views) : -1) : 1;
    if (nviews < 1) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.views: expected a list of at least one view", file,
                     where);
        return;
    }
    const cJSON *view = views ? views->child : cam;
    for (int k = 0; k < nviews; k++, view = views ? view->next : NULL) {
        sweep_scene one = sc;
        char vname[64] = "";
        if (views)
            snprintf(w, sizeof w, "%s.views[%d]", where, k);
        else
            snprintf(w, sizeof w, "%s.camera", where);
        /* What errors about this view name: the element that made it. */
        snprintf(one.where, sizeof one.where, "%s", views || cam ? w : where);
        if (view && read_view(view, file, w, &one, vname, sizeof vname, e) != 0)
            continue;
        if (views) {
            if (!vname[0])
                snprintf(vname, sizeof vname, "view%d", k);
            snprintf(one.view, sizeof one.view, "%s", vname);
            snprintf(one.name, sizeof one.name, "%s-%s", sc.name, vname);
            if (strcspn(one.name, "/ .") != strlen(one.name))
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: the view's name '%s' has '/', ' ' or '.' "
                             "(name it)", file, w, vname);
        }
        for (int q = 0; q < p->scene_count; q++)
            if (strcmp(p->scenes[q].name, one.name) == 0)
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: the name '%s' is used twice", file, w,
                             one.name);
        sweep_scene *ns = realloc(p->scenes, (size_t)(p->scene_count + 1) * sizeof *ns);
        if (!ns) {
            ao_error_add(e, AO_ERR_INTERNAL, "out of memory");
            return;
        }
        p->scenes = ns;
        p->scenes[p->scene_count++] = one;
    }
}

/* ---- the sweep's own renderers ------------------------------------------ */

/* A name a renderer, a uniform or a parameter may have: a C (and GLSL)
 * identifier, which is safe in ids, file names, CSV and HTML as it is. */
static int is_identifier(const char *s)
{
    if (!s[0] || strlen(s) >= SWEEP_NAME_MAX || !(isalpha((unsigned char)s[0]) || s[0] == '_'))
        return 0;
    for (const char *c = s; *c; c++)
        if (!isalnum((unsigned char)*c) && *c != '_')
            return 0;
    return 1;
}

/* A renderer block's parameters: a shader's "uniforms", a command's "params". */
static const cJSON *renderer_params(const cJSON *block)
{
    const cJSON *u = cJSON_GetObjectItemCaseSensitive(block, "uniforms");
    return u ? u : cJSON_GetObjectItemCaseSensitive(block, "params");
}

/* "file": relative to the sweep file's folder; absolute in the plan. */
static int resolve_file(const cJSON *v, const char *base, const char *file, const char *where,
                        char *out, size_t size, ao_error *e)
{
    if (!cJSON_IsString(v) || !v->valuestring[0]) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a path", file, where);
        return -1;
    }
    char rel[2048], abs[PATH_MAX];
    snprintf(rel, sizeof rel, v->valuestring[0] == '/' ? "%s%s" : "%s/%s",
             v->valuestring[0] == '/' ? "" : base, v->valuestring);
    ao_error fe = {0};
    if (!realpath(rel, abs) || fs_check_regular(abs, FS_MAX_CONFIG, &fe) != 0 ||
        strlen(abs) >= size) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: cannot open '%s'", file, where, v->valuestring);
        return -1;
    }
    snprintf(out, size, "%s", abs);
    return 0;
}

/* A file a command names, into the renderer's hash: its bytes, or for a
 * large one (a program, not a script) its path, size and time. */
static uint64_t hash_named_file(uint64_t h, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return h;
    if (st.st_size <= (off_t)FS_MAX_CONFIG)
        return scene_hash_file(h, path);
    char id[1200];
    snprintf(id, sizeof id, "%s|%lld|%lld", path, (long long)st.st_size, (long long)st.st_mtime);
    return scene_hash_bytes(h, id, strlen(id));
}

/* The file execvp would run for a bare name: the first PATH entry that
 * has it, hashed as a named file is. */
static uint64_t hash_program(uint64_t h, const char *name)
{
    const char *path = getenv("PATH");
    char dirs[4096];
    snprintf(dirs, sizeof dirs, "%s", path ? path : "/usr/bin:/bin");
    for (char *save = NULL, *d = strtok_r(dirs, ":", &save); d; d = strtok_r(NULL, ":", &save)) {
        char full[PATH_MAX];
        snprintf(full, sizeof full, "%s/%s", d, name);
        if (access(full, X_OK) == 0)
            return hash_named_file(h, full);
    }
    return h;
}

/* A folder a command reads (its "inputs"), into the renderer's hash: every
 * regular file below it, in name order, by its path relative to the folder
 * and its bytes (hash_named_file); links are not followed. At most
 * INPUT_MAX_FILES files: a command's inputs are its scripts and data, not
 * a disk. Returns the hash, or sets *too_many. */
#define INPUT_MAX_FILES 10000
static int by_string(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static uint64_t hash_folder(uint64_t h, const char *dir, int depth, int *files, int *too_many)
{
    DIR *d = depth < 32 ? opendir(dir) : NULL;
    if (!d)
        return h;
    char **names = NULL;
    int n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL && !*too_many;) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char **grown = n <= INPUT_MAX_FILES ? realloc(names, (size_t)(n + 1) * sizeof *names) : NULL;
        if (!grown || !(grown[n] = strdup(e->d_name))) {
            *too_many = 1; /* past the cap, or out of memory: refused either way */
            names = grown ? grown : names;
            break;
        }
        names = grown, n++;
    }
    closedir(d);
    if (n)
        qsort(names, (size_t)n, sizeof *names, by_string);
    for (int i = 0; i < n && !*too_many; i++) {
        char path[PATH_MAX];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        struct stat st;
        if (lstat(path, &st) != 0)
            continue;
        h = scene_hash_bytes(h, names[i], strlen(names[i]) + 1);
        if (S_ISDIR(st.st_mode))
            h = hash_folder(h, path, depth + 1, files, too_many);
        else if (S_ISREG(st.st_mode) && (*too_many = ++*files > INPUT_MAX_FILES) == 0)
            h = hash_named_file(h, path);
    }
    for (int i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return h;
}

/* "inputs": the files and folders a command reads that no word of it names
 * (a config, a data folder): hashed as its words' files are, so that an
 * edit renders its points again. Files named nowhere are not hashed. */
static uint64_t read_inputs(const cJSON *b, const char *base, const char *file, const char *where,
                            uint64_t h, ao_error *e)
{
    const cJSON *in = cJSON_GetObjectItemCaseSensitive(b, "inputs");
    if (!in)
        return h;
    if (!cJSON_IsArray(in)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs: expected a list of files and folders", file,
                     where);
        return h;
    }
    int i = 0;
    for (const cJSON *c = in->child; c; c = c->next, i++) {
        char path[PATH_MAX];
        struct stat st;
        if (!cJSON_IsString(c) || !c->valuestring[0]) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: expected a path", file, where, i);
            continue;
        }
        if (c->valuestring[0] == '/')
            snprintf(path, sizeof path, "%s", c->valuestring);
        else
            snprintf(path, sizeof path, "%s/%s", base, c->valuestring);
        if (stat(path, &st) != 0 || !(S_ISREG(st.st_mode) || S_ISDIR(st.st_mode))) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: %s: no such file or folder", file,
                         where, i, path);
            continue;
        }
        h = scene_hash_bytes(h, c->valuestring, strlen(c->valuestring) + 1);
        int files = 0, too_many = 0;
        h = S_ISDIR(st.st_mode) ? hash_folder(h, path, 0, &files, &too_many) : hash_named_file(h, path);
        if (too_many)
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: %s: more than %d files", file, where,
                         i, path, INPUT_MAX_FILES);
    }
    return h;
}

static void read_shader(sweep_renderer *r, const cJSON *b, const char *base, const char *file,
                        const char *where, ao_error *e)
{
    char w[160];
    const cJSON *frag = cJSON_GetObjectItemCaseSensitive(b, "fragment");
    const cJSON *pipe = cJSON_GetObjectItemCaseSensitive(b, "pipe");
    if (!frag == !pipe) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: give \"fragment\" (your AO pass's shader) or "
                     "\"pipe\" (a pipe file whose ao pass runs it), one of them", file, where);
        return;
    }
    uint64_t h = SCENE_HASH_SEED;
    if (frag) {
        snprintf(w, sizeof w, "%s.fragment", where);
        if (resolve_file(frag, base, file, w, r->fragment, sizeof r->fragment, e) == 0)
            h = scene_hash_file(scene_hash_bytes(h, "fragment", 8), r->fragment);
    } else {
        snprintf(w, sizeof w, "%s.pipe", where);
        if (resolve_file(pipe, base, file, w, r->pipe, sizeof r->pipe, e) != 0)
            return;
        /* The pipe and every shader it names: an edit to either is another
         * renderer. */
        h = scene_hash_file(scene_hash_bytes(h, "pipe", 4), r->pipe);
        char *text = fs_read_all(r->pipe, FS_MAX_CONFIG, NULL, NULL);
        ssao_pipe sp;
        ao_error pe = {0};
        if (!text || ssao_pipe_parse(text, r->pipe, &sp, &pe) != 0) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: %s", file, w, pe.msg[0] ? pe.msg : "unreadable");
        } else {
            int user = 0;
            for (int i = 0; i < sp.pass_count; i++)
                if (sp.passes[i].fragment[0])
                    h = scene_hash_file(h, sp.passes[i].fragment), user = 1;
            if (!user)
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: no pass of the pipe runs a shader of yours "
                             "(fragment=FILE): it is the built-in ssao", file, w);
        }
        free(text);
    }
    snprintf(r->source_hash, sizeof r->source_hash, "%016llx", (unsigned long long)h);
}

/* Every {NAME} of a word one the runner fills in: a placeholder or one of
 * the renderer's parameters (a typo would reach the command as it is). */
static void check_placeholders(const sweep_renderer *r, const char *word, const char *file,
                               const char *where, const char *key, ao_error *e)
{
    static const char *const known[] = {SWEEP_PLACEHOLDERS};
    for (const char *c = strchr(word, '{'); c; c = strchr(c + 1, '{')) {
        size_t n = strcspn(c + 1, "}");
        if (c[1 + n] != '}') {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: '%s': a '{' without its '}'", file, where,
                         key, word);
            return;
        }
        int ok = 0;
        for (size_t i = 0; i < sizeof known / sizeof *known && !ok; i++)
            ok = strlen(known[i]) == n && strncmp(c + 1, known[i], n) == 0;
        for (int i = 0; i < r->param_count && !ok; i++)
            ok = strlen(r->params[i]) == n && strncmp(c + 1, r->params[i], n) == 0;
        if (!ok)
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: {%.*s}: not a placeholder (reports/README.md, "
                         "\"Your own AO\") or one of its params", file, where, key, (int)n, c + 1);
    }
}

static void read_command(sweep_renderer *r, const cJSON *b, const char *base, const char *file,
                         const char *where, ao_error *e)
{
    char w[160];
    const cJSON *cmd = cJSON_GetObjectItemCaseSensitive(b, "command");
    int n = cJSON_IsArray(cmd) ? cJSON_GetArraySize(cmd) : 0;
    if (n < 1 || n > SWEEP_MAX_ARGS) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.command: expected a list of 1 to %d words (no "
                     "shell: each word is one argument)", file, where, SWEEP_MAX_ARGS);
        return;
    }
    uint64_t h = SCENE_HASH_SEED;
    int i = 0;
    for (const cJSON *c = cmd->child; c; c = c->next, i++) {
        if (!cJSON_IsString(c) || !c->valuestring[0] || strlen(c->valuestring) >= sizeof r->argv[0]) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.command[%d]: expected a word of 1 to %zu "
                         "characters", file, where, i, sizeof r->argv[0] - 1);
            continue;
        }
        /* "./x" and "../x" are the sweep file's neighbours, as its scenes are. */
        const char *word = c->valuestring;
        if (strncmp(word, "./", 2) == 0 || strncmp(word, "../", 3) == 0)
            snprintf(r->argv[i], sizeof r->argv[i], "%s/%s", base, word);
        else
            snprintf(r->argv[i], sizeof r->argv[i], "%s", word);
        h = scene_hash_bytes(h, r->argv[i], strlen(r->argv[i]) + 1);
        h = hash_named_file(h, r->argv[i]);
        if (i == 0 && !strchr(r->argv[0], '/'))
            h = hash_program(h, r->argv[0]); /* the program PATH finds: another version, another renderer */
    }
    r->argc = n;
    static const struct { const char *key, *def; size_t off, size; } strs[] = {
        {"output", "{out}.exr", offsetof(sweep_renderer, output), sizeof r->output},
        {"channel", "R", offsetof(sweep_renderer, channel), sizeof r->channel},
        {"timing", "wall", offsetof(sweep_renderer, timing), sizeof r->timing}};
    for (size_t k = 0; k < sizeof strs / sizeof *strs; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(b, strs[k].key);
        char *dst = (char *)r + strs[k].off;
        snprintf(w, sizeof w, "%s.%s", where, strs[k].key);
        if (v && (!cJSON_IsString(v) || !v->valuestring[0] || strlen(v->valuestring) >= strs[k].size))
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a string", file, w);
        snprintf(dst, strs[k].size, "%s", cJSON_IsString(v) ? v->valuestring : strs[k].def);
    }
    for (int k = 0; k <= r->argc; k++)
        check_placeholders(r, k < r->argc ? r->argv[k] : r->output, file, where,
                           k < r->argc ? "command" : "output", e);
    /* The runner reads and then removes this file: it stays beside {out},
     * in the point's own folder, whatever the sweep file says. */
    if (strncmp(r->output, "{out}", 5) != 0 || strchr(r->output + 5, '/') ||
        strchr(r->output + 5, '{'))
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.output: expected {out} and an ending (\"{out}.exr\", "
                     "\"{out}_ao.png\"): the image is read from the point's own folder", file, where);
    if (strcmp(r->timing, "wall") != 0 && strcmp(r->timing, "cpu") != 0 &&
        !((strncmp(r->timing, "header:", 7) == 0 || strncmp(r->timing, "json:", 5) == 0) &&
          strchr(r->timing, ':')[1]))
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.timing: expected \"wall\", \"cpu\", \"header:KEY\" "
                     "or \"json:KEY\"", file, where);
    const cJSON *dec = cJSON_GetObjectItemCaseSensitive(b, "decode");
    if (dec && !(cJSON_IsString(dec) && (strcmp(dec->valuestring, "linear") == 0 ||
                                         strcmp(dec->valuestring, "srgb") == 0)))
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.decode: expected \"linear\" or \"srgb\"", file, where);
    r->decode_srgb = dec && cJSON_IsString(dec) && strcmp(dec->valuestring, "srgb") == 0;
    r->timeout = SWEEP_COMMAND_TIMEOUT;
    const cJSON *to = cJSON_GetObjectItemCaseSensitive(b, "timeout");
    snprintf(w, sizeof w, "%s.timeout", where);
    if (to)
        jsonout_get_number(to, 0.1, 86400, 0, file, w, &r->timeout, e);
    const cJSON *rp = cJSON_GetObjectItemCaseSensitive(b, "repeat");
    double x;
    snprintf(w, sizeof w, "%s.repeat", where);
    if (rp && jsonout_get_number(rp, 1, 1000, 1, file, w, &x, e))
        r->repeat = (int)x;
    h = read_inputs(b, base, file, where, h, e);
    /* How it is read and timed is part of what it is. */
    char how[700];
    snprintf(how, sizeof how, "%s|%s|%d|%s", r->output, r->channel, r->decode_srgb, r->timing);
    h = scene_hash_bytes(h, how, strlen(how));
    snprintf(r->source_hash, sizeof r->source_hash, "%016llx", (unsigned long long)h);
}

/* "ssao.custom" (user shaders) and "renderers" (commands): each a method
 * of the sweep's own, its parameters' names in the order given. blocks[k]
 * gets renderer k's block, for its lists (read_method_axes). */
static void read_own_renderers(sweep_plan *p, const cJSON *custom, const cJSON *cmds,
                               const char *base, const char *file, const cJSON **blocks,
                               ao_error *e)
{
    static const char *const shader_keys[] = {"fragment", "pipe", "uniforms", "grid", "converged",
                                              "kernel", "noise", "blur", "radius_scale", NULL};
    static const char *const command_keys[] = {"command", "output", "channel", "decode",
                                               "params", "grid", "converged", "timing",
                                               "timeout", "repeat", "radius_scale", "inputs",
                                               NULL};
    for (int kind = SWEEP_RENDERER_SHADER; kind <= SWEEP_RENDERER_COMMAND; kind++) {
        const cJSON *set = kind == SWEEP_RENDERER_SHADER ? custom : cmds;
        const char *setname = kind == SWEEP_RENDERER_SHADER ? "ssao.custom" : "renderers";
        if (!set)
            continue;
        if (!cJSON_IsObject(set)) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected an object of named methods", file, setname);
            continue;
        }
        for (const cJSON *b = set->child; b; b = b->next) {
            char where[96];
            snprintf(where, sizeof where, "%s.%.40s", setname, b->string);
            ssao_method m;
            int builtin = ssao_method_from_name(b->string, &m) == 0 || strcmp(b->string, "converged") == 0;
            for (int k = 0; k < p->renderer_count; k++)
                builtin |= strcmp(p->renderers[k].name, b->string) == 0;
            if (!is_identifier(b->string) || builtin) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a new name of letters, digits and "
                             "'_' (not ssao, hbao, gtao, converged or one used already)", file, where);
                continue;
            }
            if (!cJSON_IsObject(b) ||
                !jsonout_check_keys(b, kind == SWEEP_RENDERER_SHADER ? shader_keys : command_keys,
                                    file, where, e))
                continue;
            if (p->renderer_count == SWEEP_MAX_RENDERERS) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: more than %d methods of the sweep's own",
                             file, where, SWEEP_MAX_RENDERERS);
                return;
            }
            sweep_renderer *r = &p->renderers[p->renderer_count];
            memset(r, 0, sizeof *r);
            snprintf(r->name, sizeof r->name, "%s", b->string);
            r->kind = (sweep_renderer_kind)kind;
            const cJSON *params = renderer_params(b);
            const char *pkey = kind == SWEEP_RENDERER_SHADER ? "uniforms" : "params";
            if (params && !cJSON_IsObject(params))
                ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: expected an object of lists", file,
                             where, pkey);
            for (const cJSON *u = cJSON_IsObject(params) ? params->child : NULL; u; u = u->next) {
                if (!is_identifier(u->string) || strncmp(u->string, "gl_", 3) == 0) {
                    ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s.%.40s: expected a name of letters, "
                                 "digits and '_'", file, where, pkey, u->string);
                    continue;
                }
                if (r->param_count == SWEEP_MAX_PARAMS) {
                    ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: more than %d", file, where, pkey,
                                 SWEEP_MAX_PARAMS);
                    break;
                }
                snprintf(r->params[r->param_count++], SWEEP_NAME_MAX, "%s", u->string);
            }
            if (kind == SWEEP_RENDERER_SHADER)
                read_shader(r, b, base, file, where, e);
            else
                read_command(r, b, base, file, where, e);
            blocks[p->renderer_count++] = b;
        }
    }
}

/* A renderer's defaults (each list's first value) and its "converged"
 * setting, once its lists are read. */
static void read_renderer_converged(sweep_renderer *r, const cJSON *b, const axis *ax,
                                    const char *file, const char *where, ao_error *e)
{
    for (int k = 0; k < r->param_count; k++)
        r->defaults[k] = r->converged[k] = ax[AX_PARAM + k].v[0];
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(b, "converged");
    if (!c)
        return;
    char w[160];
    snprintf(w, sizeof w, "%s.converged", where);
    if (!cJSON_IsObject(c) || !c->child) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected an object of the converged setting's "
                     "values", file, w);
        return;
    }
    r->has_converged = 1;
    for (const cJSON *v = c->child; v; v = v->next) {
        char wv[240];
        snprintf(wv, sizeof wv, "%s.%.40s", w, v->string);
        double x;
        if (r->kind == SWEEP_RENDERER_SHADER && strcmp(v->string, "kernel") == 0) {
            if (jsonout_get_number(v, 1, 65536, 1, file, wv, &x, e))
                r->converged_kernel = (int)x;
            continue;
        }
        int k = 0;
        while (k < r->param_count && strcmp(r->params[k], v->string) != 0)
            k++;
        if (k == r->param_count) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: not one of its %s", file, wv,
                         r->kind == SWEEP_RENDERER_SHADER ? "uniforms (or kernel)" : "params");
            continue;
        }
        if (jsonout_get_number(v, -1e30, 1e30, 0, file, wv, &x, e))
            r->converged[k] = x;
    }
}

/* "ssao.method": the estimators to sweep (["ssao"] when absent); a block
 * "hbao" or "gtao" for a method not listed is an error, not ignored. */
static void read_methods(sweep_plan *p, const cJSON *ss, const char *file, ao_error *err)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(ss, "method");
    int listed[SWEEP_MAX_RENDERERS] = {0};
    p->methods[0] = SSAO_METHOD_SSAO, p->method_count = 1;
    if (v) {
        p->method_count = 0;
        if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) < 1)
            ao_error_add(err, AO_ERR_INPUT, "%s: ssao.method: expected a list of methods (%s)",
                         file, ssao_method_names());
        int i = 0;
        for (const cJSON *c = cJSON_IsArray(v) ? v->child : NULL; c; c = c->next, i++) {
            ssao_method m;
            int own = -1;
            for (int k = 0; cJSON_IsString(c) && k < p->renderer_count; k++)
                if (strcmp(c->valuestring, p->renderers[k].name) == 0)
                    own = k;
            if (own >= 0) {
                if (listed[own]++)
                    ao_error_add(err, AO_ERR_INPUT, "%s: ssao.method[%d]: %s is listed twice",
                                 file, i, c->valuestring);
                continue;
            }
            if (!cJSON_IsString(c) || ssao_method_from_name(c->valuestring, &m) != 0) {
                ao_error_add(err, AO_ERR_INPUT, "%s: ssao.method[%d]: expected one of %s or a "
                             "method of ssao.custom or renderers", file, i, ssao_method_names());
                continue;
            }
            int dup = 0;
            for (int k = 0; k < p->method_count; k++)
                dup |= p->methods[k] == m;
            if (dup)
                ao_error_add(err, AO_ERR_INPUT, "%s: ssao.method[%d]: %s is listed twice", file, i,
                             c->valuestring);
            else if (p->method_count < SSAO_METHOD_COUNT)
                p->methods[p->method_count++] = m;
        }
        int own = 0;
        for (int k = 0; k < p->renderer_count; k++)
            own += listed[k] > 0;
        if (p->method_count == 0 && !own)
            p->methods[0] = SSAO_METHOD_SSAO, p->method_count = 1;
    }
    /* A renderer of the sweep's own that ssao.method leaves out is a
     * mistake, not a thing to skip in silence. */
    for (int k = 0; k < p->renderer_count; k++)
        if (!listed[k])
            ao_error_add(err, AO_ERR_INPUT, "%s: %s.%s: a method that ssao.method does not list",
                         file, p->renderers[k].kind == SWEEP_RENDERER_SHADER ? "ssao.custom"
                                                                             : "renderers",
                         p->renderers[k].name);
    for (int m = SSAO_METHOD_SSAO + 1; m < SSAO_METHOD_COUNT; m++) {
        int listed = 0;
        for (int k = 0; k < p->method_count; k++)
            listed |= (int)p->methods[k] == m;
        if (!listed && cJSON_GetObjectItemCaseSensitive(ss, ssao_method_name((ssao_method)m)))
            ao_error_add(err, AO_ERR_INPUT, "%s: ssao.%s: settings of a method that "
                         "ssao.method does not list", file, ssao_method_name((ssao_method)m));
    }
}

/* A method's lists and grid from its block (`name`: "ssao", "ssao.hbao",
 * ...); absent lists hold the method's default. */
static void read_method_axes(const sweep_plan *p, int km, const cJSON *block, const char *name,
                             const char *file, axis ax[AX_ALL], ao_error *err)
{
    if (km > SSAO_METHOD_SSAO && km < SSAO_METHOD_COUNT && block) {
        /* Its own block ("ssao.hbao"): its settings and what all share. */
        const ssao_method_info *mi = &SSAO_METHODS[km];
        const char *keys[SSAO_METHOD_MAX_PARAMS + 5] = {"noise", "blur", "radius_scale", "grid"};
        for (int k = 0; k < mi->param_count; k++)
            keys[4 + k] = mi->param[k].key;
        if (!cJSON_IsObject(block))
            ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected an object of lists", file, name);
        else
            jsonout_check_keys(block, keys, file, name, err);
    }
    const cJSON *params = km >= SSAO_METHOD_COUNT ? renderer_params(block) : NULL;
    char params_where[96]; /* "NAME.uniforms" or "NAME.params" */
    snprintf(params_where, sizeof params_where, "%s.%s", name,
             cJSON_GetObjectItemCaseSensitive(block, "uniforms") ? "uniforms" : "params");
    for (int a = 0; a < AX_ALL; a++) {
        int own = method_has_axis(p, km, a) || a == AX_RADIUS;
        int own_param = km >= SSAO_METHOD_COUNT && a >= AX_PARAM;
        const cJSON *from = own_param ? params : block;
        const cJSON *v = own && cJSON_IsObject(from)
                             ? cJSON_GetObjectItemCaseSensitive(from, axis_key(p, km, a))
                             : NULL;
        read_axis(p, v, km, a, own_param ? params_where : name, file, &ax[a], err);
    }
    const cJSON *grid = cJSON_IsObject(block) ? cJSON_GetObjectItemCaseSensitive(block, "grid") : NULL;
    if (!grid) {
        /* By default the sample counts, and for the design's SSAO its
         * noise and blur; a renderer's own parameters, all of them. */
        for (int a = AX_PARAM; a < AX_ALL; a++) {
            const ssao_param *mp = method_param(km, a);
            ax[a].in_grid = km >= SSAO_METHOD_COUNT ? method_has_axis(p, km, a)
                                                    : mp && mp->converged > 0;
        }
        if (km < SSAO_METHOD_COUNT && SSAO_METHODS[km].kernel)
            ax[AX_NOISE].in_grid = ax[AX_BLUR].in_grid = 1;
        return;
    }
    if (!cJSON_IsArray(grid)) {
        ao_error_add(err, AO_ERR_INPUT, "%s: %s.grid: expected a list of keys", file, name);
        return;
    }
    int i = 0;
    for (const cJSON *g = grid->child; g; g = g->next, i++) {
        int found = 0;
        for (int a = 0; a < AX_ALL; a++)
            if ((method_has_axis(p, km, a) || a == AX_RADIUS) && cJSON_IsString(g) &&
                strcmp(g->valuestring, axis_key(p, km, a)) == 0)
                ax[a].in_grid = found = 1;
        if (!found) {
            char keys[400] = "";
            for (int a = 0; a < AX_ALL; a++)
                if (method_has_axis(p, km, a) || a == AX_RADIUS)
                    snprintf(keys + strlen(keys), sizeof keys - strlen(keys), "%s%s",
                             keys[0] ? ", " : "", axis_key(p, km, a));
            ao_error_add(err, AO_ERR_INPUT, "%s: %s.grid[%d]: not one of %s", file, name, i, keys);
        }
    }
}

/* A method's radii: the ssao block's, or a part of them in its own block
 * (each radius has its reference). */
static void method_radii(int m, const cJSON *block, const char *name, const char *path,
                         axis axes[][AX_ALL], ao_error *e)
{
    if (m == SSAO_METHOD_SSAO)
        return;
    const cJSON *rs = cJSON_IsObject(block) ? cJSON_GetObjectItemCaseSensitive(block, "radius_scale")
                                            : NULL;
    if (!rs) {
        axes[m][AX_RADIUS] = axes[SSAO_METHOD_SSAO][AX_RADIUS];
        return;
    }
    for (int i = 0; i < axes[m][AX_RADIUS].n; i++) {
        int found = 0;
        for (int k = 0; k < axes[SSAO_METHOD_SSAO][AX_RADIUS].n; k++)
            found |= axes[m][AX_RADIUS].v[i] == axes[SSAO_METHOD_SSAO][AX_RADIUS].v[k];
        if (!found)
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.radius_scale[%d]: %g is not in "
                         "ssao.radius_scale (each radius has its reference)", path, name, i,
                         axes[m][AX_RADIUS].v[i]);
    }
}

/* "ssao.seed": one seed, or a list: every setting is rendered with each. */
static void read_seeds(sweep_plan *p, const cJSON *v, const char *path, ao_error *err)
{
    double x;
    p->seeds[0] = SSAO_DEFAULT_SEED, p->seed_count = 1;
    if (v && cJSON_IsArray(v)) {
        int n = cJSON_GetArraySize(v), i = 0;
        if (n < 1 || n > 16)
            ao_error_add(err, AO_ERR_INPUT, "%s: ssao.seed: expected 1 to 16 seeds", path);
        p->seed_count = 0;
        for (const cJSON *c = v->child; c && i < 16; c = c->next, i++) {
            char w[48];
            snprintf(w, sizeof w, "ssao.seed[%d]", i);
            if (!jsonout_get_number(c, 0, RNG_SEED_MAX, 1, path, w, &x, err))
                continue;
            for (int k = 0; k < p->seed_count; k++)
                if (p->seeds[k] == (uint32_t)x)
                    ao_error_add(err, AO_ERR_INPUT, "%s: %s: seed %u is listed twice", path, w,
                                 (uint32_t)x);
            p->seeds[p->seed_count++] = (uint32_t)x;
        }
        if (p->seed_count == 0)
            p->seeds[0] = SSAO_DEFAULT_SEED, p->seed_count = 1;
    } else if (v && jsonout_get_number(v, 0, RNG_SEED_MAX, 1, path, "ssao.seed", &x, err)) {
        p->seeds[0] = (uint32_t)x;
    }
    p->seed = p->seeds[0];
}

/* "gl", "gpu": the GL backend the SSAO points are rendered and timed on. */
static void read_gl(sweep_plan *p, const cJSON *root, const char *path, ao_error *e)
{
    const cJSON *glv = cJSON_GetObjectItemCaseSensitive(root, "gl");
    const cJSON *gpuv = cJSON_GetObjectItemCaseSensitive(root, "gpu");
    if (glv || gpuv) {
        char gpu_text[32] = "";
        if (cJSON_IsNumber(gpuv))
            snprintf(gpu_text, sizeof gpu_text, "%g", gpuv->valuedouble);
        else if (cJSON_IsString(gpuv))
            snprintf(gpu_text, sizeof gpu_text, "%s", gpuv->valuestring);
        ssao_desc gd = {0};
        ao_error ge = {0};
        if ((glv && !cJSON_IsString(glv)) || (gpuv && !gpu_text[0]) ||
            ssao_gl_from_name(glv ? glv->valuestring : NULL, gpuv ? gpu_text : NULL, &gd, &ge) != 0)
            ao_error_add(e, AO_ERR_INPUT, "%s: gl, gpu: expected \"osmesa\" or \"egl\", and a "
                         "device index or \"surfaceless\"%s%s", path, ge.msg[0] ? ": " : "", ge.msg);
        p->gl = gd.gl, p->gpu = gd.gpu;
    }

}

sweep_plan *sweep_load(const char *path, ao_error *err)
{
    return sweep_load_max(path, 0, err);
}

static int check_plan(const sweep_plan *p, const char *path, ao_error *err);

sweep_plan *sweep_load_max(const char *path, int max_points, ao_error *err)
{
    cJSON *root = jsonout_read(path, FS_MAX_CONFIG, err);
    if (!root)
        return NULL;
    sweep_plan *p = calloc(1, sizeof *p);
    if (!p) {
        cJSON_Delete(root);
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    ao_error e = {0};
    static const char *const top_keys[] = {"description", "size", "scenes", "ssao",
                                           "reference", "converged", "gl", "gpu",
                                           "renderers", NULL};
    /* The ssao block: the design's settings, what all methods share, and
     * each other method's block by its name. */
    const char *ssao_keys[16 + 2 * SSAO_METHOD_COUNT] = {"radius_scale", "noise", "blur", "grid",
                                                         "repeat", "seed", "method", "custom"};
    int nk = 8;
    for (int k = 0; k < SSAO_METHODS[SSAO_METHOD_SSAO].param_count; k++)
        ssao_keys[nk++] = SSAO_METHODS[SSAO_METHOD_SSAO].param[k].key;
    for (int m = SSAO_METHOD_SSAO + 1; m < SSAO_METHOD_COUNT; m++)
        ssao_keys[nk++] = SSAO_METHODS[m].name;
    static const char *const ref_keys[] = {"stderr", "max_spp", "seed", NULL};
    static const char *const conv_keys[] = {"kernel", NULL};
    snprintf(p->source, sizeof p->source, "%s", path);
    jsonout_check_keys(root, top_keys, path, "", &e);
    const cJSON *desc = cJSON_GetObjectItemCaseSensitive(root, "description");
    if (desc && !cJSON_IsString(desc))
        ao_error_add(&e, AO_ERR_INPUT, "%s: description: expected a string", path);
    else if (desc)
        snprintf(p->description, sizeof p->description, "%s", desc->valuestring);
    int width = 320, height = 180;
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(root, "size");
    if (v)
        read_size(v, path, "size", &width, &height, &e);

    /* SSAO lists. */
    axis axes[KM_COUNT][AX_ALL] = {{{0}}};
    const cJSON *ss = cJSON_GetObjectItemCaseSensitive(root, "ssao");
    /* No ssao block: the default sweep's grid (reports/sweeps/default.json
     * spells out the same; a test holds them equal), not two points. */
    cJSON *grid_default = ss ? NULL : cJSON_Parse(SWEEP_DEFAULT_SSAO);
    if (!ss)
        ss = grid_default;
    else
        jsonout_check_keys(ss, ssao_keys, path, "ssao", &e);
    char sweep_dir[1024];
    dir_of(path, sweep_dir, sizeof sweep_dir);
    const cJSON *own_blocks[SWEEP_MAX_RENDERERS] = {0};
    read_own_renderers(p, cJSON_GetObjectItemCaseSensitive(ss, "custom"),
                       cJSON_GetObjectItemCaseSensitive(root, "renderers"), sweep_dir, path,
                       own_blocks, &e);
    read_methods(p, ss, path, &e);
    for (int m = 0; m < SSAO_METHOD_COUNT + p->renderer_count; m++) {
        const sweep_renderer *r = m >= SSAO_METHOD_COUNT ? &p->renderers[m - SSAO_METHOD_COUNT] : NULL;
        const cJSON *block = m == SSAO_METHOD_SSAO ? ss
                             : r ? own_blocks[m - SSAO_METHOD_COUNT]
                                 : cJSON_GetObjectItemCaseSensitive(ss, ssao_method_name((ssao_method)m));
        char name[96];
        if (r)
            snprintf(name, sizeof name, "%s.%s",
                     r->kind == SWEEP_RENDERER_SHADER ? "ssao.custom" : "renderers", r->name);
        else
            snprintf(name, sizeof name, m == SSAO_METHOD_SSAO ? "ssao" : "ssao.%s",
                     ssao_method_name((ssao_method)m));
        read_method_axes(p, m, block, name, path, axes[m], &e);
        method_radii(m, block, name, path, axes, &e);
        if (r)
            read_renderer_converged(&p->renderers[m - SSAO_METHOD_COUNT], block, axes[m], path,
                                    name, &e);
    }
    double x;
    p->repeat = 3;
    if ((v = cJSON_GetObjectItemCaseSensitive(ss, "repeat")) &&
        jsonout_get_number(v, 1, 1000, 1, path, "ssao.repeat", &x, &e))
        p->repeat = (int)x;
    read_seeds(p, cJSON_GetObjectItemCaseSensitive(ss, "seed"), path, &e);

    read_gl(p, root, path, &e);

    /* Reference and converged SSAO. */
    p->ref_stderr = 0.01, p->ref_max_spp = 1024, p->ref_seed = RTAO_DEFAULT_SEED, p->converged_kernel = 1024;
    const cJSON *ref = cJSON_GetObjectItemCaseSensitive(root, "reference");
    if (ref && jsonout_check_keys(ref, ref_keys, path, "reference", &e)) {
        if ((v = cJSON_GetObjectItemCaseSensitive(ref, "stderr")) &&
            jsonout_get_number(v, 1e-5, 0.5, 0, path, "reference.stderr", &x, &e))
            p->ref_stderr = x;
        if ((v = cJSON_GetObjectItemCaseSensitive(ref, "max_spp")) &&
            jsonout_get_number(v, 16, 1 << 20, 1, path, "reference.max_spp", &x, &e))
            p->ref_max_spp = (int)x;
        if ((v = cJSON_GetObjectItemCaseSensitive(ref, "seed")) &&
            jsonout_get_number(v, 0, RNG_SEED_MAX, 1, path, "reference.seed", &x, &e))
            p->ref_seed = (uint32_t)x;
    }
    const cJSON *conv = cJSON_GetObjectItemCaseSensitive(root, "converged");
    if (conv && jsonout_check_keys(conv, conv_keys, path, "converged", &e) &&
        (v = cJSON_GetObjectItemCaseSensitive(conv, "kernel")) &&
        jsonout_get_number(v, 16, 65536, 1, path, "converged.kernel", &x, &e))
        p->converged_kernel = (int)x;

    /* Scenes: paths relative to the sweep file. */
    const cJSON *scenes = cJSON_GetObjectItemCaseSensitive(root, "scenes");
    if (!cJSON_IsArray(scenes) || cJSON_GetArraySize(scenes) < 1) {
        ao_error_add(&e, AO_ERR_INPUT, "%s: scenes: expected a list of at least one scene", path);
    } else {
        char base[1024];
        dir_of(path, base, sizeof base);
        int i = 0;
        for (const cJSON *s = scenes->child; s; s = s->next, i++)
            read_scene(p, s, i, path, base, width, height, &e);
    }
    cJSON_Delete(root);
    cJSON_Delete(grid_default);
    if (e.code) {
        ao_error_set(err, e.code, "%s", e.msg);
        sweep_plan_destroy(p);
        return NULL;
    }
    /* Each scene loaded, its view resolved and its declarations read, every
     * problem of every scene at once, before anything is rendered or
     * written. */
    snprintf(p->version, sizeof p->version, "%s", SSAOVAL_VERSION);
    snprintf(p->build, sizeof p->build, "%s", ssaoval_build_id);
    ao_error all = {0};
    for (int si = 0; si < p->scene_count; si++)
        if (describe_scene(p, si, &all) != 0 && all.code == AO_ERR_INTERNAL)
            break;
    if (all.code) {
        ao_error_set(err, all.code, "%s", all.msg);
        sweep_plan_destroy(p);
        return NULL;
    }
    point_set ps = {.max_points = max_points > 0 ? max_points : SWEEP_MAX_POINTS};
    for (int si = 0; si < p->scene_count; si++)
        if (!expand_scene(p, &ps, si, axes, &p->scenes[si])) {
            if (ps.over)
                ao_error_set(err, AO_ERR_INPUT, "%s: the plan has more than %d points (the "
                             "limit; --max-points N allows more)", path, ps.max_points);
            else
                ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
            free(ps.slots);
            sweep_plan_destroy(p);
            return NULL;
        }
    free(ps.slots);
    /* Every point through the same checks as a plan read back (and so as
     * render's flags): one validation path for settings. */
    if (check_plan(p, path, err) != 0) {
        sweep_plan_destroy(p);
        return NULL;
    }
    return p;
}

void sweep_plan_destroy(sweep_plan *p)
{
    if (!p)
        return;
    free(p->scenes);
    free(p->points);
    free(p);
}

void sweep_point_path(const char *dir, const sweep_plan *p, const sweep_point *pt,
                      const char *suffix, char *out, size_t size)
{
    snprintf(out, size, "%s/points/%s/%s%s", dir, p->scenes[pt->scene].name, pt->id, suffix);
}

/* ---- plan.json: the expanded plan, what resume, merge and report read --- */

/* Its fields, each written and read back through one table. */
#define PLAN_NUMBERS(X) \
    X(repeat) X(seed) X(converged_kernel) X(ref_stderr) X(ref_max_spp) X(ref_seed) X(gl) X(gpu)
#define SCENE_NUMBERS(X) X(width) X(height) X(ao_radius)
#define SCENE_STRINGS(X) \
    X(name) X(path) X(view) X(camera) X(pose) X(measures) X(metrics) X(params) X(description) \
    X(scene_hash) X(camera_world)
#define POINT_NUMBERS(X) X(scene) SWEEP_POINT_NUMBERS(X)
#define PUT_NUMBER(f) cJSON_AddNumberToObject(j, #f, (double)q->f);
#define PUT_STRING(f) cJSON_AddStringToObject(j, #f, q->f);

/* A renderer of the sweep's own, as plan.json keeps it: what joins compare
 * and reports name. Its command is kept to be read, never run from here
 * (a plan is read from a folder anyone may have edited). */
#define RENDERER_NUMBERS(X) X(kind) X(param_count) X(has_converged) X(converged_kernel) \
    X(argc) X(decode_srgb) X(timeout) X(repeat)
#define RENDERER_STRINGS(X) X(name) X(pipe) X(fragment) X(output) X(channel) X(timing) \
    X(source_hash)

static cJSON *renderer_to_json(const sweep_renderer *q)
{
    cJSON *j = cJSON_CreateObject();
    RENDERER_STRINGS(PUT_STRING)
    RENDERER_NUMBERS(PUT_NUMBER)
    cJSON *a = cJSON_AddArrayToObject(j, "params");
    cJSON *d = cJSON_AddArrayToObject(j, "defaults");
    cJSON *c = cJSON_AddArrayToObject(j, "converged");
    for (int k = 0; k < q->param_count; k++) {
        cJSON_AddItemToArray(a, cJSON_CreateString(q->params[k]));
        cJSON_AddItemToArray(d, cJSON_CreateNumber(q->defaults[k]));
        cJSON_AddItemToArray(c, cJSON_CreateNumber(q->converged[k]));
    }
    cJSON *v = cJSON_AddArrayToObject(j, "command");
    for (int k = 0; k < q->argc; k++)
        cJSON_AddItemToArray(v, cJSON_CreateString(q->argv[k]));
    return j;
}

int sweep_write_plan(const sweep_plan *p, const char *dir, ao_error *err)
{
    cJSON *o = cJSON_CreateObject();
    {
        cJSON *j = o;
        const sweep_plan *q = p;
        cJSON_AddNumberToObject(j, "format", SWEEP_PLAN_FORMAT);
        PUT_STRING(source)
        PUT_STRING(description)
        PUT_STRING(version)
        PUT_STRING(build)
        PLAN_NUMBERS(PUT_NUMBER)
        cJSON *seeds = cJSON_AddArrayToObject(j, "seeds");
        for (int k = 0; k < q->seed_count; k++)
            cJSON_AddItemToArray(seeds, cJSON_CreateNumber(q->seeds[k]));
        cJSON *methods = cJSON_AddArrayToObject(j, "methods");
        for (int k = 0; k < q->method_count; k++)
            cJSON_AddItemToArray(methods, cJSON_CreateString(ssao_method_name(q->methods[k])));
        cJSON *rs = cJSON_AddArrayToObject(j, "renderers");
        for (int k = 0; k < q->renderer_count; k++)
            cJSON_AddItemToArray(rs, renderer_to_json(&q->renderers[k]));
    }
    cJSON *sc = cJSON_AddArrayToObject(o, "scenes");
    for (int i = 0; i < p->scene_count; i++) {
        const sweep_scene *q = &p->scenes[i];
        cJSON *j = cJSON_CreateObject();
        SCENE_STRINGS(PUT_STRING)
        SCENE_NUMBERS(PUT_NUMBER)
        cJSON_AddItemToArray(sc, j);
    }
    cJSON *pts = cJSON_AddArrayToObject(o, "points");
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        cJSON *j = cJSON_CreateObject();
        PUT_STRING(id)
        POINT_NUMBERS(PUT_NUMBER)
        const sweep_renderer *r = sweep_point_renderer(p, q);
        int n = r ? r->param_count : SSAO_METHODS[q->method].param_count;
        cJSON *pa = cJSON_AddArrayToObject(j, "params");
        for (int k = 0; k < n; k++)
            cJSON_AddItemToArray(pa, cJSON_CreateNumber(q->params[k]));
        cJSON_AddItemToArray(pts, j);
    }
    char path[1200];
    snprintf(path, sizeof path, "%s/plan.json", dir);
    int rc = jsonout_write(o, path, err);
    cJSON_Delete(o);
    return rc;
}

/* A number of plan.json; 0 when absent or not a finite number (never NaN:
 * many of these land in ints). */
static double num(const cJSON *o, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsNumber(v) && isfinite(v->valuedouble) && fabs(v->valuedouble) < 4.3e9
               ? v->valuedouble : 0.0;
}

static void str(const cJSON *o, const char *k, char *out, size_t size)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    snprintf(out, size, "%s", cJSON_IsString(v) ? v->valuestring : "");
}

/* A name that is safe as one folder or file name (points/NAME/ID.exr). */
static int file_name_safe(const char *s)
{
    return s[0] && !strchr(s, '/') && strcmp(s, ".") != 0 && strcmp(s, "..") != 0;
}

/* A plan is read from a folder anyone may have edited: its values must be
 * in the domains the planner gives them (every point's settings through
 * ssao_desc_check, the check every render flag goes through), and its
 * names safe as folder names (a merge writes points/NAME/ID.*). */
static int check_plan(const sweep_plan *p, const char *path, ao_error *err)
{
    for (int i = 0; i < p->scene_count; i++) {
        const sweep_scene *s = &p->scenes[i];
        const char *why = !file_name_safe(s->name) ? "name: not a file name"
                          : s->width < 1 || s->height < 1 || s->width > IMAGE_MAX_SIDE ||
                                  s->height > IMAGE_MAX_SIDE
                              ? "width, height: outside 1..16384"
                          : !(s->ao_radius > 0 && s->ao_radius <= 1e9) ? "ao_radius: not in (0, 1e9]"
                                                                        : NULL;
        if (why) {
            ao_error_set(err, AO_ERR_INPUT, "%s: scenes[%d].%s", path, i, why);
            return -1;
        }
    }
    for (int i = 0; i < p->renderer_count; i++) {
        const sweep_renderer *r = &p->renderers[i];
        int ok = is_identifier(r->name) && r->param_count >= 0 &&
                 (r->kind == SWEEP_RENDERER_SHADER || r->kind == SWEEP_RENDERER_COMMAND);
        for (int k = 0; ok && k < r->param_count; k++)
            ok = is_identifier(r->params[k]);
        if (!ok) {
            ao_error_set(err, AO_ERR_INPUT, "%s: renderers[%d]: a name, kind or parameter that "
                         "ssaoval never writes", path, i);
            return -1;
        }
    }
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *q = &p->points[i];
        if (!file_name_safe(q->id)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d].id: not a file name", path, i);
            return -1;
        }
        if (q->renderer < 0 || q->renderer > p->renderer_count) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s).renderer: not one of the plan's",
                         path, i, q->id);
            return -1;
        }
        const sweep_renderer *r = sweep_point_renderer(p, q);
        if (r && r->kind == SWEEP_RENDERER_COMMAND) {
            /* Its settings are its parameters: the built-in ones are not its. */
            if (!(q->radius > 0 && q->radius <= 1e9)) {
                ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s): radius: not in (0, 1e9]",
                             path, i, q->id);
                return -1;
            }
            continue;
        }
        ao_error e = {0};
        /* A user shader's kernel: 0 would mean "the default", which a plan,
         * all of whose settings are explicit, never writes. */
        if (r && q->kernel < 1)
            ao_error_set(&e, AO_ERR_INPUT, "kernel: a count below 1");
        ssao_desc d = ssao_desc_resolve(sweep_point_desc(q));
        if (e.code || !(q->radius > 0 && q->radius <= 1e9) || ssao_desc_check(&d, &e) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d] (%s): %s", path, i, q->id,
                         e.code ? e.msg : "radius: not in (0, 1e9]");
            return -1;
        }
    }
    return 0;
}

#define GET_NUMBER(f) q->f = num(j, #f);
#define GET_STRING(f) str(j, #f, q->f, sizeof q->f);

static void renderer_from_json(const cJSON *j, sweep_renderer *q)
{
    memset(q, 0, sizeof *q);
    RENDERER_STRINGS(GET_STRING)
    RENDERER_NUMBERS(GET_NUMBER)
    if (q->param_count < 0 || q->param_count > SWEEP_MAX_PARAMS)
        q->param_count = -1; /* check_plan refuses it */
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(j, "params");
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(j, "defaults");
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(j, "converged");
    for (int k = 0; k < q->param_count; k++) {
        const cJSON *ak = cJSON_GetArrayItem(a, k), *dk = cJSON_GetArrayItem(d, k),
                    *ck = cJSON_GetArrayItem(c, k);
        snprintf(q->params[k], sizeof q->params[k], "%s", cJSON_IsString(ak) ? ak->valuestring : "");
        q->defaults[k] = cJSON_IsNumber(dk) && isfinite(dk->valuedouble) ? dk->valuedouble : 0;
        q->converged[k] = cJSON_IsNumber(ck) && isfinite(ck->valuedouble) ? ck->valuedouble : 0;
    }
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, "command");
    if (q->argc < 0 || q->argc > SWEEP_MAX_ARGS)
        q->argc = 0;
    for (int k = 0; k < q->argc; k++) {
        const cJSON *w = cJSON_GetArrayItem(v, k);
        snprintf(q->argv[k], sizeof q->argv[k], "%s", cJSON_IsString(w) ? w->valuestring : "");
    }
}

sweep_plan *sweep_load_plan(const char *dir, ao_error *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/plan.json", dir);
    cJSON *o = jsonout_read(path, FS_MAX_JSON, err);
    if (!o)
        return NULL;
    /* A plan of another format stores settings another way: refused by
     * name, never half-read. */
    const cJSON *fv = cJSON_GetObjectItemCaseSensitive(o, "format");
    if (!cJSON_IsNumber(fv) || fv->valuedouble != SWEEP_PLAN_FORMAT) {
        ao_error_set(err, AO_ERR_INPUT, "%s: format: %s, not %d (plan.json of %s; this ssaoval "
                     "reads only its own: run the sweep again into a new folder)", path,
                     cJSON_IsNumber(fv) ? "another" : "none", SWEEP_PLAN_FORMAT,
                     cJSON_IsNumber(fv) ? "another ssaoval"
                                        : "an ssaoval before the method table");
        cJSON_Delete(o);
        return NULL;
    }
    sweep_plan *p = calloc(1, sizeof *p);
    if (!p) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        cJSON_Delete(o);
        return NULL;
    }
    const cJSON *sc = cJSON_GetObjectItemCaseSensitive(o, "scenes");
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(o, "points");
    int ns = cJSON_GetArraySize(sc), np = cJSON_GetArraySize(pts);
    p->scenes = calloc((size_t)(ns ? ns : 1), sizeof *p->scenes);
    p->points = calloc((size_t)(np ? np : 1), sizeof *p->points);
    if (!cJSON_IsArray(sc) || !cJSON_IsArray(pts) || ns < 1 || !p->scenes || !p->points) {
        ao_error_set(err, AO_ERR_INPUT, "%s: scenes, points: not a plan written by ssaoval sweep",
                     path);
        cJSON_Delete(o);
        sweep_plan_destroy(p);
        return NULL;
    }
    {
        const cJSON *j = o;
        sweep_plan *q = p;
        GET_STRING(source)
        GET_STRING(description)
        GET_STRING(version)
        GET_STRING(build)
        PLAN_NUMBERS(GET_NUMBER)
        const cJSON *seeds = cJSON_GetObjectItemCaseSensitive(j, "seeds");
        for (const cJSON *k = cJSON_IsArray(seeds) ? seeds->child : NULL; k && q->seed_count < 16;
             k = k->next)
            q->seeds[q->seed_count++] = cJSON_IsNumber(k) ? (uint32_t)k->valuedouble : 0;
        const cJSON *methods = cJSON_GetObjectItemCaseSensitive(j, "methods");
        for (const cJSON *k = cJSON_IsArray(methods) ? methods->child : NULL;
             k && q->method_count < SSAO_METHOD_COUNT; k = k->next)
            if (cJSON_IsString(k) && ssao_method_from_name(k->valuestring,
                                                          &q->methods[q->method_count]) == 0)
                q->method_count++;
        const cJSON *rs = cJSON_GetObjectItemCaseSensitive(j, "renderers");
        for (const cJSON *k = cJSON_IsArray(rs) ? rs->child : NULL;
             k && q->renderer_count < SWEEP_MAX_RENDERERS; k = k->next)
            renderer_from_json(k, &q->renderers[q->renderer_count++]);
        if (q->method_count == 0 && q->renderer_count == 0) /* a plan from before methods */
            q->methods[0] = SSAO_METHOD_SSAO, q->method_count = 1;
    }
    for (const cJSON *j = sc->child; j; j = j->next) {
        sweep_scene *q = &p->scenes[p->scene_count++];
        SCENE_STRINGS(GET_STRING)
        SCENE_NUMBERS(GET_NUMBER)
    }
    for (const cJSON *j = pts->child; j; j = j->next) {
        sweep_point *q = &p->points[p->point_count++];
        GET_STRING(id)
        POINT_NUMBERS(GET_NUMBER)
        const cJSON *pa = cJSON_GetObjectItemCaseSensitive(j, "params");
        int k = 0;
        for (const cJSON *v = cJSON_IsArray(pa) ? pa->child : NULL; v && k < SWEEP_MAX_PARAMS;
             v = v->next)
            q->params[k++] = cJSON_IsNumber(v) && isfinite(v->valuedouble) ? v->valuedouble : 0;
        if (q->scene < 0 || q->scene >= p->scene_count || !q->id[0]) {
            ao_error_set(err, AO_ERR_INPUT, "%s: points[%d]: bad scene or id", path,
                         p->point_count - 1);
            cJSON_Delete(o);
            sweep_plan_destroy(p);
            return NULL;
        }
    }
    cJSON_Delete(o);
    if (check_plan(p, path, err) != 0) {
        sweep_plan_destroy(p);
        return NULL;
    }
    return p;
}

/* ---- joining results ---------------------------------------------------- */

int sweep_plan_joinable(const sweep_plan *a, const sweep_plan *b, sweep_join how, char *what,
                        size_t size)
{
#define DIFF(...) return snprintf(what, size, __VA_ARGS__), -1
    if (how != SWEEP_JOIN_BASELINE && strcmp(a->version, b->version) != 0)
        DIFF("version: %s here, %s there", a->version, b->version);
    /* Another build may render other numbers under the same version: its
     * points are not this one's (resume and merge refuse; a baseline may
     * come from another build, which is what it is for). */
    if (how != SWEEP_JOIN_BASELINE && strcmp(a->build, b->build) != 0)
        DIFF("build: %s here, %s there (another ssaoval build: its shaders or code differ)",
             a->build[0] ? a->build : "none recorded", b->build[0] ? b->build : "none recorded");
    if (a->scene_count != b->scene_count)
        DIFF("scenes: %d here, %d there", a->scene_count, b->scene_count);
    for (int i = 0; i < a->scene_count; i++) {
        const sweep_scene *x = &a->scenes[i], *y = &b->scenes[i];
        if (strcmp(x->name, y->name) != 0)
            DIFF("scenes[%d].name: %s here, %s there", i, x->name, y->name);
        if (strcmp(x->scene_hash, y->scene_hash) != 0)
            DIFF("scenes[%d] (%s): the scene's files differ (content hash %s here, %s there)", i,
                 x->name, x->scene_hash, y->scene_hash);
        if (x->width != y->width || x->height != y->height)
            DIFF("scenes[%d] (%s).size: %dx%d here, %dx%d there", i, x->name, x->width,
                 x->height, y->width, y->height);
        if (strcmp(x->camera_world, y->camera_world) != 0)
            DIFF("scenes[%d] (%s): the camera differs (%s here, %s there)", i, x->name,
                 x->camera_world, y->camera_world);
        if (x->ao_radius != y->ao_radius)
            DIFF("scenes[%d] (%s): radius %.9g here, %.9g there", i, x->name, x->ao_radius,
                 y->ao_radius);
    }
    if (a->ref_stderr != b->ref_stderr || a->ref_max_spp != b->ref_max_spp ||
        a->ref_seed != b->ref_seed)
        DIFF("reference: stderr %g, max_spp %d, seed %u here; %g, %d, %u there", a->ref_stderr,
             a->ref_max_spp, a->ref_seed, b->ref_stderr, b->ref_max_spp, b->ref_seed);
    if (a->seed_count != b->seed_count || memcmp(a->seeds, b->seeds, (size_t)a->seed_count * sizeof *a->seeds))
        DIFF("ssao.seed: %d seeds from %u here, %d from %u there", a->seed_count, a->seeds[0],
             b->seed_count, b->seeds[0]);
    if (a->converged_kernel != b->converged_kernel)
        DIFF("converged.kernel: %d here, %d there", a->converged_kernel, b->converged_kernel);
    if (how == SWEEP_JOIN_BASELINE)
        return 0;
    if (a->repeat != b->repeat)
        DIFF("ssao.repeat: %d here, %d there", a->repeat, b->repeat);
    if (a->gl != b->gl || a->gpu != b->gpu)
        DIFF("gl, gpu: timed on another backend or device (%s %d here, %s %d there)",
             a->gl == SSAO_GL_EGL ? "egl" : "osmesa", a->gpu, b->gl == SSAO_GL_EGL ? "egl" : "osmesa",
             b->gpu);
    if (a->renderer_count != b->renderer_count)
        DIFF("methods of the sweep's own: %d here, %d there", a->renderer_count, b->renderer_count);
    for (int i = 0; i < a->renderer_count; i++) {
        const sweep_renderer *x = &a->renderers[i], *y = &b->renderers[i];
        if (strcmp(x->name, y->name) != 0 || x->kind != y->kind || x->param_count != y->param_count)
            DIFF("renderers[%d]: %s here, %s there", i, x->name, y->name);
        /* Shards of one sweep come from one shader and one command; a
         * resume renders the points of an edited one again instead. */
        if (how == SWEEP_JOIN_SAME && strcmp(x->source_hash, y->source_hash) != 0)
            DIFF("%s: its sources differ (hash %s here, %s there: the shader, pipe or script "
                 "was edited)", x->name, x->source_hash, y->source_hash);
    }
    if (a->point_count != b->point_count)
        DIFF("points: %d here, %d there", a->point_count, b->point_count);
    for (int i = 0; i < a->point_count; i++) {
        const sweep_point *x = &a->points[i], *y = &b->points[i];
        if (x->scene != y->scene || strcmp(x->id, y->id) != 0 || x->radius != y->radius ||
            !sweep_same_settings(x, y, 1))
            DIFF("points[%d]: %s/%s here, %s/%s there", i, a->scenes[x->scene].name, x->id,
                 b->scenes[y->scene].name, y->id);
    }
    return 0;
#undef DIFF
}
