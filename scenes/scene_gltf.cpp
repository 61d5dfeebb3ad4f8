// glTF loading through tinygltf, behind scene.h. The only file that includes
// tinygltf (its implementation is already compiled into Debian's library).
#include <tiny_gltf.h>
// Only the header: the decoder is libstb's (for an image's size from its header).
#include <stb_image.h>

#include "scene_draco.h"

#include <cjson/cJSON.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <array>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

extern "C" {
#include "fsutil.h"
#include "image.h"
#include "scene.h"
int scene_check_schema(const char *path, ao_error *err);
}

namespace {

struct Loader {
    Loader(const tinygltf::Model &m, const char *p, scene_load_desc d, ao_error *e)
        : model(m), path(p), desc(d), err(e) {}
    const tinygltf::Model &model;
    const char *path;
    scene_load_desc desc;
    ao_error *err;
    std::vector<double> world;       // 3 per vertex, world space, double
    std::vector<float> normals;      // 3 per vertex when asked
    std::vector<uint32_t> indices;
    std::vector<float> uvs;          // 2 per vertex once a masked primitive is seen
    std::vector<int32_t> tri_mask;   // per triangle: mask index or -1
    std::vector<scene_mask> masks;   // alpha owned here until moved into the scene
    std::vector<int> material_mask;  // per material: -2 not yet read, -1 opaque, else mask
    std::vector<int> material_texcoord; // per material: the mask's TEXCOORD set, -1 none
    const std::vector<std::vector<unsigned char>> *image_bytes = nullptr;
    std::vector<scene_entity> entities;
    std::vector<scene_camera> cameras; // eye in world space until the origin is known
    std::vector<char> on_stack;
    std::vector<int> chain;          // the nodes from the root to the one visited
    // The animation asked for (desc.anim_count): per node, its animated
    // translation, rotation and scale (channel index into tracks, -1 none).
    struct Track {
        std::vector<double> t, v;    // key times; values (3 per key for CUBICSPLINE: in, value, out)
        int ncomp = 0, interp = 0;   // 0 LINEAR, 1 STEP, 2 CUBICSPLINE
    };
    std::vector<Track> tracks;
    std::vector<std::array<int, 3>> node_tracks;
    std::vector<double> camera_poses; // the asked camera's, per time: eye, forward, up
    int pose_camera = -1;             // its index among the cameras
    uint32_t degenerate = 0, skipped = 0, skipped_cameras = 0;
    double draco_step = 0;
    bool failed = false;

    ~Loader()
    {
        for (auto &m : masks)
            std::free(m.alpha);
    }

    void fail(const char *fmt, ...) __attribute__((format(printf, 2, 3)))
    {
        if (failed)
            return;
        failed = true;
        char buf[400];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, sizeof buf, fmt, ap);
        va_end(ap);
        ao_error_set(err, AO_ERR_INPUT, "%s: %s", path, buf);
    }
};

std::string first_line(const std::string &s)
{
    size_t start = s.find_first_not_of(" \n\r\t");
    if (start == std::string::npos)
        return "unknown error";
    size_t end = s.find('\n', start);
    return s.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

void mat_identity(double m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = (i % 5 == 0) ? 1.0 : 0.0;
}

// A node's rest translation, rotation (x, y, z, w) and scale.
void node_trs(const tinygltf::Node &n, double t[3], double q[4], double s[3])
{
    t[0] = t[1] = t[2] = 0, s[0] = s[1] = s[2] = 1, q[0] = q[1] = q[2] = 0, q[3] = 1;
    for (size_t i = 0; i < 3 && i < n.translation.size(); i++)
        t[i] = n.translation[i];
    for (size_t i = 0; i < 3 && i < n.scale.size(); i++)
        s[i] = n.scale[i];
    for (size_t i = 0; i < 4 && i < n.rotation.size(); i++)
        q[i] = n.rotation[i];
}

// T * R * S, column-major.
void trs_matrix(const double t[3], const double q[4], const double s[3], double m[16])
{
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                   2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                   2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; c++)
        for (int row = 0; row < 3; row++)
            m[c * 4 + row] = r[c * 3 + row] * s[c];
    m[3] = m[7] = m[11] = 0;
    m[12] = t[0], m[13] = t[1], m[14] = t[2], m[15] = 1;
}

void node_local(const tinygltf::Node &n, double m[16])
{
    if (n.matrix.size() == 16) {
        for (int i = 0; i < 16; i++)
            m[i] = n.matrix[i];
        return;
    }
    double t[3], q[4], s[3];
    node_trs(n, t, q, s);
    trs_matrix(t, q, s, m);
}

// A checked view of an accessor's elements; `where` names it in errors.
struct View {
    const unsigned char *data = nullptr;
    size_t stride = 0, count = 0;
    int component = 0, ncomp = 0;
};

// The bytes of buffer view `index`, checked against its buffer; `where`
// names the field that refers to it.
bool buffer_view_bytes(Loader &L, int index, const std::string &where, const unsigned char **data,
                       size_t *size)
{
    const tinygltf::Model &m = L.model;
    if (index < 0 || (size_t)index >= m.bufferViews.size()) {
        L.fail("%s: buffer view %d does not exist", where.c_str(), index);
        return false;
    }
    const tinygltf::BufferView &bv = m.bufferViews[index];
    std::string bn = "bufferViews[" + std::to_string(index) + "]";
    if (bv.buffer < 0 || (size_t)bv.buffer >= m.buffers.size()) {
        L.fail("%s.buffer: buffer %d does not exist", bn.c_str(), bv.buffer);
        return false;
    }
    const tinygltf::Buffer &buf = m.buffers[bv.buffer];
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset) {
        L.fail("%s: bytes %zu..%zu lie outside buffers[%d] (%zu bytes)", bn.c_str(),
               (size_t)bv.byteOffset, (size_t)(bv.byteOffset + bv.byteLength), bv.buffer,
               buf.data.size());
        return false;
    }
    *data = buf.data.data() + bv.byteOffset;
    *size = bv.byteLength;
    return true;
}

bool accessor_view(Loader &L, int index, const std::string &where, View &v)
{
    const tinygltf::Model &m = L.model;
    if (index < 0 || (size_t)index >= m.accessors.size()) {
        L.fail("%s: accessor %d does not exist", where.c_str(), index);
        return false;
    }
    const tinygltf::Accessor &a = m.accessors[index];
    std::string an = "accessors[" + std::to_string(index) + "]";
    if (a.sparse.isSparse) {
        L.fail("%s: sparse accessors are not supported", an.c_str());
        return false;
    }
    const unsigned char *bytes;
    size_t nbytes;
    if (!buffer_view_bytes(L, a.bufferView, an + ".bufferView", &bytes, &nbytes))
        return false;
    const tinygltf::BufferView &bv = m.bufferViews[a.bufferView];
    std::string bn = "bufferViews[" + std::to_string(a.bufferView) + "]";
    int csize = tinygltf::GetComponentSizeInBytes(a.componentType);
    int ncomp = tinygltf::GetNumComponentsInType(a.type);
    if (csize <= 0 || ncomp <= 0) {
        L.fail("%s: bad componentType or type", an.c_str());
        return false;
    }
    size_t elem = (size_t)csize * ncomp;
    size_t stride = bv.byteStride ? bv.byteStride : elem;
    if (a.count > 0) {
        size_t need = a.byteOffset + stride * (a.count - 1) + elem;
        if (stride < elem || need > bv.byteLength || need < a.byteOffset) {
            L.fail("%s: %zu elements need %zu bytes but %s has %zu", an.c_str(), (size_t)a.count,
                   need, bn.c_str(), (size_t)bv.byteLength);
            return false;
        }
    }
    v.data = bytes + a.byteOffset;
    v.stride = stride;
    v.count = a.count;
    v.component = a.componentType;
    v.ncomp = ncomp;
    return true;
}

