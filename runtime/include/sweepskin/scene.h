// A character as its source file describes it: node hierarchy, meshes placed on nodes (skinned or
// rigid), skins and clips. A Scene is immutable once loaded and shared by all its instances; the
// per-character state is a ScenePose.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/clip.h"
#include "sweepskin/dual_quaternion_skinning.h"
#include "sweepskin/export.h"
#include "sweepskin/mesh.h"
#include "sweepskin/skeleton.h"
#include "sweepskin/skinning.h"

namespace sweepskin {

struct MeshInstance {
    int32_t node = -1;  // skeleton node the mesh hangs on
    int32_t mesh = -1;
    int32_t skin = -1;  // -1: rigid, follows world(node); else skinned and world(node) is ignored
    uint32_t weights_offset = 0;  // this instance's morph weights in ScenePose::weights
    uint32_t weights_count = 0;
};

struct SWEEPSKIN_RUNTIME_API Scene {
    std::string source;  // file it came from, for messages
    Skeleton skeleton;
    std::vector<Mesh> meshes;
    std::vector<Skin> skins;
    std::vector<MeshInstance> instances;
    std::vector<Clip> clips;
    std::vector<float> rest_weights;    // default morph weights of every instance, concatenated
    std::vector<int32_t> source_nodes;  // index of each skeleton node in the source file

    // Index of the clip with this name, or of the decimal index given as text; -1 if none.
    int32_t find_clip(const std::string& name_or_index) const;
};

// Mutable per-character state. Allocated once by make_pose(); the per-frame functions below
// reuse its buffers and never allocate.
struct ScenePose {
    std::vector<Transform> locals;
    std::vector<float> weights;
    std::vector<glm::mat4> models;
    std::vector<glm::mat4> skin_matrices;  // all skins' joint matrices, concatenated
    std::vector<uint32_t> skin_offsets;    // first entry of each skin in skin_matrices
    // skin_matrices as DualQuaternionSkinningJob takes them (same offsets); kept current by
    // update_matrices only when `dual_quaternions` is set, so skinning alone does not pay for it
    std::vector<DualQuaternion> skin_dual_quaternions;
    bool dual_quaternions = false;
    // Set by set_bind_pose_per_skin, cleared by set_rest_pose; per skin, per node: the change of
    // the node's local matrix that gives that skin's own bind skeleton, and the node's model
    // matrix in it, by which update_matrices then skins each skin (empty: one skeleton).
    std::vector<glm::mat4> skin_bind_corrections, skin_models;
};

SWEEPSKIN_RUNTIME_API ScenePose make_pose(const Scene& scene);

// The stored node pose and default morph weights; one skeleton for every skin.
SWEEPSKIN_RUNTIME_API void set_rest_pose(const Scene& scene, ScenePose& pose);
// Locals that put every joint at its bind transform (the inverse of its inverse bind matrix) in
// one skin: skins may disagree, and may carry any matrix for a joint their meshes never weight,
// so the principal skin (whose meshes weight the most) places the joints its meshes weight, and
// the skin weighting it the most any other joint. Other nodes keep their rest locals relative to
// their parent, so rigid parts follow the bones. One skeleton for every skin.
SWEEPSKIN_RUNTIME_API void set_bind_pose(const Scene& scene, ScenePose& pose);
// set_bind_pose, and where a scene has several skins, each skin skinned by its own bind
// skeleton: every skinned mesh exactly as modelled (its skinning matrices the identity), and a
// later edit of the locals (a rotation of a joint) acting on each skin's own skeleton as on the
// shared one. Allocates.
SWEEPSKIN_RUNTIME_API void set_bind_pose_per_skin(const Scene& scene, ScenePose& pose);
// The skin whose bind matrix places `node` in set_bind_pose's skeleton, or -1 for none.
SWEEPSKIN_RUNTIME_API int32_t bind_skin(const Scene& scene, int32_t node);
// How far the skins' bind poses are apart: the largest distance between a joint's bind position
// in a skin whose meshes weight it and in set_bind_pose's skeleton (0 with one skin, and where
// they differ by float rounding only).
SWEEPSKIN_RUNTIME_API float skin_bind_disagreement(const Scene& scene);
// Computes models, skin matrices and their dual quaternions from locals (call after sampling or
// editing locals).
SWEEPSKIN_RUNTIME_API void update_matrices(const Scene& scene, ScenePose& pose);

// How a character's vertices move: by one of the two skinning baselines, or with its limbs on the
// ellipsoidal sweep, which needs a baked asset's rig (character.h). Rigid instances follow their
// node either way.
enum class Deformer : uint8_t {
    lbs,    // linear blend skinning (SkinningJob), the glTF 2.0 definition
    dqs,    // dual quaternion skinning (DualQuaternionSkinningJob, Kavan et al. 2008)
    sweep,  // the sweep of the limbs, linear blend skinning elsewhere
};
// "lbs", "dqs" or "sweep"; and back, false for any other name.
SWEEPSKIN_RUNTIME_API const char* deformer_name(Deformer deformer);
SWEEPSKIN_RUNTIME_API bool parse_deformer(const std::string& name, Deformer* out);

// World-space positions and normals (out_normals.data may be null) of one instance's primitive
// under `pose` by linear blend or dual quaternion skinning, written to caller-owned streams with
// primitive.positions.size() entries; morph targets are applied in the outputs, which the
// skinning then reads in place (as CharacterJob does). Dual quaternion skinning needs
// pose.dual_quaternions set before update_matrices; false for it without them, for morph weights
// that do not match the targets, and for Deformer::sweep (CharacterJob draws it). No allocation.
SWEEPSKIN_RUNTIME_API bool deform_primitive(const Scene& scene, const ScenePose& pose,
                                            size_t instance, size_t primitive,
                                            VertexOutput out_positions, VertexOutput out_normals,
                                            Deformer deformer = Deformer::lbs);

}  // namespace sweepskin
