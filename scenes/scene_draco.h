// scene_draco: KHR_draco_mesh_compression, decoded for the loader
// (scene_gltf.cpp). The only file that includes Draco is scene_draco.cpp.
#ifndef SCENE_DRACO_H
#define SCENE_DRACO_H

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

struct DracoMesh {
    std::vector<uint32_t> indices; // 3 per face, indices of points
    size_t points = 0;
    // Per attribute unique id (the extension's "attributes" values): its
    // components per point and the values, dequantised to float.
    std::map<int, int> components;
    std::map<int, std::vector<float>> values;
    double position_step = 0; // Draco's quantisation step of positions; 0 = not quantised
};

// Decodes a Draco mesh; false with a one-line reason in *why.
bool draco_decode(const unsigned char *data, size_t size, DracoMesh &out, std::string *why);

#endif
