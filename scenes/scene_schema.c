/* scene_schema: a structural check of a glTF document's JSON before tinygltf
 * reads it. tinygltf accepts a wrong type in many places (a name that is a
 * number, an index of -1, an extension that is not an object) and silently
 * drops the field; a validator should say where the file is wrong instead.
 * The check is by key name, over the whole document, with the JSON path of
 * the first offending value in the message. */
#include <cjson/cJSON.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ao_error.h"
#include "fsutil.h"

int scene_check_schema(const char *path, ao_error *err);

/* T_SCALE: a number in texture infos, an array of three in nodes. */
typedef enum { T_STRING, T_UINT, T_NUMBER, T_OBJECT, T_ARRAY, T_BOOL, T_SCALE } json_type;

typedef struct key_rule {
    const char *key;
    json_type type;
} key_rule;

static const key_rule rules[] = {
    {"name", T_STRING}, {"uri", T_STRING}, {"mimeType", T_STRING}, {"generator", T_STRING},
    {"version", T_STRING}, {"alphaMode", T_STRING},
    {"index", T_UINT}, {"source", T_UINT}, {"sampler", T_UINT}, {"texCoord", T_UINT},
    {"buffer", T_UINT}, {"bufferView", T_UINT}, {"mesh", T_UINT}, {"camera", T_UINT},
    {"skin", T_UINT}, {"indices", T_UINT}, {"material", T_UINT}, {"count", T_UINT},
    {"byteOffset", T_UINT}, {"byteLength", T_UINT}, {"byteStride", T_UINT},
    {"componentType", T_UINT}, {"mode", T_UINT}, {"scene", T_UINT},
    {"magFilter", T_UINT}, {"minFilter", T_UINT}, {"wrapS", T_UINT}, {"wrapT", T_UINT},
    {"scale", T_SCALE}, {"strength", T_NUMBER}, {"metallicFactor", T_NUMBER},
    {"roughnessFactor", T_NUMBER}, {"alphaCutoff", T_NUMBER}, {"yfov", T_NUMBER},
    {"znear", T_NUMBER}, {"zfar", T_NUMBER}, {"aspectRatio", T_NUMBER},
    {"xmag", T_NUMBER}, {"ymag", T_NUMBER},
    {"asset", T_OBJECT}, {"extensions", T_OBJECT}, {"attributes", T_OBJECT},
    {"pbrMetallicRoughness", T_OBJECT}, {"normalTexture", T_OBJECT},
    {"occlusionTexture", T_OBJECT}, {"emissiveTexture", T_OBJECT},
    {"baseColorTexture", T_OBJECT}, {"metallicRoughnessTexture", T_OBJECT},
    {"perspective", T_OBJECT}, {"orthographic", T_OBJECT}, {"sparse", T_OBJECT},
    {"primitives", T_ARRAY}, {"nodes", T_ARRAY}, {"children", T_ARRAY}, {"meshes", T_ARRAY},
    {"accessors", T_ARRAY}, {"bufferViews", T_ARRAY}, {"buffers", T_ARRAY},
    {"materials", T_ARRAY}, {"textures", T_ARRAY}, {"images", T_ARRAY}, {"samplers", T_ARRAY},
    {"cameras", T_ARRAY}, {"scenes", T_ARRAY}, {"skins", T_ARRAY}, {"animations", T_ARRAY},
    {"matrix", T_ARRAY}, {"translation", T_ARRAY}, {"rotation", T_ARRAY},
    {"weights", T_ARRAY}, {"targets", T_ARRAY}, {"baseColorFactor", T_ARRAY},
    {"emissiveFactor", T_ARRAY}, {"extensionsUsed", T_ARRAY}, {"extensionsRequired", T_ARRAY},
    {"doubleSided", T_BOOL},
};

static const char *type_name(json_type t)
{
    static const char *names[] = {"a string", "a non-negative integer", "a number",
                                  "an object", "an array", "true or false",
                                  "a number or an array of numbers"};
    return names[t];
}

static int type_ok(const cJSON *v, json_type t)
{
    switch (t) {
    case T_STRING: return cJSON_IsString(v);
    case T_NUMBER: return cJSON_IsNumber(v);
    case T_UINT:
        return cJSON_IsNumber(v) && v->valuedouble >= 0 && v->valuedouble <= 4294967295.0 &&
               v->valuedouble == (double)(int64_t)v->valuedouble;
    case T_OBJECT: return cJSON_IsObject(v);
    case T_ARRAY: return cJSON_IsArray(v);
    case T_BOOL: return cJSON_IsBool(v);
    case T_SCALE: return cJSON_IsNumber(v) || cJSON_IsArray(v);
    }
    return 0;
}

