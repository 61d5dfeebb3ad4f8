/* ssaoval scene-info and ssaoval preview. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "jsonout.h"
#include "escape.h"
#include "rtao.h"
#include "version.h"

/* A string of the scene's (a name, its extras) as terminal-safe text in
 * a field of at least width characters: a glTF from someone else can move
 * no cursor and start no CI workflow command. */
static void safe(const char *v, int width)
{
    char buf[1024];
    FILE *m = fmemopen(buf, sizeof buf, "w");
    if (!m)
        return;
    esc_terminal(m, v);
    fclose(m);
    buf[sizeof buf - 1] = '\0';
    printf("%-*s", width, buf);
}

static void print_info(const char *path, const scene *s)
{
    fputs("scene        ", stdout), safe(path, 0), fputs("\n", stdout);
    printf("triangles    %u (%u with SSAO on), %u degenerate (zero area, kept)\n",
           s->triangle_count, scene_ssao_triangle_count(s), s->degenerate_count);
    printf("vertices     %u\n", s->vertex_count);
    if (s->draco_position_step > 0)
        printf("draco        positions quantised, step up to %.6g (local units)\n",
               s->draco_position_step);
    if (s->mask_count) {
        printf("alpha masks  %u (%u triangles cut by them, in both renderers)\n", s->mask_count,
               s->masked_triangles);
        for (uint32_t i = 0; i < s->mask_count; i++)
            printf("  [%u] materials[%d]  %dx%d texels  cutoff %.3g  factor %.3g\n", i,
                   s->masks[i].material, s->masks[i].width, s->masks[i].height,
                   s->masks[i].cutoff, s->masks[i].factor);
    }
    if (s->skipped_primitives)
        printf("skipped      %u primitives that are points or lines\n", s->skipped_primitives);
    printf("bounds       min %.9g %.9g %.9g  max %.9g %.9g %.9g\n", s->bounds_min[0],
           s->bounds_min[1], s->bounds_min[2], s->bounds_max[0], s->bounds_max[1],
           s->bounds_max[2]);
    printf("cameras      %u", s->camera_count);
    if (s->skipped_cameras)
        printf(" (%u orthographic skipped)", s->skipped_cameras);
    printf("\n");
    for (uint32_t i = 0; i < s->camera_count; i++) {
        const scene_camera *c = &s->cameras[i];
        printf("  [%u] ", i), safe(c->name, 20);
        printf(" yfov %.4g deg  near %.6g  far %s%.6g  eye %.6g %.6g %.6g\n",
               c->yfov * 57.29577951308232, c->znear, c->zfar > 0 ? "" : "inf ",
               c->zfar, c->eye[0] + s->origin[0], c->eye[1] + s->origin[1],
               c->eye[2] + s->origin[2]);
    }
    printf("entities     %u\n", s->entity_count);
    for (uint32_t i = 0; i < s->entity_count; i++) {
        const scene_entity *e = &s->entities[i];
        printf("  [%u] ", i), safe(e->name, 24);
        printf(" mesh %-3d triangles %-8u ssao %s\n", e->mesh,
               e->triangle_count, e->ssao ? "on" : "off");
    }
    const scene_defaults *d = &s->defaults;
    if (d->has_ao_radius || d->params[0] || d->metrics[0] || d->measures[0]) {
        printf("defaults\n");
        if (d->has_ao_radius)
            printf("  ao_radius  %.9g\n", d->ao_radius);
        if (d->params[0])
            fputs("  params     ", stdout), safe(d->params, 0), fputs("\n", stdout);
        if (d->metrics[0])
            fputs("  metrics    ", stdout), safe(d->metrics, 0), fputs("\n", stdout);
        if (d->measures[0])
            fputs("  measures   ", stdout), safe(d->measures, 0), fputs("\n", stdout);
        if (d->description[0])
            fputs("  about      ", stdout), safe(d->description, 0), fputs("\n", stdout);
    }
}

static cJSON *info_json(const char *path, const scene *s)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "scene", path);
    cJSON_AddNumberToObject(o, "triangles", s->triangle_count);
    cJSON_AddNumberToObject(o, "ssao_triangles", scene_ssao_triangle_count(s));
    cJSON_AddNumberToObject(o, "degenerate_triangles", s->degenerate_count);
    cJSON_AddNumberToObject(o, "vertices", s->vertex_count);
    cJSON_AddNumberToObject(o, "skipped_primitives", s->skipped_primitives);
    cJSON_AddNumberToObject(o, "alpha_masks", s->mask_count);
    cJSON_AddNumberToObject(o, "draco_position_step", s->draco_position_step);
    cJSON_AddNumberToObject(o, "masked_triangles", s->masked_triangles);
    cJSON *b = cJSON_AddObjectToObject(o, "bounds");
    cJSON_AddItemToObject(b, "min", cJSON_CreateDoubleArray(s->bounds_min, 3));
    cJSON_AddItemToObject(b, "max", cJSON_CreateDoubleArray(s->bounds_max, 3));
    cJSON *cams = cJSON_AddArrayToObject(o, "cameras");
    for (uint32_t i = 0; i < s->camera_count; i++) {
        const scene_camera *c = &s->cameras[i];
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "name", c->name);
        cJSON_AddNumberToObject(j, "yfov_deg", c->yfov * 57.29577951308232);
        cJSON_AddNumberToObject(j, "znear", c->znear);
        jsonout_number(j, "zfar", c->zfar > 0 ? c->zfar : 1.0 / 0.0);
        double eye[3] = {c->eye[0] + s->origin[0], c->eye[1] + s->origin[1],
                         c->eye[2] + s->origin[2]};
        cJSON_AddItemToObject(j, "eye", cJSON_CreateDoubleArray(eye, 3));
        cJSON_AddItemToArray(cams, j);
    }
    cJSON *ents = cJSON_AddArrayToObject(o, "entities");
    for (uint32_t i = 0; i < s->entity_count; i++) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "name", s->entities[i].name);
        cJSON_AddNumberToObject(j, "mesh", s->entities[i].mesh);
        cJSON_AddNumberToObject(j, "triangles", s->entities[i].triangle_count);
        cJSON_AddBoolToObject(j, "ssao", s->entities[i].ssao);
        cJSON_AddItemToArray(ents, j);
    }
    cJSON *d = cJSON_AddObjectToObject(o, "defaults");
    if (s->defaults.has_ao_radius)
        cJSON_AddNumberToObject(d, "ao_radius", s->defaults.ao_radius);
    cJSON_AddStringToObject(d, "params", s->defaults.params);
    cJSON_AddStringToObject(d, "metrics", s->defaults.metrics);
    cJSON_AddStringToObject(d, "measures", s->defaults.measures);
    return o;
}

