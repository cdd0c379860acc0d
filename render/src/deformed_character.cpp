#include "sweepskin/render/deformed_character.h"

#include <cstring>

#include <glm/common.hpp>

namespace sweepskin::render {

bool DeformedCharacter::create(const SweepAsset& asset, std::shared_ptr<SweepRig> rig,
                               Deformer deformer, Backend backend, DeformedCharacter* out,
                               std::string* error) {
    DeformedCharacter d;
    if (!make_character(asset, rig, deformer, &d.character_, error)) return false;
    d.rig_ = std::move(rig);
    if (d.rig_) d.frame_ = make_sweep_state(asset);
    d.backend_ = backend;
    if (backend == Backend::gpu &&
        !(d.rig_ ? gpu::ComputeDeformer::create(asset, *d.rig_, &d.compute_, error)
                 : gpu::ComputeDeformer::create(asset.scene, &d.compute_, error))) {
        *error = "the GPU backend cannot be set up: " + *error;
        return false;
    }
    d.layout_ = interleaved_layout(asset.scene, gpu::kOutputStride, gpu::kPositionOffset,
                                   gpu::kNormalOffset);
    d.vertices_.resize(6 * vertex_count(asset.scene));
    *out = std::move(d);
    return true;
}

bool DeformedCharacter::deform(std::string* error) {
    bool ok = update_character(character_, frame_.get());
    // The sweep's limbs are posed whatever deforms the vertices: its overlays show them.
    if (ok && frame_ && character_.deformer != Deformer::sweep)
        update_sweep(*character_.asset, *rig_, character_.pose, character_.shape, *frame_);
    ok = ok && (backend_ == Backend::gpu
                    ? compute_.update(character_, frame_.get())
                    : deform_character(character_, frame_.get(), layout_, vertices_.data(),
                                       vertices_.size() * sizeof(float)));
    if (!ok)
        *error = std::string("the ") + (backend_ == Backend::gpu ? "GPU" : "CPU") +
                 " backend cannot deform this pose (inconsistent skin data)";
    return ok;
}

bool DeformedCharacter::set_detail(size_t limb, Span<const float> level_weights,
                                   float residual_weight, std::string* error) {
    if (!rig_) {
        *error = "detail weights act on a baked asset's sweep";
        return false;
    }
    return sweepskin::set_detail(*character_.asset, *rig_, limb, level_weights, residual_weight,
                                 error) &&
           (backend_ != Backend::gpu ||
            compute_.update_detail(*character_.asset, *rig_, limb, error));
}

const std::vector<float>& DeformedCharacter::vertices() {
    if (backend_ == Backend::gpu) {
        std::vector<glm::vec3> positions, normals;
        vertices_.clear();
        if (compute_.read_back(&positions, &normals)) {
            vertices_.resize(6 * positions.size());
            for (size_t v = 0; v < positions.size(); ++v) {
                std::memcpy(&vertices_[6 * v], &positions[v], sizeof(glm::vec3));
                std::memcpy(&vertices_[6 * v + 3], &normals[v], sizeof(glm::vec3));
            }
        }
    }
    return vertices_;
}

void DeformedCharacter::extend_bounds(glm::vec3& lo, glm::vec3& hi) {
    const std::vector<float>& v = vertices();
    for (size_t i = 0; i + 5 < v.size(); i += 6) {
        const glm::vec3 p(v[i], v[i + 1], v[i + 2]);
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
}

uint32_t DeformedCharacter::vertex_buffer(Renderer& renderer) const {
    return backend_ == Backend::gpu ? compute_.output_buffer()
                                    : renderer.upload_vertices(vertices_);
}

}  // namespace sweepskin::render
