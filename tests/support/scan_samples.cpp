#include "scan_samples.h"

#include <fstream>
#include <vector>

#include <glm/geometric.hpp>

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

bool write_ply(const std::string& path, const baker::ScanGeometry& cloud) {
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex " << cloud.positions.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    out.write(reinterpret_cast<const char*>(cloud.positions.data()),
              std::streamsize(cloud.positions.size() * sizeof(glm::vec3)));
    return bool(out);
}

}  // namespace sweepskin::testing
