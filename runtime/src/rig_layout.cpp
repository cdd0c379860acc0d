#include "rig_layout.h"

#include <algorithm>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "section_blend.h"

namespace sweepskin {
namespace {

constexpr float kContactGap = 0.01f;  // of the hinge offset, between pressed flesh and the plane

// Lanes `lane` .. `last` of a block hold v: a list's last vertex fills its block's spare lanes.
void set_lanes(SweepRig::BoundBlock& block, uint32_t lane, uint32_t last,
               const SweepRig::BoundVertex& v, uint32_t local) {
    for (; lane <= last; ++lane) {
        for (int c = 0; c < 3; ++c) block.q[c][lane] = v.q[c], block.normal[c][lane] = v.normal[c];
        block.weight[lane] = v.weight, block.section[lane] = v.section;
        block.detail[0][lane] = v.detail[0], block.detail[1][lane] = v.detail[1];
        block.local[lane] = local;
    }
}

}  // namespace

void set_swept_vertex(SweepRig::Binding& b, uint32_t i, const SweepRig::BoundVertex& v,
                      uint32_t local) {
    set_lanes(b.swept[i / 4], i % 4, i + 1 == b.swept_count ? 3 : i % 4, v, local);
}

void set_seam_vertex(SweepRig::Binding& b, uint32_t i, const SweepRig::SeamVertex& v) {
    SweepRig::SeamBlock& block = b.seams[i / 4];
    const uint32_t last = i + 1 == b.seam_count ? 3 : i % 4;
    set_lanes(block.bound, i % 4, last, v.bound, v.local);
    for (uint32_t lane = i % 4; lane <= last; ++lane)
        block.seam[lane] = v.seam, block.center_x[lane] = v.center_x,
        block.center_y[lane] = v.center_y;
}

SweepRig::BoundVertex swept_vertex(const SweepRig::Binding& b, uint32_t i, uint32_t* local) {
    *local = b.swept[i / 4].local[i % 4];
    return b.swept[i / 4].vertex(i % 4);
}

SweepRig::SeamVertex seam_vertex(const SweepRig::Binding& b, uint32_t i) {
    const SweepRig::SeamBlock& block = b.seams[i / 4];
    const uint32_t lane = i % 4;
    return {block.bound.vertex(lane), block.bound.local[lane], block.seam[lane],
            block.center_x[lane], block.center_y[lane]};
}

float section_s(const Limb& limb, uint32_t k) {
    constexpr float kStep = 1.0f / float(kSectionsPerLimb - 1);
    return limb.s_begin + (limb.s_end - limb.s_begin) * (float(k) * kStep);
}

std::pair<uint32_t, float> table_position(const Limb& limb, float s) {
    const float at = std::clamp((s - limb.s_begin) / (limb.s_end - limb.s_begin), 0.0f, 1.0f) *
                     float(kSectionsPerLimb - 1);
    const uint32_t k = std::min(uint32_t(at), kSectionsPerLimb - 2);
    return {k, at - float(k)};
}

detail::TableLimb table_limb(const Limb& limb, const LimbPose& pose, const LimbControls& controls,
                             const SweepRig& rig, size_t l) {
    detail::TableLimb t{detail::plane_basis(limb, pose), controls};
    t.share = &rig.twist_shares[l * kSectionsPerLimb];
    t.twist_chords = &rig.twist_chords[l * kSectionsPerLimb];
    // The diagonals a twist this way turns further (SweepRig::twist_diagonals).
    t.twist_diagonals =
        &rig.twist_diagonals[(2 * l + (pose.twist < 0.0f ? 1 : 0)) * kSectionsPerLimb];
    t.scale[0] = pose.scale[0], t.scale[1] = pose.scale[1];
    std::memcpy(t.axis, &pose.bend_axis.x, sizeof(t.axis));
    // The bisector plane of a bent joint (the middle plane of the fan, through the hinge line),
    // facing the lower bone: the upper bone's flesh stays behind it, the lower bone's in front.
    // The two sides stop a little short of it, so that they touch without crossing. Zero binds
    // nothing: with the hinge outside no plane crosses another.
    const glm::vec3 sum = pose.dir[0] + pose.dir[1];
    if (pose.hinge_inside && glm::length(sum) > 1e-6f) {
        const glm::vec3 n = glm::normalize(sum);
        const glm::vec4 contact =
            glm::vec4(n, -glm::dot(n, pose.hinge)) / (kContactGap * limb.hinge_offset);
        std::memcpy(t.contact, &contact.x, sizeof(t.contact));
    }
    // In the fan, the unit m from the hinge line toward a plane's origin (perpendicular to the
    // line) is that origin's offset from the line over its length, which the fan's turn keeps.
    const float offset_length = glm::length(t.basis.fan_offset.across);
    t.to_unit = offset_length > 0.0f ? 1.0f / offset_length : 0.0f;
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k) t.arc[k] = section_s(limb, k);
    return t;
}

