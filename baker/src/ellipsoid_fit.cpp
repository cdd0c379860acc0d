#include "ellipsoid_fit.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace sweepskin::baker {
namespace {

// Points a key's cross-section needs: a few rings' worth, or, for the only key of a sparsely meshed
// bone, two rings of a box-section limb.
constexpr size_t kMinPoints = 8, kMinPointsAlone = 4;

float percentile(std::vector<float> values, float q) {
    const size_t k = std::min(values.size() - 1, size_t(q * float(values.size() - 1) + 0.5f));
    std::nth_element(values.begin(), values.begin() + long(k), values.end());
    return values[k];
}

// The axis-aligned ellipse inscribed in a cross-section: centered in the section's robust
// bounding box, with the box's aspect, scaled until all but the closest few points lie outside.
bool fit_ellipse(const std::vector<glm::vec2>& points, size_t min_points, KeyEllipsoid* key) {
    if (points.size() < min_points) return false;
    std::vector<float> xs, ys;
    for (const glm::vec2& p : points) xs.push_back(p.x), ys.push_back(p.y);
    const float x0 = percentile(xs, 0.02f), x1 = percentile(xs, 0.98f);
    const float y0 = percentile(ys, 0.02f), y1 = percentile(ys, 0.98f);
    const float cx = 0.5f * (x0 + x1), cy = 0.5f * (y0 + y1);
    const float a0 = 0.5f * (x1 - x0), b0 = 0.5f * (y1 - y0);
    if (!(a0 > 0.0f) || !(b0 > 0.0f)) return false;
    std::vector<float> rho;
    for (const glm::vec2& p : points) rho.push_back(std::hypot((p.x - cx) / a0, (p.y - cy) / b0));
    const float f = std::max(percentile(rho, 0.05f), 0.1f);
    key->center_x = cx, key->center_y = cy, key->semi_x = f * a0, key->semi_y = f * b0;
    return true;
}

}  // namespace

std::string fit_key_ellipsoids(const BindMesh& mesh, const LimbSegment& segment,
                               uint32_t keys_per_bone, RestSections& rest) {
    Limb& limb = rest.limb;
    const float joint = limb.rest_length[0];
    std::vector<glm::vec2> points;
    // The key at s fitted to the vertices within `half` of it; false if fewer than min_points.
    const auto fit_at = [&](float s, float half, size_t min_points, KeyEllipsoid* key) {
        points.clear();
        for (size_t i = 0; i < segment.vertices.size(); ++i)
            if (std::abs(segment.s[i] - s) <= half)
                points.push_back(
                    plane_coordinates(rest, segment.s[i], mesh.positions[segment.vertices[i]]));
        *key = KeyEllipsoid{s, 0, 0, 0, 0, half};
        return half > 0.0f && fit_ellipse(points, min_points, key);
    };
    // Each bone's keys spread evenly over it: those of keys_per_bone stations that find enough
    // vertices, and where none does, fewer, wider ones (a short or coarsely meshed bone).
    const float bounds[2][2] = {{segment.s_begin, joint}, {joint, segment.s_end}};
    std::vector<KeyEllipsoid> bones[2];
    float steps[2] = {0.0f, 0.0f};
    for (int b = 0; b < 2; ++b) {
        const auto [from, to] = bounds[b];
        for (uint32_t count = std::max(keys_per_bone, 1u); count > 0 && bones[b].empty(); --count) {
            const float step = (to - from) / float(count);
            for (uint32_t i = 0; i < count; ++i) {
                KeyEllipsoid key;
                if (fit_at(from + step * (float(i) + 0.5f), 0.5f * step,
                           count > 1 ? kMinPoints : kMinPointsAlone, &key))
                    bones[b].push_back(key);
            }
            steps[b] = step;
        }
        if (bones[b].empty())
            return std::string("too few vertices along its ") + (b == 0 ? "upper" : "lower") +
                   " bone to fit a key ellipsoid (" + std::to_string(kMinPointsAlone) +
                   " in a cross-section are needed)";
    }
    limb.keys = bones[0];
    KeyEllipsoid at_joint;  // the joint ellipsoid, where the vertices about the joint allow it
    if (fit_at(joint, 0.5f * std::min(steps[0], steps[1]), kMinPoints, &at_joint))
        limb.keys.push_back(at_joint);
    limb.keys.insert(limb.keys.end(), bones[1].begin(), bones[1].end());

    std::vector<float> knots, cx, cy, a, b;
    for (const KeyEllipsoid& k : limb.keys)
        knots.push_back(k.s), cx.push_back(k.center_x), cy.push_back(k.center_y),
            a.push_back(k.semi_x), b.push_back(k.semi_y);
    limb.profile.center_x = make_natural_spline(knots, cx);
    limb.profile.center_y = make_natural_spline(knots, cy);
    limb.profile.semi_x = make_natural_spline(knots, a);
    limb.profile.semi_y = make_natural_spline(knots, b);
    return {};
}

}  // namespace sweepskin::baker
