// Posing and deforming a character the way `pose`, `render` and the viewer share: the options
// (--clip, --bind, --mode, --backend, --rotate, --bend, --twist, --scale, --detail, --[no-]volume),
// their checks against the character, and every vertex deformed on the CPU or the GPU
// (render::DeformedCharacter).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "character_file.h"
#include "rotate_option.h"
#include "sweepskin/character.h"
#include "sweepskin/render/deformed_character.h"
#include "sweepskin/scene.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::cli {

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

// What `pose` and `render` deform: the character with the options' pose and shape, drawn by
// render::DeformedCharacter on the chosen backend.
class PosedCharacter {
  public:
    // Checks `options` against the character loaded from `input` (sweep needs a .sweep asset, the
    // clip must exist, shape controls need the sweep) and throws CommandError with one sentence
    // naming the problem. The GPU backend needs a GL 4.3 context current (gpu::Context) for the
    // object's whole life. `file` must outlive this.
    PosedCharacter(const CharacterFile& file, const std::string& input, const PoseOptions& options);

    // Poses the character at `time` on its clip (or the stored/bind pose without one), then the
    // --rotate rotations and the --bend, --flex and --twist motions, and deforms every vertex.
    void pose_at(float time);

    // Every vertex after pose_at, 6 floats each (position, normal), in the asset's vertex order.
    // On the GPU this reads the output back (allocates and waits).
    const std::vector<float>& vertices();
    void extend_bounds(glm::vec3& lo, glm::vec3& hi) { drawn_.extend_bounds(lo, hi); }
    render::DeformedCharacter& drawn() { return drawn_; }
    const ScenePose& pose() const { return drawn_.character().pose; }
    int32_t clip() const { return clip_; }

  private:
    std::string input_;
    bool bind_ = false;
    std::vector<JointRotation> rotations_;  // --pose-file, then --rotate, parsed once
    std::vector<LimbMotionSpec> motions_;   // --bend, --flex, then --twist
    int32_t clip_ = -1;
    render::DeformedCharacter drawn_;
};

}  // namespace sweepskin::cli