void fill_sections(const Limb& limb, const LimbPose& pose, const LimbControls& controls,
                   const SweepRig& rig, size_t l, SectionTransform* out) {
    detail::fill_table(table_limb(limb, pose, controls, rig, l),
                       &rig.sections[l * kSectionsPerLimb], out);
}

size_t section_table(const Scene& scene, size_t instance) {
    const int32_t skin = scene.instances[instance].skin;
    return section_tables(scene) > 1 && skin >= 0 ? size_t(skin) + 1 : 0;
}

std::vector<SectionTransform> rest_table(const SweepAsset& asset, const SweepRig& rig) {
    std::vector<SectionTransform> table(asset.limbs.size() * kSectionsPerLimb);
    for (size_t l = 0; l < asset.limbs.size(); ++l)
        fill_sections(asset.limbs[l], rig.rest_limbs[l], LimbControls(), rig, l,
                      &table[l * kSectionsPerLimb]);
    return table;
}

glm::vec3 frame_coordinates(const SectionTransform& t, const glm::vec3& p) {
    return glm::inverse(glm::mat3(t.x, t.y, t.normal)) * (p - t.origin);
}

void bind_to_rest(const SectionTransform* rest, const glm::vec3& p, SweepRig::BoundVertex& v) {
    const SectionTransform t = detail::interpolate_section(rest, v);
    const glm::vec3 c = frame_coordinates(t, p);
    const float stretch = detail::stretch_at(t, c);
    const glm::vec2 q = detail::unlifted(t, glm::vec2(c));
    v.q[0] = q.x, v.q[1] = q.y, v.q[2] = c.z / stretch;
}

void bind_normal_to_rest(const SectionTransform* rest, const glm::vec3& n,
                         SweepRig::BoundVertex& v) {
    const SectionTransform t = detail::interpolate_section(rest, v);
    const glm::vec3 c = detail::lifted(t, v).q;
    const float stretch = detail::stretch_at(t, c);
    const glm::vec3 framed(glm::dot(t.x, n), glm::dot(t.y, n), stretch * glm::dot(t.normal, n));
    const glm::vec3 rest_normal = detail::unlifted_normal(t, glm::vec2(v.q[0], v.q[1]), framed);
    v.normal[0] = rest_normal.x, v.normal[1] = rest_normal.y, v.normal[2] = rest_normal.z;
}

glm::vec4 bind_tangent_to_rest(const SectionTransform* rest, const glm::vec4& t,
                               const SweepRig::BoundVertex& v) {
    const SectionTransform s = detail::interpolate_section(rest, v);
    const glm::mat3 frame(s.x, s.y, detail::stretch_at(s, detail::lifted(s, v).q) * s.normal);
    const glm::vec3 framed = glm::inverse(frame) * glm::vec3(t);
    return glm::vec4(sweep_math::unlifted_tangent(s.lift, glm::vec2(v.q[0], v.q[1]), framed), t.w);
}

