// `--rotate JOINT=x,y,z,DEG`, shared by the commands that pose a character: an extra rotation of
// a joint about an axis of its local frame, applied to the joint's local transform.
#pragma once

#include <string>

#include "sweepskin/scene.h"

namespace sweepskin::cli {

// Parses `spec` and multiplies the joint's local rotation by it (on the right, so the axis is in
// the joint's own frame). Throws CommandError naming the problem for a malformed spec, an unknown
// joint, a zero axis or a non-finite angle. Call update_matrices afterwards.
void apply_rotation(const Scene& scene, const std::string& spec, ScenePose& pose);

// `--pose-file POSE.json`: {"rotations": [{"joint": NAME, "axis": [x, y, z], "degrees": D}, ...]},
// each entry applied in order as one --rotate. Throws CommandError naming the file and entry.
void apply_pose_file(const Scene& scene, const std::string& path, ScenePose& pose);

}  // namespace sweepskin::cli
