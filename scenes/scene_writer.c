#include "scene_writer.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"

struct scene_writer {
    cJSON *root, *meshes, *nodes, *cameras, *accessors, *views, *materials, *scene_nodes;
    cJSON *extras;
    unsigned char *bin;
    size_t bin_size, bin_cap;
};

/* ---- meshes ---------------------------------------------------------- */

static void mesh_reserve(scene_mesh *m, uint32_t verts, uint32_t idx)
{
    if (m->vertex_count + verts > m->vertex_cap) {
        uint32_t cap = m->vertex_cap ? m->vertex_cap : 64;
        while (cap < m->vertex_count + verts)
            cap *= 2;
        m->positions = realloc(m->positions, (size_t)cap * 3 * sizeof(float));
        m->normals = realloc(m->normals, (size_t)cap * 3 * sizeof(float));
        m->vertex_cap = cap;
        if (!m->positions || !m->normals) {
            fprintf(stderr, "scene_writer: out of memory\n");
            abort();
        }
    }
    if (m->index_count + idx > m->index_cap) {
        uint32_t cap = m->index_cap ? m->index_cap : 64;
        while (cap < m->index_count + idx)
            cap *= 2;
        m->indices = realloc(m->indices, (size_t)cap * sizeof(uint32_t));
        m->index_cap = cap;
        if (!m->indices) {
            fprintf(stderr, "scene_writer: out of memory\n");
            abort();
        }
    }
}

static uint32_t mesh_vertex(scene_mesh *m, const double p[3], const double n[3])
{
    mesh_reserve(m, 1, 0);
    uint32_t i = m->vertex_count++;
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++) {
        m->positions[i * 3 + k] = (float)p[k];
        m->normals[i * 3 + k] = len > 0 ? (float)(n[k] / len) : (k == 1);
    }
    return i;
}

static void mesh_index3(scene_mesh *m, uint32_t a, uint32_t b, uint32_t c)
{
    mesh_reserve(m, 0, 3);
    m->indices[m->index_count++] = a;
    m->indices[m->index_count++] = b;
    m->indices[m->index_count++] = c;
}

void scene_mesh_free(scene_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->indices);
    memset(m, 0, sizeof *m);
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

void scene_mesh_quad(scene_mesh *m, const double c[3], const double u[3], const double v[3])
{
    double n[3], p[4][3];
    cross(u, v, n);
    static const int su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
    uint32_t id[4];
    for (int k = 0; k < 4; k++) {
        for (int r = 0; r < 3; r++)
            p[k][r] = c[r] + su[k] * u[r] + sv[k] * v[r];
        id[k] = mesh_vertex(m, p[k], n);
    }
    mesh_index3(m, id[0], id[1], id[2]);
    mesh_index3(m, id[0], id[2], id[3]);
}

void scene_mesh_box(scene_mesh *m, const double lo[3], const double hi[3], int inward)
{
    double c[3], h[3];
    for (int r = 0; r < 3; r++) {
        c[r] = 0.5 * (lo[r] + hi[r]);
        h[r] = 0.5 * (hi[r] - lo[r]);
    }
    for (int axis = 0; axis < 3; axis++)
        for (int side = -1; side <= 1; side += 2) {
            int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            double fc[3] = {c[0], c[1], c[2]}, u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
            fc[axis] += side * h[axis];
            u[a1] = h[a1];
            v[a2] = h[a2];
            /* u x v points along +axis; flip u to point the face the right way. */
            int outward_sign = side * (inward ? -1 : 1);
            if (outward_sign < 0)
                u[a1] = -u[a1];
            scene_mesh_quad(m, fc, u, v);
        }
}

void scene_mesh_sphere(scene_mesh *m, const double c[3], double r, int slices, int stacks)
{
    uint32_t base = m->vertex_count;
    for (int i = 0; i <= stacks; i++) {
        double th = M_PI * i / stacks;
        for (int j = 0; j <= slices; j++) {
            double ph = 2 * M_PI * j / slices;
            double n[3] = {sin(th) * cos(ph), cos(th), sin(th) * sin(ph)};
            double p[3] = {c[0] + r * n[0], c[1] + r * n[1], c[2] + r * n[2]};
            mesh_vertex(m, p, n);
        }
    }
    for (int i = 0; i < stacks; i++)
        for (int j = 0; j < slices; j++) {
            uint32_t a = base + (uint32_t)(i * (slices + 1) + j), b = a + (uint32_t)slices + 1;
            if (i > 0)
                mesh_index3(m, a, a + 1, b);
            if (i < stacks - 1)
                mesh_index3(m, a + 1, b + 1, b);
        }
}

