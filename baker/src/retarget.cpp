#include "sweepskin/baker/retarget.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "bind_mesh.h"
#include "skeleton.h"

namespace sweepskin::baker {
namespace {

struct Body {
    LimbSearch limbs;
    int32_t hips = -1, chest = -1;  // the legs' and the arms' nearest common ancestors
    std::vector<glm::mat4> bind;    // model matrices at the bind pose
    glm::mat3 frame;                // columns left, up, forward
    float leg = 0;                  // hip to ankle along the bones
};

glm::quat rotation_of(const glm::mat4& m) {
    return glm::quat_cast(glm::mat3(glm::normalize(glm::vec3(m[0])),
                                    glm::normalize(glm::vec3(m[1])),
                                    glm::normalize(glm::vec3(m[2]))));
}

int32_t common_ancestor(const Skeleton& sk, int32_t a, int32_t b) {
    for (int32_t x = sk.parents[a]; x >= 0; x = sk.parents[x])
        for (int32_t y = sk.parents[b]; y >= 0; y = sk.parents[y])
            if (x == y) return x;
    return -1;
}

bool find_body(const Scene& scene, Body* body, std::string* error) {
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    update_matrices(scene, pose);
    BindMesh joints;  // the skeleton alone is what the limb search reads
    joints.bind_models = pose.models;
    std::vector<char> is_joint(scene.skeleton.size(), 0);
    for (const Skin& skin : scene.skins)
        for (int32_t j : skin.joints) is_joint[j] = 1;
    body->limbs = find_limbs(scene.skeleton, joints, is_joint);
    if (body->limbs.limbs.size() != 4) {
        *error = scene.source + ": cannot retarget, its four limbs are not found (" +
                 std::to_string(body->limbs.limbs.size()) + " of 4).";
        return false;
    }
    const auto& l = body->limbs.limbs;  // arm_left, arm_right, leg_left, leg_right
    body->chest = common_ancestor(scene.skeleton, l[0].joints[0], l[1].joints[0]);
    body->hips = common_ancestor(scene.skeleton, l[2].joints[0], l[3].joints[0]);
    body->bind = pose.models;
    body->frame = glm::mat3(body->limbs.body.left, body->limbs.body.up, body->limbs.body.forward);
    for (int k = 0; k < 2; ++k)
        body->leg += glm::distance(glm::vec3(pose.models[l[2].joints[k]][3]),
                                   glm::vec3(pose.models[l[2].joints[k + 1]][3]));
    return true;
}

}  // namespace

bool retarget_clips(const Scene& source, Scene* target, float fps, std::string* error) {
    if (source.clips.empty()) {
        *error = source.source + ": has no clips to retarget.";
        return false;
    }
    Body src, dst;
    if (!find_body(source, &src, error) || !find_body(*target, &dst, error)) return false;
    // Target joint -> source joint.
    std::vector<int32_t> from(target->skeleton.size(), -1);
    for (size_t l = 0; l < 4; ++l)
        for (int k = 0; k < 3; ++k)
            from[dst.limbs.limbs[l].joints[k]] = src.limbs.limbs[l].joints[k];
    if (dst.hips >= 0 && src.hips >= 0) from[dst.hips] = src.hips;
    if (dst.chest >= 0 && src.chest >= 0) from[dst.chest] = src.chest;
    const glm::quat align = glm::quat_cast(dst.frame * glm::transpose(src.frame));
    const float scale = src.leg > 0 ? dst.leg / src.leg : 1.0f;
    const Skeleton& sk = target->skeleton;

    ScenePose pose = make_pose(source);
    std::vector<glm::quat> world(sk.size());
    for (const Clip& clip : source.clips) {
        Clip out;
        out.name = clip.name;
        out.start = clip.start;
        const int keys =
            clip.duration > 0 ? std::max(2, int(std::ceil(clip.duration * fps)) + 1) : 1;
        out.duration = clip.duration;
        std::vector<Channel> rotations(sk.size());
        Channel move;
        move.node = dst.hips;
        for (int key = 0; key < keys; ++key) {
            const float t =
                clip.start + (keys > 1 ? clip.duration * float(key) / float(keys - 1) : 0.0f);
            set_bind_pose(source, pose);
            sample(clip, t, pose.locals, pose.weights);
            update_matrices(source, pose);
            for (size_t j = 0; j < sk.size(); ++j) {
                const int32_t p = sk.parents[j];
                const glm::quat rest = rotation_of(dst.bind[j]);
                if (from[j] >= 0) {
                    const glm::quat delta = rotation_of(pose.models[from[j]]) *
                                            glm::inverse(rotation_of(src.bind[from[j]]));
                    world[j] = glm::normalize(align * delta * glm::inverse(align) * rest);
                } else {
                    world[j] = p >= 0 ? world[p] * sk.rest[j].rotation : rest;
                }
                Channel& c = rotations[j];
                c.node = int32_t(j), c.path = ChannelPath::rotation, c.components = 4;
                c.times.push_back(t);
                const glm::quat local =
                    glm::normalize(p >= 0 ? glm::inverse(world[p]) * world[j] : world[j]);
                c.values.insert(c.values.end(), {local.x, local.y, local.z, local.w});
            }
            if (dst.hips >= 0 && src.hips >= 0) {
                // The hips' world offset from bind, in the target's frame and size, then local.
                const glm::vec3 offset =
                    align *
                    (glm::vec3(pose.models[src.hips][3]) - glm::vec3(src.bind[src.hips][3])) *
                    scale;
                const int32_t p = sk.parents[dst.hips];
                const glm::vec3 world_at = glm::vec3(dst.bind[dst.hips][3]) + offset;
                const glm::vec3 local =
                    p >= 0 ? glm::vec3(glm::inverse(dst.bind[p]) * glm::vec4(world_at, 1.0f))
                           : world_at;
                move.times.push_back(t);
                move.values.insert(move.values.end(), {local.x, local.y, local.z});
            }
        }
        for (Channel& c : rotations)
            if (c.node >= 0) out.channels.push_back(std::move(c));
        if (!move.times.empty()) out.channels.push_back(std::move(move));
        target->clips.push_back(std::move(out));
    }
    return true;
}

}  // namespace sweepskin::baker
