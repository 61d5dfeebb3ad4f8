/* sweep_load: a sweep file, checked and expanded into a plan. */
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

#include "sweep_default.h"
#include "sweep_internal.h"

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
        const char *keys[SSAO_METHOD_MAX_PARAMS + 7] = {"noise", "blur", "radius_scale", "grid",
                                                        "accumulate", "noise_per_frame"};
        for (int k = 0; k < mi->param_count; k++)
            keys[6 + k] = mi->param[k].key;
        if (!cJSON_IsObject(block))
            ao_error_add(err, AO_ERR_INPUT, "%s: %s: expected an object of lists", file, name);
        else
            jsonout_check_keys(block, keys, file, name, err);
    }
    const cJSON *params = km >= SSAO_METHOD_COUNT ? sweep_renderer_params(block) : NULL;
    char params_where[96]; /* "NAME.uniforms" or "NAME.params" */
    snprintf(params_where, sizeof params_where, "%s.%s", name,
             cJSON_GetObjectItemCaseSensitive(block, "uniforms") ? "uniforms" : "params");
    for (int a = 0; a < AX_ALL; a++) {
        int own = sweep_has_axis(p, km, a) || a == AX_RADIUS;
        int own_param = km >= SSAO_METHOD_COUNT && a >= AX_PARAM;
        const cJSON *from = own_param ? params : block;
        const cJSON *v = own && cJSON_IsObject(from)
                             ? cJSON_GetObjectItemCaseSensitive(from, sweep_axis_key(p, km, a))
                             : NULL;
        sweep_read_axis(p, v, km, a, own_param ? params_where : name, file, &ax[a], err);
    }
    const cJSON *grid = cJSON_IsObject(block) ? cJSON_GetObjectItemCaseSensitive(block, "grid") : NULL;
    if (!grid) {
        /* By default the sample counts, and for the design's SSAO its
         * noise and blur; a renderer's own parameters, all of them. */
        for (int a = AX_PARAM; a < AX_ALL; a++) {
            const ssao_param *mp = sweep_method_param(km, a);
            ax[a].in_grid = km >= SSAO_METHOD_COUNT ? sweep_has_axis(p, km, a)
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
            if ((sweep_has_axis(p, km, a) || a == AX_RADIUS) && cJSON_IsString(g) &&
                strcmp(g->valuestring, sweep_axis_key(p, km, a)) == 0)
                ax[a].in_grid = found = 1;
        if (!found) {
            char keys[400] = "";
            for (int a = 0; a < AX_ALL; a++)
                if (sweep_has_axis(p, km, a) || a == AX_RADIUS)
                    snprintf(keys + strlen(keys), sizeof keys - strlen(keys), "%s%s",
                             keys[0] ? ", " : "", sweep_axis_key(p, km, a));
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

/* "ssao.seed": one seed, or a list: every setting is rendered with each;
 * absent, the seeds are raced: SWEEP_RACE_CAP of them from
 * SSAO_DEFAULT_SEED on are planned, and each setting gets as many as its
 * verdict needs (sweep_race). */
static void read_seeds(sweep_plan *p, const cJSON *v, const char *path, ao_error *err)
{
    double x;
    p->seeds[0] = SSAO_DEFAULT_SEED, p->seed_count = 1;
    p->race = !v;
    if (!v)
        for (p->seed_count = 0; p->seed_count < SWEEP_RACE_CAP; p->seed_count++)
            p->seeds[p->seed_count] = SSAO_DEFAULT_SEED + (uint32_t)p->seed_count;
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


void sweep_read_screen_space(const cJSON *v, rtao_ss_desc *ss, const char *file,
                             const char *where, ao_error *e)
{
    static const char *const keys[] = {"thickness", "guard_band", "layers", NULL};
    memset(ss, 0, sizeof *ss);
    if (cJSON_IsTrue(v)) {
        ss->on = 1;
        return;
    }
    if (cJSON_IsFalse(v))
        return;
    if (!cJSON_IsObject(v)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected true or an object of thickness, "
                     "guard_band and layers", file, where);
        return;
    }
    if (!jsonout_check_keys(v, keys, file, where, e))
        return;
    ss->on = 1;
    for (int list = 0; list < 3; list++) {
        const cJSON *l = cJSON_GetObjectItemCaseSensitive(v, keys[list]);
        if (!l)
            continue;
        char w[200];
        int n = 0;
        for (const cJSON *x = cJSON_IsArray(l) ? l->child : l; x; x = cJSON_IsArray(l) ? x->next : NULL) {
            snprintf(w, sizeof w, "%s.%s[%d]", where, keys[list], n);
            if (n == RTAO_SS_MAX_LIST) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: at most %d values", file, where,
                             keys[list], RTAO_SS_MAX_LIST);
                break;
            }
            double d;
            char *end = NULL;
            if (list == 0 && cJSON_IsString(x) && strcmp(x->valuestring, "inf") == 0) {
                ss->thickness[n++] = INFINITY;
            } else if (list == 0 && cJSON_IsString(x) &&
                       (d = strtod(x->valuestring, &end)) > 0 && isfinite(d) && end != x->valuestring &&
                       strcmp(end, "r") == 0) {
                /* A multiple of the view's radius: one setting for scenes of any scale. */
                ss->thickness_per_radius |= 1u << n;
                ss->thickness[n++] = d;
            } else if (list == 0 && cJSON_IsString(x)) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: '%s' is not \"inf\", a number (scene "
                             "units) or a multiple of the radius (\"0.5r\")", file, w,
                             x->valuestring);
            } else if (list == 0 && jsonout_get_number(x, 1e-12, 1e30, 0, file, w, &d, e))
                ss->thickness[n++] = d;
            else if (list == 1 && jsonout_get_number(x, 0, RTAO_SS_MAX_GUARD, 0, file, w, &d, e))
                ss->guard_band[n++] = d;
            else if (list == 2 && jsonout_get_number(x, 1, 2, 1, file, w, &d, e))
                ss->layers[n++] = (int)d;
        }
        *(list == 0 ? &ss->thickness_count : list == 1 ? &ss->guard_band_count : &ss->layers_count) = n;
    }
    char why[256];
    rtao_ss_desc plain = *ss;
    plain.thickness_per_radius = 0;
    if (rtao_ss_check(&plain, why, sizeof why) != 0)
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: %s", file, where, why);
}