void scene_mesh_cone(scene_mesh *m, const double base[3], double r, double h, int slices)
{
    double apex[3] = {base[0], base[1] + h, base[2]};
    for (int j = 0; j < slices; j++) {
        double a0 = 2 * M_PI * j / slices, a1 = 2 * M_PI * (j + 1) / slices;
        double p0[3] = {base[0] + r * cos(a0), base[1], base[2] + r * sin(a0)};
        double p1[3] = {base[0] + r * cos(a1), base[1], base[2] + r * sin(a1)};
        scene_mesh_triangle(m, p0, apex, p1);
        scene_mesh_triangle(m, p0, p1, base);
    }
}

void scene_mesh_triangle(scene_mesh *m, const double a[3], const double b[3], const double c[3])
{
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, n[3];
    cross(e1, e2, n);
    uint32_t ia = mesh_vertex(m, a, n), ib = mesh_vertex(m, b, n), ic = mesh_vertex(m, c, n);
    mesh_index3(m, ia, ib, ic);
}

/* ---- the glTF document ----------------------------------------------- */

scene_writer *scene_writer_create(void)
{
    scene_writer *w = calloc(1, sizeof *w);
    if (!w)
        return NULL;
    w->root = cJSON_CreateObject();
    cJSON *asset = cJSON_AddObjectToObject(w->root, "asset");
    cJSON_AddStringToObject(asset, "version", "2.0");
    cJSON_AddStringToObject(asset, "generator", "ssaoval scene_writer");
    cJSON_AddNumberToObject(w->root, "scene", 0);
    cJSON *scenes = cJSON_AddArrayToObject(w->root, "scenes");
    cJSON *sc = cJSON_CreateObject();
    cJSON_AddItemToArray(scenes, sc);
    w->scene_nodes = cJSON_AddArrayToObject(sc, "nodes");
    w->extras = sc;
    w->nodes = cJSON_AddArrayToObject(w->root, "nodes");
    w->meshes = cJSON_AddArrayToObject(w->root, "meshes");
    w->materials = cJSON_AddArrayToObject(w->root, "materials");
    w->cameras = cJSON_AddArrayToObject(w->root, "cameras");
    w->accessors = cJSON_AddArrayToObject(w->root, "accessors");
    w->views = cJSON_AddArrayToObject(w->root, "bufferViews");
    return w;
}

void scene_writer_destroy(scene_writer *w)
{
    if (!w)
        return;
    cJSON_Delete(w->root);
    free(w->bin);
    free(w);
}

static size_t bin_append(scene_writer *w, const void *data, size_t size)
{
    size_t offset = (w->bin_size + 3) & ~(size_t)3; /* 4-byte alignment */
    if (offset + size > w->bin_cap) {
        size_t cap = w->bin_cap ? w->bin_cap : 4096;
        while (cap < offset + size)
            cap *= 2;
        w->bin = realloc(w->bin, cap);
        if (!w->bin) {
            fprintf(stderr, "scene_writer: out of memory\n");
            abort();
        }
        w->bin_cap = cap;
    }
    memset(w->bin + w->bin_size, 0, offset - w->bin_size);
    memcpy(w->bin + offset, data, size);
    w->bin_size = offset + size;
    return offset;
}

