#include "sweepskin/scene.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>
#include <optional>

#include <glm/matrix.hpp>

#include "vertex_stream.h"

namespace sweepskin {

int32_t Scene::find_clip(const std::string& name_or_index) const {
    for (size_t i = 0; i < clips.size(); ++i)
        if (clips[i].name == name_or_index) return static_cast<int32_t>(i);
    int32_t index = -1;
    const char* end = name_or_index.data() + name_or_index.size();
    const auto [ptr, ec] = std::from_chars(name_or_index.data(), end, index);
    if (ec != std::errc() || ptr != end || index < 0 || size_t(index) >= clips.size()) return -1;
    return index;
}

ScenePose make_pose(const Scene& scene) {
    ScenePose pose;
    pose.models.resize(scene.skeleton.size());
    size_t joints = 0;
    for (const Skin& skin : scene.skins) {
        pose.skin_offsets.push_back(static_cast<uint32_t>(joints));
        joints += skin.joints.size();
    }
    pose.skin_matrices.resize(joints);
    pose.skin_dual_quaternions.resize(joints);
    set_rest_pose(scene, pose);
    return pose;
}

void set_rest_pose(const Scene& scene, ScenePose& pose) {
    pose.locals = scene.skeleton.rest;
    pose.weights = scene.rest_weights;
    pose.skin_bind_corrections.clear(), pose.skin_models.clear();
}

namespace {

// Per skin, per joint: the summed weight its meshes' vertices give it.
std::vector<std::vector<double>> joint_weights(const Scene& scene) {
    std::vector<std::vector<double>> out;
    for (const Skin& skin : scene.skins) out.emplace_back(skin.joints.size(), 0.0);
    for (const MeshInstance& inst : scene.instances) {
        if (inst.skin < 0) continue;
        std::vector<double>& weights = out[size_t(inst.skin)];
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives)
            for (size_t k = 0; k < prim.positions.size() * prim.influences; ++k)
                if (prim.joints[k] < weights.size()) weights[prim.joints[k]] += prim.weights[k];
    }
    return out;
}

// Per node, its joint index in `skin`, or -1.
std::vector<int32_t> joint_of_node(const Scene& scene, const Skin& skin) {
    std::vector<int32_t> out(scene.skeleton.size(), -1);
    for (size_t j = 0; j < skin.joints.size(); ++j) out[size_t(skin.joints[j])] = int32_t(j);
    return out;
}

// How `skin`'s bind differs from the principal skin's, as the map from the first to the second:
// where the two disagree by one move at the joints they both list and the principal's meshes
// weight, that move (what most of those joints agree on, as a skin may carry any matrix for a
// joint its own meshes never weight); the identity where they list none in common.
glm::mat4 to_principal_bind(const Skin& skin, const Skin& principal,
                            const std::vector<double>& principal_weights,
                            const std::vector<int32_t>& in_principal) {
    std::vector<glm::mat4> moves;
    float size = 0.0f;  // of the skeleton, for the tolerance
    for (size_t j = 0; j < skin.joints.size(); ++j) {
        const int32_t k = in_principal[size_t(skin.joints[j])];
        if (k < 0 || principal_weights[size_t(k)] <= 0.0) continue;
        const glm::mat4 bind = glm::inverse(principal.inverse_binds[size_t(k)]);
        moves.push_back(bind * skin.inverse_binds[j]);
        size = std::max(size, glm::length(glm::vec3(bind[3])));
    }
    const auto close = [tolerance = 1e-4f * std::max(size, 1e-30f)](const glm::mat4& a,
                                                                    const glm::mat4& b) {
        for (int c = 0; c < 4; ++c)
            if (glm::length(glm::vec3(a[c] - b[c])) > (c < 3 ? 1e-4f : tolerance)) return false;
        return true;
    };
    size_t best = 0, most = 0;
    for (size_t i = 0; i < moves.size(); ++i) {
        const size_t agree = size_t(std::count_if(
            moves.begin(), moves.end(), [&](const glm::mat4& m) { return close(moves[i], m); }));
        if (agree > most) most = agree, best = i;
    }
    return moves.empty() ? glm::mat4(1.0f) : moves[best];
}

// Per node, its model matrix in the shared bind skeleton (set_bind_pose), or null for a node no
// skin lists. The principal skin (whose meshes weight the most) places every joint its meshes
// weight; any other joint is placed by the skin weighting it the most (or, where no mesh weights
// it, the first skin listing it) moved into the principal's frame (to_principal_bind), so that
// skins that differ from the principal by one rigid move, as exports' do, do so at every joint.
struct SharedBind {
    std::vector<std::optional<glm::mat4>> models;  // per node
    std::vector<int32_t> skins;                    // per node: the skin placing it, or -1
    std::vector<std::vector<double>> weights;      // joint_weights
    std::vector<glm::mat4> to_principal;           // per skin: to_principal_bind
};

SharedBind shared_bind(const Scene& scene) {
    const std::vector<std::vector<double>> weights = joint_weights(scene);
    std::vector<double> totals;
    for (const std::vector<double>& w : weights)
        totals.push_back(std::accumulate(w.begin(), w.end(), 0.0));
    const size_t principal =
        size_t(std::max_element(totals.begin(), totals.end()) - totals.begin());
    SharedBind out;
    out.weights = weights;
    out.models.resize(scene.skeleton.size());
    out.skins.assign(scene.skeleton.size(), -1);
    std::vector<double> best(scene.skeleton.size(), -1.0);
    if (scene.skins.empty()) return out;
    const std::vector<int32_t> in_principal = joint_of_node(scene, scene.skins[principal]);
    for (size_t s = 0; s < scene.skins.size(); ++s) {
        const Skin& skin = scene.skins[s];
        const glm::mat4 move = s == principal ? glm::mat4(1.0f)
                                              : to_principal_bind(skin, scene.skins[principal],
                                                                  weights[principal], in_principal);
        out.to_principal.push_back(move);
        for (size_t j = 0; j < skin.joints.size(); ++j) {
            const size_t node = size_t(skin.joints[j]);
            const double rank = weights[s][j] > 0.0 && s == principal ? INFINITY : weights[s][j];
            if (rank > best[node])
                best[node] = rank, out.models[node] = move * glm::inverse(skin.inverse_binds[j]),
                out.skins[node] = int32_t(s);
        }
    }
    return out;
}

// set_bind_pose's locals from `shared`, before update_matrices.
void set_shared_bind_locals(const Scene& scene, const SharedBind& shared, ScenePose& pose) {
    set_rest_pose(scene, pose);
    const Skeleton& skeleton = scene.skeleton;
    const std::vector<std::optional<glm::mat4>>& placed = shared.models;
    // Bind-time model matrices first (pose.models is the scratch space); nodes that are not
    // joints keep their rest local relative to their (bind-placed) parent.
    for (size_t i = 0; i < skeleton.size(); ++i) {
        const int32_t p = skeleton.parents[i];
        const glm::mat4 parent = p < 0 ? glm::mat4(1.0f) : pose.models[p];
        if (!placed[i]) {
            pose.models[i] = parent * to_matrix(skeleton.rest[i]);
            continue;
        }
        pose.models[i] = *placed[i];
        decompose(glm::inverse(parent) * pose.models[i], &pose.locals[i]);
    }
}

}  // namespace

