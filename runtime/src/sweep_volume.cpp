// The volume option (docs/design.md §5): a limb's closed surface (closed_surface.h) is measured
// under its frame's table, and the table moved on the line toward a second one (the bend's
// bulge, or less twist widening) by the gain whose volume cubic meets the bind pose's volume.
#include "sweep_volume.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <glm/matrix.hpp>

#include "rig_layout.h"
#include "section_blend.h"
#include "sweepskin/closed_surface.h"

namespace sweepskin {
namespace {

// The largest gain, from this bend (radians) on.
constexpr float kMaxBulge = 4.0f, kFullBulgeBend = 1.0471976f;
// How far over its rest volume a twisted limb may be before its widening is eased.
constexpr double kTwistVolumeSlack = 0.02;

bool same_controls(const LimbControls& a, const LimbControls& b) {
    return a.scale == b.scale && a.scale_x == b.scale_x && a.scale_y == b.scale_y &&
           a.muscle == b.muscle;
}

// A seam point's skinned position: its bind position by its influences of skin matrices laid out
// as ScenePose's (`skin_matrices` from `skin_offsets`).
glm::vec3 skinned_point(const SweepRig::LimbSurface& s,
                        const SweepRig::LimbSurface::SeamPoint& point,
                        const glm::mat4* skin_matrices, const std::vector<uint32_t>& skin_offsets) {
    const glm::mat4* joints = skin_matrices + skin_offsets[point.skin];
    glm::vec3 skinned(0.0f);
    for (uint32_t k = 0; k < point.influence_count; ++k) {
        const SweepRig::LimbSurface::Influence& in = s.influences[point.first_influence + k];
        skinned += in.weight * glm::vec3(joints[in.joint] * glm::vec4(point.bind, 1.0f));
    }
    return skinned;
}

// Seam point `point` with its swept position `swept` on `table`, blended into its skinning.
glm::vec3 seam_blended(const SweepRig::LimbSurface& s,
                       const SweepRig::LimbSurface::SeamPoint& point, const SectionTransform* table,
                       const glm::vec3& swept, const glm::vec3& skinned) {
    const SweepRig::BoundVertex v = s.blocks[point.vertex / 4].vertex(point.vertex % 4);
    return detail::seam_point(detail::interpolate_section(table, v), point.center_x, point.center_y,
                              point.seam, skinned, swept);
}

// The limb's surface under `table` (this limb's entries) into `positions`, by the sweep's own
// kernels, its seam band blended into the skinning as the deformer blends it.
void surface_positions(const SweepRig::LimbSurface& s, const SectionTransform* table,
                       const glm::mat4* skin_matrices, const std::vector<uint32_t>& skin_offsets,
                       glm::vec3* positions) {
    const uint32_t count = uint32_t(s.vertices.size());
    detail::blend_sections(table, s.blocks.data(), s.blocks.size(), 0, count, {&positions[0].x},
                           {});
    for (const SweepRig::LimbSurface::SeamPoint& point : s.seams) {
        glm::vec3& p = positions[point.vertex];
        p = seam_blended(s, point, table, p, skinned_point(s, point, skin_matrices, skin_offsets));
    }
}

// With `positions` the surface under `table`, its motion per unit of gain toward `toward` (a table
// on the line from it: the bulge and the widening are linear in their gains, nearly so in the
// seam band) into `motions`. Only the blocks that read an entry the two tables differ in are
// blended again; the others' motions are exactly zero, which enclosed_volume skips.
void surface_motions(const SweepRig::LimbSurface& s, const SectionTransform* table,
                     const SectionTransform* toward, const glm::mat4* skin_matrices,
                     const std::vector<uint32_t>& skin_offsets, const glm::vec3* positions,
                     glm::vec3* motions) {
    const uint32_t count = uint32_t(s.vertices.size());
    uint64_t changed = 0;
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k)
        if (std::memcmp(&table[k], &toward[k], sizeof(SectionTransform)) != 0)
            changed |= uint64_t(1) << k;
    const auto moves = [&](size_t b) { return (s.block_entries[b] & changed) != 0; };
    for (size_t b = 0; b < s.blocks.size();) {
        size_t end = b;
        while (end < s.blocks.size() && moves(end)) ++end;
        if (end > b)
            detail::blend_sections(toward, s.blocks.data() + b, end - b, 0, count, {&motions[0].x},
                                   {});
        b = std::max(end, b + 1);
    }
    // A moving seam point's swept position there, blended as at `table`.
    for (const SweepRig::LimbSurface::SeamPoint& point : s.seams)
        if (moves(point.vertex / 4))
            motions[point.vertex] =
                seam_blended(s, point, toward, motions[point.vertex],
                             skinned_point(s, point, skin_matrices, skin_offsets));
    for (uint32_t i = 0; i < count; ++i)
        motions[i] = moves(i / 4) ? motions[i] - positions[i] : glm::vec3(0.0f);
}

// The volume that limb surface s's affine parts (SweepRig::LimbSurface::AffineSums) enclose under
// its table `table` relative to `reference`, marking their triangles in `counted`: the entries
// from either end that one affine map takes from the rest table's (a straight stretch of a bone,
// untwisted and unbulged; none where a contact plane, lift or control is in the table), whose
// triangles' motions are then zero.
double affine_volume(const SweepRig::LimbSurface& s, const SectionTransform* table,
                     const glm::vec3& reference, uint8_t* counted) {
    constexpr uint32_t kLast = kSectionsPerLimb - 1;
    uint32_t upper = 0, lower = kSectionsPerLimb;  // entries [0, upper) and [lower, end)
    while (upper < s.rest_uniform[0] && affine_alike(table[0], table[upper])) ++upper;
    while (kSectionsPerLimb - lower < s.rest_uniform[1] &&
           affine_alike(table[kLast], table[lower - 1]))
        --lower;
    if (lower < upper) lower = kSectionsPerLimb;  // a straight limb: its upper part holds it all
    const auto part = [&](int end, const SweepRig::LimbSurface::AffineSums& sums, uint32_t k) {
        const SectionTransform& e = table[end == 0 ? 0 : kLast];
        const glm::dmat3 a =
            glm::dmat3(entry_frame(e)) * glm::inverse(glm::dmat3(s.rest_frame[end]));
        const glm::dvec3 t = glm::dvec3(e.origin) - a * glm::dvec3(s.rest_origin[end]);
        // p - reference = A (p_rest - rest_reference + u): det(A) (det + u . moment) a triangle.
        const glm::dvec3 u =
            glm::inverse(a) * (t - glm::dvec3(reference)) + glm::dvec3(s.rest_reference);
        return glm::determinant(a) * (sums.volume[k] + glm::dot(u, sums.moment[k]));
    };
    double volume = 0.0;
    if (upper > 0) volume += part(0, s.before, upper);
    if (lower < kSectionsPerLimb) volume += part(1, s.from, lower);
    for (size_t i = 0; i < s.triangle_first.size(); ++i)
        counted[i] = s.triangle_last[i] < upper ||
                     (s.triangle_first[i] >= lower && s.triangle_last[i] <= kSectionsPerLimb);
    return volume / 6.0;
}

// The x in [0, most] at which the volume cubic c reaches `target`, by bisection where the ends
// bracket it, else the end nearer to it (0 where no gain helps).
float gain_for(const std::array<double, 4>& c, double target, float most) {
    const auto miss = [&](double x) { return c[0] + x * (c[1] + x * (c[2] + x * c[3])) - target; };
    double lo = 0.0, hi = most;
    const double at_lo = miss(lo), at_hi = miss(hi);
    if (!((at_lo < 0.0) != (at_hi < 0.0))) return std::abs(at_hi) < std::abs(at_lo) ? most : 0.0f;
    for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((miss(mid) < 0.0) == (at_lo < 0.0) ? lo : hi) = mid;
    }
    return float(0.5 * (lo + hi));
}

}  // namespace