static int add_accessor(scene_writer *w, const void *data, size_t size, int component,
                        uint32_t count, const char *type, int target, const float *vec3s)
{
    size_t offset = bin_append(w, data, size);
    cJSON *view = cJSON_CreateObject();
    cJSON_AddNumberToObject(view, "buffer", 0);
    cJSON_AddNumberToObject(view, "byteOffset", (double)offset);
    cJSON_AddNumberToObject(view, "byteLength", (double)size);
    cJSON_AddNumberToObject(view, "target", target);
    cJSON_AddItemToArray(w->views, view);
    cJSON *acc = cJSON_CreateObject();
    cJSON_AddNumberToObject(acc, "bufferView", cJSON_GetArraySize(w->views) - 1);
    cJSON_AddNumberToObject(acc, "componentType", component);
    cJSON_AddNumberToObject(acc, "count", count);
    cJSON_AddStringToObject(acc, "type", type);
    if (vec3s && count > 0) { /* POSITION requires min and max */
        float lo[3], hi[3];
        for (int k = 0; k < 3; k++)
            lo[k] = hi[k] = vec3s[k];
        for (uint32_t i = 1; i < count; i++)
            for (int k = 0; k < 3; k++) {
                lo[k] = fminf(lo[k], vec3s[i * 3 + k]);
                hi[k] = fmaxf(hi[k], vec3s[i * 3 + k]);
            }
        cJSON *mn = cJSON_AddArrayToObject(acc, "min"), *mx = cJSON_AddArrayToObject(acc, "max");
        for (int k = 0; k < 3; k++) {
            cJSON_AddItemToArray(mn, cJSON_CreateNumber(lo[k]));
            cJSON_AddItemToArray(mx, cJSON_CreateNumber(hi[k]));
        }
    }
    cJSON_AddItemToArray(w->accessors, acc);
    return cJSON_GetArraySize(w->accessors) - 1;
}

int scene_writer_mesh(scene_writer *w, const char *name, const scene_mesh *m,
                      const float colour[3])
{
    return scene_writer_mesh_masked(w, name, m, colour, NULL);
}

static cJSON *array_of(cJSON *root, const char *key)
{
    cJSON *a = cJSON_GetObjectItemCaseSensitive(root, key);
    return a ? a : cJSON_AddArrayToObject(root, key);
}

int scene_writer_mesh_masked(scene_writer *w, const char *name, const scene_mesh *m,
                             const float colour[3], const scene_writer_mask *mask)
{
    int pos = add_accessor(w, m->positions, (size_t)m->vertex_count * 12, 5126, m->vertex_count,
                           "VEC3", 34962, m->positions);
    int nrm = add_accessor(w, m->normals, (size_t)m->vertex_count * 12, 5126, m->vertex_count,
                           "VEC3", 34962, NULL);
    int idx = add_accessor(w, m->indices, (size_t)m->index_count * 4, 5125, m->index_count,
                           "SCALAR", 34963, NULL);
    cJSON *mat = cJSON_CreateObject();
    cJSON *pbr = cJSON_AddObjectToObject(mat, "pbrMetallicRoughness");
    cJSON *bc = cJSON_AddArrayToObject(pbr, "baseColorFactor");
    float c[3] = {0.8f, 0.8f, 0.8f};
    if (colour)
        memcpy(c, colour, sizeof c);
    for (int k = 0; k < 3; k++)
        cJSON_AddItemToArray(bc, cJSON_CreateNumber(c[k]));
    cJSON_AddItemToArray(bc, cJSON_CreateNumber(mask && mask->factor > 0 ? mask->factor : 1));
    cJSON_AddNumberToObject(pbr, "metallicFactor", 0);
    int uv = -1;
    if (mask) {
        cJSON_AddStringToObject(mat, "alphaMode", mask->alpha_mode ? mask->alpha_mode : "MASK");
        if (mask->cutoff > 0)
            cJSON_AddNumberToObject(mat, "alphaCutoff", mask->cutoff);
        if (mask->image_uri) {
            cJSON *images = array_of(w->root, "images"), *textures = array_of(w->root, "textures");
            cJSON *samplers = array_of(w->root, "samplers");
            cJSON *im = cJSON_CreateObject();
            cJSON_AddStringToObject(im, "uri", mask->image_uri);
            cJSON_AddItemToArray(images, im);
            cJSON *sm = cJSON_CreateObject();
            cJSON_AddNumberToObject(sm, "magFilter", 9728); /* NEAREST: as both renderers sample */
            cJSON_AddNumberToObject(sm, "minFilter", 9728);
            cJSON_AddNumberToObject(sm, "wrapS", mask->wrap ? mask->wrap : 10497);
            cJSON_AddNumberToObject(sm, "wrapT", mask->wrap ? mask->wrap : 10497);
            cJSON_AddItemToArray(samplers, sm);
            cJSON *tx = cJSON_CreateObject();
            cJSON_AddNumberToObject(tx, "source", cJSON_GetArraySize(images) - 1);
            cJSON_AddNumberToObject(tx, "sampler", cJSON_GetArraySize(samplers) - 1);
            cJSON_AddItemToArray(textures, tx);
            cJSON *bt = cJSON_AddObjectToObject(pbr, "baseColorTexture");
            cJSON_AddNumberToObject(bt, "index", cJSON_GetArraySize(textures) - 1);
            uv = add_accessor(w, mask->uvs, (size_t)m->vertex_count * 8, 5126, m->vertex_count,
                              "VEC2", 34962, NULL);
        }
    }
    cJSON_AddItemToArray(w->materials, mat);

    cJSON *mesh = cJSON_CreateObject();
    cJSON_AddStringToObject(mesh, "name", name);
    cJSON *prims = cJSON_AddArrayToObject(mesh, "primitives");
    cJSON *prim = cJSON_CreateObject();
    cJSON *attr = cJSON_AddObjectToObject(prim, "attributes");
    cJSON_AddNumberToObject(attr, "POSITION", pos);
    cJSON_AddNumberToObject(attr, "NORMAL", nrm);
    if (uv >= 0)
        cJSON_AddNumberToObject(attr, "TEXCOORD_0", uv);
    cJSON_AddNumberToObject(prim, "indices", idx);
    cJSON_AddNumberToObject(prim, "material", cJSON_GetArraySize(w->materials) - 1);
    cJSON_AddItemToArray(prims, prim);
    cJSON_AddItemToArray(w->meshes, mesh);
    return cJSON_GetArraySize(w->meshes) - 1;
}