bool read_vec3(Loader &L, int acc, const std::string &where, std::vector<double> &out)
{
    View v;
    if (!accessor_view(L, acc, where, v))
        return false;
    if (v.ncomp != 3 || v.component != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        L.fail("%s: must be VEC3 of FLOAT", where.c_str());
        return false;
    }
    out.resize(v.count * 3);
    for (size_t i = 0; i < v.count; i++) {
        float f[3];
        std::memcpy(f, v.data + i * v.stride, sizeof f);
        for (int k = 0; k < 3; k++) {
            if (!std::isfinite(f[k])) {
                L.fail("%s: element %zu is not finite", where.c_str(), i);
                return false;
            }
            out[i * 3 + k] = f[k];
        }
    }
    return true;
}

// An accessor of FLOAT with ncomp components per element, finite.
bool read_floats(Loader &L, int acc, int ncomp, const std::string &where, std::vector<double> &out)
{
    View v;
    if (!accessor_view(L, acc, where, v))
        return false;
    if (v.ncomp != ncomp || v.component != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        L.fail("%s: must be %s of FLOAT", where.c_str(), ncomp == 1 ? "SCALAR" : ncomp == 3 ? "VEC3" : "VEC4");
        return false;
    }
    out.resize(v.count * ncomp);
    for (size_t i = 0; i < v.count; i++)
        for (int k = 0; k < ncomp; k++) {
            float f;
            std::memcpy(&f, v.data + i * v.stride + k * sizeof f, sizeof f);
            if (!std::isfinite(f)) {
                L.fail("%s: element %zu is not finite", where.c_str(), i);
                return false;
            }
            out[i * ncomp + k] = f;
        }
    return true;
}

// Animation desc.animation's channels of translation, rotation and scale,
// checked (weights, which move no camera, are skipped).
void read_animation(Loader &L)
{
    const tinygltf::Model &m = L.model;
    int a = L.desc.animation;
    if (a < 0 || (size_t)a >= m.animations.size()) {
        L.fail("animations: animation %d does not exist (the file has %zu)", a, m.animations.size());
        return;
    }
    L.node_tracks.assign(m.nodes.size(), {-1, -1, -1});
    const tinygltf::Animation &an = m.animations[a];
    for (size_t c = 0; c < an.channels.size() && !L.failed; c++) {
        const tinygltf::AnimationChannel &ch = an.channels[c];
        std::string w = "animations[" + std::to_string(a) + "].channels[" + std::to_string(c) + "]";
        static const char *const paths[3] = {"translation", "rotation", "scale"};
        int path = -1;
        for (int k = 0; k < 3; k++)
            if (ch.target_path == paths[k])
                path = k;
        if (path < 0)
            continue;
        if (ch.target_node < 0 || (size_t)ch.target_node >= m.nodes.size()) {
            L.fail("%s.target.node: node %d does not exist", w.c_str(), ch.target_node);
            return;
        }
        if (m.nodes[ch.target_node].matrix.size() == 16) {
            L.fail("%s.target.node: node %d has a matrix, which glTF does not animate", w.c_str(), ch.target_node);
            return;
        }
        if (ch.sampler < 0 || (size_t)ch.sampler >= an.samplers.size()) {
            L.fail("%s.sampler: sampler %d does not exist", w.c_str(), ch.sampler);
            return;
        }
        const tinygltf::AnimationSampler &sm = an.samplers[ch.sampler];
        std::string sw = "animations[" + std::to_string(a) + "].samplers[" + std::to_string(ch.sampler) + "]";
        Loader::Track tr;
        tr.ncomp = path == 1 ? 4 : 3;
        tr.interp = sm.interpolation == "STEP" ? 1 : sm.interpolation == "CUBICSPLINE" ? 2 : 0;
        if (!sm.interpolation.empty() && sm.interpolation != "LINEAR" && tr.interp == 0) {
            L.fail("%s.interpolation: '%s' is not LINEAR, STEP or CUBICSPLINE", sw.c_str(), sm.interpolation.c_str());
            return;
        }
        if (!read_floats(L, sm.input, 1, sw + ".input", tr.t) ||
            !read_floats(L, sm.output, tr.ncomp, sw + ".output", tr.v))
            return;
        size_t per = tr.interp == 2 ? 3 : 1;
        if (tr.t.empty() || tr.v.size() != tr.t.size() * per * tr.ncomp) {
            L.fail("%s: %zu key times and %zu values (%s wants %zu a key)", sw.c_str(), tr.t.size(),
                   tr.v.size() / tr.ncomp, tr.interp == 2 ? "CUBICSPLINE" : "it", per);
            return;
        }
        for (size_t i = 1; i < tr.t.size(); i++)
            if (!(tr.t[i] > tr.t[i - 1])) {
                L.fail("%s.input: key %zu at %g, not after %g", sw.c_str(), i, tr.t[i], tr.t[i - 1]);
                return;
            }
        L.node_tracks[ch.target_node][path] = (int)L.tracks.size();
        L.tracks.push_back(tr);
    }
}

// A track's value at time t (before the first key its first value, after
// the last its last), as glTF 2.0 defines its interpolations; rotations are
// slerped (LINEAR) and normalised.
void sample_track(const Loader::Track &k, double t, double *out)
{
    int c = k.ncomp, cubic = k.interp == 2;
    size_t n = k.t.size();
    auto value = [&](size_t i, int part) { return &k.v[((cubic ? 3 * i + part : i)) * c]; };
    /* The last key at or before t (a binary search: a file may hold
     * millions of keys). */
    size_t i = (size_t)(std::upper_bound(k.t.begin(), k.t.end(), t) - k.t.begin());
    i = i > 0 ? i - 1 : 0;
    if (t <= k.t[0] || i + 1 >= n || k.interp == 1) {
        const double *v = value(t <= k.t[0] ? 0 : i, 1);
        for (int j = 0; j < c; j++)
            out[j] = v[j];
        return;
    }
    double dt = k.t[i + 1] - k.t[i], s = (t - k.t[i]) / dt;
    const double *a = value(i, 1), *b = value(i + 1, 1);
    if (cubic) {
        const double *ma = value(i, 2), *mb = value(i + 1, 0);
        double s2 = s * s, s3 = s2 * s;
        for (int j = 0; j < c; j++)
            out[j] = (2 * s3 - 3 * s2 + 1) * a[j] + (s3 - 2 * s2 + s) * dt * ma[j] + (-2 * s3 + 3 * s2) * b[j] +
                     (s3 - s2) * dt * mb[j];
    } else if (c == 4) {
        double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3], sign = d < 0 ? -1 : 1;
        d = std::fabs(d);
        double wa = 1 - s, wb = s;
        if (d < 1 - 1e-9) {
            double th = std::acos(d), sn = std::sin(th);
            wa = std::sin((1 - s) * th) / sn, wb = std::sin(s * th) / sn;
        }
        for (int j = 0; j < 4; j++)
            out[j] = wa * a[j] + sign * wb * b[j];
    } else {
        for (int j = 0; j < c; j++)
            out[j] = a[j] + s * (b[j] - a[j]);
    }
    if (c == 4) {
        double l = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
        for (int j = 0; l > 0 && j < 4; j++)
            out[j] /= l;
    }
}