static int top_level_checked(const char *key)
{
    static const char *keys[] = {"asset",     "scenes",   "nodes",    "meshes",
                                 "accessors", "bufferViews", "buffers", "materials",
                                 "textures",  "images",   "samplers", "cameras",
                                 "extensions", "extensionsUsed", "extensionsRequired"};
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++)
        if (strcmp(keys[i], key) == 0)
            return 1;
    return 0;
}

/* Walks the document; `extras` subtrees are free-form and skipped. Returns
 * -1 at the first problem, with err set. */
static int walk(const cJSON *node, char *where, size_t len, size_t cap, const char *file,
                int in_extensions, ao_error *err)
{
    int i = 0;
    for (const cJSON *c = node->child; c; c = c->next, i++) {
        size_t n;
        if (cJSON_IsArray(node))
            n = (size_t)snprintf(where + len, cap - len, "[%d]", i);
        else
            n = (size_t)snprintf(where + len, cap - len, "%s%s", len ? "." : "", c->string);
        if (len + n >= cap)
            n = cap - len - 1;
        if (!cJSON_IsArray(node)) {
            if (strcmp(c->string, "extras") == 0)
                continue;
            if (in_extensions && !cJSON_IsObject(c)) {
                ao_error_set(err, AO_ERR_INPUT, "%s: %s: must be an object", file, where);
                return -1;
            }
            for (size_t r = 0; r < sizeof rules / sizeof *rules; r++)
                if (strcmp(rules[r].key, c->string) == 0 && !type_ok(c, rules[r].type)) {
                    ao_error_set(err, AO_ERR_INPUT, "%s: %s: must be %s", file, where,
                                 type_name(rules[r].type));
                    return -1;
                }
        }
        int ext = !cJSON_IsArray(node) && strcmp(c->string, "extensions") == 0;
        /* Inside an extension the schema is the extension's own: only the
         * extension objects themselves are checked. Top level: only the
         * properties of glTF 2.0 that describe geometry and its materials
         * (not animations, nor the properties of glTF 1.0 extensions). */
        int descend = (cJSON_IsObject(c) || cJSON_IsArray(c)) && !in_extensions &&
                      (len > 0 || top_level_checked(c->string));
        if (descend && walk(c, where, len + n, cap, file, ext, err) != 0)
            return -1;
        where[len] = '\0';
    }
    return 0;
}

static int array_len(const cJSON *root, const char *key)
{
    return cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(root, key));
}

/* One index field of every element of an array must name an existing
 * element of another array. */
static int check_ref(const cJSON *root, const char *array, const char *field, const char *target,
                     const char *what, const char *file, ao_error *err)
{
    int limit = array_len(root, target), i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(root, array))
    {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(e, field);
        const cJSON *one;
        int k = 0;
        if (cJSON_IsArray(v)) {
            cJSON_ArrayForEach(one, v)
            {
                if (cJSON_IsNumber(one) && (one->valueint < 0 || one->valueint >= limit)) {
                    ao_error_set(err, AO_ERR_INPUT, "%s: %s[%d].%s[%d]: %s %d does not exist", file,
                                 array, i, field, k, what, one->valueint);
                    return -1;
                }
                k++;
            }
        } else if (cJSON_IsNumber(v) && (v->valueint < 0 || v->valueint >= limit)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %s[%d].%s: %s %d does not exist", file, array, i,
                         field, what, v->valueint);
            return -1;
        }
        i++;
    }
    return 0;
}