static int add_root_node(scene_writer *w, cJSON *node)
{
    cJSON_AddItemToArray(w->nodes, node);
    int i = cJSON_GetArraySize(w->nodes) - 1;
    cJSON_AddItemToArray(w->scene_nodes, cJSON_CreateNumber(i));
    return i;
}

int scene_writer_node(scene_writer *w, const char *name, int mesh, const double t[3],
                      double scale, int ssao)
{
    cJSON *node = cJSON_CreateObject();
    cJSON_AddStringToObject(node, "name", name);
    cJSON_AddNumberToObject(node, "mesh", mesh);
    if (t && (t[0] != 0 || t[1] != 0 || t[2] != 0)) {
        cJSON *tr = cJSON_AddArrayToObject(node, "translation");
        for (int k = 0; k < 3; k++)
            cJSON_AddItemToArray(tr, cJSON_CreateNumber(t[k]));
    }
    if (scale != 1.0 && scale > 0) {
        cJSON *sc = cJSON_AddArrayToObject(node, "scale");
        for (int k = 0; k < 3; k++)
            cJSON_AddItemToArray(sc, cJSON_CreateNumber(scale));
    }
    if (!ssao)
        cJSON_AddBoolToObject(cJSON_AddObjectToObject(node, "extras"), "ssao", 0);
    return add_root_node(w, node);
}

int scene_writer_node_matrix(scene_writer *w, const char *name, int mesh, const double m[16])
{
    cJSON *node = cJSON_CreateObject();
    cJSON_AddStringToObject(node, "name", name);
    cJSON_AddNumberToObject(node, "mesh", mesh);
    cJSON *mat = cJSON_AddArrayToObject(node, "matrix");
    for (int k = 0; k < 16; k++)
        cJSON_AddItemToArray(mat, cJSON_CreateNumber(m[k]));
    return add_root_node(w, node);
}

