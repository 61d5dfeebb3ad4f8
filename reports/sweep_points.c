/* sweep_points: a sweep's points: their settings, ids and axes, and the
 * expansion of a sweep file's lists into them (reports/sweep.h). */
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

#include "sweep_internal.h"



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

/* Whether a command's words or image name {seed} or {camera} (whose JSON
 * holds the seed). */
static int command_reads_seed(const sweep_renderer *r)
{
    for (int k = 0; k <= r->argc; k++) {
        const char *w = k < r->argc ? r->argv[k] : r->output;
        if (strstr(w, "{seed}") || strstr(w, "{camera}"))
            return 1;
    }
    return 0;
}

int sweep_point_seeded(const sweep_plan *p, const sweep_point *q, double *typical,
                       const char **why)
{
    const sweep_renderer *r = sweep_point_renderer(p, q);
    const ssao_method_info *mi = ssao_method_get(r ? SSAO_METHOD_SSAO : q->method);
    int seeded;
    const char *w;
    if (r && r->kind == SWEEP_RENDERER_COMMAND) {
        seeded = command_reads_seed(r);
        w = seeded ? "its command reads the seed ({seed} or {camera})"
                   : "its command reads neither {seed} nor {camera}: every seed runs the same command";
    } else if (r) {
        seeded = 1, w = "a shader of the sweep's own, given the seed's kernel and rotation noise";
    } else if (mi->random_kernel) {
        seeded = 1, w = "its hemisphere kernel is drawn from the seed";
    } else {
        seeded = q->noise > 0;
        w = seeded ? "its 4x4 rotation noise is drawn from the seed"
                   : "no random kernel and the rotation noise off: every seed draws the same image";
    }
    if (typical)
        *typical = seeded ? mi->seed_spread : 0;
    if (why)
        *why = w;
    return seeded;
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
                   .blur_size = q->blur, .seed = q->seed, .accumulate = q->accumulate,
                   .noise_per_frame = q->noise_per_frame};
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
           a->accumulate == b->accumulate && a->noise_per_frame == b->noise_per_frame &&
           (!with_seed || a->seed == b->seed);
}

static const char *const AXIS_KEYS[AX_PARAM] = {"radius_scale", "noise", "blur", "kernel",
                                                "accumulate", "noise_per_frame"};

/* The built-in method's table parameter of axis a, or NULL. */
const ssao_param *sweep_method_param(int km, int a)
{
    if (km >= SSAO_METHOD_COUNT || a < AX_PARAM)
        return NULL;
    const ssao_method_info *mi = &SSAO_METHODS[km];
    return a - AX_PARAM < mi->param_count ? &mi->param[a - AX_PARAM] : NULL;
}

/* The axes of each method, in its block of the sweep file ("ssao", or
 * "hbao" and the others inside it); radius_scale is the ssao block's for all. */
int sweep_has_axis(const sweep_plan *p, int km, int a)
{
    if (km >= SSAO_METHOD_COUNT) {
        const sweep_renderer *r = &p->renderers[km - SSAO_METHOD_COUNT];
        if (a >= AX_PARAM)
            return a - AX_PARAM < r->param_count;
        /* A shader may read the design's kernel and noise and be blurred;
         * a command draws what it draws. */
        return a == AX_RADIUS || r->kind == SWEEP_RENDERER_SHADER;
    }
    return a == AX_RADIUS || a == AX_NOISE || a == AX_BLUR || AX_MOTION(a) ||
           sweep_method_param(km, a) != NULL;
}

const char *sweep_axis_key(const sweep_plan *p, int km, int a)
{
    if (a < AX_PARAM)
        return AXIS_KEYS[a];
    if (km >= SSAO_METHOD_COUNT)
        return p->renderers[km - SSAO_METHOD_COUNT].params[a - AX_PARAM];
    const ssao_param *mp = sweep_method_param(km, a);
    return mp ? mp->key : "";
}

