#include "scan_samples.h"

#include <string>

#include <fstream>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "sweepskin/character.h"

namespace sweepskin::testing {

baker::ScanGeometry point_cloud(const baker::ScanGeometry& mesh, size_t count) {
    baker::ScanGeometry cloud;
    cloud.source = mesh.source + " (point cloud)";
    double area = 0;
    std::vector<double> areas;
    for (const auto& f : mesh.faces) {
        const glm::vec3 &a = mesh.positions[f[0]], &b = mesh.positions[f[1]],
                        &c = mesh.positions[f[2]];
        areas.push_back(0.5 * glm::length(glm::cross(b - a, c - a)));
        area += areas.back();
    }
    uint32_t seed = 12345;
    auto random = [&] {
        seed = seed * 1664525u + 1013904223u;
        return float(seed >> 8) / 16777216.0f;
    };
    double carry = 0;
    for (size_t i = 0; i < mesh.faces.size(); ++i) {
        carry += areas[i] / area * double(count);
        for (; carry >= 1; carry -= 1) {
            float u = random(), v = random();
            if (u + v > 1) u = 1 - u, v = 1 - v;
            const auto& f = mesh.faces[i];
            const glm::vec3 a = mesh.positions[f[0]];
            cloud.positions.push_back(a + u * (mesh.positions[f[1]] - a) +
                                      v * (mesh.positions[f[2]] - a));
        }
    }
    return cloud;
}

baker::ScanGeometry posed_scan(const Scene& scene, const ScenePose& pose) {
    baker::ScanGeometry scan;
    scan.source = scene.source + " (posed)";
    SweepAsset skinned;
    skinned.scene = scene;
    Character character;
    std::string error;
    make_character(skinned, nullptr, Deformer::lbs, &character, &error);
    character.pose = pose;
    const size_t n = vertex_count(scene);
    std::vector<glm::vec3> both(2 * n);
    deform_character(character, nullptr, planar_layout(scene), both.data(),
                     both.size() * sizeof(glm::vec3));
    scan.positions.assign(both.begin(), both.begin() + ptrdiff_t(n));
    scan.normals.assign(both.begin() + ptrdiff_t(n), both.end());
    uint32_t first = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives) {
            for (size_t t = 0; t + 2 < prim.indices.size(); t += 3)
                scan.faces.push_back({first + prim.indices[t], first + prim.indices[t + 1],
                                      first + prim.indices[t + 2]});
            first += uint32_t(prim.positions.size());
        }
    return scan;
}

baker::ScanGeometry quaternius_with_legs_together(const Scene& quaternius, float hip_degrees,
                                                  ScenePose* pose) {
    *pose = make_pose(quaternius);
    set_bind_pose_per_skin(quaternius, *pose);
    update_matrices(quaternius, *pose);
    // A turn about the model's axis (quaternius faces -Y, its left is +X, so +Y turns the left leg
    // inwards) put into the joint's local frame.
    auto turn = [&](const std::string& joint, float sign, float degrees) {
        const int32_t j = quaternius.skeleton.find(joint);
        const glm::quat model = glm::normalize(glm::quat_cast(glm::mat3(pose->models[j])));
        const glm::quat about = glm::angleAxis(glm::radians(degrees), glm::vec3(0, sign, 0));
        Transform& local = pose->locals[j];
        local.rotation = glm::normalize(local.rotation * glm::inverse(model) * about * model);
        update_matrices(quaternius, *pose);
    };
    for (const auto& [side, sign] : {std::pair{".L", 1.0f}, std::pair{".R", -1.0f}}) {
        turn(std::string("UpperLeg") + side, sign, hip_degrees);
        turn(std::string("LowerLeg") + side, sign, -2.0f * hip_degrees);
    }
    return posed_scan(quaternius, *pose);
}

bool write_ply(const std::string& path, const baker::ScanGeometry& scan) {
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex " << scan.positions.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (!scan.faces.empty())
        out << "element face " << scan.faces.size()
            << "\nproperty list uchar uint vertex_indices\n";
    out << "end_header\n";
    out.write(reinterpret_cast<const char*>(scan.positions.data()),
              std::streamsize(scan.positions.size() * sizeof(glm::vec3)));
    for (const auto& f : scan.faces) {
        out.put(char(3));
        out.write(reinterpret_cast<const char*>(f.data()), std::streamsize(sizeof(f)));
    }
    return bool(out);
}

}  // namespace sweepskin::testing