void set_surface_blocks(SweepRig::LimbSurface& s) {
    static_assert(kSectionsPerLimb <= 64);
    const uint32_t count = uint32_t(s.vertices.size());
    s.blocks.assign((count + 3) / 4, SweepRig::BoundBlock());
    s.block_entries.assign(s.blocks.size(), 0);
    for (uint32_t i = 0; i < count; ++i) {
        SweepRig::BoundVertex v = s.vertices[i];
        const uint32_t entry = (v.section & ~SweepRig::kLowerBone) % kSectionsPerLimb;
        v.section = (v.section & SweepRig::kLowerBone) | entry;
        set_lanes(s.blocks[i / 4], i % 4, i + 1 == count ? 3 : i % 4, v, i);
        s.block_entries[i / 4] |= uint64_t(3) << entry;  // entries k and k + 1 (the last: k)
    }
}

glm::mat3 entry_frame(const SectionTransform& t) {
    return glm::mat3(t.x, t.y, t.stretch0 * t.normal);
}
bool affine_alike(const SectionTransform& a, const SectionTransform& b) {
    return a.x == b.x && a.y == b.y && a.normal == b.normal && a.stretch0 == b.stretch0 &&
           b.stretch_x == 0.0f && b.stretch_y == 0.0f && b.extras == 0.0f;
}

void set_surface_affine_parts(SweepRig::LimbSurface& s, const SectionTransform* rest) {
    const uint32_t count = uint32_t(s.vertices.size());
    std::vector<glm::vec3> at_rest(count);
    detail::blend_sections(rest, s.blocks.data(), s.blocks.size(), 0, count, {&at_rest[0].x}, {});
    std::vector<bool> seam(count, false);
    for (const SweepRig::LimbSurface::SeamPoint& p : s.seams) seam[p.vertex] = true;
    const size_t triangles = s.surface.triangles.size();
    // A triangle with a seam vertex is in no affine part: its last entry is past the table.
    s.triangle_first.assign(triangles, 0), s.triangle_last.assign(triangles, kSectionsPerLimb + 1);
    s.before = {}, s.from = {};
    const glm::dvec3 reference(s.rest_reference);
    for (size_t i = 0; i < triangles; ++i) {
        const Triangle& t = s.surface.triangles[i];
        if (seam[t[0]] || seam[t[1]] || seam[t[2]]) continue;
        uint32_t first = kSectionsPerLimb, last = 0;
        for (uint32_t v : t) {
            const uint32_t entry = s.blocks[v / 4].section[v % 4] & ~SweepRig::kLowerBone;
            first = std::min(first, entry), last = std::max(last, entry + 1);
        }
        s.triangle_first[i] = uint8_t(first), s.triangle_last[i] = uint8_t(last);
        const glm::dvec3 a = glm::dvec3(at_rest[t[0]]) - reference,
                         b = glm::dvec3(at_rest[t[1]]) - reference,
                         c = glm::dvec3(at_rest[t[2]]) - reference;
        const double volume = glm::dot(a, glm::cross(b, c));
        const glm::dvec3 moment = glm::cross(b, c) + glm::cross(c, a) + glm::cross(a, b);
        for (uint32_t k = last + 1; k <= kSectionsPerLimb; ++k)
            s.before.volume[k] += volume, s.before.moment[k] += moment;
        for (uint32_t k = 0; k <= first; ++k)
            s.from.volume[k] += volume, s.from.moment[k] += moment;
    }
    for (int end = 0; end < 2; ++end) {
        const SectionTransform& e = rest[end == 0 ? 0 : kSectionsPerLimb - 1];
        s.rest_frame[end] = entry_frame(e), s.rest_origin[end] = e.origin;
        uint32_t n = 0;
        while (n < kSectionsPerLimb &&
               affine_alike(e, rest[end == 0 ? n : kSectionsPerLimb - 1 - n]))
            ++n;
        s.rest_uniform[end] = n;
    }
}

}  // namespace sweepskin