static double point_value(const sweep_point *d, int a)
{
    switch (a) {
    case AX_RADIUS: return d->radius_scale;
    case AX_NOISE: return d->noise;
    case AX_BLUR: return d->blur;
    case AX_KERNEL: return d->kernel;
    case AX_ACCUM: return d->accumulate;
    case AX_NPF: return d->noise_per_frame;
    default: return d->params[a - AX_PARAM];
    }
}

static sweep_point kind_point(const sweep_plan *p, int km, uint32_t seed)
{
    return km >= SSAO_METHOD_COUNT ? renderer_point(p, km - SSAO_METHOD_COUNT, seed)
                                   : sweep_method_point((ssao_method)km, seed);
}

double sweep_design_value(const sweep_plan *p, int km, int a)
{
    sweep_point d = kind_point(p, km, 0);
    return point_value(&d, a);
}

/* One list of values: numbers, "off" for noise and blur, names for the
 * range check. `block` names where it is ("ssao", "ssao.hbao", ...). */
void sweep_read_axis(const sweep_plan *p, const cJSON *v, int km, int a, const char *block,
                      const char *file, axis *ax, ao_error *err)
{
    char where[128];
    snprintf(where, sizeof where, "%s.%s", block, sweep_axis_key(p, km, a));
    ax->key = sweep_axis_key(p, km, a);
    if (!v) {
        ax->v[0] = sweep_design_value(p, km, a), ax->n = 1;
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
        const ssao_param *mp = sweep_method_param(km, a);
        if (mp && mp->type == SSAO_PARAM_RANGE) {
            ssao_range k;
            if (!cJSON_IsString(e) || ssao_range_from_name(e->valuestring, &k) != 0) {
                ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected \"smooth\", \"hard\" or \"off\"",
                             file, w);
                continue;
            }
            x = k;
        } else if (a == AX_NPF) {
            if (!cJSON_IsBool(e)) {
                ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected true or false", file, w);
                continue;
            }
            x = cJSON_IsTrue(e);
        } else if (a == AX_ACCUM && cJSON_IsString(e)) {
            if (strcmp(e->valuestring, "off") != 0) {
                ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected this frame's weight in (0, 1] "
                             "or \"off\"", file, w);
                continue;
            }
            x = 0;
        } else if (a == AX_ACCUM) {
            /* The weight --accumulate takes: this frame's, in (0, 1]. */
            if (!jsonout_get_number(e, DBL_MIN, 1, 0, file, w, &x, err))
                continue;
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
    const ssao_param *mp = sweep_method_param(km, a);
    return mp && mp->scene_alias && strlist_has(d->params, mp->scene_alias);
}

/* Is point i's setting one a converged twin holds (not a sample count a
 * twin sets)? Only those go into a twin's id. */
