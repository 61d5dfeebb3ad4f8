// KHR_draco_mesh_compression through Debian's libdraco: a mesh buffer view
// decoded into point-indexed faces and float attributes.
#include "scene_draco.h"

#include <algorithm>

#include <draco/attributes/attribute_quantization_transform.h>
#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>

bool draco_decode(const unsigned char *data, size_t size, DracoMesh &out, std::string *why)
{
    draco::DecoderBuffer buf;
    buf.Init(reinterpret_cast<const char *>(data), size);
    draco::Decoder decoder;
    // Positions stay quantised so that the step is known (scene.h's
    // draco_position_step); they are dequantised below exactly as Draco's
    // own transform does: q * (range / (2^bits - 1)) + min, in float.
    decoder.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);
    auto status = decoder.DecodeMeshFromBuffer(&buf);
    if (!status.ok()) {
        *why = "Draco: " + status.status().error_msg_string();
        return false;
    }
    std::unique_ptr<draco::Mesh> mesh = std::move(status).value();
    out.points = mesh->num_points();
    out.indices.resize((size_t)mesh->num_faces() * 3);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
        const draco::Mesh::Face &face = mesh->face(f);
        for (int k = 0; k < 3; k++) {
            uint32_t v = face[k].value();
            if (v >= out.points) {
                *why = "Draco: a face names point " + std::to_string(v) + " of " +
                       std::to_string(out.points);
                return false;
            }
            out.indices[(size_t)f.value() * 3 + k] = v;
        }
    }
    for (int a = 0; a < mesh->num_attributes(); a++) {
        const draco::PointAttribute *att = mesh->attribute(a);
        int comps = att->num_components();
        if (comps < 1 || comps > 4)
            continue;
        std::vector<float> &vals = out.values[(int)att->unique_id()];
        out.components[(int)att->unique_id()] = comps;
        vals.resize(out.points * comps);
        draco::AttributeQuantizationTransform q;
        if (att->attribute_type() == draco::GeometryAttribute::POSITION &&
            q.InitFromAttribute(*att)) {
            if (q.quantization_bits() < 1 || q.quantization_bits() > 30) {
                *why = "Draco: position quantisation of " + std::to_string(q.quantization_bits()) +
                       " bits";
                return false;
            }
            const float delta = q.range() / static_cast<float>((1 << q.quantization_bits()) - 1);
            out.position_step = std::max(out.position_step, (double)delta);
            for (draco::PointIndex i(0); i < (uint32_t)out.points; ++i) {
                int32_t v[4] = {0, 0, 0, 0};
                if (!att->ConvertValue<int32_t>(att->mapped_index(i), (int8_t)comps, v)) {
                    *why = "Draco: quantised positions cannot be read";
                    return false;
                }
                for (int k = 0; k < comps; k++)
                    vals[(size_t)i.value() * comps + k] =
                        static_cast<float>(v[k]) * delta + q.min_value(k);
            }
            continue;
        }
        for (draco::PointIndex i(0); i < (uint32_t)out.points; ++i) {
            float v[4] = {0, 0, 0, 0};
            if (!att->ConvertValue<float>(att->mapped_index(i), (int8_t)comps, v)) {
                *why = "Draco: attribute " + std::to_string(att->unique_id()) +
                       " cannot be read as float";
                return false;
            }
            for (int k = 0; k < comps; k++)
                vals[(size_t)i.value() * comps + k] = v[k];
        }
    }
    return true;
}