// Every requested time's world pose of the camera the visit is at: the
// chain's nodes, each at rest or as the animation moves it.
void camera_poses(Loader &L)
{
    for (int k = 0; k < L.desc.anim_count; k++) {
        double t = L.desc.anim_times[k], world[16];
        mat_identity(world);
        for (int node : L.chain) {
            const tinygltf::Node &n = L.model.nodes[node];
            double local[16], next[16];
            if (n.matrix.size() == 16) {
                node_local(n, local);
            } else {
                double tr[3], q[4], sc[3];
                node_trs(n, tr, q, sc);
                double *part[3] = {tr, q, sc};
                for (int p = 0; p < 3; p++)
                    if (L.node_tracks[node][p] >= 0)
                        sample_track(L.tracks[L.node_tracks[node][p]], t, part[p]);
                trs_matrix(tr, q, sc, local);
            }
            mat4_mul(world, local, next);
            std::memcpy(world, next, sizeof world);
        }
        for (int r = 0; r < 3; r++)
            L.camera_poses.push_back(world[12 + r]);
        for (int r = 0; r < 3; r++)
            L.camera_poses.push_back(-world[8 + r]);
        for (int r = 0; r < 3; r++)
            L.camera_poses.push_back(world[4 + r]);
    }
}

bool read_indices(Loader &L, int acc, const std::string &where, std::vector<uint32_t> &out)
{
    View v;
    if (!accessor_view(L, acc, where, v))
        return false;
    if (v.ncomp != 1 || (v.component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                         v.component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                         v.component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
        L.fail("%s: must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
               where.c_str());
        return false;
    }
    out.resize(v.count);
    for (size_t i = 0; i < v.count; i++) {
        const unsigned char *p = v.data + i * v.stride;
        if (v.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
            out[i] = p[0];
        } else if (v.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            uint16_t s;
            std::memcpy(&s, p, 2);
            out[i] = s;
        } else {
            std::memcpy(&out[i], p, 4);
        }
    }
    return true;
}

void face_normal(const double *a, const double *b, const double *c, double n[3])
{
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

// Texture coordinates: VEC2 of FLOAT, or of normalised UNSIGNED_BYTE/SHORT.
bool read_uv(Loader &L, int acc, const std::string &where, std::vector<float> &out)
{
    View v;
    if (!accessor_view(L, acc, where, v))
        return false;
    int c = v.component;
    if (v.ncomp != 2 || (c != TINYGLTF_COMPONENT_TYPE_FLOAT &&
                         c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                         c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)) {
        L.fail("%s: must be VEC2 of FLOAT, UNSIGNED_BYTE or UNSIGNED_SHORT", where.c_str());
        return false;
    }
    out.resize(v.count * 2);
    for (size_t i = 0; i < v.count; i++) {
        const unsigned char *p = v.data + i * v.stride;
        for (int k = 0; k < 2; k++) {
            float f;
            if (c == TINYGLTF_COMPONENT_TYPE_FLOAT) {
                std::memcpy(&f, p + 4 * k, 4);
            } else if (c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
                f = p[k] / 255.0f;
            } else {
                uint16_t u16;
                std::memcpy(&u16, p + 2 * k, 2);
                f = u16 / 65535.0f;
            }
            if (!std::isfinite(f)) {
                L.fail("%s: element %zu is not finite", where.c_str(), i);
                return false;
            }
            out[i * 2 + k] = f;
        }
    }
    return true;
}

scene_wrap wrap_mode(int gl)
{
    return gl == 33071 ? SCENE_WRAP_CLAMP : gl == 33648 ? SCENE_WRAP_MIRROR : SCENE_WRAP_REPEAT;
}

// The mask of material `mi`: -1 when it is opaque, else an index into
// L.masks (read once per material). *texcoord gets the TEXCOORD set it reads.
int material_mask(Loader &L, int mi, int *texcoord)
{
    const tinygltf::Model &m = L.model;
    *texcoord = -1;
    if (mi < 0 || (size_t)mi >= m.materials.size())
        return -1;
    if (L.material_mask[mi] != -2) {
        *texcoord = L.material_texcoord[mi];
        return L.material_mask[mi];
    }
    const tinygltf::Material &mat = m.materials[mi];
    const auto &pbr = mat.pbrMetallicRoughness;
    L.material_mask[mi] = -1;
    if (mat.alphaMode != "MASK" && mat.alphaMode != "BLEND")
        return -1;
    std::string where = "materials[" + std::to_string(mi) + "]";
    scene_mask mk;
    std::memset(&mk, 0, sizeof mk);
    mk.material = mi;
    mk.factor = pbr.baseColorFactor.size() == 4 ? (float)pbr.baseColorFactor[3] : 1.0f;
    mk.cutoff = mat.alphaMode == "MASK" ? (float)mat.alphaCutoff : 0.5f;
    mk.width = mk.height = 1;
    int tex = pbr.baseColorTexture.index;
    if (tex < 0 && mk.factor >= mk.cutoff)
        return -1; // uniformly kept: nothing to cut
    std::vector<uint8_t> alpha(1, 255);
    if (tex >= 0) {
        if (pbr.baseColorTexture.extensions.count("KHR_texture_transform")) {
            L.fail("%s.pbrMetallicRoughness.baseColorTexture: unsupported extension "
                   "KHR_texture_transform on a masked material", where.c_str());
            return -1;
        }
        if ((size_t)tex >= m.textures.size()) {
            L.fail("%s.pbrMetallicRoughness.baseColorTexture.index: texture %d does not exist",
                   where.c_str(), tex);
            return -1;
        }
        const tinygltf::Texture &t = m.textures[tex];
        std::string tw = "textures[" + std::to_string(tex) + "]";
        if (t.source < 0 || (size_t)t.source >= m.images.size()) {
            L.fail("%s.source: image %d does not exist", tw.c_str(), t.source);
            return -1;
        }
        if ((size_t)t.source >= L.image_bytes->size() || (*L.image_bytes)[t.source].empty()) {
            const std::string &uri = m.images[t.source].uri;
            L.fail("images[%d]: cannot read the alpha mask of %s%s%s%s", t.source, where.c_str(),
                   uri.empty() ? "" : " from '", uri.size() > 200 ? "(data)" : uri.c_str(),
                   uri.empty() ? "" : "'");
            return -1;
        }
        if (t.sampler >= 0 && (size_t)t.sampler < m.samplers.size()) {
            mk.wrap_s = wrap_mode(m.samplers[t.sampler].wrapS);
            mk.wrap_t = wrap_mode(m.samplers[t.sampler].wrapT);
        }
        const std::vector<unsigned char> &bytes = (*L.image_bytes)[t.source];
        // The image's size from its header, before it is decoded: a small
        // file may declare a huge image.
        int iw = 0, ih = 0, ic = 0;
        if (!stbi_info_from_memory(bytes.data(), (int)bytes.size(), &iw, &ih, &ic)) {
            L.fail("images[%d]: cannot decode the alpha mask of %s: %s", t.source, where.c_str(),
                   stbi_failure_reason());
            return -1;
        }
        if (iw > SCENE_MAX_MASK_SIDE || ih > SCENE_MAX_MASK_SIDE || iw < 1 || ih < 1) {
            L.fail("images[%d]: the alpha mask of %s is %dx%d, outside 1..%d on a side",
                   t.source, where.c_str(), iw, ih, SCENE_MAX_MASK_SIDE);
            return -1;
        }
        tinygltf::Image img;
        std::string e, w;
        if (!tinygltf::LoadImageData(&img, t.source, &e, &w, 0, 0, bytes.data(), (int)bytes.size(),
                                     nullptr) ||
            img.width <= 0 || img.height <= 0 || img.component <= 0 ||
            (img.bits != 8 && img.bits != 16) ||
            img.image.size() < (size_t)img.width * img.height * img.component * (img.bits / 8)) {
            L.fail("images[%d]: cannot decode the alpha mask of %s: %s", t.source, where.c_str(),
                   first_line(e).c_str());
            return -1;
        }
        mk.width = img.width, mk.height = img.height;
        alpha.assign((size_t)img.width * img.height, 255);
        // Grey+alpha or RGBA carry alpha in their last channel; others are opaque.
        if (img.component == 2 || img.component == 4) {
            size_t bpc = (size_t)img.bits / 8, px = (size_t)img.component * bpc;
            for (size_t i = 0; i < alpha.size(); i++) {
                const unsigned char *a = &img.image[i * px + (img.component - 1) * bpc];
                // 16-bit: the high byte (stb returns host order).
                alpha[i] = bpc == 1 ? a[0] : (uint8_t)(((unsigned)a[0] | (unsigned)a[1] << 8) >> 8);
            }
        }
        L.material_texcoord[mi] = *texcoord = pbr.baseColorTexture.texCoord;
    }
    mk.alpha = (uint8_t *)std::malloc(alpha.size());
    if (!mk.alpha) {
        L.fail("out of memory");
        return -1;
    }
    std::memcpy(mk.alpha, alpha.data(), alpha.size());
    L.masks.push_back(mk);
    L.material_mask[mi] = (int)L.masks.size() - 1;
    return L.material_mask[mi];
}

// Where a primitive's attributes come from: its accessors, or for those the
// KHR_draco_mesh_compression extension names, its decoded Draco mesh (the
// accessors then give only the count, which must match).
struct PrimitiveSource {
    Loader &L;
    const tinygltf::Primitive &p;
    std::string where;
    bool draco = false;
    DracoMesh dm;
    std::map<std::string, int> draco_ids; // attribute name -> Draco unique id

    PrimitiveSource(Loader &l, const tinygltf::Primitive &prim, std::string w)
        : L(l), p(prim), where(std::move(w)) {}

    bool open()
    {
        auto it = p.extensions.find("KHR_draco_mesh_compression");
        if (it == p.extensions.end())
            return true;
        draco = true;
        const tinygltf::Value &x = it->second;
        std::string xw = where + ".extensions.KHR_draco_mesh_compression";
        if (!x.IsObject() || !x.Has("bufferView") || !x.Get("bufferView").IsInt() ||
            !x.Has("attributes") || !x.Get("attributes").IsObject()) {
            L.fail("%s: needs a bufferView and an attributes object", xw.c_str());
            return false;
        }
        const tinygltf::Value &attrs = x.Get("attributes");
        for (const std::string &k : attrs.Keys()) {
            if (!attrs.Get(k).IsInt()) {
                L.fail("%s.attributes.%s: expected a Draco attribute id", xw.c_str(), k.c_str());
                return false;
            }
            draco_ids[k] = attrs.Get(k).Get<int>();
        }
        const unsigned char *bytes;
        size_t size;
        if (!buffer_view_bytes(L, x.Get("bufferView").Get<int>(), xw + ".bufferView", &bytes, &size))
            return false;
        std::string why;
        if (!draco_decode(bytes, size, dm, &why)) {
            L.fail("%s: %s", xw.c_str(), why.c_str());
            return false;
        }
        L.draco_step = std::max(L.draco_step, dm.position_step);
        return true;
    }

    // The Draco values of attribute `name` (comps floats per point), or
    // nullptr when it is not compressed; fails (and returns nullptr) on a
    // mismatch with its accessor.
    const std::vector<float> *draco_values(const std::string &name, int comps, bool *failed)
    {
        *failed = false;
        auto id = draco_ids.find(name);
        if (!draco || id == draco_ids.end())
            return nullptr;
        std::string aw = where + ".attributes." + name;
        auto v = dm.values.find(id->second);
        if (v == dm.values.end() || dm.components[id->second] != comps) {
            L.fail("%s: Draco attribute %d is missing or has not %d components", aw.c_str(),
                   id->second, comps);
            *failed = true;
            return nullptr;
        }
        auto acc = p.attributes.find(name);
        if (acc != p.attributes.end() && acc->second >= 0 &&
            (size_t)acc->second < L.model.accessors.size() &&
            L.model.accessors[acc->second].count != dm.points) {
            L.fail("%s: accessor count %zu differs from the Draco mesh's %zu points", aw.c_str(),
                   (size_t)L.model.accessors[acc->second].count, dm.points);
            *failed = true;
            return nullptr;
        }
        return &v->second;
    }

    bool vec3(const std::string &name, int accessor, std::vector<double> &out)
    {
        bool failed;
        const std::vector<float> *d = draco_values(name, 3, &failed);
        if (failed)
            return false;
        if (!d)
            return read_vec3(L, accessor, where + ".attributes." + name, out);
        if (!all_finite(name, *d, 3))
            return false;
        out.assign(d->begin(), d->end());
        return true;
    }

    bool uv(const std::string &name, int accessor, std::vector<float> &out)
    {
        bool failed;
        const std::vector<float> *d = draco_values(name, 2, &failed);
        if (failed)
            return false;
        if (!d)
            return read_uv(L, accessor, where + ".attributes." + name, out);
        if (!all_finite(name, *d, 2))
            return false;
        out = *d;
        return true;
    }

    // Decoded values are checked as the accessors' are: finite.
    bool all_finite(const std::string &name, const std::vector<float> &v, int comps)
    {
        for (size_t i = 0; i < v.size(); i++)
            if (!std::isfinite(v[i])) {
                L.fail("%s.attributes.%s: element %zu is not finite", where.c_str(), name.c_str(),
                       i / comps);
                return false;
            }
        return true;
    }

    bool indices(std::vector<uint32_t> &out, size_t nv)
    {
        if (draco) {
            out.swap(dm.indices); // read once: no copy of a large mesh's faces
            return true;
        }
        if (p.indices < 0) {
            out.resize(nv);
            for (size_t i = 0; i < nv; i++)
                out[i] = (uint32_t)i;
            return true;
        }
        if (!read_indices(L, p.indices, where + ".indices", out))
            return false;
        for (size_t i = 0; i < out.size(); i++)
            if (out[i] >= nv) {
                L.fail("%s.indices: index %u at %zu is out of range (%zu vertices)", where.c_str(),
                       out[i], i, nv);
                return false;
            }
        return true;
    }
};

// A primitive's normals in world space (its own, else smooth ones from its
// faces), for vertices base .. base + nv; false when the file's are bad.
static bool add_normals(Loader &L, const tinygltf::Primitive &p, PrimitiveSource &src,
                        const std::string &where, const double xf[16],
                        const std::vector<double> &pos, const std::vector<uint32_t> &tris,
                        size_t base, size_t nv)
{
    L.normals.resize((base + nv) * 3, 0.0f);
    auto nit = p.attributes.find("NORMAL");
    std::vector<double> nrm;
    bool have = nit != p.attributes.end();
    if (have && !src.vec3("NORMAL", nit->second, nrm))
        return false;
    if (have && nrm.size() != pos.size()) {
        L.fail("%s.attributes.NORMAL: count differs from POSITION", where.c_str());
        return false;
    }
    // Normals transform by the inverse transpose A^-T of the upper 3x3 A.
    // The cofactor matrix C equals det(A) A^-T, so C n, renormalised and
    // multiplied by the sign of det(A), is the transformed normal. (Its
    // transpose, the adjugate, is det(A) A^-1: right only for normals of
    // unrotated nodes, mirrored for rotated ones.) xf is column-major:
    // A[r][c] = xf[c * 4 + r]; cof[] below holds C column by column.
    const double *m = xf;
    double cof[9] = {m[5] * m[10] - m[6] * m[9],  m[6] * m[8] - m[4] * m[10],
                     m[4] * m[9] - m[5] * m[8],   m[2] * m[9] - m[1] * m[10],
                     m[0] * m[10] - m[2] * m[8],  m[1] * m[8] - m[0] * m[9],
                     m[1] * m[6] - m[2] * m[5],   m[2] * m[4] - m[0] * m[6],
                     m[0] * m[5] - m[1] * m[4]};
    if (!have) {
        // No normals in the file: smooth ones from the faces (area-weighted).
        nrm.assign(pos.size(), 0.0);
        for (size_t t = 0; t < tris.size(); t += 3) {
            double n[3];
            face_normal(&pos[tris[t] * 3], &pos[tris[t + 1] * 3], &pos[tris[t + 2] * 3], n);
            for (int k = 0; k < 3; k++)
                for (int r = 0; r < 3; r++)
                    nrm[tris[t + k] * 3 + r] += n[r];
        }
    }
    const double det = m[0] * cof[0] + m[4] * cof[3] + m[8] * cof[6];
    const double sign = det < 0 ? -1.0 : 1.0;
    for (size_t i = 0; i < nv; i++) {
        const double *q = &nrm[i * 3];
        double w[3];
        for (int r = 0; r < 3; r++)
            w[r] = sign * (cof[r] * q[0] + cof[3 + r] * q[1] + cof[6 + r] * q[2]);
        double len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        for (int r = 0; r < 3; r++)
            L.normals[(base + i) * 3 + r] = len > 0 ? (float)(w[r] / len) : (r == 1);
    }
    return true;
}

void add_primitive(Loader &L, int mesh_index, int prim_index, const double xf[16],
                   scene_entity &ent)
{
    const tinygltf::Primitive &p = L.model.meshes[mesh_index].primitives[prim_index];
    std::string where =
        "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(prim_index) + "]";
    PrimitiveSource src(L, p, where);
    if (!src.open())
        return;
    int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        L.skipped++;
        return;
    }
    if (src.draco && mode != TINYGLTF_MODE_TRIANGLES) {
        L.fail("%s.mode: a Draco-compressed primitive must be TRIANGLES", where.c_str());
        return;
    }
    auto pos_it = p.attributes.find("POSITION");
    if (pos_it == p.attributes.end()) {
        L.fail("%s.attributes: no POSITION", where.c_str());
        return;
    }
    std::vector<double> pos;
    if (!src.vec3("POSITION", pos_it->second, pos))
        return;
    size_t nv = pos.size() / 3;
    std::vector<uint32_t> idx;
    if (!src.indices(idx, nv))
        return;
    std::vector<uint32_t> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        tris.swap(idx); // no copy: at 10M triangles a copy is 120 MB of peak memory
        tris.resize((tris.size() / 3) * 3);
    } else {
        for (size_t i = 0; i + 2 < idx.size(); i++) {
            uint32_t a, b, c;
            if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                // Alternate the winding so that every triangle keeps the strip's.
                a = idx[i + (i & 1)], b = idx[i + 1 - (i & 1)], c = idx[i + 2];
            } else {
                a = idx[0], b = idx[i + 1], c = idx[i + 2];
            }
            tris.push_back(a), tris.push_back(b), tris.push_back(c);
        }
    }
    // To world space, in double.
    size_t base = L.world.size() / 3;
    L.world.resize((base + nv) * 3);
    for (size_t i = 0; i < nv; i++) {
        const double *q = &pos[i * 3];
        for (int r = 0; r < 3; r++) {
            double w = xf[r] * q[0] + xf[4 + r] * q[1] + xf[8 + r] * q[2] + xf[12 + r];
            if (!std::isfinite(w)) {
                L.fail("%s.attributes.POSITION: element %zu is not finite in world space",
                       where.c_str(), i);
                return;
            }
            L.world[(base + i) * 3 + r] = w;
        }
    }
    if (base + nv > 0xffffffffu) {
        L.fail("%s: more than 2^32 vertices", where.c_str());
        return;
    }
    for (size_t t = 0; t < tris.size(); t += 3) {
        const uint32_t a = tris[t], b = tris[t + 1], c = tris[t + 2];
        double n[3];
        face_normal(&L.world[(base + a) * 3], &L.world[(base + b) * 3], &L.world[(base + c) * 3],
                    n);
        if (n[0] == 0 && n[1] == 0 && n[2] == 0)
            L.degenerate++;
        L.indices.push_back((uint32_t)base + a);
        L.indices.push_back((uint32_t)base + b);
        L.indices.push_back((uint32_t)base + c);
    }
    ent.triangle_count += (uint32_t)(tris.size() / 3);

    int texcoord = -1;
    int mask = material_mask(L, p.material, &texcoord);
    if (L.failed)
        return;
    if (mask >= 0 || !L.uvs.empty())
        L.uvs.resize((base + nv) * 2, 0.0f);
    if (mask >= 0 && texcoord >= 0) {
        std::string an = "TEXCOORD_" + std::to_string(texcoord);
        auto it = p.attributes.find(an);
        if (it == p.attributes.end()) {
            L.fail("%s.attributes: no %s for the alpha mask of materials[%d]", where.c_str(),
                   an.c_str(), p.material);
            return;
        }
        std::vector<float> uv;
        if (!src.uv(an, it->second, uv))
            return;
        if (uv.size() / 2 != nv) {
            L.fail("%s.attributes.%s: count differs from POSITION", where.c_str(), an.c_str());
            return;
        }
        std::memcpy(&L.uvs[base * 2], uv.data(), uv.size() * sizeof(float));
    }
    L.tri_mask.insert(L.tri_mask.end(), tris.size() / 3, mask);

    if (L.desc.normals && !add_normals(L, p, src, where, xf, pos, tris, base, nv))
        return;
    if (L.desc.materials && ent.triangle_count == tris.size() / 3 && p.material >= 0 &&
        (size_t)p.material < L.model.materials.size()) {
        const auto &f = L.model.materials[p.material].pbrMetallicRoughness.baseColorFactor;
        for (int k = 0; k < 3 && (size_t)k < f.size(); k++)
            ent.base_color[k] = (float)f[k];
    }
}