static int held_setting(const sweep_plan *p, const sweep_point *pt, int k)
{
    if (pt->renderer)
        return !(p->renderers[pt->renderer - 1].converged_given & (1u << k));
    return !(SSAO_METHODS[pt->method].param[k].converged > 0);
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
        /* What it holds, where it is not the renderer's default. */
        for (int k = 0; k < r->param_count; k++)
            if (held_setting(p, pt, k) && pt->params[k] != r->defaults[k])
                ADD("-%s%g", r->params[k], pt->params[k]);
    } else {
        ADD("%s-rs%g", r->name, pt->radius_scale);
        if (r->kind == SWEEP_RENDERER_SHADER) {
            ADD("-k%d", pt->kernel);
            ADD(pt->noise < 0 ? "-noff" : "-n%d", pt->noise);
            ADD(pt->blur < 0 ? "-boff" : "-b%d", pt->blur);
            if (pt->noise_per_frame)
                ADD("-npf");
            if (pt->accumulate > 0)
                ADD("-acc%g", pt->accumulate);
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
        /* What it holds, where it is not the method's default. */
        for (int k = 0; k < mi->param_count; k++)
            if (held_setting(p, pt, k) && pt->params[k] != mi->param[k].def) {
                char v[40];
                ssao_param_format(&mi->param[k], pt->params[k], 0, v, sizeof v);
                ADD("-%s%s", mi->param[k].tag, v);
            }
    } else {
        for (int late = 0; late < 2; late++) {
            if (late) {
                ADD("-rs%g", pt->radius_scale);
                ADD(pt->noise < 0 ? "-noff" : "-n%d", pt->noise);
                ADD(pt->blur < 0 ? "-boff" : "-b%d", pt->blur);
                /* A path view's motion settings, where set. */
                if (pt->noise_per_frame)
                    ADD("-npf");
                if (pt->accumulate > 0)
                    ADD("-acc%g", pt->accumulate);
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
    h = mix(h, dbits(q->accumulate)), h = mix(h, (uint64_t)q->noise_per_frame);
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
    /* A tile drawn anew each frame is no tile when the rotation is off:
     * one point, not two of the same image. */
    sweep_point canon = *pt;
    if (canon.noise < 0)
        canon.noise_per_frame = 0;
    pt = &canon;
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
    case AX_ACCUM: pt->accumulate = x; break;
    case AX_NPF: pt->noise_per_frame = (int)x; break;
    default: pt->params[a - AX_PARAM] = x; break;
    }
}

/* A point's converged twin: the same method and setting with its sample
 * counts far beyond any setting's (the table's converged values; the
 * sweep's converged.kernel for the design's kernel; a renderer's own, the
 * values its "converged" names), no rotation and no blur, every other
 * setting held (falloff, bias, range check, a shader's other uniforms):
 * what this setting converges to, so that the distance to it is sampling
 * alone. One seed: a yardstick needs one. */
sweep_point sweep_point_twin(const sweep_plan *p, const sweep_point *q)
{
    sweep_point c = *q;
    /* Accumulation is a filter over frames, as the blur is over pixels:
     * the twin has neither (nor a tile to draw anew). */
    c.converged = 1, c.noise = -1, c.blur = -1, c.is_default = 0;
    c.accumulate = 0, c.noise_per_frame = 0;
    c.seed = p->seeds[0], c.first_seed = 1;
    if (c.renderer) {
        const sweep_renderer *r = &p->renderers[c.renderer - 1];
        for (int k = 0; k < r->param_count; k++)
            if (r->converged_given & (1u << k))
                c.params[k] = r->converged[k];
        if (r->kind == SWEEP_RENDERER_SHADER && r->converged_kernel > 0)
            c.kernel = r->converged_kernel;
        return c;
    }
    const ssao_method_info *mi = &SSAO_METHODS[c.method];
    for (int k = 0; k < mi->param_count; k++)
        if (mi->param[k].converged > 0)
            c.params[k] = mi->kernel && k == 0 ? p->converged_kernel : mi->param[k].converged;
    return c;
}

int sweep_point_twin_index(const sweep_plan *p, const sweep_point *q)
{
    if (q->renderer && !p->renderers[q->renderer - 1].has_converged)
        return -1;
    sweep_point c = sweep_point_twin(p, q);
    /* A scene's converged points come first (sweep_expand_scene). */
    for (int i = 0; i < p->point_count; i++) {
        const sweep_point *t = &p->points[i];
        if (t->scene != q->scene)
            continue;
        if (!t->converged)
            break;
        if (sweep_same_settings(t, &c, 1))
            return i;
    }
    return -1;
}


/* The points of one scene and method: the full product over the grid axes
 * (the others at the method's defaults), then each other axis varied alone
 * from those defaults. */
static int expand_method(sweep_plan *p, point_set *cap, int si, int km, const axis *axes_in,
                         const sweep_scene *sd)
{
    axis ax[AX_ALL];
    for (int a = 0; a < AX_ALL; a++) {
        ax[a] = axes_in[a];
        if (!sweep_has_axis(p, km, a) && a != AX_RADIUS)
            ax[a].v[0] = sweep_design_value(p, km, a), ax[a].n = 1, ax[a].in_grid = 0;
        /* The motion settings only on a path view. */
        if (AX_MOTION(a) && !sd->frames)
            ax[a].v[0] = 0, ax[a].n = 1, ax[a].in_grid = 0;
        /* A scene's "params" speak of the built-in settings; a renderer's
         * own are swept wherever it is. */
        if (sweep_has_axis(p, km, a) &&
            a < AX_PARAM + (km < SSAO_METHOD_COUNT ? SWEEP_MAX_PARAMS : 0) &&
            !scene_sweeps(sd, km, a, ax[a].key))
            ax[a].v[0] = sweep_design_value(p, km, a), ax[a].n = 1;
    }
    const sweep_point design = kind_point(p, km, p->seeds[0]);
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

/* Moves the converged points of [first, count) before the others, in
 * their order, and indexes the set again. */
static int converged_first(sweep_plan *p, point_set *ps, int first)
{
    int n = p->point_count - first, at = 0;
    sweep_point *tmp = malloc((size_t)(n > 0 ? n : 1) * sizeof *tmp);
    if (!tmp)
        return 0;
    for (int pass = 0; pass < 2; pass++)
        for (int i = first; i < p->point_count; i++)
            if (p->points[i].converged == !pass)
                tmp[at++] = p->points[i];
    memcpy(&p->points[first], tmp, (size_t)n * sizeof *tmp);
    free(tmp);
    memset(ps->slots, 0, ps->nslots * sizeof *ps->slots);
    for (int i = 0; i < p->point_count; i++)
        ps->slots[find_slot(p, ps, &p->points[i])] = i + 1;
    return 1;
}

/* Every method's points of one scene, then every setting whose image the
 * seed decides again with each further seed, then the converged twin of each (one seed: a yardstick
 * needs one); the twins first. */
int sweep_expand_scene(sweep_plan *p, point_set *cap, int si, axis axes[][AX_ALL],
                        const sweep_scene *sd)
{
    int first = p->point_count;
    /* The scene's own "methods", when it names them: the others are not
     * swept here. */
    const char *only = p->scenes[si].methods;
    for (int k = 0; k < p->method_count; k++)
        if ((!only[0] || strlist_has(only, ssao_method_name(p->methods[k]))) &&
            !expand_method(p, cap, si, (int)p->methods[k], axes[p->methods[k]], sd))
            return 0;
    for (int k = 0; k < p->renderer_count; k++)
        if ((!only[0] || strlist_has(only, p->renderers[k].name)) &&
            !expand_method(p, cap, si, SSAO_METHOD_COUNT + k, axes[SSAO_METHOD_COUNT + k], sd))
            return 0;
    int last = p->point_count;
    /* Further seeds only where a seed draws another image: elsewhere they
     * would measure a spread of 0 at the price of the point. */
    for (int k = 1; k < p->seed_count; k++)
        for (int i = first; i < last; i++) {
            if (!sweep_point_seeded(p, &p->points[i], NULL, NULL))
                continue;
            sweep_point pt = p->points[i];
            pt.seed = p->seeds[k], pt.first_seed = 0;
            if (!add_point(p, cap, &pt))
                return 0;
        }
    /* Every setting's converged twin (a renderer of the sweep's own only
     * when its "converged" says what converged is). */
    last = p->point_count;
    for (int i = first; i < last; i++) {
        const sweep_point *q = &p->points[i];
        if (q->renderer && !p->renderers[q->renderer - 1].has_converged)
            continue;
        sweep_point c = sweep_point_twin(p, q);
        if (!add_point(p, cap, &c))
            return 0;
    }
    /* The converged points first: a scene's yardsticks before its settings. */
    if (!converged_first(p, cap, first))
        return 0;
    const sweep_point design = sweep_design_point(p->seeds[0]);
    for (int i = first; i < p->point_count; i++) {
        sweep_point *pt = &p->points[i];
        pt->radius = pt->radius_scale * p->scenes[si].ao_radius;
        pt->is_default = !pt->converged && pt->first_seed && sweep_same_settings(pt, &design, 1);
    }
    return 1;
}
