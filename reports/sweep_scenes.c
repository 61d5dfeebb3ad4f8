/* sweep_scenes: the scenes of a sweep file: their views, sizes, radii and
 * declarations, loaded and described (reports/sweep.h). */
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
#include "camera_path.h"
#include "image.h"
#include "version.h"

#include "sweep_internal.h"

void sweep_dir_of(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(out, size, ".");
    else
        snprintf(out, size, "%.*s", (int)(slash - path), path);
}

int sweep_read_size(const cJSON *v, const char *file, const char *where, int *w, int *h,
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

int sweep_path_descs(const sweep_scene *sc, scene_camera_desc **out, double *t0, double *fps,
                     ao_error *err)
{
    *out = NULL;
    cJSON *j = cJSON_Parse(sc->path_json);
    camera_path path;
    ao_error pe = {0};
    if (!j || camera_path_read(j, sc->name, "path", &path, &pe) != 0) {
        cJSON_Delete(j);
        ao_error_set(err, AO_ERR_INPUT, "%s", j ? pe.msg : "the path is not JSON");
        return -1;
    }
    cJSON_Delete(j);
    if (t0)
        *t0 = camera_path_time(&path, 0);
    if (fps)
        *fps = path.fps;
    scene_camera_desc *d = calloc((size_t)path.frames, sizeof *d);
    if (!d) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    if (camera_path_descs(&path, sc->path, sc->width, sc->height, d, err) != 0) {
        free(d);
        return -1;
    }
    *out = d;
    return path.frames;
}

/* A path view's still pose: its last frame's (what its points' image,
 * reference and still metrics are of). */
static int sweep_path_pose(sweep_scene *sc, ao_error *err)
{
    scene_camera_desc *d;
    int n = sweep_path_descs(sc, &d, NULL, NULL, err);
    if (n < 1)
        return -1;
    const scene_camera_desc *l = &d[n - 1];
    snprintf(sc->pose, sizeof sc->pose,
             "from=%.17g,%.17g,%.17g at=%.17g,%.17g,%.17g up=%.17g,%.17g,%.17g yfov=%.17g "
             "near=0 far=0", l->look_from[0], l->look_from[1], l->look_from[2], l->look_at[0],
             l->look_at[1], l->look_at[2], l->up[0], l->up[1], l->up[2], l->yfov_deg);
    sc->camera[0] = '\0';
    sc->frames = n;
    free(d);
    return 0;
}

/* Loads scene si: its content hash, its camera in world coordinates, its
 * declared radius, parameters, metrics and purpose. A problem is added to
 * all, named by the sweep file and key. */
int sweep_describe_scene(sweep_plan *p, int si, ao_error *all)
{
    sweep_scene *sc = &p->scenes[si];
    ao_error e = {0};
    scene *s = scene_load(sc->path, NULL, &e);
    if (!s) {
        ao_error_add(all, e.code, "%s: %.*s.file: %s", p->source, (int)strcspn(sc->where, "."),
                     sc->where, e.msg);
        return -1;
    }
    if (sc->path_json[0] && sweep_path_pose(sc, &e) != 0) {
        ao_error_add(all, e.code, "%s: %s.path: %s", p->source, sc->where, e.msg);
        scene_destroy(s);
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
/* A view's "path": a path file (relative to the sweep file) or the path
 * itself, checked as --path checks one; kept as canonical JSON. */
static int read_path(const cJSON *v, const char *file, const char *base, const char *where,
                     sweep_scene *sc, ao_error *e)
{
    cJSON *owned = NULL;
    char pfile[2048];
    const char *named = file;
    if (cJSON_IsString(v)) {
        if (v->valuestring[0] == '/')
            snprintf(pfile, sizeof pfile, "%s", v->valuestring);
        else
            snprintf(pfile, sizeof pfile, "%s/%s", base, v->valuestring);
        ao_error re = {0};
        if (!(owned = jsonout_read(pfile, FS_MAX_CONFIG, &re))) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: %s", file, where, re.msg);
            return -1;
        }
        v = owned, named = pfile;
    } else if (!cJSON_IsObject(v)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a path file or a path {\"keyframes\", "
                     "\"frames\", \"fps\"}", file, where);
        return -1;
    }
    camera_path path;
    ao_error pe = {0};
    int rc = camera_path_read(v, named, owned ? "path" : where, &path, &pe);
    char *text = rc == 0 ? cJSON_PrintUnformatted(v) : NULL;
    if (rc != 0) {
        ao_error_add(e, pe.code ? pe.code : AO_ERR_INPUT, "%s", pe.msg);
    } else if (!text || strlen(text) >= sizeof sc->path_json) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: a path of over %zu bytes of JSON", named, where,
                     sizeof sc->path_json - 1);
        rc = -1;
    } else {
        snprintf(sc->path_json, sizeof sc->path_json, "%s", text);
        sc->frames = path.frames;
    }
    free(text);
    cJSON_Delete(owned);
    return rc == 0 ? 0 : -1;
}