void set_bind_pose(const Scene& scene, ScenePose& pose) {
    set_shared_bind_locals(scene, shared_bind(scene), pose);
    update_matrices(scene, pose);
}

void set_bind_pose_per_skin(const Scene& scene, ScenePose& pose) {
    const SharedBind shared = shared_bind(scene);
    set_shared_bind_locals(scene, shared, pose);
    const size_t nodes = scene.skeleton.size(), skins = scene.skins.size();
    if (skins < 2) {  // one skin: the shared bind is its own
        update_matrices(scene, pose);
        return;
    }
    pose.skin_bind_corrections.resize(skins * nodes);
    pose.skin_models.resize(skins * nodes);
    const std::vector<std::vector<double>>& weights = shared.weights;
    const std::vector<glm::mat4>& to_principal = shared.to_principal;
    for (size_t s = 0; s < skins; ++s) {
        const Skin& skin = scene.skins[s];
        const std::vector<int32_t> joint = joint_of_node(scene, skin);
        glm::mat4* models = &pose.skin_models[s * nodes];
        for (size_t i = 0; i < nodes; ++i) {
            const int32_t p = scene.skeleton.parents[i];
            const glm::mat4 parent = p < 0 ? glm::mat4(1.0f) : models[p];
            const glm::mat4 shared_local = to_matrix(pose.locals[i]);
            // A joint the skin's meshes never weight keeps to the shared skeleton moved into this
            // skin's frame: its matrix may be anything.
            const bool own = joint[i] >= 0 && weights[s][size_t(joint[i])] > 0.0;
            models[i] = own     ? glm::inverse(skin.inverse_binds[size_t(joint[i])])
                        : p < 0 ? glm::inverse(to_principal[s]) * shared_local
                                : parent * shared_local;
            pose.skin_bind_corrections[s * nodes + i] =
                glm::inverse(parent) * models[i] * glm::inverse(shared_local);
        }
    }
    update_matrices(scene, pose);
}