bool extras_bool(const tinygltf::Value &extras, const char *key, int *out)
{
    if (!extras.IsObject() || !extras.Has(key))
        return false;
    const tinygltf::Value &v = extras.Get(key);
    if (v.IsBool()) {
        *out = v.Get<bool>();
        return true;
    }
    return false;
}

void visit_node(Loader &L, int index, const double parent[16], int parent_ssao, int depth)
{
    if (L.failed)
        return;
    const tinygltf::Model &m = L.model;
    if (index < 0 || (size_t)index >= m.nodes.size()) {
        L.fail("nodes[%d]: node does not exist", index);
        return;
    }
    if (L.on_stack[index] || depth > 1000) {
        L.fail("nodes[%d]: the node hierarchy has a cycle", index);
        return;
    }
    L.on_stack[index] = 1;
    L.chain.push_back(index);
    const tinygltf::Node &n = m.nodes[index];
    double local[16], xf[16];
    node_local(n, local);
    mat4_mul(parent, local, xf);
    int ssao = parent_ssao;
    if (n.extras.IsObject() && n.extras.Has("ssao") && !extras_bool(n.extras, "ssao", &ssao)) {
        L.fail("nodes[%d].extras.ssao: must be true or false", index);
        return;
    }
    if (n.mesh >= 0) {
        if ((size_t)n.mesh >= m.meshes.size()) {
            L.fail("nodes[%d].mesh: mesh %d does not exist", index, n.mesh);
            return;
        }
        scene_entity e;
        std::memset(&e, 0, sizeof e);
        std::snprintf(e.name, sizeof e.name, "%s",
                      n.name.empty() ? ("nodes[" + std::to_string(index) + "]").c_str()
                                     : n.name.c_str());
        e.node = index;
        e.mesh = n.mesh;
        e.ssao = ssao;
        e.base_color[0] = e.base_color[1] = e.base_color[2] = 0.8f;
        e.first_triangle = (uint32_t)(L.indices.size() / 3);
        for (size_t p = 0; p < m.meshes[n.mesh].primitives.size() && !L.failed; p++)
            add_primitive(L, n.mesh, (int)p, xf, e);
        L.entities.push_back(e);
    }
    if (n.camera >= 0) {
        if ((size_t)n.camera >= m.cameras.size()) {
            L.fail("nodes[%d].camera: camera %d does not exist", index, n.camera);
            return;
        }
        const tinygltf::Camera &c = m.cameras[n.camera];
        if (c.type != "perspective") {
            L.skipped_cameras++;
        } else {
            scene_camera sc;
            std::memset(&sc, 0, sizeof sc);
            std::snprintf(sc.name, sizeof sc.name, "%s",
                          !c.name.empty() ? c.name.c_str()
                          : !n.name.empty() ? n.name.c_str()
                                            : ("cameras[" + std::to_string(n.camera) + "]").c_str());
            sc.yfov = c.perspective.yfov;
            sc.aspect = c.perspective.aspectRatio;
            sc.znear = c.perspective.znear;
            sc.zfar = c.perspective.zfar;
            if (!(sc.yfov > 0 && sc.yfov < M_PI) || !(sc.znear > 0) ||
                !(sc.zfar == 0 || sc.zfar > sc.znear)) {
                L.fail("cameras[%d].perspective: yfov, znear or zfar out of range", n.camera);
                return;
            }
            for (int r = 0; r < 3; r++) {
                sc.eye[r] = xf[12 + r];
                sc.forward[r] = -xf[8 + r];
                sc.up[r] = xf[4 + r];
            }
            L.cameras.push_back(sc);
            /* Only the camera asked for: a file of many cameras must not
             * make a pose for each at every frame. */
            int index = (int)L.cameras.size() - 1;
            bool asked = L.desc.anim_camera >= 0 ? index == L.desc.anim_camera
                         : L.desc.anim_camera_name && std::strcmp(sc.name, L.desc.anim_camera_name) == 0;
            if (L.desc.anim_count > 0 && asked && L.pose_camera < 0) {
                L.pose_camera = index;
                camera_poses(L);
            }
        }
    }
    for (int child : n.children)
        visit_node(L, child, xf, ssao, depth + 1);
    L.on_stack[index] = 0;
    L.chain.pop_back();
}