static int read_view(const cJSON *v, const char *file, const char *base, const char *where,
                     sweep_scene *sc, char *name, size_t name_size, ao_error *e)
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
                                       "near", "far", "path", NULL};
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
    const cJSON *path = cJSON_GetObjectItemCaseSensitive(v, "path");
    if (path) {
        /* The path gives every frame's camera: nothing beside it but a name. */
        for (const cJSON *k = v->child; k; k = k->next)
            if (strcmp(k->string, "name") != 0 && strcmp(k->string, "path") != 0) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: a path view has a name and a path "
                             "only (the path gives every frame's camera)", file, where, k->string);
                return -1;
            }
        if (!nm) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.name: a path view needs a name", file, where);
            return -1;
        }
        char w[160];
        snprintf(w, sizeof w, "%s.path", where);
        return read_path(path, file, base, w, sc, e);
    }
    const cJSON *cam = cJSON_GetObjectItemCaseSensitive(v, "camera");
    if (cam) {
        char w[160];
        snprintf(w, sizeof w, "%s.camera", where);
        char dummy[64];
        return read_view(cam, file, base, w, sc, nm ? dummy : name, nm ? sizeof dummy : name_size, e);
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
void sweep_read_scene(sweep_plan *p, const cJSON *s, int i, const char *file, const char *base,
                       int width, int height, ao_error *e)
{
    static const char *const scene_keys[] = {"file", "name", "camera", "views", "size", "radius",
                                             "radius_fraction", "params", "metrics", "measures",
                                             "description", "methods", NULL};
    /* What a scene may declare worth sweeping: the radius, noise and blur,
     * and every method's settings (the method table's keys). */
    static const char *PARAMS[6 + SSAO_SETTING_KEYS_MAX + 1] = {"radius", "noise", "blur",
                                                                "accumulate", "noise_per_frame"};
    if (!PARAMS[5])
        PARAMS[5 + ssao_method_setting_keys(PARAMS + 5)] = NULL;
#define METRIC_NAME(name, csv, dir, domain, noise, value) #name,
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
        sweep_read_size(v, file, w, &sc.width, &sc.height, e);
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
    if ((v = cJSON_GetObjectItemCaseSensitive(s, "methods"))) {
        /* Of the sweep's methods, those meaningful here (a path view or a
         * lone object sweeps only what means something there). */
        const char *names[SSAO_METHOD_COUNT + SWEEP_MAX_RENDERERS + 1];
        int nn = 0;
        for (int k = 0; k < p->method_count; k++)
            names[nn++] = ssao_method_name(p->methods[k]);
        for (int k = 0; k < p->renderer_count; k++)
            names[nn++] = p->renderers[k].name;
        names[nn] = NULL;
        snprintf(w, sizeof w, "%s.methods", where);
        read_names(v, names, file, w, sc.methods, sizeof sc.methods, e);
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
        if (view && read_view(view, file, base, w, &one, vname, sizeof vname, e) != 0)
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