void keep_volume(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose, size_t l,
                 detail::TableLimb& inputs, SweepShape& shape, SweepState& state) {
    const Limb& limb = asset.limbs[l];
    const LimbPose& lp = state.limbs[l];
    const LimbControls& controls = shape.controls[l];
    const SweepRig::RestSection* rest = &rig.sections[l * kSectionsPerLimb];
    SectionTransform* table = &state.sections[l * kSectionsPerLimb];
    const SweepRig::LimbSurface& surface = rig.surfaces[l];
    const bool bent = lp.fan_half_length > 0.0f, twisted = lp.twist != 0.0f;
    if (!shape.keep_volume || !(bent || twisted) || surface.vertices.empty() ||
        state.volume_positions.size() < surface.vertices.size() ||
        state.volume_counted.size() < surface.triangle_first.size())
        return;
    // The bind pose with these controls and this detail.
    if (!same_controls(controls, shape.target_controls[l]) ||
        shape.target_edits[l] != rig.detail_edits[l]) {
        SectionTransform at_bind[kSectionsPerLimb];
        fill_sections(limb, rig.rest_limbs[l], controls, rig, l, at_bind);
        surface_positions(surface, at_bind, rig.bind_skin_matrices.data(), pose.skin_offsets,
                          state.volume_positions.data());
        shape.target_volume[l] = enclosed_volume(state.volume_positions, {}, surface.surface,
                                                 rig.rest_limbs[l].joint[1])[0];
        shape.target_controls[l] = controls;
        shape.target_edits[l] = rig.detail_edits[l];
    }
    // The volume is a cubic in the gain of a table on the line from this one to `toward`
    // (positions move linearly with it, and a section's axes, origin, stretch and lift
    // rows): the bulge's (gain 1) where it is short; where the twist widening overshoots it,
    // the table widened by the rings' edges only, then the one without widening.
    // The surface under this table, and the straight stretches' share of its volume whole (the
    // rest is summed triangle by triangle); again only after the table moves.
    double affine = 0.0;
    const auto measure = [&] {
        surface_positions(surface, table, pose.skin_matrices.data(), pose.skin_offsets,
                          state.volume_positions.data());
        affine = affine_volume(surface, table, lp.joint[1], state.volume_counted.data());
    };
    measure();
    SectionTransform toward[kSectionsPerLimb];
    const auto solve = [&](bool bulge, detail::Widening widening) {
        inputs.bulge = bulge ? 1.0f : 0.0f, inputs.widening = widening;
        detail::fill_table(inputs, rest, toward);
        surface_motions(surface, table, toward, pose.skin_matrices.data(), pose.skin_offsets,
                        state.volume_positions.data(), state.volume_motions.data());
        std::array<double, 4> c = enclosed_volume(
            Span<const glm::vec3>(state.volume_positions.data(), surface.vertices.size()),
            Span<const glm::vec3>(state.volume_motions.data(), surface.vertices.size()),
            surface.surface, lp.joint[1],
            Span<const uint8_t>(state.volume_counted.data(), surface.triangle_first.size()));
        c[0] += affine;
        return c;
    };
    const auto move = [&](float g) {
        for (uint32_t k = 0; k < kSectionsPerLimb && g > 0.0f; ++k) {
            SectionTransform& t = table[k];
            const SectionTransform& b = toward[k];
            t.x += g * (b.x - t.x), t.y += g * (b.y - t.y), t.origin += g * (b.origin - t.origin);
            t.stretch0 += g * (b.stretch0 - t.stretch0);
            t.stretch_x += g * (b.stretch_x - t.stretch_x);
            t.stretch_y += g * (b.stretch_y - t.stretch_y);
            for (int r = 0; r < 3; ++r) t.lift[r] += g * (b.lift[r] - t.lift[r]);
        }
    };
    const double target = shape.target_volume[l];
    if (bent) {
        const std::array<double, 4> c = solve(true, detail::Widening::diagonals);
        if (c[0] <= target) {
            // A limb bent a little less than at its bind pose may need a huge gain over its
            // short fan (CesiumMan's knee: 50 at 6 degrees, none a frame before), so the
            // gain is capped by what eases in from none at a straight limb to kMaxBulge at
            // kFullBulgeBend: smooth in the bend, as the fan appears, so that clips do not
            // pop.
            state.bulge[l] =
                gain_for(c, target, kMaxBulge * smoothstep01(lp.bend_angle / kFullBulgeBend));
            move(state.bulge[l]);
            return;
        }
    }
    // The widening is eased back only past kTwistVolumeSlack over the volume: a wrist thinner
    // than it need be shows more than a forearm a little fuller.
    const double widened = target * (1.0 + kTwistVolumeSlack);
    for (const detail::Widening easing : {detail::Widening::rings, detail::Widening::none}) {
        if (!twisted) break;
        const std::array<double, 4> c = solve(false, easing);
        if (c[0] <= widened) break;
        const float g = gain_for(c, widened, 1.0f);
        move(g);
        if (g < 1.0f) break;
        measure();
    }
}

}  // namespace sweepskin
