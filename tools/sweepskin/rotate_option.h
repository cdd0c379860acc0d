// `--rotate JOINT=x,y,z,DEG`, shared by the commands that pose a character: an extra rotation of
// a joint about an axis of its local frame, applied to the joint's local transform.
#pragma once

#include <cstdint>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "sweepskin/scene.h"

namespace sweepskin::cli {

// A rotation of one joint in its own local frame.
struct JointRotation {
    int32_t node = -1;
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
};

// Parses `spec` (JOINT=x,y,z,DEG). Throws CommandError as apply_rotation does.
JointRotation parse_rotation(const Scene& scene, const std::string& spec);
// Multiplies the joint's local rotation by it (on the right: the axis is in the joint's frame).
void apply_rotation(const JointRotation& rotation, ScenePose& pose);

// Parses `spec` and multiplies the joint's local rotation by it (on the right, so the axis is in
// the joint's own frame). Throws CommandError naming the problem for a malformed spec, an unknown
// joint, a zero axis or a non-finite angle. Call update_matrices afterwards.
void apply_rotation(const Scene& scene, const std::string& spec, ScenePose& pose);

}  // namespace sweepskin::cli
