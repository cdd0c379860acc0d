// Scans: a body given as a polygonal model or a point cloud at a single pose, with no skeleton
// (paper §3, §4.1). load_scan reads it, detect_rig finds the feature points and the limb joints,
// make_scan_scene builds a skeleton and a skin from them so that bake() (bake.h) runs unchanged.
// Stages: scan_input.cpp (readers), feature_points.cpp (§4.1 crotch, armpits, shoulders),
// scan_skeleton.cpp (limb joints, skeleton, torso skin), rig_file.cpp (the rig JSON).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "sweepskin/export.h"
#include "sweepskin/scene.h"

namespace sweepskin::baker {

struct ScanGeometry {
    std::string source;                          // file it came from, for messages
    std::vector<glm::vec3> positions, normals;   // normals empty or one per position
    std::vector<std::array<uint32_t, 3>> faces;  // empty for a point cloud
};

// Reads OBJ, PLY (ASCII or binary, with or without faces), OFF, or glTF (.glb/.gltf: every mesh
// at its bind pose, any skin ignored), told apart by the first bytes. Polygons are fanned into
// triangles. False with one sentence naming the file for unreadable, corrupt, truncated or
// empty input, non-finite coordinates or out-of-range indices.
SWEEPSKIN_BAKER_API bool load_scan(const std::string& path, ScanGeometry* scan, std::string* error);

// The rig file (docs: `sweepskin rig`), in the scan's own coordinates. Joint names of the limbs:
// shoulder_, elbow_, wrist_, hip_, knee_, ankle_ + left/right (the character's left).
struct RigJoint {
    std::string name, parent;  // parent empty for the root
    glm::vec3 position{0.0f};
    std::string rule;  // what placed it (detect_rig; README "Detection"), "given", or empty
};
// A detection rule, or a check of the joints against each other, that puts a feature point or
// joint elsewhere than the rule kept: more than 3 % of the height away, or where the joints
// would break a human's proportions.
struct RigDisagreement {
    std::string name;         // the feature point of that name, else the joint
    std::string kept, other;  // rule names (README: "Detection")
    glm::vec3 other_position{0.0f};
    float apart = 0.0f;  // distance between the two, as a fraction of the body's height
    std::string why;     // why `kept` won, or what the check found
};
struct SWEEPSKIN_BAKER_API Rig {
    std::string units = "file";
    std::optional<glm::vec3> up;                                    // unit
    std::vector<std::pair<std::string, glm::vec3>> feature_points;  // crotch, armpit_left, ...
    std::vector<RigJoint> joints;                                   // parents first
    // Written by detect_rig, never read back: the rule that placed each feature point ("given"
    // for what the rig file held) and where rules disagree.
    std::vector<std::pair<std::string, std::string>> feature_rules;
    std::vector<RigDisagreement> disagreements;
    const glm::vec3* feature(const std::string& name) const;  // null when absent
    const RigJoint* joint(const std::string& name) const;     // null when absent
};

SWEEPSKIN_BAKER_API std::string rig_json(const Rig& rig);
// Any key may be left out (the detection fills it in). False with one sentence naming `name`.
SWEEPSKIN_BAKER_API bool parse_rig(const std::string& text, const std::string& name, Rig* rig,
                                   std::string* error);

// Detects the up axis (unless given), the §4.1 feature points and the limb joints, saying which
// rule placed each and where rules disagree. Whatever `given` holds wins over detection and
// steers it (a given up axis or crotch changes what is found after it). False with one sentence
// when no two legs and two arms are found.
SWEEPSKIN_BAKER_API bool detect_rig(const ScanGeometry& scan, const Rig& given, Rig* rig,
                                    std::vector<std::string>* notes, std::string* error);

// A Scene holding the scan as one skinned mesh (a point cloud: a mesh of points, no triangles)
// on a skeleton built from the rig: pelvis, spine, chest, neck, head, the limb chains with their
// ends (hand and toe tips), joint frames with local +Y along the bone and local +X the bend axis
// of elbows and knees (a positive rotation bends them the natural way). Skin weights fall off
// with the distance to each bone, so torso, head, hands and feet follow the skeleton smoothly.
SWEEPSKIN_BAKER_API bool make_scan_scene(const ScanGeometry& scan, const Rig& rig, Scene* scene,
                                         std::string* error);

}  // namespace sweepskin::baker
