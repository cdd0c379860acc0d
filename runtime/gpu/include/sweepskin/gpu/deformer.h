// The GL 4.3 compute backend of the runtime: a whole character deformed as a CharacterJob
// deforms it on the CPU (character.h: linear blend or dual quaternion skinning with morph
// targets, or the ellipsoidal sweep of the limbs with its seam bands), every vertex at once,
// written into one GL buffer that draws as a vertex buffer without a copy.
//
// Static data (rest mesh, skin weights, morph targets, the sweep rig's per-vertex data: each limb
// vertex's point on the sweep as a function of its displacement; with tangents also the rest
// tangents, the targets' tangent deltas and the rig's rest tangents in the section frames) is
// uploaded once by create(), which also evaluates the displacement lattices on the GPU
// (update_detail); update() uploads only what the pose changes — the skin matrices (or, for dual
// quaternion skinning, the skins' dual quaternions instead), node matrices and morph weights of
// the character's pose, and for the sweep the frame's section table (controls and volume
// included) and the lower bones twisted with the end joints — then dispatches one kernel over all
// vertices (skinning) and, for the sweep, one over the limb vertices (shaders/skin.comp,
// shaders/sweep.comp).
//
// GL state: every call needs the context that created the deformer (or one sharing with it)
// current on the calling thread. The calls change the shader storage buffer bindings 0..9 (and
// the generic one), the copy read and write buffer bindings and the current program while they
// run, and put back what they found before they return (queried with glGet*, which a driver with
// a threaded front end answers by waiting for it); the deformer's own programs keep their
// uniforms. update() ends with a memory barrier (shader storage, vertex attribute and buffer
// update), so the output can be drawn or read at once, and never allocates on the CPU side. The
// GL objects are deleted with the deformer, so destroy it while its context is current.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/export.h"
#include "sweepskin/gpu/lattice_evaluator.h"
#include "sweepskin/scene.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::gpu {

// Output layout: one interleaved record per vertex of the character, in the asset's vertex order
// (instance by instance, primitive by primitive, as sweepskin::vertex_count counts them), all
// GL_FLOAT: position xyz at byte 0, normal xyz at byte 12, stride 24 (interleaved_layout's default
// on the CPU); made with DeformerOptions::tangents, also the tangent xyzw (glTF TANGENT: xyz unit,
// w the bitangent's sign) at byte 24, stride 40, zero in the primitives that have no tangents.
// output_stride() and tangent_offset() give a deformer's own. For drawing:
//   glBindBuffer(GL_ARRAY_BUFFER, deformer.output_buffer());
//   const GLsizei stride = GLsizei(deformer.output_stride());
//   glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, (void*)kPositionOffset);
//   glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, (void*)kNormalOffset);
//   glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, (void*)kTangentOffset);  // if made so
//   glDrawElementsBaseVertex(..., deformer.first_vertex(instance, primitive));
// The same layout on the CPU: interleaved_layout(scene, deformer.output_stride(), kPositionOffset,
// kNormalOffset, deformer.tangent_offset()).
constexpr size_t kOutputStride = 24;  // without tangents
constexpr size_t kPositionOffset = 0;
constexpr size_t kNormalOffset = 12;
constexpr size_t kTangentOutputStride = 40;  // with tangents
constexpr size_t kTangentOffset = 24;

// What create() sets up beyond positions and normals.
struct DeformerOptions {
    bool tangents = false;  // write tangents too (the 40-byte record above)
};

class SWEEPSKIN_GPU_API ComputeDeformer {
  public:
    ComputeDeformer() = default;
    ComputeDeformer(ComputeDeformer&& other) noexcept;
    ComputeDeformer& operator=(ComputeDeformer&& other) noexcept;
    ComputeDeformer(const ComputeDeformer&) = delete;
    ComputeDeformer& operator=(const ComputeDeformer&) = delete;
    ~ComputeDeformer();

    // Skinning of `scene` (Deformer::lbs and dqs). On failure (no GL 4.3 context current, a joint
    // index outside its skin, morph weights that do not match the targets, out of GPU memory)
    // returns false with one sentence in `error`.
    static bool create(const Scene& scene, ComputeDeformer* out, std::string* error,
                       const DeformerOptions& options = {});
    // Every deformer for a baked character; `rig` is make_sweep_rig(asset).
    static bool create(const SweepAsset& asset, const SweepRig& rig, ComputeDeformer* out,
                       std::string* error, const DeformerOptions& options = {});

    // Re-evaluates one limb's displacement lattices on the GPU (Osd::GLComputeEvaluator) under
    // the detail weights `rig` now has (set_detail): the GPU twin of set_detail's redraw, which
    // create() does for every limb. An edit, not a per-frame call: it allocates on the CPU side.
    // False with `error` when the limb or its lattices do not match this deformer's asset, or
    // the deformer was made without one.
    bool update_detail(const SweepAsset& asset, const SweepRig& rig, size_t limb,
                       std::string* error);

