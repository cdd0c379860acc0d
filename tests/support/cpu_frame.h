// What the deformer tests share: a character over a rig the test owns, and every vertex of it
// deformed on the CPU through the character API.
#pragma once

#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "sweepskin/character.h"

namespace sweepskin::testing {

struct Vertices {
    std::vector<glm::vec3> positions, normals;  // in the asset's vertex order
};

// A character of `asset` in `pose` drawn by `deformer`, over `rig` (not owned; null: skinning).
Character character_in(const SweepAsset& asset, const SweepRig* rig, const ScenePose& pose,
                       Deformer deformer);
// Every vertex of `character` through one CharacterJob; a test failure where it refuses.
Vertices deform_on_cpu(const Character& character, const SweepState* frame);
// make_sweep_rig(asset); with a test failure, an empty rig where it cannot be made.
std::shared_ptr<SweepRig> rig_of(const SweepAsset& asset);

}  // namespace sweepskin::testing
