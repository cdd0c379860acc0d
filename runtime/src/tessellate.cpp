#include "sweepskin/tessellate.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include <glm/geometric.hpp>

namespace sweepskin {
namespace {

constexpr float kPi = 3.14159265358979f;

uint32_t vertex_base(const TriangleMesh& out) {
    return uint32_t(out.positions.size());
}

// Two triangles per cell of a (rows + 1) x (columns + 1) vertex grid, row-major from `first`.
// With `poles` the first and last vertex rows each collapse to a point, so their cells keep only
// the triangle that is not degenerate.
void append_grid_indices(uint32_t first, uint32_t rows, uint32_t columns, bool poles,
                         TriangleMesh& out) {
    const uint32_t stride = columns + 1;
    for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t c = 0; c < columns; ++c) {
            const uint32_t a = first + r * stride + c, b = a + 1, d = a + stride, e = d + 1;
            if (!poles || r != 0) out.indices.insert(out.indices.end(), {a, b, e});
            if (!poles || r != rows - 1) out.indices.insert(out.indices.end(), {a, e, d});
        }
}

glm::vec3 unit_or(const glm::vec3& v, const glm::vec3& fallback) {
    const float len = glm::length(v);
    return len > 0.0f && std::isfinite(len) ? v / len : fallback;
}

}  // namespace

void tessellate_surface(const Limb& limb, const LimbPose& pose, const DisplacementLayer* layer,
                        uint32_t rows, uint32_t columns, TriangleMesh& out) {
    const uint32_t first = vertex_base(out), stride = columns + 1;
    // Evenly spaced in v, a layer's rows follow its lattice rows, which are denser where the
    // source vertices are.
    auto row_s = [&](uint32_t r) {
        const float v = float(r) / float(rows);
        return layer ? layer->s_of(v) : limb.s_begin + v * (limb.s_end - limb.s_begin);
    };
    for (uint32_t r = 0; r <= rows; ++r) {
        const float v = float(r) / float(rows), s = row_s(r);
        const SectionFrame frame = section_at(limb, pose, s);
        for (uint32_t c = 0; c < columns; ++c) {
            const float u = float(c) / float(columns);
            const float d = layer ? evaluate(layer->lattice, u, v) : 0.0f;
            out.positions.push_back(sweep_point(limb, frame, s, u, d));
            out.uvs.emplace_back(u, v);
        }
        out.positions.push_back(out.positions[first + r * stride]);
        out.uvs.emplace_back(1.0f, v);
    }
    const glm::vec3* p = out.positions.data() + first;
    for (uint32_t r = 0; r <= rows; ++r) {
        const uint32_t below = r > 0 ? r - 1 : r, above = std::min(r + 1, rows);
        bool have_frame = false;
        SectionFrame frame;
        for (uint32_t c = 0; c < columns; ++c) {
            const glm::vec3 du =
                p[r * stride + c + 1] - p[r * stride + (c + columns - 1) % columns];
            const glm::vec3 dv = p[above * stride + c] - p[below * stride + c];
            glm::vec3 n = glm::cross(du, dv);
            // Where the grid pinches (a collapsed ellipse) the ray direction is the best guess.
            if (!(glm::length(n) > 0.0f)) {
                if (!have_frame) frame = section_at(limb, pose, row_s(r)), have_frame = true;
                const float phi = 2.0f * kPi * float(c) / float(columns);
                n = std::cos(phi) * frame.x + std::sin(phi) * frame.y;
            }
            out.normals.push_back(glm::normalize(n));
        }
        out.normals.push_back(out.normals[first + r * stride]);
    }
    append_grid_indices(first, rows, columns, false, out);
}

