// What the deformer tests share: a character over a rig the test owns, and every vertex of it
// deformed on the CPU through the character API.
#pragma once

#include <memory>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sweepskin/character.h"

namespace sweepskin::testing {

struct Vertices {
    std::vector<glm::vec3> positions, normals;  // in the asset's vertex order
    std::vector<glm::vec4> tangents;            // deform_with_tangents' only
};

// A character of `asset` in `pose` drawn by `deformer`, over `rig` (not owned; null: skinning).
Character character_in(const SweepAsset& asset, const SweepRig* rig, const ScenePose& pose,
                       Deformer deformer);
// Every vertex of `character` through one CharacterJob; a test failure where it refuses.
Vertices deform_on_cpu(const Character& character, const SweepState* frame);
// Every vertex with its tangent too: one CharacterJob into an interleaved layout of position,
// normal and tangent (stride 40); primitives without tangents get zero ones.
Vertices deform_with_tangents(const Character& character, const SweepState* frame);

// The tangents a surface's UVs give it (glTF's convention: xyz along increasing u, w the sign that
// makes w cross(normal, xyz) run along increasing v): per triangle the direction of dP/du,
// summed by area at its corners, made perpendicular to the vertex's normal and unit. A vertex
// of no triangle, or whose sum vanishes, gets a zero tangent.
std::vector<glm::vec4> uv_tangents(const std::vector<glm::vec3>& positions,
                                   const std::vector<glm::vec3>& normals,
                                   const std::vector<glm::vec2>& uvs,
                                   const std::vector<uint32_t>& indices);
// Gives every primitive of `asset` with UVs and none yet uv_tangents of its rest mesh (unit
// ones only: a vertex whose UVs give none keeps any tangent perpendicular to its normal).
void add_uv_tangents(SweepAsset& asset);

// make_sweep_rig(asset); with a test failure, an empty rig where it cannot be made.
std::shared_ptr<SweepRig> rig_of(const SweepAsset& asset);

}  // namespace sweepskin::testing
