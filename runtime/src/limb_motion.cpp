#include "sweepskin/limb_motion.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/matrix.hpp>

namespace sweepskin {
namespace {

glm::vec3 position(const ScenePose& pose, int32_t node) {
    return glm::vec3(pose.models[node][3]);
}

// The body's left and up axes in model space under `pose`, from the limbs' root joints and legs.
void body_axes(const SweepAsset& asset, const ScenePose& pose, glm::vec3* left, glm::vec3* up) {
    glm::vec3 sides[2][2] = {};  // [arm, leg][left, right] root positions
    bool found[2][2] = {};
    glm::vec3 down(0.0f);
    for (const Limb& limb : asset.limbs) {
        const int kind = limb.kind == LimbKind::leg, side = limb.side == Side::right;
        sides[kind][side] = position(pose, limb.joints[0]), found[kind][side] = true;
        if (limb.kind == LimbKind::leg)
            down += position(pose, limb.joints[2]) - position(pose, limb.joints[0]);
    }
    *left = glm::vec3(1, 0, 0);
    for (int kind : {1, 0})
        if (found[kind][0] && found[kind][1] && sides[kind][0] != sides[kind][1]) {
            *left = glm::normalize(sides[kind][0] - sides[kind][1]);
            break;
        }
    glm::vec3 u = glm::length(down) > 0.0f ? -glm::normalize(down) : glm::vec3(0, 1, 0);
    u -= glm::dot(u, *left) * *left;
    *up = glm::length(u) > 1e-6f ? glm::normalize(u) : glm::vec3(0, 1, 0);
}

// The angle between the limb's two bones under `pose`, in degrees (update_matrices first).
float angle_between_bones(const Scene& scene, const Limb& limb, ScenePose& pose) {
    update_matrices(scene, pose);
    const glm::vec3 root = position(pose, limb.joints[0]), middle = position(pose, limb.joints[1]),
                    end = position(pose, limb.joints[2]);
    const float c = glm::dot(glm::normalize(middle - root), glm::normalize(end - middle));
    return glm::degrees(std::acos(std::clamp(c, -1.0f, 1.0f)));
}

}  // namespace

bool apply_limb_motion(const SweepAsset& asset, size_t limb_index, LimbMotion motion, float degrees,
                       ScenePose& pose) {
    if (limb_index >= asset.limbs.size() || !std::isfinite(degrees) ||
        pose.models.size() != asset.scene.skeleton.size())
        return false;
    const Limb& limb = asset.limbs[limb_index];
    if (motion == LimbMotion::flex) {
        // Bends by what is missing, then again: once where the bind pose bends in the same
        // plane, a few times where it bends sideways.
        for (int step = 0; step < 16; ++step) {
            const float missing = degrees - angle_between_bones(asset.scene, limb, pose);
            if (std::abs(missing) < 1e-3f) return true;
            apply_limb_motion(asset, limb_index, LimbMotion::bend, missing, pose);
        }
        return false;
    }
    update_matrices(asset.scene, pose);
    const glm::vec3 root = position(pose, limb.joints[0]), middle = position(pose, limb.joints[1]),
                    end = position(pose, limb.joints[2]);
    glm::vec3 axis;
    int32_t joint;
    if (motion == LimbMotion::bend) {
        glm::vec3 left, up;
        body_axes(asset, pose, &left, &up);
        // Rotating the upper bone's direction d about d x t turns it toward t.
        const glm::vec3 toward = glm::cross(left, up) * (limb.kind == LimbKind::arm ? 1.0f : -1.0f);
        const glm::vec3 across = glm::cross(middle - root, toward);
        axis = glm::length(across) > 1e-9f ? glm::normalize(across) : left;
        joint = limb.joints[1];
    } else {
        axis = glm::length(end - middle) > 0.0f ? glm::normalize(end - middle) : glm::vec3(0, 1, 0);
        joint = limb.joints[2];
    }
    // The world axis in the joint's own frame, where a right-multiplied rotation acts.
    const glm::mat3 frame(pose.models[joint]);
    const glm::vec3 local_axis = glm::normalize(glm::inverse(frame) * axis);
    Transform& local = pose.locals[joint];
    local.rotation =
        glm::normalize(local.rotation * glm::angleAxis(glm::radians(degrees), local_axis));
    return true;
}

}  // namespace sweepskin
