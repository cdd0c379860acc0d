// Posing and deforming a character the way `pose`, `render` and the viewer share: the options
// (--clip, --bind, --mode, --backend, --rotate, --bend, --twist, --scale, --detail, --[no-]volume),
// their checks against the character, and every vertex of its runtime Character deformed on the
// CPU (a CharacterJob) or by gpu::ComputeDeformer, in the compute deformer's interleaved layout.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "character_file.h"
#include "rotate_option.h"
#include "sweepskin/character.h"
#include "sweepskin/gpu/deformer.h"
#include "sweepskin/render/renderer.h"
#include "sweepskin/scene.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::cli {

enum class Backend : uint8_t { cpu, gpu };

struct PoseOptions {
    std::string clip;  // name or index; empty: no clip
    bool bind = false;
    std::string mode = "lbs";  // lbs | dqs | sweep
    std::string backend = "cpu";
    std::string pose_file;               // many rotations (rotate_option.h), before --rotate
    std::vector<std::string> rotations;  // JOINT=x,y,z,DEG (rotate_option.h)
    std::vector<std::string> bends, flexes, twists;  // LIMB=DEG
    std::vector<std::string> scales;                 // LIMB=FACTOR[,muscle=AMOUNT]
    std::vector<std::string> details;                // LIMB=W0,W1,...[,residual=R]
    int volume = 0;  // --volume 1, --no-volume -1, neither 0: the sweep keeps volume unless -1
};

// Registers the options above on `command`, with the values already in `options` as defaults.
void add_pose_options(CLI::App* command, PoseOptions& options);

// LIMB=F[,muscle=M]: the uniform scale and muscle controls of a sweep limb's moving ellipse. Throws
// CommandError naming the problem for a malformed spec or an unknown limb.
void apply_scale(const SweepAsset& asset, const std::string& spec, SweepShape& shape);

// LIMB=W0,W1,...[,residual=R] (LIMB may be `all`): the detail weights of a sweep limb's lattice
// levels, coarse first (levels past the last take its weight), and of its residuals (default 1),
// drawn through set_detail. Throws CommandError naming the problem for a malformed spec or an
// unknown limb.
void apply_detail(const SweepAsset& asset, const std::string& spec, SweepRig& rig);

class PosedCharacter {
  public:
    // Checks `options` against the character loaded from `input` (sweep needs a .sweep asset, the
    // clip must exist, shape controls need the sweep) and throws
    // CommandError with one sentence naming the problem. The GPU backend needs a GL 4.3 context
    // current (gpu::Context) for the object's whole life. `character` must outlive this.
    PosedCharacter(const CharacterFile& character, const std::string& input,
                   const PoseOptions& options);

    // Poses the character at `time` on its clip (or the stored/bind pose without one), then the
    // --rotate rotations, --bend and --twist motions and `extra_motions` (viewer edits), and
    // deforms every vertex.
    void pose_at(float time);
    // Switches the deformer (same checks as the constructor).
    void set_mode(Deformer mode);
    Deformer mode() const { return character_.deformer; }
    Backend backend() const { return backend_; }

    // Every vertex after pose_at, 6 floats each (position, normal), in the asset's vertex order.
    // On the GPU this reads the output back (allocates and waits).
    const std::vector<float>& vertices();
    // Grows the box (lo, hi) to hold every vertex after pose_at (as vertices(), on the GPU this
    // reads back).
    void extend_bounds(glm::vec3& lo, glm::vec3& hi);
    // The GL buffer to draw: the Deformer's output as is, or the CPU vertices uploaded into
    // `renderer`'s vertex buffer.
    uint32_t vertex_buffer(render::Renderer& renderer) const {
        return backend_ == Backend::gpu ? compute_.output_buffer()
                                        : renderer.upload_vertices(cpu_vertices_);
    }

    const SweepAsset& asset() const { return file_.asset; }
    bool baked() const { return file_.baked; }
    const ScenePose& pose() const { return character_.pose; }
    SweepShape& shape() { return character_.shape; }     // shape controls: edit, then pose_at
    const SweepState& state() const { return *frame_; }  // baked assets only
    const SweepRig& rig() const { return *rig_; }        // baked assets only
    // Redraws a limb with these detail weights (set_detail), on the GPU too; then pose_at.
    void set_detail(size_t limb, const std::vector<float>& level_weights, float residual_weight);
    int32_t clip() const { return clip_; }
    void set_clip(int32_t clip) { clip_ = clip; }
    // Limb motions applied after the options' (the viewer's twists).
    std::vector<LimbMotionSpec> extra_motions;

  private:
    void check_mode(Deformer mode) const;
    void deform();

    const CharacterFile& file_;
    std::string input_;
    bool bind_ = false;
    std::vector<JointRotation> rotations_;  // --pose-file, then --rotate, parsed once
    std::vector<LimbMotionSpec> motions_;   // --bend, then --twist
    Backend backend_ = Backend::cpu;
    int32_t clip_ = -1;
    std::shared_ptr<SweepRig> rig_;  // baked assets only
    Character character_;
    SweepStatePtr frame_;
    gpu::ComputeDeformer compute_;
    std::vector<OutputPrimitive> layout_;  // the compute deformer's, on the CPU
    std::vector<float> cpu_vertices_;      // or the GPU output read back
};

}  // namespace sweepskin::cli