static int check_refs(const cJSON *root, const char *file, ao_error *err)
{
    if (check_ref(root, "accessors", "bufferView", "bufferViews", "buffer view", file, err) ||
        check_ref(root, "bufferViews", "buffer", "buffers", "buffer", file, err) ||
        check_ref(root, "nodes", "mesh", "meshes", "mesh", file, err) ||
        check_ref(root, "nodes", "camera", "cameras", "camera", file, err) ||
        check_ref(root, "nodes", "children", "nodes", "node", file, err) ||
        check_ref(root, "scenes", "nodes", "nodes", "node", file, err))
        return -1;
    int accessors = array_len(root, "accessors"), materials = array_len(root, "materials");
    int m = 0;
    const cJSON *mesh;
    cJSON_ArrayForEach(mesh, cJSON_GetObjectItemCaseSensitive(root, "meshes"))
    {
        int p = 0;
        const cJSON *prim;
        cJSON_ArrayForEach(prim, cJSON_GetObjectItemCaseSensitive(mesh, "primitives"))
        {
            const cJSON *v = cJSON_GetObjectItemCaseSensitive(prim, "indices");
            if (cJSON_IsNumber(v) && v->valueint >= accessors) {
                ao_error_set(err, AO_ERR_INPUT, "%s: meshes[%d].primitives[%d].indices: accessor %d does not exist",
                             file, m, p, v->valueint);
                return -1;
            }
            v = cJSON_GetObjectItemCaseSensitive(prim, "material");
            if (cJSON_IsNumber(v) && v->valueint >= materials) {
                ao_error_set(err, AO_ERR_INPUT, "%s: meshes[%d].primitives[%d].material: material %d does not exist",
                             file, m, p, v->valueint);
                return -1;
            }
            const cJSON *a;
            cJSON_ArrayForEach(a, cJSON_GetObjectItemCaseSensitive(prim, "attributes"))
            {
                if (cJSON_IsNumber(a) && (a->valueint < 0 || a->valueint >= accessors)) {
                    ao_error_set(err, AO_ERR_INPUT, "%s: meshes[%d].primitives[%d].attributes.%s: accessor %d does not exist",
                                 file, m, p, a->string, a->valueint);
                    return -1;
                }
            }
            p++;
        }
        m++;
    }
    const cJSON *scene = cJSON_GetObjectItemCaseSensitive(root, "scene");
    if (cJSON_IsNumber(scene) && scene->valueint >= array_len(root, "scenes")) {
        ao_error_set(err, AO_ERR_INPUT, "%s: scene: scene %d does not exist", file, scene->valueint);
        return -1;
    }
    return 0;
}

/* Returns the JSON text of a .gltf, or of a .glb's first chunk. */
static char *json_text(const char *path, size_t *size, ao_error *err)
{
    size_t n = 0;
    char *data = fs_read_all(path, FS_MAX_SCENE_FILE, &n, err);
    if (!data)
        return NULL;
    if (n >= 4 && memcmp(data, "glTF", 4) == 0) {
        uint32_t chunk_len, chunk_type;
        if (n < 20) {
            ao_error_set(err, AO_ERR_INPUT, "%s: truncated .glb header (%zu bytes)", path, n);
            free(data);
            return NULL;
        }
        memcpy(&chunk_len, data + 12, 4);
        memcpy(&chunk_type, data + 16, 4);
        if (chunk_type != 0x4E4F534Au || (size_t)chunk_len > n - 20) {
            ao_error_set(err, AO_ERR_INPUT, "%s: .glb JSON chunk is missing or truncated", path);
            free(data);
            return NULL;
        }
        memmove(data, data + 20, chunk_len);
        data[chunk_len] = '\0';
        n = chunk_len;
    }
    *size = n;
    return data;
}

int scene_check_schema(const char *path, ao_error *err)
{
    size_t n = 0;
    char *text = json_text(path, &n, err);
    if (!text)
        return -1;
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, n, &end, 0);
    if (!root || !cJSON_IsObject(root)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not valid glTF JSON (near byte %ld)", path,
                     end ? (long)(end - text) : 0L);
        cJSON_Delete(root);
        free(text);
        return -1;
    }
    char where[512] = "";
    int rc = walk(root, where, 0, sizeof where, path, 0, err);
    if (rc == 0)
        rc = check_refs(root, path, err);
    const cJSON *req = cJSON_GetObjectItemCaseSensitive(root, "extensionsRequired");
    const cJSON *e;
    cJSON_ArrayForEach(e, req)
    {
        if (rc == 0 && cJSON_IsString(e) &&
            (strcmp(e->valuestring, "EXT_meshopt_compression") == 0 ||
             strcmp(e->valuestring, "KHR_mesh_quantization") == 0)) {
            ao_error_set(err, AO_ERR_INPUT, "%s: extensionsRequired: unsupported extension %s",
                         path, e->valuestring);
            rc = -1;
        }
    }
    cJSON_Delete(root);
    free(text);
    return rc;
}