// tinygltf decodes every image as it reads the file; the suite needs only
// the alpha of masked materials, so it keeps the encoded bytes and decodes
// those alone (material_mask). Materials are read before images, so a file
// with no masked material keeps none.
struct ImageKeeper {
    const tinygltf::Model *model = nullptr;
    int any_masked = -1; // -1: not yet looked
    std::vector<std::vector<unsigned char>> bytes;
};

bool keep_image_bytes(tinygltf::Image *, const int index, std::string *, std::string *, int, int,
                      const unsigned char *bytes, int size, void *user)
{
    auto *k = static_cast<ImageKeeper *>(user);
    if (k->any_masked < 0) {
        k->any_masked = 0;
        for (const auto &m : k->model->materials)
            k->any_masked |= m.alphaMode == "MASK" || m.alphaMode == "BLEND";
    }
    if (index < 0 || !k->any_masked)
        return true;
    if ((size_t)index >= k->bytes.size())
        k->bytes.resize((size_t)index + 1);
    k->bytes[index].assign(bytes, bytes + (size > 0 ? size : 0));
    return true;
}

// A list of names; anything else is a problem, named by key.
void copy_list(const tinygltf::Value &v, const std::string &where, char *out, size_t size,
               ao_error *e)
{
    out[0] = '\0';
    if (!v.IsArray()) {
        ao_error_add(e, AO_ERR_INPUT, "%s: expected a list of names", where.c_str());
        return;
    }
    std::string s;
    for (size_t i = 0; i < v.ArrayLen(); i++) {
        if (!v.Get((int)i).IsString()) {
            ao_error_add(e, AO_ERR_INPUT, "%s[%zu]: expected a name", where.c_str(), i);
            continue;
        }
        s += (s.empty() ? "" : ",") + v.Get((int)i).Get<std::string>();
    }
    if (s.size() >= size)
        ao_error_add(e, AO_ERR_INPUT, "%s: longer than %zu characters", where.c_str(), size - 1);
    std::snprintf(out, size, "%s", s.c_str());
}