    // Deforms every vertex of `character` (after update_character) as character.deformer says;
    // the sweep also reads `frame`. Returns false, dispatching nothing, where the character was
    // not made for this deformer's scene, for the sweep without a frame or from a deformer made
    // without a rig, and for dqs when its pose lacks current dual quaternions.
    bool update(const Character& character, const SweepState* frame);

    // Writes update()'s output into the caller's GL buffer `buffer` from byte `offset`, vertex
    // records `stride` bytes apart (a multiple of 4, at least output_stride(); position at +0,
    // normal at +12, tangent at +24 if made with tangents; the other bytes of each record are left
    // as they are), instead of the deformer's own buffer; buffer 0 returns to the deformer's own.
    // False with one sentence, the output unchanged, if the buffer is too small for
    // vertex_count() records from offset, or offset/stride are misaligned. Any offset that is a
    // multiple of 4 works (the kernels take it as a uniform, not a binding offset). The buffer
    // must keep its size while bound here, and outlive that; deformers over disjoint records may
    // share it.
    bool bind_output(unsigned buffer, size_t offset, size_t stride, std::string* error);

    // The deformer's own output buffer (layout above), where update() writes unless bind_output
    // named another; valid while the deformer lives.
    uint32_t output_buffer() const { return buffers_[kOut]; }
    size_t output_stride() const { return tangents_ ? kTangentOutputStride : kOutputStride; }
    // kTangentOffset, or kNoAttribute for a deformer made without tangents.
    size_t tangent_offset() const { return tangents_ ? kTangentOffset : kNoAttribute; }
    size_t vertex_count() const { return vertex_count_; }
    // Index in the output of the first vertex of an instance's primitive.
    size_t first_vertex(size_t instance, size_t primitive) const;

    // Copies the output back from where update() writes it (for tests and tools; this allocates
    // and waits for the GPU), with the tangents where `tangents` is not null: false for a
    // deformer made without them.
    bool read_back(std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals,
                   std::vector<glm::vec4>* tangents = nullptr) const;

  private:
    // skin.comp's bindings 0..9 in order (7 in dual quaternion skinning only, 8 and 9 with
    // tangents only), then sweep.comp's inputs (it writes kOut too).
    enum Buffer {
        kRest,
        kPrimitives,
        kInfluences,
        kDeltas,
        kMatrices,
        kWeights,
        kOut,
        kDualQuaternions,
        kRestTangents,
        kTangentDeltas,  // of the primitives with tangents whose targets have some
        kSweepVertices,
        kSections,
        kSweepInfluences,  // kInfluences as the sweep skins them (with the twisted lower bones)
        kDisplacements,    // per limb vertex: its layer's lattice at it, as update_detail drew it
        kResidualWeights,  // per limb: the residuals' detail weight
        kSweepTangents,    // per kSweepVertices entry: its rest tangent in its plane frame
        kBufferCount
    };
    // Where update() writes: the bound range of a GL buffer and, within it, vertex 0's first
    // float and the record's stride in floats (the kernels' out_first and out_stride).
    struct OutputBinding {
        uint32_t buffer = 0;
        size_t start = 0, size = 0;  // bytes
        uint32_t first = 0, stride = 0;
    };

    bool create_skinning(const Scene& scene, std::string* error);
    bool create_sweep(const SweepAsset& asset, const SweepRig& rig, std::string* error);
    // The skinning of every vertex, or with `sweep` the skinning that the sweep reads.
    bool skin(const ScenePose& pose, bool dual_quaternions, const SweepState* sweep);
    OutputBinding own_output() const;
    // Binds the output to the current kernel's storage binding `binding` and sets its uniforms.
    void bind_output_to(unsigned binding) const;
    void release();

    uint32_t buffers_[kBufferCount] = {};
    OutputBinding output_;
    uint32_t skin_program_ = 0, dual_quaternion_program_ = 0, sweep_program_ = 0;
    bool tangents_ = false;  // DeformerOptions::tangents
    size_t vertex_count_ = 0, sweep_vertex_count_ = 0;
    // What the poses given to update() must match.
    size_t skin_matrix_count_ = 0, model_count_ = 0, weight_count_ = 0, limb_count_ = 0;
    size_t section_count_ = 0;  // entries of the frame's section table
    // After the node matrices, per skin, per limb: its lower bone twisted with the end joint,
    // which only kSweepInfluences name.
    size_t twisted_bone_count_ = 0;
    std::vector<uint32_t> skin_joint_counts_;  // per skin
    std::vector<uint32_t> first_primitive_;    // per instance, its first entry in primitive_first_
    std::vector<uint32_t> primitive_first_;    // per (instance, primitive): its first vertex
    // Per limb, per displacement layer: its lattice's evaluator at the layer's bound vertices
    // (the rig's members of the layer), which writes their values into kDisplacements from
    // `first` on.
    struct DetailLayer {
        LatticeEvaluator evaluator;
        size_t first = 0;
    };
    std::vector<std::vector<DetailLayer>> detail_layers_;
};

}  // namespace sweepskin::gpu