cJSON *sweep_screen_space_json(const rtao_ss_desc *ss)
{
    cJSON *o = cJSON_CreateObject();
    cJSON *t = cJSON_AddArrayToObject(o, "thickness"), *g = cJSON_AddArrayToObject(o, "guard_band"),
          *l = cJSON_AddArrayToObject(o, "layers");
    for (int k = 0; k < ss->thickness_count; k++)
    {
        char r[40];
        snprintf(r, sizeof r, "%.17gr", ss->thickness[k]);
        cJSON_AddItemToArray(t, isinf(ss->thickness[k]) ? cJSON_CreateString("inf")
                                : ss->thickness_per_radius & (1u << k) ? cJSON_CreateString(r)
                                                                       : cJSON_CreateNumber(ss->thickness[k]));
    }
    for (int k = 0; k < ss->guard_band_count; k++)
        cJSON_AddItemToArray(g, cJSON_CreateNumber(ss->guard_band[k]));
    for (int k = 0; k < ss->layers_count; k++)
        cJSON_AddItemToArray(l, cJSON_CreateNumber(ss->layers[k]));
    return o;
}

/* "reference" and "converged": the reference's stopping rule and seed,
 * the screen-space truth, the design's converged kernel. */
static void read_reference(sweep_plan *p, const cJSON *root, const char *path, ao_error *e)
{
    static const char *const ref_keys[] = {"stderr", "max_spp", "seed", "screen_space",
                                           "path_stderr", "path_max_spp", NULL};
    static const char *const conv_keys[] = {"kernel", NULL};
    const cJSON *v;
    double x;
    p->ref_stderr = 0.01, p->ref_max_spp = 1024, p->ref_seed = RTAO_DEFAULT_SEED, p->converged_kernel = 1024;
    p->ref_path_stderr = SWEEP_PATH_STDERR, p->ref_path_max_spp = SWEEP_PATH_MAX_SPP;
    const cJSON *ref = cJSON_GetObjectItemCaseSensitive(root, "reference");
    if (ref && jsonout_check_keys(ref, ref_keys, path, "reference", e)) {
        /* The numbers, each in the range its reference flag takes. */
        const struct { const char *key, *where; double lo, hi; double *d; int *i; uint32_t *u; } nums[] = {
            {"stderr", "reference.stderr", 1e-5, 0.5, &p->ref_stderr, NULL, NULL},
            {"max_spp", "reference.max_spp", 16, 1 << 20, NULL, &p->ref_max_spp, NULL},
            /* A path's frames' truth must resolve a flicker: at 0.05 a frame
             * difference holds noise of 0.07, over every flicker the bundled
             * paths show (0.005 to 0.045); below 64 samples (the pilot's own)
             * no pixel reaches its target. A row whose change the truth still
             * cannot resolve says so (SWEEP_NOT_MEASURED_KEY), never 0. */
            {"path_stderr", "reference.path_stderr", 1e-5, SWEEP_PATH_STDERR_MAX, &p->ref_path_stderr, NULL, NULL},
            {"path_max_spp", "reference.path_max_spp", 64, 1 << 20, NULL, &p->ref_path_max_spp, NULL},
            {"seed", "reference.seed", 0, RNG_SEED_MAX, NULL, NULL, &p->ref_seed}};
        for (size_t k = 0; k < sizeof nums / sizeof *nums; k++)
            if ((v = cJSON_GetObjectItemCaseSensitive(ref, nums[k].key)) &&
                jsonout_get_number(v, nums[k].lo, nums[k].hi, !nums[k].d, path, nums[k].where, &x, e)) {
                if (nums[k].d)
                    *nums[k].d = x;
                else if (nums[k].i)
                    *nums[k].i = (int)x;
                else
                    *nums[k].u = (uint32_t)x;
            }
        if ((v = cJSON_GetObjectItemCaseSensitive(ref, "screen_space")))
            sweep_read_screen_space(v, &p->ref_ss, path, "reference.screen_space", e);
    }
    const cJSON *conv = cJSON_GetObjectItemCaseSensitive(root, "converged");
    if (conv && jsonout_check_keys(conv, conv_keys, path, "converged", e) &&
        (v = cJSON_GetObjectItemCaseSensitive(conv, "kernel")) &&
        jsonout_get_number(v, 16, 65536, 1, path, "converged.kernel", &x, e))
        p->converged_kernel = (int)x;
}

