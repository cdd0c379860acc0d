#include "reconstruction.h"

#include <algorithm>

#include "sweepskin/tessellate.h"

namespace sweepskin::baker {

void add_reconstruction(SweepAsset& asset, uint32_t rows, uint32_t columns) {
    Scene& scene = asset.scene;
    if (scene.instances.size() != 1 || scene.instances[0].skin < 0 || rows == 0 || columns < 3)
        return;
    const MeshInstance& inst = scene.instances[0];
    Mesh& mesh = scene.meshes[inst.mesh];
    uint32_t first = 0;  // the new primitive's first vertex in the asset's order
    for (const Primitive& p : mesh.primitives) first += uint32_t(p.positions.size());
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    const Skin& skin = scene.skins[inst.skin];
    auto skin_slot = [&](int32_t node) {
        return uint16_t(std::find(skin.joints.begin(), skin.joints.end(), node) -
                        skin.joints.begin());
    };
    Primitive surface;
    surface.influences = 4;
    TriangleMesh grid;
    for (Limb& limb : asset.limbs) {
        glm::mat4 bind[3];
        for (int i = 0; i < 3; ++i) bind[i] = pose.models[limb.joints[i]];
        const LimbPose rest = pose_limb(limb, bind, bind);
        for (uint32_t l = 0; l < limb.layers.size(); ++l) {
            const DisplacementLayer& layer = limb.layers[l];
            if (layer.instance != 0 || !mesh.primitives[layer.primitive].indices.empty()) continue;
            grid.clear();
            tessellate_surface(limb, rest, &layer, rows, columns, grid);
            const uint32_t base = uint32_t(surface.positions.size());
            const float blend = 0.1f * (limb.rest_length[0] + limb.rest_length[1]);
            for (size_t i = 0; i < grid.positions.size(); ++i) {
                const float u = grid.uvs[i].x, v = grid.uvs[i].y, s = layer.s_of(v);
                limb.vertices.push_back({first + base + uint32_t(i), l, s, v, u, 0.0f});
                const float lower =
                    std::clamp((s - limb.rest_length[0]) / blend + 0.5f, 0.0f, 1.0f);
                surface.joints.insert(surface.joints.end(),
                                      {skin_slot(limb.joints[0]), skin_slot(limb.joints[1]), 0, 0});
                surface.weights.insert(surface.weights.end(), {1.0f - lower, lower, 0.0f, 0.0f});
            }
            surface.positions.insert(surface.positions.end(), grid.positions.begin(),
                                     grid.positions.end());
            surface.normals.insert(surface.normals.end(), grid.normals.begin(), grid.normals.end());
            surface.uvs.insert(surface.uvs.end(), grid.uvs.begin(), grid.uvs.end());
            for (uint32_t index : grid.indices) surface.indices.push_back(base + index);
        }
    }
    if (!surface.positions.empty()) mesh.primitives.push_back(std::move(surface));
}

}  // namespace sweepskin::baker