// The scene's extras {"ssaoval": {...}}: every key checked, every problem
// reported at once, naming the file and the key.
void read_defaults(const tinygltf::Value &extras, const char *path, int si, scene_defaults &d,
                   ao_error *err)
{
    if (!extras.IsObject() || !extras.Has("ssaoval"))
        return;
    const tinygltf::Value &x = extras.Get("ssaoval");
    std::string base = std::string(path) + ": scenes[" + std::to_string(si) + "].extras.ssaoval";
    ao_error e = {};
    if (!x.IsObject()) {
        ao_error_set(err, AO_ERR_INPUT, "%s: expected an object", base.c_str());
        return;
    }
    static const char *const keys[] = {"ao_radius", "params", "metrics", "measures",
                                       "description"};
    for (const std::string &k : x.Keys()) {
        bool known = false;
        for (const char *kk : keys)
            known |= k == kk;
        if (!known)
            ao_error_add(&e, AO_ERR_INPUT, "%s.%s: unknown key (ao_radius, params, metrics, "
                         "measures, description)", base.c_str(), k.c_str());
    }
    if (x.Has("ao_radius")) {
        const tinygltf::Value &r = x.Get("ao_radius");
        double v = r.IsNumber() ? r.GetNumberAsDouble() : NAN;
        if (!(v > 0) || !std::isfinite(v)) {
            ao_error_add(&e, AO_ERR_INPUT, "%s.ao_radius: expected a positive number of world "
                         "units", base.c_str());
        } else {
            d.has_ao_radius = 1;
            d.ao_radius = v;
        }
    }
    if (x.Has("params"))
        copy_list(x.Get("params"), base + ".params", d.params, sizeof d.params, &e);
    if (x.Has("metrics"))
        copy_list(x.Get("metrics"), base + ".metrics", d.metrics, sizeof d.metrics, &e);
    const struct { const char *key; char *out; size_t size; } strs[] = {
        {"measures", d.measures, sizeof d.measures},
        {"description", d.description, sizeof d.description}};
    for (const auto &t : strs) {
        if (!x.Has(t.key))
            continue;
        if (!x.Get(t.key).IsString())
            ao_error_add(&e, AO_ERR_INPUT, "%s.%s: expected a string", base.c_str(), t.key);
        else
            std::snprintf(t.out, t.size, "%s", x.Get(t.key).Get<std::string>().c_str());
    }
    if (e.code)
        ao_error_set(err, e.code, "%s", e.msg);
}


