// A character deformed for drawing on either backend: on the CPU by a CharacterJob into an
// interleaved buffer the renderer uploads, or on the GPU by gpu::ComputeDeformer, whose buffer it
// draws as is (the same layout: position at byte 0, normal at byte 12, stride 24). What `sweepskin
// render` and the viewer draw; an engine deforms into its own buffers (character.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "sweepskin/character.h"
#include "sweepskin/export.h"
#include "sweepskin/gpu/deformer.h"
#include "sweepskin/render/renderer.h"
#include "sweepskin/span.h"

namespace sweepskin::render {

enum class Backend : uint8_t { cpu, gpu };

class SWEEPSKIN_RENDER_API DeformedCharacter {
  public:
    // A character of `asset` (which must outlive it) drawn by `deformer` on `backend`; `rig` is
    // make_sweep_rig(asset), or null for skinning only. The GPU backend needs a GL 4.3 context
    // current for the object's whole life. False with one sentence in `error`. Allocates.
    static bool create(const SweepAsset& asset, std::shared_ptr<SweepRig> rig, Deformer deformer,
                       Backend backend, DeformedCharacter* out, std::string* error);

    // Its pose and shape: edit them, then deform().
    Character& character() { return character_; }
    const Character& character() const { return character_; }
    const SweepState* frame() const { return frame_.get(); }  // null without a rig
    const SweepRig* rig() const { return rig_.get(); }
    Backend backend() const { return backend_; }

    // The character's joints and limbs updated from its pose, and every vertex deformed on the
    // backend. False with `error` where the backend refuses the pose.
    bool deform(std::string* error);
    // A limb redrawn with these detail weights (set_detail), on the GPU too. An edit: allocates.
    bool set_detail(size_t limb, Span<const float> level_weights, float residual_weight,
                    std::string* error);

    // Every vertex after deform(), 6 floats each (position, normal), in the asset's vertex
    // order. On the GPU this reads the output back (allocates and waits; empty where it cannot).
    const std::vector<float>& vertices();
    // Grows the box (lo, hi) to hold every vertex after deform() (on the GPU: reads back).
    void extend_bounds(glm::vec3& lo, glm::vec3& hi);
    // The GL buffer to draw: the compute deformer's output as is, or the CPU vertices uploaded
    // into `renderer`'s vertex buffer.
    uint32_t vertex_buffer(Renderer& renderer) const;

  private:
    std::shared_ptr<SweepRig> rig_;
    Character character_;
    SweepStatePtr frame_;
    Backend backend_ = Backend::cpu;
    gpu::ComputeDeformer compute_;
    std::vector<OutputPrimitive> layout_;  // the compute deformer's, on the CPU
    std::vector<float> vertices_;          // or the GPU output read back
};

}  // namespace sweepskin::render