int cmd_scene_info(int argc, char **argv)
{
    static const struct option opts[] = {
        {"json", no_argument, 0, 'j'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    int json = 0, opt;
    optind = 1;
    while ((opt = cli_getopt_long(argc, argv, "jh", opts)) != -1) {
        if (opt == 'j')
            json = 1;
        else if (opt == 'h') {
            printf("usage: ssaoval scene-info SCENE.gltf|.glb [--json]\n"
                   "Triangles (per node instance), degenerate triangles, bounds, cameras,\n"
                   "entities with SSAO on or off, and the scene's declared defaults.\n");
            return CLI_OK;
        } else
            return cli_unknown_flag("scene-info");
    }
    if (optind != argc - 1)
        return cli_usage_error("scene-info", "expected one SCENE");
    ao_error err = {0};
    scene *s = scene_load(argv[optind], NULL, &err);
    if (!s)
        return cli_fail(&err);
    if (json) {
        cJSON *o = info_json(argv[optind], s);
        char *text = cJSON_Print(o);
        printf("%s\n", text);
        free(text);
        cJSON_Delete(o);
    } else {
        print_info(argv[optind], s);
    }
    scene_destroy(s);
    return CLI_OK;
}

int cmd_preview(int argc, char **argv)
{
    static const struct option opts[] = {CLI_CAMERA_OPTIONS,
                                         {"output", required_argument, 0, 'o'},
                                         {"png", required_argument, 0, 'p'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    scene_camera_desc cd = {0};
    const char *out = NULL, *png = NULL;
    ao_error err = {0};
    int opt;
    optind = 1;
    while ((opt = cli_getopt(argc, argv, opts, &cd, &err)) != -1) {
        if (opt == CLI_OPT_BAD)
            return cli_fail(&err);
        if (opt == 'o')
            out = optarg;
        else if (opt == 'p')
            png = optarg;
        else if (opt == 'h') {
            printf("usage: ssaoval preview SCENE [camera flags] -o OUT.exr [--png OUT.png]\n"
                   "Depth (view-space, along the view axis), view-space face normals and the\n"
                   "mask, by Embree primary rays. The PNG shows the normals as colour.\n" CLI_CAMERA_HELP);
            return CLI_OK;
        } else
            return cli_unknown_flag("preview");
    }
    if (optind != argc - 1 || !out)
        return cli_usage_error("preview", "expected SCENE and -o OUT.exr");
    if (cli_check_outputs(out, png, NULL, &err) != 0)
        return cli_fail(&err);
    camera cam;
    scene *s = cli_load_scene_camera(argv[optind], NULL, &cd, &cam, &err);
    if (!s)
        return cli_fail(&err);
    rtao_scene *rs = rtao_scene_create(s, 0, &err);
    /* Primary rays only; a progress line on a terminal for large sizes. */
    rtao_desc d = {.progress = 1, .progress_label = "preview"};
    image *img = rs ? rtao_render(rs, &cam, &d, NULL, &err) : NULL;
    int rc = CLI_OK;
    if (img) {
        image_set_meta(img, META_VERSION, SSAOVAL_VERSION);
        image_set_meta(img, META_SCENE, argv[optind]);
        /* Normals as colour for the PNG: n * 0.5 + 0.5, background black. */
        float *c[3] = {image_add_channel(img, "preview.R", 0), image_add_channel(img, "preview.G", 0),
                       image_add_channel(img, "preview.B", 0)};
        const float *n[3] = {image_channel(img, "N.x"), image_channel(img, "N.y"),
                             image_channel(img, "N.z")};
        const float *mask = image_channel(img, "mask");
        for (size_t i = 0; i < (size_t)img->width * img->height; i++)
            for (int k = 0; k < 3; k++)
                c[k][i] = mask[i] > 0 ? n[k][i] * 0.5f + 0.5f : 0.0f;
        const char *names[3] = {"preview.R", "preview.G", "preview.B"};
        fs_stage_begin(); /* the PNG and the EXR: both or neither */
        if (png && image_write_png(img, names, 3, png, &err) != 0)
            rc = cli_fail(&err);
        /* The colour channels are for the PNG only. */
        for (int k = 0; k < 3; k++)
            image_remove_channel(img, names[k]);
        if (rc == CLI_OK && image_write_exr(img, out, &err) != 0)
            rc = cli_fail(&err);
        if (fs_stage_end(rc == CLI_OK, &err) != 0)
            rc = cli_fail(&err);
    } else {
        rc = cli_fail(&err);
    }
    image_destroy(img);
    rtao_scene_destroy(rs);
    scene_destroy(s);
    return rc;
}