// tinygltf, built without Draco, refuses a primitive whose indices accessor
// has no buffer view, which is how Draco primitives are written. Their faces
// come from the Draco mesh, so those primitives lose "indices" in the
// document tinygltf reads: `out` gets the file's bytes with that change
// (.glb: the JSON chunk replaced). False (and `out` empty) when the file has
// no Draco primitive or cannot be read this way: then it is read as it is.
bool without_draco_indices(const char *path, bool glb, std::string &out)
{
    out.clear();
    size_t n = 0;
    char *bytes = fs_read_all(path, FS_MAX_SCENE_FILE, &n, nullptr);
    if (!bytes)
        return false;
    std::string file(bytes, n);
    std::free(bytes);
    if (file.find("KHR_draco_mesh_compression") == std::string::npos)
        return false;
    size_t json_at = 0, json_len = file.size();
    if (glb) {
        uint32_t h[5];
        if (file.size() < 20)
            return false;
        std::memcpy(h, file.data(), sizeof h);
        if (h[4] != 0x4E4F534Au || (size_t)h[3] > file.size() - 20)
            return false;
        json_at = 20, json_len = h[3];
    }
    cJSON *root = cJSON_ParseWithLength(file.data() + json_at, json_len);
    if (!root)
        return false;
    bool changed = false;
    cJSON *mesh;
    cJSON_ArrayForEach(mesh, cJSON_GetObjectItemCaseSensitive(root, "meshes"))
    {
        cJSON *prim;
        cJSON_ArrayForEach(prim, cJSON_GetObjectItemCaseSensitive(mesh, "primitives"))
        {
            cJSON *ext = cJSON_GetObjectItemCaseSensitive(prim, "extensions");
            if (cJSON_GetObjectItemCaseSensitive(ext, "KHR_draco_mesh_compression") &&
                cJSON_GetObjectItemCaseSensitive(prim, "indices")) {
                cJSON_DeleteItemFromObjectCaseSensitive(prim, "indices");
                changed = true;
            }
        }
    }
    char *json = changed ? cJSON_PrintUnformatted(root) : nullptr;
    cJSON_Delete(root);
    if (!json)
        return false;
    std::string text(json);
    std::free(json);
    if (!glb) {
        out = text;
        return true;
    }
    while (text.size() % 4)
        text += ' ';
    std::string rest = file.substr(json_at + json_len);
    uint32_t h[5] = {0x46546C67u, 2, (uint32_t)(20 + text.size() + rest.size()),
                     (uint32_t)text.size(), 0x4E4F534Au};
    out.assign(reinterpret_cast<const char *>(h), sizeof h);
    out += text;
    out += rest;
    return true;
}

// Every file tinygltf opens goes through these: only regular files, each
// under its size cap (fs_read_all), never waited on, and none outside the
// scene's folder unless the user allows it: a scene from someone else must
// not read /etc/passwd (or a folder, a FIFO, a device) into a buffer.
struct FileGuard {
    std::string main;      // the glTF itself, wherever the user put it
    std::string folder;    // realpath of its folder
    bool allow_outside = false;
    std::string refused;   // the first refusal, for the error message
};

bool guarded_exists(const std::string &path, void *)
{
    struct stat st;
    return stat(path.c_str(), &st) == 0; // the read says what is wrong with it
}

std::string guarded_expand(const std::string &path, void *)
{
    return path; // no ~ or $VAR: a uri names a file, nothing else
}

bool guarded_read(std::vector<unsigned char> *out, std::string *err, const std::string &path,
                  void *user)
{
    auto *g = static_cast<FileGuard *>(user);
    auto refuse = [&](const std::string &why) {
        if (g->refused.empty())
            g->refused = why;
        if (err)
            *err += why;
        return false;
    };
    if (path != g->main && !g->allow_outside) {
        char *real = realpath(path.c_str(), nullptr);
        std::string r = real ? real : "";
        std::free(real);
        if (r.empty())
            return refuse(path + ": cannot open: " + std::strerror(errno));
        if (r.compare(0, g->folder.size() + 1, g->folder + "/") != 0)
            return refuse(path + ": outside the scene's folder " + g->folder +
                          " (--allow-outside-files reads it)");
    }
    ao_error e = {};
    size_t n = 0;
    char *bytes = fs_read_all(path.c_str(), FS_MAX_SCENE_FILE, &n, &e);
    if (!bytes)
        return refuse(e.msg);
    out->assign(bytes, bytes + n);
    std::free(bytes);
    return true;
}

bool refuse_write(std::string *err, const std::string &path, const std::vector<unsigned char> &,
                  void *)
{
    if (err)
        *err += path + ": the loader writes nothing";
    return false;
}

scene *load(const char *path, const scene_load_desc &desc, ao_error *err);

} // namespace

// Memory failures anywhere in tinygltf or the loader are one line, never an
// abort: a hostile file can ask for more than there is.
extern "C" scene *scene_load(const char *path, const scene_load_desc *desc_in, ao_error *err)
{
    try {
        return load(path, desc_in ? *desc_in : scene_load_desc{}, err);
    } catch (const std::bad_alloc &) {
        ao_error_set(err, AO_ERR_INPUT, "%s: out of memory while loading (the file asks for more "
                     "than this machine has)", path);
    } catch (const std::exception &x) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot load: %s", path, x.what());
    }
    return nullptr;
}

namespace {

// The scene of what the loader gathered: bounds and origin, positions
// relative to it (float), indices, entities, cameras, normals and masks,
// all owned by the scene.
scene *make_scene(Loader &L, const scene_load_desc &desc, const char *path,
                  const scene_defaults &defaults, uint64_t content, ao_error *err)
{
    scene *s = (scene *)std::calloc(1, sizeof *s);
    size_t nv = L.world.size() / 3;
    if (!s) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return nullptr;
    }
    for (int r = 0; r < 3; r++) {
        s->bounds_min[r] = HUGE_VAL;
        s->bounds_max[r] = -HUGE_VAL;
    }
    for (size_t i = 0; i < nv; i++)
        for (int r = 0; r < 3; r++) {
            s->bounds_min[r] = std::fmin(s->bounds_min[r], L.world[i * 3 + r]);
            s->bounds_max[r] = std::fmax(s->bounds_max[r], L.world[i * 3 + r]);
        }
    for (int r = 0; r < 3; r++)
        s->origin[r] = 0.5 * (s->bounds_min[r] + s->bounds_max[r]);
    // One float of padding: Embree reads vertex buffers with 16-byte loads.
    s->positions = (float *)std::malloc((nv * 3 + 1) * sizeof(float));
    s->indices = (uint32_t *)std::malloc(L.indices.size() * sizeof(uint32_t));
    s->entities = (scene_entity *)std::calloc(L.entities.size() + 1, sizeof(scene_entity));
    s->cameras = (scene_camera *)std::calloc(L.cameras.size() + 1, sizeof(scene_camera));
    if (desc.normals)
        s->normals = (float *)std::malloc((nv * 3 + 1) * sizeof(float));
    if (!s->positions || !s->indices || !s->entities || !s->cameras ||
        (desc.normals && !s->normals)) {
        scene_destroy(s);
        ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
        return nullptr;
    }
    for (size_t i = 0; i < nv * 3; i++)
        s->positions[i] = (float)(L.world[i] - s->origin[i % 3]);
    s->positions[nv * 3] = 0.0f;
    if (desc.normals) {
        std::memcpy(s->normals, L.normals.data(), nv * 3 * sizeof(float));
        s->normals[nv * 3] = 0.0f;
    }
    std::memcpy(s->indices, L.indices.data(), L.indices.size() * sizeof(uint32_t));
    std::memcpy(s->entities, L.entities.data(), L.entities.size() * sizeof(scene_entity));
    if (!L.camera_poses.empty()) {
        if (!(s->camera_poses = (double *)std::malloc(L.camera_poses.size() * sizeof(double)))) {
            scene_destroy(s);
            ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
            return nullptr;
        }
        std::memcpy(s->camera_poses, L.camera_poses.data(), L.camera_poses.size() * sizeof(double));
        s->camera_pose_count = desc.anim_count;
        s->camera_pose_index = L.pose_camera;
    }
    for (size_t i = 0; i < L.cameras.size(); i++) {
        s->cameras[i] = L.cameras[i];
        for (int r = 0; r < 3; r++)
            s->cameras[i].eye[r] -= s->origin[r];
    }
    s->vertex_count = (uint32_t)nv;
    s->triangle_count = (uint32_t)(L.indices.size() / 3);
    s->entity_count = (uint32_t)L.entities.size();
    s->camera_count = (uint32_t)L.cameras.size();
    s->degenerate_count = L.degenerate;
    s->skipped_primitives = L.skipped;
    s->skipped_cameras = L.skipped_cameras;
    s->defaults = defaults;
    s->content_hash = content;
    s->draco_position_step = L.draco_step;
    if (!L.masks.empty()) {
        L.uvs.resize(nv * 2, 0.0f);
        s->uvs = (float *)std::malloc(nv * 2 * sizeof(float));
        s->triangle_mask = (int32_t *)std::malloc(L.tri_mask.size() * sizeof(int32_t));
        s->masks = (scene_mask *)std::calloc(L.masks.size(), sizeof(scene_mask));
        if (!s->uvs || !s->triangle_mask || !s->masks) {
            scene_destroy(s);
            ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
            return nullptr;
        }
        std::memcpy(s->uvs, L.uvs.data(), nv * 2 * sizeof(float));
        std::memcpy(s->triangle_mask, L.tri_mask.data(), L.tri_mask.size() * sizeof(int32_t));
        for (size_t i = 0; i < L.masks.size(); i++) {
            s->masks[i] = L.masks[i];
            L.masks[i].alpha = nullptr; // the scene owns it now
        }
        s->mask_count = (uint32_t)L.masks.size();
        for (int32_t m : L.tri_mask)
            s->masked_triangles += m >= 0;
    }
    return s;
}

