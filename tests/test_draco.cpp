// The loader's Draco decoding against a mesh encoded here with libdraco's
// encoder: sequential encoding keeps the order of faces and points, so each
// decoded triangle is compared with its original, vertex for vertex. With
// b bits of quantisation over a range r (the largest extent of an axis),
// Draco's step is r / (2^b - 1) and each coordinate must lie within half a
// step of the original, plus the rounding of float arithmetic.
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

extern "C" {
#include "check.h"
#include "fsutil.h"
#include "scene.h"
#include "scene_writer.h"
}

static std::string number_list(const float *v)
{
    char buf[128];
    std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v[0], v[1], v[2]);
    return buf;
}

// Writes DIR/NAME.gltf with one Draco primitive (positions quantised to
// `bits`), placed by a node translated by t; returns the path.
static std::string write_draco(const char *name, const scene_mesh &m, int bits, const double t[3])
{
    draco::Mesh mesh;
    mesh.set_num_points(m.vertex_count);
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
            sizeof(float) * 3, 0);
    int att = mesh.AddAttribute(ga, true, m.vertex_count);
    for (uint32_t i = 0; i < m.vertex_count; i++)
        mesh.attribute(att)->SetAttributeValue(draco::AttributeValueIndex(i), &m.positions[i * 3]);
    for (uint32_t f = 0; f < m.index_count / 3; f++)
        mesh.AddFace({draco::PointIndex(m.indices[f * 3]), draco::PointIndex(m.indices[f * 3 + 1]),
                      draco::PointIndex(m.indices[f * 3 + 2])});
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
    enc.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
    draco::EncoderBuffer buf;
    auto st = enc.EncodeMeshToBuffer(mesh, &buf);
    CHECK(st.ok(), "encode: %s", st.error_msg());

    std::string dir = check_tmpdir(), bin = std::string(name) + ".drc";
    fs_write_atomic((dir + "/" + bin).c_str(), buf.data(), buf.size(), nullptr);
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (uint32_t i = 0; i < m.vertex_count; i++)
        for (int c = 0; c < 3; c++)
            lo[c] = std::fmin(lo[c], m.positions[i * 3 + c]),
            hi[c] = std::fmax(hi[c], m.positions[i * 3 + c]);
    char json[4096];
    std::snprintf(
        json, sizeof json,
        "{\"asset\": {\"version\": \"2.0\"},\n"
        " \"extensionsUsed\": [\"KHR_draco_mesh_compression\"],\n"
        " \"extensionsRequired\": [\"KHR_draco_mesh_compression\"],\n"
        " \"buffers\": [{\"uri\": \"%s\", \"byteLength\": %zu}],\n"
        " \"bufferViews\": [{\"buffer\": 0, \"byteLength\": %zu}],\n"
        " \"accessors\": [\n"
        "  {\"componentType\": 5126, \"count\": %u, \"type\": \"VEC3\", \"min\": %s, \"max\": %s},\n"
        "  {\"componentType\": 5125, \"count\": %u, \"type\": \"SCALAR\"}],\n"
        " \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 1,\n"
        "   \"extensions\": {\"KHR_draco_mesh_compression\": {\"bufferView\": 0,\n"
        "     \"attributes\": {\"POSITION\": %d}}}}]}],\n"
        " \"nodes\": [{\"mesh\": 0, \"translation\": [%.17g, %.17g, %.17g]}],\n"
        " \"scenes\": [{\"nodes\": [0]}], \"scene\": 0}\n",
        bin.c_str(), buf.size(), buf.size(), m.vertex_count, number_list(lo).c_str(),
        number_list(hi).c_str(), m.index_count, mesh.attribute(att)->unique_id(), t[0], t[1],
        t[2]);
    std::string path = dir + "/" + name + ".gltf";
    fs_write_atomic(path.c_str(), json, std::strlen(json), nullptr);
    return path;
}

static void test_sequential(int bits)
{
    scene_mesh m = {};
    // A sphere far from the origin, so that float rounding is not nothing.
    const double centre[3] = {1000, -20, 300};
    scene_mesh_sphere(&m, centre, 7.5, 48, 24);
    const double t[3] = {0.5, 5, -2};
    char name[64];
    std::snprintf(name, sizeof name, "draco_seq_%d", bits);
    std::string path = write_draco(name, m, bits, t);
    ao_error err = {};
    scene *s = scene_load(path.c_str(), nullptr, &err);
    CHECK(s != nullptr, "%s: %s", path.c_str(), err.msg);
    if (s) {
        double range = 0, mag = 0;
        float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
        for (uint32_t i = 0; i < m.vertex_count; i++)
            for (int c = 0; c < 3; c++) {
                lo[c] = std::fmin(lo[c], m.positions[i * 3 + c]);
                hi[c] = std::fmax(hi[c], m.positions[i * 3 + c]);
                mag = std::fmax(mag, std::fabs(m.positions[i * 3 + c]));
            }
        for (int c = 0; c < 3; c++)
            range = std::fmax(range, (double)hi[c] - lo[c]);
        double step = range / ((1 << bits) - 1);
        CHECK(std::fabs(s->draco_position_step - step) <= 1e-6 * step,
              "%d bits: step %.9g, expected %.9g", bits, s->draco_position_step, step);
        CHECK(s->triangle_count == m.index_count / 3, "%d bits: %u triangles of %u", bits,
              s->triangle_count, m.index_count / 3);
        // Half a step, and float rounding of the dequantisation (a few
        // ULPs of the magnitude) and of the world transform.
        double tol = step / 2 + 8 * FLT_EPSILON * (mag + 5);
        double worst = 0;
        int bad = 0;
        for (uint32_t i = 0; i < m.index_count && i / 3 < s->triangle_count; i++) {
            const float *o = &m.positions[(size_t)m.indices[i] * 3];
            const float *p = &s->positions[(size_t)s->indices[i] * 3];
            for (int c = 0; c < 3; c++) {
                double e = std::fabs(p[c] + s->origin[c] - (o[c] + t[c]));
                worst = std::fmax(worst, e);
                bad += e > tol;
            }
        }
        std::printf("  Draco %2d bits: step %.4g, worst coordinate error %.3f steps\n", bits, step,
                    worst / step);
        CHECK(bad == 0, "%d bits: %d coordinates beyond half a step (worst %.3g, allowed %.3g)",
              bits, bad, worst, tol);
        // Quantisation is really there: some coordinate is off by more
        // than a tenth of a step (else the test would not test it).
        CHECK(worst > 0.1 * step, "%d bits: worst error %.3g is no quantisation", bits, worst);
    }
    scene_destroy(s);
    scene_mesh_free(&m);
}

int main()
{
    setvbuf(stdout, nullptr, _IOLBF, 0);
    test_sequential(8);
    test_sequential(11);
    test_sequential(16);
    return check_finish();
}
