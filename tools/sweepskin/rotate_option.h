// The options shared by the commands that pose a character: `--rotate JOINT=x,y,z,DEG`, an extra
// rotation of a joint about an axis of its local frame, and `--bend LIMB=DEG` / `--twist
// LIMB=DEG`, anatomical motions of a baked limb that need no knowledge of the rig's local axes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "sweepskin/asset.h"
#include "sweepskin/limb_motion.h"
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

// `--pose-file POSE.json`: {"rotations": [{"joint": NAME, "axis": [x, y, z], "degrees": D}, ...]},
// each entry to be applied in order as one --rotate. Throws CommandError naming the file and entry.
std::vector<JointRotation> read_pose_file(const Scene& scene, const std::string& path);

// A motion of one of the asset's limbs by an angle.
struct LimbMotionSpec {
    size_t limb = 0;  // index in asset.limbs
    LimbMotion motion = LimbMotion::bend;
    float degrees = 0.0f;
};

// Parses `spec` (LIMB=DEGREES, LIMB as `sweepskin inspect` lists the asset's limbs). Throws
// CommandError for a malformed spec, an unknown limb or a non-finite angle.
LimbMotionSpec parse_limb_motion(const SweepAsset& asset, const std::string& spec,
                                 LimbMotion motion);
// sweepskin::apply_limb_motion (limb_motion.h); throws CommandError for a flex it cannot reach.
void apply_limb_motion(const SweepAsset& asset, const LimbMotionSpec& motion, ScenePose& pose);
// Both of the above.
void apply_limb_motion(const SweepAsset& asset, const std::string& spec, LimbMotion motion,
                       ScenePose& pose);

}  // namespace sweepskin::cli