int scene_writer_camera(scene_writer *w, const char *name, const double eye[3],
                        const double target[3], double yfov_deg, double znear, double zfar)
{
    cJSON *cam = cJSON_CreateObject();
    cJSON_AddStringToObject(cam, "name", name);
    cJSON_AddStringToObject(cam, "type", "perspective");
    cJSON *p = cJSON_AddObjectToObject(cam, "perspective");
    cJSON_AddNumberToObject(p, "yfov", yfov_deg * M_PI / 180.0);
    cJSON_AddNumberToObject(p, "znear", znear);
    if (zfar > 0)
        cJSON_AddNumberToObject(p, "zfar", zfar);
    cJSON_AddItemToArray(w->cameras, cam);

    /* Camera looks down its local -z with +y up: columns right, up, back. */
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; k++)
        f[k] /= fl;
    double up[3] = {0, 1, 0}, r[3], u[3];
    if (fabs(f[1]) > 0.999)
        up[1] = 0, up[2] = -1;
    cross(f, up, r);
    double rl = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int k = 0; k < 3; k++)
        r[k] /= rl;
    cross(r, f, u);
    double m[16] = {r[0], r[1], r[2], 0, u[0], u[1], u[2], 0,
                    -f[0], -f[1], -f[2], 0, eye[0], eye[1], eye[2], 1};
    cJSON *node = cJSON_CreateObject();
    cJSON_AddStringToObject(node, "name", name);
    cJSON_AddNumberToObject(node, "camera", cJSON_GetArraySize(w->cameras) - 1);
    cJSON *mat = cJSON_AddArrayToObject(node, "matrix");
    for (int k = 0; k < 16; k++)
        cJSON_AddItemToArray(mat, cJSON_CreateNumber(m[k]));
    return add_root_node(w, node);
}

int scene_writer_extras(scene_writer *w, const char *json_object)
{
    cJSON *obj = cJSON_Parse(json_object);
    if (!obj || !cJSON_IsObject(obj)) {
        cJSON_Delete(obj);
        return -1;
    }
    cJSON *extras = cJSON_AddObjectToObject(w->extras, "extras");
    cJSON_AddItemToObject(extras, "ssaoval", obj);
    return 0;
}

static char *base64(const unsigned char *data, size_t n)
{
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *out = malloc(4 * ((n + 2) / 3) + 1), *o = out;
    if (!out)
        return NULL;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)data[i] << 16;
        if (i + 1 < n)
            v |= (uint32_t)data[i + 1] << 8;
        if (i + 2 < n)
            v |= data[i + 2];
        *o++ = tab[(v >> 18) & 63];
        *o++ = tab[(v >> 12) & 63];
        *o++ = i + 1 < n ? tab[(v >> 6) & 63] : '=';
        *o++ = i + 2 < n ? tab[v & 63] : '=';
    }
    *o = '\0';
    return out;
}

int scene_writer_write(scene_writer *w, const char *path, int embed, ao_error *err)
{
    cJSON *buffers = cJSON_AddArrayToObject(w->root, "buffers");
    cJSON *buf = cJSON_CreateObject();
    cJSON_AddNumberToObject(buf, "byteLength", (double)w->bin_size);
    cJSON_AddItemToArray(buffers, buf);
    int rc = 0;
    if (embed) {
        char *b64 = base64(w->bin, w->bin_size);
        size_t len = strlen(b64) + 64;
        char *uri = malloc(len);
        snprintf(uri, len, "data:application/octet-stream;base64,%s", b64);
        cJSON_AddStringToObject(buf, "uri", uri);
        free(uri);
        free(b64);
    } else {
        char bin_path[4096];
        const char *slash = strrchr(path, '/');
        const char *base = slash ? slash + 1 : path;
        const char *dot = strrchr(base, '.');
        int stem = dot ? (int)(dot - base) : (int)strlen(base);
        snprintf(bin_path, sizeof bin_path, "%.*s%.*s.bin", (int)(base - path), path, stem, base);
        char uri[512];
        snprintf(uri, sizeof uri, "%.*s.bin", stem, base);
        cJSON_AddStringToObject(buf, "uri", uri);
        rc = fs_write_atomic(bin_path, w->bin, w->bin_size, err);
    }
    char *text = cJSON_Print(w->root);
    cJSON_DeleteItemFromObject(w->root, "buffers");
    if (rc == 0)
        rc = fs_write_atomic(path, text, strlen(text), err);
    free(text);
    return rc;
}
