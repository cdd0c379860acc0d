// One frame of the sweep (Hyun et al. §4.6; docs/design.md §5): every limb posed from its joints,
// its section table filled (bend fan, twist, controls) and its volume kept, then each skin's
// table and the twisted lower bones that the skinned vertices near the wrists and ankles use.
#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>
#include <glm/matrix.hpp>

#include "rig_layout.h"
#include "section_blend.h"
#include "sweep_volume.h"
#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin {
namespace {

// `t` moved by the affine map `m`: its frame and contact plane; what is in the plane's
// coordinates (the lift, the detail, the stretches) stays.
void move_section(const glm::mat4& m, SectionTransform& t) {
    const glm::mat3 linear(m);
    t.x = linear * t.x, t.y = linear * t.y, t.normal = linear * t.normal;
    t.origin = glm::vec3(m * glm::vec4(t.origin, 1.0f));
    t.contact = glm::transpose(glm::inverse(m)) * t.contact;
}

// Each skin's section table from the shared skeleton's (section_tables).
void update_skin_tables(const SweepAsset& asset, const ScenePose& pose, SweepState& state) {
    const Scene& scene = asset.scene;
    const size_t table = asset.limbs.size() * kSectionsPerLimb, nodes = scene.skeleton.size();
    const bool per_skin = pose.skin_models.size() == scene.skins.size() * nodes;
    for (size_t s = 0; s + 1 < section_tables(scene); ++s) {
        SectionTransform* own = state.sections.data() + (s + 1) * table;  // no limbs: empty
        std::copy(state.sections.data(), state.sections.data() + table, own);
        if (!per_skin) continue;
        for (size_t l = 0; l < asset.limbs.size(); ++l) {
            const size_t root = size_t(asset.limbs[l].joints[0]);
            const glm::mat4 move =
                pose.skin_models[s * nodes + root] * glm::inverse(pose.models[root]);
            for (uint32_t k = 0; k < kSectionsPerLimb; ++k)
                move_section(move, own[l * kSectionsPerLimb + k]);
        }
    }
}

// SweepState::skin_matrices, after its limbs are posed.
void update_skin_matrices(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose,
                          SweepState& state) {
    const size_t limbs = asset.limbs.size();
    // A pose or state made for another scene: nothing to read or write safely.
    const size_t skins = asset.scene.skins.size();
    if (pose.skin_offsets.size() != skins || state.skin_offsets.size() != skins ||
        rig.lower_joints.size() != skins * limbs)
        return;
    for (size_t s = 0; s < skins; ++s) {
        const size_t joints = asset.scene.skins[s].joints.size();
        if (pose.skin_offsets[s] + joints > pose.skin_matrices.size() ||
            state.skin_offsets[s] + joints + limbs > state.skin_matrices.size())
            return;
        const glm::mat4* from = pose.skin_matrices.data() + pose.skin_offsets[s];
        glm::mat4* to = state.skin_matrices.data() + state.skin_offsets[s];
        std::copy(from, from + joints, to);
        for (size_t l = 0; l < limbs; ++l) {
            const int32_t lower = rig.lower_joints[s * limbs + l];
            if (lower < 0) {
                to[joints + l] = glm::mat4(1.0f);
                continue;
            }
            // Turned about the bone's line, through its middle joint: an affine matrix's columns
            // turn, its translation about the joint.
            const LimbPose& p = state.limbs[l];
            const glm::mat3 turn = glm::mat3_cast(glm::angleAxis(p.end_twist, p.dir[1]));
            const glm::mat4& m = from[lower];
            glm::mat4& out = to[joints + l];
            for (int c = 0; c < 3; ++c) out[c] = glm::vec4(turn * glm::vec3(m[c]), m[c].w);
            out[3] = glm::vec4(turn * (glm::vec3(m[3]) - p.joint[1]) + p.joint[1], m[3].w);
        }
    }
}

}  // namespace

void SweepStateDelete::operator()(SweepState* state) const noexcept {
    delete state;
}

Span<const LimbPose> posed_limbs(const SweepState& state) {
    return state.limbs;
}

SweepShape make_sweep_shape(const SweepAsset& asset) {
    SweepShape shape;
    shape.controls.resize(asset.limbs.size());
    shape.target_volume.assign(asset.limbs.size(), 0.0);
    // NaN scale: no target computed yet.
    shape.target_controls.assign(asset.limbs.size(), {std::nanf(""), 1.0f, 1.0f, 0.0f});
    shape.target_edits.assign(asset.limbs.size(), 0);
    return shape;
}

