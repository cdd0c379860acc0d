// Paper §4.1 for characters that come with a skeleton: which joints are each limb's shoulder/hip,
// elbow/knee and wrist/ankle. Joint names are tried first (Blender, Mixamo, Unreal, VRM and
// similar conventions); when they say nothing the skeleton's topology and geometry decide.
#pragma once

#include <string>
#include <vector>

#include "bind_mesh.h"
#include "sweepskin/export.h"
#include "sweepskin/limb.h"
#include "sweepskin/skeleton.h"

namespace sweepskin::baker {

struct LimbChain {
    LimbKind kind;
    Side side;
    int32_t joints[3];   // root, middle, end
    std::string reason;  // how the joints were chosen, for the report
};

struct BodyFrame {
    glm::vec3 up, forward, left;  // unit, in bind model space; left = up x forward
};

struct LimbSearch {
    std::vector<LimbChain>
        limbs;  // found limbs in the order arm_left, arm_right, leg_left, leg_right
    BodyFrame body;
    std::vector<std::string> notes;  // what could not be found and why
};

// `is_joint[node]` marks nodes that some vertex depends on (skin joints, or rigid-mesh nodes).
SWEEPSKIN_BAKER_API LimbSearch find_limbs(const Skeleton& skeleton, const BindMesh& mesh,
                                          const std::vector<char>& is_joint);

std::string limb_name(LimbKind kind, Side side);

}  // namespace sweepskin::baker