void tessellate_ellipsoid(const Limb& limb, const LimbPose& pose, const KeyEllipsoid& key,
                          uint32_t rows, uint32_t columns, TriangleMesh& out) {
    const uint32_t first = vertex_base(out);
    const SectionFrame f = section_at(limb, pose, key.s);
    const glm::vec3 center = f.origin + key.center_x * f.x + key.center_y * f.y;
    const float a = key.semi_x, b = key.semi_y, c = key.half_length;
    for (uint32_t r = 0; r <= rows; ++r) {
        // From the pole behind the plane (v = 0) to the one ahead, so v runs along the limb.
        const float v = float(r) / float(rows), psi = kPi * (1.0f - v);
        const float sin_psi = r == 0 || r == rows ? 0.0f : std::sin(psi), cos_psi = std::cos(psi);
        for (uint32_t k = 0; k <= columns; ++k) {
            const float u = float(k % columns) / float(columns), theta = 2.0f * kPi * u;
            const float x = std::cos(theta) * sin_psi, y = std::sin(theta) * sin_psi;
            out.positions.push_back(center + a * x * f.x + b * y * f.y + c * cos_psi * f.normal);
            // The gradient of the implicit ellipsoid, scaled by abc to stay finite on flat ones.
            const glm::vec3 sphere = x * f.x + y * f.y + cos_psi * f.normal;
            out.normals.push_back(
                unit_or(b * c * x * f.x + a * c * y * f.y + a * b * cos_psi * f.normal, sphere));
            out.uvs.emplace_back(k == columns ? 1.0f : u, v);
        }
    }
    append_grid_indices(first, rows, columns, true, out);
}

void tessellate_bone(const glm::vec3& head, const glm::vec3& tail, TriangleMesh& out) {
    const glm::vec3 axis = tail - head;
    const float length = glm::length(axis);
    if (!(length > 0.0f)) return;
    const glm::vec3 dir = axis / length;
    const glm::vec3 e1 = glm::normalize(
        glm::cross(dir, std::abs(dir.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
    const glm::vec3 e2 = glm::cross(dir, e1);
    const glm::vec3 waist = head + 0.1f * axis;
    glm::vec3 corner[4];
    for (int k = 0; k < 4; ++k)
        corner[k] = waist + 0.05f * length * (k == 0 ? e1 : k == 1 ? e2 : k == 2 ? -e1 : -e2);
    // Flat shading: three vertices of their own per face.
    for (int k = 0; k < 4; ++k)
        for (const glm::vec3& tip : {head, tail}) {
            glm::vec3 face[3] = {tip, corner[k], corner[(k + 1) % 4]};
            glm::vec3 n = glm::cross(face[1] - face[0], face[2] - face[0]);
            if (glm::dot(n, face[0] + face[1] + face[2] - 3.0f * waist) < 0.0f)
                std::swap(face[1], face[2]), n = -n;
            const uint32_t base = vertex_base(out);
            for (const glm::vec3& q : face) {
                out.positions.push_back(q);
                out.normals.push_back(glm::normalize(n));
                out.uvs.emplace_back(0.25f * float(k), glm::dot(q - head, dir) / length);
            }
            out.indices.insert(out.indices.end(), {base, base + 1, base + 2});
        }
}

void tessellate_skeleton(const Scene& scene, Span<const glm::mat4> models,
                         Span<const Limb> skipped_limbs, TriangleMesh& out) {
    std::set<int32_t> joints;
    for (const Skin& skin : scene.skins) joints.insert(skin.joints.begin(), skin.joints.end());
    std::set<std::pair<int32_t, int32_t>> skipped;
    for (const Limb& limb : skipped_limbs)
        skipped.insert({{limb.joints[0], limb.joints[1]}, {limb.joints[1], limb.joints[2]}});
    for (int32_t child : joints) {
        const int32_t parent = scene.skeleton.parents[child];
        if (parent < 0 || !joints.count(parent) || skipped.count({parent, child})) continue;
        tessellate_bone(glm::vec3(models[size_t(parent)][3]), glm::vec3(models[size_t(child)][3]),
                        out);
    }
}

}  // namespace sweepskin