/* Each scene loaded, its view resolved and its declarations read (every
 * problem of every scene at once, before anything is rendered or
 * written), then every scene's points. */
static int expand_plan(sweep_plan *p, axis axes[][AX_ALL], int max_points, const char *path,
                       ao_error *err)
{
    snprintf(p->version, sizeof p->version, "%s", SSAOVAL_VERSION);
    snprintf(p->build, sizeof p->build, "%s", ssaoval_build_id);
    ao_error all = {0};
    for (int si = 0; si < p->scene_count; si++)
        if (sweep_describe_scene(p, si, &all) != 0 && all.code == AO_ERR_INTERNAL)
            break;
    if (all.code) {
        ao_error_set(err, all.code, "%s", all.msg);
        return -1;
    }
    point_set ps = {.max_points = max_points > 0 ? max_points : SWEEP_MAX_POINTS};
    for (int si = 0; si < p->scene_count; si++)
        if (!sweep_expand_scene(p, &ps, si, axes, &p->scenes[si])) {
            if (ps.over)
                ao_error_set(err, AO_ERR_INPUT, "%s: the plan has more than %d points (the "
                             "limit; --max-points N allows more)", path, ps.max_points);
            else
                ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
            free(ps.slots);
            return -1;
        }
    free(ps.slots);
    return 0;
}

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
                                                         "repeat", "seed", "method", "custom",
                                                         "accumulate", "noise_per_frame"};
    int nk = 10;
    for (int k = 0; k < SSAO_METHODS[SSAO_METHOD_SSAO].param_count; k++)
        ssao_keys[nk++] = SSAO_METHODS[SSAO_METHOD_SSAO].param[k].key;
    for (int m = SSAO_METHOD_SSAO + 1; m < SSAO_METHOD_COUNT; m++)
        ssao_keys[nk++] = SSAO_METHODS[m].name;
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
        sweep_read_size(v, path, "size", &width, &height, &e);

    /* SSAO lists. */
    axis axes[KM_COUNT][AX_ALL] = {{{0}}};
    const cJSON *ss = cJSON_GetObjectItemCaseSensitive(root, "ssao");
    /* No ssao block: the default sweep's grid (reports/sweeps/default.json,
     * compiled in), not two points. */
    cJSON *grid_default = ss ? NULL : cJSON_Parse(SWEEP_DEFAULT_JSON);
    if (!ss)
        ss = cJSON_GetObjectItemCaseSensitive(grid_default, "ssao");
    else
        jsonout_check_keys(ss, ssao_keys, path, "ssao", &e);
    char sweep_dir[1024];
    sweep_dir_of(path, sweep_dir, sizeof sweep_dir);
    const cJSON *own_blocks[SWEEP_MAX_RENDERERS] = {0};
    sweep_read_own_renderers(p, cJSON_GetObjectItemCaseSensitive(ss, "custom"),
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
            sweep_read_renderer_converged(&p->renderers[m - SSAO_METHOD_COUNT], block, axes[m], path,
                                    name, &e);
    }
    double x;
    p->repeat = 3;
    if ((v = cJSON_GetObjectItemCaseSensitive(ss, "repeat")) &&
        jsonout_get_number(v, 1, 1000, 1, path, "ssao.repeat", &x, &e))
        p->repeat = (int)x;
    read_seeds(p, cJSON_GetObjectItemCaseSensitive(ss, "seed"), path, &e);

    read_gl(p, root, path, &e);

    read_reference(p, root, path, &e);

    /* Scenes: paths relative to the sweep file. */
    const cJSON *scenes = cJSON_GetObjectItemCaseSensitive(root, "scenes");
    if (!cJSON_IsArray(scenes) || cJSON_GetArraySize(scenes) < 1) {
        ao_error_add(&e, AO_ERR_INPUT, "%s: scenes: expected a list of at least one scene", path);
    } else {
        char base[1024];
        sweep_dir_of(path, base, sizeof base);
        int i = 0;
        for (const cJSON *s = scenes->child; s; s = s->next, i++)
            sweep_read_scene(p, s, i, path, base, width, height, &e);
    }
    cJSON_Delete(root);
    cJSON_Delete(grid_default);
    if (e.code) {
        ao_error_set(err, e.code, "%s", e.msg);
        sweep_plan_destroy(p);
        return NULL;
    }
    if (expand_plan(p, axes, max_points, path, err) != 0) {
        sweep_plan_destroy(p);
        return NULL;
    }
    /* Every point through the same checks as a plan read back (and so as
     * render's flags): one validation path for settings. */
    if (sweep_check_plan(p, path, err) != 0) {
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
