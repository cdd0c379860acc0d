// glTF 2.0 binaries (§4.4 GLB) through tinygltf's writer: one buffer, a view per attribute.
#include "sweepskin/gltf/save.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include <tiny_gltf.h>

#include <glm/geometric.hpp>

namespace sweepskin::gltf {
namespace {

// The contract of MeshView, checked so that no file the validator rejects is written.
std::string mesh_problem(const MeshView& m) {
    if (m.positions.empty()) return "has no vertices";
    if (m.normals.size != m.positions.size) return "has not one normal per vertex";
    if (!m.uvs.empty() && m.uvs.size != m.positions.size) return "has not one UV per vertex";
    if (m.indices.size % 3) return "has no whole triangles";
    for (const glm::vec3& p : m.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return "has a position that is not finite";
    for (const glm::vec3& n : m.normals)
        if (!(std::abs(glm::length(n) - 1.0f) < 1e-3f)) return "has a normal that is not unit";
    for (const glm::vec2& uv : m.uvs)
        if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return "has a UV that is not finite";
    for (uint32_t i : m.indices)
        if (i >= m.positions.size) return "has an index past its vertices";
    return "";
}

}  // namespace

bool save_glb(const std::vector<MeshView>& meshes, const std::string& generator,
              std::vector<uint8_t>* bytes, std::string* error) {
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = generator;
    tinygltf::Material material;
    material.name = "default";
    material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.8, 0.8, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.7;
    material.doubleSided = true;  // limb surfaces are open tubes: their inside shows at the ends
    model.materials.push_back(material);
    model.scenes.emplace_back();
    model.defaultScene = 0;

    model.buffers.emplace_back();
    // An accessor over a new buffer view of `values` (tinygltf's TINYGLTF_TYPE_* and _TARGET_*).
    auto add = [&model](auto values, int component_type, int type, int target) {
        std::vector<unsigned char>& data = model.buffers[0].data;
        data.resize((data.size() + 3) / 4 * 4, 0);  // every component here is 4 bytes wide
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = data.size();
        view.byteLength = values.size * sizeof(values[0]);
        view.target = target;
        data.resize(data.size() + view.byteLength);
        std::memcpy(data.data() + view.byteOffset, values.data, view.byteLength);
        model.bufferViews.push_back(view);
        tinygltf::Accessor accessor;
        accessor.bufferView = int(model.bufferViews.size() - 1);
        accessor.componentType = component_type;
        accessor.type = type;
        accessor.count = values.size;
        model.accessors.push_back(accessor);
        return int(model.accessors.size() - 1);
    };

    if (meshes.empty()) {
        *error = "there are no meshes to write.";
        return false;
    }
    for (const MeshView& m : meshes) {
        const std::string problem = mesh_problem(m);
        if (!problem.empty()) {
            *error = "mesh '" + m.name + "' " + problem + ".";
            return false;
        }
        tinygltf::Primitive primitive;
        primitive.mode = m.indices.empty() ? TINYGLTF_MODE_POINTS : TINYGLTF_MODE_TRIANGLES;
        primitive.material = 0;
        const int position = add(m.positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                 TINYGLTF_TARGET_ARRAY_BUFFER);
        glm::vec3 lo = m.positions[0], hi = m.positions[0];
        for (const glm::vec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
        model.accessors[position].minValues = {lo.x, lo.y, lo.z};
        model.accessors[position].maxValues = {hi.x, hi.y, hi.z};
        primitive.attributes["POSITION"] = position;
        primitive.attributes["NORMAL"] = add(m.normals, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                             TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
        if (!m.uvs.empty())
            primitive.attributes["TEXCOORD_0"] =
                add(m.uvs, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2,
                    TINYGLTF_TARGET_ARRAY_BUFFER);
        if (!m.indices.empty())
            primitive.indices = add(m.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                    TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

        tinygltf::Mesh mesh;
        mesh.name = m.name;
        mesh.primitives.push_back(primitive);
        model.meshes.push_back(mesh);
        tinygltf::Node node;
        node.name = m.name;
        node.mesh = int(model.meshes.size() - 1);
        model.nodes.push_back(node);
        model.scenes[0].nodes.push_back(int(model.nodes.size() - 1));
    }

    std::ostringstream out;
    if (!tinygltf::TinyGLTF().WriteGltfSceneToStream(&model, out, false, true)) {
        *error = "tinygltf could not serialize the scene.";
        return false;
    }
    const std::string s = out.str();
    bytes->assign(s.begin(), s.end());
    return true;
}

}  // namespace sweepskin::gltf