scene *load(const char *path, const scene_load_desc &desc, ao_error *err)
{
    ao_error oe = {};
    int fd = fs_open_regular(path, FS_MAX_SCENE_FILE, nullptr, &oe);
    if (fd < 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s", oe.msg);
        return nullptr;
    }
    char magic[4] = {0, 0, 0, 0};
    ssize_t got = read(fd, magic, 4);
    close(fd);

    if (scene_check_schema(path, err) != 0)
        return nullptr;
    tinygltf::Model model;
    tinygltf::TinyGLTF gltf;
    FileGuard guard;
    guard.main = path;
    const char *env = std::getenv("SSAOVAL_ALLOW_OUTSIDE_FILES");
    guard.allow_outside = desc.allow_outside != 0 || (env && std::strcmp(env, "1") == 0);
    tinygltf::FsCallbacks fs = {guarded_exists, guarded_expand, guarded_read, refuse_write,
                                &guard};
    gltf.SetFsCallbacks(fs);
    ImageKeeper images;
    images.model = &model;
    gltf.SetImageLoader(keep_image_bytes, &images);
    std::string e, w;
    bool glb = got == 4 && std::memcmp(magic, "glTF", 4) == 0;
    // The folder external files are named relative to.
    std::string dir = path;
    size_t slash = dir.find_last_of('/');
    dir = slash == std::string::npos ? std::string(".") : dir.substr(0, slash);
    if (dir.empty())
        dir = "/";
    {
        char *real = realpath(dir.c_str(), nullptr);
        guard.folder = real ? real : dir;
        std::free(real);
        if (guard.folder == "/")
            guard.folder.clear(); // every path is under "/": the prefix is "/"
    }
    std::string patched;
    bool ok;
    if (without_draco_indices(path, glb, patched)) {
        ok = glb ? gltf.LoadBinaryFromMemory(&model, &e, &w,
                                             reinterpret_cast<const unsigned char *>(patched.data()),
                                             (unsigned)patched.size(), dir)
                 : gltf.LoadASCIIFromString(&model, &e, &w, patched.data(),
                                            (unsigned)patched.size(), dir);
        std::string().swap(patched);
    } else {
        ok = glb ? gltf.LoadBinaryFromFile(&model, &e, &w, path)
                 : gltf.LoadASCIIFromFile(&model, &e, &w, path);
    }
    if (!ok) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %s", path,
                     guard.refused.empty() ? first_line(e).c_str() : guard.refused.c_str());
        return nullptr;
    }

    // The scene's content hash: the file and every external file it names.
    uint64_t content = scene_hash_file(SCENE_HASH_SEED, path);
    for (const auto &b : model.buffers)
        if (!b.uri.empty() && b.uri.compare(0, 5, "data:") != 0)
            content = scene_hash_file(content, (dir + "/" + b.uri).c_str());
    for (const auto &im : model.images)
        if (!im.uri.empty() && im.uri.compare(0, 5, "data:") != 0)
            content = scene_hash_file(content, (dir + "/" + im.uri).c_str());

    Loader L(model, path, desc, err);
    L.on_stack.assign(model.nodes.size(), 0);
    L.material_mask.assign(model.materials.size(), -2);
    L.material_texcoord.assign(model.materials.size(), -1);
    L.image_bytes = &images.bytes;
    double identity[16];
    mat_identity(identity);
    std::vector<int> roots;
    int si = model.defaultScene >= 0 ? model.defaultScene : (model.scenes.empty() ? -1 : 0);
    if (si >= (int)model.scenes.size()) {
        ao_error_set(err, AO_ERR_INPUT, "%s: scene: scene %d does not exist", path, si);
        return nullptr;
    }
    scene_defaults defaults;
    std::memset(&defaults, 0, sizeof defaults);
    if (si >= 0) {
        roots = model.scenes[si].nodes;
        ao_error xe = {};
        read_defaults(model.scenes[si].extras, path, si, defaults, &xe);
        if (xe.code) {
            ao_error_set(err, xe.code, "%s", xe.msg);
            return nullptr;
        }
    } else {
        // No scene: every node that is nobody's child is a root.
        std::vector<char> child(model.nodes.size(), 0);
        for (const auto &n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && (size_t)c < child.size())
                    child[c] = 1;
        for (size_t i = 0; i < model.nodes.size(); i++)
            if (!child[i])
                roots.push_back((int)i);
    }
    // Every buffer view must lie inside its buffer, read or not: a file
    // that says otherwise is broken, whichever attributes a command asks for.
    for (size_t i = 0; i < model.bufferViews.size() && !L.failed; i++) {
        const unsigned char *bytes;
        size_t size;
        buffer_view_bytes(L, (int)i, "bufferViews[" + std::to_string(i) + "]", &bytes, &size);
    }
    if (desc.anim_count > SCENE_MAX_ANIM_TIMES) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %d animation times asked, at most %d", path, desc.anim_count,
                     SCENE_MAX_ANIM_TIMES);
        return nullptr;
    }
    if (desc.anim_count > 0)
        read_animation(L);
    for (size_t r = 0; r < roots.size() && !L.failed; r++)
        visit_node(L, roots[r], identity, 1, 0);
    if (L.failed)
        return nullptr;
    // Everything is copied out of the file's buffers: free them before the
    // scene's own arrays are made, which lowers the peak for large files.
    std::vector<tinygltf::Buffer>().swap(model.buffers);
    std::vector<std::vector<unsigned char>>().swap(images.bytes);
    if (L.indices.empty()) {
        ao_error_set(err, AO_ERR_INPUT,
                     "%s: the scene has no triangles (%u point or line primitives skipped)", path,
                     L.skipped);
        return nullptr;
    }

    return make_scene(L, desc, path, defaults, content, err);
}

} // namespace