size_t section_tables(const Scene& scene) {
    return scene.skins.size() > 1 ? scene.skins.size() + 1 : 1;
}

SweepStatePtr make_sweep_state(const SweepAsset& asset) {
    SweepStatePtr out(new SweepState);
    SweepState& state = *out;
    state.limbs.resize(asset.limbs.size());
    state.sections.resize(section_tables(asset.scene) * asset.limbs.size() * kSectionsPerLimb);
    state.bulge.assign(asset.limbs.size(), 0.0f);
    for (const Skin& skin : asset.scene.skins) {
        state.skin_offsets.push_back(uint32_t(state.skin_matrices.size()));
        state.skin_matrices.resize(state.skin_matrices.size() + skin.joints.size() +
                                   asset.limbs.size());
    }
    // A limb surface's triangles are some of the scene's.
    size_t largest = 0, triangles = 0;
    for (const Limb& limb : asset.limbs) largest = std::max(largest, limb.vertices.size());
    for (const MeshInstance& inst : asset.scene.instances)
        for (const Primitive& prim : asset.scene.meshes[inst.mesh].primitives)
            triangles += prim.indices.size() / 3;
    state.volume_positions.resize(largest), state.volume_motions.resize(largest);
    state.volume_counted.resize(asset.limbs.empty() ? 0 : triangles);
    return out;
}

void update_sweep(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose,
                  SweepShape& shape, SweepState& state) {
    const size_t limbs = asset.limbs.size();
    if (shape.controls.size() != limbs || shape.target_controls.size() != limbs ||
        shape.target_volume.size() != limbs || shape.target_edits.size() != limbs ||
        rig.detail_edits.size() != limbs || state.limbs.size() != limbs ||
        state.bulge.size() != limbs ||
        state.sections.size() != section_tables(asset.scene) * limbs * kSectionsPerLimb ||
        rig.sections.size() != limbs * kSectionsPerLimb)
        return;  // made for another asset
    for (size_t l = 0; l < limbs; ++l) {
        const Limb& limb = asset.limbs[l];
        glm::mat4 models[3], bind[3];
        for (int j = 0; j < 3; ++j)
            models[j] = pose.models[limb.joints[j]], bind[j] = rig.bind_models[limb.joints[j]];
        const LimbPose& lp = state.limbs[l] = pose_limb(limb, models, bind);
        const LimbControls& controls = shape.controls[l];
        const SweepRig::RestSection* rest = &rig.sections[l * kSectionsPerLimb];
        SectionTransform* table = &state.sections[l * kSectionsPerLimb];
        // The gain-1 table below differs from this one only in its bulge.
        detail::TableLimb inputs = table_limb(limb, lp, controls, rig, l);
        detail::fill_table(inputs, rest, table);
        state.bulge[l] = 0.0f;
        if (shape.keep_volume) keep_volume(asset, rig, pose, l, inputs, shape, state);
    }
    update_skin_tables(asset, pose, state);
    update_skin_matrices(asset, rig, pose, state);
}

void tessellate_posed_base(const SweepAsset& asset, const SweepRig& rig, const SweepState& state,
                           size_t limb_index, uint32_t rows, uint32_t columns, TriangleMesh& out) {
    if (limb_index >= asset.limbs.size() || limb_index >= rig.rest_limbs.size() ||
        (limb_index + 1) * kSectionsPerLimb > state.sections.size() || rows < 1 || columns < 3)
        return;
    const Limb& limb = asset.limbs[limb_index];
    const std::vector<SectionTransform> rest = rest_table(asset, rig);
    const size_t first = out.positions.size();
    tessellate_surface(limb, rig.rest_limbs[limb_index], nullptr, rows, columns, out);
    for (size_t i = first; i < out.positions.size(); ++i) {
        const float s = limb.s_begin + out.uvs[i].y * (limb.s_end - limb.s_begin);
        const auto [entry, weight] = table_position(limb, s);
        SweepRig::BoundVertex v{};
        v.section = uint32_t(limb_index) * kSectionsPerLimb + entry, v.weight = weight;
        if (s > limb.rest_length[0]) v.section |= SweepRig::kLowerBone;
        bind_to_rest(rest.data(), out.positions[i], v);
        bind_normal_to_rest(rest.data(), out.normals[i], v);
        detail::blend_section(detail::interpolate_section(state.sections.data(), v), v,
                              &out.positions[i], &out.normals[i]);
    }
}

}  // namespace sweepskin