int32_t bind_skin(const Scene& scene, int32_t node) {
    const std::vector<int32_t> skins = shared_bind(scene).skins;
    return node >= 0 && size_t(node) < skins.size() ? skins[size_t(node)] : -1;
}

float skin_bind_disagreement(const Scene& scene) {
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    const std::vector<std::vector<double>> weights = joint_weights(scene);
    float largest = 0.0f, size = 0.0f;
    for (size_t s = 0; s < scene.skins.size(); ++s)
        for (size_t j = 0; j < scene.skins[s].joints.size(); ++j)
            if (weights[s][j] > 0.0) {
                const glm::vec3 own(glm::inverse(scene.skins[s].inverse_binds[j])[3]);
                const glm::vec3 shared(pose.models[size_t(scene.skins[s].joints[j])][3]);
                largest = std::max(largest, glm::distance(own, shared));
                size = std::max(size, glm::length(shared));
            }
    // Below float rounding of the inverted matrices the skins agree.
    return largest > 1e-5f * size ? largest : 0.0f;
}

void update_matrices(const Scene& scene, ScenePose& pose) {
    local_to_model(scene.skeleton, pose.locals, pose.models);
    const size_t nodes = scene.skeleton.size();
    const bool per_skin = pose.skin_bind_corrections.size() == scene.skins.size() * nodes &&
                          pose.skin_models.size() == pose.skin_bind_corrections.size() &&
                          !pose.skin_models.empty();
    for (size_t s = 0; s < scene.skins.size(); ++s) {
        const Skin& skin = scene.skins[s];
        const glm::mat4* models = pose.models.data();
        if (per_skin) {  // this skin's own skeleton under the same locals
            glm::mat4* own = &pose.skin_models[s * nodes];
            const glm::mat4* corrections = &pose.skin_bind_corrections[s * nodes];
            for (size_t i = 0; i < nodes; ++i) {
                const int32_t p = scene.skeleton.parents[i];
                const glm::mat4 local = corrections[i] * to_matrix(pose.locals[i]);
                own[i] = p < 0 ? local : own[p] * local;
            }
            models = own;
        }
        glm::mat4* out = pose.skin_matrices.data() + pose.skin_offsets[s];
        for (size_t j = 0; j < skin.joints.size(); ++j)
            out[j] = models[skin.joints[j]] * skin.inverse_binds[j];
    }
    if (pose.dual_quaternions) to_dual_quaternions(pose.skin_matrices, pose.skin_dual_quaternions);
}

namespace {

// The skinning jobs share every field but the joint transforms, which the caller has set.
template <typename Job>
bool run_on_range(Job& job, const Primitive& prim, bool skinned, size_t first, size_t count,
                  const detail::VertexInputs& in, const detail::VertexOutputs& out) {
    job.influences = skinned ? prim.influences : 0;
    if (skinned) {
        job.joint_indices = Span<const uint16_t>(prim.joints)
                                .subspan(first * prim.influences, count * prim.influences);
        job.joint_weights = Span<const float>(prim.weights)
                                .subspan(first * prim.influences, count * prim.influences);
    }
    job.vertex_count = count;
    job.in_positions = in.positions;
    job.out_positions = out.positions;
    if (out.normals.data) job.in_normals = in.normals, job.out_normals = out.normals;
    if (out.normals.data && out.tangents.data && in.tangents.data)
        job.in_tangents = in.tangents, job.out_tangents = out.tangents;
    return job.run();
}

}  // namespace

const char* deformer_name(Deformer deformer) {
    switch (deformer) {
        case Deformer::lbs:
            return "lbs";
        case Deformer::dqs:
            return "dqs";
        case Deformer::sweep:
            return "sweep";
    }
    return "";
}

