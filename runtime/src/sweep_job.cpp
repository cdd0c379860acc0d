// The sweep's per-frame vertex work over a range of one primitive: skinning (with morph targets)
// for the vertices the sweep does not move, then the sweep's kernels for the limb vertices and
// the seam bands (section_blend.h).
#include <algorithm>

#include <glm/geometric.hpp>

#include "section_blend.h"
#include "sweepskin/internal/sweep_rig.h"
#include "vertex_stream.h"

namespace sweepskin {
namespace {

// The blocks of a list (BoundBlock locals increasing) with a vertex in [first, last), as
// [begin, end) offsets.
template <typename Block, typename Locals>
std::pair<size_t, size_t> blocks_in(const std::vector<Block>& list, Locals locals, size_t first,
                                    size_t last) {
    const auto begin = std::lower_bound(list.begin(), list.end(), first,
                                        [&](const Block& b, size_t i) { return locals(b)[3] < i; });
    const auto end = std::lower_bound(begin, list.end(), last,
                                      [&](const Block& b, size_t i) { return locals(b)[0] < i; });
    return {size_t(begin - list.begin()), size_t(end - list.begin())};
}

}  // namespace

bool SweepJob::validate() const {
    if (!asset || !rig || !pose || !state || !out_positions.data) return false;
    const Scene& scene = asset->scene;
    if (instance >= scene.instances.size() || instance >= rig->first_primitive.size()) return false;
    const MeshInstance& inst = scene.instances[instance];
    if (primitive >= scene.meshes[inst.mesh].primitives.size() ||
        rig->first_primitive[instance] + primitive >= rig->primitives.size())
        return false;
    const Primitive& prim = scene.meshes[inst.mesh].primitives[primitive];
    const size_t n = prim.positions.size();
    const SweepRig::Binding& binding = rig->primitives[rig->first_primitive[instance] + primitive];
    // Tangents are written where the primitive has them, which its binding then binds too.
    if (out_tangents.data && !prim.tangents.empty() &&
        (binding.swept_tangents.size() != binding.swept_count ||
         binding.seam_tangents.size() != binding.seam_count))
        return false;
    // The streams cover the primitive from its first vertex; the job writes up to first + count.
    return first <= n && count <= n - first && detail::holds(out_positions, first + count) &&
           (!out_normals.data || detail::holds(out_normals, first + count)) &&
           (!out_tangents.data ||
            (out_normals.data && detail::holds(out_tangents, first + count, 4))) &&
           state->limbs.size() == asset->limbs.size() &&
           state->sections.size() ==
               section_tables(scene) * asset->limbs.size() * kSectionsPerLimb &&
           pose->models.size() == scene.skeleton.size() &&
           state->skin_offsets.size() == scene.skins.size() &&
           (inst.skin < 0 || state->skin_offsets[inst.skin] + scene.skins[inst.skin].joints.size() +
                                     asset->limbs.size() <=
                                 state->skin_matrices.size()) &&
           size_t(inst.weights_offset) + inst.weights_count <= pose->weights.size();
}

bool SweepJob::run() const {
    if (!validate()) return false;
    const Scene& scene = asset->scene;
    const MeshInstance& inst = scene.instances[instance];
    const Primitive& prim = scene.meshes[inst.mesh].primitives[primitive];
    const SweepRig::Binding& binding = rig->primitives[rig->first_primitive[instance] + primitive];
    const detail::Window skinned = {binding.skinned, first, count};
    const bool tangents = out_tangents.data && !prim.tangents.empty();
    const detail::VertexOutputs out = {out_positions, out_normals,
                                       tangents ? out_tangents : VertexOutput{}};

    // Morph targets for the skinned vertices of this range, into the outputs, which the skinning
    // then reads in place. The sweep does not morph.
    const Span<const float> weights(pose->weights.data() + inst.weights_offset, inst.weights_count);
    const bool morphed = detail::morphs(prim, weights);
    if (morphed)
        skinned.for_each([&](size_t begin, size_t end) {
            detail::morph_into(prim, weights, first + begin, first + end, out);
        });
    SkinningJob skin;
    if (inst.skin >= 0) {
        skin.joint_matrices =
            Span<const glm::mat4>(state->skin_matrices.data() + state->skin_offsets[inst.skin],
                                  scene.skins[inst.skin].joints.size() + asset->limbs.size());
        skin.influences = prim.influences;
        skin.joint_indices =
            Span<const uint16_t>(binding.joints.empty() ? prim.joints : binding.joints)
                .subspan(first * prim.influences, count * prim.influences);
        skin.joint_weights = Span<const float>(prim.weights)
                                 .subspan(first * prim.influences, count * prim.influences);
    } else {
        skin.joint_matrices = Span<const glm::mat4>(&pose->models[inst.node], 1);
        skin.influences = 0;
    }
    skin.vertex_count = count;
    skin.out_positions = {detail::vertex_at(out_positions, first), out_positions.stride};
    skin.out_normals = {out_normals.data ? detail::vertex_at(out_normals, first) : nullptr,
                        out_normals.stride};
    skin.out_tangents = {tangents ? detail::vertex_at(out_tangents, first) : nullptr,
                         out_tangents.stride};
    if (morphed) {
        skin.in_positions = {skin.out_positions.data, out_positions.stride};
        skin.in_normals = {skin.out_normals.data, out_normals.stride};
        skin.in_tangents = {skin.out_tangents.data, out_tangents.stride};
    } else {
        skin.in_positions = {&prim.positions[first].x, sizeof(glm::vec3)};
        skin.in_normals = {out_normals.data ? &prim.normals[first].x : nullptr, sizeof(glm::vec3)};
        skin.in_tangents = {tangents ? &prim.tangents[first].x : nullptr, 4 * sizeof(float)};
    }
    if (count > 0 && !detail::skin_window(skin, skinned)) return false;

    const SectionTransform* table = state->sections.data();
    const uint32_t end = uint32_t(first + count);
    const auto [swept_begin, swept_end] = blocks_in(
        binding.swept, [](const SweepRig::BoundBlock& b) { return b.local; }, first, end);
    detail::blend_sections(table, binding.swept.data() + swept_begin, swept_end - swept_begin,
                           uint32_t(first), end, out_positions, out_normals);
    const auto [seam_begin, seam_end] = blocks_in(
        binding.seams, [](const SweepRig::SeamBlock& b) { return b.bound.local; }, first, end);
    detail::blend_seams(table, binding.seams.data() + seam_begin, seam_end - seam_begin,
                        uint32_t(first), end, out_positions, out_normals);
    if (tangents) {
        detail::blend_swept_tangents(table, binding.swept.data() + swept_begin,
                                     binding.swept_tangents.data() + 4 * swept_begin,
                                     swept_end - swept_begin, uint32_t(first), end, out_normals,
                                     out_tangents);
        detail::blend_seam_tangents(
            table, binding.seams.data() + seam_begin, binding.seam_tangents.data() + 4 * seam_begin,
            seam_end - seam_begin, uint32_t(first), end, out_normals, out_tangents);
    }
    return true;
}

}  // namespace sweepskin