bool parse_deformer(const std::string& name, Deformer* out) {
    for (const Deformer d : {Deformer::lbs, Deformer::dqs, Deformer::sweep})
        if (name == deformer_name(d)) return *out = d, true;
    return false;
}

bool deform_primitive(const Scene& scene, const ScenePose& pose, size_t instance, size_t primitive,
                      VertexOutput out_positions, VertexOutput out_normals, Deformer deformer) {
    if (instance >= scene.instances.size() || deformer == Deformer::sweep) return false;
    const MeshInstance& inst = scene.instances[instance];
    const Mesh& mesh = scene.meshes[inst.mesh];
    if (primitive >= mesh.primitives.size() ||
        inst.weights_count != mesh.primitives[primitive].targets.size() ||
        size_t(inst.weights_offset) + inst.weights_count > pose.weights.size())
        return false;
    return detail::deform_range(scene, pose, deformer, instance, primitive, 0,
                                mesh.primitives[primitive].positions.size(),
                                {out_positions, out_normals, {}});
}

namespace detail {

bool skin_range(const Scene& scene, const ScenePose& pose, Deformer deformer, size_t instance,
                size_t primitive, size_t first, size_t count, const VertexInputs& in,
                const VertexOutputs& out) {
    if (instance >= scene.instances.size() || deformer == Deformer::sweep) return false;
    const MeshInstance& inst = scene.instances[instance];
    const Primitive& prim = scene.meshes[inst.mesh].primitives[primitive];
    const bool skinned = inst.skin >= 0;
    if (skinned ? size_t(inst.skin) >= pose.skin_offsets.size()
                : size_t(inst.node) >= pose.models.size())
        return false;
    const size_t offset = skinned ? pose.skin_offsets[inst.skin] : 0;
    const size_t joints = skinned ? scene.skins[inst.skin].joints.size() : 0;
    if (skinned && deformer == Deformer::dqs) {
        // Without them its dual quaternions are not kept current.
        if (!pose.dual_quaternions || offset + joints > pose.skin_dual_quaternions.size())
            return false;
        DualQuaternionSkinningJob job;
        job.joint_dual_quaternions =
            Span<const DualQuaternion>(pose.skin_dual_quaternions.data() + offset, joints);
        return run_on_range(job, prim, true, first, count, in, out);
    }
    if (offset + joints > pose.skin_matrices.size()) return false;
    SkinningJob job;
    job.joint_matrices = skinned ? Span<const glm::mat4>(pose.skin_matrices.data() + offset, joints)
                                 : Span<const glm::mat4>(&pose.models[inst.node], 1);
    return run_on_range(job, prim, skinned, first, count, in, out);
}

bool deform_range(const Scene& scene, const ScenePose& pose, Deformer deformer, size_t instance,
                  size_t primitive, size_t first, size_t count, const VertexOutputs& out) {
    const MeshInstance& inst = scene.instances[instance];
    const Primitive& prim = scene.meshes[inst.mesh].primitives[primitive];
    const bool tangents = out.tangents.data && !prim.tangents.empty();
    constexpr size_t kFloat4 = 4 * sizeof(float);
    VertexInputs in = {
        {&prim.positions.data()[first].x, sizeof(glm::vec3)},
        {prim.normals.empty() ? nullptr : &prim.normals.data()[first].x, sizeof(glm::vec3)},
        {tangents ? &prim.tangents.data()[first].x : nullptr, kFloat4}};
    const auto from_first = [first](const VertexOutput& s) {
        return VertexOutput{s.data ? vertex_at(s, first) : nullptr, s.stride};
    };
    const VertexOutputs at = {from_first(out.positions), from_first(out.normals),
                              tangents ? from_first(out.tangents) : VertexOutput{}};
    const Span<const float> weights(pose.weights.data() + inst.weights_offset, inst.weights_count);
    if (morphs(prim, weights)) {
        morph_into(prim, weights, first, first + count, out);
        in = {{at.positions.data, at.positions.stride},
              {at.normals.data, at.normals.stride},
              {at.tangents.data, at.tangents.stride}};
    }
    return skin_range(scene, pose, deformer, instance, primitive, first, count, in, at);
}

}  // namespace detail
}  // namespace sweepskin
